//! The `modelDescription.xml` writer and checker on the shared toy model (`fmi2-toy`, every
//! kind of variable, an enumeration, units used and unused): the toy's XML has its type
//! definitions, units and dependencies and parses back to the table; `write::check` accepts
//! the table and rejects each mistake of docs/design/fmi2-export.md §10 made in a copy of it.

mod parse_back;

use fmi2_toy::variables::UNITS as TOY_UNITS;
use fmi2_toy::{TOY, vr};
use model_description::{
    BaseUnit, DEG_PER_RAD, Dependencies, DisplayUnit, Initial, ModelInfo, Unit, VarType,
    Variability, Variable, write,
};
use parse_back::assert_parses_back;

/// The generation tool written into the test's XML.
const TOOL: &str = "fmi2-toy";

/// A Real type with `start` and nothing else.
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

#[test]
fn the_toy_passes_check() {
    assert_eq!(write::check(&TOY), Ok(()));
}

#[test]
fn toy_xml_has_type_definitions_and_dependencies() {
    let xml = write::model_description_xml(&TOY, TOOL);
    // Table order (1-based indices): u, y, k, g, c, x, step, z, v, n, mode, hold, der(x).
    for expected in [
        r#"(FMI &amp; &lt;XML&gt; edge cases)""#,
        "<TypeDefinitions>\n    <SimpleType name=\"Mode\" description=\"Integration method\">\n      \
         <Enumeration>\n        <Item name=\"a\" value=\"1\" description=\"Explicit Euler, n sub-steps\"/>",
        r#"<Enumeration declaredType="Mode" start="1"/>"#,
        r#"<Integer min="1" max="5" start="3"/>"#,
        r#"<Boolean start="false"/>"#,
        r#"min="1e-9""#,
        // y = g x + v: direct feedthrough from v (index 9) only.
        r#"<Unknown index="2" dependencies="9" dependenciesKind="dependent"/>"#,
        r#"<Unknown index="8" dependencies=""/>"#,
        // Only the calculated output, the calculatedParameter and (Model Exchange) the
        // calculated state x and its derivative, sorted, with their knowns in Initialization
        // Mode (inputs, initial="exact" variables: g and v; k and step; none: x starts at 0);
        // not the exact `z`.
        "<InitialUnknowns>\n      \
         <Unknown index=\"2\" dependencies=\"4 9\" dependenciesKind=\"dependent dependent\"/>\n      \
         <Unknown index=\"5\" dependencies=\"3 7\" dependenciesKind=\"dependent dependent\"/>\n      \
         <Unknown index=\"6\" dependencies=\"\"/>\n      \
         <Unknown index=\"13\" dependencies=\"1 3 12\" \
         dependenciesKind=\"dependent dependent dependent\"/>\n    </InitialUnknowns>",
        // Model Exchange: der(x) (index 13, the last row) of the state x (6) and the input u.
        "<Derivatives>\n      \
         <Unknown index=\"13\" dependencies=\"1 6\" dependenciesKind=\"dependent dependent\"/>\n    \
         </Derivatives>",
    ] {
        assert!(xml.contains(expected), "missing {expected:?} in\n{xml}");
    }
    let units = xml.find("<UnitDefinitions>").unwrap();
    let types = xml.find("<TypeDefinitions>").unwrap();
    let logs = xml.find("<LogCategories>").unwrap();
    assert!(units < types && types < logs);
    // Only the four units the toy uses are defined (not degC, mA).
    assert_eq!(xml.matches("<Unit ").count(), 4);
    assert!(!xml.contains("degC") && !xml.contains("mA"));
    assert!(xml.contains(
        "<Unit name=\"rad\">\n      <BaseUnit rad=\"1\"/>\n      \
         <DisplayUnit name=\"deg\" factor=\"57.29577951308232\"/>\n    </Unit>"
    ));
    assert!(!xml.contains("canHandleMultipleSetPerTimeInstant"));
    assert!(!xml.contains("generationDateAndTime"));
    assert_parses_back(&TOY, &xml);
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
    let info = with_variable(&TOY, "k", |v| v.variability = Variability::Continuous);
    assert_rejected(
        &info,
        "illegal combination causality=parameter, variability=continuous",
    );
    let info = with_variable(&TOY, "y", |v| v.variability = Variability::Tunable);
    assert_rejected(
        &info,
        "illegal combination causality=output, variability=tunable",
    );
    let info = with_variable(&TOY, "k", |v| v.initial = Some(Initial::Calculated));
    assert_rejected(
        &info,
        "initial=calculated is not allowed for causality=parameter",
    );
    let info = with_variable(&TOY, "n", |v| v.variability = Variability::Continuous);
    assert_rejected(&info, "only Real variables can be continuous");
}

#[test]
fn check_rejects_a_duplicate_name_or_value_reference() {
    let info = with_variable(&TOY, "g", |v| v.name = "k");
    assert_rejected(&info, "variable `k`: duplicate name");
    let info = with_variable(&TOY, "g", |v| v.value_reference = vr::K);
    assert_rejected(
        &info,
        "value reference 3 of base type Real is also used by `k`",
    );
    // Value references only need to be unique per base type (the toy's `mode` shares 9 with `z`).
    let info = with_variable(&TOY, "mode", |v| v.value_reference = 2);
    assert_eq!(write::check(&info), Ok(()));
}

#[test]
fn check_rejects_unknown_units() {
    let info = with_variable(&TOY, "k", |v| {
        if let VarType::Real { unit, .. } = &mut v.ty {
            *unit = Some("lb");
        }
    });
    assert_rejected(&info, "unit `lb` is not defined");
    let info = with_variable(&TOY, "y", |v| {
        if let VarType::Real { display_unit, .. } = &mut v.ty {
            *display_unit = Some("mm");
        }
    });
    assert_rejected(&info, "displayUnit `mm` is not a display unit of `rad`");
}

#[test]
fn check_rejects_an_input_with_initial() {
    let info = with_variable(&TOY, "u", |v| v.initial = Some(Initial::Exact));
    assert_rejected(&info, "initial=exact is not allowed for causality=input");
}

#[test]
fn check_rejects_missing_or_extra_starts() {
    let info = with_variable(&TOY, "k", |v| {
        if let VarType::Real { start, .. } = &mut v.ty {
            *start = None;
        }
    });
    assert_rejected(
        &info,
        "variable `k`: a start value is required for causality=parameter",
    );
    let info = with_variable(&TOY, "y", |v| v.ty = real(Some(0.0)));
    assert_rejected(
        &info,
        "variable `y`: a start value is not allowed for causality=output, initial=calculated",
    );
    let info = with_variable(&TOY, "v", |v| v.ty = real(None));
    assert_rejected(
        &info,
        "variable `v`: a start value is required for causality=input",
    );
}

#[test]
fn check_rejects_bad_values() {
    let info = with_variable(&TOY, "step", |v| {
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
        v.dependencies = Dependencies::On(&[vr::STEP], "dependent")
    });
    assert_rejected(&info, "depends on `step`, which is not an input");
    let info = with_variable(&TOY, "y", |v| {
        v.dependencies = Dependencies::On(&[99], "dependent")
    });
    assert_rejected(&info, "dependency on unknown value reference 99");
    let info = with_variable(&TOY, "u", |v| v.dependencies = Dependencies::None);
    assert_rejected(
        &info,
        "only outputs and state derivatives can have dependencies",
    );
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
    let info = with_variable(&TOY, "c", |v| {
        v.initial_dependencies = Dependencies::NotListed
    });
    assert_rejected(&info, "variable `c`: initial dependencies not declared");
    // Only the initial unknowns have initial dependencies: not the exact output `z`.
    let info = with_variable(&TOY, "z", |v| v.initial_dependencies = Dependencies::None);
    assert_rejected(&info, "only initial unknowns");
    // The knowns of Initialization Mode: inputs and initial="exact" variables; not another
    // initial unknown (the calculated parameter `c`), nor a calculated output.
    let info = with_variable(&TOY, "y", |v| {
        v.initial_dependencies = Dependencies::On(&[vr::C], "dependent")
    });
    assert_rejected(
        &info,
        "initial dependencies: depends on `c`, which is not an input, a variable with \
         initial=exact",
    );
    // `fixed`, `tunable`, `discrete` are not for InitialUnknowns; `constant` only for Reals.
    let info = with_variable(&TOY, "y", |v| {
        v.initial_dependencies = Dependencies::On(&[vr::V], "fixed")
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
        v.dependencies = Dependencies::On(&[vr::V], "constant");
    });
    assert_rejected(
        &info,
        "dependencies: dependenciesKind `constant` is only for Real unknowns",
    );
    let info = with_variable(&TOY, "c", |v| {
        v.initial_dependencies = Dependencies::On(&[vr::K, vr::K], "dependent")
    });
    assert_rejected(&info, "dependency on value reference 3 listed twice");
    let info = with_variable(&TOY, "c", |v| {
        v.initial_dependencies = Dependencies::On(&[], "dependent")
    });
    assert_rejected(&info, "Dependencies::On with no value references");
}

#[test]
fn units_with_every_base_unit_factor_and_offset() {
    // Once all the toy's units are used, each is written with every non-default attribute in
    // XSD order (kg m s A K mol cd rad factor offset), defaults omitted.
    let info = with_variable(&TOY, "x", |v| {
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
    let info = with_variable(&info, "step", |v| {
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
    let xml = write::model_description_xml(&info, TOOL);
    for expected in [
        "<Unit name=\"degC\">\n      <BaseUnit K=\"1\" offset=\"273.15\"/>\n      \
         <DisplayUnit name=\"degF\" factor=\"1.8\" offset=\"32\"/>\n    </Unit>",
        "<Unit name=\"mA\">\n      <BaseUnit A=\"1\" factor=\"0.001\"/>\n    </Unit>",
        r#"<BaseUnit kg="1" m="2" s="-3" A="-1" K="4" mol="-5" cd="6" rad="-7" factor="0.5" offset="-2"/>"#,
    ] {
        assert!(xml.contains(expected), "missing {expected:?} in\n{xml}");
    }
    // In the order of ModelInfo::units, and only the used ones (`step` no longer uses `s`).
    assert!(!xml.contains("<Unit name=\"s\">"));
    let order: Vec<usize> = ["rad/s", "rad", "1/s", "degC", "mA", "all"]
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
    // The toy's other units missing makes more errors; each assertion looks for its own.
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
