//! The `scara-master` CLI's metrics, recording and paper options, run as a process on the
//! packaged archives (the plain CSV of `open-loop` and `closed-loop` is checked bit for bit in
//! `plant_fmu.rs` and `controller_fmu.rs`).

use std::process::{Command, Output};

use integration_tests::scara_master_bin;
use scara_master::{
    Fmu, Scenario,
    master::{Algorithm, CONTROLLER, PLANT},
    paper::{PAPER_CASES, PAPER_RECORD},
    run_scenario,
};

fn run_master(args: &[&str]) -> Output {
    // Build the archives here first, so that the child does not race other tests' builds.
    scara_master::ensure_fmus().unwrap();
    let out = Command::new(scara_master_bin())
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The table rows of `markdown_table` for `case`, joints 1 and 2.
fn assert_table(stdout: &str, case: &str) {
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines[0].starts_with("scenario: mode "), "{stdout}");
    assert!(
        lines.iter().any(|l| l.starts_with("| case | joint |")),
        "{stdout}"
    );
    for joint in [1, 2] {
        let row = format!("| {case} | {joint} |");
        assert_eq!(
            lines.iter().filter(|l| l.starts_with(&row)).count(),
            1,
            "{row}: {stdout}"
        );
    }
}

#[test]
fn closed_loop_metrics_and_out() {
    let out = run_master(&["closed-loop", "--mode", "pid", "--stop", "0.5", "--metrics"]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_table(&stdout, "PID");
    assert!(stdout.lines().next().unwrap().contains("controller.mode=2"));
    assert!(!stdout.contains("time,"), "no CSV with --metrics");

    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let out = run_master(&[
        "closed-loop",
        "--stop",
        "0.2",
        "--set",
        "controller.structure=2",
        "--record",
        "plant.x",
        "--record",
        "controller.model_theta1",
        "--disturbance",
        "tau1=0.01",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_table(&stdout, "IMC");
    assert!(stdout.lines().next().unwrap().contains("structure literal"));
    assert!(stdout.lines().next().unwrap().contains("tau1 += 0.01"));

    // The CSV holds the recorded columns, as the same scenario run in-process gives them.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time,theta1,theta2,tau1,tau2,plant.x,controller.model_theta1")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let scenario = Scenario {
        params: vec![("controller.structure", 2.0)],
        torque_offset: [0.01, 0.0],
        record: vec![(PLANT, "x"), (CONTROLLER, "model_theta1")],
        algorithm: Algorithm::GaussSeidel,
        order: None,
    };
    let want = run_scenario(
        &Fmu::plant().unwrap(),
        &Fmu::controller().unwrap(),
        &scenario,
        1e-3,
        0.2,
    )
    .unwrap();
    assert_eq!(rows.len(), want.rows.len());
    assert_eq!(rows.len(), 201);
    for (k, row) in rows.iter().enumerate() {
        let w = &want.rows[k];
        let expected = [
            w.time,
            w.theta[0],
            w.theta[1],
            w.tau[0],
            w.tau[1],
            want.recorded[k][0],
            want.recorded[k][1],
        ];
        assert_eq!(row.len(), 7);
        for (got, exp) in row.iter().zip(expected) {
            assert_eq!(got.to_bits(), exp.to_bits(), "row {k}");
        }
    }
    // The literal structure's internal model runs.
    assert!(rows.iter().any(|r| r[6] != 0.0));
}

/// `--metrics-json`: the metrics of the same run in-process, bit for bit, the scenario line
/// of `--metrics`, the row count of the CSV, which stays on stdout.
#[test]
fn closed_loop_metrics_json() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("m.json");
    let args = [
        "closed-loop",
        "--mode",
        "pid",
        "--stop",
        "0.4",
        "--set",
        "plant.m2=0.08",
        "--metrics-json",
        json.to_str().unwrap(),
    ];
    let out = run_master(&args);
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.starts_with("time,theta1,theta2,tau1,tau2\n"), "{csv}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["rows"], csv.lines().count() - 1);
    assert_eq!(v["rows"], 401);
    let with_table = run_master(&[&args[..], &["--metrics"]].concat());
    let table = String::from_utf8(with_table.stdout).unwrap();
    assert_eq!(v["scenario"], table.lines().next().unwrap());

    let (plant, controller) = (Fmu::plant().unwrap(), Fmu::controller().unwrap());
    let params = [("controller.mode", 2.0), ("plant.m2", 0.08)];
    let scenario = Scenario {
        params: params.to_vec(),
        torque_offset: [0.0; 2],
        record: vec![],
        algorithm: Algorithm::GaussSeidel,
        order: None,
    };
    let run = run_scenario(&plant, &controller, &scenario, 1e-3, 0.4).unwrap();
    let steps = scara_master::paper::controller_steps(&controller, &params).unwrap();
    let want = scara_master::paper::run_metrics(&run, steps);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 2);
    for (j, (got, m)) in joints.iter().zip(&want).enumerate() {
        assert_eq!(got["joint"], j + 1);
        let bits = |key: &str| got[key].as_f64().map(f64::to_bits);
        let expected = [
            ("rise_time", m.rise_time),
            ("settling_time", m.settling_time),
            ("overshoot_percent", m.overshoot_percent),
            ("max_deviation", m.max_deviation),
            ("peak_torque", Some(m.peak_torque)),
            ("final_error", Some(m.final_error)),
        ];
        for (key, value) in expected {
            assert_eq!(bits(key), value.map(f64::to_bits), "joint {}: {key}", j + 1);
            assert_eq!(
                got[key].is_null(),
                value.is_none(),
                "joint {}: {key}",
                j + 1
            );
        }
    }
    // Joint 1 steps, joint 2 holds.
    assert!(want[0].rise_time.is_some() && want[1].max_deviation.is_some());
}

#[test]
fn closed_loop_rejects_an_unknown_recorded_variable() {
    scara_master::ensure_fmus().unwrap();
    let out = Command::new(scara_master_bin())
        .args(["closed-loop", "--stop", "0.01", "--record", "plant.nope"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope"));
    let out = Command::new(scara_master_bin())
        .args(["closed-loop", "--mode", "lqr"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn paper_writes_every_case_and_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_master(&["paper", "--out-dir", dir.path().to_str().unwrap()]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let header = format!(
        "time,theta1,theta2,tau1,tau2,{}",
        PAPER_RECORD.map(|(_, n)| n).join(",")
    );
    assert_eq!(
        header,
        "time,theta1,theta2,tau1,tau2,x,y,theta1_ref_filtered,theta2_ref_filtered,\
         model_theta1,model_theta2"
    );
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for case in PAPER_CASES {
        let path = dir.path().join(format!("{}.csv", case.name));
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().next(), Some(header.as_str()), "{}", case.name);
        let rows = (case.stop / 1e-3).round() as usize + 1;
        assert_eq!(text.lines().count(), rows + 1, "{}", case.name);
        assert!(stdout.contains(&path.display().to_string()));
        assert!(report.contains(&format!("- `{}`: ", case.name)));
        for joint in [1, 2] {
            assert!(report.contains(&format!("| {} | {joint} |", case.name)));
        }
    }
    assert!(report.starts_with("# "));
    assert!(report.contains("under PID (paper: \"vibrating about 1 deg\")"));
    assert!(report.contains(
        "- jacobi (not in the paper; Jacobi master, master_delay = 0): θ1 \
         overshoot "
    ));
    assert!(report.contains("- jacobi_compensated (not in the paper; Jacobi master, "));
    // cases.json, which the FMPy cross-check reruns: each case as it ran, its parameters
    // (set values and overrides, exact) in the order they were set.
    let cases: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cases.json")).unwrap())
            .unwrap();
    let listed = cases["cases"].as_array().unwrap();
    assert_eq!(listed.len(), PAPER_CASES.len());
    for (json, case) in listed.iter().zip(PAPER_CASES) {
        assert_eq!(json["name"], case.name);
        assert_eq!(json["algorithm"], case.algorithm.name());
        assert_eq!(json["stop"].as_f64(), Some(case.stop));
        let parameters: Vec<(String, f64)> = json["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p[0].as_str().unwrap().to_owned(), p[1].as_f64().unwrap()))
            .collect();
        assert_eq!(parameters, case.parameters(), "{}", case.name);
    }
    assert!(stdout.contains(&dir.path().join("cases.json").display().to_string()));
}

/// The CSV of `closed-loop` with `args`, parsed.
fn closed_loop_rows(args: &[&str]) -> Vec<[f64; 5]> {
    let out = run_master(args);
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,theta1,theta2,tau1,tau2"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

#[test]
fn closed_loop_algorithm_option() {
    let base = ["closed-loop", "--stop", "0.3"];
    let with = |algorithm: &str| {
        let mut args = base.to_vec();
        args.extend(["--algorithm", algorithm]);
        closed_loop_rows(&args)
    };
    let (jacobi, gs) = (with("jacobi"), with("gauss-seidel"));
    let staggered = |order: &str| {
        let mut args = base.to_vec();
        args.extend(["--algorithm", "staggered", "--order", order]);
        closed_loop_rows(&args)
    };
    let (plant_first, controller_first) =
        (staggered("plant,controller"), staggered("controller,plant"));
    // Gauss-Seidel is the default; staggered's default order is controller, plant.
    assert_eq!(closed_loop_rows(&base), gs);
    assert_eq!(with("staggered"), controller_first);
    // Each CSV is the library's run, bit for bit.
    let (plant, controller) = (Fmu::plant().unwrap(), Fmu::controller().unwrap());
    for (rows, algorithm, order) in [
        (&jacobi, Algorithm::Jacobi, None),
        (&gs, Algorithm::GaussSeidel, None),
        (
            &plant_first,
            Algorithm::Staggered,
            Some(vec![PLANT, CONTROLLER]),
        ),
        (
            &controller_first,
            Algorithm::Staggered,
            Some(vec![CONTROLLER, PLANT]),
        ),
    ] {
        let scenario = Scenario {
            algorithm,
            order,
            ..Scenario::default()
        };
        let want = run_scenario(&plant, &controller, &scenario, 1e-3, 0.3).unwrap();
        assert_eq!(rows.len(), 301);
        assert_eq!(rows.len(), want.rows.len());
        for (k, (got, w)) in rows.iter().zip(&want.rows).enumerate() {
            let exp = [w.time, w.theta[0], w.theta[1], w.tau[0], w.tau[1]];
            assert_eq!(
                got.map(f64::to_bits),
                exp.map(f64::to_bits),
                "{algorithm} row {k}"
            );
        }
    }
    assert_ne!(jacobi, gs);

    let out = run_master(&[
        "closed-loop",
        "--stop",
        "0.3",
        "--algorithm",
        "jacobi",
        "--metrics",
    ]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_table(&stdout, "IMC");
    assert!(
        stdout.lines().next().unwrap().contains("algorithm jacobi"),
        "{stdout}"
    );

    // Bad values: exit code 2, nothing on stdout; the message names the option, the value
    // given (if any) and both algorithms, and the usage follows.
    for (args, needle) in [
        (
            &["closed-loop", "--algorithm", "gauss"][..],
            "invalid value 'gauss' for '--algorithm <gauss-seidel|jacobi|staggered>'",
        ),
        (
            &["closed-loop", "--algorithm"][..],
            "a value is required for '--algorithm <gauss-seidel|jacobi|staggered>'",
        ),
    ] {
        let out = Command::new(scara_master_bin())
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(
            stderr.contains("[possible values: gauss-seidel, jacobi, staggered]"),
            "{args:?}: {stderr}"
        );
        // The message and the hint, without the 13 lines of usage.
        assert!(
            stderr.ends_with("\nFor more information, try '--help'.\n")
                && !stderr.contains("Usage:"),
            "{stderr}"
        );
    }
}
