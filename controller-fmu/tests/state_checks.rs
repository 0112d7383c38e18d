//! A serialized FMU state is checked as `fmi2SetReal`/`fmi2SetInteger` check a value: a
//! well-formed state (right magic, GUID hash, length and checksum) whose payload carries a
//! value that Set refuses (a non-positive `lambda1` or `N`, a negative mass or gain, an
//! out-of-range switch, filter order, `master_delay` or `master_algorithm`, an input beyond
//! ±1e6 rad) is refused by `fmi2DeSerializeFMUstate` with `fmi2Error`, by the same rule (the
//! same bound in the message), and nothing is stored; the untampered bytes still restore and
//! re-serialize bit-identically.
//!
//! The state also carries what the automatic detection of the master's kind knows (the calls
//! of the current point, the call pattern and the lag decided, the warnings given once per
//! run, the predictors): a state restored in another instance, even in the middle of a
//! communication point, continues bit-identically (the same torques, the same statuses, no
//! warning given twice), and a payload whose own part is corrupted (a non-finite number, a
//! flag or code that is none, a negative prediction miss, a kept last step without
//! `master_algorithm = 4`) is refused.
//!
//! Everything goes through the crate's exported C functions. The tampered payloads are built
//! from the documented layout (`docs/design/fmi2-export.md` §9, `fmi2-export/src/fmu_state.rs`),
//! not from the code under test; only the framing (header and checksum) is re-done with
//! `fmi2_export::fmu_state::frame`, itself checked to reproduce the FMU's own bytes.

use fmi2_conformance::direct::{Direct, HEADER, last_message, payload};
use fmi2_conformance::state_checks::{
    Refusal,
    Value::{Integer, Real},
    offset, refused_starting, variable,
};
use fmi2_conformance::take_log_messages;
use fmi2_export::ffi::{fmi2OK, fmi2Status, fmi2Warning};
use fmi2_export::fmu_state::{frame, model_part_offset};
use scara_controller::model::ScaraController;
use scara_controller::variables::{CONTROLLER, vr};
use scara_reference::reference::{Params, solve_held};

// `API`, `fmu()`, `initialized()`, `with_bytes`, and the generic tests
// `the_variables_follow_the_simulation_fields` (theta1, an input and the first settable
// variable, right after the simulation fields; no output such as tau1 stored),
// `untampered_state_round_trips_bit_identically` and
// `a_state_with_a_value_set_refuses_is_refused_by_the_same_rule`
// (fmi2-conformance/src/state_checks.rs).
fmi2_conformance::state_check_tests!(
    controller_fmu,
    model = ScaraController,
    running = running,
    refusals = controller_refusals(),
    model_exchange = true,
);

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

/// Offset in the payload of the variable `name` (the documented layout).
fn at(name: &str) -> usize {
    offset::<ScaraController>(name)
}

/// Values Set refuses, each with the start of the rule as the Set functions state it after
/// "rejected: " (the Integers' descriptions follow their bounds).
fn controller_refusals() -> Vec<Refusal> {
    let description = |name| variable(&CONTROLLER, name).description;
    let master_delay_above = format!("above max = 1 ({}", description("master_delay"));
    let master_delay_below = format!("below min = -1 ({}", description("master_delay"));
    let master_algorithm_above = format!("above max = 4 ({}", description("master_algorithm"));
    let master_algorithm_below = format!("below min = 0 ({}", description("master_algorithm"));
    vec![
        refused_starting("lambda1", Real(0.0), "must be > 0"),
        refused_starting("lambda2", Real(-1.0), "below min = 0.0"),
        refused_starting("N", Real(0.0), "must be > 0"),
        refused_starting("m1", Real(-1.0), "below min = 0.0"),
        refused_starting("Kp1", Real(-0.5), "below min = 0.0"),
        refused_starting("theta1", Real(1e308), "above max = 1000000.0"),
        refused_starting("mode", Integer(3), "above max = 2 (Control law: 1 = IMC"),
        refused_starting("structure", Integer(0), "below min = 1 (IMC realisation"),
        refused_starting("n1", Integer(2), "below min = 3 (IMC filter order"),
        refused_starting("master_delay", Integer(2), &master_delay_above),
        refused_starting("master_delay", Integer(-2), &master_delay_below),
        refused_starting("master_algorithm", Integer(5), &master_algorithm_above),
        refused_starting("master_algorithm", Integer(-1), &master_algorithm_below),
    ]
}

/// The documented layout carries the values set: lambda1 and n2 as set in initialization
/// mode; values the Set path accepts, in a re-framed payload, are accepted too.
#[test]
fn the_payload_carries_the_values_set() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    let lambda1 = HEADER + at("lambda1");
    assert_eq!(
        f64::from_le_bytes(bytes[lambda1..lambda1 + 8].try_into().unwrap()),
        0.02
    );
    let n2 = HEADER + at("n2");
    assert_eq!(i32::from_le_bytes(bytes[n2..n2 + 4].try_into().unwrap()), 4);

    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_real(vr::LAMBDA1), 0.02);
    assert_eq!(b.get_integer(vr::N2), 4);
    let ok = with_bytes(&bytes, at("lambda1"), &0.03f64.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_real(vr::LAMBDA1), 0.03);
    let ok = with_bytes(&bytes, at("mode"), &2i32.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_integer(vr::MODE), 2);
}

/// `lambda1` just above 0 and `n1` at its max are accepted by both paths (the restore path
/// applies no rule of its own beyond the Set functions').
#[test]
fn values_at_the_bounds_are_accepted_by_both_paths() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    let b = fmu();
    let ok = with_bytes(&bytes, at("n1"), &6i32.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_integer(vr::N1), 6);
    let c = fmu();
    assert_eq!(c.set_integer(&[vr::N1], &[6]), fmi2OK);
    // Not initialized: no block is built, so only the per-value rules apply.
    let fresh = c.serialize();
    let tiny = with_bytes(&fresh, at("lambda1"), &1e-300f64.to_le_bytes());
    assert_eq!(b.restore(&tiny), (fmi2OK, true), "{}", last_message());
    assert_eq!(c.set_real(&[vr::LAMBDA1], &[1e-300]), fmi2OK);
}

// ---------------------------------------------------------------------------------------
// The detection state
// ---------------------------------------------------------------------------------------

/// The communication step of the closed loops (the internal reference steps at 0.1 s).
const H: f64 = 0.01;

/// One call of a master on the controller at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    /// Set the angles.
    S,
    /// Read the torques (and `tau_time` if the master reads it).
    G,
    /// Step.
    D,
}

/// What an instance answered: the values read (bits) and the statuses of the steps.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
struct Answers {
    reads: Vec<u64>,
    steps: Vec<fmi2Status>,
}

/// A master driving one or more instances of the controller in lockstep with the plant (the
/// independent reference solver, torques held over each step), plant first: the angles set
/// at `t_k` are the plant's at `t_{k+1}` after the torques read at `t_k` (a staggered master
/// that steps the plant first; `order` is the cycle seen from the controller).
struct Loop {
    x: [f64; 4],
    tau: [f64; 2],
    reads: Vec<u32>,
    k: usize,
}

impl Loop {
    fn new(stamped: bool) -> Loop {
        Loop {
            x: [0.0; 4],
            tau: [0.0; 2],
            reads: if stamped {
                vec![vr::TAU1, vr::TAU2, vr::TAU_TIME]
            } else {
                vec![vr::TAU1, vr::TAU2]
            },
            k: 0,
        }
    }

    /// Runs `ops` on every instance of `fs` (the first one's torques drive the plant; every
    /// instance gets the same angles), recording what each answered.
    fn run(&mut self, fs: &[&Direct<'_>], answers: &mut [Answers], ops: &[Op]) {
        for op in ops {
            match op {
                Op::S => {
                    self.x = solve_held(&Params::default(), self.x, self.tau, H);
                    for f in fs {
                        f.ok(
                            "fmi2SetReal",
                            f.set_real(&[vr::THETA1, vr::THETA2], &[self.x[0], self.x[1]]),
                        );
                    }
                }
                Op::G => {
                    for (i, f) in fs.iter().enumerate() {
                        let v = f.get_reals(&self.reads);
                        if i == 0 {
                            self.tau = [v[0], v[1]];
                        }
                        answers[i].reads.extend(v.iter().map(|x| x.to_bits()));
                    }
                }
                Op::D => {
                    let t = self.k as f64 * H;
                    for (i, f) in fs.iter().enumerate() {
                        answers[i].steps.push(f.do_step(t, H));
                    }
                    self.k += 1;
                }
            }
        }
    }
}

/// `n` cycles of the staggered master's calls on the controller: set, step, read.
fn cycles(n: usize) -> Vec<Op> {
    (0..n).flat_map(|_| [Op::S, Op::D, Op::G]).collect()
}

/// A state taken in the middle of a staggered run, after the master read the torques of the
/// point (a read before the set, pending) and after the angles' response decided "lag 0",
/// restored in a new instance: both continue bit-identically (the same torques and
/// `tau_time`, the same step statuses), and the restored one re-serializes to the same bytes.
/// A copy of the same bytes with the lag switched back to the default (the first detection
/// byte, [`lag_byte`]) continues otherwise, so the comparison tests what the state carries.
#[test]
fn a_restored_state_continues_the_detection_bit_identically() {
    for stamped in [false, true] {
        let a = initialized();
        let mut l = Loop::new(stamped);
        let mut before = [Answers::default()];
        // The initial read, then 14 points: the reference steps at 0.1 s and the angles'
        // response decides at the twelfth point at the latest.
        l.run(&[&a], &mut before, &[Op::G]);
        l.run(&[&a], &mut before, &cycles(14));
        let warned = before[0]
            .steps
            .iter()
            .filter(|&&s| s == fmi2Warning)
            .count();
        assert_eq!(
            warned,
            usize::from(!stamped),
            "stamped {stamped}: the decision warns unless tau_time is read: {:?}",
            before[0].steps
        );
        assert!(
            before[0]
                .steps
                .iter()
                .all(|&s| s == fmi2OK || s == fmi2Warning)
        );
        // Mid-point: the torques of the next point were read, the angles not yet set.
        let bytes = a.serialize();
        let b = fmu();
        assert_eq!(b.restore(&bytes), (fmi2OK, true), "{}", last_message());
        assert_eq!(b.serialize(), bytes, "re-serializes bit-identically");
        let mut p = payload(&bytes);
        assert_eq!(p[lag_byte()], 1, "lag 0 decided");
        p[lag_byte()] = 0;
        let c = fmu();
        assert_eq!(
            c.restore(&frame::<ScaraController>(&p)),
            (fmi2OK, true),
            "{}",
            last_message()
        );
        let mut after = [Answers::default(), Answers::default(), Answers::default()];
        l.run(&[&a, &b, &c], &mut after, &cycles(6));
        assert_eq!(
            after[0], after[1],
            "stamped {stamped}: the restored instance differs"
        );
        assert_ne!(
            after[0].reads, after[2].reads,
            "stamped {stamped}: the lag is not used"
        );
        assert!(
            after[0].steps.iter().all(|&s| s == fmi2OK),
            "stamped {stamped}: no warning is given twice: {:?}",
            after[0].steps
        );
        assert_eq!(a.serialize(), b.serialize());
    }
}

/// The warnings the controller gives once per run are remembered by the state: after the
/// ignored reference (theta1_ref set while reference = 1) and the changed order (Gauss-Seidel,
/// then Jacobi) have been warned about, a restored copy continues without warning again, as
/// the original; a fresh run with the same calls warns again.
#[test]
fn the_warnings_given_once_are_part_of_the_state() {
    // The angles stay zero (and the internal reference steps only at 0.1 s): the torques do
    // not change, so the angles' response never votes and only these two warnings are due.
    let set = |f: &Direct<'_>, k: usize| {
        let r = 0.02 + 1e-3 * k as f64;
        f.ok(
            "fmi2SetReal",
            f.set_real(&[vr::THETA1, vr::THETA2, vr::THETA1_REF], &[0.0, 0.0, r]),
        );
    };
    let read = |f: &Direct<'_>| f.get_reals(&[vr::TAU1, vr::TAU2]);
    // Gauss-Seidel for three points, then Jacobi for two; the statuses of the steps.
    let run = |f: &Direct<'_>, first: usize, gs: usize, jacobi: usize| -> Vec<fmi2Status> {
        let mut statuses = Vec::new();
        for k in first..first + gs + jacobi {
            if k < first + gs {
                set(f, k);
                read(f);
            } else {
                read(f);
                set(f, k);
            }
            statuses.push(f.do_step(k as f64 * 1e-3, 1e-3));
        }
        statuses
    };
    let a = initialized();
    take_log_messages();
    // The first step: the ignored reference; the fourth (the first Jacobi point, the first
    // being unclassified): the changed order.
    assert_eq!(
        run(&a, 0, 3, 2),
        [fmi2Warning, fmi2OK, fmi2OK, fmi2Warning, fmi2OK]
    );
    let warnings: Vec<String> = take_log_messages();
    assert!(
        warnings.iter().any(|m| m.contains("theta1_ref"))
            && warnings.iter().any(|m| m.contains("changed")),
        "{warnings:?}"
    );
    let bytes = a.serialize();
    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true), "{}", last_message());
    // Both: Gauss-Seidel again (another change of order), the reference still set.
    assert_eq!(run(&a, 5, 3, 0), [fmi2OK; 3]);
    assert_eq!(run(&b, 5, 3, 0), [fmi2OK; 3]);
    assert_eq!(a.serialize(), b.serialize());
    // A new run of the same instance warns again.
    let c = initialized();
    assert_eq!(run(&c, 0, 1, 0), [fmi2Warning]);
}

/// The offset in the payload of the controller's own part: after the simulation fields and
/// every stored variable (`fmi2_export::fmu_state`).
fn own_part() -> usize {
    model_part_offset::<ScaraController>()
}

/// The controller's own part as `ScaraController::write_state` lays it out: numbers first
/// (10: the filtered and held references, the held angles, the time, the torques and time of
/// a kept last step; 6: the torques and block input of a read before the angles were set;
/// 1: the prediction miss; 16: the controller's state; 2 × 10: the two predictors), then
/// one-byte fields (4: a last step kept, the angles set, the torques read before and after
/// they were set; the detection's flags, codes and counters; the initialized flag).
const OWN_F64: usize = 10 + 6 + 1 + 16 + 20;
/// The index of the prediction miss among the numbers.
const NOISE: usize = 16;
/// After the one-byte fields, the Model Exchange part (`sampled.rs`): numbers (1: the start
/// time; 9: the outputs held between samples, the torques, their time, the block input and
/// the internal model's outputs), then one flag (the outputs are held).
const ME_F64: usize = 1 + 9;

/// The offset in the payload of the detection's first byte, the lag (1: lag 0, a staggered
/// master), after the four one-byte fields of the point's calls.
fn lag_byte() -> usize {
    own_part() + 8 * OWN_F64 + 4
}

#[test]
fn a_state_with_a_corrupted_detection_part_is_refused() {
    let a = initialized();
    let mut l = Loop::new(false);
    let mut answers = [Answers::default()];
    l.run(&[&a], &mut answers, &[Op::G]);
    l.run(&[&a], &mut answers, &cycles(13));
    // Mid-point: a read before the set is pending.
    let bytes = a.serialize();
    let p = payload(&bytes);
    let own = own_part();
    let bytes_at = own + 8 * OWN_F64;
    assert!(
        p.len() > bytes_at + 4,
        "the payload has the documented layout"
    );
    let refused = |tampered: Vec<u8>, what: &str| {
        initialized().assert_refuses_state(&frame::<ScaraController>(&tampered), what);
    };
    for k in 0..OWN_F64 {
        for x in [f64::NAN, f64::INFINITY] {
            let mut t = p.clone();
            t[own + 8 * k..own + 8 * k + 8].copy_from_slice(&x.to_le_bytes());
            refused(t, &format!("number {k} = {x:?}"));
        }
    }
    let mut t = p.clone();
    t[own + 8 * NOISE..own + 8 * NOISE + 8].copy_from_slice(&(-1e-3f64).to_le_bytes());
    refused(t, "a negative prediction miss");
    // The Model Exchange numbers refuse NaN and infinity too.
    let me_at = p.len() - 8 * ME_F64 - 1;
    for k in 0..ME_F64 {
        for x in [f64::NAN, f64::NEG_INFINITY] {
            let mut t = p.clone();
            t[me_at + 8 * k..me_at + 8 * k + 8].copy_from_slice(&x.to_le_bytes());
            refused(t, &format!("Model Exchange number {k} = {x:?}"));
        }
    }
    // Every one-byte field refuses 0xFF (no flag, call pattern, lag or count is 255), the
    // last byte (the Model Exchange hold flag) too.
    for at in (bytes_at..me_at).chain([p.len() - 1]) {
        let mut t = p.clone();
        t[at] = 0xFF;
        refused(
            t,
            &format!("byte {} of the one-byte fields = 0xFF", at - bytes_at),
        );
    }
    // A kept last step (the first one-byte field) belongs to master_algorithm = 4.
    let mut t = p.clone();
    t[bytes_at] = 1;
    refused(t, "a kept last step with master_algorithm = 0");
    // The untampered payload, re-framed, is accepted.
    let b = fmu();
    assert_eq!(
        b.restore(&frame::<ScaraController>(&p)),
        (fmi2OK, true),
        "{}",
        last_message()
    );
}
