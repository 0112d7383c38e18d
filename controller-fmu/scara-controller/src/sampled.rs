//! Model Exchange: the controller as the sampled-data system it is.
//!
//! The samples are the time events `t_k = t0 + k h` (`h = sample_period`, `t0` the start
//! time) and `step_time`, where the internal reference steps. At a sample `t_k`, in Event
//! Mode, the controller is at its communication point `t_k` exactly as in Co-Simulation: the
//! torques `τ_k = C x_k + D w_k` follow the angles just set (direct feedthrough, solved by the
//! importer's event iteration), with the Gauss-Seidel semantics whatever `master_delay` and
//! `master_algorithm` say (they describe a co-simulation master; an ME importer has none).
//! When the event iteration ends (`fmi2EnterContinuousTimeMode`) the outputs are held —
//! `τ_k`, `tau_time = t_k`, the filtered references and the internal model's outputs — and
//! the discrete state takes its step to the next sample, `x_{k+1} = Φ x_k + Γ w_k`
//! (the Co-Simulation step over `[t_k, t_{k+1}]`, the same code). Between samples the
//! outputs are piecewise constant; at the next sample the hold is released and the point is
//! `t_{k+1}`. An event at another time (another FMU's) changes nothing: the hold stays.
//!
//! So an ME importer that integrates the plant between these events computes the same
//! sampled-data closed loop as a Gauss-Seidel co-simulation at `h`, up to its integration
//! tolerance.

use fmi2_export::exports::{same_time, time_tolerance};
use fmi2_export::{EventUpdate, ModelError, ModelExchange};

use crate::lti::NW;
use crate::model::ScaraController;

/// The outputs held between two samples: what the reads returned at the sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Held {
    /// `[τ1, τ2]` (N·m).
    pub(crate) tau: [f64; 2],
    /// `tau_time`: the sample the torques belong to (s).
    pub(crate) tau_time: f64,
    /// The block input `w = [r1, r2, y1, y2]` (rad): the references shown.
    pub(crate) w: [f64; NW],
    /// The internal model's outputs `[ŷ1, ŷ2]` (rad).
    pub(crate) model_output: [f64; 2],
}

impl ScaraController {
    /// The first sample after `t` (s): the next grid point `t0 + k h` later than `t`, or
    /// `step_time` if it comes first (and is not on the grid point itself).
    pub(crate) fn next_sample(&self, t: f64) -> f64 {
        let (t0, h) = (self.t0, self.p.sample_period);
        let tol = time_tolerance(t);
        let mut k = ((t - t0) / h).floor().max(0.0);
        let mut next = t0 + k * h;
        while next <= t + tol {
            k += 1.0;
            next = t0 + k * h;
        }
        let step = self.p.step_time;
        if step > t + tol && step < next - tol {
            step
        } else {
            next
        }
    }

    /// Releases the hold when the importer's time `t` is the sample the model has stepped to:
    /// the point is live again. Its time stays the model's own (`t_k + h`, as after a
    /// Co-Simulation step, which a read at the next point uses too), within the layer's
    /// tolerance of the importer's.
    fn release_at_sample(&mut self, t: f64) {
        if self.held.is_some() && same_time(t, self.t) {
            self.held = None;
        }
    }

    /// The outputs at the current point, as the reads see them.
    fn sample_outputs(&mut self) -> Held {
        Held {
            tau: [self.tau(0), self.tau(1)],
            tau_time: self.tau_time(),
            w: [self.w(0), self.w(1), self.w(2), self.w(3)],
            model_output: [self.model_output(0), self.model_output(1)],
        }
    }
}

/// The refusal of an update at `t`, past the sample at `sample` that no event handled.
fn passed(sample: f64, t: f64) -> ModelError {
    ModelError::Error(format!(
        "the time event at t = {sample:?} (a sample) was passed: t = {t:?}"
    ))
}

impl ModelExchange for ScaraController {
    fn continuous_states(&self, _x: &mut [f64]) {}

    fn set_continuous_states(&mut self, _x: &[f64]) {}

    fn derivatives(&mut self, _t: f64, _dx: &mut [f64]) {}

    fn enter_event_mode(&mut self, t: f64) {
        self.release_at_sample(t);
    }

    fn new_discrete_states(&mut self, t: f64) -> Result<EventUpdate, ModelError> {
        // A sample reached by `fmi2SetTime` within Event Mode counts as reached too.
        self.release_at_sample(t);
        let next = match self.held {
            // Between samples (another FMU's event): the next sample is the point stepped to.
            Some(_) if t < self.t => self.t,
            Some(_) => return Err(passed(self.t, t)),
            None => {
                let next = self.next_sample(self.t);
                if t > next + time_tolerance(next) {
                    return Err(passed(next, t));
                }
                // The time may have moved on within Event Mode (`fmi2SetTime` without
                // Continuous-Time Mode between): the next event is the first sample after it.
                self.next_sample(t.max(self.t))
            }
        };
        Ok(EventUpdate {
            next_event_time: Some(next),
            ..EventUpdate::default()
        })
    }

    fn enter_continuous_time_mode(&mut self, t: f64) -> Result<(), ModelError> {
        if self.held.is_some() {
            return Ok(());
        }
        // The event iteration at the sample has converged: hold what it read, and step the
        // discrete state to the next sample (a full period on the grid uses `h` itself, so
        // the discretisation is the one Co-Simulation at `h` uses). The step starts at the
        // importer's time, as a Co-Simulation step starts at the master's.
        let held = self.sample_outputs();
        let now = t;
        let next = self.next_sample(now);
        let h = self.p.sample_period;
        let dt = if same_time(next - now, h) {
            h
        } else {
            next - now
        };
        self.step_sampled(now, dt)?;
        self.held = Some(held);
        Ok(())
    }
}
