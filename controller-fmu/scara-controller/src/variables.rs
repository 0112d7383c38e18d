//! The interface of the `ScaraController` FMU: the IMC position controller of the paper
//! (section 3) with IMC filter and reference filter, and the PID of Table 3, selectable.

use model_description::{
    Causality, DefaultExperiment, Dependencies, Initial, ModelInfo, VarIndex, VarType, Variability,
    Variable,
};

/// Value references of the controller's variables.
pub mod vr {
    pub const THETA1: u32 = 1;
    pub const THETA2: u32 = 2;
    pub const THETA1_REF: u32 = 3;
    pub const THETA2_REF: u32 = 4;
    pub const TAU1: u32 = 10;
    pub const TAU2: u32 = 11;
    pub const THETA1_REF_FILTERED: u32 = 20;
    pub const THETA2_REF_FILTERED: u32 = 21;
    pub const MODEL_THETA1: u32 = 22;
    pub const MODEL_THETA2: u32 = 23;
    pub const MODE: u32 = 30;
    pub const STRUCTURE: u32 = 31;
    pub const REFERENCE: u32 = 32;
    pub const MASTER_DELAY: u32 = 33;
    pub const LAMBDA1: u32 = 40;
    pub const LAMBDA2: u32 = 41;
    pub const N1: u32 = 42;
    pub const N2: u32 = 43;
    pub const TR1: u32 = 44;
    pub const TR2: u32 = 45;
    pub const TR1_EFFECTIVE: u32 = 46;
    pub const TR2_EFFECTIVE: u32 = 47;
    pub const KP1: u32 = 50;
    pub const KI1: u32 = 51;
    pub const KD1: u32 = 52;
    pub const KP2: u32 = 53;
    pub const KI2: u32 = 54;
    pub const KD2: u32 = 55;
    pub const N: u32 = 56;
    pub const M1: u32 = 60;
    pub const M2: u32 = 61;
    pub const L1: u32 = 62;
    pub const L2: u32 = 63;
    pub const F1: u32 = 64;
    pub const F2: u32 = 65;
    pub const H1: u32 = 66;
    pub const H2: u32 = 67;
    pub const STEP_TIME: u32 = 70;
    pub const STEP_THETA1: u32 = 71;
    pub const STEP_THETA2: u32 = 72;
}

/// `mode`: which control law.
pub mod mode {
    pub const IMC: i32 = 1;
    pub const PID: i32 = 2;
}

/// `structure`: which realisation of the IMC law.
pub mod structure {
    pub const CLASSICAL: i32 = 1;
    pub const LITERAL: i32 = 2;
}

/// `reference`: where the reference angles come from.
pub mod reference {
    pub const INTERNAL_STEP: i32 = 1;
    pub const EXTERNAL: i32 = 2;
}

/// The largest supported `master_delay` (communication steps).
pub const MASTER_DELAY_MAX: i32 = 1;

/// The smallest and largest supported IMC filter order `n`.
pub const N_MIN: i32 = 3;
pub const N_MAX: i32 = 6;

/// Bound of the angle inputs (rad): far beyond any real motion (about 160 000 turns), and
/// small enough that the torques `C x + D w` cannot overflow.
pub const INPUT_ANGLE_LIMIT: f64 = 1e6;

/// 30 degrees in radians: the paper's step of theta1 (section 4.2).
pub const STEP_THETA1_DEFAULT: f64 = std::f64::consts::PI / 6.0;

const fn real(
    start: Option<f64>,
    unit: &'static str,
    display_unit: Option<&'static str>,
    min: Option<f64>,
) -> VarType {
    VarType::Real {
        start,
        unit: Some(unit),
        display_unit,
        min,
        max: None,
    }
}

const fn var(
    name: &'static str,
    vr: u32,
    description: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    ty: VarType,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        description,
        causality,
        variability,
        initial,
        ty,
        dependencies: Dependencies::NotListed,
    }
}

const fn input(name: &'static str, vr: u32, description: &'static str) -> Variable {
    var(
        name,
        vr,
        description,
        Causality::Input,
        Variability::Continuous,
        None,
        VarType::Real {
            start: Some(0.0),
            unit: Some("rad"),
            display_unit: Some("deg"),
            min: Some(-INPUT_ANGLE_LIMIT),
            max: Some(INPUT_ANGLE_LIMIT),
        },
    )
}

const fn parameter(
    name: &'static str,
    vr: u32,
    description: &'static str,
    ty: VarType,
) -> Variable {
    let variability = Variability::Fixed;
    var(
        name,
        vr,
        description,
        Causality::Parameter,
        variability,
        Some(Initial::Exact),
        ty,
    )
}

/// An Integer switch: a fixed parameter whose values `min..=max` name alternatives (listed in
/// its description). Plain `<Integer>`, not `<Enumeration>`: several co-simulation engines
/// (libcosim, Ecos) ignore or cannot set FMI 2.0 enumerations.
const fn switch(
    name: &'static str,
    vr: u32,
    description: &'static str,
    start: i32,
    max: i32,
) -> Variable {
    parameter(
        name,
        vr,
        description,
        VarType::Integer {
            start: Some(start),
            min: Some(1),
            max: Some(max),
        },
    )
}

const fn local(name: &'static str, vr: u32, description: &'static str) -> Variable {
    var(
        name,
        vr,
        description,
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Calculated),
        real(None, "rad", Some("deg"), None),
    )
}

/// The inputs every torque depends on (direct feedthrough).
const TAU_DEPENDS_ON: &[u32] = &[vr::THETA1, vr::THETA2, vr::THETA1_REF, vr::THETA2_REF];

const fn output(name: &'static str, vr: u32, description: &'static str) -> Variable {
    Variable {
        name,
        value_reference: vr,
        description,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        ty: VarType::Real {
            start: None,
            unit: Some("N.m"),
            display_unit: None,
            min: None,
            max: None,
        },
        dependencies: Dependencies::On(TAU_DEPENDS_ON, "dependent"),
    }
}

const fn tr_effective(name: &'static str, vr: u32, description: &'static str) -> Variable {
    var(
        name,
        vr,
        description,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Some(Initial::Calculated),
        real(None, "s", None, None),
    )
}

/// The controller's variables in `<ModelVariables>` order.
pub const VARIABLES: &[Variable] = &[
    input(
        "theta1",
        vr::THETA1,
        "Measured absolute angle of link 1 (from the plant)",
    ),
    input(
        "theta2",
        vr::THETA2,
        "Measured absolute angle of link 2 (from the plant)",
    ),
    input(
        "theta1_ref",
        vr::THETA1_REF,
        "Reference for theta1 (used when reference = external)",
    ),
    input(
        "theta2_ref",
        vr::THETA2_REF,
        "Reference for theta2 (used when reference = external)",
    ),
    output(
        "tau1",
        vr::TAU1,
        "Torque command for joint 1 (to the plant's tau1)",
    ),
    output(
        "tau2",
        vr::TAU2,
        "Torque command for joint 2 (to the plant's tau2)",
    ),
    local(
        "theta1_ref_filtered",
        vr::THETA1_REF_FILTERED,
        "Reference after the reference filter 1/(Tr1 s + 1), at the communication point (IMC); the raw reference (PID)",
    ),
    local(
        "theta2_ref_filtered",
        vr::THETA2_REF_FILTERED,
        "Reference after the reference filter 1/(Tr2 s + 1), at the communication point (IMC); the raw reference (PID)",
    ),
    local(
        "model_theta1",
        vr::MODEL_THETA1,
        "Output theta1 of the internal model P~ (literal IMC structure; 0 otherwise)",
    ),
    local(
        "model_theta2",
        vr::MODEL_THETA2,
        "Output theta2 of the internal model P~ (literal IMC structure; 0 otherwise)",
    ),
    switch(
        "mode",
        vr::MODE,
        "Control law: 1 = IMC (Internal Model Control, paper section 3), 2 = PID (paper Table 3)",
        mode::IMC,
        mode::PID,
    ),
    switch(
        "structure",
        vr::STRUCTURE,
        "IMC realisation: 1 = classical equivalent C = Q (I - P~ Q)^-1 (internally stable), 2 = literal IMC with the internal model P~ in parallel (marginally stable)",
        structure::CLASSICAL,
        structure::LITERAL,
    ),
    switch(
        "reference",
        vr::REFERENCE,
        "Reference source: 1 = internal step at step_time to (step_theta1, step_theta2), 2 = external inputs theta1_ref, theta2_ref",
        reference::INTERNAL_STEP,
        reference::EXTERNAL,
    ),
    parameter(
        "master_delay",
        vr::MASTER_DELAY,
        "Communication steps by which the master delays the measured angles: 0 for Gauss-Seidel with direct feedthrough, 1 for Jacobi (parallel) masters (the controller then predicts the angles one step ahead with its internal model)",
        VarType::Integer {
            start: Some(0),
            min: Some(0),
            max: Some(MASTER_DELAY_MAX),
        },
    ),
    parameter(
        "lambda1",
        vr::LAMBDA1,
        "IMC filter time constant of joint 1 (> 0)",
        real(Some(0.01), "s", None, Some(0.0)),
    ),
    parameter(
        "lambda2",
        vr::LAMBDA2,
        "IMC filter time constant of joint 2 (> 0)",
        real(Some(0.01), "s", None, Some(0.0)),
    ),
    parameter(
        "n1",
        vr::N1,
        "IMC filter order of joint 1: f1 = (n1 lambda1 s + 1)/(lambda1 s + 1)^n1",
        VarType::Integer {
            start: Some(3),
            min: Some(N_MIN),
            max: Some(N_MAX),
        },
    ),
    parameter(
        "n2",
        vr::N2,
        "IMC filter order of joint 2: f2 = (n2 lambda2 s + 1)/(lambda2 s + 1)^n2",
        VarType::Integer {
            start: Some(3),
            min: Some(N_MIN),
            max: Some(N_MAX),
        },
    ),
    parameter(
        "Tr1",
        vr::TR1,
        "Reference filter time constant of joint 1; negative (default) = automatic n1*lambda1, 0 = no reference filter",
        real(Some(-1.0), "s", None, None),
    ),
    parameter(
        "Tr2",
        vr::TR2,
        "Reference filter time constant of joint 2; negative (default) = automatic n2*lambda2, 0 = no reference filter",
        real(Some(-1.0), "s", None, None),
    ),
    tr_effective(
        "Tr1_effective",
        vr::TR1_EFFECTIVE,
        "Reference filter time constant used for joint 1",
    ),
    tr_effective(
        "Tr2_effective",
        vr::TR2_EFFECTIVE,
        "Reference filter time constant used for joint 2",
    ),
    parameter(
        "Kp1",
        vr::KP1,
        "PID proportional gain, joint 1",
        real(Some(0.5), "N.m/rad", None, Some(0.0)),
    ),
    parameter(
        "Ki1",
        vr::KI1,
        "PID integral gain, joint 1",
        real(Some(0.5), "N.m/(rad.s)", None, Some(0.0)),
    ),
    parameter(
        "Kd1",
        vr::KD1,
        "PID derivative gain, joint 1",
        real(Some(0.5), "N.m.s/rad", None, Some(0.0)),
    ),
    parameter(
        "Kp2",
        vr::KP2,
        "PID proportional gain, joint 2",
        real(Some(1.0), "N.m/rad", None, Some(0.0)),
    ),
    parameter(
        "Ki2",
        vr::KI2,
        "PID integral gain, joint 2",
        real(Some(1.0), "N.m/(rad.s)", None, Some(0.0)),
    ),
    parameter(
        "Kd2",
        vr::KD2,
        "PID derivative gain, joint 2",
        real(Some(1.0), "N.m.s/rad", None, Some(0.0)),
    ),
    parameter(
        "N",
        vr::N,
        "PID derivative filter bandwidth: D term Kd N s/(s + N) (> 0)",
        real(Some(100.0), "1/s", None, Some(0.0)),
    ),
    parameter(
        "m1",
        vr::M1,
        "Nominal model: mass of link 1",
        real(Some(0.080), "kg", None, Some(0.0)),
    ),
    parameter(
        "m2",
        vr::M2,
        "Nominal model: mass of link 2",
        real(Some(0.064), "kg", None, Some(0.0)),
    ),
    parameter(
        "l1",
        vr::L1,
        "Nominal model: joint-to-centre-of-gravity distance of link 1",
        real(Some(0.070), "m", None, Some(0.0)),
    ),
    parameter(
        "l2",
        vr::L2,
        "Nominal model: joint-to-centre-of-gravity distance of link 2",
        real(Some(0.056), "m", None, Some(0.0)),
    ),
    parameter(
        "f1",
        vr::F1,
        "Nominal model: viscous friction of motor shaft 1",
        real(Some(0.002), "kg.m2/s", None, Some(0.0)),
    ),
    parameter(
        "f2",
        vr::F2,
        "Nominal model: viscous friction of motor shaft 2",
        real(Some(0.002), "kg.m2/s", None, Some(0.0)),
    ),
    parameter(
        "h1",
        vr::H1,
        "Nominal model: moment of inertia of motor 1",
        real(Some(0.0025), "kg.m2", None, Some(0.0)),
    ),
    parameter(
        "h2",
        vr::H2,
        "Nominal model: moment of inertia of motor 2",
        real(Some(0.0025), "kg.m2", None, Some(0.0)),
    ),
    parameter(
        "step_time",
        vr::STEP_TIME,
        "Time of the internal reference step",
        real(Some(0.1), "s", None, None),
    ),
    parameter(
        "step_theta1",
        vr::STEP_THETA1,
        "Internal step reference for theta1 after step_time (0 before)",
        real(Some(STEP_THETA1_DEFAULT), "rad", Some("deg"), None),
    ),
    parameter(
        "step_theta2",
        vr::STEP_THETA2,
        "Internal step reference for theta2 after step_time (0 before)",
        real(Some(0.0), "rad", Some("deg"), None),
    ),
];

// Compile-time check that the table can be indexed by `VarIndex` (value references below
// `VR_LIMIT`, unique per base type); `fmi2-export` builds the same index for its lookups.
const _: VarIndex = VarIndex::new(VARIABLES);

/// The `ScaraController` FMU.
pub const CONTROLLER: ModelInfo = ModelInfo {
    model_name: "ScaraController",
    model_identifier: "ScaraController",
    guid: "{8587f33b-f4e1-4fb3-a888-7e1d0f65439e}",
    description: "IMC position controller of the two-link SCARA robot with IMC filter and \
                  reference filter (section 3 of 'Position Control of 2-Link SCARA Robot by \
                  using Internal Model Control'); PID of Table 3 selectable",
    version: env!("CARGO_PKG_VERSION"),
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.001,
    },
    enum_types: &[],
    variables: VARIABLES,
};
