//! FMI 2.0 Co-Simulation export layer shared by the SCARA FMUs.
//!
//! An FMU crate implements [`CoSimModel`] for a plain Rust model and calls
//! [`export_cosim!`] once; that emits the 34 `fmi2*` C functions, each a one-line forward to
//! a generic body in [`exports`]. Call flow:
//!
//! ```text
//! master ──C ABI──▶ shim (export_cosim!) ──▶ exports::* ──dispatch──▶ CoSimModel ──▶ physics
//!                                           (NULL, handle, call sequence, permissions,
//!                                            panics, logging, status mapping)
//! ```
//!
//! This is the only crate of the workspace with `unsafe` code; it lives in [`ffi`] (pointer
//! helpers, with their safety contracts) and in the thin bodies of [`exports`].

pub mod exports;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod logger;
pub mod model;
pub mod resource;
pub mod state;

pub use model::{CoSimModel, ModelError, StateFormatError, StateReader, StateWriter};
pub use model_description;

/// Emits the 34 FMI 2.0 common and Co-Simulation functions for the model type `$model`.
///
/// Call it once at the root of a cdylib crate. Each shim is a snake_case function exported
/// under its C name with `#[unsafe(export_name = "fmi2…")]`, so the crate can still be used
/// as an rlib by its own tests. `tests/abi.rs` checks every signature against `fmi-sys`.
#[macro_export]
macro_rules! export_cosim {
    ($model:ty) => {
        /// `fmi2GetTypesPlatform`.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetTypesPlatform")]
        pub extern "C" fn fmi2_get_types_platform() -> *const ::std::ffi::c_char {
            $crate::exports::get_types_platform()
        }

        /// `fmi2GetVersion`.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetVersion")]
        pub extern "C" fn fmi2_get_version() -> *const ::std::ffi::c_char {
            $crate::exports::get_version()
        }

        /// `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2SetDebugLogging")]
        pub unsafe extern "C" fn fmi2_set_debug_logging(
            c: $crate::ffi::fmi2Component,
            logging_on: $crate::ffi::fmi2Boolean,
            n_categories: usize,
            categories: *const $crate::ffi::fmi2String,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                $crate::exports::set_debug_logging::<$model>(
                    c,
                    logging_on,
                    n_categories,
                    categories,
                )
            }
        }

        /// `fmi2Instantiate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2Instantiate")]
        pub unsafe extern "C" fn fmi2_instantiate(
            instance_name: $crate::ffi::fmi2String,
            fmu_type: $crate::ffi::fmi2Type,
            fmu_guid: $crate::ffi::fmi2String,
            fmu_resource_location: $crate::ffi::fmi2String,
            functions: *const $crate::ffi::fmi2CallbackFunctions,
            visible: $crate::ffi::fmi2Boolean,
            logging_on: $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Component {
            // SAFETY: forwarded under the same contract.
            unsafe {
                $crate::exports::instantiate::<$model>(
                    instance_name,
                    fmu_type,
                    fmu_guid,
                    fmu_resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }

        /// `fmi2FreeInstance`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2FreeInstance")]
        pub unsafe extern "C" fn fmi2_free_instance(c: $crate::ffi::fmi2Component) {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::free_instance::<$model>(c) }
        }

        /// `fmi2SetupExperiment`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2SetupExperiment")]
        pub unsafe extern "C" fn fmi2_setup_experiment(
            c: $crate::ffi::fmi2Component,
            tolerance_defined: $crate::ffi::fmi2Boolean,
            tolerance: $crate::ffi::fmi2Real,
            start_time: $crate::ffi::fmi2Real,
            stop_time_defined: $crate::ffi::fmi2Boolean,
            stop_time: $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                $crate::exports::setup_experiment::<$model>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
        }

        /// `fmi2EnterInitializationMode`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2EnterInitializationMode")]
        pub unsafe extern "C" fn fmi2_enter_initialization_mode(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::enter_initialization_mode::<$model>(c) }
        }

        /// `fmi2ExitInitializationMode`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2ExitInitializationMode")]
        pub unsafe extern "C" fn fmi2_exit_initialization_mode(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::exit_initialization_mode::<$model>(c) }
        }

        /// `fmi2Terminate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2Terminate")]
        pub unsafe extern "C" fn fmi2_terminate(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::terminate::<$model>(c) }
        }

        /// `fmi2Reset`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2Reset")]
        pub unsafe extern "C" fn fmi2_reset(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::reset::<$model>(c) }
        }

        $crate::__export_get_set!(
            $model,
            fmi2_get_real,
            "fmi2GetReal",
            get_real,
            *mut $crate::ffi::fmi2Real
        );
        $crate::__export_get_set!(
            $model,
            fmi2_get_integer,
            "fmi2GetInteger",
            get_integer,
            *mut $crate::ffi::fmi2Integer
        );
        $crate::__export_get_set!(
            $model,
            fmi2_get_boolean,
            "fmi2GetBoolean",
            get_boolean,
            *mut $crate::ffi::fmi2Boolean
        );
        $crate::__export_get_set!(
            $model,
            fmi2_get_string,
            "fmi2GetString",
            get_string,
            *mut $crate::ffi::fmi2String
        );
        $crate::__export_get_set!(
            $model,
            fmi2_set_real,
            "fmi2SetReal",
            set_real,
            *const $crate::ffi::fmi2Real
        );
        $crate::__export_get_set!(
            $model,
            fmi2_set_integer,
            "fmi2SetInteger",
            set_integer,
            *const $crate::ffi::fmi2Integer
        );
        $crate::__export_get_set!(
            $model,
            fmi2_set_boolean,
            "fmi2SetBoolean",
            set_boolean,
            *const $crate::ffi::fmi2Boolean
        );
        $crate::__export_get_set!(
            $model,
            fmi2_set_string,
            "fmi2SetString",
            set_string,
            *const $crate::ffi::fmi2String
        );

        /// `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetFMUstate")]
        pub unsafe extern "C" fn fmi2_get_fmu_state(
            c: $crate::ffi::fmi2Component,
            state: *mut $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::get_fmu_state::<$model>(c, state) }
        }

        /// `fmi2SetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2SetFMUstate")]
        pub unsafe extern "C" fn fmi2_set_fmu_state(
            c: $crate::ffi::fmi2Component,
            state: $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::set_fmu_state::<$model>(c, state) }
        }

        /// `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2FreeFMUstate")]
        pub unsafe extern "C" fn fmi2_free_fmu_state(
            c: $crate::ffi::fmi2Component,
            state: *mut $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::free_fmu_state::<$model>(c, state) }
        }

        /// `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2SerializedFMUstateSize")]
        pub unsafe extern "C" fn fmi2_serialized_fmu_state_size(
            c: $crate::ffi::fmi2Component,
            state: $crate::ffi::fmi2FMUstate,
            size: *mut usize,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::serialized_fmu_state_size::<$model>(c, state, size) }
        }

        /// `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2SerializeFMUstate")]
        pub unsafe extern "C" fn fmi2_serialize_fmu_state(
            c: $crate::ffi::fmi2Component,
            state: $crate::ffi::fmi2FMUstate,
            bytes: *mut $crate::ffi::fmi2Byte,
            size: usize,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::serialize_fmu_state::<$model>(c, state, bytes, size) }
        }

        /// `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2DeSerializeFMUstate")]
        pub unsafe extern "C" fn fmi2_de_serialize_fmu_state(
            c: $crate::ffi::fmi2Component,
            bytes: *const $crate::ffi::fmi2Byte,
            size: usize,
            state: *mut $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::de_serialize_fmu_state::<$model>(c, bytes, size, state) }
        }

        /// `fmi2GetDirectionalDerivative` (not provided: returns fmi2Error).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetDirectionalDerivative")]
        pub unsafe extern "C" fn fmi2_get_directional_derivative(
            c: $crate::ffi::fmi2Component,
            _v_unknown_ref: *const $crate::ffi::fmi2ValueReference,
            _n_unknown: usize,
            _v_known_ref: *const $crate::ffi::fmi2ValueReference,
            _n_known: usize,
            _dv_known: *const $crate::ffi::fmi2Real,
            _dv_unknown: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::get_directional_derivative::<$model>(c) }
        }

        /// `fmi2SetRealInputDerivatives` (not supported: returns fmi2Error).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2SetRealInputDerivatives")]
        pub unsafe extern "C" fn fmi2_set_real_input_derivatives(
            c: $crate::ffi::fmi2Component,
            _vr: *const $crate::ffi::fmi2ValueReference,
            _nvr: usize,
            _order: *const $crate::ffi::fmi2Integer,
            _value: *const $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::set_real_input_derivatives::<$model>(c) }
        }

        /// `fmi2GetRealOutputDerivatives` (not supported: returns fmi2Error).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetRealOutputDerivatives")]
        pub unsafe extern "C" fn fmi2_get_real_output_derivatives(
            c: $crate::ffi::fmi2Component,
            _vr: *const $crate::ffi::fmi2ValueReference,
            _nvr: usize,
            _order: *const $crate::ffi::fmi2Integer,
            _value: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::get_real_output_derivatives::<$model>(c) }
        }

        /// `fmi2DoStep`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2DoStep")]
        pub unsafe extern "C" fn fmi2_do_step(
            c: $crate::ffi::fmi2Component,
            current_communication_point: $crate::ffi::fmi2Real,
            communication_step_size: $crate::ffi::fmi2Real,
            no_set_fmu_state_prior_to_current_point: $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                $crate::exports::do_step::<$model>(
                    c,
                    current_communication_point,
                    communication_step_size,
                    no_set_fmu_state_prior_to_current_point,
                )
            }
        }

        /// `fmi2CancelStep` (never legal: steps are synchronous).
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2CancelStep")]
        pub unsafe extern "C" fn fmi2_cancel_step(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::cancel_step::<$model>(c) }
        }

        /// `fmi2GetStatus`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetStatus")]
        pub unsafe extern "C" fn fmi2_get_status(
            c: $crate::ffi::fmi2Component,
            kind: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Status,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::get_status::<$model>(c, kind, value) }
        }

        /// `fmi2GetRealStatus`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetRealStatus")]
        pub unsafe extern "C" fn fmi2_get_real_status(
            c: $crate::ffi::fmi2Component,
            kind: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::get_real_status::<$model>(c, kind, value) }
        }

        /// `fmi2GetIntegerStatus`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetIntegerStatus")]
        pub unsafe extern "C" fn fmi2_get_integer_status(
            c: $crate::ffi::fmi2Component,
            kind: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Integer,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                $crate::exports::get_no_status::<$model, _>(
                    c,
                    $crate::state::Func::GetIntegerStatus,
                    kind,
                    value,
                )
            }
        }

        /// `fmi2GetBooleanStatus`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetBooleanStatus")]
        pub unsafe extern "C" fn fmi2_get_boolean_status(
            c: $crate::ffi::fmi2Component,
            kind: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::get_boolean_status::<$model>(c, kind, value) }
        }

        /// `fmi2GetStringStatus`.
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi2GetStringStatus")]
        pub unsafe extern "C" fn fmi2_get_string_status(
            c: $crate::ffi::fmi2Component,
            kind: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2String,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe {
                $crate::exports::get_no_status::<$model, _>(
                    c,
                    $crate::state::Func::GetStringStatus,
                    kind,
                    value,
                )
            }
        }
    };
}

/// One Get/Set shim (used by [`export_cosim!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __export_get_set {
    ($model:ty, $fn_name:ident, $c_name:literal, $body:ident, $value_ty:ty) => {
        #[doc = concat!("`", $c_name, "`.")]
        ///
        /// # Safety
        /// FMI 2.0 argument contract.
        #[allow(unsafe_code)]
        #[unsafe(export_name = $c_name)]
        pub unsafe extern "C" fn $fn_name(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: $value_ty,
        ) -> $crate::ffi::fmi2Status {
            // SAFETY: forwarded under the same contract.
            unsafe { $crate::exports::$body::<$model>(c, vr, nvr, value) }
        }
    };
}
