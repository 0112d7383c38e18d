//! The generic bodies of the 34 FMI 2.0 functions, all safe code. The shims that
//! `export_cosim!` emits in each FMU crate forward here one to one, after turning every raw
//! argument into a typed value with the constructors of [`ffi`] (the instance as
//! `Option<&mut Instance<M>>`, arrays as [`Input`]/[`Output`], out-pointers as [`Out`],
//! strings as [`CStrArg`]/[`CStrs`], the callbacks as [`Callbacks`]).
//!
//! Every body that takes an instance runs through `dispatch`: handle check (`None`: not a
//! live instance of this FMU), poison check, call-sequence check against `state::allowed`,
//! then the body inside `catch_unwind`, then one mapping of the result to `fmi2Status` with
//! logging at the point of failure.
//!
//! The calls of every communication step (`fmi2GetReal`, `fmi2SetReal`, `fmi2DoStep`) run
//! through `dispatch_fast` instead: the same handle, poison and call-sequence checks, then a
//! straight path (inside `catch_unwind`) that accepts exactly the calls the general body
//! accepts without a report, with every per-value check (value reference, base type,
//! permission in the state, finiteness, min/max, the model's own rule) done in one pass
//! over precomputed tables; anything else, and every error, goes through `dispatch` and the
//! general body, which repeats all checks and reports as before.

pub use crate::model_exchange::*;

use std::ffi::c_char;
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind};

use model_description::{BaseType, VR_LIMIT, VarIndex, VarType, Variable};

use crate::ffi::{
    self, CStrArg, CStrs, Callbacks, Input, Out, Output, fmi2Boolean, fmi2CoSimulation,
    fmi2Component, fmi2Discard, fmi2Error, fmi2FMUstate, fmi2False, fmi2Integer,
    fmi2LastSuccessfulTime, fmi2OK, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String,
    fmi2Terminated, fmi2True, fmi2Type, fmi2ValueReference,
};
use crate::fmu_state;
use crate::instance::{Instance, Sim, base_name, instance_tag};
use crate::logger::{Category, Logger};
use crate::model::{CoSimModel, ModelError, Severity};
use crate::resource;
use crate::state::{Func, Interface, State, allowed, settable, settable_states};

/// Why a call failed, as reported by a body.
#[derive(Debug)]
pub(crate) enum CallError {
    /// `fmi2Error`; the instance goes to the Error state.
    Error(String),
    /// `fmi2Discard` from a status query (logged under logStatusDiscard when enabled).
    Discard(String),
    /// `fmi2Discard` from `fmi2DoStep`: always logged, the instance is in StepFailed.
    StepDiscarded(String),
}

pub(crate) type CallResult = Result<fmi2Status, CallError>;

pub(crate) fn error<T>(msg: impl Into<String>) -> Result<T, CallError> {
    Err(CallError::Error(msg.into()))
}

/// Relative tolerance of communication-point and stop-time checks:
/// `|t - expected| <= TIME_TOLERANCE * max(1, |t|)`.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// The absolute time tolerance at `t` (s): [`TIME_TOLERANCE`] relative to `max(1, |t|)`. The
/// one tolerance of every time comparison of the layer and the models (communication points,
/// stop time, Model Exchange's time floor, the models' events and stamps).
pub fn time_tolerance(t: f64) -> f64 {
    TIME_TOLERANCE * t.abs().max(1.0)
}

/// `a == b` within [`time_tolerance`] at `b`.
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= time_tolerance(b)
}

/// The message of a caught panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "unknown panic payload"
    }
}

/// Runs `body` on the instance the shim found behind the master's handle (`None`: NULL or
/// not a live instance of this FMU, see [`ffi::instance`]) with every check of the boundary.
///
/// The checks on the way in (handle, poisoning, call sequence) are a few loads and compares;
/// everything that reports a problem is out of line (`#[cold]`), so the successful call of a
/// Get/Set/DoStep is a short straight path. `body` and the reports run inside `catch_unwind`.
#[inline(always)]
pub(crate) fn dispatch<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    let outer = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = inst else {
            // No instance, hence no logger to report through.
            return fmi2Error;
        };
        if inst.poisoned
            && !matches!(
                func,
                Func::Reset | Func::FreeInstance | Func::SetDebugLogging
            )
        {
            return refuse_poisoned(inst, func);
        }
        if func
            .interface()
            .is_some_and(|interface| interface != inst.sim.interface)
        {
            return refuse_interface(inst, func);
        }
        if !allowed(func, inst.sim.state) {
            return refuse_sequence(inst, func);
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
            Ok(Ok(status)) => status,
            Ok(Err(e)) => report(inst, func, e),
            Err(payload) => report_panic(inst, func, payload.as_ref()),
        }
    }));
    outer.unwrap_or(fmi2Error)
}

/// What the straight path of a hot call ([`dispatch_fast`]) found, in one `u32`: the call's
/// status, or [`Straight::GENERAL`] to take the general path ([`dispatch`], which repeats
/// every check and names the problem). One integer, not an `Option<CallResult>`: the result
/// passes through `catch_unwind`'s memory, and an enum written in parts and read back whole
/// defeats the CPU's store forwarding (a stall of every successful step), where a store and
/// a load of the same width do not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(transparent)]
struct Straight(fmi2Status);

impl Straight {
    /// Not simply accepted: the general path decides (no `fmi2Status` has this value).
    const GENERAL: Straight = Straight(fmi2Status::MAX);

    /// `result`, reported (out of line, under its own `catch_unwind`) if it is an error.
    #[inline(always)]
    fn of<M: CoSimModel>(inst: &mut Instance<M>, func: Func, result: CallResult) -> Straight {
        Straight(match result {
            Ok(status) => status,
            Err(e) => report_guarded(inst, func, e),
        })
    }
}

/// [`dispatch`] with a straight path in front for the calls of every communication step
/// (Get/Set Real, DoStep): on a live, unpoisoned instance in a state that allows `func`,
/// `fast` runs inside `catch_unwind` on the already converted arguments `args`; when it says
/// [`Straight::GENERAL`] (a value reference, a value or a step size it does not simply
/// accept, or a NULL or misaligned array), nothing has been changed and the call goes the
/// general way, `general`: a call of the function's out-of-line general path (`#[cold]`,
/// through [`dispatch`], which repeats every check from the handle on and reports what it
/// finds; a Get may have written some values already, the general path writes the same ones
/// again, the models' getters being repeatable). `general` takes the arguments as scalars in
/// registers, so that the straight path needs no stack frame for it (a tail call). A model
/// error after the straight path's checks is reported by [`Straight::of`] and a panic by
/// [`report_panic_guarded`], both out of line under a `catch_unwind` of their own, so the
/// successful call carries no frame for them.
#[inline(always)]
fn dispatch_fast<M: CoSimModel, A>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    mut args: A,
    fast: impl FnOnce(&mut Instance<M>, &mut A) -> Straight,
    general: impl FnOnce(&mut Instance<M>, A) -> fmi2Status,
) -> fmi2Status {
    let Some(inst) = inst else {
        // No instance, hence no logger to report through.
        return fmi2Error;
    };
    #[cfg(not(feature = "layer-check-no-guard-or-state"))]
    if !inst.poisoned && allowed(func, inst.sim.state) {
        match catch_unwind(AssertUnwindSafe(|| fast(&mut *inst, &mut args))) {
            Ok(Straight::GENERAL) => {}
            Ok(Straight(status)) => return status,
            Err(payload) => return report_panic_guarded(inst, func, payload),
        }
    }
    // The layer-cost experiment only (docs/fmi-layer-cost.md): no guard, flag or state.
    #[cfg(feature = "layer-check-no-guard-or-state")]
    {
        let _ = (func, report_panic_guarded::<M>);
        match fast(&mut *inst, &mut args) {
            Straight::GENERAL => {}
            Straight(status) => return status,
        }
    }
    general(inst, args)
}

/// [`report`] for [`dispatch_fast`], under its own `catch_unwind` (as in [`dispatch`]).
#[cold]
#[inline(never)]
fn report_guarded<M: CoSimModel>(inst: &mut Instance<M>, func: Func, e: CallError) -> fmi2Status {
    catch_unwind(AssertUnwindSafe(|| report(inst, func, e))).unwrap_or(fmi2Error)
}

/// [`report_panic`] for [`dispatch_fast`], under its own `catch_unwind` (as in [`dispatch`]).
#[cold]
#[inline(never)]
fn report_panic_guarded<M: CoSimModel>(
    inst: &mut Instance<M>,
    func: Func,
    payload: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
    catch_unwind(AssertUnwindSafe(move || {
        report_panic(inst, func, payload.as_ref())
    }))
    .unwrap_or(fmi2Error)
}

#[cold]
#[inline(never)]
fn refuse_poisoned<M: CoSimModel>(inst: &mut Instance<M>, func: Func) -> fmi2Status {
    inst.logger.log(
        fmi2Error,
        Category::StatusError,
        &format!(
            "{}: the instance is unusable after an internal error; \
             call fmi2Reset or fmi2FreeInstance",
            func.name()
        ),
    );
    fmi2Error
}

#[cold]
#[inline(never)]
fn refuse_interface<M: CoSimModel>(inst: &mut Instance<M>, func: Func) -> fmi2Status {
    let (of, other) = match inst.sim.interface {
        Interface::CoSimulation => ("Model Exchange", "fmi2CoSimulation"),
        Interface::ModelExchange => ("Co-Simulation", "fmi2ModelExchange"),
    };
    inst.logger.log(
        fmi2Error,
        Category::StatusError,
        &format!(
            "{}: a {of} function, but this instance was instantiated as {other}",
            func.name()
        ),
    );
    inst.sim.state = State::Error;
    fmi2Error
}

#[cold]
#[inline(never)]
fn refuse_sequence<M: CoSimModel>(inst: &mut Instance<M>, func: Func) -> fmi2Status {
    inst.logger.log(
        fmi2Error,
        Category::StatusError,
        &format!(
            "{}: illegal call sequence (state {})",
            func.name(),
            inst.sim.state
        ),
    );
    inst.sim.state = State::Error;
    fmi2Error
}

/// Logs a refused call and returns its status (Error also moves the instance to Error).
#[cold]
#[inline(never)]
fn report<M: CoSimModel>(inst: &mut Instance<M>, func: Func, e: CallError) -> fmi2Status {
    let name = func.name();
    match e {
        CallError::Error(m) => {
            inst.logger
                .log(fmi2Error, Category::StatusError, &format!("{name}: {m}"));
            inst.sim.state = State::Error;
            fmi2Error
        }
        CallError::Discard(m) => {
            inst.logger.log(
                fmi2Discard,
                Category::StatusDiscard,
                &format!("{name}: {m}"),
            );
            fmi2Discard
        }
        CallError::StepDiscarded(m) => {
            // A failed step is always reported, like an error.
            inst.logger
                .log(fmi2Discard, Category::StatusError, &format!("{name}: {m}"));
            fmi2Discard
        }
    }
}

/// After a panic in `body`: the instance is poisoned (only Reset/FreeInstance work).
#[cold]
#[inline(never)]
fn report_panic<M: CoSimModel>(
    inst: &mut Instance<M>,
    func: Func,
    payload: &(dyn std::any::Any + Send),
) -> fmi2Status {
    inst.poisoned = true;
    inst.sim.state = State::Error;
    inst.logger.log(
        fmi2Error,
        Category::StatusError,
        &format!(
            "{}: internal error (panic: {}); the instance is unusable until fmi2Reset",
            func.name(),
            panic_message(payload)
        ),
    );
    fmi2Error
}

// ---------------------------------------------------------------------------------------
// Common functions
// ---------------------------------------------------------------------------------------

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`. `functions` is the master's callback struct, already copied (`None`:
/// NULL).
pub fn instantiate<M: CoSimModel>(
    instance_name: CStrArg<'_>,
    fmu_type: fmi2Type,
    fmu_guid: CStrArg<'_>,
    fmu_resource_location: CStrArg<'_>,
    functions: Option<Callbacks>,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let Some(functions) = functions else {
            return std::ptr::null_mut();
        };
        if functions.logger.is_none() {
            return std::ptr::null_mut();
        }
        let info = M::INFO;
        let name = instance_name.get().map(std::ffi::CStr::to_string_lossy);
        let placeholder = format!("{} (unnamed instance)", info.model_identifier);
        let shown = name
            .as_deref()
            .filter(|n| !n.is_empty())
            .unwrap_or(&placeholder);
        let mut logger = Logger::new(functions.logger, shown, logging_on != 0);
        let fail = |logger: &Logger, msg: String| {
            logger.log(
                fmi2Error,
                Category::StatusError,
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail(&logger, "instanceName must be a non-empty string".into());
        };
        let interface = match fmu_type {
            t if t == fmi2CoSimulation => Interface::CoSimulation,
            t if t == ffi::fmi2ModelExchange && info.model_exchange => Interface::ModelExchange,
            t if t == ffi::fmi2ModelExchange => {
                return fail(
                    &logger,
                    format!(
                        "{} supports Co-Simulation only, not fmi2ModelExchange",
                        info.model_identifier
                    ),
                );
            }
            _ => {
                return fail(&logger, format!("unknown fmuType {fmu_type}"));
            }
        };
        match fmu_guid.get().and_then(|g| g.to_str().ok()) {
            Some(g) if g == info.guid => {}
            Some(g) => {
                return fail(
                    &logger,
                    format!(
                        "GUID \"{g}\" does not match {} (expected \"{}\")",
                        info.model_identifier, info.guid
                    ),
                );
            }
            None => return fail(&logger, "fmuGUID is NULL or not UTF-8".into()),
        }
        let location = fmu_resource_location.get().and_then(|l| l.to_str().ok());
        let resource_dir = match location.map(resource::file_uri_to_path) {
            None => None,
            Some(Ok(p)) => Some(p),
            Some(Err(e)) => {
                // These FMUs need no resources: an unusable location is only a warning.
                logger.log(
                    ffi::fmi2Warning,
                    Category::StatusWarning,
                    &format!("fmi2Instantiate: ignoring fmuResourceLocation: {e}"),
                );
                None
            }
        };
        let sim = match Sim::<M>::new(interface) {
            Ok(s) => s,
            Err(m) => return fail(&logger, m),
        };
        logger = Logger::new(functions.logger, &name, logging_on != 0);
        logger.log(
            fmi2OK,
            Category::Events,
            &format!(
                "fmi2Instantiate: {} instance \"{name}\" created for {interface} (resources: {})",
                info.model_identifier,
                resource_dir.as_deref().unwrap_or("none")
            ),
        );
        let inst = Instance {
            tag: instance_tag::<M>(),
            logger,
            resource_dir,
            poisoned: false,
            sim,
            fmu_states: Vec::new(),
        };
        ffi::into_handle(Box::new(inst))
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: frees the instance and every FMU state it handed out. NULL (or
/// anything that is not a live instance of this FMU: `inst` is `None`) is a no-op.
pub fn free_instance<M: CoSimModel>(inst: Option<Box<Instance<M>>>) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = inst else {
            return;
        };
        inst.logger
            .log(fmi2OK, Category::Events, "fmi2FreeInstance");
        // The FMU states are owned by the instance and go with it.
        ffi::release_instance(inst);
    }));
}

/// `fmi2SetDebugLogging`.
pub fn set_debug_logging<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    logging_on: fmi2Boolean,
    categories: CStrs<'_>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let n = categories.len();
        let Ok(entries) = categories.get() else {
            return error(format!("categories is NULL but nCategories = {n}"));
        };
        let mut names = Vec::with_capacity(n);
        for (i, entry) in entries.enumerate() {
            match entry.and_then(|s| s.to_str().ok()) {
                Some(s) => names.push(s),
                None => return error(format!("categories[{i}] is NULL or not UTF-8")),
            }
        }
        inst.logger
            .set_debug_logging(logging_on != 0, &names)
            .map_err(CallError::Error)?;
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SetDebugLogging, body)
}

/// `fmi2SetupExperiment`.
pub fn setup_experiment<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        if !start_time.is_finite() {
            return error(format!("startTime = {start_time:?} is not finite"));
        }
        let tolerance = if tolerance_defined != 0 {
            if !(tolerance.is_finite() && tolerance > 0.0) {
                return error(format!("tolerance = {tolerance:?} must be finite and > 0"));
            }
            Some(tolerance)
        } else {
            None
        };
        let stop = if stop_time_defined != 0 {
            if !stop_time.is_finite() || stop_time < start_time {
                return error(format!(
                    "stopTime = {stop_time:?} must be finite and >= startTime = {start_time:?}"
                ));
            }
            Some(stop_time)
        } else {
            None
        };
        let sim = &mut inst.sim;
        sim.start_time = start_time;
        sim.time = start_time;
        sim.time_floor = start_time;
        sim.last_successful_time = start_time;
        sim.stop_time = stop;
        sim.tolerance = tolerance;
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SetupExperiment, body)
}

/// `fmi2EnterInitializationMode`.
pub fn enter_initialization_mode<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        match sim.model.enter_initialization(sim.start_time) {
            Ok(()) => {}
            Err(ModelError::Error(m) | ModelError::Discard(m)) => return error(m),
        }
        inst.sim.state = State::InitializationMode;
        inst.logger
            .log(fmi2OK, Category::Events, "fmi2EnterInitializationMode");
        Ok(fmi2OK)
    };
    dispatch(inst, Func::EnterInitializationMode, body)
}

/// `fmi2ExitInitializationMode`: validates the parameters (through the model) and computes
/// the initial state.
pub fn exit_initialization_mode<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        match sim.model.exit_initialization(sim.start_time) {
            Ok(()) => {}
            Err(ModelError::Error(m) | ModelError::Discard(m)) => return error(m),
        }
        sim.time = sim.start_time;
        sim.time_floor = sim.start_time;
        sim.last_successful_time = sim.start_time;
        sim.terminated = false;
        // §3.2.3: Model Exchange continues in Event Mode (the initial event iteration).
        sim.state = match sim.interface {
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
        inst.logger
            .log(fmi2OK, Category::Events, "fmi2ExitInitializationMode");
        Ok(fmi2OK)
    };
    dispatch(inst, Func::ExitInitializationMode, body)
}

/// `fmi2Terminate`.
pub fn terminate<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.sim.state = State::Terminated;
        inst.logger.log(fmi2OK, Category::Events, "fmi2Terminate");
        Ok(fmi2OK)
    };
    dispatch(inst, Func::Terminate, body)
}

/// `fmi2Reset`: back to Instantiated with every start value, as if just instantiated
/// (name, logger and logging switches are kept).
pub fn reset<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.sim = Sim::new(inst.sim.interface).map_err(CallError::Error)?;
        inst.poisoned = false;
        inst.logger.log(fmi2OK, Category::Events, "fmi2Reset");
        Ok(fmi2OK)
    };
    dispatch(inst, Func::Reset, body)
}

// ---------------------------------------------------------------------------------------
// Get / Set
// ---------------------------------------------------------------------------------------

/// The constant-time variable index of `M`, built at compile time from `M::INFO.variables`
/// (a value reference `>= VR_LIMIT` or one shared within a base type is a compile error of
/// the FMU crate).
struct Index<M>(PhantomData<M>);

impl<M: CoSimModel> Index<M> {
    const VARIABLES: &'static VarIndex = &VarIndex::new(M::INFO.variables);
    const REAL_SLOTS: &'static [RealSlot; VR_LIMIT] = &real_slots(M::INFO.variables);
}

/// What accepting one value of `fmi2SetReal` needs to know of its variable, precomputed at
/// compile time: the states in which it may be set (a mask of `State::bit`s, from
/// `settable`; 0 for a value reference that is no Real variable) and its range (`min`/`max`,
/// clamped to the finite numbers, `f64::MIN..=f64::MAX` when absent, so that the two
/// comparisons `min <= x <= max` also refuse NaN and ±∞: the finiteness check costs nothing
/// extra). A value passes exactly when `check_set` with `check_real` would accept it;
/// anything else goes the way that names the problem.
#[derive(Debug, Clone, Copy)]
struct RealSlot {
    states: u16,
    min: f64,
    max: f64,
}

/// The smallest `f64` greater than the finite `x` (`f64::next_up`, written out for a `const`
/// context on older compilers).
const fn next_up(x: f64) -> f64 {
    let bits = x.to_bits();
    if x == 0.0 {
        f64::from_bits(1)
    } else if bits >> 63 == 0 {
        f64::from_bits(bits + 1)
    } else {
        f64::from_bits(bits - 1)
    }
}

const fn real_slots(variables: &'static [Variable]) -> [RealSlot; VR_LIMIT] {
    let mut slots = [RealSlot {
        states: 0,
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
    }; VR_LIMIT];
    let mut i = 0;
    while i < variables.len() {
        let v = &variables[i];
        if let VarType::Real {
            min,
            max,
            min_exclusive,
            ..
        } = v.ty
        {
            // In range: `VarIndex::new` rejects value references >= VR_LIMIT at compile time
            // (and an out-of-range index here is a compile error too).
            slots[v.value_reference as usize] = RealSlot {
                states: settable_states(v),
                // A strict bound `x > m` is `x >= next_up(m)`.
                min: match min {
                    Some(m) if min_exclusive => next_up(m),
                    // (a NaN bound stays NaN and refuses every value, as in `check_real`)
                    Some(m) if m.is_nan() || m > f64::MIN => m,
                    _ => f64::MIN,
                },
                max: match max {
                    Some(m) if m.is_nan() || m < f64::MAX => m,
                    _ => f64::MAX,
                },
            };
        }
        i += 1;
    }
    slots
}

/// True if every `(vr, x)` is a Real variable settable in `state` with `x` finite and in
/// range, and the model accepts it: the successful `fmi2SetReal` without the per-variable
/// lookups of the general path (which reports what is wrong when this says false).
#[inline(always)]
#[cfg_attr(feature = "layer-check-no-value-checks", allow(dead_code))]
fn real_values_ok<M: CoSimModel>(
    model: &M,
    state: State,
    vrs: &[fmi2ValueReference],
    values: &[f64],
) -> bool {
    let bit = state.bit();
    let slots = Index::<M>::REAL_SLOTS;
    vrs.iter().zip(values).all(|(&vr, &x)| {
        slots.get(vr as usize).is_some_and(|slot| {
            // `min`/`max` are finite (or NaN): together they also refuse NaN and ±∞.
            slot.states & bit != 0
                && x >= slot.min
                && x <= slot.max
                && model.check_real(vr, x).is_ok()
        })
    })
}

/// The variable with value reference `vr` and base type `base`, or a message naming both.
///
/// Constant time on success (every value of every Get/Set call comes through here); only
/// the error message, built out of line, searches the table.
#[inline(always)]
fn lookup<M: CoSimModel>(vr: u32, base: BaseType) -> Result<&'static Variable, CallError> {
    match Index::<M>::VARIABLES.get(vr, base) {
        Some(v) => Ok(v),
        None => Err(lookup_error::<M>(vr, base)),
    }
}

/// Why `vr` names no `base` variable of `M`.
#[cold]
#[inline(never)]
fn lookup_error<M: CoSimModel>(vr: u32, base: BaseType) -> CallError {
    let info = M::INFO;
    let other = info.variables.iter().find(|v| v.value_reference == vr);
    CallError::Error(match other {
        Some(v) => format!(
            "value reference {vr} is the {} variable '{}', not {} {} variable",
            base_name(v.ty.base_type()),
            v.name,
            if base == BaseType::Integer { "an" } else { "a" },
            base_name(base)
        ),
        None => format!(
            "unknown value reference {vr}: {} has no {} variable with it",
            info.model_identifier,
            base_name(base)
        ),
    })
}

/// Shared body of the four Get functions: checks every value reference first, then writes
/// the values (non-finite Reals are refused, never returned).
fn get_values<M: CoSimModel, T: Copy>(
    inst: &mut Instance<M>,
    base: BaseType,
    vrs: &[fmi2ValueReference],
    out: &mut [T],
    get: impl Fn(&mut M, u32) -> Option<T>,
    finite: impl Fn(&T) -> bool,
) -> CallResult {
    for &vr in vrs {
        lookup::<M>(vr, base)?;
    }
    for (o, &vr) in out.iter_mut().zip(vrs) {
        let Some(v) = get(&mut inst.sim.model, vr) else {
            return error(format!(
                "internal error: the model does not implement vr {vr}"
            ));
        };
        if !finite(&v) {
            return error(format!(
                "variable '{}' (vr {vr}) is not finite (overflow for the current inputs and \
                 state); no value is returned",
                lookup::<M>(vr, base)?.name
            ));
        }
        *o = v;
    }
    Ok(fmi2OK)
}

/// Checks that `value` may be written to `v` in `state`; the message names the variable.
#[inline(always)]
fn check_set<T: std::fmt::Debug>(
    v: &Variable,
    state: State,
    value: T,
    valid: impl FnOnce(&Variable) -> Result<(), String>,
) -> Result<(), CallError> {
    if let Err(why) = settable(v, state) {
        return Err(not_settable(v, state, why));
    }
    valid(v).map_err(|why| rejected(v, value, why))
}

#[cold]
#[inline(never)]
fn not_settable(v: &Variable, state: State, why: &str) -> CallError {
    CallError::Error(format!(
        "cannot set '{}' (vr {}) in state {state}: {why}",
        v.name, v.value_reference
    ))
}

#[cold]
#[inline(never)]
fn rejected<T: std::fmt::Debug>(v: &Variable, value: T, why: String) -> CallError {
    CallError::Error(format!(
        "'{}' (vr {}) = {value:?} rejected: {why}",
        v.name, v.value_reference
    ))
}

/// `x` is finite and within `ty`'s `min`/`max`; the reason otherwise.
#[inline(always)]
fn check_real(ty: &VarType, x: f64) -> Result<(), String> {
    let (min, max, exclusive) = match *ty {
        VarType::Real {
            min,
            max,
            min_exclusive,
            ..
        } => (min, max, min_exclusive),
        _ => (None, None, false),
    };
    let above_min = |m: f64| if exclusive { x > m } else { x >= m };
    let in_range = x.is_finite() && min.is_none_or(above_min) && max.is_none_or(|m| x <= m);
    if in_range {
        Ok(())
    } else {
        Err(real_out_of_range(x, min, max, exclusive))
    }
}

#[cold]
#[inline(never)]
fn real_out_of_range(x: f64, min: Option<f64>, max: Option<f64>, exclusive: bool) -> String {
    if !x.is_finite() {
        return "not a finite number".into();
    }
    if let Some(min) = min.filter(|&m| x < m) {
        return format!("below min = {min:?}");
    }
    // At a strict bound itself.
    if exclusive && let Some(min) = min.filter(|&m| x <= m) {
        return format!("must be > {min}");
    }
    match max.filter(|&m| x > m) {
        Some(max) => format!("above max = {max:?}"),
        None => "internal error: value in range".into(),
    }
}

/// `x` is within the Integer variable's `min`/`max` (an out-of-range message repeats the
/// variable's description, which lists what the values of a switch mean), or a declared item
/// of its Enumeration type; the reason otherwise.
fn check_integer<M: CoSimModel>(v: &Variable, x: i32) -> Result<(), String> {
    match v.ty {
        VarType::Integer { min, max, .. } => {
            let bound = match (min.filter(|&m| x < m), max.filter(|&m| x > m)) {
                (Some(min), _) => format!("below min = {min}"),
                (None, Some(max)) => format!("above max = {max}"),
                (None, None) => return Ok(()),
            };
            Err(format!("{bound} ({})", v.description))
        }
        VarType::Enumeration { declared_type, .. } => match M::INFO.enum_type(declared_type) {
            Some(t) if t.contains(x) => Ok(()),
            Some(t) => {
                let items: Vec<String> = t
                    .items
                    .iter()
                    .map(|i| format!("{} = {}", i.value, i.name))
                    .collect();
                Err(format!(
                    "not an item of {declared_type} ({})",
                    items.join(", ")
                ))
            }
            None => Err(format!(
                "internal error: unknown enumeration type {declared_type}"
            )),
        },
        _ => Ok(()),
    }
}

/// The value rules of `fmi2SetReal` for the Real variable `v` of `M`: finite, within `v`'s
/// `min`/`max`, then the model's own rule ([`CoSimModel::check_real`]). `Err` says which rule
/// `x` breaks (e.g. `below min = 0.0`, `must be > 0`).
///
/// The one implementation of these rules: `fmi2SetReal` (its general path; the fast path
/// `real_values_ok` is a precomputed form of the same test, checked equal by a unit test) and
/// the restore of a serialized FMU state ([`check_settable_values`]) both call it.
pub fn check_real_value<M: CoSimModel>(model: &M, v: &Variable, x: f64) -> Result<(), String> {
    check_real(&v.ty, x).and_then(|()| model.check_real(v.value_reference, x))
}

/// The value rules of `fmi2SetInteger` for the Integer or Enumeration variable `v` of `M`:
/// within `v`'s `min`/`max` (or a declared item), then the model's own rule
/// ([`CoSimModel::check_integer`]). Called by `fmi2SetInteger` and [`check_settable_values`].
pub fn check_integer_value<M: CoSimModel>(model: &M, v: &Variable, x: i32) -> Result<(), String> {
    check_integer::<M>(v, x).and_then(|()| model.check_integer(v.value_reference, x))
}

/// Checks the current value of every variable of `M` that `fmi2Set*` can write (inputs and
/// non-calculated parameters: those settable in some state,
/// [`fmu_state::stored_variables`]) with the very functions the Set path uses
/// ([`check_real_value`], [`check_integer_value`]; Booleans take any value). Values are read
/// with the model's getters. `Err` is the refusal message naming the variable, its
/// value reference, the value and the rule.
///
/// A model can check a parameter set of its own with it (the controller's
/// `Params::check_values`); restoring an FMU state applies the same checks to each value it
/// reads (`fmu_state::deserialize`).
pub fn check_settable_values<M: CoSimModel>(model: &mut M) -> Result<(), String> {
    for v in fmu_state::stored_variables::<M>() {
        let vr = v.value_reference;
        let missing = || {
            format!(
                "internal error: the model does not implement '{}' (vr {vr})",
                v.name
            )
        };
        match v.ty.base_type() {
            BaseType::Real => {
                let x = model.get_real(vr).ok_or_else(missing)?;
                check_real_value(model, v, x).map_err(|why| rejection(v, x, &why))?;
            }
            BaseType::Integer => {
                let x = model.get_integer(vr).ok_or_else(missing)?;
                check_integer_value(model, v, x).map_err(|why| rejection(v, x, &why))?;
            }
            BaseType::Boolean | BaseType::String => {}
        }
    }
    Ok(())
}

/// The message for a value `x` of the settable variable `v` that the Set functions refuse
/// for the reason `why`, e.g. `k = -1.0 (vr 3) rejected: below min = 0.0` (the part from
/// `rejected:` on is what `fmi2SetReal` reports for that value).
pub(crate) fn rejection(v: &Variable, x: impl std::fmt::Debug, why: &str) -> String {
    format!(
        "{} = {x:?} (vr {}) rejected: {why}",
        v.name, v.value_reference
    )
}

/// How a Set function validates its values: `value` checks one value of a variable (the
/// generic rules of its type and the model's own, [`check_real_value`] /
/// [`check_integer_value`]), and `all` is the fast test of the whole call that, when it says
/// yes, stands for it (`real_values_ok`; `|_, _, _, _| false` where there is none).
struct SetChecks<V, A> {
    value: V,
    all: A,
}

/// Shared body of the Set functions: validates every (vr, value) pair first, so a rejected
/// call stores nothing, then writes them in order.
fn set_values<M: CoSimModel, T: Copy + std::fmt::Debug>(
    inst: &mut Instance<M>,
    base: BaseType,
    (vrs, values): (&[fmi2ValueReference], &[T]),
    checks: SetChecks<
        impl Fn(&M, &Variable, T) -> Result<(), String>,
        impl Fn(&M, State, &[fmi2ValueReference], &[T]) -> bool,
    >,
    set: impl Fn(&mut M, u32, T) -> Option<()>,
) -> CallResult {
    let SetChecks {
        value: valid,
        all: all_ok,
    } = checks;
    let state = inst.sim.state;
    if !all_ok(&inst.sim.model, state, vrs, values) {
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = lookup::<M>(vr, base)?;
            check_set(v, state, x, |v| valid(&inst.sim.model, v, x))?;
        }
    }
    for (&vr, &x) in vrs.iter().zip(values) {
        if set(&mut inst.sim.model, vr, x).is_none() {
            return not_implemented(vr);
        }
    }
    Ok(fmi2OK)
}

/// The value references and values of a Get/Set call, or the message for a NULL array with
/// `nvr > 0` (the value-reference array is checked first).
#[inline(always)]
fn arrays<V, W>(
    vrs: Input<'_, fmi2ValueReference>,
    values: V,
    get: impl FnOnce(V) -> Result<W, ffi::NullArgument>,
) -> Result<(&[fmi2ValueReference], W), CallError> {
    checked_arrays(vrs, values, get).map_err(NullArray::into_error)
}

/// Which array of a Get/Set call is NULL (with `nvr > 0`), and `nvr`: what
/// [`checked_arrays`] reports without formatting, so that the straight path carries no
/// message.
#[derive(Debug, Clone, Copy)]
enum NullArray {
    Vr(usize),
    Value(usize),
}

impl NullArray {
    #[cold]
    #[inline(never)]
    fn into_error(self) -> CallError {
        CallError::Error(match self {
            NullArray::Vr(nvr) => format!("vr is NULL but nvr = {nvr}"),
            NullArray::Value(nvr) => format!("value is NULL but nvr = {nvr}"),
        })
    }
}

/// [`arrays`] with the problem as a [`NullArray`].
#[inline(always)]
fn checked_arrays<V, W>(
    vrs: Input<'_, fmi2ValueReference>,
    values: V,
    get: impl FnOnce(V) -> Result<W, ffi::NullArgument>,
) -> Result<(&[fmi2ValueReference], W), NullArray> {
    let nvr = vrs.len();
    match (vrs.get(), get(values)) {
        (Ok(a), Ok(b)) => Ok((a, b)),
        (Err(_), _) => Err(NullArray::Vr(nvr)),
        (_, Err(_)) => Err(NullArray::Value(nvr)),
    }
}

/// `fmi2GetReal`.
pub fn get_real<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Output<'_, fmi2Real>,
) -> fmi2Status {
    type Args<'a> = (Input<'a, fmi2ValueReference>, Output<'a, fmi2Real>);
    let fast = |inst: &mut Instance<M>, (vr, value): &mut Args<'_>| {
        let (Some(vrs), Some(out)) = (vr.get_aligned(), value.get_aligned_mut()) else {
            return Straight::GENERAL;
        };
        match get_reals_fast(&mut inst.sim.model, vrs, out) {
            true => Straight(fmi2OK),
            false => Straight::GENERAL,
        }
    };
    let general = |inst: &mut Instance<M>, (vr, value): Args<'_>| get_real_general(inst, vr, value);
    dispatch_fast(inst, Func::GetReal, (vr, value), fast, general)
}

/// The general path of `fmi2GetReal` (see [`dispatch_fast`]).
#[cold]
#[inline(never)]
fn get_real_general<M: CoSimModel>(
    inst: &mut Instance<M>,
    vr: Input<'_, fmi2ValueReference>,
    value: Output<'_, fmi2Real>,
) -> fmi2Status {
    dispatch(Some(inst), Func::GetReal, |inst| {
        let (vrs, out) = arrays(vr, value, Output::get)?;
        get_values(inst, BaseType::Real, vrs, out, M::get_real, |x| {
            x.is_finite()
        })
    })
}

/// The successful `fmi2GetReal` of [`get_values`] without its reports, in one pass: true if
/// every value reference names a Real variable (the model's getter answers `Some` exactly for
/// those: `VariableAccess` requires it and `declare_variables!` generates the getter from the
/// Real rows of the table; the conformance oracle's wrong-type and unknown value references
/// check it through the ABI) and every value is finite (then all are in `out`); false leaves the rest to the
/// general path, which looks every value reference up, repeats the Get (the models' getters
/// give the same value again; values written here before the problem are overwritten or,
/// on an error, unspecified as FMI 2.0 allows) and reports the first problem.
#[inline(always)]
fn get_reals_fast<M: CoSimModel>(
    model: &mut M,
    vrs: &[fmi2ValueReference],
    out: &mut [f64],
) -> bool {
    for (o, &vr) in out.iter_mut().zip(vrs) {
        match model.get_real(vr) {
            #[cfg(not(feature = "layer-check-no-value-checks"))]
            Some(v) if v.is_finite() => *o = v,
            #[cfg(feature = "layer-check-no-value-checks")]
            Some(v) => *o = v,
            _ => return false,
        }
    }
    true
}

/// `fmi2GetInteger` (Integer and Enumeration variables).
pub fn get_integer<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Output<'_, fmi2Integer>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (vrs, out) = arrays(vr, value, Output::get)?;
        get_values(inst, BaseType::Integer, vrs, out, M::get_integer, |_| true)
    };
    dispatch(inst, Func::GetInteger, body)
}

/// `fmi2GetBoolean`.
pub fn get_boolean<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Output<'_, fmi2Boolean>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (vrs, out) = arrays(vr, value, Output::get)?;
        let get = |m: &mut M, vr| {
            m.get_boolean(vr)
                .map(|b| if b { fmi2True } else { fmi2False })
        };
        get_values(inst, BaseType::Boolean, vrs, out, get, |_| true)
    };
    dispatch(inst, Func::GetBoolean, body)
}

/// `fmi2GetString`: these FMUs have no String variables, so any `nvr > 0` names an unknown
/// value reference.
pub fn get_string<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Output<'_, fmi2String>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (vrs, out) = arrays(vr, value, Output::get)?;
        get_values(inst, BaseType::String, vrs, out, |_, _| None, |_| true)
    };
    dispatch(inst, Func::GetString, body)
}

/// `fmi2SetReal`.
pub fn set_real<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Input<'_, fmi2Real>,
) -> fmi2Status {
    type Args<'a> = (Input<'a, fmi2ValueReference>, Input<'a, fmi2Real>);
    let fast = |inst: &mut Instance<M>, &mut (vr, value): &mut Args<'_>| {
        let (Some(vrs), Some(vals)) = (vr.get_aligned(), value.get_aligned()) else {
            return Straight::GENERAL;
        };
        let sim = &mut inst.sim;
        #[cfg(not(feature = "layer-check-no-value-checks"))]
        if !real_values_ok(&sim.model, sim.state, vrs, vals) {
            return Straight::GENERAL;
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            // `None` (the model does not store a variable of its table, a bug) is reported by
            // the general path; the values before it are stored, as there.
            if sim.model.set_real(vr, x).is_none() {
                return Straight::GENERAL;
            }
        }
        Straight(fmi2OK)
    };
    let general = |inst: &mut Instance<M>, (vr, value): Args<'_>| set_real_general(inst, vr, value);
    dispatch_fast(inst, Func::SetReal, (vr, value), fast, general)
}

/// The general path of `fmi2SetReal` (see [`dispatch_fast`]).
#[cold]
#[inline(never)]
fn set_real_general<M: CoSimModel>(
    inst: &mut Instance<M>,
    vr: Input<'_, fmi2ValueReference>,
    value: Input<'_, fmi2Real>,
) -> fmi2Status {
    dispatch(Some(inst), Func::SetReal, |inst| {
        let (vrs, vals) = arrays(vr, value, Input::get)?;
        let checks = SetChecks {
            value: check_real_value::<M>,
            all: real_values_ok::<M>,
        };
        set_values(inst, BaseType::Real, (vrs, vals), checks, M::set_real)
    })
}

/// The error of a Set whose model does not store a variable of its own table (a bug).
#[cold]
#[inline(never)]
fn not_implemented(vr: u32) -> CallResult {
    error(format!(
        "internal error: the model does not implement vr {vr}"
    ))
}

/// `fmi2SetInteger` (Integer and Enumeration variables).
pub fn set_integer<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Input<'_, fmi2Integer>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (vrs, vals) = arrays(vr, value, Input::get)?;
        let checks = SetChecks {
            value: check_integer_value::<M>,
            all: |_: &M, _, _: &[u32], _: &[i32]| false,
        };
        set_values(inst, BaseType::Integer, (vrs, vals), checks, M::set_integer)
    };
    dispatch(inst, Func::SetInteger, body)
}

/// `fmi2SetBoolean`: 0 is false, any other value true (C convention).
pub fn set_boolean<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Input<'_, fmi2Boolean>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (vrs, vals) = arrays(vr, value, Input::get)?;
        let set = |m: &mut M, vr, b: fmi2Boolean| m.set_boolean(vr, b != 0);
        let checks = SetChecks {
            value: |_: &M, _: &Variable, _| Ok(()),
            all: |_: &M, _, _: &[u32], _: &[fmi2Boolean]| false,
        };
        set_values(inst, BaseType::Boolean, (vrs, vals), checks, set)
    };
    dispatch(inst, Func::SetBoolean, body)
}

/// `fmi2SetString`: no String variables exist, so any `nvr > 0` is an unknown reference.
pub fn set_string<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi2ValueReference>,
    value: Input<'_, fmi2String>,
) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        let (vrs, _) = arrays(vr, value, Input::get)?;
        for &vr in vrs {
            lookup::<M>(vr, BaseType::String)?;
        }
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SetString, body)
}

// ---------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------

/// Where the FMU state `s` is in this instance's registry, or an error if `s` is not one of
/// this instance's live FMU states. Only its address is compared: `s` is never dereferenced.
fn own_state<M>(inst: &Instance<M>, s: fmi2FMUstate) -> Result<usize, CallError> {
    let p = s.cast_const().cast::<Sim<M>>();
    match inst.fmu_states.iter().position(|b| std::ptr::eq(&**b, p)) {
        Some(i) => Ok(i),
        None => error(format!("{s:p} is not a live FMU state of this instance")),
    }
}

/// Stores `sim` into `*slot`: overwrites the state already there if it is one of ours,
/// allocates and registers a new one if `*slot` is NULL.
fn store_state<M: CoSimModel>(
    inst: &mut Instance<M>,
    slot: &mut fmi2FMUstate,
    sim: Sim<M>,
) -> CallResult {
    if slot.is_null() {
        let mut b = Box::new(sim);
        // The master gets the address only; the instance keeps the box.
        let p: *mut Sim<M> = &mut *b;
        inst.fmu_states.push(b);
        *slot = p.cast();
    } else {
        let i = own_state(inst, *slot)?;
        *inst.fmu_states[i] = sim;
    }
    Ok(fmi2OK)
}

/// `fmi2GetFMUstate`.
pub fn get_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: Out<'_, fmi2FMUstate>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let Some(slot) = state.get() else {
            return error("FMUstate is NULL");
        };
        let snapshot = inst.sim.clone();
        store_state(inst, slot, snapshot)
    };
    dispatch(inst, Func::GetFMUstate, body)
}

/// `fmi2SetFMUstate`: restores everything, the lifecycle state included.
pub fn set_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let i = own_state(inst, state)?;
        inst.sim = (*inst.fmu_states[i]).clone();
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SetFMUstate, body)
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; `*state == NULL` is a no-op.
pub fn free_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: Out<'_, fmi2FMUstate>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let Some(slot) = state.get() else {
            return error("FMUstate is NULL");
        };
        if slot.is_null() {
            return Ok(fmi2OK);
        }
        let i = own_state(inst, *slot)?;
        drop(inst.fmu_states.remove(i));
        *slot = std::ptr::null_mut();
        Ok(fmi2OK)
    };
    dispatch(inst, Func::FreeFMUstate, body)
}

/// `fmi2SerializedFMUstateSize`: the exact size `fmi2SerializeFMUstate` writes.
pub fn serialized_fmu_state_size<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: fmi2FMUstate,
    size: Out<'_, usize>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let i = own_state(inst, state)?;
        let Some(size) = size.get() else {
            return error("size is NULL");
        };
        *size = fmu_state::serialize(&inst.fmu_states[i]).len();
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SerializedFMUstateSize, body)
}

/// `fmi2SerializeFMUstate`: `size` must be exactly `fmi2SerializedFMUstateSize`.
pub fn serialize_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: fmi2FMUstate,
    bytes: Output<'_, u8>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let i = own_state(inst, state)?;
        let data = fmu_state::serialize(&inst.fmu_states[i]);
        let size = bytes.len();
        if size != data.len() {
            return error(format!(
                "size = {size} but the serialized FMU state has {} bytes \
                 (fmi2SerializedFMUstateSize)",
                data.len()
            ));
        }
        let Ok(out) = bytes.get() else {
            return error("serializedState is NULL");
        };
        out.copy_from_slice(&data);
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SerializeFMUstate, body)
}

/// `fmi2DeSerializeFMUstate`: validates the bytes (magic, version, GUID, length, checksum,
/// every field) before anything is stored.
pub fn de_serialize_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    bytes: Input<'_, u8>,
    state: Out<'_, fmi2FMUstate>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let Ok(data) = bytes.get() else {
            return error("serializedState is NULL");
        };
        let Some(slot) = state.get() else {
            return error("FMUstate is NULL");
        };
        let sim = fmu_state::deserialize::<M>(data)
            .map_err(|e| CallError::Error(format!("invalid serialized FMU state: {e}")))?;
        if sim.interface != inst.sim.interface {
            return error(format!(
                "invalid serialized FMU state: it was taken from a {} instance, this one is {}",
                sim.interface, inst.sim.interface
            ));
        }
        store_state(inst, slot, sim)
    };
    dispatch(inst, Func::DeSerializeFMUstate, body)
}

// ---------------------------------------------------------------------------------------
// Unsupported optional functions
// ---------------------------------------------------------------------------------------

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
pub fn get_directional_derivative<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body =
        |_: &mut Instance<M>| error("not supported (providesDirectionalDerivative=\"false\")");
    dispatch(inst, Func::GetDirectionalDerivative, body)
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs="false"`).
pub fn set_real_input_derivatives<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |_: &mut Instance<M>| error("not supported (canInterpolateInputs=\"false\")");
    dispatch(inst, Func::SetRealInputDerivatives, body)
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder="0"`).
pub fn get_real_output_derivatives<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |_: &mut Instance<M>| error("not supported (maxOutputDerivativeOrder=\"0\")");
    dispatch(inst, Func::GetRealOutputDerivatives, body)
}

/// `fmi2CancelStep`: legal only while a step is in progress, which never happens here
/// (steps are synchronous), so the call-sequence check always rejects it.
pub fn cancel_step<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        error("no asynchronous step to cancel (canRunAsynchronuously=\"false\")")
    };
    dispatch(inst, Func::CancelStep, body)
}

// ---------------------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------------------

/// `fmi2DoStep`: integrates `[t, t + h]` with the inputs held.
///
/// Checks: `t` is the current communication point within [`TIME_TOLERANCE`] (the master's
/// `t` is then adopted, so time never accumulates round-off), `h > 0` and finite, and
/// `t + h <= stopTime` (same tolerance) when a stop time was defined.
pub fn do_step<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    // The straight path: the three checks of `body` as plain comparisons (each false for
    // NaN, so anything they do not accept goes to `body`, which names it), then the step.
    let fast = |inst: &mut Instance<M>, (): &mut ()| {
        let sim = &mut inst.sim;
        let on_time = t.abs() < f64::INFINITY && (t - sim.time).abs() <= time_tolerance(t);
        let step_ok = h > 0.0 && h < f64::INFINITY;
        let before_stop = match sim.stop_time {
            None => true,
            Some(s) => t + h <= s + time_tolerance(s),
        };
        #[cfg(not(feature = "layer-check-no-step-checks"))]
        if !(on_time && step_ok && before_stop) {
            return Straight::GENERAL;
        }
        #[cfg(feature = "layer-check-no-step-checks")]
        let _ = (on_time, step_ok, before_stop);
        let result = step(sim, t, h);
        let status = Straight::of(inst, Func::DoStep, result);
        // Only a step that succeeded reports (a failed one leaves the model as it was).
        if status.0 == fmi2OK && inst.sim.model.has_messages() {
            return Straight(deliver_messages(inst, Func::DoStep, status.0));
        }
        status
    };
    let general = |inst: &mut Instance<M>, (): ()| do_step_general(inst, t, h);
    dispatch_fast(inst, Func::DoStep, (), fast, general)
}

/// The general path of `fmi2DoStep` (see [`dispatch_fast`]): every check, named.
#[cold]
#[inline(never)]
fn do_step_general<M: CoSimModel>(inst: &mut Instance<M>, t: f64, h: f64) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        if !t.is_finite() || (t - sim.time).abs() > time_tolerance(t) {
            return error(format!(
                "currentCommunicationPoint = {t:?} but expected {:?}",
                sim.time
            ));
        }
        if !(h.is_finite() && h > 0.0) {
            return error(format!(
                "communicationStepSize = {h:?} must be finite and > 0"
            ));
        }
        if let Some(stop) = sim.stop_time.filter(|&s| t + h > s + time_tolerance(s)) {
            return error(format!(
                "currentCommunicationPoint + communicationStepSize = {:?} is past \
                 stopTime = {stop:?}",
                t + h
            ));
        }
        let status = step(sim, t, h)?;
        Ok(deliver_messages(inst, Func::DoStep, status))
    };
    dispatch(Some(inst), Func::DoStep, body)
}

/// Logs the model's pending messages ([`CoSimModel::take_messages`]) after a successful
/// `fmi2DoStep` that returned `status`, each prefixed with the function's name as the layer's
/// own messages are: an Info under `logEvents` when enabled, a Warning always (status
/// `fmi2Warning`, category `logStatusWarning`), which also turns an `fmi2OK` into
/// `fmi2Warning`. Out of line: the messages are rare (a model reports what it detected once).
#[cold]
#[inline(never)]
pub(crate) fn deliver_messages<M: CoSimModel>(
    inst: &mut Instance<M>,
    func: Func,
    status: fmi2Status,
) -> fmi2Status {
    let mut warned = false;
    let logger = &inst.logger;
    let name = func.name();
    inst.sim
        .model
        .take_messages(&mut |severity, message| match severity {
            Severity::Info => {
                if logger.enabled(Category::Events) {
                    logger.log(fmi2OK, Category::Events, &format!("{name}: {message}"));
                }
            }
            Severity::Warning => {
                warned = true;
                logger.log(
                    ffi::fmi2Warning,
                    Category::StatusWarning,
                    &format!("{name}: {message}"),
                );
            }
        });
    if warned && status == fmi2OK {
        ffi::fmi2Warning
    } else {
        status
    }
}

/// The step of `fmi2DoStep` once its arguments are checked: the model's step and the new
/// time, or the failure (out of line).
#[inline(always)]
fn step<M: CoSimModel>(sim: &mut Sim<M>, t: f64, h: f64) -> CallResult {
    match sim.model.do_step(t, h) {
        Ok(()) => {
            sim.time = t + h;
            sim.last_successful_time = sim.time;
            Ok(fmi2OK)
        }
        Err(e) => step_failed(sim, t, h, e),
    }
}

/// A step the model could not complete: Discard leaves the FMU in StepFailed (terminated),
/// Error is an error.
#[cold]
#[inline(never)]
fn step_failed<M: CoSimModel>(sim: &mut Sim<M>, t: f64, h: f64, e: ModelError) -> CallResult {
    match e {
        ModelError::Discard(m) => {
            sim.time = t;
            sim.last_successful_time = t;
            sim.terminated = true;
            sim.state = State::StepFailed;
            Err(CallError::StepDiscarded(format!(
                "step from t = {t:?} with h = {h:?} failed: {m}; the FMU keeps the state \
                 at t = {t:?} and cannot continue (fmi2Terminated = true)"
            )))
        }
        ModelError::Error(m) => error(m),
    }
}

/// `fmi2GetStatus`: `fmi2DoStepStatus` and `fmi2PendingStatus` only concern asynchronous
/// steps, which these FMUs never run: always Discard.
pub fn get_status<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    kind: fmi2StatusKind,
    value: Out<'_, fmi2Status>,
) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        if value.is_null() {
            return error("value is NULL");
        }
        Err(CallError::Discard(format!(
            "status kind {kind} is not available: steps never run asynchronously"
        )))
    };
    dispatch(inst, Func::GetStatus, body)
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` only.
pub fn get_real_status<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    kind: fmi2StatusKind,
    value: Out<'_, fmi2Real>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let Some(value) = value.get() else {
            return error("value is NULL");
        };
        if kind != fmi2LastSuccessfulTime {
            return Err(CallError::Discard(format!(
                "status kind {kind} is not a Real status (only fmi2LastSuccessfulTime = 2)"
            )));
        }
        *value = inst.sim.last_successful_time;
        Ok(fmi2OK)
    };
    dispatch(inst, Func::GetRealStatus, body)
}

/// `fmi2GetIntegerStatus`: FMI 2.0 defines no such status kind.
pub fn get_integer_status<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    kind: fmi2StatusKind,
    value: Out<'_, fmi2Integer>,
) -> fmi2Status {
    get_no_status(inst, Func::GetIntegerStatus, kind, value)
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` only (true after a discarded step).
pub fn get_boolean_status<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    kind: fmi2StatusKind,
    value: Out<'_, fmi2Boolean>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let Some(value) = value.get() else {
            return error("value is NULL");
        };
        if kind != fmi2Terminated {
            return Err(CallError::Discard(format!(
                "status kind {kind} is not a Boolean status (only fmi2Terminated = 3)"
            )));
        }
        *value = if inst.sim.terminated {
            fmi2True
        } else {
            fmi2False
        };
        Ok(fmi2OK)
    };
    dispatch(inst, Func::GetBooleanStatus, body)
}

/// `fmi2GetStringStatus`: FMI 2.0 defines no such status kind.
pub fn get_string_status<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    kind: fmi2StatusKind,
    value: Out<'_, fmi2String>,
) -> fmi2Status {
    get_no_status(inst, Func::GetStringStatus, kind, value)
}

/// `fmi2GetIntegerStatus` and `fmi2GetStringStatus`: no status kinds to report.
fn get_no_status<M: CoSimModel, T>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    kind: fmi2StatusKind,
    value: Out<'_, T>,
) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        if value.is_null() {
            return error("value is NULL");
        }
        Err(CallError::Discard(format!(
            "status kind {kind} is not available"
        )))
    };
    dispatch(inst, func, body)
}

#[cfg(test)]
mod tests {
    //! The `fmi2SetReal` fast path accepts exactly what the general path accepts, on the toy
    //! model's table (`fmi2-toy`), which has every kind of Real variable the path
    //! distinguishes (inputs with and without bounds, fixed and tunable parameters, a
    //! calculated parameter, outputs, a local), a model-specific rule, a value reference
    //! shared with another base type and one at `VR_LIMIT - 1`.
    use super::*;
    use crate::model::{StateFormatError, StateReader, StateWriter};
    use model_description::{Causality, ModelInfo};

    /// The table: the shared toy model's (`fmi2-toy`, a dev-dependency; only its
    /// `ModelInfo`, a type of `model-description`, crosses into this crate's own tests).
    const TABLE: &ModelInfo = &fmi2_toy::TOY;
    /// The value `g` rejects by the model's own rule ([`CoSimModel::check_real`]).
    const G_FORBIDDEN: f64 = fmi2_toy::model::G_FORBIDDEN;
    const G: u32 = fmi2_toy::vr::G;

    /// A model of [`TABLE`] that accepts everything of its own but `g = G_FORBIDDEN` (the
    /// toy's own rule; only the checks are under test here, not the toy's dynamics).
    #[derive(Debug, Default, Clone)]
    struct Table;

    impl crate::VariableAccess for Table {
        const VARIABLES: &'static [Variable] = TABLE.variables;
        fn get_real(&mut self, _: u32) -> Option<f64> {
            Some(0.0)
        }
        fn set_real(&mut self, _: u32, _: f64) -> Option<()> {
            Some(())
        }
        fn get_integer(&mut self, _: u32) -> Option<i32> {
            None
        }
        fn set_integer(&mut self, _: u32, _: i32) -> Option<()> {
            None
        }
        fn get_boolean(&mut self, _: u32) -> Option<bool> {
            None
        }
        fn set_boolean(&mut self, _: u32, _: bool) -> Option<()> {
            None
        }
    }

    impl CoSimModel for Table {
        const INFO: &'static ModelInfo = TABLE;
        fn check_real(&self, vr: u32, x: f64) -> Result<(), String> {
            if vr == G && x == G_FORBIDDEN {
                Err("g must not be 7".into())
            } else {
                Ok(())
            }
        }
        fn exit_initialization(&mut self, _: f64) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64) -> Result<(), ModelError> {
            Ok(())
        }
        fn write_state(&self, _: &mut StateWriter) {}
        fn read_state(&mut self, _: &mut StateReader<'_>) -> Result<(), StateFormatError> {
            Ok(())
        }
    }

    fn general_path_accepts<M: CoSimModel>(m: &M, state: State, vr: u32, x: f64) -> bool {
        lookup::<M>(vr, BaseType::Real).is_ok_and(|v| {
            check_set(v, state, x, |v| {
                check_real(&v.ty, x).and_then(|()| m.check_real(vr, x))
            })
            .is_ok()
        })
    }

    fn same_answers<M: CoSimModel + Default>() {
        let m = M::default();
        let mut checked = 0;
        let (mut accepted, mut refused) = (0, 0);
        for vr in 0..(VR_LIMIT as u32 + 3) {
            let bounds = M::INFO
                .variable(vr, BaseType::Real)
                .and_then(|v| match v.ty {
                    VarType::Real { min, max, .. } => Some([min, max]),
                    _ => None,
                })
                .unwrap_or([None, None]);
            let mut values = vec![
                0.0,
                -0.0,
                1.0,
                -1.0,
                G_FORBIDDEN,
                1e300,
                -1e300,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
                f64::MIN_POSITIVE,
            ];
            for b in bounds.into_iter().flatten() {
                let eps = b.abs().max(1e-300) * 1e-12;
                values.extend([b, b + eps, b - eps]);
            }
            for state in State::ALL {
                for &x in &values {
                    let fast = real_values_ok::<M>(&m, state, &[vr], &[x]);
                    assert_eq!(
                        fast,
                        general_path_accepts(&m, state, vr, x),
                        "{}: vr {vr}, state {state}, x {x:?}",
                        M::INFO.model_identifier
                    );
                    if fast {
                        accepted += 1;
                    } else {
                        refused += 1;
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
        assert!(accepted > 100 && refused > 100, "{accepted} {refused}");
        // Several values at once: all must pass.
        let inputs: Vec<u32> = M::INFO
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input && v.ty.base_type() == BaseType::Real)
            .map(|v| v.value_reference)
            .collect();
        assert!(inputs.len() >= 2);
        let ok = vec![0.0; inputs.len()];
        assert!(real_values_ok::<M>(&m, State::StepComplete, &inputs, &ok));
        let mut bad = ok.clone();
        *bad.last_mut().expect("inputs") = f64::NAN;
        assert!(!real_values_ok::<M>(&m, State::StepComplete, &inputs, &bad));
    }

    #[test]
    fn fast_set_real_path_agrees_with_the_general_one() {
        same_answers::<Table>();
    }

    #[test]
    fn the_table_is_valid_and_the_model_rule_applies() {
        assert_eq!(model_description::write::check(TABLE), Ok(()));
        let m = Table;
        // `g` is tunable: settable after initialization, except the model's forbidden value.
        assert!(real_values_ok::<Table>(
            &m,
            State::StepComplete,
            &[G],
            &[6.5]
        ));
        assert!(!real_values_ok::<Table>(
            &m,
            State::StepComplete,
            &[G],
            &[G_FORBIDDEN]
        ));
        assert!(!general_path_accepts(
            &m,
            State::StepComplete,
            G,
            G_FORBIDDEN
        ));
        // `k` (vr 3) is a fixed Real parameter: not after initialization, and within
        // [0, 100] before.
        assert!(real_values_ok::<Table>(
            &m,
            State::Instantiated,
            &[3],
            &[100.0]
        ));
        assert!(!real_values_ok::<Table>(
            &m,
            State::Instantiated,
            &[3],
            &[100.5]
        ));
        assert!(!real_values_ok::<Table>(
            &m,
            State::StepComplete,
            &[3],
            &[1.0]
        ));
        // vr 7 is only a Boolean (`hold`), vr 10 only an Integer (`n`), vr 5 a calculated
        // parameter (`c`): never a settable Real; vr 1 is the Real input `u` (and the
        // Enumeration `mode`): a settable Real.
        for state in State::ALL {
            assert!(!real_values_ok::<Table>(&m, state, &[7], &[0.0]));
            assert!(!real_values_ok::<Table>(&m, state, &[10], &[0.0]));
            assert!(!real_values_ok::<Table>(&m, state, &[5], &[0.0]));
        }
        assert!(real_values_ok::<Table>(
            &m,
            State::StepComplete,
            &[1],
            &[0.5]
        ));
    }
}
