//! FMI 3.0 call-sequence fuzzing of ScaraPlant through its exported `fmi3*` functions
//! (`fmi2_conformance::fmi3`): random sequences of every FMI 3.0 call with hostile arguments
//! on Co-Simulation and Model Exchange instances, each answer checked against the independent
//! oracle of the FMI 3.0.2 state machines; the generic regression sequences; the generator's
//! coverage; the FMI 3.0 seeds of the fuzz target `plant_calls` (its inputs whose first byte is
//! `fmi2_conformance::fmi3::FUZZ_TAG`, `fuzz/corpus/plant_calls/fmi3-*`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p plant-fmu-fmi3 --test call_sequences`;
//! seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p plant-fmu-fmi3 --test call_sequences`; a fuzz
//! artifact: `cargo xtask fuzz --replay fuzz/artifacts/plant_calls/<file>`.

fmi2_conformance::fmi3_call_sequence_tests!(
    plant_fmu_fmi3,
    info = &scara_plant::variables::PLANT,
    fuzz_target = "plant_calls",
    model_exchange = true,
);
