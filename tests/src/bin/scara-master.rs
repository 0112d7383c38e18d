//! `scara-master`: runs the packaged FMUs through the `fmi` crate's importer and prints CSV.
//!
//! ```text
//! scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
//!                        [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]
//! scara-master closed-loop [--step s] [--stop s] [--set plant.name=value ...]
//!                          [--set controller.name=value ...]
//!                          [--plant-fmu path/to/ScaraPlant.fmu]
//!                          [--controller-fmu path/to/ScaraController.fmu]
//! ```
//!
//! `open-loop` runs the plant from 0 to `--stop` with constant torques and prints
//! `time,theta1,theta2,omega1,omega2,x,y`, one row per communication point (the first at
//! t = 0), each float in the shortest form that reads back to the same `f64`. Defaults: torques
//! 0, step and stop from the model description's DefaultExperiment. `--set` sets a parameter
//! before initialization (repeatable). Without `--fmu`, the archive is `target/fmu/` (built
//! first if missing or stale). Diagnostics go to stderr (`RUST_LOG` for more).
//!
//! `closed-loop` runs plant and controller coupled Gauss-Seidel
//! (`integration_tests::run_coupled`) and prints `time,theta1,theta2,tau1,tau2`, one row per
//! communication point including t = 0 and the stop time. `--set` names the FMU as a prefix;
//! step and stop default to the plant's DefaultExperiment.

use std::{
    io::{self, BufWriter, Write},
    path::PathBuf,
    process::ExitCode,
};

use fmi::schema::traits::DefaultExperiment;
use integration_tests::{CoupledRow, Fmu, Row, run_coupled, run_open_loop};

const USAGE: &str = "\
Usage: scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
                              [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]
       scara-master closed-loop [--step s] [--stop s] [--set plant.name=value ...]
                                [--set controller.name=value ...]
                                [--plant-fmu path/to/ScaraPlant.fmu]
                                [--controller-fmu path/to/ScaraController.fmu]

open-loop runs the ScaraPlant FMU with constant torques and prints CSV on stdout:
time,theta1,theta2,omega1,omega2,x,y
closed-loop runs ScaraPlant and ScaraController coupled (Gauss-Seidel) and prints:
time,theta1,theta2,tau1,tau2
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
    /// `plant.<name>` or `controller.<name>`, checked by `run_coupled`.
    set: Vec<(String, f64)>,
    plant_fmu: Option<PathBuf>,
    controller_fmu: Option<PathBuf>,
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
            "--plant-fmu" => {
                o.plant_fmu = Some(args.next().ok_or("--plant-fmu needs a path")?.into());
            }
            "--controller-fmu" => {
                o.controller_fmu = Some(args.next().ok_or("--controller-fmu needs a path")?.into());
            }
            _ => return Err(format!("unknown argument `{flag}`")),
        }
    }
    Ok(o)
}

fn closed_loop(o: &ClosedLoop) -> Result<(), Box<dyn std::error::Error>> {
    let plant = match &o.plant_fmu {
        Some(path) => Fmu::load(path)?,
        None => Fmu::plant()?,
    };
    let controller = match &o.controller_fmu {
        Some(path) => Fmu::load(path)?,
        None => Fmu::controller()?,
    };
    let md = plant.model_description();
    let step = o.step.or(md.step_size()).unwrap_or(1e-3);
    let stop = o.stop.or(md.stop_time()).unwrap_or(1.0);
    let params: Vec<(&str, f64)> = o.set.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let rows = run_coupled(&plant, &controller, step, stop, &params)?;

    let mut out = BufWriter::new(io::stdout().lock());
    writeln!(out, "{}", CoupledRow::CSV_HEADER)?;
    for row in &rows {
        writeln!(out, "{}", row.csv_line())?;
    }
    out.flush()?;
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
