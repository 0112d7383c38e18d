//! The single source of truth for each FMU's interface.
//!
//! Every fact that appears in a `modelDescription.xml` (variables, value references, causality,
//! variability, initial, start values, units, bounds, GUID, capability flags, log categories,
//! default experiment and model structure) is Rust data in this crate. The FMU binaries read
//! the same tables at run time (start values, permissions, bounds) and `xtask` renders the XML
//! from them with [`write::model_description_xml`], so binary and XML cannot drift apart.

pub mod write;

/// The FMI 2.0 base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VarType {
    /// `<Real>`: accessed with `fmi2GetReal`/`fmi2SetReal`.
    Real {
        /// Start value (`None` for calculated variables).
        start: Option<f64>,
        /// Name of a `<Unit>` in [`UNITS`], if any.
        unit: Option<&'static str>,
        /// Name of a `<DisplayUnit>` of that unit, if any.
        display_unit: Option<&'static str>,
        /// Inclusive lower bound enforced by `fmi2SetReal`.
        min: Option<f64>,
        /// Inclusive upper bound enforced by `fmi2SetReal`.
        max: Option<f64>,
    },
    /// `<Integer>`: accessed with `fmi2GetInteger`/`fmi2SetInteger`.
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    /// `<Boolean>`: accessed with `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean { start: Option<bool> },
    /// `<Enumeration>` of a `<SimpleType>` in the model's type definitions; accessed with
    /// `fmi2GetInteger`/`fmi2SetInteger`. Only the declared item values are accepted.
    Enumeration {
        /// Name of the [`EnumType`] in [`ModelInfo::enum_types`].
        declared_type: &'static str,
        start: Option<i32>,
    },
}

/// The FMI 2.0 base types as seen by the get/set functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VarType {
    /// The base type through which the variable is accessed (enumerations use Integer).
    pub const fn base_type(&self) -> BaseType {
        match self {
            VarType::Real { .. } => BaseType::Real,
            VarType::Integer { .. } | VarType::Enumeration { .. } => BaseType::Integer,
            VarType::Boolean { .. } => BaseType::Boolean,
        }
    }
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute (`None` in [`Variable::initial`] means "not written", which
/// is required for inputs and the independent variable).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// Which inputs an output depends on, for `<ModelStructure><Outputs>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dependencies {
    /// Not an output (or no `<Unknown>` entry is written).
    NotListed,
    /// `dependencies=""`: no direct feedthrough from any input.
    None,
    /// Depends on the listed variables (by value reference) with the given kind.
    On(&'static [u32], &'static str),
}

/// One scalar variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub ty: VarType,
    /// For outputs: their input dependencies.
    pub dependencies: Dependencies,
}

/// One item of an enumeration type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnumItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An `<Enumeration>` simple type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [EnumItem],
}

impl EnumType {
    /// True if `value` is one of the declared items.
    pub fn contains(&self, value: i32) -> bool {
        self.items.iter().any(|i| i.value == value)
    }
}

/// A `<Unit>` with its SI base-unit exponents and display units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    /// Exponents of (kg, m, s, rad).
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
    /// `(name, factor)` pairs: display value = factor * value.
    pub display_units: &'static [(&'static str, f64)],
}

/// Degrees per radian, the factor of the `deg` display unit.
pub const DEG_PER_RAD: f64 = 57.295_779_513_082_32;

/// Every unit the two FMUs use.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "s",
        kg: 0,
        m: 0,
        s: 1,
        rad: 0,
        display_units: &[],
    },
    Unit {
        name: "rad",
        kg: 0,
        m: 0,
        s: 0,
        rad: 1,
        display_units: &[("deg", DEG_PER_RAD)],
    },
    Unit {
        name: "rad/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 1,
        display_units: &[("deg/s", DEG_PER_RAD)],
    },
    Unit {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
        rad: 0,
        display_units: &[("mm", 1000.0)],
    },
    Unit {
        name: "kg",
        kg: 1,
        m: 0,
        s: 0,
        rad: 0,
        display_units: &[],
    },
    Unit {
        name: "N.m",
        kg: 1,
        m: 2,
        s: -2,
        rad: 0,
        display_units: &[],
    },
    Unit {
        name: "kg.m2",
        kg: 1,
        m: 2,
        s: 0,
        rad: 0,
        display_units: &[],
    },
    // Viscous friction coefficient: torque per angular rate, N.m.s/rad = kg.m2/s (Table 1).
    Unit {
        name: "kg.m2/s",
        kg: 1,
        m: 2,
        s: -1,
        rad: 0,
        display_units: &[],
    },
    Unit {
        name: "1/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 0,
        display_units: &[],
    },
    // PID gains on the joint-angle error in rad (controller): Kp, Ki, Kd.
    Unit {
        name: "N.m/rad",
        kg: 1,
        m: 2,
        s: -2,
        rad: -1,
        display_units: &[],
    },
    Unit {
        name: "N.m/(rad.s)",
        kg: 1,
        m: 2,
        s: -3,
        rad: -1,
        display_units: &[],
    },
    Unit {
        name: "N.m.s/rad",
        kg: 1,
        m: 2,
        s: -1,
        rad: -1,
        display_units: &[],
    },
];

/// The log categories both FMUs declare in `<LogCategories>` (name, description).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Lifecycle calls: instantiation, initialization, reset, FMU state",
    ),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logStatusDiscard", "Calls that return fmi2Discard"),
    (
        "logStatusError",
        "Calls that return fmi2Error (always logged)",
    ),
    (
        "logStatusFatal",
        "Calls that return fmi2Fatal (never returned by these FMUs)",
    ),
    ("logAll", "Everything above"),
];

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Everything that describes one FMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// C identifier; also the shared library's base name in `binaries/<platform>/`.
    pub model_identifier: &'static str,
    /// The GUID written in the XML and checked by `fmi2Instantiate`.
    pub guid: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub default_experiment: DefaultExperiment,
    pub enum_types: &'static [EnumType],
    /// All variables, in the order of `<ModelVariables>` (1-based index = position + 1).
    pub variables: &'static [Variable],
}

impl ModelInfo {
    /// The variable with value reference `vr` and base type `base`, if any.
    ///
    /// Value references are unique per base type (FMI 2.0 §2.2.7); ours are unique overall.
    /// This searches the table; a hot path uses a [`VarIndex`] built from
    /// [`ModelInfo::variables`] instead (same answers, constant time).
    pub fn variable(&self, vr: u32, base: BaseType) -> Option<&'static Variable> {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.ty.base_type() == base)
    }

    /// The variable called `name`, if any.
    pub fn variable_by_name(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The enumeration type called `name`, if any.
    pub fn enum_type(&self, name: &str) -> Option<&'static EnumType> {
        self.enum_types.iter().find(|t| t.name == name)
    }

    /// 1-based `<ScalarVariable>` index of the variable with value reference `vr`.
    pub fn index_of(&self, vr: u32) -> Option<usize> {
        self.variables
            .iter()
            .position(|v| v.value_reference == vr)
            .map(|i| i + 1)
    }
}

/// Value references of a table indexed by [`VarIndex`] must be below this.
pub const VR_LIMIT: usize = 128;

/// Number of [`BaseType`]s (the first index of [`VarIndex`]'s slots).
const N_BASE_TYPES: usize = 4;

/// Constant-time lookup of a variable by value reference and base type: the same answers
/// as [`ModelInfo::variable`] on the table it was built from, without a search.
///
/// Built by the `const fn` [`VarIndex::new`] from the variable table itself, so it is derived
/// data, not a second source of truth: `const I: VarIndex = VarIndex::new(VARIABLES);`
/// fails to compile (the const evaluation panics) if a value reference is `>= VR_LIMIT`, if
/// two variables of one base type share a value reference, or if there are more than 254
/// variables.
#[derive(Clone, Copy)]
pub struct VarIndex {
    variables: &'static [Variable],
    /// `slots[base as usize][vr]`: 1 + the position in `variables` of the variable with that
    /// base type and value reference; 0: none.
    slots: [[u8; VR_LIMIT]; N_BASE_TYPES],
}

impl std::fmt::Debug for VarIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VarIndex")
            .field("variables", &self.variables.len())
            .finish_non_exhaustive()
    }
}

impl VarIndex {
    /// The index of `variables`.
    ///
    /// # Panics
    /// If a value reference is `>= VR_LIMIT`, a value reference occurs twice within one base
    /// type, or there are more than 254 variables. In a `const` this is a compile error.
    pub const fn new(variables: &'static [Variable]) -> VarIndex {
        assert!(
            variables.len() < u8::MAX as usize,
            "VarIndex: more than 254 variables"
        );
        let mut slots = [[0u8; VR_LIMIT]; N_BASE_TYPES];
        let mut i = 0;
        while i < variables.len() {
            let v = &variables[i];
            assert!(
                v.value_reference < VR_LIMIT as u32,
                "VarIndex: a value reference is >= VR_LIMIT"
            );
            let vr = v.value_reference as usize;
            let base = v.ty.base_type() as usize;
            assert!(
                slots[base][vr] == 0,
                "VarIndex: two variables of one base type share a value reference"
            );
            // Lossless: i < variables.len() < 255 (asserted above).
            slots[base][vr] = (i + 1) as u8;
            i += 1;
        }
        VarIndex { variables, slots }
    }

    /// The variable with value reference `vr` and base type `base`, if any (as
    /// [`ModelInfo::variable`]).
    pub const fn get(&self, vr: u32, base: BaseType) -> Option<&'static Variable> {
        if vr >= VR_LIMIT as u32 {
            return None;
        }
        match self.slots[base as usize][vr as usize] {
            0 => None,
            p => Some(&self.variables[p as usize - 1]),
        }
    }

    /// The table the index was built from.
    pub const fn variables(&self) -> &'static [Variable] {
        self.variables
    }
}

/// The capability flags of `<CoSimulation>` shared by both FMUs (FMI 2.0 §4.3.1).
pub mod capabilities {
    pub const CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE: bool = true;
    pub const CAN_INTERPOLATE_INPUTS: bool = false;
    pub const MAX_OUTPUT_DERIVATIVE_ORDER: u32 = 0;
    pub const CAN_RUN_ASYNCHRONUOUSLY: bool = false;
    pub const CAN_BE_INSTANTIATED_ONLY_ONCE_PER_PROCESS: bool = false;
    pub const CAN_NOT_USE_MEMORY_MANAGEMENT_FUNCTIONS: bool = true;
    pub const CAN_GET_AND_SET_FMU_STATE: bool = true;
    pub const CAN_SERIALIZE_FMU_STATE: bool = true;
    pub const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;
}
