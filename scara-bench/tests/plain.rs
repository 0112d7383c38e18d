//! The plain loop (`scara_bench::plain`) is the same arithmetic as the coupled FMUs: over the
//! paper's 1 s its θ1, θ2 equal those of `scara_bench::Coupled` over the packaged archives
//! (built by `cargo xtask fmu` when missing or stale) within 1e-12 rad at every step.

use scara_bench::plain::Plain;
use scara_bench::{Coupled, Fmus, STEPS_PER_RUN};

#[test]
fn the_plain_loop_follows_the_coupled_fmus() {
    let fmus = Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    let mut coupled = Coupled::new(&fmus).expect("coupled");
    let mut plain = Plain::new().expect("plain loop");
    let mut worst = 0.0_f64;
    for k in 1..=STEPS_PER_RUN {
        coupled.step().expect("step");
        plain.step();
        assert_eq!(plain.time().to_bits(), coupled.time().to_bits());
        let (a, b) = (coupled.theta().expect("theta"), plain.theta());
        for i in 0..2 {
            let d = (a[i] - b[i]).abs();
            assert!(
                d <= 1e-12,
                "step {k}: theta{} coupled {:?}, plain {:?} (difference {d:e} rad)",
                i + 1,
                a[i],
                b[i]
            );
            worst = worst.max(d);
        }
    }
    // The step reference has moved the arm: the comparison is not of two resting loops.
    assert!(plain.theta()[0] > 0.4, "theta1 at 1 s: {:?}", plain.theta());
    println!("largest difference over 1 s: {worst:e} rad");

    // A restarted loop repeats the run bit for bit.
    let end = plain.theta();
    plain.restart();
    for _ in 0..STEPS_PER_RUN {
        plain.step();
    }
    assert_eq!(plain.theta().map(f64::to_bits), end.map(f64::to_bits));
}
