//! The C types of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h` (FMI 3.0.2), re-encoded
//! here rather than taken from the front end (`fmi3_export::ffi`): the tables [`super::Fmi3Api`]
//! and [`super::Fmi3MeApi`] are filled from an FMU crate's shims, so a shim whose signature
//! differs from the standard's header does not compile. (Type aliases, so the shims' own
//! aliases of the same C types are the same Rust types.)
#![allow(non_camel_case_types)]

use std::ffi::{c_char, c_uint, c_void};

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
/// `fmi3Status`, a C enum without negative values (`unsigned int` on the Linux and Windows
/// ABIs, as bindgen reads the header): fmi3OK 0, fmi3Warning 1, fmi3Discard 2, fmi3Error 3,
/// fmi3Fatal 4.
pub type fmi3Status = c_uint;
/// `fmi3DependencyKind`, a C enum.
pub type fmi3DependencyKind = c_uint;
/// `fmi3IntervalQualifier`, a C enum.
pub type fmi3IntervalQualifier = c_uint;

/// `fmi3LogMessageCallback`.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// `fmi3IntermediateUpdateCallback`.
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// `fmi3ClockUpdateCallback`.
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback`.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback`.
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
