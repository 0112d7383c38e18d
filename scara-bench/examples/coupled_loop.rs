//! The benchmarks' coupled loop without criterion, for profilers:
//!
//! ```sh
//! cargo build --release -p scara-bench --example coupled_loop
//! valgrind --tool=callgrind target/release/examples/coupled_loop 20
//! ```
//!
//! Runs `N` (first argument, default 100) independent coupled runs of `STEPS` (second argument,
//! default 1000: 1 s) steps of 1 ms on one thread and prints the final `theta1` sum and the
//! wall time per step.

fn main() {
    let (runs, steps) = scara_bench::runs_and_steps();
    let fmus = scara_bench::Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..runs {
        sum += scara_bench::run_of(&fmus, steps).expect("run");
    }
    let per_step = start.elapsed().as_secs_f64() / (runs * steps) as f64;
    println!(
        "{runs} runs of {steps} steps, sum of final theta1 {sum:.6} rad, {:.1} ns per coupled \
         step",
        per_step * 1e9
    );
}
