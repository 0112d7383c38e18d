//! The `scara-master` command line's answers to a user's first hour (the "first hour" issue,
//! items 1, 2, 4 and 5), run as a process on the packaged archives: exit codes, the text on
//! stderr, what is kept on stdout and in `--out`. The README's `cargo xtask simulate`
//! examples are run here too (as the `scara-master closed-loop --metrics …` they run).
//!
//! `cargo xtask simulate`'s own part (the master's exit code passed on, no `cargo run …` line
//! after its message) is a unit test of `xtask/src/simulate.rs`: running cargo from a test is
//! too heavy.

use std::{
    path::Path,
    process::{Command, Output},
};

use integration_tests::scara_master_bin;

/// `scara-master args` in `dir` (or the current directory).
fn master_in(dir: Option<&Path>, args: &[&str]) -> Output {
    // Build the archives here first, so that the child does not race other tests' builds.
    scara_master::ensure_fmus().unwrap();
    let mut cmd = Command::new(scara_master_bin());
    cmd.args(args).env_remove("RUST_LOG");
    if let Some(dir) = dir {
        cmd.current_dir(dir);
    }
    cmd.output().unwrap()
}

fn master(args: &[&str]) -> Output {
    master_in(None, args)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A failed command: its exit code, empty stdout, and stderr (which never ends with the
/// internal `cargo run …` line, nor mentions it).
fn refused(args: &[&str], code: i32) -> String {
    let out = master(args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: {}", text(&out.stdout));
    assert!(!stderr.contains("cargo run"), "{args:?}: {stderr}");
    stderr
}

/// The line after a refused command line's message (clap's wording; no usage block).
const HELP_HINT: &str = "\n\nFor more information, try '--help'.\n";

/// A bad command line: exit code 2, clap's `error: invalid value …` naming the value and the
/// message on one line, then only the hint (item 12 of the front-door issue: no 13-line
/// usage block after a `--set` error).
fn bad_set(value: &str) -> String {
    let stderr = refused(&["closed-loop", "--metrics", "--set", value], 2);
    assert!(
        stderr.starts_with(&format!(
            "error: invalid value '{value}' for '--set <plant.name=value|controller.name=value>': "
        )),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 3, "{stderr}");
    assert!(stderr.ends_with(HELP_HINT), "{stderr}");
    stderr
}

/// The CSV rows of `text` (after the header `time,theta1,theta2,tau1,tau2`).
fn rows(text: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,theta1,theta2,tau1,tau2"), "{text}");
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// Item 1: a diverging run prints the FMU's message by default, fails with one line saying
/// when, keeps the rows up to the failure in `--out` (and on stdout without it), exits 1.
/// The FMU's message is printed once: in that line (front-door issue, item 12).
#[test]
fn a_diverging_run_says_when_and_keeps_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let csv_arg = csv.to_str().unwrap();
    for (args, t) in [
        (&["--step", "0.05"][..], "0.2"),
        (&["--step", "0.02"], "0.2"),
        (&["--step", "0.3"], "0.6"),
        (&["--mode", "pid", "--step", "0.01"], "0.39"),
    ] {
        let mut all = vec!["closed-loop", "--metrics"];
        all.extend(args);
        all.extend(["--out", csv_arg]);
        let stderr = refused(&all, 1);
        let lines: Vec<&str> = stderr.lines().collect();
        let step = args[args.len() - 1];
        // The FMU's own message, by default (no RUST_LOG), once: quoted by the last line.
        let fmu = format!(
            "fmi2DoStep: step from t = {t} with h = {step} failed: non-finite value in the \
             SCARA dynamics (tau1 = "
        );
        assert_eq!(stderr.matches(&fmu).count(), 1, "{args:?}: {stderr}");
        assert!(!stderr.contains("plant [Discard]"), "{args:?}: {stderr}");
        // The last line: what happened and when, with the FMU's message.
        let last = lines.last().unwrap();
        assert!(
            last.starts_with(&format!(
                "error: closed loop diverged at t = {t} s: plant: fmi2DoStep: step from t = \
                 {t} with h = {step} failed: non-finite value in the SCARA dynamics (tau1 = "
            )),
            "{args:?}: {stderr}"
        );
        assert_eq!(lines.iter().filter(|l| l.starts_with("error:")).count(), 1);
        // The trajectory up to the failure: every point from 0 to t.
        let rows = rows(&std::fs::read_to_string(&csv).unwrap());
        let t: f64 = t.parse().unwrap();
        let h: f64 = step.parse().unwrap();
        assert_eq!(rows.len(), (t / h).round() as usize + 1, "{args:?}");
        assert_eq!(rows[0][0], 0.0);
        assert!((rows.last().unwrap()[0] - t).abs() < 1e-12, "{args:?}");
        assert!(
            stderr.contains(&format!(
                "{csv_arg}: the {} rows from t = 0 to ",
                rows.len()
            )),
            "{stderr}"
        );
        std::fs::remove_file(&csv).unwrap();
    }
    // Without --out or --metrics the CSV goes to stdout, up to the failure, and the run fails.
    let out = master(&["closed-loop", "--step", "0.05"]);
    assert_eq!(out.status.code(), Some(1));
    let stdout = text(&out.stdout);
    assert_eq!(rows(&stdout).len(), 5, "{stdout}");
    assert!(
        text(&out.stderr)
            .lines()
            .last()
            .unwrap()
            .starts_with("error: closed loop diverged at t = 0.2 s: plant: ")
    );
    // --summary fails the same way.
    let stderr = refused(&["closed-loop", "--summary", "--step", "0.05"], 1);
    assert!(
        stderr.contains("error: closed loop diverged at t = 0.2 s: plant: fmi2DoStep: "),
        "{stderr}"
    );
}

/// Item 1: a run that does not diverge prints nothing on stderr.
#[test]
fn a_good_run_is_quiet() {
    let out = master(&["closed-loop", "--metrics", "--stop", "0.2"]);
    assert!(out.status.success());
    assert_eq!(text(&out.stderr), "");
}

/// Item 2: `--record` with `--metrics` and without `--out` shows each recorded variable's
/// final value, minimum and maximum in its display unit (the CSV's values, in deg).
#[test]
fn recorded_variables_are_shown_with_the_metrics() {
    let args = [
        "closed-loop",
        "--metrics",
        "--stop",
        "0.3",
        "--set",
        "controller.structure=2",
        "--record",
        "controller.model_theta1",
        "--record",
        "plant.x",
    ];
    let out = master(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("| IMC | 1 |"), "{stdout}");
    assert!(
        stdout.contains("\n| recorded | unit | final | min | max |\n|---|---|---|---|---|\n"),
        "{stdout}"
    );
    let cells = |name: &str| -> Vec<String> {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("{name}: {stdout}"));
        line.split('|').map(|c| c.trim().to_owned()).collect()
    };
    // The same run's CSV (in the CSV's columns: rad, m).
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("r.csv");
    let mut with_out = args.to_vec();
    with_out.extend(["--out", csv.to_str().unwrap()]);
    assert!(master(&with_out).status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let columns: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for (name, col, unit, factor) in [
        (
            "controller.model_theta1",
            5,
            "deg",
            180.0 / std::f64::consts::PI,
        ),
        // x is shown in its display unit, mm (the CSV keeps m).
        ("plant.x", 6, "mm", 1000.0),
    ] {
        let c = cells(name);
        assert_eq!(c[2], unit, "{name}: {c:?}");
        let series: Vec<f64> = columns.iter().map(|r| r[col] * factor).collect();
        let want = [
            *series.last().unwrap(),
            series.iter().copied().fold(f64::INFINITY, f64::min),
            series.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ];
        for (cell, want) in c[3..6].iter().zip(want) {
            let got: f64 = cell.parse().unwrap();
            assert!(
                (got - want).abs() <= 1e-6 * want.abs().max(1e-9),
                "{name}: {got} vs {want}"
            );
        }
    }
    // The literal structure's internal model moves.
    assert_ne!(cells("controller.model_theta1")[5], "0");
}

/// Item 4: a unit on the command line converts (45deg is π/4 rad: the same run as the SI
/// value), a unit that does not fit is refused, and `--help` shows units and start values.
#[test]
fn units_on_the_command_line() {
    let run = |value: &str| {
        let out = master(&[
            "closed-loop",
            "--metrics",
            "--stop",
            "0.3",
            "--set",
            &format!("controller.step_theta1={value}"),
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    let deg = run("45deg");
    assert_eq!(deg, run(&format!("{}", std::f64::consts::FRAC_PI_4)));
    assert!(
        deg.lines()
            .next()
            .unwrap()
            .contains("overrides: controller.step_theta1=0.785398163397"),
        "{deg}"
    );
    assert_ne!(deg, run("45"));

    let e = bad_set("controller.step_theta1=45mm");
    assert!(
        e.contains(
            "`mm` is not a unit of controller.step_theta1 (its unit is rad; give rad|deg or a \
             plain number in rad)"
        ),
        "{e}"
    );
    let e = bad_set("controller.n1=3deg");
    assert!(e.contains("`deg`: controller.n1 has no unit"), "{e}");

    let out = master(&["closed-loop", "--help"]);
    assert!(out.status.success());
    let help: Vec<String> = text(&out.stdout)
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect();
    for line in [
        "controller.step_theta1 rad|deg 0.5235988 = 30 deg",
        "controller.step_time s 0.1",
        "plant.m2 kg 0.064",
        "plant.theta1_start rad|deg 0",
        "controller.Kp1 N.m/rad 0.5",
    ] {
        assert!(help.iter().any(|l| l == line), "{line}: {help:#?}");
    }
    let out = master(&["open-loop", "--help"]);
    let help = text(&out.stdout);
    assert!(help.contains("theta1_start") && !help.contains("plant.theta1_start"));
}

/// Item 5: no silent no-ops, no meaningless numbers, nothing given twice, unknown names
/// answered with the valid ones, closest first.
#[test]
fn silent_no_ops_are_refused() {
    let e = bad_set("plant.tau1=3");
    assert!(
        e.contains(
            "plant.tau1 is connected to controller.tau1 (the master sets it every step); use \
             --disturbance tau1=3 to add a torque"
        ),
        "{e}"
    );
    let e = bad_set("controller.theta1=0.1");
    assert!(
        e.contains("controller.theta1 is connected to plant.theta1"),
        "{e}"
    );
    for value in ["controller.reference=2", "controller.theta2_ref=0.5"] {
        let e = bad_set(value);
        assert!(e.contains("ScaraTrajectory"), "{e}");
        assert!(
            e.contains("(controller.step_time, controller.step_theta1"),
            "{e}"
        );
    }
    let e = bad_set("plant.theta1=1");
    assert!(e.contains("plant.theta1 is an output of ScaraPlant"), "{e}");
    let e = bad_set("controller.lamda1=0.02");
    assert!(
        e.contains(
            "ScaraController has no variable `lamda1`; its parameters, closest first: lambda1, \
             lambda2, "
        ),
        "{e}"
    );
    let e = refused(&["open-loop", "--set", "tau1=3"], 2);
    assert!(
        e.contains("tau1 is the input the open loop sets every step; use --tau1 3"),
        "{e}"
    );

    // Given twice, or contradicting: exit 2 with the closed-loop usage.
    for (args, needle) in [
        (
            &["--mode", "pid", "--set", "controller.mode=1"][..],
            "error: controller.mode is given twice: `--mode pid` and `--set controller.mode=1`; \
             give it once",
        ),
        (
            &["--stop", "0.5", "--stop", "1"][..],
            "error: the argument '--stop <s>' cannot be used multiple times",
        ),
        (
            &["--disturbance", "tau2=0.01", "--disturbance", "tau2=0"][..],
            "error: --disturbance tau2 is given twice",
        ),
    ] {
        let mut all = vec!["closed-loop", "--metrics"];
        all.extend(args);
        let e = refused(&all, 2);
        assert!(e.starts_with(needle), "{args:?}: {e}");
        // clap's own message for an option given twice shows the usage; ours is one line
        // and the hint.
        assert!(
            e.contains("Usage: scara-master closed-loop") || e.ends_with(HELP_HINT),
            "{e}"
        );
    }

    // A window that ends before the step: no metrics of a step that never came.
    let out = master(&["closed-loop", "--metrics", "--stop", "0.05"]);
    assert!(out.status.success());
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains(
            "no step in the window: the reference steps at t = 0.1 s (controller.step_time), \
             not before the stop time 0.05 s"
        ),
        "{stdout}"
    );
    assert!(!stdout.contains("| IMC |"), "{stdout}");
    // With the step inside it, the table is back.
    let out = master(&[
        "closed-loop",
        "--metrics",
        "--stop",
        "0.05",
        "--set",
        "controller.step_time=0.01",
    ]);
    assert!(text(&out.stdout).contains("| IMC | 1 |"));
}

/// The `cargo xtask simulate` examples of the README (section "One run") and of docs/usage.md
/// (section "`cargo xtask simulate`: examples") do what their text says: each runs, prints
/// the metrics, writes the `--out` file with the `--record`ed columns, and shows each
/// recorded variable; the README's plain run prints exactly the output the README shows.
#[test]
fn the_readme_examples_run() {
    // The README's example run and the example list of docs/usage.md, as they are written.
    let sections: Vec<String> = [
        ("README.md", "\n## One run\n"),
        ("docs/usage.md", "\n## `cargo xtask simulate`: examples\n"),
    ]
    .iter()
    .map(|(file, heading)| {
        let text = std::fs::read_to_string(integration_tests::archive::workspace_root().join(file))
            .unwrap();
        let section = text
            .split(heading)
            .nth(1)
            .and_then(|s| s.split("\n## ").next())
            .unwrap_or_else(|| panic!("{file} has no section {heading:?}"));
        section.to_owned()
    })
    .collect();
    let examples: Vec<Vec<&str>> = sections
        .iter()
        .flat_map(|section| section.lines())
        .filter_map(|l| l.strip_prefix("cargo xtask simulate"))
        .map(|l| l.split('#').next().unwrap().split_whitespace().collect())
        .collect();
    assert!(examples.len() >= 5, "{examples:?}");
    assert!(
        examples.contains(&vec![]),
        "the README's plain run: {examples:?}"
    );
    // What the README shows its plain run to print.
    let shown = sections[0]
        .split("```\n")
        .find(|b| b.starts_with("scenario:"))
        .expect("the README shows the output of its run");
    for mut args in examples {
        // `--plot FILE` is the xtask's own option (the figure: test_plot_run.py): the master
        // gets the reference columns recorded instead, as `cargo xtask simulate` passes them.
        if let Some(i) = args.iter().position(|a| *a == "--plot") {
            args.drain(i..i + 2);
            args.extend([
                "--record",
                "controller.theta1_ref_filtered",
                "--record",
                "controller.theta2_ref_filtered",
            ]);
        }
        let dir = tempfile::tempdir().unwrap();
        let mut all = vec!["closed-loop", "--metrics"];
        all.extend(&args);
        let out = master_in(Some(dir.path()), &all);
        let stdout = text(&out.stdout);
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
        assert_eq!(text(&out.stderr), "", "{args:?}");
        assert!(stdout.contains(" | 1 | "), "{args:?}: {stdout}");
        if args.is_empty() {
            assert_eq!(stdout, shown, "the README's run prints something else");
        }
        let recorded: Vec<&str> = args
            .windows(2)
            .filter(|w| w[0] == "--record")
            .map(|w| w[1])
            .collect();
        for name in &recorded {
            assert!(
                stdout.contains(&format!("\n| {name} | ")),
                "{args:?}: {stdout}"
            );
        }
        if let Some(w) = args.windows(2).find(|w| w[0] == "--out") {
            let csv = std::fs::read_to_string(dir.path().join(w[1])).unwrap();
            let mut header = "time,theta1,theta2,tau1,tau2".to_owned();
            for name in &recorded {
                header.push(',');
                header.push_str(name);
            }
            assert_eq!(csv.lines().next(), Some(header.as_str()), "{args:?}");
        }
    }
}

/// `--trajectory` refused as a process: exit code 2, nothing on stdout, clap's message or
/// ours, then the usage of `closed-loop` (which lists the option).
#[test]
fn trajectory_usage_errors() {
    for (args, needle) in [
        (
            &["--trajectory", "spiral"][..],
            "error: invalid value 'spiral' for '--trajectory <line|circle>'",
        ),
        (
            &["--trajectory", "line", "--trajectory", "circle"][..],
            "error: the argument '--trajectory <line|circle>' cannot be used multiple times",
        ),
        (
            &[
                "--trajectory",
                "circle",
                "--set",
                "plant.theta1_start=30deg",
            ][..],
            "error: `--set plant.theta1_start=30deg` conflicts with trajectory.theta1_start=0 \
             (the start value of ScaraTrajectory)",
        ),
    ] {
        let mut all = vec!["closed-loop", "--metrics"];
        all.extend(args);
        let e = refused(&all, 2);
        assert!(e.starts_with(needle), "{args:?}: {e}");
        assert!(
            e.contains("Usage: scara-master closed-loop") || e.ends_with(HELP_HINT),
            "{e}"
        );
    }
}

/// The guard rails (front-door issue, item 7): legal but almost surely unintended inputs run,
/// each with one `warning: ` line on stderr before the run; the paper's run has none.
#[test]
fn implausible_inputs_warn_and_run() {
    for (args, warning) in [
        (
            &["--set", "controller.step_theta1=45"][..],
            "warning: controller.step_theta1=45: 45 rad = 2578°; did you mean 45deg?",
        ),
        (
            &["--step", "2"][..],
            "warning: --step 2 s is more than a tenth of the 1 s run: the response is sampled \
             too coarsely to measure",
        ),
        (
            &["--stop", "0.05"][..],
            "warning: --stop 0.05 s ends before the reference step at controller.step_time = \
             0.1 s: no step response to measure",
        ),
    ] {
        let mut all = vec!["closed-loop", "--metrics"];
        all.extend(args);
        let out = master(&all);
        let stderr = text(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        assert_eq!(stderr, format!("{warning}\n"), "{args:?}");
        assert!(
            text(&out.stdout).starts_with("scenario: "),
            "{args:?}: the run happened"
        );
    }
    // 45deg, a step well within a tenth of the window, a stop after the step: no warning.
    for args in [
        &["--set", "controller.step_theta1=45deg"][..],
        &["--step", "0.002"],
        &["--stop", "0.2", "--set", "controller.step_time=0.1"],
        &[],
    ] {
        let mut all = vec!["closed-loop", "--metrics"];
        all.extend(args);
        let out = master(&all);
        assert!(out.status.success());
        assert_eq!(text(&out.stderr), "", "{args:?}");
    }
}

/// An archive given for another FMU's option is named as what it is, before anything is
/// set (front-door issue, item 12; it said "ScaraPlant has no variable `theta1_ref`").
#[test]
fn a_wrong_archive_is_named() {
    let fmu = scara_master::fmu_dir();
    let controller = fmu.join("ScaraController.fmu");
    let plant = fmu.join("ScaraPlant.fmu");
    for (option, path, what, not) in [
        ("--plant-fmu", &controller, "ScaraController", "ScaraPlant"),
        ("--controller-fmu", &plant, "ScaraPlant", "ScaraController"),
    ] {
        let path = path.to_str().unwrap();
        let e = refused(&["closed-loop", "--metrics", option, path], 1);
        assert_eq!(
            e,
            format!("error: {option} {path} is {what}, not {not}\n"),
            "{option}"
        );
    }
    let e = refused(
        &[
            "closed-loop",
            "--trajectory",
            "line",
            "--trajectory-fmu",
            plant.to_str().unwrap(),
        ],
        1,
    );
    assert!(e.ends_with("is ScaraPlant, not ScaraTrajectory\n"), "{e}");
    let e = refused(&["open-loop", "--fmu", controller.to_str().unwrap()], 1);
    assert!(e.ends_with("is ScaraController, not ScaraPlant\n"), "{e}");
}

/// Relative paths are the caller's: `--out`, `--metrics-json` and `--plant-fmu` given
/// relative to the working directory are read and written there.
#[test]
fn relative_paths_are_the_callers() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        scara_master::fmu_dir().join("ScaraPlant.fmu"),
        dir.path().join("p.fmu"),
    )
    .unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let out = master_in(
        Some(dir.path()),
        &[
            "closed-loop",
            "--stop",
            "0.2",
            "--plant-fmu",
            "p.fmu",
            "--out",
            "sub/r.csv",
            "--metrics-json",
            "m.json",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(dir.path().join("sub/r.csv").is_file());
    assert!(dir.path().join("m.json").is_file());
}

/// `closed-loop --help` names only options closed-loop takes (it said `--tau1`, an option
/// of open-loop); every number printed is free of float noise (a circle's default stop is
/// 0.1 + 1 + 0.3 s, `1.4000000000000001` in f64 arithmetic).
#[test]
fn help_and_numbers_say_what_is_true() {
    let out = master(&["closed-loop", "--help"]);
    let help = text(&out.stdout);
    assert!(!help.contains("--tau"), "{help}");
    assert!(help.contains("--disturbance"), "{help}");
    let out = master(&["open-loop", "--help"]);
    assert!(text(&out.stdout).contains("The torques are --tau1, --tau2."));
    let out = master(&["closed-loop", "--metrics", "--trajectory", "circle"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let first = stdout.lines().next().unwrap();
    assert!(first.contains(", stop = 1.4 s,"), "{first}");
}
