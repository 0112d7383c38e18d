//! FMI 2.0 call-sequence fuzzing of ScaraPlant through its exported C functions
//! (`fmi2-conformance`): random sequences of every `fmi2*` call with random and hostile
//! arguments, each answer checked against an independent oracle of the FMI 2.0 state table
//! and the documented rules; plus hand-written regression sequences for each rule (also the
//! seeds of the cargo-fuzz target `plant_calls`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p plant-fmu --test call_sequences`.
//! Seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p plant-fmu --test call_sequences` rewrites
//! `fuzz/corpus/plant_calls/`.
//! Replay a fuzz artifact: `cargo xtask fuzz --replay <file>`; the generator's coverage:
//! `cargo xtask fuzz --coverage`.

use std::path::PathBuf;

use fmi2_conformance::harness::{self, Sequence};
use fmi2_conformance::input::{Call, Inst, StatusFn, Ty};
use fmi2_conformance::sequences::{check, get, init, reset, set_real, step};
use fmi2_conformance::{Fmi2Api, Options, api, run_bytes};
use proptest::collection::vec;
use proptest::prelude::*;
use scara_plant::variables::{PLANT, vr};

const A: Inst = Inst::A;

fn fmu() -> Fmi2Api {
    api!(plant_fmu)
}

/// Strict: no known issue of ScaraPlant is open.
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
        if let Err(f) = run_bytes(&fmu(), &PLANT, &data, &options()) {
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

/// The plant's own rules: (name, calls, substrings that must appear in the trace, in order).
fn plant_sequences() -> Vec<Sequence> {
    vec![
        (
            "plant_huge_torque_discards",
            vec![
                init(A, true),
                set_real(A, &[(vr::TAU1, 1e300)]),
                step(A, 1e-3),
                status(StatusFn::Boolean, 3),
                status(StatusFn::Real, 2),
                get(Ty::Real, &[vr::THETA1, vr::OMEGA1, vr::X, vr::Y]),
                step(A, 1e-3),
                reset(A),
                init(A, true),
                set_real(A, &[(vr::TAU1, 1e300)]),
                step(A, 1e-3),
                Call::Terminate { inst: A },
                check(A),
            ],
            vec![
                "fmi2DoStep(slot Some(0), t 0.0, h 0.001, false) -> Discard",
                "fmi2GetBooleanStatus(slot Some(0), kind 3, value ptr) -> OK",
                "fmi2DoStep(slot Some(0), t 0.0, h 0.001, false) -> Error",
                "fmi2Terminate(slot Some(0)) -> OK",
            ],
        ),
        (
            "plant_too_many_substeps",
            vec![
                set_real(A, &[(vr::MAX_STEP, 1e-9)]),
                init(A, false),
                step(A, 0.01),
                reset(A),
                set_real(A, &[(vr::MAX_STEP, 1.0)]),
                init(A, false),
                step(A, 1.0),
                check(A),
            ],
            vec!["h 0.01, false) -> Error", "h 1.0, false) -> OK"],
        ),
        (
            "plant_singular_mass_matrix",
            vec![
                set_real(A, &[(vr::L1, 0.0), (vr::H1, 0.0)]),
                init(A, false),
                get(Ty::Real, &[vr::THETA1]),
                check(A),
            ],
            vec!["fmi2ExitInitializationMode(slot Some(0)) -> Error"],
        ),
        (
            "plant_overflowing_output",
            vec![
                set_real(A, &[(vr::L1, 1e308)]),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Real, &[vr::Y]),
                get(Ty::Real, &[vr::L1]),
                check(A),
            ],
            vec![
                "fmi2GetReal(slot Some(0), vr [15], nvr 1, values buffer) -> Error",
                "fmi2Reset(slot Some(0)) -> OK",
            ],
        ),
        (
            "plant_parameter_bounds",
            vec![
                set_real(A, &[(vr::MAX_STEP, 2.0)]),
                reset(A),
                set_real(A, &[(vr::MAX_STEP, 0.0)]),
                reset(A),
                set_real(A, &[(vr::M1, -1.0)]),
                reset(A),
                set_real(
                    A,
                    &[
                        (vr::THETA1_START, 1.0),
                        (vr::OMEGA2_START, -2.0),
                        (vr::M2, 0.1),
                    ],
                ),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Real, &[vr::THETA1, vr::OMEGA2, vr::THETA1_START]),
                set_real(A, &[(vr::TAU2, 0.05)]),
                Call::ExitInitializationMode { inst: A },
                step(A, 0.01),
                get(Ty::Real, &[vr::THETA1, vr::M2, vr::TAU2]),
                check(A),
            ],
            vec![
                "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK", "-> OK",
            ],
        ),
    ]
}

fn all_sequences() -> Vec<Sequence> {
    harness::with_generic(&PLANT, plant_sequences())
}

#[test]
fn regression_sequences() {
    harness::check_regressions(&fmu(), &PLANT, &options(), &all_sequences());
}

/// The committed seed corpus of the fuzz target is exactly the regression sequences.
#[test]
fn fuzz_seeds_are_current() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/plant_calls");
    harness::check_fuzz_seeds(&dir, &all_sequences(), "plant-fmu");
}

/// The committed seeds, decoded as the fuzz target decodes its input, pass the oracle; with
/// `FMI2_REPLAY=<file>` also that fuzz artifact, its decoded calls and trace printed:
/// `cargo xtask fuzz --replay fuzz/artifacts/plant_calls/<file>`.
#[test]
fn replay() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/plant_calls");
    harness::replay(&fmu(), &PLANT, &options(), &dir);
}

/// Over 300 pseudo-random sequences every function is called and answers (other than with
/// an error, where it can) and the oracle agrees; `cargo xtask fuzz --coverage` prints the
/// histogram of the answers.
#[test]
fn coverage() {
    harness::check_coverage(&fmu(), &PLANT, &options());
}
