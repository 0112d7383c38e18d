//! What ScaraPlant's documentation (`plant-fmu/README.md`) adds to the generic FMI 2.0 rules
//! of the conformance oracle: the answers that depend on its numerics. Used by
//! `tests/call_sequences.rs` and the fuzz target `plant_calls` (`#[path]`).

use fmi2_conformance::oracle::{Abstract, Expect, ModelRules, discard_unless};
use model_description::ModelInfo;
use scara_plant::integrator::MAX_SUBSTEPS;

/// The largest number of RK6 sub-steps the driver lets one DoStep take (a bigger step that
/// the FMU would accept is skipped, to keep runs fast).
pub const STEP_COST_LIMIT: f64 = 20_000.0;

/// ScaraPlant's rules.
#[derive(Debug)]
pub struct PlantRules;

/// The rules the tests and the fuzz target use.
pub const RULES: PlantRules = PlantRules;

impl ModelRules for PlantRules {
    /// With moderate parameters (masses, lengths and inertias within 1e-3..1e3, friction
    /// within 0..1e3) ExitInitializationMode must succeed; otherwise it may refuse them.
    fn exit_init(&self, info: &ModelInfo, a: &Abstract) -> Expect {
        let within = |name: &str, lo: f64, hi: f64| {
            a.real(info, name).is_some_and(|x| (lo..=hi).contains(&x))
        };
        let all = |names: &[&str], lo: f64, hi: f64| names.iter().all(|n| within(n, lo, hi));
        if all(&["m1", "m2", "l1", "l2", "h1", "h2"], 1e-3, 1e3) && all(&["f1", "f2"], 0.0, 1e3) {
            Expect::OK
        } else {
            Expect::OK.or(Expect::ERROR)
        }
    }

    /// A step needing more than `MAX_SUBSTEPS` sub-steps of `max_step` is an Error (README);
    /// a calm step (start parameters, |tau| <= 0.1 N·m, h <= 0.25 s, at most 2 s after
    /// initialization) must succeed; any other may Discard.
    fn step(&self, info: &ModelInfo, a: &Abstract, h: f64) -> Option<(Expect, bool)> {
        let max_step = a.real(info, "max_step").unwrap_or(f64::NAN);
        let ratio = h / max_step;
        if ratio > f64::from(MAX_SUBSTEPS) {
            return Some((Expect::ERROR, false));
        }
        if ratio > STEP_COST_LIMIT {
            return None;
        }
        let calm = a.calm
            && a.parameters_at_start(info)
            && small_torques(info, a)
            && h <= 0.25
            && a.time + h - a.init_time <= 2.0;
        Some((discard_unless(calm), calm))
    }

    fn values_calm(&self, info: &ModelInfo, a: &Abstract) -> bool {
        a.calm && a.parameters_at_start(info) && small_torques(info, a)
    }

    /// On unknown content only short steps are bounded in time.
    fn safe_unknown_step(&self, h: f64) -> bool {
        h <= 1e-2
    }
}

fn small_torques(info: &ModelInfo, a: &Abstract) -> bool {
    ["tau1", "tau2"]
        .iter()
        .all(|n| a.real(info, n).is_some_and(|x| x.abs() <= 0.1))
}
