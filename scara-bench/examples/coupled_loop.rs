//! The benchmarks' coupled loop without criterion, for profilers:
//!
//! ```sh
//! cargo build --release -p scara-bench --example coupled_loop
//! valgrind --tool=callgrind target/release/examples/coupled_loop 20
//! ```
//!
//! Runs `N` (argument, default 100) independent coupled 1-s runs at 1 ms on one thread and
//! prints the final `theta1` sum and the wall time per step.

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map_or(100, |a| a.parse().expect("N: a number of runs"));
    let fmus = scara_bench::Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    let start = std::time::Instant::now();
    let sum = scara_bench::batch(&fmus, runs, 1).expect("runs");
    let per_step = start.elapsed().as_secs_f64() / (runs * scara_bench::STEPS_PER_RUN) as f64;
    println!(
        "{runs} runs, sum of final theta1 {sum:.6} rad, {:.1} ns per coupled step",
        per_step * 1e9
    );
}
