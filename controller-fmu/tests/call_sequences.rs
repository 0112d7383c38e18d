//! FMI 2.0 call-sequence fuzzing of ScaraController through its exported C functions
//! (`fmi2-conformance`): random sequences of every `fmi2*` call with random and hostile
//! arguments, each answer checked against an independent oracle of the FMI 2.0 state table
//! and the documented rules; plus hand-written regression sequences for each rule (also the
//! seeds of the cargo-fuzz target `controller_calls`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p controller-fmu --test call_sequences`.
//! Seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p controller-fmu --test call_sequences` rewrites
//! `fuzz/corpus/controller_calls/`.
//! Replay a fuzz artifact: `cargo xtask fuzz --replay <file>`; the generator's coverage:
//! `cargo xtask fuzz --coverage`.

use std::path::PathBuf;

use fmi2_conformance::harness::{self, Sequence};
use fmi2_conformance::input::{Call, Inst, StatusFn, Ty};
use fmi2_conformance::sequences::{check, get, init, reset, set_int, set_real, step};
use fmi2_conformance::{Fmi2Api, Options, api, run_bytes};
use proptest::collection::vec;
use proptest::prelude::*;
use scara_controller::variables::{CONTROLLER, vr};

const A: Inst = Inst::A;

fn fmu() -> Fmi2Api {
    api!(controller_fmu)
}

/// Strict: no known issue is tolerated.
fn options() -> Options {
    Options::default()
}

proptest! {
    // 256 cases by default (PROPTEST_CASES overrides); failures are not persisted: the
    // regression sequences below are the committed record.
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_call_sequences(data in vec(any::<u8>(), 0..1024)) {
        if let Err(f) = run_bytes(&fmu(), &CONTROLLER, &data, &options()) {
            prop_assert!(false, "{}", f);
        }
    }
}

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

fn all_sequences() -> Vec<Sequence> {
    harness::with_generic(&CONTROLLER, controller_sequences())
}

#[test]
fn regression_sequences() {
    harness::check_regressions(&fmu(), &CONTROLLER, &options(), &all_sequences());
}

/// The committed seed corpus of the fuzz target is exactly the regression sequences.
#[test]
fn fuzz_seeds_are_current() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/controller_calls");
    harness::check_fuzz_seeds(&dir, &all_sequences(), "controller-fmu");
}

/// The committed seeds, decoded as the fuzz target decodes its input, pass the oracle; with
/// `FMI2_REPLAY=<file>` also that fuzz artifact, its decoded calls and trace printed:
/// `cargo xtask fuzz --replay fuzz/artifacts/controller_calls/<file>`.
#[test]
fn replay() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/controller_calls");
    harness::replay(&fmu(), &CONTROLLER, &options(), &dir);
}

/// Over 300 pseudo-random sequences every function is called and answers (other than with
/// an error, where it can) and the oracle agrees; `cargo xtask fuzz --coverage` prints the
/// histogram of the answers.
#[test]
fn coverage() {
    harness::check_coverage(&fmu(), &CONTROLLER, &options());
}
