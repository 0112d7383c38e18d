//! Serialized FMU states (`fmi2SerializeFMUstate` / `fmi2DeSerializeFMUstate`).
//!
//! Layout, all integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic [`MAGIC`], `b"FMI2STAT"` ("FMI 2 state"; the same for every FMU of this layer) |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 8 | FNV-1a hash of the FMU's GUID (a state of another FMU is rejected) |
//! | 8 | payload length n |
//! | n | payload: interface (`fmi2Type`), lifecycle state, experiment, time, time of the last event (ME), flags; every settable variable (inputs and parameters, in table order: Real as 8 bytes, Integer 4, Boolean 1); then the model's own state |
//! | 8 | FNV-1a hash of the payload (detects corruption) |
//!
//! Every `f64` is stored as its IEEE-754 bits, so a restored state continues bit-identically
//! in this process or another.
//!
//! The inputs and parameters are written and read here, from the variable table, not by the
//! model: restoring one goes through exactly the checks of `fmi2SetReal`/`fmi2SetInteger`
//! (finite, `min`/`max`, declared enumeration items, the model's own rule), so a
//! well-formed state (valid header and checksum) can never carry a value Set refuses. The
//! model then reads its own state ([`CoSimModel::read_state`]) and checks it as a whole.

use model_description::{BaseType, Variable};

use crate::exports::{check_integer_value, check_real_value, rejection, time_tolerance};
use crate::instance::{Sim, fnv1a};
use crate::model::{CoSimModel, StateFormatError, StateReader, StateWriter};
use crate::state::{Interface, State, settable_states};

/// The magic at the start of every serialized state: `FMI2STAT`, "FMI 2 state", written by
/// every FMU exported with this crate (the GUID hash that follows tells the FMUs apart).
pub const MAGIC: [u8; 8] = *b"FMI2STAT";
/// Bumped whenever the layout changes; other versions are rejected (2: the inputs and
/// parameters are serialized by the export layer from the variable table).
pub const FORMAT_VERSION: u32 = 3;
const HEADER_LEN: usize = 8 + 4 + 8 + 8;
const TRAILER_LEN: usize = 8;

/// The complete serialized bytes of `sim`.
pub fn serialize<M: CoSimModel>(sim: &Sim<M>) -> Vec<u8> {
    let mut w = StateWriter::default();
    w.u8(match sim.interface {
        Interface::CoSimulation => 1,
        Interface::ModelExchange => 0,
    });
    w.u8(sim.state as u8);
    w.f64(sim.start_time);
    w.bool(sim.stop_time.is_some());
    w.f64(sim.stop_time.unwrap_or(0.0));
    w.bool(sim.tolerance.is_some());
    w.f64(sim.tolerance.unwrap_or(0.0));
    w.f64(sim.time);
    w.f64(sim.time_floor);
    w.f64(sim.last_successful_time);
    w.bool(sim.terminated);
    write_variables(&sim.model, &mut w);
    sim.model.write_state(&mut w);
    frame::<M>(&w.into_bytes())
}

/// The variables of `M` the payload carries: every one `fmi2Set*` can write in some state
/// (inputs and non-calculated parameters), in table order.
pub fn stored_variables<M: CoSimModel>() -> impl Iterator<Item = &'static Variable> {
    M::INFO.variables.iter().filter(|v| settable_states(v) != 0)
}

/// The offset, in the payload, of the value of the stored variable `name` of `M` (for tests
/// that build a tampered state).
pub fn variable_offset<M: CoSimModel>(name: &str) -> Option<usize> {
    let mut at = SIM_LEN;
    for v in stored_variables::<M>() {
        if v.name == name {
            return Some(at);
        }
        at += value_len(v);
    }
    None
}

/// The offset, in the payload, of the model's own part (what [`CoSimModel::write_state`]
/// writes): after every stored variable (for tests that build a tampered state).
pub fn model_part_offset<M: CoSimModel>() -> usize {
    SIM_LEN + stored_variables::<M>().map(value_len).sum::<usize>()
}

/// Bytes of the payload before the variables: lifecycle state 1, start time 8, stop time
/// defined 1 + value 8, tolerance defined 1 + value 8, time 8, last successful time 8,
/// terminated 1.
pub const SIM_LEN: usize = 1 + 1 + 8 + 1 + 8 + 1 + 8 + 8 + 8 + 8 + 1;

fn value_len(v: &Variable) -> usize {
    match v.ty.base_type() {
        BaseType::Real => 8,
        BaseType::Integer => 4,
        BaseType::Boolean => 1,
        BaseType::String => 0,
    }
}

/// Writes every stored variable of `model` (read through its getters, on a clone: a getter
/// may update a cache).
fn write_variables<M: CoSimModel>(model: &M, w: &mut StateWriter) {
    let mut m = model.clone();
    for v in stored_variables::<M>() {
        let vr = v.value_reference;
        match v.ty.base_type() {
            // A getter that misses its own variable is a bug that the conformance tests catch;
            // NaN (or an out-of-range integer) then makes the restore fail loudly.
            BaseType::Real => w.f64(m.get_real(vr).unwrap_or(f64::NAN)),
            BaseType::Integer => w.i32(m.get_integer(vr).unwrap_or(i32::MIN)),
            BaseType::Boolean => w.bool(m.get_boolean(vr).unwrap_or(false)),
            BaseType::String => {}
        }
    }
}

/// Restores every stored variable into `model`, each value checked as `fmi2Set*` checks it.
fn read_variables<M: CoSimModel>(
    model: &mut M,
    r: &mut StateReader<'_>,
) -> Result<(), StateFormatError> {
    for v in stored_variables::<M>() {
        let vr = v.value_reference;
        let rejected =
            |x: &dyn std::fmt::Debug, why: String| StateFormatError(rejection(v, x, &why));
        let stored = match v.ty.base_type() {
            BaseType::Real => {
                let x = r.f64(v.name)?;
                check_real_value(model, v, x).map_err(|why| rejected(&x, why))?;
                model.set_real(vr, x)
            }
            BaseType::Integer => {
                let x = r.i32(v.name)?;
                check_integer_value(model, v, x).map_err(|why| rejected(&x, why))?;
                model.set_integer(vr, x)
            }
            BaseType::Boolean => {
                let x = r.bool(v.name)?;
                model.set_boolean(vr, x)
            }
            BaseType::String => Some(()),
        };
        if stored.is_none() {
            return Err(StateFormatError(format!(
                "internal error: the model does not implement '{}' (vr {vr})",
                v.name
            )));
        }
    }
    Ok(())
}

/// The serialized bytes of a state of `M` with this payload: header (magic, version, GUID
/// hash, length), `payload`, checksum. [`serialize`] frames with it; tests use it to build a
/// well-formed state around a changed payload.
pub fn frame<M: CoSimModel>(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len() + TRAILER_LEN);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&fnv1a(M::INFO.guid.as_bytes()).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    out.extend_from_slice(&fnv1a(payload).to_le_bytes());
    out
}

/// Parses and validates bytes made by [`serialize`] for the same FMU.
pub fn deserialize<M: CoSimModel>(bytes: &[u8]) -> Result<Sim<M>, StateFormatError> {
    let err = |m: String| Err(StateFormatError(m));
    if bytes.len() < HEADER_LEN + TRAILER_LEN {
        return err(format!(
            "{} bytes is too short for a serialized FMU state (at least {})",
            bytes.len(),
            HEADER_LEN + TRAILER_LEN
        ));
    }
    let mut h = StateReader::new(&bytes[..HEADER_LEN]);
    let magic = h.u64("magic")?.to_le_bytes();
    if magic != MAGIC {
        return err("not a serialized FMU state of this FMU (wrong magic)".into());
    }
    let version = h.i32("format version")? as u32;
    if version != FORMAT_VERSION {
        return err(format!(
            "serialized FMU state format version {version} is not supported (expected {FORMAT_VERSION})"
        ));
    }
    if h.u64("GUID hash")? != fnv1a(M::INFO.guid.as_bytes()) {
        return err(format!(
            "the serialized FMU state belongs to another FMU (not {} {})",
            M::INFO.model_identifier,
            M::INFO.guid
        ));
    }
    let n = h.u64("payload length")?;
    let expected_total = (HEADER_LEN + TRAILER_LEN) as u64 + n;
    if n > bytes.len() as u64 || expected_total != bytes.len() as u64 {
        return err(format!(
            "size is {} bytes but the header announces {expected_total}",
            bytes.len()
        ));
    }
    let payload = &bytes[HEADER_LEN..HEADER_LEN + n as usize];
    let checksum = u64::from_le_bytes(
        bytes[HEADER_LEN + n as usize..]
            .try_into()
            .map_err(|_| StateFormatError("truncated checksum".into()))?,
    );
    if checksum != fnv1a(payload) {
        return err("checksum mismatch: the serialized FMU state is corrupted".into());
    }

    let mut r = StateReader::new(payload);
    // The fmi2Type of the instance (fmi2ModelExchange = 0, fmi2CoSimulation = 1).
    let interface = match r.u8("interface")? {
        1 => Interface::CoSimulation,
        0 if M::INFO.model_exchange => Interface::ModelExchange,
        b => {
            return err(format!(
                "invalid interface {b} for {}",
                M::INFO.model_identifier
            ));
        }
    };
    let state_byte = r.u8("lifecycle state")?;
    // Each interface's own states only (and never the asynchronous CS states).
    let state = State::from_u8(state_byte)
        .filter(|s| match s {
            State::StepInProgress | State::StepCanceled => false,
            State::StepComplete | State::StepFailed => interface == Interface::CoSimulation,
            State::EventMode | State::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        })
        .ok_or_else(|| {
            StateFormatError(format!(
                "invalid lifecycle state {state_byte} for a {interface} instance"
            ))
        })?;
    let start_time = r.finite_f64("start time")?;
    let has_stop = r.bool("stop time defined")?;
    let stop = r.finite_f64("stop time")?;
    let has_tol = r.bool("tolerance defined")?;
    let tol = r.finite_f64("tolerance")?;
    let time = r.finite_f64("time")?;
    let time_floor = r.finite_f64("time floor")?;
    if time_floor > time + time_tolerance(time_floor) {
        return err(format!(
            "the time of the last event {time_floor} is after the time {time}"
        ));
    }
    let last_successful_time = r.finite_f64("last successful time")?;
    let terminated = r.bool("terminated")?;
    let mut model = M::default();
    model.set_interface(interface);
    read_variables(&mut model, &mut r)?;
    model.read_state(&mut r)?;
    r.finish()?;
    Ok(Sim {
        interface,
        state,
        start_time,
        stop_time: has_stop.then_some(stop),
        tolerance: has_tol.then_some(tol),
        time,
        time_floor,
        last_successful_time,
        terminated,
        model,
    })
}
