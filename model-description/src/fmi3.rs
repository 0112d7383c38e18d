//! Renders a [`ModelInfo`] as an FMI 3.0 `modelDescription.xml` (Model Exchange when
//! [`ModelInfo::model_exchange`] says so, and Co-Simulation), from the same tables as the FMI
//! 2.0 writer ([`crate::write`]), and checks the FMI 3.0 rules those tables must also satisfy.
//!
//! The rules come from the FMI 3.0.2 standard (§2.4: root attributes, the interface
//! elements' capability flags, variables by type, the causality/variability/initial table,
//! `start`, `<ModelStructure>`), from FMPy's `validate_fmu` for FMI 3.0 and from the
//! `fmi-schema` 0.8 FMI 3.0 parser (strict: unknown attributes and children are errors).
//! What differs from the FMI 2.0 XML, and why, is `docs/design/fmi3.md`, section
//! "modelDescription.xml".
//!
//! The module is behind the feature `fmi3` of this crate: the FMI 2.0 cdylibs link the crate
//! and must stay byte-identical, and this code in their build changes their bytes.
//!
//! # The translation, row by row
//!
//! - One element per variable, named after its FMI 3.0 type (no `<ScalarVariable>`
//!   wrapper): Real → `<Float64>`, Integer → `<Int32>`, Boolean → `<Boolean>`, Enumeration
//!   → `<Enumeration declaredType>` (accessed with `fmi3GetInt64`/`fmi3SetInt64`). The
//!   tables have no String variable.
//! - The same name, value reference, description, causality, variability, bounds and start;
//!   `initial` as the table says, and `initial="exact"` on inputs (FMI 3.0 §2.4.7.4 gives
//!   inputs `exact` as their only value; FMI 2.0 forbade the attribute there).
//! - The same units and display units, through a `<Float64Type>` per unit and display unit
//!   (`declaredType`, [`float64_type`]): the `fmi` crate's reader refuses them on `<Float64>`.
//! - First of all, the independent variable FMI 3.0 requires (FMPy: "Exactly one independent
//!   variable must be defined"): `time`, value reference [`TIME_VALUE_REFERENCE`].
//! - `derivative` names the state by its value reference (FMI 2.0: by its index).
//! - `<ModelStructure>`: `<Output>`, `<ContinuousStateDerivative>` and `<InitialUnknown>`
//!   by value reference, `dependencies` as value references. The dependencies are the FMI 2.0
//!   XML's, plus `time`: FMI 2.0 (§2.2.8) assumes that every unknown depends on the
//!   independent variable when, as in the FMI 2.0 XML, none is declared; FMI 3.0 declares
//!   `time`, so the same statement needs it in every list ([`dependencies`]).

use std::io;

use crate::write::{
    self, Attrs, Xml, bool_str, causality_name, document, element, empty, format_f64, initial_name,
    is_initial_unknown, variability_name,
};
use crate::{Causality, Dependencies, Initial, LOG_CATEGORIES, ModelInfo, VarType, Variable};

/// The value reference of the independent variable `time` of every FMI 3.0 model description
/// (above the tables' value references, which [`crate::VarIndex`] keeps below
/// [`crate::VR_LIMIT`]).
pub const TIME_VALUE_REFERENCE: u32 = 1000;

/// The name of the independent variable.
pub const TIME_NAME: &str = "time";

/// The description of the independent variable.
pub const TIME_DESCRIPTION: &str = "Simulation time: the independent variable (s); set by \
                                    fmi3EnterInitializationMode's startTime, fmi3DoStep and \
                                    fmi3SetTime";

/// The capability flags of `<ModelExchange>` and `<CoSimulation>` in FMI 3.0 (§2.4.2, §3.4,
/// §4.4), the same for every FMU of the FMI 3.0 front end (`fmi3-export`). Those that FMI 2.0
/// has too take its value ([`crate::capabilities`]).
pub mod capabilities {
    use crate::capabilities as fmi2;

    /// `needsExecutionTool`: the FMUs are self-contained.
    pub const NEEDS_EXECUTION_TOOL: bool = false;
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub const CAN_BE_INSTANTIATED_ONLY_ONCE_PER_PROCESS: bool =
        fmi2::CAN_BE_INSTANTIATED_ONLY_ONCE_PER_PROCESS;
    /// `canGetAndSetFMUState` (FMI 2.0: `canGetAndSetFMUstate`).
    pub const CAN_GET_AND_SET_FMU_STATE: bool = fmi2::CAN_GET_AND_SET_FMU_STATE;
    /// `canSerializeFMUState` (FMI 2.0: `canSerializeFMUstate`).
    pub const CAN_SERIALIZE_FMU_STATE: bool = fmi2::CAN_SERIALIZE_FMU_STATE;
    /// `providesDirectionalDerivatives` (FMI 2.0: `providesDirectionalDerivative`).
    pub const PROVIDES_DIRECTIONAL_DERIVATIVES: bool = fmi2::PROVIDES_DIRECTIONAL_DERIVATIVE;
    /// `providesAdjointDerivatives` (new in FMI 3.0).
    pub const PROVIDES_ADJOINT_DERIVATIVES: bool = false;
    /// `providesPerElementDependencies` (new in FMI 3.0; no arrays).
    pub const PROVIDES_PER_ELEMENT_DEPENDENCIES: bool = false;
    /// `<ModelExchange needsCompletedIntegratorStep>`: the negation of FMI 2.0's
    /// `completedIntegratorStepNotNeeded`.
    pub const NEEDS_COMPLETED_INTEGRATOR_STEP: bool = !fmi2::COMPLETED_INTEGRATOR_STEP_NOT_NEEDED;
    /// `providesEvaluateDiscreteStates` (ME and CS): no clocks, no model partitions.
    pub const PROVIDES_EVALUATE_DISCRETE_STATES: bool = false;
    /// `<CoSimulation canHandleVariableCommunicationStepSize>`.
    pub const CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE: bool =
        fmi2::CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE;
    /// `<CoSimulation maxOutputDerivativeOrder>`: no `fmi3GetOutputDerivatives` values.
    pub const MAX_OUTPUT_DERIVATIVE_ORDER: u32 = fmi2::MAX_OUTPUT_DERIVATIVE_ORDER;
    /// `<CoSimulation recommendedIntermediateInputSmoothness>` (FMI 3.0's successor of
    /// `canInterpolateInputs`): inputs are held over a step.
    pub const RECOMMENDED_INTERMEDIATE_INPUT_SMOOTHNESS: i32 = 0;
    /// `<CoSimulation providesIntermediateUpdate>`: no intermediate update callback.
    pub const PROVIDES_INTERMEDIATE_UPDATE: bool = false;
    /// `<CoSimulation mightReturnEarlyFromDoStep>`: `fmi3DoStep` completes the step.
    pub const MIGHT_RETURN_EARLY_FROM_DO_STEP: bool = false;
    /// `<CoSimulation canReturnEarlyAfterIntermediateUpdate>`.
    pub const CAN_RETURN_EARLY_AFTER_INTERMEDIATE_UPDATE: bool = false;
    /// `<CoSimulation hasEventMode>`: no Event Mode in Co-Simulation (`eventModeUsed` of
    /// `fmi3InstantiateCoSimulation` must be false).
    pub const HAS_EVENT_MODE: bool = false;
}

/// The FMI 3.0 element of a variable's type: `Float64`, `Int32`, `Boolean` or `Enumeration`.
pub const fn type_name(ty: &VarType) -> &'static str {
    match ty {
        VarType::Real { .. } => "Float64",
        VarType::Integer { .. } => "Int32",
        VarType::Boolean { .. } => "Boolean",
        VarType::Enumeration { .. } => "Enumeration",
    }
}

/// The description of a log category in the FMI 3.0 XML: [`LOG_CATEGORIES`]'s, which names
/// the FMI 2.0 status values (`fmi2Warning`, …), with the FMI 3.0 ones (`fmi3Warning`, …).
/// The names are the same in both versions.
pub fn log_category_description(description: &str) -> String {
    description.replace("fmi2", "fmi3")
}

/// The `initial` an FMI 3.0 variable of the table declares: the row's, and `exact` for an
/// input (FMI 3.0 §2.4.7.4: the only value for inputs; FMI 2.0 forbids the attribute there, so
/// the rows leave it out).
pub fn initial(v: &Variable) -> Option<Initial> {
    match (v.causality, v.initial) {
        (Causality::Input, None) => Some(Initial::Exact),
        (_, initial) => initial,
    }
}

/// The FMI 3.0 `dependencies` of an unknown whose FMI 2.0 list is `deps`: `None` for
/// [`Dependencies::NotListed`] (no attribute), otherwise the listed value references, each
/// with its `dependenciesKind`, and [`TIME_VALUE_REFERENCE`] (`dependent`), sorted by value
/// reference.
///
/// The FMI 2.0 XML declares no independent variable, and FMI 2.0.4 §2.2.8 then reads every
/// `<Unknown>` as depending on it ("it is assumed that the Unknown depends explicitly on the
/// independent variable"); FMI 3.0 §2.4.8 lists the independent variable among the knowns
/// of every list, so the FMI 3.0 XML says the same only with `time` written out. The tables
/// cannot say which unknowns are in fact free of time (the plant's are, the trajectory's
/// outputs are not): `docs/design/fmi3.md`.
pub fn dependencies(deps: Dependencies) -> Option<Vec<(u32, &'static str)>> {
    let mut list: Vec<(u32, &'static str)> = match deps {
        Dependencies::NotListed => return None,
        Dependencies::None => Vec::new(),
        Dependencies::On(vrs, kind) => vrs.iter().map(|&vr| (vr, kind)).collect(),
    };
    list.push((TIME_VALUE_REFERENCE, "dependent"));
    list.sort_unstable_by_key(|&(vr, _)| vr);
    Some(list)
}

/// Renders the complete FMI 3.0 `modelDescription.xml`: `<ModelExchange>` when
/// [`ModelInfo::model_exchange`] says so, `<CoSimulation>` always, both with
/// [`ModelInfo::model_identifier`].
///
/// Call [`check`] first: the writer does not judge the table, it only renders it.
pub fn model_description_xml(info: &ModelInfo, generation_tool: &str) -> String {
    document(|w| write_document(w, info, generation_tool))
}

fn write_document(w: &mut Xml, info: &ModelInfo, generation_tool: &str) -> io::Result<()> {
    // §2.4.1: `instantiationToken` replaces `guid` (the same string, which
    // fmi3Instantiate* checks); no `numberOfEventIndicators` (gone in FMI 3.0: the
    // <EventIndicator> elements count them); no generationDateAndTime (reproducible bytes).
    let mut root: Attrs = vec![
        ("fmiVersion", "3.0".to_owned()),
        ("modelName", info.model_name.to_owned()),
        ("instantiationToken", info.guid.to_owned()),
    ];
    if !info.description.is_empty() {
        root.push(("description", info.description.to_owned()));
    }
    if !info.version.is_empty() {
        root.push(("version", info.version.to_owned()));
    }
    root.push(("generationTool", generation_tool.to_owned()));
    root.push(("variableNamingConvention", "flat".to_owned()));

    // Children in XSD order: ModelExchange, CoSimulation, (ScheduledExecution),
    // UnitDefinitions, TypeDefinitions, LogCategories, DefaultExperiment, ModelVariables,
    // ModelStructure.
    element(w, "fmiModelDescription", &root, |w| {
        if info.model_exchange {
            write_model_exchange(w, info)?;
        }
        write_co_simulation(w, info)?;
        write::write_unit_definitions(w, info)?;
        write_type_definitions(w, info)?;
        write_log_categories(w)?;
        write::write_default_experiment(w, info)?;
        write_model_variables(w, info)?;
        write_model_structure(w, info)
    })
}

/// The flags of `fmi3InterfaceType` that `<ModelExchange>` and `<CoSimulation>` share, in XSD
/// order, after `modelIdentifier`.
fn common_capabilities(info: &ModelInfo) -> Attrs {
    use capabilities::*;
    vec![
        ("modelIdentifier", info.model_identifier.to_owned()),
        ("needsExecutionTool", bool_str(NEEDS_EXECUTION_TOOL)),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            bool_str(CAN_BE_INSTANTIATED_ONLY_ONCE_PER_PROCESS),
        ),
        ("canGetAndSetFMUState", bool_str(CAN_GET_AND_SET_FMU_STATE)),
        ("canSerializeFMUState", bool_str(CAN_SERIALIZE_FMU_STATE)),
        (
            "providesDirectionalDerivatives",
            bool_str(PROVIDES_DIRECTIONAL_DERIVATIVES),
        ),
        (
            "providesAdjointDerivatives",
            bool_str(PROVIDES_ADJOINT_DERIVATIVES),
        ),
        (
            "providesPerElementDependencies",
            bool_str(PROVIDES_PER_ELEMENT_DEPENDENCIES),
        ),
    ]
}

/// `<ModelExchange>` (§3.4): every flag written out.
fn write_model_exchange(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    use capabilities::*;
    let mut attrs = common_capabilities(info);
    attrs.push((
        "needsCompletedIntegratorStep",
        bool_str(NEEDS_COMPLETED_INTEGRATOR_STEP),
    ));
    attrs.push((
        "providesEvaluateDiscreteStates",
        bool_str(PROVIDES_EVALUATE_DISCRETE_STATES),
    ));
    empty(w, "ModelExchange", &attrs)
}

/// `<CoSimulation>` (§4.4): every flag written out except `fixedInternalStepSize`, which the
/// FMUs do not have (the plant's internal step is the parameter `max_step`).
fn write_co_simulation(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    use capabilities::*;
    let mut attrs = common_capabilities(info);
    attrs.extend([
        (
            "canHandleVariableCommunicationStepSize",
            bool_str(CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE),
        ),
        (
            "maxOutputDerivativeOrder",
            MAX_OUTPUT_DERIVATIVE_ORDER.to_string(),
        ),
        (
            "recommendedIntermediateInputSmoothness",
            RECOMMENDED_INTERMEDIATE_INPUT_SMOOTHNESS.to_string(),
        ),
        (
            "providesIntermediateUpdate",
            bool_str(PROVIDES_INTERMEDIATE_UPDATE),
        ),
        (
            "mightReturnEarlyFromDoStep",
            bool_str(MIGHT_RETURN_EARLY_FROM_DO_STEP),
        ),
        (
            "canReturnEarlyAfterIntermediateUpdate",
            bool_str(CAN_RETURN_EARLY_AFTER_INTERMEDIATE_UPDATE),
        ),
        ("hasEventMode", bool_str(HAS_EVENT_MODE)),
        (
            "providesEvaluateDiscreteStates",
            bool_str(PROVIDES_EVALUATE_DISCRETE_STATES),
        ),
    ]);
    empty(w, "CoSimulation", &attrs)
}

/// The `<Float64Type>` that carries a Real row's `unit` and `displayUnit`: its name, the
/// unit's name, followed by ` [<displayUnit>]` when it has one. `None` for a Real without a
/// unit, and for the other types.
///
/// FMI 3.0 allows `unit` and `displayUnit` on `<Float64>` itself, but the `fmi` crate's FMI
/// 3.0 reader (`fmi-schema` 0.8, strict) refuses both there and only reads them on a type
/// definition; the Reference FMUs declare their units the same way (`declaredType`).
pub fn float64_type(ty: &VarType) -> Option<String> {
    match *ty {
        VarType::Real {
            unit: Some(unit),
            display_unit,
            ..
        } => Some(match display_unit {
            Some(d) => format!("{unit} [{d}]"),
            None => unit.to_owned(),
        }),
        _ => None,
    }
}

/// `<TypeDefinitions>` (§2.4.6): one `<Float64Type>` per unit and display unit the Real rows
/// use ([`float64_type`], in the order of first use), then one `<EnumerationType>` per
/// enumeration type (FMI 2.0: `<SimpleType><Enumeration>`); omitted when there are none.
fn write_type_definitions(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    let mut float_types: Vec<(String, &str, Option<&str>)> = Vec::new();
    for v in info.variables {
        if let (
            Some(name),
            VarType::Real {
                unit: Some(unit),
                display_unit,
                ..
            },
        ) = (float64_type(&v.ty), v.ty)
            && !float_types.iter().any(|(n, _, _)| *n == name)
        {
            float_types.push((name, unit, display_unit));
        }
    }
    if info.enum_types.is_empty() && float_types.is_empty() {
        return Ok(());
    }
    element(w, "TypeDefinitions", &vec![], |w| {
        for (name, unit, display_unit) in &float_types {
            let mut attrs = vec![("name", name.clone()), ("unit", (*unit).to_owned())];
            attrs.extend(display_unit.map(|d| ("displayUnit", d.to_owned())));
            empty(w, "Float64Type", &attrs)?;
        }
        for ty in info.enum_types {
            let mut attrs = vec![("name", ty.name.to_owned())];
            if !ty.description.is_empty() {
                attrs.push(("description", ty.description.to_owned()));
            }
            element(w, "EnumerationType", &attrs, |w| {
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
            })?;
        }
        Ok(())
    })
}

/// `<LogCategories>`: the names of [`LOG_CATEGORIES`], the descriptions with the FMI 3.0
/// status names ([`log_category_description`]).
fn write_log_categories(w: &mut Xml) -> io::Result<()> {
    element(w, "LogCategories", &vec![], |w| {
        for &(name, description) in LOG_CATEGORIES {
            let attrs = vec![
                ("name", name.to_owned()),
                ("description", log_category_description(description)),
            ];
            empty(w, "Category", &attrs)?;
        }
        Ok(())
    })
}

fn write_model_variables(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    element(w, "ModelVariables", &vec![], |w| {
        // §2.4.7: the independent variable: no `initial`, no `start` (its value is the
        // startTime of fmi3EnterInitializationMode).
        let time = vec![
            ("name", TIME_NAME.to_owned()),
            ("valueReference", TIME_VALUE_REFERENCE.to_string()),
            ("description", TIME_DESCRIPTION.to_owned()),
            ("causality", "independent".to_owned()),
            ("variability", "continuous".to_owned()),
        ];
        empty(w, "Float64", &time)?;
        for v in info.variables {
            write_variable(w, v)?;
        }
        Ok(())
    })
}

fn write_variable(w: &mut Xml, v: &Variable) -> io::Result<()> {
    // Attributes in XSD order: fmi3AbstractVariable (name, valueReference, description,
    // causality, variability), declaredType, initial, then the type's own (min, max, start,
    // derivative). causality, variability and initial are always explicit.
    let mut a: Attrs = vec![
        ("name", v.name.to_owned()),
        ("valueReference", v.value_reference.to_string()),
    ];
    if !v.description.is_empty() {
        a.push(("description", v.description.to_owned()));
    }
    a.push(("causality", causality_name(v.causality).to_owned()));
    a.push(("variability", variability_name(v.variability).to_owned()));
    if let VarType::Enumeration { declared_type, .. } = v.ty {
        a.push(("declaredType", declared_type.to_owned()));
    }
    // The unit and display unit through the type definition ([`float64_type`]).
    a.extend(float64_type(&v.ty).map(|t| ("declaredType", t)));
    if let Some(i) = initial(v) {
        a.push(("initial", initial_name(i).to_owned()));
    }
    match v.ty {
        // An exclusive `min` is still written as `min` (FMI 3.0 has no strict bound either).
        VarType::Real {
            start, min, max, ..
        } => {
            a.extend(min.map(|x| ("min", format_f64(x))));
            a.extend(max.map(|x| ("max", format_f64(x))));
            a.extend(start.map(|x| ("start", format_f64(x))));
            // §2.4.7.5: the state by value reference.
            a.extend(v.derivative.map(|vr| ("derivative", vr.to_string())));
        }
        VarType::Integer { start, min, max } => {
            a.extend(min.map(|x| ("min", x.to_string())));
            a.extend(max.map(|x| ("max", x.to_string())));
            a.extend(start.map(|x| ("start", x.to_string())));
        }
        VarType::Boolean { start } => a.extend(start.map(|x| ("start", bool_str(x)))),
        VarType::Enumeration { start, .. } => {
            a.extend(start.map(|x| ("start", x.to_string())));
        }
    }
    empty(w, type_name(&v.ty), &a)
}

fn write_model_structure(w: &mut Xml, info: &ModelInfo) -> io::Result<()> {
    // §2.4.8, in XSD order: every output (table order); every state derivative (table
    // order: the order of the state vector); the initial unknowns (the approx/calculated
    // outputs, the calculated parameters, the approx/calculated states and state
    // derivatives, each once, table order). No <EventIndicator>: time events only.
    let lists: [(&str, Vec<Attrs>); 3] = [
        (
            "Output",
            info.variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .map(|v| unknown_attrs(v, v.dependencies))
                .collect(),
        ),
        (
            "ContinuousStateDerivative",
            info.variables
                .iter()
                .filter(|v| v.derivative.is_some())
                .map(|v| unknown_attrs(v, v.dependencies))
                .collect(),
        ),
        (
            "InitialUnknown",
            info.variables
                .iter()
                .filter(|v| is_initial_unknown(info, v))
                .map(|v| unknown_attrs(v, v.initial_dependencies))
                .collect(),
        ),
    ];
    if lists.iter().all(|(_, l)| l.is_empty()) {
        return empty(w, "ModelStructure", &vec![]);
    }
    element(w, "ModelStructure", &vec![], |w| {
        for (name, list) in &lists {
            for attrs in list {
                empty(w, name, attrs)?;
            }
        }
        Ok(())
    })
}

/// The attributes of the unknown `v` with its FMI 2.0 dependencies `deps`: `valueReference`,
/// then `dependencies` and `dependenciesKind` as [`dependencies`] gives them (both absent for
/// [`Dependencies::NotListed`], which [`check`] refuses for a listed unknown).
fn unknown_attrs(v: &Variable, deps: Dependencies) -> Attrs {
    let mut attrs = vec![("valueReference", v.value_reference.to_string())];
    if let Some(list) = dependencies(deps) {
        let vrs: Vec<String> = list.iter().map(|(vr, _)| vr.to_string()).collect();
        let kinds: Vec<&str> = list.iter().map(|&(_, kind)| kind).collect();
        attrs.push(("dependencies", vrs.join(" ")));
        attrs.push(("dependenciesKind", kinds.join(" ")));
    }
    attrs
}

/// Checks `info` against the rules of the FMI 3.0 XML: those of [`write::check`] (the FMI
/// 2.0 rules, which the FMI 3.0 XML shares: the causality/variability/initial table for
/// every row but the inputs, which [`initial`] gives `exact`, start values, units, bounds,
/// enumerations, derivatives, dependency lists and kinds), and those FMI 3.0 adds:
///
/// - value references unique over all variables, not per base type (§2.4.7: "unique"; FMPy:
///   "has the same value reference as");
/// - none equal to [`TIME_VALUE_REFERENCE`] and no variable called [`TIME_NAME`];
/// - no independent variable in the table (the writer adds the one FMI 3.0 allows).
pub fn check(info: &ModelInfo) -> Result<(), Vec<String>> {
    let mut errors = write::check(info).err().unwrap_or_default();
    let mut seen: Vec<(u32, &str)> = Vec::new();
    for v in info.variables {
        let mut err = |msg: String| {
            errors.push(format!(
                "{}: variable `{}` (FMI 3.0): {msg}",
                info.model_name, v.name
            ));
        };
        let vr = v.value_reference;
        if let Some(&(_, other)) = seen.iter().find(|&&(x, _)| x == vr) {
            err(format!(
                "value reference {vr} is also used by `{other}` (FMI 3.0 value references are \
                 unique over all types)"
            ));
        }
        seen.push((vr, v.name));
        if vr == TIME_VALUE_REFERENCE {
            err(format!(
                "value reference {vr} is the independent variable `{TIME_NAME}`'s"
            ));
        }
        if v.name == TIME_NAME {
            err(format!(
                "the name `{TIME_NAME}` is the independent variable's"
            ));
        }
        if v.causality == Causality::Independent {
            err(format!(
                "causality=independent: the FMI 3.0 writer declares `{TIME_NAME}` itself"
            ));
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}
