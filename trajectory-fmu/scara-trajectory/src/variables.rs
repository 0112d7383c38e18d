//! The interface of the `ScaraTrajectory` FMU: reference joint angles, rates and tip position
//! of the two-link SCARA robot along a path of the tip (hold, straight line, circle).
//!
//! Each variable is declared once, in the
//! [`fmi2_export::declare_variables!`](macro@fmi2_export::declare_variables) block below: its
//! value reference, its `<ScalarVariable>` row and where it lives in [`ScaraTrajectory`].

use model_description::{DefaultExperiment, Dependencies, VarType, Variable};
use scara_robot::ScaraParams;

use crate::model::ScaraTrajectory;
pub use crate::path::{Elbow, PathKind, elbow, path_kind};

/// Table 2 of the paper: the start values of the link half-lengths.
const T2: ScaraParams = ScaraParams::TABLE2;

/// Bound of `theta1_start`, `theta2_start` (rad): far beyond any real pose (about 160 000
/// turns, as the controller's angle inputs), small enough that `θ2 − θ1` and the angles'
/// sines keep about 1e-10 rad of precision.
pub use crate::path::ANGLE_LIMIT;

/// Default `theta2_start`: π/2, a bent arm (tip at (0.112, 0.140) m with Table 2).
pub const THETA2_START_DEFAULT: f64 = std::f64::consts::FRAC_PI_2;

/// A Real parameter type without bounds: [`VarType::real`] with the given `start`.
const fn free(start: f64, unit: &'static str, display_unit: Option<&'static str>) -> VarType {
    VarType::real(Some(start), Some(unit), display_unit, None)
}

/// `<InitialUnknowns>` of a reference angle (FMI 2.0.4 §2.2.8; [`Dependencies`]): in
/// Initialization Mode the outputs show the start pose at rest (`ScaraTrajectory::current`),
/// so each angle is its start value (a `constant` factor, 1), the rates are 0
/// ([`Dependencies::None`]) and the tip is [`TIP_AT_START`]; the path's other parameters only
/// act from `fmi2ExitInitializationMode` on. There are no inputs, so every `<Outputs>` entry
/// is `dependencies=""` ([`Variable::output`]).
const fn at_start(start: &'static [u32]) -> Dependencies {
    Dependencies::On(start, "constant")
}

/// `<InitialUnknowns>` of the reference tip `x_ref`, `y_ref`: the tip of the start angles,
/// `2 l1 sin(theta1) + 2 l2 sin(theta2)` (and the cosines).
const TIP_AT_START: Dependencies = Dependencies::On(
    &[vr::L1, vr::L2, vr::THETA1_START, vr::THETA2_START],
    "dependent",
);

fmi2_export::declare_variables! {
    model ScaraTrajectory;
    /// The `ScaraTrajectory` FMU.
    info TRAJECTORY {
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
        model_exchange: true,
    }
    THETA1_REF = 10: Variable::output(
        "theta1_ref",
        "Reference absolute angle of link 1 from the y axis",
        "rad",
        Some("deg"),
    ).with_initial_dependencies(at_start(&[vr::THETA1_START])) => real_get |m| m.current().theta[0];
    THETA2_REF = 11: Variable::output(
        "theta2_ref",
        "Reference absolute angle of link 2 from the y axis",
        "rad",
        Some("deg"),
    ).with_initial_dependencies(at_start(&[vr::THETA2_START])) => real_get |m| m.current().theta[1];
    OMEGA1_REF = 12: Variable::output(
        "omega1_ref",
        "Reference angular rate der(theta1_ref)",
        "rad/s",
        Some("deg/s"),
    ).with_initial_dependencies(Dependencies::None) => real_get |m| m.current().omega[0];
    OMEGA2_REF = 13: Variable::output(
        "omega2_ref",
        "Reference angular rate der(theta2_ref)",
        "rad/s",
        Some("deg/s"),
    ).with_initial_dependencies(Dependencies::None) => real_get |m| m.current().omega[1];
    X_REF = 14: Variable::output(
        "x_ref",
        "Reference arm tip x = 2 l1 sin(theta1_ref) + 2 l2 sin(theta2_ref)",
        "m",
        Some("mm"),
    ).with_initial_dependencies(TIP_AT_START) => real_get |m| m.current().p[0];
    Y_REF = 15: Variable::output(
        "y_ref",
        "Reference arm tip y = 2 l1 cos(theta1_ref) + 2 l2 cos(theta2_ref)",
        "m",
        Some("mm"),
    ).with_initial_dependencies(TIP_AT_START) => real_get |m| m.current().p[1];
    PATH = 20: Variable::switch(
        "path",
        "Path of the tip: 1 = hold the start pose, 2 = straight line to (x_end, y_end), 3 = circle around (x_center, y_center) through the start point",
        path_kind::HOLD,
        path_kind::HOLD,
        path_kind::CIRCLE,
    ) => enumerated |m| m.spec.path;
    ELBOW = 21: Variable::switch(
        "elbow",
        "Inverse-kinematics branch: 0 = the branch of the start pose, 1 = theta2 - theta1 in (0, pi), 2 = theta2 - theta1 in (-pi, 0); a branch without the start pose is refused",
        elbow::START,
        elbow::START,
        elbow::NEGATIVE,
    ) => enumerated |m| m.spec.elbow;
    L1 = 22: Variable::parameter(
        "l1",
        "Joint-to-centre-of-gravity distance of link 1 (half its length, > 0)",
        VarType::positive(T2.l1, Some("m")),
    ) => real |m| m.spec.l[0];
    L2 = 23: Variable::parameter(
        "l2",
        "Joint-to-centre-of-gravity distance of link 2 (half its length, > 0)",
        VarType::positive(T2.l2, Some("m")),
    ) => real |m| m.spec.l[1];
    THETA1_START = 30: Variable::parameter(
        "theta1_start",
        "theta1 at the start of the path (and before t_start)",
        VarType::angle(0.0, ANGLE_LIMIT),
    ) => real |m| m.spec.theta_start[0];
    THETA2_START = 31: Variable::parameter(
        "theta2_start",
        "theta2 at the start of the path (and before t_start)",
        VarType::angle(THETA2_START_DEFAULT, ANGLE_LIMIT),
    ) => real |m| m.spec.theta_start[1];
    T_START = 32: Variable::parameter(
        "t_start",
        "Time the motion starts (line and circle)",
        free(0.1, "s", None),
    ) => real |m| m.spec.t_start;
    X_END = 40: Variable::parameter(
        "x_end",
        "Line: end point x",
        free(0.162, "m", None),
    ) => real |m| m.spec.end[0];
    Y_END = 41: Variable::parameter(
        "y_end",
        "Line: end point y",
        free(0.140, "m", None),
    ) => real |m| m.spec.end[1];
    DURATION = 42: Variable::parameter(
        "duration",
        "Line: duration of the motion (> 0)",
        VarType::positive(0.5, Some("s")),
    ) => real |m| m.spec.duration;
    X_CENTER = 50: Variable::parameter(
        "x_center",
        "Circle: center x (the radius is the distance from the center to the start point)",
        free(0.092, "m", None),
    ) => real |m| m.spec.center[0];
    Y_CENTER = 51: Variable::parameter(
        "y_center",
        "Circle: center y",
        free(0.140, "m", None),
    ) => real |m| m.spec.center[1];
    PERIOD = 52: Variable::parameter(
        "period",
        "Circle: time per turn (> 0); the motion takes turns * period",
        VarType::positive(1.0, Some("s")),
    ) => real |m| m.spec.period;
    TURNS = 53: Variable::parameter(
        "turns",
        "Circle: number of counter-clockwise turns (> 0)",
        VarType::positive(1.0, None),
    ) => real |m| m.spec.turns;
    MARGIN = 60: Variable::parameter(
        "margin",
        "Distance the path keeps from the workspace boundary: |L1 - L2| + margin <= r <= L1 + L2 - margin",
        VarType::real(Some(0.001), Some("m"), None, Some(0.0)),
    ) => real |m| m.spec.margin;
}

#[cfg(test)]
mod tests {
    use fmi2_export::variables::check_enumerated;

    use super::*;

    /// `path` and `elbow`: each enum covers exactly its row's `min..=max` and round-trips
    /// through the generated accessors.
    #[test]
    fn the_enums_are_the_rows_values() {
        let path: Vec<i32> = PathKind::ALL.iter().map(|&e| i32::from(e)).collect();
        check_enumerated::<ScaraTrajectory>(vr::PATH, &path).unwrap();
        let elbow: Vec<i32> = Elbow::ALL.iter().map(|&e| i32::from(e)).collect();
        check_enumerated::<ScaraTrajectory>(vr::ELBOW, &elbow).unwrap();
    }
}
