//! Helpers shared by the controller tests: the test's own copy of the paper's linearised
//! model, written from eqs (17)-(21) and (28) independently of `scara_controller::nominal`.

use nalgebra::{Matrix2, Vector2};
use scara_controller::nominal::ScaraParams;

/// `J` (eq. 28 with eqs 18-21, `I_i = 4/3 m_i l_i²`) and `F0` (eq. 17) of `p`.
pub(crate) fn j_f0(p: &ScaraParams) -> (Matrix2<f64>, Matrix2<f64>) {
    let i1 = 4.0 / 3.0 * p.m1 * p.l1.powi(2);
    let i2 = 4.0 / 3.0 * p.m2 * p.l2.powi(2);
    let j11 = (p.m1 + 4.0 * p.m2) * p.l1.powi(2) + i1 + p.h1;
    let j12 = 2.0 * p.m2 * p.l1 * p.l2;
    let j22 = p.m2 * p.l2.powi(2) + i2 + p.h2;
    let f0 = Matrix2::new(p.f1 + p.f2, -p.f2, -p.f2, p.f2);
    (Matrix2::new(j11, j12, j12, j22), f0)
}

/// Table 2 with link 2 half as heavy again (`m2` +50 %): the model-mismatch case.
#[allow(dead_code)] // not every test file uses it
pub(crate) fn heavier_link2() -> ScaraParams {
    let d = ScaraParams::default();
    ScaraParams {
        m2: 1.5 * d.m2,
        ..d
    }
}

/// The linear plant `J θ̈ + F0 θ̇ = τ` (`jinv = J⁻¹`) over `h` seconds with the torque `tau`
/// held: `sub` classical RK4 sub-steps of the state `(θ, θ̇)`.
#[allow(dead_code)] // not every test file uses it
pub(crate) fn held_torque_step(
    jinv: &Matrix2<f64>,
    f0: &Matrix2<f64>,
    tau: Vector2<f64>,
    (mut th, mut om): (Vector2<f64>, Vector2<f64>),
    h: f64,
    sub: usize,
) -> (Vector2<f64>, Vector2<f64>) {
    let dt = h / sub as f64;
    let acc = |om: Vector2<f64>| jinv * (tau - f0 * om);
    for _ in 0..sub {
        let (k1t, k1o) = (om, acc(om));
        let (k2t, k2o) = (om + k1o * (dt / 2.0), acc(om + k1o * (dt / 2.0)));
        let (k3t, k3o) = (om + k2o * (dt / 2.0), acc(om + k2o * (dt / 2.0)));
        let (k4t, k4o) = (om + k3o * dt, acc(om + k3o * dt));
        th += (k1t + k2t * 2.0 + k3t * 2.0 + k4t) * (dt / 6.0);
        om += (k1o + k2o * 2.0 + k3o * 2.0 + k4o) * (dt / 6.0);
    }
    (th, om)
}
