//! FMI 3.0 call-sequence fuzzing of ScaraTrajectory through its exported `fmi3*` functions
//! (`fmi2_conformance::fmi3`): random sequences of every FMI 3.0 call with hostile arguments
//! on Co-Simulation and Model Exchange instances, each answer checked against the independent
//! oracle of the FMI 3.0.2 state machines; the generic regression sequences; the generator's
//! coverage; the FMI 3.0 seeds of the fuzz target `trajectory_calls` (its inputs whose first byte is
//! `fmi2_conformance::fmi3::FUZZ_TAG`, `fuzz/corpus/trajectory_calls/fmi3-*`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p trajectory-fmu-fmi3 --test call_sequences`;
//! seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p trajectory-fmu-fmi3 --test call_sequences`; a fuzz
//! artifact: `cargo xtask fuzz --replay fuzz/artifacts/trajectory_calls/<file>`.

fmi2_conformance::fmi3_call_sequence_tests!(
    trajectory_fmu_fmi3,
    info = &scara_trajectory::variables::TRAJECTORY,
    fuzz_target = "trajectory_calls",
    model_exchange = true,
);
