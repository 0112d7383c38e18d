//! The independent oracle: what an FMI 2.0 Co-Simulation (and Model Exchange) FMU must
//! answer, re-encoded from the FMI 2.0.4 standard as docs/reliability.md ("FMI 2.0
//! behaviour") states it (the call-sequence tables and transitions of §4.2.4 and §3.2.3, Get/Set, DoStep, the status functions, FMU state) and the variable tables of
//! `model-description`. It deliberately does **not** call `fmi2_export::state`: a mistake
//! there must show up here as a mismatch.
//!
//! Abstract lifecycle states (StepInProgress and StepCanceled are unreachable: no
//! asynchronous steps): Instantiated, InitializationMode, StepComplete, StepFailed,
//! Terminated, Error, and for an instance instantiated with `fmi2ModelExchange` (§3.2.3)
//! EventMode and ContinuousTimeMode instead of the two step states. Rules:
//! - an illegal call returns Error and moves to Error; so does every other Error;
//! - Reset → Instantiated with every start value; ExitInitializationMode OK → StepComplete;
//!   DoStep OK → StepComplete, Discard → StepFailed (terminated = true); Terminate →
//!   Terminated; SetFMUstate restores everything, the lifecycle state included;
//! - DoStep: `|t − expected| ≤ 1e-9·max(1,|t|)`, `h > 0` finite, `t + h ≤ stop + 1e-9·max(1,|stop|)`
//!   when a stop time is defined;
//! - Get/Set: `nvr = 0` → OK; NULL arrays with `nvr > 0` → Error; unknown value reference or
//!   wrong base type → Error; Set: settable in the state (footnotes ¹²³ of §2), value finite
//!   and within `[min, max]`, enumeration items only.
//!
//! - strict lower bounds (`x > min`) where the table declares them (`min_exclusive`).
//! - Model Exchange (§3.2): a function of the other interface (DoStep on an ME instance,
//!   SetTime on a CS one, …) is illegal in every state; ExitInitializationMode OK →
//!   EventMode; EnterEventMode → EventMode; EnterContinuousTimeMode → ContinuousTimeMode;
//!   in ContinuousTimeMode only continuous Real inputs may be set (Set Integer/Boolean/String
//!   are illegal there); SetTime: finite and not before the last event or completed
//!   integrator step by more than `1e-9·max(1,|t|)`; the state vectors have exactly `N`
//!   elements ([`ModelInfo::number_of_states`]), the event indicators 0, NULL arrays with a
//!   non-zero count are an Error, SetContinuousStates refuses non-finite values;
//!   GetContinuousStates returns the states last set.
//!
//! What only an FMU's documentation can say comes from its [`ModelRules`], passed in by its
//! tests: which parameter sets ExitInitializationMode must accept, when a DoStep must
//! succeed ("calm" runs: start parameters, small inputs, short horizon) and when it may
//! Discard or must be an Error (e.g. ScaraPlant: more than 1e6 RK6 sub-steps).
//!
//! Where the answer depends on numerics the oracle accepts the documented alternatives and
//! then follows the FMU's answer.
//!
//! Warnings (§2.1.3: `fmi2Warning` means the logger was called with the prepared message):
//! any call that returns `fmi2Warning` must have logged a message with status `fmi2Warning`.
//! `fmi2DoStep` is the one function that may return it, and only where the FMU's
//! [`ModelRules::step_warnings`] say so (default: never): they give how many Warning messages
//! a step must log and how many more it may log, from the rules' own bookkeeping of the run
//! ([`Abstract::memo`], kept up to date through [`ModelRules::was_set`],
//! [`ModelRules::was_read`] and [`ModelRules::stepped`]). A step that logs a Warning message
//! returns `fmi2Warning`, not `fmi2OK` (a model's warning reaches the master with the step's
//! status: `fmi2-export`, `CoSimModel::take_messages`).

use model_description::{BaseType, Causality, Initial, ModelInfo, VarType, Variability, Variable};

/// FMI status codes.
pub const OK: u32 = 0;
pub const WARNING: u32 = 1;
pub const DISCARD: u32 = 2;
pub const ERROR: u32 = 3;
pub const FATAL: u32 = 4;
pub const PENDING: u32 = 5;

/// The name of a status code.
pub fn status_name(s: u32) -> String {
    match s {
        OK => "OK".into(),
        WARNING => "Warning".into(),
        DISCARD => "Discard".into(),
        ERROR => "Error".into(),
        FATAL => "Fatal".into(),
        PENDING => "Pending".into(),
        other => format!("invalid status {other}"),
    }
}

/// A set of acceptable statuses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Expect(u8);

impl Expect {
    pub const OK: Expect = Expect(1);
    pub const WARNING: Expect = Expect(2);
    pub const DISCARD: Expect = Expect(4);
    pub const ERROR: Expect = Expect(8);
    /// Any status an FMU may return (never Fatal or Pending: §2).
    pub const ANY: Expect = Expect(1 | 2 | 4 | 8);

    pub const fn or(self, o: Expect) -> Expect {
        Expect(self.0 | o.0)
    }

    /// These statuses but those of `o`.
    pub const fn without(self, o: Expect) -> Expect {
        Expect(self.0 & !o.0)
    }

    /// True if every status of `o` is acceptable.
    pub const fn contains(self, o: Expect) -> bool {
        self.0 & o.0 == o.0
    }

    /// The answers of a step whose rules allow `self` and that logs `w` Warning messages if
    /// it succeeds ([`Warnings`]): a success is `fmi2Warning` if it must warn, `fmi2OK` if it
    /// must not, either if it may.
    pub const fn with_warnings(self, w: Warnings) -> Expect {
        if !self.contains(Expect::OK) {
            return self;
        }
        let mut e = self.without(Expect::OK).without(Expect::WARNING);
        if w.required == 0 {
            e = e.or(Expect::OK);
        }
        if w.required + w.optional > 0 {
            e = e.or(Expect::WARNING);
        }
        e
    }

    /// True if `status` is acceptable.
    pub fn accepts(self, status: u32) -> bool {
        status < 4 && self.0 & (1 << status) != 0
    }
}

impl std::fmt::Display for Expect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<String> = (0..4)
            .filter(|s| self.0 & (1 << s) != 0)
            .map(status_name)
            .collect();
        f.write_str(&names.join(" or "))
    }
}

/// The abstract lifecycle states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    /// Model Exchange: after ExitInitializationMode and EnterEventMode.
    EventMode,
    /// Model Exchange: after EnterContinuousTimeMode.
    ContinuousTimeMode,
}

/// The functions as the oracle's table knows them (Instantiate has no instance and is not
/// in the table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    /// `fmi2SetReal`.
    Set,
    /// `fmi2SetInteger`, `fmi2SetBoolean`, `fmi2SetString` (not in ContinuousTimeMode).
    SetNonReal,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    // Model Exchange (§3.2).
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominals,
}

/// The interface a function belongs to: `Some(true)` Model Exchange, `Some(false)`
/// Co-Simulation, `None` both (the common functions of §2).
pub fn interface_of(f: F) -> Option<bool> {
    match f {
        F::SetRealInputDerivatives
        | F::GetRealOutputDerivatives
        | F::DoStep
        | F::CancelStep
        | F::GetStatus => Some(false),
        F::EnterEventMode
        | F::NewDiscreteStates
        | F::EnterContinuousTimeMode
        | F::CompletedIntegratorStep
        | F::SetTime
        | F::SetContinuousStates
        | F::GetDerivatives
        | F::GetEventIndicators
        | F::GetContinuousStates
        | F::GetNominals => Some(true),
        _ => None,
    }
}

/// May `f` be called on an instance of the interface `me` (true: Model Exchange) in state
/// `s`? A function of the other interface never.
pub fn legal_in(f: F, s: LState, me: bool) -> bool {
    interface_of(f).is_none_or(|i| i == me) && legal(f, s)
}

/// The §2 table (Co-Simulation §4.2.4, Model Exchange §3.2.3): may `f` be called in state
/// `s`? (SIP and SCan columns dropped: never reached.) The interface-specific states are
/// disjoint; [`legal_in`] also refuses a function of the other interface.
pub fn legal(f: F, s: LState) -> bool {
    use LState::*;
    match f {
        F::GetTypesPlatform | F::GetVersion | F::SetDebugLogging => true,
        F::FreeInstance
        | F::Reset
        | F::GetFmuState
        | F::SetFmuState
        | F::FreeFmuState
        | F::SerializedFmuStateSize
        | F::SerializeFmuState
        | F::DeSerializeFmuState => true,
        F::SetupExperiment | F::EnterInitializationMode => s == Instantiated,
        F::ExitInitializationMode => s == InitializationMode,
        F::Terminate => matches!(
            s,
            StepComplete | StepFailed | EventMode | ContinuousTimeMode
        ),
        F::Get | F::GetDirectionalDerivative => s != Instantiated,
        F::Set => matches!(
            s,
            Instantiated | InitializationMode | StepComplete | EventMode | ContinuousTimeMode
        ),
        F::SetNonReal => matches!(
            s,
            Instantiated | InitializationMode | StepComplete | EventMode
        ),
        F::SetRealInputDerivatives => matches!(s, Instantiated | InitializationMode | StepComplete),
        F::GetRealOutputDerivatives => matches!(s, StepComplete | StepFailed | Terminated | Error),
        F::DoStep => s == StepComplete,
        F::CancelStep => false,
        F::GetStatus => matches!(s, StepComplete | StepFailed | Terminated),
        F::EnterEventMode | F::SetTime => matches!(s, EventMode | ContinuousTimeMode),
        F::NewDiscreteStates | F::EnterContinuousTimeMode => s == EventMode,
        F::CompletedIntegratorStep | F::SetContinuousStates => s == ContinuousTimeMode,
        F::GetEventIndicators | F::GetContinuousStates => matches!(
            s,
            InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error
        ),
        F::GetDerivatives => matches!(s, EventMode | ContinuousTimeMode | Terminated | Error),
        F::GetNominals => matches!(
            s,
            Instantiated | EventMode | ContinuousTimeMode | Terminated | Error
        ),
    }
}

/// Footnotes ¹²³ of §2 (and §5): may `v` be set in state `s`?
pub fn settable(v: &Variable, s: LState) -> bool {
    let input = v.causality == Causality::Input;
    let non_constant = v.variability != Variability::Constant;
    match s {
        LState::Instantiated => {
            input || (non_constant && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        }
        LState::InitializationMode => input || (non_constant && v.initial == Some(Initial::Exact)),
        LState::StepComplete | LState::EventMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        // §3.2.3: only continuous-time inputs between events.
        LState::ContinuousTimeMode => input && v.variability == Variability::Continuous,
        _ => false,
    }
}

/// §3.2.3: may `fmi2SetTime(t)` follow the last event or completed integrator step at
/// `floor`? (finite, and not before it by more than the time tolerance)
pub fn time_not_back(t: f64, floor: f64) -> bool {
    t.is_finite() && t >= floor - 1e-9 * floor.abs().max(1.0)
}

/// §6: is `t` the expected communication point?
pub fn time_matches(t: f64, expected: f64) -> bool {
    t.is_finite() && (t - expected).abs() <= 1e-9 * t.abs().max(1.0)
}

/// §6: does a step to `end` stay within `stop`?
pub fn within_stop(end: f64, stop: f64) -> bool {
    end <= stop + 1e-9 * stop.abs().max(1.0)
}

/// A variable's tracked value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Int(i32),
    Bool(bool),
}

impl Value {
    fn same(self, o: Value) -> bool {
        match (self, o) {
            (Value::Real(a), Value::Real(b)) => a.to_bits() == b.to_bits(),
            (a, b) => a == b,
        }
    }
}

/// Variables whose value the oracle tracks: inputs and non-calculated parameters (what a
/// Get must return is exactly what was set, or the start value).
pub fn tracked(v: &Variable) -> bool {
    v.causality == Causality::Input
        || (v.causality == Causality::Parameter
            && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
}

/// The start value of a tracked variable.
fn start_value(v: &Variable) -> Option<Value> {
    match v.ty {
        VarType::Real { start, .. } => start.map(Value::Real),
        VarType::Integer { start, .. } | VarType::Enumeration { start, .. } => {
            start.map(Value::Int)
        }
        VarType::Boolean { start } => start.map(Value::Bool),
    }
}

/// What an FMU state (and the instance itself) holds, abstractly. `fmi2GetFMUstate` copies
/// it, `fmi2SetFMUstate` restores it whole.
#[derive(Debug, Clone, PartialEq)]
pub struct Abstract {
    pub state: LState,
    pub start: f64,
    pub stop: Option<f64>,
    /// The communication point the next DoStep must start at.
    pub time: f64,
    /// `fmi2LastSuccessfulTime`.
    pub last_ok: f64,
    /// `fmi2Terminated`.
    pub terminated: bool,
    /// Values of the tracked variables, by table index (`None` for untracked ones).
    pub values: Vec<Option<Value>>,
    /// The communication point at ExitInitializationMode.
    pub init_time: f64,
    /// True while every step since initialization was calm ([`ModelRules::step`]).
    pub calm: bool,
    /// The FMU rules' own bookkeeping of the run ([`Memo`]).
    pub memo: Memo,
    /// Instantiated with `fmi2ModelExchange` (the interface never changes: Reset keeps it, a
    /// state of the other interface is refused).
    pub me: bool,
    /// Model Exchange: the last event or completed integrator step (SetTime must not go back
    /// before it); `time` is the time last set.
    pub floor: f64,
    /// Model Exchange: the continuous states last set by SetContinuousStates, while nothing
    /// may have changed them (`None`: unknown, e.g. after initialization or an event that
    /// changed them).
    pub states: Option<Vec<f64>>,
    /// Model Exchange: the next time event the last NewDiscreteStates announced.
    pub next_event: Option<f64>,
}

/// What an FMU's [`ModelRules`] remember of a run to say which warnings a step must or may
/// give (e.g. which inputs were set and which outputs read since the last step, which
/// once-per-run warning has been given): opaque to the generic oracle, which copies it with
/// the rest of [`Abstract`] (into FMU states and back) and clears it at `fmi2Reset` and at
/// `fmi2ExitInitializationMode` (a new run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Memo {
    /// Flags, as the rules define them.
    pub flags: u64,
    /// Counters, as the rules define them.
    pub counters: [u32; 4],
}

impl Memo {
    /// Whether flag `bit` (a mask) is set.
    pub const fn has(&self, bit: u64) -> bool {
        self.flags & bit != 0
    }

    /// Sets or clears flag `bit` (a mask).
    pub fn put(&mut self, bit: u64, on: bool) {
        if on {
            self.flags |= bit;
        } else {
            self.flags &= !bit;
        }
    }
}

/// How many messages with status `fmi2Warning` a step logs if it succeeds: at least
/// `required`, at most `required + optional` ([`ModelRules::step_warnings`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Warnings {
    pub required: u32,
    pub optional: u32,
}

impl Warnings {
    /// No warning (the default of every step).
    pub const NONE: Warnings = Warnings {
        required: 0,
        optional: 0,
    };

    /// True if a step that logged `n` Warning messages logged an acceptable number.
    pub const fn accepts(self, n: u32) -> bool {
        self.required <= n && n <= self.required + self.optional
    }
}

impl Abstract {
    /// A freshly instantiated (or reset) Co-Simulation instance.
    pub fn new(info: &ModelInfo) -> Abstract {
        Abstract::new_for(info, false)
    }

    /// A freshly instantiated (or reset) instance of the interface `me` (true: Model
    /// Exchange).
    pub fn new_for(info: &ModelInfo, me: bool) -> Abstract {
        Abstract {
            state: LState::Instantiated,
            start: 0.0,
            stop: None,
            time: 0.0,
            last_ok: 0.0,
            terminated: false,
            values: info
                .variables
                .iter()
                .map(|v| if tracked(v) { start_value(v) } else { None })
                .collect(),
            init_time: 0.0,
            calm: true,
            memo: Memo::default(),
            me,
            floor: 0.0,
            states: None,
            next_event: None,
        }
    }

    /// The tracked value of the variable named `name`.
    pub fn value(&self, info: &ModelInfo, name: &str) -> Option<Value> {
        let i = info.variables.iter().position(|v| v.name == name)?;
        self.values[i]
    }

    /// The tracked value of the Real variable named `name`.
    pub fn real(&self, info: &ModelInfo, name: &str) -> Option<f64> {
        match self.value(info, name)? {
            Value::Real(x) => Some(x),
            _ => None,
        }
    }

    /// True if the tracked value `got` of variable `i` is what the oracle expects (or it
    /// tracks nothing there).
    pub fn value_matches(&self, i: usize, got: Value) -> bool {
        self.values[i].is_none_or(|v| v.same(got))
    }

    /// True if every tracked parameter is at its start value.
    pub fn parameters_at_start(&self, info: &ModelInfo) -> bool {
        info.variables
            .iter()
            .zip(&self.values)
            .filter(|(v, _)| v.causality == Causality::Parameter)
            .all(|(v, x)| match (start_value(v), x) {
                (Some(s), Some(x)) => s.same(*x),
                _ => true,
            })
    }
}

/// The variable of base type `base` with value reference `vr` (Enumerations are accessed as
/// Integer), by table index.
pub fn lookup(info: &ModelInfo, vr: u32, base: BaseType) -> Option<usize> {
    info.variables
        .iter()
        .position(|v| v.value_reference == vr && v.ty.base_type() == base)
}

/// What an FMU's documentation adds to the generic FMI 2.0 rules: the answers that depend
/// on its numerics. The oracle knows no model; each FMU's tests pass theirs in
/// [`crate::Options::rules`] (the SCARA FMUs: `plant-fmu/tests/rules/mod.rs`,
/// `controller-fmu/tests/rules/mod.rs`). The defaults are those of [`GenericRules`]: accept
/// every documented alternative.
pub trait ModelRules: Sync + std::fmt::Debug {
    /// The acceptable answers of ExitInitializationMode for these parameters (default: OK or
    /// Error: an FMU may reject a parameter set as a whole).
    fn exit_init(&self, _info: &ModelInfo, _a: &Abstract) -> Expect {
        Expect::OK.or(Expect::ERROR)
    }

    /// The acceptable answers of a DoStep of size `h` whose generic checks passed, and
    /// whether the step is calm. `None`: the driver skips the call (too expensive to run).
    /// `fmi2Warning` is governed by [`ModelRules::step_warnings`] alone: the driver replaces
    /// OK here by what they allow. Default: OK, Discard or Error, not calm.
    fn step(&self, _info: &ModelInfo, _a: &Abstract, _h: f64) -> Option<(Expect, bool)> {
        Some((Expect::OK.or(Expect::DISCARD).or(Expect::ERROR), false))
    }

    /// How many messages with status `fmi2Warning` a DoStep of size `h` whose generic checks
    /// passed must and may log if it succeeds; it then returns `fmi2Warning` exactly when it
    /// logs one. A step that fails may log at most `required + optional`. Default: none,
    /// never `fmi2Warning`.
    fn step_warnings(&self, _info: &ModelInfo, _a: &Abstract, _h: f64) -> Warnings {
        Warnings::NONE
    }

    /// After a DoStep that succeeded (`fmi2OK` or `fmi2Warning`) having logged `warnings`
    /// Warning messages (already checked against [`ModelRules::step_warnings`]): the rules'
    /// bookkeeping of the run, `a.memo`, for the next step (`a` is the state before the
    /// step). Default: nothing.
    fn stepped(&self, _info: &ModelInfo, _a: &mut Abstract, _warnings: u32) {}

    /// After an `fmi2Set*` that returned OK in the lifecycle state `a.state`: the table
    /// indices of the variables it set, in call order (the values are already in `a`).
    /// Default: nothing.
    fn was_set(&self, _info: &ModelInfo, _a: &mut Abstract, _vars: &[usize]) {}

    /// After an `fmi2Get*` that returned OK in the lifecycle state `a.state`: the table
    /// indices of the variables it read, in call order. Default: nothing.
    fn was_read(&self, _info: &ModelInfo, _a: &mut Abstract, _vars: &[usize]) {}

    /// True if the instance's values are "calm" (parameters at their start values, small
    /// inputs, every step so far calm): calculated values are then finite for sure.
    /// Default: never.
    fn values_calm(&self, _info: &ModelInfo, _a: &Abstract) -> bool {
        false
    }

    /// Model Exchange: the acceptable answers of a GetDerivatives whose generic checks
    /// (count, NULL) passed. Default: OK, or Error (a derivative that is not finite is
    /// refused, which depends on the numerics).
    fn derivatives(&self, _info: &ModelInfo, _a: &Abstract) -> Expect {
        Expect::OK.or(Expect::ERROR)
    }

    /// Model Exchange: the derivatives a GetDerivatives that succeeds must return, bit for
    /// bit, when the rules can compute them independently (default: `None`, only checked to
    /// be finite).
    fn expected_derivatives(&self, _info: &ModelInfo, _a: &Abstract) -> Option<Vec<f64>> {
        None
    }

    /// Model Exchange: the acceptable answers of NewDiscreteStates with a valid
    /// `fmi2EventInfo*` (default: OK); `fmi2Warning` is governed by
    /// [`ModelRules::new_discrete_states_warnings`] alone, as for DoStep.
    fn new_discrete_states(&self, _info: &ModelInfo, _a: &Abstract) -> Expect {
        Expect::OK
    }

    /// Model Exchange: the acceptable answers of EnterContinuousTimeMode in Event Mode (a
    /// model may take its discrete step there and refuse it; default: OK).
    fn enter_continuous_time_mode(&self, _info: &ModelInfo, _a: &Abstract) -> Expect {
        Expect::OK
    }

    /// Model Exchange: how many messages with status `fmi2Warning` a NewDiscreteStates
    /// (the model's update at an event) must and may log; it then returns `fmi2Warning`
    /// exactly when it logs one. Default: none.
    fn new_discrete_states_warnings(&self, _info: &ModelInfo, _a: &Abstract) -> Warnings {
        Warnings::NONE
    }

    /// Whether a DoStep of size `h` on an instance of unknown content (after a restored or
    /// foreign state) runs in bounded time. Default: yes.
    fn safe_unknown_step(&self, _h: f64) -> bool {
        true
    }
}

/// The generic rules only: numerics-dependent answers are all accepted.
#[derive(Debug, Clone, Copy, Default)]
pub struct GenericRules;

impl ModelRules for GenericRules {}

/// OK, or also Discard unless the run is calm.
pub fn discard_unless(calm: bool) -> Expect {
    if calm {
        Expect::OK
    } else {
        Expect::OK.or(Expect::DISCARD)
    }
}

/// A GUID that is not the one of `info`, for wrong-GUID and foreign-state inputs: "another
/// FMU" (the all-zero GUID, or the all-`f` one for a model that uses the all-zero GUID).
pub fn other_guid(info: &ModelInfo) -> &'static str {
    const OTHERS: [&str; 2] = [
        "{00000000-0000-0000-0000-000000000000}",
        "{ffffffff-ffff-ffff-ffff-ffffffffffff}",
    ];
    if info.guid == OTHERS[0] {
        OTHERS[1]
    } else {
        OTHERS[0]
    }
}

/// Is `x` a valid value for Real variable `v` (finite, within `[min, max]`, or `(min, max]`
/// where the table declares the lower bound strict)?
pub fn real_valid(v: &Variable, x: f64) -> bool {
    let VarType::Real {
        min,
        max,
        min_exclusive,
        ..
    } = v.ty
    else {
        return false;
    };
    let above_min = |m: f64| if min_exclusive { x > m } else { x >= m };
    x.is_finite() && min.is_none_or(above_min) && max.is_none_or(|m| x <= m)
}

/// Is `x` a valid value for Integer/Enumeration variable `v`?
pub fn int_valid(info: &ModelInfo, v: &Variable, x: i32) -> bool {
    match v.ty {
        VarType::Integer { min, max, .. } => {
            min.is_none_or(|m| x >= m) && max.is_none_or(|m| x <= m)
        }
        VarType::Enumeration { declared_type, .. } => info
            .enum_types
            .iter()
            .find(|t| t.name == declared_type)
            .is_some_and(|t| t.items.iter().any(|i| i.value == x)),
        _ => false,
    }
}

/// A 64-bit FNV-1a hash (the `fnv` crate; the GUID fingerprint the serialized-state header
/// carries, used to forge "a state of the other FMU").
pub fn fnv1a(bytes: &[u8]) -> u64 {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    h.finish()
}

/// The next float below `x` (for "just below min").
pub fn next_down(x: f64) -> f64 {
    if x.is_nan() || x == f64::NEG_INFINITY {
        return x;
    }
    if x == 0.0 {
        return -f64::from_bits(1);
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b - 1 } else { b + 1 })
}

/// The next float above `x`.
pub fn next_up(x: f64) -> f64 {
    -next_down(-x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_spot_checks() {
        use LState::*;
        assert!(legal(F::Reset, Error));
        assert!(!legal(F::Get, Instantiated));
        assert!(legal(F::Get, Error));
        assert!(!legal(F::GetStatus, Error));
        assert!(legal(F::GetStatus, Terminated));
        assert!(!legal(F::DoStep, StepFailed));
        assert!(!legal(F::CancelStep, StepComplete));
        assert!(legal(F::GetRealOutputDerivatives, Error));
        assert!(!legal(F::GetRealOutputDerivatives, InitializationMode));
    }

    #[test]
    fn model_exchange_table_spot_checks() {
        use LState::*;
        // A function of the other interface is illegal in every state.
        for s in [
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Error,
        ] {
            assert!(!legal_in(F::DoStep, s, true));
            assert!(!legal_in(F::GetStatus, s, true));
            assert!(!legal_in(F::SetTime, s, false));
            assert!(!legal_in(F::GetNominals, s, false));
        }
        assert!(legal_in(F::GetNominals, Instantiated, true));
        assert!(!legal_in(F::GetDerivatives, InitializationMode, true));
        assert!(legal_in(F::GetContinuousStates, InitializationMode, true));
        assert!(legal_in(F::SetTime, EventMode, true));
        assert!(!legal_in(F::SetContinuousStates, EventMode, true));
        assert!(legal_in(F::SetContinuousStates, ContinuousTimeMode, true));
        assert!(!legal_in(F::NewDiscreteStates, ContinuousTimeMode, true));
        assert!(legal_in(F::EnterEventMode, ContinuousTimeMode, true));
        assert!(legal_in(F::Terminate, ContinuousTimeMode, true));
        assert!(legal_in(F::Set, ContinuousTimeMode, true));
        assert!(!legal_in(F::SetNonReal, ContinuousTimeMode, true));
        assert!(legal_in(F::SetNonReal, EventMode, true));
        assert!(legal_in(F::Reset, ContinuousTimeMode, true));
        assert!(time_not_back(1.0 - 5e-10, 1.0));
        assert!(!time_not_back(1.0 - 2e-9, 1.0));
        assert!(!time_not_back(f64::NAN, 0.0));
        assert!(!time_not_back(f64::INFINITY, 0.0));
    }

    #[test]
    fn warnings_replace_ok() {
        let calm = Expect::OK;
        let some = |required, optional| Warnings { required, optional };
        assert_eq!(calm.with_warnings(Warnings::NONE), Expect::OK);
        assert_eq!(calm.with_warnings(some(1, 0)), Expect::WARNING);
        assert_eq!(
            calm.with_warnings(some(0, 1)),
            Expect::OK.or(Expect::WARNING)
        );
        let rough = Expect::OK.or(Expect::DISCARD);
        assert_eq!(
            rough.with_warnings(some(2, 1)),
            Expect::WARNING.or(Expect::DISCARD)
        );
        // A Warning the rules' `step` allowed without `step_warnings` is not accepted.
        assert_eq!(
            Expect::ANY.with_warnings(Warnings::NONE),
            Expect::ANY.without(Expect::WARNING)
        );
        // No success possible: nothing to replace.
        assert_eq!(Expect::ERROR.with_warnings(some(1, 0)), Expect::ERROR);
        assert!(some(1, 1).accepts(1) && some(1, 1).accepts(2));
        assert!(!some(1, 1).accepts(0) && !some(1, 1).accepts(3));
        assert!(Warnings::NONE.accepts(0) && !Warnings::NONE.accepts(1));
    }

    #[test]
    fn tolerances() {
        assert!(time_matches(1.0 + 5e-10, 1.0));
        assert!(!time_matches(1.0 + 2e-9, 1.0));
        assert!(!time_matches(f64::NAN, 1.0));
        assert!(within_stop(1.0 + 5e-10, 1.0));
        assert!(!within_stop(1.0 + 2e-9, 1.0));
    }

    #[test]
    fn neighbours() {
        assert!(next_down(0.0) < 0.0);
        assert!(next_up(0.0) > 0.0);
        assert!(next_down(1e-9) < 1e-9 && next_up(1.0) > 1.0);
        assert_eq!(next_up(next_down(1.0)), 1.0);
    }
}
