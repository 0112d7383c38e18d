//! What an FMU crate implements: a plain Rust model behind the [`CoSimModel`] trait.
//!
//! The model never sees pointers, `fmi2Status` or the FMI call-sequence state: the export
//! layer has already checked the call sequence, the value reference, the base type, the
//! variable's permission to be set, finiteness and `min`/`max` (all from the model's
//! [`ModelInfo`] table) before any method here is called.

use model_description::ModelInfo;

pub use crate::state::Interface;
pub use crate::variables::VariableAccess;

/// An error a model reports from `exit_initialization` or `do_step`.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The step cannot be completed (e.g. the state became non-finite); the model has kept
    /// its last good state. Reported as `fmi2Discard` with terminated = true.
    Discard(String),
    /// Invalid parameters or another unrecoverable problem. Reported as `fmi2Error`.
    Error(String),
}

/// A Co-Simulation model exported through the FMI 2.0 layer.
///
/// Its variables are declared once with [`declare_variables!`](macro@crate::declare_variables), which implements the
/// get/set dispatch ([`VariableAccess`]) and gives the table [`CoSimModel::INFO`] points to.
/// `Default` gives a model whose every variable is then set to its start value from that
/// table by the export layer (at `fmi2Instantiate` and `fmi2Reset`), so the start values
/// live in one place only. `Clone` makes the FMU state (`fmi2GetFMUstate`); a clone must
/// continue bit-identically.
pub trait CoSimModel: VariableAccess + Clone + Default + 'static {
    /// The variable table, GUID and identifiers of this FMU.
    const INFO: &'static ModelInfo;

    /// Model-specific check of a Real value before it is set (after the generic checks of
    /// finiteness and `min`/`max`), e.g. a strict bound `x > 0` that `min` cannot express.
    /// `Err` says why; the whole Set call is then rejected and nothing is stored. Restoring
    /// an FMU state applies it too.
    fn check_real(&self, _vr: u32, _value: f64) -> Result<(), String> {
        Ok(())
    }

    /// Model-specific check of an Integer/Enumeration value before it is set.
    fn check_integer(&self, _vr: u32, _value: i32) -> Result<(), String> {
        Ok(())
    }

    /// Called by every generated setter before it stores the value of the variable `vr`: a
    /// model drops what it cached from the old values here (and may note which of its inputs
    /// the master set, and when). Restoring an FMU state and applying the start values call
    /// it too.
    #[inline]
    fn on_set(&mut self, _vr: u32) {}

    /// Called on every fresh model (at `fmi2Instantiate`, `fmi2Reset` and when an FMU state is
    /// restored, before any value is applied) with the interface the master instantiated:
    /// a model whose behaviour differs between Co-Simulation and Model Exchange notes it here.
    fn set_interface(&mut self, _interface: Interface) {}

    /// `fmi2EnterInitializationMode`: the experiment's start time is known from here on.
    fn enter_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: validate the parameters as a whole and compute the
    /// initial state at `start_time`.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError>;

    /// `fmi2DoStep`: advance from `t` to `t + h` (h > 0, finite) with the inputs held.
    /// Must not allocate on success. On `Err` the model keeps the state it had at `t`
    /// (including what it noted of the master's calls, and no new messages).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError>;

    /// Whether the model has messages for the master's logger ([`CoSimModel::take_messages`]).
    /// The export layer asks after every successful `fmi2DoStep`; keep it a flag test.
    #[inline]
    fn has_messages(&self) -> bool {
        false
    }

    /// Hands the pending messages to `log`, in order, and forgets them. `log` formats a
    /// message only when it will be shown, so a model keeps its messages as plain data and
    /// writes them with `format_args!` here: nothing is allocated for a message nobody reads.
    /// A [`Severity::Info`] message is logged under `logEvents` (when enabled); a
    /// [`Severity::Warning`] is always logged, with status `fmi2Warning`, and the
    /// `fmi2DoStep` that reported it returns `fmi2Warning` (the step itself succeeded).
    fn take_messages(&mut self, _log: &mut dyn FnMut(Severity, std::fmt::Arguments<'_>)) {}

    /// Appends the model's own state to `w`, for `fmi2SerializeFMUstate`: what is not a
    /// settable variable (integrated states, internal filters, caches that affect results,
    /// flags). The inputs and parameters are written by the export layer from the variable
    /// table ([`crate::fmu_state`]).
    fn write_state(&self, w: &mut StateWriter);

    /// Reads back what [`CoSimModel::write_state`] wrote into `self`, a model whose inputs and
    /// parameters the export layer has already restored, each checked exactly as
    /// `fmi2SetReal`/`fmi2SetInteger` would check it. Numbers the model computes itself must
    /// be checked here (finite, …), and then the parameters as a whole if the state says
    /// the model was initialized.
    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError>;
}

/// What `fmi2NewDiscreteStates` reports (FMI 2.0 §3.2.2, `fmi2EventInfo`), as the model
/// says it. `Default`: nothing needed, no next time event.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventUpdate {
    /// Another `fmi2NewDiscreteStates` at this time instant is needed (an event iteration).
    pub new_discrete_states_needed: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
    /// The continuous states were changed by the event (re-read them).
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if any (s); must be later than the current time.
    pub next_event_time: Option<f64>,
}

/// A model that also implements FMI 2.0 Model Exchange (the cdylib then calls
/// [`export_model_exchange_and_cosim!`](crate::export_model_exchange_and_cosim) and its table
/// says `model_exchange: true`).
///
/// The continuous states are the variables the table's derivative rows name
/// ([`ModelInfo::states`]), `N` of them ([`ModelInfo::number_of_states`]); the layer checks
/// every count, NULL pointer, finiteness and the call sequence before a method here is
/// called, and that the model keeps its results finite after. The time is the layer's: it
/// passes it to each method. There are no event indicators (time events only).
pub trait ModelExchange: CoSimModel {
    /// `fmi2GetContinuousStates`: the states, `x.len() == N` (in Initialization Mode the ones
    /// the start values describe).
    fn continuous_states(&self, x: &mut [f64]);

    /// `fmi2SetContinuousStates` (Continuous-Time Mode only): `x.len() == N`, every value
    /// finite.
    fn set_continuous_states(&mut self, x: &[f64]);

    /// `fmi2GetDerivatives`: `dx.len() == N`, the derivatives at time `t` for the current
    /// states and inputs. Must not allocate. A non-finite value is answered with `fmi2Error`
    /// by the layer.
    fn derivatives(&mut self, t: f64, dx: &mut [f64]);

    /// `fmi2GetNominalsOfContinuousStates`: the states' magnitudes for the importer's
    /// absolute tolerance; 1 by default.
    fn nominals(&self, nominal: &mut [f64]) {
        nominal.fill(1.0);
    }

    /// `fmi2SetTime` (Event and Continuous-Time Mode): `t` is finite and not before the
    /// last event or completed integrator step (the layer checks). On `Err` the call is
    /// refused (`fmi2Error`) and the model keeps its time.
    fn set_time(&mut self, _t: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2EnterEventMode` at time `t` (and `fmi2ExitInitializationMode` enters Event Mode
    /// at the start time without calling this).
    fn enter_event_mode(&mut self, _t: f64) {}

    /// `fmi2NewDiscreteStates` at time `t`: one step of the event iteration. On `Err` the
    /// model keeps what it had.
    fn new_discrete_states(&mut self, t: f64) -> Result<EventUpdate, ModelError>;

    /// `fmi2EnterContinuousTimeMode` at time `t`: the event iteration has converged.
    fn enter_continuous_time_mode(&mut self, _t: f64) -> Result<(), ModelError> {
        Ok(())
    }
}

/// How a model's message ([`CoSimModel::take_messages`]) reaches the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// What the model detected or decided: `fmi2OK`, category `logEvents`, shown when the
    /// master enables it.
    Info,
    /// Something the user should know because a result may not be what they expect:
    /// `fmi2Warning`, category `logStatusWarning`, always logged.
    Warning,
}

/// A serialized FMU state is malformed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateFormatError(pub String);

impl std::fmt::Display for StateFormatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Little-endian byte writer for FMU-state payloads.
#[derive(Debug, Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    /// Appends an `f64` as its little-endian IEEE-754 bits (exact round trip, NaN payloads
    /// included).
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    /// Appends an `i32`.
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Appends a `u64`.
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Appends a `bool` as one byte (0 or 1).
    pub fn bool(&mut self, v: bool) {
        self.bytes.push(u8::from(v));
    }
    /// Appends one byte.
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    /// The bytes written so far.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

/// Bounds-checked little-endian reader over an FMU-state payload.
#[derive(Debug)]
pub struct StateReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    /// A reader over `bytes`.
    pub fn new(bytes: &'a [u8]) -> StateReader<'a> {
        StateReader { bytes, pos: 0 }
    }

    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], StateFormatError> {
        let end = self.pos.checked_add(N).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(StateFormatError(format!(
                "truncated: {what} needs {N} bytes at offset {} of {}",
                self.pos,
                self.bytes.len()
            )));
        };
        let mut a = [0u8; N];
        a.copy_from_slice(&self.bytes[self.pos..end]);
        self.pos = end;
        Ok(a)
    }

    /// Reads an `f64`; `what` names it in the error message.
    pub fn f64(&mut self, what: &str) -> Result<f64, StateFormatError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.take(what)?)))
    }
    /// Reads an `f64` that must be finite.
    pub fn finite_f64(&mut self, what: &str) -> Result<f64, StateFormatError> {
        let v = self.f64(what)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(StateFormatError(format!("{what} = {v} is not finite")))
        }
    }
    /// Reads an `i32`.
    pub fn i32(&mut self, what: &str) -> Result<i32, StateFormatError> {
        Ok(i32::from_le_bytes(self.take(what)?))
    }
    /// Reads a `u64`.
    pub fn u64(&mut self, what: &str) -> Result<u64, StateFormatError> {
        Ok(u64::from_le_bytes(self.take(what)?))
    }
    /// Reads one byte.
    pub fn u8(&mut self, what: &str) -> Result<u8, StateFormatError> {
        Ok(self.take::<1>(what)?[0])
    }
    /// Reads a `bool` (the byte must be 0 or 1).
    pub fn bool(&mut self, what: &str) -> Result<bool, StateFormatError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(StateFormatError(format!("{what}: {b} is not a boolean"))),
        }
    }
    /// Fails unless every byte was consumed.
    pub fn finish(&self) -> Result<(), StateFormatError> {
        if self.pos == self.bytes.len() {
            Ok(())
        } else {
            Err(StateFormatError(format!(
                "{} unexpected trailing bytes",
                self.bytes.len() - self.pos
            )))
        }
    }
}
