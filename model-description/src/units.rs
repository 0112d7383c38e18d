//! Ready-made units for FMU tables: SI base exponents in FMI 2.0 notation (`kg.m2/s`, …)
//! with the usual display units. An FMU lists the ones it uses in its
//! [`ModelInfo::units`](crate::ModelInfo::units), e.g. `units: &[units::S, units::RAD]`.

use crate::{DEG_PER_RAD, DisplayUnit, Unit};

/// Second.
pub const S: Unit = Unit::new("s").s(1);
/// Radian, displayed in degrees.
pub const RAD: Unit = Unit::new("rad")
    .rad(1)
    .display_units(&[DisplayUnit::new("deg", DEG_PER_RAD)]);
/// Radian per second, displayed in degrees per second.
pub const RAD_PER_S: Unit = Unit::new("rad/s")
    .s(-1)
    .rad(1)
    .display_units(&[DisplayUnit::new("deg/s", DEG_PER_RAD)]);
/// Radian per second squared (an angular acceleration), displayed in degrees per second
/// squared.
pub const RAD_PER_S2: Unit = Unit::new("rad/s2")
    .s(-2)
    .rad(1)
    .display_units(&[DisplayUnit::new("deg/s2", DEG_PER_RAD)]);
/// Metre, displayed in millimetres.
pub const M: Unit = Unit::new("m")
    .m(1)
    .display_units(&[DisplayUnit::new("mm", 1000.0)]);
/// Kilogram.
pub const KG: Unit = Unit::new("kg").kg(1);
/// Newton metre (torque).
pub const N_M: Unit = Unit::new("N.m").kg(1).m(2).s(-2);
/// Kilogram square metre (moment of inertia).
pub const KG_M2: Unit = Unit::new("kg.m2").kg(1).m(2);
/// Kilogram square metre per second: a viscous friction coefficient, torque per angular rate
/// (N.m.s/rad = kg.m2/s with the radian dimensionless).
pub const KG_M2_PER_S: Unit = Unit::new("kg.m2/s").kg(1).m(2).s(-1);
/// Per second (a bandwidth).
pub const PER_S: Unit = Unit::new("1/s").s(-1);
/// Newton metre per radian (a proportional gain on an angle).
pub const N_M_PER_RAD: Unit = Unit::new("N.m/rad").kg(1).m(2).s(-2).rad(-1);
/// Newton metre per radian second (an integral gain on an angle).
pub const N_M_PER_RAD_S: Unit = Unit::new("N.m/(rad.s)").kg(1).m(2).s(-3).rad(-1);
/// Newton metre second per radian (a derivative gain on an angle).
pub const N_M_S_PER_RAD: Unit = Unit::new("N.m.s/rad").kg(1).m(2).s(-1).rad(-1);

/// Every unit of this module, in declaration order: the order in which
/// `fmi2_export::declare_variables!` (its `info` form) lists the units an FMU's variables use
/// in [`ModelInfo::units`](crate::ModelInfo::units), hence in `<UnitDefinitions>`.
pub const ALL: &[Unit] = &[
    S,
    RAD,
    RAD_PER_S,
    RAD_PER_S2,
    M,
    KG,
    N_M,
    KG_M2,
    KG_M2_PER_S,
    PER_S,
    N_M_PER_RAD,
    N_M_PER_RAD_S,
    N_M_S_PER_RAD,
];
