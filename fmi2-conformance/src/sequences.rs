//! Hand-written regression sequences covering each rule of the oracle, for any FMU (they
//! pick their variables from its table). The FMU test crates run them, add model-specific
//! ones, and write them as the fuzz seed corpus.

use model_description::{BaseType, Causality, ModelInfo, VarType, Variable};

use crate::input::{
    BytesArg, Call, Cat, Cats, CbArg, Count, FmuType, GuidArg, Inst, InstantiateArgs, MeCall,
    NameArg, NxArg, ResArg, SetVal, SizeArg, SlotArg, StateRef, StatesArg, StatusFn, StepArg,
    TimeArg, Ty, Vr,
};

const A: Inst = Inst::A;
const B: Inst = Inst::B;

fn find(info: &ModelInfo, pred: impl Fn(&Variable) -> bool) -> u32 {
    info.variables
        .iter()
        .find(|v| pred(v))
        .map_or(0, |v| v.value_reference)
}

/// The variables the sequences use.
#[derive(Debug, Clone, Copy)]
pub struct Picks {
    /// A Real input.
    pub input: u32,
    /// A Real parameter with `min = 0`.
    pub parameter: u32,
    /// A Real output.
    pub output: u32,
}

impl Picks {
    pub fn of(info: &ModelInfo) -> Picks {
        let real = |v: &Variable| v.ty.base_type() == BaseType::Real;
        Picks {
            input: find(info, |v| real(v) && v.causality == Causality::Input),
            parameter: find(info, |v| {
                real(v)
                    && v.causality == Causality::Parameter
                    && matches!(v.ty, model_description::VarType::Real { min: Some(m), .. } if m == 0.0)
            }),
            output: find(info, |v| real(v) && v.causality == Causality::Output),
        }
    }
}

/// A Get of `vrs` (Real unless `ty`) on slot A with everything normal.
pub fn get(ty: Ty, vrs: &[u32]) -> Call {
    Call::Get {
        inst: A,
        ty,
        vrs: vrs.iter().map(|&v| Vr::Raw(v)).collect(),
        nvr: Count::Len,
        null_vr: false,
        null_values: false,
    }
}

/// A SetReal of `(vr, value)` pairs on `inst`.
pub fn set_real(inst: Inst, pairs: &[(u32, f64)]) -> Call {
    Call::Set {
        inst,
        ty: Ty::Real,
        vrs: pairs.iter().map(|p| Vr::Raw(p.0)).collect(),
        values: pairs.iter().map(|p| SetVal::Real(p.1)).collect(),
        nvr: Count::Len,
        null_vr: false,
        null_values: false,
    }
}

/// A SetInteger of `(vr, value)` pairs on slot A.
pub fn set_int(pairs: &[(u32, i32)]) -> Call {
    Call::Set {
        inst: A,
        ty: Ty::Integer,
        vrs: pairs.iter().map(|p| Vr::Raw(p.0)).collect(),
        values: pairs.iter().map(|p| SetVal::Int(p.1)).collect(),
        nvr: Count::Len,
        null_vr: false,
        null_values: false,
    }
}

/// A DoStep on `inst` from the expected point.
pub fn step(inst: Inst, h: f64) -> Call {
    Call::DoStep {
        inst,
        t: TimeArg::Expected,
        h: StepArg::Val(h),
        no_set_prior: false,
    }
}

/// Initialization with stop time 1 (`stop`) or none.
pub fn init(inst: Inst, stop: bool) -> Call {
    Call::Init { inst, stop }
}

pub fn reset(inst: Inst) -> Call {
    Call::Reset { inst }
}

pub fn check(inst: Inst) -> Call {
    Call::Check { inst }
}

/// A `fmi2Get*Status(A, kind)` of the status function `which`, with a value pointer.
pub fn status(which: StatusFn, kind: u32) -> Call {
    Call::GetStatus {
        inst: A,
        which,
        kind,
        null_value: false,
    }
}

fn instantiate(slot: Inst, f: impl FnOnce(&mut InstantiateArgs)) -> Call {
    let mut args = InstantiateArgs::NORMAL;
    f(&mut args);
    Call::Instantiate { slot, args }
}

/// `fmi2SetDebugLogging(inst, on, cats)`.
pub fn debug(inst: Inst, cats: Cats) -> Call {
    Call::SetDebugLogging {
        inst,
        on: true,
        cats,
    }
}

/// Whether `v` is a time stamp: a Real with unit `s` (a communication point travelling with
/// other values).
fn is_stamp(v: &Variable) -> bool {
    matches!(
        v.ty,
        VarType::Real {
            unit: Some("s"),
            ..
        }
    )
}

/// The Real variables of `info` with causality `c`.
fn reals(info: &ModelInfo, c: Causality) -> impl Iterator<Item = &Variable> {
    info.variables
        .iter()
        .filter(move |v| v.causality == c && v.ty.base_type() == BaseType::Real)
}

/// A master's set of every Real input at the communication point `k` (time `k h`) on slot A:
/// the `j`-th input its start value plus `±1e-3 (j + 1) (k + 1)` (alternating sign), a time
/// stamp (unit `s`) the point `k h` itself (the stamp of values computed there). One
/// `fmi2SetReal` per four inputs (what a [`Call`] encodes).
pub fn set_inputs(info: &ModelInfo, k: usize, h: f64) -> Vec<Call> {
    let pairs: Vec<(u32, f64)> = reals(info, Causality::Input)
        .enumerate()
        .map(|(j, v)| {
            let x = if is_stamp(v) {
                k as f64 * h
            } else {
                let start = match v.ty {
                    VarType::Real { start, .. } => start.unwrap_or(0.0),
                    _ => 0.0,
                };
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                start + sign * 1e-3 * (j as f64 + 1.0) * (k as f64 + 1.0)
            };
            (v.value_reference, x)
        })
        .collect();
    pairs.chunks(4).map(|c| set_real(A, c)).collect()
}

/// A master's read of every Real output on slot A: one `fmi2GetReal` per four outputs.
pub fn get_outputs(info: &ModelInfo) -> Vec<Call> {
    let vrs: Vec<u32> = reals(info, Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    vrs.chunks(4).map(|c| get(Ty::Real, c)).collect()
}

/// `n` cycles of a master's calls in `order` (`S` set the inputs, [`set_inputs`] of the
/// current point, `G` get the outputs, `D` the step of size `h` to the next point) from
/// the point `first` (time `first h`) on.
pub fn points(info: &ModelInfo, order: &str, first: usize, n: usize, h: f64) -> Vec<Call> {
    let mut now = first;
    let mut calls = Vec::new();
    for _ in 0..n {
        for c in order.bytes() {
            match c {
                b'S' => calls.extend(set_inputs(info, now, h)),
                b'G' => calls.extend(get_outputs(info)),
                _ => {
                    now += 1;
                    calls.push(step(A, h));
                }
            }
        }
    }
    calls
}

/// The orders of calls of every kind of co-simulation master, as regression sequences on
/// slot A (initialized with stop time 1, h = 1 ms, then the health check): Gauss-Seidel
/// (set the inputs, get the outputs, step), Jacobi (get, set, step), staggered (set, step,
/// get, as a cycle: from the second point on the read of the last cycle comes before the
/// set), Ecos-like (step, get, set, get again), a master that never reads, one that never
/// sets, and one whose order changes within the run (Gauss-Seidel, Jacobi, Gauss-Seidel
/// again, with logging on).
pub fn master_orders(info: &ModelInfo) -> Vec<(&'static str, Vec<Call>)> {
    let h = 1e-3;
    let run = |order: &str, n: usize| -> Vec<Call> {
        let mut calls = vec![init(A, true)];
        calls.extend(points(info, order, 0, n, h));
        calls.push(check(A));
        calls
    };
    let mut changing = vec![debug(A, Cats::All), init(A, true)];
    changing.extend(points(info, "SGD", 0, 3, h));
    changing.extend(points(info, "GSD", 3, 3, h));
    changing.extend(points(info, "SGD", 6, 2, h));
    changing.push(check(A));
    vec![
        ("master_gauss_seidel", run("SGD", 6)),
        ("master_jacobi", run("GSD", 6)),
        ("master_staggered", run("SDG", 6)),
        ("master_ecos", run("DGSG", 5)),
        ("master_no_read", run("SD", 6)),
        ("master_no_set", run("GD", 6)),
        ("master_order_changes", changing),
    ]
}

/// The generic regression sequences, by name.
pub fn generic(info: &ModelInfo) -> Vec<(&'static str, Vec<Call>)> {
    let mut all = generic_rules(info);
    all.extend(master_orders(info));
    all.extend(model_exchange(info));
    all
}

/// A Model Exchange call on `inst`.
pub fn me(inst: Inst, call: MeCall) -> Call {
    Call::Me { inst, call }
}

/// `fmi2Instantiate(fmi2ModelExchange)` into `slot` (normal arguments otherwise).
pub fn instantiate_me(slot: Inst) -> Call {
    Call::Instantiate {
        slot,
        args: InstantiateArgs::ME,
    }
}

/// From any state of an ME instance: Reset, the initialization (→ Event Mode, stop 1).
pub fn me_event_mode(inst: Inst) -> Vec<Call> {
    vec![reset(inst), init(inst, true)]
}

/// From any state of an ME instance: [`me_event_mode`], then the event iteration and
/// `fmi2EnterContinuousTimeMode` (→ Continuous-Time Mode at t = 0).
pub fn me_continuous_time_mode(inst: Inst) -> Vec<Call> {
    let mut c = me_event_mode(inst);
    c.push(me(inst, MeCall::NewDiscreteStates { null: false }));
    c.push(me(inst, MeCall::EnterContinuousTimeMode));
    c
}

/// Every Model Exchange call with ordinary arguments (vectors of the right length).
pub fn me_calls() -> Vec<MeCall> {
    let nx = NxArg::Exact;
    vec![
        MeCall::SetTime(TimeArg::Expected),
        MeCall::SetContinuousStates {
            nx,
            values: StatesArg::Current,
            null: false,
        },
        MeCall::GetDerivatives { nx, null: false },
        MeCall::GetEventIndicators {
            ni: nx,
            null: false,
        },
        MeCall::GetContinuousStates { nx, null: false },
        MeCall::GetNominals { nx, null: false },
        MeCall::CompletedIntegratorStep {
            no_set_prior: false,
            null_enter: false,
            null_terminate: false,
        },
        MeCall::EnterEventMode,
        MeCall::NewDiscreteStates { null: false },
        MeCall::EnterContinuousTimeMode,
    ]
}

/// The calls that bring an ME instance (in any state) to one state.
type Reach = fn(Inst) -> Vec<Call>;

/// Every ME vector call with each count of `counts` (not `N`), each from a fresh Event
/// Mode (SetContinuousStates from Continuous-Time Mode).
fn wrong_lengths(name: &'static str, counts: [NxArg; 2]) -> (&'static str, Vec<Call>) {
    let mut c = vec![instantiate_me(A)];
    for nx in counts {
        for call in [
            MeCall::SetContinuousStates {
                nx,
                values: StatesArg::Current,
                null: false,
            },
            MeCall::GetDerivatives { nx, null: false },
            MeCall::GetContinuousStates { nx, null: false },
            MeCall::GetNominals { nx, null: false },
            MeCall::GetEventIndicators {
                ni: nx,
                null: false,
            },
        ] {
            c.extend([reset(A), init(A, false)]);
            if matches!(call, MeCall::SetContinuousStates { .. }) {
                c.push(me(A, MeCall::NewDiscreteStates { null: false }));
                c.push(me(A, MeCall::EnterContinuousTimeMode));
            }
            c.push(me(A, call));
        }
    }
    c.push(check(A));
    (name, c)
}

/// The Model Exchange sequences (for an FMU without Model Exchange the ME calls are skipped
/// and `fmi2Instantiate(fmi2ModelExchange)` must return NULL): every ME state reached, every
/// ME call in every state (Instantiated, InitializationMode, EventMode, ContinuousTimeMode,
/// Terminated, Error), SetTime backwards and not finite, vectors of the wrong length and
/// NULL, NaN/∞ states, a NULL `fmi2EventInfo*` and NULL outputs of
/// CompletedIntegratorStep, ME calls on a Co-Simulation instance and the Co-Simulation calls
/// on an ME instance, the FMU state of an ME instance (and refused by a CS one).
pub fn model_exchange(info: &ModelInfo) -> Vec<(&'static str, Vec<Call>)> {
    let p = Picks::of(info);
    let mut all = Vec::new();
    // Every ME call in each state, the state reached again before each call (a refused call
    // leaves the instance in Error).
    let reach: [(&'static str, Reach); 6] = [
        ("me_calls_in_instantiated", |i| vec![reset(i)]),
        ("me_calls_in_initialization_mode", |i| {
            vec![reset(i), Call::EnterInitializationMode { inst: i }]
        }),
        ("me_calls_in_event_mode", me_event_mode),
        ("me_calls_in_continuous_time_mode", me_continuous_time_mode),
        ("me_calls_in_terminated", |i| {
            let mut c = me_event_mode(i);
            c.push(Call::Terminate { inst: i });
            c
        }),
        ("me_calls_in_error", |i| {
            let mut c = me_event_mode(i);
            c.push(step(i, 1e-3));
            c
        }),
    ];
    for (name, to) in reach {
        let mut c = vec![instantiate_me(A)];
        for call in me_calls() {
            c.extend(to(A));
            c.push(me(A, call));
        }
        c.push(check(A));
        all.push((name, c));
    }
    let ct = me_continuous_time_mode;
    let seq = |parts: Vec<Vec<Call>>| parts.into_iter().flatten().collect::<Vec<Call>>();
    all.extend([
        (
            "me_every_state",
            seq(vec![
                vec![
                    Call::MeAdvance { inst: A, arg: 0x80 },
                    Call::MeAdvance { inst: A, arg: 0 },
                    Call::MeAdvance { inst: A, arg: 0 },
                    Call::MeAdvance { inst: A, arg: 2 },
                ],
                // Euler steps of 1e-3, 0.01, 0.1, then an event and on.
                (0..3u8)
                    .map(|k| Call::MeAdvance {
                        inst: A,
                        arg: k << 4,
                    })
                    .collect(),
                vec![
                    Call::MeAdvance { inst: A, arg: 2 },
                    Call::MeAdvance { inst: A, arg: 0 },
                    Call::MeAdvance { inst: A, arg: 2 },
                    Call::MeAdvance { inst: A, arg: 0x34 },
                    Call::Terminate { inst: A },
                    Call::MeAdvance { inst: A, arg: 0 },
                    check(A),
                ],
            ]),
        ),
        (
            "me_set_time_backwards",
            seq(vec![
                vec![instantiate_me(A)],
                ct(A),
                vec![
                    me(A, MeCall::SetTime(TimeArg::Abs(0.01))),
                    me(
                        A,
                        MeCall::CompletedIntegratorStep {
                            no_set_prior: true,
                            null_enter: false,
                            null_terminate: false,
                        },
                    ),
                    // Within the time tolerance: accepted.
                    me(A, MeCall::SetTime(TimeArg::Rel(-5e-10))),
                    me(A, MeCall::SetTime(TimeArg::Abs(0.01))),
                    // Before the completed step: refused.
                    me(A, MeCall::SetTime(TimeArg::Abs(0.005))),
                ],
                ct(A),
                vec![
                    me(A, MeCall::SetTime(TimeArg::Abs(0.02))),
                    me(A, MeCall::EnterEventMode),
                    // Before the event: refused.
                    me(A, MeCall::SetTime(TimeArg::Rel(-1e-3))),
                ],
                ct(A),
                vec![me(A, MeCall::SetTime(TimeArg::Abs(f64::NAN)))],
                ct(A),
                vec![me(A, MeCall::SetTime(TimeArg::Abs(f64::INFINITY)))],
                ct(A),
                vec![me(A, MeCall::SetTime(TimeArg::Abs(-1.0)))],
                vec![check(A)],
            ]),
        ),
        wrong_lengths(
            "me_wrong_lengths_too_long",
            [NxArg::Plus(0), NxArg::Plus(2)],
        ),
        wrong_lengths(
            "me_wrong_lengths_too_short",
            [NxArg::Minus, NxArg::HugeNull],
        ),
        (
            "me_null_arrays",
            seq(vec![
                vec![instantiate_me(A)],
                ct(A),
                vec![me(
                    A,
                    MeCall::SetContinuousStates {
                        nx: NxArg::Exact,
                        values: StatesArg::Current,
                        null: true,
                    },
                )],
                ct(A),
                vec![me(
                    A,
                    MeCall::GetDerivatives {
                        nx: NxArg::Exact,
                        null: true,
                    },
                )],
                ct(A),
                vec![me(
                    A,
                    MeCall::GetContinuousStates {
                        nx: NxArg::Exact,
                        null: true,
                    },
                )],
                ct(A),
                vec![me(
                    A,
                    MeCall::GetNominals {
                        nx: NxArg::Exact,
                        null: true,
                    },
                )],
                ct(A),
                // ni = 0 with NULL is fine (no event indicators).
                vec![me(
                    A,
                    MeCall::GetEventIndicators {
                        ni: NxArg::Exact,
                        null: true,
                    },
                )],
                vec![me(
                    A,
                    MeCall::CompletedIntegratorStep {
                        no_set_prior: false,
                        null_enter: true,
                        null_terminate: false,
                    },
                )],
                ct(A),
                vec![me(
                    A,
                    MeCall::CompletedIntegratorStep {
                        no_set_prior: false,
                        null_enter: false,
                        null_terminate: true,
                    },
                )],
                me_event_mode(A),
                vec![me(A, MeCall::NewDiscreteStates { null: true })],
                vec![check(A)],
            ]),
        ),
        (
            "me_nan_states",
            seq(vec![
                vec![instantiate_me(A)],
                ct(A),
                vec![me(
                    A,
                    MeCall::SetContinuousStates {
                        nx: NxArg::Exact,
                        values: StatesArg::Fill(f64::NAN),
                        null: false,
                    },
                )],
                ct(A),
                vec![me(
                    A,
                    MeCall::SetContinuousStates {
                        nx: NxArg::Exact,
                        values: StatesArg::Fill(f64::INFINITY),
                        null: false,
                    },
                )],
                ct(A),
                vec![
                    me(
                        A,
                        MeCall::SetContinuousStates {
                            nx: NxArg::Exact,
                            values: StatesArg::Fill(0.5),
                            null: false,
                        },
                    ),
                    me(
                        A,
                        MeCall::SetContinuousStates {
                            nx: NxArg::Exact,
                            values: StatesArg::Poison(7, f64::NEG_INFINITY),
                            null: false,
                        },
                    ),
                ],
                ct(A),
                vec![
                    me(
                        A,
                        MeCall::SetContinuousStates {
                            nx: NxArg::Exact,
                            values: StatesArg::Fill(0.25),
                            null: false,
                        },
                    ),
                    me(
                        A,
                        MeCall::GetContinuousStates {
                            nx: NxArg::Exact,
                            null: false,
                        },
                    ),
                    me(
                        A,
                        MeCall::GetDerivatives {
                            nx: NxArg::Exact,
                            null: false,
                        },
                    ),
                    check(A),
                ],
            ]),
        ),
        (
            "me_calls_on_a_co_simulation_instance",
            seq({
                let mut parts = vec![vec![init(A, false)]];
                for call in me_calls() {
                    parts.push(vec![me(A, call), reset(A), init(A, false)]);
                }
                parts.push(vec![check(A)]);
                parts
            }),
        ),
        (
            "co_simulation_calls_on_an_me_instance",
            seq(vec![
                vec![instantiate_me(A)],
                me_event_mode(A),
                vec![step(A, 1e-3)],
                ct(A),
                vec![step(A, 1e-3)],
                me_event_mode(A),
                vec![status(StatusFn::Status, 0)],
                me_event_mode(A),
                vec![status(StatusFn::Real, 2)],
                me_event_mode(A),
                vec![Call::CancelStep { inst: A }],
                me_event_mode(A),
                vec![Call::SetRealInputDerivatives { inst: A }],
                me_event_mode(A),
                vec![Call::GetRealOutputDerivatives { inst: A }],
                vec![reset(A), step(A, 1e-3), check(A)],
            ]),
        ),
        (
            "me_set_in_continuous_time_mode",
            seq(vec![
                vec![instantiate_me(A)],
                ct(A),
                // A continuous Real input may be set between events, a parameter not.
                vec![set_real(A, &[(p.input, 0.0)])],
                ct(A),
                vec![set_real(A, &[(p.parameter, 1.0)])],
                ct(A),
                vec![Call::Set {
                    inst: A,
                    ty: Ty::Integer,
                    vrs: Vec::new(),
                    values: Vec::new(),
                    nvr: Count::Zero,
                    null_vr: false,
                    null_values: false,
                }],
                vec![check(A)],
            ]),
        ),
        (
            "me_fmu_state",
            seq(vec![
                vec![instantiate_me(B)],
                ct(B),
                vec![
                    me(B, MeCall::SetTime(TimeArg::Abs(1e-3))),
                    me(
                        B,
                        MeCall::SetContinuousStates {
                            nx: NxArg::Exact,
                            values: StatesArg::Fill(0.125),
                            null: false,
                        },
                    ),
                    Call::GetFmuState {
                        inst: B,
                        slot: SlotArg::Holding(StateRef::Null),
                    },
                    // Buffer 1: the ME state in Continuous-Time Mode (0 is slot A's CS state).
                    Call::SerializeFmuState {
                        inst: B,
                        state: StateRef::Live(0),
                        size: SizeArg::Exact,
                        null_bytes: false,
                    },
                    me(B, MeCall::EnterEventMode),
                    Call::SetFmuState {
                        inst: B,
                        state: StateRef::Live(0),
                    },
                    me(
                        B,
                        MeCall::GetContinuousStates {
                            nx: NxArg::Exact,
                            null: false,
                        },
                    ),
                    me(B, MeCall::SetTime(TimeArg::Abs(5e-4))),
                    // An ME state into the CS instance A, a CS state into the ME instance B.
                    Call::DeSerializeFmuState {
                        inst: A,
                        bytes: BytesArg::Valid(1),
                        slot: SlotArg::Holding(StateRef::Null),
                    },
                    Call::DeSerializeFmuState {
                        inst: B,
                        bytes: BytesArg::Valid(0),
                        slot: SlotArg::Holding(StateRef::Null),
                    },
                    Call::DeSerializeFmuState {
                        inst: B,
                        bytes: BytesArg::Valid(1),
                        slot: SlotArg::Holding(StateRef::Null),
                    },
                    Call::SetFmuState {
                        inst: B,
                        state: StateRef::Live(1),
                    },
                    me(
                        B,
                        MeCall::GetContinuousStates {
                            nx: NxArg::Exact,
                            null: false,
                        },
                    ),
                    me(B, MeCall::SetTime(TimeArg::Abs(2e-3))),
                    check(A),
                    check(B),
                ],
            ]),
        ),
    ]);
    all
}

/// The sequences of the oracle's rules.
fn generic_rules(info: &ModelInfo) -> Vec<(&'static str, Vec<Call>)> {
    let p = Picks::of(info);
    let live = |k| StateRef::Live(k);
    vec![
        (
            "illegal_calls",
            vec![
                step(A, 1e-3),
                reset(A),
                get(Ty::Real, &[p.output]),
                reset(A),
                Call::ExitInitializationMode { inst: A },
                reset(A),
                Call::Terminate { inst: A },
                reset(A),
                init(A, true),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Real, &[p.output]),
                step(A, 1e-3),
                reset(A),
                init(A, true),
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: false,
                    tolerance: 0.0,
                    start: 0.0,
                    stop_defined: false,
                    stop: 0.0,
                },
                check(A),
            ],
        ),
        (
            "error_state_and_fmu_state",
            vec![
                init(A, false),
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Abs(0.5),
                    h: StepArg::Val(1e-3),
                    no_set_prior: false,
                },
                get(Ty::Real, &[p.output, p.input]),
                set_real(A, &[(p.input, 0.0)]),
                Call::GetFmuState {
                    inst: A,
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::SetFmuState {
                    inst: A,
                    state: live(0),
                },
                step(A, 1e-3),
                Call::Terminate { inst: A },
                reset(A),
                check(A),
            ],
        ),
        (
            "get_set_rules",
            vec![
                set_real(A, &[(p.input, 0.01), (p.parameter, 0.05)]),
                set_real(A, &[(p.output, 0.0)]),
                reset(A),
                Call::EnterInitializationMode { inst: A },
                Call::Get {
                    inst: A,
                    ty: Ty::Real,
                    vrs: vec![],
                    nvr: Count::Zero,
                    null_vr: true,
                    null_values: true,
                },
                Call::Get {
                    inst: A,
                    ty: Ty::Real,
                    vrs: vec![Vr::Raw(p.output), Vr::Raw(p.input)],
                    nvr: Count::Len,
                    null_vr: true,
                    null_values: false,
                },
                reset(A),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Real, &[9999]),
                reset(A),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Integer, &[p.parameter]),
                reset(A),
                init(A, false),
                set_real(A, &[(p.parameter, 0.05)]),
                reset(A),
                init(A, false),
                set_real(A, &[(p.input, f64::NAN)]),
                reset(A),
                init(A, false),
                Call::Set {
                    inst: A,
                    ty: Ty::Real,
                    vrs: vec![Vr::Raw(p.input)],
                    values: vec![SetVal::Real(0.02)],
                    nvr: Count::Large,
                    null_vr: false,
                    null_values: false,
                },
                Call::Get {
                    inst: A,
                    ty: Ty::Real,
                    vrs: vec![Vr::Raw(p.input), Vr::Raw(p.output)],
                    nvr: Count::Large,
                    null_vr: false,
                    null_values: false,
                },
                Call::Set {
                    inst: A,
                    ty: Ty::Real,
                    vrs: vec![Vr::Raw(p.input)],
                    values: vec![SetVal::Real(0.0)],
                    nvr: Count::HugeNull,
                    null_vr: false,
                    null_values: false,
                },
                reset(A),
                Call::Set {
                    inst: A,
                    ty: Ty::String,
                    vrs: vec![],
                    values: vec![],
                    nvr: Count::Zero,
                    null_vr: true,
                    null_values: true,
                },
                Call::Set {
                    inst: A,
                    ty: Ty::Real,
                    vrs: vec![Vr::Raw(p.parameter)],
                    values: vec![SetVal::BelowMin],
                    nvr: Count::Len,
                    null_vr: false,
                    null_values: false,
                },
                reset(A),
                Call::Set {
                    inst: A,
                    ty: Ty::Boolean,
                    vrs: vec![Vr::Raw(9999)],
                    values: vec![SetVal::Int(1)],
                    nvr: Count::Len,
                    null_vr: false,
                    null_values: false,
                },
                reset(A),
                Call::Set {
                    inst: A,
                    ty: Ty::String,
                    vrs: vec![Vr::Raw(p.input)],
                    values: vec![SetVal::Str(0)],
                    nvr: Count::Len,
                    null_vr: false,
                    null_values: false,
                },
                check(A),
            ],
        ),
        (
            "do_step_rules",
            vec![
                init(A, true),
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Rel(5e-10),
                    h: StepArg::Val(1e-3),
                    no_set_prior: true,
                },
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Rel(2e-9),
                    h: StepArg::Val(1e-3),
                    no_set_prior: false,
                },
                reset(A),
                init(A, true),
                step(A, 0.0),
                reset(A),
                init(A, true),
                step(A, f64::NAN),
                reset(A),
                init(A, true),
                step(A, -1e-3),
                reset(A),
                init(A, true),
                step(A, f64::INFINITY),
                reset(A),
                init(A, true),
                step(A, 0.25),
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Expected,
                    h: StepArg::ToStop,
                    no_set_prior: false,
                },
                step(A, 1e-3),
                reset(A),
                init(A, true),
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Expected,
                    h: StepArg::PastStop(1e-6),
                    no_set_prior: false,
                },
                reset(A),
                init(A, false),
                step(A, 1.0),
                step(A, 1e-3),
                Call::GetStatus {
                    inst: A,
                    which: StatusFn::Real,
                    kind: 2,
                    null_value: false,
                },
                check(A),
            ],
        ),
        (
            "setup_experiment_rules",
            vec![
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: false,
                    tolerance: 0.0,
                    start: f64::NAN,
                    stop_defined: false,
                    stop: 0.0,
                },
                reset(A),
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: false,
                    tolerance: 0.0,
                    start: 0.0,
                    stop_defined: true,
                    stop: -1.0,
                },
                reset(A),
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: true,
                    tolerance: f64::INFINITY,
                    start: 0.0,
                    stop_defined: false,
                    stop: 0.0,
                },
                reset(A),
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: true,
                    tolerance: 0.0,
                    start: 0.0,
                    stop_defined: false,
                    stop: 0.0,
                },
                reset(A),
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: true,
                    tolerance: 1e-6,
                    start: 1.0,
                    stop_defined: true,
                    stop: 2.0,
                },
                Call::EnterInitializationMode { inst: A },
                Call::ExitInitializationMode { inst: A },
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Abs(1.0),
                    h: StepArg::Val(0.1),
                    no_set_prior: false,
                },
                Call::DoStep {
                    inst: A,
                    t: TimeArg::Abs(0.0),
                    h: StepArg::Val(0.1),
                    no_set_prior: false,
                },
                check(A),
            ],
        ),
        (
            "fmu_state_rules",
            vec![
                init(A, false),
                Call::GetFmuState {
                    inst: A,
                    slot: SlotArg::Holding(StateRef::Null),
                },
                step(A, 1e-3),
                Call::SetFmuState {
                    inst: A,
                    state: live(0),
                },
                step(A, 1e-3),
                Call::GetFmuState {
                    inst: A,
                    slot: SlotArg::Holding(live(0)),
                },
                Call::SerializedFmuStateSize {
                    inst: A,
                    state: live(0),
                    null_size: false,
                },
                Call::SerializeFmuState {
                    inst: A,
                    state: live(0),
                    size: SizeArg::Exact,
                    null_bytes: false,
                },
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Valid(1),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                Call::SetFmuState {
                    inst: A,
                    state: live(1),
                },
                step(A, 1e-3),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Valid(0),
                    slot: SlotArg::Holding(live(1)),
                },
                Call::SetFmuState {
                    inst: A,
                    state: live(1),
                },
                Call::SerializeFmuState {
                    inst: A,
                    state: live(0),
                    size: SizeArg::Delta(-1),
                    null_bytes: false,
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Truncated(1, 20),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Flipped(1, 100, 1),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::OtherFmu(1),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Extended(1),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    // The right magic and format version, then garbage.
                    bytes: BytesArg::Random(
                        [
                            &fmi2_export::fmu_state::MAGIC[..],
                            &fmi2_export::fmu_state::FORMAT_VERSION.to_le_bytes(),
                            b" not a state",
                        ]
                        .concat(),
                    ),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Null,
                    slot: SlotArg::Holding(StateRef::Null),
                },
                reset(A),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Valid(0),
                    slot: SlotArg::NullPtr,
                },
                reset(A),
                Call::SetFmuState {
                    inst: A,
                    state: StateRef::Null,
                },
                reset(A),
                Call::SetFmuState {
                    inst: A,
                    state: StateRef::Dummy,
                },
                reset(A),
                Call::SetFmuState {
                    inst: A,
                    state: StateRef::InstanceHandle(A),
                },
                reset(A),
                Call::FreeFmuState {
                    inst: A,
                    slot: SlotArg::Holding(live(0)),
                },
                Call::SetFmuState {
                    inst: A,
                    state: StateRef::Freed(0),
                },
                reset(A),
                Call::FreeFmuState {
                    inst: A,
                    slot: SlotArg::Holding(StateRef::Freed(0)),
                },
                reset(A),
                Call::FreeFmuState {
                    inst: A,
                    slot: SlotArg::Holding(StateRef::Null),
                },
                Call::GetFmuState {
                    inst: A,
                    slot: SlotArg::NullPtr,
                },
                reset(A),
                Call::SerializedFmuStateSize {
                    inst: A,
                    state: live(0),
                    null_size: true,
                },
                reset(A),
                Call::SerializeFmuState {
                    inst: A,
                    state: live(0),
                    size: SizeArg::HugeNull,
                    null_bytes: true,
                },
                reset(A),
                Call::SerializeFmuState {
                    inst: A,
                    state: live(0),
                    size: SizeArg::Exact,
                    null_bytes: true,
                },
                check(A),
            ],
        ),
        (
            "two_instances",
            vec![
                instantiate(B, |_| {}),
                init(A, false),
                init(B, false),
                Call::GetFmuState {
                    inst: A,
                    slot: SlotArg::Holding(StateRef::Null),
                },
                Call::SetFmuState {
                    inst: B,
                    state: live(0),
                },
                reset(B),
                Call::FreeFmuState {
                    inst: B,
                    slot: SlotArg::Holding(live(0)),
                },
                reset(B),
                Call::SerializeFmuState {
                    inst: A,
                    state: live(0),
                    size: SizeArg::Exact,
                    null_bytes: false,
                },
                Call::DeSerializeFmuState {
                    inst: B,
                    bytes: BytesArg::Valid(1),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                Call::SetFmuState {
                    inst: B,
                    state: live(1),
                },
                step(B, 1e-3),
                Call::FreeInstance { inst: A },
                Call::SetFmuState {
                    inst: B,
                    state: StateRef::Freed(0),
                },
                step(A, 1e-3),
                reset(B),
                check(B),
                instantiate(A, |_| {}),
                check(A),
            ],
        ),
        (
            "instantiate_arguments",
            vec![
                instantiate(B, |a| a.name = NameArg::Null),
                instantiate(B, |a| a.name = NameArg::Empty),
                instantiate(B, |a| a.fmu_type = FmuType::ModelExchange),
                instantiate(B, |a| a.fmu_type = FmuType::Other(7)),
                instantiate(B, |a| a.guid = GuidArg::OtherFmu),
                instantiate(B, |a| a.guid = GuidArg::Null),
                instantiate(B, |a| a.guid = GuidArg::Empty),
                instantiate(B, |a| a.guid = GuidArg::Braceless),
                instantiate(B, |a| a.guid = GuidArg::Uppercase),
                instantiate(B, |a| a.callbacks = CbArg::NullStruct),
                instantiate(B, |a| a.callbacks = CbArg::NullLogger),
                Call::FreeInstance { inst: B },
                instantiate(B, |a| {
                    a.resource = ResArg::Http;
                    a.logging_on = true;
                }),
                instantiate(B, |a| a.resource = ResArg::NonUtf8),
                instantiate(B, |a| {
                    a.resource = ResArg::NulEscape;
                    a.callbacks = CbArg::WithMemory;
                }),
                instantiate(B, |a| {
                    a.resource = ResArg::Null;
                    a.callbacks = CbArg::WithEnv;
                    a.visible = true;
                }),
                instantiate(B, |a| {
                    a.name = NameArg::Percent;
                    a.resource = ResArg::BadEscape;
                    a.logging_on = true;
                }),
                step(B, 1e-3),
                instantiate(B, |a| a.name = NameArg::NonUtf8),
                step(B, 1e-3),
                instantiate(B, |a| a.name = NameArg::Long),
                instantiate(B, |a| a.name = NameArg::Newline),
                check(B),
            ],
        ),
        (
            "debug_logging",
            vec![
                debug(A, Cats::All),
                debug(A, Cats::List(vec![Cat::Known(0), Cat::Known(5)])),
                debug(A, Cats::List(vec![Cat::Known(1), Cat::Unknown])),
                reset(A),
                debug(A, Cats::NullArray { huge: false }),
                reset(A),
                debug(A, Cats::NullArray { huge: true }),
                reset(A),
                debug(A, Cats::List(vec![Cat::NullEntry])),
                reset(A),
                debug(A, Cats::List(vec![Cat::WrongCase])),
                reset(A),
                debug(A, Cats::List(vec![Cat::NonUtf8, Cat::Empty])),
                reset(A),
                debug(Inst::Null, Cats::All),
                init(A, false),
                step(A, 1e-3),
                check(A),
            ],
        ),
        (
            "status_functions",
            vec![
                status(StatusFn::Real, 2),
                reset(A),
                init(A, true),
                step(A, 0.01),
                status(StatusFn::Status, 0),
                status(StatusFn::Status, 1),
                status(StatusFn::Real, 2),
                status(StatusFn::Real, 3),
                status(StatusFn::Boolean, 3),
                status(StatusFn::Boolean, 2),
                status(StatusFn::Integer, 2),
                status(StatusFn::String, 1),
                status(StatusFn::Real, u32::MAX),
                Call::GetStatus {
                    inst: A,
                    which: StatusFn::Boolean,
                    kind: 3,
                    null_value: true,
                },
                reset(A),
                init(A, true),
                Call::Terminate { inst: A },
                status(StatusFn::Real, 2),
                status(StatusFn::Boolean, 3),
                get(Ty::Real, &[p.output]),
                check(A),
            ],
        ),
        (
            "unsupported_and_free_any_time",
            vec![
                Call::GetDirectionalDerivative { inst: A },
                reset(A),
                Call::SetRealInputDerivatives { inst: A },
                reset(A),
                init(A, false),
                Call::GetRealOutputDerivatives { inst: A },
                reset(A),
                init(A, false),
                Call::CancelStep { inst: A },
                Call::GetFmuState {
                    inst: A,
                    slot: SlotArg::Holding(StateRef::Null),
                },
                Call::FreeInstance { inst: A },
                step(A, 1e-3),
                Call::FreeInstance { inst: A },
                Call::GetTypesPlatform,
                Call::GetVersion,
                Call::Advance { inst: A, arg: 8 },
                Call::Advance { inst: A, arg: 0 },
                Call::Advance { inst: A, arg: 0x10 },
                check(A),
            ],
        ),
        (
            "storm_then_check",
            vec![
                step(A, 1e-3),
                set_real(A, &[(p.input, f64::NAN), (9999, 1.0)]),
                get(Ty::Boolean, &[p.input]),
                Call::DeSerializeFmuState {
                    inst: A,
                    bytes: BytesArg::Flipped(0, 7, 0x80),
                    slot: SlotArg::Holding(StateRef::Null),
                },
                Call::SetFmuState {
                    inst: A,
                    state: StateRef::Dummy,
                },
                Call::ExitInitializationMode { inst: A },
                set_real(A, &[(p.parameter, -1.0)]),
                Call::SetupExperiment {
                    inst: A,
                    tolerance_defined: false,
                    tolerance: 0.0,
                    start: f64::INFINITY,
                    stop_defined: true,
                    stop: f64::NAN,
                },
                Call::CancelStep { inst: A },
                debug(A, Cats::List(vec![Cat::NullEntry])),
                Call::Terminate { inst: A },
                step(Inst::Null, 1e-3),
                reset(Inst::Null),
                check(A),
            ],
        ),
    ]
}
