//! The toy's variables, one [`fmi2_export::declare_variables!`] row each, and its
//! [`ModelInfo`] [`TOY`].
//!
//! The table has every kind of variable the export layer and the XML checker distinguish:
//! Real inputs with and without bounds (one at the largest value reference the index holds,
//! `VR_LIMIT - 1`), fixed and tunable parameters, a calculated parameter, a calculated
//! continuous output with direct feedthrough, an exact discrete output, a local, an Integer
//! and an Enumeration switch, a Boolean switch; value references shared between base types
//! (unique per base type only: `mode` shares 9 with `z`; `n` and `hold` share none; no
//! variable a dependency list names is shared, so the lists are unambiguous); units with display
//! units, used and unused ones. No String: the layer declares none. And Model Exchange: the
//! state `x` with its derivative row `der(x) = u - k x` (the last row, so the other rows keep
//! their indices).

use model_description::{
    Causality, DefaultExperiment, Dependencies, DisplayUnit, EnumItem, EnumType, Initial,
    ModelInfo, Unit, VarType, Variability, Variable, units,
};

use crate::model::Toy;

/// A Real type: `start`, `unit`, `display_unit`, inclusive bounds `min`, `max`.
const fn real(
    start: Option<f64>,
    unit: Option<&'static str>,
    display_unit: Option<&'static str>,
    min: Option<f64>,
    max: Option<f64>,
) -> VarType {
    VarType::Real {
        start,
        unit,
        display_unit,
        min,
        max,
        min_exclusive: false,
    }
}

/// A variable with the given causality, variability and `initial` (the table's other rows
/// are built from [`Variable`]'s constructors where one fits).
const fn var(
    name: &'static str,
    description: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    ty: VarType,
) -> Variable {
    Variable {
        causality,
        variability,
        initial,
        ..Variable::new(name, description, ty)
    }
}

fmi2_export::declare_variables! {
    model Toy;
    /// Input rate (rad/s), no bounds.
    U = 1: Variable::input(
        "u",
        "Input rate driving the state: x' = u - k x",
        real(Some(0.0), Some("rad/s"), None, None, None),
    ) => real |m| m.u;
    /// Output y = g x + v (rad), direct feedthrough from `v`.
    Y = 2: Variable::output("y", "Output y = g x + v", "rad", Some("deg"))
        .with_dependencies(Dependencies::On(&[vr::V], "dependent"))
        .with_initial_dependencies(Dependencies::On(&[vr::G, vr::V], "dependent"))
        => real_get |m| m.y();
    /// Decay rate k (1/s), fixed, in [0, 100]; k = 0 is refused at exit initialization.
    K = 3: Variable::parameter(
        "k",
        "Decay rate (> 0, checked at exit initialization)",
        real(Some(2.0), Some("1/s"), None, Some(0.0), Some(100.0)),
    ) => real |m| m.k;
    /// Output gain g (tunable, >= -1); the model refuses g = 7 (its own rule).
    G = 4: Variable {
        variability: Variability::Tunable,
        ..Variable::parameter(
            "g",
            "Output gain (tunable, >= -1, not 7)",
            real(Some(1.0), None, None, Some(-1.0), None),
        )
    } => real |m| m.g;
    /// c = k step, the Euler stability number of a step of size `step` (calculated).
    C = 5: var(
        "c",
        "Euler stability number k step (stable for c < 2)",
        Causality::CalculatedParameter,
        Variability::Fixed,
        Some(Initial::Calculated),
        real(None, None, None, None, None),
    ).with_initial_dependencies(Dependencies::On(&[vr::K, vr::STEP], "dependent"))
        => real_get |m| m.k * m.step;
    /// The state x (rad), a local.
    X = 6: var(
        "x",
        "State of the lag",
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Calculated),
        real(None, Some("rad"), Some("deg"), None, None),
    )
    // A continuous state with initial="calculated" is an initial unknown (Model Exchange):
    // it starts at 0, whatever the knowns.
    .with_initial_dependencies(Dependencies::None)
    => real_get |m| m.x;
    /// The nominal communication step (s), fixed, in [1e-9, 1].
    STEP = 8: Variable::parameter(
        "step",
        "Nominal communication step",
        real(Some(1e-3), Some("s"), None, Some(1e-9), Some(1.0)),
    ) => real |m| m.step;
    /// The number of completed steps (a discrete output, exact start 0: a master may set it
    /// before initialization, and the count goes on from there).
    Z = 9: var(
        "z",
        "Number of completed steps",
        Causality::Output,
        Variability::Discrete,
        Some(Initial::Exact),
        real(Some(0.0), None, None, None, None),
    ).with_dependencies(Dependencies::None) => real |m| m.steps;
    /// A second input (rad) with both bounds, at the largest value reference of the index.
    V = 127: Variable::input(
        "v",
        "Offset added to the output",
        real(Some(0.0), Some("rad"), None, Some(-10.0), Some(10.0)),
    ) => real |m| m.v;
    /// Euler sub-steps per step (mode a), an Integer switch in 1..=5.
    N = 10: Variable::switch("n", "Euler sub-steps per step (mode a)", 3, 1, 5)
        => integer |m| m.n;
    /// The integration method, an Enumeration: 1 = a (Euler), 2 = b (exact).
    MODE = 9: Variable::parameter(
        "mode",
        "Integration method: 1 = a (explicit Euler, n sub-steps), 2 = b (exact solution)",
        VarType::Enumeration {
            declared_type: "Mode",
            start: Some(1),
        },
    ) => integer |m| m.mode;
    /// Freeze the state, a Boolean switch.
    HOLD = 7: Variable::parameter(
        "hold",
        "Freeze the state: x is not advanced",
        VarType::Boolean { start: Some(false) },
    ) => boolean |m| m.hold;
    /// Model Exchange: the derivative of the state `x`, `der(x) = u - k x` (0 with `hold`).
    DER_X = 11: Variable::derivative_of(
        vr::X,
        "der(x)",
        "Model Exchange: time derivative of the state x, u - k x (0 while hold)",
        "rad/s",
        Dependencies::On(&[vr::X, vr::U], "dependent"),
        Dependencies::On(&[vr::U, vr::K, vr::HOLD], "dependent"),
    ) => real_get |m| m.derivative();
}

/// The enumeration type of `mode`.
pub const MODE_TYPE: EnumType = EnumType {
    name: "Mode",
    description: "Integration method",
    items: &[
        EnumItem {
            name: "a",
            value: 1,
            description: "Explicit Euler, n sub-steps",
        },
        EnumItem {
            name: "b",
            value: 2,
            description: "Exact solution",
        },
    ],
};

/// The toy's units: the four its variables use, then two it does not use (so not written
/// into `modelDescription.xml`): `degC` (an offset, and a display unit with an offset) and
/// `mA` (a factor).
pub const UNITS: &[Unit] = &[
    units::RAD_PER_S,
    units::RAD,
    units::PER_S,
    units::S,
    Unit::new("degC")
        .k(1)
        .offset(273.15)
        .display_units(&[DisplayUnit::new("degF", 1.8).offset(32.0)]),
    Unit::new("mA").a(1).factor(1e-3),
];

/// The toy model's description.
pub const TOY: ModelInfo = ModelInfo {
    model_name: "Toy",
    model_identifier: "Toy",
    guid: "{5d0c3f6e-2a4b-4c1d-9e8f-70a1b2c3d4e5}",
    description: "First-order lag x' = u - k x, y = g x + v: the test model of the generic \
                  crates (FMI & <XML> edge cases)",
    version: env!("CARGO_PKG_VERSION"),
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 2.0,
        step_size: 0.01,
    },
    enum_types: &[MODE_TYPE],
    model_exchange: true,
    units: UNITS,
    variables: VARIABLES,
};
