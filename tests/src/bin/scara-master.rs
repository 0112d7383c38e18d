//! `scara-master`: runs the packaged FMUs through the `fmi` crate's importer and prints CSV.
//!
//! ```text
//! scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
//!                        [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]
//! ```
//!
//! `open-loop` runs the plant from 0 to `--stop` with constant torques and prints
//! `time,theta1,theta2,omega1,omega2,x,y`, one row per communication point (the first at
//! t = 0), each float in the shortest form that reads back to the same `f64`. Defaults: torques
//! 0, step and stop from the model description's DefaultExperiment. `--set` sets a parameter
//! before initialization (repeatable). Without `--fmu`, the archive is `target/fmu/` (built
//! first if missing or stale). Diagnostics go to stderr (`RUST_LOG` for more).

use std::{
    io::{self, BufWriter, Write},
    path::PathBuf,
    process::ExitCode,
};

use fmi::schema::traits::DefaultExperiment;
use integration_tests::{Fmu, Row, run_open_loop};

const USAGE: &str = "\
Usage: scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
                              [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]

Runs the ScaraPlant FMU with constant torques and prints CSV on stdout:
time,theta1,theta2,omega1,omega2,x,y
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

fn parse_open_loop(mut args: impl Iterator<Item = String>) -> Result<OpenLoop, String> {
    let mut o = OpenLoop::default();
    while let Some(flag) = args.next() {
        match flag.as_str() {
            "--tau1" => o.tau[0] = number(&flag, args.next())?,
            "--tau2" => o.tau[1] = number(&flag, args.next())?,
            "--step" => o.step = Some(number(&flag, args.next())?),
            "--stop" => o.stop = Some(number(&flag, args.next())?),
            "--set" => {
                let kv = args.next().ok_or("--set needs name=value")?;
                let (name, value) = kv
                    .split_once('=')
                    .ok_or_else(|| format!("--set `{kv}`: expected name=value"))?;
                let value = number(&format!("--set {name}"), Some(value.to_owned()))?;
                o.set.push((name.to_owned(), value));
            }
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

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    match args.next().as_deref() {
        Some("open-loop") => {}
        Some("-h" | "--help" | "help") => {
            eprint!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Some(other) => {
            eprint!("unknown command `{other}`\n\n{USAGE}");
            return ExitCode::from(2);
        }
        None => {
            eprint!("{USAGE}");
            return ExitCode::from(2);
        }
    }
    let o = match parse_open_loop(args) {
        Ok(o) => o,
        Err(e) => {
            eprint!("error: {e}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match open_loop(&o) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
