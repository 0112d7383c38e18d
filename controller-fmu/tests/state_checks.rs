//! A serialized FMU state is checked as `fmi2SetReal`/`fmi2SetInteger` check a value: a
//! well-formed state (right magic, GUID hash, length and checksum) whose payload carries a
//! value that Set refuses (a non-positive `lambda1` or `N`, a negative mass or gain, an
//! out-of-range switch or filter order, an input beyond ±1e6 rad) is refused by
//! `fmi2DeSerializeFMUstate` with `fmi2Error`, by the same rule (the same bound in the
//! message), and nothing is stored; the untampered bytes still restore and re-serialize
//! bit-identically.
//!
//! Everything goes through the crate's exported C functions. The tampered payloads are built
//! from the documented layout (`docs/design/fmi2-export.md` §9, `fmi2-export/src/fmu_state.rs`),
//! not from the code under test; only the framing (header and checksum) is re-done with
//! `fmi2_export::fmu_state::frame`, itself checked to reproduce the FMU's own bytes.

use fmi2_conformance::direct::{Direct, HEADER, SIM, last_message, payload};
use fmi2_conformance::{Fmi2Api, api};
use fmi2_export::ffi::{fmi2Error, fmi2OK};
use fmi2_export::fmu_state::frame;
use scara_controller::model::ScaraController;
use scara_controller::variables::{CONTROLLER, vr};

/// The crate's exported C functions.
static API: Fmi2Api = api!(controller_fmu);

/// A new instance (logging on).
fn fmu() -> Direct<'static> {
    Direct::new(&API, "state_checks", CONTROLLER.guid)
}

/// Set up, initialized, a few steps with angles applied: a state with every part set.
fn running(f: &Direct<'_>) {
    f.enter_initialization();
    f.ok(
        "fmi2SetReal",
        f.set_real(&[vr::LAMBDA1, vr::M1], &[0.02, 0.09]),
    );
    f.ok("fmi2SetInteger", f.set_integer(&[vr::N2], &[4]));
    f.exit_initialization();
    for k in 0..5 {
        let th = 1e-3 * f64::from(k);
        f.ok(
            "fmi2SetReal",
            f.set_real(&[vr::THETA1, vr::THETA2], &[th, -th]),
        );
        f.step(f64::from(k) * 1e-3, 1e-3);
    }
}

/// Offset in the payload of the variable `name`: the export layer stores every settable
/// variable in table order after the simulation fields
/// (`fmi2_export::fmu_state::variable_offset`).
fn offset(name: &str) -> usize {
    fmi2_export::fmu_state::variable_offset::<ScaraController>(name).unwrap()
}

/// Offset of the `k`-th of these Integer variables.
fn controller_i32(k: usize) -> usize {
    offset(["mode", "structure", "reference", "n1", "n2", "master_delay"][k])
}

/// Offset of the `k`-th of these Real variables.
fn controller_f64(k: usize) -> usize {
    const NAMES: [&str; 26] = [
        "lambda1",
        "lambda2",
        "Tr1",
        "Tr2",
        "Kp1",
        "Ki1",
        "Kd1",
        "Kp2",
        "Ki2",
        "Kd2",
        "N",
        "m1",
        "m2",
        "l1",
        "l2",
        "f1",
        "f2",
        "h1",
        "h2",
        "step_time",
        "step_theta1",
        "step_theta2",
        "theta1",
        "theta2",
        "theta1_ref",
        "theta2_ref",
    ];
    offset(NAMES[k])
}

#[test]
fn the_variables_follow_the_simulation_fields() {
    // theta1 (an input) is the first settable variable of the table.
    assert_eq!(offset("theta1"), SIM);
    assert_eq!(
        fmi2_export::fmu_state::variable_offset::<ScaraController>("tau1"),
        None
    );
}

fn with_bytes(bytes: &[u8], at: usize, x: &[u8]) -> Vec<u8> {
    let mut p = payload(bytes);
    p[at..at + x.len()].copy_from_slice(x);
    frame::<ScaraController>(&p)
}

#[test]
fn untampered_state_round_trips_bit_identically() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    // The framing helper reproduces the FMU's own bytes, so a re-framed payload is
    // well-formed exactly when the FMU's would be.
    assert_eq!(frame::<ScaraController>(&payload(&bytes)), bytes);
    // The documented layout: lambda1 and n2 as set in initialization mode.
    let at = HEADER + controller_f64(0);
    assert_eq!(
        f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()),
        0.02
    );
    let at = HEADER + controller_i32(4);
    assert_eq!(i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()), 4);

    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true), "{}", last_message());
    assert_eq!(
        b.serialize(),
        bytes,
        "restored state re-serializes bit-identically"
    );
    assert_eq!(b.get_real(vr::LAMBDA1), 0.02);
    assert_eq!(b.get_integer(vr::N2), 4);
    // Values the Set path accepts, in a re-framed payload, are accepted too.
    let ok = with_bytes(&bytes, controller_f64(0), &0.03f64.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_real(vr::LAMBDA1), 0.03);
    let ok = with_bytes(&bytes, controller_i32(0), &2i32.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_integer(vr::MODE), 2);
}

/// The part of a refusal message from "rejected:" on: the rule and its bound.
fn rule(message: &str) -> &str {
    let i = message
        .find("rejected: ")
        .unwrap_or_else(|| panic!("no rule in {message:?}"));
    &message[i..]
}

/// A value for one variable, as the payload stores it and as Set takes it.
#[derive(Debug, Clone, Copy)]
enum Value {
    Real(f64),
    Integer(i32),
}

#[test]
fn a_state_with_a_value_set_refuses_is_refused_by_the_same_rule() {
    use Value::{Integer, Real};
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    // (payload offset, variable, value reference, a value Set refuses, the rule as the
    // Set functions state it: the start of the text after "rejected: ").
    let cases: [(usize, &str, u32, Value, &str); 10] = [
        (
            controller_f64(0),
            "lambda1",
            vr::LAMBDA1,
            Real(0.0),
            "must be > 0",
        ),
        (
            controller_f64(1),
            "lambda2",
            vr::LAMBDA2,
            Real(-1.0),
            "below min = 0.0",
        ),
        (controller_f64(10), "N", vr::N, Real(0.0), "must be > 0"),
        (
            controller_f64(11),
            "m1",
            vr::M1,
            Real(-1.0),
            "below min = 0.0",
        ),
        (
            controller_f64(4),
            "Kp1",
            vr::KP1,
            Real(-0.5),
            "below min = 0.0",
        ),
        (
            controller_f64(22),
            "theta1",
            vr::THETA1,
            Real(1e308),
            "above max = 1000000.0",
        ),
        (
            controller_i32(0),
            "mode",
            vr::MODE,
            Integer(3),
            "above max = 2 (Control law: 1 = IMC",
        ),
        (
            controller_i32(1),
            "structure",
            vr::STRUCTURE,
            Integer(0),
            "below min = 1 (IMC realisation",
        ),
        (
            controller_i32(3),
            "n1",
            vr::N1,
            Integer(2),
            "below min = 3 (IMC filter order",
        ),
        (
            controller_i32(5),
            "master_delay",
            vr::MASTER_DELAY,
            Integer(2),
            "above max = 1 (Communication steps",
        ),
    ];
    for (at, name, r, x, why) in cases {
        // The restore path, on an instance in StepComplete.
        let b = fmu();
        running(&b);
        let before = b.serialize();
        let (raw, shown) = match x {
            Real(v) => (v.to_le_bytes().to_vec(), format!("{v:?}")),
            Integer(v) => (v.to_le_bytes().to_vec(), format!("{v}")),
        };
        let tampered = with_bytes(&bytes, at, &raw);
        let (status, written) = b.restore(&tampered);
        let restore_msg = last_message();
        assert_eq!(status, fmi2Error, "{name} = {shown}: {restore_msg}");
        assert!(!written, "{name} = {shown}: a rejected state was written");
        let prefix = format!(
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: {name} = {shown} (vr {r}) \
             rejected: {why}"
        );
        assert!(
            restore_msg.starts_with(&prefix),
            "{restore_msg:?} vs {prefix:?}"
        );
        // Nothing was stored: the instance's state is unchanged but for its lifecycle state
        // (the first payload byte), now Error as after any fmi2Error.
        assert_eq!(payload(&b.serialize())[1..], payload(&before)[1..]);

        // The Set path refuses the same value by the same rule.
        let c = fmu();
        let (status, func) = match x {
            Real(v) => (c.set_real(&[r], &[v]), "fmi2SetReal"),
            Integer(v) => (c.set_integer(&[r], &[v]), "fmi2SetInteger"),
        };
        let set_msg = last_message();
        assert_eq!(status, fmi2Error, "{set_msg}");
        let prefix = format!("{func}: '{name}' (vr {r}) = {shown} rejected: {why}");
        assert!(set_msg.starts_with(&prefix), "{set_msg:?} vs {prefix:?}");
        assert_eq!(rule(&restore_msg), rule(&set_msg));
    }
}

/// `lambda1` just above 0 and `n1` at its max are accepted by both paths (the restore path
/// applies no rule of its own beyond the Set functions').
#[test]
fn values_at_the_bounds_are_accepted_by_both_paths() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    let b = fmu();
    let ok = with_bytes(&bytes, controller_i32(3), &6i32.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_integer(vr::N1), 6);
    let c = fmu();
    assert_eq!(c.set_integer(&[vr::N1], &[6]), fmi2OK);
    // Not initialized: no block is built, so only the per-value rules apply.
    let fresh = c.serialize();
    let tiny = with_bytes(&fresh, controller_f64(0), &1e-300f64.to_le_bytes());
    assert_eq!(b.restore(&tiny), (fmi2OK, true), "{}", last_message());
    assert_eq!(c.set_real(&[vr::LAMBDA1], &[1e-300]), fmi2OK);
}
