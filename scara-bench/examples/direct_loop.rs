//! The coupled loop of `coupled_loop` on the models themselves, without the C ABI
//! ([`scara_bench::direct`]). Beside `coupled_loop` under a sampling profiler it shows what the
//! FMI boundary changes in the physics (stalls that instruction counts do not show):
//!
//! ```sh
//! cargo build --release -p scara-bench --example direct_loop --example coupled_loop
//! perf record -e cpu-clock target/release/examples/direct_loop 20 20000
//! ```
//!
//! Arguments as `coupled_loop`: `[RUNS [STEPS]]`; prints the final `theta1` sum and the wall
//! time per step.

use scara_bench::direct::DirectCoupled;

fn main() {
    let (runs, steps) = scara_bench::runs_and_steps();
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..runs {
        let mut c = DirectCoupled::new().expect("models at their defaults");
        for _ in 0..steps {
            c.step().expect("step");
        }
        sum += c.theta().expect("theta")[0];
    }
    let per_step = start.elapsed().as_secs_f64() / (runs * steps) as f64;
    println!(
        "{runs} runs of {steps} steps, sum of final theta1 {sum:.6} rad, {:.1} ns per direct \
         coupled step",
        per_step * 1e9
    );
}
