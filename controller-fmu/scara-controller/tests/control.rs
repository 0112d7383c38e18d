//! The controller's transfer functions, its exact discretisation and the reference filter,
//! checked against closed forms written here from the paper's equations (not from the code).
//! The sampled closed loop is in `closed_loop.rs`.

mod common;

use nalgebra::{DMatrix, Matrix2, SMatrix};
use num_complex::Complex64;
use scara_controller::imc::{Filter, classical, literal, model_block, q_block};
use scara_controller::lti::{Block, Lti, NW, NX};
use scara_controller::nominal::{ScaraParams, nominal};
use scara_controller::pid::{Gains, pid};
use scara_controller::reference::{filter_step, filtered_step, step};

/// Frequencies [rad/s] of the frequency-response checks.
const OMEGAS: [f64; 6] = [0.1, 1.0, 10.0, 100.0, 1e3, 1e4];

fn cx(v: f64) -> Complex64 {
    Complex64::new(v, 0.0)
}

fn jw(w: f64) -> Complex64 {
    Complex64::new(0.0, w)
}

/// `C (sI − A)⁻¹ B + D` of `sys`, by a complex LU solve.
fn tf(sys: &Lti, s: Complex64) -> DMatrix<Complex64> {
    let nx = sys.nx();
    let m = DMatrix::<Complex64>::identity(nx, nx) * s - sys.a.map(cx);
    let x = m.lu().solve(&sys.b.map(cx)).expect("sI - A is singular");
    sys.c.map(cx) * x + sys.d.map(cx)
}

fn c2(m: &Matrix2<f64>) -> DMatrix<Complex64> {
    DMatrix::from_fn(2, 2, |i, j| cx(m[(i, j)]))
}

/// The largest entry-wise relative difference `|a − b| / |b|`.
fn rel(a: &DMatrix<Complex64>, b: &DMatrix<Complex64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (x - y).norm() / y.norm())
        .fold(0.0, f64::max)
}

/// `|a − b|` relative to the largest entry of `b`.
fn rel_norm(a: &DMatrix<Complex64>, b: &DMatrix<Complex64>) -> f64 {
    let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
    (a - b).iter().map(|v| v.norm()).fold(0.0, f64::max) / scale
}

/// Eq. (35): `f(s) = (n λ s + 1)/(λ s + 1)^n`.
fn f_imc(s: Complex64, lambda: f64, n: usize) -> Complex64 {
    (cx(n as f64 * lambda) * s + 1.0) / (cx(lambda) * s + 1.0).powi(n as i32)
}

/// Nominal parameters away from Table 2 (heavier link 2, other friction and motor inertia).
fn odd_nominal() -> ScaraParams {
    ScaraParams {
        f1: 0.003,
        h2: 0.004,
        ..common::heavier_link2()
    }
}

/// Filter pairs with different orders and time constants per joint.
fn filter_pairs() -> Vec<[Filter; 2]> {
    let f = |lambda, n| Filter { lambda, n };
    vec![
        [f(0.01, 3), f(0.02, 3)],
        [f(0.02, 4), f(0.01, 5)],
        [f(0.01, 6), f(0.015, 4)],
        [f(0.03, 5), f(0.01, 6)],
    ]
}

/// `diag(f_1, f_2)`.
fn f_diag(s: Complex64, filters: [Filter; 2]) -> DMatrix<Complex64> {
    let mut m = DMatrix::zeros(2, 2);
    for (i, f) in filters.iter().enumerate() {
        m[(i, i)] = f_imc(s, f.lambda, f.n);
    }
    m
}

/// `C(s) = (J + F0/s) diag(c_i)`, `c_i = s² f_i / (1 − f_i)`: from `P~ Q = F`,
/// `C = Q (I − P~ Q)⁻¹ = (J s² + F0 s) F (I − F)⁻¹`. `1 − f_i` is formed by subtraction; at
/// the lowest test frequency `|1 − f| ≥ 3 (λω)² = 3e-6`, so the cancellation costs at most
/// ~1e-10.
fn c_closed_form(s: Complex64, p: &ScaraParams, filters: [Filter; 2]) -> DMatrix<Complex64> {
    let (j, f0) = common::j_f0(p);
    let mut c = DMatrix::zeros(2, 2);
    for (i, f) in filters.iter().enumerate() {
        let fi = f_imc(s, f.lambda, f.n);
        c[(i, i)] = s * s * fi / (1.0 - fi);
    }
    (c2(&j) + c2(&f0) / s) * c
}

/// `Q(s) = (J s² + F0 s) F(s)` (eqs 32-36, with NOTES item 9: no minus sign).
fn q_closed_form(s: Complex64, p: &ScaraParams, filters: [Filter; 2]) -> DMatrix<Complex64> {
    let (j, f0) = common::j_f0(p);
    (c2(&j) * s * s + c2(&f0) * s) * f_diag(s, filters)
}

/// The `r` columns (0, 1) and `y` columns (2, 3) of the torque rows of a block's TF.
fn torque_parts(g: &DMatrix<Complex64>) -> (DMatrix<Complex64>, DMatrix<Complex64>) {
    (
        g.view((0, 0), (2, 2)).into_owned(),
        g.view((0, 2), (2, 2)).into_owned(),
    )
}

#[test]
fn nominal_model_is_the_papers_linearisation() {
    for p in [ScaraParams::default(), odd_nominal()] {
        let nom = nominal(&p).unwrap();
        let (j, f0) = common::j_f0(&p);
        assert!((nom.j - j).abs().max() <= 1e-15 * j.abs().max());
        assert_eq!(nom.f0, f0);
    }
}

#[test]
fn classical_controller_is_the_closed_form() {
    let p = odd_nominal();
    let nom = nominal(&p).unwrap();
    for filters in filter_pairs() {
        let sys = classical(&nom, filters);
        // Integrator plus the n − 2 states of c_i per joint.
        assert_eq!(sys.nx(), filters[0].n - 1 + filters[1].n - 1);
        for w in OMEGAS {
            let s = jw(w);
            let g = tf(&sys, s);
            let (gr, gy) = torque_parts(&g);
            let want = c_closed_form(s, &p, filters);
            let e = rel(&gr, &want);
            assert!(e <= 1e-9, "{filters:?} at {w} rad/s: relative error {e:e}");
            // τ = C (r − y): the y columns are exactly −C.
            assert_eq!(gy, -&gr, "{filters:?} at {w} rad/s");
            // No internal model output.
            assert!(g.view((2, 0), (2, 4)).iter().all(|v| *v == cx(0.0)));
        }
    }
}

#[test]
fn model_times_q_is_the_imc_filter_and_c_is_q_over_one_minus_pq() {
    let p = odd_nominal();
    let nom = nominal(&p).unwrap();
    let pm = model_block(&nom);
    for filters in filter_pairs() {
        let q = q_block(&nom, filters);
        let cl = classical(&nom, filters);
        for w in OMEGAS {
            let s = jw(w);
            // The internal model is (J s² + F0 s)⁻¹ (eq. 29 with B = [0; +J⁻¹], NOTES item 7).
            let (j, f0) = common::j_f0(&p);
            let pt = tf(&pm, s);
            let p_want = (c2(&j) * s * s + c2(&f0) * s).try_inverse().unwrap();
            assert!(rel_norm(&pt, &p_want) <= 1e-12, "P~ at {w} rad/s");
            let pq = &pt * tf(&q, s);
            let e = rel_norm(&pq, &f_diag(s, filters));
            assert!(e <= 1e-9, "{filters:?}: P~ Q − F at {w} rad/s: {e:e}");
            // C = Q (I − P~ Q)⁻¹ from the two blocks' TFs. At low frequency `I − P~ Q` is a
            // difference of near-equal numbers (|1 − f| ~ 3 (λω)²) and `Q ~ F0 s` is itself
            // computed as a difference of terms ~J/λ² (relative error ~1e-8 at 1 rad/s), so
            // compare from 10 rad/s on, where both effects stay below 1e-11.
            if w >= 10.0 {
                let c = tf(&q, s) * (DMatrix::identity(2, 2) - pq).try_inverse().unwrap();
                let (gr, _) = torque_parts(&tf(&cl, s));
                let e = rel(&gr, &c);
                assert!(
                    e <= 1e-9,
                    "{filters:?}: C vs Q (I − P~Q)⁻¹ at {w} rad/s: {e:e}"
                );
            }
        }
    }
}

#[test]
fn q_block_and_literal_structure() {
    let p = odd_nominal();
    let nom = nominal(&p).unwrap();
    for filters in filter_pairs() {
        let q = q_block(&nom, filters);
        let lit = literal(&nom, filters);
        let pm = model_block(&nom);
        for w in OMEGAS {
            let s = jw(w);
            let e = rel(&tf(&q, s), &q_closed_form(s, &p, filters));
            assert!(e <= 1e-9, "{filters:?}: Q at {w} rad/s: {e:e}");
            // The literal block as a whole contains the internal model's poles at s = 0,
            // cancelled by the zeros of Q at s = 0 (modes that do not show in τ). Its
            // (sI − A)⁻¹ is then much larger than the result at low frequency, where the TF
            // is a difference of large, nearly equal terms: the relative error of evaluating
            // it grows like ω⁻⁴ towards low frequency, ~2e-5 at 0.1 rad/s for n = 3. That is
            // the conditioning of this realisation, not an error of the block (its closed
            // loop matches the classical one to 1e-9 rad in `closed_loop.rs`). So compare
            // the whole block where it is well conditioned, Q itself at every frequency.
            if w >= 10.0 {
                let g = tf(&lit, s);
                let (gr, gy) = torque_parts(&g);
                let c = c_closed_form(s, &p, filters);
                let e = rel(&gr, &c);
                assert!(e <= 1e-9, "{filters:?}: literal τ/r at {w} rad/s: {e:e}");
                let e = rel(&gy, &(-&c));
                assert!(e <= 1e-9, "{filters:?}: literal τ/y at {w} rad/s: {e:e}");
                // Its model output ŷ = P~ τ = P~ C (r − y).
                let yhat = g.view((2, 0), (2, 2)).into_owned();
                let e = rel_norm(&yhat, &(tf(&pm, s) * &c));
                assert!(e <= 1e-9, "{filters:?}: literal ŷ/r at {w} rad/s: {e:e}");
            }
        }
    }
}

#[test]
fn pid_is_the_parallel_form_per_joint() {
    let gains = [
        Gains {
            kp: 0.5,
            ki: 0.7,
            kd: 0.3,
        },
        Gains {
            kp: 1.1,
            ki: 2.0,
            kd: 0.9,
        },
    ];
    for n in [100.0, 37.0] {
        let sys = pid(gains, n);
        for w in OMEGAS {
            let s = jw(w);
            let g = tf(&sys, s);
            for (i, k) in gains.iter().enumerate() {
                let want = cx(k.kp) + cx(k.ki) / s + cx(k.kd * n) * s / (s + n);
                let e = (g[(i, i)] - want).norm() / want.norm();
                assert!(e <= 1e-12, "joint {i} at {w} rad/s: {e:e}");
                assert_eq!(g[(i, 2 + i)], -g[(i, i)]);
                // Decentralised: joint i's torque ignores joint 1 − i.
                let o = 1 - i;
                assert!(g[(i, o)].norm() <= 1e-15 * want.norm());
                assert!(g[(i, 2 + o)].norm() <= 1e-15 * want.norm());
            }
            assert!(g.view((2, 0), (2, 4)).iter().all(|v| *v == cx(0.0)));
        }
    }
}

/// `exp([[A, B], [0, 0]] h)` by the classic Runge-Kutta method on `Ẋ = M X`, `X(0) = I`,
/// with `steps` steps: independent of the Padé approximant behind `Block::discretize`.
fn rk4_phi_gamma(sys: &Lti, h: f64, steps: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let (nx, nw) = (sys.nx(), sys.b.ncols());
    let mut m = DMatrix::zeros(nx + nw, nx + nw);
    m.view_mut((0, 0), (nx, nx)).copy_from(&sys.a);
    m.view_mut((0, nx), (nx, nw)).copy_from(&sys.b);
    let dt = h / steps as f64;
    let mut x = DMatrix::<f64>::identity(nx + nw, nx + nw);
    for _ in 0..steps {
        let k1 = &m * &x;
        let k2 = &m * (&x + &k1 * (dt / 2.0));
        let k3 = &m * (&x + &k2 * (dt / 2.0));
        let k4 = &m * (&x + &k3 * dt);
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    (
        x.view((0, 0), (nx, nx)).into_owned(),
        x.view((0, nx), (nx, nw)).into_owned(),
    )
}

/// The blocks the FMU can build: classical and literal IMC, PID.
fn blocks() -> Vec<(&'static str, Lti)> {
    let nom = nominal(&odd_nominal()).unwrap();
    let f = |lambda, n| Filter { lambda, n };
    let g = |k| Gains {
        kp: k,
        ki: k,
        kd: k,
    };
    vec![
        ("classical 3/6", classical(&nom, [f(0.01, 3), f(0.02, 6)])),
        ("literal 6/4", literal(&nom, [f(0.01, 6), f(0.015, 4)])),
        ("literal 3/3", literal(&nom, [f(0.01, 3), f(0.01, 3)])),
        ("pid", pid([g(0.5), g(1.0)], 100.0)),
    ]
}

#[test]
fn discretisation_matches_an_independent_integration() {
    for (name, sys) in blocks() {
        let blk = Block::from_lti(&sys).unwrap();
        let nx = sys.nx();
        for h in [1e-3, 4e-3] {
            let d = blk.discretize(h).unwrap();
            // The fastest pole is 100 rad/s (PID's N) or at most about 4/λ = 400 rad/s: steps
            // of 5 µs keep |p dt| ≤ 2e-3, where RK4's relative error is ~(p dt)⁴/120 per unit
            // of p t, far below the tolerance.
            let (phi, gamma) = rk4_phi_gamma(&sys, h, (h / 5e-6).round() as usize);
            let scale = phi.abs().max().max(1.0);
            let e = (d.phi.view((0, 0), (nx, nx)) - &phi).abs().max() / scale;
            assert!(
                e <= 1e-10,
                "{name}, h = {h}: Φ differs by {e:e} (scale {scale:e})"
            );
            let scale = gamma.abs().max().max(h);
            let e = (d.gamma.view((0, 0), (nx, NW)) - &gamma).abs().max() / scale;
            assert!(
                e <= 1e-10,
                "{name}, h = {h}: Γ differs by {e:e} (scale {scale:e})"
            );
            // The padding stays inert: Φ = I and Γ = 0 on the unused states.
            for r in nx..NX {
                for c in 0..NX {
                    let want = if r == c { 1.0 } else { 0.0 };
                    assert_eq!(d.phi[(r, c)], want, "{name}: Φ[{r},{c}]");
                    assert_eq!(d.phi[(c, r)], want, "{name}: Φ[{c},{r}]");
                }
                for c in 0..NW {
                    assert_eq!(d.gamma[(r, c)], 0.0, "{name}: Γ[{r},{c}]");
                }
            }
        }
    }
}

#[test]
fn discretisation_of_the_pid_is_its_closed_form() {
    // A has integrators (singular) and the filter pole −N: with e held over h the integrator
    // gains e h, the derivative filter q relaxes as e^{−N h} towards e/N.
    let n = 100.0;
    let g = Gains {
        kp: 0.5,
        ki: 0.5,
        kd: 0.5,
    };
    let blk = Block::from_lti(&pid([g, g], n)).unwrap();
    for h in [1e-4, 1e-3, 0.05] {
        let d = blk.discretize(h).unwrap();
        let decay = (-n * h).exp();
        for i in 0..2 {
            let (int, filt) = (2 * i, 2 * i + 1);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1e-3);
            assert!(close(d.phi[(int, int)], 1.0));
            assert!(close(d.phi[(filt, filt)], decay));
            assert!(close(d.gamma[(int, i)], h) && close(d.gamma[(int, 2 + i)], -h));
            let q = -(-n * h).exp_m1() / n;
            assert!(close(d.gamma[(filt, i)], q) && close(d.gamma[(filt, 2 + i)], -q));
        }
    }
}

#[test]
fn held_input_steps_compose_exactly() {
    // For inputs held over [0, k h], k steps of h are one step of k h:
    // Φ(k h) = Φ(h)^k and Γ(k h) = Σ_{j<k} Φ(h)^j Γ(h).
    let k = 10;
    for (name, sys) in blocks() {
        let blk = Block::from_lti(&sys).unwrap();
        for h in [1e-4, 1e-3] {
            let one = blk.discretize(h).unwrap();
            let big = blk.discretize(k as f64 * h).unwrap();
            let mut phi_k = SMatrix::<f64, NX, NX>::identity();
            let mut gamma_k = SMatrix::<f64, NX, NW>::zeros();
            for _ in 0..k {
                gamma_k = one.phi * gamma_k + one.gamma;
                phi_k = one.phi * phi_k;
            }
            let e = (phi_k - big.phi).abs().max() / big.phi.abs().max();
            assert!(e <= 1e-11, "{name}, h = {h}: Φ(h)^k vs Φ(kh): {e:e}");
            let e = (gamma_k - big.gamma).abs().max() / big.gamma.abs().max();
            assert!(e <= 1e-11, "{name}, h = {h}: Γ: {e:e}");
        }
    }
}

#[test]
fn filtered_step_is_the_first_order_response() {
    let (ts, r1) = (0.1, 0.5);
    for tr in [0.01, 0.03, 0.06] {
        for k in 0..=400 {
            let t = k as f64 * 1e-3;
            let want = if t <= ts {
                0.0
            } else {
                r1 * (1.0 - (-(t - ts) / tr).exp())
            };
            let got = filtered_step(t, ts, r1, tr);
            assert!(
                (got - want).abs() <= 1e-15,
                "Tr = {tr}, t = {t}: {got} vs {want}"
            );
        }
    }
    // Tr = 0: no filter, the raw step (on at t_s).
    for k in 0..=400 {
        let t = k as f64 * 1e-3;
        let want = if k >= 100 { r1 } else { 0.0 };
        assert_eq!(filtered_step(t, ts, r1, 0.0), want, "t = {t}");
        assert_eq!(step(t, ts, r1), want, "t = {t}");
    }
}

#[test]
fn filter_step_iterated_is_the_continuous_solution() {
    // dr_f/dt = (r_in − r_f)/T with r_in held: r_f(t) = r_in + (r_f(0) − r_in) e^{−t/T}.
    let (r0, r_in) = (-0.2, 0.7);
    for (tr, h) in [(0.03, 1e-3), (0.06, 2.5e-4), (0.01, 0.02), (1.0, 1e-6)] {
        let mut r_f = r0;
        for k in 1..=500 {
            r_f = filter_step(r_f, r_in, h, tr);
            let want = r_in + (r0 - r_in) * (-(k as f64) * h / tr).exp();
            assert!(
                (r_f - want).abs() <= 1e-14,
                "Tr = {tr}, step {k}: {r_f} vs {want}"
            );
        }
    }
    // Tr = 0 passes the input through.
    assert_eq!(filter_step(0.3, -1.25, 1e-3, 0.0), -1.25);
}
