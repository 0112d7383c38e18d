//! `scara-master`: runs the packaged FMUs through the `fmi` crate's importer and prints CSV.
//!
//! ```text
//! scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
//!                        [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]
//! scara-master closed-loop [--step s] [--stop s] [--set plant.name=value ...]
//!                          [--set controller.name=value ...] [--mode imc|pid]
//!                          [--record plant.name|controller.name ...]
//!                          [--disturbance tau1=N.m|tau2=N.m ...]
//!                          [--algorithm gauss-seidel|jacobi]
//!                          [--out file.csv] [--metrics | --summary]
//!                          [--plant-fmu path/to/ScaraPlant.fmu]
//!                          [--controller-fmu path/to/ScaraController.fmu]
//! scara-master paper --out-dir DIR [--plant-fmu ...] [--controller-fmu ...]
//! ```
//!
//! `open-loop` runs the plant from 0 to `--stop` with constant torques and prints
//! `time,theta1,theta2,omega1,omega2,x,y`, one row per communication point (the first at
//! t = 0), each float in the shortest form that reads back to the same `f64`. Defaults: torques
//! 0, step and stop from the model description's DefaultExperiment. `--set` sets a parameter
//! before initialization (repeatable). Without `--fmu`, the archive is `target/fmu/` (built
//! first if missing or stale). Diagnostics go to stderr (`RUST_LOG` for more).
//!
//! `closed-loop` runs plant and controller coupled (`integration_tests::run_scenario`),
//! Gauss-Seidel or with `--algorithm jacobi` Jacobi (`integration_tests::master::Algorithm`),
//! and prints `time,theta1,theta2,tau1,tau2`, one row per communication point including t = 0
//! and the stop time: the angles at t_k and the torques the plant holds over the next step
//! (Jacobi: read at t_k before the inputs are set). `--set` names the FMU as a prefix;
//! `--mode imc|pid` is `--set controller.mode=1|2`; step and stop default to the plant's
//! DefaultExperiment. `--record plant.x` adds a column `plant.x` (repeatable, in order).
//! `--disturbance tau1=0.01` adds a constant torque to the plant's input (the CSV keeps the
//! controller's torques; repeatable, the last value per joint wins). `--out FILE` writes the
//! CSV there and prints the metrics instead; `--metrics` prints only the metrics: one line with
//! the scenario, then the table of `integration_tests::metrics::markdown_table` for the
//! controller's step (`step_time`, `step_theta1/2` from the overrides or the start values; the
//! reference is 0 before the step, see `integration_tests::paper`). `--summary` prints, instead
//! of the CSV, its header and last row (recorded columns read once, at the end), then
//! `rows: N`, `fnv1a64: <16 hex digits>` (FNV-1a 64 of every row's time, angles and torques as
//! little-endian `f64` bits, row by row) and each slave's `fmi2LastSuccessfulTime`
//! (`plant.last_successful_time: …`, `controller.last_successful_time: …`): the check of a
//! long run without its CSV.
//!
//! `paper` runs every case of `integration_tests::paper::PAPER_CASES` and writes
//! `DIR/<case>.csv` (`time,theta1,theta2,tau1,tau2,x,y,theta1_ref_filtered,
//! theta2_ref_filtered,model_theta1,model_theta2`) and `DIR/report.md`, naming each file on
//! stdout.

use std::{
    io::{self, BufWriter, Write},
    path::PathBuf,
    process::ExitCode,
};

use fmi::schema::traits::DefaultExperiment;
use integration_tests::{
    CoupledRow, Fmu, MasterError, Row, Scenario,
    master::{Algorithm, CONTROLLER, GAUSS_SEIDEL_ORDER, PLANT, simulate_scenario},
    metrics::markdown_table,
    paper, run_open_loop, run_scenario,
};

const USAGE: &str = "\
Usage: scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
                              [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]
       scara-master closed-loop [--step s] [--stop s] [--set plant.name=value ...]
                                [--set controller.name=value ...] [--mode imc|pid]
                                [--record plant.name|controller.name ...]
                                [--disturbance tau1=N.m|tau2=N.m ...]
                                [--algorithm gauss-seidel|jacobi]
                                [--out file.csv] [--metrics | --summary]
                                [--plant-fmu path/to/ScaraPlant.fmu]
                                [--controller-fmu path/to/ScaraController.fmu]
       scara-master paper --out-dir DIR [--plant-fmu ...] [--controller-fmu ...]

open-loop runs the ScaraPlant FMU with constant torques and prints CSV on stdout:
time,theta1,theta2,omega1,omega2,x,y
closed-loop runs ScaraPlant and ScaraController coupled (--algorithm: gauss-seidel, the
default, or jacobi) and prints:
time,theta1,theta2,tau1,tau2[,recorded variables]
(with --out, the CSV goes to the file and the metrics table to stdout; with --metrics, only
the metrics table; with --summary, the header, the last row, the row count, an FNV-1a hash of
all rows and both FMUs' last successful time)
paper runs the paper-reproduction cases and writes DIR/<case>.csv and DIR/report.md
";

#[derive(Debug, Default)]
struct OpenLoop {
    tau: [f64; 2],
    step: Option<f64>,
    stop: Option<f64>,
    set: Vec<(String, f64)>,
    fmu: Option<PathBuf>,
}

fn number(flag: &str, value: Option<String>) -> Result<f64, String> {
    let value = value.ok_or_else(|| format!("{flag} needs a value"))?;
    value
        .parse()
        .map_err(|_| format!("{flag}: `{value}` is not a number"))
}

fn assignment(kv: Option<String>) -> Result<(String, f64), String> {
    let kv = kv.ok_or("--set needs name=value")?;
    let (name, value) = kv
        .split_once('=')
        .ok_or_else(|| format!("--set `{kv}`: expected name=value"))?;
    let value = number(&format!("--set {name}"), Some(value.to_owned()))?;
    Ok((name.to_owned(), value))
}

fn parse_open_loop(mut args: impl Iterator<Item = String>) -> Result<OpenLoop, String> {
    let mut o = OpenLoop::default();
    while let Some(flag) = args.next() {
        match flag.as_str() {
            "--tau1" => o.tau[0] = number(&flag, args.next())?,
            "--tau2" => o.tau[1] = number(&flag, args.next())?,
            "--step" => o.step = Some(number(&flag, args.next())?),
            "--stop" => o.stop = Some(number(&flag, args.next())?),
            "--set" => o.set.push(assignment(args.next())?),
            "--fmu" => o.fmu = Some(args.next().ok_or("--fmu needs a path")?.into()),
            _ => return Err(format!("unknown argument `{flag}`")),
        }
    }
    Ok(o)
}

fn open_loop(o: &OpenLoop) -> Result<(), Box<dyn std::error::Error>> {
    let fmu = match &o.fmu {
        Some(path) => Fmu::load(path)?,
        None => Fmu::plant()?,
    };
    let md = fmu.model_description();
    let step = o.step.or(md.step_size()).unwrap_or(1e-3);
    let stop = o.stop.or(md.stop_time()).unwrap_or(1.0);
    let params: Vec<(&str, f64)> = o.set.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let tau = o.tau;
    let rows = run_open_loop(&fmu, &params, |_| tau, step, stop)?;

    let mut out = BufWriter::new(io::stdout().lock());
    writeln!(out, "{}", Row::CSV_HEADER)?;
    for row in &rows {
        writeln!(out, "{}", row.csv_line())?;
    }
    out.flush()?;
    Ok(())
}

#[derive(Debug, Default)]
struct ClosedLoop {
    step: Option<f64>,
    stop: Option<f64>,
    /// `plant.<name>` or `controller.<name>`, checked by `run_scenario`.
    set: Vec<(String, f64)>,
    plant_fmu: Option<PathBuf>,
    controller_fmu: Option<PathBuf>,
    /// Extra columns: (slave index, variable name, the option value as the column name).
    record: Vec<(usize, String, String)>,
    /// Constant torques added to the plant's inputs (N·m).
    disturbance: [f64; 2],
    /// The co-simulation algorithm.
    algorithm: Algorithm,
    /// Where the CSV goes instead of stdout (the metrics then go to stdout).
    out: Option<PathBuf>,
    /// Only the metrics on stdout, no CSV.
    metrics: bool,
    /// Only the last row, the row count, the hash of all rows and the last successful times.
    summary: bool,
}

impl ClosedLoop {
    /// Whether stdout gets the scenario line and the metrics table instead of the CSV.
    fn prints_metrics(&self) -> bool {
        self.metrics || self.out.is_some()
    }
}

/// `--mode imc|pid`: the value of `controller.mode`.
fn mode(value: Option<String>) -> Result<f64, String> {
    match value.as_deref() {
        Some("imc") => Ok(1.0),
        Some("pid") => Ok(2.0),
        Some(other) => Err(format!("--mode `{other}`: expected imc or pid")),
        None => Err("--mode needs imc or pid".to_owned()),
    }
}

/// `--record plant.<name>` / `controller.<name>`: the slave, the variable, the column name.
fn record(value: Option<String>) -> Result<(usize, String, String), String> {
    let value = value.ok_or("--record needs plant.<name> or controller.<name>")?;
    let slave = match value.split_once('.') {
        Some(("plant", n)) if !n.is_empty() => (PLANT, n),
        Some(("controller", n)) if !n.is_empty() => (CONTROLLER, n),
        _ => {
            return Err(format!(
                "--record `{value}`: expected plant.<name> or controller.<name>"
            ));
        }
    };
    Ok((slave.0, slave.1.to_owned(), value.clone()))
}

/// `--disturbance tau1=<N.m>` / `tau2=<N.m>`: the joint index and the torque.
fn disturbance(value: Option<String>) -> Result<(usize, f64), String> {
    let value = value.ok_or("--disturbance needs tau1=<N.m> or tau2=<N.m>")?;
    let (name, torque) = value
        .split_once('=')
        .ok_or_else(|| format!("--disturbance `{value}`: expected tau1=<N.m> or tau2=<N.m>"))?;
    let joint = match name {
        "tau1" => 0,
        "tau2" => 1,
        _ => return Err(format!("--disturbance `{value}`: expected tau1 or tau2")),
    };
    let torque = number(&format!("--disturbance {name}"), Some(torque.to_owned()))?;
    if !torque.is_finite() {
        return Err(format!("--disturbance {name}: `{torque}` is not finite"));
    }
    Ok((joint, torque))
}

fn parse_closed_loop(mut args: impl Iterator<Item = String>) -> Result<ClosedLoop, String> {
    let mut o = ClosedLoop::default();
    while let Some(flag) = args.next() {
        match flag.as_str() {
            "--step" => o.step = Some(number(&flag, args.next())?),
            "--stop" => o.stop = Some(number(&flag, args.next())?),
            "--set" => {
                let (name, value) = assignment(args.next())?;
                if !(name.starts_with("plant.") || name.starts_with("controller.")) {
                    return Err(format!(
                        "--set `{name}`: expected plant.<name> or controller.<name>"
                    ));
                }
                o.set.push((name, value));
            }
            "--mode" => o
                .set
                .push(("controller.mode".to_owned(), mode(args.next())?)),
            "--record" => o.record.push(record(args.next())?),
            "--disturbance" => {
                let (joint, torque) = disturbance(args.next())?;
                o.disturbance[joint] = torque;
            }
            "--algorithm" => {
                let value = args
                    .next()
                    .ok_or("--algorithm needs gauss-seidel or jacobi")?;
                o.algorithm = value.parse().map_err(|e| format!("--{e}"))?;
            }
            "--out" => o.out = Some(args.next().ok_or("--out needs a path")?.into()),
            "--metrics" => o.metrics = true,
            "--summary" => o.summary = true,
            "--plant-fmu" => {
                o.plant_fmu = Some(args.next().ok_or("--plant-fmu needs a path")?.into());
            }
            "--controller-fmu" => {
                o.controller_fmu = Some(args.next().ok_or("--controller-fmu needs a path")?.into());
            }
            _ => return Err(format!("unknown argument `{flag}`")),
        }
    }
    if o.summary && o.prints_metrics() {
        return Err("--summary cannot be combined with --out or --metrics".to_owned());
    }
    Ok(o)
}

/// The plant and controller archives: the given paths or the packaged ones.
fn load_pair(
    plant: Option<&PathBuf>,
    controller: Option<&PathBuf>,
) -> Result<(Fmu, Fmu), MasterError> {
    let plant = match plant {
        Some(path) => Fmu::load(path)?,
        None => Fmu::plant()?,
    };
    let controller = match controller {
        Some(path) => Fmu::load(path)?,
        None => Fmu::controller()?,
    };
    Ok((plant, controller))
}

/// The name of an enumeration value of the controller, or the number.
fn enum_name(value: f64, names: &[&str]) -> String {
    names
        .iter()
        .zip(1..)
        .find(|&(_, v)| f64::from(v) == value)
        .map_or_else(|| format!("{value}"), |(n, _)| (*n).to_owned())
}

/// The one line above the metrics table: mode, structure, algorithm, step, stop, overrides.
fn scenario_line(
    mode: &str,
    structure: &str,
    algorithm: Algorithm,
    step: f64,
    stop: f64,
    set: &[(String, f64)],
    disturbance: [f64; 2],
) -> String {
    let overrides = if set.is_empty() {
        "none".to_owned()
    } else {
        let parts: Vec<String> = set.iter().map(|(n, v)| format!("{n}={v}")).collect();
        parts.join(" ")
    };
    let mut line = format!(
        "scenario: mode {mode}, structure {structure}, algorithm {algorithm}, h = {step} s, \
         stop = {stop} s, overrides: {overrides}"
    );
    for (name, d) in ["tau1", "tau2"].iter().zip(disturbance) {
        if d != 0.0 {
            line.push_str(&format!(", disturbance {name} += {d} N.m"));
        }
    }
    line
}

/// 64-bit FNV-1a of the rows' bits: per row, time, angles and torques as little-endian `f64`.
fn rows_fnv1a64(rows: &[CoupledRow]) -> u64 {
    rows.iter()
        .flat_map(|r| r.to_bits())
        .flat_map(u64::to_le_bytes)
        .fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
}

/// `--summary`: the run of `run_scenario` on instances of its own (named `plant` and
/// `controller` too) so that their status can be read before they are terminated; the
/// recorded variables are read once, after the last exchange.
fn closed_loop_summary(
    o: &ClosedLoop,
    plant: &Fmu,
    controller: &Fmu,
    scenario: &Scenario<'_>,
    step: f64,
    stop: f64,
) -> Result<String, Box<dyn std::error::Error>> {
    let mut slaves = vec![
        plant.instantiate("plant")?,
        controller.instantiate("controller")?,
    ];
    let plain = Scenario {
        record: Vec::new(),
        ..scenario.clone()
    };
    let run = simulate_scenario(&mut slaves, &plain, step, stop)?;
    let last = run.rows.last().ok_or("the run has no rows")?;
    let mut out = String::from(CoupledRow::CSV_HEADER);
    for (_, _, column) in &o.record {
        out.push(',');
        out.push_str(column);
    }
    out.push('\n');
    out.push_str(&last.csv_line());
    for &(i, name) in &scenario.record {
        let value = slaves[i].get_real_by_name(name)?;
        out.push_str(&format!(",{value:e}"));
    }
    out.push_str(&format!(
        "\nrows: {}\nfnv1a64: {:016x}\n",
        run.rows.len(),
        rows_fnv1a64(&run.rows)
    ));
    for (i, name) in [(PLANT, "plant"), (CONTROLLER, "controller")] {
        let t = slaves[i].last_successful_time()?;
        out.push_str(&format!("{name}.last_successful_time: {t:e}\n"));
    }
    for i in GAUSS_SEIDEL_ORDER {
        slaves[i].terminate()?;
    }
    Ok(out)
}

fn closed_loop(o: &ClosedLoop) -> Result<(), Box<dyn std::error::Error>> {
    let (plant, controller) = load_pair(o.plant_fmu.as_ref(), o.controller_fmu.as_ref())?;
    let md = plant.model_description();
    let step = o.step.or(md.step_size()).unwrap_or(1e-3);
    let stop = o.stop.or(md.stop_time()).unwrap_or(1.0);
    let params: Vec<(&str, f64)> = o.set.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let scenario = Scenario {
        params: params.clone(),
        torque_offset: o.disturbance,
        record: o.record.iter().map(|(i, n, _)| (*i, n.as_str())).collect(),
        algorithm: o.algorithm,
    };
    if o.summary {
        let summary = closed_loop_summary(o, &plant, &controller, &scenario, step, stop)?;
        let mut out = io::stdout().lock();
        out.write_all(summary.as_bytes())?;
        out.flush()?;
        return Ok(());
    }
    let run = run_scenario(&plant, &controller, &scenario, step, stop)?;
    let columns: Vec<&str> = o.record.iter().map(|(_, _, c)| c.as_str()).collect();
    let csv = paper::run_csv(&run, &columns);
    if let Some(path) = &o.out {
        std::fs::write(path, &csv).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    let mut out = BufWriter::new(io::stdout().lock());
    if o.prints_metrics() {
        let value = |name| paper::controller_value(&controller, &params, name);
        let mode = enum_name(value("mode")?, &["IMC", "PID"]);
        let structure = enum_name(value("structure")?, &["classical", "literal"]);
        writeln!(
            out,
            "{}\n",
            scenario_line(
                &mode,
                &structure,
                o.algorithm,
                step,
                stop,
                &o.set,
                o.disturbance
            )
        )?;
        let steps = paper::controller_steps(&controller, &params)?;
        let metrics = paper::run_metrics(&run, steps);
        write!(out, "{}", markdown_table(&[(mode, metrics)]))?;
    } else {
        out.write_all(csv.as_bytes())?;
    }
    out.flush()?;
    Ok(())
}

#[derive(Debug, Default)]
struct Paper {
    out_dir: PathBuf,
    plant_fmu: Option<PathBuf>,
    controller_fmu: Option<PathBuf>,
}

fn parse_paper(mut args: impl Iterator<Item = String>) -> Result<Paper, String> {
    let mut out_dir = None;
    let mut o = Paper::default();
    while let Some(flag) = args.next() {
        match flag.as_str() {
            "--out-dir" => out_dir = Some(args.next().ok_or("--out-dir needs a path")?.into()),
            "--plant-fmu" => {
                o.plant_fmu = Some(args.next().ok_or("--plant-fmu needs a path")?.into());
            }
            "--controller-fmu" => {
                o.controller_fmu = Some(args.next().ok_or("--controller-fmu needs a path")?.into());
            }
            _ => return Err(format!("unknown argument `{flag}`")),
        }
    }
    o.out_dir = out_dir.ok_or("paper needs --out-dir DIR")?;
    Ok(o)
}

fn paper(o: &Paper) -> Result<(), Box<dyn std::error::Error>> {
    let (plant, controller) = load_pair(o.plant_fmu.as_ref(), o.controller_fmu.as_ref())?;
    std::fs::create_dir_all(&o.out_dir)
        .map_err(|e| format!("cannot create {}: {e}", o.out_dir.display()))?;
    let write = |name: &str, text: &str| -> Result<(), String> {
        let path = o.out_dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        println!("wrote {}", path.display());
        Ok(())
    };
    let mut runs = Vec::with_capacity(paper::PAPER_CASES.len());
    for case in paper::PAPER_CASES {
        let r = paper::run_case(&plant, &controller, case)
            .map_err(|e| format!("case {}: {e}", case.name))?;
        write(&format!("{}.csv", case.name), &r.csv())?;
        runs.push(r);
    }
    write("report.md", &paper::report(&runs))?;
    Ok(())
}

/// Runs a parsed command: exit code 2 for bad arguments, 1 for a failed run.
fn run<T>(
    parsed: Result<T, String>,
    command: impl FnOnce(&T) -> Result<(), Box<dyn std::error::Error>>,
) -> ExitCode {
    let o = match parsed {
        Ok(o) => o,
        Err(e) => {
            eprint!("error: {e}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match command(&o) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    match args.next().as_deref() {
        Some("open-loop") => run(parse_open_loop(args), open_loop),
        Some("closed-loop") => run(parse_closed_loop(args), closed_loop),
        Some("paper") => run(parse_paper(args), paper),
        Some("-h" | "--help" | "help") => {
            eprint!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprint!("unknown command `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
        None => {
            eprint!("{USAGE}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> impl Iterator<Item = String> {
        a.iter()
            .map(|s| (*s).to_owned())
            .collect::<Vec<_>>()
            .into_iter()
    }

    #[test]
    fn closed_loop_options() {
        let o = parse_closed_loop(args(&[
            "--mode",
            "pid",
            "--set",
            "plant.m2=0.08",
            "--record",
            "plant.x",
            "--record",
            "controller.model_theta1",
            "--disturbance",
            "tau1=0.01",
            "--disturbance",
            "tau1=0.02",
            "--out",
            "run.csv",
        ]))
        .unwrap();
        assert_eq!(
            o.set,
            [
                ("controller.mode".to_owned(), 2.0),
                ("plant.m2".to_owned(), 0.08)
            ]
        );
        assert_eq!(
            o.record,
            [
                (PLANT, "x".to_owned(), "plant.x".to_owned()),
                (
                    CONTROLLER,
                    "model_theta1".to_owned(),
                    "controller.model_theta1".to_owned()
                ),
            ]
        );
        assert_eq!(o.disturbance, [0.02, 0.0]);
        assert_eq!(o.algorithm, Algorithm::GaussSeidel);
        for (name, algorithm) in [
            ("jacobi", Algorithm::Jacobi),
            ("gauss-seidel", Algorithm::GaussSeidel),
        ] {
            let o = parse_closed_loop(args(&["--algorithm", name])).unwrap();
            assert_eq!(o.algorithm, algorithm);
        }
        assert_eq!(o.out.as_deref(), Some(std::path::Path::new("run.csv")));
        assert!(o.prints_metrics() && !o.metrics);
        // Without the new options: CSV on stdout, as before.
        assert!(
            !parse_closed_loop(args(&["--stop", "0.1"]))
                .unwrap()
                .prints_metrics()
        );
        assert!(
            parse_closed_loop(args(&["--metrics"]))
                .unwrap()
                .prints_metrics()
        );
    }

    #[test]
    fn closed_loop_rejects_bad_options() {
        for (a, needle) in [
            (&["--mode", "lqr"][..], "--mode `lqr`"),
            (&["--mode"][..], "--mode needs"),
            (&["--record", "x"][..], "plant.<name>"),
            (&["--record", "plant."][..], "plant.<name>"),
            (&["--disturbance", "tau3=1"][..], "tau1 or tau2"),
            (&["--disturbance", "tau1"][..], "tau1=<N.m>"),
            (&["--disturbance", "tau2=x"][..], "not a number"),
            (&["--disturbance", "tau2=NaN"][..], "not finite"),
            (&["--out"][..], "--out needs a path"),
            (
                &["--algorithm"][..],
                "--algorithm needs gauss-seidel or jacobi",
            ),
            (
                &["--algorithm", "newton"][..],
                "--algorithm `newton`: expected gauss-seidel or jacobi",
            ),
            (
                &["--algorithm", "Jacobi"][..],
                "expected gauss-seidel or jacobi",
            ),
        ] {
            let e = parse_closed_loop(args(a)).unwrap_err();
            assert!(e.contains(needle), "{a:?}: {e}");
        }
    }

    #[test]
    fn summary_option() {
        let o = parse_closed_loop(args(&["--summary", "--stop", "3600"])).unwrap();
        assert!(o.summary && !o.prints_metrics());
        for a in [
            &["--summary", "--metrics"][..],
            &["--out", "x.csv", "--summary"][..],
        ] {
            let e = parse_closed_loop(args(a)).unwrap_err();
            assert!(e.contains("--summary cannot be combined"), "{a:?}: {e}");
        }
        // FNV-1a 64 of no bytes is the offset basis; one row hashes its 40 bytes in order.
        assert_eq!(rows_fnv1a64(&[]), 0xcbf2_9ce4_8422_2325);
        let row = CoupledRow {
            time: 1.0,
            theta: [0.5, -0.0],
            tau: [f64::MIN_POSITIVE, 2.0],
        };
        let bytes: Vec<u8> = row.to_bits().iter().flat_map(|b| b.to_le_bytes()).collect();
        let expected = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        assert_eq!(rows_fnv1a64(&[row]), expected);
        assert_ne!(rows_fnv1a64(&[row, row]), expected);
    }

    #[test]
    fn paper_needs_an_out_dir() {
        assert!(parse_paper(args(&[])).unwrap_err().contains("--out-dir"));
        let o = parse_paper(args(&["--out-dir", "d"])).unwrap();
        assert_eq!(o.out_dir, PathBuf::from("d"));
    }

    #[test]
    fn scenario_line_names_everything() {
        assert_eq!(enum_name(2.0, &["IMC", "PID"]), "PID");
        assert_eq!(enum_name(7.0, &["IMC", "PID"]), "7");
        let set = [("plant.m2".to_owned(), 0.08)];
        assert_eq!(
            scenario_line(
                "IMC",
                "literal",
                Algorithm::Jacobi,
                0.001,
                3.0,
                &set,
                [0.0, -0.01]
            ),
            "scenario: mode IMC, structure literal, algorithm jacobi, h = 0.001 s, stop = 3 s, \
             overrides: plant.m2=0.08, disturbance tau2 += -0.01 N.m"
        );
        let plain = scenario_line(
            "PID",
            "classical",
            Algorithm::GaussSeidel,
            0.001,
            1.0,
            &[],
            [0.0; 2],
        );
        assert!(plain.contains("algorithm gauss-seidel") && plain.ends_with("none"));
    }
}
