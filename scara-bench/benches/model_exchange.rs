//! Model Exchange: the plant's right-hand side through its C ABI against the same function
//! direct in Rust, and the ME closed loop's wall time per simulated second beside the
//! Co-Simulation one. `cargo xtask bench` runs this with the other benchmarks of
//! `scara-bench` and writes the report's "Model Exchange" section.
//!
//! Timings (criterion, one group each, baselines in the same binary right after the ABI
//! rows):
//! - `me/plant/abi/set_time+set_states+get_derivatives`: what an ME importer's integrator does
//!   per evaluation of `f`: `fmi2SetTime(t)` (t increasing), `fmi2SetContinuousStates(x)`,
//!   `fmi2GetDerivatives(dx)` on the packaged `ScaraPlant.so`, `x` the paper motion's states
//!   (`scara-reference/src/reference.rs`, 1 000 points of its 1 s, in turn) and the torques
//!   of the paper motion at 0.12 s set once;
//! - `me/plant/abi/get_derivatives`: `fmi2GetDerivatives` alone, at one state;
//! - `me/plant/direct/rhs`: the same right-hand side in Rust, [`rhs`] with the plant's
//!   default [`Coefficients`] on the same states and torques: what `fmi2GetDerivatives`
//!   computes behind the boundary;
//! - `me/plant/direct/rhs_one_state`: [`rhs`] at the one state of the `get_derivatives` row;
//! - `me/closed_loop/cs_gauss_seidel`: one whole 1-s closed-loop run of the paper (default
//!   parameters, IMC, internal 30° step at 0.1 s) through `scara-master`'s Co-Simulation
//!   master (`scara_master::run_scenario`, Gauss-Seidel at h = 1 ms: instantiation to
//!   termination, the rows recorded);
//! - `me/closed_loop/me_dop853_rtol<r>`: the same run through its Model Exchange master
//!   (`scara_master::model_exchange::run_me`: DOP853 between the controller's sample events,
//!   every evaluation through the three ME calls above), at the default tolerance (rtol 1e-10,
//!   atol 1e-12, the one of the equivalence tests) and at rtol 1e-6, atol 1e-8 (a typical
//!   importer's).
//!
//! Not timings (to `$SCARA_BENCH_OUT/me.tsv`): the alternating rounds of 1 000 ABI evaluations
//! and 1 000 direct ones (`rounds/abi`, `rounds/direct`, medians; `rounds/*_min`, the fastest
//! round of each; `rounds/ratio`, the median of each round's ABI / direct; ns per
//! evaluation), as `abi.rs`'s interleaved loops; and for each ME run its counts
//! (`me/<tolerance>/events`, `…/steps`, `…/evaluations`) and its largest `|θ1 − θ1 of the
//! CS run|` on the 1 ms grid (rad).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode};
use scara_bench::report::{bench_mode, record};
use scara_bench::{Fmus, H, Instance, STEPS_PER_RUN};
use scara_master::model_exchange::{MeStats, Tolerance, run_me};
use scara_master::{Fmu as MasterFmu, Scenario, run_scenario};
use scara_plant::dynamics::{Coefficients, ScaraParams};
use scara_plant::integrator::rhs;
use scara_reference::reference::{PAPER_MOTION, Params};

/// The time of the paper motion whose torques the per-call rows hold (s): during the step's
/// transient, where both torques are non-zero.
const TORQUE_TIME: f64 = 0.12;

/// The ME tolerances of the closed-loop rows: (name, rtol, atol).
const TOLERANCES: [(&str, f64, f64); 2] = [("rtol1e-10", 1e-10, 1e-12), ("rtol1e-6", 1e-6, 1e-8)];

/// The paper motion's states at the communication points of its 1 s, and its torques at
/// [`TORQUE_TIME`].
fn paper_states() -> (Vec<[f64; 4]>, [f64; 2]) {
    let states = (0..STEPS_PER_RUN)
        .map(|k| PAPER_MOTION.state(k as f64 * H))
        .collect();
    (states, PAPER_MOTION.torque(&Params::default(), TORQUE_TIME))
}

/// A Model Exchange instance of the packaged plant in Continuous-Time Mode at t = 0, its
/// torques set to `tau`.
fn plant_in_continuous_time(fmus: &Fmus, tau: [f64; 2]) -> Instance {
    let mut p = fmus.plant.instantiate_me("plant").expect("instantiate ME");
    p.initialize(0.0).expect("initialize");
    p.enter_continuous_time_mode()
        .expect("enter continuous-time mode");
    let taus = [
        scara_plant::variables::vr::TAU1,
        scara_plant::variables::vr::TAU2,
    ];
    p.set_real(&taus, &tau).expect("set the torques");
    p
}

/// The time of evaluation `n` (s): increasing, so `fmi2SetTime` never goes back.
#[inline]
fn eval_time(n: u64) -> f64 {
    n as f64 * 1e-9
}

fn per_call(c: &mut Criterion, fmus: &Fmus) {
    let (states, tau) = paper_states();
    let k = Coefficients::of(&ScaraParams::default());
    let mut plant = plant_in_continuous_time(fmus, tau);
    let mut g = c.benchmark_group("me/plant");
    let mut n: u64 = 0;
    g.bench_function("abi/set_time+set_states+get_derivatives", |b| {
        let mut dx = [0.0; 4];
        b.iter(|| {
            let x = &states[(n % STEPS_PER_RUN as u64) as usize];
            n += 1;
            plant.set_time(eval_time(n)).expect("set time");
            plant
                .set_continuous_states(black_box(x))
                .expect("set states");
            plant.get_derivatives(&mut dx).expect("derivatives");
            black_box(&dx);
        })
    });
    let one = states[STEPS_PER_RUN / 8];
    n += 1;
    plant.set_time(eval_time(n)).expect("set time");
    plant.set_continuous_states(&one).expect("set states");
    g.bench_function("abi/get_derivatives", |b| {
        let mut dx = [0.0; 4];
        b.iter(|| {
            plant.get_derivatives(&mut dx).expect("derivatives");
            black_box(&dx);
        })
    });
    g.bench_function("direct/rhs", |b| {
        let mut i = 0;
        b.iter(|| {
            let dx = rhs(black_box(&k), black_box(&states[i]), black_box(&tau));
            i = (i + 1) % STEPS_PER_RUN;
            black_box(dx)
        })
    });
    g.bench_function("direct/rhs_one_state", |b| {
        b.iter(|| black_box(rhs(black_box(&k), black_box(&one), black_box(&tau))))
    });
    g.finish();
}

/// Alternating rounds of [`STEPS_PER_RUN`] evaluations through the ABI (SetTime,
/// SetContinuousStates, GetDerivatives) and direct ([`rhs`]), so that both see the same
/// machine state: medians, fastest rounds and the median per-round ratio to `me.tsv`.
fn rounds(fmus: &Fmus, rounds: usize) {
    let (states, tau) = paper_states();
    let k = Coefficients::of(&ScaraParams::default());
    let mut plant = plant_in_continuous_time(fmus, tau);
    let (mut ta, mut td) = (Vec::new(), Vec::new());
    let mut n: u64 = 0;
    let mut sum = 0.0;
    for _ in 0..rounds {
        let mut dx = [0.0; 4];
        let start = Instant::now();
        for x in &states {
            n += 1;
            plant.set_time(eval_time(n)).expect("set time");
            plant
                .set_continuous_states(black_box(x))
                .expect("set states");
            plant.get_derivatives(&mut dx).expect("derivatives");
            sum += dx[2];
        }
        ta.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        for x in &states {
            sum += rhs(black_box(&k), black_box(x), black_box(&tau))[2];
        }
        td.push(start.elapsed().as_secs_f64());
    }
    black_box(sum);
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let ratio = median(ta.iter().zip(&td).map(|(a, d)| a / d).collect());
    let ns = |t: f64| t / STEPS_PER_RUN as f64 * 1e9;
    let fastest = |v: &[f64]| ns(v.iter().copied().fold(f64::INFINITY, f64::min));
    let (a_min, d_min) = (fastest(&ta), fastest(&td));
    let (a, d) = (ns(median(ta)), ns(median(td)));
    for (key, v) in [
        ("abi", a),
        ("direct", d),
        ("abi_min", a_min),
        ("direct_min", d_min),
    ] {
        record("me.tsv", &format!("rounds/{key}"), format!("{v:.2}"));
    }
    record("me.tsv", "rounds/ratio", format!("{ratio:.4}"));
    record("me.tsv", "rounds/count", rounds);
    println!(
        "ME right-hand side, {rounds} alternating rounds: medians ABI {a:.1} ns, direct {d:.1} \
         ns per evaluation (ratio {ratio:.2}); fastest rounds {a_min:.1} ns, {d_min:.1} ns \
         ({:.2})",
        a_min / d_min
    );
}

/// The packaged plant and controller as `scara-master` imports them.
fn master_fmus() -> (MasterFmu, MasterFmu) {
    scara_master::ensure_fmus().expect("packaged FMUs (cargo xtask fmu)");
    let load = |id: &str| {
        MasterFmu::load(scara_master::archive::fmu_path(id)).expect("the packaged archive")
    };
    (load("ScaraPlant"), load("ScaraController"))
}

/// The ME run at `tol` over 1 s: its θ1 on the 1 ms grid and its counts.
fn me_run(plant: &MasterFmu, controller: &MasterFmu, tol: Tolerance) -> (Vec<f64>, MeStats) {
    let (run, stats) = run_me(plant, controller, None, &Scenario::default(), H, 1.0, tol)
        .expect("the ME closed loop");
    (run.rows.iter().map(|r| r.theta[0]).collect(), stats)
}

fn closed_loop(c: &mut Criterion) {
    let (plant, controller) = master_fmus();
    let scenario = Scenario::default();
    let cs = || run_scenario(&plant, &controller, &scenario, H, 1.0).expect("the CS loop");
    let cs_theta1: Vec<f64> = cs().rows.iter().map(|r| r.theta[0]).collect();
    for (name, rtol, atol) in TOLERANCES {
        let (theta1, stats) = me_run(&plant, &controller, Tolerance { rtol, atol });
        assert_eq!(theta1.len(), cs_theta1.len(), "ME and CS rows on one grid");
        let worst = theta1
            .iter()
            .zip(&cs_theta1)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        record("me.tsv", &format!("me/{name}/events"), stats.events);
        record("me.tsv", &format!("me/{name}/steps"), stats.steps);
        record(
            "me.tsv",
            &format!("me/{name}/evaluations"),
            stats.evaluations,
        );
        record(
            "me.tsv",
            &format!("me/{name}/theta1_vs_cs"),
            format!("{worst:e}"),
        );
        println!(
            "ME closed loop, {name}: {} events, {} steps, {} evaluations; max |θ1 − θ1 CS| = \
             {worst:.1e} rad",
            stats.events, stats.steps, stats.evaluations
        );
    }

    let mut g = c.benchmark_group("me/closed_loop");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    g.bench_function("cs_gauss_seidel", |b| b.iter(|| black_box(cs())));
    for (name, rtol, atol) in TOLERANCES {
        g.bench_function(format!("me_dop853_{name}"), |b| {
            b.iter(|| black_box(me_run(&plant, &controller, Tolerance { rtol, atol })))
        });
    }
    g.finish();
}

fn main() {
    let fmus = Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    rounds(&fmus, if bench_mode() { 2000 } else { 2 });
    let mut c = Criterion::default().configure_from_args();
    per_call(&mut c, &fmus);
    closed_loop(&mut c);
    c.final_summary();
}
