//! The FMI side of the controller: value references ↔ fields, the sampled-data semantics
//! of one communication step. No FMI state, pointers or statuses: `fmi2-export` handles those.
//!
//! At a communication point `t_k` the block input is `w_k = [r(t_k), y_k]` with `y_k` the
//! measured angles just set by the master and `r(t_k)` the (filtered) reference at `t_k`.
//! The torque `τ_k = C x_k + D w_k` is available right away (direct feedthrough: a
//! Gauss-Seidel master has no artificial delay); `fmi2DoStep(t_k, h)` then advances
//! `x_{k+1} = Φ(h) x_k + Γ(h) w_k`, the exact discretisation for `w_k` held over the step.
//!
//! Per communication step a master sets the inputs, reads `τ` and steps. `w_k` and `τ_k` are
//! computed once, at the first read (the model output `ŷ_k`, which a step does not need, at
//! its first read), and reused by the other reads and by the step, until an
//! input, a parameter, the time or the state changes; what a step of size `h` needs (`Φ`,
//! `Γ`, the reference filter's `e^{−h/Tr}`) is computed once per step size. Both caches are
//! pure functions of the model's state, so they never change a result. What depends only on
//! the parameters (fixed after initialization), the block specialised to its active state
//! dimension ([`crate::lti::ActiveOutput`], [`crate::lti::ActiveStep`]) and where each
//! reference comes from, is decided once, at initialization.
//!
//! With `master_delay = 1` (Jacobi masters, see [`crate::predictor`]) the torque at `t_k`
//! depends on nothing set at `t_k`: the measured angles are replaced by their prediction
//! `θ̂_k` from the angles set at `t_{k−1}`, and an unfiltered external reference is the one set
//! at `t_{k−1}`. So the order in which a master reads and sets values at a communication point
//! no longer matters: Gauss-Seidel and Jacobi masters give the same run.

use crate::variables::{CONTROLLER, mode, reference, structure};
use fmi2_export::{CoSimModel, ModelError, StateFormatError, StateReader, StateWriter};
use model_description::ModelInfo;
use nalgebra::SVector;

use crate::imc::{self, Filter};
use crate::lti::{ActiveOutput, ActiveStep, Block, Lti, NW, NX, NZ};
use crate::nominal::{ScaraParams, nominal};
use crate::pid::{self, Gains};
use crate::predictor::{PredictorState, PredictorStep};
use crate::reference::{FilterStep, filtered_step, filtered_step_positive, step};

/// All parameters of the controller (the FMU's fixed parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub mode: i32,
    pub structure: i32,
    pub reference: i32,
    pub lambda: [f64; 2],
    pub n: [i32; 2],
    /// Reference filter time constants as set; negative = automatic `n λ`.
    pub tr: [f64; 2],
    pub gains: [Gains; 2],
    /// PID derivative filter bandwidth `N` [1/s].
    pub big_n: f64,
    pub nominal: ScaraParams,
    pub step_time: f64,
    pub step_theta: [f64; 2],
    /// Communication steps by which the master delays the measured angles (0 or 1).
    pub master_delay: i32,
}

impl Default for Params {
    /// Neutral values (zeros, switches 0): the FMU applies the start values of its variable
    /// table over them, the one place of the paper's values (Tables 2 and 3, section 4.2).
    fn default() -> Self {
        let g = Gains {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
        };
        Params {
            mode: 0,
            structure: 0,
            reference: 0,
            lambda: [0.0; 2],
            n: [0; 2],
            tr: [0.0; 2],
            gains: [g; 2],
            big_n: 0.0,
            nominal: ScaraParams::TABLE2,
            step_time: 0.0,
            step_theta: [0.0; 2],
            master_delay: 0,
        }
    }
}

impl Params {
    /// The reference filter time constant used for joint `i`: `Tr_i`, or `n_i λ_i` if
    /// `Tr_i < 0`.
    pub fn tr_effective(&self, i: usize) -> f64 {
        if self.tr[i] < 0.0 {
            f64::from(self.n[i]) * self.lambda[i]
        } else {
            self.tr[i]
        }
    }

    /// Every parameter value against the rules `fmi2SetReal`/`fmi2SetInteger` apply to it,
    /// by the same functions (`fmi2_export::exports::check_settable_values`: finite, the
    /// variable table's `min`/`max`, strict where declared): `lambda_i`, `N > 0`,
    /// `n_i` in 3..=6, the switches in range, … `Err` names the variable and the rule.
    pub fn check_values(&self) -> Result<(), String> {
        let mut c = ScaraController {
            p: *self,
            ..ScaraController::default()
        };
        fmi2_export::exports::check_settable_values(&mut c)
    }

    /// The continuous controller block for these parameters, or why they are invalid.
    pub fn block(&self) -> Result<Lti, String> {
        self.check_values()?;
        let nominal = nominal(&self.nominal)?;
        let filters = [0, 1].map(|i| Filter {
            lambda: self.lambda[i],
            n: self.n[i] as usize,
        });
        let lti = match (self.mode, self.structure) {
            (mode::PID, _) => pid::pid(self.gains, self.big_n),
            (mode::IMC, structure::LITERAL) => imc::literal(&nominal, filters),
            (mode::IMC, structure::CLASSICAL) => imc::classical(&nominal, filters),
            (m, s) => return Err(format!("unknown mode {m} or structure {s}")),
        };
        let finite = |m: &nalgebra::DMatrix<f64>| m.iter().all(|v| v.is_finite());
        if !(finite(&lti.a) && finite(&lti.b) && finite(&lti.c) && finite(&lti.d)) {
            return Err(format!(
                "the controller's matrices overflow for lambda = {:?}, N = {:?} and the \
                 nominal parameters: choose less extreme values",
                self.lambda, self.big_n
            ));
        }
        Ok(lti)
    }
}

/// The `ScaraController` FMU model.
#[derive(Debug, Clone)]
pub struct ScaraController {
    pub(crate) p: Params,
    /// Measured angles `[θ1, θ2]` (rad) (inputs).
    pub(crate) y: [f64; 2],
    /// External reference inputs `[θ1_ref, θ2_ref]` (rad).
    pub(crate) r_in: [f64; 2],
    /// Controller state.
    x: SVector<f64, NX>,
    /// Reference filter outputs for the external reference, at the current point.
    r_f: [f64; 2],
    /// `master_delay = 1`: the delay predictor (the angles `θ̂` predicted for the current
    /// point, see [`crate::predictor`]) and the external reference set at the previous point
    /// (rad). Unused (kept at their initial values) otherwise.
    pred: PredictorState,
    r_held: [f64; 2],
    /// The current communication point [s].
    t: f64,
    /// The block and the decisions the parameters fix, built at `fmi2ExitInitializationMode`
    /// (None before).
    ready: Option<Ready>,
    /// What a step needs, for the last two step sizes used. Each is a pure function of the
    /// parameters and the exact step size, so the cache never changes a result.
    cache: [Option<StepData>; 2],
    cache_next: usize,
    /// The block input and torques (and the model output once read) at the current point,
    /// once computed (see [`ScaraController::tau`]); `None` whenever anything they depend on
    /// has changed.
    point: Option<Point>,
}

/// What the parameters fix, from initialization on (they cannot change afterwards): a pure
/// function of them.
#[derive(Debug, Clone, PartialEq)]
struct Ready {
    /// The block (padded), to discretise for new step sizes.
    block: Block,
    /// Its outputs `z = C x + D w`, specialised to the active state dimension.
    output: ActiveOutput,
    /// Where the reference of each joint comes from.
    reference: [Source; 2],
    /// `master_delay = 1`: the feedback law uses the predicted angles and the held reference.
    delayed: bool,
}

/// Where the reference `r_i` the feedback law sees at a communication point comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    /// The external reference filter's output `r_f` (IMC, `Tr_i > 0`).
    Filtered,
    /// The external reference set at the previous point (`master_delay = 1`).
    Held,
    /// The external reference input `r_in`.
    Input,
    /// The internal step through the reference filter, in closed form, with the effective
    /// time constant `Tr_i` (s, > 0) (IMC).
    FilteredStep(f64),
    /// [`Source::FilteredStep`] for an effective time constant that is not `> 0` (`0`: no
    /// filter, the internal step itself).
    FilteredStepAny(f64),
    /// The internal step, unfiltered (PID).
    Step,
}

impl Source {
    /// The source of joint `i`'s reference for parameters `p`, before (`initialized` false)
    /// or after initialization: before, the filter state is not set yet (it starts at `r_in`)
    /// and nothing is delayed.
    fn of(p: &Params, i: usize, initialized: bool) -> Source {
        let filtered = p.mode == mode::IMC;
        let delayed = p.master_delay == 1 && initialized;
        match (p.reference, filtered) {
            (reference::EXTERNAL, true) if p.tr_effective(i) > 0.0 && initialized => {
                Source::Filtered
            }
            (reference::EXTERNAL, _) if delayed => Source::Held,
            (reference::EXTERNAL, _) => Source::Input,
            (_, true) => match p.tr_effective(i) {
                tr if tr > 0.0 => Source::FilteredStep(tr),
                tr => Source::FilteredStepAny(tr),
            },
            (_, false) => Source::Step,
        }
    }
}

impl Ready {
    /// The block for the parameters `p`, with what they decide.
    fn new(p: &Params) -> Result<Ready, String> {
        let block = Block::from_lti(&p.block()?)?;
        Ok(Ready {
            output: block.active(),
            block,
            reference: [0, 1].map(|i| Source::of(p, i, true)),
            delayed: p.master_delay == 1,
        })
    }
}

/// What a step of size `h` needs besides the state and inputs.
#[derive(Debug, Clone, PartialEq)]
struct StepData {
    /// The step size (s).
    h: f64,
    /// `x⁺ = Φ(h) x + Γ(h) w` of the block, specialised to its active state dimension.
    step: ActiveStep,
    /// The delay predictor's step (`master_delay = 1` only).
    predictor: Option<PredictorStep>,
    /// The external reference filters' step (per joint, with `e^{−h/Tr_i}` computed once).
    filter: [FilterStep; 2],
}

/// The block at the current communication point: a pure function of the parameters, the
/// inputs, the time, the state and the reference filter state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    /// Block input `w = [r1, r2, y1, y2]` (rad).
    w: SVector<f64, NW>,
    /// The torques `[τ1, τ2]`, rows 0 and 1 of the block output `z` (N·m).
    tau: [f64; 2],
    /// The model output `[ŷ1, ŷ2]`, rows 2 and 3 of `z` (rad), once read: a step does not
    /// need it, so it is computed only when a master asks for it.
    model_output: Option<[f64; 2]>,
}

impl Default for ScaraController {
    fn default() -> Self {
        ScaraController {
            p: Params::default(),
            y: [0.0; 2],
            r_in: [0.0; 2],
            x: SVector::zeros(),
            r_f: [0.0; 2],
            pred: PredictorState::at_rest(nalgebra::Vector2::zeros()),
            r_held: [0.0; 2],
            t: 0.0,
            ready: None,
            cache: [None, None],
            cache_next: 0,
            point: None,
        }
    }
}

impl ScaraController {
    /// The reference `r_i` of `source` at the current point (rad).
    #[inline(always)]
    fn reference(&self, source: Source, i: usize) -> f64 {
        let p = &self.p;
        match source {
            Source::Filtered => self.r_f[i],
            Source::Held => self.r_held[i],
            Source::Input => self.r_in[i],
            // r_f(t) = r1 (1 − e^{−(t − t_s)/Tr}) for t > t_s, 0 before.
            Source::FilteredStep(tr) => {
                filtered_step_positive(self.t, p.step_time, p.step_theta[i], tr)
            }
            Source::FilteredStepAny(tr) => filtered_step(self.t, p.step_time, p.step_theta[i], tr),
            Source::Step => step(self.t, p.step_time, p.step_theta[i]),
        }
    }

    /// The block input `w = [r1, r2, y1, y2]` (rad) at the current point: the reference the
    /// feedback law sees (the reference filter's output for IMC, the raw reference for PID),
    /// and the measured angles, or once initialized with `master_delay = 1` their prediction.
    fn inputs(&self) -> [f64; NW] {
        let (r, delayed) = match &self.ready {
            Some(ready) => (
                [
                    self.reference(ready.reference[0], 0),
                    self.reference(ready.reference[1], 1),
                ],
                ready.delayed,
            ),
            None => (
                [0, 1].map(|i| self.reference(Source::of(&self.p, i, false), i)),
                false,
            ),
        };
        let y = if delayed {
            [self.pred.predicted[0], self.pred.predicted[1]]
        } else {
            self.y
        };
        [r[0], r[1], y[0], y[1]]
    }

    /// The outputs `[τ1, τ2, ŷ1, ŷ2]` for block input `w` and the current state, before
    /// initialization: the block is built on the fly from the current parameters (zero if
    /// they are invalid). Out of line: only the per-step path must not pay for it.
    #[cold]
    #[inline(never)]
    fn outputs_before_initialization(&self, w: &SVector<f64, NW>) -> SVector<f64, NZ> {
        match self.p.block().and_then(|l| Block::from_lti(&l)) {
            Ok(b) => b.output(&self.x, w),
            Err(_) => SVector::zeros(),
        }
    }

    /// The block input `w[i]` at the current point (see [`ScaraController::tau`]).
    #[inline]
    pub(crate) fn w(&mut self, i: usize) -> f64 {
        match &self.point {
            Some(point) => point.w[i],
            None => self.new_point().w[i],
        }
    }

    /// The torque `τ_i` (`z[i]`, `i < 2`) at the current point. `w` and `τ` are computed on
    /// the first call after a change and reused until the next: every setter,
    /// `enter/exit_initialization` and `do_step` reset [`ScaraController::point`], and a
    /// deserialized or fresh model starts without it, so this always equals the
    /// recomputation (bit for bit).
    #[inline]
    pub(crate) fn tau(&mut self, i: usize) -> f64 {
        match &self.point {
            Some(point) => point.tau[i],
            None => self.new_point().tau[i],
        }
    }

    /// The model output `ŷ_i` (`z[2 + i]`) at the current point, computed on the first read
    /// and cached with the point: the rows 2 and 3 of `z = C x + D w` with the same sums in
    /// the same order as the full output, so the same bits.
    #[inline(never)]
    pub(crate) fn model_output(&mut self, i: usize) -> f64 {
        let w = match &self.point {
            Some(Point {
                model_output: Some(y),
                ..
            }) => return y[i],
            Some(point) => point.w,
            None => self.new_point().w,
        };
        let y = match &self.ready {
            Some(ready) => ready.output.model_output(&self.x, w.into()),
            None => {
                let z = self.outputs_before_initialization(&w);
                [z[2], z[3]]
            }
        };
        if let Some(point) = &mut self.point {
            point.model_output = Some(y);
        }
        y[i]
    }

    /// `w` and `τ` at the current point, when they are not cached (out of line, so that the
    /// cached case inlines into `fmi2GetReal`).
    #[inline(never)]
    fn new_point(&mut self) -> &Point {
        // `w` stays an array of values (in registers) until it is stored in the point.
        let w = self.inputs();
        let tau = match &self.ready {
            Some(ready) => ready.output.tau(&self.x, w),
            None => {
                let z = self.outputs_before_initialization(&w.into());
                [z[0], z[1]]
            }
        };
        self.point.insert(Point {
            w: w.into(),
            tau,
            model_output: None,
        })
    }
}

/// What a step of size `h` of `block` with parameters `p` needs, from `cache` or computed
/// into it (no allocation).
fn step_data<'a>(
    cache: &'a mut [Option<StepData>; 2],
    next: &mut usize,
    block: &Block,
    p: &Params,
    h: f64,
) -> Result<&'a StepData, String> {
    let is_for_h = |d: &Option<StepData>| d.as_ref().is_some_and(|d| d.h.to_bits() == h.to_bits());
    let i = match () {
        () if is_for_h(&cache[0]) => 0,
        () if is_for_h(&cache[1]) => 1,
        () => {
            let i = *next;
            fill_step_data(&mut cache[i], block, p, h)?;
            *next = 1 - i;
            i
        }
    };
    match &cache[i] {
        Some(data) => Ok(data),
        None => Err("internal error: empty discretisation cache".to_owned()),
    }
}

/// Stores [`new_step_data`] in `slot` (out of line, so that the large temporary it builds
/// stays out of the per-step frame).
#[cold]
#[inline(never)]
fn fill_step_data(
    slot: &mut Option<StepData>,
    block: &Block,
    p: &Params,
    h: f64,
) -> Result<(), String> {
    *slot = Some(new_step_data(block, p, h)?);
    Ok(())
}

/// What a step of size `h` of `block` with parameters `p` needs (out of line: once per step
/// size).
#[cold]
#[inline(never)]
fn new_step_data(block: &Block, p: &Params, h: f64) -> Result<StepData, String> {
    let predictor = match p.master_delay {
        0 => None,
        _ => Some(PredictorStep::new(&nominal(&p.nominal)?, h)?),
    };
    Ok(StepData {
        h,
        step: block.discretize(h)?.active(),
        predictor,
        filter: [0, 1].map(|j| FilterStep::new(h, p.tr_effective(j).max(0.0))),
    })
}

impl CoSimModel for ScaraController {
    const INFO: &'static ModelInfo = &CONTROLLER;

    fn on_set(&mut self) {
        self.point = None;
    }

    fn enter_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.point = None;
        self.t = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.ready = Some(
            Ready::new(&self.p)
                .map_err(|e| ModelError::Error(format!("parameters rejected: {e}")))?,
        );
        self.x = SVector::zeros();
        self.t = start_time;
        // The external reference filter starts in steady state at the initial reference.
        self.r_f = self.r_in;
        // The delay predictor starts from the angles and reference set so far (in
        // initialization mode, or the start values), with the model at rest.
        self.pred = PredictorState::at_rest(self.y.into());
        self.r_held = self.r_in;
        self.cache = [None, None];
        self.point = None;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        // The master's `t` may differ from ours within the FMI layer's tolerance: the step
        // starts at the master's.
        if t.to_bits() != self.t.to_bits() {
            self.t = t;
            self.point = None;
        }
        // w_k (and the torque) as the master saw them through `tau`, read in place from the
        // cached point (not copied: a fresh copy read back at once, with loads that straddle
        // its stores, would stall the step on store forwarding); the state and time change
        // below, and the point is dropped at the end.
        if self.point.is_none() {
            self.new_point();
        }
        let Some(Point { w, tau, .. }) = &self.point else {
            return Err(ModelError::Error(
                "internal error: no communication point".into(),
            ));
        };
        let Some(ready) = self.ready.as_ref() else {
            return Err(ModelError::Error(
                "internal error: controller not initialized".into(),
            ));
        };
        let data = step_data(
            &mut self.cache,
            &mut self.cache_next,
            &ready.block,
            &self.p,
            h,
        )
        .map_err(ModelError::Error)?;
        // The prediction for t + h, from the angles measured at t and the torque held over
        // the step (`master_delay = 1`).
        let predicted = data.predictor.as_ref().map(|step| {
            let tau = nalgebra::Vector2::new(tau[0], tau[1]);
            self.pred.advance(step, self.y.into(), tau)
        });
        let predicted_finite = predicted.as_ref().is_none_or(PredictorState::is_finite);
        // x_{k+1} = Φ x_k + Γ w_k, in place, only if it and the prediction are finite (the
        // state is left unchanged on either error).
        if !data.step.step_in_place(&mut self.x, w, predicted_finite) {
            return Err(ModelError::Discard(format!(
                "the controller state became non-finite (inputs theta1 = {:?}, theta2 = {:?}, \
                 reference = {:?}, {:?})",
                w[2], w[3], w[0], w[1]
            )));
        }
        if let Some(pred) = predicted {
            if !predicted_finite {
                return Err(ModelError::Discard(format!(
                    "the delay predictor became non-finite (inputs theta1 = {:?}, theta2 = {:?})",
                    self.y[0], self.y[1]
                )));
            }
            self.pred = pred;
            self.r_held = self.r_in;
        }
        // The external reference filter, `r_f(t + h) = e^{−h/Tr} r_f(t) + (1 − e^{−h/Tr}) r_in`
        // (stepped whatever the reference source: it is part of the FMU state).
        for (i, f) in data.filter.iter().enumerate() {
            self.r_f[i] = f.apply(self.r_f[i], self.r_in[i]);
        }
        // A new communication point (a failed step above changed nothing: its point stands).
        self.point = None;
        self.t = t + h;
        Ok(())
    }

    fn write_state(&self, w: &mut StateWriter) {
        // The inputs and parameters are serialized by the export layer (from the variable
        // table); this is the controller's own state.
        for v in [
            self.r_f[0],
            self.r_f[1],
            self.r_held[0],
            self.r_held[1],
            self.t,
        ] {
            w.f64(v);
        }
        for v in self.x.iter().chain(&self.pred.to_array()) {
            w.f64(*v);
        }
        w.bool(self.ready.is_some());
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        // Every input and parameter has been restored by the export layer through the checks
        // of `fmi2SetReal`/`fmi2SetInteger` (finite, min/max of the variable table,
        // `lambda_i`, `N > 0`); the controller's own states (filter, held reference, time, x,
        // predictor) only need to be finite.
        let mut f = |what: &str| r.finite_f64(what);
        self.r_f = [f("theta1_ref_filtered")?, f("theta2_ref_filtered")?];
        self.r_held = [f("held theta1_ref")?, f("held theta2_ref")?];
        self.t = f("time")?;
        for (k, v) in self.x.iter_mut().enumerate() {
            *v = r.finite_f64(&format!("controller state {k}"))?;
        }
        let mut pred = [0.0; 10];
        for (k, v) in pred.iter_mut().enumerate() {
            *v = r.finite_f64(&format!("delay predictor state {k}"))?;
        }
        self.pred = PredictorState::from_array(pred);
        self.point = None;
        if r.bool("initialized")? {
            self.ready = Some(
                Ready::new(&self.p).map_err(|e| StateFormatError(format!("parameters: {e}")))?,
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use fmi2_export::instance::Sim;
    use fmi2_export::{VariableAccess, at_start, fmu_state};

    use super::*;
    use crate::variables::vr;

    /// A serialized state's Integers must lie within their variables' `min`/`max`, as
    /// `fmi2SetInteger` requires: a payload that carries an out-of-range switch or filter
    /// order (written here by bypassing the FMI layer's checks) is refused, naming it.
    #[test]
    fn a_state_with_an_out_of_range_integer_is_refused() {
        let round_trip = |m: &ScaraController| {
            let mut sim = Sim::<ScaraController>::new().unwrap();
            sim.model = m.clone();
            fmu_state::deserialize::<ScaraController>(&fmu_state::serialize(&sim)).map(|_| ())
        };
        let start = at_start::<ScaraController>().unwrap();
        assert!(round_trip(&start).is_ok());
        for (r, v, name) in [
            (vr::MASTER_DELAY, 2, "master_delay = 2"),
            (vr::MODE, 3, "mode = 3"),
            (vr::N1, 7, "n1 = 7"),
        ] {
            let mut m = start.clone();
            m.set_integer(r, v).unwrap();
            let e = round_trip(&m).unwrap_err();
            assert!(e.0.contains(name), "{e:?}");
        }
    }
}
