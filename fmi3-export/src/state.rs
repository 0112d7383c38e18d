//! The FMI 3.0 call-sequence state machines of Co-Simulation (FMI 3.0.2 §4.2, without Event
//! Mode: `hasEventMode="false"`) and Model Exchange (§3.2), as data: which function may be
//! called in which state ([`allowed`]) and which interface a function belongs to
//! ([`Func::interface`]).
//!
//! The states are the model layer's [`State`], shared with FMI 2.0 so that one FMU-state
//! format serves both versions: FMI 3.0's *Step Mode* is `StepComplete`, a step that returned
//! `fmi3Discard` leaves the instance in `StepFailed` (only Get, `fmi3Terminate`, `fmi3Reset`,
//! the FMU-state functions and `fmi3FreeInstance` go on), and Configuration, Reconfiguration,
//! Intermediate Update and Clock Activation Mode are never entered (no structural parameters,
//! no intermediate update, no clocks). Transitions are made by the bodies in `exports.rs`:
//! `fmi3EnterInitializationMode` → InitializationMode; `fmi3ExitInitializationMode` → Step
//! Mode (CS) or Event Mode (ME); `fmi3EnterContinuousTimeMode` → ContinuousTimeMode;
//! `fmi3EnterEventMode` → EventMode; `fmi3Terminate` → Terminated; `fmi3Reset` →
//! Instantiated; any call that returns `fmi3Error`, an illegal call included, → Error.

pub use fmi2_export::state::{Interface, State};

use State as S;

const I: u16 = 1 << S::Instantiated as u8;
const INIT: u16 = 1 << S::InitializationMode as u8;
/// Step Mode.
const SM: u16 = 1 << S::StepComplete as u8;
const SF: u16 = 1 << S::StepFailed as u8;
const T: u16 = 1 << S::Terminated as u8;
const E: u16 = 1 << S::Error as u8;
const EM: u16 = 1 << S::EventMode as u8;
const CT: u16 = 1 << S::ContinuousTimeMode as u8;
const ANY: u16 = I | INIT | SM | SF | T | E | EM | CT;
/// Where the getters may be called (§2.3.4 and the state tables of §3.2, §4.2).
const GET: u16 = INIT | SM | SF | T | E | EM | CT;
/// Where a non-Float64 setter may be called (Continuous-Time Mode accepts only continuous
/// Float64 inputs).
const SET: u16 = I | INIT | SM | EM;

/// The one table of the FMI 3.0 functions: enum variant, C name, interface (`common`, `me`,
/// `cs`) and the states it may be called in.
macro_rules! functions {
    ($($variant:ident $c_name:literal $interface:ident $mask:expr;)*) => {
        /// Every FMI 3.0 function this front end exports: all 75 of `fmi3Functions.h` (an
        /// importer such as FMPy resolves every one, `fmi3ActivateModelPartition` of
        /// Scheduled Execution included, whatever interface it uses).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Func {
            $(
                #[doc = concat!("`", $c_name, "`.")]
                $variant,
            )*
        }

        impl Func {
            /// Every function, in the order of the table.
            pub const ALL: &'static [Func] = &[$(Func::$variant),*];

            /// The C name.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Func::$variant => $c_name,)*
                }
            }

            /// The interface the function belongs to (`None`: a common function).
            pub const fn interface(self) -> Option<Interface> {
                match self {
                    $(Func::$variant => functions!(@interface $interface),)*
                }
            }

            /// The bit mask of the states the function may be called in.
            pub const fn allowed_mask(self) -> u16 {
                match self {
                    $(Func::$variant => $mask,)*
                }
            }
        }
    };
    (@interface common) => { None };
    (@interface me) => { Some(Interface::ModelExchange) };
    (@interface cs) => { Some(Interface::CoSimulation) };
}

functions! {
    GetVersion "fmi3GetVersion" common ANY;
    SetDebugLogging "fmi3SetDebugLogging" common ANY;
    InstantiateModelExchange "fmi3InstantiateModelExchange" common 0;
    InstantiateCoSimulation "fmi3InstantiateCoSimulation" common 0;
    InstantiateScheduledExecution "fmi3InstantiateScheduledExecution" common 0;
    FreeInstance "fmi3FreeInstance" common ANY;
    EnterInitializationMode "fmi3EnterInitializationMode" common I;
    ExitInitializationMode "fmi3ExitInitializationMode" common INIT;
    EnterEventMode "fmi3EnterEventMode" common SM | CT;
    Terminate "fmi3Terminate" common SM | SF | EM | CT;
    Reset "fmi3Reset" common ANY;
    GetFloat32 "fmi3GetFloat32" common GET;
    GetFloat64 "fmi3GetFloat64" common GET;
    GetInt8 "fmi3GetInt8" common GET;
    GetUInt8 "fmi3GetUInt8" common GET;
    GetInt16 "fmi3GetInt16" common GET;
    GetUInt16 "fmi3GetUInt16" common GET;
    GetInt32 "fmi3GetInt32" common GET;
    GetUInt32 "fmi3GetUInt32" common GET;
    GetInt64 "fmi3GetInt64" common GET;
    GetUInt64 "fmi3GetUInt64" common GET;
    GetBoolean "fmi3GetBoolean" common GET;
    GetString "fmi3GetString" common GET;
    GetBinary "fmi3GetBinary" common GET;
    GetClock "fmi3GetClock" common GET;
    SetFloat32 "fmi3SetFloat32" common SET | CT;
    SetFloat64 "fmi3SetFloat64" common SET | CT;
    SetInt8 "fmi3SetInt8" common SET;
    SetUInt8 "fmi3SetUInt8" common SET;
    SetInt16 "fmi3SetInt16" common SET;
    SetUInt16 "fmi3SetUInt16" common SET;
    SetInt32 "fmi3SetInt32" common SET;
    SetUInt32 "fmi3SetUInt32" common SET;
    SetInt64 "fmi3SetInt64" common SET;
    SetUInt64 "fmi3SetUInt64" common SET;
    SetBoolean "fmi3SetBoolean" common SET;
    SetString "fmi3SetString" common SET;
    SetBinary "fmi3SetBinary" common SET;
    SetClock "fmi3SetClock" common SET;
    GetNumberOfVariableDependencies "fmi3GetNumberOfVariableDependencies" common ANY;
    GetVariableDependencies "fmi3GetVariableDependencies" common ANY;
    GetFMUState "fmi3GetFMUState" common ANY;
    SetFMUState "fmi3SetFMUState" common ANY;
    FreeFMUState "fmi3FreeFMUState" common ANY;
    SerializedFMUStateSize "fmi3SerializedFMUStateSize" common ANY;
    SerializeFMUState "fmi3SerializeFMUState" common ANY;
    DeserializeFMUState "fmi3DeserializeFMUState" common ANY;
    GetDirectionalDerivative "fmi3GetDirectionalDerivative" common GET;
    GetAdjointDerivative "fmi3GetAdjointDerivative" common GET;
    EnterConfigurationMode "fmi3EnterConfigurationMode" common I | SM | EM;
    ExitConfigurationMode "fmi3ExitConfigurationMode" common ANY;
    GetIntervalDecimal "fmi3GetIntervalDecimal" common ANY;
    GetIntervalFraction "fmi3GetIntervalFraction" common ANY;
    GetShiftDecimal "fmi3GetShiftDecimal" common ANY;
    GetShiftFraction "fmi3GetShiftFraction" common ANY;
    SetIntervalDecimal "fmi3SetIntervalDecimal" common ANY;
    SetIntervalFraction "fmi3SetIntervalFraction" common ANY;
    SetShiftDecimal "fmi3SetShiftDecimal" common ANY;
    SetShiftFraction "fmi3SetShiftFraction" common ANY;
    EvaluateDiscreteStates "fmi3EvaluateDiscreteStates" common EM;
    UpdateDiscreteStates "fmi3UpdateDiscreteStates" common EM;
    EnterContinuousTimeMode "fmi3EnterContinuousTimeMode" me EM;
    CompletedIntegratorStep "fmi3CompletedIntegratorStep" me CT;
    SetTime "fmi3SetTime" me EM | CT;
    SetContinuousStates "fmi3SetContinuousStates" me CT;
    GetContinuousStateDerivatives "fmi3GetContinuousStateDerivatives" me INIT | EM | CT | T | E;
    GetEventIndicators "fmi3GetEventIndicators" me INIT | EM | CT | T | E;
    GetContinuousStates "fmi3GetContinuousStates" me INIT | EM | CT | T | E;
    GetNominalsOfContinuousStates "fmi3GetNominalsOfContinuousStates" me I | INIT | EM | CT | T | E;
    GetNumberOfEventIndicators "fmi3GetNumberOfEventIndicators" me I | INIT | EM | CT | T | E;
    GetNumberOfContinuousStates "fmi3GetNumberOfContinuousStates" me I | INIT | EM | CT | T | E;
    EnterStepMode "fmi3EnterStepMode" cs EM;
    GetOutputDerivatives "fmi3GetOutputDerivatives" cs SM | SF | T | E;
    DoStep "fmi3DoStep" cs SM;
    ActivateModelPartition "fmi3ActivateModelPartition" common ANY;
}

/// The number of functions an FMU with Model Exchange and Co-Simulation exports: all 75 of
/// FMI 3.0 (61 common, 10 of Model Exchange, 3 of Co-Simulation, 1 of Scheduled Execution,
/// which no instance of these FMUs can use: `fmi3ActivateModelPartition` answers `fmi3Error`).
pub const ME_AND_CS_EXPORTS: usize = 75;
/// The number of functions a Co-Simulation-only FMU exports (no Model Exchange functions).
pub const CS_EXPORTS: usize = 65;

const _: () = assert!(Func::ALL.len() == ME_AND_CS_EXPORTS);

/// Whether `f` may be called in `s`.
pub const fn allowed(f: Func, s: State) -> bool {
    f.allowed_mask() & (1 << s as u8) != 0
}

/// The FMI 3.0 name of a state, for messages.
pub fn state_name(s: State) -> &'static str {
    match s {
        S::Instantiated => "Instantiated",
        S::InitializationMode => "Initialization Mode",
        S::StepComplete => "Step Mode",
        S::StepFailed => "Step Mode after a discarded step",
        S::Terminated => "Terminated",
        S::Error => "Error",
        S::EventMode => "Event Mode",
        S::ContinuousTimeMode => "Continuous-Time Mode",
        S::StepInProgress | S::StepCanceled => "(unused)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_per_interface() {
        let n = |i: Option<Interface>| Func::ALL.iter().filter(|f| f.interface() == i).count();
        assert_eq!(n(None), 62, "61 common + fmi3ActivateModelPartition");
        assert_eq!(n(Some(Interface::ModelExchange)), 10);
        assert_eq!(n(Some(Interface::CoSimulation)), 3);
        assert_eq!(n(None) + n(Some(Interface::CoSimulation)), CS_EXPORTS);
    }

    #[test]
    fn names_are_unique_and_fmi3() {
        for (i, a) in Func::ALL.iter().enumerate() {
            assert!(a.name().starts_with("fmi3"));
            for b in &Func::ALL[i + 1..] {
                assert_ne!(a.name(), b.name());
            }
        }
    }
}
