//! The controller under every kind of co-simulation master, on the controller model itself (no
//! FMI layer) in closed loop with a perfect linear plant `J θ̈ + F0 θ̇ = τ` (the paper's
//! linearisation, eqs 25-28, integrated here by RK4 with the torque held over each step).
//! The reference is the Gauss-Seidel loop with `master_delay = 0` (set the angles, read the
//! torque, step): on this plant the nominal model's one-step prediction is exact, so every
//! compensated loop must reproduce it to rounding.
//!
//! - **nothing set** (`master_algorithm = 0`, automatic): Gauss-Seidel, Jacobi, Jacobi with a
//!   second read after the set (as Ecos), and a staggered master that steps the plant first
//!   all give the Gauss-Seidel run, for IMC (both structures, several `λ`, `n`) and PID; a
//!   staggered master that steps the controller first gives the same loop with the plant's
//!   clock one step behind, which no controller can see (the plant is time-invariant): the
//!   run equals the Gauss-Seidel run one step early, and a warning says so;
//! - **pinned**: `master_delay = 1` (Jacobi) reproduces Gauss-Seidel and makes the order of
//!   reads and sets irrelevant; `master_algorithm = 3` and `4` reproduce it under their
//!   staggered orders;
//! - **the problem**: uncompensated (`master_delay = 0`) Jacobi and staggered loops are other,
//!   worse loops.

mod common;

use fmi2_export::{CoSimModel, Severity, VariableAccess, at_start};
use nalgebra::Vector2;
use scara_controller::model::ScaraController;
use scara_controller::variables::vr;

const H: f64 = 1e-3;
const T_END: f64 = 0.6;

/// The order of a master's calls on the controller `C` and the plant `P` per step.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Master {
    /// Set `θ_k` on C, read `τ_k`, step both.
    GaussSeidel,
    /// Read `τ`, set `θ_k`, step both.
    Jacobi,
    /// Read `τ`, set `θ_k`, read `τ` again (not what the plant gets), step both.
    JacobiRereading,
    /// P gets the `τ` read after C's last step and steps; C gets the `θ` read after P's step
    /// and steps; `τ` is read.
    StaggeredPlantFirst,
    /// C gets the `θ` read after P's last step and steps; `τ` is read; P gets it and steps.
    StaggeredControllerFirst,
}

const AUTOMATIC_KINDS: [Master; 4] = [
    Master::GaussSeidel,
    Master::Jacobi,
    Master::JacobiRereading,
    Master::StaggeredPlantFirst,
];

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

/// A run: per point `t_k` the plant's angles `θ(t_k)` and the torque it holds over
/// `[t_k, t_{k+1}]`; and the controller's messages.
struct Run {
    rows: Vec<(Vector2<f64>, Vector2<f64>)>,
    messages: Vec<(Severity, String)>,
}

impl Run {
    /// The messages logged at Warning.
    fn warnings(&self) -> Vec<&String> {
        self.messages
            .iter()
            .filter(|(s, _)| *s == Severity::Warning)
            .map(|(_, m)| m)
            .collect()
    }
}

/// The closed loop with the linear Table 2 plant from rest under `master`, which reads the
/// torques' time stamp `tau_time` with the torques (as a master that connects it to the
/// plant does; this plant ignores it). `external(t)` feeds the reference inputs (set together
/// with the angles).
fn run(c: ScaraController, master: Master, external: impl Fn(f64) -> [f64; 2]) -> Run {
    run_disturbed(c, master, external, Vector2::zeros(), T_END, true)
}

/// [`run`] by a master that does not read `tau_time`.
fn run_unstamped(c: ScaraController, master: Master) -> Run {
    run_disturbed(c, master, no_external, Vector2::zeros(), T_END, false)
}

/// [`run`] with a constant torque `disturbance` added to what the plant receives (N·m), the
/// controller not told, until `t_end`; `stamped`: the master reads `tau_time`.
fn run_disturbed(
    mut c: ScaraController,
    master: Master,
    external: impl Fn(f64) -> [f64; 2],
    disturbance: Vector2<f64>,
    t_end: f64,
    stamped: bool,
) -> Run {
    let (j, f0) = common::j_f0(&Default::default());
    let jinv = j.try_inverse().unwrap();
    let (mut th, mut om) = (Vector2::<f64>::zeros(), Vector2::<f64>::zeros());
    let steps = (t_end / H).round() as usize;
    let mut rows = Vec::with_capacity(steps);
    let mut messages = Vec::new();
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
    // A master that connects the torques' time stamp reads it with them.
    let read_tau = |c: &mut ScaraController| {
        if stamped {
            c.get_real(vr::TAU_TIME).unwrap();
        }
        Vector2::new(c.get_real(vr::TAU1).unwrap(), c.get_real(vr::TAU2).unwrap())
    };
    let plant_step = |tau: Vector2<f64>, state| {
        common::held_torque_step(&jinv, &f0, tau + disturbance, state, H, 8)
    };
    // A staggered master's torques as read after the controller's last step (after
    // initialization: with the start values); the angles read after the plant's last step
    // are `th`.
    let mut tau_read = read_tau(&mut c);
    for k in 0..steps {
        let t = k as f64 * H;
        match master {
            Master::GaussSeidel | Master::Jacobi | Master::JacobiRereading => {
                let tau = if master == Master::GaussSeidel {
                    set_inputs(&mut c, th, t);
                    read_tau(&mut c)
                } else {
                    let tau = read_tau(&mut c);
                    set_inputs(&mut c, th, t);
                    if master == Master::JacobiRereading {
                        read_tau(&mut c);
                    }
                    tau
                };
                rows.push((th, tau));
                c.do_step(t, H).unwrap();
                (th, om) = plant_step(tau, (th, om));
            }
            Master::StaggeredPlantFirst => {
                rows.push((th, tau_read));
                (th, om) = plant_step(tau_read, (th, om));
                set_inputs(&mut c, th, t);
                c.do_step(t, H).unwrap();
                tau_read = read_tau(&mut c);
            }
            Master::StaggeredControllerFirst => {
                set_inputs(&mut c, th, t);
                c.do_step(t, H).unwrap();
                tau_read = read_tau(&mut c);
                rows.push((th, tau_read));
                (th, om) = plant_step(tau_read, (th, om));
            }
        }
        if c.has_messages() {
            c.take_messages(&mut |s, m| messages.push((s, m.to_string())));
        }
    }
    Run { rows, messages }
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

/// `ints` with `master_delay` (or another pin) added.
fn with(ints: &[(u32, i32)], pin: (u32, i32)) -> Vec<(u32, i32)> {
    let mut v = ints.to_vec();
    v.push(pin);
    v
}

/// The reference: Gauss-Seidel with `master_delay = 0` pinned.
fn gauss_seidel(ints: &[(u32, i32)], reals: &[(u32, f64)]) -> Run {
    run(
        controller(&with(ints, (vr::MASTER_DELAY, 0)), reals),
        Master::GaussSeidel,
        no_external,
    )
}

/// The run moves by up to `peak` rad; what is left over `peak.max(1)` is rounding.
fn assert_reproduces(name: &str, gs: &Run, other: &Run) {
    let peak = gs.rows.iter().map(|r| r.0.amax()).fold(0.0, f64::max);
    let diff = max_angle_diff(&gs.rows, &other.rows);
    assert!(
        diff <= 1e-12 * peak.max(1.0),
        "{name}: differs from Gauss-Seidel by {diff:e} rad"
    );
    let tau_diff = gs
        .rows
        .iter()
        .zip(&other.rows)
        .map(|(a, b)| (a.1 - b.1).amax() / a.1.amax().max(1.0))
        .fold(0.0, f64::max);
    assert!(tau_diff <= 1e-9, "{name}: torques differ by {tau_diff:e}");
}

#[test]
fn with_nothing_set_every_observable_master_gives_the_gauss_seidel_run() {
    for (name, ints, reals) in internal_step_cases() {
        let gs = gauss_seidel(&ints, &reals);
        for master in AUTOMATIC_KINDS {
            let r = run(controller(&ints, &reals), master, no_external);
            assert_reproduces(&format!("{name}, {master:?}"), &gs, &r);
            assert!(
                r.messages.iter().all(|(s, _)| *s == Severity::Info),
                "{name}, {master:?}: {:?}",
                r.messages
            );
        }
    }
}

#[test]
fn the_detection_says_what_it_found() {
    let info = |master| {
        let r = run(controller(&[], &[]), master, no_external);
        r.messages
            .iter()
            .map(|(_, m)| m.clone())
            .collect::<Vec<_>>()
            .join("\n")
    };
    let gs = info(Master::GaussSeidel);
    assert!(gs.contains("a Gauss-Seidel master"), "{gs}");
    let jacobi = info(Master::Jacobi);
    assert!(jacobi.contains("a Jacobi or staggered master"), "{jacobi}");
    assert!(jacobi.contains("the angles respond to the torques one point later"));
    let staggered = info(Master::StaggeredPlantFirst);
    assert!(staggered.contains("already respond to the torques read there"));
    assert!(staggered.contains("steps the plant first"), "{staggered}");
}

#[test]
fn a_staggered_master_that_does_not_read_tau_time_gets_a_warning() {
    // It may step the controller first, which the controller cannot see (below): the
    // warning says what is assumed and what to do.
    let r = run_unstamped(controller(&[], &[]), Master::StaggeredPlantFirst);
    let gs = gauss_seidel(&[], &[]);
    assert_reproduces("plant first, unstamped", &gs, &r);
    let warnings = r.warnings();
    assert!(
        warnings.len() == 1
            && warnings[0].contains("Assuming it steps the plant before the controller")
            && warnings[0].contains("connect controller.tau_time to plant.tau_time"),
        "{:?}",
        r.messages
    );
}

#[test]
fn a_controller_first_staggered_master_is_the_same_loop_one_step_early_and_warns() {
    // Nothing the controller sees tells the two staggered orders apart: the controller-first
    // run is the Gauss-Seidel loop with the plant's clock one step behind the controller's,
    // so the angles the plant reaches at t_k are those of the Gauss-Seidel run at t_{k+1}.
    for (name, ints, reals) in internal_step_cases() {
        let gs = gauss_seidel(&ints, &reals);
        let r = run_unstamped(controller(&ints, &reals), Master::StaggeredControllerFirst);
        let shifted: Vec<_> = r.rows[1..].to_vec();
        let early = max_angle_diff(&gs.rows[2..], &shifted);
        let peak = gs.rows.iter().map(|r| r.0.amax()).fold(0.0, f64::max);
        assert!(early <= 1e-12 * peak.max(1.0), "{name}: {early:e} rad");
        // Against the same points it is off by a whole step of the motion.
        assert!(max_angle_diff(&gs.rows, &r.rows) > 1e-3 * peak, "{name}");
        let warnings = r.warnings();
        assert!(
            warnings.len() == 1 && warnings[0].contains("master_algorithm = 4"),
            "{name}: {:?}",
            r.messages
        );
    }
}

/// Each kind pinned (`master_delay = 1` is the older form of Jacobi, compensated) reproduces
/// the Gauss-Seidel run under its master: the controller-first order too, which only a pin
/// can tell.
#[test]
fn every_kind_pinned_gives_the_gauss_seidel_run() {
    for (name, ints, reals) in internal_step_cases() {
        let gs = gauss_seidel(&ints, &reals);
        for (pin, master) in [
            ((vr::MASTER_ALGORITHM, 1), Master::GaussSeidel),
            ((vr::MASTER_ALGORITHM, 2), Master::Jacobi),
            ((vr::MASTER_DELAY, 1), Master::Jacobi),
            ((vr::MASTER_ALGORITHM, 3), Master::StaggeredPlantFirst),
            ((vr::MASTER_ALGORITHM, 4), Master::StaggeredControllerFirst),
        ] {
            let r = run(controller(&with(&ints, pin), &reals), master, no_external);
            assert_reproduces(&format!("{name}, {pin:?}, {master:?}"), &gs, &r);
        }
    }
}

#[test]
fn uncompensated_masters_are_other_loops() {
    // The one-step delay in the feedback path (Jacobi), or the controller's state fed one
    // step early (staggered): the paper's IMC step overshoots visibly.
    let pinned = [(vr::MASTER_DELAY, 0)];
    let gs = run(controller(&pinned, &[]), Master::GaussSeidel, no_external);
    let step = scara_controller::variables::STEP_THETA1_DEFAULT;
    let overshoot =
        |run: &Run| run.rows.iter().map(|r| r.0[0]).fold(f64::MIN, f64::max) / step - 1.0;
    for master in [
        Master::Jacobi,
        Master::StaggeredPlantFirst,
        Master::StaggeredControllerFirst,
    ] {
        let other = run(controller(&pinned, &[]), master, no_external);
        let diff = max_angle_diff(&gs.rows, &other.rows);
        assert!(
            diff > 1e-3,
            "{master:?} without compensation differs by only {diff:e} rad"
        );
        assert!(
            overshoot(&other) > 10.0 * overshoot(&gs).max(1e-3),
            "{master:?}"
        );
    }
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
        let gs = run(controller(&ints, &reals), Master::GaussSeidel, reference);
        let jacobi = run(controller(&ints, &reals), Master::Jacobi, reference);
        for (k, (a, b)) in gs.rows.iter().zip(&jacobi.rows).enumerate() {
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
    // h F0⁻¹ d = 5e-3 rad.) So does the automatic detection.
    let d = Vector2::new(0.01, 0.0);
    let t_end = 3.0;
    let gs = run_disturbed(
        controller(&[(vr::MASTER_DELAY, 0)], &[]),
        Master::GaussSeidel,
        no_external,
        d,
        t_end,
        true,
    );
    for (ints, master) in [
        (vec![(vr::MASTER_DELAY, 1)], Master::Jacobi),
        (vec![], Master::Jacobi),
        (vec![], Master::StaggeredPlantFirst),
    ] {
        let other = run_disturbed(controller(&ints, &[]), master, no_external, d, t_end, true);
        let (g, j) = (gs.rows.last().unwrap().0, other.rows.last().unwrap().0);
        assert!(
            (g - j).amax() < 1e-5,
            "{ints:?} {master:?}: final angles {g} (Gauss-Seidel) vs {j}"
        );
        assert!(
            max_angle_diff(&gs.rows, &other.rows) < 1e-4,
            "{ints:?} {master:?}"
        );
    }
}
