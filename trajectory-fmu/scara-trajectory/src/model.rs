//! The FMI side of the trajectory: initialization (checks the path once), one communication
//! step (the closed forms at the new time), the serialized state. Which variable is which
//! field is declared in [`crate::variables`]. No FMI state, pointers or statuses:
//! `fmi2-export` handles those.

use fmi2_export::exports::time_tolerance;
use fmi2_export::{
    CoSimModel, EventUpdate, ModelError, ModelExchange, StateFormatError, StateReader, StateWriter,
};
use model_description::ModelInfo;

use crate::path::{Reference, Spec, Trajectory, tip};
use crate::variables::TRAJECTORY;

/// The `ScaraTrajectory` FMU model. Its only state is the time `t`; everything else is
/// derived from the parameters (`Trajectory::new`) and re-derived when a state is restored.
///
/// `Default` is neutral (zeros, no trajectory): the export layer applies the start values of
/// the variable table over it, the single source of truth (`fmi2_export::at_start`).
#[derive(Debug, Clone, Default)]
pub struct ScaraTrajectory {
    /// The parameters.
    pub(crate) spec: Spec,
    /// The current communication point (s).
    t: f64,
    /// The checked trajectory, once initialized.
    traj: Option<Trajectory>,
    /// The reference at `t`, once initialized.
    out: Reference,
}

impl ScaraTrajectory {
    /// What the outputs show: the reference at `t`, or before initialization the start pose
    /// at rest (outputs are `initial="calculated"` from the start parameters).
    pub(crate) fn current(&self) -> Reference {
        if self.traj.is_some() {
            self.out
        } else {
            Reference {
                theta: self.spec.theta_start,
                omega: [0.0, 0.0],
                p: tip(self.spec.l, self.spec.theta_start),
            }
        }
    }

    /// The current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The checked trajectory, once initialized.
    pub fn trajectory(&self) -> Option<&Trajectory> {
        self.traj.as_ref()
    }
}

impl Spec {
    /// Every value of the spec against the rules `fmi2SetReal`/`fmi2SetInteger` apply to it,
    /// by the same function (`fmi2_export::exports::check_settable_values`: finite, the
    /// variable table's `min`/`max`, strict where declared): what [`Trajectory::new`] relies
    /// on, for a spec built by hand. `Err` names the variable and the rule.
    pub fn check_values(&self) -> Result<(), String> {
        let mut m = ScaraTrajectory {
            spec: *self,
            ..ScaraTrajectory::default()
        };
        fmi2_export::exports::check_settable_values(&mut m)
    }
}

impl CoSimModel for ScaraTrajectory {
    const INFO: &'static ModelInfo = &TRAJECTORY;

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        let traj = Trajectory::new(&self.spec)
            .map_err(|e| ModelError::Error(format!("parameters rejected: {e}")))?;
        let out = traj.at(start_time);
        if !out.is_finite() {
            return Err(ModelError::Error(format!(
                "parameters rejected: the reference at the start time {start_time} s is not \
                 finite ({out:?})"
            )));
        }
        self.traj = Some(traj);
        self.t = start_time;
        self.out = out;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        let Some(traj) = &self.traj else {
            return Err(ModelError::Error("not initialized".to_string()));
        };
        // The step ends at the master's t + h (the closed forms need no history).
        let t_next = t + h;
        let out = traj.at(t_next);
        if !out.is_finite() {
            return Err(ModelError::Discard(format!(
                "the reference at t = {t_next} s is not finite ({out:?}): the time law is too \
                 fast for the representable range (duration, period)"
            )));
        }
        self.t = t_next;
        self.out = out;
        Ok(())
    }

    fn write_state(&self, w: &mut StateWriter) {
        Saved {
            t: self.t,
            initialized: self.traj.is_some(),
        }
        .write_own_state(w);
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        // The parameters have been restored by the export layer through the checks of
        // `fmi2SetReal`/`fmi2SetInteger` (finite, min/max of the variable table); the time
        // must be finite, and an initialized state re-derives (and so re-checks) the
        // trajectory exactly as fmi2ExitInitializationMode does.
        let mut saved = Saved::default();
        saved.read_own_state(r)?;
        let Saved { t, initialized } = saved;
        if initialized {
            let traj = Trajectory::new(&self.spec).map_err(|e| StateFormatError(format!("{e}")))?;
            let out = traj.at(t);
            if !out.is_finite() {
                return Err(StateFormatError(format!(
                    "the reference at t = {t} s is not finite"
                )));
            }
            self.traj = Some(traj);
            self.out = out;
        } else {
            self.traj = None;
        }
        self.t = t;
        Ok(())
    }
}

/// Model Exchange: no states; the outputs are the closed forms at the time of `fmi2SetTime`,
/// continuous in time. The time events are where the motion starts (`t_start`) and stops
/// (its end, [`Trajectory::t_end`]): there the time law changes its piece.
impl ModelExchange for ScaraTrajectory {
    fn continuous_states(&self, _x: &mut [f64]) {}

    fn set_continuous_states(&mut self, _x: &[f64]) {}

    fn derivatives(&mut self, _t: f64, _dx: &mut [f64]) {}

    fn set_time(&mut self, t: f64) -> Result<(), ModelError> {
        let Some(traj) = &self.traj else {
            return Err(ModelError::Error("not initialized".to_string()));
        };
        let out = traj.at(t);
        if !out.is_finite() {
            return Err(ModelError::Error(format!(
                "the reference at t = {t} s is not finite ({out:?}): the time law is too fast \
                 for the representable range (duration, period)"
            )));
        }
        self.t = t;
        self.out = out;
        Ok(())
    }

    fn new_discrete_states(&mut self, t: f64) -> Result<EventUpdate, ModelError> {
        let Some(traj) = &self.traj else {
            return Err(ModelError::Error("not initialized".to_string()));
        };
        let later = |e: f64| e > t + time_tolerance(t);
        let next = [traj.t_start(), traj.t_end()]
            .into_iter()
            .find(|&e| later(e));
        Ok(EventUpdate {
            next_event_time: next,
            ..EventUpdate::default()
        })
    }
}

/// The trajectory's own FMU state (everything else is derived from the parameters): the time
/// and whether the trajectory was built, in the order of the `model_state!` list below.
#[derive(Debug, Default)]
struct Saved {
    /// The current communication point (s).
    t: f64,
    initialized: bool,
}

fmi2_export::model_state! {
    Saved |s| {
        finite "time" => s.t;
        bool "initialized" => s.initialized;
    }
}
