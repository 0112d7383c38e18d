//! The interface of the `ScaraController` FMU: the IMC position controller of the paper
//! (section 3) with IMC filter and reference filter, and the PID of Table 3, selectable.
//!
//! Each variable is declared once, in the
//! [`fmi2_export::declare_variables!`](macro@fmi2_export::declare_variables) block below: its
//! value reference, its `<ScalarVariable>` row and where it lives in [`ScaraController`].

use model_description::{
    Causality, DefaultExperiment, Dependencies, Initial, ModelInfo, Unit, VarType, Variability,
    Variable, units,
};
use scara_robot::ScaraParams;

use crate::model::ScaraController;

/// Table 2 of the paper: the start values of the nominal model.
const T2: ScaraParams = ScaraParams::TABLE2;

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
        min_exclusive: false,
    }
}

/// A Real that must be `> 0` (a time constant, a bandwidth): `min = 0`, exclusive.
const fn positive(start: f64, unit: &'static str) -> VarType {
    VarType::Real {
        start: Some(start),
        unit: Some(unit),
        display_unit: None,
        min: Some(0.0),
        max: None,
        min_exclusive: true,
    }
}

const fn var(
    name: &'static str,
    description: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    ty: VarType,
) -> Variable {
    Variable {
        name,
        value_reference: 0,
        description,
        causality,
        variability,
        initial,
        ty,
        dependencies: Dependencies::NotListed,
    }
}

const fn input(name: &'static str, description: &'static str) -> Variable {
    var(
        name,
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
            min_exclusive: false,
        },
    )
}

const fn parameter(name: &'static str, description: &'static str, ty: VarType) -> Variable {
    let variability = Variability::Fixed;
    var(
        name,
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
const fn switch(name: &'static str, description: &'static str, start: i32, max: i32) -> Variable {
    parameter(
        name,
        description,
        VarType::Integer {
            start: Some(start),
            min: Some(1),
            max: Some(max),
        },
    )
}

const fn local(name: &'static str, description: &'static str) -> Variable {
    var(
        name,
        description,
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Calculated),
        real(None, "rad", Some("deg"), None),
    )
}

/// The inputs every torque depends on (direct feedthrough).
const TAU_DEPENDS_ON: &[u32] = &[vr::THETA1, vr::THETA2, vr::THETA1_REF, vr::THETA2_REF];

const fn output(name: &'static str, description: &'static str) -> Variable {
    Variable {
        name,
        value_reference: 0,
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
            min_exclusive: false,
        },
        dependencies: Dependencies::On(TAU_DEPENDS_ON, "dependent"),
    }
}

const fn tr_effective(name: &'static str, description: &'static str) -> Variable {
    var(
        name,
        description,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Some(Initial::Calculated),
        real(None, "s", None, None),
    )
}

fmi2_export::declare_variables! {
    model ScaraController;
    THETA1 = 1: input(
        "theta1",
        "Measured absolute angle of link 1 (from the plant)",
    ) => real |m| m.y[0];
    THETA2 = 2: input(
        "theta2",
        "Measured absolute angle of link 2 (from the plant)",
    ) => real |m| m.y[1];
    THETA1_REF = 3: input(
        "theta1_ref",
        "Reference for theta1 (used when reference = external)",
    ) => real |m| m.r_in[0];
    THETA2_REF = 4: input(
        "theta2_ref",
        "Reference for theta2 (used when reference = external)",
    ) => real |m| m.r_in[1];
    TAU1 = 10: output(
        "tau1",
        "Torque command for joint 1 (to the plant's tau1)",
    ) => real_get |m| m.tau(0);
    TAU2 = 11: output(
        "tau2",
        "Torque command for joint 2 (to the plant's tau2)",
    ) => real_get |m| m.tau(1);
    THETA1_REF_FILTERED = 20: local(
        "theta1_ref_filtered",
        "Reference after the reference filter 1/(Tr1 s + 1), at the communication point (IMC); the raw reference (PID)",
    ) => real_get |m| m.w(0);
    THETA2_REF_FILTERED = 21: local(
        "theta2_ref_filtered",
        "Reference after the reference filter 1/(Tr2 s + 1), at the communication point (IMC); the raw reference (PID)",
    ) => real_get |m| m.w(1);
    MODEL_THETA1 = 22: local(
        "model_theta1",
        "Output theta1 of the internal model P~ (literal IMC structure; 0 otherwise)",
    ) => real_get |m| m.model_output(0);
    MODEL_THETA2 = 23: local(
        "model_theta2",
        "Output theta2 of the internal model P~ (literal IMC structure; 0 otherwise)",
    ) => real_get |m| m.model_output(1);
    MODE = 30: switch(
        "mode",
        "Control law: 1 = IMC (Internal Model Control, paper section 3), 2 = PID (paper Table 3)",
        mode::IMC,
        mode::PID,
    ) => integer |m| m.p.mode;
    STRUCTURE = 31: switch(
        "structure",
        "IMC realisation: 1 = classical equivalent C = Q (I - P~ Q)^-1 (internally stable), 2 = literal IMC with the internal model P~ in parallel (marginally stable)",
        structure::CLASSICAL,
        structure::LITERAL,
    ) => integer |m| m.p.structure;
    REFERENCE = 32: switch(
        "reference",
        "Reference source: 1 = internal step at step_time to (step_theta1, step_theta2), 2 = external inputs theta1_ref, theta2_ref",
        reference::INTERNAL_STEP,
        reference::EXTERNAL,
    ) => integer |m| m.p.reference;
    MASTER_DELAY = 33: parameter(
        "master_delay",
        "Communication steps by which the master delays the measured angles: 0 for Gauss-Seidel with direct feedthrough, 1 for Jacobi (parallel) masters (the controller then predicts the angles one step ahead with its internal model)",
        VarType::Integer {
            start: Some(0),
            min: Some(0),
            max: Some(MASTER_DELAY_MAX),
        },
    ) => integer |m| m.p.master_delay;
    LAMBDA1 = 40: parameter(
        "lambda1",
        "IMC filter time constant of joint 1 (> 0)",
        positive(0.01, "s"),
    ) => real |m| m.p.lambda[0];
    LAMBDA2 = 41: parameter(
        "lambda2",
        "IMC filter time constant of joint 2 (> 0)",
        positive(0.01, "s"),
    ) => real |m| m.p.lambda[1];
    N1 = 42: parameter(
        "n1",
        "IMC filter order of joint 1: f1 = (n1 lambda1 s + 1)/(lambda1 s + 1)^n1",
        VarType::Integer {
            start: Some(3),
            min: Some(N_MIN),
            max: Some(N_MAX),
        },
    ) => integer |m| m.p.n[0];
    N2 = 43: parameter(
        "n2",
        "IMC filter order of joint 2: f2 = (n2 lambda2 s + 1)/(lambda2 s + 1)^n2",
        VarType::Integer {
            start: Some(3),
            min: Some(N_MIN),
            max: Some(N_MAX),
        },
    ) => integer |m| m.p.n[1];
    TR1 = 44: parameter(
        "Tr1",
        "Reference filter time constant of joint 1; negative (default) = automatic n1*lambda1, 0 = no reference filter",
        real(Some(-1.0), "s", None, None),
    ) => real |m| m.p.tr[0];
    TR2 = 45: parameter(
        "Tr2",
        "Reference filter time constant of joint 2; negative (default) = automatic n2*lambda2, 0 = no reference filter",
        real(Some(-1.0), "s", None, None),
    ) => real |m| m.p.tr[1];
    TR1_EFFECTIVE = 46: tr_effective(
        "Tr1_effective",
        "Reference filter time constant used for joint 1",
    ) => real_get |m| m.p.tr_effective(0);
    TR2_EFFECTIVE = 47: tr_effective(
        "Tr2_effective",
        "Reference filter time constant used for joint 2",
    ) => real_get |m| m.p.tr_effective(1);
    KP1 = 50: parameter(
        "Kp1",
        "PID proportional gain, joint 1",
        real(Some(0.5), "N.m/rad", None, Some(0.0)),
    ) => real |m| m.p.gains[0].kp;
    KI1 = 51: parameter(
        "Ki1",
        "PID integral gain, joint 1",
        real(Some(0.5), "N.m/(rad.s)", None, Some(0.0)),
    ) => real |m| m.p.gains[0].ki;
    KD1 = 52: parameter(
        "Kd1",
        "PID derivative gain, joint 1",
        real(Some(0.5), "N.m.s/rad", None, Some(0.0)),
    ) => real |m| m.p.gains[0].kd;
    KP2 = 53: parameter(
        "Kp2",
        "PID proportional gain, joint 2",
        real(Some(1.0), "N.m/rad", None, Some(0.0)),
    ) => real |m| m.p.gains[1].kp;
    KI2 = 54: parameter(
        "Ki2",
        "PID integral gain, joint 2",
        real(Some(1.0), "N.m/(rad.s)", None, Some(0.0)),
    ) => real |m| m.p.gains[1].ki;
    KD2 = 55: parameter(
        "Kd2",
        "PID derivative gain, joint 2",
        real(Some(1.0), "N.m.s/rad", None, Some(0.0)),
    ) => real |m| m.p.gains[1].kd;
    N = 56: parameter(
        "N",
        "PID derivative filter bandwidth: D term Kd N s/(s + N) (> 0)",
        positive(100.0, "1/s"),
    ) => real |m| m.p.big_n;
    M1 = 60: parameter(
        "m1",
        "Nominal model: mass of link 1",
        real(Some(T2.m1), "kg", None, Some(0.0)),
    ) => real |m| m.p.nominal.m1;
    M2 = 61: parameter(
        "m2",
        "Nominal model: mass of link 2",
        real(Some(T2.m2), "kg", None, Some(0.0)),
    ) => real |m| m.p.nominal.m2;
    L1 = 62: parameter(
        "l1",
        "Nominal model: joint-to-centre-of-gravity distance of link 1",
        real(Some(T2.l1), "m", None, Some(0.0)),
    ) => real |m| m.p.nominal.l1;
    L2 = 63: parameter(
        "l2",
        "Nominal model: joint-to-centre-of-gravity distance of link 2",
        real(Some(T2.l2), "m", None, Some(0.0)),
    ) => real |m| m.p.nominal.l2;
    F1 = 64: parameter(
        "f1",
        "Nominal model: viscous friction of motor shaft 1",
        real(Some(T2.f1), "kg.m2/s", None, Some(0.0)),
    ) => real |m| m.p.nominal.f1;
    F2 = 65: parameter(
        "f2",
        "Nominal model: viscous friction of motor shaft 2",
        real(Some(T2.f2), "kg.m2/s", None, Some(0.0)),
    ) => real |m| m.p.nominal.f2;
    H1 = 66: parameter(
        "h1",
        "Nominal model: moment of inertia of motor 1",
        real(Some(T2.h1), "kg.m2", None, Some(0.0)),
    ) => real |m| m.p.nominal.h1;
    H2 = 67: parameter(
        "h2",
        "Nominal model: moment of inertia of motor 2",
        real(Some(T2.h2), "kg.m2", None, Some(0.0)),
    ) => real |m| m.p.nominal.h2;
    STEP_TIME = 70: parameter(
        "step_time",
        "Time of the internal reference step",
        real(Some(0.1), "s", None, None),
    ) => real |m| m.p.step_time;
    STEP_THETA1 = 71: parameter(
        "step_theta1",
        "Internal step reference for theta1 after step_time (0 before)",
        real(Some(STEP_THETA1_DEFAULT), "rad", Some("deg"), None),
    ) => real |m| m.p.step_theta[0];
    STEP_THETA2 = 72: parameter(
        "step_theta2",
        "Internal step reference for theta2 after step_time (0 before)",
        real(Some(0.0), "rad", Some("deg"), None),
    ) => real |m| m.p.step_theta[1];
}

/// The units the controller's variables use, in `<UnitDefinitions>` order.
pub const UNITS: &[Unit] = &[
    units::S,
    units::RAD,
    units::M,
    units::KG,
    units::N_M,
    units::KG_M2,
    units::KG_M2_PER_S,
    units::PER_S,
    units::N_M_PER_RAD,
    units::N_M_PER_RAD_S,
    units::N_M_S_PER_RAD,
];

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
    units: UNITS,
    variables: VARIABLES,
};
