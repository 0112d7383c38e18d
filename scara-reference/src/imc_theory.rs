//! Closed forms for the IMC loop of the paper (eqs 35-43) and the first-order theory of the
//! sampled loop's error, for the integration tests that check the packaged FMUs against the
//! paper (`integration-tests/tests/paper.rs`).
//!
//! Written from the paper and from the sampling-error theory of `controller-fmu/README.md`
//! ("How well it works"; derived in `controller-fmu/scara-controller/tests/closed_loop.rs`), independently of
//! the FMU crates (this crate links none of them):
//!
//! A sample-and-hold acts on smooth signals like a delay of `h/2` (to first order in `h`).
//! The error `e = r − θ` is sampled and held into the controller; the dynamic part of the
//! controller's output is held once more, its feedthrough `d = c(∞)` is not. Per joint (with
//! a perfect model the loop is `P C = diag(c_i)/s²`, `c_i/s² = f_i/(1 − f_i)`) the controller
//! acts as `c_eff ≈ c (1 − (s h/2)(2 − d/c))`. A relative loop change `α` on the reference
//! path and `β` on the feedback path moves the response by `δy ≈ f (α − f β) r`, so:
//!
//! - filtered reference (`T_r > 0`, smooth, `α = β = −(s h/2)(2 − d/c)`):
//!   `δy ≈ −(h/2)(1 − f)(2 − d/c) ẏ`, `ẏ` the velocity of the continuous response `f f_r r`;
//! - raw step at a communication point (`T_r = 0`; its hold is exact,
//!   `α = −(s h/2)(1 − d/c)`): `δy ≈ −(h/2)[(1 − d/c) − f (2 − d/c)] ẏ_F`, `ẏ_F` the velocity
//!   of eq. (42), `f r`.
//!
//! With `σ = λ s`: `1 − f = σ² g(σ)/(σ + 1)^n`, `g(σ) = ((σ + 1)^n − 1 − n σ)/σ²`, and
//! `d/c = δ g(σ)/(n σ + 1)` with `δ = n` for `n = 3` (`c` biproper) and 0 for `n ≥ 4`. Each
//! prediction is `−(h/2)(r/λ) ρ(τ)`, `τ = (t − t_s)/λ`, `ρ` the impulse response of a rational
//! function of `σ`, integrated here by RK4.

/// One joint's IMC loop and its reference step (perfect model, eqs 35-43).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImcLoop {
    /// IMC filter time constant `λ` (s).
    pub lambda: f64,
    /// IMC filter order `n` (≥ 3).
    pub n: usize,
    /// Reference filter time constant `T_r` (s); 0: no reference filter (eq. 42).
    pub tr: f64,
    /// Step time `t_s` (s), a communication point.
    pub t_step: f64,
    /// Step size `r` (rad), from 0.
    pub r: f64,
}

/// `k!` as a float.
pub fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

// Polynomials in σ, coefficients in ascending order.

/// The product of two polynomials.
pub fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

/// `a + kb · b`.
pub fn poly_add(a: &[f64], b: &[f64], kb: f64) -> Vec<f64> {
    (0..a.len().max(b.len()))
        .map(|i| a.get(i).copied().unwrap_or(0.0) + kb * b.get(i).copied().unwrap_or(0.0))
        .collect()
}

/// `(σ + 1)^n`.
pub fn binomial(n: usize) -> Vec<f64> {
    (0..n).fold(vec![1.0], |p, _| poly_mul(&p, &[1.0, 1.0]))
}

/// `g(σ) = ((σ + 1)^n − 1 − n σ)/σ²` and `δ = λ² c(∞)` (`n` if `c` is biproper, else 0).
pub fn g_delta(n: usize) -> (Vec<f64>, f64) {
    let g = binomial(n)[2..].to_vec();
    let delta = if g.len() == 2 { n as f64 } else { 0.0 };
    (g, delta)
}

/// The impulse response of `num(σ)/den(σ)` (strictly proper) at `τ = k dτ`, `k = 0..=count`,
/// by RK4 (steps of at most 0.002 in `τ`) on its controllable canonical form; `num`'s
/// trailing zero coefficients are ignored.
pub fn impulse(num: &[f64], den: &[f64], dtau: f64, count: usize) -> Vec<f64> {
    // Leading zero coefficients (e.g. from `T_r = 0`) do not count.
    let m = den
        .iter()
        .rposition(|&v| v != 0.0)
        .expect("zero denominator");
    let num = &num[..num.iter().rposition(|&v| v != 0.0).map_or(0, |i| i + 1)];
    assert!(num.len() <= m, "not strictly proper");
    let lead = den[m];
    let a: Vec<f64> = den.iter().map(|v| v / lead).collect();
    let c: Vec<f64> = (0..m)
        .map(|k| num.get(k).copied().unwrap_or(0.0) / lead)
        .collect();
    let deriv = |x: &[f64]| -> Vec<f64> {
        let mut d: Vec<f64> = x[1..].to_vec();
        d.push(-(0..m).map(|k| a[k] * x[k]).sum::<f64>());
        d
    };
    let out = |x: &[f64]| (0..m).map(|k| c[k] * x[k]).sum::<f64>();
    let axpy = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(x, k)| x + s * k).collect()
    };
    // The impulse puts the state at B = e_m.
    let mut x = vec![0.0; m];
    x[m - 1] = 1.0;
    let sub = (dtau / 0.002).ceil().max(1.0) as usize;
    let dt = dtau / sub as f64;
    let mut res = Vec::with_capacity(count + 1);
    res.push(out(&x));
    for _ in 0..count {
        for _ in 0..sub {
            let k1 = deriv(&x);
            let k2 = deriv(&axpy(&x, &k1, dt / 2.0));
            let k3 = deriv(&axpy(&x, &k2, dt / 2.0));
            let k4 = deriv(&axpy(&x, &k3, dt));
            for i in 0..m {
                x[i] += (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) * dt / 6.0;
            }
        }
        res.push(out(&x));
    }
    res
}

impl ImcLoop {
    /// Eq. (43) for the step: `r (1 − e^{−τ} Σ_{k<n} τ^k/k!)`, `τ = (t − t_s)/λ`, and its
    /// first two time derivatives (the continuous response with `T_r = n λ`).
    pub fn eq43(&self, t: f64) -> [f64; 3] {
        let (n, lambda, r) = (self.n, self.lambda, self.r);
        let tau = (t - self.t_step) / lambda;
        if tau <= 0.0 {
            return [0.0; 3];
        }
        let e = (-tau).exp();
        let sum: f64 = (0..n).map(|k| tau.powi(k as i32) / factorial(k)).sum();
        let v = tau.powi(n as i32 - 1) * e / factorial(n - 1);
        let a = e * tau.powi(n as i32 - 2) * (n as f64 - 1.0 - tau) / factorial(n - 1);
        [r * (1.0 - e * sum), r / lambda * v, r / lambda.powi(2) * a]
    }

    /// Eq. (42), `y = f r` without reference filter: eq. (43)'s step response plus `n λ`
    /// times its derivative (the numerator `n λ s + 1`).
    pub fn eq42(&self, t: f64) -> f64 {
        let [y, v, _] = self.eq43(t);
        y + self.n as f64 * self.lambda * v
    }

    /// The overshoot of eq. (42) as a fraction of the step: its derivative
    /// `e^{−τ} τ^{n−2}(n − τ)/(n − 1)!` vanishes at `τ = n`, so it is
    /// `e^{−n}(n^n/(n − 1)! − Σ_{k<n} n^k/k!)` (`5 e^{−3}` = 24.9 % for `n = 3`).
    pub fn eq42_overshoot(&self) -> f64 {
        let n = self.n;
        let nf = n as f64;
        (-nf).exp()
            * (nf.powi(n as i32) / factorial(n - 1)
                - (0..n)
                    .map(|k| nf.powi(k as i32) / factorial(k))
                    .sum::<f64>())
    }

    /// Index of the step in a record of step `h` from 0.
    fn step_index(&self, h: f64) -> usize {
        (self.t_step / h).round() as usize
    }

    /// The continuous response `r f f_r` (`T_r > 0`) or `r f` (`T_r = 0`) at `t_k = k h`,
    /// `k < samples`: the impulse response of `(nσ + 1)/((σ + 1)^n (T_r/λ σ + 1) σ)`.
    pub fn continuous_response(&self, h: f64, samples: usize) -> Vec<f64> {
        let (n, lambda) = (self.n, self.lambda);
        let den = poly_mul(
            &poly_mul(&binomial(n), &[1.0, self.tr / lambda]),
            &[0.0, 1.0],
        );
        let k0 = self.step_index(h);
        let y = impulse(
            &[1.0, n as f64],
            &den,
            h / lambda,
            samples.saturating_sub(k0),
        );
        let mut out = vec![0.0; k0];
        out.extend(y.iter().map(|v| self.r * v));
        out.truncate(samples);
        out
    }

    /// The first-order prediction of the sampled loop's error (sampled response minus the
    /// continuous one of [`ImcLoop::continuous_response`]) at `t_k = k h`, `k < samples`:
    /// `−(h/2)(r/λ) ρ((t_k − t_s)/λ)` (module documentation), 0 before the step.
    pub fn predicted_error(&self, h: f64, samples: usize) -> Vec<f64> {
        let (n, lambda) = (self.n, self.lambda);
        let (g, delta) = g_delta(n);
        let nsp1 = [1.0, n as f64]; // n σ + 1
        let two_minus_dc = poly_add(&[2.0, 2.0 * n as f64], &g, -delta); // (2 − d/c)(nσ + 1)
        let (num, den) = if self.tr == 0.0 {
            // [(1 − d/c) − f (2 − d/c)] f
            //   = [(nσ+1 − δg)(σ+1)^n − (nσ+1)(2(nσ+1) − δg)]/(σ+1)^{2n}
            let one_minus_dc = poly_add(&nsp1, &g, -delta);
            let num = poly_add(
                &poly_mul(&one_minus_dc, &binomial(n)),
                &poly_mul(&nsp1, &two_minus_dc),
                -1.0,
            );
            (num, binomial(2 * n))
        } else {
            // (1 − f)(2 − d/c) f f_r = σ² g (2(nσ+1) − δg) / ((σ+1)^{2n} (T_r/λ σ + 1))
            let num = poly_mul(&poly_mul(&[0.0, 0.0, 1.0], &g), &two_minus_dc);
            (num, poly_mul(&[1.0, self.tr / lambda], &binomial(2 * n)))
        };
        let k0 = self.step_index(h);
        let rho = impulse(&num, &den, h / lambda, samples.saturating_sub(k0));
        let mut e = vec![0.0; k0];
        e.extend(rho.iter().map(|v| -(h / 2.0) * (self.r / lambda) * v));
        e.truncate(samples);
        e
    }
}

/// The linearised robot of eq. (28) (`J θ̈ + F0 θ̇ = τ`) from the paper's parameters
/// (eqs 17-21, `I_i = 4/3 m_i l_i²`): `(J, F0)` as row-major 2×2 arrays.
pub fn linear_model(
    m: [f64; 2],
    l: [f64; 2],
    f: [f64; 2],
    h: [f64; 2],
) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let i1 = 4.0 / 3.0 * m[0] * l[0] * l[0];
    let i2 = 4.0 / 3.0 * m[1] * l[1] * l[1];
    let j11 = (m[0] + 4.0 * m[1]) * l[0] * l[0] + i1 + h[0];
    let j12 = 2.0 * m[1] * l[0] * l[1];
    let j22 = m[1] * l[1] * l[1] + i2 + h[1];
    (
        [[j11, j12], [j12, j22]],
        [[f[0] + f[1], -f[1]], [-f[1], f[1]]],
    )
}

/// Table 2 of the paper: `(m, l, f, h)`.
pub const TABLE_2: ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) = (
    [0.080, 0.064],
    [0.070, 0.056],
    [0.002, 0.002],
    [0.0025, 0.0025],
);

/// The inverse of a 2×2 matrix.
pub fn inverse2(a: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

/// `a b` for 2×2 matrices.
pub fn mul2(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j]))
}

/// `a v`.
pub fn mul2v(a: [[f64; 2]; 2], v: [f64; 2]) -> [f64; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

/// The linear plant `J θ̈ + F0 θ̇ = τ` driven by torques held over each step of `h`
/// (`tau[k]` over `[k h, (k + 1) h]`), from rest at 0: the angles at `t_k = k h`,
/// `k = 0..=tau.len()`, by RK4 with `sub` sub-steps per step. The internal model `P~` of
/// the literal IMC structure is this system.
pub fn linear_plant_response(
    j: [[f64; 2]; 2],
    f0: [[f64; 2]; 2],
    tau: &[[f64; 2]],
    h: f64,
    sub: usize,
) -> Vec<[f64; 2]> {
    let jinv = inverse2(j);
    let k = mul2(jinv, f0);
    let dt = h / sub as f64;
    let (mut th, mut om) = ([0.0; 2], [0.0_f64; 2]);
    let mut out = Vec::with_capacity(tau.len() + 1);
    out.push(th);
    for &t in tau {
        let b = mul2v(jinv, t);
        let acc = |om: [f64; 2]| {
            let ko = mul2v(k, om);
            [b[0] - ko[0], b[1] - ko[1]]
        };
        let add = |x: [f64; 2], y: [f64; 2], s: f64| [x[0] + s * y[0], x[1] + s * y[1]];
        for _ in 0..sub {
            let (k1t, k1o) = (om, acc(om));
            let (k2t, k2o) = (add(om, k1o, dt / 2.0), acc(add(om, k1o, dt / 2.0)));
            let (k3t, k3o) = (add(om, k2o, dt / 2.0), acc(add(om, k2o, dt / 2.0)));
            let (k4t, k4o) = (add(om, k3o, dt), acc(add(om, k3o, dt)));
            for i in 0..2 {
                th[i] += (k1t[i] + 2.0 * k2t[i] + 2.0 * k3t[i] + k4t[i]) * dt / 6.0;
                om[i] += (k1o[i] + 2.0 * k2o[i] + 2.0 * k3o[i] + k4o[i]) * dt / 6.0;
            }
        }
        out.push(th);
    }
    out
}

/// The response of `num(σ)/den(σ)` (strictly proper, `σ = λ s`) to the input `u` sampled at
/// `t_k = k dt` from rest, by RK4 on its controllable canonical form with `u` interpolated
/// linearly between samples: the output at every sample.
pub fn lsim(num: &[f64], den: &[f64], lambda: f64, dt: f64, u: &[f64]) -> Vec<f64> {
    let m = den
        .iter()
        .rposition(|&v| v != 0.0)
        .expect("zero denominator");
    let num = &num[..num.iter().rposition(|&v| v != 0.0).map_or(0, |i| i + 1)];
    assert!(num.len() <= m, "not strictly proper");
    let lead = den[m];
    let a: Vec<f64> = den.iter().map(|v| v / lead).collect();
    let c: Vec<f64> = (0..m)
        .map(|k| num.get(k).copied().unwrap_or(0.0) / lead)
        .collect();
    // dx/dτ = A x + e_m u.
    let deriv = |x: &[f64], u: f64| -> Vec<f64> {
        let mut d: Vec<f64> = x[1..].to_vec();
        d.push(u - (0..m).map(|k| a[k] * x[k]).sum::<f64>());
        d
    };
    let out = |x: &[f64]| (0..m).map(|k| c[k] * x[k]).sum::<f64>();
    let axpy = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(x, k)| x + s * k).collect()
    };
    let dtau = dt / lambda;
    let mut x = vec![0.0; m];
    let mut res = Vec::with_capacity(u.len());
    res.push(out(&x));
    for w in u.windows(2) {
        let (u0, u1) = (w[0], w[1]);
        let um = 0.5 * (u0 + u1);
        let k1 = deriv(&x, u0);
        let k2 = deriv(&axpy(&x, &k1, dtau / 2.0), um);
        let k3 = deriv(&axpy(&x, &k2, dtau / 2.0), um);
        let k4 = deriv(&axpy(&x, &k3, dtau), u1);
        for i in 0..m {
            x[i] += (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) * dtau / 6.0;
        }
        res.push(out(&x));
    }
    res
}

/// What the nonlinear plant (eq. 16, `J0'(θ) θ̈ + D0'(θ) θ̇² + F0 θ̇ = T`, inertia
/// `j_plant`) adds to the controller's linearised model (eq. 28, `J θ̈ + F0 θ̇ = T`, inertia
/// `j_model`, same friction) as an input torque: `J θ̈ + F0 θ̇ = T + d` with
/// `d = (J − J0'(θ)) θ̈ − D0'(θ) θ̇²`, `J0' = [[J11', J12' cos δ], [J12' cos δ, J22']]`,
/// `D0' = [[0, −J12' sin δ], [J12' sin δ, 0]]`, `δ = θ2 − θ1`. Zero along parallel links
/// when the plant is the model.
pub fn model_error_torque(
    j_model: [[f64; 2]; 2],
    j_plant: [[f64; 2]; 2],
    theta: [f64; 2],
    omega: [f64; 2],
    alpha: [f64; 2],
) -> [f64; 2] {
    let (s, c) = (theta[1] - theta[0]).sin_cos();
    let j12 = j_plant[0][1];
    let j0 = [[j_plant[0][0], j12 * c], [j12 * c, j_plant[1][1]]];
    let d0w = [
        -j12 * s * omega[1] * omega[1],
        j12 * s * omega[0] * omega[0],
    ];
    std::array::from_fn(|i| {
        (j_model[i][0] - j0[i][0]) * alpha[0] + (j_model[i][1] - j0[i][1]) * alpha[1] - d0w[i]
    })
}

impl ImcLoop {
    /// The continuous IMC loop's response to an input torque disturbance `d` (sampled at
    /// `t_k = k dt`, both joints with this loop's `λ`, `n`), perfect linear model `(J, F0)`:
    /// `δθ = (I − F) P~ d = diag((1 − f)/s²) a`, `a = s² P~ d` the acceleration of the open
    /// plant driven by `d` (`J v̇ + F0 v = d`, `a = v̇`), and
    /// `(1 − f)/s² = λ² g(λ s)/(λ s + 1)^n` (sensitivity `1 − f` of the loop `P C = c/s²`).
    pub fn disturbance_response(
        &self,
        j: [[f64; 2]; 2],
        f0: [[f64; 2]; 2],
        dt: f64,
        d: &[[f64; 2]],
    ) -> Vec<[f64; 2]> {
        let jinv = inverse2(j);
        let accel = |v: [f64; 2], d: [f64; 2]| {
            let fv = mul2v(f0, v);
            mul2v(jinv, [d[0] - fv[0], d[1] - fv[1]])
        };
        let mut v = [0.0; 2];
        let mut a = Vec::with_capacity(d.len());
        for k in 0..d.len() {
            a.push(accel(v, d[k]));
            if k + 1 < d.len() {
                // RK4 with d interpolated linearly.
                let (d0, d1) = (d[k], d[k + 1]);
                let dm = [0.5 * (d0[0] + d1[0]), 0.5 * (d0[1] + d1[1])];
                let add = |x: [f64; 2], y: [f64; 2], s: f64| [x[0] + s * y[0], x[1] + s * y[1]];
                let k1 = accel(v, d0);
                let k2 = accel(add(v, k1, dt / 2.0), dm);
                let k3 = accel(add(v, k2, dt / 2.0), dm);
                let k4 = accel(add(v, k3, dt), d1);
                for i in 0..2 {
                    v[i] += (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) * dt / 6.0;
                }
            }
        }
        let (g, _) = g_delta(self.n);
        let den = binomial(self.n);
        let l2 = self.lambda * self.lambda;
        let out: [Vec<f64>; 2] = std::array::from_fn(|i| {
            let ai: Vec<f64> = a.iter().map(|a| a[i]).collect();
            lsim(&g, &den, self.lambda, dt, &ai)
        });
        (0..d.len())
            .map(|k| [l2 * out[0][k], l2 * out[1][k]])
            .collect()
    }

    /// The first-order effect of the plant's nonlinearity (and of a plant inertia `j_plant`
    /// other than the model's `j`) on the paper's scenario: the torque
    /// [`model_error_torque`] along the continuous response of joint 1 (this loop's step,
    /// [`ImcLoop::continuous_response`]) with joint 2 at rest at 0, fed to
    /// [`ImcLoop::disturbance_response`]. Sampled at `t_k = k dt`, `k < samples`; derivatives
    /// by central differences (use `dt` ≲ 1e-5 s).
    pub fn nonlinear_deviation(
        &self,
        j: [[f64; 2]; 2],
        j_plant: [[f64; 2]; 2],
        f0: [[f64; 2]; 2],
        dt: f64,
        samples: usize,
    ) -> Vec<[f64; 2]> {
        let y = self.continuous_response(dt, samples + 1);
        let d: Vec<[f64; 2]> = (0..samples)
            .map(|k| {
                if k == 0 {
                    return [0.0; 2];
                }
                let w = (y[k + 1] - y[k - 1]) / (2.0 * dt);
                let al = (y[k + 1] - 2.0 * y[k] + y[k - 1]) / (dt * dt);
                model_error_torque(j, j_plant, [y[k], 0.0], [w, 0.0], [al, 0.0])
            })
            .collect();
        self.disturbance_response(j, f0, dt, &d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `1/(σ + 1)^n` has the impulse response `τ^{n−1} e^{−τ}/(n − 1)!`.
    #[test]
    fn impulse_reproduces_the_binomial_lag() {
        for n in [3, 4, 6] {
            let dtau = 0.1;
            let rho = impulse(&[1.0], &binomial(n), dtau, 300);
            for (k, r) in rho.iter().enumerate() {
                let tau = k as f64 * dtau;
                let want = tau.powi(n as i32 - 1) * (-tau).exp() / factorial(n - 1);
                assert!(
                    (r - want).abs() <= 1e-10,
                    "n = {n}, τ = {tau}: {r} vs {want}"
                );
            }
        }
    }

    /// With `T_r = n λ` the continuous response is eq. (43), and eq. (42)'s peak is its
    /// closed-form overshoot.
    #[test]
    fn continuous_responses_match_the_closed_forms() {
        let lp = ImcLoop {
            lambda: 0.01,
            n: 3,
            tr: 0.03,
            t_step: 0.1,
            r: 0.5,
        };
        let h = 1e-3;
        let y = lp.continuous_response(h, 501);
        for (k, v) in y.iter().enumerate() {
            let want = lp.eq43(k as f64 * h)[0];
            assert!((v - want).abs() <= 1e-10, "k = {k}: {v} vs {want}");
        }
        let peak = (0..=100_000)
            .map(|i| lp.eq42(0.1 + i as f64 * 1e-6))
            .fold(0.0, f64::max);
        let os = lp.eq42_overshoot();
        assert!((peak / lp.r - 1.0 - os).abs() <= 1e-9, "{peak} vs {os}");
        assert!((os - 5.0 * (-3.0_f64).exp()).abs() <= 1e-15);
        let raw = ImcLoop { tr: 0.0, ..lp }.continuous_response(h, 501);
        for (k, v) in raw.iter().enumerate() {
            let want = lp.eq42(k as f64 * h);
            assert!((v - want).abs() <= 1e-10, "k = {k}: {v} vs {want}");
        }
    }

    /// A constant torque from rest: `θ̇ = (I − e^{−K t}) F0⁻¹ τ`, `K = J⁻¹ F0`; for a scalar
    /// plant `j θ̈ + f θ̇ = τ` that is `θ = (τ/f)(t − (j/f)(1 − e^{−f t/j}))`.
    #[test]
    fn linear_plant_matches_a_decoupled_closed_form() {
        let (j, f) = (0.004, 0.003);
        let jm = [[j, 0.0], [0.0, 2.0 * j]];
        let fm = [[f, 0.0], [0.0, f]];
        let h = 1e-3;
        let tau = vec![[0.01, -0.02]; 2000];
        let th = linear_plant_response(jm, fm, &tau, h, 2);
        for (k, v) in th.iter().enumerate() {
            let t = k as f64 * h;
            for (i, (ji, ti)) in [(j, 0.01), (2.0 * j, -0.02)].into_iter().enumerate() {
                let want = ti / f * (t - ji / f * (1.0 - (-f * t / ji).exp()));
                assert!((v[i] - want).abs() <= 1e-10, "t = {t}: {} vs {want}", v[i]);
            }
        }
    }
}
