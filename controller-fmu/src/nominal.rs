//! The controller's nominal model of the robot: the linearisation of the paper's eq. (16)
//! along `θ1 = θ2` (eqs 23-28), from the controller's own parameters (they may differ from
//! the plant's, to study model error).
//!
//! Along parallel links `J0(θ) = J` (constant) and `D0 = 0`, so the model is
//! `J θ̈ + F0 θ̇ = τ`, i.e. `P~(s) = (J s² + F0 s)⁻¹` (eq. 29), with
//!
//! ```text
//! J = [[J11, J12], [J12, J22]]      J11 = (m1 + 4 m2) l1² + 4/3 m1 l1² + h1
//! F0 = [[f1 + f2, −f2], [−f2, f2]]  J12 = 2 m2 l1 l2,  J22 = m2 l2² + 4/3 m2 l2² + h2
//! ```

use nalgebra::Matrix2;

/// The controller's model parameters (Table 2 by default), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalParams {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
    pub f1: f64,
    pub f2: f64,
    pub h1: f64,
    pub h2: f64,
}

impl Default for NominalParams {
    /// Table 2 of the paper.
    fn default() -> Self {
        NominalParams {
            m1: 0.080,
            m2: 0.064,
            l1: 0.070,
            l2: 0.056,
            f1: 0.002,
            f2: 0.002,
            h1: 0.0025,
            h2: 0.0025,
        }
    }
}

/// The linear nominal model `J θ̈ + F0 θ̇ = τ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nominal {
    /// Inertia matrix `J` of eq. (28) [kg·m²], symmetric positive definite.
    pub j: Matrix2<f64>,
    /// Friction matrix `F0` of eq. (17) [kg·m²/s].
    pub f0: Matrix2<f64>,
}

impl NominalParams {
    /// `J` and `F0` of these parameters, or why they are unusable (non-finite, negative, or
    /// `J` not positive definite).
    pub fn nominal(&self) -> Result<Nominal, String> {
        let p = self;
        for (name, v) in [
            ("m1", p.m1),
            ("m2", p.m2),
            ("l1", p.l1),
            ("l2", p.l2),
            ("f1", p.f1),
            ("f2", p.f2),
            ("h1", p.h1),
            ("h2", p.h2),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "nominal parameter {name} = {v:?} must be finite and >= 0"
                ));
            }
        }
        let i1 = 4.0 / 3.0 * p.m1 * p.l1 * p.l1;
        let i2 = 4.0 / 3.0 * p.m2 * p.l2 * p.l2;
        let j11 = (p.m1 + 4.0 * p.m2) * p.l1 * p.l1 + i1 + p.h1;
        let j12 = 2.0 * p.m2 * p.l1 * p.l2;
        let j22 = p.m2 * p.l2 * p.l2 + i2 + p.h2;
        let det = j11 * j22 - j12 * j12;
        if !(j11 > 0.0 && det > 0.0 && det.is_finite()) {
            return Err(format!(
                "nominal inertia matrix J = [[{j11:?}, {j12:?}], [{j12:?}, {j22:?}]] is not \
                 positive definite"
            ));
        }
        Ok(Nominal {
            j: Matrix2::new(j11, j12, j12, j22),
            f0: Matrix2::new(p.f1 + p.f2, -p.f2, -p.f2, p.f2),
        })
    }
}
