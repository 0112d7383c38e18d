//! One FMU instance driven call by call through an [`Fmi2Api`], with plain Rust arguments,
//! for tests that exercise single C functions of an FMU crate (`plant-fmu/tests/
//! state_checks.rs`, `controller-fmu/tests/state_checks.rs`). Built on the wrappers of the
//! crate's raw-call module (the importer's escape hatch, `fmi2-loader`); the FMU logs through
//! the importer's C variadic logger into the thread's log ([`last_message`]). Also the documented layout of a serialized FMU state
//! (`docs/design/fmi2-export.md` §9), read independently of the code under test.

use std::ffi::CString;

use fmi2_export::ffi::{
    fmi2CoSimulation, fmi2Error, fmi2FMUstate, fmi2ModelExchange, fmi2OK, fmi2Status,
};

use crate::raw::{self, Call, Callbacks, Environment, Instance};
use crate::{Fmi2Api, Fmi2MeApi};

/// Bytes of a serialized state before the payload: magic 8, version 4, GUID hash 8, payload
/// length 8. The payload ends 8 bytes (the checksum) before the end.
pub const HEADER: usize = 28;
/// Start of the model's part in the payload: interface (1: `fmi2Type`, 0 Model Exchange, 1
/// Co-Simulation), lifecycle state (1), start time (8), stop time defined (1) and value (8),
/// tolerance defined (1) and value (8), time (8), time of the last event or completed
/// integrator step (8), last successful time (8), terminated (1) (format version 3).
pub const SIM: usize = 53;

/// Where the lifecycle state is in the payload (after the interface byte).
pub const LIFECYCLE: usize = 1;

/// The payload of `bytes` without its lifecycle byte (which any `fmi2Error` changes).
pub fn payload_but_lifecycle(bytes: &[u8]) -> Vec<u8> {
    let mut p = payload(bytes);
    p.remove(LIFECYCLE);
    p
}

/// The payload of serialized bytes (between the header and the checksum).
pub fn payload(bytes: &[u8]) -> Vec<u8> {
    bytes[HEADER..bytes.len() - 8].to_vec()
}

/// The last message the FMU logged on this thread since the previous call ("" if none).
pub fn last_message() -> String {
    crate::take_log_messages().pop().unwrap_or_default()
}

/// A live Co-Simulation (or Model Exchange: [`Direct::new_me`]) instance (logging on), freed
/// on drop. Every helper that returns a value asserts `fmi2OK` and panics with the logged
/// message otherwise.
#[derive(Debug)]
pub struct Direct<'a> {
    api: raw::Library,
    instance: Option<Instance>,
    _table: std::marker::PhantomData<&'a Fmi2Api>,
}

impl<'a> Direct<'a> {
    /// `fmi2Instantiate(name, fmi2CoSimulation, guid, NULL, …, visible = false, logging on)`.
    pub fn new(api: &'a Fmi2Api, name: &str, guid: &str) -> Direct<'a> {
        Direct::instantiate(raw::library(api, None), fmi2CoSimulation, name, guid)
    }

    /// `fmi2Instantiate(name, fmi2ModelExchange, guid, …)` of an FMU with the Model Exchange
    /// functions `me`.
    pub fn new_me(api: &'a Fmi2Api, me: Fmi2MeApi, name: &str, guid: &str) -> Direct<'a> {
        Direct::instantiate(raw::library(api, Some(me)), fmi2ModelExchange, name, guid)
    }

    fn instantiate(api: raw::Library, fmu_type: u32, name: &str, guid: &str) -> Direct<'a> {
        let name = CString::new(name).expect("instance name");
        let guid = CString::new(guid).expect("GUID");
        let callbacks = Callbacks::Struct {
            logger: true,
            memory: false,
            environment: Environment::Thread,
        };
        let instance = raw::instantiate(
            &api,
            Some(&name),
            fmu_type,
            Some(&guid),
            None,
            callbacks,
            false,
            true,
        );
        assert!(instance.is_some(), "fmi2Instantiate: {}", last_message());
        Direct {
            api,
            instance,
            _table: std::marker::PhantomData,
        }
    }

    fn i(&self) -> Option<&Instance> {
        self.instance.as_ref()
    }

    /// Asserts that the call `what` answered `fmi2OK`.
    pub fn ok(&self, what: &str, s: fmi2Status) {
        assert_eq!(s, fmi2OK, "{what}: {}", last_message());
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        raw::call(
            &self.api,
            self.i(),
            Call::SetReal {
                vr: Some(vrs),
                nvr: vrs.len(),
                value: Some(values),
            },
        )
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        raw::call(
            &self.api,
            self.i(),
            Call::SetInteger {
                vr: Some(vrs),
                nvr: vrs.len(),
                value: Some(values),
            },
        )
    }

    pub fn get_real(&self, vr: u32) -> f64 {
        let mut v = [f64::NAN];
        let s = raw::call(
            &self.api,
            self.i(),
            Call::GetReal {
                vr: Some(&[vr]),
                nvr: 1,
                value: Some(&mut v),
            },
        );
        self.ok("fmi2GetReal", s);
        v[0]
    }

    pub fn get_integer(&self, vr: u32) -> i32 {
        let mut v = [-1];
        let s = raw::call(
            &self.api,
            self.i(),
            Call::GetInteger {
                vr: Some(&[vr]),
                nvr: 1,
                value: Some(&mut v),
            },
        );
        self.ok("fmi2GetInteger", s);
        v[0]
    }

    /// `fmi2SetupExperiment` (no tolerance, start 0, no stop time), then
    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&self) {
        let s = raw::setup_experiment(&self.api, self.i(), None, 0.0, 0.0, None, 0.0);
        self.ok("fmi2SetupExperiment", s);
        let s = raw::call(&self.api, self.i(), Call::EnterInitializationMode);
        self.ok("fmi2EnterInitializationMode", s);
    }

    pub fn exit_initialization(&self) {
        let s = raw::call(&self.api, self.i(), Call::ExitInitializationMode);
        self.ok("fmi2ExitInitializationMode", s);
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`, asserted `fmi2OK`.
    pub fn step(&self, t: f64, h: f64) {
        self.ok("fmi2DoStep", self.do_step(t, h));
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)` and its status.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        raw::do_step(&self.api, self.i(), t, h, true)
    }

    /// Model Exchange: `fmi2SetTime(t)` and its status.
    pub fn set_time(&self, t: f64) -> fmi2Status {
        raw::call(&self.api, self.i(), Call::SetTime { t })
    }

    /// Model Exchange: `fmi2EnterEventMode`, asserted `fmi2OK`.
    pub fn enter_event_mode(&self) {
        let s = raw::call(&self.api, self.i(), Call::EnterEventMode);
        self.ok("fmi2EnterEventMode", s);
    }

    /// Model Exchange: `fmi2NewDiscreteStates`, asserted `fmi2OK`; the event info.
    pub fn new_discrete_states(&self) -> fmi2_loader::fmi2EventInfo {
        let mut info = fmi2_loader::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        let s = raw::call(
            &self.api,
            self.i(),
            Call::NewDiscreteStates {
                info: Some(&mut info),
            },
        );
        self.ok("fmi2NewDiscreteStates", s);
        info
    }

    /// Model Exchange: `fmi2EnterContinuousTimeMode`, asserted `fmi2OK`.
    pub fn enter_continuous_time_mode(&self) {
        let s = raw::call(&self.api, self.i(), Call::EnterContinuousTimeMode);
        self.ok("fmi2EnterContinuousTimeMode", s);
    }

    /// Model Exchange: `fmi2SetContinuousStates(x, x.len())` and its status.
    pub fn set_continuous_states(&self, x: &[f64]) -> fmi2Status {
        raw::call(
            &self.api,
            self.i(),
            Call::SetContinuousStates {
                x: Some(x),
                nx: x.len(),
            },
        )
    }

    /// Model Exchange: `fmi2GetContinuousStates` of `n` states, asserted `fmi2OK`.
    pub fn continuous_states(&self, n: usize) -> Vec<f64> {
        let mut x = vec![f64::NAN; n];
        let s = raw::call(
            &self.api,
            self.i(),
            Call::GetContinuousStates {
                x: Some(&mut x),
                nx: n,
            },
        );
        self.ok("fmi2GetContinuousStates", s);
        x
    }

    /// Model Exchange: `fmi2GetDerivatives` of `n` states, asserted `fmi2OK`.
    pub fn derivatives(&self, n: usize) -> Vec<f64> {
        let mut dx = vec![f64::NAN; n];
        let s = raw::call(
            &self.api,
            self.i(),
            Call::GetDerivatives {
                dx: Some(&mut dx),
                nx: n,
            },
        );
        self.ok("fmi2GetDerivatives", s);
        dx
    }

    /// Model Exchange: `fmi2CompletedIntegratorStep(true, …)`, asserted `fmi2OK`.
    pub fn completed_integrator_step(&self) {
        let (mut enter, mut terminate) = (0, 0);
        let s = raw::call(
            &self.api,
            self.i(),
            Call::CompletedIntegratorStep {
                no_set_prior: true,
                enter_event_mode: Some(&mut enter),
                terminate: Some(&mut terminate),
            },
        );
        self.ok("fmi2CompletedIntegratorStep", s);
    }

    /// `fmi2GetFMUstate` into a new FMU state, asserted `fmi2OK`.
    pub fn get_fmu_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        self.ok(
            "fmi2GetFMUstate",
            raw::call(
                &self.api,
                self.i(),
                Call::GetFmuState { slot: Some(&mut s) },
            ),
        );
        s
    }

    /// `fmi2SetFMUstate(s)` and its status.
    pub fn set_fmu_state(&self, s: fmi2FMUstate) -> fmi2Status {
        raw::set_fmu_state(&self.api, self.i(), s)
    }

    /// `fmi2FreeFMUstate(&s)`, asserted `fmi2OK`.
    pub fn free_fmu_state(&self, mut s: fmi2FMUstate) {
        self.ok(
            "fmi2FreeFMUstate",
            raw::call(
                &self.api,
                self.i(),
                Call::FreeFmuState { slot: Some(&mut s) },
            ),
        );
    }

    /// `fmi2GetReal` of `vrs`, asserted `fmi2OK`.
    pub fn get_reals(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = raw::call(
            &self.api,
            self.i(),
            Call::GetReal {
                vr: Some(vrs),
                nvr: vrs.len(),
                value: Some(&mut v),
            },
        );
        self.ok("fmi2GetReal", s);
        v
    }

    /// `fmi2SetDebugLogging(loggingOn = on, all categories)`, asserted `fmi2OK`.
    pub fn debug_logging(&self, on: bool) {
        let s = raw::set_debug_logging(&self.api, self.i(), on, Err(0));
        self.ok("fmi2SetDebugLogging", s);
    }

    /// The serialized bytes of the instance's current state (get, size, serialize, free).
    pub fn serialize(&self) -> Vec<u8> {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        self.ok(
            "fmi2GetFMUstate",
            raw::call(
                &self.api,
                self.i(),
                Call::GetFmuState { slot: Some(&mut s) },
            ),
        );
        let mut size = 0usize;
        self.ok(
            "fmi2SerializedFMUstateSize",
            raw::serialized_size(&self.api, self.i(), s, Some(&mut size)),
        );
        let mut bytes = vec![0u8; size];
        self.ok(
            "fmi2SerializeFMUstate",
            raw::serialize(&self.api, self.i(), s, Some(&mut bytes), size),
        );
        self.ok(
            "fmi2FreeFMUstate",
            raw::call(
                &self.api,
                self.i(),
                Call::FreeFmuState { slot: Some(&mut s) },
            ),
        );
        bytes
    }

    /// `fmi2DeSerializeFMUstate` into a new FMU state, then, on success, `fmi2SetFMUstate`
    /// and free. Returns the status and whether `*FMUstate` was written.
    pub fn restore(&self, bytes: &[u8]) -> (fmi2Status, bool) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        let status = raw::deserialize(&self.api, self.i(), Some(bytes), bytes.len(), Some(&mut s));
        let written = !s.is_null();
        if status == fmi2OK {
            self.ok(
                "fmi2SetFMUstate",
                raw::set_fmu_state(&self.api, self.i(), s),
            );
            self.ok(
                "fmi2FreeFMUstate",
                raw::call(
                    &self.api,
                    self.i(),
                    Call::FreeFmuState { slot: Some(&mut s) },
                ),
            );
        }
        (status, written)
    }

    /// Restoring the serialized state `bytes` is refused: `fmi2Error`, no `*FMUstate` written,
    /// the logged message says the state is invalid, and the instance's own state (all but the
    /// lifecycle byte, which the Error state changes) serializes as before. `what` names the
    /// case in a failure.
    pub fn assert_refuses_state(&self, bytes: &[u8], what: &str) {
        let before = self.serialize();
        let (status, written) = self.restore(bytes);
        let message = last_message();
        assert_eq!(status, fmi2Error, "{what}: {message}");
        assert!(!written, "{what}");
        assert!(
            message.starts_with("fmi2DeSerializeFMUstate: invalid serialized FMU state"),
            "{what}: {message}"
        );
        assert_eq!(
            payload_but_lifecycle(&self.serialize()),
            payload_but_lifecycle(&before),
            "{what}"
        );
    }
}

impl Drop for Direct<'_> {
    fn drop(&mut self) {
        raw::free_instance(&self.api, self.instance.take());
    }
}
