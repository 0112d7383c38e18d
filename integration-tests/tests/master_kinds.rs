//! The packaged FMUs under every kind of co-simulation master, with nothing set (the FMUs'
//! start values: `master_algorithm = 0`, automatic), through the library's master
//! (`scara_master::master`, the loop of `scara-master closed-loop --algorithm …`): the
//! paper's response in each, measured against the Gauss-Seidel run with `master_delay = 0`
//! pinned (the direct feedthrough of the angles just set: exact under Gauss-Seidel). The goal
//! of each kind: θ1 within 0.01° of it, overshoot at most 0.3 % (PID: 20.8 ± 0.3 %). The
//! masters connect the torques' time stamp `tau_time` (`scara_loop`), which a sequential
//! master that steps the controller first needs; without it, that order is the Gauss-Seidel
//! loop with the plant's clock one step behind, which no FMU can see, and the controller
//! warns.

use scara_master::logging::{FmuMessage, take_messages};
use scara_master::master::{
    Algorithm, CONTROLLER, ControllerPorts, CoupledRow, PLANT, PlantPorts, Scenario,
    communication_steps, run_scenario,
};
use scara_master::slave::{Fmu, Slave};

const H: f64 = 1e-3;
const STOP: f64 = 1.0;
const DEG: f64 = std::f64::consts::PI / 180.0;
/// The paper's step of θ1 (the controller's `step_theta1` start value).
const STEP: f64 = std::f64::consts::PI / 6.0;

/// The master kinds: algorithm and staggered order.
const KINDS: [(&str, Algorithm, Option<[usize; 2]>); 4] = [
    ("Gauss-Seidel", Algorithm::GaussSeidel, None),
    ("Jacobi", Algorithm::Jacobi, None),
    (
        "staggered, plant first",
        Algorithm::Staggered,
        Some([PLANT, CONTROLLER]),
    ),
    (
        "staggered, controller first",
        Algorithm::Staggered,
        Some([CONTROLLER, PLANT]),
    ),
];

fn fmus() -> (Fmu, Fmu) {
    (Fmu::plant().unwrap(), Fmu::controller().unwrap())
}

fn run(
    fmus: &(Fmu, Fmu),
    params: &[(&str, f64)],
    algorithm: Algorithm,
    order: Option<[usize; 2]>,
) -> Vec<CoupledRow> {
    let scenario = Scenario {
        params: params.to_vec(),
        algorithm,
        order: order.map(|o| o.to_vec()),
        ..Scenario::default()
    };
    run_scenario(&fmus.0, &fmus.1, &scenario, H, STOP)
        .unwrap_or_else(|e| panic!("{params:?}, {algorithm}: {e}"))
        .rows
}

fn max_theta1_diff(a: &[CoupledRow], b: &[CoupledRow]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.theta[0] - y.theta[0]).abs())
        .fold(0.0, f64::max)
}

fn overshoot_percent(rows: &[CoupledRow]) -> f64 {
    (rows.iter().map(|r| r.theta[0]).fold(f64::MIN, f64::max) / STEP - 1.0) * 100.0
}

#[test]
fn every_master_kind_gives_the_papers_response_with_nothing_set() {
    let fmus = fmus();
    for (mode, params) in [("IMC", &[][..]), ("PID", &[("controller.mode", 2.0)][..])] {
        let mut pinned = params.to_vec();
        pinned.push(("controller.master_delay", 0.0));
        let gs = run(&fmus, &pinned, Algorithm::GaussSeidel, None);
        for (kind, algorithm, order) in KINDS {
            let rows = run(&fmus, params, algorithm, order);
            let off = max_theta1_diff(&gs, &rows) / DEG;
            let overshoot = overshoot_percent(&rows);
            println!("{mode}, {kind}: θ1 {off:.2e}° off Gauss-Seidel, overshoot {overshoot:.3} %");
            assert!(off <= 0.01, "{mode}, {kind}: θ1 {off:e}° off Gauss-Seidel");
            match mode {
                "IMC" => assert!(overshoot <= 0.3, "{kind}: overshoot {overshoot} %"),
                _ => assert!(
                    (overshoot - 20.8).abs() <= 0.3,
                    "{kind}: PID overshoot {overshoot} %"
                ),
            }
            // Gauss-Seidel and the plant-first order see the angles of the same point: the
            // pinned run itself.
            if kind == "Gauss-Seidel" || kind == "staggered, plant first" {
                assert!(off == 0.0, "{mode}, {kind}: {off:e}°");
            }
        }
    }
}

/// What each FMU logged (Info under `logEvents`: the masters' slaves log), by instance.
fn messages(instance: &str) -> String {
    take_messages(instance)
        .iter()
        .map(|m: &FmuMessage| m.text.clone())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_fmus_say_what_they_detected() {
    let fmus = fmus();
    for (kind, algorithm, order, controller_says, plant_says) in [
        (
            "Gauss-Seidel",
            Algorithm::GaussSeidel,
            None,
            "a Gauss-Seidel master",
            None,
        ),
        (
            "Jacobi",
            Algorithm::Jacobi,
            None,
            "a Jacobi master (or Gauss-Seidel)",
            None,
        ),
        (
            "plant first",
            Algorithm::Staggered,
            Some([PLANT, CONTROLLER]),
            "a staggered (sequential) master that steps the plant first",
            None,
        ),
        (
            "controller first",
            Algorithm::Staggered,
            Some([CONTROLLER, PLANT]),
            "a Jacobi master (or Gauss-Seidel)",
            Some("the master steps the controller before the plant"),
        ),
    ] {
        // Messages are kept per instance name: drop any of an earlier test first.
        take_messages("plant");
        take_messages("controller");
        run(&fmus, &[], algorithm, order);
        let (c, p) = (messages("controller"), messages("plant"));
        assert!(
            c.contains(controller_says),
            "{kind}: controller logged\n{c}"
        );
        match plant_says {
            Some(text) => assert!(p.contains(text), "{kind}: plant logged\n{p}"),
            None => assert!(!p.contains("stamped"), "{kind}: plant logged\n{p}"),
        }
        assert!(!c.contains("Assuming"), "{kind}: {c}");
    }
}

/// The master kinds the controller's README measures, on the `Slave` API (every call
/// explicit): each with its call order at a point and whether it passes `tau_time`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Set the angles, read the torques, step both.
    GaussSeidel,
    /// Read every output, set every input, step both.
    Jacobi,
    /// Read, set, read the torques again (not what the plant gets: as Ecos), step both.
    JacobiRereading,
    /// Each FMU set from the others' outputs after their last step, stepped, read; the plant
    /// first; `tau_time` passed (without it: the same run, and the warning that the order is
    /// assumed).
    PlantFirst,
    /// The same, the controller first; `stamped`: `tau_time` passed to the plant.
    ControllerFirst { stamped: bool },
}

impl Kind {
    const ALL: [Kind; 6] = [
        Kind::GaussSeidel,
        Kind::Jacobi,
        Kind::JacobiRereading,
        Kind::PlantFirst,
        Kind::ControllerFirst { stamped: true },
        Kind::ControllerFirst { stamped: false },
    ];

    fn describe(self) -> &'static str {
        match self {
            Kind::GaussSeidel => "Gauss-Seidel: set θ, read τ, step",
            Kind::Jacobi => "Jacobi: read τ, set θ, step",
            Kind::JacobiRereading => "Jacobi, τ read again after the set (as Ecos)",
            Kind::PlantFirst => "staggered, plant first, `tau_time` connected",
            Kind::ControllerFirst { stamped: true } => {
                "staggered, controller first, `tau_time` connected"
            }
            Kind::ControllerFirst { stamped: false } => {
                "staggered, controller first, `tau_time` not connected"
            }
        }
    }

    /// The `master_algorithm` that pins this kind.
    fn pinned(self) -> f64 {
        match self {
            Kind::GaussSeidel => 1.0,
            Kind::Jacobi | Kind::JacobiRereading => 2.0,
            Kind::PlantFirst => 3.0,
            Kind::ControllerFirst { stamped: true } => 2.0,
            Kind::ControllerFirst { stamped: false } => 4.0,
        }
    }
}

/// One run of `kind` with `params` (controller parameters by name): θ at every point
/// `t_k = k h`, k = 0..N, and the controller's warnings.
fn drive(fmus: &(Fmu, Fmu), params: &[(&str, f64)], kind: Kind) -> (Vec<[f64; 2]>, Vec<String>) {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static RUN: AtomicUsize = AtomicUsize::new(0);
    let n = RUN.fetch_add(1, Ordering::Relaxed);
    let name = format!("kinds{n}_controller");
    let mut plant = fmus.0.instantiate(&format!("kinds{n}_plant")).unwrap();
    let mut controller = fmus.1.instantiate(&name).unwrap();
    controller.set_all(params).unwrap();
    controller.initialize(0.0, Some(STOP)).unwrap();
    plant.initialize(0.0, Some(STOP)).unwrap();
    let pp = PlantPorts::resolve(plant.fmu()).unwrap();
    let cp = ControllerPorts::resolve(controller.fmu()).unwrap();
    let stamp = [
        controller.fmu().real_refs(&["tau_time"]).unwrap()[0],
        plant.fmu().real_refs(&["tau_time"]).unwrap()[0],
    ];
    let stamped = matches!(
        kind,
        Kind::PlantFirst | Kind::ControllerFirst { stamped: true }
    );
    let theta_of = |plant: &mut Slave| {
        let row = pp.read(plant, 0.0).unwrap();
        [row.theta1, row.theta2]
    };
    // Reads the torques (and the stamp, if the master passes it) and gives them to the plant.
    let pass = |controller: &mut Slave, plant: &mut Slave| {
        let tau = cp.read_tau(controller).unwrap();
        pp.set_tau(plant, tau).unwrap();
        if stamped {
            let mut t = [0.0];
            controller.get_real(&stamp[..1], &mut t).unwrap();
            plant.set_real(&stamp[1..], &t).unwrap();
        }
    };
    let mut rows = vec![theta_of(&mut plant)];
    if kind == Kind::PlantFirst {
        pass(&mut controller, &mut plant);
    }
    for (t, hk) in communication_steps(0.0, H, STOP).unwrap() {
        let theta = theta_of(&mut plant);
        match kind {
            Kind::GaussSeidel => {
                cp.set_theta(&mut controller, theta).unwrap();
                pass(&mut controller, &mut plant);
            }
            Kind::Jacobi | Kind::JacobiRereading => {
                pass(&mut controller, &mut plant);
                cp.set_theta(&mut controller, theta).unwrap();
                if kind == Kind::JacobiRereading {
                    cp.read_tau(&mut controller).unwrap();
                }
            }
            Kind::PlantFirst => {
                plant.do_step(t, hk).unwrap();
                cp.set_theta(&mut controller, theta_of(&mut plant)).unwrap();
                controller.do_step(t, hk).unwrap();
                pass(&mut controller, &mut plant);
            }
            Kind::ControllerFirst { .. } => {
                cp.set_theta(&mut controller, theta).unwrap();
                controller.do_step(t, hk).unwrap();
                pass(&mut controller, &mut plant);
                plant.do_step(t, hk).unwrap();
            }
        }
        if matches!(
            kind,
            Kind::GaussSeidel | Kind::Jacobi | Kind::JacobiRereading
        ) {
            controller.do_step(t, hk).unwrap();
            plant.do_step(t, hk).unwrap();
        }
        rows.push(theta_of(&mut plant));
    }
    controller.terminate().unwrap();
    plant.terminate().unwrap();
    let warnings = take_messages(&name)
        .into_iter()
        .filter(|m| m.level == log::Level::Warn)
        .map(|m| m.text)
        .collect();
    (rows, warnings)
}

fn theta1_off(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).abs())
        .fold(0.0, f64::max)
        / DEG
}

fn overshoot(rows: &[[f64; 2]]) -> f64 {
    (rows.iter().map(|r| r[0]).fold(f64::MIN, f64::max) / STEP - 1.0) * 100.0
}

/// `max |Δθ1|` (°) and overshoot (%) as a table cell.
fn cell(off: f64, overshoot: f64) -> String {
    let off = match off {
        0.0 => "0".to_owned(),
        d if d >= 0.01 => format!("{d:.2}°"),
        d => format!("{d:.1e}°"),
    };
    format!("{off}, {overshoot:.2} %")
}

/// The controller README's table (`controller-fmu/README.md`, block `master-kinds`): every
/// kind of master with nothing set, with the older `master_delay` settings and with the kind
/// pinned, against the Gauss-Seidel run with `master_delay = 0`; and the goal with nothing
/// set checked for every kind the controller can tell apart.
#[test]
fn the_controllers_table_of_master_kinds() {
    let fmus = fmus();
    let pid = [("mode", 2.0)];
    let (gs, _) = drive(&fmus, &[("master_delay", 0.0)], Kind::GaussSeidel);
    let (gs_pid, _) = drive(
        &fmus,
        &[("mode", 2.0), ("master_delay", 0.0)],
        Kind::GaussSeidel,
    );
    let mut table = String::from(
        "| master (h = 1 ms) | nothing set: IMC | nothing set: PID | `master_delay = 0` | \
         `master_delay = 1` | pinned `master_algorithm` | warning with nothing set |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for kind in Kind::ALL {
        let (auto, warned) = drive(&fmus, &[], kind);
        let (auto_pid, _) = drive(&fmus, &pid, kind);
        let (md0, _) = drive(&fmus, &[("master_delay", 0.0)], kind);
        let (md1, _) = drive(&fmus, &[("master_delay", 1.0)], kind);
        let (pinned, _) = drive(&fmus, &[("master_algorithm", kind.pinned())], kind);
        let (off, off_pid) = (theta1_off(&gs, &auto), theta1_off(&gs_pid, &auto_pid));
        if kind != (Kind::ControllerFirst { stamped: false }) {
            assert!(off <= 0.01 && overshoot(&auto) <= 0.3, "{kind:?}: {off}°");
            assert!(
                off_pid <= 0.01 && (overshoot(&auto_pid) - 20.8).abs() <= 0.3,
                "{kind:?}, PID: {off_pid}°"
            );
            assert!(warned.is_empty(), "{kind:?}: {warned:?}");
        } else {
            assert!(
                off > 0.1 && warned.len() == 1,
                "{kind:?}: {off}°, {warned:?}"
            );
        }
        // The pinned kind meets the goal in every kind, the controller-first order too.
        assert!(theta1_off(&gs, &pinned) <= 0.01, "{kind:?} pinned");
        table.push_str(&format!(
            "| {} | {} | {} | {} | {} | {}: {} | {} |\n",
            kind.describe(),
            cell(off, overshoot(&auto)),
            cell(off_pid, overshoot(&auto_pid)),
            cell(theta1_off(&gs, &md0), overshoot(&md0)),
            cell(theta1_off(&gs, &md1), overshoot(&md1)),
            kind.pinned(),
            cell(theta1_off(&gs, &pinned), overshoot(&pinned)),
            if warned.is_empty() {
                "none"
            } else {
                "yes: the order is assumed plant-first"
            },
        ));
    }
    table.push_str(
        "\nEach cell: max |Δθ1| from the Gauss-Seidel run with `master_delay = 0` (PID: from \
         PID's), then θ1's overshoot. Rendered by `integration-tests/tests/master_kinds.rs` \
         (`UPDATE_README=1 cargo test -p integration-tests --test master_kinds`).\n",
    );
    integration_tests::generated::check_block(
        "controller-fmu/README.md",
        "master-kinds",
        &table,
        "cargo test -p integration-tests --test master_kinds",
    );
}

/// A staggered master that steps the controller first and does not pass the torques' time
/// stamp, on the `Slave` API (the library's loop always connects it): the same loop as
/// Gauss-Seidel with the plant one step ahead of its clock: the angles the plant has at t_k
/// are those of the Gauss-Seidel run at t_k+1, on this nonlinear plant too (it is
/// time-invariant). The controller cannot see it and says so.
#[test]
fn controller_first_without_the_stamp_runs_one_step_early_and_is_warned() {
    let fmus = fmus();
    let gs = run(
        &fmus,
        &[("controller.master_delay", 0.0)],
        Algorithm::GaussSeidel,
        None,
    );
    let mut plant = fmus.0.instantiate("unstamped_plant").unwrap();
    let mut controller = fmus.1.instantiate("unstamped_controller").unwrap();
    controller.initialize(0.0, Some(STOP)).unwrap();
    plant.initialize(0.0, Some(STOP)).unwrap();
    let pp = PlantPorts::resolve(plant.fmu()).unwrap();
    let cp = ControllerPorts::resolve(controller.fmu()).unwrap();
    let theta_of = |plant: &mut Slave| {
        let row = pp.read(plant, 0.0).unwrap();
        [row.theta1, row.theta2]
    };
    let mut theta = theta_of(&mut plant);
    let mut rows = Vec::new();
    for (t, hk) in communication_steps(0.0, H, STOP).unwrap() {
        cp.set_theta(&mut controller, theta).unwrap();
        controller.do_step(t, hk).unwrap();
        let tau = cp.read_tau(&mut controller).unwrap();
        pp.set_tau(&mut plant, tau).unwrap();
        rows.push(theta);
        plant.do_step(t, hk).unwrap();
        theta = theta_of(&mut plant);
    }
    rows.push(theta);
    let peak = gs.iter().map(|r| r.theta[0].abs()).fold(0.0, f64::max);
    let early = rows[1..]
        .iter()
        .zip(&gs[2..])
        .map(|(a, b)| (a[0] - b.theta[0]).abs().max((a[1] - b.theta[1]).abs()))
        .fold(0.0, f64::max);
    assert!(early <= 1e-12 * peak, "one step early: {early:e} rad");
    let same_time = rows
        .iter()
        .zip(&gs)
        .map(|(a, b)| (a[0] - b.theta[0]).abs())
        .fold(0.0, f64::max);
    assert!(same_time > 0.5 * DEG, "{same_time:e} rad");
    let warned: Vec<FmuMessage> = take_messages("unstamped_controller")
        .into_iter()
        .filter(|m| m.level == log::Level::Warn)
        .collect();
    assert!(
        warned.len() == 1 && warned[0].text.contains("set master_algorithm = 4"),
        "{warned:?}"
    );
}
