//! The generic FMI 3.0 regression sequences: a master's Co-Simulation and Model Exchange
//! runs, and one sequence per rule of the oracle (illegal calls in each state, hostile
//! arguments, FMU states), each with the answers it must produce, in order. Built from the
//! model's table only, so every FMU runs them (`fmi3_regression_sequences`).

use model_description::{Causality, ModelInfo, VarType};

use super::Sequence;
use super::input::{
    Call, Count, InitArgs, InstantiateArgs, Kind, NArg, SetVal, StatesArg, TokenArg, Ty,
    Unsupported, VecFn,
};
use crate::input::{BytesArg, Cat, Cats, Inst, SizeArg, SlotArg, StateRef, StepArg, TimeArg, Vr};

const A: Inst = Inst::A;
const B: Inst = Inst::B;

/// The table index (as a [`Vr::Var`]) of the first variable matching `pred`.
fn var(info: &ModelInfo, pred: impl Fn(&model_description::Variable) -> bool) -> Option<Vr> {
    info.variables
        .iter()
        .position(pred)
        .map(|i| Vr::Var(u8::try_from(i).expect("at most 240 variables")))
}

fn real_with(info: &ModelInfo, c: Causality) -> Option<Vr> {
    var(info, |v| {
        v.causality == c && matches!(v.ty, VarType::Real { .. })
    })
}

/// `fmi3EnterInitializationMode(0, no stop)`, `fmi3ExitInitializationMode`.
pub fn init(inst: Inst) -> Vec<Call> {
    vec![
        Call::EnterInitializationMode {
            inst,
            args: InitArgs::OPEN,
        },
        Call::ExitInitializationMode { inst },
    ]
}

/// A step of 1 ms from the expected point.
pub fn step(inst: Inst) -> Call {
    Call::DoStep {
        inst,
        t: TimeArg::Expected,
        h: StepArg::Small(0),
        no_set_prior: false,
        null_outs: false,
    }
}

/// `fmi3Get{ty}` of `vrs`, all counts as given.
pub fn get(inst: Inst, ty: Ty, vrs: &[Vr]) -> Call {
    Call::Get {
        inst,
        ty,
        vrs: vrs.to_vec(),
        count: Count::Len,
    }
}

/// `fmi3Set{ty}` of one value.
pub fn set(inst: Inst, ty: Ty, vr: Vr, v: SetVal) -> Call {
    Call::Set {
        inst,
        ty,
        pairs: vec![(vr, v)],
        count: Count::Len,
    }
}

fn reset(inst: Inst) -> Call {
    Call::Reset { inst }
}

fn check(inst: Inst) -> Call {
    Call::Check { inst }
}

/// Model Exchange into Continuous-Time Mode: initialization, one event iteration, CT.
pub fn me_to_ct(inst: Inst) -> Vec<Call> {
    let mut c = init(inst);
    c.push(Call::UpdateDiscreteStates {
        inst,
        null_outs: false,
    });
    c.push(Call::EnterContinuousTimeMode { inst });
    c
}

/// The generic sequences of a model (`me`: it has Model Exchange).
pub fn generic(info: &ModelInfo, me: bool) -> Vec<Sequence> {
    let out = real_with(info, Causality::Output).unwrap_or(Vr::Var(0));
    let input = real_with(info, Causality::Input);
    let param = var(info, |v| {
        v.causality == Causality::Parameter && matches!(v.ty, VarType::Real { .. })
    });
    let time = Vr::Raw(super::TIME_VR);
    let mut all: Vec<Sequence> = Vec::new();

    // A master's loop: read, set, step.
    let mut master = init(A);
    for _ in 0..5 {
        master.push(get(A, Ty::Float64, &[out]));
        if let Some(i) = input {
            master.push(set(A, Ty::Float64, i, SetVal::Start));
        }
        master.push(step(A));
    }
    master.push(Call::Terminate { inst: A });
    master.push(get(A, Ty::Float64, &[out]));
    master.push(check(A));
    all.push((
        "fmi3_cs_master_loop",
        master,
        vec![
            "fmi3DoStep(A, t 0, h 0.001, null outs false) -> OK",
            "fmi3DoStep(A, t 0.004, h 0.001, null outs false) -> OK",
            "fmi3Terminate(A) -> OK",
        ],
    ));

    // The stop time: a step onto it is fine, one past it an Error.
    all.push((
        "fmi3_cs_stop_time",
        vec![
            Call::EnterInitializationMode {
                inst: A,
                args: InitArgs {
                    stop: Some(2e-3),
                    ..InitArgs::OPEN
                },
            },
            Call::ExitInitializationMode { inst: A },
            step(A),
            step(A),
            step(A),
            reset(A),
            Call::EnterInitializationMode {
                inst: A,
                args: InitArgs {
                    stop: Some(-1.0),
                    ..InitArgs::OPEN
                },
            },
            check(A),
        ],
        vec![
            "fmi3DoStep(A, t 0, h 0.001, null outs false) -> OK",
            "fmi3DoStep(A, t 0.001, h 0.001, null outs false) -> OK",
            "fmi3DoStep(A, t 0.002, h 0.001, null outs false) -> Error",
            "stop: Some(-1.0) }) -> Error",
        ],
    ));

    // Illegal calls in Instantiated, on a CS instance, after Terminate.
    let mut illegal = vec![
        step(A),
        reset(A),
        Call::Terminate { inst: A },
        reset(A),
        Call::ExitInitializationMode { inst: A },
        reset(A),
    ];
    illegal.extend(init(A));
    illegal.extend([
        Call::EnterEventMode { inst: A },
        reset(A),
        Call::EnterInitializationMode {
            inst: A,
            args: InitArgs::OPEN,
        },
        Call::EnterInitializationMode {
            inst: A,
            args: InitArgs::OPEN,
        },
        reset(A),
    ]);
    illegal.extend(init(A));
    illegal.extend([
        Call::UpdateDiscreteStates {
            inst: A,
            null_outs: false,
        },
        reset(A),
    ]);
    illegal.extend(init(A));
    illegal.extend([
        Call::Terminate { inst: A },
        Call::Terminate { inst: A },
        reset(A),
        Call::SetTime {
            inst: A,
            t: TimeArg::Expected,
        },
        check(A),
    ]);
    all.push((
        "fmi3_illegal_calls",
        illegal,
        vec![
            "fmi3DoStep(A, t 0, h 0.001, null outs false) -> Error",
            "fmi3Terminate(A) -> Error",
            "fmi3ExitInitializationMode(A) -> Error",
            "fmi3EnterEventMode(A) -> Error",
            "fmi3EnterInitializationMode(A, InitArgs { tolerance: None, start: 0.0, stop: None }) -> OK",
            "fmi3EnterInitializationMode(A, InitArgs { tolerance: None, start: 0.0, stop: None }) -> Error",
            "fmi3UpdateDiscreteStates(A, null outs false) -> Error",
            "fmi3Terminate(A) -> OK",
            "fmi3Terminate(A) -> Error",
            "fmi3SetTime(A, 0.001) -> Error",
        ],
    ));

    // Hostile Get/Set arguments.
    let mut hostile = init(A);
    hostile.extend([
        Call::Get {
            inst: A,
            ty: Ty::Float64,
            vrs: vec![out],
            count: Count::HugeNull,
        },
        reset(A),
    ]);
    hostile.extend(init(A));
    hostile.extend([
        Call::Get {
            inst: A,
            ty: Ty::Float64,
            vrs: vec![out],
            count: Count::ValuesMismatch,
        },
        reset(A),
    ]);
    hostile.extend(init(A));
    hostile.extend([
        get(A, Ty::Float64, &[Vr::Raw(9999)]),
        reset(A),
        set(A, Ty::Float64, time, SetVal::Real(1.0)),
        reset(A),
        get(A, Ty::Int32, &[out]),
        reset(A),
        get(A, Ty::Float32, &[out]),
        reset(A),
    ]);
    hostile.extend(init(A));
    hostile.extend([Call::Get {
        inst: A,
        ty: Ty::Float64,
        vrs: vec![out],
        count: Count::Zero,
    }]);
    let mut wanted = vec![
        "nvr 18446744073709551615, nValues 18446744073709551615) -> Error",
        "nvr 1, nValues 2) -> Error",
        "vr [9999], nvr 1, nValues 1) -> Error",
        "vr [1000], [F(1.0)], nvr 1, nValues 1) -> Error",
        "fmi3GetInt32",
        "fmi3GetFloat32",
        "nvr 0, nValues 0) -> OK",
    ];
    if let Some(p) = param {
        hostile.extend([
            set(A, Ty::Float64, p, SetVal::Real(f64::NAN)),
            reset(A),
            set(A, Ty::Float64, p, SetVal::Start),
        ]);
        wanted.extend(["[F(NaN)], nvr 1, nValues 1) -> Error"]);
    }
    if let Some(i) = input {
        hostile.extend(init(A));
        hostile.push(set(A, Ty::Float64, i, SetVal::Real(f64::INFINITY)));
        wanted.extend(["[F(inf)], nvr 1, nValues 1) -> Error"]);
    }
    hostile.push(check(A));
    all.push(("fmi3_hostile_get_set", hostile, wanted));

    // Bad communication points and step sizes.
    let mut steps = Vec::new();
    for (t, h, null) in [
        (TimeArg::Rel(1.0), StepArg::Small(0), false),
        (TimeArg::Expected, StepArg::Val(0.0), false),
        (TimeArg::Expected, StepArg::Val(-1e-3), false),
        (TimeArg::Expected, StepArg::Val(f64::NAN), false),
        (TimeArg::Abs(f64::INFINITY), StepArg::Small(0), false),
        (TimeArg::Expected, StepArg::Small(0), true),
    ] {
        steps.extend(init(A));
        steps.push(Call::DoStep {
            inst: A,
            t,
            h,
            no_set_prior: false,
            null_outs: null,
        });
        steps.push(reset(A));
    }
    steps.push(check(A));
    all.push((
        "fmi3_bad_steps",
        steps,
        vec![
            "fmi3DoStep(A, t 1, h 0.001, null outs false) -> Error",
            "h 0, null outs false) -> Error",
            "h -0.001, null outs false) -> Error",
            "h NaN, null outs false) -> Error",
            "t inf, h 0.001, null outs false) -> Error",
            "null outs true) -> Error",
        ],
    ));

    // FMU states: get, restore, serialize, deserialize, free; then the hostile ones.
    let mut states = init(A);
    states.extend([
        step(A),
        Call::GetFmuState {
            inst: A,
            slot: SlotArg::Holding(StateRef::Null),
        },
        step(A),
        step(A),
        Call::SetFmuState {
            inst: A,
            state: StateRef::Live(0),
        },
        step(A),
        Call::GetFmuState {
            inst: A,
            slot: SlotArg::Holding(StateRef::Live(0)),
        },
        Call::SerializeFmuState {
            inst: A,
            state: StateRef::Live(0),
            size: SizeArg::Exact,
        },
        Call::DeserializeFmuState {
            inst: A,
            bytes: BytesArg::Valid(1),
            null_out: false,
        },
        Call::SetFmuState {
            inst: A,
            state: StateRef::Live(1),
        },
        step(A),
        Call::FreeFmuState {
            inst: A,
            slot: SlotArg::Holding(StateRef::Live(0)),
        },
        Call::SetFmuState {
            inst: A,
            state: StateRef::Freed(0),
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
        Call::DeserializeFmuState {
            inst: A,
            bytes: BytesArg::Truncated(0, 7),
            null_out: false,
        },
        reset(A),
        Call::DeserializeFmuState {
            inst: A,
            bytes: BytesArg::Null,
            null_out: false,
        },
        reset(A),
        Call::SerializeFmuState {
            inst: A,
            state: StateRef::Live(0),
            size: SizeArg::Delta(-1),
        },
        reset(A),
        Call::GetFmuState {
            inst: A,
            slot: SlotArg::NullPtr,
        },
        check(A),
    ]);
    all.push((
        "fmi3_fmu_states",
        states,
        vec![
            "fmi3GetFMUState(A, Holding(Null)) -> OK",
            "fmi3SetFMUState(A, Live(0)) -> OK",
            "fmi3SerializeFMUState(A, Live(0), size",
            "null out false) -> OK",
            "fmi3SetFMUState(A, Live(1)) -> OK",
            "fmi3FreeFMUState(A, Holding(Live(0))) -> OK",
            "fmi3SetFMUState(A, Freed(0)) -> Error",
            "fmi3SetFMUState(A, Dummy) -> Error",
            "fmi3SetFMUState(A, InstanceHandle(A)) -> Error",
            "fmi3DeserializeFMUState(A, 7 bytes, null out false) -> Error",
            "fmi3DeserializeFMUState(A, 0 bytes, null out false) -> Error",
            "fmi3GetFMUState(A, NullPtr) -> Error",
        ],
    ));

    // Another instance's state is foreign; instantiation refusals.
    let cs = InstantiateArgs::CS;
    all.push((
        "fmi3_foreign_state_and_instantiation",
        vec![
            Call::Instantiate { slot: B, args: cs },
            Call::GetFmuState {
                inst: B,
                slot: SlotArg::Holding(StateRef::Null),
            },
            Call::SetFmuState {
                inst: A,
                state: StateRef::Live(0),
            },
            Call::Instantiate {
                slot: B,
                args: InstantiateArgs {
                    token: TokenArg::Wrong,
                    ..cs
                },
            },
            Call::Instantiate {
                slot: B,
                args: InstantiateArgs {
                    token: TokenArg::Null,
                    ..cs
                },
            },
            Call::Instantiate {
                slot: B,
                args: InstantiateArgs::normal(Kind::ScheduledExecution),
            },
            Call::Instantiate {
                slot: B,
                args: InstantiateArgs::normal(Kind::CoSimulation {
                    event_mode_used: true,
                    early_return_allowed: false,
                    intermediate_null: false,
                }),
            },
            Call::Instantiate { slot: B, args: cs },
            check(A),
            check(B),
        ],
        vec![
            "fmi3GetFMUState(B, Holding(Null)) -> OK",
            "fmi3SetFMUState(A, Live(0)) -> Error",
            "-> NULL",
            "-> NULL",
            "-> NULL",
            "-> NULL",
            "-> instance",
        ],
    ));

    // Debug logging and the functions of undeclared features.
    let mut unsupported = vec![
        Call::SetDebugLogging {
            inst: A,
            on: true,
            cats: Cats::All,
        },
        Call::SetDebugLogging {
            inst: A,
            on: true,
            cats: Cats::List(vec![Cat::Known(0), Cat::Known(3)]),
        },
        Call::SetDebugLogging {
            inst: A,
            on: true,
            cats: Cats::List(vec![Cat::Unknown]),
        },
        reset(A),
    ];
    let mut wanted = vec![
        "fmi3SetDebugLogging(A, true, All) -> OK",
        "Known(3)])) -> OK",
        "List([Unknown])) -> Error",
    ];
    for u in Unsupported::ALL {
        unsupported.extend(init(A));
        unsupported.push(Call::Unsupported { inst: A, which: u });
        unsupported.push(reset(A));
        wanted.push("(A) -> Error");
    }
    unsupported.push(check(A));
    all.push(("fmi3_unsupported_functions", unsupported, wanted));

    if me {
        let mut run = vec![Call::Instantiate {
            slot: B,
            args: InstantiateArgs::ME,
        }];
        run.extend(me_to_ct(B));
        run.extend([
            Call::GetVec {
                inst: B,
                which: VecFn::Derivatives,
                n: NArg::Exact,
            },
            Call::SetTime {
                inst: B,
                t: TimeArg::Expected,
            },
            Call::GetVec {
                inst: B,
                which: VecFn::ContinuousStates,
                n: NArg::Exact,
            },
            Call::SetContinuousStates {
                inst: B,
                x: StatesArg::Scaled(0.0),
                n: NArg::Exact,
            },
            Call::GetVec {
                inst: B,
                which: VecFn::ContinuousStates,
                n: NArg::Exact,
            },
            Call::CompletedIntegratorStep {
                inst: B,
                null_outs: false,
            },
            Call::GetVec {
                inst: B,
                which: VecFn::Nominals,
                n: NArg::Exact,
            },
            Call::GetNumber {
                inst: B,
                states: true,
                null_out: false,
            },
            Call::GetNumber {
                inst: B,
                states: false,
                null_out: false,
            },
            Call::EnterEventMode { inst: B },
            Call::UpdateDiscreteStates {
                inst: B,
                null_outs: false,
            },
            Call::EnterContinuousTimeMode { inst: B },
            Call::Terminate { inst: B },
            check(B),
        ]);
        all.push((
            "fmi3_me_master",
            run,
            vec![
                "fmi3UpdateDiscreteStates(B, null outs false) -> OK",
                "fmi3EnterContinuousTimeMode(B) -> OK",
                "fmi3Derivatives(B",
                "fmi3SetTime(B, 0.001) -> OK",
                "fmi3SetContinuousStates(B",
                "fmi3CompletedIntegratorStep(B, null outs false) -> OK",
                "fmi3EnterEventMode(B) -> OK",
                "fmi3Terminate(B) -> OK",
            ],
        ));

        let mut bad = vec![Call::Instantiate {
            slot: B,
            args: InstantiateArgs::ME,
        }];
        bad.extend(init(B));
        bad.extend([step(B), reset(B)]);
        bad.extend(me_to_ct(B));
        bad.extend([
            Call::SetTime {
                inst: B,
                t: TimeArg::Abs(-1.0),
            },
            reset(B),
        ]);
        bad.extend(me_to_ct(B));
        bad.extend([
            Call::SetTime {
                inst: B,
                t: TimeArg::Abs(f64::NAN),
            },
            reset(B),
        ]);
        bad.extend(me_to_ct(B));
        bad.extend([
            Call::SetContinuousStates {
                inst: B,
                x: StatesArg::Scaled(0.0),
                n: NArg::Delta(1),
            },
            reset(B),
        ]);
        bad.extend(me_to_ct(B));
        bad.extend([
            Call::GetVec {
                inst: B,
                which: VecFn::Derivatives,
                n: NArg::Delta(1),
            },
            reset(B),
        ]);
        bad.extend(me_to_ct(B));
        bad.extend([
            Call::GetNumber {
                inst: B,
                states: true,
                null_out: true,
            },
            reset(B),
        ]);
        bad.extend(me_to_ct(B));
        bad.extend([
            Call::CompletedIntegratorStep {
                inst: B,
                null_outs: true,
            },
            reset(B),
        ]);
        bad.extend(init(B));
        bad.extend([
            Call::UpdateDiscreteStates {
                inst: B,
                null_outs: true,
            },
            reset(B),
        ]);
        bad.extend(init(B));
        bad.extend([Call::EnterEventMode { inst: B }, reset(B)]);
        if info.number_of_states() > 0 {
            bad.extend(me_to_ct(B));
            bad.extend([
                Call::SetContinuousStates {
                    inst: B,
                    x: StatesArg::All(f64::NAN),
                    n: NArg::Exact,
                },
                reset(B),
            ]);
        }
        bad.push(check(B));
        all.push((
            "fmi3_me_hostile",
            bad,
            vec![
                "fmi3DoStep(B, t 0, h 0.001, null outs false) -> Error",
                "fmi3SetTime(B, -1) -> Error",
                "fmi3SetTime(B, NaN) -> Error",
                "fmi3SetContinuousStates(B",
                "fmi3Derivatives(B",
                "fmi3GetNumberOfContinuousStates(B, null true) -> Error",
                "fmi3CompletedIntegratorStep(B, null outs true) -> Error",
                "fmi3UpdateDiscreteStates(B, null outs true) -> Error",
                "fmi3EnterEventMode(B) -> Error",
            ],
        ));
    }
    all
}

/// The bytes of [`Call::Advance`] on slot A with `k` (1..=4).
fn adv(k: u8) -> [u8; 3] {
    [0, 40, k - 1]
}

/// The FMI 3.0 seeds of an FMU's fuzz target (without the leading
/// [`FUZZ_TAG`](super::FUZZ_TAG)): byte strings that [`super::decode`] turns into a master's
/// runs, from which libFuzzer mutates: a Co-Simulation run, a Model Exchange run (event
/// iterations, Continuous-Time Mode, events), two instances stepping in turn.
pub fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    let check = [0u8, 38];
    let mut cs: Vec<u8> = (0..30).flat_map(|_| adv(2)).collect();
    cs.extend(check);
    let mut me = vec![0u8, 39, 0, 1];
    for _ in 0..10 {
        for k in [3, 2, 4, 1] {
            me.extend(adv(k));
        }
    }
    me.extend(check);
    let mut two = vec![0u8, 39, 6, 0];
    for _ in 0..15 {
        two.extend(adv(2));
        two.extend([6, 40, 1]);
    }
    two.extend(check);
    two.extend([6, 38]);
    vec![("cs_master", cs), ("me_master", me), ("two_instances", two)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seeds decode to what their names say.
    #[test]
    fn seeds_decode_to_master_runs() {
        let seeds = seeds();
        let calls =
            |name: &str| super::super::decode(&seeds.iter().find(|s| s.0 == name).unwrap().1);
        let cs = calls("cs_master");
        assert_eq!(cs.len(), 31);
        assert!(cs[..30].iter().all(|c| matches!(
            c,
            Call::Advance {
                inst: Inst::A,
                k: 2
            }
        )));
        let me = calls("me_master");
        assert_eq!(
            me[0],
            Call::Instantiate {
                slot: Inst::A,
                args: InstantiateArgs::ME
            }
        );
        assert!(matches!(
            me[1],
            Call::Advance {
                inst: Inst::A,
                k: 3
            }
        ));
        let two = calls("two_instances");
        assert_eq!(
            two[0],
            Call::Instantiate {
                slot: Inst::B,
                args: InstantiateArgs::CS
            }
        );
        assert!(matches!(
            two[2],
            Call::Advance {
                inst: Inst::B,
                k: 2
            }
        ));
        assert!(matches!(two.last(), Some(Call::Check { inst: Inst::B })));
    }
}
