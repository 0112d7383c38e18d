//! `target/ssp/ScaraRobot.ssp`: the coupled system as an SSP 1.0 archive, written by
//! `cargo xtask fmu` after the two `.fmu` archives.
//!
//! ```text
//! ScaraRobot.ssp                       zip (deflate), reproducible: sorted entries, fixed times
//! ├── SystemStructure.ssd              components, connectors, connections, units, experiment
//! └── resources/
//!     ├── ScaraController.fmu          byte for byte target/fmu/ScaraController.fmu
//!     ├── ScaraPlant.fmu               byte for byte target/fmu/ScaraPlant.fmu
//!     ├── default.ssv                  controller: master_delay = 1 (Jacobi engines)
//!     ├── pid.ssv                      controller: mode = 2 (PID), master_delay = 1
//!     └── uncompensated.ssv            controller: master_delay = 0
//! ```
//!
//! Everything in the `.ssd` comes from the `model-description` tables: a connector per input
//! and output of each FMU (name, kind, `ssc:Real`/`ssc:Integer`/`ssc:Boolean`, unit) plus a
//! `kind="parameter"` connector per bound parameter, the `ssd:Units` of those connectors (SI
//! exponents, factor and offset from the FMUs' [`ModelInfo::units`], which must agree on every
//! unit they share), and `ssd:DefaultExperiment` from the FMUs'
//! default experiment (which must agree), with the fixed step both as the OSP annotation
//! `osp:Algorithm/osp:FixedStepAlgorithm baseStepSize` (libcosim reads it) and implied for
//! the others (Ecos and FMPy take the step from their caller). A connection, connector or
//! parameter binding that names a variable the tables do not have is an error, not a silent
//! omission.
//!
//! Parameter sets: the `.ssd` binds only `default` (`ssd:ParameterBinding
//! source="resources/default.ssv"` on the controller, names relative to the component), so a
//! tool that applies every binding of a component in order, as SSP does, gets the paper's
//! response. The alternatives `pid` and `uncompensated` are shipped beside it as system-level
//! parameter sets (names prefixed with the component, `controller.mode`, as FMPy's
//! `simulate_ssp` and a binding on `ssd:System` expect), unbound: each engine applies one set,
//! and every set is complete (it names every value it needs). libcosim applies the bound set
//! by itself, Ecos only the one named in `init(parameter_set=...)`, FMPy's `simulate_ssp` none
//! of the `.ssd`'s, only the `ParameterSet` its caller passes
//! (`integration-tests/python/engines.py` shows how each engine takes the other sets).

use std::{collections::BTreeSet, fs, io, path::Path};

use fmu_registry::{controller, plant};
use model_description::write::{Attrs, Xml, document, element, empty};
use model_description::{BaseType, Causality, ModelInfo, Unit, VarType, Variable, write};

use crate::{DynError, fmu, pretty};

/// The archive's file name (without `.ssp`) and the system's name.
pub(crate) const SYSTEM: &str = "ScaraRobot";

/// One FMU of the system: the component name in the `.ssd` and its table.
struct Component {
    name: &'static str,
    info: &'static ModelInfo,
}

const COMPONENTS: &[Component] = &[
    Component {
        name: "plant",
        info: &plant::PLANT,
    },
    Component {
        name: "controller",
        info: &controller::CONTROLLER,
    },
];

/// `(start element, start connector, end element, end connector)`: the paper's loop.
const CONNECTIONS: &[(&str, &str, &str, &str)] = &[
    ("plant", "theta1", "controller", "theta1"),
    ("plant", "theta2", "controller", "theta2"),
    ("controller", "tau1", "plant", "tau1"),
    ("controller", "tau2", "plant", "tau2"),
];

/// A value in a parameter set (every parameter set binds Integers; a Real one would be an
/// `ssv:Real` checked against the variable's `min`/`max`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Value {
    Integer(i32),
}

/// One `.ssv` file: `resources/<name>.ssv`, for one component.
struct ParameterSet {
    name: &'static str,
    /// Bound to the component in the `.ssd` (names relative to it); otherwise shipped as a
    /// system-level set (names `<component>.<variable>`).
    bound: bool,
    description: &'static str,
    component: &'static str,
    values: &'static [(&'static str, Value)],
}

/// The parameter sets, the default first (libcosim applies the first binding by default).
const PARAMETER_SETS: &[ParameterSet] = &[
    ParameterSet {
        name: "default",
        bound: true,
        description: "IMC, compensated for the one-step delay of a Jacobi (parallel) master",
        component: "controller",
        values: &[("master_delay", Value::Integer(1))],
    },
    ParameterSet {
        name: "pid",
        bound: false,
        description: "PID (paper Table 3) under a Jacobi master",
        component: "controller",
        values: &[
            ("mode", Value::Integer(2)),
            ("master_delay", Value::Integer(1)),
        ],
    },
    ParameterSet {
        name: "uncompensated",
        bound: false,
        description: "IMC tuned for Gauss-Seidel: the Jacobi delay not compensated",
        component: "controller",
        values: &[("master_delay", Value::Integer(0))],
    },
];

const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// libcosim matches the literal prefix `osp:`, so the prefix is fixed too.
const NS_OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

/// Writes `<target>/ssp/ScaraRobot.ssp` from the `.fmu` archives in `fmu_dir` (one line per
/// entry on stdout with `report`, else one line on stderr).
pub(crate) fn package(fmu_dir: &Path, target: &Path, report: bool) -> Result<(), DynError> {
    check()?;
    let mut entries = vec![(
        "SystemStructure.ssd".to_owned(),
        system_structure_ssd().into_bytes(),
    )];
    for c in COMPONENTS {
        let path = fmu_dir.join(format!("{}.fmu", c.info.model_identifier));
        let bytes = fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        entries.push((fmu_resource(c.info), bytes));
    }
    for set in PARAMETER_SETS {
        entries.push((ssv_resource(set), ssv(set).into_bytes()));
    }
    let mut names: Vec<String> = entries.iter().map(|(n, _)| n.clone()).collect();
    names.sort();
    let bytes = fmu::archive(entries)?;

    let out_dir = target.join("ssp");
    fs::create_dir_all(&out_dir)?;
    let path = out_dir.join(format!("{SYSTEM}.ssp"));
    let tmp = out_dir.join(format!(".{SYSTEM}.ssp.tmp"));
    fs::write(&tmp, &bytes)?;
    fs::rename(&tmp, &path)?;
    if report {
        println!("built {} ({} bytes)", pretty(&path), bytes.len());
        for name in names {
            println!("  {name}");
        }
    } else {
        eprintln!("built {}", pretty(&path));
    }
    Ok(())
}

fn fmu_resource(info: &ModelInfo) -> String {
    format!("resources/{}.fmu", info.model_identifier)
}

fn ssv_resource(set: &ParameterSet) -> String {
    format!("resources/{}.ssv", set.name)
}

fn component(name: &str) -> Result<&'static Component, String> {
    COMPONENTS
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| format!("{SYSTEM}.ssd: no component named `{name}`"))
}

fn variable(component: &Component, name: &str) -> Result<&'static Variable, String> {
    component.info.variable_by_name(name).ok_or_else(|| {
        format!(
            "{SYSTEM}.ssd: {} ({}) has no variable `{name}` (the model-description table {} \
             lacks it)",
            component.name, component.info.model_identifier, component.info.model_name
        )
    })
}

/// Every name the `.ssd` uses exists in the tables with the right causality, type and range;
/// the FMUs agree on the default experiment. All problems at once.
fn check() -> Result<(), DynError> {
    let mut errors = Vec::new();
    for &(se, sc, ee, ec) in CONNECTIONS {
        let ends = component(se)
            .and_then(|c| variable(c, sc))
            .and_then(|s| Ok((s, component(ee).and_then(|c| variable(c, ec))?)));
        match ends {
            Err(e) => errors.push(e),
            Ok((s, e)) => {
                if s.causality != Causality::Output || e.causality != Causality::Input {
                    errors.push(format!(
                        "{SYSTEM}.ssd: connection {se}.{sc} -> {ee}.{ec} must go from an output \
                         to an input"
                    ));
                }
                if s.ty.base_type() != e.ty.base_type() {
                    errors.push(format!(
                        "{SYSTEM}.ssd: connection {se}.{sc} -> {ee}.{ec} joins different types"
                    ));
                }
            }
        }
    }
    for set in PARAMETER_SETS {
        let c = match component(set.component) {
            Ok(c) => c,
            Err(e) => {
                errors.push(e);
                continue;
            }
        };
        for &(name, value) in set.values {
            let v = match variable(c, name) {
                Ok(v) => v,
                Err(e) => {
                    errors.push(format!("parameter set `{}`: {e}", set.name));
                    continue;
                }
            };
            if v.causality != Causality::Parameter {
                errors.push(format!(
                    "parameter set `{}`: {}.{name} is not a parameter",
                    set.name, c.name
                ));
            }
            if let Some(problem) = out_of_range(&v.ty, value) {
                errors.push(format!(
                    "parameter set `{}`: {}.{name}: {problem}",
                    set.name, c.name
                ));
            }
        }
    }
    let experiments: Vec<_> = COMPONENTS
        .iter()
        .map(|c| c.info.default_experiment)
        .collect();
    if let Err(e) = system_units() {
        errors.push(e);
    }
    if experiments.windows(2).any(|w| w[0] != w[1]) {
        errors.push(format!(
            "{SYSTEM}.ssd: the FMUs' default experiments differ ({experiments:?})"
        ));
    }
    if errors.is_empty() {
        return Ok(());
    }
    for e in &errors {
        eprintln!("  {e}");
    }
    Err(format!(
        "{} problem(s) in the SSP description of {SYSTEM}",
        errors.len()
    )
    .into())
}

/// Why `value` cannot be bound to a variable of type `ty`, if it cannot.
fn out_of_range(ty: &VarType, value: Value) -> Option<String> {
    match (*ty, value) {
        (VarType::Integer { min, max, .. }, Value::Integer(x)) => {
            let low = min.is_some_and(|m| x < m);
            let high = max.is_some_and(|m| x > m);
            (low || high).then(|| format!("{x} outside [{min:?}, {max:?}]"))
        }
        (ty, value) => Some(format!(
            "a {value:?} cannot be bound to a {:?} variable",
            ty.base_type()
        )),
    }
}

/// The parameters some set binds on `component`, in table order.
fn bound_parameters(component: &Component) -> Vec<&'static Variable> {
    let names: BTreeSet<&str> = PARAMETER_SETS
        .iter()
        .filter(|s| s.component == component.name)
        .flat_map(|s| s.values.iter().map(|(n, _)| *n))
        .collect();
    component
        .info
        .variables
        .iter()
        .filter(|v| names.contains(v.name))
        .collect()
}

/// The variables that get a connector: inputs and outputs, then the bound parameters.
fn connector_variables(component: &Component) -> Vec<&'static Variable> {
    let mut list: Vec<&Variable> = component
        .info
        .variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Input | Causality::Output))
        .collect();
    list.extend(bound_parameters(component));
    list
}

fn connector_kind(c: Causality) -> &'static str {
    match c {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::CalculatedParameter => "calculatedParameter",
        _ => "parameter",
    }
}

/// `ssc:Real unit=...`, `ssc:Integer` or `ssc:Boolean` (an FMI enumeration is accessed as an
/// Integer, and libcosim rejects `ssc:Enumeration`).
fn write_type(w: &mut Xml, ty: &VarType) -> io::Result<()> {
    match (ty.base_type(), ty) {
        (BaseType::Real, VarType::Real { unit, .. }) => {
            let attrs: Attrs = unit.iter().map(|u| ("unit", (*u).to_owned())).collect();
            empty(w, "ssc:Real", &attrs)
        }
        (BaseType::Boolean, _) => empty(w, "ssc:Boolean", &Vec::new()),
        (BaseType::String, _) => empty(w, "ssc:String", &Vec::new()),
        _ => empty(w, "ssc:Integer", &Vec::new()),
    }
}

/// The union of the components' [`ModelInfo::units`], each name once, in component order; a
/// unit that two FMUs define differently is an error (the `.ssd` has one definition per name).
fn system_units() -> Result<Vec<&'static Unit>, String> {
    let mut units: Vec<&'static Unit> = Vec::new();
    for c in COMPONENTS {
        for u in c.info.units {
            match units.iter().find(|x| x.name == u.name) {
                None => units.push(u),
                Some(x) if *x == u => {}
                Some(x) => {
                    return Err(format!(
                        "{SYSTEM}.ssd: the FMUs define unit `{}` differently ({x:?} and, in \
                         {}, {u:?})",
                        u.name, c.info.model_name
                    ));
                }
            }
        }
    }
    Ok(units)
}

/// The units of every connector, in [`system_units`] order. Call [`check`] first.
fn used_units() -> Vec<&'static Unit> {
    let used: BTreeSet<&str> = COMPONENTS
        .iter()
        .flat_map(connector_variables)
        .filter_map(|v| match v.ty {
            VarType::Real { unit, .. } => unit,
            _ => None,
        })
        .collect();
    system_units()
        .unwrap_or_default()
        .into_iter()
        .filter(|u| used.contains(u.name))
        .collect()
}

/// `SystemStructure.ssd`. Call [`check`] first.
fn system_structure_ssd() -> String {
    let info = COMPONENTS[0].info;
    let ex = info.default_experiment;
    document(|w| {
        let root: Attrs = vec![
            ("xmlns:ssd", NS_SSD.to_owned()),
            ("xmlns:ssc", NS_SSC.to_owned()),
            ("xmlns:osp", NS_OSP.to_owned()),
            ("name", SYSTEM.to_owned()),
            ("version", "1.0".to_owned()),
            ("generationTool", write::GENERATION_TOOL.to_owned()),
        ];
        element(w, "ssd:SystemStructureDescription", &root, |w| {
            let system: Attrs = vec![
                ("name", SYSTEM.to_owned()),
                (
                    "description",
                    "Two-link SCARA robot (ScaraPlant) in closed loop with its IMC/PID \
                     position controller (ScaraController)"
                        .to_owned(),
                ),
            ];
            element(w, "ssd:System", &system, |w| {
                element(w, "ssd:Elements", &Vec::new(), |w| {
                    for c in COMPONENTS {
                        write_component(w, c)?;
                    }
                    Ok(())
                })?;
                element(w, "ssd:Connections", &Vec::new(), |w| {
                    for &(se, sc, ee, ec) in CONNECTIONS {
                        let attrs: Attrs = vec![
                            ("startElement", se.to_owned()),
                            ("startConnector", sc.to_owned()),
                            ("endElement", ee.to_owned()),
                            ("endConnector", ec.to_owned()),
                        ];
                        empty(w, "ssd:Connection", &attrs)?;
                    }
                    Ok(())
                })
            })?;
            element(w, "ssd:Units", &Vec::new(), |w| {
                for u in used_units() {
                    element(w, "ssc:Unit", &vec![("name", u.name.to_owned())], |w| {
                        // SSC's BaseUnit has FMI's attributes (kg m s A K mol cd rad factor
                        // offset) with the same defaults.
                        empty(w, "ssc:BaseUnit", &write::base_unit_attrs(&u.base))
                    })?;
                }
                Ok(())
            })?;
            let experiment: Attrs = vec![
                ("startTime", write::format_f64(ex.start_time)),
                ("stopTime", write::format_f64(ex.stop_time)),
            ];
            element(w, "ssd:DefaultExperiment", &experiment, |w| {
                element(w, "ssd:Annotations", &Vec::new(), |w| {
                    let annotation: Attrs = vec![("type", "com.opensimulationplatform".into())];
                    element(w, "ssc:Annotation", &annotation, |w| {
                        element(w, "osp:Algorithm", &Vec::new(), |w| {
                            let step: Attrs =
                                vec![("baseStepSize", write::format_f64(ex.step_size))];
                            empty(w, "osp:FixedStepAlgorithm", &step)
                        })
                    })
                })
            })
        })
    })
}

fn write_component(w: &mut Xml, c: &Component) -> io::Result<()> {
    let attrs: Attrs = vec![
        ("name", c.name.to_owned()),
        ("type", FMU_TYPE.to_owned()),
        ("source", fmu_resource(c.info)),
    ];
    element(w, "ssd:Component", &attrs, |w| {
        element(w, "ssd:Connectors", &Vec::new(), |w| {
            for v in connector_variables(c) {
                let mut attrs: Attrs = vec![
                    ("name", v.name.to_owned()),
                    ("kind", connector_kind(v.causality).to_owned()),
                ];
                if !v.description.is_empty() {
                    attrs.push(("description", v.description.to_owned()));
                }
                element(w, "ssd:Connector", &attrs, |w| write_type(w, &v.ty))?;
            }
            Ok(())
        })?;
        let sets: Vec<&ParameterSet> = PARAMETER_SETS
            .iter()
            .filter(|s| s.bound && s.component == c.name)
            .collect();
        if sets.is_empty() {
            return Ok(());
        }
        element(w, "ssd:ParameterBindings", &Vec::new(), |w| {
            for set in sets {
                let attrs: Attrs = vec![
                    ("description", set.description.to_owned()),
                    ("source", ssv_resource(set)),
                ];
                empty(w, "ssd:ParameterBinding", &attrs)?;
            }
            Ok(())
        })
    })
}

/// One `.ssv`: `ssv:ParameterSet name=<set>` with the values under their variable names:
/// relative to the component for a bound set (SSP 1.0 §5.6, a binding without prefix),
/// `<component>.<variable>` for a system-level one.
fn ssv(set: &ParameterSet) -> String {
    document(|w| {
        let root: Attrs = vec![
            ("xmlns:ssv", NS_SSV.to_owned()),
            ("version", "1.0".to_owned()),
            ("name", set.name.to_owned()),
            ("generationTool", write::GENERATION_TOOL.to_owned()),
            ("description", set.description.to_owned()),
        ];
        element(w, "ssv:ParameterSet", &root, |w| {
            element(w, "ssv:Parameters", &Vec::new(), |w| {
                for &(name, value) in set.values {
                    let name = if set.bound {
                        name.to_owned()
                    } else {
                        format!("{}.{name}", set.component)
                    };
                    element(w, "ssv:Parameter", &vec![("name", name)], |w| match value {
                        Value::Integer(x) => {
                            empty(w, "ssv:Integer", &vec![("value", x.to_string())])
                        }
                    })?;
                }
                Ok(())
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_satisfy_the_description() {
        check().unwrap();
    }

    #[test]
    fn ssd_names_every_connection_and_set() {
        let ssd = system_structure_ssd();
        for &(se, sc, ee, ec) in CONNECTIONS {
            assert!(ssd.contains(&format!(
                "startElement=\"{se}\" startConnector=\"{sc}\" endElement=\"{ee}\" \
                 endConnector=\"{ec}\""
            )));
        }
        for set in PARAMETER_SETS {
            let binding = format!("source=\"resources/{}.ssv\"", set.name);
            assert_eq!(ssd.contains(&binding), set.bound, "{}", set.name);
        }
        assert!(ssd.contains("<osp:FixedStepAlgorithm baseStepSize=\"0.001\"/>"));
    }

    #[test]
    fn units_are_the_union_of_the_fmus_units() {
        let units = system_units().unwrap();
        for c in COMPONENTS {
            for u in c.info.units {
                assert_eq!(units.iter().filter(|x| x.name == u.name).count(), 1);
            }
        }
        assert_eq!(units[0].name, plant::PLANT.units[0].name);
        let ssd = system_structure_ssd();
        assert!(ssd.contains(r#"<ssc:BaseUnit s="-1" rad="1"/>"#));
        for u in used_units() {
            assert!(ssd.contains(&format!("<ssc:Unit name=\"{}\">", u.name)));
        }
    }

    #[test]
    fn missing_variable_is_named() {
        let c = component("controller").unwrap();
        let e = variable(c, "no_such_parameter").unwrap_err();
        assert!(e.contains("`no_such_parameter`"), "{e}");
    }

    #[test]
    fn ranges_are_checked() {
        let ty = VarType::Integer {
            start: Some(0),
            min: Some(0),
            max: Some(1),
        };
        assert!(out_of_range(&ty, Value::Integer(1)).is_none());
        assert!(out_of_range(&ty, Value::Integer(2)).is_some());
        let real = VarType::Real {
            start: Some(0.0),
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            min_exclusive: false,
        };
        assert!(out_of_range(&real, Value::Integer(1)).is_some());
    }
}
