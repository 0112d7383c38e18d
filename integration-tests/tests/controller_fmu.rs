//! The packaged `ScaraController.fmu` through the `fmi` crate's importer (one test file per
//! FMU): lifecycle, XML start values against the binary, exported symbols, direct
//! feedthrough, the reference and its filter, reset, FMU state, parameter checks, step sizes,
//! and the closed loop with `ScaraPlant.fmu` in the same process (also through the
//! `scara-master closed-loop` CLI).
//!
//! The expected values are derived here from the paper's formulas (Table 2, eqs 34-43), not
//! taken from an earlier run.

use std::process::Command;

use integration_tests::scara_master_bin;
use scara_master::{
    CoupledRow, Fmu, Slave, Status, VarKind,
    logging::take_messages,
    master::{ControllerPorts, run_coupled},
    xml::XmlVariable,
};

const H: f64 = 1e-3;
const STOP: f64 = 1.0;
const DEG: f64 = std::f64::consts::PI / 180.0;

/// Table 2 of the paper: the controller's nominal model defaults.
const M1: f64 = 0.080;
const M2: f64 = 0.064;
const L1: f64 = 0.070;
const L2: f64 = 0.056;
const H1: f64 = 0.0025;
const H2: f64 = 0.0025;

/// The inertia matrix `J` of eq. (28) from Table 2: `[[J11, J12], [J12, J22]]`.
fn inertia() -> [[f64; 2]; 2] {
    let j11 = (M1 + 4.0 * M2) * L1 * L1 + 4.0 / 3.0 * M1 * L1 * L1 + H1;
    let j12 = 2.0 * M2 * L1 * L2;
    let j22 = M2 * L2 * L2 + 4.0 / 3.0 * M2 * L2 * L2 + H2;
    [[j11, j12], [j12, j22]]
}

fn controller() -> Fmu {
    Fmu::controller().unwrap_or_else(|e| panic!("cannot load the packaged controller: {e}"))
}

fn plant() -> Fmu {
    Fmu::plant().unwrap_or_else(|e| panic!("cannot load the packaged plant: {e}"))
}

/// A new instance with `params` set while Instantiated, initialized at t = 0.
fn started(fmu: &Fmu, name: &str, params: &[(&str, f64)]) -> Slave {
    let mut s = fmu.instantiate(name).unwrap();
    s.set_all(params).unwrap();
    s.initialize(0.0, Some(STOP)).unwrap();
    s
}

/// The variables recorded by [`drive`]: the outputs and the locals.
const RECORDED: [&str; 6] = [
    "tau1",
    "tau2",
    "theta1_ref_filtered",
    "theta2_ref_filtered",
    "model_theta1",
    "model_theta2",
];

/// Measured angles that vary every step (rad).
fn measured(t: f64) -> [f64; 2] {
    [0.3 * (7.0 * t).sin() + 0.1 * t, 0.2 - 0.2 * (5.0 * t).cos()]
}

/// External references that vary every step (rad).
fn external(t: f64) -> [f64; 2] {
    [0.5 * t, -0.25 * t * t]
}

/// Steps an initialized controller from `t = k0 h` to `k1 h`: at each `t_k` sets the
/// measured angles and the external references, records [`RECORDED`] (the feedthrough at
/// `t_k`), then steps.
fn drive(s: &mut Slave, k0: usize, k1: usize) -> Vec<[f64; 6]> {
    let ports = ControllerPorts::resolve(s.fmu()).unwrap();
    let vrs = s.fmu().real_refs(&RECORDED).unwrap();
    (k0..k1)
        .map(|k| {
            let t = k as f64 * H;
            ports.set_theta(s, measured(t)).unwrap();
            ports.set_theta_ref(s, external(t)).unwrap();
            let mut v = [0.0; 6];
            s.get_real(&vrs, &mut v).unwrap();
            s.do_step(t, H).unwrap();
            v
        })
        .collect()
}

fn assert_bit_identical(a: &[[f64; 6]], b: &[[f64; 6]], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(
            x.map(f64::to_bits),
            y.map(f64::to_bits),
            "{what}: row {k}: {x:?} vs {y:?}"
        );
    }
}

fn assert_rows_bit_identical(a: &[CoupledRow], b: &[CoupledRow], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "{what}: row {k}: {x:?} vs {y:?}");
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

fn logged(instance: &str) -> String {
    take_messages(instance)
        .iter()
        .map(|m| format!("[{}] {}\n", m.level, m.text))
        .collect()
}

#[test]
fn full_lifecycle_through_the_archive() {
    let fmu = controller();
    assert_eq!(fmu.model_identifier(), "ScaraController");
    let unzipped = fmu.unzipped_dir().to_path_buf();
    let mut s = fmu.instantiate("lifecycle").unwrap();
    assert_eq!(s.version(), "2.0");
    assert_eq!(s.types_platform(), "default");
    s.setup_experiment(None, 0.0, Some(STOP)).unwrap();
    s.enter_initialization_mode().unwrap();
    s.exit_initialization_mode().unwrap();
    let rows = drive(&mut s, 0, 1000);
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
    // The internal step acts from 0.1 s: torques change from then on.
    assert!(rows[150][0] != rows[50][0]);
    s.terminate().unwrap();
    // Values stay readable once terminated.
    assert!(s.get_real_by_name("tau1").unwrap().is_finite());
    assert_eq!(s.get_by_name("mode").unwrap(), 1.0);
    drop(s);
    drop(fmu);
    assert!(!unzipped.exists(), "the import removes its unzip directory");
}

/// In Initialization Mode of a fresh instance: every start value of the archive's XML reads
/// back bit for bit (Real) or exactly (Integer, Enumeration through `fmi2GetInteger`).
/// Returns how many were checked.
fn assert_starts_match_xml(s: &mut Slave, vars: &[XmlVariable]) -> usize {
    let mut checked = 0;
    for v in vars {
        let Some(start) = v.start() else { continue };
        let vr = [v.value_reference];
        match v.kind {
            VarKind::Real => {
                let want: f64 = start.parse().unwrap();
                let mut got = [f64::NAN];
                s.get_real(&vr, &mut got).unwrap();
                assert_eq!(got[0].to_bits(), want.to_bits(), "{}: {}", v.name, got[0]);
            }
            VarKind::Integer | VarKind::Enumeration => {
                let want: i32 = start.parse().unwrap();
                let mut got = [i32::MIN];
                s.get_integer(&vr, &mut got).unwrap();
                assert_eq!(got[0], want, "{}", v.name);
            }
            VarKind::Boolean | VarKind::String => panic!("{}: unexpected type", v.name),
        }
        checked += 1;
    }
    checked
}

#[test]
fn start_values_of_the_xml_are_the_binary_defaults() {
    let fmu = controller();
    let vars = fmu.xml_variables().unwrap();
    assert_eq!(vars.len(), 43);
    let mut s = fmu.instantiate("starts").unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    // 4 inputs and 30 parameters (`sample_period` the Model Exchange one), of them 7
    // Integers (the switches mode, structure, reference, master_delay, master_algorithm and
    // the orders n1, n2) and no Enumeration (several co-simulation engines ignore FMI 2.0
    // enumerations).
    assert_eq!(assert_starts_match_xml(&mut s, vars), 34);
    let count = |k: VarKind| {
        vars.iter()
            .filter(|v| v.kind == k && v.start().is_some())
            .count()
    };
    assert_eq!(
        (count(VarKind::Enumeration), count(VarKind::Integer)),
        (0, 7)
    );
    // Exactly the calculated variables have no start.
    let no_start: Vec<&str> = vars
        .iter()
        .filter(|v| v.start().is_none())
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(
        no_start,
        [
            "tau1",
            "tau2",
            "tau_time",
            "theta1_ref_filtered",
            "theta2_ref_filtered",
            "model_theta1",
            "model_theta2",
            "Tr1_effective",
            "Tr2_effective"
        ]
    );
    for v in vars.iter().filter(|v| v.start().is_none()) {
        assert_eq!(v.attribute("initial"), Some("calculated"), "{}", v.name);
    }

    // The calculated parameters follow the XML's starts: Tr_i = n_i λ_i (Tr_i < 0 = automatic).
    let start = |name: &str| -> f64 {
        let v = vars.iter().find(|v| v.name == name).unwrap();
        v.start().unwrap().parse().unwrap()
    };
    assert!(start("Tr1") < 0.0 && start("Tr2") < 0.0);
    for i in ["1", "2"] {
        let want = start(&format!("n{i}")) * start(&format!("lambda{i}"));
        let got = s.get_real_by_name(&format!("Tr{i}_effective")).unwrap();
        assert_eq!(got, want, "Tr{i}_effective");
    }
    assert_eq!(s.get_real_by_name("Tr1_effective").unwrap(), 3.0 * 0.01);
    // The initial unknowns at t = 0 with zero inputs (the step comes at 0.1 s): all zero.
    for n in RECORDED {
        assert_eq!(s.get_real_by_name(n).unwrap(), 0.0, "{n}");
    }

    // Tr_effective follows user-set λ, n and Tr, in Initialization Mode and after it.
    type Case<'a> = (&'a [(&'a str, f64)], [f64; 2]);
    let cases: [Case; 4] = [
        (&[("lambda1", 0.02), ("n1", 5.0)], [5.0 * 0.02, 0.03]),
        (&[("n2", 4.0), ("lambda2", 0.015)], [0.03, 4.0 * 0.015]),
        (
            &[("lambda1", 0.02), ("Tr1", 0.05), ("Tr2", -0.5)],
            [0.05, 0.03],
        ),
        (&[("Tr1", 0.0), ("n2", 6.0), ("Tr2", 0.0)], [0.0, 0.0]),
    ];
    for (params, want) in cases {
        let mut s = fmu.instantiate("tr-effective").unwrap();
        s.set_all(params).unwrap();
        s.setup_experiment(None, 0.0, None).unwrap();
        s.enter_initialization_mode().unwrap();
        let got = |s: &mut Slave| {
            [
                s.get_real_by_name("Tr1_effective").unwrap(),
                s.get_real_by_name("Tr2_effective").unwrap(),
            ]
        };
        assert_eq!(got(&mut s), want, "{params:?} in Initialization Mode");
        s.exit_initialization_mode().unwrap();
        drive(&mut s, 0, 10);
        assert_eq!(got(&mut s), want, "{params:?} after initialization");
    }
}

/// The feedthrough `∂τ/∂x` at the current point for the two Real inputs `names`, by
/// differences: row `i` is `tau_i`, column `j` the input `names[j]`, each
/// `(τ(x_j + δ) − τ(x_j)) / δ` with the other input held, after checking that the change is
/// linear (`2δ` gives twice the change). Restores the inputs; no doStep.
fn feedthrough(s: &mut Slave, ports: &ControllerPorts, names: [&str; 2]) -> [[f64; 2]; 2] {
    let vrs = s.fmu().real_refs(&names).unwrap();
    let mut base = [0.0; 2];
    s.get_real(&vrs, &mut base).unwrap();
    let mut tau_at = |j: usize, d: f64| {
        let mut x = base;
        x[j] += d;
        s.set_real(&vrs, &x).unwrap();
        ports.read_tau(s).unwrap()
    };
    let columns: [[f64; 2]; 2] = std::array::from_fn(|j| {
        let (t0, t1, t2) = (tau_at(j, 0.0), tau_at(j, 0.01), tau_at(j, 0.02));
        std::array::from_fn(|i| {
            let (d1, d2) = (t1[i] - t0[i], t2[i] - t0[i]);
            assert!(
                (d2 - 2.0 * d1).abs() <= 1e-12 * d2.abs().max(1e-12),
                "tau{} not linear in {}: {d1:e}, {d2:e}",
                i + 1,
                names[j]
            );
            d1 / 0.01
        })
    });
    s.set_real(&vrs, &base).unwrap();
    std::array::from_fn(|i| [columns[0][i], columns[1][i]])
}

/// Each entry of `got` within `rel` of `want` (relative to the largest entry of `want`).
fn assert_matrix_close(got: [[f64; 2]; 2], want: [[f64; 2]; 2], rel: f64, what: &str) {
    let scale = want.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let ok = got
        .iter()
        .flatten()
        .zip(want.iter().flatten())
        .all(|(g, w)| (g - w).abs() <= rel * scale.max(1e-300));
    assert!(ok, "{what}: {got:?} vs {want:?}");
}

/// `k · M`, entry by entry, with a gain per column.
fn scale_columns(m: [[f64; 2]; 2], k: [f64; 2]) -> [[f64; 2]; 2] {
    m.map(|row| [row[0] * k[0], row[1] * k[1]])
}

#[test]
fn direct_feedthrough_without_do_step() {
    let fmu = controller();
    let ports = ControllerPorts::resolve(&fmu).unwrap();
    let j = inertia();
    let measured = ["theta1", "theta2"];
    let refs = ["theta1_ref", "theta2_ref"];

    // Default IMC, classical, n = 3, λ = 0.01, internal step (0 before 0.1 s). At t = 0 with
    // zero inputs the torque is zero; setting theta1 changes it at once, with no doStep.
    let mut s = started(&fmu, "feedthrough", &[]);
    assert_eq!(ports.read_tau(&mut s).unwrap(), [0.0, 0.0]);
    ports.set_theta(&mut s, [0.01, 0.0]).unwrap();
    let tau = ports.read_tau(&mut s).unwrap();
    assert!(tau[0] != 0.0 && tau[1] != 0.0, "{tau:?}");
    ports.set_theta(&mut s, [0.0, 0.0]).unwrap();
    // c_i(s) = (3λs + 1)/(λ² (λs + 3)) → 3/λ² as s → ∞, so C(s) = (J + F0/s) diag(c_i) has
    // D = J diag(3/λ²) on e = r − y: ∂τ/∂θ = −J 3/λ².
    let g = 3.0 / (0.01 * 0.01);
    let minus_j = scale_columns(j, [-g, -g]);
    assert_matrix_close(feedthrough(&mut s, &ports, measured), minus_j, 1e-12, "IMC");
    // The same gain later on, from a non-zero controller state.
    drive(&mut s, 0, 150);
    assert_matrix_close(
        feedthrough(&mut s, &ports, measured),
        minus_j,
        1e-9,
        "t = 0.15",
    );
    // The external reference inputs are ignored with reference = internal step.
    assert_eq!(feedthrough(&mut s, &ports, refs), [[0.0; 2]; 2]);

    // Other λ: column j scales with 1/λ_j². For n > 3, c_i = (n λ s + 1)/(λ² g(λ s)) with
    // deg g = n − 2 ≥ 2 is strictly proper: no feedthrough.
    let (l1, l2) = (0.02, 0.005);
    let mut s = started(
        &fmu,
        "feedthrough-lambda",
        &[("lambda1", l1), ("lambda2", l2)],
    );
    let want = scale_columns(j, [-3.0 / (l1 * l1), -3.0 / (l2 * l2)]);
    assert_matrix_close(feedthrough(&mut s, &ports, measured), want, 1e-12, "λ");
    let mut s = started(&fmu, "feedthrough-n", &[("n1", 4.0), ("n2", 6.0)]);
    let got = feedthrough(&mut s, &ports, measured);
    assert!(
        got.iter().flatten().all(|v| v.abs() < 1e-9),
        "n > 3: {got:?}"
    );

    // The literal structure: τ = Q v, v = r − y + ŷ, Q = (J s² + F0 s) f → J 3/λ² too.
    let mut s = started(&fmu, "feedthrough-literal", &[("structure", 2.0)]);
    assert_matrix_close(
        feedthrough(&mut s, &ports, measured),
        minus_j,
        1e-9,
        "literal",
    );

    // PID: τ_i = (Kp_i + Kd_i N) e_i + ..., decoupled: diag(−(Kp + Kd N)).
    let mut s = started(&fmu, "feedthrough-pid", &[("mode", 2.0)]);
    let pid = [[-(0.5 + 0.5 * 100.0), 0.0], [0.0, -(1.0 + 1.0 * 100.0)]];
    assert_matrix_close(feedthrough(&mut s, &ports, measured), pid, 1e-12, "PID");

    // External reference without reference filter (Tr = 0): r feeds through with +J 3/λ².
    let params = [("reference", 2.0), ("Tr1", 0.0), ("Tr2", 0.0)];
    let mut s = started(&fmu, "feedthrough-ref", &params);
    let plus_j = scale_columns(j, [g, g]);
    assert_matrix_close(
        feedthrough(&mut s, &ports, refs),
        plus_j,
        1e-12,
        "reference",
    );
    // With the reference filter the torque sees r only through the filter's state: a new
    // reference input changes nothing until the next step.
    let mut s = started(&fmu, "feedthrough-filtered", &[("reference", 2.0)]);
    assert_eq!(feedthrough(&mut s, &ports, refs), [[0.0; 2]; 2]);
}

#[test]
fn external_reference_drives_the_reference_filter() {
    let fmu = controller();
    let ports = ControllerPorts::resolve(&fmu).unwrap();
    let filtered = |s: &mut Slave| {
        [
            s.get_real_by_name("theta1_ref_filtered").unwrap(),
            s.get_real_by_name("theta2_ref_filtered").unwrap(),
        ]
    };
    // Tr1 automatic (3 λ1 = 0.03), Tr2 set. From 0, the constant input r held from t = 0:
    // after k steps of h the filter 1/(Tr s + 1) gives r (1 − e^{−k h/Tr}).
    let r = [0.3, -0.2];
    let tr = [0.03, 0.05];
    let mut s = started(&fmu, "external", &[("reference", 2.0), ("Tr2", 0.05)]);
    assert_eq!(filtered(&mut s), [0.0, 0.0]);
    ports.set_theta_ref(&mut s, r).unwrap();
    // The filter output is a state: the new input shows after the next step.
    assert_eq!(filtered(&mut s), [0.0, 0.0]);
    for k in 0..200 {
        s.do_step(k as f64 * H, H).unwrap();
        let got = filtered(&mut s);
        let kh = (k + 1) as f64 * H;
        for i in 0..2 {
            let want = r[i] * -(-kh / tr[i]).exp_m1();
            assert!(
                (got[i] - want).abs() < 1e-14,
                "step {k}, joint {}: {} vs {want}",
                i + 1,
                got[i]
            );
        }
    }
    // A reference set before initialization: the filter starts in steady state there.
    let mut s = fmu.instantiate("external-start").unwrap();
    s.set_all(&[
        ("reference", 2.0),
        ("theta1_ref", 0.4),
        ("theta2_ref", -0.1),
    ])
    .unwrap();
    s.setup_experiment(None, 0.0, Some(STOP)).unwrap();
    s.enter_initialization_mode().unwrap();
    // Already in Initialization Mode.
    assert_eq!(filtered(&mut s), [0.4, -0.1]);
    s.exit_initialization_mode().unwrap();
    assert_eq!(filtered(&mut s), [0.4, -0.1]);
    for k in 0..10 {
        s.do_step(k as f64 * H, H).unwrap();
    }
    assert_eq!(filtered(&mut s), [0.4, -0.1]);

    // PID uses the raw reference; Tr = 0 is no filter.
    for params in [
        &[("reference", 2.0), ("mode", 2.0)][..],
        &[("reference", 2.0), ("Tr1", 0.0), ("Tr2", 0.0)][..],
    ] {
        let mut s = started(&fmu, "external-raw", params);
        ports.set_theta_ref(&mut s, r).unwrap();
        assert_eq!(filtered(&mut s), r, "{params:?}");
    }
}

#[test]
fn internal_step_reference_through_the_filter() {
    let fmu = controller();
    let step_theta1 = 30.0 * DEG;
    let mut s = started(&fmu, "internal", &[]);
    assert_eq!(s.get_real_by_name("step_theta1").unwrap(), step_theta1);
    let tr = s.get_real_by_name("Tr1_effective").unwrap();
    assert_eq!(tr, 0.03);
    for k in 0..=300 {
        let t = k as f64 * H;
        if k > 0 {
            s.do_step(t - H, H).unwrap();
        }
        let got = s.get_real_by_name("theta1_ref_filtered").unwrap();
        // r_f(t) = r1 (1 − e^{−(t − t_s)/Tr}) from t_s = 0.1 on, 0 before.
        let want = if t <= 0.1 {
            0.0
        } else {
            step_theta1 * -(-(t - 0.1) / tr).exp_m1()
        };
        assert!((got - want).abs() < 1e-12, "t = {t}: {got} vs {want}");
        assert_eq!(s.get_real_by_name("theta2_ref_filtered").unwrap(), 0.0);
        if k == 130 {
            // t = step_time + Tr.
            let want = step_theta1 * (1.0 - (-1.0f64).exp());
            assert!(
                (got - want).abs() < 1e-12,
                "at step_time + Tr: {got} vs {want}"
            );
        }
    }
    // PID follows the raw step.
    let mut s = started(&fmu, "internal-pid", &[("mode", 2.0), ("step_time", 0.05)]);
    for k in 0..100 {
        let t = k as f64 * H;
        let got = s.get_real_by_name("theta1_ref_filtered").unwrap();
        assert_eq!(
            got,
            if t < 0.05 - 1e-12 { 0.0 } else { step_theta1 },
            "t = {t}"
        );
        s.do_step(t, H).unwrap();
    }
}

/// Non-default configurations, each with its own state layout.
const CONFIGS: [(&str, &[(&str, f64)]); 6] = [
    ("imc-classical", &[]),
    (
        "imc-literal",
        &[("structure", 2.0), ("n1", 6.0), ("n2", 5.0)],
    ),
    ("pid", &[("mode", 2.0), ("Kp2", 2.0), ("N", 50.0)]),
    (
        "external",
        &[("reference", 2.0), ("Tr2", 0.05), ("lambda1", 0.02)],
    ),
    (
        "literal-external",
        &[("reference", 2.0), ("structure", 2.0), ("Tr1", 0.0)],
    ),
    (
        "jacobi-compensated",
        &[("master_delay", 1.0), ("reference", 2.0), ("Tr2", 0.0)],
    ),
];

fn run_fresh(fmu: &Fmu, params: &[(&str, f64)], steps: usize) -> Vec<[f64; 6]> {
    let mut s = started(fmu, "fresh", params);
    let rows = drive(&mut s, 0, steps);
    s.terminate().unwrap();
    rows
}

#[test]
fn reset_restores_start_values_and_reruns_bit_identically() {
    let fmu = controller();
    let vars = fmu.xml_variables().unwrap();
    for (name, params) in CONFIGS {
        let mut s = started(&fmu, name, params);
        let first = drive(&mut s, 0, 1000);
        s.terminate().unwrap();
        s.reset().unwrap();
        s.set_all(params).unwrap();
        s.initialize(0.0, Some(STOP)).unwrap();
        let again = drive(&mut s, 0, 1000);
        assert_bit_identical(&first, &again, &format!("{name}: rerun after reset"));
        assert_bit_identical(&first, &run_fresh(&fmu, params, 1000), name);

        // Reset from StepComplete restores every start value, user-set parameters too.
        s.reset().unwrap();
        s.setup_experiment(None, 0.0, None).unwrap();
        s.enter_initialization_mode().unwrap();
        assert_eq!(assert_starts_match_xml(&mut s, vars), 34, "{name}");
        s.exit_initialization_mode().unwrap();
        let defaults = drive(&mut s, 0, 300);
        assert_bit_identical(
            &defaults,
            &run_fresh(&fmu, &[], 300),
            &format!("{name}: defaults after reset"),
        );
    }
}

#[test]
fn fmu_state_restore_and_serialization_continue_bit_identically() {
    let fmu = controller();
    let other_import = controller();
    let (half, end) = (500, 1000);
    for (name, params) in CONFIGS {
        let mut a = started(&fmu, &format!("state-a-{name}"), params);
        drive(&mut a, 0, half);
        let at_half = a.get_state().unwrap();
        let first = drive(&mut a, half, end);
        a.set_state(&at_half).unwrap();
        assert_bit_identical(
            &first,
            &drive(&mut a, half, end),
            &format!("{name}: set state"),
        );
        // Restored from Terminated too.
        a.terminate().unwrap();
        a.set_state(&at_half).unwrap();
        assert_bit_identical(
            &first,
            &drive(&mut a, half, end),
            &format!("{name}: after terminate"),
        );

        // The bytes continue in a fresh instance of another import, with no initialization
        // and no parameters set: the state carries them.
        let bytes = a.serialize_state(&at_half).unwrap();
        let mut b = other_import
            .instantiate(&format!("state-b-{name}"))
            .unwrap();
        let state = b.deserialize_state(&bytes).unwrap();
        b.set_state(&state).unwrap();
        assert_bit_identical(
            &first,
            &drive(&mut b, half, end),
            &format!("{name}: deserialized"),
        );
        // Serializing the restored instance's state gives the same bytes.
        b.set_state(&state).unwrap();
        let again = b.get_state().unwrap();
        assert_eq!(b.serialize_state(&again).unwrap(), bytes, "{name}");
    }

    // Bytes that are not a state of this FMU are rejected with Error (the plant's included).
    let mut p = plant().instantiate("plant-state").unwrap();
    p.initialize(0.0, None).unwrap();
    let plant_state = p.get_state().unwrap();
    let plant_bytes = p.serialize_state(&plant_state).unwrap();
    let mut a = started(&fmu, "state-bad", &[]);
    let s = a.get_state().unwrap();
    let bytes = a.serialize_state(&s).unwrap();
    let mut d = fmu.instantiate("state-d").unwrap();
    for bad in [
        &bytes[..bytes.len() - 1],
        &[0u8; 16][..],
        &[][..],
        &plant_bytes[..],
    ] {
        let e = d.deserialize_state(bad).unwrap_err();
        assert_eq!(e.status(), Some(Status::Error), "{e}");
        d.reset().unwrap();
    }
}

#[test]
fn bad_parameters_are_rejected_with_clear_messages() {
    let fmu = controller();
    let cases: &[(&str, f64)] = &[
        ("lambda1", 0.0),
        ("lambda1", -1.0),
        ("lambda2", f64::NAN),
        ("n1", 2.0),
        ("n1", 7.0),
        ("n2", 0.0),
        ("N", 0.0),
        ("N", f64::INFINITY),
        ("mode", 3.0),
        ("structure", 0.0),
        ("reference", 3.0),
        ("Tr1", f64::NAN),
        ("Tr2", f64::NEG_INFINITY),
        ("Kp1", f64::INFINITY),
        ("m1", f64::NAN),
        ("step_time", f64::INFINITY),
        ("step_theta1", f64::NAN),
        ("theta1", f64::NAN),
        ("theta2_ref", f64::INFINITY),
    ];
    for &(name, value) in cases {
        let instance = format!("bad-{name}");
        let mut s = fmu.instantiate(&instance).unwrap();
        take_messages(&instance);
        let at = match s.set_by_name(name, value) {
            Err(e) => {
                assert_eq!(e.status(), Some(Status::Error), "{name} = {value}: {e}");
                "set"
            }
            Ok(()) => {
                s.setup_experiment(None, 0.0, None).unwrap();
                s.enter_initialization_mode().unwrap();
                let e = s.exit_initialization_mode().unwrap_err();
                assert_eq!(e.status(), Some(Status::Error), "{name} = {value}: {e}");
                "exit"
            }
        };
        let log = logged(&instance);
        assert!(log.contains(name), "{name} = {value} ({at}): {log}");
        if name == "lambda1" && value == 0.0 {
            assert_eq!(at, "set", "λ = 0 is rejected at once");
        }
        // The instance is in Error; Reset recovers it.
        s.reset().unwrap();
        s.initialize(0.0, None).unwrap();
    }

    // Parameters valid one by one but not together: the nominal J is singular (l1 = h1 = 0
    // gives J11 = 0). Rejected at exit of initialization, naming J.
    let mut s = fmu.instantiate("bad-J").unwrap();
    s.set_all(&[("l1", 0.0), ("h1", 0.0)]).unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    take_messages("bad-J");
    let e = s.exit_initialization_mode().unwrap_err();
    assert_eq!(e.status(), Some(Status::Error), "{e}");
    let log = logged("bad-J");
    assert!(
        log.contains("fmi2ExitInitializationMode") && log.contains("J"),
        "{log}"
    );

    // After initialization the fixed parameters are not settable; nor are outputs, locals or
    // calculated parameters, in any state.
    for name in ["lambda1", "mode", "n2", "Tr1", "m2"] {
        let mut s = started(&fmu, "fixed", &[]);
        take_messages("fixed");
        let value = s.get_by_name(name).unwrap();
        let e = s.set_by_name(name, value).unwrap_err();
        assert_eq!(e.status(), Some(Status::Error), "{name}: {e}");
        assert!(logged("fixed").contains(name));
    }
    for name in [
        "tau1",
        "tau2",
        "theta1_ref_filtered",
        "model_theta2",
        "Tr1_effective",
    ] {
        let mut s = fmu.instantiate("not-settable").unwrap();
        let e = s.set_by_name(name, 0.0).unwrap_err();
        assert_eq!(
            e.status(),
            Some(Status::Error),
            "{name} while Instantiated: {e}"
        );
        let mut s = started(&fmu, "not-settable", &[]);
        s.do_step(0.0, H).unwrap();
        let e = s.set_by_name(name, 0.0).unwrap_err();
        assert_eq!(
            e.status(),
            Some(Status::Error),
            "{name} while stepping: {e}"
        );
    }
    // Inputs stay settable while stepping.
    let mut s = started(&fmu, "inputs", &[]);
    s.do_step(0.0, H).unwrap();
    s.set_real_by_name("theta2", 0.1).unwrap();
    s.set_real_by_name("theta1_ref", -0.1).unwrap();
}

#[test]
fn any_step_size_works() {
    let fmu = controller();
    let ports = ControllerPorts::resolve(&fmu).unwrap();
    for (name, params) in CONFIGS {
        let mut s = fmu.instantiate(name).unwrap();
        s.set_all(params).unwrap();
        s.initialize(0.0, None).unwrap();
        // 1 ms to 0.1 s, 0.7 ms to 0.135 s, then 20 ms to 0.495 s.
        let mut t = 0.0;
        for (h, n) in [(1e-3, 100), (0.0007, 50), (0.02, 18)] {
            let t0 = t;
            for k in 0..n {
                t = t0 + k as f64 * h;
                ports.set_theta(&mut s, measured(t)).unwrap();
                ports.set_theta_ref(&mut s, external(t)).unwrap();
                let tau = ports.read_tau(&mut s).unwrap();
                assert!(tau.iter().all(|v| v.is_finite()), "{name} at {t}: {tau:?}");
                s.do_step(t, h).unwrap();
            }
            t = t0 + n as f64 * h;
        }
        assert!((s.last_successful_time().unwrap() - 0.495).abs() < 1e-12);
        for n in RECORDED {
            assert!(s.get_real_by_name(n).unwrap().is_finite(), "{name}: {n}");
        }
    }

    // The discretisation is exact for held inputs: one step of 20 ms equals two of 10 ms when
    // nothing changes in between (external reference without filter, constant inputs).
    let params = [("reference", 2.0), ("Tr1", 0.0), ("Tr2", 0.0)];
    for extra in [&[][..], &[("structure", 2.0)][..], &[("mode", 2.0)][..]] {
        let all: Vec<(&str, f64)> = params.iter().chain(extra).copied().collect();
        let run = |steps: &[(f64, f64)]| {
            let mut s = started(&fmu, "exact", &all);
            ports.set_theta(&mut s, [0.05, 0.02]).unwrap();
            ports.set_theta_ref(&mut s, [0.2, -0.1]).unwrap();
            for &(t, h) in steps {
                s.do_step(t, h).unwrap();
            }
            ports.read_tau(&mut s).unwrap()
        };
        let one = run(&[(0.0, 0.02), (0.02, 0.02)]);
        let two = run(&[(0.0, 0.01), (0.01, 0.01), (0.02, 0.005), (0.025, 0.015)]);
        for i in 0..2 {
            assert!(
                close(one[i], two[i], 1e-9),
                "{extra:?}: tau{} {} vs {}",
                i + 1,
                one[i],
                two[i]
            );
        }
    }
}

#[test]
fn closed_loop_with_both_archives_in_one_process() {
    let (p, c) = (plant(), controller());
    let rows = run_coupled(&p, &c, H, STOP, &[]).unwrap();
    assert_eq!(rows.len(), 1001);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.time.to_bits(), (k as f64 * H).to_bits());
        assert!(r.theta.iter().chain(&r.tau).all(|v| v.is_finite()), "{r:?}");
        assert!(
            r.theta[1].abs() < 0.2 * DEG,
            "theta2 at {}: {} deg",
            r.time,
            r.theta[1] / DEG
        );
        if r.time <= 0.1 {
            assert_eq!((r.theta, r.tau), ([0.0; 2], [0.0; 2]), "before the step");
        }
    }
    let last = rows[1000];
    assert!(
        (last.theta[0] - 30.0 * DEG).abs() < 0.05 * DEG,
        "theta1(1 s) = {} deg",
        last.theta[0] / DEG
    );
    // The torques settle.
    assert!(last.tau.iter().all(|v| v.abs() < 1e-6), "{last:?}");

    // Unknown prefixes are the master's usage error.
    assert!(
        run_coupled(&p, &c, H, 0.01, &[("m2", 0.1)])
            .unwrap_err()
            .status()
            .is_none()
    );
}

fn parse_coupled_csv(stdout: &str) -> Vec<CoupledRow> {
    let mut lines = stdout.lines();
    assert_eq!(lines.next(), Some(CoupledRow::CSV_HEADER));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 5, "{l}");
            CoupledRow {
                time: v[0],
                theta: [v[1], v[2]],
                tau: [v[3], v[4]],
            }
        })
        .collect()
}

#[test]
fn cli_prints_the_closed_loop_run() {
    let (p, c) = (plant(), controller());
    for params in [
        &[][..],
        &[("plant.m2", 0.08), ("controller.mode", 2.0)][..],
        &[("controller.structure", 2.0), ("controller.lambda1", 0.02)][..],
    ] {
        let want = run_coupled(&p, &c, H, 0.5, params).unwrap();
        let mut cmd = Command::new(scara_master_bin());
        cmd.args(["closed-loop", "--step", "0.001", "--stop", "0.5"]);
        for (n, v) in params {
            cmd.args(["--set", &format!("{n}={v}")]);
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows = parse_coupled_csv(&String::from_utf8(out.stdout).unwrap());
        assert_rows_bit_identical(&want, &rows, &format!("CLI {params:?}"));
    }
    // Bad arguments: exit code 2, nothing on stdout; a rejected value: exit code 1.
    for (args, code) in [
        (&["closed-loop", "--set", "m2=0.08"][..], 2),
        (&["closed-loop", "--step"][..], 2),
        (
            &["closed-loop", "--stop", "0.01", "--set", "controller.n1=9"][..],
            1,
        ),
    ] {
        let out = Command::new(scara_master_bin())
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}
