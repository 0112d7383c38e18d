//! Independent oracles of the test suite, written apart from the FMU crates on purpose:
//!
//! - [`reference`](mod@reference): the SCARA equations of motion integrated by its own adaptive solver to a
//!   tight tolerance (the plant FMU is compared against it);
//! - [`imc_theory`]: the analytic closed loop of the IMC design (paper eq. 43) the controller
//!   is compared against.
//!
//! Plain Rust with no dependency, so the FMUs' library crates can use it in their tests
//! without any FMI or bindgen tooling.

pub mod imc_theory;
pub mod reference;
