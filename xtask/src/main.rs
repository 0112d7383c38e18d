//! `cargo xtask`: the project's automation, in Rust (matklad/cargo-xtask).
//!
//! Run it through the alias in `.cargo/config.toml`:
//!
//! - `cargo xtask fmu`: build the FMU crates in release mode and package each one as
//!   `target/fmu/<modelIdentifier>.fmu` (reproducible zip, XML rendered from
//!   `model-description`), and `target/ssp/ScaraRobot.ssp` (the two coupled, SSP 1.0).
//! - `cargo xtask test`: run every test: the FMUs, `cargo test --workspace`, then the Python
//!   (FMPy) tests in a venv at `tests/python/.venv`.
//! - `cargo xtask simulate [options]`: the FMUs, then one closed-loop run with the Rust master
//!   (`scara-master closed-loop`), printing the step-response metrics.
//! - `cargo xtask bench [--quick | --report-only]`: the benchmarks and the performance report
//!   (`docs/performance.md`, README "Performance").
//! - `cargo xtask paper`: the paper reproduction (`scara-master paper`) into `target/paper`,
//!   `docs/paper-report.md`, and the figures (`tests/python/paper_figures.py`).
//!
//! Dependencies stay minimal (`zip`, `quick-xml`, `model-description`): no argument parser,
//! child builds go through `$CARGO`.

mod bench;
mod callgrind;
mod fmu;
mod fuzz;
mod html;
mod libclang;
mod paper;
mod platform;
mod python;
mod simulate;
mod ssp;
mod test;
mod valgrind;
mod wine;

use std::{
    env,
    path::{Path, PathBuf},
    process::{Command, ExitCode},
};

type DynError = Box<dyn std::error::Error>;

const HELP: &str = "\
Usage: cargo xtask <command>

Commands:
  fmu       [--platform linux64|win64|all]  build the FMU crates (release) and package
            target/fmu/<modelIdentifier>.fmu, then the coupled system target/ssp/ScaraRobot.ssp;
            default: linux64 and win64 (cross-built with MinGW-w64) when the Windows target
            and linker are there, else linux64 and a note on what to install
  test      run every test: cargo xtask fmu, cargo test --workspace, Python (FMPy) tests
  simulate  [--mode imc|pid] [--step s] [--stop s] [--set plant.name=value ...]
            [--set controller.name=value ...] [--out file.csv]
            [--record plant.name|controller.name ...] [--disturbance tau1=N.m|tau2=N.m ...]
            [--algorithm gauss-seidel|jacobi]
            build the FMUs, run them in closed loop (defaults: IMC, 1 ms, 0..1 s,
            Gauss-Seidel) and print the metrics table (with --out, also write the CSV)
  paper     reproduce the paper (Gauss-Seidel, plus the jacobi cases): target/paper/<case>.csv
            and report.md, the figures (tests/python/paper_figures.py), docs/paper-report.md
  bench     [--quick | --report-only]  criterion benchmarks (the packaged FMUs through the C ABI, the same
            physics direct in Rust, integrator work-precision, scale) and the FMPy loop;
            writes target/bench/report.md, docs/performance.md and the README's table
            (--report-only: only re-render them from the last run's results)
  valgrind  memcheck over the Rust integration tests and an FMPy run of both FMUs, summary
  fuzz      [--seconds N] [plant_calls|controller_calls]  libFuzzer (nightly, ASan) on random
            FMI call sequences, N s per target (default 60); installs cargo-fuzz if missing
  help      print this message
";

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let result = match args.as_slice() {
        ["fmu", rest @ ..] => fmu::run(rest),
        ["test"] => test::run(),
        ["simulate", rest @ ..] => simulate::run(rest),
        ["paper"] => paper::run(),
        ["bench", rest @ ..] => bench::run_bench(rest),
        ["fuzz", rest @ ..] => fuzz::run(rest),
        ["valgrind", rest @ ..] => valgrind::run(rest),
        ["help" | "-h" | "--help"] => {
            eprint!("{HELP}");
            Ok(())
        }
        [] => {
            eprint!("{HELP}");
            return ExitCode::FAILURE;
        }
        _ => {
            eprint!("unknown command `{}`\n\n{HELP}", args.join(" "));
            return ExitCode::FAILURE;
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root: the parent of this crate's manifest directory.
fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` (relative to the current directory, as cargo
/// reads it) or `<project root>/target`.
fn target_dir() -> PathBuf {
    match env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            let dir = if dir.is_absolute() {
                dir
            } else {
                env::current_dir().map(|cwd| cwd.join(&dir)).unwrap_or(dir)
            };
            dir.canonicalize().unwrap_or(dir)
        }
        _ => project_root().join("target"),
    }
}

/// A `cargo` command (the one running us, from `$CARGO`) in the project root, pointed at the same
/// target directory whatever its own working directory.
fn cargo() -> Command {
    let mut cmd = Command::new(env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    cmd.current_dir(project_root());
    if env::var_os("CARGO_TARGET_DIR").is_some() {
        cmd.env("CARGO_TARGET_DIR", target_dir());
    }
    cmd
}

/// `$CARGO run --release -q -p integration-tests --bin scara-master --`: the Rust master
/// (callers build the FMUs and check libclang first).
fn scara_master() -> Command {
    let mut cmd = cargo();
    cmd.args([
        "run",
        "--release",
        "-q",
        "-p",
        "integration-tests",
        "--bin",
        "scara-master",
        "--",
    ]);
    cmd
}

/// Runs `cmd` to completion, echoing it first; a non-zero exit is an error.
fn run(cmd: &mut Command) -> Result<(), DynError> {
    let line = display(cmd);
    eprintln!("$ {line}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run `{line}`: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`{line}` failed ({status})").into())
    }
}

fn display(cmd: &Command) -> String {
    let mut parts = vec![Path::new(cmd.get_program()).display().to_string()];
    parts.extend(cmd.get_args().map(|a| a.to_string_lossy().into_owned()));
    parts.join(" ")
}

/// Replaces the text between the lines `begin` and `end` of the file at `path` with `body`
/// (markers kept); writes only if something changed.
fn replace_between_markers(
    path: &Path,
    begin: &str,
    end: &str,
    body: &str,
) -> Result<(), DynError> {
    let text = std::fs::read_to_string(path)?;
    let (Some(b), Some(e)) = (text.find(begin), text.find(end)) else {
        return Err(format!("{} has no {begin} ... {end} markers", path.display()).into());
    };
    let new = format!("{}{begin}\n{body}{}", &text[..b], &text[e..]);
    if new != text {
        std::fs::write(path, new)?;
    }
    Ok(())
}

/// `path` relative to the project root when it lies inside it, for messages.
fn pretty(path: &Path) -> String {
    path.strip_prefix(project_root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// True when we may install system packages ourselves: root on Debian or Ubuntu.
fn root_on_debian() -> bool {
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|out| out.status.success() && out.stdout.trim_ascii() == b"0");
    root && Path::new("/etc/debian_version").exists()
}

/// `apt-get update` then `apt-get install -y <packages>`, non-interactively.
fn apt_install(packages: &[&str]) -> Result<(), DynError> {
    let apt = || {
        let mut cmd = Command::new("apt-get");
        cmd.env("DEBIAN_FRONTEND", "noninteractive");
        cmd
    };
    run(apt().arg("update"))?;
    run(apt().args(["install", "-y"]).args(packages))
}
