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

use std::ffi::c_char;
use std::ptr;

use fmi2_export::ffi::{
    fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2Error, fmi2FMUstate, fmi2OK,
    fmi2Status,
};
use fmi2_export::fmu_state::frame;
use model_description::plant::{PLANT, vr};
use plant_fmu::model::ScaraPlant;

/// The last message the FMU logged on this thread since the previous call (through
/// `fmi-sys`'s C variadic logger, as an importer receives it).
fn last_message() -> String {
    fmi2_conformance::take_log_messages()
        .pop()
        .unwrap_or_default()
}

/// One instance of ScaraPlant, through its C functions.
struct Fmu {
    c: fmi2Component,
    /// Kept alive for the instance (the FMU copies it, but keep it anyway).
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new() -> Fmu {
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: fmi2_conformance::c_logger(),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        });
        let guid = std::ffi::CString::new(PLANT.guid).expect("GUID");
        // SAFETY: valid NUL-terminated strings and a callback struct that outlives the call.
        let c = unsafe {
            plant_fmu::fmi2_instantiate(
                c"state_checks".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &*callbacks,
                0,
                1,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate: {}", last_message());
        Fmu {
            c,
            _callbacks: callbacks,
        }
    }

    fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        // SAFETY: a live instance, arrays of `vrs.len()` elements.
        unsafe { plant_fmu::fmi2_set_real(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    fn get_real(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        // SAFETY: a live instance, one value reference, one output.
        let s = unsafe { plant_fmu::fmi2_get_real(self.c, &r, 1, &mut v) };
        assert_eq!(s, fmi2OK, "fmi2GetReal: {}", last_message());
        v
    }

    fn ok(&self, what: &str, s: fmi2Status) {
        assert_eq!(s, fmi2OK, "{what}: {}", last_message());
    }

    /// Set up, initialized, a few steps with torques applied: a state with every part set.
    fn running(&self) {
        // SAFETY: a live instance.
        unsafe {
            self.ok(
                "setup",
                plant_fmu::fmi2_setup_experiment(self.c, 0, 0.0, 0.0, 0, 0.0),
            );
            self.ok("enter", plant_fmu::fmi2_enter_initialization_mode(self.c));
            self.ok(
                "set",
                self.set_real(&[vr::M1, vr::THETA1_START], &[0.09, 0.2]),
            );
            self.ok("exit", plant_fmu::fmi2_exit_initialization_mode(self.c));
            self.ok("set", self.set_real(&[vr::TAU1, vr::TAU2], &[0.01, -0.02]));
            for k in 0..5 {
                let t = f64::from(k) * 1e-3;
                self.ok("step", plant_fmu::fmi2_do_step(self.c, t, 1e-3, 1));
            }
        }
    }

    /// The serialized bytes of the instance's current state.
    fn serialize(&self) -> Vec<u8> {
        let mut s: fmi2FMUstate = ptr::null_mut();
        let mut size = 0usize;
        // SAFETY: a live instance; `s` is its own state; the buffer has `size` bytes.
        unsafe {
            self.ok("get state", plant_fmu::fmi2_get_fmu_state(self.c, &mut s));
            self.ok(
                "size",
                plant_fmu::fmi2_serialized_fmu_state_size(self.c, s, &mut size),
            );
            let mut bytes = vec![0u8; size];
            self.ok(
                "serialize",
                plant_fmu::fmi2_serialize_fmu_state(
                    self.c,
                    s,
                    bytes.as_mut_ptr().cast::<c_char>(),
                    size,
                ),
            );
            self.ok("free", plant_fmu::fmi2_free_fmu_state(self.c, &mut s));
            bytes
        }
    }

    /// `fmi2DeSerializeFMUstate` into a new FMU state, then, on success, `fmi2SetFMUstate`
    /// and free. Returns the status and whether `*FMUstate` was written.
    fn restore(&self, bytes: &[u8]) -> (fmi2Status, bool) {
        let mut s: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live instance, `bytes.len()` readable bytes, a NULL state to allocate.
        unsafe {
            let status = plant_fmu::fmi2_de_serialize_fmu_state(
                self.c,
                bytes.as_ptr().cast::<c_char>(),
                bytes.len(),
                &mut s,
            );
            let written = !s.is_null();
            if status == fmi2OK {
                self.ok("set state", plant_fmu::fmi2_set_fmu_state(self.c, s));
                self.ok("free", plant_fmu::fmi2_free_fmu_state(self.c, &mut s));
            }
            (status, written)
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { plant_fmu::fmi2_free_instance(self.c) };
    }
}

/// Header of the serialized bytes: magic 8, version 4, GUID hash 8, payload length 8.
const HEADER: usize = 28;
/// Start of the model's part in the payload: lifecycle state (1), start time (8), stop time
/// defined (1) and value (8), tolerance defined (1) and value (8), time (8), last successful
/// time (8), terminated (1).
const SIM: usize = 44;

/// Offset in the payload of the plant's `k`-th `f64` (m1 m2 l1 l2 f1 f2 h1 h2 max_step
/// theta1_start … omega2_start tau1 tau2 theta1 … omega2).
fn plant_f64(k: usize) -> usize {
    SIM + 8 * k
}

fn payload(bytes: &[u8]) -> Vec<u8> {
    bytes[HEADER..bytes.len() - 8].to_vec()
}

fn with_f64(bytes: &[u8], at: usize, x: f64) -> Vec<u8> {
    let mut p = payload(bytes);
    p[at..at + 8].copy_from_slice(&x.to_le_bytes());
    frame::<ScaraPlant>(&p)
}

#[test]
fn untampered_state_round_trips_bit_identically() {
    let a = Fmu::new();
    a.running();
    let bytes = a.serialize();
    // The framing helper reproduces the FMU's own bytes, so a re-framed payload is
    // well-formed exactly when the FMU's would be.
    assert_eq!(frame::<ScaraPlant>(&payload(&bytes)), bytes);
    // The documented layout: m1 as set in initialization mode.
    let m1 = f64::from_le_bytes(bytes[HEADER + plant_f64(0)..][..8].try_into().unwrap());
    assert_eq!(m1, 0.09);

    let b = Fmu::new();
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
    let a = Fmu::new();
    a.running();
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
        let b = Fmu::new();
        b.running();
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
        let c = Fmu::new();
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
    let a = Fmu::new();
    a.running();
    let bytes = a.serialize();
    let b = Fmu::new();
    let ok = with_f64(&bytes, plant_f64(8), 1e-9);
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_real(vr::MAX_STEP), 1e-9);
    let c = Fmu::new();
    assert_eq!(c.set_real(&[vr::MAX_STEP], &[1e-9]), fmi2OK);
}
