//! FMI 2.0 call-sequence fuzzing of ScaraController through its exported C functions
//! (`fmi2-conformance`): random sequences of every `fmi2*` call with random and hostile
//! arguments, each answer checked against an independent oracle of the FMI 2.0 state table
//! and the documented rules; plus hand-written regression sequences for each rule (also the
//! seeds of the cargo-fuzz target `controller_calls`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p controller-fmu --test call_sequences`.
//! Seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p controller-fmu --test call_sequences` rewrites
//! `fuzz/corpus/controller_calls/`.
//! The tests `random_call_sequences`, `regression_sequences`, `fuzz_seeds_are_current`,
//! `replay` and `coverage` are `fmi2_conformance::call_sequence_tests!`
//! (`fmi2-conformance/src/scaffold.rs`); this file holds the FMU's own regression sequences and
//! passes its numerics rules (`tests/rules/mod.rs`).
//! Replay a fuzz artifact: `cargo xtask fuzz --replay <file>`; the generator's coverage:
//! `cargo xtask fuzz --coverage`.

use fmi2_conformance::Options;
use fmi2_conformance::harness::Sequence;
use fmi2_conformance::input::{Call, Inst, StatusFn, Ty};
use fmi2_conformance::sequences::{check, get, init, reset, set_int, set_real, step};
use scara_controller::variables::vr;

const A: Inst = Inst::A;

// `pub`: the rules are also the fuzz target's (`#[path]`), so their items are `pub`.
pub mod rules;

// Strict: no known issue is tolerated. The numerics rules are those its README documents
// (`tests/rules/mod.rs`, shared with the fuzz target).
fmi2_conformance::call_sequence_tests!(
    controller_fmu,
    options = Options {
        rules: &rules::ControllerRules,
        ..Options::default()
    },
    sequences = controller_sequences(),
);

fn status(which: StatusFn, kind: u32) -> Call {
    Call::GetStatus {
        inst: A,
        which,
        kind,
        null_value: false,
    }
}

/// The controller's own rules: (name, calls, substrings that must appear in the trace, in
/// order).
fn controller_sequences() -> Vec<Sequence> {
    vec![
        (
            "controller_positive_parameters",
            vec![
                set_real(A, &[(vr::LAMBDA1, 0.0)]),
                reset(A),
                set_real(A, &[(vr::N, 0.0)]),
                reset(A),
                set_real(A, &[(vr::LAMBDA2, -1.0)]),
                reset(A),
                set_int(&[(vr::N1, 2)]),
                reset(A),
                set_int(&[(vr::N2, 7)]),
                reset(A),
                set_int(&[(vr::MODE, 3)]),
                reset(A),
                set_real(A, &[(vr::LAMBDA1, 0.02), (vr::N, 50.0)]),
                set_int(&[(vr::N1, 6), (vr::STRUCTURE, 2)]),
                init(A, true),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1, vr::TAU2, vr::MODEL_THETA1]),
                get(Ty::Integer, &[vr::N1, vr::MODE, vr::STRUCTURE]),
                check(A),
            ],
            vec![
                "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK",
                "-> Error", "-> OK", "-> Error", "-> OK", "-> OK", "-> OK",
            ],
        ),
        (
            "controller_singular_nominal_model",
            vec![
                set_real(A, &[(vr::L1, 0.0), (vr::H1, 0.0)]),
                init(A, false),
                get(Ty::Real, &[vr::TAU1]),
                check(A),
            ],
            vec!["fmi2ExitInitializationMode(slot Some(0)) -> Error"],
        ),
        (
            "controller_input_bounds",
            vec![
                init(A, false),
                set_real(A, &[(vr::THETA1, 1e7)]),
                reset(A),
                init(A, false),
                set_real(A, &[(vr::THETA1, 1e6), (vr::THETA2, -1e6)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                step(A, 1e-3),
                check(A),
            ],
            vec![
                "[(1, Real(10000000.0))], nvr 1, values array) -> Error",
                "nvr 2, values array) -> OK",
            ],
        ),
        (
            "controller_pid_external_reference",
            vec![
                set_int(&[(vr::MODE, 2), (vr::REFERENCE, 2)]),
                set_real(A, &[(vr::THETA1_REF, 0.5), (vr::KP1, 2.0)]),
                init(A, true),
                set_real(A, &[(vr::THETA1, 0.1), (vr::THETA2_REF, -0.2)]),
                get(
                    Ty::Real,
                    &[vr::TAU1, vr::THETA1_REF_FILTERED, vr::TR1_EFFECTIVE],
                ),
                step(A, 0.01),
                step(A, 0.5),
                status(StatusFn::Real, 2),
                Call::Terminate { inst: A },
                check(A),
            ],
            vec!["h 0.5, false) -> OK", "fmi2Terminate(slot Some(0)) -> OK"],
        ),
    ]
}
