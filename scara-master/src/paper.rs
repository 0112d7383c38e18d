//! The paper reproduction (section 4, paper notes items 15-18): the cases, their CSV files and the
//! report, and the helpers `scara-master closed-loop` shares with it (the controller's step,
//! the metrics of a run, the CSV of a run with recorded variables).
//!
//! The reference step of the metrics is the one the controller instance uses: `step_time`,
//! `step_theta1`, `step_theta2` and `reference` are taken from the run's `controller.<name>`
//! parameters (the last one given wins) or else from the archive's start values. The
//! reference before the step is 0 (the controller's internal step starts there). With
//! `reference = external` the master leaves `theta1_ref`, `theta2_ref` at their start values,
//! so the "step" is that constant from t = 0.

use std::f64::consts::{FRAC_PI_6, PI};

use crate::{
    master::{Algorithm, CONTROLLER, PLANT},
    metrics::{JointMetrics, Signal, Step, joint_metrics, markdown_table},
    slave::{Fmu, MasterError, Result},
    {CoupledRun, Scenario, run_scenario},
};

/// `reference = internal_step` (the controller's enumeration value).
const INTERNAL_STEP: f64 = 1.0;

/// The value of the controller's variable `name` in a run with `params`: the last
/// `controller.<name>` given, else the archive's start value ([`fmu_value`]).
pub fn controller_value(controller: &Fmu, params: &[(&str, f64)], name: &str) -> Result<f64> {
    fmu_value(controller, "controller", params, name)
}

/// The value of variable `name` of the slave `prefix` (`plant`, `controller`, `trajectory`)
/// in a run with `params`: the last `<prefix>.<name>` given, else the start value in the
/// archive `fmu`'s model description.
pub fn fmu_value(fmu: &Fmu, prefix: &str, params: &[(&str, f64)], name: &str) -> Result<f64> {
    let key = format!("{prefix}.{name}");
    if let Some(&(_, v)) = params.iter().rev().find(|(n, _)| *n == key) {
        return Ok(v);
    }
    let vars = fmu.xml_variables()?;
    let var = vars
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| MasterError::UnknownVariable {
            model: fmu.model_identifier().to_owned(),
            name: name.to_owned(),
        })?;
    let start = var.start().ok_or_else(|| MasterError::Access {
        name: name.to_owned(),
        reason: "no start value in the model description".to_owned(),
    })?;
    start.parse().map_err(|_| MasterError::Access {
        name: name.to_owned(),
        reason: format!("start value `{start}` is not a number"),
    })
}

/// The reference steps of both joints in a run with `params` (see the module documentation).
pub fn controller_steps(controller: &Fmu, params: &[(&str, f64)]) -> Result<[Step; 2]> {
    let value = |name: &str| controller_value(controller, params, name);
    if value("reference")? == INTERNAL_STEP {
        let t_step = value("step_time")?;
        Ok(
            [value("step_theta1")?, value("step_theta2")?].map(|target| Step {
                t_step,
                initial: 0.0,
                target,
            }),
        )
    } else {
        Ok([value("theta1_ref")?, value("theta2_ref")?].map(|r| Step {
            t_step: 0.0,
            initial: r,
            target: r,
        }))
    }
}

/// The step-response metrics of both joints of `run`.
pub fn run_metrics(run: &CoupledRun, steps: [Step; 2]) -> [JointMetrics; 2] {
    let time: Vec<f64> = run.rows.iter().map(|r| r.time).collect();
    std::array::from_fn(|j| {
        let theta: Vec<f64> = run.rows.iter().map(|r| r.theta[j]).collect();
        let tau: Vec<f64> = run.rows.iter().map(|r| r.tau[j]).collect();
        let signal = Signal {
            time: &time,
            value: &theta,
        };
        joint_metrics(signal, &tau, steps[j])
    })
}

/// `run` as CSV: the header `time,theta1,theta2,tau1,tau2` followed by `extra` (the names of
/// the recorded columns), then one line per row, each float in the shortest form that reads
/// back to the same `f64`.
pub fn run_csv(run: &CoupledRun, extra: &[&str]) -> String {
    let mut out = String::from(crate::CoupledRow::CSV_HEADER);
    for name in extra {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for (k, row) in run.rows.iter().enumerate() {
        out.push_str(&row.csv_line());
        for v in run.recorded.get(k).into_iter().flatten() {
            out.push_str(&format!(",{v:e}"));
        }
        out.push('\n');
    }
    out
}

/// One case of the paper reproduction.
#[derive(Debug, Clone, Copy)]
pub struct PaperCase {
    /// The file name (without `.csv`) and the table's case name.
    pub name: &'static str,
    /// One sentence for the report.
    pub description: &'static str,
    /// The parameter set of `scara_system::ROBOT` (one of the sets `ScaraRobot.ssp` ships)
    /// the case runs with, applied before [`PaperCase::params`]; `None`: the defaults.
    pub set: Option<&'static str>,
    /// `plant.<name>` / `controller.<name>` overrides of the defaults not in a shipped set.
    pub params: &'static [(&'static str, f64)],
    /// Constant torque disturbance added to the plant's inputs from t = 0 (N·m).
    pub torque_offset: [f64; 2],
    /// Stop time (s).
    pub stop: f64,
    /// The master's co-simulation algorithm.
    pub algorithm: Algorithm,
}

impl PaperCase {
    /// Every parameter of the case, in the order they are set: the values of its shipped set
    /// ([`PaperCase::set`], Integers as exact `f64`), then [`PaperCase::params`].
    ///
    /// # Panics
    /// If the set is not one of `scara_system::ROBOT`'s (the tests run every case).
    pub fn parameters(&self) -> Vec<(String, f64)> {
        let mut all = match self.set {
            Some(name) => scara_system::ROBOT
                .parameter_set(name)
                .unwrap_or_else(|| panic!("{}: no parameter set `{name}` in ScaraRobot", self.name))
                .qualified_f64(),
            None => Vec::new(),
        };
        all.extend(self.params.iter().map(|&(n, v)| (n.to_owned(), v)));
        all
    }
}

/// The communication step of every case (s).
pub const PAPER_STEP: f64 = 1e-3;

/// The cases, in report order.
pub const PAPER_CASES: &[PaperCase] = &[
    PaperCase {
        name: "imc_tr_auto",
        description: "IMC (λ = 0.01 s, n = 3, classical structure) with the reference filter \
                      Tr = nλ = 0.03 s: the paper's \"IMC\" of Figs. 4-9.",
        set: None,
        params: &[],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "imc_no_ref_filter",
        description: "IMC without the reference filter (Tr1 = Tr2 = 0): Fig. 4 \"without\" \
                      (paper notes item 15).",
        set: None,
        params: &[("controller.Tr1", 0.0), ("controller.Tr2", 0.0)],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "imc_tr_0.01",
        description: "IMC with Tr = 0.01 s < nλ: Fig. 5.",
        set: None,
        params: &[("controller.Tr1", 0.01), ("controller.Tr2", 0.01)],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "imc_tr_0.06",
        description: "IMC with Tr = 0.06 s > nλ: Fig. 5 (Tr = nλ = 0.03 s is imc_tr_auto).",
        set: None,
        params: &[("controller.Tr1", 0.06), ("controller.Tr2", 0.06)],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "pid",
        description: "Decentralised PID of Table 3 (Kp, Ki, Kd = 0.5 on joint 1, 1.0 on \
                      joint 2, derivative filter N = 100 rad/s, errors in rad): the paper's \
                      \"PID\" of Figs. 6-9.",
        set: Some("pid"),
        params: &[],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "imc_literal",
        description: "IMC in the literal structure of Figs. 2-3 (internal model in parallel \
                      with the plant), otherwise as imc_tr_auto.",
        set: None,
        params: &[("controller.structure", 2.0)],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "parallel_30",
        description: "IMC with both references stepping to 30°: the links stay parallel, \
                      where the nonlinear plant is exactly the linearised one (paper notes item 6).",
        set: None,
        params: &[
            ("controller.step_theta1", FRAC_PI_6),
            ("controller.step_theta2", FRAC_PI_6),
        ],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "imc_m2_plus_50",
        description: "IMC on a plant whose link 2 is 50 % heavier (m2 = 0.096 kg) than the \
                      controller's nominal model: model mismatch.",
        set: None,
        params: &[("plant.m2", 0.096)],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "disturbance_classical",
        description: "IMC, classical structure, with a constant disturbance of 0.01 N·m on \
                      tau1 from t = 0, 3 s: the angles stay bounded.",
        set: None,
        params: &[],
        torque_offset: [0.01, 0.0],
        stop: 3.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "disturbance_literal",
        description: "As disturbance_classical in the literal structure: the angles are the \
                      same, but the internal model's output model_theta1 ramps (the \
                      structure is only marginally stable, paper notes item 13).",
        set: None,
        params: &[("controller.structure", 2.0)],
        torque_offset: [0.01, 0.0],
        stop: 3.0,
        algorithm: Algorithm::GaussSeidel,
    },
    PaperCase {
        name: "jacobi",
        description: "The paper's IMC as imc_tr_auto, coupled Jacobi as libcosim, Ecos and \
                      FMPy's simulate_ssp do it, with controller.master_delay = 0 (Gauss-Seidel \
                      pinned, no compensation): the controller's direct feedthrough acts on \
                      the angles of the previous communication point (one step of delay).",
        set: Some("uncompensated"),
        params: &[],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::Jacobi,
    },
    PaperCase {
        name: "jacobi_compensated",
        description: "As jacobi with controller.master_delay = 1: the controller predicts the \
                      angles one step ahead with its internal model (Jacobi compensation).",
        set: None,
        params: &[("controller.master_delay", 1.0)],
        torque_offset: [0.0; 2],
        stop: 1.0,
        algorithm: Algorithm::Jacobi,
    },
];

/// The variables recorded in every case, after the angles and torques.
pub const PAPER_RECORD: [(usize, &str); 6] = [
    (PLANT, "x"),
    (PLANT, "y"),
    (CONTROLLER, "theta1_ref_filtered"),
    (CONTROLLER, "theta2_ref_filtered"),
    (CONTROLLER, "model_theta1"),
    (CONTROLLER, "model_theta2"),
];

/// A case's run: the recorded columns are [`PAPER_RECORD`].
#[derive(Debug, Clone)]
pub struct CaseRun {
    pub case: PaperCase,
    pub run: CoupledRun,
    pub steps: [Step; 2],
    pub metrics: [JointMetrics; 2],
}

impl CaseRun {
    /// The case's CSV: `time,theta1,theta2,tau1,tau2,x,y,theta1_ref_filtered,...`.
    pub fn csv(&self) -> String {
        run_csv(&self.run, &PAPER_RECORD.map(|(_, name)| name))
    }

    /// The recorded column `name` of [`PAPER_RECORD`].
    pub fn recorded(&self, name: &str) -> Vec<f64> {
        let k = PAPER_RECORD.iter().position(|&(_, n)| n == name);
        k.map_or_else(Vec::new, |k| self.run.series(k))
    }
}

/// Runs one case.
pub fn run_case(plant: &Fmu, controller: &Fmu, case: &PaperCase) -> Result<CaseRun> {
    let owned = case.parameters();
    let params: Vec<(&str, f64)> = owned.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let scenario = Scenario {
        params: params.clone(),
        torque_offset: case.torque_offset,
        record: PAPER_RECORD.to_vec(),
        algorithm: case.algorithm,
        order: None,
    };
    let run = run_scenario(plant, controller, &scenario, PAPER_STEP, case.stop)?;
    let steps = controller_steps(controller, &params)?;
    let metrics = run_metrics(&run, steps);
    Ok(CaseRun {
        case: *case,
        run,
        steps,
        metrics,
    })
}

/// The cases the Model Exchange cross-check of the report reruns ([`me_cross_check`]): IMC
/// (the default set of `ScaraRobot.ssp`) and PID (its `pid` set).
pub const ME_CROSS_CHECK_CASES: [&str; 2] = ["imc_tr_auto", "pid"];

/// The report's section `## Cross-check with the Model Exchange master`: each case of
/// [`ME_CROSS_CHECK_CASES`] among `runs` rerun through the archives' Model Exchange interface
/// ([`crate::model_exchange::run_me`], DOP853 at the default tolerance, the same parameters,
/// disturbance, grid and stop time), one line per case with the largest |Δθ1| against its
/// Gauss-Seidel CS run, row by row, as computed. Archives without `<ModelExchange>` give a line
/// saying so instead.
pub fn me_cross_check(plant: &Fmu, controller: &Fmu, runs: &[CaseRun]) -> Result<String> {
    let tol = crate::model_exchange::Tolerance::default();
    let mut out = String::from(
        "\n## Cross-check with the Model Exchange master\n\n\
         The same cases through the archives' FMI 2.0 Model Exchange interface \
         (`scara-master closed-loop --interface me`: the master integrates the plant with \
         DOP853 of `ode_solvers` and takes the controller's samples as time events), on the \
         same 1 ms grid; largest difference of θ1 from the Gauss-Seidel CS run above:\n\n",
    );
    if !(plant.has_model_exchange() && controller.has_model_exchange()) {
        out.push_str("- skipped: the archives declare no `<ModelExchange>`\n");
        return Ok(out);
    }
    for name in ME_CROSS_CHECK_CASES {
        let Some(cs) = runs.iter().find(|r| r.case.name == name) else {
            continue;
        };
        let owned = cs.case.parameters();
        let scenario = Scenario {
            params: owned.iter().map(|(n, v)| (n.as_str(), *v)).collect(),
            torque_offset: cs.case.torque_offset,
            ..Scenario::default()
        };
        let (me, _) = crate::model_exchange::run_me(
            plant,
            controller,
            None,
            &scenario,
            PAPER_STEP,
            cs.case.stop,
            tol,
        )?;
        if me.rows.len() != cs.run.rows.len() {
            return Err(MasterError::Usage(format!(
                "case {name}: the ME run has {} rows, the CS run {}",
                me.rows.len(),
                cs.run.rows.len()
            )));
        }
        let d = me
            .rows
            .iter()
            .zip(&cs.run.rows)
            .map(|(a, b)| (a.theta[0] - b.theta[0]).abs())
            .fold(0.0, f64::max);
        out.push_str(&format!(
            "- `{name}`: Model Exchange (DOP853, rtol {:e}, atol {:e}) vs Gauss-Seidel CS h = \
             {} ms: max |Δθ1| = {d:.1e} rad\n",
            tol.rtol,
            tol.atol,
            PAPER_STEP * 1e3
        ));
    }
    Ok(out)
}

/// The report of `runs` (markdown): the cases, the metrics table and the numbers to compare
/// with the paper's text.
pub fn report(runs: &[CaseRun]) -> String {
    let deg = 180.0 / PI;
    let mut out = String::from(
        "# Paper reproduction: IMC and PID position control of the 2-link SCARA robot\n\n\
         The paper: \"Position Control of 2-Link SCARA Robot by using Internal Model \
         Control\" (its model, Table 2, its controllers, Table 3, and its experiment, \
         section 4; how the project reads it: docs/design/paper-notes.md).\n\n\
         Generated by `cargo xtask paper` (`scara-master paper`): ScaraPlant.fmu and \
         ScaraController.fmu coupled Gauss-Seidel (the jacobi cases: Jacobi) with a \
         communication step of 1 ms, from \
         rest at θ = 0, the reference stepping at t = 0.1 s to θ1 = 30°, θ2 = 0° (section 4, \
         paper notes item 17) unless noted. The metrics are those of the controller's step (the \
         reference is 0 before it); the torques are the controller's (a disturbance is added \
         after them).\n\n## Cases\n\n",
    );
    for r in runs {
        out.push_str(&format!("- `{}`: {}\n", r.case.name, r.case.description));
    }
    let table: Vec<(String, [JointMetrics; 2])> = runs
        .iter()
        .map(|r| (r.case.name.to_owned(), r.metrics))
        .collect();
    out.push_str("\n## Metrics\n\n");
    out.push_str(&markdown_table(&table));
    out.push_str("\n## Against the paper's text\n\n");
    let find = |name: &str| runs.iter().find(|r| r.case.name == name);
    let dev2 = |r: &CaseRun| r.metrics[1].max_deviation.map(|v| v * deg);
    let ms = |v: Option<f64>| v.map_or_else(|| "–".to_owned(), |v| format!("{:.1} ms", v * 1e3));
    let pct = |v: Option<f64>| v.map_or_else(|| "–".to_owned(), |v| format!("{v:.2} %"));
    if let (Some(imc), Some(pid)) = (find("imc_tr_auto"), find("pid")) {
        if let (Some(p), Some(i)) = (dev2(pid), dev2(imc)) {
            out.push_str(&format!(
                "- Fig. 7 (θ2, §4.2): max |θ2| = {p:.3}° under PID (paper: \"vibrating about \
                 1 deg\"), {i:.4}° under IMC (paper: \"remains 0 deg\").\n"
            ));
        }
        out.push_str(&format!(
            "- Fig. 6 (θ1, §4.2): settling time (2 %) {} under IMC, {} under PID; overshoot \
             {} and {} (paper: \"quick settling time in IMC\").\n",
            ms(imc.metrics[0].settling_time),
            ms(pid.metrics[0].settling_time),
            pct(imc.metrics[0].overshoot_percent),
            pct(pid.metrics[0].overshoot_percent),
        ));
    }
    if let (Some(with), Some(without)) = (find("imc_tr_auto"), find("imc_no_ref_filter")) {
        out.push_str(&format!(
            "- Fig. 4: θ1 overshoot {} without the reference filter, {} with Tr = nλ (paper: \
             \"without ... overshoots\").\n",
            pct(without.metrics[0].overshoot_percent),
            pct(with.metrics[0].overshoot_percent),
        ));
    }
    let sweep: Vec<String> = [
        ("imc_tr_0.01", "0.01"),
        ("imc_tr_auto", "0.03"),
        ("imc_tr_0.06", "0.06"),
    ]
    .iter()
    .filter_map(|&(name, tr)| {
        find(name).map(|r| {
            format!(
                "Tr = {tr} s: overshoot {}, rise {}, settling {}",
                pct(r.metrics[0].overshoot_percent),
                ms(r.metrics[0].rise_time),
                ms(r.metrics[0].settling_time)
            )
        })
    })
    .collect();
    if !sweep.is_empty() {
        out.push_str(&format!(
            "- Fig. 5 (θ1): {} (paper: best at Tr = nλ = 0.03 s).\n",
            sweep.join("; ")
        ));
    }
    if let Some(r) = find("parallel_30") {
        let gap = r
            .run
            .rows
            .iter()
            .fold(0.0_f64, |m, row| m.max((row.theta[0] - row.theta[1]).abs()));
        out.push_str(&format!(
            "- parallel_30: max |θ1 − θ2| = {:.2e}° (the links stay parallel).\n",
            gap * deg
        ));
    }
    for name in ["disturbance_classical", "disturbance_literal"] {
        if let Some(r) = find(name) {
            out.push_str(&format!("- {name}: {}\n", drift(r)));
        }
    }
    if let Some(gs) = find("imc_tr_auto") {
        let against = |r: &CaseRun| {
            format!(
                "θ1 overshoot {}, rise {}, settling {}, max |θ2| {:.3}°, max |Δθ1| from \
                 Gauss-Seidel {}",
                pct(r.metrics[0].overshoot_percent),
                ms(r.metrics[0].rise_time),
                ms(r.metrics[0].settling_time),
                dev2(r).unwrap_or(f64::NAN),
                match max_theta1_difference(gs, r) * deg {
                    d if d >= 0.01 => format!("{d:.3}°"),
                    d => format!("{d:.1e}°"),
                },
            )
        };
        for (name, what) in [
            ("jacobi", "Jacobi master, master_delay = 0"),
            ("jacobi_compensated", "Jacobi master, master_delay = 1"),
        ] {
            if let Some(r) = find(name) {
                out.push_str(&format!(
                    "- {name} (not in the paper; {what}): {}; Gauss-Seidel (imc_tr_auto): \
                     overshoot {}, rise {}.\n",
                    against(r),
                    pct(gs.metrics[0].overshoot_percent),
                    ms(gs.metrics[0].rise_time),
                ));
            }
        }
    }
    out
}

/// `max |θ1(a) − θ1(b)|` over the communication points the two runs share (rad).
pub fn max_theta1_difference(a: &CaseRun, b: &CaseRun) -> f64 {
    a.run
        .rows
        .iter()
        .zip(&b.run.rows)
        .fold(0.0_f64, |m, (x, y)| m.max((x.theta[0] - y.theta[0]).abs()))
}

/// Final θ1 error and the internal model's output at the end and its slope over the last
/// second (degrees).
fn drift(r: &CaseRun) -> String {
    let deg = 180.0 / PI;
    let model = r.recorded("model_theta1");
    let time: Vec<f64> = r.run.rows.iter().map(|row| row.time).collect();
    let (Some(&end), Some(&t_end)) = (model.last(), time.last()) else {
        return "no rows".to_owned();
    };
    let k = time.iter().position(|&t| t >= t_end - 1.0).unwrap_or(0);
    let slope = if t_end > time[k] {
        (end - model[k]) / (t_end - time[k])
    } else {
        0.0
    };
    let angles = format!(
        "θ1 error at t = {t_end} s {:.2e}°, max |θ2| {:.3}°",
        r.metrics[0].final_error * deg,
        r.metrics[1].max_deviation.unwrap_or(f64::NAN) * deg,
    );
    if model.iter().all(|&v| v == 0.0) {
        return format!("{angles}; no internal model runs (model_theta1 = 0 throughout).");
    }
    format!(
        "{angles}; model_theta1 = {:.1}° at the end, slope over the last second {:.1}°/s.",
        end * deg,
        slope * deg,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CoupledRow;

    /// The cases that run a shipped set name it, and their parameters are its values: PID
    /// (`mode = 2`), the uncompensated Jacobi case (`master_delay = 0`); every named set
    /// exists.
    #[test]
    fn cases_name_the_shipped_sets() {
        let find = |name: &str| PAPER_CASES.iter().find(|c| c.name == name).unwrap();
        assert_eq!(find("pid").set, Some("pid"));
        assert_eq!(
            find("pid").parameters(),
            [("controller.mode".to_owned(), 2.0)]
        );
        assert_eq!(find("jacobi").set, Some("uncompensated"));
        assert_eq!(
            find("jacobi").parameters(),
            [("controller.master_delay".to_owned(), 0.0)]
        );
        for case in PAPER_CASES {
            let set = case.set.map_or(0, |name| {
                let set = scara_system::ROBOT.parameter_set(name);
                set.unwrap_or_else(|| panic!("{name}")).values.len()
            });
            assert_eq!(case.parameters().len(), set + case.params.len());
        }
    }

    fn run() -> CoupledRun {
        let rows = (0..=4)
            .map(|k| CoupledRow {
                time: f64::from(k) * 0.25,
                theta: [if k >= 2 { 1.0 } else { 0.0 }, 0.0],
                tau: [0.5, -f64::from(k)],
            })
            .collect();
        CoupledRun {
            rows,
            recorded: (0..=4).map(|k| vec![f64::from(k), 0.5]).collect(),
        }
    }

    #[test]
    fn csv_has_the_recorded_columns() {
        let csv = run_csv(&run(), &["plant.x", "controller.model_theta1"]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "time,theta1,theta2,tau1,tau2,plant.x,controller.model_theta1"
        );
        assert_eq!(lines[3], "5e-1,1e0,0e0,5e-1,-2e0,2e0,5e-1");
        assert_eq!(lines.len(), 6);
        let plain = CoupledRun {
            recorded: Vec::new(),
            ..run()
        };
        assert_eq!(
            run_csv(&plain, &[]).lines().nth(1),
            Some(plain.rows[0].csv_line().as_str())
        );
    }

    #[test]
    fn metrics_per_joint() {
        let step = |target| Step {
            t_step: 0.25,
            initial: 0.0,
            target,
        };
        let [m1, m2] = run_metrics(&run(), [step(1.0), step(0.0)]);
        assert_eq!(m1.final_error, 0.0);
        assert_eq!(m1.peak_torque, 0.5);
        assert_eq!(m2.max_deviation, Some(0.0));
        assert_eq!(m2.peak_torque, 4.0);
    }

    #[test]
    fn case_names_are_unique_file_names() {
        let mut names: Vec<&str> = PAPER_CASES.iter().map(|c| c.name).collect();
        assert_eq!(names.len(), 12);
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), PAPER_CASES.len());
        assert!(names.iter().all(|n| {
            n.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_.".contains(c))
        }));
    }
}
