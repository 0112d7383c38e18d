//! The tracking study (`scara-master paper`, section "Tracking study" of its report): the
//! arm tip along Cartesian paths of ScaraTrajectory, the paper's controllers following them.
//!
//! Each case couples the three FMUs as `scara-master closed-loop --trajectory` does
//! (trajectory → controller `theta1_ref`, `theta2_ref` with `reference = 2`; controller ↔
//! plant; Gauss-Seidel, h = 1 ms), the plant starting at rest at the path's start pose
//! θ = (0, π/2), tip (112, 140) mm. Two paths, each under IMC with the reference filter
//! `Tr = nλ`, IMC without it (`Tr = 0`) and the PID of Table 3:
//!
//! - `line`: 5 cm in +x, from (112, 140) mm to (162, 140) mm, in 0.5 s from t = 0.1 s;
//! - `circle`: radius 2 cm around (92, 140) mm, one counter-clockwise turn in 1 s from
//!   t = 0.1 s;
//!
//! both with ScaraTrajectory's quintic time law (at rest at both ends).
//!
//! What the IMC theory predicts: with a perfect model the reference-to-angle map of joint
//! `i` is `G = F F_r`, `F = (n λ s + 1)/(λ s + 1)^n`, `F_r = 1/(T_r s + 1)`
//! (controller-fmu/README.md). Its expansion at `s = 0`,
//! `G = 1 − T_r s + (T_r² − n(n − 1) λ²/2) s² + O(s³)`, gives for a smooth reference
//! `e = r − θ ≈ T_r ṙ − (T_r² − n(n − 1) λ²/2) r̈`: the reference filter alone makes the
//! ramp lag, by `T_r` (`= nλ = 3λ`: for `G = 1/(λ s + 1)^3` a ramp lags by 3λ); without it
//! (`T_r = 0`, `G = F`) the ramp error is zero (the loop is of type 2: an integrating plant
//! under a controller with an integrator) and what is left is `(n(n − 1)/2) λ² r̈`. The
//! prediction is evaluated along the run's own references (`omega*_ref`, and `r̈` by central
//! differences of them), the tip through the forward kinematics; the lag is measured where
//! the tip is fastest, as the along-path component of the tip error over the speed.

use std::f64::consts::FRAC_PI_2;

use crate::{
    CoupledRun, Scenario,
    master::{PLANT, TRAJECTORY, run_scenario_with_trajectory},
    paper::{PAPER_STEP, fmu_value, run_csv},
    slave::{Fmu, Result},
};

/// `trajectory.path` of the straight line.
const LINE: f64 = 2.0;
/// `trajectory.path` of the circle.
const CIRCLE: f64 = 3.0;
/// The controller's `mode` value of IMC.
const IMC: f64 = 1.0;

/// Start of the motion (s).
pub const T_START: f64 = 0.1;
/// The start pose, absolute link angles from the y axis (rad): a bent arm, the tip at
/// (112, 140) mm.
pub const START: [f64; 2] = [0.0, FRAC_PI_2];

/// A controller setting of the study.
#[derive(Debug, Clone, Copy)]
pub struct Controller {
    /// Its name in the tables.
    pub name: &'static str,
    /// The parameter set of `scara_system::ROBOT` it runs with (`pid`), applied before
    /// [`Controller::params`]; `None`: the defaults.
    pub set: Option<&'static str>,
    /// `controller.<name>` overrides of the defaults not in a shipped set.
    pub params: &'static [(&'static str, f64)],
}

/// The three controllers: IMC with `Tr = nλ` (the default `Tr = −1`), IMC with `Tr = 0`,
/// PID.
pub const CONTROLLERS: [Controller; 3] = [
    Controller {
        name: "IMC, Tr = nλ",
        set: None,
        params: &[],
    },
    Controller {
        name: "IMC, Tr = 0",
        set: None,
        params: &[("controller.Tr1", 0.0), ("controller.Tr2", 0.0)],
    },
    Controller {
        name: "PID",
        set: Some("pid"),
        params: &[],
    },
];

/// A path of the study.
#[derive(Debug, Clone, Copy)]
pub struct PathCase {
    /// The prefix of its case names.
    pub name: &'static str,
    /// One sentence for the report.
    pub description: &'static str,
    /// The parameter set of `scara_system::TRAJECTORY` it runs with (`default`, the line;
    /// `circle`): the external reference, the start pose of the trajectory and of the plant,
    /// and `trajectory.path`.
    pub set: &'static str,
    /// The path's other `trajectory.<name>` parameters.
    pub params: &'static [(&'static str, f64)],
    /// Stop time of the runs (s).
    pub stop: f64,
}

/// The two paths.
pub const PATHS: [PathCase; 2] = [
    PathCase {
        name: "line",
        description: "a 5 cm straight line in +x, from (112, 140) mm to (162, 140) mm, in \
                      0.5 s from t = 0.1 s (peak tip speed 1.875 × 5 cm / 0.5 s = 0.19 m/s)",
        set: "default",
        params: &[
            ("trajectory.x_end", 0.162),
            ("trajectory.y_end", 0.140),
            ("trajectory.duration", 0.5),
            ("trajectory.t_start", T_START),
        ],
        stop: 0.9,
    },
    PathCase {
        name: "circle",
        description: "a circle of radius 2 cm around (92, 140) mm, one counter-clockwise turn \
                      in 1 s from t = 0.1 s, starting and ending at (112, 140) mm (peak tip \
                      speed 1.875 × 2π × 2 cm / 1 s = 0.24 m/s)",
        set: "circle",
        params: &[
            ("trajectory.x_center", 0.092),
            ("trajectory.y_center", 0.140),
            ("trajectory.period", 1.0),
            ("trajectory.turns", 1.0),
            ("trajectory.t_start", T_START),
        ],
        stop: 1.4,
    },
];

/// The variables recorded in every case, after the angles and torques.
pub const TRACKING_RECORD: [(usize, &str); 8] = [
    (TRAJECTORY, "x_ref"),
    (TRAJECTORY, "y_ref"),
    (TRAJECTORY, "theta1_ref"),
    (TRAJECTORY, "theta2_ref"),
    (TRAJECTORY, "omega1_ref"),
    (TRAJECTORY, "omega2_ref"),
    (PLANT, "x"),
    (PLANT, "y"),
];

/// One case: a path under a controller.
#[derive(Debug, Clone, Copy)]
pub struct TrackingCase {
    pub path: PathCase,
    pub controller: Controller,
}

impl TrackingCase {
    /// Every case, path by path.
    pub fn all() -> Vec<TrackingCase> {
        PATHS
            .iter()
            .flat_map(|&path| {
                CONTROLLERS
                    .iter()
                    .map(move |&controller| TrackingCase { path, controller })
            })
            .collect()
    }

    /// The file name (without `.csv`): `track_<path>_<imc_tr_auto|imc_tr_0|pid>`.
    pub fn file_name(&self) -> String {
        let c = match self.controller.name {
            "IMC, Tr = nλ" => "imc_tr_auto",
            "IMC, Tr = 0" => "imc_tr_0",
            _ => "pid",
        };
        format!("track_{}_{c}", self.path.name)
    }

    /// The run's parameters, in the order they are set: the path's set of
    /// `scara_system::TRAJECTORY` (the start pose of both the trajectory and the plant, the
    /// external reference, the path), the path's other parameters, the controller's set of
    /// `scara_system::ROBOT` and its overrides (Integers as exact `f64`).
    ///
    /// # Panics
    /// If a set is not one of the systems' (the tests run every case).
    pub fn params(&self) -> Vec<(String, f64)> {
        let set = |system: &scara_system::System, name: &str| {
            system
                .parameter_set(name)
                .unwrap_or_else(|| panic!("no parameter set `{name}` in {}", system.name))
                .qualified_f64()
        };
        let owned = |p: &[(&str, f64)]| -> Vec<(String, f64)> {
            p.iter().map(|&(n, v)| (n.to_owned(), v)).collect()
        };
        let mut p = set(&scara_system::TRAJECTORY, self.path.set);
        p.extend(owned(self.path.params));
        if let Some(name) = self.controller.set {
            p.extend(set(&scara_system::ROBOT, name));
        }
        p.extend(owned(self.controller.params));
        p
    }
}

/// The metrics of a tracking run. Tip error `|p − p_ref|` (m), joint error `θ_i − θ_i_ref`
/// (rad); maxima over the whole run, RMS over the motion ([`motion`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingMetrics {
    pub tip_max: f64,
    pub tip_rms: f64,
    /// At the stop time, after the motion (m).
    pub tip_final: f64,
    pub joint_max: [f64; 2],
    pub joint_rms: [f64; 2],
    /// `max |τ_i|` over the run (N·m).
    pub peak_torque: [f64; 2],
    /// The lag where the reference tip is fastest: the along-path component of `p_ref − p`
    /// over the speed `|ṗ_ref|` (s).
    pub lag: f64,
    /// The time of that point (s).
    pub lag_time: f64,
    /// IMC only: the theory's lag at the same point (module documentation) and its maximum
    /// tip error over the run (m).
    pub theory: Option<(f64, f64)>,
}

/// A case's run: the recorded columns are [`TRACKING_RECORD`].
#[derive(Debug, Clone)]
pub struct TrackingRun {
    pub case: TrackingCase,
    pub run: CoupledRun,
    pub metrics: TrackingMetrics,
}

impl TrackingRun {
    /// The case's CSV: `time,theta1,theta2,tau1,tau2,x_ref,y_ref,theta1_ref,…,x,y`.
    pub fn csv(&self) -> String {
        run_csv(&self.run, &TRACKING_RECORD.map(|(_, name)| name))
    }
}

/// When the motion of the trajectory in a run with `params` starts and ends (s): from
/// `t_start` for the line's `duration` or the circle's `period · turns` (the hold does not
/// move: it ends where it starts).
pub fn motion(trajectory: &Fmu, params: &[(&str, f64)]) -> Result<(f64, f64)> {
    let value = |name: &str| fmu_value(trajectory, "trajectory", params, name);
    let t_start = value("t_start")?;
    let end = match value("path")? {
        LINE => t_start + value("duration")?,
        CIRCLE => t_start + value("period")? * value("turns")?,
        _ => t_start,
    };
    Ok((t_start, end))
}

/// The link lengths `L_i = 2 l_i` of the plant (m).
fn link_lengths(plant: &Fmu, params: &[(&str, f64)]) -> Result<[f64; 2]> {
    Ok([
        2.0 * fmu_value(plant, "plant", params, "l1")?,
        2.0 * fmu_value(plant, "plant", params, "l2")?,
    ])
}

/// Forward kinematics (paper eqs 5-6, `scara_robot::tip`): the tip (m) of the links of full
/// lengths `l` (m; halved exactly for the half-lengths `tip` takes) at absolute angles `th`.
fn tip(l: [f64; 2], th: [f64; 2]) -> [f64; 2] {
    scara_robot::tip([l[0] / 2.0, l[1] / 2.0], th)
}

/// The tip velocity `J ω` of angles `th` and rates `om` (m/s).
fn tip_velocity(l: [f64; 2], th: [f64; 2], om: [f64; 2]) -> [f64; 2] {
    [
        l[0] * th[0].cos() * om[0] + l[1] * th[1].cos() * om[1],
        -l[0] * th[0].sin() * om[0] - l[1] * th[1].sin() * om[1],
    ]
}

/// The theory's joint error coefficients `(T_r, T_r² − n(n − 1) λ²/2)` of joint `i` (1 or
/// 2) in a run with `params` (module documentation).
fn imc_coefficients(controller: &Fmu, params: &[(&str, f64)], i: usize) -> Result<(f64, f64)> {
    let value = |name: &str| fmu_value(controller, "controller", params, &format!("{name}{i}"));
    let (lambda, n, tr) = (value("lambda")?, value("n")?, value("Tr")?);
    // A negative Tr is the automatic n λ.
    let tr = if tr < 0.0 { n * lambda } else { tr };
    Ok((tr, tr * tr - n * (n - 1.0) / 2.0 * lambda * lambda))
}

/// The root mean square of `v`.
/// `(name, value)` pairs borrowed from owned ones, the form a [`Scenario`] takes.
fn borrowed(params: &[(String, f64)]) -> Vec<(&str, f64)> {
    params.iter().map(|(n, v)| (n.as_str(), *v)).collect()
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, count) = v.fold((0.0, 0usize), |(s, c), x| (s + x * x, c + 1));
    (sum / count.max(1) as f64).sqrt()
}

/// The metrics of `run` of `case` (see [`TrackingMetrics`]).
fn tracking_metrics(
    [plant, controller, trajectory]: [&Fmu; 3],
    case: &TrackingCase,
    run: &CoupledRun,
) -> Result<TrackingMetrics> {
    let owned = case.params();
    let params = borrowed(&owned);
    let (t_start, t_end) = motion(trajectory, &params)?;
    let l = link_lengths(plant, &params)?;
    let col = |k: usize| run.series(k);
    let (x_ref, y_ref, th1_ref, th2_ref) = (col(0), col(1), col(2), col(3));
    let (om1_ref, om2_ref, x, y) = (col(4), col(5), col(6), col(7));
    let time: Vec<f64> = run.rows.iter().map(|r| r.time).collect();
    let n = time.len();
    let tip_err: Vec<f64> = (0..n)
        .map(|k| (x[k] - x_ref[k]).hypot(y[k] - y_ref[k]))
        .collect();
    let refs = [&th1_ref, &th2_ref];
    let joint_err: [Vec<f64>; 2] =
        std::array::from_fn(|j| (0..n).map(|k| run.rows[k].theta[j] - refs[j][k]).collect());
    let moving: Vec<usize> = (0..n)
        .filter(|&k| time[k] >= t_start && time[k] <= t_end + 1e-9)
        .collect();
    let max_abs = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let velocity: Vec<[f64; 2]> = (0..n)
        .map(|k| tip_velocity(l, [th1_ref[k], th2_ref[k]], [om1_ref[k], om2_ref[k]]))
        .collect();
    let speed = |k: usize| velocity[k][0].hypot(velocity[k][1]);
    let fastest = (0..n)
        .max_by(|&a, &b| speed(a).total_cmp(&speed(b)))
        .unwrap_or(0);
    // The along-path component of the lag p_ref − p, over the speed: (p_ref − p)·v/|v|².
    let lag_of = |e: [f64; 2]| {
        let v = velocity[fastest];
        (e[0] * v[0] + e[1] * v[1]) / (v[0] * v[0] + v[1] * v[1])
    };
    let lag = lag_of([x_ref[fastest] - x[fastest], y_ref[fastest] - y[fastest]]);
    let theory = if fmu_value(controller, "controller", &params, "mode")? == IMC {
        let c = [
            imc_coefficients(controller, &params, 1)?,
            imc_coefficients(controller, &params, 2)?,
        ];
        let om = [&om1_ref, &om2_ref];
        // r̈ by central differences of the rates (one-sided at the ends).
        let alpha = |j: usize, k: usize| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (om[j][b] - om[j][a]) / (time[b] - time[a])
        };
        // The predicted angles θ_ref − e and the tip error of their forward kinematics.
        let predicted_error = |k: usize| {
            let th = [th1_ref[k], th2_ref[k]];
            let e: [f64; 2] = std::array::from_fn(|j| c[j].0 * om[j][k] - c[j].1 * alpha(j, k));
            let p = tip(l, [th[0] - e[0], th[1] - e[1]]);
            let p_ref = tip(l, th);
            [p_ref[0] - p[0], p_ref[1] - p[1]]
        };
        let max = (0..n).fold(0.0_f64, |m, k| {
            let e = predicted_error(k);
            m.max(e[0].hypot(e[1]))
        });
        Some((lag_of(predicted_error(fastest)), max))
    } else {
        None
    };
    let peak = |j: usize| run.rows.iter().fold(0.0_f64, |m, r| m.max(r.tau[j].abs()));
    Ok(TrackingMetrics {
        tip_max: max_abs(&tip_err),
        tip_rms: rms(moving.iter().map(|&k| tip_err[k])),
        tip_final: tip_err.last().copied().unwrap_or(f64::NAN),
        joint_max: [max_abs(&joint_err[0]), max_abs(&joint_err[1])],
        joint_rms: std::array::from_fn(|j| rms(moving.iter().map(|&k| joint_err[j][k]))),
        peak_torque: [peak(0), peak(1)],
        lag,
        lag_time: time[fastest],
        theory,
    })
}

/// Runs one case on new instances of the three archives.
pub fn run_tracking_case(
    plant: &Fmu,
    controller: &Fmu,
    trajectory: &Fmu,
    case: &TrackingCase,
) -> Result<TrackingRun> {
    let owned = case.params();
    let scenario = Scenario {
        params: borrowed(&owned),
        record: TRACKING_RECORD.to_vec(),
        ..Scenario::default()
    };
    let run = run_scenario_with_trajectory(
        plant,
        controller,
        trajectory,
        &scenario,
        PAPER_STEP,
        case.path.stop,
    )?;
    let metrics = tracking_metrics([plant, controller, trajectory], case, &run)?;
    Ok(TrackingRun {
        case: *case,
        run,
        metrics,
    })
}

/// The metrics table of `runs` (markdown), as the report and docs/tracking.md show it.
pub fn tracking_table(runs: &[TrackingRun]) -> String {
    let mm = |v: f64| format!("{:.2}", v * 1e3);
    let deg = |v: f64| format!("{:.3}", v.to_degrees());
    let mut out = String::from(
        "| path | controller | max tip error (mm) | RMS tip error, motion (mm) | tip error at stop \
         (mm) | max joint error θ1, θ2 (deg) | RMS joint error θ1, θ2 (deg) | peak τ1, τ2 (N·m) | \
         lag at peak speed (ms) | IMC theory: lag (ms), max tip error (mm) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let m = &r.metrics;
        let theory = m.theory.map_or_else(
            || "–".to_owned(),
            |(lag, max)| format!("{:.2}, {}", lag * 1e3, mm(max)),
        );
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {}, {} | {}, {} | {:.4}, {:.4} | {:.2} | {theory} |\n",
            r.case.path.name,
            r.case.controller.name,
            mm(m.tip_max),
            mm(m.tip_rms),
            mm(m.tip_final),
            deg(m.joint_max[0]),
            deg(m.joint_max[1]),
            deg(m.joint_rms[0]),
            deg(m.joint_rms[1]),
            m.peak_torque[0],
            m.peak_torque[1],
            m.lag * 1e3,
        ));
    }
    out
}

/// The "Tracking study" section of the report.
pub fn tracking_report(runs: &[TrackingRun]) -> String {
    let mut out = String::from(
        "\n## Tracking study\n\n\
         Not in the paper: ScaraTrajectory.fmu drives the controller's external reference \
         (`reference = 2`; trajectory `theta1_ref`, `theta2_ref` → controller), coupled \
         Gauss-Seidel with the plant and controller at h = 1 ms, the plant starting at rest at \
         the path's start pose θ = (0°, 90°). Paths (quintic time law, at rest at both \
         ends):\n\n",
    );
    for p in PATHS {
        out.push_str(&format!("- `{}`: {}.\n", p.name, p.description));
    }
    out.push_str(
        "\nControllers: IMC with the reference filter `Tr = nλ` (the paper's, λ = 0.01 s, \
         n = 3), IMC without it (`Tr = 0`), the PID of Table 3. Tip error `|p − p_ref|`, \
         joint error `θ − θ_ref`; maxima over the run, RMS over the motion; the torques are \
         the controller's. The lag is measured where the reference tip is fastest (the middle \
         of the motion), as the along-path part of `p_ref − p` over the speed.\n\n\
         ### Metrics\n\n",
    );
    out.push_str(&tracking_table(runs));
    out.push_str(
        "\n### What the IMC theory predicts\n\n\
         With a perfect model each joint's reference-to-angle map is `G = F F_r`, \
         `F = (nλs + 1)/(λs + 1)^n`, `F_r = 1/(T_r s + 1)`; expanded at `s = 0`, \
         `G = 1 − T_r s + (T_r² − n(n − 1)λ²/2) s² + …`, so a smooth reference is followed \
         with the error `e ≈ T_r ṙ − (T_r² − n(n − 1)λ²/2) r̈`. With `T_r = nλ` \
         (`G = 1/(λs + 1)^3`) a ramp lags by `3λ = 30 ms`; without the reference filter \
         (`G = F`) the ramp error vanishes (a type-2 loop) and `e ≈ 3λ² r̈` remains. The last \
         column evaluates this along each run's references (`omega*_ref`, `r̈` from them by \
         central differences), the tip by forward kinematics.\n\n",
    );
    let find = |path: &str, c: &str| {
        runs.iter()
            .find(|r| r.case.path.name == path && r.case.controller.name == c)
    };
    for p in PATHS {
        let (Some(auto), Some(raw), Some(pid)) = (
            find(p.name, CONTROLLERS[0].name),
            find(p.name, CONTROLLERS[1].name),
            find(p.name, CONTROLLERS[2].name),
        ) else {
            continue;
        };
        let (a, r) = (&auto.metrics, &raw.metrics);
        let theory = |m: &TrackingMetrics| m.theory.map_or(f64::NAN, |t| t.0);
        out.push_str(&format!(
            "- {}: with `Tr = nλ` the tip lags by {:.2} ms at t = {:.3} s (theory {:.2} ms; \
             `3λ` = 30 ms to first order), max tip error {:.2} mm (theory {:.2} mm); with \
             `Tr = 0` the lag is {:.2} ms (theory {:.2} ms) and the max tip error {:.2} mm \
             (theory {:.2} mm), at the price of peak torques {:.4}, {:.4} N·m instead of \
             {:.4}, {:.4} N·m; PID: lag {:.2} ms, max tip error {:.2} mm.\n",
            p.name,
            a.lag * 1e3,
            a.lag_time,
            theory(a) * 1e3,
            a.tip_max * 1e3,
            a.theory.map_or(f64::NAN, |t| t.1) * 1e3,
            r.lag * 1e3,
            theory(r) * 1e3,
            r.tip_max * 1e3,
            r.theory.map_or(f64::NAN, |t| t.1) * 1e3,
            r.peak_torque[0],
            r.peak_torque[1],
            a.peak_torque[0],
            a.peak_torque[1],
            pid.metrics.lag * 1e3,
            pid.metrics.tip_max * 1e3,
        ));
    }
    out.push_str(
        "\nThe measured lags include what the theory leaves out: the nonlinear plant (the \
         controller's model is the robot linearised with parallel links, here the links are \
         at about 90° to each other), the sampled controller (h = 1 ms: a sample-and-hold \
         acts like a delay of about h/2) and the reference filter evaluated at the \
         communication points. `integration-tests/tests/trajectory_linear.rs` checks the \
         theory itself: on the linear nominal plant the sampled loop converges to `G` \
         applied to the references at first order in h.\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line under the PID: the start pose of trajectory and plant, the external
    /// reference, the path, its geometry, PID, each once (the values the shipped sets
    /// `default` of ScaraTrajectory and `pid` of ScaraRobot give, and the path's own).
    #[test]
    fn a_case_s_parameters_are_its_sets_and_its_own() {
        let case = TrackingCase {
            path: PATHS[0],
            controller: CONTROLLERS[2],
        };
        let mut got = case.params();
        got.sort_by(|a, b| a.0.cmp(&b.0));
        let mut want: Vec<(String, f64)> = [
            ("trajectory.theta1_start", START[0]),
            ("trajectory.theta2_start", START[1]),
            ("plant.theta1_start", START[0]),
            ("plant.theta2_start", START[1]),
            ("controller.reference", 2.0),
            ("trajectory.path", LINE),
            ("trajectory.x_end", 0.162),
            ("trajectory.y_end", 0.140),
            ("trajectory.duration", 0.5),
            ("trajectory.t_start", T_START),
            ("controller.mode", 2.0),
        ]
        .iter()
        .map(|&(n, v)| (n.to_owned(), v))
        .collect();
        want.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(got, want);
        let circle = TrackingCase {
            path: PATHS[1],
            controller: CONTROLLERS[0],
        };
        let p = circle.params();
        assert!(p.contains(&("trajectory.path".to_owned(), CIRCLE)), "{p:?}");
        assert!(p.iter().all(|(n, _)| n != "controller.mode"), "{p:?}");
    }

    #[test]
    fn cases_are_unique_file_names() {
        let mut names: Vec<String> = TrackingCase::all().iter().map(|c| c.file_name()).collect();
        assert_eq!(names.len(), 6);
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 6);
    }

    #[test]
    fn forward_kinematics_and_jacobian_agree() {
        // The velocity is the derivative of the tip along th + t om (central difference).
        let l = [0.14, 0.112];
        let (th, om) = ([0.3, 1.9], [0.7, -1.3]);
        let d = 1e-6;
        let a = tip(l, [th[0] - d * om[0], th[1] - d * om[1]]);
        let b = tip(l, [th[0] + d * om[0], th[1] + d * om[1]]);
        let v = tip_velocity(l, th, om);
        for i in 0..2 {
            assert!(((b[i] - a[i]) / (2.0 * d) - v[i]).abs() < 1e-9);
        }
        let p = tip(l, START);
        assert!((p[0] - 0.112).abs() < 1e-15 && (p[1] - 0.14).abs() < 1e-15);
    }
}
