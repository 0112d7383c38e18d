//! The `ScaraController` FMU's shared library: the 44 FMI 2.0 Model Exchange and Co-Simulation functions (`fmi2*`,
//! emitted by `fmi2_export::export_model_exchange_and_cosim!`) over [`scara_controller::ScaraController`]. The model, its variables
//! and its physics are the library crate `scara-controller`; this crate only exports them, so it can be
//! linked into no other FMU.
#![deny(unsafe_code)]

pub use scara_controller::ScaraController;

fmi2_export::export_model_exchange_and_cosim!(scara_controller::ScaraController);
