//! The co-simulation master of the SCARA FMUs on the `fmi` crate's importer
//! (docs/design/fmi2-export.md §14), and the `scara-master` binary's command line.
//!
//! The FMUs are only ever loaded from the packaged archives in `target/fmu/` (FMI 2.0) and
//! `target/fmu/fmi3/` (FMI 3.0), or from paths given, through `fmi::import`: this crate links neither `plant-fmu` nor `controller-fmu`
//! (both export `fmi2DoStep`: never link two FMUs into one binary).
//!
//! - [`archive`]: where the archives are, building them once per process when missing or
//!   stale ([`archive::ensure_fmus`]).
//! - [`slave`]: [`Fmu`] (an imported archive, FMI 2.0 or FMI 3.0: [`FmiVersion`]) and
//!   [`Slave`] (one instance of either version, the same calls), name-based access through
//!   the archive's `modelDescription.xml`, errors carrying the FMI status.
//! - [`master`]: the communication grid, connections between slaves, the open-loop plant
//!   runner ([`master::run_open_loop`]) and the closed loop of plant and controller
//!   ([`master::run_coupled`]), Gauss-Seidel or Jacobi ([`master::Algorithm`]).
//! - [`model_exchange`]: the Model Exchange master (`closed-loop --interface me`): the same
//!   loop through the FMUs' ME interface, the plant integrated with DOP853 (`ode_solvers`),
//!   the controller's samples as time events ([`model_exchange::run_me`]).
//! - [`metrics`]: step-response metrics (rise and settling time, overshoot, deviations).
//! - [`paper`]: the paper-reproduction cases and their report, the controller's step for
//!   the metrics, the CSV of a run with recorded variables.
//! - [`tracking`]: the tracking study of the paper report: ScaraTrajectory's line and
//!   circle under IMC and PID, its metrics and what the IMC theory predicts.
//! - [`logging`]: the `log` backend the importer's logger feeds: the FMUs' warnings and
//!   failures on stderr, the rest behind `RUST_LOG`; it also keeps the FMUs' messages per
//!   instance for tests.
//! - [`params`]: what the command line may set and record, with units, from the shipped
//!   FMUs' variable tables.
//! - [`xml`]: the archive's `<ModelVariables>` read with quick-xml, for the attributes the
//!   `fmi` crate's parser drops.
//! - [`cli`]: the command line of `scara-master` (`open-loop`, `closed-loop`, `paper`,
//!   `batch`), one `clap` definition, which `cargo xtask simulate` runs too.
//! - [`batch`]: `scara-master batch`, closed-loop runs read from stdin and answered on stdout
//!   as JSON lines, on instances reused from run to run (the native engine of `scara_sweep`).

pub mod archive;
pub mod batch;
pub mod cli;
pub mod logging;
pub mod master;
pub mod metrics;
pub mod model_exchange;
pub mod paper;
pub mod params;
pub mod slave;
pub mod tracking;
pub mod xml;

pub use archive::{ensure_fmus, ensure_fmus_version, fmu_dir, fmu_dir_version};
pub use master::{CoupledRow, CoupledRun, Row, Scenario, run_coupled, run_open_loop, run_scenario};
pub use slave::{FmiVersion, Fmu, MasterError, SavedState, Slave, Status, VarKind, Variable};
