//! The FMI 3.0 shared library of the `ScaraTrajectory` FMU: all 75 FMI 3.0 Model Exchange and
//! Co-Simulation functions (`fmi3*`, emitted by
//! `fmi3_export::export_fmi3_model_exchange_and_cosim!`) over [`scara_trajectory::ScaraTrajectory`], the same
//! model, variable table and physics as the FMI 2.0 library beside it (`../src`).
#![deny(unsafe_code)]

fmi3_export::export_fmi3_model_exchange_and_cosim!(scara_trajectory::ScaraTrajectory);
