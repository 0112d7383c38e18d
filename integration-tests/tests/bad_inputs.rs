//! Bad input answers (docs/reliability.md): one table of bad inputs, each row run through the
//! shared library of the packaged archive, loaded and called with the importer `fmi2-loader`:
//! its safe `Instance` for the good calls, its raw escape hatch (`fmi2_loader::raw`, the
//! arguments as data) for the bad ones (so NULL pointers and callbacks, wrong counts, a wrong
//! GUID or Model Exchange can be passed); the logger is the importer's C variadic logger,
//! which `vsnprintf`s the message as an importer does, into this thread's log.
//!
//! For every row and FMU: the answer (status, or NULL / an instance from `fmi2Instantiate`),
//! the logged message (a substring, at the level of the status), nothing stored by a rejected
//! call (the listed variables read back equal those of a twin instance that got the same setup
//! but not the call), the state afterwards (`fmi2CancelStep`, never legal, logs the state it
//! was called in; in Error the functions legal there work and the others are refused), and
//! that `fmi2Reset` recovers the instance for a normal run. The Model Exchange rows run on an
//! instance instantiated with `fmi2ModelExchange` (the archives are ME+CS): their state is
//! probed with an ME call the state does not allow, and the recovery is an ME master's run.
//!
//! The table of docs/reliability.md between `<!-- bad-inputs:begin -->` and
//! `<!-- bad-inputs:end -->` is rendered from [`cases`]; `UPDATE_README=1` rewrites it.
#![forbid(unsafe_code)]

use std::cell::RefCell;
use std::ffi::CString;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::null_mut;

use fmi2_export::ffi::{
    fmi2CoSimulation, fmi2DoStepStatus, fmi2FMUstate, fmi2LastSuccessfulTime, fmi2ModelExchange,
    fmi2PendingStatus, fmi2StatusKind, fmi2Terminated, fmi2Type,
};
use fmi2_loader::raw::{Call as Raw, Callbacks, Environment, Instantiate};
use fmi2_loader::{Instance, Status};
use log::Level;
use scara_master::{Fmu, VarKind};

const OK: Status = Status::Ok;
const WARNING: Status = Status::Warning;
const DISCARD: Status = Status::Discard;
const ERROR: Status = Status::Error;
const FATAL: Status = Status::Fatal;
const PENDING: Status = Status::Pending;
const CO_SIMULATION: fmi2Type = fmi2CoSimulation;

const H: f64 = 1e-3;
const STOP: f64 = 1.0;
/// Steps taken by [`stepped`]; it ends at `T_STEPPED`.
const STEPS: u32 = 10;
const T_STEPPED: f64 = STEPS as f64 * H;

// ---------------------------------------------------------------------------------------
// The three libraries
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    Plant,
    Controller,
    Trajectory,
    /// A row for each of the three FMUs, with the same expected answer (`<FMU>` in the message
    /// is the model identifier).
    All,
}

impl Which {
    fn each(self) -> &'static [Which] {
        match self {
            Which::Plant => &[Which::Plant],
            Which::Controller => &[Which::Controller],
            Which::Trajectory => &[Which::Trajectory],
            Which::All => &[Which::Plant, Which::Controller, Which::Trajectory],
        }
    }

    fn column(self) -> &'static str {
        match self {
            Which::Plant => "ScaraPlant",
            Which::Controller => "ScaraController",
            Which::Trajectory => "ScaraTrajectory",
            Which::All => "all",
        }
    }
}

/// In a row's `stores_nothing` list: the FMU's [`Lib::watched`] variables.
const WATCHED: &str = "<watched>";

/// One packaged FMU's shared library, loaded from the unzipped archive.
struct Lib {
    // Unloaded (dlclose) before the import that owns the unzip directory.
    lib: fmi2_loader::Library,
    fmu: Fmu,
    id: String,
    guid: CString,
    uri: CString,
    /// The first input: `tau1` of the plant, `theta1` of the controller; the trajectory has
    /// none.
    input: Option<&'static str>,
    /// What [`WATCHED`] stands for: variables a rejected call of an `All` row must leave as
    /// they were (`theta1` of the plant and controller, every output of the trajectory).
    watched: Vec<&'static str>,
}

impl Lib {
    fn load(fmu: Fmu, input: Option<&'static str>, watched: Vec<&'static str>) -> Lib {
        let path = fmu.shared_library().expect("shared library path");
        let lib = fmi2_loader::Library::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let md = fmu.model_description();
        Lib {
            id: fmu.model_identifier().to_owned(),
            guid: CString::new(md.guid.as_str()).unwrap(),
            uri: CString::new(fmu.resource_uri()).unwrap(),
            lib,
            fmu,
            input,
            watched,
        }
    }

    fn is_trajectory(&self) -> bool {
        self.input.is_none()
    }

    /// `names` with [`WATCHED`] replaced by this FMU's watched variables.
    fn resolve(&self, names: &[&'static str]) -> Vec<&'static str> {
        names
            .iter()
            .flat_map(|&n| {
                if n == WATCHED {
                    self.watched.to_vec()
                } else {
                    vec![n]
                }
            })
            .collect()
    }

    fn vr(&self, name: &str) -> u32 {
        self.fmu
            .variable(name)
            .unwrap_or_else(|e| panic!("{}: {e}", self.id))
            .value_reference
    }

    fn kind(&self, name: &str) -> VarKind {
        self.fmu.variable(name).expect("variable").kind
    }
}

struct Libs {
    plant: Lib,
    controller: Lib,
    trajectory: Lib,
}

/// The trajectory's outputs (it has no inputs), from its variable table.
fn trajectory_outputs() -> Vec<&'static str> {
    fmu_registry::trajectory::VARIABLES
        .iter()
        .filter(|v| v.causality == fmi2_export::model_description::Causality::Output)
        .map(|v| v.name)
        .collect()
}

impl Libs {
    fn load() -> Libs {
        let plant = Fmu::plant().unwrap_or_else(|e| panic!("cannot load the plant: {e}"));
        let controller =
            Fmu::controller().unwrap_or_else(|e| panic!("cannot load the controller: {e}"));
        let trajectory = Fmu::packaged("ScaraTrajectory")
            .unwrap_or_else(|e| panic!("cannot load the trajectory: {e}"));
        Libs {
            plant: Lib::load(plant, Some("tau1"), vec!["theta1"]),
            controller: Lib::load(controller, Some("theta1"), vec!["theta1"]),
            trajectory: Lib::load(trajectory, None, trajectory_outputs()),
        }
    }

    fn get(&self, which: Which) -> &Lib {
        match which {
            Which::Plant => &self.plant,
            Which::Controller => &self.controller,
            Which::Trajectory => &self.trajectory,
            Which::All => unreachable!("a row is run per FMU"),
        }
    }

    /// The other FMU of the GUID and FMU-state rows: the controller for the plant, the plant
    /// for the controller and the trajectory.
    fn other(&self, which: Which) -> &Lib {
        match which {
            Which::Plant => &self.controller,
            _ => &self.plant,
        }
    }
}

/// The good callbacks: the importer's C logger into this thread's log, no memory functions.
fn callbacks() -> Callbacks {
    Callbacks::Struct {
        logger: true,
        memory: false,
        environment: Environment::Thread,
    }
}

/// One message an FMU logged (through the importer's C logger, into this thread's log), at
/// the level an importer's `log` gives its status (`fmi2OK`: Info, `fmi2Warning`: Warn,
/// `fmi2Discard`: Trace, `fmi2Error` and `fmi2Fatal`: Error).
#[derive(Debug, Clone)]
struct FmuMessage {
    instance: String,
    level: Level,
    text: String,
}

thread_local! {
    /// Messages of this thread not yet taken by [`take_messages`].
    static PENDING_MESSAGES: RefCell<Vec<FmuMessage>> = const { RefCell::new(Vec::new()) };
}

/// The messages logged under the instance name `instance` since the last call (oldest first);
/// those of other instances are kept for their callers.
fn take_messages(instance: &str) -> Vec<FmuMessage> {
    PENDING_MESSAGES.with(|pending| {
        let mut pending = pending.borrow_mut();
        pending.extend(
            fmi2_loader::take_thread_log()
                .into_iter()
                .map(|r| FmuMessage {
                    level: match r.status {
                        Status::Ok => Level::Info,
                        Status::Warning => Level::Warn,
                        Status::Discard => Level::Trace,
                        Status::Error | Status::Fatal => Level::Error,
                        Status::Pending | Status::Other(_) => Level::Debug,
                    },
                    instance: r.instance,
                    text: r.message,
                }),
        );
        let (mine, rest) = pending.drain(..).partition(|m| m.instance == instance);
        *pending = rest;
        mine
    })
}

// ---------------------------------------------------------------------------------------
// An instance and the raw calls
// ---------------------------------------------------------------------------------------

/// The answer of a call: a status, or what `fmi2Instantiate` returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Answer {
    Null,
    Instance,
    Status(Status),
}

impl Answer {
    fn cell(self) -> String {
        match self {
            Answer::Null => "`NULL`".into(),
            Answer::Instance => "instance".into(),
            Answer::Status(s) => format!("`{}`", status_name(s)),
        }
    }

    /// The log level the importer gives the message that explains this answer.
    fn level(self) -> Level {
        match self {
            Answer::Null | Answer::Status(ERROR) => Level::Error,
            Answer::Instance | Answer::Status(WARNING) => Level::Warn,
            Answer::Status(DISCARD) => Level::Trace,
            Answer::Status(_) => Level::Info,
        }
    }
}

fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        Status::Other(_) => "(not an fmi2Status)",
    }
}

/// An instance of one library (`None`: NULL), freed on drop.
struct Inst<'a> {
    lib: &'a Lib,
    c: Option<Instance>,
    /// Instantiated with `fmi2ModelExchange`.
    me: bool,
}

/// The arguments of `fmi2Instantiate`, the good ones unless a row changes them.
struct Args {
    name: Option<CString>,
    fmu_type: fmi2Type,
    guid: Option<CString>,
    other_guid: CString,
    uri: Option<CString>,
    functions: Callbacks,
    logging_on: bool,
}

fn st(s: Status) -> Answer {
    Answer::Status(s)
}

impl<'a> Inst<'a> {
    fn instantiate(lib: &'a Lib, name: &str) -> Inst<'a> {
        let mut i = Inst {
            lib,
            c: None,
            me: false,
        };
        let args = Args {
            name: Some(CString::new(name).unwrap()),
            fmu_type: CO_SIMULATION,
            guid: Some(lib.guid.clone()),
            other_guid: CString::default(),
            uri: Some(lib.uri.clone()),
            functions: callbacks(),
            logging_on: true,
        };
        assert_eq!(i.instantiate_with(&args), Answer::Instance, "{name}");
        i
    }

    fn instantiate_with(&mut self, a: &Args) -> Answer {
        self.c = self.lib.lib.raw_instantiate(&Instantiate {
            name: a.name.as_deref(),
            fmu_type: a.fmu_type,
            guid: a.guid.as_deref(),
            resource_location: a.uri.as_deref(),
            callbacks: a.functions,
            visible: false,
            logging_on: a.logging_on,
        });
        self.me = a.fmu_type == fmi2ModelExchange;
        if self.c.is_none() {
            Answer::Null
        } else {
            Answer::Instance
        }
    }

    /// The number of continuous states the archive declares (`<Derivatives>`).
    fn nx(&self) -> usize {
        self.lib.fmu.model_description().num_states()
    }

    /// Model Exchange: `fmi2SetTime(t)`.
    fn set_time(&mut self, t: f64) -> Answer {
        self.raw(Raw::SetTime { t })
    }

    /// Model Exchange: `fmi2GetContinuousStates` of the declared number, asserted OK.
    fn states(&mut self) -> Vec<f64> {
        let n = self.nx();
        let mut x = vec![f64::NAN; n];
        must(self.raw(Raw::GetContinuousStates {
            x: Some(&mut x),
            nx: n,
        }));
        x
    }

    /// Model Exchange: `fmi2SetContinuousStates(x, x.len())`.
    fn set_states(&mut self, x: &[f64]) -> Answer {
        self.raw(Raw::SetContinuousStates {
            x: Some(x),
            nx: x.len(),
        })
    }

    /// Model Exchange: `fmi2GetDerivatives` of the declared number, asserted OK.
    fn derivatives(&mut self) -> Vec<f64> {
        let n = self.nx();
        let mut dx = vec![f64::NAN; n];
        must(self.raw(Raw::GetDerivatives {
            dx: Some(&mut dx),
            nx: n,
        }));
        dx
    }

    /// Model Exchange: `fmi2CompletedIntegratorStep` with both outputs.
    fn completed_step(&mut self) -> Answer {
        let (mut enter, mut terminate) = (0, 0);
        self.raw(Raw::CompletedIntegratorStep {
            no_set_prior: true,
            enter_event_mode: Some(&mut enter),
            terminate: Some(&mut terminate),
        })
    }

    /// Model Exchange: the event iteration (`fmi2NewDiscreteStates` until no new discrete
    /// states are needed), then `fmi2EnterContinuousTimeMode`; the next time event, if any.
    fn event_iteration(&mut self) -> Option<f64> {
        let mut info = fmi2_loader::fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        for _ in 0..100 {
            must(self.raw(Raw::NewDiscreteStates {
                info: Some(&mut info),
            }));
            if info.newDiscreteStatesNeeded == 0 {
                break;
            }
        }
        must(self.raw(Raw::EnterContinuousTimeMode));
        (info.nextEventTimeDefined != 0).then_some(info.nextEventTime)
    }

    /// Model Exchange: an ME master's run from an instantiated instance: initialization (the
    /// first input at `u`), the event iteration, `STEPS` explicit Euler steps of `H` (an
    /// event iteration at each time event), in Continuous-Time Mode at `T_STEPPED` after.
    fn run_me(&mut self, u: f64) {
        self.configure(u);
        must(self.setup_experiment(0.0, Some(STOP)));
        must(self.enter());
        if let Some(input) = self.lib.input {
            must(self.set_real(&[input], &[u]));
        }
        must(self.exit());
        let mut next = self.event_iteration();
        for k in 0..STEPS {
            let x = self.states();
            let dx = self.derivatives();
            let t = f64::from(k + 1) * H;
            must(self.set_time(t));
            let x: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + H * d).collect();
            must(self.set_states(&x));
            must(self.completed_step());
            if next.is_some_and(|te| te <= t + 1e-12) {
                must(self.raw(Raw::EnterEventMode));
                next = self.event_iteration();
            }
        }
    }

    /// A raw call on the instance (NULL if there is none): its status.
    fn raw(&self, call: Raw<'_>) -> Answer {
        st(self.lib.lib.raw(self.c.as_ref(), call))
    }

    fn vrs(&self, names: &[&str]) -> Vec<u32> {
        names.iter().map(|n| self.lib.vr(n)).collect()
    }

    fn set_real(&mut self, names: &[&str], values: &[f64]) -> Answer {
        self.set_real_vr(&self.vrs(names), values)
    }

    fn set_real_vr(&mut self, vr: &[u32], values: &[f64]) -> Answer {
        assert_eq!(vr.len(), values.len());
        self.raw(Raw::SetReal {
            vr: Some(vr),
            nvr: vr.len(),
            value: Some(values),
        })
    }

    fn set_integer(&mut self, names: &[&str], values: &[i32]) -> Answer {
        self.set_integer_vr(&self.vrs(names), values)
    }

    fn set_integer_vr(&mut self, vr: &[u32], values: &[i32]) -> Answer {
        assert_eq!(vr.len(), values.len());
        self.raw(Raw::SetInteger {
            vr: Some(vr),
            nvr: vr.len(),
            value: Some(values),
        })
    }

    fn get_real_vr(&mut self, vr: &[u32], out: &mut [f64]) -> Answer {
        assert_eq!(vr.len(), out.len());
        self.raw(Raw::GetReal {
            vr: Some(vr),
            nvr: vr.len(),
            value: Some(out),
        })
    }

    fn get_integer_vr(&mut self, vr: &[u32], out: &mut [i32]) -> Answer {
        assert_eq!(vr.len(), out.len());
        self.raw(Raw::GetInteger {
            vr: Some(vr),
            nvr: vr.len(),
            value: Some(out),
        })
    }

    /// The values of `names` as text (Reals with `{:?}`, exact), read with GetReal or
    /// GetInteger, each call asserted OK.
    fn read(&mut self, names: &[&str]) -> Vec<String> {
        names
            .iter()
            .map(|&n| {
                let vr = [self.lib.vr(n)];
                match self.lib.kind(n) {
                    VarKind::Real => {
                        let mut v = [f64::NAN];
                        assert_eq!(self.get_real_vr(&vr, &mut v), st(OK), "GetReal {n}");
                        format!("{n} = {:?}", v[0])
                    }
                    VarKind::Integer | VarKind::Enumeration => {
                        let mut v = [i32::MIN];
                        assert_eq!(self.get_integer_vr(&vr, &mut v), st(OK), "GetInteger {n}");
                        format!("{n} = {}", v[0])
                    }
                    k => panic!("{n}: no read-back for {k:?}"),
                }
            })
            .collect()
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Answer {
        self.raw(Raw::SetupExperiment {
            tolerance_defined: false,
            tolerance: 0.0,
            start,
            stop_defined: stop.is_some(),
            stop: stop.unwrap_or(0.0),
        })
    }

    fn enter(&mut self) -> Answer {
        self.raw(Raw::EnterInitializationMode)
    }

    fn exit(&mut self) -> Answer {
        self.raw(Raw::ExitInitializationMode)
    }

    fn step(&mut self, t: f64, h: f64) -> Answer {
        self.raw(Raw::DoStep {
            t,
            h,
            no_set_prior: true,
        })
    }

    fn terminate(&mut self) -> Answer {
        self.raw(Raw::Terminate)
    }

    fn reset(&mut self) -> Answer {
        self.raw(Raw::Reset)
    }

    fn cancel_step(&mut self) -> Answer {
        self.raw(Raw::CancelStep)
    }

    fn real_status(&mut self, kind: fmi2StatusKind) -> (Answer, f64) {
        let mut v = f64::NAN;
        let s = self.raw(Raw::GetRealStatus {
            kind,
            value: Some(&mut v),
        });
        (s, v)
    }

    fn boolean_status(&mut self, kind: fmi2StatusKind) -> (Answer, i32) {
        let mut v = -1;
        let s = self.raw(Raw::GetBooleanStatus {
            kind,
            value: Some(&mut v),
        });
        (s, v)
    }

    /// A new FMU state of the instance, as the bare value (the rows pass it as data).
    fn get_state(&mut self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = null_mut();
        must(self.raw(Raw::GetFmuState { slot: Some(&mut s) }));
        s
    }

    fn serialize(&mut self, s: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        must(self.raw(Raw::SerializedFmuStateSize {
            state: s,
            size: Some(&mut size),
        }));
        let mut bytes = vec![0u8; size];
        must(self.raw(Raw::SerializeFmuState {
            state: s,
            buffer: Some(&mut bytes),
            size,
        }));
        bytes
    }

    /// Deserializes `bytes` into `*slot` (which must stay NULL if the bytes are rejected).
    fn deserialize(&mut self, bytes: &[u8], slot: &mut fmi2FMUstate) -> Answer {
        self.raw(Raw::DeSerializeFmuState {
            bytes: Some(bytes),
            size: bytes.len(),
            slot: Some(slot),
        })
    }

    /// The trajectory (which has no input) moves from t = 0 on, so that its outputs change
    /// at every step: a line (`path` = 2, `t_start` = 0) to (`x_end`, 0.14 + `u`) m, `u`
    /// standing for the other FMUs' first input. Nothing for the plant and controller.
    fn configure(&mut self, u: f64) {
        if self.lib.is_trajectory() {
            must(self.set_integer(&["path"], &[2]));
            must(self.set_real(&["t_start", "y_end"], &[0.0, 0.14 + u]));
        }
    }

    /// A run from an instantiated instance: initialization, `STEPS` steps with the first
    /// input at `u` (the trajectory: [`Inst::configure`] with `u`).
    fn run(&mut self, u: f64) {
        self.configure(u);
        must(self.setup_experiment(0.0, Some(STOP)));
        must(self.enter());
        must(self.exit());
        if let Some(input) = self.lib.input {
            must(self.set_real(&[input], &[u]));
        }
        for k in 0..STEPS {
            must(self.step(f64::from(k) * H, H));
        }
    }
}

fn must(a: Answer) {
    assert_eq!(a, st(OK), "a setup call failed");
}

/// What a row's setup and call work on: the instance under test (NULL until instantiated),
/// helpers, and scratch data the setup hands to the call.
struct Ctx<'a> {
    libs: &'a Libs,
    which: Which,
    name: String,
    /// The instance name the FMU logs under (a placeholder when the name is NULL or empty).
    log_as: String,
    i: Inst<'a>,
    helpers: Vec<Inst<'a>>,
    bytes: Vec<u8>,
    /// An FMU state of this instance (made by the setup).
    state: fmi2FMUstate,
    /// An FMU state of another instance.
    foreign: fmi2FMUstate,
    /// The out slot of a rejected call: must stay NULL.
    slot: fmi2FMUstate,
}

impl<'a> std::ops::Deref for Ctx<'a> {
    type Target = Inst<'a>;
    fn deref(&self) -> &Inst<'a> {
        &self.i
    }
}

impl std::ops::DerefMut for Ctx<'_> {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.i
    }
}

impl<'a> Ctx<'a> {
    fn new(libs: &'a Libs, which: Which, name: &str) -> Ctx<'a> {
        Ctx {
            libs,
            which,
            name: name.to_owned(),
            log_as: name.to_owned(),
            i: Inst {
                lib: libs.get(which),
                c: None,
                me: false,
            },
            helpers: Vec::new(),
            bytes: Vec::new(),
            state: null_mut(),
            foreign: null_mut(),
            slot: null_mut(),
        }
    }

    fn lib(&self) -> &'a Lib {
        self.i.lib
    }

    /// The good arguments of `fmi2Instantiate` for this row's instance.
    fn args(&self) -> Args {
        Args {
            name: Some(CString::new(self.name.as_str()).unwrap()),
            fmu_type: CO_SIMULATION,
            guid: Some(self.lib().guid.clone()),
            other_guid: self.libs.other(self.which).guid.clone(),
            uri: Some(self.lib().uri.clone()),
            functions: callbacks(),
            logging_on: true,
        }
    }

    /// `fmi2Instantiate` with the good arguments changed by `edit`.
    fn try_instantiate(&mut self, edit: impl FnOnce(&mut Args)) -> Answer {
        let mut a = self.args();
        edit(&mut a);
        if a.name.as_ref().is_none_or(|n| n.is_empty()) {
            self.log_as = format!("{} (unnamed instance)", self.lib().id);
        }
        self.i.instantiate_with(&a)
    }

    /// A helper instance of `lib` that has run `STEPS` steps with the first input at `u`.
    fn helper(&mut self, lib: &'a Lib, u: f64) -> &mut Inst<'a> {
        let name = format!("{}-helper{}", self.name, self.helpers.len());
        let mut h = Inst::instantiate(lib, &name);
        h.run(u);
        self.helpers.push(h);
        self.helpers.last_mut().unwrap()
    }
}

// ---------------------------------------------------------------------------------------
// Setups
// ---------------------------------------------------------------------------------------

/// No instance: the call instantiates.
fn nothing(_: &mut Ctx<'_>) {}

fn instantiated(x: &mut Ctx<'_>) {
    assert_eq!(x.try_instantiate(|_| {}), Answer::Instance);
}

fn in_init(x: &mut Ctx<'_>) {
    instantiated(x);
    x.configure(0.01);
    must(x.setup_experiment(0.0, Some(STOP)));
    must(x.enter());
}

fn initialized(x: &mut Ctx<'_>) {
    in_init(x);
    must(x.exit());
}

/// Initialized, then `STEPS` steps with the first input at 0.01: at `T_STEPPED`.
fn stepped(x: &mut Ctx<'_>) {
    instantiated(x);
    x.run(0.01);
}

/// Instantiated with `fmi2ModelExchange` (logging off: nothing is logged).
fn me_instantiated(x: &mut Ctx<'_>) {
    let me = |a: &mut Args| {
        a.fmu_type = fmi2ModelExchange;
        a.logging_on = false;
    };
    assert_eq!(x.try_instantiate(me), Answer::Instance);
}

/// Model Exchange, initialized: in Event Mode at t = 0.
fn me_event_mode(x: &mut Ctx<'_>) {
    me_instantiated(x);
    x.configure(0.01);
    must(x.setup_experiment(0.0, Some(STOP)));
    must(x.enter());
    must(x.exit());
}

/// Model Exchange, after the first event iteration: in Continuous-Time Mode at t = 0.
fn me_continuous_time(x: &mut Ctx<'_>) {
    me_event_mode(x);
    x.event_iteration();
}

/// Model Exchange, `STEPS` Euler steps of an ME master: in Continuous-Time Mode at
/// `T_STEPPED`, the last completed integrator step there.
fn me_stepped(x: &mut Ctx<'_>) {
    me_instantiated(x);
    x.run_me(0.01);
}

/// A Co-Simulation instance, initialized, with a Model Exchange state of the same FMU (an ME
/// instance after its first event iteration) serialized into `x.bytes`.
fn with_me_state(x: &mut Ctx<'_>) {
    let mut me = Ctx::new(x.libs, x.which, &format!("{}-me", x.name));
    me_continuous_time(&mut me);
    let s = me.get_state();
    x.bytes = me.serialize(s);
    initialized(x);
}

/// A Model Exchange instance in Continuous-Time Mode with a Co-Simulation state of the same
/// FMU (initialized) serialized into `x.bytes`.
fn with_cs_state(x: &mut Ctx<'_>) {
    let mut cs = Ctx::new(x.libs, x.which, &format!("{}-cs", x.name));
    initialized(&mut cs);
    let s = cs.get_state();
    x.bytes = cs.serialize(s);
    me_continuous_time(x);
}

fn terminated(x: &mut Ctx<'_>) {
    stepped(x);
    must(x.terminate());
}

/// Stepped, with this instance's state serialized into `x.bytes`.
fn serialized(x: &mut Ctx<'_>) {
    stepped(x);
    x.state = x.get_state();
    let s = x.state;
    x.bytes = x.serialize(s);
}

/// Stepped, with a live FMU state of another instance of the same FMU in `x.foreign`.
fn with_foreign_state(x: &mut Ctx<'_>) {
    stepped(x);
    let lib = x.lib();
    x.foreign = x.helper(lib, -0.02).get_state();
}

/// The trajectory in initialization mode with `path` = `path` and the Real parameters
/// `reals` set before `fmi2EnterInitializationMode`.
fn trajectory_in_init(x: &mut Ctx<'_>, path: i32, reals: &[(&str, f64)]) {
    instantiated(x);
    must(x.set_integer(&["path"], &[path]));
    for &(name, v) in reals {
        must(x.set_real(&[name], &[v]));
    }
    must(x.setup_experiment(0.0, Some(STOP)));
    must(x.enter());
}

/// The trajectory in initialization mode, a circle centred on its start point (radius 0): the
/// center is set to the `x_ref`, `y_ref` it shows there (the start point).
fn zero_radius_circle(x: &mut Ctx<'_>) {
    trajectory_in_init(x, 3, &[]);
    let p = ["x_ref", "y_ref"].map(|n| {
        let (vr, mut v) = ([x.lib().vr(n)], [f64::NAN]);
        must(x.get_real_vr(&vr, &mut v));
        v[0]
    });
    must(x.set_real(&["x_center", "y_center"], &p));
}

/// Stepped, then the plant's torque set to 1e300: the next step overflows.
fn huge_torque(x: &mut Ctx<'_>) {
    stepped(x);
    must(x.set_real(&["tau1"], &[1e300]));
}

/// FNV-1a 64 (the `fnv` crate), as the FMU state's checksum.
fn fnv1a(bytes: &[u8]) -> u64 {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    h.finish()
}

// Header of a serialized state: magic 8, version 4, GUID hash 8, payload length 8.
use fmi2_conformance::direct::HEADER;
use fmi2_export::fmu_state::SIM_LEN;

/// `bytes` with its trailing checksum recomputed (so only the content is wrong).
fn with_checksum(mut bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len() - 8;
    let sum = fnv1a(&bytes[HEADER..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
    bytes
}

// ---------------------------------------------------------------------------------------
// Row checks
// ---------------------------------------------------------------------------------------

/// After a Discard: `fmi2Terminated` is true and `fmi2LastSuccessfulTime` the step's start.
fn terminated_at_step_start(x: &mut Ctx<'_>) {
    assert_eq!(
        x.boolean_status(fmi2Terminated),
        (st(OK), 1),
        "fmi2Terminated"
    );
    let (s, t) = x.real_status(fmi2LastSuccessfulTime);
    assert_eq!(s, st(OK));
    assert_eq!(
        t.to_bits(),
        T_STEPPED.to_bits(),
        "fmi2LastSuccessfulTime {t}"
    );
}

/// The rejected `fmi2SetDebugLogging` switched nothing on: `fmi2Reset` logs nothing (its
/// message is a logEvents one). The instance is put back in the Error state (by the illegal
/// `fmi2CancelStep`, which stores nothing) for the checks that follow.
fn events_still_off(x: &mut Ctx<'_>) {
    assert_eq!(x.reset(), st(OK));
    let log = take_messages(&x.name);
    assert!(log.is_empty(), "logEvents was switched on:{}", show(&log));
    assert_eq!(x.cancel_step(), st(ERROR));
}

/// A rejected deserialization stores no FMU state.
fn slot_stays_null(x: &mut Ctx<'_>) {
    assert!(x.slot.is_null(), "the rejected call wrote *FMUstate");
}

/// The foreign FMU state was neither freed nor changed: its owner can still restore it.
fn foreign_state_intact(x: &mut Ctx<'_>) {
    let (h, s) = (&mut x.helpers[0], x.foreign);
    assert_eq!(h.raw(Raw::SetFmuState { state: s }), st(OK));
}

// ---------------------------------------------------------------------------------------
// The table
// ---------------------------------------------------------------------------------------

type Setup = fn(&mut Ctx<'_>);
type Call = fn(&mut Ctx<'_>) -> Answer;

/// One bad input and the documented answer.
struct Case {
    fmu: Which,
    /// What is wrong, for the README.
    input: &'static str,
    setup: Setup,
    call: Call,
    expected_status: Answer,
    /// A substring of the message logged by the call: `<FMU>` stands for the model
    /// identifier, `…` for any text. Empty: nothing is logged.
    expected_log: &'static str,
    /// The state the instance is in afterwards; `None`: there is no instance.
    after: Option<&'static str>,
    /// Variables that must read back as without the call (compared with a twin instance).
    stored_nothing_check: Option<&'static [&'static str]>,
    /// Further row-specific assertions, run right after the call.
    check: Option<Setup>,
}

impl Case {
    fn stores_nothing(mut self, names: &'static [&'static str]) -> Case {
        self.stored_nothing_check = Some(names);
        self
    }

    fn check(mut self, f: Setup) -> Case {
        self.check = Some(f);
        self
    }

    /// No instance exists before or after the call.
    fn no_instance(mut self) -> Case {
        self.after = None;
        self
    }
}

/// A call answered `fmi2Error`; the instance is in the Error state afterwards.
fn error(fmu: Which, input: &'static str, setup: Setup, call: Call, log: &'static str) -> Case {
    answer(fmu, input, setup, call, st(ERROR), log, "Error")
}

/// An `fmi2Instantiate` answered NULL.
fn null_answer(fmu: Which, input: &'static str, call: Call, log: &'static str) -> Case {
    Case {
        after: None,
        ..answer(fmu, input, nothing, call, Answer::Null, log, "")
    }
}

fn answer(
    fmu: Which,
    input: &'static str,
    setup: Setup,
    call: Call,
    expected_status: Answer,
    expected_log: &'static str,
    after: &'static str,
) -> Case {
    Case {
        fmu,
        input,
        setup,
        call,
        expected_status,
        expected_log,
        after: Some(after),
        stored_nothing_check: None,
        check: None,
    }
}

use Which::{All, Controller, Plant, Trajectory};

fn cases() -> Vec<Case> {
    vec![
        // fmi2Instantiate
        null_answer(
            All,
            "`fmi2Instantiate` with the other FMU's GUID",
            |x| x.try_instantiate(|a| a.guid = Some(a.other_guid.clone())),
            "fmi2Instantiate: GUID \"{…}\" does not match <FMU> (expected \"{…}\")",
        ),
        null_answer(
            All,
            "`fmi2Instantiate` with fmuGUID = NULL",
            |x| x.try_instantiate(|a| a.guid = None),
            "fmi2Instantiate: fmuGUID is NULL or not UTF-8",
        ),
        null_answer(
            All,
            "`fmi2Instantiate` with fmuType = 7",
            |x| x.try_instantiate(|a| a.fmu_type = 7),
            "fmi2Instantiate: unknown fmuType 7",
        ),
        null_answer(
            All,
            "`fmi2Instantiate` with functions = NULL",
            |x| x.try_instantiate(|a| a.functions = Callbacks::Null),
            "",
        ),
        null_answer(
            All,
            "`fmi2Instantiate` with functions->logger = NULL",
            |x| {
                x.try_instantiate(|a| {
                    a.functions = Callbacks::Struct {
                        logger: false,
                        memory: false,
                        environment: Environment::Thread,
                    }
                })
            },
            "",
        ),
        null_answer(
            All,
            "`fmi2Instantiate` with instanceName = NULL (logged as `<FMU> (unnamed instance)`)",
            |x| x.try_instantiate(|a| a.name = None),
            "fmi2Instantiate: instanceName must be a non-empty string",
        ),
        null_answer(
            All,
            "`fmi2Instantiate` with instanceName = \"\"",
            |x| x.try_instantiate(|a| a.name = Some(CString::default())),
            "fmi2Instantiate: instanceName must be a non-empty string",
        ),
        answer(
            All,
            "`fmi2Instantiate` with fmuResourceLocation = \"http://x\", loggingOn",
            nothing,
            |x| x.try_instantiate(|a| a.uri = Some(c"http://x".into())),
            Answer::Instance,
            "fmi2Instantiate: ignoring fmuResourceLocation: \"http://x\" is not a file: URI",
            "Instantiated",
        ),
        answer(
            All,
            "`fmi2Instantiate` with fmuResourceLocation = \"file://otherhost/x\", loggingOn",
            nothing,
            |x| x.try_instantiate(|a| a.uri = Some(c"file://otherhost/x".into())),
            Answer::Instance,
            "fmi2Instantiate: ignoring fmuResourceLocation: \"file://otherhost/x\" has an \
             authority other than localhost",
            "Instantiated",
        ),
        answer(
            All,
            "`fmi2Instantiate` with fmuResourceLocation = \"http://x\", logging off (a warning \
             is logged all the same)",
            nothing,
            |x| {
                x.try_instantiate(|a| {
                    a.uri = Some(c"http://x".into());
                    a.logging_on = false;
                })
            },
            Answer::Instance,
            "fmi2Instantiate: ignoring fmuResourceLocation: \"http://x\" is not a file: URI",
            "Instantiated",
        ),
        // Model Exchange (the archives are ME+CS; a CS-only FMU refuses fmi2ModelExchange:
        // fmi2-conformance's oracle, on the new-fmu template)
        answer(
            All,
            "`fmi2Instantiate` with fmuType = fmi2ModelExchange, logging off (ME+CS archive)",
            nothing,
            |x| {
                x.try_instantiate(|a| {
                    a.fmu_type = fmi2ModelExchange;
                    a.logging_on = false;
                })
            },
            Answer::Instance,
            "",
            "Instantiated",
        ),
        error(
            All,
            "`fmi2SetTime` before the last completed integrator step (ME)",
            me_stepped,
            |x| x.set_time(T_STEPPED / 2.0),
            "fmi2SetTime: time = 0.005 is before 0.01, the last event or completed integrator \
             step: the time must not go back",
        ),
        error(
            All,
            "`fmi2SetTime` before the last event (ME, Event Mode)",
            |x| {
                me_stepped(x);
                must(x.raw(Raw::EnterEventMode));
            },
            |x| x.set_time(T_STEPPED - 1e-3),
            "fmi2SetTime: time = 0.009000000000000001 is before 0.01, the last event or \
             completed integrator step: the time must not go back",
        ),
        error(
            All,
            "`fmi2SetTime(NaN)` (ME)",
            me_continuous_time,
            |x| x.set_time(f64::NAN),
            "fmi2SetTime: time = NaN is not finite",
        ),
        error(
            All,
            "`fmi2SetContinuousStates` with nx one more than the states (ME)",
            me_continuous_time,
            |x| {
                let x1 = vec![0.0; x.nx() + 1];
                x.set_states(&x1)
            },
            "fmi2SetContinuousStates: nx = …, but <FMU> has … continuous states",
        ),
        error(
            Plant,
            "`fmi2SetContinuousStates` with nx = 3 (ME)",
            me_continuous_time,
            |x| x.set_states(&[0.0; 3]),
            "fmi2SetContinuousStates: nx = 3, but ScaraPlant has 4 continuous states",
        ),
        error(
            Plant,
            "`fmi2SetContinuousStates` with omega1 = NaN (ME)",
            me_continuous_time,
            |x| {
                let mut s = x.states();
                s[2] = f64::NAN;
                x.set_states(&s)
            },
            "fmi2SetContinuousStates: x[2] = NaN is not finite (continuous state omega1)",
        ),
        error(
            Plant,
            "`fmi2SetContinuousStates` with theta2 = -inf (ME)",
            me_continuous_time,
            |x| {
                let mut s = x.states();
                s[1] = f64::NEG_INFINITY;
                x.set_states(&s)
            },
            "fmi2SetContinuousStates: x[1] = -inf is not finite (continuous state theta2)",
        ),
        error(
            Plant,
            "`fmi2SetContinuousStates` with x = NULL, nx = 4 (ME)",
            me_continuous_time,
            |x| x.raw(Raw::SetContinuousStates { x: None, nx: 4 }),
            "fmi2SetContinuousStates: x is NULL",
        ),
        error(
            Plant,
            "`fmi2GetDerivatives` with nx = 5 (ME)",
            me_continuous_time,
            |x| {
                let mut dx = [0.0; 5];
                x.raw(Raw::GetDerivatives {
                    dx: Some(&mut dx),
                    nx: 5,
                })
            },
            "fmi2GetDerivatives: nx = 5, but ScaraPlant has 4 continuous states",
        ),
        error(
            Plant,
            "`fmi2GetDerivatives` with derivatives = NULL (ME)",
            me_continuous_time,
            |x| x.raw(Raw::GetDerivatives { dx: None, nx: 4 }),
            "fmi2GetDerivatives: derivatives is NULL",
        ),
        error(
            Plant,
            "`fmi2GetContinuousStates` with nx = usize::MAX, x = NULL (ME)",
            me_continuous_time,
            |x| {
                x.raw(Raw::GetContinuousStates {
                    x: None,
                    nx: usize::MAX,
                })
            },
            "fmi2GetContinuousStates: nx = 18446744073709551615, but ScaraPlant has 4 \
             continuous states",
        ),
        error(
            All,
            "`fmi2GetEventIndicators` with ni = 1 (ME)",
            me_continuous_time,
            |x| {
                let mut z = [0.0];
                x.raw(Raw::GetEventIndicators {
                    z: Some(&mut z),
                    ni: 1,
                })
            },
            "fmi2GetEventIndicators: ni = 1, but <FMU> has no event indicators \
             (numberOfEventIndicators = 0)",
        ),
        error(
            All,
            "`fmi2NewDiscreteStates` with fmi2EventInfo* = NULL (ME)",
            me_event_mode,
            |x| x.raw(Raw::NewDiscreteStates { info: None }),
            "fmi2NewDiscreteStates: fmi2EventInfo is NULL",
        ),
        error(
            All,
            "`fmi2CompletedIntegratorStep` with enterEventMode = NULL (ME)",
            me_continuous_time,
            |x| {
                let mut terminate = 0;
                x.raw(Raw::CompletedIntegratorStep {
                    no_set_prior: true,
                    enter_event_mode: None,
                    terminate: Some(&mut terminate),
                })
            },
            "fmi2CompletedIntegratorStep: enterEventMode or terminateSimulation is NULL",
        ),
        error(
            All,
            "`fmi2SetContinuousStates` in Event Mode (ME)",
            me_event_mode,
            |x| {
                let s = vec![0.0; x.nx()];
                x.set_states(&s)
            },
            "fmi2SetContinuousStates: illegal call sequence (state EventMode)",
        ),
        error(
            All,
            "`fmi2NewDiscreteStates` in Continuous-Time Mode (ME)",
            me_continuous_time,
            |x| {
                let mut info = fmi2_loader::fmi2EventInfo {
                    newDiscreteStatesNeeded: 0,
                    terminateSimulation: 0,
                    nominalsOfContinuousStatesChanged: 0,
                    valuesOfContinuousStatesChanged: 0,
                    nextEventTimeDefined: 0,
                    nextEventTime: 0.0,
                };
                x.raw(Raw::NewDiscreteStates {
                    info: Some(&mut info),
                })
            },
            "fmi2NewDiscreteStates: illegal call sequence (state ContinuousTimeMode)",
        ),
        error(
            All,
            "`fmi2SetInteger` with nvr = 0 in Continuous-Time Mode (ME: Reals only)",
            me_continuous_time,
            |x| {
                x.raw(Raw::SetInteger {
                    vr: None,
                    nvr: 0,
                    value: None,
                })
            },
            "fmi2SetInteger: illegal call sequence (state ContinuousTimeMode)",
        ),
        error(
            All,
            "`fmi2SetTime` in Initialization Mode (ME)",
            |x| {
                me_instantiated(x);
                must(x.setup_experiment(0.0, Some(STOP)));
                must(x.enter());
            },
            |x| x.set_time(0.0),
            "fmi2SetTime: illegal call sequence (state InitializationMode)",
        ),
        error(
            All,
            "`fmi2DoStep` on a Model Exchange instance",
            me_event_mode,
            |x| x.step(0.0, H),
            "fmi2DoStep: a Co-Simulation function, but this instance was instantiated as \
             fmi2ModelExchange",
        ),
        error(
            All,
            "`fmi2GetRealStatus` on a Model Exchange instance",
            me_stepped,
            |x| x.real_status(fmi2LastSuccessfulTime).0,
            "fmi2GetRealStatus: a Co-Simulation function, but this instance was instantiated as \
             fmi2ModelExchange",
        ),
        error(
            All,
            "`fmi2SetTime` on a Co-Simulation instance",
            stepped,
            |x| x.set_time(T_STEPPED),
            "fmi2SetTime: a Model Exchange function, but this instance was instantiated as \
             fmi2CoSimulation",
        ),
        error(
            All,
            "`fmi2EnterEventMode` on a Co-Simulation instance",
            initialized,
            |x| x.raw(Raw::EnterEventMode),
            "fmi2EnterEventMode: a Model Exchange function, but this instance was instantiated \
             as fmi2CoSimulation",
        ),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of a Model Exchange state into a Co-Simulation instance",
            with_me_state,
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: it was taken from a Model \
             Exchange instance, this one is Co-Simulation",
        )
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of a Co-Simulation state into a Model Exchange instance",
            with_cs_state,
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: it was taken from a \
             Co-Simulation instance, this one is Model Exchange",
        )
        .check(slot_stays_null),
        // Set permissions
        error(
            Plant,
            "`fmi2SetReal` of the output theta1 (Instantiated)",
            instantiated,
            |x| x.set_real(&["theta1"], &[0.1]),
            "fmi2SetReal: cannot set 'theta1' (vr 10) in state Instantiated: an output cannot \
             be set",
        )
        .stores_nothing(&["theta1"]),
        error(
            Controller,
            "`fmi2SetReal` of the output tau1 (StepComplete)",
            stepped,
            |x| x.set_real(&["tau1"], &[0.1]),
            "fmi2SetReal: cannot set 'tau1' (vr 10) in state StepComplete: an output cannot be \
             set",
        )
        .stores_nothing(&["tau1"]),
        error(
            Controller,
            "`fmi2SetReal` of the local theta1_ref_filtered",
            instantiated,
            |x| x.set_real(&["theta1_ref_filtered"], &[0.1]),
            "fmi2SetReal: cannot set 'theta1_ref_filtered' (vr 20) in state Instantiated: a \
             calculated variable cannot be set",
        )
        .stores_nothing(&["theta1_ref_filtered"]),
        error(
            Controller,
            "`fmi2SetReal` of the calculated parameter Tr1_effective",
            instantiated,
            |x| x.set_real(&["Tr1_effective"], &[0.1]),
            "fmi2SetReal: cannot set 'Tr1_effective' (vr 46) in state Instantiated: a \
             calculated parameter cannot be set",
        )
        .stores_nothing(&["Tr1_effective"]),
        error(
            Plant,
            "`fmi2SetReal` of the fixed parameter m1 = 0.1 after initialization",
            initialized,
            |x| x.set_real(&["m1"], &[0.1]),
            "fmi2SetReal: cannot set 'm1' (vr 20) in state StepComplete: a fixed parameter \
             cannot be set after initialization",
        )
        .stores_nothing(&["m1"]),
        error(
            Controller,
            "`fmi2SetReal` of the fixed parameter lambda1 = 0.02 after initialization",
            initialized,
            |x| x.set_real(&["lambda1"], &[0.02]),
            "fmi2SetReal: cannot set 'lambda1' (vr 40) in state StepComplete: a fixed \
             parameter cannot be set after initialization",
        )
        .stores_nothing(&["lambda1"]),
        // A tool that writes every variable before every step: a fixed parameter re-set to
        // the value it holds is refused like any other value (docs/engines.md, "Tools that write
        // every variable"): the state machine of FMI 2.0 allows only inputs and tunable parameters
        // there, and a value-dependent rule would fail intermittently on a value that a tool
        // round-trips through a unit conversion.
        error(
            Controller,
            "`fmi2SetReal` of the fixed parameter lambda1 to the value it holds (0.01) after \
             initialization",
            initialized,
            |x| x.set_real(&["lambda1"], &[0.01]),
            "fmi2SetReal: cannot set 'lambda1' (vr 40) in state StepComplete: a fixed \
             parameter cannot be set after initialization",
        )
        .stores_nothing(&["lambda1"]),
        error(
            Plant,
            "`fmi2SetReal` of the fixed parameter m1 to the value it holds (0.08) after \
             initialization",
            initialized,
            |x| x.set_real(&["m1"], &[0.08]),
            "fmi2SetReal: cannot set 'm1' (vr 20) in state StepComplete: a fixed parameter \
             cannot be set after initialization",
        )
        .stores_nothing(&["m1"]),
        error(
            Controller,
            "`fmi2SetReal` of vr 34 (the Integer master_algorithm) to its value 0 after \
             initialization",
            initialized,
            |x| x.set_real_vr(&[34], &[0.0]),
            "fmi2SetReal: value reference 34 is the Integer variable 'master_algorithm', not a \
             Real variable",
        )
        .stores_nothing(&["master_algorithm"]),
        error(
            Controller,
            "`fmi2SetInteger` of the fixed parameter n1 = 4 after initialization",
            stepped,
            |x| x.set_integer(&["n1"], &[4]),
            "fmi2SetInteger: cannot set 'n1' (vr 42) in state StepComplete: a fixed parameter \
             cannot be set after initialization",
        )
        .stores_nothing(&["n1"]),
        error(
            Trajectory,
            "`fmi2SetReal` of the output theta1_ref (Instantiated)",
            instantiated,
            |x| x.set_real(&["theta1_ref"], &[0.1]),
            "fmi2SetReal: cannot set 'theta1_ref' (vr 10) in state Instantiated: an output \
             cannot be set",
        )
        .stores_nothing(&[WATCHED]),
        error(
            Trajectory,
            "`fmi2SetReal` of the fixed parameter duration = 1 after initialization",
            stepped,
            |x| x.set_real(&["duration"], &[1.0]),
            "fmi2SetReal: cannot set 'duration' (vr 42) in state StepComplete: a fixed \
             parameter cannot be set after initialization",
        )
        .stores_nothing(&["duration", WATCHED]),
        error(
            Trajectory,
            "`fmi2SetInteger` of the fixed parameter path = 3 after initialization",
            stepped,
            |x| x.set_integer(&["path"], &[3]),
            "fmi2SetInteger: cannot set 'path' (vr 20) in state StepComplete: a fixed \
             parameter cannot be set after initialization",
        )
        .stores_nothing(&["path", WATCHED]),
        // Unknown value references, wrong types, NULL arrays
        error(
            All,
            "`fmi2SetReal` of vr 999",
            instantiated,
            |x| x.set_real_vr(&[999], &[1.0]),
            "fmi2SetReal: unknown value reference 999: <FMU> has no Real variable with it",
        )
        .stores_nothing(&[WATCHED]),
        error(
            All,
            "`fmi2GetReal` of vr 999",
            initialized,
            |x| x.get_real_vr(&[999], &mut [0.0]),
            "fmi2GetReal: unknown value reference 999: <FMU> has no Real variable with it",
        ),
        error(
            All,
            "`fmi2SetInteger` of vr 999",
            instantiated,
            |x| x.set_integer_vr(&[999], &[1]),
            "fmi2SetInteger: unknown value reference 999: <FMU> has no Integer variable with it",
        ),
        error(
            All,
            "`fmi2GetInteger` of vr 999",
            initialized,
            |x| x.get_integer_vr(&[999], &mut [0]),
            "fmi2GetInteger: unknown value reference 999: <FMU> has no Integer variable with it",
        ),
        error(
            All,
            "`fmi2SetBoolean` of vr 999",
            instantiated,
            |x| {
                x.raw(Raw::SetBoolean {
                    vr: Some(&[999]),
                    nvr: 1,
                    value: Some(&[1]),
                })
            },
            "fmi2SetBoolean: unknown value reference 999: <FMU> has no Boolean variable with it",
        ),
        error(
            All,
            "`fmi2GetBoolean` of vr 999",
            initialized,
            |x| {
                let mut v = [0];
                x.raw(Raw::GetBoolean {
                    vr: Some(&[999]),
                    nvr: 1,
                    value: Some(&mut v),
                })
            },
            "fmi2GetBoolean: unknown value reference 999: <FMU> has no Boolean variable with it",
        ),
        error(
            All,
            "`fmi2SetString` of vr 999",
            instantiated,
            |x| {
                x.raw(Raw::SetString {
                    vr: Some(&[999]),
                    nvr: 1,
                    value: Some(&[Some(c"a")]),
                })
            },
            "fmi2SetString: unknown value reference 999: <FMU> has no String variable with it",
        ),
        error(
            All,
            "`fmi2GetString` of vr 999",
            initialized,
            |x| {
                let mut v = [None];
                x.raw(Raw::GetString {
                    vr: Some(&[999]),
                    nvr: 1,
                    value: Some(&mut v),
                })
            },
            "fmi2GetString: unknown value reference 999: <FMU> has no String variable with it",
        ),
        error(
            Plant,
            "`fmi2GetInteger` of vr 20 (the Real m1)",
            initialized,
            |x| x.get_integer_vr(&[20], &mut [0]),
            "fmi2GetInteger: value reference 20 is the Real variable 'm1', not an Integer variable",
        ),
        error(
            Controller,
            "`fmi2SetReal` of vr 30 (the Integer switch mode)",
            instantiated,
            |x| x.set_real_vr(&[30], &[2.0]),
            "fmi2SetReal: value reference 30 is the Integer variable 'mode', not a Real variable",
        )
        .stores_nothing(&["mode"]),
        error(
            All,
            "`fmi2SetReal` with value = NULL, nvr = 1",
            instantiated,
            |x| {
                x.raw(Raw::SetReal {
                    vr: Some(&[1]),
                    nvr: 1,
                    value: None,
                })
            },
            "fmi2SetReal: value is NULL but nvr = 1",
        )
        .stores_nothing(&[WATCHED]),
        error(
            All,
            "`fmi2GetReal` with vr = NULL, nvr = 2",
            initialized,
            |x| {
                x.raw(Raw::GetReal {
                    vr: None,
                    nvr: 2,
                    value: Some(&mut [0.0; 2]),
                })
            },
            "fmi2GetReal: vr is NULL but nvr = 2",
        ),
        answer(
            All,
            "`fmi2GetReal` with NULL arrays and nvr = 0 (accepted)",
            initialized,
            |x| {
                x.raw(Raw::GetReal {
                    vr: None,
                    nvr: 0,
                    value: None,
                })
            },
            st(OK),
            "",
            "StepComplete",
        ),
        // Non-finite values
        error(
            Plant,
            "`fmi2SetReal` tau1 = NaN (StepComplete)",
            stepped,
            |x| x.set_real(&["tau1"], &[f64::NAN]),
            "fmi2SetReal: 'tau1' (vr 1) = NaN rejected: not a finite number",
        )
        .stores_nothing(&["tau1", "theta1"]),
        error(
            Controller,
            "`fmi2SetReal` theta1 = inf (StepComplete)",
            stepped,
            |x| x.set_real(&["theta1"], &[f64::INFINITY]),
            "fmi2SetReal: 'theta1' (vr 1) = inf rejected: not a finite number",
        )
        .stores_nothing(&["theta1", "tau1"]),
        error(
            Plant,
            "`fmi2SetReal` m1 = NaN",
            instantiated,
            |x| x.set_real(&["m1"], &[f64::NAN]),
            "fmi2SetReal: 'm1' (vr 20) = NaN rejected: not a finite number",
        )
        .stores_nothing(&["m1"]),
        error(
            Controller,
            "`fmi2SetReal` m1 = NaN",
            instantiated,
            |x| x.set_real(&["m1"], &[f64::NAN]),
            "fmi2SetReal: 'm1' (vr 60) = NaN rejected: not a finite number",
        )
        .stores_nothing(&["m1"]),
        error(
            Plant,
            "`fmi2SetReal` theta1_start = -inf (InitializationMode)",
            in_init,
            |x| x.set_real(&["theta1_start"], &[f64::NEG_INFINITY]),
            "fmi2SetReal: 'theta1_start' (vr 30) = -inf rejected: not a finite number",
        )
        .stores_nothing(&["theta1_start", "theta1"]),
        error(
            Trajectory,
            "`fmi2SetReal` duration = NaN",
            instantiated,
            |x| x.set_real(&["duration"], &[f64::NAN]),
            "fmi2SetReal: 'duration' (vr 42) = NaN rejected: not a finite number",
        )
        .stores_nothing(&["duration"]),
        error(
            Trajectory,
            "`fmi2SetReal` x_center = -inf (InitializationMode)",
            in_init,
            |x| x.set_real(&["x_center"], &[f64::NEG_INFINITY]),
            "fmi2SetReal: 'x_center' (vr 50) = -inf rejected: not a finite number",
        )
        .stores_nothing(&["x_center", WATCHED]),
        // Physical ranges
        error(
            Plant,
            "`fmi2SetReal` m1 = -1",
            instantiated,
            |x| x.set_real(&["m1"], &[-1.0]),
            "fmi2SetReal: 'm1' (vr 20) = -1.0 rejected: below min = 0.0",
        )
        .stores_nothing(&["m1"]),
        error(
            Controller,
            "`fmi2SetReal` m1 = -1",
            instantiated,
            |x| x.set_real(&["m1"], &[-1.0]),
            "fmi2SetReal: 'm1' (vr 60) = -1.0 rejected: below min = 0.0",
        )
        .stores_nothing(&["m1"]),
        error(
            Plant,
            "`fmi2SetReal` tau1 = 0.5 and m1 = -1 in one call",
            instantiated,
            |x| x.set_real(&["tau1", "m1"], &[0.5, -1.0]),
            "fmi2SetReal: 'm1' (vr 20) = -1.0 rejected: below min = 0.0",
        )
        .stores_nothing(&["tau1", "m1"]),
        error(
            Plant,
            "`fmi2SetReal` max_step = 0",
            instantiated,
            |x| x.set_real(&["max_step"], &[0.0]),
            "fmi2SetReal: 'max_step' (vr 40) = 0.0 rejected: below min = 1e-9",
        )
        .stores_nothing(&["max_step"]),
        error(
            Plant,
            "`fmi2SetReal` max_step = 2",
            instantiated,
            |x| x.set_real(&["max_step"], &[2.0]),
            "fmi2SetReal: 'max_step' (vr 40) = 2.0 rejected: above max = 1.0",
        )
        .stores_nothing(&["max_step"]),
        error(
            Controller,
            "`fmi2SetReal` lambda1 = 0",
            instantiated,
            |x| x.set_real(&["lambda1"], &[0.0]),
            "fmi2SetReal: 'lambda1' (vr 40) = 0.0 rejected: must be > 0",
        )
        .stores_nothing(&["lambda1"]),
        error(
            Controller,
            "`fmi2SetReal` lambda1 = -1",
            instantiated,
            |x| x.set_real(&["lambda1"], &[-1.0]),
            "fmi2SetReal: 'lambda1' (vr 40) = -1.0 rejected: below min = 0.0",
        )
        .stores_nothing(&["lambda1"]),
        error(
            Controller,
            "`fmi2SetReal` theta1 = 0.1 and lambda2 = 0 in one call",
            instantiated,
            |x| x.set_real(&["theta1", "lambda2"], &[0.1, 0.0]),
            "fmi2SetReal: 'lambda2' (vr 41) = 0.0 rejected: must be > 0",
        )
        .stores_nothing(&["theta1", "lambda2", "tau1"]),
        error(
            Controller,
            "`fmi2SetInteger` n1 = 2",
            instantiated,
            |x| x.set_integer(&["n1"], &[2]),
            "fmi2SetInteger: 'n1' (vr 42) = 2 rejected: below min = 3",
        )
        .stores_nothing(&["n1"]),
        error(
            Controller,
            "`fmi2SetInteger` n1 = 7",
            instantiated,
            |x| x.set_integer(&["n1"], &[7]),
            "fmi2SetInteger: 'n1' (vr 42) = 7 rejected: above max = 6",
        )
        .stores_nothing(&["n1"]),
        error(
            Controller,
            "`fmi2SetReal` N = 0",
            instantiated,
            |x| x.set_real(&["N"], &[0.0]),
            "fmi2SetReal: 'N' (vr 56) = 0.0 rejected: must be > 0",
        )
        .stores_nothing(&["N"]),
        error(
            Controller,
            "`fmi2SetInteger` mode = 3",
            instantiated,
            |x| x.set_integer(&["mode"], &[3]),
            "fmi2SetInteger: 'mode' (vr 30) = 3 rejected: above max = 2 (Control law: 1 = IMC",
        )
        .stores_nothing(&["mode"]),
        error(
            Controller,
            "`fmi2SetInteger` structure = 0",
            instantiated,
            |x| x.set_integer(&["structure"], &[0]),
            "fmi2SetInteger: 'structure' (vr 31) = 0 rejected: below min = 1 (IMC realisation: 1 = \
             classical",
        )
        .stores_nothing(&["structure"]),
        error(
            Controller,
            "`fmi2SetInteger` master_delay = 2",
            instantiated,
            |x| x.set_integer(&["master_delay"], &[2]),
            "fmi2SetInteger: 'master_delay' (vr 33) = 2 rejected: above max = 1 (The older \
             form of master_algorithm",
        )
        .stores_nothing(&["master_delay"]),
        error(
            Controller,
            "`fmi2SetInteger` master_algorithm = 5",
            instantiated,
            |x| x.set_integer(&["master_algorithm"], &[5]),
            "fmi2SetInteger: 'master_algorithm' (vr 34) = 5 rejected: above max = 4 (The \
             co-simulation master's algorithm: 0 (default) = automatic",
        )
        .stores_nothing(&["master_algorithm"]),
        error(
            Controller,
            "`fmi2SetInteger` of the fixed parameter master_delay = 1 after initialization",
            stepped,
            |x| x.set_integer(&["master_delay"], &[1]),
            "fmi2SetInteger: cannot set 'master_delay' (vr 33) in state StepComplete: a fixed \
             parameter cannot be set after initialization",
        )
        .stores_nothing(&["master_delay"]),
        error(
            Plant,
            "`fmi2ExitInitializationMode` with l1 = h1 = 0 (each valid, J0 singular)",
            |x| {
                instantiated(x);
                must(x.set_real(&["l1", "h1"], &[0.0, 0.0]));
                must(x.setup_experiment(0.0, Some(STOP)));
                must(x.enter());
            },
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: mass matrix J0(theta) is not \
             symmetric positive definite",
        ),
        error(
            Controller,
            "`fmi2ExitInitializationMode` with l1 = h1 = 0 (each valid, J singular)",
            |x| {
                instantiated(x);
                must(x.set_real(&["l1", "h1"], &[0.0, 0.0]));
                must(x.setup_experiment(0.0, Some(STOP)));
                must(x.enter());
            },
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: nominal inertia matrix J = … is \
             not positive definite",
        ),
        error(
            Controller,
            "`fmi2ExitInitializationMode` with master_delay = 1 and master_algorithm = 3",
            |x| {
                instantiated(x);
                must(x.set_integer(&["master_delay", "master_algorithm"], &[1, 3]));
                must(x.setup_experiment(0.0, Some(STOP)));
                must(x.enter());
            },
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: master_delay = 1 and \
             master_algorithm = 3 contradict each other: set one of them",
        ),
        error(
            Trajectory,
            "`fmi2SetReal` l1 = 0",
            instantiated,
            |x| x.set_real(&["l1"], &[0.0]),
            "fmi2SetReal: 'l1' (vr 22) = 0.0 rejected: must be > 0",
        )
        .stores_nothing(&["l1", WATCHED]),
        error(
            Trajectory,
            "`fmi2SetReal` margin = -0.001",
            instantiated,
            |x| x.set_real(&["margin"], &[-0.001]),
            "fmi2SetReal: 'margin' (vr 60) = -0.001 rejected: below min = 0.0",
        )
        .stores_nothing(&["margin"]),
        error(
            Trajectory,
            "`fmi2SetReal` theta2_start = 2e6",
            instantiated,
            |x| x.set_real(&["theta2_start"], &[2e6]),
            "fmi2SetReal: 'theta2_start' (vr 31) = 2000000.0 rejected: above max = 1000000.0",
        )
        .stores_nothing(&["theta2_start", WATCHED]),
        error(
            Trajectory,
            "`fmi2SetReal` x_end = 0.2 and l2 = 0 in one call",
            instantiated,
            |x| x.set_real(&["x_end", "l2"], &[0.2, 0.0]),
            "fmi2SetReal: 'l2' (vr 23) = 0.0 rejected: must be > 0",
        )
        .stores_nothing(&["x_end", "l2", WATCHED]),
        error(
            Trajectory,
            "`fmi2SetInteger` path = 4",
            instantiated,
            |x| x.set_integer(&["path"], &[4]),
            "fmi2SetInteger: 'path' (vr 20) = 4 rejected: above max = 3 (Path of the tip: 1 = \
             hold",
        )
        .stores_nothing(&["path"]),
        error(
            Trajectory,
            "`fmi2SetInteger` elbow = 3",
            instantiated,
            |x| x.set_integer(&["elbow"], &[3]),
            "fmi2SetInteger: 'elbow' (vr 21) = 3 rejected: above max = 2 (Inverse-kinematics \
             branch",
        )
        .stores_nothing(&["elbow"]),
        error(
            Trajectory,
            "`fmi2SetInteger` elbow = -1",
            instantiated,
            |x| x.set_integer(&["elbow"], &[-1]),
            "fmi2SetInteger: 'elbow' (vr 21) = -1 rejected: below min = 0",
        )
        .stores_nothing(&["elbow"]),
        error(
            Trajectory,
            "`fmi2ExitInitializationMode`: a line to x_end = 0.3 m (leaves the workspace)",
            |x| trajectory_in_init(x, 2, &[("x_end", 0.3)]),
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: the path leaves the workspace at \
             t = 0.353304 s, point (0.208329, 0.140000) m, and is farthest out at t = 0.600000 \
             s, point (0.300000, 0.140000) m: r = 0.331059 m > L1 + L2 - margin = 0.251000 m",
        )
        .stores_nothing(&[WATCHED]),
        error(
            Trajectory,
            "`fmi2ExitInitializationMode` with elbow = 2, start pose on the branch 1",
            |x| {
                instantiated(x);
                must(x.set_integer(&["elbow"], &[2]));
                must(x.setup_experiment(0.0, Some(STOP)));
                must(x.enter());
            },
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: elbow = 2 asks for theta2 - \
             theta1 in (-pi, 0), but the start pose has theta2_start - theta1_start = \
             1.5707963267948966 rad (sin = …): the branch does not contain the start pose",
        )
        .stores_nothing(&[WATCHED]),
        error(
            Trajectory,
            "`fmi2ExitInitializationMode`: a circle centred on the start point (radius 0)",
            zero_radius_circle,
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: the circle's radius (distance \
             from the center (0.112, 0.14) m to the start point (0.112, 0.14) m) is 0 m, not > 0",
        )
        .stores_nothing(&[WATCHED]),
        error(
            Trajectory,
            "`fmi2ExitInitializationMode` with theta2_start = 0 (stretched start pose)",
            |x| trajectory_in_init(x, 1, &[("theta2_start", 0.0)]),
            |x| x.exit(),
            "fmi2ExitInitializationMode: parameters rejected: the start pose (theta1_start, \
             theta2_start) puts the tip at (0.000000, 0.252000) m, outside the workspace: r = \
             0.252000 m > L1 + L2 - margin = 0.251000 m",
        )
        .stores_nothing(&[WATCHED]),
        // fmi2SetupExperiment
        error(
            All,
            "`fmi2SetupExperiment` with stopTime < startTime",
            instantiated,
            |x| x.setup_experiment(0.0, Some(-1.0)),
            "fmi2SetupExperiment: stopTime = -1.0 must be finite and >= startTime = 0.0",
        ),
        error(
            All,
            "`fmi2SetupExperiment` with startTime = NaN",
            instantiated,
            |x| x.setup_experiment(f64::NAN, None),
            "fmi2SetupExperiment: startTime = NaN is not finite",
        ),
        error(
            All,
            "`fmi2SetupExperiment` with tolerance = 0 (defined)",
            instantiated,
            |x| {
                x.raw(Raw::SetupExperiment {
                    tolerance_defined: true,
                    tolerance: 0.0,
                    start: 0.0,
                    stop_defined: false,
                    stop: 0.0,
                })
            },
            "fmi2SetupExperiment: tolerance = 0.0 must be finite and > 0",
        ),
        // fmi2DoStep
        error(
            All,
            "`fmi2DoStep` before initialization",
            instantiated,
            |x| x.step(0.0, H),
            "fmi2DoStep: illegal call sequence (state Instantiated)",
        ),
        error(
            All,
            "`fmi2DoStep` in initialization mode",
            in_init,
            |x| x.step(0.0, H),
            "fmi2DoStep: illegal call sequence (state InitializationMode)",
        ),
        error(
            All,
            "`fmi2DoStep` after `fmi2Terminate`",
            terminated,
            |x| x.step(T_STEPPED, H),
            "fmi2DoStep: illegal call sequence (state Terminated)",
        ),
        error(
            All,
            "`fmi2DoStep` at t = 0.5 instead of 0",
            initialized,
            |x| x.step(0.5, H),
            "fmi2DoStep: currentCommunicationPoint = 0.5 but expected 0.0",
        )
        .stores_nothing(&[WATCHED]),
        error(
            All,
            "`fmi2DoStep` at t = NaN",
            initialized,
            |x| x.step(f64::NAN, H),
            "fmi2DoStep: currentCommunicationPoint = NaN but expected 0.0",
        ),
        error(
            All,
            "`fmi2DoStep` with h = 0",
            initialized,
            |x| x.step(0.0, 0.0),
            "fmi2DoStep: communicationStepSize = 0.0 must be finite and > 0",
        ),
        error(
            All,
            "`fmi2DoStep` with h = -0.001",
            initialized,
            |x| x.step(0.0, -H),
            "fmi2DoStep: communicationStepSize = -0.001 must be finite and > 0",
        ),
        error(
            All,
            "`fmi2DoStep` with h = NaN",
            initialized,
            |x| x.step(0.0, f64::NAN),
            "fmi2DoStep: communicationStepSize = NaN must be finite and > 0",
        ),
        error(
            All,
            "`fmi2DoStep(0, 1.5)` past stopTime = 1",
            initialized,
            |x| x.step(0.0, 1.5),
            "fmi2DoStep: currentCommunicationPoint + communicationStepSize = 1.5 is past \
             stopTime = 1.0",
        )
        .stores_nothing(&[WATCHED]),
        answer(
            Plant,
            "`fmi2DoStep` with tau1 = 1e300 (the step overflows)",
            huge_torque,
            |x| x.step(T_STEPPED, H),
            st(DISCARD),
            "fmi2DoStep: step from t = 0.01 with h = 0.001 failed: non-finite value in the \
             SCARA dynamics (tau1 = 1e300, …); the FMU keeps the state at t = 0.01 and cannot \
             continue (fmi2Terminated = true)",
            "StepFailed",
        )
        .stores_nothing(&["theta1", "theta2", "omega1", "omega2", "x", "y"])
        .check(terminated_at_step_start),
        answer(
            Controller,
            "`fmi2DoStep` after theta1_ref = 0.5 is set while reference = 1 (the internal step \
             ignores it: the values of ScaraTrajectory.ssp dropped)",
            |x| {
                stepped(x);
                must(x.set_real(&["theta1_ref"], &[0.5]));
            },
            |x| x.step(T_STEPPED, H),
            st(WARNING),
            "fmi2DoStep: theta1_ref = 0.5, theta2_ref = 0.0 are set (at t = 0.01) but reference \
             = 1 (the internal step) ignores them: set reference = 2 to follow them",
            "StepComplete",
        ),
        error(
            Plant,
            "`fmi2DoStep` again after a discarded step",
            |x| {
                huge_torque(x);
                assert_eq!(x.step(T_STEPPED, H), st(DISCARD));
            },
            |x| x.step(T_STEPPED, H),
            "fmi2DoStep: illegal call sequence (state StepFailed)",
        ),
        error(
            Controller,
            "`fmi2SetReal` theta1 = 1e308 (beyond the input range ±1e6 rad)",
            stepped,
            |x| x.set_real(&["theta1"], &[1e308]),
            "fmi2SetReal: 'theta1' (vr 1) = 1e308 rejected: above max = 1000000.0",
        )
        .stores_nothing(&["theta1", "tau1"]),
        // Status queries
        answer(
            All,
            "`fmi2GetRealStatus(fmi2Terminated)`",
            stepped,
            |x| x.real_status(fmi2Terminated).0,
            st(DISCARD),
            "fmi2GetRealStatus: status kind 3 is not a Real status (only \
             fmi2LastSuccessfulTime = 2)",
            "StepComplete",
        ),
        answer(
            All,
            "`fmi2GetBooleanStatus(fmi2LastSuccessfulTime)`",
            stepped,
            |x| x.boolean_status(fmi2LastSuccessfulTime).0,
            st(DISCARD),
            "fmi2GetBooleanStatus: status kind 2 is not a Boolean status (only fmi2Terminated \
             = 3)",
            "StepComplete",
        ),
        answer(
            All,
            "`fmi2GetStatus(fmi2DoStepStatus)`",
            stepped,
            |x| {
                let mut v = OK.to_raw();
                x.raw(Raw::GetStatus {
                    kind: fmi2DoStepStatus,
                    value: Some(&mut v),
                })
            },
            st(DISCARD),
            "fmi2GetStatus: status kind 0 is not available: steps never run asynchronously",
            "StepComplete",
        ),
        answer(
            All,
            "`fmi2GetIntegerStatus(fmi2LastSuccessfulTime)`",
            stepped,
            |x| {
                let mut v = 0;
                x.raw(Raw::GetIntegerStatus {
                    kind: fmi2LastSuccessfulTime,
                    value: Some(&mut v),
                })
            },
            st(DISCARD),
            "fmi2GetIntegerStatus: status kind 2 is not available",
            "StepComplete",
        ),
        answer(
            All,
            "`fmi2GetStringStatus(fmi2PendingStatus)`",
            stepped,
            |x| {
                let mut v = None;
                x.raw(Raw::GetStringStatus {
                    kind: fmi2PendingStatus,
                    value: Some(&mut v),
                })
            },
            st(DISCARD),
            "fmi2GetStringStatus: status kind 1 is not available",
            "StepComplete",
        ),
        error(
            All,
            "`fmi2GetRealStatus` with value = NULL",
            stepped,
            |x| {
                x.raw(Raw::GetRealStatus {
                    kind: fmi2LastSuccessfulTime,
                    value: None,
                })
            },
            "fmi2GetRealStatus: value is NULL",
        ),
        error(
            All,
            "`fmi2GetRealStatus` before initialization",
            instantiated,
            |x| x.real_status(fmi2LastSuccessfulTime).0,
            "fmi2GetRealStatus: illegal call sequence (state Instantiated)",
        ),
        // FMU state
        error(
            All,
            "`fmi2DeSerializeFMUstate` of 64 random bytes",
            |x| {
                stepped(x);
                let mut r: u64 = 0x2545_f491_4f6c_dd1d;
                x.bytes = (0..64)
                    .map(|_| {
                        r ^= r << 13;
                        r ^= r >> 7;
                        r ^= r << 17;
                        r.to_le_bytes()[0]
                    })
                    .collect();
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: not a serialized FMU state \
             of this FMU (wrong magic)",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of the first 20 bytes of a valid state",
            |x| {
                serialized(x);
                x.bytes.truncate(20);
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: 20 bytes is too short for a \
             serialized FMU state (at least 36)",
        )
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of a valid state without its last byte",
            |x| {
                serialized(x);
                x.bytes.pop();
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: size is … bytes but the \
             header announces …",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of the other FMU's state",
            |x| {
                stepped(x);
                let other = x.libs.other(x.which);
                let h = x.helper(other, 0.01);
                let s = h.get_state();
                x.bytes = h.serialize(s);
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: the serialized FMU state \
             belongs to another FMU (not <FMU> {…})",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of a valid state with one bit flipped",
            |x| {
                serialized(x);
                let mid = x.bytes.len() / 2;
                x.bytes[mid] ^= 0x10;
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: checksum mismatch: the \
             serialized FMU state is corrupted",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` of a valid state with format version 9",
            |x| {
                serialized(x);
                x.bytes[8] = 9;
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: serialized FMU state format \
             version 9 is not supported (expected 3)",
        )
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate`: interface (fmi2Type) 9, checksum recomputed",
            |x| {
                serialized(x);
                // Payload: the interface first (fmi2ModelExchange 0, fmi2CoSimulation 1).
                x.bytes[HEADER] = 9;
                x.bytes = with_checksum(std::mem::take(&mut x.bytes));
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: invalid interface 9 for <FMU>",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate`: lifecycle state 9, checksum recomputed",
            |x| {
                serialized(x);
                x.bytes[HEADER + 1] = 9;
                x.bytes = with_checksum(std::mem::take(&mut x.bytes));
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: invalid lifecycle state 9 for \
             a Co-Simulation instance",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate`: a Co-Simulation state in Event Mode (lifecycle 8), \
             checksum recomputed",
            |x| {
                serialized(x);
                x.bytes[HEADER + 1] = 8;
                x.bytes = with_checksum(std::mem::take(&mut x.bytes));
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: invalid lifecycle state 8 for \
             a Co-Simulation instance",
        )
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate`: time = NaN, checksum recomputed",
            |x| {
                serialized(x);
                // Payload: interface u8, state u8, start f64, stop defined u8, stop f64,
                // tolerance defined u8, tolerance f64, then the time.
                let at = HEADER + 1 + 1 + 8 + 1 + 8 + 1 + 8;
                x.bytes[at..at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
                x.bytes = with_checksum(std::mem::take(&mut x.bytes));
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: time = NaN is not finite",
        )
        .stores_nothing(&[WATCHED])
        .check(slot_stays_null),
        error(
            Trajectory,
            "`fmi2DeSerializeFMUstate`: path = 4, checksum recomputed",
            |x| {
                serialized(x);
                // The stored variables follow the lifecycle data, `path` first.
                let at = HEADER + SIM_LEN;
                assert_eq!(
                    x.bytes[at..at + 4],
                    2i32.to_le_bytes(),
                    "path is not at {at}"
                );
                x.bytes[at..at + 4].copy_from_slice(&4i32.to_le_bytes());
                x.bytes = with_checksum(std::mem::take(&mut x.bytes));
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: path = 4 (vr 20) rejected: \
             above max = 3",
        )
        .stores_nothing(&["path", WATCHED])
        .check(slot_stays_null),
        error(
            Trajectory,
            "`fmi2DeSerializeFMUstate`: x_end = 0.3 m (the line leaves the workspace), \
             checksum recomputed",
            |x| {
                serialized(x);
                let old = 0.162f64.to_le_bytes();
                let at: Vec<usize> = (HEADER..x.bytes.len() - 8)
                    .filter(|&i| x.bytes[i..].starts_with(&old))
                    .collect();
                assert_eq!(at.len(), 1, "x_end = 0.162 is not stored exactly once");
                x.bytes[at[0]..at[0] + 8].copy_from_slice(&0.3f64.to_le_bytes());
                x.bytes = with_checksum(std::mem::take(&mut x.bytes));
            },
            deserialize_bytes,
            "fmi2DeSerializeFMUstate: invalid serialized FMU state: the path leaves the \
             workspace at t = … s, point (…) m",
        )
        .stores_nothing(&["x_end", WATCHED])
        .check(slot_stays_null),
        error(
            All,
            "`fmi2DeSerializeFMUstate` with serializedState = NULL, size = 64",
            stepped,
            |x| {
                let mut slot = null_mut();
                let s = x.raw(Raw::DeSerializeFmuState {
                    bytes: None,
                    size: 64,
                    slot: Some(&mut slot),
                });
                x.slot = slot;
                s
            },
            "fmi2DeSerializeFMUstate: serializedState is NULL",
        )
        .check(slot_stays_null),
        error(
            All,
            "`fmi2SetFMUstate` with a state of another instance",
            with_foreign_state,
            |x| x.raw(Raw::SetFmuState { state: x.foreign }),
            "fmi2SetFMUstate: 0x… is not a live FMU state of this instance",
        )
        .stores_nothing(&[WATCHED])
        .check(foreign_state_intact),
        error(
            All,
            "`fmi2SetFMUstate(NULL)`",
            stepped,
            |x| x.raw(Raw::SetFmuState { state: null_mut() }),
            "fmi2SetFMUstate: 0x0 is not a live FMU state of this instance",
        )
        .stores_nothing(&[WATCHED]),
        error(
            All,
            "`fmi2FreeFMUstate` of a state of another instance",
            with_foreign_state,
            |x| {
                let mut s = x.foreign;
                let r = x.raw(Raw::FreeFmuState { slot: Some(&mut s) });
                assert_eq!(s, x.foreign, "the slot was changed");
                r
            },
            "fmi2FreeFMUstate: 0x… is not a live FMU state of this instance",
        )
        .check(foreign_state_intact),
        error(
            All,
            "`fmi2SerializeFMUstate` with size = 4",
            serialized,
            |x| {
                let mut buf = [0u8; 4];
                x.raw(Raw::SerializeFmuState {
                    state: x.state,
                    buffer: Some(&mut buf),
                    size: 4,
                })
            },
            "fmi2SerializeFMUstate: size = 4 but the serialized FMU state has … bytes \
             (fmi2SerializedFMUstateSize)",
        ),
        error(
            All,
            "`fmi2GetFMUstate` with FMUstate = NULL",
            stepped,
            |x| x.raw(Raw::GetFmuState { slot: None }),
            "fmi2GetFMUstate: FMUstate is NULL",
        ),
        // Logging
        error(
            All,
            "`fmi2SetDebugLogging(on, [logEvents, logNope])`, logging off",
            |x| {
                assert_eq!(
                    x.try_instantiate(|a| a.logging_on = false),
                    Answer::Instance
                )
            },
            |x| {
                x.raw(Raw::SetDebugLogging {
                    on: true,
                    n: 2,
                    categories: Some(&[Some(c"logEvents"), Some(c"logNope")]),
                })
            },
            "fmi2SetDebugLogging: unknown log category \"logNope\"; valid categories are: \
             logEvents, logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal, \
             logAll",
        )
        .check(events_still_off),
        error(
            All,
            "`fmi2SetDebugLogging` with categories = NULL, nCategories = 1",
            instantiated,
            |x| {
                x.raw(Raw::SetDebugLogging {
                    on: true,
                    n: 1,
                    categories: None,
                })
            },
            "fmi2SetDebugLogging: categories is NULL but nCategories = 1",
        ),
        // Unsupported functions
        error(
            All,
            "`fmi2GetDirectionalDerivative`",
            initialized,
            |x| {
                x.raw(Raw::GetDirectionalDerivative {
                    unknowns: None,
                    n_unknown: 0,
                    knowns: None,
                    n_known: 0,
                    dv_known: None,
                    dv_unknown: None,
                })
            },
            "fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=\"false\")",
        ),
        error(
            All,
            "`fmi2SetRealInputDerivatives`",
            initialized,
            |x| {
                x.raw(Raw::SetRealInputDerivatives {
                    vr: Some(&[1]),
                    nvr: 1,
                    order: Some(&[1]),
                    value: Some(&[1.0]),
                })
            },
            "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=\"false\")",
        ),
        error(
            All,
            "`fmi2GetRealOutputDerivatives`",
            stepped,
            |x| {
                x.raw(Raw::GetRealOutputDerivatives {
                    vr: Some(&[10]),
                    nvr: 1,
                    order: Some(&[1]),
                    value: Some(&mut [0.0]),
                })
            },
            "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=\"0\")",
        ),
        error(
            All,
            "`fmi2CancelStep` (no asynchronous steps)",
            stepped,
            |x| x.cancel_step(),
            "fmi2CancelStep: illegal call sequence (state StepComplete)",
        ),
        // No instance
        answer(
            All,
            "`fmi2DoStep` on a NULL instance",
            nothing,
            |x| x.step(0.0, H),
            st(ERROR),
            "",
            "",
        )
        .no_instance(),
    ]
}

fn deserialize_bytes(x: &mut Ctx<'_>) -> Answer {
    let bytes = std::mem::take(&mut x.bytes);
    let mut slot = null_mut();
    let a = x.deserialize(&bytes, &mut slot);
    x.slot = slot;
    a
}

// ---------------------------------------------------------------------------------------
// Running a row
// ---------------------------------------------------------------------------------------

/// True if `text` contains `pattern`, where `…` matches any text and `<FMU>` is `id`.
fn matches(text: &str, pattern: &str, id: &str) -> bool {
    let pattern = pattern.replace("<FMU>", id);
    let mut rest = text;
    for piece in pattern.split('…') {
        match rest.find(piece) {
            Some(at) => rest = &rest[at + piece.len()..],
            None => return false,
        }
    }
    true
}

fn messages(x: &Ctx<'_>) -> Vec<FmuMessage> {
    let mut m = take_messages(&x.name);
    if x.log_as != x.name {
        m.extend(take_messages(&x.log_as));
    }
    m
}

fn show(messages: &[FmuMessage]) -> String {
    messages
        .iter()
        .map(|m| format!("\n  [{} {}] {}", m.instance, m.level, m.text))
        .collect()
}

/// The expected message (or none) was logged by the call.
fn assert_logged(x: &Ctx<'_>, case: &Case, got: &[FmuMessage]) {
    let id = &x.lib().id;
    if case.expected_log.is_empty() {
        assert!(got.is_empty(), "expected no message, got:{}", show(got));
        return;
    }
    let hit = got
        .iter()
        .find(|m| matches(&m.text, case.expected_log, id))
        .unwrap_or_else(|| {
            panic!(
                "no message containing {:?}; got:{}",
                case.expected_log,
                show(got)
            )
        });
    assert_eq!(
        hit.instance, x.log_as,
        "logged under the wrong instance name"
    );
    assert_eq!(
        hit.level,
        case.expected_status.level(),
        "level of {:?}",
        hit.text
    );
}

/// In Error: Get*, the FMU-state functions and SetDebugLogging work, the rest is refused.
fn assert_error_state_rules(x: &mut Ctx<'_>) {
    if x.me {
        return assert_me_error_state_rules(x);
    }
    let ok = st(OK);
    let (vr, nvr) = (None, 0);
    let r = x.raw(Raw::GetReal {
        vr,
        nvr,
        value: None,
    });
    assert_eq!(r, ok, "GetReal");
    let r = x.raw(Raw::GetInteger {
        vr,
        nvr,
        value: None,
    });
    assert_eq!(r, ok, "GetInteger");
    let r = x.raw(Raw::GetBoolean {
        vr,
        nvr,
        value: None,
    });
    assert_eq!(r, ok, "GetBoolean");
    let r = x.raw(Raw::GetString {
        vr,
        nvr,
        value: None,
    });
    assert_eq!(r, ok, "GetString");
    let mut s: fmi2FMUstate = null_mut();
    let r = x.raw(Raw::GetFmuState { slot: Some(&mut s) });
    assert_eq!(r, ok, "GetFMUstate");
    let mut size = 0;
    let r = x.raw(Raw::SerializedFmuStateSize {
        state: s,
        size: Some(&mut size),
    });
    assert_eq!(r, ok, "SerializedFMUstateSize");
    assert_eq!(x.raw(Raw::SetFmuState { state: s }), ok, "SetFMUstate");
    let r = x.raw(Raw::FreeFmuState { slot: Some(&mut s) });
    assert_eq!(r, ok, "FreeFMUstate");
    let r = x.raw(Raw::SetDebugLogging {
        on: true,
        n: 0,
        categories: None,
    });
    assert_eq!(r, ok, "SetDebugLogging");
    take_messages(&x.name);
    let refused: [(&str, Call); 7] = [
        ("fmi2SetReal", |x| {
            x.raw(Raw::SetReal {
                vr: None,
                nvr: 0,
                value: None,
            })
        }),
        ("fmi2SetupExperiment", |x| x.setup_experiment(0.0, None)),
        ("fmi2EnterInitializationMode", |x| x.enter()),
        ("fmi2ExitInitializationMode", |x| x.exit()),
        ("fmi2DoStep", |x| x.step(0.0, H)),
        ("fmi2Terminate", |x| x.terminate()),
        ("fmi2GetRealStatus", |x| {
            x.real_status(fmi2LastSuccessfulTime).0
        }),
    ];
    for (name, call) in refused {
        assert_eq!(call(x), st(ERROR), "{name} in Error");
        let log = take_messages(&x.name);
        let want = format!("{name}: illegal call sequence (state Error)");
        assert!(
            log.iter().any(|m| m.text.contains(&want)),
            "{want:?} not in{}",
            show(&log)
        );
    }
}

/// Model Exchange, in Error: the Get functions (Get*, GetContinuousStates, GetDerivatives,
/// GetEventIndicators, GetNominalsOfContinuousStates), the FMU-state functions and
/// SetDebugLogging work; SetReal, the lifecycle and the other ME calls are refused as illegal
/// in Error.
fn assert_me_error_state_rules(x: &mut Ctx<'_>) {
    let ok = st(OK);
    let r = x.raw(Raw::GetReal {
        vr: None,
        nvr: 0,
        value: None,
    });
    assert_eq!(r, ok, "GetReal");
    let n = x.nx();
    let mut v = vec![0.0; n];
    assert_eq!(
        x.raw(Raw::GetContinuousStates {
            x: Some(&mut v),
            nx: n,
        }),
        ok,
        "GetContinuousStates"
    );
    assert_eq!(
        x.raw(Raw::GetDerivatives {
            dx: Some(&mut v),
            nx: n,
        }),
        ok,
        "GetDerivatives"
    );
    assert_eq!(
        x.raw(Raw::GetNominalsOfContinuousStates {
            x: Some(&mut v),
            nx: n,
        }),
        ok,
        "GetNominalsOfContinuousStates"
    );
    assert_eq!(
        x.raw(Raw::GetEventIndicators { z: None, ni: 0 }),
        ok,
        "GetEventIndicators"
    );
    let mut s: fmi2FMUstate = null_mut();
    let r = x.raw(Raw::GetFmuState { slot: Some(&mut s) });
    assert_eq!(r, ok, "GetFMUstate");
    assert_eq!(x.raw(Raw::SetFmuState { state: s }), ok, "SetFMUstate");
    let r = x.raw(Raw::FreeFmuState { slot: Some(&mut s) });
    assert_eq!(r, ok, "FreeFMUstate");
    let r = x.raw(Raw::SetDebugLogging {
        on: true,
        n: 0,
        categories: None,
    });
    assert_eq!(r, ok, "SetDebugLogging");
    take_messages(&x.name);
    let refused: [(&str, Call); 9] = [
        ("fmi2SetReal", |x| {
            x.raw(Raw::SetReal {
                vr: None,
                nvr: 0,
                value: None,
            })
        }),
        ("fmi2SetupExperiment", |x| x.setup_experiment(0.0, None)),
        ("fmi2ExitInitializationMode", |x| x.exit()),
        ("fmi2Terminate", |x| x.terminate()),
        ("fmi2SetTime", |x| x.set_time(T_STEPPED)),
        ("fmi2SetContinuousStates", |x| {
            let s = vec![0.0; x.nx()];
            x.set_states(&s)
        }),
        ("fmi2EnterEventMode", |x| x.raw(Raw::EnterEventMode)),
        ("fmi2EnterContinuousTimeMode", |x| {
            x.raw(Raw::EnterContinuousTimeMode)
        }),
        ("fmi2CompletedIntegratorStep", |x| x.completed_step()),
    ];
    for (name, call) in refused {
        assert_eq!(call(x), st(ERROR), "{name} in Error");
        let log = take_messages(&x.name);
        let want = format!("{name}: illegal call sequence (state Error)");
        assert!(
            log.iter().any(|m| m.text.contains(&want)),
            "{want:?} not in{}",
            show(&log)
        );
    }
}

/// `fmi2CancelStep` is never legal: it logs the state it was called in (then the instance is
/// in Error). On a Model Exchange instance (where CancelStep is refused as a Co-Simulation
/// function), an ME call illegal in the expected state does the same:
/// `fmi2CompletedIntegratorStep` (legal in Continuous-Time Mode only) for Event Mode,
/// `fmi2EnterContinuousTimeMode` (Event Mode only) otherwise.
fn assert_state(x: &mut Ctx<'_>, state: &str) {
    if x.me {
        take_messages(&x.name);
        let (name, got) = if state == "EventMode" {
            ("fmi2CompletedIntegratorStep", x.completed_step())
        } else {
            (
                "fmi2EnterContinuousTimeMode",
                x.raw(Raw::EnterContinuousTimeMode),
            )
        };
        assert_eq!(got, st(ERROR), "{name}");
        let log = take_messages(&x.name);
        let want = format!("{name}: illegal call sequence (state {state})");
        assert!(
            log.iter().any(|m| m.text.contains(&want)),
            "expected state {state}:{}",
            show(&log)
        );
        return;
    }
    take_messages(&x.name);
    assert_eq!(x.cancel_step(), st(ERROR), "CancelStep");
    let log = take_messages(&x.name);
    let want = format!("fmi2CancelStep: illegal call sequence (state {state})");
    assert!(
        log.iter().any(|m| m.text.contains(&want)),
        "expected state {state}:{}",
        show(&log)
    );
}

/// Reset recovers the instance: a normal initialization and step work (on a Model Exchange
/// instance an ME master's run).
fn assert_recovers(x: &mut Ctx<'_>) {
    assert_eq!(x.reset(), st(OK), "Reset");
    if x.me {
        x.run_me(0.01);
    } else {
        x.run(0.01);
    }
    let watched = x.lib().watched.clone();
    assert_eq!(x.read(&watched).len(), watched.len());
}

fn run_case(libs: &Libs, which: Which, name: &str, case: &Case) {
    let mut x = Ctx::new(libs, which, name);
    (case.setup)(&mut x);
    messages(&x);
    let got = (case.call)(&mut x);
    let log = messages(&x);
    assert_eq!(got, case.expected_status, "answer; log:{}", show(&log));
    assert_logged(&x, case, &log);
    if let Some(check) = case.check {
        check(&mut x);
    }
    if let Some(names) = case.stored_nothing_check {
        let mut twin = Ctx::new(libs, which, &format!("{name}-twin"));
        (case.setup)(&mut twin);
        // Put the twin in the Error state without storing anything, as reading requires.
        assert_eq!(twin.cancel_step(), st(ERROR));
        let names = x.lib().resolve(names);
        assert_eq!(
            x.read(&names),
            twin.read(&names),
            "the rejected call stored something"
        );
    }
    match case.after {
        None => assert!(x.c.is_none(), "an instance was created"),
        Some(state) => {
            assert!(x.c.is_some(), "no instance");
            if state == "Error" {
                assert_error_state_rules(&mut x);
            }
            assert_state(&mut x, state);
            assert_recovers(&mut x);
        }
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_owned()))
        .unwrap_or_else(|| "(panic)".into())
}

#[test]
fn bad_inputs_answer_as_documented() {
    let libs = Libs::load();
    let cases = cases();
    let mut failures = Vec::new();
    let mut runs = 0;
    for (i, case) in cases.iter().enumerate() {
        for &which in case.fmu.each() {
            let name = format!("bad{i}-{}", which.column());
            runs += 1;
            let r = catch_unwind(AssertUnwindSafe(|| run_case(&libs, which, &name, case)));
            if let Err(p) = r {
                failures.push(format!(
                    "row {i} ({}, {}): {}",
                    which.column(),
                    case.input,
                    panic_text(p.as_ref())
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} runs failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// The README table
// ---------------------------------------------------------------------------------------

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The markdown table of `cases`.
fn table(cases: &[Case]) -> String {
    let mut out =
        String::from("| FMU | input | status | log message (substring) |\n|---|---|---|---|\n");
    for c in cases {
        let mut status = c.expected_status.cell();
        match c.after {
            Some("Error") | None => {}
            Some(state) => status.push_str(&format!(", then {state}")),
        }
        let log = if c.expected_log.is_empty() {
            "(none)".to_owned()
        } else {
            format!("`{}`", c.expected_log)
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            c.fmu.column(),
            cell(c.input),
            cell(&status),
            cell(&log)
        ));
    }
    out
}

#[test]
fn readme_table_is_rendered_from_the_cases() {
    integration_tests::generated::check_block(
        "docs/reliability.md",
        "bad-inputs",
        &table(&cases()),
        "cargo test -p integration-tests --test bad_inputs",
    );
}

#[test]
fn pattern_matching() {
    assert!(matches("fmi2X: a 0x12 b", "fmi2X: a 0x… b", "P"));
    assert!(matches(
        "x GUID \"{1}\" does not match P (",
        "GUID \"{…}\" does not match <FMU>",
        "P"
    ));
    assert!(!matches("b a", "a…b", "P"));
    assert!(!matches("abc", "abd", "P"));
}

// ---------------------------------------------------------------------------------------
// FMI 3.0
// ---------------------------------------------------------------------------------------

/// The FMI 3.0 rows: each bad input run on the shared library of the packaged FMI 3.0 archive
/// (`target/fmu/fmi3/<id>.fmu`, `binaries/x86_64-linux/<id>.so`), loaded and called through
/// `fmi2_conformance::fmi3` (its loader resolves the 74 `fmi3*` functions; its raw layer passes
/// the bad arguments as data; its `fmi3LogMessageCallback` collects the messages). Each row is
/// a set-up (calls), the bad call, its documented answer and message; the suite's oracle checks
/// the set-up and the call as well, and after the call every live instance must recover with
/// `fmi3Reset` and run exactly as a fresh one (`fmi2_conformance::fmi3::answer_of`). The table
/// of docs/reliability.md between `<!-- bad-inputs-fmi3:begin -->` and `<!-- bad-inputs-fmi3:end -->`
/// is rendered from [`fmi3_cases`].
mod fmi3_rows {
    use fmi2_conformance::fmi3::input::{
        Call, Count, InitArgs, InstantiateArgs, Kind, NArg, SetVal, StatesArg, TokenArg, Ty,
        Unsupported,
    };
    use fmi2_conformance::fmi3::sequences::{init, me_to_ct, set, step};
    use fmi2_conformance::input::{BytesArg, Inst, SlotArg, StateRef, StepArg, TimeArg, Vr};
    use model_description::{ModelInfo, VarType};

    const A: Inst = Inst::A;
    const B: Inst = Inst::B;
    /// `fmi3Error`.
    pub(super) const ERROR: Option<u32> = Some(3);

    /// One FMI 3.0 bad input, the same answer for all three FMUs.
    pub(super) struct Case3 {
        pub input: &'static str,
        /// The set-up and the bad call, from the FMU's table.
        pub build: fn(&ModelInfo) -> (Vec<Call>, Call),
        /// `None`: NULL from an instantiate function.
        pub status: Option<u32>,
        /// A substring of a message logged with the status (`<FMU>`: the model identifier,
        /// `…`: any text); empty: none expected.
        pub log: &'static str,
    }

    fn first(info: &ModelInfo, pred: impl Fn(&VarType) -> bool) -> Vr {
        let i = info.variables.iter().position(|v| pred(&v.ty)).unwrap_or(0);
        Vr::Var(u8::try_from(i).unwrap())
    }

    fn real(info: &ModelInfo) -> Vr {
        first(info, |t| matches!(t, VarType::Real { .. }))
    }

    fn cs(f: impl FnOnce(&mut InstantiateArgs)) -> Call {
        let mut a = InstantiateArgs::CS;
        f(&mut a);
        Call::Instantiate { slot: B, args: a }
    }

    fn bad_step(t: TimeArg, h: StepArg, null_outs: bool) -> Call {
        Call::DoStep {
            inst: A,
            t,
            h,
            no_set_prior: false,
            null_outs,
        }
    }

    fn me() -> Call {
        Call::Instantiate {
            slot: B,
            args: InstantiateArgs::ME,
        }
    }

    pub(super) fn fmi3_cases() -> Vec<Case3> {
        vec![
            Case3 {
                input: "`fmi3InstantiateCoSimulation` with the other FMU's instantiationToken",
                build: |_| (vec![], cs(|a| a.token = TokenArg::Wrong)),
                status: None,
                log: "fmi3InstantiateCoSimulation: instantiationToken \"{…}\" does not match <FMU>",
            },
            Case3 {
                input: "`fmi3InstantiateCoSimulation` with instantiationToken = NULL",
                build: |_| (vec![], cs(|a| a.token = TokenArg::Null)),
                status: None,
                log: "fmi3InstantiateCoSimulation: instantiationToken is NULL or not UTF-8",
            },
            Case3 {
                input: "`fmi3InstantiateCoSimulation` with eventModeUsed = true",
                build: |_| {
                    (
                        vec![],
                        cs(|a| {
                            a.kind = Kind::CoSimulation {
                                event_mode_used: true,
                                early_return_allowed: false,
                                intermediate_null: false,
                            }
                        }),
                    )
                },
                status: None,
                log: "fmi3InstantiateCoSimulation: eventModeUsed = true, but <FMU> does not offer Event Mode in Co-Simulation (hasEventMode=\"false\")",
            },
            Case3 {
                input: "`fmi3InstantiateScheduledExecution`",
                build: |_| {
                    (
                        vec![],
                        Call::Instantiate {
                            slot: B,
                            args: InstantiateArgs::normal(Kind::ScheduledExecution),
                        },
                    )
                },
                status: None,
                log: "fmi3InstantiateScheduledExecution: <FMU> does not implement Scheduled Execution",
            },
            Case3 {
                input: "`fmi3InstantiateModelExchange` with the other FMU's instantiationToken",
                build: |_| {
                    (
                        vec![],
                        Call::Instantiate {
                            slot: B,
                            args: InstantiateArgs {
                                token: TokenArg::Wrong,
                                ..InstantiateArgs::ME
                            },
                        },
                    )
                },
                status: None,
                log: "fmi3InstantiateModelExchange: instantiationToken \"{…}\" does not match <FMU>",
            },
            Case3 {
                input: "`fmi3EnterInitializationMode` with stopTime < startTime",
                build: |_| {
                    (
                        vec![],
                        Call::EnterInitializationMode {
                            inst: A,
                            args: InitArgs {
                                stop: Some(-1.0),
                                ..InitArgs::OPEN
                            },
                        },
                    )
                },
                status: ERROR,
                log: "fmi3EnterInitializationMode: stopTime = -1.0 must be finite and >= startTime = 0.0",
            },
            Case3 {
                input: "`fmi3DoStep` in Instantiated",
                build: |_| (vec![], step(A)),
                status: ERROR,
                log: "fmi3DoStep: illegal call sequence (the instance is in Instantiated)",
            },
            Case3 {
                input: "`fmi3DoStep` at a currentCommunicationPoint that is not the last step's end",
                build: |_| {
                    (
                        init(A),
                        bad_step(TimeArg::Abs(0.5), StepArg::Small(0), false),
                    )
                },
                status: ERROR,
                log: "fmi3DoStep: currentCommunicationPoint = 0.5 but expected 0.0",
            },
            Case3 {
                input: "`fmi3DoStep` with communicationStepSize = 0",
                build: |_| {
                    (
                        init(A),
                        bad_step(TimeArg::Expected, StepArg::Val(0.0), false),
                    )
                },
                status: ERROR,
                log: "fmi3DoStep: communicationStepSize = 0.0 must be finite and > 0",
            },
            Case3 {
                input: "`fmi3DoStep` past stopTime",
                build: |_| {
                    let mut s = vec![Call::EnterInitializationMode {
                        inst: A,
                        args: InitArgs {
                            stop: Some(1e-3),
                            ..InitArgs::OPEN
                        },
                    }];
                    s.push(Call::ExitInitializationMode { inst: A });
                    (s, bad_step(TimeArg::Expected, StepArg::Small(2), false))
                },
                status: ERROR,
                log: "fmi3DoStep: currentCommunicationPoint + communicationStepSize = 0.01 is past stopTime = 0.001",
            },
            Case3 {
                input: "`fmi3DoStep` with NULL out-arguments (eventHandlingNeeded, …)",
                build: |_| {
                    (
                        init(A),
                        bad_step(TimeArg::Expected, StepArg::Small(0), true),
                    )
                },
                status: ERROR,
                log: "fmi3DoStep: eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime must not be NULL",
            },
            Case3 {
                input: "`fmi3EnterEventMode` on a Co-Simulation instance (no Event Mode)",
                build: |_| (init(A), Call::EnterEventMode { inst: A }),
                status: ERROR,
                log: "fmi3EnterEventMode: <FMU> does not use Event Mode in Co-Simulation",
            },
            Case3 {
                input: "`fmi3EnterStepMode`",
                build: |_| {
                    (
                        init(A),
                        Call::Unsupported {
                            inst: A,
                            which: Unsupported::EnterStepMode,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3EnterStepMode: illegal call sequence (the instance is in Step Mode)",
            },
            Case3 {
                input: "`fmi3GetClock` (no clocks)",
                build: |_| {
                    (
                        init(A),
                        Call::Unsupported {
                            inst: A,
                            which: Unsupported::GetClock,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3GetClock: value reference … is the Float64 variable '…', not a Clock variable",
            },
            Case3 {
                input: "`fmi3EnterConfigurationMode` (no structural parameters)",
                build: |_| {
                    (
                        vec![],
                        Call::Unsupported {
                            inst: A,
                            which: Unsupported::EnterConfigurationMode,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3EnterConfigurationMode: not supported: the FMU has no structural parameters",
            },
            Case3 {
                input: "`fmi3SetFloat64` of the independent variable `time` (vr 1000)",
                build: |_| {
                    (
                        vec![],
                        set(A, Ty::Float64, Vr::Raw(1000), SetVal::Real(1.0)),
                    )
                },
                status: ERROR,
                log: "fmi3SetFloat64: value reference 1000 is the independent variable 'time': it cannot be set",
            },
            Case3 {
                input: "`fmi3GetFloat64` of an unknown value reference",
                build: |_| {
                    (
                        init(A),
                        Call::Get {
                            inst: A,
                            ty: Ty::Float64,
                            vrs: vec![Vr::Raw(9999)],
                            count: Count::Len,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3GetFloat64: unknown value reference 9999: <FMU> has no Float64 variable with it",
            },
            Case3 {
                input: "`fmi3GetFloat64` with nValues ≠ nValueReferences",
                build: |info| {
                    (
                        init(A),
                        Call::Get {
                            inst: A,
                            ty: Ty::Float64,
                            vrs: vec![real(info)],
                            count: Count::ValuesMismatch,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3GetFloat64: nValues = 2, but the 1 value references name 1 scalar values",
            },
            Case3 {
                input: "`fmi3GetFloat64` with nValueReferences = SIZE_MAX and NULL arrays",
                build: |info| {
                    (
                        init(A),
                        Call::Get {
                            inst: A,
                            ty: Ty::Float64,
                            vrs: vec![real(info)],
                            count: Count::HugeNull,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3GetFloat64: valueReferences is NULL but nValueReferences = 18446744073709551615",
            },
            Case3 {
                input: "`fmi3SetInt32` in Continuous-Time Mode (Model Exchange)",
                build: |info| {
                    let mut s = vec![me()];
                    s.extend(me_to_ct(B));
                    let vr = first(info, |t| matches!(t, VarType::Integer { .. }));
                    (
                        s,
                        Call::Set {
                            inst: B,
                            ty: Ty::Int32,
                            pairs: vec![(vr, SetVal::Start)],
                            count: Count::Len,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3SetInt32: illegal call sequence (the instance is in Continuous-Time Mode)",
            },
            Case3 {
                input: "`fmi3SetTime` before the start time (Model Exchange)",
                build: |_| {
                    let mut s = vec![me()];
                    s.extend(me_to_ct(B));
                    (
                        s,
                        Call::SetTime {
                            inst: B,
                            t: TimeArg::Abs(-1.0),
                        },
                    )
                },
                status: ERROR,
                log: "fmi3SetTime: time = -1.0 is before 0.0, the last event or completed integrator step",
            },
            Case3 {
                input: "`fmi3SetContinuousStates` with nContinuousStates one too many (Model Exchange)",
                build: |_| {
                    let mut s = vec![me()];
                    s.extend(me_to_ct(B));
                    (
                        s,
                        Call::SetContinuousStates {
                            inst: B,
                            x: StatesArg::Scaled(0.0),
                            n: NArg::Delta(1),
                        },
                    )
                },
                status: ERROR,
                log: "fmi3SetContinuousStates: nContinuousStates = …, but <FMU> has … continuous states",
            },
            Case3 {
                input: "`fmi3DoStep` on a Model Exchange instance",
                build: |_| {
                    let mut s = vec![me()];
                    s.extend(init(B));
                    (
                        s,
                        Call::DoStep {
                            inst: B,
                            t: TimeArg::Expected,
                            h: StepArg::Small(0),
                            no_set_prior: false,
                            null_outs: false,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3DoStep: a Co-Simulation function, but this instance was instantiated with fmi3InstantiateModelExchange",
            },
            Case3 {
                input: "`fmi3SetFMUState` with another instance's FMU state",
                build: |_| {
                    (
                        vec![
                            cs(|_| {}),
                            Call::GetFmuState {
                                inst: B,
                                slot: SlotArg::Holding(StateRef::Null),
                            },
                        ],
                        Call::SetFmuState {
                            inst: A,
                            state: StateRef::Live(0),
                        },
                    )
                },
                status: ERROR,
                log: "fmi3SetFMUState: 0x… is not a live FMU state of this instance",
            },
            Case3 {
                input: "`fmi3DeserializeFMUState` of a truncated state",
                build: |_| {
                    (
                        vec![],
                        Call::DeserializeFmuState {
                            inst: A,
                            bytes: BytesArg::Truncated(0, 7),
                            null_out: false,
                        },
                    )
                },
                status: ERROR,
                log: "fmi3DeserializeFMUState: invalid serialized FMU state: 7 bytes is too short",
            },
            Case3 {
                input: "`fmi3DoStep` on a NULL instance",
                build: |_| {
                    (
                        vec![],
                        Call::DoStep {
                            inst: Inst::Null,
                            t: TimeArg::Expected,
                            h: StepArg::Small(0),
                            no_set_prior: false,
                            null_outs: false,
                        },
                    )
                },
                status: ERROR,
                log: "",
            },
        ]
    }
}

use fmi3_rows::{Case3, fmi3_cases};

fn fmi3_status_cell(s: Option<u32>) -> String {
    match s {
        None => "`NULL`".into(),
        Some(0) => "`fmi3OK`".into(),
        Some(1) => "`fmi3Warning`".into(),
        Some(2) => "`fmi3Discard`".into(),
        Some(3) => "`fmi3Error`".into(),
        Some(k) => format!("status {k}"),
    }
}

fn run_fmi3_case(
    fmu: &fmu_registry::Fmu,
    api: &fmi2_conformance::fmi3::Fmi3Api,
    opts: &fmi2_conformance::fmi3::Options,
    case: &Case3,
) -> Result<(), String> {
    let (setup, call) = (case.build)(fmu.info);
    let a = fmi2_conformance::fmi3::answer_of(api, fmu.info, opts, &setup, &call)
        .map_err(|f| f.to_string())?;
    if a.status != case.status {
        return Err(format!(
            "answered {} (expected {}); logged {:?}",
            fmi3_status_cell(a.status),
            fmi3_status_cell(case.status),
            a.messages
        ));
    }
    if case.log.is_empty() {
        return Ok(());
    }
    // A refused instantiation and an Error log with status fmi3Error.
    let found = a
        .messages
        .iter()
        .any(|(s, m)| *s == 3 && matches(m, case.log, fmu.id()));
    if found {
        Ok(())
    } else {
        Err(format!(
            "no fmi3Error message matching {:?} in {:?}",
            case.log, a.messages
        ))
    }
}

#[test]
fn fmi3_bad_inputs_answer_as_documented() {
    let cases = fmi3_cases();
    let mut failures = Vec::new();
    let mut runs = 0;
    for fmu in fmu_registry::FMUS {
        let packaged = Fmu::packaged_version(fmu.id(), scara_master::slave::FmiVersion::V3)
            .unwrap_or_else(|e| panic!("the FMI 3.0 archive of {}: {e}", fmu.id()));
        let lib = packaged.shared_library().expect("shared library path");
        let (api, me) = fmi2_conformance::fmi3::load(&lib).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            me.is_some(),
            "{}: the 10 Model Exchange functions",
            fmu.id()
        );
        let opts = fmi2_conformance::fmi3::Options { model_exchange: me };
        for (i, case) in cases.iter().enumerate() {
            runs += 1;
            if let Err(e) = run_fmi3_case(fmu, &api, &opts, case) {
                failures.push(format!(
                    "FMI 3.0 row {i} ({}, {}): {e}",
                    fmu.id(),
                    case.input
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} runs failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The markdown table of the FMI 3.0 rows.
fn fmi3_table(cases: &[Case3]) -> String {
    let mut out =
        String::from("| FMU | input | status | log message (substring) |\n|---|---|---|---|\n");
    for c in cases {
        let log = if c.log.is_empty() {
            "(none)".to_owned()
        } else {
            format!("`{}`", c.log)
        };
        out.push_str(&format!(
            "| all | {} | {} | {} |\n",
            cell(c.input),
            fmi3_status_cell(c.status),
            cell(&log)
        ));
    }
    out
}

#[test]
fn fmi3_table_is_rendered_from_the_cases() {
    integration_tests::generated::check_block(
        "docs/reliability.md",
        "bad-inputs-fmi3",
        &fmi3_table(&fmi3_cases()),
        "cargo test -p integration-tests --test bad_inputs",
    );
}
