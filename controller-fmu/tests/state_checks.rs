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

use std::ffi::c_char;
use std::ptr;

use controller_fmu::model::ScaraController;
use fmi2_export::ffi::{
    fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2Error, fmi2FMUstate, fmi2OK,
    fmi2Status,
};
use fmi2_export::fmu_state::frame;
use model_description::controller::{CONTROLLER, vr};

/// The last message the FMU logged on this thread since the previous call (through
/// `fmi-sys`'s C variadic logger, as an importer receives it).
fn last_message() -> String {
    fmi2_conformance::take_log_messages()
        .pop()
        .unwrap_or_default()
}

/// One instance of ScaraController, through its C functions.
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
        let guid = std::ffi::CString::new(CONTROLLER.guid).expect("GUID");
        // SAFETY: valid NUL-terminated strings and a callback struct that outlives the call.
        let c = unsafe {
            controller_fmu::fmi2_instantiate(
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
        unsafe { controller_fmu::fmi2_set_real(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        // SAFETY: a live instance, arrays of `vrs.len()` elements.
        unsafe {
            controller_fmu::fmi2_set_integer(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }

    fn get_integer(&self, r: u32) -> i32 {
        let mut v = -1;
        // SAFETY: a live instance, one value reference, one output.
        let s = unsafe { controller_fmu::fmi2_get_integer(self.c, &r, 1, &mut v) };
        assert_eq!(s, fmi2OK, "fmi2GetInteger: {}", last_message());
        v
    }

    fn get_real(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        // SAFETY: a live instance, one value reference, one output.
        let s = unsafe { controller_fmu::fmi2_get_real(self.c, &r, 1, &mut v) };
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
                controller_fmu::fmi2_setup_experiment(self.c, 0, 0.0, 0.0, 0, 0.0),
            );
            self.ok(
                "enter",
                controller_fmu::fmi2_enter_initialization_mode(self.c),
            );
            self.ok("set", self.set_real(&[vr::LAMBDA1, vr::M1], &[0.02, 0.09]));
            self.ok("set", self.set_integer(&[vr::N2], &[4]));
            self.ok(
                "exit",
                controller_fmu::fmi2_exit_initialization_mode(self.c),
            );
            for k in 0..5 {
                let t = f64::from(k) * 1e-3;
                let th = 1e-3 * f64::from(k);
                self.ok("set", self.set_real(&[vr::THETA1, vr::THETA2], &[th, -th]));
                self.ok("step", controller_fmu::fmi2_do_step(self.c, t, 1e-3, 1));
            }
        }
    }

    /// The serialized bytes of the instance's current state.
    fn serialize(&self) -> Vec<u8> {
        let mut s: fmi2FMUstate = ptr::null_mut();
        let mut size = 0usize;
        // SAFETY: a live instance; `s` is its own state; the buffer has `size` bytes.
        unsafe {
            self.ok(
                "get state",
                controller_fmu::fmi2_get_fmu_state(self.c, &mut s),
            );
            self.ok(
                "size",
                controller_fmu::fmi2_serialized_fmu_state_size(self.c, s, &mut size),
            );
            let mut bytes = vec![0u8; size];
            self.ok(
                "serialize",
                controller_fmu::fmi2_serialize_fmu_state(
                    self.c,
                    s,
                    bytes.as_mut_ptr().cast::<c_char>(),
                    size,
                ),
            );
            self.ok("free", controller_fmu::fmi2_free_fmu_state(self.c, &mut s));
            bytes
        }
    }

    /// `fmi2DeSerializeFMUstate` into a new FMU state, then, on success, `fmi2SetFMUstate`
    /// and free. Returns the status and whether `*FMUstate` was written.
    fn restore(&self, bytes: &[u8]) -> (fmi2Status, bool) {
        let mut s: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live instance, `bytes.len()` readable bytes, a NULL state to allocate.
        unsafe {
            let status = controller_fmu::fmi2_de_serialize_fmu_state(
                self.c,
                bytes.as_ptr().cast::<c_char>(),
                bytes.len(),
                &mut s,
            );
            let written = !s.is_null();
            if status == fmi2OK {
                self.ok("set state", controller_fmu::fmi2_set_fmu_state(self.c, s));
                self.ok("free", controller_fmu::fmi2_free_fmu_state(self.c, &mut s));
            }
            (status, written)
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { controller_fmu::fmi2_free_instance(self.c) };
    }
}

/// Header of the serialized bytes: magic 8, version 4, GUID hash 8, payload length 8.
const HEADER: usize = 28;
/// Start of the model's part in the payload: lifecycle state (1), start time (8), stop time
/// defined (1) and value (8), tolerance defined (1) and value (8), time (8), last successful
/// time (8), terminated (1).
const SIM: usize = 44;

/// Offset in the payload of the controller's `k`-th `i32` (mode structure reference n1 n2
/// master_delay).
fn controller_i32(k: usize) -> usize {
    SIM + 4 * k
}

/// Offset in the payload of the controller's `k`-th `f64` (lambda1 lambda2 Tr1 Tr2 Kp1 Ki1
/// Kd1 Kp2 Ki2 Kd2 N m1 m2 l1 l2 f1 f2 h1 h2 step_time step_theta1 step_theta2 theta1
/// theta2 theta1_ref theta2_ref, then the controller's own states).
fn controller_f64(k: usize) -> usize {
    SIM + 4 * 6 + 8 * k
}

fn payload(bytes: &[u8]) -> Vec<u8> {
    bytes[HEADER..bytes.len() - 8].to_vec()
}

fn with_bytes(bytes: &[u8], at: usize, x: &[u8]) -> Vec<u8> {
    let mut p = payload(bytes);
    p[at..at + x.len()].copy_from_slice(x);
    frame::<ScaraController>(&p)
}

#[test]
fn untampered_state_round_trips_bit_identically() {
    let a = Fmu::new();
    a.running();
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

    let b = Fmu::new();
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
    let a = Fmu::new();
    a.running();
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
        let b = Fmu::new();
        b.running();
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
        let c = Fmu::new();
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
    let a = Fmu::new();
    a.running();
    let bytes = a.serialize();
    let b = Fmu::new();
    let ok = with_bytes(&bytes, controller_i32(3), &6i32.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_integer(vr::N1), 6);
    let c = Fmu::new();
    assert_eq!(c.set_integer(&[vr::N1], &[6]), fmi2OK);
    // Not initialized: no block is built, so only the per-value rules apply.
    let fresh = c.serialize();
    let tiny = with_bytes(&fresh, controller_f64(0), &1e-300f64.to_le_bytes());
    assert_eq!(b.restore(&tiny), (fmi2OK, true), "{}", last_message());
    assert_eq!(c.set_real(&[vr::LAMBDA1], &[1e-300]), fmi2OK);
}
