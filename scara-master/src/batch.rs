//! `scara-master batch`: many closed-loop runs in one long-lived process, one JSON line in and
//! one JSON line out per run. It is the native engine of `python -m scara_sweep` (`--engine
//! native`: each Dask worker keeps one `scara-master batch` process and pipes its points
//! through it; docs/usage.md, "scara-master batch", says why JSON lines rather than a Python
//! extension).
//!
//! ```text
//! scara-master batch [--plant path/to/ScaraPlant.fmu] [--controller path/to/ScaraController.fmu]
//!                    [--fmi-version 2|3]
//! ```
//!
//! The archives default to `closed-loop`'s: `target/fmu/ScaraPlant.fmu` and
//! `target/fmu/ScaraController.fmu` (with `--fmi-version 3`, `target/fmu/fmi3/`), built first if
//! missing or stale. They are imported once (their `modelDescription.xml` read once).
//!
//! # Protocol
//!
//! The process reads stdin one JSON object per line ([`Request`]) and writes on stdout one
//! JSON object per request line ([`Engine::answer`]), in order, each line flushed as soon as its
//! run is done (a client may write one line and wait for its answer). Blank lines are skipped;
//! the end of stdin ends the process with exit status 0. A request:
//!
//! ```json
//! {"id": 7, "params": [["plant.m2", 0.05], ["controller.mode", 2.0]],
//!  "step": 0.001, "stop": 1.0, "disturbance": [0.0, 0.0], "series": false}
//! ```
//!
//! - `id` (required, any JSON value): echoed verbatim, as written.
//! - `params` (required): `[name, number]` pairs set in order while Instantiated, the last of a
//!   name winning; names `plant.<variable>` or `controller.<variable>`, values SI (rad, s, kg,
//!   m, N·m; the client converts units). The same meaning as `closed-loop --set` and
//!   [`Scenario::params`]; a variable of another type than Real takes an integral value
//!   (`controller.mode` 1 = IMC, 2 = PID).
//! - `step`, `stop` (s) (optional, `null` as absent): the communication step and the stop
//!   time; default the plant's DefaultExperiment, as `closed-loop`'s (1 ms, 1 s).
//! - `disturbance` (N·m) (optional, default `[0, 0]`): the constant torques added to the
//!   plant's inputs ([`Scenario::torque_offset`]).
//! - `series` (optional, default `false`): `true` adds the run's rows to the answer.
//!
//! Any other field, a missing `id` or `params`, a wrongly typed field or a line that is not
//! JSON is a client bug, not a point: one line `error: stdin line <n>: <what>` on stderr and
//! exit status 2 (the answers before it have been written).
//!
//! The answer of a run that completed:
//!
//! ```json
//! {"id":7,"status":"ok","message":"","rows":1001,"metrics":{"rise_time_1":0.0123,…,"final_error_2":…}}
//! ```
//!
//! `rows` is the number of communication points including t = 0 and the stop time; `metrics`
//! the step metrics of both joints ([`crate::metrics::joint_metrics`] on the rows, with the
//! reference steps of [`paper::controller_steps`], as `closed-loop --metrics-json` computes
//! them) under the keys of [`METRIC_KEYS`], which are Python's
//! `scara_sweep.metrics.metric_columns()`: rise time, settling time (s), overshoot (%), max
//! deviation (rad), peak torque (N·m), final error (rad), for joint 1 then joint 2; `null` for
//! a metric that does not apply (the max deviation of a joint with a step, the rise time of
//! one without) or is not finite. Every number is written in the shortest form that reads back
//! to the same `f64` (serde_json's writer), and the request's numbers are read exactly
//! (serde_json's `float_roundtrip` parser), so a client that writes Python's `repr` of its
//! floats runs exactly the parameters it holds.
//!
//! With `"series": true` the answer also has `time` (s), `theta1`, `theta2` (rad), `tau1`,
//! `tau2` (N·m): the columns of the run's [`crate::CoupledRow`]s (the controller's torques,
//! without the disturbance), as `closed-loop` prints them.
//!
//! A run that fails (an FMU returns Discard or Error, a parameter is unknown or refused, the
//! loop diverges, a step or stop the grid refuses) answers `"status": "failed"`, `"metrics":
//! null`, `rows` the rows recorded before the failure (their series with `"series": true`), and
//! a `message` in the form of the FMPy engine's (`python/scara_sweep/simulate.py`,
//! `Rig._failure`):
//!
//! - the messages of status Discard or worse the FMUs logged during the point, each
//!   `<instance>: <message>` (the plant's first, then the controller's), joined by `; `;
//! - else the error and the stage it happened in: `<error> (<stage>)`, the stage one of
//!   `instantiate` (also a failed `fmi2Reset`), `set up`, `initialize`, `loop`, `terminate`;
//! - for a failure in the loop, followed by ` [at t = <t_k> s]`, `t_k` the communication point
//!   whose exchange or step failed, printed as Python's `repr` prints a float
//!   ([`python_float_repr`]): `plant: fmi2DoStep: step from t = 0.2 with h = 0.05 failed:
//!   non-finite value in the SCARA dynamics (…) [at t = 0.2 s]`;
//! - a name that is neither `plant.<variable>` nor `controller.<variable>` of the archives
//!   fails before any FMU call: `unknown parameter 'plant.m3'` (the name quoted as Python's
//!   `repr` quotes a printable string).
//!
//! # Instances
//!
//! The run is [`simulate_scenario_keeping_rows`]: the same coupled run as `closed-loop` and
//! [`crate::master::simulate_scenario`] (Gauss-Seidel, `ScaraRobot.ssp`'s connections), so it
//! gives the rows of the FMPy engine (`simulate.Rig`), bit for bit. The two instances, named
//! `plant` and `controller` and instantiated with `loggingOn = false` as FMPy's engine does,
//! are reused: after a run that completed both are terminated, and the next request starts
//! with `fmi2Reset` (`fmi3Reset`) of both. After a failure both are freed and the next request
//! instantiates new ones (an unknown parameter touches no instance and keeps them). A point's
//! answer therefore does not depend on the points before it.
//!
//! The FMUs' messages are not printed on stderr in this mode (they are in the failed points'
//! answers; [`logging::set_fmu_lines`]): stderr carries only the one line of a protocol error
//! or of an archive that cannot be loaded (exit status 1), so a client need not read it.
//!
//! Per point the master allocates what [`simulate_scenario_keeping_rows`] keeps (the grid and
//! the rows) and the metrics' normalised signal; the columns of the rows and the input line
//! are buffers reused from point to point.

use std::{
    io::{self, BufRead, BufWriter, Write},
    process::ExitCode,
};

use log::Level;
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;

use crate::{
    Fmu, MasterError, Scenario, Slave, cli, logging,
    master::{CONTROLLER, PLANT, gauss_seidel_order, simulate_scenario_keeping_rows},
    metrics::{JointMetrics, Signal, joint_metrics},
    paper,
};

/// One request line (see the module documentation).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// Echoed verbatim in the answer (any JSON value, as written).
    pub id: Box<RawValue>,
    /// `plant.<name>` / `controller.<name>` and the value (SI), set in order.
    pub params: Vec<(String, f64)>,
    /// The communication step (s); `None`: the plant's DefaultExperiment.
    #[serde(default)]
    pub step: Option<f64>,
    /// The stop time (s); `None`: the plant's DefaultExperiment.
    #[serde(default)]
    pub stop: Option<f64>,
    /// The constant torques added to the plant's inputs (N·m); `None`: `[0, 0]`.
    #[serde(default)]
    pub disturbance: Option<[f64; 2]>,
    /// Whether the answer carries the rows.
    #[serde(default)]
    pub series: bool,
}

/// The metric keys of an answer, in order: Python's `scara_sweep.metrics.metric_columns()`.
pub const METRIC_KEYS: [&str; 12] = [
    "rise_time_1",
    "settling_time_1",
    "overshoot_1",
    "max_deviation_1",
    "peak_torque_1",
    "final_error_1",
    "rise_time_2",
    "settling_time_2",
    "overshoot_2",
    "max_deviation_2",
    "peak_torque_2",
    "final_error_2",
];

/// The `metrics` object of an answer: the fields of [`METRIC_KEYS`], in their order
/// (`overshoot_*` is [`JointMetrics::overshoot_percent`], in %).
#[derive(Debug, Serialize)]
struct Metrics {
    rise_time_1: Option<f64>,
    settling_time_1: Option<f64>,
    overshoot_1: Option<f64>,
    max_deviation_1: Option<f64>,
    peak_torque_1: f64,
    final_error_1: f64,
    rise_time_2: Option<f64>,
    settling_time_2: Option<f64>,
    overshoot_2: Option<f64>,
    max_deviation_2: Option<f64>,
    peak_torque_2: f64,
    final_error_2: f64,
}

impl Metrics {
    fn new([a, b]: &[JointMetrics; 2]) -> Metrics {
        Metrics {
            rise_time_1: a.rise_time,
            settling_time_1: a.settling_time,
            overshoot_1: a.overshoot_percent,
            max_deviation_1: a.max_deviation,
            peak_torque_1: a.peak_torque,
            final_error_1: a.final_error,
            rise_time_2: b.rise_time,
            settling_time_2: b.settling_time,
            overshoot_2: b.overshoot_percent,
            max_deviation_2: b.max_deviation,
            peak_torque_2: b.peak_torque,
            final_error_2: b.final_error,
        }
    }
}

/// One answer line.
#[derive(Debug, Serialize)]
struct Answer<'a> {
    id: &'a RawValue,
    status: &'static str,
    message: &'a str,
    rows: usize,
    metrics: Option<Metrics>,
    #[serde(skip_serializing_if = "Option::is_none")]
    time: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    theta1: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    theta2: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tau1: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tau2: Option<&'a [f64]>,
}

/// The columns of the last run's rows, reused from point to point.
#[derive(Debug, Default)]
struct Columns {
    time: Vec<f64>,
    theta: [Vec<f64>; 2],
    tau: [Vec<f64>; 2],
}

impl Columns {
    fn fill(&mut self, rows: &[crate::CoupledRow]) {
        self.time.clear();
        self.time.extend(rows.iter().map(|r| r.time));
        for (j, (theta, tau)) in self.theta.iter_mut().zip(&mut self.tau).enumerate() {
            theta.clear();
            theta.extend(rows.iter().map(|r| r.theta[j]));
            tau.clear();
            tau.extend(rows.iter().map(|r| r.tau[j]));
        }
    }

    /// The step metrics of both joints: [`paper::run_metrics`] on these columns.
    fn metrics(&self, steps: [crate::metrics::Step; 2]) -> [JointMetrics; 2] {
        std::array::from_fn(|j| {
            let theta = Signal {
                time: &self.time,
                value: &self.theta[j],
            };
            joint_metrics(theta, &self.tau[j], steps[j])
        })
    }
}

/// What one point gave: its rows are in the engine's columns.
#[derive(Debug)]
pub struct Point {
    /// The number of rows recorded (all of them, or up to a failure).
    pub rows: usize,
    /// The metrics of a run that completed, or the failure message.
    pub outcome: Result<[JointMetrics; 2], String>,
}

/// The batch engine: the two archives, imported once, and the instances of the last run that
/// completed (terminated, to be reset by the next point).
#[derive(Debug)]
pub struct Engine {
    plant: Fmu,
    controller: Fmu,
    slaves: Option<Vec<Slave>>,
    default_step: f64,
    default_stop: f64,
    columns: Columns,
}

/// The instance names, in the order of the slaves ([`PLANT`], [`CONTROLLER`]).
const INSTANCES: [&str; 2] = ["plant", "controller"];

impl Engine {
    /// An engine on the plant and controller archives (of the same FMI version). Nothing is
    /// instantiated before the first point.
    pub fn new(plant: Fmu, controller: Fmu) -> Engine {
        let default_step = plant.default_step_size().unwrap_or(1e-3);
        let default_stop = plant.default_stop_time().unwrap_or(1.0);
        Engine {
            plant,
            controller,
            slaves: None,
            default_step,
            default_stop,
            columns: Columns::default(),
        }
    }

    /// The first name of `params` that is not `plant.<variable>` or `controller.<variable>`
    /// of the archives.
    fn unknown<'p>(&self, params: &[(&'p str, f64)]) -> Option<&'p str> {
        params.iter().map(|&(name, _)| name).find(|name| {
            let fmu = match name.split_once('.') {
                Some(("plant", n)) => Some((&self.plant, n)),
                Some(("controller", n)) => Some((&self.controller, n)),
                _ => None,
            };
            fmu.is_none_or(|(fmu, n)| fmu.variable(n).is_err())
        })
    }

    /// The instances for a new point: the last ones reset, or new ones.
    fn instances(&mut self) -> Result<Vec<Slave>, MasterError> {
        if let Some(mut slaves) = self.slaves.take() {
            for slave in &mut slaves {
                slave.reset()?;
            }
            return Ok(slaves);
        }
        Ok(vec![
            self.plant.instantiate_logging(INSTANCES[PLANT], false)?,
            self.controller
                .instantiate_logging(INSTANCES[CONTROLLER], false)?,
        ])
    }

    /// Runs one point: `params` (in order), the communication step and stop time (s; `None`:
    /// the defaults), the disturbance (N·m). The rows go to the engine's columns.
    pub fn run(
        &mut self,
        params: &[(&str, f64)],
        step: Option<f64>,
        stop: Option<f64>,
        disturbance: [f64; 2],
    ) -> Point {
        self.columns.fill(&[]);
        if let Some(name) = self.unknown(params) {
            return Point {
                rows: 0,
                outcome: Err(format!("unknown parameter {}", python_str_repr(name))),
            };
        }
        // What was logged before this point (or while freeing the last failed instances) is
        // not its message.
        drop(logging::take_all_messages());
        let mut slaves = match self.instances() {
            Ok(slaves) => slaves,
            Err(e) => return failed(0, "instantiate", None, &e),
        };
        // As FMPy's engine: the messages of instantiate and reset are not the point's.
        drop(logging::take_all_messages());
        let (step, stop) = (
            step.unwrap_or(self.default_step),
            stop.unwrap_or(self.default_stop),
        );
        let scenario = Scenario {
            params: params.to_vec(),
            torque_offset: disturbance,
            ..Scenario::default()
        };
        let (run, failure) =
            match simulate_scenario_keeping_rows(&mut slaves, &scenario, step, stop) {
                Ok(done) => done,
                Err(e) => return failed(0, setup_stage(&e), None, &e),
            };
        self.columns.fill(&run.rows);
        let rows = run.rows.len();
        if let Some(failure) = failure {
            return failed(rows, "loop", Some(failure.time), &failure.error);
        }
        for &i in gauss_seidel_order(slaves.len()) {
            if let Err(e) = slaves[i].terminate() {
                return failed(rows, "terminate", None, &e);
            }
        }
        self.slaves = Some(slaves);
        let outcome = paper::controller_steps(&self.controller, params)
            .map(|steps| self.columns.metrics(steps))
            .map_err(|e| e.to_string());
        Point { rows, outcome }
    }

    /// Answers one request line (without its newline) into `out`, without the newline; `Err`
    /// for a line that is not a [`Request`] (serde_json's message, without its position in
    /// the line, and the column).
    pub fn answer(&mut self, line: &str, out: &mut impl Write) -> Result<(), LineError> {
        let request: Request = serde_json::from_str(line).map_err(LineError::from_json)?;
        let params: Vec<(&str, f64)> = request
            .params
            .iter()
            .map(|(n, v)| (n.as_str(), *v))
            .collect();
        let point = self.run(
            &params,
            request.step,
            request.stop,
            request.disturbance.unwrap_or([0.0; 2]),
        );
        let (status, message, metrics) = match &point.outcome {
            Ok(m) => ("ok", "", Some(Metrics::new(m))),
            Err(message) => ("failed", message.as_str(), None),
        };
        let c = &self.columns;
        let series = |v| shown(request.series, v);
        let answer = Answer {
            id: &request.id,
            status,
            message,
            rows: point.rows,
            metrics,
            time: series(&c.time),
            theta1: series(&c.theta[0]),
            theta2: series(&c.theta[1]),
            tau1: series(&c.tau[0]),
            tau2: series(&c.tau[1]),
        };
        serde_json::to_writer(out, &answer).map_err(|e| LineError::Output(e.into()))
    }
}

/// `column` if the request asked for the series.
fn shown(series: bool, column: &[f64]) -> Option<&[f64]> {
    series.then_some(column)
}

/// A failed point: `rows` rows recorded, the message of [`failure_message`].
fn failed(rows: usize, stage: &str, time: Option<f64>, error: &MasterError) -> Point {
    Point {
        rows,
        outcome: Err(failure_message(stage, time, error)),
    }
}

/// The stage of an error before the loop of [`simulate_scenario_keeping_rows`]: `initialize`
/// for the initialization-mode calls, else `set up` (the grid, the parameters, the
/// experiment).
fn setup_stage(e: &MasterError) -> &'static str {
    match e {
        MasterError::Call { call, .. } if call.contains("InitializationMode") => "initialize",
        _ => "set up",
    }
}

/// The message of a failed point (the module documentation): the FMUs' messages of status
/// Discard or worse logged since the point began, the plant's then the controller's, each
/// `<instance>: <message>`, joined by `; `; else `<error> (<stage>)`; with ` [at t = <t> s]`
/// for a failure in the loop (`time` given).
fn failure_message(stage: &str, time: Option<f64>, error: &MasterError) -> String {
    let kept = logging::take_all_messages();
    let logged: Vec<String> = INSTANCES
        .iter()
        .flat_map(|&instance| {
            kept.iter()
                .filter(move |m| m.instance == instance)
                // Discard is Trace, Error and Fatal are Error (logging's mapping).
                .filter(|m| matches!(m.level, Level::Trace | Level::Error))
                .map(move |m| format!("{instance}: {}", m.text))
        })
        .collect();
    let text = if logged.is_empty() {
        format!("{error} ({stage})")
    } else {
        logged.join("; ")
    };
    match time {
        Some(t) => format!("{text} [at t = {} s]", python_float_repr(t)),
        None => text,
    }
}

/// A request line that cannot be answered.
#[derive(Debug)]
pub enum LineError {
    /// Not a [`Request`]: the message and the column (1-based) in the line.
    Input { message: String, column: usize },
    /// The answer could not be written.
    Output(io::Error),
}

impl LineError {
    fn from_json(e: serde_json::Error) -> LineError {
        let text = e.to_string();
        let position = format!(" at line {} column {}", e.line(), e.column());
        let message = text.strip_suffix(&position).unwrap_or(&text).to_owned();
        LineError::Input {
            message,
            column: e.column(),
        }
    }
}

/// Why [`serve`] stopped before the end of its input.
#[derive(Debug)]
pub enum ServeError {
    /// A line that is not a request (1-based line number): exit status 2.
    Input {
        line: usize,
        column: usize,
        message: String,
    },
    /// Reading the input or writing an answer failed: exit status 1.
    Io(io::Error),
}

impl std::fmt::Display for ServeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ServeError::Input {
                line,
                column,
                message,
            } => write!(f, "stdin line {line}, column {column}: {message}"),
            ServeError::Io(e) => write!(f, "{e}"),
        }
    }
}

/// Answers every line of `input` on `output` (module documentation), each answer followed by
/// a newline and flushed; blank lines are skipped. Stops at the end of the input, at the
/// first line that is not a request, or when reading or writing fails.
pub fn serve(
    engine: &mut Engine,
    mut input: impl BufRead,
    mut output: impl Write,
) -> Result<(), ServeError> {
    let mut line = String::new();
    let mut number = 0;
    loop {
        line.clear();
        number += 1;
        match input.read_line(&mut line) {
            Ok(0) => return Ok(()),
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::InvalidData => {
                return Err(ServeError::Input {
                    line: number,
                    column: 1,
                    message: "the line is not UTF-8".to_owned(),
                });
            }
            Err(e) => return Err(ServeError::Io(e)),
        }
        let text = line.trim_end_matches(['\n', '\r']);
        if text.trim().is_empty() {
            continue;
        }
        match engine.answer(text, &mut output) {
            Ok(()) => {}
            Err(LineError::Input { message, column }) => {
                return Err(ServeError::Input {
                    line: number,
                    column,
                    message,
                });
            }
            Err(LineError::Output(e)) => return Err(ServeError::Io(e)),
        }
        output
            .write_all(b"\n")
            .and_then(|()| output.flush())
            .map_err(ServeError::Io)?;
    }
}

/// The plant and controller archives of `args`: the paths given (checked: the right FMU, of
/// `--fmi-version`), or the packaged ones.
fn load(args: &cli::Batch) -> Result<(Fmu, Fmu), Box<dyn std::error::Error>> {
    cli::load_pair_as(
        (args.plant.as_ref(), "--plant"),
        (args.controller.as_ref(), "--controller"),
        args.fmi_version,
    )
}

/// `scara-master batch`: loads the archives, then [`serve`]s stdin on stdout. Exit status 0 at
/// the end of stdin, 2 for a line that is not a request, 1 for archives that cannot be loaded
/// or a failed read or write (`error: …` on stderr).
pub fn main(args: &cli::Batch) -> ExitCode {
    let mut engine = match load(args) {
        Ok((plant, controller)) => Engine::new(plant, controller),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    logging::set_fmu_lines(false);
    let stdout = io::stdout().lock();
    match serve(&mut engine, io::stdin().lock(), BufWriter::new(stdout)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ ServeError::Input { .. }) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(ServeError::Io(e)) => {
            eprintln!("error: scara-master batch: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `x` as Python's `repr(float)` prints it: the shortest digits that read back to `x`, in
/// positional notation when the decimal exponent `e` (of `d.ddd × 10^e`) is in `-5 < e < 16`
/// (with `.0` if there is no fraction: `123.0`, `0.0001`), else in exponent notation with a
/// sign and at least two exponent digits (`1e-05`, `1.5e+16`); `inf`, `-inf`, `nan`.
pub fn python_float_repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".to_owned();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_owned();
    }
    // Rust's `{:e}`: the shortest round-trip digits, `-d.ddde-5` / `de16` / `0e0`.
    let sci = format!("{x:e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
    let exp: i32 = exp.parse().expect("`{:e}` has an integer exponent");
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    let digits: String = mantissa.chars().filter(|&c| c != '.').collect();
    if (-4..16).contains(&exp) {
        let n = digits.len() as i32;
        let body = if exp < 0 {
            format!("0.{}{digits}", "0".repeat((-exp - 1) as usize))
        } else if exp + 1 >= n {
            format!("{digits}{}.0", "0".repeat((exp + 1 - n) as usize))
        } else {
            let (int, frac) = digits.split_at((exp + 1) as usize);
            format!("{int}.{frac}")
        };
        format!("{sign}{body}")
    } else {
        let (first, rest) = digits.split_at(1);
        let dot = if rest.is_empty() { "" } else { "." };
        let esign = if exp < 0 { '-' } else { '+' };
        format!("{sign}{first}{dot}{rest}e{esign}{:02}", exp.abs())
    }
}

/// `s` as Python's `repr(str)` quotes it, for a printable string: in single quotes, or in
/// double quotes if it holds a single quote and no double quote; the backslash, the quote and
/// the control characters escaped (`\n`, `\r`, `\t`, `\xNN`, `\uNNNN`).
pub fn python_str_repr(s: &str) -> String {
    let quote = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    let mut out = String::with_capacity(s.len() + 2);
    out.push(quote);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == quote => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() && (c as u32) < 0x100 => {
                out.push_str(&format!("\\x{:02x}", c as u32));
            }
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push(quote);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Python 3's `repr` of these floats (printed by CPython 3.11).
    #[test]
    fn floats_print_as_python_repr() {
        for (x, py) in [
            (0.2, "0.2"),
            (1e-5, "1e-05"),
            (1e16, "1e+16"),
            (123.0, "123.0"),
            (0.0001, "0.0001"),
            (1.5e-7, "1.5e-07"),
            (1e22, "1e+22"),
            (1.2345e100, "1.2345e+100"),
            (9999999999999998.0, "9999999999999998.0"),
            (-0.0, "-0.0"),
            (0.1 + 0.2, "0.30000000000000004"),
            (0.0, "0.0"),
            (5e-324, "5e-324"),
            (f64::MAX, "1.7976931348623157e+308"),
            (0.39, "0.39"),
            (123456789012345.67, "123456789012345.67"),
            (1234567890123456.7, "1234567890123456.8"),
            (12345678901234567.0, "1.2345678901234568e+16"),
            (-2.5e-9, "-2.5e-09"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ] {
            assert_eq!(python_float_repr(x), py, "{x:e}");
        }
    }

    /// Python 3's `repr` of these strings.
    #[test]
    fn names_quote_as_python_repr() {
        for (s, py) in [
            ("plant.foo", "'plant.foo'"),
            ("it's", "\"it's\""),
            ("a\"b'c", "'a\"b\\'c'"),
            ("tab\t", "'tab\\t'"),
            ("é", "'é'"),
            ("\u{1}", "'\\x01'"),
            ("back\\slash", "'back\\\\slash'"),
            ("", "''"),
        ] {
            assert_eq!(python_str_repr(s), py, "{s:?}");
        }
    }

    fn parse(line: &str) -> Result<Request, String> {
        serde_json::from_str(line).map_err(|e| match LineError::from_json(e) {
            LineError::Input { message, column } => format!("{column}: {message}"),
            LineError::Output(e) => panic!("{e}"),
        })
    }

    /// A request with every field, one with only the required ones, and what is refused.
    #[test]
    fn requests_parse_and_refuse() {
        let r = parse(
            r#"{"id": [1, "a"], "params": [["plant.m2", 0.05], ["controller.mode", 2]],
                "step": 0.0005, "stop": 2, "disturbance": [0.01, -0.02], "series": true}"#,
        )
        .unwrap();
        assert_eq!(r.id.get(), r#"[1, "a"]"#);
        assert_eq!(
            r.params,
            [
                ("plant.m2".to_owned(), 0.05),
                ("controller.mode".to_owned(), 2.0)
            ]
        );
        assert_eq!((r.step, r.stop), (Some(0.0005), Some(2.0)));
        assert_eq!(r.disturbance, Some([0.01, -0.02]));
        assert!(r.series);

        let r = parse(r#"{"id":"x","params":[],"step":null}"#).unwrap();
        assert_eq!(r.id.get(), r#""x""#);
        assert!(r.params.is_empty() && r.step.is_none() && r.stop.is_none());
        assert!(r.disturbance.is_none() && !r.series);

        for (line, want) in [
            (r#"{"params":[]}"#, "missing field `id`"),
            (r#"{"id":1}"#, "missing field `params`"),
            (r#"{"id":1,"params":[],"stpo":1}"#, "unknown field `stpo`"),
            (
                r#"{"id":1,"params":[["plant.m2","0.05"]]}"#,
                "invalid type: string",
            ),
            (r#"{"id":1,"params":[["plant.m2"]]}"#, "invalid length 1"),
            (
                r#"{"id":1,"params":[],"disturbance":[1]}"#,
                "invalid length 1",
            ),
            (
                r#"{"id":1,"params":[],"series":1}"#,
                "invalid type: integer",
            ),
            (r#"{"id":1,"params":[]"#, "EOF while parsing an object"),
            ("plant.m2=0.05", "expected value"),
        ] {
            let e = parse(line).unwrap_err();
            assert!(e.contains(want), "{line}: {e}");
            assert!(!e.contains(" at line "), "{line}: {e}");
        }
    }

    /// The request's numbers are read to the nearest `f64` (the `float_roundtrip` parser),
    /// written as Python's `repr` writes them (17 significant digits, subnormals).
    #[test]
    fn numbers_read_exactly() {
        for x in [
            0.1 + 0.2,
            std::f64::consts::PI / 3.0,
            -6.201582464782085e-6,
            f64::MIN_POSITIVE,
            5e-324,
            f64::from_bits(0x000f_ffff_ffff_ffff),
            1.0 / 3.0e5,
            2.0_f64.sqrt() * 1e15,
        ] {
            let line = format!(
                r#"{{"id":0,"params":[["plant.m2",{}]]}}"#,
                python_float_repr(x)
            );
            assert_eq!(
                parse(&line).unwrap().params[0].1.to_bits(),
                x.to_bits(),
                "{line}"
            );
        }
    }

    /// The metric keys are the fields of the `metrics` object, in order.
    #[test]
    fn metric_keys_are_the_fields() {
        let m = JointMetrics {
            rise_time: Some(1.0),
            settling_time: None,
            overshoot_percent: Some(f64::NAN),
            max_deviation: None,
            peak_torque: 2.0,
            final_error: -0.0,
        };
        let text = serde_json::to_string(&Metrics::new(&[m, m])).unwrap();
        let keys: Vec<String> = METRIC_KEYS.iter().map(|k| format!("\"{k}\":")).collect();
        let mut at = 0;
        for key in &keys {
            let found = text[at..]
                .find(key.as_str())
                .unwrap_or_else(|| panic!("{key}: {text}"));
            at += found + key.len();
        }
        assert!(
            text.starts_with(r#"{"rise_time_1":1.0,"settling_time_1":null,"overshoot_1":null,"#)
        );
        assert!(
            text.ends_with(r#""peak_torque_2":2.0,"final_error_2":-0.0}"#),
            "{text}"
        );
    }
}
