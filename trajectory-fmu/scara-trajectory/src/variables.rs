//! The interface of the `ScaraTrajectory` FMU: reference joint angles, rates and tip position
//! of the two-link SCARA robot along a path of the tip (hold, straight line, circle).
//!
//! Each variable is declared once, in the
//! [`fmi2_export::declare_variables!`](macro@fmi2_export::declare_variables) block below: its
//! value reference, its `<ScalarVariable>` row and where it lives in [`ScaraTrajectory`].

use model_description::{
    Causality, DefaultExperiment, Dependencies, Initial, ModelInfo, Unit, VarType, Variability,
    Variable, units,
};
use scara_robot::ScaraParams;

use crate::model::ScaraTrajectory;
pub use crate::path::{elbow, path_kind};

/// Table 2 of the paper: the start values of the link half-lengths.
const T2: ScaraParams = ScaraParams::TABLE2;

/// Bound of `theta1_start`, `theta2_start` (rad): far beyond any real pose (about 160 000
/// turns, as the controller's angle inputs), small enough that `θ2 − θ1` and the angles'
/// sines keep about 1e-10 rad of precision.
pub use crate::path::ANGLE_LIMIT;

/// Default `theta2_start`: π/2, a bent arm (tip at (0.112, 0.140) m with Table 2).
pub const THETA2_START_DEFAULT: f64 = std::f64::consts::FRAC_PI_2;

const fn real(
    start: Option<f64>,
    unit: Option<&'static str>,
    display_unit: Option<&'static str>,
    min: Option<f64>,
    min_exclusive: bool,
) -> VarType {
    VarType::Real {
        start,
        unit,
        display_unit,
        min,
        max: None,
        min_exclusive,
    }
}

const fn output(
    name: &'static str,
    description: &'static str,
    unit: &'static str,
    display_unit: Option<&'static str>,
) -> Variable {
    Variable {
        name,
        value_reference: 0,
        description,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        ty: real(None, Some(unit), display_unit, None, false),
        dependencies: Dependencies::None,
    }
}

const fn parameter(name: &'static str, description: &'static str, ty: VarType) -> Variable {
    Variable {
        name,
        value_reference: 0,
        description,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        ty,
        dependencies: Dependencies::NotListed,
    }
}

/// A Real parameter without bounds.
const fn free(start: f64, unit: &'static str, display_unit: Option<&'static str>) -> VarType {
    real(Some(start), Some(unit), display_unit, None, false)
}

/// A start angle: `|θ| <= ANGLE_LIMIT`.
const fn angle(start: f64) -> VarType {
    VarType::Real {
        start: Some(start),
        unit: Some("rad"),
        display_unit: Some("deg"),
        min: Some(-ANGLE_LIMIT),
        max: Some(ANGLE_LIMIT),
        min_exclusive: false,
    }
}

/// A Real parameter that must be `> 0`: `min = 0`, exclusive.
const fn positive(start: f64, unit: Option<&'static str>) -> VarType {
    real(Some(start), unit, None, Some(0.0), true)
}

/// An Integer switch: a fixed parameter whose values `min..=max` name alternatives (listed in
/// its description). Plain `<Integer>`, not `<Enumeration>`, as the controller's switches.
const fn switch(
    name: &'static str,
    description: &'static str,
    start: i32,
    min: i32,
    max: i32,
) -> Variable {
    parameter(
        name,
        description,
        VarType::Integer {
            start: Some(start),
            min: Some(min),
            max: Some(max),
        },
    )
}

fmi2_export::declare_variables! {
    model ScaraTrajectory;
    THETA1_REF = 10: output(
        "theta1_ref",
        "Reference absolute angle of link 1 from the y axis",
        "rad",
        Some("deg"),
    ) => real_get |m| m.current().theta[0];
    THETA2_REF = 11: output(
        "theta2_ref",
        "Reference absolute angle of link 2 from the y axis",
        "rad",
        Some("deg"),
    ) => real_get |m| m.current().theta[1];
    OMEGA1_REF = 12: output(
        "omega1_ref",
        "Reference angular rate der(theta1_ref)",
        "rad/s",
        Some("deg/s"),
    ) => real_get |m| m.current().omega[0];
    OMEGA2_REF = 13: output(
        "omega2_ref",
        "Reference angular rate der(theta2_ref)",
        "rad/s",
        Some("deg/s"),
    ) => real_get |m| m.current().omega[1];
    X_REF = 14: output(
        "x_ref",
        "Reference arm tip x = 2 l1 sin(theta1_ref) + 2 l2 sin(theta2_ref)",
        "m",
        Some("mm"),
    ) => real_get |m| m.current().p[0];
    Y_REF = 15: output(
        "y_ref",
        "Reference arm tip y = 2 l1 cos(theta1_ref) + 2 l2 cos(theta2_ref)",
        "m",
        Some("mm"),
    ) => real_get |m| m.current().p[1];
    PATH = 20: switch(
        "path",
        "Path of the tip: 1 = hold the start pose, 2 = straight line to (x_end, y_end), 3 = circle around (x_center, y_center) through the start point",
        path_kind::HOLD,
        path_kind::HOLD,
        path_kind::CIRCLE,
    ) => integer |m| m.spec.path;
    ELBOW = 21: switch(
        "elbow",
        "Inverse-kinematics branch: 0 = the branch of the start pose, 1 = theta2 - theta1 in (0, pi), 2 = theta2 - theta1 in (-pi, 0); a branch without the start pose is refused",
        elbow::START,
        elbow::START,
        elbow::NEGATIVE,
    ) => integer |m| m.spec.elbow;
    L1 = 22: parameter(
        "l1",
        "Joint-to-centre-of-gravity distance of link 1 (half its length, > 0)",
        positive(T2.l1, Some("m")),
    ) => real |m| m.spec.l[0];
    L2 = 23: parameter(
        "l2",
        "Joint-to-centre-of-gravity distance of link 2 (half its length, > 0)",
        positive(T2.l2, Some("m")),
    ) => real |m| m.spec.l[1];
    THETA1_START = 30: parameter(
        "theta1_start",
        "theta1 at the start of the path (and before t_start)",
        angle(0.0),
    ) => real |m| m.spec.theta_start[0];
    THETA2_START = 31: parameter(
        "theta2_start",
        "theta2 at the start of the path (and before t_start)",
        angle(THETA2_START_DEFAULT),
    ) => real |m| m.spec.theta_start[1];
    T_START = 32: parameter(
        "t_start",
        "Time the motion starts (line and circle)",
        free(0.1, "s", None),
    ) => real |m| m.spec.t_start;
    X_END = 40: parameter(
        "x_end",
        "Line: end point x",
        free(0.162, "m", None),
    ) => real |m| m.spec.end[0];
    Y_END = 41: parameter(
        "y_end",
        "Line: end point y",
        free(0.140, "m", None),
    ) => real |m| m.spec.end[1];
    DURATION = 42: parameter(
        "duration",
        "Line: duration of the motion (> 0)",
        positive(0.5, Some("s")),
    ) => real |m| m.spec.duration;
    X_CENTER = 50: parameter(
        "x_center",
        "Circle: center x (the radius is the distance from the center to the start point)",
        free(0.092, "m", None),
    ) => real |m| m.spec.center[0];
    Y_CENTER = 51: parameter(
        "y_center",
        "Circle: center y",
        free(0.140, "m", None),
    ) => real |m| m.spec.center[1];
    PERIOD = 52: parameter(
        "period",
        "Circle: time per turn (> 0); the motion takes turns * period",
        positive(1.0, Some("s")),
    ) => real |m| m.spec.period;
    TURNS = 53: parameter(
        "turns",
        "Circle: number of counter-clockwise turns (> 0)",
        positive(1.0, None),
    ) => real |m| m.spec.turns;
    MARGIN = 60: parameter(
        "margin",
        "Distance the path keeps from the workspace boundary: |L1 - L2| + margin <= r <= L1 + L2 - margin",
        real(Some(0.001), Some("m"), None, Some(0.0), false),
    ) => real |m| m.spec.margin;
}

/// The units the trajectory's variables use, in `<UnitDefinitions>` order.
pub const UNITS: &[Unit] = &[units::S, units::RAD, units::RAD_PER_S, units::M];

/// The `ScaraTrajectory` FMU.
pub const TRAJECTORY: ModelInfo = ModelInfo {
    model_name: "ScaraTrajectory",
    model_identifier: "ScaraTrajectory",
    guid: "{aefd855e-8f50-4493-90c9-095875494486}",
    description: "Reference trajectories of the two-link SCARA robot's tip (hold, straight \
                  line, circle; quintic time law): the joint angles and rates from closed-form \
                  inverse kinematics, and the tip position",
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
