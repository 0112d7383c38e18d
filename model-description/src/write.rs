//! Renders a [`ModelInfo`] as an FMI 2.0 Co-Simulation `modelDescription.xml`, and checks a
//! [`ModelInfo`] against the rules the XML must satisfy.
//!
//! The rules come from the FMI 2.0.4 standard (§2.2: the `<CoSimulation>` flags, root
//! attributes, element order, units, the legal causality/variability/initial/start
//! combinations, `<ModelStructure>`), from what FMPy's `validate_fmu` checks, and from what the
//! `fmi` crate's parser, `fmi-schema` 0.8, rejects (unknown attributes and children). The output is deterministic: no `generationDateAndTime`, fixed attribute order,
//! and every `f64` in its shortest round-trip form.

use std::collections::HashSet;
use std::io;

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};

use crate::{
    BaseType, BaseUnit, Causality, Dependencies, DisplayUnit, EnumType, Initial, LOG_CATEGORIES,
    ModelInfo, Unit, VarType, Variability, Variable, capabilities,
};

/// The values `dependenciesKind` may take in `<Outputs>` (FMI 2.0.4 §2.2.8; all but
/// `dependent` only for Real unknowns).
const DEPENDENCIES_KINDS: &[&str] = &["dependent", "constant", "fixed", "tunable", "discrete"];

/// The values `dependenciesKind` may take in `<InitialUnknowns>` (FMI 2.0.4 §2.2.8: `fixed`,
/// `tunable` and `discrete` are "not for InitialUnknowns for Initialization Mode"; `constant`
/// only for Real unknowns).
const INITIAL_DEPENDENCIES_KINDS: &[&str] = &["dependent", "constant"];

/// Renders the complete `modelDescription.xml` of a Co-Simulation FMU, with `<ModelExchange>`
/// too when [`ModelInfo::model_exchange`] says so.
///
/// Call [`check`] first: the writer does not judge the table, it only renders it.
///
/// # Panics
///
/// If a [`Dependencies::On`] names a value reference that no variable has ([`check`] reports
/// this).
pub fn model_description_xml(info: &ModelInfo, generation_tool: &str) -> String {
    document(|w| write_document(w, info, generation_tool))
}

/// An XML document: the UTF-8 declaration, what `body` writes (indented by two spaces), and a
/// final newline. Also used by the xtask for the SSP files.
pub fn document(body: impl FnOnce(&mut Xml) -> io::Result<()>) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|()| body(&mut w))
        .expect("writing XML into a Vec<u8> cannot fail");
    let mut xml = String::from_utf8(w.into_inner()).expect("the XML is built from &str");
    xml.push('\n');
    xml
}

/// Formats an `f64` for an `xs:double` attribute so that parsing it gives back the same bits.
///
/// Rust's `Debug` form is the shortest string that round-trips, with an exponent for very small
/// or large magnitudes (`1e-9`, `1e16`, both valid `xs:double`); a trailing `.0` is dropped. The
/// non-finite values get their XSD spellings ([`check`] rejects them in the tables).
pub fn format_f64(x: f64) -> String {
    if x.is_nan() {
        return "NaN".to_owned();
    }
    if x.is_infinite() {
        return if x > 0.0 { "INF" } else { "-INF" }.to_owned();
    }
    let s = format!("{x:?}");
    match s.strip_suffix(".0") {
        Some(short) => short.to_owned(),
        None => s,
    }
}

/// The XML spelling of a causality.
pub const fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// The XML spelling of a variability.
pub const fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// The XML spelling of an `initial` value.
pub const fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// The units of [`ModelInfo::units`] that some variable of `info` uses, in that order.
pub fn used_units(info: &ModelInfo) -> Vec<&'static Unit> {
    let used: HashSet<&str> = info
        .variables
        .iter()
        .filter_map(|v| match v.ty {
            VarType::Real { unit, .. } => unit,
            _ => None,
        })
        .collect();
    info.units
        .iter()
        .filter(|u| used.contains(u.name))
        .collect()
}

/// The attributes of `<BaseUnit>` in XSD order (`kg m s A K mol cd rad factor offset`):
/// the non-zero exponents, `factor` unless 1 and `offset` unless 0 (the FMI defaults). The
/// xtask's SSP writer uses it for `ssc:BaseUnit`, which has the same attributes.
pub fn base_unit_attrs(base: &BaseUnit) -> Attrs {
    let mut attrs: Attrs = base
        .exponents()
        .into_iter()
        .filter(|&(_, exp)| exp != 0)
        .map(|(k, exp)| (k, exp.to_string()))
        .collect();
    if base.factor != 1.0 {
        attrs.push(("factor", format_f64(base.factor)));
    }
    if base.offset != 0.0 {
        attrs.push(("offset", format_f64(base.offset)));
    }
    attrs
}

/// The attributes of `<DisplayUnit>`: `name`, `factor` (always) and `offset` unless 0.
pub fn display_unit_attrs(d: &DisplayUnit) -> Attrs {
    let mut attrs = vec![
        ("name", d.name.to_owned()),
        ("factor", format_f64(d.factor)),
    ];
    if d.offset != 0.0 {
        attrs.push(("offset", format_f64(d.offset)));
    }
    attrs
}

/// Attributes of an element, in the order written.
pub type Attrs = Vec<(&'static str, String)>;
/// The XML writer of this module (and of the xtask's SSP writer).
pub type Xml = Writer<Vec<u8>>;

pub(crate) fn bool_str(b: bool) -> String {
    if b { "true" } else { "false" }.to_owned()
}

/// Writes `<name attrs/>`.
pub fn empty(w: &mut Xml, name: &str, attrs: &Attrs) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_empty()?;
    Ok(())
}

/// Writes `<name attrs>`, what `inner` writes, `</name>`.
pub fn element(
    w: &mut Xml,
    name: &str,
    attrs: &Attrs,
    inner: impl FnOnce(&mut Xml) -> io::Result<()>,
) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_inner_content(inner)?;
    Ok(())
}

/// The document of [`model_description_xml`]; `generation_tool` is the root's
/// `generationTool` attribute.
fn write_document(w: &mut Xml, info: &ModelInfo, generation_tool: &str) -> io::Result<()> {
    // §10: no generationDateAndTime (reproducible bytes); flat names; CS needs no event
    // indicators but FMPy and fmi-schema both accept the explicit 0.
    let mut root: Attrs = vec![
        ("fmiVersion", "2.0".to_owned()),
        ("modelName", info.model_name.to_owned()),
        ("guid", info.guid.to_owned()),
    ];
    if !info.description.is_empty() {
        root.push(("description", info.description.to_owned()));
    }
    if !info.version.is_empty() {
        root.push(("version", info.version.to_owned()));
    }
    root.push(("generationTool", generation_tool.to_owned()));
    root.push(("variableNamingConvention", "flat".to_owned()));
    root.push(("numberOfEventIndicators", "0".to_owned()));

    // Children in XSD order (§10): ModelExchange, CoSimulation, UnitDefinitions, TypeDefinitions,
    // LogCategories, DefaultExperiment, ModelVariables, ModelStructure.
    element(w, "fmiModelDescription", &root, |w| {
        if info.model_exchange {
            write_model_exchange(w, info)?;
        }
        write_co_simulation(w, info)?;
        write_unit_definitions(w, info)?;
        write_type_definitions(w, info)?;
        write_log_categories(w)?;
        write_default_experiment(w, info)?;
        write_model_variables(w, info)?;
        write_model_structure(w, info)
    })
}

fn write_co_simulation(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    use capabilities::*;
    // §1 and §11: every flag written out, spelled as the standard (`canRunAsynchronuously`);
    // never `canHandleMultipleSetPerTimeInstant`, which fmi-schema rejects.
    let mut attrs: Attrs = vec![
        ("modelIdentifier", info.model_identifier.to_owned()),
        (
            "canHandleVariableCommunicationStepSize",
            bool_str(CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE),
        ),
        ("canInterpolateInputs", bool_str(CAN_INTERPOLATE_INPUTS)),
        (
            "maxOutputDerivativeOrder",
            MAX_OUTPUT_DERIVATIVE_ORDER.to_string(),
        ),
        ("canRunAsynchronuously", bool_str(CAN_RUN_ASYNCHRONUOUSLY)),
    ];
    attrs.extend(shared_capabilities());
    empty(w, "CoSimulation", &attrs)
}

/// `<ModelExchange>` (FMI 2.0 §3.3): the same `modelIdentifier` (one binary serves both
/// interfaces), the flags the export layer implements; no event indicators (time events only).
fn write_model_exchange(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    use capabilities::*;
    let mut attrs: Attrs = vec![
        ("modelIdentifier", info.model_identifier.to_owned()),
        (
            "completedIntegratorStepNotNeeded",
            bool_str(COMPLETED_INTEGRATOR_STEP_NOT_NEEDED),
        ),
    ];
    attrs.extend(shared_capabilities());
    empty(w, "ModelExchange", &attrs)
}

/// The capability flags `<ModelExchange>` and `<CoSimulation>` share (§3.3, §4.3.1), in the
/// XSD's order, which is the last part of both elements.
fn shared_capabilities() -> Attrs {
    use capabilities::*;
    vec![
        (
            "canBeInstantiatedOnlyOncePerProcess",
            bool_str(CAN_BE_INSTANTIATED_ONLY_ONCE_PER_PROCESS),
        ),
        (
            "canNotUseMemoryManagementFunctions",
            bool_str(CAN_NOT_USE_MEMORY_MANAGEMENT_FUNCTIONS),
        ),
        ("canGetAndSetFMUstate", bool_str(CAN_GET_AND_SET_FMU_STATE)),
        ("canSerializeFMUstate", bool_str(CAN_SERIALIZE_FMU_STATE)),
        (
            "providesDirectionalDerivative",
            bool_str(PROVIDES_DIRECTIONAL_DERIVATIVE),
        ),
    ]
}

pub(crate) fn write_unit_definitions(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    // §10: define every unit and display unit used, and only those.
    let units = used_units(info);
    if units.is_empty() {
        return Ok(());
    }
    element(w, "UnitDefinitions", &vec![], |w| {
        for unit in units {
            element(w, "Unit", &vec![("name", unit.name.to_owned())], |w| {
                empty(w, "BaseUnit", &base_unit_attrs(&unit.base))?;
                for d in unit.display_units {
                    empty(w, "DisplayUnit", &display_unit_attrs(d))?;
                }
                Ok(())
            })?;
        }
        Ok(())
    })
}

fn write_type_definitions(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    // §10: an Enumeration variable needs a SimpleType; omit the element when there are none.
    if info.enum_types.is_empty() {
        return Ok(());
    }
    element(w, "TypeDefinitions", &vec![], |w| {
        for ty in info.enum_types {
            let mut attrs = vec![("name", ty.name.to_owned())];
            if !ty.description.is_empty() {
                attrs.push(("description", ty.description.to_owned()));
            }
            element(w, "SimpleType", &attrs, |w| {
                element(w, "Enumeration", &vec![], |w| {
                    for item in ty.items {
                        let mut attrs = vec![
                            ("name", item.name.to_owned()),
                            ("value", item.value.to_string()),
                        ];
                        if !item.description.is_empty() {
                            attrs.push(("description", item.description.to_owned()));
                        }
                        empty(w, "Item", &attrs)?;
                    }
                    Ok(())
                })
            })?;
        }
        Ok(())
    })
}

fn write_log_categories(w: &mut Xml) -> io::Result<()> {
    // §4: declare every category the FMUs log under.
    element(w, "LogCategories", &vec![], |w| {
        for &(name, description) in LOG_CATEGORIES {
            let attrs = vec![
                ("name", name.to_owned()),
                ("description", description.to_owned()),
            ];
            empty(w, "Category", &attrs)?;
        }
        Ok(())
    })
}

pub(crate) fn write_default_experiment(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    let e = &info.default_experiment;
    let attrs = vec![
        ("startTime", format_f64(e.start_time)),
        ("stopTime", format_f64(e.stop_time)),
        ("stepSize", format_f64(e.step_size)),
    ];
    empty(w, "DefaultExperiment", &attrs)
}

fn write_model_variables(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    element(w, "ModelVariables", &vec![], |w| {
        for v in info.variables {
            // `derivative` names the state by its 1-based index (§2.2.7).
            let state = v.derivative.map(|vr| {
                info.index_of(vr).unwrap_or_else(|| {
                    panic!("{}: no state has value reference {vr}", info.model_name)
                })
            });
            write_scalar_variable(w, v, state)?;
        }
        Ok(())
    })
}

fn write_scalar_variable(w: &mut Xml, v: &Variable, state: Option<usize>) -> io::Result<()> {
    // §10: causality, variability (continuous is the default, so always written) and initial
    // are explicit. §11: no other attribute and no <Annotations> child.
    let mut attrs = vec![
        ("name", v.name.to_owned()),
        ("valueReference", v.value_reference.to_string()),
    ];
    if !v.description.is_empty() {
        attrs.push(("description", v.description.to_owned()));
    }
    attrs.push(("causality", causality_name(v.causality).to_owned()));
    attrs.push(("variability", variability_name(v.variability).to_owned()));
    if let Some(initial) = v.initial {
        attrs.push(("initial", initial_name(initial).to_owned()));
    }
    element(w, "ScalarVariable", &attrs, |w| {
        // Attributes in XSD declaration order.
        let mut a: Attrs = Vec::new();
        let tag = match v.ty {
            // An exclusive `min` is still written as `min` (FMI 2.0 has no strict bound).
            VarType::Real {
                start,
                unit,
                display_unit,
                min,
                max,
                ..
            } => {
                a.extend(unit.map(|u| ("unit", u.to_owned())));
                a.extend(display_unit.map(|u| ("displayUnit", u.to_owned())));
                a.extend(min.map(|x| ("min", format_f64(x))));
                a.extend(max.map(|x| ("max", format_f64(x))));
                a.extend(start.map(|x| ("start", format_f64(x))));
                a.extend(state.map(|i| ("derivative", i.to_string())));
                "Real"
            }
            VarType::Integer { start, min, max } => {
                a.extend(min.map(|x| ("min", x.to_string())));
                a.extend(max.map(|x| ("max", x.to_string())));
                a.extend(start.map(|x| ("start", x.to_string())));
                "Integer"
            }
            VarType::Boolean { start } => {
                a.extend(start.map(|x| ("start", bool_str(x))));
                "Boolean"
            }
            VarType::Enumeration {
                declared_type,
                start,
            } => {
                a.push(("declaredType", declared_type.to_owned()));
                a.extend(start.map(|x| ("start", x.to_string())));
                "Enumeration"
            }
        };
        empty(w, tag, &a)
    })
}

fn write_model_structure(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    // §10: <Outputs> lists exactly the outputs, in order, by 1-based ScalarVariable index.
    // `dependencies=""` means no feedthrough; no attribute would mean "all knowns".
    let outputs: Vec<Attrs> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| unknown_attrs(info, i, v.dependencies))
        .collect();

    // §3.3 / §2.2.8: <Derivatives> lists every state derivative (in the order that defines
    // the state vector), each with the states and inputs it depends on.
    let derivatives: Vec<Attrs> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.derivative.is_some())
        .map(|(i, v)| unknown_attrs(info, i, v.dependencies))
        .collect();

    // §10: <InitialUnknowns> lists exactly the approx/calculated outputs and the
    // calculatedParameters, and with Model Exchange the calculated state derivatives (the
    // states here are outputs), sorted by index, each with the knowns it depends on in
    // Initialization Mode, and is omitted when empty (the XSD forbids an empty element).
    let initial_unknowns: Vec<Attrs> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| is_initial_unknown(info, v))
        .map(|(i, v)| unknown_attrs(info, i, v.initial_dependencies))
        .collect();

    let write_list = |w: &mut Xml, name: &str, list: &[Attrs]| -> io::Result<()> {
        if list.is_empty() {
            return Ok(());
        }
        element(w, name, &vec![], |w| {
            for attrs in list {
                empty(w, "Unknown", attrs)?;
            }
            Ok(())
        })
    };
    if outputs.is_empty() && derivatives.is_empty() && initial_unknowns.is_empty() {
        return empty(w, "ModelStructure", &vec![]);
    }
    element(w, "ModelStructure", &vec![], |w| {
        write_list(w, "Outputs", &outputs)?;
        write_list(w, "Derivatives", &derivatives)?;
        write_list(w, "InitialUnknowns", &initial_unknowns)
    })
}

/// The attributes of the `<Unknown>` of the variable at position `i` (index `i + 1`) with the
/// dependencies `deps`: `index`, then `dependencies` (the knowns' 1-based indices, sorted;
/// `""` for [`Dependencies::None`]) and `dependenciesKind` (one per known), both left out for
/// [`Dependencies::NotListed`] (which FMI reads as "depends on all knowns": [`check`] refuses
/// it for a listed unknown).
fn unknown_attrs(info: &ModelInfo, i: usize, deps: Dependencies) -> Attrs {
    let mut attrs = vec![("index", (i + 1).to_string())];
    match deps {
        Dependencies::NotListed => {}
        Dependencies::None => attrs.push(("dependencies", String::new())),
        Dependencies::On(vrs, kind) => {
            // One kind for all, so sorting the indices keeps the two lists aligned.
            let mut deps: Vec<usize> = vrs
                .iter()
                .map(|&vr| {
                    info.index_of(vr).unwrap_or_else(|| {
                        panic!("{}: no variable has value reference {vr}", info.model_name)
                    })
                })
                .collect();
            deps.sort_unstable();
            let deps: Vec<String> = deps.iter().map(usize::to_string).collect();
            attrs.push(("dependencies", deps.join(" ")));
            attrs.push(("dependenciesKind", vec![kind; vrs.len()].join(" ")));
        }
    }
    attrs
}

/// True if `v` (a variable of `info`) belongs in `<InitialUnknowns>` (§10): an
/// approx/calculated output, a calculated parameter, and with Model Exchange an
/// approx/calculated continuous state or state derivative.
pub fn is_initial_unknown(info: &ModelInfo, v: &Variable) -> bool {
    let state = info.model_exchange && info.states().any(|s| s == v.value_reference);
    if v.derivative.is_some() || state {
        return matches!(v.initial, Some(Initial::Approx | Initial::Calculated));
    }
    match v.causality {
        Causality::Output => matches!(v.initial, Some(Initial::Approx | Initial::Calculated)),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

/// Whether a combination needs a start value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Start {
    Required,
    Forbidden,
}

/// The legal combinations of docs/design/fmi2-export.md §10 (after FMPy `validation.py` and fmi-rs
/// `validation.rs`): the `initial` values allowed for a causality and variability, or `None` if
/// the pair itself is illegal. An empty list means `initial` must not be written.
fn allowed_initials(c: Causality, v: Variability) -> Option<&'static [Initial]> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    Some(match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => &[I::Exact],
        (C::CalculatedParameter, V::Fixed | V::Tunable) => &[I::Calculated, I::Approx],
        (C::Input, V::Discrete | V::Continuous) => &[],
        (C::Output, V::Constant) => &[I::Exact],
        (C::Output, V::Discrete | V::Continuous) => &[I::Calculated, I::Exact, I::Approx],
        (C::Local, V::Constant) => &[I::Exact],
        (C::Local, V::Fixed | V::Tunable) => &[I::Calculated, I::Approx],
        (C::Local, V::Discrete | V::Continuous) => &[I::Calculated, I::Exact, I::Approx],
        (C::Independent, V::Continuous) => &[],
        _ => return None,
    })
}

fn has_start(ty: &VarType) -> bool {
    match *ty {
        VarType::Real { start, .. } => start.is_some(),
        VarType::Integer { start, .. } | VarType::Enumeration { start, .. } => start.is_some(),
        VarType::Boolean { start } => start.is_some(),
    }
}

fn names<T: Copy>(list: &[T], name: impl Fn(T) -> &'static str) -> String {
    list.iter().map(|&x| name(x)).collect::<Vec<_>>().join(", ")
}

/// Checks `info` against the rules of docs/design/fmi2-export.md §10 that the XML must satisfy (those FMPy's
/// `validate_fmu` and `fmi-schema` enforce, and some more). Returns every violation found.
///
/// Checked: the causality/variability/initial/start table; `initial` explicit where allowed;
/// unique, non-empty names without CR/LF/TAB; unique value references per base type;
/// Real-only `continuous`; units defined in [`ModelInfo::units`], display units belonging to
/// the unit; unit definitions consistent (unique names, display-unit names unique within
/// their unit, every factor finite and non-zero, every offset finite);
/// finite reals, `min <= max`, start within bounds; enumeration types declared, with unique
/// items, starts among the items; the dependencies of `<ModelStructure>`
/// ([`Dependencies`]): declared for every output and every initial unknown and only for
/// those, on existing knowns of the list (inputs for `<Outputs>`; inputs and
/// `initial = "exact"` variables for `<InitialUnknowns>`; the independent variable for
/// both), each once, with a kind the list allows; a C-identifier `modelIdentifier`; a sane
/// default experiment.
pub fn check(info: &ModelInfo) -> Result<(), Vec<String>> {
    let mut errors = Vec::new();
    check_model(info, &mut errors);
    let mut seen_names = HashSet::new();
    let mut seen_vrs: Vec<(u32, BaseType, &str)> = Vec::new();
    for v in info.variables {
        let mut err =
            |msg: String| errors.push(format!("{}: variable `{}`: {msg}", info.model_name, v.name));
        if v.name.is_empty() {
            err("empty name".to_owned());
        }
        if v.name.contains(['\r', '\n', '\t']) {
            err("flat names must not contain CR, LF or TAB".to_owned());
        }
        if !seen_names.insert(v.name) {
            err("duplicate name".to_owned());
        }
        let base = v.ty.base_type();
        if let Some(&(_, _, other)) = seen_vrs
            .iter()
            .find(|&&(vr, b, _)| vr == v.value_reference && b == base)
        {
            err(format!(
                "value reference {} of base type {base:?} is also used by `{other}`",
                v.value_reference
            ));
        }
        seen_vrs.push((v.value_reference, base, v.name));
        for msg in check_variable(info, v) {
            err(msg);
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

fn check_model(info: &ModelInfo, errors: &mut Vec<String>) {
    let mut err = |msg: String| errors.push(format!("{}: {msg}", info.model_name));
    if info.model_name.is_empty() {
        err("empty modelName".to_owned());
    }
    if info.guid.is_empty() {
        err("empty GUID".to_owned());
    }
    let id = info.model_identifier;
    let c_identifier = id
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !c_identifier {
        err(format!("modelIdentifier `{id}` is not a C identifier"));
    }
    let e = &info.default_experiment;
    if !(e.start_time.is_finite() && e.stop_time.is_finite() && e.step_size.is_finite()) {
        err("DefaultExperiment values must be finite".to_owned());
    } else if e.stop_time <= e.start_time || e.step_size <= 0.0 {
        err(format!(
            "DefaultExperiment needs startTime < stopTime and stepSize > 0 (got {}, {}, {})",
            e.start_time, e.stop_time, e.step_size
        ));
    }
    check_units(info, &mut err);
    let mut type_names = HashSet::new();
    for ty in info.enum_types {
        if !type_names.insert(ty.name) {
            err(format!("duplicate type definition `{}`", ty.name));
        }
        check_enum_type(ty, &mut err);
    }
    if info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Independent)
        .count()
        > 1
    {
        err("more than one independent variable".to_owned());
    }
}

/// The unit definitions of `info` are consistent: non-empty, unique names; display-unit
/// names unique within their unit; every factor finite and non-zero, every offset finite.
fn check_units(info: &ModelInfo, err: &mut impl FnMut(String)) {
    let mut unit_names = HashSet::new();
    for unit in info.units {
        let u = unit.name;
        if u.is_empty() {
            err("a unit has an empty name".to_owned());
        }
        if !unit_names.insert(u) {
            err(format!("duplicate unit `{u}`"));
        }
        let BaseUnit { factor, offset, .. } = unit.base;
        if !(factor.is_finite() && factor != 0.0) {
            err(format!(
                "unit `{u}`: BaseUnit factor {factor} must be finite and non-zero"
            ));
        }
        if !offset.is_finite() {
            err(format!(
                "unit `{u}`: BaseUnit offset {offset} must be finite"
            ));
        }
        let mut display_names = HashSet::new();
        for d in unit.display_units {
            let name = d.name;
            if name.is_empty() {
                err(format!("unit `{u}`: a display unit has an empty name"));
            }
            if !display_names.insert(name) {
                err(format!("unit `{u}`: duplicate display unit `{name}`"));
            }
            if !(d.factor.is_finite() && d.factor != 0.0) {
                err(format!(
                    "unit `{u}`: display unit `{name}`: factor {} must be finite and non-zero",
                    d.factor
                ));
            }
            if !d.offset.is_finite() {
                err(format!(
                    "unit `{u}`: display unit `{name}`: offset {} must be finite",
                    d.offset
                ));
            }
        }
    }
}

fn check_enum_type(ty: &EnumType, err: &mut impl FnMut(String)) {
    if ty.items.is_empty() {
        err(format!("enumeration `{}` has no items", ty.name));
    }
    let mut item_names = HashSet::new();
    let mut values = HashSet::new();
    for item in ty.items {
        if !item_names.insert(item.name) {
            err(format!(
                "enumeration `{}`: duplicate item name `{}`",
                ty.name, item.name
            ));
        }
        if !values.insert(item.value) {
            err(format!(
                "enumeration `{}`: duplicate item value {}",
                ty.name, item.value
            ));
        }
    }
}

fn check_variable(info: &ModelInfo, v: &Variable) -> Vec<String> {
    let mut errors = Vec::new();
    let c = causality_name(v.causality);
    let var = variability_name(v.variability);

    // Real-only continuous (§10).
    if v.variability == Variability::Continuous && v.ty.base_type() != BaseType::Real {
        errors.push("only Real variables can be continuous".to_owned());
    }

    // The combinations table (§10).
    let start_rule = match allowed_initials(v.causality, v.variability) {
        None => {
            errors.push(format!(
                "illegal combination causality={c}, variability={var}"
            ));
            None
        }
        Some([]) => match v.initial {
            Some(i) => {
                errors.push(format!(
                    "initial={} is not allowed for causality={c}",
                    initial_name(i)
                ));
                None
            }
            None if v.causality == Causality::Input => Some(Start::Required),
            None => Some(Start::Forbidden),
        },
        Some(allowed) => match v.initial {
            None => {
                errors.push(format!(
                    "initial must be written explicitly for causality={c}, variability={var} \
                     (one of: {})",
                    names(allowed, initial_name)
                ));
                None
            }
            Some(i) if !allowed.contains(&i) => {
                errors.push(format!(
                    "initial={} is not allowed for causality={c}, variability={var} (one of: {})",
                    initial_name(i),
                    names(allowed, initial_name)
                ));
                None
            }
            Some(Initial::Calculated) => Some(Start::Forbidden),
            Some(_) => Some(Start::Required),
        },
    };
    match (start_rule, has_start(&v.ty)) {
        (Some(Start::Required), false) => errors.push(format!(
            "a start value is required for causality={c}, variability={var}, initial={}",
            v.initial.map_or("(none)", initial_name)
        )),
        (Some(Start::Forbidden), true) => errors.push(format!(
            "a start value is not allowed for causality={c}, initial={}",
            v.initial.map_or("(none)", initial_name)
        )),
        _ => {}
    }

    // Types, units, bounds.
    match v.ty {
        VarType::Real {
            start,
            unit,
            display_unit,
            min,
            max,
            min_exclusive,
        } => {
            for (what, x) in [("start", start), ("min", min), ("max", max)] {
                if x.is_some_and(|x| !x.is_finite()) {
                    errors.push(format!("{what} must be finite"));
                }
            }
            check_bounds(start, min, max, &mut errors);
            if min_exclusive {
                match min {
                    None => errors.push("min_exclusive without a min".into()),
                    Some(m) if start.is_some_and(|s| s <= m) => {
                        errors.push(format!("start must be > min = {m:?} (min_exclusive)"));
                    }
                    Some(_) => {}
                }
            }
            match (unit, display_unit) {
                (None, Some(d)) => errors.push(format!("displayUnit `{d}` without a unit")),
                (Some(u), d) => match info.unit(u) {
                    None => errors.push(format!(
                        "unit `{u}` is not defined in the model's units (ModelInfo::units)"
                    )),
                    Some(unit) => {
                        if let Some(d) = d
                            && unit.display_unit(d).is_none()
                        {
                            errors
                                .push(format!("displayUnit `{d}` is not a display unit of `{u}`"));
                        }
                    }
                },
                (None, None) => {}
            }
        }
        VarType::Integer { start, min, max } => check_bounds(start, min, max, &mut errors),
        VarType::Boolean { .. } => {}
        VarType::Enumeration {
            declared_type,
            start,
        } => match info.enum_type(declared_type) {
            None => errors.push(format!("declaredType `{declared_type}` is not defined")),
            Some(ty) => {
                if let Some(s) = start
                    && !ty.contains(s)
                {
                    errors.push(format!("start {s} is not an item of `{declared_type}`"));
                }
            }
        },
    }

    // A state derivative (Model Exchange, §2.2.7): of an existing continuous Real state, in an
    // FMU that declares <ModelExchange>, itself a continuous Real.
    if let Some(state) = v.derivative {
        if !info.model_exchange {
            errors.push("a state derivative needs model_exchange".to_owned());
        }
        if v.ty.base_type() != BaseType::Real || v.variability != Variability::Continuous {
            errors.push("a state derivative must be a continuous Real".to_owned());
        }
        match info.variables.iter().find(|x| x.value_reference == state) {
            None => errors.push(format!("derivative of unknown value reference {state}")),
            Some(x)
                if x.ty.base_type() != BaseType::Real
                    || x.variability != Variability::Continuous =>
            {
                errors.push(format!(
                    "derivative of `{}`, which is not a continuous Real",
                    x.name
                ));
            }
            Some(_) => {}
        }
        if info
            .variables
            .iter()
            .filter(|x| x.derivative == Some(state))
            .count()
            > 1
        {
            errors.push(format!(
                "value reference {state} has more than one derivative"
            ));
        }
    }

    // The dependencies of <ModelStructure> (§10).
    for list in [List::Outputs, List::Derivatives, List::InitialUnknowns] {
        check_dependencies(info, v, list, &mut errors);
    }
    errors
}

/// One of the lists of `<ModelStructure>` a variable's [`Dependencies`] are written to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum List {
    Outputs,
    Derivatives,
    InitialUnknowns,
}

/// The dependencies of `v` for `list`: declared exactly when `v` is listed there, and then
/// on knowns of that list (FMI 2.0.4 §2.2.8, see [`Dependencies`]), each once, with a kind
/// the list allows.
fn check_dependencies(info: &ModelInfo, v: &Variable, list: List, errors: &mut Vec<String>) {
    let (deps, listed, what) = match list {
        // A derivative's `dependencies` are its <Derivatives> entry (and it is no output).
        List::Outputs if v.derivative.is_some() => {
            if v.causality == Causality::Output {
                errors.push("a state derivative cannot also be an output".to_owned());
            }
            return;
        }
        List::Outputs => (
            v.dependencies,
            v.causality == Causality::Output,
            "dependencies",
        ),
        List::Derivatives if v.derivative.is_none() => return,
        List::Derivatives => (v.dependencies, true, "derivative dependencies"),
        List::InitialUnknowns => (
            v.initial_dependencies,
            is_initial_unknown(info, v),
            "initial dependencies",
        ),
    };
    let (vrs, kind) = match (listed, deps) {
        (false, Dependencies::NotListed) => return,
        (false, _) => {
            errors.push(match list {
                List::Outputs | List::Derivatives => {
                    "only outputs and state derivatives can have dependencies".to_owned()
                }
                List::InitialUnknowns => "only initial unknowns (outputs with initial=approx \
                                          or calculated, calculated parameters) can have \
                                          initial dependencies"
                    .to_owned(),
            });
            return;
        }
        (true, Dependencies::NotListed) => {
            errors.push(format!(
                "{what} not declared: without a `dependencies` attribute FMI 2.0 assumes the \
                 unknown depends on every known (use Dependencies::None or Dependencies::On)"
            ));
            return;
        }
        (true, Dependencies::None) => return,
        (true, Dependencies::On(vrs, kind)) => (vrs, kind),
    };
    if vrs.is_empty() {
        errors.push(format!(
            "{what}: Dependencies::On with no value references: use Dependencies::None"
        ));
    }
    let kinds = match list {
        List::Outputs | List::Derivatives => DEPENDENCIES_KINDS,
        List::InitialUnknowns => INITIAL_DEPENDENCIES_KINDS,
    };
    if !kinds.contains(&kind) {
        errors.push(format!(
            "{what}: dependenciesKind `{kind}` is not one of {}",
            kinds.join(", ")
        ));
    } else if kind != "dependent" && v.ty.base_type() != BaseType::Real {
        errors.push(format!(
            "{what}: dependenciesKind `{kind}` is only for Real unknowns"
        ));
    }
    let mut seen = HashSet::new();
    for &vr in vrs {
        if !seen.insert(vr) {
            errors.push(format!(
                "{what}: dependency on value reference {vr} listed twice"
            ));
        }
        let matches: Vec<&Variable> = info
            .variables
            .iter()
            .filter(|x| x.value_reference == vr)
            .collect();
        let dep = match matches.as_slice() {
            [] => {
                errors.push(format!(
                    "{what}: dependency on unknown value reference {vr}"
                ));
                continue;
            }
            [dep] => dep,
            _ => {
                errors.push(format!(
                    "{what}: dependency on value reference {vr} is ambiguous (several base \
                     types use it)"
                ));
                continue;
            }
        };
        let known = match list {
            List::Outputs => matches!(dep.causality, Causality::Input | Causality::Independent),
            // §2.2.8 (Model Exchange): the knowns of a derivative are the inputs, the
            // continuous states and the independent variable.
            List::Derivatives => {
                matches!(dep.causality, Causality::Input | Causality::Independent)
                    || info.states().any(|s| s == dep.value_reference)
            }
            List::InitialUnknowns => {
                matches!(dep.causality, Causality::Input | Causality::Independent)
                    || dep.initial == Some(Initial::Exact)
            }
        };
        if !known {
            errors.push(match list {
                List::Outputs => format!(
                    "depends on `{}`, which is not an input or the independent variable",
                    dep.name
                ),
                List::Derivatives => format!(
                    "derivative dependencies: depends on `{}`, which is not an input, a \
                     continuous state or the independent variable",
                    dep.name
                ),
                List::InitialUnknowns => format!(
                    "initial dependencies: depends on `{}`, which is not an input, a variable \
                     with initial=exact or the independent variable",
                    dep.name
                ),
            });
        }
    }
}

fn check_bounds<T: PartialOrd + std::fmt::Display + Copy>(
    start: Option<T>,
    min: Option<T>,
    max: Option<T>,
    errors: &mut Vec<String>,
) {
    if let (Some(lo), Some(hi)) = (min, max)
        && lo > hi
    {
        errors.push(format!("min {lo} > max {hi}"));
    }
    if let Some(s) = start {
        if let Some(lo) = min
            && s < lo
        {
            errors.push(format!("start {s} < min {lo}"));
        }
        if let Some(hi) = max
            && s > hi
        {
            errors.push(format!("start {s} > max {hi}"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_round_trips_in_xsd_form() {
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (1e-9, "1e-9"),
            (0.001, "0.001"),
            (0.0025, "0.0025"),
            (57.295_779_513_082_32, "57.29577951308232"),
            (1e16, "1e16"),
            (f64::INFINITY, "INF"),
        ];
        for (x, s) in cases {
            assert_eq!(format_f64(x), s);
        }
        for x in [0.1, 1.0 / 3.0, 5e-324, f64::MAX, -2.5e-300, 123_456_789.123] {
            assert_eq!(format_f64(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn combination_table() {
        use Causality as C;
        use Variability as V;
        assert!(allowed_initials(C::Parameter, V::Continuous).is_none());
        assert!(allowed_initials(C::Output, V::Fixed).is_none());
        assert!(allowed_initials(C::Independent, V::Discrete).is_none());
        assert_eq!(allowed_initials(C::Input, V::Continuous), Some(&[][..]));
        assert_eq!(
            allowed_initials(C::Local, V::Tunable),
            Some(&[Initial::Calculated, Initial::Approx][..])
        );
    }
}
