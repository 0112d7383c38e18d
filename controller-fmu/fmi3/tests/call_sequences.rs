//! FMI 3.0 call-sequence fuzzing of ScaraController through its exported `fmi3*` functions
//! (`fmi2_conformance::fmi3`): random sequences of every FMI 3.0 call with hostile arguments
//! on Co-Simulation and Model Exchange instances, each answer checked against the independent
//! oracle of the FMI 3.0.2 state machines; the generic regression sequences; the generator's
//! coverage; the FMI 3.0 seeds of the fuzz target `controller_calls` (its inputs whose first byte is
//! `fmi2_conformance::fmi3::FUZZ_TAG`, `fuzz/corpus/controller_calls/fmi3-*`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p controller-fmu-fmi3 --test call_sequences`;
//! seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p controller-fmu-fmi3 --test call_sequences`; a fuzz
//! artifact: `cargo xtask fuzz --replay fuzz/artifacts/controller_calls/<file>`.

fmi2_conformance::fmi3_call_sequence_tests!(
    controller_fmu_fmi3,
    info = &scara_controller::variables::CONTROLLER,
    fuzz_target = "controller_calls",
    model_exchange = true,
);
