//! Equations of motion of the two-link SCARA robot, implemented as printed in the paper
//! (eqs 16-21, Table 2), on nalgebra fixed-size types. No FMI code. The parameters, `J11`,
//! `J12`, `J22` and the kinematics are the shared ones of `scara-robot`.
//!
//! State: absolute angles `θ = [θ1, θ2]` measured from the y axis (rad) and their rates
//! `θ̇ = [ω1, ω2]` [rad/s]. The generalized torques `τ = [τ1, τ2]` [N·m] act on the absolute
//! angles (eq. 15). The model is
//!
//! ```text
//! J0(θ) θ̈ + D0(θ) θ̇² + F0 θ̇ = τ                      (16), θ̇² element-wise
//! J0 = [[J11, J12 c], [J12 c, J22]],  D0 = [[0, -J12 s], [J12 s, 0]],
//! F0 = [[f1 + f2, -f2], [-f2, f2]],    c = cos(θ2 - θ1), s = sin(θ2 - θ1)     (17)
//! J11 = (m1 + 4 m2) l1² + I1 + h1,  J12 = J21 = 2 m2 l1 l2,  J22 = m2 l2² + I2 + h2
//! I_i = 4/3 m_i l_i²                                                      (8), (9)
//! ```
//!
//! `l_i` is the joint-to-centre-of-gravity distance (half the link length) and `h_i` the motor
//! inertia (`J_i` of Table 1). Eq. (8) already contains `m_i l_i²`, which eq. (10) adds again;
//! the paper's equations are used as printed (`docs/design/paper-notes.md`, item 3).

use nalgebra::{Matrix2, Vector2};
pub use scara_robot::{DynamicsError, ScaraParams, flush_subnormal, tip_position};

/// `(sin, cos)` of the relative angle `θ2 - θ1`, the only angle the dynamics depend on.
fn relative_sin_cos(q: &Vector2<f64>) -> (f64, f64) {
    sin_cos(q[1] - q[0])
}

/// `(sin x, cos x)` of an angle `x` (rad), the one trigonometric evaluation of the dynamics
/// (every function of this module and the integrator's stages use it): `libm::sincos`, both
/// from one argument reduction, within 1 ulp of the correctly rounded values
/// (`tests/sin_cos.rs` compares it with std's `sin` and `cos`). NaN or infinite `x` gives NaN.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `J0(θ)` from `J11, J12, J22` and `c = cos(θ2 - θ1)`.
fn mass_matrix_from(j11: f64, j12: f64, j22: f64, c: f64) -> Matrix2<f64> {
    let off = j12 * c;
    Matrix2::new(j11, off, off, j22)
}

/// `D0(θ) θ̇² = [-J12 s ω2², J12 s ω1²]` with `s = sin(θ2 - θ1)`.
fn velocity_terms_from(j12: f64, s: f64, qd: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-j12 * s * qd[1] * qd[1], j12 * s * qd[0] * qd[0])
}

/// The mass (inertia) matrix `J0(θ)` of eq. (17) [kg·m²].
pub fn mass_matrix(p: &ScaraParams, q: &Vector2<f64>) -> Matrix2<f64> {
    let (_, c) = relative_sin_cos(q);
    mass_matrix_from(p.j11(), p.j12(), p.j22(), c)
}

/// The centrifugal/Coriolis torques `D0(θ) θ̇²` of eq. (16), `θ̇²` element-wise [N·m].
pub fn velocity_terms(p: &ScaraParams, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
    let (s, _) = relative_sin_cos(q);
    velocity_terms_from(p.j12(), s, qd)
}

/// The viscous friction torques `F0 θ̇ = [f1 ω1 - f2 (ω2 - ω1), f2 (ω2 - ω1)]` [N·m].
pub fn friction_torque(p: &ScaraParams, qd: &Vector2<f64>) -> Vector2<f64> {
    let relative = p.f2 * (qd[1] - qd[0]);
    Vector2::new(p.f1 * qd[0] - relative, relative)
}

/// The constant coefficients of eq. (16) for one parameter set: `J11`, `J12`, `J22` of
/// eqs (18)-(21) [kg·m²] and the friction coefficients [kg·m²/s]. Computing them once per
/// communication step keeps the integrator's right-hand side to the angle-dependent part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    pub j11: f64,
    pub j12: f64,
    pub j22: f64,
    pub f1: f64,
    pub f2: f64,
}

impl Coefficients {
    /// The coefficients of eq. (16) for the parameters `p`, unchecked (see
    /// [`Coefficients::checked`]).
    pub fn of(p: &ScaraParams) -> Coefficients {
        Coefficients {
            j11: p.j11(),
            j12: p.j12(),
            j22: p.j22(),
            f1: p.f1,
            f2: p.f2,
        }
    }

    /// [`Coefficients::of`], provided `J0(θ)` is symmetric positive definite at every angle
    /// ([`ScaraParams::check_mass_matrix`], the one place of that check: `J11 > 0` and
    /// `J11 J22 - J12² > 0`, the worst angle `|cos(θ2 - θ1)| = 1`).
    ///
    /// It also holds in floating point at every stage of the integrator: `|fl(J12 c)| ≤
    /// |J12|` (rounding is monotonic), so `fl((J12 c)²) ≤ fl(J12²)` and
    /// `fl(J11 J22 - (J12 c)²) ≥ fl(J11 J22 - J12²) > 0`.
    ///
    /// Errors: [`DynamicsError::NonFinite`] if `J11`, `J12` or `J22` is not finite,
    /// [`DynamicsError::NotPositiveDefinite`] if the condition fails (or `J11 J22 - J12²`
    /// overflows). The single parameters' ranges (finite, `>= 0`) are the variable table's
    /// (`crate::variables`), enforced by the export layer on every Set and restore; this
    /// check does not need them.
    pub fn checked(p: &ScaraParams) -> Result<Coefficients, DynamicsError> {
        p.check_mass_matrix()?;
        Ok(Coefficients::of(p))
    }

    /// The joint accelerations `θ̈ = J0(θ)⁻¹ (τ - D0(θ) θ̇² - F0 θ̇)` [rad/s²].
    ///
    /// With `c = cos(θ2 - θ1)`, `det J0 = J11 J22 - (J12 c)²` and the 2×2 inverse is
    /// `[[J22, -J12 c], [-J12 c, J11]] / det`. `J0` is symmetric positive definite exactly when
    /// `J11 > 0` and `det > 0`; otherwise [`DynamicsError::NotPositiveDefinite`]
    /// ([`DynamicsError::NonFinite`] if an entry of `J0` or the result is not finite).
    #[inline]
    pub fn acceleration(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        tau: &Vector2<f64>,
    ) -> Result<Vector2<f64>, DynamicsError> {
        let (s, c) = relative_sin_cos(q);
        let (j11, j22) = (self.j11, self.j22);
        let off = self.j12 * c;
        let det = j11 * j22 - off * off;
        if !(j11 > 0.0 && det > 0.0 && det.is_finite()) {
            return Err(if j11.is_finite() && j22.is_finite() && off.is_finite() {
                DynamicsError::NotPositiveDefinite
            } else {
                DynamicsError::NonFinite
            });
        }
        let [a1, a2] = self.acceleration_unchecked(s, c, [qd[0], qd[1]], [tau[0], tau[1]]);
        if a1.is_finite() && a2.is_finite() {
            Ok(Vector2::new(a1, a2))
        } else {
            Err(DynamicsError::NonFinite)
        }
    }

    /// [`Coefficients::acceleration`] `[θ̈1, θ̈2]` [rad/s²] from `s = sin(θ2 - θ1)`,
    /// `c = cos(θ2 - θ1)`, the rates `qd = [ω1, ω2]` [rad/s] and the torques `tau` [N·m],
    /// without any check: for the integrator's stages, with coefficients from
    /// [`Coefficients::checked`] (then `det > 0` at every angle). A NaN or infinite input
    /// gives a NaN or infinite result, which the integrator finds in the state at the end of
    /// the sub-step. The same operations in the same order as the checked version, so the
    /// results are bit-identical.
    #[inline(always)]
    pub(crate) fn acceleration_unchecked(
        &self,
        s: f64,
        c: f64,
        qd: [f64; 2],
        tau: [f64; 2],
    ) -> [f64; 2] {
        let (j11, j22) = (self.j11, self.j22);
        // J0 = [[J11, off], [off, J22]] with off = J12 c; det J0 = J11 J22 - off².
        let off = self.j12 * c;
        let det = j11 * j22 - off * off;
        // b = τ - D0 θ̇² - F0 θ̇, with D0 θ̇² = [-J12 s ω2², J12 s ω1²] and
        // F0 θ̇ = [f1 ω1 - f2 (ω2 - ω1), f2 (ω2 - ω1)] [N·m].
        let j12s = self.j12 * s;
        let relative = self.f2 * (qd[1] - qd[0]);
        let b0 = tau[0] + j12s * qd[1] * qd[1] - (self.f1 * qd[0] - relative);
        let b1 = tau[1] - j12s * qd[0] * qd[0] - relative;
        // θ̈ = J0⁻¹ b = [[J22, -off], [-off, J11]] b / det.
        let inv = 1.0 / det;
        [(j22 * b0 - off * b1) * inv, (j11 * b1 - off * b0) * inv]
    }
}

/// The joint accelerations `θ̈ = J0(θ)⁻¹ (τ - D0(θ) θ̇² - F0 θ̇)` [rad/s²]; see
/// [`Coefficients::acceleration`].
pub fn forward_dynamics(
    p: &ScaraParams,
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
    tau: &Vector2<f64>,
) -> Result<Vector2<f64>, DynamicsError> {
    Coefficients::of(p).acceleration(q, qd, tau)
}

/// The kinetic energy `E = ½ θ̇ᵀ J0(θ) θ̇` (J); eq. (10) with `J_i = h_i` is the same quantity.
pub fn kinetic_energy(p: &ScaraParams, q: &Vector2<f64>, qd: &Vector2<f64>) -> f64 {
    0.5 * qd.dot(&(mass_matrix(p, q) * qd))
}
