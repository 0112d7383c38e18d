//! The raw escape hatch: FMI 2.0 calls with the arguments an importer must not pass (NULL
//! pointers, counts that do not match, zero or short buffers, NULL or hostile strings, odd
//! `fmi2Instantiate` arguments, FMU states of other instances or already freed, foreign
//! instances), for the tests of an FMU's argument checks (`integration-tests/tests/
//! bad_inputs.rs`, `fmi2-conformance`).
//!
//! The arguments are *data*: a pointer is `None` (NULL) or a Rust slice or variable, the count
//! is given separately, an FMU state is the bare `fmi2FMUstate` value, and the call is
//! executed inside this crate ([`crate::Library::raw`], [`crate::Instance::raw`],
//! [`crate::Library::raw_instantiate`]), so the callers need no `unsafe`. The Model Exchange
//! calls (`SetTime`, `SetContinuousStates`, … : [`Call::is_model_exchange`]) run only on a
//! library that exports them ([`crate::Library::has_model_exchange`]); on any other the
//! executor panics before calling, naming the function (a bug of the test, not a status of
//! the FMU). What the executor
//! guarantees and what it relies on is written once, in the safety argument of `call.rs`:
//! in short, every pointer it passes is NULL or valid for the count it passes (a count larger
//! than its slice panics before the call), every string is NULL or NUL-terminated, and an
//! instance handle is NULL or a live [`crate::Instance`]; an `fmi2FMUstate` value, though, may
//! be anything, which is sound only for FMUs that look it up before use, as every FMU built on
//! `fmi2-export` does (docs/design/fmi2-export.md §9). That is the FMUs this hatch is for.

use std::ffi::CStr;

use fmi2_export::ffi::{fmi2FMUstate, fmi2StatusKind};

use crate::fmi2EventInfo;

/// Where the FMU's log messages go: what `componentEnvironment` the importer passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Environment {
    /// The [`crate::Log`] of the new instance ([`crate::Instance::log`]).
    Instance,
    /// NULL: the calling thread's log ([`crate::take_thread_log`]).
    Thread,
    /// A non-NULL address that no logger reads as an object (the importer's own marker):
    /// also the calling thread's log.
    Opaque,
}

/// The `functions` argument of `fmi2Instantiate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callbacks {
    /// `functions = NULL`.
    Null,
    /// A callback struct.
    Struct {
        /// The importer's C variadic logger, or a NULL `logger`.
        logger: bool,
        /// `allocateMemory` and `freeMemory` (`calloc`, `free`), or both NULL.
        memory: bool,
        /// `componentEnvironment`.
        environment: Environment,
    },
}

impl Callbacks {
    /// The struct of a well-behaved importer: the logger, no memory functions, the instance's
    /// own log.
    pub const NORMAL: Callbacks = Callbacks::Struct {
        logger: true,
        memory: false,
        environment: Environment::Instance,
    };
}

/// The arguments of `fmi2Instantiate`, each as the C call gets it.
#[derive(Debug, Clone, Copy)]
pub struct Instantiate<'a> {
    /// `instanceName` (`None`: NULL).
    pub name: Option<&'a CStr>,
    /// `fmuType` (`fmi2ModelExchange` = 0, `fmi2CoSimulation` = 1, or anything else).
    pub fmu_type: u32,
    /// `fmuGUID`.
    pub guid: Option<&'a CStr>,
    /// `fmuResourceLocation`.
    pub resource_location: Option<&'a CStr>,
    /// `functions`.
    pub callbacks: Callbacks,
    /// `visible`.
    pub visible: bool,
    /// `loggingOn`.
    pub logging_on: bool,
}

/// One raw call on an instance handle: every argument after the `fmi2Component`, with its
/// C meaning. An array is `None` (NULL) or a slice at least as long as its count (else the
/// executor panics before calling); an out-pointer is `None` (NULL) or a variable.
#[derive(Debug)]
pub enum Call<'a> {
    /// `fmi2SetDebugLogging(c, loggingOn, nCategories, categories)`.
    SetDebugLogging {
        /// `loggingOn`.
        on: bool,
        /// `nCategories`.
        n: usize,
        /// `categories`: NULL, or entries each NULL or a string.
        categories: Option<&'a [Option<&'a CStr>]>,
    },
    /// `fmi2SetupExperiment(c, toleranceDefined, tolerance, startTime, stopTimeDefined,
    /// stopTime)`.
    SetupExperiment {
        /// `toleranceDefined`.
        tolerance_defined: bool,
        /// `tolerance`.
        tolerance: f64,
        /// `startTime`.
        start: f64,
        /// `stopTimeDefined`.
        stop_defined: bool,
        /// `stopTime`.
        stop: f64,
    },
    /// `fmi2EnterInitializationMode(c)`.
    EnterInitializationMode,
    /// `fmi2ExitInitializationMode(c)`.
    ExitInitializationMode,
    /// `fmi2Terminate(c)`.
    Terminate,
    /// `fmi2Reset(c)`.
    Reset,
    /// `fmi2CancelStep(c)`.
    CancelStep,
    /// `fmi2GetReal(c, vr, nvr, value)`.
    GetReal {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a mut [f64]>,
    },
    /// `fmi2GetInteger(c, vr, nvr, value)`.
    GetInteger {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a mut [i32]>,
    },
    /// `fmi2GetBoolean(c, vr, nvr, value)`; `value` as the C `fmi2Boolean`s.
    GetBoolean {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a mut [i32]>,
    },
    /// `fmi2GetString(c, vr, nvr, value)`; each string the FMU returned is copied into
    /// `value` (`None`: it returned NULL).
    GetString {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a mut [Option<String>]>,
    },
    /// `fmi2SetReal(c, vr, nvr, value)`.
    SetReal {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a [f64]>,
    },
    /// `fmi2SetInteger(c, vr, nvr, value)`.
    SetInteger {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a [i32]>,
    },
    /// `fmi2SetBoolean(c, vr, nvr, value)`.
    SetBoolean {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a [i32]>,
    },
    /// `fmi2SetString(c, vr, nvr, value)`: entries NULL or strings.
    SetString {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `value`.
        value: Option<&'a [Option<&'a CStr>]>,
    },
    /// `fmi2GetFMUstate(c, FMUstate)`: `slot` NULL or a variable holding any value.
    GetFmuState {
        /// `FMUstate`.
        slot: Option<&'a mut fmi2FMUstate>,
    },
    /// `fmi2SetFMUstate(c, FMUstate)`.
    SetFmuState {
        /// `FMUstate`: any value.
        state: fmi2FMUstate,
    },
    /// `fmi2FreeFMUstate(c, FMUstate)`.
    FreeFmuState {
        /// `FMUstate`.
        slot: Option<&'a mut fmi2FMUstate>,
    },
    /// `fmi2SerializedFMUstateSize(c, FMUstate, size)`.
    SerializedFmuStateSize {
        /// `FMUstate`: any value.
        state: fmi2FMUstate,
        /// `size`.
        size: Option<&'a mut usize>,
    },
    /// `fmi2SerializeFMUstate(c, FMUstate, serializedState, size)`.
    SerializeFmuState {
        /// `FMUstate`: any value.
        state: fmi2FMUstate,
        /// `serializedState`.
        buffer: Option<&'a mut [u8]>,
        /// `size`.
        size: usize,
    },
    /// `fmi2DeSerializeFMUstate(c, serializedState, size, FMUstate)`.
    DeSerializeFmuState {
        /// `serializedState`.
        bytes: Option<&'a [u8]>,
        /// `size`.
        size: usize,
        /// `FMUstate`.
        slot: Option<&'a mut fmi2FMUstate>,
    },
    /// `fmi2GetDirectionalDerivative(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown,
    /// dvUnknown)`.
    GetDirectionalDerivative {
        /// `vUnknown_ref`.
        unknowns: Option<&'a [u32]>,
        /// `nUnknown`.
        n_unknown: usize,
        /// `vKnown_ref`.
        knowns: Option<&'a [u32]>,
        /// `nKnown`.
        n_known: usize,
        /// `dvKnown` (`nKnown` values).
        dv_known: Option<&'a [f64]>,
        /// `dvUnknown` (`nUnknown` values).
        dv_unknown: Option<&'a mut [f64]>,
    },
    /// `fmi2SetRealInputDerivatives(c, vr, nvr, order, value)`.
    SetRealInputDerivatives {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `order`.
        order: Option<&'a [i32]>,
        /// `value`.
        value: Option<&'a [f64]>,
    },
    /// `fmi2GetRealOutputDerivatives(c, vr, nvr, order, value)`.
    GetRealOutputDerivatives {
        /// `vr`.
        vr: Option<&'a [u32]>,
        /// `nvr`.
        nvr: usize,
        /// `order`.
        order: Option<&'a [i32]>,
        /// `value`.
        value: Option<&'a mut [f64]>,
    },
    /// `fmi2DoStep(c, currentCommunicationPoint, communicationStepSize,
    /// noSetFMUStatePriorToCurrentPoint)`.
    DoStep {
        /// `currentCommunicationPoint`.
        t: f64,
        /// `communicationStepSize`.
        h: f64,
        /// `noSetFMUStatePriorToCurrentPoint`.
        no_set_prior: bool,
    },
    /// `fmi2GetStatus(c, s, value)`; `value` as the C `fmi2Status`.
    GetStatus {
        /// `s`: any value.
        kind: fmi2StatusKind,
        /// `value`.
        value: Option<&'a mut u32>,
    },
    /// `fmi2GetRealStatus(c, s, value)`.
    GetRealStatus {
        /// `s`: any value.
        kind: fmi2StatusKind,
        /// `value`.
        value: Option<&'a mut f64>,
    },
    /// `fmi2GetIntegerStatus(c, s, value)`.
    GetIntegerStatus {
        /// `s`: any value.
        kind: fmi2StatusKind,
        /// `value`.
        value: Option<&'a mut i32>,
    },
    /// `fmi2GetBooleanStatus(c, s, value)`.
    GetBooleanStatus {
        /// `s`: any value.
        kind: fmi2StatusKind,
        /// `value`.
        value: Option<&'a mut i32>,
    },
    /// `fmi2GetStringStatus(c, s, value)`: the string returned is copied (`Some(None)`: NULL).
    GetStringStatus {
        /// `s`: any value.
        kind: fmi2StatusKind,
        /// `value`.
        value: Option<&'a mut Option<String>>,
    },
    /// `fmi2SetTime(c, time)` (Model Exchange).
    SetTime {
        /// `time`: any value (NaN, backwards, …).
        t: f64,
    },
    /// `fmi2SetContinuousStates(c, x, nx)` (Model Exchange).
    SetContinuousStates {
        /// `x`.
        x: Option<&'a [f64]>,
        /// `nx`.
        nx: usize,
    },
    /// `fmi2GetDerivatives(c, derivatives, nx)` (Model Exchange).
    GetDerivatives {
        /// `derivatives`.
        dx: Option<&'a mut [f64]>,
        /// `nx`.
        nx: usize,
    },
    /// `fmi2GetEventIndicators(c, eventIndicators, ni)` (Model Exchange).
    GetEventIndicators {
        /// `eventIndicators`.
        z: Option<&'a mut [f64]>,
        /// `ni`.
        ni: usize,
    },
    /// `fmi2GetContinuousStates(c, x, nx)` (Model Exchange).
    GetContinuousStates {
        /// `x`.
        x: Option<&'a mut [f64]>,
        /// `nx`.
        nx: usize,
    },
    /// `fmi2GetNominalsOfContinuousStates(c, x_nominal, nx)` (Model Exchange).
    GetNominalsOfContinuousStates {
        /// `x_nominal`.
        x: Option<&'a mut [f64]>,
        /// `nx`.
        nx: usize,
    },
    /// `fmi2CompletedIntegratorStep(c, noSetFMUStatePriorToCurrentPoint, enterEventMode,
    /// terminateSimulation)` (Model Exchange); the out-pointers as the C `fmi2Boolean`s.
    CompletedIntegratorStep {
        /// `noSetFMUStatePriorToCurrentPoint`.
        no_set_prior: bool,
        /// `enterEventMode`.
        enter_event_mode: Option<&'a mut i32>,
        /// `terminateSimulation`.
        terminate: Option<&'a mut i32>,
    },
    /// `fmi2EnterEventMode(c)` (Model Exchange).
    EnterEventMode,
    /// `fmi2NewDiscreteStates(c, fmi2eventInfo)` (Model Exchange).
    NewDiscreteStates {
        /// `fmi2eventInfo`.
        info: Option<&'a mut fmi2EventInfo>,
    },
    /// `fmi2EnterContinuousTimeMode(c)` (Model Exchange).
    EnterContinuousTimeMode,
}

impl Call<'_> {
    /// The FMI function's name, e.g. `fmi2GetReal`.
    pub fn function(&self) -> &'static str {
        match self {
            Call::SetDebugLogging { .. } => "fmi2SetDebugLogging",
            Call::SetupExperiment { .. } => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetReal { .. } => "fmi2GetReal",
            Call::GetInteger { .. } => "fmi2GetInteger",
            Call::GetBoolean { .. } => "fmi2GetBoolean",
            Call::GetString { .. } => "fmi2GetString",
            Call::SetReal { .. } => "fmi2SetReal",
            Call::SetInteger { .. } => "fmi2SetInteger",
            Call::SetBoolean { .. } => "fmi2SetBoolean",
            Call::SetString { .. } => "fmi2SetString",
            Call::GetFmuState { .. } => "fmi2GetFMUstate",
            Call::SetFmuState { .. } => "fmi2SetFMUstate",
            Call::FreeFmuState { .. } => "fmi2FreeFMUstate",
            Call::SerializedFmuStateSize { .. } => "fmi2SerializedFMUstateSize",
            Call::SerializeFmuState { .. } => "fmi2SerializeFMUstate",
            Call::DeSerializeFmuState { .. } => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative { .. } => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives { .. } => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives { .. } => "fmi2GetRealOutputDerivatives",
            Call::DoStep { .. } => "fmi2DoStep",
            Call::GetStatus { .. } => "fmi2GetStatus",
            Call::GetRealStatus { .. } => "fmi2GetRealStatus",
            Call::GetIntegerStatus { .. } => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus { .. } => "fmi2GetBooleanStatus",
            Call::GetStringStatus { .. } => "fmi2GetStringStatus",
            Call::SetTime { .. } => "fmi2SetTime",
            Call::SetContinuousStates { .. } => "fmi2SetContinuousStates",
            Call::GetDerivatives { .. } => "fmi2GetDerivatives",
            Call::GetEventIndicators { .. } => "fmi2GetEventIndicators",
            Call::GetContinuousStates { .. } => "fmi2GetContinuousStates",
            Call::GetNominalsOfContinuousStates { .. } => "fmi2GetNominalsOfContinuousStates",
            Call::CompletedIntegratorStep { .. } => "fmi2CompletedIntegratorStep",
            Call::EnterEventMode => "fmi2EnterEventMode",
            Call::NewDiscreteStates { .. } => "fmi2NewDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
        }
    }

    /// Whether this is one of the 10 Model Exchange functions ([`crate::FMI2_ME_FUNCTIONS`]),
    /// which only a library with [`crate::Library::has_model_exchange`] can execute.
    pub fn is_model_exchange(&self) -> bool {
        crate::FMI2_ME_FUNCTIONS.contains(&self.function())
    }
}
