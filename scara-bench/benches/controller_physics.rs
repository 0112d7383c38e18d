//! The controller called directly in Rust (no FMI layer). `cargo xtask bench` runs this with
//! `scara-bench`'s ABI benchmarks and writes the report.
//!
//! Timings, per communication step of h = 1 ms with the measured angles of the paper's motion
//! (`scara-reference/src/reference.rs`; 1 s, then initialized again, not timed), for the default
//! IMC (classical realisation), the literal IMC structure and PID:
//! - `direct/controller/<mode>/set_real_2+do_step`: the model behind the FMU (`CoSimModel`)
//!   doing what `fmi2SetReal([theta1, theta2])` and `fmi2DoStep` ask of it;
//! - `direct/controller/imc/get_real_2`, `…/set_real_2`: what `fmi2GetReal([tau1, tau2])` and
//!   `fmi2SetReal([theta1, theta2])` ask of it.
//!
//! The ABI benchmark of the same calls minus these is the cost of the FMI layer.

use std::hint::black_box;

use criterion::Criterion;
use fmi2_export::{CoSimModel, VariableAccess, at_start};
use scara_bench::{H, STEPS_PER_RUN as STEPS, time_runs};
use scara_controller::model::ScaraController;
use scara_controller::variables::{mode, structure, vr};
use scara_reference::reference::PAPER_MOTION;

/// The measured angles of the paper motion at the communication points.
fn angles() -> Vec<[f64; 2]> {
    (0..STEPS)
        .map(|k| {
            let x = PAPER_MOTION.state(k as f64 * H);
            [x[0], x[1]]
        })
        .collect()
}

/// An initialized controller with `mode` and `structure`, default parameters otherwise.
fn fresh(mode: i32, structure: i32) -> ScaraController {
    let mut m = at_start::<ScaraController>().unwrap();
    m.set_integer(vr::MODE, mode).expect("vr");
    m.set_integer(vr::STRUCTURE, structure).expect("vr");
    m.enter_initialization(0.0).expect("init");
    m.exit_initialization(0.0).expect("init");
    m
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let ys = angles();
    let mut g = c.benchmark_group("direct/controller");
    for (name, mode, structure) in [
        ("imc", mode::IMC, structure::CLASSICAL),
        ("imc_literal", mode::IMC, structure::LITERAL),
        ("pid", mode::PID, structure::CLASSICAL),
    ] {
        g.bench_function(format!("{name}/set_real_2+do_step"), |b| {
            b.iter_custom(|iters| {
                time_runs(
                    iters,
                    &mut fresh(mode, structure),
                    |m| *m = fresh(mode, structure),
                    |m, k| {
                        let y = black_box(ys[k]);
                        // Opaque to the optimizer: nothing is hoisted across calls, as through
                        // the ABI.
                        let m = black_box(m);
                        m.set_real(vr::THETA1, y[0]).expect("vr");
                        m.set_real(vr::THETA2, y[1]).expect("vr");
                        m.do_step(k as f64 * H, H).expect("step");
                    },
                )
            })
        });
    }
    let mut m = fresh(mode::IMC, structure::CLASSICAL);
    m.do_step(0.0, H).expect("step");
    g.bench_function("imc/get_real_2", |b| {
        b.iter(|| {
            let m = black_box(&mut m);
            black_box(m.get_real(black_box(vr::TAU1)));
            black_box(m.get_real(black_box(vr::TAU2)));
        })
    });
    g.bench_function("imc/set_real_2", |b| {
        let mut k = 0;
        b.iter(|| {
            let y = black_box(ys[k]);
            let m = black_box(&mut m);
            m.set_real(black_box(vr::THETA1), y[0]).expect("vr");
            m.set_real(black_box(vr::THETA2), y[1]).expect("vr");
            k = (k + 1) % STEPS;
        })
    });
    g.finish();
    c.final_summary();
}
