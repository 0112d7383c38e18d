//! Physics invariants of the SCARA equations and accuracy of the integrator, checked against
//! structural facts and against the independent reference solution of `integration-tests`.

use nalgebra::{Matrix2, Vector2};
use scara_plant::dynamics::{
    Coefficients, DynamicsError, ScaraParams, forward_dynamics, friction_torque, kinetic_energy,
    mass_matrix, tip_position, velocity_terms,
};
use scara_plant::integrator::{self, MAX_SUBSTEPS, State, integrate, substeps};
use scara_plant::variables::DEFAULT_MAX_STEP;
use scara_reference::reference;

/// The verdict of the plant's variable table on the parameter set `p`: the ranges of its
/// rows (finite, `min = 0`), which the export layer enforces on every Set and on every
/// restored FMU state, checked by the same function (`check_settable_values`). `Err` names
/// the refused parameter and its rule.
fn table_verdict(p: &ScaraParams) -> Result<(), String> {
    use fmi2_export::VariableAccess;
    use scara_plant::variables::vr;
    let mut m = fmi2_export::at_start::<scara_plant::ScaraPlant>()?;
    for (r, v) in [
        (vr::M1, p.m1),
        (vr::M2, p.m2),
        (vr::L1, p.l1),
        (vr::L2, p.l2),
        (vr::F1, p.f1),
        (vr::F2, p.f2),
        (vr::H1, p.h1),
        (vr::H2, p.h2),
    ] {
        m.set_real(r, v).ok_or("not a Real variable")?;
    }
    fmi2_export::exports::check_settable_values(&mut m)
}

/// RK4 and DOP853, the comparison methods (shared with `benches/physics.rs`).
mod tableaus;

const DEG: f64 = core::f64::consts::PI / 180.0;

/// Table 2 with each parameter scaled, to test away from the defaults.
fn perturbed() -> Vec<ScaraParams> {
    let d = ScaraParams::default();
    vec![
        d,
        ScaraParams {
            m1: 0.5,
            m2: 1.3,
            ..d
        },
        ScaraParams {
            l1: 0.3,
            l2: 0.01,
            ..d
        },
        ScaraParams {
            h1: 0.0,
            h2: 0.0,
            ..d
        },
        ScaraParams {
            m1: 0.0,
            h1: 0.0,
            h2: 0.0,
            ..d
        },
        ScaraParams {
            f1: 0.0,
            f2: 0.05,
            h1: 1e-5,
            h2: 2.0,
            ..d
        },
    ]
}

fn angles() -> Vec<Vector2<f64>> {
    let mut out = Vec::new();
    for i in -6..=6 {
        for j in -6..=6 {
            out.push(Vector2::new(f64::from(i) * 0.55, f64::from(j) * 0.61 + 0.1));
        }
    }
    out
}

fn to_reference(p: &ScaraParams) -> reference::Params {
    let ScaraParams {
        m1,
        m2,
        l1,
        l2,
        f1,
        f2,
        h1,
        h2,
    } = *p;
    reference::Params {
        m1,
        m2,
        l1,
        l2,
        f1,
        f2,
        h1,
        h2,
    }
}

/// `F0` of eq. (17), written out.
fn f0(p: &ScaraParams) -> Matrix2<f64> {
    Matrix2::new(p.f1 + p.f2, -p.f2, -p.f2, p.f2)
}

fn state(q: Vector2<f64>, qd: Vector2<f64>) -> State {
    State::new(q[0], q[1], qd[0], qd[1])
}

fn split(x: &State) -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]))
}

fn energy(p: &ScaraParams, x: &State) -> f64 {
    let (q, qd) = split(x);
    kinetic_energy(p, &q, &qd)
}

#[test]
fn defaults_are_table_2_and_inertias_are_eqs_18_to_21() {
    let p = ScaraParams::default();
    assert_eq!((p.m1, p.m2, p.l1, p.l2), (0.080, 0.064, 0.070, 0.056));
    assert_eq!((p.f1, p.f2, p.h1, p.h2), (0.002, 0.002, 0.0025, 0.0025));
    // By hand: J11 = 0.336 * 0.0049 + 4/3 * 0.08 * 0.0049 + 0.0025, J12 = 2 * 0.064 * 0.07 * 0.056,
    // J22 = 0.064 * 0.003136 * (1 + 4/3) + 0.0025.
    assert!((p.j11() - 0.004_669_066_666_666_667).abs() < 1e-17);
    assert!((p.j12() - 0.000_501_76).abs() < 1e-17);
    assert!((p.j22() - 0.002_968_309_333_333_333).abs() < 1e-17);
    assert_eq!(to_reference(&p), reference::Params::default());
    assert_eq!(table_verdict(&p), Ok(()));
    assert_eq!(p.check_mass_matrix(), Ok(()));
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for p in perturbed() {
        assert_eq!(table_verdict(&p), Ok(()), "{p:?}");
        assert_eq!(p.check_mass_matrix(), Ok(()), "{p:?}");
        for q in angles() {
            let m = mass_matrix(&p, &q);
            assert_eq!(m[(0, 1)], m[(1, 0)]);
            let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
            assert!(m[(0, 0)] > 0.0 && det > 0.0, "{p:?} {q:?}");
            // Eigenvalues of a symmetric 2x2 are positive iff trace and determinant are.
            assert!(m.symmetric_eigenvalues().iter().all(|&e| e > 0.0));
            assert!(m.cholesky().is_some());
        }
    }
}

#[test]
fn parallel_links_give_the_constant_inertia_of_eq_28_and_no_velocity_terms() {
    for p in perturbed() {
        let j = Matrix2::new(p.j11(), p.j12(), p.j12(), p.j22());
        for phi in [-3.0, -1.0, 0.0, 0.4, 2.5, 10.0] {
            let q = Vector2::new(phi, phi);
            assert_eq!(mass_matrix(&p, &q), j);
            let v = velocity_terms(&p, &q, &Vector2::new(7.0, -3.0));
            assert_eq!(v, Vector2::zeros());
        }
    }
}

#[test]
fn kinetic_energy_equals_eq_10() {
    // Eq. (10) term by term, with J_i = h_i and I_i = 4/3 m_i l_i^2.
    for p in perturbed() {
        let (i1, i2) = (
            4.0 / 3.0 * p.m1 * p.l1 * p.l1,
            4.0 / 3.0 * p.m2 * p.l2 * p.l2,
        );
        for q in angles() {
            let (w1, w2) = (1.7 - q[0], 0.3 * q[1] - 2.0);
            let c = (q[1] - q[0]).cos();
            let t = 0.5 * p.m1 * p.l1 * p.l1 * w1 * w1
                + 0.5 * i1 * w1 * w1
                + 0.5 * i2 * w2 * w2
                + 0.5 * p.h1 * w1 * w1
                + 0.5 * p.h2 * w2 * w2
                + 0.5
                    * p.m2
                    * (4.0 * p.l1 * p.l1 * w1 * w1
                        + p.l2 * p.l2 * w2 * w2
                        + 4.0 * p.l1 * p.l2 * c * w1 * w2);
            let e = kinetic_energy(&p, &q, &Vector2::new(w1, w2));
            assert!((e - t).abs() <= 1e-14 * t.abs(), "{e} vs {t}");
        }
    }
}

#[test]
fn mass_matrix_is_the_hessian_of_kinetic_energy() {
    // E is quadratic in the rates, so the central second difference is exact up to round-off.
    let eps = 0.1;
    for p in perturbed() {
        for q in angles() {
            let w = Vector2::new(2.0 - q[1], 1.0 + q[0]);
            let e = |a: f64, b: f64| kinetic_energy(&p, &q, &(w + Vector2::new(a, b)));
            let mut hess = Matrix2::zeros();
            for i in 0..2 {
                for j in 0..2 {
                    let (di, dj) = (Vector2::ith(i, eps), Vector2::ith(j, eps));
                    let s = |u: Vector2<f64>| e(u[0], u[1]);
                    hess[(i, j)] =
                        (s(di + dj) - s(di - dj) - s(-di + dj) + s(-di - dj)) / (4.0 * eps * eps);
                }
            }
            let m = mass_matrix(&p, &q);
            assert!(
                (hess - m).abs().max() <= 1e-9 * m.abs().max(),
                "{hess} vs {m}"
            );
        }
    }
}

#[test]
fn velocity_terms_follow_from_the_lagrange_equation() {
    // With θ̈ = 0: d/dt ∂E/∂θ̇ - ∂E/∂θ = (∂p/∂θ) θ̇ - ∂E/∂θ, p = ∂E/∂θ̇, all by differences of E.
    for p in perturbed() {
        for q in angles() {
            let w = Vector2::new(3.0 - q[1], 1.5 * q[0] - 2.0);
            let e = |q: Vector2<f64>, w: Vector2<f64>| kinetic_energy(&p, &q, &w);
            // Exact for the quadratic dependence on w.
            let momentum = |q: Vector2<f64>| {
                let d = 0.5;
                Vector2::from_fn(|i, _| {
                    let dw = Vector2::ith(i, d);
                    (e(q, w + dw) - e(q, w - dw)) / (2.0 * d)
                })
            };
            let dt = 1e-5;
            let dp_dt = (momentum(q + w * dt) - momentum(q - w * dt)) / (2.0 * dt);
            let de_dq = Vector2::from_fn(|i, _| {
                let dq = Vector2::ith(i, 1e-5);
                (e(q + dq, w) - e(q - dq, w)) / 2e-5
            });
            let lagrange = dp_dt - de_dq;
            let v = velocity_terms(&p, &q, &w);
            let scale = p.j12() * w.norm_squared() + 1e-12;
            assert!(
                (lagrange - v).abs().max() <= 1e-7 * scale,
                "{lagrange} vs {v}"
            );
        }
    }
}

#[test]
fn friction_is_the_gradient_of_the_dissipation_function_eq_12() {
    // D = ½ f1 ω1² + ½ f2 (ω2 - ω1)², quadratic: central differences are exact.
    for p in perturbed() {
        let w = Vector2::new(1.3, -4.0);
        let d = |w: Vector2<f64>| 0.5 * p.f1 * w[0] * w[0] + 0.5 * p.f2 * (w[1] - w[0]).powi(2);
        let grad = Vector2::from_fn(|i, _| {
            let dw = Vector2::ith(i, 0.5);
            (d(w + dw) - d(w - dw)) / 1.0
        });
        let f = friction_torque(&p, &w);
        assert!((grad - f).abs().max() <= 1e-15, "{grad} vs {f}");
        assert!((f0(&p) * w - f).abs().max() <= 1e-16);
    }
}

#[test]
fn forward_dynamics_satisfies_eq_16() {
    for p in perturbed() {
        for q in angles() {
            let qd = Vector2::new(q[0] * 4.0 - 1.0, 6.0 - q[1]);
            let tau = Vector2::new(0.03 * q[1], -0.02 + 0.01 * q[0]);
            let qdd = forward_dynamics(&p, &q, &qd, &tau).expect("SPD");
            let residual =
                mass_matrix(&p, &q) * qdd + velocity_terms(&p, &q, &qd) + friction_torque(&p, &qd)
                    - tau;
            let scale = tau.abs().max()
                + velocity_terms(&p, &q, &qd).abs().max()
                + friction_torque(&p, &qd).abs().max();
            assert!(residual.abs().max() <= 1e-14 * scale, "{residual}");
        }
    }
}

#[test]
fn power_balance_holds_pointwise() {
    // dE/dt along the dynamics equals θ̇ᵀ(τ - F0 θ̇): the D0 terms do no work (Ṁ - 2C skew).
    for p in perturbed() {
        for q in angles() {
            let qd = Vector2::new(2.0 + q[1], -3.0 + q[0]);
            let tau = Vector2::new(0.01, -0.004 * q[0]);
            let qdd = forward_dynamics(&p, &q, &qd, &tau).expect("SPD");
            let dt = 1e-6;
            let de_dt = (kinetic_energy(&p, &(q + qd * dt), &(qd + qdd * dt))
                - kinetic_energy(&p, &(q - qd * dt), &(qd - qdd * dt)))
                / (2.0 * dt);
            let power = qd.dot(&(tau - f0(&p) * qd));
            let scale =
                qd.norm() * (tau.norm() + (f0(&p) * qd).norm() + p.j12() * qd.norm_squared());
            assert!((de_dt - power).abs() <= 1e-6 * scale, "{de_dt} vs {power}");
        }
    }
}

#[test]
fn parallel_state_follows_the_linear_model_pointwise() {
    // At θ1 = θ2 the accelerations are J⁻¹(τ - F0 θ̇) with the constant J of eq. 28, any rates.
    for p in perturbed() {
        let (j11, j12, j22) = (p.j11(), p.j12(), p.j22());
        let det = j11 * j22 - j12 * j12;
        let j_inv = Matrix2::new(j22, -j12, -j12, j11) / det;
        for phi in [-2.0, 0.0, 0.7] {
            let q = Vector2::new(phi, phi);
            let qd = Vector2::new(5.0, -8.0);
            let tau = Vector2::new(0.02, 0.01);
            let qdd = forward_dynamics(&p, &q, &qd, &tau).expect("SPD");
            let linear = j_inv * (tau - f0(&p) * qd);
            assert!((qdd - linear).abs().max() <= 1e-12 * linear.abs().max());
        }
    }
}

#[test]
fn parallel_motion_reproduces_the_linear_model_in_closed_form() {
    // f1 = 0 makes F0 [ω, ω] = 0, so the torque J [α, α] keeps the links parallel with constant
    // acceleration α: θ = θ0 + ω0 t + α t²/2 (RK6 integrates a quadratic exactly).
    let p = ScaraParams {
        f1: 0.0,
        ..ScaraParams::default()
    };
    let alpha = 30.0;
    let tau = Vector2::new((p.j11() + p.j12()) * alpha, (p.j12() + p.j22()) * alpha);
    let (th0, w0) = (0.2, -1.5);
    let mut x = State::new(th0, th0, w0, w0);
    let h = 1e-3;
    for k in 1..=300 {
        x = integrate(&p, &x, &tau, h, DEFAULT_MAX_STEP).expect("finite");
        let t = f64::from(k) * h;
        let th = th0 + w0 * t + 0.5 * alpha * t * t;
        let w = w0 + alpha * t;
        let want = State::new(th, th, w, w);
        assert!((x - want).abs().max() <= 1e-12, "{x} vs {want}");
    }
}

#[test]
fn rest_stays_at_rest_exactly() {
    for p in perturbed() {
        for q in angles().into_iter().step_by(10) {
            let x = state(q, Vector2::zeros());
            let y = integrate(&p, &x, &Vector2::zeros(), 0.05, DEFAULT_MAX_STEP).expect("finite");
            assert_eq!(y, x);
        }
    }
}

#[test]
fn energy_is_conserved_without_friction_and_torque() {
    // An order-p method's local error on a mode e^{iΩt} is of the size of the first omitted
    // Taylor term |Ωh|^(p+1)/(p+1)!, so over T/h steps the relative state error is about
    // T Ω^(p+1) h^p / (p+1)! and the energy's twice that; 1e-13 allows for round-off over the
    // steps. The plant's method has p = 6.
    // Ω bounds the rates at which the configuration changes: the largest |ω1| + |ω2| seen
    // along the trajectory (the rates vary with the configuration at constant energy).
    for p in perturbed() {
        let p = ScaraParams {
            f1: 0.0,
            f2: 0.0,
            ..p
        };
        let x0 = State::new(0.3, -0.5, 4.0, -6.0);
        let e0 = energy(&p, &x0);
        let t_end = 1.0;
        for max_step in [0.02, 0.01, DEFAULT_MAX_STEP] {
            let mut x = x0;
            let mut drift: f64 = 0.0;
            let mut omega: f64 = x0[2].abs() + x0[3].abs();
            let h = max_step.max(1e-3);
            for _ in 0..(t_end / h).round() as usize {
                x = integrate(&p, &x, &Vector2::zeros(), h, max_step).expect("finite");
                drift = drift.max((energy(&p, &x) - e0).abs() / e0);
                omega = omega.max(x[2].abs() + x[3].abs());
            }
            let order = integrator::RK6.order as i32;
            let factorial: f64 = (1..=order + 1).map(f64::from).product();
            let bound =
                2.0 * t_end * omega.powi(order + 1) * max_step.powi(order) / factorial + 1e-13;
            assert!(
                drift <= bound,
                "{p:?} max_step {max_step}: drift {drift:e} > {bound:e} (Ω = {omega})"
            );
        }
    }
}

#[test]
fn power_balance_holds_along_a_trajectory() {
    // E(T) - E(0) = ∫ θ̇ᵀ(τ - F0 θ̇) dt, the integral by composite Simpson on 1e-4 s samples.
    let base = ScaraParams::default();
    for p in [
        base,
        ScaraParams {
            f1: 0.02,
            f2: 0.03,
            ..base
        },
    ] {
        let tau = Vector2::new(0.004, -0.003);
        let power = |x: &State| {
            let (_, qd) = split(x);
            qd.dot(&(tau - f0(&p) * qd))
        };
        let dissipation = |x: &State| {
            let (_, qd) = split(x);
            qd.dot(&(f0(&p) * qd))
        };
        let mut x = State::new(0.1, 1.2, 3.0, -5.0);
        let e0 = energy(&p, &x);
        let (n, dt) = (2000, 1e-4);
        let (mut work, mut lost) = (0.0, 0.0);
        let (mut prev_p, mut prev_d) = (power(&x), dissipation(&x));
        for _ in 0..n / 2 {
            let mid = integrate(&p, &x, &tau, dt, DEFAULT_MAX_STEP).expect("finite");
            let end = integrate(&p, &mid, &tau, dt, DEFAULT_MAX_STEP).expect("finite");
            work += dt / 3.0 * (prev_p + 4.0 * power(&mid) + power(&end));
            lost += dt / 3.0 * (prev_d + 4.0 * dissipation(&mid) + dissipation(&end));
            (prev_p, prev_d) = (power(&end), dissipation(&end));
            x = end;
        }
        let delta = energy(&p, &x) - e0;
        assert!(
            (delta - work).abs() <= 1e-9 * lost,
            "ΔE {delta} vs work {work}"
        );
        // Friction matters here: the balance is not met without it.
        assert!(lost > 0.05 * delta.abs().max(e0));
    }
}

/// The error of `method` over one 0.1 s interval split into `n` sub-steps, against the
/// reference.
fn one_interval_error(method: &integrator::Tableau, n: u32) -> f64 {
    let p = ScaraParams::default();
    let x0 = [0.2, -0.4, 6.0, -9.0];
    let tau = [0.01, -0.02];
    let h = 0.1;
    let want = reference::solve_held(&to_reference(&p), x0, tau, h);
    let x = State::from(x0);
    let got = integrator::integrate_with(method, &p, &x, &Vector2::from(tau), h, h / f64::from(n))
        .expect("finite");
    (got - State::from(want)).abs().max()
}

#[test]
fn each_method_converges_with_its_order() {
    // Halving the sub-step divides the error by 2^order while it is above round-off; the
    // plant's method (RK6) is checked with the two others, whose tableaus are only used for
    // comparisons, so that a mistyped coefficient shows in any of them.
    for (method, ns) in [
        (&tableaus::RK4, [8, 16, 32]),
        (&integrator::RK6, [2, 4, 8]),
        (&tableaus::DOP853, [1, 2, 4]),
    ] {
        let errors: Vec<f64> = ns
            .into_iter()
            .map(|n| one_interval_error(method, n))
            .collect();
        let order = f64::from(method.order);
        for pair in errors.windows(2) {
            let observed = (pair[0] / pair[1]).log2();
            assert!(
                (order - 0.5..=order + 0.7).contains(&observed),
                "{}: errors {errors:?}, observed order {observed}",
                method.name
            );
        }
        assert!(
            errors[2] > 1e-13,
            "{}: errors {errors:?} reached round-off",
            method.name
        );
    }
    // The plant integrates with RK6.
    let x = State::new(0.2, -0.4, 6.0, -9.0);
    let tau = Vector2::new(0.01, -0.02);
    let p = ScaraParams::default();
    assert_eq!(
        integrate(&p, &x, &tau, 1e-3, 1e-3),
        integrator::integrate_with(&integrator::RK6, &p, &x, &tau, 1e-3, 1e-3)
    );
}

#[test]
fn tableaus_meet_the_quadrature_order_conditions() {
    // Row sums are the nodes, the methods are explicit, and the weights integrate t^k exactly
    // for k < order: Σ b_i c_i^k = 1/(k + 1) (the order conditions of the bushy trees).
    for t in [tableaus::RK4, integrator::RK6, tableaus::DOP853] {
        assert_eq!(t.c.len(), t.stages(), "{}", t.name);
        for (s, row) in t.a.iter().enumerate() {
            let sum: f64 = row.iter().map(|&(_, v)| v).sum();
            // Round-off of the sum: a few ulps of the largest partial sums.
            let scale: f64 = row.iter().map(|&(_, v)| v.abs()).sum();
            assert!(
                (sum - t.c[s + 1]).abs() <= 4.0 * f64::EPSILON * scale,
                "{} row {}: {sum} vs {}",
                t.name,
                s + 2,
                t.c[s + 1]
            );
            assert!(
                row.iter().all(|&(j, _)| j <= s),
                "{} row {} is not explicit",
                t.name,
                s + 2
            );
        }
        let scale: f64 = t.b.iter().map(|&(_, w)| w.abs()).sum();
        for k in 0..t.order as i32 {
            let q: f64 = t.b.iter().map(|&(i, w)| w * t.c[i].powi(k)).sum();
            let want = 1.0 / f64::from(k + 1);
            assert!(
                (q - want).abs() <= 8.0 * f64::EPSILON * scale,
                "{} k = {k}: {q} vs {want}",
                t.name
            );
        }
    }
}

#[test]
fn default_max_step_meets_1e_9_rad_on_the_paper_motions() {
    // The co-simulation: torques of the motion sampled at t_k = k h and held, h = 1 ms, 0..1 s.
    let p = ScaraParams::default();
    let rp = to_reference(&p);
    let h = 1e-3;
    let steps = 1000;
    for (name, motion) in reference::MOTIONS {
        let want = reference::simulate_held(&rp, &motion, [0.0; 4], h, steps);
        let mut x = State::zeros();
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            let tau = motion.torque(&rp, k as f64 * h);
            x = integrate(&p, &x, &Vector2::from(tau), h, DEFAULT_MAX_STEP).expect("finite");
            let err = (x[0] - want[k + 1][0])
                .abs()
                .max((x[1] - want[k + 1][1]).abs());
            worst = worst.max(err);
        }
        assert!(worst < 1e-9, "{name}: joint-angle error {worst:e}");
        // The motion really happened (the torque follows the target up to the held samples).
        let target = motion.target[0].abs().max(motion.target[1].abs());
        assert!(
            (x[0] - motion.target[0])
                .abs()
                .max((x[1] - motion.target[1]).abs())
                < 0.2 * target
        );
    }
}

/// `integrate` or `integrate_with(&RK6, …)` as comparable bits (or the error).
fn bits(r: Result<State, DynamicsError>) -> Result<[u64; 4], DynamicsError> {
    r.map(|x| [0, 1, 2, 3].map(|i| x[i].to_bits()))
}

#[test]
fn integrate_is_integrate_with_rk6_to_the_bit() {
    // `integrate` has RK6's stages written out with the operations in the order of the
    // tableau loop of `integrate_with`: the same bits, for every parameter set, angle, rate,
    // torque and number of sub-steps here (1, 4, 20 and 1 per call), and the same errors.
    let steps = [
        (1e-3, DEFAULT_MAX_STEP),
        (1e-3, 2.5e-4),
        (0.02, 1e-3),
        (0.1, 0.1),
    ];
    let mut compared = 0;
    for p in perturbed() {
        for (n, q) in angles().into_iter().enumerate() {
            let qd = Vector2::new(3.0 - 2.0 * q[0], 1.5 * q[1] - 1.0);
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            let tau = Vector2::new(0.01 * sign, -0.003 * q[0]);
            let x = state(q, qd);
            for (h, max_step) in steps {
                let fast = integrate(&p, &x, &tau, h, max_step);
                let generic =
                    integrator::integrate_with(&integrator::RK6, &p, &x, &tau, h, max_step);
                assert!(fast.is_ok(), "{p:?} {x:?}");
                assert_eq!(
                    bits(fast),
                    bits(generic),
                    "{p:?} {x:?} h {h} max_step {max_step}"
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 6 * 169 * 4);
    // A trajectory: 1000 coupled steps of a paper motion, each state from the previous one.
    let p = ScaraParams::default();
    let rp = to_reference(&p);
    let (_, motion) = reference::MOTIONS[0];
    let (mut fast, mut generic) = (State::zeros(), State::zeros());
    for k in 0..1000 {
        let tau = Vector2::from(motion.torque(&rp, k as f64 * 1e-3));
        fast = integrate(&p, &fast, &tau, 1e-3, DEFAULT_MAX_STEP).expect("finite");
        generic = integrator::integrate_with(
            &integrator::RK6,
            &p,
            &generic,
            &tau,
            1e-3,
            DEFAULT_MAX_STEP,
        )
        .expect("finite");
        assert_eq!(bits(Ok(fast)), bits(Ok(generic)), "step {k}");
    }
    // The same errors.
    let x = State::new(0.1, 0.2, 0.3, 0.4);
    let huge = Vector2::new(1e300, -1e300);
    assert_eq!(
        bits(integrate(&p, &x, &huge, 1.0, 0.1)),
        bits(integrator::integrate_with(
            &integrator::RK6,
            &p,
            &x,
            &huge,
            1.0,
            0.1
        ))
    );
}

#[test]
fn sub_steps_are_equal_divisions() {
    // n sub-steps of h/n are exactly n calls with h/n each (no accumulated step sizes).
    let p = ScaraParams::default();
    let x = State::new(0.1, 0.4, 2.0, -1.0);
    let tau = Vector2::new(0.01, 0.02);
    let h = 1e-3;
    let once = integrate(&p, &x, &tau, h, h / 4.0).expect("finite");
    let mut y = x;
    for _ in 0..4 {
        y = integrate(&p, &y, &tau, h / 4.0, h / 4.0).expect("finite");
    }
    assert_eq!(once, y);
    assert_eq!(integrate(&p, &x, &tau, 0.0, DEFAULT_MAX_STEP), Ok(x));
}

#[test]
fn substeps_edge_cases() {
    assert_eq!(substeps(1e-3, 1e-3), 1);
    assert_eq!(substeps(1e-3, 1e-4), 10);
    assert_eq!(substeps(1e-3, 5e-4), 2);
    assert_eq!(substeps(1e-3, 3e-4), 4);
    assert_eq!(substeps(0.3, 0.1), 3);
    assert_eq!(substeps(0.1, 1e-3), 100);
    assert_eq!(substeps(0.7, 0.1), 7);
    assert_eq!(substeps(1.0 + 1e-6, 1.0), 2);
    assert_eq!(substeps(1.0 + 1e-12, 1.0), 1);
    assert_eq!(substeps(1e-3, 1.0), 1);
    assert_eq!(substeps(0.0, 1e-3), 1);
    assert_eq!(substeps(f64::NAN, 1e-3), 1);
    assert_eq!(substeps(1e-3, f64::NAN), 1);
    assert_eq!(substeps(1e-3, 0.0), MAX_SUBSTEPS);
    assert_eq!(substeps(1.0, 1e-9), MAX_SUBSTEPS);
    assert_eq!(substeps(f64::INFINITY, 1.0), MAX_SUBSTEPS);
    assert_eq!(substeps(f64::MAX, f64::MIN_POSITIVE), MAX_SUBSTEPS);
    assert_eq!(substeps(1.0, 1e-6), 1_000_000);
    assert_eq!(substeps(1.0, 2e-6), 500_000);
}

#[test]
fn non_finite_inputs_give_errors_not_panics() {
    let p = ScaraParams::default();
    let x = State::new(0.1, 0.2, 0.3, 0.4);
    let ok_tau = Vector2::new(0.01, 0.01);
    let (q, qd) = split(&x);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let tau = Vector2::new(bad, 0.0);
        assert_eq!(
            integrate(&p, &x, &tau, 1e-3, DEFAULT_MAX_STEP),
            Err(DynamicsError::NonFinite)
        );
        assert_eq!(
            forward_dynamics(&p, &q, &qd, &tau),
            Err(DynamicsError::NonFinite)
        );
        let mut y = x;
        y[1] = bad;
        assert_eq!(
            integrate(&p, &y, &ok_tau, 1e-3, DEFAULT_MAX_STEP),
            Err(DynamicsError::NonFinite)
        );
        assert!(forward_dynamics(&p, &Vector2::new(bad, 0.0), &qd, &ok_tau).is_err());
        for field in 0..8 {
            let mut b = p;
            *[
                &mut b.m1, &mut b.m2, &mut b.l1, &mut b.l2, &mut b.f1, &mut b.f2, &mut b.h1,
                &mut b.h2,
            ][field] = bad;
            let refused = table_verdict(&b).unwrap_err();
            assert!(refused.contains("not a finite number"), "{refused}");
            assert!(integrate(&b, &x, &ok_tau, 1e-3, DEFAULT_MAX_STEP).is_err());
        }
        for h in [bad, -1e-3] {
            assert!(matches!(
                integrate(&p, &x, &ok_tau, h, DEFAULT_MAX_STEP),
                Err(DynamicsError::InvalidParameter(_))
            ));
        }
        for max_step in [bad, 0.0, -1e-3] {
            assert!(matches!(
                integrate(&p, &x, &ok_tau, 1e-3, max_step),
                Err(DynamicsError::InvalidParameter(_))
            ));
        }
    }
    // Finite but overflowing: the rates blow up to infinity within the step.
    let huge = Vector2::new(1e300, -1e300);
    assert_eq!(
        integrate(&p, &x, &huge, 1.0, 0.1),
        Err(DynamicsError::NonFinite)
    );
}

#[test]
fn invalid_parameters_are_named_and_non_spd_is_rejected() {
    let d = ScaraParams::default();
    // A negative parameter: refused by the table, naming it.
    let err = table_verdict(&ScaraParams { l2: -0.1, ..d }).unwrap_err();
    assert!(err.starts_with("l2 = -0.1"), "{err}");
    assert!(err.contains("below min = 0.0"), "{err}");
    let zero = ScaraParams {
        m1: 0.0,
        m2: 0.0,
        l1: 0.0,
        l2: 0.0,
        f1: 0.0,
        f2: 0.0,
        h1: 0.0,
        h2: 0.0,
    };
    assert_eq!(table_verdict(&zero), Ok(()));
    assert_eq!(
        zero.check_mass_matrix(),
        Err(DynamicsError::NotPositiveDefinite)
    );
    let massless = ScaraParams {
        m1: 0.0,
        m2: 0.0,
        ..d
    };
    assert_eq!(table_verdict(&massless), Ok(()));
    assert_eq!(massless.check_mass_matrix(), Ok(()));
    let overflow = ScaraParams {
        m1: 1e300,
        l1: 1e10,
        ..d
    };
    assert_eq!(table_verdict(&overflow), Ok(()));
    assert_eq!(overflow.check_mass_matrix(), Err(DynamicsError::NonFinite));
    // Negative motor inertias chosen so J0 is SPD only away from parallel links:
    // J11 J22 < J12² but J11, J22 > 0.
    let p = ScaraParams {
        m1: 0.0,
        h1: -0.000_15,
        h2: -0.000_45,
        ..d
    };
    assert!(p.j11() > 0.0 && p.j22() > 0.0 && p.j11() * p.j22() < p.j12() * p.j12());
    let err = table_verdict(&p).unwrap_err();
    assert!(err.starts_with("h1 = -0.00015"), "{err}");
    let zero_v = Vector2::zeros();
    assert_eq!(
        forward_dynamics(&p, &Vector2::new(0.3, 0.3), &zero_v, &zero_v),
        Err(DynamicsError::NotPositiveDefinite)
    );
    assert!(forward_dynamics(&p, &Vector2::new(0.0, 90.0 * DEG), &zero_v, &zero_v).is_ok());
    let x = State::new(0.3, 0.3, 0.0, 0.0);
    assert_eq!(
        integrate(&p, &x, &zero_v, 1e-3, DEFAULT_MAX_STEP),
        Err(DynamicsError::NotPositiveDefinite)
    );
    // The integrator checks the parameters once (`Coefficients::checked`), not the angles a
    // step passes through: refused at 90° as well, where this J0 happens to be SPD.
    assert_eq!(
        Coefficients::checked(&p),
        Err(DynamicsError::NotPositiveDefinite)
    );
    let x = State::new(0.0, 90.0 * DEG, 0.0, 0.0);
    assert_eq!(
        integrate(&p, &x, &zero_v, 1e-3, DEFAULT_MAX_STEP),
        Err(DynamicsError::NotPositiveDefinite)
    );
    let negative_j11 = ScaraParams { h1: -1.0, ..d };
    assert_eq!(
        forward_dynamics(&negative_j11, &zero_v, &zero_v, &zero_v),
        Err(DynamicsError::NotPositiveDefinite)
    );
    assert_eq!(
        Coefficients::checked(&negative_j11),
        Err(DynamicsError::NotPositiveDefinite)
    );
    // Finite parameters whose products overflow, and a NaN one.
    assert_eq!(
        Coefficients::checked(&ScaraParams {
            m1: 1e300,
            l1: 1e10,
            ..d
        }),
        Err(DynamicsError::NonFinite)
    );
    assert_eq!(
        Coefficients::checked(&ScaraParams { m2: f64::NAN, ..d }),
        Err(DynamicsError::NonFinite)
    );
    for p in perturbed() {
        assert_eq!(Coefficients::checked(&p), Ok(Coefficients::of(&p)));
    }
    for e in [DynamicsError::NonFinite, DynamicsError::NotPositiveDefinite] {
        let boxed: Box<dyn std::error::Error> = Box::new(e);
        assert!(!boxed.to_string().is_empty());
    }
}

#[test]
fn tip_position_follows_eqs_5_and_6() {
    let p = ScaraParams::default();
    let (a, b) = (2.0 * p.l1, 2.0 * p.l2);
    let close = |u: Vector2<f64>, v: Vector2<f64>| (u - v).abs().max() < 1e-15;
    assert!(close(
        tip_position(&p, &Vector2::zeros()),
        Vector2::new(0.0, a + b)
    ));
    assert!(close(
        tip_position(&p, &Vector2::new(90.0 * DEG, 0.0)),
        Vector2::new(a, b)
    ));
    assert!(close(
        tip_position(&p, &Vector2::new(0.0, -90.0 * DEG)),
        Vector2::new(-b, a)
    ));
    // Law of cosines: |tip|² = a² + b² + 2ab cos(θ2 - θ1).
    for q in angles() {
        let r2 = tip_position(&p, &q).norm_squared();
        let want = a * a + b * b + 2.0 * a * b * (q[1] - q[0]).cos();
        assert!((r2 - want).abs() < 1e-16);
    }
}
