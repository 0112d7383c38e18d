//! The reference trajectories as closed-form functions of time: forward and inverse
//! kinematics of the two-link arm, the quintic time law, the paths (hold, straight line,
//! circle) and the workspace check. Plain `f64` arithmetic, no FMI.
//!
//! Angles are absolute link angles measured from the y axis (paper eqs 5-6): the tip is
//! `x = L1 sin θ1 + L2 sin θ2`, `y = L1 cos θ1 + L2 cos θ2` with `Li = 2 li` (the `li` are
//! the joint-to-centre-of-gravity distances, half the link lengths).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

fmi2_export::enumerated! {
    /// `path` (row `PATH` of `crate::variables`): which motion.
    #[derive(Default)]
    pub enum PathKind {
        /// Stay at the start pose.
        #[default]
        Hold = 1,
        /// Straight line from the start point to `(x_end, y_end)`.
        Line = 2,
        /// Circle around `(x_center, y_center)` through the start point.
        Circle = 3,
    }
}

fmi2_export::enumerated! {
    /// `elbow` (row `ELBOW` of `crate::variables`): which inverse-kinematics branch.
    #[derive(Default)]
    pub enum Elbow {
        /// The branch of the start pose.
        #[default]
        Start = 0,
        /// `θ2 − θ1` in `(0, π)` (modulo 2π).
        Positive = 1,
        /// `θ2 − θ1` in `(−π, 0)` (modulo 2π).
        Negative = 2,
    }
}

/// The values of `path` as the Integers a master sets ([`PathKind`]).
pub mod path_kind {
    use super::PathKind;
    /// Stay at the start pose.
    pub const HOLD: i32 = PathKind::Hold as i32;
    /// Straight line from the start point to `(x_end, y_end)`.
    pub const LINE: i32 = PathKind::Line as i32;
    /// Circle around `(x_center, y_center)` through the start point.
    pub const CIRCLE: i32 = PathKind::Circle as i32;
}

/// The values of `elbow` as the Integers a master sets ([`Elbow`]).
pub mod elbow {
    use super::Elbow;
    /// The branch of the start pose.
    pub const START: i32 = Elbow::Start as i32;
    /// `θ2 − θ1` in `(0, π)` (modulo 2π).
    pub const POSITIVE: i32 = Elbow::Positive as i32;
    /// `θ2 − θ1` in `(−π, 0)` (modulo 2π).
    pub const NEGATIVE: i32 = Elbow::Negative as i32;
}

/// Bound of the start angles (rad): about 160 000 turns.
pub const ANGLE_LIMIT: f64 = 1e6;

/// Everything that defines a trajectory: the parameters of the FMU, each within the range of
/// its row in `crate::variables` (`Default`: neutral zeros and each switch's first value, over
/// which the FMU applies the table's start values).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Spec {
    /// Which motion.
    pub path: PathKind,
    /// Which inverse-kinematics branch.
    pub elbow: Elbow,
    /// Joint-to-centre-of-gravity distances `[l1, l2]` (half the link lengths, m).
    pub l: [f64; 2],
    /// `[theta1_start, theta2_start]` (rad): the pose at and before `t_start`.
    pub theta_start: [f64; 2],
    /// Line: `[x_end, y_end]` (m).
    pub end: [f64; 2],
    /// Start of the motion (s), line and circle.
    pub t_start: f64,
    /// Line: duration of the motion (s).
    pub duration: f64,
    /// Circle: `[x_center, y_center]` (m).
    pub center: [f64; 2],
    /// Circle: time per turn (s).
    pub period: f64,
    /// Circle: number of turns.
    pub turns: f64,
    /// Distance kept from the workspace boundary (m).
    pub margin: f64,
}

/// The reference at one time (`Default`: all zero).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// `[theta1_ref, theta2_ref]` (rad).
    pub theta: [f64; 2],
    /// `[omega1_ref, omega2_ref]` (rad/s).
    pub omega: [f64; 2],
    /// `[x_ref, y_ref]` (m).
    pub p: [f64; 2],
}

impl Reference {
    /// True if every number is finite.
    pub fn is_finite(&self) -> bool {
        self.theta
            .iter()
            .chain(&self.omega)
            .chain(&self.p)
            .all(|v| v.is_finite())
    }
}

/// Why a trajectory is refused.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryError(pub String);

impl std::fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TrajectoryError {}

/// Forward kinematics (eqs 5-6): the tip `[x, y]` (m) of the arm with half-lengths `l` at the
/// absolute angles `theta` (`scara_robot::tip`).
pub use scara_robot::tip;

/// The quintic time law `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` and its derivative `ds/dτ = 30τ²(1 − τ)²`
/// at `τ` clamped to `[0, 1]`: zero velocity and acceleration at both ends.
pub fn quintic(tau: f64) -> (f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let t2 = t * t;
    let s = t2 * t * (10.0 + t * (-15.0 + 6.0 * t));
    let u = 1.0 - t;
    (s, 30.0 * t2 * u * u)
}

/// The `τ` in `[0, 1]` with `s(τ) = s` (`s` clamped to `[0, 1]`, whose ends are exact): bisection, exact to the
/// last bit of `τ` since `s` is strictly increasing on `[0, 1]`.
pub fn quintic_inverse(s: f64) -> f64 {
    if s <= 0.0 {
        return 0.0;
    }
    if s >= 1.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if quintic(mid).0 < s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The geometry of a path, as a function of the path parameter `u = s(τ)` in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// The start point only.
    Hold,
    /// `p(u) = (1 − u) p0 + u pe`.
    Line { p0: [f64; 2], pe: [f64; 2] },
    /// `p(u) = c + R (cos α, sin α)`, `α = α0 + sweep u` (counter-clockwise in x-y).
    Circle {
        c: [f64; 2],
        radius: f64,
        alpha0: f64,
        sweep: f64,
    },
}

impl Shape {
    fn point(&self, p0: [f64; 2], u: f64) -> [f64; 2] {
        self.point_and_tangent(p0, u).0
    }

    /// The point and `dp/du`.
    fn point_and_tangent(&self, p0: [f64; 2], u: f64) -> ([f64; 2], [f64; 2]) {
        match *self {
            Shape::Hold => (p0, [0.0, 0.0]),
            Shape::Line { p0, pe } => {
                let v = 1.0 - u;
                (
                    [v * p0[0] + u * pe[0], v * p0[1] + u * pe[1]],
                    [pe[0] - p0[0], pe[1] - p0[1]],
                )
            }
            Shape::Circle {
                c,
                radius,
                alpha0,
                sweep,
            } => {
                let (s, co) = (alpha0 + sweep * u).sin_cos();
                (
                    [c[0] + radius * co, c[1] + radius * s],
                    [-radius * sweep * s, radius * sweep * co],
                )
            }
        }
    }

    /// `φ = atan2(x, y)` of `p = point(u)`, continuous in `u` (it differs from `atan2` by a
    /// multiple of 2π), for paths that do not pass through the origin (the workspace check
    /// guarantees that).
    fn phi_continuous(&self, p0: [f64; 2], p: [f64; 2], u: f64) -> f64 {
        match *self {
            Shape::Hold => p[0].atan2(p[1]),
            // A segment that misses the origin turns by less than π as seen from it: the
            // signed angle from p0 to p is continuous.
            Shape::Line { .. } => {
                let cross = p0[0] * p[1] - p0[1] * p[0];
                let dot = p0[0] * p[0] + p0[1] * p[1];
                p0[0].atan2(p0[1]) - cross.atan2(dot)
            }
            // The polar angle ψ = arg(x + iy) of c + R e^{iα}, with φ = π/2 − ψ:
            // |c| < R (the circle encloses the origin): ψ = α + arg(1 + (c/R) e^{−iα});
            // |c| ≥ R: ψ = γ + arg(1 + (R/|c|) e^{i(α − γ)}), γ = arg c. The arg is of a
            // number with positive real part in both cases, so atan2 is continuous.
            Shape::Circle {
                c,
                radius,
                alpha0,
                sweep,
            } => {
                let alpha = alpha0 + sweep * u;
                let dist = c[0].hypot(c[1]);
                let psi = if dist < radius {
                    let (s, co) = alpha.sin_cos();
                    let re = (c[0] * co + c[1] * s) / radius;
                    let im = (c[1] * co - c[0] * s) / radius;
                    alpha + im.atan2(1.0 + re)
                } else {
                    let gamma = c[1].atan2(c[0]);
                    let k = radius / dist;
                    let (s, co) = (alpha - gamma).sin_cos();
                    gamma + (k * s).atan2(1.0 + k * co)
                };
                FRAC_PI_2 - psi
            }
        }
    }
}

/// A checked trajectory: the path, its time law and the inverse-kinematics branch and
/// unwrapping fixed once (`exit_initialization`), evaluated in closed form at any time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory {
    /// `[L1, L2] = [2 l1, 2 l2]` (m).
    big_l: [f64; 2],
    theta_start: [f64; 2],
    /// The start point `tip(l, theta_start)`.
    p0: [f64; 2],
    shape: Shape,
    t_start: f64,
    /// Duration of the motion: `duration` (line) or `turns · period` (circle).
    length: f64,
    /// +1 for `θ2 − θ1` in `(0, π)`, −1 for `(−π, 0)`.
    sign: f64,
    /// Multiples of 2π added to the closed-form θ1 and to `θ2 − θ1` so that the angles start
    /// at `theta_start`.
    k1: f64,
    k2: f64,
}

impl Trajectory {
    /// Checks the path and fixes the branch and unwrapping: refuses link lengths out of the
    /// representable range, an elbow branch that does not contain the start pose, a
    /// degenerate circle and any path point outside the reachable annulus
    /// `|L1 − L2| + margin ≤ r ≤ L1 + L2 − margin` (strictly inside `|L1 − L2| < r < L1 + L2`
    /// too, where the Jacobian is regular, which matters for `margin = 0`).
    ///
    /// Relies on every value of `spec` being within its row's range (`crate::variables`:
    /// finite, `l1`, `l2`, `duration`, `period`, `turns` > 0, `margin` >= 0,
    /// `|theta_start| <= ANGLE_LIMIT`), which the export layer enforces on every Set and on
    /// every restored FMU state; [`Spec::check_values`] applies the same rules to a spec
    /// built by hand.
    pub fn new(spec: &Spec) -> Result<Trajectory, TrajectoryError> {
        let err = |m: String| Err(TrajectoryError(m));
        let big_l = [2.0 * spec.l[0], 2.0 * spec.l[1]];
        let reach = big_l[0] + big_l[1];
        if !(reach * reach).is_finite() || !(big_l[0] * big_l[1]).is_normal() {
            return err(format!(
                "l1 = {}, l2 = {}: the link lengths are out of the representable range",
                spec.l[0], spec.l[1]
            ));
        }
        let p0 = tip(spec.l, spec.theta_start);
        // The start point first (a stretched or folded start pose is outside), then the
        // branch, then the rest of the path.
        Trajectory {
            big_l,
            theta_start: spec.theta_start,
            p0,
            shape: Shape::Hold,
            t_start: spec.t_start,
            length: 1.0,
            sign: 1.0,
            k1: 0.0,
            k2: 0.0,
        }
        .check_workspace(spec.margin)?;
        let q0 = spec.theta_start[1] - spec.theta_start[0];
        let sin_q0 = q0.sin();
        let start_sign = if sin_q0 > 0.0 {
            1.0
        } else if sin_q0 < 0.0 {
            -1.0
        } else {
            return err(format!(
                "the start pose theta2_start - theta1_start = {q0} rad is singular \
                 (stretched or folded arm: sin = 0)"
            ));
        };
        let sign = match spec.elbow {
            Elbow::Start => start_sign,
            Elbow::Positive | Elbow::Negative => {
                let sign = if spec.elbow == Elbow::Positive {
                    1.0
                } else {
                    -1.0
                };
                if sign != start_sign {
                    return err(format!(
                        "elbow = {} asks for theta2 - theta1 in {}, but the start pose has \
                         theta2_start - theta1_start = {q0} rad (sin = {sin_q0:.3e}): the \
                         branch does not contain the start pose (use elbow = 0, or a start \
                         pose on that branch)",
                        i32::from(spec.elbow),
                        if sign > 0.0 { "(0, pi)" } else { "(-pi, 0)" },
                    ));
                }
                sign
            }
        };
        let (shape, length) = match spec.path {
            PathKind::Hold => (Shape::Hold, spec.duration),
            PathKind::Line => (Shape::Line { p0, pe: spec.end }, spec.duration),
            PathKind::Circle => {
                let c = spec.center;
                let radius = (p0[0] - c[0]).hypot(p0[1] - c[1]);
                let length = spec.turns * spec.period;
                let sweep = TAU * spec.turns;
                if !(length > 0.0 && length.is_finite() && sweep.is_finite()) {
                    return err(format!(
                        "turns * period = {} * {} = {length} s is not a positive finite duration",
                        spec.turns, spec.period
                    ));
                }
                if !(radius > 0.0 && radius.is_finite()) {
                    return err(format!(
                        "the circle's radius (distance from the center ({}, {}) m to the \
                         start point ({}, {}) m) is {radius} m, not > 0",
                        c[0], c[1], p0[0], p0[1]
                    ));
                }
                let alpha0 = (p0[1] - c[1]).atan2(p0[0] - c[0]);
                (
                    Shape::Circle {
                        c,
                        radius,
                        alpha0,
                        sweep,
                    },
                    length,
                )
            }
        };
        let mut traj = Trajectory {
            big_l,
            theta_start: spec.theta_start,
            p0,
            shape,
            t_start: spec.t_start,
            length,
            sign,
            k1: 0.0,
            k2: 0.0,
        };
        traj.check_workspace(spec.margin)?;
        // The closed form at the start point, and the multiples of 2π that make it the start
        // pose.
        let (theta1, q) = traj.closed_form(p0, traj.shape.phi_continuous(p0, p0, 0.0));
        traj.k1 = TAU * ((spec.theta_start[0] - theta1) / TAU).round();
        traj.k2 = TAU * ((q0 - q) / TAU).round();
        let at_start = traj.ik_at(0.0);
        let dev = [
            at_start[0] - spec.theta_start[0],
            at_start[1] - spec.theta_start[1],
        ];
        // Rounding only (1e-9 rad relative to the angles' size is far above it, far below a
        // branch or turn error, which is of order 1 rad).
        let tol = |k: usize| 1e-9 * (1.0 + spec.theta_start[k].abs());
        if !(dev[0].abs() <= tol(0) && dev[1].abs() <= tol(1)) {
            return err(format!(
                "internal error: the inverse kinematics at the start point differ from the \
                 start pose by ({}, {}) rad",
                dev[0], dev[1]
            ));
        }
        Ok(traj)
    }

    /// The closed-form inverse kinematics of point `p` with `φ` given (continuous): `θ1`
    /// without the 2π offset and `q = θ2 − θ1` in the fixed branch.
    fn closed_form(&self, p: [f64; 2], phi: f64) -> (f64, f64) {
        let [l1, l2] = self.big_l;
        let r2 = p[0] * p[0] + p[1] * p[1];
        let c = ((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let q = self.sign * c.acos();
        let (sq, cq) = q.sin_cos();
        (phi - (l2 * sq).atan2(l1 + l2 * cq), q)
    }

    /// The angles at path parameter `u` (`u = 0`: exactly the start pose).
    fn ik_at(&self, u: f64) -> [f64; 2] {
        let p = self.shape.point(self.p0, u);
        let (theta1, q) = self.closed_form(p, self.shape.phi_continuous(self.p0, p, u));
        let theta1 = theta1 + self.k1;
        [theta1, theta1 + (q + self.k2)]
    }

    /// The reference at time `t`: exact closed forms, nothing integrated; allocates nothing.
    pub fn at(&self, t: f64) -> Reference {
        let tau = if matches!(self.shape, Shape::Hold) {
            0.0
        } else {
            ((t - self.t_start) / self.length).clamp(0.0, 1.0)
        };
        if tau == 0.0 {
            // At rest at the start pose (before t_start, or the hold path).
            return Reference {
                theta: self.theta_start,
                omega: [0.0, 0.0],
                p: self.p0,
            };
        }
        let (u, du_dtau) = quintic(tau);
        let (p, dp_du) = self.shape.point_and_tangent(self.p0, u);
        let rate = du_dtau / self.length;
        let v = [dp_du[0] * rate, dp_du[1] * rate];
        let (theta1, q) = self.closed_form(p, self.shape.phi_continuous(self.p0, p, u));
        let theta1 = theta1 + self.k1;
        let theta = [theta1, theta1 + (q + self.k2)];
        Reference {
            theta,
            omega: self.joint_rates(theta, v),
            p,
        }
    }

    /// `ω = J⁻¹ ṗ` with `J = [[L1 cos θ1, L2 cos θ2], [−L1 sin θ1, −L2 sin θ2]]` the Jacobian of
    /// the tip, `det J = −L1 L2 sin(θ2 − θ1)`.
    fn joint_rates(&self, theta: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        if v == [0.0, 0.0] {
            return [0.0, 0.0];
        }
        let [l1, l2] = self.big_l;
        let (s1, c1) = theta[0].sin_cos();
        let (s2, c2) = theta[1].sin_cos();
        let sq = (theta[1] - theta[0]).sin();
        [
            (s2 * v[0] + c2 * v[1]) / (l1 * sq),
            -(s1 * v[0] + c1 * v[1]) / (l2 * sq),
        ]
    }

    /// The time of path parameter `u` (the quintic inverted by bisection).
    fn time_of(&self, u: f64) -> f64 {
        self.t_start + quintic_inverse(u) * self.length
    }

    /// Exact check of the whole path against the annulus. The distance `r(u)` from the
    /// origin has its extremes on known points: a segment's `r²` is a convex quadratic in `u`
    /// (one minimum, at the projection of the origin); on the circle `r` is extreme where
    /// `α ≡ arg c (mod π)`. Between these break points `r` is monotone, so the path is inside
    /// iff every break point and end point is, and within the first monotone piece whose end
    /// is outside the first point outside is found by bisection on `u`, then its time by
    /// inverting the quintic. A circle after its first full turn repeats its points, so only
    /// the first turn is examined.
    fn check_workspace(&self, margin: f64) -> Result<(), TrajectoryError> {
        let [l1, l2] = self.big_l;
        let (inner, outer) = ((l1 - l2).abs(), l1 + l2);
        let (lo, hi) = (inner + margin, outer - margin);
        let outside = |r: f64| !(r >= lo && r <= hi && r > inner && r < outer);
        let describe = |r: f64| {
            if r > hi {
                format!("r = {r:.6} m > L1 + L2 - margin = {hi:.6} m")
            } else if r >= outer {
                format!("r = {r:.6} m >= L1 + L2 = {outer:.6} m (stretched arm, singular)")
            } else if r < lo {
                format!("r = {r:.6} m < |L1 - L2| + margin = {lo:.6} m")
            } else {
                format!("r = {r:.6} m <= |L1 - L2| = {inner:.6} m (folded arm, singular)")
            }
        };
        let r0 = self.p0[0].hypot(self.p0[1]);
        if outside(r0) {
            return Err(TrajectoryError(format!(
                "the start pose (theta1_start, theta2_start) puts the tip at ({:.6}, {:.6}) m, \
                 outside the workspace: {} (L1 = 2 l1 = {l1} m, L2 = 2 l2 = {l2} m, margin = \
                 {margin} m)",
                self.p0[0],
                self.p0[1],
                describe(r0)
            )));
        }
        let radius_at = |u: f64| {
            let p = self.shape.point(self.p0, u);
            p[0].hypot(p[1])
        };
        // Break points of r(u) in (0, u_end), in increasing order.
        let mut breaks = [f64::NAN; 4];
        let mut n = 0;
        let u_end = match self.shape {
            Shape::Hold => return Ok(()),
            Shape::Line { p0, pe } => {
                let d = [pe[0] - p0[0], pe[1] - p0[1]];
                let dd = d[0] * d[0] + d[1] * d[1];
                if dd > 0.0 {
                    let u = -(p0[0] * d[0] + p0[1] * d[1]) / dd;
                    if u > 0.0 && u < 1.0 {
                        breaks[0] = u;
                        n = 1;
                    }
                }
                1.0
            }
            Shape::Circle {
                c, alpha0, sweep, ..
            } => {
                let u_end = (TAU / sweep).min(1.0);
                if c != [0.0, 0.0] {
                    let gamma = c[1].atan2(c[0]);
                    // The first α = γ + kπ after α0.
                    let mut alpha = gamma + PI * ((alpha0 - gamma) / PI).floor();
                    while alpha <= alpha0 {
                        alpha += PI;
                    }
                    while n < breaks.len() {
                        let u = (alpha - alpha0) / sweep;
                        if u >= u_end {
                            break;
                        }
                        breaks[n] = u;
                        n += 1;
                        alpha += PI;
                    }
                }
                u_end
            }
        };
        let mut knots = [0.0; 6];
        knots[1..=n].copy_from_slice(&breaks[..n]);
        knots[n + 1] = u_end;
        let knots = &knots[..n + 2];
        for w in knots.windows(2) {
            let (mut a, mut b) = (w[0], w[1]);
            if !outside(radius_at(b)) {
                continue;
            }
            // r is monotone on [a, b], inside at a, outside at b: the outside part is an
            // interval ending at b. Bisection to the last representable u.
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if mid <= a || mid >= b {
                    break;
                }
                if outside(radius_at(mid)) {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            let pc = self.shape.point(self.p0, b);
            let rc = radius_at(b);
            // The farthest point outside on the same side, among the knots.
            let above = rc > hi || rc >= outer;
            let mut worst = b;
            for &u in knots {
                let (r, rw) = (radius_at(u), radius_at(worst));
                if (above && r > rw) || (!above && r < rw) {
                    worst = u;
                }
            }
            let pw = self.shape.point(self.p0, worst);
            return Err(TrajectoryError(format!(
                "the path leaves the workspace at t = {:.6} s, point ({:.6}, {:.6}) m, and is \
                 farthest out at t = {:.6} s, point ({:.6}, {:.6}) m: {} (L1 = 2 l1 = {l1} m, \
                 L2 = 2 l2 = {l2} m, margin = {margin} m)",
                self.time_of(b),
                pc[0],
                pc[1],
                self.time_of(worst),
                pw[0],
                pw[1],
                describe(radius_at(worst))
            )));
        }
        Ok(())
    }

    /// The start point `tip(l, theta_start)` (m).
    pub fn start_point(&self) -> [f64; 2] {
        self.p0
    }

    /// The time the motion starts (s).
    pub fn t_start(&self) -> f64 {
        self.t_start
    }

    /// The time the motion ends (s): `t_start + duration` (line, hold) or
    /// `t_start + turns · period` (circle).
    pub fn t_end(&self) -> f64 {
        self.t_start + self.length
    }
}
