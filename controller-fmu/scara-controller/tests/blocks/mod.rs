//! The controller blocks and inputs shared by `active.rs` and `output_rows.rs`: every block the
//! FMU builds, blocks of other sizes (the padded fallback), and inputs that start with every
//! sign pattern of zeros.

use nalgebra::{DMatrix, SVector};
use scara_controller::imc::{Filter, classical, literal};
use scara_controller::lti::{Lti, NW, NX, NZ};
use scara_controller::nominal::{ScaraParams, nominal};
use scara_controller::pid::{Gains, pid};

/// Every block the FMU can build: `(name, block)`.
pub(crate) fn blocks() -> Vec<(String, Lti)> {
    let nom = nominal(&ScaraParams::default()).unwrap();
    let mut out = Vec::new();
    for n1 in 3..=6 {
        for n2 in 3..=6 {
            let f = [
                Filter {
                    lambda: 0.01,
                    n: n1,
                },
                Filter {
                    lambda: 0.013,
                    n: n2,
                },
            ];
            out.push((format!("classical {n1}/{n2}"), classical(&nom, f)));
            out.push((format!("literal {n1}/{n2}"), literal(&nom, f)));
        }
    }
    let g = |k| Gains {
        kp: k,
        ki: 0.7 * k,
        kd: 0.3 * k,
    };
    out.push(("pid".into(), pid([g(0.5), g(1.0)], 100.0)));
    out
}

/// Blocks of sizes the controller never builds (through the padded fallback): a damped chain
/// of `nx` states with negative entries (so that products with `+0` give `−0`).
pub(crate) fn other_blocks() -> Vec<(String, Lti)> {
    [1, 2, 3]
        .into_iter()
        .map(|nx| {
            let mut sys = Lti::zeros(nx, NW, NZ);
            for i in 0..nx {
                sys.a[(i, i)] = -3.0 - i as f64;
                if i + 1 < nx {
                    sys.a[(i, i + 1)] = 1.5;
                }
                for k in 0..NW {
                    sys.b[(i, k)] = if (i + k) % 2 == 0 { 1.0 } else { -0.5 };
                }
            }
            sys.c = DMatrix::from_fn(NZ, nx, |i, j| (i as f64 - j as f64) * 0.25 - 0.1);
            sys.d = DMatrix::from_fn(NZ, NW, |i, k| if i == k { -2.0 } else { 0.0 });
            (format!("{nx} states"), sys)
        })
        .collect()
}

/// The input at step `k`: first every sign pattern of zeros, then sinusoids (rad).
pub(crate) fn input(k: usize) -> SVector<f64, NW> {
    if k < 16 {
        SVector::from_fn(|i, _| if k >> i & 1 == 1 { -0.0 } else { 0.0 })
    } else {
        let t = k as f64 * 1e-3;
        SVector::from_fn(|i, _| 0.3 * (4.0 * t + i as f64).sin() - 0.05 * i as f64)
    }
}

/// A state of signed zeros: state `j < nx` is `−0` where bit `j % 4` of `px` is set, `+0`
/// otherwise (the padded states `+0`): with `px` in `0..16` every sign pattern, period 4.
pub(crate) fn zero_state(px: usize, nx: usize) -> SVector<f64, NX> {
    SVector::from_fn(|j, _| {
        if j < nx && px >> (j % 4) & 1 == 1 {
            -0.0
        } else {
            0.0
        }
    })
}
