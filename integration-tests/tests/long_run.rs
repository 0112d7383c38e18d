//! One simulated hour at 1 ms, plant and controller coupled: 3.6 M communication steps with no
//! drift of the communication time and the same result in every process.
//!
//! Two `scara-master closed-loop --summary` processes run it side by side (the master's build
//! profile does not matter: the FMUs are the release libraries of the archives and the master
//! only computes `t_k = k h`; the debug master takes about 10 s, the release one 6 s, on the
//! reference machine). Their outputs (last row, row count, FNV-1a hash of every row's bits,
//! both FMUs' `fmi2LastSuccessfulTime`) must be byte-identical. The controller's reference steps
//! at `step_time = 3599.9 s` through a filter of time constant 0.05 s, so its filtered
//! reference at the end, `r1 (1 - exp(-(t_end - t_s)/T))`, shows the time the controller
//! holds after 3.6 M steps: it must be the master's `t_end` exactly (the FMU adopts every
//! `t_k`), not a sum of 3.6 M steps of 1 ms.

use std::process::{Command, Stdio};

use integration_tests::scara_master_bin;

const STOP: f64 = 3600.0;
const H: f64 = 1e-3;
const STEPS: u64 = 3_600_000;
const STEP_TIME: f64 = 3599.9;
const TR1: f64 = 0.05;

fn args() -> Vec<String> {
    [
        "closed-loop",
        "--stop",
        "3600",
        "--step",
        "0.001",
        "--summary",
        "--set",
        &format!("controller.step_time={STEP_TIME}"),
        "--set",
        &format!("controller.Tr1={TR1}"),
        "--record",
        "controller.theta1_ref_filtered",
        "--record",
        "controller.step_theta1",
    ]
    .map(str::to_owned)
    .to_vec()
}

/// `name: value` from the summary.
fn field<'a>(summary: &'a str, name: &str) -> &'a str {
    summary
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{name}: ")))
        .unwrap_or_else(|| panic!("no `{name}` in\n{summary}"))
}

fn relative_error(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn one_hour_at_one_ms_is_drift_free_and_identical_in_two_processes() {
    // Build the archives here, so that the two children do not race to build them.
    scara_master::ensure_fmus().unwrap();
    let children: Vec<_> = (0..2)
        .map(|_| {
            Command::new(scara_master_bin())
                .args(args())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let outputs: Vec<String> = children
        .into_iter()
        .map(|c| {
            let out = c.wait_with_output().unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            String::from_utf8(out.stdout).unwrap()
        })
        .collect();
    let summary = &outputs[0];
    assert_eq!(summary, &outputs[1], "the two processes differ");

    // Every step was accepted: one row per communication point, t = 0 and the stop included.
    assert_eq!(field(summary, "rows"), (STEPS + 1).to_string(), "{summary}");
    let last: Vec<f64> = summary
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let [t_end, .., r_f, r1] = last[..] else {
        panic!("{summary}")
    };
    // The master's end point: the last t_k plus h, as computed (not summed).
    let end = (STEPS - 1) as f64 * H + H;
    assert_eq!(t_end.to_bits(), end.to_bits(), "{summary}");
    assert!(relative_error(t_end, STOP) <= 1e-9, "{summary}");
    for slave in ["plant", "controller"] {
        let t: f64 = field(summary, &format!("{slave}.last_successful_time"))
            .parse()
            .unwrap();
        assert!(relative_error(t, STOP) <= 1e-9, "{slave}: {t}");
        assert_eq!(
            t.to_bits(),
            end.to_bits(),
            "{slave}: {t} is not the master's {end}"
        );
    }
    // The controller's reference at the end is the closed form at the master's t_end.
    let expected = r1 * -(-(t_end - STEP_TIME) / TR1).exp_m1();
    assert!(
        relative_error(r_f, expected) <= 1e-12,
        "theta1_ref_filtered = {r_f}, expected {expected} at t = {t_end}"
    );
    assert!(r_f > 0.5 * r1 && r_f < r1, "{r_f}: the step is under way");
    let hash = field(summary, "fnv1a64");
    assert_eq!(hash.len(), 16, "{summary}");
}
