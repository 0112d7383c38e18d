//! Serialized FMU states (`fmi2SerializeFMUstate` / `fmi2DeSerializeFMUstate`).
//!
//! Layout, all integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `b"FMI2SCRA"` |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 8 | FNV-1a hash of the FMU's GUID (a state of another FMU is rejected) |
//! | 8 | payload length n |
//! | n | payload: lifecycle state, experiment, time, flags, then the model's own state |
//! | 8 | FNV-1a hash of the payload (detects corruption) |
//!
//! Every `f64` is stored as its IEEE-754 bits, so a restored state continues bit-identically
//! in this process or another.

use crate::instance::{Sim, fnv1a};
use crate::model::{CoSimModel, StateFormatError, StateReader, StateWriter};
use crate::state::State;

/// The magic at the start of every serialized state.
pub const MAGIC: [u8; 8] = *b"FMI2SCRA";
/// Bumped whenever the layout changes; other versions are rejected.
pub const FORMAT_VERSION: u32 = 1;
const HEADER_LEN: usize = 8 + 4 + 8 + 8;
const TRAILER_LEN: usize = 8;

/// The complete serialized bytes of `sim`.
pub fn serialize<M: CoSimModel>(sim: &Sim<M>) -> Vec<u8> {
    let mut w = StateWriter::default();
    w.u8(sim.state as u8);
    w.f64(sim.start_time);
    w.bool(sim.stop_time.is_some());
    w.f64(sim.stop_time.unwrap_or(0.0));
    w.bool(sim.tolerance.is_some());
    w.f64(sim.tolerance.unwrap_or(0.0));
    w.f64(sim.time);
    w.f64(sim.last_successful_time);
    w.bool(sim.terminated);
    sim.model.write_state(&mut w);
    frame::<M>(&w.into_bytes())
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

/// Checks a model just read by [`CoSimModel::read_state`] as `fmi2SetReal`/`fmi2SetInteger`
/// would check each of its inputs and parameters: the same functions
/// ([`crate::exports::check_settable_values`]). Every `read_state` calls it before its
/// whole-model checks, so a well-formed state (valid header and checksum) carrying a value
/// that Set refuses, e.g. `m1 = -1`, is refused too, with a message naming the variable and
/// the rule.
pub fn check_restored<M: CoSimModel>(model: &mut M) -> Result<(), StateFormatError> {
    crate::exports::check_settable_values(model).map_err(StateFormatError)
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
    let state_byte = r.u8("lifecycle state")?;
    let state = State::from_u8(state_byte)
        .filter(|s| !matches!(s, State::StepInProgress | State::StepCanceled))
        .ok_or_else(|| StateFormatError(format!("invalid lifecycle state {state_byte}")))?;
    let start_time = r.finite_f64("start time")?;
    let has_stop = r.bool("stop time defined")?;
    let stop = r.finite_f64("stop time")?;
    let has_tol = r.bool("tolerance defined")?;
    let tol = r.finite_f64("tolerance")?;
    let time = r.finite_f64("time")?;
    let last_successful_time = r.finite_f64("last successful time")?;
    let terminated = r.bool("terminated")?;
    let model = M::read_state(&mut r)?;
    r.finish()?;
    Ok(Sim {
        state,
        start_time,
        stop_time: has_stop.then_some(stop),
        tolerance: has_tol.then_some(tol),
        time,
        last_successful_time,
        terminated,
        model,
    })
}
