//! `cargo xtask sweep [args...]`: parameter sweeps of the closed loop on Dask, by the Python
//! package `python/scara_sweep`: builds the FMUs (as `cargo xtask simulate` does), makes sure
//! the venv of the Python tests has the package and its pins ([`python::venv_python`]), then
//! runs `<venv>/bin/python -m scara_sweep args...` in the invoker's current directory (cargo
//! runs the xtask there), with `SCARA_FMU_DIR=<target>/fmu` and `SCARA_SWEEP_OUT=<target>/sweep`:
//! the package's defaults of `--fmu-dir` and `--out`, so that both stay in the target directory
//! from any subdirectory, while a relative path given on the command line (`--out`,
//! `--config`, `--fmu-dir`) is relative to where the command was typed.
//!
//! The arguments are passed on verbatim (the package's options: `cargo xtask sweep --help`
//! prints its help, then a line about `--study`, building no FMU). Bad arguments and failed
//! sweeps are the package's to report: this command exits with its exit code (2 usage, 1 no
//! point succeeded, 130 after Ctrl-C) and adds nothing after its message.
//!
//! `cargo xtask sweep --study` (alone) runs the robustness study of `docs/sweeps.md`
//! ([`STUDY_ARGS`]) and copies its summary and heat maps into `docs/`.
//!
//! `cargo xtask sweep --monte-carlo [N] [args...]` is the package's own `--monte-carlo`
//! (`python/scara_sweep/studies.py`), passed on like every option: the Monte-Carlo
//! robustness study of `docs/sweeps.md`, N samples (default 10⁶), into
//! `<target>/sweep/monte-carlo` (`$SCARA_SWEEP_OUT/monte-carlo`) unless `--out` is given,
//! resuming by default: the same command after an interruption goes on where it stopped.
//!
//! The native engine of the package (its default) needs the Rust master: the command builds
//! `<target>/tools/scara-master` (as `cargo xtask simulate` does) and hands it over in
//! `SCARA_MASTER`.

use std::{path::Path, process::Command};

use crate::{DynError, fmu, libclang, project_root, python, target_dir};

/// The error when the checkout has no sweep package.
fn missing_package(root: &Path) -> Option<String> {
    let dir = root.join(python::SWEEP_DIR);
    let needed = [
        "scara_sweep/__main__.py",
        "pyproject.toml",
        "requirements.txt",
    ];
    let missing: Vec<&str> = needed
        .iter()
        .copied()
        .filter(|f| !dir.join(f).is_file())
        .collect();
    (!missing.is_empty()).then(|| {
        format!(
            "`cargo xtask sweep` runs the Python package {0}/scara_sweep (`python -m \
             scara_sweep`), but {0}/ lacks {1}: this checkout has no sweep package",
            python::SWEEP_DIR,
            missing.join(", ")
        )
    })
}

/// Whether `args` only ask for the options (no FMU needs to be built).
fn asks_for_help(args: &[String]) -> bool {
    matches!(args, [a] if a == "-h" || a == "--help" || a == "help")
}

/// The arguments of `python`: `-m scara_sweep args...` (a lone `help` is `--help`).
fn python_args(args: &[String]) -> Vec<std::ffi::OsString> {
    let mut all: Vec<std::ffi::OsString> = vec!["-m".into(), "scara_sweep".into()];
    match args {
        [a] if a == "help" => all.push("--help".into()),
        args => all.extend(args.iter().map(Into::into)),
    }
    all
}

/// `cargo xtask sweep --study`: the robustness study of `docs/sweeps.md`, the command: the
/// paper's IMC and PID over λ1 = 0.005..0.05 s × m2 = 0.032..0.128 kg (−50 % to +100 % of
/// the nominal 0.064 kg, plant only), 10 × 10 points, into [`STUDY_DIR`].
pub(crate) const STUDY_ARGS: [&str; 8] = [
    "--grid",
    "controller.lambda1=0.005:0.05:10",
    "--grid",
    "plant.m2=0.032:0.128:10",
    "--mode",
    "both",
    "--no-resume",
    "--no-progress",
];
/// Where `--study` writes the sweep (under the target directory).
const STUDY_DIR: &str = "sweep/study";
/// The study's heat maps, copied to `docs/figures/sweep_<name>`.
const STUDY_FIGURES: [&str; 4] = [
    "heatmap_overshoot_1.png",
    "heatmap_settling_time_1.png",
    "heatmap_max_deviation_2.png",
    "heatmap_peak_torque_1.png",
];

/// `--study`: runs [`STUDY_ARGS`] into `<target>/sweep/study`, then copies its summary to
/// `docs/sweep-study.md` and its heat maps to `docs/figures/sweep_*.png` (what `docs/sweeps.md`
/// shows).
fn study() -> Result<(), DynError> {
    let out = target_dir().join(STUDY_DIR);
    let mut args: Vec<String> = STUDY_ARGS.iter().map(|&a| a.to_owned()).collect();
    args.push("--out".to_owned());
    args.push(out.display().to_string());
    run_package(&args)?;
    let root = project_root();
    std::fs::copy(out.join("summary.md"), root.join("docs/sweep-study.md"))?;
    for f in STUDY_FIGURES {
        std::fs::copy(
            out.join(f),
            root.join("docs/figures").join(format!("sweep_{f}")),
        )?;
    }
    println!(
        "xtask sweep --study wrote docs/sweep-study.md and docs/figures/sweep_{{{}}}",
        STUDY_FIGURES.join(",")
    );
    Ok(())
}

pub(crate) fn run(args: &[String]) -> Result<(), DynError> {
    if matches!(args, [a] if a == "--study") {
        return study();
    }
    run_package(args)
}

/// What `cargo xtask sweep --help` prints after the package's help: the xtask's own option.
const STUDY_HELP: &str = "
cargo xtask sweep --study (alone; the xtask's own option): the robustness study of
docs/sweep-study.md, the paper's IMC and PID over controller.lambda1 = 0.005..0.05 s
x plant.m2 = 0.032..0.128 kg (10 x 10 points), into <target>/sweep/study; copies its
summary and heat maps to docs/sweep-study.md and docs/figures/sweep_*.png

(--monte-carlo [N], the Monte-Carlo study of docs/sweeps.md, is the package's option above:
into <target>/sweep/monte-carlo unless --out is given, resuming by default)";

/// `python -m scara_sweep args...` in the current directory, `SCARA_FMU_DIR` and
/// `SCARA_SWEEP_OUT` set to `<target>/fmu` and `<target>/sweep`, `SCARA_MASTER` to the
/// Rust master; the FMUs and the master built first (unless only the help is asked for,
/// which ends with [`STUDY_HELP`]).
fn run_package(args: &[String]) -> Result<(), DynError> {
    let root = project_root();
    if let Some(message) = missing_package(&root) {
        return Err(message.into());
    }
    let help = asks_for_help(args);
    let master = if help {
        None
    } else {
        libclang::ensure()?;
        fmu::build_and_package_quietly()?;
        Some(crate::scara_master_binary()?)
    };
    let python = python::venv_python()?.ok_or(
        "integration-tests/python/requirements.txt is missing: no venv for the sweep package",
    )?;
    let fmu_dir = target_dir().join("fmu");
    let mut cmd = Command::new(&python);
    cmd.args(python_args(args))
        .env("SCARA_FMU_DIR", &fmu_dir)
        .env("SCARA_SWEEP_OUT", target_dir().join("sweep"));
    if let Some(master) = &master {
        cmd.env("SCARA_MASTER", master);
    }
    let line = crate::display(&cmd);
    eprintln!("$ {line}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run `{line}`: {e}"))?;
    match status.code() {
        Some(0) => {
            if help {
                println!("{STUDY_HELP}");
            }
            Ok(())
        }
        // The package has said what went wrong (argparse's usage, or its error); its exit
        // code is ours.
        Some(code) => std::process::exit(code),
        None => Err("python -m scara_sweep was killed by a signal".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(args: &[&str]) -> Vec<String> {
        args.iter().map(|&a| a.to_owned()).collect()
    }

    #[test]
    fn arguments_are_passed_on_verbatim() {
        let args = strings(&[
            "--grid",
            "controller.lambda1=0.005:0.05:10",
            "--mode",
            "both",
            "--set",
            "plant.m2=0.08",
            "--disturbance",
            "tau1=-0.01",
            "--monte-carlo",
            "200",
            "--typo",
        ]);
        let got = python_args(&args);
        let mut want = strings(&["-m", "scara_sweep"]);
        want.extend(args);
        assert_eq!(
            got,
            want.iter()
                .map(Into::into)
                .collect::<Vec<std::ffi::OsString>>()
        );
        assert_eq!(
            python_args(&[]),
            strings(&["-m", "scara_sweep"])
                .iter()
                .map(Into::into)
                .collect::<Vec<std::ffi::OsString>>()
        );
    }

    #[test]
    fn help_is_the_packages_and_builds_nothing() {
        for help in ["--help", "-h", "help"] {
            let args = strings(&[help]);
            assert!(asks_for_help(&args));
            let got = python_args(&args);
            let want = if help == "-h" { "-h" } else { "--help" };
            assert_eq!(got.last().unwrap(), want);
        }
        assert!(!asks_for_help(&strings(&["--help", "--mode", "pid"])));
        assert!(!asks_for_help(&[]));
        // The help names the xtask's own option, with the flag of STUDY_ARGS' caller.
        assert!(
            STUDY_HELP.contains("cargo xtask sweep --study"),
            "{STUDY_HELP}"
        );
    }

    /// A checkout without `python/`, or with only part of the package, gets one clear error
    /// naming what is missing (before anything is built).
    #[test]
    fn a_missing_package_is_a_clear_error() {
        let root = std::env::temp_dir().join(format!("xtask-sweep-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        let e = missing_package(&root).unwrap();
        assert!(
            e.contains("python/scara_sweep")
                && e.contains("scara_sweep/__main__.py, pyproject.toml, requirements.txt")
                && e.contains("no sweep package"),
            "{e}"
        );
        let dir = root.join("python");
        std::fs::create_dir_all(dir.join("scara_sweep")).unwrap();
        for f in ["scara_sweep/__main__.py", "pyproject.toml"] {
            std::fs::write(dir.join(f), "").unwrap();
        }
        let e = missing_package(&root).unwrap();
        assert!(e.contains("lacks requirements.txt:"), "{e}");
        std::fs::write(dir.join("requirements.txt"), "").unwrap();
        assert_eq!(missing_package(&root), None);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
