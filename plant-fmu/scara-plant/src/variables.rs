//! The interface of the `ScaraPlant` FMU: the nonlinear two-link SCARA robot of the paper
//! (eqs 16-21), parameters of Table 2.
//!
//! Each variable is declared once, in the
//! [`fmi2_export::declare_variables!`](macro@fmi2_export::declare_variables) block below: its
//! value reference, its `<ScalarVariable>` row and where it lives in [`ScaraPlant`].

use model_description::{DefaultExperiment, Dependencies, VarType, Variable};
use scara_robot::ScaraParams;

use crate::model::ScaraPlant;

/// Table 2 of the paper: the start values of the physical parameters.
const T2: ScaraParams = ScaraParams::TABLE2;

/// Default of `max_step`: the largest internal integrator step (s). With Butcher's
/// sixth-order Runge-Kutta method, 1e-3 s (one step per 1 ms communication step) keeps the
/// joint-angle error on the test motions (paper's 30/0 deg: 6e-14 rad, parallel 30/30 deg,
/// aggressive 90/-60 deg: 5e-11 rad) against a 1e-14 reference over 1 s
/// (`plant-fmu/README.md`, "Accuracy").
pub const DEFAULT_MAX_STEP: f64 = 1e-3;

/// A torque input (N.m, start 0): [`Variable::input`] (continuous, no `initial`).
const fn input(name: &'static str, description: &'static str) -> Variable {
    Variable::input(
        name,
        description,
        VarType::real(Some(0.0), Some("N.m"), None, None),
    )
}

/// A physical parameter or start value: [`Variable::parameter`] (fixed, exact) of type
/// [`VarType::real`] (inclusive `min`, no `max`).
const fn parameter(
    name: &'static str,
    description: &'static str,
    start: f64,
    unit: &'static str,
    display_unit: Option<&'static str>,
    min: Option<f64>,
) -> Variable {
    Variable::parameter(
        name,
        description,
        VarType::real(Some(start), Some(unit), display_unit, min),
    )
}

/// `<InitialUnknowns>` of an angle or rate (FMI 2.0.4 §2.2.8; [`Dependencies`]): in
/// Initialization Mode the outputs show the state the start parameters describe
/// (`ScaraPlant::current`), so each is its own start value (`theta1 = theta1_start`: a
/// `constant` factor, 1); nothing else enters, neither the torques nor the other parameters.
/// The outputs' `<Outputs>` entries are `dependencies=""` ([`Variable::output`]): an input
/// acts on them only through the integration over the next step, never at a communication
/// point.
const fn at_start(start: &'static [u32]) -> Dependencies {
    Dependencies::On(start, "constant")
}

/// `<InitialUnknowns>` of the tip `x`, `y`: `2 l1 sin(theta1) + 2 l2 sin(theta2)` (and the
/// cosines) of the start angles, so the start angles and the half-lengths `l1`, `l2`.
const TIP_AT_START: Dependencies = Dependencies::On(
    &[vr::L1, vr::L2, vr::THETA1_START, vr::THETA2_START],
    "dependent",
);

/// `<Derivatives>` of an acceleration `der(omega_i)` (Model Exchange): `J0(θ)⁻¹ (τ − D0(θ) ω²
/// − F0 ω)` mixes both rows through the inverse of `J0` (its off-diagonal `J12 cos(θ2 − θ1)`),
/// so each acceleration depends on both angles, both rates and both torques; not on `tau_time`.
const ACCELERATION: Dependencies = Dependencies::On(
    &[
        vr::THETA1,
        vr::THETA2,
        vr::OMEGA1,
        vr::OMEGA2,
        vr::TAU1,
        vr::TAU2,
    ],
    "dependent",
);

/// `<InitialUnknowns>` of an acceleration: the same function of the start state, the torques
/// and every physical parameter (`J11`, `J12`, `J22` from the masses, lengths and motor
/// inertias, `F0` from the frictions).
const ACCELERATION_AT_START: Dependencies = Dependencies::On(
    &[
        vr::TAU1,
        vr::TAU2,
        vr::M1,
        vr::M2,
        vr::L1,
        vr::L2,
        vr::F1,
        vr::F2,
        vr::H1,
        vr::H2,
        vr::THETA1_START,
        vr::THETA2_START,
        vr::OMEGA1_START,
        vr::OMEGA2_START,
    ],
    "dependent",
);

fmi2_export::declare_variables! {
    model ScaraPlant;
    /// The `ScaraPlant` FMU.
    info PLANT {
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
        model_exchange: true,
    }
    TAU1 = 1: input("tau1", "Generalized torque on the absolute angle theta1 (motor 1)")
        => real |m| m.given.tau[0];
    TAU2 = 2: input("tau2", "Generalized torque on the absolute angle theta2 (motor 2)")
        => real |m| m.given.tau[1];
    TAU_TIME = 3: Variable::input(
        "tau_time",
        "Time stamp of tau1, tau2: the communication point they belong to (connect ScaraController.tau_time). Torques stamped with the end of the step (t + h), which a master that steps the controller before the plant hands over, are held over the next step instead; unconnected, the torques just set are held",
        VarType::real(Some(0.0), Some("s"), None, None),
    ) => real |m| m.given.time;
    THETA1 = 10: Variable::output("theta1", "Absolute angle of link 1 from the y axis", "rad", Some("deg"))
        .with_initial_dependencies(at_start(&[vr::THETA1_START]))
        => real_get |m| m.current()[0];
    THETA2 = 11: Variable::output("theta2", "Absolute angle of link 2 from the y axis", "rad", Some("deg"))
        .with_initial_dependencies(at_start(&[vr::THETA2_START]))
        => real_get |m| m.current()[1];
    OMEGA1 = 12: Variable::output("omega1", "Angular rate der(theta1)", "rad/s", Some("deg/s"))
        .with_initial_dependencies(at_start(&[vr::OMEGA1_START]))
        => real_get |m| m.current()[2];
    OMEGA2 = 13: Variable::output("omega2", "Angular rate der(theta2)", "rad/s", Some("deg/s"))
        .with_initial_dependencies(at_start(&[vr::OMEGA2_START]))
        => real_get |m| m.current()[3];
    X = 14: Variable::output("x", "Arm tip x = 2 l1 sin(theta1) + 2 l2 sin(theta2)", "m", Some("mm"))
        .with_initial_dependencies(TIP_AT_START)
        => real_get |m| m.tip()[0];
    Y = 15: Variable::output("y", "Arm tip y = 2 l1 cos(theta1) + 2 l2 cos(theta2)", "m", Some("mm"))
        .with_initial_dependencies(TIP_AT_START)
        => real_get |m| m.tip()[1];
    DER_THETA1 = 16: Variable::derivative_of(
        vr::THETA1,
        "der(theta1)",
        "Model Exchange: time derivative of the state theta1 (= omega1)",
        "rad/s",
        Dependencies::On(&[vr::OMEGA1], "constant"),
        Dependencies::On(&[vr::OMEGA1_START], "constant"),
    ) => real_get |m| m.derivative()[0];
    DER_THETA2 = 17: Variable::derivative_of(
        vr::THETA2,
        "der(theta2)",
        "Model Exchange: time derivative of the state theta2 (= omega2)",
        "rad/s",
        Dependencies::On(&[vr::OMEGA2], "constant"),
        Dependencies::On(&[vr::OMEGA2_START], "constant"),
    ) => real_get |m| m.derivative()[1];
    DER_OMEGA1 = 18: Variable::derivative_of(
        vr::OMEGA1,
        "der(omega1)",
        "Model Exchange: angular acceleration of link 1, row 1 of J0(theta)^-1 (tau - D0(theta) omega^2 - F0 omega) (eq. 16)",
        "rad/s2",
        ACCELERATION,
        ACCELERATION_AT_START,
    ) => real_get |m| m.derivative()[2];
    DER_OMEGA2 = 19: Variable::derivative_of(
        vr::OMEGA2,
        "der(omega2)",
        "Model Exchange: angular acceleration of link 2, row 2 of J0(theta)^-1 (tau - D0(theta) omega^2 - F0 omega) (eq. 16)",
        "rad/s2",
        ACCELERATION,
        ACCELERATION_AT_START,
    ) => real_get |m| m.derivative()[3];
    M1 = 20: parameter("m1", "Mass of link 1", T2.m1, "kg", None, Some(0.0))
        => real |m| m.params.m1;
    M2 = 21: parameter("m2", "Mass of link 2", T2.m2, "kg", None, Some(0.0))
        => real |m| m.params.m2;
    L1 = 22: parameter(
        "l1",
        "Joint-to-centre-of-gravity distance of link 1 (half its length)",
        T2.l1,
        "m",
        None,
        Some(0.0),
    ) => real |m| m.params.l1;
    L2 = 23: parameter(
        "l2",
        "Joint-to-centre-of-gravity distance of link 2 (half its length)",
        T2.l2,
        "m",
        None,
        Some(0.0),
    ) => real |m| m.params.l2;
    F1 = 24: parameter("f1", "Viscous friction of motor shaft 1", T2.f1, "kg.m2/s", None, Some(0.0))
        => real |m| m.params.f1;
    F2 = 25: parameter(
        "f2",
        "Viscous friction of motor shaft 2 (acts on der(theta2) - der(theta1))",
        T2.f2,
        "kg.m2/s",
        None,
        Some(0.0),
    ) => real |m| m.params.f2;
    H1 = 26: parameter("h1", "Moment of inertia of motor 1", T2.h1, "kg.m2", None, Some(0.0))
        => real |m| m.params.h1;
    H2 = 27: parameter("h2", "Moment of inertia of motor 2", T2.h2, "kg.m2", None, Some(0.0))
        => real |m| m.params.h2;
    THETA1_START = 30: parameter("theta1_start", "Initial theta1", 0.0, "rad", Some("deg"), None)
        => real |m| m.start[0];
    THETA2_START = 31: parameter("theta2_start", "Initial theta2", 0.0, "rad", Some("deg"), None)
        => real |m| m.start[1];
    OMEGA1_START = 32: parameter("omega1_start", "Initial omega1", 0.0, "rad/s", Some("deg/s"), None)
        => real |m| m.start[2];
    OMEGA2_START = 33: parameter("omega2_start", "Initial omega2", 0.0, "rad/s", Some("deg/s"), None)
        => real |m| m.start[3];
    MAX_STEP = 40: Variable::parameter(
        "max_step",
        "Largest internal integrator step (Runge-Kutta, order 6): each communication \
         step h is split into ceil(h/max_step) equal sub-steps",
        VarType::Real {
            start: Some(DEFAULT_MAX_STEP),
            unit: Some("s"),
            display_unit: None,
            min: Some(1e-9),
            max: Some(1.0),
            min_exclusive: false,
        },
    ) => real |m| m.max_step;
}
