//! The committed `fmu-registry/xml/*.xml` files are generated from the tables and kept fresh
//! here (rust-analyzer's `ensure_file_contents`); the tables pass `write::check`, which itself
//! catches the mistakes of docs/design/fmi2-export.md §10; the XML parses back to the tables.

use std::{fs, path::Path};

use fmu_registry::plant;
use model_description::{
    BaseUnit, Causality, DEG_PER_RAD, DefaultExperiment, Dependencies, DisplayUnit, EnumItem,
    EnumType, Initial, ModelInfo, Unit, VarType, Variability, Variable, write,
};
use quick_xml::{Reader, XmlVersion, events::Event};

/// Every committed XML file and the table it is rendered from.
fn xml_files() -> Vec<(&'static ModelInfo, String)> {
    fmu_registry::FMUS
        .iter()
        .map(|f| (f.info, format!("{}.xml", f.id())))
        .collect()
}

#[test]
fn committed_xml_is_fresh() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml");
    let stale: Vec<String> = xml_files()
        .iter()
        .filter(|(info, file)| {
            !ensure_file_contents(&dir.join(file), &write::model_description_xml(info))
        })
        .map(|(_, file)| format!("fmu-registry/xml/{file}"))
        .collect();
    assert!(
        stale.is_empty(),
        "{} not up to date with the FMUs' variable tables; regenerate with\n    \
         UPDATE_XML=1 cargo test -p fmu-registry --test fresh",
        stale.join(", ")
    );
}

/// True if `path` holds `contents`; otherwise rewrites it when `UPDATE_XML=1` (and then returns
/// true) or returns false.
fn ensure_file_contents(path: &Path, contents: &str) -> bool {
    if fs::read_to_string(path).is_ok_and(|old| old.replace("\r\n", "\n") == contents) {
        return true;
    }
    if std::env::var("UPDATE_XML").is_ok_and(|v| v == "1") {
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, contents).unwrap();
        eprintln!("updated {}", path.display());
        return true;
    }
    false
}

#[test]
fn tables_pass_check() {
    for (info, _) in xml_files() {
        assert_eq!(write::check(info), Ok(()));
    }
    assert_eq!(write::check(&TOY), Ok(()));
}

// A small model with what the plant lacks: an enumeration, Integer and Boolean variables, a
// calculatedParameter, a local and an output with feedthrough.
const MODE: EnumType = EnumType {
    name: "Mode",
    description: "Operating mode",
    items: &[
        EnumItem {
            name: "off",
            value: 1,
            description: "No output",
        },
        EnumItem {
            name: "on",
            value: 2,
            description: "Output follows the input",
        },
    ],
};

const fn var(
    name: &'static str,
    value_reference: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    ty: VarType,
) -> Variable {
    Variable {
        name,
        value_reference,
        description: "",
        causality,
        variability,
        initial,
        ty,
        dependencies: Dependencies::NotListed,
        initial_dependencies: Dependencies::NotListed,
    }
}

const fn real(start: Option<f64>) -> VarType {
    VarType::Real {
        start,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        min_exclusive: false,
    }
}

const TOY_VARIABLES: &[Variable] = &[
    var(
        "u",
        1,
        Causality::Input,
        Variability::Continuous,
        None,
        real(Some(0.0)),
    ),
    Variable {
        dependencies: Dependencies::On(&[1, 3], "dependent"),
        initial_dependencies: Dependencies::On(&[1, 5], "dependent"),
        ..var(
            "y",
            2,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            real(None),
        )
    },
    var(
        "n",
        3,
        Causality::Input,
        Variability::Discrete,
        None,
        VarType::Integer {
            start: Some(2),
            min: Some(0),
            max: Some(10),
        },
    ),
    var(
        "mode",
        4,
        Causality::Parameter,
        Variability::Fixed,
        Some(Initial::Exact),
        VarType::Enumeration {
            declared_type: "Mode",
            start: Some(2),
        },
    ),
    var(
        "enabled",
        5,
        Causality::Parameter,
        Variability::Tunable,
        Some(Initial::Exact),
        VarType::Boolean { start: Some(true) },
    ),
    Variable {
        initial_dependencies: Dependencies::On(&[7], "constant"),
        ..var(
            "gain",
            6,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Some(Initial::Calculated),
            VarType::Real {
                start: None,
                unit: Some("rad"),
                display_unit: Some("deg"),
                min: None,
                max: None,
                min_exclusive: false,
            },
        )
    },
    var(
        "memory",
        7,
        Causality::Local,
        Variability::Discrete,
        Some(Initial::Exact),
        real(Some(1e-9)),
    ),
    Variable {
        dependencies: Dependencies::None,
        ..var(
            "z",
            8,
            Causality::Output,
            Variability::Discrete,
            Some(Initial::Exact),
            real(Some(0.5)),
        )
    },
];

const TOY: ModelInfo = ModelInfo {
    model_name: "Toy",
    model_identifier: "Toy",
    guid: "{00000000-0000-0000-0000-000000000000}",
    description: "Test model & <friends>",
    version: "1",
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 2.0,
        step_size: 0.01,
    },
    enum_types: &[MODE],
    units: TOY_UNITS,
    variables: TOY_VARIABLES,
};

// `rad` is used; `degC` (an offset, a display unit with an offset) and `mA` (ampere, factor)
// are defined but unused, so not written.
const TOY_UNITS: &[Unit] = &[
    Unit::new("degC")
        .k(1)
        .offset(273.15)
        .display_units(&[DisplayUnit::new("degF", 1.8).offset(32.0)]),
    Unit::new("rad")
        .rad(1)
        .display_units(&[DisplayUnit::new("deg", DEG_PER_RAD)]),
    Unit::new("mA").a(1).factor(1e-3),
];

#[test]
fn toy_xml_has_type_definitions_and_dependencies() {
    let xml = write::model_description_xml(&TOY);
    for expected in [
        r#"description="Test model &amp; &lt;friends&gt;""#,
        "<TypeDefinitions>\n    <SimpleType name=\"Mode\" description=\"Operating mode\">\n      \
         <Enumeration>\n        <Item name=\"off\" value=\"1\" description=\"No output\"/>",
        r#"<Enumeration declaredType="Mode" start="2"/>"#,
        r#"<Integer min="0" max="10" start="2"/>"#,
        r#"<Boolean start="true"/>"#,
        r#"<Real start="1e-9"/>"#,
        r#"<Unknown index="2" dependencies="1 3" dependenciesKind="dependent dependent"/>"#,
        r#"<Unknown index="8" dependencies=""/>"#,
        // Only the calculated output and the calculatedParameter, sorted, with their knowns
        // in Initialization Mode (inputs, initial="exact" variables); not the exact `z`.
        "<InitialUnknowns>\n      \
         <Unknown index=\"2\" dependencies=\"1 5\" dependenciesKind=\"dependent dependent\"/>\n      \
         <Unknown index=\"6\" dependencies=\"7\" dependenciesKind=\"constant\"/>\n    \
         </InitialUnknowns>",
    ] {
        assert!(xml.contains(expected), "missing {expected:?} in\n{xml}");
    }
    let units = xml.find("<UnitDefinitions>").unwrap();
    let types = xml.find("<TypeDefinitions>").unwrap();
    let logs = xml.find("<LogCategories>").unwrap();
    assert!(units < types && types < logs);
    // Only the one unit the toy uses is defined.
    assert_eq!(xml.matches("<Unit ").count(), 1);
    assert!(xml.contains(
        "<Unit name=\"rad\">\n      <BaseUnit rad=\"1\"/>\n      \
         <DisplayUnit name=\"deg\" factor=\"57.29577951308232\"/>\n    </Unit>"
    ));
    assert!(!xml.contains("canHandleMultipleSetPerTimeInstant"));
    assert!(!xml.contains("generationDateAndTime"));
    assert_parses_back(&TOY, &xml);
}

#[test]
fn plant_xml_parses_back_to_the_table() {
    for (info, _) in xml_files() {
        assert_parses_back(info, &write::model_description_xml(info));
    }
}

/// What the test reads back from the XML.
#[derive(Debug, Default)]
struct Parsed {
    /// (name, causality, start) per ScalarVariable, in order.
    variables: Vec<(String, String, Option<String>)>,
    outputs: Vec<Unknown>,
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
                    "ScalarVariable" => parsed.variables.push((
                        attr("name").unwrap(),
                        attr("causality").unwrap(),
                        None,
                    )),
                    "Real" | "Integer" | "Boolean" | "Enumeration" if list.is_empty() => {
                        if let Some(v) = parsed.variables.last_mut() {
                            v.2 = attr("start");
                        }
                    }
                    "Outputs" => list = "Outputs",
                    "InitialUnknowns" => list = "InitialUnknowns",
                    "Unknown" => {
                        let unknown = Unknown {
                            index: attr("index").unwrap().parse().unwrap(),
                            dependencies: attr("dependencies"),
                            kinds: attr("dependenciesKind"),
                        };
                        match list {
                            "Outputs" => parsed.outputs.push(unknown),
                            "InitialUnknowns" => parsed.initial_unknowns.push(unknown),
                            other => panic!("<Unknown> inside {other:?}"),
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) if matches!(e.name().as_ref(), "Outputs" | "InitialUnknowns") => {
                list = "";
            }
            _ => {}
        }
    }
    parsed
}

fn assert_parses_back(info: &ModelInfo, xml: &str) {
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

    let initial_unknowns: Vec<usize> = (1..=info.variables.len())
        .filter(|&i| write::is_initial_unknown(&info.variables[i - 1]))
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

/// `base` with the variable called `name` replaced by `edit(variable)`.
fn with_variable(base: &ModelInfo, name: &str, edit: impl FnOnce(&mut Variable)) -> ModelInfo {
    let mut variables = base.variables.to_vec();
    edit(variables.iter_mut().find(|v| v.name == name).unwrap());
    ModelInfo {
        variables: Vec::leak(variables),
        ..*base
    }
}

/// Asserts that `check` fails on `info` with a message containing `needle`.
fn assert_rejected(info: &ModelInfo, needle: &str) {
    let errors = write::check(info).expect_err(needle);
    assert!(
        errors.iter().any(|e| e.contains(needle)),
        "no {needle:?} in {errors:#?}"
    );
}

#[test]
fn check_rejects_an_illegal_combination() {
    let info = with_variable(&plant::PLANT, "m1", |v| {
        v.variability = Variability::Continuous
    });
    assert_rejected(
        &info,
        "illegal combination causality=parameter, variability=continuous",
    );
    let info = with_variable(&plant::PLANT, "theta1", |v| {
        v.variability = Variability::Tunable
    });
    assert_rejected(
        &info,
        "illegal combination causality=output, variability=tunable",
    );
    let info = with_variable(&plant::PLANT, "m1", |v| {
        v.initial = Some(Initial::Calculated)
    });
    assert_rejected(
        &info,
        "initial=calculated is not allowed for causality=parameter",
    );
    let info = with_variable(&TOY, "n", |v| v.variability = Variability::Continuous);
    assert_rejected(&info, "only Real variables can be continuous");
}

#[test]
fn check_rejects_a_duplicate_name_or_value_reference() {
    let info = with_variable(&plant::PLANT, "m2", |v| v.name = "m1");
    assert_rejected(&info, "variable `m1`: duplicate name");
    let info = with_variable(&plant::PLANT, "m2", |v| v.value_reference = plant::vr::M1);
    assert_rejected(
        &info,
        "value reference 20 of base type Real is also used by `m1`",
    );
    // Value references only need to be unique per base type.
    let info = with_variable(&TOY, "mode", |v| v.value_reference = 2);
    assert_eq!(write::check(&info), Ok(()));
}

#[test]
fn check_rejects_unknown_units() {
    let info = with_variable(&plant::PLANT, "m1", |v| {
        if let VarType::Real { unit, .. } = &mut v.ty {
            *unit = Some("lb");
        }
    });
    assert_rejected(&info, "unit `lb` is not defined");
    let info = with_variable(&plant::PLANT, "theta1", |v| {
        if let VarType::Real { display_unit, .. } = &mut v.ty {
            *display_unit = Some("mm");
        }
    });
    assert_rejected(&info, "displayUnit `mm` is not a display unit of `rad`");
}

#[test]
fn check_rejects_an_input_with_initial() {
    let info = with_variable(&plant::PLANT, "tau1", |v| v.initial = Some(Initial::Exact));
    assert_rejected(&info, "initial=exact is not allowed for causality=input");
}

#[test]
fn check_rejects_missing_or_extra_starts() {
    let info = with_variable(&plant::PLANT, "l1", |v| {
        if let VarType::Real { start, .. } = &mut v.ty {
            *start = None;
        }
    });
    assert_rejected(
        &info,
        "variable `l1`: a start value is required for causality=parameter",
    );
    let info = with_variable(&plant::PLANT, "x", |v| v.ty = real(Some(0.0)));
    assert_rejected(
        &info,
        "variable `x`: a start value is not allowed for causality=output, initial=calculated",
    );
    let info = with_variable(&plant::PLANT, "tau2", |v| v.ty = real(None));
    assert_rejected(
        &info,
        "variable `tau2`: a start value is required for causality=input",
    );
}

#[test]
fn check_rejects_bad_values() {
    let info = with_variable(&plant::PLANT, "max_step", |v| {
        if let VarType::Real { start, .. } = &mut v.ty {
            *start = Some(2.0);
        }
    });
    assert_rejected(&info, "start 2 > max 1");
    let info = with_variable(&TOY, "mode", |v| {
        v.ty = VarType::Enumeration {
            declared_type: "Mode",
            start: Some(3),
        };
    });
    assert_rejected(&info, "start 3 is not an item of `Mode`");
    let info = with_variable(&TOY, "mode", |v| {
        v.ty = VarType::Enumeration {
            declared_type: "Colour",
            start: Some(1),
        };
    });
    assert_rejected(&info, "declaredType `Colour` is not defined");
    let info = with_variable(&TOY, "y", |v| {
        v.dependencies = Dependencies::On(&[6], "dependent")
    });
    assert_rejected(&info, "depends on `gain`, which is not an input");
    let info = with_variable(&TOY, "y", |v| {
        v.dependencies = Dependencies::On(&[99], "dependent")
    });
    assert_rejected(&info, "dependency on unknown value reference 99");
    let info = with_variable(&TOY, "u", |v| v.dependencies = Dependencies::None);
    assert_rejected(&info, "only outputs can have dependencies");
}

#[test]
fn check_rejects_undeclared_or_illegal_dependencies() {
    // An output or an initial unknown without a list would depend on every known.
    let info = with_variable(&TOY, "z", |v| v.dependencies = Dependencies::NotListed);
    assert_rejected(&info, "variable `z`: dependencies not declared");
    let info = with_variable(&TOY, "y", |v| {
        v.initial_dependencies = Dependencies::NotListed
    });
    assert_rejected(&info, "variable `y`: initial dependencies not declared");
    let info = with_variable(&plant::PLANT, "x", |v| {
        v.initial_dependencies = Dependencies::NotListed
    });
    assert_rejected(&info, "variable `x`: initial dependencies not declared");
    // Only the initial unknowns have initial dependencies: not the exact output `z`.
    let info = with_variable(&TOY, "z", |v| v.initial_dependencies = Dependencies::None);
    assert_rejected(&info, "only initial unknowns");
    // The knowns of Initialization Mode: inputs and initial="exact" variables; not another
    // initial unknown, nor a calculated output.
    let info = with_variable(&TOY, "y", |v| {
        v.initial_dependencies = Dependencies::On(&[6], "dependent")
    });
    assert_rejected(
        &info,
        "initial dependencies: depends on `gain`, which is not an input, a variable with \
         initial=exact",
    );
    // `fixed`, `tunable`, `discrete` are not for InitialUnknowns; `constant` only for Reals.
    let info = with_variable(&TOY, "y", |v| {
        v.initial_dependencies = Dependencies::On(&[1], "fixed")
    });
    assert_rejected(
        &info,
        "initial dependencies: dependenciesKind `fixed` is not one of dependent, constant",
    );
    let info = with_variable(&TOY, "y", |v| {
        v.ty = VarType::Integer {
            start: None,
            min: None,
            max: None,
        };
        v.variability = Variability::Discrete;
        v.dependencies = Dependencies::On(&[1], "constant");
    });
    assert_rejected(
        &info,
        "dependencies: dependenciesKind `constant` is only for Real unknowns",
    );
    let info = with_variable(&TOY, "gain", |v| {
        v.initial_dependencies = Dependencies::On(&[7, 7], "constant")
    });
    assert_rejected(&info, "dependency on value reference 7 listed twice");
    let info = with_variable(&TOY, "gain", |v| {
        v.initial_dependencies = Dependencies::On(&[], "dependent")
    });
    assert_rejected(&info, "Dependencies::On with no value references");
}

#[test]
fn units_with_every_base_unit_factor_and_offset() {
    // Once all the toy's units are used, each is written with every non-default attribute in
    // XSD order (kg m s A K mol cd rad factor offset), defaults omitted.
    let info = with_variable(&TOY, "memory", |v| {
        if let VarType::Real {
            unit, display_unit, ..
        } = &mut v.ty
        {
            *unit = Some("degC");
            *display_unit = Some("degF");
        }
    });
    let info = with_variable(&info, "z", |v| {
        if let VarType::Real { unit, .. } = &mut v.ty {
            *unit = Some("mA");
        }
    });
    let all = Unit::new("all")
        .kg(1)
        .m(2)
        .s(-3)
        .a(-1)
        .k(4)
        .mol(-5)
        .cd(6)
        .rad(-7)
        .factor(0.5)
        .offset(-2.0);
    let info = with_variable(&info, "gain", |v| {
        if let VarType::Real {
            unit, display_unit, ..
        } = &mut v.ty
        {
            *unit = Some("all");
            *display_unit = None;
        }
    });
    let info = ModelInfo {
        units: Vec::leak([TOY_UNITS, &[all]].concat()),
        ..info
    };
    assert_eq!(write::check(&info), Ok(()));
    let xml = write::model_description_xml(&info);
    for expected in [
        "<Unit name=\"degC\">\n      <BaseUnit K=\"1\" offset=\"273.15\"/>\n      \
         <DisplayUnit name=\"degF\" factor=\"1.8\" offset=\"32\"/>\n    </Unit>",
        "<Unit name=\"mA\">\n      <BaseUnit A=\"1\" factor=\"0.001\"/>\n    </Unit>",
        r#"<BaseUnit kg="1" m="2" s="-3" A="-1" K="4" mol="-5" cd="6" rad="-7" factor="0.5" offset="-2"/>"#,
    ] {
        assert!(xml.contains(expected), "missing {expected:?} in\n{xml}");
    }
    // In the order of ModelInfo::units, and only the used ones (`gain` no longer uses `rad`).
    assert!(!xml.contains("<Unit name=\"rad\">"));
    let order: Vec<usize> = ["degC", "mA", "all"]
        .iter()
        .map(|u| xml.find(&format!("<Unit name=\"{u}\">")).unwrap())
        .collect();
    assert!(order.is_sorted(), "{order:?}");
    assert_eq!(BaseUnit::NONE.factor, 1.0);
    assert_eq!(Unit::new("x").base, BaseUnit::NONE);
}

#[test]
fn check_rejects_inconsistent_units() {
    let units = |units: &'static [Unit]| ModelInfo { units, ..TOY };
    assert_rejected(
        &units(const { &[Unit::new("rad").rad(1), Unit::new("rad").rad(1)] }),
        "Toy: duplicate unit `rad`",
    );
    const TWO_DEG: &[DisplayUnit] = &[
        DisplayUnit::new("deg", DEG_PER_RAD),
        DisplayUnit::new("deg", 1.0),
    ];
    assert_rejected(
        &units(const { &[Unit::new("rad").rad(1).display_units(TWO_DEG)] }),
        "unit `rad`: duplicate display unit `deg`",
    );
    assert_rejected(
        &units(const { &[Unit::new("rad").rad(1).factor(0.0)] }),
        "unit `rad`: BaseUnit factor 0 must be finite and non-zero",
    );
    assert_rejected(
        &units(const { &[Unit::new("rad").rad(1).factor(f64::NAN)] }),
        "unit `rad`: BaseUnit factor NaN must be finite and non-zero",
    );
    assert_rejected(
        &units(const { &[Unit::new("rad").offset(f64::INFINITY)] }),
        "unit `rad`: BaseUnit offset inf must be finite",
    );
    const ZERO: &[DisplayUnit] = &[DisplayUnit::new("deg", 0.0)];
    assert_rejected(
        &units(const { &[Unit::new("rad").display_units(ZERO)] }),
        "unit `rad`: display unit `deg`: factor 0 must be finite and non-zero",
    );
    const INF: &[DisplayUnit] = &[DisplayUnit::new("deg", f64::INFINITY)];
    assert_rejected(
        &units(const { &[Unit::new("rad").display_units(INF)] }),
        "unit `rad`: display unit `deg`: factor inf must be finite and non-zero",
    );
    const NAN_OFFSET: &[DisplayUnit] = &[DisplayUnit::new("deg", DEG_PER_RAD).offset(f64::NAN)];
    assert_rejected(
        &units(const { &[Unit::new("rad").display_units(NAN_OFFSET)] }),
        "unit `rad`: display unit `deg`: offset NaN must be finite",
    );
    // A unit a variable names must be among the model's own units.
    assert_rejected(
        &units(&[]),
        "unit `rad` is not defined in the model's units",
    );
}
