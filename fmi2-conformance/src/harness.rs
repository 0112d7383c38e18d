//! The parts of an FMU crate's `tests/call_sequences.rs` that do not depend on the FMU:
//! running the regression sequences, keeping the fuzz seed corpus in sync with them, and the
//! two developer tools (replaying a fuzz artifact, a status histogram).

use std::path::Path;

use model_description::ModelInfo;

use crate::input::{Call, decode, encode};
use crate::{Fmi2Api, Options, run_traced, status_histogram};

/// A named regression sequence and the answers (trace substrings) expected in order.
pub type Sequence = (&'static str, Vec<Call>, Vec<&'static str>);

/// The generic sequences of [`crate::sequences::generic`] followed by `specific`.
pub fn with_generic(info: &'static ModelInfo, specific: Vec<Sequence>) -> Vec<Sequence> {
    crate::sequences::generic(info)
        .into_iter()
        .map(|(n, c)| (n, c, Vec::new()))
        .chain(specific)
        .collect()
}

/// Runs every sequence against the oracle and checks that the expected answers appear in
/// order among the sequence's own calls; panics with the trace otherwise.
pub fn check_regressions(
    api: &Fmi2Api,
    info: &'static ModelInfo,
    options: &Options,
    sequences: &[Sequence],
) {
    for (name, calls, wanted) in sequences {
        let (result, trace) = run_traced(api, info, calls, options);
        if let Err(f) = result {
            panic!("sequence {name}:\n{f}");
        }
        let mut lines = trace.iter().filter(|l| l.starts_with('#'));
        for w in wanted {
            assert!(
                lines.any(|l| l.contains(w)),
                "sequence {name}: no call matching {w:?} (in order) in\n{}",
                trace.join("\n")
            );
        }
    }
}

/// Checks that `dir` (a fuzz target's committed seed corpus) holds exactly the encoded
/// sequences, one file each; with `UPDATE_FUZZ_SEEDS` set it rewrites them. `crate_name`
/// names the crate whose test to run in the failure message.
pub fn check_fuzz_seeds(dir: &Path, sequences: &[Sequence], crate_name: &str) {
    let update = std::env::var_os("UPDATE_FUZZ_SEEDS").is_some();
    if update {
        std::fs::create_dir_all(dir).unwrap();
    }
    let mut stale = Vec::new();
    for (name, calls, _) in sequences {
        let bytes = encode(calls);
        // Debug: NaN != NaN, but the bits must round-trip.
        assert_eq!(
            format!("{:?}", decode(&bytes)),
            format!("{calls:?}"),
            "{name} does not round-trip"
        );
        let path = dir.join(name);
        if update {
            std::fs::write(&path, &bytes).unwrap();
        } else if std::fs::read(&path).ok().as_deref() != Some(&bytes[..]) {
            stale.push(*name);
        }
    }
    assert!(
        stale.is_empty(),
        "stale fuzz seeds {stale:?} in {}: run UPDATE_FUZZ_SEEDS=1 cargo test -p {crate_name} \
         --test call_sequences",
        dir.display()
    );
}

/// Replays the fuzz artifact named by `FMI2_REPLAY`: prints the decoded calls, the trace,
/// and panics with the failure if there is one.
pub fn replay_from_env(api: &Fmi2Api, info: &'static ModelInfo, options: &Options) {
    let path = std::env::var("FMI2_REPLAY").expect("set FMI2_REPLAY to an input file");
    let data = std::fs::read(&path).expect("readable input");
    let calls = decode(&data);
    for (i, c) in calls.iter().enumerate() {
        println!("#{i} {c:?}");
    }
    let (result, trace) = run_traced(api, info, &calls, options);
    println!("{}", trace.join("\n"));
    if let Err(f) = result {
        panic!("{f}");
    }
}

/// Prints how often each function answered what over 300 pseudo-random sequences.
pub fn print_coverage(api: &Fmi2Api, info: &'static ModelInfo, options: &Options) {
    for (k, v) in status_histogram(api, info, options, 300, 600, 7) {
        println!("{v:7} {k}");
    }
}
