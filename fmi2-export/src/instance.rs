//! One FMU instance: what the master's `fmi2Component` points to.

use model_description::{BaseType, VarType};

use crate::logger::Logger;
use crate::model::CoSimModel;
use crate::state::{Interface, State};

/// Everything an FMU state (`fmi2GetFMUstate`) captures and `fmi2Reset` re-creates: the
/// lifecycle state, the experiment set-up, time, the terminate flag and the model. Values
/// only, no pointers, so a copy continues bit-identically anywhere.
#[derive(Debug, Clone)]
pub struct Sim<M> {
    /// The interface the master instantiated (`fmi2Type`); kept by `fmi2Reset`.
    pub interface: Interface,
    pub state: State,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    /// The current communication point: where the next `fmi2DoStep` must start (CS); the time
    /// of the last `fmi2SetTime` (ME).
    pub time: f64,
    /// Model Exchange: the time of the last event or completed integrator step, before which
    /// `fmi2SetTime` must not go (the importer's integrator never steps back behind it).
    pub time_floor: f64,
    /// End of the last successful step (`fmi2LastSuccessfulTime`).
    pub last_successful_time: f64,
    /// Set when a step was discarded: the FMU cannot go on (`fmi2Terminated`).
    pub terminated: bool,
    pub model: M,
}

/// `M::default()` with every start value of its variable table applied: the model as
/// `fmi2Instantiate` makes it (the start values live in the table only). Fails (with a
/// message) only if the model does not accept a variable of its own table, a bug the tests
/// catch.
pub fn at_start<M: CoSimModel>() -> Result<M, String> {
    at_start_for(Interface::CoSimulation)
}

/// [`at_start`] for an instance of `interface` ([`CoSimModel::set_interface`] is called on the
/// fresh model before the start values are applied).
pub fn at_start_for<M: CoSimModel>(interface: Interface) -> Result<M, String> {
    let mut model = M::default();
    model.set_interface(interface);
    for v in M::INFO.variables {
        let vr = v.value_reference;
        let ok = match v.ty {
            VarType::Real { start: Some(s), .. } => model.set_real(vr, s),
            VarType::Integer { start: Some(s), .. }
            | VarType::Enumeration { start: Some(s), .. } => model.set_integer(vr, s),
            VarType::Boolean { start: Some(s) } => model.set_boolean(vr, s),
            _ => Some(()),
        };
        if ok.is_none() {
            return Err(format!(
                "internal error: the model does not accept the start value of '{}' (vr {vr}, {:?})",
                v.name,
                v.ty.base_type()
            ));
        }
    }
    Ok(model)
}

impl<M: CoSimModel> Sim<M> {
    /// A freshly instantiated simulation: `M::default()` with every start value of the
    /// variable table applied. Fails (with a message) only if the model does not accept
    /// a variable of its own table, which is a bug the tests catch.
    pub fn new(interface: Interface) -> Result<Sim<M>, String> {
        let model = at_start_for::<M>(interface)?;
        Ok(Sim {
            interface,
            state: State::Instantiated,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            time: 0.0,
            time_floor: 0.0,
            last_successful_time: 0.0,
            terminated: false,
            model,
        })
    }
}

/// One instance: what the master's `fmi2Component` points to.
///
/// `#[repr(C)]` with the tag as the first field, at offset 0: `ffi::instance` reads it through
/// a raw pointer to recognise a handle of this FMU before any reference to the instance is
/// made (the module docs of [`ffi`](crate::ffi)).
#[repr(C)]
#[derive(Debug)]
pub struct Instance<M> {
    /// `instance_tag::<M>()` while the instance lives; cleared when it is freed.
    pub(crate) tag: u64,
    pub logger: Logger,
    /// The decoded resource directory, if the master gave a usable one (unused: these FMUs
    /// ship no resources).
    pub resource_dir: Option<String>,
    /// Set after a panic in the model or the layer: only `fmi2Reset` and
    /// `fmi2FreeInstance` are accepted until then.
    pub poisoned: bool,
    pub sim: Sim<M>,
    /// The FMU states handed out by this instance and not yet freed. The instance owns them;
    /// the master gets their addresses, which are only ever compared with these boxes'
    /// (`exports::own_state`), so a foreign or freed pointer is recognised without being
    /// dereferenced.
    pub(crate) fmu_states: Vec<Box<Sim<M>>>,
}

/// 64-bit FNV-1a hash (offset basis `0xcbf29ce484222325`, prime `0x100000001b3`) of `bytes`.
///
/// The single FNV-1a of the FMUs: the instance tags (`instance_tag`) and the GUID
/// fingerprint and checksum of serialized FMU states (`fmu_state`) use it. A `const fn`, so
/// tags can be computed at compile time.
///
/// ```
/// use fmi2_export::instance::fnv1a;
/// assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
/// assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
/// ```
pub const fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
        i += 1;
    }
    h
}

/// The tag of this model's instances: its GUID's hash, so that another FMU's handle is
/// rejected too.
pub(crate) fn instance_tag<M: CoSimModel>() -> u64 {
    fnv1a(M::INFO.guid.as_bytes()) ^ 0x494e_5354_414e_4345 // "INSTANCE"
}

/// Human name of a base type for messages.
pub(crate) fn base_name(b: BaseType) -> &'static str {
    match b {
        BaseType::Real => "Real",
        BaseType::Integer => "Integer",
        BaseType::Boolean => "Boolean",
        BaseType::String => "String",
    }
}
