//! The coupled line run with the linear nominal plant, against the analytic filter response.
//!
//! ScaraTrajectory (`path = 2`, the default line: 5 cm in +x over 0.5 s from t = 0.1 s,
//! start pose θ = (0, π/2)) drives ScaraController (`reference = 2`, external) in closed loop
//! with the controller's own internal model as the plant: the linearised robot of eq. (28),
//! `J θ̈ + F0 θ̇ = τ` (constant inertia, links parallel; `J` in kg·m², `F0` in kg·m²/s, `τ` in
//! N·m, θ in rad), from `scara_reference::imc_theory::linear_model` with Table 2, simulated
//! here (torque held over each communication step, RK4 with 20 sub-steps) and started at rest
//! at the trajectory's start pose. Gauss-Seidel as scara-master's three-slave branch
//! (`simulate_scenario_keeping_rows`): the controller's references (from the trajectory)
//! and angles (from the plant) are set in initialization mode, so that its reference filter
//! starts at rest at them; then at each `t_k = k h` the references and angles are set, the
//! torques read, and all three stepped over `[t_k, t_k + h]`.
//!
//! Truth from outside the code (controller-fmu/README.md; docs/design/paper-notes.md items
//! 12, 14): with a perfect model the IMC loop's reference-to-angle map per joint is
//! `G = F·Fr`, with the IMC filter `f = (nλs + 1)/(λs + 1)^n` (n = 3, λ = 0.01 s) and the
//! reference filter `Fr = 1/(Tr s + 1)`:
//!
//! - `Tr = nλ` (the default): `G = 1/(λs + 1)^3`;
//! - `Tr = 0` (`Tr1 = Tr2 = 0`, no reference filter): `G = (3λs + 1)/(λs + 1)^3`.
//!
//! So the continuous loop gives `θ_i(t) = θ_i,start + G (θ_i,ref − θ_i,start)(t)`, computed
//! here with `lsim` on the trajectory's own reference samples. The sampled loop differs from
//! it at first order in `h` (imc_theory's module documentation: a sample-and-hold acts like a
//! delay of `h/2`), which is what is checked, with the tracking error against the ramp-lag
//! series of `1 − G` and the tip's end point. Every expected value is computed from these
//! formulas; the tolerances are explained where they are set.

use std::f64::consts::FRAC_PI_2;

use scara_master::Fmu;
use scara_reference::imc_theory::{TABLE_2, binomial, inverse2, linear_model, lsim, mul2v};

/// The trajectory's default start pose (trajectory-fmu/README.md): θ = (0, π/2) rad.
const START: [f64; 2] = [0.0, FRAC_PI_2];
/// The default line: 5 cm in +x from the start point, over 0.5 s from t = 0.1 s.
const LINE_DX: f64 = 0.05;
const LINE_T_START: f64 = 0.1;
const LINE_DURATION: f64 = 0.5;
/// IMC filter time constant λ (s) and order n, set on the controller (its defaults).
const LAMBDA: f64 = 0.01;
const N: usize = 3;
/// End of the run (s): 0.4 s = 40 λ after the motion ends at 0.6 s.
const STOP: f64 = 1.0;
/// The two communication steps (s): 4× apart.
const H_LARGE: f64 = 1e-3;
const H_SMALL: f64 = 2.5e-4;
/// RK4 sub-steps of the linear plant per communication step. Its eigenvalues
/// (those of `J⁻¹F0`, 0.19 and 1.51 s⁻¹) are slow, so RK4 over ≤ 50 µs is exact to rounding.
const PLANT_SUBSTEPS: usize = 20;

/// The trajectory's outputs read at each communication point.
const TRAJECTORY_OUTPUTS: [&str; 6] = [
    "theta1_ref",
    "theta2_ref",
    "omega1_ref",
    "omega2_ref",
    "x_ref",
    "y_ref",
];

/// Forward kinematics (paper eqs 5-6, Table 2's half lengths l1, l2 in m): the tip (m) of
/// absolute angles from the y axis, `x = 2 l1 sin θ1 + 2 l2 sin θ2`,
/// `y = 2 l1 cos θ1 + 2 l2 cos θ2`.
fn tip(theta: [f64; 2]) -> [f64; 2] {
    let (l1, l2) = (2.0 * TABLE_2.1[0], 2.0 * TABLE_2.1[1]);
    [
        l1 * theta[0].sin() + l2 * theta[1].sin(),
        l1 * theta[0].cos() + l2 * theta[1].cos(),
    ]
}

/// The two reference-filter settings and their `G` as `num(σ)/den(σ)`, `σ = λ s`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Filter {
    /// `Tr = nλ` (the controller's default, `Tr = −1`): `G = 1/(σ + 1)^3`.
    Default,
    /// `Tr1 = Tr2 = 0`: `G = (3σ + 1)/(σ + 1)^3`.
    Raw,
}

impl Filter {
    fn numerator(self) -> Vec<f64> {
        match self {
            Filter::Default => vec![1.0],
            Filter::Raw => vec![1.0, N as f64],
        }
    }

    /// The controller parameters that select it (besides the perfect model).
    fn params(self) -> Vec<(&'static str, f64)> {
        match self {
            Filter::Default => vec![],
            Filter::Raw => vec![("Tr1", 0.0), ("Tr2", 0.0)],
        }
    }
}

/// The linear nominal plant `J θ̈ + F0 θ̇ = τ` (eq. 28), state (θ, ω) in rad, rad/s.
struct LinearPlant {
    jinv: [[f64; 2]; 2],
    f0: [[f64; 2]; 2],
    theta: [f64; 2],
    omega: [f64; 2],
}

impl LinearPlant {
    /// Advances over `h` with `tau` held: RK4 on `θ̇ = ω`, `ω̇ = J⁻¹(τ − F0 ω)`.
    fn step(&mut self, tau: [f64; 2], h: f64) {
        let dt = h / PLANT_SUBSTEPS as f64;
        let acc = |om: [f64; 2]| {
            let fo = mul2v(self.f0, om);
            mul2v(self.jinv, [tau[0] - fo[0], tau[1] - fo[1]])
        };
        let add = |x: [f64; 2], y: [f64; 2], s: f64| [x[0] + s * y[0], x[1] + s * y[1]];
        let (mut th, mut om) = (self.theta, self.omega);
        for _ in 0..PLANT_SUBSTEPS {
            let k1 = (om, acc(om));
            let o2 = add(om, k1.1, dt / 2.0);
            let k2 = (o2, acc(o2));
            let o3 = add(om, k2.1, dt / 2.0);
            let k3 = (o3, acc(o3));
            let o4 = add(om, k3.1, dt);
            let k4 = (o4, acc(o4));
            for i in 0..2 {
                th[i] += (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]) * dt / 6.0;
                om[i] += (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]) * dt / 6.0;
            }
        }
        self.theta = th;
        self.omega = om;
    }
}

/// One coupled run, sampled at `t_k = k h`, `k = 0..=STOP/h`.
struct Run {
    h: f64,
    filter: Filter,
    /// The trajectory's `theta*_ref` (rad), `omega*_ref` (rad/s), `x_ref`, `y_ref` (m).
    r: Vec<[f64; 2]>,
    w: Vec<[f64; 2]>,
    xy: Vec<[f64; 2]>,
    /// The linear plant's angles (rad).
    theta: Vec<[f64; 2]>,
}

/// The closed loop trajectory → controller → linear plant with step `h`.
fn coupled_run(h: f64, filter: Filter) -> Run {
    scara_master::ensure_fmus().unwrap();
    let traj_fmu = Fmu::packaged("ScaraTrajectory").unwrap();
    let ctrl_fmu = Fmu::packaged("ScaraController").unwrap();
    let mut traj = traj_fmu.instantiate("trajectory").unwrap();
    let mut ctrl = ctrl_fmu.instantiate("controller").unwrap();
    traj.set_all(&[("path", 2.0)]).unwrap();
    // A perfect model: the controller's nominal model is the plant simulated here (Table 2),
    // set explicitly rather than relying on its defaults.
    let (m, l, f, hm) = TABLE_2;
    let mut params = vec![
        ("reference", 2.0),
        ("lambda1", LAMBDA),
        ("lambda2", LAMBDA),
        ("n1", N as f64),
        ("n2", N as f64),
        ("m1", m[0]),
        ("m2", m[1]),
        ("l1", l[0]),
        ("l2", l[1]),
        ("f1", f[0]),
        ("f2", f[1]),
        ("h1", hm[0]),
        ("h2", hm[1]),
    ];
    params.extend(filter.params());
    ctrl.set_all(&params).unwrap();
    let traj_vr = traj_fmu.real_refs(&TRAJECTORY_OUTPUTS).unwrap();
    let ref_vr = ctrl_fmu.real_refs(&["theta1_ref", "theta2_ref"]).unwrap();
    let y_vr = ctrl_fmu.real_refs(&["theta1", "theta2"]).unwrap();
    let tau_vr = ctrl_fmu.real_refs(&["tau1", "tau2"]).unwrap();
    let (j, f0) = linear_model(m, l, f, hm);
    let mut plant = LinearPlant {
        jinv: inverse2(j),
        f0,
        theta: START,
        omega: [0.0; 2],
    };
    // Both in initialization mode; the controller's inputs set there (the trajectory's start
    // references, the plant's start angles), then out in Gauss-Seidel order.
    for s in [&mut traj, &mut ctrl] {
        s.setup_experiment(None, 0.0, Some(STOP)).unwrap();
        s.enter_initialization_mode().unwrap();
    }
    let mut out = [0.0; 6];
    traj.get_real(&traj_vr, &mut out).unwrap();
    ctrl.set_real(&ref_vr, &out[..2]).unwrap();
    ctrl.set_real(&y_vr, &plant.theta).unwrap();
    traj.exit_initialization_mode().unwrap();
    ctrl.exit_initialization_mode().unwrap();
    // The effective reference filter is the one the truth assumes: `n λ`, or none.
    let tr_effective = ctrl.get_real_by_name("Tr1_effective").unwrap();
    let tr_expected = match filter {
        Filter::Default => N as f64 * LAMBDA,
        Filter::Raw => 0.0,
    };
    assert!((tr_effective - tr_expected).abs() < 1e-15, "{tr_effective}");
    let n = (STOP / h).round() as usize;
    let mut run = Run {
        h,
        filter,
        r: Vec::with_capacity(n + 1),
        w: Vec::with_capacity(n + 1),
        xy: Vec::with_capacity(n + 1),
        theta: Vec::with_capacity(n + 1),
    };
    for k in 0..=n {
        let t = k as f64 * h;
        traj.get_real(&traj_vr, &mut out).unwrap();
        ctrl.set_real(&ref_vr, &out[..2]).unwrap();
        ctrl.set_real(&y_vr, &plant.theta).unwrap();
        let mut tau = [0.0; 2];
        ctrl.get_real(&tau_vr, &mut tau).unwrap();
        run.r.push([out[0], out[1]]);
        run.w.push([out[2], out[3]]);
        run.xy.push([out[4], out[5]]);
        run.theta.push(plant.theta);
        if k < n {
            traj.do_step(t, h).unwrap();
            ctrl.do_step(t, h).unwrap();
            plant.step(tau, h);
        }
    }
    ctrl.terminate().unwrap();
    traj.terminate().unwrap();
    run
}

impl Run {
    /// The continuous loop's angles at the samples: `θ_start + G (r − θ_start)`, `lsim` of
    /// `G` on the reference samples (interpolated linearly: an error of `h² r̈/8` ≲ 1e-6 rad
    /// at 1 ms, and RK4 over `h/λ` ≤ 0.1 adds less; both far below the first-order deviation).
    fn continuous(&self) -> [Vec<f64>; 2] {
        std::array::from_fn(|i| {
            let u: Vec<f64> = self.r.iter().map(|r| r[i] - START[i]).collect();
            lsim(&self.filter.numerator(), &binomial(N), LAMBDA, self.h, &u)
                .iter()
                .map(|y| START[i] + y)
                .collect()
        })
    }

    /// `max_k |θ_i(t_k) − θ_cont,i(t_k)|` (rad) per joint, and the same at `t = STOP`.
    fn deviation(&self) -> ([f64; 2], [f64; 2]) {
        let cont = self.continuous();
        let max = std::array::from_fn(|i| {
            self.theta
                .iter()
                .zip(&cont[i])
                .map(|(th, c)| (th[i] - c).abs())
                .fold(0.0, f64::max)
        });
        let last = self.theta.len() - 1;
        let end = std::array::from_fn(|i| (self.theta[last][i] - cont[i][last]).abs());
        (max, end)
    }

    /// The tracking error `e_i = θ_i,ref − θ_i` (rad) at every sample.
    fn error(&self, i: usize) -> Vec<f64> {
        self.r
            .iter()
            .zip(&self.theta)
            .map(|(r, th)| r[i] - th[i])
            .collect()
    }
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().map(f64::abs).fold(0.0, f64::max)
}

/// The sampled loop converges to the analytic response `θ_start + G (r − θ_start)` at
/// first order in `h`, and at the small step its deviation is small against the tracking
/// error itself.
#[test]
fn the_sampled_loop_converges_to_g_r_at_first_order() {
    for filter in [Filter::Default, Filter::Raw] {
        let large = coupled_run(H_LARGE, filter);
        let small = coupled_run(H_SMALL, filter);
        // The reference really moves (the comparison is not one of constants).
        let moved = max_abs(small.r.iter().map(|r| r[0] - START[0]));
        assert!(moved > 0.1, "{filter:?}: θ1_ref moves by {moved} rad");
        let (dev_large, end_large) = large.deviation();
        let (dev_small, end_small) = small.deviation();
        for i in 0..2 {
            let err = max_abs(small.error(i));
            let ratio = dev_large[i] / dev_small[i];
            let end_ratio = end_large[i] / end_small[i];
            println!(
                "{filter:?} joint {}: max |θ − G r| = {:.4e} rad (h = {H_LARGE}), {:.4e} rad \
                 (h = {H_SMALL}), ratio {ratio:.4}; max |r − θ| = {err:.4e} rad, deviation \
                 {:.3} % of it; at t = {STOP} s: {:.3e}, {:.3e} rad, ratio {end_ratio:.3}",
                i + 1,
                dev_large[i],
                dev_small[i],
                100.0 * dev_small[i] / err,
                end_large[i],
                end_small[i],
            );
            // First order: δθ = c₁ h + c₂ h² + …, so the ratio for a 4× smaller step is
            // 4 (1 + O(h/λ)). The second-order term relative to the first is of order
            // h/λ = 0.1 at 1 ms, so allow 4 ± 0.5 (measured: 3.99 to 4.03 on both joints and
            // both filters). A zeroth-order error (a wrong model, a missed delay) would give
            // a ratio near 1, a second-order one near 16.
            assert!(
                (3.5..=4.5).contains(&ratio),
                "{filter:?} joint {}: deviation ratio {ratio} ({} vs {})",
                i + 1,
                dev_large[i],
                dev_small[i]
            );
            // Small against the tracking error: at 1 ms the deviation is at most 5.5 % of
            // max |r − θ| (Tr = 0, joint 2, whose error is only the 3λ² r̈ of the type-2
            // loop), so about 1.4 % at h/4; 2 % keeps a margin for the O(h²) term. With the
            // default filter it is 0.46 %.
            assert!(
                dev_small[i] < 0.02 * err,
                "{filter:?} joint {}: deviation {} rad vs tracking error {err} rad",
                i + 1,
                dev_small[i]
            );
            // After the motion the deviation does not vanish within 40 λ: it decays with the
            // plant's own slow mode (J⁻¹F0 has eigenvalues 0.19 and 1.51 s⁻¹; measured from
            // t = 1.5 to 4 s while writing this test: time constant ≈ 0.7 s), which the IMC
            // controller cancels in the continuous loop but which the sample-and-hold leaves
            // uncancelled by O(h). It too is first order in h: ratio 4 ± 1 (measured 4.2),
            // and below the maximum deviation (measured 0.07 % of it with the default filter,
            // up to 1.0 % with Tr = 0, whose maximum is smaller; 5 % allowed).
            assert!(
                (3.0..=5.0).contains(&end_ratio),
                "{filter:?} joint {}: deviation at t = {STOP} s, ratio {end_ratio} ({} vs {})",
                i + 1,
                end_large[i],
                end_small[i]
            );
            assert!(end_small[i] < 0.05 * dev_small[i]);
        }
    }
}

/// The tracking error of the small-step run is the ramp lag of `1 − G` to second order.
///
/// `1/(σ + 1)^3 = 1 − 3σ + 6σ² − 10σ³ + …`, so with `G = 1/(σ + 1)^3`
/// `e = r − θ = (1 − G) r = 3λ ṙ − 6λ² r̈ + λ³ H(λs) r⃛`, `H(σ) = (6σ² + 15σ + 10)/(σ + 1)^3`.
/// In `u = σ + 1`, `H = 6/u + 3/u² + 1/u³`: its impulse response `e^{−τ}(6 + 3τ + τ²/2)` is
/// positive, of area `H(0) = 10`, so the remainder is at most `10 λ³ max |r⃛|` (exactly, for
/// a reference from rest, as this one is before t = 0.1 s).
/// With `G = (3σ + 1)/(σ + 1)^3 = 1 − 3σ² + 8σ³ − …` the ramp error vanishes (type-2 loop):
/// `e = 3λ² r̈ − λ³ H(λs) r⃛`, `H = (3σ² + 9σ + 8)/(σ + 1)^3 = 3/u + 3/u² + 2/u³`, impulse
/// response `e^{−τ}(3 + 3τ + τ²)` > 0, area 8: remainder at most `8 λ³ max |r⃛|`.
/// `ṙ` is the trajectory's `omega*_ref` output; `r̈` and `r⃛` are central differences of it
/// (errors `h² r⁗/6`, `h² r⁽⁵⁾/4`: ~1e-8 rad through `6λ²`, negligible).
/// The measured error also holds the sampled loop's deviation from `G r` (previous test), so
/// the tolerance is `H(0) λ³ max |r⃛| + max |θ − G r|`, with 10 % margin.
#[test]
fn the_tracking_error_is_the_ramp_lag() {
    let l = LAMBDA;
    for filter in [Filter::Default, Filter::Raw] {
        let run = coupled_run(H_SMALL, filter);
        let h = run.h;
        let (dev, _) = run.deviation();
        for i in 0..2 {
            let e = run.error(i);
            let w: Vec<f64> = run.w.iter().map(|w| w[i]).collect();
            let inner = 1..w.len() - 1;
            // r̈_k = (ṙ_{k+1} − ṙ_{k−1})/(2h) (rad/s²), r⃛_k = (ṙ_{k+1} − 2ṙ_k + ṙ_{k−1})/h².
            let acc = |k: usize| (w[k + 1] - w[k - 1]) / (2.0 * h);
            let jerk = |k: usize| (w[k + 1] - 2.0 * w[k] + w[k - 1]) / (h * h);
            let series = |k: usize| match filter {
                Filter::Default => 3.0 * l * w[k] - 6.0 * l * l * acc(k),
                Filter::Raw => 3.0 * l * l * acc(k),
            };
            let h0 = match filter {
                Filter::Default => 10.0,
                Filter::Raw => 8.0,
            };
            let max_jerk = max_abs(inner.clone().map(jerk));
            let remainder = max_abs(inner.clone().map(|k| e[k] - series(k)));
            let max_e = max_abs(e.iter().copied());
            let max_series = max_abs(inner.clone().map(series));
            let bound = 1.1 * (h0 * l.powi(3) * max_jerk + dev[i]);
            println!(
                "{filter:?} joint {}: max |e| = {max_e:.4e} rad, max |series| = \
                 {max_series:.4e} rad, max |e − series| = {remainder:.4e} rad, bound \
                 {bound:.4e} rad ({h0} λ³ max|r⃛| = {:.4e}, max |θ − G r| = {:.4e})",
                i + 1,
                h0 * l.powi(3) * max_jerk,
                dev[i]
            );
            assert!(
                remainder <= bound,
                "{filter:?} joint {}: |e − series| up to {remainder} rad, bound {bound} rad",
                i + 1
            );
            // The series is what the error is made of, not a bound met by a small error: it
            // reaches the size of the error itself.
            assert!(
                (max_series - max_e).abs() <= bound,
                "{filter:?} joint {}: max |series| {max_series}, max |e| {max_e}",
                i + 1
            );
        }
    }
}

/// The tip of the final angles is the line's end point.
///
/// The end point is the start tip (forward kinematics of θ = (0, π/2): (2 l2, 2 l1) =
/// (0.112, 0.140) m) plus 5 cm in x. Forward kinematics is Lipschitz:
/// `|Δtip| ≤ 2 l1 |Δθ1| + 2 l2 |Δθ2|` (each link rotates about its joint). At t = STOP,
/// `θ − θ_ref,end = (θ − G r) + (G r − r)`: the first term is at most the sampled loop's
/// deviation from `G r` (asserted first order above); the second is the continuous lag of
/// a reference that has stood still since 0.6 s, `∫_{t−0.6}^{∞} g(τ)(r_end − r(t − τ)) dτ`,
/// at most `max |r − r_end|` times the tail of `|g|` beyond `x = 40` (λ units):
/// `∫_x^∞ τ² e^{−τ}/2 dτ = e^{−x}(x²/2 + x + 1)` for `g = τ² e^{−τ}/2`, and for
/// `g = (3τ − τ²) e^{−τ}` at most `∫_x^∞ (τ² + 3τ) e^{−τ} dτ = e^{−x}(x² + 5x + 5)`; both
/// below 1e-14.
#[test]
fn the_tip_ends_on_the_lines_end() {
    let start_tip = tip(START);
    let end = [start_tip[0] + LINE_DX, start_tip[1]];
    let x = 40.0_f64; // (STOP − t_end)/λ
    assert!((STOP - LINE_T_START - LINE_DURATION - x * LAMBDA).abs() < 1e-12);
    let tail = (-x).exp() * (x * x + 5.0 * x + 5.0);
    for filter in [Filter::Default, Filter::Raw] {
        for h in [H_LARGE, H_SMALL] {
            let run = coupled_run(h, filter);
            // The trajectory starts at the start tip and ends at the end point.
            let d0 = (run.xy[0][0] - start_tip[0]).hypot(run.xy[0][1] - start_tip[1]);
            assert!(d0 < 1e-12, "{filter:?} h = {h}: start {:?}", run.xy[0]);
            let last = run.theta.len() - 1;
            let ref_end = tip(run.r[last]);
            let d_ref = (ref_end[0] - end[0]).hypot(ref_end[1] - end[1]);
            assert!(
                d_ref < 1e-12,
                "{filter:?} h = {h}: θ_ref ends at {ref_end:?}"
            );
            let (dev, _) = run.deviation();
            let bound: f64 = (0..2)
                .map(|i| {
                    let span = max_abs(run.r.iter().map(|r| r[i] - run.r[last][i]));
                    2.0 * TABLE_2.1[i] * (dev[i] + span * tail)
                })
                .sum();
            let p = tip(run.theta[last]);
            let d = (p[0] - end[0]).hypot(p[1] - end[1]);
            println!(
                "{filter:?} h = {h}: tip at t = {STOP} s {d:.3e} m from the end point, bound \
                 {bound:.3e} m"
            );
            assert!(
                d <= bound,
                "{filter:?} h = {h}: tip {p:?}, end {end:?}: {d} m, bound {bound} m"
            );
        }
    }
}
