//! The FMI 2.0 Co-Simulation call-sequence state machine (FMI 2.0.4 §4.2.4), as data.
//!
//! [`allowed`] is the one table of which function may be called in which state; every entry
//! point consults it before doing anything else. Transitions are made by the entry points
//! themselves (see `exports.rs`): ExitInitializationMode → StepComplete; DoStep OK →
//! StepComplete, Discard → StepFailed; Terminate → Terminated; Reset → Instantiated; and every
//! call that returns `fmi2Error`, an illegal call included, → Error.

use std::fmt;

/// The states of an FMU instance. `StepInProgress` and `StepCanceled` exist in the standard
/// but are unreachable here: these FMUs never run a step asynchronously.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    StepInProgress = 3,
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    Error = 7,
}

impl State {
    /// All states, indexed by their discriminant.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
    ];

    /// The state with discriminant `b` (for FMU-state deserialization).
    pub fn from_u8(b: u8) -> Option<State> {
        State::ALL.get(usize::from(b)).copied()
    }

    pub(crate) const fn bit(self) -> u16 {
        1 << self as u8
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::StepInProgress => "StepInProgress",
            State::StepFailed => "StepFailed",
            State::StepCanceled => "StepCanceled",
            State::Terminated => "Terminated",
            State::Error => "Error",
        };
        f.write_str(s)
    }
}

/// Every FMI 2.0 common and Co-Simulation function (the 34 exports).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Func {
    /// All 34 functions.
    pub const ALL: [Func; 34] = [
        Func::GetTypesPlatform,
        Func::GetVersion,
        Func::SetDebugLogging,
        Func::Instantiate,
        Func::FreeInstance,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFMUstate,
        Func::SetFMUstate,
        Func::FreeFMUstate,
        Func::SerializedFMUstateSize,
        Func::SerializeFMUstate,
        Func::DeSerializeFMUstate,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
    ];

    /// The C name of the function, e.g. `"fmi2DoStep"`.
    pub const fn name(self) -> &'static str {
        match self {
            Func::GetTypesPlatform => "fmi2GetTypesPlatform",
            Func::GetVersion => "fmi2GetVersion",
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::Instantiate => "fmi2Instantiate",
            Func::FreeInstance => "fmi2FreeInstance",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFMUstate => "fmi2GetFMUstate",
            Func::SetFMUstate => "fmi2SetFMUstate",
            Func::FreeFMUstate => "fmi2FreeFMUstate",
            Func::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFMUstate => "fmi2SerializeFMUstate",
            Func::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
        }
    }
}

use State as S;

const I: u16 = S::Instantiated.bit();
const INIT: u16 = S::InitializationMode.bit();
const SC: u16 = S::StepComplete.bit();
const SIP: u16 = S::StepInProgress.bit();
const SF: u16 = S::StepFailed.bit();
const SCAN: u16 = S::StepCanceled.bit();
const T: u16 = S::Terminated.bit();
const E: u16 = S::Error.bit();
const ANY: u16 = I | INIT | SC | SIP | SF | SCAN | T | E;

/// The set of states in which `f` may be called, FMI 2.0.4 §4.2.4 (its state machine of
/// calling sequences for Co-Simulation). Set* is further restricted per variable by
/// [`settable`]. `Instantiate` has no instance and is not looked up here.
pub const fn allowed_mask(f: Func) -> u16 {
    match f {
        Func::GetTypesPlatform | Func::GetVersion | Func::SetDebugLogging => ANY,
        Func::Instantiate => 0,
        Func::FreeInstance
        | Func::Reset
        | Func::GetFMUstate
        | Func::SetFMUstate
        | Func::FreeFMUstate
        | Func::SerializedFMUstateSize
        | Func::SerializeFMUstate
        | Func::DeSerializeFMUstate => ANY & !SIP,
        Func::SetupExperiment | Func::EnterInitializationMode => I,
        Func::ExitInitializationMode => INIT,
        Func::Terminate => SC | SF,
        Func::GetReal
        | Func::GetInteger
        | Func::GetBoolean
        | Func::GetString
        | Func::GetDirectionalDerivative => INIT | SC | SF | SCAN | T | E,
        Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => I | INIT | SC,
        Func::SetRealInputDerivatives => I | INIT | SC,
        Func::GetRealOutputDerivatives => SC | SF | SCAN | T | E,
        Func::DoStep => SC,
        Func::CancelStep => SIP,
        Func::GetStatus
        | Func::GetRealStatus
        | Func::GetIntegerStatus
        | Func::GetBooleanStatus
        | Func::GetStringStatus => SC | SIP | SF | T,
    }
}

/// True if `f` may be called in state `s`.
pub const fn allowed(f: Func, s: State) -> bool {
    allowed_mask(f) & s.bit() != 0
}

use model_description::{Causality, Initial, Variability, Variable};

/// Whether variable `v` may be set in state `s` (FMI 2.0.4 §4.2.4 footnotes): in
/// Instantiated, non-constant variables with initial exact or approx, and inputs; in
/// InitializationMode, non-constant variables with initial exact, and inputs; in
/// StepComplete, inputs and tunable parameters. `Err` carries the reason.
#[inline]
pub const fn settable(v: &Variable, s: State) -> Result<(), &'static str> {
    if matches!(v.causality, Causality::Input) {
        return Ok(());
    }
    match v.causality {
        Causality::Independent => return Err("the independent variable cannot be set"),
        Causality::Output if matches!(v.initial, Some(Initial::Calculated) | None) => {
            return Err("an output cannot be set");
        }
        Causality::CalculatedParameter => return Err("a calculated parameter cannot be set"),
        _ => {}
    }
    if matches!(v.variability, Variability::Constant) {
        return Err("a constant cannot be set");
    }
    let parameter = matches!(v.causality, Causality::Parameter);
    match (s, v.initial) {
        (State::Instantiated, Some(Initial::Exact | Initial::Approx)) => Ok(()),
        (State::Instantiated, _) => Err("a calculated variable cannot be set"),
        (State::InitializationMode, Some(Initial::Exact)) => Ok(()),
        (State::InitializationMode, _) => {
            Err("only variables with initial=\"exact\" can be set in initialization mode")
        }
        (State::StepComplete, _) if parameter && matches!(v.variability, Variability::Tunable) => {
            Ok(())
        }
        (State::StepComplete, _) if parameter => {
            Err("a fixed parameter cannot be set after initialization")
        }
        (State::StepComplete, _) => {
            Err("only inputs and tunable parameters can be set after initialization")
        }
        _ => Err("variables cannot be set in this state"),
    }
}

/// The states in which `v` may be set, as a mask of `State::bit`s (`settable` for each).
pub const fn settable_states(v: &Variable) -> u16 {
    let mut mask = 0;
    let mut i = 0;
    while i < State::ALL.len() {
        if settable(v, State::ALL[i]).is_ok() {
            mask |= State::ALL[i].bit();
        }
        i += 1;
    }
    mask
}
