//! The packaged `ScaraPlant.fmu` alone, loaded through the `fmi` crate's importer
//! (one test file per FMU): lifecycle, accuracy against the independent reference solution,
//! reset, FMU state, several instances, start values, exported symbols, error paths and the
//! `scara-master` CLI.

use std::process::Command;

use fmi::fmi2::schema::ScalarVariableElement;
use integration_tests::scara_master_bin;
use scara_master::{
    Fmu, Row, Slave, Status,
    logging::take_messages,
    master::{
        Connection, Link, PLANT_OUTPUTS, PlantPorts, communication_steps, run_open_loop,
        simulate_open_loop,
    },
};
use scara_reference::reference::{self, MOTIONS, Params};

const H: f64 = 1e-3;
const STOP: f64 = 1.0;
const STEPS: usize = 1000;

fn plant() -> Fmu {
    Fmu::plant().unwrap_or_else(|e| panic!("cannot load the packaged plant: {e}"))
}

/// The FMU parameters that make the plant the reference's `p`.
fn plant_params(p: &Params) -> Vec<(&'static str, f64)> {
    vec![
        ("m1", p.m1),
        ("m2", p.m2),
        ("l1", p.l1),
        ("l2", p.l2),
        ("f1", p.f1),
        ("f2", p.f2),
        ("h1", p.h1),
        ("h2", p.h2),
    ]
}

/// Non-default parameters and start state, for runs that must not depend on the defaults.
fn other_params() -> Vec<(&'static str, f64)> {
    vec![
        ("m2", 0.1),
        ("f1", 0.003),
        ("theta1_start", 0.2),
        ("theta2_start", -0.4),
        ("omega1_start", 1.0),
        ("omega2_start", -0.5),
    ]
}

fn paper_torque(t: f64) -> [f64; 2] {
    reference::paper_motion_torque(&Params::default(), t)
}

fn assert_bit_identical(a: &[Row], b: &[Row], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "{what}: row {k}: {x:?} vs {y:?}");
    }
}

fn assert_finite(row: &Row) {
    assert!(
        row.time.is_finite() && row.outputs().iter().all(|v| v.is_finite()),
        "{row:?}"
    );
}

/// Steps an initialized slave from `t = k0 h` to `k1 h` under `tau`, recording each end point.
fn steps(slave: &mut Slave, k0: usize, k1: usize, tau: impl Fn(f64) -> [f64; 2]) -> Vec<Row> {
    let ports = PlantPorts::resolve(slave.fmu()).unwrap();
    (k0..k1)
        .map(|k| {
            let t = k as f64 * H;
            ports.set_tau(slave, tau(t)).unwrap();
            slave.do_step(t, H).unwrap();
            ports.read(slave, t + H).unwrap()
        })
        .collect()
}

/// The largest `|θ_fmu - θ_ref|` over both joints and all rows.
fn max_angle_error(rows: &[Row], reference: &[[f64; 4]]) -> f64 {
    assert_eq!(rows.len(), reference.len());
    rows.iter()
        .zip(reference)
        .map(|(r, x)| (r.theta1 - x[0]).abs().max((r.theta2 - x[1]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn full_lifecycle_through_the_archive() {
    let fmu = plant();
    let unzipped = fmu.unzipped_dir().to_path_buf();
    assert!(fmu.shared_library().unwrap().is_file());
    let mut s = fmu.instantiate("lifecycle").unwrap();
    assert_eq!(s.version(), "2.0");
    assert_eq!(s.types_platform(), "default");
    s.setup_experiment(None, 0.0, Some(STOP)).unwrap();
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode().unwrap();
    let rows = steps(&mut s, 0, STEPS, |_| [0.01, -0.005]);
    rows.iter().for_each(assert_finite);
    assert!(rows[STEPS - 1].theta1 > 0.1 && rows[STEPS - 1].theta2 < -0.1);
    s.terminate().unwrap();
    // Values stay readable once terminated.
    assert_eq!(
        s.get_real_by_name("theta1").unwrap().to_bits(),
        rows[STEPS - 1].theta1.to_bits()
    );
    drop(s);
    drop(fmu);
    assert!(!unzipped.exists(), "the import removes its unzip directory");
}

#[test]
fn open_loop_matches_the_reference_on_the_paper_motions() {
    let fmu = plant();
    let p = Params::default();
    for (name, motion) in MOTIONS {
        let rows =
            run_open_loop(&fmu, &plant_params(&p), |t| motion.torque(&p, t), H, STOP).unwrap();
        let want = reference::simulate_held(&p, &motion, [0.0; 4], H, STEPS);
        for (k, r) in rows.iter().enumerate() {
            assert!(
                (r.time - k as f64 * H).abs() < 1e-15,
                "{name}: row {k} at {}",
                r.time
            );
        }
        let err = max_angle_error(&rows, &want);
        assert!(err < 1e-9, "{name}: max joint-angle error {err:e} rad");
        // Not a vacuous comparison: the arm moved most of the way (open loop, with the
        // torques held, it drifts off the target slowly).
        let last = rows[STEPS];
        let scale = motion.target[0].abs().max(motion.target[1].abs());
        for (got, target) in [
            (last.theta1, motion.target[0]),
            (last.theta2, motion.target[1]),
        ] {
            assert!(
                (got - target).abs() <= 0.2 * scale,
                "{name}: ends at {last:?}"
            );
        }
        eprintln!("{name}: max joint-angle error {err:e} rad");
    }
}

#[test]
fn open_loop_matches_the_reference_with_constant_torque() {
    let fmu = plant();
    let p = Params {
        m2: 0.1,
        f1: 0.003,
        ..Params::default()
    };
    let x0 = [0.2, -0.4, 1.0, -0.5];
    let tau = [0.01, -0.005];
    let mut params = plant_params(&p);
    params.extend([
        ("theta1_start", x0[0]),
        ("theta2_start", x0[1]),
        ("omega1_start", x0[2]),
        ("omega2_start", x0[3]),
    ]);
    let rows = run_open_loop(&fmu, &params, |_| tau, H, STOP).unwrap();
    let mut want = vec![x0];
    for _ in 0..STEPS {
        let x = *want.last().unwrap();
        want.push(reference::solve_held(&p, x, tau, H));
    }
    let err = max_angle_error(&rows, &want);
    assert!(err < 1e-9, "max joint-angle error {err:e} rad");
    // The arm tip follows eqs (5), (6) of the computed angles.
    for r in &rows {
        let [x, y] = reference::tip_position(&p, [r.theta1, r.theta2]);
        assert!((r.x - x).abs() < 1e-15 && (r.y - y).abs() < 1e-15, "{r:?}");
    }
}

#[test]
fn reset_and_rerun_is_bit_identical() {
    let fmu = plant();
    let mut s = fmu.instantiate("reset").unwrap();
    let first = simulate_open_loop(&mut s, &other_params(), paper_torque, H, STOP).unwrap();
    s.terminate().unwrap();
    s.reset().unwrap();
    let again = simulate_open_loop(&mut s, &other_params(), paper_torque, H, STOP).unwrap();
    assert_bit_identical(&first, &again, "rerun after reset");

    // Reset also restores the parameters set before: a run without any equals a fresh one.
    s.terminate().unwrap();
    s.reset().unwrap();
    let defaults = simulate_open_loop(&mut s, &[], paper_torque, H, 0.1).unwrap();
    let fresh = run_open_loop(&fmu, &[], paper_torque, H, 0.1).unwrap();
    assert_bit_identical(&defaults, &fresh, "defaults after reset");
    // Reset from mid-run (state StepComplete) too.
    s.reset().unwrap();
    let mid = simulate_open_loop(&mut s, &other_params(), paper_torque, H, STOP).unwrap();
    assert_bit_identical(&first, &mid, "rerun after a reset from StepComplete");
}

#[test]
fn fmu_state_restore_and_serialization_continue_bit_identically() {
    let motion = reference::AGGRESSIVE_MOTION;
    let p = Params::default();
    let tau = |t: f64| motion.torque(&p, t);
    let half = STEPS / 2;

    let fmu = plant();
    let mut a = fmu.instantiate("state-a").unwrap();
    a.set_all(&other_params()).unwrap();
    a.initialize(0.0, Some(STOP)).unwrap();
    steps(&mut a, 0, half, tau);
    let at_half = a.get_state().unwrap();
    let first = steps(&mut a, half, STEPS, tau);
    let at_end = a.get_state().unwrap();
    a.set_state(&at_half).unwrap();
    let restored = steps(&mut a, half, STEPS, tau);
    assert_bit_identical(&first, &restored, "after fmi2SetFMUstate");

    // fmi2GetFMUstate into an existing state overwrites it: `at_end` now holds t = 0.5.
    a.set_state(&at_half).unwrap();
    a.update_state(&at_end).unwrap();
    steps(&mut a, half, STEPS, tau);
    a.terminate().unwrap();
    a.set_state(&at_end).unwrap();
    assert_bit_identical(&first, &steps(&mut a, half, STEPS, tau), "updated state");

    // The bytes of the state continue in an instance of another name and another import (its
    // own unzip directory and library), with no initialization.
    let bytes = a.serialize_state(&at_half).unwrap();
    let other_import = plant();
    assert_ne!(other_import.unzipped_dir(), fmu.unzipped_dir());
    let mut b = other_import.instantiate("state-b").unwrap();
    let b_state = b.deserialize_state(&bytes).unwrap();
    b.set_state(&b_state).unwrap();
    assert_bit_identical(&first, &steps(&mut b, half, STEPS, tau), "deserialized");
    // A state only works with the instance holding it (checked by the master).
    assert!(b.set_state(&at_half).is_err());
    // And in a third instance of the same import, after that one ran to the end itself.
    let mut c = fmu.instantiate("state-c").unwrap();
    c.initialize(0.0, Some(STOP)).unwrap();
    steps(&mut c, 0, STEPS, |_| [0.0; 2]);
    let c_state = c.deserialize_state(&bytes).unwrap();
    c.set_state(&c_state).unwrap();
    assert_bit_identical(&first, &steps(&mut c, half, STEPS, tau), "third instance");

    // Bytes that are not a state of this FMU are rejected with Error.
    let mut d = fmu.instantiate("state-d").unwrap();
    for bad in [&bytes[..bytes.len() - 1], &[0u8; 16][..], &[][..]] {
        let e = d.deserialize_state(bad).unwrap_err();
        assert_eq!(e.status(), Some(Status::Error), "{e}");
        d.reset().unwrap();
    }
}

#[test]
fn interleaved_instances_match_separate_runs() {
    let fmu = plant();
    let params_b: Vec<(&str, f64)> = vec![("m1", 0.1), ("theta1_start", 0.3), ("l2", 0.06)];
    let tau_b = |_: f64| [0.02, 0.01];
    let alone_a = run_open_loop(&fmu, &[], paper_torque, H, STOP).unwrap();
    let alone_b = run_open_loop(&fmu, &params_b, tau_b, H, STOP).unwrap();

    let mut a = fmu.instantiate("inter-a").unwrap();
    let mut b = fmu.instantiate("inter-b").unwrap();
    b.set_all(&params_b).unwrap();
    a.initialize(0.0, Some(STOP)).unwrap();
    b.initialize(0.0, Some(STOP)).unwrap();
    let ports = PlantPorts::resolve(&fmu).unwrap();
    let mut rows_a = vec![ports.read(&mut a, 0.0).unwrap()];
    let mut rows_b = vec![ports.read(&mut b, 0.0).unwrap()];
    for k in 0..STEPS {
        let t = k as f64 * H;
        ports.set_tau(&mut a, paper_torque(t)).unwrap();
        ports.set_tau(&mut b, tau_b(t)).unwrap();
        b.do_step(t, H).unwrap();
        a.do_step(t, H).unwrap();
        rows_a.push(ports.read(&mut a, t + H).unwrap());
        rows_b.push(ports.read(&mut b, t + H).unwrap());
    }
    assert_bit_identical(&alone_a, &rows_a, "instance a");
    assert_bit_identical(&alone_b, &rows_b, "instance b");
    assert_ne!(rows_a[STEPS].theta1, rows_b[STEPS].theta1);
}

#[test]
fn connections_move_values_between_instances() {
    let fmu = plant();
    let mut slaves = vec![
        fmu.instantiate("link-0").unwrap(),
        fmu.instantiate("link-1").unwrap(),
    ];
    slaves[0].set_real_by_name("theta1_start", 0.25).unwrap();
    for s in &mut slaves {
        s.initialize(0.0, None).unwrap();
    }
    let link = Link::resolve(&slaves, &Connection::new((0, "theta1"), (1, "tau1"))).unwrap();
    link.transfer(&mut slaves).unwrap();
    assert_eq!(slaves[1].get_real_by_name("tau1").unwrap(), 0.25);
    assert!(Link::resolve(&slaves, &Connection::new((0, "theta1"), (2, "tau1"))).is_err());
    assert!(Link::resolve(&slaves, &Connection::new((0, "nope"), (1, "tau1"))).is_err());
}

#[test]
fn start_values_of_the_xml_are_the_binary_defaults() {
    let fmu = plant();
    let md = fmu.model_description();
    let mut s = fmu.instantiate("starts").unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    let mut checked = 0;
    for v in md.get_model_variables() {
        let vr = [v.value_reference];
        match &v.elem {
            ScalarVariableElement::Real(r) => {
                if let Some(start) = r.start {
                    let mut got = [f64::NAN];
                    s.get_real(&vr, &mut got).unwrap();
                    assert_eq!(got[0].to_bits(), start.to_bits(), "{}: {got:?}", v.name);
                    checked += 1;
                }
            }
            ScalarVariableElement::Integer(i) => {
                if let Some(start) = i.start {
                    let mut got = [0];
                    s.get_integer(&vr, &mut got).unwrap();
                    assert_eq!(got[0], start, "{}", v.name);
                    checked += 1;
                }
            }
            ScalarVariableElement::Boolean(b) => {
                if let Some(start) = b.start {
                    let got = s.get_by_name(&v.name).unwrap();
                    assert_eq!(got, f64::from(u8::from(start)), "{}", v.name);
                    checked += 1;
                }
            }
            // fmi-schema 0.8 keeps no attributes of <Enumeration> or <String>.
            ScalarVariableElement::Enumeration | ScalarVariableElement::String => {}
        }
    }
    // 13 parameters and 3 inputs (the torques and their time stamp).
    assert_eq!(checked, 16);

    // The calculated outputs follow the start parameters of the XML.
    let start = |name: &str| match &md.model_variable_by_name(name).unwrap().elem {
        ScalarVariableElement::Real(r) => r.start.unwrap(),
        other => panic!("{name}: {other:?}"),
    };
    assert_outputs_follow_starts(&mut s, start("l1"), start("l2"), start);

    // Start parameters set while Instantiated show in the outputs in Initialization Mode.
    let set = [
        ("theta1_start", 0.4),
        ("theta2_start", -1.1),
        ("omega1_start", 2.0),
        ("omega2_start", -3.0),
        ("l1", 0.08),
    ];
    let mut s = fmu.instantiate("starts-set").unwrap();
    s.set_all(&set).unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    let value = |name: &str| set.iter().find(|(n, _)| *n == name).unwrap().1;
    assert_outputs_follow_starts(&mut s, 0.08, start("l2"), value);
    // And they are the state initialization starts from.
    s.exit_initialization_mode().unwrap();
    assert_eq!(s.get_real_by_name("omega2").unwrap(), -3.0);
}

/// In Initialization Mode: `theta*`, `omega*` equal their `*_start` parameters, `x`, `y` are
/// eqs (5), (6) of them.
fn assert_outputs_follow_starts(s: &mut Slave, l1: f64, l2: f64, start: impl Fn(&str) -> f64) {
    let names = ["theta1", "theta2", "omega1", "omega2"];
    for n in names {
        let got = s.get_real_by_name(n).unwrap();
        assert_eq!(got.to_bits(), start(&format!("{n}_start")).to_bits(), "{n}");
    }
    let (t1, t2) = (start("theta1_start"), start("theta2_start"));
    let x = 2.0 * l1 * t1.sin() + 2.0 * l2 * t2.sin();
    let y = 2.0 * l1 * t1.cos() + 2.0 * l2 * t2.cos();
    let (gx, gy) = (
        s.get_real_by_name("x").unwrap(),
        s.get_real_by_name("y").unwrap(),
    );
    assert!(
        (gx - x).abs() < 1e-15 && (gy - y).abs() < 1e-15,
        "x, y = {gx}, {gy}"
    );
}

fn logged(instance: &str) -> String {
    take_messages(instance)
        .iter()
        .map(|m| format!("[{}] {}\n", m.level, m.text))
        .collect()
}

#[test]
fn error_paths_report_the_status_and_recover() {
    let fmu = plant();
    let mut s = fmu.instantiate("errors").unwrap();
    // GetReal is illegal while Instantiated: Error, and the instance is in the Error state.
    let e = s.get_real_by_name("theta1").unwrap_err();
    assert_eq!(e.status(), Some(Status::Error), "{e}");
    s.reset().unwrap();

    // A wrong communication point: Error, logged with the function and both times.
    s.initialize(0.0, Some(STOP)).unwrap();
    steps(&mut s, 0, 10, |_| [0.01, 0.0]);
    let before = s.get_real_by_name("theta1").unwrap();
    take_messages("errors");
    let e = s.do_step(0.5, H).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error), "{e}");
    let log = logged("errors");
    assert!(
        log.contains("fmi2DoStep") && log.contains("currentCommunicationPoint = 0.5"),
        "{log}"
    );
    // Get is still legal in the Error state and shows the last good values ...
    assert_eq!(s.get_real_by_name("theta1").unwrap(), before);
    // ... but stepping is not, even from the right point.
    assert_eq!(
        s.do_step(10.0 * H, H).unwrap_err().status(),
        Some(Status::Error)
    );
    // Reset recovers: a new run equals a fresh instance's.
    s.reset().unwrap();
    let rerun = simulate_open_loop(&mut s, &[], |_| [0.01, 0.0], H, 0.05).unwrap();
    let fresh = run_open_loop(&fmu, &[], |_| [0.01, 0.0], H, 0.05).unwrap();
    assert_bit_identical(&rerun, &fresh, "after reset from Error");

    // Past the stop time: Error.
    s.reset().unwrap();
    s.initialize(0.0, Some(1.5 * H)).unwrap();
    s.do_step(0.0, H).unwrap();
    assert_eq!(s.do_step(H, H).unwrap_err().status(), Some(Status::Error));
}

#[test]
fn set_permissions_follow_the_variable_table() {
    let fmu = plant();
    let mut s = fmu.instantiate("permissions").unwrap();
    // Outputs are never settable.
    let e = s.set_real_by_name("theta1", 0.1).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error), "{e}");
    s.reset().unwrap();
    // Parameters and inputs are, before initialization; parameters out of range are not.
    s.set_real_by_name("m1", 0.1).unwrap();
    s.set_real_by_name("tau1", 0.1).unwrap();
    assert_eq!(
        s.set_real_by_name("max_step", 0.0).unwrap_err().status(),
        Some(Status::Error)
    );
    s.reset().unwrap();
    s.initialize(0.0, None).unwrap();
    // After initialization only the inputs (the parameters are fixed).
    s.set_real_by_name("tau2", -0.1).unwrap();
    assert_eq!(s.get_real_by_name("tau2").unwrap(), -0.1);
    let e = s.set_real_by_name("l1", 0.1).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error), "{e}");
    // Unknown names and wrong types are caught by the master.
    assert!(s.set_by_name("nope", 1.0).unwrap_err().status().is_none());
}

#[test]
fn a_diverging_step_is_discarded_and_keeps_the_last_good_values() {
    let fmu = plant();
    let ports = PlantPorts::resolve(&fmu).unwrap();
    let mut s = fmu.instantiate("discard").unwrap();
    s.initialize(0.0, Some(STOP)).unwrap();
    let good = steps(&mut s, 0, 100, paper_torque);
    let t = 100.0 * H;
    assert!(!s.terminated().unwrap());
    take_messages("discard");

    ports.set_tau(&mut s, [1e300, -1e300]).unwrap();
    let e = s.do_step(t, H).unwrap_err();
    assert_eq!(e.status(), Some(Status::Discard), "{e}");
    assert!(s.terminated().unwrap());
    assert_eq!(s.last_successful_time().unwrap().to_bits(), t.to_bits());
    let after = ports.read(&mut s, t).unwrap();
    assert_finite(&after);
    assert_eq!(after.outputs(), good[good.len() - 1].outputs());
    let log = logged("discard");
    assert!(log.contains("fmi2DoStep"), "{log}");

    // StepFailed: Terminate is legal, values stay readable, Reset starts over.
    s.terminate().unwrap();
    assert_eq!(ports.read(&mut s, t).unwrap().outputs(), after.outputs());
    s.reset().unwrap();
    let rerun = simulate_open_loop(&mut s, &[], paper_torque, H, 0.1).unwrap();
    assert_bit_identical(&rerun[1..], &good, "after reset from StepFailed");
}

#[test]
fn communication_grid_is_computed_not_summed() {
    let grid = communication_steps(0.0, 1e-3, 1.0).unwrap();
    assert_eq!(grid.len(), 1000);
    for (k, &(t, h)) in grid.iter().enumerate() {
        assert_eq!(t.to_bits(), (k as f64 * 1e-3).to_bits());
        assert_eq!(h, 1e-3);
    }
    let partial = communication_steps(0.0, 1e-3, 0.0105).unwrap();
    assert_eq!(partial.len(), 11);
    let (t, h) = partial[10];
    assert!(
        (t - 0.01).abs() < 1e-15 && (h - 5e-4).abs() < 1e-15,
        "{t} {h}"
    );
    assert!(communication_steps(0.0, 0.0, 1.0).is_err());
    assert!(communication_steps(1.0, 1e-3, 1.0).is_err());

    // Communication points summed by the master (`t += h`, as older masters do) drift from
    // `k h` by round-off, within the FMU's tolerance.
    let fmu = plant();
    let mut s = fmu.instantiate("summed-time").unwrap();
    s.initialize(0.0, Some(1.0)).unwrap();
    let mut t = 0.0;
    for _ in 0..1000 {
        s.do_step(t, 1e-3).unwrap();
        t += 1e-3;
    }
    assert_ne!(t, 1.0);
    assert!((s.last_successful_time().unwrap() - 1.0).abs() < 1e-12);

    // The plant honours a shortened last step and a non-multiple step size.
    let rows = run_open_loop(&plant(), &[], |_| [0.01, 0.0], 3e-3, 0.0105).unwrap();
    assert_eq!(rows.len(), 5);
    assert!((rows[4].time - 0.0105).abs() < 1e-15);
}

#[test]
fn cli_prints_the_open_loop_run() {
    let fmu = plant();
    let params = [("m1", 0.09), ("theta2_start", 0.1)];
    let want = run_open_loop(&fmu, &params, |_| [0.01, -0.005], H, STOP).unwrap();
    let out = Command::new(scara_master_bin())
        .args([
            "open-loop",
            "--tau1",
            "0.01",
            "--tau2",
            "-0.005",
            "--step",
            "0.001",
        ])
        .args([
            "--stop",
            "1.0",
            "--set",
            "m1=0.09",
            "--set",
            "theta2_start=0.1",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let mut lines = stdout.lines();
    assert_eq!(lines.next(), Some("time,theta1,theta2,omega1,omega2,x,y"));
    assert_eq!(
        Row::CSV_HEADER.split(',').skip(1).collect::<Vec<_>>(),
        PLANT_OUTPUTS
    );
    let rows: Vec<Row> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 7, "{l}");
            Row::from_outputs(v[0], [v[1], v[2], v[3], v[4], v[5], v[6]])
        })
        .collect();
    assert_bit_identical(&want, &rows, "CLI output");

    // Bad arguments: exit code 2 and a message, nothing on stdout.
    let out = Command::new(scara_master_bin())
        .args(["open-loop", "--tau1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    // A variable the FMU rejects: failure, the reason on stderr.
    let out = Command::new(scara_master_bin())
        .args(["open-loop", "--stop", "0.01", "--set", "m1=-1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("fmi2SetReal"));
}
