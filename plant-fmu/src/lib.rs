//! The `ScaraPlant` FMU: the nonlinear two-link SCARA robot of the paper as an FMI 2.0
//! Co-Simulation FMU.
//!
//! - [`dynamics`]: the equations of motion (paper eqs 16-21), pure nalgebra, no FMI.
//! - [`integrator`]: sixth-order Runge-Kutta over one communication step, torques held.
//! - [`model`]: value references ↔ fields, behind `fmi2_export::CoSimModel`.
//!
//! The 34 `fmi2*` C functions are emitted by `fmi2_export::export_cosim!`.
#![deny(unsafe_code)]

pub mod dynamics;
pub mod integrator;
pub mod model;

fmi2_export::export_cosim!(model::ScaraPlant);
