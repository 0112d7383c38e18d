//! The parts of an FMU crate's `tests/call_sequences.rs` that do not depend on the FMU:
//! running the regression sequences, keeping the fuzz seed corpus in sync with them,
//! replaying fuzz inputs (the committed seeds, and a fuzz artifact named by `FMI2_REPLAY`:
//! `cargo xtask fuzz --replay`) and the generator's coverage (`cargo xtask fuzz --coverage`).

use std::path::Path;

use model_description::{Causality, ModelInfo};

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

/// The variable naming a fuzz input for [`replay`] to replay verbosely.
const REPLAY_VAR: &str = "FMI2_REPLAY";

/// Replays fuzz inputs, decoded and checked by the oracle as the fuzz target does
/// ([`crate::run_bytes`]): every file of `seed_dir` (the target's committed seed corpus, which must
/// not be empty), then, if `FMI2_REPLAY` names a file (a fuzz artifact), that one, printing its
/// decoded calls and the trace (`cargo test ... -- --nocapture`). Panics with the first failure,
/// naming the input.
pub fn replay(api: &Fmi2Api, info: &'static ModelInfo, options: &Options, seed_dir: &Path) {
    let mut seeds: Vec<_> = std::fs::read_dir(seed_dir)
        .unwrap_or_else(|e| panic!("cannot read the seed corpus {}: {e}", seed_dir.display()))
        .map(|entry| entry.expect("readable directory entry").path())
        // The FMI 3.0 seeds of the same target (first byte `fmi3::FUZZ_TAG`) are replayed
        // by the FMI 3.0 tests (`fmi3_replay`).
        .filter(|p| std::fs::read(p).map_or(true, |d| crate::fmi3::fuzz_split(&d).is_none()))
        .collect();
    seeds.sort();
    assert!(!seeds.is_empty(), "no seeds in {}", seed_dir.display());
    for path in &seeds {
        let calls = decode(&std::fs::read(path).expect("readable seed"));
        if let (Err(f), trace) = run_traced(api, info, &calls, options) {
            panic!("seed {}:\n{f}\n{}", path.display(), trace.join("\n"));
        }
    }
    println!("{} seeds of {} pass", seeds.len(), seed_dir.display());
    let Some(path) = std::env::var_os(REPLAY_VAR) else {
        return;
    };
    let path = Path::new(&path);
    let data =
        std::fs::read(path).unwrap_or_else(|e| panic!("{REPLAY_VAR}={}: {e}", path.display()));
    let calls = decode(&data);
    println!(
        "{}: {} bytes, {} calls",
        path.display(),
        data.len(),
        calls.len()
    );
    for (i, c) in calls.iter().enumerate() {
        println!("#{i} {c:?}");
    }
    let (result, trace) = run_traced(api, info, &calls, options);
    println!("{}", trace.join("\n"));
    if let Err(f) = result {
        panic!("{}:\n{f}", path.display());
    }
    println!("{}: passes", path.display());
}

/// The functions no call may get past the error answer: unsupported or never legal.
const ALWAYS_REFUSED: [&str; 4] = [
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2CancelStep",
];

/// The orders of the calls at a communication point that every kind of co-simulation master
/// produces (inputs set, outputs read, the step; `driver::Order`), which the generator must
/// reach: Gauss-Seidel, Jacobi (and a staggered master's cycle set, step, get, seen from
/// the point: the read of the last cycle, then the set), the Ecos-like step, get, set, get
/// again, a point with no read, one with no set, one with neither, and a run whose order
/// changes.
pub const MASTER_ORDERS: [&str; 7] = [
    "order: set get step",
    "order: get set step",
    "order: get set get step",
    "order: set step",
    "order: get step",
    "order: step",
    "order: changed within the run",
];

/// The generator's coverage over 300 pseudo-random sequences (fixed seed): prints how often
/// each function answered what and how often each order of calls at a communication point
/// occurred (`cargo test ... -- --nocapture`), and checks that every sequence passes the
/// oracle, that every exported function but `fmi2FreeInstance` was called, that every one
/// but the four that are never legal or not supported (`fmi2CancelStep` and the three
/// derivative functions) also got past the error answer at least once (for
/// `fmi2Instantiate`: returned an instance), the same for the 10 Model Exchange functions of
/// an FMU with Model Exchange, and that every order of [`MASTER_ORDERS`]
/// occurred (for an FMU with inputs and outputs). Panics with the histogram otherwise.
pub fn check_coverage(api: &Fmi2Api, info: &'static ModelInfo, options: &Options) {
    let hist = status_histogram(api, info, options, 300, 600, 7);
    let table: Vec<String> = hist.iter().map(|(k, v)| format!("{v:7} {k}")).collect();
    let table = table.join("\n");
    println!("{table}");
    let answers = |func: &str| {
        hist.keys()
            .filter_map(move |k| k.strip_prefix(func)?.strip_prefix(' '))
            .collect::<Vec<_>>()
    };
    let mut problems = Vec::new();
    if let Some(n) = hist.get("FAILURE") {
        problems.push(format!("{n} sequence(s) failed the oracle"));
    }
    // Every exported function but `fmi2FreeInstance` (which also ends every sequence), as the
    // generator calls them and [`crate::status_histogram`] counts them.
    for func in crate::FMI2_FUNCTIONS
        .into_iter()
        .filter(|f| *f != "fmi2FreeInstance")
    {
        let got = answers(func);
        if got.is_empty() {
            problems.push(format!("{func} was never called"));
        } else if !ALWAYS_REFUSED.contains(&func)
            && got
                .iter()
                .all(|a| *a == "Error" || *a == "NULL" || *a == "skipped")
        {
            problems.push(format!("{func} never got past an error ({got:?})"));
        }
    }
    // Model Exchange: every one of the 10 functions called, and past its error answer.
    if options.model_exchange.is_some() {
        for func in crate::FMI2_ME_FUNCTIONS {
            let got = answers(func);
            if got.is_empty() {
                problems.push(format!("{func} was never called"));
            } else if got.iter().all(|a| *a == "Error") {
                problems.push(format!("{func} never got past an error ({got:?})"));
            }
        }
    }
    let has = |c: Causality| info.variables.iter().any(|v| v.causality == c);
    if has(Causality::Input) && has(Causality::Output) {
        for order in MASTER_ORDERS {
            if !hist.contains_key(order) {
                problems.push(format!("no communication point with \"{order}\""));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "generator coverage of {}:\n  {}\nhistogram:\n{table}",
        info.model_name,
        problems.join("\n  ")
    );
}
