//! The decentralised PID of the paper's Table 3 (reading of `docs/design/paper-notes.md` item 18):
//! per joint, on the angle error `e_i = r_i − y_i` in rad, parallel form with a filtered
//! derivative,
//!
//! ```text
//! τ_i = Kp_i e_i + Ki_i ∫e_i dt + Kd_i N s/(s + N) e_i
//!     = (Kp_i + Kd_i N) e_i + Ki_i I_i − Kd_i N² q_i,   İ_i = e_i,   q̇_i = −N q_i + e_i
//! ```
//!
//! No saturation, no anti-windup. Block inputs `[r1, r2, y1, y2]`, outputs `[τ1, τ2, 0, 0]`.

use crate::lti::{Lti, NW, NZ};

/// One joint's PID gains (`Default`: all zero).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gains {
    /// Proportional gain [N·m/rad].
    pub kp: f64,
    /// Integral gain [N·m/(rad·s)].
    pub ki: f64,
    /// Derivative gain [N·m·s/rad].
    pub kd: f64,
}

/// The two PIDs as one block; `n` is the derivative filter bandwidth `N` [1/s] (> 0).
/// States: `[I1, q1, I2, q2]`.
pub fn pid(gains: [Gains; 2], n: f64) -> Lti {
    let mut sys = Lti::zeros(4, NW, NZ);
    for (i, g) in gains.iter().enumerate() {
        let (int, filt) = (2 * i, 2 * i + 1);
        let (r, y) = (i, 2 + i);
        sys.a[(filt, filt)] = -n;
        for (col, sign) in [(r, 1.0), (y, -1.0)] {
            sys.b[(int, col)] = sign;
            sys.b[(filt, col)] = sign;
            sys.d[(i, col)] = sign * (g.kp + g.kd * n);
        }
        sys.c[(i, int)] = g.ki;
        sys.c[(i, filt)] = -g.kd * n * n;
    }
    sys
}
