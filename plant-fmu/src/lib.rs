//! ScaraPlant FMU.

pub mod dynamics;
pub mod integrator;
