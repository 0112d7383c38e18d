//! What ScaraController's documentation (`controller-fmu/README.md`) adds to the generic FMI
//! 2.0 rules of the conformance oracle: the answers that depend on its numerics. Used by
//! `tests/call_sequences.rs` and the fuzz target `controller_calls` (`#[path]`).

use fmi2_conformance::oracle::{Abstract, Expect, ModelRules};
use model_description::ModelInfo;

/// ScaraController's rules.
#[derive(Debug)]
pub struct ControllerRules;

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
    /// the parameters.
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

    fn values_calm(&self, info: &ModelInfo, a: &Abstract) -> bool {
        a.calm && a.parameters_at_start(info) && small_inputs(info, a)
    }
}

fn small_inputs(info: &ModelInfo, a: &Abstract) -> bool {
    ["theta1", "theta2", "theta1_ref", "theta2_ref"]
        .iter()
        .all(|n| a.real(info, n).is_some_and(|x| x.abs() <= 10.0))
}
