//! The plain loop (`scara_bench::plain`, the coupled step's arithmetic without FMI) without
//! criterion, for profilers, as `coupled_loop.rs` is for the coupled FMUs:
//!
//! ```sh
//! cargo build --release -p scara-bench --example plain_loop
//! valgrind --tool=callgrind target/release/examples/plain_loop 20
//! ```
//!
//! Runs `N` (first argument, default 100) independent runs of `STEPS` (second argument, default
//! 1000: 1 s) steps of 1 ms on one thread and prints the final `theta1` sum and the wall time
//! per step.

use std::hint::black_box;

use scara_bench::plain::{Plain, run_of};

fn main() {
    let (runs, steps) = scara_bench::runs_and_steps();
    let mut plain = Plain::new().expect("plain loop");
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..runs {
        // Opaque: each run is computed, none is hoisted out of the loop.
        sum += run_of(black_box(&mut plain), steps);
    }
    let per_step = start.elapsed().as_secs_f64() / (runs * steps) as f64;
    println!(
        "{runs} runs of {steps} steps, sum of final theta1 {sum:.6} rad, {:.1} ns per plain step",
        per_step * 1e9
    );
}
