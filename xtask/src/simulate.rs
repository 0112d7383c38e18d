//! `cargo xtask simulate [options]`: build the FMUs, then run plant and controller in closed
//! loop with the Rust master and print the step-response metrics: `scara-master closed-loop
//! --metrics [options]`, the options passed on unchanged.
//!
//! The options are the master's (one `clap` definition, `scara_master::cli`; `cargo xtask
//! simulate --help` prints them): defaults are the paper's (IMC, 1 ms, 0 to 1 s, the plant's
//! DefaultExperiment; Gauss-Seidel, `--algorithm jacobi`: the Jacobi master, one step of delay
//! on the controller's direct feedthrough). `--metrics` prints the metrics table only; with
//! `--out` the master also writes the CSV there. The master runs in the caller's working
//! directory, so a relative `--out` is relative to it. Bad arguments and failed runs are the
//! master's to report (clap's message and the usage; `error: closed loop diverged at t = …`):
//! this command then exits with the master's exit code (2 for bad arguments, 1 for a failed
//! run) and adds nothing after its message.

use std::path::Path;

use crate::{DynError, fmu, libclang, project_root, scara_master};

/// The master's command line for `cargo xtask simulate args`: `closed-loop --metrics args`
/// (`--metrics` only once: the master refuses an option given twice); a lone `help` asks for
/// the options (`--help`).
fn master_args<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let args = match args {
        ["help"] => &["--help"][..],
        args => args,
    };
    let mut master = vec!["closed-loop"];
    if !args.contains(&"--metrics") {
        master.push("--metrics");
    }
    master.extend(args);
    master
}

/// What the master's exit code means for this command: `Ok(None)` for success,
/// `Ok(Some(code))` to exit with the master's code (it has said what went wrong), `Err` for a
/// master that did not exit (a signal), without the internal command line.
fn child_exit(code: Option<i32>) -> Result<Option<i32>, String> {
    match code {
        Some(0) => Ok(None),
        Some(code) => Ok(Some(code)),
        None => Err("scara-master was killed by a signal".to_owned()),
    }
}

/// Whether `args` only ask for the options (no FMU needs to be built).
fn asks_for_help(args: &[&str]) -> bool {
    matches!(args, ["-h" | "--help" | "help"])
}

pub(crate) fn run(args: &[&str]) -> Result<(), DynError> {
    let cwd = std::env::current_dir()?;
    libclang::ensure()?;
    if !asks_for_help(args) {
        fmu::build_and_package_quietly()?;
    }
    let mut cmd = scara_master();
    cmd.args(master_args(args));
    // `cargo run` finds the workspace from any directory inside it.
    if inside(&cwd, &project_root()) {
        cmd.current_dir(&cwd);
    }
    let line = std::iter::once(cmd.get_program())
        .chain(cmd.get_args())
        .map(|a| a.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ");
    eprintln!("$ {line}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run `{line}`: {e}"))?;
    match child_exit(status.code())? {
        None => Ok(()),
        // The master's message (clap's and the usage, or `error: …`) is the last thing on
        // stderr; its exit code is ours.
        Some(code) => std::process::exit(code),
    }
}

/// Whether `dir` lies inside `root` (both made canonical when possible).
fn inside(dir: &Path, root: &Path) -> bool {
    let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    canonical(dir).starts_with(canonical(root))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_are_passed_on_unchanged() {
        assert_eq!(master_args(&[]), ["closed-loop", "--metrics"]);
        let args = [
            "--mode",
            "pid",
            "--set",
            "plant.m2=0.08",
            "--algorithm",
            "jacobi",
            "--out",
            "run.csv",
            "--typo",
        ];
        let mut want = vec!["closed-loop", "--metrics"];
        want.extend(args);
        assert_eq!(master_args(&args), want);
    }

    #[test]
    fn metrics_is_passed_once() {
        assert_eq!(
            master_args(&["--metrics", "--stop", "0.5"]),
            ["closed-loop", "--metrics", "--stop", "0.5"]
        );
    }

    /// A failed run or bad arguments: the master's exit code is passed on and nothing is
    /// printed after the master's message (no `cargo run …` line); a signal is one line
    /// without the command line either.
    #[test]
    fn the_masters_exit_code_is_passed_on() {
        assert_eq!(child_exit(Some(0)), Ok(None));
        assert_eq!(child_exit(Some(1)), Ok(Some(1)));
        assert_eq!(child_exit(Some(2)), Ok(Some(2)));
        let e = child_exit(None).unwrap_err();
        assert!(!e.contains("cargo") && !e.contains('`'), "{e}");
    }

    #[test]
    fn help_builds_nothing() {
        for help in [&["--help"][..], &["-h"], &["help"]] {
            assert!(asks_for_help(help));
            assert_eq!(
                master_args(help)[2..],
                [if help == ["-h"] { "-h" } else { "--help" }]
            );
        }
        assert!(!asks_for_help(&["--help", "--mode", "pid"]));
        assert!(!asks_for_help(&[]));
    }

    #[test]
    fn inside_the_project() {
        let root = project_root();
        assert!(inside(&root, &root));
        assert!(inside(&root.join("plant-fmu"), &root));
        assert!(!inside(Path::new("/"), &root));
    }
}
