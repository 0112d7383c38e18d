//! FMI 2.0 call-sequence fuzzing of ScaraTrajectory through its exported C functions
//! (`fmi2-conformance`): random sequences of every `fmi2*` call with random and hostile
//! arguments, each answer checked against the oracle's generic rules of the FMI 2.0 state
//! table; plus the generic regression sequences (also the seeds of the cargo-fuzz target
//! `trajectory_calls`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p trajectory-fmu --test call_sequences`.
//! Seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p trajectory-fmu --test call_sequences` rewrites
//! `fuzz/corpus/trajectory_calls/`.

fmi2_conformance::call_sequence_tests!(
    trajectory_fmu,
    info = &scara_trajectory::variables::TRAJECTORY,
    fuzz_target = "trajectory_calls",
    model_exchange = true,
);
