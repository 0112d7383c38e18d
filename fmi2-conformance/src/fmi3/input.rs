//! The FMI 3.0 calls and their arguments, and their generator: a total decoder from bytes
//! ([`decode`]: any byte string is a sequence of at most [`MAX_CALLS`] calls), shared by the
//! proptest tests and the libFuzzer targets, as for FMI 2.0 ([`crate::input`], whose byte
//! reader, value pools and symbolic arguments it reuses: [`Inst`], [`Vr`], [`StateRef`],
//! [`SlotArg`], [`SizeArg`], [`BytesArg`], [`TimeArg`], [`StepArg`], [`Cats`]).

use crate::input::{
    self, BytesArg, Cats, Inst, Reader, SizeArg, SlotArg, StateRef, StepArg, TimeArg, Vr,
};

/// The most calls one input decodes to.
pub const MAX_CALLS: usize = 64;

/// The variable types of the FMI 3.0 Get/Set functions. The FMUs have Float64, Int32,
/// Int64 (enumerations) and Boolean variables; the others exist to be refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Float64,
    Int32,
    /// Enumerations (FMI 3.0 accesses them with `fmi3GetInt64`/`fmi3SetInt64`).
    Int64,
    Boolean,
    String,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    UInt32,
    UInt64,
    Binary,
}

/// The counts of a Get/Set call: `nValueReferences` and `nValues`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Count {
    /// Both the number of value references given (scalars: one value each).
    Len,
    /// Both 0 with NULL arrays.
    Zero,
    /// `nValues` one more than `nValueReferences` (the values array that long).
    ValuesMismatch,
    /// `nValueReferences` = `usize::MAX` with NULL arrays.
    HugeNull,
}

/// A value of a Set call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SetVal {
    /// The variable's start value (0 / false if it has none).
    Start,
    /// Its `min`; for a Float64 a very negative value if unbounded.
    Min,
    Max,
    BelowMin,
    AboveMax,
    Real(f64),
    Int(i64),
}

/// `fmi3InstantiateXXX`'s `instantiationToken`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TokenArg {
    Good,
    /// Another FMU's (a GUID that is not this one's).
    Wrong,
    Null,
    Empty,
}

/// `instanceName`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NameArg {
    /// `"inst0"` / `"inst1"` by slot.
    Normal,
    Null,
    Empty,
    /// White space only.
    Blank,
    /// With printf directives (FMI 3.0's logger takes no format string: passed as is).
    Percent,
}

/// Which `fmi3InstantiateXXX`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    CoSimulation {
        /// `eventModeUsed` (the FMUs have no Event Mode in CS: must be refused).
        event_mode_used: bool,
        /// `earlyReturnAllowed` (the FMUs never return early).
        early_return_allowed: bool,
        /// `nRequiredIntermediateVariables`: 0, or 1 with a NULL array (`true`).
        intermediate_null: bool,
    },
    ModelExchange,
    /// `fmi3InstantiateScheduledExecution`: not supported, returns NULL.
    ScheduledExecution,
}

/// The arguments of an instantiation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InstantiateArgs {
    pub kind: Kind,
    pub token: TokenArg,
    pub name: NameArg,
    /// A `resourcePath` (`file:///tmp/`) or NULL.
    pub resource: bool,
    pub logging_on: bool,
    /// A NULL `logMessage` (FMI 3.0 then logs nothing).
    pub null_logger: bool,
}

impl InstantiateArgs {
    /// A normal instantiation of `kind`, logging on.
    pub const fn normal(kind: Kind) -> InstantiateArgs {
        InstantiateArgs {
            kind,
            token: TokenArg::Good,
            name: NameArg::Normal,
            resource: false,
            logging_on: true,
            null_logger: false,
        }
    }

    /// A normal Co-Simulation instantiation.
    pub const CS: InstantiateArgs = InstantiateArgs::normal(Kind::CoSimulation {
        event_mode_used: false,
        early_return_allowed: false,
        intermediate_null: false,
    });

    /// A normal Model Exchange instantiation.
    pub const ME: InstantiateArgs = InstantiateArgs::normal(Kind::ModelExchange);
}

/// A length argument of the Model Exchange vector functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NArg {
    /// The number of continuous states (event indicators: 0).
    Exact,
    /// That plus a non-zero delta (clamped at 0).
    Delta(i8),
    /// Exact with a NULL array.
    NullExact,
    Zero,
}

/// The values given to `fmi3SetContinuousStates`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StatesArg {
    /// The values the FMU last returned from `fmi3GetContinuousStates` (its start values
    /// before that), each scaled by `1 + f`.
    Scaled(f64),
    /// Every element this value (NaN, ∞, huge, …).
    All(f64),
}

/// The Model Exchange vector getters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VecFn {
    Derivatives,
    EventIndicators,
    ContinuousStates,
    Nominals,
}

/// The `fmi3EnterInitializationMode` time arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitArgs {
    /// `toleranceDefined`, `tolerance`.
    pub tolerance: Option<f64>,
    pub start: f64,
    /// `stopTimeDefined`, `stopTime` (absolute).
    pub stop: Option<f64>,
}

impl InitArgs {
    /// Start 0, no stop time, no tolerance.
    pub const OPEN: InitArgs = InitArgs {
        tolerance: None,
        start: 0.0,
        stop: None,
    };
}

/// The functions of features the FMUs do not declare (clocks, configuration mode, intervals,
/// shifts, `fmi3EvaluateDiscreteStates`, `fmi3EnterStepMode`, variable dependencies,
/// adjoint and output derivatives): each must be refused with `fmi3Error` and a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unsupported {
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetClock,
    SetClock,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    EvaluateDiscreteStates,
    EnterStepMode,
    GetAdjointDerivative,
}

impl Unsupported {
    /// Every one, in decoder order.
    pub const ALL: [Unsupported; 15] = [
        Unsupported::EnterConfigurationMode,
        Unsupported::ExitConfigurationMode,
        Unsupported::GetClock,
        Unsupported::SetClock,
        Unsupported::GetIntervalDecimal,
        Unsupported::GetIntervalFraction,
        Unsupported::GetShiftDecimal,
        Unsupported::GetShiftFraction,
        Unsupported::SetIntervalDecimal,
        Unsupported::SetIntervalFraction,
        Unsupported::SetShiftDecimal,
        Unsupported::SetShiftFraction,
        Unsupported::EvaluateDiscreteStates,
        Unsupported::EnterStepMode,
        Unsupported::GetAdjointDerivative,
    ];
}

/// One FMI 3.0 call (or the health check).
#[derive(Debug, Clone, PartialEq)]
pub enum Call {
    /// `fmi3InstantiateXXX` into a slot (a live instance there is freed first).
    Instantiate {
        slot: Inst,
        args: InstantiateArgs,
    },
    FreeInstance {
        inst: Inst,
    },
    SetDebugLogging {
        inst: Inst,
        on: bool,
        cats: Cats,
    },
    EnterInitializationMode {
        inst: Inst,
        args: InitArgs,
    },
    ExitInitializationMode {
        inst: Inst,
    },
    EnterEventMode {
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
        count: Count,
    },
    Set {
        inst: Inst,
        ty: Ty,
        pairs: Vec<(Vr, SetVal)>,
        count: Count,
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
    /// `fmi3SerializeFMUState`; a successful one adds the bytes to the run's pool.
    SerializeFmuState {
        inst: Inst,
        state: StateRef,
        size: SizeArg,
    },
    DeserializeFmuState {
        inst: Inst,
        bytes: BytesArg,
        null_out: bool,
    },
    DoStep {
        inst: Inst,
        t: TimeArg,
        h: StepArg,
        no_set_prior: bool,
        /// NULL out-pointers (`eventHandlingNeeded`, …).
        null_outs: bool,
    },
    UpdateDiscreteStates {
        inst: Inst,
        null_outs: bool,
    },
    EnterContinuousTimeMode {
        inst: Inst,
    },
    CompletedIntegratorStep {
        inst: Inst,
        null_outs: bool,
    },
    SetTime {
        inst: Inst,
        t: TimeArg,
    },
    SetContinuousStates {
        inst: Inst,
        x: StatesArg,
        n: NArg,
    },
    GetVec {
        inst: Inst,
        which: VecFn,
        n: NArg,
    },
    /// `fmi3GetNumberOfContinuousStates` (`states`) or `…EventIndicators`.
    GetNumber {
        inst: Inst,
        states: bool,
        null_out: bool,
    },
    /// `fmi3GetDirectionalDerivative` with one unknown and one known (the first output and
    /// input of the table), or with NULL arrays.
    GetDirectionalDerivative {
        inst: Inst,
        null_arrays: bool,
    },
    /// `fmi3GetOutputDerivatives` of order 1 of the first output.
    GetOutputDerivatives {
        inst: Inst,
    },
    Unsupported {
        inst: Inst,
        which: Unsupported,
    },
    /// Health check (not an FMI call): `fmi3Reset` (must be OK), then a normal run
    /// whose outputs must equal a fresh instance's bit for bit.
    Check {
        inst: Inst,
    },
    /// A master's next call for the instance's state, resolved by the driver (so random
    /// sequences get deep): Instantiated → `fmi3EnterInitializationMode`; Initialization
    /// Mode → `fmi3ExitInitializationMode`; Step Mode → `fmi3DoStep` of 1 ms at the expected
    /// point; Event Mode → `fmi3UpdateDiscreteStates`, then `fmi3EnterContinuousTimeMode`
    /// once no update is needed; Continuous-Time Mode → `fmi3SetTime` 1 ms on and
    /// `fmi3CompletedIntegratorStep`, every `k`-th time `fmi3EnterEventMode`; Terminated or
    /// after an Error → `fmi3Reset`.
    Advance {
        inst: Inst,
        k: u8,
    },
}

/// The call sequence that `data` encodes (at most [`MAX_CALLS`]; total: any bytes decode).
pub fn decode(data: &[u8]) -> Vec<Call> {
    let mut r = Reader::new(data);
    let mut calls = Vec::new();
    while !r.done() && calls.len() < MAX_CALLS {
        calls.push(call(&mut r));
    }
    calls
}

fn ty(r: &mut Reader<'_>) -> Ty {
    match r.pick(16) {
        0..=4 => Ty::Float64,
        5 | 6 => Ty::Int32,
        7 | 8 => Ty::Int64,
        9 | 10 => Ty::Boolean,
        11 => Ty::String,
        12 => [Ty::Float32, Ty::Int8, Ty::UInt8][usize::from(r.pick(3))],
        13 => [Ty::Int16, Ty::UInt16][usize::from(r.pick(2))],
        14 => [Ty::UInt32, Ty::UInt64][usize::from(r.pick(2))],
        _ => Ty::Binary,
    }
}

/// A value reference: mostly the table's, sometimes the independent variable `time`
/// ([`crate::fmi3::TIME_VR`]) or a raw one.
fn vr(r: &mut Reader<'_>) -> Vr {
    if r.one_in(12) {
        Vr::Raw(super::TIME_VR)
    } else {
        input::vr(r)
    }
}

fn count(r: &mut Reader<'_>) -> Count {
    match r.pick(12) {
        0..=8 => Count::Len,
        9 => Count::Zero,
        10 => Count::ValuesMismatch,
        _ => Count::HugeNull,
    }
}

fn set_val(r: &mut Reader<'_>) -> SetVal {
    match r.pick(10) {
        0 | 1 => SetVal::Start,
        2 => SetVal::Min,
        3 => SetVal::Max,
        4 => SetVal::BelowMin,
        5 => SetVal::AboveMax,
        6 | 7 => SetVal::Real(r.real()),
        _ => {
            if r.one_in(4) {
                SetVal::Int(r.u64() as i64)
            } else {
                SetVal::Int(i64::from(r.int()))
            }
        }
    }
}

fn token(r: &mut Reader<'_>) -> TokenArg {
    match r.pick(12) {
        0..=8 => TokenArg::Good,
        9 => TokenArg::Wrong,
        10 => TokenArg::Null,
        _ => TokenArg::Empty,
    }
}

fn name(r: &mut Reader<'_>) -> NameArg {
    match r.pick(12) {
        0..=7 => NameArg::Normal,
        8 => NameArg::Null,
        9 => NameArg::Empty,
        10 => NameArg::Blank,
        _ => NameArg::Percent,
    }
}

fn instantiate_args(r: &mut Reader<'_>) -> InstantiateArgs {
    let kind = match r.pick(16) {
        0..=8 => {
            let odd = r.one_in(3);
            Kind::CoSimulation {
                event_mode_used: odd && r.one_in(2),
                early_return_allowed: odd && r.one_in(2),
                intermediate_null: odd && r.one_in(2),
            }
        }
        9..=14 => Kind::ModelExchange,
        _ => Kind::ScheduledExecution,
    };
    let odd = r.one_in(3);
    InstantiateArgs {
        kind,
        token: if odd { token(r) } else { TokenArg::Good },
        name: if odd { name(r) } else { NameArg::Normal },
        resource: r.bool(),
        logging_on: !r.one_in(4),
        null_logger: odd && r.one_in(4),
    }
}

fn step_arg(r: &mut Reader<'_>) -> StepArg {
    match r.pick(12) {
        0..=6 => StepArg::Small(r.pick(8)),
        7 | 8 => StepArg::Val(r.real()),
        9 => StepArg::ToStop,
        _ => StepArg::PastStop(r.real()),
    }
}

fn n_arg(r: &mut Reader<'_>) -> NArg {
    match r.pick(10) {
        0..=6 => NArg::Exact,
        7 => NArg::Delta((r.u8() as i8).max(1)),
        8 => NArg::NullExact,
        _ => NArg::Zero,
    }
}

fn init_args(r: &mut Reader<'_>) -> InitArgs {
    if !r.one_in(3) {
        return InitArgs {
            stop: r.bool().then_some(1.0),
            ..InitArgs::OPEN
        };
    }
    let start = if r.bool() { 0.0 } else { r.real() };
    InitArgs {
        tolerance: r.bool().then(|| r.real()),
        start,
        stop: r.bool().then(|| start + r.real()),
    }
}

fn call(r: &mut Reader<'_>) -> Call {
    let inst = input::inst(r);
    match r.pick(56) {
        0 => Call::Instantiate {
            slot: input::inst(r),
            args: instantiate_args(r),
        },
        1 => Call::FreeInstance { inst },
        2 => Call::SetDebugLogging {
            inst,
            on: r.bool(),
            cats: input::cats(r),
        },
        3 | 4 => Call::EnterInitializationMode {
            inst,
            args: init_args(r),
        },
        5 | 6 => Call::ExitInitializationMode { inst },
        7 => Call::EnterEventMode { inst },
        8 => Call::Terminate { inst },
        9 => Call::Reset { inst },
        10..=12 => {
            let ty = ty(r);
            let n = r.pick(4) + 1;
            Call::Get {
                inst,
                ty,
                vrs: (0..n).map(|_| vr(r)).collect(),
                count: count(r),
            }
        }
        13..=16 => {
            let ty = ty(r);
            let n = r.pick(3) + 1;
            Call::Set {
                inst,
                ty,
                pairs: (0..n).map(|_| (vr(r), set_val(r))).collect(),
                count: count(r),
            }
        }
        17 => Call::GetFmuState {
            inst,
            slot: input::slot_arg(r),
        },
        18 => Call::SetFmuState {
            inst,
            state: input::state_ref(r),
        },
        19 => Call::FreeFmuState {
            inst,
            slot: input::slot_arg(r),
        },
        20 => Call::SerializedFmuStateSize {
            inst,
            state: input::state_ref(r),
            null_size: r.one_in(6),
        },
        21 => Call::SerializeFmuState {
            inst,
            state: input::state_ref(r),
            size: match r.pick(6) {
                0..=3 => SizeArg::Exact,
                4 => SizeArg::Delta((r.u8() as i8).max(1).wrapping_mul(if r.bool() {
                    -1
                } else {
                    1
                })),
                _ => SizeArg::HugeNull,
            },
        },
        22 => Call::DeserializeFmuState {
            inst,
            bytes: input::bytes_arg(r),
            null_out: r.one_in(8),
        },
        23..=28 => Call::DoStep {
            inst,
            t: input::time_arg(r),
            h: step_arg(r),
            no_set_prior: r.bool(),
            null_outs: r.one_in(10),
        },
        29 => Call::UpdateDiscreteStates {
            inst,
            null_outs: r.one_in(8),
        },
        30 => Call::EnterContinuousTimeMode { inst },
        31 => Call::CompletedIntegratorStep {
            inst,
            null_outs: r.one_in(8),
        },
        32 => Call::SetTime {
            inst,
            t: input::time_arg(r),
        },
        33 => Call::SetContinuousStates {
            inst,
            x: if r.one_in(3) {
                StatesArg::All(r.real())
            } else {
                StatesArg::Scaled(if r.bool() { 0.0 } else { r.real() * 1e-3 })
            },
            n: n_arg(r),
        },
        34 => Call::GetVec {
            inst,
            which: [
                VecFn::Derivatives,
                VecFn::EventIndicators,
                VecFn::ContinuousStates,
                VecFn::Nominals,
            ][usize::from(r.pick(4))],
            n: n_arg(r),
        },
        35 => Call::GetNumber {
            inst,
            states: r.bool(),
            null_out: r.one_in(6),
        },
        36 => {
            if r.bool() {
                Call::GetDirectionalDerivative {
                    inst,
                    null_arrays: r.one_in(3),
                }
            } else {
                Call::GetOutputDerivatives { inst }
            }
        }
        37 => Call::Unsupported {
            inst,
            which: Unsupported::ALL[usize::from(r.u8()) % Unsupported::ALL.len()],
        },
        38 => Call::Check { inst },
        39 => Call::Instantiate {
            slot: input::inst(r),
            args: if r.bool() {
                InstantiateArgs::ME
            } else {
                InstantiateArgs::CS
            },
        },
        _ => Call::Advance {
            inst,
            k: r.pick(4) + 1,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_bytes_decode() {
        assert!(decode(&[]).is_empty());
        let mut x = 0x1234_5678_u32;
        for len in [1, 7, 100, 1000, 5000] {
            let data: Vec<u8> = (0..len)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    x as u8
                })
                .collect();
            let calls = decode(&data);
            assert!(!calls.is_empty() && calls.len() <= MAX_CALLS);
        }
    }
}
