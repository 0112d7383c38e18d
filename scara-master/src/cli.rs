//! The command line of `scara-master`: one `clap` definition ([`Cli`]) of its three
//! commands, and what each one does.
//!
//! ```text
//! scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
//!                        [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]
//! scara-master closed-loop [--step s] [--stop s] [--set plant.name=value ...]
//!                          [--set controller.name=value ...] [--mode imc|pid]
//!                          [--record plant.name|controller.name ...]
//!                          [--disturbance tau1=N.m|tau2=N.m ...]
//!                          [--algorithm gauss-seidel|jacobi|staggered]
//!                          [--order controller,plant]
//!                          [--interface cs|me] [--rtol r] [--atol a]
//!                          [--fmi-version 2|3]
//!                          [--trajectory line|circle]
//!                          [--out file.csv] [--metrics | --summary]
//!                          [--metrics-json file.json]
//!                          [--plant-fmu path/to/ScaraPlant.fmu]
//!                          [--controller-fmu path/to/ScaraController.fmu]
//!                          [--trajectory-fmu path/to/ScaraTrajectory.fmu]
//! scara-master paper --out-dir DIR [--plant-fmu ...] [--controller-fmu ...]
//! scara-master batch [--plant path/to/ScaraPlant.fmu] [--controller path/to/ScaraController.fmu]
//!                    [--fmi-version 2|3]
//! ```
//!
//! `open-loop` runs the plant from 0 to `--stop` with constant torques and prints
//! `time,theta1,theta2,omega1,omega2,x,y`, one row per communication point (the first at
//! t = 0), each float in the shortest form that reads back to the same `f64`. Defaults: torques
//! 0, step and stop from the model description's DefaultExperiment. `--set` sets a parameter
//! before initialization (repeatable, each parameter once). Without `--fmu`, the archive is
//! `target/fmu/` (built first if missing or stale). Diagnostics go to stderr: every message
//! an FMU logs with status Warning, Discard, Error or Fatal (`<instance> [<status>]: …`,
//! [`logging`]); `RUST_LOG=info` adds the FMUs' other messages.
//!
//! `--set` values ([`params`]) are in the variable's unit (SI) unless a unit follows the
//! number: the unit or one of its display units (`controller.step_theta1=45deg`,
//! `plant.l1=70mm`); another unit, an unknown name (the message lists the parameters, closest
//! first), an output, and an input the master drives are refused as bad arguments. `--help`
//! lists every parameter with its units and start value.
//!
//! `closed-loop` runs plant and controller coupled ([`simulate_scenario_keeping_rows`]),
//! Gauss-Seidel, with `--algorithm jacobi` Jacobi, or with `--algorithm staggered` one slave
//! after the other in `--order` (default `controller,plant`; with `--trajectory`
//! `trajectory,controller,plant`), each set from the others' outputs after their last step
//! ([`Algorithm`]), and prints `time,theta1,theta2,tau1,tau2`, one row per communication point
//! including t = 0 and the stop time: the angles at t_k and the torques the plant is given for
//! the next step (Jacobi: read at t_k before the inputs are set; staggered: set just before
//! the plant's step). `--set` names the FMU as a prefix; `--mode imc|pid` is `--set
//! controller.mode=1|2`; step and stop default to the plant's DefaultExperiment. Every option is
//! given at most once, and every variable, joint or column once among the repeatable ones (`--mode
//! pid --set controller.mode=1` is an error, not "last wins"). The inputs the loop connects
//! (`plant.tau1/2`, `controller.theta1/2`), the reference inputs nothing drives
//! (`controller.theta1_ref/2_ref`) and `controller.reference=2` are refused. `--record plant.x`
//! adds a column `plant.x` (repeatable, in order). `--disturbance tau1=0.01` adds a constant torque
//! to the plant's input (the CSV keeps the controller's torques; repeatable, each joint once).
//! `--out FILE` writes the CSV there and prints the metrics instead; `--metrics` prints only the
//! metrics: one line with the scenario, then the table of [`markdown_table`] for the controller's
//! step (`step_time`, `step_theta1/2` from the overrides or the start values; the reference is 0
//! before the step, see [`paper`]), or `no step in the window: …` when the step comes at or after
//! the stop time; with `--record`, a table of each recorded variable's final value, minimum and
//! maximum (in its display unit) follows. A run whose loop fails (an FMU discards a step: the
//! closed loop diverged) still writes the rows up to the failure (to `--out`, or as the CSV on
//! stdout), then fails with one line: `error: closed loop diverged at t = 0.2 s: plant: <the FMU's
//! message>` ([`failure_line`]; the FMU's message is printed there only, not also as its
//! `plant [Discard]: …` line, [`logging::quote_last_failure`]). `--summary` prints, instead of the CSV, its header and last row
//! (recorded columns read once, at the end), then `rows: N`, `fnv1a64: <16 hex digits>` (FNV-1a 64
//! of every row's time, angles and torques as little-endian `f64` bits, row by row) and each
//! slave's `fmi2LastSuccessfulTime` (`plant.last_successful_time: …`,
//! `controller.last_successful_time: …`): the check of a long run without its CSV.
//!
//! `--interface me` runs the same closed loop through the FMUs' Model Exchange interface
//! instead of Co-Simulation ([`crate::model_exchange`]): this master integrates the plant's
//! ODE with DOP853 (`ode_solvers`) to `--rtol` (default 1e-10) and `--atol` (default 1e-12),
//! handles the controller's samples as time events (`fmi2NewDiscreteStates` until no FMU needs
//! another round, then `fmi2EnterContinuousTimeMode`), and writes the same CSV on the same
//! grid: a row at every `--step` instant (the controller's `sample_period` is `--step` unless
//! `--set controller.sample_period=…`). It equals the Gauss-Seidel CS run to the integrator's
//! tolerance. `--interface cs` (the default) is the co-simulation master above; `--algorithm`
//! other than gauss-seidel, `--order` and `--summary` are for it only, `--rtol`/`--atol` for
//! `me` only (either mix is refused as a bad argument).
//!
//! `--fmi-version 3` runs the same closed loop (every option above, `--interface me` too) on
//! the FMI 3.0 archives, `target/fmu/fmi3/<id>.fmu` (or the `--plant-fmu`, `--controller-fmu`,
//! `--trajectory-fmu` given, which must then be FMI 3.0 archives), through the `fmi` crate's
//! FMI 3.0 importer: `fmi3InstantiateCoSimulation` (no event mode, no early return),
//! `fmi3EnterInitializationMode(tolerance, start, stop)`, `fmi3DoStep` with its out-arguments,
//! `fmi3Get/SetFloat64`, `fmi3SetInt32` for the Integer switches ([`crate::slave`]). The
//! coupling code is the same, and so is the run, bit for bit. The default, `2`, is the FMI 2.0
//! archives of `target/fmu/`; an archive of the other version given by path is refused. The
//! scenario line of `--metrics` then ends with `, FMI 3.0`. `open-loop --fmu` runs an
//! archive of either version; `paper` runs the FMI 2.0 archives.
//!
//! `--metrics-json FILE` also writes the step metrics of both joints to FILE as JSON
//! ([`metrics_json`]): `{"scenario": "<the scenario line --metrics prints>", "joints":
//! [{"joint": 1, "rise_time": …, "settling_time": …, "overshoot_percent": …, "max_deviation":
//! …, "peak_torque": …, "final_error": …}, {"joint": 2, …}], "rows": N}`, the numbers the
//! `f64`s of [`crate::metrics::JointMetrics`] in SI (s, %, rad, N·m) in the shortest form that
//! reads back to the same `f64`, `null` for a metric that does not apply (and for a non-finite
//! value), `rows` the number of communication points including t = 0. It works with or
//! without `--metrics`/`--out` (stdout is what it would be without it); when the step comes
//! at or after the stop time the metrics are still written, as computed (rise and settling
//! time `null`). A run that fails writes no JSON. It is refused with `--summary` and with
//! `--trajectory` (whose metrics are the tracking errors, not a step's).
//!
//! `--trajectory line|circle` adds the ScaraTrajectory FMU as a third slave
//! ([`crate::master::TRAJECTORY`]): `trajectory.path=2|3`, `controller.reference=2` (the
//! external reference inputs, connected to the trajectory's `theta1_ref`, `theta2_ref`), and
//! the plant's `theta1_start`/`theta2_start` set to the trajectory's (its start value or
//! `--set trajectory.theta1_start=…`; a different `--set plant.theta1_start` is refused), so
//! that the robot starts at rest on the path's start point. `--set trajectory.<name>=v` sets
//! its other parameters (only with `--trajectory`); Gauss-Seidel order trajectory, controller,
//! plant (Jacobi too). The CSV gets the columns [`TRAJECTORY_COLUMNS`] after the torques,
//! then the `--record`ed ones (a column of both only once); the metrics are then the tracking
//! errors (tip and joints, maximum and final: [`tracking_table`]) instead of the step's.
//!
//! `cargo xtask simulate [options]` builds the FMUs and runs `scara-master closed-loop
//! --metrics [options]`: the metrics table by default, the CSV too with `--out`.
//!
//! `paper` runs every case of [`paper::PAPER_CASES`] and writes `DIR/<case>.csv`
//! (`time,theta1,theta2,tau1,tau2,x,y,theta1_ref_filtered,theta2_ref_filtered,model_theta1,
//! model_theta2`), then every case of the tracking study ([`tracking`]: ScaraTrajectory's
//! line and circle under IMC with and without the reference filter and PID) as
//! `DIR/track_<path>_<controller>.csv` (`time,theta1,theta2,tau1,tau2,x_ref,y_ref,theta1_ref,
//! theta2_ref,omega1_ref,omega2_ref,x,y`), `DIR/report.md` with both, and `DIR/cases.json`
//! (every case's algorithm, stop time and parameters, for a second master), naming each file
//! on stdout.
//!
//! `batch` runs closed loops read from stdin, one JSON object per line (`{"id": …, "params":
//! [["plant.m2", 0.05], …], "step": …, "stop": …, "disturbance": [τ1, τ2], "series": false}`),
//! and answers each on stdout with one JSON line, flushed (`{"id": …, "status": "ok"|"failed",
//! "message": …, "rows": N, "metrics": {"rise_time_1": …, …}}`), on the same two instances reset
//! from run to run: the native engine of `python -m scara_sweep` ([`crate::batch`] has the
//! protocol). A line that is not such an object exits with status 2.
//!
//! Guard rails (warnings, never refusals; one `warning: …` line each on stderr before the
//! run): a `--set` angle (unit rad) given as a bare number above a turn (`warning:
//! controller.step_theta1=45: 45 rad = 2578°; did you mean 45deg?`), a communication step
//! above a tenth of the run, a run that ends at or before the controller's reference step.
//! The settings are echoed without float noise ([`params::plain`]: `stop = 1.4 s`).
//!
//! Exit codes: 0 on success (and for `--help`), 2 for bad arguments (on stderr clap's message
//! with the usage, or, for a refused value such as a `--set`, the one `error: …` line and
//! the hint `For more information, try '--help'.`; nothing on stdout), 1 for a run that fails
//! (`error: …` on stderr; also an archive of another FMU: `--plant-fmu X is
//! ScaraController, not ScaraPlant`).

use std::{
    ffi::OsString,
    io::{self, BufWriter, Write},
    path::{Path, PathBuf},
    process::ExitCode,
};

use clap::{
    ArgAction, ArgMatches, Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum,
    builder::PossibleValue,
};
use model_description::ModelInfo;
use serde::Serialize;

use crate::{
    CoupledRow, CoupledRun, FmiVersion, Fmu, MasterError, Row, Scenario, logging,
    master::{
        Algorithm, CONTROLLER, LoopFailure, PLANT, PLANT_INPUTS, TRAJECTORY, gauss_seidel_order,
        simulate_scenario_keeping_rows,
    },
    metrics::{JointMetrics, markdown_table},
    model_exchange::{self, Tolerance},
    paper,
    params::{self, MODELS, closed_loop_setting, open_loop_setting},
    run_open_loop,
    tracking::{self, TrackingCase},
};

/// The usage of `open-loop`, continued under `Usage: scara-master open-loop `.
macro_rules! open_loop_usage {
    () => {
        "scara-master open-loop [--tau1 N.m] [--tau2 N.m] [--step s] [--stop s]
                              [--set name=value ...] [--fmu path/to/ScaraPlant.fmu]"
    };
}

/// The usage of `closed-loop`, continued under `Usage: scara-master closed-loop `.
macro_rules! closed_loop_usage {
    () => {
        "scara-master closed-loop [--step s] [--stop s] [--set plant.name=value ...]
                                [--set controller.name=value ...] [--mode imc|pid]
                                [--record plant.name|controller.name ...]
                                [--disturbance tau1=N.m|tau2=N.m ...]
                                [--algorithm gauss-seidel|jacobi|staggered]
                                [--order controller,plant]
                                [--interface cs|me] [--rtol r] [--atol a]
                                [--fmi-version 2|3]
                                [--trajectory line|circle]
                                [--out file.csv] [--metrics | --summary]
                                [--metrics-json file.json]
                                [--plant-fmu path/to/ScaraPlant.fmu]
                                [--controller-fmu path/to/ScaraController.fmu]
                                [--trajectory-fmu path/to/ScaraTrajectory.fmu]"
    };
}

/// The usage of `paper`.
macro_rules! paper_usage {
    () => {
        "scara-master paper --out-dir DIR [--plant-fmu ...] [--controller-fmu ...] \
         [--trajectory-fmu ...]"
    };
}

/// The usage of `batch`.
macro_rules! batch_usage {
    () => {
        "scara-master batch [--plant path/to/ScaraPlant.fmu] \
         [--controller path/to/ScaraController.fmu] [--fmi-version 2|3]"
    };
}

/// Runs the SCARA FMUs (ScaraPlant, ScaraController) through the `fmi` crate's importer and
/// prints CSV
///
/// The archives are target/fmu/*.fmu (built first if missing or stale) unless paths are
/// given. Diagnostics go to stderr (RUST_LOG for more). Exit code 2 for bad arguments, 1 for a
/// failed run.
#[derive(Debug, Clone, Parser)]
#[command(
    name = "scara-master",
    bin_name = "scara-master",
    override_usage = concat!(
        open_loop_usage!(),
        "\n       ",
        closed_loop_usage!(),
        "\n       ",
        paper_usage!(),
        "\n       ",
        batch_usage!()
    ),
    arg_required_else_help = true
)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Cmd,
}

/// The commands of `scara-master`.
#[derive(Debug, Clone, Subcommand)]
pub enum Cmd {
    /// Run the ScaraPlant FMU with constant torques and print CSV on stdout:
    /// time,theta1,theta2,omega1,omega2,x,y
    ///
    /// One row per communication point (the first at t = 0), each float in the shortest form
    /// that reads back to the same f64.
    OpenLoop(OpenLoop),
    /// Run ScaraPlant and ScaraController coupled and print CSV on stdout:
    /// time,theta1,theta2,tau1,tau2[,recorded variables]
    ///
    /// One row per communication point including t = 0 and the stop time: the angles at t_k
    /// and the torques the plant holds over the next step (Jacobi: read at t_k before the
    /// inputs are set). With --out, the CSV goes to the file and the metrics table to stdout;
    /// with --metrics, only the metrics table (a line naming the scenario, then rise time,
    /// settling time, overshoot, max deviation, peak torque and final error per joint); with
    /// --summary, the header, the last row, the row count, an FNV-1a hash of all rows and both
    /// FMUs' last successful time. --metrics-json FILE also writes the step metrics to FILE
    /// as JSON, full precision.
    ///
    /// With --trajectory line|circle, the ScaraTrajectory FMU is the third slave and drives
    /// the controller's reference (columns trajectory.x_ref, trajectory.y_ref,
    /// trajectory.theta1_ref, trajectory.theta2_ref, plant.x, plant.y are added; the metrics
    /// are the tracking errors).
    ///
    /// `cargo xtask simulate [options]` builds the FMUs and runs `scara-master closed-loop
    /// --metrics [options]`.
    ClosedLoop(Box<ClosedLoop>),
    /// Run the paper-reproduction cases and write `DIR/<case>.csv`, `DIR/report.md` and `DIR/cases.json`
    ///
    /// Each file written is named on stdout.
    Paper(Paper),
    /// Run closed loops read from stdin as JSON lines and answer each with one JSON line on
    /// stdout (the native engine of `python -m scara_sweep`)
    ///
    /// Each stdin line is one object {"id": any, "params": [["plant.m2", 0.05],
    /// ["controller.mode", 2.0], ...], "step": s, "stop": s, "disturbance": [N.m, N.m],
    /// "series": false} (step, stop, disturbance and series optional; parameters SI, set in
    /// order). Each answer is one line, flushed, in input order: {"id": (echoed), "status":
    /// "ok" or "failed", "message": "" or the FMUs' messages, "rows": N, "metrics":
    /// {"rise_time_1": s, "settling_time_1": s, "overshoot_1": %, "max_deviation_1": rad,
    /// "peak_torque_1": N.m, "final_error_1": rad, ..._2} or null}, with "series": true also
    /// "time", "theta1", "theta2", "tau1", "tau2". The run is closed-loop's (Gauss-Seidel), on
    /// two instances reset between runs (new ones after a failed run). Blank lines are
    /// skipped; end of stdin: exit 0; a line that is not such an object: one error line on
    /// stderr, exit 2. The FMUs' messages go into the failed runs' answers, not to stderr.
    /// The protocol in full: the documentation of the scara_master::batch module
    /// (scara-master/src/batch.rs) and docs/usage.md, "scara-master batch".
    Batch(Batch),
}

/// `scara-master batch`.
#[derive(Debug, Clone, Default, Args)]
#[command(override_usage = batch_usage!())]
pub struct Batch {
    /// The plant archive (default: target/fmu/ScaraPlant.fmu; with --fmi-version 3,
    /// target/fmu/fmi3/ScaraPlant.fmu)
    #[arg(long, value_name = "path/to/ScaraPlant.fmu")]
    pub plant: Option<PathBuf>,
    /// The controller archive (default: target/fmu/ScaraController.fmu; with --fmi-version 3,
    /// target/fmu/fmi3/ScaraController.fmu)
    #[arg(long, value_name = "path/to/ScaraController.fmu")]
    pub controller: Option<PathBuf>,
    /// The FMI version of the archives: 2 (the default) or 3
    #[arg(long, value_name = "2|3", value_parser = fmi_version, default_value = "2")]
    pub fmi_version: FmiVersion,
}

/// `scara-master open-loop`.
#[derive(Debug, Clone, Default, Args)]
#[command(override_usage = open_loop_usage!(), allow_negative_numbers = true)]
pub struct OpenLoop {
    /// Constant torque on joint 1 (N.m)
    #[arg(long, value_name = "N.m", value_parser = number, default_value_t = 0.0)]
    pub tau1: f64,
    /// Constant torque on joint 2 (N.m)
    #[arg(long, value_name = "N.m", value_parser = number, default_value_t = 0.0)]
    pub tau2: f64,
    /// Communication step size (s) (default: the model description's DefaultExperiment)
    #[arg(long, value_name = "s", value_parser = number)]
    pub step: Option<f64>,
    /// Stop time (s) (default: the model description's DefaultExperiment)
    #[arg(long, value_name = "s", value_parser = number)]
    pub stop: Option<f64>,
    /// Set a parameter before initialization: m2=0.08, theta1_start=30deg (repeatable, each
    /// parameter once; SI unless a unit is given)
    #[arg(
        long,
        value_name = "name=value",
        value_parser = open_loop_setting,
        long_help = open_loop_set_help()
    )]
    pub set: Vec<(String, f64)>,
    /// The plant archive (default: target/fmu/ScaraPlant.fmu)
    #[arg(long, value_name = "path/to/ScaraPlant.fmu")]
    pub fmu: Option<PathBuf>,
}

/// `--mode`: the controller's control law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// Internal Model Control (`controller.mode=1`, the default)
    Imc,
    /// PID (`controller.mode=2`)
    Pid,
}

impl Mode {
    /// The value of `controller.mode`.
    pub fn value(self) -> f64 {
        match self {
            Mode::Imc => 1.0,
            Mode::Pid => 2.0,
        }
    }
}

/// `--interface`: which FMI interface of the FMUs the closed loop runs (either version).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ValueEnum)]
pub enum Interface {
    /// Co-Simulation: the FMUs step themselves, the master exchanges at each step (default)
    #[default]
    Cs,
    /// Model Exchange: this master integrates the plant (DOP853) and handles the
    /// controller's samples as time events
    Me,
}

impl ValueEnum for Algorithm {
    fn value_variants<'a>() -> &'a [Self] {
        &Algorithm::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

/// `--trajectory`: the path of the ScaraTrajectory FMU (its `path` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TrajectoryPath {
    /// A straight line of the tip (`trajectory.path=2`)
    Line,
    /// A circle of the tip (`trajectory.path=3`)
    Circle,
}

impl TrajectoryPath {
    /// The value of `trajectory.path`.
    pub fn value(self) -> f64 {
        match self {
            TrajectoryPath::Line => 2.0,
            TrajectoryPath::Circle => 3.0,
        }
    }

    /// The command-line name: `line` or `circle`.
    pub fn name(self) -> &'static str {
        match self {
            TrajectoryPath::Line => "line",
            TrajectoryPath::Circle => "circle",
        }
    }
}

/// The columns `--trajectory` adds to the CSV, in this order after the torques: the
/// reference tip and angles, the plant's tip.
pub const TRAJECTORY_COLUMNS: [(usize, &str); 6] = [
    (TRAJECTORY, "x_ref"),
    (TRAJECTORY, "y_ref"),
    (TRAJECTORY, "theta1_ref"),
    (TRAJECTORY, "theta2_ref"),
    (PLANT, "x"),
    (PLANT, "y"),
];

/// `scara-master closed-loop`.
#[derive(Debug, Clone, Default, Args)]
#[command(override_usage = closed_loop_usage!(), allow_negative_numbers = true)]
pub struct ClosedLoop {
    /// Communication step size (s) (default: the plant's DefaultExperiment, 0.001)
    #[arg(long, value_name = "s", value_parser = number)]
    pub step: Option<f64>,
    /// Stop time (s) (default: the plant's DefaultExperiment, 1; with --trajectory, later if
    /// the motion ends after 0.7 s: its end plus 0.3 s)
    #[arg(long, value_name = "s", value_parser = number)]
    pub stop: Option<f64>,
    /// Set a parameter of either FMU, named with its prefix: plant.m2=0.08,
    /// controller.step_theta1=45deg (repeatable, each variable once; SI unless a unit is given)
    #[arg(
        long = "set",
        id = "set",
        value_name = "plant.name=value|controller.name=value",
        value_parser = closed_loop_set_arg,
        action = ArgAction::Append,
        long_help = closed_loop_set_help()
    )]
    set_args: Vec<(String, f64, String)>,
    /// The control law: --set controller.mode=1 (imc) or 2 (pid)
    #[arg(
        long = "mode",
        id = "mode",
        value_name = "imc|pid",
        value_enum,
        action = ArgAction::Append
    )]
    mode_args: Vec<Mode>,
    /// The parameter overrides in command-line order: every `--set` (values in the
    /// variable's unit), and `controller.mode` for `--mode` (filled in by
    /// [`Cli::from_command_line`], which refuses a variable given twice).
    #[arg(skip)]
    pub set: Vec<(String, f64)>,
    /// Add the variable as a CSV column named as given (repeatable, in order, each once);
    /// with --metrics or --out, a table of its final value, minimum and maximum follows the
    /// metrics
    #[arg(long, value_name = "plant.name|controller.name", value_parser = record)]
    pub record: Vec<(usize, String, String)>,
    /// Add a constant torque to what the plant receives (N.m) (the CSV keeps the
    /// controller's torques; repeatable, each joint once)
    #[arg(
        long = "disturbance",
        id = "disturbance",
        value_name = "tau1=N.m|tau2=N.m",
        value_parser = disturbance
    )]
    disturbance_args: Vec<(usize, f64)>,
    /// The constant torques added to the plant's inputs (N.m) (filled in by
    /// [`Cli::from_command_line`]).
    #[arg(skip)]
    pub disturbance: [f64; 2],
    /// The guard-rail warnings of the command line itself (a bare angle above a turn,
    /// [`params::bare_angle_warning`]), printed on stderr before the run (filled in by
    /// [`Cli::from_command_line`]).
    #[arg(skip)]
    pub warnings: Vec<String>,
    /// The master's algorithm: gauss-seidel (the controller sees the angles of t_k), jacobi
    /// (all outputs read before any input is set) or staggered (one slave after the other in
    /// --order, each set from the others' outputs after their last step)
    #[arg(
        long,
        value_name = "gauss-seidel|jacobi|staggered",
        value_enum,
        default_value_t = Algorithm::GaussSeidel
    )]
    pub algorithm: Algorithm,
    /// The staggered master's order of the slaves, comma-separated: controller,plant (the
    /// default) or plant,controller; with --trajectory all three (default
    /// trajectory,controller,plant)
    #[arg(
        long,
        value_name = "controller,plant",
        value_parser = slave_order,
        requires = "algorithm"
    )]
    pub order: Option<SlaveOrder>,
    /// The FMUs' interface: cs (Co-Simulation, the default) or me (Model Exchange: this master
    /// integrates the plant with DOP853 and handles the controller's samples as time events)
    #[arg(
        long,
        value_name = "cs|me",
        value_enum,
        default_value_t = Interface::Cs,
        long_help = "The FMUs' FMI interface. cs (the default): Co-Simulation, the FMUs \
                     step themselves and --algorithm says how the master exchanges. me: Model \
                     Exchange, this master integrates the plant's ODE with DOP853 (ode_solvers) \
                     to --rtol/--atol, takes the controller's samples as time events (its \
                     sample_period is --step unless set) and writes a row at every --step \
                     instant, as cs does: the same sampled-data system as gauss-seidel, to the \
                     integrator's tolerance. --algorithm (other than gauss-seidel), --order and \
                     --summary are for cs only."
    )]
    pub interface: Interface,
    /// With --interface me: DOP853's relative tolerance (default 1e-10)
    #[arg(long, value_name = "r", value_parser = number)]
    pub rtol: Option<f64>,
    /// With --interface me: DOP853's absolute tolerance (rad, rad/s; default 1e-12)
    #[arg(long, value_name = "a", value_parser = number)]
    pub atol: Option<f64>,
    /// The FMI version of the archives: 2 (target/fmu/, the default) or 3 (target/fmu/fmi3/,
    /// through the fmi crate's FMI 3.0 importer)
    #[arg(
        long,
        value_name = "2|3",
        value_parser = fmi_version,
        default_value = "2",
        long_help = "The FMI version of the archives. 2 (the default): the FMI 2.0 archives, \
                     target/fmu/<id>.fmu. 3: the FMI 3.0 archives, target/fmu/fmi3/<id>.fmu, \
                     through the fmi crate's FMI 3.0 importer (fmi3InstantiateCoSimulation \
                     without event mode or early return, fmi3EnterInitializationMode, \
                     fmi3DoStep; with --interface me fmi3InstantiateModelExchange). The same \
                     master, the same run. --plant-fmu, --controller-fmu and --trajectory-fmu \
                     must be archives of this version."
    )]
    pub fmi_version: FmiVersion,
    /// Run the ScaraTrajectory FMU as a third slave driving the controller's reference: a
    /// line or a circle of the tip
    #[arg(
        long,
        value_name = "line|circle",
        value_enum,
        long_help = "Run the ScaraTrajectory FMU (target/fmu/ScaraTrajectory.fmu) as a third \
                     slave driving the controller's reference: line sets trajectory.path=2 \
                     (default: 5 cm in +x over 0.5 s from t = 0.1 s), circle trajectory.path=3 \
                     (default: radius 2 cm, 1 s per turn, from t = 0.1 s). Also sets \
                     controller.reference=2 (external: trajectory.theta1_ref/theta2_ref -> \
                     controller.theta1_ref/theta2_ref) and plant.theta1_start/theta2_start to \
                     trajectory.theta1_start/theta2_start (a different --set \
                     plant.theta1_start is refused), so the robot starts at rest on the \
                     path. --set trajectory.<name>=value sets its other parameters. The CSV \
                     gets trajectory.x_ref, trajectory.y_ref, trajectory.theta1_ref, \
                     trajectory.theta2_ref, plant.x, plant.y after the torques; the metrics \
                     are the tracking errors. Give --stop to cover the path (a line ends at \
                     t_start + duration, a circle at t_start + turns * period)."
    )]
    pub trajectory: Option<TrajectoryPath>,
    /// Write the CSV to this file and print the metrics table on stdout
    #[arg(long, value_name = "file.csv")]
    pub out: Option<PathBuf>,
    /// Print only the metrics table, no CSV
    #[arg(long)]
    pub metrics: bool,
    /// Also write the step metrics of both joints to this file as JSON, full precision (SI
    /// units; null for a metric that does not apply); not with --trajectory or --summary
    #[arg(
        long,
        value_name = "file.json",
        conflicts_with_all = ["trajectory", "summary"],
        long_help = "Also write the step metrics of both joints to this file as JSON: \
                     {\"scenario\": \"<the scenario line --metrics prints>\", \"joints\": \
                     [{\"joint\": 1, \"rise_time\": s, \"settling_time\": s, \
                     \"overshoot_percent\": %, \"max_deviation\": rad, \"peak_torque\": N.m, \
                     \"final_error\": rad}, {\"joint\": 2, ...}], \"rows\": N}, each number the \
                     shortest form that reads back to the same f64, null for a metric that does \
                     not apply. Stdout is unchanged (the CSV, or the table with --metrics or \
                     --out). Not written when the run fails. Not with --trajectory (its metrics \
                     are the tracking errors) or --summary."
    )]
    pub metrics_json: Option<PathBuf>,
    /// Print the header, the last row, the row count, the FNV-1a 64 hash of all rows and both
    /// FMUs' last successful time instead of the CSV
    #[arg(long, conflicts_with_all = ["out", "metrics"])]
    pub summary: bool,
    /// The plant archive (default: target/fmu/ScaraPlant.fmu)
    #[arg(long, value_name = "path/to/ScaraPlant.fmu")]
    pub plant_fmu: Option<PathBuf>,
    /// The controller archive (default: target/fmu/ScaraController.fmu)
    #[arg(long, value_name = "path/to/ScaraController.fmu")]
    pub controller_fmu: Option<PathBuf>,
    /// The trajectory archive (default: target/fmu/ScaraTrajectory.fmu; with --trajectory)
    #[arg(
        long,
        value_name = "path/to/ScaraTrajectory.fmu",
        requires = "trajectory"
    )]
    pub trajectory_fmu: Option<PathBuf>,
}

impl ClosedLoop {
    /// Whether stdout gets the scenario line and the metrics table instead of the CSV.
    pub fn prints_metrics(&self) -> bool {
        self.metrics || self.out.is_some()
    }

    /// Whether the run computes the step metrics and the scenario line: for stdout or for
    /// `--metrics-json`.
    fn needs_metrics(&self) -> bool {
        self.prints_metrics() || self.metrics_json.is_some()
    }

    /// Fills [`ClosedLoop::set`] and [`ClosedLoop::disturbance`] from the repeated options,
    /// in the order in which `matches` has them; a variable set twice (by `--set` or
    /// `--mode`), a joint disturbed twice or a variable recorded twice is an error.
    fn collect(&mut self, matches: &ArgMatches) -> Result<(), String> {
        self.check_interface()?;
        let indices = |id: &str| -> Vec<usize> {
            matches
                .indices_of(id)
                .map(Iterator::collect)
                .unwrap_or_default()
        };
        let sets = indices("set").into_iter().zip(
            self.set_args
                .iter()
                .map(|(n, v, given)| (n.clone(), *v, format!("--set {given}"))),
        );
        let modes = indices("mode")
            .into_iter()
            .zip(self.mode_args.iter().map(|m| {
                let name = match m {
                    Mode::Imc => "imc",
                    Mode::Pid => "pid",
                };
                let given = format!("--mode {name}");
                ("controller.mode".to_owned(), m.value(), given)
            }));
        let mut set: Vec<(usize, (String, f64, String))> = sets.chain(modes).collect();
        if let Some(path) = self.trajectory {
            let at = indices("trajectory").first().copied().unwrap_or(usize::MAX);
            let given = format!("--trajectory {}", path.name());
            for (name, value) in [
                ("trajectory.path", path.value()),
                ("controller.reference", params::EXTERNAL_REFERENCE),
            ] {
                set.push((at, (name.to_owned(), value, given.clone())));
            }
        }
        set.sort_by_key(|(i, _)| *i);
        let mut set: Vec<(String, f64, String)> = set.into_iter().map(|(_, s)| s).collect();
        if let Some((first, again)) = first_repeat(&set, |a, b| a.0 == b.0) {
            let ((name, _, first), (_, _, given)) = (&set[first], &set[again]);
            return Err(format!(
                "{name} is given twice: `{first}` and `{given}`; give it once"
            ));
        }
        if self.trajectory.is_some() {
            start_on_the_path(&mut set)?;
        } else if let Some((_, _, given)) = set.iter().find(|s| s.0.starts_with("trajectory.")) {
            return Err(format!(
                "`{given}` needs --trajectory line|circle (the trajectory FMU runs only then)"
            ));
        }
        self.set = set.into_iter().map(|(n, v, _)| (n, v)).collect();
        self.warnings = self
            .set_args
            .iter()
            .filter_map(|(_, _, given)| params::bare_angle_warning(given))
            .collect();
        let d = &self.disturbance_args;
        if let Some((first, again)) = first_repeat(d, |a, b| a.0 == b.0) {
            let name = PLANT_INPUTS[d[first].0];
            return Err(format!(
                "--disturbance {name} is given twice: `{name}={}` and `{name}={}`; give it once",
                d[first].1, d[again].1
            ));
        }
        for &(joint, torque) in d {
            self.disturbance[joint] = torque;
        }
        if let Some((_, again)) = first_repeat(&self.record, |a, b| a.2 == b.2) {
            let column = &self.record[again].2;
            return Err(format!("--record {column} is given twice; give it once"));
        }
        if self.trajectory.is_some() {
            let mut record: Vec<(usize, String, String)> = TRAJECTORY_COLUMNS
                .iter()
                .map(|&(i, name)| (i, name.to_owned(), format!("{}.{name}", MODELS[i].0)))
                .collect();
            for r in self.record.drain(..) {
                if !record.iter().any(|k| k.2 == r.2) {
                    record.push(r);
                }
            }
            self.record = record;
        } else if let Some((_, _, column)) = self.record.iter().find(|r| r.0 == TRAJECTORY) {
            return Err(format!(
                "`--record {column}` needs --trajectory line|circle (the trajectory FMU runs \
                 only then)"
            ));
        }
        Ok(())
    }

    /// Refuses the options of the other interface: `--rtol`/`--atol` without `--interface
    /// me`; `--algorithm` other than gauss-seidel, `--order` and `--summary` with it; a
    /// tolerance that is not finite and positive.
    fn check_interface(&self) -> Result<(), String> {
        match self.interface {
            Interface::Cs => {
                if self.rtol.is_some() || self.atol.is_some() {
                    return Err(
                        "--rtol and --atol are the tolerances of --interface me (the \
                                co-simulation FMUs integrate themselves)"
                            .to_owned(),
                    );
                }
            }
            Interface::Me => {
                let refused = [
                    (self.algorithm != Algorithm::GaussSeidel, "--algorithm"),
                    (self.order.is_some(), "--order"),
                    (self.summary, "--summary"),
                ];
                if let Some((_, option)) = refused.iter().find(|(given, _)| *given) {
                    return Err(format!(
                        "{option} is for --interface cs: the Model Exchange master resolves the \
                         loop at each of the controller's events (the gauss-seidel system)"
                    ));
                }
                self.tolerance().check().map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    }

    /// The ME integrator's tolerances: `--rtol`, `--atol`, or the defaults.
    pub fn tolerance(&self) -> Tolerance {
        let d = Tolerance::default();
        Tolerance {
            rtol: self.rtol.unwrap_or(d.rtol),
            atol: self.atol.unwrap_or(d.atol),
        }
    }

    /// The slaves of the run: 3 with `--trajectory`, else 2.
    fn slaves(&self) -> usize {
        if self.trajectory.is_some() { 3 } else { 2 }
    }
}

/// `--order`: the staggered master's order of the slaves, as indices into its slaves
/// ([`PLANT`], [`CONTROLLER`], [`TRAJECTORY`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlaveOrder(pub Vec<usize>);

/// `--order`: the slaves' names (`plant`, `controller`, `trajectory`), comma-separated, each
/// once.
fn slave_order(text: &str) -> Result<SlaveOrder, String> {
    let mut order = Vec::new();
    for name in text.split(',') {
        let Some(&(_, i, _)) = MODELS.iter().find(|(n, _, _)| *n == name.trim()) else {
            return Err(format!(
                "`{name}` is not a slave: expected plant, controller or trajectory"
            ));
        };
        if order.contains(&i) {
            return Err(format!("`{name}` is given twice"));
        }
        order.push(i);
    }
    Ok(SlaveOrder(order))
}

/// With `--trajectory`: sets `plant.theta1_start`, `plant.theta2_start` to the
/// trajectory's start angles (given with `--set trajectory.theta1_start=…`, else the start
/// value of its table), so the plant starts at rest on the path; an explicit plant start
/// angle that differs is refused, naming both.
fn start_on_the_path(set: &mut Vec<(String, f64, String)>) -> Result<(), String> {
    for angle in ["theta1_start", "theta2_start"] {
        let traj_name = format!("trajectory.{angle}");
        let plant_name = format!("plant.{angle}");
        let (traj, traj_given) = match set.iter().find(|s| s.0 == traj_name) {
            Some((_, v, given)) => (*v, format!("`{given}`")),
            None => {
                let v = params::real_start(&fmu_registry::trajectory::TRAJECTORY, angle)
                    .ok_or_else(|| format!("{traj_name} has no start value"))?;
                (v, "the start value of ScaraTrajectory".to_owned())
            }
        };
        match set.iter().find(|s| s.0 == plant_name) {
            Some((_, v, given)) if v.to_bits() != traj.to_bits() => {
                return Err(format!(
                    "`{given}` conflicts with {traj_name}={} ({traj_given}): with --trajectory \
                     the plant starts at the path's start pose; set {traj_name} instead",
                    params::short(traj)
                ));
            }
            Some(_) => {}
            None => set.push((plant_name, traj, format!("{traj_name} (--trajectory)"))),
        }
    }
    Ok(())
}

/// The first item equal (by `same`) to an earlier one: `(earlier, later)` indices.
fn first_repeat<T>(items: &[T], same: impl Fn(&T, &T) -> bool) -> Option<(usize, usize)> {
    (0..items.len()).find_map(|later| {
        (0..later)
            .find(|&earlier| same(&items[earlier], &items[later]))
            .map(|earlier| (earlier, later))
    })
}

/// `scara-master paper`.
#[derive(Debug, Clone, Default, Args)]
#[command(override_usage = paper_usage!())]
pub struct Paper {
    /// The directory for `<case>.csv`, `report.md` and `cases.json` (created if missing)
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    /// The plant archive (default: target/fmu/ScaraPlant.fmu)
    #[arg(long, value_name = "path/to/ScaraPlant.fmu")]
    pub plant_fmu: Option<PathBuf>,
    /// The controller archive (default: target/fmu/ScaraController.fmu)
    #[arg(long, value_name = "path/to/ScaraController.fmu")]
    pub controller_fmu: Option<PathBuf>,
    /// The trajectory archive of the tracking study (default: target/fmu/ScaraTrajectory.fmu)
    #[arg(long, value_name = "path/to/ScaraTrajectory.fmu")]
    pub trajectory_fmu: Option<PathBuf>,
}

/// A number, as `f64` reads it (non-finite values are left to the FMU to reject).
/// `--fmi-version`: `2` or `3` (also `2.0`, `3.0`).
fn fmi_version(text: &str) -> Result<FmiVersion, String> {
    let major = text.strip_suffix(".0").unwrap_or(text);
    major
        .parse()
        .ok()
        .and_then(FmiVersion::from_major)
        .ok_or_else(|| format!("FMI version `{text}`: expected 2 or 3"))
}

fn number(text: &str) -> Result<f64, String> {
    params::number(text)
}

/// `plant.<name>=value` or `controller.<name>=value` ([`params::closed_loop_setting`]), and
/// the text as given.
fn closed_loop_set_arg(kv: &str) -> Result<(String, f64, String), String> {
    let (name, value) = closed_loop_setting(kv)?;
    Ok((name, value, kv.to_owned()))
}

/// The long help of `closed-loop --set`: the sentence of the short help, the units rule and
/// every parameter of both FMUs with its unit and start value.
fn closed_loop_set_help() -> String {
    format!(
        "Set a parameter of either FMU before initialization, named with its prefix: \
         plant.m2=0.08, controller.step_theta1=45deg (repeatable, each variable once; \
         trajectory.<name> with --trajectory)\n\n{}{}{}",
        UNITS_RULE,
        "Inputs the master drives are refused too (the torques: --disturbance adds to them).\n",
        params::set_help(&[
            (Some("plant"), &fmu_registry::plant::PLANT),
            (Some("controller"), &fmu_registry::controller::CONTROLLER),
            (Some("trajectory"), &fmu_registry::trajectory::TRAJECTORY),
        ])
    )
}

/// The long help of `open-loop --set`.
fn open_loop_set_help() -> String {
    format!(
        "Set a parameter of the plant before initialization: m2=0.08, theta1_start=30deg \
         (repeatable, each parameter once)\n\n{}{}{}",
        UNITS_RULE,
        "The torques are --tau1, --tau2.\n",
        params::set_help(&[(None, &fmu_registry::plant::PLANT)])
    )
}

/// How `--set` reads a value's unit.
const UNITS_RULE: &str = "A value is in the variable's unit (SI: rad, s, kg, m, N.m) unless a \
                          unit follows the number: the unit itself or a display unit of it \
                          (45deg = 0.785398 rad, 70mm = 0.07 m); a unit that does not fit the \
                          variable is refused. ";

/// `plant.<name>` / `controller.<name>` (with `--trajectory`, `trajectory.<name>`): the
/// slave, the variable, the column name.
fn record(value: &str) -> Result<(usize, String, String), String> {
    match value.split_once('.') {
        Some(("plant", n)) if !n.is_empty() => Ok((PLANT, n.to_owned(), value.to_owned())),
        Some(("controller", n)) if !n.is_empty() => {
            Ok((CONTROLLER, n.to_owned(), value.to_owned()))
        }
        Some(("trajectory", n)) if !n.is_empty() => {
            Ok((TRAJECTORY, n.to_owned(), value.to_owned()))
        }
        _ => Err(
            "expected plant.<name> or controller.<name> (with --trajectory also \
             trajectory.<name>)"
                .to_owned(),
        ),
    }
}

/// `tau1=<N.m>` / `tau2=<N.m>`: the joint index and the torque, which must be finite.
fn disturbance(value: &str) -> Result<(usize, f64), String> {
    let (name, torque) = value
        .split_once('=')
        .ok_or("expected tau1=<N.m> or tau2=<N.m>")?;
    let joint = match name {
        "tau1" => 0,
        "tau2" => 1,
        _ => return Err("expected tau1 or tau2".to_owned()),
    };
    let torque = number(torque)?;
    if !torque.is_finite() {
        return Err(format!("`{torque}` is not finite"));
    }
    Ok((joint, torque))
}

impl Cli {
    /// Parses a command line (`args[0]` is the program name): clap's error for bad arguments
    /// (its exit code is 2, 0 for `--help`). Use this rather than clap's `Parser` methods,
    /// which leave [`ClosedLoop::set`] and [`ClosedLoop::disturbance`] empty.
    pub fn from_command_line<I, T>(args: I) -> Result<Cli, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<OsString> + Clone,
    {
        let matches = Cli::command().try_get_matches_from(args)?;
        let mut cli = Cli::from_arg_matches(&matches).map_err(|e| e.format(&mut Cli::command()))?;
        let checked = match (&mut cli.command, matches.subcommand()) {
            (Cmd::ClosedLoop(o), Some((_, m))) => o.collect(m),
            (Cmd::OpenLoop(o), _) => match first_repeat(&o.set, |a, b| a.0 == b.0) {
                Some((_, again)) => Err(format!(
                    "--set {} is given twice; give it once",
                    o.set[again].0
                )),
                None => Ok(()),
            },
            _ => Ok(()),
        };
        // Unformatted: `error_text` adds the hint.
        checked.map_err(|message| {
            clap::Error::raw(
                clap::error::ErrorKind::ArgumentConflict,
                format!("{message}\n"),
            )
        })?;
        Ok(cli)
    }

    /// Runs the command: exit code 0, or 1 with `error: …` on stderr.
    pub fn run(&self) -> ExitCode {
        let result = match &self.command {
            Cmd::OpenLoop(o) => open_loop(o),
            Cmd::ClosedLoop(o) => closed_loop(o),
            Cmd::Paper(o) => run_paper(o),
            // Its own exit codes: 2 for a bad input line.
            Cmd::Batch(o) => return crate::batch::main(o),
        };
        // A Discard message that the failure line did not quote.
        logging::flush_pending();
        match result {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        }
    }
}

/// The `scara-master` binary: parse the process's arguments and run the command.
pub fn main() -> ExitCode {
    let args: Vec<OsString> = std::env::args_os().collect();
    match Cli::from_command_line(&args) {
        Ok(cli) => cli.run(),
        Err(e) if e.use_stderr() => {
            eprint!("{}", error_text(&e));
            ExitCode::from(2)
        }
        Err(e) => {
            // --help: on stdout, exit code 0.
            let _ = e.print();
            ExitCode::SUCCESS
        }
    }
}

/// clap's message for a bad command line: clap's own text where it shows the usage
/// (an unknown argument, an option given twice, a missing value), else the message alone (a
/// `--set` value refused, a variable given twice, ...: one `error: …` line, no usage block)
/// followed by the hint `For more information, try '--help'.`.
pub fn error_text(e: &clap::Error) -> String {
    let text = e.render().to_string();
    if text.contains("\nUsage: ") || text.contains("\nFor more information") {
        return text;
    }
    format!("{}\n\n{HELP_HINT}\n", text.trim_end())
}

/// The line after a bad command line's message (clap's wording).
const HELP_HINT: &str = "For more information, try '--help'.";

fn open_loop(o: &OpenLoop) -> Result<(), Box<dyn std::error::Error>> {
    let fmu = match &o.fmu {
        Some(path) => load_as(path, "--fmu", &fmu_registry::plant::PLANT)?,
        None => Fmu::plant()?,
    };
    let step = o.step.or(fmu.default_step_size()).unwrap_or(1e-3);
    let stop = o.stop.or(fmu.default_stop_time()).unwrap_or(1.0);
    let params: Vec<(&str, f64)> = o.set.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let tau = [o.tau1, o.tau2];
    let rows = run_open_loop(&fmu, &params, |_| tau, step, stop)?;

    let mut out = BufWriter::new(io::stdout().lock());
    writeln!(out, "{}", Row::CSV_HEADER)?;
    for row in &rows {
        writeln!(out, "{}", row.csv_line())?;
    }
    out.flush()?;
    Ok(())
}

/// The archive at `path`, given as `option`, which must be the FMU `expected` (its
/// modelIdentifier): another one is refused before anything is set, `--plant-fmu
/// ScaraController.fmu is ScaraController, not ScaraPlant`.
pub fn load_as(path: &Path, option: &str, expected: &ModelInfo) -> Result<Fmu, String> {
    let fmu = Fmu::load(path).map_err(|e| format!("{option} {}: {e}", path.display()))?;
    let id = fmu.model_identifier();
    if id != expected.model_identifier {
        return Err(format!(
            "{option} {} is {id}, not {}",
            path.display(),
            expected.model_identifier
        ));
    }
    Ok(fmu)
}

/// [`load_as`] for a run on the archives of `version`: an archive of the other version is
/// refused, `--plant-fmu X is an FMI 2.0 archive, not FMI 3.0 (--fmi-version 3)`.
pub fn load_version_as(
    path: &Path,
    option: &str,
    expected: &ModelInfo,
    version: FmiVersion,
) -> Result<Fmu, String> {
    let fmu = load_as(path, option, expected)?;
    if fmu.fmi_version() != version {
        return Err(format!(
            "{option} {} is an {} archive, not {version} (--fmi-version {})",
            path.display(),
            fmu.fmi_version(),
            version.major()
        ));
    }
    Ok(fmu)
}

/// The plant and controller archives of `version`: the given paths (checked:
/// [`load_version_as`]) or the packaged ones, for `closed-loop` and `paper`.
fn load_pair(
    plant: Option<&PathBuf>,
    controller: Option<&PathBuf>,
    version: FmiVersion,
) -> Result<(Fmu, Fmu), Box<dyn std::error::Error>> {
    load_pair_as(
        (plant, "--plant-fmu"),
        (controller, "--controller-fmu"),
        version,
    )
}

/// [`load_pair`] with the options' names the messages give (`batch` names them `--plant`
/// and `--controller`).
pub(crate) fn load_pair_as(
    (plant, plant_option): (Option<&PathBuf>, &str),
    (controller, controller_option): (Option<&PathBuf>, &str),
    version: FmiVersion,
) -> Result<(Fmu, Fmu), Box<dyn std::error::Error>> {
    let plant = match plant {
        Some(path) => load_version_as(path, plant_option, &fmu_registry::plant::PLANT, version)?,
        None => Fmu::packaged_version(fmu_registry::plant::PLANT.model_identifier, version)?,
    };
    let controller = match controller {
        Some(path) => load_version_as(
            path,
            controller_option,
            &fmu_registry::controller::CONTROLLER,
            version,
        )?,
        None => Fmu::packaged_version(
            fmu_registry::controller::CONTROLLER.model_identifier,
            version,
        )?,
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
        let parts: Vec<String> = set
            .iter()
            .map(|(n, v)| format!("{n}={}", params::plain(*v)))
            .collect();
        parts.join(" ")
    };
    let (step, stop) = (params::plain(step), params::plain(stop));
    let mut line = format!(
        "scenario: mode {mode}, structure {structure}, algorithm {algorithm}, h = {step} s, \
         stop = {stop} s, overrides: {overrides}"
    );
    for (name, d) in ["tau1", "tau2"].iter().zip(disturbance) {
        if d != 0.0 {
            line.push_str(&format!(", disturbance {name} += {} N.m", params::plain(d)));
        }
    }
    line
}

/// 64-bit FNV-1a of the rows' bits: per row, time, angles and torques as little-endian `f64`.
fn rows_fnv1a64(rows: &[CoupledRow]) -> u64 {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    for bits in rows.iter().flat_map(|r| r.to_bits()) {
        h.write(&bits.to_le_bytes());
    }
    h.finish()
}

/// The slaves of a closed-loop run: new instances named `plant` and `controller`, and
/// `trajectory` if given.
fn instantiate_all(
    plant: &Fmu,
    controller: &Fmu,
    trajectory: Option<&Fmu>,
) -> Result<Vec<crate::Slave>, MasterError> {
    let mut slaves = vec![
        plant.instantiate("plant")?,
        controller.instantiate("controller")?,
    ];
    if let Some(trajectory) = trajectory {
        slaves.push(trajectory.instantiate("trajectory")?);
    }
    Ok(slaves)
}

/// The trajectory archive of `--trajectory`: `--trajectory-fmu` or the packaged one.
fn load_trajectory(o: &ClosedLoop) -> Result<Option<Fmu>, Box<dyn std::error::Error>> {
    if o.trajectory.is_none() {
        return Ok(None);
    }
    Ok(Some(match &o.trajectory_fmu {
        Some(path) => load_version_as(
            path,
            "--trajectory-fmu",
            &fmu_registry::trajectory::TRAJECTORY,
            o.fmi_version,
        )?,
        None => Fmu::packaged_version(
            fmu_registry::trajectory::TRAJECTORY.model_identifier,
            o.fmi_version,
        )?,
    }))
}

/// How long a `--trajectory` run without `--stop` goes on after the motion (s): 30 λ of the
/// paper's IMC, long enough for every controller's tracking error to settle.
const SETTLE: f64 = 0.3;

/// The tracking table of a `--trajectory` run, whose first recorded columns are
/// [`TRAJECTORY_COLUMNS`], in the shape of the step metrics' (`mode`, `joint`): per joint the
/// error `theta_i - theta_i_ref` (deg), then the tip error `|(x, y) - (x_ref, y_ref)|` (mm),
/// each as its maximum magnitude over the run and its final value.
pub fn tracking_table(mode: &str, run: &CoupledRun) -> String {
    let [x_ref, y_ref, th1_ref, th2_ref, x, y] = [0, 1, 2, 3, 4, 5].map(|k| run.series(k));
    let tip: Vec<f64> = (0..x.len())
        .map(|k| (x[k] - x_ref[k]).hypot(y[k] - y_ref[k]) * 1e3)
        .collect();
    let joint = |j: usize, r: &[f64]| -> Vec<f64> {
        run.rows
            .iter()
            .zip(r)
            .map(|(row, r)| (row.theta[j] - r) * model_description::DEG_PER_RAD)
            .collect()
    };
    let mut out = String::from(
        "| mode | joint | max abs tracking error | final tracking error |\n|---|---|---|---|\n",
    );
    for (name, unit, series) in [
        ("1", "deg", joint(0, &th1_ref)),
        ("2", "deg", joint(1, &th2_ref)),
        ("tip", "mm", tip),
    ] {
        let max = series.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let last = series.last().copied().unwrap_or(f64::NAN);
        out.push_str(&format!(
            "| {mode} | {name} | {} {unit} | {} {unit} |\n",
            params::short(max),
            params::short(last)
        ));
    }
    out
}

/// The one line of a closed loop that failed at a communication point: `closed loop
/// diverged at t = … s: <instance>: <the FMU's message>` when a step was discarded, else
/// `closed loop failed at t = … s: <the error>[: <the FMU's message>]`. The FMU's message
/// is the last warning or failure the failing instance logged.
pub fn failure_line(failure: &LoopFailure, fmu_message: Option<&str>) -> String {
    let t = params::short(failure.time);
    let instance = match &failure.error {
        MasterError::Call { instance, .. } => Some(instance.as_str()),
        _ => None,
    };
    match (instance, fmu_message) {
        (Some(instance), Some(m)) if failure.diverged() => {
            format!("closed loop diverged at t = {t} s: {instance}: {m}")
        }
        (_, _) if failure.diverged() => {
            format!("closed loop diverged at t = {t} s: {}", failure.error)
        }
        (Some(_), Some(m)) => format!("closed loop failed at t = {t} s: {}: {m}", failure.error),
        _ => format!("closed loop failed at t = {t} s: {}", failure.error),
    }
}

/// The error of a run that failed in its loop ([`failure_line`], quoting what the failing
/// instance logged).
fn loop_error(failure: &LoopFailure) -> Box<dyn std::error::Error> {
    let message = match &failure.error {
        MasterError::Call { instance, .. } => logging::quote_last_failure(instance),
        _ => None,
    };
    failure_line(failure, message.as_deref()).into()
}

/// `--summary`: the run on instances of its own so that their status can be read before they
/// are terminated; the recorded variables are read once, after the last exchange.
fn closed_loop_summary(
    o: &ClosedLoop,
    plant: &Fmu,
    controller: &Fmu,
    trajectory: Option<&Fmu>,
    scenario: &Scenario<'_>,
    step: f64,
    stop: f64,
) -> Result<String, Box<dyn std::error::Error>> {
    let mut slaves = instantiate_all(plant, controller, trajectory)?;
    let plain = Scenario {
        record: Vec::new(),
        ..scenario.clone()
    };
    let run = match simulate_scenario_keeping_rows(&mut slaves, &plain, step, stop)? {
        (run, None) => run,
        (_, Some(failure)) => return Err(loop_error(&failure)),
    };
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
    for (i, name) in MODELS.iter().take(slaves.len()).map(|&(n, i, _)| (i, n)) {
        let t = slaves[i].last_successful_time()?;
        out.push_str(&format!("{name}.last_successful_time: {t:e}\n"));
    }
    for &i in gauss_seidel_order(slaves.len()) {
        slaves[i].terminate()?;
    }
    Ok(out)
}

/// The table of the recorded variables after the metrics: final value, minimum and maximum
/// of each, in its display unit (deg for rad) or its unit.
fn recorded_table(o: &ClosedLoop, run: &CoupledRun) -> String {
    let mut out = String::from("| recorded | unit | final | min | max |\n|---|---|---|---|---|\n");
    for (k, (slave, name, column)) in o.record.iter().enumerate() {
        let info = params::MODELS
            .iter()
            .find(|(_, i, _)| i == slave)
            .map(|(_, _, info)| *info);
        let shown = info.and_then(|info| {
            let v = info.variable_by_name(name)?;
            params::display(info, v)
        });
        let (unit, factor, offset) = shown.unwrap_or(("", 1.0, 0.0));
        let series: Vec<f64> = run.series(k).iter().map(|v| v * factor + offset).collect();
        let last = series.last().copied().unwrap_or(f64::NAN);
        let min = series.iter().copied().fold(f64::INFINITY, f64::min);
        let max = series.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        out.push_str(&format!(
            "| {column} | {unit} | {} | {} | {} |\n",
            params::short(last),
            params::short(min),
            params::short(max)
        ));
    }
    out
}

/// The guard-rail warnings of a run from t = 0 to `stop` with the communication step `step`
/// (before it starts; each one line on stderr): a step larger than a tenth of the window
/// (`warning: --step 2 s is more than a tenth of the 1 s run: …`), and, for the controller's
/// internal step at `step_time` (`None` with `--trajectory`), a run that ends at or before it
/// (`warning: --stop 0.05 s ends before the reference step at controller.step_time = 0.1 s: …`).
/// Steps and windows the grid refuses (not finite, not positive) give none: their error
/// follows.
fn run_warnings(step: f64, stop: f64, step_time: Option<f64>) -> Vec<String> {
    let mut out = Vec::new();
    let window = stop;
    if step.is_finite() && step > 0.0 && window.is_finite() && window > 0.0 && step > window / 10.0
    {
        out.push(format!(
            "warning: --step {} s is more than a tenth of the {} s run: the response is \
             sampled too coarsely to measure",
            params::plain(step),
            params::plain(window)
        ));
    }
    if let Some(t_step) = step_time.filter(|&t| stop.is_finite() && stop <= t) {
        out.push(format!(
            "warning: --stop {} s ends before the reference step at controller.step_time = {} \
             s: no step response to measure",
            params::plain(stop),
            params::plain(t_step)
        ));
    }
    out
}

/// The line that replaces the metrics table when the reference steps at or after the stop
/// time (`None` if it steps inside the run).
fn no_step_line(steps: &[crate::metrics::Step; 2], stop: f64) -> Option<String> {
    let t_step = steps[0].t_step;
    (t_step >= stop && steps.iter().any(|s| s.target != s.initial)).then(|| {
        format!(
            "no step in the window: the reference steps at t = {} s (controller.step_time), \
             not before the stop time {} s; give a later --stop or an earlier \
             --set controller.step_time",
            params::short(t_step),
            params::short(stop)
        )
    })
}

/// One joint of [`MetricsJson`]: its number (1 or 2) and its [`JointMetrics`].
#[derive(Debug, Serialize)]
struct JointJson {
    joint: usize,
    rise_time: Option<f64>,
    settling_time: Option<f64>,
    overshoot_percent: Option<f64>,
    max_deviation: Option<f64>,
    peak_torque: f64,
    final_error: f64,
}

/// What `--metrics-json` writes.
#[derive(Debug, Serialize)]
struct MetricsJson<'a> {
    scenario: &'a str,
    joints: [JointJson; 2],
    rows: usize,
}

/// The `--metrics-json` document of a run (pretty-printed, a newline at the end):
/// `scenario` the line above the metrics table, `joints` the metrics of joint 1 and 2 as
/// their `f64`s (serde_json writes the shortest form that reads back to the same `f64`;
/// `None` and a non-finite value are `null`), `rows` the number of communication points.
pub fn metrics_json(scenario: &str, metrics: &[JointMetrics; 2], rows: usize) -> String {
    let joint = |j: usize| {
        let m = metrics[j];
        JointJson {
            joint: j + 1,
            rise_time: m.rise_time,
            settling_time: m.settling_time,
            overshoot_percent: m.overshoot_percent,
            max_deviation: m.max_deviation,
            peak_torque: m.peak_torque,
            final_error: m.final_error,
        }
    };
    let doc = MetricsJson {
        scenario,
        joints: [joint(0), joint(1)],
        rows,
    };
    let mut text = serde_json::to_string_pretty(&doc).expect("the metrics serialize");
    text.push('\n');
    text
}

fn closed_loop(o: &ClosedLoop) -> Result<(), Box<dyn std::error::Error>> {
    let (plant, controller) = load_pair(
        o.plant_fmu.as_ref(),
        o.controller_fmu.as_ref(),
        o.fmi_version,
    )?;
    let trajectory = load_trajectory(o)?;
    let step = o.step.or(plant.default_step_size()).unwrap_or(1e-3);
    let params: Vec<(&str, f64)> = o.set.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let default_stop = plant.default_stop_time().unwrap_or(1.0);
    let stop = match (o.stop, &trajectory) {
        (Some(stop), _) => stop,
        (None, Some(trajectory)) => {
            default_stop.max(tracking::motion(trajectory, &params)?.1 + SETTLE)
        }
        (None, None) => default_stop,
    };
    // The guard rails: warnings, never refusals, before the run.
    let step_time = match o.trajectory {
        Some(_) => None,
        None => Some(paper::controller_value(&controller, &params, "step_time")?),
    };
    for warning in o
        .warnings
        .iter()
        .cloned()
        .chain(run_warnings(step, stop, step_time))
    {
        eprintln!("{warning}");
    }
    let scenario = Scenario {
        params: params.clone(),
        torque_offset: o.disturbance,
        record: o.record.iter().map(|(i, n, _)| (*i, n.as_str())).collect(),
        algorithm: o.algorithm,
        order: o.order.as_ref().map(|o| o.0.clone()),
    };
    if o.summary {
        let summary = closed_loop_summary(
            o,
            &plant,
            &controller,
            trajectory.as_ref(),
            &scenario,
            step,
            stop,
        )?;
        let mut out = io::stdout().lock();
        out.write_all(summary.as_bytes())?;
        out.flush()?;
        return Ok(());
    }
    // The run, by the interface's master; the instances are terminated after a run that did
    // not fail (in the Gauss-Seidel order), and freed on return.
    let (run, failure, terminate): (_, _, Box<dyn FnOnce() -> Result<(), MasterError>>) =
        match o.interface {
            Interface::Cs => {
                let mut slaves = instantiate_all(&plant, &controller, trajectory.as_ref())?;
                debug_assert_eq!(slaves.len(), o.slaves());
                let (run, failure) =
                    simulate_scenario_keeping_rows(&mut slaves, &scenario, step, stop)?;
                let terminate = move || {
                    for &i in gauss_seidel_order(slaves.len()) {
                        slaves[i].terminate()?;
                    }
                    Ok(())
                };
                (run, failure, Box::new(terminate))
            }
            Interface::Me => {
                let mut slaves =
                    model_exchange::instantiate_all(&plant, &controller, trajectory.as_ref())?;
                debug_assert_eq!(slaves.len(), o.slaves());
                let (run, failure, _) = model_exchange::simulate_me_keeping_rows(
                    &mut slaves,
                    &scenario,
                    step,
                    stop,
                    o.tolerance(),
                )?;
                let terminate = move || {
                    for &i in gauss_seidel_order(slaves.len()) {
                        slaves[i].terminate()?;
                    }
                    Ok(())
                };
                (run, failure, Box::new(terminate))
            }
        };
    let columns: Vec<&str> = o.record.iter().map(|(_, _, c)| c.as_str()).collect();
    let csv = paper::run_csv(&run, &columns);
    if let Some(path) = &o.out {
        std::fs::write(path, &csv).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    let mut out = BufWriter::new(io::stdout().lock());
    if let Some(failure) = failure {
        if let Some(path) = &o.out {
            let end = run.rows.last().map_or(0.0, |r| r.time);
            eprintln!(
                "{}: the {} rows from t = 0 to {} s",
                path.display(),
                run.rows.len(),
                params::short(end)
            );
        } else if !o.prints_metrics() {
            out.write_all(csv.as_bytes())?;
            out.flush()?;
        }
        return Err(loop_error(&failure));
    }
    terminate()?;
    if !o.needs_metrics() {
        out.write_all(csv.as_bytes())?;
        out.flush()?;
        return Ok(());
    }
    let value = |name| paper::controller_value(&controller, &params, name);
    let mode = enum_name(value("mode")?, &["IMC", "PID"]);
    let structure = enum_name(value("structure")?, &["classical", "literal"]);
    let mut line = scenario_line(
        &mode,
        &structure,
        o.algorithm,
        step,
        stop,
        &o.set,
        o.disturbance,
    );
    if let Some(order) = &o.order {
        let names: Vec<&str> = order.0.iter().map(|&i| MODELS[i].0).collect();
        line.push_str(&format!(", order {}", names.join(",")));
    }
    if let Some(path) = o.trajectory {
        line.push_str(&format!(", trajectory {}", path.name()));
    }
    if o.interface == Interface::Me {
        let tol = o.tolerance();
        line.push_str(&format!(
            ", interface me (DOP853, rtol {:e}, atol {:e})",
            tol.rtol, tol.atol
        ));
    }
    if o.fmi_version != FmiVersion::V2 {
        line.push_str(&format!(", {}", o.fmi_version));
    }
    // The step metrics (not for --trajectory, whose table is the tracking errors' and which
    // --metrics-json refuses).
    let step_metrics = match o.trajectory {
        Some(_) => None,
        None => {
            let steps = paper::controller_steps(&controller, &params)?;
            Some((steps, paper::run_metrics(&run, steps)))
        }
    };
    if let (Some(path), Some((_, metrics))) = (&o.metrics_json, &step_metrics) {
        std::fs::write(path, metrics_json(&line, metrics, run.rows.len()))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    if !o.prints_metrics() {
        out.write_all(csv.as_bytes())?;
        out.flush()?;
        return Ok(());
    }
    writeln!(out, "{line}\n")?;
    match &step_metrics {
        None => write!(out, "{}", tracking_table(&mode, &run))?,
        Some((steps, metrics)) => match no_step_line(steps, stop) {
            Some(line) => writeln!(out, "{line}")?,
            None => write!(out, "{}", markdown_table(&[(mode, *metrics)]))?,
        },
    }
    if !o.record.is_empty() {
        write!(out, "\n{}", recorded_table(o, &run))?;
    }
    out.flush()?;
    Ok(())
}

fn run_paper(o: &Paper) -> Result<(), Box<dyn std::error::Error>> {
    let (plant, controller) = load_pair(
        o.plant_fmu.as_ref(),
        o.controller_fmu.as_ref(),
        FmiVersion::V2,
    )?;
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
    let trajectory = match &o.trajectory_fmu {
        Some(path) => load_as(
            path,
            "--trajectory-fmu",
            &fmu_registry::trajectory::TRAJECTORY,
        )?,
        None => Fmu::packaged(fmu_registry::trajectory::TRAJECTORY.model_identifier)?,
    };
    let mut tracking = Vec::new();
    for case in TrackingCase::all() {
        let r = tracking::run_tracking_case(&plant, &controller, &trajectory, &case)
            .map_err(|e| format!("case {}: {e}", case.file_name()))?;
        write(&format!("{}.csv", case.file_name()), &r.csv())?;
        tracking.push(r);
    }
    let mut report = paper::report(&runs);
    report.push_str(&tracking::tracking_report(&tracking));
    report.push_str(&paper::me_cross_check(&plant, &controller, &runs)?);
    write("report.md", &report)?;
    write("cases.json", &cases_json())?;
    Ok(())
}

/// `DIR/cases.json` of `paper`: every case as the master ran it, so that a second master
/// (the FMPy cross-check, `integration-tests/python/paper_crosscheck.py`) reruns the cases
/// from this file instead of a copy of their parameters. `cases`: name, algorithm
/// ([`Algorithm::name`]), stop time (s), torque offset (N·m) and the parameters as
/// `[qualified name, value]` pairs in the order they are set ([`paper::PaperCase::parameters`]);
/// `tracking`: name (the CSV's), path, stop time and parameters
/// ([`TrackingCase::params`]).
fn cases_json() -> String {
    use serde_json::json;
    let pairs = |p: Vec<(String, f64)>| -> Vec<serde_json::Value> {
        p.into_iter().map(|(n, v)| json!([n, v])).collect()
    };
    let cases: Vec<_> = paper::PAPER_CASES
        .iter()
        .map(|c| {
            json!({
                "name": c.name,
                "algorithm": c.algorithm.name(),
                "stop": c.stop,
                "torque_offset": c.torque_offset,
                "parameters": pairs(c.parameters()),
            })
        })
        .collect();
    let tracking: Vec<_> = TrackingCase::all()
        .iter()
        .map(|c| {
            json!({
                "name": c.file_name(),
                "path": c.path.name,
                "stop": c.path.stop,
                "parameters": pairs(c.params()),
            })
        })
        .collect();
    let mut text = serde_json::to_string_pretty(&json!({ "cases": cases, "tracking": tracking }))
        .expect("the cases serialize");
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use clap::error::ErrorKind;
    use model_description::DEG_PER_RAD;

    use super::*;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::from_command_line(std::iter::once("scara-master").chain(args.iter().copied()))
    }

    /// What `scara-master args` prints for bad arguments.
    fn printed(args: &[&str]) -> String {
        error_text(&parse(args).unwrap_err())
    }

    /// The parsed `closed-loop args`, or the text `scara-master` prints for them.
    fn closed(args: &[&str]) -> Result<ClosedLoop, String> {
        let mut all = vec!["closed-loop"];
        all.extend(args);
        match parse(&all).map_err(|_| printed(&all))?.command {
            Cmd::ClosedLoop(o) => Ok(*o),
            other => panic!("{other:?}"),
        }
    }

    /// The text of a bad command line: clap's own, which shows the command's usage (an
    /// unknown argument, an option given twice), or the message alone, one `error: …` line
    /// (and clap's list of the possible values) followed by the hint, without the usage block
    /// (item 12 of the front-door issue: a `--set` error was followed by 13 lines of usage).
    fn assert_brief_or_clap(e: &str) {
        if e.contains("\nUsage: scara-master ") {
            return;
        }
        let lines: Vec<&str> = e.lines().collect();
        assert!(lines[0].starts_with("error: "), "{e}");
        assert_eq!(lines[lines.len() - 2..], ["", HELP_HINT], "{e}");
        assert!(
            lines[1..lines.len() - 2].iter().all(|l| l.is_empty()
                || l.starts_with("  [possible values: ")
                || l.starts_with("  tip: ")),
            "{e}"
        );
    }

    /// Every error of a `--set` value is its one line and the hint.
    #[test]
    fn a_set_error_is_one_line_and_the_hint() {
        for (args, message) in [
            (
                &["closed-loop", "--set", "controller.step_theta1=45mm"][..],
                "error: invalid value 'controller.step_theta1=45mm' for '--set \
                 <plant.name=value|controller.name=value>': `mm` is not a unit of \
                 controller.step_theta1 (its unit is rad; give rad|deg or a plain number in rad)",
            ),
            (
                &[
                    "closed-loop",
                    "--set",
                    "plant.m2=0.08",
                    "--set",
                    "plant.m2=0.09",
                ],
                "error: plant.m2 is given twice: `--set plant.m2=0.08` and `--set plant.m2=0.09`; \
                 give it once",
            ),
            (
                &["open-loop", "--set", "mm2=1"],
                "error: invalid value 'mm2=1' for '--set <name=value>': ScaraPlant has no \
                 variable `mm2`; its parameters, closest first: m2, m1",
            ),
        ] {
            let e = printed(args);
            let lines: Vec<&str> = e.lines().collect();
            assert_eq!(lines.len(), 3, "{args:?}: {e}");
            assert!(lines[0].starts_with(message), "{args:?}: {e}");
            assert_eq!(lines[1..], ["", HELP_HINT], "{args:?}: {e}");
        }
    }

    /// The guard rails of a run: a step above a tenth of the window, a window that ends at
    /// or before the reference step; warnings (lines on stderr), in that order, and none for
    /// the paper's run (1 ms, 1 s, the step at 0.1 s) or a grid the master refuses anyway.
    #[test]
    fn implausible_runs_warn() {
        assert!(run_warnings(0.001, 1.0, Some(0.1)).is_empty());
        // Exactly a tenth is still fine; no step time (--trajectory): no step rule.
        assert!(run_warnings(0.1, 1.0, Some(0.1)).is_empty());
        assert!(run_warnings(0.001, 0.05, None).is_empty());
        assert_eq!(
            run_warnings(2.0, 1.0, Some(0.1)),
            [
                "warning: --step 2 s is more than a tenth of the 1 s run: the response is sampled \
              too coarsely to measure"
            ]
        );
        assert_eq!(
            run_warnings(0.001, 0.05, Some(0.1)),
            [
                "warning: --stop 0.05 s ends before the reference step at controller.step_time = \
              0.1 s: no step response to measure"
            ]
        );
        // At the step time itself there is no response either; the window's number has no
        // float noise (0.1 + 0.2).
        let both = run_warnings(0.1, 0.1 + 0.2, Some(0.1 + 0.2));
        assert_eq!(both.len(), 2, "{both:?}");
        assert!(both[0].starts_with("warning: --step 0.1 s is more than a tenth of the 0.3 s run"));
        assert!(both[1].starts_with("warning: --stop 0.3 s ends before"));
        for (step, stop) in [(0.0, 1.0), (-1.0, 1.0), (f64::NAN, 1.0), (0.1, -1.0)] {
            assert!(run_warnings(step, stop, None).is_empty(), "{step} {stop}");
        }
    }

    /// A bare angle above a turn in a `--set` warns (the text as given), an angle with its
    /// unit does not.
    #[test]
    fn bare_angles_warn() {
        let o = closed(&[
            "--set",
            "controller.step_theta1=45",
            "--set",
            "controller.step_theta2=45deg",
            "--set",
            "plant.m2=45",
        ])
        .unwrap();
        assert_eq!(
            o.warnings,
            ["warning: controller.step_theta1=45: 45 rad = 2578°; did you mean 45deg?"]
        );
        assert!(closed(&[]).unwrap().warnings.is_empty());
    }

    #[test]
    fn the_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    /// `--fmi-version`: 2 (the default) or 3, also written `2.0`/`3.0`; any other value is a
    /// bad argument naming both.
    #[test]
    fn fmi_version_option() {
        assert_eq!(closed(&[]).unwrap().fmi_version, FmiVersion::V2);
        for (given, version) in [
            ("2", FmiVersion::V2),
            ("3", FmiVersion::V3),
            ("2.0", FmiVersion::V2),
            ("3.0", FmiVersion::V3),
        ] {
            let o = closed(&["--fmi-version", given]).unwrap();
            assert_eq!(o.fmi_version, version, "{given}");
            // Every other option goes with it, Model Exchange too.
            let o = closed(&["--fmi-version", given, "--interface", "me", "--mode", "pid"]);
            assert_eq!(o.unwrap().interface, Interface::Me, "{given}");
        }
        for bad in ["1", "4", "3.1", "fmi3", ""] {
            let e = closed(&["--fmi-version", bad]).unwrap_err();
            assert!(
                e.contains("expected 2 or 3") || e.contains("--fmi-version"),
                "{bad}: {e}"
            );
        }
        let mut cli = Cli::command();
        let sub = cli.find_subcommand_mut("closed-loop").unwrap();
        let help = sub.render_long_help().to_string();
        assert!(help.contains("[--fmi-version 2|3]"), "{help}");
        assert!(help.contains("target/fmu/fmi3/<id>.fmu"), "{help}");
    }

    #[test]
    fn closed_loop_options() {
        let o = closed(&[
            "--mode",
            "pid",
            "--set",
            "plant.m2=0.08",
            "--record",
            "plant.x",
            "--record",
            "controller.model_theta1",
            "--disturbance",
            "tau1=0.02",
            "--out",
            "run.csv",
        ])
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
            ("staggered", Algorithm::Staggered),
        ] {
            let with = closed(&["--algorithm", name]).unwrap();
            assert_eq!((with.algorithm, with.order), (algorithm, None));
        }
        let staggered = closed(&["--algorithm", "staggered", "--order", "plant,controller"]);
        assert_eq!(
            staggered.unwrap().order,
            Some(SlaveOrder(vec![PLANT, CONTROLLER]))
        );
        assert_eq!(o.out.as_deref(), Some(std::path::Path::new("run.csv")));
        assert!(o.prints_metrics() && !o.metrics);
        // Without the new options: CSV on stdout, as before.
        assert!(!closed(&["--stop", "0.1"]).unwrap().prints_metrics());
        assert!(closed(&["--metrics"]).unwrap().prints_metrics());
        // Negative numbers are values.
        let o = closed(&["--step", "-1", "--stop", "-3"]).unwrap();
        assert_eq!((o.step, o.stop), (Some(-1.0), Some(-3.0)));
        assert_eq!(
            closed(&["--disturbance", "tau2=-0.01"])
                .unwrap()
                .disturbance,
            [0.0, -0.01]
        );
    }

    #[test]
    fn mode_and_set_keep_their_order() {
        let o = closed(&[
            "--set",
            "plant.m2=0.08",
            "--mode",
            "pid",
            "--set",
            "controller.step_theta1=45deg",
        ])
        .unwrap();
        assert_eq!(
            o.set,
            [
                ("plant.m2".to_owned(), 0.08),
                ("controller.mode".to_owned(), 2.0),
                ("controller.step_theta1".to_owned(), 45.0 / DEG_PER_RAD),
            ]
        );
        assert!(closed(&[]).unwrap().set.is_empty());
    }

    /// Item 5 of the first-hour issue: an option or a variable given twice, or two that
    /// contradict each other, is a bad command line (not "last wins").
    #[test]
    fn nothing_is_given_twice() {
        for (a, needle) in [
            (
                &["--mode", "pid", "--set", "controller.mode=1"][..],
                "controller.mode is given twice: `--mode pid` and `--set controller.mode=1`; \
                 give it once",
            ),
            (
                &["--mode", "pid", "--mode", "imc"][..],
                "controller.mode is given twice: `--mode pid` and `--mode imc`",
            ),
            (
                &["--set", "plant.m2=0.08", "--set", "plant.m2=0.09"][..],
                "plant.m2 is given twice: `--set plant.m2=0.08` and `--set plant.m2=0.09`",
            ),
            (
                &["--disturbance", "tau1=0.01", "--disturbance", "tau1=0.02"][..],
                "--disturbance tau1 is given twice: `tau1=0.01` and `tau1=0.02`",
            ),
            (
                &["--record", "plant.x", "--record", "plant.x"][..],
                "--record plant.x is given twice",
            ),
            (
                &["--step", "0.001", "--step", "0.002"][..],
                "the argument '--step <s>' cannot be used multiple times",
            ),
            (
                &["--out", "a.csv", "--out", "b.csv"][..],
                "the argument '--out <file.csv>' cannot be used multiple times",
            ),
            (
                &["--algorithm", "jacobi", "--algorithm", "gauss-seidel"][..],
                "cannot be used multiple times",
            ),
        ] {
            let e = closed(a).unwrap_err();
            assert!(e.contains(needle), "{a:?}: {e}");
            assert_brief_or_clap(&e);
        }
        let mut all = vec!["closed-loop", "--mode", "pid", "--set", "controller.mode=2"];
        assert_eq!(parse(&all).unwrap_err().exit_code(), 2);
        all = vec!["open-loop", "--set", "m1=1", "--set", "m1=2"];
        let e = printed(&all);
        assert_eq!(
            e,
            format!("error: --set m1 is given twice; give it once\n\n{HELP_HINT}\n")
        );
        // Both joints once each are fine.
        let o = closed(&["--disturbance", "tau1=0.01", "--disturbance", "tau2=-0.01"]).unwrap();
        assert_eq!(o.disturbance, [0.01, -0.01]);
    }

    #[test]
    fn closed_loop_rejects_bad_options() {
        for (a, needles) in [
            (
                &["--mode", "lqr"][..],
                &[
                    "invalid value 'lqr' for '--mode <imc|pid>'",
                    "[possible values: imc, pid]",
                ][..],
            ),
            (
                &["--mode"][..],
                &[
                    "a value is required for '--mode <imc|pid>'",
                    "[possible values: imc, pid]",
                ],
            ),
            (
                &["--set", "m2=0.08"][..],
                &[
                    "'--set <plant.name=value|controller.name=value>'",
                    "expected plant.<name>",
                ],
            ),
            (&["--set", "plant.m2"][..], &["expected name=value"]),
            (
                &["--set", "plant.m2=heavy"][..],
                &["`heavy` is not a number"],
            ),
            (
                &["--record", "x"][..],
                &["'x' for '--record", "plant.<name>"],
            ),
            (&["--record", "plant."][..], &["plant.<name>"]),
            (&["--disturbance", "tau3=1"][..], &["tau1 or tau2"]),
            (&["--disturbance", "tau1"][..], &["tau1=<N.m>"]),
            (&["--disturbance", "tau2=x"][..], &["not a number"]),
            (&["--disturbance", "tau2=NaN"][..], &["not finite"]),
            (
                &["--stop", "abc"][..],
                &["'abc' for '--stop <s>'", "not a number"],
            ),
            (
                &["--out"][..],
                &["a value is required for '--out <file.csv>'"],
            ),
            (
                &["--algorithm"][..],
                &[
                    "a value is required for '--algorithm <gauss-seidel|jacobi|staggered>'",
                    "[possible values: gauss-seidel, jacobi, staggered]",
                ],
            ),
            (
                &["--algorithm", "newton"][..],
                &[
                    "invalid value 'newton' for '--algorithm <gauss-seidel|jacobi|staggered>'",
                    "[possible values: gauss-seidel, jacobi, staggered]",
                ],
            ),
            (
                &["--algorithm", "Jacobi"][..],
                &[
                    "invalid value 'Jacobi'",
                    "[possible values: gauss-seidel, jacobi, staggered]",
                ],
            ),
            (
                &["--order", "controller,plant"][..],
                &[
                    "the following required arguments were not provided",
                    "--algorithm",
                ],
            ),
            (
                &["--algorithm", "staggered", "--order", "controller,robot"][..],
                &["`robot` is not a slave: expected plant, controller or trajectory"],
            ),
            (
                &["--algorithm", "staggered", "--order", "plant,plant"][..],
                &["`plant` is given twice"],
            ),
            (&["--bogus"][..], &["unexpected argument '--bogus'"]),
        ] {
            let e = closed(a).unwrap_err();
            for needle in needles {
                assert!(e.contains(needle), "{a:?}: {e}");
            }
            assert_brief_or_clap(&e);
        }
    }

    /// `--trajectory line|circle`: the parameters it implies, in command-line order, the
    /// plant's start angles from the trajectory's, the columns it adds.
    #[test]
    fn trajectory_option() {
        let o = closed(&["--set", "plant.m2=0.08", "--trajectory", "line"]).unwrap();
        assert_eq!(o.trajectory, Some(TrajectoryPath::Line));
        assert_eq!(o.slaves(), 3);
        // The trajectory table's start angles (trajectory-fmu/README.md: 0 and π/2).
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert_eq!(
            o.set,
            [
                ("plant.m2".to_owned(), 0.08),
                ("trajectory.path".to_owned(), 2.0),
                ("controller.reference".to_owned(), 2.0),
                ("plant.theta1_start".to_owned(), 0.0),
                ("plant.theta2_start".to_owned(), half_pi),
            ]
        );
        let columns: Vec<&str> = o.record.iter().map(|r| r.2.as_str()).collect();
        assert_eq!(
            columns,
            [
                "trajectory.x_ref",
                "trajectory.y_ref",
                "trajectory.theta1_ref",
                "trajectory.theta2_ref",
                "plant.x",
                "plant.y"
            ]
        );
        // Given trajectory start angles go to the plant; an equal plant start is fine; a
        // recorded column of both is there once; Jacobi is accepted.
        let o = closed(&[
            "--trajectory",
            "circle",
            "--set",
            "trajectory.theta1_start=-10deg",
            "--set",
            "plant.theta2_start=90deg",
            "--record",
            "plant.x",
            "--record",
            "trajectory.omega1_ref",
            "--algorithm",
            "jacobi",
        ])
        .unwrap();
        let theta1 = -10.0 / DEG_PER_RAD;
        assert_eq!(
            o.set,
            [
                ("trajectory.path".to_owned(), 3.0),
                ("controller.reference".to_owned(), 2.0),
                ("trajectory.theta1_start".to_owned(), theta1),
                ("plant.theta2_start".to_owned(), 90.0 / DEG_PER_RAD),
                ("plant.theta1_start".to_owned(), theta1),
            ]
        );
        assert_eq!(o.record.len(), 7);
        assert_eq!(o.record[6].2, "trajectory.omega1_ref");
        // Without --trajectory: nothing changes.
        let o = closed(&["--record", "plant.x"]).unwrap();
        assert_eq!((o.trajectory, o.slaves(), o.record.len()), (None, 2, 1));
        assert!(o.set.is_empty());
    }

    /// Item (d): usage errors of `--trajectory`, with the command's usage, exit code 2.
    #[test]
    fn trajectory_usage_errors() {
        for (a, needles) in [
            (
                &["--trajectory", "spiral"][..],
                &[
                    "invalid value 'spiral' for '--trajectory <line|circle>'",
                    "[possible values: line, circle]",
                ][..],
            ),
            (
                &["--trajectory", "line", "--trajectory", "circle"][..],
                &["the argument '--trajectory <line|circle>' cannot be used multiple times"],
            ),
            (
                &["--trajectory", "line", "--trajectory", "line"][..],
                &["cannot be used multiple times"],
            ),
            (
                &["--trajectory", "line", "--set", "plant.theta1_start=0.3"][..],
                &[
                    "`--set plant.theta1_start=0.3` conflicts with trajectory.theta1_start=0 \
                     (the start value of ScaraTrajectory)",
                    "set trajectory.theta1_start instead",
                ],
            ),
            (
                &[
                    "--set",
                    "trajectory.theta2_start=80deg",
                    "--set",
                    "plant.theta2_start=90deg",
                    "--trajectory",
                    "circle",
                ][..],
                &[
                    "`--set plant.theta2_start=90deg` conflicts with trajectory.theta2_start=\
                   1.396263 (`--set trajectory.theta2_start=80deg`)",
                ],
            ),
            (
                &["--trajectory", "line", "--set", "controller.reference=1"][..],
                &[
                    "controller.reference is given twice: `--trajectory line` and `--set \
                   controller.reference=1`; give it once",
                ],
            ),
            (
                &["--set", "trajectory.path=3", "--trajectory", "line"][..],
                &[
                    "trajectory.path is given twice: `--set trajectory.path=3` and \
                   `--trajectory line`",
                ],
            ),
            (
                &["--set", "trajectory.duration=1"][..],
                &["`--set trajectory.duration=1` needs --trajectory line|circle"],
            ),
            (
                &["--record", "trajectory.x_ref"][..],
                &["`--record trajectory.x_ref` needs --trajectory line|circle"],
            ),
            (
                &["--trajectory-fmu", "t.fmu"][..],
                &["--trajectory <line|circle>"],
            ),
            (
                &["--trajectory", "line", "--set", "trajectory.periode=1"][..],
                &[
                    "ScaraTrajectory has no variable `periode`; its parameters, closest first: \
                   period",
                ],
            ),
            (
                &["--trajectory", "line", "--set", "trajectory.x_ref=1"][..],
                &["trajectory.x_ref is an output of ScaraTrajectory"],
            ),
        ] {
            let mut all = vec!["closed-loop"];
            all.extend(a);
            assert_eq!(parse(&all).unwrap_err().exit_code(), 2, "{a:?}");
            let e = closed(a).unwrap_err();
            for needle in needles {
                assert!(e.contains(needle), "{a:?}: {e}");
            }
            assert_brief_or_clap(&e);
        }
    }

    #[test]
    fn errors_exit_with_2_and_help_with_0() {
        for a in [
            &["closed-loop", "--mode", "lqr"][..],
            &["open-loop", "--tau1"],
            &["paper"],
            &["bogus"],
            &[],
        ] {
            let e = parse(a).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{a:?}: {e}");
            assert!(e.use_stderr(), "{a:?}");
        }
        for a in [
            &["--help"][..],
            &["-h"],
            &["help"],
            &["closed-loop", "--help"],
        ] {
            let e = parse(a).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::DisplayHelp, "{a:?}");
            assert_eq!(e.exit_code(), 0);
        }
    }

    #[test]
    fn summary_option() {
        let o = closed(&["--summary", "--stop", "3600"]).unwrap();
        assert!(o.summary && !o.prints_metrics());
        for (a, other) in [
            (&["--summary", "--metrics"][..], "--metrics"),
            (&["--out", "x.csv", "--summary"][..], "--out"),
        ] {
            let e = closed(a).unwrap_err();
            assert!(
                e.contains("cannot be used with") && e.contains("'--summary'") && e.contains(other),
                "{a:?}: {e}"
            );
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

    /// `--metrics-json FILE`: with or without `--metrics`/`--out` (stdout unchanged), not
    /// with `--trajectory` (tracking errors, not step metrics) or `--summary`.
    #[test]
    fn metrics_json_option() {
        let o = closed(&["--metrics-json", "m.json", "--stop", "0.5"]).unwrap();
        assert_eq!(
            o.metrics_json.as_deref(),
            Some(std::path::Path::new("m.json"))
        );
        assert!(
            o.needs_metrics() && !o.prints_metrics(),
            "stdout keeps the CSV"
        );
        let o = closed(&["--metrics", "--metrics-json=m.json", "--out", "r.csv"]).unwrap();
        assert!(o.needs_metrics() && o.prints_metrics());
        assert!(!closed(&[]).unwrap().needs_metrics());
        for (args, other) in [
            (
                &["--metrics-json", "m.json", "--trajectory", "line"][..],
                "--trajectory",
            ),
            (&["--summary", "--metrics-json", "m.json"][..], "--summary"),
        ] {
            let e = closed(args).unwrap_err();
            assert!(
                e.contains("cannot be used with")
                    && e.contains("'--metrics-json <file.json>'")
                    && e.contains(other)
                    && e.contains("Usage: scara-master closed-loop"),
                "{args:?}: {e}"
            );
        }
        let e = closed(&["--metrics-json"]).unwrap_err();
        assert!(
            e.contains("a value is required for '--metrics-json <file.json>'"),
            "{e}"
        );
        let help = Cli::command()
            .find_subcommand_mut("closed-loop")
            .unwrap()
            .render_long_help()
            .to_string();
        assert!(help.contains("--metrics-json <file.json>"), "{help}");
    }

    /// The JSON of `--metrics-json`: every field, the `f64`s bit for bit (shortest round-trip
    /// form), `null` for what does not apply and for a non-finite value.
    #[test]
    fn metrics_json_keeps_every_bit() {
        let awkward = [
            0.1 + 0.2,
            std::f64::consts::PI / 3.0,
            -6.201582464782085e-6,
            f64::MIN_POSITIVE,
            5e-324,
            1e300,
            -0.0,
        ];
        let joints = [
            JointMetrics {
                rise_time: Some(awkward[0]),
                settling_time: Some(awkward[1]),
                overshoot_percent: Some(awkward[6]),
                max_deviation: None,
                peak_torque: awkward[5],
                final_error: awkward[2],
            },
            JointMetrics {
                rise_time: None,
                settling_time: None,
                overshoot_percent: None,
                max_deviation: Some(awkward[3]),
                peak_torque: awkward[4],
                final_error: f64::NAN,
            },
        ];
        let line = scenario_line(
            "IMC",
            "classical",
            Algorithm::GaussSeidel,
            0.001,
            1.0,
            &[("plant.m2".to_owned(), 0.08)],
            [0.0; 2],
        );
        let text = metrics_json(&line, &joints, 1001);
        assert!(text.ends_with("}\n"), "{text}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys, ["joints", "rows", "scenario"]);
        assert_eq!(v["scenario"], line.as_str());
        assert!(line.starts_with("scenario: mode IMC"), "{line}");
        assert_eq!(v["rows"], 1001);
        let js = v["joints"].as_array().unwrap();
        assert_eq!(js.len(), 2);
        let f = |j: usize, k: &str| js[j][k].as_f64();
        let bits = |x: Option<f64>| x.map(f64::to_bits);
        for (j, m) in joints.iter().enumerate() {
            assert_eq!(js[j]["joint"], j + 1);
            assert_eq!(js[j].as_object().unwrap().len(), 7, "{text}");
            assert_eq!(bits(f(j, "rise_time")), bits(m.rise_time));
            assert_eq!(bits(f(j, "settling_time")), bits(m.settling_time));
            assert_eq!(bits(f(j, "overshoot_percent")), bits(m.overshoot_percent));
            assert_eq!(bits(f(j, "max_deviation")), bits(m.max_deviation));
            assert_eq!(bits(f(j, "peak_torque")), Some(m.peak_torque.to_bits()));
        }
        assert_eq!(bits(f(0, "final_error")), Some(awkward[2].to_bits()));
        // Absent metrics and a NaN are null, not left out.
        for key in [
            "rise_time",
            "settling_time",
            "overshoot_percent",
            "final_error",
        ] {
            assert!(js[1][key].is_null(), "{key}: {text}");
        }
        assert!(js[0]["max_deviation"].is_null());
        // The shortest round-trip form: 0.1 + 0.2 is 0.30000000000000004, not 0.3.
        assert!(
            text.contains("\"rise_time\": 0.30000000000000004,"),
            "{text}"
        );
        assert!(
            text.contains("\"final_error\": -6.201582464782085e-6"),
            "{text}"
        );
    }

    #[test]
    fn open_loop_options() {
        let Cmd::OpenLoop(o) = parse(&[
            "open-loop",
            "--tau1",
            "0.01",
            "--tau2",
            "-0.005",
            "--set",
            "m1=0.09",
            "--fmu",
            "p.fmu",
        ])
        .unwrap()
        .command
        else {
            panic!()
        };
        assert_eq!([o.tau1, o.tau2], [0.01, -0.005]);
        assert_eq!(o.set, [("m1".to_owned(), 0.09)]);
        assert_eq!(o.fmu, Some(PathBuf::from("p.fmu")));
        let e = printed(&["open-loop", "--set", "m2"]);
        assert_eq!(
            e,
            format!(
                "error: invalid value 'm2' for '--set <name=value>': expected name=value\n\n\
                 {HELP_HINT}\n"
            )
        );
    }

    #[test]
    fn paper_needs_an_out_dir() {
        let e = printed(&["paper"]);
        assert!(e.contains("--out-dir <DIR>"), "{e}");
        assert!(e.contains("Usage: scara-master paper --out-dir DIR"), "{e}");
        let Cmd::Paper(o) = parse(&["paper", "--out-dir", "d"]).unwrap().command else {
            panic!()
        };
        assert_eq!(o.out_dir, PathBuf::from("d"));
    }

    /// `batch`: the archives and the FMI version, nothing else; its help names the protocol.
    #[test]
    fn batch_options() {
        let Cmd::Batch(o) = parse(&["batch"]).unwrap().command else {
            panic!()
        };
        assert_eq!((o.plant, o.controller), (None, None));
        assert_eq!(o.fmi_version, FmiVersion::V2);
        let Cmd::Batch(o) = parse(&[
            "batch",
            "--plant",
            "p.fmu",
            "--controller",
            "c.fmu",
            "--fmi-version",
            "3",
        ])
        .unwrap()
        .command
        else {
            panic!()
        };
        assert_eq!(o.plant, Some(PathBuf::from("p.fmu")));
        assert_eq!(o.controller, Some(PathBuf::from("c.fmu")));
        assert_eq!(o.fmi_version, FmiVersion::V3);
        for args in [
            &["batch", "--plant-fmu", "p.fmu"][..],
            &["batch", "--set", "plant.m2=0.05"],
            &["batch", "--fmi-version", "4"],
        ] {
            assert_eq!(parse(args).unwrap_err().exit_code(), 2, "{args:?}");
        }
        let help = Cli::command()
            .find_subcommand_mut("batch")
            .unwrap()
            .render_long_help()
            .to_string();
        for needle in [
            "Usage: scara-master batch [--plant path/to/ScaraPlant.fmu]",
            "\"params\"",
            "\"rise_time_1\"",
            "scara_master::batch",
        ] {
            assert!(help.contains(needle), "{needle}: {help}");
        }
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
