//! The C side of the boundary: `#[repr(C)]` FMI 2.0 types, and the only `unsafe` helpers that
//! turn raw pointers from the master into Rust references and slices.
//!
//! The types mirror `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h` of FMI 2.0. They are defined
//! here rather than imported from `fmi-sys` so that the shipped FMUs export nothing but the 34
//! `fmi2*` functions (`fmi-sys` brings a `#[no_mangle] callback_log` with it); the test
//! `tests/abi.rs` checks every exported signature and the callback struct layout against
//! `fmi-sys` at compile time.
//!
//! Safety contract of every helper: the master passes pointers that are either NULL or valid
//! for the documented length, as FMI 2.0 §2.1 requires of it. NULL is always checked here;
//! validity of a non-NULL pointer cannot be checked and is the master's obligation.
#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    unsafe_code
)]

use std::ffi::{CStr, c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_uint;
pub type fmi2Type = c_uint;
pub type fmi2StatusKind = c_uint;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;

pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: a C variadic function; we always call it with a pre-formatted
/// message (every `%` doubled) and no variadic arguments.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// `fmi2CallbackFunctions` (FMI 2.0 §2.1.5).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// A NUL-terminated C string as `&str`; `None` if the pointer is NULL or not UTF-8.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that outlives the returned reference.
pub(crate) unsafe fn c_str<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// Why a pointer argument could not be turned into a slice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct NullArgument;

/// `&[T]` from a master array of `n` elements: empty for `n == 0` (any pointer, NULL
/// included), an error for a NULL pointer with `n > 0`.
///
/// # Safety
/// If `n > 0` and `p` is non-NULL, `p` points to `n` initialised, aligned `T`s that are not
/// written during the returned borrow.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], NullArgument> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() || !p.is_aligned() {
        return Err(NullArgument);
    }
    // SAFETY: non-NULL, aligned, and valid for `n` elements by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// `&mut [T]` from a master output array of `n` elements (see [`slice`]).
///
/// # Safety
/// If `n > 0` and `p` is non-NULL, `p` points to `n` aligned `T`s writable by us and not
/// otherwise accessed during the returned borrow.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], NullArgument> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() || !p.is_aligned() {
        return Err(NullArgument);
    }
    // SAFETY: non-NULL, aligned, valid and exclusive for `n` elements by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// `&mut T` for an output pointer argument; `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to a writable, aligned `T` not otherwise accessed meanwhile.
pub(crate) unsafe fn out<'a, T>(p: *mut T) -> Option<&'a mut T> {
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; validity is the caller's contract.
    Some(unsafe { &mut *p })
}

/// Calls the master's logger with a message that is already safe as a printf format.
///
/// # Safety
/// `logger` is the function the master passed to `fmi2Instantiate`; `env` is the
/// `componentEnvironment` it passed with it.
pub(crate) unsafe fn call_logger(
    logger: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
    env: fmi2ComponentEnvironment,
    instance_name: &CStr,
    status: fmi2Status,
    category: &CStr,
    message: &CStr,
) {
    // SAFETY: all strings are valid NUL-terminated C strings for the duration of the call;
    // the message contains no unescaped '%', so no variadic argument is read.
    unsafe {
        logger(
            env,
            instance_name.as_ptr(),
            status,
            category.as_ptr(),
            message.as_ptr(),
        );
    }
}

/// A heap object handed to the master as an opaque pointer (`fmi2Component` or
/// `fmi2FMUstate`). Each starts with a tag so that a pointer of the wrong kind, a freed one
/// (the tag is cleared on free) or one of another FMU is rejected before it is used.
pub(crate) trait Tagged {
    /// Reads the tag at the start of the object.
    fn tag(&self) -> u64;
}

/// `&mut T` from an opaque handle, or `None` for NULL, misaligned or wrongly tagged pointers.
///
/// # Safety
/// `p` is NULL or a pointer obtained from [`into_handle`] for the same `T` that has not yet
/// been passed to [`free_handle`]. (A freed or foreign pointer is detected by its tag on a
/// best-effort basis only: reading it is still the master's error.)
pub(crate) unsafe fn from_handle<'a, T: Tagged>(p: *mut c_void, tag: u64) -> Option<&'a mut T> {
    let p = p.cast::<T>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: by the caller's contract `p` came from `Box::into_raw` of a live `Box<T>`.
    let r = unsafe { &mut *p };
    (r.tag() == tag).then_some(r)
}

/// Hands a boxed object to the master.
pub(crate) fn into_handle<T>(b: Box<T>) -> *mut c_void {
    Box::into_raw(b).cast()
}

/// Takes back and drops an object handed out by [`into_handle`].
///
/// # Safety
/// `p` came from [`into_handle`] for the same `T` and is not used afterwards.
pub(crate) unsafe fn free_handle<T>(p: *mut c_void) -> Box<T> {
    // SAFETY: `p` is the unique owner pointer of a live `Box<T>` by the caller's contract.
    unsafe { Box::from_raw(p.cast::<T>()) }
}
