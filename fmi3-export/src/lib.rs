//! FMI 3.0 Co-Simulation and Model Exchange export layer: the second front end over the
//! version-neutral model layer that `fmi2-export` defines and the FMI 2.0 front end uses.
//!
//! ```text
//!                         ┌─ fmi2* C ABI ── fmi2_export::exports ─┐
//! model (CoSimModel,      │                                       │
//!  ModelExchange, table) ─┤                                       ├─ Sim, State, FMU state,
//!                         │                                       │  value rules, ModelInfo
//!                         └─ fmi3* C ABI ── fmi3_export::exports ─┘
//! ```
//!
//! What the two front ends share (one implementation each): the model traits
//! ([`fmi2_export::CoSimModel`], [`fmi2_export::ModelExchange`], `declare_variables!`), the
//! variable tables of `model_description`, the simulation [`fmi2_export::instance::Sim`] and
//! its lifecycle [`fmi2_export::state::State`], the FMU-state format
//! ([`fmi2_export::fmu_state`]), the value rules of Set (finite, `min`/`max`, the model's own
//! check, settable in the state), the time tolerance, and the raw-array constructors of
//! [`fmi2_export::ffi`]. What each front end has of its own: the C types and signatures, the
//! call-sequence table ([`state`]), the logger callback, the instantiation functions, and the
//! messages, which name the version's functions. `docs/design/fmi3.md` lists the differences.
//!
//! An FMU's FMI 3.0 cdylib crate calls [`export_fmi3_model_exchange_and_cosim!`] (75
//! functions) or [`export_fmi3_cosim!`] (65) once with the model type of its library crate.
//!
//! `unsafe` code is denied here except in [`ffi`] and in the shims the macros emit (each an
//! `unsafe extern "C" fn` whose body converts the raw arguments with the `ffi` constructors).
#![deny(unsafe_code)]

pub mod exports;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod state;

/// The value reference of the independent variable `time` that FMI 3.0 requires every model
/// description to declare (`causality="independent"`; the FMI 2.0 tables have no such row).
/// `fmi3GetFloat64` on it returns the instance's time; no Set accepts it. The XML writer's
/// `model_description::fmi3::TIME_VALUE_REFERENCE` (behind that crate's `fmi3` feature, which
/// the binaries do not enable) is the same number: `tests/abi.rs` checks it.
pub const TIME_VALUE_REFERENCE: u32 = 1000;
const _: () = assert!(TIME_VALUE_REFERENCE as usize >= model_description::VR_LIMIT);

pub use fmi2_export;
pub use model_description;

/// Emits the 65 FMI 3.0 functions of a Co-Simulation FMU (every function of `fmi3Functions.h`
/// but the 10 of Model Exchange: importers resolve `fmi3ActivateModelPartition` too) for the
/// model type `$model`, whose table must not say `model_exchange`.
///
/// The shims live in a module `fmi3` of the calling crate, re-exported at its root, each a
/// snake_case Rust function exported under its C name (`fmi3_do_step` as `fmi3DoStep`), so
/// the crate's own tests can call them.
#[macro_export]
macro_rules! export_fmi3_cosim {
    ($model:ty) => {
        const _: () = assert!(
            !<$model as $crate::fmi2_export::CoSimModel>::INFO.model_exchange,
            "the table says model_exchange: use fmi3_export::export_fmi3_model_exchange_and_cosim!"
        );
        #[doc(hidden)]
        pub type __Fmi3Model = $model;
        /// The FMI 3.0 C functions of this FMU (re-exported at the crate root).
        pub mod fmi3 {
            $crate::__fmi3_common!();
            $crate::__fmi3_cs_only!();
        }
        pub use fmi3::*;
    };
}

/// Emits all 75 FMI 3.0 functions for an FMU with Model Exchange and Co-Simulation (61
/// common, 10 of Model Exchange, 3 of Co-Simulation, `fmi3ActivateModelPartition`) for `$model`, which implements
/// `ModelExchange` and whose table says `model_exchange: true`.
#[macro_export]
macro_rules! export_fmi3_model_exchange_and_cosim {
    ($model:ty) => {
        const _: () = assert!(
            <$model as $crate::fmi2_export::CoSimModel>::INFO.model_exchange,
            "the table does not say model_exchange: true"
        );
        #[doc(hidden)]
        pub type __Fmi3Model = $model;
        /// The FMI 3.0 C functions of this FMU (re-exported at the crate root).
        pub mod fmi3 {
            $crate::__fmi3_common!();
            $crate::__fmi3_model_exchange!();
        }
        pub use fmi3::*;
    };
}

/// One shim: `"CName" fn rust_name(args) -> ret { body }`, the body inside one `unsafe`
/// block (the `ffi` constructors), exported under the C name.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_shim {
    ($($c_name:literal fn $name:ident ($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block)*) => {
        $(
            #[doc = concat!("`", $c_name, "`: the generic body of `fmi3_export::exports` with the arguments converted by `fmi3_export::ffi`.")]
            ///
            /// # Safety
            /// What FMI 3.0 obliges the importer to pass: a live instance of this FMU, arrays
            /// of the stated counts, NUL-terminated strings (the safety argument of
            /// `fmi3_export::ffi`).
            #[allow(unsafe_code, clippy::too_many_arguments, unused_unsafe)]
            #[unsafe(export_name = $c_name)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                // SAFETY: every raw argument is passed on unchanged from the importer, which
                // FMI 3.0 obliges to pass what the `ffi` constructors require; they check
                // what can be checked (NULL, alignment, the handle's tag).
                unsafe { $body }
            }
        )*
    };
}

/// The 61 common functions except `fmi3EnterEventMode` and `fmi3UpdateDiscreteStates`
/// (which differ between a CS-only and an ME+CS FMU), the 3 of Co-Simulation and
/// `fmi3ActivateModelPartition`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_common {
    () => {
        use super::__Fmi3Model as M;
        use $crate::exports as exp;
        use $crate::exports::Ty;
        use $crate::ffi::*;
        use $crate::state::Func;
        use std::ffi::c_char;

        /// `fmi3GetVersion`: `"3.0"`.
        #[allow(unsafe_code)]
        #[unsafe(export_name = "fmi3GetVersion")]
        pub extern "C" fn fmi3_get_version() -> *const c_char {
            exp::get_version()
        }

        $crate::__fmi3_shim! {
            "fmi3SetDebugLogging" fn fmi3_set_debug_logging(c: fmi3Instance, logging_on: fmi3Boolean, n_categories: usize, categories: *const fmi3String) -> fmi3Status {
                exp::set_debug_logging::<M>(instance(c), logging_on, c_strs(categories, n_categories))
            }
            "fmi3InstantiateModelExchange" fn fmi3_instantiate_model_exchange(instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback) -> fmi3Instance {
                exp::instantiate_model_exchange::<M>(c_str(instance_name), c_str(token), c_str(resource_path), visible, logging_on, logger(environment, log_message))
            }
            "fmi3InstantiateCoSimulation" fn fmi3_instantiate_co_simulation(instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, required_intermediate_variables: *const fmi3ValueReference, n_required_intermediate_variables: usize, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback, intermediate_update: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                exp::instantiate_co_simulation::<M>(c_str(instance_name), c_str(token), c_str(resource_path), visible, logging_on, event_mode_used, early_return_allowed, input(required_intermediate_variables, n_required_intermediate_variables), logger(environment, log_message), intermediate_update)
            }
            "fmi3InstantiateScheduledExecution" fn fmi3_instantiate_scheduled_execution(instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback, clock_update: fmi3ClockUpdateCallback, lock_preemption: fmi3LockPreemptionCallback, unlock_preemption: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                exp::instantiate_scheduled_execution::<M>(c_str(instance_name), c_str(token), c_str(resource_path), visible, logging_on, logger(environment, log_message), clock_update, lock_preemption, unlock_preemption)
            }
            "fmi3FreeInstance" fn fmi3_free_instance(c: fmi3Instance) {
                exp::free_instance::<M>(take_instance(c))
            }
            "fmi3EnterInitializationMode" fn fmi3_enter_initialization_mode(c: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64, start_time: fmi3Float64, stop_time_defined: fmi3Boolean, stop_time: fmi3Float64) -> fmi3Status {
                exp::enter_initialization_mode::<M>(instance(c), tolerance_defined, tolerance, start_time, stop_time_defined, stop_time)
            }
            "fmi3ExitInitializationMode" fn fmi3_exit_initialization_mode(c: fmi3Instance) -> fmi3Status {
                exp::exit_initialization_mode::<M>(instance(c))
            }
            "fmi3Terminate" fn fmi3_terminate(c: fmi3Instance) -> fmi3Status {
                exp::terminate::<M>(instance(c))
            }
            "fmi3Reset" fn fmi3_reset(c: fmi3Instance) -> fmi3Status {
                exp::reset::<M>(instance(c))
            }
            "fmi3GetFloat32" fn fmi3_get_float32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3Float32, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetFloat32, Ty::Float32, input(vr, nvr), n_values)
            }
            "fmi3GetFloat64" fn fmi3_get_float64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, n_values: usize) -> fmi3Status {
                exp::get_float64::<M>(instance(c), input(vr, nvr), output(values, n_values))
            }
            "fmi3GetInt8" fn fmi3_get_int8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3Int8, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetInt8, Ty::Int8, input(vr, nvr), n_values)
            }
            "fmi3GetUInt8" fn fmi3_get_uint8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3UInt8, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetUInt8, Ty::UInt8, input(vr, nvr), n_values)
            }
            "fmi3GetInt16" fn fmi3_get_int16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3Int16, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetInt16, Ty::Int16, input(vr, nvr), n_values)
            }
            "fmi3GetUInt16" fn fmi3_get_uint16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3UInt16, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetUInt16, Ty::UInt16, input(vr, nvr), n_values)
            }
            "fmi3GetInt32" fn fmi3_get_int32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, n_values: usize) -> fmi3Status {
                exp::get_int32::<M>(instance(c), input(vr, nvr), output(values, n_values))
            }
            "fmi3GetUInt32" fn fmi3_get_uint32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3UInt32, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetUInt32, Ty::UInt32, input(vr, nvr), n_values)
            }
            "fmi3GetInt64" fn fmi3_get_int64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int64, n_values: usize) -> fmi3Status {
                exp::get_int64::<M>(instance(c), input(vr, nvr), output(values, n_values))
            }
            "fmi3GetUInt64" fn fmi3_get_uint64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3UInt64, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetUInt64, Ty::UInt64, input(vr, nvr), n_values)
            }
            "fmi3GetBoolean" fn fmi3_get_boolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, n_values: usize) -> fmi3Status {
                exp::get_boolean::<M>(instance(c), input(vr, nvr), output(values, n_values))
            }
            "fmi3GetString" fn fmi3_get_string(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3String, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetString, Ty::String, input(vr, nvr), n_values)
            }
            "fmi3GetBinary" fn fmi3_get_binary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _value_sizes: *mut usize, _values: *mut fmi3Binary, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetBinary, Ty::Binary, input(vr, nvr), n_values)
            }
            "fmi3GetClock" fn fmi3_get_clock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut fmi3Clock) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::GetClock, Ty::Clock, input(vr, nvr), nvr)
            }
            "fmi3SetFloat32" fn fmi3_set_float32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3Float32, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetFloat32, Ty::Float32, input(vr, nvr), n_values)
            }
            "fmi3SetFloat64" fn fmi3_set_float64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64, n_values: usize) -> fmi3Status {
                exp::set_float64::<M>(instance(c), input(vr, nvr), input(values, n_values))
            }
            "fmi3SetInt8" fn fmi3_set_int8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3Int8, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetInt8, Ty::Int8, input(vr, nvr), n_values)
            }
            "fmi3SetUInt8" fn fmi3_set_uint8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3UInt8, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetUInt8, Ty::UInt8, input(vr, nvr), n_values)
            }
            "fmi3SetInt16" fn fmi3_set_int16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3Int16, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetInt16, Ty::Int16, input(vr, nvr), n_values)
            }
            "fmi3SetUInt16" fn fmi3_set_uint16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3UInt16, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetUInt16, Ty::UInt16, input(vr, nvr), n_values)
            }
            "fmi3SetInt32" fn fmi3_set_int32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, n_values: usize) -> fmi3Status {
                exp::set_int32::<M>(instance(c), input(vr, nvr), input(values, n_values))
            }
            "fmi3SetUInt32" fn fmi3_set_uint32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3UInt32, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetUInt32, Ty::UInt32, input(vr, nvr), n_values)
            }
            "fmi3SetInt64" fn fmi3_set_int64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int64, n_values: usize) -> fmi3Status {
                exp::set_int64::<M>(instance(c), input(vr, nvr), input(values, n_values))
            }
            "fmi3SetUInt64" fn fmi3_set_uint64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3UInt64, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetUInt64, Ty::UInt64, input(vr, nvr), n_values)
            }
            "fmi3SetBoolean" fn fmi3_set_boolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean, n_values: usize) -> fmi3Status {
                exp::set_boolean::<M>(instance(c), input(vr, nvr), booleans_in(values, n_values))
            }
            "fmi3SetString" fn fmi3_set_string(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3String, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetString, Ty::String, input(vr, nvr), n_values)
            }
            "fmi3SetBinary" fn fmi3_set_binary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _value_sizes: *const usize, _values: *const fmi3Binary, n_values: usize) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetBinary, Ty::Binary, input(vr, nvr), n_values)
            }
            "fmi3SetClock" fn fmi3_set_clock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const fmi3Clock) -> fmi3Status {
                exp::get_none::<M>(instance(c), Func::SetClock, Ty::Clock, input(vr, nvr), nvr)
            }
            "fmi3GetNumberOfVariableDependencies" fn fmi3_get_number_of_variable_dependencies(c: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::GetNumberOfVariableDependencies, "the dependencies are in <ModelStructure> (providesPerElementDependencies=\"false\")")
            }
            "fmi3GetVariableDependencies" fn fmi3_get_variable_dependencies(c: fmi3Instance, _dependent: fmi3ValueReference, _element_indices_of_dependent: *mut usize, _independents: *mut fmi3ValueReference, _element_indices_of_independents: *mut usize, _kinds: *mut fmi3DependencyKind, _n: usize) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::GetVariableDependencies, "the dependencies are in <ModelStructure> (providesPerElementDependencies=\"false\")")
            }
            "fmi3GetFMUState" fn fmi3_get_fmu_state(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
                exp::get_fmu_state::<M>(instance(c), out(state))
            }
            "fmi3SetFMUState" fn fmi3_set_fmu_state(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
                exp::set_fmu_state::<M>(instance(c), state)
            }
            "fmi3FreeFMUState" fn fmi3_free_fmu_state(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
                exp::free_fmu_state::<M>(instance(c), out(state))
            }
            "fmi3SerializedFMUStateSize" fn fmi3_serialized_fmu_state_size(c: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status {
                exp::serialized_fmu_state_size::<M>(instance(c), state, out(size))
            }
            "fmi3SerializeFMUState" fn fmi3_serialize_fmu_state(c: fmi3Instance, state: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status {
                exp::serialize_fmu_state::<M>(instance(c), state, output(bytes, size))
            }
            "fmi3DeserializeFMUState" fn fmi3_deserialize_fmu_state(c: fmi3Instance, bytes: *const fmi3Byte, size: usize, state: *mut fmi3FMUState) -> fmi3Status {
                exp::deserialize_fmu_state::<M>(instance(c), input(bytes, size), out(state))
            }
            "fmi3GetDirectionalDerivative" fn fmi3_get_directional_derivative(c: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize, _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64, _n_seed: usize, _sensitivity: *mut fmi3Float64, _n_sensitivity: usize) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::GetDirectionalDerivative, "providesDirectionalDerivatives=\"false\"")
            }
            "fmi3GetAdjointDerivative" fn fmi3_get_adjoint_derivative(c: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize, _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64, _n_seed: usize, _sensitivity: *mut fmi3Float64, _n_sensitivity: usize) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::GetAdjointDerivative, "providesAdjointDerivatives=\"false\"")
            }
            "fmi3EnterConfigurationMode" fn fmi3_enter_configuration_mode(c: fmi3Instance) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::EnterConfigurationMode, "the FMU has no structural parameters")
            }
            "fmi3ExitConfigurationMode" fn fmi3_exit_configuration_mode(c: fmi3Instance) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::ExitConfigurationMode, "the FMU has no structural parameters (it is never in Configuration Mode)")
            }
            "fmi3GetIntervalDecimal" fn fmi3_get_interval_decimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::GetIntervalDecimal, input(vr, nvr))
            }
            "fmi3GetIntervalFraction" fn fmi3_get_interval_fraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64, _qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::GetIntervalFraction, input(vr, nvr))
            }
            "fmi3GetShiftDecimal" fn fmi3_get_shift_decimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _shifts: *mut fmi3Float64) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::GetShiftDecimal, input(vr, nvr))
            }
            "fmi3GetShiftFraction" fn fmi3_get_shift_fraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::GetShiftFraction, input(vr, nvr))
            }
            "fmi3SetIntervalDecimal" fn fmi3_set_interval_decimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _intervals: *const fmi3Float64) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::SetIntervalDecimal, input(vr, nvr))
            }
            "fmi3SetIntervalFraction" fn fmi3_set_interval_fraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::SetIntervalFraction, input(vr, nvr))
            }
            "fmi3SetShiftDecimal" fn fmi3_set_shift_decimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _shifts: *const fmi3Float64) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::SetShiftDecimal, input(vr, nvr))
            }
            "fmi3SetShiftFraction" fn fmi3_set_shift_fraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status {
                exp::clock_function::<M>(instance(c), Func::SetShiftFraction, input(vr, nvr))
            }
            "fmi3EvaluateDiscreteStates" fn fmi3_evaluate_discrete_states(c: fmi3Instance) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::EvaluateDiscreteStates, "the FMU has no clocks (fmi3EvaluateDiscreteStates serves clocked partitions)")
            }
            "fmi3EnterStepMode" fn fmi3_enter_step_mode(c: fmi3Instance) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::EnterStepMode, "Co-Simulation without Event Mode (hasEventMode=\"false\") is in Step Mode after fmi3ExitInitializationMode")
            }
            "fmi3GetOutputDerivatives" fn fmi3_get_output_derivatives(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _orders: *const fmi3Int32, _values: *mut fmi3Float64, _n_values: usize) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::GetOutputDerivatives, "maxOutputDerivativeOrder=\"0\"")
            }
            "fmi3ActivateModelPartition" fn fmi3_activate_model_partition(c: fmi3Instance, _clock_reference: fmi3ValueReference, _activation_time: fmi3Float64) -> fmi3Status {
                exp::unsupported::<M>(instance(c), Func::ActivateModelPartition, "Scheduled Execution (no <ScheduledExecution> in the model description; every instance is Model Exchange or Co-Simulation)")
            }
            "fmi3DoStep" fn fmi3_do_step(c: fmi3Instance, current_communication_point: fmi3Float64, communication_step_size: fmi3Float64, no_set_fmu_state_prior_to_current_point: fmi3Boolean, event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64) -> fmi3Status {
                exp::do_step::<M>(instance(c), current_communication_point, communication_step_size, no_set_fmu_state_prior_to_current_point, out(event_handling_needed), out(terminate_simulation), out(early_return), out(last_successful_time))
            }
        }
    };
}

/// `fmi3EnterEventMode` and `fmi3UpdateDiscreteStates` of a Co-Simulation-only FMU.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_cs_only {
    () => {
        $crate::__fmi3_shim! {
            "fmi3EnterEventMode" fn fmi3_enter_event_mode(c: fmi3Instance) -> fmi3Status {
                exp::enter_event_mode_cs::<M>(instance(c))
            }
            "fmi3UpdateDiscreteStates" fn fmi3_update_discrete_states(c: fmi3Instance, _discrete_states_need_update: *mut fmi3Boolean, _terminate_simulation: *mut fmi3Boolean, _nominals_changed: *mut fmi3Boolean, _values_changed: *mut fmi3Boolean, _next_event_time_defined: *mut fmi3Boolean, _next_event_time: *mut fmi3Float64) -> fmi3Status {
                exp::update_discrete_states_cs::<M>(instance(c))
            }
        }
    };
}

/// `fmi3EnterEventMode`, `fmi3UpdateDiscreteStates` and the 10 Model Exchange functions.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_model_exchange {
    () => {
        $crate::__fmi3_shim! {
            "fmi3EnterEventMode" fn fmi3_enter_event_mode(c: fmi3Instance) -> fmi3Status {
                exp::enter_event_mode::<M>(instance(c))
            }
            "fmi3UpdateDiscreteStates" fn fmi3_update_discrete_states(c: fmi3Instance, discrete_states_need_update: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean, next_event_time_defined: *mut fmi3Boolean, next_event_time: *mut fmi3Float64) -> fmi3Status {
                exp::update_discrete_states::<M>(instance(c), out(discrete_states_need_update), out(terminate_simulation), out(nominals_changed), out(values_changed), out(next_event_time_defined), out(next_event_time))
            }
            "fmi3EnterContinuousTimeMode" fn fmi3_enter_continuous_time_mode(c: fmi3Instance) -> fmi3Status {
                exp::enter_continuous_time_mode::<M>(instance(c))
            }
            "fmi3CompletedIntegratorStep" fn fmi3_completed_integrator_step(c: fmi3Instance, no_set_fmu_state_prior_to_current_point: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean) -> fmi3Status {
                exp::completed_integrator_step::<M>(instance(c), no_set_fmu_state_prior_to_current_point, out(enter_event_mode), out(terminate_simulation))
            }
            "fmi3SetTime" fn fmi3_set_time(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
                exp::set_time::<M>(instance(c), time)
            }
            "fmi3SetContinuousStates" fn fmi3_set_continuous_states(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status {
                exp::set_continuous_states::<M>(instance(c), input(x, nx))
            }
            "fmi3GetContinuousStateDerivatives" fn fmi3_get_continuous_state_derivatives(c: fmi3Instance, derivatives: *mut fmi3Float64, nx: usize) -> fmi3Status {
                exp::get_continuous_state_derivatives::<M>(instance(c), output(derivatives, nx))
            }
            "fmi3GetEventIndicators" fn fmi3_get_event_indicators(c: fmi3Instance, event_indicators: *mut fmi3Float64, ni: usize) -> fmi3Status {
                exp::get_event_indicators::<M>(instance(c), output(event_indicators, ni))
            }
            "fmi3GetContinuousStates" fn fmi3_get_continuous_states(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                exp::get_continuous_states::<M>(instance(c), output(x, nx))
            }
            "fmi3GetNominalsOfContinuousStates" fn fmi3_get_nominals_of_continuous_states(c: fmi3Instance, nominals: *mut fmi3Float64, nx: usize) -> fmi3Status {
                exp::get_nominals_of_continuous_states::<M>(instance(c), output(nominals, nx))
            }
            "fmi3GetNumberOfEventIndicators" fn fmi3_get_number_of_event_indicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                exp::get_number_of_event_indicators::<M>(instance(c), out(n))
            }
            "fmi3GetNumberOfContinuousStates" fn fmi3_get_number_of_continuous_states(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                exp::get_number_of_continuous_states::<M>(instance(c), out(n))
            }
        }
    };
}
