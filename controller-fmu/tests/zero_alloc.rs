//! The co-simulation hot path of ScaraController allocates nothing, in each control law.
//!
//! A counting `#[global_allocator]` (`fmi2_conformance::alloc_count`, wrapping `System`,
//! installed by `fmi2_conformance::zero_alloc_tests!` with the tests `the_counter_counts`,
//! `generic_loop_allocates_nothing` and, for its Model Exchange interface,
//! `model_exchange_loop_allocates_nothing` (SetTime, SetContinuousStates, GetDerivatives,
//! CompletedIntegratorStep and the event iterations EnterEventMode, NewDiscreteStates,
//! EnterContinuousTimeMode), fmi2-conformance/src/scaffold.rs) counts, per thread and
//! only while armed, every `alloc`/`alloc_zeroed`/`realloc` and every `dealloc`. The FMU is driven
//! through its real exported C functions (the `fmi2*` shims of `export_cosim!`, as an
//! `Fmi2Api` table) in a master-like loop at h = 1 ms: `fmi2SetReal` of the measured angles
//! (the paper's closed-loop motion to 30 deg, so every signal moves), `fmi2GetReal` of the
//! torques and of the four local signals (filtered references, internal-model outputs),
//! `fmi2DoStep`. The first step, then 2000 such steps must allocate and free nothing, for the
//! default IMC (classical structure), IMC in the literal structure and PID, each in its own
//! instance. So must the first step at any step size never used before, which computes and
//! caches a new exact discretisation (`Block::discretize`, static matrices): the first step
//! at a given h is not excluded.
//!
//! Excluded, on purpose: instantiation, set-up, initialization (which builds the controller
//! with dynamically sized matrices) and freeing, and every failing call (the error message is
//! `format!`ted and logged). The instances are created with `loggingOn = false`: with logging
//! on, the lifecycle calls log and each message is a `CString`.
//!
//! Counting is per thread, so the test harness's own threads and the other tests of this file
//! (run in parallel) cannot disturb the counts.

use std::ffi::CStr;

use fmi2_conformance::alloc_count::Fmu;
use fmi2_conformance::scaffold::{
    StepFailure, assert_loop_allocates_nothing, assert_new_step_sizes_allocate_nothing,
    assert_rejected_call_allocates,
};
use fmi2_export::ffi::{fmi2Integer, fmi2OK};
use scara_controller::variables::{CONTROLLER, mode, structure, vr};
use scara_reference::reference::PAPER_MOTION;

// The counting allocator, `instantiate` and the tests `the_counter_counts` and
// `generic_loop_allocates_nothing` (fmi2-conformance/src/scaffold.rs).
fmi2_conformance::zero_alloc_tests!(controller_fmu, info = &CONTROLLER, model_exchange = true);

// ---------------------------------------------------------------------------------------
// The tests
// ---------------------------------------------------------------------------------------

const H: f64 = 1e-3;
const STEPS: usize = 2000;
const INPUTS: [u32; 2] = [vr::THETA1, vr::THETA2];
const TORQUES: [u32; 2] = [vr::TAU1, vr::TAU2];
const LOCALS: [u32; 4] = [
    vr::THETA1_REF_FILTERED,
    vr::THETA2_REF_FILTERED,
    vr::MODEL_THETA1,
    vr::MODEL_THETA2,
];

/// One master step at `t`: set the measured angles, read the torques and the locals, step.
fn master_step(
    fmu: &Fmu,
    k: usize,
    t: f64,
    h: f64,
    theta: [f64; 2],
    tau: &mut [f64; 2],
    locals: &mut [f64; 4],
) -> StepFailure {
    let s = fmu.set_real(&INPUTS, &theta);
    if s != fmi2OK {
        return Some((k, "fmi2SetReal", s));
    }
    let s = fmu.get_real(&TORQUES, tau);
    if s != fmi2OK {
        return Some((k, "fmi2GetReal(tau)", s));
    }
    let s = fmu.get_real(&LOCALS, locals);
    if s != fmi2OK {
        return Some((k, "fmi2GetReal(locals)", s));
    }
    let s = fmu.do_step(t, h);
    if s != fmi2OK {
        return Some((k, "fmi2DoStep", s));
    }
    None
}

/// What the counted loop saw.
#[derive(Debug)]
struct Seen {
    max_abs_tau: [f64; 2],
    max_abs_model_theta1: f64,
    final_ref_filtered: [f64; 2],
}

/// Runs the scenario on a fresh instance with `mode`, `structure` and `master_delay` and
/// asserts that the counted steps allocate nothing.
fn run(
    name: &CStr,
    control_mode: fmi2Integer,
    imc_structure: fmi2Integer,
    master_delay: fmi2Integer,
) -> Seen {
    // The measured angles follow the paper's closed-loop motion (to 30 deg at 0.1 s, the
    // controller's default internal reference step).
    let theta: Vec<[f64; 2]> = (0..=STEPS)
        .map(|k| PAPER_MOTION.kinematics(k as f64 * H).0)
        .collect();
    let fmu = instantiate(name);
    assert_eq!(
        fmu.set_integer(
            &[vr::MODE, vr::STRUCTURE, vr::MASTER_DELAY],
            &[control_mode, imc_structure, master_delay]
        ),
        fmi2OK
    );
    fmu.initialize(0.0);
    let (mut tau, mut locals) = ([0.0; 2], [0.0; 4]);

    // The very first step (which computes and caches the discretisation for h) is counted
    // on its own: nothing after initialization is excluded; then STEPS steps
    // (fmi2-conformance/src/scaffold.rs).
    let mut seen = Seen {
        max_abs_tau: [0.0; 2],
        max_abs_model_theta1: 0.0,
        final_ref_filtered: [0.0; 2],
    };
    assert_loop_allocates_nothing("ScaraController", H, STEPS, |k, t, h| {
        let failure = master_step(&fmu, k, t, h, theta[k], &mut tau, &mut locals);
        if k > 0 {
            for (m, t) in seen.max_abs_tau.iter_mut().zip(tau) {
                *m = m.max(t.abs());
            }
            seen.max_abs_model_theta1 = seen.max_abs_model_theta1.max(locals[2].abs());
        }
        failure
    });
    seen.final_ref_filtered = [locals[0], locals[1]];
    assert!(seen.max_abs_tau[0] > 1e-3, "{seen:?}");
    assert!(
        (seen.final_ref_filtered[0] - 30f64.to_radians()).abs() < 1e-6,
        "{seen:?}"
    );

    // The first step at a new h computes that h's discretisation into a two-entry cache:
    // no allocation either. 1e-3 again after two other sizes has been evicted.
    let th = theta[STEPS];
    assert_new_step_sizes_allocate_nothing(
        "ScaraController",
        0,
        (STEPS + 1) as f64 * H,
        &[5e-4, 2e-3, 1e-3, 5e-4, 7.5e-4],
        |k, t, h| master_step(&fmu, k, t, h, th, &mut tau, &mut locals),
    );

    // Not vacuous: the counter sees the FMU's own allocations behind the C ABI (a rejected
    // call formats its error message). This puts the instance into the Error state.
    assert_rejected_call_allocates(&fmu, &CONTROLLER);
    seen
}

#[test]
fn imc_classical_allocates_nothing() {
    let seen = run(c"zero_alloc_imc", mode::IMC, structure::CLASSICAL, 0);
    // Coupled: the decoupling law also drives joint 2.
    assert!(seen.max_abs_tau[1] > 0.0, "{seen:?}");
    // Classical structure: no internal model output.
    assert_eq!(seen.max_abs_model_theta1, 0.0, "{seen:?}");
}

#[test]
fn imc_literal_allocates_nothing() {
    let seen = run(c"zero_alloc_imc_literal", mode::IMC, structure::LITERAL, 0);
    assert!(seen.max_abs_model_theta1 > 0.1, "{seen:?}");
}

#[test]
fn pid_allocates_nothing() {
    let seen = run(c"zero_alloc_pid", mode::PID, structure::CLASSICAL, 0);
    // Decentralised: joint 2 stays at its reference 0, so only tau1 acts.
    assert_eq!(seen.max_abs_tau[1], 0.0, "{seen:?}");
}

#[test]
fn jacobi_compensation_allocates_nothing() {
    // master_delay = 1: the delay predictor's discretisation is cached with the block's.
    let seen = run(c"zero_alloc_delay", mode::IMC, structure::CLASSICAL, 1);
    assert!(seen.max_abs_tau[1] > 0.0, "{seen:?}");
}
