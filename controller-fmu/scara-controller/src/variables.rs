//! The interface of the `ScaraController` FMU: the IMC position controller of the paper
//! (section 3) with IMC filter and reference filter, and the PID of Table 3, selectable.
//!
//! Each variable is declared once, in the
//! [`fmi2_export::declare_variables!`](macro@fmi2_export::declare_variables) block below: its
//! value reference, its `<ScalarVariable>` row and where it lives in [`ScaraController`].

use model_description::{
    Causality, DefaultExperiment, Dependencies, Initial, VarType, Variability, Variable,
};
use scara_robot::ScaraParams;

use crate::model::ScaraController;
use crate::schedule;

/// Table 2 of the paper: the start values of the nominal model.
const T2: ScaraParams = ScaraParams::TABLE2;

fmi2_export::enumerated! {
    /// `mode` (row `MODE`): which control law.
    #[derive(Default)]
    pub enum Mode {
        /// Internal Model Control (paper section 3).
        #[default]
        Imc = 1,
        /// The PID of Table 3.
        Pid = 2,
    }
}

fmi2_export::enumerated! {
    /// `structure` (row `STRUCTURE`): which realisation of the IMC law.
    #[derive(Default)]
    pub enum Structure {
        /// The classical equivalent `C = Q (I - P~ Q)^-1` (internally stable).
        #[default]
        Classical = 1,
        /// The literal IMC with the internal model `P~` in parallel (marginally stable).
        Literal = 2,
    }
}

fmi2_export::enumerated! {
    /// `reference` (row `REFERENCE`): where the reference angles come from.
    #[derive(Default)]
    pub enum ReferenceSource {
        /// The internal step at `step_time` to `(step_theta1, step_theta2)`.
        #[default]
        InternalStep = 1,
        /// The inputs `theta1_ref`, `theta2_ref`.
        External = 2,
    }
}

fmi2_export::enumerated! {
    /// `master_delay` (row `MASTER_DELAY`), the older form of `master_algorithm`
    /// ([`crate::schedule::Algorithm::from_params`] interprets it, the one place).
    #[derive(Default)]
    pub enum MasterDelay {
        /// Left at its start value: `master_algorithm` decides.
        #[default]
        Unset = -1,
        /// Pins Gauss-Seidel (the torques use the angles set at the same point).
        GaussSeidel = 0,
        /// Pins Jacobi (every torque uses the angles predicted one step ahead).
        Jacobi = 1,
    }
}

/// The values of `mode` as the Integers a master sets ([`Mode`]).
pub mod mode {
    use super::Mode;
    pub const IMC: i32 = Mode::Imc as i32;
    pub const PID: i32 = Mode::Pid as i32;
}

/// The values of `structure` as the Integers a master sets ([`Structure`]).
pub mod structure {
    use super::Structure;
    pub const CLASSICAL: i32 = Structure::Classical as i32;
    pub const LITERAL: i32 = Structure::Literal as i32;
}

/// The values of `reference` as the Integers a master sets ([`ReferenceSource`]).
pub mod reference {
    use super::ReferenceSource;
    pub const INTERNAL_STEP: i32 = ReferenceSource::InternalStep as i32;
    pub const EXTERNAL: i32 = ReferenceSource::External as i32;
}

/// The largest supported `master_delay` (communication steps).
pub const MASTER_DELAY_MAX: i32 = MasterDelay::Jacobi as i32;

/// The largest `master_algorithm` ([`crate::schedule::value`]).
pub const MASTER_ALGORITHM_MAX: i32 = crate::schedule::value::STAGGERED_CONTROLLER_FIRST;

/// The smallest and largest supported IMC filter order `n`.
pub const N_MIN: i32 = 3;
pub const N_MAX: i32 = 6;

/// Bound of the angle inputs (rad): far beyond any real motion (about 160 000 turns), and
/// small enough that the torques `C x + D w` cannot overflow.
pub const INPUT_ANGLE_LIMIT: f64 = 1e6;

/// 30 degrees in radians: the paper's step of theta1 (section 4.2).
pub const STEP_THETA1_DEFAULT: f64 = std::f64::consts::PI / 6.0;

/// An angle input (start 0): [`Variable::input`] (continuous, no `initial`) of type
/// [`VarType::angle`] with `|x| <= INPUT_ANGLE_LIMIT`.
const fn input(name: &'static str, description: &'static str) -> Variable {
    Variable::input(name, description, VarType::angle(0.0, INPUT_ANGLE_LIMIT))
}

/// An Integer switch with the alternatives `1..=max`: [`Variable::switch`].
const fn switch(name: &'static str, description: &'static str, start: i32, max: i32) -> Variable {
    Variable::switch(name, description, start, 1, max)
}

/// An internal angle: [`Variable::new`] (`causality = "local"`, `variability = "continuous"`)
/// with `initial = "calculated"`, Real in rad shown in deg, no start value, no bounds.
const fn local(name: &'static str, description: &'static str) -> Variable {
    let ty = VarType::real(None, Some("rad"), Some("deg"), None);
    Variable {
        initial: Some(Initial::Calculated),
        ..Variable::new(name, description, ty)
    }
}

/// The inputs every torque depends on (direct feedthrough).
const TAU_DEPENDS_ON: &[u32] = &[vr::THETA1, vr::THETA2, vr::THETA1_REF, vr::THETA2_REF];

/// A torque output: [`Variable::output`] (continuous, calculated, N.m, no bounds) that
/// depends on [`TAU_DEPENDS_ON`] (`dependenciesKind = "dependent"`).
///
/// Those are its `<Outputs>` dependencies (FMI 2.0.4 §2.2.8; [`Dependencies`]): at a
/// communication point `τ = C x + D w` with `w = [r1, r2, θ1, θ2]`, and `D` couples both
/// joints (IMC: `D = J diag(3/λ1², 3/λ2²)` for `n = 3`, `J` not diagonal). The measured
/// angles act directly unless the master reads before it sets them (then the one-step
/// prediction is used) or is staggered; the external reference acts directly with
/// `reference = 2` when it is not filtered (PID, or `Tr = 0`): the list is the union over
/// the parameters. In Initialization Mode see [`TAU1_INITIAL`].
const fn output(name: &'static str, description: &'static str) -> Variable {
    Variable::output(name, description, "N.m", None)
        .with_dependencies(Dependencies::On(TAU_DEPENDS_ON, "dependent"))
}

/// `<InitialUnknowns>` of `tau1`: in Initialization Mode the state is zero, so
/// `τ = D w` with the block of the current parameters and the reference at the start time.
/// IMC: `τ1 = J11 d1 e1 + J12 d2 e2` with `e_i = r_i − θ_i`, `d_i = 3/λ_i²` for `n_i = 3`
/// (0 for `n_i ≥ 4`), `J11 = (m1 + 4 m2) l1² + 4/3 m1 l1² + h1`, `J12 = 2 m2 l1 l2`; PID:
/// `τ1 = (Kp1 + Kd1 N) e1`. The reference `r_i` is `theta_i_ref` (`reference = 2`) or the
/// internal step at the start time, through the reference filter for IMC (`step_time`,
/// `step_theta_i`, `Tr_i` or `n_i λ_i`). Not listed: the friction `f1`, `f2` and the integral
/// gains (they act through the state), the other joint's gains and inertia `h2`, the IMC
/// `structure` (the same `D`), and `master_delay`, `master_algorithm`, which only decide
/// whether the parameters are valid.
const TAU1_INITIAL: Dependencies = Dependencies::On(
    &[
        vr::THETA1,
        vr::THETA2,
        vr::THETA1_REF,
        vr::THETA2_REF,
        vr::MODE,
        vr::REFERENCE,
        vr::LAMBDA1,
        vr::LAMBDA2,
        vr::N1,
        vr::N2,
        vr::TR1,
        vr::TR2,
        vr::KP1,
        vr::KD1,
        vr::N,
        vr::M1,
        vr::M2,
        vr::L1,
        vr::L2,
        vr::H1,
        vr::STEP_TIME,
        vr::STEP_THETA1,
        vr::STEP_THETA2,
    ],
    "dependent",
);

/// `<InitialUnknowns>` of `tau2`: as [`TAU1_INITIAL`] with `τ2 = J12 d1 e1 + J22 d2 e2`,
/// `J22 = m2 l2² + 4/3 m2 l2² + h2` (so neither `m1` nor `h1`), and the PID `τ2 = (Kp2 + Kd2
/// N) e2`.
const TAU2_INITIAL: Dependencies = Dependencies::On(
    &[
        vr::THETA1,
        vr::THETA2,
        vr::THETA1_REF,
        vr::THETA2_REF,
        vr::MODE,
        vr::REFERENCE,
        vr::LAMBDA1,
        vr::LAMBDA2,
        vr::N1,
        vr::N2,
        vr::TR1,
        vr::TR2,
        vr::KP2,
        vr::KD2,
        vr::N,
        vr::M2,
        vr::L1,
        vr::L2,
        vr::H2,
        vr::STEP_TIME,
        vr::STEP_THETA1,
        vr::STEP_THETA2,
    ],
    "dependent",
);

/// The reference filter time constant in use: `causality = "calculatedParameter"`,
/// `variability = "fixed"`, `initial = "calculated"`, Real in s, no start value, no bounds.
const fn tr_effective(name: &'static str, description: &'static str) -> Variable {
    let ty = VarType::real(None, Some("s"), None, None);
    Variable {
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Calculated),
        ..Variable::new(name, description, ty)
    }
}

fmi2_export::declare_variables! {
    model ScaraController;
    /// The `ScaraController` FMU.
    info CONTROLLER {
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
        model_exchange: true,
    }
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
    ).with_initial_dependencies(TAU1_INITIAL) => real_get |m| m.tau(0);
    TAU2 = 11: output(
        "tau2",
        "Torque command for joint 2 (to the plant's tau2)",
    ).with_initial_dependencies(TAU2_INITIAL) => real_get |m| m.tau(1);
    TAU_TIME = 12: Variable::output(
        "tau_time",
        "Time stamp of tau1, tau2: the communication point they belong to, the start of the step over which they are to be held (to the plant's tau_time: lets it hold them over the right step in a master that steps the controller first)",
        "s",
        None,
    )
    // At a communication point and in Initialization Mode: the current point (the start
    // time), whatever the inputs and parameters.
    .with_initial_dependencies(Dependencies::None) => real_get |m| m.tau_time();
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
    ) => enumerated |m| m.p.mode;
    STRUCTURE = 31: switch(
        "structure",
        "IMC realisation: 1 = classical equivalent C = Q (I - P~ Q)^-1 (internally stable), 2 = literal IMC with the internal model P~ in parallel (marginally stable)",
        structure::CLASSICAL,
        structure::LITERAL,
    ) => enumerated |m| m.p.structure;
    REFERENCE = 32: switch(
        "reference",
        "Reference source: 1 = internal step at step_time to (step_theta1, step_theta2), 2 = external inputs theta1_ref, theta2_ref",
        reference::INTERNAL_STEP,
        reference::EXTERNAL,
    ) => enumerated |m| m.p.reference;
    MASTER_DELAY = 33: Variable::parameter(
        "master_delay",
        "The older form of master_algorithm, for parameter sets that pin it: -1 (default) = as master_algorithm; 0 = Gauss-Seidel (the torques use the angles set at the same point); 1 = Jacobi (every torque uses the angles predicted one step ahead with the internal model)",
        VarType::integer(schedule::value::DELAY_UNSET, schedule::value::DELAY_UNSET, MASTER_DELAY_MAX),
    ) => enumerated |m| m.p.master_delay;
    MASTER_ALGORITHM = 34: Variable::parameter(
        "master_algorithm",
        "The co-simulation master's algorithm: 0 (default) = automatic, detected from the order of the master's calls and the angles' response; 1 = Gauss-Seidel (angles set before the torques are read); 2 = Jacobi (torques read before the angles are set, predicted one step ahead); 3 = staggered, plant stepped first; 4 = staggered, controller stepped first (outputs read after each FMU's step)",
        VarType::integer(schedule::value::AUTO, schedule::value::AUTO, MASTER_ALGORITHM_MAX),
    ) => enumerated |m| m.p.master_algorithm;
    LAMBDA1 = 40: Variable::parameter(
        "lambda1",
        "IMC filter time constant of joint 1 (> 0)",
        VarType::positive(0.01, Some("s")),
    ) => real |m| m.p.lambda[0];
    LAMBDA2 = 41: Variable::parameter(
        "lambda2",
        "IMC filter time constant of joint 2 (> 0)",
        VarType::positive(0.01, Some("s")),
    ) => real |m| m.p.lambda[1];
    N1 = 42: Variable::parameter(
        "n1",
        "IMC filter order of joint 1: f1 = (n1 lambda1 s + 1)/(lambda1 s + 1)^n1",
        VarType::integer(3, N_MIN, N_MAX),
    ) => integer |m| m.p.n[0];
    N2 = 43: Variable::parameter(
        "n2",
        "IMC filter order of joint 2: f2 = (n2 lambda2 s + 1)/(lambda2 s + 1)^n2",
        VarType::integer(3, N_MIN, N_MAX),
    ) => integer |m| m.p.n[1];
    TR1 = 44: Variable::parameter(
        "Tr1",
        "Reference filter time constant of joint 1; negative (default) = automatic n1*lambda1, 0 = no reference filter",
        VarType::real(Some(-1.0), Some("s"), None, None),
    ) => real |m| m.p.tr[0];
    TR2 = 45: Variable::parameter(
        "Tr2",
        "Reference filter time constant of joint 2; negative (default) = automatic n2*lambda2, 0 = no reference filter",
        VarType::real(Some(-1.0), Some("s"), None, None),
    ) => real |m| m.p.tr[1];
    TR1_EFFECTIVE = 46: tr_effective(
        "Tr1_effective",
        "Reference filter time constant used for joint 1",
    ) // `Tr1`, or `n1 lambda1` if `Tr1 < 0`.
    .with_initial_dependencies(Dependencies::On(&[vr::LAMBDA1, vr::N1, vr::TR1], "dependent"))
        => real_get |m| m.p.tr_effective(0);
    TR2_EFFECTIVE = 47: tr_effective(
        "Tr2_effective",
        "Reference filter time constant used for joint 2",
    ) // `Tr2`, or `n2 lambda2` if `Tr2 < 0`.
    .with_initial_dependencies(Dependencies::On(&[vr::LAMBDA2, vr::N2, vr::TR2], "dependent"))
        => real_get |m| m.p.tr_effective(1);
    KP1 = 50: Variable::parameter(
        "Kp1",
        "PID proportional gain, joint 1",
        VarType::real(Some(0.5), Some("N.m/rad"), None, Some(0.0)),
    ) => real |m| m.p.gains[0].kp;
    KI1 = 51: Variable::parameter(
        "Ki1",
        "PID integral gain, joint 1",
        VarType::real(Some(0.5), Some("N.m/(rad.s)"), None, Some(0.0)),
    ) => real |m| m.p.gains[0].ki;
    KD1 = 52: Variable::parameter(
        "Kd1",
        "PID derivative gain, joint 1",
        VarType::real(Some(0.5), Some("N.m.s/rad"), None, Some(0.0)),
    ) => real |m| m.p.gains[0].kd;
    KP2 = 53: Variable::parameter(
        "Kp2",
        "PID proportional gain, joint 2",
        VarType::real(Some(1.0), Some("N.m/rad"), None, Some(0.0)),
    ) => real |m| m.p.gains[1].kp;
    KI2 = 54: Variable::parameter(
        "Ki2",
        "PID integral gain, joint 2",
        VarType::real(Some(1.0), Some("N.m/(rad.s)"), None, Some(0.0)),
    ) => real |m| m.p.gains[1].ki;
    KD2 = 55: Variable::parameter(
        "Kd2",
        "PID derivative gain, joint 2",
        VarType::real(Some(1.0), Some("N.m.s/rad"), None, Some(0.0)),
    ) => real |m| m.p.gains[1].kd;
    N = 56: Variable::parameter(
        "N",
        "PID derivative filter bandwidth: D term Kd N s/(s + N) (> 0)",
        VarType::positive(100.0, Some("1/s")),
    ) => real |m| m.p.big_n;
    M1 = 60: Variable::parameter(
        "m1",
        "Nominal model: mass of link 1",
        VarType::real(Some(T2.m1), Some("kg"), None, Some(0.0)),
    ) => real |m| m.p.nominal.m1;
    M2 = 61: Variable::parameter(
        "m2",
        "Nominal model: mass of link 2",
        VarType::real(Some(T2.m2), Some("kg"), None, Some(0.0)),
    ) => real |m| m.p.nominal.m2;
    L1 = 62: Variable::parameter(
        "l1",
        "Nominal model: joint-to-centre-of-gravity distance of link 1",
        VarType::real(Some(T2.l1), Some("m"), None, Some(0.0)),
    ) => real |m| m.p.nominal.l1;
    L2 = 63: Variable::parameter(
        "l2",
        "Nominal model: joint-to-centre-of-gravity distance of link 2",
        VarType::real(Some(T2.l2), Some("m"), None, Some(0.0)),
    ) => real |m| m.p.nominal.l2;
    F1 = 64: Variable::parameter(
        "f1",
        "Nominal model: viscous friction of motor shaft 1",
        VarType::real(Some(T2.f1), Some("kg.m2/s"), None, Some(0.0)),
    ) => real |m| m.p.nominal.f1;
    F2 = 65: Variable::parameter(
        "f2",
        "Nominal model: viscous friction of motor shaft 2",
        VarType::real(Some(T2.f2), Some("kg.m2/s"), None, Some(0.0)),
    ) => real |m| m.p.nominal.f2;
    H1 = 66: Variable::parameter(
        "h1",
        "Nominal model: moment of inertia of motor 1",
        VarType::real(Some(T2.h1), Some("kg.m2"), None, Some(0.0)),
    ) => real |m| m.p.nominal.h1;
    H2 = 67: Variable::parameter(
        "h2",
        "Nominal model: moment of inertia of motor 2",
        VarType::real(Some(T2.h2), Some("kg.m2"), None, Some(0.0)),
    ) => real |m| m.p.nominal.h2;
    STEP_TIME = 70: Variable::parameter(
        "step_time",
        "Time of the internal reference step",
        VarType::real(Some(0.1), Some("s"), None, None),
    ) => real |m| m.p.step_time;
    STEP_THETA1 = 71: Variable::parameter(
        "step_theta1",
        "Internal step reference for theta1 after step_time (0 before)",
        VarType::real(Some(STEP_THETA1_DEFAULT), Some("rad"), Some("deg"), None),
    ) => real |m| m.p.step_theta[0];
    STEP_THETA2 = 72: Variable::parameter(
        "step_theta2",
        "Internal step reference for theta2 after step_time (0 before)",
        VarType::real(Some(0.0), Some("rad"), Some("deg"), None),
    ) => real |m| m.p.step_theta[1];
    SAMPLE_PERIOD = 73: Variable::parameter(
        "sample_period",
        "Model Exchange: the sampling period h; the controller samples its inputs at the time events t0 + k h (and step_time) and holds its outputs between them. Unused in Co-Simulation, where the communication step is the sampling period",
        VarType::Real {
            start: Some(1e-3),
            unit: Some("s"),
            display_unit: None,
            min: Some(0.0),
            max: None,
            min_exclusive: true,
        },
    ) => real |m| m.p.sample_period;
}

#[cfg(test)]
mod tests {
    use fmi2_export::variables::check_enumerated;

    use super::*;
    use crate::schedule::Algorithm;

    /// Each switch's enum covers exactly its row's `min..=max` and round-trips through the
    /// generated accessors.
    #[test]
    fn the_enums_are_the_rows_values() {
        fn values<E: Copy>(all: &[E]) -> Vec<i32>
        where
            i32: From<E>,
        {
            all.iter().map(|&e| i32::from(e)).collect()
        }
        let check = check_enumerated::<ScaraController>;
        check(vr::MODE, &values(Mode::ALL)).unwrap();
        check(vr::STRUCTURE, &values(Structure::ALL)).unwrap();
        check(vr::REFERENCE, &values(ReferenceSource::ALL)).unwrap();
        check(vr::MASTER_DELAY, &values(MasterDelay::ALL)).unwrap();
        check(vr::MASTER_ALGORITHM, &values(Algorithm::ALL)).unwrap();
    }
}
