//! The two-link SCARA robot of "Position Control of 2-Link SCARA Robot by using Internal
//! Model Control", once, for every crate that needs it: the plant FMU's equations of motion,
//! the controller FMU's nominal model, the benchmarks.
//!
//! - [`ScaraParams`]: the physical parameters (Table 1) with the values of Table 2
//!   ([`ScaraParams::TABLE2`]), and the inertia coefficients of eqs (8), (9), (18)-(21):
//!
//!   ```text
//!   J11 = (m1 + 4 m2) l1² + I1 + h1,  J12 = J21 = 2 m2 l1 l2,  J22 = m2 l2² + I2 + h2
//!   I_i = 4/3 m_i l_i²
//!   ```
//!
//!   (`l_i` is the joint-to-centre-of-gravity distance, half the link length; eq. (8) already
//!   contains `m_i l_i²`, which eq. (10) adds again: the equations are used as printed,
//!   `docs/design/paper-notes.md`, item 3.)
//! - [`Linearised`]: the model along parallel links `θ1 = θ2`, where `J0(θ) = J` is constant
//!   and `D0 = 0` (eqs 23-28): `J θ̈ + F0 θ̇ = τ`, `F0 = [[f1 + f2, −f2], [−f2, f2]]`.
//! - [`tip_position`]: the forward kinematics of eqs (5), (6).
//!
//! Angles are absolute, measured from the y axis (rad); torques act on the absolute angles
//! (N·m). Pure nalgebra, no FMI.
#![deny(unsafe_code)]

use core::fmt;

use nalgebra::{Matrix2, Vector2};

/// `v`, or a zero of its sign if `v` is subnormal (`0 < |v| < f64::MIN_POSITIVE`, about
/// 2.2e-308): the
/// flush of the discrete state updates of the plant (its `[θ, ω]` after each integrator
/// step) and of the controller (its block state, its reference filters).
///
/// Why: a state that decays towards zero over a long run (the velocities once the arm has
/// settled, a joint that does not move, a filter whose input went back to zero) passes through
/// the subnormal numbers, where arithmetic can cost many times more on x86 CPUs (a microcode
/// assist per operation on many of them), so that the late steps of a long run would be the
/// slowest. Flushing the state where it is updated keeps every later step on normal numbers
/// (and on exact zeros, which cost nothing extra). The effect on a result is below 2.3e-308 in
/// the state's unit (rad, rad/s, N·m·…), far below any tolerance, and a normal number, a
/// zero (of either sign: the bits of the products it feeds stay those of the unflushed
/// arithmetic), an infinity or a NaN passes unchanged. The host thread's floating-point control
/// (MXCSR's flush-to-zero and denormals-are-zero bits) is not touched: a library must not
/// change how its importer's own arithmetic rounds.
#[inline(always)]
pub fn flush_subnormal(v: f64) -> f64 {
    if v.is_subnormal() {
        0.0_f64.copysign(v)
    } else {
        v
    }
}

/// Physical parameters of the robot (Table 1), in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaraParams {
    /// Mass of link 1 (kg).
    pub m1: f64,
    /// Mass of link 2 (kg).
    pub m2: f64,
    /// Joint-to-centre-of-gravity distance of link 1, half its length (m).
    pub l1: f64,
    /// Joint-to-centre-of-gravity distance of link 2, half its length (m).
    pub l2: f64,
    /// Viscous friction of motor shaft 1, on `ω1` (kg·m²/s).
    pub f1: f64,
    /// Viscous friction of motor shaft 2, on the relative rate `ω2 - ω1` (kg·m²/s).
    pub f2: f64,
    /// Moment of inertia of motor 1 (kg·m²).
    pub h1: f64,
    /// Moment of inertia of motor 2 (kg·m²).
    pub h2: f64,
}

impl ScaraParams {
    /// The values of Table 2 of the paper: the one copy, which the FMUs' variable tables use
    /// as start values.
    pub const TABLE2: ScaraParams = ScaraParams {
        m1: 0.080,
        m2: 0.064,
        l1: 0.070,
        l2: 0.056,
        f1: 0.002,
        f2: 0.002,
        h1: 0.0025,
        h2: 0.0025,
    };

    /// `J11 = (m1 + 4 m2) l1² + I1 + h1` with `I1 = 4/3 m1 l1²` (eqs 8, 18) (kg·m²).
    pub fn j11(&self) -> f64 {
        let l1_sq = self.l1 * self.l1;
        (self.m1 + 4.0 * self.m2) * l1_sq + 4.0 / 3.0 * self.m1 * l1_sq + self.h1
    }

    /// `J12 = J21 = 2 m2 l1 l2` (eqs 19, 20) (kg·m²).
    pub fn j12(&self) -> f64 {
        2.0 * self.m2 * self.l1 * self.l2
    }

    /// `J22 = m2 l2² + I2 + h2` with `I2 = 4/3 m2 l2²` (eqs 9, 21) (kg·m²).
    pub fn j22(&self) -> f64 {
        let l2_sq = self.l2 * self.l2;
        self.m2 * l2_sq + 4.0 / 3.0 * self.m2 * l2_sq + self.h2
    }

    /// The friction matrix `F0 = [[f1 + f2, −f2], [−f2, f2]]` of eq. (17) (kg·m²/s).
    pub fn friction_matrix(&self) -> Matrix2<f64> {
        Matrix2::new(self.f1 + self.f2, -self.f2, -self.f2, self.f2)
    }

    /// The linearised model along parallel links (eqs 23-28), without any check of the
    /// parameters (see [`ScaraParams::check_mass_matrix`]).
    pub fn linearised(&self) -> Linearised {
        let j12 = self.j12();
        Linearised {
            j: Matrix2::new(self.j11(), j12, j12, self.j22()),
            f0: self.friction_matrix(),
        }
    }

    /// The one physical check of a parameter set: `J0(θ)` is symmetric positive definite at
    /// every angle. Since `det J0 = J11 J22 - J12² cos²(θ2 - θ1)` and `cos² ≤ 1`, the worst
    /// case is `|cos| = 1`: the condition is `J11 > 0` and `J11 J22 - J12² > 0`, a property of
    /// the parameters alone.
    ///
    /// The ranges of the single parameters (finite, `>= 0`) are not checked here: they are
    /// the `min` of each parameter's row in the FMUs' variable tables, which the export layer
    /// enforces on every Set and on every restored FMU state, so a parameter set reaching the
    /// physics through an FMU is within them. This check does not need them.
    ///
    /// Errors: [`DynamicsError::NonFinite`] if `J11`, `J12` or `J22` is not finite (products
    /// of finite parameters can overflow), [`DynamicsError::NotPositiveDefinite`] if the
    /// condition fails (or `J11 J22 - J12²` overflows).
    pub fn check_mass_matrix(&self) -> Result<(), DynamicsError> {
        let (j11, j12, j22) = (self.j11(), self.j12(), self.j22());
        if !(j11.is_finite() && j12.is_finite() && j22.is_finite()) {
            return Err(DynamicsError::NonFinite);
        }
        let worst_det = j11 * j22 - j12 * j12;
        if !(j11 > 0.0 && worst_det.is_finite() && worst_det > 0.0) {
            return Err(DynamicsError::NotPositiveDefinite);
        }
        Ok(())
    }
}

impl Default for ScaraParams {
    /// [`ScaraParams::TABLE2`].
    fn default() -> Self {
        Self::TABLE2
    }
}

/// The linear model `J θ̈ + F0 θ̇ = τ` of the robot along parallel links (eq. 29:
/// `P(s) = (J s² + F0 s)⁻¹`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearised {
    /// Inertia matrix `J = [[J11, J12], [J12, J22]]` of eq. (28) (kg·m²).
    pub j: Matrix2<f64>,
    /// Friction matrix `F0` of eq. (17) (kg·m²/s).
    pub f0: Matrix2<f64>,
}

/// Why a dynamics evaluation or a parameter set was rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum DynamicsError {
    /// An input, parameter or intermediate result is NaN or infinite.
    NonFinite,
    /// The mass matrix `J0(θ)` is not symmetric positive definite.
    NotPositiveDefinite,
    /// A parameter is out of range; the text names it and its constraint.
    InvalidParameter(&'static str),
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => f.write_str("non-finite value in the SCARA dynamics"),
            Self::NotPositiveDefinite => {
                f.write_str("mass matrix J0(theta) is not symmetric positive definite")
            }
            Self::InvalidParameter(problem) => write!(f, "invalid parameter: {problem}"),
        }
    }
}

impl std::error::Error for DynamicsError {}

/// Forward kinematics, eqs (5), (6): the arm-tip position `[x, y]` (m) of the link
/// half-lengths `l = [l1, l2]` (m, Table 2's `l1`, `l2`) at the absolute angles `theta`
/// (rad, from the y axis): `x = 2 l1 sin θ1 + 2 l2 sin θ2`, `y = 2 l1 cos θ1 + 2 l2 cos θ2`.
/// The one implementation in the product (the plant, the trajectory, the master's tracking
/// metrics); the test oracles keep their own.
pub fn tip(l: [f64; 2], theta: [f64; 2]) -> [f64; 2] {
    let (s1, c1) = theta[0].sin_cos();
    let (s2, c2) = theta[1].sin_cos();
    let (a, b) = (2.0 * l[0], 2.0 * l[1]);
    [a * s1 + b * s2, a * c1 + b * c2]
}

/// [`tip`] of the robot `p` at the angles `q` (rad): the arm-tip position `[x, y]` (m).
pub fn tip_position(p: &ScaraParams, q: &Vector2<f64>) -> Vector2<f64> {
    Vector2::from(tip([p.l1, p.l2], [q[0], q[1]]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2 by hand: J11 = (0.08 + 4·0.064)·0.07² + 4/3·0.08·0.07² + 0.0025.
    #[test]
    fn table2_inertias_by_hand() {
        let p = ScaraParams::TABLE2;
        let l1 = 0.07_f64 * 0.07;
        let l2 = 0.056_f64 * 0.056;
        assert!((p.j11() - (0.336 * l1 + 0.08 * 4.0 / 3.0 * l1 + 0.0025)).abs() < 1e-15);
        assert!((p.j12() - 2.0 * 0.064 * 0.07 * 0.056).abs() < 1e-15);
        assert!((p.j22() - (0.064 * l2 * 7.0 / 3.0 + 0.0025)).abs() < 1e-15);
        let lin = p.linearised();
        assert_eq!(lin.j[(0, 1)], lin.j[(1, 0)]);
        assert_eq!(lin.f0, Matrix2::new(0.004, -0.002, -0.002, 0.002));
        assert!(p.check_mass_matrix().is_ok());
    }

    /// A degenerate or overflowing inertia is refused, with the variant that says which;
    /// zero masses with the motors' inertias are a valid robot.
    #[test]
    fn degenerate_inertias_are_refused() {
        let zero = ScaraParams {
            m1: 0.0,
            m2: 0.0,
            l1: 0.0,
            l2: 0.0,
            f1: 0.0,
            f2: 0.0,
            h1: 0.0,
            h2: 0.0,
        };
        assert_eq!(
            zero.check_mass_matrix(),
            Err(DynamicsError::NotPositiveDefinite)
        );
        let p = ScaraParams::TABLE2;
        let massless = ScaraParams {
            m1: 0.0,
            m2: 0.0,
            ..p
        };
        assert_eq!(massless.check_mass_matrix(), Ok(()));
        let overflow = ScaraParams {
            m1: 1e300,
            l1: 1e10,
            ..p
        };
        assert_eq!(overflow.check_mass_matrix(), Err(DynamicsError::NonFinite));
        assert!(
            DynamicsError::NotPositiveDefinite
                .to_string()
                .contains("not symmetric positive definite")
        );
    }

    /// Subnormal numbers become a zero of their sign; the smallest normal number, zeros of
    /// both signs, infinities and NaN pass unchanged.
    #[test]
    fn subnormals_are_flushed_and_nothing_else() {
        for (v, zero) in [
            (f64::MIN_POSITIVE / 2.0, 0.0_f64),
            (-f64::MIN_POSITIVE / 2.0, -0.0),
            (5e-324, 0.0),
            (-5e-324, -0.0),
            (f64::from_bits(f64::MIN_POSITIVE.to_bits() - 1), 0.0),
        ] {
            assert!(v != 0.0 && v.abs() < f64::MIN_POSITIVE);
            assert_eq!(flush_subnormal(v).to_bits(), zero.to_bits(), "{v:e}");
        }
        for v in [
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            0.0,
            -0.0,
            1.0,
            -2.5e-300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(flush_subnormal(v).to_bits(), v.to_bits(), "{v:e}");
        }
        assert!(flush_subnormal(f64::NAN).is_nan());
    }

    /// Stretched along the y axis the tip is at y = 2 l1 + 2 l2.
    #[test]
    fn tip_of_the_stretched_arm() {
        let p = ScaraParams::TABLE2;
        let tip = tip_position(&p, &Vector2::zeros());
        assert_eq!(tip, Vector2::new(0.0, 2.0 * 0.070 + 2.0 * 0.056));
    }
}
