//! libFuzzer target: random FMI 2.0 call sequences (Co-Simulation and Model Exchange) on the
//! FMU of `controller-fmu` (ScaraController; the only FMU crate this target links), its
//! variable table `scara_controller::variables::CONTROLLER`, its numerics rules from
//! `controller-fmu/tests/rules/mod.rs`: the generator, oracle and options of
//! `controller-fmu/tests/call_sequences.rs` (`fmi2_conformance::fuzz_calls!`,
//! fmi2-conformance/src/scaffold.rs). A mismatch panics, the input saved under
//! `fuzz/artifacts/controller_calls/`. An input whose first byte is 0xF3
//! (`fmi2_conformance::fmi3::FUZZ_TAG`) is an FMI 3.0 call sequence on `controller-fmu/fmi3`
//! instead (`fmi3 = …`: the generator, oracle and options of
//! `controller-fmu/fmi3/tests/call_sequences.rs`). Generated from `fmu_registry::FMUS` by
//! fmu-registry/tests/generated.rs.
#![no_main]

#[path = "../../controller-fmu/tests/rules/mod.rs"]
mod rules;

fmi2_conformance::fuzz_calls!(
    controller_fmu,
    info = &scara_controller::variables::CONTROLLER,
    model_exchange = true,
    options = fmi2_conformance::Options {
        rules: &rules::RULES,
        ..Default::default()
    },
    fmi3 = controller_fmu_fmi3
);
