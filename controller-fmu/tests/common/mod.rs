//! Helpers shared by the controller tests: the test's own copy of the paper's linearised
//! model, written from eqs (17)-(21) and (28) independently of `controller_fmu::nominal`.

use controller_fmu::nominal::NominalParams;
use nalgebra::Matrix2;

/// `J` (eq. 28 with eqs 18-21, `I_i = 4/3 m_i l_i²`) and `F0` (eq. 17) of `p`.
pub(crate) fn j_f0(p: &NominalParams) -> (Matrix2<f64>, Matrix2<f64>) {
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
pub(crate) fn heavier_link2() -> NominalParams {
    let d = NominalParams::default();
    NominalParams {
        m2: 1.5 * d.m2,
        ..d
    }
}
