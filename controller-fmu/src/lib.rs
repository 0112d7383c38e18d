//! The SCARA controller FMU (`ScaraController`). Placeholder crate: the controller is the
//! subject of the next issue; nothing is exported or packaged yet.
