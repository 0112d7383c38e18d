//! The FMI side of the plant: value references ↔ fields, initialization, one
//! communication step. No FMI state, pointers or statuses: `fmi2-export` handles those.

use crate::variables::{DEFAULT_MAX_STEP, PLANT, vr};
use fmi2_export::fmu_state;
use fmi2_export::{CoSimModel, ModelError, StateFormatError, StateReader, StateWriter};
use model_description::ModelInfo;
use nalgebra::Vector2;

use crate::dynamics::{ScaraParams, tip_position};
use crate::integrator::{MAX_SUBSTEPS, State, integrate};

/// The `ScaraPlant` FMU model.
#[derive(Debug, Clone)]
pub struct ScaraPlant {
    params: ScaraParams,
    /// `[theta1_start, theta2_start, omega1_start, omega2_start]`.
    start: State,
    /// Largest internal integrator step [s].
    max_step: f64,
    /// The torques `[tau1, tau2]` [N·m], held over each step.
    tau: Vector2<f64>,
    /// The current state `[θ1, θ2, ω1, ω2]`; meaningful once initialized.
    x: State,
    initialized: bool,
}

impl Default for ScaraPlant {
    /// Table 2 parameters at rest; the export layer then applies the start values of the
    /// variable table, which are the single source of truth.
    fn default() -> Self {
        ScaraPlant {
            params: ScaraParams::default(),
            start: State::zeros(),
            max_step: DEFAULT_MAX_STEP,
            tau: Vector2::zeros(),
            x: State::zeros(),
            initialized: false,
        }
    }
}

impl ScaraPlant {
    /// The state the outputs show: the integrated one, or before initialization the one the
    /// start parameters describe (outputs are `initial="calculated"` from them).
    fn current(&self) -> &State {
        if self.initialized {
            &self.x
        } else {
            &self.start
        }
    }

    fn param_mut(&mut self, r: u32) -> Option<&mut f64> {
        let p = &mut self.params;
        Some(match r {
            vr::M1 => &mut p.m1,
            vr::M2 => &mut p.m2,
            vr::L1 => &mut p.l1,
            vr::L2 => &mut p.l2,
            vr::F1 => &mut p.f1,
            vr::F2 => &mut p.f2,
            vr::H1 => &mut p.h1,
            vr::H2 => &mut p.h2,
            vr::THETA1_START => &mut self.start[0],
            vr::THETA2_START => &mut self.start[1],
            vr::OMEGA1_START => &mut self.start[2],
            vr::OMEGA2_START => &mut self.start[3],
            vr::MAX_STEP => &mut self.max_step,
            vr::TAU1 => &mut self.tau[0],
            vr::TAU2 => &mut self.tau[1],
            _ => return None,
        })
    }
}

impl CoSimModel for ScaraPlant {
    const INFO: &'static ModelInfo = &PLANT;

    fn get_real(&mut self, r: u32) -> Option<f64> {
        let x = *self.current();
        Some(match r {
            vr::THETA1 => x[0],
            vr::THETA2 => x[1],
            vr::OMEGA1 => x[2],
            vr::OMEGA2 => x[3],
            vr::X => tip_position(&self.params, &Vector2::new(x[0], x[1]))[0],
            vr::Y => tip_position(&self.params, &Vector2::new(x[0], x[1]))[1],
            _ => *self.param_mut(r)?,
        })
    }

    fn set_real(&mut self, r: u32, value: f64) -> Option<()> {
        *self.param_mut(r)? = value;
        Some(())
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        self.params
            .validate()
            .map_err(|e| ModelError::Error(format!("parameters rejected: {e}")))?;
        self.x = self.start;
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        if h / self.max_step > f64::from(MAX_SUBSTEPS) {
            return Err(ModelError::Error(format!(
                "communicationStepSize = {h} would need more than {MAX_SUBSTEPS} sub-steps \
                 of max_step = {}; use shorter communication steps or a larger max_step",
                self.max_step
            )));
        }
        match integrate(&self.params, &self.x, &self.tau, h, self.max_step) {
            Ok(next) => {
                self.x = next;
                Ok(())
            }
            Err(e) => Err(ModelError::Discard(format!(
                "{e} (tau1 = {:?}, tau2 = {:?}, state before the step theta1 = {:?}, theta2 = {:?}, \
                 omega1 = {:?}, omega2 = {:?})",
                self.tau[0], self.tau[1], self.x[0], self.x[1], self.x[2], self.x[3]
            ))),
        }
    }

    fn write_state(&self, w: &mut StateWriter) {
        let p = &self.params;
        for v in [
            p.m1,
            p.m2,
            p.l1,
            p.l2,
            p.f1,
            p.f2,
            p.h1,
            p.h2,
            self.max_step,
        ] {
            w.f64(v);
        }
        for v in self
            .start
            .iter()
            .chain(self.tau.iter())
            .chain(self.x.iter())
        {
            w.f64(*v);
        }
        w.bool(self.initialized);
    }

    fn read_state(r: &mut StateReader<'_>) -> Result<Self, StateFormatError> {
        let mut f = |what: &str| r.finite_f64(what);
        let params = ScaraParams {
            m1: f("m1")?,
            m2: f("m2")?,
            l1: f("l1")?,
            l2: f("l2")?,
            f1: f("f1")?,
            f2: f("f2")?,
            h1: f("h1")?,
            h2: f("h2")?,
        };
        let max_step = f("max_step")?;
        let start = State::new(
            f("theta1_start")?,
            f("theta2_start")?,
            f("omega1_start")?,
            f("omega2_start")?,
        );
        let tau = Vector2::new(f("tau1")?, f("tau2")?);
        let x = State::new(f("theta1")?, f("theta2")?, f("omega1")?, f("omega2")?);
        let initialized = r.bool("initialized")?;
        let mut plant = ScaraPlant {
            params,
            start,
            max_step,
            tau,
            x,
            initialized,
        };
        // Every parameter and input through the checks of `fmi2SetReal` (finite, min/max of
        // the variable table: `m1 >= 0`, `1e-9 <= max_step <= 1`, …); the state `x` is the
        // plant's own and only needs to be finite (checked above).
        fmu_state::check_restored(&mut plant)?;
        if initialized {
            plant
                .params
                .validate()
                .map_err(|e| StateFormatError(format!("parameters: {e}")))?;
        }
        Ok(plant)
    }
}
