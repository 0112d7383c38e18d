//! The FMI 2.0 call-sequence state machines of Co-Simulation (FMI 2.0.4 §4.2.4) and Model
//! Exchange (§3.2.3), as data.
//!
//! [`allowed`] is the one table of which function may be called in which state; every entry
//! point consults it before doing anything else, and [`Func::interface`] says which interface
//! a function belongs to (an ME function on a CS instance, or the reverse, is refused whatever
//! the state). The two machines share Instantiated, InitializationMode, Terminated and
//! Error; StepComplete, StepFailed (CS) and EventMode, ContinuousTimeMode (ME) are reached
//! only by instances of their interface. Transitions are made by the entry points themselves
//! (see `exports.rs`): ExitInitializationMode → StepComplete (CS) or EventMode (ME); DoStep
//! OK → StepComplete, Discard → StepFailed; EnterEventMode → EventMode;
//! EnterContinuousTimeMode → ContinuousTimeMode; Terminate → Terminated; Reset →
//! Instantiated; and every call that returns `fmi2Error`, an illegal call included, → Error.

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
    /// Model Exchange: discrete-time equations active (after ExitInitializationMode and
    /// EnterEventMode).
    EventMode = 8,
    /// Model Exchange: between events, the importer integrates the continuous states.
    ContinuousTimeMode = 9,
}

/// The interface an instance was instantiated for (`fmi2Type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interface {
    /// `fmi2CoSimulation`.
    #[default]
    CoSimulation,
    /// `fmi2ModelExchange`.
    ModelExchange,
}

impl fmt::Display for Interface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        })
    }
}

impl State {
    /// All states, indexed by their discriminant.
    pub const ALL: [State; 10] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::EventMode,
        State::ContinuousTimeMode,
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
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
        };
        f.write_str(s)
    }
}

/// Every FMI 2.0 function: the 25 common ones, the 9 of Co-Simulation (34 exports of a CS
/// FMU) and the 10 of Model Exchange (44 exports of an ME+CS FMU).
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
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl Func {
    /// The 10 Model Exchange functions.
    pub const MODEL_EXCHANGE: [Func; 10] = [
        Func::EnterEventMode,
        Func::NewDiscreteStates,
        Func::EnterContinuousTimeMode,
        Func::CompletedIntegratorStep,
        Func::SetTime,
        Func::SetContinuousStates,
        Func::GetDerivatives,
        Func::GetEventIndicators,
        Func::GetContinuousStates,
        Func::GetNominalsOfContinuousStates,
    ];

    /// The interface `self` belongs to: `None` for the 25 common functions.
    pub const fn interface(self) -> Option<Interface> {
        match self {
            Func::SetRealInputDerivatives
            | Func::GetRealOutputDerivatives
            | Func::DoStep
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => Some(Interface::CoSimulation),
            Func::EnterEventMode
            | Func::NewDiscreteStates
            | Func::EnterContinuousTimeMode
            | Func::CompletedIntegratorStep
            | Func::SetTime
            | Func::SetContinuousStates
            | Func::GetDerivatives
            | Func::GetEventIndicators
            | Func::GetContinuousStates
            | Func::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The 34 functions of a Co-Simulation FMU (common and CS), in the order of the standard's
    /// header.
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
            Func::EnterEventMode => "fmi2EnterEventMode",
            Func::NewDiscreteStates => "fmi2NewDiscreteStates",
            Func::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Func::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Func::SetTime => "fmi2SetTime",
            Func::SetContinuousStates => "fmi2SetContinuousStates",
            Func::GetDerivatives => "fmi2GetDerivatives",
            Func::GetEventIndicators => "fmi2GetEventIndicators",
            Func::GetContinuousStates => "fmi2GetContinuousStates",
            Func::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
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
const EM: u16 = S::EventMode.bit();
const CT: u16 = S::ContinuousTimeMode.bit();
const ANY: u16 = I | INIT | SC | SIP | SF | SCAN | T | E | EM | CT;

/// The set of states in which `f` may be called: FMI 2.0.4 §4.2.4 (the state machine of
/// calling sequences for Co-Simulation) and §3.2.3 (Model Exchange), in one table because the
/// interface-specific states are disjoint ([`Func::interface`] refuses a function of the
/// other interface first). Set* is further restricted per variable by [`settable`].
/// `Instantiate` has no instance and is not looked up here.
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
        Func::Terminate => SC | SF | EM | CT,
        Func::GetReal
        | Func::GetInteger
        | Func::GetBoolean
        | Func::GetString
        | Func::GetDirectionalDerivative => INIT | SC | SF | SCAN | T | E | EM | CT,
        Func::SetReal => I | INIT | SC | EM | CT,
        // §3.2.3: only Reals (continuous inputs) in Continuous-Time Mode.
        Func::SetInteger | Func::SetBoolean | Func::SetString => I | INIT | SC | EM,
        Func::SetRealInputDerivatives => I | INIT | SC,
        Func::GetRealOutputDerivatives => SC | SF | SCAN | T | E,
        Func::DoStep => SC,
        Func::CancelStep => SIP,
        Func::GetStatus
        | Func::GetRealStatus
        | Func::GetIntegerStatus
        | Func::GetBooleanStatus
        | Func::GetStringStatus => SC | SIP | SF | T,
        Func::EnterEventMode => EM | CT,
        Func::NewDiscreteStates | Func::EnterContinuousTimeMode => EM,
        Func::CompletedIntegratorStep | Func::SetContinuousStates => CT,
        Func::SetTime => EM | CT,
        Func::GetEventIndicators | Func::GetContinuousStates => INIT | EM | CT | T | E,
        Func::GetDerivatives => EM | CT | T | E,
        Func::GetNominalsOfContinuousStates => I | EM | CT | T | E,
    }
}

/// True if `f` may be called in state `s`.
pub const fn allowed(f: Func, s: State) -> bool {
    allowed_mask(f) & s.bit() != 0
}

use model_description::{Causality, Initial, Variability, Variable};

/// Whether variable `v` may be set in state `s` (FMI 2.0.4 §4.2.4 and §3.2.3 footnotes): in
/// Instantiated, non-constant variables with initial exact or approx, and inputs; in
/// InitializationMode, non-constant variables with initial exact, and inputs; in
/// StepComplete and EventMode, inputs and tunable parameters; in ContinuousTimeMode,
/// continuous inputs. `Err` carries the reason.
#[inline]
pub const fn settable(v: &Variable, s: State) -> Result<(), &'static str> {
    if matches!(v.causality, Causality::Input) {
        if matches!(s, State::ContinuousTimeMode)
            && !matches!(v.variability, Variability::Continuous)
        {
            return Err("only continuous inputs can be set in continuous-time mode");
        }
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
        (State::StepComplete | State::EventMode, _)
            if parameter && matches!(v.variability, Variability::Tunable) =>
        {
            Ok(())
        }
        (State::StepComplete | State::EventMode | State::ContinuousTimeMode, _)
            if parameter && !matches!(v.variability, Variability::Tunable) =>
        {
            Err("a fixed parameter cannot be set after initialization")
        }
        (State::StepComplete | State::EventMode, _) => {
            Err("only inputs and tunable parameters can be set after initialization")
        }
        (State::ContinuousTimeMode, _) => {
            Err("only continuous inputs can be set in continuous-time mode")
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
