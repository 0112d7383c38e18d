//! The one raw-ABI loader of an FMI 2.0 Co-Simulation FMU's shared library.
//!
//! [`Library::load`] loads the binary with `libloading` and resolves its 34 `fmi2*` functions
//! ([`FMI2_FUNCTIONS`]) into an [`Fmi2Api`], a table of typed function pointers with the
//! signatures of `fmi2FunctionTypes.h`, written with the `#[repr(C)]` types of
//! `fmi2_export::ffi` (the FMU side checks those against the official headers at compile
//! time; this crate needs no `fmi-sys`, so no libclang). A missing function is reported at
//! load time, by name and file, although a user need not call them all.
//!
//! The users: the benchmarks (`scara-bench`), the raw C-ABI master (`scara-abi-master`, built
//! for linux64 and win64), the bad-input tests of the packaged archives
//! (`integration-tests/tests/bad_inputs.rs`), and `fmi2-conformance`, which re-exports
//! [`Fmi2Api`] and fills it from an FMU crate's in-process shims instead (its `api!` macro).
//!
//! All `unsafe` code of the crate is in the private module `dl`, with its safety argument at
//! the top; everything else is safe code.
#![deny(unsafe_code)]

use std::ffi::c_char;
use std::fmt;
use std::path::{Path, PathBuf};

use fmi2_export::ffi::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer,
    fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference,
};

/// The one table of the 34 FMI 2.0 Co-Simulation functions (FMI 2.0.4 §2.1 and §4.2): the
/// field of [`Fmi2Api`], the exported name, and the signature of `fmi2FunctionTypes.h`.
/// Invokes `$then!` with it; the struct, [`FMI2_FUNCTIONS`] and the resolver are all made
/// from it, so they cannot disagree.
macro_rules! fmi2_functions {
    ($then:ident) => {
        $then! {
            get_types_platform = "fmi2GetTypesPlatform": unsafe extern "C" fn() -> *const c_char;
            get_version = "fmi2GetVersion": unsafe extern "C" fn() -> *const c_char;
            set_debug_logging = "fmi2SetDebugLogging": unsafe extern "C" fn(
                fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
            instantiate = "fmi2Instantiate": unsafe extern "C" fn(
                fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions,
                fmi2Boolean, fmi2Boolean) -> fmi2Component;
            free_instance = "fmi2FreeInstance": unsafe extern "C" fn(fmi2Component);
            setup_experiment = "fmi2SetupExperiment": unsafe extern "C" fn(
                fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real)
                -> fmi2Status;
            enter_initialization_mode = "fmi2EnterInitializationMode":
                unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            exit_initialization_mode = "fmi2ExitInitializationMode":
                unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            terminate = "fmi2Terminate": unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            reset = "fmi2Reset": unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            get_real = "fmi2GetReal": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
            get_integer = "fmi2GetInteger": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
            get_boolean = "fmi2GetBoolean": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
            get_string = "fmi2GetString": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
            set_real = "fmi2SetReal": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
            set_integer = "fmi2SetInteger": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer)
                -> fmi2Status;
            set_boolean = "fmi2SetBoolean": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean)
                -> fmi2Status;
            set_string = "fmi2SetString": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2String)
                -> fmi2Status;
            get_fmu_state = "fmi2GetFMUstate":
                unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
            set_fmu_state = "fmi2SetFMUstate":
                unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
            free_fmu_state = "fmi2FreeFMUstate":
                unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
            serialized_fmu_state_size = "fmi2SerializedFMUstateSize":
                unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
            serialize_fmu_state = "fmi2SerializeFMUstate": unsafe extern "C" fn(
                fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
            de_serialize_fmu_state = "fmi2DeSerializeFMUstate": unsafe extern "C" fn(
                fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
            get_directional_derivative = "fmi2GetDirectionalDerivative": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference,
                usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
            set_real_input_derivatives = "fmi2SetRealInputDerivatives": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer,
                *const fmi2Real) -> fmi2Status;
            get_real_output_derivatives = "fmi2GetRealOutputDerivatives": unsafe extern "C" fn(
                fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer,
                *mut fmi2Real) -> fmi2Status;
            do_step = "fmi2DoStep": unsafe extern "C" fn(
                fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
            cancel_step = "fmi2CancelStep": unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            get_status = "fmi2GetStatus": unsafe extern "C" fn(
                fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
            get_real_status = "fmi2GetRealStatus": unsafe extern "C" fn(
                fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
            get_integer_status = "fmi2GetIntegerStatus": unsafe extern "C" fn(
                fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
            get_boolean_status = "fmi2GetBooleanStatus": unsafe extern "C" fn(
                fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
            get_string_status = "fmi2GetStringStatus": unsafe extern "C" fn(
                fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
        }
    };
}

macro_rules! define_api {
    ($($field:ident = $symbol:literal : $ty:ty;)*) => {
        /// The 34 FMI 2.0 common and Co-Simulation entry points of one FMU, as typed function
        /// pointers: resolved from a shared library by [`Library::load`], or an FMU crate's
        /// in-process `#[export_name = "fmi2…"]` shims (`fmi2_conformance::api!`).
        ///
        /// Every pointer is a live FMI 2.0 function with the signature of its field (the
        /// in-process shims are never unloaded; for a table of a [`Library`], its
        /// [`Library::load`] caller promises not to call a copy of the table after the library
        /// is dropped). Each is an `unsafe fn`: its caller upholds the FMI 2.0 argument
        /// contract of the function (FMI 2.0.4 §2.1, §4.2).
        #[derive(Debug, Clone, Copy)]
        pub struct Fmi2Api {
            $(
                #[doc = concat!("`", $symbol, "`.")]
                pub $field: $ty,
            )*
        }

        /// The 34 functions of FMI 2.0 Co-Simulation (docs/design/fmi2-export.md §1): 25
        /// common, 9 CS, in the order of the fields of [`Fmi2Api`]; [`Library::load`] resolves
        /// exactly these names.
        pub const FMI2_FUNCTIONS: [&str; 34] = [$($symbol),*];
    };
}

fmi2_functions!(define_api);

#[allow(unsafe_code)]
mod dl;

/// A loaded FMU shared library and its resolved [`Fmi2Api`]. Dropping it unloads the library
/// (`dlclose`, `FreeLibrary`), after which no pointer of its table may be called.
pub struct Library {
    api: Fmi2Api,
    path: PathBuf,
    // Declared last: unloaded after everything else of the struct is gone.
    _lib: libloading::Library,
}

impl fmt::Debug for Library {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Library").field("path", &self.path).finish()
    }
}

impl Library {
    /// The 34 FMI 2.0 functions of this library; their pointers are valid while `self` is
    /// alive (see [`Fmi2Api`]).
    #[inline]
    pub fn api(&self) -> &Fmi2Api {
        &self.api
    }

    /// The path the library was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Why [`Library::load`] failed.
#[derive(Debug)]
pub enum LoadError {
    /// The shared library could not be loaded (missing file, not a shared library of this
    /// platform, an unresolved import, …).
    Open {
        /// The library's path.
        path: PathBuf,
        /// What the platform's loader said.
        source: libloading::Error,
    },
    /// The library was loaded but lacks some of the [`FMI2_FUNCTIONS`].
    Missing {
        /// The library's path.
        path: PathBuf,
        /// The names that are not exported, in the order of [`FMI2_FUNCTIONS`].
        missing: Vec<&'static str>,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Open { path, source } => {
                write!(f, "cannot load {}: {source}", path.display())
            }
            LoadError::Missing { path, missing } => write!(
                f,
                "{} does not export {} of the {} FMI 2.0 functions: {}",
                path.display(),
                missing.len(),
                FMI2_FUNCTIONS.len(),
                missing.join(", ")
            ),
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LoadError::Open { source, .. } => Some(source),
            LoadError::Missing { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_has_34_distinct_fmi2_names() {
        let mut names = FMI2_FUNCTIONS.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
        assert!(FMI2_FUNCTIONS.iter().all(|n| n.starts_with("fmi2")));
    }
}
