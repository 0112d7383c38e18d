//! Test support for the integration tests of the packaged FMUs: the independent oracles the
//! FMUs and the master are checked against, and what the tests need beyond the master.
//!
//! The master itself (the `fmi`-importer slaves, the co-simulation master, the metrics, the
//! paper reproduction and the `scara-master` binary) is the crate `scara-master/`, a
//! dev-dependency of this one: this library links neither the master nor an FMU crate, so the
//! FMU crates' own tests use the oracles without the importer.
//!
//! - [`reference`](mod@reference): the independent reference solution of the plant ODE.
//! - [`imc_theory`]: closed forms of the paper's IMC loop (eqs 42-43) and the first-order
//!   theory of the sampled loop's error, for the tests against the paper.
//! - [`archive`]: the 34 FMI 2.0 functions and the symbols a packaged library exports, and
//!   the workspace root.
//! - [`master_bin`]: the `scara-master` executable, built on demand, for the tests that run
//!   the master as a process.

pub mod archive;
pub mod imc_theory;
pub mod master_bin;
pub mod reference;

pub use master_bin::scara_master_bin;
