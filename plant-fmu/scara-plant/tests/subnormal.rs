//! The plant's integrator never leaves a subnormal number in the state (issue 30, "Worst
//! case"): a velocity decaying towards zero under friction is flushed to a zero of its sign
//! below `f64::MIN_POSITIVE` after each sub-step (`scara_robot::flush_subnormal`), in the
//! shipped RK6 path and in the tableau-driven one alike (same bits).

use nalgebra::{Vector2, Vector4};
use scara_plant::dynamics::ScaraParams;
use scara_plant::integrator::{RK6, integrate, integrate_with};

/// Velocities of ±1e-300 rad/s under zero torques decay under the viscous friction of Table
/// 2 to exact zeros, never subnormal on the way; the angles stay where they are (normal).
#[test]
fn decaying_velocities_are_flushed_to_zero() {
    let p = ScaraParams::default();
    let tau = Vector2::zeros();
    let mut x = Vector4::new(0.5, -0.25, 1e-300, -1e-300);
    let mut steps = 0;
    while x[2] != 0.0 || x[3] != 0.0 {
        let next = integrate(&p, &x, &tau, 1e-3, 1e-3).unwrap();
        let generic = integrate_with(&RK6, &p, &x, &tau, 1e-3, 1e-3).unwrap();
        assert_eq!(
            next.map(f64::to_bits),
            generic.map(f64::to_bits),
            "step {steps}"
        );
        assert!(
            next.iter().all(|v| !v.is_subnormal()),
            "step {steps}: a subnormal state in {next:?}"
        );
        x = next;
        steps += 1;
        assert!(steps < 10_000_000, "the velocities do not reach zero");
    }
    assert!(x[0] > 0.49 && x[1] < -0.24, "{x:?}");
}
