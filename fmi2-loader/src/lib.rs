//! The importer side of FMI 2.0 Co-Simulation and Model Exchange, in one crate: loading an
//! FMU's shared library, a safe [`Instance`] with typed calls, and a deliberately raw escape
//! hatch ([`raw`]) for the tests of an FMU's argument checks.
//!
//! - [`Library::load`] loads the binary with `libloading` and resolves its 34 `fmi2*`
//!   functions ([`FMI2_FUNCTIONS`]) into an [`Fmi2Api`], a table of typed function pointers
//!   with the signatures of `fmi2FunctionTypes.h`, written with the `#[repr(C)]` types of
//!   `fmi2_export::ffi` (the FMU side checks those against the official headers at compile
//!   time; this crate needs no `fmi-sys`, so no libclang). A missing function is reported at
//!   load time, by name and file. The 10 Model Exchange functions ([`FMI2_ME_FUNCTIONS`],
//!   [`Fmi2MeApi`]) are optional: resolved if the binary exports all of them
//!   ([`Library::me_api`]), absent for a Co-Simulation-only binary (which still loads), an
//!   error if only some are there. [`Library::in_process`] wraps a table of an FMU crate's
//!   in-process shims instead (`fmi2_conformance::api!`).
//! - [`Library::instantiate`] makes an [`Instance`] whose logger is the C variadic function
//!   of `src/logger.c` (compiled with `cc` for linux64 and win64; it formats with
//!   `vsnprintf`, as importers do) writing into the instance's own [`Log`]. Every typed call
//!   answers `Ok` for `fmi2OK`, or a [`CallError`] that names the instance, the function, the
//!   [`Status`] and what was logged since the call began; the step path (`get_real`,
//!   `set_real`, `do_step`) is `#[inline]` and allocates nothing. The instance is freed on
//!   drop. [`Library::instantiate_me`] makes a Model Exchange instance, with the ten ME
//!   calls as typed methods ([`Instance::set_time`], [`Instance::get_derivatives`],
//!   [`Instance::new_discrete_states`] into an [`EventInfo`], …); the integrator's path
//!   (`set_time`, `set_continuous_states`, `get_derivatives`, `completed_integrator_step`)
//!   allocates nothing either.
//! - [`raw`]: NULL pointers, counts that do not match, short buffers, hostile strings and
//!   foreign or freed FMU states, described as data and executed inside this crate, so that
//!   the hostile-argument tests need no `unsafe`.
//!
//! The users: the benchmarks (`scara-bench`), the raw C-ABI master (`scara-abi-master`, built
//! for linux64 and win64), the bad-input and dependency tests of the packaged archives
//! (`integration-tests`), and `fmi2-conformance`, which fills an [`Fmi2Api`] from an FMU
//! crate's in-process shims.
//!
//! All `unsafe` code of the crate is in two private modules, each with its safety argument at
//! the top: `dl` (loading and resolving) and `call` (every call of an FMU function, the
//! logger's Rust end); everything else is safe code.
#![deny(unsafe_code)]

use std::ffi::c_char;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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

/// The one table of the 10 FMI 2.0 Model Exchange functions (FMI 2.0.4 §3.2), as
/// [`fmi2_functions!`] for the 34: the field of [`Fmi2MeApi`], the exported name, the
/// signature of `fmi2FunctionTypes.h`. A Co-Simulation-only binary exports none of them.
macro_rules! fmi2_me_functions {
    ($then:ident) => {
        $then! {
            enter_event_mode = "fmi2EnterEventMode":
                unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            new_discrete_states = "fmi2NewDiscreteStates":
                unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
            enter_continuous_time_mode = "fmi2EnterContinuousTimeMode":
                unsafe extern "C" fn(fmi2Component) -> fmi2Status;
            completed_integrator_step = "fmi2CompletedIntegratorStep": unsafe extern "C" fn(
                fmi2Component, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status;
            set_time = "fmi2SetTime": unsafe extern "C" fn(fmi2Component, fmi2Real) -> fmi2Status;
            set_continuous_states = "fmi2SetContinuousStates": unsafe extern "C" fn(
                fmi2Component, *const fmi2Real, usize) -> fmi2Status;
            get_derivatives = "fmi2GetDerivatives": unsafe extern "C" fn(
                fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
            get_event_indicators = "fmi2GetEventIndicators": unsafe extern "C" fn(
                fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
            get_continuous_states = "fmi2GetContinuousStates": unsafe extern "C" fn(
                fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
            get_nominals_of_continuous_states = "fmi2GetNominalsOfContinuousStates":
                unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;
        }
    };
}

/// `fmi2EventInfo` of `fmi2FunctionTypes.h` (FMI 2.0.4 §3.2.2), the `#[repr(C)]` type of
/// the export layer: what `fmi2NewDiscreteStates` fills in. [`EventInfo`] is its safe form.
pub use fmi2_export::ffi::fmi2EventInfo;

macro_rules! define_me_api {
    ($($field:ident = $symbol:literal : $ty:ty;)*) => {
        /// The 10 FMI 2.0 Model Exchange entry points of one FMU, as typed function pointers
        /// (the contract of [`Fmi2Api`] holds for each): resolved by [`Library::load`] when
        /// the binary exports all of them, or an FMU crate's in-process shims
        /// ([`Library::in_process_with_me`]).
        #[derive(Debug, Clone, Copy)]
        pub struct Fmi2MeApi {
            $(
                #[doc = concat!("`", $symbol, "`.")]
                pub $field: $ty,
            )*
        }

        /// The 10 functions of FMI 2.0 Model Exchange, in the order of the fields of
        /// [`Fmi2MeApi`]: a binary exports all of them (ME, or ME and CS: 44 with
        /// [`FMI2_FUNCTIONS`]) or none (CS only).
        pub const FMI2_ME_FUNCTIONS: [&str; 10] = [$($symbol),*];
    };
}

fmi2_me_functions!(define_me_api);

macro_rules! define_api {
    ($($field:ident = $symbol:literal : $ty:ty;)*) => {
        /// The 34 FMI 2.0 common and Co-Simulation entry points of one FMU, as typed function
        /// pointers: resolved from a shared library by [`Library::load`], or an FMU crate's
        /// in-process `#[export_name = "fmi2…"]` shims (`fmi2_conformance::api!`).
        ///
        /// Every pointer is a live FMI 2.0 function with the signature of its field: that is
        /// the contract of the type, on which [`Library::in_process`] relies (the in-process
        /// shims are never unloaded; a table of a loaded [`Library`] is only called through
        /// that library, which keeps the binary loaded). Each is an `unsafe fn`: its caller
        /// upholds the FMI 2.0 argument contract of the function (FMI 2.0.4 §2.1, §4.2);
        /// this crate's [`Instance`] and [`raw`] hatch are those callers.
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
mod call;
#[allow(unsafe_code)]
mod dl;
mod log;
pub mod raw;

pub use call::{EventInfo, FmuState, Instance, InstantiateArgs, StatusKind};
pub use log::{CallError, Log, LogRecord, Status, show, take_thread_log};

/// An FMU's 34 FMI 2.0 functions ([`Fmi2Api`]) and what keeps them callable: a loaded shared
/// library ([`Library::load`]; unloaded, `dlclose`/`FreeLibrary`, when the last clone and the
/// last [`Instance`] of it are gone), or an FMU crate's in-process shims
/// ([`Library::in_process`]). Cloning is cheap (an `Arc`).
#[derive(Clone)]
pub struct Library(Arc<Loaded>);

struct Loaded {
    api: Fmi2Api,
    /// The Model Exchange functions (`None`: a Co-Simulation-only binary).
    me: Option<Fmi2MeApi>,
    origin: Origin,
    // Declared last: unloaded after everything else of the struct is gone.
    _lib: Option<libloading::Library>,
}

enum Origin {
    File(PathBuf),
    InProcess(String),
}

impl fmt::Debug for Library {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0.origin {
            Origin::File(p) => f.debug_struct("Library").field("path", p).finish(),
            Origin::InProcess(n) => f.debug_struct("Library").field("in_process", n).finish(),
        }
    }
}

impl Library {
    /// The FMI 2.0 functions of an FMU crate linked into this process, `api` as
    /// `fmi2_conformance::api!` fills it from the crate's `#[export_name = "fmi2…"]` shims;
    /// `name` names it in messages. (The contract of [`Fmi2Api`]: every pointer is a live
    /// FMI 2.0 function.)
    pub fn in_process(api: Fmi2Api, name: &str) -> Library {
        Library::in_process_with_me(api, None, name)
    }

    /// [`Library::in_process`] with the crate's Model Exchange shims too (`None`: a
    /// Co-Simulation-only crate), under the same contract.
    pub fn in_process_with_me(api: Fmi2Api, me: Option<Fmi2MeApi>, name: &str) -> Library {
        Library(Arc::new(Loaded {
            api,
            me,
            origin: Origin::InProcess(name.to_owned()),
            _lib: None,
        }))
    }

    /// The 10 Model Exchange functions of this library, `None` if it exports none of them
    /// (Co-Simulation only). Calling them is `unsafe`; [`Instance`] and [`raw`] are the safe
    /// ways.
    #[inline(always)]
    pub fn me_api(&self) -> Option<&Fmi2MeApi> {
        self.0.me.as_ref()
    }

    /// Whether the library has the Model Exchange functions ([`Library::me_api`]).
    pub fn has_model_exchange(&self) -> bool {
        self.0.me.is_some()
    }

    /// The 34 FMI 2.0 functions of this library. Calling them is `unsafe`; [`Instance`] and
    /// [`raw`] are the safe ways.
    #[inline(always)]
    pub fn api(&self) -> &Fmi2Api {
        &self.0.api
    }

    /// The path the library was loaded from (`None`: in-process).
    pub fn path(&self) -> Option<&Path> {
        match &self.0.origin {
            Origin::File(p) => Some(p),
            Origin::InProcess(_) => None,
        }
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
    /// The library exports some of the [`FMI2_ME_FUNCTIONS`] but not all (a binary has all
    /// ten or none).
    IncompleteModelExchange {
        /// The library's path.
        path: PathBuf,
        /// The Model Exchange names that are not exported, in the order of
        /// [`FMI2_ME_FUNCTIONS`].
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
            LoadError::IncompleteModelExchange { path, missing } => write!(
                f,
                "{} exports only {} of the {} FMI 2.0 Model Exchange functions (all or none): \
                 missing {}",
                path.display(),
                FMI2_ME_FUNCTIONS.len() - missing.len(),
                FMI2_ME_FUNCTIONS.len(),
                missing.join(", ")
            ),
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LoadError::Open { source, .. } => Some(source),
            LoadError::Missing { .. } | LoadError::IncompleteModelExchange { .. } => None,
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

    /// The 10 Model Exchange names of FMI 2.0.4 §3.2, none of them also a common or CS name:
    /// 44 in all for an ME+CS binary.
    #[test]
    fn the_me_list_has_the_10_names_of_the_standard() {
        let mut names = FMI2_ME_FUNCTIONS.to_vec();
        names.sort_unstable();
        assert_eq!(
            names,
            [
                "fmi2CompletedIntegratorStep",
                "fmi2EnterContinuousTimeMode",
                "fmi2EnterEventMode",
                "fmi2GetContinuousStates",
                "fmi2GetDerivatives",
                "fmi2GetEventIndicators",
                "fmi2GetNominalsOfContinuousStates",
                "fmi2NewDiscreteStates",
                "fmi2SetContinuousStates",
                "fmi2SetTime",
            ]
        );
        let mut all: Vec<&str> = FMI2_FUNCTIONS
            .iter()
            .chain(&FMI2_ME_FUNCTIONS)
            .copied()
            .collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 44);
    }

    /// `fmi2EventInfo` has the C layout of `fmi2FunctionTypes.h`: five `int`s, then a
    /// `double` at the next 8-byte boundary.
    #[test]
    fn event_info_has_the_c_layout() {
        assert_eq!(
            std::mem::offset_of!(fmi2EventInfo, nextEventTimeDefined),
            16
        );
        assert_eq!(std::mem::offset_of!(fmi2EventInfo, nextEventTime), 24);
        assert_eq!(std::mem::size_of::<fmi2EventInfo>(), 32);
    }
}
