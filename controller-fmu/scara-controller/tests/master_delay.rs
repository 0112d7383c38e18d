//! `master_delay = 1` against the facts it must satisfy, on the controller model itself (no
//! FMI layer) in closed loop with a perfect linear plant `J θ̈ + F0 θ̇ = τ` (the paper's
//! linearisation, eqs 25-28, integrated here by RK4 with the torque held over each step):
//!
//! - **exactness**: a Jacobi loop (the torque read before the angles of the same point are
//!   set) with `master_delay = 1` reproduces the Gauss-Seidel loop with `master_delay = 0`,
//!   to rounding, for IMC (both structures, several `λ`, `n`) and PID: the prediction of the
//!   nominal model with held torques is exact when the plant is that model;
//! - **order independence**: with `master_delay = 1` the torque depends on nothing set at the
//!   current point, so Gauss-Seidel and Jacobi loops give the same bits, for every control
//!   law and reference source;
//! - **the problem it solves**: the uncompensated Jacobi loop is a different (worse) loop.

mod common;

use fmi2_export::{CoSimModel, VariableAccess, at_start};
use nalgebra::Vector2;
use scara_controller::model::ScaraController;
use scara_controller::variables::vr;

const H: f64 = 1e-3;
const T_END: f64 = 0.6;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Algorithm {
    GaussSeidel,
    Jacobi,
}

/// A controller with `ints` and `reals` set by value reference, initialized at t = 0.
fn controller(ints: &[(u32, i32)], reals: &[(u32, f64)]) -> ScaraController {
    let mut c = at_start::<ScaraController>().unwrap();
    for &(r, v) in ints {
        c.set_integer(r, v).unwrap();
    }
    for &(r, v) in reals {
        c.set_real(r, v).unwrap();
    }
    c.enter_initialization(0.0).unwrap();
    c.exit_initialization(0.0).unwrap();
    c
}

/// The closed loop with the linear Table 2 plant from rest: per point `t_k` the angles
/// `θ(t_k)` and the torque the plant holds over `[t_k, t_{k+1}]`. `external(t)` feeds the
/// reference inputs (set together with the angles).
fn run(
    c: ScaraController,
    algorithm: Algorithm,
    external: impl Fn(f64) -> [f64; 2],
) -> Vec<(Vector2<f64>, Vector2<f64>)> {
    run_disturbed(c, algorithm, external, Vector2::zeros(), T_END)
}

/// [`run`] with a constant torque `disturbance` added to what the plant receives (N·m), the
/// controller not told, until `t_end`.
fn run_disturbed(
    mut c: ScaraController,
    algorithm: Algorithm,
    external: impl Fn(f64) -> [f64; 2],
    disturbance: Vector2<f64>,
    t_end: f64,
) -> Vec<(Vector2<f64>, Vector2<f64>)> {
    let (j, f0) = common::j_f0(&Default::default());
    let jinv = j.try_inverse().unwrap();
    let (mut th, mut om) = (Vector2::<f64>::zeros(), Vector2::<f64>::zeros());
    let steps = (t_end / H).round() as usize;
    let mut out = Vec::with_capacity(steps);
    let set_inputs = |c: &mut ScaraController, th: Vector2<f64>, t: f64| {
        let r = external(t);
        for (r_vr, v) in [
            (vr::THETA1, th[0]),
            (vr::THETA2, th[1]),
            (vr::THETA1_REF, r[0]),
            (vr::THETA2_REF, r[1]),
        ] {
            c.set_real(r_vr, v).unwrap();
        }
    };
    let read_tau = |c: &mut ScaraController| {
        Vector2::new(c.get_real(vr::TAU1).unwrap(), c.get_real(vr::TAU2).unwrap())
    };
    let sub = 8;
    for k in 0..steps {
        let t = k as f64 * H;
        let tau = match algorithm {
            Algorithm::GaussSeidel => {
                set_inputs(&mut c, th, t);
                read_tau(&mut c)
            }
            Algorithm::Jacobi => {
                let tau = read_tau(&mut c);
                set_inputs(&mut c, th, t);
                tau
            }
        };
        out.push((th, tau));
        c.do_step(t, H).unwrap();
        (th, om) = common::held_torque_step(&jinv, &f0, tau + disturbance, (th, om), H, sub);
    }
    out
}

fn max_angle_diff(a: &[(Vector2<f64>, Vector2<f64>)], b: &[(Vector2<f64>, Vector2<f64>)]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.0 - y.0).amax())
        .fold(0.0, f64::max)
}

fn no_external(_: f64) -> [f64; 2] {
    [0.0; 2]
}

/// A named configuration: its Integer and Real parameters by value reference.
type Case = (&'static str, Vec<(u32, i32)>, Vec<(u32, f64)>);

/// Configurations of the internal-step reference.
fn internal_step_cases() -> Vec<Case> {
    vec![
        ("imc classical", vec![], vec![]),
        ("imc literal", vec![(vr::STRUCTURE, 2)], vec![]),
        (
            "imc n = (4, 6), lambda = (0.02, 0.015)",
            vec![(vr::N1, 4), (vr::N2, 6)],
            vec![(vr::LAMBDA1, 0.02), (vr::LAMBDA2, 0.015)],
        ),
        (
            "imc without reference filter, both joints step",
            vec![],
            vec![(vr::TR1, 0.0), (vr::TR2, 0.0), (vr::STEP_THETA2, 0.3)],
        ),
        ("pid", vec![(vr::MODE, 2)], vec![]),
    ]
}

#[test]
fn compensated_jacobi_equals_gauss_seidel_on_the_nominal_plant() {
    for (name, ints, reals) in internal_step_cases() {
        let gs = run(
            controller(&ints, &reals),
            Algorithm::GaussSeidel,
            no_external,
        );
        let mut delayed = ints.clone();
        delayed.push((vr::MASTER_DELAY, 1));
        let jacobi = run(controller(&delayed, &reals), Algorithm::Jacobi, no_external);
        let peak = gs.iter().map(|r| r.0.amax()).fold(0.0, f64::max);
        let diff = max_angle_diff(&gs, &jacobi);
        // The run moves by up to `peak` rad; what is left is rounding.
        assert!(
            diff <= 1e-12 * peak.max(1.0),
            "{name}: compensated Jacobi differs from Gauss-Seidel by {diff:e} rad"
        );
        let tau_diff = gs
            .iter()
            .zip(&jacobi)
            .map(|(a, b)| (a.1 - b.1).amax() / a.1.amax().max(1.0))
            .fold(0.0, f64::max);
        assert!(tau_diff <= 1e-9, "{name}: torques differ by {tau_diff:e}");
    }
}

#[test]
fn uncompensated_jacobi_is_another_loop() {
    // The one-step delay in the feedback path: the paper's IMC step overshoots visibly.
    let gs = run(controller(&[], &[]), Algorithm::GaussSeidel, no_external);
    let jacobi = run(controller(&[], &[]), Algorithm::Jacobi, no_external);
    let diff = max_angle_diff(&gs, &jacobi);
    assert!(
        diff > 1e-3,
        "Jacobi without compensation differs by only {diff:e} rad"
    );
    let step = scara_controller::variables::STEP_THETA1_DEFAULT;
    let overshoot = |run: &[(Vector2<f64>, Vector2<f64>)]| {
        run.iter().map(|r| r.0[0]).fold(f64::MIN, f64::max) / step - 1.0
    };
    assert!(overshoot(&jacobi) > 10.0 * overshoot(&gs).max(1e-3));
}

#[test]
fn with_master_delay_the_order_of_reads_and_sets_does_not_matter() {
    // A moving external reference (and an unfiltered one) as well as the internal step.
    let ramp = |t: f64| [0.4 * t, -0.2 * (t - 0.05).max(0.0)];
    let external_cases: Vec<Case> = vec![
        ("imc external", vec![(vr::REFERENCE, 2)], vec![]),
        (
            "imc external unfiltered",
            vec![(vr::REFERENCE, 2)],
            vec![(vr::TR1, 0.0), (vr::TR2, 0.0)],
        ),
        (
            "pid external",
            vec![(vr::REFERENCE, 2), (vr::MODE, 2)],
            vec![],
        ),
    ];
    let cases = internal_step_cases()
        .into_iter()
        .map(|c| (c, false))
        .chain(external_cases.into_iter().map(|c| (c, true)));
    for ((name, mut ints, reals), external) in cases {
        ints.push((vr::MASTER_DELAY, 1));
        let reference = |t: f64| if external { ramp(t) } else { [0.0; 2] };
        let gs = run(controller(&ints, &reals), Algorithm::GaussSeidel, reference);
        let jacobi = run(controller(&ints, &reals), Algorithm::Jacobi, reference);
        for (k, (a, b)) in gs.iter().zip(&jacobi).enumerate() {
            let bits = |r: &(Vector2<f64>, Vector2<f64>)| {
                [r.0[0], r.0[1], r.1[0], r.1[1]].map(f64::to_bits)
            };
            assert_eq!(bits(a), bits(b), "{name}: step {k}");
        }
    }
}

#[test]
fn an_unmeasured_disturbance_does_not_bias_the_prediction() {
    // The predictor's model rate is anchored to the measured angles, so a constant torque the
    // controller does not know enters the prediction through one step only, O(h² J⁻¹ d): the
    // compensated Jacobi loop ends where the Gauss-Seidel loop does. (A model rate run open
    // loop would settle F0⁻¹ d = 5 rad/s away from the plant's and leave an offset of
    // h F0⁻¹ d = 5e-3 rad.)
    let d = Vector2::new(0.01, 0.0);
    let t_end = 3.0;
    let gs = run_disturbed(
        controller(&[], &[]),
        Algorithm::GaussSeidel,
        no_external,
        d,
        t_end,
    );
    let jacobi = run_disturbed(
        controller(&[(vr::MASTER_DELAY, 1)], &[]),
        Algorithm::Jacobi,
        no_external,
        d,
        t_end,
    );
    let (g, j) = (gs.last().unwrap().0, jacobi.last().unwrap().0);
    assert!(
        (g - j).amax() < 1e-5,
        "final angles {g} (Gauss-Seidel) vs {j} (Jacobi)"
    );
    assert!(max_angle_diff(&gs, &jacobi) < 1e-4);
}
