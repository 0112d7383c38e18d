//! Which co-simulation master drives the controller, pinned by the user or detected from
//! what the FMU sees: the order of the master's calls at each communication point and how
//! the measured angles respond to the torques.
//!
//! Four kinds of fixed-step masters couple the controller `C` and the plant `P` (`t_k` the
//! communication points, `G` a read of the torques, `S` a set of the angles, `D` a step):
//!
//! ```text
//! Gauss-Seidel        P.G θ_k, C.S θ_k, C.G τ_k, P.S τ_k, C.D, P.D   C sees S G D: τ_k from θ_k
//! Jacobi              C.G τ, P.G θ_k; C.S θ_k, P.S τ; C.D, P.D       C sees G S D: τ before θ_k
//! staggered, P first  P.S τ, P.D(t_k), P.G θ_k+1, C.S θ_k+1, C.D(t_k), C.G τ       G S D
//! staggered, C first  C.S θ_k, C.D(t_k), C.G τ, P.S τ, P.D(t_k), P.G θ_k+1         G S D
//! ```
//!
//! The controller's own call pattern tells Gauss-Seidel (the angles set before the torques
//! are read) from the other three (read first), but not those three apart. What differs is
//! the *data*: in a Jacobi master the angles set at a point respond to the torques read one
//! point earlier ("lag 1"); in both staggered masters they already respond to the torques
//! read at the same point ("lag 0"). The controller predicts the angles under both
//! hypotheses with its nominal model ([`crate::predictor`]) and, once the torques change
//! enough to tell them apart, takes the one whose prediction the angles follow ([`Evidence::vote`]).
//!
//! The two staggered orders differ only in the plant's clock: plant-first is the
//! Gauss-Seidel loop with the controller's inputs arriving one step early, controller-first
//! the same loop with the plant one step behind. The plant is time-invariant, so no value
//! either FMU sees differs between them: the one difference is *when* (in the plant's time)
//! the controller's reference steps. Only a time stamp that travels with the torques tells
//! them apart: the controller's `tau_time`, connected to the plant's, makes the plant hold a
//! torque of the step's end one step longer (`plant-fmu/scara-plant/src/stamp.rs`), which
//! turns controller-first into a Jacobi loop from the controller's point of view. Without
//! that connection a lag-0 master is taken as plant-first and a warning says so.
//!
//! What the controller then does, per kind (`θ^set` the angles set at this point, `θ^held`
//! those set at the previous one, `θ̂` the one-step prediction, `w_read` the block input of
//! the master's read before it set the angles):
//!
//! | kind | torque read before the angles are set | after | the state steps with |
//! |---|---|---|---|
//! | auto, Gauss-Seidel calls | — | from `θ^set` | `θ^set` |
//! | auto, lag 1 (Jacobi) | from `θ̂` | from `θ^set` (the last read counts) | `w_read` if the torques depend on the angles at once and no read followed the set, else `θ^set` |
//! | auto, lag 0 (staggered); pinned plant-first | from `θ^held` | from `θ^held` | `θ^held` |
//! | pinned Jacobi (`master_delay = 1`) | from `θ̂` | from `θ̂` | `θ̂` |
//! | pinned Gauss-Seidel (`master_delay = 0`) | from `θ^set` | from `θ^set` | `θ^set` |
//! | pinned staggered, controller first | the torque of the last step's start | same | `θ^set` |
//!
//! In automatic mode a read before the set uses `θ̂` only once the master has shown that it
//! reads first ([`Detection::reads_first`]), and the predictors advance only at points with
//! such a read: a Gauss-Seidel master's steps leave them at rest at the angles set.

use nalgebra::Vector2;

use crate::variables::MasterDelay;

fmi2_export::enumerated! {
    /// `master_algorithm` (row `MASTER_ALGORITHM`): the co-simulation master the controller
    /// assumes.
    #[derive(Default)]
    pub enum Algorithm {
        /// Detected from the calls and the angles' response (the default).
        #[default]
        Auto = 0,
        /// The angles of `t_k` are set before the torques are read; direct feedthrough.
        GaussSeidel = 1,
        /// Every output is read before any input is set: the torques act one step late unless
        /// predicted (the one-step Smith predictor of [`crate::predictor`]).
        Jacobi = 2,
        /// Sequential, outputs read after each FMU's step, the plant stepped first: the angles
        /// set before the controller's step from `t_k` are the plant's at `t_{k+1}`.
        StaggeredPlantFirst = 3,
        /// Sequential, the controller stepped first: the torques read after its step to
        /// `t_{k+1}` are held by the plant over `[t_k, t_{k+1}]`.
        StaggeredControllerFirst = 4,
    }
}

/// The values of `master_algorithm` ([`Algorithm`]) and `master_delay` ([`MasterDelay`]) as
/// the Integers a master sets.
pub mod value {
    use super::{Algorithm, MasterDelay};
    pub const AUTO: i32 = Algorithm::Auto as i32;
    pub const GAUSS_SEIDEL: i32 = Algorithm::GaussSeidel as i32;
    pub const JACOBI: i32 = Algorithm::Jacobi as i32;
    pub const STAGGERED_PLANT_FIRST: i32 = Algorithm::StaggeredPlantFirst as i32;
    pub const STAGGERED_CONTROLLER_FIRST: i32 = Algorithm::StaggeredControllerFirst as i32;
    /// `master_delay` left at its start value: `master_algorithm` decides.
    pub const DELAY_UNSET: i32 = MasterDelay::Unset as i32;
}

impl Algorithm {
    /// The algorithm `master_delay` and `master_algorithm` select, or why they contradict
    /// each other: the one place `master_delay` is interpreted. `master_delay`, the older
    /// form, pins Gauss-Seidel (0) or Jacobi (1); set together with `master_algorithm`, both
    /// must say the same.
    pub fn from_params(
        master_delay: MasterDelay,
        master_algorithm: Algorithm,
    ) -> Result<Algorithm, String> {
        let pinned = match master_delay {
            MasterDelay::Unset => return Ok(master_algorithm),
            MasterDelay::GaussSeidel => Algorithm::GaussSeidel,
            MasterDelay::Jacobi => Algorithm::Jacobi,
        };
        if master_algorithm == Algorithm::Auto || master_algorithm == pinned {
            Ok(pinned)
        } else {
            Err(format!(
                "master_delay = {} and master_algorithm = {} contradict each other: set one \
                 of them (master_delay, the older form, means master_algorithm = 1 for 0 and 2 \
                 for 1; leave it at -1)",
                i32::from(master_delay),
                i32::from(master_algorithm)
            ))
        }
    }

    /// The name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Auto => "automatic",
            Algorithm::GaussSeidel => "Gauss-Seidel",
            Algorithm::Jacobi => "Jacobi",
            Algorithm::StaggeredPlantFirst => "staggered, plant first",
            Algorithm::StaggeredControllerFirst => "staggered, controller first",
        }
    }
}

/// How the angles set at a point respond to the torques read (automatic detection).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lag {
    /// To the torques read one point earlier: Gauss-Seidel or Jacobi (the default).
    One,
    /// To the torques read at the same point: a staggered (sequential) master.
    Zero,
}

/// The order of the master's calls at one communication point, as the controller saw it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pattern {
    /// The angles were set, then the torques read (and never before): Gauss-Seidel.
    SetThenRead,
    /// The torques were read before the angles were set, and not after: Jacobi or
    /// staggered.
    ReadThenSet,
    /// The torques were read before and after the angles were set: a Gauss-Seidel master that
    /// records the outputs before its exchange, or a Jacobi master that reads them again after
    /// it (as Ecos). The torques read last count (the outputs as they stand at the step).
    ReadSetRead,
}

impl Pattern {
    fn describe(self) -> &'static str {
        match self {
            Pattern::SetThenRead => "the angles set, then the torques read (Gauss-Seidel)",
            Pattern::ReadThenSet => {
                "the torques read before the angles are set (Jacobi or staggered)"
            }
            Pattern::ReadSetRead => {
                "the torques read before and again after the angles are set (Gauss-Seidel \
                 with a read before the exchange, or Jacobi with a read after it)"
            }
        }
    }

    /// Whether a master may show both patterns in one run without changing its scheme: a
    /// read before and after the set goes with either.
    fn compatible(self, other: Pattern) -> bool {
        self == other || self == Pattern::ReadSetRead || other == Pattern::ReadSetRead
    }
}

/// A read of the torques before the angles of the point were set: what the master got, and
/// the block input it came from (a Jacobi master hands these torques to the plant, so the
/// controller's step must use that input too).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarlyRead {
    /// `[τ1, τ2]` (N·m).
    pub tau: [f64; 2],
    /// `w = [r1, r2, y1, y2]` (rad).
    pub w: [f64; 4],
}

/// The calls of the current communication point that matter.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Calls {
    /// `theta1` or `theta2` set since the last step.
    pub angles_set: bool,
    /// The first read of the torques at this point made before the angles were set.
    pub read_before_set: Option<EarlyRead>,
    /// The torques were read after the angles were set.
    pub read_after_set: bool,
}

impl Calls {
    /// The pattern of these calls, if they show one.
    pub fn pattern(&self) -> Option<Pattern> {
        match (
            self.angles_set,
            self.read_before_set.is_some(),
            self.read_after_set,
        ) {
            (true, true, false) => Some(Pattern::ReadThenSet),
            (true, true, true) => Some(Pattern::ReadSetRead),
            (true, false, true) => Some(Pattern::SetThenRead),
            _ => None,
        }
    }

    /// The read a Jacobi master hands to the plant: the one before the angles were set, unless
    /// the torques were read again after (then the outputs as they stand at the step).
    pub fn applied_early_read(&self) -> Option<EarlyRead> {
        match self.read_after_set {
            true => None,
            false => self.read_before_set,
        }
    }
}

/// A decisive vote needs the predictions of the two hypotheses to differ by more than this,
/// relative to `1 + |θ|` (rad): far above rounding, far below any torque's effect.
pub const SEPARATION_FLOOR: f64 = 1e-12;

/// ... and by more than this many times the model's recent miss ([`Evidence::noise`]): the two
/// predictions differ by the effect of the change of the torques over one step, `Γ_p Δτ`,
/// while the nominal model misses the nonlinear plant by what it leaves out. At a step of the
/// reference the first is thousands of times the second; in a smooth motion the two are
/// alike, and the angles cannot tell the hypotheses apart.
pub const SEPARATION_OVER_NOISE: f64 = 10.0;

/// A vote goes to the hypothesis whose prediction misses the angles by less than this
/// fraction of the other's miss (the nominal model may be off the plant by tens of percent
/// and still decide).
pub const VOTE_RATIO: f64 = 0.5;

/// [`VOTE_RATIO`] before the predictors know the angles' rate ([`WARM_UP`]): they assume the
/// robot was at rest, and only a miss this much smaller than the other's shows that it was.
pub const WARM_UP_VOTE_RATIO: f64 = 0.1;

/// Per point, the model's recent miss decays by this factor (a memory of about 100 points).
pub const NOISE_DECAY: f64 = 0.99;

/// Decisive votes against the current lag that switch it (a master's kind does not change
/// within a run; a few in a row rule out a fluke).
pub const VOTES_TO_SWITCH: u8 = 3;

/// How well the nominal model has been predicting the angles lately: the larger of the
/// better hypothesis' miss at this point and the decayed value of the last (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evidence {
    pub noise: f64,
}

impl Evidence {
    /// The lag the angles `y` set at this point vote for, given the prediction under lag 1
    /// (`one`: made at the last step from the angles of the previous point) and under lag 0
    /// (`zero`: one step on, with the torques read at this point), or `None` if they do not
    /// tell (the torques did not change enough against the model's recent miss, or neither
    /// prediction fits clearly). Then takes this point's miss into the noise. `warm`: the
    /// predictors know the rate ([`WARM_UP`]); before, a vote needs
    /// [`WARM_UP_VOTE_RATIO`] and the miss is not taken into the noise.
    pub fn vote(
        &mut self,
        y: Vector2<f64>,
        one: Vector2<f64>,
        zero: Vector2<f64>,
        warm: bool,
    ) -> Option<Lag> {
        let separation = (one - zero).amax();
        let (miss_one, miss_zero) = ((y - one).amax(), (y - zero).amax());
        let noise = self.noise;
        let ratio = if warm {
            self.noise = (NOISE_DECAY * noise).max(miss_one.min(miss_zero));
            VOTE_RATIO
        } else {
            WARM_UP_VOTE_RATIO
        };
        if !(separation > SEPARATION_FLOOR * (1.0 + y.amax())
            && separation > SEPARATION_OVER_NOISE * noise)
        {
            return None;
        }
        if miss_zero < ratio * miss_one {
            Some(Lag::Zero)
        } else if miss_one < ratio * miss_zero {
            Some(Lag::One)
        } else {
            None
        }
    }
}

/// A message for the master's logger, kept as plain data until the export layer asks
/// (`CoSimModel::take_messages`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Note {
    /// The first point that showed a call pattern (Info).
    Pattern { pattern: Pattern, t: f64 },
    /// The first decision on the lag (Info; lag 0 without a read of `tau_time`: Warning).
    Lag { lag: Lag, t: f64, stamped: bool },
    /// The call pattern changed (Warning).
    PatternChanged { from: Pattern, to: Pattern, t: f64 },
    /// The lag changed after [`VOTES_TO_SWITCH`] votes (Warning).
    LagChanged { lag: Lag, t: f64 },
    /// A pinned algorithm the calls contradict (Info: the user chose it).
    PinnedMismatch {
        pinned: Algorithm,
        pattern: Pattern,
        t: f64,
    },
    /// `theta1_ref`/`theta2_ref` are driven while `reference = 1` ignores them (Warning).
    ReferenceIgnored { r: [f64; 2], t: f64 },
}

impl Note {
    /// Whether this note is a warning (else information).
    pub fn is_warning(&self) -> bool {
        match self {
            Note::Lag { lag, stamped, .. } => *lag == Lag::Zero && !stamped,
            Note::PatternChanged { .. } | Note::LagChanged { .. } => true,
            Note::ReferenceIgnored { .. } => true,
            Note::Pattern { .. } | Note::PinnedMismatch { .. } => false,
        }
    }

    /// The message.
    pub fn write(&self, f: &mut dyn FnMut(std::fmt::Arguments<'_>)) {
        match *self {
            Note::Pattern {
                pattern: Pattern::SetThenRead,
                t,
            } => f(format_args!(
                "master_algorithm = automatic: at t = {t:?} the angles were set before the \
                 torques were read: a Gauss-Seidel master; the torques use the angles of the \
                 same point (direct feedthrough)"
            )),
            Note::Pattern {
                pattern: Pattern::ReadSetRead,
                t,
            } => f(format_args!(
                "master_algorithm = automatic: at t = {t:?} the torques were read before and \
                 again after the angles were set: a Gauss-Seidel master that also reads before \
                 its exchange, or a Jacobi master that reads again after it (as Ecos); the \
                 torques read last, from the angles set, count; if this is a Jacobi master, \
                 set master_algorithm = 2 to compensate its delay exactly"
            )),
            Note::Pattern {
                pattern: Pattern::ReadThenSet,
                t,
            } => f(format_args!(
                "master_algorithm = automatic: at t = {t:?} the torques were read before the \
                 angles were set: a Jacobi or staggered master; a torque read before the angles \
                 uses them predicted one step ahead by the nominal model, until their response \
                 tells which kind it is"
            )),
            Note::Lag {
                lag: Lag::One, t, ..
            } => f(format_args!(
                "master_algorithm = automatic: from t = {t:?} the angles respond to the torques \
                 one point later: a Jacobi master (or Gauss-Seidel); the torques read before \
                 the angles are set use the one-step prediction (delay compensation)"
            )),
            Note::Lag {
                lag: Lag::Zero,
                t,
                stamped: true,
            } => f(format_args!(
                "master_algorithm = automatic: from t = {t:?} the angles set at a point already \
                 respond to the torques read there: a staggered (sequential) master that steps \
                 the plant first (the torques' time stamp tau_time is read, so a \
                 controller-first order would show as Jacobi); each step uses the angles set \
                 at the point before, which belong to it"
            )),
            Note::Lag {
                lag: Lag::Zero,
                t,
                stamped: false,
            } => f(format_args!(
                "master_algorithm = automatic: from t = {t:?} the angles set at a point already \
                 respond to the torques read there: a staggered (sequential) master. Assuming \
                 it steps the plant before the controller: which of the two it steps first \
                 cannot be seen from the controller's calls or values. If it steps the \
                 controller first, the response runs one communication step ahead: connect \
                 controller.tau_time to plant.tau_time (the SSP archives do), or set \
                 master_algorithm = 4"
            )),
            Note::PatternChanged { from, to, t } => f(format_args!(
                "master_algorithm = automatic: at t = {t:?} the master's calls changed from {} \
                 to {}; the controller follows the new order",
                from.describe(),
                to.describe()
            )),
            Note::LagChanged { lag, t } => f(format_args!(
                "master_algorithm = automatic: at t = {t:?} the angles' response changed to {}: \
                 the master changed its scheme within the run; the controller follows it",
                match lag {
                    Lag::One => "the torques of one point earlier (Jacobi)",
                    Lag::Zero => "the torques of the same point (staggered)",
                }
            )),
            Note::PinnedMismatch { pinned, pattern, t } => f(format_args!(
                "master_algorithm is pinned to {} but at t = {t:?} the master's calls were {}; \
                 the pinned setting stays in force (leave master_delay at -1 and \
                 master_algorithm at 0 to have it detected)",
                pinned.name(),
                pattern.describe()
            )),
            Note::ReferenceIgnored { r, t } => f(format_args!(
                "theta1_ref = {:?}, theta2_ref = {:?} are set (at t = {t:?}) but reference = 1 \
                 (the internal step) ignores them: set reference = 2 to follow them (for \
                 ScaraTrajectory.ssp, apply its parameter set default)",
                r[0], r[1]
            )),
        }
    }
}

/// At most this many notes wait for the logger (one step produces at most three).
pub const NOTES: usize = 4;

/// The notes waiting for the logger, oldest first (no allocation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Notes {
    notes: [Option<Note>; NOTES],
}

impl Notes {
    /// Adds `note` (dropped if the queue is full: the export layer empties it every step).
    pub fn push(&mut self, note: Note) {
        if let Some(slot) = self.notes.iter_mut().find(|n| n.is_none()) {
            *slot = Some(note);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.notes[0].is_none()
    }

    /// How many notes wait.
    pub fn len(&self) -> usize {
        self.notes.iter().take_while(|n| n.is_some()).count()
    }

    /// Forgets the notes after the first `len`.
    pub fn truncate(&mut self, len: usize) {
        for n in self.notes.iter_mut().skip(len) {
            *n = None;
        }
    }

    /// The notes in order, emptying the queue.
    pub fn take(&mut self) -> impl Iterator<Item = Note> {
        std::mem::take(&mut self.notes).into_iter().flatten()
    }
}

/// What the automatic detection knows, carried from point to point (part of the FMU state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// The lag in force.
    pub lag: Lag,
    /// Whether a decisive vote has been seen (the first one sets the lag and is logged).
    pub decided: bool,
    /// Decisive votes in a row against `lag`.
    pub contrary: u8,
    /// The first call pattern seen, and the one of the last point that showed one.
    pub first_pattern: Option<Pattern>,
    pub last_pattern: Option<Pattern>,
    /// Whether a change of pattern or lag has been logged (once each).
    pub pattern_change_logged: bool,
    pub lag_change_logged: bool,
    /// The master has read `tau_time` (then the plant is likely to see the stamps).
    pub stamp_read: bool,
    /// The ignored-reference warning has been logged.
    pub reference_warned: bool,
    /// The model's recent miss.
    pub evidence: Evidence,
    /// Steps since initialization, up to [`WARM_UP`] (the first point is not classified).
    pub steps: u8,
    /// Steps since the predictors last started at rest, up to [`WARM_UP`]: they know the
    /// angles' rate only from the second increment on, so the first points after a start
    /// cannot vote with the usual ratio.
    pub anchored: u8,
}

/// Steps after initialization before the angles may vote: a prediction for `t_k` rests on
/// the increments over the two steps before it.
pub const WARM_UP: u8 = 2;

impl Default for Detection {
    fn default() -> Self {
        Detection {
            lag: Lag::One,
            decided: false,
            contrary: 0,
            first_pattern: None,
            last_pattern: None,
            pattern_change_logged: false,
            lag_change_logged: false,
            stamp_read: false,
            reference_warned: false,
            evidence: Evidence::default(),
            steps: 0,
            anchored: 0,
        }
    }
}

impl Detection {
    /// Takes note of the calls of a point at time `t` whose step is about to run, for a
    /// controller whose algorithm is `algorithm` (notes only; the pinned ones never change).
    /// The first point after initialization is left out: masters commonly read the outputs
    /// there to record the initial values before their first exchange.
    #[inline(always)]
    pub fn observe_calls(
        &mut self,
        algorithm: Algorithm,
        calls: &Calls,
        t: f64,
        notes: &mut Notes,
    ) {
        let Some(pattern) = calls.pattern().filter(|_| self.steps > 0) else {
            return;
        };
        // The usual point: the pattern of the last one.
        if self.last_pattern == Some(pattern) {
            return;
        }
        self.new_pattern(algorithm, pattern, t, notes);
    }

    /// [`Detection::observe_calls`] for a point whose pattern differs from the last one's
    /// (out of line: it happens once or twice a run).
    #[cold]
    #[inline(never)]
    fn new_pattern(&mut self, algorithm: Algorithm, pattern: Pattern, t: f64, notes: &mut Notes) {
        match self.first_pattern {
            None => {
                self.first_pattern = Some(pattern);
                let expected = match algorithm {
                    Algorithm::Auto => None,
                    Algorithm::GaussSeidel => Some(Pattern::SetThenRead),
                    _ => Some(Pattern::ReadThenSet),
                };
                match expected {
                    None => notes.push(Note::Pattern { pattern, t }),
                    Some(e) if !e.compatible(pattern) => notes.push(Note::PinnedMismatch {
                        pinned: algorithm,
                        pattern,
                        t,
                    }),
                    Some(_) => {}
                }
            }
            Some(_) => {
                if let Some(last) = self.last_pattern
                    && !last.compatible(pattern)
                    && algorithm == Algorithm::Auto
                    && !self.pattern_change_logged
                {
                    self.pattern_change_logged = true;
                    notes.push(Note::PatternChanged {
                        from: last,
                        to: pattern,
                        t,
                    });
                }
            }
        }
        self.last_pattern = Some(pattern);
    }

    /// The vote of the angles `y` set at the point `t` for the predictions `one` (lag 1) and
    /// `zero` (lag 0) ([`Evidence::vote`]), once warmed up, and its effect
    /// ([`Detection::apply_vote`]).
    pub fn vote(
        &mut self,
        y: Vector2<f64>,
        one: Vector2<f64>,
        zero: Vector2<f64>,
        t: f64,
        notes: &mut Notes,
    ) {
        let vote = self.evidence.vote(y, one, zero, self.anchored >= WARM_UP);
        self.apply_vote(vote, t, notes);
    }

    /// Whether the master reads the torques before it sets the angles (the last point that
    /// showed a pattern): only then does a read before the set stand for the torques the
    /// plant gets next, and uses the predicted angles. A master that has not set the angles
    /// since (or never read the torques before setting them) gets the angles as they are.
    pub fn reads_first(&self) -> bool {
        matches!(
            self.last_pattern,
            Some(Pattern::ReadThenSet | Pattern::ReadSetRead)
        )
    }

    /// Counts a step (up to [`WARM_UP`]); `predicted`: the predictors advanced with it (else
    /// they start at rest again).
    pub fn stepped(&mut self, predicted: bool) {
        self.steps = self.steps.saturating_add(1).min(WARM_UP);
        self.anchored = match predicted {
            true => self.anchored.saturating_add(1).min(WARM_UP),
            false => 0,
        };
    }

    /// Applies a vote (automatic detection only) at time `t`.
    pub fn apply_vote(&mut self, vote: Option<Lag>, t: f64, notes: &mut Notes) {
        let Some(lag) = vote else {
            return;
        };
        if !self.decided {
            self.decided = true;
            self.lag = lag;
            self.contrary = 0;
            notes.push(Note::Lag {
                lag,
                t,
                stamped: self.stamp_read,
            });
            return;
        }
        if lag == self.lag {
            self.contrary = 0;
            return;
        }
        self.contrary += 1;
        if self.contrary >= VOTES_TO_SWITCH {
            self.lag = lag;
            self.contrary = 0;
            if !self.lag_change_logged {
                self.lag_change_logged = true;
                notes.push(Note::LagChanged { lag, t });
            }
        }
    }

    /// How many bytes [`Detection::to_bytes`] gives.
    pub const BYTES: usize = 11;

    /// The flags as bytes, for the FMU state (with `evidence.noise` as a number).
    pub fn to_bytes(&self) -> [u8; Self::BYTES] {
        let pattern = |p: Option<Pattern>| match p {
            None => 0,
            Some(Pattern::SetThenRead) => 1,
            Some(Pattern::ReadThenSet) => 2,
            Some(Pattern::ReadSetRead) => 3,
        };
        [
            u8::from(self.lag == Lag::Zero),
            u8::from(self.decided),
            self.contrary,
            pattern(self.first_pattern),
            pattern(self.last_pattern),
            u8::from(self.pattern_change_logged),
            u8::from(self.lag_change_logged),
            u8::from(self.stamp_read),
            u8::from(self.reference_warned),
            self.steps,
            self.anchored,
        ]
    }

    /// The inverse of [`Detection::to_bytes`] with the evidence's `noise`, or why the bytes
    /// are not one.
    pub fn from_bytes(b: [u8; Self::BYTES], noise: f64) -> Result<Detection, String> {
        let flag = |v: u8, what: &str| match v {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(format!("{what}: {v} is not a boolean")),
        };
        let pattern = |v: u8, what: &str| match v {
            0 => Ok(None),
            1 => Ok(Some(Pattern::SetThenRead)),
            2 => Ok(Some(Pattern::ReadThenSet)),
            3 => Ok(Some(Pattern::ReadSetRead)),
            _ => Err(format!("{what}: {v} is not a call pattern")),
        };
        if b[9] > WARM_UP || b[10] > WARM_UP {
            return Err(format!("steps: {} or {} is above {WARM_UP}", b[9], b[10]));
        }
        if b[2] >= VOTES_TO_SWITCH {
            return Err(format!(
                "contrary votes: {} is not below {VOTES_TO_SWITCH}",
                b[2]
            ));
        }
        Ok(Detection {
            lag: if flag(b[0], "lag")? {
                Lag::Zero
            } else {
                Lag::One
            },
            decided: flag(b[1], "decided")?,
            contrary: b[2],
            first_pattern: pattern(b[3], "first pattern")?,
            last_pattern: pattern(b[4], "last pattern")?,
            pattern_change_logged: flag(b[5], "pattern change logged")?,
            lag_change_logged: flag(b[6], "lag change logged")?,
            stamp_read: flag(b[7], "tau_time read")?,
            reference_warned: flag(b[8], "reference warned")?,
            evidence: Evidence { noise },
            steps: b[9],
            anchored: b[10],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn master_delay_pins_and_must_agree() {
        use Algorithm::*;
        let from = |d: i32, a: i32| {
            Algorithm::from_params(MasterDelay::try_from(d)?, Algorithm::try_from(a)?)
        };
        assert_eq!(from(-1, 0), Ok(Auto));
        assert_eq!(from(0, 0), Ok(GaussSeidel));
        assert_eq!(from(1, 0), Ok(Jacobi));
        assert_eq!(from(1, value::JACOBI), Ok(Jacobi));
        assert_eq!(
            from(-1, value::STAGGERED_CONTROLLER_FIRST),
            Ok(StaggeredControllerFirst)
        );
        let e = from(0, value::STAGGERED_PLANT_FIRST).unwrap_err();
        assert!(e.contains("contradict"), "{e}");
        assert!(from(2, 0).is_err());
        assert!(from(-1, 5).is_err());
    }

    #[test]
    fn votes_need_separated_predictions_and_a_clear_winner() {
        let v = |y: f64, one: f64, zero: f64| {
            let mut e = Evidence::default();
            e.vote(
                Vector2::new(y, 0.0),
                Vector2::new(one, 0.0),
                Vector2::new(zero, 0.0),
                true,
            )
        };
        // Identical predictions (the torques did not change): no vote.
        assert_eq!(v(1.0, 1.0, 1.0), None);
        assert_eq!(v(1.0, 1.0, 1.0 + 1e-13), None);
        // The angles follow one prediction, up to a 30 % model error.
        assert_eq!(v(1.0, 1.0, 1.001), Some(Lag::One));
        assert_eq!(v(1.001, 1.0, 1.001), Some(Lag::Zero));
        assert_eq!(v(1.0003, 1.0, 1.001), Some(Lag::One));
        assert_eq!(v(1.0007, 1.0, 1.001), Some(Lag::Zero));
        // Halfway: no vote.
        assert_eq!(v(1.0005, 1.0, 1.001), None);
        // Beyond both: the nearer wins only if clearly nearer.
        assert_eq!(v(1.01, 1.0, 1.001), None);
    }

    #[test]
    fn a_separation_within_the_models_recent_miss_does_not_vote() {
        let mut e = Evidence::default();
        let x = |a: f64| Vector2::new(a, 0.0);
        // The model missed by 1e-6 at the last point: a separation of 5e-6 does not tell.
        e.noise = 1e-6;
        assert_eq!(e.vote(x(5e-6), x(0.0), x(5e-6), true), None);
        // One of 1e-4 does.
        assert_eq!(e.vote(x(1e-4), x(0.0), x(1e-4), true), Some(Lag::Zero));
        // The miss decays, and grows with a worse one.
        assert_eq!(e.noise, NOISE_DECAY * NOISE_DECAY * 1e-6);
        e.vote(x(1e-3), x(0.0), x(0.9e-3), true);
        let noise = e.noise;
        assert!((noise - 1e-4).abs() < 1e-18, "{noise:e}");
        // Before the warm-up: a stricter ratio, and the noise stays.
        assert_eq!(e.vote(x(8e-2), x(0.0), x(1e-1), false), None);
        assert_eq!(e.vote(x(9.95e-2), x(0.0), x(1e-1), false), Some(Lag::Zero));
        assert_eq!(e.noise, noise);
    }

    #[test]
    fn the_first_vote_decides_and_three_contrary_ones_switch() {
        let mut d = Detection::default();
        let mut notes = Notes::default();
        d.apply_vote(None, 0.0, &mut notes);
        assert!(!d.decided && notes.is_empty());
        d.apply_vote(Some(Lag::Zero), 0.1, &mut notes);
        assert_eq!(d.lag, Lag::Zero);
        assert!(matches!(
            notes.take().next(),
            Some(Note::Lag { lag: Lag::Zero, .. })
        ));
        d.apply_vote(Some(Lag::One), 0.2, &mut notes);
        d.apply_vote(Some(Lag::One), 0.3, &mut notes);
        d.apply_vote(Some(Lag::Zero), 0.4, &mut notes);
        assert_eq!((d.lag, d.contrary), (Lag::Zero, 0));
        for k in 0..3 {
            d.apply_vote(Some(Lag::One), 0.5 + f64::from(k), &mut notes);
        }
        assert_eq!(d.lag, Lag::One);
        let n: Vec<Note> = notes.take().collect();
        assert!(
            matches!(n[..], [Note::LagChanged { lag: Lag::One, .. }]),
            "{n:?}"
        );
        assert_eq!(Detection::from_bytes(d.to_bytes(), d.evidence.noise), Ok(d));
    }

    #[test]
    fn a_lag_zero_decision_warns_unless_the_stamp_is_read() {
        let note = |stamped| Note::Lag {
            lag: Lag::Zero,
            t: 0.1,
            stamped,
        };
        assert!(!note(true).is_warning());
        assert!(note(false).is_warning());
        let mut text = String::new();
        note(false).write(&mut |a| text = a.to_string());
        assert!(
            text.contains("master_algorithm = 4") && text.contains("tau_time"),
            "{text}"
        );
    }
}
