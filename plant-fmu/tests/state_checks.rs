//! A serialized FMU state is checked as `fmi2SetReal` checks a value: a well-formed state
//! (right magic, GUID hash, length and checksum) whose payload carries a parameter that
//! `fmi2SetReal` refuses is refused by `fmi2DeSerializeFMUstate` with `fmi2Error`, by the
//! same rule (the same bound in the message), and nothing is stored; the untampered bytes
//! still restore and re-serialize bit-identically.
//!
//! Everything goes through the crate's exported C functions. The tampered payloads are built
//! from the documented layout (`docs/design/fmi2-export.md` §9, `fmi2-export/src/fmu_state.rs`),
//! not from the code under test; only the framing (header and checksum) is re-done with
//! `fmi2_export::fmu_state::frame`, itself checked to reproduce the FMU's own bytes.

use fmi2_conformance::direct::{Direct, HEADER, SIM, last_message, payload};
use fmi2_conformance::{Fmi2Api, api};
use fmi2_export::ffi::{fmi2Error, fmi2OK};
use fmi2_export::fmu_state::frame;
use scara_plant::model::ScaraPlant;
use scara_plant::variables::{PLANT, vr};

/// The crate's exported C functions.
static API: Fmi2Api = api!(plant_fmu);

/// A new instance (logging on).
fn fmu() -> Direct<'static> {
    Direct::new(&API, "state_checks", PLANT.guid)
}

/// Set up, initialized, a few steps with torques applied: a state with every part set.
fn running(f: &Direct<'_>) {
    f.enter_initialization();
    f.ok(
        "fmi2SetReal",
        f.set_real(&[vr::M1, vr::THETA1_START], &[0.09, 0.2]),
    );
    f.exit_initialization();
    f.ok(
        "fmi2SetReal",
        f.set_real(&[vr::TAU1, vr::TAU2], &[0.01, -0.02]),
    );
    for k in 0..5 {
        f.step(f64::from(k) * 1e-3, 1e-3);
    }
}

/// Offset in the payload of the `k`-th of these `f64` variables. The export layer stores
/// every settable variable in table order after the simulation fields
/// (`fmi2_export::fmu_state::variable_offset`); the first fields must sit right after them.
fn plant_f64(k: usize) -> usize {
    const NAMES: [&str; 13] = [
        "m1",
        "m2",
        "l1",
        "l2",
        "f1",
        "f2",
        "h1",
        "h2",
        "max_step",
        "theta1_start",
        "theta2_start",
        "omega1_start",
        "omega2_start",
    ];
    fmi2_export::fmu_state::variable_offset::<ScaraPlant>(NAMES[k]).unwrap()
}

#[test]
fn the_variables_follow_the_simulation_fields() {
    // tau1 is the first settable variable of the table.
    assert_eq!(
        fmi2_export::fmu_state::variable_offset::<ScaraPlant>("tau1"),
        Some(SIM)
    );
    assert_eq!(
        fmi2_export::fmu_state::variable_offset::<ScaraPlant>("x"),
        None
    );
}

fn with_f64(bytes: &[u8], at: usize, x: f64) -> Vec<u8> {
    let mut p = payload(bytes);
    p[at..at + 8].copy_from_slice(&x.to_le_bytes());
    frame::<ScaraPlant>(&p)
}

#[test]
fn untampered_state_round_trips_bit_identically() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    // The framing helper reproduces the FMU's own bytes, so a re-framed payload is
    // well-formed exactly when the FMU's would be.
    assert_eq!(frame::<ScaraPlant>(&payload(&bytes)), bytes);
    // The documented layout: m1 as set in initialization mode.
    let m1 = f64::from_le_bytes(bytes[HEADER + plant_f64(0)..][..8].try_into().unwrap());
    assert_eq!(m1, 0.09);

    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true));
    assert_eq!(
        b.serialize(),
        bytes,
        "restored state re-serializes bit-identically"
    );
    assert_eq!(b.get_real(vr::M1), 0.09);
    // A value fmi2SetReal accepts (m1 = 0.1 > min) in a re-framed payload is accepted too.
    let ok = with_f64(&bytes, plant_f64(0), 0.1);
    assert_eq!(b.restore(&ok), (fmi2OK, true));
    assert_eq!(b.get_real(vr::M1), 0.1);
}

/// The part of a refusal message from "rejected:" on: the rule and its bound.
fn rule(message: &str) -> &str {
    let i = message
        .find("rejected: ")
        .unwrap_or_else(|| panic!("no rule in {message:?}"));
    &message[i..]
}

#[test]
fn a_state_with_a_parameter_set_real_refuses_is_refused_by_the_same_rule() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    // (f64 index in the model's payload, variable, its value reference, a value fmi2SetReal
    // refuses, the message of the restore, the rule as fmi2SetReal states it).
    let cases: [(usize, &str, u32, f64, &str); 5] = [
        (0, "m1", vr::M1, -1.0, "rejected: below min = 0.0"),
        (7, "h2", vr::H2, -1e-3, "rejected: below min = 0.0"),
        (
            8,
            "max_step",
            vr::MAX_STEP,
            1e-12,
            "rejected: below min = 1e-9",
        ),
        (
            8,
            "max_step",
            vr::MAX_STEP,
            2.0,
            "rejected: above max = 1.0",
        ),
        (
            9,
            "theta1_start",
            vr::THETA1_START,
            f64::INFINITY,
            "rejected: not a finite number",
        ),
    ];
    for (k, name, r, x, why) in cases {
        // The restore path, on an instance in StepComplete.
        let b = fmu();
        running(&b);
        let before = b.serialize();
        let tampered = with_f64(&bytes, plant_f64(k), x);
        let (status, written) = b.restore(&tampered);
        let restore_msg = last_message();
        assert_eq!(status, fmi2Error, "{name} = {x:?}: {restore_msg}");
        assert!(!written, "{name} = {x:?}: a rejected state was written");
        if x.is_finite() {
            // Non-finite numbers are refused earlier, as unreadable ("… is not finite").
            assert_eq!(
                restore_msg,
                format!(
                    "fmi2DeSerializeFMUstate: invalid serialized FMU state: {name} = {x:?} \
                     (vr {r}) {why}"
                )
            );
        } else {
            assert!(restore_msg.contains(name), "{restore_msg}");
        }
        // Nothing was stored: the instance's state is unchanged but for its lifecycle state
        // (the first payload byte), now Error as after any fmi2Error.
        assert_eq!(payload(&b.serialize())[1..], payload(&before)[1..]);

        // The Set path refuses the same value by the same rule.
        let c = fmu();
        assert_eq!(c.set_real(&[r], &[x]), fmi2Error);
        let set_msg = last_message();
        assert_eq!(
            set_msg,
            format!("fmi2SetReal: '{name}' (vr {r}) = {x:?} {why}")
        );
        if x.is_finite() {
            assert_eq!(rule(&restore_msg), rule(&set_msg));
        }
    }
}

/// The same bound, just inside: accepted by both paths (the restore path applies no rule of
/// its own beyond fmi2SetReal's).
#[test]
fn the_bound_itself_is_accepted_by_both_paths() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    let b = fmu();
    let ok = with_f64(&bytes, plant_f64(8), 1e-9);
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_real(vr::MAX_STEP), 1e-9);
    let c = fmu();
    assert_eq!(c.set_real(&[vr::MAX_STEP], &[1e-9]), fmi2OK);
}
