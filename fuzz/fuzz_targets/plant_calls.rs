//! libFuzzer target: random FMI 2.0 call sequences (Co-Simulation and Model Exchange) on the
//! FMU of `plant-fmu` (ScaraPlant; the only FMU crate this target links), its variable table
//! `scara_plant::variables::PLANT`, its numerics rules from `plant-fmu/tests/rules/mod.rs`: the
//! generator, oracle and options of `plant-fmu/tests/call_sequences.rs`
//! (`fmi2_conformance::fuzz_calls!`, fmi2-conformance/src/scaffold.rs). A mismatch panics, the
//! input saved under `fuzz/artifacts/plant_calls/`. An input whose first byte is 0xF3
//! (`fmi2_conformance::fmi3::FUZZ_TAG`) is an FMI 3.0 call sequence on `plant-fmu/fmi3` instead
//! (`fmi3 = …`: the generator, oracle and options of
//! `plant-fmu/fmi3/tests/call_sequences.rs`). Generated from `fmu_registry::FMUS` by
//! fmu-registry/tests/generated.rs.
#![no_main]

#[path = "../../plant-fmu/tests/rules/mod.rs"]
mod rules;

fmi2_conformance::fuzz_calls!(
    plant_fmu,
    info = &scara_plant::variables::PLANT,
    model_exchange = true,
    options = fmi2_conformance::Options {
        rules: &rules::RULES,
        ..Default::default()
    },
    fmi3 = plant_fmu_fmi3
);
