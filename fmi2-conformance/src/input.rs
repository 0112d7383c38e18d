//! The calls and their arguments, and the one generator: a total decoder from bytes.
//!
//! [`decode`] maps **any** byte string to a sequence of at most [`MAX_CALLS`] calls (missing
//! bytes read as zero), so proptest (`vec(any::<u8>(), ..)`) and libFuzzer (its raw input)
//! drive the same generator, and shrinking/mutating bytes shrinks/mutates calls. [`encode`]
//! is its inverse on canonical sequences: `decode(&encode(calls)) == calls`, which turns the
//! hand-written regression sequences into fuzz seeds.
//!
//! Arguments are symbolic where their meaning depends on the run: a [`Vr::Var`] is an index
//! into the FMU's variable table, [`TimeArg::Expected`] is the current communication point
//! the oracle expects, [`BytesArg::Valid`] one of the serialized states captured earlier in
//! the run, [`StateRef::Live`] one of the FMU states handed out so far, and so on. The driver
//! resolves them when it executes the call.

/// The most calls one input decodes to.
pub const MAX_CALLS: usize = 64;

/// Which instance a call goes to: one of the driver's two instance slots, or NULL. An empty
/// slot (never instantiated or freed) is passed as NULL: a freed instance handle is never
/// passed (undefined behaviour for any FMU).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inst {
    A,
    B,
    Null,
}

/// The four FMI 2.0 base types of the Get/Set functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

/// A value reference: the `n`-th variable of the table (modulo its length) or a raw number
/// (mostly unknown).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vr {
    Var(u8),
    Raw(u32),
}

/// The `nvr` argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Count {
    /// The number of value references given.
    Len,
    /// 0 (then NULL arrays are fine).
    Zero,
    /// The first `n % (len + 1)` of them.
    Prefix(u8),
    /// `usize::MAX` with both arrays NULL (a non-NULL array is never passed with a length
    /// larger than the array).
    HugeNull,
    /// [`LARGE_NVR`] entries, the value references repeated.
    Large,
}

/// `nvr` of [`Count::Large`].
pub const LARGE_NVR: usize = 1000;

/// A value for a Set call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SetVal {
    /// The variable's start value (or a neutral value if it has none).
    Start,
    /// Its `min` (or a very negative value if unbounded).
    Min,
    /// Its `max` (or a very large value if unbounded).
    Max,
    /// Just below `min` (next float / `min - 1`).
    BelowMin,
    /// Just above `max`.
    AboveMax,
    Real(f64),
    Int(i32),
    /// One of a few strings or NULL (`fmi2SetString`).
    Str(u8),
}

/// An `fmi2FMUstate` value passed to the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateRef {
    Null,
    /// The `n`-th (modulo) FMU state handed out and not freed, by any instance (another
    /// instance's is foreign to this one). NULL if there is none.
    Live(u8),
    /// The `n`-th (modulo) freed FMU-state pointer: passed only when the FMU is documented
    /// to recognise it without dereferencing it ([`crate::Options`]). NULL if none.
    Freed(u8),
    /// A pointer to memory of the driver that is no FMU state.
    Dummy,
    /// An instance handle used as an FMU state.
    InstanceHandle(Inst),
}

/// The `fmi2FMUstate*` argument of Get/Free/DeSerializeFMUstate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotArg {
    /// A NULL `fmi2FMUstate*`.
    NullPtr,
    /// A pointer to a variable holding this value.
    Holding(StateRef),
}

/// The `size` argument of `fmi2SerializeFMUstate` (the buffer always has that size).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SizeArg {
    /// What `fmi2SerializedFMUstateSize` said.
    Exact,
    /// That plus a (non-zero) delta; clamped at 0.
    Delta(i8),
    /// `usize::MAX` with a NULL buffer.
    HugeNull,
}

/// The bytes given to `fmi2DeSerializeFMUstate`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BytesArg {
    /// A NULL pointer (size 0).
    Null,
    /// The `n`-th (modulo) serialized state captured in this run (one is captured from a
    /// fresh instance before the first call).
    Valid(u8),
    /// It cut to `len % its length` bytes (always shorter).
    Truncated(u8, u16),
    /// It with byte `pos % length` xor-ed with a non-zero mask.
    Flipped(u8, u16, u8),
    /// It with one extra byte.
    Extended(u8),
    /// It with its GUID fingerprint replaced by the other FMU's: a state "of the other FMU".
    OtherFmu(u8),
    /// Arbitrary bytes (may by chance or by the fuzzer's cleverness be a valid state: the
    /// oracle then loses track of that FMU state's content).
    Random(Vec<u8>),
}

/// The `currentCommunicationPoint` of `fmi2DoStep`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeArg {
    /// The point the oracle expects.
    Expected,
    /// `expected + r * max(1, |expected|)`.
    Rel(f64),
    /// An absolute value.
    Abs(f64),
}

/// The `communicationStepSize` of `fmi2DoStep`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepArg {
    /// One of [`SMALL_STEPS`].
    Small(u8),
    Val(f64),
    /// Exactly up to the stop time (1e-3 if none).
    ToStop,
    /// Past the stop time by `r * max(1, |stop|)` (or 1e-3 if none).
    PastStop(f64),
}

/// Ordinary communication step sizes.
pub const SMALL_STEPS: [f64; 8] = [1e-3, 1e-4, 0.01, 0.1, 2e-3, 0.05, 1e-6, 0.25];

/// A log category name given to `fmi2SetDebugLogging`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cat {
    /// The `n`-th (modulo) declared category.
    Known(u8),
    Unknown,
    Empty,
    /// A NULL entry.
    NullEntry,
    /// A declared name in the wrong case.
    WrongCase,
    NonUtf8,
}

/// The categories argument of `fmi2SetDebugLogging`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cats {
    /// `nCategories = 0`, NULL array: all categories.
    All,
    /// `nCategories > 0` (1, or `usize::MAX` if `huge`) with a NULL array.
    NullArray {
        huge: bool,
    },
    List(Vec<Cat>),
}

/// `fmi2InstantiateName` variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NameArg {
    /// `"inst0"` / `"inst1"` by slot.
    Normal,
    Null,
    Empty,
    /// With printf directives (`%s %n %%`).
    Percent,
    /// 300 characters.
    Long,
    NonUtf8,
    Newline,
}

/// `fmuType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmuType {
    CoSimulation,
    ModelExchange,
    Other(u32),
}

/// `fmuGUID`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuidArg {
    Correct,
    Null,
    /// The other FMU's GUID.
    OtherFmu,
    Empty,
    Garbage,
    /// The right GUID without its braces.
    Braceless,
    /// The right GUID in upper case.
    Uppercase,
}

/// `fmuResourceLocation` (these FMUs accept anything, NULL included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResArg {
    Null,
    /// `file:///tmp/scara%20fmu/resources`
    Good,
    /// With a trailing slash.
    GoodSlash,
    /// `file:/tmp/x`
    FileColon,
    /// `file://localhost/tmp/x/`
    Localhost,
    /// `http://example.com/x`
    Http,
    /// `file:///x%zz`
    BadEscape,
    /// `file:///x%00`
    NulEscape,
    Empty,
    NonUtf8,
    /// `resources` (relative)
    Relative,
}

/// The `functions` argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CbArg {
    /// fmi-sys's C logger, no allocators.
    Normal,
    /// A NULL `fmi2CallbackFunctions*`.
    NullStruct,
    /// A struct whose `logger` is NULL.
    NullLogger,
    /// With `calloc`/`free` allocators (which the FMU does not use).
    WithMemory,
    /// With a non-NULL `componentEnvironment`.
    WithEnv,
}

/// All `fmi2Instantiate` arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InstantiateArgs {
    pub name: NameArg,
    pub fmu_type: FmuType,
    pub guid: GuidArg,
    pub resource: ResArg,
    pub callbacks: CbArg,
    pub visible: bool,
    pub logging_on: bool,
}

impl InstantiateArgs {
    /// The arguments of a master that does everything right.
    pub const NORMAL: InstantiateArgs = InstantiateArgs {
        name: NameArg::Normal,
        fmu_type: FmuType::CoSimulation,
        guid: GuidArg::Correct,
        resource: ResArg::Good,
        callbacks: CbArg::Normal,
        visible: false,
        logging_on: false,
    };

    /// [`InstantiateArgs::NORMAL`] with `fmuType = fmi2ModelExchange`.
    pub const ME: InstantiateArgs = InstantiateArgs {
        fmu_type: FmuType::ModelExchange,
        ..InstantiateArgs::NORMAL
    };
}

/// Which status function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusFn {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

/// One call of the sequence.
#[derive(Debug, Clone, PartialEq)]
pub enum Call {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging {
        inst: Inst,
        on: bool,
        cats: Cats,
    },
    /// Into slot A or B; an instance already there is freed first.
    Instantiate {
        slot: Inst,
        args: InstantiateArgs,
    },
    FreeInstance {
        inst: Inst,
    },
    SetupExperiment {
        inst: Inst,
        tolerance_defined: bool,
        tolerance: f64,
        start: f64,
        stop_defined: bool,
        stop: f64,
    },
    EnterInitializationMode {
        inst: Inst,
    },
    ExitInitializationMode {
        inst: Inst,
    },
    Terminate {
        inst: Inst,
    },
    Reset {
        inst: Inst,
    },
    Get {
        inst: Inst,
        ty: Ty,
        vrs: Vec<Vr>,
        nvr: Count,
        null_vr: bool,
        null_values: bool,
    },
    Set {
        inst: Inst,
        ty: Ty,
        vrs: Vec<Vr>,
        values: Vec<SetVal>,
        nvr: Count,
        null_vr: bool,
        null_values: bool,
    },
    GetFmuState {
        inst: Inst,
        slot: SlotArg,
    },
    SetFmuState {
        inst: Inst,
        state: StateRef,
    },
    FreeFmuState {
        inst: Inst,
        slot: SlotArg,
    },
    SerializedFmuStateSize {
        inst: Inst,
        state: StateRef,
        null_size: bool,
    },
    /// Preceded by an `fmi2SerializedFMUstateSize` of the same state when that is expected
    /// to succeed (for [`SizeArg::Exact`]).
    SerializeFmuState {
        inst: Inst,
        state: StateRef,
        size: SizeArg,
        null_bytes: bool,
    },
    DeSerializeFmuState {
        inst: Inst,
        bytes: BytesArg,
        slot: SlotArg,
    },
    GetDirectionalDerivative {
        inst: Inst,
    },
    SetRealInputDerivatives {
        inst: Inst,
    },
    GetRealOutputDerivatives {
        inst: Inst,
    },
    DoStep {
        inst: Inst,
        t: TimeArg,
        h: StepArg,
        no_set_prior: bool,
    },
    CancelStep {
        inst: Inst,
    },
    GetStatus {
        inst: Inst,
        which: StatusFn,
        kind: u32,
        null_value: bool,
    },
    /// Macro: SetupExperiment(0, stop 1 if `stop`) + Enter + ExitInitializationMode, each
    /// a checked call.
    Init {
        inst: Inst,
        stop: bool,
    },
    /// Macro: the health check (Reset, a normal run, outputs bit-identical to a fresh
    /// instance's), each a checked call that must return OK.
    Check {
        inst: Inst,
    },
    /// Guided: the next natural call for the instance's current (oracle) state, so that
    /// random sequences reach deep states: Instantiate if the slot is empty; in
    /// Instantiated a SetupExperiment (stop 1 if `arg & 1`) or EnterInitializationMode; in
    /// InitializationMode ExitInitializationMode; in StepComplete a DoStep of
    /// `SMALL_STEPS[arg >> 4]` from the expected point (Terminate if that passes the stop
    /// time); in StepFailed Terminate; otherwise (Terminated, Error, unknown) Reset. With
    /// `arg & 8`, from Instantiated (after the Reset, if any) the whole initialization.
    Advance {
        inst: Inst,
        arg: u8,
    },
    /// Guided: what a co-simulation master does at a communication point, so that random
    /// sequences reach every order of calls the master kinds produce. It sets every Real
    /// input (`S`: one `fmi2SetReal`) and reads every Real output (`G`: one `fmi2GetReal`)
    /// in the order [`EXCHANGE_ORDERS`]`[arg & 7]`, each a checked call; with `arg & 8` the
    /// step from the expected point follows (h = 1e-3, if the instance is in StepComplete
    /// and within its stop time). An input is set to its start value plus
    /// `±(s (k + 1) + 0.01 t)` (`k` its rank among the Real inputs, alternating sign, `s` =
    /// 1e-3 `(arg >> 6)`, `t` the expected communication point), except a time stamp (unit
    /// `s`): the expected point `t`, or with `arg & 0x20` the end of the step `t + 1e-3`.
    /// Time-stamp outputs (unit `s`) are read only with `arg & 0x10`.
    Exchange {
        inst: Inst,
        arg: u8,
    },
    /// A Model Exchange function on the instance (skipped, and traced as such, for an FMU
    /// without Model Exchange: it does not export them).
    Me {
        inst: Inst,
        call: MeCall,
    },
    /// Guided, Model Exchange: the next natural call of an ME master, so that random
    /// sequences reach every ME state. An empty slot, or with `arg & 0x80` a slot holding a
    /// Co-Simulation instance, is instantiated with `fmi2ModelExchange` (NULL expected for an
    /// FMU without it); in Instantiated the whole initialization (stop 1 if `arg & 1`);
    /// in EventMode `fmi2NewDiscreteStates`, or with `arg & 2` `fmi2EnterContinuousTimeMode`;
    /// in ContinuousTimeMode an explicit Euler step of `SMALL_STEPS[arg >> 4]` (not past the
    /// next time event; GetContinuousStates, GetDerivatives, SetTime, SetContinuousStates,
    /// CompletedIntegratorStep), or with `arg & 2` (or at the time event)
    /// `fmi2EnterEventMode`; in Terminated or Error a Reset; a Co-Simulation instance as
    /// [`Call::Advance`].
    MeAdvance {
        inst: Inst,
        arg: u8,
    },
}

/// A vector length `nx` (or `ni`) of a Model Exchange call, relative to the FMU's number of
/// continuous states `N` (event indicators: 0); a non-NULL array always has that many
/// elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NxArg {
    /// `N`.
    Exact,
    /// `N + 1 + k % 3`.
    Plus(u8),
    /// `N - 1` (`N + 1` when `N` is 0).
    Minus,
    /// 0.
    Zero,
    /// `usize::MAX` with a NULL array.
    HugeNull,
}

/// The values of `fmi2SetContinuousStates`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StatesArg {
    /// The states the oracle knows the FMU has (the last set or read), else 0.
    Current,
    /// Every element this value (NaN, ±∞, huge, …).
    Fill(f64),
    /// [`StatesArg::Current`] with element `i % n` replaced by the value.
    Poison(u8, f64),
}

/// One of the 10 Model Exchange functions (FMI 2.0.4 §3.2) and its arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MeCall {
    /// `fmi2SetTime`: [`TimeArg::Expected`] is the instance's current time (so `Rel` with a
    /// negative value goes back in time).
    SetTime(TimeArg),
    SetContinuousStates {
        nx: NxArg,
        values: StatesArg,
        null: bool,
    },
    GetDerivatives {
        nx: NxArg,
        null: bool,
    },
    GetEventIndicators {
        ni: NxArg,
        null: bool,
    },
    GetContinuousStates {
        nx: NxArg,
        null: bool,
    },
    GetNominals {
        nx: NxArg,
        null: bool,
    },
    CompletedIntegratorStep {
        no_set_prior: bool,
        null_enter: bool,
        null_terminate: bool,
    },
    EnterEventMode,
    NewDiscreteStates {
        null: bool,
    },
    EnterContinuousTimeMode,
}

/// The orders of [`Call::Exchange`] (`S` set the inputs, `G` get the outputs): Gauss-Seidel,
/// Jacobi, Ecos-like (read again after the set), set only, get only, set twice around a read,
/// and Jacobi and Gauss-Seidel again.
pub const EXCHANGE_ORDERS: [&str; 8] = ["SG", "GS", "GSG", "S", "G", "SGS", "GS", "SG"];

// ---------------------------------------------------------------------------------------
// Palettes
// ---------------------------------------------------------------------------------------

/// Reals the decoder picks from (index = byte); 0xFF means 8 raw bytes follow.
pub const REALS: [f64; 40] = [
    0.0,
    1e-3,
    0.01,
    0.1,
    1.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    -0.0,
    1e-9,
    2e-9,
    5e-10,
    -5e-10,
    -2e-9,
    1e-4,
    0.5,
    2.0,
    10.0,
    100.0,
    1e6,
    1e10,
    1e20,
    1e38,
    1e100,
    1e154,
    1e200,
    -1e-3,
    0.07,
    3.0,
    1e-300,
    -1e10,
    0.999_999_999_9,
    1.000_000_000_1,
];

/// Integers the decoder picks from; 0xFF means 4 raw bytes follow.
pub const INTS: [i32; 16] = [
    0,
    1,
    2,
    3,
    4,
    5,
    6,
    7,
    -1,
    i32::MIN,
    i32::MAX,
    100,
    -100,
    1 << 20,
    8,
    -7,
];

/// Raw value references besides the table's.
const RAW_VRS: [u32; 6] = [0, u32::MAX, 9999, 1 << 31, 5, 99];

const RAW: u8 = 0xFF;

// ---------------------------------------------------------------------------------------
// Reader / writer
// ---------------------------------------------------------------------------------------

/// The decoder's byte reader (missing bytes read as zero); also the FMI 3.0 decoder's
/// (`crate::fmi3::input`).
pub(crate) struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `data`.
    pub(crate) fn new(data: &'a [u8]) -> Reader<'a> {
        Reader { data, pos: 0 }
    }
}

impl Reader<'_> {
    pub(crate) fn done(&self) -> bool {
        self.pos >= self.data.len()
    }
    pub(crate) fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub(crate) fn pick(&mut self, n: u8) -> u8 {
        self.u8() % n
    }
    pub(crate) fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    pub(crate) fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub(crate) fn u64(&mut self) -> u64 {
        u64::from(self.u32()) | (u64::from(self.u32()) << 32)
    }
    /// True with probability 1/n.
    pub(crate) fn one_in(&mut self, n: u8) -> bool {
        self.pick(n) == 0
    }
    pub(crate) fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    pub(crate) fn real(&mut self) -> f64 {
        let b = self.u8();
        if b == RAW {
            f64::from_bits(self.u64())
        } else {
            REALS[usize::from(b) % REALS.len()]
        }
    }
    pub(crate) fn int(&mut self) -> i32 {
        let b = self.u8();
        if b == RAW {
            self.u32() as i32
        } else {
            INTS[usize::from(b) % INTS.len()]
        }
    }
}

#[derive(Default)]
struct Writer {
    out: Vec<u8>,
}

impl Writer {
    fn u8(&mut self, b: u8) {
        self.out.push(b);
    }
    fn u16(&mut self, v: u16) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    fn one_in(&mut self, v: bool) {
        self.u8(if v { 0 } else { 1 });
    }
    fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    fn real(&mut self, x: f64) {
        match REALS.iter().position(|r| r.to_bits() == x.to_bits()) {
            Some(i) => self.u8(i as u8),
            None => {
                self.u8(RAW);
                self.u64(x.to_bits());
            }
        }
    }
    fn int(&mut self, x: i32) {
        match INTS.iter().position(|&r| r == x) {
            Some(i) => self.u8(i as u8),
            None => {
                self.u8(RAW);
                self.u32(x as u32);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Operations and their weights
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    Enter,
    Exit,
    Terminate,
    Reset,
    Get,
    Set,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedSize,
    Serialize,
    DeSerialize,
    DirectionalDerivative,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    Init,
    Check,
    Advance,
    Exchange,
    Me,
    MeAdvance,
}

/// Each operation with its weight (out of the total, at most 256). New operations go at the
/// end: the bytes of the operations before them keep their meaning (committed seeds decode
/// as before).
const OPS: [(Op, u8); 30] = [
    (Op::GetTypesPlatform, 1),
    (Op::GetVersion, 1),
    (Op::SetDebugLogging, 4),
    (Op::Instantiate, 4),
    (Op::FreeInstance, 2),
    (Op::SetupExperiment, 6),
    (Op::Enter, 4),
    (Op::Exit, 4),
    (Op::Terminate, 4),
    (Op::Reset, 6),
    (Op::Get, 16),
    (Op::Set, 20),
    (Op::GetFmuState, 6),
    (Op::SetFmuState, 6),
    (Op::FreeFmuState, 4),
    (Op::SerializedSize, 4),
    (Op::Serialize, 6),
    (Op::DeSerialize, 8),
    (Op::DirectionalDerivative, 1),
    (Op::SetInputDerivatives, 1),
    (Op::GetOutputDerivatives, 1),
    (Op::DoStep, 24),
    (Op::CancelStep, 1),
    (Op::GetStatus, 6),
    (Op::Init, 8),
    (Op::Check, 2),
    (Op::Advance, 72),
    (Op::Exchange, 24),
    (Op::Me, 6),
    (Op::MeAdvance, 4),
];

const fn total_weight() -> u16 {
    let mut t = 0u16;
    let mut i = 0;
    while i < OPS.len() {
        t += OPS[i].1 as u16;
        i += 1;
    }
    t
}
const TOTAL: u16 = total_weight();
const _: () = assert!(TOTAL <= 256);

fn op_of(b: u8) -> Op {
    let mut x = u16::from(b) % TOTAL;
    for (op, w) in OPS {
        if x < u16::from(w) {
            return op;
        }
        x -= u16::from(w);
    }
    unreachable!("x < TOTAL")
}

fn byte_of(op: Op) -> u8 {
    let mut start = 0u16;
    for (o, w) in OPS {
        if o == op {
            return start as u8;
        }
        start += u16::from(w);
    }
    unreachable!("every op is in OPS")
}

// ---------------------------------------------------------------------------------------
// Decoding
// ---------------------------------------------------------------------------------------

/// The call sequence that `data` encodes (at most [`MAX_CALLS`]; total: any bytes decode).
pub fn decode(data: &[u8]) -> Vec<Call> {
    let mut r = Reader { data, pos: 0 };
    let mut calls = Vec::new();
    while !r.done() && calls.len() < MAX_CALLS {
        calls.push(call(&mut r));
    }
    calls
}

pub(crate) fn inst(r: &mut Reader<'_>) -> Inst {
    match r.pick(8) {
        0..=5 => Inst::A,
        6 => Inst::B,
        _ => Inst::Null,
    }
}

fn ty(r: &mut Reader<'_>) -> Ty {
    match r.pick(8) {
        0..=3 => Ty::Real,
        4 | 5 => Ty::Integer,
        6 => Ty::Boolean,
        _ => Ty::String,
    }
}

pub(crate) fn vr(r: &mut Reader<'_>) -> Vr {
    let b = r.u8();
    if b < 0xF0 {
        Vr::Var(b)
    } else if b == 0xF0 {
        Vr::Raw(r.u32())
    } else {
        Vr::Raw(RAW_VRS[usize::from(b - 0xF1) % RAW_VRS.len()])
    }
}

fn count(r: &mut Reader<'_>) -> Count {
    match r.pick(10) {
        0..=5 => Count::Len,
        6 => Count::Zero,
        7 => Count::Prefix(r.u8()),
        8 => Count::HugeNull,
        _ => Count::Large,
    }
}

fn set_val(r: &mut Reader<'_>, ty: Ty) -> SetVal {
    match r.pick(10) {
        0 | 1 => SetVal::Start,
        2 => SetVal::Min,
        3 => SetVal::Max,
        4 => SetVal::BelowMin,
        5 => SetVal::AboveMax,
        _ => match ty {
            Ty::Real => SetVal::Real(r.real()),
            Ty::Integer | Ty::Boolean => SetVal::Int(r.int()),
            Ty::String => SetVal::Str(r.u8()),
        },
    }
}

pub(crate) fn state_ref(r: &mut Reader<'_>) -> StateRef {
    match r.pick(8) {
        0..=2 => StateRef::Live(r.u8()),
        3 => StateRef::Null,
        4 => StateRef::Freed(r.u8()),
        5 => StateRef::Dummy,
        6 => StateRef::InstanceHandle(inst(r)),
        _ => StateRef::Live(r.u8()),
    }
}

pub(crate) fn slot_arg(r: &mut Reader<'_>) -> SlotArg {
    match r.pick(8) {
        0 => SlotArg::NullPtr,
        1..=4 => SlotArg::Holding(StateRef::Null),
        _ => SlotArg::Holding(state_ref(r)),
    }
}

pub(crate) fn bytes_arg(r: &mut Reader<'_>) -> BytesArg {
    match r.pick(10) {
        0..=3 => BytesArg::Valid(r.u8()),
        4 => BytesArg::Null,
        5 => BytesArg::Truncated(r.u8(), r.u16()),
        6 => {
            let (k, pos) = (r.u8(), r.u16());
            BytesArg::Flipped(k, pos, r.u8().max(1))
        }
        7 => BytesArg::OtherFmu(r.u8()),
        8 => BytesArg::Extended(r.u8()),
        _ => {
            let n = r.pick(64);
            BytesArg::Random((0..n).map(|_| r.u8()).collect())
        }
    }
}

pub(crate) fn cats(r: &mut Reader<'_>) -> Cats {
    match r.pick(8) {
        0..=2 => Cats::All,
        3 => Cats::NullArray { huge: r.bool() },
        _ => {
            let n = r.pick(4) + 1;
            Cats::List(
                (0..n)
                    .map(|_| match r.pick(10) {
                        0..=4 => Cat::Known(r.u8()),
                        5 => Cat::Unknown,
                        6 => Cat::Empty,
                        7 => Cat::NullEntry,
                        8 => Cat::WrongCase,
                        _ => Cat::NonUtf8,
                    })
                    .collect(),
            )
        }
    }
}

fn instantiate_args(r: &mut Reader<'_>) -> InstantiateArgs {
    let name = match r.pick(10) {
        0..=3 => NameArg::Normal,
        4 => NameArg::Null,
        5 => NameArg::Empty,
        6 => NameArg::Percent,
        7 => NameArg::Long,
        8 => NameArg::NonUtf8,
        _ => NameArg::Newline,
    };
    let fmu_type = match r.pick(8) {
        0..=4 => FmuType::CoSimulation,
        5 => FmuType::ModelExchange,
        _ => FmuType::Other(r.u32()),
    };
    let guid = match r.pick(10) {
        0..=3 => GuidArg::Correct,
        4 => GuidArg::Null,
        5 => GuidArg::OtherFmu,
        6 => GuidArg::Empty,
        7 => GuidArg::Garbage,
        8 => GuidArg::Braceless,
        _ => GuidArg::Uppercase,
    };
    let resource = match r.pick(12) {
        0 | 1 => ResArg::Good,
        2 => ResArg::Null,
        3 => ResArg::GoodSlash,
        4 => ResArg::FileColon,
        5 => ResArg::Localhost,
        6 => ResArg::Http,
        7 => ResArg::BadEscape,
        8 => ResArg::NulEscape,
        9 => ResArg::Empty,
        10 => ResArg::NonUtf8,
        _ => ResArg::Relative,
    };
    let callbacks = match r.pick(8) {
        0..=3 => CbArg::Normal,
        4 => CbArg::NullStruct,
        5 => CbArg::NullLogger,
        6 => CbArg::WithMemory,
        _ => CbArg::WithEnv,
    };
    let flags = r.u8();
    InstantiateArgs {
        name,
        fmu_type,
        guid,
        resource,
        callbacks,
        visible: flags & 1 != 0,
        logging_on: flags & 2 != 0,
    }
}

fn call(r: &mut Reader<'_>) -> Call {
    match op_of(r.u8()) {
        Op::GetTypesPlatform => Call::GetTypesPlatform,
        Op::GetVersion => Call::GetVersion,
        Op::SetDebugLogging => {
            let inst = inst(r);
            let on = r.bool();
            Call::SetDebugLogging {
                inst,
                on,
                cats: cats(r),
            }
        }
        Op::Instantiate => {
            let slot = if r.one_in(4) { Inst::B } else { Inst::A };
            Call::Instantiate {
                slot,
                args: instantiate_args(r),
            }
        }
        Op::FreeInstance => Call::FreeInstance { inst: inst(r) },
        Op::SetupExperiment => {
            let inst = inst(r);
            let flags = r.u8();
            Call::SetupExperiment {
                inst,
                tolerance_defined: flags & 1 != 0,
                tolerance: r.real(),
                start: r.real(),
                stop_defined: flags & 2 != 0,
                stop: r.real(),
            }
        }
        Op::Enter => Call::EnterInitializationMode { inst: inst(r) },
        Op::Exit => Call::ExitInitializationMode { inst: inst(r) },
        Op::Terminate => Call::Terminate { inst: inst(r) },
        Op::Reset => Call::Reset { inst: inst(r) },
        Op::Get => {
            let inst = inst(r);
            let ty = ty(r);
            let n = r.pick(5);
            let vrs = (0..n).map(|_| vr(r)).collect();
            let nvr = count(r);
            let flags = r.u8();
            Call::Get {
                inst,
                ty,
                vrs,
                nvr,
                null_vr: matches!(flags % 16, 1 | 3),
                null_values: matches!(flags % 16, 2 | 3),
            }
        }
        Op::Set => {
            let inst = inst(r);
            let ty = ty(r);
            let n = r.pick(5);
            let mut vrs = Vec::new();
            let mut values = Vec::new();
            for _ in 0..n {
                vrs.push(vr(r));
                values.push(set_val(r, ty));
            }
            let nvr = count(r);
            let flags = r.u8();
            Call::Set {
                inst,
                ty,
                vrs,
                values,
                nvr,
                null_vr: matches!(flags % 16, 1 | 3),
                null_values: matches!(flags % 16, 2 | 3),
            }
        }
        Op::GetFmuState => Call::GetFmuState {
            inst: inst(r),
            slot: slot_arg(r),
        },
        Op::SetFmuState => Call::SetFmuState {
            inst: inst(r),
            state: state_ref(r),
        },
        Op::FreeFmuState => {
            let inst = inst(r);
            // Mostly a live state (freeing NULL is covered by the Holding(Null) cases).
            let slot = if r.one_in(4) {
                slot_arg(r)
            } else {
                SlotArg::Holding(StateRef::Live(r.u8()))
            };
            Call::FreeFmuState { inst, slot }
        }
        Op::SerializedSize => Call::SerializedFmuStateSize {
            inst: inst(r),
            state: state_ref(r),
            null_size: r.one_in(8),
        },
        Op::Serialize => {
            let inst = inst(r);
            let state = state_ref(r);
            let size = match r.pick(8) {
                0..=4 => SizeArg::Exact,
                5 => SizeArg::Delta(r.u8().max(1) as i8),
                6 => SizeArg::HugeNull,
                _ => SizeArg::Exact,
            };
            Call::SerializeFmuState {
                inst,
                state,
                size,
                null_bytes: r.one_in(8),
            }
        }
        Op::DeSerialize => Call::DeSerializeFmuState {
            inst: inst(r),
            bytes: bytes_arg(r),
            slot: slot_arg(r),
        },
        Op::DirectionalDerivative => Call::GetDirectionalDerivative { inst: inst(r) },
        Op::SetInputDerivatives => Call::SetRealInputDerivatives { inst: inst(r) },
        Op::GetOutputDerivatives => Call::GetRealOutputDerivatives { inst: inst(r) },
        Op::DoStep => {
            let inst = inst(r);
            let t = match r.pick(8) {
                0..=5 => TimeArg::Expected,
                6 => TimeArg::Rel(r.real()),
                _ => TimeArg::Abs(r.real()),
            };
            let h = match r.pick(8) {
                0..=3 => StepArg::Small(r.pick(8)),
                4 | 5 => StepArg::Val(r.real()),
                6 => StepArg::ToStop,
                _ => StepArg::PastStop(r.real()),
            };
            Call::DoStep {
                inst,
                t,
                h,
                no_set_prior: r.bool(),
            }
        }
        Op::CancelStep => Call::CancelStep { inst: inst(r) },
        Op::GetStatus => {
            let inst = inst(r);
            let which = match r.pick(5) {
                0 => StatusFn::Status,
                1 => StatusFn::Real,
                2 => StatusFn::Integer,
                3 => StatusFn::Boolean,
                _ => StatusFn::String,
            };
            let kind = match r.pick(8) {
                k @ 0..=4 => u32::from(k),
                5 => u32::MAX,
                6 => 2,
                _ => 3,
            };
            Call::GetStatus {
                inst,
                which,
                kind,
                null_value: r.one_in(8),
            }
        }
        Op::Init => Call::Init {
            inst: inst(r),
            stop: r.bool(),
        },
        Op::Check => Call::Check { inst: inst(r) },
        Op::Advance => Call::Advance {
            inst: inst(r),
            arg: r.u8(),
        },
        Op::Exchange => Call::Exchange {
            inst: inst(r),
            arg: r.u8(),
        },
        Op::Me => Call::Me {
            inst: inst(r),
            call: me_call(r),
        },
        Op::MeAdvance => Call::MeAdvance {
            inst: inst(r),
            arg: r.u8(),
        },
    }
}

fn nx_arg(r: &mut Reader<'_>) -> NxArg {
    match r.pick(10) {
        0..=5 => NxArg::Exact,
        6 => NxArg::Plus(r.u8()),
        7 => NxArg::Minus,
        8 => NxArg::Zero,
        _ => NxArg::HugeNull,
    }
}

pub(crate) fn time_arg(r: &mut Reader<'_>) -> TimeArg {
    match r.pick(8) {
        0..=3 => TimeArg::Expected,
        4 | 5 => TimeArg::Rel(r.real()),
        _ => TimeArg::Abs(r.real()),
    }
}

fn me_call(r: &mut Reader<'_>) -> MeCall {
    match r.pick(10) {
        0 => MeCall::SetTime(time_arg(r)),
        1 => {
            let nx = nx_arg(r);
            let values = match r.pick(4) {
                0 | 1 => StatesArg::Current,
                2 => StatesArg::Fill(r.real()),
                _ => {
                    let i = r.u8();
                    StatesArg::Poison(i, r.real())
                }
            };
            MeCall::SetContinuousStates {
                nx,
                values,
                null: r.one_in(8),
            }
        }
        2 => MeCall::GetDerivatives {
            nx: nx_arg(r),
            null: r.one_in(8),
        },
        3 => MeCall::GetEventIndicators {
            ni: nx_arg(r),
            null: r.one_in(8),
        },
        4 => MeCall::GetContinuousStates {
            nx: nx_arg(r),
            null: r.one_in(8),
        },
        5 => MeCall::GetNominals {
            nx: nx_arg(r),
            null: r.one_in(8),
        },
        6 => {
            let flags = r.u8();
            MeCall::CompletedIntegratorStep {
                no_set_prior: flags & 1 != 0,
                null_enter: flags & 0x0E == 2,
                null_terminate: flags & 0x0E == 4,
            }
        }
        7 => MeCall::EnterEventMode,
        8 => MeCall::NewDiscreteStates { null: r.one_in(8) },
        _ => MeCall::EnterContinuousTimeMode,
    }
}

// ---------------------------------------------------------------------------------------
// Encoding (canonical bytes of a call sequence)
// ---------------------------------------------------------------------------------------

/// Bytes that [`decode`] turns into `calls` (the first [`MAX_CALLS`] of them).
pub fn encode(calls: &[Call]) -> Vec<u8> {
    let mut w = Writer::default();
    for c in calls.iter().take(MAX_CALLS) {
        enc_call(&mut w, c);
    }
    w.out
}

fn enc_inst(w: &mut Writer, i: Inst) {
    w.u8(match i {
        Inst::A => 0,
        Inst::B => 6,
        Inst::Null => 7,
    });
}

fn enc_ty(w: &mut Writer, t: Ty) {
    w.u8(match t {
        Ty::Real => 0,
        Ty::Integer => 4,
        Ty::Boolean => 6,
        Ty::String => 7,
    });
}

fn enc_vr(w: &mut Writer, v: Vr) {
    match v {
        Vr::Var(b) if b < 0xF0 => w.u8(b),
        Vr::Var(b) => {
            // Decodes to the same variable index only modulo the table; keep it raw-free.
            w.u8(b % 0xF0);
        }
        Vr::Raw(x) => match RAW_VRS.iter().position(|&r| r == x) {
            Some(i) => w.u8(0xF1 + i as u8),
            None => {
                w.u8(0xF0);
                w.u32(x);
            }
        },
    }
}

fn enc_count(w: &mut Writer, c: Count) {
    match c {
        Count::Len => w.u8(0),
        Count::Zero => w.u8(6),
        Count::Prefix(n) => {
            w.u8(7);
            w.u8(n);
        }
        Count::HugeNull => w.u8(8),
        Count::Large => w.u8(9),
    }
}

fn enc_set_val(w: &mut Writer, v: SetVal) {
    match v {
        SetVal::Start => w.u8(0),
        SetVal::Min => w.u8(2),
        SetVal::Max => w.u8(3),
        SetVal::BelowMin => w.u8(4),
        SetVal::AboveMax => w.u8(5),
        SetVal::Real(x) => {
            w.u8(6);
            w.real(x);
        }
        SetVal::Int(x) => {
            w.u8(6);
            w.int(x);
        }
        SetVal::Str(b) => {
            w.u8(6);
            w.u8(b);
        }
    }
}

fn enc_state_ref(w: &mut Writer, s: StateRef) {
    match s {
        StateRef::Live(k) => {
            w.u8(0);
            w.u8(k);
        }
        StateRef::Null => w.u8(3),
        StateRef::Freed(k) => {
            w.u8(4);
            w.u8(k);
        }
        StateRef::Dummy => w.u8(5),
        StateRef::InstanceHandle(i) => {
            w.u8(6);
            enc_inst(w, i);
        }
    }
}

fn enc_slot_arg(w: &mut Writer, s: SlotArg) {
    match s {
        SlotArg::NullPtr => w.u8(0),
        SlotArg::Holding(StateRef::Null) => w.u8(1),
        SlotArg::Holding(r) => {
            w.u8(5);
            enc_state_ref(w, r);
        }
    }
}

fn enc_bytes_arg(w: &mut Writer, b: &BytesArg) {
    match b {
        BytesArg::Valid(k) => {
            w.u8(0);
            w.u8(*k);
        }
        BytesArg::Null => w.u8(4),
        BytesArg::Truncated(k, len) => {
            w.u8(5);
            w.u8(*k);
            w.u16(*len);
        }
        BytesArg::Flipped(k, pos, mask) => {
            w.u8(6);
            w.u8(*k);
            w.u16(*pos);
            w.u8((*mask).max(1));
        }
        BytesArg::OtherFmu(k) => {
            w.u8(7);
            w.u8(*k);
        }
        BytesArg::Extended(k) => {
            w.u8(8);
            w.u8(*k);
        }
        BytesArg::Random(v) => {
            w.u8(9);
            let v = &v[..v.len().min(63)];
            w.u8(v.len() as u8);
            for &b in v {
                w.u8(b);
            }
        }
    }
}

fn enc_cats(w: &mut Writer, c: &Cats) {
    match c {
        Cats::All => w.u8(0),
        Cats::NullArray { huge } => {
            w.u8(3);
            w.bool(*huge);
        }
        Cats::List(list) => {
            let list = if list.is_empty() {
                &[Cat::Known(0)][..]
            } else {
                &list[..list.len().min(4)]
            };
            w.u8(4);
            w.u8(list.len() as u8 - 1);
            for c in list {
                match c {
                    Cat::Known(k) => {
                        w.u8(0);
                        w.u8(*k);
                    }
                    Cat::Unknown => w.u8(5),
                    Cat::Empty => w.u8(6),
                    Cat::NullEntry => w.u8(7),
                    Cat::WrongCase => w.u8(8),
                    Cat::NonUtf8 => w.u8(9),
                }
            }
        }
    }
}

fn enc_instantiate_args(w: &mut Writer, a: &InstantiateArgs) {
    w.u8(match a.name {
        NameArg::Normal => 0,
        NameArg::Null => 4,
        NameArg::Empty => 5,
        NameArg::Percent => 6,
        NameArg::Long => 7,
        NameArg::NonUtf8 => 8,
        NameArg::Newline => 9,
    });
    match a.fmu_type {
        FmuType::CoSimulation => w.u8(0),
        FmuType::ModelExchange => w.u8(5),
        FmuType::Other(x) => {
            w.u8(6);
            w.u32(x);
        }
    }
    w.u8(match a.guid {
        GuidArg::Correct => 0,
        GuidArg::Null => 4,
        GuidArg::OtherFmu => 5,
        GuidArg::Empty => 6,
        GuidArg::Garbage => 7,
        GuidArg::Braceless => 8,
        GuidArg::Uppercase => 9,
    });
    w.u8(match a.resource {
        ResArg::Good => 0,
        ResArg::Null => 2,
        ResArg::GoodSlash => 3,
        ResArg::FileColon => 4,
        ResArg::Localhost => 5,
        ResArg::Http => 6,
        ResArg::BadEscape => 7,
        ResArg::NulEscape => 8,
        ResArg::Empty => 9,
        ResArg::NonUtf8 => 10,
        ResArg::Relative => 11,
    });
    w.u8(match a.callbacks {
        CbArg::Normal => 0,
        CbArg::NullStruct => 4,
        CbArg::NullLogger => 5,
        CbArg::WithMemory => 6,
        CbArg::WithEnv => 7,
    });
    w.u8(u8::from(a.visible) | (u8::from(a.logging_on) << 1));
}

fn enc_call(w: &mut Writer, c: &Call) {
    let op = |w: &mut Writer, op: Op| w.u8(byte_of(op));
    match c {
        Call::GetTypesPlatform => op(w, Op::GetTypesPlatform),
        Call::GetVersion => op(w, Op::GetVersion),
        Call::SetDebugLogging { inst, on, cats } => {
            op(w, Op::SetDebugLogging);
            enc_inst(w, *inst);
            w.bool(*on);
            enc_cats(w, cats);
        }
        Call::Instantiate { slot, args } => {
            op(w, Op::Instantiate);
            w.one_in(*slot == Inst::B);
            enc_instantiate_args(w, args);
        }
        Call::FreeInstance { inst } => {
            op(w, Op::FreeInstance);
            enc_inst(w, *inst);
        }
        Call::SetupExperiment {
            inst,
            tolerance_defined,
            tolerance,
            start,
            stop_defined,
            stop,
        } => {
            op(w, Op::SetupExperiment);
            enc_inst(w, *inst);
            w.u8(u8::from(*tolerance_defined) | (u8::from(*stop_defined) << 1));
            w.real(*tolerance);
            w.real(*start);
            w.real(*stop);
        }
        Call::EnterInitializationMode { inst } => {
            op(w, Op::Enter);
            enc_inst(w, *inst);
        }
        Call::ExitInitializationMode { inst } => {
            op(w, Op::Exit);
            enc_inst(w, *inst);
        }
        Call::Terminate { inst } => {
            op(w, Op::Terminate);
            enc_inst(w, *inst);
        }
        Call::Reset { inst } => {
            op(w, Op::Reset);
            enc_inst(w, *inst);
        }
        Call::Get {
            inst,
            ty,
            vrs,
            nvr,
            null_vr,
            null_values,
        } => {
            op(w, Op::Get);
            enc_inst(w, *inst);
            enc_ty(w, *ty);
            let vrs = &vrs[..vrs.len().min(4)];
            w.u8(vrs.len() as u8);
            for v in vrs {
                enc_vr(w, *v);
            }
            enc_count(w, *nvr);
            w.u8(null_flags(*null_vr, *null_values));
        }
        Call::Set {
            inst,
            ty,
            vrs,
            values,
            nvr,
            null_vr,
            null_values,
        } => {
            op(w, Op::Set);
            enc_inst(w, *inst);
            enc_ty(w, *ty);
            let n = vrs.len().min(values.len()).min(4);
            w.u8(n as u8);
            for (v, x) in vrs.iter().zip(values).take(n) {
                enc_vr(w, *v);
                enc_set_val(w, *x);
            }
            enc_count(w, *nvr);
            w.u8(null_flags(*null_vr, *null_values));
        }
        Call::GetFmuState { inst, slot } => {
            op(w, Op::GetFmuState);
            enc_inst(w, *inst);
            enc_slot_arg(w, *slot);
        }
        Call::SetFmuState { inst, state } => {
            op(w, Op::SetFmuState);
            enc_inst(w, *inst);
            enc_state_ref(w, *state);
        }
        Call::FreeFmuState { inst, slot } => {
            op(w, Op::FreeFmuState);
            enc_inst(w, *inst);
            match slot {
                SlotArg::Holding(StateRef::Live(k)) => {
                    w.u8(1);
                    w.u8(*k);
                }
                other => {
                    w.u8(0);
                    enc_slot_arg(w, *other);
                }
            }
        }
        Call::SerializedFmuStateSize {
            inst,
            state,
            null_size,
        } => {
            op(w, Op::SerializedSize);
            enc_inst(w, *inst);
            enc_state_ref(w, *state);
            w.one_in(*null_size);
        }
        Call::SerializeFmuState {
            inst,
            state,
            size,
            null_bytes,
        } => {
            op(w, Op::Serialize);
            enc_inst(w, *inst);
            enc_state_ref(w, *state);
            match size {
                SizeArg::Exact => w.u8(0),
                SizeArg::Delta(d) => {
                    w.u8(5);
                    w.u8((*d as u8).max(1));
                }
                SizeArg::HugeNull => w.u8(6),
            }
            w.one_in(*null_bytes);
        }
        Call::DeSerializeFmuState { inst, bytes, slot } => {
            op(w, Op::DeSerialize);
            enc_inst(w, *inst);
            enc_bytes_arg(w, bytes);
            enc_slot_arg(w, *slot);
        }
        Call::GetDirectionalDerivative { inst } => {
            op(w, Op::DirectionalDerivative);
            enc_inst(w, *inst);
        }
        Call::SetRealInputDerivatives { inst } => {
            op(w, Op::SetInputDerivatives);
            enc_inst(w, *inst);
        }
        Call::GetRealOutputDerivatives { inst } => {
            op(w, Op::GetOutputDerivatives);
            enc_inst(w, *inst);
        }
        Call::DoStep {
            inst,
            t,
            h,
            no_set_prior,
        } => {
            op(w, Op::DoStep);
            enc_inst(w, *inst);
            match t {
                TimeArg::Expected => w.u8(0),
                TimeArg::Rel(x) => {
                    w.u8(6);
                    w.real(*x);
                }
                TimeArg::Abs(x) => {
                    w.u8(7);
                    w.real(*x);
                }
            }
            match h {
                StepArg::Small(k) => {
                    w.u8(0);
                    w.u8(k % 8);
                }
                StepArg::Val(x) => {
                    w.u8(4);
                    w.real(*x);
                }
                StepArg::ToStop => w.u8(6),
                StepArg::PastStop(x) => {
                    w.u8(7);
                    w.real(*x);
                }
            }
            w.bool(*no_set_prior);
        }
        Call::CancelStep { inst } => {
            op(w, Op::CancelStep);
            enc_inst(w, *inst);
        }
        Call::GetStatus {
            inst,
            which,
            kind,
            null_value,
        } => {
            op(w, Op::GetStatus);
            enc_inst(w, *inst);
            w.u8(match which {
                StatusFn::Status => 0,
                StatusFn::Real => 1,
                StatusFn::Integer => 2,
                StatusFn::Boolean => 3,
                StatusFn::String => 4,
            });
            w.u8(match *kind {
                k @ 0..=4 => k as u8,
                _ => 5,
            });
            w.one_in(*null_value);
        }
        Call::Init { inst, stop } => {
            op(w, Op::Init);
            enc_inst(w, *inst);
            w.bool(*stop);
        }
        Call::Check { inst } => {
            op(w, Op::Check);
            enc_inst(w, *inst);
        }
        Call::Advance { inst, arg } => {
            op(w, Op::Advance);
            enc_inst(w, *inst);
            w.u8(*arg);
        }
        Call::Exchange { inst, arg } => {
            op(w, Op::Exchange);
            enc_inst(w, *inst);
            w.u8(*arg);
        }
        Call::Me { inst, call } => {
            op(w, Op::Me);
            enc_inst(w, *inst);
            enc_me_call(w, call);
        }
        Call::MeAdvance { inst, arg } => {
            op(w, Op::MeAdvance);
            enc_inst(w, *inst);
            w.u8(*arg);
        }
    }
}

fn enc_nx(w: &mut Writer, n: NxArg) {
    match n {
        NxArg::Exact => w.u8(0),
        NxArg::Plus(k) => {
            w.u8(6);
            w.u8(k);
        }
        NxArg::Minus => w.u8(7),
        NxArg::Zero => w.u8(8),
        NxArg::HugeNull => w.u8(9),
    }
}

fn enc_time(w: &mut Writer, t: TimeArg) {
    match t {
        TimeArg::Expected => w.u8(0),
        TimeArg::Rel(x) => {
            w.u8(4);
            w.real(x);
        }
        TimeArg::Abs(x) => {
            w.u8(6);
            w.real(x);
        }
    }
}

fn enc_me_call(w: &mut Writer, c: &MeCall) {
    match *c {
        MeCall::SetTime(t) => {
            w.u8(0);
            enc_time(w, t);
        }
        MeCall::SetContinuousStates { nx, values, null } => {
            w.u8(1);
            enc_nx(w, nx);
            match values {
                StatesArg::Current => w.u8(0),
                StatesArg::Fill(x) => {
                    w.u8(2);
                    w.real(x);
                }
                StatesArg::Poison(i, x) => {
                    w.u8(3);
                    w.u8(i);
                    w.real(x);
                }
            }
            w.one_in(null);
        }
        MeCall::GetDerivatives { nx, null } => {
            w.u8(2);
            enc_nx(w, nx);
            w.one_in(null);
        }
        MeCall::GetEventIndicators { ni, null } => {
            w.u8(3);
            enc_nx(w, ni);
            w.one_in(null);
        }
        MeCall::GetContinuousStates { nx, null } => {
            w.u8(4);
            enc_nx(w, nx);
            w.one_in(null);
        }
        MeCall::GetNominals { nx, null } => {
            w.u8(5);
            enc_nx(w, nx);
            w.one_in(null);
        }
        MeCall::CompletedIntegratorStep {
            no_set_prior,
            null_enter,
            null_terminate,
        } => {
            w.u8(6);
            // Canonical: at most one of the two NULLs (the decoder's flags).
            let nulls = if null_enter {
                2
            } else if null_terminate {
                4
            } else {
                0
            };
            w.u8(u8::from(no_set_prior) | nulls);
        }
        MeCall::EnterEventMode => w.u8(7),
        MeCall::NewDiscreteStates { null } => {
            w.u8(8);
            w.one_in(null);
        }
        MeCall::EnterContinuousTimeMode => w.u8(9),
    }
}

fn null_flags(null_vr: bool, null_values: bool) -> u8 {
    match (null_vr, null_values) {
        (true, true) => 3,
        (true, false) => 1,
        (false, true) => 2,
        (false, false) => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tiny deterministic generator (xorshift) for the round-trip test.
    fn bytes(seed: u64, n: usize) -> Vec<u8> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x as u8
            })
            .collect()
    }

    #[test]
    fn every_op_is_reachable_and_encoded_canonically() {
        for (op, _) in OPS {
            assert_eq!(op_of(byte_of(op)), op);
        }
    }

    #[test]
    fn decode_encode_round_trip() {
        for seed in 0..2000 {
            let data = bytes(seed, (seed % 700) as usize);
            let calls = decode(&data);
            let again = decode(&encode(&calls));
            // Debug compares NaN payload-insensitively but exactly otherwise.
            assert_eq!(format!("{calls:?}"), format!("{again:?}"), "seed {seed}");
        }
    }
}
