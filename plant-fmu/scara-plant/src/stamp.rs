//! The torques' time stamp: which torque the plant holds over a step when the master hands
//! over the controller's torques with the communication point they belong to.
//!
//! `ScaraController.tau_time` is the point `t_j` whose torques `tau1, tau2` it outputs (the
//! start of the step over which they are to be held); connected to the plant's `tau_time`, it
//! travels with the torques. Most masters set the torques of `t_k` before they step the plant
//! from `t_k` (Gauss-Seidel, Jacobi, and a sequential master that steps the plant first): the
//! stamp is the step's start, and the plant holds what it was just given. A sequential
//! ("staggered") master that steps the **controller first** reads its torques after the
//! controller's step, stamped `t_{k+1}`, and sets them before it steps the plant over
//! `[t_k, t_{k+1}]`: the torques of the step's end, one step early. Without the stamp, no FMU can
//! tell this order from the plant-first one (the plant is time-invariant, so the two runs are the
//! same loop with the plant's clock shifted by one step: `controller-fmu/README.md`). With it the
//! plant holds, over `[t, t + h]`, the torques stamped `t`, the ones it was given one step
//! before, and keeps the new ones for the next step:
//!
//! ```text
//! stamp(just set) = t + h  and  stamp(held) = t   →  hold the held torques (stamped t)
//! anything else (no stamp: the start value 0)     →  hold the torques just set
//! ```
//!
//! Both stamps must match, so a constant value (an unconnected input) never selects the
//! held torques. Times compare within the export layer's tolerance of communication points.

use fmi2_export::exports::same_time;
use nalgebra::Vector2;

/// The torques the plant was given at the last step, with their stamp (`Default`: zero
/// torques stamped 0 s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StampedTorque {
    /// `[tau1, tau2]` (N·m).
    pub tau: Vector2<f64>,
    /// Their `tau_time` (s).
    pub time: f64,
}

impl StampedTorque {
    /// The torque to hold over `[t, t + h]` when `given` was just set, and whether it is the
    /// one given at the previous step (the stamps say the new one is early). `self` is what
    /// was given at the previous step; the caller keeps `given` for the next one.
    pub fn for_step(&self, given: &StampedTorque, t: f64, h: f64) -> (Vector2<f64>, bool) {
        if same_time(given.time, t + h) && same_time(self.time, t) {
            (self.tau, true)
        } else {
            (given.tau, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(tau: f64, time: f64) -> StampedTorque {
        StampedTorque {
            tau: Vector2::new(tau, -tau),
            time,
        }
    }

    #[test]
    fn a_torque_of_the_steps_end_waits_one_step() {
        let h = 1e-3;
        // Stamps of the step's start: the torque just set.
        assert_eq!(
            st(1.0, 0.0).for_step(&st(2.0, h), h, h),
            (st(2.0, 0.0).tau, false)
        );
        // Stamped one step ahead, after one stamped at the step's start: the earlier one.
        assert_eq!(
            st(1.0, h).for_step(&st(2.0, 2.0 * h), h, h),
            (st(1.0, 0.0).tau, true)
        );
        // A master that computes t = k h rather than summing: within the tolerance.
        let t = 0.1 + 0.2;
        assert!(st(1.0, 0.3).for_step(&st(2.0, 0.3 + h), t, h).1);
    }

    #[test]
    fn an_unconnected_stamp_never_delays() {
        // The start value stays 0 in both: it cannot be both t and t + h.
        for t in [0.0, 0.5, -1e-3] {
            assert!(!st(1.0, 0.0).for_step(&st(2.0, 0.0), t, 1e-3).1, "t = {t}");
        }
        // A stamp of the step's end after one that is not of its start: no delay either.
        assert!(!st(1.0, 0.7).for_step(&st(2.0, 0.501), 0.5, 1e-3).1);
    }
}
