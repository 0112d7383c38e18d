//! What ScaraController's documentation (`controller-fmu/README.md`, and for its warnings
//! `controller-fmu/scara-controller/src/schedule.rs`: `Note::is_warning`) adds to the generic FMI
//! 2.0 rules of the conformance oracle: the answers that depend on its numerics, and the
//! warnings its steps give. Used by `tests/call_sequences.rs` and the fuzz target
//! `controller_calls` (`#[path]`).
//!
//! The warnings (`fmi2DoStep` returns `fmi2Warning` and logs each, with logging on or off;
//! the step itself succeeded). Counted per run (from `fmi2ExitInitializationMode` on; an FMU
//! state carries what has been given):
//!
//! - **ignored reference**: `theta1_ref` or `theta2_ref` is non-zero at a step while
//!   `reference = 1` (the internal step ignores them): at the first such step of the run,
//!   always, then never again;
//! - **order changed** (automatic mode, `master_delay = -1` and `master_algorithm = 0`): at
//!   each communication point but the first after initialization (where masters commonly
//!   read the outputs to record them) the controller notes whether the torques `tau1`/`tau2`
//!   were read before the angles `theta1`/`theta2` were set and not after (*read-then-set*:
//!   Jacobi or staggered), only after (*set-then-read*: Gauss-Seidel), or both
//!   (*read-set-read*: either kind, as Ecos); a point with no set or no read shows none. At
//!   the first step of the run whose point shows set-then-read after a point that showed
//!   read-then-set, or the reverse (read-set-read goes with both): always, then never again;
//! - **staggered without a stamp** (automatic mode): the first decisive vote of the angles'
//!   response, made at a point where the torques were read before the angles were set
//!   (read-then-set or read-set-read, the first point included), decides the lag; if it is
//!   "lag 0" (a staggered master) and the master has not read `tau_time` in the run, a
//!   warning. Whether a vote is decisive depends on the numbers (the torques must change
//!   enough), so such a step *may* warn: only at a voting point, at most once, and not once
//!   `tau_time` was read unless it is the next warning;
//! - **lag switched** (automatic mode): after the lag is decided, three decisive contrary
//!   votes (at three further read-then-set points) switch it, with a warning, at most once:
//!   such a step *may* warn from the fourth voting point of the run on (the third after the
//!   point of a "staggered without a stamp" warning).
//!
//! Any other step gives no warning.

use fmi2_conformance::oracle::{Abstract, Expect, ModelRules, Value, Warnings};
use model_description::ModelInfo;

/// ScaraController's rules.
#[derive(Debug)]
pub struct ControllerRules;

/// The rules the tests and the fuzz target use.
pub const RULES: ControllerRules = ControllerRules;

/// The flags of the rules' bookkeeping ([`fmi2_conformance::oracle::Memo`]).
mod flag {
    /// `theta1` or `theta2` set since the last step.
    pub(super) const ANGLES_SET: u64 = 1;
    /// `tau1` or `tau2` read before the angles were set, since the last step.
    pub(super) const READ_BEFORE_SET: u64 = 1 << 1;
    /// ... read after the angles were set.
    pub(super) const READ_AFTER_SET: u64 = 1 << 2;
    /// `tau_time` read in this run.
    pub(super) const STAMP_READ: u64 = 1 << 3;
    /// The ignored-reference warning given.
    pub(super) const REFERENCE_WARNED: u64 = 1 << 4;
    /// The last pattern shown: set-then-read, read-then-set, read-set-read.
    pub(super) const LAST_SET_THEN_READ: u64 = 1 << 5;
    pub(super) const LAST_READ_THEN_SET: u64 = 1 << 6;
    pub(super) const LAST_READ_SET_READ: u64 = 1 << 8;
    /// The order-changed warning given.
    pub(super) const ORDER_WARNED: u64 = 1 << 7;
    /// A step of the run succeeded (the first point is not classified).
    pub(super) const STEPPED: u64 = 1 << 9;
}

/// The counters of the bookkeeping.
mod counter {
    /// Points with a read before the set stepped in automatic mode (the votes of the angles).
    pub(super) const VOTES: usize = 0;
    /// The vote warnings given: 0, 1 (the first: "staggered without a stamp", or a "lag
    /// switched" after a silent decision), 2 (no more possible).
    pub(super) const VOTE_WARNINGS: usize = 1;
    /// [`VOTES`] up to the step of the first vote warning.
    pub(super) const VOTES_AT_FIRST_WARNING: usize = 2;
}

/// Decisive votes against the lag in force that switch it (`schedule::VOTES_TO_SWITCH`).
const VOTES_TO_SWITCH: u32 = 3;

/// A point's call pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pattern {
    SetThenRead,
    ReadThenSet,
    ReadSetRead,
}

impl Pattern {
    /// Whether a master may show both in one run without changing its order.
    fn compatible(self, other: Pattern) -> bool {
        self == other || self == Pattern::ReadSetRead || other == Pattern::ReadSetRead
    }
}

fn int(info: &ModelInfo, a: &Abstract, name: &str) -> Option<i32> {
    match a.value(info, name)? {
        Value::Int(x) => Some(x),
        _ => None,
    }
}

/// `master_delay = -1` and `master_algorithm = 0`: the master's kind is detected.
fn automatic(info: &ModelInfo, a: &Abstract) -> bool {
    int(info, a, "master_delay") == Some(-1) && int(info, a, "master_algorithm") == Some(0)
}

/// The pattern of the calls since the last step, if they show one.
fn pattern(a: &Abstract) -> Option<Pattern> {
    let m = &a.memo;
    match (
        m.has(flag::ANGLES_SET),
        m.has(flag::READ_BEFORE_SET),
        m.has(flag::READ_AFTER_SET),
    ) {
        (true, true, false) => Some(Pattern::ReadThenSet),
        (true, true, true) => Some(Pattern::ReadSetRead),
        (true, false, true) => Some(Pattern::SetThenRead),
        _ => None,
    }
}

/// The pattern the point classifies: none at the first point of the run.
fn classified(a: &Abstract) -> Option<Pattern> {
    pattern(a).filter(|_| a.memo.has(flag::STEPPED))
}

/// Whether the angles vote at this point: they were set after a read of the torques.
fn votes(a: &Abstract) -> bool {
    matches!(
        pattern(a),
        Some(Pattern::ReadThenSet | Pattern::ReadSetRead)
    )
}

fn last_pattern(a: &Abstract) -> Option<Pattern> {
    if a.memo.has(flag::LAST_SET_THEN_READ) {
        Some(Pattern::SetThenRead)
    } else if a.memo.has(flag::LAST_READ_THEN_SET) {
        Some(Pattern::ReadThenSet)
    } else if a.memo.has(flag::LAST_READ_SET_READ) {
        Some(Pattern::ReadSetRead)
    } else {
        None
    }
}

/// The warnings a step of the run in `a` gives for sure: (ignored reference, order changed).
fn certain_warnings(info: &ModelInfo, a: &Abstract) -> (bool, bool) {
    let reference = int(info, a, "reference") == Some(1)
        && ["theta1_ref", "theta2_ref"]
            .iter()
            .any(|n| a.real(info, n).is_some_and(|x| x != 0.0))
        && !a.memo.has(flag::REFERENCE_WARNED);
    let order = automatic(info, a)
        && !a.memo.has(flag::ORDER_WARNED)
        && matches!((classified(a), last_pattern(a)), (Some(p), Some(l)) if !p.compatible(l));
    (reference, order)
}

/// Whether a step of the run in `a` may give a vote warning.
fn vote_warning_possible(info: &ModelInfo, a: &Abstract) -> bool {
    if !automatic(info, a) || !votes(a) {
        return false;
    }
    let votes = a.memo.counters[counter::VOTES];
    match a.memo.counters[counter::VOTE_WARNINGS] {
        // The first decision without a stamp, or a switch after a silent decision (one vote,
        // then this one the third contrary).
        0 => !a.memo.has(flag::STAMP_READ) || votes >= VOTES_TO_SWITCH,
        // A switch: three contrary votes after the decision, this one the third.
        1 => votes >= a.memo.counters[counter::VOTES_AT_FIRST_WARNING] + VOTES_TO_SWITCH - 1,
        _ => false,
    }
}

impl ModelRules for ControllerRules {
    /// With moderate parameters (nominal masses, lengths and inertias within 1e-3..1e3,
    /// friction and PID gains within 0..1e3, lambda within 1e-3..1e3, N within 1e-3..1e4)
    /// ExitInitializationMode must succeed; otherwise it may refuse them.
    fn exit_init(&self, info: &ModelInfo, a: &Abstract) -> Expect {
        let within = |name: &str, lo: f64, hi: f64| {
            a.real(info, name).is_some_and(|x| (lo..=hi).contains(&x))
        };
        let all = |names: &[&str], lo: f64, hi: f64| names.iter().all(|n| within(n, lo, hi));
        let moderate = all(&["m1", "m2", "l1", "l2", "h1", "h2"], 1e-3, 1e3)
            && all(&["f1", "f2"], 0.0, 1e3)
            && all(&["lambda1", "lambda2"], 1e-3, 1e3)
            && within("N", 1e-3, 1e4)
            && all(&["Kp1", "Ki1", "Kd1", "Kp2", "Ki2", "Kd2"], 0.0, 1e3);
        if moderate {
            Expect::OK
        } else {
            Expect::OK.or(Expect::ERROR)
        }
    }

    /// A calm step (start parameters, inputs within 10 rad, h <= 1 s) must succeed. A step so
    /// long that ‖A‖·h > 1e14 cannot be discretised: Error (README). With the start
    /// parameters ‖A‖ < 1e5, so any h <= 1e9 s is fine there; otherwise the answer depends on
    /// the parameters. (Whether a success is OK or Warning: [`ControllerRules::step_warnings`].)
    fn step(&self, info: &ModelInfo, a: &Abstract, h: f64) -> Option<(Expect, bool)> {
        let calm = a.calm && a.parameters_at_start(info) && small_inputs(info, a) && h <= 1.0;
        let expect = if calm {
            Expect::OK
        } else if a.parameters_at_start(info) && h <= 1e9 {
            Expect::OK.or(Expect::DISCARD)
        } else {
            Expect::OK.or(Expect::DISCARD).or(Expect::ERROR)
        };
        Some((expect, calm))
    }

    /// The warnings of the module documentation: the ignored reference and the changed order
    /// for sure, a vote warning possibly.
    /// Model Exchange: the controller samples its inputs at the events, where the reference
    /// warning of a run (angle references set but `reference` = 1 ignoring them) may be
    /// given: at most one Warning message per update. (The once-per-run bookkeeping of
    /// [`ModelRules::stepped`] is Co-Simulation's; in ME the master's order is not judged:
    /// `master_delay` and `master_algorithm` are ignored there.)
    /// Model Exchange: the update at an event succeeds while the time is not past the next
    /// sample the last update announced (`fmi2NewDiscreteStates`' `nextEventTime`; an event
    /// of another FMU in between changes nothing); past it (the importer skipped the time
    /// event) it is refused ("the time event at t = … (a sample) was passed"), which the
    /// oracle, without the controller's hold, accepts either way, as before any update.
    fn new_discrete_states(&self, _info: &ModelInfo, a: &Abstract) -> Expect {
        match a.next_event {
            Some(te) if a.time <= te + 1e-9 * te.abs().max(1.0) => Expect::OK,
            _ => Expect::OK.or(Expect::ERROR),
        }
    }

    /// Model Exchange: the discrete step to the next sample is taken at
    /// `fmi2EnterContinuousTimeMode`: with the start parameters it succeeds; with others it
    /// may be refused as a Co-Simulation step of that size would be.
    fn enter_continuous_time_mode(&self, info: &ModelInfo, a: &Abstract) -> Expect {
        if a.parameters_at_start(info) {
            Expect::OK
        } else {
            Expect::OK.or(Expect::ERROR)
        }
    }

    fn new_discrete_states_warnings(&self, _info: &ModelInfo, _a: &Abstract) -> Warnings {
        Warnings {
            required: 0,
            optional: 1,
        }
    }

    fn step_warnings(&self, info: &ModelInfo, a: &Abstract, _h: f64) -> Warnings {
        let (reference, order) = certain_warnings(info, a);
        Warnings {
            required: u32::from(reference) + u32::from(order),
            optional: u32::from(vote_warning_possible(info, a)),
        }
    }

    fn stepped(&self, info: &ModelInfo, a: &mut Abstract, warnings: u32) {
        let (reference, order) = certain_warnings(info, a);
        let vote_warned = warnings > u32::from(reference) + u32::from(order);
        let automatic = automatic(info, a);
        let (pattern, voted) = (classified(a), votes(a));
        let m = &mut a.memo;
        if reference {
            m.put(flag::REFERENCE_WARNED, true);
        }
        if order {
            m.put(flag::ORDER_WARNED, true);
        }
        if automatic && voted {
            m.counters[counter::VOTES] += 1;
        }
        if vote_warned {
            m.counters[counter::VOTE_WARNINGS] = if m.counters[counter::VOTE_WARNINGS] == 0 {
                m.counters[counter::VOTES_AT_FIRST_WARNING] = m.counters[counter::VOTES];
                // With `tau_time` read, the first cannot be the decision's: it was a switch,
                // and there is no other.
                if m.has(flag::STAMP_READ) { 2 } else { 1 }
            } else {
                2
            };
        }
        if let Some(p) = pattern {
            m.put(flag::LAST_SET_THEN_READ, p == Pattern::SetThenRead);
            m.put(flag::LAST_READ_THEN_SET, p == Pattern::ReadThenSet);
            m.put(flag::LAST_READ_SET_READ, p == Pattern::ReadSetRead);
        }
        m.put(
            flag::ANGLES_SET | flag::READ_BEFORE_SET | flag::READ_AFTER_SET,
            false,
        );
        m.put(flag::STEPPED, true);
    }

    fn was_set(&self, info: &ModelInfo, a: &mut Abstract, vars: &[usize]) {
        if vars
            .iter()
            .any(|&i| matches!(info.variables[i].name, "theta1" | "theta2"))
        {
            a.memo.put(flag::ANGLES_SET, true);
        }
    }

    fn was_read(&self, info: &ModelInfo, a: &mut Abstract, vars: &[usize]) {
        for &i in vars {
            match info.variables[i].name {
                "tau1" | "tau2" => {
                    if a.memo.has(flag::ANGLES_SET) {
                        a.memo.put(flag::READ_AFTER_SET, true);
                    } else {
                        a.memo.put(flag::READ_BEFORE_SET, true);
                    }
                }
                "tau_time" => a.memo.put(flag::STAMP_READ, true),
                _ => {}
            }
        }
    }

    fn values_calm(&self, info: &ModelInfo, a: &Abstract) -> bool {
        a.calm && a.parameters_at_start(info) && small_inputs(info, a)
    }
}

fn small_inputs(info: &ModelInfo, a: &Abstract) -> bool {
    ["theta1", "theta2", "theta1_ref", "theta2_ref"]
        .iter()
        .all(|n| a.real(info, n).is_some_and(|x| x.abs() <= 10.0))
}
