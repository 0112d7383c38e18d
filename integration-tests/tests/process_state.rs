//! An FMU state serialized by one process continues bit-identically in another
//! (docs/design/fmi2-export.md §9), with the Rust master.
//!
//! This test has its own `main` (`harness = false` in integration-tests/Cargo.toml): the child
//! process is this binary run again with `SCARA_STATE_DIR` set,
//! [`child_runs_to_half_time_and_saves_the_states`]: it runs plant and controller coupled from 0 to
//! 0.5 s (the experiment set up to 1 s), writes both FMUs' serialized states and its rows and
//! exits. The parent deserializes the states into fresh imports (other unzip directories, other
//! library copies), sets them with no setup or initialization, continues to 1 s, and compares every
//! row with an uninterrupted `run_coupled` bit for bit.

use std::{env, fs, path::Path, process::Command};

use scara_master::{
    CoupledRow, Fmu, Slave, ensure_fmus,
    master::{
        CONTROLLER, ControllerPorts, GAUSS_SEIDEL_ORDER, Link, PLANT, PlantPorts,
        communication_steps, exchange, scara_loop, split_coupled_params,
    },
    run_coupled,
};

const H: f64 = 1e-3;
const STOP: f64 = 1.0;
const HALF: usize = 500;
const PARAMS: &[(&str, f64)] = &[
    ("plant.m2", 0.07),
    ("plant.theta1_start", 0.1),
    ("controller.step_theta2", 0.2),
    ("controller.step_time", 0.05),
];
const STATE_DIR: &str = "SCARA_STATE_DIR";

/// The rows of communication points `ks` of the master's loop (`simulate_scenario`): at each
/// `t_k` of the master's grid, the exchange in Gauss-Seidel order, a row, the steps (none at
/// the stop time, whose row is at the last `t_k + h`).
fn coupled_rows(slaves: &mut [Slave], ks: std::ops::Range<usize>) -> Vec<CoupledRow> {
    let steps = communication_steps(0.0, H, STOP).unwrap();
    let links: Vec<Link> = scara_loop()
        .iter()
        .map(|c| Link::resolve(slaves, c).unwrap())
        .collect();
    let plant = PlantPorts::resolve(slaves[PLANT].fmu()).unwrap();
    let controller = ControllerPorts::resolve(slaves[CONTROLLER].fmu()).unwrap();
    ks.map(|k| {
        let time = match steps.get(k) {
            Some(&(t, _)) => t,
            None => steps[k - 1].0 + steps[k - 1].1,
        };
        exchange(slaves, &links, &GAUSS_SEIDEL_ORDER).unwrap();
        let mut theta = [0.0; 2];
        slaves[PLANT]
            .get_real(&plant.outputs[..2], &mut theta)
            .unwrap();
        let tau = controller.read_tau(&mut slaves[CONTROLLER]).unwrap();
        if k < steps.len() {
            for i in GAUSS_SEIDEL_ORDER {
                slaves[i].do_step(time, H).unwrap();
            }
        }
        CoupledRow { time, theta, tau }
    })
    .collect()
}

fn instances() -> Vec<Slave> {
    vec![
        Fmu::plant().unwrap().instantiate("plant").unwrap(),
        Fmu::controller()
            .unwrap()
            .instantiate("controller")
            .unwrap(),
    ]
}

fn state_file(dir: &Path, i: usize) -> std::path::PathBuf {
    dir.join(["plant.state", "controller.state"][i])
}

fn row_bytes(rows: &[CoupledRow]) -> Vec<u8> {
    rows.iter()
        .flat_map(CoupledRow::to_bits)
        .flat_map(u64::to_le_bytes)
        .collect()
}

/// The child's part, run when `SCARA_STATE_DIR` is set.
fn child_runs_to_half_time_and_saves_the_states(dir: &Path) {
    let mut slaves = instances();
    let (plant_params, controller_params) = split_coupled_params(PARAMS).unwrap();
    slaves[PLANT].set_all(&plant_params).unwrap();
    slaves[CONTROLLER].set_all(&controller_params).unwrap();
    for i in GAUSS_SEIDEL_ORDER {
        slaves[i].initialize(0.0, Some(STOP)).unwrap();
    }
    let rows = coupled_rows(&mut slaves, 0..HALF);
    for (i, slave) in slaves.iter_mut().enumerate() {
        let state = slave.get_state().unwrap();
        fs::write(state_file(dir, i), slave.serialize_state(&state).unwrap()).unwrap();
    }
    fs::write(dir.join("rows.bin"), row_bytes(&rows)).unwrap();
    fs::write(dir.join("pid"), std::process::id().to_string()).unwrap();
}

fn main() {
    match env::var_os(STATE_DIR) {
        Some(dir) => child_runs_to_half_time_and_saves_the_states(Path::new(&dir)),
        None => {
            state_serialized_by_another_process_continues_bit_identically();
            println!("process_state: 1 passed, 0 failed");
        }
    }
}

fn state_serialized_by_another_process_continues_bit_identically() {
    ensure_fmus().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env::current_exe().unwrap())
        .env(STATE_DIR, dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "child: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let pid: u32 = fs::read_to_string(dir.path().join("pid"))
        .unwrap_or_else(|e| panic!("the child wrote no pid ({e}): did it run?"))
        .parse()
        .unwrap();
    assert_ne!(pid, std::process::id());

    let mut slaves = instances();
    for (i, slave) in slaves.iter_mut().enumerate() {
        let state = slave
            .deserialize_state(&fs::read(state_file(dir.path(), i)).unwrap())
            .unwrap();
        slave.set_state(&state).unwrap();
        assert_eq!(slave.last_successful_time().unwrap(), HALF as f64 * H);
    }
    let n = communication_steps(0.0, H, STOP).unwrap().len();
    let tail = coupled_rows(&mut slaves, HALF..n + 1);

    let whole = run_coupled(
        &Fmu::plant().unwrap(),
        &Fmu::controller().unwrap(),
        H,
        STOP,
        PARAMS,
    )
    .unwrap();
    let mut resumed = fs::read(dir.path().join("rows.bin")).unwrap();
    resumed.extend(row_bytes(&tail));
    assert_eq!(resumed.len(), row_bytes(&whole).len());
    let rows = resumed.chunks(40).zip(whole.iter()).enumerate();
    for (k, (resumed, expected)) in rows {
        assert!(
            resumed == row_bytes(&[*expected]),
            "row {k} differs: expected {expected:?}"
        );
    }
    assert_ne!(whole[HALF], whole[n], "the second half moves");
}
