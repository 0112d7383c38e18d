//! Call-sequence fuzzing of an FMI 2.0 Co-Simulation FMU through its exported C functions,
//! and of its Model Exchange interface when it has one.
//!
//! Test-only (never linked into a shipped FMU). One generator feeds both the stable
//! `proptest` tests and the cargo-fuzz/libFuzzer targets: [`decode`] turns any byte string
//! into a sequence of [`Call`]s (every one of the 44 `fmi2*` functions, with NULL pointers,
//! `nvr` = 0 and huge, unknown value references, NaN/Inf/huge values, bad times and step
//! sizes, truncated/corrupted/foreign serialized states, foreign and freed FMU-state
//! pointers, odd `fmi2Instantiate` arguments, …), and [`encode`] turns hand-written
//! sequences back into bytes (fuzz seeds).
//!
//! [`run`] executes a sequence against the FMU's C entry points (an [`Fmi2Api`] table built
//! by [`api!`] from the FMU crate's root shims) and checks every returned status against an
//! independent [`oracle`]: the FMI 2.0 call-sequence table and the documented rules of
//! FMI 2.0.4 standard (§2.1, §4.2: the call sequence, Get/Set, DoStep, the status functions and
//! FMU state) as docs/reliability.md states them, re-encoded here, plus the variable
//! tables of `model-description` (the documented interface). Besides the statuses it checks
//! that no panic is caught inside the FMU (an "internal error" log line), that every Error and
//! every Warning is logged (a DoStep warns only where the FMU's rules say it must or may, and
//! then with as many messages of status Warning), that Get returns the values that were set,
//! that outputs are written and finite, and that after any storm of rejected calls
//! `fmi2Reset` plus a normal run gives outputs bit-identical to a fresh instance's. Its
//! statistics count the orders of a master's calls at the communication points
//! ([`harness::MASTER_ORDERS`]).
//!
//! Model Exchange (an FMU whose table says `model_exchange: true`, its 10 ME shims passed in
//! [`Options::model_exchange`] by [`me_api!`]): the driver also instantiates it with
//! `fmi2ModelExchange` ([`input::Call::MeAdvance`] walks an ME master's calls through every
//! ME state; [`input::Call::Me`] makes any of the 10 calls with hostile arguments: SetTime
//! backwards or not finite, vectors of the wrong length or NULL, NaN/∞ states, a NULL
//! `fmi2EventInfo*`), and calls every function on instances of both interfaces, so an ME
//! function on a CS instance and DoStep on an ME instance are refused as the oracle predicts.
//! The health check and the golden run then exist per interface.
//!
//! Generic: the caller passes the model's table, rules and fuzz-target name
//! ([`scaffold`], [`state_checks`]); the crate knows no FMU and no registry, and is tested on
//! the shared toy model `fmi2-toy` (`fmi2-toy/tests/`).
//!
//! Every call of the FMU goes through the importer crate `fmi2-loader` (its raw escape hatch
//! over the in-process [`Fmi2Api`], private module `raw`); the only `unsafe` code of this
//! crate is the counting allocator of [`alloc_count`] and, for FMI 3.0 (which has no importer
//! crate of ours), the private module `fmi3::raw` that makes every `fmi3*` call.
//!
//! FMI 3.0 ([`fmi3`]): the same generator machinery with the FMI 3.0 calls, an independent
//! oracle of the FMI 3.0.2 state machines, the driver, the per-FMU test macros
//! (`fmi3_call_sequence_tests!`, `fmi3_zero_alloc_tests!`) and the fuzz-target body
//! (`fmi3_fuzz_calls!`).

pub mod alloc_count;
pub mod direct;
mod driver;
pub mod fmi3;
pub mod harness;
pub mod input;
mod logcap;
pub mod oracle;
mod raw;
pub mod scaffold;
pub mod sequences;
pub mod state_checks;

pub use driver::{Failure, Options, run, run_bytes, run_traced, run_with, status_histogram};
pub use input::{Call, decode, encode};

/// The variable table's type, for the macros' generated code (the caller's crate need not
/// depend on `model-description`).
#[doc(hidden)]
pub use model_description::ModelInfo as __ModelInfo;

/// The model trait, for the macros' generated code.
#[doc(hidden)]
pub use fmi2_export::CoSimModel as __CoSimModel;

/// The one table and list of the 34 FMI 2.0 functions live in `fmi2-loader` (which also
/// resolves them from a shared library); re-exported here so the FMU crates' tests name them
/// as before.
pub use fmi2_loader::{FMI2_FUNCTIONS, FMI2_ME_FUNCTIONS, Fmi2Api, Fmi2MeApi};

/// The messages the FMU logged on this thread since the last call, oldest first, through
/// the importer's C logger of the instances of [`direct::Direct`], [`alloc_count::Fmu`] and
/// the driver (each passes a NULL `componentEnvironment`: the thread's log).
pub fn take_log_messages() -> Vec<String> {
    logcap::take().into_iter().map(|r| r.message).collect()
}

/// The [`Fmi2Api`] of an FMU crate whose root holds the shims that
/// `fmi2_export::export_cosim!` emits: `fmi2_conformance::api!(plant_fmu)`.
///
/// A signature mismatch is a compile error, so the table always matches the crate.
#[macro_export]
macro_rules! api {
    ($($krate:ident)::+) => {
        $crate::Fmi2Api {
            get_types_platform: $($krate)::+::fmi2_get_types_platform,
            get_version: $($krate)::+::fmi2_get_version,
            set_debug_logging: $($krate)::+::fmi2_set_debug_logging,
            instantiate: $($krate)::+::fmi2_instantiate,
            free_instance: $($krate)::+::fmi2_free_instance,
            setup_experiment: $($krate)::+::fmi2_setup_experiment,
            enter_initialization_mode: $($krate)::+::fmi2_enter_initialization_mode,
            exit_initialization_mode: $($krate)::+::fmi2_exit_initialization_mode,
            terminate: $($krate)::+::fmi2_terminate,
            reset: $($krate)::+::fmi2_reset,
            get_real: $($krate)::+::fmi2_get_real,
            get_integer: $($krate)::+::fmi2_get_integer,
            get_boolean: $($krate)::+::fmi2_get_boolean,
            get_string: $($krate)::+::fmi2_get_string,
            set_real: $($krate)::+::fmi2_set_real,
            set_integer: $($krate)::+::fmi2_set_integer,
            set_boolean: $($krate)::+::fmi2_set_boolean,
            set_string: $($krate)::+::fmi2_set_string,
            get_fmu_state: $($krate)::+::fmi2_get_fmu_state,
            set_fmu_state: $($krate)::+::fmi2_set_fmu_state,
            free_fmu_state: $($krate)::+::fmi2_free_fmu_state,
            serialized_fmu_state_size: $($krate)::+::fmi2_serialized_fmu_state_size,
            serialize_fmu_state: $($krate)::+::fmi2_serialize_fmu_state,
            de_serialize_fmu_state: $($krate)::+::fmi2_de_serialize_fmu_state,
            get_directional_derivative: $($krate)::+::fmi2_get_directional_derivative,
            set_real_input_derivatives: $($krate)::+::fmi2_set_real_input_derivatives,
            get_real_output_derivatives: $($krate)::+::fmi2_get_real_output_derivatives,
            do_step: $($krate)::+::fmi2_do_step,
            cancel_step: $($krate)::+::fmi2_cancel_step,
            get_status: $($krate)::+::fmi2_get_status,
            get_real_status: $($krate)::+::fmi2_get_real_status,
            get_integer_status: $($krate)::+::fmi2_get_integer_status,
            get_boolean_status: $($krate)::+::fmi2_get_boolean_status,
            get_string_status: $($krate)::+::fmi2_get_string_status,
        }
    };
}

/// The [`Fmi2MeApi`] of an FMU crate whose root holds the shims that
/// `fmi2_export::export_model_exchange_and_cosim!` emits: `fmi2_conformance::me_api!(plant_fmu)`
/// (for [`Options::model_exchange`]; the test macros take `model_exchange = true`).
#[macro_export]
macro_rules! me_api {
    ($($krate:ident)::+) => {
        $crate::Fmi2MeApi {
            enter_event_mode: $($krate)::+::fmi2_enter_event_mode,
            new_discrete_states: $($krate)::+::fmi2_new_discrete_states,
            enter_continuous_time_mode: $($krate)::+::fmi2_enter_continuous_time_mode,
            completed_integrator_step: $($krate)::+::fmi2_completed_integrator_step,
            set_time: $($krate)::+::fmi2_set_time,
            set_continuous_states: $($krate)::+::fmi2_set_continuous_states,
            get_derivatives: $($krate)::+::fmi2_get_derivatives,
            get_event_indicators: $($krate)::+::fmi2_get_event_indicators,
            get_continuous_states: $($krate)::+::fmi2_get_continuous_states,
            get_nominals_of_continuous_states: $($krate)::+::fmi2_get_nominals_of_continuous_states,
        }
    };
}
