//! The FMI 3.0 driver: executes a sequence of [`Call`]s against the FMU's C entry points
//! and checks every answer against the [`oracle`](super::oracle) and the documented rules.
//!
//! Per call it checks: the status is one the oracle accepts; a call that returns
//! `fmi3Error` logged a message of status `fmi3Error`, one that returns `fmi3Warning` a
//! message of status `fmi3Warning`, and no call that logged a Warning returned `fmi3OK`
//! (instances with a logger); no message says "internal error" (a panic caught in the FMU);
//! the out-arguments of a successful call (`fmi3DoStep`'s four, `fmi3UpdateDiscreteStates`'s
//! next event time, the counts of `fmi3GetNumberOf…`, finite positive nominals); that Get
//! returns the values set (inputs and non-calculated parameters; the start values in
//! Instantiated); `fmi3GetContinuousStates` the states last set. After the sequence, and at
//! every [`Call::Check`], each live instance is reset and run normally: its outputs must
//! equal a fresh instance's bit for bit (so no storm of rejected calls leaves a trace).

use std::ffi::{CStr, CString};
use std::fmt;

use super::types::{fmi3FMUState, fmi3Instance, fmi3Status};
use model_description::{Causality, ModelInfo, VarType, Variable};

use super::input::{
    Call, Count, InitArgs, InstantiateArgs, Kind, NArg, NameArg, SetVal, StatesArg, TokenArg, Ty,
    Unsupported, VecFn,
};
use super::oracle::{self as o, F, Iface, Legal, S};
use super::raw::{self, Record, Simple};
use super::{Fmi3Api, Fmi3MeApi};
use crate::input::{
    BytesArg, Cat, Cats, Inst, SMALL_STEPS, SizeArg, SlotArg, StateRef, StepArg, TimeArg, Vr,
};
use crate::oracle::{Expect, int_valid, next_down, next_up, other_guid, real_valid, status_name};

/// How to run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// The FMU's 10 Model Exchange functions ([`crate::fmi3_me_api!`]), required exactly
    /// when its table says `model_exchange: true`. `None`: `fmi3InstantiateModelExchange`
    /// must return NULL.
    pub model_exchange: Option<Fmi3MeApi>,
}

/// A mismatch between the FMU and the oracle.
#[derive(Debug, Clone)]
pub struct Failure {
    /// Index of the call in the sequence (or "setup"/"final check").
    pub index: String,
    pub call: String,
    pub expected: String,
    pub actual: String,
    pub reason: String,
    /// The messages the FMU logged during the call.
    pub log: Vec<String>,
    /// The calls executed so far with their answers (the last ones).
    pub trace: Vec<String>,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "FMI 3.0 conformance failure at call {}:", self.index)?;
        writeln!(f, "  call:     {}", self.call)?;
        writeln!(f, "  expected: {}", self.expected)?;
        writeln!(f, "  actual:   {}", self.actual)?;
        writeln!(f, "  reason:   {}", self.reason)?;
        for m in &self.log {
            writeln!(f, "  logged:   {m}")?;
        }
        writeln!(f, "  trace (most recent last):")?;
        for line in &self.trace {
            writeln!(f, "    {line}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Failure {}

/// Decodes `data` ([`super::decode`]) and runs it.
pub fn run_bytes(
    api: &Fmi3Api,
    info: &'static ModelInfo,
    data: &[u8],
    opts: &Options,
) -> Result<(), Box<Failure>> {
    run(api, info, &super::decode(data), opts)
}

/// Runs `calls` (set-up: the golden runs and the seed serialized states on fresh instances;
/// then the calls; then the health check on every live instance; then FreeInstance of all).
pub fn run(
    api: &Fmi3Api,
    info: &'static ModelInfo,
    calls: &[Call],
    opts: &Options,
) -> Result<(), Box<Failure>> {
    run_traced(api, info, calls, opts).0
}

/// [`run`], also returning the trace of every call with its answer.
pub fn run_traced(
    api: &Fmi3Api,
    info: &'static ModelInfo,
    calls: &[Call],
    opts: &Options,
) -> (Result<(), Box<Failure>>, Vec<String>) {
    let mut d = Driver::new(api, info, opts);
    let r = d.run(calls);
    d.free_all();
    (r, std::mem::take(&mut d.trace))
}

/// A value the oracle knows a variable has.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Val {
    F(f64),
    I(i64),
    B(bool),
}

impl Val {
    fn same(self, o: Val) -> bool {
        match (self, o) {
            (Val::F(a), Val::F(b)) => a.to_bits() == b.to_bits(),
            (a, b) => a == b,
        }
    }
}

/// The start value of a variable in its FMI 3.0 type.
fn start_of(v: &Variable) -> Option<Val> {
    match v.ty {
        VarType::Real { start, .. } => start.map(Val::F),
        VarType::Integer { start, .. } | VarType::Enumeration { start, .. } => {
            start.map(|x| Val::I(i64::from(x)))
        }
        VarType::Boolean { start } => start.map(Val::B),
    }
}

/// Inputs and non-calculated parameters: Get returns exactly what was set.
fn tracked(v: &Variable) -> bool {
    crate::oracle::tracked(v)
}

/// The variable of FMI 3.0 type `ty` with value reference `vr`, as its table index.
fn lookup(info: &ModelInfo, vr: u32, ty: Ty) -> Option<usize> {
    info.variables.iter().position(|v| {
        v.value_reference == vr
            && matches!(
                (ty, v.ty),
                (Ty::Float64, VarType::Real { .. })
                    | (Ty::Int32, VarType::Integer { .. })
                    | (Ty::Int64, VarType::Enumeration { .. })
                    | (Ty::Boolean, VarType::Boolean { .. })
            )
    })
}

/// What an instance (and an FMU state) holds, abstractly.
#[derive(Debug, Clone)]
struct Abs {
    s: S,
    iface: Iface,
    start: f64,
    stop: Option<f64>,
    /// CS: the expected communication point; ME: the time last set.
    time: f64,
    /// ME: the time of the last `fmi3EnterEventMode` (or Event Mode's entry).
    event_floor: f64,
    /// ME: the times of the last and second-last `fmi3CompletedIntegratorStep`.
    cis_last: f64,
    cis_prev: f64,
    /// CS: the last step returned Discard.
    discarded: bool,
    /// ME: the last `fmi3UpdateDiscreteStates` asked for another iteration or termination.
    needs_update: bool,
    /// ME: the next time event the FMU announced (`nextEventTime`).
    next_event: Option<f64>,
    /// ME: an `fmi3UpdateDiscreteStates` has answered since initialization, so
    /// [`Abs::next_event`] is what the FMU announced (before it, the FMU's first time event is
    /// unknown here).
    announced: bool,
    /// Parameters at their start values, no input set, no state set, short horizon.
    calm: bool,
    /// By table index: what Get must return (tracked variables).
    values: Vec<Option<Val>>,
    /// ME: the continuous states last set or got, if known.
    x: Option<Vec<f64>>,
    /// The content is unknown (a state deserialized from mutated bytes): any answer goes.
    unknown: bool,
}

impl Abs {
    /// The time is past the announced time event (beyond the tolerance), or, before the first
    /// `fmi3UpdateDiscreteStates` announced anything, past the start: the FMU's first time
    /// event (a sampled controller's first sample) may lie in between, unannounced.
    fn passed_event(&self) -> bool {
        match self.next_event {
            Some(te) => self.time > te + o::tol(te),
            None => !self.announced && self.time > self.start + o::tol(self.start),
        }
    }

    fn fresh(info: &ModelInfo, iface: Iface) -> Abs {
        Abs {
            s: S::Instantiated,
            iface,
            start: 0.0,
            stop: None,
            time: 0.0,
            event_floor: 0.0,
            cis_last: 0.0,
            cis_prev: 0.0,
            discarded: false,
            needs_update: false,
            next_event: None,
            announced: false,
            calm: true,
            values: info
                .variables
                .iter()
                .map(|v| if tracked(v) { start_of(v) } else { None })
                .collect(),
            x: None,
            unknown: false,
        }
    }
}

#[derive(Debug)]
struct Slot {
    h: fmi3Instance,
    abs: Abs,
    /// A logger was passed (errors and warnings must be logged).
    logger: bool,
    id: u64,
}

#[derive(Debug)]
struct Live {
    ptr: fmi3FMUState,
    owner: u64,
    abs: Abs,
}

struct Driver<'a> {
    api: &'a Fmi3Api,
    me: Option<Fmi3MeApi>,
    info: &'static ModelInfo,
    slots: [Option<Slot>; 2],
    live: Vec<Live>,
    freed: Vec<fmi3FMUState>,
    pool: Vec<(Vec<u8>, Abs)>,
    golden: Vec<(Iface, Vec<u64>)>,
    trace: Vec<String>,
    next_id: u64,
    index: String,
    /// The messages of the current call.
    log: Vec<Record>,
    /// The answer of the last call made ([`Answer`]).
    last: Option<Answer>,
}

/// What one call answered: its status (`None` for an instantiate function that returned
/// NULL, `Some(0)` for one that returned an instance) and the messages it logged (status,
/// text).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Answer {
    pub status: Option<u32>,
    pub messages: Vec<(u32, String)>,
}

/// Runs `setup`, then `call`, then the health check of every live instance (the oracle
/// checks each of them as in [`run`]), and returns what `call` answered: the entry point of
/// the FMI 3.0 bad-input table (integration-tests/tests/bad_inputs.rs).
pub fn answer_of(
    api: &Fmi3Api,
    info: &'static ModelInfo,
    opts: &Options,
    setup: &[Call],
    call: &Call,
) -> Result<Answer, Box<Failure>> {
    let mut d = Driver::new(api, info, opts);
    let r = (|| {
        d.prepare()?;
        for (i, c) in setup.iter().enumerate() {
            d.index = format!("setup {i}");
            d.call(c)?;
        }
        d.index = "the call".into();
        d.last = None;
        d.call(call)?;
        let answer = d.last.clone().ok_or_else(|| {
            d.fail(
                &format!("{call:?}"),
                "a call",
                "none",
                "the call was skipped",
            )
        })?;
        d.index = "final check".into();
        for s in 0..2 {
            if d.slots[s].is_some() {
                d.check(s)?;
            }
        }
        Ok(answer)
    })();
    d.free_all();
    r
}

fn slot_index(i: Inst) -> Option<usize> {
    match i {
        Inst::A => Some(0),
        Inst::B => Some(1),
        Inst::Null => None,
    }
}

/// The number of steps and their size of the golden run.
const GOLDEN_STEPS: usize = 5;
const GOLDEN_H: f64 = 1e-3;

/// Real outputs, in table order.
fn output_vrs(info: &ModelInfo) -> Vec<u32> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.ty, VarType::Real { .. }))
        .map(|v| v.value_reference)
        .collect()
}

impl<'a> Driver<'a> {
    fn new(api: &'a Fmi3Api, info: &'static ModelInfo, opts: &Options) -> Driver<'a> {
        raw::take_log();
        Driver {
            api,
            me: opts.model_exchange,
            info,
            slots: [None, None],
            live: Vec::new(),
            freed: Vec::new(),
            pool: Vec::new(),
            golden: Vec::new(),
            trace: Vec::new(),
            next_id: 1,
            index: "setup".into(),
            log: Vec::new(),
            last: None,
        }
    }

    fn fail(&self, call: &str, expected: &str, actual: &str, reason: &str) -> Box<Failure> {
        let n = self.trace.len();
        Box::new(Failure {
            index: self.index.clone(),
            call: call.into(),
            expected: expected.into(),
            actual: actual.into(),
            reason: reason.into(),
            log: self
                .log
                .iter()
                .map(|r| format!("[{}] {}", status_name(r.status), r.message))
                .collect(),
            trace: self.trace[n.saturating_sub(40)..].to_vec(),
        })
    }

    fn ifaces(&self) -> Vec<Iface> {
        let mut v = vec![Iface::CoSimulation];
        if self.me.is_some() {
            v.push(Iface::ModelExchange);
        }
        v
    }

    fn run(&mut self, calls: &[Call]) -> Result<(), Box<Failure>> {
        self.prepare()?;
        for (i, c) in calls.iter().enumerate() {
            self.index = i.to_string();
            self.call(c)?;
        }
        self.index = "final check".into();
        for s in 0..2 {
            if self.slots[s].is_some() {
                self.check(s)?;
            }
        }
        Ok(())
    }

    /// The set-up: the version, the golden runs and seed states, a CS instance in slot A.
    fn prepare(&mut self) -> Result<(), Box<Failure>> {
        if raw::version(self.api) != "3.0" {
            return Err(self.fail(
                "fmi3GetVersion()",
                "\"3.0\"",
                &raw::version(self.api),
                "FMI 3.0.2 §2.3.1",
            ));
        }
        if self.info.model_exchange != self.me.is_some() {
            return Err(self.fail(
                "setup",
                "Options::model_exchange exactly for a table with model_exchange",
                "",
                "the test's options do not match the FMU's table",
            ));
        }
        for iface in self.ifaces() {
            let (bits, bytes) = self.fresh_run(iface)?;
            self.golden.push((iface, bits));
            self.pool.push((bytes, Abs::fresh(self.info, iface)));
        }
        // The sequence starts with a Co-Simulation instance in slot A.
        self.instantiate(0, InstantiateArgs::CS)
    }

    fn free_all(&mut self) {
        for s in 0..2 {
            self.free_slot(s);
        }
        raw::take_log();
    }

    fn free_slot(&mut self, s: usize) {
        if let Some(slot) = self.slots[s].take() {
            raw::free_instance(self.api, slot.h);
            // The instance's FMU states go with it.
            let (gone, keep): (Vec<Live>, Vec<Live>) = std::mem::take(&mut self.live)
                .into_iter()
                .partition(|l| l.owner == slot.id);
            self.live = keep;
            self.freed.extend(gone.into_iter().map(|l| l.ptr));
        }
    }

    // -----------------------------------------------------------------------------------
    // Checking one call
    // -----------------------------------------------------------------------------------

    /// What a call of `f` on slot `s` (or NULL) may answer, given what a legal call with
    /// these arguments may answer.
    fn expect(&self, s: Option<usize>, f: F, valid: Expect) -> Expect {
        let Some(slot) = s.and_then(|s| self.slots[s].as_ref()) else {
            return Expect::ERROR;
        };
        if slot.abs.unknown {
            return Expect::ANY;
        }
        match o::legal(f, slot.abs.s, slot.abs.iface) {
            Legal::Yes => valid,
            Legal::No => Expect::ERROR,
            Legal::Either => valid.or(Expect::ERROR),
        }
    }

    /// Records the call and checks its status and log; an Error moves the instance to the
    /// error state.
    fn answer(
        &mut self,
        s: Option<usize>,
        desc: &str,
        status: fmi3Status,
        expect: Expect,
        why: &str,
    ) -> Result<u32, Box<Failure>> {
        self.log = raw::take_log();
        let st = status;
        self.last = Some(Answer {
            status: Some(st),
            messages: self
                .log
                .iter()
                .map(|r| (r.status, r.message.clone()))
                .collect(),
        });
        self.trace
            .push(format!("#{} {desc} -> {}", self.index, status_name(st)));
        for r in &self.log {
            if r.message.contains("internal error") {
                return Err(self.fail(
                    desc,
                    "no panic",
                    &r.message,
                    "a panic was caught inside the FMU",
                ));
            }
        }
        if !expect.accepts(st) {
            return Err(self.fail(desc, &expect.to_string(), &status_name(st), why));
        }
        let slot = s.and_then(|s| self.slots[s].as_ref());
        if slot.is_some_and(|x| x.logger) {
            let has = |k: u32| self.log.iter().any(|r| r.status == k);
            if st == crate::oracle::ERROR && !has(crate::oracle::ERROR) {
                return Err(self.fail(
                    desc,
                    "a logged message of status fmi3Error",
                    "none",
                    "FMI 3.0.2 §2.2.3: an fmi3Error is explained by logMessage",
                ));
            }
            if st == crate::oracle::WARNING && !has(crate::oracle::WARNING) {
                return Err(self.fail(
                    desc,
                    "a logged message of status fmi3Warning",
                    "none",
                    "a warning is logged",
                ));
            }
            if st == crate::oracle::OK && has(crate::oracle::WARNING) {
                return Err(self.fail(
                    desc,
                    "fmi3Warning",
                    "fmi3OK",
                    "a call that logs a warning returns fmi3Warning",
                ));
            }
        }
        if st == crate::oracle::ERROR
            && let Some(slot) = s.and_then(|s| self.slots[s].as_mut())
        {
            slot.abs.s = S::Error;
        }
        Ok(st)
    }

    fn handle(&self, i: Inst) -> (Option<usize>, fmi3Instance) {
        match slot_index(i).and_then(|s| self.slots[s].as_ref().map(|x| (s, x.h))) {
            Some((s, h)) => (Some(s), h),
            None => (None, std::ptr::null_mut()),
        }
    }

    fn abs(&self, s: Option<usize>) -> Option<&Abs> {
        s.and_then(|s| self.slots[s].as_ref()).map(|x| &x.abs)
    }

    fn abs_mut(&mut self, s: usize) -> &mut Abs {
        &mut self.slots[s].as_mut().expect("live slot").abs
    }

    fn me_api(&self) -> Option<Fmi3MeApi> {
        self.me
    }

    // -----------------------------------------------------------------------------------
    // Set-up: fresh runs
    // -----------------------------------------------------------------------------------

    /// A fresh instance of `iface`: its serialized state in Instantiated, then the normal run
    /// whose outputs are the golden reference.
    fn fresh_run(&mut self, iface: Iface) -> Result<(Vec<u64>, Vec<u8>), Box<Failure>> {
        let name = c"golden";
        let token = CString::new(self.info.guid).unwrap();
        let a = raw::Inst {
            name: Some(name),
            token: Some(&token),
            resource: None,
            logging_on: false,
            null_logger: false,
        };
        let h = match iface {
            Iface::CoSimulation => raw::instantiate_cs(self.api, a, false, false, false),
            Iface::ModelExchange => raw::instantiate_me(self.api, a),
        };
        if h.is_null() {
            self.log = raw::take_log();
            return Err(self.fail(
                "fmi3Instantiate (fresh)",
                "an instance",
                "NULL",
                "a normal instantiation",
            ));
        }
        let r = self
            .serialize_fresh(h)
            .and_then(|bytes| Ok((self.normal_run(h, iface)?, bytes)));
        raw::free_instance(self.api, h);
        r
    }

    fn serialize_fresh(&mut self, h: fmi3Instance) -> Result<Vec<u8>, Box<Failure>> {
        let mut st: fmi3FMUState = std::ptr::null_mut();
        let mut size = 0usize;
        let ok = raw::get_fmu_state(self.api, h, Some(&mut st)) == 0
            && raw::serialized_size(self.api, h, st, Some(&mut size)) == 0;
        let mut bytes = vec![0u8; size];
        let ok = ok && raw::serialize(self.api, h, st, Some(&mut bytes), size) == 0;
        let freed = raw::free_fmu_state(self.api, h, Some(&mut st)) == 0;
        if !(ok && freed) {
            self.log = raw::take_log();
            return Err(self.fail(
                "get/serialize/free FMU state of a fresh instance",
                "OK",
                "not OK",
                "FMI 3.0.2 §2.2.6.4",
            ));
        }
        Ok(bytes)
    }

    /// The normal run on `h` (Instantiated): Co-Simulation: initialization and
    /// [`GOLDEN_STEPS`] steps of [`GOLDEN_H`]; Model Exchange: initialization, the event
    /// iteration, Continuous-Time Mode and the derivatives. Returns the bits of the Real
    /// outputs (and derivatives).
    fn normal_run(&mut self, h: fmi3Instance, iface: Iface) -> Result<Vec<u64>, Box<Failure>> {
        let what = "the normal run";
        let bad = |d: &mut Driver<'_>, call: &str, s: fmi3Status| -> Box<Failure> {
            d.log = raw::take_log();
            d.fail(call, "OK", &status_name(s), what)
        };
        let s = raw::enter_initialization_mode(self.api, h, None, 0.0, None);
        if s != 0 {
            return Err(bad(self, "fmi3EnterInitializationMode", s));
        }
        let s = raw::simple(self.api, h, Simple::ExitInitializationMode);
        if s != 0 {
            return Err(bad(self, "fmi3ExitInitializationMode", s));
        }
        let mut bits = Vec::new();
        match iface {
            Iface::CoSimulation => {
                for k in 0..GOLDEN_STEPS {
                    let (s, out) =
                        raw::do_step(self.api, h, k as f64 * GOLDEN_H, GOLDEN_H, false, false);
                    if s != 0 && s != 1 {
                        return Err(bad(self, "fmi3DoStep", s));
                    }
                    bits.push(out.last_successful_time.to_bits());
                }
            }
            Iface::ModelExchange => {
                let me = self.me.expect("ME table");
                for _ in 0..10 {
                    let (s, out) = raw::update_discrete_states(self.api, h, false);
                    if s != 0 && s != 1 {
                        return Err(bad(self, "fmi3UpdateDiscreteStates", s));
                    }
                    if !out.discrete_states_need_update {
                        break;
                    }
                }
                let s = raw::enter_continuous_time_mode(&me, h);
                if s != 0 {
                    return Err(bad(self, "fmi3EnterContinuousTimeMode", s));
                }
                let n = self.info.number_of_states();
                let mut der = vec![0.0; n];
                let s = raw::get_vec(&me, h, 0, Some(&mut der), n);
                if s != 0 {
                    return Err(bad(self, "fmi3GetContinuousStateDerivatives", s));
                }
                bits.extend(der.iter().map(|d| d.to_bits()));
            }
        }
        let vrs = output_vrs(self.info);
        let mut out = vec![0.0; vrs.len()];
        let s = raw::get(
            self.api.get_float64,
            h,
            Some(&vrs),
            vrs.len(),
            Some(&mut out),
            vrs.len(),
        );
        if s != 0 {
            return Err(bad(self, "fmi3GetFloat64 (outputs)", s));
        }
        bits.extend(out.iter().map(|x| x.to_bits()));
        raw::take_log();
        Ok(bits)
    }

    /// The health check of slot `s`: Reset (OK), the normal run equal to a fresh instance's,
    /// Reset again.
    fn check(&mut self, s: usize) -> Result<(), Box<Failure>> {
        let slot = self.slots[s].as_ref().expect("live slot");
        let (h, iface) = (slot.h, slot.abs.iface);
        let st = raw::simple(self.api, h, Simple::Reset);
        self.answer(
            Some(s),
            "check: fmi3Reset",
            st,
            Expect::OK,
            "Reset works in every state",
        )?;
        let bits = self.normal_run(h, iface)?;
        let golden = &self.golden.iter().find(|g| g.0 == iface).expect("golden").1;
        if &bits != golden {
            return Err(self.fail(
                "check: the normal run after fmi3Reset",
                &format!("{golden:x?}"),
                &format!("{bits:x?}"),
                "after fmi3Reset the FMU runs exactly as a fresh instance",
            ));
        }
        let st = raw::simple(self.api, h, Simple::Reset);
        self.answer(
            Some(s),
            "check: fmi3Reset",
            st,
            Expect::OK,
            "Reset works in every state",
        )?;
        *self.abs_mut(s) = Abs::fresh(self.info, iface);
        self.trace.push(format!(
            "#{} check slot {s}: equal to a fresh instance",
            self.index
        ));
        Ok(())
    }

    // -----------------------------------------------------------------------------------
    // The calls
    // -----------------------------------------------------------------------------------

    fn call(&mut self, c: &Call) -> Result<(), Box<Failure>> {
        match c {
            Call::Instantiate { slot, args } => match slot_index(*slot) {
                Some(s) => self.instantiate(s, *args),
                None => self.instantiate_discard(*args),
            },
            Call::FreeInstance { inst } => {
                match slot_index(*inst) {
                    Some(s) if self.slots[s].is_some() => self.free_slot(s),
                    _ => raw::free_instance(self.api, std::ptr::null_mut()),
                }
                self.log = raw::take_log();
                self.trace
                    .push(format!("#{} fmi3FreeInstance({inst:?})", self.index));
                Ok(())
            }
            Call::SetDebugLogging { inst, on, cats } => self.set_debug_logging(*inst, *on, cats),
            Call::EnterInitializationMode { inst, args } => self.enter_init(*inst, *args),
            Call::ExitInitializationMode { inst } => self.exit_init(*inst),
            Call::EnterEventMode { inst } => self.enter_event_mode(*inst),
            Call::Terminate { inst } => {
                let (s, h) = self.handle(*inst);
                let e = self.expect(s, F::Terminate, Expect::OK);
                let st = raw::simple(self.api, h, Simple::Terminate);
                if self.answer(
                    s,
                    &format!("fmi3Terminate({inst:?})"),
                    st,
                    e,
                    "§2.3 Initialized: fmi3Terminate",
                )? == 0
                {
                    self.abs_mut(s.unwrap()).s = S::Terminated;
                }
                Ok(())
            }
            Call::Reset { inst } => {
                let (s, h) = self.handle(*inst);
                let e = self.expect(s, F::Reset, Expect::OK);
                let st = raw::simple(self.api, h, Simple::Reset);
                if self.answer(
                    s,
                    &format!("fmi3Reset({inst:?})"),
                    st,
                    e,
                    "§2.3: fmi3Reset in every state",
                )? == 0
                {
                    let s = s.unwrap();
                    let iface = self.abs_mut(s).iface;
                    *self.abs_mut(s) = Abs::fresh(self.info, iface);
                }
                Ok(())
            }
            Call::Get {
                inst,
                ty,
                vrs,
                count,
            } => self.get(*inst, *ty, vrs, *count),
            Call::Set {
                inst,
                ty,
                pairs,
                count,
            } => self.set(*inst, *ty, pairs, *count),
            Call::GetFmuState { inst, slot } => self.get_fmu_state(*inst, *slot),
            Call::SetFmuState { inst, state } => self.set_fmu_state(*inst, *state),
            Call::FreeFmuState { inst, slot } => self.free_fmu_state(*inst, *slot),
            Call::SerializedFmuStateSize {
                inst,
                state,
                null_size,
            } => {
                let (s, h) = self.handle(*inst);
                let (ptr, own) = self.state_value(s, *state);
                let valid = if own.is_some() && !null_size {
                    Expect::OK
                } else {
                    Expect::ERROR
                };
                let e = self.expect(s, F::SerializedFmuStateSize, valid);
                let mut size = 0usize;
                let st = raw::serialized_size(self.api, h, ptr, (!null_size).then_some(&mut size));
                self.answer(
                    s,
                    &format!(
                        "fmi3SerializedFMUStateSize({inst:?}, {state:?}, null size {null_size})"
                    ),
                    st,
                    e,
                    "§2.2.6.4",
                )?;
                Ok(())
            }
            Call::SerializeFmuState { inst, state, size } => self.serialize(*inst, *state, *size),
            Call::DeserializeFmuState {
                inst,
                bytes,
                null_out,
            } => self.deserialize(*inst, bytes, *null_out),
            Call::DoStep {
                inst,
                t,
                h,
                no_set_prior,
                null_outs,
            } => self.do_step(*inst, *t, *h, *no_set_prior, *null_outs),
            Call::UpdateDiscreteStates { inst, null_outs } => {
                self.update_discrete_states(*inst, *null_outs)
            }
            Call::EnterContinuousTimeMode { inst } => self.enter_ct(*inst),
            Call::CompletedIntegratorStep { inst, null_outs } => {
                self.completed_integrator_step(*inst, *null_outs)
            }
            Call::SetTime { inst, t } => self.set_time(*inst, *t),
            Call::SetContinuousStates { inst, x, n } => self.set_continuous_states(*inst, *x, *n),
            Call::GetVec { inst, which, n } => self.get_vec(*inst, *which, *n),
            Call::GetNumber {
                inst,
                states,
                null_out,
            } => self.get_number(*inst, *states, *null_out),
            Call::GetDirectionalDerivative { inst, null_arrays } => {
                let (s, h) = self.handle(*inst);
                let valid = if *null_arrays {
                    Expect::ERROR
                } else {
                    Expect::OK
                };
                let e = self.expect(s, F::GetDirectionalDerivative, valid);
                let out = output_vrs(self.info).first().copied().unwrap_or(0);
                let inp = self
                    .info
                    .variables
                    .iter()
                    .find(|v| v.causality == Causality::Input)
                    .map_or(0, |v| v.value_reference);
                let (st, _) = raw::derivative(self.api, h, false, out, inp, *null_arrays);
                self.answer(s, &format!("fmi3GetDirectionalDerivative({inst:?}, [{out}], [{inp}], null {null_arrays})"), st, e, "§2.2.11 (providesDirectionalDerivatives)")?;
                Ok(())
            }
            Call::GetOutputDerivatives { inst } => {
                let (s, h) = self.handle(*inst);
                let e = self.expect(s, F::GetOutputDerivatives, Expect::OK);
                let out = output_vrs(self.info).first().copied().unwrap_or(0);
                let st = raw::output_derivatives(self.api, h, out, 1);
                self.answer(
                    s,
                    &format!("fmi3GetOutputDerivatives({inst:?}, [{out}], order 1)"),
                    st,
                    e,
                    "§4.2 (maxOutputDerivativeOrder 0)",
                )?;
                Ok(())
            }
            Call::Unsupported { inst, which } => self.unsupported(*inst, *which),
            Call::Check { inst } => match slot_index(*inst) {
                Some(s) if self.slots[s].is_some() => self.check(s),
                _ => Ok(()),
            },
            Call::Advance { inst, k } => self.advance(*inst, *k),
        }
    }

    /// [`Call::Advance`]: the master's next call for the state.
    fn advance(&mut self, inst: Inst, k: u8) -> Result<(), Box<Failure>> {
        let Some(a) = self.abs(slot_index(inst)).cloned() else {
            return Ok(());
        };
        if a.unknown {
            return self.call(&Call::Reset { inst });
        }
        let c = match a.s {
            S::Instantiated => Call::EnterInitializationMode {
                inst,
                args: InitArgs {
                    stop: (k == 1).then_some(1.0),
                    ..InitArgs::OPEN
                },
            },
            S::InitializationMode => Call::ExitInitializationMode { inst },
            S::StepMode => Call::DoStep {
                inst,
                t: TimeArg::Expected,
                h: StepArg::Small(0),
                no_set_prior: false,
                null_outs: false,
            },
            S::EventMode if a.needs_update || k > 2 => Call::UpdateDiscreteStates {
                inst,
                null_outs: false,
            },
            S::EventMode => Call::EnterContinuousTimeMode { inst },
            // A master enters Event Mode at an announced time event (and sometimes before).
            S::ContinuousTimeMode
                if k == 1 || a.next_event.is_some_and(|te| a.time >= te - o::tol(te)) =>
            {
                Call::EnterEventMode { inst }
            }
            S::ContinuousTimeMode => {
                let t = match a.next_event {
                    Some(te) if te < a.time + 1e-3 => te,
                    _ => a.time + 1e-3,
                };
                self.call(&Call::SetTime {
                    inst,
                    t: TimeArg::Abs(t),
                })?;
                Call::CompletedIntegratorStep {
                    inst,
                    null_outs: false,
                }
            }
            S::Terminated | S::Error => Call::Reset { inst },
        };
        self.call(&c)
    }

    fn instantiate_strings(
        &self,
        slot: usize,
        a: InstantiateArgs,
    ) -> (Option<CString>, Option<CString>) {
        let name = match a.name {
            NameArg::Normal => Some(format!("inst{slot}")),
            NameArg::Null => None,
            NameArg::Empty => Some(String::new()),
            NameArg::Blank => Some("  \t".into()),
            NameArg::Percent => Some("%s%n%%".into()),
        };
        let token = match a.token {
            TokenArg::Good => Some(self.info.guid.to_owned()),
            TokenArg::Wrong => Some(other_guid(self.info).to_owned()),
            TokenArg::Null => None,
            TokenArg::Empty => Some(String::new()),
        };
        (
            name.map(|n| CString::new(n).unwrap()),
            token.map(|t| CString::new(t).unwrap()),
        )
    }

    /// `Some(true)`: must instantiate; `Some(false)`: must return NULL; `None`: either.
    fn instantiate_expect(&self, a: InstantiateArgs) -> Option<bool> {
        let refused = matches!(a.kind, Kind::ScheduledExecution)
            || a.token != TokenArg::Good
            || a.name == NameArg::Null
            || matches!(
                a.kind,
                Kind::CoSimulation {
                    event_mode_used: true,
                    ..
                }
            )
            || (matches!(a.kind, Kind::ModelExchange) && self.me.is_none());
        if refused {
            return Some(false);
        }
        let open = matches!(a.name, NameArg::Empty | NameArg::Blank)
            || a.null_logger
            || matches!(
                a.kind,
                Kind::CoSimulation {
                    early_return_allowed: true,
                    ..
                } | Kind::CoSimulation {
                    intermediate_null: true,
                    ..
                }
            );
        if open { None } else { Some(true) }
    }

    fn raw_instantiate(&self, slot: usize, a: InstantiateArgs) -> fmi3Instance {
        let (name, token) = self.instantiate_strings(slot, a);
        let resource: &CStr = c"file:///tmp/";
        let r = raw::Inst {
            name: name.as_deref(),
            token: token.as_deref(),
            resource: a.resource.then_some(resource),
            logging_on: a.logging_on,
            null_logger: a.null_logger,
        };
        match a.kind {
            Kind::CoSimulation {
                event_mode_used,
                early_return_allowed,
                intermediate_null,
            } => raw::instantiate_cs(
                self.api,
                r,
                event_mode_used,
                early_return_allowed,
                intermediate_null,
            ),
            Kind::ModelExchange => raw::instantiate_me(self.api, r),
            Kind::ScheduledExecution => raw::instantiate_se(self.api, r),
        }
    }

    fn check_instantiated(
        &mut self,
        a: InstantiateArgs,
        h: fmi3Instance,
    ) -> Result<(), Box<Failure>> {
        self.log = raw::take_log();
        self.last = Some(Answer {
            status: (!h.is_null()).then_some(0),
            messages: self
                .log
                .iter()
                .map(|r| (r.status, r.message.clone()))
                .collect(),
        });
        let desc = format!("fmi3Instantiate({a:?})");
        self.trace.push(format!(
            "#{} {desc} -> {}",
            self.index,
            if h.is_null() { "NULL" } else { "instance" }
        ));
        if let Some(r) = self
            .log
            .iter()
            .find(|r| r.message.contains("internal error"))
        {
            return Err(self.fail(
                &desc,
                "no panic",
                &r.message.clone(),
                "a panic was caught inside the FMU",
            ));
        }
        match self.instantiate_expect(a) {
            Some(true) if h.is_null() => {
                Err(self.fail(&desc, "an instance", "NULL", "a valid instantiation"))
            }
            Some(false) if !h.is_null() => Err(self.fail(
                &desc,
                "NULL",
                "an instance",
                "FMI 3.0.2 §2.3.1: token, name, eventModeUsed, interface",
            )),
            _ => {
                if h.is_null() && !a.null_logger && !self.log.iter().any(|r| r.status == 3) {
                    return Err(self.fail(
                        &desc,
                        "a logged fmi3Error message",
                        "none",
                        "§2.3.1: a failed instantiation calls logMessage",
                    ));
                }
                Ok(())
            }
        }
    }

    fn instantiate(&mut self, s: usize, a: InstantiateArgs) -> Result<(), Box<Failure>> {
        self.free_slot(s);
        let h = self.raw_instantiate(s, a);
        self.check_instantiated(a, h)?;
        if !h.is_null() {
            let iface = match a.kind {
                Kind::ModelExchange => Iface::ModelExchange,
                _ => Iface::CoSimulation,
            };
            self.slots[s] = Some(Slot {
                h,
                abs: Abs::fresh(self.info, iface),
                logger: !a.null_logger,
                id: self.next_id,
            });
            self.next_id += 1;
        }
        Ok(())
    }

    fn instantiate_discard(&mut self, a: InstantiateArgs) -> Result<(), Box<Failure>> {
        let h = self.raw_instantiate(1, a);
        let r = self.check_instantiated(a, h);
        raw::free_instance(self.api, h);
        raw::take_log();
        r
    }

    fn set_debug_logging(&mut self, inst: Inst, on: bool, cats: &Cats) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let names: Vec<CString> = model_description::LOG_CATEGORIES
            .iter()
            .map(|(n, _)| CString::new(*n).unwrap())
            .collect();
        let odd: Vec<CString> = vec![
            CString::new("noSuchCategory").unwrap(),
            CString::new("").unwrap(),
            CString::new("LOGEVENTS").unwrap(),
            CString::new(vec![0xffu8, 0xfe]).unwrap(),
        ];
        let (n, ptrs, valid): (usize, Option<Vec<*const std::ffi::c_char>>, bool) = match cats {
            Cats::All => (0, None, true),
            Cats::NullArray { huge } => (if *huge { usize::MAX } else { 1 }, None, false),
            Cats::List(list) => {
                let mut ok = true;
                let p = list
                    .iter()
                    .map(|c| match c {
                        Cat::Known(k) => names[usize::from(*k) % names.len()].as_ptr(),
                        Cat::Unknown => {
                            ok = false;
                            odd[0].as_ptr()
                        }
                        Cat::Empty => {
                            ok = false;
                            odd[1].as_ptr()
                        }
                        Cat::WrongCase => {
                            ok = false;
                            odd[2].as_ptr()
                        }
                        Cat::NonUtf8 => {
                            ok = false;
                            odd[3].as_ptr()
                        }
                        Cat::NullEntry => {
                            ok = false;
                            std::ptr::null()
                        }
                    })
                    .collect::<Vec<_>>();
                (p.len(), Some(p), ok)
            }
        };
        let valid = if valid {
            Expect::OK
        } else if on {
            Expect::ERROR
        } else {
            // Categories given with logging off: an FMU may ignore them.
            Expect::OK.or(Expect::ERROR)
        };
        let e = self.expect(s, F::SetDebugLogging, valid);
        let st = raw::set_debug_logging(self.api, h, on, n, ptrs.as_deref());
        self.answer(
            s,
            &format!("fmi3SetDebugLogging({inst:?}, {on}, {cats:?})"),
            st,
            e,
            "§2.3.1: the declared <LogCategories>",
        )?;
        Ok(())
    }

    fn enter_init(&mut self, inst: Inst, a: InitArgs) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let times_ok = a.start.is_finite() && a.stop.is_none_or(|t| t.is_finite() && t >= a.start);
        let tol_odd = a.tolerance.is_some_and(|t| !(t.is_finite() && t > 0.0));
        let valid = if !times_ok {
            Expect::ERROR
        } else if tol_odd {
            Expect::OK.or(Expect::ERROR)
        } else {
            Expect::OK
        };
        let e = self.expect(s, F::EnterInitializationMode, valid);
        let st = raw::enter_initialization_mode(self.api, h, a.tolerance, a.start, a.stop);
        if self.answer(
            s,
            &format!("fmi3EnterInitializationMode({inst:?}, {a:?})"),
            st,
            e,
            "§2.3 Instantiated: start finite, stopTime ≥ startTime",
        )? == 0
        {
            let ab = self.abs_mut(s.unwrap());
            ab.s = S::InitializationMode;
            ab.start = a.start;
            ab.stop = a.stop;
            ab.time = a.start;
            ab.event_floor = a.start;
            ab.cis_last = a.start;
            ab.cis_prev = a.start;
            ab.x = None;
            ab.next_event = None;
            ab.announced = false;
            if a.start.abs() > 10.0 {
                ab.calm = false;
            }
        }
        Ok(())
    }

    /// What a model-evaluating call may answer: OK (or a logged Warning) when calm, also
    /// Discard or Error otherwise.
    ///
    /// §3.2 (`nextEventTime`): "The FMU must handle this time event at the first call to
    /// fmi3EnterEventMode at or after nextEventTime … If the time offset proves to be too
    /// large, the FMU could issue a log message and return fmi3Error": once the time has
    /// passed an announced time event, an Error is acceptable too.
    fn evaluating(&self, s: Option<usize>) -> Expect {
        let calm = self.abs(s).is_some_and(|a| a.calm && !a.unknown);
        let e = Expect::OK.or(Expect::WARNING);
        let e = if calm {
            e
        } else {
            e.or(Expect::DISCARD).or(Expect::ERROR)
        };
        if self.abs(s).is_some_and(Abs::passed_event) {
            e.or(Expect::ERROR)
        } else {
            e
        }
    }

    fn exit_init(&mut self, inst: Inst) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let valid = self.evaluating(s).without(Expect::DISCARD);
        let e = self.expect(s, F::ExitInitializationMode, valid);
        let st = raw::simple(self.api, h, Simple::ExitInitializationMode);
        if matches!(
            self.answer(
                s,
                &format!("fmi3ExitInitializationMode({inst:?})"),
                st,
                e,
                "§2.3: Initialization Mode → Step Mode (CS) / Event Mode (ME)"
            )?,
            0 | 1
        ) {
            let ab = self.abs_mut(s.unwrap());
            ab.s = match ab.iface {
                Iface::CoSimulation => S::StepMode,
                Iface::ModelExchange => S::EventMode,
            };
            ab.event_floor = ab.time;
            ab.needs_update = false;
        }
        Ok(())
    }

    fn enter_event_mode(&mut self, inst: Inst) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let e = self.expect(
            s,
            F::EnterEventMode,
            self.evaluating(s).without(Expect::DISCARD),
        );
        let st = raw::simple(self.api, h, Simple::EnterEventMode);
        if matches!(
            self.answer(
                s,
                &format!("fmi3EnterEventMode({inst:?})"),
                st,
                e,
                "§3.2: from Continuous-Time Mode (CS: no Event Mode)"
            )?,
            0 | 1
        ) {
            let ab = self.abs_mut(s.unwrap());
            ab.s = S::EventMode;
            ab.event_floor = ab.time;
            ab.needs_update = false;
        }
        Ok(())
    }

    // -- Get / Set ----------------------------------------------------------------------

    fn resolve_vr(&self, v: Vr) -> u32 {
        match v {
            Vr::Var(i) => {
                self.info.variables[usize::from(i) % self.info.variables.len()].value_reference
            }
            Vr::Raw(x) => x,
        }
    }

    /// `(nvr, n_values, arrays NULL)` of a count for `len` value references.
    fn counts(count: Count, len: usize) -> (usize, usize, bool) {
        match count {
            Count::Len => (len, len, false),
            Count::Zero => (0, 0, true),
            Count::ValuesMismatch => (len, len + 1, false),
            Count::HugeNull => (usize::MAX, usize::MAX, true),
        }
    }

    fn get(&mut self, inst: Inst, ty: Ty, vrs: &[Vr], count: Count) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let vr: Vec<u32> = vrs.iter().map(|v| self.resolve_vr(*v)).collect();
        let (nvr, nv, null) = Self::counts(count, vr.len());
        let idx: Vec<Option<usize>> = vr.iter().map(|v| lookup(self.info, *v, ty)).collect();
        let time_vr = super::TIME_VR;
        let mut valid = match count {
            Count::Zero => Expect::OK,
            Count::HugeNull | Count::ValuesMismatch => Expect::ERROR,
            Count::Len => {
                if idx
                    .iter()
                    .zip(&vr)
                    .all(|(i, v)| i.is_some() || (ty == Ty::Float64 && *v == time_vr))
                {
                    if idx.iter().any(Option::is_none) {
                        // The independent variable: readable or not.
                        Expect::OK.or(Expect::ERROR)
                    } else {
                        Expect::OK
                    }
                } else {
                    Expect::ERROR
                }
            }
        };
        let calm = self.abs(s).is_some_and(|a| a.calm);
        if valid.contains(Expect::OK) && ty == Ty::Float64 && !calm {
            // A calculated value that is not finite is refused (e.g. an overflowing output).
            valid = valid.or(Expect::ERROR);
        }
        let e = self.expect(s, F::Get, valid);
        let desc = format!("fmi3Get{ty:?}({inst:?}, vr {vr:?}, nvr {nvr}, nValues {nv})");
        let vp = (!null).then_some(&vr[..]);
        let mut got: Vec<Val> = Vec::new();
        let n_alloc = if null { 0 } else { nv };
        macro_rules! get_as {
            ($f:expr, $t:ty, $zero:expr, $conv:expr) => {{
                let mut out: Vec<$t> = vec![$zero; n_alloc];
                let st = raw::get($f, h, vp, nvr, (!null).then_some(&mut out[..]), nv);
                got = out.iter().map($conv).collect();
                st
            }};
        }
        let st = match ty {
            Ty::Float64 => get_as!(self.api.get_float64, f64, 0.0, |x: &f64| Val::F(*x)),
            Ty::Int32 => get_as!(self.api.get_int32, i32, 0, |x: &i32| Val::I(i64::from(*x))),
            Ty::Int64 => get_as!(self.api.get_int64, i64, 0, |x: &i64| Val::I(*x)),
            Ty::Boolean => get_as!(self.api.get_boolean, bool, false, |x: &bool| Val::B(*x)),
            Ty::String => get_as!(
                self.api.get_string,
                super::types::fmi3String,
                std::ptr::null(),
                |_| Val::B(false)
            ),
            Ty::Float32 => get_as!(self.api.get_float32, f32, 0.0, |_| Val::B(false)),
            Ty::Int8 => get_as!(self.api.get_int8, i8, 0, |_| Val::B(false)),
            Ty::UInt8 => get_as!(self.api.get_uint8, u8, 0, |_| Val::B(false)),
            Ty::Int16 => get_as!(self.api.get_int16, i16, 0, |_| Val::B(false)),
            Ty::UInt16 => get_as!(self.api.get_uint16, u16, 0, |_| Val::B(false)),
            Ty::UInt32 => get_as!(self.api.get_uint32, u32, 0, |_| Val::B(false)),
            Ty::UInt64 => get_as!(self.api.get_uint64, u64, 0, |_| Val::B(false)),
            Ty::Binary => raw::binary(self.api, h, true, vp, nvr, n_alloc),
        };
        let st = self.answer(
            s,
            &desc,
            st,
            e,
            "§2.2.6: Get of known variables of the type, nValues = nvr",
        )?;
        if !matches!(st, 0 | 1) || count != Count::Len {
            return Ok(());
        }
        let Some(a) = self.abs(s).cloned() else {
            return Ok(());
        };
        if a.unknown {
            return Ok(());
        }
        for (k, i) in idx.iter().enumerate() {
            let Some(i) = *i else { continue };
            let v = &self.info.variables[i];
            let want = if a.s == S::Instantiated {
                a.values[i].or_else(|| start_of(v))
            } else {
                a.values[i]
            };
            if a.s == S::Error {
                continue;
            }
            if let Some(w) = want
                && !w.same(got[k])
            {
                return Err(self.fail(
                    &desc,
                    &format!("{} = {w:?}", v.name),
                    &format!("{:?}", got[k]),
                    "Get returns the value set (or the start value)",
                ));
            }
            if let Val::F(x) = got[k]
                && !x.is_finite()
            {
                return Err(self.fail(
                    &desc,
                    "finite values",
                    &format!("{} = {x}", v.name),
                    "an fmi3OK Get returns finite values",
                ));
            }
        }
        Ok(())
    }

    /// The value of `sv` for variable `v` (or a raw value if `v` is unknown) in type `ty`.
    fn set_value(&self, v: Option<&Variable>, ty: Ty, sv: SetVal) -> Val {
        match ty {
            Ty::Float64 => {
                let (min, max, start) = match v.map(|v| v.ty) {
                    Some(VarType::Real {
                        min, max, start, ..
                    }) => (min, max, start),
                    _ => (None, None, None),
                };
                Val::F(match sv {
                    SetVal::Start => start.unwrap_or(0.0),
                    SetVal::Min => min.unwrap_or(-1e300),
                    SetVal::Max => max.unwrap_or(1e300),
                    SetVal::BelowMin => min.map_or(f64::NEG_INFINITY, next_down),
                    SetVal::AboveMax => max.map_or(f64::INFINITY, next_up),
                    SetVal::Real(x) => x,
                    SetVal::Int(i) => i as f64,
                })
            }
            Ty::Boolean => Val::B(match sv {
                SetVal::Start => v.and_then(start_of) == Some(Val::B(true)),
                SetVal::Min | SetVal::BelowMin => false,
                SetVal::Max | SetVal::AboveMax => true,
                SetVal::Real(x) => x != 0.0,
                SetVal::Int(i) => i & 1 == 1,
            }),
            _ => {
                let (min, max, start): (i64, i64, i64) = match v.map(|v| v.ty) {
                    Some(VarType::Integer {
                        min, max, start, ..
                    }) => (
                        min.map_or(i64::from(i32::MIN), i64::from),
                        max.map_or(i64::from(i32::MAX), i64::from),
                        start.map_or(0, i64::from),
                    ),
                    Some(VarType::Enumeration {
                        declared_type,
                        start,
                    }) => {
                        let items = self
                            .info
                            .enum_type(declared_type)
                            .map_or(&[][..], |t| t.items);
                        (
                            items.iter().map(|i| i64::from(i.value)).min().unwrap_or(0),
                            items.iter().map(|i| i64::from(i.value)).max().unwrap_or(0),
                            start.map_or(0, i64::from),
                        )
                    }
                    _ => (0, 0, 0),
                };
                Val::I(match sv {
                    SetVal::Start => start,
                    SetVal::Min => min,
                    SetVal::Max => max,
                    SetVal::BelowMin => min - 1,
                    SetVal::AboveMax => max + 1,
                    SetVal::Real(x) => x as i64,
                    SetVal::Int(i) => i,
                })
            }
        }
    }

    fn set(
        &mut self,
        inst: Inst,
        ty: Ty,
        pairs: &[(Vr, SetVal)],
        count: Count,
    ) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let vr: Vec<u32> = pairs.iter().map(|(v, _)| self.resolve_vr(*v)).collect();
        let idx: Vec<Option<usize>> = vr.iter().map(|v| lookup(self.info, *v, ty)).collect();
        let vals: Vec<Val> = pairs
            .iter()
            .zip(&idx)
            .map(|((_, sv), i)| self.set_value(i.map(|i| &self.info.variables[i]), ty, *sv))
            // An fmi3Int32 is what the C call passes: the value as 32 bits.
            .map(|x| match (ty, x) {
                (Ty::Int32, Val::I(n)) => Val::I(i64::from(n as i32)),
                _ => x,
            })
            .collect();
        let (nvr, nv, null) = Self::counts(count, vr.len());
        let state = self.abs(s).map_or(S::Error, |a| a.s);
        let value_ok = |i: usize, x: Val| -> bool {
            let v = &self.info.variables[i];
            match x {
                Val::F(f) => real_valid(v, f),
                Val::I(n) => i32::try_from(n).is_ok_and(|n| int_valid(self.info, v, n)),
                Val::B(_) => true,
            }
        };
        let valid = match count {
            Count::Zero => Expect::OK,
            Count::HugeNull | Count::ValuesMismatch => Expect::ERROR,
            Count::Len => {
                if idx.iter().zip(&vals).all(|(i, x)| {
                    i.is_some_and(|i| {
                        o::settable(&self.info.variables[i], state) && value_ok(i, *x)
                    })
                }) {
                    Expect::OK
                } else {
                    Expect::ERROR
                }
            }
        };
        let f = if matches!(ty, Ty::Float64 | Ty::Float32) {
            F::Set
        } else {
            F::SetNonFloat
        };
        let e = self.expect(s, f, valid);
        let desc = format!("fmi3Set{ty:?}({inst:?}, vr {vr:?}, {vals:?}, nvr {nvr}, nValues {nv})");
        let vp = (!null).then_some(&vr[..]);
        let n_alloc = if null { 0 } else { nv };
        let pad = |k: usize| vals.get(k).copied().unwrap_or(Val::I(0));
        macro_rules! set_as {
            ($f:expr, $t:ty, $conv:expr) => {{
                let buf: Vec<$t> = (0..n_alloc).map(|k| $conv(pad(k))).collect();
                raw::set($f, h, vp, nvr, (!null).then_some(&buf[..]), nv)
            }};
        }
        let f64_of = |x: Val| match x {
            Val::F(f) => f,
            Val::I(i) => i as f64,
            Val::B(b) => f64::from(u8::from(b)),
        };
        let i64_of = |x: Val| match x {
            Val::F(f) => f as i64,
            Val::I(i) => i,
            Val::B(b) => i64::from(b),
        };
        let strings = [c"x", c""];
        let st = match ty {
            Ty::Float64 => set_as!(self.api.set_float64, f64, f64_of),
            Ty::Int32 => set_as!(self.api.set_int32, i32, |x| i64_of(x) as i32),
            Ty::Int64 => set_as!(self.api.set_int64, i64, i64_of),
            Ty::Boolean => set_as!(self.api.set_boolean, bool, |x| i64_of(x) != 0),
            Ty::String => set_as!(self.api.set_string, super::types::fmi3String, |x| strings
                [usize::from(i64_of(x) != 0)]
            .as_ptr()),
            Ty::Float32 => set_as!(self.api.set_float32, f32, |x| f64_of(x) as f32),
            Ty::Int8 => set_as!(self.api.set_int8, i8, |x| i64_of(x) as i8),
            Ty::UInt8 => set_as!(self.api.set_uint8, u8, |x| i64_of(x) as u8),
            Ty::Int16 => set_as!(self.api.set_int16, i16, |x| i64_of(x) as i16),
            Ty::UInt16 => set_as!(self.api.set_uint16, u16, |x| i64_of(x) as u16),
            Ty::UInt32 => set_as!(self.api.set_uint32, u32, |x| i64_of(x) as u32),
            Ty::UInt64 => set_as!(self.api.set_uint64, u64, |x| i64_of(x) as u64),
            Ty::Binary => raw::binary(self.api, h, false, vp, nvr, n_alloc),
        };
        let st = self.answer(s, &desc, st, e, "§2.2.6 and the state's allowed Set: settable, within min/max, finite, enumeration items")?;
        if st == 0 && count == Count::Len {
            let info = self.info;
            let ab = self.abs_mut(s.unwrap());
            for (i, x) in idx.iter().zip(&vals) {
                let Some(i) = *i else { continue };
                if tracked(&info.variables[i]) {
                    ab.values[i] = Some(*x);
                }
                if start_of(&info.variables[i]).is_none_or(|st| !st.same(*x)) {
                    ab.calm = false;
                }
            }
        }
        Ok(())
    }

    // -- FMU state ----------------------------------------------------------------------

    /// The pointer a [`StateRef`] stands for, and the index in `live` if it is one of this
    /// instance's own states.
    fn state_value(&self, s: Option<usize>, r: StateRef) -> (fmi3FMUState, Option<usize>) {
        let owner = s.and_then(|s| self.slots[s].as_ref()).map(|x| x.id);
        match r {
            StateRef::Null => (std::ptr::null_mut(), None),
            StateRef::Live(n) => {
                if self.live.is_empty() {
                    return (std::ptr::null_mut(), None);
                }
                let k = usize::from(n) % self.live.len();
                let l = &self.live[k];
                (l.ptr, (Some(l.owner) == owner).then_some(k))
            }
            StateRef::Freed(n) => {
                if self.freed.is_empty() {
                    (std::ptr::null_mut(), None)
                } else {
                    let p = self.freed[usize::from(n) % self.freed.len()];
                    // A freed address may have been handed out again: then it is live.
                    let k = self.live.iter().position(|l| l.ptr == p);
                    (p, k.filter(|k| Some(self.live[*k].owner) == owner))
                }
            }
            StateRef::Dummy => (raw::dummy(), None),
            StateRef::InstanceHandle(i) => (self.handle(i).1, None),
        }
    }

    fn get_fmu_state(&mut self, inst: Inst, slot: SlotArg) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let (mut value, own, valid) = match slot {
            SlotArg::NullPtr => (std::ptr::null_mut(), None, Expect::ERROR),
            SlotArg::Holding(r) => {
                let (p, own) = self.state_value(s, r);
                let ok = p.is_null() || own.is_some();
                (p, own, if ok { Expect::OK } else { Expect::ERROR })
            }
        };
        let before = value;
        let e = self.expect(s, F::GetFmuState, valid);
        let st = raw::get_fmu_state(
            self.api,
            h,
            (slot != SlotArg::NullPtr).then_some(&mut value),
        );
        if self.answer(
            s,
            &format!("fmi3GetFMUState({inst:?}, {slot:?})"),
            st,
            e,
            "§2.2.6.4: a new state, or one of this instance's updated in place",
        )? != 0
        {
            return Ok(());
        }
        let slot_ref = self.slots[s.unwrap()].as_ref().unwrap();
        let abs = slot_ref.abs.clone();
        let owner = slot_ref.id;
        match own {
            Some(k) => {
                if value != before {
                    return Err(self.fail(
                        "fmi3GetFMUState (update in place)",
                        "the same FMU state",
                        "another pointer",
                        "§2.2.6.4: *FMUState != NULL is updated in place",
                    ));
                }
                self.live[k].abs = abs;
            }
            None => {
                if value.is_null() || self.live.iter().any(|l| l.ptr == value) {
                    return Err(self.fail(
                        "fmi3GetFMUState",
                        "a new FMU state",
                        "NULL or a live one",
                        "§2.2.6.4",
                    ));
                }
                self.freed.retain(|p| *p != value);
                self.live.push(Live {
                    ptr: value,
                    owner,
                    abs,
                });
            }
        }
        Ok(())
    }

    fn set_fmu_state(&mut self, inst: Inst, r: StateRef) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let (p, own) = self.state_value(s, r);
        let e = self.expect(
            s,
            F::SetFmuState,
            if own.is_some() {
                Expect::OK
            } else {
                Expect::ERROR
            },
        );
        let st = raw::set_fmu_state(self.api, h, p);
        if self.answer(
            s,
            &format!("fmi3SetFMUState({inst:?}, {r:?})"),
            st,
            e,
            "§2.2.6.4: only this instance's live FMU states",
        )? == 0
            && let Some(k) = own
        {
            let abs = self.live[k].abs.clone();
            *self.abs_mut(s.unwrap()) = abs;
        }
        Ok(())
    }

    fn free_fmu_state(&mut self, inst: Inst, slot: SlotArg) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let (mut value, own, valid) = match slot {
            SlotArg::NullPtr => (std::ptr::null_mut(), None, Expect::OK.or(Expect::ERROR)),
            SlotArg::Holding(r) => {
                let (p, own) = self.state_value(s, r);
                (
                    p,
                    own,
                    if p.is_null() || own.is_some() {
                        Expect::OK
                    } else {
                        Expect::ERROR
                    },
                )
            }
        };
        let e = self.expect(s, F::FreeFmuState, valid);
        let st = raw::free_fmu_state(
            self.api,
            h,
            (slot != SlotArg::NullPtr).then_some(&mut value),
        );
        if self.answer(
            s,
            &format!("fmi3FreeFMUState({inst:?}, {slot:?})"),
            st,
            e,
            "§2.2.6.4: NULL is ignored; only own states",
        )? == 0
            && let Some(k) = own
        {
            if !value.is_null() {
                return Err(self.fail(
                    "fmi3FreeFMUState",
                    "*FMUState = NULL",
                    "not NULL",
                    "§2.2.6.4",
                ));
            }
            let l = self.live.remove(k);
            self.freed.push(l.ptr);
        }
        Ok(())
    }

    fn serialize(&mut self, inst: Inst, r: StateRef, size: SizeArg) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let (p, own) = self.state_value(s, r);
        let mut exact = 0usize;
        if own.is_some() {
            let st = raw::serialized_size(self.api, h, p, Some(&mut exact));
            let e = self.expect(s, F::SerializedFmuStateSize, Expect::OK);
            self.answer(
                s,
                &format!("fmi3SerializedFMUStateSize({inst:?}, {r:?})"),
                st,
                e,
                "§2.2.6.4",
            )?;
        }
        let (n, with_buf) = match size {
            SizeArg::Exact => (exact, true),
            SizeArg::Delta(d) => ((exact as i64 + i64::from(d)).max(0) as usize, true),
            SizeArg::HugeNull => (usize::MAX, false),
        };
        let valid = match (own, size) {
            (None, _) | (_, SizeArg::HugeNull) => Expect::ERROR,
            (Some(_), SizeArg::Exact) => Expect::OK,
            (Some(_), _) if n < exact => Expect::ERROR,
            // A larger buffer: the standard names `size` the buffer's size.
            (Some(_), _) => Expect::OK.or(Expect::ERROR),
        };
        let e = self.expect(s, F::SerializeFmuState, valid);
        let mut buf = vec![0u8; if with_buf { n } else { 0 }];
        let st = raw::serialize(self.api, h, p, with_buf.then_some(&mut buf[..]), n);
        if self.answer(
            s,
            &format!("fmi3SerializeFMUState({inst:?}, {r:?}, size {n} of {exact})"),
            st,
            e,
            "§2.2.6.4: size as fmi3SerializedFMUStateSize said",
        )? == 0
            && let Some(k) = own
        {
            buf.truncate(exact);
            let abs = self.live[k].abs.clone();
            self.pool.push((buf, abs));
        }
        Ok(())
    }

    fn deserialize(
        &mut self,
        inst: Inst,
        b: &BytesArg,
        null_out: bool,
    ) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let iface = self.abs(s).map(|a| a.iface);
        let pick = |k: u8| -> (Vec<u8>, Abs) {
            let same: Vec<&(Vec<u8>, Abs)> = self
                .pool
                .iter()
                .filter(|p| Some(p.1.iface) == iface)
                .collect();
            let all: Vec<&(Vec<u8>, Abs)> = self.pool.iter().collect();
            let from = if same.is_empty() { all } else { same };
            from[usize::from(k) % from.len()].clone()
        };
        // (bytes, abstract content if known, valid answers)
        let (bytes, content, valid): (Option<Vec<u8>>, Option<Abs>, Expect) = match b {
            BytesArg::Null => (None, None, Expect::ERROR),
            BytesArg::Valid(k) => {
                let (bytes, abs) = pick(*k);
                let v = if Some(abs.iface) == iface {
                    Expect::OK
                } else {
                    Expect::OK.or(Expect::ERROR)
                };
                (Some(bytes), Some(abs), v)
            }
            BytesArg::Truncated(k, len) => {
                let (mut bytes, _) = pick(*k);
                let n = bytes.len().max(1);
                bytes.truncate(usize::from(*len) % n);
                (Some(bytes), None, Expect::ERROR)
            }
            BytesArg::Flipped(k, pos, mask) => {
                let (mut bytes, _) = pick(*k);
                if !bytes.is_empty() {
                    let n = bytes.len();
                    bytes[usize::from(*pos) % n] ^= (*mask).max(1);
                }
                (Some(bytes), None, Expect::OK.or(Expect::ERROR))
            }
            BytesArg::OtherFmu(k) => {
                let (mut bytes, _) = pick(*k);
                for x in bytes.iter_mut().take(16) {
                    *x ^= 0x5a;
                }
                (Some(bytes), None, Expect::OK.or(Expect::ERROR))
            }
            BytesArg::Extended(k) => {
                let (mut bytes, _) = pick(*k);
                bytes.push(0);
                (Some(bytes), None, Expect::OK.or(Expect::ERROR))
            }
            BytesArg::Random(r) => (Some(r.clone()), None, Expect::OK.or(Expect::ERROR)),
        };
        let valid = if null_out { Expect::ERROR } else { valid };
        let e = self.expect(s, F::DeserializeFmuState, valid);
        let mut out: fmi3FMUState = std::ptr::null_mut();
        let st = raw::deserialize(
            self.api,
            h,
            bytes.as_deref(),
            (!null_out).then_some(&mut out),
        );
        let desc = format!(
            "fmi3DeserializeFMUState({inst:?}, {} bytes, null out {null_out})",
            bytes.as_ref().map_or(0, Vec::len)
        );
        if self.answer(
            s,
            &desc,
            st,
            e,
            "§2.2.6.4: only a serialized state of this FMU",
        )? == 0
        {
            if out.is_null() || self.live.iter().any(|l| l.ptr == out) {
                return Err(self.fail(&desc, "a new FMU state", "NULL or a live one", "§2.2.6.4"));
            }
            let owner = self.slots[s.unwrap()].as_ref().unwrap().id;
            let abs = content.unwrap_or_else(|| Abs {
                unknown: true,
                ..Abs::fresh(self.info, iface.unwrap())
            });
            self.freed.retain(|p| *p != out);
            self.live.push(Live {
                ptr: out,
                owner,
                abs,
            });
        }
        Ok(())
    }

    // -- Co-Simulation ------------------------------------------------------------------

    fn do_step(
        &mut self,
        inst: Inst,
        t: TimeArg,
        h_arg: StepArg,
        no_set_prior: bool,
        null_outs: bool,
    ) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let a = self.abs(s).cloned();
        let expected = a.as_ref().map_or(0.0, |a| a.time);
        let stop = a.as_ref().and_then(|a| a.stop);
        let t = match t {
            TimeArg::Expected => expected,
            TimeArg::Rel(r) => expected + r * expected.abs().max(1.0),
            TimeArg::Abs(x) => x,
        };
        let dt = match h_arg {
            StepArg::Small(k) => SMALL_STEPS[usize::from(k) % SMALL_STEPS.len()],
            StepArg::Val(x) => x,
            StepArg::ToStop => stop.map_or(1e-3, |st| st - t),
            StepArg::PastStop(r) => stop.map_or(1e-3, |st| st + r.abs() * st.abs().max(1.0) - t),
        };
        let args_ok = !null_outs
            && o::time_matches(t, expected)
            && dt.is_finite()
            && dt > 0.0
            && stop.is_none_or(|st| o::within_stop(t + dt, st));
        let legal = a
            .as_ref()
            .is_some_and(|a| !a.unknown && o::legal(F::DoStep, a.s, a.iface) == Legal::Yes);
        let calm = a.as_ref().is_some_and(|a| a.calm && !a.discarded);
        // Long steps of a model in an unknown numerical state can take minutes: skipped.
        let unknown = a.as_ref().is_some_and(|a| a.unknown);
        if ((args_ok && legal) || unknown) && (dt > 1.0 || (!calm && dt > 0.05)) {
            self.trace.push(format!(
                "#{} fmi3DoStep(t {t}, h {dt}) skipped (long)",
                self.index
            ));
            return Ok(());
        }
        let valid = if !args_ok {
            Expect::ERROR
        } else if a.as_ref().is_some_and(|a| a.discarded) {
            // §4.2: after a discarded step the importer may retry (or terminate).
            Expect::ANY
        } else if calm && t + dt <= 10.0 {
            Expect::OK.or(Expect::WARNING)
        } else {
            Expect::ANY
        };
        let e = self.expect(s, F::DoStep, valid);
        let (st, out) = raw::do_step(self.api, h, t, dt, no_set_prior, null_outs);
        let desc = format!("fmi3DoStep({inst:?}, t {t}, h {dt}, null outs {null_outs})");
        let st = self.answer(
            s,
            &desc,
            st,
            e,
            "§4.2: t the expected point, h > 0, not past stopTime, out-pointers",
        )?;
        if a.as_ref().is_some_and(|a| a.unknown) {
            return Ok(());
        }
        match st {
            0 | 1 => {
                let end = t + dt;
                if out.event_handling_needed || out.early_return || out.terminate_simulation {
                    return Err(self.fail(
                        &desc,
                        "eventHandlingNeeded, earlyReturn, terminateSimulation false",
                        &format!("{out:?}"),
                        "no Event Mode, no early return",
                    ));
                }
                if (out.last_successful_time - end).abs() > o::tol(end) {
                    return Err(self.fail(
                        &desc,
                        &format!("lastSuccessfulTime = {end}"),
                        &format!("{}", out.last_successful_time),
                        "§4.2: a completed step ends at t + h",
                    ));
                }
                let ab = self.abs_mut(s.unwrap());
                ab.time = end;
                ab.discarded = false;
                if end > 10.0 {
                    ab.calm = false;
                }
            }
            2 => {
                let lst = out.last_successful_time;
                if !(lst >= t - o::tol(t) && lst <= t + dt + o::tol(t + dt)) {
                    return Err(self.fail(
                        &desc,
                        "t ≤ lastSuccessfulTime ≤ t + h",
                        &format!("{lst}"),
                        "§4.2 fmi3Discard",
                    ));
                }
                let ab = self.abs_mut(s.unwrap());
                ab.discarded = true;
                ab.calm = false;
            }
            _ => {}
        }
        Ok(())
    }

    // -- Model Exchange -----------------------------------------------------------------

    fn update_discrete_states(&mut self, inst: Inst, null_outs: bool) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let valid = if null_outs {
            Expect::ERROR
        } else {
            self.evaluating(s)
        };
        let e = self.expect(s, F::UpdateDiscreteStates, valid);
        let (st, out) = raw::update_discrete_states(self.api, h, null_outs);
        let desc = format!("fmi3UpdateDiscreteStates({inst:?}, null outs {null_outs})");
        let st = self.answer(
            s,
            &desc,
            st,
            e,
            "§2.3 Event Mode (ME; CS without Event Mode: never)",
        )?;
        if matches!(st, 0 | 1) && self.abs(s).is_some_and(|a| !a.unknown) {
            let time = self.abs(s).unwrap().time;
            if out.next_event_time_defined
                && (out.next_event_time.is_nan() || out.next_event_time < time - o::tol(time))
            {
                return Err(self.fail(
                    &desc,
                    &format!("nextEventTime ≥ {time}"),
                    &format!("{}", out.next_event_time),
                    "a time event is not in the past",
                ));
            }
            let ab = self.abs_mut(s.unwrap());
            ab.needs_update = out.discrete_states_need_update || out.terminate_simulation;
            ab.next_event = out.next_event_time_defined.then_some(out.next_event_time);
            ab.announced = true;
            if out.values_changed {
                ab.x = None;
            }
        }
        Ok(())
    }

    fn enter_ct(&mut self, inst: Inst) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let Some(me) = self.me_api() else {
            return Ok(());
        };
        let valid = if self.abs(s).is_some_and(|a| a.needs_update) {
            Expect::OK.or(Expect::ERROR)
        } else {
            Expect::OK
        };
        let e = self.expect(s, F::EnterContinuousTimeMode, valid);
        let st = raw::enter_continuous_time_mode(&me, h);
        if self.answer(
            s,
            &format!("fmi3EnterContinuousTimeMode({inst:?})"),
            st,
            e,
            "§2.3 Event Mode → Continuous-Time Mode (ME)",
        )? == 0
        {
            let ab = self.abs_mut(s.unwrap());
            ab.s = S::ContinuousTimeMode;
            ab.cis_last = ab.time;
            ab.cis_prev = ab.time;
        }
        Ok(())
    }

    fn completed_integrator_step(
        &mut self,
        inst: Inst,
        null_outs: bool,
    ) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let Some(me) = self.me_api() else {
            return Ok(());
        };
        let valid = if null_outs {
            Expect::ERROR
        } else {
            self.evaluating(s)
        };
        let e = self.expect(s, F::CompletedIntegratorStep, valid);
        let (st, _enter, _term) = raw::completed_integrator_step(&me, h, false, null_outs);
        if matches!(
            self.answer(
                s,
                &format!("fmi3CompletedIntegratorStep({inst:?}, null outs {null_outs})"),
                st,
                e,
                "§3.2 Continuous-Time Mode"
            )?,
            0 | 1
        ) {
            let ab = self.abs_mut(s.unwrap());
            ab.cis_prev = ab.cis_last;
            ab.cis_last = ab.time;
        }
        Ok(())
    }

    fn set_time(&mut self, inst: Inst, t: TimeArg) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let Some(me) = self.me_api() else {
            return Ok(());
        };
        let a = self.abs(s).cloned();
        let now = a.as_ref().map_or(0.0, |a| a.time);
        let t = match t {
            TimeArg::Expected => now + 1e-3,
            TimeArg::Rel(r) => now + r * now.abs().max(1.0),
            TimeArg::Abs(x) => x,
        };
        let valid = match &a {
            Some(a) => {
                let floor = a.start.max(a.event_floor).max(a.cis_last);
                let lower = a.start.max(a.event_floor).max(a.cis_prev);
                match o::set_time(t, floor, lower) {
                    Legal::Yes => Expect::OK,
                    Legal::No => Expect::ERROR,
                    Legal::Either => Expect::OK.or(Expect::ERROR),
                }
            }
            None => Expect::ERROR,
        };
        let e = self.expect(s, F::SetTime, valid);
        let st = raw::set_time(&me, h, t);
        if self.answer(s, &format!("fmi3SetTime({inst:?}, {t})"), st, e, "§3.2 fmi3SetTime: finite, not before start, the last event or the second-last completed step")? == 0 {
            let ab = self.abs_mut(s.unwrap());
            ab.time = t;
            if t.abs() > 10.0 {
                ab.calm = false;
            }
        }
        Ok(())
    }

    fn n_of(&self, n: NArg, len: usize) -> (usize, bool) {
        match n {
            NArg::Exact => (len, false),
            NArg::Delta(d) => ((len as i64 + i64::from(d)).max(0) as usize, false),
            NArg::NullExact => (len, true),
            NArg::Zero => (0, false),
        }
    }

    fn set_continuous_states(
        &mut self,
        inst: Inst,
        x: StatesArg,
        n: NArg,
    ) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let Some(me) = self.me_api() else {
            return Ok(());
        };
        let big_n = self.info.number_of_states();
        let (count, null) = self.n_of(n, big_n);
        let base: Vec<f64> = self
            .abs(s)
            .and_then(|a| a.x.clone())
            .unwrap_or_else(|| vec![0.1; big_n]);
        let values: Vec<f64> = (0..count.max(big_n))
            .map(|i| match x {
                StatesArg::Scaled(f) => base.get(i).copied().unwrap_or(0.1) * (1.0 + f),
                StatesArg::All(v) => v,
            })
            .collect();
        let finite = values.iter().take(count).all(|v| v.is_finite());
        let valid = if count != big_n || (null && big_n > 0) {
            Expect::ERROR
        } else if !finite {
            Expect::ERROR.or(Expect::DISCARD)
        } else {
            Expect::OK
        };
        let e = self.expect(s, F::SetContinuousStates, valid);
        let st = raw::set_continuous_states(&me, h, (!null).then_some(&values[..]), count);
        if self.answer(
            s,
            &format!("fmi3SetContinuousStates({inst:?}, {x:?}, n {count}, null {null})"),
            st,
            e,
            "§3.2: nContinuousStates, finite values",
        )? == 0
        {
            let ab = self.abs_mut(s.unwrap());
            ab.x = Some(values[..big_n].to_vec());
            ab.calm = false;
        }
        Ok(())
    }

    fn get_vec(&mut self, inst: Inst, which: VecFn, n: NArg) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let Some(me) = self.me_api() else {
            return Ok(());
        };
        let (f, code, len) = match which {
            VecFn::Derivatives => (
                F::GetContinuousStateDerivatives,
                0,
                self.info.number_of_states(),
            ),
            VecFn::EventIndicators => (F::GetEventIndicators, 1, 0),
            VecFn::ContinuousStates => (F::GetContinuousStates, 2, self.info.number_of_states()),
            VecFn::Nominals => (
                F::GetNominalsOfContinuousStates,
                3,
                self.info.number_of_states(),
            ),
        };
        let (count, null) = self.n_of(n, len);
        let valid = if count != len || (null && count > 0) {
            Expect::ERROR
        } else if which == VecFn::Derivatives {
            self.evaluating(s).without(Expect::WARNING)
        } else {
            Expect::OK
        };
        let e = self.expect(s, f, valid);
        let mut out = vec![f64::NAN; count];
        let st = raw::get_vec(&me, h, code, (!null).then_some(&mut out[..]), count);
        let desc = format!("fmi3{which:?}({inst:?}, n {count}, null {null})");
        let st = self.answer(
            s,
            &desc,
            st,
            e,
            "§3.2: the vector lengths of the model description",
        )?;
        if st != 0 || count != len || null {
            return Ok(());
        }
        let Some(a) = self.abs(s).cloned() else {
            return Ok(());
        };
        if a.unknown || a.s == S::Error {
            return Ok(());
        }
        match which {
            VecFn::Nominals => {
                if !out.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(self.fail(
                        &desc,
                        "finite positive nominals",
                        &format!("{out:?}"),
                        "§2.3: nominals[i] > 0",
                    ));
                }
            }
            VecFn::ContinuousStates => {
                if let Some(x) = &a.x
                    && x.iter().zip(&out).any(|(a, b)| a.to_bits() != b.to_bits())
                {
                    return Err(self.fail(
                        &desc,
                        &format!("{x:?}"),
                        &format!("{out:?}"),
                        "the states last set",
                    ));
                }
                self.abs_mut(s.unwrap()).x = Some(out);
            }
            _ => {
                if a.calm && !out.iter().all(|v| v.is_finite()) {
                    return Err(self.fail(
                        &desc,
                        "finite values",
                        &format!("{out:?}"),
                        "an fmi3OK answer is finite",
                    ));
                }
            }
        }
        Ok(())
    }

    fn get_number(&mut self, inst: Inst, states: bool, null_out: bool) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let Some(me) = self.me_api() else {
            return Ok(());
        };
        let (f, want) = if states {
            (F::GetNumberOfContinuousStates, self.info.number_of_states())
        } else {
            (F::GetNumberOfEventIndicators, 0)
        };
        let e = self.expect(s, f, if null_out { Expect::ERROR } else { Expect::OK });
        let mut n = usize::MAX;
        let st = raw::get_number(&me, h, states, (!null_out).then_some(&mut n));
        let desc = format!(
            "fmi3GetNumberOf{}({inst:?}, null {null_out})",
            if states {
                "ContinuousStates"
            } else {
                "EventIndicators"
            }
        );
        if self.answer(
            s,
            &desc,
            st,
            e,
            "§2.3: the numbers of the model description",
        )? == 0
            && !null_out
            && n != want
        {
            return Err(self.fail(
                &desc,
                &want.to_string(),
                &n.to_string(),
                "the model description's number",
            ));
        }
        Ok(())
    }

    fn unsupported(&mut self, inst: Inst, which: Unsupported) -> Result<(), Box<Failure>> {
        let (s, h) = self.handle(inst);
        let e = self.expect(s, F::Unsupported, Expect::ERROR);
        let vr = [self.info.variables[0].value_reference];
        let st = match which {
            Unsupported::EnterConfigurationMode => {
                raw::simple(self.api, h, Simple::EnterConfigurationMode)
            }
            Unsupported::ExitConfigurationMode => {
                raw::simple(self.api, h, Simple::ExitConfigurationMode)
            }
            Unsupported::EvaluateDiscreteStates => {
                raw::simple(self.api, h, Simple::EvaluateDiscreteStates)
            }
            Unsupported::EnterStepMode => raw::simple(self.api, h, Simple::EnterStepMode),
            Unsupported::GetClock => raw::clock(self.api, h, true, &vr),
            Unsupported::SetClock => raw::clock(self.api, h, false, &vr),
            Unsupported::GetIntervalDecimal => raw::interval(self.api, h, 0, &vr),
            Unsupported::GetIntervalFraction => raw::interval(self.api, h, 1, &vr),
            Unsupported::GetShiftDecimal => raw::interval(self.api, h, 2, &vr),
            Unsupported::GetShiftFraction => raw::interval(self.api, h, 3, &vr),
            Unsupported::SetIntervalDecimal => raw::interval(self.api, h, 4, &vr),
            Unsupported::SetIntervalFraction => raw::interval(self.api, h, 5, &vr),
            Unsupported::SetShiftDecimal => raw::interval(self.api, h, 6, &vr),
            Unsupported::SetShiftFraction => raw::interval(self.api, h, 7, &vr),
            Unsupported::GetAdjointDerivative => {
                raw::derivative(self.api, h, true, vr[0], vr[0], false).0
            }
        };
        self.answer(s, &format!("{which:?}({inst:?})"), st, e, "no clocks, no structural parameters, no Event Mode in CS, no adjoint derivatives: fmi3Error with a message")?;
        Ok(())
    }
}
