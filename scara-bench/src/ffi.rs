//! The only `unsafe` code of the benchmarks: `dlopen`/`dlsym` of a packaged FMU and the raw
//! calls of its FMI 2.0 functions.
//!
//! Safety argument of the wrappers: a [`Library`] stays loaded as long as any [`Instance`]
//! of it exists (the instance holds an `Arc` of it), an [`Instance`]'s component is the
//! non-NULL handle `fmi2Instantiate` returned and is freed exactly once (on drop), and every
//! array passed with a count is a Rust slice of at least that length.
#![allow(unsafe_code)]

use std::ffi::{CString, c_void};
use std::path::Path;
use std::ptr::null_mut;
use std::sync::Arc;

use fmi_sys::fmi2 as sys;

type InstantiateFn = unsafe extern "C" fn(
    sys::fmi2String,
    sys::fmi2Type,
    sys::fmi2String,
    sys::fmi2String,
    *const sys::fmi2CallbackFunctions,
    sys::fmi2Boolean,
    sys::fmi2Boolean,
) -> sys::fmi2Component;
type FreeInstanceFn = unsafe extern "C" fn(sys::fmi2Component);
type SetupExperimentFn = unsafe extern "C" fn(
    sys::fmi2Component,
    sys::fmi2Boolean,
    sys::fmi2Real,
    sys::fmi2Real,
    sys::fmi2Boolean,
    sys::fmi2Real,
) -> sys::fmi2Status;
type EnterInitializationModeFn = unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status;
type ExitInitializationModeFn = unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status;
type ResetFn = unsafe extern "C" fn(sys::fmi2Component) -> sys::fmi2Status;
type GetRealFn = unsafe extern "C" fn(
    sys::fmi2Component,
    *const sys::fmi2ValueReference,
    usize,
    *mut sys::fmi2Real,
) -> sys::fmi2Status;
type SetRealFn = unsafe extern "C" fn(
    sys::fmi2Component,
    *const sys::fmi2ValueReference,
    usize,
    *const sys::fmi2Real,
) -> sys::fmi2Status;
type DoStepFn = unsafe extern "C" fn(
    sys::fmi2Component,
    sys::fmi2Real,
    sys::fmi2Real,
    sys::fmi2Boolean,
) -> sys::fmi2Status;

/// The FMI 2.0 functions the benchmarks call, resolved once.
#[derive(Debug)]
struct Api {
    handle: *mut c_void,
    guid: CString,
    callbacks: Box<sys::fmi2CallbackFunctions>,
    instantiate: InstantiateFn,
    free_instance: FreeInstanceFn,
    setup_experiment: SetupExperimentFn,
    enter_initialization_mode: EnterInitializationModeFn,
    exit_initialization_mode: ExitInitializationModeFn,
    reset: ResetFn,
    get_real: GetRealFn,
    set_real: SetRealFn,
    do_step: DoStepFn,
}

// SAFETY: the handle and the function pointers are process-global and immutable after
// loading; the FMUs are documented thread-safe per instance (README, "Threads"), and an
// instance is only used by one thread at a time (`Instance` is not `Sync`).
unsafe impl Send for Api {}
// SAFETY: as above.
unsafe impl Sync for Api {}

impl Drop for Api {
    fn drop(&mut self) {
        // SAFETY: `handle` came from `dlopen` and no instance is left (they hold the `Arc`).
        unsafe { libc::dlclose(self.handle) };
    }
}

/// A loaded FMU shared library.
#[derive(Debug, Clone)]
pub struct Library(Arc<Api>);

const OK: sys::fmi2Status = sys::fmi2Status_fmi2OK;

fn check(status: sys::fmi2Status, what: &str) -> Result<(), String> {
    if status == OK {
        Ok(())
    } else {
        Err(format!("{what} returned status {status}"))
    }
}

impl Library {
    /// `dlopen`s `path` and resolves the functions; `guid` is passed to `fmi2Instantiate`.
    pub fn open(path: &Path, guid: &str) -> Result<Library, String> {
        let cpath = CString::new(path.as_os_str().as_encoded_bytes())
            .map_err(|_| format!("{}: path contains NUL", path.display()))?;
        // SAFETY: `cpath` is a valid NUL-terminated string.
        let handle = unsafe { libc::dlopen(cpath.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            return Err(format!("dlopen {} failed", path.display()));
        }
        macro_rules! sym {
            ($name:literal, $ty:ty) => {{
                let name = CString::new($name).expect("no NUL");
                // SAFETY: `handle` is a live dlopen handle, `name` NUL-terminated.
                let p = unsafe { libc::dlsym(handle, name.as_ptr()) };
                if p.is_null() {
                    // SAFETY: `handle` is live and not used afterwards.
                    unsafe { libc::dlclose(handle) };
                    return Err(format!("{}: no symbol {}", path.display(), $name));
                }
                // SAFETY: the FMU exports this symbol with the FMI 2.0 signature (checked
                // against fmi-sys at compile time by fmi2-export/tests/abi.rs); the target
                // type is that signature.
                unsafe { std::mem::transmute::<*mut c_void, $ty>(p) }
            }};
        }
        let api = Api {
            handle,
            guid: CString::new(guid).map_err(|_| "GUID contains NUL".to_owned())?,
            callbacks: Box::new(sys::fmi2CallbackFunctions {
                logger: Some(sys::logger::callback_logger_handler),
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: null_mut(),
            }),
            instantiate: sym!("fmi2Instantiate", InstantiateFn),
            free_instance: sym!("fmi2FreeInstance", FreeInstanceFn),
            setup_experiment: sym!("fmi2SetupExperiment", SetupExperimentFn),
            enter_initialization_mode: sym!(
                "fmi2EnterInitializationMode",
                EnterInitializationModeFn
            ),
            exit_initialization_mode: sym!("fmi2ExitInitializationMode", ExitInitializationModeFn),
            reset: sym!("fmi2Reset", ResetFn),
            get_real: sym!("fmi2GetReal", GetRealFn),
            set_real: sym!("fmi2SetReal", SetRealFn),
            do_step: sym!("fmi2DoStep", DoStepFn),
        };
        Ok(Library(Arc::new(api)))
    }

    /// `fmi2Instantiate` (Co-Simulation, not visible, logging off).
    pub fn instantiate(&self, name: &str) -> Result<Instance, String> {
        let api = &self.0;
        let cname = CString::new(name).map_err(|_| "name contains NUL".to_owned())?;
        let uri = c"file:///tmp/";
        // SAFETY: all strings are NUL-terminated and outlive the call; `callbacks` lives as
        // long as the library (boxed in `Api`), longer than any instance.
        let c = unsafe {
            (api.instantiate)(
                cname.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                api.guid.as_ptr(),
                uri.as_ptr(),
                &*api.callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(format!("fmi2Instantiate({name}) returned NULL"));
        }
        Ok(Instance {
            api: Arc::clone(&self.0),
            c,
        })
    }
}

/// A live instance; freed with `fmi2FreeInstance` on drop.
#[derive(Debug)]
pub struct Instance {
    api: Arc<Api>,
    c: sys::fmi2Component,
}

// SAFETY: an instance may move to another thread; it is never used by two at once (no Sync).
unsafe impl Send for Instance {}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `c` is this instance's live handle, freed exactly once here.
        unsafe { (self.api.free_instance)(self.c) };
    }
}

impl Instance {
    /// `fmi2SetupExperiment(t0 = 0, no stop time)`, then enter and exit initialization.
    pub fn initialize(&mut self) -> Result<(), String> {
        // SAFETY: `c` is live (see the module's safety argument).
        unsafe {
            check(
                (self.api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0),
                "fmi2SetupExperiment",
            )?;
            check(
                (self.api.enter_initialization_mode)(self.c),
                "fmi2EnterInitializationMode",
            )?;
            check(
                (self.api.exit_initialization_mode)(self.c),
                "fmi2ExitInitializationMode",
            )
        }
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Result<(), String> {
        // SAFETY: `c` is live.
        check(unsafe { (self.api.reset)(self.c) }, "fmi2Reset")
    }

    /// `fmi2GetReal` of `vr` into `out` (same length).
    #[inline]
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), String> {
        assert_eq!(vr.len(), out.len());
        // SAFETY: `c` is live; both arrays have `vr.len()` elements.
        let s = unsafe { (self.api.get_real)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        check(s, "fmi2GetReal")
    }

    /// `fmi2SetReal` of `vr` to `values` (same length).
    #[inline]
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: `c` is live; both arrays have `vr.len()` elements.
        let s = unsafe { (self.api.set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) };
        check(s, "fmi2SetReal")
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: `c` is live.
        check(unsafe { (self.api.do_step)(self.c, t, h, 1) }, "fmi2DoStep")
    }
}
