//! The generic bodies of the FMI 3.0 functions, all safe code. The shims of
//! [`export_fmi3_cosim!`](crate::export_fmi3_cosim) forward here one to one with their raw
//! arguments turned into typed values by the constructors of [`crate::ffi`].
//!
//! Every body that takes an instance runs through `dispatch`: handle check (`None`: not a
//! live FMI 3.0 instance of this FMU), poison check, interface check (an ME function on a CS
//! instance or the reverse), call-sequence check against [`allowed`], then the body inside
//! `catch_unwind`, then one mapping of the result to `fmi3Status`, logged at the point of
//! failure with the function's FMI 3.0 name.
//!
//! The model is the model layer's ([`CoSimModel`], [`ModelExchange`]); the value rules are its
//! ([`check_real_value`], [`check_integer_value`], [`settable`]), so a value FMI 2.0 refuses
//! FMI 3.0 refuses with the same reason.

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use fmi2_export::exports::{check_integer_value, check_real_value, time_tolerance};
use fmi2_export::fmu_state;
use fmi2_export::instance::Sim;
use fmi2_export::state::settable;
use fmi2_export::{CoSimModel, ModelError, ModelExchange, Severity};
use model_description::{VarIndex, VarType, Variable};

use crate::TIME_VALUE_REFERENCE;
use crate::ffi::{
    self, CStrArg, CStrs, Input, MasterLogger, Out, Output, fmi3Discard, fmi3Error, fmi3FMUState,
    fmi3Float64, fmi3Instance, fmi3OK, fmi3Status, fmi3ValueReference, fmi3Warning,
};
use crate::instance::{Instance, instance_tag};
use crate::logger::{Category, Logger};
use crate::state::{Func, Interface, State, allowed, state_name};

/// Why a call failed, as a body reports it.
#[derive(Debug)]
pub(crate) enum CallError {
    /// `fmi3Error`; the instance goes to the Error state.
    Error(String),
    /// `fmi3Discard` from `fmi3DoStep`: always logged; the instance is in StepFailed.
    StepDiscarded(String),
}

pub(crate) type CallResult = Result<fmi3Status, CallError>;

fn error<T>(msg: impl Into<String>) -> Result<T, CallError> {
    Err(CallError::Error(msg.into()))
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "unknown panic payload"
    }
}

/// Runs `body` on the instance behind the handle with every check of the boundary (see the
/// module docs). The checks are a few loads and compares; every report is out of line.
#[inline(always)]
pub(crate) fn dispatch<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    let outer = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = inst else {
            // No instance, hence no logger to report through.
            return fmi3Error;
        };
        if inst.poisoned
            && !matches!(
                func,
                Func::Reset | Func::FreeInstance | Func::SetDebugLogging
            )
        {
            return refuse(
                inst,
                func,
                "the instance is unusable after an internal error; call fmi3Reset or \
                 fmi3FreeInstance"
                    .into(),
            );
        }
        if let Some(interface) = func.interface()
            && interface != inst.sim.interface
        {
            let msg = format!(
                "a {interface} function, but this instance was instantiated with {}",
                instantiate_name(inst.sim.interface)
            );
            return refuse(inst, func, msg);
        }
        if !allowed(func, inst.sim.state) {
            let msg = format!(
                "illegal call sequence (the instance is in {})",
                state_name(inst.sim.state)
            );
            return refuse(inst, func, msg);
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
            Ok(Ok(status)) => status,
            Ok(Err(e)) => report(inst, func, e),
            Err(payload) => report_panic(inst, func, payload.as_ref()),
        }
    }));
    outer.unwrap_or(fmi3Error)
}

fn instantiate_name(interface: Interface) -> &'static str {
    match interface {
        Interface::CoSimulation => "fmi3InstantiateCoSimulation",
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
    }
}

#[cold]
#[inline(never)]
fn refuse<M: CoSimModel>(inst: &mut Instance<M>, func: Func, msg: String) -> fmi3Status {
    report(inst, func, CallError::Error(msg))
}

#[cold]
#[inline(never)]
fn report<M: CoSimModel>(inst: &mut Instance<M>, func: Func, e: CallError) -> fmi3Status {
    let name = func.name();
    match e {
        CallError::Error(m) => {
            inst.logger
                .log(fmi3Error, Category::StatusError, &format!("{name}: {m}"));
            inst.sim.state = State::Error;
            fmi3Error
        }
        CallError::StepDiscarded(m) => {
            inst.logger
                .log(fmi3Discard, Category::StatusError, &format!("{name}: {m}"));
            fmi3Discard
        }
    }
}

#[cold]
#[inline(never)]
fn report_panic<M: CoSimModel>(
    inst: &mut Instance<M>,
    func: Func,
    payload: &(dyn std::any::Any + Send),
) -> fmi3Status {
    inst.poisoned = true;
    inst.sim.state = State::Error;
    inst.logger.log(
        fmi3Error,
        Category::StatusError,
        &format!(
            "{}: internal error (panic: {}); the instance is unusable until fmi3Reset",
            func.name(),
            panic_message(payload)
        ),
    );
    fmi3Error
}

/// Hands the model's pending messages to the logger (see `CoSimModel::take_messages`); a
/// warning turns an `fmi3OK` into `fmi3Warning`.
#[cold]
#[inline(never)]
fn deliver_messages<M: CoSimModel>(
    inst: &mut Instance<M>,
    func: Func,
    status: fmi3Status,
) -> fmi3Status {
    let mut warned = false;
    let logger = &inst.logger;
    let name = func.name();
    inst.sim
        .model
        .take_messages(&mut |severity, message| match severity {
            Severity::Info => {
                if logger.enabled(Category::Events) {
                    logger.log(fmi3OK, Category::Events, &format!("{name}: {message}"));
                }
            }
            Severity::Warning => {
                warned = true;
                logger.log(
                    fmi3Warning,
                    Category::StatusWarning,
                    &format!("{name}: {message}"),
                );
            }
        });
    if warned && status == fmi3OK {
        fmi3Warning
    } else {
        status
    }
}

fn model_error(e: ModelError) -> CallError {
    match e {
        ModelError::Error(m) | ModelError::Discard(m) => CallError::Error(m),
    }
}

// ---------------------------------------------------------------------------------------
// Inquire, instantiate, free, logging
// ---------------------------------------------------------------------------------------

/// `fmi3GetVersion`: `"3.0"`.
pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// What both `fmi3Instantiate*` check and make: the name, the token, the simulation.
#[allow(clippy::too_many_arguments)]
fn new_instance<M: CoSimModel>(
    func: Func,
    instance_name: CStrArg<'_>,
    token: CStrArg<'_>,
    resource_path: CStrArg<'_>,
    logging_on: bool,
    master: Option<MasterLogger>,
    interface: Interface,
    extra: impl FnOnce() -> Result<(), String>,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let info = M::INFO;
        let logger = Logger::new(master, logging_on);
        let fail = |msg: String| {
            logger.log(
                fmi3Error,
                Category::StatusError,
                &format!("{}: {msg}", func.name()),
            );
            std::ptr::null_mut()
        };
        let name = instance_name.get().map(CStr::to_string_lossy);
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail("instanceName must be a non-empty string".into());
        };
        if interface == Interface::ModelExchange && !info.model_exchange {
            return fail(format!(
                "{} supports Co-Simulation only, not Model Exchange",
                info.model_identifier
            ));
        }
        match token.get().and_then(|g| g.to_str().ok()) {
            Some(g) if g == info.guid => {}
            Some(g) => {
                return fail(format!(
                    "instantiationToken \"{g}\" does not match {} (expected \"{}\")",
                    info.model_identifier, info.guid
                ));
            }
            None => return fail("instantiationToken is NULL or not UTF-8".into()),
        }
        if let Err(m) = extra() {
            return fail(m);
        }
        let resource_path = resource_path
            .get()
            .map(|p| p.to_string_lossy().into_owned());
        let sim = match Sim::<M>::new(interface) {
            Ok(s) => s,
            Err(m) => return fail(m),
        };
        logger.log(
            fmi3OK,
            Category::Events,
            &format!(
                "{}: {} instance \"{name}\" created for {interface} (resources: {})",
                func.name(),
                info.model_identifier,
                resource_path.as_deref().unwrap_or("none")
            ),
        );
        let inst = Instance {
            tag: instance_tag::<M>(),
            logger,
            name: name.into_owned(),
            resource_path,
            poisoned: false,
            sim,
            fmu_states: Vec::new(),
        };
        ffi::into_handle(Box::new(inst))
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateCoSimulation`. Event Mode in Co-Simulation is not offered
/// (`hasEventMode="false"`): `eventModeUsed = true` is refused, and so are required
/// intermediate variables (`providesIntermediateUpdate="false"`). `earlyReturnAllowed` only
/// permits early returns; these FMUs never return early.
#[allow(clippy::too_many_arguments)]
pub fn instantiate_co_simulation<M: CoSimModel>(
    instance_name: CStrArg<'_>,
    token: CStrArg<'_>,
    resource_path: CStrArg<'_>,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    required_intermediate_variables: Input<'_, fmi3ValueReference>,
    master: Option<MasterLogger>,
    _intermediate_update: ffi::fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let extra = || {
        if event_mode_used {
            return Err(format!(
                "eventModeUsed = true, but {} does not offer Event Mode in Co-Simulation \
                 (hasEventMode=\"false\")",
                M::INFO.model_identifier
            ));
        }
        let n = required_intermediate_variables.len();
        if n > 0 {
            return Err(format!(
                "nRequiredIntermediateVariables = {n}, but {} provides no intermediate update \
                 (providesIntermediateUpdate=\"false\")",
                M::INFO.model_identifier
            ));
        }
        Ok(())
    };
    new_instance::<M>(
        Func::InstantiateCoSimulation,
        instance_name,
        token,
        resource_path,
        logging_on,
        master,
        Interface::CoSimulation,
        extra,
    )
}

/// `fmi3InstantiateModelExchange`.
pub fn instantiate_model_exchange<M: CoSimModel>(
    instance_name: CStrArg<'_>,
    token: CStrArg<'_>,
    resource_path: CStrArg<'_>,
    _visible: bool,
    logging_on: bool,
    master: Option<MasterLogger>,
) -> fmi3Instance {
    new_instance::<M>(
        Func::InstantiateModelExchange,
        instance_name,
        token,
        resource_path,
        logging_on,
        master,
        Interface::ModelExchange,
        || Ok(()),
    )
}

/// `fmi3InstantiateScheduledExecution`: not supported (no `<ScheduledExecution>` element);
/// logs why and returns NULL.
#[allow(clippy::too_many_arguments)]
pub fn instantiate_scheduled_execution<M: CoSimModel>(
    _instance_name: CStrArg<'_>,
    _token: CStrArg<'_>,
    _resource_path: CStrArg<'_>,
    _visible: bool,
    _logging_on: bool,
    master: Option<MasterLogger>,
    _clock_update: ffi::fmi3ClockUpdateCallback,
    _lock_preemption: ffi::fmi3LockPreemptionCallback,
    _unlock_preemption: ffi::fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        Logger::new(master, false).log(
            fmi3Error,
            Category::StatusError,
            &format!(
                "fmi3InstantiateScheduledExecution: {} does not implement Scheduled Execution \
                 (its modelDescription.xml has no <ScheduledExecution>)",
                M::INFO.model_identifier
            ),
        );
    }));
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`: frees the instance and every FMU state it handed out; NULL (or not a
/// live instance of this FMU) is a no-op.
pub fn free_instance<M: CoSimModel>(inst: Option<Box<Instance<M>>>) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let Some(inst) = inst else {
            return;
        };
        inst.logger
            .log(fmi3OK, Category::Events, "fmi3FreeInstance");
        ffi::release_instance(inst);
    }));
}

/// `fmi3SetDebugLogging`.
pub fn set_debug_logging<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    logging_on: bool,
    categories: CStrs<'_>,
) -> fmi3Status {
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
            .set_debug_logging(logging_on, &names)
            .map_err(CallError::Error)?;
        Ok(fmi3OK)
    };
    dispatch(inst, Func::SetDebugLogging, body)
}

// ---------------------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------------------

/// `fmi3EnterInitializationMode`: the experiment (FMI 2.0's `fmi2SetupExperiment`) and the
/// start of initialization in one call.
pub fn enter_initialization_mode<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    tolerance_defined: bool,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: bool,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        if !start_time.is_finite() {
            return error(format!("startTime = {start_time:?} is not finite"));
        }
        let tolerance = if tolerance_defined {
            if !(tolerance.is_finite() && tolerance > 0.0) {
                return error(format!("tolerance = {tolerance:?} must be finite and > 0"));
            }
            Some(tolerance)
        } else {
            None
        };
        let stop = if stop_time_defined {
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
        sim.model
            .enter_initialization(start_time)
            .map_err(model_error)?;
        sim.start_time = start_time;
        sim.time = start_time;
        sim.time_floor = start_time;
        sim.last_successful_time = start_time;
        sim.stop_time = stop;
        sim.tolerance = tolerance;
        sim.state = State::InitializationMode;
        inst.logger
            .log(fmi3OK, Category::Events, "fmi3EnterInitializationMode");
        Ok(fmi3OK)
    };
    dispatch(inst, Func::EnterInitializationMode, body)
}

/// `fmi3ExitInitializationMode`: validates the parameters (through the model), computes the
/// initial state; Co-Simulation goes on in Step Mode, Model Exchange in Event Mode.
pub fn exit_initialization_mode<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        sim.model
            .exit_initialization(sim.start_time)
            .map_err(model_error)?;
        sim.time = sim.start_time;
        sim.time_floor = sim.start_time;
        sim.last_successful_time = sim.start_time;
        sim.terminated = false;
        sim.state = match sim.interface {
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
        inst.logger
            .log(fmi3OK, Category::Events, "fmi3ExitInitializationMode");
        Ok(fmi3OK)
    };
    dispatch(inst, Func::ExitInitializationMode, body)
}

/// `fmi3Terminate`.
pub fn terminate<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        inst.sim.state = State::Terminated;
        inst.logger.log(fmi3OK, Category::Events, "fmi3Terminate");
        Ok(fmi3OK)
    };
    dispatch(inst, Func::Terminate, body)
}

/// `fmi3Reset`: back to Instantiated with every start value (name and logging kept).
pub fn reset<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        inst.sim = Sim::new(inst.sim.interface).map_err(CallError::Error)?;
        inst.poisoned = false;
        inst.logger.log(fmi3OK, Category::Events, "fmi3Reset");
        Ok(fmi3OK)
    };
    dispatch(inst, Func::Reset, body)
}

// ---------------------------------------------------------------------------------------
// Get / Set
// ---------------------------------------------------------------------------------------

/// The FMI 3.0 variable types, as the Get/Set functions name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Clock,
}

impl Ty {
    fn name(self) -> &'static str {
        match self {
            Ty::Float32 => "Float32",
            Ty::Float64 => "Float64",
            Ty::Int8 => "Int8",
            Ty::UInt8 => "UInt8",
            Ty::Int16 => "Int16",
            Ty::UInt16 => "UInt16",
            Ty::Int32 => "Int32",
            Ty::UInt32 => "UInt32",
            Ty::Int64 => "Int64",
            Ty::UInt64 => "UInt64",
            Ty::Boolean => "Boolean",
            Ty::String => "String",
            Ty::Binary => "Binary",
            Ty::Clock => "Clock",
        }
    }
}

/// The FMI 3.0 type of a variable of the table, and the name its XML element has: Real →
/// Float64, Integer → Int32, Enumeration → accessed as Int64 (FMI 3.0 §2.4.7.6), Boolean.
pub fn fmi3_type(v: &Variable) -> (Ty, &'static str) {
    match v.ty {
        VarType::Real { .. } => (Ty::Float64, "Float64"),
        VarType::Integer { .. } => (Ty::Int32, "Int32"),
        VarType::Enumeration { .. } => (Ty::Int64, "Enumeration"),
        VarType::Boolean { .. } => (Ty::Boolean, "Boolean"),
    }
}

struct Index<M>(std::marker::PhantomData<M>);

impl<M: CoSimModel> Index<M> {
    const VARIABLES: &'static VarIndex = &VarIndex::new(M::INFO.variables);
}

/// The variable of type `ty` with value reference `vr`.
#[inline]
fn lookup<M: CoSimModel>(vr: u32, ty: Ty) -> Result<&'static Variable, CallError> {
    let base = match ty {
        Ty::Float64 => Some(model_description::BaseType::Real),
        Ty::Int32 | Ty::Int64 => Some(model_description::BaseType::Integer),
        Ty::Boolean => Some(model_description::BaseType::Boolean),
        _ => None,
    };
    match base.and_then(|b| Index::<M>::VARIABLES.get(vr, b)) {
        Some(v) if fmi3_type(v).0 == ty => Ok(v),
        _ => Err(lookup_error::<M>(vr, ty)),
    }
}

#[cold]
#[inline(never)]
fn lookup_error<M: CoSimModel>(vr: u32, ty: Ty) -> CallError {
    let info = M::INFO;
    if vr == TIME_VALUE_REFERENCE {
        return CallError::Error(format!(
            "value reference {vr} is the independent variable 'time' (Float64), not a {} \
             variable",
            ty.name()
        ));
    }
    CallError::Error(
        match info.variables.iter().find(|v| v.value_reference == vr) {
            Some(v) => format!(
                "value reference {vr} is the {} variable '{}', not a {} variable",
                fmi3_type(v).1,
                v.name,
                ty.name()
            ),
            None => format!(
                "unknown value reference {vr}: {} has no {} variable with it",
                info.model_identifier,
                ty.name()
            ),
        },
    )
}

/// The value-reference and value arrays of a Get/Set of scalars: both non-NULL (for
/// `nvr > 0`), and `nValues == nvr` (every variable of these FMUs is a scalar).
fn scalar_arrays<'a, V>(
    vrs: Input<'a, fmi3ValueReference>,
    n_values: usize,
    values: V,
    get: impl FnOnce(V) -> Result<&'a mut [V::Item], ffi::NullArgument>,
) -> Result<(&'a [fmi3ValueReference], &'a mut [V::Item]), CallError>
where
    V: ValuesArray,
{
    let nvr = vrs.len();
    let Ok(vrs) = vrs.get() else {
        return error(format!(
            "valueReferences is NULL but nValueReferences = {nvr}"
        ));
    };
    if n_values != nvr {
        return error(format!(
            "nValues = {n_values}, but the {nvr} value references name {nvr} scalar values"
        ));
    }
    let Ok(values) = get(values) else {
        return error(format!("values is NULL but nValues = {n_values}"));
    };
    Ok((vrs, values))
}

/// An output array of values (the element type, for [`scalar_arrays`]).
trait ValuesArray {
    type Item;
}

impl<T> ValuesArray for Output<'_, T> {
    type Item = T;
}

/// [`scalar_arrays`] for an input array.
fn scalar_inputs<'a, T>(
    vrs: Input<'a, fmi3ValueReference>,
    n_values: usize,
    values: Input<'a, T>,
) -> Result<(&'a [fmi3ValueReference], &'a [T]), CallError> {
    let nvr = vrs.len();
    let Ok(vrs) = vrs.get() else {
        return error(format!(
            "valueReferences is NULL but nValueReferences = {nvr}"
        ));
    };
    if n_values != nvr {
        return error(format!(
            "nValues = {n_values}, but the {nvr} value references name {nvr} scalar values"
        ));
    }
    let Ok(values) = values.get() else {
        return error(format!("values is NULL but nValues = {n_values}"));
    };
    Ok((vrs, values))
}

/// Shared body of the Get functions: checks every value reference, then writes the values
/// (a non-finite Float64 is refused, never returned).
fn get_values<M: CoSimModel, T: Copy>(
    inst: &mut Instance<M>,
    ty: Ty,
    (vrs, out): (&[fmi3ValueReference], &mut [T]),
    get: impl Fn(&mut Sim<M>, u32) -> Option<T>,
    finite: impl Fn(&T) -> bool,
) -> CallResult {
    for &vr in vrs {
        if !(ty == Ty::Float64 && vr == TIME_VALUE_REFERENCE) {
            lookup::<M>(vr, ty)?;
        }
    }
    for (o, &vr) in out.iter_mut().zip(vrs) {
        let Some(v) = get(&mut inst.sim, vr) else {
            return error(format!(
                "internal error: the model does not implement vr {vr}"
            ));
        };
        if !finite(&v) {
            return error(format!(
                "variable '{}' (vr {vr}) is not finite (overflow for the current inputs and \
                 state); no value is returned",
                lookup::<M>(vr, ty)?.name
            ));
        }
        *o = v;
    }
    Ok(fmi3OK)
}

/// Shared body of the Set functions: validates every (vr, value) pair first (settable in the
/// state, the value rules), so a refused call stores nothing, then writes them in order.
fn set_values<M: CoSimModel, T: Copy + std::fmt::Debug>(
    inst: &mut Instance<M>,
    ty: Ty,
    (vrs, values): (&[fmi3ValueReference], &[T]),
    valid: impl Fn(&M, &Variable, T) -> Result<(), String>,
    set: impl Fn(&mut M, u32, T) -> Option<()>,
) -> CallResult {
    let state = inst.sim.state;
    for (&vr, &x) in vrs.iter().zip(values) {
        if ty == Ty::Float64 && vr == TIME_VALUE_REFERENCE {
            return error(format!(
                "value reference {vr} is the independent variable 'time': it cannot be set \
                 (the time is fmi3EnterInitializationMode's startTime, fmi3DoStep's \
                 communication points, fmi3SetTime)"
            ));
        }
        let v = lookup::<M>(vr, ty)?;
        if let Err(why) = settable(v, state) {
            return error(format!(
                "cannot set '{}' (vr {vr}) in {}: {why}",
                v.name,
                state_name(state)
            ));
        }
        if let Err(why) = valid(&inst.sim.model, v, x) {
            return error(format!("'{}' (vr {vr}) = {x:?} rejected: {why}", v.name));
        }
    }
    for (&vr, &x) in vrs.iter().zip(values) {
        if set(&mut inst.sim.model, vr, x).is_none() {
            return error(format!(
                "internal error: the model does not implement vr {vr}"
            ));
        }
    }
    Ok(fmi3OK)
}

/// `fmi3GetFloat64` (the Real variables, and `time`).
pub fn get_float64<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Output<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_arrays(vr, n, value, Output::get)?;
        let get = |sim: &mut Sim<M>, vr: u32| {
            if vr == TIME_VALUE_REFERENCE {
                Some(sim.time)
            } else {
                sim.model.get_real(vr)
            }
        };
        get_values(inst, Ty::Float64, arrays, get, |x: &f64| x.is_finite())
    };
    dispatch(inst, Func::GetFloat64, body)
}

/// `fmi3SetFloat64`.
pub fn set_float64<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Input<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_inputs(vr, n, value)?;
        set_values(
            inst,
            Ty::Float64,
            arrays,
            check_real_value::<M>,
            M::set_real,
        )
    };
    dispatch(inst, Func::SetFloat64, body)
}

/// `fmi3GetInt32` (the Integer variables).
pub fn get_int32<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Output<'_, i32>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_arrays(vr, n, value, Output::get)?;
        let get = |sim: &mut Sim<M>, vr: u32| sim.model.get_integer(vr);
        get_values(inst, Ty::Int32, arrays, get, |_| true)
    };
    dispatch(inst, Func::GetInt32, body)
}

/// `fmi3SetInt32`.
pub fn set_int32<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Input<'_, i32>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_inputs(vr, n, value)?;
        set_values(
            inst,
            Ty::Int32,
            arrays,
            check_integer_value::<M>,
            M::set_integer,
        )
    };
    dispatch(inst, Func::SetInt32, body)
}

/// `fmi3GetInt64` (the Enumeration variables, FMI 3.0 §2.4.7.6).
pub fn get_int64<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Output<'_, i64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_arrays(vr, n, value, Output::get)?;
        let get = |sim: &mut Sim<M>, vr: u32| sim.model.get_integer(vr).map(i64::from);
        get_values(inst, Ty::Int64, arrays, get, |_| true)
    };
    dispatch(inst, Func::GetInt64, body)
}

/// `fmi3SetInt64` (the Enumeration variables): only the declared items are accepted.
pub fn set_int64<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Input<'_, i64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_inputs(vr, n, value)?;
        let valid = |m: &M, v: &Variable, x: i64| match i32::try_from(x) {
            Ok(x) => check_integer_value::<M>(m, v, x),
            Err(_) => Err("not a declared item of the enumeration".into()),
        };
        let set = |m: &mut M, vr: u32, x: i64| m.set_integer(vr, i32::try_from(x).ok()?);
        set_values(inst, Ty::Int64, arrays, valid, set)
    };
    dispatch(inst, Func::SetInt64, body)
}

/// `fmi3GetBoolean`.
pub fn get_boolean<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Output<'_, bool>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_arrays(vr, n, value, Output::get)?;
        let get = |sim: &mut Sim<M>, vr: u32| sim.model.get_boolean(vr);
        get_values(inst, Ty::Boolean, arrays, get, |_| true)
    };
    dispatch(inst, Func::GetBoolean, body)
}

/// `fmi3SetBoolean` (the values read as bytes: any non-zero byte is true).
pub fn set_boolean<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    vr: Input<'_, fmi3ValueReference>,
    value: Input<'_, u8>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let n = value.len();
        let arrays = scalar_inputs(vr, n, value)?;
        let set = |m: &mut M, vr: u32, x: u8| m.set_boolean(vr, x != 0);
        set_values(inst, Ty::Boolean, arrays, |_, _, _| Ok(()), set)
    };
    dispatch(inst, Func::SetBoolean, body)
}

/// The Get functions of the types no variable of these FMUs has (Float32, Int8, …, String,
/// Binary, Clock): `nValueReferences = 0` is a no-op, any value reference an error that
/// names what it is.
pub fn get_none<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    ty: Ty,
    vr: Input<'_, fmi3ValueReference>,
    n_values: usize,
) -> fmi3Status {
    let body = |_: &mut Instance<M>| {
        let nvr = vr.len();
        let Ok(vrs) = vr.get() else {
            return error(format!(
                "valueReferences is NULL but nValueReferences = {nvr}"
            ));
        };
        if ty != Ty::Clock && n_values != nvr {
            return error(format!(
                "nValues = {n_values}, but the {nvr} value references name {nvr} scalar values"
            ));
        }
        if let Some(&vr) = vrs.first() {
            return Err(lookup_error::<M>(vr, ty));
        }
        Ok(fmi3OK)
    };
    dispatch(inst, func, body)
}

// ---------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------

fn own_state<M>(inst: &Instance<M>, s: fmi3FMUState) -> Result<usize, CallError> {
    let p = s.cast_const().cast::<Sim<M>>();
    match inst.fmu_states.iter().position(|b| std::ptr::eq(&**b, p)) {
        Some(i) => Ok(i),
        None => error(format!("{s:p} is not a live FMU state of this instance")),
    }
}

/// Stores `sim` into `*slot`: overwrites our state there, or registers a new one for NULL.
fn store_state<M: CoSimModel>(
    inst: &mut Instance<M>,
    slot: &mut fmi3FMUState,
    sim: Sim<M>,
) -> CallResult {
    if slot.is_null() {
        let mut b = Box::new(sim);
        let p: *mut Sim<M> = &mut *b;
        inst.fmu_states.push(b);
        *slot = p.cast();
    } else {
        let i = own_state(inst, *slot)?;
        *inst.fmu_states[i] = sim;
    }
    Ok(fmi3OK)
}

/// `fmi3GetFMUState`: a copy of the whole simulation (mode, time, model).
pub fn get_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: Out<'_, fmi3FMUState>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let Some(slot) = state.get() else {
            return error("FMUState is NULL");
        };
        let snapshot = inst.sim.clone();
        store_state(inst, slot, snapshot)
    };
    dispatch(inst, Func::GetFMUState, body)
}

/// `fmi3SetFMUState`.
pub fn set_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: fmi3FMUState,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let i = own_state(inst, state)?;
        inst.sim = (*inst.fmu_states[i]).clone();
        Ok(fmi3OK)
    };
    dispatch(inst, Func::SetFMUState, body)
}

/// `fmi3FreeFMUState`: `*FMUState = NULL` is a no-op; sets it to NULL.
pub fn free_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: Out<'_, fmi3FMUState>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let Some(slot) = state.get() else {
            return error("FMUState is NULL");
        };
        if slot.is_null() {
            return Ok(fmi3OK);
        }
        let i = own_state(inst, *slot)?;
        drop(inst.fmu_states.remove(i));
        *slot = std::ptr::null_mut();
        Ok(fmi3OK)
    };
    dispatch(inst, Func::FreeFMUState, body)
}

/// `fmi3SerializedFMUStateSize`.
pub fn serialized_fmu_state_size<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: fmi3FMUState,
    size: Out<'_, usize>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let i = own_state(inst, state)?;
        let Some(size) = size.get() else {
            return error("size is NULL");
        };
        *size = fmu_state::serialize(&inst.fmu_states[i]).len();
        Ok(fmi3OK)
    };
    dispatch(inst, Func::SerializedFMUStateSize, body)
}

/// `fmi3SerializeFMUState`: the model layer's format (the one of FMI 2.0).
pub fn serialize_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    state: fmi3FMUState,
    bytes: Output<'_, u8>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let i = own_state(inst, state)?;
        let data = fmu_state::serialize(&inst.fmu_states[i]);
        let size = bytes.len();
        if size != data.len() {
            return error(format!(
                "size = {size} but the serialized FMU state has {} bytes \
                 (fmi3SerializedFMUStateSize)",
                data.len()
            ));
        }
        let Ok(out) = bytes.get() else {
            return error("serializedState is NULL");
        };
        out.copy_from_slice(&data);
        Ok(fmi3OK)
    };
    dispatch(inst, Func::SerializeFMUState, body)
}

/// `fmi3DeserializeFMUState`: every value re-checked as a Set would check it (the model
/// layer's `fmu_state::deserialize`), and the interface must be this instance's.
pub fn deserialize_fmu_state<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    bytes: Input<'_, u8>,
    state: Out<'_, fmi3FMUState>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let Ok(data) = bytes.get() else {
            return error("serializedState is NULL");
        };
        let Some(slot) = state.get() else {
            return error("FMUState is NULL");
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
    dispatch(inst, Func::DeserializeFMUState, body)
}

// ---------------------------------------------------------------------------------------
// What these FMUs do not offer
// ---------------------------------------------------------------------------------------

/// A function these FMUs do not offer: `fmi3Error` with `why` (the capability flag or the
/// missing element of the model description that says so).
pub fn unsupported<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    why: &'static str,
) -> fmi3Status {
    dispatch(inst, func, |_| error(format!("not supported: {why}")))
}

/// The clock functions (`fmi3Get/SetInterval*`, `fmi3Get/SetShift*`): these FMUs have no
/// clocks, so `nValueReferences = 0` is a no-op and any value reference an error.
pub fn clock_function<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    func: Func,
    vr: Input<'_, fmi3ValueReference>,
) -> fmi3Status {
    let body = |_: &mut Instance<M>| {
        let nvr = vr.len();
        let Ok(vrs) = vr.get() else {
            return error(format!(
                "valueReferences is NULL but nValueReferences = {nvr}"
            ));
        };
        match vrs.first() {
            None => Ok(fmi3OK),
            Some(&vr) => error(format!(
                "value reference {vr} is not a clock: {} has no clocks",
                M::INFO.model_identifier
            )),
        }
    };
    dispatch(inst, func, body)
}

/// `fmi3EnterEventMode` of a Co-Simulation-only FMU: there is no Event Mode to enter
/// (`hasEventMode="false"`; the state table lets the call through in Step Mode so that this
/// reason is given).
pub fn enter_event_mode_cs<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    dispatch(inst, Func::EnterEventMode, |_| no_event_mode::<M>())
}

fn no_event_mode<M: CoSimModel>() -> CallResult {
    error(format!(
        "{} does not use Event Mode in Co-Simulation (hasEventMode=\"false\", eventModeUsed = \
         false)",
        M::INFO.model_identifier
    ))
}

/// `fmi3UpdateDiscreteStates` of a Co-Simulation-only FMU: never in Event Mode, so the state
/// table refuses every call.
pub fn update_discrete_states_cs<M: CoSimModel>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    dispatch(inst, Func::UpdateDiscreteStates, |_| no_event_mode::<M>())
}

/// `fmi3EnterEventMode`: Model Exchange (from Continuous-Time Mode); a Co-Simulation
/// instance has no Event Mode.
pub fn enter_event_mode<M: ModelExchange>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        if inst.sim.interface == Interface::CoSimulation {
            return no_event_mode::<M>();
        }
        let sim = &mut inst.sim;
        let t = sim.time;
        sim.model.enter_event_mode(t);
        sim.time_floor = t;
        sim.state = State::EventMode;
        if inst.logger.enabled(Category::Events) {
            inst.logger.log(
                fmi3OK,
                Category::Events,
                &format!("fmi3EnterEventMode: t = {t:?}"),
            );
        }
        Ok(fmi3OK)
    };
    dispatch(inst, Func::EnterEventMode, body)
}

// ---------------------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------------------

/// `fmi3DoStep`: advances from `t` to `t + h` with the inputs held. Out-arguments:
/// `eventHandlingNeeded` and `earlyReturn` are always false (no Event Mode, no early return),
/// `terminateSimulation` is true after a discarded step, `lastSuccessfulTime` is `t + h` (or
/// `t` when the step was discarded).
#[allow(clippy::too_many_arguments)]
pub fn do_step<M: CoSimModel>(
    inst: Option<&mut Instance<M>>,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: Out<'_, bool>,
    terminate_simulation: Out<'_, bool>,
    early_return: Out<'_, bool>,
    last_successful_time: Out<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let (Some(event), Some(terminate), Some(early), Some(last)) = (
            event_handling_needed.get(),
            terminate_simulation.get(),
            early_return.get(),
            last_successful_time.get(),
        ) else {
            return error(
                "eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime \
                 must not be NULL",
            );
        };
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
                "currentCommunicationPoint + communicationStepSize = {:?} is past stopTime = \
                 {stop:?}",
                t + h
            ));
        }
        *event = false;
        *early = false;
        match sim.model.do_step(t, h) {
            Ok(()) => {
                sim.time = t + h;
                sim.last_successful_time = sim.time;
                *terminate = false;
                *last = sim.time;
                if sim.model.has_messages() {
                    return Ok(deliver_messages(inst, Func::DoStep, fmi3OK));
                }
                Ok(fmi3OK)
            }
            Err(ModelError::Discard(m)) => {
                sim.time = t;
                sim.last_successful_time = t;
                sim.terminated = true;
                sim.state = State::StepFailed;
                *terminate = true;
                *last = t;
                Err(CallError::StepDiscarded(format!(
                    "step from t = {t:?} with h = {h:?} failed: {m}; the FMU keeps the state \
                     at t = {t:?} and cannot continue (terminateSimulation = true)"
                )))
            }
            Err(ModelError::Error(m)) => error(m),
        }
    };
    dispatch(inst, Func::DoStep, body)
}

// ---------------------------------------------------------------------------------------
// Model Exchange
// ---------------------------------------------------------------------------------------

const fn states<M: ModelExchange>() -> usize {
    M::INFO.number_of_states()
}

fn check_count<M: ModelExchange>(what: &str, n: usize) -> Result<(), CallError> {
    let expected = states::<M>();
    if n == expected {
        Ok(())
    } else {
        error(format!(
            "{what} = {n}, but {} has {expected} continuous states",
            M::INFO.model_identifier
        ))
    }
}

fn state_name_of<M: ModelExchange>(i: usize) -> &'static str {
    M::INFO
        .states()
        .nth(i)
        .and_then(|vr| M::INFO.variables.iter().find(|v| v.value_reference == vr))
        .map_or("?", |v| v.name)
}

/// `fmi3SetTime`: finite, and not before the last event or completed integrator step.
pub fn set_time<M: ModelExchange>(inst: Option<&mut Instance<M>>, time: fmi3Float64) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        if !time.is_finite() {
            return error(format!("time = {time:?} is not finite"));
        }
        if time < sim.time_floor - time_tolerance(sim.time_floor) {
            return error(format!(
                "time = {time:?} is before {:?}, the last event or completed integrator step: \
                 the time must not go back",
                sim.time_floor
            ));
        }
        sim.model.set_time(time).map_err(model_error)?;
        sim.time = time;
        Ok(fmi3OK)
    };
    dispatch(inst, Func::SetTime, body)
}

/// `fmi3SetContinuousStates`.
pub fn set_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    x: Input<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nContinuousStates", x.len())?;
        let Ok(x) = x.get() else {
            return error("continuousStates is NULL");
        };
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return error(format!(
                "continuousStates[{i}] = {v:?} is not finite (continuous state {})",
                state_name_of::<M>(i)
            ));
        }
        inst.sim.model.set_continuous_states(x);
        Ok(fmi3OK)
    };
    dispatch(inst, Func::SetContinuousStates, body)
}

/// `fmi3GetContinuousStateDerivatives`: the model's derivatives at the current time; a
/// non-finite value is an error, never handed on.
pub fn get_continuous_state_derivatives<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    dx: Output<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nContinuousStates", dx.len())?;
        let Ok(dx) = dx.get() else {
            return error("derivatives is NULL");
        };
        let t = inst.sim.time;
        inst.sim.model.derivatives(t, dx);
        if let Some((i, v)) = dx.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return error(format!(
                "the derivative of {} is {v:?} at t = {t:?}: the state or the inputs are \
                 outside what the model can evaluate",
                state_name_of::<M>(i)
            ));
        }
        Ok(fmi3OK)
    };
    dispatch(inst, Func::GetContinuousStateDerivatives, body)
}

/// `fmi3GetEventIndicators`: there are none (`nEventIndicators` must be 0).
pub fn get_event_indicators<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    z: Output<'_, f64>,
) -> fmi3Status {
    let body = |_: &mut Instance<M>| {
        let n = z.len();
        if n != 0 {
            return error(format!(
                "nEventIndicators = {n}, but {} has no event indicators",
                M::INFO.model_identifier
            ));
        }
        Ok(fmi3OK)
    };
    dispatch(inst, Func::GetEventIndicators, body)
}

/// `fmi3GetContinuousStates`.
pub fn get_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    x: Output<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nContinuousStates", x.len())?;
        let Ok(x) = x.get() else {
            return error("continuousStates is NULL");
        };
        inst.sim.model.continuous_states(x);
        Ok(fmi3OK)
    };
    dispatch(inst, Func::GetContinuousStates, body)
}

/// `fmi3GetNominalsOfContinuousStates`.
pub fn get_nominals_of_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    x_nominal: Output<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nContinuousStates", x_nominal.len())?;
        let Ok(x) = x_nominal.get() else {
            return error("nominals is NULL");
        };
        inst.sim.model.nominals(x);
        Ok(fmi3OK)
    };
    dispatch(inst, Func::GetNominalsOfContinuousStates, body)
}

/// `fmi3GetNumberOfEventIndicators`: 0.
pub fn get_number_of_event_indicators<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    n: Out<'_, usize>,
) -> fmi3Status {
    let body = |_: &mut Instance<M>| {
        let Some(n) = n.get() else {
            return error("nEventIndicators is NULL");
        };
        *n = 0;
        Ok(fmi3OK)
    };
    dispatch(inst, Func::GetNumberOfEventIndicators, body)
}

/// `fmi3GetNumberOfContinuousStates`: the number of the table's derivative rows.
pub fn get_number_of_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    n: Out<'_, usize>,
) -> fmi3Status {
    let body = |_: &mut Instance<M>| {
        let Some(n) = n.get() else {
            return error("nContinuousStates is NULL");
        };
        *n = states::<M>();
        Ok(fmi3OK)
    };
    dispatch(inst, Func::GetNumberOfContinuousStates, body)
}

/// `fmi3CompletedIntegratorStep`: never asks for an event (time events only, announced by
/// `fmi3UpdateDiscreteStates`); the time floor moves to the current time.
pub fn completed_integrator_step<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    _no_set_fmu_state_prior_to_current_point: bool,
    enter_event_mode: Out<'_, bool>,
    terminate_simulation: Out<'_, bool>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let (Some(enter), Some(terminate)) = (enter_event_mode.get(), terminate_simulation.get())
        else {
            return error("enterEventMode or terminateSimulation is NULL");
        };
        inst.sim.time_floor = inst.sim.time;
        *enter = false;
        *terminate = false;
        Ok(fmi3OK)
    };
    dispatch(inst, Func::CompletedIntegratorStep, body)
}

/// `fmi3UpdateDiscreteStates` (Model Exchange, Event Mode): one step of the event iteration.
#[allow(clippy::too_many_arguments)]
pub fn update_discrete_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    discrete_states_need_update: Out<'_, bool>,
    terminate_simulation: Out<'_, bool>,
    nominals_changed: Out<'_, bool>,
    values_changed: Out<'_, bool>,
    next_event_time_defined: Out<'_, bool>,
    next_event_time: Out<'_, f64>,
) -> fmi3Status {
    let body = |inst: &mut Instance<M>| -> CallResult {
        let (Some(need), Some(terminate), Some(nominals), Some(values), Some(defined), Some(next)) = (
            discrete_states_need_update.get(),
            terminate_simulation.get(),
            nominals_changed.get(),
            values_changed.get(),
            next_event_time_defined.get(),
            next_event_time.get(),
        ) else {
            return error("an out-argument is NULL (all six must point to a value)");
        };
        let t = inst.sim.time;
        let update = inst.sim.model.new_discrete_states(t).map_err(model_error)?;
        if let Some(n) = update.next_event_time
            && !(n.is_finite() && n > t)
        {
            return error(format!(
                "internal error: the next time event {n:?} is not after t = {t:?}"
            ));
        }
        *need = update.new_discrete_states_needed;
        *terminate = update.terminate_simulation;
        *nominals = false;
        *values = update.values_of_continuous_states_changed;
        *defined = update.next_event_time.is_some();
        *next = update.next_event_time.unwrap_or(0.0);
        Ok(if inst.sim.model.has_messages() {
            deliver_messages(inst, Func::UpdateDiscreteStates, fmi3OK)
        } else {
            fmi3OK
        })
    };
    dispatch(inst, Func::UpdateDiscreteStates, body)
}

/// `fmi3EnterContinuousTimeMode`.
pub fn enter_continuous_time_mode<M: ModelExchange>(inst: Option<&mut Instance<M>>) -> fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        let t = sim.time;
        sim.model
            .enter_continuous_time_mode(t)
            .map_err(model_error)?;
        sim.state = State::ContinuousTimeMode;
        Ok(fmi3OK)
    };
    dispatch(inst, Func::EnterContinuousTimeMode, body)
}
