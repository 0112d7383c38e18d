//! The generic FMU-state checks of `fmi2-conformance` on the shared toy model
//! (`fmi2_conformance::state_check_tests!`, fmi2-conformance/src/state_checks.rs): a
//! serialized state that carries a value Set refuses (out of the table's bounds, not finite,
//! or refused by the model's own rule) is refused by the same rule; plus the toy's own part
//! of the payload (its state `x` and step count `z`).

use fmi2_conformance::direct::{Direct, last_message, payload};
use fmi2_conformance::state_checks::{
    Refusal,
    Value::{Integer, Real},
    offset, refused, refused_starting,
};
use fmi2_export::ffi::fmi2OK;
use fmi2_export::fmu_state::{frame, model_part_offset};
use fmi2_toy::{Toy, vr};

fmi2_conformance::state_check_tests!(
    fmi2_toy,
    model = Toy,
    running = running,
    refusals = toy_refusals(),
    model_exchange = true,
);

/// Set up (the exact method, a tuned gain), initialized, a few steps with an input applied.
fn running(f: &Direct<'_>) {
    f.ok("fmi2SetInteger", f.set_integer(&[vr::MODE], &[2]));
    f.enter_initialization();
    f.ok("fmi2SetReal", f.set_real(&[vr::K, vr::G], &[3.0, 0.5]));
    f.exit_initialization();
    f.ok("fmi2SetReal", f.set_real(&[vr::U, vr::V], &[1.0, -0.25]));
    for k in 0..5 {
        f.step(f64::from(k) * 1e-2, 1e-2);
    }
}

/// Values Set refuses and the rules it states.
fn toy_refusals() -> Vec<Refusal> {
    vec![
        refused("k", Real(-1.0), "below min = 0.0"),
        refused("k", Real(101.0), "above max = 100.0"),
        refused("g", Real(-1.5), "below min = -1.0"),
        refused("g", Real(7.0), "g must not be 7"),
        refused("v", Real(10.5), "above max = 10.0"),
        refused("step", Real(f64::NAN), "not a finite number"),
        refused_starting("n", Integer(6), "above max = 5"),
        refused_starting("mode", Integer(3), "not an item of Mode (1 = a, 2 = b)"),
    ]
}

/// The toy's own part, as `Toy::write_state` writes it: x; the step count `z`, an exact
/// output, is a stored variable.
#[test]
fn the_own_part_is_the_state() {
    let a = fmu();
    running(&a);
    let p = payload(&a.serialize());
    let own = model_part_offset::<Toy>();
    assert_eq!(p.len(), own + 8, "the documented layout");
    let x = f64::from_le_bytes(p[own..own + 8].try_into().unwrap());
    // The exact solution from x = 0 at k = 3, u = 1: x(0.05) = (1 - e^-0.15) / 3.
    let exact = (1.0 - (-0.15f64).exp()) / 3.0;
    assert!((x - exact).abs() < 1e-15, "{x} vs {exact}");
    assert_eq!(x, a.get_real(vr::X));
    assert_eq!(a.get_real(vr::Y), 0.5 * x - 0.25);
    let z = offset::<Toy>("z");
    assert_eq!(f64::from_le_bytes(p[z..z + 8].try_into().unwrap()), 5.0);
    assert_eq!(a.get_real(vr::Z), 5.0);
    // A corrupted own part is refused: a non-finite state.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut t = p.clone();
        t[own..own + 8].copy_from_slice(&bad.to_le_bytes());
        initialized().assert_refuses_state(&frame::<Toy>(&t), &format!("x = {bad:?}"));
    }
    // A restored state continues bit-identically.
    let b = fmu();
    assert_eq!(
        b.restore(&frame::<Toy>(&p)),
        (fmi2OK, true),
        "{}",
        last_message()
    );
    for k in 5..10 {
        a.step(f64::from(k) * 1e-2, 1e-2);
        b.step(f64::from(k) * 1e-2, 1e-2);
    }
    assert_eq!(a.get_real(vr::Y).to_bits(), b.get_real(vr::Y).to_bits());
    assert_eq!(a.get_real(vr::Z), 10.0);
    assert_eq!(a.serialize(), b.serialize());
}
