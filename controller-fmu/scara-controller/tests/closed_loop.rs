//! The sampled controller in closed loop with a perfect linear plant `J θ̈ + F0 θ̇ = τ`
//! (the paper's linearisation, eq. 25-28, integrated here), with the FMU's sampled-data
//! semantics: at `t_k` the block input is `w_k = [r(t_k), θ(t_k)]`, the torque
//! `τ_k = C x_k + D w_k` is held over `[t_k, t_k + h)`, and `x_{k+1} = Φ x_k + Γ w_k`.
//!
//! Truth: eq. (43) (and eq. 42 without reference filter) in closed form, plus a first-order
//! theory of the sampling error, derived here:
//!
//! A sample-and-hold acts on smooth signals like a delay of `h/2` (to first order in `h`). The
//! error `e = r − θ` is sampled and held into the controller; its dynamic part `C x` is
//! sampled and held once more at the output, its feedthrough `D e_k` is not. Per joint (the
//! perfect model makes the loop `P C = diag(c_i)/s²`; the small friction coupling that the
//! holds leave, see the decoupling test, is neglected here), the controller acts as
//! `c_eff ≈ c (1 − s h/2 · (2 − d/c))`, `d = c(∞)`. With the loop gain `L = c/s²`,
//! `T = L/(1 + L) = f` and `S = 1 − f`, a relative loop change `α` on the reference path and
//! `β` on the feedback path changes the response by `δy ≈ f (α − f β) r`. So:
//!
//! - filtered reference (smooth, both paths see `α = β = −(s h/2)(2 − d/c)`):
//!   `δy ≈ −(h/2) (1 − f)(2 − d/c) ẏ`, `ẏ` the ideal velocity of eq. (43);
//! - raw step at a communication point (its hold is exact, `α = −(s h/2)(1 − d/c)`):
//!   `δy ≈ −(h/2) [(1 − d/c) − f (2 − d/c)] ẏ_F`, `ẏ_F` the velocity of eq. (42).
//!
//! With `σ = λ s`, `1 − f = σ² g(σ)/(σ + 1)^n`, `g(σ) = ((σ + 1)^n − 1 − n σ)/σ²`, and
//! `d/c = δ g(σ)/(n σ + 1)` with `δ = n` if `n = 3` (c biproper) and 0 otherwise. The
//! predicted error is `−(h/2)(r/λ) ρ(τ)`, `ρ` the impulse response of a rational function of
//! `σ` in the time `τ = (t − t_s)/λ`, computed here by RK4. The tests check that the actual
//! error equals this prediction up to a second-order remainder, and bound the error by it.

mod common;

use nalgebra::{SVector, Vector2};
use scara_controller::imc::{Filter, classical, literal};
use scara_controller::lti::{Block, Lti, NW, NX};
use scara_controller::nominal::{ScaraParams, nominal};
use scara_controller::reference::filtered_step;
use scara_reference::imc_theory::{
    binomial as binom, factorial, g_delta, impulse, poly_add as padd, poly_mul as pmul,
};

/// The IMC filter time constant of these tests [s] (Table 3).
const LAMBDA: f64 = 0.01;
/// Step time [s] and size [rad].
const TS: f64 = 0.1;
const R: f64 = 0.5;
/// The communication step of the default experiment [s].
const H: f64 = 1e-3;
/// Simulated time [s]: the responses have settled 0.4 s after the step.
const T_END: f64 = 0.5;

/// A sampled trajectory: `θ(t_k)` at `t_k = k h`.
struct Run {
    h: f64,
    theta: Vec<Vector2<f64>>,
}

impl Run {
    fn t(&self, k: usize) -> f64 {
        k as f64 * self.h
    }

    /// Index of the first sample at or after `t`.
    fn index(&self, t: f64) -> usize {
        (t / self.h).round() as usize
    }
}

/// The controller `ctrl` (IMC, filtered reference `Tr`, step on `joint`) on the linear plant
/// with parameters `plant`, from rest.
fn simulate(ctrl: &Lti, plant: &ScaraParams, tr: f64, joint: usize, h: f64, t_end: f64) -> Run {
    let blk = Block::from_lti(ctrl).unwrap();
    let disc = blk.discretize(h).unwrap();
    let (j, f0) = common::j_f0(plant);
    let jinv = j.try_inverse().unwrap();
    let mut x = SVector::<f64, NX>::zeros();
    let (mut th, mut om) = (Vector2::zeros(), Vector2::<f64>::zeros());
    let steps = (t_end / h).round() as usize;
    let mut theta = Vec::with_capacity(steps + 1);
    // RK4 sub-steps for the plant with the torque held: its poles are 0 and −eig(J⁻¹F0)
    // (about −1.6 s⁻¹), so 4 sub-steps per step are exact to rounding.
    let sub = 4;
    for k in 0..=steps {
        theta.push(th);
        let mut r = [0.0; 2];
        r[joint] = filtered_step(k as f64 * h, TS, R, tr);
        let w = SVector::<f64, NW>::new(r[0], r[1], th[0], th[1]);
        let z = blk.output(&x, &w);
        let tau = Vector2::new(z[0], z[1]);
        x = disc.step(&x, &w);
        (th, om) = common::held_torque_step(&jinv, &f0, tau, (th, om), h, sub);
    }
    Run { h, theta }
}

fn imc(n: usize) -> Lti {
    let nom = nominal(&ScaraParams::default()).unwrap();
    classical(&nom, [Filter { lambda: LAMBDA, n }; 2])
}

/// Eq. (43) for a step `R` at `TS`: `R (1 − e^{−τ} Σ_{k<n} τ^k/k!)`, `τ = (t − TS)/λ`, and
/// its first two time derivatives.
fn eq43(t: f64, n: usize) -> [f64; 3] {
    let tau = (t - TS) / LAMBDA;
    if tau <= 0.0 {
        return [0.0; 3];
    }
    let e = (-tau).exp();
    let sum: f64 = (0..n).map(|k| tau.powi(k as i32) / factorial(k)).sum();
    let v = tau.powi(n as i32 - 1) * e / factorial(n - 1);
    let a = e * tau.powi(n as i32 - 2) * (n as f64 - 1.0 - tau) / factorial(n - 1);
    [R * (1.0 - e * sum), R / LAMBDA * v, R / LAMBDA.powi(2) * a]
}

/// Eq. (42), `y = F r` without reference filter: eq. (43)'s step response plus `n λ` times
/// its derivative (the numerator `n λ s + 1`).
fn eq42(t: f64, n: usize) -> f64 {
    let [y, v, _] = eq43(t, n);
    y + n as f64 * LAMBDA * v
}

/// The predicted sampling error `−(h/2)(R/λ) ρ((t_k − TS)/λ)` at every sample of a run of
/// step `h` (0 before the step), for the reference filter `Tr` (0: raw step, eq. 42).
fn predicted_error(n: usize, h: f64, tr: f64, samples: usize) -> Vec<f64> {
    let (g, delta) = g_delta(n);
    let nsp1 = [1.0, n as f64]; // n σ + 1
    let two_minus_dc = padd(&[2.0, 2.0 * n as f64], &g, -delta); // (2 − d/c)(nσ + 1)
    let (num, den) = if tr == 0.0 {
        // [(1 − d/c) − f (2 − d/c)] f = [(nσ+1 − δg)(σ+1)^n − (nσ+1)(2(nσ+1) − δg)]/(σ+1)^{2n}
        let one_minus_dc = padd(&nsp1, &g, -delta);
        let num = padd(
            &pmul(&one_minus_dc, &binom(n)),
            &pmul(&nsp1, &two_minus_dc),
            -1.0,
        );
        (num, binom(2 * n))
    } else {
        // (1 − f)(2 − d/c) f f_r = σ² g (2(nσ+1) − δg) / ((σ+1)^{2n} (Tr/λ σ + 1))
        let num = pmul(&pmul(&[0.0, 0.0, 1.0], &g), &two_minus_dc);
        (num, pmul(&[1.0, tr / LAMBDA], &binom(2 * n)))
    };
    let k0 = (TS / h).round() as usize;
    let rho = impulse(&num, &den, h / LAMBDA, samples - k0);
    let mut e = vec![0.0; k0];
    e.extend(rho.iter().map(|r| -(h / 2.0) * (R / LAMBDA) * r));
    e.truncate(samples);
    e
}

/// The continuous response `R f f_r` to the step at every sample of step `h`: the impulse
/// response of `(nσ + 1)/((σ + 1)^n (Tr/λ σ + 1) σ)`.
fn continuous_response(n: usize, h: f64, tr: f64, samples: usize) -> Vec<f64> {
    let den = pmul(&pmul(&binom(n), &[1.0, tr / LAMBDA]), &[0.0, 1.0]);
    let k0 = (TS / h).round() as usize;
    let y = impulse(&[1.0, n as f64], &den, h / LAMBDA, samples - k0);
    let mut out = vec![0.0; k0];
    out.extend(y.iter().map(|v| R * v));
    out.truncate(samples);
    out
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().map(f64::abs).fold(0.0, f64::max)
}

/// `K = J⁻¹ F0` of the test's linear model: the only coupling left in the sampled loop.
fn coupling() -> nalgebra::Matrix2<f64> {
    let (j, f0) = common::j_f0(&ScaraParams::default());
    j.try_inverse().unwrap() * f0
}

#[test]
fn impulse_helper_reproduces_eq_43() {
    // 1/(σ + 1)^n has the impulse response τ^{n−1} e^{−τ}/(n − 1)!.
    for n in [3, 4, 6] {
        let dtau = 0.1;
        let rho = impulse(&[1.0], &binom(n), dtau, 300);
        for (k, r) in rho.iter().enumerate() {
            let tau = k as f64 * dtau;
            let want = tau.powi(n as i32 - 1) * (-tau).exp() / factorial(n - 1);
            assert!(
                (r - want).abs() <= 1e-10,
                "n = {n}, τ = {tau}: {r} vs {want}"
            );
        }
    }
}

/// The sampled loop against eq. (43): error, prediction residual, other joint's angle.
struct Check {
    err: f64,
    pred: f64,
    resid: f64,
    cross: f64,
}

fn check(n: usize, joint: usize, h: f64) -> Check {
    let run = simulate(
        &imc(n),
        &ScaraParams::default(),
        n as f64 * LAMBDA,
        joint,
        h,
        T_END,
    );
    let pred = predicted_error(n, h, n as f64 * LAMBDA, run.theta.len());
    let err: Vec<f64> = (0..run.theta.len())
        .map(|k| run.theta[k][joint] - eq43(run.t(k), n)[0])
        .collect();
    Check {
        err: max_abs(err.iter().copied()),
        pred: max_abs(pred.iter().copied()),
        resid: max_abs(err.iter().zip(&pred).map(|(e, p)| e - p)),
        cross: max_abs(run.theta.iter().map(|th| th[1 - joint])),
    }
}

#[test]
fn step_response_is_eq_43_up_to_the_sampling_error() {
    let k = coupling();
    for n in [3, 4] {
        for joint in [0, 1] {
            let c = check(n, joint, H);
            let c2 = check(n, joint, H / 2.0);
            let at = format!("n = {n}, joint {}", joint + 1);
            // The first-order theory explains the error: what remains is ≤ 25 % of it at
            // h = 1 ms and second order (÷ ≥ 3 when h halves). Hence the bound
            // max |θ − eq. 43| ≤ 1.25 max |predicted|, and the h → 0 limit is eq. (43).
            assert!(
                c.resid <= 0.25 * c.pred,
                "{at}: residual {:e} vs {:e}",
                c.resid,
                c.pred
            );
            assert!(
                c.err <= 1.25 * c.pred,
                "{at}: error {:e} vs {:e}",
                c.err,
                c.pred
            );
            assert!(
                c.resid >= 3.0 * c2.resid,
                "{at}: {:e}, {:e}",
                c.resid,
                c2.resid
            );
            // First order in h.
            let ratio = c.err / c2.err;
            assert!((1.8..=2.4).contains(&ratio), "{at}: error ratio {ratio}");

            // Decoupling. With the torque τ_k = J w_k + F0 z_k held, J⁻¹ cancels the inertia
            // coupling exactly, leaving θ̈ = w_k − K (θ̇ − z_k), K = J⁻¹F0: the other joint
            // is driven by the acceleration −K_ij ε_j, ε_j = θ̇_j − z_j the mismatch between
            // the plant's velocity (integral of the held w_k) and the controller's integrator
            // (exact integral of w): |ε| ≤ 2 h max |θ̈_j| (one step of acceleration within the
            // step, one for the staircase-vs-exact integral). Joint i's loop passes an
            // acceleration to its angle through
            // (1 − f)/s² = λ² g(λs)/(λs + 1)^n = λ² Σ_{j=0}^{n−2} (j + 1)/(λs + 1)^{j+2},
            // a positive impulse response of integral C(n, 2) λ². (For n ≥ 4, c has no
            // feedthrough and the O(h) part of ε averages out: the coupling is then O(h²).)
            let other = 1 - joint;
            let max_acc = max_abs((0..=20_000).map(|i| eq43(TS + i as f64 * 1e-5, n)[2]));
            let cn2 = (n * (n - 1) / 2) as f64;
            let bound = cn2 * LAMBDA.powi(2) * k[(other, joint)].abs() * 2.0 * H * max_acc;
            assert!(
                c.cross <= bound,
                "{at}: other joint {:e} vs {bound:e}",
                c.cross
            );
            assert!(
                c.cross >= 1.8 * c2.cross,
                "{at}: not O(h): {:e}, {:e}",
                c.cross,
                c2.cross
            );
        }
    }
}

#[test]
fn literal_and_classical_loops_agree() {
    let nom = nominal(&ScaraParams::default()).unwrap();
    for n in [3, 4] {
        let filters = [Filter { lambda: LAMBDA, n }; 2];
        for joint in [0, 1] {
            let tr = n as f64 * LAMBDA;
            let plant = ScaraParams::default();
            let a = simulate(&classical(&nom, filters), &plant, tr, joint, H, T_END);
            let b = simulate(&literal(&nom, filters), &plant, tr, joint, H, T_END);
            let d = max_abs(a.theta.iter().zip(&b.theta).map(|(x, y)| (x - y).amax()));
            assert!(d <= 1e-9, "n = {n}, joint {}: {d:e} rad", joint + 1);
        }
    }
}

#[test]
fn without_reference_filter_the_response_overshoots() {
    let n = 3;
    // F's step response peaks where its derivative e^{−τ} τ^{n−2}(n − τ)/(n − 1)! vanishes,
    // τ = n: overshoot e^{−n} (n^n/(n − 1)! − Σ_{k<n} n^k/k!) (= 5 e^{−3} ≈ 24.9 % for n = 3).
    let nf = n as f64;
    let os_c = (-nf).exp()
        * (nf.powi(n as i32) / factorial(n - 1)
            - (0..n)
                .map(|k| nf.powi(k as i32) / factorial(k))
                .sum::<f64>());
    let fine = (0..=100_000)
        .map(|i| eq42(TS + i as f64 * 1e-6, n))
        .fold(0.0, f64::max);
    assert!((fine / R - 1.0 - os_c).abs() <= 1e-9, "{fine} vs {os_c}");

    let one = |h: f64| {
        let run = simulate(&imc(n), &ScaraParams::default(), 0.0, 0, h, T_END);
        let pred = predicted_error(n, h, 0.0, run.theta.len());
        let err: Vec<f64> = (0..run.theta.len())
            .map(|k| run.theta[k][0] - eq42(run.t(k), n))
            .collect();
        let resid = max_abs(err.iter().zip(&pred).map(|(e, p)| e - p));
        let peak = run.theta.iter().map(|th| th[0]).fold(0.0, f64::max);
        let peak_pred = (0..run.theta.len())
            .map(|k| eq42(run.t(k), n) + pred[k])
            .fold(0.0, f64::max);
        (max_abs(pred), resid, peak / R - 1.0, peak_pred / R - 1.0)
    };
    let (pred, resid, os, os_pred) = one(H);
    let (_, resid2, _, _) = one(H / 2.0);
    // The sampled loop is eq. (42) plus the predicted first-order error plus a second-order
    // remainder.
    assert!(resid <= 0.25 * pred, "residual {resid:e} vs {pred:e}");
    assert!(resid >= 3.0 * resid2, "{resid:e}, {resid2:e}");
    // Its overshoot is the continuous one, moved by the first-order error at the peak and
    // at most the remainder.
    let tol = (os_pred - os_c).abs() + resid / R;
    assert!(os > 0.2, "overshoot {os}");
    assert!((os - os_c).abs() <= tol, "overshoot {os} vs {os_c} ± {tol}");
}

/// The time the samples first reach 90 % of `R`, interpolated linearly.
fn rise_90(y: impl IntoIterator<Item = f64>, dt: f64) -> f64 {
    let mut prev = 0.0;
    for (k, v) in y.into_iter().enumerate() {
        if v >= 0.9 * R {
            return (k as f64 - (v - 0.9 * R) / (v - prev)) * dt;
        }
        prev = v;
    }
    panic!("never reached 90 %");
}

#[test]
fn a_slower_reference_filter_rises_later() {
    let n = 3;
    let (mut rises, mut rises_cont) = (vec![], vec![]);
    for tr in [n as f64 * LAMBDA, 0.06] {
        let run = simulate(&imc(n), &ScaraParams::default(), tr, 0, H, T_END);
        let len = run.theta.len();
        let cont = continuous_response(n, H, tr, len);
        let pred = predicted_error(n, H, tr, len);
        if tr == n as f64 * LAMBDA {
            let d = max_abs((0..len).map(|k| cont[k] - eq43(run.t(k), n)[0]));
            assert!(d <= 1e-10, "{d:e}");
        }
        let sampled = rise_90(run.theta.iter().map(|th| th[0]), H);
        let t_cont = rise_90(cont.iter().copied(), H);
        let t_pred = rise_90(cont.iter().zip(&pred).map(|(c, p)| c + p), H);
        // The sampled rise is the predicted one, up to the remainder (≤ 25 % of the largest
        // predicted error, as asserted above) divided by the slope there.
        let k90 = (t_cont / H) as usize;
        let slope = (cont[k90 + 1] - cont[k90]) / H;
        let tol = 0.25 * max_abs(pred.iter().copied()) / slope;
        assert!(
            (sampled - t_pred).abs() <= tol,
            "Tr = {tr}: 90 % at {sampled} s, predicted {t_pred} ± {tol} (continuous {t_cont})"
        );
        rises.push(sampled);
        rises_cont.push(t_cont);
    }
    // Tr = 0.06 is slower, by about the continuous difference (76 ms).
    let (d, dc) = (rises[1] - rises[0], rises_cont[1] - rises_cont[0]);
    assert!(
        d >= 0.9 * dc && dc > 0.05,
        "sampled {rises:?}, continuous {rises_cont:?}"
    );
}

#[test]
fn model_mismatch_still_converges() {
    // The plant's link 2 is 50 % heavier than the controller's model; the integrator in C
    // still removes the steady-state error.
    let n = 3;
    let run = simulate(
        &imc(n),
        &common::heavier_link2(),
        n as f64 * LAMBDA,
        0,
        H,
        3.0,
    );
    let err = |t: f64| {
        let th = run.theta[run.index(t)];
        Vector2::new(th[0] - R, th[1]).amax()
    };
    assert!(max_abs(run.theta.iter().map(|th| th.amax())) < 2.0 * R);
    assert!(
        err(3.0) <= 0.25 * err(1.0),
        "{:e}, {:e}",
        err(1.0),
        err(3.0)
    );
    assert!(err(3.0) <= 1e-6, "{:e}", err(3.0));
}
