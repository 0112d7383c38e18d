//! `cargo xtask simulate [options] [--plot FILE.png]`: build the FMUs, then run plant and
//! controller in closed loop with the Rust master and print the step-response metrics:
//! `scara-master closed-loop --metrics [options]`, the options passed on unchanged.
//!
//! The options are the master's (one `clap` definition, `scara_master::cli`; `cargo xtask
//! simulate --help` prints them): defaults are the paper's (IMC, 1 ms, 0 to 1 s, the plant's
//! DefaultExperiment; Gauss-Seidel, `--algorithm jacobi`: the Jacobi master, one step of delay
//! on the controller's direct feedthrough). `--metrics` prints the metrics table only; with
//! `--out` the master also writes the CSV there. The master runs in the caller's working
//! directory, so every relative path (`--out`, `--metrics-json`, `--plant-fmu`, `--plot`) is
//! relative to it. Bad arguments and failed runs are the master's to report (`error: …`):
//! this command then exits with the master's exit code (2 for bad arguments, 1 for a failed
//! run) and adds nothing after its message.
//!
//! Each stage says what it does on stderr (`==> building the FMUs (profile release,
//! linux64)`, `==> packing the archives …`, `==> building the master …`, `==> running
//! scara-master closed-loop …`), with cargo's own progress.
//!
//! `--plot FILE.png` (this command's own option, not the master's) draws the run: the master
//! writes the CSV (to `--out`, else to `<target>/simulate/plot.csv`) with the references as
//! recorded columns (`controller.theta1_ref_filtered`, `controller.theta2_ref_filtered`, the
//! reference the controller follows; with `--trajectory` the trajectory's `theta1_ref`,
//! `theta2_ref`, which the CSV has anyway), then `python -m scara_sweep.plot_run CSV FILE.png`
//! (`python/scara_sweep/plot_run.py`) in the venv of the Python tests draws θ1, θ2 with their
//! references and τ1, τ2 against time. A run that fails is drawn up to the failure.

use std::path::Path;

use crate::{DynError, fmu, libclang, project_root, python, scara_master, target_dir};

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

/// The value of the option `name` in `args` (`--name value` or `--name=value`), if given.
fn option_value<'a>(args: &[&'a str], name: &str) -> Option<&'a str> {
    let eq = format!("{name}=");
    args.iter().enumerate().find_map(|(i, a)| {
        if *a == name {
            args.get(i + 1).copied()
        } else {
            a.strip_prefix(eq.as_str())
        }
    })
}

/// `args` without `--plot FILE` / `--plot=FILE`, and FILE: `Err` for `--plot` given twice or
/// without a file, and with `--summary` (which writes no CSV to draw).
fn split_plot<'a>(args: &[&'a str]) -> Result<(Vec<&'a str>, Option<&'a str>), String> {
    let mut rest = Vec::new();
    let mut plots = Vec::new();
    let mut i = 0;
    while i < args.len() {
        let a = args[i];
        if a == "--plot" {
            match args.get(i + 1) {
                Some(file) if !file.starts_with("--") => plots.push(*file),
                _ => return Err("--plot needs a file: --plot FILE.png".to_owned()),
            }
            i += 2;
            continue;
        }
        match a.strip_prefix("--plot=") {
            Some("") => return Err("--plot needs a file: --plot FILE.png".to_owned()),
            Some(file) => plots.push(file),
            None => rest.push(a),
        }
        i += 1;
    }
    match plots[..] {
        [] => Ok((rest, None)),
        [_, _, ..] => Err(format!(
            "--plot is given twice: `--plot {}` and `--plot {}`; give it once",
            plots[0], plots[1]
        )),
        [file] if rest.contains(&"--summary") => Err(format!(
            "--plot {file} cannot be used with --summary (it draws the CSV, which --summary \
             does not write)"
        )),
        [file] => Ok((rest, Some(file))),
    }
}

/// What `cargo xtask simulate --help` adds to the master's help: the option of this command.
const PLOT_HELP: &str = "
Option of cargo xtask simulate itself:
      --plot <FILE.png>
          Draw the run into FILE.png: theta1, theta2 and their references (deg), tau1, tau2
          (N.m) against time (python -m scara_sweep.plot_run in integration-tests/python/.venv).
          The references are recorded as columns controller.theta1_ref_filtered,
          controller.theta2_ref_filtered (with --trajectory: trajectory.theta1_ref,
          theta2_ref); the CSV is --out, else target/simulate/plot.csv";

/// The references the plot draws, as the master's `--record` columns, for a run without
/// `--trajectory` (whose CSV has `trajectory.theta1_ref`, `trajectory.theta2_ref` anyway):
/// the controller's reference after its reference filter (IMC; the raw step for PID).
const PLOT_REFERENCES: [&str; 2] = [
    "controller.theta1_ref_filtered",
    "controller.theta2_ref_filtered",
];

/// The master's arguments for a run drawn by `--plot`: `args` plus `--out csv` when they have
/// no `--out`, and, without `--trajectory`, `--record` of each of [`PLOT_REFERENCES`] not
/// recorded already (the master refuses a column recorded twice).
fn plot_args(args: &[&str], csv: Option<&str>) -> Vec<String> {
    let mut out: Vec<String> = args.iter().map(|a| (*a).to_owned()).collect();
    if let Some(csv) = csv {
        out.extend(["--out".to_owned(), csv.to_owned()]);
    }
    let trajectory = args
        .iter()
        .any(|a| *a == "--trajectory" || a.starts_with("--trajectory="));
    if !trajectory {
        let recorded: Vec<&str> = args
            .windows(2)
            .filter(|w| w[0] == "--record")
            .map(|w| w[1])
            .chain(args.iter().filter_map(|a| a.strip_prefix("--record=")))
            .collect();
        for column in PLOT_REFERENCES {
            if !recorded.contains(&column) {
                out.extend(["--record".to_owned(), column.to_owned()]);
            }
        }
    }
    out
}

pub(crate) fn run(args: &[&str]) -> Result<(), DynError> {
    let cwd = std::env::current_dir()?;
    let (args, plot) = match split_plot(args) {
        Ok(split) => split,
        // A bad command line, as the master says it (exit code 2).
        Err(e) => {
            eprintln!("error: {e}\n\nFor more information, try '--help'.");
            std::process::exit(2);
        }
    };
    libclang::ensure()?;
    if !asks_for_help(&args) {
        fmu::build_and_package_quietly()?;
    }
    let mut cmd = scara_master()?;
    // The CSV the plot draws: the user's --out, else one of ours.
    let plot_csv = plot.map(|_| match option_value(&args, "--out") {
        Some(out) => (cwd.join(out), false),
        None => (target_dir().join("simulate").join("plot.csv"), true),
    });
    let master: Vec<String> = match &plot_csv {
        None => master_args(&args).iter().map(|a| (*a).to_owned()).collect(),
        Some((csv, ours)) => {
            if *ours {
                std::fs::create_dir_all(csv.parent().expect("a file in a directory"))?;
            }
            let csv_arg = ours.then(|| csv.to_string_lossy().into_owned());
            let master = master_args(&args);
            plot_args(&master, csv_arg.as_deref())
        }
    };
    cmd.args(&master);
    cmd.current_dir(&cwd);
    eprintln!("==> running scara-master {}", master.join(" "));
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run scara-master: {e}"))?;
    let code = child_exit(status.code())?;
    if asks_for_help(&args) && code.is_none() {
        println!("{PLOT_HELP}");
    }
    if let (Some(png), Some((csv, _))) = (plot, &plot_csv) {
        // A failed run (exit code 1) is drawn up to the failure; bad arguments (2) wrote no CSV.
        if code.is_none_or(|c| c == 1) && csv.is_file() {
            draw(csv, &cwd.join(png))?;
            println!("plot: {png}");
        }
    }
    match code {
        None => Ok(()),
        // The master's message (`error: …`) is the last thing on stderr; its exit code is
        // ours.
        Some(code) => std::process::exit(code),
    }
}

/// `python -m scara_sweep.plot_run CSV PNG` in the venv of the Python tests (created if
/// missing, with matplotlib), in `python/` so that the package is found as it is.
fn draw(csv: &Path, png: &Path) -> Result<(), DynError> {
    eprintln!("==> drawing the run (python -m scara_sweep.plot_run)");
    let python = python::venv_python()?
        .ok_or("integration-tests/python/requirements.txt is missing: no venv for the plot")?;
    crate::run(
        std::process::Command::new(python)
            .args(["-m", "scara_sweep.plot_run"])
            .arg(csv)
            .arg(png)
            .current_dir(project_root().join(python::SWEEP_DIR)),
    )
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

    /// `--plot FILE` is this command's: taken out of the master's arguments, in both
    /// spellings; twice, without a file, or with `--summary` it is refused.
    #[test]
    fn plot_is_ours() {
        let (rest, plot) =
            split_plot(&["--mode", "pid", "--plot", "run.png", "--stop", "2"]).unwrap();
        assert_eq!(
            (rest, plot),
            (vec!["--mode", "pid", "--stop", "2"], Some("run.png"))
        );
        let (rest, plot) = split_plot(&["--plot=a/b.png"]).unwrap();
        assert_eq!((rest, plot), (vec![], Some("a/b.png")));
        assert_eq!(
            split_plot(&["--stop", "1"]).unwrap(),
            (vec!["--stop", "1"], None)
        );
        for (args, needle) in [
            (
                &["--plot", "a.png", "--plot=b.png"][..],
                "--plot is given twice: `--plot a.png` and `--plot b.png`",
            ),
            (&["--plot"][..], "--plot needs a file"),
            (&["--plot", "--stop", "1"][..], "--plot needs a file"),
            (&["--plot="][..], "--plot needs a file"),
            (
                &["--summary", "--plot", "a.png"][..],
                "cannot be used with --summary",
            ),
        ] {
            let e = split_plot(args).unwrap_err();
            assert!(e.contains(needle), "{args:?}: {e}");
        }
    }

    /// The plotted run's CSV has the references: the controller's filtered ones, recorded
    /// unless they already are (and not with --trajectory, whose columns have them), and an
    /// `--out` of ours only when the user gave none.
    #[test]
    fn a_plotted_run_records_its_references() {
        let args = ["closed-loop", "--metrics"];
        assert_eq!(
            plot_args(&args, Some("/t/plot.csv")),
            [
                "closed-loop",
                "--metrics",
                "--out",
                "/t/plot.csv",
                "--record",
                "controller.theta1_ref_filtered",
                "--record",
                "controller.theta2_ref_filtered"
            ]
        );
        let args = [
            "closed-loop",
            "--out",
            "r.csv",
            "--record",
            "controller.theta2_ref_filtered",
        ];
        assert_eq!(
            plot_args(&args, None),
            [
                "closed-loop",
                "--out",
                "r.csv",
                "--record",
                "controller.theta2_ref_filtered",
                "--record",
                "controller.theta1_ref_filtered"
            ]
        );
        let args = ["closed-loop", "--trajectory", "line"];
        assert_eq!(plot_args(&args, None), args);
        let args = ["closed-loop", "--trajectory=circle"];
        assert_eq!(plot_args(&args, None), args);
        assert_eq!(option_value(&["--out", "x.csv"], "--out"), Some("x.csv"));
        assert_eq!(option_value(&["--out=y.csv"], "--out"), Some("y.csv"));
        assert_eq!(option_value(&["--outx"], "--out"), None);
    }
}
