//! The FMI side of the plant: initialization, one communication step, the serialized state.
//! Which variable is which field is declared in [`crate::variables`]. No FMI state, pointers
//! or statuses: `fmi2-export` handles those.

use crate::variables::PLANT;
use fmi2_export::{CoSimModel, ModelError, Severity, StateFormatError, StateReader, StateWriter};
use model_description::ModelInfo;
use nalgebra::Vector2;

use crate::dynamics::{Coefficients, DynamicsError, ScaraParams, tip_position};
use crate::integrator::{MAX_SUBSTEPS, State, integrate_with_coefficients};
use crate::stamp::StampedTorque;

/// The `ScaraPlant` FMU model.
#[derive(Debug, Clone)]
pub struct ScaraPlant {
    pub(crate) params: ScaraParams,
    /// `[theta1_start, theta2_start, omega1_start, omega2_start]`.
    pub(crate) start: State,
    /// Largest internal integrator step (s).
    pub(crate) max_step: f64,
    /// The torques `[tau1, tau2]` (N·m) and their time stamp `tau_time` (s) as set: the
    /// inputs.
    pub(crate) given: StampedTorque,
    /// What was given at the last step (at `fmi2ExitInitializationMode`: what was set so far),
    /// held over the next step instead if the stamps say the torques come one step early
    /// ([`crate::stamp`]).
    previous: StampedTorque,
    /// Whether the held-over torques were used (for the one message that says so), and that
    /// message not yet logged.
    early_seen: bool,
    early_note: bool,
    /// The start of the first step that held the torques given before (s).
    early_at: f64,
    /// The current state `[θ1, θ2, ω1, ω2]`; meaningful once initialized.
    x: State,
    initialized: bool,
    /// [`Coefficients::checked`] of `params`, built when the parameters become fixed
    /// (`exit_initialization`, `read_state`): the parameters are `variability="fixed"`, so
    /// they cannot change while the plant steps, and `do_step` does not rebuild them.
    coefficients: Result<Coefficients, DynamicsError>,
}

impl Default for ScaraPlant {
    /// An empty plant (all zero): the export layer applies the start values of the variable
    /// table over it, which are the single source of truth (`fmi2_export::at_start` gives
    /// the plant as instantiated).
    fn default() -> Self {
        ScaraPlant {
            params: ScaraParams {
                m1: 0.0,
                m2: 0.0,
                l1: 0.0,
                l2: 0.0,
                f1: 0.0,
                f2: 0.0,
                h1: 0.0,
                h2: 0.0,
            },
            start: State::zeros(),
            max_step: 0.0,
            given: StampedTorque {
                tau: Vector2::zeros(),
                time: 0.0,
            },
            previous: StampedTorque {
                tau: Vector2::zeros(),
                time: 0.0,
            },
            early_seen: false,
            early_note: false,
            early_at: 0.0,
            x: State::zeros(),
            initialized: false,
            coefficients: Err(DynamicsError::NotPositiveDefinite),
        }
    }
}

impl ScaraPlant {
    /// The state the outputs show: the integrated one, or before initialization the one the
    /// start parameters describe (outputs are `initial="calculated"` from them).
    pub(crate) fn current(&self) -> &State {
        if self.initialized {
            &self.x
        } else {
            &self.start
        }
    }

    /// The arm-tip position `[x, y]` (m) of the current state.
    pub(crate) fn tip(&self) -> Vector2<f64> {
        let x = self.current();
        tip_position(&self.params, &Vector2::new(x[0], x[1]))
    }
}

impl CoSimModel for ScaraPlant {
    const INFO: &'static ModelInfo = &PLANT;

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.params
            .validate()
            .map_err(|e| ModelError::Error(format!("parameters rejected: {e}")))?;
        self.coefficients = Coefficients::checked(&self.params);
        self.x = self.start;
        self.previous = self.given;
        self.early_seen = false;
        self.early_note = false;
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        if h / self.max_step > f64::from(MAX_SUBSTEPS) {
            return Err(ModelError::Error(format!(
                "communicationStepSize = {h} would need more than {MAX_SUBSTEPS} sub-steps \
                 of max_step = {}; use shorter communication steps or a larger max_step",
                self.max_step
            )));
        }
        let (tau, early) = self.previous.for_step(&self.given, t, h);
        match integrate_with_coefficients(&self.coefficients, &self.x, &tau, h, self.max_step) {
            Ok(next) => {
                self.x = next;
                self.previous = self.given;
                if early && !self.early_seen {
                    self.early_seen = true;
                    self.early_note = true;
                    self.early_at = t;
                }
                Ok(())
            }
            Err(e) => Err(ModelError::Discard(format!(
                "{e} (tau1 = {:?}, tau2 = {:?}, state before the step theta1 = {:?}, theta2 = {:?}, \
                 omega1 = {:?}, omega2 = {:?})",
                tau[0], tau[1], self.x[0], self.x[1], self.x[2], self.x[3]
            ))),
        }
    }

    fn has_messages(&self) -> bool {
        self.early_note
    }

    fn take_messages(&mut self, log: &mut dyn FnMut(Severity, std::fmt::Arguments<'_>)) {
        if std::mem::take(&mut self.early_note) {
            log(
                Severity::Info,
                format_args!(
                    "the torques set before the step from t = {:?} are stamped with its end \
                     (tau_time = t + h): the master steps the controller before the plant; the \
                     plant holds over each step the torques stamped with its start, given one \
                     step before",
                    self.early_at
                ),
            );
        }
    }

    fn write_state(&self, w: &mut StateWriter) {
        for v in self.x.iter() {
            w.f64(*v);
        }
        for v in [
            self.previous.tau[0],
            self.previous.tau[1],
            self.previous.time,
            self.early_at,
        ] {
            w.f64(v);
        }
        w.bool(self.early_seen);
        w.bool(self.early_note);
        w.bool(self.initialized);
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        // The parameters, start values, max_step, torques and their stamp are restored (and
        // checked as `fmi2SetReal` checks them) by the export layer; the state `x` and the
        // torques of the last step are the plant's own and only need to be finite.
        let mut f = |what: &str| r.finite_f64(what);
        self.x = State::new(f("theta1")?, f("theta2")?, f("omega1")?, f("omega2")?);
        let tau = Vector2::new(f("previous tau1")?, f("previous tau2")?);
        self.previous = StampedTorque {
            tau,
            time: f("previous tau_time")?,
        };
        self.early_at = f("first early torques")?;
        self.early_seen = r.bool("early torques seen")?;
        self.early_note = r.bool("early torques note")?;
        self.initialized = r.bool("initialized")?;
        self.coefficients = Coefficients::checked(&self.params);
        if self.initialized {
            self.params
                .validate()
                .map_err(|e| StateFormatError(format!("parameters: {e}")))?;
        }
        Ok(())
    }
}
