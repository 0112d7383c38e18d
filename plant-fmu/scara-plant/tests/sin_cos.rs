//! The sine and cosine of the dynamics (`dynamics::sin_cos`, `libm::sincos`) against std's
//! `f64::sin` and `f64::cos` (glibc's, correctly rounded in practice on x86-64 Linux): at most
//! 1 ulp apart on the angles a robot sees and around them.

use core::f64::consts::{FRAC_PI_2, PI};
use scara_plant::dynamics::sin_cos;

/// The distance in ulps between two finite values (the number of f64 between them, counting
/// across zero, where `-0.0` and `+0.0` are the same point).
fn ulps(a: f64, b: f64) -> u64 {
    // Map the bit patterns to integers in the order of the values.
    let ordered = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 { -(bits & i64::MAX) } else { bits }
    };
    ordered(a).abs_diff(ordered(b))
}

/// Deterministic uniform numbers in `[0, 1)` (xorshift64*).
fn uniform(state: &mut u64) -> f64 {
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
}

/// The test arguments: a fine grid and random values over [-8π, 8π] (relative angles of a few
/// turns either way), tiny and subnormal magnitudes, the 1000 neighbours of each multiple of
/// π/2 in that range (where the result is tiny and the argument reduction cancels), and
/// larger angles up to 2^20 π/2 (libm's medium-size reduction).
fn arguments() -> Vec<f64> {
    let mut out = Vec::new();
    let span = 8.0 * PI;
    let n = 200_000;
    for i in 0..=n {
        out.push(-span + 2.0 * span * f64::from(i) / f64::from(n));
    }
    let mut state = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..100_000 {
        out.push(span * (2.0 * uniform(&mut state) - 1.0));
    }
    for e in -1074..=0 {
        for m in [1.0, 1.234_567_890_123, 1.999_999_999_999_9] {
            let x = m * 2f64.powi(e);
            if x != 0.0 {
                out.extend([x, -x]);
            }
        }
    }
    out.extend([0.0, -0.0, f64::MIN_POSITIVE, 1.4e-8, 1.5e-8, 1e-5]);
    for k in -16..=16 {
        let centre = f64::from(k) * FRAC_PI_2;
        let (mut up, mut down) = (centre, centre);
        out.push(centre);
        for _ in 0..500 {
            up = up.next_up();
            down = down.next_down();
            out.extend([up, down]);
        }
    }
    for _ in 0..20_000 {
        let x = 2f64.powi(20) * FRAC_PI_2 * uniform(&mut state);
        out.extend([x, -x]);
    }
    out
}

#[test]
fn sin_cos_is_within_one_ulp_of_std() {
    let args = arguments();
    assert!(args.len() >= 100_000, "{} arguments", args.len());
    let (mut worst, mut differ) = (0, 0);
    for &x in &args {
        let (s, c) = sin_cos(x);
        let (ds, dc) = (ulps(s, x.sin()), ulps(c, x.cos()));
        assert!(
            ds <= 1 && dc <= 1,
            "x = {x:e}: sin {s:e} vs {:e} ({ds} ulp), cos {c:e} vs {:e} ({dc} ulp)",
            x.sin(),
            x.cos()
        );
        worst = worst.max(ds).max(dc);
        differ += usize::from(ds != 0) + usize::from(dc != 0);
    }
    println!(
        "{} arguments: {differ} of {} values differ from std's, by at most {worst} ulp",
        args.len(),
        2 * args.len()
    );
}

#[test]
fn sin_cos_special_values() {
    // Signed zero and tiny values as std gives them, NaN for NaN and infinities.
    for x in [0.0, -0.0, 1e-300, -1e-300, f64::MIN_POSITIVE / 4.0] {
        let (s, c) = sin_cos(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (x.sin().to_bits(), x.cos().to_bits())
        );
    }
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
}
