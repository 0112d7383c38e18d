//! The generic FMI 2.0 conformance suite of `fmi2-conformance`, run on the shared toy model:
//! random call sequences of every `fmi2*` function with hostile arguments, the generic
//! regression sequences and the toy's own (its documented rules), each answer checked
//! against the independent oracle with the generic rules
//! (`fmi2_conformance::call_sequence_tests!`, fmi2-conformance/src/scaffold.rs).
//!
//! The toy has no cargo-fuzz target; its seed corpus (the same sequences as bytes, kept
//! current by `fuzz_seeds_are_current`) is `fmi2-toy/tests/corpus/`:
//! `UPDATE_FUZZ_SEEDS=1 cargo test -p fmi2-toy --test call_sequences` rewrites it.

use fmi2_conformance::Options;
use fmi2_conformance::harness::Sequence;
use fmi2_conformance::input::{
    BytesArg, Call, Inst, InstantiateArgs, MeCall, NxArg, SizeArg, SlotArg, StateRef, StatesArg,
    TimeArg, Ty,
};
use fmi2_conformance::oracle::{Abstract, Expect, ModelRules, Value};
use fmi2_conformance::sequences::{
    check, get, init, instantiate_me, me, me_continuous_time_mode, me_event_mode, reset, set_int,
    set_real, step,
};
use fmi2_toy::{DISCARD_INPUT, vr};
use model_description::ModelInfo;

const A: Inst = Inst::A;

fmi2_conformance::call_sequence_tests!(
    fmi2_toy,
    info = &fmi2_toy::TOY,
    fuzz_target = "toy_calls",
    model_exchange = true,
    options = Options {
        rules: &ToyRules,
        ..Options::default()
    },
    sequences = toy_sequences(),
    seed_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/corpus"),
);

/// What the toy's documentation (`fmi2-toy/src/lib.rs`) adds to the generic rules.
#[derive(Debug)]
struct ToyRules;

impl ModelRules for ToyRules {
    /// ExitInitializationMode refuses exactly `k = 0` (the table bounds `k` to [0, 100]).
    fn exit_init(&self, info: &ModelInfo, a: &Abstract) -> Expect {
        match a.real(info, "k") {
            Some(k) if k > 0.0 => Expect::OK,
            Some(_) => Expect::ERROR,
            None => Expect::OK.or(Expect::ERROR),
        }
    }

    /// A step succeeds, or discards when the state would not be finite; it is never an
    /// Error (the toy has no step limit).
    fn step(&self, _info: &ModelInfo, _a: &Abstract, _h: f64) -> Option<(Expect, bool)> {
        Some((Expect::OK.or(Expect::DISCARD), false))
    }

    /// Model Exchange: `der(x) = u - k x` (0 with `hold`) is refused exactly when it is not
    /// finite.
    fn derivatives(&self, info: &ModelInfo, a: &Abstract) -> Expect {
        match self.expected_derivatives(info, a) {
            Some(d) if d[0].is_finite() => Expect::OK,
            Some(_) => Expect::ERROR,
            None => Expect::OK.or(Expect::ERROR),
        }
    }

    /// Model Exchange: the documented right-hand side from the oracle's own values: `u`, `k`
    /// and `hold` as set (or their start values), `x` as last set by
    /// `fmi2SetContinuousStates` or, before that, 0 (the toy starts at rest and `x` changes
    /// only through DoStep, which an ME instance never takes).
    fn expected_derivatives(&self, info: &ModelInfo, a: &Abstract) -> Option<Vec<f64>> {
        let (Some(u), Some(k)) = (a.real(info, "u"), a.real(info, "k")) else {
            return None;
        };
        let hold = match a.value(info, "hold")? {
            Value::Bool(b) => b,
            _ => return None,
        };
        let x = a
            .states
            .as_ref()
            .map_or(Some(0.0), |x| x.first().copied())?;
        Some(vec![if hold { 0.0 } else { u - k * x }])
    }
}

/// The toy's documented rules: (name, calls, substrings that must appear in the trace, in
/// order).
fn toy_sequences() -> Vec<Sequence> {
    let ct = |i| me_continuous_time_mode(i);
    let x = NxArg::Exact;
    let completed = MeCall::CompletedIntegratorStep {
        no_set_prior: true,
        null_enter: false,
        null_terminate: false,
    };
    let states = |v: f64| MeCall::SetContinuousStates {
        nx: x,
        values: StatesArg::Fill(v),
        null: false,
    };
    vec![
        (
            "toy_model_exchange_refusals",
            [
                vec![instantiate_me(A), set_real(A, &[(vr::U, 0.5)])],
                ct(A),
                vec![
                    me(A, states(0.25)),
                    // der(x) = u - k x = 0.5 - 2 * 0.25 = 0 (checked bit for bit by the rules).
                    me(A, MeCall::GetDerivatives { nx: x, null: false }),
                    me(A, MeCall::SetTime(TimeArg::Abs(0.1))),
                    me(A, completed),
                    me(A, MeCall::SetTime(TimeArg::Abs(0.05))),
                ],
                ct(A),
                vec![me(A, states(f64::NAN))],
                ct(A),
                vec![me(
                    A,
                    MeCall::SetContinuousStates {
                        nx: NxArg::Plus(0),
                        values: StatesArg::Current,
                        null: false,
                    },
                )],
                me_event_mode(A),
                vec![step(A, 1e-3), reset(A), init(A, false)],
                vec![
                    me(A, MeCall::EnterEventMode),
                    Call::Instantiate {
                        slot: Inst::B,
                        args: InstantiateArgs::NORMAL,
                    },
                    init(Inst::B, false),
                ],
                vec![me(Inst::B, MeCall::SetTime(TimeArg::Abs(0.0))), check(A)],
            ]
            .concat(),
            vec![
                "fmu_type: ModelExchange, guid: Correct, resource: Good, callbacks: Normal, \
                 visible: false, logging_on: false }) -> instance",
                "fmi2SetContinuousStates(slot Some(0), [0.25], nx 1) -> OK",
                "fmi2GetDerivatives(slot Some(0), buffer, n 1) -> OK",
                "fmi2SetTime(slot Some(0), 0.05) -> Error",
                "fmi2SetContinuousStates(slot Some(0), [NaN], nx 1) -> Error",
                "fmi2SetContinuousStates(slot Some(0), [0.0, 0.0], nx 2) -> Error",
                "fmi2DoStep(slot Some(0), t 0.0, h 0.001, false) -> Error",
                "fmi2EnterEventMode(slot Some(0)) -> OK",
                "fmi2SetTime(slot Some(1), 0.0) -> Error",
            ],
        ),
        (
            "toy_model_exchange_state_just_before_the_last_step",
            [
                vec![instantiate_me(A)],
                ct(A),
                vec![
                    me(A, MeCall::SetTime(TimeArg::Abs(1.0))),
                    me(A, completed),
                    // Within the time tolerance before the completed step: accepted, and the
                    // state taken there must restore.
                    me(A, MeCall::SetTime(TimeArg::Rel(-5e-10))),
                    Call::GetFmuState {
                        inst: A,
                        slot: SlotArg::Holding(StateRef::Null),
                    },
                    Call::SerializeFmuState {
                        inst: A,
                        state: StateRef::Live(0),
                        size: SizeArg::Exact,
                        null_bytes: false,
                    },
                    Call::DeSerializeFmuState {
                        inst: A,
                        bytes: BytesArg::Valid(1),
                        slot: SlotArg::Holding(StateRef::Null),
                    },
                    check(A),
                ],
            ]
            .concat(),
            vec!["fmi2SetTime(slot Some(0), 0.9999999995) -> OK"],
        ),
        (
            "toy_zero_decay_rate_is_refused_at_exit",
            vec![
                set_real(A, &[(vr::K, 0.0)]),
                init(A, false),
                reset(A),
                set_real(A, &[(vr::K, 100.0)]),
                init(A, false),
                step(A, 1e-3),
                check(A),
            ],
            vec![
                "fmi2ExitInitializationMode(slot Some(0)) -> Error",
                "fmi2ExitInitializationMode(slot Some(0)) -> OK",
                "h 0.001, false) -> OK",
            ],
        ),
        (
            "toy_own_rule_and_bounds",
            vec![
                set_real(A, &[(vr::G, -1.5)]),
                reset(A),
                set_real(A, &[(vr::V, 10.5)]),
                reset(A),
                set_int(&[(vr::MODE, 3)]),
                reset(A),
                set_int(&[(vr::N, 5), (vr::MODE, 2)]),
                set_real(A, &[(vr::G, -1.0), (vr::V, -10.0)]),
                init(A, true),
                set_real(A, &[(vr::G, 6.5)]),
                step(A, 1e-2),
                get(Ty::Real, &[vr::Y, vr::Z, vr::C]),
                check(A),
            ],
            vec![
                "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK", "-> OK", "-> OK",
            ],
        ),
        (
            "toy_divergence_discards",
            vec![
                init(A, true),
                set_real(A, &[(vr::U, DISCARD_INPUT)]),
                step(A, 1e-3),
                Call::Terminate { inst: A },
                check(A),
            ],
            vec![
                "fmi2DoStep(slot Some(0), t 0.0, h 0.001, false) -> Discard",
                "fmi2Terminate(slot Some(0)) -> OK",
            ],
        ),
        (
            "toy_overflowing_state_discards",
            vec![
                init(A, false),
                set_real(A, &[(vr::U, 1e300)]),
                step(A, 1e300),
                reset(A),
                init(A, false),
                step(A, 1.0),
                check(A),
            ],
            vec!["h 1e300, false) -> Discard", "h 1.0, false) -> OK"],
        ),
    ]
}
