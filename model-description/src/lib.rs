//! The single source of truth for each FMU's interface.
//!
//! Every fact that appears in a `modelDescription.xml` (variables, value references, causality,
//! variability, initial, start values, units, bounds, GUID, capability flags, log categories,
//! default experiment and model structure) is Rust data in this crate. The FMU binaries read
//! the same tables at run time (start values, permissions, bounds) and `xtask` renders the XML
//! from them with [`write::model_description_xml`], so binary and XML cannot drift apart.

pub mod units;
pub mod write;

/// `a == b` in a `const fn` (the tables are `const`, and `str`'s `==` is not a `const`
/// operation on the supported toolchain): the lookups by name that the variable macro and
/// the system tables make at compile time.
pub const fn const_str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The FMI 2.0 base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VarType {
    /// `<Real>`: accessed with `fmi2GetReal`/`fmi2SetReal`.
    Real {
        /// Start value (`None` for calculated variables).
        start: Option<f64>,
        /// Name of a `<Unit>` in [`ModelInfo::units`], if any.
        unit: Option<&'static str>,
        /// Name of a `<DisplayUnit>` of that unit, if any.
        display_unit: Option<&'static str>,
        /// Lower bound enforced by `fmi2SetReal` (and written as `min`).
        min: Option<f64>,
        /// Inclusive upper bound enforced by `fmi2SetReal`.
        max: Option<f64>,
        /// The lower bound is strict: `x > min` (e.g. a time constant that must be positive).
        /// FMI 2.0 has no exclusive bound, so the XML still says `min`; the description should
        /// say "(> min)". Requires `min`.
        min_exclusive: bool,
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

    /// A `<Real>` with the given `start`, `unit`, `displayUnit` and inclusive lower bound
    /// `min` (`x >= min`), and no upper bound (`max: None`, `min_exclusive: false`).
    pub const fn real(
        start: Option<f64>,
        unit: Option<&'static str>,
        display_unit: Option<&'static str>,
        min: Option<f64>,
    ) -> VarType {
        VarType::Real {
            start,
            unit,
            display_unit,
            min,
            max: None,
            min_exclusive: false,
        }
    }

    /// A `<Real>` that must be `> 0` (a time constant, a bandwidth, a length): `start`,
    /// `unit`, no `displayUnit`, `min = 0` exclusive ([`VarType::Real::min_exclusive`]), no
    /// upper bound. The description should say "(> 0)".
    pub const fn positive(start: f64, unit: Option<&'static str>) -> VarType {
        VarType::Real {
            start: Some(start),
            unit,
            display_unit: None,
            min: Some(0.0),
            max: None,
            min_exclusive: true,
        }
    }

    /// A `<Real>` angle: `unit = "rad"`, `displayUnit = "deg"`, the given `start`, and
    /// `|x| <= limit` (`min = -limit`, `max = limit`, both inclusive).
    pub const fn angle(start: f64, limit: f64) -> VarType {
        VarType::Real {
            start: Some(start),
            unit: Some("rad"),
            display_unit: Some("deg"),
            min: Some(-limit),
            max: Some(limit),
            min_exclusive: false,
        }
    }

    /// An `<Integer>` with the given `start` and the inclusive bounds `min..=max`.
    pub const fn integer(start: i32, min: i32, max: i32) -> VarType {
        VarType::Integer {
            start: Some(start),
            min: Some(min),
            max: Some(max),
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

/// The knowns an unknown of `<ModelStructure>` depends on (FMI 2.0.4 §2.2.8, attributes
/// `dependencies` and `dependenciesKind` of `<Unknown>`), for one of its two lists: a
/// variable's [`Variable::dependencies`] (its `<Outputs>` entry) and
/// [`Variable::initial_dependencies`] (its `<InitialUnknowns>` entry).
///
/// # What FMI 2.0 says, and what the tables declare
///
/// - **Absent means everything.** Without a `dependencies` attribute "it must be assumed that
///   the Unknown depends on all Knowns"; an empty list means it depends on none. An importer
///   that finds algebraic loops (OMSimulator, SSP tools) then sees a loop through every
///   output of an FMU without feedthrough: so [`write::check`] requires
///   every listed unknown of these tables to declare its list ([`Dependencies::None`] or
///   [`Dependencies::On`]), and [`Dependencies::NotListed`] is only for variables without an
///   entry in that list.
/// - **`<Outputs>`**: every output, with what it depends on *at a communication point*
///   without a step in between (CS: set an input, read the output). The knowns there are the
///   inputs, the continuous-time states and the independent variable; a Co-Simulation FMU
///   with `providesDirectionalDerivative="false"` does not list the states, so only inputs
///   (and the independent variable, which these FMUs do not expose) can appear. The list is
///   the union over every parameter setting, since the XML cannot depend on them: an input
///   that acts directly on the output for some setting is listed (the controller's external
///   reference acts directly only with `reference = 2` and no reference filter), and one that
///   never does is not (the plant's torques act on its outputs only through a step).
///   `dependenciesKind` may be `dependent`, or for Real unknowns `constant`, `fixed`,
///   `tunable` or `discrete`.
/// - **`<InitialUnknowns>`** (for Co-Simulation without `<Derivatives>`): the outputs with
///   `initial = "approx"` or `"calculated"` and the calculated parameters (exactly those,
///   [`write::is_initial_unknown`]), with what each depends
///   on *in Initialization Mode*: what a master may set between
///   `fmi2EnterInitializationMode` and reading the unknown. Those knowns are the inputs, the
///   variables with `initial = "exact"` (here the parameters: physical parameters, start
///   values, switches) and the independent variable (start time), which is not listed when,
///   as here, there is no `causality = "independent"` variable (it is then assumed to be a
///   dependency of every unknown). `dependenciesKind` may only be `dependent`, or for a Real
///   unknown `constant` (`c · v` with `c` fixed before `fmi2EnterInitializationMode`; the
///   factors `fixed`, `tunable`, `discrete` belong to the other lists).
///
/// "Depends" is structural and exact: the unknown changes with the known for some values of
/// the other knowns (it is a function of it, not of its value at one point), and it is not
/// listed when it cannot change whatever the other knowns are. A known that only decides
/// whether the parameters are valid (an invalid set shows zero torques in Initialization Mode
/// and is refused by `fmi2ExitInitializationMode`) is no dependency: the FMU is defined for
/// valid parameter sets. `integration-tests/tests/dependencies.rs` checks both directions on
/// the packaged binaries with finite differences.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dependencies {
    /// No entry in this list (not an output, or not an initial unknown).
    NotListed,
    /// `dependencies=""`: depends on none of the knowns (for an output: no direct
    /// feedthrough from any input).
    None,
    /// Depends on exactly the listed knowns (by value reference), each with the given
    /// `dependenciesKind`.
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
    /// For outputs: the inputs they depend on at a communication point
    /// (`<ModelStructure><Outputs>`; [`Dependencies`]).
    pub dependencies: Dependencies,
    /// For initial unknowns (outputs with `initial` approx or calculated, calculated
    /// parameters): the inputs and `initial = "exact"` variables they depend on in
    /// Initialization Mode (`<ModelStructure><InitialUnknowns>`; [`Dependencies`]).
    pub initial_dependencies: Dependencies,
    /// For the derivative of a continuous state (Model Exchange): the value reference of that
    /// state (the `derivative` attribute names its 1-based index). Its
    /// [`Variable::dependencies`] are then the states and inputs it depends on in
    /// `<ModelStructure><Derivatives>`.
    pub derivative: Option<u32>,
}

/// Row constructors for the FMUs' variable tables. Each sets `value_reference: 0` (the
/// `declare_variables!` macro of `fmi2-export` fills in the real one) and, unless it says
/// otherwise, `dependencies` and `initial_dependencies` to [`Dependencies::NotListed`] (no
/// entry in `<ModelStructure>`; an output or an initial unknown must declare its lists with
/// [`Variable::with_dependencies`] and [`Variable::with_initial_dependencies`]).
impl Variable {
    /// A variable with FMI 2.0's default attributes: `causality = "local"`,
    /// `variability = "continuous"`, no `initial`. The other constructors start from it and
    /// set what differs (struct update syntax: `Variable { initial: …, ..Variable::new(…) }`).
    pub const fn new(name: &'static str, description: &'static str, ty: VarType) -> Variable {
        Variable {
            name,
            value_reference: 0,
            description,
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: None,
            ty,
            dependencies: Dependencies::NotListed,
            initial_dependencies: Dependencies::NotListed,
            derivative: None,
        }
    }

    /// An input: `causality = "input"`, `variability = "continuous"`, no `initial` (FMI 2.0
    /// forbids it for inputs, which need a start value in `ty`).
    pub const fn input(name: &'static str, description: &'static str, ty: VarType) -> Variable {
        Variable {
            causality: Causality::Input,
            ..Variable::new(name, description, ty)
        }
    }

    /// A continuous Real output the model calculates: `causality = "output"`,
    /// `variability = "continuous"`, `initial = "calculated"`, no start value, the given
    /// `unit` and `displayUnit`, no bounds; `dependencies = ""` (no direct feedthrough from
    /// any input; set others with [`Variable::with_dependencies`]). Being calculated, it is an
    /// initial unknown: its knowns in Initialization Mode are left to declare with
    /// [`Variable::with_initial_dependencies`].
    pub const fn output(
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        display_unit: Option<&'static str>,
    ) -> Variable {
        let ty = VarType::real(None, Some(unit), display_unit, None);
        Variable {
            causality: Causality::Output,
            initial: Some(Initial::Calculated),
            dependencies: Dependencies::None,
            ..Variable::new(name, description, ty)
        }
    }

    /// A parameter fixed at instantiation: `causality = "parameter"`, `variability = "fixed"`,
    /// `initial = "exact"` (the start value in `ty` is the default).
    pub const fn parameter(name: &'static str, description: &'static str, ty: VarType) -> Variable {
        Variable {
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            ..Variable::new(name, description, ty)
        }
    }

    /// An Integer switch: a [`Variable::parameter`] (fixed, exact) of type
    /// [`VarType::integer`] whose values `min..=max` name alternatives (listed in its
    /// description). Plain `<Integer>`, not `<Enumeration>`: several co-simulation engines
    /// (libcosim, Ecos) ignore or cannot set FMI 2.0 enumerations.
    pub const fn switch(
        name: &'static str,
        description: &'static str,
        start: i32,
        min: i32,
        max: i32,
    ) -> Variable {
        Variable::parameter(name, description, VarType::integer(start, min, max))
    }

    /// The derivative of the continuous state with value reference `state` (Model Exchange): a
    /// local continuous Real the model calculates (`initial = "calculated"`, no start), with
    /// its `<ModelStructure><Derivatives>` dependencies `dependencies` (states and inputs) and
    /// its `<InitialUnknowns>` dependencies `initial_dependencies`.
    pub const fn derivative_of(
        state: u32,
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        dependencies: Dependencies,
        initial_dependencies: Dependencies,
    ) -> Variable {
        Variable {
            initial: Some(Initial::Calculated),
            dependencies,
            initial_dependencies,
            derivative: Some(state),
            ..Variable::new(
                name,
                description,
                VarType::real(None, Some(unit), None, None),
            )
        }
    }

    /// The same variable with the given `<ModelStructure><Outputs>` dependencies.
    pub const fn with_dependencies(self, dependencies: Dependencies) -> Variable {
        Variable {
            dependencies,
            ..self
        }
    }

    /// The same variable with the given `<ModelStructure><InitialUnknowns>` dependencies.
    pub const fn with_initial_dependencies(self, initial_dependencies: Dependencies) -> Variable {
        Variable {
            initial_dependencies,
            ..self
        }
    }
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

/// The `<BaseUnit>` of a [`Unit`] (FMI 2.0 §2.2.2): the exponents of the seven SI base
/// units and of `rad`, and the conversion to them: a value `v` in the unit is
/// `factor * v + offset` in the base units `kg^kg · m^m · s^s · A^a · K^k · mol^mol · cd^cd ·
/// rad^rad`.
///
/// Start from [`BaseUnit::NONE`] (dimensionless, factor 1, offset 0) and set what differs with
/// the `const fn` builders, or build the whole [`Unit`] with its own builders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    /// Exponent of kilogram (`kg`).
    pub kg: i32,
    /// Exponent of metre (`m`).
    pub m: i32,
    /// Exponent of second (`s`).
    pub s: i32,
    /// Exponent of ampere (`A`).
    pub a: i32,
    /// Exponent of kelvin (`K`).
    pub k: i32,
    /// Exponent of mole (`mol`).
    pub mol: i32,
    /// Exponent of candela (`cd`).
    pub cd: i32,
    /// Exponent of radian (`rad`).
    pub rad: i32,
    /// `factor` (default 1).
    pub factor: f64,
    /// `offset` (default 0).
    pub offset: f64,
}

impl BaseUnit {
    /// Dimensionless, factor 1, offset 0: every attribute at its FMI default.
    pub const NONE: BaseUnit = BaseUnit {
        kg: 0,
        m: 0,
        s: 0,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad: 0,
        factor: 1.0,
        offset: 0.0,
    };

    /// With exponent `e` of kilogram.
    pub const fn kg(self, e: i32) -> BaseUnit {
        BaseUnit { kg: e, ..self }
    }
    /// With exponent `e` of metre.
    pub const fn m(self, e: i32) -> BaseUnit {
        BaseUnit { m: e, ..self }
    }
    /// With exponent `e` of second.
    pub const fn s(self, e: i32) -> BaseUnit {
        BaseUnit { s: e, ..self }
    }
    /// With exponent `e` of ampere.
    pub const fn a(self, e: i32) -> BaseUnit {
        BaseUnit { a: e, ..self }
    }
    /// With exponent `e` of kelvin.
    pub const fn k(self, e: i32) -> BaseUnit {
        BaseUnit { k: e, ..self }
    }
    /// With exponent `e` of mole.
    pub const fn mol(self, e: i32) -> BaseUnit {
        BaseUnit { mol: e, ..self }
    }
    /// With exponent `e` of candela.
    pub const fn cd(self, e: i32) -> BaseUnit {
        BaseUnit { cd: e, ..self }
    }
    /// With exponent `e` of radian.
    pub const fn rad(self, e: i32) -> BaseUnit {
        BaseUnit { rad: e, ..self }
    }
    /// With `factor` (value in base units = factor * value + offset).
    pub const fn factor(self, factor: f64) -> BaseUnit {
        BaseUnit { factor, ..self }
    }
    /// With `offset` (value in base units = factor * value + offset).
    pub const fn offset(self, offset: f64) -> BaseUnit {
        BaseUnit { offset, ..self }
    }

    /// The exponents with their XML attribute names, in XSD order (`kg m s A K mol cd rad`).
    pub const fn exponents(&self) -> [(&'static str, i32); 8] {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
    }
}

/// A `<DisplayUnit>` of a [`Unit`]: shown value = `factor * value + offset` (FMI 2.0 §2.2.2),
/// `value` in the unit it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    /// `factor` (written always).
    pub factor: f64,
    /// `offset` (default 0; written only when non-zero).
    pub offset: f64,
}

impl DisplayUnit {
    /// `name` with `factor` and offset 0.
    pub const fn new(name: &'static str, factor: f64) -> DisplayUnit {
        DisplayUnit {
            name,
            factor,
            offset: 0.0,
        }
    }
    /// With `offset`.
    pub const fn offset(self, offset: f64) -> DisplayUnit {
        DisplayUnit { offset, ..self }
    }
}

/// A `<Unit>` of `<UnitDefinitions>`: name, [`BaseUnit`] and display units.
///
/// Each FMU lists the units it uses in [`ModelInfo::units`]; the builders keep those tables
/// short:
///
/// ```
/// use model_description::{DEG_PER_RAD, DisplayUnit, Unit};
///
/// const RAD_PER_S: Unit = Unit::new("rad/s")
///     .s(-1)
///     .rad(1)
///     .display_units(&[DisplayUnit::new("deg/s", DEG_PER_RAD)]);
/// const DEG_C: Unit = Unit::new("degC").k(1).offset(273.15);
/// assert_eq!(RAD_PER_S.base.s, -1);
/// assert_eq!(DEG_C.base.factor, 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    /// The SI exponents, factor and offset.
    pub base: BaseUnit,
    /// The display units, in the order written.
    pub display_units: &'static [DisplayUnit],
}

impl Unit {
    /// A dimensionless unit called `name` ([`BaseUnit::NONE`]) without display units.
    pub const fn new(name: &'static str) -> Unit {
        Unit {
            name,
            base: BaseUnit::NONE,
            display_units: &[],
        }
    }
    /// With the whole base unit `base`.
    pub const fn base(self, base: BaseUnit) -> Unit {
        Unit { base, ..self }
    }
    /// With exponent `e` of kilogram.
    pub const fn kg(self, e: i32) -> Unit {
        self.base(self.base.kg(e))
    }
    /// With exponent `e` of metre.
    pub const fn m(self, e: i32) -> Unit {
        self.base(self.base.m(e))
    }
    /// With exponent `e` of second.
    pub const fn s(self, e: i32) -> Unit {
        self.base(self.base.s(e))
    }
    /// With exponent `e` of ampere.
    pub const fn a(self, e: i32) -> Unit {
        self.base(self.base.a(e))
    }
    /// With exponent `e` of kelvin.
    pub const fn k(self, e: i32) -> Unit {
        self.base(self.base.k(e))
    }
    /// With exponent `e` of mole.
    pub const fn mol(self, e: i32) -> Unit {
        self.base(self.base.mol(e))
    }
    /// With exponent `e` of candela.
    pub const fn cd(self, e: i32) -> Unit {
        self.base(self.base.cd(e))
    }
    /// With exponent `e` of radian.
    pub const fn rad(self, e: i32) -> Unit {
        self.base(self.base.rad(e))
    }
    /// With the base unit's `factor`.
    pub const fn factor(self, factor: f64) -> Unit {
        self.base(self.base.factor(factor))
    }
    /// With the base unit's `offset`.
    pub const fn offset(self, offset: f64) -> Unit {
        self.base(self.base.offset(offset))
    }
    /// With `display_units`.
    pub const fn display_units(self, display_units: &'static [DisplayUnit]) -> Unit {
        Unit {
            display_units,
            ..self
        }
    }

    /// The display unit called `name`, if any.
    pub fn display_unit(&self, name: &str) -> Option<&'static DisplayUnit> {
        self.display_units.iter().find(|d| d.name == name)
    }
}

/// Degrees per radian, the factor of a `deg` display unit of `rad`.
pub const DEG_PER_RAD: f64 = 57.295_779_513_082_32;

/// The log categories every FMU of the export layer (`fmi2-export`) declares in
/// `<LogCategories>` (name, description).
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
    /// The units the variables name, in the order of `<UnitDefinitions>` (only those some
    /// variable uses are written).
    pub units: &'static [Unit],
    /// All variables, in the order of `<ModelVariables>` (1-based index = position + 1).
    pub variables: &'static [Variable],
    /// Whether the FMU also implements Model Exchange (`<ModelExchange>` beside
    /// `<CoSimulation>`, the same `modelIdentifier` and binary, the 44 functions of FMI 2.0
    /// ME and CS). Its continuous states are the variables the [`Variable::derivative`] rows
    /// name, in the order of those rows.
    pub model_exchange: bool,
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

    /// The unit called `name`, if any.
    pub fn unit(&self, name: &str) -> Option<&'static Unit> {
        self.units.iter().find(|u| u.name == name)
    }

    /// The enumeration type called `name`, if any.
    pub fn enum_type(&self, name: &str) -> Option<&'static EnumType> {
        self.enum_types.iter().find(|t| t.name == name)
    }

    /// The continuous states (Model Exchange): the value references named by the
    /// [`Variable::derivative`] rows, in the order of those rows (the order of
    /// `<Derivatives>`, hence of `fmi2GetContinuousStates`).
    pub fn states(&self) -> impl Iterator<Item = u32> + '_ {
        self.variables.iter().filter_map(|v| v.derivative)
    }

    /// The number of continuous states: how many rows are a [`Variable::derivative`].
    pub const fn number_of_states(&self) -> usize {
        let mut n = 0;
        let mut i = 0;
        while i < self.variables.len() {
            if self.variables[i].derivative.is_some() {
                n += 1;
            }
            i += 1;
        }
        n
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

/// The capability flags of `<CoSimulation>`, the same for every FMU of the export layer
/// (`fmi2-export`; FMI 2.0 §4.3.1).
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
    /// `<ModelExchange completedIntegratorStepNotNeeded>`: no model needs the call.
    pub const COMPLETED_INTEGRATOR_STEP_NOT_NEEDED: bool = true;
}

// The FMI 3.0 writer and checker, behind the feature `fmi3`. The FMI 2.0 cdylibs link this
// crate and must stay byte-identical, and code added to it changes their bytes (measured: the
// exception tables of the functions the linker drops stay in the binary, and a line added
// above a bounds check moves the line of its panic location; so this module is declared
// last). The FMI 3.0 front end (`fmi3-export`), the xtask and the tests enable the feature;
// the FMI 2.0 archives' binaries are built in a cargo invocation of their own.
#[cfg(feature = "fmi3")]
pub mod fmi3;
