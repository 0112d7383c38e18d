//! The `ScaraTrajectory` FMU: reference trajectories for the two-link SCARA robot of the
//! paper as an FMI 2.0 Model Exchange and Co-Simulation FMU. The tip follows a path (hold, straight line,
//! circle) with a quintic time law; the FMU outputs the joint angles and rates of the arm
//! that puts its tip there (closed-form inverse kinematics), and the tip position.
//!
//! - [`path`]: forward and inverse kinematics, time law, paths, workspace check; no FMI.
//! - [`model`]: value references ↔ fields, behind `fmi2_export::CoSimModel`.
//! - [`variables`]: the FMU's variables, value references and `ModelInfo`.
//!
//! No C ABI here: the cdylib crate beside it exports the model with
//! `fmi2_export::export_cosim!`.
#![deny(unsafe_code)]

pub mod model;
pub mod path;
pub mod variables;

pub use model::ScaraTrajectory;
