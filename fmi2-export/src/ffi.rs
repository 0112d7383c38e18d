//! The C side of the boundary: the `#[repr(C)]` FMI 2.0 types, and **all the `unsafe` code of
//! the FMUs**: the constructors that turn each raw argument of the master into a typed value,
//! and the call of the master's logger.
//!
//! The types mirror `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h` of FMI 2.0. They are defined
//! here rather than imported from `fmi-sys` so that the shipped FMUs export nothing but the 34
//! `fmi2*` functions (`fmi-sys` brings a `#[no_mangle] callback_log` with it); the test
//! `tests/abi.rs` checks every exported signature and the callback struct layout against
//! `fmi-sys` at compile time.
//!
//! # Where raw arguments become typed values
//!
//! The shims that [`export_cosim!`](crate::export_cosim) emits convert every raw argument
//! exactly once, with one `unsafe fn` of this module per kind of argument, and hand only the
//! typed values to the safe generic bodies of [`exports`](crate::exports):
//!
//! | argument | constructor | typed value |
//! |---|---|---|
//! | `fmi2Component` | [`instance`] ([`take_instance`] for `fmi2FreeInstance`) | `Option<&mut Instance<M>>` (`Option<Box<…>>`) |
//! | input array and its count | [`input`], [`bytes_in`] | [`Input`]: `Result<&[T], NullArgument>` when read |
//! | output array and its count | [`output`], [`bytes_out`] | [`Output`]: `Result<&mut [T], NullArgument>` when written |
//! | pointer to one output value | [`out`] | [`Out`]: `Option<&mut T>` when written |
//! | C string | [`c_str`] | [`CStrArg`]: `Option<&CStr>` when read |
//! | array of C strings | [`c_strs`] | [`CStrs`]: entries `Option<&CStr>` when read |
//! | `fmi2CallbackFunctions*` | [`callbacks`] | [`Callbacks`] (copied), its logger a [`MasterLogger`] |
//!
//! Arrays, out-pointers and strings are turned into references only when the body gets to use
//! them (after the handle, poison and call-sequence checks), exactly where the pointer used to
//! be read. `fmi2FMUstate` values need no constructor: they are never dereferenced, only looked
//! up by address in the registry of the instance that handed them out
//! (`exports::own_state`), so a foreign, freed or forged FMU state is an ordinary error.
//!
//! # Safety argument (all constructors)
//!
//! *What FMI 2.0 obliges the master to pass.* An `fmi2Component` is a pointer returned by
//! `fmi2Instantiate` of this FMU and not yet passed to `fmi2FreeInstance` (FMI 2.0 §2.1.5).
//! An array argument with a count `n` points to `n` elements of the declared C type, readable
//! (`const`) or writable by the FMU, for the duration of the call (§2.1.7, §2.1.8). A string is
//! NUL-terminated. The callback struct is valid during `fmi2Instantiate`, and the logger and
//! `componentEnvironment` in it stay valid until `fmi2FreeInstance`. The functions of one
//! instance are not called concurrently (FMI 2.0 does not require FMUs to be thread-safe per
//! instance); a call on an instance from inside its own logger callback would be such an
//! overlapping call and is equally excluded.
//!
//! *What is checked here.* NULL, for every pointer (a NULL array with `n > 0`, a NULL
//! out-pointer or string is reported by the body, with the message of docs/reliability.md).
//! Alignment, for every pointer (a misaligned pointer is treated like NULL: no reference is
//! made from it).
//! For the instance handle, in addition: its tag, a 64-bit value derived from the FMU's GUID
//! at offset 0 of the `#[repr(C)]` [`Instance`], read through a raw pointer **before any
//! reference to the instance exists**. A handle of another FMU of this workspace, an FMU state
//! passed as a handle, or a handle freed by `fmi2FreeInstance` (whose tag is cleared, with a
//! volatile write, before the memory is released) is answered with `fmi2Error` (ignored by
//! `fmi2FreeInstance`) without ever being turned into a reference. References made here live
//! only for the call: nothing keeps them.
//!
//! *What cannot be checked, and is therefore the master's obligation.* That a non-NULL pointer
//! points to live memory of the stated size and kind: C gives no way to ask. In particular the
//! tag check reads 8 bytes at the handle, which is defined only if the handle points to 8
//! readable bytes; for handles of this FMU that are live, as FMI 2.0 requires, it always does.
//! Detecting a freed or foreign handle by its tag is a diagnostic on top of that, not a
//! guarantee (freed memory may be reused, a foreign object may be shorter than 8 bytes).
#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    unsafe_code
)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::marker::PhantomData;
use std::ptr;

use crate::instance::{Instance, instance_tag};
use crate::model::CoSimModel;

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

/// `fmi2EventInfo` (FMI 2.0 §3.2.2): what `fmi2NewDiscreteStates` reports.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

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

// ---------------------------------------------------------------------------------------
// Instance handles
// ---------------------------------------------------------------------------------------

// The tag is the first field of the `#[repr(C)]` instance, so it is at offset 0 whatever the
// model type (a `#[repr(C)]` struct lays out its fields in order, the first at offset 0).
const _: () = assert!(std::mem::offset_of!(Instance<()>, tag) == 0);

/// The handle as a pointer to an instance of `M`, if it is non-NULL, aligned and carries the
/// tag of `M`'s instances; no reference to the instance is created.
///
/// # Safety
/// `c` is NULL or points to at least 8 readable bytes (see the module's safety argument: FMI
/// 2.0 obliges the master to pass a live handle of this FMU, which always does).
#[inline(always)]
unsafe fn tagged<M: CoSimModel>(c: fmi2Component) -> Option<*mut Instance<M>> {
    let p = c.cast::<Instance<M>>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: `p` is non-NULL and aligned for `Instance<M>`, hence for the `u64` tag at
    // offset 0 (asserted above), and points to 8 readable bytes by the caller's contract. The
    // read goes through a raw pointer: no reference to a possibly foreign object is made.
    let tag = unsafe { ptr::read(p.cast::<u64>()) };
    (tag == instance_tag::<M>()).then_some(p)
}

/// The instance behind the master's `fmi2Component`; `None` (answered with `fmi2Error`) for
/// NULL, a misaligned pointer or one that does not carry the tag of `M`'s instances.
///
/// # Safety
/// `c` is what the master passed as `fmi2Component`; FMI 2.0 obliges it to be a live handle
/// returned by `fmi2Instantiate` of this FMU (see the module's safety argument), used by no
/// other call while this one runs.
#[inline(always)]
pub unsafe fn instance<'a, M: CoSimModel>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    // SAFETY: the caller's contract is `tagged`'s.
    let p = unsafe { tagged::<M>(c) }?;
    // SAFETY: the tag says that `p` is an instance of `M` made by `into_handle` (only
    // `Box<Instance<M>>`s carry it, and `release_instance` clears it before freeing); it is
    // live and not otherwise accessed during the call by the caller's contract.
    Some(unsafe { &mut *p })
}

/// Takes back ownership of the instance behind the handle for `fmi2FreeInstance`; `None` (a
/// no-op) for NULL, misaligned or wrongly tagged pointers.
///
/// # Safety
/// As for [`instance`]; the master does not use `c` after this call (FMI 2.0 §2.1.5).
#[inline]
pub unsafe fn take_instance<M: CoSimModel>(c: fmi2Component) -> Option<Box<Instance<M>>> {
    // SAFETY: the caller's contract is `tagged`'s.
    let p = unsafe { tagged::<M>(c) }?;
    // SAFETY: the tag says that `p` came from `Box::into_raw` in `into_handle` and has not been
    // freed (see `instance`); the master gives it up with this call, so the box is unique.
    Some(unsafe { Box::from_raw(p) })
}

/// Hands a new instance to the master as its `fmi2Component`.
pub(crate) fn into_handle<M>(inst: Box<Instance<M>>) -> fmi2Component {
    Box::into_raw(inst).cast()
}

/// Frees an instance taken back by [`take_instance`], clearing its tag first so that a later
/// use of the stale handle is recognised (on a best-effort basis: see the module docs).
pub(crate) fn release_instance<M>(mut inst: Box<Instance<M>>) {
    // SAFETY: `&mut inst.tag` is valid for writes. Volatile, so that the store is not removed
    // as dead before the deallocation.
    unsafe { ptr::write_volatile(&mut inst.tag, 0) };
    drop(inst);
}

// ---------------------------------------------------------------------------------------
// Arrays, out-pointers, strings
// ---------------------------------------------------------------------------------------

/// Why a pointer argument could not be turned into a reference: NULL (or misaligned) where a
/// value is needed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NullArgument;

/// An input array of the master: `n` elements at `p`, read-only (see [`input`]).
#[derive(Debug, Clone, Copy)]
pub struct Input<'a, T> {
    p: *const T,
    n: usize,
    _borrow: PhantomData<&'a [T]>,
}

/// An input array argument `p` with its count `n`.
///
/// # Safety
/// `p` is NULL or points to `n` initialised `T`s that stay valid and unwritten for `'a` (FMI
/// 2.0 obliges the master to pass arrays of the stated count, valid during the call).
#[inline(always)]
pub unsafe fn input<'a, T>(p: *const T, n: usize) -> Input<'a, T> {
    Input {
        p,
        n,
        _borrow: PhantomData,
    }
}

/// A serialized FMU state of the master, `n` bytes at `p` (see [`input`]).
///
/// # Safety
/// As for [`input`].
#[inline(always)]
pub unsafe fn bytes_in<'a>(p: *const fmi2Byte, n: usize) -> Input<'a, u8> {
    // SAFETY: the caller's contract; `fmi2Byte` (`char`) and `u8` have the same size and
    // alignment, and every bit pattern is valid for both.
    unsafe { input(p.cast::<u8>(), n) }
}

impl<'a, T> Input<'a, T> {
    /// The count the master gave.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for a count of 0.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The elements: empty for `n == 0` (any pointer, NULL included), an error for a NULL or
    /// misaligned pointer with `n > 0`.
    #[inline(always)]
    pub fn get(self) -> Result<&'a [T], NullArgument> {
        if self.n == 0 {
            return Ok(&[]);
        }
        self.get_aligned().ok_or(NullArgument)
    }

    /// The elements if the pointer is non-NULL and aligned, whatever the count; `None`
    /// otherwise (also for `n == 0` with a NULL pointer, which [`Input::get`] accepts): the
    /// one test of the straight path of a hot call, which leaves every other case to the
    /// general path.
    #[inline(always)]
    pub fn get_aligned(self) -> Option<&'a [T]> {
        if self.p.is_null() || !self.p.is_aligned() {
            return None;
        }
        // SAFETY: non-NULL and aligned (checked), valid and unwritten for `n` elements during
        // `'a` (the contract of `input`).
        Some(unsafe { std::slice::from_raw_parts(self.p, self.n) })
    }
}

/// An output array of the master: `n` writable elements at `p` (see [`output`]). Not `Copy`,
/// so at most one `&mut` slice is made from it.
#[derive(Debug)]
pub struct Output<'a, T> {
    p: *mut T,
    n: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

/// An output array argument `p` with its count `n`.
///
/// # Safety
/// `p` is NULL or points to `n` `T`s that the FMU may write and that nothing else accesses
/// during `'a` (FMI 2.0 obliges the master to pass arrays of the stated count, valid during
/// the call).
#[inline(always)]
pub unsafe fn output<'a, T>(p: *mut T, n: usize) -> Output<'a, T> {
    Output {
        p,
        n,
        _borrow: PhantomData,
    }
}

/// The master's buffer for a serialized FMU state, `n` bytes at `p` (see [`output`]).
///
/// # Safety
/// As for [`output`].
#[inline(always)]
pub unsafe fn bytes_out<'a>(p: *mut fmi2Byte, n: usize) -> Output<'a, u8> {
    // SAFETY: the caller's contract; `fmi2Byte` (`char`) and `u8` have the same size and
    // alignment, and every bit pattern is valid for both.
    unsafe { output(p.cast::<u8>(), n) }
}

impl<'a, T> Output<'a, T> {
    /// The count the master gave.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for a count of 0.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The elements to write: empty for `n == 0` (any pointer, NULL included), an error for a
    /// NULL or misaligned pointer with `n > 0`.
    #[inline(always)]
    pub fn get(self) -> Result<&'a mut [T], NullArgument> {
        if self.n == 0 {
            return Ok(&mut []);
        }
        if self.p.is_null() || !self.p.is_aligned() {
            return Err(NullArgument);
        }
        // SAFETY: non-NULL and aligned (checked), valid, writable and exclusive for `n`
        // elements during `'a` (the contract of `output`); `self` is consumed, so this is the
        // only slice made from it.
        Ok(unsafe { std::slice::from_raw_parts_mut(self.p, self.n) })
    }

    /// [`Output::get`] for the duration of a borrow of `self`, if the pointer is non-NULL and
    /// aligned, whatever the count; `None` otherwise (see [`Input::get_aligned`]): the
    /// straight path of a Get call tries it before the general path takes the array.
    #[inline(always)]
    pub fn get_aligned_mut(&mut self) -> Option<&mut [T]> {
        if self.p.is_null() || !self.p.is_aligned() {
            return None;
        }
        // SAFETY: as in `get`: non-NULL and aligned (checked), valid, writable and exclusive
        // for `n` elements during `'a`; the slice borrows `self` mutably, so no other slice
        // made from it can exist at the same time.
        Some(unsafe { std::slice::from_raw_parts_mut(self.p, self.n) })
    }
}

/// A pointer to one output value of the master (see [`out`]). Not `Copy`.
#[derive(Debug)]
pub struct Out<'a, T> {
    p: *mut T,
    _borrow: PhantomData<&'a mut T>,
}

/// A pointer argument through which the FMU returns one value (or reads and writes one, as
/// the `fmi2FMUstate*` of `fmi2GetFMUstate`).
///
/// # Safety
/// `p` is NULL or points to an initialised `T` that the FMU may read and write and that
/// nothing else accesses during `'a` (FMI 2.0 obliges the master to pass such a pointer).
#[inline(always)]
pub unsafe fn out<'a, T>(p: *mut T) -> Out<'a, T> {
    Out {
        p,
        _borrow: PhantomData,
    }
}

impl<'a, T> Out<'a, T> {
    /// True if the master passed NULL.
    #[inline(always)]
    pub fn is_null(&self) -> bool {
        self.p.is_null()
    }

    /// The value; `None` for a NULL or misaligned pointer.
    #[inline(always)]
    pub fn get(self) -> Option<&'a mut T> {
        if self.p.is_null() || !self.p.is_aligned() {
            return None;
        }
        // SAFETY: non-NULL and aligned (checked), valid and exclusive during `'a` (the
        // contract of `out`); `self` is consumed, so this is the only reference made from it.
        Some(unsafe { &mut *self.p })
    }
}

/// A C string argument of the master (see [`c_str`]).
#[derive(Debug, Clone, Copy)]
pub struct CStrArg<'a> {
    p: fmi2String,
    _borrow: PhantomData<&'a CStr>,
}

/// A string argument.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that stays valid and unchanged during `'a`
/// (FMI 2.0: `fmi2String` arguments are NUL-terminated).
#[inline(always)]
pub unsafe fn c_str<'a>(p: fmi2String) -> CStrArg<'a> {
    CStrArg {
        p,
        _borrow: PhantomData,
    }
}

impl<'a> CStrArg<'a> {
    /// The string; `None` for NULL.
    #[inline]
    pub fn get(self) -> Option<&'a CStr> {
        if self.p.is_null() {
            return None;
        }
        // SAFETY: non-NULL (checked), NUL-terminated and valid during `'a` (the contract of
        // `c_str`). `c_char` has alignment 1.
        Some(unsafe { CStr::from_ptr(self.p) })
    }
}

/// An array of C strings of the master (`fmi2SetDebugLogging`'s categories; see [`c_strs`]).
#[derive(Debug, Clone, Copy)]
pub struct CStrs<'a>(Input<'a, fmi2String>);

/// An array argument of `n` strings.
///
/// # Safety
/// `p` is NULL or points to `n` string pointers, each NULL or NUL-terminated, all valid and
/// unchanged during `'a` (the contracts of [`input`] and [`c_str`]).
#[inline]
pub unsafe fn c_strs<'a>(p: *const fmi2String, n: usize) -> CStrs<'a> {
    // SAFETY: the caller's contract includes `input`'s.
    CStrs(unsafe { input(p, n) })
}

impl<'a> CStrs<'a> {
    /// The count the master gave.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// True for a count of 0.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The strings (each `None` for a NULL entry); an error for a NULL array with `n > 0`.
    pub fn get(self) -> Result<impl Iterator<Item = Option<&'a CStr>>, NullArgument> {
        let ptrs = self.0.get()?;
        // SAFETY: each entry is NULL or a NUL-terminated string valid during `'a` (the
        // contract of `c_strs`).
        Ok(ptrs.iter().map(|&p| unsafe { c_str(p) }.get()))
    }
}

// ---------------------------------------------------------------------------------------
// Callbacks and the master's logger
// ---------------------------------------------------------------------------------------

/// The callbacks of `fmi2Instantiate` that these FMUs use, copied out of the master's struct.
#[derive(Debug, Clone, Copy)]
pub struct Callbacks {
    /// The master's logger with its `componentEnvironment`; `None` if the master passed NULL.
    pub logger: Option<MasterLogger>,
}

/// The `functions` argument of `fmi2Instantiate`, copied (the master may free its struct when
/// the call returns); `None` for NULL or a misaligned pointer.
///
/// # Safety
/// `p` is NULL or points to a readable `fmi2CallbackFunctions` whose `logger`, if not NULL, is
/// a function of the `fmi2CallbackLogger` signature that may be called with the struct's
/// `componentEnvironment` until the instance is freed (FMI 2.0 §2.1.5).
#[inline]
pub unsafe fn callbacks(p: *const fmi2CallbackFunctions) -> Option<Callbacks> {
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned (checked), readable by the caller's contract; copied by
    // value (`fmi2CallbackFunctions` is `Copy`: function pointers and a `void*`).
    let f = unsafe { ptr::read(p) };
    Some(Callbacks {
        logger: f.logger.map(|callback| MasterLogger {
            callback,
            environment: f.componentEnvironment,
        }),
    })
}

/// The master's logger and the `componentEnvironment` to call it with. Made only by
/// [`callbacks`], whose contract makes [`MasterLogger::log`] safe.
#[derive(Debug, Clone, Copy)]
pub struct MasterLogger {
    callback: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
    environment: fmi2ComponentEnvironment,
}

/// A log message that is safe as a printf format string: every `%` doubled, NUL bytes
/// removed. The only way to pass a message to [`MasterLogger::log`].
#[derive(Debug, Clone)]
pub struct LogMessage(CString);

impl LogMessage {
    /// `message` made safe as a format string.
    pub fn new(message: &str) -> LogMessage {
        LogMessage(CString::new(message.replace('%', "%%").replace('\0', "")).unwrap_or_default())
    }
}

impl MasterLogger {
    /// Calls the master's logger with the message as its format string and no variadic
    /// arguments.
    pub fn log(
        &self,
        instance_name: &CStr,
        status: fmi2Status,
        category: &CStr,
        message: &LogMessage,
    ) {
        // SAFETY: `callback` and `environment` are what the master passed to fmi2Instantiate,
        // callable until the instance is freed (the contract of `callbacks`); all strings are
        // valid NUL-terminated C strings for the duration of the call; the format string has
        // every '%' doubled (`LogMessage`), so no variadic argument is read.
        unsafe {
            (self.callback)(
                self.environment,
                instance_name.as_ptr(),
                status,
                category.as_ptr(),
                message.0.as_ptr(),
            );
        }
    }
}
