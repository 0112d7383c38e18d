//! Structural facts of an FMI 3.0 `modelDescription.xml`, checked against the FMI 3.0.2
//! standard (§2.4) and against the FMI 2.0 XML of the same table, never against the writer's
//! own helpers: shared by `model-description/tests/fmi3.rs` (the toy model) and
//! `fmu-registry/tests/fresh.rs` (every registered FMU, `#[path]`).
//!
//! The rules are written out here from the standard's text: the element and attribute names
//! of the XSD (`schema/fmi3*.xsd` of modelica/fmi-standard v3.0.2), the table of `initial`
//! (`table-definition-initial`), the start-value rules, and the lists and knowns of
//! `<ModelStructure>` (§2.4.8).

use std::collections::{BTreeMap, HashMap, HashSet};

use model_description::ModelInfo;
use quick_xml::{Reader, XmlVersion, events::Event};

/// One element of the document: its name, its parent's name and its attributes.
#[derive(Debug, Clone)]
pub(crate) struct Elem {
    pub(crate) name: String,
    pub(crate) parent: String,
    pub(crate) attrs: BTreeMap<String, String>,
}

impl Elem {
    pub(crate) fn get(&self, key: &str) -> Option<&str> {
        self.attrs.get(key).map(String::as_str)
    }
    fn req(&self, key: &str) -> &str {
        self.get(key)
            .unwrap_or_else(|| panic!("<{}> without `{key}`: {:?}", self.name, self.attrs))
    }
    fn vr(&self) -> u32 {
        self.req("valueReference").parse().unwrap()
    }
}

/// Every element of `xml`, in document order (quick-xml: well-formed, attributes normalized).
pub(crate) fn elements(xml: &str) -> Vec<Elem> {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            ev @ (Event::Start(_) | Event::Empty(_)) => {
                let is_start = matches!(ev, Event::Start(_));
                let (Event::Start(e) | Event::Empty(e)) = ev else {
                    unreachable!()
                };
                let name = e.name().as_ref().to_owned();
                let mut attrs = BTreeMap::new();
                for a in e.attributes() {
                    let a = a.unwrap();
                    let key = a.key.as_ref().to_owned();
                    let value = a
                        .normalized_value(XmlVersion::Explicit1_0)
                        .unwrap()
                        .into_owned();
                    assert!(
                        attrs.insert(key.clone(), value).is_none(),
                        "duplicate {key}"
                    );
                }
                out.push(Elem {
                    name: name.clone(),
                    parent: stack.last().cloned().unwrap_or_default(),
                    attrs,
                });
                if is_start {
                    stack.push(name);
                }
            }
            Event::End(_) => {
                stack.pop();
            }
            _ => {}
        }
    }
    out
}

fn children<'a>(all: &'a [Elem], parent: &str) -> Vec<&'a Elem> {
    all.iter().filter(|e| e.parent == parent).collect()
}

fn one<'a>(all: &'a [Elem], name: &str) -> Option<&'a Elem> {
    let found: Vec<&Elem> = all.iter().filter(|e| e.name == name).collect();
    assert!(found.len() <= 1, "more than one <{name}>");
    found.first().copied()
}

/// The attributes the FMI 3.0 XSD declares for the elements these model descriptions use
/// (`fmi3ModelDescription.xsd`, `fmi3InterfaceType.xsd`, `fmi3Variable.xsd`,
/// `fmi3AttributeGroups.xsd`, `fmi3Type.xsd`, `fmi3Unit.xsd`, `fmi3VariableDependency.xsd`).
/// `fmi-schema` rejects any other.
fn xsd_attributes(element: &str) -> Option<&'static [&'static str]> {
    const INTERFACE: &[&str] = &[
        "modelIdentifier",
        "needsExecutionTool",
        "canBeInstantiatedOnlyOncePerProcess",
        "canGetAndSetFMUState",
        "canSerializeFMUState",
        "providesDirectionalDerivatives",
        "providesAdjointDerivatives",
        "providesPerElementDependencies",
    ];
    const VARIABLE: &[&str] = &[
        "name",
        "valueReference",
        "description",
        "causality",
        "variability",
        "canHandleMultipleSetPerTimeInstant",
        "clocks",
        "declaredType",
        "initial",
        "intermediateUpdate",
        "previous",
    ];
    const UNKNOWN: &[&str] = &["valueReference", "dependencies", "dependenciesKind"];
    static ME: std::sync::OnceLock<Vec<&str>> = std::sync::OnceLock::new();
    static CS: std::sync::OnceLock<Vec<&str>> = std::sync::OnceLock::new();
    static FLOAT64: std::sync::OnceLock<Vec<&str>> = std::sync::OnceLock::new();
    static INT32: std::sync::OnceLock<Vec<&str>> = std::sync::OnceLock::new();
    static BOOLEAN: std::sync::OnceLock<Vec<&str>> = std::sync::OnceLock::new();
    static ENUMERATION: std::sync::OnceLock<Vec<&str>> = std::sync::OnceLock::new();
    let join = |a: &[&'static str], b: &[&'static str]| [a, b].concat();
    Some(match element {
        "fmiModelDescription" => &[
            "fmiVersion",
            "modelName",
            "instantiationToken",
            "description",
            "author",
            "version",
            "copyright",
            "license",
            "generationTool",
            "generationDateAndTime",
            "variableNamingConvention",
        ],
        "ModelExchange" => ME.get_or_init(|| {
            join(
                INTERFACE,
                &[
                    "needsCompletedIntegratorStep",
                    "providesEvaluateDiscreteStates",
                ],
            )
        }),
        "CoSimulation" => CS.get_or_init(|| {
            join(
                INTERFACE,
                &[
                    "canHandleVariableCommunicationStepSize",
                    "fixedInternalStepSize",
                    "maxOutputDerivativeOrder",
                    "recommendedIntermediateInputSmoothness",
                    "providesIntermediateUpdate",
                    "mightReturnEarlyFromDoStep",
                    "canReturnEarlyAfterIntermediateUpdate",
                    "hasEventMode",
                    "providesEvaluateDiscreteStates",
                ],
            )
        }),
        "Unit" => &["name"],
        "BaseUnit" => &[
            "kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset",
        ],
        "DisplayUnit" => &["name", "factor", "offset", "inverse"],
        "EnumerationType" => &["name", "description", "quantity", "min", "max"],
        "Float64Type" => &[
            "name",
            "description",
            "quantity",
            "unit",
            "displayUnit",
            "relativeQuantity",
            "unbounded",
            "min",
            "max",
            "nominal",
        ],
        "Item" => &["name", "value", "description"],
        "Category" => &["name", "description"],
        "DefaultExperiment" => &["startTime", "stopTime", "tolerance", "stepSize"],
        "Float64" => FLOAT64.get_or_init(|| {
            join(
                VARIABLE,
                &[
                    "quantity",
                    "unit",
                    "displayUnit",
                    "relativeQuantity",
                    "unbounded",
                    "min",
                    "max",
                    "nominal",
                    "start",
                    "derivative",
                    "reinit",
                ],
            )
        }),
        "Int32" => INT32.get_or_init(|| join(VARIABLE, &["quantity", "min", "max", "start"])),
        "Boolean" => BOOLEAN.get_or_init(|| join(VARIABLE, &["start"])),
        "Enumeration" => {
            ENUMERATION.get_or_init(|| join(VARIABLE, &["quantity", "min", "max", "start"]))
        }
        "Output" | "ContinuousStateDerivative" | "InitialUnknown" | "EventIndicator" => UNKNOWN,
        "UnitDefinitions" | "TypeDefinitions" | "LogCategories" | "ModelVariables"
        | "ModelStructure" => &[],
        _ => return None,
    })
}

/// The FMI 3.0 default of `initial` (the underlined entry of `table-definition-initial`) and
/// the values allowed, for a causality and variability; `None` if the combination is illegal.
fn initial_rule(
    causality: &str,
    variability: &str,
) -> Option<(&'static str, &'static [&'static str])> {
    const EXACT: &[&str] = &["exact"];
    const CALC_APPROX: &[&str] = &["calculated", "approx"];
    const ANY: &[&str] = &["calculated", "exact", "approx"];
    Some(match (causality, variability) {
        ("parameter" | "structuralParameter", "fixed" | "tunable") => ("exact", EXACT),
        ("calculatedParameter", "fixed" | "tunable") => ("calculated", CALC_APPROX),
        ("input", "discrete" | "continuous") => ("exact", EXACT),
        ("output" | "local", "constant") => ("exact", EXACT),
        ("output" | "local", "discrete" | "continuous") => ("calculated", ANY),
        ("local", "fixed" | "tunable") => ("calculated", CALC_APPROX),
        _ => return None,
    })
}

/// The `unit` and `displayUnit` of a variable: its own, or its `declaredType`'s
/// (§2.4.6: the type's attributes are the defaults of the variable's).
fn effective_units<'a>(all: &'a [Elem], e: &'a Elem) -> (Option<&'a str>, Option<&'a str>) {
    let ty = e.get("declaredType").and_then(|t| {
        all.iter()
            .find(|x| x.parent == "TypeDefinitions" && x.get("name") == Some(t))
    });
    let get = |k: &str| e.get(k).or_else(|| ty.and_then(|t| t.get(k)));
    (get("unit"), get("displayUnit"))
}

/// The `initial` of a variable: written, or the default of `table-definition-initial`.
fn effective_initial(e: &Elem) -> Option<&str> {
    let (c, v) = (e.req("causality"), e.req("variability"));
    e.get("initial")
        .or_else(|| initial_rule(c, v).map(|(default, _)| default))
}

/// The dependencies of an unknown: (value reference, `dependenciesKind`) pairs.
type DepList = Vec<(u32, String)>;

/// The FMI 2.0 XML's variables (value reference by 1-based index, start by name) and lists.
struct Fmi2 {
    vr_of_index: Vec<u32>,
    start: HashMap<String, Option<String>>,
    /// `unit` and `displayUnit` by name.
    units: HashMap<String, (Option<String>, Option<String>)>,
    /// (list name, unknown's vr) → (vr, kind) pairs, `None` when `dependencies` is absent.
    lists: HashMap<(&'static str, u32), Option<DepList>>,
}

fn fmi2(xml: &str) -> Fmi2 {
    let all = elements(xml);
    let mut vr_of_index = Vec::new();
    let mut start = HashMap::new();
    let mut units = HashMap::new();
    let mut last = String::new();
    for e in &all {
        match e.name.as_str() {
            "ScalarVariable" => {
                vr_of_index.push(e.vr());
                last = e.req("name").to_owned();
            }
            "Real" | "Integer" | "Boolean" | "Enumeration" if e.parent == "ScalarVariable" => {
                start.insert(last.clone(), e.get("start").map(str::to_owned));
                let get = |k: &str| e.get(k).map(str::to_owned);
                units.insert(last.clone(), (get("unit"), get("displayUnit")));
            }
            _ => {}
        }
    }
    let mut lists = HashMap::new();
    for e in all.iter().filter(|e| e.name == "Unknown") {
        let list = match e.parent.as_str() {
            "Outputs" => "Output",
            "Derivatives" => "ContinuousStateDerivative",
            "InitialUnknowns" => "InitialUnknown",
            other => panic!("<Unknown> in {other}"),
        };
        let vr = vr_of_index[e.req("index").parse::<usize>().unwrap() - 1];
        let deps = e.get("dependencies").map(|d| {
            let vrs: Vec<u32> = d
                .split_whitespace()
                .map(|i| vr_of_index[i.parse::<usize>().unwrap() - 1])
                .collect();
            let kinds: Vec<String> = match e.get("dependenciesKind") {
                Some(k) => k.split_whitespace().map(str::to_owned).collect(),
                None => vec!["dependent".to_owned(); vrs.len()],
            };
            assert_eq!(vrs.len(), kinds.len());
            vrs.into_iter().zip(kinds).collect()
        });
        lists.insert((list, vr), deps);
    }
    Fmi2 {
        vr_of_index,
        start,
        units,
        lists,
    }
}

/// The FMI 3.0 XML `xml` of `info` has the structure FMI 3.0.2 §2.4 requires, the contract of
/// issue 29 (time at value reference `time_vr`, the same instantiation token, value
/// references, types and dependencies as the FMI 2.0 XML `fmi2_xml` of the same table), and
/// parses with `fmi-schema`'s strict FMI 3.0 reader.
pub(crate) fn assert_fmi3_facts(info: &ModelInfo, fmi2_xml: &str, xml: &str, time_vr: u32) {
    let m = info.model_name;
    let all = elements(xml);

    // fmi-schema: unknown attributes and children are errors. fmi-schema 0.8 spells the
    // `<BaseUnit>` exponents of the ampere and the kelvin `a` and `k` (the FMI 3.0 XSD: `A`,
    // `K`), so it refuses every correct model description with such a unit (the template's DC
    // motor: volt, ampere); the XSD check below still covers those attributes.
    let uses_a_or_k = all
        .iter()
        .any(|e| e.name == "BaseUnit" && (e.attrs.contains_key("A") || e.attrs.contains_key("K")));
    let parsed: Result<fmi_schema::fmi3::Fmi3ModelDescription, _> = fmi_schema::deserialize(xml);
    if let Err(e) = parsed
        && !uses_a_or_k
    {
        panic!("{m}: fmi-schema refuses the FMI 3.0 XML: {e}");
    }

    // Every attribute is one the XSD declares for its element.
    for e in &all {
        let allowed = xsd_attributes(&e.name)
            .unwrap_or_else(|| panic!("{m}: element <{}> is not used by these FMUs", e.name));
        for key in e.attrs.keys() {
            assert!(
                allowed.contains(&key.as_str()),
                "{m}: <{}> has attribute `{key}`, which the FMI 3.0 XSD does not declare",
                e.name
            );
        }
    }

    // The root (§2.4.1) and its children in XSD order.
    let root = &all[0];
    assert_eq!(root.name, "fmiModelDescription");
    assert_eq!(root.get("fmiVersion"), Some("3.0"), "{m}");
    assert_eq!(root.get("modelName"), Some(info.model_name));
    assert_eq!(root.get("instantiationToken"), Some(info.guid), "{m}");
    let order = [
        "ModelExchange",
        "CoSimulation",
        "ScheduledExecution",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "ModelVariables",
        "ModelStructure",
        "Annotations",
    ];
    let top: Vec<usize> = children(&all, "fmiModelDescription")
        .iter()
        .map(|e| order.iter().position(|&o| o == e.name).unwrap())
        .collect();
    assert!(
        top.is_sorted() && top.windows(2).all(|w| w[0] < w[1]),
        "{m}: {top:?}"
    );
    assert!(one(&all, "ModelVariables").is_some() && one(&all, "ModelStructure").is_some());

    // The interfaces: the same identifier, ME exactly when the FMI 2.0 XML has it; the
    // capabilities of the contract (no event mode, no intermediate update, no early return,
    // FMU state, no directional derivatives, no fixedInternalStepSize).
    let me = one(&all, "ModelExchange");
    assert_eq!(me.is_some(), info.model_exchange, "{m}: <ModelExchange>");
    assert_eq!(
        fmi2_xml.contains("<ModelExchange "),
        info.model_exchange,
        "{m}"
    );
    let cs = one(&all, "CoSimulation").expect("<CoSimulation>");
    for e in me.iter().copied().chain([cs]) {
        assert_eq!(e.get("modelIdentifier"), Some(info.model_identifier));
        for (flag, value) in [
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("providesDirectionalDerivatives", "false"),
            ("providesAdjointDerivatives", "false"),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("providesEvaluateDiscreteStates", "false"),
        ] {
            assert_eq!(e.get(flag), Some(value), "{m}: <{}> {flag}", e.name);
        }
    }
    if let Some(me) = me {
        assert_eq!(me.get("needsCompletedIntegratorStep"), Some("false"), "{m}");
        assert!(fmi2_xml.contains("completedIntegratorStepNotNeeded=\"true\""));
    }
    for (flag, value) in [
        ("canHandleVariableCommunicationStepSize", "true"),
        ("hasEventMode", "false"),
        ("providesIntermediateUpdate", "false"),
        ("mightReturnEarlyFromDoStep", "false"),
        ("canReturnEarlyAfterIntermediateUpdate", "false"),
        ("maxOutputDerivativeOrder", "0"),
    ] {
        assert_eq!(cs.get(flag), Some(value), "{m}: <CoSimulation> {flag}");
    }
    assert_eq!(cs.get("fixedInternalStepSize"), None, "{m}");

    // Log categories: the FMI 2.0 names, the FMI 3.0 status names in the descriptions.
    let categories = |all: &[Elem]| -> Vec<String> {
        all.iter()
            .filter(|e| e.name == "Category")
            .map(|e| e.req("name").to_owned())
            .collect()
    };
    let old = elements(fmi2_xml);
    assert_eq!(categories(&all), categories(&old), "{m}: log categories");
    for e in all.iter().filter(|e| e.name == "Category") {
        assert!(!e.get("description").unwrap_or("").contains("fmi2"), "{m}");
    }
    // Units and the default experiment: the FMI 2.0 XML's, element for element.
    let units = |all: &[Elem]| -> Vec<(String, String, BTreeMap<String, String>)> {
        all.iter()
            .filter(|e| matches!(e.name.as_str(), "Unit" | "BaseUnit" | "DisplayUnit"))
            .map(|e| (e.name.clone(), e.parent.clone(), e.attrs.clone()))
            .collect()
    };
    assert_eq!(units(&all), units(&old), "{m}: <UnitDefinitions>");
    assert_eq!(
        one(&all, "DefaultExperiment").map(|e| &e.attrs),
        one(&old, "DefaultExperiment").map(|e| &e.attrs),
        "{m}"
    );

    // ModelVariables (§2.4.7).
    let vars = children(&all, "ModelVariables");
    assert_eq!(
        vars.len(),
        info.variables.len() + 1,
        "{m}: one element per row + time"
    );
    let by_vr: HashMap<u32, &Elem> = vars.iter().map(|e| (e.vr(), *e)).collect();
    assert_eq!(by_vr.len(), vars.len(), "{m}: every value reference unique");
    let names: HashSet<&str> = vars.iter().map(|e| e.req("name")).collect();
    assert_eq!(names.len(), vars.len(), "{m}: every name unique");

    // Exactly one independent variable: `time`, a continuous Float64 without initial or start.
    let independent: Vec<&&Elem> = vars
        .iter()
        .filter(|e| e.get("causality") == Some("independent"))
        .collect();
    assert_eq!(independent.len(), 1, "{m}: one independent variable");
    let time = independent[0];
    assert_eq!(time.name, "Float64");
    assert_eq!(time.get("name"), Some("time"));
    assert_eq!(time.vr(), time_vr);
    assert_eq!(time.get("variability"), Some("continuous"));
    assert_eq!(
        (time.get("initial"), time.get("start")),
        (None, None),
        "{m}"
    );

    // The rows: in table order after time, the same name, value reference, causality,
    // variability, and the FMI 3.0 type of the FMI 2.0 one; start exactly the FMI 2.0 XML's.
    let old_vars = fmi2(fmi2_xml);
    let table_vrs: Vec<u32> = info.variables.iter().map(|v| v.value_reference).collect();
    assert_eq!(
        old_vars.vr_of_index, table_vrs,
        "{m}: the FMI 2.0 XML's order"
    );
    for (e, v) in vars[1..].iter().zip(info.variables) {
        let what = format!("{m}: `{}`", v.name);
        assert_eq!(e.get("name"), Some(v.name), "{what}");
        assert_eq!(e.vr(), v.value_reference, "{what}");
        let fmi2_type = match v.ty {
            model_description::VarType::Real { .. } => "Float64",
            model_description::VarType::Integer { .. } => "Int32",
            model_description::VarType::Boolean { .. } => "Boolean",
            model_description::VarType::Enumeration { .. } => "Enumeration",
        };
        assert_eq!(e.name, fmi2_type, "{what}");
        assert_eq!(
            e.get("start").map(str::to_owned),
            old_vars.start[v.name].clone(),
            "{what}: start"
        );
    }

    // Each variable: a legal causality/variability/initial (the effective initial: written,
    // or the table's default), start exactly where §2.4.7.4 requires it, only floats
    // continuous, units and display units defined, enumerations declared with their items.
    let unit_names: HashMap<&str, Vec<&str>> = {
        let mut map: HashMap<&str, Vec<&str>> = HashMap::new();
        let mut last = "";
        for e in &all {
            match e.name.as_str() {
                "Unit" => {
                    last = e.req("name");
                    map.insert(last, Vec::new());
                }
                "DisplayUnit" => map.get_mut(last).unwrap().push(e.req("name")),
                _ => {}
            }
        }
        map
    };
    let enum_items: HashMap<&str, Vec<i64>> = {
        let mut map: HashMap<&str, Vec<i64>> = HashMap::new();
        let mut last = "";
        for e in &all {
            match e.name.as_str() {
                "EnumerationType" => {
                    last = e.req("name");
                    map.insert(last, Vec::new());
                }
                "Item" => map
                    .get_mut(last)
                    .unwrap()
                    .push(e.req("value").parse().unwrap()),
                _ => {}
            }
        }
        map
    };
    for e in &vars[1..] {
        let what = format!("{m}: `{}`", e.req("name"));
        let (c, var) = (e.req("causality"), e.req("variability"));
        let (_, allowed) = initial_rule(c, var)
            .unwrap_or_else(|| panic!("{what}: causality={c} variability={var} is illegal"));
        let initial = effective_initial(e).unwrap();
        assert!(allowed.contains(&initial), "{what}: initial={initial}");
        let start_required = matches!(initial, "exact" | "approx")
            || matches!(c, "input" | "parameter")
            || var == "constant";
        let start_forbidden = initial == "calculated";
        assert!(!(start_required && start_forbidden), "{what}");
        if start_required {
            assert!(e.get("start").is_some(), "{what}: start required");
        }
        if start_forbidden {
            assert!(e.get("start").is_none(), "{what}: start forbidden");
        }
        if var == "continuous" {
            assert_eq!(e.name, "Float64", "{what}: only floats are continuous");
        }
        let (unit, display_unit) = effective_units(&all, e);
        if let Some(u) = unit {
            let display = unit_names
                .get(u)
                .unwrap_or_else(|| panic!("{what}: unit {u} undefined"));
            if let Some(d) = display_unit {
                assert!(display.contains(&d), "{what}: displayUnit {d}");
            }
        } else {
            assert!(display_unit.is_none(), "{what}");
        }
        // The FMI 2.0 XML's unit and display unit.
        let old_units = old_vars.units[e.req("name")].clone();
        assert_eq!(
            (unit.map(str::to_owned), display_unit.map(str::to_owned)),
            old_units,
            "{what}: unit, displayUnit"
        );
        if e.name == "Enumeration" {
            let items = &enum_items[e.req("declaredType")];
            assert!(!items.is_empty());
            if let Some(s) = e.get("start") {
                assert!(items.contains(&s.parse().unwrap()), "{what}: start");
            }
        }
    }

    // derivative= names a continuous Float64 by value reference (§2.4.7.5), each state
    // once; the FMI 2.0 XML's derivative (an index) names the same variable.
    let mut states = Vec::new();
    for e in &vars[1..] {
        if let Some(d) = e.get("derivative") {
            let state = by_vr
                .get(&d.parse().unwrap())
                .unwrap_or_else(|| panic!("{m}: derivative={d} names no variable"));
            assert_eq!(state.name, "Float64", "{m}: the state of {d}");
            assert_eq!(state.get("variability"), Some("continuous"));
            assert_eq!(e.name, "Float64");
            assert_eq!(e.get("variability"), Some("continuous"));
            states.push(state.vr());
        }
    }
    let state_set: HashSet<u32> = states.iter().copied().collect();
    assert_eq!(state_set.len(), states.len(), "{m}: each state once");
    let fmi2_states: Vec<u32> = old
        .iter()
        .filter(|e| e.parent == "ScalarVariable")
        .filter_map(|e| e.get("derivative"))
        .map(|i| old_vars.vr_of_index[i.parse::<usize>().unwrap() - 1])
        .collect();
    assert_eq!(states, fmi2_states, "{m}: the states");

    // ModelStructure (§2.4.8): <Output> exactly the outputs, in order;
    // <ContinuousStateDerivative> exactly the variables with `derivative`, in order (the
    // state vector's order); <InitialUnknown> exactly the outputs with initial approx or
    // calculated, the calculated parameters, and the states and state derivatives with
    // initial approx or calculated, each once. Children in XSD order.
    let structure = children(&all, "ModelStructure");
    let list_order = [
        "Output",
        "ContinuousStateDerivative",
        "ClockedState",
        "InitialUnknown",
        "EventIndicator",
    ];
    let ranks: Vec<usize> = structure
        .iter()
        .map(|e| list_order.iter().position(|&o| o == e.name).unwrap())
        .collect();
    assert!(ranks.is_sorted(), "{m}: <ModelStructure> order");
    let list = |name: &str| -> Vec<u32> {
        structure
            .iter()
            .filter(|e| e.name == name)
            .map(|e| e.vr())
            .collect()
    };
    let expected_outputs: Vec<u32> = vars
        .iter()
        .filter(|e| e.get("causality") == Some("output"))
        .map(|e| e.vr())
        .collect();
    assert_eq!(list("Output"), expected_outputs, "{m}: <Output>");
    let derivatives: Vec<u32> = vars
        .iter()
        .filter(|e| e.get("derivative").is_some())
        .map(|e| e.vr())
        .collect();
    assert_eq!(
        list("ContinuousStateDerivative"),
        derivatives,
        "{m}: <ContinuousStateDerivative>"
    );
    let approx_or_calculated =
        |e: &Elem| matches!(effective_initial(e), Some("approx" | "calculated"));
    let mut expected_initial: Vec<u32> = vars
        .iter()
        .filter(|e| {
            let c = e.get("causality");
            (c == Some("output") && approx_or_calculated(e))
                || c == Some("calculatedParameter")
                || ((state_set.contains(&e.vr()) || e.get("derivative").is_some())
                    && approx_or_calculated(e))
        })
        .map(|e| e.vr())
        .collect();
    let initial = list("InitialUnknown");
    assert_eq!(
        initial.iter().copied().collect::<HashSet<u32>>().len(),
        initial.len(),
        "{m}: no duplicate initial unknown"
    );
    let mut sorted = initial.clone();
    sorted.sort_unstable();
    expected_initial.sort_unstable();
    assert_eq!(sorted, expected_initial, "{m}: <InitialUnknown>");
    assert!(list("EventIndicator").is_empty() && list("ClockedState").is_empty());

    // The dependencies: on every entry (absent would mean "all knowns"), one kind per
    // dependency, kinds FMI 3.0 allows for the list (non-`dependent` only for a float
    // unknown), on knowns of the list: for <Output> and <ContinuousStateDerivative> the
    // inputs, the continuous states, the parameters and the independent variable; for
    // <InitialUnknown> the inputs, the variables with initial="exact" and the independent
    // variable. And they are the FMI 2.0 XML's dependencies (indices there, value
    // references here) and `time`, which FMI 2.0 assumes for every unknown when no
    // independent variable is declared.
    let is_input_or_independent =
        |e: &Elem| matches!(e.get("causality"), Some("input" | "independent"));
    for u in &structure {
        let what = format!("{m}: <{} valueReference={}>", u.name, u.vr());
        let unknown = by_vr[&u.vr()];
        let deps: Vec<u32> = u
            .get("dependencies")
            .unwrap_or_else(|| panic!("{what}: no `dependencies`"))
            .split_whitespace()
            .map(|d| d.parse().unwrap())
            .collect();
        let kinds: Vec<&str> = u
            .get("dependenciesKind")
            .map(|k| k.split_whitespace().collect())
            .unwrap_or_else(|| vec!["dependent"; deps.len()]);
        assert_eq!(kinds.len(), deps.len(), "{what}: dependenciesKind");
        let initial_list = u.name == "InitialUnknown";
        for (&d, &kind) in deps.iter().zip(&kinds) {
            let known = by_vr
                .get(&d)
                .unwrap_or_else(|| panic!("{what}: dependency {d} names no variable"));
            let ok = if initial_list {
                is_input_or_independent(known) || effective_initial(known) == Some("exact")
            } else {
                is_input_or_independent(known)
                    || known.get("causality") == Some("parameter")
                    || state_set.contains(&d)
            };
            assert!(
                ok,
                "{what}: depends on `{}`, which is no known",
                known.req("name")
            );
            let kinds_allowed: &[&str] = if initial_list {
                &["dependent", "constant"]
            } else {
                &["dependent", "constant", "fixed", "tunable", "discrete"]
            };
            assert!(kinds_allowed.contains(&kind), "{what}: kind {kind}");
            if kind != "dependent" {
                assert_eq!(
                    unknown.name, "Float64",
                    "{what}: kind {kind} of a non-float"
                );
            }
        }
        let mut here: Vec<(u32, String)> = deps
            .iter()
            .zip(&kinds)
            .map(|(&d, &k)| (d, k.to_owned()))
            .collect();
        here.sort();
        let name: &'static str = list_order.iter().find(|&&o| o == u.name).unwrap();
        let mut there = old_vars.lists[&(name, u.vr())]
            .clone()
            .unwrap_or_else(|| panic!("{what}: no dependencies in the FMI 2.0 XML"));
        there.push((time_vr, "dependent".to_owned()));
        there.sort();
        assert_eq!(
            here, there,
            "{what}: the FMI 2.0 XML's dependencies and time"
        );
    }
    // Every FMI 2.0 unknown is in the FMI 3.0 lists.
    for (list_name, vr) in old_vars.lists.keys() {
        assert!(list(list_name).contains(vr), "{m}: {list_name} {vr}");
    }
}
