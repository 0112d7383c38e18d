//! The C side of the FMI 3.0 boundary: the FMI 3.0 types of `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h`, and **all the `unsafe` code of the FMI 3.0 front end**: the handle
//! check, the Boolean arrays, and the call of the importer's `logMessage` callback.
//!
//! Arrays, out-pointers and strings use the constructors of the model layer's
//! [`fmi2_export::ffi`] (they are generic over the element type and version-neutral:
//! [`input`], [`output`], [`out`], [`c_str`], [`c_strs`], [`bytes_in`], [`bytes_out`]); they are
//! re-exported here so the shims name one module. Their safety argument is the one of that
//! module, with "FMI 2.0" read as "FMI 3.0 §2.2.3–§2.2.6": an array with a count points to that
//! many elements for the duration of the call, strings are NUL-terminated, and the functions
//! of one instance are not called concurrently.
//!
//! What is specific to FMI 3.0:
//! - `fmi3Instance` is checked like `fmi2Component`: the tag at offset 0 of the `#[repr(C)]`
//!   [`Instance`], read through a raw pointer before any reference is made ([`instance`]).
//! - `fmi3Boolean` is C's `bool`. A `bool` read from memory must be 0 or 1, which the importer's
//!   bytes need not be: Boolean *input arrays* are read as bytes ([`booleans_in`]) and every
//!   non-zero byte is `true` (C's conversion to `bool`).
//! - The logger is `fmi3LogMessageCallback` (no variadic arguments: the message is passed as
//!   is, not as a format string) and may be NULL (FMI 3.0: then nothing is logged).
#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    unsafe_code
)]

use std::ffi::{CStr, c_char, c_uint, c_void};
use std::ptr;

pub use fmi2_export::ffi::{
    CStrArg, CStrs, Input, NullArgument, Out, Output, bytes_in, bytes_out, c_str, c_strs, input,
    out, output,
};

use crate::instance::{Instance, instance_tag};
use fmi2_export::CoSimModel;

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C's `bool`.
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C's `bool`.
pub type fmi3Clock = bool;
/// `fmi3Status` (a C enum; `unsigned int` as bindgen and the Linux/Windows ABIs lay it out).
pub type fmi3Status = c_uint;
/// `fmi3DependencyKind` (a C enum).
pub type fmi3DependencyKind = c_uint;
/// `fmi3IntervalQualifier` (a C enum).
pub type fmi3IntervalQualifier = c_uint;

pub const fmi3OK: fmi3Status = 0;
pub const fmi3Warning: fmi3Status = 1;
pub const fmi3Discard: fmi3Status = 2;
pub const fmi3Error: fmi3Status = 3;
pub const fmi3Fatal: fmi3Status = 4;

/// `fmi3LogMessageCallback`.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        status: fmi3Status,
        category: fmi3String,
        message: fmi3String,
    ),
>;

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (Scheduled Execution, not supported).
pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;

/// `fmi3LockPreemptionCallback` (Scheduled Execution, not supported).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// `fmi3UnlockPreemptionCallback` (Scheduled Execution, not supported).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// Reads the tag at offset 0 behind `c` and returns the pointer if it is the tag of `M`'s
/// FMI 3.0 instances; no reference to the instance is created.
///
/// # Safety
/// `c` is NULL or points to at least 8 readable bytes (FMI 3.0 obliges the importer to pass a
/// live handle of this FMU, which always does).
#[inline(always)]
unsafe fn tagged<M: CoSimModel>(c: fmi3Instance) -> Option<*mut Instance<M>> {
    let p = c.cast::<Instance<M>>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: `p` is non-NULL and aligned for `Instance<M>`, hence for the `u64` tag at offset
    // 0, and points to 8 readable bytes by the caller's contract. Read through a raw pointer:
    // no reference to a possibly foreign object is made.
    let tag = unsafe { ptr::read(p.cast::<u64>()) };
    (tag == instance_tag::<M>()).then_some(p)
}

/// The instance behind the importer's `fmi3Instance`; `None` (answered with `fmi3Error`) for
/// NULL, a misaligned pointer or one without the tag of `M`'s FMI 3.0 instances (an FMI 2.0
/// instance of the same model carries another tag).
///
/// # Safety
/// `c` is what the importer passed as `fmi3Instance`: FMI 3.0 obliges it to be a live handle
/// returned by an `fmi3Instantiate*` of this FMU, used by no other call while this one runs.
#[inline(always)]
pub unsafe fn instance<'a, M: CoSimModel>(c: fmi3Instance) -> Option<&'a mut Instance<M>> {
    // SAFETY: the caller's contract is `tagged`'s.
    let p = unsafe { tagged::<M>(c) }?;
    // SAFETY: only boxes made by `into_handle` carry the tag (`release_instance` clears it
    // before freeing), so `p` is a live `Instance<M>`, not otherwise accessed during the call.
    Some(unsafe { &mut *p })
}

/// Takes back the instance behind the handle for `fmi3FreeInstance`; `None` (a no-op) for
/// NULL, misaligned or wrongly tagged pointers.
///
/// # Safety
/// As for [`instance`]; the importer does not use `c` after this call.
#[inline]
pub unsafe fn take_instance<M: CoSimModel>(c: fmi3Instance) -> Option<Box<Instance<M>>> {
    // SAFETY: the caller's contract is `tagged`'s.
    let p = unsafe { tagged::<M>(c) }?;
    // SAFETY: the tag says `p` came from `Box::into_raw` in `into_handle` and is not freed.
    Some(unsafe { Box::from_raw(p) })
}

/// Hands a new instance to the importer as its `fmi3Instance`.
pub(crate) fn into_handle<M>(inst: Box<Instance<M>>) -> fmi3Instance {
    Box::into_raw(inst).cast()
}

/// Frees an instance taken back by [`take_instance`], clearing its tag first so that a later
/// use of the stale handle is recognised (best effort, as in FMI 2.0).
pub(crate) fn release_instance<M>(mut inst: Box<Instance<M>>) {
    // SAFETY: `&mut inst.tag` is valid for writes; volatile so the store is not elided.
    unsafe { ptr::write_volatile(&mut inst.tag, 0) };
    drop(inst);
}

/// A `const fmi3Boolean*` input array of `n` values, read as bytes (any non-zero byte is true).
///
/// # Safety
/// As [`input`]: `p` is NULL or points to `n` readable `bool`s (bytes) for the call.
#[inline]
pub unsafe fn booleans_in<'a>(p: *const fmi3Boolean, n: usize) -> Input<'a, u8> {
    // SAFETY: a `bool` is one byte; reading it as `u8` accepts every bit pattern.
    unsafe { input(p.cast::<u8>(), n) }
}

/// The importer's `logMessage` callback and the `instanceEnvironment` to call it with; made
/// only by [`logger`].
#[derive(Debug, Clone, Copy)]
pub struct MasterLogger {
    callback: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    environment: fmi3InstanceEnvironment,
}

/// The importer's logger (`None` if `logMessage` is NULL: nothing is logged).
///
/// # Safety
/// `callback` and `environment` are what the importer passed to `fmi3Instantiate*`: FMI 3.0
/// obliges them to stay valid until `fmi3FreeInstance`.
pub unsafe fn logger(
    environment: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> Option<MasterLogger> {
    callback.map(|callback| MasterLogger {
        callback,
        environment,
    })
}

impl MasterLogger {
    /// Calls `logMessage(instanceEnvironment, status, category, message)`.
    pub fn log(&self, status: fmi3Status, category: &CStr, message: &CStr) {
        // SAFETY: `callback` and `environment` are callable until the instance is freed (the
        // contract of `logger`); both strings are NUL-terminated for the duration of the call.
        unsafe {
            (self.callback)(
                self.environment,
                status,
                category.as_ptr(),
                message.as_ptr(),
            );
        }
    }
}
