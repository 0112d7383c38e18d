//! Test support for the integration tests of the packaged FMUs: what the tests need beyond
//! the master. The independent oracles (reference solution, IMC theory) are the crate
//! `scara-reference/`, which the FMUs' library crates use too.
//!
//! The master itself (the `fmi`-importer slaves, the co-simulation master, the metrics, the
//! paper reproduction and the `scara-master` binary) is the crate `scara-master/`, a
//! dev-dependency of this one: this library links neither the master nor an FMU crate.
//!
//! - [`archive`]: the 34 (44 with Model Exchange) FMI 2.0 functions and the symbols a
//!   packaged library exports, and
//!   the workspace root.
//! - [`master_bin`]: the `scara-master` executable, built on demand, for the tests that run
//!   the master as a process.
//! - [`generated`]: the blocks of the documentation that a test renders from what it measured.

pub mod archive;
pub mod generated;
pub mod master_bin;

pub use master_bin::scara_master_bin;
