//! The coupled loop of `coupled_loop` on the models themselves, without the C ABI: the same
//! Get/Set/DoStep sequence called on `ScaraPlant` and `ScaraController` (`CoSimModel`) in
//! Rust. Beside `coupled_loop` under a profiler it shows what the FMI boundary changes in the
//! physics (a sampling profile finds stalls that instruction counts do not):
//!
//! ```sh
//! cargo build --release -p scara-bench --example direct_loop --example coupled_loop
//! perf record -e cpu-clock target/release/examples/direct_loop 20 20000
//! ```
//!
//! Arguments as `coupled_loop`: `[RUNS [STEPS]]`; prints the final `theta1` sum and the wall
//! time per step.

use std::hint::black_box;

use fmi2_export::{CoSimModel, VariableAccess, at_start};
use scara_controller::model::ScaraController;
use scara_controller::variables::vr as cvr;
use scara_plant::model::ScaraPlant;
use scara_plant::variables::vr as pvr;

fn main() {
    let (runs, steps) = scara_bench::runs_and_steps();
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..runs {
        sum += run(steps);
    }
    let per_step = start.elapsed().as_secs_f64() / (runs * steps) as f64;
    println!(
        "{runs} runs of {steps} steps, sum of final theta1 {sum:.6} rad, {:.1} ns per direct \
         coupled step",
        per_step * 1e9
    );
}

/// One run of `steps` steps from fresh, initialized models; the final `theta1` (rad).
fn run(steps: usize) -> f64 {
    let mut plant = at_start::<ScaraPlant>().expect("plant defaults");
    let mut controller = at_start::<ScaraController>().expect("controller defaults");
    plant.enter_initialization(0.0).expect("plant init");
    controller
        .enter_initialization(0.0)
        .expect("controller init");
    plant.exit_initialization(0.0).expect("plant init");
    controller
        .exit_initialization(0.0)
        .expect("controller init");
    let real = |v: Option<f64>| v.expect("a Real variable");
    for k in 0..steps {
        let t = k as f64 * scara_bench::H;
        // Opaque to the optimizer, as the models are behind the ABI.
        let (p, c) = (black_box(&mut plant), black_box(&mut controller));
        let theta = [real(p.get_real(pvr::THETA1)), real(p.get_real(pvr::THETA2))];
        c.set_real(cvr::THETA1, theta[0]).expect("a Real input");
        c.set_real(cvr::THETA2, theta[1]).expect("a Real input");
        let tau = [real(c.get_real(cvr::TAU1)), real(c.get_real(cvr::TAU2))];
        p.set_real(pvr::TAU1, tau[0]).expect("a Real input");
        p.set_real(pvr::TAU2, tau[1]).expect("a Real input");
        c.do_step(t, scara_bench::H).expect("controller step");
        p.do_step(t, scara_bench::H).expect("plant step");
    }
    real(plant.get_real(pvr::THETA1))
}
