//! The only `unsafe` code of the crate: the raw calls into the FMU's C entry points.
//!
//! Every wrapper here is safe to call because it upholds the FMI 2.0 argument contract
//! itself:
//! - an instance handle is NULL or an [`Instance`], which only [`instantiate`] creates and
//!   [`free_instance`] consumes, so a freed handle cannot be passed;
//! - an array pointer is NULL or points to a Rust slice at least `n` long (asserted);
//! - strings are NULL or NUL-terminated `CStr`s that outlive the call;
//! - an `fmi2FMUstate` *value* may be anything: the FMUs under test are documented to look
//!   it up in their registry of live FMU states before any use (design §9;
//!   `fmi2-export/src/exports.rs` `own_state`), so a foreign or freed pointer is never
//!   dereferenced. The driver passes such values only when [`crate::Options`] says the FMU
//!   does this.
#![allow(unsafe_code)]

use std::ffi::{CStr, c_char, c_void};
use std::ptr::{NonNull, null, null_mut};

use fmi2_export::ffi::{
    fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Status, fmi2StatusKind,
    fmi2ValueReference,
};

use crate::Fmi2Api;

/// A live instance handle. Not `Clone`: it is consumed by [`free_instance`].
#[derive(Debug)]
pub(crate) struct Instance(NonNull<c_void>);

impl Instance {
    /// The handle's address (to pass it where an FMU state is expected).
    pub(crate) fn addr(&self) -> usize {
        self.0.as_ptr() as usize
    }
}

fn c(i: Option<&Instance>) -> fmi2Component {
    i.map_or(null_mut(), |i| i.0.as_ptr())
}

fn ptr<T>(s: Option<&[T]>, n: usize) -> *const T {
    match s {
        Some(s) => {
            assert!(n <= s.len(), "array shorter than its count");
            s.as_ptr()
        }
        None => null(),
    }
}

fn ptr_mut<T>(s: Option<&mut [T]>, n: usize) -> *mut T {
    match s {
        Some(s) => {
            assert!(n <= s.len(), "array shorter than its count");
            s.as_mut_ptr()
        }
        None => null_mut(),
    }
}

fn cstr(s: Option<&CStr>) -> *const c_char {
    s.map_or(null(), CStr::as_ptr)
}

/// The `functions` argument of `fmi2Instantiate`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Callbacks {
    Null,
    Struct(fmi2CallbackFunctions),
}

/// fmi-sys's C variadic logger.
pub(crate) fn c_logger() -> fmi2_export::ffi::fmi2CallbackLogger {
    let f: unsafe extern "C" fn(
        fmi2_export::ffi::fmi2ComponentEnvironment,
        fmi2_export::ffi::fmi2String,
        fmi2Status,
        fmi2_export::ffi::fmi2String,
        fmi2_export::ffi::fmi2String,
        ...
    ) = fmi_sys::fmi2::logger::callback_logger_handler;
    Some(f)
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // Never called by these FMUs (canNotUseMemoryManagementFunctions); a valid allocator
    // all the same.
    // SAFETY: calloc has no preconditions.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: `p` came from `allocate` (or is NULL), per the FMI contract.
    unsafe { free(p) }
}

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// The `calloc`/`free` callbacks.
pub(crate) fn allocators() -> (
    fmi2_export::ffi::fmi2CallbackAllocateMemory,
    fmi2_export::ffi::fmi2CallbackFreeMemory,
) {
    (Some(allocate), Some(release))
}

/// `fmi2GetTypesPlatform` / `fmi2GetVersion`: the returned string, if non-NULL.
pub(crate) fn static_string(f: unsafe extern "C" fn() -> *const c_char) -> Option<String> {
    // SAFETY: no arguments; a pointer of an `Fmi2Api` is a live FMI 2.0 function (the
    // table's contract: `api!` fills it with in-process shims).
    let p = unsafe { f() };
    if p.is_null() {
        return None;
    }
    // SAFETY: FMI 2.0 requires a NUL-terminated static string (non-NULL checked above).
    Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// `fmi2SetDebugLogging`. `cats`: NULL with count `n`, or a list of NULL-or-strings.
pub(crate) fn set_debug_logging(
    api: &Fmi2Api,
    i: Option<&Instance>,
    on: bool,
    cats: Result<&[Option<&CStr>], usize>,
) -> fmi2Status {
    let (ptrs, n): (Vec<*const c_char>, usize) = match cats {
        Ok(list) => (list.iter().map(|s| cstr(*s)).collect(), list.len()),
        Err(n) => (Vec::new(), n),
    };
    let arr = if cats.is_ok() { ptrs.as_ptr() } else { null() };
    // SAFETY: handle contract (module docs); `arr` is NULL or has `n` valid entries.
    unsafe { (api.set_debug_logging)(c(i), i32::from(on), n, arr) }
}

/// `fmi2Instantiate`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn instantiate(
    api: &Fmi2Api,
    name: Option<&CStr>,
    fmu_type: u32,
    guid: Option<&CStr>,
    resource: Option<&CStr>,
    callbacks: Callbacks,
    visible: bool,
    logging_on: bool,
) -> Option<Instance> {
    let cb = match &callbacks {
        Callbacks::Null => null(),
        Callbacks::Struct(s) => s as *const fmi2CallbackFunctions,
    };
    // SAFETY: strings NULL or NUL-terminated; `cb` NULL or a valid struct (copied by the
    // FMU, design §3) whose logger is fmi-sys's and whose environment, if any, is memory of
    // the driver that outlives the instance (the logger does not read it).
    let p = unsafe {
        (api.instantiate)(
            cstr(name),
            fmu_type,
            cstr(guid),
            cstr(resource),
            cb,
            i32::from(visible),
            i32::from(logging_on),
        )
    };
    NonNull::new(p).map(Instance)
}

/// `fmi2FreeInstance` (None: NULL).
pub(crate) fn free_instance(api: &Fmi2Api, i: Option<Instance>) {
    // SAFETY: a live handle, consumed here, or NULL.
    unsafe { (api.free_instance)(c(i.as_ref())) }
}

/// The functions that take only the instance.
pub(crate) fn simple(
    f: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    i: Option<&Instance>,
) -> fmi2Status {
    // SAFETY: handle contract.
    unsafe { f(c(i)) }
}

pub(crate) fn setup_experiment(
    api: &Fmi2Api,
    i: Option<&Instance>,
    tol: Option<f64>,
    tol_value: f64,
    start: f64,
    stop: Option<f64>,
    stop_value: f64,
) -> fmi2Status {
    // SAFETY: handle contract; scalars only.
    unsafe {
        (api.setup_experiment)(
            c(i),
            i32::from(tol.is_some()),
            tol.unwrap_or(tol_value),
            start,
            i32::from(stop.is_some()),
            stop.unwrap_or(stop_value),
        )
    }
}

/// Any of the four Get functions.
pub(crate) fn get<T>(
    f: unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status,
    i: Option<&Instance>,
    vrs: Option<&[u32]>,
    nvr: usize,
    out: Option<&mut [T]>,
) -> fmi2Status {
    let vp = ptr(vrs, nvr);
    let op = ptr_mut(out, nvr);
    // SAFETY: handle contract; each array NULL or at least `nvr` long.
    unsafe { f(c(i), vp, nvr, op) }
}

/// Any of the four Set functions.
pub(crate) fn set<T>(
    f: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const T,
    ) -> fmi2Status,
    i: Option<&Instance>,
    vrs: Option<&[u32]>,
    nvr: usize,
    values: Option<&[T]>,
) -> fmi2Status {
    let vp = ptr(vrs, nvr);
    let xp = ptr(values, nvr);
    // SAFETY: handle contract; each array NULL or at least `nvr` long (String values point
    // to NUL-terminated strings owned by the caller, or are NULL).
    unsafe { f(c(i), vp, nvr, xp) }
}

/// `fmi2GetFMUstate` / `fmi2FreeFMUstate` (`slot`: NULL or a variable holding a value).
pub(crate) fn state_slot(
    f: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    i: Option<&Instance>,
    slot: Option<&mut fmi2FMUstate>,
) -> fmi2Status {
    let p = slot.map_or(null_mut(), |s| s as *mut fmi2FMUstate);
    // SAFETY: handle contract; `p` NULL or a valid variable; its value is looked up in the
    // FMU's registry before use (module docs).
    unsafe { f(c(i), p) }
}

/// `fmi2SetFMUstate`.
pub(crate) fn set_fmu_state(api: &Fmi2Api, i: Option<&Instance>, s: fmi2FMUstate) -> fmi2Status {
    // SAFETY: handle contract; `s` is looked up in the FMU's registry (module docs).
    unsafe { (api.set_fmu_state)(c(i), s) }
}

/// `fmi2SerializedFMUstateSize`.
pub(crate) fn serialized_size(
    api: &Fmi2Api,
    i: Option<&Instance>,
    s: fmi2FMUstate,
    size: Option<&mut usize>,
) -> fmi2Status {
    let p = size.map_or(null_mut(), |s| s as *mut usize);
    // SAFETY: as `set_fmu_state`; `p` NULL or a valid variable.
    unsafe { (api.serialized_fmu_state_size)(c(i), s, p) }
}

/// `fmi2SerializeFMUstate`: `buf` NULL or exactly `size` bytes.
pub(crate) fn serialize(
    api: &Fmi2Api,
    i: Option<&Instance>,
    s: fmi2FMUstate,
    buf: Option<&mut [u8]>,
    size: usize,
) -> fmi2Status {
    let p = ptr_mut(buf, size).cast::<c_char>();
    // SAFETY: as `set_fmu_state`; the buffer NULL or writable for `size` bytes.
    unsafe { (api.serialize_fmu_state)(c(i), s, p, size) }
}

/// `fmi2DeSerializeFMUstate`: `bytes` NULL or at least `size` bytes.
pub(crate) fn deserialize(
    api: &Fmi2Api,
    i: Option<&Instance>,
    bytes: Option<&[u8]>,
    size: usize,
    slot: Option<&mut fmi2FMUstate>,
) -> fmi2Status {
    let bp = ptr(bytes, size).cast::<c_char>();
    let sp = slot.map_or(null_mut(), |s| s as *mut fmi2FMUstate);
    // SAFETY: handle contract; the bytes NULL or readable for `size`; `sp` NULL or valid,
    // its value looked up in the FMU's registry.
    unsafe { (api.de_serialize_fmu_state)(c(i), bp, size, sp) }
}

/// The three unsupported derivative functions, with NULL arrays and non-zero counts (the
/// FMU must check before reading) or valid one-element arrays.
pub(crate) fn derivatives(api: &Fmi2Api, which: u8, i: Option<&Instance>) -> fmi2Status {
    let vr = [0u32];
    let order = [1i32];
    let mut x = [0.0f64];
    // SAFETY: handle contract; arrays valid for one element (the counts are 1).
    unsafe {
        match which {
            0 => (api.get_directional_derivative)(
                c(i),
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                x.as_ptr(),
                x.as_mut_ptr(),
            ),
            1 => (api.set_real_input_derivatives)(c(i), vr.as_ptr(), 1, order.as_ptr(), x.as_ptr()),
            _ => (api.get_real_output_derivatives)(
                c(i),
                vr.as_ptr(),
                1,
                order.as_ptr(),
                x.as_mut_ptr(),
            ),
        }
    }
}

/// `fmi2DoStep`.
pub(crate) fn do_step(
    api: &Fmi2Api,
    i: Option<&Instance>,
    t: f64,
    h: f64,
    no_set_prior: bool,
) -> fmi2Status {
    // SAFETY: handle contract; scalars only.
    unsafe { (api.do_step)(c(i), t, h, i32::from(no_set_prior)) }
}

/// Any of the five status functions.
pub(crate) fn status<T>(
    f: unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut T) -> fmi2Status,
    i: Option<&Instance>,
    kind: u32,
    out: Option<&mut T>,
) -> fmi2Status {
    let p = out.map_or(null_mut(), |o| o as *mut T);
    // SAFETY: handle contract; `p` NULL or a valid variable.
    unsafe { f(c(i), kind, p) }
}
