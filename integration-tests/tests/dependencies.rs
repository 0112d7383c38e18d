//! The `<ModelStructure>` dependencies of every FMU of the registry (`fmu_registry::FMUS`),
//! as its packaged `modelDescription.xml` declares them, against a finite-difference probe of
//! its packaged binary, loaded and called with the importer `fmi2-loader`.
//!
//! What FMI 2.0.4 §2.2.8 says (`model_description::Dependencies`): an `<Unknown>` without a
//! `dependencies` attribute depends on every known, so each entry must carry one, on knowns
//! of its list only. The knowns of `<Outputs>` are the inputs (at a communication point, CS
//! without directional derivatives), with any `dependenciesKind`; those of
//! `<InitialUnknowns>` (exactly the outputs with `initial` approx or calculated and the
//! calculated parameters, and with Model Exchange the calculated state derivatives) are the
//! inputs and the variables with `initial="exact"` (in Initialization Mode), with the kinds
//! `dependent` and `constant` only; those of `<Derivatives>` (Model Exchange: exactly the
//! variables with a `derivative` attribute) are the inputs and the continuous states.
//!
//! The probe, per FMU, at each operating point of [`scenario`] (parameter sets and start
//! times chosen so that no dependency hides behind a zero partial derivative at one point):
//!
//! - **Initialization Mode**: after `fmi2EnterInitializationMode` and the inputs, the FMU
//!   state is saved; then for every known (input, `initial="exact"` variable) and every
//!   perturbed value of it ([`perturbed`]), the state is restored, the known set, and every
//!   initial unknown read. A perturbed parameter set that `fmi2ExitInitializationMode`
//!   refuses is outside the FMU's domain and not counted (the state is restored either way).
//! - **Step Mode**: a run from the start time, each input a smooth function of time, set
//!   before the outputs are read at every communication point (Gauss-Seidel order). At a few
//!   points of the run, once the inputs are set, the state is saved; for every input it is
//!   restored, the input perturbed, and every output read, without a step. Then the state is
//!   restored and the run goes on, so the probe changes nothing of the run.
//! - **Continuous-Time Mode** (Model Exchange, FMUs with states): at each operating point and
//!   a few states around its start state, every state (`fmi2SetContinuousStates`) and every
//!   input perturbed in turn, every derivative read (`fmi2GetDerivatives`).
//!
//! A reading changed if `|Δ| > 1e-7 s`, stayed the same if `|Δ| <= 1e-12 s`, with `s` the
//! larger magnitude of the two readings (at least `1e-6` of the largest magnitude the
//! unknown takes in the probe); anything in between fails the test as ambiguous. The
//! perturbations are large (5 % of the value, at least 0.05 in SI units, every other value
//! of a switch), so a real dependency moves a reading by far more than `1e-7`, and rounding
//! moves an independent one by a few ulps at most. Then, for each unknown and known: declared
//! ⇔ changed at some operating point; a `constant` kind also means the same ratio
//! `Δunknown / Δknown` at every point.
#![forbid(unsafe_code)]

use std::collections::BTreeMap;

use fmi2_loader::{FmuState, Instance, InstantiateArgs, Status};
use quick_xml::{Reader, XmlVersion, events::Event};
use scara_master::{Fmu, VarKind, archive::FMUS};

/// A reading stayed the same: `|Δ| <= SAME · s`.
const SAME: f64 = 1e-12;
/// A reading changed: `|Δ| > CHANGED · s`.
const CHANGED: f64 = 1e-7;
/// The floor of `s`, relative to the largest magnitude of the unknown in the probe.
const FLOOR: f64 = 1e-6;
/// Ratios `Δunknown / Δknown` of a `constant` kind agree to this relative tolerance.
const RATIO: f64 = 1e-9;

/// The communication step of the Step-Mode run (s).
const H: f64 = 1e-3;
/// The communication points of the run (steps after the start) at which the probe runs; the
/// run ends at the last.
const PROBE_AT: [u32; 5] = [0, 1, 60, 150, 300];

// ---------------------------------------------------------------------------------------
// The model description, as the archive declares it
// ---------------------------------------------------------------------------------------

/// One `<ScalarVariable>`.
#[derive(Debug, Clone)]
struct Var {
    name: String,
    vr: u32,
    kind: VarKind,
    causality: String,
    /// `initial`, or its default for the causality and variability (FMI 2.0.4 §2.2.7).
    initial: Option<String>,
    start: Option<f64>,
    min: Option<f64>,
    max: Option<f64>,
    /// `derivative`: the position of the state this variable is the derivative of (Model
    /// Exchange).
    derivative: Option<usize>,
}

impl Var {
    fn is_input(&self) -> bool {
        self.causality == "input"
    }

    fn is_exact(&self) -> bool {
        self.initial.as_deref() == Some("exact")
    }
}

/// An `<Unknown>` of `<Outputs>` or `<InitialUnknowns>`.
#[derive(Debug, Clone)]
struct Unknown {
    /// Its position in [`Description::vars`] (`index − 1`).
    var: usize,
    /// `dependencies` as positions in [`Description::vars`] (`None`: no attribute).
    deps: Option<Vec<usize>>,
    /// `dependenciesKind` (`None`: no attribute).
    kinds: Option<Vec<String>>,
}

impl Unknown {
    /// The declared kind of the dependency on the variable at position `k`, if declared.
    fn kind_of(&self, k: usize) -> Option<&str> {
        let deps = self.deps.as_ref()?;
        let at = deps.iter().position(|&d| d == k)?;
        Some(match &self.kinds {
            Some(kinds) => kinds[at].as_str(),
            None => "dependent",
        })
    }
}

#[derive(Debug)]
struct Description {
    vars: Vec<Var>,
    outputs: Vec<Unknown>,
    /// `<Derivatives>` (Model Exchange).
    derivatives: Vec<Unknown>,
    initial_unknowns: Vec<Unknown>,
}

/// The default `initial` of FMI 2.0.4 §2.2.7 (table of causality × variability).
fn default_initial(causality: &str, variability: &str) -> Option<&'static str> {
    match (causality, variability) {
        ("input" | "independent", _) => None,
        (_, "constant") | ("parameter", _) => Some("exact"),
        _ => Some("calculated"),
    }
}

fn description(fmu: &Fmu) -> Description {
    let vars: Vec<Var> = fmu
        .xml_variables()
        .unwrap()
        .iter()
        .map(|v| {
            let num = |k: &str| v.type_attributes.get(k).map(|s| s.parse::<f64>().unwrap());
            let causality = v.attribute("causality").unwrap_or("local").to_owned();
            let variability = v.attribute("variability").unwrap_or("continuous");
            let initial = v
                .attribute("initial")
                .or_else(|| default_initial(&causality, variability))
                .map(str::to_owned);
            Var {
                name: v.name.clone(),
                vr: v.value_reference,
                kind: v.kind,
                causality,
                initial,
                start: match v.start() {
                    Some("true") => Some(1.0),
                    Some("false") => Some(0.0),
                    s => s.map(|s| s.parse().unwrap()),
                },
                min: num("min"),
                max: num("max"),
                derivative: v
                    .type_attributes
                    .get("derivative")
                    .map(|i| i.parse::<usize>().unwrap() - 1),
            }
        })
        .collect();
    let xml = fmu.model_description_xml().unwrap();
    let mut reader = Reader::from_str(&xml);
    let (mut outputs, mut derivatives, mut initial_unknowns) = (Vec::new(), Vec::new(), Vec::new());
    let mut list = "";
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let attr = |key: &str| {
                    e.try_get_attribute(key).unwrap().map(|a| {
                        a.normalized_value(XmlVersion::Explicit1_0)
                            .unwrap()
                            .into_owned()
                    })
                };
                let indices = |s: String| -> Vec<usize> {
                    s.split_whitespace()
                        .map(|i| i.parse::<usize>().unwrap() - 1)
                        .collect()
                };
                match e.name().as_ref() {
                    "Outputs" => list = "Outputs",
                    "InitialUnknowns" => list = "InitialUnknowns",
                    "Derivatives" => list = "Derivatives",
                    "Unknown" => {
                        let u = Unknown {
                            var: attr("index").unwrap().parse::<usize>().unwrap() - 1,
                            deps: attr("dependencies").map(indices),
                            kinds: attr("dependenciesKind")
                                .map(|s| s.split_whitespace().map(str::to_owned).collect()),
                        };
                        match list {
                            "Outputs" => outputs.push(u),
                            "Derivatives" => derivatives.push(u),
                            "InitialUnknowns" => initial_unknowns.push(u),
                            other => panic!("{}: <Unknown> in <{other}>", fmu.model_identifier()),
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) if e.name().as_ref() == "ModelStructure" => list = "",
            _ => {}
        }
    }
    Description {
        vars,
        outputs,
        derivatives,
        initial_unknowns,
    }
}

/// The lists' rules of FMI 2.0.4 §2.2.8 on the archive's XML: the problems found.
fn rule_problems(id: &str, md: &Description) -> Vec<String> {
    let mut problems = Vec::new();
    let vars = &md.vars;
    let expected_outputs: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].causality == "output")
        .collect();
    let outputs: Vec<usize> = md.outputs.iter().map(|u| u.var).collect();
    if outputs != expected_outputs {
        problems.push(format!("{id}: <Outputs> {outputs:?} are not the outputs"));
    }
    // With Model Exchange also the calculated state derivatives (the states are outputs).
    let expected_initial: Vec<usize> = (0..vars.len())
        .filter(|&i| {
            let v = &vars[i];
            let calculated = matches!(v.initial.as_deref(), Some("approx" | "calculated"));
            ((v.causality == "output" || v.derivative.is_some()) && calculated)
                || v.causality == "calculatedParameter"
        })
        .collect();
    // <Derivatives> lists exactly the variables with a `derivative` attribute, in order.
    let expected_derivatives: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].derivative.is_some())
        .collect();
    let derivatives: Vec<usize> = md.derivatives.iter().map(|u| u.var).collect();
    if derivatives != expected_derivatives {
        problems.push(format!(
            "{id}: <Derivatives> {derivatives:?} are not the derivative variables"
        ));
    }
    let initial: Vec<usize> = md.initial_unknowns.iter().map(|u| u.var).collect();
    if initial != expected_initial {
        problems.push(format!(
            "{id}: <InitialUnknowns> {initial:?} are not the calculated outputs and \
             parameters {expected_initial:?}"
        ));
    }
    let states: Vec<usize> = vars.iter().filter_map(|v| v.derivative).collect();
    for (list, unknowns) in [
        ("Outputs", &md.outputs),
        ("Derivatives", &md.derivatives),
        ("InitialUnknowns", &md.initial_unknowns),
    ] {
        for u in unknowns {
            let what = format!("{id}: <{list}> entry of `{}`", vars[u.var].name);
            let Some(deps) = &u.deps else {
                problems.push(format!(
                    "{what} has no `dependencies`: it would depend on every known"
                ));
                continue;
            };
            if !deps.is_sorted_by(|a, b| a < b) {
                problems.push(format!(
                    "{what}: dependencies {deps:?} not sorted and unique"
                ));
            }
            for &d in deps {
                let known = match list {
                    "Outputs" => vars[d].is_input(),
                    // §2.2.8 (ME): the inputs and the continuous states.
                    "Derivatives" => vars[d].is_input() || states.contains(&d),
                    _ => vars[d].is_input() || vars[d].is_exact(),
                };
                if !known {
                    problems.push(format!("{what}: `{}` is not a known there", vars[d].name));
                }
            }
            let Some(kinds) = &u.kinds else { continue };
            if kinds.len() != deps.len() {
                problems.push(format!(
                    "{what}: {} kinds for {} dependencies",
                    kinds.len(),
                    deps.len()
                ));
            }
            let allowed: &[&str] = match list {
                "Outputs" | "Derivatives" => {
                    &["dependent", "constant", "fixed", "tunable", "discrete"]
                }
                _ => &["dependent", "constant"],
            };
            for k in kinds {
                if !allowed.contains(&k.as_str()) {
                    problems.push(format!(
                        "{what}: dependenciesKind `{k}` is not allowed there"
                    ));
                } else if k != "dependent" && vars[u.var].kind != VarKind::Real {
                    problems.push(format!("{what}: `{k}` is only for Real unknowns"));
                }
            }
        }
    }
    problems
}

// ---------------------------------------------------------------------------------------
// The operating points
// ---------------------------------------------------------------------------------------

/// One operating point: parameters set while Instantiated and the start time.
struct Point {
    name: &'static str,
    start_time: f64,
    /// (name, value); Integers as whole numbers.
    params: &'static [(&'static str, f64)],
}

/// The operating points of one FMU and its inputs as functions of time.
struct Scenario {
    points: Vec<Point>,
    inputs: fn(&str, f64) -> f64,
}

const fn point(
    name: &'static str,
    start_time: f64,
    params: &'static [(&'static str, f64)],
) -> Point {
    Point {
        name,
        start_time,
        params,
    }
}

/// The operating points per FMU: the defaults, and points where what the defaults hide
/// shows (a pose with non-zero sines and cosines, the internal step already active, an
/// external or unfiltered reference, the PID, every master algorithm, a filter order whose
/// IMC has no feedthrough). An FMU without an entry gets the defaults at two start times.
fn scenario(id: &str) -> Scenario {
    match id {
        "ScaraPlant" => Scenario {
            points: vec![
                point("defaults", 0.0, &[]),
                point(
                    "bent arm, moving",
                    0.0,
                    &[
                        ("theta1_start", 0.4),
                        ("theta2_start", -0.7),
                        ("omega1_start", 0.5),
                        ("omega2_start", -0.3),
                    ],
                ),
                point(
                    "other pose and masses",
                    0.2,
                    &[
                        ("theta1_start", 1.2),
                        ("theta2_start", 2.0),
                        ("omega1_start", -1.0),
                        ("omega2_start", 0.8),
                        ("m2", 0.1),
                        ("l1", 0.09),
                        ("h2", 0.004),
                        ("f1", 0.003),
                    ],
                ),
            ],
            inputs: |name, t| match name {
                "tau1" => 0.01 + 0.02 * (7.0 * t).sin(),
                "tau2" => -0.015 * (5.0 * t).cos(),
                // Stamped with the point, as the controller's tau_time.
                "tau_time" => t,
                _ => 0.1 * t.sin(),
            },
        },
        "ScaraController" => Scenario {
            points: vec![
                point("defaults (IMC, step not yet)", 0.0, &[]),
                point(
                    "IMC, filtered step active",
                    0.3,
                    &[("step_theta2", 0.2), ("Tr1", 0.02)],
                ),
                point("IMC, external reference", 0.0, &[("reference", 2.0)]),
                point(
                    "IMC literal, n1 = 4, step unfiltered on joint 2",
                    0.3,
                    &[
                        ("structure", 2.0),
                        ("n1", 4.0),
                        ("lambda2", 0.02),
                        ("Tr2", 0.0),
                        ("step_theta2", -0.1),
                    ],
                ),
                point(
                    "IMC, external unfiltered reference",
                    0.0,
                    &[("reference", 2.0), ("Tr1", 0.0), ("Tr2", 0.0)],
                ),
                point(
                    "PID, external reference",
                    0.0,
                    &[("mode", 2.0), ("reference", 2.0)],
                ),
                point(
                    "PID, step active",
                    0.3,
                    &[("mode", 2.0), ("step_theta2", -0.1), ("Kd2", 0.7)],
                ),
                point(
                    "Gauss-Seidel pinned, PID external",
                    0.0,
                    &[("master_algorithm", 1.0), ("mode", 2.0), ("reference", 2.0)],
                ),
                point(
                    "Jacobi pinned (master_delay = 1), external",
                    0.0,
                    &[("master_delay", 1.0), ("reference", 2.0)],
                ),
                point(
                    "Jacobi, PID external",
                    0.0,
                    &[("master_algorithm", 2.0), ("mode", 2.0), ("reference", 2.0)],
                ),
                point(
                    "staggered, plant first",
                    0.3,
                    &[("master_algorithm", 3.0), ("step_theta2", 0.2)],
                ),
                point(
                    "staggered, controller first, PID external",
                    0.0,
                    &[("master_algorithm", 4.0), ("mode", 2.0), ("reference", 2.0)],
                ),
            ],
            inputs: |name, t| match name {
                "theta1" => 0.02 + 0.3 * (3.0 * t).sin(),
                "theta2" => -0.03 + 0.2 * (5.0 * t).sin(),
                "theta1_ref" => 0.4 + 0.1 * (2.0 * t).sin(),
                "theta2_ref" => -0.2 + 0.1 * (4.0 * t).cos(),
                _ => 0.1 * t.sin(),
            },
        },
        "ScaraTrajectory" => Scenario {
            points: vec![
                point("defaults (hold)", 0.0, &[]),
                point(
                    "other pose and lengths",
                    0.2,
                    &[
                        ("theta1_start", 0.3),
                        ("theta2_start", 1.9),
                        ("l1", 0.08),
                        ("l2", 0.05),
                    ],
                ),
                point("line", 0.0, &[("path", 2.0), ("t_start", 0.0)]),
                point("circle", 0.05, &[("path", 3.0), ("t_start", 0.0)]),
            ],
            inputs: |_, t| 0.1 * t.sin(),
        },
        _ => Scenario {
            points: vec![
                point("defaults", 0.0, &[]),
                point("defaults later", 0.25, &[]),
            ],
            inputs: |_, t| 0.1 + 0.1 * t.sin(),
        },
    }
}

/// The values a known is perturbed to from `value`: a Real by 5 % of its magnitude, at least
/// 0.05, upwards unless that leaves its bounds; an Integer to every other value of a range of
/// at most 9 (a switch), else by 1.
fn perturbed(v: &Var, value: f64) -> Vec<f64> {
    let within = |x: f64| v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m);
    match v.kind {
        VarKind::Real => {
            let delta = 0.05 * value.abs().max(1.0);
            let up = value + delta;
            let down = value - delta;
            let x = if within(up) {
                up
            } else if within(down) {
                down
            } else {
                panic!("`{}`: no perturbation of {value} within its bounds", v.name)
            };
            vec![x]
        }
        VarKind::Integer => match (v.min, v.max) {
            (Some(lo), Some(hi)) if hi - lo <= 8.0 => (lo as i32..=hi as i32)
                .map(f64::from)
                .filter(|&x| x != value)
                .collect(),
            _ => vec![if within(value + 1.0) {
                value + 1.0
            } else {
                value - 1.0
            }],
        },
        k => panic!("`{}`: the probe does not perturb {k:?} knowns", v.name),
    }
}

// ---------------------------------------------------------------------------------------
// The instance
// ---------------------------------------------------------------------------------------

/// One packaged FMU's shared library, loaded from the unzipped archive.
struct Lib {
    // Unloaded (dlclose) before the import that owns the unzip directory.
    lib: fmi2_loader::Library,
    fmu: Fmu,
    guid: String,
    uri: String,
}

impl Lib {
    fn load(id: &str) -> Lib {
        let fmu = Fmu::packaged(id).unwrap_or_else(|e| panic!("cannot load {id}: {e}"));
        let path = fmu.shared_library().expect("shared library path");
        let lib = fmi2_loader::Library::load(&path).unwrap_or_else(|e| panic!("{e}"));
        Lib {
            guid: fmu.model_description().guid.clone(),
            uri: fmu.resource_uri(),
            lib,
            fmu,
        }
    }
}

/// An instance (freed on drop); every call but `exit` is asserted OK, its error naming the
/// instance, the function, the status and the log since the call.
struct Inst(Instance);

fn must<T>(r: Result<T, fmi2_loader::CallError>, what: &str) -> T {
    r.unwrap_or_else(|e| panic!("{what}: {e}"))
}

impl Inst {
    fn new(lib: &Lib, name: &str) -> Inst {
        let args = InstantiateArgs {
            name,
            guid: &lib.guid,
            resource_location: Some(&lib.uri),
            visible: false,
            logging_on: false,
        };
        Inst(must(lib.lib.instantiate(&args), "instantiating"))
    }

    fn setup(&mut self, start: f64) {
        must(self.0.setup_experiment(None, start, None), "setting up");
    }

    fn enter(&mut self) {
        must(
            self.0.enter_initialization_mode(),
            "entering initialization",
        );
    }

    /// Whether `fmi2ExitInitializationMode` returned `fmi2OK`.
    fn exit(&mut self) -> bool {
        self.0.exit_initialization_mode().is_ok()
    }

    fn step(&mut self, t: f64, h: f64) {
        match self.0.do_step(t, h, false) {
            // A warning (the controller's note that it ignores the external reference it is
            // given) is a successful step.
            Err(e) if e.status() == Some(Status::Warning) => {}
            r => must(r, &format!("stepping ({t}, {h})")),
        }
    }

    fn set(&mut self, v: &Var, value: f64) {
        Inst::set_on(&mut self.0, v, value);
    }

    /// Sets `v` on any instance (also a Model Exchange one).
    fn set_on(i: &mut Instance, v: &Var, value: f64) {
        let vr = [v.vr];
        let what = format!("setting `{}` = {value}", v.name);
        match v.kind {
            VarKind::Real => must(i.set_real(&vr, &[value]), &what),
            VarKind::Integer | VarKind::Enumeration => {
                let x = value as i32;
                assert_eq!(f64::from(x), value, "`{}`: not an Integer", v.name);
                must(i.set_integer(&vr, &[x]), &what);
            }
            k => panic!("`{}`: cannot set {k:?}", v.name),
        }
    }

    fn get(&mut self, v: &Var) -> f64 {
        assert_eq!(v.kind, VarKind::Real, "`{}`: the probe reads Reals", v.name);
        let mut x = [f64::NAN];
        must(
            self.0.get_real(&[v.vr], &mut x),
            &format!("reading `{}`", v.name),
        );
        x[0]
    }

    fn get_state(&mut self) -> FmuState {
        must(self.0.get_fmu_state(), "saving the state")
    }

    fn set_state(&mut self, s: &FmuState) {
        must(self.0.set_fmu_state(s), "restoring the state");
    }

    fn free_state(&mut self, s: FmuState) {
        must(self.0.free_fmu_state(s), "freeing the state");
    }
}

// ---------------------------------------------------------------------------------------
// The probe
// ---------------------------------------------------------------------------------------

/// One perturbation: an unknown read before and after a known was changed by `dk`.
#[derive(Debug, Clone)]
struct Reading {
    point: String,
    known: usize,
    unknown: usize,
    before: f64,
    after: f64,
    dk: f64,
}

/// What one list's probe found.
#[derive(Debug, Default)]
struct Probed {
    readings: Vec<Reading>,
    /// (point, known, value) perturbations refused by `fmi2ExitInitializationMode`.
    refused: Vec<(String, usize, f64)>,
}

/// An instance at `p` in Initialization Mode, with its inputs at the start time.
fn at_point(lib: &Lib, md: &Description, sc: &Scenario, p: &Point) -> Inst {
    let mut i = Inst::new(
        lib,
        &format!("{} at {}", lib.fmu.model_identifier(), p.name),
    );
    i.setup(p.start_time);
    for &(name, value) in p.params {
        let v = md
            .vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable `{name}`", p.name));
        i.set(v, value);
    }
    i.enter();
    for v in md.vars.iter().filter(|v| v.is_input()) {
        i.set(v, (sc.inputs)(&v.name, p.start_time));
    }
    i
}

/// The Initialization-Mode probe: every known perturbed, every initial unknown read.
fn probe_initialization(lib: &Lib, md: &Description, sc: &Scenario) -> Probed {
    let mut out = Probed::default();
    let knowns: Vec<usize> = (0..md.vars.len())
        .filter(|&k| md.vars[k].is_input() || md.vars[k].is_exact())
        .collect();
    let unknowns: Vec<usize> = md.initial_unknowns.iter().map(|u| u.var).collect();
    for p in &sc.points {
        let mut i = at_point(lib, md, sc, p);
        let saved = i.get_state();
        let read =
            |i: &mut Inst| -> Vec<f64> { unknowns.iter().map(|&u| i.get(&md.vars[u])).collect() };
        let before = read(&mut i);
        assert!(i.exit(), "{}: the operating point is refused", p.name);
        i.set_state(&saved);
        // The current values of the knowns (the inputs and parameters as set).
        for &k in &knowns {
            let v = &md.vars[k];
            let value = match p.params.iter().find(|(n, _)| *n == v.name) {
                Some(&(_, x)) => x,
                None if v.is_input() => (sc.inputs)(&v.name, p.start_time),
                None => v
                    .start
                    .unwrap_or_else(|| panic!("`{}` has no start", v.name)),
            };
            for x in perturbed(v, value) {
                i.set_state(&saved);
                i.set(v, x);
                let after = read(&mut i);
                let accepted = i.exit();
                i.set_state(&saved);
                if !accepted {
                    out.refused.push((p.name.to_owned(), k, x));
                    continue;
                }
                for (n, &u) in unknowns.iter().enumerate() {
                    out.readings.push(Reading {
                        point: p.name.to_owned(),
                        known: k,
                        unknown: u,
                        before: before[n],
                        after: after[n],
                        dk: x - value,
                    });
                }
            }
        }
        // The restored state reads as before: the probe left nothing behind.
        assert_eq!(read(&mut i), before, "{}: restored state", p.name);
        i.free_state(saved);
    }
    out
}

/// The Step-Mode probe: a run with moving inputs, every input perturbed at the points of
/// [`PROBE_AT`] (after the inputs are set, without a step), every output read.
fn probe_steps(lib: &Lib, md: &Description, sc: &Scenario) -> Probed {
    let mut out = Probed::default();
    let inputs: Vec<usize> = (0..md.vars.len())
        .filter(|&k| md.vars[k].is_input())
        .collect();
    let outputs: Vec<usize> = md.outputs.iter().map(|u| u.var).collect();
    let last = PROBE_AT[PROBE_AT.len() - 1];
    for p in &sc.points {
        let mut i = at_point(lib, md, sc, p);
        assert!(i.exit(), "{}: the operating point is refused", p.name);
        for k in 0..=last {
            let t = p.start_time + f64::from(k) * H;
            let u: Vec<f64> = inputs
                .iter()
                .map(|&n| (sc.inputs)(&md.vars[n].name, t))
                .collect();
            for (&n, &x) in inputs.iter().zip(&u) {
                i.set(&md.vars[n], x);
            }
            if PROBE_AT.contains(&k) {
                let saved = i.get_state();
                let read = |i: &mut Inst| -> Vec<f64> {
                    outputs.iter().map(|&o| i.get(&md.vars[o])).collect()
                };
                let before = read(&mut i);
                for (&n, &x) in inputs.iter().zip(&u) {
                    let v = &md.vars[n];
                    for y in perturbed(v, x) {
                        i.set_state(&saved);
                        i.set(v, y);
                        let after = read(&mut i);
                        for (m, &o) in outputs.iter().enumerate() {
                            out.readings.push(Reading {
                                point: format!("{}, t = {t:.3}", p.name),
                                known: n,
                                unknown: o,
                                before: before[m],
                                after: after[m],
                                dk: y - x,
                            });
                        }
                    }
                }
                i.set_state(&saved);
                assert_eq!(
                    read(&mut i),
                    before,
                    "{}: restored state at t = {t}",
                    p.name
                );
                i.free_state(saved);
            }
            // The master's read of the outputs, then the step (Gauss-Seidel).
            for &o in &outputs {
                i.get(&md.vars[o]);
            }
            if k < last {
                i.step(t, H);
            }
        }
    }
    out
}

/// State offsets (added to the start state of each operating point) at which the
/// `<Derivatives>` probe runs: at rest, and moving with the links apart, so that no
/// dependency hides behind `θ2 = θ1` or `ω = 0`.
const STATE_OFFSETS: [[f64; 4]; 3] = [[0.0; 4], [0.3, -0.8, 1.5, -2.0], [-1.1, 0.4, -0.7, 0.9]];

/// The `<Derivatives>` probe (Model Exchange): an instance in Continuous-Time Mode at each
/// operating point and state of [`STATE_OFFSETS`], with its inputs at the start time; every
/// known (each continuous state through `fmi2SetContinuousStates`, each input) perturbed in
/// turn from that point, every derivative read with `fmi2GetDerivatives`.
fn probe_derivatives(lib: &Lib, md: &Description, sc: &Scenario) -> Probed {
    let mut out = Probed::default();
    let states: Vec<usize> = md
        .derivatives
        .iter()
        .filter_map(|u| md.vars[u.var].derivative)
        .collect();
    let unknowns: Vec<usize> = md.derivatives.iter().map(|u| u.var).collect();
    let inputs: Vec<usize> = (0..md.vars.len())
        .filter(|&k| md.vars[k].is_input())
        .collect();
    let n = states.len();
    for p in &sc.points {
        let args = InstantiateArgs {
            name: "derivatives probe",
            guid: &lib.guid,
            resource_location: Some(&lib.uri),
            visible: false,
            logging_on: false,
        };
        let mut i = must(
            lib.lib.instantiate_me(&args),
            "instantiating for Model Exchange",
        );
        must(i.setup_experiment(None, p.start_time, None), "setting up");
        for &(name, value) in p.params {
            let v = md.vars.iter().find(|v| v.name == name).unwrap();
            Inst::set_on(&mut i, v, value);
        }
        must(i.enter_initialization_mode(), "entering initialization");
        let u: Vec<f64> = inputs
            .iter()
            .map(|&k| (sc.inputs)(&md.vars[k].name, p.start_time))
            .collect();
        for (&k, &x) in inputs.iter().zip(&u) {
            Inst::set_on(&mut i, &md.vars[k], x);
        }
        must(i.exit_initialization_mode(), "exiting initialization");
        must(
            i.enter_continuous_time_mode(),
            "entering continuous-time mode",
        );
        let mut x0 = vec![0.0; n];
        must(i.get_continuous_states(&mut x0), "reading the states");
        for offset in STATE_OFFSETS {
            let x: Vec<f64> = x0.iter().zip(offset).map(|(a, b)| a + b).collect();
            let read = |i: &mut Instance, x: &[f64]| -> Vec<f64> {
                must(i.set_continuous_states(x), "setting the states");
                let mut dx = vec![f64::NAN; n];
                must(i.get_derivatives(&mut dx), "reading the derivatives");
                dx
            };
            let before = read(&mut i, &x);
            let push = |out: &mut Probed, known: usize, after: &[f64], dk: f64| {
                for (m, &unknown) in unknowns.iter().enumerate() {
                    out.readings.push(Reading {
                        point: format!("{}, x = {x:?}", p.name),
                        known,
                        unknown,
                        before: before[m],
                        after: after[m],
                        dk,
                    });
                }
            };
            for (j, &k) in states.iter().enumerate() {
                for y in perturbed(&md.vars[k], x[j]) {
                    let mut xp = x.clone();
                    xp[j] = y;
                    let after = read(&mut i, &xp);
                    push(&mut out, k, &after, y - x[j]);
                }
            }
            for (&k, &value) in inputs.iter().zip(&u) {
                for y in perturbed(&md.vars[k], value) {
                    Inst::set_on(&mut i, &md.vars[k], y);
                    let after = read(&mut i, &x);
                    Inst::set_on(&mut i, &md.vars[k], value);
                    push(&mut out, k, &after, y - value);
                }
            }
            assert_eq!(
                read(&mut i, &x),
                before,
                "{}: the probe left nothing behind",
                p.name
            );
        }
    }
    out
}

/// What the readings of one unknown after perturbing one known showed.
#[derive(Debug, Default)]
struct Seen {
    /// The perturbations counted (not refused).
    count: usize,
    /// Where the unknown changed, with `Δunknown / Δknown` there.
    changed: Vec<(String, f64)>,
}

/// How one reading compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Change {
    Same,
    Changed,
    Ambiguous,
}

/// Judges the probe of one list against its declarations: the problems found, and a
/// summary line.
fn judge(
    id: &str,
    list: &str,
    md: &Description,
    unknowns: &[Unknown],
    probed: &Probed,
) -> (Vec<String>, String) {
    let mut problems = Vec::new();
    let name = |i: usize| md.vars[i].name.as_str();
    // The largest magnitude of each unknown in the probe.
    let mut scale: BTreeMap<usize, f64> = BTreeMap::new();
    for r in &probed.readings {
        let s = scale.entry(r.unknown).or_insert(0.0);
        *s = s.max(r.before.abs()).max(r.after.abs());
    }
    let (mut min_changed, mut max_same) = (f64::INFINITY, 0.0_f64);
    // Per (unknown, known).
    let mut seen: BTreeMap<(usize, usize), Seen> = BTreeMap::new();
    for r in &probed.readings {
        let s = r
            .before
            .abs()
            .max(r.after.abs())
            .max(FLOOR * scale[&r.unknown]);
        let d = (r.after - r.before).abs();
        let rel = if s > 0.0 { d / s } else { 0.0 };
        let change = if !(r.before.is_finite() && r.after.is_finite()) {
            Change::Ambiguous
        } else if d <= SAME * s {
            Change::Same
        } else if d > CHANGED * s {
            Change::Changed
        } else {
            Change::Ambiguous
        };
        let entry = seen.entry((r.unknown, r.known)).or_default();
        entry.count += 1;
        match change {
            Change::Same => max_same = max_same.max(rel),
            Change::Changed => {
                min_changed = min_changed.min(rel);
                let ratio = (r.after - r.before) / r.dk;
                entry.changed.push((r.point.clone(), ratio));
            }
            Change::Ambiguous => problems.push(format!(
                "{id} <{list}>: `{}` after perturbing `{}` by {:?} at {}: {:?} -> {:?} is neither \
                 clearly changed nor clearly the same (|Δ|/s = {rel:e})",
                name(r.unknown),
                name(r.known),
                r.dk,
                r.point,
                r.before,
                r.after
            )),
        }
    }
    let never = Seen::default();
    for u in unknowns {
        let unknown = u.var;
        // An undeclared known that changed the unknown somewhere.
        for (&(_, known), seen) in seen.range((unknown, 0)..(unknown + 1, 0)) {
            if u.kind_of(known).is_none() && !seen.changed.is_empty() {
                let at: Vec<&str> = seen.changed.iter().map(|c| c.0.as_str()).collect();
                problems.push(format!(
                    "{id} <{list}>: `{}` changes with `{}`, which it does not declare, at {}",
                    name(unknown),
                    name(known),
                    at.join("; ")
                ));
            }
        }
        // A declared known that changed it nowhere; a constant factor that is not.
        for &known in u.deps.iter().flatten() {
            let Seen { count: n, changed } = seen.get(&(unknown, known)).unwrap_or(&never);
            if changed.is_empty() {
                problems.push(format!(
                    "{id} <{list}>: `{}` declares a dependency on `{}`, which changed it at no \
                     operating point ({n} perturbations counted, {} refused at exit)",
                    name(unknown),
                    name(known),
                    probed.refused.iter().filter(|r| r.1 == known).count()
                ));
            }
            if u.kind_of(known) != Some("constant") {
                continue;
            }
            if changed.len() != *n {
                problems.push(format!(
                    "{id} <{list}>: `{}` declares a constant factor on `{}` but changed at \
                     only {} of {n} perturbations",
                    name(unknown),
                    name(known),
                    changed.len()
                ));
            }
            if let Some((at0, c0)) = changed.first() {
                for (at, c) in changed {
                    if (c - c0).abs() > RATIO * c0.abs() {
                        problems.push(format!(
                            "{id} <{list}>: `{}` declares a constant factor on `{}`, but \
                             Δ/Δknown = {c:?} at {at} and {c0:?} at {at0}",
                            name(unknown),
                            name(known),
                        ));
                    }
                }
            }
        }
    }
    let summary = format!(
        "{id} <{list}>: {} readings ({} perturbations refused at exit); smallest change \
         counted {min_changed:e}, largest rounding {max_same:e} (relative)",
        probed.readings.len(),
        probed.refused.len()
    );
    (problems, summary)
}

/// Every FMU's declared `<Outputs>`, `<Derivatives>` and `<InitialUnknowns>` dependencies
/// follow FMI 2.0's rules and are exactly what the finite-difference probe of its binary
/// finds.
#[test]
fn declared_dependencies_are_exactly_the_probed_ones() {
    let mut problems = Vec::new();
    for f in FMUS {
        let lib = Lib::load(f.id());
        let md = description(&lib.fmu);
        problems.extend(rule_problems(f.id(), &md));
        let sc = scenario(f.id());
        let init = probe_initialization(&lib, &md, &sc);
        let (p, summary) = judge(f.id(), "InitialUnknowns", &md, &md.initial_unknowns, &init);
        eprintln!("{summary}");
        problems.extend(p);
        let steps = probe_steps(&lib, &md, &sc);
        let (p, summary) = judge(f.id(), "Outputs", &md, &md.outputs, &steps);
        eprintln!("{summary}");
        problems.extend(p);
        if !md.derivatives.is_empty() {
            let derivatives = probe_derivatives(&lib, &md, &sc);
            let (p, summary) = judge(f.id(), "Derivatives", &md, &md.derivatives, &derivatives);
            eprintln!("{summary}");
            problems.extend(p);
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
