//! The only `unsafe` code of the master: loading an FMU's shared library (with `fmi2-loader`,
//! which resolves its 34 FMI 2.0 functions into an `Fmi2Api` table), calling the functions,
//! and the Rust end of the C logger.
//!
//! Safety argument of the wrappers, relied on by every `unsafe` block below:
//! - a [`Library`] keeps its `fmi2_loader::Library` (the loaded binary and its table) alive as
//!   long as any [`Instance`] of it exists (an instance borrows the library), and the table is
//!   never copied out of it, so the function pointers stay valid;
//! - the function pointer types are those of `fmi2_loader::Fmi2Api`: the FMI 2.0 signatures
//!   of `fmi2FunctionTypes.h`, written with the `#[repr(C)]` types of `fmi2_export::ffi` (the
//!   FMU side checks those against `fmi-sys` at compile time);
//! - an [`Instance`] holds the non-NULL component `fmi2Instantiate` returned, frees it exactly
//!   once (on drop), and never hands it out;
//! - the callback struct and the log record (`componentEnvironment`) are heap objects owned
//!   by the instance, so they outlive every callback of the FMU, `fmi2FreeInstance` included;
//! - every array passed with a count is a Rust slice of exactly that length, and every string
//!   a `CString` alive for the call;
//! - an [`FmuState`] is only passed to the instance that made it (checked by an id).
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_void};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use fmi2_export::ffi::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2ComponentEnvironment,
    fmi2FMUstate, fmi2False, fmi2Status, fmi2String, fmi2True,
};

use fmi2_loader::Fmi2Api;

use crate::log::{Log, LogRecord, Status};

unsafe extern "C" {
    /// The variadic logger of `src/logger.c`: formats `message` with its arguments
    /// (`vsnprintf`) and passes the result to [`scara_abi_log_sink`].
    fn scara_abi_logger(
        component_environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

/// Called by the C logger with the formatted message: appends a [`LogRecord`] to the [`Log`]
/// that `component_environment` points to (NULL: the message is dropped). Never unwinds.
#[unsafe(no_mangle)]
extern "C" fn scara_abi_log_sink(
    component_environment: *mut c_void,
    instance_name: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| -> String {
        if p.is_null() {
            "(NULL)".to_owned()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings valid for the call (FMI 2.0
            // §2.1.5), and the C logger passes its own NUL-terminated buffer as `message`.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let log = component_environment.cast::<Log>().cast_const();
    if log.is_null() || !log.is_aligned() {
        return;
    }
    let record = LogRecord {
        status: Status::from_raw(status),
        category: text(category),
        instance: text(instance_name),
        message: text(message),
    };
    // SAFETY: every componentEnvironment this master passes is `Arc::as_ptr` of a `Log` that
    // the instance (or the failed instantiation's caller) keeps alive across every call.
    unsafe { &*log }.push(record);
}

pub(crate) use fmi2_loader::FMI2_FUNCTIONS;

/// A loaded FMU shared library with its FMI 2.0 functions.
pub(crate) struct Library(fmi2_loader::Library);

impl std::fmt::Debug for Library {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Library")
            .field("path", &self.0.path())
            .finish()
    }
}

fn bool_arg(b: bool) -> fmi2Boolean {
    if b { fmi2True } else { fmi2False }
}

fn c_string(what: &str, s: &str) -> Result<CString, String> {
    CString::new(s).map_err(|_| format!("{what} contains a NUL byte"))
}

/// The C string an FMU returned, or `(NULL)`.
fn returned_string(p: *const c_char) -> String {
    if p.is_null() {
        return "(NULL)".to_owned();
    }
    // SAFETY: fmi2GetVersion/fmi2GetTypesPlatform return static NUL-terminated strings
    // (FMI 2.0.4 §2.1.4).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// What `fmi2Instantiate` gets (FMI 2.0.4 §2.1.5), besides the callbacks.
#[derive(Debug, Clone)]
pub(crate) struct InstantiateArgs<'a> {
    pub(crate) name: &'a str,
    pub(crate) guid: &'a str,
    pub(crate) resource_location: Option<&'a str>,
    pub(crate) visible: bool,
    pub(crate) logging_on: bool,
}

impl Library {
    /// Loads the shared library at `path` and resolves every function of [`FMI2_FUNCTIONS`]
    /// (`fmi2-loader`).
    pub(crate) fn load(path: &Path) -> Result<Library, String> {
        // SAFETY: `path` is the binary of an FMU's archive, meant to be loaded into an
        // importer this way (FMI 2.0.4 §2.1.1, §2.3): these FMUs run no code of their own at
        // load time and export the FMI 2.0 functions with their signatures. The table is only
        // used through `self` (an `Instance` borrows it), so never after the library is gone.
        let lib = unsafe { fmi2_loader::Library::load(path) }.map_err(|e| e.to_string())?;
        Ok(Library(lib))
    }

    fn api(&self) -> &Fmi2Api {
        self.0.api()
    }

    /// `fmi2GetVersion`.
    pub(crate) fn version(&self) -> String {
        // SAFETY: no arguments; see the module's safety argument.
        returned_string(unsafe { (self.api().get_version)() })
    }

    /// `fmi2GetTypesPlatform`.
    pub(crate) fn types_platform(&self) -> String {
        // SAFETY: no arguments; see the module's safety argument.
        returned_string(unsafe { (self.api().get_types_platform)() })
    }

    /// `fmi2Instantiate` of a Co-Simulation slave with the C logger, `allocateMemory` and
    /// `freeMemory` NULL (the FMUs declare `canNotUseMemoryManagementFunctions`),
    /// `stepFinished` NULL, and `componentEnvironment` pointing to `log`. `Ok(None)` if it
    /// returned NULL; `Err` if an argument cannot be a C string.
    pub(crate) fn instantiate(
        &self,
        args: &InstantiateArgs<'_>,
        log: Arc<Log>,
    ) -> Result<Option<Instance<'_>>, String> {
        let name = c_string("instance name", args.name)?;
        let guid = c_string("GUID", args.guid)?;
        let location = args
            .resource_location
            .map(|l| c_string("resource location", l))
            .transpose()?;
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(scara_abi_logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: Arc::as_ptr(&log).cast_mut().cast(),
        });
        // SAFETY: every string is a live CString (or NULL for no resource location), the
        // callbacks are a live box kept by the instance, and `componentEnvironment` is the
        // `Log` the instance keeps alive (see the module's safety argument).
        let c = unsafe {
            (self.api().instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                location.as_ref().map_or(std::ptr::null(), |l| l.as_ptr()),
                &*callbacks,
                bool_arg(args.visible),
                bool_arg(args.logging_on),
            )
        };
        if c.is_null() {
            return Ok(None);
        }
        static NEXT_ID: AtomicU64 = AtomicU64::new(1);
        Ok(Some(Instance {
            lib: self,
            c,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            name: args.name.to_owned(),
            log,
            _callbacks: callbacks,
        }))
    }
}

/// An FMU state (`fmi2FMUstate`) made by one [`Instance`]; only that instance accepts it.
/// The FMU frees every state it handed out with its instance.
#[derive(Debug)]
pub(crate) struct FmuState {
    ptr: fmi2FMUstate,
    owner: u64,
}

/// One live Co-Simulation instance. Dropping it calls `fmi2FreeInstance`.
pub(crate) struct Instance<'lib> {
    lib: &'lib Library,
    c: fmi2Component,
    id: u64,
    name: String,
    log: Arc<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl std::fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("library", &self.lib.0.path())
            .finish()
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is the live component of this instance, freed only here.
        unsafe { (self.lib.api().free_instance)(self.c) };
    }
}

impl Instance<'_> {
    fn f(&self) -> &Fmi2Api {
        self.lib.api()
    }

    /// The instance name passed to `fmi2Instantiate`.
    pub(crate) fn name(&self) -> &str {
        &self.name
    }

    /// The record of every message the FMU logged for this instance.
    pub(crate) fn log(&self) -> &Arc<Log> {
        &self.log
    }

    /// `fmi2SetDebugLogging(c, on, n, categories)`.
    pub(crate) fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let Ok(names) = categories
            .iter()
            .map(|c| c_string("category", c))
            .collect::<Result<Vec<_>, _>>()
        else {
            return Status::Error;
        };
        let ptrs: Vec<fmi2String> = names.iter().map(|n| n.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` live C strings (`names`).
        Status::from_raw(unsafe {
            (self.f().set_debug_logging)(self.c, bool_arg(on), ptrs.len(), ptrs.as_ptr())
        })
    }

    /// `fmi2SetupExperiment`; `None` is "not defined" (passed as `fmi2False` and 0.0).
    pub(crate) fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: scalar arguments only.
        Status::from_raw(unsafe {
            (self.f().setup_experiment)(
                self.c,
                bool_arg(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                bool_arg(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub(crate) fn enter_initialization_mode(&mut self) -> Status {
        // SAFETY: the live component only.
        Status::from_raw(unsafe { (self.f().enter_initialization_mode)(self.c) })
    }

    /// `fmi2ExitInitializationMode`.
    pub(crate) fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY: the live component only.
        Status::from_raw(unsafe { (self.f().exit_initialization_mode)(self.c) })
    }

    /// `fmi2Terminate`.
    pub(crate) fn terminate(&mut self) -> Status {
        // SAFETY: the live component only.
        Status::from_raw(unsafe { (self.f().terminate)(self.c) })
    }

    /// `fmi2GetReal`. Panics if the slices differ in length (a bug of the caller).
    pub(crate) fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "fmi2GetReal: vr and value lengths");
        // SAFETY: both arrays have `vrs.len()` elements.
        Status::from_raw(unsafe {
            (self.f().get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetReal`. Panics if the slices differ in length (a bug of the caller).
    pub(crate) fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "fmi2SetReal: vr and value lengths");
        // SAFETY: both arrays have `vrs.len()` elements.
        Status::from_raw(unsafe {
            (self.f().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    /// `fmi2SetInteger`. Panics if the slices differ in length (a bug of the caller).
    pub(crate) fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "fmi2SetInteger: vr and value lengths"
        );
        // SAFETY: both arrays have `vrs.len()` elements.
        Status::from_raw(unsafe {
            (self.f().set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint)`.
    pub(crate) fn do_step(&mut self, t: f64, h: f64, no_set_prior: bool) -> Status {
        // SAFETY: scalar arguments only.
        Status::from_raw(unsafe { (self.f().do_step)(self.c, t, h, bool_arg(no_set_prior)) })
    }

    /// `fmi2GetFMUstate` into a new state (`*FMUstate = NULL` on entry).
    pub(crate) fn get_fmu_state(&mut self) -> (Status, Option<FmuState>) {
        let mut ptr: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `ptr` is a valid out-pointer for the call.
        let status = Status::from_raw(unsafe { (self.f().get_fmu_state)(self.c, &mut ptr) });
        (status, self.state(ptr))
    }

    fn state(&self, ptr: fmi2FMUstate) -> Option<FmuState> {
        (!ptr.is_null()).then_some(FmuState {
            ptr,
            owner: self.id,
        })
    }

    /// The raw pointer of `state`, if this instance made it.
    fn own(&self, state: &FmuState) -> Option<fmi2FMUstate> {
        (state.owner == self.id).then_some(state.ptr)
    }

    /// `fmi2SetFMUstate`; `Error` without a call for a state of another instance.
    pub(crate) fn set_fmu_state(&mut self, state: &FmuState) -> Status {
        let Some(ptr) = self.own(state) else {
            return Status::Error;
        };
        // SAFETY: `ptr` is a state this instance handed out and has not freed.
        Status::from_raw(unsafe { (self.f().set_fmu_state)(self.c, ptr) })
    }

    /// `fmi2FreeFMUstate`; `Error` without a call for a state of another instance.
    pub(crate) fn free_fmu_state(&mut self, state: FmuState) -> Status {
        let Some(mut ptr) = self.own(&state) else {
            return Status::Error;
        };
        // SAFETY: `ptr` is a live state of this instance, consumed here.
        Status::from_raw(unsafe { (self.f().free_fmu_state)(self.c, &mut ptr) })
    }

    /// `fmi2SerializedFMUstateSize` then `fmi2SerializeFMUstate`: the bytes, or the first
    /// failing status and the function's name.
    pub(crate) fn serialize_fmu_state(
        &mut self,
        state: &FmuState,
    ) -> Result<Vec<u8>, (&'static str, Status)> {
        let Some(ptr) = self.own(state) else {
            return Err(("fmi2SerializedFMUstateSize", Status::Error));
        };
        let mut size = 0usize;
        // SAFETY: `ptr` is a live state of this instance; `size` a valid out-pointer.
        let status = Status::from_raw(unsafe {
            (self.f().serialized_fmu_state_size)(self.c, ptr, &mut size)
        });
        if status != Status::Ok {
            return Err(("fmi2SerializedFMUstateSize", status));
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has `size` writable bytes; `ptr` is a live state of this instance.
        let status = Status::from_raw(unsafe {
            (self.f().serialize_fmu_state)(self.c, ptr, bytes.as_mut_ptr().cast(), size)
        });
        if status != Status::Ok {
            return Err(("fmi2SerializeFMUstate", status));
        }
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state (`*FMUstate = NULL` on entry).
    pub(crate) fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> (Status, Option<FmuState>) {
        let mut ptr: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` has `bytes.len()` readable bytes; `ptr` is a valid out-pointer.
        let status = Status::from_raw(unsafe {
            (self.f().de_serialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut ptr)
        });
        (status, self.state(ptr))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The C logger formats its variadic arguments with `vsnprintf` (integers, strings,
    /// doubles: the cases where the Windows x64 variadic convention differs), turns `%%` into
    /// `%`, and passes instance name, status and category through to the sink unchanged;
    /// a message longer than its stack buffer is formatted on the heap, in full.
    #[test]
    fn c_logger_formats_varargs() {
        let log = Log::default();
        let env: fmi2ComponentEnvironment = std::ptr::from_ref(&log).cast_mut().cast();
        let long = "x".repeat(5000);
        let long = CString::new(long).unwrap();
        // SAFETY: NUL-terminated strings; the format's conversions match the arguments; `env`
        // points to `log`, alive for the calls.
        unsafe {
            scara_abi_logger(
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
            scara_abi_logger(
                env,
                c"inst".as_ptr(),
                fmi2_export::ffi::fmi2OK,
                c"logEvents".as_ptr(),
                c"[%s]".as_ptr(),
                long.as_ptr(),
            );
            scara_abi_logger(
                std::ptr::null_mut(),
                c"dropped".as_ptr(),
                0,
                c"logAll".as_ptr(),
                c"no environment".as_ptr(),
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
    }
}
