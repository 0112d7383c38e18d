//! The reference and the reference filter `f_ri(s) = 1/(T_ri s + 1)` (paper eqs 38-40).
//!
//! The filter's output is evaluated at the communication points and held over the step like
//! the measurement (`docs/design/paper-notes.md` item 20):
//! - internal step (0 before `t_s`, `r1` from `t_s` on): the filter output is known in closed
//!   form, `r_f(t) = r1 (1 − e^{−(t − t_s)/T})` for `t ≥ t_s`, 0 before;
//! - external input `r_in` (held over each step by the master): exact discretisation,
//!   `r_f(t + h) = e^{−h/T} r_f(t) + (1 − e^{−h/T}) r_in(t)`, starting at `r_f(t0) = r_in(t0)`.
//!
//! `T = 0` means no filter: `r_f = r`.

/// Communication points within this relative tolerance of the step time count as at or after
/// it (the same tolerance as the FMI layer's time checks).
const TIME_TOLERANCE: f64 = 1e-9;

/// The internal step reference of one joint: `r(t) = 0` before `t_s`, `r1` from `t_s` on.
pub fn step(t: f64, t_s: f64, r1: f64) -> f64 {
    if t >= t_s - TIME_TOLERANCE * t_s.abs().max(1.0) {
        r1
    } else {
        0.0
    }
}

/// The filtered internal step at `t` for time constant `tr` (≥ 0).
pub fn filtered_step(t: f64, t_s: f64, r1: f64, tr: f64) -> f64 {
    if tr == 0.0 {
        return step(t, t_s, r1);
    }
    if tr > 0.0 {
        return filtered_step_positive(t, t_s, r1, tr);
    }
    let s = t - t_s;
    if s <= 0.0 {
        0.0
    } else {
        r1 * -(-s / tr).exp_m1()
    }
}

/// [`filtered_step`] for a time constant `tr > 0` (the caller's guarantee), with the same
/// bits: `tr == 0` and the sign of `tr` are not tested again.
#[inline(always)]
pub fn filtered_step_positive(t: f64, t_s: f64, r1: f64, tr: f64) -> f64 {
    let s = t - t_s;
    if s <= 0.0 {
        0.0
    } else if r1 == 0.0 {
        // A joint that does not step: skip the exponential. Same bits as the product below,
        // whose factor `1 − e^{−s/T}` is in [0, 1] for T > 0.
        r1
    } else {
        r1 * -(-s / tr).exp_m1()
    }
}

/// One exact step of the filter for an input held over `h`: the new filter output.
pub fn filter_step(r_f: f64, r_in: f64, h: f64, tr: f64) -> f64 {
    FilterStep::new(h, tr).apply(r_f, r_in)
}

/// [`filter_step`] for one step size `h`, with its exponential computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterStep {
    /// `e^{−h/T} − 1` (in [−1, 0] for T > 0), or `None` for `T = 0` (no filter).
    decay_m1: Option<f64>,
}

impl FilterStep {
    /// The step of `h` seconds (> 0) of the filter with time constant `tr` (≥ 0).
    pub fn new(h: f64, tr: f64) -> FilterStep {
        // expm1 for accuracy at small h/T.
        FilterStep {
            decay_m1: (tr != 0.0).then(|| (-h / tr).exp_m1()),
        }
    }

    /// The filter output one step later, for the output `r_f` now and the input `r_in`
    /// held over the step: `r_f + (1 − e^{−h/T}) (r_in − r_f)`, flushed of subnormal numbers
    /// (an output decaying towards a zero input: `scara_robot::flush_subnormal`, an effect
    /// below 2.3e-308 rad).
    #[inline]
    pub fn apply(&self, r_f: f64, r_in: f64) -> f64 {
        match self.decay_m1 {
            Some(decay_m1) => scara_robot::flush_subnormal(r_f - decay_m1 * (r_in - r_f)),
            None => r_in,
        }
    }
}
