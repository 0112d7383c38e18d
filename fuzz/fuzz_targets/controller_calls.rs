//! libFuzzer target: random FMI 2.0 call sequences on ScaraController (links only
//! `controller-fmu`).
//!
//! The input is decoded by `fmi2_conformance::decode` (the same generator as the proptest
//! test `controller-fmu/tests/call_sequences.rs`); any mismatch with the oracle panics, which
//! libFuzzer reports as a crash with the input saved under `fuzz/artifacts/controller_calls/`.
#![no_main]

use fmi2_conformance::{Options, api, run_bytes};
use libfuzzer_sys::fuzz_target;
use scara_controller::variables::CONTROLLER;

fuzz_target!(|data: &[u8]| {
    if let Err(f) = run_bytes(&api!(controller_fmu), &CONTROLLER, data, &Options::default()) {
        panic!("{f}");
    }
});
