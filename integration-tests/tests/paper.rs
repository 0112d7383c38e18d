//! The paper's claims (sections 3-4, Figs 4-7) through the packaged `ScaraPlant.fmu` and
//! `ScaraController.fmu` in closed loop, each checked against a closed form or a first-order
//! theory written in `scara_reference::imc_theory`, never against numbers of an earlier run.
//!
//! How a sampled IMC response is predicted (`imc_theory` module documentation):
//!
//! `θ1(t_k) = y_c(t_k) + p_h(t_k) + δθ(t_k) + R_h(t_k)` where
//! - `y_c` is the continuous response `r f f_r` (eq. 43 for `T_r = n λ`, eq. 42 for `T_r = 0`);
//! - `p_h` is the first-order sampling error (a sample-and-hold acts as a delay of `h/2`:
//!   `δy ≈ −(h/2)(1 − f)(2 − d/c) ẏ`), exactly proportional to `h`;
//! - `δθ` is the first-order effect of the plant's nonlinearity (and of a model error): the
//!   coupling torque `d = (J − J0(θ)) θ̈ − D0(θ) θ̇²` along `y_c` (zero on parallel links) acts
//!   as an input disturbance, `δθ = (I − F) P~ d`;
//! - `R_h` is what the theory leaves: second order in `h` (the next terms of the holds'
//!   expansion in `s h`, relative size `O(h/λ)` = 0.1 at 1 ms), the friction coupling
//!   `J⁻¹F0` the per-joint theory neglects, and the second-order part of `δθ`.
//!
//! [`REMAINDER`] bounds `R_h` by 25 % of `max |p_h|` (2.5 times `h/λ`); the parallel-links
//! test checks this bound and that `R_h` is second order, where `δθ` vanishes exactly.

use std::f64::consts::{FRAC_PI_6, PI};

use scara_master::{
    CoupledRun, Fmu, Scenario,
    master::CONTROLLER,
    metrics::{JointMetrics, Signal, Step, joint_metrics},
    run_scenario,
};
use scara_reference::imc_theory::{
    ImcLoop, TABLE_2, inverse2, linear_model, linear_plant_response, mul2, mul2v,
};

/// The default communication step (s).
const H: f64 = 1e-3;
/// Table 3: IMC filter time constant (s) and order.
const LAMBDA: f64 = 0.01;
const N: usize = 3;
/// The paper's step (section 4.2): at 0.1 s to θ1 = 30°.
const TS: f64 = 0.1;
const R: f64 = FRAC_PI_6;
const DEG: f64 = PI / 180.0;
/// `R_h ≤ REMAINDER · max |p_h|` (module documentation).
const REMAINDER: f64 = 0.25;
/// The first-order nonlinear prediction `δθ` neglects terms of relative size `J12/J` times
/// the deviation (≪ 1) and the `O(h)` change of the trajectory it is evaluated along (2 %):
/// 10 % of it is allowed for both.
const NL_REMAINDER: f64 = 0.1;
/// Fine grid of the continuous predictions (s).
const DT_FINE: f64 = 1e-5;
/// `C(n, 2)`: the integral of the (positive) impulse response of `(1 − f)/s²` is
/// `C(n, 2) λ²`.
const CN2: f64 = (N * (N - 1) / 2) as f64;

fn fmus() -> (Fmu, Fmu) {
    let p = Fmu::plant().unwrap_or_else(|e| panic!("cannot load the packaged plant: {e}"));
    let c =
        Fmu::controller().unwrap_or_else(|e| panic!("cannot load the packaged controller: {e}"));
    (p, c)
}

fn run(fmus: &(Fmu, Fmu), params: &[(&str, f64)], h: f64, stop: f64) -> CoupledRun {
    let scenario = Scenario {
        params: params.to_vec(),
        ..Scenario::default()
    };
    run_scenario(&fmus.0, &fmus.1, &scenario, h, stop)
        .unwrap_or_else(|e| panic!("{params:?}, h = {h}: {e}"))
}

fn angles(run: &CoupledRun, joint: usize) -> Vec<f64> {
    run.rows.iter().map(|r| r.theta[joint]).collect()
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().map(f64::abs).fold(0.0, f64::max)
}

fn max(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(f64::NEG_INFINITY, f64::max)
}

/// The IMC loop of Table 3 with reference filter `tr` for the paper's step.
fn imc(tr: f64) -> ImcLoop {
    ImcLoop {
        lambda: LAMBDA,
        n: N,
        tr,
        t_step: TS,
        r: R,
    }
}

/// `J`, `F0` of Table 2 (eq. 28), the controller's model and the default plant's.
fn model() -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let (m, l, f, h) = TABLE_2;
    linear_model(m, l, f, h)
}

/// `K = J⁻¹ F0`: the coupling the held torques leave (controller-fmu README, decoupling).
fn coupling() -> [[f64; 2]; 2] {
    let (j, f0) = model();
    mul2(inverse2(j), f0)
}

/// `max |θ̈|` of eq. (43) for the step `R`.
fn max_accel_eq43() -> f64 {
    let lp = imc(N as f64 * LAMBDA);
    max_abs((0..=50_000).map(|i| lp.eq43(TS + i as f64 * DT_FINE)[2]))
}

/// The first-order effect `δθ` of the plant's nonlinearity (plant inertia `j_plant`) on the
/// paper's scenario, at the samples `t_k = k h`, `k < len`.
fn deviation(lp: &ImcLoop, j_plant: [[f64; 2]; 2], h: f64, len: usize) -> Vec<[f64; 2]> {
    let (j, f0) = model();
    let every = (h / DT_FINE).round() as usize;
    let fine = lp.nonlinear_deviation(j, j_plant, f0, DT_FINE, (len - 1) * every + 1);
    (0..len).map(|k| fine[k * every]).collect()
}

/// The predicted joint-1 response `y` at the samples of step `h` (`y_c + p_h + δθ1`) and its
/// parts: the continuous response, `max |p_h|`, `max |δθ_i|` and `δθ`.
struct Prediction {
    y: Vec<f64>,
    cont: Vec<f64>,
    pred_max: f64,
    nl1_max: f64,
    nl2_max: f64,
    nl: Vec<[f64; 2]>,
}

fn predict(lp: &ImcLoop, j_plant: [[f64; 2]; 2], h: f64, len: usize) -> Prediction {
    let cont = lp.continuous_response(h, len);
    let p = lp.predicted_error(h, len);
    let nl = deviation(lp, j_plant, h, len);
    Prediction {
        y: (0..len).map(|k| cont[k] + p[k] + nl[k][0]).collect(),
        cont,
        pred_max: max_abs(p.iter().copied()),
        nl1_max: max_abs(nl.iter().map(|v| v[0])),
        nl2_max: max_abs(nl.iter().map(|v| v[1])),
        nl,
    }
}

impl Prediction {
    /// The bound on what the prediction leaves for joint 1: `R_h` and the second-order part
    /// of `δθ1`.
    fn tolerance(&self) -> f64 {
        REMAINDER * self.pred_max + NL_REMAINDER * self.nl1_max
    }
}

/// The first time the samples `y` (step `h`, from 0) reach `level`, interpolated linearly.
fn crossing(y: &[f64], h: f64, level: f64) -> f64 {
    let k = y
        .iter()
        .position(|&v| v >= level)
        .unwrap_or_else(|| panic!("never reaches {level}"));
    assert!(k > 0, "at {level} from the start");
    (k as f64 - 1.0 + (level - y[k - 1]) / (y[k] - y[k - 1])) * h
}

/// The continuous slope of `y` at the sample nearest `t`.
fn slope(y: &[f64], h: f64, t: f64) -> f64 {
    let k = (t / h).round() as usize;
    (y[k + 1] - y[k - 1]) / (2.0 * h)
}

/// The overshoot of `y` over `R`, as a fraction of the step.
fn overshoot(y: &[f64]) -> f64 {
    (max(y.iter().copied()) / R - 1.0).max(0.0)
}

/// The metrics of samples `y` of step `h` for the step of joint 1 (or of a joint at rest).
fn metrics(y: &[f64], h: f64, target: f64) -> JointMetrics {
    let time: Vec<f64> = (0..y.len()).map(|k| k as f64 * h).collect();
    joint_metrics(
        Signal {
            time: &time,
            value: y,
        },
        &[],
        Step {
            t_step: TS,
            initial: 0.0,
            target,
        },
    )
}

/// Parallel links (paper notes item 6): along θ1 = θ2 the nonlinear plant is exactly the
/// linearised one, so the coupled FMUs must give eq. (43) on both joints up to the sampling
/// error, and converge to it at first order in `h`.
#[test]
fn parallel_links_converge_to_eq_43_at_first_order() {
    let fmus = fmus();
    let lp = imc(N as f64 * LAMBDA);
    let params = [("controller.step_theta2", R)];
    struct Case {
        err: [f64; 2],
        pred: f64,
        resid: [f64; 2],
        split: f64,
    }
    let case = |h: f64| {
        let run = run(&fmus, &params, h, 1.0);
        let len = run.rows.len();
        let p = lp.predicted_error(h, len);
        let err = |j: usize| -> Vec<f64> {
            run.rows
                .iter()
                .enumerate()
                .map(|(k, r)| r.theta[j] - lp.eq43(k as f64 * h)[0])
                .collect()
        };
        let (e1, e2) = (err(0), err(1));
        Case {
            err: [max_abs(e1.iter().copied()), max_abs(e2.iter().copied())],
            pred: max_abs(p.iter().copied()),
            resid: [
                max_abs(e1.iter().zip(&p).map(|(e, p)| e - p)),
                max_abs(e2.iter().zip(&p).map(|(e, p)| e - p)),
            ],
            split: max_abs(run.rows.iter().map(|r| r.theta[0] - r.theta[1])),
        }
    };
    let (a, b) = (case(H), case(H / 2.0));
    println!(
        "parallel links: max |θ − eq. 43| {:.4e}, {:.4e} rad (h = 1 ms), {:.4e}, {:.4e} (0.5 ms); \
         predicted {:.4e}, {:.4e}; remainder {:.3e}, {:.3e} / {:.3e}, {:.3e}; \
         max |θ1 − θ2| {:.3e}, {:.3e} rad",
        a.err[0],
        a.err[1],
        b.err[0],
        b.err[1],
        a.pred,
        b.pred,
        a.resid[0],
        a.resid[1],
        b.resid[0],
        b.resid[1],
        a.split,
        b.split
    );
    for j in 0..2 {
        // The first-order theory explains the error: what it leaves is within REMAINDER (a
        // second-order term of relative size O(h/λ) = 0.1, with a factor 2.5 for its
        // constant) ...
        assert!(
            a.resid[j] <= REMAINDER * a.pred,
            "joint {}: remainder {:e} vs predicted {:e}",
            j + 1,
            a.resid[j],
            a.pred
        );
        // ... and is second order: it falls by 4 when h halves; ≥ 3 leaves room for the
        // O(h) friction coupling J⁻¹F0 the per-joint theory neglects.
        assert!(
            a.resid[j] >= 3.0 * b.resid[j],
            "joint {}: remainder not O(h²): {:e}, {:e}",
            j + 1,
            a.resid[j],
            b.resid[j]
        );
        // Hence the bound max |θ − eq. 43| ≤ (1 + REMAINDER) max |p_h| (0.73° at 1 ms).
        assert!(
            a.err[j] <= (1.0 + REMAINDER) * a.pred,
            "joint {}: error {:e} vs {:e}",
            j + 1,
            a.err[j],
            a.pred
        );
        // First-order convergence: err(h) = P h + ρ P h with |ρ| ≤ REMAINDER and ρ/4 at h/2,
        // so err(h)/err(h/2) = 2 (1 + ρ)/(1 + ρ/2) ∈ [1.71, 2.22]: the limit h → 0 is eq. 43.
        let ratio = a.err[j] / b.err[j];
        assert!(
            (1.7..=2.25).contains(&ratio),
            "joint {}: error ratio {ratio}",
            j + 1
        );
    }
    // θ1 − θ2. With equal λ, n the two continuous loops are identical, so θ1 = θ2 exactly
    // (the plant stays on θ1 = θ2, where it is linear). The held torque J w_k + F0 z_k
    // leaves θ̈ = w_k − K ε with ε the O(h) velocity mismatch (|ε| ≤ 2 h max |θ̈|,
    // controller-fmu closed_loop.rs), the same on both joints: the difference θ̈1 − θ̈2 is
    // driven by (K11 + K12 − K21 − K22) ε and reaches the angles through (1 − f)/s², of
    // L1 norm C(n, 2) λ².
    let k = coupling();
    let rows = (k[0][0] + k[0][1] - k[1][0] - k[1][1]).abs();
    let split_bound = CN2 * LAMBDA * LAMBDA * rows * 2.0 * H * max_accel_eq43();
    println!("parallel links: |θ1 − θ2| bound {split_bound:.3e} rad");
    assert!(
        a.split <= split_bound,
        "θ1 − θ2 {:e} vs {split_bound:e}",
        a.split
    );
    // It is O(h) (n = 3, c biproper): halves with h up to the second-order remainder.
    assert!(
        a.split >= 1.8 * b.split,
        "θ1 − θ2 not O(h): {:e}, {:e}",
        a.split,
        b.split
    );
}

/// Figs 6-7: IMC keeps θ2 at 0 while PID lets it vibrate by about a degree.
#[test]
fn imc_keeps_theta2_at_zero_unlike_pid() {
    let fmus = fmus();
    let lp = imc(N as f64 * LAMBDA);
    let (j, _) = model();
    let k = coupling();
    let theta2 = |h: f64| {
        let run = run(&fmus, &[], h, 1.0);
        let nl = deviation(&lp, j, h, run.rows.len());
        let th2 = angles(&run, 1);
        let dev = max_abs(th2.iter().zip(&nl).map(|(t, d)| t - d[1]));
        (
            max_abs(th2.iter().copied()),
            dev,
            max_abs(nl.iter().map(|d| d[1])),
        )
    };
    let (imc_max, dev, nl_max) = theta2(H);
    let (imc_max2, dev2, _) = theta2(H / 2.0);
    let pid = run(&fmus, &[("controller.mode", 2.0)], H, 1.0);
    let pid_max = max_abs(angles(&pid, 1));
    // The sampling coupling on joint 2 while joint 1 steps (controller-fmu README):
    // C(n, 2) λ² |K21| 2 h max |θ̈1|.
    let cross = CN2 * LAMBDA * LAMBDA * k[1][0].abs() * 2.0 * H * max_accel_eq43();
    println!(
        "θ2: IMC max {:.4}° (h = 1 ms), {:.4}° (0.5 ms), first-order nonlinear prediction \
         {:.4}°, |θ2 − δθ2| {dev:.3e}, {dev2:.3e} rad (bound {:.3e}); PID max {:.4}°",
        imc_max / DEG,
        imc_max2 / DEG,
        nl_max / DEG,
        cross + NL_REMAINDER * nl_max,
        pid_max / DEG
    );
    // IMC's θ2 is the first-order nonlinear coupling δθ2 = [(I − F) P~ d]_2 (d: the
    // coupling torque J12 (1 − cos θ1) θ̈1 + J12 sin θ1 θ̇1² the model lacks) plus the
    // sampling coupling, up to the nonlinear prediction's own second-order part.
    assert!(
        dev <= cross + NL_REMAINDER * nl_max,
        "|θ2 − δθ2| {dev:e} vs {:e}",
        cross + NL_REMAINDER * nl_max
    );
    // The rest is the O(h) sampling coupling: it halves with h, so as h → 0 θ2 is δθ2.
    assert!(dev >= 1.8 * dev2, "not O(h): {dev:e}, {dev2:e}");
    // The paper: PID's θ2 "is vibrating about 1 deg" (read as 0.5° to 3°) ...
    assert!(
        (0.5 * DEG..=3.0 * DEG).contains(&pid_max),
        "PID θ2 max {}°",
        pid_max / DEG
    );
    // ... "but the result of θ2 by IMC remains 0 deg": PID has no decoupling (the whole
    // coupling torque J12 θ̈1 disturbs joint 2), IMC cancels it up to the cos/sin mismatch;
    // "remains 0" read as at least 10 times smaller.
    assert!(
        pid_max >= 10.0 * imc_max,
        "PID {}° vs IMC {}°",
        pid_max / DEG,
        imc_max / DEG
    );
}

/// Fig. 4 (with reference filter) and Fig. 5 (`T_r = n λ`): eq. (43) has no overshoot; the
/// sampled loop's is the first-order sampling error's and vanishes with `h`. The 2 %
/// settling time is the continuous one shifted by the sampling error.
#[test]
fn reference_filter_n_lambda_settles_without_overshoot() {
    let fmus = fmus();
    let lp = imc(N as f64 * LAMBDA);
    let (j, _) = model();
    let case = |h: f64| {
        let run = run(&fmus, &[], h, 1.0);
        let th1 = angles(&run, 0);
        let pred = predict(&lp, j, h, th1.len());
        (th1, pred)
    };
    let (th1, pred) = case(H);
    let (th1_half, _) = case(H / 2.0);
    let tol = pred.tolerance();
    let resid = max_abs(th1.iter().zip(&pred.y).map(|(t, p)| t - p));
    // eq. 43's derivative (r/λ) τ² e^{−τ}/2 ≥ 0 and its limit is r: the continuous
    // response never overshoots.
    assert!((0..=100_000).all(|i| lp.eq43(TS + i as f64 * DT_FINE)[1] >= 0.0));
    assert!((0..=100_000).all(|i| lp.eq43(TS + i as f64 * DT_FINE)[0] <= R));
    let (os, os_half, os_pred) = (overshoot(&th1), overshoot(&th1_half), overshoot(&pred.y));
    let os_bound = os_pred + tol / R;
    let m = metrics(&th1, H, R);
    let ts = m.settling_time.unwrap();
    let ts_pred = metrics(&pred.y, H, R).settling_time.unwrap();
    // 2 % settling of 1/(λ s + 1)³: e^{−τ}(1 + τ + τ²/2) = 0.02.
    let ts_cont = metrics(&pred.cont, H, R).settling_time.unwrap();
    let ts_tol = tol / lp.eq43(TS + ts_pred)[1];
    println!(
        "T_r = n λ: overshoot {:.4} % (h = 1 ms), {:.4} % (0.5 ms), first-order prediction \
         {:.4} %, bound {:.4} %; remainder {resid:.3e} rad (bound {tol:.3e}); 2 % settling \
         {:.2} ms, predicted {:.2} ± {:.2} ms, continuous {:.2} ms",
        100.0 * os,
        100.0 * os_half,
        100.0 * os_pred,
        100.0 * os_bound,
        1e3 * ts,
        1e3 * ts_pred,
        1e3 * ts_tol,
        1e3 * ts_cont
    );
    // The prediction y_c + p_h + δθ1 holds on the paper's scenario within the parallel-links
    // bound (REMAINDER) plus the nonlinear prediction's second-order part.
    assert!(resid <= tol, "remainder {resid:e} vs {tol:e}");
    // So the overshoot is at most the predicted one (first order in h) plus that bound.
    assert!(
        os <= os_bound,
        "overshoot {} % vs {} %",
        100.0 * os,
        100.0 * os_bound
    );
    // And it vanishes with h (first order: about halves; 0.65 leaves room for the
    // second-order part): without sampling eq. 43 has none.
    assert!(
        os_half <= 0.65 * os,
        "overshoot {} % → {} %",
        100.0 * os,
        100.0 * os_half
    );
    // The 2 % settling time is the predicted one up to the remainder over the slope there.
    assert!(
        (ts - ts_pred).abs() <= ts_tol,
        "settling {ts} s vs {ts_pred} ± {ts_tol} s"
    );
    // ... which is the continuous 75 ms plus the sampling lag (< 10 ms at 1 ms).
    assert!(
        (0.0..=0.01).contains(&(ts_pred - ts_cont)),
        "{ts_pred} vs {ts_cont}"
    );
}

/// Fig. 4 without reference filter (`T_r = 0`, eq. 42): overshoot
/// `e^{−n}(n^n/(n − 1)! − Σ_{k<n} n^k/k!)` = `5 e^{−3}` = 24.9 % for `n = 3`.
#[test]
fn without_reference_filter_it_overshoots_like_eq_42() {
    let fmus = fmus();
    let lp = imc(0.0);
    let (j, _) = model();
    let run = run(
        &fmus,
        &[("controller.Tr1", 0.0), ("controller.Tr2", 0.0)],
        H,
        1.0,
    );
    let th1 = angles(&run, 0);
    let pred = predict(&lp, j, H, th1.len());
    let tol = pred.tolerance();
    let resid = max_abs(th1.iter().zip(&pred.y).map(|(t, p)| t - p));
    let os_c = lp.eq42_overshoot();
    assert!((os_c - 5.0 * (-3.0_f64).exp()).abs() <= 1e-15);
    let (os, os_pred) = (overshoot(&th1), overshoot(&pred.y));
    let os_tol = (os_pred - os_c).abs() + tol / R;
    println!(
        "T_r = 0: overshoot {:.3} %, continuous {:.3} %, first-order prediction {:.3} %, \
         tolerance ± {:.3} points; remainder {resid:.3e} rad (bound {tol:.3e}); nonlinear \
         effect on θ1 ≤ {:.3e} rad, θ2 max {:.4}°",
        100.0 * os,
        100.0 * os_c,
        100.0 * os_pred,
        100.0 * os_tol,
        pred.nl1_max,
        max_abs(angles(&run, 1)) / DEG
    );
    // The prediction (eq. 42 + raw-step sampling error + nonlinear coupling) holds within
    // the remainder bound.
    assert!(resid <= tol, "remainder {resid:e} vs {tol:e}");
    // So the overshoot is the continuous one moved by the first-order error at the peak,
    // within the remainder: the nonlinear coupling (θ2 ≈ 0 here) moves θ1 by at most
    // max |δθ1| = 4e-4 rad, 0.08 % of the step, included in the prediction.
    assert!(
        (os - os_c).abs() <= os_tol,
        "overshoot {} % vs {} % ± {}",
        100.0 * os,
        100.0 * os_c,
        100.0 * os_tol
    );
    // It clearly overshoots (the paper: "without ... overshoots").
    assert!(os >= 0.2, "overshoot {} %", 100.0 * os);
}

/// Fig. 5: the reference filter's time constant `T_r` ∈ {0.01, n λ = 0.03, 0.06} s.
#[test]
fn reference_filter_time_constant_sweep() {
    let fmus = fmus();
    let (j, _) = model();
    struct Case {
        t90: f64,
        t90_pred: f64,
        t90_cont: f64,
        t90_tol: f64,
        os: f64,
        os_pred: f64,
        os_cont: f64,
        os_tol: f64,
    }
    let case = |tr: f64| {
        let lp = imc(tr);
        let run = run(
            &fmus,
            &[("controller.Tr1", tr), ("controller.Tr2", tr)],
            H,
            1.0,
        );
        let th1 = angles(&run, 0);
        let pred = predict(&lp, j, H, th1.len());
        let tol = pred.tolerance();
        let resid = max_abs(th1.iter().zip(&pred.y).map(|(t, p)| t - p));
        // The prediction holds within its bound for every T_r.
        assert!(resid <= tol, "T_r = {tr}: remainder {resid:e} vs {tol:e}");
        let t90_cont = crossing(&pred.cont, H, 0.9 * R);
        // A response within ± tol of the prediction crosses 90 % within tol/slope of it.
        let t90_tol = tol / slope(&pred.cont, H, t90_cont);
        // The continuous overshoot on a fine grid.
        let fine = lp.continuous_response(DT_FINE, 50_001);
        Case {
            t90: crossing(&th1, H, 0.9 * R),
            t90_pred: crossing(&pred.y, H, 0.9 * R),
            t90_cont,
            t90_tol,
            os: overshoot(&th1),
            os_pred: overshoot(&pred.y),
            os_cont: overshoot(&fine),
            os_tol: tol / R,
        }
    };
    let [fast, nominal, slow] = [0.01, 0.03, 0.06].map(case);
    for (tr, c) in [(0.01, &fast), (0.03, &nominal), (0.06, &slow)] {
        println!(
            "T_r = {tr}: 90 % at {:.2} ms after the step (predicted {:.2} ± {:.2}, continuous \
             {:.2}); overshoot {:.3} % (predicted {:.3} ± {:.3}, continuous {:.3})",
            1e3 * (c.t90 - TS),
            1e3 * (c.t90_pred - TS),
            1e3 * c.t90_tol,
            1e3 * (c.t90_cont - TS),
            100.0 * c.os,
            100.0 * c.os_pred,
            100.0 * c.os_tol,
            100.0 * c.os_cont
        );
        // Each 90 % time is the predicted one within the remainder over the slope.
        assert!(
            (c.t90 - c.t90_pred).abs() <= c.t90_tol,
            "T_r = {tr}: 90 % at {} vs {} ± {}",
            c.t90,
            c.t90_pred,
            c.t90_tol
        );
        // Each overshoot is the predicted one within the remainder.
        assert!(
            (c.os - c.os_pred).abs() <= c.os_tol,
            "T_r = {tr}: overshoot {} vs {} ± {}",
            c.os,
            c.os_pred,
            c.os_tol
        );
    }
    // T_r = 0.06 s is slower: its 90 % point comes later than with n λ by about the
    // continuous difference (f f_r step responses, 76 ms), within the predicted shift of
    // the difference and both tolerances.
    let (d, d_cont, d_pred) = (
        slow.t90 - nominal.t90,
        slow.t90_cont - nominal.t90_cont,
        slow.t90_pred - nominal.t90_pred,
    );
    let d_tol = (d_pred - d_cont).abs() + slow.t90_tol + nominal.t90_tol;
    println!(
        "T_r 0.06 vs 0.03: 90 % later by {:.2} ms (continuous {:.2} ± {:.2})",
        1e3 * d,
        1e3 * d_cont,
        1e3 * d_tol
    );
    assert!(d_cont > 0.07, "continuous difference {d_cont}");
    assert!(
        (d - d_cont).abs() <= d_tol,
        "later by {d} s vs {d_cont} ± {d_tol}"
    );
    // ... and still has no overshoot: its continuous response (3σ + 1)/((σ + 1)³(6σ + 1))
    // has none (fine grid), and the sampled one is within the remainder of it (above).
    assert!(slow.os_cont <= 1e-9, "{}", slow.os_cont);
    // T_r = 0.01 s is faster (90 % earlier, beyond both tolerances) but overshoots: its
    // continuous response (3σ + 1)/(σ + 1)^4 overshoots by 16 %, and the sampled one within
    // the remainder of its prediction (above).
    assert!(
        fast.t90 < nominal.t90 - fast.t90_tol - nominal.t90_tol,
        "90 % at {} vs {}",
        fast.t90,
        nominal.t90
    );
    assert!(fast.os_cont > 0.1 && fast.os > 0.1, "overshoot {}", fast.os);
}

/// "Performance of quick settling time in IMC is gained" (section 4.2). At the 2 % level
/// this does not hold for θ1 (PID's 20 % overshoot decays into the band about as early as
/// IMC's lagging rise enters it; both near 80 ms): not asserted. What holds is that PID
/// keeps a slow tail: with J, F0 negligible at low frequency its slowest closed-loop poles
/// are the roots of Kd s² + Kp s + Ki, real part −Kp/(2 Kd) = −0.5 1/s (time constant 2 s,
/// joint 1 of Table 3), while the IMC loop (eq. 43) has all its poles at −1/λ = −100 1/s.
#[test]
fn pid_keeps_a_slow_tail_that_imc_does_not() {
    let fmus = fmus();
    let (j, _) = model();
    let lp = imc(N as f64 * LAMBDA);
    let imc_run = run(&fmus, &[], H, 1.0);
    let pid_run = run(&fmus, &[("controller.mode", 2.0)], H, 1.0);
    let (imc_th, pid_th) = (angles(&imc_run, 0), angles(&pid_run, 0));
    let (mi, mp) = (metrics(&imc_th, H, R), metrics(&pid_th, H, R));
    let nl = deviation(&lp, j, H, imc_th.len());
    let (ei, ep) = (mi.final_error.abs(), mp.final_error.abs());
    println!(
        "2 % settling: IMC {:.1} ms, PID {:.1} ms; PID overshoot {:.2} %; error at 1 s: IMC \
         {ei:.3e} rad (nonlinear prediction {:.3e}), PID {ep:.3e} rad ({:.3}°)",
        1e3 * mi.settling_time.unwrap(),
        1e3 * mp.settling_time.unwrap(),
        mp.overshoot_percent.unwrap(),
        nl[1000][0],
        ep / DEG
    );
    // IMC at 1 s: the loop's own modes are gone (e^{−90}); what is left is the slow
    // open-plant friction mode (time constant 5 s) that the nonlinear and O(h) sampling
    // couplings excite: δθ1(1 s) = 3e-7 rad predicted, the sampling part of the same order.
    assert!(ei <= 1e-5, "IMC error at 1 s {ei:e} rad");
    // PID's tail, e^{−0.5 t}, is still there after 0.9 s: 100 times IMC's at least.
    assert!(ep >= 100.0 * ei, "PID {ep:e} vs IMC {ei:e}");
}

/// The literal IMC structure (Fig. 3, internal model in parallel) and the classical
/// equivalent `C = Q (I − P~ Q)⁻¹` (paper notes item 13): same input/output behaviour, but under a
/// constant torque disturbance the literal one's internal model drifts without bound.
#[test]
fn literal_structure_matches_classical_but_its_model_drifts() {
    let fmus = fmus();
    let (j, f0) = model();
    let literal = [("controller.structure", 2.0)];
    // The paper's scenario: the same trajectories to rounding.
    let (a, b) = (run(&fmus, &[], H, 1.0), run(&fmus, &literal, H, 1.0));
    let diff = |a: &CoupledRun, b: &CoupledRun, k_end: usize| {
        let d = |f: &dyn Fn(&scara_master::CoupledRow) -> [f64; 2]| {
            max_abs((0..=k_end).flat_map(|k| {
                let (x, y) = (f(&a.rows[k]), f(&b.rows[k]));
                [x[0] - y[0], x[1] - y[1]]
            }))
        };
        (d(&|r| r.theta), d(&|r| r.tau))
    };
    let (dth, dtau) = diff(&a, &b, 1000);
    // Both realise the same C(s), discretised exactly as one block each: the difference is
    // rounding, amplified by the literal block's cancelled poles at s = 0. The torques see
    // it through the feedthrough J n/λ² ≈ 140 N.m/rad (1e-9 rad → 1.4e-7 N.m).
    assert!(dth <= 1e-9, "angles differ by {dth:e} rad");
    assert!(dtau <= 1e-6, "torques differ by {dtau:e} N.m");

    // A constant disturbance d = 0.01 N.m on tau1 from t = 0 (the master adds it), 3 s.
    let d = [0.01, 0.0];
    let disturbed_at = |structure: f64, h: f64| {
        let scenario = Scenario {
            params: vec![("controller.structure", structure)],
            torque_offset: d,
            record: vec![(CONTROLLER, "model_theta1"), (CONTROLLER, "model_theta2")],
            ..Scenario::default()
        };
        run_scenario(&fmus.0, &fmus.1, &scenario, h, 3.0).unwrap()
    };
    let (cls, lit) = (disturbed_at(1.0, H), disturbed_at(2.0, H));
    let (k15, k3) = (1500, 3000);
    // The continuous loop's response to d: δθ = (I − F) P~ d (imc_theory), on a grid of
    // 0.1 ms (d is a step at 0, then everything is slow).
    let lp = imc(N as f64 * LAMBDA);
    let dt = 1e-4;
    let dist = lp.disturbance_response(j, f0, dt, &vec![d; 30_001]);
    let at = |t: f64| dist[(t / dt).round() as usize];
    let err = |k: usize| [cls.rows[k].theta[0] - R, cls.rows[k].theta[1]];
    let (e15, e3) = (err(k15), err(k3));
    let (p15, p3) = (at(1.5), at(3.0));
    let tau3 = cls.rows[k3].tau;
    println!(
        "disturbance, classical: error at 1.5 s {:.3e}, {:.3e} rad, at 3 s {:.3e}, {:.3e} rad \
         (predicted {:.3e}, {:.3e} / {:.3e}, {:.3e}); tau at 3 s {:?}",
        e15[0], e15[1], e3[0], e3[1], p15[0], p15[1], p3[0], p3[1], tau3
    );
    // The classical structure reports no internal model.
    assert!(cls.recorded.iter().all(|v| v[0] == 0.0 && v[1] == 0.0));
    // Its error is the continuous disturbance response: a ≈ J⁻¹ e^{−K t} d (the open plant's
    // acceleration) through (1 − f)/s² ≈ C(n, 2) λ², decaying with the plant's friction
    // modes (5 s and 0.7 s): 5 % for the sampling and the nonlinear couplings (≤ 1e-6 rad
    // by now, see the other tests) and the slow-signal error of the sampled loop.
    for (e, p, t) in [(e15, p15, 1.5), (e3, p3, 3.0)] {
        for i in 0..2 {
            assert!(
                (e[i] - p[i]).abs() <= 0.05 * p[i].abs() + 1e-6,
                "joint {} at {t} s: error {:e} vs predicted {:e}",
                i + 1,
                e[i],
                p[i]
            );
        }
    }
    // So it is rejected (integral action in C): small, and smaller at 3 s than at 1.5 s.
    assert!(
        e3[0].abs() < e15[0].abs() && e3[0].abs() < 0.01 * DEG,
        "{e15:?} → {e3:?}"
    );
    // The torque tends to −d: the plant sees τ + d = J θ̈ + F0 θ̇ ≈ F0 δθ̇ ≈ 0 (δθ̇ ~ δθ/5 s).
    assert!(
        (tau3[0] + d[0]).abs() <= 1e-5 && tau3[1].abs() <= 1e-5,
        "tau at 3 s {tau3:?}"
    );

    // The literal structure's internal model ŷ = P~ τ, driven by τ → −d: the plant's angle
    // minus the open plant's response to d, ŷ = P~ (τ + d) − P~ d ≈ θ − P~ d. P~ d ramps:
    // θ̇ → F0⁻¹ d = (d/f1)(1, 1) = 5 rad/s (F0 is nonsingular for f1 > 0), reached with the
    // slow friction mode (time constant 1/0.194 s): unbounded.
    let pd = linear_plant_response(j, f0, &vec![d; k3], H, 4);
    let model_at = |k: usize| [lit.recorded[k][0], lit.recorded[k][1]];
    let expected = |k: usize| {
        let th = lit.rows[k].theta;
        [th[0] - pd[k][0], th[1] - pd[k][1]]
    };
    let (m15, m3) = (model_at(k15), model_at(k3));
    let slope = |v: &dyn Fn(usize) -> [f64; 2]| (v(k3)[0] - v(k3 - 100)[0]) / 0.1;
    let (s_meas, s_exp) = (slope(&model_at), slope(&expected));
    let asymptote = mul2v(inverse2(f0), d);
    // ŷ against P~ driven by the torques the plant got (held), at h and h/2.
    let hold_offset = |run: &CoupledRun, h: f64| {
        let tau: Vec<[f64; 2]> = run.rows[..run.rows.len() - 1]
            .iter()
            .map(|r| r.tau)
            .collect();
        let th = linear_plant_response(j, f0, &tau, h, 2);
        [1.5, 3.0].map(|t| {
            let k = (t / h).round() as usize;
            [run.recorded[k][0] - th[k][0], run.recorded[k][1] - th[k][1]]
        })
    };
    let lit_half = disturbed_at(2.0, H / 2.0);
    let (off, off_half) = (hold_offset(&lit, H), hold_offset(&lit_half, H / 2.0));
    let (dth, dtau) = diff(&cls, &lit, k3);
    let dth1 = diff(&cls, &lit, 1000).0;
    println!(
        "disturbance, literal: model_theta1 {:.4} rad at 1.5 s, {:.4} at 3 s (θ − P~ d: {:.4}, \
         {:.4}); model_theta2 {:.4} at 3 s ({:.4}); slope at 3 s {s_meas:.4} rad/s (expected \
         {s_exp:.4}, asymptote {:.1}); ŷ − P~ τ_held at 1.5 s, 3 s: {off:?} (h = 1 ms), \
         {off_half:?} (0.5 ms); vs classical: angles {dth1:.3e} rad up to 1 s, {dth:.3e} up \
         to 3 s, torques {dtau:.3e}",
        m15[0],
        m3[0],
        expected(k15)[0],
        expected(k3)[0],
        m3[1],
        expected(k3)[1],
        -asymptote[0]
    );
    // It drifts: more than doubles from 1.5 s to 3 s (the velocity still grows) and exceeds
    // 1 rad by 3 s.
    assert!(
        m3[0].abs() > 2.0 * m15[0].abs() && m3[0].abs() > 1.0,
        "{m15:?} → {m3:?}"
    );
    // It is P~ τ: against P~ driven by the held torques the difference is the hold's (ŷ
    // integrates the block's torque within each step, the plant gets its value at t_k),
    // O(h): it halves with h ...
    for (o, oh) in off.iter().zip(&off_half) {
        for i in 0..2 {
            let ratio = o[i] / oh[i];
            assert!(
                (1.8..=2.2).contains(&ratio),
                "hold offset not O(h): {off:?}, {off_half:?}"
            );
        }
    }
    // ... and at 3 s it is below 1 % of the drift. With the plant's nonlinearity acting on θ
    // through P~ without feedback (θ − P~ (τ + d), a few 1e-3 rad), ŷ is θ − P~ d within 1 %.
    for i in 0..2 {
        assert!(off[1][i].abs() <= 0.01 * m3[i].abs(), "{off:?} vs {m3:?}");
        let e = expected(k3)[i];
        assert!(
            (m3[i] - e).abs() <= 0.01 * e.abs(),
            "model_theta{} at 3 s: {} vs {e}",
            i + 1,
            m3[i]
        );
    }
    // Its slope is that of −P~ d (the offsets above change slowly) ...
    assert!(
        (s_meas - s_exp).abs() <= 0.01 * s_exp.abs(),
        "slope {s_meas} vs {s_exp}"
    );
    // ... heading for −F0⁻¹ d ≠ 0: the drift has no bound.
    assert!((asymptote[0] - d[0] / TABLE_2.2[0]).abs() <= 1e-9 * asymptote[0]);
    assert!((asymptote[1] - d[0] / TABLE_2.2[0]).abs() <= 1e-9 * asymptote[0]);
    assert!(s_exp < 0.0 && s_exp.abs() < asymptote[0]);
    // Meanwhile its input/output response is the classical one to rounding, which grows
    // with the drift (the block cancels ŷ against y − r: a difference of large terms, so the
    // rounding grows with |ŷ|: 7e-13 rad up to 1 s, 1e-11 up to 3 s; a long enough run
    // under a constant disturbance exceeds any fixed bound).
    assert!(dth <= 1e-9, "angles differ by {dth:e} rad");
    assert!(dtau <= 1e-6, "torques differ by {dtau:e} N.m");
}

/// Model error: the plant's `m2` 50 % heavier (0.096 kg) than the controller's model.
#[test]
fn heavier_link2_stays_stable_and_converges() {
    let fmus = fmus();
    let (j, f0) = model();
    let (m, l, f, h) = TABLE_2;
    let (jp, _) = linear_model([m[0], 1.5 * m[1]], l, f, h);
    let lp = imc(N as f64 * LAMBDA);

    // Robust stability (small gain). With C = Q (I − P~ Q)⁻¹ the loop is stable iff
    // (I + (P − P~) Q)⁻¹ is, and (P − P~) Q = (P P~⁻¹ − I) F = −(J' s + F0)⁻¹ ΔJ s F(s)
    // (ΔJ = J' − J, F = f I): stable, so the loop is stable if its gain stays below 1.
    let dj = [
        [jp[0][0] - j[0][0], jp[0][1] - j[0][1]],
        [jp[1][0] - j[1][0], jp[1][1] - j[1][1]],
    ];
    let gain = small_gain(jp, f0, dj);
    println!("m2 +50 %: small-gain loop gain {gain:.3}");
    assert!(gain < 1.0, "loop gain {gain}");

    let run = run(&fmus, &[("plant.m2", 0.096)], H, 2.0);
    let len = run.rows.len();
    let pred = predict(&lp, jp, H, len);
    let th = [angles(&run, 0), angles(&run, 1)];
    // The first-order model-error theory: δθ = (I − F) P~ d with d = (J − J0'(θ)) θ̈ −
    // D0'(θ) θ̇² (the plant's inertia J' and its nonlinearity) along eq. 43. Its neglected
    // part is second order in ‖J'⁻¹ ΔJ‖ ≈ 0.13: 25 % of it. Joint 1 also has the sampling
    // error (REMAINDER), joint 2 the sampling coupling.
    let k = coupling();
    let cross = CN2 * LAMBDA * LAMBDA * k[1][0].abs() * 2.0 * H * max_accel_eq43();
    let tol1 = REMAINDER * pred.pred_max + 0.25 * pred.nl1_max;
    let tol2 = cross + 0.25 * pred.nl2_max;
    let dev1 = max_abs(th[0].iter().zip(&pred.y).map(|(t, p)| t - p));
    let dev2 = max_abs(th[1].iter().zip(&pred.nl).map(|(t, p)| t - p[1]));
    let pid = run_pid(&fmus);
    let e = |kk: usize| [th[0][kk] - R, th[1][kk]];
    let (e1, e2) = (e(1000), e(2000));
    let (p1, p2) = (pred.nl[1000], pred.nl[2000]);
    let mi = metrics(&th[0], H, R);
    println!(
        "m2 +50 %: θ1 overshoot {:.3} %, 2 % settling {:.1} ms; max |θ2| {:.4}° (predicted \
         {:.4}°, PID nominal {:.4}°); deviation from the prediction {dev1:.3e}, {dev2:.3e} rad \
         (bounds {tol1:.3e}, {tol2:.3e}); error at 1 s {:.3e}, {:.3e} (predicted {:.3e}, \
         {:.3e}), at 2 s {:.3e}, {:.3e} (predicted {:.3e}, {:.3e}) rad",
        mi.overshoot_percent.unwrap(),
        1e3 * mi.settling_time.unwrap(),
        max_abs(th[1].iter().copied()) / DEG,
        pred.nl2_max / DEG,
        pid / DEG,
        e1[0],
        e1[1],
        p1[0],
        p1[1],
        e2[0],
        e2[1],
        p2[0],
        p2[1]
    );
    assert!(dev1 <= tol1, "joint 1: {dev1:e} vs {tol1:e}");
    assert!(dev2 <= tol2, "joint 2: {dev2:e} vs {tol2:e}");
    // The errors at 1 s and 2 s are the predicted ones (25 % for the second-order part,
    // 1e-6 rad for the slow O(h) sampling tail, see pid_keeps_a_slow_tail_that_imc_does_not)
    // ...
    for (e, p) in [(e1, p1), (e2, p2)] {
        for i in 0..2 {
            assert!(
                (e[i] - p[i]).abs() <= 0.25 * p[i].abs() + 1e-6,
                "joint {}: {e:?} vs predicted {p:?}",
                i + 1
            );
        }
    }
    // ... so it converges: the predicted error falls by 4 from 1 s to 2 s (the integral
    // action in C drives the open plant's friction modes to 0); 0.5 with the tolerances.
    assert!(
        max_abs(e2) <= 0.5 * max_abs(e1) && max_abs(e1) <= 1e-4,
        "{e1:?} → {e2:?}"
    );
    // θ2 stays well below PID's on the nominal plant: (a third of it) the decoupling is
    // off by ΔJ12/J12 = 50 % but still removes most of the coupling torque.
    assert!(
        max_abs(th[1].iter().copied()) <= pid / 3.0,
        "θ2 {}° vs PID {}°",
        max_abs(th[1].iter().copied()) / DEG,
        pid / DEG
    );
}

/// PID's max |θ2| on the paper's scenario (nominal plant).
fn run_pid(fmus: &(Fmu, Fmu)) -> f64 {
    max_abs(angles(&run(fmus, &[("controller.mode", 2.0)], H, 1.0), 1))
}

/// `sup_ω |f(jω)| ‖(J' jω + F0)⁻¹ ΔJ jω‖₂` over 1e-3 to 1e5 rad/s (log grid), `f` the IMC
/// filter of Table 3 (the same on both joints).
fn small_gain(jp: [[f64; 2]; 2], f0: [[f64; 2]; 2], dj: [[f64; 2]; 2]) -> f64 {
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: C, b: C| {
        let n = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / n, (a.1 * b.0 - a.0 * b.1) / n)
    };
    let sub = |a: C, b: C| (a.0 - b.0, a.1 - b.1);
    let abs2 = |a: C| a.0 * a.0 + a.1 * a.1;
    let mut sup: f64 = 0.0;
    for i in 0..=8000 {
        let w = 10f64.powf(-3.0 + i as f64 * 1e-3);
        let s: C = (0.0, w);
        // M = J' s + F0, its inverse by the adjugate.
        let m: [[C; 2]; 2] =
            std::array::from_fn(|r| std::array::from_fn(|c| (f0[r][c], jp[r][c] * w)));
        let det = sub(mul(m[0][0], m[1][1]), mul(m[0][1], m[1][0]));
        let inv = [
            [div(m[1][1], det), div((-m[0][1].0, -m[0][1].1), det)],
            [div((-m[1][0].0, -m[1][0].1), det), div(m[0][0], det)],
        ];
        // L = M⁻¹ ΔJ s.
        let l: [[C; 2]; 2] = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let a = mul(inv[r][0], (dj[0][c], 0.0));
                let b = mul(inv[r][1], (dj[1][c], 0.0));
                mul((a.0 + b.0, a.1 + b.1), s)
            })
        });
        // ‖L‖₂² is the largest eigenvalue of Lᴴ L (2×2 Hermitian).
        let (p, q, r) = (
            abs2(l[0][0]) + abs2(l[1][0]),
            abs2(l[0][1]) + abs2(l[1][1]),
            {
                let x = mul((l[0][0].0, -l[0][0].1), l[0][1]);
                let y = mul((l[1][0].0, -l[1][0].1), l[1][1]);
                abs2((x.0 + y.0, x.1 + y.1))
            },
        );
        let norm = (0.5 * (p + q) + (0.25 * (p - q).powi(2) + r).sqrt()).sqrt();
        // f(jω) = (3 λ s + 1)/(λ s + 1)³.
        let ls: C = (0.0, LAMBDA * w);
        let num = (1.0, N as f64 * ls.1);
        let den = (0..N).fold((1.0, 0.0), |acc, _| mul(acc, (1.0, ls.1)));
        let f = abs2(div(num, den)).sqrt();
        sup = sup.max(f * norm);
    }
    sup
}
