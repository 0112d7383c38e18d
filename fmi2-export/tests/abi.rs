//! In-process tests of the FMI 2.0 export layer through its real C entry points.
//!
//! The test model is the shared toy model `fmi2-toy`, whose root expands
//! `export_model_exchange_and_cosim!`, so this test binary links the 44 `fmi2*` symbols (the 34
//! of Co-Simulation and the 10 of Model Exchange) exactly as an FMU exports them. Every signature is checked against the official
//! FMI 2.0 headers (bindgen types of `fmi-sys`) at compile time; the logger is `fmi-sys`'s C
//! variadic `callback_logger_handler`, which `vsnprintf`s our message as an importer does.
#![allow(unsafe_code)]

use std::collections::HashMap;
use std::ffi::{CStr, CString, c_char};
use std::ptr::{null, null_mut};
use std::sync::{LazyLock, Mutex, OnceLock};

use fmi_sys::fmi2 as sys;

// ---------------------------------------------------------------------------------------
// The test model: the shared toy model `fmi2-toy` (x' = u - k x, y = g x + v), whose crate
// root is the one `export_model_exchange_and_cosim!` line: its 44 `fmi2*` shims are called
// here in-process.
// ---------------------------------------------------------------------------------------

use fmi2_toy::vr::{G, HOLD, K, MODE, N, U, Y};
use fmi2_toy::{DISCARD_INPUT, PANIC_INPUT, TOY};
// The shims, as an FMU crate exports them.
use fmi2_toy::{
    fmi2_cancel_step, fmi2_de_serialize_fmu_state, fmi2_do_step, fmi2_enter_initialization_mode,
    fmi2_exit_initialization_mode, fmi2_free_fmu_state, fmi2_free_instance, fmi2_get_boolean,
    fmi2_get_boolean_status, fmi2_get_directional_derivative, fmi2_get_fmu_state, fmi2_get_integer,
    fmi2_get_integer_status, fmi2_get_real, fmi2_get_real_output_derivatives, fmi2_get_real_status,
    fmi2_get_status, fmi2_get_string, fmi2_get_string_status, fmi2_get_types_platform,
    fmi2_get_version, fmi2_instantiate, fmi2_reset, fmi2_serialize_fmu_state,
    fmi2_serialized_fmu_state_size, fmi2_set_boolean, fmi2_set_debug_logging, fmi2_set_fmu_state,
    fmi2_set_integer, fmi2_set_real, fmi2_set_real_input_derivatives, fmi2_set_string,
    fmi2_setup_experiment, fmi2_terminate,
};
// The 10 Model Exchange shims.
use fmi2_toy::{
    fmi2_completed_integrator_step, fmi2_enter_continuous_time_mode, fmi2_enter_event_mode,
    fmi2_get_continuous_states, fmi2_get_derivatives, fmi2_get_event_indicators,
    fmi2_get_nominals_of_continuous_states, fmi2_new_discrete_states, fmi2_set_continuous_states,
    fmi2_set_time,
};

// ---------------------------------------------------------------------------------------
// Every exported signature equals the official one (a mismatch is a type error, E0308).
// ---------------------------------------------------------------------------------------

const _: sys::fmi2GetTypesPlatformTYPE = Some(fmi2_get_types_platform);
const _: sys::fmi2GetVersionTYPE = Some(fmi2_get_version);
const _: sys::fmi2SetDebugLoggingTYPE = Some(fmi2_set_debug_logging);
const _: sys::fmi2FreeInstanceTYPE = Some(fmi2_free_instance);
const _: sys::fmi2SetupExperimentTYPE = Some(fmi2_setup_experiment);
const _: sys::fmi2EnterInitializationModeTYPE = Some(fmi2_enter_initialization_mode);
const _: sys::fmi2ExitInitializationModeTYPE = Some(fmi2_exit_initialization_mode);
const _: sys::fmi2TerminateTYPE = Some(fmi2_terminate);
const _: sys::fmi2ResetTYPE = Some(fmi2_reset);
const _: sys::fmi2GetRealTYPE = Some(fmi2_get_real);
const _: sys::fmi2GetIntegerTYPE = Some(fmi2_get_integer);
const _: sys::fmi2GetBooleanTYPE = Some(fmi2_get_boolean);
const _: sys::fmi2GetStringTYPE = Some(fmi2_get_string);
const _: sys::fmi2SetRealTYPE = Some(fmi2_set_real);
const _: sys::fmi2SetIntegerTYPE = Some(fmi2_set_integer);
const _: sys::fmi2SetBooleanTYPE = Some(fmi2_set_boolean);
const _: sys::fmi2SetStringTYPE = Some(fmi2_set_string);
const _: sys::fmi2GetFMUstateTYPE = Some(fmi2_get_fmu_state);
const _: sys::fmi2SetFMUstateTYPE = Some(fmi2_set_fmu_state);
const _: sys::fmi2FreeFMUstateTYPE = Some(fmi2_free_fmu_state);
const _: sys::fmi2SerializedFMUstateSizeTYPE = Some(fmi2_serialized_fmu_state_size);
const _: sys::fmi2SerializeFMUstateTYPE = Some(fmi2_serialize_fmu_state);
const _: sys::fmi2DeSerializeFMUstateTYPE = Some(fmi2_de_serialize_fmu_state);
const _: sys::fmi2GetDirectionalDerivativeTYPE = Some(fmi2_get_directional_derivative);
const _: sys::fmi2SetRealInputDerivativesTYPE = Some(fmi2_set_real_input_derivatives);
const _: sys::fmi2GetRealOutputDerivativesTYPE = Some(fmi2_get_real_output_derivatives);
const _: sys::fmi2DoStepTYPE = Some(fmi2_do_step);
const _: sys::fmi2CancelStepTYPE = Some(fmi2_cancel_step);
const _: sys::fmi2GetStatusTYPE = Some(fmi2_get_status);
const _: sys::fmi2GetRealStatusTYPE = Some(fmi2_get_real_status);
const _: sys::fmi2GetIntegerStatusTYPE = Some(fmi2_get_integer_status);
const _: sys::fmi2GetBooleanStatusTYPE = Some(fmi2_get_boolean_status);
const _: sys::fmi2GetStringStatusTYPE = Some(fmi2_get_string_status);
// Model Exchange (FMI 2.0.4 §3.2). `fmi2NewDiscreteStates` takes our own `#[repr(C)]`
// `fmi2EventInfo`: its signature is checked with that type substituted, and the struct's
// layout and field types against the official one below.
const _: sys::fmi2EnterEventModeTYPE = Some(fmi2_enter_event_mode);
const _: sys::fmi2EnterContinuousTimeModeTYPE = Some(fmi2_enter_continuous_time_mode);
const _: sys::fmi2CompletedIntegratorStepTYPE = Some(fmi2_completed_integrator_step);
const _: sys::fmi2SetTimeTYPE = Some(fmi2_set_time);
const _: sys::fmi2SetContinuousStatesTYPE = Some(fmi2_set_continuous_states);
const _: sys::fmi2GetDerivativesTYPE = Some(fmi2_get_derivatives);
const _: sys::fmi2GetEventIndicatorsTYPE = Some(fmi2_get_event_indicators);
const _: sys::fmi2GetContinuousStatesTYPE = Some(fmi2_get_continuous_states);
const _: sys::fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2_get_nominals_of_continuous_states);
const _: unsafe extern "C" fn(
    sys::fmi2Component,
    *mut fmi2_export::ffi::fmi2EventInfo,
) -> sys::fmi2Status = fmi2_new_discrete_states;

const _: () = {
    use std::mem::{align_of, offset_of, size_of};
    type Ours = fmi2_export::ffi::fmi2EventInfo;
    type Theirs = sys::fmi2EventInfo;
    assert!(size_of::<Ours>() == size_of::<Theirs>());
    assert!(align_of::<Ours>() == align_of::<Theirs>());
    assert!(
        offset_of!(Ours, newDiscreteStatesNeeded) == offset_of!(Theirs, newDiscreteStatesNeeded)
    );
    assert!(offset_of!(Ours, terminateSimulation) == offset_of!(Theirs, terminateSimulation));
    assert!(
        offset_of!(Ours, nominalsOfContinuousStatesChanged)
            == offset_of!(Theirs, nominalsOfContinuousStatesChanged)
    );
    assert!(
        offset_of!(Ours, valuesOfContinuousStatesChanged)
            == offset_of!(Theirs, valuesOfContinuousStatesChanged)
    );
    assert!(offset_of!(Ours, nextEventTimeDefined) == offset_of!(Theirs, nextEventTimeDefined));
    assert!(offset_of!(Ours, nextEventTime) == offset_of!(Theirs, nextEventTime));
};

/// `fmi2EventInfo`'s field types are the official ones (a mismatch fails to compile).
#[allow(dead_code)]
fn event_info_field_types(o: fmi2_export::ffi::fmi2EventInfo) -> sys::fmi2EventInfo {
    sys::fmi2EventInfo {
        newDiscreteStatesNeeded: o.newDiscreteStatesNeeded,
        terminateSimulation: o.terminateSimulation,
        nominalsOfContinuousStatesChanged: o.nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged: o.valuesOfContinuousStatesChanged,
        nextEventTimeDefined: o.nextEventTimeDefined,
        nextEventTime: o.nextEventTime,
    }
}

/// `fmi2Instantiate` takes our own `#[repr(C)]` callback struct: its signature is checked
/// with that one type substituted, and the struct's layout and field types against the
/// official one.
const _: unsafe extern "C" fn(
    sys::fmi2String,
    sys::fmi2Type,
    sys::fmi2String,
    sys::fmi2String,
    *const fmi2_export::ffi::fmi2CallbackFunctions,
    sys::fmi2Boolean,
    sys::fmi2Boolean,
) -> sys::fmi2Component = fmi2_instantiate;

const _: () = {
    use std::mem::{align_of, offset_of, size_of};
    type Ours = fmi2_export::ffi::fmi2CallbackFunctions;
    type Theirs = sys::fmi2CallbackFunctions;
    assert!(size_of::<Ours>() == size_of::<Theirs>());
    assert!(align_of::<Ours>() == align_of::<Theirs>());
    assert!(offset_of!(Ours, logger) == offset_of!(Theirs, logger));
    assert!(offset_of!(Ours, allocateMemory) == offset_of!(Theirs, allocateMemory));
    assert!(offset_of!(Ours, freeMemory) == offset_of!(Theirs, freeMemory));
    assert!(offset_of!(Ours, stepFinished) == offset_of!(Theirs, stepFinished));
    assert!(offset_of!(Ours, componentEnvironment) == offset_of!(Theirs, componentEnvironment));
};

/// The callback struct's field types are the official ones (a mismatch fails to compile).
#[allow(dead_code)]
fn callback_field_types(o: fmi2_export::ffi::fmi2CallbackFunctions) -> sys::fmi2CallbackFunctions {
    sys::fmi2CallbackFunctions {
        logger: o.logger,
        allocateMemory: o.allocateMemory,
        freeMemory: o.freeMemory,
        stepFinished: o.stepFinished,
        componentEnvironment: o.componentEnvironment,
    }
}

// ---------------------------------------------------------------------------------------
// Log capture: fmi-sys's C logger formats with vsnprintf and forwards to the `log` crate.
// ---------------------------------------------------------------------------------------

struct Capture;
/// Messages per instance name (the logger's target).
type Log = HashMap<String, Vec<String>>;
static MESSAGES: OnceLock<Mutex<Log>> = OnceLock::new();

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        let map = MESSAGES.get_or_init(Default::default);
        map.lock()
            .unwrap()
            .entry(record.target().to_string())
            .or_default()
            .push(record.args().to_string());
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

fn messages(instance: &str) -> Vec<String> {
    let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
    MESSAGES
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .get(instance)
        .cloned()
        .unwrap_or_default()
}

fn last_message(instance: &str) -> String {
    messages(instance).pop().unwrap_or_default()
}

fn callbacks() -> fmi2_export::ffi::fmi2CallbackFunctions {
    let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
    fmi2_export::ffi::fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// The toy's GUID.
static GUID: LazyLock<CString> = LazyLock::new(|| CString::new(TOY.guid).unwrap());
const OK: u32 = sys::fmi2Status_fmi2OK;
const DISCARD: u32 = sys::fmi2Status_fmi2Discard;
const ERROR: u32 = sys::fmi2Status_fmi2Error;

/// An instance, freed on drop.
struct Inst {
    c: sys::fmi2Component,
    name: String,
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: `c` came from fmi2Instantiate and is freed once.
        unsafe { fmi2_free_instance(self.c) };
    }
}

fn instantiate_with(name: &str, logging_on: bool) -> Inst {
    let cb = callbacks();
    let cname = CString::new(name).unwrap();
    // SAFETY: valid strings and callback struct.
    let c = unsafe {
        fmi2_instantiate(
            cname.as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            GUID.as_ptr(),
            c"file:///tmp/x%20y/resources".as_ptr(),
            &cb,
            0,
            i32::from(logging_on),
        )
    };
    assert!(!c.is_null(), "{name}: {:?}", messages(name));
    Inst {
        c,
        name: name.to_string(),
    }
}

fn instantiate(name: &str) -> Inst {
    instantiate_with(name, false)
}

impl Inst {
    fn setup(&self, stop: Option<f64>) -> u32 {
        // SAFETY: live instance.
        unsafe {
            fmi2_setup_experiment(
                self.c,
                0,
                0.0,
                0.0,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    fn enter(&self) -> u32 {
        // SAFETY: live instance.
        unsafe { fmi2_enter_initialization_mode(self.c) }
    }
    fn exit(&self) -> u32 {
        // SAFETY: live instance.
        unsafe { fmi2_exit_initialization_mode(self.c) }
    }
    fn init(&self, stop: Option<f64>) {
        assert_eq!(self.setup(stop), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK, "{:?}", messages(&self.name));
    }
    fn set_real(&self, vr: &[u32], v: &[f64]) -> u32 {
        assert_eq!(vr.len(), v.len());
        // SAFETY: arrays of vr.len() elements.
        unsafe { fmi2_set_real(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    fn get_real(&self, vr: &[u32]) -> Result<Vec<f64>, u32> {
        let mut out = vec![f64::NAN; vr.len()];
        // SAFETY: arrays of vr.len() elements.
        let s = unsafe { fmi2_get_real(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        if s == OK { Ok(out) } else { Err(s) }
    }
    fn set_integer(&self, vr: &[u32], v: &[i32]) -> u32 {
        // SAFETY: arrays of vr.len() elements.
        unsafe { fmi2_set_integer(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    fn get_integer(&self, vr: &[u32]) -> Result<Vec<i32>, u32> {
        let mut out = vec![0; vr.len()];
        // SAFETY: arrays of vr.len() elements.
        let s = unsafe { fmi2_get_integer(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        if s == OK { Ok(out) } else { Err(s) }
    }
    fn step(&self, t: f64, h: f64) -> u32 {
        // SAFETY: live instance.
        unsafe { fmi2_do_step(self.c, t, h, 1) }
    }
    fn reset(&self) -> u32 {
        // SAFETY: live instance.
        unsafe { fmi2_reset(self.c) }
    }
    fn terminate(&self) -> u32 {
        // SAFETY: live instance.
        unsafe { fmi2_terminate(self.c) }
    }
    fn y(&self) -> f64 {
        self.get_real(&[Y]).expect("get y")[0]
    }
    fn get_state(&self) -> sys::fmi2FMUstate {
        let mut s: sys::fmi2FMUstate = null_mut();
        // SAFETY: valid out pointer.
        assert_eq!(unsafe { fmi2_get_fmu_state(self.c, &mut s) }, OK);
        s
    }
    fn serialize(&self, s: sys::fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        // SAFETY: valid out pointer.
        assert_eq!(
            unsafe { fmi2_serialized_fmu_state_size(self.c, s, &mut size) },
            OK
        );
        let mut bytes = vec![0u8; size];
        // SAFETY: buffer of `size` bytes.
        let st = unsafe { fmi2_serialize_fmu_state(self.c, s, bytes.as_mut_ptr().cast(), size) };
        assert_eq!(st, OK);
        bytes
    }
    fn deserialize(&self, bytes: &[u8]) -> Result<sys::fmi2FMUstate, u32> {
        let mut s: sys::fmi2FMUstate = null_mut();
        // SAFETY: buffer of bytes.len() bytes, valid out pointer.
        let st = unsafe {
            fmi2_de_serialize_fmu_state(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s)
        };
        if st == OK { Ok(s) } else { Err(st) }
    }
}

// ---------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------

#[test]
fn platform_and_version() {
    // SAFETY: static strings.
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2_get_types_platform()), c"default");
        assert_eq!(CStr::from_ptr(fmi2_get_version()), c"2.0");
    }
}

#[test]
fn instantiate_rejects_bad_arguments() {
    let cb = callbacks();
    let no_logger = fmi2_export::ffi::fmi2CallbackFunctions { logger: None, ..cb };
    let cs = sys::fmi2Type_fmi2CoSimulation;
    let uri = c"file:///tmp".as_ptr();
    // SAFETY: every pointer is NULL or a valid string/struct.
    unsafe {
        assert!(fmi2_instantiate(c"a".as_ptr(), cs, GUID.as_ptr(), uri, null(), 0, 0).is_null());
        assert!(
            fmi2_instantiate(c"a".as_ptr(), cs, GUID.as_ptr(), uri, &no_logger, 0, 0).is_null()
        );

        assert!(
            fmi2_instantiate(
                c"bad-guid".as_ptr(),
                cs,
                c"{other}".as_ptr(),
                uri,
                &cb,
                0,
                0
            )
            .is_null()
        );
        assert!(last_message("bad-guid").contains("GUID \"{other}\" does not match"));
        assert!(fmi2_instantiate(c"null-guid".as_ptr(), cs, null(), uri, &cb, 0, 0).is_null());
        assert!(last_message("null-guid").contains("fmuGUID is NULL"));

        // The toy declares Model Exchange: fmi2ModelExchange is accepted (the refusal of a
        // Co-Simulation-only FMU is the conformance oracle's, on the new-fmu template's
        // self-test and integration-tests' bad-input table); another fmuType is not.
        let me = sys::fmi2Type_fmi2ModelExchange;
        let c = fmi2_instantiate(c"me".as_ptr(), me, GUID.as_ptr(), uri, &cb, 0, 0);
        assert!(!c.is_null(), "{}", last_message("me"));
        fmi2_free_instance(c);
        assert!(fmi2_instantiate(c"seven".as_ptr(), 7, GUID.as_ptr(), uri, &cb, 0, 0).is_null());
        assert!(!last_message("seven").is_empty());

        assert!(fmi2_instantiate(null(), cs, GUID.as_ptr(), uri, &cb, 0, 0).is_null());
        assert!(fmi2_instantiate(c"".as_ptr(), cs, GUID.as_ptr(), uri, &cb, 0, 0).is_null());
        assert!(
            last_message("Toy (unnamed instance)").contains("instanceName must be a non-empty")
        );
    }
}

#[test]
fn instantiate_accepts_resource_uri_forms_and_copies_callbacks() {
    for (i, uri) in [
        null(),
        c"file:///tmp/a%20b/resources".as_ptr(),
        c"file:///tmp/a b/resources/".as_ptr(),
        c"file:/tmp/resources".as_ptr(),
        c"file://localhost/tmp/resources/".as_ptr(),
        c"not a uri".as_ptr(),
    ]
    .into_iter()
    .enumerate()
    {
        let name = CString::new(format!("uri-{i}")).unwrap();
        let c = {
            // The callback struct lives on this block's stack only (as in fmusim).
            let cb = callbacks();
            // SAFETY: valid strings and struct.
            unsafe {
                fmi2_instantiate(
                    name.as_ptr(),
                    sys::fmi2Type_fmi2CoSimulation,
                    GUID.as_ptr(),
                    uri,
                    &cb,
                    0,
                    1,
                )
            }
        };
        assert!(!c.is_null(), "uri {i}");
        let inst = Inst {
            c,
            name: name.to_str().unwrap().into(),
        };
        inst.init(None);
        assert_eq!(inst.step(0.0, 0.1), OK);
    }
    assert!(
        messages("uri-5")
            .iter()
            .any(|m| m.contains("ignoring fmuResourceLocation"))
    );
    assert!(
        messages("uri-1")
            .iter()
            .any(|m| m.contains("resources: /tmp/a b/resources"))
    );
}

#[test]
fn start_values_from_the_table() {
    let inst = instantiate("starts");
    assert_eq!(inst.enter(), OK);
    assert_eq!(inst.get_real(&[U, K, G]).unwrap(), vec![0.0, 2.0, 1.0]);
    assert_eq!(inst.get_integer(&[N, MODE]).unwrap(), vec![3, 1]);
    let mut b = [7];
    // SAFETY: arrays of one element.
    assert_eq!(
        unsafe { fmi2_get_boolean(inst.c, [HOLD].as_ptr(), 1, b.as_mut_ptr()) },
        OK
    );
    assert_eq!(b, [0]);
}

#[test]
fn nvr_zero_is_ok_with_null_arrays_and_null_arrays_are_errors_otherwise() {
    let inst = instantiate("nulls");
    inst.init(None);
    // SAFETY: NULL arrays with nvr = 0 are legal; with nvr > 0 they must be rejected.
    unsafe {
        assert_eq!(fmi2_get_real(inst.c, null(), 0, null_mut()), OK);
        assert_eq!(fmi2_set_real(inst.c, null(), 0, null()), OK);
        assert_eq!(fmi2_get_string(inst.c, null(), 0, null_mut()), OK);
        assert_eq!(fmi2_set_boolean(inst.c, null(), 0, null()), OK);
        assert_eq!(fmi2_get_real(inst.c, [Y].as_ptr(), 1, null_mut()), ERROR);
    }
    assert!(last_message("nulls").contains("fmi2GetReal: value is NULL but nvr = 1"));
    // Every error moves the instance to the Error state; Reset recovers it.
    assert_eq!(inst.step(0.0, 0.1), ERROR);
    assert!(last_message("nulls").contains("fmi2DoStep: illegal call sequence (state Error)"));
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    // SAFETY: NULL vr array with nvr = 1.
    assert_eq!(
        unsafe { fmi2_set_real(inst.c, null(), 1, [1.0].as_ptr()) },
        ERROR
    );
    assert!(last_message("nulls").contains("fmi2SetReal: vr is NULL but nvr = 1"));
}

#[test]
fn null_instance_is_an_error_and_free_null_is_a_no_op() {
    // SAFETY: NULL handles are checked.
    unsafe {
        assert_eq!(fmi2_do_step(null_mut(), 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2_get_real(null_mut(), null(), 0, null_mut()), ERROR);
        assert_eq!(fmi2_reset(null_mut()), ERROR);
        fmi2_free_instance(null_mut());
    }
    // A pointer that is not an instance of this FMU is rejected by its tag.
    let mut not_an_instance = [0u64; 64];
    // SAFETY: readable memory that does not carry the instance tag.
    assert_eq!(
        unsafe { fmi2_terminate(not_an_instance.as_mut_ptr().cast()) },
        ERROR
    );
}

#[test]
fn unknown_references_and_wrong_types_name_the_reference() {
    let inst = instantiate("vrs");
    assert_eq!(inst.set_real(&[99], &[1.0]), ERROR);
    assert!(last_message("vrs").contains("fmi2SetReal: unknown value reference 99"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_real(&[N], &[1.0]), ERROR);
    assert!(
        last_message("vrs").contains("value reference 10 is the Integer variable 'n', not a Real")
    );
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    assert_eq!(inst.get_integer(&[Y]), Err(ERROR));
    assert!(
        last_message("vrs").contains("fmi2GetInteger: value reference 2 is the Real variable 'y'")
    );
}

#[test]
fn permissions_follow_causality_variability_and_initial() {
    let inst = instantiate("perm");
    // Instantiated: parameters and inputs may be set; outputs never.
    assert_eq!(inst.set_real(&[K, U, G], &[3.0, 1.0, 2.0]), OK);
    assert_eq!(inst.set_real(&[Y], &[1.0]), ERROR);
    assert!(
        last_message("perm")
            .contains("cannot set 'y' (vr 2) in state Instantiated: an output cannot be set")
    );
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    // StepComplete: fixed parameters are frozen, tunable ones and inputs are not.
    assert_eq!(inst.set_real(&[U], &[1.0]), OK);
    assert_eq!(inst.set_real(&[G], &[4.0]), OK);
    assert_eq!(inst.set_real(&[K], &[3.0]), ERROR);
    assert!(last_message("perm").contains("a fixed parameter cannot be set after initialization"));
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    assert_eq!(inst.set_integer(&[N], &[2]), ERROR);
    assert!(last_message("perm").contains("'n' (vr 10)"));
}

#[test]
fn rejected_values_store_nothing() {
    let inst = instantiate("values");
    for (vr, v, why) in [
        (K, f64::NAN, "not a finite number"),
        (K, f64::INFINITY, "not a finite number"),
        (K, -1.0, "below min = 0.0"),
        (K, 101.0, "above max = 100.0"),
    ] {
        // The valid first value of the same call must not be stored either.
        assert_eq!(inst.set_real(&[U, vr], &[5.0, v]), ERROR);
        assert!(last_message("values").contains(why), "{why}");
        assert_eq!(inst.reset(), OK);
        assert_eq!(inst.enter(), OK);
        assert_eq!(inst.get_real(&[U, K]).unwrap(), vec![0.0, 2.0]);
        assert_eq!(inst.reset(), OK);
    }
    // The model's own check runs in the validation pass too.
    assert_eq!(inst.set_real(&[U, G], &[5.0, 7.0]), ERROR);
    assert!(last_message("values").contains("'g' (vr 4) = 7.0 rejected: g must not be 7"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.enter(), OK);
    assert_eq!(inst.get_real(&[U, G]).unwrap(), vec![0.0, 1.0]);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_integer(&[N], &[6]), ERROR);
    assert!(last_message("values").contains("above max = 5"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_integer(&[MODE], &[3]), ERROR);
    assert!(last_message("values").contains("not an item of Mode (1 = a, 2 = b)"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_integer(&[MODE], &[2]), OK);
}

#[test]
fn illegal_call_sequences() {
    let inst = instantiate("seq");
    // GetReal in Instantiated, DoStep before initialization, Terminate before init.
    assert_eq!(inst.get_real(&[Y]), Err(ERROR));
    assert!(
        last_message("seq").contains("fmi2GetReal: illegal call sequence (state Instantiated)")
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.step(0.0, 0.1), ERROR);
    assert!(last_message("seq").contains("fmi2DoStep: illegal call sequence (state Instantiated)"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.exit(), ERROR);
    assert_eq!(inst.reset(), OK);
    inst.init(Some(1.0));
    assert_eq!(inst.setup(None), ERROR);
    assert!(
        last_message("seq")
            .contains("fmi2SetupExperiment: illegal call sequence (state StepComplete)")
    );
    assert_eq!(inst.reset(), OK);
    inst.init(Some(1.0));
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.step(0.0, 0.1), ERROR);
    assert!(last_message("seq").contains("fmi2DoStep: illegal call sequence (state Terminated)"));
    // SAFETY: live instance; CancelStep is never legal (no asynchronous steps).
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    assert_eq!(unsafe { fmi2_cancel_step(inst.c) }, ERROR);
}

#[test]
fn do_step_checks_time() {
    let inst = instantiate("time");
    inst.init(Some(1.0));
    assert_eq!(inst.step(0.0, 0.0), ERROR);
    assert!(last_message("time").contains("communicationStepSize = 0.0 must be finite and > 0"));
    assert_eq!(inst.reset(), OK);
    inst.init(Some(1.0));
    assert_eq!(inst.step(0.0, 0.25), OK);
    assert_eq!(inst.step(0.2, 0.25), ERROR);
    assert!(last_message("time").contains("currentCommunicationPoint = 0.2 but expected 0.25"));
    assert_eq!(inst.reset(), OK);
    inst.init(Some(1.0));
    // Round-off in the master's time is tolerated and the master's time adopted.
    assert_eq!(inst.step(0.0, 0.1), OK);
    assert_eq!(inst.step(0.1 + 1e-12, 0.8999999999999999), OK);
    assert_eq!(inst.step(1.0, 0.1), ERROR);
    assert!(last_message("time").contains("past stopTime = 1.0"));
    // Without a stop time any horizon is fine.
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    assert_eq!(inst.step(0.0, 5.0), OK);
    assert_eq!(inst.step(5.0, 1e6), OK);
}

#[test]
fn step_sizes_are_free_and_time_does_not_accumulate() {
    let inst = instantiate("vstep");
    inst.init(Some(1.0));
    let mut t = 0.0;
    for h in [0.1, 0.013, 0.25, 1e-6, 0.5] {
        assert_eq!(inst.step(t, h), OK);
        t += h;
    }
    let mut lst = 0.0;
    // SAFETY: valid out pointer.
    assert_eq!(
        unsafe {
            fmi2_get_real_status(inst.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut lst)
        },
        OK
    );
    assert_eq!(lst, (((((0.0 + 0.1) + 0.013) + 0.25) + 1e-6) + 0.5));
}

#[test]
fn discarded_step_reports_terminated_and_last_successful_time() {
    let inst = instantiate("discard");
    inst.init(None);
    assert_eq!(inst.set_real(&[U], &[1.0]), OK);
    assert_eq!(inst.step(0.0, 0.5), OK);
    let y = inst.y();
    assert_eq!(inst.set_real(&[U], &[DISCARD_INPUT]), OK);
    assert_eq!(inst.step(0.5, 0.5), DISCARD);
    assert!(last_message("discard").contains("state would diverge"));
    let (mut lst, mut term) = (f64::NAN, 0);
    // SAFETY: valid out pointers.
    unsafe {
        assert_eq!(
            fmi2_get_real_status(inst.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut lst),
            OK
        );
        assert_eq!(
            fmi2_get_boolean_status(inst.c, sys::fmi2StatusKind_fmi2Terminated, &mut term),
            OK
        );
    }
    assert_eq!((lst, term), (0.5, 1));
    // The last good values stay readable; only Terminate (or Reset) may follow.
    assert_eq!(inst.y(), y);
    assert_eq!(inst.step(0.5, 0.5), ERROR);
    assert!(last_message("discard").contains("illegal call sequence (state StepFailed)"));
}

#[test]
fn panicking_model_poisons_the_instance_until_reset() {
    let inst = instantiate("panic");
    inst.init(None);
    assert_eq!(inst.set_real(&[U], &[PANIC_INPUT]), OK);
    assert_eq!(inst.step(0.0, 0.1), ERROR);
    let m = last_message("panic");
    assert!(
        m.contains("fmi2DoStep: internal error (panic: deliberate test panic with 100% certainty)"),
        "{m}"
    );
    assert_eq!(inst.get_real(&[Y]), Err(ERROR));
    assert!(last_message("panic").contains("unusable after an internal error"));
    assert_eq!(inst.reset(), OK);
    inst.init(None);
    assert_eq!(inst.set_real(&[U], &[1.0]), OK);
    assert_eq!(inst.step(0.0, 0.1), OK);
}

#[test]
fn reset_restores_start_values_and_rerun_is_identical() {
    let inst = instantiate("reset");
    let run = || {
        assert_eq!(inst.set_real(&[K], &[3.0]), OK);
        inst.init(Some(1.0));
        let mut ys = vec![];
        for k in 0..10 {
            assert_eq!(inst.set_real(&[U], &[f64::from(k)]), OK);
            assert_eq!(inst.step(f64::from(k) * 0.1, 0.1), OK);
            ys.push(inst.y());
        }
        ys
    };
    let a = run();
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.enter(), OK);
    assert_eq!(
        inst.get_real(&[U, K]).unwrap(),
        vec![0.0, 2.0],
        "start values after reset"
    );
    assert_eq!(inst.reset(), OK);
    let b = run();
    assert_eq!(
        a.iter().map(|y| y.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|y| y.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn fmu_state_round_trip_in_memory_and_serialized() {
    let inst = instantiate("state");
    inst.init(Some(10.0));
    assert_eq!(inst.set_real(&[U], &[1.0]), OK);
    assert_eq!(inst.step(0.0, 0.5), OK);
    let s = inst.get_state();
    let bytes = inst.serialize(s);
    let go_on = |inst: &Inst| {
        let mut ys = vec![];
        for k in 0..5 {
            assert_eq!(inst.set_real(&[U], &[f64::from(k)]), OK);
            assert_eq!(inst.step(0.5 + f64::from(k) * 0.5, 0.5), OK);
            ys.push(inst.y().to_bits());
        }
        ys
    };
    let first = go_on(&inst);
    // SAFETY: `s` is a live state of this instance.
    assert_eq!(unsafe { fmi2_set_fmu_state(inst.c, s) }, OK);
    assert_eq!(go_on(&inst), first);

    // Serialized bytes restore in another instance, even one not yet initialized: the
    // lifecycle state is part of the FMU state.
    let other = instantiate("state-other");
    let s2 = other.deserialize(&bytes).unwrap();
    // SAFETY: `s2` is a live state of `other`.
    assert_eq!(unsafe { fmi2_set_fmu_state(other.c, s2) }, OK);
    assert_eq!(go_on(&other), first);

    // GetFMUstate with an existing state overwrites it in place.
    let mut s_again = s;
    // SAFETY: valid pointer to a live state of this instance.
    assert_eq!(unsafe { fmi2_get_fmu_state(inst.c, &mut s_again) }, OK);
    assert_eq!(s_again, s);

    let mut s = s;
    // SAFETY: live state; freeing sets it to NULL; freeing NULL is a no-op.
    unsafe {
        assert_eq!(fmi2_free_fmu_state(inst.c, &mut s), OK);
        assert!(s.is_null());
        assert_eq!(fmi2_free_fmu_state(inst.c, &mut s), OK);
    }
}

#[test]
fn foreign_truncated_or_corrupted_state_bytes_are_rejected() {
    let inst = instantiate("bytes");
    inst.init(None);
    let s = inst.get_state();
    let good = inst.serialize(s);
    assert!(inst.deserialize(&good).is_ok());
    // The header starts with the layer's magic (no model's name) and the format version.
    assert_eq!(good[..8], fmi2_export::fmu_state::MAGIC);
    assert_eq!(&good[..8], b"FMI2STAT");
    assert_eq!(
        good[8..12],
        fmi2_export::fmu_state::FORMAT_VERSION.to_le_bytes()
    );
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (vec![], "too short"),
        (good[..good.len() - 1].to_vec(), "header announces"),
        (good[..20].to_vec(), "too short"),
        (
            b"this is not an FMU state at all, just some text".to_vec(),
            "wrong magic",
        ),
    ];
    let mut flipped = good.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x40;
    cases.push((flipped, "checksum mismatch"));
    let mut version = good.clone();
    version[8] = 9;
    cases.push((version, "format version 9 is not supported"));
    let mut guid = good.clone();
    guid[12] ^= 1;
    cases.push((guid, "belongs to another FMU"));
    let mut longer = good.clone();
    longer.push(0);
    cases.push((longer, "header announces"));
    for (bytes, why) in cases {
        assert_eq!(inst.deserialize(&bytes), Err(ERROR), "{why}");
        assert!(
            last_message("bytes").contains(why),
            "{why}: {}",
            last_message("bytes")
        );
        assert_eq!(inst.reset(), OK);
    }
    // Unknown FMU-state pointers are rejected without being dereferenced.
    let mut fake = [0u8; 64];
    // SAFETY: the pointer is only compared, never read.
    assert_eq!(
        unsafe { fmi2_set_fmu_state(inst.c, fake.as_mut_ptr().cast()) },
        ERROR
    );
    assert!(last_message("bytes").contains("is not a live FMU state of this instance"));
    // A wrong size for Serialize is an error, not an overflow.
    assert_eq!(inst.reset(), OK);
    let mut small = vec![0u8; 4];
    // SAFETY: buffer of 4 bytes, announced as 4.
    assert_eq!(
        unsafe { fmi2_serialize_fmu_state(inst.c, s, small.as_mut_ptr().cast(), 4) },
        ERROR
    );
}

#[test]
fn debug_logging_categories() {
    let inst = instantiate_with("logcat", false);
    let cats = [c"logEvents".as_ptr(), c"logNope".as_ptr()];
    // SAFETY: arrays of the given lengths.
    unsafe {
        assert_eq!(fmi2_set_debug_logging(inst.c, 1, 2, cats.as_ptr()), ERROR);
        assert!(last_message("logcat").contains(
            "unknown log category \"logNope\"; valid categories are: logEvents, logStatusWarning"
        ));
        assert_eq!(inst.reset(), OK);
        let before = messages("logcat").len();
        inst.init(None);
        assert_eq!(messages("logcat").len(), before, "logging is off");
        assert_eq!(inst.reset(), OK);
        assert_eq!(fmi2_set_debug_logging(inst.c, 1, 1, cats.as_ptr()), OK);
        inst.init(None);
        assert!(last_message("logcat").contains("fmi2ExitInitializationMode"));
        assert_eq!(fmi2_set_debug_logging(inst.c, 0, 0, null()), OK);
        assert_eq!(fmi2_set_debug_logging(inst.c, 1, 1, null()), ERROR);
    }
}

#[test]
fn percent_signs_reach_the_logger_verbatim() {
    // The panic message contains "100%": formatted by vsnprintf it must come out unchanged.
    let inst = instantiate("percent");
    inst.init(None);
    assert_eq!(inst.set_real(&[U], &[PANIC_INPUT]), OK);
    assert_eq!(inst.step(0.0, 0.1), ERROR);
    assert!(last_message("percent").contains("with 100% certainty"));
}

#[test]
fn unsupported_optional_functions_return_error() {
    let inst = instantiate("unsupported");
    inst.init(None);
    // SAFETY: live instance; the unused array arguments may be NULL.
    unsafe {
        assert_eq!(
            fmi2_get_directional_derivative(inst.c, null(), 0, null(), 0, null(), null_mut()),
            ERROR
        );
        assert!(last_message("unsupported").contains("providesDirectionalDerivative"));
        assert_eq!(inst.reset(), OK);
        inst.init(None);
        assert_eq!(
            fmi2_set_real_input_derivatives(inst.c, null(), 0, null(), null()),
            ERROR
        );
        assert_eq!(inst.reset(), OK);
        inst.init(None);
        let mut st = 0;
        assert_eq!(
            fmi2_get_status(inst.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut st),
            DISCARD
        );
        let mut i = 0;
        assert_eq!(fmi2_get_integer_status(inst.c, 0, &mut i), DISCARD);
        let mut s: *const c_char = null();
        assert_eq!(
            fmi2_get_string_status(inst.c, sys::fmi2StatusKind_fmi2PendingStatus, &mut s),
            DISCARD
        );
        let mut r = 0.0;
        assert_eq!(
            fmi2_get_real_status(inst.c, sys::fmi2StatusKind_fmi2Terminated, &mut r),
            DISCARD
        );
        assert_eq!(
            fmi2_get_real_status(
                inst.c,
                sys::fmi2StatusKind_fmi2LastSuccessfulTime,
                null_mut()
            ),
            ERROR
        );
    }
}

#[test]
fn cross_parameter_validation_at_exit_initialization() {
    let inst = instantiate("exit");
    assert_eq!(inst.set_real(&[K], &[0.0]), OK);
    assert_eq!(inst.setup(None), OK);
    assert_eq!(inst.enter(), OK);
    assert_eq!(inst.exit(), ERROR);
    assert!(last_message("exit").contains("fmi2ExitInitializationMode: k must be > 0"));
}

#[test]
fn many_instances_are_independent() {
    let a = instantiate("many-a");
    let b = instantiate("many-b");
    a.init(None);
    b.init(None);
    assert_eq!(a.set_real(&[U], &[1.0]), OK);
    assert_eq!(b.set_real(&[U], &[2.0]), OK);
    for k in 0..10 {
        assert_eq!(a.step(f64::from(k) * 0.1, 0.1), OK);
        assert_eq!(b.step(f64::from(k) * 0.1, 0.1), OK);
    }
    let (ya, yb) = (a.y(), b.y());
    assert!(
        ya > 0.0 && (yb - 2.0 * ya).abs() < 1e-12,
        "linear in u: {ya} {yb}"
    );
}
