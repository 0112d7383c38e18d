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
//! the benchmarks). The integrator calls only [`Coefficients::acceleration`].

use nalgebra::{SVector, Vector2};

use crate::dynamics::{Coefficients, DynamicsError, ScaraParams};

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

/// The time derivative `[ω1, ω2, θ̈1, θ̈2]` of the state `x` under the torques `tau`, with
/// the coefficients `k` of eq. (16) computed once per step.
#[inline(always)]
fn rhs(k: &Coefficients, x: &State, tau: &Vector2<f64>) -> Result<State, DynamicsError> {
    let q = Vector2::new(x[0], x[1]);
    let qd = Vector2::new(x[2], x[3]);
    let qdd = k.acceleration(&q, &qd, tau)?;
    Ok(State::new(qd[0], qd[1], qdd[0], qdd[1]))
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

/// One step of length `dt` from `y` with `method`.
#[inline(always)]
fn rk_step(
    method: &Tableau,
    k: &Coefficients,
    y: &State,
    tau: &Vector2<f64>,
    dt: f64,
) -> Result<State, DynamicsError> {
    let mut stages = [State::zeros(); MAX_STAGES];
    stages[0] = rhs(k, y, tau)?;
    for (s, row) in method.a.iter().enumerate() {
        let mut ys = *y;
        for &(j, a) in row.iter() {
            ys += stages[j] * (a * dt);
        }
        stages[s + 1] = rhs(k, &ys, tau)?;
    }
    let mut increment = State::zeros();
    for &(i, b) in method.b.iter() {
        increment += stages[i] * b;
    }
    Ok(y + increment * dt)
}

/// The state at `t + h` from `x` at `t`, the torques `tau` held over `[t, t + h]`.
///
/// Takes [`substeps`]`(h, max_step)` [`RK6`] steps of exactly `h / n`. `h = 0` returns `x`.
/// Errors: [`DynamicsError::InvalidParameter`] if `h` is negative or not finite or `max_step`
/// is not positive and finite; [`DynamicsError::NonFinite`] if any stage or the result is not
/// finite; [`DynamicsError::NotPositiveDefinite`] if `J0` is not positive definite at a stage.
pub fn integrate(
    p: &ScaraParams,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    integrate_with(&RK6, p, x, tau, h, max_step)
}

/// [`integrate`] with another method (for the comparisons of the tests and benchmarks).
#[inline(always)]
pub fn integrate_with(
    method: &Tableau,
    p: &ScaraParams,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    if !(h.is_finite() && h >= 0.0) {
        return Err(DynamicsError::InvalidParameter("h must be finite and >= 0"));
    }
    if !(max_step.is_finite() && max_step > 0.0) {
        return Err(DynamicsError::InvalidParameter(
            "max_step must be finite and > 0",
        ));
    }
    if !(x.iter().all(|v| v.is_finite()) && tau.iter().all(|v| v.is_finite())) {
        return Err(DynamicsError::NonFinite);
    }
    if h == 0.0 {
        return Ok(*x);
    }
    let n = substeps(h, max_step);
    let dt = h / f64::from(n);
    let k = Coefficients::of(p);
    let mut y = *x;
    for _ in 0..n {
        y = rk_step(method, &k, &y, tau, dt)?;
        if !y.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite);
        }
    }
    Ok(y)
}
