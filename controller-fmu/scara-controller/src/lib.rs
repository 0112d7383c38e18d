//! The `ScaraController` FMU: the IMC position controller of the paper (section 3) with IMC
//! filter and reference filter, and the PID of Table 3, as an FMI 2.0 Co-Simulation and Model
//! Exchange FMU.
//!
//! - [`nominal`]: the controller's own linear model `J θ̈ + F0 θ̇ = τ` (eqs 23-29).
//! - [`imc`]: `Q~ = P~⁻¹`, the IMC filter, and the two realisations (classical equivalent,
//!   literal IMC with internal model) with their closed forms.
//! - [`pid`]: the decentralised PID.
//! - [`reference`](mod@reference): the internal step and the reference filter.
//! - [`lti`]: state-space blocks and their exact zero-order-hold discretisation.
//! - [`predictor`]: the one-step prediction of the angles for Jacobi masters.
//! - [`schedule`]: which co-simulation master drives the controller (`master_algorithm`,
//!   `master_delay`): pinned, or detected from its calls and the angles' response.
//! - [`model`]: value references ↔ fields, behind `fmi2_export::CoSimModel`.
//! - [`sampled`]: Model Exchange, the samples as time events (`fmi2_export::ModelExchange`).
//! - [`variables`]: the FMU's variables, value references and `ModelInfo`.
//!
//! No C ABI here: the cdylib crate beside it exports the model with
//! `fmi2_export::export_model_exchange_and_cosim!`, so this library links into tests, benchmarks and other
//! crates without exporting `fmi2*` symbols.
#![deny(unsafe_code)]

pub mod imc;
pub mod lti;
pub mod model;
pub mod nominal;
pub mod pid;
pub mod predictor;
pub mod reference;
pub mod sampled;
pub mod schedule;
pub mod variables;

pub use model::ScaraController;
