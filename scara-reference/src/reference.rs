//! An independent, tight-tolerance reference solution of the SCARA plant for tests.
//!
//! Written directly from the paper's equations (16)-(21) with plain `f64` (explicit 2×2
//! inverse, no nalgebra, no `plant-fmu` code) and integrated by Gragg-Bulirsch-Stoer
//! extrapolation (modified midpoint rule, Aitken-Neville extrapolation in `h²`) with
//! adaptive bisection of the interval. That is a different algorithm from the plant's
//! fixed-step sixth-order Runge-Kutta method (Butcher's RK6, `plant-fmu/scara-plant/src/integrator.rs`)
//! and reaches ~1e-14 relative accuracy per communication step.
//!
//! The test motions are the paper's (§4.2): from rest at `θ = 0`, at `t = 0.1 s` the angles
//! move to a target along the step response of `1/(λ s + 1)³` (the closed loop of eq. 43),
//! `λ = 0.01 s`. The torque producing such a motion is the inverse dynamics
//! `τ = J0(θ) θ̈ + D0(θ) θ̇² + F0 θ̇`.

/// Plant parameters (Table 1); `Default` is Table 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Mass of link 1 (kg).
    pub m1: f64,
    /// Mass of link 2 (kg).
    pub m2: f64,
    /// Joint-to-centre-of-gravity distance of link 1 (m).
    pub l1: f64,
    /// Joint-to-centre-of-gravity distance of link 2 (m).
    pub l2: f64,
    /// Viscous friction on `ω1` [kg·m²/s].
    pub f1: f64,
    /// Viscous friction on `ω2 - ω1` [kg·m²/s].
    pub f2: f64,
    /// Motor 1 inertia [kg·m²].
    pub h1: f64,
    /// Motor 2 inertia [kg·m²].
    pub h2: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            m1: 0.080,
            m2: 0.064,
            l1: 0.070,
            l2: 0.056,
            f1: 0.002,
            f2: 0.002,
            h1: 0.0025,
            h2: 0.0025,
        }
    }
}

impl Params {
    /// `[J11, J12, J22]` of eqs (18)-(21), with `I_i = 4/3 m_i l_i²` (eqs 8, 9).
    pub fn inertia_constants(&self) -> [f64; 3] {
        let i1 = 4.0 / 3.0 * self.m1 * self.l1 * self.l1;
        let i2 = 4.0 / 3.0 * self.m2 * self.l2 * self.l2;
        [
            (self.m1 + 4.0 * self.m2) * self.l1 * self.l1 + i1 + self.h1,
            2.0 * self.m2 * self.l1 * self.l2,
            self.m2 * self.l2 * self.l2 + i2 + self.h2,
        ]
    }
}

/// `D0(θ) θ̇² + F0 θ̇`, the non-inertial torques of eq. (16).
fn bias_torque(p: &Params, th: [f64; 2], w: [f64; 2]) -> [f64; 2] {
    let [_, j12, _] = p.inertia_constants();
    let s = (th[1] - th[0]).sin();
    [
        -j12 * s * w[1] * w[1] + (p.f1 + p.f2) * w[0] - p.f2 * w[1],
        j12 * s * w[0] * w[0] - p.f2 * w[0] + p.f2 * w[1],
    ]
}

/// `J0(θ) a`.
fn mass_times(p: &Params, th: [f64; 2], a: [f64; 2]) -> [f64; 2] {
    let [j11, j12, j22] = p.inertia_constants();
    let c = (th[1] - th[0]).cos();
    [j11 * a[0] + j12 * c * a[1], j12 * c * a[0] + j22 * a[1]]
}

/// The right-hand side `[ω1, ω2, θ̈1, θ̈2]` of eq. (16) for the state `x = [θ1, θ2, ω1, ω2]`,
/// with `θ̈ = J0⁻¹ (τ - D0 θ̇² - F0 θ̇)` by the explicit 2×2 inverse.
pub fn rhs(p: &Params, x: &[f64; 4], tau: [f64; 2]) -> [f64; 4] {
    let [j11, j12, j22] = p.inertia_constants();
    let c = (x[1] - x[0]).cos();
    let b = bias_torque(p, [x[0], x[1]], [x[2], x[3]]);
    let r = [tau[0] - b[0], tau[1] - b[1]];
    let off = j12 * c;
    let det = j11 * j22 - off * off;
    [
        x[2],
        x[3],
        (j22 * r[0] - off * r[1]) / det,
        (j11 * r[1] - off * r[0]) / det,
    ]
}

/// Kinetic energy `½ θ̇ᵀ J0(θ) θ̇` (J).
pub fn kinetic_energy(p: &Params, x: &[f64; 4]) -> f64 {
    let jw = mass_times(p, [x[0], x[1]], [x[2], x[3]]);
    0.5 * (x[2] * jw[0] + x[3] * jw[1])
}

/// Arm-tip position `(x, y)` of eqs (5), (6) (m).
pub fn tip_position(p: &Params, th: [f64; 2]) -> [f64; 2] {
    [
        2.0 * p.l1 * th[0].sin() + 2.0 * p.l2 * th[1].sin(),
        2.0 * p.l1 * th[0].cos() + 2.0 * p.l2 * th[1].cos(),
    ]
}

/// Step-size sequence of the extrapolation table (Deuflhard's `2, 4, 6, …`).
const GBS_STEPS: [u32; 10] = [2, 4, 6, 8, 10, 12, 14, 16, 18, 20];
/// Deepest bisection of one interval before a step is accepted unconverged.
const GBS_MAX_DEPTH: u32 = 40;

/// Modified midpoint rule with `n` (even) steps over `big_h`, with Gragg's smoothing. Works on
/// the increment `z - y0`, which keeps round-off relative to the (small) change of `y`.
fn modified_midpoint<const N: usize, F: FnMut(&[f64; N]) -> [f64; N]>(
    f: &mut F,
    y0: &[f64; N],
    big_h: f64,
    n: u32,
) -> [f64; N] {
    let h = big_h / f64::from(n);
    let at = |dz: &[f64; N]| -> [f64; N] { core::array::from_fn(|i| y0[i] + dz[i]) };
    let mut dz_prev = [0.0; N];
    let d = f(y0);
    let mut dz: [f64; N] = core::array::from_fn(|i| h * d[i]);
    for _ in 1..n {
        let d = f(&at(&dz));
        for i in 0..N {
            let next = dz_prev[i] + 2.0 * h * d[i];
            dz_prev[i] = dz[i];
            dz[i] = next;
        }
    }
    let d = f(&at(&dz));
    core::array::from_fn(|i| 0.5 * (dz[i] + dz_prev[i] + h * d[i]))
}

/// One extrapolated step over `big_h`; `Some(y)` if the last two diagonal entries of the
/// Aitken-Neville table agree to `atol + rtol |y|` in every component. The table holds
/// increments `y - y0`.
fn gbs_try<const N: usize, F: FnMut(&[f64; N]) -> [f64; N]>(
    f: &mut F,
    y0: &[f64; N],
    big_h: f64,
    rtol: f64,
    atol: f64,
) -> Option<[f64; N]> {
    // `prev[k]` is T_{j-1,k} while row j is built into `row`.
    let mut prev = [[0.0; N]; GBS_STEPS.len()];
    for j in 0..GBS_STEPS.len() {
        let mut row = [[0.0; N]; GBS_STEPS.len()];
        row[0] = modified_midpoint(f, y0, big_h, GBS_STEPS[j]);
        for k in 1..=j {
            let ratio = f64::from(GBS_STEPS[j]) / f64::from(GBS_STEPS[j - k]);
            let denom = ratio * ratio - 1.0;
            for i in 0..N {
                row[k][i] = row[k - 1][i] + (row[k - 1][i] - prev[k - 1][i]) / denom;
            }
        }
        if j >= 2 {
            let converged = (0..N).all(|i| {
                let diff = (row[j][i] - row[j - 1][i]).abs();
                diff <= atol + rtol * (y0[i] + row[j][i]).abs()
            });
            if converged {
                return Some(core::array::from_fn(|i| y0[i] + row[j][i]));
            }
        }
        prev = row;
    }
    None
}

fn gbs_interval<const N: usize, F: FnMut(&[f64; N]) -> [f64; N]>(
    f: &mut F,
    y0: &[f64; N],
    big_h: f64,
    rtol: f64,
    atol: f64,
    depth: u32,
) -> [f64; N] {
    if let Some(y) = gbs_try(f, y0, big_h, rtol, atol) {
        return y;
    }
    if depth >= GBS_MAX_DEPTH {
        // Round-off floor: on so short an interval the finest midpoint estimate is accurate.
        let dy = modified_midpoint(f, y0, big_h, GBS_STEPS[GBS_STEPS.len() - 1]);
        return core::array::from_fn(|i| y0[i] + dy[i]);
    }
    let mid = gbs_interval(f, y0, 0.5 * big_h, rtol, atol, depth + 1);
    gbs_interval(f, &mid, 0.5 * big_h, rtol, atol, depth + 1)
}

/// Integrates the autonomous ODE `y' = f(y)` from `y0` over a time `h` by Gragg-Bulirsch-Stoer
/// extrapolation, bisecting the interval where the extrapolation does not converge to
/// `atol + rtol |y|` per component. Non-autonomous problems carry `t` as a state.
pub fn integrate_extrapolated<const N: usize, F: FnMut(&[f64; N]) -> [f64; N]>(
    mut f: F,
    y0: [f64; N],
    h: f64,
    rtol: f64,
    atol: f64,
) -> [f64; N] {
    gbs_interval(&mut f, &y0, h, rtol, atol, 0)
}

/// Relative tolerance of [`solve_held`].
pub const REFERENCE_RTOL: f64 = 1e-14;
/// Absolute tolerance of [`solve_held`] (angles ~1 rad, rates ~10 rad/s).
pub const REFERENCE_ATOL: f64 = 1e-15;

/// The state at `t + h` from `x0` at `t` with the torques `tau` held over the interval,
/// accurate to about 1e-14 (relative) per interval.
pub fn solve_held(p: &Params, x0: [f64; 4], tau: [f64; 2], h: f64) -> [f64; 4] {
    integrate_extrapolated(|x| rhs(p, x, tau), x0, h, REFERENCE_RTOL, REFERENCE_ATOL)
}

/// A smooth point-to-point motion: `θ_i(t) = target_i (1 - e^{-u} (1 + u + u²/2))`,
/// `u = (t - t_start)/λ` for `t >= t_start`, `θ = 0` before; the step response of
/// `1/(λ s + 1)³`. Continuous with its first two derivatives at `t_start`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Final angles `(θ1, θ2)` (rad).
    pub target: [f64; 2],
    /// Start of the motion (s).
    pub t_start: f64,
    /// Time constant `λ` (s).
    pub lambda: f64,
}

/// The paper's motion (§4.2): `θ1 → 30°`, `θ2 → 0°` at 0.1 s, `λ = 0.01 s`.
pub const PAPER_MOTION: Motion = Motion {
    target: [30.0 * core::f64::consts::PI / 180.0, 0.0],
    t_start: 0.1,
    lambda: 0.01,
};

/// Both links to 30°: they stay parallel, where the plant is the linear model (eq. 28).
pub const PARALLEL_MOTION: Motion = Motion {
    target: [
        30.0 * core::f64::consts::PI / 180.0,
        30.0 * core::f64::consts::PI / 180.0,
    ],
    t_start: 0.1,
    lambda: 0.01,
};

/// `θ1 → 90°`, `θ2 → -60°`: a large relative motion where the Coriolis terms matter.
pub const AGGRESSIVE_MOTION: Motion = Motion {
    target: [
        90.0 * core::f64::consts::PI / 180.0,
        -60.0 * core::f64::consts::PI / 180.0,
    ],
    t_start: 0.1,
    lambda: 0.01,
};

/// The three test motions, with names.
pub const MOTIONS: [(&str, Motion); 3] = [
    ("paper", PAPER_MOTION),
    ("parallel", PARALLEL_MOTION),
    ("aggressive", AGGRESSIVE_MOTION),
];

impl Motion {
    /// `(θ, θ̇, θ̈)` at time `t`.
    pub fn kinematics(&self, t: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let s = t - self.t_start;
        // Before the start (or NaN): at rest at zero.
        if s.is_nan() || s <= 0.0 {
            return ([0.0; 2], [0.0; 2], [0.0; 2]);
        }
        let l = self.lambda;
        let u = s / l;
        let e = (-u).exp();
        // Shape g(u) = 1 - e^{-u}(1 + u + u²/2); g' = u²/2 e^{-u}; g'' = (u - u²/2) e^{-u}.
        let g = -(-u).exp_m1() - e * (u + 0.5 * u * u);
        let gd = 0.5 * u * u * e / l;
        let gdd = (u - 0.5 * u * u) * e / (l * l);
        let [a, b] = self.target;
        ([a * g, b * g], [a * gd, b * gd], [a * gdd, b * gdd])
    }

    /// The state `[θ1, θ2, ω1, ω2]` of the motion at `t`.
    pub fn state(&self, t: f64) -> [f64; 4] {
        let (th, w, _) = self.kinematics(t);
        [th[0], th[1], w[0], w[1]]
    }

    /// The inverse-dynamics torque `J0(θ) θ̈ + D0(θ) θ̇² + F0 θ̇` along the motion at `t`.
    pub fn torque(&self, p: &Params, t: f64) -> [f64; 2] {
        let (th, w, a) = self.kinematics(t);
        let inertial = mass_times(p, th, a);
        let bias = bias_torque(p, th, w);
        [inertial[0] + bias[0], inertial[1] + bias[1]]
    }
}

/// The torque of the paper's motion ([`PAPER_MOTION`]) at `t`.
pub fn paper_motion_torque(p: &Params, t: f64) -> [f64; 2] {
    PAPER_MOTION.torque(p, t)
}

/// The co-simulation of the plant alone driven by `motion`'s torque, sampled at the
/// communication points `t_k = k h` and held over `[t_k, t_k + h]`, from `x0` at `t = 0`.
/// Returns the states at `t_0 … t_steps` (`steps + 1` entries).
pub fn simulate_held(
    p: &Params,
    motion: &Motion,
    x0: [f64; 4],
    h: f64,
    steps: usize,
) -> Vec<[f64; 4]> {
    let mut out = Vec::with_capacity(steps + 1);
    let mut x = x0;
    out.push(x);
    for k in 0..steps {
        let tau = motion.torque(p, k as f64 * h);
        x = solve_held(p, x, tau, h);
        out.push(x);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_abs_diff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn extrapolation_matches_harmonic_oscillator() {
        // x'' = -x from (1, 0): x = cos t, over ten periods in 1 s intervals.
        let mut y = [1.0, 0.0];
        let t_end = 20.0 * core::f64::consts::PI;
        let n = 63;
        let h = t_end / f64::from(n);
        for _ in 0..n {
            y = integrate_extrapolated(|y| [y[1], -y[0]], y, h, 1e-14, 1e-15);
        }
        let exact = [t_end.cos(), -t_end.sin()];
        assert!(max_abs_diff(&y, &exact) < 1e-12, "{y:?} vs {exact:?}");
    }

    #[test]
    fn extrapolation_matches_blow_up_solution() {
        // y' = y², y(0) = 1: y = 1/(1 - t); at t = 0.95, y = 20 (growing derivatives).
        let y = integrate_extrapolated(|y| [y[0] * y[0]], [1.0], 0.95, 1e-14, 1e-15);
        assert!((y[0] - 20.0).abs() < 20.0 * 1e-12, "{}", y[0]);
    }

    #[test]
    fn extrapolation_matches_non_autonomous_solution() {
        // y' = -2 t y, y(0) = 1: y = exp(-t²); t carried as the second state.
        let y =
            integrate_extrapolated(|y| [-2.0 * y[1] * y[0], 1.0], [1.0, 0.0], 2.5, 1e-14, 1e-15);
        assert!((y[0] - (-6.25f64).exp()).abs() < 1e-15, "{}", y[0]);
        assert!((y[1] - 2.5).abs() < 1e-14, "{:e}", y[1] - 2.5);
    }

    #[test]
    fn extrapolation_reaches_high_order() {
        // Far beyond a fixed-order method such as the plant's RK6: one unsplit interval of
        // y' = cos(t) y, y = exp(sin t), over 0.5.
        let y = integrate_extrapolated(|y| [y[1].cos() * y[0], 1.0], [1.0, 0.0], 0.5, 1e-14, 1e-15);
        let exact = 0.5f64.sin().exp();
        assert!((y[0] - exact).abs() < 1e-14 * exact, "{} vs {exact}", y[0]);
    }

    #[test]
    fn motion_kinematics_are_consistent() {
        // θ̇ and θ̈ match central differences of θ and θ̇; θ reaches the target.
        for (_, m) in MOTIONS {
            for &t in &[0.105, 0.11, 0.12, 0.13, 0.2] {
                let d = 1e-6;
                let (th_p, w_p, _) = m.kinematics(t + d);
                let (th_m, w_m, _) = m.kinematics(t - d);
                let (_, w, a) = m.kinematics(t);
                for i in 0..2 {
                    assert!(
                        ((th_p[i] - th_m[i]) / (2.0 * d) - w[i]).abs() < 1e-6 * (1.0 + w[i].abs())
                    );
                    assert!(
                        ((w_p[i] - w_m[i]) / (2.0 * d) - a[i]).abs() < 1e-5 * (1.0 + a[i].abs())
                    );
                }
            }
            let (th, w, _) = m.kinematics(5.0);
            assert!(max_abs_diff(&th, &m.target) < 1e-15 && max_abs_diff(&w, &[0.0; 2]) < 1e-15);
            assert_eq!(m.kinematics(0.05), ([0.0; 2], [0.0; 2], [0.0; 2]));
        }
    }

    #[test]
    fn inverse_dynamics_torque_reproduces_the_motion() {
        // With the torque applied continuously (not held), the ODE follows the motion.
        let p = Params::default();
        for (name, m) in MOTIONS {
            let f = |y: &[f64; 5]| {
                let x = [y[0], y[1], y[2], y[3]];
                let d = rhs(&p, &x, m.torque(&p, y[4]));
                [d[0], d[1], d[2], d[3], 1.0]
            };
            let mut y = [0.0, 0.0, 0.0, 0.0, 0.1];
            for k in 0..200 {
                y = integrate_extrapolated(f, y, 1e-3, 1e-14, 1e-15);
                let want = m.state(0.1 + f64::from(k + 1) * 1e-3);
                let got = [y[0], y[1], y[2], y[3]];
                assert!(
                    max_abs_diff(&got, &want) < 1e-11,
                    "{name} at step {k}: {got:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn parallel_links_follow_the_linear_model_in_closed_form() {
        // With f1 = 0 and θ1 = θ2, ω1 = ω2, the torque J [α, α] keeps the links parallel with
        // constant acceleration α (F0 [ω, ω] = [f1 ω, 0] = 0): θ = θ0 + ω0 t + α t²/2.
        let p = Params {
            f1: 0.0,
            ..Params::default()
        };
        let [j11, j12, j22] = p.inertia_constants();
        let alpha = 40.0;
        let tau = [(j11 + j12) * alpha, (j12 + j22) * alpha];
        let (th0, w0, t) = (0.3, 2.0, 0.25);
        let x = solve_held(&p, [th0, th0, w0, w0], tau, t);
        let th = th0 + w0 * t + 0.5 * alpha * t * t;
        let w = w0 + alpha * t;
        assert!(max_abs_diff(&x, &[th, th, w, w]) < 1e-13, "{x:?}");
    }

    #[test]
    fn rhs_satisfies_equation_16() {
        // J0 θ̈ + D0 θ̇² + F0 θ̇ = τ at arbitrary states, written out term by term.
        let p = Params::default();
        let [j11, j12, j22] = p.inertia_constants();
        for &(x, tau) in &[
            ([0.1, 1.3, 4.0, -7.0], [0.02, -0.05]),
            ([2.0, -1.0, -3.0, 9.0], [-0.1, 0.03]),
        ] {
            let d = rhs(&p, &x, tau);
            let (s, c) = (x[1] - x[0]).sin_cos();
            let r1 = j11 * d[2] + j12 * c * d[3] - j12 * s * x[3] * x[3] + (p.f1 + p.f2) * x[2]
                - p.f2 * x[3];
            let r2 =
                j12 * c * d[2] + j22 * d[3] + j12 * s * x[2] * x[2] - p.f2 * x[2] + p.f2 * x[3];
            assert!((r1 - tau[0]).abs() < 1e-15 && (r2 - tau[1]).abs() < 1e-15);
            assert_eq!([d[0], d[1]], [x[2], x[3]]);
        }
    }

    #[test]
    fn held_solution_is_converged() {
        // Halving the tolerance-driven interval does not move the solution.
        let p = Params::default();
        let m = AGGRESSIVE_MOTION;
        let x0 = m.state(0.115);
        let tau = m.torque(&p, 0.115);
        let one = solve_held(&p, x0, tau, 1e-3);
        let half = solve_held(&p, solve_held(&p, x0, tau, 5e-4), tau, 5e-4);
        let tight = integrate_extrapolated(|x| rhs(&p, x, tau), x0, 1e-3, 1e-16, 1e-17);
        assert!(max_abs_diff(&one, &half) < 1e-13, "{one:?} vs {half:?}");
        assert!(max_abs_diff(&one, &tight) < 1e-13, "{one:?} vs {tight:?}");
        // A long interval in one call agrees with a hundred short ones.
        let x0 = [0.2, -0.4, 6.0, -9.0];
        let long = solve_held(&p, x0, [0.01, -0.02], 0.1);
        let mut short = x0;
        for _ in 0..100 {
            short = solve_held(&p, short, [0.01, -0.02], 1e-3);
        }
        assert!(max_abs_diff(&long, &short) < 1e-12, "{long:?} vs {short:?}");
    }
}
