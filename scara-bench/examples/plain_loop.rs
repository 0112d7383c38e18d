//! The plain loop (`scara_bench::plain`, the coupled step's arithmetic without FMI) without
//! criterion, for profilers, as `coupled_loop.rs` is for the coupled FMUs:
//!
//! ```sh
//! cargo build --release -p scara-bench --example plain_loop
//! valgrind --tool=callgrind target/release/examples/plain_loop 20
//! ```
//!
//! Runs `N` (argument, default 100) independent 1-s runs at 1 ms on one thread and prints the
//! final `theta1` sum and the wall time per step.

use std::hint::black_box;

use scara_bench::plain::{Plain, one_run};

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map_or(100, |a| a.parse().expect("N: a number of runs"));
    let mut plain = Plain::new().expect("plain loop");
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..runs {
        // Opaque: each run is computed, none is hoisted out of the loop.
        sum += one_run(black_box(&mut plain));
    }
    let per_step = start.elapsed().as_secs_f64() / (runs * scara_bench::STEPS_PER_RUN) as f64;
    println!(
        "{runs} runs, sum of final theta1 {sum:.6} rad, {:.1} ns per plain step",
        per_step * 1e9
    );
}
