//! What can make one step slower than the others, measured on this machine (issue 30,
//! "Worst case"): `docs/performance.md`, "Worst-case sources", gives the numbers and what was
//! done about each.
//!
//! ```sh
//! cargo run --release -p scara-bench --example worst_case [-- STEPS]
//! ```
//!
//! 1. **Subnormal numbers in the states.** The coupled models (`scara_bench::direct`, the
//!    same code as the packaged FMUs) run one long run of `STEPS` steps (default 10⁷: 10⁴ s
//!    at 1 ms); after every step each `f64` of both models' own state (the leading `f64`s of
//!    their `CoSimModel::write_state`, in the order of their `model_state!` lists: the
//!    plant's θ, ω and the torques it holds, the controller's filter, held values, states
//!    and predictors) is tested for being subnormal (non-zero and below `f64::MIN_POSITIVE`):
//!    how many steps had any, the first step of each, and the smallest non-zero magnitude.
//! 2. **The cost of subnormal arithmetic** on this CPU: each model's `do_step` with its
//!    states and inputs of a normal and of a subnormal magnitude, and the plant's with its
//!    relative angle `θ2 − θ1` beyond `libm::sincos`'s fast argument reduction, the best of
//!    20 rounds (ns per step).
//! 3. **`sin`/`cos`/`expm1` across argument ranges**: `libm::sincos` (the plant's, of
//!    `θ2 − θ1`), std's `sin_cos` (glibc's, the trajectory's) and std's `exp_m1` (glibc's
//!    `expm1`, the controller's reference filter, argument `−(t − t_s)/T_r`), ns per call,
//!    the best of 20 rounds of 10⁴ calls at arguments of each magnitude.
//!
//! Prints tab-separated tables; asserts nothing.

use std::hint::black_box;
use std::time::Instant;

use fmi2_export::{CoSimModel, StateWriter, VariableAccess, at_start};
use scara_bench::direct::DirectCoupled;
use scara_controller::model::ScaraController;
use scara_plant::model::ScaraPlant;

/// The leading `f64`s of `ScaraPlant`'s own state, in its `model_state!` order.
const PLANT_STATE: [&str; 8] = [
    "theta1",
    "theta2",
    "omega1",
    "omega2",
    "previous tau1",
    "previous tau2",
    "previous tau_time",
    "first early torques",
];

/// The leading `f64`s of `ScaraController`'s own state, in its `model_state!` order (the
/// controller state `x` padded to 16, the two predictors 10 each).
fn controller_state() -> Vec<String> {
    let mut names: Vec<String> = [
        "theta1_ref_filtered",
        "theta2_ref_filtered",
        "held theta1_ref",
        "held theta2_ref",
        "held theta1",
        "held theta2",
        "time",
        "last step tau1",
        "last step tau2",
        "last step time",
        "early torque 1",
        "early torque 2",
        "early input r1",
        "early input r2",
        "early input y1",
        "early input y2",
        "prediction miss",
    ]
    .map(str::to_owned)
    .to_vec();
    names.extend((0..16).map(|i| format!("controller state x{i}")));
    names.extend((0..10).map(|i| format!("delay predictor state {i}")));
    names.extend((0..10).map(|i| format!("lag-0 predictor state {i}")));
    names
}

fn subnormal(v: f64) -> bool {
    v != 0.0 && v.abs() < f64::MIN_POSITIVE
}

/// The first `n` little-endian `f64`s of a model's own state.
fn leading_f64s(model: &impl CoSimModel, n: usize) -> Vec<f64> {
    let mut w = StateWriter::default();
    model.write_state(&mut w);
    let bytes = w.into_bytes();
    assert!(
        bytes.len() >= 8 * n,
        "the own state has fewer than {n} f64s"
    );
    bytes[..8 * n]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

/// Part 1: subnormal values over one long run of the coupled models.
fn subnormals(steps: usize) {
    let controller_names = controller_state();
    let names: Vec<String> = PLANT_STATE
        .iter()
        .map(|n| format!("plant {n}"))
        .chain(controller_names.iter().map(|n| format!("controller {n}")))
        .collect();
    let mut count = vec![0_u64; names.len()];
    let mut first = vec![None::<usize>; names.len()];
    let mut smallest = vec![f64::INFINITY; names.len()];
    let mut steps_with_any = 0_u64;
    let mut c = DirectCoupled::new().expect("models at their defaults");
    for k in 0..steps {
        c.step().expect("step");
        let (plant, controller) = c.models();
        let mut values = leading_f64s(plant, PLANT_STATE.len());
        values.extend(leading_f64s(controller, controller_names.len()));
        let mut any = false;
        for (i, &v) in values.iter().enumerate() {
            if v != 0.0 {
                smallest[i] = smallest[i].min(v.abs());
            }
            if subnormal(v) {
                any = true;
                count[i] += 1;
                first[i].get_or_insert(k + 1);
            }
        }
        steps_with_any += u64::from(any);
    }
    println!(
        "# 1. subnormal values over {steps} steps ({} s at 1 ms): {steps_with_any} steps \
         with any",
        steps as f64 * 1e-3
    );
    println!("value\tsteps subnormal\tfirst at step\tsmallest |value| > 0");
    for i in 0..names.len() {
        if count[i] > 0 || smallest[i] < 1e-200 {
            println!(
                "{}\t{}\t{}\t{:e}",
                names[i],
                count[i],
                first[i].map_or("-".to_owned(), |f| f.to_string()),
                smallest[i]
            );
        }
    }
}

/// The best of 20 rounds of `f` (which does `per_round` calls), in ns per call.
fn best_of(per_round: usize, mut f: impl FnMut()) -> f64 {
    (0..20)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_nanos() as f64 / per_round as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// A model at its defaults with the Real variables `set` (vr, value) set before
/// initialization, initialized at `t = 0`.
fn initialized<M: CoSimModel + VariableAccess>(set: &[(u32, f64)]) -> M {
    let mut m = at_start::<M>().expect("defaults");
    m.enter_initialization(0.0).expect("enter initialization");
    for &(vr, v) in set {
        m.set_real(vr, v).expect("a Real variable");
    }
    m.exit_initialization(0.0).expect("exit initialization");
    m
}

/// The best of 20 rounds of [`STEPS_PER_ROUND`] steps of 1 ms of clones of `model`, the inputs
/// `inputs` set before each step (ns per step).
fn step_cost<M: CoSimModel + VariableAccess + Clone>(model: &M, inputs: &[(u32, f64)]) -> f64 {
    (0..20)
        .map(|_| {
            let mut m = model.clone();
            let mut t = 0.0;
            let start = Instant::now();
            for _ in 0..STEPS_PER_ROUND {
                for &(vr, v) in inputs {
                    m.set_real(vr, v).expect("an input");
                }
                black_box(&mut m).do_step(t, 1e-3).expect("step");
                t += 1e-3;
            }
            start.elapsed().as_nanos() as f64 / STEPS_PER_ROUND as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// Steps per round of [`step_cost`]: 1 s at 1 ms, short enough that the states stay at the
/// magnitude they start at.
const STEPS_PER_ROUND: usize = 1000;

/// Part 2: each model's `do_step` (1 ms) with its states and inputs of a normal magnitude
/// (1e-3) and of a subnormal one (1e-310): the controller with its angles set to `±s` and
/// its reference step moved beyond the run (its states then follow `Γ w` of that size), the
/// plant started at `θ = [0.5, s]`, `ω = [s, −s]` under `τ = [s, −s]`.
fn subnormal_cost() {
    use scara_controller::variables::vr as cvr;
    use scara_plant::variables::vr as pvr;
    println!("# 2. the cost of subnormal states (ns per do_step, best of 20 rounds of 1 s)");
    println!("model\tnormal (1e-3)\tsubnormal (1e-310)");
    let controller = |s: f64| {
        let c: ScaraController = initialized(&[(cvr::STEP_TIME, 1e6)]);
        step_cost(&c, &[(cvr::THETA1, s), (cvr::THETA2, -s)])
    };
    println!(
        "controller (IMC, 4 states)\t{:.1}\t{:.1}",
        controller(1e-3),
        controller(1e-310)
    );
    let plant = |s: f64| {
        let p: ScaraPlant = initialized(&[
            (pvr::THETA1_START, 0.5),
            (pvr::THETA2_START, s),
            (pvr::OMEGA1_START, s),
            (pvr::OMEGA2_START, -s),
        ]);
        step_cost(&p, &[(pvr::TAU1, s), (pvr::TAU2, -s)])
    };
    println!(
        "plant (RK6, 7 stages)\t{:.1}\t{:.1}",
        plant(1e-3),
        plant(1e-310)
    );
    // The plant's one trigonometric argument, θ2 − θ1, beyond libm's fast argument reduction
    // (Payne-Hanek above 2^20 π/2 ≈ 1.6e6 rad): only a run that has diverged gets there.
    let far = |q: f64| {
        let p: ScaraPlant = initialized(&[
            (pvr::THETA1_START, 0.0),
            (pvr::THETA2_START, q),
            (pvr::OMEGA1_START, 1e-3),
            (pvr::OMEGA2_START, -1e-3),
        ]);
        step_cost(&p, &[(pvr::TAU1, 1e-3), (pvr::TAU2, -1e-3)])
    };
    println!("model\ttheta2 - theta1 = 0.5 rad\t1e7 rad\t1e15 rad");
    println!(
        "plant (RK6, 7 stages)\t{:.1}\t{:.1}\t{:.1}",
        far(0.5),
        far(1e7),
        far(1e15)
    );
}

/// Part 3: the libm calls across argument magnitudes.
fn arguments() {
    const N: usize = 10_000;
    println!("# 3. ns per call by argument (best of 20 rounds of {N} calls)");
    println!("argument\tlibm::sincos\tstd sin_cos (glibc)");
    for x in [0.5, 3.0, 100.0, 1e4, 1e5, 1e6, 1e7, 1e9, 1e15, 1e100, 1e300] {
        // Arguments that vary a little, so that no call is predicted from the last.
        let args: Vec<f64> = (0..N).map(|i| x * (1.0 + i as f64 * 1e-9)).collect();
        let libm = best_of(N, || {
            for &a in &args {
                black_box(libm::sincos(black_box(a)));
            }
        });
        let std = best_of(N, || {
            for &a in &args {
                black_box(black_box(a).sin_cos());
            }
        });
        println!("{x:e}\t{libm:.1}\t{std:.1}");
    }
    println!("argument\tstd exp_m1 (glibc expm1)");
    for x in [
        -1e-3, -0.1, -1.0, -10.0, -37.0, -40.0, -100.0, -1e3, -1e5, -1e7,
    ] {
        let args: Vec<f64> = (0..N).map(|i| x * (1.0 + i as f64 * 1e-9)).collect();
        let t = best_of(N, || {
            for &a in &args {
                black_box(black_box(a).exp_m1());
            }
        });
        println!("{x:e}\t{t:.1}");
    }
}

fn main() {
    let steps = std::env::args()
        .nth(1)
        .map_or(10_000_000, |a| a.parse().expect("STEPS: a number of steps"));
    arguments();
    subnormal_cost();
    subnormals(steps);
}
