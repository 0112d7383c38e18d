//! The FMI 3.0 archives (`target/fmu/fmi3/<id>.fmu`, issue 29) through our Rust master on the
//! `fmi` crate's FMI 3.0 importer (`scara_master::Fmu` imports either version; the coupling
//! code is the one of FMI 2.0), against the FMI 2.0 archives of the same FMUs run by the same
//! master: the closed loops are equal **bit for bit**, every row (time, angles, torques) and
//! every recorded sample, as `f64` bit patterns:
//!
//! - every case of the paper report (`paper::PAPER_CASES`: IMC with and without the reference
//!   filter, PID, the literal structure, model mismatch, the disturbances, Jacobi with
//!   `master_delay = 0` and with `master_delay = 1`), recorded variables included;
//! - PID under Jacobi with `master_delay = 1`, the staggered master in both orders;
//! - every case of the tracking study (ScaraTrajectory's line and circle under IMC and PID,
//!   three FMUs), and the line under Jacobi;
//! - the Model Exchange master (`--interface me`: `fmi3InstantiateModelExchange`,
//!   `fmi3UpdateDiscreteStates`, DOP853 on `fmi3GetContinuousStateDerivatives`), IMC, PID and
//!   the trajectory;
//! - a run that diverges: the same rows up to the same failing `fmi3DoStep` (Discard), whose
//!   message the master's logger keeps under the instance's name;
//! - the command line: `scara-master closed-loop --fmi-version 3` prints what `--fmi-version 2`
//!   prints (the `--metrics` scenario line ends with `, FMI 3.0`) and refuses an archive of
//!   the other version.
//!
//! Beyond equality (which two wrong runs could share), each comparison checks that the runs are
//! what they claim: the FMI 3.0 instances answer `fmi3GetVersion` with `3.0` and come from
//! `binaries/<the fmi crate's platform folder>/`, the rows cover the grid, and the IMC step
//! reaches its 30° target.

use std::f64::consts::FRAC_PI_6;
use std::process::{Command, Output};

use integration_tests::scara_master_bin;
use scara_master::{
    CoupledRun, FmiVersion, Fmu, MasterError, Scenario,
    master::{
        self, Algorithm, CONTROLLER, PLANT, TRAJECTORY, run_scenario_with_trajectory,
        simulate_scenario_keeping_rows,
    },
    model_exchange::{self, Tolerance},
    paper::{PAPER_CASES, PAPER_STEP, run_case},
    run_scenario,
    tracking::{TrackingCase, run_tracking_case},
};

const H: f64 = 1e-3;

/// The packaged plant, controller and trajectory of `version` (built if missing or stale).
fn fmus(version: FmiVersion) -> [Fmu; 3] {
    let ids = [
        fmu_registry::plant::PLANT.model_identifier,
        fmu_registry::controller::CONTROLLER.model_identifier,
        fmu_registry::trajectory::TRAJECTORY.model_identifier,
    ];
    ids.map(|id| {
        let fmu = Fmu::packaged_version(id, version)
            .unwrap_or_else(|e| panic!("cannot load the packaged {id} ({version}): {e}"));
        assert_eq!(fmu.fmi_version(), version, "{}", fmu.path().display());
        fmu
    })
}

fn both() -> ([Fmu; 3], [Fmu; 3]) {
    (fmus(FmiVersion::V2), fmus(FmiVersion::V3))
}

/// `a` and `b` are the same run, bit for bit: every row and every recorded sample; and a run
/// of `points` rows.
fn assert_same_bits(what: &str, a: &CoupledRun, b: &CoupledRun, points: usize) {
    assert_eq!(a.rows.len(), points, "{what}: FMI 2.0 rows");
    assert_eq!(b.rows.len(), points, "{what}: FMI 3.0 rows");
    for (k, (x, y)) in a.rows.iter().zip(&b.rows).enumerate() {
        assert_eq!(
            x.to_bits(),
            y.to_bits(),
            "{what}, row {k}: FMI 2.0 {x:?}, FMI 3.0 {y:?}"
        );
    }
    assert_eq!(a.recorded.len(), b.recorded.len(), "{what}: recorded rows");
    for (k, (x, y)) in a.recorded.iter().zip(&b.recorded).enumerate() {
        let bits = |r: &[f64]| r.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "{what}, recorded row {k}: {x:?} vs {y:?}");
    }
}

/// The rows of a run from 0 to `stop` on the grid `h`: one per point, both ends included.
fn points(h: f64, stop: f64) -> usize {
    (stop / h).round() as usize + 1
}

/// The FMI 3.0 archives are FMI 3.0 archives of the same models: `fmiVersion="3.0"`, the FMI
/// 2.0 GUID as `instantiationToken`, the binary in the platform folder the `fmi` crate picks
/// for this host (`x86_64-linux` here, `aarch64-linux` on an arm64 Linux: the master has no
/// platform of its own), and an instance answers `fmi3GetVersion` with `3.0`.
#[test]
fn the_fmi3_archives_are_imported_as_fmi3() {
    let (v2, v3) = both();
    let folder = fmi::fmi3::platform_folder(std::env::consts::OS, std::env::consts::ARCH)
        .expect("a platform FMI 3.0 names");
    assert_eq!(
        fmi::fmi3::platform_folder("linux", "aarch64").unwrap(),
        "aarch64-linux"
    );
    assert_eq!(
        fmi::fmi3::platform_folder("linux", "x86_64").unwrap(),
        "x86_64-linux"
    );
    for (a, b) in v2.iter().zip(&v3) {
        let id = a.model_identifier();
        assert_eq!(b.model_identifier(), id);
        assert!(
            b.path().ends_with(format!("fmi3/{id}.fmu")),
            "{:?}",
            b.path()
        );
        let md = b.model_description3().expect("an FMI 3.0 description");
        assert_eq!(md.fmi_version, "3.0", "{id}");
        assert_eq!(md.instantiation_token, a.model_description().guid, "{id}");
        assert!(b.model_description3().is_some() && a.model_description3().is_none());
        let lib = b.shared_library().unwrap();
        let want = std::path::Path::new("binaries")
            .join(folder)
            .join(format!("{id}{}", std::env::consts::DLL_SUFFIX));
        assert!(lib.ends_with(&want), "{id}: {}", lib.display());
        assert!(lib.is_file(), "{}", lib.display());
        assert_eq!(b.has_model_exchange(), a.has_model_exchange(), "{id}");
        // The variables the master couples, with the FMI 2.0 value references.
        for name in ["theta1", "theta2", "tau1", "tau2", "x", "y", "theta1_ref"] {
            if let Ok(v) = a.variable(name) {
                assert_eq!(b.variable(name).unwrap(), v, "{id}.{name}");
            }
        }
        let mut s = b.instantiate("probe").unwrap();
        assert_eq!(s.fmi_version(), FmiVersion::V3);
        assert_eq!(s.version(), "3.0");
        assert_eq!(a.instantiate("probe").unwrap().version(), "2.0");
        // The fmi crate 0.8's FMI 3.0 importer has no FMU-state calls: said, not faked.
        assert!(
            matches!(s.get_state(), Err(MasterError::Unsupported { .. })),
            "{id}"
        );
    }
}

/// Every paper case (IMC, PID, the literal structure, mismatch, disturbances, Jacobi with
/// `master_delay` 0 and 1), each row and each recorded variable, bit for bit.
#[test]
fn every_paper_case_is_the_same_bit_for_bit() {
    let (v2, v3) = both();
    let algorithms: Vec<Algorithm> = PAPER_CASES.iter().map(|c| c.algorithm).collect();
    assert!(
        algorithms.contains(&Algorithm::GaussSeidel) && algorithms.contains(&Algorithm::Jacobi)
    );
    for case in PAPER_CASES {
        let a = run_case(&v2[0], &v2[1], case).unwrap_or_else(|e| panic!("{}: {e}", case.name));
        let b = run_case(&v3[0], &v3[1], case).unwrap_or_else(|e| panic!("{}: {e}", case.name));
        assert!(!a.run.recorded.is_empty(), "{}: records", case.name);
        assert_same_bits(case.name, &a.run, &b.run, points(PAPER_STEP, case.stop));
        // The step metrics read the controller's start values from each archive's XML.
        assert_eq!(a.steps, b.steps, "{}", case.name);
    }
    // Not two empty or idle runs: the paper's IMC reaches its 30° step.
    let imc = PAPER_CASES
        .iter()
        .find(|c| c.name == "imc_tr_auto")
        .unwrap();
    let run = run_case(&v3[0], &v3[1], imc).unwrap().run;
    let theta1 = run.rows.last().unwrap().theta[0];
    assert!((theta1 - FRAC_PI_6).abs() < 1e-4, "θ1(end) = {theta1}");
}

/// The algorithms and parameters beyond the paper's cases: PID under Jacobi with
/// `master_delay = 1` (the docs' setting for Jacobi), Gauss-Seidel PID with recorded
/// controller variables, and the staggered master in both orders.
#[test]
fn jacobi_pid_and_staggered_are_the_same_bit_for_bit() {
    let (v2, v3) = both();
    let cases: [(&str, Scenario<'_>); 4] = [
        (
            "PID, Jacobi, master_delay = 1",
            Scenario {
                params: vec![("controller.mode", 2.0), ("controller.master_delay", 1.0)],
                algorithm: Algorithm::Jacobi,
                record: vec![(CONTROLLER, "tau_time"), (PLANT, "omega1")],
                ..Scenario::default()
            },
        ),
        (
            "PID, Gauss-Seidel, a disturbance",
            Scenario {
                params: vec![("controller.mode", 2.0)],
                torque_offset: [0.01, -0.005],
                record: vec![(PLANT, "x"), (PLANT, "y"), (PLANT, "omega2")],
                ..Scenario::default()
            },
        ),
        (
            "staggered, controller first",
            Scenario {
                algorithm: Algorithm::Staggered,
                order: Some(vec![CONTROLLER, PLANT]),
                ..Scenario::default()
            },
        ),
        (
            "staggered, plant first",
            Scenario {
                algorithm: Algorithm::Staggered,
                order: Some(vec![PLANT, CONTROLLER]),
                ..Scenario::default()
            },
        ),
    ];
    let stop = 0.6;
    for (what, scenario) in &cases {
        let a = run_scenario(&v2[0], &v2[1], scenario, H, stop).unwrap();
        let b = run_scenario(&v3[0], &v3[1], scenario, H, stop).unwrap();
        assert_same_bits(what, &a, &b, points(H, stop));
    }
}

/// ScaraTrajectory driving the controller (three FMUs): every case of the tracking study
/// (line and circle, IMC with and without the reference filter, PID) and the line under
/// Jacobi.
#[test]
fn the_trajectory_loops_are_the_same_bit_for_bit() {
    let (v2, v3) = both();
    let cases = TrackingCase::all();
    assert!(cases.len() >= 4, "{}", cases.len());
    for case in &cases {
        let name = case.file_name();
        let a = run_tracking_case(&v2[0], &v2[1], &v2[2], case).unwrap();
        let b = run_tracking_case(&v3[0], &v3[1], &v3[2], case).unwrap();
        let n = a.run.rows.len();
        assert!(n > 100, "{name}: {n} rows");
        assert_same_bits(&name, &a.run, &b.run, n);
        assert_eq!(a.metrics, b.metrics, "{name}");
    }
    let line = cases.iter().find(|c| c.path.name == "line").unwrap();
    let owned = line.params();
    let scenario = Scenario {
        params: owned.iter().map(|(n, v)| (n.as_str(), *v)).collect(),
        algorithm: Algorithm::Jacobi,
        record: vec![(TRAJECTORY, "x_ref"), (TRAJECTORY, "theta1_ref")],
        ..Scenario::default()
    };
    let stop = 0.8;
    let run = |f: &[Fmu; 3]| run_scenario_with_trajectory(&f[0], &f[1], &f[2], &scenario, H, stop);
    let (a, b) = (run(&v2).unwrap(), run(&v3).unwrap());
    assert_same_bits("line, Jacobi", &a, &b, points(H, stop));
    // The reference moved: the trajectory really fed the controller.
    let x_ref = a.series(0);
    assert!(
        (x_ref[x_ref.len() - 1] - x_ref[0]).abs() > 0.04,
        "{x_ref:?}"
    );
}

/// The Model Exchange master through both versions' ME interfaces: IMC, PID, and the
/// trajectory, bit for bit (the same DOP853 steps on the same derivatives and events).
#[test]
fn the_model_exchange_loops_are_the_same_bit_for_bit() {
    let (v2, v3) = both();
    for f in [&v2[0], &v2[1], &v3[0], &v3[1]] {
        assert!(f.has_model_exchange(), "{}", f.path().display());
    }
    let pid = [("controller.mode", 2.0)];
    let stop = 0.4;
    for (what, params) in [("IMC", &[][..]), ("PID", &pid[..])] {
        let scenario = Scenario {
            params: params.to_vec(),
            record: vec![(PLANT, "omega1")],
            ..Scenario::default()
        };
        let run = |f: &[Fmu; 3]| {
            model_exchange::run_me(&f[0], &f[1], None, &scenario, H, stop, Tolerance::default())
        };
        let ((a, sa), (b, sb)) = (run(&v2).unwrap(), run(&v3).unwrap());
        assert_same_bits(&format!("ME, {what}"), &a, &b, points(H, stop));
        assert_eq!(sa, sb, "ME, {what}: the same integrator steps and events");
    }
    if v2[2].has_model_exchange() && v3[2].has_model_exchange() {
        let line = TrackingCase::all()
            .into_iter()
            .find(|c| c.path.name == "line")
            .unwrap();
        let owned = line.params();
        let scenario = Scenario {
            params: owned.iter().map(|(n, v)| (n.as_str(), *v)).collect(),
            ..Scenario::default()
        };
        let run = |f: &[Fmu; 3]| {
            let tol = Tolerance::default();
            model_exchange::run_me(&f[0], &f[1], Some(&f[2]), &scenario, H, 0.7, tol)
        };
        let ((a, _), (b, _)) = (run(&v2).unwrap(), run(&v3).unwrap());
        assert_same_bits("ME, line", &a, &b, points(H, 0.7));
    }
}

/// A closed loop that diverges (h = 50 ms): the same rows up to the same failing step, whose
/// status is Discard in both versions (`fmi2DoStep`, `fmi3DoStep`); the FMI 3.0 plant's message
/// is kept under its instance name although the importer's FMI 3.0 logger passes none.
#[test]
fn a_diverging_loop_fails_at_the_same_step() {
    let (v2, v3) = both();
    let h = 0.05;
    let mut outcome = Vec::new();
    for (f, name) in [(&v2, "plant"), (&v3, "plant3")] {
        let mut slaves = vec![
            f[0].instantiate(name).unwrap(),
            f[1].instantiate("controller").unwrap(),
        ];
        let (run, failure) =
            simulate_scenario_keeping_rows(&mut slaves, &Scenario::default(), h, 1.0).unwrap();
        let failure = failure.expect("the loop diverges at h = 50 ms");
        assert!(failure.diverged(), "{}", failure.error);
        outcome.push((run, failure));
    }
    let (a, b) = (&outcome[0], &outcome[1]);
    assert_eq!(a.1.time.to_bits(), b.1.time.to_bits());
    assert_same_bits("diverging", &a.0, &b.0, a.0.rows.len());
    let call = |e: &MasterError| match e {
        MasterError::Call { call, .. } => *call,
        other => panic!("{other}"),
    };
    assert_eq!(
        (call(&a.1.error), call(&b.1.error)),
        ("fmi2DoStep", "fmi3DoStep")
    );
    let messages = scara_master::logging::take_messages("plant3");
    let discard = messages
        .iter()
        .find(|m| m.text.contains("fmi3DoStep") && m.text.contains("non-finite"))
        .unwrap_or_else(|| panic!("no fmi3DoStep message of plant3: {messages:?}"));
    assert_eq!(discard.level, log::Level::Trace, "Discard: {discard:?}");
}

fn master(args: &[&str]) -> Output {
    Command::new(scara_master_bin())
        .args(args)
        .output()
        .expect("scara-master runs")
}

fn stdout_of(args: &[&str]) -> String {
    let out = master(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `scara-master closed-loop --fmi-version 3` prints what the default (FMI 2.0) prints, for
/// the CSV, `--summary`, `--trajectory` and `--interface me`; `--metrics` says `FMI 3.0`.
#[test]
fn the_command_line_runs_fmi3_the_same() {
    both();
    let runs: [&[&str]; 5] = [
        &["--stop", "0.3", "--mode", "pid", "--record", "plant.x"],
        &[
            "--summary",
            "--algorithm",
            "jacobi",
            "--set",
            "controller.master_delay=1",
        ],
        &["--stop", "0.4", "--trajectory", "circle"],
        &["--stop", "0.2", "--interface", "me"],
        &["--stop", "0.3", "--metrics"],
    ];
    for args in runs {
        let mut v2 = vec!["closed-loop"];
        v2.extend(args);
        let mut v3 = v2.clone();
        v3.extend(["--fmi-version", "3"]);
        let (a, b) = (stdout_of(&v2), stdout_of(&v3));
        assert!(a.lines().count() > 3, "{args:?}: {a}");
        if args.contains(&"--metrics") {
            let (first_a, rest_a) = a.split_once('\n').unwrap();
            let (first_b, rest_b) = b.split_once('\n').unwrap();
            assert_eq!(format!("{first_a}, FMI 3.0"), first_b);
            assert_eq!(rest_a, rest_b);
        } else {
            assert_eq!(a, b, "{args:?}");
        }
    }
}

/// An archive given by path must be of the version asked for: the other one is refused before
/// the run, naming both versions.
#[test]
fn the_command_line_refuses_an_archive_of_the_other_version() {
    let (v2, v3) = both();
    let (plant2, controller3) = (
        v2[0].path().to_str().unwrap(),
        v3[1].path().to_str().unwrap(),
    );
    for (args, says) in [
        (
            vec!["--fmi-version", "3", "--plant-fmu", plant2],
            "is an FMI 2.0 archive, not FMI 3.0 (--fmi-version 3)",
        ),
        (
            vec!["--controller-fmu", controller3],
            "is an FMI 3.0 archive, not FMI 2.0 (--fmi-version 2)",
        ),
    ] {
        let mut all = vec!["closed-loop", "--stop", "0.01"];
        all.extend(args);
        let out = master(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{all:?}: {stderr}");
        assert!(stderr.contains(says), "{all:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
    let out = master(&["closed-loop", "--fmi-version", "4"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected 2 or 3"));
}

/// The coupled master's connections are the same for both versions: they are resolved by
/// name in each archive's XML, to the same value references.
#[test]
fn the_loop_resolves_to_the_same_value_references() {
    let (v2, v3) = both();
    for f in [&v2, &v3] {
        assert_eq!(
            master::PlantPorts::resolve(&f[0]).unwrap(),
            master::PlantPorts::resolve(&v2[0]).unwrap()
        );
        assert_eq!(
            master::ControllerPorts::resolve(&f[1]).unwrap(),
            master::ControllerPorts::resolve(&v2[1]).unwrap()
        );
    }
}
