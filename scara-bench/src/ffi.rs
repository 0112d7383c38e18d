//! The only `unsafe` code of the benchmarks: loading a packaged FMU with `fmi2-loader` and
//! the raw calls of its FMI 2.0 functions.
//!
//! Safety argument of the wrappers: a [`Library`] keeps its `fmi2_loader::Library` loaded as
//! long as any [`Instance`] of it exists (the instance holds an `Arc` of it, and the table of
//! function pointers is only used through it), an [`Instance`]'s component is the non-NULL
//! handle `fmi2Instantiate` returned and is freed exactly once (on drop), and every array
//! passed with a count is a Rust slice of at least that length.
#![allow(unsafe_code)]

use std::ffi::CString;
use std::path::Path;
use std::ptr::null_mut;
use std::sync::Arc;

use fmi2_export::ffi::{
    fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2OK, fmi2Status,
};
use fmi2_loader::Fmi2Api;

/// A loaded library, the GUID and the callbacks its instances get.
#[derive(Debug)]
struct Api {
    lib: fmi2_loader::Library,
    guid: CString,
    callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: the loaded library and its function pointers are process-global and immutable
// after loading, and the callbacks are never written after loading (their
// `componentEnvironment` is NULL); the FMUs are documented thread-safe per instance (README,
// "Threads"), and an instance is only used by one thread at a time (`Instance` is not `Sync`).
unsafe impl Send for Api {}
// SAFETY: as above.
unsafe impl Sync for Api {}

impl Api {
    #[inline]
    fn f(&self) -> &Fmi2Api {
        self.lib.api()
    }
}

/// A loaded FMU shared library.
#[derive(Debug, Clone)]
pub struct Library(Arc<Api>);

/// `Ok` for `fmi2OK`, else the error naming `what` (out of line: the loop of a benchmark pays
/// a compare and a branch per call, as a C master's `if (status != fmi2OK)`).
#[inline(always)]
fn check(status: fmi2Status, what: &'static str) -> Result<(), String> {
    if status == fmi2OK {
        Ok(())
    } else {
        Err(failed(status, what))
    }
}

#[cold]
#[inline(never)]
fn failed(status: fmi2Status, what: &'static str) -> String {
    format!("{what} returned status {status}")
}

impl Library {
    /// Loads `path` and resolves its functions (`fmi2-loader`); `guid` is passed to
    /// `fmi2Instantiate`.
    pub fn open(path: &Path, guid: &str) -> Result<Library, String> {
        // SAFETY: `path` is the binary of a packaged FMU of this workspace, which runs no code
        // of its own at load time and exports the FMI 2.0 functions with their signatures; the
        // table is only used through the `Arc<Api>` that owns the library.
        let lib = unsafe { fmi2_loader::Library::load(path) }.map_err(|e| e.to_string())?;
        let api = Api {
            lib,
            guid: CString::new(guid).map_err(|_| "GUID contains NUL".to_owned())?,
            callbacks: Box::new(fmi2CallbackFunctions {
                // fmi-sys's C variadic logger (it `vsnprintf`s the message, as importers do).
                logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: null_mut(),
            }),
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
            (api.f().instantiate)(
                cname.as_ptr(),
                fmi2CoSimulation,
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
    c: fmi2Component,
}

// SAFETY: an instance may move to another thread; it is never used by two at once (no Sync).
unsafe impl Send for Instance {}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `c` is this instance's live handle, freed exactly once here.
        unsafe { (self.api.f().free_instance)(self.c) };
    }
}

impl Instance {
    /// `fmi2SetupExperiment(t0 = 0, no stop time)`, then enter and exit initialization.
    pub fn initialize(&mut self) -> Result<(), String> {
        // SAFETY: `c` is live (see the module's safety argument).
        unsafe {
            check(
                (self.api.f().setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0),
                "fmi2SetupExperiment",
            )?;
            check(
                (self.api.f().enter_initialization_mode)(self.c),
                "fmi2EnterInitializationMode",
            )?;
            check(
                (self.api.f().exit_initialization_mode)(self.c),
                "fmi2ExitInitializationMode",
            )
        }
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Result<(), String> {
        // SAFETY: `c` is live.
        check(unsafe { (self.api.f().reset)(self.c) }, "fmi2Reset")
    }

    /// `fmi2GetReal` of `vr` into `out` (same length).
    #[inline]
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), String> {
        assert_eq!(vr.len(), out.len());
        // SAFETY: `c` is live; both arrays have `vr.len()` elements.
        let s = unsafe { (self.api.f().get_real)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        check(s, "fmi2GetReal")
    }

    /// `fmi2SetReal` of `vr` to `values` (same length).
    #[inline]
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: `c` is live; both arrays have `vr.len()` elements.
        let s = unsafe { (self.api.f().set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) };
        check(s, "fmi2SetReal")
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: `c` is live.
        check(
            unsafe { (self.api.f().do_step)(self.c, t, h, 1) },
            "fmi2DoStep",
        )
    }
}
