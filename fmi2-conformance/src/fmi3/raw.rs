//! **All the `unsafe` code of the FMI 3.0 suite**: every call of an FMU's `fmi3*` function
//! (through the [`Fmi3Api`]/[`Fmi3MeApi`] tables of its in-process shims) and the importer's
//! `fmi3LogMessageCallback`.
//!
//! Safety argument, for every function below: the arguments are either NULL or point to live
//! memory of this module's caller of at least the length passed with them (each function
//! asserts `count <= slice.len()` for the slices it passes); the only "lies" the hostile
//! sequences tell are NULL pointers with a non-zero count, and handles that are not the FMU's
//! (NULL, or an FMU-state value that is an instance handle, a pointer into the driver's
//! memory or a freed state's address), which FMI 3.0 obliges a robust FMU to refuse without
//! dereferencing (the front end compares FMU-state values with its own list, and reads an
//! instance handle's tag only for handles of live instances: a freed instance handle is never
//! passed). Strings are NUL-terminated `CStr`s alive during the call. The logger copies the
//! strings it is given before returning (FMI 3.0 §2.3.1: they may be freed after the call).

#![allow(unsafe_code)]

use std::cell::RefCell;
use std::ffi::{CStr, c_char, c_void};
use std::ptr;

use super::types::{
    fmi3Boolean, fmi3FMUState, fmi3Instance, fmi3InstanceEnvironment, fmi3Status, fmi3String,
    fmi3ValueReference,
};

use super::{Fmi3Api, Fmi3MeApi};

/// One message the FMU logged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Record {
    pub status: fmi3Status,
    pub category: String,
    pub message: String,
}

thread_local! {
    /// The messages logged on this thread (the driver's instances pass a NULL
    /// `instanceEnvironment`; the tests of one binary run on separate threads).
    static LOG: RefCell<Vec<Record>> = const { RefCell::new(Vec::new()) };
}

/// Copies an FMU string (NULL: empty).
///
/// # Safety
/// `s` is NULL or NUL-terminated for the duration of the call.
unsafe fn copy(s: fmi3String) -> String {
    if s.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
}

/// The `fmi3LogMessageCallback` of the suite's instances.
unsafe extern "C" fn log_message(
    _env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: FMI 3.0 §2.3.1: the FMU passes NUL-terminated strings valid during the call.
    let (category, message) = unsafe { (copy(category), copy(message)) };
    LOG.with(|l| {
        l.borrow_mut().push(Record {
            status,
            category,
            message,
        })
    });
}

/// The messages logged on this thread since the last call.
pub(crate) fn take_log() -> Vec<Record> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

fn c(s: Option<&CStr>) -> *const c_char {
    s.map_or(ptr::null(), CStr::as_ptr)
}

/// The common arguments of the three instantiate functions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Inst<'a> {
    pub name: Option<&'a CStr>,
    pub token: Option<&'a CStr>,
    pub resource: Option<&'a CStr>,
    pub logging_on: bool,
    pub null_logger: bool,
}

impl Inst<'_> {
    fn logger(&self) -> super::types::fmi3LogMessageCallback {
        if self.null_logger {
            None
        } else {
            Some(log_message)
        }
    }
}

/// `fmi3InstantiateCoSimulation`; `intermediate_null`: one required intermediate variable
/// with a NULL array.
pub(crate) fn instantiate_cs(
    api: &Fmi3Api,
    a: Inst<'_>,
    event_mode_used: bool,
    early_return_allowed: bool,
    intermediate_null: bool,
) -> fmi3Instance {
    // SAFETY: see the module's argument (strings alive, NULL array only with a count).
    unsafe {
        (api.instantiate_co_simulation)(
            c(a.name),
            c(a.token),
            c(a.resource),
            false,
            a.logging_on,
            event_mode_used,
            early_return_allowed,
            ptr::null(),
            usize::from(intermediate_null),
            ptr::null_mut(),
            a.logger(),
            None,
        )
    }
}

/// `fmi3InstantiateModelExchange`.
pub(crate) fn instantiate_me(api: &Fmi3Api, a: Inst<'_>) -> fmi3Instance {
    // SAFETY: see the module's argument.
    unsafe {
        (api.instantiate_model_exchange)(
            c(a.name),
            c(a.token),
            c(a.resource),
            false,
            a.logging_on,
            ptr::null_mut(),
            a.logger(),
        )
    }
}

/// `fmi3InstantiateScheduledExecution` (no callbacks but the logger).
pub(crate) fn instantiate_se(api: &Fmi3Api, a: Inst<'_>) -> fmi3Instance {
    // SAFETY: see the module's argument.
    unsafe {
        (api.instantiate_scheduled_execution)(
            c(a.name),
            c(a.token),
            c(a.resource),
            false,
            a.logging_on,
            ptr::null_mut(),
            a.logger(),
            None,
            None,
            None,
        )
    }
}

/// `fmi3FreeInstance` (`h` is NULL or a live instance, never used again).
pub(crate) fn free_instance(api: &Fmi3Api, h: fmi3Instance) {
    // SAFETY: see the module's argument.
    unsafe { (api.free_instance)(h) }
}

/// `fmi3GetVersion`.
pub(crate) fn version(api: &Fmi3Api) -> String {
    // SAFETY: no arguments; the FMU returns a static NUL-terminated string (or NULL).
    unsafe { copy((api.get_version)()) }
}

/// `fmi3SetDebugLogging` with `n` categories from `cats` (NULL array if `None`).
pub(crate) fn set_debug_logging(
    api: &Fmi3Api,
    h: fmi3Instance,
    on: bool,
    n: usize,
    cats: Option<&[fmi3String]>,
) -> fmi3Status {
    if let Some(c) = cats {
        assert!(n <= c.len());
    }
    // SAFETY: see the module's argument; the category pointers are NULL or alive strings.
    unsafe { (api.set_debug_logging)(h, on, n, cats.map_or(ptr::null(), <[_]>::as_ptr)) }
}

/// A function of one instance argument.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Simple {
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    EnterConfigurationMode,
    ExitConfigurationMode,
    EvaluateDiscreteStates,
    EnterStepMode,
}

/// A function of [`Simple`].
pub(crate) fn simple(api: &Fmi3Api, h: fmi3Instance, f: Simple) -> fmi3Status {
    let f = match f {
        Simple::ExitInitializationMode => api.exit_initialization_mode,
        Simple::EnterEventMode => api.enter_event_mode,
        Simple::Terminate => api.terminate,
        Simple::Reset => api.reset,
        Simple::EnterConfigurationMode => api.enter_configuration_mode,
        Simple::ExitConfigurationMode => api.exit_configuration_mode,
        Simple::EvaluateDiscreteStates => api.evaluate_discrete_states,
        Simple::EnterStepMode => api.enter_step_mode,
    };
    // SAFETY: see the module's argument.
    unsafe { f(h) }
}

/// `fmi3EnterContinuousTimeMode`.
pub(crate) fn enter_continuous_time_mode(me: &Fmi3MeApi, h: fmi3Instance) -> fmi3Status {
    // SAFETY: see the module's argument.
    unsafe { (me.enter_continuous_time_mode)(h) }
}

/// `fmi3EnterInitializationMode`.
pub(crate) fn enter_initialization_mode(
    api: &Fmi3Api,
    h: fmi3Instance,
    tolerance: Option<f64>,
    start: f64,
    stop: Option<f64>,
) -> fmi3Status {
    // SAFETY: see the module's argument (no pointers).
    unsafe {
        (api.enter_initialization_mode)(
            h,
            tolerance.is_some(),
            tolerance.unwrap_or(0.0),
            start,
            stop.is_some(),
            stop.unwrap_or(0.0),
        )
    }
}

/// An `fmi3Get{T}` of the scalar signature.
pub(crate) type GetFn<T> = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut T,
    usize,
) -> fmi3Status;

/// An `fmi3Set{T}` of the scalar signature.
pub(crate) type SetFn<T> = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const T,
    usize,
) -> fmi3Status;

/// `f(h, vrs, nvr, values, n_values)`; NULL for a `None` slice.
pub(crate) fn get<T>(
    f: GetFn<T>,
    h: fmi3Instance,
    vrs: Option<&[u32]>,
    nvr: usize,
    values: Option<&mut [T]>,
    n_values: usize,
) -> fmi3Status {
    if let Some(v) = vrs {
        assert!(nvr <= v.len());
    }
    let out = match values {
        Some(v) => {
            assert!(n_values <= v.len());
            v.as_mut_ptr()
        }
        None => ptr::null_mut(),
    };
    // SAFETY: see the module's argument (each non-NULL array at least as long as its count).
    unsafe {
        f(
            h,
            vrs.map_or(ptr::null(), <[_]>::as_ptr),
            nvr,
            out,
            n_values,
        )
    }
}

/// `f(h, vrs, nvr, values, n_values)`; NULL for a `None` slice.
pub(crate) fn set<T>(
    f: SetFn<T>,
    h: fmi3Instance,
    vrs: Option<&[u32]>,
    nvr: usize,
    values: Option<&[T]>,
    n_values: usize,
) -> fmi3Status {
    if let Some(v) = vrs {
        assert!(nvr <= v.len());
    }
    if let Some(v) = values {
        assert!(n_values <= v.len());
    }
    // SAFETY: see the module's argument.
    unsafe {
        f(
            h,
            vrs.map_or(ptr::null(), <[_]>::as_ptr),
            nvr,
            values.map_or(ptr::null(), <[_]>::as_ptr),
            n_values,
        )
    }
}

/// `fmi3GetBinary` / `fmi3SetBinary` with `n` empty values (`get`: the getter).
pub(crate) fn binary(
    api: &Fmi3Api,
    h: fmi3Instance,
    get: bool,
    vrs: Option<&[u32]>,
    nvr: usize,
    n: usize,
) -> fmi3Status {
    if let Some(v) = vrs {
        assert!(nvr <= v.len());
    }
    let mut sizes = vec![0usize; n];
    let mut values: Vec<*const u8> = vec![ptr::null(); n];
    let vp = vrs.map_or(ptr::null(), <[_]>::as_ptr);
    // SAFETY: see the module's argument (both arrays have `n` elements).
    unsafe {
        if get {
            (api.get_binary)(h, vp, nvr, sizes.as_mut_ptr(), values.as_mut_ptr(), n)
        } else {
            (api.set_binary)(h, vp, nvr, sizes.as_ptr(), values.as_ptr(), n)
        }
    }
}

/// `fmi3GetClock` / `fmi3SetClock` of `vrs` (the values array as long).
pub(crate) fn clock(api: &Fmi3Api, h: fmi3Instance, get: bool, vrs: &[u32]) -> fmi3Status {
    let mut values = vec![false; vrs.len()];
    // SAFETY: see the module's argument.
    unsafe {
        if get {
            (api.get_clock)(h, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        } else {
            (api.set_clock)(h, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }
}

/// The interval and shift functions of `vrs` (all refused: no clocks), `which` 0..8 in the
/// order GetIntervalDecimal, GetIntervalFraction, GetShiftDecimal, GetShiftFraction,
/// SetIntervalDecimal, SetIntervalFraction, SetShiftDecimal, SetShiftFraction.
pub(crate) fn interval(api: &Fmi3Api, h: fmi3Instance, which: u8, vrs: &[u32]) -> fmi3Status {
    let n = vrs.len();
    let (mut f, mut a, mut b) = (vec![0.0f64; n], vec![0u64; n], vec![0u64; n]);
    let mut q = vec![0; n];
    let vp = vrs.as_ptr();
    // SAFETY: see the module's argument (every array has `n` elements).
    unsafe {
        match which {
            0 => (api.get_interval_decimal)(h, vp, n, f.as_mut_ptr(), q.as_mut_ptr()),
            1 => (api.get_interval_fraction)(
                h,
                vp,
                n,
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                q.as_mut_ptr(),
            ),
            2 => (api.get_shift_decimal)(h, vp, n, f.as_mut_ptr()),
            3 => (api.get_shift_fraction)(h, vp, n, a.as_mut_ptr(), b.as_mut_ptr()),
            4 => (api.set_interval_decimal)(h, vp, n, f.as_ptr()),
            5 => (api.set_interval_fraction)(h, vp, n, a.as_ptr(), b.as_ptr()),
            6 => (api.set_shift_decimal)(h, vp, n, f.as_ptr()),
            _ => (api.set_shift_fraction)(h, vp, n, a.as_ptr(), b.as_ptr()),
        }
    }
}

/// `fmi3GetDirectionalDerivative` (`adjoint`: `fmi3GetAdjointDerivative`) with one unknown and
/// one known, or with NULL arrays and counts 1.
pub(crate) fn derivative(
    api: &Fmi3Api,
    h: fmi3Instance,
    adjoint: bool,
    unknown: u32,
    known: u32,
    null_arrays: bool,
) -> (fmi3Status, f64) {
    let (u, k, seed) = ([unknown], [known], [1.0f64]);
    let mut sens = [0.0f64];
    let f = if adjoint {
        api.get_adjoint_derivative
    } else {
        api.get_directional_derivative
    };
    let p = |x: *const u32| if null_arrays { ptr::null() } else { x };
    // SAFETY: see the module's argument (arrays of 1 or NULL).
    let s = unsafe {
        f(
            h,
            p(u.as_ptr()),
            1,
            p(k.as_ptr()),
            1,
            if null_arrays {
                ptr::null()
            } else {
                seed.as_ptr()
            },
            1,
            if null_arrays {
                ptr::null_mut()
            } else {
                sens.as_mut_ptr()
            },
            1,
        )
    };
    (s, sens[0])
}

/// `fmi3GetOutputDerivatives` of order `order` of `vr`.
pub(crate) fn output_derivatives(
    api: &Fmi3Api,
    h: fmi3Instance,
    vr: u32,
    order: i32,
) -> fmi3Status {
    let (v, o) = ([vr], [order]);
    let mut out = [0.0f64];
    // SAFETY: see the module's argument (arrays of 1).
    unsafe { (api.get_output_derivatives)(h, v.as_ptr(), 1, o.as_ptr(), out.as_mut_ptr(), 1) }
}

/// `fmi3GetFMUState(h, slot)`: the value in `slot` is passed in and updated (NULL `slot`: a
/// NULL `fmi3FMUState*`).
pub(crate) fn get_fmu_state(
    api: &Fmi3Api,
    h: fmi3Instance,
    slot: Option<&mut fmi3FMUState>,
) -> fmi3Status {
    let p = slot.map_or(ptr::null_mut(), |s| s as *mut fmi3FMUState);
    // SAFETY: see the module's argument (a pointer to a live variable or NULL).
    unsafe { (api.get_fmu_state)(h, p) }
}

/// `fmi3FreeFMUState(h, slot)`.
pub(crate) fn free_fmu_state(
    api: &Fmi3Api,
    h: fmi3Instance,
    slot: Option<&mut fmi3FMUState>,
) -> fmi3Status {
    let p = slot.map_or(ptr::null_mut(), |s| s as *mut fmi3FMUState);
    // SAFETY: see the module's argument.
    unsafe { (api.free_fmu_state)(h, p) }
}

/// `fmi3SetFMUState(h, s)`.
pub(crate) fn set_fmu_state(api: &Fmi3Api, h: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
    // SAFETY: see the module's argument (the FMU compares `s` with its own states).
    unsafe { (api.set_fmu_state)(h, s) }
}

/// `fmi3SerializedFMUStateSize(h, s, size)` (`None`: a NULL `size`).
pub(crate) fn serialized_size(
    api: &Fmi3Api,
    h: fmi3Instance,
    s: fmi3FMUState,
    size: Option<&mut usize>,
) -> fmi3Status {
    let p = size.map_or(ptr::null_mut(), |x| x as *mut usize);
    // SAFETY: see the module's argument.
    unsafe { (api.serialized_fmu_state_size)(h, s, p) }
}

/// `fmi3SerializeFMUState(h, s, buf, size)`: `buf` `None` passes NULL with `size`.
pub(crate) fn serialize(
    api: &Fmi3Api,
    h: fmi3Instance,
    s: fmi3FMUState,
    buf: Option<&mut [u8]>,
    size: usize,
) -> fmi3Status {
    let p = match buf {
        Some(b) => {
            assert!(size <= b.len());
            b.as_mut_ptr()
        }
        None => ptr::null_mut(),
    };
    // SAFETY: see the module's argument.
    unsafe { (api.serialize_fmu_state)(h, s, p, size) }
}

/// `fmi3DeserializeFMUState(h, bytes, out)` (`bytes` `None`: NULL with size 0; `out` `None`:
/// a NULL `fmi3FMUState*`).
pub(crate) fn deserialize(
    api: &Fmi3Api,
    h: fmi3Instance,
    bytes: Option<&[u8]>,
    out: Option<&mut fmi3FMUState>,
) -> fmi3Status {
    let (p, n) = bytes.map_or((ptr::null(), 0), |b| (b.as_ptr(), b.len()));
    let o = out.map_or(ptr::null_mut(), |x| x as *mut fmi3FMUState);
    // SAFETY: see the module's argument.
    unsafe { (api.deserialize_fmu_state)(h, p, n, o) }
}

/// The out-arguments of `fmi3DoStep`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct StepOut {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// `fmi3DoStep` (`null_outs`: all four out-pointers NULL).
pub(crate) fn do_step(
    api: &Fmi3Api,
    h: fmi3Instance,
    t: f64,
    dt: f64,
    no_set_prior: bool,
    null_outs: bool,
) -> (fmi3Status, StepOut) {
    let mut o = StepOut {
        last_successful_time: f64::NAN,
        ..StepOut::default()
    };
    let s = if null_outs {
        // SAFETY: see the module's argument (NULL out-pointers).
        unsafe {
            (api.do_step)(
                h,
                t,
                dt,
                no_set_prior,
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
            )
        }
    } else {
        // SAFETY: see the module's argument (pointers to the fields of `o`).
        unsafe {
            (api.do_step)(
                h,
                t,
                dt,
                no_set_prior,
                &mut o.event_handling_needed,
                &mut o.terminate_simulation,
                &mut o.early_return,
                &mut o.last_successful_time,
            )
        }
    };
    (s, o)
}

/// The out-arguments of `fmi3UpdateDiscreteStates`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct UpdateOut {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time_defined: bool,
    pub next_event_time: f64,
}

/// `fmi3UpdateDiscreteStates` (`null_outs`: all six out-pointers NULL).
pub(crate) fn update_discrete_states(
    api: &Fmi3Api,
    h: fmi3Instance,
    null_outs: bool,
) -> (fmi3Status, UpdateOut) {
    let mut o = UpdateOut::default();
    let s = if null_outs {
        let n = ptr::null_mut::<fmi3Boolean>();
        // SAFETY: see the module's argument (NULL out-pointers).
        unsafe { (api.update_discrete_states)(h, n, n, n, n, n, ptr::null_mut()) }
    } else {
        // SAFETY: see the module's argument (pointers to the fields of `o`).
        unsafe {
            (api.update_discrete_states)(
                h,
                &mut o.discrete_states_need_update,
                &mut o.terminate_simulation,
                &mut o.nominals_changed,
                &mut o.values_changed,
                &mut o.next_event_time_defined,
                &mut o.next_event_time,
            )
        }
    };
    (s, o)
}

/// `fmi3CompletedIntegratorStep` → (status, enterEventMode, terminateSimulation).
pub(crate) fn completed_integrator_step(
    me: &Fmi3MeApi,
    h: fmi3Instance,
    no_set_prior: bool,
    null_outs: bool,
) -> (fmi3Status, bool, bool) {
    let (mut e, mut t) = (false, false);
    let s = if null_outs {
        // SAFETY: see the module's argument.
        unsafe { (me.completed_integrator_step)(h, no_set_prior, ptr::null_mut(), ptr::null_mut()) }
    } else {
        // SAFETY: see the module's argument.
        unsafe { (me.completed_integrator_step)(h, no_set_prior, &mut e, &mut t) }
    };
    (s, e, t)
}

/// `fmi3SetTime`.
pub(crate) fn set_time(me: &Fmi3MeApi, h: fmi3Instance, t: f64) -> fmi3Status {
    // SAFETY: see the module's argument (no pointers).
    unsafe { (me.set_time)(h, t) }
}

/// `fmi3SetContinuousStates(h, x, n)` (`x` `None`: NULL).
pub(crate) fn set_continuous_states(
    me: &Fmi3MeApi,
    h: fmi3Instance,
    x: Option<&[f64]>,
    n: usize,
) -> fmi3Status {
    if let Some(x) = x {
        assert!(n <= x.len());
    }
    // SAFETY: see the module's argument.
    unsafe { (me.set_continuous_states)(h, x.map_or(ptr::null(), <[_]>::as_ptr), n) }
}

/// One of the four vector getters of Model Exchange (`which` 0..4: derivatives, event
/// indicators, continuous states, nominals) into `out` (NULL if `None`) with count `n`.
pub(crate) fn get_vec(
    me: &Fmi3MeApi,
    h: fmi3Instance,
    which: u8,
    out: Option<&mut [f64]>,
    n: usize,
) -> fmi3Status {
    let p = match out {
        Some(o) => {
            assert!(n <= o.len());
            o.as_mut_ptr()
        }
        None => ptr::null_mut(),
    };
    let f = match which {
        0 => me.get_continuous_state_derivatives,
        1 => me.get_event_indicators,
        2 => me.get_continuous_states,
        _ => me.get_nominals_of_continuous_states,
    };
    // SAFETY: see the module's argument.
    unsafe { f(h, p, n) }
}

/// `fmi3GetNumberOfContinuousStates` (`states`) or `fmi3GetNumberOfEventIndicators`
/// (`out` `None`: NULL).
pub(crate) fn get_number(
    me: &Fmi3MeApi,
    h: fmi3Instance,
    states: bool,
    out: Option<&mut usize>,
) -> fmi3Status {
    let p = out.map_or(ptr::null_mut(), |x| x as *mut usize);
    // SAFETY: see the module's argument.
    unsafe {
        if states {
            (me.get_number_of_continuous_states)(h, p)
        } else {
            (me.get_number_of_event_indicators)(h, p)
        }
    }
}

/// An address that is no FMU state and no instance: a static of this module.
pub(crate) fn dummy() -> fmi3FMUState {
    static DUMMY: [u64; 4] = [0; 4];
    DUMMY.as_ptr().cast_mut().cast::<c_void>()
}

/// Loads the shared library at `path` and resolves its FMI 3.0 functions: the 64 of
/// [`Fmi3Api`] (all required) and the 10 of [`Fmi3MeApi`] (all or none). The library is never
/// unloaded, so the function pointers stay valid for the whole process.
pub(crate) fn load(path: &std::path::Path) -> Result<(Fmi3Api, Option<Fmi3MeApi>), String> {
    // SAFETY: loading runs the library's initialisers; an FMU's shared library is built to be
    // loaded by importers (ours have none beyond Rust's).
    let lib = unsafe { libloading::Library::new(path) }
        .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
    let lib: &'static libloading::Library = Box::leak(Box::new(lib));
    macro_rules! sym {
        ($name:literal) => {{
            // SAFETY: the symbol is the FMI 3.0 function of that name, whose C signature
            // (fmi3FunctionTypes.h) is the field's type.
            match unsafe { lib.get(concat!($name, "\0").as_bytes()) } {
                Ok(s) => Ok(*s),
                Err(e) => Err(format!("{}: {} missing: {e}", path.display(), $name)),
            }
        }};
    }
    let api = Fmi3Api {
        get_version: sym!("fmi3GetVersion")?,
        set_debug_logging: sym!("fmi3SetDebugLogging")?,
        instantiate_model_exchange: sym!("fmi3InstantiateModelExchange")?,
        instantiate_co_simulation: sym!("fmi3InstantiateCoSimulation")?,
        instantiate_scheduled_execution: sym!("fmi3InstantiateScheduledExecution")?,
        free_instance: sym!("fmi3FreeInstance")?,
        enter_initialization_mode: sym!("fmi3EnterInitializationMode")?,
        exit_initialization_mode: sym!("fmi3ExitInitializationMode")?,
        terminate: sym!("fmi3Terminate")?,
        reset: sym!("fmi3Reset")?,
        get_float32: sym!("fmi3GetFloat32")?,
        get_float64: sym!("fmi3GetFloat64")?,
        get_int8: sym!("fmi3GetInt8")?,
        get_uint8: sym!("fmi3GetUInt8")?,
        get_int16: sym!("fmi3GetInt16")?,
        get_uint16: sym!("fmi3GetUInt16")?,
        get_int32: sym!("fmi3GetInt32")?,
        get_uint32: sym!("fmi3GetUInt32")?,
        get_int64: sym!("fmi3GetInt64")?,
        get_uint64: sym!("fmi3GetUInt64")?,
        get_boolean: sym!("fmi3GetBoolean")?,
        get_string: sym!("fmi3GetString")?,
        get_binary: sym!("fmi3GetBinary")?,
        get_clock: sym!("fmi3GetClock")?,
        set_float32: sym!("fmi3SetFloat32")?,
        set_float64: sym!("fmi3SetFloat64")?,
        set_int8: sym!("fmi3SetInt8")?,
        set_uint8: sym!("fmi3SetUInt8")?,
        set_int16: sym!("fmi3SetInt16")?,
        set_uint16: sym!("fmi3SetUInt16")?,
        set_int32: sym!("fmi3SetInt32")?,
        set_uint32: sym!("fmi3SetUInt32")?,
        set_int64: sym!("fmi3SetInt64")?,
        set_uint64: sym!("fmi3SetUInt64")?,
        set_boolean: sym!("fmi3SetBoolean")?,
        set_string: sym!("fmi3SetString")?,
        set_binary: sym!("fmi3SetBinary")?,
        set_clock: sym!("fmi3SetClock")?,
        get_number_of_variable_dependencies: sym!("fmi3GetNumberOfVariableDependencies")?,
        get_variable_dependencies: sym!("fmi3GetVariableDependencies")?,
        get_fmu_state: sym!("fmi3GetFMUState")?,
        set_fmu_state: sym!("fmi3SetFMUState")?,
        free_fmu_state: sym!("fmi3FreeFMUState")?,
        serialized_fmu_state_size: sym!("fmi3SerializedFMUStateSize")?,
        serialize_fmu_state: sym!("fmi3SerializeFMUState")?,
        deserialize_fmu_state: sym!("fmi3DeserializeFMUState")?,
        get_directional_derivative: sym!("fmi3GetDirectionalDerivative")?,
        get_adjoint_derivative: sym!("fmi3GetAdjointDerivative")?,
        enter_configuration_mode: sym!("fmi3EnterConfigurationMode")?,
        exit_configuration_mode: sym!("fmi3ExitConfigurationMode")?,
        get_interval_decimal: sym!("fmi3GetIntervalDecimal")?,
        get_interval_fraction: sym!("fmi3GetIntervalFraction")?,
        get_shift_decimal: sym!("fmi3GetShiftDecimal")?,
        get_shift_fraction: sym!("fmi3GetShiftFraction")?,
        set_interval_decimal: sym!("fmi3SetIntervalDecimal")?,
        set_interval_fraction: sym!("fmi3SetIntervalFraction")?,
        set_shift_decimal: sym!("fmi3SetShiftDecimal")?,
        set_shift_fraction: sym!("fmi3SetShiftFraction")?,
        evaluate_discrete_states: sym!("fmi3EvaluateDiscreteStates")?,
        enter_step_mode: sym!("fmi3EnterStepMode")?,
        get_output_derivatives: sym!("fmi3GetOutputDerivatives")?,
        do_step: sym!("fmi3DoStep")?,
        enter_event_mode: sym!("fmi3EnterEventMode")?,
        update_discrete_states: sym!("fmi3UpdateDiscreteStates")?,
    };
    let me = (|| -> Result<Fmi3MeApi, String> {
        Ok(Fmi3MeApi {
            enter_continuous_time_mode: sym!("fmi3EnterContinuousTimeMode")?,
            completed_integrator_step: sym!("fmi3CompletedIntegratorStep")?,
            set_time: sym!("fmi3SetTime")?,
            set_continuous_states: sym!("fmi3SetContinuousStates")?,
            get_continuous_state_derivatives: sym!("fmi3GetContinuousStateDerivatives")?,
            get_event_indicators: sym!("fmi3GetEventIndicators")?,
            get_continuous_states: sym!("fmi3GetContinuousStates")?,
            get_nominals_of_continuous_states: sym!("fmi3GetNominalsOfContinuousStates")?,
            get_number_of_event_indicators: sym!("fmi3GetNumberOfEventIndicators")?,
            get_number_of_continuous_states: sym!("fmi3GetNumberOfContinuousStates")?,
        })
    })()
    .ok();
    Ok((api, me))
}
