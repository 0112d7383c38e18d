//! libFuzzer target: random FMI 2.0 call sequences on the FMU of `controller-fmu`
//! (ScaraController; the only FMU crate this target links), its variable table from
//! `fmu_registry::FMUS`, its numerics rules from `controller-fmu/tests/rules/mod.rs`: the
//! generator, oracle and options of `controller-fmu/tests/call_sequences.rs`
//! (`fmi2_conformance::fuzz_calls!`, fmi2-conformance/src/scaffold.rs). A mismatch panics, the
//! input saved under `fuzz/artifacts/controller_calls/`.
#![no_main]

#[path = "../../controller-fmu/tests/rules/mod.rs"]
mod rules;

fmi2_conformance::fuzz_calls!(
    controller_fmu,
    options = fmi2_conformance::Options {
        rules: &rules::RULES,
        ..Default::default()
    }
);
