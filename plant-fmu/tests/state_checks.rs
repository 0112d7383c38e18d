//! A serialized FMU state is checked as `fmi2SetReal` checks a value: a well-formed state
//! (right magic, GUID hash, length and checksum) whose payload carries a parameter that
//! `fmi2SetReal` refuses is refused by `fmi2DeSerializeFMUstate` with `fmi2Error`, by the
//! same rule (the same bound in the message), and nothing is stored; the untampered bytes
//! still restore and re-serialize bit-identically.
//!
//! The state also carries the torques the plant was given at the last step with their time
//! stamp (`tau_time`), which it holds over the next step when the stamps say the new ones
//! come one step early (`scara-plant/src/stamp.rs`): a restored state continues
//! bit-identically, and a payload whose own part is corrupted (a non-finite number, a flag
//! that is none) is refused. The stamps themselves are checked against what the plant
//! documents: torques stamped with the step's end give the run of the same torques one step
//! later, torques stamped with the step's start the run without stamps.
//!
//! Everything goes through the crate's exported C functions. The tampered payloads are built
//! from the documented layout (`docs/design/fmi2-export.md` §9, `fmi2-export/src/fmu_state.rs`),
//! not from the code under test; only the framing (header and checksum) is re-done with
//! `fmi2_export::fmu_state::frame`, itself checked to reproduce the FMU's own bytes.

use fmi2_conformance::direct::{Direct, HEADER, last_message, payload};
use fmi2_conformance::state_checks::{Refusal, Value::Real, offset, refused};
use fmi2_export::ffi::fmi2OK;
use fmi2_export::fmu_state::{frame, model_part_offset};
use scara_plant::model::ScaraPlant;
use scara_plant::variables::vr;

// `API`, `fmu()`, `initialized()`, `with_bytes`, and the generic tests
// `the_variables_follow_the_simulation_fields` (tau1, the first settable variable, right after
// the simulation fields; no output stored), `untampered_state_round_trips_bit_identically` and
// `a_state_with_a_value_set_refuses_is_refused_by_the_same_rule`
// (fmi2-conformance/src/state_checks.rs).
fmi2_conformance::state_check_tests!(
    plant_fmu,
    model = ScaraPlant,
    running = running,
    refusals = plant_refusals(),
    model_exchange = true,
);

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

/// Values `fmi2SetReal` refuses, each with the rule as it states it after "rejected: ".
fn plant_refusals() -> Vec<Refusal> {
    vec![
        refused("m1", Real(-1.0), "below min = 0.0"),
        refused("h2", Real(-1e-3), "below min = 0.0"),
        refused("max_step", Real(1e-12), "below min = 1e-9"),
        refused("max_step", Real(2.0), "above max = 1.0"),
        refused("theta1_start", Real(f64::INFINITY), "not a finite number"),
    ]
}

/// The documented layout carries the values set: m1 as set in initialization mode; a value
/// `fmi2SetReal` accepts (m1 = 0.1 > min) in a re-framed payload is accepted too.
#[test]
fn the_payload_carries_the_values_set() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    let m1 = f64::from_le_bytes(
        bytes[HEADER + offset::<ScaraPlant>("m1")..][..8]
            .try_into()
            .unwrap(),
    );
    assert_eq!(m1, 0.09);
    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true));
    assert_eq!(b.get_real(vr::M1), 0.09);
    let ok = with_bytes(&bytes, offset::<ScaraPlant>("m1"), &0.1f64.to_le_bytes());
    assert_eq!(b.restore(&ok), (fmi2OK, true));
    assert_eq!(b.get_real(vr::M1), 0.1);
}

/// The same bound, just inside: accepted by both paths (the restore path applies no rule of
/// its own beyond fmi2SetReal's).
#[test]
fn the_bound_itself_is_accepted_by_both_paths() {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    let b = fmu();
    let ok = with_bytes(
        &bytes,
        offset::<ScaraPlant>("max_step"),
        &1e-9f64.to_le_bytes(),
    );
    assert_eq!(b.restore(&ok), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.get_real(vr::MAX_STEP), 1e-9);
    let c = fmu();
    assert_eq!(c.set_real(&[vr::MAX_STEP], &[1e-9]), fmi2OK);
}

// ---------------------------------------------------------------------------------------
// The stamped torques
// ---------------------------------------------------------------------------------------

const H: f64 = 1e-3;

/// The torques a master hands over at the point `k` (large enough to move the arm visibly).
fn torques(k: usize) -> [f64; 2] {
    let x = 0.05 * (k as f64 * 0.7).sin() + 0.02;
    [x, -0.5 * x]
}

/// How the torques are stamped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stamp {
    /// `tau_time` never set.
    None,
    /// With the point they belong to, the step's start `t_k`.
    Start,
    /// With the step's end `t_{k+1}` (a staggered master that steps the controller first).
    End,
}

/// Points `first..first + n`: at each, set `tau(k)` (with the stamp), step, read the angles
/// and rates (bits), in order.
fn run(
    f: &Direct<'_>,
    first: usize,
    n: usize,
    stamp: Stamp,
    tau: impl Fn(usize) -> [f64; 2],
) -> Vec<u64> {
    let mut out = Vec::new();
    for k in first..first + n {
        let [t1, t2] = tau(k);
        let s = match stamp {
            Stamp::None => f.set_real(&[vr::TAU1, vr::TAU2], &[t1, t2]),
            Stamp::Start => {
                f.set_real(&[vr::TAU1, vr::TAU2, vr::TAU_TIME], &[t1, t2, k as f64 * H])
            }
            Stamp::End => f.set_real(
                &[vr::TAU1, vr::TAU2, vr::TAU_TIME],
                &[t1, t2, (k + 1) as f64 * H],
            ),
        };
        f.ok("fmi2SetReal", s);
        f.step(k as f64 * H, H);
        let v = f.get_reals(&[vr::THETA1, vr::THETA2, vr::OMEGA1, vr::OMEGA2]);
        out.extend(v.iter().map(|x| x.to_bits()));
    }
    out
}

/// The torques of the point before (zero before the first: what was set at initialization).
fn one_step_later(k: usize) -> [f64; 2] {
    if k == 0 { [0.0; 2] } else { torques(k - 1) }
}

#[test]
fn torques_stamped_with_the_steps_end_are_held_one_step_later() {
    let end = run(&initialized(), 0, 20, Stamp::End, torques);
    let later = run(&initialized(), 0, 20, Stamp::None, one_step_later);
    assert_eq!(
        end, later,
        "stamped t + h: the run of the torques one step later"
    );
    let start = run(&initialized(), 0, 20, Stamp::Start, torques);
    let plain = run(&initialized(), 0, 20, Stamp::None, torques);
    assert_eq!(start, plain, "stamped t: the run without stamps");
    assert_ne!(end, plain, "the torques matter");
}

/// A state taken while the plant holds torques one step (stamped with the step's end)
/// restores in a new instance, which continues bit-identically; the same bytes with the held
/// torque changed continue otherwise (the state carries the held torque, and it is used).
#[test]
fn a_restored_state_continues_with_the_held_torques() {
    let a = initialized();
    run(&a, 0, 5, Stamp::End, torques);
    let bytes = a.serialize();
    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true), "{}", last_message());
    assert_eq!(b.serialize(), bytes);
    let mut p = payload(&bytes);
    let at = own_part() + 8 * 4;
    let held = f64::from_le_bytes(p[at..at + 8].try_into().unwrap());
    assert_eq!(held, torques(4)[0], "the previous tau1 follows the state");
    p[at..at + 8].copy_from_slice(&(held + 0.01).to_le_bytes());
    let c = fmu();
    assert_eq!(
        c.restore(&frame::<ScaraPlant>(&p)),
        (fmi2OK, true),
        "{}",
        last_message()
    );
    let ra = run(&a, 5, 5, Stamp::End, torques);
    let rb = run(&b, 5, 5, Stamp::End, torques);
    let rc = run(&c, 5, 5, Stamp::End, torques);
    assert_eq!(ra, rb, "the restored instance differs");
    assert_ne!(ra, rc, "the held torque is not used");
    assert_eq!(a.serialize(), b.serialize());
}

/// The offset in the payload of the plant's own part: after the simulation fields and every
/// stored variable (`fmi2_export::fmu_state`).
fn own_part() -> usize {
    model_part_offset::<ScaraPlant>()
}

/// The plant's own part as `ScaraPlant::write_state` lays it out: 8 numbers (the state
/// `θ1, θ2, ω1, ω2`; the torques given at the last step, their stamp; the start of the first
/// step that held torques over), then 3 flags (held torques seen, its message pending,
/// initialized).
const OWN_F64: usize = 8;
const OWN_FLAGS: usize = 3;

#[test]
fn a_state_with_a_corrupted_own_part_is_refused() {
    let a = initialized();
    run(&a, 0, 5, Stamp::End, torques);
    let p = payload(&a.serialize());
    let own = own_part();
    assert_eq!(
        p.len(),
        own + 8 * OWN_F64 + OWN_FLAGS,
        "the documented layout"
    );
    let refused = |tampered: Vec<u8>, what: &str| {
        initialized().assert_refuses_state(&frame::<ScaraPlant>(&tampered), what);
    };
    for k in 0..OWN_F64 {
        for x in [f64::NAN, f64::NEG_INFINITY] {
            let mut t = p.clone();
            t[own + 8 * k..own + 8 * k + 8].copy_from_slice(&x.to_le_bytes());
            refused(t, &format!("number {k} = {x:?}"));
        }
    }
    for k in 0..OWN_FLAGS {
        let mut t = p.clone();
        t[own + 8 * OWN_F64 + k] = 2;
        refused(t, &format!("flag {k} = 2"));
    }
}
