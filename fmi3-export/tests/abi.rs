//! In-process tests of the FMI 3.0 front end through its real C entry points.
//!
//! The test model is the shared toy `fmi2-toy` (x' = u - k x, y = g x + v), exported here a
//! second time with `export_fmi3_model_exchange_and_cosim!`: this test binary links its 75
//! `fmi3*` symbols beside the toy crate's 44 `fmi2*` ones. Every signature is checked against
//! the official FMI 3.0 headers (bindgen types of `fmi-sys`) at compile time. The facts the
//! tests check come from outside the front end: the FMI 3.0 standard (call sequence, status,
//! out-arguments) and the FMI 2.0 front end on the same model (the same values, bit for bit).
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};

use fmi_sys::fmi3 as sys;
use fmi2_toy::vr::{G, HOLD, K, MODE, U, X, Y};
use fmi2_toy::{DISCARD_INPUT, PANIC_INPUT, TOY};
use fmi3_export::TIME_VALUE_REFERENCE;

fmi3_export::export_fmi3_model_exchange_and_cosim!(fmi2_toy::Toy);

// Every exported signature equals the official one (a mismatch is a type error).
const _: sys::fmi3GetVersionTYPE = Some(fmi3_get_version);
const _: sys::fmi3SetDebugLoggingTYPE = Some(fmi3_set_debug_logging);
const _: sys::fmi3InstantiateModelExchangeTYPE = Some(fmi3_instantiate_model_exchange);
const _: sys::fmi3InstantiateCoSimulationTYPE = Some(fmi3_instantiate_co_simulation);
const _: sys::fmi3InstantiateScheduledExecutionTYPE = Some(fmi3_instantiate_scheduled_execution);
const _: sys::fmi3FreeInstanceTYPE = Some(fmi3_free_instance);
const _: sys::fmi3EnterInitializationModeTYPE = Some(fmi3_enter_initialization_mode);
const _: sys::fmi3ExitInitializationModeTYPE = Some(fmi3_exit_initialization_mode);
const _: sys::fmi3EnterEventModeTYPE = Some(fmi3_enter_event_mode);
const _: sys::fmi3TerminateTYPE = Some(fmi3_terminate);
const _: sys::fmi3ResetTYPE = Some(fmi3_reset);
const _: sys::fmi3GetFloat32TYPE = Some(fmi3_get_float32);
const _: sys::fmi3GetFloat64TYPE = Some(fmi3_get_float64);
const _: sys::fmi3GetInt8TYPE = Some(fmi3_get_int8);
const _: sys::fmi3GetUInt8TYPE = Some(fmi3_get_uint8);
const _: sys::fmi3GetInt16TYPE = Some(fmi3_get_int16);
const _: sys::fmi3GetUInt16TYPE = Some(fmi3_get_uint16);
const _: sys::fmi3GetInt32TYPE = Some(fmi3_get_int32);
const _: sys::fmi3GetUInt32TYPE = Some(fmi3_get_uint32);
const _: sys::fmi3GetInt64TYPE = Some(fmi3_get_int64);
const _: sys::fmi3GetUInt64TYPE = Some(fmi3_get_uint64);
const _: sys::fmi3GetBooleanTYPE = Some(fmi3_get_boolean);
const _: sys::fmi3GetStringTYPE = Some(fmi3_get_string);
const _: sys::fmi3GetBinaryTYPE = Some(fmi3_get_binary);
const _: sys::fmi3GetClockTYPE = Some(fmi3_get_clock);
const _: sys::fmi3SetFloat32TYPE = Some(fmi3_set_float32);
const _: sys::fmi3SetFloat64TYPE = Some(fmi3_set_float64);
const _: sys::fmi3SetInt8TYPE = Some(fmi3_set_int8);
const _: sys::fmi3SetUInt8TYPE = Some(fmi3_set_uint8);
const _: sys::fmi3SetInt16TYPE = Some(fmi3_set_int16);
const _: sys::fmi3SetUInt16TYPE = Some(fmi3_set_uint16);
const _: sys::fmi3SetInt32TYPE = Some(fmi3_set_int32);
const _: sys::fmi3SetUInt32TYPE = Some(fmi3_set_uint32);
const _: sys::fmi3SetInt64TYPE = Some(fmi3_set_int64);
const _: sys::fmi3SetUInt64TYPE = Some(fmi3_set_uint64);
const _: sys::fmi3SetBooleanTYPE = Some(fmi3_set_boolean);
const _: sys::fmi3SetStringTYPE = Some(fmi3_set_string);
const _: sys::fmi3SetBinaryTYPE = Some(fmi3_set_binary);
const _: sys::fmi3SetClockTYPE = Some(fmi3_set_clock);
const _: sys::fmi3GetNumberOfVariableDependenciesTYPE =
    Some(fmi3_get_number_of_variable_dependencies);
const _: sys::fmi3GetVariableDependenciesTYPE = Some(fmi3_get_variable_dependencies);
const _: sys::fmi3GetFMUStateTYPE = Some(fmi3_get_fmu_state);
const _: sys::fmi3SetFMUStateTYPE = Some(fmi3_set_fmu_state);
const _: sys::fmi3FreeFMUStateTYPE = Some(fmi3_free_fmu_state);
const _: sys::fmi3SerializedFMUStateSizeTYPE = Some(fmi3_serialized_fmu_state_size);
const _: sys::fmi3SerializeFMUStateTYPE = Some(fmi3_serialize_fmu_state);
const _: sys::fmi3DeserializeFMUStateTYPE = Some(fmi3_deserialize_fmu_state);
const _: sys::fmi3GetDirectionalDerivativeTYPE = Some(fmi3_get_directional_derivative);
const _: sys::fmi3GetAdjointDerivativeTYPE = Some(fmi3_get_adjoint_derivative);
const _: sys::fmi3EnterConfigurationModeTYPE = Some(fmi3_enter_configuration_mode);
const _: sys::fmi3ExitConfigurationModeTYPE = Some(fmi3_exit_configuration_mode);
const _: sys::fmi3GetIntervalDecimalTYPE = Some(fmi3_get_interval_decimal);
const _: sys::fmi3GetIntervalFractionTYPE = Some(fmi3_get_interval_fraction);
const _: sys::fmi3GetShiftDecimalTYPE = Some(fmi3_get_shift_decimal);
const _: sys::fmi3GetShiftFractionTYPE = Some(fmi3_get_shift_fraction);
const _: sys::fmi3SetIntervalDecimalTYPE = Some(fmi3_set_interval_decimal);
const _: sys::fmi3SetIntervalFractionTYPE = Some(fmi3_set_interval_fraction);
const _: sys::fmi3SetShiftDecimalTYPE = Some(fmi3_set_shift_decimal);
const _: sys::fmi3SetShiftFractionTYPE = Some(fmi3_set_shift_fraction);
const _: sys::fmi3EvaluateDiscreteStatesTYPE = Some(fmi3_evaluate_discrete_states);
const _: sys::fmi3UpdateDiscreteStatesTYPE = Some(fmi3_update_discrete_states);
const _: sys::fmi3EnterContinuousTimeModeTYPE = Some(fmi3_enter_continuous_time_mode);
const _: sys::fmi3CompletedIntegratorStepTYPE = Some(fmi3_completed_integrator_step);
const _: sys::fmi3SetTimeTYPE = Some(fmi3_set_time);
const _: sys::fmi3SetContinuousStatesTYPE = Some(fmi3_set_continuous_states);
const _: sys::fmi3GetContinuousStateDerivativesTYPE = Some(fmi3_get_continuous_state_derivatives);
const _: sys::fmi3GetEventIndicatorsTYPE = Some(fmi3_get_event_indicators);
const _: sys::fmi3GetContinuousStatesTYPE = Some(fmi3_get_continuous_states);
const _: sys::fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3_get_nominals_of_continuous_states);
const _: sys::fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3_get_number_of_event_indicators);
const _: sys::fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3_get_number_of_continuous_states);
const _: sys::fmi3EnterStepModeTYPE = Some(fmi3_enter_step_mode);
const _: sys::fmi3GetOutputDerivativesTYPE = Some(fmi3_get_output_derivatives);
const _: sys::fmi3DoStepTYPE = Some(fmi3_do_step);
const _: sys::fmi3ActivateModelPartitionTYPE = Some(fmi3_activate_model_partition);

const OK: u32 = 0;
const WARNING: u32 = 1;
const DISCARD: u32 = 2;
const ERROR: u32 = 3;

/// The messages an instance logged: (status, category, message).
type Log = Vec<(u32, String, String)>;

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: u32,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `env` is the `Box<Log>` of the test that instantiated; strings are C strings.
    let log = unsafe { &mut *env.cast::<Log>() };
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.push((status, s(category), s(message)));
}

/// One FMI 3.0 instance of the toy with its log.
struct Inst {
    c: *mut c_void,
    log: Box<Log>,
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi3_free_instance(self.c) };
    }
}

fn token() -> CString {
    CString::new(TOY.guid).unwrap()
}

fn cs() -> Inst {
    let mut log = Box::<Log>::default();
    let env: *mut Log = &mut *log;
    let name = c"toy";
    let c = unsafe {
        fmi3_instantiate_co_simulation(
            name.as_ptr(),
            token().as_ptr(),
            null(),
            false,
            false,
            false,
            false,
            null(),
            0,
            env.cast(),
            Some(log_message),
            None,
        )
    };
    assert!(!c.is_null(), "{log:?}");
    Inst { c, log }
}

fn me() -> Inst {
    let mut log = Box::<Log>::default();
    let env: *mut Log = &mut *log;
    let c = unsafe {
        fmi3_instantiate_model_exchange(
            c"toy me".as_ptr(),
            token().as_ptr(),
            null(),
            false,
            false,
            env.cast(),
            Some(log_message),
        )
    };
    assert!(!c.is_null(), "{log:?}");
    Inst { c, log }
}

impl Inst {
    fn init(&self, stop: Option<f64>) -> u32 {
        let s = unsafe {
            fmi3_enter_initialization_mode(
                self.c,
                false,
                0.0,
                0.0,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        };
        assert_eq!(s, OK);
        unsafe { fmi3_exit_initialization_mode(self.c) }
    }
    fn set(&self, vr: u32, x: f64) -> u32 {
        unsafe { fmi3_set_float64(self.c, &vr, 1, &x, 1) }
    }
    fn get(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(unsafe { fmi3_get_float64(self.c, &vr, 1, &mut x, 1) }, OK);
        x
    }
    /// `fmi3DoStep` and its four out-arguments.
    fn step(&self, t: f64, h: f64) -> (u32, [bool; 3], f64) {
        let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        let s =
            unsafe { fmi3_do_step(self.c, t, h, true, &mut e, &mut term, &mut early, &mut last) };
        (s, [e, term, early], last)
    }
    fn last_error(&self) -> &str {
        self.log
            .iter()
            .rev()
            .find(|(s, _, _)| *s == ERROR || *s == DISCARD)
            .map_or("", |(_, _, m)| m)
    }
}

/// The FMI 2.0 front end on the same model: y after `n` steps of `h` with input `u` (the
/// toy's own crate exports the 44 `fmi2*` shims).
fn fmi2_run(u: f64, h: f64, n: usize) -> Vec<f64> {
    use fmi2_export::ffi::{fmi2CallbackFunctions, fmi2CoSimulation};
    use fmi2_toy::*;
    let callbacks = fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    unsafe {
        let c = fmi2_instantiate(
            c"toy2".as_ptr(),
            fmi2CoSimulation,
            token().as_ptr(),
            null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2_setup_experiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2_enter_initialization_mode(c), 0);
        assert_eq!(fmi2_exit_initialization_mode(c), 0);
        assert_eq!(fmi2_set_real(c, &U, 1, &u), 0);
        let mut ys = Vec::new();
        for k in 0..n {
            assert_eq!(fmi2_do_step(c, k as f64 * h, h, 1), 0);
            let mut y = 0.0;
            assert_eq!(fmi2_get_real(c, &Y, 1, &mut y), 0);
            ys.push(y);
        }
        fmi2_free_instance(c);
        ys
    }
}

#[test]
fn the_time_value_reference_is_the_xml_writers() {
    assert_eq!(
        TIME_VALUE_REFERENCE,
        model_description::fmi3::TIME_VALUE_REFERENCE
    );
}

#[test]
fn co_simulation_equals_fmi2_bit_for_bit_with_fmi3_out_arguments() {
    let i = cs();
    assert_eq!(i.init(Some(1.0)), OK);
    assert_eq!(i.set(U, 0.75), OK);
    let h = 1e-3;
    let mut ys = Vec::new();
    for k in 0..200 {
        let t = k as f64 * h;
        let (s, flags, last) = i.step(t, h);
        assert_eq!(s, OK, "{:?}", i.log);
        // FMI 3.0 §4.2.1: no event handling, no termination, no early return; the step
        // reached t + h.
        assert_eq!(flags, [false, false, false]);
        assert_eq!(last, t + h);
        assert_eq!(i.get(TIME_VALUE_REFERENCE), t + h);
        ys.push(i.get(Y));
    }
    let two = fmi2_run(0.75, h, 200);
    assert_eq!(
        ys.iter().map(|y| y.to_bits()).collect::<Vec<_>>(),
        two.iter().map(|y| y.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn instantiation_is_checked() {
    let mut log = Box::<Log>::default();
    let env: *mut Log = &mut *log;
    let bad = |token: &CStr, event_mode: bool, n_required: usize, name: &CStr| unsafe {
        let vr = [U];
        fmi3_instantiate_co_simulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            event_mode,
            false,
            vr.as_ptr(),
            n_required,
            env.cast(),
            Some(log_message),
            None,
        )
    };
    let t = token();
    assert!(bad(c"{wrong}", false, 0, c"a").is_null());
    assert!(bad(&t, true, 0, c"a").is_null());
    assert!(bad(&t, false, 1, c"a").is_null());
    assert!(bad(&t, false, 0, c"").is_null());
    let messages: Vec<&str> = log.iter().map(|(_, _, m)| m.as_str()).collect();
    assert!(messages[0].contains("instantiationToken"), "{messages:?}");
    assert!(messages[1].contains("eventModeUsed"), "{messages:?}");
    assert!(
        messages[2].contains("nRequiredIntermediateVariables"),
        "{messages:?}"
    );
    assert!(messages[3].contains("instanceName"), "{messages:?}");
    assert!(
        log.iter()
            .all(|(s, c, _)| *s == ERROR && c == "logStatusError")
    );
    // Scheduled Execution is not offered: NULL and a message.
    let c = unsafe {
        fmi3_instantiate_scheduled_execution(
            c"se".as_ptr(),
            t.as_ptr(),
            null(),
            false,
            false,
            env.cast(),
            Some(log_message),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null());
    assert!(log.last().unwrap().2.contains("Scheduled Execution"));
    // A NULL logMessage is allowed (FMI 3.0): nothing is logged.
    let c = unsafe {
        fmi3_instantiate_co_simulation(
            c"quiet".as_ptr(),
            t.as_ptr(),
            null(),
            false,
            true,
            false,
            false,
            null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    assert_eq!(
        unsafe {
            fmi3_do_step(
                c,
                0.0,
                1e-3,
                false,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
            )
        },
        ERROR
    );
    unsafe { fmi3_free_instance(c) };
}

#[test]
fn call_sequence_interface_and_null_handles() {
    let i = cs();
    // Step Mode is reached only through initialization (FMI 3.0 §4.2.4).
    assert_eq!(i.step(0.0, 1e-3).0, ERROR);
    assert!(
        i.last_error().contains("illegal call sequence"),
        "{:?}",
        i.log
    );
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    // A Model Exchange function on a Co-Simulation instance.
    assert_eq!(unsafe { fmi3_set_time(i.c, 0.5) }, ERROR);
    assert!(
        i.last_error().contains("Model Exchange function"),
        "{:?}",
        i.log
    );
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    // No Event Mode in Co-Simulation.
    assert_eq!(unsafe { fmi3_enter_event_mode(i.c) }, ERROR);
    assert!(i.last_error().contains("hasEventMode"));
    // NULL and foreign handles: an error, no crash.
    assert_eq!(unsafe { fmi3_terminate(null_mut()) }, ERROR);
    let mut junk = [0u64; 8];
    assert_eq!(unsafe { fmi3_terminate(junk.as_mut_ptr().cast()) }, ERROR);
    unsafe { fmi3_free_instance(null_mut()) };
}

#[test]
fn get_and_set_are_checked_per_fmi3_type() {
    let i = cs();
    assert_eq!(i.init(None), OK);
    let mut f = 0.0;
    // nValues must equal nValueReferences for scalars.
    assert_eq!(unsafe { fmi3_get_float64(i.c, &Y, 1, &mut f, 2) }, ERROR);
    assert!(i.last_error().contains("nValues = 2"));
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    // An Integer variable is Int32, not Float64.
    let mut n = 0i32;
    let n_vr = fmi2_toy::vr::N;
    assert_eq!(unsafe { fmi3_get_int32(i.c, &n_vr, 1, &mut n, 1) }, OK);
    assert_eq!(n, 3);
    assert_eq!(unsafe { fmi3_get_float64(i.c, &n_vr, 1, &mut f, 1) }, ERROR);
    assert!(i.last_error().contains("Int32 variable 'n'"), "{:?}", i.log);
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    // An Enumeration is accessed as Int64 (FMI 3.0 §2.4.7.6), and only declared items go in.
    let mut m = 0i64;
    assert_eq!(unsafe { fmi3_get_int64(i.c, &MODE, 1, &mut m, 1) }, OK);
    assert_eq!(m, 1);
    // A Boolean.
    let mut b = true;
    assert_eq!(unsafe { fmi3_get_boolean(i.c, &HOLD, 1, &mut b, 1) }, OK);
    assert!(!b);
    // The types the toy has no variable of: nvr = 0 is a no-op, a value reference an error.
    assert_eq!(
        unsafe { fmi3_get_float32(i.c, null(), 0, null_mut(), 0) },
        OK
    );
    let mut x32 = 0f32;
    assert_eq!(unsafe { fmi3_get_float32(i.c, &Y, 1, &mut x32, 1) }, ERROR);
    assert!(
        i.last_error().contains("Float64 variable 'y'"),
        "{:?}",
        i.log
    );
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    // Set in Instantiated: the value rules of the model layer (k in [0, 100]).
    assert_eq!(i.set(K, -1.0), ERROR);
    assert!(i.last_error().contains("below min"), "{:?}", i.log);
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.set(K, f64::NAN), ERROR);
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    // The independent variable: gettable, never settable.
    assert_eq!(i.init(None), OK);
    assert_eq!(i.get(TIME_VALUE_REFERENCE), 0.0);
    assert_eq!(i.set(TIME_VALUE_REFERENCE, 1.0), ERROR);
    assert!(i.last_error().contains("independent variable"));
    // A refused call stores nothing: the first value of a pair with a bad second is kept out.
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    let vrs = [G, K];
    let vals = [2.0, 5.0];
    // k is fixed: not settable after initialization; g (tunable) must stay 1.
    assert_eq!(
        unsafe { fmi3_set_float64(i.c, vrs.as_ptr(), 2, vals.as_ptr(), 2) },
        ERROR
    );
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    assert_eq!(i.get(G), 1.0);
}

#[test]
fn discard_and_panic() {
    let i = cs();
    assert_eq!(i.init(None), OK);
    assert_eq!(i.set(U, DISCARD_INPUT), OK);
    let (s, [_, terminate, _], last) = i.step(0.0, 1e-3);
    assert_eq!(s, DISCARD);
    // FMI 3.0: the FMU cannot go on; it says so and where it stopped.
    assert!(terminate);
    assert_eq!(last, 0.0);
    assert_eq!(i.step(0.0, 1e-3).0, ERROR, "no step after a discarded one");
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    assert_eq!(i.set(U, PANIC_INPUT), OK);
    assert_eq!(i.step(0.0, 1e-3).0, ERROR);
    assert!(i.last_error().contains("internal error"), "{:?}", i.log);
    // Poisoned until reset.
    let mut f = 0.0;
    assert_eq!(unsafe { fmi3_get_float64(i.c, &Y, 1, &mut f, 1) }, ERROR);
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    assert_eq!(i.step(0.0, 1e-3).0, OK);
}

#[test]
fn fmu_state_round_trip_and_corruption() {
    let i = cs();
    assert_eq!(i.init(None), OK);
    assert_eq!(i.set(U, 1.0), OK);
    let h = 1e-2;
    for k in 0..10 {
        assert_eq!(i.step(k as f64 * h, h).0, OK);
    }
    let mut s: *mut c_void = null_mut();
    assert_eq!(unsafe { fmi3_get_fmu_state(i.c, &mut s) }, OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi3_serialized_fmu_state_size(i.c, s, &mut size) },
        OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi3_serialize_fmu_state(i.c, s, bytes.as_mut_ptr(), size) },
        OK
    );
    let run = |i: &Inst| -> Vec<u64> {
        (10..20)
            .map(|k| {
                assert_eq!(i.step(k as f64 * h, h).0, OK);
                i.get(Y).to_bits()
            })
            .collect()
    };
    let first = run(&i);
    assert_eq!(unsafe { fmi3_set_fmu_state(i.c, s) }, OK);
    assert_eq!(run(&i), first, "restored state continues bit-identically");
    // Deserialized into a fresh instance.
    let j = cs();
    let mut t: *mut c_void = null_mut();
    assert_eq!(
        unsafe { fmi3_deserialize_fmu_state(j.c, bytes.as_ptr(), size, &mut t) },
        OK
    );
    assert_eq!(unsafe { fmi3_set_fmu_state(j.c, t) }, OK);
    assert_eq!(run(&j), first);
    // A flipped byte is refused with a message; a foreign pointer is not dereferenced.
    bytes[size / 2] ^= 0x55;
    let mut u: *mut c_void = null_mut();
    assert_eq!(
        unsafe { fmi3_deserialize_fmu_state(j.c, bytes.as_ptr(), size, &mut u) },
        ERROR
    );
    assert!(
        j.last_error().contains("invalid serialized FMU state"),
        "{:?}",
        j.log
    );
    let mut junk = 0u64;
    assert_eq!(
        unsafe { fmi3_set_fmu_state(i.c, (&mut junk as *mut u64).cast()) },
        ERROR
    );
    // An ME instance refuses a CS state.
    let m = me();
    let mut v: *mut c_void = null_mut();
    bytes[size / 2] ^= 0x55;
    assert_eq!(
        unsafe { fmi3_deserialize_fmu_state(m.c, bytes.as_ptr(), size, &mut v) },
        ERROR
    );
    assert_eq!(unsafe { fmi3_free_fmu_state(i.c, &mut s) }, OK);
    assert!(s.is_null());
}

#[test]
fn model_exchange_sequence() {
    let i = me();
    let mut n = 0usize;
    assert_eq!(
        unsafe { fmi3_get_number_of_continuous_states(i.c, &mut n) },
        OK
    );
    assert_eq!(n, TOY.number_of_states());
    assert_eq!(
        unsafe { fmi3_get_number_of_event_indicators(i.c, &mut n) },
        OK
    );
    assert_eq!(n, 0);
    // ExitInitializationMode enters Event Mode (FMI 3.0 §3.2).
    assert_eq!(i.init(None), OK);
    let mut flags = [true; 5];
    let mut next = f64::NAN;
    let [a, b, c, d, e] = &mut flags;
    assert_eq!(
        unsafe { fmi3_update_discrete_states(i.c, a, b, c, d, e, &mut next) },
        OK,
        "{:?}",
        i.log
    );
    assert!(!flags[0], "no further event iteration needed");
    assert_eq!(unsafe { fmi3_enter_continuous_time_mode(i.c) }, OK);
    assert_eq!(i.set(U, 1.0), OK);
    let mut x = [0.0];
    assert_eq!(
        unsafe { fmi3_get_continuous_states(i.c, x.as_mut_ptr(), 1) },
        OK
    );
    let mut dx = [f64::NAN];
    assert_eq!(
        unsafe { fmi3_get_continuous_state_derivatives(i.c, dx.as_mut_ptr(), 1) },
        OK
    );
    // The toy's ODE: x' = u - k x with k = 2.
    assert_eq!(dx[0], 1.0 - 2.0 * x[0]);
    // Explicit Euler by the importer.
    x[0] += 0.1 * dx[0];
    assert_eq!(unsafe { fmi3_set_time(i.c, 0.1) }, OK);
    assert_eq!(
        unsafe { fmi3_set_continuous_states(i.c, x.as_ptr(), 1) },
        OK
    );
    assert_eq!(i.get(X), x[0]);
    let (mut enter, mut terminate) = (true, true);
    assert_eq!(
        unsafe { fmi3_completed_integrator_step(i.c, true, &mut enter, &mut terminate) },
        OK
    );
    assert!(!enter && !terminate);
    // Bad ME input: a wrong count, a NaN state, time going back.
    assert_eq!(
        unsafe { fmi3_set_continuous_states(i.c, x.as_ptr(), 2) },
        ERROR
    );
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    let [a, b, c, d, e] = &mut flags;
    assert_eq!(
        unsafe { fmi3_update_discrete_states(i.c, a, b, c, d, e, &mut next) },
        OK
    );
    assert_eq!(unsafe { fmi3_enter_continuous_time_mode(i.c) }, OK);
    assert_eq!(unsafe { fmi3_set_time(i.c, 0.2) }, OK);
    assert_eq!(
        unsafe { fmi3_completed_integrator_step(i.c, true, &mut enter, &mut terminate) },
        OK
    );
    assert_eq!(unsafe { fmi3_set_time(i.c, 0.1) }, ERROR);
    assert!(i.last_error().contains("must not go back"));
    // DoStep on an ME instance.
    assert_eq!(unsafe { fmi3_reset(i.c) }, OK);
    assert_eq!(i.init(None), OK);
    assert_eq!(i.step(0.0, 0.1).0, ERROR);
    assert!(
        i.last_error().contains("Co-Simulation function"),
        "{:?}",
        i.log
    );
    let _ = WARNING;
}
