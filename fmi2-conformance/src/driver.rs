//! Executes a call sequence against an FMU and checks every answer against the oracle.

use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::fmt;
use std::sync::Mutex;

use model_description::{BaseType, Causality, LOG_CATEGORIES, ModelInfo, VarType};

use crate::Fmi2Api;
use crate::input::{
    BytesArg, Call, Cat, Cats, CbArg, Count, FmuType, GuidArg, Inst, InstantiateArgs, LARGE_NVR,
    MeCall, NameArg, NxArg, ResArg, SMALL_STEPS, SetVal, SizeArg, SlotArg, StateRef, StatesArg,
    StatusFn, StepArg, TimeArg, Ty,
};
use crate::logcap::{self, Record};
use crate::oracle::{
    self, Abstract, DISCARD, ERROR, Expect, F, LState, Memo, ModelRules, OK, Value, WARNING,
    Warnings, legal_in, lookup, settable, status_name,
};
use crate::raw;

/// How to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// The FMU is documented to recognise any `fmi2FMUstate` value that is not one of its
    /// live FMU states (foreign, freed, another instance's) without dereferencing it (a
    /// registry, `fmi2-export` `own_state`). Only then are such values passed.
    pub fmu_states_checked_by_registry: bool,
    /// What the FMU's documentation adds to the generic rules (default:
    /// [`oracle::GenericRules`], which accepts every numerics-dependent answer).
    pub rules: &'static dyn ModelRules,
    /// The FMU's 10 Model Exchange functions (its in-process shims, [`crate::me_api!`]),
    /// required exactly when its table says `model_exchange: true`: the driver then also
    /// instantiates it with `fmi2ModelExchange` and runs the ME calls. `None`: a
    /// Co-Simulation-only FMU (the ME calls of a sequence are skipped, and
    /// `fmi2Instantiate(fmi2ModelExchange)` must return NULL).
    pub model_exchange: Option<crate::Fmi2MeApi>,
}

impl Default for Options {
    /// Strict, for FMUs built on `fmi2-export` (registry-checked FMU states).
    fn default() -> Self {
        Options {
            fmu_states_checked_by_registry: true,
            rules: &oracle::GenericRules,
            model_exchange: None,
        }
    }
}

/// A mismatch between the FMU and the oracle.
#[derive(Debug, Clone)]
pub struct Failure {
    /// Index of the call in the sequence (`None`: set-up or final check), and of the
    /// sub-call for the macro calls.
    pub index: String,
    /// The call as executed (arguments resolved).
    pub call: String,
    pub expected: String,
    pub actual: String,
    pub reason: String,
    /// The FMU's last log message before the failure.
    pub last_log: Option<String>,
    /// The calls executed so far, with their statuses (the last ones).
    pub trace: Vec<String>,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "FMI 2.0 conformance failure at call {}:", self.index)?;
        writeln!(f, "  call:     {}", self.call)?;
        writeln!(f, "  expected: {}", self.expected)?;
        writeln!(f, "  actual:   {}", self.actual)?;
        writeln!(f, "  reason:   {}", self.reason)?;
        writeln!(
            f,
            "  last log: {}",
            self.last_log.as_deref().unwrap_or("(none)")
        )?;
        writeln!(f, "  trace (most recent last):")?;
        for line in &self.trace {
            writeln!(f, "    {line}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Failure {}

/// Runs `calls` with the default (strict) [`Options`].
pub fn run(api: &Fmi2Api, info: &'static ModelInfo, calls: &[Call]) -> Result<(), Box<Failure>> {
    run_with(api, info, calls, &Options::default())
}

/// Decodes `data` ([`crate::decode`]) and runs it: the entry point of the fuzz targets and
/// the proptest tests.
pub fn run_bytes(
    api: &Fmi2Api,
    info: &'static ModelInfo,
    data: &[u8],
    opts: &Options,
) -> Result<(), Box<Failure>> {
    run_with(api, info, &crate::decode(data), opts)
}

/// Runs `calls`: a fresh instance in slot A (plus one captured serialized state and a
/// golden reference run on a third, temporary instance), then the calls, then the health
/// check on every live instance, then FreeInstance of all.
pub fn run_with(
    api: &Fmi2Api,
    info: &'static ModelInfo,
    calls: &[Call],
    opts: &Options,
) -> Result<(), Box<Failure>> {
    run_traced(api, info, calls, opts).0
}

/// [`run_with`], also returning the trace of every executed call with its answer (for
/// coverage statistics and debugging).
pub fn run_traced(
    api: &Fmi2Api,
    info: &'static ModelInfo,
    calls: &[Call],
    opts: &Options,
) -> (Result<(), Box<Failure>>, Vec<String>) {
    let mut d = Driver::new(api, info, opts);
    let result = d.run(calls);
    d.free_all();
    (result, std::mem::take(&mut d.trace))
}

/// How often each function answered with each status over `runs` pseudo-random inputs of
/// `len` bytes (a deterministic xorshift stream from `seed`): a quick look at how deep the
/// generator gets. Failures count under `"FAILURE"`; the orders of the calls at the
/// communication points (inputs set, outputs read, then the step that succeeded) under
/// `"order: …"` (e.g. `"order: get set step"`, and `"order: changed within the run"`).
pub fn status_histogram(
    api: &Fmi2Api,
    info: &'static ModelInfo,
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
                x as u8
            })
            .collect();
        let (r, trace) = run_traced(api, info, &crate::decode(&data), opts);
        if r.is_err() {
            *hist.entry("FAILURE".to_string()).or_default() += 1;
        }
        for line in trace.iter().filter(|l| l.starts_with('#')) {
            if let Some((_, order)) = line.split_once(" order: ") {
                *hist.entry(format!("order: {order}")).or_default() += 1;
                continue;
            }
            let mut words = line.split_whitespace();
            let func = words.nth(1).unwrap_or("?").split('(').next().unwrap_or("?");
            let answer = if line.contains(") skipped (") {
                "skipped"
            } else {
                line.rsplit("-> ").next().unwrap_or("?")
            };
            if func.starts_with("fmi2") && !func.starts_with("fmi2FreeInstance") {
                *hist.entry(format!("{func} {answer}")).or_default() += 1;
            }
        }
    }
    hist
}

const MAX_BUFFERS: usize = 8;
const TRACE_LEN: usize = 40;

#[derive(Debug)]
struct Slot {
    inst: Option<raw::Instance>,
    /// `None`: the oracle does not know the content (an arbitrary deserialized state was
    /// set); it learns it again at Reset.
    abs: Option<Abstract>,
    /// The order of the master's calls, for the coverage statistics (not checked).
    order: Order,
    /// Instantiated with `fmi2ModelExchange` (known even when `abs` is not).
    me: bool,
}

/// The order of a master's calls at the communication points of one instance, as the
/// coverage statistics count them (trace lines `#i order: …`): the inputs set (`S`) and
/// outputs read (`G`) by calls that returned OK in StepComplete since the last step,
/// consecutive repeats merged, and for the run since initialization whether a point set
/// before it read and whether one read before it set.
#[derive(Debug, Clone, Default)]
struct Order {
    point: Vec<u8>,
    set_first: bool,
    get_first: bool,
    change_reported: bool,
}

impl Order {
    fn note(&mut self, what: u8) {
        if self.point.last() != Some(&what) {
            self.point.push(what);
        }
    }

    /// The words of the current point's order, ending with the step (at most five calls
    /// shown).
    fn words(&self) -> String {
        let mut w: Vec<&str> = self
            .point
            .iter()
            .take(5)
            .map(|c| if *c == b'S' { "set" } else { "get" })
            .collect();
        if self.point.len() > 5 {
            w.push("…");
        }
        w.push("step");
        w.join(" ")
    }
}

#[derive(Debug)]
struct LiveState {
    addr: usize,
    owner: usize,
    snapshot: Option<Abstract>,
}

/// How the prelude of a call with an instance went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pre {
    /// NULL handle: Error, nothing changes.
    Null,
    /// The state is unknown: any answer.
    Unknown,
    /// Illegal in the current state: Error → state Error.
    Illegal,
    Legal,
}

/// How an `fmi2FMUstate` value relates to the instance it is given to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owned {
    Null,
    /// Index into `live`.
    Own(usize),
    Foreign,
}

struct Driver<'a> {
    api: raw::Library,
    info: &'static ModelInfo,
    rules: &'static dyn ModelRules,
    opts: &'a Options,
    slots: [Slot; 2],
    live: Vec<LiveState>,
    freed: Vec<usize>,
    /// Serialized states: the bytes, their content, whether they are of a Model Exchange
    /// instance.
    buffers: Vec<(Vec<u8>, Option<Abstract>, bool)>,
    /// Memory that is no FMU state (its address is passed as one).
    dummy: Box<[u64; 4]>,
    trace: Vec<String>,
    index: String,
    last_log: Option<String>,
    golden: Vec<u64>,
    /// The golden outputs of the Model Exchange health-check run (empty without ME).
    golden_me: Vec<u64>,
}

impl fmt::Debug for Driver<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Driver")
            .field("model", &self.info.model_identifier)
            .finish_non_exhaustive()
    }
}

/// The golden outputs of the health-check run, per GUID and interface (true: Model
/// Exchange), the first ever computed in this process: every later fresh or reset instance
/// must reproduce them bit for bit.
#[allow(clippy::type_complexity)]
static GOLDEN_BY_GUID: Mutex<Option<HashMap<(&'static str, bool), Vec<u64>>>> = Mutex::new(None);

fn slot_index(i: Inst) -> Option<usize> {
    match i {
        Inst::A => Some(0),
        Inst::B => Some(1),
        Inst::Null => None,
    }
}

impl<'a> Driver<'a> {
    fn new(api: &'a Fmi2Api, info: &'static ModelInfo, opts: &'a Options) -> Driver<'a> {
        Driver {
            api: raw::library(api, opts.model_exchange),
            info,
            rules: opts.rules,
            opts,
            slots: [
                Slot {
                    inst: None,
                    abs: None,
                    order: Order::default(),
                    me: false,
                },
                Slot {
                    inst: None,
                    abs: None,
                    order: Order::default(),
                    me: false,
                },
            ],
            live: Vec::new(),
            freed: Vec::new(),
            buffers: Vec::new(),
            dummy: Box::new([0x5A5A_5A5A_5A5A_5A5A; 4]),
            trace: Vec::new(),
            index: "setup".into(),
            last_log: None,
            golden: Vec::new(),
            golden_me: Vec::new(),
        }
    }

    fn run(&mut self, calls: &[Call]) -> Result<(), Box<Failure>> {
        if !logcap::install() {
            return Err(self.fail(
                "log capture",
                "-",
                "-",
                "another `log` logger is installed in this process".into(),
            ));
        }
        logcap::take();
        if self.info.model_exchange != self.opts.model_exchange.is_some() {
            return Err(self.fail(
                "setup",
                "the Model Exchange functions exactly for a table with model_exchange: true",
                &format!("{}", self.opts.model_exchange.is_some()),
                format!(
                    "{}'s table says model_exchange: {}, but Options::model_exchange is {}: \
                     pass the crate's ME shims (`model_exchange = true` in the test macros, \
                     `fmi2_conformance::me_api!`) exactly for an ME FMU",
                    self.info.model_identifier,
                    self.info.model_exchange,
                    if self.opts.model_exchange.is_some() {
                        "set"
                    } else {
                        "None"
                    }
                ),
            ));
        }
        // The golden runs on a fresh, temporary instance (of each interface).
        self.index = "setup".into();
        self.instantiate_normal(1)?;
        self.golden = self.health_check(1)?;
        self.free_slot(1);
        self.check_golden(false)?;
        if self.info.model_exchange {
            self.instantiate(1, &InstantiateArgs::ME)?;
            if self.slots[1].inst.is_none() {
                return Err(self.fail(
                    "fmi2Instantiate (fmi2ModelExchange)",
                    "an instance",
                    "NULL",
                    "a correct fmi2Instantiate of Model Exchange failed".into(),
                ));
            }
            self.golden_me = self.health_check(1)?;
            self.free_slot(1);
            self.check_golden(true)?;
        }
        self.setup_slot_a()?;
        for (i, c) in calls.iter().enumerate() {
            self.index = format!("#{i}");
            self.exec(c)?;
        }
        self.index = "final".into();
        for s in 0..2 {
            if self.slots[s].inst.is_some() {
                self.check(s)?;
            }
        }
        Ok(())
    }

    /// The golden run of the interface `me` must reproduce the first of this process.
    fn check_golden(&mut self, me: bool) -> Result<(), Box<Failure>> {
        let golden = if me { &self.golden_me } else { &self.golden };
        {
            let mut map = GOLDEN_BY_GUID.lock().unwrap_or_else(|e| e.into_inner());
            let first = map
                .get_or_insert_with(HashMap::new)
                .entry((self.info.guid, me))
                .or_insert_with(|| golden.clone());
            if first != golden {
                let (a, b) = (first.clone(), golden.clone());
                return Err(self.fail(
                    "golden run",
                    "the same outputs as the first fresh instance of this process",
                    "different outputs",
                    format!(
                        "a fresh instance does not reproduce an earlier fresh instance's \
                         outputs (state shared between instances?): {}",
                        describe_diff(self.info, &a, &b)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Slot A: a fresh instance, and one valid serialized state of it.
    fn setup_slot_a(&mut self) -> Result<(), Box<Failure>> {
        self.instantiate_normal(0)?;
        let slot = SlotArg::Holding(StateRef::Null);
        self.exec(&Call::GetFmuState {
            inst: Inst::A,
            slot,
        })?;
        let k = (self.live.len() - 1) as u8;
        self.exec(&Call::SerializeFmuState {
            inst: Inst::A,
            state: StateRef::Live(k),
            size: SizeArg::Exact,
            null_bytes: false,
        })?;
        self.exec(&Call::FreeFmuState {
            inst: Inst::A,
            slot: SlotArg::Holding(StateRef::Live(k)),
        })?;
        if self.buffers.is_empty() {
            return Err(self.fail(
                "setup",
                "a serialized FMU state",
                "none",
                "could not serialize the state of a fresh instance".into(),
            ));
        }
        Ok(())
    }

    fn free_all(&mut self) {
        for s in 0..2 {
            self.free_slot(s);
        }
        logcap::take();
    }

    // -----------------------------------------------------------------------------------
    // Bookkeeping helpers
    // -----------------------------------------------------------------------------------

    fn fail(&self, call: &str, expected: &str, actual: &str, reason: String) -> Box<Failure> {
        let start = self.trace.len().saturating_sub(TRACE_LEN);
        Box::new(Failure {
            index: self.index.clone(),
            call: call.to_string(),
            expected: expected.to_string(),
            actual: actual.to_string(),
            reason,
            last_log: self.last_log.clone(),
            trace: self.trace[start..].to_vec(),
        })
    }

    fn handle(&self, s: Option<usize>) -> Option<&raw::Instance> {
        s.and_then(|s| self.slots[s].inst.as_ref())
    }

    /// The slot of `i` if it holds an instance.
    fn live_slot(&self, i: Inst) -> Option<usize> {
        slot_index(i).filter(|&s| self.slots[s].inst.is_some())
    }

    fn pre(&self, s: Option<usize>, f: F) -> Pre {
        let Some(s) = s else { return Pre::Null };
        let me = self.slots[s].me;
        // A function of the other interface is refused whatever the content.
        if oracle::interface_of(f).is_some_and(|i| i != me) {
            return Pre::Illegal;
        }
        let always = matches!(
            f,
            F::SetDebugLogging
                | F::Reset
                | F::GetFmuState
                | F::SetFmuState
                | F::FreeFmuState
                | F::SerializedFmuStateSize
                | F::SerializeFmuState
                | F::DeSerializeFmuState
        );
        match &self.slots[s].abs {
            None if always => Pre::Legal,
            None => Pre::Unknown,
            Some(a) if legal_in(f, a.state, me) => Pre::Legal,
            Some(_) => Pre::Illegal,
        }
    }

    fn abs(&self, s: usize) -> Option<&Abstract> {
        self.slots[s].abs.as_ref()
    }

    fn abs_mut(&mut self, s: usize) -> Option<&mut Abstract> {
        self.slots[s].abs.as_mut()
    }

    /// Notes for the coverage statistics a Set of the variables `vars` (`S` if an input is
    /// among them) or a Get (`G` if an output is) that returned OK on slot `s` in
    /// StepComplete.
    fn note_order(&mut self, s: usize, vars: &[usize], causality: Causality, what: u8) {
        let stepping = self.abs(s).is_some_and(|a| a.state == LState::StepComplete);
        if stepping
            && vars
                .iter()
                .any(|&i| self.info.variables[i].causality == causality)
        {
            self.slots[s].order.note(what);
        }
    }

    /// After a DoStep on slot `s` that returned `status`: the order of the point's calls
    /// into the trace (`#i order: set get step`), and once per run `#i order: changed
    /// within the run` when one point set before it read and another read before it set
    /// (not for the health check's run).
    fn note_step(&mut self, s: Option<usize>, status: u32) {
        let Some(s) = s else { return };
        // The health check's fixed run is the driver's, not the generator's: not counted.
        let checking = self.index.contains("check.");
        if matches!(status, OK | WARNING) && !checking {
            let o = &mut self.slots[s].order;
            let (first_s, first_g) = (
                o.point.iter().position(|&c| c == b'S'),
                o.point.iter().position(|&c| c == b'G'),
            );
            match (first_s, first_g) {
                (Some(i), Some(j)) if i < j => o.set_first = true,
                (Some(_), Some(_)) => o.get_first = true,
                _ => {}
            }
            let line = format!("{} order: {}", self.index, o.words());
            let changed = o.set_first && o.get_first && !o.change_reported;
            o.change_reported |= changed;
            self.trace.push(line);
            if changed {
                self.trace
                    .push(format!("{} order: changed within the run", self.index));
            }
        }
        self.slots[s].order.point.clear();
    }

    fn state_value(&self, r: StateRef) -> usize {
        let registry = self.opts.fmu_states_checked_by_registry;
        match r {
            StateRef::Null => 0,
            StateRef::Live(k) if !self.live.is_empty() => {
                self.live[usize::from(k) % self.live.len()].addr
            }
            StateRef::Live(_) => 0,
            StateRef::Freed(k) if registry && !self.freed.is_empty() => {
                self.freed[usize::from(k) % self.freed.len()]
            }
            StateRef::Freed(_) | StateRef::Dummy if registry => self.dummy.as_ptr() as usize,
            StateRef::InstanceHandle(i) if registry => {
                self.handle(slot_index(i)).map_or(0, raw::Instance::addr)
            }
            _ => 0,
        }
    }

    fn owned(&self, s: usize, addr: usize) -> Owned {
        if addr == 0 {
            return Owned::Null;
        }
        match self.live.iter().position(|l| l.addr == addr) {
            Some(k) if self.live[k].owner == s => Owned::Own(k),
            _ => Owned::Foreign,
        }
    }

    fn free_slot(&mut self, s: usize) {
        if let Some(inst) = self.slots[s].inst.take() {
            raw::free_instance(&self.api, Some(inst));
            self.trace
                .push(format!("{} FreeInstance(slot {s})", self.index));
            // The instance freed its FMU states.
            let (gone, keep): (Vec<_>, Vec<_>) = std::mem::take(&mut self.live)
                .into_iter()
                .partition(|l| l.owner == s);
            self.live = keep;
            self.freed.extend(gone.into_iter().map(|l| l.addr));
            self.freed.truncate(64);
        }
        self.slots[s].abs = None;
        self.slots[s].order = Order::default();
        self.slots[s].me = false;
        logcap::take();
    }

    /// Checks one answer: status acceptable, no internal error logged, every Error logged;
    /// records it in the trace.
    fn verify(
        &mut self,
        call: &str,
        expect: Expect,
        status: u32,
        has_logger: bool,
    ) -> Result<Vec<Record>, Box<Failure>> {
        let logs = logcap::take();
        if let Some(r) = logs.last() {
            self.last_log = Some(format!("[{}] {}: {}", r.level, r.target, r.message));
        }
        self.trace
            .push(format!("{} {call} -> {}", self.index, status_name(status)));
        for r in &logs {
            let m = r.message.to_lowercase();
            if m.contains("internal error") || m.contains("panic") {
                return Err(self.fail(
                    call,
                    &expect.to_string(),
                    &status_name(status),
                    format!("the FMU logged an internal error: {}", r.message),
                ));
            }
        }
        if !expect.accepts(status) {
            return Err(self.fail(
                call,
                &expect.to_string(),
                &status_name(status),
                "status differs from the FMI 2.0 state table / documented rules".into(),
            ));
        }
        if has_logger && status == ERROR && !logs.iter().any(|r| r.level == log::Level::Error) {
            return Err(self.fail(
                call,
                &expect.to_string(),
                &status_name(status),
                "fmi2Error returned without an error message (errors are always logged)".into(),
            ));
        }
        if has_logger && status == WARNING && warnings_in(&logs) == 0 {
            return Err(self.fail(
                call,
                &expect.to_string(),
                &status_name(status),
                "fmi2Warning returned without a message of status fmi2Warning (FMI 2.0.4 \
                 §2.1.3: the logger has shown the prepared message; warnings are always logged)"
                    .into(),
            ));
        }
        Ok(logs)
    }

    /// The full expectation for a call given its prelude and the expectation if legal, and
    /// the verification; moves the instance to Error on Error.
    fn finish(
        &mut self,
        s: Option<usize>,
        pre: Pre,
        call: &str,
        legal_expect: Expect,
        status: u32,
    ) -> Result<Vec<Record>, Box<Failure>> {
        let expect = match pre {
            Pre::Null | Pre::Illegal => Expect::ERROR,
            Pre::Unknown => Expect::ANY,
            Pre::Legal => legal_expect,
        };
        let logs = self.verify(call, expect, status, s.is_some())?;
        if status == ERROR
            && let Some(a) = s.and_then(|s| self.abs_mut(s))
        {
            a.state = LState::Error;
        }
        Ok(logs)
    }

    // -----------------------------------------------------------------------------------
    // Instantiate
    // -----------------------------------------------------------------------------------

    fn instantiate_normal(&mut self, s: usize) -> Result<(), Box<Failure>> {
        self.instantiate(s, &InstantiateArgs::NORMAL)?;
        if self.slots[s].inst.is_none() {
            return Err(self.fail(
                "fmi2Instantiate (normal arguments)",
                "an instance",
                "NULL",
                "a correct fmi2Instantiate failed".into(),
            ));
        }
        Ok(())
    }

    fn instantiate(&mut self, s: usize, a: &InstantiateArgs) -> Result<(), Box<Failure>> {
        self.free_slot(s);
        let name: Option<CString> = match a.name {
            NameArg::Normal => Some(CString::new(format!("inst{s}")).expect("no NUL")),
            NameArg::Null => None,
            NameArg::Empty => Some(CString::default()),
            NameArg::Percent => Some(c"a%s%n%d%%b".to_owned()),
            NameArg::Long => Some(CString::new("x".repeat(300)).expect("no NUL")),
            NameArg::NonUtf8 => Some(CString::new(vec![0xC3, 0x28, b'n']).expect("no NUL")),
            NameArg::Newline => Some(c"a\nb".to_owned()),
        };
        let fmu_type = match a.fmu_type {
            FmuType::CoSimulation => 1,
            FmuType::ModelExchange => 0,
            FmuType::Other(x) => x,
        };
        let guid: Option<String> = match a.guid {
            GuidArg::Correct => Some(self.info.guid.into()),
            GuidArg::Null => None,
            GuidArg::OtherFmu => Some(oracle::other_guid(self.info).into()),
            GuidArg::Empty => Some(String::new()),
            GuidArg::Garbage => Some("{not-a-guid}".into()),
            GuidArg::Braceless => Some(self.info.guid.trim_matches(['{', '}']).into()),
            GuidArg::Uppercase => Some(self.info.guid.to_uppercase()),
        };
        let guid = guid.map(|g| CString::new(g).expect("no NUL"));
        let resource: Option<CString> = match a.resource {
            ResArg::Null => None,
            ResArg::Good => Some(c"file:///tmp/scara%20fmu/resources".to_owned()),
            ResArg::GoodSlash => Some(c"file:///tmp/scara%20fmu/resources/".to_owned()),
            ResArg::FileColon => Some(c"file:/tmp/x".to_owned()),
            ResArg::Localhost => Some(c"file://localhost/tmp/x/".to_owned()),
            ResArg::Http => Some(c"http://example.com/x".to_owned()),
            ResArg::BadEscape => Some(c"file:///x%zz".to_owned()),
            ResArg::NulEscape => Some(c"file:///x%00".to_owned()),
            ResArg::Empty => Some(CString::default()),
            ResArg::NonUtf8 => Some(CString::new(vec![b'f', 0xFF, 0xFE]).expect("no NUL")),
            ResArg::Relative => Some(c"resources".to_owned()),
        };
        // The importer's C logger into this thread's log (`logcap`); `WithEnv` passes a
        // non-NULL environment that no logger reads as an object.
        let (logger, memory, environment) = match a.callbacks {
            CbArg::Normal | CbArg::NullStruct => (true, false, raw::Environment::Thread),
            CbArg::NullLogger => (false, false, raw::Environment::Thread),
            CbArg::WithMemory => (true, true, raw::Environment::Thread),
            CbArg::WithEnv => (true, false, raw::Environment::Opaque),
        };
        let callbacks = match a.callbacks {
            CbArg::NullStruct => raw::Callbacks::Null,
            _ => raw::Callbacks::Struct {
                logger,
                memory,
                environment,
            },
        };
        let has_logger = !matches!(a.callbacks, CbArg::NullStruct | CbArg::NullLogger);
        let name_ok = name.as_ref().is_some_and(|n| !n.is_empty());
        let me = fmu_type == 0;
        let expect_ok = has_logger
            && name_ok
            && (fmu_type == 1 || (me && self.info.model_exchange))
            && guid
                .as_ref()
                .is_some_and(|g| g.as_bytes() == self.info.guid.as_bytes());
        let got = raw::instantiate(
            &self.api,
            name.as_deref(),
            fmu_type,
            guid.as_deref(),
            resource.as_deref(),
            callbacks,
            a.visible,
            a.logging_on,
        );
        let call = format!("fmi2Instantiate(slot {s}, {a:?})");
        let logs = logcap::take();
        if let Some(r) = logs.last() {
            self.last_log = Some(format!("[{}] {}: {}", r.level, r.target, r.message));
        }
        self.trace.push(format!(
            "{} {call} -> {}",
            self.index,
            if got.is_some() { "instance" } else { "NULL" }
        ));
        let ok = got.is_some();
        self.slots[s].inst = got;
        if let Some(r) = logs.iter().find(|r| {
            let m = r.message.to_lowercase();
            m.contains("internal error") || m.contains("panic")
        }) {
            return Err(self.fail(
                &call,
                "-",
                "-",
                format!("the FMU logged an internal error: {}", r.message),
            ));
        }
        if ok != expect_ok {
            return Err(self.fail(
                &call,
                if expect_ok { "an instance" } else { "NULL" },
                if ok { "an instance" } else { "NULL" },
                "fmi2Instantiate must fail exactly for NULL callbacks/logger, a NULL or empty \
                 name, a fmuType other than fmi2CoSimulation (or fmi2ModelExchange for an FMU \
                 whose table declares it), or a GUID other than the model's"
                    .into(),
            ));
        }
        if !ok && has_logger && !logs.iter().any(|r| r.level == log::Level::Error) {
            return Err(self.fail(
                &call,
                "an error message",
                "none",
                "a failed fmi2Instantiate with a logger must say why".into(),
            ));
        }
        if ok {
            self.slots[s].abs = Some(Abstract::new_for(self.info, me));
            self.slots[s].order = Order::default();
            self.slots[s].me = me;
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------
    // One call
    // -----------------------------------------------------------------------------------

    fn exec(&mut self, call: &Call) -> Result<(), Box<Failure>> {
        match call {
            Call::GetTypesPlatform => {
                let got = raw::types_platform(&self.api);
                self.trace
                    .push(format!("{} fmi2GetTypesPlatform -> {got:?}", self.index));
                if got.as_deref() != Some("default") {
                    return Err(self.fail(
                        "fmi2GetTypesPlatform",
                        "\"default\"",
                        &format!("{got:?}"),
                        "wrong platform string".into(),
                    ));
                }
                Ok(())
            }
            Call::GetVersion => {
                let got = raw::version(&self.api);
                self.trace
                    .push(format!("{} fmi2GetVersion -> {got:?}", self.index));
                if got.as_deref() != Some("2.0") {
                    return Err(self.fail(
                        "fmi2GetVersion",
                        "\"2.0\"",
                        &format!("{got:?}"),
                        "wrong version string".into(),
                    ));
                }
                Ok(())
            }
            Call::SetDebugLogging { inst, on, cats } => self.set_debug_logging(*inst, *on, cats),
            Call::Instantiate { slot, args } => {
                let s = slot_index(*slot).unwrap_or(0);
                self.instantiate(s, args)
            }
            Call::FreeInstance { inst } => {
                match self.live_slot(*inst) {
                    Some(s) => self.free_slot(s),
                    None => {
                        raw::free_instance(&self.api, None);
                        self.trace
                            .push(format!("{} fmi2FreeInstance(NULL)", self.index));
                        let logs = logcap::take();
                        if !logs.is_empty() {
                            return Err(self.fail(
                                "fmi2FreeInstance(NULL)",
                                "a silent no-op",
                                "a log message",
                                "FreeInstance(NULL) has no logger to log to".into(),
                            ));
                        }
                    }
                }
                Ok(())
            }
            Call::SetupExperiment {
                inst,
                tolerance_defined,
                tolerance,
                start,
                stop_defined,
                stop,
            } => self.setup_experiment(
                *inst,
                tolerance_defined.then_some(*tolerance),
                *tolerance,
                *start,
                stop_defined.then_some(*stop),
                *stop,
            ),
            Call::EnterInitializationMode { inst } => {
                self.lifecycle(*inst, F::EnterInitializationMode)
            }
            Call::ExitInitializationMode { inst } => {
                self.lifecycle(*inst, F::ExitInitializationMode)
            }
            Call::Terminate { inst } => self.lifecycle(*inst, F::Terminate),
            Call::Reset { inst } => self.lifecycle(*inst, F::Reset),
            Call::Get {
                inst,
                ty,
                vrs,
                nvr,
                null_vr,
                null_values,
            } => self
                .get(*inst, *ty, vrs, *nvr, *null_vr, *null_values)
                .map(|_| ()),
            Call::Set {
                inst,
                ty,
                vrs,
                values,
                nvr,
                null_vr,
                null_values,
            } => self.set(*inst, *ty, vrs, values, *nvr, *null_vr, *null_values),
            Call::GetFmuState { inst, slot } => self.get_fmu_state(*inst, *slot),
            Call::SetFmuState { inst, state } => self.set_fmu_state(*inst, *state),
            Call::FreeFmuState { inst, slot } => self.free_fmu_state(*inst, *slot),
            Call::SerializedFmuStateSize {
                inst,
                state,
                null_size,
            } => self.serialized_size(*inst, *state, *null_size).map(|_| ()),
            Call::SerializeFmuState {
                inst,
                state,
                size,
                null_bytes,
            } => self.serialize(*inst, *state, *size, *null_bytes),
            Call::DeSerializeFmuState { inst, bytes, slot } => {
                self.deserialize(*inst, bytes, *slot)
            }
            Call::GetDirectionalDerivative { inst } => self.unsupported(*inst, 0),
            Call::SetRealInputDerivatives { inst } => self.unsupported(*inst, 1),
            Call::GetRealOutputDerivatives { inst } => self.unsupported(*inst, 2),
            Call::CancelStep { inst } => self.unsupported(*inst, 3),
            Call::DoStep {
                inst,
                t,
                h,
                no_set_prior,
            } => self.do_step(*inst, *t, *h, *no_set_prior),
            Call::GetStatus {
                inst,
                which,
                kind,
                null_value,
            } => self.get_status(*inst, *which, *kind, *null_value),
            Call::Init { inst, stop } => {
                let stop_value = if *stop { 1.0 } else { 0.0 };
                self.setup_experiment(*inst, None, 0.0, 0.0, stop.then_some(1.0), stop_value)?;
                self.lifecycle(*inst, F::EnterInitializationMode)?;
                self.lifecycle(*inst, F::ExitInitializationMode)
            }
            Call::Check { inst } => match self.live_slot(*inst) {
                Some(s) => self.check(s),
                None => Ok(()),
            },
            Call::Advance { inst, arg } => self.advance(*inst, *arg),
            Call::Exchange { inst, arg } => self.exchange(*inst, *arg),
            Call::Me { inst, call } => self.me(*inst, call, None).map(|_| ()),
            Call::MeAdvance { inst, arg } => self.me_advance(*inst, *arg),
        }
    }

    /// [`Call::Exchange`]: a master's calls at a communication point.
    fn exchange(&mut self, inst: Inst, arg: u8) -> Result<(), Box<Failure>> {
        let info = self.info;
        let s = self.live_slot(inst);
        let abs = s.and_then(|s| self.abs(s));
        let t = abs.map_or(0.0, |a| a.time);
        let stamp = |v: &model_description::Variable| match v.ty {
            VarType::Real { unit, .. } => unit == Some("s"),
            _ => false,
        };
        let scale = 1e-3 * f64::from(arg >> 6);
        let (mut inputs, mut values) = (Vec::new(), Vec::new());
        for (k, v) in info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input && v.ty.base_type() == BaseType::Real)
            .enumerate()
        {
            let start = match v.ty {
                VarType::Real { start, .. } => start.unwrap_or(0.0),
                _ => 0.0,
            };
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let x = if stamp(v) {
                if arg & 0x20 != 0 { t + 1e-3 } else { t }
            } else {
                start + sign * (scale * (k as f64 + 1.0) + 0.01 * t)
            };
            inputs.push(crate::input::Vr::Raw(v.value_reference));
            values.push(SetVal::Real(x));
        }
        let outputs: Vec<crate::input::Vr> = info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.ty.base_type() == BaseType::Real)
            .filter(|v| arg & 0x10 != 0 || !stamp(v))
            .map(|v| crate::input::Vr::Raw(v.value_reference))
            .collect();
        for c in crate::input::EXCHANGE_ORDERS[usize::from(arg & 7)].bytes() {
            let call = match c {
                b'S' if !inputs.is_empty() => Call::Set {
                    inst,
                    ty: Ty::Real,
                    vrs: inputs.clone(),
                    values: values.clone(),
                    nvr: Count::Len,
                    null_vr: false,
                    null_values: false,
                },
                b'G' if !outputs.is_empty() => Call::Get {
                    inst,
                    ty: Ty::Real,
                    vrs: outputs.clone(),
                    nvr: Count::Len,
                    null_vr: false,
                    null_values: false,
                },
                _ => continue,
            };
            self.exec(&call)?;
        }
        let h = 1e-3;
        let steppable = s.and_then(|s| self.abs(s)).is_some_and(|a| {
            a.state == LState::StepComplete
                && a.stop
                    .is_none_or(|stop| oracle::within_stop(a.time + h, stop))
        });
        if arg & 8 != 0 && steppable {
            self.exec(&Call::DoStep {
                inst,
                t: TimeArg::Expected,
                h: StepArg::Val(h),
                no_set_prior: false,
            })?;
        }
        Ok(())
    }

    /// [`Call::Advance`]: the next natural call for the oracle's state of the instance.
    fn advance(&mut self, inst: Inst, arg: u8) -> Result<(), Box<Failure>> {
        let inst = if inst == Inst::Null { Inst::A } else { inst };
        let Some(s) = self.live_slot(inst) else {
            let s = slot_index(inst).unwrap_or(0);
            return self.instantiate(s, &InstantiateArgs::NORMAL);
        };
        let full = arg & 8 != 0;
        let state = self.abs(s).map(|a| a.state);
        if matches!(
            state,
            None | Some(LState::Terminated | LState::Error | LState::Instantiated)
        ) {
            if state != Some(LState::Instantiated) {
                self.exec(&Call::Reset { inst })?;
                if !full {
                    return Ok(());
                }
            }
            if full && self.abs(s).is_some_and(|a| a.state == LState::Instantiated) {
                return self.exec(&Call::Init {
                    inst,
                    stop: arg & 1 != 0,
                });
            }
        }
        let Some(a) = self.abs(s) else {
            return Ok(());
        };
        let h = SMALL_STEPS[usize::from(arg >> 4) % SMALL_STEPS.len()];
        let next = match a.state {
            LState::Instantiated if arg & 2 != 0 && a.start == 0.0 && a.stop.is_none() => {
                Call::SetupExperiment {
                    inst,
                    tolerance_defined: false,
                    tolerance: 0.0,
                    start: 0.0,
                    stop_defined: arg & 1 != 0,
                    stop: 1.0,
                }
            }
            LState::Instantiated => Call::EnterInitializationMode { inst },
            LState::InitializationMode => Call::ExitInitializationMode { inst },
            LState::StepComplete
                if a.stop
                    .is_some_and(|stop| !oracle::within_stop(a.time + h, stop)) =>
            {
                Call::Terminate { inst }
            }
            LState::StepComplete => Call::DoStep {
                inst,
                t: TimeArg::Expected,
                h: StepArg::Val(h),
                no_set_prior: arg & 4 != 0,
            },
            LState::StepFailed => Call::Terminate { inst },
            LState::Terminated | LState::Error => Call::Reset { inst },
            LState::EventMode | LState::ContinuousTimeMode => {
                return self.me_advance(inst, arg & 0x7F);
            }
        };
        self.exec(&next)
    }

    fn set_debug_logging(&mut self, inst: Inst, on: bool, cats: &Cats) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::SetDebugLogging);
        let names: Vec<Option<CString>>;
        let (arg, legal_expect): (Result<Vec<Option<&CStr>>, usize>, Expect) = match cats {
            Cats::All => (Err(0), Expect::OK),
            Cats::NullArray { huge } => (Err(if *huge { usize::MAX } else { 1 }), Expect::ERROR),
            Cats::List(list) => {
                names = list
                    .iter()
                    .map(|c| match c {
                        Cat::Known(k) => Some(
                            CString::new(LOG_CATEGORIES[usize::from(*k) % LOG_CATEGORIES.len()].0)
                                .expect("no NUL"),
                        ),
                        Cat::Unknown => Some(c"logFoo".to_owned()),
                        Cat::Empty => Some(CString::default()),
                        Cat::NullEntry => None,
                        Cat::WrongCase => Some(c"LOGALL".to_owned()),
                        Cat::NonUtf8 => Some(CString::new(vec![0xFF, b'l']).expect("no NUL")),
                    })
                    .collect();
                let valid = list.iter().all(|c| matches!(c, Cat::Known(_)));
                (
                    Ok(names.iter().map(|n| n.as_deref()).collect()),
                    if valid { Expect::OK } else { Expect::ERROR },
                )
            }
        };
        let status = match &arg {
            Ok(v) => raw::set_debug_logging(&self.api, self.handle(s), on, Ok(v)),
            Err(n) => raw::set_debug_logging(&self.api, self.handle(s), on, Err(*n)),
        };
        let desc = format!("fmi2SetDebugLogging(slot {s:?}, {on}, {cats:?})");
        self.finish(s, pre, &desc, legal_expect, status)?;
        Ok(())
    }

    fn setup_experiment(
        &mut self,
        inst: Inst,
        tol: Option<f64>,
        tol_value: f64,
        start: f64,
        stop: Option<f64>,
        stop_value: f64,
    ) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::SetupExperiment);
        let mut legal_expect = Expect::OK;
        if !start.is_finite() || tol.is_some_and(|t| !t.is_finite()) {
            legal_expect = Expect::ERROR;
        } else if let Some(stop) = stop
            && (!stop.is_finite() || stop < start)
        {
            legal_expect = Expect::ERROR;
        } else if tol.is_some_and(|t| t <= 0.0) {
            // Not documented either way: follow the FMU.
            legal_expect = Expect::OK.or(Expect::ERROR);
        }
        let status = raw::setup_experiment(
            &self.api,
            self.handle(s),
            tol,
            tol_value,
            start,
            stop,
            stop_value,
        );
        let desc = format!(
            "fmi2SetupExperiment(slot {s:?}, tolerance {tol:?}, start {start:?}, stop {stop:?})"
        );
        self.finish(s, pre, &desc, legal_expect, status)?;
        if pre == Pre::Legal
            && status == OK
            && let Some(a) = s.and_then(|s| self.abs_mut(s))
        {
            a.start = start;
            a.time = start;
            a.last_ok = start;
            a.stop = stop;
        }
        Ok(())
    }

    /// Enter/ExitInitializationMode, Terminate, Reset.
    fn lifecycle(&mut self, inst: Inst, f: F) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, f);
        let (func, name) = match f {
            F::EnterInitializationMode => (
                raw::Call::EnterInitializationMode,
                "fmi2EnterInitializationMode",
            ),
            F::ExitInitializationMode => (
                raw::Call::ExitInitializationMode,
                "fmi2ExitInitializationMode",
            ),
            F::Terminate => (raw::Call::Terminate, "fmi2Terminate"),
            _ => (raw::Call::Reset, "fmi2Reset"),
        };
        let legal_expect = match (f, s.and_then(|s| self.abs(s))) {
            (F::ExitInitializationMode, Some(a)) => self.rules.exit_init(self.info, a),
            _ => Expect::OK,
        };
        let status = raw::call(&self.api, self.handle(s), func);
        self.finish(s, pre, &format!("{name}(slot {s:?})"), legal_expect, status)?;
        let Some(s) = s else { return Ok(()) };
        if pre != Pre::Legal || status != OK {
            return Ok(());
        }
        let info = self.info;
        if matches!(f, F::Reset | F::ExitInitializationMode) {
            self.slots[s].order = Order::default();
        }
        if f == F::Reset {
            self.slots[s].abs = Some(Abstract::new_for(info, self.slots[s].me));
            return Ok(());
        }
        if let Some(a) = self.abs_mut(s) {
            match f {
                F::EnterInitializationMode => a.state = LState::InitializationMode,
                F::ExitInitializationMode => {
                    // §3.2.3: Model Exchange continues in Event Mode at the start time.
                    a.state = if a.me {
                        LState::EventMode
                    } else {
                        LState::StepComplete
                    };
                    a.floor = a.start;
                    a.states = None;
                    a.next_event = None;
                    a.time = a.start;
                    a.last_ok = a.start;
                    a.terminated = false;
                    a.init_time = a.start;
                    a.calm = true;
                    a.memo = Memo::default();
                }
                _ => a.state = LState::Terminated,
            }
        }
        Ok(())
    }

    /// Resolves value references and `nvr`: (vrs array, nvr, arrays usable).
    fn resolve_vrs(&self, vrs: &[crate::input::Vr], nvr: Count) -> (Vec<u32>, usize, bool) {
        let n_vars = self.info.variables.len().max(1);
        let mut list: Vec<u32> = vrs
            .iter()
            .map(|v| match *v {
                crate::input::Vr::Var(b) => self
                    .info
                    .variables
                    .get(usize::from(b) % n_vars)
                    .map_or(0, |v| v.value_reference),
                crate::input::Vr::Raw(x) => x,
            })
            .collect();
        match nvr {
            Count::Len => {
                let n = list.len();
                (list, n, true)
            }
            Count::Zero => (list, 0, true),
            Count::Prefix(k) => {
                let n = usize::from(k) % (list.len() + 1);
                (list, n, true)
            }
            Count::HugeNull => (list, usize::MAX, false),
            Count::Large => {
                if list.is_empty() {
                    list.push(self.info.variables.first().map_or(0, |v| v.value_reference));
                }
                let cycled = list.iter().copied().cycle().take(LARGE_NVR).collect();
                (cycled, LARGE_NVR, true)
            }
        }
    }

    fn base(ty: Ty) -> BaseType {
        match ty {
            Ty::Real => BaseType::Real,
            Ty::Integer => BaseType::Integer,
            Ty::Boolean => BaseType::Boolean,
            Ty::String => BaseType::String,
        }
    }

    /// A Get call; returns the values (Real bits / Integer / Boolean as u64) on OK.
    fn get(
        &mut self,
        inst: Inst,
        ty: Ty,
        vrs: &[crate::input::Vr],
        nvr: Count,
        null_vr: bool,
        null_values: bool,
    ) -> Result<Option<Vec<u64>>, Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::Get);
        let (list, n, arrays) = self.resolve_vrs(vrs, nvr);
        let vr_arr = (arrays && !null_vr).then_some(&list[..]);
        let with_values = arrays && !null_values;
        let base = Self::base(ty);
        let indices: Vec<Option<usize>> = if vr_arr.is_some() {
            list[..n]
                .iter()
                .map(|&v| lookup(self.info, v, base))
                .collect()
        } else {
            Vec::new()
        };
        let legal_expect = if n == 0 {
            Expect::OK
        } else if vr_arr.is_none() || !with_values || indices.iter().any(Option::is_none) {
            Expect::ERROR
        } else {
            Expect::OK
        };
        let h = self.handle(s);
        let len = list.len();
        let (status, values): (u32, Vec<u64>) = match ty {
            Ty::Real => {
                let mut out = vec![f64::from_bits(0x7FF8_DEAD_BEEF_0001); len];
                let st = raw::call(
                    &self.api,
                    h,
                    raw::Call::GetReal {
                        vr: vr_arr,
                        nvr: n,
                        value: with_values.then_some(&mut out[..]),
                    },
                );
                (st, out.iter().map(|x| x.to_bits()).collect())
            }
            Ty::Integer | Ty::Boolean => {
                let mut out = vec![i32::MIN + 12345; len];
                let value = with_values.then_some(&mut out[..]);
                let c = if ty == Ty::Integer {
                    raw::Call::GetInteger {
                        vr: vr_arr,
                        nvr: n,
                        value,
                    }
                } else {
                    raw::Call::GetBoolean {
                        vr: vr_arr,
                        nvr: n,
                        value,
                    }
                };
                let st = raw::call(&self.api, h, c);
                (st, out.iter().map(|&x| x as u32 as u64).collect())
            }
            Ty::String => {
                let mut out: Vec<Option<String>> = vec![None; len];
                let st = raw::call(
                    &self.api,
                    h,
                    raw::Call::GetString {
                        vr: vr_arr,
                        nvr: n,
                        value: with_values.then_some(&mut out[..]),
                    },
                );
                (st, Vec::new())
            }
        };
        let shown: Vec<u32> = list.iter().take(8).copied().collect();
        let desc = format!(
            "fmi2Get{ty:?}(slot {s:?}, vr {}{shown:?}{}, nvr {n}, values {})",
            if vr_arr.is_some() { "" } else { "NULL " },
            if list.len() > 8 { "…" } else { "" },
            if with_values { "buffer" } else { "NULL" }
        );
        // A calculated value that overflowed is refused ("… is not finite …; no value is
        // returned", exports.rs), which depends on numerics: accepted unless the values are
        // calm, and then only with that message.
        let calculated = indices
            .iter()
            .flatten()
            .any(|&i| !oracle::tracked(&self.info.variables[i]));
        let calm = s
            .and_then(|s| self.abs(s))
            .is_some_and(|a| self.rules.values_calm(self.info, a));
        let expect = if legal_expect == Expect::OK && calculated && !calm {
            Expect::OK.or(Expect::ERROR)
        } else {
            legal_expect
        };
        let logs = self.finish(s, pre, &desc, expect, status)?;
        if pre == Pre::Legal
            && legal_expect == Expect::OK
            && status == ERROR
            && !logs.iter().any(|r| r.message.contains("not finite"))
        {
            return Err(self.fail(
                &desc,
                "OK (or Error for a non-finite calculated value)",
                "Error",
                "a Get may only be refused because a calculated value is not finite".into(),
            ));
        }
        if pre != Pre::Legal || status != OK || n == 0 {
            return Ok(None);
        }
        // Outputs written, finite, and tracked values as set.
        let Some(a) = s.and_then(|s| self.abs(s)) else {
            return Ok(None);
        };
        for (k, (&idx, &bits)) in indices.iter().zip(&values).enumerate() {
            let Some(i) = idx else { continue };
            let v = &self.info.variables[i];
            let got = match ty {
                Ty::Real => Value::Real(f64::from_bits(bits)),
                Ty::Integer => Value::Int(bits as u32 as i32),
                Ty::Boolean => Value::Bool(bits != 0),
                Ty::String => continue,
            };
            let bad = match (ty, got) {
                (Ty::Real, Value::Real(x)) if !x.is_finite() => Some("not finite (or unwritten)"),
                (Ty::Integer, Value::Int(x))
                    if a.values[i].is_none() && !oracle::int_valid(self.info, v, x) =>
                {
                    Some("outside its declared range (or unwritten)")
                }
                (Ty::Boolean, _) if !matches!(bits, 0 | 1) => Some("not fmi2True/fmi2False"),
                _ if !a.value_matches(i, got) => {
                    Some("not the value last set (or the start value)")
                }
                _ => None,
            };
            if let Some(why) = bad {
                return Err(self.fail(
                    &desc,
                    &format!("{:?}", a.values[i]),
                    &format!("{got:?}"),
                    format!(
                        "value {k} ('{}', vr {}) is {why}",
                        v.name, v.value_reference
                    ),
                ));
            }
        }
        if let Some(s) = s {
            let read: Vec<usize> = indices.iter().flatten().copied().collect();
            if let Some(a) = self.slots[s].abs.as_mut() {
                self.rules.was_read(self.info, a, &read);
            }
            self.note_order(s, &read, Causality::Output, b'G');
        }
        Ok(Some(values))
    }

    /// The concrete value a [`SetVal`] means for variable `i` (if known).
    fn set_value(&self, i: Option<usize>, ty: Ty, v: SetVal) -> Value {
        let var = i.map(|i| &self.info.variables[i]);
        match ty {
            Ty::Real => {
                let (start, min, max) = match var.map(|v| v.ty) {
                    Some(VarType::Real {
                        start, min, max, ..
                    }) => (start, min, max),
                    _ => (None, None, None),
                };
                Value::Real(match v {
                    SetVal::Start => start.unwrap_or(0.0),
                    SetVal::Min => min.unwrap_or(-1e300),
                    SetVal::Max => max.unwrap_or(1e300),
                    SetVal::BelowMin => min.map_or(f64::NEG_INFINITY, oracle::next_down),
                    SetVal::AboveMax => max.map_or(f64::INFINITY, oracle::next_up),
                    SetVal::Real(x) => x,
                    SetVal::Int(x) => f64::from(x),
                    SetVal::Str(_) => 0.0,
                })
            }
            Ty::Integer | Ty::Boolean => {
                let (start, min, max) = match var.map(|v| v.ty) {
                    Some(VarType::Integer { start, min, max }) => (start, min, max),
                    Some(VarType::Enumeration {
                        declared_type,
                        start,
                    }) => {
                        let items = self
                            .info
                            .enum_types
                            .iter()
                            .find(|t| t.name == declared_type)
                            .map(|t| t.items);
                        let lo = items.and_then(|it| it.iter().map(|i| i.value).min());
                        let hi = items.and_then(|it| it.iter().map(|i| i.value).max());
                        (start, lo, hi)
                    }
                    Some(VarType::Boolean { start }) => (start.map(i32::from), Some(0), Some(1)),
                    _ => (None, None, None),
                };
                Value::Int(match v {
                    SetVal::Start => start.unwrap_or(0),
                    SetVal::Min => min.unwrap_or(i32::MIN),
                    SetVal::Max => max.unwrap_or(i32::MAX),
                    SetVal::BelowMin => min.map_or(i32::MIN, |m| m.wrapping_sub(1)),
                    SetVal::AboveMax => max.map_or(i32::MAX, |m| m.wrapping_add(1)),
                    SetVal::Int(x) => x,
                    SetVal::Real(x) => x as i32,
                    SetVal::Str(b) => i32::from(b),
                })
            }
            Ty::String => Value::Int(match v {
                SetVal::Str(b) => i32::from(b % 3),
                _ => 0,
            }),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn set(
        &mut self,
        inst: Inst,
        ty: Ty,
        vrs: &[crate::input::Vr],
        values: &[SetVal],
        nvr: Count,
        null_vr: bool,
        null_values: bool,
    ) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(
            s,
            if ty == Ty::Real {
                F::Set
            } else {
                F::SetNonReal
            },
        );
        let (list, n, arrays) = self.resolve_vrs(vrs, nvr);
        let vr_arr = (arrays && !null_vr).then_some(&list[..]);
        let with_values = arrays && !null_values;
        let base = Self::base(ty);
        let indices: Vec<Option<usize>> =
            list.iter().map(|&v| lookup(self.info, v, base)).collect();
        let vals: Vec<Value> = (0..list.len())
            .map(|k| {
                let v = if values.is_empty() {
                    SetVal::Start
                } else {
                    values[k % values.len()]
                };
                self.set_value(indices[k], ty, v)
            })
            .collect();
        let state = s.and_then(|s| self.abs(s)).map(|a| a.state);
        let legal_expect = if n == 0 {
            Expect::OK
        } else if vr_arr.is_none() || !with_values {
            Expect::ERROR
        } else {
            let all_ok = (0..n).all(|k| {
                let Some(i) = indices[k] else { return false };
                let v = &self.info.variables[i];
                if !state.is_some_and(|st| settable(v, st)) {
                    return false;
                }
                match (ty, vals[k]) {
                    (Ty::Real, Value::Real(x)) => oracle::real_valid(v, x),
                    (Ty::Integer, Value::Int(x)) => oracle::int_valid(self.info, v, x),
                    (Ty::Boolean, _) => true,
                    _ => false,
                }
            });
            if all_ok { Expect::OK } else { Expect::ERROR }
        };
        let h = self.handle(s);
        let vals_arr = with_values;
        let status = match ty {
            Ty::Real => {
                let xs: Vec<f64> = vals
                    .iter()
                    .map(|v| match v {
                        Value::Real(x) => *x,
                        _ => 0.0,
                    })
                    .collect();
                raw::call(
                    &self.api,
                    h,
                    raw::Call::SetReal {
                        vr: vr_arr,
                        nvr: n,
                        value: vals_arr.then_some(&xs[..]),
                    },
                )
            }
            Ty::Integer | Ty::Boolean => {
                let xs: Vec<i32> = vals
                    .iter()
                    .map(|v| match v {
                        Value::Int(x) => *x,
                        _ => 0,
                    })
                    .collect();
                let value = vals_arr.then_some(&xs[..]);
                let c = if ty == Ty::Integer {
                    raw::Call::SetInteger {
                        vr: vr_arr,
                        nvr: n,
                        value,
                    }
                } else {
                    raw::Call::SetBoolean {
                        vr: vr_arr,
                        nvr: n,
                        value,
                    }
                };
                raw::call(&self.api, h, c)
            }
            Ty::String => {
                let strings = [c"x".to_owned(), CString::default()];
                let ptrs: Vec<Option<&std::ffi::CStr>> = vals
                    .iter()
                    .map(|v| match v {
                        Value::Int(0) => Some(strings[0].as_c_str()),
                        Value::Int(1) => Some(strings[1].as_c_str()),
                        _ => None,
                    })
                    .collect();
                raw::call(
                    &self.api,
                    h,
                    raw::Call::SetString {
                        vr: vr_arr,
                        nvr: n,
                        value: vals_arr.then_some(&ptrs[..]),
                    },
                )
            }
        };
        let shown: Vec<(u32, Value)> = list
            .iter()
            .copied()
            .zip(vals.iter().copied())
            .take(6)
            .collect();
        let desc = format!(
            "fmi2Set{ty:?}(slot {s:?}, {}{shown:?}{}, nvr {n}, values {})",
            if vr_arr.is_some() { "" } else { "vr NULL " },
            if list.len() > 6 { "…" } else { "" },
            if with_values { "array" } else { "NULL" }
        );
        self.finish(s, pre, &desc, legal_expect, status)?;
        if pre == Pre::Legal
            && status == OK
            && let Some(s) = s
            && let Some(a) = self.slots[s].abs.as_mut()
        {
            for k in 0..n.min(list.len()) {
                if let Some(i) = indices[k]
                    && a.values[i].is_some()
                {
                    a.values[i] = Some(match vals[k] {
                        Value::Int(x) if ty == Ty::Boolean => Value::Bool(x != 0),
                        v => v,
                    });
                }
            }
            let set: Vec<usize> = indices[..n.min(list.len())]
                .iter()
                .flatten()
                .copied()
                .collect();
            self.rules.was_set(self.info, a, &set);
            self.note_order(s, &set, Causality::Input, b'S');
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------
    // FMU state
    // -----------------------------------------------------------------------------------

    fn snapshot(&self, s: usize) -> Option<Abstract> {
        self.slots[s].abs.clone()
    }

    fn get_fmu_state(&mut self, inst: Inst, slot: SlotArg) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::GetFmuState);
        let mut value = match slot {
            SlotArg::NullPtr => None,
            SlotArg::Holding(r) => Some(self.state_value(r) as fmi2_export::ffi::fmi2FMUstate),
        };
        let before = value;
        let owned = match (s, before) {
            (Some(s), Some(v)) => Some(self.owned(s, v as usize)),
            _ => None,
        };
        let legal_expect = match owned {
            Some(Owned::Null | Owned::Own(_)) => Expect::OK,
            _ => Expect::ERROR,
        };
        let status = raw::call(
            &self.api,
            self.handle(s),
            raw::Call::GetFmuState {
                slot: value.as_mut(),
            },
        );
        let desc = format!("fmi2GetFMUstate(slot {s:?}, {slot:?} = {before:?})");
        self.finish(s, pre, &desc, legal_expect, status)?;
        let (Some(s), Pre::Legal, OK) = (s, pre, status) else {
            if value != before {
                return Err(self.fail(
                    &desc,
                    "*FMUstate unchanged",
                    &format!("{value:?}"),
                    "a failed call wrote its output".into(),
                ));
            }
            return Ok(());
        };
        let snap = self.snapshot(s);
        match owned {
            Some(Owned::Null) => {
                let p = value.unwrap_or(std::ptr::null_mut()) as usize;
                if p == 0 || self.live.iter().any(|l| l.addr == p) {
                    return Err(self.fail(
                        &desc,
                        "a new FMU state",
                        &format!("{p:#x}"),
                        "GetFMUstate with *FMUstate = NULL must allocate a new state".into(),
                    ));
                }
                self.freed.retain(|&f| f != p);
                self.live.push(LiveState {
                    addr: p,
                    owner: s,
                    snapshot: snap,
                });
            }
            Some(Owned::Own(k)) => {
                if value != before {
                    return Err(self.fail(
                        &desc,
                        "*FMUstate unchanged (overwritten in place)",
                        &format!("{value:?}"),
                        "GetFMUstate with an existing state must overwrite it".into(),
                    ));
                }
                self.live[k].snapshot = snap;
            }
            _ => {}
        }
        Ok(())
    }

    fn set_fmu_state(&mut self, inst: Inst, state: StateRef) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::SetFmuState);
        let value = self.state_value(state);
        let owned = s.map(|s| self.owned(s, value));
        let legal_expect = match owned {
            Some(Owned::Own(_)) => Expect::OK,
            _ => Expect::ERROR,
        };
        let status = raw::set_fmu_state(
            &self.api,
            self.handle(s),
            value as fmi2_export::ffi::fmi2FMUstate,
        );
        let desc = format!("fmi2SetFMUstate(slot {s:?}, {state:?} = {value:#x})");
        self.finish(s, pre, &desc, legal_expect, status)?;
        if let (Some(s), Pre::Legal, OK, Some(Owned::Own(k))) = (s, pre, status, owned) {
            self.slots[s].abs = self.live[k].snapshot.clone();
        }
        Ok(())
    }

    fn free_fmu_state(&mut self, inst: Inst, slot: SlotArg) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::FreeFmuState);
        let mut value = match slot {
            SlotArg::NullPtr => None,
            SlotArg::Holding(r) => Some(self.state_value(r) as fmi2_export::ffi::fmi2FMUstate),
        };
        let before = value;
        let owned = match (s, before) {
            (Some(s), Some(v)) => Some(self.owned(s, v as usize)),
            _ => None,
        };
        let legal_expect = match owned {
            Some(Owned::Null | Owned::Own(_)) => Expect::OK,
            _ => Expect::ERROR,
        };
        let status = raw::call(
            &self.api,
            self.handle(s),
            raw::Call::FreeFmuState {
                slot: value.as_mut(),
            },
        );
        let desc = format!("fmi2FreeFMUstate(slot {s:?}, {slot:?} = {before:?})");
        self.finish(s, pre, &desc, legal_expect, status)?;
        if let (Pre::Legal, OK, Some(Owned::Own(k))) = (pre, status, owned) {
            if value.is_some_and(|v| !v.is_null()) {
                return Err(self.fail(
                    &desc,
                    "*FMUstate = NULL",
                    &format!("{value:?}"),
                    "FreeFMUstate must set *FMUstate to NULL".into(),
                ));
            }
            let gone = self.live.remove(k);
            self.freed.insert(0, gone.addr);
            self.freed.truncate(64);
        } else if value != before {
            return Err(self.fail(
                &desc,
                "*FMUstate unchanged",
                &format!("{value:?}"),
                "a no-op or failed FreeFMUstate changed *FMUstate".into(),
            ));
        }
        Ok(())
    }

    /// `fmi2SerializedFMUstateSize`; the size on OK.
    fn serialized_size(
        &mut self,
        inst: Inst,
        state: StateRef,
        null_size: bool,
    ) -> Result<Option<usize>, Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::SerializedFmuStateSize);
        let value = self.state_value(state);
        let owned = s.map(|s| self.owned(s, value));
        let legal_expect = match owned {
            Some(Owned::Own(_)) if !null_size => Expect::OK,
            _ => Expect::ERROR,
        };
        let mut size = usize::MAX;
        let status = raw::serialized_size(
            &self.api,
            self.handle(s),
            value as fmi2_export::ffi::fmi2FMUstate,
            (!null_size).then_some(&mut size),
        );
        let desc = format!(
            "fmi2SerializedFMUstateSize(slot {s:?}, {state:?} = {value:#x}, size {})",
            if null_size { "NULL" } else { "ptr" }
        );
        self.finish(s, pre, &desc, legal_expect, status)?;
        if status == OK {
            if size == 0 || size == usize::MAX {
                return Err(self.fail(
                    &desc,
                    "a size",
                    &format!("{size}"),
                    "OK without a plausible size written".into(),
                ));
            }
            return Ok(Some(size));
        }
        Ok(None)
    }

    fn serialize(
        &mut self,
        inst: Inst,
        state: StateRef,
        size_arg: SizeArg,
        null_bytes: bool,
    ) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let value = self.state_value(state);
        let owned = s.map(|s| self.owned(s, value));
        // The exact size, from a (checked) fmi2SerializedFMUstateSize when it should work.
        let exact = if matches!(owned, Some(Owned::Own(_))) {
            self.serialized_size(inst, state, false)?
        } else {
            None
        };
        let pre = self.pre(s, F::SerializeFmuState);
        let base = exact.unwrap_or(100);
        let size = match size_arg {
            SizeArg::Exact => base,
            SizeArg::Delta(d) => (base as i64 + i64::from(d)).max(0) as usize,
            SizeArg::HugeNull => usize::MAX,
        };
        let mut buf = (!null_bytes && size_arg != SizeArg::HugeNull).then(|| vec![0xA5u8; size]);
        let legal_expect = match (owned, exact) {
            (Some(Owned::Own(_)), Some(n)) if size == n && buf.is_some() => Expect::OK,
            _ => Expect::ERROR,
        };
        let status = raw::serialize(
            &self.api,
            self.handle(s),
            value as fmi2_export::ffi::fmi2FMUstate,
            buf.as_deref_mut(),
            size,
        );
        let desc = format!(
            "fmi2SerializeFMUstate(slot {s:?}, {state:?} = {value:#x}, size {size}, bytes {})",
            if buf.is_some() { "buffer" } else { "NULL" }
        );
        self.finish(s, pre, &desc, legal_expect, status)?;
        if let (Pre::Legal, OK, Some(Owned::Own(k)), Some(bytes)) = (pre, status, owned, buf) {
            let snap = self.live[k].snapshot.clone();
            if self.buffers.len() >= MAX_BUFFERS {
                self.buffers.remove(1);
            }
            let me = self.slots[self.live[k].owner].me;
            self.buffers.push((bytes, snap, me));
        }
        Ok(())
    }

    fn deserialize(
        &mut self,
        inst: Inst,
        bytes: &BytesArg,
        slot: SlotArg,
    ) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::DeSerializeFmuState);
        let pick = |k: u8| -> (Vec<u8>, Option<Abstract>) {
            let (b, snap, _) = &self.buffers[usize::from(k) % self.buffers.len()];
            (b.clone(), snap.clone())
        };
        // A state of the other interface is refused (`fmi2-export`: the interface is part of
        // the serialized state, and an instance's interface never changes).
        let me = s.is_some_and(|s| self.slots[s].me);
        let foreign_interface = |k: u8| self.buffers[usize::from(k) % self.buffers.len()].2 != me;
        // (bytes, validity): Some(true) valid with that snapshot, Some(false) invalid,
        // None unknown.
        let (data, valid, snap): (Option<Vec<u8>>, Option<bool>, Option<Abstract>) = match bytes {
            BytesArg::Null => (None, Some(false), None),
            BytesArg::Valid(k) if foreign_interface(*k) => {
                let (b, _) = pick(*k);
                (Some(b), Some(false), None)
            }
            BytesArg::Valid(k) => {
                let (b, snap) = pick(*k);
                (Some(b), Some(true), snap)
            }
            BytesArg::Truncated(k, len) => {
                let (mut b, _) = pick(*k);
                let n = usize::from(*len) % b.len().max(1);
                b.truncate(n);
                (Some(b), Some(false), None)
            }
            BytesArg::Flipped(k, pos, mask) => {
                let (mut b, _) = pick(*k);
                if !b.is_empty() {
                    let p = usize::from(*pos) % b.len();
                    b[p] ^= (*mask).max(1);
                }
                (Some(b), Some(false), None)
            }
            BytesArg::Extended(k) => {
                let (mut b, _) = pick(*k);
                b.push(0);
                (Some(b), Some(false), None)
            }
            BytesArg::OtherFmu(k) => {
                let (mut b, _) = pick(*k);
                // Header: magic (8), version (4), GUID fingerprint (8), … (design §9).
                if b.len() >= 20 {
                    let fp = oracle::fnv1a(oracle::other_guid(self.info).as_bytes());
                    b[12..20].copy_from_slice(&fp.to_le_bytes());
                }
                (Some(b), Some(false), None)
            }
            BytesArg::Random(v) => (Some(v.clone()), None, None),
        };
        let mut value = match slot {
            SlotArg::NullPtr => None,
            SlotArg::Holding(r) => Some(self.state_value(r) as fmi2_export::ffi::fmi2FMUstate),
        };
        let before = value;
        let owned = match (s, before) {
            (Some(s), Some(v)) => Some(self.owned(s, v as usize)),
            _ => None,
        };
        let slot_ok = matches!(owned, Some(Owned::Null | Owned::Own(_)));
        let legal_expect = match (slot_ok, valid) {
            (true, Some(true)) => Expect::OK,
            (true, None) => Expect::OK.or(Expect::ERROR),
            _ => Expect::ERROR,
        };
        let size = data.as_ref().map_or(0, Vec::len);
        let status = raw::deserialize(
            &self.api,
            self.handle(s),
            data.as_deref(),
            size,
            value.as_mut(),
        );
        let desc = format!(
            "fmi2DeSerializeFMUstate(slot {s:?}, {} ({size} bytes), {slot:?} = {before:?})",
            match bytes {
                BytesArg::Random(_) => "Random".to_string(),
                other => format!("{other:?}"),
            }
        );
        self.finish(s, pre, &desc, legal_expect, status)?;
        let (Some(s), Pre::Legal, OK) = (s, pre, status) else {
            if value != before {
                return Err(self.fail(
                    &desc,
                    "*FMUstate unchanged",
                    &format!("{value:?}"),
                    "a failed call wrote its output".into(),
                ));
            }
            return Ok(());
        };
        match owned {
            Some(Owned::Null) => {
                let p = value.unwrap_or(std::ptr::null_mut()) as usize;
                if p == 0 || self.live.iter().any(|l| l.addr == p) {
                    return Err(self.fail(
                        &desc,
                        "a new FMU state",
                        &format!("{p:#x}"),
                        "DeSerializeFMUstate with *FMUstate = NULL must allocate".into(),
                    ));
                }
                self.freed.retain(|&f| f != p);
                self.live.push(LiveState {
                    addr: p,
                    owner: s,
                    snapshot: snap,
                });
            }
            Some(Owned::Own(k)) => {
                if value != before {
                    return Err(self.fail(
                        &desc,
                        "*FMUstate unchanged",
                        &format!("{value:?}"),
                        "overwriting an existing state must keep the pointer".into(),
                    ));
                }
                self.live[k].snapshot = snap;
            }
            _ => {}
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------
    // Co-Simulation
    // -----------------------------------------------------------------------------------

    fn unsupported(&mut self, inst: Inst, which: u8) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let (f, name) = match which {
            0 => (F::GetDirectionalDerivative, "fmi2GetDirectionalDerivative"),
            1 => (F::SetRealInputDerivatives, "fmi2SetRealInputDerivatives"),
            2 => (F::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives"),
            _ => (F::CancelStep, "fmi2CancelStep"),
        };
        let pre = self.pre(s, f);
        let status = if which == 3 {
            raw::call(&self.api, self.handle(s), raw::Call::CancelStep)
        } else {
            raw::derivatives(&self.api, which, self.handle(s))
        };
        // Not supported (capability flags false) / never legal: always Error.
        self.finish(
            s,
            pre,
            &format!("{name}(slot {s:?})"),
            Expect::ERROR,
            status,
        )?;
        Ok(())
    }

    fn do_step(
        &mut self,
        inst: Inst,
        t: TimeArg,
        h: StepArg,
        nsp: bool,
    ) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::DoStep);
        let a = s.and_then(|s| self.abs(s)).cloned();
        let expected = a.as_ref().map_or(0.0, |a| a.time);
        let stop = a.as_ref().and_then(|a| a.stop);
        let t = match t {
            TimeArg::Expected => expected,
            TimeArg::Rel(r) => expected + r * expected.abs().max(1.0),
            TimeArg::Abs(x) => x,
        };
        let h = match h {
            StepArg::Small(k) => SMALL_STEPS[usize::from(k) % SMALL_STEPS.len()],
            StepArg::Val(x) => x,
            StepArg::ToStop => stop.map_or(1e-3, |stop| stop - t),
            StepArg::PastStop(r) => stop.map_or(1e-3, |stop| {
                stop - t + r.abs().max(1e-6) * stop.abs().max(1.0)
            }),
        };
        let desc = format!("fmi2DoStep(slot {s:?}, t {t:?}, h {h:?}, {nsp})");
        let mut calm = false;
        // The Warning messages the rules say the step logs; `None`: any number (unknown
        // content).
        let mut warnings = Some(Warnings::NONE);
        let legal_expect = match &a {
            Some(a) if pre == Pre::Legal => {
                if !(oracle::time_matches(t, a.time) && h.is_finite() && h > 0.0)
                    || stop.is_some_and(|stop| !oracle::within_stop(t + h, stop))
                {
                    Expect::ERROR
                } else {
                    match self.rules.step(self.info, a, h) {
                        Some((e, c)) => {
                            calm = c;
                            let w = self.rules.step_warnings(self.info, a, h);
                            warnings = Some(w);
                            e.with_warnings(w)
                        }
                        None => {
                            self.trace
                                .push(format!("{} {desc} skipped (too expensive)", self.index));
                            return Ok(());
                        }
                    }
                }
            }
            _ => Expect::ERROR,
        };
        if pre == Pre::Unknown && !self.safe_unknown_step(h) {
            self.trace
                .push(format!("{} {desc} skipped (unknown state)", self.index));
            return Ok(());
        }
        if pre == Pre::Unknown {
            warnings = None;
        }
        let status = raw::do_step(&self.api, self.handle(s), t, h, nsp);
        let logs = self.finish(s, pre, &desc, legal_expect, status)?;
        if status == DISCARD && logs.is_empty() {
            return Err(self.fail(
                &desc,
                "a log message",
                "none",
                "a discarded step must be reported".into(),
            ));
        }
        let logged = warnings_in(&logs);
        if status == OK && logged > 0 {
            return Err(self.fail(
                &desc,
                "Warning (the step logged a warning)",
                "OK",
                format!(
                    "the step logged {logged} message(s) of status fmi2Warning but returned \
                     fmi2OK: a model's warning reaches the master with the step's status"
                ),
            ));
        }
        if let Some(w) = warnings {
            let fits = if matches!(status, OK | WARNING) {
                w.accepts(logged)
            } else {
                logged <= w.required + w.optional
            };
            if !fits {
                return Err(self.fail(
                    &desc,
                    &format!(
                        "{} to {} message(s) of status fmi2Warning",
                        w.required,
                        w.required + w.optional
                    ),
                    &format!("{logged}"),
                    "the step's warnings differ from the FMU's documented rules".into(),
                ));
            }
        }
        self.note_step(s, status);
        let (Some(s), Pre::Legal) = (s, pre) else {
            return Ok(());
        };
        if matches!(status, OK | WARNING)
            && let Some(a) = self.slots[s].abs.as_mut()
        {
            self.rules.stepped(self.info, a, logged);
        }
        if let Some(a) = self.abs_mut(s) {
            match status {
                OK | WARNING => {
                    a.time = t + h;
                    a.last_ok = a.time;
                    a.calm = a.calm && calm;
                }
                DISCARD => {
                    a.state = LState::StepFailed;
                    a.terminated = true;
                    a.time = t;
                    a.last_ok = t;
                    a.calm = false;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Whether a DoStep on an instance of unknown content is safe to run (bounded time).
    fn safe_unknown_step(&self, h: f64) -> bool {
        self.rules.safe_unknown_step(h)
    }

    fn get_status(
        &mut self,
        inst: Inst,
        which: StatusFn,
        kind: u32,
        null_value: bool,
    ) -> Result<(), Box<Failure>> {
        let s = self.live_slot(inst);
        let pre = self.pre(s, F::GetStatus);
        let a = s.and_then(|s| self.abs(s)).cloned();
        let legal_expect = if null_value {
            Expect::ERROR
        } else {
            match (which, kind) {
                (StatusFn::Real, 2) | (StatusFn::Boolean, 3) => Expect::OK,
                _ => Expect::DISCARD,
            }
        };
        let h = self.handle(s);
        let mut r = f64::from_bits(0x7FF8_DEAD_BEEF_0002);
        let mut i = i32::MIN + 777;
        let mut st = 77u32;
        let mut p: Option<String> = None;
        let (status, name) = match which {
            StatusFn::Status => (
                raw::call(
                    &self.api,
                    h,
                    raw::Call::GetStatus {
                        kind,
                        value: (!null_value).then_some(&mut st),
                    },
                ),
                "fmi2GetStatus",
            ),
            StatusFn::Real => (
                raw::call(
                    &self.api,
                    h,
                    raw::Call::GetRealStatus {
                        kind,
                        value: (!null_value).then_some(&mut r),
                    },
                ),
                "fmi2GetRealStatus",
            ),
            StatusFn::Integer => (
                raw::call(
                    &self.api,
                    h,
                    raw::Call::GetIntegerStatus {
                        kind,
                        value: (!null_value).then_some(&mut i),
                    },
                ),
                "fmi2GetIntegerStatus",
            ),
            StatusFn::Boolean => (
                raw::call(
                    &self.api,
                    h,
                    raw::Call::GetBooleanStatus {
                        kind,
                        value: (!null_value).then_some(&mut i),
                    },
                ),
                "fmi2GetBooleanStatus",
            ),
            StatusFn::String => (
                raw::call(
                    &self.api,
                    h,
                    raw::Call::GetStringStatus {
                        kind,
                        value: (!null_value).then_some(&mut p),
                    },
                ),
                "fmi2GetStringStatus",
            ),
        };
        let desc = format!(
            "{name}(slot {s:?}, kind {kind}, value {})",
            if null_value { "NULL" } else { "ptr" }
        );
        self.finish(s, pre, &desc, legal_expect, status)?;
        if let (Pre::Legal, OK, Some(a)) = (pre, status, a) {
            let (ok, want, got) = match which {
                StatusFn::Real => (
                    r.to_bits() == a.last_ok.to_bits(),
                    format!("{:?}", a.last_ok),
                    format!("{r:?}"),
                ),
                _ => (
                    i == i32::from(a.terminated),
                    format!("{}", i32::from(a.terminated)),
                    format!("{i}"),
                ),
            };
            if !ok {
                return Err(self.fail(
                    &desc,
                    &want,
                    &got,
                    "wrong fmi2LastSuccessfulTime / fmi2Terminated".into(),
                ));
            }
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------
    // Model Exchange
    // -----------------------------------------------------------------------------------

    /// One Model Exchange call (`given`: the values of a SetContinuousStates, instead of
    /// its [`StatesArg`]), checked like every other. Returns what an OK call wrote: the
    /// vector of a Get, or NewDiscreteStates' `fmi2EventInfo` as `[newDiscreteStatesNeeded,
    /// terminateSimulation, nominalsOfContinuousStatesChanged,
    /// valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime]`.
    fn me(
        &mut self,
        inst: Inst,
        call: &MeCall,
        given: Option<&[f64]>,
    ) -> Result<Option<Vec<f64>>, Box<Failure>> {
        if self.opts.model_exchange.is_none() {
            // The FMU does not export the ME functions: nothing to call.
            self.trace.push(format!(
                "{} {call:?} skipped (no Model Exchange)",
                self.index
            ));
            return Ok(None);
        }
        let s = self.live_slot(inst);
        let f = match call {
            MeCall::SetTime(_) => F::SetTime,
            MeCall::SetContinuousStates { .. } => F::SetContinuousStates,
            MeCall::GetDerivatives { .. } => F::GetDerivatives,
            MeCall::GetEventIndicators { .. } => F::GetEventIndicators,
            MeCall::GetContinuousStates { .. } => F::GetContinuousStates,
            MeCall::GetNominals { .. } => F::GetNominals,
            MeCall::CompletedIntegratorStep { .. } => F::CompletedIntegratorStep,
            MeCall::EnterEventMode => F::EnterEventMode,
            MeCall::NewDiscreteStates { .. } => F::NewDiscreteStates,
            MeCall::EnterContinuousTimeMode => F::EnterContinuousTimeMode,
        };
        let pre = self.pre(s, f);
        let a = s.and_then(|s| self.abs(s)).cloned();
        let info = self.info;
        let n_states = info.number_of_states();
        // (count, array passed) of a vector argument of `n` expected elements.
        let length = |nx: NxArg, n: usize| -> (usize, bool) {
            match nx {
                NxArg::Exact => (n, true),
                NxArg::Plus(k) => (n + 1 + usize::from(k % 3), true),
                NxArg::Minus => (if n > 0 { n - 1 } else { n + 1 }, true),
                NxArg::Zero => (0, true),
                NxArg::HugeNull => (usize::MAX, false),
            }
        };
        // A vector call's expectation: the count must be `n`, a NULL array only with 0.
        let vector = |count: usize, array: bool, n: usize| {
            if count != n || (!array && count > 0) {
                Expect::ERROR
            } else {
                Expect::OK
            }
        };
        let h = self.handle(s);
        let mut out: Vec<f64> = Vec::new();
        // The Warning messages the rules say a NewDiscreteStates logs.
        let mut nds_warnings: Option<Warnings> = None;
        let (status, desc, legal_expect) = match *call {
            MeCall::SetTime(arg) => {
                let now = a.as_ref().map_or(0.0, |a| a.time);
                let t = match arg {
                    TimeArg::Expected => now,
                    TimeArg::Rel(r) => now + r * now.abs().max(1.0),
                    TimeArg::Abs(x) => x,
                };
                let floor = a.as_ref().map_or(0.0, |a| a.floor);
                let e = if oracle::time_not_back(t, floor) {
                    Expect::OK
                } else {
                    Expect::ERROR
                };
                let st = raw::call(&self.api, h, raw::Call::SetTime { t });
                out.push(t);
                (st, format!("fmi2SetTime(slot {s:?}, {t:?})"), e)
            }
            MeCall::SetContinuousStates { nx, values, null } => {
                let (count, array) = length(nx, n_states);
                let array = array && !null;
                let current: Vec<f64> = match given {
                    Some(x) => x.to_vec(),
                    None => a
                        .as_ref()
                        .and_then(|a| a.states.clone())
                        .unwrap_or_else(|| vec![0.0; n_states]),
                };
                let k = if array { count } else { 0 };
                let mut x: Vec<f64> = (0..k)
                    .map(|i| match (given, values) {
                        (None, StatesArg::Fill(v)) => v,
                        _ => current.get(i).copied().unwrap_or(0.0),
                    })
                    .collect();
                if let (None, StatesArg::Poison(i, v)) = (given, values)
                    && !x.is_empty()
                {
                    let n = x.len();
                    x[usize::from(i) % n] = v;
                }
                let e = match vector(count, array, n_states) {
                    Expect::OK if x.iter().any(|v| !v.is_finite()) => Expect::ERROR,
                    e => e,
                };
                let st = raw::call(
                    &self.api,
                    h,
                    raw::Call::SetContinuousStates {
                        x: array.then_some(&x[..]),
                        nx: count,
                    },
                );
                let shown: Vec<f64> = x.iter().take(6).copied().collect();
                let desc = format!(
                    "fmi2SetContinuousStates(slot {s:?}, {}, nx {count})",
                    if array {
                        format!("{shown:?}")
                    } else {
                        "NULL".into()
                    }
                );
                out = x;
                (st, desc, e)
            }
            MeCall::GetDerivatives { nx, null }
            | MeCall::GetContinuousStates { nx, null }
            | MeCall::GetNominals { nx, null }
            | MeCall::GetEventIndicators { ni: nx, null } => {
                let n = if f == F::GetEventIndicators {
                    0
                } else {
                    n_states
                };
                let (count, array) = length(nx, n);
                let array = array && !null;
                let mut buf = vec![f64::NAN; if array { count } else { 0 }];
                let e = match vector(count, array, n) {
                    Expect::OK if f == F::GetDerivatives => match &a {
                        Some(a) => self.rules.derivatives(info, a),
                        None => Expect::OK.or(Expect::ERROR),
                    },
                    e => e,
                };
                let dx = array.then_some(&mut buf[..]);
                let c = match f {
                    F::GetDerivatives => raw::Call::GetDerivatives { dx, nx: count },
                    F::GetContinuousStates => raw::Call::GetContinuousStates { x: dx, nx: count },
                    F::GetNominals => raw::Call::GetNominalsOfContinuousStates { x: dx, nx: count },
                    _ => raw::Call::GetEventIndicators { z: dx, ni: count },
                };
                let name = c.function();
                let st = raw::call(&self.api, h, c);
                out = buf;
                let desc = format!(
                    "{name}(slot {s:?}, {}, n {count})",
                    if array { "buffer" } else { "NULL" }
                );
                (st, desc, e)
            }
            MeCall::CompletedIntegratorStep {
                no_set_prior,
                null_enter,
                null_terminate,
            } => {
                let (mut enter, mut terminate) = (-1i32, -1i32);
                let st = raw::call(
                    &self.api,
                    h,
                    raw::Call::CompletedIntegratorStep {
                        no_set_prior,
                        enter_event_mode: (!null_enter).then_some(&mut enter),
                        terminate: (!null_terminate).then_some(&mut terminate),
                    },
                );
                let e = if null_enter || null_terminate {
                    Expect::ERROR
                } else {
                    Expect::OK
                };
                out = vec![f64::from(enter), f64::from(terminate)];
                let desc = format!(
                    "fmi2CompletedIntegratorStep(slot {s:?}, {no_set_prior}, {}, {})",
                    if null_enter { "NULL" } else { "&enter" },
                    if null_terminate { "NULL" } else { "&terminate" }
                );
                (st, desc, e)
            }
            MeCall::EnterEventMode => (
                raw::call(&self.api, h, raw::Call::EnterEventMode),
                format!("fmi2EnterEventMode(slot {s:?})"),
                Expect::OK,
            ),
            MeCall::EnterContinuousTimeMode => (
                raw::call(&self.api, h, raw::Call::EnterContinuousTimeMode),
                format!("fmi2EnterContinuousTimeMode(slot {s:?})"),
                match &a {
                    Some(a) => self.rules.enter_continuous_time_mode(info, a),
                    None => Expect::ANY,
                },
            ),
            MeCall::NewDiscreteStates { null } => {
                // Filled with values no FMU writes, to see what it wrote.
                let mut ei = fmi2_loader::fmi2EventInfo {
                    newDiscreteStatesNeeded: -1,
                    terminateSimulation: -1,
                    nominalsOfContinuousStatesChanged: -1,
                    valuesOfContinuousStatesChanged: -1,
                    nextEventTimeDefined: -1,
                    nextEventTime: f64::NAN,
                };
                let st = raw::call(
                    &self.api,
                    h,
                    raw::Call::NewDiscreteStates {
                        info: (!null).then_some(&mut ei),
                    },
                );
                let e = match (&a, null) {
                    (_, true) => Expect::ERROR,
                    (Some(a), false) => {
                        let w = self.rules.new_discrete_states_warnings(info, a);
                        nds_warnings = Some(w);
                        self.rules.new_discrete_states(info, a).with_warnings(w)
                    }
                    (None, false) => Expect::ANY,
                };
                out = vec![
                    f64::from(ei.newDiscreteStatesNeeded),
                    f64::from(ei.terminateSimulation),
                    f64::from(ei.nominalsOfContinuousStatesChanged),
                    f64::from(ei.valuesOfContinuousStatesChanged),
                    f64::from(ei.nextEventTimeDefined),
                    ei.nextEventTime,
                ];
                let desc = format!(
                    "fmi2NewDiscreteStates(slot {s:?}, {})",
                    if null { "NULL" } else { "&eventInfo" }
                );
                (st, desc, e)
            }
        };
        let logs = self.finish(s, pre, &desc, legal_expect, status)?;
        let logged = warnings_in(&logs);
        if status == OK && logged > 0 {
            return Err(self.fail(
                &desc,
                "Warning (the call logged a warning)",
                "OK",
                format!(
                    "the call logged {logged} message(s) of status fmi2Warning but returned \
                     fmi2OK"
                ),
            ));
        }
        if let (Some(w), true) = (nds_warnings, pre == Pre::Legal)
            && !(if status == WARNING {
                w.accepts(logged)
            } else {
                logged <= w.required + w.optional
            })
        {
            return Err(self.fail(
                &desc,
                &format!(
                    "{} to {} message(s) of status fmi2Warning",
                    w.required,
                    w.required + w.optional
                ),
                &format!("{logged}"),
                "the event update's warnings differ from the FMU's documented rules".into(),
            ));
        }
        let (Some(s), true) = (s, matches!(status, OK | WARNING)) else {
            return Ok(None);
        };
        if pre != Pre::Legal {
            return Ok(Some(out));
        }
        let bad = |v: &f64| !v.is_finite();
        let boolean = |v: f64| v == 0.0 || v == 1.0;
        match f {
            F::GetDerivatives | F::GetContinuousStates | F::GetNominals if out.iter().any(bad) => {
                return Err(self.fail(
                    &desc,
                    "finite values",
                    &format!("{out:?}"),
                    "an OK Model Exchange Get must write every element, each finite".into(),
                ));
            }
            F::GetNominals if out.iter().any(|v| *v <= 0.0) => {
                return Err(self.fail(
                    &desc,
                    "nominals > 0",
                    &format!("{out:?}"),
                    "a nominal value is a positive magnitude (§3.2.2)".into(),
                ));
            }
            F::CompletedIntegratorStep if !out.iter().all(|&v| boolean(v)) => {
                return Err(self.fail(
                    &desc,
                    "fmi2True or fmi2False in both outputs",
                    &format!("{out:?}"),
                    "CompletedIntegratorStep must write both of its fmi2Boolean outputs".into(),
                ));
            }
            F::NewDiscreteStates if !out[..5].iter().all(|&v| boolean(v)) => {
                return Err(self.fail(
                    &desc,
                    "fmi2True or fmi2False in every flag of fmi2EventInfo",
                    &format!("{out:?}"),
                    "NewDiscreteStates must fill the whole fmi2EventInfo".into(),
                ));
            }
            _ => {}
        }
        let Some(a) = self.slots[s].abs.clone() else {
            return Ok(Some(out));
        };
        match f {
            F::GetDerivatives => {
                if let Some(expected) = self.rules.expected_derivatives(info, &a)
                    && expected
                        .iter()
                        .map(|v| v.to_bits())
                        .ne(out.iter().map(|v| v.to_bits()))
                {
                    return Err(self.fail(
                        &desc,
                        &format!("{expected:?}"),
                        &format!("{out:?}"),
                        "the derivatives differ from the model's documented right-hand side".into(),
                    ));
                }
            }
            F::GetContinuousStates => match &a.states {
                Some(x)
                    if x.iter()
                        .map(|v| v.to_bits())
                        .ne(out.iter().map(|v| v.to_bits())) =>
                {
                    return Err(self.fail(
                        &desc,
                        &format!("{x:?}"),
                        &format!("{out:?}"),
                        "GetContinuousStates must return the states last set (or read)".into(),
                    ));
                }
                Some(_) => {}
                // The states the FMU has, from here on, once initialized (in
                // Initialization Mode a Set of a start value may still change them).
                None if a.state != LState::InitializationMode => {
                    if let Some(a) = self.abs_mut(s) {
                        a.states = Some(out.clone());
                    }
                }
                None => {}
            },
            F::NewDiscreteStates if out[4] == 1.0 && !(out[5].is_finite() && out[5] > a.time) => {
                return Err(self.fail(
                    &desc,
                    &format!("nextEventTime > {:?}", a.time),
                    &format!("{:?}", out[5]),
                    "a time event must lie in the future (§3.2.2)".into(),
                ));
            }
            _ => {}
        }
        if let Some(a) = self.abs_mut(s) {
            match f {
                F::SetTime => a.time = out[0],
                F::SetContinuousStates => a.states = Some(out.clone()),
                F::CompletedIntegratorStep => a.floor = a.time,
                F::EnterEventMode => {
                    a.state = LState::EventMode;
                    a.floor = a.time;
                }
                F::EnterContinuousTimeMode => a.state = LState::ContinuousTimeMode,
                F::NewDiscreteStates => {
                    a.next_event = (out[4] == 1.0).then_some(out[5]);
                    if out[3] == 1.0 {
                        a.states = None;
                    }
                }
                _ => {}
            }
        }
        Ok(Some(out))
    }

    /// [`Call::MeAdvance`]: the next natural call of a Model Exchange master.
    fn me_advance(&mut self, inst: Inst, arg: u8) -> Result<(), Box<Failure>> {
        let inst = if inst == Inst::Null { Inst::A } else { inst };
        let slot = slot_index(inst).unwrap_or(0);
        if self.slots[slot].inst.is_none() || (arg & 0x80 != 0 && !self.slots[slot].me) {
            return self.instantiate(slot, &InstantiateArgs::ME);
        }
        if !self.slots[slot].me {
            return self.advance(inst, arg & 0x7F);
        }
        let Some(a) = self.abs(slot).cloned() else {
            return self.exec(&Call::Reset { inst });
        };
        let ev = |c: MeCall| Call::Me { inst, call: c };
        match a.state {
            LState::Instantiated => self.exec(&Call::Init {
                inst,
                stop: arg & 1 != 0,
            }),
            LState::InitializationMode => self.exec(&Call::ExitInitializationMode { inst }),
            LState::EventMode if arg & 2 == 0 => {
                self.exec(&ev(MeCall::NewDiscreteStates { null: false }))
            }
            LState::EventMode => self.exec(&ev(MeCall::EnterContinuousTimeMode)),
            LState::ContinuousTimeMode => {
                let at_event = a.next_event.is_some_and(|te| a.time >= te);
                if a.stop.is_some_and(|stop| a.time >= stop) {
                    return self.exec(&Call::Terminate { inst });
                }
                if arg & 2 != 0 || at_event {
                    return self.exec(&ev(MeCall::EnterEventMode));
                }
                let h = SMALL_STEPS[usize::from(arg >> 4) % SMALL_STEPS.len()];
                let mut end = a.time + h;
                if let Some(te) = a.next_event {
                    end = end.min(te);
                }
                if let Some(stop) = a.stop {
                    end = end.min(stop);
                }
                self.euler_step(inst, a.time, end, arg & 4 != 0)
            }
            LState::Terminated | LState::Error => self.exec(&Call::Reset { inst }),
            LState::StepComplete | LState::StepFailed => self.advance(inst, arg & 0x7F),
        }
    }

    /// An explicit Euler step of an ME master from `t` to `end`: GetContinuousStates,
    /// GetDerivatives, SetTime(end), SetContinuousStates(x + (end − t) dx),
    /// CompletedIntegratorStep; stops at the first call that does not succeed.
    fn euler_step(
        &mut self,
        inst: Inst,
        t: f64,
        end: f64,
        no_set_prior: bool,
    ) -> Result<(), Box<Failure>> {
        let exact = NxArg::Exact;
        let get = MeCall::GetContinuousStates {
            nx: exact,
            null: false,
        };
        let Some(x) = self.me(inst, &get, None)? else {
            return Ok(());
        };
        let der = MeCall::GetDerivatives {
            nx: exact,
            null: false,
        };
        let Some(dx) = self.me(inst, &der, None)? else {
            return Ok(());
        };
        if self
            .me(inst, &MeCall::SetTime(TimeArg::Abs(end)), None)?
            .is_none()
        {
            return Ok(());
        }
        let xn: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + (end - t) * d).collect();
        let set = MeCall::SetContinuousStates {
            nx: exact,
            values: StatesArg::Current,
            null: false,
        };
        if self.me(inst, &set, Some(&xn))?.is_none() {
            return Ok(());
        }
        let done = MeCall::CompletedIntegratorStep {
            no_set_prior,
            null_enter: false,
            null_terminate: false,
        };
        self.me(inst, &done, None).map(|_| ())
    }

    // -----------------------------------------------------------------------------------
    // Health check
    // -----------------------------------------------------------------------------------

    /// Reset + a normal run on slot `s`; every call must return OK and the outputs must be
    /// bit-identical to the golden run's.
    fn check(&mut self, s: usize) -> Result<(), Box<Failure>> {
        let got = self.health_check(s)?;
        let golden = if self.slots[s].me {
            &self.golden_me
        } else {
            &self.golden
        };
        if got != *golden {
            let golden = golden.clone();
            return Err(self.fail(
                &format!("health check (slot {s})"),
                "the outputs of a fresh instance",
                "different outputs",
                format!(
                    "Reset + a normal run does not reproduce a fresh instance's run: {}",
                    describe_diff(self.info, &golden, &got)
                ),
            ));
        }
        Ok(())
    }

    /// The health-check run on slot `s` (which must hold an instance); returns the bits of
    /// every Real and Integer variable at the end.
    fn health_check(&mut self, s: usize) -> Result<Vec<u64>, Box<Failure>> {
        let outer = std::mem::take(&mut self.index);
        let inst = if s == 0 { Inst::A } else { Inst::B };
        let result = self.health_check_body(inst, &outer);
        self.index = outer;
        result
    }

    fn health_check_body(&mut self, inst: Inst, outer: &str) -> Result<Vec<u64>, Box<Failure>> {
        let info = self.info;
        let reals: Vec<crate::input::Vr> = (0..info.variables.len())
            .filter(|&i| info.variables[i].ty.base_type() == BaseType::Real)
            .map(|i| crate::input::Vr::Raw(info.variables[i].value_reference))
            .collect();
        let ints: Vec<crate::input::Vr> = (0..info.variables.len())
            .filter(|&i| info.variables[i].ty.base_type() == BaseType::Integer)
            .map(|i| crate::input::Vr::Raw(info.variables[i].value_reference))
            .collect();
        let inputs: Vec<(crate::input::Vr, SetVal)> = info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input && v.ty.base_type() == BaseType::Real)
            .enumerate()
            .map(|(k, v)| {
                (
                    crate::input::Vr::Raw(v.value_reference),
                    SetVal::Real(0.01 * (k as f64 + 1.0) * if k % 2 == 0 { 1.0 } else { -1.0 }),
                )
            })
            .collect();
        let h = 1e-3;
        let mut steps: Vec<Call> = vec![
            Call::Reset { inst },
            Call::SetupExperiment {
                inst,
                tolerance_defined: false,
                tolerance: 0.0,
                start: 0.0,
                stop_defined: true,
                stop: 1.0,
            },
            Call::EnterInitializationMode { inst },
        ];
        if !inputs.is_empty() {
            steps.push(Call::Set {
                inst,
                ty: Ty::Real,
                vrs: inputs.iter().map(|p| p.0).collect(),
                values: inputs.iter().map(|p| p.1).collect(),
                nvr: Count::Len,
                null_vr: false,
                null_values: false,
            });
        }
        steps.push(Call::ExitInitializationMode { inst });
        let me = slot_index(inst).is_some_and(|s| self.slots[s].me);
        if !me {
            for k in 0..5 {
                steps.push(Call::DoStep {
                    inst,
                    t: TimeArg::Abs(k as f64 * h),
                    h: StepArg::Val(h),
                    no_set_prior: false,
                });
            }
        }
        let mut out = Vec::new();
        for (k, c) in steps.iter().enumerate() {
            self.index = format!("{outer} check.{k}");
            let n_trace = self.trace.len();
            self.exec(c)?;
            self.require_ok(n_trace, c)?;
        }
        if me {
            // Model Exchange: the event iteration at each event, then explicit Euler steps
            // of h (shortened at a time event) up to 5 h, as an ME master does.
            let mut t = 0.0;
            let mut k = 0;
            let end = 5.0 * h;
            while t < end - 1e-12 {
                self.index = format!("{outer} check.me{k}");
                k += 1;
                let n_trace = self.trace.len();
                let c = Call::Me {
                    inst,
                    call: MeCall::NewDiscreteStates { null: false },
                };
                let mut next = None;
                for _ in 0..16 {
                    let got = self.me(inst, &MeCall::NewDiscreteStates { null: false }, None)?;
                    self.require_ok(n_trace, &c)?;
                    let ei = got.unwrap_or_default();
                    next = (ei.get(4) == Some(&1.0)).then(|| ei[5]);
                    if ei.first() != Some(&1.0) {
                        break;
                    }
                }
                self.me(inst, &MeCall::EnterContinuousTimeMode, None)?;
                self.require_ok(n_trace, &c)?;
                loop {
                    let stop = next.map_or(end, |te: f64| te.min(end));
                    let to = (t + h).min(stop);
                    self.euler_step(inst, t, to, false)?;
                    self.require_ok(n_trace, &c)?;
                    t = to;
                    if t >= stop - 1e-12 {
                        break;
                    }
                }
                if t < end - 1e-12 {
                    self.me(inst, &MeCall::EnterEventMode, None)?;
                    self.require_ok(n_trace, &c)?;
                }
            }
        }
        for (k, (ty, vrs)) in [(Ty::Real, &reals), (Ty::Integer, &ints)]
            .into_iter()
            .enumerate()
        {
            if vrs.is_empty() {
                continue;
            }
            self.index = format!("{outer} check.get{k}");
            let n_trace = self.trace.len();
            let got = self.get(inst, ty, vrs, Count::Len, false, false)?;
            let call = format!("fmi2Get{ty:?}(all)");
            match got {
                Some(v) => out.extend(v),
                None => {
                    return Err(self.fail(
                        &call,
                        "OK",
                        self.trace.get(n_trace).map_or("?", String::as_str),
                        "the health check's Get failed".into(),
                    ));
                }
            }
        }
        Ok(out)
    }

    /// Every trace line since `n` must say OK (the health check tolerates nothing else but
    /// the warnings of a step that its rules say it gives: `do_step` checked them).
    fn require_ok(&self, n: usize, c: &Call) -> Result<(), Box<Failure>> {
        for line in &self.trace[n..] {
            // A step's or an event update's warnings: `do_step` and `me` checked them.
            let documented_warning = (line.contains(" fmi2DoStep(")
                || line.contains(" fmi2NewDiscreteStates("))
                && line.ends_with("-> Warning");
            if !line.ends_with("-> OK") && !line.ends_with("-> instance") && !documented_warning {
                return Err(self.fail(
                    &format!("{c:?}"),
                    "OK",
                    line,
                    "a call of the health check (Reset + normal run) did not succeed".into(),
                ));
            }
        }
        Ok(())
    }
}

/// The number of messages of status `fmi2Warning` among `logs`.
fn warnings_in(logs: &[Record]) -> u32 {
    logs.iter().filter(|r| r.level == log::Level::Warn).count() as u32
}

/// Names the first differing variable of two health-check outputs.
fn describe_diff(info: &ModelInfo, a: &[u64], b: &[u64]) -> String {
    let names: Vec<(&str, bool)> = info
        .variables
        .iter()
        .filter(|v| v.ty.base_type() == BaseType::Real)
        .map(|v| (v.name, true))
        .chain(
            info.variables
                .iter()
                .filter(|v| v.ty.base_type() == BaseType::Integer)
                .map(|v| (v.name, false)),
        )
        .collect();
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        if x != y {
            let (name, real) = names.get(k).copied().unwrap_or(("?", true));
            return if real {
                format!(
                    "'{name}': {:?} vs {:?}",
                    f64::from_bits(*x),
                    f64::from_bits(*y)
                )
            } else {
                format!("'{name}': {} vs {}", *x as u32 as i32, *y as u32 as i32)
            };
        }
    }
    format!("{} vs {} values", a.len(), b.len())
}
