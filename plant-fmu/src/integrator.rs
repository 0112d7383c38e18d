//! Fixed-step integration of the SCARA equations over one communication step.
//!
//! The torques are held constant over `[t, t + h]`, as a co-simulation master delivers them,
//! so the right-hand side is autonomous and smooth inside the step. The step is split into
//! `n = substeps(h, max_step)` equal sub-steps of `h / n`, each taken with Butcher's explicit
//! sixth-order Runge-Kutta method with 7 stages ([`RK6`]; J. C. Butcher, "On Runge-Kutta
//! processes of high order", J. Austral. Math. Soc. 4 (1964); the tableau as in Butcher,
//! *Numerical Methods for Ordinary Differential Equations*, 3rd ed., §325).
//!
//! Why this method: on the test motions at h = 1 ms one RK6 step (7 evaluations of the
//! right-hand side) is within 5e-11 rad of the tight reference (6e-14 on the paper's motion),
//! where classic RK4 ([`RK4`]) needs 20 evaluations for 1e-9 rad, and the eighth-order
//! DOP853 ([`DOP853`], 12 evaluations) is more accurate than any co-simulation needs at 1.7×
//! the cost (`plant-fmu/README.md`, "Accuracy"; `cargo xtask bench` measures the
//! work-precision of all three on the same right-hand side). The integrator calls only
//! [`Coefficients::acceleration`].

use nalgebra::{SVector, Vector2};

use crate::dynamics::{Coefficients, DynamicsError, ScaraParams};

/// The state `[θ1, θ2, ω1, ω2]` [rad, rad, rad/s, rad/s].
pub type State = SVector<f64, 4>;

/// The most sub-steps one call takes; it bounds the work of a single [`integrate`] call.
pub const MAX_SUBSTEPS: u32 = 1_000_000;

/// Relative distance from an integer within which `h / max_step` is taken to be that integer,
/// so that rounding in the division does not add a sub-step (`1e-3 / 1e-3` → 1, not 2).
const RATIO_SNAP: f64 = 1e-9;

/// The number of equal sub-steps for a step `h` with sub-steps no longer than `max_step`:
/// `ceil(h / max_step)`, with a ratio within `1e-9` (relative) of an integer rounded to it.
/// At least 1 and at most [`MAX_SUBSTEPS`]; a NaN ratio or a non-positive one gives 1.
pub fn substeps(h: f64, max_step: f64) -> u32 {
    let ratio = h / max_step;
    if ratio.is_nan() || ratio <= 1.0 {
        return 1;
    }
    if ratio >= f64::from(MAX_SUBSTEPS) {
        return MAX_SUBSTEPS;
    }
    let nearest = ratio.round();
    let n = if (ratio - nearest).abs() <= RATIO_SNAP * nearest {
        nearest
    } else {
        ratio.ceil()
    };
    // In range: 1 <= n <= MAX_SUBSTEPS by the checks above.
    n as u32
}

/// The time derivative `[ω1, ω2, θ̈1, θ̈2]` of the state `x` under the torques `tau`, with
/// the coefficients `k` of eq. (16) computed once per step.
#[inline(always)]
fn rhs(k: &Coefficients, x: &State, tau: &Vector2<f64>) -> Result<State, DynamicsError> {
    let q = Vector2::new(x[0], x[1]);
    let qd = Vector2::new(x[2], x[3]);
    let qdd = k.acceleration(&q, &qd, tau)?;
    Ok(State::new(qd[0], qd[1], qdd[0], qdd[1]))
}

/// An explicit Runge-Kutta method as its Butcher tableau: the stage rows `2..=s` of `A` with
/// their non-zero entries `(j, a_ij)` (0-based `j`), the non-zero weights `(i, b_i)` and the
/// nodes `c_i = Σ_j a_ij` (for the record: the right-hand side is autonomous).
#[derive(Debug, Clone, Copy)]
pub struct Tableau {
    pub name: &'static str,
    /// The order of the method.
    pub order: u32,
    pub a: &'static [&'static [(usize, f64)]],
    pub b: &'static [(usize, f64)],
    pub c: &'static [f64],
}

impl Tableau {
    /// The number of stages (evaluations of the right-hand side per step).
    pub const fn stages(&self) -> usize {
        self.a.len() + 1
    }
}

/// The most stages of the tableaus here (DOP853).
const MAX_STAGES: usize = 12;

/// Butcher's sixth-order method with 7 stages, the plant's integrator.
pub const RK6: Tableau = Tableau {
    name: "rk6",
    order: 6,
    a: &[
        &[(0, 1.0 / 3.0)],
        &[(1, 2.0 / 3.0)],
        &[(0, 1.0 / 12.0), (1, 1.0 / 3.0), (2, -1.0 / 12.0)],
        &[
            (0, -1.0 / 16.0),
            (1, 9.0 / 8.0),
            (2, -3.0 / 16.0),
            (3, -3.0 / 8.0),
        ],
        &[
            (1, 9.0 / 8.0),
            (2, -3.0 / 8.0),
            (3, -3.0 / 4.0),
            (4, 1.0 / 2.0),
        ],
        &[
            (0, 9.0 / 44.0),
            (1, -9.0 / 11.0),
            (2, 63.0 / 44.0),
            (3, 18.0 / 11.0),
            (5, -16.0 / 11.0),
        ],
    ],
    b: &[
        (0, 11.0 / 120.0),
        (2, 27.0 / 40.0),
        (3, 27.0 / 40.0),
        (4, -4.0 / 15.0),
        (5, -4.0 / 15.0),
        (6, 11.0 / 120.0),
    ],
    c: &[
        0.0,
        1.0 / 3.0,
        2.0 / 3.0,
        1.0 / 3.0,
        1.0 / 2.0,
        1.0 / 2.0,
        1.0,
    ],
};

/// The classic fourth-order method (4 stages), for comparison.
pub const RK4: Tableau = Tableau {
    name: "rk4",
    order: 4,
    a: &[&[(0, 0.5)], &[(1, 0.5)], &[(2, 1.0)]],
    b: &[
        (0, 1.0 / 6.0),
        (1, 1.0 / 3.0),
        (2, 1.0 / 3.0),
        (3, 1.0 / 6.0),
    ],
    c: &[0.0, 0.5, 0.5, 1.0],
};

/// The eighth-order method of Dormand and Prince, DOP853, with a fixed step (its embedded
/// error estimators unused), for comparison: 12 stages (Hairer, Nørsett and Wanner, *Solving
/// Ordinary Differential Equations I*, 2nd ed., §II.10; values as published, 30 digits,
/// rounded to the nearest f64 by the compiler).
pub const DOP853: Tableau = Tableau {
    name: "dop853",
    order: 8,
    a: &DOP853_A,
    b: &DOP853_B,
    c: &DOP853_C,
};

#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const DOP853_A: [&[(usize, f64)]; 11] = [
    &[(0, 5.26001519587677318785587544488e-2)],
    &[
        (0, 1.97250569845378994544595329183e-2),
        (1, 5.91751709536136983633785987549e-2),
    ],
    &[
        (0, 2.95875854768068491816892993775e-2),
        (2, 8.87627564304205475450678981324e-2),
    ],
    &[
        (0, 2.41365134159266685502369798665e-1),
        (2, -8.84549479328286085344864962717e-1),
        (3, 9.24834003261792003115737966543e-1),
    ],
    &[
        (0, 3.7037037037037037037037037037e-2),
        (3, 1.70828608729473871279604482173e-1),
        (4, 1.25467687566822425016691814123e-1),
    ],
    &[
        (0, 3.7109375e-2),
        (3, 1.70252211019544039314978060272e-1),
        (4, 6.02165389804559606850219397283e-2),
        (5, -1.7578125e-2),
    ],
    &[
        (0, 3.70920001185047927108779319836e-2),
        (3, 1.70383925712239993810214054705e-1),
        (4, 1.07262030446373284651809199168e-1),
        (5, -1.53194377486244017527936158236e-2),
        (6, 8.27378916381402288758473766002e-3),
    ],
    &[
        (0, 6.24110958716075717114429577812e-1),
        (3, -3.36089262944694129406857109825e0),
        (4, -8.68219346841726006818189891453e-1),
        (5, 2.75920996994467083049415600797e1),
        (6, 2.01540675504778934086186788979e1),
        (7, -4.34898841810699588477366255144e1),
    ],
    &[
        (0, 4.77662536438264365890433908527e-1),
        (3, -2.48811461997166764192642586468e0),
        (4, -5.90290826836842996371446475743e-1),
        (5, 2.12300514481811942347288949897e1),
        (6, 1.52792336328824235832596922938e1),
        (7, -3.32882109689848629194453265587e1),
        (8, -2.03312017085086261358222928593e-2),
    ],
    &[
        (0, -9.3714243008598732571704021658e-1),
        (3, 5.18637242884406370830023853209e0),
        (4, 1.09143734899672957818500254654e0),
        (5, -8.14978701074692612513997267357e0),
        (6, -1.85200656599969598641566180701e1),
        (7, 2.27394870993505042818970056734e1),
        (8, 2.49360555267965238987089396762e0),
        (9, -3.0467644718982195003823669022e0),
    ],
    &[
        (0, 2.27331014751653820792359768449e0),
        (3, -1.05344954667372501984066689879e1),
        (4, -2.00087205822486249909675718444e0),
        (5, -1.79589318631187989172765950534e1),
        (6, 2.79488845294199600508499808837e1),
        (7, -2.85899827713502369474065508674e0),
        (8, -8.87285693353062954433549289258e0),
        (9, 1.23605671757943030647266201528e1),
        (10, 6.43392746015763530355970484046e-1),
    ],
];

#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const DOP853_B: [(usize, f64); 8] = [
    (0, 5.42937341165687622380535766363e-2),
    (5, 4.45031289275240888144113950566e0),
    (6, 1.89151789931450038304281599044e0),
    (7, -5.8012039600105847814672114227e0),
    (8, 3.1116436695781989440891606237e-1),
    (9, -1.52160949662516078556178806805e-1),
    (10, 2.01365400804030348374776537501e-1),
    (11, 4.47106157277725905176885569043e-2),
];

#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const DOP853_C: [f64; 12] = [
    0.0,
    0.526001519587677318785587544488e-1,
    0.789002279381515978178381316732e-1,
    0.118350341907227396726757197510e0,
    0.281649658092772603273242802490e0,
    0.333333333333333333333333333333e0,
    0.25,
    0.307692307692307692307692307692e0,
    0.651282051282051282051282051282e0,
    0.6,
    0.857142857142857142857142857142e0,
    1.0,
];

/// One step of length `dt` from `y` with `method`.
#[inline(always)]
fn rk_step(
    method: &Tableau,
    k: &Coefficients,
    y: &State,
    tau: &Vector2<f64>,
    dt: f64,
) -> Result<State, DynamicsError> {
    let mut stages = [State::zeros(); MAX_STAGES];
    stages[0] = rhs(k, y, tau)?;
    for (s, row) in method.a.iter().enumerate() {
        let mut ys = *y;
        for &(j, a) in row.iter() {
            ys += stages[j] * (a * dt);
        }
        stages[s + 1] = rhs(k, &ys, tau)?;
    }
    let mut increment = State::zeros();
    for &(i, b) in method.b.iter() {
        increment += stages[i] * b;
    }
    Ok(y + increment * dt)
}

/// The state at `t + h` from `x` at `t`, the torques `tau` held over `[t, t + h]`.
///
/// Takes [`substeps`]`(h, max_step)` [`RK6`] steps of exactly `h / n`. `h = 0` returns `x`.
/// Errors: [`DynamicsError::InvalidParameter`] if `h` is negative or not finite or `max_step`
/// is not positive and finite; [`DynamicsError::NonFinite`] if any stage or the result is not
/// finite; [`DynamicsError::NotPositiveDefinite`] if `J0` is not positive definite at a stage.
pub fn integrate(
    p: &ScaraParams,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    integrate_with(&RK6, p, x, tau, h, max_step)
}

/// [`integrate`] with another method (for the comparisons of the tests and benchmarks).
#[inline(always)]
pub fn integrate_with(
    method: &Tableau,
    p: &ScaraParams,
    x: &State,
    tau: &Vector2<f64>,
    h: f64,
    max_step: f64,
) -> Result<State, DynamicsError> {
    if !(h.is_finite() && h >= 0.0) {
        return Err(DynamicsError::InvalidParameter("h must be finite and >= 0"));
    }
    if !(max_step.is_finite() && max_step > 0.0) {
        return Err(DynamicsError::InvalidParameter(
            "max_step must be finite and > 0",
        ));
    }
    if !(x.iter().all(|v| v.is_finite()) && tau.iter().all(|v| v.is_finite())) {
        return Err(DynamicsError::NonFinite);
    }
    if h == 0.0 {
        return Ok(*x);
    }
    let n = substeps(h, max_step);
    let dt = h / f64::from(n);
    let k = p.coefficients();
    let mut y = *x;
    for _ in 0..n {
        y = rk_step(method, &k, &y, tau, dt)?;
        if !y.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite);
        }
    }
    Ok(y)
}
