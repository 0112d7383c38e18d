//! The Gauss-Seidel closed loop of plant and controller through the raw C ABI: the same FMI
//! calls, in the same order, and the same rows as `simulate_scenario` of
//! `scara-master/src/master.rs` with `Algorithm::GaussSeidel` (run by `scara-master closed-loop`).

use fmu_registry::{controller, plant};

use fmi2_loader::{CallError, Instance, InstantiateArgs, Library};

/// The communication points of a run of whole steps `h` from 0 to `stop`: `(t_k, h)` with
/// `t_k = k h` computed, never summed (as the fmi-importer master's `communication_steps`
/// gives them when `stop / h` is an integer, which is all this master needs).
pub(crate) fn whole_steps(h: f64, stop: f64) -> Result<Vec<(f64, f64)>, String> {
    let n = (stop / h).round();
    if !(h.is_finite() && h > 0.0 && stop.is_finite() && (1.0..=1e9).contains(&n))
        || (n * h - stop).abs() > 1e-9 * stop
    {
        return Err(format!(
            "need a whole number of steps h = {h} s in 0..{stop} s (at most 1e9)"
        ));
    }
    Ok((0..n as u64).map(|k| (k as f64 * h, h)).collect())
}

/// One communication point: the plant's angles and the controller's torques at `time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Row {
    pub(crate) time: f64,
    pub(crate) theta: [f64; 2],
    pub(crate) tau: [f64; 2],
}

/// The CSV header, as `CoupledRow::CSV_HEADER`.
pub(crate) const CSV_HEADER: &str = "time,theta1,theta2,tau1,tau2";

impl Row {
    /// The row as CSV, each value `{:e}` (the shortest form that reads back to the same
    /// `f64`), as `CoupledRow::csv_line`.
    pub(crate) fn csv_line(&self) -> String {
        format!(
            "{:e},{:e},{:e},{:e},{:e}",
            self.time, self.theta[0], self.theta[1], self.tau[0], self.tau[1]
        )
    }
}

/// The whole CSV file: header, one line per row, each ending in `\n`.
pub(crate) fn csv(rows: &[Row]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for row in rows {
        out.push_str(&row.csv_line());
        out.push('\n');
    }
    out
}

/// The controller's `mode` switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    Imc = 1,
    Pid = 2,
}

const PLANT: usize = 0;
const CONTROLLER: usize = 1;
/// Gauss-Seidel: the controller is fed and stepped first, then the plant.
const ORDER: [usize; 2] = [CONTROLLER, PLANT];

/// The links of the loop: the connections of `scara_system::ROBOT` (the paper's loop and
/// the torques' time stamp `tau_time`, as `master::scara_loop`), resolved once to (component
/// index, value reference); its components `plant`, `controller` are [`PLANT`],
/// [`CONTROLLER`] (checked by the tests).
static LINKS: std::sync::LazyLock<Vec<scara_system::Link>> = std::sync::LazyLock::new(|| {
    scara_system::ROBOT
        .links()
        .expect("scara_system::ROBOT resolves against the registry's tables")
});

/// One FMI call on `slaves[i]`, failing with the instance, the function, the status and
/// what was logged since the call ([`CallError`]).
fn on(
    slaves: &mut [Instance],
    i: usize,
    f: impl FnOnce(&mut Instance) -> Result<(), CallError>,
) -> Result<(), String> {
    f(&mut slaves[i]).map_err(|e| e.to_string())
}

/// The exchange and the row at one communication point (`CoupledLoop::point` with
/// Gauss-Seidel): for the controller, then the plant, each link into it copies one value
/// (`fmi2GetReal` of one vr, `fmi2SetReal` of one vr); then the plant's two angles and the
/// controller's two torques are read.
fn point(slaves: &mut [Instance], time: f64) -> Result<Row, String> {
    for to in ORDER {
        for l in LINKS.iter().filter(|l| l.to == to) {
            let (from, from_vr, to_vr) = (l.from, l.from_vr, l.to_vr);
            let mut v = [0.0];
            on(slaves, from, |s| s.get_real(&[from_vr], &mut v))?;
            on(slaves, to, |s| s.set_real(&[to_vr], &v))?;
        }
    }
    let mut theta = [0.0; 2];
    on(slaves, PLANT, |s| {
        s.get_real(&[plant::vr::THETA1, plant::vr::THETA2], &mut theta)
    })?;
    let mut tau = [0.0; 2];
    on(slaves, CONTROLLER, |s| {
        s.get_real(&[controller::vr::TAU1, controller::vr::TAU2], &mut tau)
    })?;
    Ok(Row { time, theta, tau })
}

/// The closed loop from 0 to `stop` with steps `h`, as `run_scenario` with `controller.mode`
/// set: instances `plant` then `controller` (not visible, logging on, the given resource
/// URIs); `fmi2SetInteger(mode)` on the controller; for the controller then the plant
/// `fmi2SetupExperiment` (tolerance not defined, start 0, stop time defined), Enter and
/// ExitInitializationMode; at each `t_k` the exchange and row ([`point`]), then
/// `fmi2DoStep(t_k, h_k, fmi2False)` on the controller then the plant; the last row at the
/// end of the last step, not stepped; `fmi2Terminate` on the controller then the plant;
/// `fmi2FreeInstance` of the plant then the controller. Every call must return `fmi2OK`.
pub(crate) fn run(
    plant_lib: &Library,
    controller_lib: &Library,
    resources: [&str; 2],
    mode: Mode,
    h: f64,
    stop: f64,
) -> Result<Vec<Row>, String> {
    let steps = whole_steps(h, stop)?;
    let mut slaves = Vec::with_capacity(2);
    for (lib, name, guid, resource) in [
        (plant_lib, "plant", plant::PLANT.guid, resources[0]),
        (
            controller_lib,
            "controller",
            controller::CONTROLLER.guid,
            resources[1],
        ),
    ] {
        let args = InstantiateArgs {
            name,
            guid,
            resource_location: Some(resource),
            visible: false,
            logging_on: true,
        };
        slaves.push(lib.instantiate(&args).map_err(|e| e.to_string())?);
    }
    on(&mut slaves, CONTROLLER, |s| {
        s.set_integer(&[controller::vr::MODE], &[mode as i32])
    })?;
    for i in ORDER {
        on(&mut slaves, i, |s| {
            s.setup_experiment(None, 0.0, Some(stop))
        })?;
        on(&mut slaves, i, |s| s.enter_initialization_mode())?;
        on(&mut slaves, i, |s| s.exit_initialization_mode())?;
    }
    let mut rows = Vec::with_capacity(steps.len() + 1);
    for &(t, hk) in &steps {
        rows.push(point(&mut slaves, t)?);
        for i in ORDER {
            on(&mut slaves, i, |s| s.do_step(t, hk, false))?;
        }
    }
    let end = steps.last().map_or(0.0, |&(t, hk)| t + hk);
    rows.push(point(&mut slaves, end)?);
    for i in ORDER {
        on(&mut slaves, i, |s| s.terminate())?;
    }
    // Dropped in order: the plant's fmi2FreeInstance, then the controller's.
    drop(slaves);
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop's links are the system's five connections, with its components at this
    /// master's slave indices: the angles into the controller, the torques and `tau_time`
    /// into the plant.
    #[test]
    fn links_are_the_system_s_loop() {
        let robot = &scara_system::ROBOT;
        assert_eq!(robot.component_index("plant"), Some(PLANT));
        assert_eq!(robot.component_index("controller"), Some(CONTROLLER));
        let links: Vec<(usize, u32, usize, u32)> = LINKS
            .iter()
            .map(|l| (l.from, l.from_vr, l.to, l.to_vr))
            .collect();
        assert_eq!(
            links,
            [
                (PLANT, plant::vr::THETA1, CONTROLLER, controller::vr::THETA1),
                (PLANT, plant::vr::THETA2, CONTROLLER, controller::vr::THETA2),
                (CONTROLLER, controller::vr::TAU1, PLANT, plant::vr::TAU1),
                (CONTROLLER, controller::vr::TAU2, PLANT, plant::vr::TAU2),
                (
                    CONTROLLER,
                    controller::vr::TAU_TIME,
                    PLANT,
                    plant::vr::TAU_TIME
                ),
            ]
        );
    }

    #[test]
    fn grid_and_csv() {
        let steps = whole_steps(1e-3, 1.0).unwrap();
        assert_eq!(steps.len(), 1000);
        assert_eq!(steps[999], (999.0 * 1e-3, 1e-3));
        assert!(whole_steps(0.3, 1.0).is_err());
        assert!(whole_steps(0.0, 1.0).is_err());
        assert!(whole_steps(f64::NAN, 1.0).is_err());
        let row = Row {
            time: 0.001,
            theta: [0.5, -0.0],
            tau: [1e-300, 2.0],
        };
        assert_eq!(row.csv_line(), "1e-3,5e-1,-0e0,1e-300,2e0");
        assert_eq!(
            csv(&[row]),
            format!("{CSV_HEADER}\n1e-3,5e-1,-0e0,1e-300,2e0\n")
        );
    }
}
