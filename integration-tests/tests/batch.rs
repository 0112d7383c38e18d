//! `scara-master batch` (scara-master/src/batch.rs) run as a process on the packaged archives,
//! against independent runs of the same points: `scara-master closed-loop --metrics-json` (the
//! metrics, bit for bit) and its CSV (the series, bit for bit), each in a process of its own;
//! instance reuse against a fresh process; failures as points; bad lines as exit status 2.

use std::{
    io::{BufRead, BufReader, Write},
    process::{Command, Output, Stdio},
};

use integration_tests::scara_master_bin;
use scara_master::FmiVersion;
use serde_json::Value;

/// The metric keys of an answer and the field of `--metrics-json`'s joint each comes from.
const METRICS: [(&str, &str); 6] = [
    ("rise_time", "rise_time"),
    ("settling_time", "settling_time"),
    ("overshoot", "overshoot_percent"),
    ("max_deviation", "max_deviation"),
    ("peak_torque", "peak_torque"),
    ("final_error", "final_error"),
];

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The archive options of `command` (`batch` or `closed-loop`) for the archives of the FMI
/// version `args` name: the packaged archives, built here first, given by path so that the
/// child neither races other tests' builds nor checks their age itself.
fn archives(args: &[&str]) -> Vec<String> {
    let version = match args.windows(2).find(|w| w[0] == "--fmi-version") {
        Some(w) if w[1] == "3" => FmiVersion::V3,
        _ => FmiVersion::V2,
    };
    scara_master::ensure_fmus_version(version).unwrap();
    let (plant, controller) = match args[0] {
        "batch" => ("--plant", "--controller"),
        _ => ("--plant-fmu", "--controller-fmu"),
    };
    let path = |id: &str| {
        scara_master::archive::fmu_path_version(id, version)
            .to_str()
            .unwrap()
            .to_owned()
    };
    vec![
        plant.to_owned(),
        path(fmu_registry::plant::PLANT.model_identifier),
        controller.to_owned(),
        path(fmu_registry::controller::CONTROLLER.model_identifier),
    ]
}

/// `scara-master args` (and [`archives`]) with `input` on stdin, to its end.
fn master_with_input(args: &[&str], input: &str) -> Output {
    let mut child = Command::new(scara_master_bin())
        .args(args)
        .args(archives(args))
        .env_remove("RUST_LOG")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_owned();
    // Written from a thread: the answers are read while the requests are still going in.
    let writer = std::thread::spawn(move || {
        // A process that exits early (status 2) closes its stdin: a broken pipe is fine.
        let _ = stdin.write_all(input.as_bytes());
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

/// The answer lines of `scara-master batch` for `lines` (which must all be answered, exit 0,
/// nothing on stderr).
fn batch(args: &[&str], lines: &[String]) -> Vec<String> {
    let mut all = vec!["batch"];
    all.extend(args);
    let input: String = lines.iter().map(|l| format!("{l}\n")).collect();
    let out = master_with_input(&all, &input);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stderr), "", "stderr stays empty");
    let answers: Vec<String> = text(&out.stdout).lines().map(str::to_owned).collect();
    let requests = lines.iter().filter(|l| !l.trim().is_empty()).count();
    assert_eq!(answers.len(), requests, "one answer per request");
    answers
}

fn json(line: &str) -> Value {
    serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"))
}

/// The CSV rows of `closed-loop` (time, theta1, theta2, tau1, tau2).
fn csv_rows(csv: &str) -> Vec<[f64; 5]> {
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time,theta1,theta2,tau1,tau2"), "{csv}");
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

/// One point, as the two commands take it.
struct Case {
    name: &'static str,
    /// The request's `params`, `step`, `stop`, `disturbance` (JSON).
    request: &'static str,
    /// The same run's `closed-loop` options.
    args: &'static [&'static str],
}

const CASES: [Case; 6] = [
    Case {
        name: "IMC, nothing set",
        request: r#""params": []"#,
        args: &[],
    },
    Case {
        name: "PID on a heavier link 2",
        request: r#""params": [["controller.mode", 2.0], ["plant.m2", 0.08]]"#,
        args: &["--mode", "pid", "--set", "plant.m2=0.08"],
    },
    Case {
        name: "both joints step, literal structure",
        request: r#""params": [["controller.step_theta2", 0.3], ["controller.structure", 2],
                     ["controller.lambda1", 0.02]]"#,
        args: &[
            "--set",
            "controller.step_theta2=0.3",
            "--set",
            "controller.structure=2",
            "--set",
            "controller.lambda1=0.02",
        ],
    },
    Case {
        name: "a disturbance",
        request: r#""params": [], "disturbance": [0.01, -0.005]"#,
        args: &["--disturbance", "tau1=0.01", "--disturbance", "tau2=-0.005"],
    },
    Case {
        name: "a finer step, a longer run",
        request: r#""params": [["plant.m2", 0.05]], "step": 0.0005, "stop": 1.5"#,
        args: &[
            "--set",
            "plant.m2=0.05",
            "--step",
            "0.0005",
            "--stop",
            "1.5",
        ],
    },
    Case {
        name: "a step that does not divide the run",
        request: r#""params": [["controller.mode", 2]], "step": 0.003, "stop": 0.5"#,
        args: &["--mode", "pid", "--step", "0.003", "--stop", "0.5"],
    },
];

/// A request line for `case` (its JSON on one line).
fn request(id: &str, case: &Case, series: bool) -> String {
    let fields = case
        .request
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    format!(r#"{{"id": {id}, {fields}, "series": {series}}}"#)
}

/// `closed-loop <args> --metrics-json FILE`: its CSV rows (stdout) and its JSON.
fn closed_loop(args: &[&str], fmi_version: &str) -> (Vec<[f64; 5]>, Value) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.json");
    let mut all = vec!["closed-loop", "--fmi-version", fmi_version];
    all.extend(args);
    all.extend(["--metrics-json", file.to_str().unwrap()]);
    let out = master_with_input(&all, "");
    assert!(out.status.success(), "{all:?}: {}", text(&out.stderr));
    let rows = csv_rows(&text(&out.stdout));
    let metrics = json(&std::fs::read_to_string(&file).unwrap());
    (rows, metrics)
}

/// `answer`'s metrics equal `closed-loop --metrics-json`'s bit for bit (`null` as `null`),
/// and its series the CSV's rows.
fn assert_same_run(name: &str, answer: &Value, rows: &[[f64; 5]], metrics: &Value) {
    assert_eq!(answer["status"], "ok", "{name}: {answer}");
    assert_eq!(answer["message"], "", "{name}");
    assert_eq!(answer["rows"], metrics["rows"], "{name}");
    assert_eq!(answer["rows"].as_u64(), Some(rows.len() as u64), "{name}");
    let m = &answer["metrics"];
    assert_eq!(m.as_object().unwrap().len(), 12, "{name}: {m}");
    for (j, joint) in metrics["joints"].as_array().unwrap().iter().enumerate() {
        for (key, field) in METRICS {
            let key = format!("{key}_{}", j + 1);
            let (got, want) = (&m[&key], &joint[field]);
            assert_eq!(
                got.is_null(),
                want.is_null(),
                "{name}: {key}: {got} vs {want}"
            );
            assert_eq!(
                got.as_f64().map(f64::to_bits),
                want.as_f64().map(f64::to_bits),
                "{name}: {key}: {got} vs {want}"
            );
        }
    }
    for (c, column) in ["time", "theta1", "theta2", "tau1", "tau2"]
        .iter()
        .enumerate()
    {
        let series = answer[column].as_array().unwrap();
        assert_eq!(series.len(), rows.len(), "{name}: {column}");
        for (k, (got, row)) in series.iter().zip(rows).enumerate() {
            assert_eq!(
                got.as_f64().unwrap().to_bits(),
                row[c].to_bits(),
                "{name}: {column}[{k}]"
            );
        }
    }
}

/// Every case through one batch process, against `closed-loop` of the same options: equal
/// metrics and rows, bit for bit, on FMI 2.0 and on FMI 3.0.
#[test]
fn points_equal_closed_loop_runs() {
    let lines: Vec<String> = CASES
        .iter()
        .enumerate()
        .map(|(i, c)| request(&i.to_string(), c, true))
        .collect();
    for version in ["2", "3"] {
        let answers = batch(&["--fmi-version", version], &lines);
        for (i, (case, answer)) in CASES.iter().zip(&answers).enumerate() {
            let answer = json(answer);
            assert_eq!(answer["id"], i, "{answer}");
            let (rows, metrics) = closed_loop(case.args, version);
            let name = format!("{} (FMI {version})", case.name);
            assert_same_run(&name, &answer, &rows, &metrics);
        }
    }
}

/// Without `"series": true` an answer has exactly the fields id, status, message, rows,
/// metrics; with it the five columns too.
#[test]
fn series_only_when_asked() {
    let answers = batch(
        &[],
        &[
            request("1", &CASES[0], false),
            request("2", &CASES[0], true),
        ],
    );
    let keys = |a: &str| -> Vec<String> { json(a).as_object().unwrap().keys().cloned().collect() };
    let mut plain = keys(&answers[0]);
    plain.sort();
    assert_eq!(plain, ["id", "message", "metrics", "rows", "status"]);
    let mut full = keys(&answers[1]);
    full.sort();
    assert_eq!(
        full,
        [
            "id", "message", "metrics", "rows", "status", "tau1", "tau2", "theta1", "theta2",
            "time"
        ]
    );
    assert_eq!(json(&answers[0])["metrics"], json(&answers[1])["metrics"]);
}

/// The FMU's message of a diverging run, as `closed-loop` quotes it: the text after
/// `error: closed loop diverged at t = <t> s: plant: `, and its CSV rows up to the failure.
fn diverged(args: &[&str], t: &str) -> (String, Vec<[f64; 5]>) {
    let mut all = vec!["closed-loop"];
    all.extend(args);
    let out = master_with_input(&all, "");
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    let prefix = format!("error: closed loop diverged at t = {t} s: plant: ");
    let last = stderr.lines().last().unwrap();
    let message = last
        .strip_prefix(&prefix)
        .unwrap_or_else(|| panic!("{stderr}"));
    (message.to_owned(), csv_rows(&text(&out.stdout)))
}

/// A diverging point fails with the plant's message and when, keeps its rows up to the
/// failure; the next point runs on new instances and is the point a fresh process gives.
#[test]
fn a_diverging_point_fails_and_the_next_one_is_ok() {
    let diverging = r#"{"id": "d", "params": [], "step": 0.05, "series": true}"#.to_owned();
    let pid = r#"{"id": "p", "params": [["controller.mode", 2]], "step": 0.01, "series": true}"#
        .to_owned();
    let ok = request("\"ok\"", &CASES[1], true);
    let answers = batch(&[], &[diverging, pid, ok.clone()]);
    let fresh = batch(&[], std::slice::from_ref(&ok));
    for (answer, args, t, rows) in [
        (&answers[0], &["--step", "0.05"][..], "0.2", 5),
        (
            &answers[1],
            &["--mode", "pid", "--step", "0.01"],
            "0.39",
            40,
        ),
    ] {
        let (message, csv) = diverged(args, t);
        let a = json(answer);
        assert_eq!(a["status"], "failed", "{a}");
        assert!(a["metrics"].is_null(), "{a}");
        assert_eq!(
            a["message"].as_str().unwrap(),
            format!("plant: {message} [at t = {t} s]")
        );
        assert!(message.starts_with(&format!("fmi2DoStep: step from t = {t} with h = ")));
        assert_eq!(a["rows"], rows);
        assert_eq!(csv.len(), rows);
        let time = a["time"].as_array().unwrap();
        let theta1 = a["theta1"].as_array().unwrap();
        for (k, row) in csv.iter().enumerate() {
            assert_eq!(time[k].as_f64().unwrap().to_bits(), row[0].to_bits());
            assert_eq!(theta1[k].as_f64().unwrap().to_bits(), row[1].to_bits());
        }
    }
    assert_eq!(
        answers[2], fresh[0],
        "the point after a failure is a fresh process's"
    );
    assert_eq!(json(&answers[2])["status"], "ok");
}

/// The same point again on the reset instances, and after every kind of failed point, gives
/// the answer of a fresh process, byte for byte.
#[test]
fn reused_instances_give_a_fresh_process_answer() {
    let point = request("\"A\"", &CASES[2], true);
    let other = request("\"A\"", &CASES[4], false);
    let failing = [
        r#"{"id": "A", "params": [], "step": 0.05}"#,
        r#"{"id": "A", "params": [["plant.m3", 1.0]]}"#,
        r#"{"id": "A", "params": [["plant.theta1", 1.0]]}"#,
        r#"{"id": "A", "params": [["controller.mode", 1.5]]}"#,
        r#"{"id": "A", "params": [], "step": -0.001}"#,
    ];
    let mut lines = vec![point.clone(), point.clone(), other, point.clone()];
    for f in failing {
        lines.push(f.to_owned());
        lines.push(point.clone());
    }
    let answers = batch(&[], &lines);
    let fresh = batch(&[], std::slice::from_ref(&point));
    assert_eq!(json(&fresh[0])["status"], "ok");
    for (k, (line, answer)) in lines.iter().zip(&answers).enumerate() {
        if *line == point {
            assert_eq!(*answer, fresh[0], "answer {k}");
        } else if k > 3 {
            assert_eq!(json(answer)["status"], "failed", "{line}: {answer}");
        }
    }
}

/// Parameters that are not the archives' fail as points, before any FMU call; one the FMU
/// refuses fails with the FMU's message.
#[test]
fn unknown_and_refused_parameters_fail_as_points() {
    let lines: Vec<String> = [
        r#"{"id": 1, "params": [["plant.m3", 1.0]]}"#,
        r#"{"id": 2, "params": [["plant.m2", 0.05], ["trajectory.path", 2]]}"#,
        r#"{"id": 3, "params": [["m2", 0.05]]}"#,
        r#"{"id": 4, "params": [["controller.it's", 0.05]]}"#,
        r#"{"id": 5, "params": [["plant.theta1", 1.0]]}"#,
    ]
    .map(str::to_owned)
    .to_vec();
    let answers: Vec<Value> = batch(&[], &lines).iter().map(|a| json(a)).collect();
    for (a, name) in answers.iter().zip([
        "'plant.m3'",
        "'trajectory.path'",
        "'m2'",
        "\"controller.it's\"",
    ]) {
        assert_eq!(a["status"], "failed", "{a}");
        assert_eq!(a["message"], format!("unknown parameter {name}"), "{a}");
        assert_eq!(a["rows"], 0);
        assert!(a["metrics"].is_null());
    }
    // An output: the FMU refuses fmi2SetReal and says so (status Error).
    let a = &answers[4];
    assert_eq!(a["status"], "failed", "{a}");
    let message = a["message"].as_str().unwrap();
    assert!(message.starts_with("plant: fmi2SetReal"), "{a}");
    assert!(message.contains("theta1"), "{a}");
    assert!(!message.contains("[at t ="), "not in the loop: {a}");
}

/// Ids are echoed as written: numbers, strings, arrays, objects, null.
#[test]
fn ids_are_echoed_verbatim() {
    let ids = [
        "7",
        "1.50",
        "-0",
        "12345678901234567890123",
        r#""seven""#,
        r#""\u00e9\n""#,
        r#"[1, "a", {"b": null}]"#,
        "null",
    ];
    let lines: Vec<String> = ids
        .iter()
        .map(|id| format!(r#"{{"params": [], "stop": 0.2, "id": {id}}}"#))
        .collect();
    for (id, answer) in ids.iter().zip(batch(&[], &lines)) {
        assert!(
            answer.starts_with(&format!(r#"{{"id":{id},"status":"ok","#)),
            "{id}: {answer}"
        );
    }
}

/// Each answer is written and flushed before the next request comes; blank lines are
/// skipped; the end of stdin ends the process with status 0.
#[test]
fn answers_come_one_at_a_time() {
    let mut child = Command::new(scara_master_bin())
        .arg("batch")
        .args(archives(&["batch"]))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    for id in 0_i64..3 {
        writeln!(
            stdin,
            "\n  \r\n{{\"id\": {id}, \"params\": [], \"stop\": 0.3}}"
        )
        .unwrap();
        stdin.flush().unwrap();
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let a = json(&line);
        assert_eq!(a["id"].as_i64(), Some(id));
        assert_eq!(a["status"], "ok");
        assert_eq!(a["rows"], 301);
    }
    drop(stdin);
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stdout, &mut rest).unwrap();
    assert_eq!(rest, "");
    assert!(child.wait().unwrap().success());
}

/// A line that is not a request: the answers before it, then one error line naming its line
/// number (blank lines counted), exit status 2.
#[test]
fn malformed_lines_exit_2_naming_the_line() {
    let good = r#"{"id": 1, "params": [], "stop": 0.1}"#;
    for (bad, line, what) in [
        ("plant.m2=0.05", 3, "column 1: expected value"),
        ("nope", 3, "column 2: expected ident"),
        (r#"{"id": 2}"#, 3, "missing field `params`"),
        (r#"{"params": []}"#, 3, "missing field `id`"),
        (
            r#"{"id": 2, "params": [], "step": "0.001"}"#,
            3,
            "invalid type: string",
        ),
        (
            r#"{"id": 2, "params": [["plant.m2"]]}"#,
            3,
            "invalid length 1",
        ),
        (
            r#"{"id": 2, "params": [], "seris": true}"#,
            3,
            "unknown field `seris`",
        ),
        (
            r#"{"id": 2, "params": [], "disturbance": 0.1}"#,
            3,
            "invalid type",
        ),
    ] {
        let input = format!("{good}\n\n{bad}\n{good}\n");
        let out = master_with_input(&["batch"], &input);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        let answers: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
        assert_eq!(answers.len(), 1, "{bad}");
        assert_eq!(json(answers[0])["status"], "ok");
        assert_eq!(stderr.lines().count(), 1, "{bad}: {stderr}");
        assert!(
            stderr.starts_with(&format!("error: stdin line {line}, column ")),
            "{bad}: {stderr}"
        );
        assert!(stderr.contains(what), "{bad}: {stderr}");
    }
}
