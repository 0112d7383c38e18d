//! The plant's physics called directly in Rust (no FMI layer), and the work-precision of its
//! integrator settings. `cargo xtask bench` runs this with `scara-bench`'s ABI benchmarks and
//! writes the report.
//!
//! Timings (one communication step of h = 1 ms along the paper's motion: torques of
//! `scara-reference/src/reference.rs` sampled every 1 ms and held; 1 s of motion, then from
//! rest again):
//! - `direct/plant/integrate`: [`integrate`] at the default `max_step`;
//! - `direct/plant/set_real_2+do_step`, `…/get_real_2`, `…/set_real_2`: the model behind the FMU
//!   (`CoSimModel`) doing what `fmi2SetReal`/`fmi2DoStep`/`fmi2GetReal` ask of it, without the C
//!   boundary: the ABI benchmark minus this is the cost of the FMI layer;
//! - `wp/<method>/max_step=…`: time per step of the plant's method (RK6) at several
//!   `max_step`, and of classic RK4 and DOP853 for comparison (same stepping code and
//!   right-hand side).
//!
//! Not timings (to `$SCARA_BENCH_OUT/wp.tsv`): for each setting, the largest joint-angle error
//! over 1 s against the Gragg-Bulirsch-Stoer reference (rtol 1e-14) on the three motions.

use std::hint::black_box;
use std::time::Duration;

use criterion::Criterion;
use fmi2_export::{CoSimModel, VariableAccess, at_start};
use nalgebra::Vector2;
use scara_bench::report::{bench_mode, record};
use scara_bench::{H, STEPS_PER_RUN as STEPS, time_runs};
use scara_plant::dynamics::ScaraParams;
use scara_plant::integrator::{RK6, State, Tableau, integrate, integrate_with};
use scara_plant::model::ScaraPlant;
use scara_plant::variables::{DEFAULT_MAX_STEP, vr};
use scara_reference::reference::{self as reference, MOTIONS, Motion, PAPER_MOTION};
use tableaus::{DOP853, RK4};

/// The comparison methods, shared with `scara-plant`'s `tests/dynamics.rs` (not shipped in
/// the FMU).
#[path = "../../plant-fmu/scara-plant/tests/tableaus/mod.rs"]
mod tableaus;

fn torques(motion: &Motion) -> Vec<Vector2<f64>> {
    let p = reference::Params::default();
    (0..STEPS)
        .map(|k| Vector2::from(motion.torque(&p, k as f64 * H)))
        .collect()
}

/// Times `step` over the paper motion's torques, from rest every 1 s (the reset not timed).
fn time_steps(
    iters: u64,
    taus: &[Vector2<f64>],
    mut step: impl FnMut(&State, &Vector2<f64>) -> State,
) -> Duration {
    time_runs(
        iters,
        &mut State::zeros(),
        |x| *x = State::zeros(),
        |x, k| *x = step(black_box(x), &taus[k]),
    )
}

/// The largest joint-angle error of `step` over 1 s on each motion, against the reference.
fn errors(mut step: impl FnMut(&State, &Vector2<f64>) -> State) -> Vec<f64> {
    let rp = reference::Params::default();
    MOTIONS
        .iter()
        .map(|(_, m)| {
            let want = reference::simulate_held(&rp, m, [0.0; 4], H, STEPS);
            let mut x = State::zeros();
            let mut worst: f64 = 0.0;
            for (k, tau) in torques(m).iter().enumerate() {
                x = step(&x, tau);
                worst = worst
                    .max((x[0] - want[k + 1][0]).abs())
                    .max((x[1] - want[k + 1][1]).abs());
            }
            worst
        })
        .collect()
}

fn direct(c: &mut Criterion) {
    let p = ScaraParams::default();
    let taus = torques(&PAPER_MOTION);
    let mut g = c.benchmark_group("direct/plant");
    g.bench_function("integrate", |b| {
        b.iter_custom(|iters| {
            time_steps(iters, &taus, |x, tau| {
                integrate(&p, x, tau, H, black_box(DEFAULT_MAX_STEP)).expect("finite")
            })
        })
    });

    let fresh = || {
        let mut m = at_start::<ScaraPlant>().unwrap();
        m.exit_initialization(0.0).expect("init");
        m
    };
    let mut m = fresh();
    g.bench_function("set_real_2+do_step", |b| {
        b.iter_custom(|iters| {
            time_runs(
                iters,
                &mut m,
                |m| *m = fresh(),
                |m, k| {
                    let tau = black_box(taus[k]);
                    // Opaque to the optimizer: nothing is hoisted across calls, as through
                    // the ABI.
                    let m = black_box(m);
                    m.set_real(vr::TAU1, tau[0]).expect("vr");
                    m.set_real(vr::TAU2, tau[1]).expect("vr");
                    m.do_step(k as f64 * H, H).expect("step");
                },
            )
        })
    });
    g.bench_function("get_real_2", |b| {
        b.iter(|| {
            let m = black_box(&mut m);
            black_box(m.get_real(black_box(vr::THETA1)));
            black_box(m.get_real(black_box(vr::THETA2)));
        })
    });
    g.bench_function("set_real_2", |b| {
        let mut k = 0;
        b.iter(|| {
            let tau = black_box(taus[k]);
            let m = black_box(&mut m);
            m.set_real(black_box(vr::TAU1), tau[0]).expect("vr");
            m.set_real(black_box(vr::TAU2), tau[1]).expect("vr");
            k = (k + 1) % STEPS;
        })
    });
    g.finish();
}

fn work_precision(c: &mut Criterion) {
    let p = ScaraParams::default();
    let taus = torques(&PAPER_MOTION);
    let mut g = c.benchmark_group("wp");
    // The plant's method at several max_step, and the two others at 1..10 sub-steps per
    // 1 ms, all through the same stepping code and right-hand side.
    let settings: Vec<(&Tableau, f64)> = [1e-3, 5e-4, 2.5e-4, 1e-4]
        .into_iter()
        .map(|m| (&RK6, m))
        .chain(
            [1, 2, 3, 4, 5, 10]
                .into_iter()
                .map(|n| (&RK4, H / f64::from(n))),
        )
        .chain([1, 2].into_iter().map(|n| (&DOP853, H / f64::from(n))))
        .collect();
    for (method, max_step) in settings {
        let step = |x: &State, tau: &Vector2<f64>| {
            integrate_with(method, &p, x, tau, H, black_box(max_step)).expect("finite")
        };
        let substeps = scara_plant::integrator::substeps(H, max_step);
        let id = format!("{}/max_step={max_step:.3e}", method.name);
        g.bench_function(&id, |b| {
            b.iter_custom(|iters| time_steps(iters, &taus, step))
        });
        if bench_mode() {
            let e = errors(step);
            let default = std::ptr::eq(method, &RK6) && max_step == DEFAULT_MAX_STEP;
            record(
                "wp.tsv",
                &id,
                format!(
                    "{}\t{default}\t{:e}\t{:e}\t{:e}",
                    method.stages() * substeps as usize,
                    e[0],
                    e[1],
                    e[2]
                ),
            );
        }
    }
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    direct(&mut c);
    work_precision(&mut c);
    c.final_summary();
}
