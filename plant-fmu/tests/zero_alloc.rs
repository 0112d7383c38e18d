//! The co-simulation hot path of ScaraPlant allocates nothing.
//!
//! A counting `#[global_allocator]` (`fmi2_conformance::alloc_count`, wrapping `System`,
//! installed by `fmi2_conformance::zero_alloc_tests!` with the tests `the_counter_counts`,
//! `generic_loop_allocates_nothing` and, for its Model Exchange interface,
//! `model_exchange_loop_allocates_nothing` (SetTime, SetContinuousStates, GetDerivatives,
//! CompletedIntegratorStep and the event iterations EnterEventMode, NewDiscreteStates,
//! EnterContinuousTimeMode), fmi2-conformance/src/scaffold.rs) counts, per thread and
//! only while armed, every `alloc`/`alloc_zeroed`/`realloc` and every `dealloc`. The FMU is driven
//! through its real exported C functions (the `fmi2*` shims of `export_cosim!`, as an
//! `Fmi2Api` table) in a master-like loop at h = 1 ms: `fmi2SetReal` of the two torques (the
//! paper's motion, so the robot really moves), `fmi2GetReal` of all six outputs, `fmi2DoStep`.
//! The first step, then 2000 such steps must allocate and free nothing. So must the first step
//! at any step size never used before (the plant has no per-h cache): the first step at a
//! given h is not excluded.
//!
//! Excluded, on purpose: instantiation, set-up, initialization and freeing (they allocate the
//! instance), and every failing call (the error message is `format!`ted and logged). The
//! instance is created with `loggingOn = false`: with logging on, the lifecycle calls log and
//! each message is a `CString`.
//!
//! Counting is per thread, so the test harness's own threads and any other test running in
//! parallel cannot disturb the counts.

use fmi2_conformance::alloc_count::Fmu;
use fmi2_conformance::scaffold::{
    StepFailure, assert_loop_allocates_nothing, assert_new_step_sizes_allocate_nothing,
    assert_rejected_call_allocates,
};
use fmi2_export::ffi::fmi2OK;
use scara_plant::variables::{PLANT, vr};
use scara_reference::reference::{self, PAPER_MOTION};

// The counting allocator, `instantiate` and the tests `the_counter_counts` and
// `generic_loop_allocates_nothing` (fmi2-conformance/src/scaffold.rs).
fmi2_conformance::zero_alloc_tests!(plant_fmu, info = &PLANT, model_exchange = true);

// ---------------------------------------------------------------------------------------
// The test
// ---------------------------------------------------------------------------------------

const H: f64 = 1e-3;
const STEPS: usize = 2000;
const INPUTS: [u32; 2] = [vr::TAU1, vr::TAU2];
const OUTPUTS: [u32; 6] = [vr::THETA1, vr::THETA2, vr::OMEGA1, vr::OMEGA2, vr::X, vr::Y];

/// One master step at `t`: set the torques, read the outputs, step.
fn master_step(
    fmu: &Fmu,
    k: usize,
    t: f64,
    h: f64,
    tau: [f64; 2],
    out: &mut [f64; 6],
) -> StepFailure {
    let s = fmu.set_real(&INPUTS, &tau);
    if s != fmi2OK {
        return Some((k, "fmi2SetReal", s));
    }
    let s = fmu.get_real(&OUTPUTS, out);
    if s != fmi2OK {
        return Some((k, "fmi2GetReal", s));
    }
    let s = fmu.do_step(t, h);
    if s != fmi2OK {
        return Some((k, "fmi2DoStep", s));
    }
    None
}

#[test]
fn coupled_loop_allocates_nothing() {
    let p = reference::Params::default();
    let tau: Vec<[f64; 2]> = (0..=STEPS)
        .map(|k| PAPER_MOTION.torque(&p, k as f64 * H))
        .collect();
    let fmu = instantiate(c"zero_alloc_plant");
    fmu.initialize(0.0);
    let mut out = [0.0; 6];

    // The first step on its own, then STEPS steps, each with the paper's torques
    // (fmi2-conformance/src/scaffold.rs).
    let mut max_theta1: f64 = 0.0;
    assert_loop_allocates_nothing("ScaraPlant", H, STEPS, |k, t, h| {
        let failure = master_step(&fmu, k, t, h, tau[k], &mut out);
        max_theta1 = max_theta1.max(out[0].abs());
        failure
    });

    // The loop drove the real model: the state after STEPS + 1 steps is the held-torque
    // reference solution's, and the robot moved (to about 30 deg).
    let t_end = (STEPS + 1) as f64 * H;
    assert_eq!(fmu.get_real(&OUTPUTS, &mut out), fmi2OK);
    let expected = *reference::simulate_held(&p, &PAPER_MOTION, [0.0; 4], H, STEPS + 1)
        .last()
        .unwrap();
    for i in 0..4 {
        assert!(
            (out[i] - expected[i]).abs() <= 1e-6 * (1.0 + expected[i].abs()),
            "output {i} = {} at t = {t_end}, reference {}",
            out[i],
            expected[i]
        );
    }
    assert!(
        max_theta1 > 25f64.to_radians(),
        "theta1 only reached {max_theta1}"
    );
    let (x, y) = (
        2.0 * p.l1 * out[0].sin() + 2.0 * p.l2 * out[1].sin(),
        2.0 * p.l1 * out[0].cos() + 2.0 * p.l2 * out[1].cos(),
    );
    assert!((out[4] - x).abs() < 1e-12 && (out[5] - y).abs() < 1e-12);

    // A step size never used before allocates nothing either: the first step at a new h is
    // not special for the plant (no per-h cache).
    assert_new_step_sizes_allocate_nothing(
        "ScaraPlant",
        0,
        t_end,
        &[5e-4, 2e-3, 1e-3, 7.5e-4],
        |k, t, h| master_step(&fmu, k, t, h, [0.01, -0.005], &mut out),
    );

    // Not vacuous: the counter sees the FMU's own allocations behind the C ABI (a rejected
    // call formats its error message). This puts the instance into the Error state.
    assert_rejected_call_allocates(&fmu, &PLANT);
}
