//! libFuzzer target: random FMI 2.0 call sequences on ScaraPlant (links only `plant-fmu`).
//!
//! The input is decoded by `fmi2_conformance::decode` (the same generator as the proptest
//! test `plant-fmu/tests/call_sequences.rs`); any mismatch with the oracle panics, which
//! libFuzzer reports as a crash with the input saved under `fuzz/artifacts/plant_calls/`.
#![no_main]

use fmi2_conformance::{Options, api, run_bytes};
use libfuzzer_sys::fuzz_target;
use scara_plant::variables::PLANT;

fuzz_target!(|data: &[u8]| {
    // No known issue of ScaraPlant is open: strict.
    if let Err(f) = run_bytes(&api!(plant_fmu), &PLANT, data, &Options::default()) {
        panic!("{f}");
    }
});
