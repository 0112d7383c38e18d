//! The FMI 3.0 `modelDescription.xml` writer and checker (`model_description::fmi3`) on the
//! shared toy model (`fmi2-toy`: every kind of variable, an Enumeration, a Boolean, a
//! discrete output, a calculated parameter, a local state, units used and unused): the
//! structural facts of FMI 3.0.2 §2.4 (`fmi3_facts`), and the FMI 3.0 rules `fmi3::check`
//! adds to the FMI 2.0 ones, each made to fail in a copy of the table.
//!
//! The three FMUs' FMI 3.0 XML is checked the same way by `fmu-registry/tests/fresh.rs`.

mod fmi3_facts;

use fmi2_toy::{TOY, vr};
use fmi3_facts::{assert_fmi3_facts, elements};
use model_description::fmi3::{self, TIME_VALUE_REFERENCE};
use model_description::{Causality, ModelInfo, Variable, write};

/// The generation tool written into the test's XML.
const TOOL: &str = "fmi2-toy";

/// A value reference no row of the toy uses.
const FREE_VR: u32 = 12;

/// `info` with `rows` in place of its variables (leaked: the tables are `'static`).
fn with_rows(info: &ModelInfo, rows: Vec<Variable>) -> ModelInfo {
    ModelInfo {
        variables: Vec::leak(rows),
        ..*info
    }
}

/// The toy with `mode` moved off the value reference it shares with `z` (FMI 2.0 allows one
/// value reference per base type, FMI 3.0 one overall).
fn toy_fmi3() -> ModelInfo {
    let rows = TOY
        .variables
        .iter()
        .map(|v| match v.name {
            "mode" => Variable {
                value_reference: FREE_VR,
                ..*v
            },
            _ => *v,
        })
        .collect();
    with_rows(&TOY, rows)
}

#[test]
fn the_free_value_reference_is_free() {
    assert!(TOY.variables.iter().all(|v| v.value_reference != FREE_VR));
    assert_eq!(
        TOY.variable_by_name("mode").unwrap().value_reference,
        vr::MODE
    );
}

#[test]
fn the_toy_shares_a_value_reference_that_fmi3_refuses() {
    // The FMI 2.0 rules accept the toy; FMI 3.0 refuses exactly the shared 9 (z, mode).
    assert_eq!(write::check(&TOY), Ok(()));
    let errors = fmi3::check(&TOY).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].contains("`mode`") && errors[0].contains("value reference 9 is also used by `z`"),
        "{errors:?}"
    );
    assert_eq!(fmi3::check(&toy_fmi3()), Ok(()));
}

#[test]
fn toy_fmi3_xml_has_the_structure_fmi3_requires() {
    let info = toy_fmi3();
    let fmi2_xml = write::model_description_xml(&info, TOOL);
    let xml = fmi3::model_description_xml(&info, TOOL);
    assert_fmi3_facts(&info, &fmi2_xml, &xml, TIME_VALUE_REFERENCE);
}

#[test]
fn toy_fmi3_xml_has_its_enumeration_boolean_and_state() {
    let info = toy_fmi3();
    let all = elements(&fmi3::model_description_xml(&info, TOOL));
    let var = |name: &str| {
        all.iter()
            .find(|e| e.parent == "ModelVariables" && e.get("name") == Some(name))
            .unwrap_or_else(|| panic!("no variable {name}"))
    };
    // The enumeration: its type with both items, the variable by declaredType, start 1.
    let ty = all.iter().find(|e| e.name == "EnumerationType").unwrap();
    assert_eq!(ty.get("name"), Some("Mode"));
    let items: Vec<(&str, &str)> = all
        .iter()
        .filter(|e| e.name == "Item" && e.parent == "EnumerationType")
        .map(|e| (e.get("name").unwrap(), e.get("value").unwrap()))
        .collect();
    assert_eq!(items, [("a", "1"), ("b", "2")]);
    let mode = var("mode");
    assert_eq!(mode.name, "Enumeration");
    assert_eq!(
        (mode.get("declaredType"), mode.get("start")),
        (Some("Mode"), Some("1"))
    );
    // The Boolean switch and the Integer switch.
    let hold = var("hold");
    assert_eq!(
        (hold.name.as_str(), hold.get("start")),
        ("Boolean", Some("false"))
    );
    let n = var("n");
    assert_eq!(
        (n.name.as_str(), n.get("min"), n.get("max"), n.get("start")),
        ("Int32", Some("1"), Some("5"), Some("3"))
    );
    // The state x is named by value reference (6), not by its index (also 6 in the FMI 2.0
    // table order: so compare with the value reference the table gives x).
    let der = var("der(x)");
    assert_eq!(der.get("derivative"), Some(vr::X.to_string().as_str()));
    // An input: initial="exact" (FMI 3.0's only value for inputs), its start.
    let u = var("u");
    assert_eq!(
        (u.get("initial"), u.get("start")),
        (Some("exact"), Some("0"))
    );
    // The discrete output z with initial="exact" and start.
    let z = var("z");
    assert_eq!(
        (z.get("variability"), z.get("initial"), z.get("start")),
        (Some("discrete"), Some("exact"), Some("0"))
    );
}

#[test]
fn fmi3_check_refuses_what_fmi3_forbids() {
    let base = toy_fmi3();
    let change = |name: &str, f: &dyn Fn(Variable) -> Variable| -> Vec<String> {
        let rows = base
            .variables
            .iter()
            .map(|v| if v.name == name { f(*v) } else { *v })
            .collect();
        fmi3::check(&with_rows(&base, rows)).unwrap_err()
    };
    let has = |errors: &[String], text: &str| {
        assert!(
            errors.iter().any(|e| e.contains(text)),
            "expected `{text}` in {errors:?}"
        );
    };
    // The independent variable's value reference and name are taken.
    has(
        &change("k", &|v| Variable {
            value_reference: TIME_VALUE_REFERENCE,
            ..v
        }),
        "is the independent variable `time`'s",
    );
    has(
        &change("k", &|v| Variable { name: "time", ..v }),
        "the name `time` is the independent variable's",
    );
    // A second independent variable.
    has(
        &change("u", &|v| Variable {
            causality: Causality::Independent,
            ..v
        }),
        "causality=independent",
    );
    // A value reference shared across types.
    has(
        &change("hold", &|v| Variable {
            value_reference: vr::K,
            ..v
        }),
        "is also used by `k`",
    );
    // The FMI 2.0 rules still apply (here: a start value on a calculated output).
    let y = base.variable_by_name("y").unwrap();
    let mut ty = y.ty;
    if let model_description::VarType::Real { start, .. } = &mut ty {
        *start = Some(1.0);
    }
    has(
        &change("y", &|v| Variable { ty, ..v }),
        "start value is not allowed",
    );
}
