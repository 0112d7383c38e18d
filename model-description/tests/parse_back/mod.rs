//! Reading a `modelDescription.xml` back and comparing it with its table: shared by
//! `model-description/tests/check.rs` (the toy model) and `fmu-registry/tests/fresh.rs`
//! (every registered FMU, `#[path]`).

use model_description::{Causality, Dependencies, ModelInfo, VarType, Variable, write};
use quick_xml::{Reader, XmlVersion, events::Event};

/// What the test reads back from the XML.
#[derive(Debug, Default)]
struct Parsed {
    /// (name, causality, start) per ScalarVariable, in order.
    variables: Vec<(String, String, Option<String>)>,
    /// The `derivative` attribute per ScalarVariable (1-based index of the state), in order.
    derivative_of: Vec<Option<usize>>,
    /// Whether `<ModelExchange>` is there, with its `modelIdentifier`.
    model_exchange: Option<String>,
    outputs: Vec<Unknown>,
    derivatives: Vec<Unknown>,
    initial_unknowns: Vec<Unknown>,
}

/// An `<Unknown>` of `<ModelStructure>`: `index`, and `dependencies` and `dependenciesKind`
/// as written (`None` when absent).
#[derive(Debug)]
struct Unknown {
    index: usize,
    dependencies: Option<String>,
    kinds: Option<String>,
}

fn parse(xml: &str) -> Parsed {
    let mut reader = Reader::from_str(xml);
    let mut parsed = Parsed::default();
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
                match e.name().as_ref() {
                    "ModelExchange" => parsed.model_exchange = attr("modelIdentifier"),
                    "ScalarVariable" => {
                        parsed.variables.push((
                            attr("name").unwrap(),
                            attr("causality").unwrap(),
                            None,
                        ));
                        parsed.derivative_of.push(None);
                    }
                    "Real" | "Integer" | "Boolean" | "Enumeration" if list.is_empty() => {
                        if let Some(v) = parsed.variables.last_mut() {
                            v.2 = attr("start");
                        }
                        if let Some(d) = parsed.derivative_of.last_mut() {
                            *d = attr("derivative").map(|i| i.parse().unwrap());
                        }
                    }
                    "Outputs" => list = "Outputs",
                    "Derivatives" => list = "Derivatives",
                    "InitialUnknowns" => list = "InitialUnknowns",
                    "Unknown" => {
                        let unknown = Unknown {
                            index: attr("index").unwrap().parse().unwrap(),
                            dependencies: attr("dependencies"),
                            kinds: attr("dependenciesKind"),
                        };
                        match list {
                            "Outputs" => parsed.outputs.push(unknown),
                            "Derivatives" => parsed.derivatives.push(unknown),
                            "InitialUnknowns" => parsed.initial_unknowns.push(unknown),
                            other => panic!("<Unknown> inside {other:?}"),
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e)
                if matches!(
                    e.name().as_ref(),
                    "Outputs" | "Derivatives" | "InitialUnknowns"
                ) =>
            {
                list = "";
            }
            _ => {}
        }
    }
    parsed
}

/// The XML `xml` written from `info` has its variables, `<Outputs>`, `<InitialUnknowns>`
/// with their dependencies, and every start value bit for bit.
pub(crate) fn assert_parses_back(info: &ModelInfo, xml: &str) {
    let parsed = parse(xml);
    let names: Vec<&str> = parsed.variables.iter().map(|v| v.0.as_str()).collect();
    let table: Vec<&str> = info.variables.iter().map(|v| v.name).collect();
    assert_eq!(names, table);

    // <Outputs> points at exactly the causality="output" variables, in order.
    let outputs: Vec<usize> = (1..=parsed.variables.len())
        .filter(|&i| parsed.variables[i - 1].1 == "output")
        .collect();
    assert!(
        !outputs.is_empty()
            || info
                .variables
                .iter()
                .all(|v| v.causality != Causality::Output)
    );
    let indices = |list: &[Unknown]| list.iter().map(|u| u.index).collect::<Vec<_>>();
    assert_eq!(
        indices(&parsed.outputs),
        outputs,
        "{}: <Outputs>",
        info.model_name
    );

    // Model Exchange: <ModelExchange> with the same identifier exactly when the table says
    // so; each derivative row's `derivative` attribute names its state's index, and
    // <Derivatives> lists exactly those rows, in order.
    assert_eq!(
        parsed.model_exchange.as_deref(),
        info.model_exchange.then_some(info.model_identifier),
        "{}: <ModelExchange>",
        info.model_name
    );
    let derivative_of: Vec<Option<usize>> = info
        .variables
        .iter()
        .map(|v| v.derivative.map(|s| info.index_of(s).unwrap()))
        .collect();
    assert_eq!(
        parsed.derivative_of, derivative_of,
        "{}: derivative",
        info.model_name
    );
    let derivatives: Vec<usize> = (1..=info.variables.len())
        .filter(|&i| info.variables[i - 1].derivative.is_some())
        .collect();
    assert_eq!(
        indices(&parsed.derivatives),
        derivatives,
        "{}: <Derivatives>",
        info.model_name
    );

    let initial_unknowns: Vec<usize> = (1..=info.variables.len())
        .filter(|&i| write::is_initial_unknown(info, &info.variables[i - 1]))
        .collect();
    assert_eq!(
        indices(&parsed.initial_unknowns),
        initial_unknowns,
        "{}: <InitialUnknowns>",
        info.model_name
    );

    // Each entry's dependencies are the table's, as sorted 1-based indices (one kind each),
    // and written for every entry of these tables (an absent attribute means "all knowns").
    let outputs_of: fn(&Variable) -> Dependencies = |v| v.dependencies;
    let initial_of: fn(&Variable) -> Dependencies = |v| v.initial_dependencies;
    for (list, name, deps) in [
        (&parsed.outputs, "Outputs", outputs_of),
        (&parsed.derivatives, "Derivatives", outputs_of),
        (&parsed.initial_unknowns, "InitialUnknowns", initial_of),
    ] {
        for u in list {
            let v = &info.variables[u.index - 1];
            let (indices, kinds) = match deps(v) {
                Dependencies::NotListed => (None, None),
                Dependencies::None => (Some(String::new()), None),
                Dependencies::On(vrs, kind) => {
                    let mut i: Vec<usize> =
                        vrs.iter().map(|&r| info.index_of(r).unwrap()).collect();
                    i.sort_unstable();
                    let i: Vec<String> = i.iter().map(usize::to_string).collect();
                    (Some(i.join(" ")), Some(vec![kind; vrs.len()].join(" ")))
                }
            };
            let what = format!("{}: <{name}> of `{}`", info.model_name, v.name);
            assert_eq!(u.dependencies, indices, "{what}: dependencies");
            assert_eq!(u.kinds, kinds, "{what}: dependenciesKind");
        }
    }

    // Every start attribute is the table's start, bit for bit.
    for (v, (name, _, start)) in info.variables.iter().zip(&parsed.variables) {
        let start = start.as_deref();
        match v.ty {
            VarType::Real { start: s, .. } => {
                let back = start.map(|s| s.parse::<f64>().unwrap().to_bits());
                assert_eq!(back, s.map(f64::to_bits), "{name}: start {start:?}");
            }
            VarType::Integer { start: s, .. } | VarType::Enumeration { start: s, .. } => {
                assert_eq!(start.map(|s| s.parse::<i32>().unwrap()), s, "{name}");
            }
            VarType::Boolean { start: s } => {
                assert_eq!(start.map(|s| s.parse::<bool>().unwrap()), s, "{name}");
            }
        }
    }
}
