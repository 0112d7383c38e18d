//! FMI 2.0 Co-Simulation and Model Exchange export layer, generic over the model: it knows no
//! FMU, only the [`CoSimModel`] (and [`ModelExchange`]) an FMU crate implements and its
//! [`model_description::ModelInfo`] table.
//!
//! An FMU's library crate declares its variables once with [`declare_variables!`](macro@crate::declare_variables) (the
//! value references, the table rows and where each value lives in the model: the get/set
//! dispatch of [`VariableAccess`] follows), implements [`CoSimModel`] for a plain Rust model,
//! and its cdylib crate calls [`export_cosim!`] once (or [`export_model_exchange_and_cosim!`]
//! for a model that also implements [`ModelExchange`]); that emits the 34 (44) `fmi2*` C
//! functions from one table, each a
//! forward to a safe generic body in [`exports`] with its raw arguments turned into typed
//! values by the constructors of [`ffi`]. Call flow:
//!
//! ```text
//! master ──C ABI──▶ shim (export_cosim!) ──▶ exports::* ──dispatch──▶ CoSimModel ──▶ physics
//!                                           (NULL, handle, call sequence, permissions,
//!                                            panics, logging, status mapping)
//! ```
//!
//! `unsafe` code is denied in this crate (and in the FMU crates built on it) except in
//! [`ffi`]: the `unsafe fn` constructors that turn the master's raw arguments into typed
//! values (with the safety argument: what FMI 2.0 obliges the master to pass, what is checked
//! there, what is the master's obligation), and the call of the master's logger. Every other
//! module, [`exports`] included, is safe code. The only other place that needs `unsafe` is what
//! [`export_cosim!`] emits: each shim is an `unsafe extern "C" fn` under
//! `#[unsafe(export_name)]` whose one `unsafe` block calls the `ffi` constructors;
//! `#[allow(unsafe_code)]` is on those generated items only.
#![deny(unsafe_code)]

pub mod exports;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod logger;
pub mod model;
pub mod model_exchange;
pub mod resource;
pub mod state;
pub mod variables;

pub use instance::at_start;
pub use model::{
    CoSimModel, EventUpdate, Interface, ModelError, ModelExchange, Severity, StateFormatError,
    StateReader, StateWriter,
};
pub use model_description;
pub use variables::VariableAccess;

/// Emits the 34 FMI 2.0 common and Co-Simulation functions for the model type `$model`.
///
/// Call it once at the root of a cdylib crate. Each shim is a snake_case function exported
/// under its C name with `#[unsafe(export_name = "fmi2…")]`, so the crate can still be used
/// as an rlib by its own tests. `tests/abi.rs` checks every signature against `fmi-sys`.
///
/// The shims are one table, one line per function: C name, Rust name, the C parameters (types
/// of [`ffi`], or `usize` for `size_t`), and the generic body of [`exports`] it calls, each
/// argument either passed as is (plain values: numbers, `fmi2Boolean`, `fmi2FMUstate`
/// addresses) or through the [`ffi`] constructor named with it (`instance(c)`,
/// `input(vr, nvr)`, `output(value, nvr)`, `out(value)`, `c_str(s)`, …). The two functions
/// without arguments are marked `safe`. The expansion is the hidden `__shims!`.
#[macro_export]
macro_rules! export_cosim {
    ($model:ty) => {
        const _: () = assert!(
            !<$model as $crate::CoSimModel>::INFO.model_exchange,
            "the table says model_exchange: use fmi2_export::export_model_exchange_and_cosim!"
        );
        $crate::export_cosim!(@functions $model);
    };
    (@functions $model:ty) => {
        $crate::__shims! { $model;
            safe "fmi2GetTypesPlatform" fmi2_get_types_platform() -> fmi2String = get_types_platform();
            safe "fmi2GetVersion" fmi2_get_version() -> fmi2String = get_version();
            "fmi2SetDebugLogging" fmi2_set_debug_logging(c: fmi2Component, logging_on: fmi2Boolean, n_categories: usize, categories: *const fmi2String) -> fmi2Status = set_debug_logging(instance(c), logging_on, c_strs(categories, n_categories));
            "fmi2Instantiate" fmi2_instantiate(instance_name: fmi2String, fmu_type: fmi2Type, fmu_guid: fmi2String, fmu_resource_location: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component = instantiate(c_str(instance_name), fmu_type, c_str(fmu_guid), c_str(fmu_resource_location), callbacks(functions), visible, logging_on);
            "fmi2FreeInstance" fmi2_free_instance(c: fmi2Component) = free_instance(take_instance(c));
            "fmi2SetupExperiment" fmi2_setup_experiment(c: fmi2Component, tolerance_defined: fmi2Boolean, tolerance: fmi2Real, start_time: fmi2Real, stop_time_defined: fmi2Boolean, stop_time: fmi2Real) -> fmi2Status = setup_experiment(instance(c), tolerance_defined, tolerance, start_time, stop_time_defined, stop_time);
            "fmi2EnterInitializationMode" fmi2_enter_initialization_mode(c: fmi2Component) -> fmi2Status = enter_initialization_mode(instance(c));
            "fmi2ExitInitializationMode" fmi2_exit_initialization_mode(c: fmi2Component) -> fmi2Status = exit_initialization_mode(instance(c));
            "fmi2Terminate" fmi2_terminate(c: fmi2Component) -> fmi2Status = terminate(instance(c));
            "fmi2Reset" fmi2_reset(c: fmi2Component) -> fmi2Status = reset(instance(c));
            "fmi2GetReal" fmi2_get_real(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status = get_real(instance(c), input(vr, nvr), output(value, nvr));
            "fmi2GetInteger" fmi2_get_integer(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status = get_integer(instance(c), input(vr, nvr), output(value, nvr));
            "fmi2GetBoolean" fmi2_get_boolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status = get_boolean(instance(c), input(vr, nvr), output(value, nvr));
            "fmi2GetString" fmi2_get_string(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status = get_string(instance(c), input(vr, nvr), output(value, nvr));
            "fmi2SetReal" fmi2_set_real(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status = set_real(instance(c), input(vr, nvr), input(value, nvr));
            "fmi2SetInteger" fmi2_set_integer(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status = set_integer(instance(c), input(vr, nvr), input(value, nvr));
            "fmi2SetBoolean" fmi2_set_boolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status = set_boolean(instance(c), input(vr, nvr), input(value, nvr));
            "fmi2SetString" fmi2_set_string(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status = set_string(instance(c), input(vr, nvr), input(value, nvr));
            "fmi2GetFMUstate" fmi2_get_fmu_state(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status = get_fmu_state(instance(c), out(state));
            "fmi2SetFMUstate" fmi2_set_fmu_state(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status = set_fmu_state(instance(c), state);
            "fmi2FreeFMUstate" fmi2_free_fmu_state(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status = free_fmu_state(instance(c), out(state));
            "fmi2SerializedFMUstateSize" fmi2_serialized_fmu_state_size(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status = serialized_fmu_state_size(instance(c), state, out(size));
            "fmi2SerializeFMUstate" fmi2_serialize_fmu_state(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status = serialize_fmu_state(instance(c), state, bytes_out(bytes, size));
            "fmi2DeSerializeFMUstate" fmi2_de_serialize_fmu_state(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status = de_serialize_fmu_state(instance(c), bytes_in(bytes, size), out(state));
            "fmi2GetDirectionalDerivative" fmi2_get_directional_derivative(c: fmi2Component, _v_unknown_ref: *const fmi2ValueReference, _n_unknown: usize, _v_known_ref: *const fmi2ValueReference, _n_known: usize, _dv_known: *const fmi2Real, _dv_unknown: *mut fmi2Real) -> fmi2Status = get_directional_derivative(instance(c));
            "fmi2SetRealInputDerivatives" fmi2_set_real_input_derivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *const fmi2Real) -> fmi2Status = set_real_input_derivatives(instance(c));
            "fmi2GetRealOutputDerivatives" fmi2_get_real_output_derivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *mut fmi2Real) -> fmi2Status = get_real_output_derivatives(instance(c));
            "fmi2DoStep" fmi2_do_step(c: fmi2Component, current_communication_point: fmi2Real, communication_step_size: fmi2Real, no_set_fmu_state_prior_to_current_point: fmi2Boolean) -> fmi2Status = do_step(instance(c), current_communication_point, communication_step_size, no_set_fmu_state_prior_to_current_point);
            "fmi2CancelStep" fmi2_cancel_step(c: fmi2Component) -> fmi2Status = cancel_step(instance(c));
            "fmi2GetStatus" fmi2_get_status(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status = get_status(instance(c), kind, out(value));
            "fmi2GetRealStatus" fmi2_get_real_status(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status = get_real_status(instance(c), kind, out(value));
            "fmi2GetIntegerStatus" fmi2_get_integer_status(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status = get_integer_status(instance(c), kind, out(value));
            "fmi2GetBooleanStatus" fmi2_get_boolean_status(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status = get_boolean_status(instance(c), kind, out(value));
            "fmi2GetStringStatus" fmi2_get_string_status(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status = get_string_status(instance(c), kind, out(value));
        }
    };
}

/// Emits the 44 FMI 2.0 functions of an FMU with both interfaces: the 34 of
/// [`export_cosim!`] and the 10 of Model Exchange, for the model type `$model`, which
/// implements [`ModelExchange`] and whose table says `model_exchange: true` (a compile error
/// otherwise). One binary then serves `<ModelExchange>` and `<CoSimulation>` under the same
/// `modelIdentifier`, as the Reference FMUs do; `fmi2Instantiate` picks the interface from
/// `fmuType`. The ME lines use the same table form and constructors as [`export_cosim!`]'s.
#[macro_export]
macro_rules! export_model_exchange_and_cosim {
    ($model:ty) => {
        const _: () = assert!(
            <$model as $crate::CoSimModel>::INFO.model_exchange,
            "the table does not say model_exchange: true"
        );
        $crate::export_cosim!(@functions $model);
        $crate::__shims! { $model;
            "fmi2EnterEventMode" fmi2_enter_event_mode(c: fmi2Component) -> fmi2Status = enter_event_mode(instance(c));
            "fmi2NewDiscreteStates" fmi2_new_discrete_states(c: fmi2Component, event_info: *mut fmi2EventInfo) -> fmi2Status = new_discrete_states(instance(c), out(event_info));
            "fmi2EnterContinuousTimeMode" fmi2_enter_continuous_time_mode(c: fmi2Component) -> fmi2Status = enter_continuous_time_mode(instance(c));
            "fmi2CompletedIntegratorStep" fmi2_completed_integrator_step(c: fmi2Component, no_set_fmu_state_prior_to_current_point: fmi2Boolean, enter_event_mode: *mut fmi2Boolean, terminate_simulation: *mut fmi2Boolean) -> fmi2Status = completed_integrator_step(instance(c), no_set_fmu_state_prior_to_current_point, out(enter_event_mode), out(terminate_simulation));
            "fmi2SetTime" fmi2_set_time(c: fmi2Component, time: fmi2Real) -> fmi2Status = set_time(instance(c), time);
            "fmi2SetContinuousStates" fmi2_set_continuous_states(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status = set_continuous_states(instance(c), input(x, nx));
            "fmi2GetDerivatives" fmi2_get_derivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status = get_derivatives(instance(c), output(derivatives, nx));
            "fmi2GetEventIndicators" fmi2_get_event_indicators(c: fmi2Component, event_indicators: *mut fmi2Real, ni: usize) -> fmi2Status = get_event_indicators(instance(c), output(event_indicators, ni));
            "fmi2GetContinuousStates" fmi2_get_continuous_states(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status = get_continuous_states(instance(c), output(x, nx));
            "fmi2GetNominalsOfContinuousStates" fmi2_get_nominals_of_continuous_states(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status = get_nominals_of_continuous_states(instance(c), output(x_nominal, nx));
        }
    };
}

/// The expansion of [`export_cosim!`]'s table: one shim per line (see there).
///
/// A `safe` line becomes a safe `extern "C" fn` calling its body; any other line an
/// `unsafe extern "C" fn` with the C parameters whose single `unsafe` block calls the body
/// with each argument as written in the table, an `ffi::` constructor where one is named.
#[doc(hidden)]
#[macro_export]
macro_rules! __shims {
    ($model:ty;) => {};
    ($model:ty; safe $c_name:literal $name:ident () -> $ret:ident = $body:ident (); $($rest:tt)*) => {
        #[doc = concat!("`", $c_name, "`.")]
        #[allow(unsafe_code)] // `#[unsafe(export_name)]`
        #[unsafe(export_name = $c_name)]
        pub extern "C" fn $name() -> $crate::ffi::$ret {
            $crate::exports::$body()
        }

        $crate::__shims! { $model; $($rest)* }
    };
    ($model:ty; $c_name:literal $name:ident ($($arg:ident : $(* $mutability:ident)? $ty:ident),*) $(-> $ret:ident)? = $body:ident ($($conv:ident $(($($raw:ident),*))?),*); $($rest:tt)*) => {
        #[doc = concat!("`", $c_name, "`: the generic body `fmi2_export::exports::", stringify!($body), "` with the arguments converted by `fmi2_export::ffi`.")]
        ///
        /// # Safety
        /// The arguments FMI 2.0 obliges the master to pass (the safety argument of
        /// `fmi2_export::ffi`): a live instance handle of this FMU, arrays of the stated
        /// count, NUL-terminated strings.
        #[allow(unsafe_code)] // `unsafe extern "C" fn`, `#[unsafe(export_name)]`, the `ffi` calls
        #[unsafe(export_name = $c_name)]
        pub unsafe extern "C" fn $name($($arg: $crate::__shim_ty!($(* $mutability)? $ty)),*) $(-> $crate::ffi::$ret)? {
            // SAFETY: every raw argument is passed on unchanged from the master, which FMI 2.0
            // obliges to pass exactly what the `ffi` constructors require (their `# Safety`
            // sections); they check what can be checked (NULL, alignment, the handle's tag).
            unsafe { $crate::exports::$body::<$model>($($crate::__shim_arg!($conv $(($($raw),*))?)),*) }
        }

        $crate::__shims! { $model; $($rest)* }
    };
}

/// A parameter type of [`export_cosim!`]'s table: `usize` as is, anything else from [`ffi`].
#[doc(hidden)]
#[macro_export]
macro_rules! __shim_ty {
    (usize) => { usize };
    (* $mutability:ident usize) => { *$mutability usize };
    (* $mutability:ident $ty:ident) => { *$mutability $crate::ffi::$ty };
    ($ty:ident) => { $crate::ffi::$ty };
}

/// An argument of a body in [`export_cosim!`]'s table: a plain value as is, `f(raw, …)` the
/// [`ffi`] constructor `f`.
#[doc(hidden)]
#[macro_export]
macro_rules! __shim_arg {
    ($value:ident) => { $value };
    ($constructor:ident ($($raw:ident),*)) => { $crate::ffi::$constructor($($raw),*) };
}
