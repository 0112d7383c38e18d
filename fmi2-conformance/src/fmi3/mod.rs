//! FMI 3.0 call-sequence fuzzing of an FMU's exported `fmi3*` C functions, on the same
//! generator machinery as FMI 2.0 ([`crate::input`]'s byte reader, value pools and symbolic
//! arguments) with its own calls ([`input::Call`]), an independent [`oracle`] re-encoded from
//! the FMI 3.0.2 state machines, and a driver ([`run`]) that checks every answer.
//!
//! - [`decode`]: any byte string → at most [`input::MAX_CALLS`] calls: every `fmi3*`
//!   function but `fmi3GetVersion`'s trivial use, with hostile arguments (NULL instance and
//!   arrays, `nValueReferences` 0 or `usize::MAX`, `nValues` ≠ `nValueReferences`, unknown
//!   value references and the independent variable `time` (vr 1000) in Set, NaN/∞/huge
//!   values and values just outside `[min, max]`, bad communication points, step sizes and
//!   stop times, foreign, freed, dummy and instance-handle FMU states, truncated, flipped,
//!   extended and random serialized states, a wrong or NULL `instantiationToken`,
//!   `eventModeUsed`, a NULL logger, `fmi3InstantiateScheduledExecution`, every unsupported
//!   function (clocks, configuration mode, intervals, shifts, …)).
//! - [`run`] executes them through an [`Fmi3Api`] (and [`Fmi3MeApi`]) table filled by
//!   [`fmi3_api!`](crate::fmi3_api) from an FMU crate's in-process shims; the checks are
//!   listed in `driver`'s documentation.
//! - [`fmi3_call_sequence_tests!`](crate::fmi3_call_sequence_tests): the per-FMU tests
//!   (`<fmu>/fmi3/tests/call_sequences.rs`); the FMU's libFuzzer target runs an input that
//!   starts with [`FUZZ_TAG`] as an FMI 3.0 sequence (`fmi2_conformance::fuzz_calls!(…, fmi3 =
//!   <crate>)`, [`fuzz_one`]); [`zero_alloc`]: `fmi3DoStep` and the Get/Set of a step touch no
//!   heap.
//!
//! All the `unsafe` code of this module is in its private `raw` module (every FMU call and
//! the logger callback), with its safety argument at its top.

#![allow(missing_docs)]

use std::ffi::c_char;

use self::types::{
    fmi3Binary, fmi3Boolean, fmi3Byte, fmi3Clock, fmi3ClockUpdateCallback, fmi3DependencyKind,
    fmi3FMUState, fmi3Float32, fmi3Float64, fmi3Instance, fmi3InstanceEnvironment, fmi3Int8,
    fmi3Int16, fmi3Int32, fmi3Int64, fmi3IntermediateUpdateCallback, fmi3IntervalQualifier,
    fmi3LockPreemptionCallback, fmi3LogMessageCallback, fmi3Status, fmi3String, fmi3UInt8,
    fmi3UInt16, fmi3UInt32, fmi3UInt64, fmi3UnlockPreemptionCallback, fmi3ValueReference,
};

mod driver;
pub mod input;
pub mod oracle;
mod raw;
pub mod types;
pub mod zero_alloc;

pub use driver::{Answer, Failure, Options, answer_of, run, run_bytes, run_traced};
pub use input::{Call, decode};

/// The value reference of the independent variable `time` that the FMI 3.0 model
/// descriptions declare (`causality="independent"`, the contract of issue 29; the FMI 2.0
/// tables have no such row).
pub const TIME_VR: u32 = 1000;

/// The 64 functions of an FMI 3.0 Co-Simulation FMU (the 61 common ones of FMI 3.0.2 §2 and
/// the 3 of Co-Simulation, §4) as typed function pointers with the signatures of
/// `fmi3FunctionTypes.h` ([`types`], re-encoded from the header), filled from an FMU crate's
/// in-process shims by [`fmi3_api!`](crate::fmi3_api): a signature mismatch is a compile error.
#[derive(Clone, Copy)]
pub struct Fmi3Api {
    #[doc = "`fmi3GetVersion`."]
    pub get_version: extern "C" fn() -> *const c_char,
    #[doc = "`fmi3SetDebugLogging`."]
    pub set_debug_logging:
        unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status,
    #[doc = "`fmi3InstantiateModelExchange`."]
    pub instantiate_model_exchange: unsafe extern "C" fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3InstanceEnvironment,
        fmi3LogMessageCallback,
    ) -> fmi3Instance,
    #[doc = "`fmi3InstantiateCoSimulation`."]
    pub instantiate_co_simulation: unsafe extern "C" fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *const fmi3ValueReference,
        usize,
        fmi3InstanceEnvironment,
        fmi3LogMessageCallback,
        fmi3IntermediateUpdateCallback,
    ) -> fmi3Instance,
    #[doc = "`fmi3InstantiateScheduledExecution`."]
    pub instantiate_scheduled_execution: unsafe extern "C" fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3InstanceEnvironment,
        fmi3LogMessageCallback,
        fmi3ClockUpdateCallback,
        fmi3LockPreemptionCallback,
        fmi3UnlockPreemptionCallback,
    ) -> fmi3Instance,
    #[doc = "`fmi3FreeInstance`."]
    pub free_instance: unsafe extern "C" fn(fmi3Instance),
    #[doc = "`fmi3EnterInitializationMode`."]
    pub enter_initialization_mode: unsafe extern "C" fn(
        fmi3Instance,
        fmi3Boolean,
        fmi3Float64,
        fmi3Float64,
        fmi3Boolean,
        fmi3Float64,
    ) -> fmi3Status,
    #[doc = "`fmi3ExitInitializationMode`."]
    pub exit_initialization_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3Terminate`."]
    pub terminate: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3Reset`."]
    pub reset: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3GetFloat32`."]
    pub get_float32: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Float32,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetFloat64`."]
    pub get_float64: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Float64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetInt8`."]
    pub get_int8: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Int8,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetUInt8`."]
    pub get_uint8: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt8,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetInt16`."]
    pub get_int16: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Int16,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetUInt16`."]
    pub get_uint16: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt16,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetInt32`."]
    pub get_int32: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Int32,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetUInt32`."]
    pub get_uint32: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt32,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetInt64`."]
    pub get_int64: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Int64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetUInt64`."]
    pub get_uint64: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetBoolean`."]
    pub get_boolean: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Boolean,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetString`."]
    pub get_string: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3String,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetBinary`."]
    pub get_binary: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut usize,
        *mut fmi3Binary,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetClock`."]
    pub get_clock: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Clock,
    ) -> fmi3Status,
    #[doc = "`fmi3SetFloat32`."]
    pub set_float32: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float32,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetFloat64`."]
    pub set_float64: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetInt8`."]
    pub set_int8: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Int8,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetUInt8`."]
    pub set_uint8: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt8,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetInt16`."]
    pub set_int16: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Int16,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetUInt16`."]
    pub set_uint16: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt16,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetInt32`."]
    pub set_int32: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Int32,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetUInt32`."]
    pub set_uint32: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt32,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetInt64`."]
    pub set_int64: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Int64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetUInt64`."]
    pub set_uint64: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetBoolean`."]
    pub set_boolean: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Boolean,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetString`."]
    pub set_string: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3String,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetBinary`."]
    pub set_binary: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const usize,
        *const fmi3Binary,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3SetClock`."]
    pub set_clock: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Clock,
    ) -> fmi3Status,
    #[doc = "`fmi3GetNumberOfVariableDependencies`."]
    pub get_number_of_variable_dependencies:
        unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status,
    #[doc = "`fmi3GetVariableDependencies`."]
    pub get_variable_dependencies: unsafe extern "C" fn(
        fmi3Instance,
        fmi3ValueReference,
        *mut usize,
        *mut fmi3ValueReference,
        *mut usize,
        *mut fmi3DependencyKind,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetFMUState`."]
    pub get_fmu_state: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    #[doc = "`fmi3SetFMUState`."]
    pub set_fmu_state: unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status,
    #[doc = "`fmi3FreeFMUState`."]
    pub free_fmu_state: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    #[doc = "`fmi3SerializedFMUStateSize`."]
    pub serialized_fmu_state_size:
        unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status,
    #[doc = "`fmi3SerializeFMUState`."]
    pub serialize_fmu_state:
        unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status,
    #[doc = "`fmi3DeserializeFMUState`."]
    pub deserialize_fmu_state:
        unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status,
    #[doc = "`fmi3GetDirectionalDerivative`."]
    pub get_directional_derivative: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
        usize,
        *mut fmi3Float64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3GetAdjointDerivative`."]
    pub get_adjoint_derivative: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
        usize,
        *mut fmi3Float64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3EnterConfigurationMode`."]
    pub enter_configuration_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3ExitConfigurationMode`."]
    pub exit_configuration_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3GetIntervalDecimal`."]
    pub get_interval_decimal: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Float64,
        *mut fmi3IntervalQualifier,
    ) -> fmi3Status,
    #[doc = "`fmi3GetIntervalFraction`."]
    pub get_interval_fraction: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt64,
        *mut fmi3UInt64,
        *mut fmi3IntervalQualifier,
    ) -> fmi3Status,
    #[doc = "`fmi3GetShiftDecimal`."]
    pub get_shift_decimal: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Float64,
    ) -> fmi3Status,
    #[doc = "`fmi3GetShiftFraction`."]
    pub get_shift_fraction: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3UInt64,
        *mut fmi3UInt64,
    ) -> fmi3Status,
    #[doc = "`fmi3SetIntervalDecimal`."]
    pub set_interval_decimal: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
    ) -> fmi3Status,
    #[doc = "`fmi3SetIntervalFraction`."]
    pub set_interval_fraction: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt64,
        *const fmi3UInt64,
    ) -> fmi3Status,
    #[doc = "`fmi3SetShiftDecimal`."]
    pub set_shift_decimal: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Float64,
    ) -> fmi3Status,
    #[doc = "`fmi3SetShiftFraction`."]
    pub set_shift_fraction: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3UInt64,
        *const fmi3UInt64,
    ) -> fmi3Status,
    #[doc = "`fmi3EvaluateDiscreteStates`."]
    pub evaluate_discrete_states: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3EnterStepMode`."]
    pub enter_step_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3GetOutputDerivatives`."]
    pub get_output_derivatives: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *const fmi3Int32,
        *mut fmi3Float64,
        usize,
    ) -> fmi3Status,
    #[doc = "`fmi3DoStep`."]
    pub do_step: unsafe extern "C" fn(
        fmi3Instance,
        fmi3Float64,
        fmi3Float64,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ) -> fmi3Status,
    #[doc = "`fmi3EnterEventMode`."]
    pub enter_event_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3UpdateDiscreteStates`."]
    pub update_discrete_states: unsafe extern "C" fn(
        fmi3Instance,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ) -> fmi3Status,
}

impl std::fmt::Debug for Fmi3Api {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Fmi3Api { .. }")
    }
}

/// The 10 Model Exchange functions of FMI 3.0.2 §3 ([`fmi3_me_api!`](crate::fmi3_me_api)).
#[derive(Clone, Copy)]
pub struct Fmi3MeApi {
    #[doc = "`fmi3EnterContinuousTimeMode`."]
    pub enter_continuous_time_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    #[doc = "`fmi3CompletedIntegratorStep`."]
    pub completed_integrator_step: unsafe extern "C" fn(
        fmi3Instance,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
    ) -> fmi3Status,
    #[doc = "`fmi3SetTime`."]
    pub set_time: unsafe extern "C" fn(fmi3Instance, fmi3Float64) -> fmi3Status,
    #[doc = "`fmi3SetContinuousStates`."]
    pub set_continuous_states:
        unsafe extern "C" fn(fmi3Instance, *const fmi3Float64, usize) -> fmi3Status,
    #[doc = "`fmi3GetContinuousStateDerivatives`."]
    pub get_continuous_state_derivatives:
        unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status,
    #[doc = "`fmi3GetEventIndicators`."]
    pub get_event_indicators:
        unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status,
    #[doc = "`fmi3GetContinuousStates`."]
    pub get_continuous_states:
        unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status,
    #[doc = "`fmi3GetNominalsOfContinuousStates`."]
    pub get_nominals_of_continuous_states:
        unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status,
    #[doc = "`fmi3GetNumberOfEventIndicators`."]
    pub get_number_of_event_indicators:
        unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status,
    #[doc = "`fmi3GetNumberOfContinuousStates`."]
    pub get_number_of_continuous_states:
        unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status,
}

impl std::fmt::Debug for Fmi3MeApi {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Fmi3MeApi { .. }")
    }
}

/// The [`fmi3::Fmi3Api`](crate::fmi3::Fmi3Api) of an FMI 3.0 cdylib crate whose root holds the
/// shims of `fmi3_export::export_fmi3_*!`: `fmi2_conformance::fmi3_api!(plant_fmu_fmi3)`.
#[macro_export]
macro_rules! fmi3_api {
    ($($krate:ident)::+) => {
        $crate::fmi3::Fmi3Api {
            get_version: $($krate)::+::fmi3_get_version,
            set_debug_logging: $($krate)::+::fmi3_set_debug_logging,
            instantiate_model_exchange: $($krate)::+::fmi3_instantiate_model_exchange,
            instantiate_co_simulation: $($krate)::+::fmi3_instantiate_co_simulation,
            instantiate_scheduled_execution: $($krate)::+::fmi3_instantiate_scheduled_execution,
            free_instance: $($krate)::+::fmi3_free_instance,
            enter_initialization_mode: $($krate)::+::fmi3_enter_initialization_mode,
            exit_initialization_mode: $($krate)::+::fmi3_exit_initialization_mode,
            terminate: $($krate)::+::fmi3_terminate,
            reset: $($krate)::+::fmi3_reset,
            get_float32: $($krate)::+::fmi3_get_float32,
            get_float64: $($krate)::+::fmi3_get_float64,
            get_int8: $($krate)::+::fmi3_get_int8,
            get_uint8: $($krate)::+::fmi3_get_uint8,
            get_int16: $($krate)::+::fmi3_get_int16,
            get_uint16: $($krate)::+::fmi3_get_uint16,
            get_int32: $($krate)::+::fmi3_get_int32,
            get_uint32: $($krate)::+::fmi3_get_uint32,
            get_int64: $($krate)::+::fmi3_get_int64,
            get_uint64: $($krate)::+::fmi3_get_uint64,
            get_boolean: $($krate)::+::fmi3_get_boolean,
            get_string: $($krate)::+::fmi3_get_string,
            get_binary: $($krate)::+::fmi3_get_binary,
            get_clock: $($krate)::+::fmi3_get_clock,
            set_float32: $($krate)::+::fmi3_set_float32,
            set_float64: $($krate)::+::fmi3_set_float64,
            set_int8: $($krate)::+::fmi3_set_int8,
            set_uint8: $($krate)::+::fmi3_set_uint8,
            set_int16: $($krate)::+::fmi3_set_int16,
            set_uint16: $($krate)::+::fmi3_set_uint16,
            set_int32: $($krate)::+::fmi3_set_int32,
            set_uint32: $($krate)::+::fmi3_set_uint32,
            set_int64: $($krate)::+::fmi3_set_int64,
            set_uint64: $($krate)::+::fmi3_set_uint64,
            set_boolean: $($krate)::+::fmi3_set_boolean,
            set_string: $($krate)::+::fmi3_set_string,
            set_binary: $($krate)::+::fmi3_set_binary,
            set_clock: $($krate)::+::fmi3_set_clock,
            get_number_of_variable_dependencies: $($krate)::+::fmi3_get_number_of_variable_dependencies,
            get_variable_dependencies: $($krate)::+::fmi3_get_variable_dependencies,
            get_fmu_state: $($krate)::+::fmi3_get_fmu_state,
            set_fmu_state: $($krate)::+::fmi3_set_fmu_state,
            free_fmu_state: $($krate)::+::fmi3_free_fmu_state,
            serialized_fmu_state_size: $($krate)::+::fmi3_serialized_fmu_state_size,
            serialize_fmu_state: $($krate)::+::fmi3_serialize_fmu_state,
            deserialize_fmu_state: $($krate)::+::fmi3_deserialize_fmu_state,
            get_directional_derivative: $($krate)::+::fmi3_get_directional_derivative,
            get_adjoint_derivative: $($krate)::+::fmi3_get_adjoint_derivative,
            enter_configuration_mode: $($krate)::+::fmi3_enter_configuration_mode,
            exit_configuration_mode: $($krate)::+::fmi3_exit_configuration_mode,
            get_interval_decimal: $($krate)::+::fmi3_get_interval_decimal,
            get_interval_fraction: $($krate)::+::fmi3_get_interval_fraction,
            get_shift_decimal: $($krate)::+::fmi3_get_shift_decimal,
            get_shift_fraction: $($krate)::+::fmi3_get_shift_fraction,
            set_interval_decimal: $($krate)::+::fmi3_set_interval_decimal,
            set_interval_fraction: $($krate)::+::fmi3_set_interval_fraction,
            set_shift_decimal: $($krate)::+::fmi3_set_shift_decimal,
            set_shift_fraction: $($krate)::+::fmi3_set_shift_fraction,
            evaluate_discrete_states: $($krate)::+::fmi3_evaluate_discrete_states,
            enter_step_mode: $($krate)::+::fmi3_enter_step_mode,
            get_output_derivatives: $($krate)::+::fmi3_get_output_derivatives,
            do_step: $($krate)::+::fmi3_do_step,
            enter_event_mode: $($krate)::+::fmi3_enter_event_mode,
            update_discrete_states: $($krate)::+::fmi3_update_discrete_states,
        }
    };
}

/// The [`fmi3::Fmi3MeApi`](crate::fmi3::Fmi3MeApi) of an FMI 3.0 cdylib crate with Model Exchange:
/// `fmi2_conformance::fmi3_me_api!(plant_fmu_fmi3)`.
#[macro_export]
macro_rules! fmi3_me_api {
    ($($krate:ident)::+) => {
        $crate::fmi3::Fmi3MeApi {
            enter_continuous_time_mode: $($krate)::+::fmi3_enter_continuous_time_mode,
            completed_integrator_step: $($krate)::+::fmi3_completed_integrator_step,
            set_time: $($krate)::+::fmi3_set_time,
            set_continuous_states: $($krate)::+::fmi3_set_continuous_states,
            get_continuous_state_derivatives: $($krate)::+::fmi3_get_continuous_state_derivatives,
            get_event_indicators: $($krate)::+::fmi3_get_event_indicators,
            get_continuous_states: $($krate)::+::fmi3_get_continuous_states,
            get_nominals_of_continuous_states: $($krate)::+::fmi3_get_nominals_of_continuous_states,
            get_number_of_event_indicators: $($krate)::+::fmi3_get_number_of_event_indicators,
            get_number_of_continuous_states: $($krate)::+::fmi3_get_number_of_continuous_states,
        }
    };
}

pub mod sequences;

/// Loads an FMU's shared library (e.g. `binaries/x86_64-linux/<id>.so` of an unpacked FMI 3.0
/// archive) and resolves its FMI 3.0 functions: the 64 common and Co-Simulation ones (all
/// required) and the 10 of Model Exchange (all or none). The library stays loaded for the
/// rest of the process (the function pointers never dangle).
pub fn load(path: &std::path::Path) -> Result<(Fmi3Api, Option<Fmi3MeApi>), String> {
    raw::load(path)
}

/// The first byte that makes an input of an FMU's libFuzzer target an FMI 3.0 call sequence
/// (`fuzz_calls!(…, fmi3 = <crate>)`): `0xF3`.
pub const FUZZ_TAG: u8 = 0xF3;

/// The FMI 3.0 part of a fuzz input: the bytes after [`FUZZ_TAG`], if it starts with it.
pub fn fuzz_split(data: &[u8]) -> Option<&[u8]> {
    match data {
        [FUZZ_TAG, rest @ ..] => Some(rest),
        _ => None,
    }
}

/// The FMI 3.0 body of a fuzz target: `data` decoded and run; a mismatch panics (a crash for
/// libFuzzer, the input saved under `fuzz/artifacts/<target>/`).
pub fn fuzz_one(
    api: &Fmi3Api,
    info: &'static model_description::ModelInfo,
    opts: &Options,
    data: &[u8],
) {
    if let Err(f) = run_bytes(api, info, data, opts) {
        panic!("{f}");
    }
}

/// A named regression sequence and the answers (trace substrings) expected in order.
pub type Sequence = (&'static str, Vec<Call>, Vec<&'static str>);

/// Runs every sequence (the generic ones of [`sequences::generic`] then `specific`) against
/// the oracle and checks that the expected answers appear in order; panics with the trace.
pub fn check_regressions(
    api: &Fmi3Api,
    info: &'static model_description::ModelInfo,
    opts: &Options,
    specific: Vec<Sequence>,
) {
    let all = sequences::generic(info, opts.model_exchange.is_some())
        .into_iter()
        .chain(specific);
    for (name, calls, wanted) in all {
        let (result, trace) = run_traced(api, info, &calls, opts);
        if let Err(f) = result {
            panic!("FMI 3.0 sequence {name}:\n{f}");
        }
        let mut lines = trace.iter().filter(|l| l.starts_with('#'));
        for w in wanted {
            assert!(
                lines.any(|l| l.contains(w)),
                "FMI 3.0 sequence {name}: no call matching {w:?} (in order) in\n{}",
                trace.join("\n")
            );
        }
    }
}

/// Checks that `dir` (a fuzz target's seed corpus) holds the FMI 3.0 seeds of
/// [`sequences::seeds`], each as `fmi3-<name>` = [`FUZZ_TAG`] + its bytes, and no other
/// `fmi3-*` file; `UPDATE_FUZZ_SEEDS=1` rewrites them.
pub fn check_fuzz_seeds(dir: &std::path::Path, package: &str) {
    let update = std::env::var_os("UPDATE_FUZZ_SEEDS").is_some();
    let mut stale = Vec::new();
    let seeds = sequences::seeds();
    for (name, bytes) in &seeds {
        let mut data = vec![FUZZ_TAG];
        data.extend_from_slice(bytes);
        let path = dir.join(format!("fmi3-{name}"));
        if update {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(&path, &data).unwrap();
        } else if std::fs::read(&path).ok().as_deref() != Some(&data[..]) {
            stale.push(path.display().to_string());
        }
    }
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if let Some(name) = file.strip_prefix("fmi3-")
            && !seeds.iter().any(|(n, _)| *n == name)
        {
            if update {
                std::fs::remove_file(entry.path()).unwrap();
            } else {
                stale.push(format!("{file} (no such seed)"));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale FMI 3.0 fuzz seeds {stale:?}: run UPDATE_FUZZ_SEEDS=1 cargo test -p {package} \
         --test call_sequences fmi3_fuzz_seeds_are_current"
    );
}

/// Replays every FMI 3.0 seed of `dir` (files that start with [`FUZZ_TAG`]), then, if
/// `FMI3_REPLAY` names a file, that one verbosely (its leading tag dropped if present).
pub fn replay(
    api: &Fmi3Api,
    info: &'static model_description::ModelInfo,
    opts: &Options,
    dir: &std::path::Path,
) {
    let mut n = 0;
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect();
    files.sort();
    for path in files {
        let data = std::fs::read(&path).unwrap();
        if let Some(rest) = fuzz_split(&data) {
            if let (Err(f), trace) = run_traced(api, info, &decode(rest), opts) {
                panic!("seed {}:\n{f}\n{}", path.display(), trace.join("\n"));
            }
            n += 1;
        }
    }
    assert!(n > 0, "no FMI 3.0 seeds in {}", dir.display());
    let Some(path) = std::env::var_os("FMI3_REPLAY") else {
        return;
    };
    let data = std::fs::read(&path).expect("FMI3_REPLAY file");
    let data = fuzz_split(&data).map_or(&data[..], |r| r).to_vec();
    let calls = decode(&data);
    for (i, c) in calls.iter().enumerate() {
        println!("#{i} {c:?}");
    }
    let (r, trace) = run_traced(api, info, &calls, opts);
    println!("{}", trace.join("\n"));
    if let Err(f) = r {
        panic!("{f}");
    }
}

/// The answers of each function over `runs` pseudo-random inputs of `len` bytes (a
/// deterministic xorshift stream): `"<function> -> <status>"` → count; failures under
/// `"FAILURE"`.
pub fn status_histogram(
    api: &Fmi3Api,
    info: &'static model_description::ModelInfo,
    opts: &Options,
    runs: usize,
    len: usize,
    seed: u64,
) -> std::collections::BTreeMap<String, usize> {
    let mut x = seed | 1;
    let mut hist = std::collections::BTreeMap::new();
    for _ in 0..runs {
        let data: Vec<u8> = (0..len)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 24) as u8
            })
            .collect();
        let (r, trace) = run_traced(api, info, &decode(&data), opts);
        if r.is_err() {
            *hist.entry("FAILURE".to_owned()).or_insert(0) += 1;
        }
        for line in trace.iter().filter(|l| l.starts_with('#')) {
            // "#<i> fmi3DoStep(...) -> OK" → "fmi3DoStep -> OK"
            let Some(rest) = line.split_once(' ').map(|(_, r)| r) else {
                continue;
            };
            let name = rest.split(['(', ' ']).next().unwrap_or(rest);
            let status = rest.rsplit("-> ").next().unwrap_or("");
            *hist.entry(format!("{name} -> {status}")).or_insert(0) += 1;
        }
    }
    hist
}

/// The test `coverage`: over 300 pseudo-random sequences no failure, and every function of
/// `must_succeed` answered fmi3OK at least once.
pub fn check_coverage(api: &Fmi3Api, info: &'static model_description::ModelInfo, opts: &Options) {
    let hist = status_histogram(api, info, opts, 300, 600, 0x9e37_79b9_7f4a_7c15);
    for (k, v) in &hist {
        println!("{v:6}  {k}");
    }
    assert!(
        !hist.contains_key("FAILURE"),
        "a pseudo-random sequence failed (rerun the proptest)"
    );
    let mut must = vec![
        "fmi3SetDebugLogging",
        "fmi3EnterInitializationMode",
        "fmi3ExitInitializationMode",
        "fmi3Terminate",
        "fmi3Reset",
        "fmi3GetFloat64",
        "fmi3SetFloat64",
        "fmi3GetFMUState",
        "fmi3SetFMUState",
        "fmi3FreeFMUState",
        "fmi3SerializeFMUState",
        "fmi3DeserializeFMUState",
        "fmi3DoStep",
    ];
    if opts.model_exchange.is_some() {
        must.extend(["fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode"]);
    }
    for f in must {
        assert!(
            hist.contains_key(&format!("{f} -> OK")),
            "{f} never answered fmi3OK over 300 sequences: the generator does not reach it"
        );
    }
}

/// An FMI 3.0 cdylib crate's `tests/call_sequences.rs`: FMI 3.0 call-sequence fuzzing of
/// the FMU through its exported `fmi3*` functions, every answer checked by the oracle.
///
/// ```ignore
/// fmi2_conformance::fmi3_call_sequence_tests!(plant_fmu_fmi3,
///     info = &scara_plant::variables::PLANT, fuzz_target = "plant_calls",
///     model_exchange = true,
///     sequences = plant_sequences());   // optional
/// ```
///
/// `fuzz_target` names the FMU's libFuzzer target (whose inputs that start with
/// [`FUZZ_TAG`] are FMI 3.0 sequences; its FMI 3.0 seeds are `fuzz/corpus/<target>/fmi3-*`).
/// Defines the tests `fmi3_random_call_sequences` (proptest; `PROPTEST_CASES`),
/// `fmi3_regression_sequences` (the generic FMI 3.0 sequences, then the FMU's own),
/// `fmi3_coverage`, `fmi3_fuzz_seeds_are_current` and `fmi3_replay` (the seeds, and
/// `FMI3_REPLAY=<file>`: a fuzz artifact, decoded, run and its trace printed), and
/// `fn fmi3_target()`. The crate needs `proptest` as a dev-dependency.
#[macro_export]
macro_rules! fmi3_call_sequence_tests {
    (
        $krate:ident,
        info = $info:expr,
        fuzz_target = $fuzz_target:expr
        $(, model_exchange = $me:literal)?
        $(, sequences = $sequences:expr)?
        $(,)?
    ) => {
        /// The FMU under test: its C entry points and the oracle's options.
        #[allow(dead_code)]
        fn fmi3_target() -> ($crate::fmi3::Fmi3Api, $crate::fmi3::Options) {
            #[allow(unused_mut)]
            let mut options = $crate::fmi3::Options::default();
            $(
                const _: () = assert!($me, "write `model_exchange = true` or leave it out");
                options.model_exchange = ::core::option::Option::Some($crate::fmi3_me_api!($krate));
            )?
            ($crate::fmi3_api!($krate), options)
        }

        ::proptest::proptest! {
            #![proptest_config(::proptest::test_runner::Config {
                failure_persistence: ::core::option::Option::None,
                ..::proptest::test_runner::Config::default()
            })]

            /// Random byte strings, decoded into FMI 3.0 call sequences as the fuzz target does.
            #[test]
            fn fmi3_random_call_sequences(
                data in ::proptest::collection::vec(::proptest::prelude::any::<u8>(), 0..1024)
            ) {
                let (api, options) = fmi3_target();
                if let ::core::result::Result::Err(f) = $crate::fmi3::run_bytes(&api, $info, &data, &options) {
                    ::proptest::prop_assert!(false, "{}", f);
                }
            }
        }

        /// The generic FMI 3.0 regression sequences, then the FMU's own.
        #[test]
        fn fmi3_regression_sequences() {
            let (api, options) = fmi3_target();
            $crate::fmi3::check_regressions(
                &api,
                $info,
                &options,
                $crate::__or_default!(($($sequences)?) ::std::vec::Vec::new()),
            );
        }

        /// Over 300 pseudo-random sequences the oracle agrees and the main functions succeed.
        #[test]
        fn fmi3_coverage() {
            let (api, options) = fmi3_target();
            $crate::fmi3::check_coverage(&api, $info, &options);
        }

        /// The FMI 3.0 seeds of the FMU's fuzz target (`fuzz/corpus/<target>/fmi3-*`) are
        /// [`sequences::seeds`]; `UPDATE_FUZZ_SEEDS=1` rewrites them.
        #[test]
        fn fmi3_fuzz_seeds_are_current() {
            $crate::fmi3::check_fuzz_seeds(
                &$crate::scaffold::seed_dir($fuzz_target),
                ::core::env!("CARGO_PKG_NAME"),
            );
        }

        /// Every FMI 3.0 seed of the fuzz target passes; with `FMI3_REPLAY=<file>` also that
        /// fuzz artifact (its leading `FUZZ_TAG` byte, if any, dropped), its decoded calls
        /// and trace printed: `cargo xtask fuzz --replay fuzz/artifacts/<target>/<file>`.
        #[test]
        fn fmi3_replay() {
            let (api, options) = fmi3_target();
            $crate::fmi3::replay(&api, $info, &options, &$crate::scaffold::seed_dir($fuzz_target));
        }
    };
}

/// An FMI 3.0 cdylib crate's `tests/zero_alloc.rs`: the counting allocator, the tests
/// `the_counter_counts`, `fmi3_step_loop_allocates_nothing` (Co-Simulation:
/// `fmi3SetFloat64` of every Float64 input, `fmi3DoStep`, `fmi3GetFloat64` of every Float64
/// output) and with `model_exchange = true` `fmi3_me_loop_allocates_nothing` (`fmi3SetTime`,
/// `fmi3SetContinuousStates`, `fmi3GetContinuousStateDerivatives`,
/// `fmi3CompletedIntegratorStep`, `fmi3GetFloat64`).
#[macro_export]
macro_rules! fmi3_zero_alloc_tests {
    ($krate:ident, info = $info:expr $(, model_exchange = $me:literal)? $(,)?) => {
        #[global_allocator]
        static GLOBAL: $crate::alloc_count::Counting = $crate::alloc_count::Counting;

        #[test]
        fn the_counter_counts() {
            $crate::alloc_count::assert_counter_counts();
        }

        #[test]
        fn fmi3_step_loop_allocates_nothing() {
            $crate::fmi3::zero_alloc::assert_cs_loop_allocates_nothing(&$crate::fmi3_api!($krate), $info);
        }

        $(
            const _: () = assert!($me, "write `model_exchange = true` or leave it out");
            #[test]
            fn fmi3_me_loop_allocates_nothing() {
                $crate::fmi3::zero_alloc::assert_me_loop_allocates_nothing(
                    &$crate::fmi3_api!($krate),
                    &$crate::fmi3_me_api!($krate),
                    $info,
                );
            }
        )?
    };
}
