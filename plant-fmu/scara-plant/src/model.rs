//! The FMI side of the plant: initialization, one communication step, the serialized state.
//! Which variable is which field is declared in [`crate::variables`]. No FMI state, pointers
//! or statuses: `fmi2-export` handles those.

use crate::variables::PLANT;
use fmi2_export::{
    CoSimModel, EventUpdate, ModelError, ModelExchange, Severity, StateFormatError, StateReader,
    StateWriter,
};
use model_description::ModelInfo;
use nalgebra::Vector2;

use crate::dynamics::{Coefficients, ScaraParams, tip_position};
use crate::integrator::{MAX_SUBSTEPS, State, integrate_with_coefficients, rhs};
use crate::stamp::StampedTorque;

/// The `ScaraPlant` FMU model.
///
/// `Default` is neutral (zeros, `false`, Table 2 for the parameters): the export layer
/// applies the start values of the variable table over it, the single source of truth
/// (`fmi2_export::at_start` gives the plant as instantiated).
#[derive(Debug, Clone, Default)]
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
    /// (`exit_initialization`, `read_state`; `None` before, or if the check fails): the
    /// parameters are `variability="fixed"`, so they cannot change while the plant steps,
    /// and `do_step` does not rebuild them.
    coefficients: Option<Coefficients>,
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

    /// The time derivative `[ω1, ω2, θ̈1, θ̈2]` of the current state under the torques set
    /// (Model Exchange; the right-hand side the Co-Simulation step integrates,
    /// [`crate::integrator::rhs`]). The coefficients are the ones fixed at initialization, or
    /// before it those of the current parameters (unchecked: a parameter set that is not
    /// positive definite gives non-finite values, which `fmi2GetDerivatives` refuses).
    pub fn derivative(&self) -> [f64; 4] {
        let k = self
            .coefficients
            .unwrap_or_else(|| Coefficients::of(&self.params));
        let x = self.current();
        rhs(
            &k,
            &[x[0], x[1], x[2], x[3]],
            &[self.given.tau[0], self.given.tau[1]],
        )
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
        // Each parameter is within its row's range (finite, >= 0: checked by the export
        // layer on every Set); what is left is the physics: J0 positive definite.
        let k = Coefficients::checked(&self.params)
            .map_err(|e| ModelError::Error(format!("parameters rejected: {e}")))?;
        self.coefficients = Some(k);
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
        // Built when the parameters became fixed; else (a restored state that was not
        // initialized) the check's verdict on the parameters, as at that restore.
        let k = match self.coefficients {
            Some(k) => Ok(k),
            None => Coefficients::checked(&self.params),
        };
        let (tau, early) = self.previous.for_step(&self.given, t, h);
        match integrate_with_coefficients(&k, &self.x, &tau, h, self.max_step) {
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
        self.write_own_state(w);
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        // The parameters, start values, max_step, torques and their stamp are restored (and
        // checked as `fmi2SetReal` checks them) by the export layer; the state `x` and the
        // torques of the last step are the plant's own and only need to be finite.
        self.read_own_state(r)?;
        let k = Coefficients::checked(&self.params);
        if self.initialized {
            k.map_err(|e| StateFormatError(format!("parameters: {e}")))?;
        }
        self.coefficients = k.ok();
        Ok(())
    }
}

/// Model Exchange: the importer integrates `x = [θ1, θ2, ω1, ω2]` with `der(x) =`
/// [`ScaraPlant::derivative`], the torques `tau1`, `tau2` entering directly (`tau_time` and
/// `max_step` play no part). The plant has no events.
impl ModelExchange for ScaraPlant {
    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.current().as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        // Continuous-Time Mode only, so after initialization: `x` is the state.
        self.x.as_mut_slice().copy_from_slice(x);
    }

    fn derivatives(&mut self, _t: f64, dx: &mut [f64]) {
        dx.copy_from_slice(&self.derivative());
    }

    fn new_discrete_states(&mut self, _t: f64) -> Result<EventUpdate, ModelError> {
        Ok(EventUpdate::default())
    }
}

// The plant's own state, in serialized order (the parameters, start values, max_step,
// torques and their stamp are the variable table's, written by the export layer): the state
// `x` and the torques of the last step only need to be finite.
fmi2_export::model_state! {
    ScaraPlant |m| {
        finite "theta1" => m.x[0];
        finite "theta2" => m.x[1];
        finite "omega1" => m.x[2];
        finite "omega2" => m.x[3];
        finite "previous tau1" => m.previous.tau[0];
        finite "previous tau2" => m.previous.tau[1];
        finite "previous tau_time" => m.previous.time;
        finite "first early torques" => m.early_at;
        bool "early torques seen" => m.early_seen;
        bool "early torques note" => m.early_note;
        bool "initialized" => m.initialized;
    }
}
