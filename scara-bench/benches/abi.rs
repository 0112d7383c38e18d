//! The packaged FMUs through their C ABI (`dlopen`ed from `target/fmu/*.fmu`), per call and at
//! scale. `cargo xtask bench` runs this with the physics benchmarks of `plant-fmu` and
//! `controller-fmu` (the same work called directly in Rust) and writes the report.
//!
//! Timings:
//! - `abi/plant/set_real_2`, `abi/plant/get_real_2`: `fmi2SetReal([tau1, tau2])`,
//!   `fmi2GetReal([theta1, theta2])`.
//! - `abi/plant/set_real_2+do_step`: the paper motion's torque
//!   (`scara-reference/src/reference.rs`, sampled every 1 ms) set, then
//!   `fmi2DoStep(h = 1 ms)`; 1 s of motion, then reset.
//! - `abi/controller/…`: the same for the controller, its inputs the paper motion's angles.
//! - `abi/coupled/step`: one Gauss-Seidel step of the closed loop, the connections of
//!   `scara_system::ROBOT` (get θ, set θ, get τ and its time stamp `tau_time`, set them, two
//!   DoSteps), the paper's 1 s experiment, repeated.
//! - `plain/step`: the same step as a plain loop of the same arithmetic
//!   (`scara_bench::plain`), timed right after `abi/coupled/step` by the same harness: the
//!   baseline of the `coupled / plain` ratio.
//! - `scale/*/instantiate+init+free`: one instance's whole life without steps.
//! - `scale/batch_1000_runs`: 1 000 independent coupled 1-s runs on all cores.
//!
//! Not timings (to `$SCARA_BENCH_OUT/abi.tsv`): heap bytes per live instance (glibc
//! `mallinfo2` before and after 200 initialized instances that took one step); and the two
//! loops interleaved, `interleaved/coupled` and `interleaved/plain` (ns per step): the median
//! over rounds of one 1-s run of each, back to back, so both see the same machine state, and
//! `interleaved/ratio`, the median over the rounds of each round's coupled / plain; likewise
//! `interleaved/direct`, the same loop on the models in Rust (`scara_bench::direct`), and
//! `interleaved/layer`, the median of each round's coupled / direct; and the fastest round of
//! each loop, `interleaved/*_min` (ns per step), whose ratios are the report's verdicts: the
//! load of a shared machine only adds time, and more to the coupled step's boundary code than
//! to the plain loop's latency-bound arithmetic, so the fastest of many alternating rounds
//! measures each loop on an undisturbed core.
//!
//! With `SCARA_BENCH_ONLY=interleaved` only the interleaved loops run (`cargo xtask bench
//! --layer-checks`, which points `CARGO_TARGET_DIR` at other builds of the archives).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode};
use scara_bench::direct::DirectCoupled;
use scara_bench::plain::Plain;
use scara_bench::report::{bench_mode, record};
use scara_bench::{Coupled, Fmus, H, LOOP, STEPS_PER_RUN, batch, cores, time_runs};
use scara_reference::reference::{PAPER_MOTION, Params};

/// The value references of the per-call benchmarks, from the loop of `scara_system::ROBOT`
/// ([`LOOP`]): the plant's inputs `tau1`, `tau2` and outputs `theta1`, `theta2`, the
/// controller's inputs `theta1`, `theta2` and outputs `tau1`, `tau2` (the torques without
/// their time stamp `tau_time`: each call moves two values).
fn per_call_refs() -> [&'static [u32]; 4] {
    let l = &*LOOP;
    [
        &l.controller_to_plant.1[..2],
        &l.plant_to_controller.0,
        &l.plant_to_controller.1,
        &l.controller_to_plant.0[..2],
    ]
}

/// The paper motion's torques and angles at the communication points of 1 s.
fn paper_motion() -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let p = Params::default();
    (0..STEPS_PER_RUN)
        .map(|k| {
            let t = k as f64 * H;
            let x = PAPER_MOTION.state(t);
            (PAPER_MOTION.torque(&p, t), [x[0], x[1]])
        })
        .unzip()
}

fn per_call(c: &mut Criterion, fmus: &Fmus) {
    let (torques, angles) = paper_motion();
    let [plant_tau, plant_theta, controller_theta, controller_tau] = per_call_refs();
    let mut g = c.benchmark_group("abi");

    for (name, lib, inputs, outputs, table) in [
        ("plant", &fmus.plant, plant_tau, plant_theta, &torques),
        (
            "controller",
            &fmus.controller,
            controller_theta,
            controller_tau,
            &angles,
        ),
    ] {
        let mut inst = lib.instantiate(name).expect("instantiate");
        inst.initialize(0.0).expect("initialize");
        g.bench_function(format!("{name}/set_real_2"), |b| {
            let mut k = 0;
            b.iter(|| {
                inst.set_real(inputs, black_box(&table[k])).expect("set");
                k = (k + 1) % STEPS_PER_RUN;
            })
        });
        g.bench_function(format!("{name}/get_real_2"), |b| {
            let mut out = [0.0; 2];
            b.iter(|| {
                inst.get_real(outputs, &mut out).expect("get");
                black_box(&out);
            })
        });
        g.bench_function(format!("{name}/set_real_2+do_step"), |b| {
            b.iter_custom(|iters| {
                time_runs(
                    iters,
                    &mut inst,
                    |inst| {
                        inst.reset().expect("reset");
                        inst.initialize(0.0).expect("initialize");
                    },
                    |inst, k| {
                        inst.set_real(inputs, &table[k]).expect("set");
                        inst.do_step(k as f64 * H, H, true).expect("step");
                    },
                )
            })
        });
    }

    let mut loop_ = Coupled::new(fmus).expect("coupled");
    g.bench_function("coupled/step", |b| {
        b.iter_custom(|iters| {
            time_runs(
                iters,
                &mut loop_,
                |l| l.restart().expect("restart"),
                |l, _| l.step().expect("step"),
            )
        })
    });
    g.finish();

    // The baseline, by the same harness right after the coupled step.
    let mut plain = Plain::new().expect("plain loop");
    let mut g = c.benchmark_group("plain");
    g.bench_function("step", |b| {
        b.iter_custom(|iters| {
            time_runs(
                iters,
                &mut plain,
                |p| p.restart(),
                // Opaque to the optimizer between steps, as the coupled loop's state is.
                |p, _| black_box(p).step(),
            )
        })
    });
    g.finish();
}

/// The seconds of [`STEPS_PER_RUN`] calls of `step`.
fn timed_run(mut step: impl FnMut()) -> f64 {
    let start = std::time::Instant::now();
    for _ in 0..STEPS_PER_RUN {
        step();
    }
    start.elapsed().as_secs_f64()
}

/// The coupled loop through the ABI, the same loop on the models in Rust and the plain loop
/// in alternating 1-s runs (`rounds` of each), so that all see the same frequency, cache and
/// load: the medians and the fastest rounds (ns per step) and the median per-round ratios to
/// `abi.tsv` (see the module documentation).
fn interleaved(fmus: &Fmus, rounds: usize) {
    let mut coupled = Coupled::new(fmus).expect("coupled");
    let mut plain = Plain::new().expect("plain loop");
    let (mut tc, mut tp, mut td) = (Vec::new(), Vec::new(), Vec::new());
    let mut sum = 0.0;
    for _ in 0..rounds {
        // The models in Rust, fresh each round (as `restart` resets the instances), from
        // their second step on.
        let mut direct = DirectCoupled::new().expect("direct");
        direct.step().expect("first step");
        td.push(timed_run(|| direct.step().expect("step")));
        sum += direct.theta().expect("theta")[0];
        // Both from their second step on (the first step of a run follows its untimed setup,
        // as the plain loop's does).
        coupled.restart().expect("restart");
        coupled.step().expect("first step");
        tc.push(timed_run(|| coupled.step().expect("step")));
        sum += coupled.theta().expect("theta")[0];
        let plain = black_box(&mut plain);
        plain.restart();
        plain.step();
        tp.push(timed_run(|| plain.step()));
        sum += plain.theta()[0];
    }
    black_box(sum);
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let ratio = median(tc.iter().zip(&tp).map(|(c, p)| c / p).collect());
    let layer = median(tc.iter().zip(&td).map(|(c, d)| c / d).collect());
    let ns = |t: f64| t / STEPS_PER_RUN as f64 * 1e9;
    let fastest = |v: &[f64]| ns(v.iter().copied().fold(f64::INFINITY, f64::min));
    let (c_min, p_min, d_min) = (fastest(&tc), fastest(&tp), fastest(&td));
    let (c, p, d) = (ns(median(tc)), ns(median(tp)), ns(median(td)));
    for (key, v) in [
        ("coupled", c),
        ("plain", p),
        ("direct", d),
        ("coupled_min", c_min),
        ("plain_min", p_min),
        ("direct_min", d_min),
    ] {
        record("abi.tsv", &format!("interleaved/{key}"), format!("{v:.2}"));
    }
    record("abi.tsv", "interleaved/ratio", format!("{ratio:.4}"));
    record("abi.tsv", "interleaved/layer", format!("{layer:.4}"));
    record("abi.tsv", "interleaved/rounds", rounds);
    println!(
        "interleaved, {rounds} rounds: medians coupled {c:.1} ns, plain {p:.1} ns, direct \
         {d:.1} ns per step (ratios {ratio:.3}, {layer:.3}); fastest rounds {c_min:.1} ns, \
         {p_min:.1} ns, {d_min:.1} ns ({:.3}, {:.3})",
        c_min / p_min,
        c_min / d_min
    );
}

fn scale(c: &mut Criterion, fmus: &Fmus) {
    let mut g = c.benchmark_group("scale");
    for (name, lib) in [("plant", &fmus.plant), ("controller", &fmus.controller)] {
        g.bench_function(format!("{name}/instantiate+init+free"), |b| {
            b.iter(|| {
                let mut inst = lib.instantiate(name).expect("instantiate");
                inst.initialize(0.0).expect("initialize");
                drop(black_box(inst));
            })
        });
    }
    let threads = cores();
    record("abi.tsv", "threads", threads);
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    let runs = if bench_mode() { 1000 } else { 2 };
    g.bench_function("batch_1000_runs", |b| {
        b.iter(|| black_box(batch(fmus, runs, threads).expect("batch")))
    });
    g.finish();
}

/// Heap bytes in use, main arena and mmapped chunks (glibc).
fn heap_in_use() -> usize {
    // SAFETY: mallinfo2 has no preconditions; it only reads the allocator's statistics.
    #[allow(unsafe_code)]
    let m = unsafe { libc::mallinfo2() };
    m.uordblks + m.hblkhd
}

fn memory(fmus: &Fmus) {
    const N: usize = 200;
    let [plant_tau, _, controller_theta, _] = per_call_refs();
    for (name, lib, inputs, h) in [
        ("plant", &fmus.plant, plant_tau, H),
        ("controller", &fmus.controller, controller_theta, H),
    ] {
        let before = heap_in_use();
        let instances: Vec<_> = (0..N)
            .map(|_| {
                let mut inst = lib.instantiate(name).expect("instantiate");
                inst.initialize(0.0).expect("initialize");
                inst.set_real(inputs, &[0.01, 0.0]).expect("set");
                inst.do_step(0.0, h, true).expect("step");
                inst
            })
            .collect();
        let after = heap_in_use();
        let per = after.saturating_sub(before) as f64 / N as f64;
        record("abi.tsv", &format!("memory/{name}"), format!("{per:.0}"));
        println!("{name}: {per:.0} heap bytes per initialized instance (after one step)");
        drop(instances);
    }
}

fn main() {
    let fmus = Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    // `cargo xtask bench --layer-checks` times only the interleaved loops, once per build of
    // the FMUs it compares.
    if std::env::var_os("SCARA_BENCH_ONLY").is_some_and(|v| v == "interleaved") {
        interleaved(&fmus, if bench_mode() { 2000 } else { 2 });
        return;
    }
    memory(&fmus);
    interleaved(&fmus, if bench_mode() { 2000 } else { 2 });
    let mut c = Criterion::default().configure_from_args();
    per_call(&mut c, &fmus);
    scale(&mut c, &fmus);
    c.final_summary();
}
