//! `cargo xtask fuzz [--seconds N] [target ...]`: libFuzzer (cargo-fuzz, nightly, ASan) on
//! random FMI 2.0 and FMI 3.0 call sequences against each FMU of the registry, checked by the
//! `fmi2-conformance` oracles. One target per FMU serves both versions: an input whose first
//! byte is 0xF3 (`fmi2_conformance::fmi3::FUZZ_TAG`) is an FMI 3.0 sequence on the FMU's FMI
//! 3.0 cdylib crate, every other input an FMI 2.0 one (one time budget per FMU, as before;
//! the FMI 3.0 seeds `fuzz/corpus/<target>/fmi3-*` start libFuzzer on that side too).
//!
//! For each target (the `fuzz_target` of each FMU of `fmu_registry::FMUS`: `plant_calls`,
//! `controller_calls`; default all) it runs
//! `cargo +nightly fuzz run <target> <work corpus> fuzz/corpus/<target> -- -max_total_time=N`.
//! New inputs go to the work corpus `target/fuzz-corpus/<target>` (the first directory, the
//! only one libFuzzer writes), so the committed seeds in `fuzz/corpus/<target>` stay small.
//! A crash, oracle mismatch (a panic), sanitizer report or hang (`-timeout`) makes the
//! command fail; libFuzzer saves the input under `fuzz/artifacts/<target>/`. Installs
//! cargo-fuzz with `cargo install cargo-fuzz --locked` if it is missing.
//!
//! The two tools on the same generator and oracle run a test of the target's FMU crate
//! (`tests/call_sequences.rs`, stable toolchain, no sanitizer), whose output they show:
//!
//! - `cargo xtask fuzz --replay <file> [target]`: the test `replay` with `FMI2_REPLAY=<file>`
//!   (the committed seeds, then that input with its decoded calls and trace); an FMI 3.0
//!   input (first byte 0xF3) the test `fmi3_replay` of the FMU's FMI 3.0 crate
//!   (`<folder>/fmi3/tests/call_sequences.rs`) with `FMI3_REPLAY=<file>`. The target is
//!   the one named, else the artifact's directory name (`fuzz/artifacts/<target>/…`).
//! - `cargo xtask fuzz --coverage [target ...]`: the test `coverage` (how often each function
//!   answered what over 300 pseudo-random sequences; fails if one is never reached).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

use fmu_registry::FMUS;

use crate::{DynError, cargo, display, libclang, project_root, target_dir};

/// The fuzz targets, one per FMU of the registry (its `fuzz_target`), in the registry's
/// order, which is the order they run by default.
pub(crate) const TARGETS: [&str; FMUS.len()] = {
    let mut targets = [""; FMUS.len()];
    let mut i = 0;
    while i < FMUS.len() {
        targets[i] = FMUS[i].fuzz_target;
        i += 1;
    }
    targets
};

/// The FMU cdylib package a target fuzzes (the registry's `package` of the FMU whose
/// `fuzz_target` it is), whose `tests/call_sequences.rs` shares its generator.
fn crate_of(target: &str) -> Result<&'static str, DynError> {
    FMUS.iter()
        .find(|f| f.fuzz_target == target)
        .map(|f| f.package)
        .ok_or_else(|| {
            format!(
                "unknown fuzz target `{target}` (one of {})",
                TARGETS.join(", ")
            )
            .into()
        })
}

/// Runs the test `name` of `target`'s `tests/call_sequences.rs`, its output shown.
fn call_sequences_test(
    target: &str,
    name: &str,
    env: Option<(&str, &Path)>,
) -> Result<(), DynError> {
    let mut cmd = cargo();
    cmd.args([
        "test",
        "-p",
        crate_of(target)?,
        "--test",
        "call_sequences",
        "--",
        "--exact",
        name,
        "--nocapture",
    ]);
    if let Some((key, value)) = env {
        cmd.env(key, value);
    }
    crate::run(&mut cmd)
}

/// `--replay`: replays `file` against the oracle of `targets` (one target, or none: the name
/// of the file's directory).
pub(crate) fn replay(file: &Path, targets: &[&str]) -> Result<(), DynError> {
    let file = file
        .canonicalize()
        .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let target = match targets {
        [one] => *one,
        [] => file
            .parent()
            .and_then(Path::file_name)
            .and_then(|d| d.to_str())
            .and_then(|d| TARGETS.iter().copied().find(|t| *t == d))
            .ok_or_else(|| {
                format!(
                    "{} is not under fuzz/artifacts/<target>/: name the target ({})",
                    file.display(),
                    TARGETS.join(" or ")
                )
            })?,
        _ => return Err("--replay takes one target".into()),
    };
    libclang::ensure()?; // fmi-sys (the test logger) runs bindgen
    let fmi3 = std::fs::read(&file)?.first() == Some(&FMI3_TAG);
    if fmi3 {
        let package = FMUS
            .iter()
            .find(|f| f.fuzz_target == target)
            .map(|f| f.fmi3_package)
            .ok_or_else(|| format!("unknown fuzz target `{target}`"))?;
        let mut cmd = cargo();
        cmd.args([
            "test",
            "-p",
            package,
            "--test",
            "call_sequences",
            "--",
            "--exact",
            "fmi3_replay",
            "--nocapture",
        ])
        .env("FMI3_REPLAY", &file);
        return crate::run(&mut cmd);
    }
    call_sequences_test(target, "replay", Some(("FMI2_REPLAY", &file)))
}

/// The first byte of an FMI 3.0 input of a fuzz target (`fmi2_conformance::fmi3::FUZZ_TAG`).
const FMI3_TAG: u8 = 0xF3;

/// `--coverage`: the generator's coverage of each of `targets` (none: all).
pub(crate) fn coverage(targets: &[&str]) -> Result<(), DynError> {
    libclang::ensure()?;
    let targets = if targets.is_empty() {
        &TARGETS[..]
    } else {
        targets
    };
    for target in targets {
        call_sequences_test(target, "coverage", None)?;
    }
    Ok(())
}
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
             with `cargo xtask fuzz --replay <file>`)",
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `cargo xtask fuzz --replay` of a file that is not there names it (before building
    /// anything).
    #[test]
    fn replay_of_a_missing_file_names_it() {
        let missing = Path::new("fuzz/artifacts/plant/no-such-artifact");
        let e = replay(missing, &[]).unwrap_err().to_string();
        assert!(
            e.starts_with("cannot read fuzz/artifacts/plant/no-such-artifact: "),
            "{e}"
        );
    }
}
