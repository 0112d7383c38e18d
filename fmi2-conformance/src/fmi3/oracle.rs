//! The independent oracle of FMI 3.0: which function may be called in which state, re-encoded
//! from the state machines of the FMI 3.0.2 standard (§2.3 "State Machine and Semantics":
//! super states *FMU State Setable* and *Initialized*, states Instantiated, Initialization
//! Mode, Event Mode, Terminated; §3.2 Model Exchange: Continuous-Time Mode; §4.2
//! Co-Simulation: Step Mode), **not** from the front end's table (`fmi3-export`): a mistake
//! there shows up here as a mismatch.
//!
//! The FMUs under test declare no clocks, no structural parameters, no intermediate update,
//! no early return and no Event Mode in Co-Simulation (`hasEventMode = false`): a Co-Simulation
//! instance is instantiated with `eventModeUsed = false` (with `true` the standard says the FMU
//! must raise an error, §2.3.1), so `fmi3EnterEventMode`, `fmi3UpdateDiscreteStates` and
//! `fmi3EnterStepMode` are illegal on it in every state, and the configuration, clock,
//! interval, shift and partition functions are illegal everywhere (their states are never
//! entered).
//!
//! Status rules (§2.2.3): an illegal call returns `fmi3Error`; after any `fmi3Error` the
//! instance is in the abstract state [`S::Error`] (the standard: "the FMU enters state
//! Terminated"; "it is possible to restore a previously retrieved FMU state by calling
//! fmi3SetFMUState. Otherwise fmi3FreeInstance or fmi3Reset must be called"): there
//! Reset, FreeInstance and the FMU-state functions work, the Get functions may answer (their
//! values are "for debugging purposes" only) or refuse, and every other call is an Error.

use model_description::{Causality, Initial, Variability, Variable};

/// The abstract states of an instance (§2.3, §3.2, §4.2; Configuration, Reconfiguration,
/// Clock Activation and Intermediate Update Mode are never entered).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum S {
    Instantiated,
    InitializationMode,
    /// Co-Simulation between steps (§4.2).
    StepMode,
    /// Model Exchange only (Co-Simulation without `eventModeUsed` never enters it).
    EventMode,
    /// Model Exchange (§3.2).
    ContinuousTimeMode,
    /// After `fmi3Terminate`.
    Terminated,
    /// After any `fmi3Error` (Terminated "because of an fmi3Error return value").
    Error,
}

/// The interface an instance was made with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Iface {
    CoSimulation,
    ModelExchange,
}

/// The functions as the oracle's table knows them (the instantiate functions have no
/// instance and are not in the table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F {
    SetDebugLogging,
    FreeInstance,
    Reset,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    /// `fmi3Get{VariableType}` (the table of [`get_legal`]).
    Get,
    /// `fmi3SetFloat64`/`fmi3SetFloat32` (legal where some variable is settable:
    /// [`settable`]).
    Set,
    /// The other setters (`fmi3SetInt32`, `fmi3SetBoolean`, …): as [`F::Set`] but not in
    /// Continuous-Time Mode, where only continuous inputs may be set (§3.2), which only the
    /// floating-point types have (the Reference FMUs refuse them there as an illegal call).
    SetNonFloat,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    GetOutputDerivatives,
    DoStep,
    EnterStepMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfContinuousStates,
    GetNumberOfEventIndicators,
    /// Configuration mode, clocks, intervals, shifts, `fmi3EvaluateDiscreteStates`, variable
    /// dependencies: features the FMUs do not declare. Always an Error with a message.
    Unsupported,
}

/// What the oracle expects of a call's legality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legal {
    /// The state machine allows it: the call's own rules decide.
    Yes,
    /// It must return `fmi3Error`.
    No,
    /// The standard leaves it open (or the FMU's documentation does): either the call's own
    /// answer or `fmi3Error`; the oracle then follows the FMU.
    Either,
}

/// May `f` be called on an instance of interface `i` in state `s`?
pub fn legal(f: F, s: S, i: Iface) -> Legal {
    use Iface::*;
    use S::*;
    let me = i == ModelExchange;
    let yes = |b: bool| if b { Legal::Yes } else { Legal::No };
    match f {
        // Super state FMU State Setable: every state.
        F::SetDebugLogging | F::FreeInstance | F::Reset => Legal::Yes,
        F::GetFmuState
        | F::SetFmuState
        | F::FreeFmuState
        | F::SerializedFmuStateSize
        | F::SerializeFmuState
        | F::DeserializeFmuState => Legal::Yes,
        F::EnterInitializationMode => yes(s == Instantiated),
        F::ExitInitializationMode => yes(s == InitializationMode),
        // Super state Initialized (Event, Continuous-Time and Step Mode).
        F::Terminate => yes(matches!(s, StepMode | EventMode | ContinuousTimeMode)),
        // ME: from Continuous-Time Mode (§3.2); CS: only with eventModeUsed.
        F::EnterEventMode => yes(me && s == ContinuousTimeMode),
        F::Get => get_legal(s),
        F::Set => yes(matches!(
            s,
            Instantiated | InitializationMode | StepMode | EventMode | ContinuousTimeMode
        )),
        F::SetNonFloat => yes(matches!(
            s,
            Instantiated | InitializationMode | StepMode | EventMode
        )),
        // Not declared (providesDirectionalDerivative / providesAdjointDerivatives false):
        // an FMU may still answer them where the standard lists them.
        F::GetDirectionalDerivative | F::GetAdjointDerivative => {
            if matches!(
                s,
                InitializationMode | StepMode | EventMode | ContinuousTimeMode | Terminated | Error
            ) {
                Legal::Either
            } else {
                Legal::No
            }
        }
        // CS only (§4.2: Step Mode, Terminated); the FMUs declare maxOutputDerivativeOrder 0,
        // so any order asked for is refused — either way an Error or an answer for nvr 0.
        F::GetOutputDerivatives => {
            if !me && matches!(s, StepMode | Terminated) {
                Legal::Either
            } else {
                Legal::No
            }
        }
        F::DoStep => yes(!me && s == StepMode),
        F::EnterStepMode => Legal::No,
        F::UpdateDiscreteStates | F::EnterContinuousTimeMode => yes(me && s == EventMode),
        F::CompletedIntegratorStep | F::SetContinuousStates => yes(me && s == ContinuousTimeMode),
        // §3.2 lists it in Continuous-Time Mode only; the Reference FMUs also accept it in
        // Event Mode (where the time cannot change): either there.
        F::SetTime => {
            if me && s == EventMode {
                Legal::Either
            } else {
                yes(me && s == ContinuousTimeMode)
            }
        }
        F::GetContinuousStateDerivatives | F::GetEventIndicators | F::GetContinuousStates => {
            me_inquiry(
                me,
                s,
                matches!(
                    s,
                    InitializationMode | EventMode | ContinuousTimeMode | Terminated
                ),
            )
        }
        // Initialization Mode, the Initialized super state and Terminated. The standard's
        // Instantiated section does not list it (FMI 2.0 allowed it there): either.
        F::GetNominalsOfContinuousStates => {
            if me && s == Instantiated {
                Legal::Either
            } else {
                me_inquiry(
                    me,
                    s,
                    matches!(
                        s,
                        InitializationMode | EventMode | ContinuousTimeMode | Terminated
                    ),
                )
            }
        }
        // Listed in Instantiated and Event Mode; harmless inquiries elsewhere.
        F::GetNumberOfContinuousStates | F::GetNumberOfEventIndicators => {
            if !me {
                Legal::No
            } else if matches!(s, Instantiated | EventMode) {
                Legal::Yes
            } else {
                Legal::Either
            }
        }
        F::Unsupported => Legal::No,
    }
}

/// A Model Exchange inquiry: illegal on a Co-Simulation instance; legal where `listed`; in the
/// error state (a Terminated one: "no restrictions", the values for debugging only) either.
fn me_inquiry(me: bool, s: S, listed: bool) -> Legal {
    if !me {
        Legal::No
    } else if s == S::Error {
        Legal::Either
    } else if listed {
        Legal::Yes
    } else {
        Legal::No
    }
}

/// `fmi3Get{VariableType}`: every state from Initialization Mode on (Terminated: the final
/// values); after an Error either. In Instantiated the standard's table lists `fmi3Get` for
/// "the start values as defined in modelDescription.xml" but its list of allowed calls does
/// not (and the Reference FMUs have answered both ways): either, and an answer must be the
/// start values.
pub fn get_legal(s: S) -> Legal {
    if matches!(s, S::Error | S::Instantiated) {
        Legal::Either
    } else {
        Legal::Yes
    }
}

/// May `v` be set in state `s` on an instance of interface `i` (the "Allowed Function Calls"
/// of each state)?
/// - Instantiated: `variability ≠ constant` and `initial` exact or approx (inputs too);
/// - Initialization Mode: `variability ≠ constant` and `initial = exact`, and inputs;
/// - Event Mode and Step Mode: inputs, and parameters with `variability = tunable`;
/// - Continuous-Time Mode: inputs with `variability = continuous` (and continuous states,
///   which the FMUs do not expose as settable).
pub fn settable(v: &Variable, s: S) -> bool {
    let input = v.causality == Causality::Input;
    let non_constant = v.variability != Variability::Constant;
    match s {
        S::Instantiated => {
            input || (non_constant && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        }
        S::InitializationMode => input || (non_constant && v.initial == Some(Initial::Exact)),
        S::StepMode | S::EventMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        S::ContinuousTimeMode => input && v.variability == Variability::Continuous,
        S::Terminated | S::Error => false,
    }
}

/// The time tolerance of the communication points and event times: `1e-9·max(1,|t|)` (as for
/// FMI 2.0, docs/reliability.md).
pub fn tol(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// §4.2 `fmi3DoStep`: is `t` the expected communication point?
pub fn time_matches(t: f64, expected: f64) -> bool {
    t.is_finite() && (t - expected).abs() <= tol(t)
}

/// §2.3 `stopTime`: "If the environment tries to compute past stopTime, the FMU has to return
/// fmi3Error."
pub fn within_stop(end: f64, stop: f64) -> bool {
    end <= stop + tol(stop)
}

/// §3.2 `fmi3SetTime`: what a new time `t` must be, given the floor that every FMU must
/// accept (start time, last `fmi3EnterEventMode`, last `fmi3CompletedIntegratorStep`) and the
/// lower floor the standard allows (the second-last completed integrator step instead of the
/// last): `Yes` above the first, `No` below the second or not finite, `Either` between.
pub fn set_time(t: f64, floor: f64, lower_floor: f64) -> Legal {
    if !t.is_finite() || t < lower_floor - tol(lower_floor) {
        Legal::No
    } else if t >= floor - tol(floor) {
        Legal::Yes
    } else {
        Legal::Either
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Iface::*;

    /// A few rows of the standard's states, checked by hand against FMI 3.0.2 §2.3/§3.2/§4.2.
    #[test]
    fn rows_of_the_standard() {
        // Get in Instantiated: the start values, or refused.
        assert_eq!(legal(F::Get, S::Instantiated, CoSimulation), Legal::Either);
        assert_eq!(legal(F::Get, S::Terminated, CoSimulation), Legal::Yes);
        // Terminate needs the Initialized super state.
        assert_eq!(
            legal(F::Terminate, S::Instantiated, CoSimulation),
            Legal::No
        );
        assert_eq!(
            legal(F::Terminate, S::InitializationMode, ModelExchange),
            Legal::No
        );
        assert_eq!(legal(F::Terminate, S::Terminated, CoSimulation), Legal::No);
        // ME: EnterEventMode only from Continuous-Time Mode, SetTime only there.
        assert_eq!(
            legal(F::EnterEventMode, S::EventMode, ModelExchange),
            Legal::No
        );
        assert_eq!(
            legal(F::SetTime, S::EventMode, ModelExchange),
            Legal::Either
        );
        assert_eq!(legal(F::SetTime, S::StepMode, CoSimulation), Legal::No);
        assert_eq!(
            legal(F::SetTime, S::ContinuousTimeMode, ModelExchange),
            Legal::Yes
        );
        // CS without eventModeUsed: no Event Mode.
        assert_eq!(
            legal(F::EnterEventMode, S::StepMode, CoSimulation),
            Legal::No
        );
        assert_eq!(legal(F::DoStep, S::StepMode, ModelExchange), Legal::No);
        assert_eq!(legal(F::DoStep, S::StepMode, CoSimulation), Legal::Yes);
        assert_eq!(legal(F::Reset, S::Error, ModelExchange), Legal::Yes);
        assert_eq!(legal(F::Unsupported, S::StepMode, CoSimulation), Legal::No);
        assert_eq!(
            legal(F::Set, S::ContinuousTimeMode, ModelExchange),
            Legal::Yes
        );
        assert_eq!(
            legal(F::SetNonFloat, S::ContinuousTimeMode, ModelExchange),
            Legal::No
        );
        assert_eq!(legal(F::Set, S::Terminated, CoSimulation), Legal::No);
    }

    #[test]
    fn set_time_floors() {
        assert_eq!(set_time(1.0, 1.0, 0.5), Legal::Yes);
        assert_eq!(set_time(0.7, 1.0, 0.5), Legal::Either);
        assert_eq!(set_time(0.4, 1.0, 0.5), Legal::No);
        assert_eq!(set_time(f64::NAN, 0.0, 0.0), Legal::No);
        assert_eq!(set_time(f64::INFINITY, 0.0, 0.0), Legal::No);
    }
}
