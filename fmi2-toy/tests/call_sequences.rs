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
use fmi2_conformance::input::{Call, Inst, Ty};
use fmi2_conformance::oracle::{Abstract, Expect, ModelRules};
use fmi2_conformance::sequences::{check, get, init, reset, set_int, set_real, step};
use fmi2_toy::{DISCARD_INPUT, vr};
use model_description::ModelInfo;

const A: Inst = Inst::A;

fmi2_conformance::call_sequence_tests!(
    fmi2_toy,
    info = &fmi2_toy::TOY,
    fuzz_target = "toy_calls",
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
}

/// The toy's documented rules: (name, calls, substrings that must appear in the trace, in
/// order).
fn toy_sequences() -> Vec<Sequence> {
    vec![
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
