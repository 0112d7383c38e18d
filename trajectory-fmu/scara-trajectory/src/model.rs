//! The FMI side of the trajectory: initialization (checks the path once), one communication
//! step (the closed forms at the new time), the serialized state. Which variable is which
//! field is declared in [`crate::variables`]. No FMI state, pointers or statuses:
//! `fmi2-export` handles those.

use fmi2_export::{CoSimModel, ModelError, StateFormatError, StateReader, StateWriter};
use model_description::ModelInfo;

use crate::path::{Reference, Spec, Trajectory, tip};
use crate::variables::TRAJECTORY;

/// The `ScaraTrajectory` FMU model. Its only state is the time `t`; everything else is
/// derived from the parameters (`Trajectory::new`) and re-derived when a state is restored.
#[derive(Debug, Clone)]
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

impl Default for ScaraTrajectory {
    /// An empty model (all zero): the export layer applies the start values of the variable
    /// table over it, which are the single source of truth (`fmi2_export::at_start`).
    fn default() -> Self {
        ScaraTrajectory {
            spec: Spec {
                path: 0,
                elbow: 0,
                l: [0.0; 2],
                theta_start: [0.0; 2],
                end: [0.0; 2],
                t_start: 0.0,
                duration: 0.0,
                center: [0.0; 2],
                period: 0.0,
                turns: 0.0,
                margin: 0.0,
            },
            t: 0.0,
            traj: None,
            out: Reference {
                theta: [0.0; 2],
                omega: [0.0; 2],
                p: [0.0; 2],
            },
        }
    }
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
        w.f64(self.t);
        w.bool(self.traj.is_some());
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        // The parameters have been restored by the export layer through the checks of
        // `fmi2SetReal`/`fmi2SetInteger` (finite, min/max of the variable table); the time
        // must be finite, and an initialized state re-derives (and so re-checks) the
        // trajectory exactly as fmi2ExitInitializationMode does.
        let t = r.finite_f64("time")?;
        let initialized = r.bool("initialized")?;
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
