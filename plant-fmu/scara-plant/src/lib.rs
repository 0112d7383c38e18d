//! The `ScaraPlant` FMU: the nonlinear two-link SCARA robot of the paper as an FMI 2.0
//! Model Exchange and Co-Simulation FMU.
//!
//! - [`dynamics`]: the equations of motion (paper eqs 16-21), pure nalgebra, no FMI.
//! - [`integrator`]: sixth-order Runge-Kutta over one communication step, torques held.
//! - [`model`]: value references ↔ fields, behind `fmi2_export::CoSimModel`.
//! - [`stamp`]: which torque a step holds when the torques come with their time stamp.
//! - [`variables`]: the FMU's variables, value references and `ModelInfo`.
//!
//! No C ABI here: the cdylib crate beside it exports the model with
//! `fmi2_export::export_cosim!`, so this library links into tests, benchmarks and other
//! crates without exporting `fmi2*` symbols.
#![deny(unsafe_code)]

pub mod dynamics;
pub mod integrator;
pub mod model;
pub mod stamp;
pub mod variables;

pub use model::ScaraPlant;
