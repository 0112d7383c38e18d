//! Step-response metrics of a joint, computed from sampled signals.
//!
//! Definitions (for a step of the reference from `initial` to `target` at `t_step`):
//! - **rise time**: from the first time the response covers 10 % of the step to the first
//!   time it covers 90 % (crossings linearly interpolated between samples);
//! - **settling time (2 %)**: from `t_step` until the response last leaves the band
//!   `|θ − target| ≤ 2 % |target − initial|` (linearly interpolated), `None` if it is outside
//!   at the end of the record;
//! - **overshoot**: the largest excursion past the target, in % of the step, 0 if none;
//! - **max deviation**: for a joint whose reference does not move (`target == initial`), the
//!   largest `|θ − initial|` over the record — the paper's "θ2 vibrates by about 1 deg";
//! - **peak torque**: the largest `|τ|`;
//! - **final error**: `θ(end) − target`.
//!
//! Step-related metrics are `None` for a joint without a step, and the max deviation is
//! `None` for a joint with one.

/// A sampled signal: strictly increasing times and values of the same length.
#[derive(Debug, Clone, Copy)]
pub struct Signal<'a> {
    pub time: &'a [f64],
    pub value: &'a [f64],
}

/// The reference step of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    pub t_step: f64,
    pub initial: f64,
    pub target: f64,
}

/// The metrics of one joint's response (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointMetrics {
    pub rise_time: Option<f64>,
    pub settling_time: Option<f64>,
    pub overshoot_percent: Option<f64>,
    pub max_deviation: Option<f64>,
    pub peak_torque: f64,
    pub final_error: f64,
}

/// The first time at or after `t_from` where `f(value)` becomes true, interpolated linearly
/// between the sample before and the sample where it first holds.
fn first_crossing(s: Signal<'_>, t_from: f64, level: f64, rising: bool) -> Option<f64> {
    let reached = |v: f64| if rising { v >= level } else { v <= level };
    let start = s.time.iter().position(|&t| t >= t_from)?;
    for k in start..s.time.len() {
        if reached(s.value[k]) {
            if k == start {
                return Some(s.time[k]);
            }
            let (t0, t1, v0, v1) = (s.time[k - 1], s.time[k], s.value[k - 1], s.value[k]);
            return Some(t0 + (level - v0) / (v1 - v0) * (t1 - t0));
        }
    }
    None
}

/// The metrics of the response `theta` to `step`, with the torques `tau` of the same joint.
pub fn joint_metrics(theta: Signal<'_>, tau: &[f64], step: Step) -> JointMetrics {
    let peak_torque = tau.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let last = theta.value.last().copied().unwrap_or(f64::NAN);
    let final_error = last - step.target;
    let span = step.target - step.initial;
    if span == 0.0 {
        let max_deviation = theta
            .value
            .iter()
            .fold(0.0_f64, |m, v| m.max((v - step.initial).abs()));
        return JointMetrics {
            rise_time: None,
            settling_time: None,
            overshoot_percent: None,
            max_deviation: Some(max_deviation),
            peak_torque,
            final_error,
        };
    }
    // Normalised response: 0 at the initial value, 1 at the target.
    let norm: Vec<f64> = theta
        .value
        .iter()
        .map(|v| (v - step.initial) / span)
        .collect();
    let ns = Signal {
        time: theta.time,
        value: &norm,
    };
    let t10 = first_crossing(ns, step.t_step, 0.1, true);
    let t90 = first_crossing(ns, step.t_step, 0.9, true);
    let rise_time = t10.zip(t90).map(|(a, b)| b - a);
    let overshoot = norm
        .iter()
        .zip(theta.time)
        .filter(|&(_, &t)| t >= step.t_step)
        .fold(0.0_f64, |m, (&v, _)| m.max(v - 1.0));
    let outside = |v: f64| (v - 1.0).abs() > 0.02;
    let settling_time = match norm.iter().rposition(|&v| outside(v)) {
        None => Some(0.0),
        Some(k) if k + 1 == norm.len() => None,
        Some(k) => {
            // Interpolate where |v − 1| returns to 0.02 between samples k and k + 1.
            let (t0, t1, v0, v1) = (theta.time[k], theta.time[k + 1], norm[k], norm[k + 1]);
            let edge = if v0 > 1.0 { 1.02 } else { 0.98 };
            let t = t0 + (edge - v0) / (v1 - v0) * (t1 - t0);
            Some((t - step.t_step).max(0.0))
        }
    };
    JointMetrics {
        rise_time,
        settling_time,
        overshoot_percent: Some(100.0 * overshoot),
        max_deviation: None,
        peak_torque,
        final_error,
    }
}

fn cell(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or_else(|| "–".to_owned(), |v| format!("{:.*}", digits, v * scale))
}

/// A markdown table with one line per (case, joint): rise and settling time in ms,
/// overshoot in %, max deviation and final error in degrees, peak torque in N·m.
pub fn markdown_table(cases: &[(String, [JointMetrics; 2])]) -> String {
    let deg = 180.0 / std::f64::consts::PI;
    let mut out = String::from(
        "| case | joint | rise time 10-90 % (ms) | settling 2 % (ms) | overshoot (%) | max deviation (deg) | peak torque (N.m) | final error (deg) |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for (name, joints) in cases {
        for (i, m) in joints.iter().enumerate() {
            out.push_str(&format!(
                "| {name} | {} | {} | {} | {} | {} | {:.3} | {:.2e} |\n",
                i + 1,
                cell(m.rise_time, 1e3, 1),
                cell(m.settling_time, 1e3, 1),
                cell(m.overshoot_percent, 1.0, 2),
                cell(m.max_deviation, deg, 3),
                m.peak_torque,
                m.final_error * deg,
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A first-order lag `1 − e^{−t/T}` after a step at `ts`: rise time `T ln 9`, settling
    /// time `T ln 50`, no overshoot.
    #[test]
    fn first_order_lag() {
        let (ts, tc, h) = (0.1, 0.02, 1e-5);
        let time: Vec<f64> = (0..=50_000).map(|k| k as f64 * h).collect();
        let value: Vec<f64> = time
            .iter()
            .map(|&t| {
                if t < ts {
                    0.0
                } else {
                    0.5 * (1.0 - (-(t - ts) / tc).exp())
                }
            })
            .collect();
        let m = joint_metrics(
            Signal {
                time: &time,
                value: &value,
            },
            &[1.0, -3.0],
            Step {
                t_step: ts,
                initial: 0.0,
                target: 0.5,
            },
        );
        assert!((m.rise_time.unwrap() - tc * 9f64.ln()).abs() < 1e-6);
        assert!((m.settling_time.unwrap() - tc * 50f64.ln()).abs() < 1e-6);
        assert_eq!(m.overshoot_percent, Some(0.0));
        assert_eq!(m.max_deviation, None);
        assert_eq!(m.peak_torque, 3.0);
        assert!((m.final_error + 0.5 * (-(0.5 - ts) / tc).exp()).abs() < 1e-12);
    }

    /// An underdamped second-order step response: overshoot `e^{−πζ/√(1−ζ²)}`.
    #[test]
    fn second_order_overshoot() {
        let (zeta, wn, h) = (0.3_f64, 50.0, 1e-5);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let phi = (1.0 - zeta * zeta).sqrt().atan2(zeta);
        let time: Vec<f64> = (0..=100_000).map(|k| k as f64 * h).collect();
        let value: Vec<f64> = time
            .iter()
            .map(|&t| {
                -2.0 * (1.0
                    - (-zeta * wn * t).exp() * (wd * t + phi).sin() / (1.0 - zeta * zeta).sqrt())
            })
            .collect();
        let m = joint_metrics(
            Signal {
                time: &time,
                value: &value,
            },
            &[],
            Step {
                t_step: 0.0,
                initial: 0.0,
                target: -2.0,
            },
        );
        let expected = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (m.overshoot_percent.unwrap() - expected).abs() < 1e-3,
            "{m:?} vs {expected}"
        );
        // The envelope e^{−ζ ωn t}/√(1−ζ²) bounds the settling time from above.
        let envelope = -(0.02 * (1.0 - zeta * zeta).sqrt()).ln() / (zeta * wn);
        assert!(m.settling_time.unwrap() <= envelope && m.settling_time.unwrap() > 0.5 * envelope);
    }

    #[test]
    fn joint_without_step_reports_its_deviation() {
        let time = [0.0, 1.0, 2.0, 3.0];
        let value = [0.1, 0.12, 0.05, 0.1];
        let m = joint_metrics(
            Signal {
                time: &time,
                value: &value,
            },
            &[0.0],
            Step {
                t_step: 1.0,
                initial: 0.1,
                target: 0.1,
            },
        );
        assert!((m.max_deviation.unwrap() - 0.05).abs() < 1e-15);
        assert_eq!(
            (m.rise_time, m.settling_time, m.overshoot_percent),
            (None, None, None)
        );
    }

    #[test]
    fn unsettled_response_has_no_settling_time() {
        let time = [0.0, 1.0, 2.0];
        let value = [0.0, 0.5, 0.9];
        let m = joint_metrics(
            Signal {
                time: &time,
                value: &value,
            },
            &[],
            Step {
                t_step: 0.0,
                initial: 0.0,
                target: 1.0,
            },
        );
        assert_eq!(m.settling_time, None);
        assert!((m.rise_time.unwrap() - (2.0 - 0.2)).abs() < 1e-12);
    }
}
