//! The toy model behind [`crate::variables`]: a first-order lag (crate documentation).

use fmi2_export::{
    CoSimModel, EventUpdate, ModelError, ModelExchange, StateFormatError, StateReader, StateWriter,
};
use model_description::ModelInfo;

use crate::variables::{TOY, vr};

/// The input `u` that makes `fmi2DoStep` panic: a stand-in for an internal bug, which the
/// export layer must catch (the message says "with 100% certainty", to test that `%` reaches
/// the master's logger verbatim).
pub const PANIC_INPUT: f64 = 13.0;

/// The input `u` that makes `fmi2DoStep` discard: a stand-in for a divergence.
pub const DISCARD_INPUT: f64 = 666.0;

/// The value of `g` the model refuses by its own rule ([`CoSimModel::check_real`]).
pub const G_FORBIDDEN: f64 = 7.0;

/// The toy model. All fields are variables of the table but `x` (its own state,
/// [`CoSimModel::write_state`]); `Default` is all zero, the export layer then applies
/// the table's start values.
#[derive(Debug, Clone, Default)]
pub struct Toy {
    /// Input rate (rad/s).
    pub u: f64,
    /// Output offset input (rad).
    pub v: f64,
    /// Decay rate (1/s).
    pub k: f64,
    /// Output gain.
    pub g: f64,
    /// Nominal communication step (s).
    pub step: f64,
    /// Euler sub-steps per step.
    pub n: i32,
    /// Integration method (1 = Euler, 2 = exact).
    pub mode: i32,
    /// Freeze the state.
    pub hold: bool,
    /// The state (rad).
    pub x: f64,
    /// The number of completed steps (`z`).
    pub steps: f64,
}

impl Toy {
    /// The output `y = g x + v` (rad).
    pub fn y(&self) -> f64 {
        self.g * self.x + self.v
    }

    /// The right-hand side `x' = u - k x` (rad/s), 0 with `hold` (the state frozen).
    pub fn derivative(&self) -> f64 {
        if self.hold {
            0.0
        } else {
            self.u - self.k * self.x
        }
    }

    /// The state after a step of `h` from `x` with the inputs held.
    fn advance(&self, h: f64) -> f64 {
        if self.hold {
            return self.x;
        }
        if self.mode == 2 {
            // Exact: x(t + h) = u/k + (x(t) - u/k) e^(-k h) (k > 0 after initialization).
            let x_inf = self.u / self.k;
            x_inf + (self.x - x_inf) * (-self.k * h).exp()
        } else {
            // Explicit Euler, n sub-steps of h / n.
            let n = self.n.max(1);
            let dt = h / f64::from(n);
            (0..n).fold(self.x, |x, _| x + dt * (self.u - self.k * x))
        }
    }
}

impl CoSimModel for Toy {
    const INFO: &'static ModelInfo = &TOY;

    fn check_real(&self, vr: u32, value: f64) -> Result<(), String> {
        if vr == vr::G && value == G_FORBIDDEN {
            Err("g must not be 7".into())
        } else {
            Ok(())
        }
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        if self.k == 0.0 {
            return Err(ModelError::Error("k must be > 0".into()));
        }
        // The state starts at rest; the step count `z` from its value (start 0, or as set).
        self.x = 0.0;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        if self.u == PANIC_INPUT {
            panic!("deliberate test panic with 100% certainty");
        }
        if self.u == DISCARD_INPUT {
            return Err(ModelError::Discard("state would diverge".into()));
        }
        let x = self.advance(h);
        if !x.is_finite() || !(self.g * x + self.v).is_finite() {
            return Err(ModelError::Discard(format!(
                "x = {x:?} after a step of {h:?} s: not finite"
            )));
        }
        self.x = x;
        self.steps += 1.0;
        Ok(())
    }

    fn write_state(&self, w: &mut StateWriter) {
        // u, v, k, g, step, z (an exact output: settable before initialization), n, mode and
        // hold are variables the export layer serializes; the model's own part is x.
        w.f64(self.x);
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        self.x = r.finite_f64("x")?;
        Ok(())
    }
}

/// Model Exchange: the one continuous state `x` and its derivative `u - k x` (the same
/// right-hand side as the Euler steps of `fmi2DoStep`); no events (no time events, no event
/// indicators). `mode`, `n` and `step` only concern Co-Simulation; `z` counts DoSteps and
/// stays at its start value in Model Exchange.
impl ModelExchange for Toy {
    fn continuous_states(&self, x: &mut [f64]) {
        x[0] = self.x;
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.x = x[0];
    }

    fn derivatives(&mut self, _t: f64, dx: &mut [f64]) {
        dx[0] = self.derivative();
    }

    fn new_discrete_states(&mut self, _t: f64) -> Result<EventUpdate, ModelError> {
        Ok(EventUpdate::default())
    }
}
