//! The FMI side of the controller: value references ↔ fields, the sampled-data semantics
//! of one communication step. No FMI state, pointers or statuses: `fmi2-export` handles those.
//!
//! At a communication point `t_k` the block input is `w_k = [r(t_k), y_k]` with `y_k` the
//! measured angles just set by the master and `r(t_k)` the (filtered) reference at `t_k`.
//! The torque `τ_k = C x_k + D w_k` is available right away (direct feedthrough: a
//! Gauss-Seidel master has no artificial delay); `fmi2DoStep(t_k, h)` then advances
//! `x_{k+1} = Φ(h) x_k + Γ(h) w_k`, the exact discretisation for `w_k` held over the step.
//!
//! Which angles `y_k` stands for depends on the master ([`crate::schedule`]): with the
//! default `master_algorithm = 0` a torque read before the angles of the point are set uses
//! their one-step prediction `θ̂_k` ([`crate::predictor`]: the torque a Jacobi master hands to
//! the plant), a torque read after uses the angles set; a staggered master, recognised by the
//! angles' response, has each step use the angles set at the point before, which are the
//! plant's at the step's start. `master_delay = 1` (pinned Jacobi) uses the prediction for
//! every read and for the step, and an unfiltered external reference set at `t_{k−1}`, so the
//! order of reads and sets does not matter then.
//!
//! Per communication step a master sets the inputs, reads `τ` and steps. `w_k` and `τ_k` are
//! computed once, at the first read (the model output `ŷ_k`, which a step does not need, at
//! its first read), and reused by the other reads and by the step, until an
//! input, a parameter, the time or the state changes, or the angles they stand for do; what
//! a step of size `h` needs (`Φ`, `Γ`, the predictor's matrices, the reference filter's
//! `e^{−h/Tr}`) is computed once per step size, for `h = sample_period` already at
//! initialization (so that the first step costs what any step costs). Both caches are pure
//! functions of the model's state, so they never change a result. What depends only on the parameters (fixed after
//! initialization), the block specialised to its active state dimension
//! ([`crate::lti::ActiveOutput`], [`crate::lti::ActiveStep`]), where each reference comes from
//! and the master's algorithm, is decided once, at initialization.

use crate::variables::{CONTROLLER, MasterDelay, Mode, ReferenceSource, Structure, vr};
use fmi2_export::{
    CoSimModel, Interface, ModelError, Severity, StateFormatError, StateReader, StateWriter,
};
use model_description::ModelInfo;
use nalgebra::{SVector, Vector2};

use crate::imc::{self, Filter};
use crate::lti::{ActiveOutput, ActiveStep, Block, Lti, NW, NX, NZ};
use crate::nominal::{ScaraParams, nominal};
use crate::pid::{self, Gains};
use crate::predictor::{PredictorState, PredictorStep};
use crate::reference::{FilterStep, filtered_step, filtered_step_positive, step};
use crate::sampled::Held;
use crate::schedule::{Algorithm, Calls, Detection, EarlyRead, Lag, Note, Notes};

/// All parameters of the controller (the FMU's fixed parameters). `Default` is neutral (zeros,
/// each switch's first value, Table 2 for the nominal model): the FMU applies the start
/// values of its variable table over it, the one place of the paper's values (Tables 2 and
/// 3, section 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Params {
    pub mode: Mode,
    pub structure: Structure,
    pub reference: ReferenceSource,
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
    /// The older form of `master_algorithm`: unset, Gauss-Seidel or Jacobi.
    pub master_delay: MasterDelay,
    /// The co-simulation master as set; [`Params::algorithm`] is the one in force.
    pub master_algorithm: Algorithm,
    /// Model Exchange: the sampling period `h` of the time events `t0 + k h` (s, > 0);
    /// unused in Co-Simulation, where the communication step is the sampling period.
    pub sample_period: f64,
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

    /// The master's algorithm `master_delay` and `master_algorithm` select, or why they
    /// contradict each other ([`Algorithm::from_params`]).
    pub fn algorithm(&self) -> Result<Algorithm, String> {
        Algorithm::from_params(self.master_delay, self.master_algorithm)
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
        self.algorithm()?;
        let nominal = nominal(&self.nominal)?;
        let filters = [0, 1].map(|i| Filter {
            lambda: self.lambda[i],
            n: self.n[i] as usize,
        });
        let lti = match (self.mode, self.structure) {
            (Mode::Pid, _) => pid::pid(self.gains, self.big_n),
            (Mode::Imc, Structure::Literal) => imc::literal(&nominal, filters),
            (Mode::Imc, Structure::Classical) => imc::classical(&nominal, filters),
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
///
/// `Default` is neutral ([`Params::default`], zero states, predictors at rest at zero angles,
/// nothing cached): the export layer applies the start values of the variable table over it.
#[derive(Debug, Clone, Default)]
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
    /// The one-step predictor of the angles (Jacobi masters, and the lag-1 hypothesis of
    /// the automatic detection): the angles `θ̂` predicted for the current point, see
    /// [`crate::predictor`]. Kept at its initial value when no prediction is needed.
    pred: PredictorState,
    /// The lag-0 hypothesis of the automatic detection (a staggered master): the same
    /// predictor anchored to the angles of the point before and the torques read at this one.
    pred_lag0: PredictorState,
    /// The angles and the external reference as they were at the last step (rad): what a
    /// staggered master's step uses, and the held reference of `master_delay = 1`.
    held_y: [f64; 2],
    r_held: [f64; 2],
    /// The current communication point [s].
    pub(crate) t: f64,
    /// The master's calls at the current point.
    calls: Calls,
    /// What the automatic detection knows (and the flags of the other messages).
    detection: Detection,
    /// Messages for the logger, taken by the export layer after each step.
    notes: Notes,
    /// `master_algorithm = 4` (staggered, controller first): the torques of the last step's
    /// start and that start (s), which the reads after the step return. `None` before the
    /// first step (and for the other algorithms).
    last_step: Option<([f64; 2], f64)>,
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
    pub(crate) point: Option<Point>,
    /// Instantiated for Model Exchange ([`crate::sampled`]): the Gauss-Seidel semantics,
    /// samples at time events.
    pub(crate) me: bool,
    /// The start time (s): where the sample grid `t0 + k sample_period` starts.
    pub(crate) t0: f64,
    /// Model Exchange, between samples: the outputs of the last sample, while the model has
    /// already stepped to the next one (`t`).
    pub(crate) held: Option<Held>,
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
    /// The master's algorithm (`master_algorithm`, `master_delay`; Gauss-Seidel in Model
    /// Exchange).
    algorithm: Algorithm,
    /// Whether the torques depend on the angles at once (`D` has non-zero angle columns:
    /// IMC with `n = 3`, PID): only then does a read before the angles are set differ from
    /// one after.
    feedthrough: bool,
}

/// Where the reference `r_i` the feedback law sees at a communication point comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    /// The external reference filter's output `r_f` (IMC, `Tr_i > 0`).
    Filtered,
    /// The external reference set at the previous point (`master_delay = 1`).
    Held,
    /// The external reference input `r_in` (in a staggered master, the one set at the
    /// previous point, which belongs to the current one).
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
        let filtered = p.mode == Mode::Imc;
        let delayed = p.algorithm() == Ok(Algorithm::Jacobi) && initialized;
        match (p.reference, filtered) {
            (ReferenceSource::External, true) if p.tr_effective(i) > 0.0 && initialized => {
                Source::Filtered
            }
            (ReferenceSource::External, _) if delayed => Source::Held,
            (ReferenceSource::External, _) => Source::Input,
            (ReferenceSource::InternalStep, true) => match p.tr_effective(i) {
                tr if tr > 0.0 => Source::FilteredStep(tr),
                tr => Source::FilteredStepAny(tr),
            },
            (ReferenceSource::InternalStep, false) => Source::Step,
        }
    }
}

impl Ready {
    /// The block for the parameters `p`, with what they decide; `me`: for Model Exchange,
    /// where the importer solves the feedthrough at each sample (the Gauss-Seidel
    /// semantics, whatever `master_delay` and `master_algorithm` say).
    fn new(p: &Params, me: bool) -> Result<Ready, String> {
        let block = Block::from_lti(&p.block()?)?;
        let feedthrough = (0..2).any(|i| (2..4).any(|j| block.d[(i, j)] != 0.0));
        let p = &if me {
            Params {
                master_delay: MasterDelay::default(),
                master_algorithm: Algorithm::GaussSeidel,
                ..*p
            }
        } else {
            *p
        };
        Ok(Ready {
            feedthrough,
            output: block.active(),
            block,
            reference: [0, 1].map(|i| Source::of(p, i, true)),
            algorithm: p.algorithm()?,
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
    /// The one-step predictor's step (automatic detection and Jacobi only).
    predictor: Option<PredictorStep>,
    /// The external reference filters' step (per joint, with `e^{−h/Tr_i}` computed once).
    filter: [FilterStep; 2],
}

/// Which angles the feedback law sees at a read or a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Angles {
    /// The angles set by the master (`y`).
    Measured,
    /// Their one-step prediction (`pred.predicted`).
    Predicted,
    /// The angles set at the previous point (`held_y`): a staggered master.
    Held,
}

/// The block at the current communication point: a pure function of the parameters, the
/// inputs, the time, the state, the reference filter state and the angles it uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    /// Which angles `w` holds.
    angles: Angles,
    /// Whether a read made it (with the angles a read uses).
    read: bool,
    /// Block input `w = [r1, r2, y1, y2]` (rad).
    w: SVector<f64, NW>,
    /// The torques `[τ1, τ2]`, rows 0 and 1 of the block output `z` (N·m).
    tau: [f64; 2],
    /// The model output `[ŷ1, ŷ2]`, rows 2 and 3 of `z` (rad), once read: a step does not
    /// need it, so it is computed only when a master asks for it.
    model_output: Option<[f64; 2]>,
}

impl ScaraController {
    /// Whether the angles and the external reference set at a point belong to the next one
    /// (a staggered master: detected, or pinned as plant-first).
    #[inline(always)]
    fn staggered(&self) -> bool {
        match &self.ready {
            Some(r) => match r.algorithm {
                Algorithm::StaggeredPlantFirst => true,
                Algorithm::Auto => self.detection.lag == Lag::Zero,
                _ => false,
            },
            None => false,
        }
    }

    /// The angles a read of the outputs uses now.
    #[inline(always)]
    fn read_angles(&self) -> Angles {
        match &self.ready {
            None => Angles::Measured,
            Some(r) => match r.algorithm {
                Algorithm::GaussSeidel | Algorithm::StaggeredControllerFirst => Angles::Measured,
                Algorithm::Jacobi => Angles::Predicted,
                Algorithm::StaggeredPlantFirst => Angles::Held,
                Algorithm::Auto => match (self.detection.lag, self.calls.angles_set) {
                    (Lag::Zero, _) => Angles::Held,
                    (Lag::One, false) if self.detection.reads_first() => Angles::Predicted,
                    (Lag::One, _) => Angles::Measured,
                },
            },
        }
    }

    /// The angles the step from the current point uses.
    #[inline(always)]
    fn step_angles(&self) -> Angles {
        match &self.ready {
            Some(r) if r.algorithm == Algorithm::Jacobi => Angles::Predicted,
            _ if self.staggered() => Angles::Held,
            _ => Angles::Measured,
        }
    }

    /// The reference `r_i` of `source` at the current point (rad).
    #[inline(always)]
    fn reference(&self, source: Source, i: usize) -> f64 {
        let p = &self.p;
        match source {
            Source::Filtered => self.r_f[i],
            Source::Held => self.r_held[i],
            Source::Input if self.staggered() => self.r_held[i],
            Source::Input => self.r_in[i],
            // r_f(t) = r1 (1 − e^{−(t − t_s)/Tr}) for t > t_s, 0 before.
            Source::FilteredStep(tr) => {
                filtered_step_positive(self.t, p.step_time, p.step_theta[i], tr)
            }
            Source::FilteredStepAny(tr) => filtered_step(self.t, p.step_time, p.step_theta[i], tr),
            Source::Step => step(self.t, p.step_time, p.step_theta[i]),
        }
    }

    /// The block input `w = [r1, r2, y1, y2]` (rad) at the current point with the angles
    /// `angles`: the reference the feedback law sees (the reference filter's output for IMC,
    /// the raw reference for PID), and the measured, predicted or held angles.
    fn inputs(&self, angles: Angles) -> [f64; NW] {
        let r = match &self.ready {
            Some(ready) => [
                self.reference(ready.reference[0], 0),
                self.reference(ready.reference[1], 1),
            ],
            None => [0, 1].map(|i| self.reference(Source::of(&self.p, i, false), i)),
        };
        let y = match angles {
            Angles::Measured => self.y,
            // Predictors started at rest predict the angles of the last step.
            Angles::Predicted if self.detection.anchored == 0 => self.held_y,
            Angles::Predicted => [self.pred.predicted[0], self.pred.predicted[1]],
            Angles::Held => self.held_y,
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

    /// The point as a read sees it: the cached one if a read made it (the angles a read uses
    /// cannot change while a point is cached: every set, a step and the initialization drop
    /// it), else computed with [`ScaraController::read_angles`] and cached.
    #[inline(always)]
    fn read_point(&mut self) -> &Point {
        if !matches!(self.point, Some(Point { read: true, .. })) {
            self.new_read_point();
        }
        match &self.point {
            Some(point) => point,
            None => unreachable!("the point was just stored"),
        }
    }

    /// [`ScaraController::read_point`] when the cached point is not a read's (out of line).
    #[inline(never)]
    fn new_read_point(&mut self) {
        let angles = self.read_angles();
        self.new_point(angles);
        if let Some(point) = &mut self.point {
            point.read = true;
        }
    }

    /// The block input `w[i]` at the current point, as a read sees it.
    #[inline]
    pub(crate) fn w(&mut self, i: usize) -> f64 {
        if let Some(held) = &self.held {
            return held.w[i];
        }
        self.read_point().w[i]
    }

    /// The torque `τ_i` (`z[i]`, `i < 2`) at the current point, as the master reads it. `w`
    /// and `τ` are computed on the first call after a change and reused until the next:
    /// every setter, `enter/exit_initialization` and `do_step` reset
    /// [`ScaraController::point`], and a deserialized or fresh model starts without it, so
    /// this always equals the recomputation (bit for bit). The read is noted
    /// ([`Calls`]): whether it came before or after the angles were set is what tells the
    /// master's kind. With `master_algorithm = 4` a read after the first step returns the
    /// torques of that step's start.
    #[inline]
    pub(crate) fn tau(&mut self, i: usize) -> f64 {
        if let Some(held) = &self.held {
            return held.tau[i];
        }
        if let Some((tau, _)) = self.last_step {
            self.note_read(tau, [0.0; NW]);
            return tau[i];
        }
        let point = self.read_point();
        let (tau, w) = (point.tau, point.w.into());
        self.note_read(tau, w);
        tau[i]
    }

    /// Notes a read of the torques `tau` (from the block input `w`) at the current point.
    #[inline(always)]
    fn note_read(&mut self, tau: [f64; 2], w: [f64; NW]) {
        if self.calls.angles_set {
            self.calls.read_after_set = true;
        } else if self.calls.read_before_set.is_none() {
            self.calls.read_before_set = Some(EarlyRead { tau, w });
        }
    }

    /// `tau_time`: the communication point the torques a read returns belong to (s): the
    /// current one, or with `master_algorithm = 4` after the first step the start of the last
    /// step. Reading it is noted: the plant then likely sees the stamps.
    #[inline]
    pub(crate) fn tau_time(&mut self) -> f64 {
        if let Some(held) = &self.held {
            return held.tau_time;
        }
        self.detection.stamp_read = true;
        match self.last_step {
            Some((_, t)) => t,
            None => self.t,
        }
    }

    /// The model output `ŷ_i` (`z[2 + i]`) at the current point, computed on the first read
    /// and cached with the point: the rows 2 and 3 of `z = C x + D w` with the same sums in
    /// the same order as the full output, so the same bits.
    #[inline(never)]
    pub(crate) fn model_output(&mut self, i: usize) -> f64 {
        if let Some(held) = &self.held {
            return held.model_output[i];
        }
        let point = self.read_point();
        if let Some(y) = point.model_output {
            return y[i];
        }
        let w = point.w;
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

    /// `w` and `τ` at the current point with `angles`, computed and cached (out of line, so
    /// that the cached case inlines into `fmi2GetReal`).
    #[inline(never)]
    fn new_point(&mut self, angles: Angles) {
        // `w` stays an array of values (in registers) until it is stored in the point.
        let w = self.inputs(angles);
        let tau = match &self.ready {
            Some(ready) => ready.output.tau(&self.x, w),
            None => {
                let z = self.outputs_before_initialization(&w.into());
                [z[0], z[1]]
            }
        };
        self.point = Some(Point {
            angles,
            read: false,
            w: w.into(),
            tau,
            model_output: None,
        });
    }

    /// The step of [`CoSimModel::do_step`] (which undoes what it noted if it fails).
    #[inline(always)]
    fn step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        // The master's `t` may differ from ours within the FMI layer's tolerance: the step
        // starts at the master's.
        if t.to_bits() != self.t.to_bits() {
            self.t = t;
            self.point = None;
        }
        let Some(ready) = self.ready.as_ref() else {
            return Err(ModelError::Error(
                "internal error: controller not initialized".into(),
            ));
        };
        let algorithm = ready.algorithm;
        let slot = step_data(
            &mut self.cache,
            &mut self.cache_next,
            &ready.block,
            &self.p,
            h,
        )
        .map_err(ModelError::Error)?;
        let Some(data) = &self.cache[slot] else {
            return Err(ModelError::Error(
                "internal error: empty discretisation cache".into(),
            ));
        };
        let calls = self.calls;
        let y = Vector2::from(self.y);
        let held = Vector2::from(self.held_y);
        // The predictors advance only at points with a read before the set (and always with
        // `master_delay = 1`); when they start again (`anchored` = 0: after initialization or
        // points without such a read), they start at rest at the angles of the last step.
        let predicting = algorithm == Algorithm::Jacobi
            || (algorithm == Algorithm::Auto && calls.read_before_set.is_some());
        if predicting && self.detection.anchored == 0 {
            self.pred = PredictorState::at_rest(held);
            self.pred_lag0 = self.pred;
        }
        // The automatic detection: the angles set at this point after a read of the torques
        // vote for the hypothesis whose prediction they follow (lag 1: predicted at the last
        // step from the point before; lag 0: from the angles of the point before, which a
        // staggered master sets one step early, and the torques just read).
        let lag0 = match (&data.predictor, calls.read_before_set) {
            (Some(step), Some(early)) if algorithm == Algorithm::Auto => {
                let lag0 = self.pred_lag0.advance(step, held, early.tau.into());
                if calls.angles_set {
                    let one = self.pred.predicted;
                    self.detection
                        .vote(y, one, lag0.predicted, t, &mut self.notes);
                }
                Some(lag0)
            }
            _ => None,
        };
        self.detection
            .observe_calls(algorithm, &calls, t, &mut self.notes);
        // w_k and the torque of the step: with the angles the step uses, or, for a Jacobi
        // master (detected) and torques that depend on the angles at once, the input and
        // torques of the master's read before it set the angles, which the plant holds over
        // the step (as with `master_delay = 1`, the cached point, read in place): the state
        // then follows the torques the plant got. Without that feedthrough the read was the
        // same with the angles set, and the step uses them.
        let early = match calls.applied_early_read() {
            Some(e)
                if algorithm == Algorithm::Auto
                    && self.detection.lag == Lag::One
                    && ready.feedthrough =>
            {
                Some(e)
            }
            _ => None,
        };
        if early.is_none() {
            let angles = self.step_angles();
            if self.point.is_none_or(|p| p.angles != angles) {
                self.new_point(angles);
            }
        }
        let early_w = early.map(|e| SVector::<f64, NW>::from(e.w));
        let (w, tau, data) = match (&early_w, early, &self.point, &self.cache[slot]) {
            (Some(w), Some(e), _, Some(data)) => (w, e.tau, data),
            (None, _, Some(Point { w, tau, .. }), Some(data)) => (w, *tau, data),
            _ => {
                return Err(ModelError::Error(
                    "internal error: no communication point".into(),
                ));
            }
        };
        // The predictors for t + h, from the angles set at t and the torques held over the
        // step: for a Jacobi master the ones it read before setting the angles (with
        // `master_delay = 1`, those of the step). The automatic detection needs them only
        // after a read before the angles were set: a Gauss-Seidel master's step leaves them
        // (they start again at rest, and anchor over two steps, should the master start
        // reading first).
        let predictor = data.predictor.as_ref().filter(|_| predicting);
        let predicted = predictor.map(|step| {
            let applied = match algorithm {
                Algorithm::Jacobi => tau,
                _ => calls.applied_early_read().map_or(tau, |e| e.tau),
            };
            let one = self.pred.advance(step, y, applied.into());
            // The lag-0 hypothesis is the automatic detection's only.
            let zero = (algorithm == Algorithm::Auto)
                .then(|| lag0.unwrap_or_else(|| self.pred_lag0.advance(step, held, tau.into())));
            (one, zero)
        });
        let predicted_finite = predicted
            .as_ref()
            .is_none_or(|(one, zero)| one.is_finite() && zero.is_none_or(|z| z.is_finite()));
        // x_{k+1} = Φ x_k + Γ w_k, in place, only if it and the predictions are finite (the
        // state is left unchanged on either error).
        if !data.step.step_in_place(&mut self.x, w, predicted_finite) {
            return Err(ModelError::Discard(format!(
                "the controller state became non-finite (inputs theta1 = {:?}, theta2 = {:?}, \
                 reference = {:?}, {:?})",
                w[2], w[3], w[0], w[1]
            )));
        }
        if let Some((one, zero)) = predicted {
            if !predicted_finite {
                return Err(ModelError::Discard(format!(
                    "the delay predictor became non-finite (inputs theta1 = {:?}, theta2 = {:?})",
                    self.y[0], self.y[1]
                )));
            }
            self.pred = one;
            if let Some(zero) = zero {
                self.pred_lag0 = zero;
            }
        }
        // The external reference filter, `r_f(t + h) = e^{−h/Tr} r_f(t) + (1 − e^{−h/Tr}) r`
        // with the reference of this point (stepped whatever the reference source: it is part
        // of the FMU state).
        let r = if self.staggered() {
            self.r_held
        } else {
            self.r_in
        };
        let Some(data) = &self.cache[slot] else {
            return Err(ModelError::Error(
                "internal error: empty discretisation cache".into(),
            ));
        };
        for (i, f) in data.filter.iter().enumerate() {
            self.r_f[i] = f.apply(self.r_f[i], r[i]);
        }
        if algorithm == Algorithm::StaggeredControllerFirst {
            self.last_step = Some((tau, t));
        }
        if self.p.reference == ReferenceSource::InternalStep
            && self.r_in != [0.0; 2]
            && !self.detection.reference_warned
        {
            self.detection.reference_warned = true;
            self.notes.push(Note::ReferenceIgnored { r: self.r_in, t });
        }
        // A new communication point (a failed step above changed nothing: its point stands).
        self.detection.stepped(predicting);
        self.held_y = self.y;
        self.r_held = self.r_in;
        self.calls = Calls::default();
        self.point = None;
        self.t = t + h;
        Ok(())
    }
}

/// The slot of `cache` that holds what a step of size `h` of `block` with parameters `p`
/// needs, computed into it if no slot does (no allocation).
fn step_data(
    cache: &mut [Option<StepData>; 2],
    next: &mut usize,
    block: &Block,
    p: &Params,
    h: f64,
) -> Result<usize, String> {
    let is_for_h = |d: &Option<StepData>| d.as_ref().is_some_and(|d| d.h.to_bits() == h.to_bits());
    Ok(match () {
        () if is_for_h(&cache[0]) => 0,
        () if is_for_h(&cache[1]) => 1,
        () => {
            let i = *next;
            fill_step_data(&mut cache[i], block, p, h)?;
            *next = 1 - i;
            i
        }
    })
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
    let predictor = match p.algorithm()? {
        Algorithm::Auto | Algorithm::Jacobi => Some(PredictorStep::new(&nominal(&p.nominal)?, h)?),
        _ => None,
    };
    Ok(StepData {
        h,
        step: block.discretize(h)?.active(),
        predictor,
        filter: [0, 1].map(|j| FilterStep::new(h, p.tr_effective(j).max(0.0))),
    })
}

impl ScaraController {
    /// Computes into the cache what a step of `sample_period` needs (`Φ`, `Γ`: the matrix
    /// exponential of the block; the predictor's matrices; the reference filters'
    /// `e^{−h/Tr}`), once the parameters are fixed (`fmi2ExitInitializationMode`, a restored
    /// initialized state), instead of at the first step of that size: a master that steps at
    /// the sampling period (Model Exchange always; Co-Simulation with the communication step
    /// equal to `sample_period`, 1 ms by default) finds it ready, so that its first
    /// `fmi2DoStep` costs what any step costs (a real-time master's bound). Any other step
    /// size is computed at its first step, as before. The cache is a pure function of the
    /// parameters and the step size, so this changes no result; should the computation fail,
    /// nothing is cached and the first step of that size fails with the same message.
    fn prepare_sample_period(&mut self) {
        if let Some(ready) = &self.ready {
            // An error is the first step's to report (see above).
            let _ = step_data(
                &mut self.cache,
                &mut self.cache_next,
                &ready.block,
                &self.p,
                self.p.sample_period,
            );
        }
    }

    /// The step from `t` to `t + h` of [`CoSimModel::do_step`] (and of a Model Exchange
    /// sample, [`crate::sampled`]): a failed step leaves the model as it was at `t`.
    #[inline(always)]
    pub(crate) fn step_sampled(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        // What the detection learnt at this point (and the notes it queued) is kept only
        // with the step.
        let (detection, notes) = (self.detection, self.notes.len());
        let result = self.step(t, h);
        if result.is_err() {
            self.detection = detection;
            self.notes.truncate(notes);
        }
        result
    }
}

impl CoSimModel for ScaraController {
    const INFO: &'static ModelInfo = &CONTROLLER;

    #[inline(always)]
    fn on_set(&mut self, vr: u32) {
        self.point = None;
        if vr == vr::THETA1 || vr == vr::THETA2 {
            self.calls.angles_set = true;
        }
    }

    fn enter_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.point = None;
        self.t = start_time;
        Ok(())
    }

    fn set_interface(&mut self, interface: Interface) {
        self.me = interface == Interface::ModelExchange;
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.ready = Some(
            Ready::new(&self.p, self.me)
                .map_err(|e| ModelError::Error(format!("parameters rejected: {e}")))?,
        );
        self.x = SVector::zeros();
        self.t = start_time;
        self.t0 = start_time;
        self.held = None;
        // The external reference filter starts in steady state at the initial reference.
        self.r_f = self.r_in;
        // The predictors start from the angles and reference set so far (in initialization
        // mode, or the start values), with the model at rest; so do the held values.
        self.pred = PredictorState::at_rest(self.y.into());
        self.pred_lag0 = self.pred;
        self.held_y = self.y;
        self.r_held = self.r_in;
        self.calls = Calls::default();
        self.detection = Detection::default();
        self.notes = Notes::default();
        self.last_step = None;
        self.cache = [None, None];
        self.prepare_sample_period();
        self.point = None;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        self.step_sampled(t, h)
    }

    #[inline(always)]
    fn has_messages(&self) -> bool {
        !self.notes.is_empty()
    }

    fn take_messages(&mut self, log: &mut dyn FnMut(Severity, std::fmt::Arguments<'_>)) {
        for note in self.notes.take() {
            let severity = if note.is_warning() {
                Severity::Warning
            } else {
                Severity::Info
            };
            note.write(&mut |message| log(severity, message));
        }
    }

    fn write_state(&self, w: &mut StateWriter) {
        // The inputs and parameters are serialized by the export layer (from the variable
        // table); this is the controller's own state, in the order of `Saved`'s list.
        Saved::of(self).write_own_state(w);
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), StateFormatError> {
        // Every input and parameter has been restored by the export layer through the checks
        // of `fmi2SetReal`/`fmi2SetInteger` (finite, min/max of the variable table,
        // `lambda_i`, `N > 0`); the controller's own states (filter, held values, time, x,
        // predictors, the calls of the point) only need to be finite and well-formed.
        let mut s = Saved::default();
        s.read_own_state(r)?;
        s.restore(self)
    }
}

/// The controller's own FMU state, flat: what [`CoSimModel::write_state`] writes, in the
/// order of the `model_state!` list below (the one place of the layout). `Option`s are a
/// value (zeros when `None`) and a flag.
#[derive(Debug, Default)]
struct Saved {
    r_f: [f64; 2],
    r_held: [f64; 2],
    held_y: [f64; 2],
    t: f64,
    last_tau: [f64; 2],
    last_t: f64,
    early_tau: [f64; 2],
    early_w: [f64; NW],
    noise: f64,
    x: [f64; NX],
    pred: [f64; PredictorState::LEN],
    pred_lag0: [f64; PredictorState::LEN],
    last_step_kept: bool,
    angles_set: bool,
    read_before_set: bool,
    read_after_set: bool,
    detection: [u8; Detection::BYTES],
    initialized: bool,
    t0: f64,
    held: Held,
    held_kept: bool,
}

fmi2_export::model_state! {
    Saved |s| {
        finite "theta1_ref_filtered" => s.r_f[0];
        finite "theta2_ref_filtered" => s.r_f[1];
        finite "held theta1_ref" => s.r_held[0];
        finite "held theta2_ref" => s.r_held[1];
        finite "held theta1" => s.held_y[0];
        finite "held theta2" => s.held_y[1];
        finite "time" => s.t;
        finite "last step tau1" => s.last_tau[0];
        finite "last step tau2" => s.last_tau[1];
        finite "last step time" => s.last_t;
        finite "early torque 1" => s.early_tau[0];
        finite "early torque 2" => s.early_tau[1];
        finite "early input r1" => s.early_w[0];
        finite "early input r2" => s.early_w[1];
        finite "early input y1" => s.early_w[2];
        finite "early input y2" => s.early_w[3];
        finite "prediction miss" => s.noise;
        finite[NX] "controller state" => s.x;
        finite[PredictorState::LEN] "delay predictor state" => s.pred;
        finite[PredictorState::LEN] "lag-0 predictor state" => s.pred_lag0;
        bool "last step kept" => s.last_step_kept;
        bool "angles set at this point" => s.angles_set;
        bool "torques read before the angles" => s.read_before_set;
        bool "torques read after the angles" => s.read_after_set;
        u8[Detection::BYTES] "detection byte" => s.detection;
        bool "initialized" => s.initialized;
        finite "start time" => s.t0;
        finite "held tau1" => s.held.tau[0];
        finite "held tau2" => s.held.tau[1];
        finite "held tau_time" => s.held.tau_time;
        finite[NW] "held block input" => s.held.w;
        finite "held model_theta1" => s.held.model_output[0];
        finite "held model_theta2" => s.held.model_output[1];
        bool "outputs held (Model Exchange)" => s.held_kept;
    }
}

impl Saved {
    /// The own state of `c`.
    fn of(c: &ScaraController) -> Saved {
        let (last_tau, last_t) = c.last_step.unwrap_or(([0.0; 2], 0.0));
        let early = c.calls.read_before_set.unwrap_or(EarlyRead {
            tau: [0.0; 2],
            w: [0.0; NW],
        });
        Saved {
            r_f: c.r_f,
            r_held: c.r_held,
            held_y: c.held_y,
            t: c.t,
            last_tau,
            last_t,
            early_tau: early.tau,
            early_w: early.w,
            noise: c.detection.evidence.noise,
            x: c.x.into(),
            pred: c.pred.to_array(),
            pred_lag0: c.pred_lag0.to_array(),
            last_step_kept: c.last_step.is_some(),
            angles_set: c.calls.angles_set,
            read_before_set: c.calls.read_before_set.is_some(),
            read_after_set: c.calls.read_after_set,
            detection: c.detection.to_bytes(),
            initialized: c.ready.is_some(),
            t0: c.t0,
            held: c.held.unwrap_or_default(),
            held_kept: c.held.is_some(),
        }
    }

    /// Puts the state read back into `c`, whose inputs and parameters are restored: checks
    /// what the numbers alone cannot (the detection's flags, a kept last step) and, if the
    /// state was initialized, rebuilds what the parameters decide, exactly as
    /// `fmi2ExitInitializationMode` does.
    fn restore(self, c: &mut ScaraController) -> Result<(), StateFormatError> {
        c.r_f = self.r_f;
        c.r_held = self.r_held;
        c.held_y = self.held_y;
        c.t = self.t;
        c.x = self.x.into();
        c.pred = PredictorState::from_array(self.pred);
        c.pred_lag0 = PredictorState::from_array(self.pred_lag0);
        c.last_step = self.last_step_kept.then_some((self.last_tau, self.last_t));
        c.calls = Calls {
            angles_set: self.angles_set,
            read_before_set: self.read_before_set.then_some(EarlyRead {
                tau: self.early_tau,
                w: self.early_w,
            }),
            read_after_set: self.read_after_set,
        };
        if self.noise < 0.0 {
            return Err(StateFormatError(format!(
                "prediction miss {} < 0",
                self.noise
            )));
        }
        c.detection =
            Detection::from_bytes(self.detection, self.noise).map_err(StateFormatError)?;
        c.notes = Notes::default();
        c.point = None;
        c.t0 = self.t0;
        c.held = self.held_kept.then_some(self.held);
        if c.held.is_some() && !(c.me && self.initialized) {
            return Err(StateFormatError(
                "held outputs belong to an initialized Model Exchange instance only".into(),
            ));
        }
        if self.initialized {
            let ready =
                Ready::new(&c.p, c.me).map_err(|e| StateFormatError(format!("parameters: {e}")))?;
            if c.last_step.is_some() && ready.algorithm != Algorithm::StaggeredControllerFirst {
                return Err(StateFormatError(
                    "a kept last step belongs to master_algorithm = 4 only".into(),
                ));
            }
            c.ready = Some(ready);
            c.prepare_sample_period();
        } else if c.last_step.is_some() {
            return Err(StateFormatError(
                "a kept last step before initialization".into(),
            ));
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

    /// What a step of `sample_period` needs (the discretisation, the predictor's matrices,
    /// the filters' exponentials) is computed at `fmi2ExitInitializationMode` and when an
    /// initialized state is restored, so that the first step at that size computes nothing
    /// (the cache is left as it was) and uses what the step would have computed itself.
    #[test]
    fn the_first_step_at_the_sample_period_finds_its_step_data_ready() {
        let mut c = at_start::<ScaraController>().unwrap();
        let h = c.p.sample_period;
        let for_h = |c: &ScaraController| {
            c.cache
                .iter()
                .flatten()
                .find(|d| d.h.to_bits() == h.to_bits())
                .cloned()
        };
        assert!(for_h(&c).is_none(), "nothing before initialization");
        c.enter_initialization(0.0).unwrap();
        c.exit_initialization(0.0).unwrap();
        let ready = for_h(&c).expect("prepared at initialization");
        let block = &c.ready.as_ref().unwrap().block;
        assert_eq!(ready, new_step_data(block, &c.p, h).unwrap());
        let (cache, next) = (c.cache.clone(), c.cache_next);
        c.do_step(0.0, h).unwrap();
        assert_eq!(
            (&c.cache, c.cache_next),
            (&cache, next),
            "the step computed nothing"
        );
        // Restored from its serialized state, the stepped controller has it ready too.
        let mut sim = Sim::<ScaraController>::new(fmi2_export::Interface::CoSimulation).unwrap();
        sim.model = c.clone();
        let restored = fmu_state::deserialize::<ScaraController>(&fmu_state::serialize(&sim))
            .map_err(|e| e.0)
            .unwrap();
        assert_eq!(for_h(&restored.model), Some(ready));
        // Another step size is computed at its first step, into the other slot.
        c.do_step(h, 2.0 * h).unwrap();
        assert!(c.cache.iter().flatten().any(|d| d.h == 2.0 * h));
        assert_eq!(
            for_h(&c),
            for_h(&restored.model),
            "the sample period's stays"
        );
    }

    /// A serialized state's Integers must lie within their variables' `min`/`max`, as
    /// `fmi2SetInteger` requires: a well-formed payload that carries an out-of-range switch
    /// or filter order (patched into the bytes, the checksum recomputed) is refused, naming
    /// it. The switches are enums in the model, which cannot even hold such a value.
    #[test]
    fn a_state_with_an_out_of_range_integer_is_refused() {
        // The frame: magic 8, version 4, GUID hash 8, length 8; checksum 8 at the end.
        const HEADER: usize = 8 + 4 + 8 + 8;
        let start = at_start::<ScaraController>().unwrap();
        let mut sim = Sim::<ScaraController>::new(fmi2_export::Interface::CoSimulation).unwrap();
        sim.model = start.clone();
        let bytes = fmu_state::serialize(&sim);
        assert!(fmu_state::deserialize::<ScaraController>(&bytes).is_ok());
        let payload = &bytes[HEADER..bytes.len() - 8];
        for (r, v, name) in [
            (vr::MASTER_DELAY, 2_i32, "master_delay"),
            (vr::MODE, 3, "mode"),
            (vr::N1, 7, "n1"),
        ] {
            let mut tampered = payload.to_vec();
            let at = fmu_state::variable_offset::<ScaraController>(name).unwrap();
            tampered[at..at + 4].copy_from_slice(&v.to_le_bytes());
            let e = fmu_state::deserialize::<ScaraController>(
                &fmu_state::frame::<ScaraController>(&tampered),
            )
            .map(|_| ())
            .unwrap_err();
            assert!(e.0.contains(&format!("{name} = {v}")), "{e:?}");
            if r != vr::N1 {
                assert_eq!(start.clone().set_integer(r, v), None, "{name}");
            }
        }
    }
}
