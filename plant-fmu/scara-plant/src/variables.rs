//! The interface of the `ScaraPlant` FMU: the nonlinear two-link SCARA robot of the paper
//! (eqs 16-21), parameters of Table 2.

use model_description::{
    Causality, DefaultExperiment, Dependencies, Initial, ModelInfo, VarIndex, VarType, Variability,
    Variable,
};

/// Value references of the plant's variables (all Real).
pub mod vr {
    pub const TAU1: u32 = 1;
    pub const TAU2: u32 = 2;
    pub const THETA1: u32 = 10;
    pub const THETA2: u32 = 11;
    pub const OMEGA1: u32 = 12;
    pub const OMEGA2: u32 = 13;
    pub const X: u32 = 14;
    pub const Y: u32 = 15;
    pub const M1: u32 = 20;
    pub const M2: u32 = 21;
    pub const L1: u32 = 22;
    pub const L2: u32 = 23;
    pub const F1: u32 = 24;
    pub const F2: u32 = 25;
    pub const H1: u32 = 26;
    pub const H2: u32 = 27;
    pub const THETA1_START: u32 = 30;
    pub const THETA2_START: u32 = 31;
    pub const OMEGA1_START: u32 = 32;
    pub const OMEGA2_START: u32 = 33;
    pub const MAX_STEP: u32 = 40;
}

/// Default of `max_step`: the largest internal integrator step (s). With Butcher's
/// sixth-order Runge-Kutta method, 1e-3 s (one step per 1 ms communication step) keeps the
/// joint-angle error on the test motions (paper's 30/0 deg: 6e-14 rad, parallel 30/30 deg,
/// aggressive 90/-60 deg: 5e-11 rad) against a 1e-14 reference over 1 s
/// (`plant-fmu/README.md`, "Accuracy").
pub const DEFAULT_MAX_STEP: f64 = 1e-3;

const fn real(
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
    }
}

const fn input(name: &'static str, vr: u32, description: &'static str) -> Variable {
    Variable {
        name,
        value_reference: vr,
        description,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        ty: real(Some(0.0), Some("N.m"), None, None),
        dependencies: Dependencies::NotListed,
    }
}

const fn output(
    name: &'static str,
    vr: u32,
    description: &'static str,
    unit: &'static str,
    display_unit: Option<&'static str>,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        description,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        ty: real(None, Some(unit), display_unit, None),
        dependencies: Dependencies::None,
    }
}

const fn parameter(
    name: &'static str,
    vr: u32,
    description: &'static str,
    start: f64,
    unit: &'static str,
    display_unit: Option<&'static str>,
    min: Option<f64>,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        description,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        ty: real(Some(start), Some(unit), display_unit, min),
        dependencies: Dependencies::NotListed,
    }
}

/// The plant's variables in `<ModelVariables>` order.
pub const VARIABLES: &[Variable] = &[
    input(
        "tau1",
        vr::TAU1,
        "Generalized torque on the absolute angle theta1 (motor 1)",
    ),
    input(
        "tau2",
        vr::TAU2,
        "Generalized torque on the absolute angle theta2 (motor 2)",
    ),
    output(
        "theta1",
        vr::THETA1,
        "Absolute angle of link 1 from the y axis",
        "rad",
        Some("deg"),
    ),
    output(
        "theta2",
        vr::THETA2,
        "Absolute angle of link 2 from the y axis",
        "rad",
        Some("deg"),
    ),
    output(
        "omega1",
        vr::OMEGA1,
        "Angular rate der(theta1)",
        "rad/s",
        Some("deg/s"),
    ),
    output(
        "omega2",
        vr::OMEGA2,
        "Angular rate der(theta2)",
        "rad/s",
        Some("deg/s"),
    ),
    output(
        "x",
        vr::X,
        "Arm tip x = 2 l1 sin(theta1) + 2 l2 sin(theta2)",
        "m",
        None,
    ),
    output(
        "y",
        vr::Y,
        "Arm tip y = 2 l1 cos(theta1) + 2 l2 cos(theta2)",
        "m",
        None,
    ),
    parameter("m1", vr::M1, "Mass of link 1", 0.080, "kg", None, Some(0.0)),
    parameter("m2", vr::M2, "Mass of link 2", 0.064, "kg", None, Some(0.0)),
    parameter(
        "l1",
        vr::L1,
        "Joint-to-centre-of-gravity distance of link 1 (half its length)",
        0.070,
        "m",
        None,
        Some(0.0),
    ),
    parameter(
        "l2",
        vr::L2,
        "Joint-to-centre-of-gravity distance of link 2 (half its length)",
        0.056,
        "m",
        None,
        Some(0.0),
    ),
    parameter(
        "f1",
        vr::F1,
        "Viscous friction of motor shaft 1",
        0.002,
        "kg.m2/s",
        None,
        Some(0.0),
    ),
    parameter(
        "f2",
        vr::F2,
        "Viscous friction of motor shaft 2 (acts on der(theta2) - der(theta1))",
        0.002,
        "kg.m2/s",
        None,
        Some(0.0),
    ),
    parameter(
        "h1",
        vr::H1,
        "Moment of inertia of motor 1",
        0.0025,
        "kg.m2",
        None,
        Some(0.0),
    ),
    parameter(
        "h2",
        vr::H2,
        "Moment of inertia of motor 2",
        0.0025,
        "kg.m2",
        None,
        Some(0.0),
    ),
    parameter(
        "theta1_start",
        vr::THETA1_START,
        "Initial theta1",
        0.0,
        "rad",
        Some("deg"),
        None,
    ),
    parameter(
        "theta2_start",
        vr::THETA2_START,
        "Initial theta2",
        0.0,
        "rad",
        Some("deg"),
        None,
    ),
    parameter(
        "omega1_start",
        vr::OMEGA1_START,
        "Initial omega1",
        0.0,
        "rad/s",
        Some("deg/s"),
        None,
    ),
    parameter(
        "omega2_start",
        vr::OMEGA2_START,
        "Initial omega2",
        0.0,
        "rad/s",
        Some("deg/s"),
        None,
    ),
    Variable {
        name: "max_step",
        value_reference: vr::MAX_STEP,
        description: "Largest internal integrator step (Runge-Kutta, order 6): each communication \
                      step h is split into ceil(h/max_step) equal sub-steps",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        ty: VarType::Real {
            start: Some(DEFAULT_MAX_STEP),
            unit: Some("s"),
            display_unit: None,
            min: Some(1e-9),
            max: Some(1.0),
        },
        dependencies: Dependencies::NotListed,
    },
];

// Compile-time check that the table can be indexed by `VarIndex` (value references below
// `VR_LIMIT`, unique per base type); `fmi2-export` builds the same index for its lookups.
const _: VarIndex = VarIndex::new(VARIABLES);

/// The `ScaraPlant` FMU.
pub const PLANT: ModelInfo = ModelInfo {
    model_name: "ScaraPlant",
    model_identifier: "ScaraPlant",
    guid: "{e77cf2e1-9111-4d39-9976-e21d7430a5aa}",
    description: "Nonlinear two-link SCARA robot (Lagrange equations 16-21 of 'Position Control \
                  of 2-Link SCARA Robot by using Internal Model Control'), torques in, joint \
                  angles, rates and arm-tip position out",
    version: env!("CARGO_PKG_VERSION"),
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.001,
    },
    enum_types: &[],
    variables: VARIABLES,
};
