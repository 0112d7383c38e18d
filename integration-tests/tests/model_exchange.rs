//! The FMUs' Model Exchange interface (issue 28) through our own ME master
//! (`scara_master::model_exchange`, `scara-master closed-loop --interface me`) and through the
//! one importer's typed ME calls (`fmi2_loader::Instance`), on the packaged archives:
//!
//! - the ME closed loop is the sampled-data system of the Gauss-Seidel CS master at
//!   h = 1 ms: |Δθ1| ≤ 1e-8 rad over the paper's 1 s, for IMC (the default set of
//!   `ScaraRobot.ssp`) and PID (its `pid` set, from `scara_system`);
//! - against the independent references of `paper.rs` (never an earlier run): on parallel
//!   links the ME run is eq. (43) plus the first-order sampling error `p_h` of
//!   `scara_reference::imc_theory`, within the same remainder; IMC's error at 1 s is below
//!   1e-5 rad and PID's slow tail at least 100 times that;
//! - `fmi2GetDerivatives` of the plant is the right-hand side of eq. (16)
//!   (`scara_reference::reference::rhs`), and the ME calls' sequence through the loader;
//! - the command line: `--interface me` writes the CS run's CSV to 1e-8 rad, row by row, and
//!   a bad `--interface` value or a CS-only option with it is refused (exit 2, one clear line).

use std::f64::consts::FRAC_PI_6;
use std::process::{Command, Output};

use fmi2_loader::{InstantiateArgs, Library, raw::Call as Raw};
use integration_tests::scara_master_bin;
use scara_master::{
    CoupledRun, Fmu, Scenario,
    model_exchange::{self, MeStats, Tolerance},
    run_scenario,
};
use scara_reference::imc_theory::{ImcLoop, TABLE_2, linear_model};
use scara_reference::reference::{self, Params};

/// The communication step of the CS run and the controller's sample period (s).
const H: f64 = 1e-3;
/// The paper's window (s).
const STOP: f64 = 1.0;
/// The bound on |θ1(ME) − θ1(CS, Gauss-Seidel)| (rad).
const ME_VS_CS: f64 = 1e-8;
/// Table 3 and section 4.2 (as `paper.rs`): λ, n, the step at 0.1 s to 30°.
const LAMBDA: f64 = 0.01;
const N: usize = 3;
const TS: f64 = 0.1;
const R: f64 = FRAC_PI_6;
/// `paper.rs`'s bound on what the first-order theory leaves: `R_h ≤ REMAINDER · max |p_h|`.
const REMAINDER: f64 = 0.25;

fn fmus() -> (Fmu, Fmu) {
    let p = Fmu::plant().unwrap_or_else(|e| panic!("cannot load the packaged plant: {e}"));
    let c =
        Fmu::controller().unwrap_or_else(|e| panic!("cannot load the packaged controller: {e}"));
    assert!(
        p.has_model_exchange() && c.has_model_exchange(),
        "the packaged archives declare <ModelExchange>"
    );
    (p, c)
}

fn scenario(params: &[(String, f64)]) -> Scenario<'_> {
    Scenario {
        params: params.iter().map(|(n, v)| (n.as_str(), *v)).collect(),
        ..Scenario::default()
    }
}

fn cs(fmus: &(Fmu, Fmu), params: &[(String, f64)]) -> CoupledRun {
    run_scenario(&fmus.0, &fmus.1, &scenario(params), H, STOP)
        .unwrap_or_else(|e| panic!("CS {params:?}: {e}"))
}

fn me(fmus: &(Fmu, Fmu), params: &[(String, f64)]) -> (CoupledRun, MeStats) {
    model_exchange::run_me(
        &fmus.0,
        &fmus.1,
        None,
        &scenario(params),
        H,
        STOP,
        Tolerance::default(),
    )
    .unwrap_or_else(|e| panic!("ME {params:?}: {e}"))
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().map(f64::abs).fold(0.0, f64::max)
}

/// The parameter set `name` of `ScaraRobot.ssp` (`scara_system::ROBOT`), qualified names.
fn robot_set(name: &str) -> Vec<(String, f64)> {
    scara_system::ROBOT
        .parameter_set(name)
        .unwrap_or_else(|| panic!("ScaraRobot has no parameter set {name}"))
        .qualified_f64()
}

/// The ME closed loop against the Gauss-Seidel CS run, row by row on the same grid: the same
/// times, θ1 and θ2 to [`ME_VS_CS`]; every grid instant is one of the controller's samples
/// (an event), and the integrator took steps between them.
#[test]
fn me_closed_loop_equals_gauss_seidel_cs_for_imc_and_pid() {
    let fmus = fmus();
    for (name, params) in [("IMC", Vec::new()), ("PID", robot_set("pid"))] {
        let (cs, (me, stats)) = (cs(&fmus, &params), me(&fmus, &params));
        assert_eq!(me.rows.len(), cs.rows.len(), "{name}: rows");
        assert_eq!(cs.rows.len(), 1001, "{name}: 1 s at 1 ms and t = 0");
        let dt = max_abs(me.rows.iter().zip(&cs.rows).map(|(a, b)| a.time - b.time));
        let d = |j: usize| {
            max_abs(
                me.rows
                    .iter()
                    .zip(&cs.rows)
                    .map(|(a, b)| a.theta[j] - b.theta[j]),
            )
        };
        let dtau = max_abs(
            me.rows
                .iter()
                .zip(&cs.rows)
                .map(|(a, b)| a.tau[0] - b.tau[0]),
        );
        let swing = max_abs(cs.rows.iter().map(|r| r.theta[0]));
        println!(
            "{name}: max |Δθ1| = {:.3e} rad, |Δθ2| = {:.3e} rad, |Δτ1| = {dtau:.3e} N.m (of \
             max |θ1| {swing:.3}); {} events, {} steps, {} derivative calls",
            d(0),
            d(1),
            stats.events,
            stats.steps,
            stats.evaluations
        );
        assert!(dt <= 1e-15, "{name}: times differ by {dt:e} s");
        assert!(d(0) <= ME_VS_CS, "{name}: |Δθ1| {:e} rad", d(0));
        assert!(d(1) <= ME_VS_CS, "{name}: |Δθ2| {:e} rad", d(1));
        // The runs are not trivially equal: the loop moves (the step to 30°).
        assert!(swing > 0.5, "{name}: θ1 reaches only {swing}");
        assert!(
            stats.events >= cs.rows.len(),
            "{name}: {} events for {} samples",
            stats.events,
            cs.rows.len()
        );
        assert!(
            stats.steps >= cs.rows.len() - 1,
            "{name}: {} steps",
            stats.steps
        );
    }
}

/// Parallel links (as `paper.rs`): along θ1 = θ2 the plant is the linearised one, so the ME
/// run at h = 1 ms is eq. (43) plus the first-order sampling error `p_h` of the held torques,
/// within `paper.rs`'s remainder, on both joints; and the error itself is within
/// `(1 + REMAINDER) max |p_h|`.
#[test]
fn me_parallel_links_follow_eq_43_and_the_sampling_theory() {
    let fmus = fmus();
    let lp = ImcLoop {
        lambda: LAMBDA,
        n: N,
        tr: N as f64 * LAMBDA,
        t_step: TS,
        r: R,
    };
    let params = [("controller.step_theta2".to_owned(), R)];
    let (run, _) = me(&fmus, &params);
    let p = lp.predicted_error(H, run.rows.len());
    let pred = max_abs(p.iter().copied());
    for j in 0..2 {
        let err: Vec<f64> = run
            .rows
            .iter()
            .enumerate()
            .map(|(k, r)| r.theta[j] - lp.eq43(k as f64 * H)[0])
            .collect();
        let e = max_abs(err.iter().copied());
        let resid = max_abs(err.iter().zip(&p).map(|(e, p)| e - p));
        println!(
            "ME parallel links, joint {}: max |θ − eq. 43| {e:.4e} rad, predicted {pred:.4e}, \
             remainder {resid:.3e}",
            j + 1
        );
        assert!(
            resid <= REMAINDER * pred,
            "joint {}: remainder {resid:e} vs {pred:e}",
            j + 1
        );
        assert!(
            e <= (1.0 + REMAINDER) * pred,
            "joint {}: error {e:e} vs {pred:e}",
            j + 1
        );
    }
}

/// As `paper.rs` (`pid_keeps_a_slow_tail_that_imc_does_not`), through ME: IMC's error at 1 s
/// is below 1e-5 rad (its own modes, at −1/λ, are gone), PID's slow tail (−Kp/(2 Kd) =
/// −0.5 1/s) is at least 100 times that.
#[test]
fn me_pid_keeps_a_slow_tail_that_imc_does_not() {
    let fmus = fmus();
    let (imc, _) = me(&fmus, &[]);
    let (pid, _) = me(&fmus, &robot_set("pid"));
    let last = |run: &CoupledRun| (run.rows.last().unwrap().theta[0] - R).abs();
    let (ei, ep) = (last(&imc), last(&pid));
    println!("ME error at 1 s: IMC {ei:.3e} rad, PID {ep:.3e} rad");
    assert!(ei <= 1e-5, "IMC error at 1 s {ei:e} rad");
    assert!(ep >= 100.0 * ei, "PID {ep:e} vs IMC {ei:e}");
}

/// The plant's binary through the one importer's typed ME calls: instantiated with
/// `fmi2ModelExchange`, Event Mode after initialization (no next event: the plant has no
/// events), the start state, `fmi2GetDerivatives` equal to eq. (16) (`reference::rhs`, Table 2,
/// for set torques and an arbitrary state), no event indicators, a completed step that asks
/// for nothing, and the hostile calls of the raw hatch (NULL, a wrong count) refused with
/// `fmi2Error`.
#[test]
fn plant_me_calls_through_the_loader_give_eq_16() {
    let (plant, _) = fmus();
    let path = plant.shared_library().unwrap();
    let lib = Library::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        lib.has_model_exchange(),
        "{} has the ME functions",
        path.display()
    );
    let guid = plant.model_description().guid.clone();
    let uri = plant.resource_uri();
    let mut inst = lib
        .instantiate_me(&InstantiateArgs {
            name: "plant",
            guid: &guid,
            resource_location: Some(&uri),
            visible: false,
            logging_on: false,
        })
        .unwrap_or_else(|e| panic!("{e}"));
    inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let info = inst.new_discrete_states().unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !info.new_discrete_states_needed && !info.terminate_simulation,
        "{info:?}"
    );
    assert_eq!(info.next_event_time, None, "the plant has no time events");
    inst.enter_continuous_time_mode().unwrap();
    let start = [
        "theta1_start",
        "theta2_start",
        "omega1_start",
        "omega2_start",
    ]
    .map(|n| plant.variable(n).map(|v| v.value_reference));
    let mut x = [f64::NAN; 4];
    inst.get_continuous_states(&mut x).unwrap();
    if let [Ok(a), Ok(b), Ok(c), Ok(d)] = start {
        let mut s = [0.0; 4];
        inst.get_real(&[a, b, c, d], &mut s).unwrap();
        assert_eq!(x, s, "the states start at the start values");
    }
    let tau = [0.3, -0.05];
    let tau_vr = [
        plant.variable("tau1").unwrap().value_reference,
        plant.variable("tau2").unwrap().value_reference,
    ];
    inst.set_real(&tau_vr, &tau).unwrap();
    let x = [0.4, -1.1, 2.0, -3.0];
    inst.set_time(1e-3).unwrap();
    inst.set_continuous_states(&x).unwrap();
    let mut dx = [f64::NAN; 4];
    inst.get_derivatives(&mut dx).unwrap();
    let want = reference::rhs(&Params::default(), &x, tau);
    let scale = max_abs(want);
    let diff = max_abs(dx.iter().zip(&want).map(|(a, b)| a - b));
    println!("fmi2GetDerivatives {dx:?}, eq. (16) {want:?}");
    assert_eq!(&dx[..2], &x[2..], "der(theta) = omega, exactly");
    assert!(diff <= 1e-12 * scale, "|Δ| {diff:e} of {scale:e}");
    // The linearised model of the same table agrees at rest at θ2 = 0 (J θ̈ = τ): a second,
    // independent form of eq. (16).
    let (j, _) = {
        let (m, l, f, h) = TABLE_2;
        linear_model(m, l, f, h)
    };
    let rest = [0.0; 4];
    inst.set_continuous_states(&rest).unwrap();
    inst.get_derivatives(&mut dx).unwrap();
    let jt = [
        j[0][0] * dx[2] + j[0][1] * dx[3],
        j[1][0] * dx[2] + j[1][1] * dx[3],
    ];
    assert!(
        (jt[0] - tau[0]).abs() <= 1e-12 && (jt[1] - tau[1]).abs() <= 1e-12,
        "J θ̈ = {jt:?} vs τ = {tau:?}"
    );
    let mut nominal = [f64::NAN; 4];
    inst.get_nominals_of_continuous_states(&mut nominal)
        .unwrap();
    assert!(
        nominal.iter().all(|n| n.is_finite() && *n > 0.0),
        "{nominal:?}"
    );
    inst.get_event_indicators(&mut []).unwrap();
    assert_eq!(
        inst.completed_integrator_step(true).unwrap(),
        (false, false)
    );
    inst.terminate().unwrap();
    drop(inst);
    // Hostile ME calls as data, each on a fresh instance in the mode where the call is legal
    // (so that the argument, not the state, is what is refused): fmi2Error, never a crash.
    let fresh = |continuous: bool| {
        let mut i = lib
            .instantiate_me(&InstantiateArgs {
                name: "hostile",
                guid: &guid,
                resource_location: Some(&uri),
                visible: false,
                logging_on: false,
            })
            .unwrap_or_else(|e| panic!("{e}"));
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        if continuous {
            i.new_discrete_states().unwrap();
            i.enter_continuous_time_mode().unwrap();
        }
        i
    };
    use fmi2_loader::Status;
    let refused = |i: &fmi2_loader::Instance, call: Raw<'_>| {
        let f = call.function();
        assert_eq!(i.raw(call), Status::Error, "{f}");
        assert!(!i.log().records().is_empty(), "{f}: a message says why");
    };
    refused(&fresh(true), Raw::GetDerivatives { dx: None, nx: 4 });
    refused(
        &fresh(true),
        Raw::SetContinuousStates {
            x: Some(&[0.0; 3]),
            nx: 3,
        },
    );
    refused(&fresh(true), Raw::GetContinuousStates { x: None, nx: 4 });
    refused(&fresh(false), Raw::NewDiscreteStates { info: None });
}

fn master(args: &[&str]) -> Output {
    // Build the archives here first, so that the child does not race other tests' builds.
    scara_master::ensure_fmus().unwrap();
    Command::new(scara_master_bin())
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .unwrap()
}

fn csv_rows(out: &Output) -> Vec<Vec<f64>> {
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,theta1,theta2,tau1,tau2"), "{text}");
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// `closed-loop --interface me` prints the CS run's CSV (same header, same grid) with θ1, θ2
/// within 1e-8 rad, here over 0.3 s of PID, and with `--trajectory line` over 0.7 s;
/// `--interface cs` is the default (bit-identical output); a tighter `--rtol` is accepted;
/// `--metrics` names the interface and its tolerances in the scenario line.
#[test]
fn cli_interface_me_writes_the_cs_csv() {
    let base = ["closed-loop", "--stop", "0.3", "--mode", "pid"];
    let run = |extra: &[&str]| {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let out = master(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    let (cs, cs_named, me) = (
        run(&[]),
        run(&["--interface", "cs"]),
        run(&["--interface", "me"]),
    );
    assert_eq!(cs.stdout, cs_named.stdout, "--interface cs is the default");
    let (a, b) = (csv_rows(&cs), csv_rows(&me));
    assert_eq!(a.len(), 301);
    assert_eq!(a.len(), b.len());
    for (r, s) in a.iter().zip(&b) {
        assert_eq!(r[0], s[0], "the same grid");
        assert!(
            (r[1] - s[1]).abs() <= ME_VS_CS && (r[2] - s[2]).abs() <= ME_VS_CS,
            "{r:?} vs {s:?}"
        );
    }
    // The trajectory as the third FMU (its time events where the path starts and stops).
    let line = ["closed-loop", "--trajectory", "line", "--stop", "0.7"];
    let (cs_line, me_line) = (
        master(&line),
        master(&[&line[..], &["--interface", "me"]].concat()),
    );
    assert!(
        me_line.status.success(),
        "{}",
        String::from_utf8_lossy(&me_line.stderr)
    );
    let text = |o: &Output| String::from_utf8(o.stdout.clone()).unwrap();
    let (cs_text, me_text) = (text(&cs_line), text(&me_line));
    let (cs_lines, me_lines): (Vec<&str>, Vec<&str>) =
        (cs_text.lines().collect(), me_text.lines().collect());
    assert_eq!(cs_lines[0], me_lines[0], "the same columns");
    assert_eq!(cs_lines.len(), 702);
    assert_eq!(cs_lines.len(), me_lines.len());
    for (r, s) in cs_lines[1..].iter().zip(&me_lines[1..]) {
        let (r, s): (Vec<f64>, Vec<f64>) = (
            r.split(',').map(|v| v.parse().unwrap()).collect(),
            s.split(',').map(|v| v.parse().unwrap()).collect(),
        );
        assert_eq!(r[0], s[0], "the same grid");
        let d = max_abs(r[1..3].iter().zip(&s[1..3]).map(|(a, b)| a - b));
        assert!(d <= ME_VS_CS, "trajectory line: {r:?} vs {s:?}");
    }
    let tight = run(&["--interface", "me", "--rtol", "1e-12", "--atol", "1e-14"]);
    let c = csv_rows(&tight);
    let d = max_abs(c.iter().zip(&a).map(|(r, s)| r[1] - s[1]));
    assert!(d <= ME_VS_CS, "rtol 1e-12: |Δθ1| {d:e}");
    let metrics = run(&["--interface", "me", "--metrics"]);
    let line = String::from_utf8(metrics.stdout).unwrap();
    assert!(
        line.lines()
            .next()
            .unwrap()
            .ends_with(", interface me (DOP853, rtol 1e-10, atol 1e-12)"),
        "{line}"
    );
}

/// A bad `--interface` value, and the options of the other interface, are bad arguments:
/// exit code 2, nothing on stdout, one `error:` line saying what is wrong.
#[test]
fn cli_refuses_a_bad_interface_and_mixed_options() {
    let refused = |args: &[&str]| -> String {
        let out = master(args);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}");
        stderr
    };
    let e = refused(&["closed-loop", "--interface", "xx"]);
    assert!(
        e.starts_with("error: invalid value 'xx' for '--interface <cs|me>'"),
        "{e}"
    );
    assert!(e.contains("[possible values: cs, me]"), "{e}");
    let e = refused(&["closed-loop", "--interface", "me", "--algorithm", "jacobi"]);
    assert!(
        e.starts_with("error: --algorithm is for --interface cs"),
        "{e}"
    );
    let e = refused(&["closed-loop", "--interface", "me", "--summary"]);
    assert!(
        e.starts_with("error: --summary is for --interface cs"),
        "{e}"
    );
    let e = refused(&["closed-loop", "--rtol", "1e-8"]);
    assert!(
        e.starts_with("error: --rtol and --atol are the tolerances of --interface me"),
        "{e}"
    );
    let e = refused(&["closed-loop", "--interface", "me", "--atol", "0"]);
    assert!(
        e.starts_with("error: --atol 0: the tolerance must be finite and > 0"),
        "{e}"
    );
}

/// The paper report's Model Exchange cross-check (`cargo xtask paper` → `scara-master paper`
/// → `paper::me_cross_check`): one line per case of `ME_CROSS_CHECK_CASES`, in the words of
/// the issue, its number the largest |Δθ1| of the two runs as computed here.
#[test]
fn paper_report_gets_the_me_cross_check_lines() {
    use scara_master::paper::{self, ME_CROSS_CHECK_CASES, PAPER_CASES};
    let fmus = fmus();
    let runs: Vec<paper::CaseRun> = PAPER_CASES
        .iter()
        .filter(|c| ME_CROSS_CHECK_CASES.contains(&c.name))
        .map(|c| paper::run_case(&fmus.0, &fmus.1, c).unwrap())
        .collect();
    assert_eq!(runs.len(), 2);
    let section = paper::me_cross_check(&fmus.0, &fmus.1, &runs).unwrap();
    println!("{section}");
    assert!(section.starts_with("\n## Cross-check with the Model Exchange master\n"));
    for r in &runs {
        let (me, _) = me(&fmus, &r.case.parameters());
        let d = max_abs(
            me.rows
                .iter()
                .zip(&r.run.rows)
                .map(|(a, b)| a.theta[0] - b.theta[0]),
        );
        assert!(d <= ME_VS_CS, "{}: {d:e}", r.case.name);
        let line = format!(
            "- `{}`: Model Exchange (DOP853, rtol 1e-10, atol 1e-12) vs Gauss-Seidel CS h = 1 \
             ms: max |Δθ1| = {d:.1e} rad\n",
            r.case.name
        );
        assert!(section.contains(&line), "{line} not in {section}");
    }
}
