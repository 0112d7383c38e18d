//! Co-simulation master.

pub mod reference;
