//! All `unsafe` code of the importer that calls an FMU: the safe [`Instance`], the raw escape
//! hatch's executor ([`Library::raw`], [`Instance::raw`], [`Library::raw_instantiate`]), the
//! Rust end of the C logger and the memory callbacks.
//!
//! # Safety argument (every `unsafe` block of this module)
//!
//! - **Functions.** Every function pointer called is a field of the [`Fmi2Api`] of a
//!   [`Library`], reached through that `Library`: a live FMI 2.0 function with the signature
//!   of its field (the contract of [`Fmi2Api`]; for a loaded binary, `dl.rs` keeps it loaded
//!   while any clone of the `Library`, and so any [`Instance`] of it, exists). For
//!   [`Library::in_process`] that contract is the caller's: `Fmi2Api`'s fields are public so
//!   that `fmi2_conformance::api!` can fill them with an FMU crate's shims (the compiler checks
//!   each signature); a table filled with other functions of these types is the one way safe
//!   code can break this argument, and the type's documentation forbids it.
//! - **Instance handles.** The `fmi2Component` passed is NULL or the handle of a live
//!   [`Instance`]: the non-NULL value its `fmi2Instantiate` returned, never handed out, freed
//!   exactly once (on drop). An instance of one library may be passed to the functions of
//!   another ([`Library::raw`]); that is a live handle of *an* FMU, which an FMU checks by its
//!   tag before use (fmi2-export: `ffi::instance`).
//! - **Arrays and out-pointers.** Every array passed with a count is NULL or a Rust slice at
//!   least that long (checked by [`arr`] and [`arr_mut`], which panic before the call
//!   otherwise), of the C element type of the parameter; every out-pointer NULL or a live
//!   variable of its type. NULL is what the hostile-argument tests pass; the FMU must check it.
//! - **Strings.** NULL or a `CStr`/`CString` alive for the call. Strings the FMU returns
//!   (`fmi2GetVersion`, `fmi2GetString`, …) are read before the next call on the instance,
//!   while FMI 2.0.4 §2.1.7 keeps them valid, and only if non-NULL.
//! - **Callbacks.** The callback struct and the instance's [`Log`] are heap objects owned by
//!   the [`Instance`], so they outlive every callback of the FMU, `fmi2FreeInstance`
//!   included (a failed `fmi2Instantiate` frees them after the call). The logger is
//!   `fmi2_loader_logger` (`logger.c`), which reads the instance name, category and message
//!   only if non-NULL, formats with `vsnprintf` and calls [`fmi2_loader_log_sink`]; its
//!   `componentEnvironment` is NULL, the address of [`OPAQUE`], or `Arc::as_ptr` of a `Log`
//!   kept alive by the instance, and the sink tells them apart by value.
//! - **FMU states.** An [`FmuState`] is passed only to the instance that made it (checked by
//!   its id) and only while live (`free_fmu_state` consumes it). The raw hatch passes any
//!   `fmi2FMUstate` value instead: sound for the FMUs it is for, which look a state up in the
//!   registry of the instance before any use (fmi2-export, docs/design/fmi2-export.md §9), and
//!   the reason the hatch exists (their tests).
//! - **Threads.** The functions of one instance are never called concurrently: an
//!   [`Instance`] is `Send` but not `Sync`, and every call takes it by reference from its one
//!   owner (FMI 2.0 excludes overlapping calls on one instance, not a change of thread).

use std::ffi::{CStr, CString, c_char, c_void};
use std::fmt;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::{NonNull, null, null_mut};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use fmi2_export::ffi::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2ComponentEnvironment,
    fmi2FMUstate, fmi2False, fmi2ModelExchange, fmi2OK, fmi2Status, fmi2String, fmi2True, fmi2Type,
};

use crate::log::{CallError, Log, LogRecord, Status, push_thread};
use crate::raw::{Call, Callbacks, Environment, Instantiate};
use crate::{Fmi2Api, Fmi2MeApi, Library, fmi2EventInfo};

unsafe extern "C" {
    /// The variadic logger of `src/logger.c`: formats `message` with its arguments
    /// (`vsnprintf`) and passes the result to [`fmi2_loader_log_sink`].
    fn fmi2_loader_logger(
        component_environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

/// The `componentEnvironment` of [`Environment::Opaque`]: an address no logger reads.
static OPAQUE: u8 = 0;

/// Called by the C logger with the formatted message: appends a [`LogRecord`] to the [`Log`]
/// that `component_environment` points to, or to the calling thread's log if it is NULL or
/// [`OPAQUE`]. Never unwinds.
#[unsafe(no_mangle)]
extern "C" fn fmi2_loader_log_sink(
    component_environment: *mut c_void,
    instance_name: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let record = LogRecord {
            status: Status::from_raw(status),
            category: text(category),
            instance: text(instance_name),
            message: text(message),
        };
        let env = component_environment.cast_const();
        if env.is_null() || std::ptr::eq(env.cast::<u8>(), &OPAQUE) {
            push_thread(record);
        } else {
            // SAFETY: every other componentEnvironment this importer passes is `Arc::as_ptr`
            // of a `Log` that the instance (or the failed instantiation's caller) keeps alive
            // across every call (module docs).
            unsafe { &*env.cast::<Log>() }.push(record);
        }
    }));
}

/// A C string of the FMU or the logger as text; `(NULL)` for NULL.
fn text(p: *const c_char) -> String {
    if p.is_null() {
        return "(NULL)".to_owned();
    }
    // SAFETY: non-NULL strings passed by the FMU or the C logger are NUL-terminated and valid
    // for the call (FMI 2.0.4 §2.1.5, module docs).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc has no preconditions.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: `p` came from `allocate` (or is NULL), per the FMI contract of freeMemory.
    unsafe { free(p) }
}

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

#[inline]
fn boolean(b: bool) -> fmi2Boolean {
    if b { fmi2True } else { fmi2False }
}

/// The pointer of an array argument with count `n`: NULL, or a slice at least `n` long.
#[inline]
fn arr<T>(s: Option<&[T]>, n: usize, what: &str) -> *const T {
    match s {
        Some(s) => {
            assert!(
                n <= s.len(),
                "{what}: array of {} shorter than its count {n}",
                s.len()
            );
            s.as_ptr()
        }
        None => null(),
    }
}

/// As [`arr`], writable.
#[inline]
fn arr_mut<T>(s: Option<&mut [T]>, n: usize, what: &str) -> *mut T {
    match s {
        Some(s) => {
            assert!(
                n <= s.len(),
                "{what}: array of {} shorter than its count {n}",
                s.len()
            );
            s.as_mut_ptr()
        }
        None => null_mut(),
    }
}

#[inline]
fn out<T>(o: Option<&mut T>) -> *mut T {
    o.map_or(null_mut(), |o| o as *mut T)
}

#[inline]
fn cstr(s: Option<&CStr>) -> *const c_char {
    s.map_or(null(), CStr::as_ptr)
}

/// The strings behind `ptrs`, copied (None for NULL).
fn copy_strings(ptrs: &[fmi2String]) -> Vec<Option<String>> {
    ptrs.iter()
        .map(|&p| (!p.is_null()).then(|| text(p)))
        .collect()
}

fn returned_string(p: *const c_char) -> Option<String> {
    (!p.is_null()).then(|| text(p))
}

impl Library {
    /// `fmi2GetVersion` (`None`: it returned NULL).
    pub fn version(&self) -> Option<String> {
        // SAFETY: no arguments; module docs (functions, strings).
        returned_string(unsafe { (self.api().get_version)() })
    }

    /// `fmi2GetTypesPlatform` (`None`: it returned NULL).
    pub fn types_platform(&self) -> Option<String> {
        // SAFETY: no arguments; module docs (functions, strings).
        returned_string(unsafe { (self.api().get_types_platform)() })
    }

    /// `fmi2Instantiate` of a Co-Simulation slave with the importer's C logger, the memory
    /// functions NULL (these FMUs declare `canNotUseMemoryManagementFunctions`),
    /// `stepFinished` NULL, and the new instance's own [`Log`] as `componentEnvironment`.
    /// The error names the instance and holds what was logged if it returned NULL, or says
    /// which argument cannot be a C string.
    pub fn instantiate(&self, args: &InstantiateArgs<'_>) -> Result<Instance, CallError> {
        self.instantiate_as(args, fmi2CoSimulation)
    }

    fn instantiate_as(
        &self,
        args: &InstantiateArgs<'_>,
        fmu_type: fmi2Type,
    ) -> Result<Instance, CallError> {
        let fail = |what: &str| {
            CallError::new(
                args.name,
                "fmi2Instantiate",
                None,
                format!("the {what} contains a NUL byte"),
                Vec::new(),
            )
        };
        let name = CString::new(args.name).map_err(|_| fail("instance name"))?;
        let guid = CString::new(args.guid).map_err(|_| fail("GUID"))?;
        let location = args
            .resource_location
            .map(CString::new)
            .transpose()
            .map_err(|_| fail("resource location"))?;
        let (instance, log) = self.instantiate_raw(&Instantiate {
            name: Some(&name),
            fmu_type,
            guid: Some(&guid),
            resource_location: location.as_deref(),
            callbacks: Callbacks::NORMAL,
            visible: args.visible,
            logging_on: args.logging_on,
        });
        instance.ok_or_else(|| {
            CallError::new(
                args.name,
                "fmi2Instantiate",
                None,
                "returned NULL".to_owned(),
                log.take(),
            )
        })
    }

    /// [`Library::instantiate`] of a Model Exchange instance (`fmuType = fmi2ModelExchange`),
    /// for the typed Model Exchange calls of [`Instance`]. An error without a call if the
    /// library does not export the Model Exchange functions.
    pub fn instantiate_me(&self, args: &InstantiateArgs<'_>) -> Result<Instance, CallError> {
        if !self.has_model_exchange() {
            return Err(CallError::new(
                args.name,
                "fmi2Instantiate",
                None,
                "the library does not export the FMI 2.0 Model Exchange functions".to_owned(),
                Vec::new(),
            ));
        }
        self.instantiate_as(args, fmi2ModelExchange)
    }

    /// The raw escape hatch's `fmi2Instantiate`: the arguments exactly as given
    /// ([`crate::raw`]). `None` if it returned NULL; what was logged is then in the thread's
    /// log for [`Environment::Thread`] and [`Environment::Opaque`], and lost for
    /// [`Environment::Instance`] (use [`Library::instantiate`] to see it).
    pub fn raw_instantiate(&self, args: &Instantiate<'_>) -> Option<Instance> {
        self.instantiate_raw(args).0
    }

    fn instantiate_raw(&self, a: &Instantiate<'_>) -> (Option<Instance>, Arc<Log>) {
        let log = Arc::new(Log::default());
        let callbacks = match a.callbacks {
            Callbacks::Null => None,
            Callbacks::Struct {
                logger,
                memory,
                environment,
            } => {
                let env: *mut c_void = match environment {
                    Environment::Instance => Arc::as_ptr(&log).cast_mut().cast(),
                    Environment::Thread => null_mut(),
                    Environment::Opaque => std::ptr::from_ref(&OPAQUE).cast_mut().cast(),
                };
                Some(Box::new(fmi2CallbackFunctions {
                    logger: if logger {
                        Some(fmi2_loader_logger)
                    } else {
                        None
                    },
                    allocateMemory: if memory { Some(allocate) } else { None },
                    freeMemory: if memory { Some(release) } else { None },
                    stepFinished: None,
                    componentEnvironment: env,
                }))
            }
        };
        let functions = callbacks
            .as_deref()
            .map_or(null(), |f| f as *const fmi2CallbackFunctions);
        // SAFETY: strings NULL or NUL-terminated and alive for the call; `functions` NULL or a
        // live box kept by the instance, whose environment is valid (module docs).
        let c = unsafe {
            (self.api().instantiate)(
                cstr(a.name),
                a.fmu_type,
                cstr(a.guid),
                cstr(a.resource_location),
                functions,
                boolean(a.visible),
                boolean(a.logging_on),
            )
        };
        static NEXT_ID: AtomicU64 = AtomicU64::new(1);
        let instance = NonNull::new(c).map(|c| Instance {
            c,
            lib: self.clone(),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            name: a
                .name
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            log: Arc::clone(&log),
            _callbacks: callbacks,
        });
        (instance, log)
    }

    /// `fmi2FreeInstance(NULL)` (which must be a no-op).
    pub fn raw_free_null_instance(&self) {
        // SAFETY: NULL handle (module docs).
        unsafe { (self.api().free_instance)(null_mut()) }
    }

    /// The raw escape hatch: `call` with `component` as the `fmi2Component` (`None`: NULL; an
    /// instance of another library: a foreign handle), through this library's functions.
    pub fn raw(&self, component: Option<&Instance>, call: Call<'_>) -> Status {
        let c = component.map_or(null_mut(), |i| i.c.as_ptr());
        Status::from_raw(exec(self, c, call))
    }
}

/// Executes one raw call (the safety argument is the module's: the arguments are NULL or
/// valid for their counts, `c` is NULL or a live handle). A Model Exchange call on a library
/// without those functions panics before any call.
fn exec(lib: &Library, c: fmi2Component, call: Call<'_>) -> fmi2Status {
    let f = call.function();
    let api = lib.api();
    let me = || {
        lib.me_api().unwrap_or_else(|| {
            panic!("{f}: the library does not export the FMI 2.0 Model Exchange functions")
        })
    };
    // SAFETY, for every arm: module docs (functions; handle NULL or live; each array NULL or
    // at least its count long, checked by `arr`/`arr_mut`; out-pointers NULL or variables;
    // FMU-state values looked up by the FMU).
    unsafe {
        match call {
            Call::SetDebugLogging { on, n, categories } => {
                let ptrs: Option<Vec<*const c_char>> =
                    categories.map(|l| l.iter().map(|s| cstr(*s)).collect());
                let p = arr(ptrs.as_deref(), n, f);
                (api.set_debug_logging)(c, boolean(on), n, p)
            }
            Call::SetupExperiment {
                tolerance_defined,
                tolerance,
                start,
                stop_defined,
                stop,
            } => (api.setup_experiment)(
                c,
                boolean(tolerance_defined),
                tolerance,
                start,
                boolean(stop_defined),
                stop,
            ),
            Call::EnterInitializationMode => (api.enter_initialization_mode)(c),
            Call::ExitInitializationMode => (api.exit_initialization_mode)(c),
            Call::Terminate => (api.terminate)(c),
            Call::Reset => (api.reset)(c),
            Call::CancelStep => (api.cancel_step)(c),
            Call::GetReal { vr, nvr, value } => {
                (api.get_real)(c, arr(vr, nvr, f), nvr, arr_mut(value, nvr, f))
            }
            Call::GetInteger { vr, nvr, value } => {
                (api.get_integer)(c, arr(vr, nvr, f), nvr, arr_mut(value, nvr, f))
            }
            Call::GetBoolean { vr, nvr, value } => {
                (api.get_boolean)(c, arr(vr, nvr, f), nvr, arr_mut(value, nvr, f))
            }
            Call::GetString { vr, nvr, value } => {
                let vp = arr(vr, nvr, f);
                match value {
                    None => (api.get_string)(c, vp, nvr, null_mut()),
                    Some(value) => {
                        assert!(nvr <= value.len(), "{f}: array shorter than its count");
                        let mut ptrs: Vec<fmi2String> = vec![null(); nvr];
                        let s = (api.get_string)(c, vp, nvr, ptrs.as_mut_ptr());
                        for (v, p) in value.iter_mut().zip(copy_strings(&ptrs)) {
                            *v = p;
                        }
                        s
                    }
                }
            }
            Call::SetReal { vr, nvr, value } => {
                (api.set_real)(c, arr(vr, nvr, f), nvr, arr(value, nvr, f))
            }
            Call::SetInteger { vr, nvr, value } => {
                (api.set_integer)(c, arr(vr, nvr, f), nvr, arr(value, nvr, f))
            }
            Call::SetBoolean { vr, nvr, value } => {
                (api.set_boolean)(c, arr(vr, nvr, f), nvr, arr(value, nvr, f))
            }
            Call::SetString { vr, nvr, value } => {
                let ptrs: Option<Vec<fmi2String>> =
                    value.map(|l| l.iter().map(|s| cstr(*s)).collect());
                (api.set_string)(c, arr(vr, nvr, f), nvr, arr(ptrs.as_deref(), nvr, f))
            }
            Call::GetFmuState { slot } => (api.get_fmu_state)(c, out(slot)),
            Call::SetFmuState { state } => (api.set_fmu_state)(c, state),
            Call::FreeFmuState { slot } => (api.free_fmu_state)(c, out(slot)),
            Call::SerializedFmuStateSize { state, size } => {
                (api.serialized_fmu_state_size)(c, state, out(size))
            }
            Call::SerializeFmuState {
                state,
                buffer,
                size,
            } => (api.serialize_fmu_state)(c, state, arr_mut(buffer, size, f).cast(), size),
            Call::DeSerializeFmuState { bytes, size, slot } => {
                (api.de_serialize_fmu_state)(c, arr(bytes, size, f).cast(), size, out(slot))
            }
            Call::GetDirectionalDerivative {
                unknowns,
                n_unknown,
                knowns,
                n_known,
                dv_known,
                dv_unknown,
            } => (api.get_directional_derivative)(
                c,
                arr(unknowns, n_unknown, f),
                n_unknown,
                arr(knowns, n_known, f),
                n_known,
                arr(dv_known, n_known, f),
                arr_mut(dv_unknown, n_unknown, f),
            ),
            Call::SetRealInputDerivatives {
                vr,
                nvr,
                order,
                value,
            } => (api.set_real_input_derivatives)(
                c,
                arr(vr, nvr, f),
                nvr,
                arr(order, nvr, f),
                arr(value, nvr, f),
            ),
            Call::GetRealOutputDerivatives {
                vr,
                nvr,
                order,
                value,
            } => (api.get_real_output_derivatives)(
                c,
                arr(vr, nvr, f),
                nvr,
                arr(order, nvr, f),
                arr_mut(value, nvr, f),
            ),
            Call::DoStep { t, h, no_set_prior } => (api.do_step)(c, t, h, boolean(no_set_prior)),
            Call::GetStatus { kind, value } => (api.get_status)(c, kind, out(value)),
            Call::GetRealStatus { kind, value } => (api.get_real_status)(c, kind, out(value)),
            Call::GetIntegerStatus { kind, value } => (api.get_integer_status)(c, kind, out(value)),
            Call::GetBooleanStatus { kind, value } => (api.get_boolean_status)(c, kind, out(value)),
            Call::GetStringStatus { kind, value } => match value {
                None => (api.get_string_status)(c, kind, null_mut()),
                Some(v) => {
                    let mut p: fmi2String = null();
                    let s = (api.get_string_status)(c, kind, &mut p);
                    *v = returned_string(p);
                    s
                }
            },
            Call::SetTime { t } => (me().set_time)(c, t),
            Call::SetContinuousStates { x, nx } => {
                (me().set_continuous_states)(c, arr(x, nx, f), nx)
            }
            Call::GetDerivatives { dx, nx } => (me().get_derivatives)(c, arr_mut(dx, nx, f), nx),
            Call::GetEventIndicators { z, ni } => {
                (me().get_event_indicators)(c, arr_mut(z, ni, f), ni)
            }
            Call::GetContinuousStates { x, nx } => {
                (me().get_continuous_states)(c, arr_mut(x, nx, f), nx)
            }
            Call::GetNominalsOfContinuousStates { x, nx } => {
                (me().get_nominals_of_continuous_states)(c, arr_mut(x, nx, f), nx)
            }
            Call::CompletedIntegratorStep {
                no_set_prior,
                enter_event_mode,
                terminate,
            } => (me().completed_integrator_step)(
                c,
                boolean(no_set_prior),
                out(enter_event_mode),
                out(terminate),
            ),
            Call::EnterEventMode => (me().enter_event_mode)(c),
            Call::NewDiscreteStates { info } => (me().new_discrete_states)(c, out(info)),
            Call::EnterContinuousTimeMode => (me().enter_continuous_time_mode)(c),
        }
    }
}

/// What [`Library::instantiate`] (a Co-Simulation slave) and [`Library::instantiate_me`] (a
/// Model Exchange instance) pass to `fmi2Instantiate` (FMI 2.0.4 §2.1.5), besides the
/// callbacks and the FMU type.
#[derive(Debug, Clone, Copy)]
pub struct InstantiateArgs<'a> {
    /// `instanceName`.
    pub name: &'a str,
    /// `fmuGUID`.
    pub guid: &'a str,
    /// `fmuResourceLocation` (`None`: NULL).
    pub resource_location: Option<&'a str>,
    /// `visible`.
    pub visible: bool,
    /// `loggingOn`.
    pub logging_on: bool,
}

/// What `fmi2NewDiscreteStates` reports ([`Instance::new_discrete_states`]; FMI 2.0.4
/// §3.2.2, `fmi2EventInfo`): the five flags, and the next time event as an `Option`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EventInfo {
    /// `newDiscreteStatesNeeded`: call `fmi2NewDiscreteStates` again (another event
    /// iteration at the same instant).
    pub new_discrete_states_needed: bool,
    /// `terminateSimulation`: the FMU asks the master to stop.
    pub terminate_simulation: bool,
    /// `nominalsOfContinuousStatesChanged`.
    pub nominals_of_continuous_states_changed: bool,
    /// `valuesOfContinuousStatesChanged`: read the states again before integrating.
    pub values_of_continuous_states_changed: bool,
    /// `nextEventTimeDefined`.
    pub next_event_time_defined: bool,
    /// `nextEventTime` (s) if `nextEventTimeDefined`, else `None`.
    pub next_event_time: Option<f64>,
}

impl EventInfo {
    /// The safe form of the C struct (any non-zero `fmi2Boolean` is `true`).
    pub fn from_raw(info: &fmi2EventInfo) -> EventInfo {
        let defined = info.nextEventTimeDefined != fmi2False;
        EventInfo {
            new_discrete_states_needed: info.newDiscreteStatesNeeded != fmi2False,
            terminate_simulation: info.terminateSimulation != fmi2False,
            nominals_of_continuous_states_changed: info.nominalsOfContinuousStatesChanged
                != fmi2False,
            values_of_continuous_states_changed: info.valuesOfContinuousStatesChanged != fmi2False,
            next_event_time_defined: defined,
            next_event_time: defined.then_some(info.nextEventTime),
        }
    }
}

/// The FMI status kinds of `fmi2Get*Status` (FMI 2.0.4 §4.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    /// `fmi2DoStepStatus`.
    DoStepStatus = 0,
    /// `fmi2PendingStatus`.
    PendingStatus = 1,
    /// `fmi2LastSuccessfulTime`.
    LastSuccessfulTime = 2,
    /// `fmi2Terminated`.
    Terminated = 3,
}

/// An FMU state (`fmi2FMUstate`) made by one [`Instance`]; only that instance accepts it. The
/// FMU frees every state it handed out with its instance.
#[derive(Debug)]
pub struct FmuState {
    ptr: fmi2FMUstate,
    owner: u64,
}

impl FmuState {
    /// The state's value, as the raw escape hatch passes it ([`crate::raw::Call`]).
    pub fn as_raw(&self) -> fmi2FMUstate {
        self.ptr
    }
}

/// One live instance of an FMU, made by [`Library::instantiate`] (or the raw hatch's
/// [`Library::raw_instantiate`]); `fmi2FreeInstance` on drop. Every typed call answers
/// `Ok` for `fmi2OK` and otherwise a [`CallError`] naming the instance, the function, the
/// status and what the FMU logged since the call began.
pub struct Instance {
    c: NonNull<c_void>,
    lib: Library,
    id: u64,
    name: String,
    log: Arc<Log>,
    // Kept until after fmi2FreeInstance (the FMU may log from it).
    _callbacks: Option<Box<fmi2CallbackFunctions>>,
}

// SAFETY: an instance may move to another thread; it is never called by two threads at once
// (it is not `Sync`, and every call borrows it). FMI 2.0 ties an instance to no thread; what it
// excludes is overlapping calls on one instance (the master's obligation of
// fmi2-export/src/ffi.rs), and the FMUs of this workspace keep no thread-local state
// (docs/reliability.md, "Threads"). Its log is an `Arc<Log>` behind a mutex.
unsafe impl Send for Instance {}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("library", &self.lib)
            .finish()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `c` is the live component of this instance, freed only here.
        unsafe { (self.lib.api().free_instance)(self.c.as_ptr()) };
    }
}

impl Instance {
    #[inline(always)]
    fn f(&self) -> &Fmi2Api {
        self.lib.api()
    }

    #[inline(always)]
    fn c(&self) -> fmi2Component {
        self.c.as_ptr()
    }

    /// `Ok` for `fmi2OK`, else the error (out of line: the step loop pays a compare and a
    /// branch per call, as a C master's `if (status != fmi2OK)`).
    #[inline(always)]
    fn check(&self, function: &'static str, s: fmi2Status, mark: usize) -> Result<(), CallError> {
        if s == fmi2OK {
            Ok(())
        } else {
            Err(self.failed(function, Some(Status::from_raw(s)), String::new(), mark))
        }
    }

    #[cold]
    #[inline(never)]
    fn failed(
        &self,
        function: &'static str,
        status: Option<Status>,
        detail: String,
        mark: usize,
    ) -> CallError {
        CallError::new(&self.name, function, status, detail, self.log.since(mark))
    }

    /// The instance name passed to `fmi2Instantiate` (empty for NULL).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The record of every message the FMU logged for this instance (empty unless its
    /// environment is [`Environment::Instance`]).
    pub fn log(&self) -> &Arc<Log> {
        &self.log
    }

    /// The library the instance belongs to.
    pub fn library(&self) -> &Library {
        &self.lib
    }

    /// The handle's address (e.g. to pass it where an FMU state is expected, raw hatch).
    pub fn addr(&self) -> usize {
        self.c.as_ptr() as usize
    }

    /// The raw escape hatch on this instance ([`crate::raw`]).
    pub fn raw(&self, call: Call<'_>) -> Status {
        Status::from_raw(exec(&self.lib, self.c(), call))
    }

    /// `fmi2SetDebugLogging(c, on, n, categories)`; no categories: all of them.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), CallError> {
        let mark = self.log.len();
        let names = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| {
                self.failed(
                    "fmi2SetDebugLogging",
                    None,
                    "a category contains a NUL byte".into(),
                    mark,
                )
            })?;
        let ptrs: Vec<fmi2String> = names.iter().map(|n| n.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` live C strings (module docs).
        let s = unsafe {
            (self.f().set_debug_logging)(self.c(), boolean(on), ptrs.len(), ptrs.as_ptr())
        };
        self.check("fmi2SetDebugLogging", s, mark)
    }

    /// `fmi2SetupExperiment`; `None` is "not defined" (passed as `fmi2False` and 0.0).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: scalars only.
        let s = unsafe {
            (self.f().setup_experiment)(
                self.c(),
                boolean(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                boolean(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s, mark)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (self.f().enter_initialization_mode)(self.c()) };
        self.check("fmi2EnterInitializationMode", s, mark)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (self.f().exit_initialization_mode)(self.c()) };
        self.check("fmi2ExitInitializationMode", s, mark)
    }

    /// `fmi2SetupExperiment(no tolerance, start, no stop time)`, then Enter and
    /// ExitInitializationMode.
    pub fn initialize(&mut self, start: f64) -> Result<(), CallError> {
        self.setup_experiment(None, start, None)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (self.f().terminate)(self.c()) };
        self.check("fmi2Terminate", s, mark)
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (self.f().reset)(self.c()) };
        self.check("fmi2Reset", s, mark)
    }

    /// `fmi2CancelStep`.
    pub fn cancel_step(&mut self) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (self.f().cancel_step)(self.c()) };
        self.check("fmi2CancelStep", s, mark)
    }

    /// `fmi2GetReal` of `vrs` into `values`. Panics if the lengths differ (a bug of the
    /// caller). Allocates nothing.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len(), "fmi2GetReal: vr and value lengths");
        let mark = self.log.len();
        // SAFETY: both arrays have `vrs.len()` elements.
        let s =
            unsafe { (self.f().get_real)(self.c(), vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.check("fmi2GetReal", s, mark)
    }

    /// `fmi2GetInteger` of `vrs` into `values` (same lengths).
    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError> {
        assert_eq!(
            vrs.len(),
            values.len(),
            "fmi2GetInteger: vr and value lengths"
        );
        let mark = self.log.len();
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().get_integer)(self.c(), vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetInteger", s, mark)
    }

    /// `fmi2GetBoolean` of `vrs` into `values` (same lengths; any non-zero `fmi2Boolean` is
    /// `true`).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), CallError> {
        assert_eq!(
            vrs.len(),
            values.len(),
            "fmi2GetBoolean: vr and value lengths"
        );
        let mark = self.log.len();
        let mut raw = vec![fmi2False; vrs.len()];
        // SAFETY: both arrays have `vrs.len()` elements.
        let s =
            unsafe { (self.f().get_boolean)(self.c(), vrs.as_ptr(), vrs.len(), raw.as_mut_ptr()) };
        self.check("fmi2GetBoolean", s, mark)?;
        for (v, r) in values.iter_mut().zip(raw) {
            *v = r != fmi2False;
        }
        Ok(())
    }

    /// `fmi2GetString` of `vrs`: the strings, copied (a NULL one is an error).
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, CallError> {
        let mark = self.log.len();
        let mut ptrs: Vec<fmi2String> = vec![null(); vrs.len()];
        // SAFETY: both arrays have `vrs.len()` elements; the strings are copied before the
        // next call (module docs).
        let s =
            unsafe { (self.f().get_string)(self.c(), vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) };
        self.check("fmi2GetString", s, mark)?;
        copy_strings(&ptrs)
            .into_iter()
            .map(|s| {
                s.ok_or_else(|| {
                    self.failed(
                        "fmi2GetString",
                        Some(Status::Ok),
                        "a NULL string".into(),
                        mark,
                    )
                })
            })
            .collect()
    }

    /// `fmi2SetReal` of `vrs` to `values`. Panics if the lengths differ (a bug of the
    /// caller). Allocates nothing.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len(), "fmi2SetReal: vr and value lengths");
        let mark = self.log.len();
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe { (self.f().set_real)(self.c(), vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s, mark)
    }

    /// `fmi2SetInteger` of `vrs` to `values` (same lengths).
    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        assert_eq!(
            vrs.len(),
            values.len(),
            "fmi2SetInteger: vr and value lengths"
        );
        let mark = self.log.len();
        // SAFETY: both arrays have `vrs.len()` elements.
        let s =
            unsafe { (self.f().set_integer)(self.c(), vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetInteger", s, mark)
    }

    /// `fmi2SetBoolean` of `vrs` to `values` (same lengths).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), CallError> {
        assert_eq!(
            vrs.len(),
            values.len(),
            "fmi2SetBoolean: vr and value lengths"
        );
        let mark = self.log.len();
        let raw: Vec<fmi2Boolean> = values.iter().map(|&b| boolean(b)).collect();
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe { (self.f().set_boolean)(self.c(), vrs.as_ptr(), vrs.len(), raw.as_ptr()) };
        self.check("fmi2SetBoolean", s, mark)
    }

    /// `fmi2SetString` of `vrs` to `values` (same lengths).
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), CallError> {
        assert_eq!(
            vrs.len(),
            values.len(),
            "fmi2SetString: vr and value lengths"
        );
        let mark = self.log.len();
        let strings = values
            .iter()
            .map(|v| CString::new(*v))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| {
                self.failed(
                    "fmi2SetString",
                    None,
                    "a value contains a NUL byte".into(),
                    mark,
                )
            })?;
        let ptrs: Vec<fmi2String> = strings.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: both arrays have `vrs.len()` elements, the strings live for the call.
        let s = unsafe { (self.f().set_string)(self.c(), vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s, mark)
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint)`. Allocates nothing.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64, no_set_prior: bool) -> Result<(), CallError> {
        let mark = self.log.len();
        // SAFETY: scalars only.
        let s = unsafe { (self.f().do_step)(self.c(), t, h, boolean(no_set_prior)) };
        self.check("fmi2DoStep", s, mark)
    }

    fn state(&self, ptr: fmi2FMUstate) -> Option<FmuState> {
        (!ptr.is_null()).then_some(FmuState {
            ptr,
            owner: self.id,
        })
    }

    /// The raw pointer of `state` if this instance made it, else the error (no call).
    fn own(&self, state: &FmuState, function: &'static str) -> Result<fmi2FMUstate, CallError> {
        if state.owner == self.id {
            Ok(state.ptr)
        } else {
            Err(self.failed(
                function,
                None,
                "an FMU state of another instance".into(),
                self.log.len(),
            ))
        }
    }

    /// `fmi2GetFMUstate` into a new state (`*FMUstate = NULL` on entry).
    pub fn get_fmu_state(&mut self) -> Result<FmuState, CallError> {
        let mark = self.log.len();
        let mut ptr: fmi2FMUstate = null_mut();
        // SAFETY: `ptr` is a valid out-pointer.
        let s = unsafe { (self.f().get_fmu_state)(self.c(), &mut ptr) };
        self.check("fmi2GetFMUstate", s, mark)?;
        self.state(ptr).ok_or_else(|| {
            self.failed(
                "fmi2GetFMUstate",
                Some(Status::Ok),
                "a NULL state".into(),
                mark,
            )
        })
    }

    /// `fmi2SetFMUstate`; an error without a call for a state of another instance.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), CallError> {
        let ptr = self.own(state, "fmi2SetFMUstate")?;
        let mark = self.log.len();
        // SAFETY: `ptr` is a live state of this instance.
        let s = unsafe { (self.f().set_fmu_state)(self.c(), ptr) };
        self.check("fmi2SetFMUstate", s, mark)
    }

    /// `fmi2FreeFMUstate`; an error without a call for a state of another instance.
    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<(), CallError> {
        let mut ptr = self.own(&state, "fmi2FreeFMUstate")?;
        let mark = self.log.len();
        // SAFETY: `ptr` is a live state of this instance, consumed here.
        let s = unsafe { (self.f().free_fmu_state)(self.c(), &mut ptr) };
        self.check("fmi2FreeFMUstate", s, mark)
    }

    /// `fmi2SerializedFMUstateSize` then `fmi2SerializeFMUstate`: the bytes.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, CallError> {
        let ptr = self.own(state, "fmi2SerializedFMUstateSize")?;
        let mark = self.log.len();
        let mut size = 0usize;
        // SAFETY: `ptr` is a live state of this instance; `size` a valid out-pointer.
        let s = unsafe { (self.f().serialized_fmu_state_size)(self.c(), ptr, &mut size) };
        self.check("fmi2SerializedFMUstateSize", s, mark)?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has `size` writable bytes; `ptr` is a live state of this instance.
        let s = unsafe {
            (self.f().serialize_fmu_state)(self.c(), ptr, bytes.as_mut_ptr().cast(), size)
        };
        self.check("fmi2SerializeFMUstate", s, mark)?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state (`*FMUstate = NULL` on entry).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, CallError> {
        let mark = self.log.len();
        let mut ptr: fmi2FMUstate = null_mut();
        // SAFETY: `bytes` has `bytes.len()` readable bytes; `ptr` is a valid out-pointer.
        let s = unsafe {
            (self.f().de_serialize_fmu_state)(
                self.c(),
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut ptr,
            )
        };
        self.check("fmi2DeSerializeFMUstate", s, mark)?;
        self.state(ptr).ok_or_else(|| {
            self.failed(
                "fmi2DeSerializeFMUstate",
                Some(Status::Ok),
                "a NULL state".into(),
                mark,
            )
        })
    }

    /// The Model Exchange functions, or the error of `function` without a call (a
    /// Co-Simulation-only library).
    #[inline(always)]
    fn me(&self, function: &'static str) -> Result<&Fmi2MeApi, CallError> {
        match self.lib.me_api() {
            Some(me) => Ok(me),
            None => Err(self.no_me(function)),
        }
    }

    #[cold]
    #[inline(never)]
    fn no_me(&self, function: &'static str) -> CallError {
        self.failed(
            function,
            None,
            "the library does not export the FMI 2.0 Model Exchange functions".into(),
            self.log.len(),
        )
    }

    /// `fmi2SetTime(time)` (Model Exchange). Allocates nothing.
    #[inline]
    pub fn set_time(&mut self, time: f64) -> Result<(), CallError> {
        let me = self.me("fmi2SetTime")?;
        let mark = self.log.len();
        // SAFETY: scalars only.
        let s = unsafe { (me.set_time)(self.c(), time) };
        self.check("fmi2SetTime", s, mark)
    }

    /// `fmi2SetContinuousStates(x, nx = x.len())` (Model Exchange). Allocates nothing.
    #[inline]
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), CallError> {
        let me = self.me("fmi2SetContinuousStates")?;
        let mark = self.log.len();
        // SAFETY: `x` has `x.len()` elements.
        let s = unsafe { (me.set_continuous_states)(self.c(), x.as_ptr(), x.len()) };
        self.check("fmi2SetContinuousStates", s, mark)
    }

    /// `fmi2GetDerivatives(dx, nx = dx.len())` (Model Exchange). Allocates nothing.
    #[inline]
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), CallError> {
        let me = self.me("fmi2GetDerivatives")?;
        let mark = self.log.len();
        // SAFETY: `dx` has `dx.len()` writable elements.
        let s = unsafe { (me.get_derivatives)(self.c(), dx.as_mut_ptr(), dx.len()) };
        self.check("fmi2GetDerivatives", s, mark)
    }

    /// `fmi2GetEventIndicators(z, ni = z.len())` (Model Exchange). Allocates nothing.
    #[inline]
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), CallError> {
        let me = self.me("fmi2GetEventIndicators")?;
        let mark = self.log.len();
        // SAFETY: `z` has `z.len()` writable elements.
        let s = unsafe { (me.get_event_indicators)(self.c(), z.as_mut_ptr(), z.len()) };
        self.check("fmi2GetEventIndicators", s, mark)
    }

    /// `fmi2GetContinuousStates(x, nx = x.len())` (Model Exchange). Allocates nothing.
    #[inline]
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), CallError> {
        let me = self.me("fmi2GetContinuousStates")?;
        let mark = self.log.len();
        // SAFETY: `x` has `x.len()` writable elements.
        let s = unsafe { (me.get_continuous_states)(self.c(), x.as_mut_ptr(), x.len()) };
        self.check("fmi2GetContinuousStates", s, mark)
    }

    /// `fmi2GetNominalsOfContinuousStates(x_nominal, nx = x_nominal.len())` (Model Exchange).
    pub fn get_nominals_of_continuous_states(
        &mut self,
        x_nominal: &mut [f64],
    ) -> Result<(), CallError> {
        let me = self.me("fmi2GetNominalsOfContinuousStates")?;
        let mark = self.log.len();
        // SAFETY: `x_nominal` has `x_nominal.len()` writable elements.
        let s = unsafe {
            (me.get_nominals_of_continuous_states)(
                self.c(),
                x_nominal.as_mut_ptr(),
                x_nominal.len(),
            )
        };
        self.check("fmi2GetNominalsOfContinuousStates", s, mark)
    }

    /// `fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint)` (Model Exchange):
    /// `(enterEventMode, terminateSimulation)`. Allocates nothing.
    #[inline]
    pub fn completed_integrator_step(
        &mut self,
        no_set_prior: bool,
    ) -> Result<(bool, bool), CallError> {
        let me = self.me("fmi2CompletedIntegratorStep")?;
        let mark = self.log.len();
        let (mut enter, mut terminate) = (fmi2False, fmi2False);
        // SAFETY: two valid out-pointers.
        let s = unsafe {
            (me.completed_integrator_step)(
                self.c(),
                boolean(no_set_prior),
                &mut enter,
                &mut terminate,
            )
        };
        self.check("fmi2CompletedIntegratorStep", s, mark)?;
        Ok((enter != fmi2False, terminate != fmi2False))
    }

    /// `fmi2EnterEventMode` (Model Exchange).
    pub fn enter_event_mode(&mut self) -> Result<(), CallError> {
        let me = self.me("fmi2EnterEventMode")?;
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (me.enter_event_mode)(self.c()) };
        self.check("fmi2EnterEventMode", s, mark)
    }

    /// `fmi2NewDiscreteStates` (Model Exchange): the event info it filled in (every field
    /// starts false / 0 before the call).
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, CallError> {
        let me = self.me("fmi2NewDiscreteStates")?;
        let mark = self.log.len();
        let mut info = fmi2EventInfo::default();
        // SAFETY: a valid out-pointer.
        let s = unsafe { (me.new_discrete_states)(self.c(), &mut info) };
        self.check("fmi2NewDiscreteStates", s, mark)?;
        Ok(EventInfo::from_raw(&info))
    }

    /// `fmi2EnterContinuousTimeMode` (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), CallError> {
        let me = self.me("fmi2EnterContinuousTimeMode")?;
        let mark = self.log.len();
        // SAFETY: the live handle only.
        let s = unsafe { (me.enter_continuous_time_mode)(self.c()) };
        self.check("fmi2EnterContinuousTimeMode", s, mark)
    }

    /// `fmi2GetStatus(kind)`.
    pub fn get_status(&mut self, kind: StatusKind) -> Result<Status, CallError> {
        let mark = self.log.len();
        let mut v = fmi2OK;
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.f().get_status)(self.c(), kind as u32, &mut v) };
        self.check("fmi2GetStatus", s, mark)?;
        Ok(Status::from_raw(v))
    }

    /// `fmi2GetRealStatus(kind)`.
    pub fn get_real_status(&mut self, kind: StatusKind) -> Result<f64, CallError> {
        let mark = self.log.len();
        let mut v = f64::NAN;
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.f().get_real_status)(self.c(), kind as u32, &mut v) };
        self.check("fmi2GetRealStatus", s, mark)?;
        Ok(v)
    }

    /// `fmi2GetIntegerStatus(kind)`.
    pub fn get_integer_status(&mut self, kind: StatusKind) -> Result<i32, CallError> {
        let mark = self.log.len();
        let mut v = 0;
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.f().get_integer_status)(self.c(), kind as u32, &mut v) };
        self.check("fmi2GetIntegerStatus", s, mark)?;
        Ok(v)
    }

    /// `fmi2GetBooleanStatus(kind)`.
    pub fn get_boolean_status(&mut self, kind: StatusKind) -> Result<bool, CallError> {
        let mark = self.log.len();
        let mut v = fmi2False;
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.f().get_boolean_status)(self.c(), kind as u32, &mut v) };
        self.check("fmi2GetBooleanStatus", s, mark)?;
        Ok(v != fmi2False)
    }

    /// `fmi2GetStringStatus(kind)`: the string, copied (`None`: NULL).
    pub fn get_string_status(&mut self, kind: StatusKind) -> Result<Option<String>, CallError> {
        let mark = self.log.len();
        let mut v: fmi2String = null();
        // SAFETY: a valid out-pointer; the string is copied before the next call.
        let s = unsafe { (self.f().get_string_status)(self.c(), kind as u32, &mut v) };
        self.check("fmi2GetStringStatus", s, mark)?;
        Ok(returned_string(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The C logger formats its variadic arguments with `vsnprintf` (integers, strings,
    /// doubles: the cases where the Windows x64 variadic convention differs), turns `%%` into
    /// `%`, and passes instance name, status and category through to the sink unchanged; a
    /// message longer than its stack buffer is formatted on the heap, in full; a NULL
    /// environment goes to the thread's log, and so does the opaque marker.
    #[test]
    fn c_logger_formats_varargs() {
        let log = Log::default();
        let env: fmi2ComponentEnvironment = std::ptr::from_ref(&log).cast_mut().cast();
        let long = CString::new("x".repeat(5000)).unwrap();
        let _ = crate::take_thread_log();
        // SAFETY: NUL-terminated strings; the format's conversions match the arguments; `env`
        // points to `log`, alive for the calls.
        unsafe {
            fmi2_loader_logger(
                env,
                c"inst 100%".as_ptr(),
                fmi2_export::ffi::fmi2Warning,
                c"logAll".as_ptr(),
                c"n=%d s=%s x=%.3f y=%g %%".as_ptr(),
                42 as std::ffi::c_int,
                c"str".as_ptr(),
                1.5f64,
                -2.25e-300f64,
            );
            fmi2_loader_logger(
                env,
                c"inst".as_ptr(),
                fmi2_export::ffi::fmi2OK,
                c"logEvents".as_ptr(),
                c"[%s]".as_ptr(),
                long.as_ptr(),
            );
            fmi2_loader_logger(
                null_mut(),
                c"thread".as_ptr(),
                fmi2_export::ffi::fmi2Error,
                c"logAll".as_ptr(),
                c"no environment".as_ptr(),
            );
            fmi2_loader_logger(
                std::ptr::from_ref(&OPAQUE).cast_mut().cast(),
                null(),
                fmi2_export::ffi::fmi2OK,
                c"logAll".as_ptr(),
                c"opaque".as_ptr(),
            );
        }
        let records = log.records();
        assert_eq!(records.len(), 2);
        assert_eq!(
            records[0],
            LogRecord {
                status: Status::Warning,
                category: "logAll".to_owned(),
                instance: "inst 100%".to_owned(),
                message: "n=42 s=str x=1.500 y=-2.25e-300 %".to_owned(),
            }
        );
        assert_eq!(records[1].message.len(), 5002);
        assert!(records[1].message.starts_with("[x") && records[1].message.ends_with("x]"));
        let thread = crate::take_thread_log();
        assert_eq!(thread.len(), 2);
        assert_eq!(
            (
                thread[0].status,
                thread[0].instance.as_str(),
                thread[0].message.as_str()
            ),
            (Status::Error, "thread", "no environment")
        );
        assert_eq!(
            (thread[1].instance.as_str(), thread[1].message.as_str()),
            ("(NULL)", "opaque")
        );
    }

    /// The safe event info: each C flag by itself (any non-zero is true), the next event
    /// time only when defined.
    #[test]
    fn event_info_reads_each_flag_and_the_time_only_when_defined() {
        let mut raw = fmi2EventInfo {
            nextEventTime: 0.25,
            ..fmi2EventInfo::default()
        };
        assert_eq!(EventInfo::from_raw(&raw), EventInfo::default());
        raw.newDiscreteStatesNeeded = 1;
        raw.valuesOfContinuousStatesChanged = 7;
        raw.nextEventTimeDefined = fmi2True;
        assert_eq!(
            EventInfo::from_raw(&raw),
            EventInfo {
                new_discrete_states_needed: true,
                terminate_simulation: false,
                nominals_of_continuous_states_changed: false,
                values_of_continuous_states_changed: true,
                next_event_time_defined: true,
                next_event_time: Some(0.25),
            }
        );
        raw = fmi2EventInfo {
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            ..fmi2EventInfo::default()
        };
        let info = EventInfo::from_raw(&raw);
        assert!(info.terminate_simulation && info.nominals_of_continuous_states_changed);
        assert_eq!(info.next_event_time, None);
    }

    #[test]
    fn a_count_longer_than_its_array_panics_before_the_call() {
        let v = [1u32, 2];
        assert_eq!(arr(Some(&v[..]), 2, "f"), v.as_ptr());
        assert!(arr::<u32>(None, 5, "f").is_null());
        let e = std::panic::catch_unwind(|| arr(Some(&v[..]), 3, "fmi2GetReal")).unwrap_err();
        assert_eq!(
            e.downcast_ref::<String>().map(String::as_str),
            Some("fmi2GetReal: array of 2 shorter than its count 3")
        );
    }
}
