//! `cargo xtask simulate [options]`: build the FMUs, then run plant and controller in closed
//! loop with the Rust master and print the step-response metrics: `scara-master closed-loop
//! --metrics [options]`, the options passed on unchanged.
//!
//! The options are the master's (one `clap` definition, `scara_master::cli`; `cargo xtask
//! simulate --help` prints them): defaults are the paper's (IMC, 1 ms, 0 to 1 s, the plant's
//! DefaultExperiment; Gauss-Seidel, `--algorithm jacobi`: the Jacobi master, one step of delay
//! on the controller's direct feedthrough). `--metrics` prints the metrics table only; with
//! `--out` the master also writes the CSV there. The master runs in the caller's working
//! directory, so a relative `--out` is relative to it. Bad arguments are the master's to
//! report (clap's message and the usage); this command then fails.

use std::path::Path;

use crate::{DynError, fmu, libclang, project_root, scara_master};

/// The master's command line for `cargo xtask simulate args`: `closed-loop --metrics args`;
/// a lone `help` asks for the options (`--help`).
fn master_args<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let args = match args {
        ["help"] => &["--help"][..],
        args => args,
    };
    let mut master = vec!["closed-loop", "--metrics"];
    master.extend(args);
    master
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
    match status.code() {
        Some(0) => Ok(()),
        // clap's exit code for a bad command line: its message and the usage are above.
        Some(2) => Err(
            "bad arguments (the message above; `cargo xtask simulate --help` \
                        lists the options)"
                .into(),
        ),
        _ => Err(format!("`{line}` failed ({status})").into()),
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
