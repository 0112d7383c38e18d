//! Fixed-step integration of the SCARA equations over one communication step.
//!
//! The torques are held constant over `[t, t + h]`, as a co-simulation master delivers them,
//! so the right-hand side is autonomous and smooth inside the step. The step is split into
//! `n = substeps(h, max_step)` equal sub-steps of `h / n`, each taken with Butcher's explicit
//! sixth-order Runge-Kutta method with 7 stages ([`RK6`]; J. C. Butcher, "On Runge-Kutta
//! processes of high order", J. Austral. Math. Soc. 4 (1964); the tableau as in Butcher,
//! *Numerical Methods for Ordinary Differential Equations*, 3rd ed., §325).
//!
//! Why this method: on the test motions at h = 1 ms one RK6 step (7 evaluations of the
//! right-hand side) is within 5e-11 rad of the tight reference (6e-14 on the paper's motion),
//! where classic RK4 needs 20 evaluations for 1e-9 rad, and the eighth-order DOP853 (12
//! evaluations) is more accurate than any co-simulation needs at 1.7× the cost
//! (`plant-fmu/README.md`, "Accuracy"; `cargo xtask bench` measures the work-precision of all
//! three on the same right-hand side through [`integrate_with`]; the RK4 and DOP853 tableaus
//! are not shipped: they are in `plant-fmu/scara-plant/tests/tableaus/mod.rs`, shared by the tests and
//! the benchmarks).
//!
//! The shipped path, [`integrate`], has the 7 stages of [`RK6`] written out (the coefficients
//! taken from the tableau at compile time, the floating-point operations in the order of the
//! generic loop of [`integrate_with`], so both give the same bits). Checks happen once per call
//! and once per sub-step, not in the stages: the parameters are checked when the coefficients
//! are built ([`Coefficients::checked`]: `J0(θ)` positive definite at every angle), and the
//! state at the end of each sub-step must be finite (a NaN or infinity in any stage reaches
//! it through the arithmetic).

use nalgebra::{SVector, Vector2};

use crate::dynamics::{Coefficients, DynamicsError, ScaraParams, flush_subnormal, sin_cos};

/// The state `[θ1, θ2, ω1, ω2]` [rad, rad, rad/s, rad/s].
pub type State = SVector<f64, 4>;

/// The most sub-steps one call takes; it bounds the work of a single [`integrate`] call.
pub const MAX_SUBSTEPS: u32 = 1_000_000;

/// Relative distance from an integer within which `h / max_step` is taken to be that integer,
/// so that rounding in the division does not add a sub-step (`1e-3 / 1e-3` → 1, not 2).
const RATIO_SNAP: f64 = 1e-9;

/// The number of equal sub-steps for a step `h` with sub-steps no longer than `max_step`:
/// `ceil(h / max_step)`, with a ratio within `1e-9` (relative) of an integer rounded to it.
/// At least 1 and at most [`MAX_SUBSTEPS`]; a NaN ratio or a non-positive one gives 1.
pub fn substeps(h: f64, max_step: f64) -> u32 {
    let ratio = h / max_step;
    if ratio.is_nan() || ratio <= 1.0 {
        return 1;
    }
    if ratio >= f64::from(MAX_SUBSTEPS) {
        return MAX_SUBSTEPS;
    }
    let nearest = ratio.round();
    let n = if (ratio - nearest).abs() <= RATIO_SNAP * nearest {
        nearest
    } else {
        ratio.ceil()
    };
    // In range: 1 <= n <= MAX_SUBSTEPS by the checks above.
    n as u32
}

/// An explicit Runge-Kutta method as its Butcher tableau: the stage rows `2..=s` of `A` with
/// their non-zero entries `(j, a_ij)` (0-based `j`), the non-zero weights `(i, b_i)` and the
/// nodes `c_i = Σ_j a_ij` (for the record: the right-hand side is autonomous).
#[derive(Debug, Clone, Copy)]
pub struct Tableau {
    pub name: &'static str,
    /// The order of the method.
    pub order: u32,
    pub a: &'static [&'static [(usize, f64)]],
    pub b: &'static [(usize, f64)],
    pub c: &'static [f64],
}

impl Tableau {
    /// The number of stages (evaluations of the right-hand side per step).
    pub const fn stages(&self) -> usize {
        self.a.len() + 1
    }
}

/// The most stages a [`Tableau`] given to [`integrate_with`] may have: 12, those of DOP853,
/// the largest of the comparison methods of the tests and benchmarks.
const MAX_STAGES: usize = 12;

/// Butcher's sixth-order method with 7 stages, the plant's integrator.
pub const RK6: Tableau = Tableau {
    name: "rk6",
    order: 6,
    a: &[
        &[(0, 1.0 / 3.0)],
        &[(1, 2.0 / 3.0)],
        &[(0, 1.0 / 12.0), (1, 1.0 / 3.0), (2, -1.0 / 12.0)],
        &[
            (0, -1.0 / 16.0),
            (1, 9.0 / 8.0),
            (2, -3.0 / 16.0),
            (3, -3.0 / 8.0),
        ],
        &[
            (1, 9.0 / 8.0),
            (2, -3.0 / 8.0),
            (3, -3.0 / 4.0),
            (4, 1.0 / 2.0),
        ],
        &[
            (0, 9.0 / 44.0),
            (1, -9.0 / 11.0),
            (2, 63.0 / 44.0),
            (3, 18.0 / 11.0),
            (5, -16.0 / 11.0),
        ],
    ],
    b: &[
        (0, 11.0 / 120.0),
        (2, 27.0 / 40.0),
        (3, 27.0 / 40.0),
        (4, -4.0 / 15.0),
        (5, -4.0 / 15.0),
        (6, 11.0 / 120.0),
    ],
    c: &[
        0.0,
        1.0 / 3.0,
        2.0 / 3.0,
        1.0 / 3.0,
        1.0 / 2.0,
        1.0 / 2.0,
        1.0,
    ],
};

/// The entry `a_ij` (1-based `i`, `j`, as in the literature) of [`RK6`]'s `A`, for the
/// written-out stages of [`rk6_step`]; a compile-time error if it is not listed in the tableau.
const fn rk6_a(i: usize, j: usize) -> f64 {
    let row = RK6.a[i - 2];
    let mut n = 0;
    while n < row.len() {
        if row[n].0 == j - 1 {
            return row[n].1;
        }
        n += 1;
    }
    panic!("a_ij is zero in RK6")
}

/// The weight `b_i` (1-based `i`) of [`RK6`]; a compile-time error if it is not listed.
const fn rk6_b(i: usize) -> f64 {
    let mut n = 0;
    while n < RK6.b.len() {
        if RK6.b[n].0 == i - 1 {
            return RK6.b[n].1;
        }
        n += 1;
    }
    panic!("b_i is zero in RK6")
}

// [`rk6_step`] writes out exactly the non-zero entries of each row of `A` and of `b`, in the
// tableau's order; the row lengths and the weights' count pin that down (a tableau edited
// without the written-out stages fails to compile here, and
// `tests/dynamics.rs::integrate_is_integrate_with_rk6` compares the bits of both paths).
const _: () = {
    let lens = [1, 1, 3, 4, 4, 5];
    assert!(RK6.a.len() == lens.len());
    let mut i = 0;
    while i < lens.len() {
        assert!(RK6.a[i].len() == lens[i]);
        i += 1;
    }
    assert!(RK6.b.len() == 6);
};

const A21: f64 = rk6_a(2, 1);
const A32: f64 = rk6_a(3, 2);
const A41: f64 = rk6_a(4, 1);
const A42: f64 = rk6_a(4, 2);
const A43: f64 = rk6_a(4, 3);
const A51: f64 = rk6_a(5, 1);
const A52: f64 = rk6_a(5, 2);
const A53: f64 = rk6_a(5, 3);
const A54: f64 = rk6_a(5, 4);
const A62: f64 = rk6_a(6, 2);
const A63: f64 = rk6_a(6, 3);
const A64: f64 = rk6_a(6, 4);
const A65: f64 = rk6_a(6, 5);
const A71: f64 = rk6_a(7, 1);
const A72: f64 = rk6_a(7, 2);
const A73: f64 = rk6_a(7, 3);
const A74: f64 = rk6_a(7, 4);
const A76: f64 = rk6_a(7, 6);
const B1: f64 = rk6_b(1);
const B3: f64 = rk6_b(3);
const B4: f64 = rk6_b(4);
const B5: f64 = rk6_b(5);
const B6: f64 = rk6_b(6);
const B7: f64 = rk6_b(7);

/// The time derivative `[ω1, ω2, θ̈1, θ̈2]` [rad/s, rad/s, rad/s², rad/s²] of the state `x`
/// under the torques `tau` [N·m] (eq. 16 solved for `θ̈`), with the coefficients `k` of
/// eq. (16) computed once per parameter set. Unchecked: `k` comes from
/// [`Coefficients::checked`], and a non-finite value propagates to the result.
///
/// The one right-hand side of the plant: every Runge-Kutta stage of the Co-Simulation step
/// and `fmi2GetDerivatives` of Model Exchange evaluate it.
#[inline(always)]
pub fn rhs(k: &Coefficients, x: &[f64; 4], tau: &[f64; 2]) -> [f64; 4] {
    let (s, c) = sin_cos(x[1] - x[0]);
    let [a1, a2] = k.acceleration_unchecked(s, c, [x[2], x[3]], *tau);
    [x[2], x[3], a1, a2]
}

/// `y + k_1 a_1 + k_2 a_2 + …` component by component, summed left to right (the order of the
/// `+=` loop of [`rk_step`]).
#[inline(always)]
fn combine<const N: usize>(y: &[f64; 4], terms: [(&[f64; 4], f64); N]) -> [f64; 4] {
    let mut out = *y;
    for (k, a) in terms {
        for (o, v) in out.iter_mut().zip(k) {
            *o += v * a;
        }
    }
    out
}

/// One [`RK6`] step of length `dt` (s) from `y`, the stages written out:
///
/// ```text
/// k_i = f(y + dt Σ_j a_ij k_j),  i = 1..7,   y_next = y + dt Σ_i b_i k_i
/// ```
///
/// with the same operations in the same order as [`rk_step`] (`y + k_j (a_ij dt)` summed
/// left to right over `j`; the increment summed from `+0.0`, then `y + increment dt`), so the
/// result has the same bits. Plain `[f64; 4]` arithmetic, no temporaries beyond the stages.
#[inline(always)]
fn rk6_step(k: &Coefficients, y: &[f64; 4], tau: &[f64; 2], dt: f64) -> [f64; 4] {
    let k1 = rhs(k, y, tau);
    let k2 = rhs(k, &combine(y, [(&k1, A21 * dt)]), tau);
    let k3 = rhs(k, &combine(y, [(&k2, A32 * dt)]), tau);
    let k4 = rhs(
        k,
        &combine(y, [(&k1, A41 * dt), (&k2, A42 * dt), (&k3, A43 * dt)]),
        tau,
    );
    let k5 = rhs(
        k,
        &combine(
            y,
            [
                (&k1, A51 * dt),
                (&k2, A52 * dt),
                (&k3, A53 * dt),
                (&k4, A54 * dt),
            ],
        ),
        tau,
    );
    let k6 = rhs(
        k,
        &combine(
            y,
            [
                (&k2, A62 * dt),
                (&k3, A63 * dt),
                (&k4, A64 * dt),
                (&k5, A65 * dt),
            ],
        ),
        tau,
    );
    let k7 = rhs(
        k,
        &combine(
            y,
            [
                (&k1, A71 * dt),
                (&k2, A72 * dt),
                (&k3, A73 * dt),
                (&k4, A74 * dt),
                (&k6, A76 * dt),
            ],
        ),
        tau,
    );
    // From +0.0 as in `rk_step` (`0.0 + v` differs from `v` only for `v = -0.0`).
    let increment = combine(
        &[0.0; 4],
        [
            (&k1, B1),
            (&k3, B3),
            (&k4, B4),
            (&k5, B5),
            (&k6, B6),
            (&k7, B7),
        ],
    );
    combine(y, [(&increment, dt)])
}

/// One step of length `dt` (s) from `y` with `method`, the tableau read at run time.
#[inline(always)]
fn rk_step(method: &Tableau, k: &Coefficients, y: &[f64; 4], tau: &[f64; 2], dt: f64) -> [f64; 4] {
    // `ys += k_j (a dt)` component by component: the operations of `combine`.
    let add = |ys: &mut [f64; 4], kj: &[f64; 4], a: f64| {
        for (o, v) in ys.iter_mut().zip(kj) {
            *o += v * a;
        }
    };
    let mut stages = [[0.0; 4]; MAX_STAGES];
    stages[0] = rhs(k, y, tau);
    for (s, row) in method.a.iter().enumerate() {
        let mut ys = *y;
        for &(j, a) in row.iter() {
            add(&mut ys, &stages[j], a * dt);
        }
        stages[s + 1] = rhs(k, &ys, tau);
    }
    let mut increment = [0.0; 4];
    for &(i, b) in method.b.iter() {
        add(&mut increment, &stages[i], b);
    }
    combine(y, [(&increment, dt)])
}

/// `n` steps of `step` from `y`, each result flushed of subnormal numbers and checked finite:
/// the loop of [`integrate`] and [`integrate_with`]. The flush
/// ([`flush_subnormal`](crate::dynamics::flush_subnormal)) keeps a velocity or angle that
/// decays towards zero over a long run off the slow subnormal arithmetic, changing it by less
/// than 2.3e-308 (rad, rad/s).
#[inline(always)]
fn take_steps(
    mut y: [f64; 4],
    n: u32,
    step: impl Fn(&[f64; 4]) -> [f64; 4],
) -> Result<State, DynamicsError> {
    for _ in 0..n {
        y = step(&y).map(flush_subnormal);
        if !all_finite(&y) {
            return Err(DynamicsError::NonFinite);
        }
    }
    Ok(State::from(y))
}

/// What a call does after its checks: the number of sub-steps and their length (s); `None`
/// for `h = 0`, which returns the state unchanged. The coefficients are checked by the caller
/// after these checks (the order of the errors: `h`, `max_step`, `x` and `tau`, then the
/// parameters).
#[inline(always)]
fn plan(
    x: &[f64; 4],
    tau: &[f64; 2],
    h: f64,
    max_step: f64,
) -> Result<Option<(u32, f64)>, DynamicsError> {
    // `0 <= h < ∞` is `h` finite and `>= 0` (NaN fails both), in two comparisons.
    if !(0.0..f64::INFINITY).contains(&h) {
        return Err(DynamicsError::InvalidParameter("h must be finite and >= 0"));
    }
    if !(max_step > 0.0 && max_step < f64::INFINITY) {
        return Err(DynamicsError::InvalidParameter(
            "max_step must be finite and > 0",
        ));
    }
    if !(all_finite(x) && all_finite(tau)) {
        return Err(DynamicsError::NonFinite);
    }
    if h == 0.0 {
        return Ok(None);
    }
    let n = substeps(h, max_step);
    Ok(Some((n, h / f64::from(n))))
}

/// Whether every component of `x` is finite: `v - v` is `+0.0` for a finite `v` and NaN for
/// an infinite or NaN one, so the sum of the differences is `0.0` exactly when all are finite
/// (two floating-point operations a component, no branch).
#[inline(always)]
#[allow(clippy::eq_op, reason = "v - v is the finiteness test")]
fn all_finite<const N: usize>(x: &[f64; N]) -> bool {
    x.iter().fold(0.0, |sum, v| sum + (v - v)) == 0.0
}

/// The state at `t + h` from `x` at `t`, the torques `tau` held over `[t, t + h]`.
///
/// Takes [`substeps`]`(h, max_step)` [`RK6`] steps of exactly `h / n`. `h = 0` returns `x`.
/// Errors: [`DynamicsError::InvalidParameter`] if `h` is negative or not finite or `max_step`
/// is not positive and finite; [`DynamicsError::NonFinite`] if `x` or `tau` is not finite, if
/// `J11`, `J12` or `J22` is not finite, or if the state after a sub-step is not finite (a
/// non-finite stage propagates to it); [`DynamicsError::NotPositiveDefinite`] if `J0(θ)` is not
/// positive definite at some angle ([`Coefficients::checked`]: a property of the parameters,
/// whatever the angles the step passes through).
pub fn integrate(
    p: &ScaraParams,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    integrate_with_coefficients(&Coefficients::checked(p), x, tau, h, max_step)
}

/// [`integrate`] with the coefficients already built: `k` is what
/// [`Coefficients::checked`]`(p)` returned for the parameters `p` (an `Err` is returned as
/// [`integrate`] returns it, after the checks of `h`, `max_step`, `x` and `tau` and not for
/// `h = 0`). The same bits and the same errors as `integrate(p, x, tau, h, max_step)`; a model
/// builds `k` once per parameter change instead of once per step.
#[inline]
pub fn integrate_with_coefficients(
    k: &Result<Coefficients, DynamicsError>,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    let y0 = [x[0], x[1], x[2], x[3]];
    let tau = [tau[0], tau[1]];
    let Some((n, dt)) = plan(&y0, &tau, h, max_step)? else {
        return Ok(*x);
    };
    let k = k.as_ref().map_err(|e| *e)?;
    take_steps(y0, n, |y| rk6_step(k, y, &tau, dt))
}

/// [`integrate`] with another method (for the comparisons of the tests and benchmarks): the
/// same checks and right-hand side, the stages from the tableau at run time. With [`RK6`] it
/// gives the same bits as [`integrate`].
#[inline(always)]
pub fn integrate_with(
    method: &Tableau,
    p: &ScaraParams,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    let y0 = [x[0], x[1], x[2], x[3]];
    let tau = [tau[0], tau[1]];
    let Some((n, dt)) = plan(&y0, &tau, h, max_step)? else {
        return Ok(*x);
    };
    let k = Coefficients::checked(p)?;
    take_steps(y0, n, |y| rk_step(method, &k, y, &tau, dt))
}
