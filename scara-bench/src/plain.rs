//! The honest limit of the coupled step: the closed loop of [`crate::Coupled`] (Gauss-Seidel at
//! [`H`], default parameters, IMC classical structure, internal 30° step reference at 0.1 s)
//! as a plain loop of the same arithmetic on `[f64; N]` arrays, written out by hand: no
//! nalgebra, no FMI, no `Result`, no checks per step.
//!
//! Per communication step, as [`crate::Coupled::step`]:
//! 1. the controller's output `τ = (C x + D w)[0..2]` with `w = [r1(t), r2(t), θ1, θ2]`, `r`
//!    the reference filter's closed form (`scara_controller::reference::filtered_step`);
//! 2. its state update `x⁺ = Φ x + Γ w` on the 4 active states (`scara_controller::lti`);
//! 3. one step of Butcher's RK6 (7 stages, `scara_plant::integrator::RK6`) of
//!    `J0(θ) θ̈ + D0(θ) θ̇² + F0 θ̇ = τ` (`scara_plant::dynamics`), τ held: one sub-step, as
//!    the default `max_step` equals [`H`].
//!
//! The operations and their order are those of the crates (every sum in the same order, the
//! same products), so the trajectory equals the FMUs' to rounding (`tests/plain.rs`: within
//! 1e-12 rad at every step over 1 s). Only [`Plain::new`] (not timed per step) uses the real
//! crates: the start values of both FMUs' variable tables, the controller's block and its
//! discretisation `Φ`, `Γ`.

use fmi2_export::{VariableAccess, at_start};
use scara_controller::lti::Block;
use scara_controller::model::{Params, ScaraController};
use scara_controller::pid::Gains;
use scara_controller::variables::{self as cv, mode, reference, structure};
use scara_plant::dynamics::{ScaraParams, flush_subnormal};
use scara_plant::integrator::substeps;
use scara_plant::model::ScaraPlant;
use scara_plant::variables as pv;

use crate::H;

/// Active controller states of the IMC classical structure.
const NX: usize = 4;

/// `(sin x, cos x)`, the only trigonometry of the loop (the plant's `sin_cos` of `θ2 − θ1`):
/// the `libm` crate's `sincos`, as the plant (`scara_plant::dynamics`) calls it. If the plant
/// changes its function, this must follow (or the trajectory test fails and the comparison is
/// no longer of the same arithmetic).
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `y + Σ k_j c_j`, summed in the order given (the order of the plant's stage sums).
#[inline(always)]
fn combine<const M: usize>(y: &[f64; 4], terms: [(&[f64; 4], f64); M]) -> [f64; 4] {
    let mut out = *y;
    for (k, c) in terms {
        for i in 0..4 {
            out[i] += k[i] * c;
        }
    }
    out
}

/// The closed loop as plain arithmetic: constants (from [`Plain::new`]) and the state.
#[derive(Debug, Clone)]
pub struct Plain {
    // Plant: the coefficients of eq. (16) (kg·m², kg·m²/s) and `J11 J22` (kg²·m⁴).
    j11: f64,
    j12: f64,
    j22: f64,
    j11j22: f64,
    f1: f64,
    f2: f64,
    /// RK6's `a_ij · H` per stage row `i = 2..=7`, the non-zero entries in order (s).
    a: [[f64; 5]; 6],
    /// RK6's non-zero weights `b_1, b_3, b_4, b_5, b_6, b_7`.
    b: [f64; 6],
    // Controller: the outputs `τ` rows of `C` and `D`, `Φ(H)` and `Γ(H)` (row-major).
    c: [[f64; NX]; 2],
    d: [[f64; 4]; 2],
    phi: [[f64; NX]; NX],
    gamma: [[f64; 4]; NX],
    /// The internal step: its time (s), per joint its height (rad) and filter constant (s).
    step_time: f64,
    step_theta: [f64; 2],
    tr: [f64; 2],
    /// The plant's start state `[θ1, θ2, ω1, ω2]` (rad, rad/s).
    start: [f64; 4],
    // State.
    /// The plant's `[θ1, θ2, ω1, ω2]` (rad, rad/s).
    x: [f64; 4],
    /// The controller's active states.
    xc: [f64; NX],
    /// The communication point (s).
    t: f64,
}

impl Plain {
    /// The loop at `t = 0` with the FMUs' default parameters, read from the variable tables'
    /// start values (`fmi2_export::at_start`); `Err` if those are not the IMC classical
    /// structure with the internal step, no master delay and one RK6 sub-step per [`H`]
    /// (the case this loop writes out).
    pub fn new() -> Result<Plain, String> {
        let mut pm = at_start::<ScaraPlant>()?;
        let mut preal = |vr| pm.get_real(vr).ok_or(format!("plant vr {vr}"));
        let p = ScaraParams {
            m1: preal(pv::vr::M1)?,
            m2: preal(pv::vr::M2)?,
            l1: preal(pv::vr::L1)?,
            l2: preal(pv::vr::L2)?,
            f1: preal(pv::vr::F1)?,
            f2: preal(pv::vr::F2)?,
            h1: preal(pv::vr::H1)?,
            h2: preal(pv::vr::H2)?,
        };
        let start = [
            preal(pv::vr::THETA1_START)?,
            preal(pv::vr::THETA2_START)?,
            preal(pv::vr::OMEGA1_START)?,
            preal(pv::vr::OMEGA2_START)?,
        ];
        let max_step = preal(pv::vr::MAX_STEP)?;
        if substeps(H, max_step) != 1 {
            return Err(format!(
                "max_step = {max_step} s: more than one sub-step per H"
            ));
        }

        let mut cm = at_start::<ScaraController>()?;
        let mut int = |vr| cm.get_integer(vr).ok_or(format!("controller vr {vr}"));
        let (md, st, rf, delay, algorithm) = (
            int(cv::vr::MODE)?,
            int(cv::vr::STRUCTURE)?,
            int(cv::vr::REFERENCE)?,
            int(cv::vr::MASTER_DELAY)?,
            int(cv::vr::MASTER_ALGORITHM)?,
        );
        let n = [int(cv::vr::N1)?, int(cv::vr::N2)?];
        // The automatic master detection: under this Gauss-Seidel loop (angles set, then the
        // torques read) the torques and the step use the angles set, as pinned Gauss-Seidel.
        if (md, st, rf, delay, algorithm)
            != (
                mode::IMC,
                structure::CLASSICAL,
                reference::INTERNAL_STEP,
                -1,
                0,
            )
        {
            return Err(format!(
                "controller defaults mode {md}, structure {st}, reference {rf}, master_delay \
                 {delay}, master_algorithm {algorithm}: not the IMC classical loop with the \
                 internal step and the automatic master detection"
            ));
        }
        let mut real = |vr| cm.get_real(vr).ok_or(format!("controller vr {vr}"));
        let mut gains = |kp, ki, kd| -> Result<Gains, String> {
            Ok(Gains {
                kp: real(kp)?,
                ki: real(ki)?,
                kd: real(kd)?,
            })
        };
        let g = [
            gains(cv::vr::KP1, cv::vr::KI1, cv::vr::KD1)?,
            gains(cv::vr::KP2, cv::vr::KI2, cv::vr::KD2)?,
        ];
        let mut real = |vr| cm.get_real(vr).ok_or(format!("controller vr {vr}"));
        let params = Params {
            mode: md.try_into()?,
            structure: st.try_into()?,
            reference: rf.try_into()?,
            lambda: [real(cv::vr::LAMBDA1)?, real(cv::vr::LAMBDA2)?],
            n,
            tr: [real(cv::vr::TR1)?, real(cv::vr::TR2)?],
            gains: g,
            big_n: real(cv::vr::N)?,
            nominal: ScaraParams {
                m1: real(cv::vr::M1)?,
                m2: real(cv::vr::M2)?,
                l1: real(cv::vr::L1)?,
                l2: real(cv::vr::L2)?,
                f1: real(cv::vr::F1)?,
                f2: real(cv::vr::F2)?,
                h1: real(cv::vr::H1)?,
                h2: real(cv::vr::H2)?,
            },
            step_time: real(cv::vr::STEP_TIME)?,
            step_theta: [real(cv::vr::STEP_THETA1)?, real(cv::vr::STEP_THETA2)?],
            master_delay: delay.try_into()?,
            master_algorithm: algorithm.try_into()?,
            sample_period: real(cv::vr::SAMPLE_PERIOD)?,
        };
        let block = Block::from_lti(&params.block()?)?;
        if block.nx != NX {
            return Err(format!("{} controller states, not {NX}", block.nx));
        }
        let disc = block.discretize(H)?;
        let tr = [params.tr_effective(0), params.tr_effective(1)];
        if !(tr[0] > 0.0 && tr[1] > 0.0) {
            return Err(format!("reference filter constants {tr:?}: not both > 0"));
        }

        // RK6 (`scara_plant::integrator::RK6`): the rows of `A` and the weights, non-zero
        // entries only, in the tableau's order.
        const A: [[f64; 5]; 6] = [
            [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0],
            [2.0 / 3.0, 0.0, 0.0, 0.0, 0.0],
            [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0],
            [-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0, 0.0],
            [9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0, 0.0],
            [
                9.0 / 44.0,
                -9.0 / 11.0,
                63.0 / 44.0,
                18.0 / 11.0,
                -16.0 / 11.0,
            ],
        ];
        const B: [f64; 6] = [
            11.0 / 120.0,
            27.0 / 40.0,
            27.0 / 40.0,
            -4.0 / 15.0,
            -4.0 / 15.0,
            11.0 / 120.0,
        ];
        let (j11, j12, j22) = (p.j11(), p.j12(), p.j22());
        Ok(Plain {
            j11,
            j12,
            j22,
            j11j22: j11 * j22,
            f1: p.f1,
            f2: p.f2,
            a: A.map(|row| row.map(|a| a * H)),
            b: B,
            c: [0, 1].map(|i| [0, 1, 2, 3].map(|j| block.c[(i, j)])),
            d: [0, 1].map(|i| [0, 1, 2, 3].map(|j| block.d[(i, j)])),
            phi: [0, 1, 2, 3].map(|i| [0, 1, 2, 3].map(|j| disc.phi[(i, j)])),
            gamma: [0, 1, 2, 3].map(|i| [0, 1, 2, 3].map(|j| disc.gamma[(i, j)])),
            step_time: params.step_time,
            step_theta: params.step_theta,
            tr,
            start,
            x: start,
            xc: [0.0; NX],
            t: 0.0,
        })
    }

    /// Back to `t = 0`.
    pub fn restart(&mut self) {
        self.x = self.start;
        self.xc = [0.0; NX];
        self.t = 0.0;
    }

    /// The filtered internal step of joint `i` at `t`: `r1 (1 − e^{−(t − t_s)/T})` after `t_s`,
    /// 0 before (rad).
    #[inline(always)]
    fn reference(&self, i: usize, t: f64) -> f64 {
        let s = t - self.step_time;
        let r1 = self.step_theta[i];
        if s <= 0.0 {
            0.0
        } else if r1 == 0.0 {
            r1
        } else {
            r1 * -(-s / self.tr[i]).exp_m1()
        }
    }

    /// `[ω1, ω2, θ̈1, θ̈2]` at the plant state `x` under the torques `tau`: `θ̈ = J0⁻¹ (τ −
    /// D0 θ̇² − F0 θ̇)` with the 2×2 inverse written out.
    #[inline(always)]
    fn rhs(&self, x: &[f64; 4], tau: &[f64; 2]) -> [f64; 4] {
        let (s, c) = sin_cos(x[1] - x[0]);
        let off = self.j12 * c;
        let det = self.j11j22 - off * off;
        let j12s = self.j12 * s;
        let relative = self.f2 * (x[3] - x[2]);
        let b0 = tau[0] + j12s * x[3] * x[3] - (self.f1 * x[2] - relative);
        let b1 = tau[1] - j12s * x[2] * x[2] - relative;
        let inv = 1.0 / det;
        [
            x[2],
            x[3],
            (self.j22 * b0 - off * b1) * inv,
            (self.j11 * b1 - off * b0) * inv,
        ]
    }

    /// One communication step of [`H`]: the controller's output and update at `t`, then
    /// one RK6 step of the plant with that torque held.
    #[inline]
    pub fn step(&mut self) {
        // Controller: w = [r1, r2, θ1, θ2]; τ = (C x + D w)[0..2]; x⁺ = Φ x + Γ w.
        let w = [
            self.reference(0, self.t),
            self.reference(1, self.t),
            self.x[0],
            self.x[1],
        ];
        let xc = &self.xc;
        let dot = |row: &[f64; 4], v: &[f64; 4]| {
            ((row[0] * v[0] + row[1] * v[1]) + row[2] * v[2]) + row[3] * v[3]
        };
        let tau = [0, 1].map(|i| dot(&self.c[i], xc) + dot(&self.d[i], &w));
        // Flushed of subnormal numbers, as the controller's update (`scara_controller::lti`).
        self.xc =
            [0, 1, 2, 3].map(|i| flush_subnormal(dot(&self.phi[i], xc) + dot(&self.gamma[i], &w)));

        // Plant: Butcher's RK6, 7 stages, one step of H.
        let (a, b, y) = (&self.a, &self.b, &self.x);
        let k1 = self.rhs(y, &tau);
        let k2 = self.rhs(&combine(y, [(&k1, a[0][0])]), &tau);
        let k3 = self.rhs(&combine(y, [(&k2, a[1][0])]), &tau);
        let k4 = self.rhs(
            &combine(y, [(&k1, a[2][0]), (&k2, a[2][1]), (&k3, a[2][2])]),
            &tau,
        );
        let k5 = self.rhs(
            &combine(
                y,
                [
                    (&k1, a[3][0]),
                    (&k2, a[3][1]),
                    (&k3, a[3][2]),
                    (&k4, a[3][3]),
                ],
            ),
            &tau,
        );
        let k6 = self.rhs(
            &combine(
                y,
                [
                    (&k2, a[4][0]),
                    (&k3, a[4][1]),
                    (&k4, a[4][2]),
                    (&k5, a[4][3]),
                ],
            ),
            &tau,
        );
        let k7 = self.rhs(
            &combine(
                y,
                [
                    (&k1, a[5][0]),
                    (&k2, a[5][1]),
                    (&k3, a[5][2]),
                    (&k4, a[5][3]),
                    (&k6, a[5][4]),
                ],
            ),
            &tau,
        );
        let increment = combine(
            &[0.0; 4],
            [
                (&k1, b[0]),
                (&k3, b[1]),
                (&k4, b[2]),
                (&k5, b[3]),
                (&k6, b[4]),
                (&k7, b[5]),
            ],
        );
        // Flushed of subnormal numbers, as the plant's integrator (`scara_plant::integrator`).
        self.x = [0, 1, 2, 3].map(|i| flush_subnormal(y[i] + increment[i] * H));
        self.t += H;
    }

    /// The communication point of the next step (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The plant's `[θ1, θ2]` now (rad).
    pub fn theta(&self) -> [f64; 2] {
        [self.x[0], self.x[1]]
    }
}

/// One 1-second run from `t = 0` ([`crate::STEPS_PER_RUN`] steps), returning the final `θ1`
/// (rad).
pub fn one_run(plain: &mut Plain) -> f64 {
    run_of(plain, crate::STEPS_PER_RUN)
}

/// One run of `steps` steps from `t = 0`, returning the final `θ1` (rad) (see
/// [`crate::run_of`]).
pub fn run_of(plain: &mut Plain, steps: usize) -> f64 {
    plain.restart();
    for _ in 0..steps {
        plain.step();
    }
    plain.theta()[0]
}
