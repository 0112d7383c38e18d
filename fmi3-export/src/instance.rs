//! One FMI 3.0 instance: what the importer's `fmi3Instance` points to.

use fmi2_export::CoSimModel;
use fmi2_export::instance::{Sim, fnv1a};

use crate::logger::Logger;

/// One instance of the FMU behind the FMI 3.0 ABI.
///
/// `#[repr(C)]` with the tag first, at offset 0: [`crate::ffi::instance`] reads it through a
/// raw pointer before any reference to the instance is made. The simulation, [`Sim`], is the
/// model layer's (the same as FMI 2.0's): lifecycle state, experiment, time and model.
#[repr(C)]
#[derive(Debug)]
pub struct Instance<M> {
    /// `instance_tag::<M>()` while the instance lives; cleared when it is freed.
    pub(crate) tag: u64,
    pub logger: Logger,
    /// The instance name (for messages).
    pub name: String,
    /// The resource directory the importer named (unused: these FMUs ship no resources).
    pub resource_path: Option<String>,
    /// Set after a panic: only `fmi3Reset`, `fmi3FreeInstance` and `fmi3SetDebugLogging` are
    /// accepted until then.
    pub poisoned: bool,
    pub sim: Sim<M>,
    /// The FMU states handed out and not yet freed; the importer gets their addresses, which
    /// are only compared with these boxes', never dereferenced.
    pub(crate) fmu_states: Vec<Box<Sim<M>>>,
}

/// The tag of `M`'s FMI 3.0 instances: the hash of its instantiation token (the GUID), with
/// another constant than FMI 2.0's, so neither version's handle passes for the other's.
pub(crate) fn instance_tag<M: CoSimModel>() -> u64 {
    fnv1a(M::INFO.guid.as_bytes()) ^ 0x464d_4933_494e_5354 // "FMI3INST"
}
