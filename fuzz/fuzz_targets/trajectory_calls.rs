//! libFuzzer target: random FMI 2.0 call sequences (Co-Simulation and Model Exchange) on the
//! FMU of `trajectory-fmu` (ScaraTrajectory; the only FMU crate this target links), its
//! variable table `scara_trajectory::variables::TRAJECTORY`, the oracle's generic rules: the
//! generator, oracle and options of `trajectory-fmu/tests/call_sequences.rs`
//! (`fmi2_conformance::fuzz_calls!`, fmi2-conformance/src/scaffold.rs). A mismatch panics, the
//! input saved under `fuzz/artifacts/trajectory_calls/`. An input whose first byte is 0xF3
//! (`fmi2_conformance::fmi3::FUZZ_TAG`) is an FMI 3.0 call sequence on `trajectory-fmu/fmi3`
//! instead (`fmi3 = …`: the generator, oracle and options of
//! `trajectory-fmu/fmi3/tests/call_sequences.rs`). Generated from `fmu_registry::FMUS` by
//! fmu-registry/tests/generated.rs.
#![no_main]

fmi2_conformance::fuzz_calls!(
    trajectory_fmu,
    info = &scara_trajectory::variables::TRAJECTORY,
    model_exchange = true,
    fmi3 = trajectory_fmu_fmi3
);
