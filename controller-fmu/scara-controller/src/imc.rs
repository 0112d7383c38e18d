//! The IMC design of the paper, section 3, and its two realisations.
//!
//! With the nominal model `P~(s) = (J s² + F0 s)⁻¹` (eq. 29):
//!
//! ```text
//! Q~(s) = P~⁻¹(s) = J s² + F0 s                                   (eqs 32-33)
//! f_i(s) = (n_i λ_i s + 1) / (λ_i s + 1)^{n_i},   F = diag(f_i)    (eqs 34-35)
//! Q(s)  = Q~(s) F(s)                                               (eq. 36)
//! ```
//!
//! `Q` is proper for `n_i ≥ 3` (biproper for 3). Because `P~ Q = F` exactly, the equivalent
//! classical feedback controller `C = Q (I − P~ Q)⁻¹` has the closed form
//!
//! ```text
//! C(s) = Q~(s) F (I − F)⁻¹ = (J + F0/s) · diag(c_i(s)),
//! c_i(s) = s² f_i / (1 − f_i) = (n_i λ_i s + 1) / (λ_i² g_i(λ_i s)),
//! g_i(σ) = Σ_{k=2}^{n_i} C(n_i, k) σ^{k−2}
//! ```
//!
//! since `(σ + 1)^n − (n σ + 1) = σ² g(σ)` with `σ = λ s`. `c_i` is proper (biproper for
//! `n = 3`: `c = (3λs + 1)/(λ² (λs + 3))`), and the `1/s` factor is the integrator that the
//! IMC filter's numerator `n λ s + 1` puts into `C` for an integrating plant. With a perfect
//! model the loop is `y = F r` for both realisations; with the reference filter
//! `f_ri = 1/(n_i λ_i s + 1)` it is `y_i = r_i / (λ_i s + 1)^{n_i}` (eq. 43).
//!
//! Realisations (block inputs `[r1, r2, y1, y2]`, outputs `[τ1, τ2, ŷ1, ŷ2]`, see `lti`):
//! - [`classical`]: per joint the states of `c_i` (controllable canonical form, `n_i − 2`
//!   states) and the integrator; `τ = J w + F0 ∫w`, `w_i = c_i (r_i − y_i)`. Internally
//!   stable. `ŷ = 0`.
//! - [`literal`]: Fig. 3 as drawn: `τ = Q v`, `v = r − (y − ŷ)`, `ŷ = P~ τ`, with `Q` realised
//!   by a chain of `n_i` states per joint and `P~` by `[θ̂, θ̂']`. Same input/output behaviour,
//!   but `P~` has poles at `s = 0`: the internal model drifts under a constant disturbance.
//!
//! All realisations use the scaled variable `σ = λ s` (the time unit `λ`), which keeps the
//! companion matrices' entries near the binomial coefficients instead of `λ⁻ⁿ`.

use nalgebra::{DMatrix, DVector};

use crate::lti::{Lti, NW, NZ};
use crate::nominal::Nominal;

/// One joint's IMC filter: `f = (n λ s + 1)/(λ s + 1)^n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Filter {
    /// Time constant `λ` (s), > 0.
    pub lambda: f64,
    /// Order `n` (3 to 6).
    pub n: usize,
}

/// The binomial coefficient `C(n, k)`.
pub fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// A SISO system `num(σ)/den(σ)` in controllable canonical form (σ-domain), `den` monic of
/// degree `m ≥ 1` (coefficients ascending, `den[m] = 1`), `deg num ≤ m`. Returns
/// `(A, B, C, D)` with `A` m×m.
fn canonical(num: &[f64], den: &[f64]) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, f64) {
    let m = den.len() - 1;
    let d = num.get(m).copied().unwrap_or(0.0);
    let mut a = DMatrix::zeros(m, m);
    for k in 0..m - 1 {
        a[(k, k + 1)] = 1.0;
    }
    for k in 0..m {
        a[(m - 1, k)] = -den[k];
    }
    let mut b = DVector::zeros(m);
    b[m - 1] = 1.0;
    // Strictly proper part: num − d·den.
    let c = DVector::from_fn(m, |k, _| num.get(k).copied().unwrap_or(0.0) - d * den[k]);
    (a, b, c, d)
}

/// Block input columns: `r_i` is column `i`, `y_i` column `2 + i`.
const fn r_col(i: usize) -> usize {
    i
}
const fn y_col(i: usize) -> usize {
    2 + i
}

/// The classical equivalent `C = (J + F0/s) diag(c_i)` acting on `e = r − y`.
pub fn classical(nom: &Nominal, filters: [Filter; 2]) -> Lti {
    let dims: Vec<usize> = filters.iter().map(|f| f.n - 2 + 1).collect();
    let nx: usize = dims.iter().sum();
    let mut sys = Lti::zeros(nx, NW, NZ);
    let mut off = 0;
    for (i, f) in filters.iter().enumerate() {
        let (n, lam) = (f.n, f.lambda);
        // c_i(σ) = (1/λ²)(n σ + 1) / g(σ), g(σ) = Σ_{k=2}^{n} C(n,k) σ^{k−2} (monic).
        let num = [1.0 / (lam * lam), n as f64 / (lam * lam)];
        let den: Vec<f64> = (2..=n).map(|k| binomial(n, k)).collect();
        let (a, b, c, d) = canonical(&num, &den);
        let m = n - 2;
        let z = off + m; // the integrator state ∫w_i
        // Time scaling σ = λ s: ẋ = (A x + B e)/λ.
        sys.a.view_mut((off, off), (m, m)).copy_from(&(a / lam));
        for k in 0..m {
            sys.b[(off + k, r_col(i))] = b[k] / lam;
            sys.b[(off + k, y_col(i))] = -b[k] / lam;
            // ż_i = w_i = C x + D e.
            sys.a[(z, off + k)] = c[k];
        }
        sys.b[(z, r_col(i))] = d;
        sys.b[(z, y_col(i))] = -d;
        // τ = J w + F0 z: column i of J multiplies w_i, column i of F0 multiplies z_i.
        for row in 0..2 {
            for k in 0..m {
                sys.c[(row, off + k)] += nom.j[(row, i)] * c[k];
            }
            sys.c[(row, z)] += nom.f0[(row, i)];
            sys.d[(row, r_col(i))] += nom.j[(row, i)] * d;
            sys.d[(row, y_col(i))] -= nom.j[(row, i)] * d;
        }
        off += m + 1;
    }
    sys
}

/// `Q = (J s² + F0 s) F` as a state-space system from `v` (2 inputs) to `τ` (2 outputs).
pub fn q_block(nom: &Nominal, filters: [Filter; 2]) -> Lti {
    let nx: usize = filters.iter().map(|f| f.n).sum();
    let mut sys = Lti::zeros(nx, 2, 2);
    let mut off = 0;
    for (j, f) in filters.iter().enumerate() {
        let (n, lam) = (f.n, f.lambda);
        // Chain (σ + 1)^n φ = v: states φ^[0..n−1] (σ-derivatives), dφ^[k]/dt = φ^[k+1]/λ,
        // φ^[n] = v − Σ_{k<n} C(n,k) φ^[k].
        // `deriv(k)` is φ^[k] as (row over the chain states, coefficient of v).
        let deriv = |k: usize| -> (DVector<f64>, f64) {
            if k < n {
                let mut r = DVector::zeros(n);
                r[k] = 1.0;
                (r, 0.0)
            } else {
                (DVector::from_fn(n, |i, _| -binomial(n, i)), 1.0)
            }
        };
        for k in 0..n {
            let (row, dv) = deriv(k + 1);
            for i in 0..n {
                sys.a[(off + k, off + i)] = row[i] / lam;
            }
            sys.b[(off + k, j)] = dv / lam;
        }
        // s^p f v = λ^{−p} (n φ^[p+1] + φ^[p]) for p = 1 (F0 term) and p = 2 (J term).
        for (p, gain) in [(1, nom.f0), (2, nom.j)] {
            let (hi, hi_v) = deriv(p + 1);
            let (lo, lo_v) = deriv(p);
            let scale = lam.powi(-(p as i32));
            let row = (hi * n as f64 + lo) * scale;
            let dv = (hi_v * n as f64 + lo_v) * scale;
            for out in 0..2 {
                for i in 0..n {
                    sys.c[(out, off + i)] += gain[(out, j)] * row[i];
                }
                sys.d[(out, j)] += gain[(out, j)] * dv;
            }
        }
        off += n;
    }
    sys
}

/// The internal model `P~`: states `[θ̂1, θ̂2, θ̂'1, θ̂'2]`, input `τ`, output `θ̂`,
/// `θ̂'' = J⁻¹ (τ − F0 θ̂')` (eq. 25-27 with `B = [0; +J⁻¹]`).
pub fn model_block(nom: &Nominal) -> Lti {
    let jinv = nom.j.try_inverse().unwrap_or_else(nalgebra::Matrix2::zeros);
    let mut sys = Lti::zeros(4, 2, 2);
    for i in 0..2 {
        sys.a[(i, 2 + i)] = 1.0;
        sys.c[(i, i)] = 1.0;
        for k in 0..2 {
            sys.a[(2 + i, 2 + k)] = -(jinv * nom.f0)[(i, k)];
            sys.b[(2 + i, k)] = jinv[(i, k)];
        }
    }
    sys
}

/// The literal IMC structure of Fig. 3 as one block: `τ = Q v`, `v = r − y + ŷ`,
/// `ŷ = P~ τ`. With `ŷ = Cp xp` (no feedthrough in `P~`):
///
/// ```text
/// ẋq = Aq xq + Bq (r − y + Cp xp),   τ = Cq xq + Dq (r − y + Cp xp),   ẋp = Ap xp + Bp τ
/// ```
pub fn literal(nom: &Nominal, filters: [Filter; 2]) -> Lti {
    let q = q_block(nom, filters);
    let p = model_block(nom);
    let (nq, np) = (q.nx(), p.nx());
    let mut sys = Lti::zeros(nq + np, NW, NZ);
    // Rows of xq.
    sys.a.view_mut((0, 0), (nq, nq)).copy_from(&q.a);
    sys.a.view_mut((0, nq), (nq, np)).copy_from(&(&q.b * &p.c));
    // Rows of xp: Ap xp + Bp (Cq xq + Dq Cp xp + Dq (r − y)).
    sys.a.view_mut((nq, 0), (np, nq)).copy_from(&(&p.b * &q.c));
    sys.a
        .view_mut((nq, nq), (np, np))
        .copy_from(&(&p.a + &p.b * &q.d * &p.c));
    // Inputs: v gets +r and −y.
    sys.b.view_mut((0, 0), (nq, 2)).copy_from(&q.b);
    sys.b.view_mut((0, 2), (nq, 2)).copy_from(&(-&q.b));
    let pbd = &p.b * &q.d;
    sys.b.view_mut((nq, 0), (np, 2)).copy_from(&pbd);
    sys.b.view_mut((nq, 2), (np, 2)).copy_from(&(-&pbd));
    // Outputs: τ, then ŷ = Cp xp.
    sys.c.view_mut((0, 0), (2, nq)).copy_from(&q.c);
    sys.c.view_mut((0, nq), (2, np)).copy_from(&(&q.d * &p.c));
    sys.c.view_mut((2, nq), (2, np)).copy_from(&p.c);
    sys.d.view_mut((0, 0), (2, 2)).copy_from(&q.d);
    sys.d.view_mut((0, 2), (2, 2)).copy_from(&(-&q.d));
    sys
}
