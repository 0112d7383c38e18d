//! The three-FMU run of `scara-master closed-loop --trajectory line|circle` (ScaraTrajectory
//! driving the controller's external reference), run as a process on the packaged archives,
//! its CSV checked against truth from outside the master:
//!
//! - the `trajectory.*_ref` columns are, bit for bit, what the trajectory FMU outputs run
//!   alone with the same parameters (stepped here on the `Slave` API, no master);
//! - at t = 0 the plant's tip is the path's start point, by forward kinematics written out
//!   here (paper eqs 5-6 with Table 2's l1, l2), not by the plant's `x`, `y`;
//! - the IMC line run tracks within the bound the IMC theory gives (`1/(λ s + 1)^3` per
//!   joint: a lag of 3λ), and ends within 1 mm of the line's end point.

use std::{f64::consts::FRAC_PI_2, process::Command};

use integration_tests::scara_master_bin;
use scara_master::Fmu;

/// Table 2: joint-to-centre-of-gravity distances (m), half the link lengths.
const L1_HALF: f64 = 0.070;
const L2_HALF: f64 = 0.056;
/// The trajectory's default start pose (trajectory-fmu/README.md): θ = (0, π/2).
const START: [f64; 2] = [0.0, FRAC_PI_2];
/// The default line (trajectory-fmu/README.md): 5 cm in +x from the start point, over
/// 0.5 s from t = 0.1 s.
const LINE_DX: f64 = 0.05;
const LINE_T_START: f64 = 0.1;
const LINE_DURATION: f64 = 0.5;
/// The controller's IMC filter time constant λ1 = λ2 (controller-fmu/README.md, default).
const LAMBDA: f64 = 0.01;
const H: f64 = 1e-3;

/// Forward kinematics (paper eqs 5-6): absolute angles from the y axis.
fn tip(theta: [f64; 2]) -> [f64; 2] {
    let (l1, l2) = (2.0 * L1_HALF, 2.0 * L2_HALF);
    [
        l1 * theta[0].sin() + l2 * theta[1].sin(),
        l1 * theta[0].cos() + l2 * theta[1].cos(),
    ]
}

/// A CSV as its header and rows of numbers.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn parse(text: &str) -> Csv {
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        Csv { header, rows }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let k = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[k]).collect()
    }
}

/// `scara-master closed-loop args` (CSV on stdout), which must succeed.
fn closed_loop_csv(args: &[&str]) -> Csv {
    scara_master::ensure_fmus().unwrap();
    let out = Command::new(scara_master_bin())
        .arg("closed-loop")
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?}: {stderr}");
    Csv::parse(&String::from_utf8(out.stdout).unwrap())
}

/// The trajectory FMU alone: `params` set, initialized, outputs read at t = 0 and after each
/// step of `H` up to `stop` (the master's grid: `t_k = k H`).
fn trajectory_alone(params: &[(&str, f64)], stop: f64, names: &[&str]) -> Vec<Vec<f64>> {
    let fmu = Fmu::packaged("ScaraTrajectory").unwrap();
    let mut slave = fmu.instantiate("alone").unwrap();
    slave.set_all(params).unwrap();
    slave.initialize(0.0, Some(stop)).unwrap();
    let vrs = fmu.real_refs(names).unwrap();
    let n = (stop / H).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        if k > 0 {
            slave.do_step((k - 1) as f64 * H, H).unwrap();
        }
        let mut v = vec![0.0; names.len()];
        slave.get_real(&vrs, &mut v).unwrap();
        out.push(v);
    }
    slave.terminate().unwrap();
    out
}

const REF_COLUMNS: [&str; 4] = ["x_ref", "y_ref", "theta1_ref", "theta2_ref"];

/// The columns `--trajectory` adds, and the references equal to the trajectory FMU's alone
/// (line and circle, with a start angle and a line end given by `--set trajectory.…`).
#[test]
fn references_are_the_trajectory_fmus_bit_for_bit() {
    for (path, value, extra) in [
        ("line", 2.0, &["--set", "trajectory.y_end=0.15"][..]),
        ("circle", 3.0, &["--set", "trajectory.period=0.8"][..]),
    ] {
        let mut args = vec!["--trajectory", path, "--stop", "1.2"];
        args.extend(extra);
        let csv = closed_loop_csv(&args);
        assert_eq!(
            csv.header,
            [
                "time",
                "theta1",
                "theta2",
                "tau1",
                "tau2",
                "trajectory.x_ref",
                "trajectory.y_ref",
                "trajectory.theta1_ref",
                "trajectory.theta2_ref",
                "plant.x",
                "plant.y"
            ]
        );
        let set = match path {
            "line" => ("y_end", 0.15),
            _ => ("period", 0.8),
        };
        let alone = trajectory_alone(&[("path", value), set], 1.2, &REF_COLUMNS);
        assert_eq!(csv.rows.len(), alone.len(), "{path}");
        for (j, name) in REF_COLUMNS.iter().enumerate() {
            let coupled = csv.column(&format!("trajectory.{name}"));
            for (k, (c, a)) in coupled.iter().zip(&alone).enumerate() {
                assert_eq!(
                    c.to_bits(),
                    a[j].to_bits(),
                    "{path} {name} row {k}: {c} {}",
                    a[j]
                );
            }
        }
        // The path really moves (the comparison is not one of constants).
        let (x, y) = (
            csv.column("trajectory.x_ref"),
            csv.column("trajectory.y_ref"),
        );
        let far = (0..x.len())
            .map(|k| (x[k] - x[0]).hypot(y[k] - y[0]))
            .fold(0.0, f64::max);
        assert!(far > 0.01, "{path}: {far}");
    }
}

/// At t = 0 the plant is at the trajectory's start angles (the default, or as given with
/// `--set trajectory.theta1_start`), at rest, its tip on the path's start point.
#[test]
fn the_robot_starts_on_the_path() {
    for (args, start) in [
        (&["--trajectory", "line"][..], START),
        (
            &[
                "--trajectory",
                "line",
                "--set",
                "trajectory.theta1_start=-10deg",
            ][..],
            [-10f64.to_radians(), START[1]],
        ),
        (&["--trajectory", "circle"][..], START),
    ] {
        let mut a = args.to_vec();
        a.extend(["--stop", "0.05"]);
        let csv = closed_loop_csv(&a);
        let theta = [csv.column("theta1")[0], csv.column("theta2")[0]];
        assert_eq!(theta, start, "{args:?}");
        let p = tip(theta);
        let reference = [
            csv.column("trajectory.x_ref")[0],
            csv.column("trajectory.y_ref")[0],
        ];
        let plant = [csv.column("plant.x")[0], csv.column("plant.y")[0]];
        for (what, q) in [("reference", reference), ("plant", plant)] {
            let d = (q[0] - p[0]).hypot(q[1] - p[1]);
            assert!(d < 1e-12, "{args:?} {what}: {q:?} vs {p:?}");
        }
        // At rest until the motion starts at t_start = 0.1 s: no torque, angles unchanged.
        for k in 0..csv.rows.len() {
            assert_eq!(csv.column("theta1")[k], start[0], "{args:?} row {k}");
            assert_eq!(csv.column("tau1")[k], 0.0, "{args:?} row {k}");
        }
    }
}

/// The IMC line run tracks the path with the lag the IMC design gives, and ends on the end
/// point.
#[test]
fn the_imc_line_run_tracks() {
    let csv = closed_loop_csv(&["--trajectory", "line", "--stop", "1.5"]);
    let (x, y) = (csv.column("theta1"), csv.column("theta2"));
    let (x_ref, y_ref) = (
        csv.column("trajectory.x_ref"),
        csv.column("trajectory.y_ref"),
    );
    // The tip from the plant's angles, by our own forward kinematics.
    let tips: Vec<[f64; 2]> = x.iter().zip(&y).map(|(&a, &b)| tip([a, b])).collect();
    let errors: Vec<f64> = tips
        .iter()
        .zip(x_ref.iter().zip(&y_ref))
        .map(|(p, (xr, yr))| (p[0] - xr).hypot(p[1] - yr))
        .collect();
    // The bound. With a perfect model the IMC loop from reference to angle is
    // G(s) = 1/(λ s + 1)^3 per joint (controller-fmu/README.md, eq. 43, n = 3). Its impulse
    // response g is positive with unit area and mean delay ∫ τ g(τ) dτ = 3λ, so the error
    // e(t) = ∫ g(τ) (r(t) − r(t − τ)) dτ of a reference with |ṙ| ≤ v is at most 3λ v (the
    // steady lag of a ramp of rate v, reached only by a ramp). Mapped to the tip through
    // the Jacobian (which changes little over 3λ = 30 ms of the path), the tip lags by about
    // 3λ times the tip speed. The quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ has max ds/dτ = 30/16 =
    // 1.875 (at τ = 1/2), so the line's maximum tip speed is 1.875 · 5 cm / 0.5 s. The
    // plant is the nonlinear robot, the controller's model its linearisation (the coupling
    // and velocity terms it leaves out are of second order at these speeds): allow 10 %.
    let v_max = 1.875 * LINE_DX / LINE_DURATION;
    let lag_bound = 3.0 * LAMBDA * v_max;
    let max = errors.iter().copied().fold(0.0, f64::max);
    assert!(
        max < 1.1 * lag_bound,
        "max tip error {max} m, bound {lag_bound} m"
    );
    // And the lag is there: the loop follows the path through the IMC filter (the error of
    // a loop that ignored the external reference would be the whole 5 cm; one that tracked
    // without lag would stay near 0).
    assert!(
        max > 0.5 * lag_bound,
        "max tip error {max} m, bound {lag_bound} m"
    );
    // Before the motion and at the end, on the path's start and end points.
    let start = tip(START);
    let end = [start[0] + LINE_DX, start[1]];
    let time = csv.column("time");
    for (k, t) in time.iter().enumerate().filter(|(_, t)| **t < LINE_T_START) {
        let d = (tips[k][0] - start[0]).hypot(tips[k][1] - start[1]);
        assert!(d < 1e-12, "t = {t}: {d}");
    }
    let last = *tips.last().unwrap();
    assert_eq!(*time.last().unwrap(), 1.5);
    let d = (last[0] - end[0]).hypot(last[1] - end[1]);
    assert!(
        d < 1e-3,
        "tip at t = 1.5 s: {last:?}, end point {end:?}: {d} m"
    );
    // The plant's own tip outputs agree with our kinematics.
    let (px, py) = (csv.column("plant.x"), csv.column("plant.y"));
    for (k, p) in tips.iter().enumerate() {
        assert!(
            (px[k] - p[0]).abs() < 1e-12 && (py[k] - p[1]).abs() < 1e-12,
            "row {k}"
        );
    }
}

/// The start value of the trajectory's parameter `name` in the packaged archive.
fn trajectory_start(name: &str) -> f64 {
    let fmu = Fmu::packaged("ScaraTrajectory").unwrap();
    let vars = fmu.xml_variables().unwrap();
    let v = vars.iter().find(|v| v.name == name).unwrap();
    v.start().unwrap().parse().unwrap()
}

/// Without `--stop` a `--trajectory` run covers the whole motion and 0.3 s of settling
/// (never less than the plant's default 1 s): the circle's end is `t_start + period · turns`
/// (1.1 s by default), so it runs to 1.4 s; the line (ending at 0.6 s) to the default 1 s;
/// a slower line given by `--set` to its end plus 0.3 s. The last row is at that time and the
/// reference there is back at rest on the path's end point.
#[test]
fn without_stop_the_run_covers_the_motion() {
    let t_start = trajectory_start("t_start");
    let circle_end = t_start + trajectory_start("period") * trajectory_start("turns");
    let line_end = t_start + trajectory_start("duration");
    for (args, end) in [
        (&["--trajectory", "circle"][..], circle_end),
        (&["--trajectory", "line"][..], line_end),
        (
            &["--trajectory", "line", "--set", "trajectory.duration=1.2"][..],
            t_start + 1.2,
        ),
    ] {
        let csv = closed_loop_csv(args);
        let time = csv.column("time");
        let want = (end + 0.3).max(1.0);
        let last = *time.last().unwrap();
        assert!(
            (last - want).abs() < 1e-9,
            "{args:?}: stops at {last}, want {want}"
        );
        // The reference's rates are 0 once the motion is over: it has ended within the run.
        let x_ref = csv.column("trajectory.x_ref");
        let n = x_ref.len();
        assert_eq!(x_ref[n - 1], x_ref[n - 2], "{args:?}");
    }
}
