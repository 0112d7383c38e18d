//! Model Exchange of the plant, without any FMI code: the derivatives `fmi2GetDerivatives`
//! returns are those of eq. (16), checked against the power balance of the mechanics (an
//! independent fact: `dE/dt = τ·ω − ωᵀ F0 ω` for the kinetic energy `E` of eq. 10), and they
//! are what the `der(...)` rows show.

use fmi2_export::instance::at_start_for;
use fmi2_export::{CoSimModel, Interface, ModelExchange, VariableAccess};
use nalgebra::{Matrix2, Vector2};
use scara_plant::ScaraPlant;
use scara_plant::dynamics::{ScaraParams, kinetic_energy};
use scara_plant::variables::vr;

fn plant(x0: [f64; 4], tau: [f64; 2]) -> ScaraPlant {
    let mut m: ScaraPlant = at_start_for(Interface::ModelExchange).unwrap();
    for (r, v) in [
        (vr::THETA1_START, x0[0]),
        (vr::THETA2_START, x0[1]),
        (vr::OMEGA1_START, x0[2]),
        (vr::OMEGA2_START, x0[3]),
        (vr::TAU1, tau[0]),
        (vr::TAU2, tau[1]),
    ] {
        m.set_real(r, v).unwrap();
    }
    m.enter_initialization(0.0).unwrap();
    m.exit_initialization(0.0).unwrap();
    m
}

#[test]
fn the_derivatives_satisfy_the_power_balance() {
    let p = ScaraParams::TABLE2;
    // F0 = [[f1 + f2, -f2], [-f2, f2]] (eq. 17).
    let f0 = Matrix2::new(p.f1 + p.f2, -p.f2, -p.f2, p.f2);
    for (x, tau) in [
        ([0.3, 1.2, 2.0, -1.5], [0.4, -0.2]),
        ([-1.0, 0.2, -0.5, 3.0], [-1.0, 0.7]),
        ([2.5, -2.0, 0.0, 0.0], [0.0, 0.3]),
    ] {
        let mut m = plant([0.0; 4], tau);
        m.set_continuous_states(&x);
        let mut dx = [0.0; 4];
        m.derivatives(0.0, &mut dx);
        let mut states = [0.0; 4];
        m.continuous_states(&mut states);
        assert_eq!(states, x);
        // der(theta) = omega.
        assert_eq!([dx[0], dx[1]], [x[2], x[3]]);
        // dE/dt along the flow, by a central difference of E(q + ε q̇, q̇ + ε q̈).
        let (q, w) = (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]));
        let a = Vector2::new(dx[2], dx[3]);
        let eps = 1e-6;
        let de_dt = (kinetic_energy(&p, &(q + w * eps), &(w + a * eps))
            - kinetic_energy(&p, &(q - w * eps), &(w - a * eps)))
            / (2.0 * eps);
        let power = Vector2::new(tau[0], tau[1]).dot(&w) - w.dot(&(f0 * w));
        assert!(
            (de_dt - power).abs() <= 1e-7 * power.abs().max(1.0),
            "x = {x:?}: dE/dt = {de_dt}, power = {power}"
        );
        // The der(...) rows show the same values.
        for (r, d) in [
            vr::DER_THETA1,
            vr::DER_THETA2,
            vr::DER_OMEGA1,
            vr::DER_OMEGA2,
        ]
        .into_iter()
        .zip(dx)
        {
            assert_eq!(m.get_real(r), Some(d));
        }
    }
}

#[test]
fn in_initialization_mode_the_rows_show_the_start_state() {
    let x0 = [0.1, 0.5, 0.2, -0.3];
    let mut m: ScaraPlant = at_start_for(Interface::ModelExchange).unwrap();
    for (r, v) in [
        (vr::THETA1_START, x0[0]),
        (vr::THETA2_START, x0[1]),
        (vr::OMEGA1_START, x0[2]),
        (vr::OMEGA2_START, x0[3]),
    ] {
        m.set_real(r, v).unwrap();
    }
    let mut x = [0.0; 4];
    m.continuous_states(&mut x);
    assert_eq!(x, x0);
    assert_eq!(m.get_real(vr::DER_THETA1), Some(x0[2]));
    let d1 = m.get_real(vr::DER_OMEGA1).unwrap();
    m.exit_initialization(0.0).unwrap();
    let mut dx = [0.0; 4];
    m.derivatives(0.0, &mut dx);
    assert_eq!(dx[2], d1);
    assert!(d1.is_finite() && d1 != 0.0);
}
