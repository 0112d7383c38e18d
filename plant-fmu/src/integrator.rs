//! Fixed-step integration of the SCARA equations over one communication step.
//!
//! The torques are held constant over `[t, t + h]`, as a co-simulation master delivers them,
//! so the right-hand side is autonomous and smooth inside the step. The step is split into
//! `n = substeps(h, max_step)` equal sub-steps of `h / n`, each taken with the classic
//! fourth-order Runge-Kutta method. The integrator calls only [`forward_dynamics`].

use nalgebra::{SVector, Vector2};

use crate::dynamics::{DynamicsError, ScaraParams, forward_dynamics};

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

/// The time derivative `[ω1, ω2, θ̈1, θ̈2]` of the state under the torques `tau`.
pub fn derivative(p: &ScaraParams, x: &State, tau: &Vector2<f64>) -> Result<State, DynamicsError> {
    let q = Vector2::new(x[0], x[1]);
    let qd = Vector2::new(x[2], x[3]);
    let qdd = forward_dynamics(p, &q, &qd, tau)?;
    Ok(State::new(qd[0], qd[1], qdd[0], qdd[1]))
}

/// The state at `t + h` from `x` at `t`, the torques `tau` held over `[t, t + h]`.
///
/// Takes [`substeps`]`(h, max_step)` classic RK4 steps of exactly `h / n`. `h = 0` returns `x`.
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
    let half = 0.5 * dt;
    let mut y = *x;
    for _ in 0..n {
        let k1 = derivative(p, &y, tau)?;
        let k2 = derivative(p, &(y + k1 * half), tau)?;
        let k3 = derivative(p, &(y + k2 * half), tau)?;
        let k4 = derivative(p, &(y + k3 * dt), tau)?;
        y += (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0);
        if !y.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite);
        }
    }
    Ok(y)
}
