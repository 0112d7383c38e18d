//! The Jacobi master (`scara_master::master::Algorithm::Jacobi`) through the packaged
//! archives, checked against an oracle master written here on the `Slave` API and against
//! the numbers four independent engines measured for the paper's IMC under Jacobi (issue 10;
//! libcosim, Ecos and FMPy's `simulate_ssp` exchange that way): overshoot 5.98 % against 0.21 %
//! under Gauss-Seidel, rise 27.1 ms against 44.6 ms, max |Δθ1| from Gauss-Seidel 5.39°.
//!
//! Why the oracle is a corrected Gauss-Seidel master and not one that feeds the controller
//! the angles one step late: under Jacobi the controller *steps* over `[t_k, t_k+1]` with
//! the angles of `t_k` (set at `t_k`), only its *output* at `t_k` is computed with the angles
//! of `t_k-1`. With the controller's discrete form `x_k+1 = A x_k + B θ_k`,
//! `τ = C x + D θ`, Jacobi's torque at `t_k` is `C x_k + D θ_k-1 = τ_GS,k − D (θ_k − θ_k-1)`:
//! a Gauss-Seidel run whose master takes the feedthrough `D` of the newest angle step back
//! out of the torque. `D` is measured on a separate controller instance (the IMC controller
//! is linear in its measured angles). A master that delays the angles themselves also delays
//! the controller's state update and is a different loop; the first test shows it.

use std::f64::consts::{FRAC_PI_6, PI};

use scara_master::{
    CoupledRow, CoupledRun, Fmu, Scenario, Slave,
    master::{
        Algorithm, CONTROLLER, ControllerPorts, PLANT, PlantPorts, communication_steps,
        split_coupled_params,
    },
    metrics::{JointMetrics, Step},
    paper::{PAPER_CASES, PAPER_STEP, run_case, run_metrics},
    run_scenario,
};

const DEG: f64 = PI / 180.0;
const H: f64 = 1e-3;
/// The paper's step: at 0.1 s to θ1 = 30°, θ2 stays 0.
const STEP: [Step; 2] = [
    Step {
        t_step: 0.1,
        initial: 0.0,
        target: FRAC_PI_6,
    },
    Step {
        t_step: 0.1,
        initial: 0.0,
        target: 0.0,
    },
];

fn fmus() -> (Fmu, Fmu) {
    (Fmu::plant().unwrap(), Fmu::controller().unwrap())
}

fn run(fmus: &(Fmu, Fmu), params: &[(&str, f64)], algorithm: Algorithm, stop: f64) -> CoupledRun {
    let scenario = Scenario {
        params: params.to_vec(),
        algorithm,
        ..Scenario::default()
    };
    run_scenario(&fmus.0, &fmus.1, &scenario, H, stop)
        .unwrap_or_else(|e| panic!("{params:?}, {algorithm}: {e}"))
}

fn metrics(run: &CoupledRun) -> [JointMetrics; 2] {
    run_metrics(run, STEP)
}

/// `max_k |a_k − b_k|` of the angles (joint `j`) and of the torques (both joints).
fn max_diff(a: &[CoupledRow], b: &[CoupledRow], j: usize) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold((0.0_f64, 0.0_f64), |(dt, du), (x, y)| {
            assert_eq!(x.time.to_bits(), y.time.to_bits());
            let du2 = (x.tau[0] - y.tau[0]).abs().max((x.tau[1] - y.tau[1]).abs());
            (dt.max((x.theta[j] - y.theta[j]).abs()), du.max(du2))
        })
}

fn max_theta_diff(a: &[CoupledRow], b: &[CoupledRow]) -> f64 {
    max_diff(a, b, 0).0.max(max_diff(a, b, 1).0)
}

/// A plant and a controller instance with `params` set, both initialized for `[0, stop]`.
fn instances(fmus: &(Fmu, Fmu), params: &[(&str, f64)], stop: f64) -> (Slave, Slave) {
    let (plant_params, controller_params) = split_coupled_params(params).unwrap();
    let mut plant = fmus.0.instantiate("oracle_plant").unwrap();
    let mut controller = fmus.1.instantiate("oracle_controller").unwrap();
    plant.set_all(&plant_params).unwrap();
    controller.set_all(&controller_params).unwrap();
    controller.initialize(0.0, Some(stop)).unwrap();
    plant.initialize(0.0, Some(stop)).unwrap();
    (plant, controller)
}

/// The controller's feedthrough `D = ∂τ/∂θ`, column by column, probed with unit angle steps
/// on a fresh instance at `t_0` (its output is affine in the measured angles).
fn feedthrough(fmus: &(Fmu, Fmu), params: &[(&str, f64)]) -> [[f64; 2]; 2] {
    let (mut plant, mut c) = instances(fmus, params, 1.0);
    let ports = ControllerPorts::resolve(c.fmu()).unwrap();
    ports.set_theta(&mut c, [0.0, 0.0]).unwrap();
    let tau0 = ports.read_tau(&mut c).unwrap();
    let mut d = [[0.0; 2]; 2];
    for j in 0..2 {
        let mut e = [0.0; 2];
        e[j] = 1.0;
        ports.set_theta(&mut c, e).unwrap();
        let tau = ports.read_tau(&mut c).unwrap();
        for i in 0..2 {
            d[i][j] = tau[i] - tau0[i];
        }
    }
    // Affine: half the step gives half the change.
    ports.set_theta(&mut c, [0.5, -0.25]).unwrap();
    let tau = ports.read_tau(&mut c).unwrap();
    for i in 0..2 {
        let want = tau0[i] + 0.5 * d[i][0] - 0.25 * d[i][1];
        assert!(
            (tau[i] - want).abs() <= 1e-9 * (1.0 + want.abs()),
            "the controller is not affine in θ: τ{} = {} vs {want}",
            i + 1,
            tau[i]
        );
    }
    c.terminate().unwrap();
    plant.terminate().unwrap();
    d
}

/// How the oracle masters feed the controller.
#[derive(Clone, Copy, PartialEq)]
enum Oracle {
    /// Gauss-Seidel, with `D (θ_k − θ_k-1)` taken back out of the torque.
    FeedthroughDelayed,
    /// Gauss-Seidel with the controller measuring `θ_k-1` at `t_k` (state and output).
    AnglesDelayed,
}

/// A Gauss-Seidel master written on the `Slave` API (not the library's loop): at each `t_k`
/// the controller gets the angles, its torques go to the plant, both step; `oracle` says
/// what it does with the angle of the previous point. `θ_-1` is what the controller holds
/// before the first exchange: its start values (a Jacobi master reads the torques at `t_0`
/// before it sets any input).
fn oracle_run(
    fmus: &(Fmu, Fmu),
    params: &[(&str, f64)],
    stop: f64,
    oracle: Oracle,
) -> Vec<CoupledRow> {
    let d = feedthrough(fmus, params);
    let (mut plant, mut controller) = instances(fmus, params, stop);
    let pp = PlantPorts::resolve(plant.fmu()).unwrap();
    let cp = ControllerPorts::resolve(controller.fmu()).unwrap();
    let read_theta = |plant: &mut Slave| {
        let row = pp.read(plant, 0.0).unwrap();
        [row.theta1, row.theta2]
    };
    let mut prev = [
        controller.get_real_by_name("theta1").unwrap(),
        controller.get_real_by_name("theta2").unwrap(),
    ];
    let steps = communication_steps(0.0, H, stop).unwrap();
    let mut rows = Vec::with_capacity(steps.len() + 1);
    for k in 0..=steps.len() {
        let time = steps.get(k).map_or(stop, |s| s.0);
        let theta = read_theta(&mut plant);
        let tau = match oracle {
            Oracle::FeedthroughDelayed => {
                cp.set_theta(&mut controller, theta).unwrap();
                let t = cp.read_tau(&mut controller).unwrap();
                let dt = [theta[0] - prev[0], theta[1] - prev[1]];
                [
                    t[0] - (d[0][0] * dt[0] + d[0][1] * dt[1]),
                    t[1] - (d[1][0] * dt[0] + d[1][1] * dt[1]),
                ]
            }
            Oracle::AnglesDelayed => {
                cp.set_theta(&mut controller, prev).unwrap();
                cp.read_tau(&mut controller).unwrap()
            }
        };
        pp.set_tau(&mut plant, tau).unwrap();
        rows.push(CoupledRow { time, theta, tau });
        prev = theta;
        if let Some(&(t, hk)) = steps.get(k) {
            controller.do_step(t, hk).unwrap();
            plant.do_step(t, hk).unwrap();
        }
    }
    controller.terminate().unwrap();
    plant.terminate().unwrap();
    rows
}

/// Jacobi is Gauss-Seidel with the controller's direct feedthrough acting one step late, from
/// a plant started off the controller's start values (θ1(0) = 0.2 rad, so the first point's
/// exchange matters) through the 30° step: to rounding. With `master_delay = 0`: the
/// controller's torques use the angles set, whatever the order of the master's calls.
#[test]
fn jacobi_is_gauss_seidel_with_the_feedthrough_one_step_late() {
    let fmus = fmus();
    let params = [
        ("plant.theta1_start", 0.2),
        ("plant.theta2_start", -0.1),
        ("controller.master_delay", 0.0),
    ];
    let stop = 0.5;
    let jacobi = run(&fmus, &params, Algorithm::Jacobi, stop).rows;
    let gs = run(&fmus, &params, Algorithm::GaussSeidel, stop).rows;
    let oracle = oracle_run(&fmus, &params, stop, Oracle::FeedthroughDelayed);
    let (d1, dtau) = max_diff(&jacobi, &oracle, 0);
    let d = max_theta_diff(&jacobi, &oracle);
    println!(
        "Jacobi vs feedthrough-delayed Gauss-Seidel: max |Δθ| {d:.2e} rad (θ1 {d1:.2e}), \
         max |Δτ| {dtau:.2e} N.m"
    );
    assert!(d <= 1e-12, "Jacobi differs from the oracle by {d:e} rad");
    assert!(dtau <= 1e-9, "torques differ by {dtau:e} N.m");
    // The oracle is not trivially Gauss-Seidel: the delay changes the run by degrees.
    let from_gs = max_theta_diff(&jacobi, &gs);
    assert!(
        from_gs > 1.0 * DEG,
        "Jacobi is only {from_gs:e} rad from Gauss-Seidel"
    );
    // Delaying the angles themselves (state and output) is a different loop.
    let delayed = oracle_run(&fmus, &params, stop, Oracle::AnglesDelayed);
    let other = max_theta_diff(&jacobi, &delayed);
    println!("Jacobi vs angle-delayed Gauss-Seidel: max |Δθ| {other:.2e} rad");
    assert!(other > 1e-3 * DEG, "{other:e}");
}

/// The paper's IMC under Jacobi: the numbers four engines measured (issue 10), from the
/// `jacobi` and `imc_tr_auto` cases of the report.
#[test]
fn jacobi_overshoots_as_the_engines_measured() {
    let fmus = fmus();
    let case = |name: &str| {
        let case = PAPER_CASES.iter().find(|c| c.name == name).unwrap();
        run_case(&fmus.0, &fmus.1, case).unwrap()
    };
    let (gs, jacobi) = (case("imc_tr_auto"), case("jacobi"));
    assert_eq!(jacobi.case.algorithm, Algorithm::Jacobi);
    // The shipped set `uncompensated` of ScaraRobot.ssp: master_delay = 0.
    assert_eq!(jacobi.case.set, Some("uncompensated"));
    assert_eq!(
        jacobi.case.parameters(),
        [("controller.master_delay".to_owned(), 0.0)]
    );
    let [g, j] = [&gs, &jacobi].map(|r| r.metrics[0]);
    let overshoot = |m: JointMetrics| m.overshoot_percent.unwrap();
    let rise = |m: JointMetrics| m.rise_time.unwrap() * 1e3;
    let dtheta1 = max_diff(&gs.run.rows, &jacobi.run.rows, 0).0 / DEG;
    println!(
        "Gauss-Seidel: overshoot {:.2} %, rise {:.1} ms; Jacobi: overshoot {:.2} %, rise \
         {:.1} ms, max |Δθ1| {dtheta1:.2}°",
        overshoot(g),
        rise(g),
        overshoot(j),
        rise(j)
    );
    assert!((0.15..=0.3).contains(&overshoot(g)), "{g:?}");
    assert!((44.1..=45.1).contains(&rise(g)), "{g:?}");
    assert!((5.5..=6.5).contains(&overshoot(j)), "{j:?}");
    assert!((26.6..=27.6).contains(&rise(j)), "{j:?}");
    assert!((5.2..=5.6).contains(&dtheta1), "max |Δθ1| {dtheta1}°");
    // Jacobi's delay is in the loop, not in the record: the rows keep the grid.
    assert_eq!(jacobi.run.rows.len(), gs.run.rows.len());
    assert_eq!(PAPER_STEP, H);
}

/// The recorded variables are read with the row's outputs: under Jacobi a recorded
/// `controller.tau1` is the row's torque (read before the inputs are set), and the
/// disturbance is added to what the plant gets, not to the row.
#[test]
fn jacobi_records_with_the_outputs() {
    let fmus = fmus();
    let scenario = Scenario {
        params: vec![],
        torque_offset: [0.01, 0.0],
        record: vec![(CONTROLLER, "tau1"), (PLANT, "tau1"), (PLANT, "theta1")],
        algorithm: Algorithm::Jacobi,
        order: None,
    };
    let r = run_scenario(&fmus.0, &fmus.1, &scenario, H, 0.3).unwrap();
    for (k, row) in r.rows.iter().enumerate() {
        let rec = &r.recorded[k];
        assert_eq!(rec[0].to_bits(), row.tau[0].to_bits(), "row {k}");
        assert_eq!(rec[2].to_bits(), row.theta[0].to_bits(), "row {k}");
        // The plant's input still holds the previous point's torque plus the disturbance.
        if k > 0 {
            let want = r.rows[k - 1].tau[0] + 0.01;
            assert_eq!(rec[1].to_bits(), want.to_bits(), "row {k}");
        }
    }
}

/// Jacobi compensation (`controller.master_delay = 1`): the controller predicts the angles one
/// step ahead, so Jacobi gives back Gauss-Seidel's response; and since its torques then no
/// longer depend on the angles set at the current point, Gauss-Seidel and Jacobi give the
/// same run bit for bit. Needs the controller's `master_delay` parameter.
#[test]
fn master_delay_compensates_jacobi() {
    let fmus = fmus();
    let compensated = [("controller.master_delay", 1.0)];
    let gs = run(&fmus, &[], Algorithm::GaussSeidel, 1.0);
    let jc = run(&fmus, &compensated, Algorithm::Jacobi, 1.0);
    let gc = run(&fmus, &compensated, Algorithm::GaussSeidel, 1.0);
    let (dtheta1, _) = max_diff(&gs.rows, &jc.rows, 0);
    let [g, j] = [&gs, &jc].map(metrics);
    println!(
        "Jacobi + master_delay = 1: max |Δθ1| from Gauss-Seidel {:.2e}°, max |θ2| {:.4}°, \
         overshoot {:.3} %, rise {:.2} ms (Gauss-Seidel {:.2} ms)",
        dtheta1 / DEG,
        j[1].max_deviation.unwrap() / DEG,
        j[0].overshoot_percent.unwrap(),
        j[0].rise_time.unwrap() * 1e3,
        g[0].rise_time.unwrap() * 1e3,
    );
    assert!(dtheta1 <= 0.01 * DEG, "max |Δθ1| {}°", dtheta1 / DEG);
    assert!(j[1].max_deviation.unwrap() <= 0.1 * DEG, "{:?}", j[1]);
    assert!(j[0].overshoot_percent.unwrap() <= 0.3, "{:?}", j[0]);
    let drise = (j[0].rise_time.unwrap() - g[0].rise_time.unwrap()).abs();
    assert!(drise <= 1e-3, "rise times differ by {drise} s");
    assert_eq!(jc.rows.len(), gc.rows.len());
    for (k, (a, b)) in jc.rows.iter().zip(&gc.rows).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "row {k}: {a:?} vs {b:?}");
    }
    // The compensated paper case is this run.
    let case = PAPER_CASES
        .iter()
        .find(|c| c.name == "jacobi_compensated")
        .unwrap();
    assert_eq!(case.algorithm, Algorithm::Jacobi);
    assert_eq!(case.params, compensated);
}
