//! libFuzzer target: random FMI 2.0 call sequences on ScaraController (links only
//! `controller-fmu`).
//!
//! The input is decoded by `fmi2_conformance::decode` (the same generator as the proptest
//! test `controller-fmu/tests/call_sequences.rs`); any mismatch with the oracle panics, which
//! libFuzzer reports as a crash with the input saved under `fuzz/artifacts/controller_calls/`.
//!
//! The open bug `KnownIssue::ControllerHugeStepHangs` is tolerated (those DoSteps are
//! skipped) unless `FMI2_FUZZ_STRICT=1`, so that the fuzzer keeps looking for new bugs.
#![no_main]

use std::sync::OnceLock;

use fmi2_conformance::{KnownIssue, Options, api, run_bytes};
use libfuzzer_sys::fuzz_target;
use model_description::controller::CONTROLLER;

fn options() -> &'static Options {
    static OPTIONS: OnceLock<Options> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let strict = std::env::var_os("FMI2_FUZZ_STRICT").is_some_and(|v| v != "0");
        Options {
            tolerate: if strict {
                Vec::new()
            } else {
                vec![KnownIssue::ControllerHugeStepHangs]
            },
            ..Options::default()
        }
    })
}

fuzz_target!(|data: &[u8]| {
    if let Err(f) = run_bytes(&api!(controller_fmu), &CONTROLLER, data, options()) {
        panic!("{f}");
    }
});
