//! The controller's nominal model of the robot: the linearisation of the paper's eq. (16)
//! along `θ1 = θ2` (eqs 23-28), from the controller's own parameters (they may differ from
//! the plant's, to study model error). The parameters, `J11`, `J12`, `J22` and `F0` are the
//! shared ones of `scara-robot` (the plant uses the same formulas): a model mismatch is a
//! matter of parameter values only.
//!
//! Along parallel links `J0(θ) = J` (constant) and `D0 = 0`, so the model is
//! `J θ̈ + F0 θ̇ = τ`, i.e. `P~(s) = (J s² + F0 s)⁻¹` (eq. 29), with
//!
//! ```text
//! J = [[J11, J12], [J12, J22]]      J11 = (m1 + 4 m2) l1² + 4/3 m1 l1² + h1
//! F0 = [[f1 + f2, −f2], [−f2, f2]]  J12 = 2 m2 l1 l2,  J22 = m2 l2² + 4/3 m2 l2² + h2
//! ```

/// The linear nominal model `J θ̈ + F0 θ̇ = τ` (`scara_robot::Linearised`).
pub use scara_robot::Linearised as Nominal;
pub use scara_robot::ScaraParams;

/// `J` and `F0` of the nominal parameters `p`, or why they are unusable: `J` not positive
/// definite (or overflowing), the one physical check of a parameter set
/// ([`ScaraParams::check_mass_matrix`], shared with the plant).
///
/// The single parameters' ranges (finite, `>= 0`) are the rows of the controller's variable
/// table (`crate::variables`), which the export layer enforces on every Set and restore, and
/// which `crate::model::Params::block` checks first for a hand-made parameter set.
pub fn nominal(p: &ScaraParams) -> Result<Nominal, String> {
    let lin = p.linearised();
    if p.check_mass_matrix().is_err() {
        let (j11, j12, j22) = (lin.j[(0, 0)], lin.j[(0, 1)], lin.j[(1, 1)]);
        return Err(format!(
            "nominal inertia matrix J = [[{j11:?}, {j12:?}], [{j12:?}, {j22:?}]] is not \
             positive definite"
        ));
    }
    Ok(lin)
}
