//! `cargo xtask fuzz [--seconds N] [target ...]`: libFuzzer (cargo-fuzz, nightly, ASan) on
//! random FMI 2.0 call sequences against each FMU, checked by the `fmi2-conformance` oracle.
//!
//! For each target (`plant_calls`, `controller_calls`; default both) it runs
//! `cargo +nightly fuzz run <target> <work corpus> fuzz/corpus/<target> -- -max_total_time=N`.
//! New inputs go to the work corpus `target/fuzz-corpus/<target>` (the first directory, the
//! only one libFuzzer writes), so the committed seeds in `fuzz/corpus/<target>` stay small.
//! A crash, oracle mismatch (a panic), sanitizer report or hang (`-timeout`) makes the
//! command fail; libFuzzer saves the input under `fuzz/artifacts/<target>/`. Installs
//! cargo-fuzz with `cargo install cargo-fuzz --locked` if it is missing.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use crate::{DynError, display, libclang, project_root, target_dir};

/// The fuzz targets, in the order they run by default.
pub(crate) const TARGETS: [&str; 2] = ["plant_calls", "controller_calls"];
/// Seconds per target unless `--seconds` says otherwise.
pub(crate) const DEFAULT_SECONDS: u64 = 60;
/// A single input running longer than this is reported as a hang.
const TIMEOUT_SECONDS: u64 = 10;

/// Fuzzes each of `targets` (names from [`TARGETS`]; none: all of them) for `seconds`.
pub(crate) fn run(seconds: u64, targets: &[&str]) -> Result<(), DynError> {
    let targets: Vec<&str> = if targets.is_empty() {
        TARGETS.to_vec()
    } else {
        targets.to_vec()
    };
    libclang::ensure()?; // fmi-sys (the test logger) runs bindgen
    ensure_nightly()?;
    ensure_cargo_fuzz()?;

    let mut failed = Vec::new();
    let mut summary = Vec::new();
    for target in targets {
        let (ok, stats) = fuzz_one(target, seconds)?;
        summary.push(format!("{target}: {stats}"));
        if !ok {
            failed.push(target);
        }
    }
    println!("\nxtask fuzz summary ({seconds} s per target):");
    for line in &summary {
        println!("  {line}");
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "fuzzing found a failure in {} (inputs under fuzz/artifacts/<target>/; replay \
             with `cargo +nightly fuzz run <target> <file>`)",
            failed.join(", ")
        )
        .into())
    }
}

/// A `cargo +nightly` through the rustup proxy, without the variables of the stable
/// `cargo xtask` run that would pin the toolchain or the target directory.
fn nightly_cargo() -> Command {
    let mut cmd = Command::new("cargo");
    cmd.arg("+nightly")
        .current_dir(project_root())
        .env_remove("RUSTUP_TOOLCHAIN")
        .env_remove("CARGO")
        .env_remove("RUSTC")
        .env_remove("CARGO_TARGET_DIR");
    cmd
}

fn ensure_nightly() -> Result<(), DynError> {
    let out = Command::new("rustup")
        .args(["toolchain", "list"])
        .output()
        .map_err(|e| format!("cannot run `rustup toolchain list`: {e}"))?;
    let list = String::from_utf8_lossy(&out.stdout);
    if list.lines().any(|l| l.starts_with("nightly")) {
        Ok(())
    } else {
        Err(
            "cargo-fuzz needs a nightly toolchain (sanitizers): `rustup toolchain install \
             nightly`"
                .into(),
        )
    }
}

fn ensure_cargo_fuzz() -> Result<(), DynError> {
    let present = nightly_cargo()
        .args(["fuzz", "--version"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if present {
        return Ok(());
    }
    eprintln!("cargo-fuzz not found: installing it");
    crate::run(Command::new("cargo").args(["install", "cargo-fuzz", "--locked"]))
}

/// Runs one target; returns whether it passed and a one-line summary of libFuzzer's stats.
fn fuzz_one(target: &str, seconds: u64) -> Result<(bool, String), DynError> {
    let work = target_dir().join("fuzz-corpus").join(target);
    std::fs::create_dir_all(&work)?;
    let seeds = project_root().join("fuzz/corpus").join(target);
    let mut cmd = nightly_cargo();
    cmd.args(["fuzz", "run", target])
        .arg(&work)
        .arg(&seeds)
        .arg("--")
        .arg(format!("-max_total_time={seconds}"))
        .arg(format!("-timeout={TIMEOUT_SECONDS}"))
        .arg("-print_final_stats=1")
        .stderr(Stdio::piped());
    eprintln!("$ {}", display(&cmd));
    let mut child = cmd
        .spawn()
        .map_err(|e| format!("cannot run `{}`: {e}", display(&cmd)))?;
    let mut last_status = String::new();
    let (mut execs, mut rate) = (String::new(), String::new());
    if let Some(stderr) = child.stderr.take() {
        for line in BufReader::new(stderr).lines() {
            let line = line?;
            eprintln!("{line}");
            if line.contains(" cov: ") {
                last_status = line.clone();
            }
            if let Some(v) = line.strip_prefix("stat::number_of_executed_units: ") {
                execs = v.trim().to_string();
            }
            if let Some(v) = line.strip_prefix("stat::average_exec_per_sec: ") {
                rate = v.trim().to_string();
            }
        }
    }
    let status = child.wait()?;
    let field = |key: &str| {
        let mut words = last_status.split_whitespace();
        words
            .position(|w| w == key)
            .and_then(|_| words.next())
            .unwrap_or("?")
            .to_string()
    };
    let stats = format!(
        "{} ({} executions, {} exec/s, coverage {} edges, {} features, corpus {})",
        if status.success() { "ok" } else { "FAILED" },
        if execs.is_empty() { "?" } else { &execs },
        if rate.is_empty() { "?" } else { &rate },
        field("cov:"),
        field("ft:"),
        field("corp:"),
    );
    Ok((status.success(), stats))
}
