//! Delay compensation for Jacobi (parallel) masters: a one-step Smith predictor on the
//! nominal model.
//!
//! A Jacobi master steps every FMU from `t_k` and exchanges values only afterwards: the
//! torque `τ_k` it reads from the controller at `t_k` was computed before the plant's angles
//! `θ_k` arrived, from those of `t_{k−1}`. With `master_delay = 1` the controller therefore
//! feeds its own prediction `θ̂_k` of the angles through instead of the stale measurement.
//!
//! The nominal model (eqs 25-29 with `B = [0; +J⁻¹]`) in terms of the angle `p` and the rate
//! `v`, with the torque held over the step (zero-order hold, exactly what the plant receives
//! from a co-simulation master):
//!
//! ```text
//! ṗ = v,   J v̇ + F0 v = τ
//! [p; v](t + h) = [[I, Φ_pv], [0, Φ_vv]] [p; v](t) + [Γ_p; Γ_v] τ(t)
//! exp([[0, I, 0], [0, −J⁻¹F0, J⁻¹], [0, 0, 0]] h) = [[I, Φ_pv, Γ_p], [0, Φ_vv, Γ_v], [0, 0, I]]
//! ```
//!
//! The predictor drives this model with the torques the controller itself output, and
//! anchors it to the measurements: the increment of the measured angles over the last step,
//! `θ_k − θ_{k−1} = Φ_pv v_{k−1} + Γ_p τ_{k−1}`, gives the rate the model must have had, so
//!
//! ```text
//! v̂_k = Φ_vv Φ_pv⁻¹ (θ_k − θ_{k−1} − Γ_p τ_{k−1}) + Γ_v τ_{k−1}   (rate at t_k; v̂_0 = 0)
//! θ̂_{k+1} = θ_k + Φ_pv v̂_k + Γ_p τ_k                            (angles at t_{k+1})
//! ```
//!
//! (each with the matrices of its own step size). For a plant that is the nominal model the
//! prediction is exact from the second step on, whatever its initial rate (and from the first
//! if it starts at rest). Running the model's rate open loop instead (`v̂_{k+1} = Φ_vv v̂_k +
//! Γ_v τ_k`, the textbook Smith predictor) lets it drift from the plant's: on the nonlinear
//! plant θ1 then differs from the Gauss-Seidel run by 20 times more, and under a constant
//! unmeasured torque `d` the model rate settles `F0⁻¹ d` away from the plant's, which the
//! integral action turns into a steady offset of `h F0⁻¹ d` (0.29° for `d` = 0.01 N·m).
//! Anchored to the measurements, a disturbance only enters through one step, `O(h² J⁻¹ d)`.
//!
//! A step shorter than [`MIN_ANCHORED_STEP`] moves the angles by less than their resolution
//! carries: no rate can be read from its increment (and `Φ_pv⁻¹ ≈ I/h` overflows for the
//! shortest ones). Over such a step the rate is carried through the model instead,
//! `v̂_{k+1} = Φ_vv v̂_k + Γ_v τ_k`, exact for the nominal model, and anchoring resumes with
//! the next longer step.

use nalgebra::{Matrix2, SMatrix, Vector2};

use crate::nominal::Nominal;

/// The predictor's matrices for one step size `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictorStep {
    /// Angle increment per initial rate, `Φ_pv` (s).
    pub phi_pv: Matrix2<f64>,
    /// Rate transition `Φ_vv` (1).
    pub phi_vv: Matrix2<f64>,
    /// Angle increment per held torque, `Γ_p` (rad/(N·m)).
    pub gamma_p: Matrix2<f64>,
    /// Rate increment per held torque, `Γ_v` (rad/(s·N·m)).
    pub gamma_v: Matrix2<f64>,
    /// `Φ_vv Φ_pv⁻¹` (1/s): the rate at the end of a step from the angle increment it
    /// cannot explain by the torque; zero for a step too short to anchor to.
    pub rate_gain: Matrix2<f64>,
    /// Whether the rate at the end of the step is read from its angle increment (the step is
    /// at least [`MIN_ANCHORED_STEP`]); otherwise it is carried through the model.
    pub anchored: bool,
}

/// The shortest step (s) whose angle increment the predictor reads the rate from: at 1e-10 s
/// a rate of 1 rad/s moves an angle of order 1 by about 5e5 of its last bits.
pub const MIN_ANCHORED_STEP: f64 = 1e-10;

/// What the predictor carries from one communication point to the next (`Default`: all
/// zero, [`PredictorState::at_rest`] at zero angles).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PredictorState {
    /// The angles `θ̂_k` predicted for the current point (rad).
    pub predicted: Vector2<f64>,
    /// The rate at the current point is `rate_gain (θ_k − rate_origin) + rate_offset`, with
    /// the gain and offset of the last step and `rate_origin = θ_{k−1} + Γ_p τ_{k−1}`.
    pub rate_gain: Matrix2<f64>,
    pub rate_origin: Vector2<f64>,
    pub rate_offset: Vector2<f64>,
}

impl PredictorState {
    /// How many numbers [`PredictorState::to_array`] gives.
    pub const LEN: usize = 10;

    /// Before the first step: the angles `y` (as measured so far) and the model at rest.
    pub fn at_rest(y: Vector2<f64>) -> PredictorState {
        PredictorState {
            predicted: y,
            rate_gain: Matrix2::zeros(),
            rate_origin: Vector2::zeros(),
            rate_offset: Vector2::zeros(),
        }
    }

    /// The state one step later: from the angles `y` measured at `t_k` and the torque `tau`
    /// held over the step, whose matrices are `step`.
    pub fn advance(&self, step: &PredictorStep, y: Vector2<f64>, tau: Vector2<f64>) -> Self {
        let rate = self.rate_gain * (y - self.rate_origin) + self.rate_offset;
        let origin = y + step.gamma_p * tau;
        let predicted = origin + step.phi_pv * rate;
        if step.anchored {
            PredictorState {
                predicted,
                rate_gain: step.rate_gain,
                rate_origin: origin,
                rate_offset: step.gamma_v * tau,
            }
        } else {
            // The rate at the step's end through the model: the next point's rate is the offset.
            PredictorState {
                predicted,
                rate_gain: Matrix2::zeros(),
                rate_origin: Vector2::zeros(),
                rate_offset: step.phi_vv * rate + step.gamma_v * tau,
            }
        }
    }

    /// The ten numbers of the state, for the serialized FMU state.
    pub fn to_array(&self) -> [f64; Self::LEN] {
        let (p, g, o, f) = (
            self.predicted,
            self.rate_gain,
            self.rate_origin,
            self.rate_offset,
        );
        [
            p[0],
            p[1],
            g[(0, 0)],
            g[(1, 0)],
            g[(0, 1)],
            g[(1, 1)],
            o[0],
            o[1],
            f[0],
            f[1],
        ]
    }

    /// The inverse of [`PredictorState::to_array`].
    pub fn from_array(a: [f64; Self::LEN]) -> PredictorState {
        PredictorState {
            predicted: Vector2::new(a[0], a[1]),
            rate_gain: Matrix2::new(a[2], a[4], a[3], a[5]),
            rate_origin: Vector2::new(a[6], a[7]),
            rate_offset: Vector2::new(a[8], a[9]),
        }
    }

    /// True if every number is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

impl PredictorStep {
    /// The exact zero-order-hold discretisation of the nominal model over `h` seconds
    /// (`h > 0`, short enough for the controller's own discretisation, which is checked
    /// first).
    pub fn new(nominal: &Nominal, h: f64) -> Result<PredictorStep, String> {
        let jinv = nominal
            .j
            .try_inverse()
            .ok_or_else(|| "the nominal inertia matrix J is singular".to_owned())?;
        let damping = jinv * nominal.f0;
        // The augmented matrix [[0, I, 0], [0, −J⁻¹F0, J⁻¹], [0, 0, 0]] h, rows (p, v, τ).
        let mut m = SMatrix::<f64, 6, 6>::zeros();
        for i in 0..2 {
            m[(i, 2 + i)] = h;
            for k in 0..2 {
                m[(2 + i, 2 + k)] = -damping[(i, k)] * h;
                m[(2 + i, 4 + k)] = jinv[(i, k)] * h;
            }
        }
        let e = m.exp();
        let block = |r: usize, c: usize| -> Matrix2<f64> { e.fixed_view::<2, 2>(r, c).into() };
        let phi_pv = block(0, 2);
        let phi_vv = block(2, 2);
        // Φ_pv = ∫₀ʰ e^{−J⁻¹F0 s} ds ≈ h I is invertible for every h > 0 (its determinant,
        // about h², is far from underflow for the steps anchored to).
        let anchored = h >= MIN_ANCHORED_STEP;
        let rate_gain = match anchored {
            true => {
                phi_vv
                    * phi_pv.try_inverse().ok_or_else(|| {
                        format!("the delay predictor's discretisation for h = {h:?} is singular")
                    })?
            }
            false => Matrix2::zeros(),
        };
        let step = PredictorStep {
            phi_pv,
            phi_vv,
            gamma_p: block(0, 4),
            gamma_v: block(2, 4),
            rate_gain,
            anchored,
        };
        let all = [
            step.phi_pv,
            step.phi_vv,
            step.gamma_p,
            step.gamma_v,
            step.rate_gain,
        ];
        if all.iter().all(|b| b.iter().all(|v| v.is_finite())) {
            Ok(step)
        } else {
            Err(format!(
                "the delay predictor's discretisation for h = {h:?} is not finite"
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nominal::{ScaraParams, nominal};

    /// Against an independent integration of `J v̇ + F0 v = τ` (RK4, 10 000 sub-steps) for a
    /// held torque from a moving start.
    #[test]
    fn matches_fine_integration_of_the_nominal_model() {
        let nominal = nominal(&ScaraParams::default()).unwrap();
        let h = 1e-3;
        let step = PredictorStep::new(&nominal, h).unwrap();
        let (p0, v0, tau) = (
            Vector2::new(0.3, -0.2),
            Vector2::new(1.5, -0.7),
            Vector2::new(0.02, -0.01),
        );
        let jinv = nominal.j.try_inverse().unwrap();
        let f = |v: Vector2<f64>| jinv * (tau - nominal.f0 * v);
        let (mut p, mut v) = (p0, v0);
        let n = 10_000;
        let dt = h / n as f64;
        for _ in 0..n {
            let (k1p, k1v) = (v, f(v));
            let (k2p, k2v) = (v + k1v * (dt / 2.0), f(v + k1v * (dt / 2.0)));
            let (k3p, k3v) = (v + k2v * (dt / 2.0), f(v + k2v * (dt / 2.0)));
            let (k4p, k4v) = (v + k3v * dt, f(v + k3v * dt));
            p += (k1p + 2.0 * k2p + 2.0 * k3p + k4p) * (dt / 6.0);
            v += (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * (dt / 6.0);
        }
        let p1 = p0 + step.phi_pv * v0 + step.gamma_p * tau;
        let v1 = step.phi_vv * v0 + step.gamma_v * tau;
        assert!((p1 - p).amax() < 1e-14, "{p1} vs {p}");
        assert!((v1 - v).amax() < 1e-12, "{v1} vs {v}");
        // The rate gain recovers the end rate from the unexplained angle increment.
        let rate = step.rate_gain * (p1 - (p0 + step.gamma_p * tau)) + step.gamma_v * tau;
        assert!((rate - v1).amax() < 1e-9, "{rate} vs {v1}");
    }

    /// On the nominal model itself (stepped with the same exact matrices), moving from the
    /// start and with variable step sizes, the prediction is exact from the second step on.
    #[test]
    fn anchored_prediction_is_exact_on_the_nominal_model() {
        let nominal = nominal(&ScaraParams::default()).unwrap();
        let (mut p, mut v) = (Vector2::new(0.1, 0.2), Vector2::new(-2.0, 3.0));
        let mut state = PredictorState::at_rest(p);
        for k in 0..50 {
            let h = [1e-3, 5e-4, 2e-3][k % 3];
            let step = PredictorStep::new(&nominal, h).unwrap();
            let tau = Vector2::new((k as f64 * 0.3).sin() * 0.05, 0.01 * k as f64);
            state = state.advance(&step, p, tau);
            (p, v) = (
                p + step.phi_pv * v + step.gamma_p * tau,
                step.phi_vv * v + step.gamma_v * tau,
            );
            if k > 0 {
                let err = (state.predicted - p).amax();
                assert!(err < 1e-13, "step {k}: prediction off by {err:e} rad");
            }
        }
        assert_eq!(PredictorState::from_array(state.to_array()), state);
    }

    /// Steps too short to anchor to (down to the smallest positive `f64`) carry the rate
    /// through the model: on the nominal model the prediction stays exact across them.
    #[test]
    fn tiny_steps_carry_the_rate() {
        let nominal = nominal(&ScaraParams::default()).unwrap();
        let (mut p, mut v) = (Vector2::new(0.1, 0.2), Vector2::new(-2.0, 3.0));
        let mut state = PredictorState::at_rest(p);
        for (k, h) in [1e-3, 1e-3, 5e-324, 1e-200, 1e-3, 1e-11, 2e-3, 1e-3]
            .into_iter()
            .enumerate()
        {
            let step = PredictorStep::new(&nominal, h).unwrap();
            assert_eq!(step.anchored, h >= MIN_ANCHORED_STEP, "{h:e}");
            let tau = Vector2::new(0.02 * k as f64, -0.01);
            state = state.advance(&step, p, tau);
            (p, v) = (
                p + step.phi_pv * v + step.gamma_p * tau,
                step.phi_vv * v + step.gamma_v * tau,
            );
            assert!(state.is_finite(), "step {k}");
            if k > 0 {
                let err = (state.predicted - p).amax();
                assert!(
                    err < 1e-12,
                    "step {k} (h = {h:e}): prediction off by {err:e} rad"
                );
            }
        }
    }
}
