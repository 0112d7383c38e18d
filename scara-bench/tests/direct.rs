//! The direct loop (`scara_bench::direct`, the models called in Rust) and the coupled loop
//! over the packaged archives (`scara_bench::Coupled`, the C ABI) move the same connections
//! (`scara_bench::LOOP`, from `scara_system::ROBOT`) in the same order: over the paper's 1 s
//! their θ1, θ2 agree bit for bit at every step.

use scara_bench::direct::DirectCoupled;
use scara_bench::{Coupled, Fmus, LOOP, STEPS_PER_RUN};

#[test]
fn the_direct_loop_is_the_coupled_loop() {
    // The loop's five connections: the two angles one way, the two torques and their time
    // stamp the other.
    assert_eq!(
        (
            LOOP.plant_to_controller.0.len(),
            LOOP.controller_to_plant.0.len()
        ),
        (2, 3)
    );
    let fmus = Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    let mut coupled = Coupled::new(&fmus).expect("coupled");
    let mut direct = DirectCoupled::new().expect("direct loop");
    for k in 1..=STEPS_PER_RUN {
        coupled.step().expect("step");
        direct.step().expect("step");
        let (a, b) = (
            coupled.theta().expect("theta"),
            direct.theta().expect("theta"),
        );
        assert_eq!(
            a.map(f64::to_bits),
            b.map(f64::to_bits),
            "step {k}: {a:?} vs {b:?}"
        );
    }
    assert!(direct.theta().expect("theta")[0] > 0.4);
}
