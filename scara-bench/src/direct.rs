//! The coupled loop of [`crate::Coupled`] on the models themselves, without the C ABI: the
//! same Get/Set/DoStep sequence called in Rust on `ScaraPlant` and `ScaraController` (their
//! `CoSimModel` and `VariableAccess`), behind `black_box` as the models are behind the ABI.
//! Timed in alternation with the coupled loop, the difference is the cost of the FMI layer
//! (`scara-bench/benches/abi.rs`, `interleaved`).

use std::hint::black_box;

use fmi2_export::{CoSimModel, VariableAccess, at_start};
use scara_controller::model::ScaraController;
use scara_plant::model::ScaraPlant;
use scara_plant::variables::vr as pvr;

use crate::H;

/// The two models at their defaults, initialized at `t = 0`, and the time of the next step.
#[derive(Debug, Clone)]
pub struct DirectCoupled {
    plant: ScaraPlant,
    controller: ScaraController,
    t: f64,
}

/// `Some` value of a getter of a Real variable, or the error naming it.
fn real(v: Option<f64>, what: &str) -> Result<f64, String> {
    v.ok_or_else(|| format!("{what}: not a Real variable"))
}

/// `Some(())` of a setter of a Real variable, or the error naming it.
fn set(v: Option<()>, what: &str) -> Result<(), String> {
    v.ok_or_else(|| format!("{what}: not a Real input"))
}

impl DirectCoupled {
    /// Both models at their defaults, initialized at `t = 0`.
    pub fn new() -> Result<DirectCoupled, String> {
        let mut plant = at_start::<ScaraPlant>()?;
        let mut controller = at_start::<ScaraController>()?;
        let e = |e: fmi2_export::ModelError| format!("{e:?}");
        plant.enter_initialization(0.0).map_err(e)?;
        controller.enter_initialization(0.0).map_err(e)?;
        plant.exit_initialization(0.0).map_err(e)?;
        controller.exit_initialization(0.0).map_err(e)?;
        Ok(DirectCoupled {
            plant,
            controller,
            t: 0.0,
        })
    }

    /// One communication step: the loop of [`crate::LOOP`] (θ from the plant to the
    /// controller, τ and its time stamp back), both steps, in the order of
    /// [`crate::Coupled::step`]: every source value is read before the destination's values
    /// are set.
    #[inline]
    pub fn step(&mut self) -> Result<(), String> {
        let refs = &*crate::LOOP;
        let (p, c) = (black_box(&mut self.plant), black_box(&mut self.controller));
        let mut v = [0.0; crate::MAX_LINKS];
        let (outputs, inputs) = &refs.plant_to_controller;
        for (x, &vr) in v.iter_mut().zip(outputs) {
            *x = real(p.get_real(vr), "plant output")?;
        }
        for (&x, &vr) in v.iter().zip(inputs) {
            set(c.set_real(vr, x), "controller input")?;
        }
        let (outputs, inputs) = &refs.controller_to_plant;
        for (x, &vr) in v.iter_mut().zip(outputs) {
            *x = real(c.get_real(vr), "controller output")?;
        }
        for (&x, &vr) in v.iter().zip(inputs) {
            set(p.set_real(vr, x), "plant input")?;
        }
        c.do_step(self.t, H).map_err(|e| format!("{e:?}"))?;
        p.do_step(self.t, H).map_err(|e| format!("{e:?}"))?;
        self.t += H;
        Ok(())
    }

    /// Both models as they are now, read only (diagnostics of their own state, such as
    /// `examples/worst_case.rs`; a read through them notes nothing, unlike `get_real`).
    pub fn models(&self) -> (&ScaraPlant, &ScaraController) {
        (&self.plant, &self.controller)
    }

    /// The plant's `[theta1, theta2]` now (rad).
    pub fn theta(&mut self) -> Result<[f64; 2], String> {
        Ok([
            real(self.plant.get_real(pvr::THETA1), "theta1")?,
            real(self.plant.get_real(pvr::THETA2), "theta2")?,
        ])
    }
}
