//! Linear time-invariant blocks and their exact sampled-data discretisation.
//!
//! The controller is one continuous state-space block
//!
//! ```text
//! ẋ = A x + B w,   z = C x + D w,   w = [r1, r2, y1, y2],   z = [τ1, τ2, ŷ1, ŷ2]
//! ```
//!
//! (`r` the reference seen by the feedback law, `y` the measured angles, `τ` the torques,
//! `ŷ` the internal model's output). Over a communication step the inputs `w` are held, so
//! the exact discretisation (zero-order hold) is
//!
//! ```text
//! x(t+h) = Φ x(t) + Γ w(t),   Φ = e^{A h},   Γ = ∫₀ʰ e^{A s} ds B,
//! exp([[A, B], [0, 0]] h) = [[Φ, Γ], [0, I]]
//! ```
//!
//! which needs no inverse of `A` and so covers the integrators (singular `A`) of the IMC
//! controller and of the internal model. The block is discretised as a whole: discretising
//! its parts one by one would break the exact inverse relation between `Q` and the model.
//!
//! [`Block`] and [`Discrete`] are padded to the largest size [`NX`]. Per communication step the
//! model uses their specialisations to the active state dimension, [`ActiveOutput`] and
//! [`ActiveStep`]: plain arrays of the active size `N` (a const generic, one variant per size
//! a controller block has), built once per block and per step size, whose products have the
//! bits of the padded ones.

use nalgebra::{DMatrix, SMatrix, SVector};
use scara_robot::flush_subnormal;

/// Largest state dimension of a controller block (literal IMC with `n1 = n2 = 6`: 6 + 6 + 4).
pub const NX: usize = 16;
/// Block inputs `[r1, r2, y1, y2]`.
pub const NW: usize = 4;
/// Block outputs `[τ1, τ2, ŷ1, ŷ2]`.
pub const NZ: usize = 4;
const NA: usize = NX + NW;

/// Largest `‖[A, B]‖₁ · h` the discretisation accepts. The matrix exponential scales `A h`
/// down by `2^s` with `s ≈ log2 ‖A h‖` and squares back; its estimate uses powers of `A h` up
/// to the 13th, which stay finite below about 1e23. 1e14 (47 squarings) keeps a wide margin;
/// with the default parameters (‖A‖ about 1e3) it allows steps up to about 1e11 s.
pub const MAX_SCALED_NORM: f64 = 1e14;

/// A continuous state-space system of any size (built at initialization; may allocate).
#[derive(Debug, Clone, PartialEq)]
pub struct Lti {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

impl Lti {
    /// A system with `nx` states, `nw` inputs and `nz` outputs, all matrices zero.
    pub fn zeros(nx: usize, nw: usize, nz: usize) -> Lti {
        Lti {
            a: DMatrix::zeros(nx, nx),
            b: DMatrix::zeros(nx, nw),
            c: DMatrix::zeros(nz, nx),
            d: DMatrix::zeros(nz, nw),
        }
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        self.a.nrows()
    }
}

/// A controller block padded to the fixed maximal size [`NX`]: unused states have zero rows
/// and columns, so they stay at zero and do not affect the outputs. Fixed-size matrices keep
/// every per-step operation free of heap allocation. The per-step products ([`Block::output`],
/// [`Discrete::step`]) only visit the `nx` active states, with the same bits as the full
/// products.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The active state dimension (`≤ NX`): states `nx..NX` are padding.
    pub nx: usize,
    pub a: SMatrix<f64, NX, NX>,
    pub b: SMatrix<f64, NX, NW>,
    pub c: SMatrix<f64, NZ, NX>,
    pub d: SMatrix<f64, NZ, NW>,
    /// What the padded columns of `C` add to `C x` (signed zeros, see [`padding_zeros`]).
    c_pad: SVector<f64, NZ>,
}

/// The zero-order-hold discretisation of a [`Block`] for one step size.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    /// The step size `h` (s) this is for.
    pub h: f64,
    /// `Φ = e^{A h}`.
    pub phi: SMatrix<f64, NX, NX>,
    /// `Γ = ∫₀ʰ e^{A s} ds B`.
    pub gamma: SMatrix<f64, NX, NW>,
    /// The block's active state dimension.
    nx: usize,
    /// What the padded columns of `Φ` add to `Φ x` (signed zeros, see [`padding_zeros`]).
    phi_pad: SVector<f64, NX>,
}

/// `y_i = Σ_{j < x.len()} a_ij x_j` for the rows `i < rows`, summed over `j` in increasing
/// order starting from `a_i0 x_0`: the order of nalgebra's `a * x` (column by column), so the
/// result has the same bits as the full product restricted to these rows and columns. Rows
/// `rows..R` are left at `−0`.
///
/// The per-step products use it on the leading `nx` states only. The padded states are
/// exactly `+0` (they start at 0 and `Φ` keeps them there: its padded rows are those of the
/// identity, `Γ`'s are zero), so each padded column adds a signed zero `a_ij · (+0)` to the
/// full product. Adding those zeros back ([`padding_zeros`], one add per row) keeps even the
/// sign of a zero result, and thus every bit, of the full `NX`-state product.
fn mat_vec<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    x: &[f64],
    rows: usize,
) -> SVector<f64, R> {
    // −0 is the neutral element of `+` (`−0 + v = v` for every v, +0 included).
    let mut y = SVector::<f64, R>::repeat(-0.0);
    let y_rows = &mut y.as_mut_slice()[..rows];
    for (col, &xj) in a.as_slice().chunks_exact(R).zip(x) {
        for (yi, &aij) in y_rows.iter_mut().zip(&col[..rows]) {
            *yi += aij * xj;
        }
    }
    y
}

/// Per row of `a`, the sum of `a_ij · (+0)` over the padded columns `j ≥ cols`: the signed
/// zero those columns add to `a x` when the padded states are `+0` (`−0`, neutral, if none).
fn padding_zeros<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    cols: usize,
) -> SVector<f64, R> {
    SVector::from_fn(|i, _| (cols..C).fold(-0.0, |acc, j| acc + a[(i, j)] * 0.0))
}

impl Block {
    /// Pads `lti` (with [`NW`] inputs and [`NZ`] outputs) to the fixed size; `Err` if it has
    /// more than [`NX`] states or other input/output counts.
    pub fn from_lti(lti: &Lti) -> Result<Block, String> {
        let nx = lti.nx();
        if nx > NX || lti.b.ncols() != NW || lti.c.nrows() != NZ {
            return Err(format!(
                "controller block of size {nx}x{}x{} does not fit {NX}x{NW}x{NZ}",
                lti.b.ncols(),
                lti.c.nrows()
            ));
        }
        let mut blk = Block {
            nx,
            a: SMatrix::zeros(),
            b: SMatrix::zeros(),
            c: SMatrix::zeros(),
            d: SMatrix::zeros(),
            c_pad: SVector::zeros(),
        };
        blk.a.view_mut((0, 0), (nx, nx)).copy_from(&lti.a);
        blk.b.view_mut((0, 0), (nx, NW)).copy_from(&lti.b);
        blk.c.view_mut((0, 0), (NZ, nx)).copy_from(&lti.c);
        blk.d.copy_from(&lti.d);
        blk.c_pad = padding_zeros(&blk.c, nx);
        Ok(blk)
    }

    /// The exact discretisation for inputs held over a step of `h` seconds (`h > 0`), or
    /// `Err` with a message if `‖[A, B]‖₁ h` exceeds [`MAX_SCALED_NORM`]: the matrix
    /// exponential's scaling-and-squaring would overflow (and nalgebra's would not return).
    pub fn discretize(&self, h: f64) -> Result<Discrete, String> {
        let norm = (0..NX)
            .map(|j| self.a.column(j).abs().sum())
            .chain((0..NW).map(|j| self.b.column(j).abs().sum()))
            .fold(0.0_f64, f64::max);
        let scaled = norm * h;
        if !(scaled.is_finite() && scaled <= MAX_SCALED_NORM) {
            return Err(format!(
                "communicationStepSize = {h:?} is too long for the controller's dynamics \
                 (‖A‖·h = {scaled:?} > {MAX_SCALED_NORM:e}); use steps shorter than {:?} s",
                MAX_SCALED_NORM / norm
            ));
        }
        let mut m = SMatrix::<f64, NA, NA>::zeros();
        m.view_mut((0, 0), (NX, NX)).copy_from(&(self.a * h));
        m.view_mut((0, NX), (NX, NW)).copy_from(&(self.b * h));
        let e = m.exp();
        let phi = e.fixed_view::<NX, NX>(0, 0).into_owned();
        let d = Discrete {
            h,
            phi,
            gamma: e.fixed_view::<NX, NW>(0, NX).into_owned(),
            nx: self.nx,
            phi_pad: padding_zeros(&phi, self.nx),
        };
        // The zero rows and columns of `[A, B]` stay exactly zero through the exponential
        // (Padé approximant and squaring), which `Discrete::step` relies on; also tested in
        // `tests/control.rs`.
        debug_assert!((self.nx..NX).all(|r| {
            (0..NX).all(|c| d.phi[(r, c)] == if r == c { 1.0 } else { 0.0 })
                && (0..NW).all(|c| d.gamma[(r, c)] == 0.0)
        }));
        if d.phi.iter().chain(d.gamma.iter()).all(|v| v.is_finite()) {
            Ok(d)
        } else {
            Err(format!(
                "the controller's discretisation for h = {h:?} is not finite"
            ))
        }
    }

    /// The outputs `z = C x + D w` (`x` with its padded states at 0), as `4 nx + 16`
    /// multiply-adds.
    pub fn output(&self, x: &SVector<f64, NX>, w: &SVector<f64, NW>) -> SVector<f64, NZ> {
        let cx = mat_vec(&self.c, &x.as_slice()[..self.nx], NZ);
        let dw = mat_vec(&self.d, w.as_slice(), NZ);
        SVector::from_fn(|i, _| (cx[i] + self.c_pad[i]) + dw[i])
    }
}

impl Discrete {
    /// The state one step later, `Φ x + Γ w` (`x` with its padded states at 0, which stay
    /// so), as `nx² + 4 nx` multiply-adds, each state flushed of subnormal numbers
    /// ([`flush_subnormal`]: a zero of its sign below `f64::MIN_POSITIVE`).
    pub fn step(&self, x: &SVector<f64, NX>, w: &SVector<f64, NW>) -> SVector<f64, NX> {
        let n = self.nx;
        let phi_x = mat_vec(&self.phi, &x.as_slice()[..n], n);
        let gamma_w = mat_vec(&self.gamma, w.as_slice(), n);
        let mut next = *x;
        for i in 0..n {
            // Flushed of subnormal numbers (a state decaying towards zero: see
            // `scara_robot::flush_subnormal`; the effect is below 2.3e-308).
            next[i] = flush_subnormal((phi_x[i] + self.phi_pad[i]) + gamma_w[i]);
        }
        next
    }
}

/// `y_i = Σ_{j < C} a_ij x_j` for `a` given by its columns (`cols[j][i] = a_ij`), summed over
/// `j` in increasing order from `−0` like [`mat_vec`] (the order of nalgebra's `a * x`). `x`
/// may be longer than `C` (a padded state): its first `C` entries are used. All sizes are
/// compile-time constants, so the loops unroll without bounds checks.
#[inline(always)]
fn mat_vec_fixed<const R: usize, const C: usize, const L: usize>(
    cols: &[[f64; R]; C],
    x: &[f64; L],
) -> [f64; R] {
    let mut y = [-0.0; R];
    for (col, &xj) in cols.iter().zip(x) {
        for (yi, &aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
    y
}

/// The columns `0..C` of the leading `R` rows of `a`, as arrays (`out[j][i] = a_ij`).
fn columns<const R: usize, const C: usize, const R0: usize, const C0: usize>(
    a: &SMatrix<f64, R0, C0>,
) -> [[f64; R]; C] {
    std::array::from_fn(|j| std::array::from_fn(|i| a[(i, j)]))
}

/// The outputs `z = C x + D w` of a [`Block`] with `N` active states: `C` (`NZ×N`) and `D`
/// (`NZ×NW`) as arrays of columns.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputN<const N: usize> {
    /// The columns of `C` (N·m or rad per unit of state).
    c: [[f64; NZ]; N],
    /// The columns of `D` (N·m or rad per rad of input).
    d: [[f64; NZ]; NW],
    /// [`Block`]'s signed zeros of the padded columns of `C` (see [`padding_zeros`]).
    c_pad: [f64; NZ],
}

impl<const N: usize> OutputN<N> {
    /// `N` fits the padded block (checked at compile time for every `N` used).
    const FITS: () = assert!(N <= NX);

    fn new(b: &Block) -> OutputN<N> {
        let () = Self::FITS;
        debug_assert_eq!(b.nx, N);
        OutputN {
            c: columns(&b.c),
            d: columns(&b.d),
            c_pad: b.c_pad.into(),
        }
    }

    /// [`Block::output`]: `z_i = ((Σ_j C_ij x_j) + c_pad_i) + Σ_k D_ik w_k`, each sum in
    /// increasing index order from `−0`, with the same bits.
    #[inline(always)]
    fn output(&self, x: &SVector<f64, NX>, w: &SVector<f64, NW>) -> SVector<f64, NZ> {
        let cx = mat_vec_fixed(&self.c, &x.data.0[0]);
        let dw = mat_vec_fixed(&self.d, &w.data.0[0]);
        let mut z = [0.0; NZ];
        for i in 0..NZ {
            z[i] = if N < NX {
                (cx[i] + self.c_pad[i]) + dw[i]
            } else {
                // No padded columns: `c_pad_i = −0`, and `v + (−0) = v` for every `v`.
                cx[i] + dw[i]
            };
        }
        z.into()
    }

    /// The rows `O..O + 2` of [`OutputN::output`] (`O = 0`: the torques `τ`, `O = 2`: the
    /// model output `ŷ`), each with the same sums in the same order, so the same bits.
    /// `w` comes by value: inlined, it stays in registers (see [`ActiveOutput::tau`]).
    #[inline(always)]
    fn rows<const O: usize>(&self, x: &SVector<f64, NX>, w: [f64; NW]) -> [f64; 2] {
        let mut cx = [-0.0; 2];
        for (col, &xj) in self.c.iter().zip(&x.data.0[0]) {
            for (r, yr) in cx.iter_mut().enumerate() {
                *yr += col[O + r] * xj;
            }
        }
        let mut dw = [-0.0; 2];
        for (col, wk) in self.d.iter().zip(w) {
            for (r, yr) in dw.iter_mut().enumerate() {
                *yr += col[O + r] * wk;
            }
        }
        std::array::from_fn(|r| {
            if N < NX {
                (cx[r] + self.c_pad[O + r]) + dw[r]
            } else {
                cx[r] + dw[r]
            }
        })
    }
}

/// The step `x⁺ = Φ x + Γ w` of a [`Discrete`] with `N` active states: `Φ` (`N×N`) and `Γ`
/// (`N×NW`) as arrays of columns.
#[derive(Debug, Clone, PartialEq)]
pub struct StepN<const N: usize> {
    /// The columns of `Φ = e^{A h}` (1).
    phi: [[f64; N]; N],
    /// The columns of `Γ = ∫₀ʰ e^{A s} ds B`.
    gamma: [[f64; N]; NW],
    /// [`Discrete`]'s signed zeros of the padded columns of `Φ` (see [`padding_zeros`]).
    phi_pad: [f64; N],
}

impl<const N: usize> StepN<N> {
    /// `N` fits the padded block (checked at compile time for every `N` used).
    const FITS: () = assert!(N <= NX);

    fn new(d: &Discrete) -> StepN<N> {
        let () = Self::FITS;
        debug_assert_eq!(d.nx, N);
        StepN {
            phi: columns(&d.phi),
            gamma: columns(&d.gamma),
            phi_pad: std::array::from_fn(|i| d.phi_pad[i]),
        }
    }

    /// [`Discrete::step`]: `x⁺_i = ((Σ_j Φ_ij x_j) + phi_pad_i) + Σ_k Γ_ik w_k` for the `N`
    /// active states, each sum in increasing index order from `−0`, with the same bits; the
    /// padded states are copied. `None` if an active state is not finite.
    #[inline(always)]
    fn step(&self, x: &SVector<f64, NX>, w: &SVector<f64, NW>) -> Option<SVector<f64, NX>> {
        let mut next = *x;
        self.step_in_place(&mut next, w.data.0[0], true)
            .then_some(next)
    }

    /// [`StepN::step`] in place: whether `x⁺` is finite; if it is and `write`, `x⁺` replaces
    /// the `N` active states of `x` (the padded ones are left as they are, `+0`).
    /// `w` by value (see [`ActiveStep::step_in_place`]).
    #[inline(always)]
    fn step_in_place(&self, x: &mut SVector<f64, NX>, w: [f64; NW], write: bool) -> bool {
        let phi_x = mat_vec_fixed(&self.phi, &x.data.0[0]);
        let gamma_w = mat_vec_fixed(&self.gamma, &w);
        let next: [f64; N] = std::array::from_fn(|i| {
            // Flushed of subnormal numbers, as [`Discrete::step`].
            flush_subnormal(if N < NX {
                (phi_x[i] + self.phi_pad[i]) + gamma_w[i]
            } else {
                // No padded columns: `phi_pad_i = −0`, and `v + (−0) = v` for every `v`.
                phi_x[i] + gamma_w[i]
            })
        });
        let finite = next.iter().all(|v| v.is_finite());
        if finite && write {
            x.data.0[0][..N].copy_from_slice(&next);
        }
        finite
    }
}

/// [`Block::output`] of the padded block for [`ActiveOutput::tau`] and
/// [`ActiveOutput::model_output`], out of line with the inputs as scalars in registers: the
/// vector it needs in memory is then built here, not by every caller on the straight path
/// of the specialised variants (stores that only this rare case would read).
#[cold]
#[inline(never)]
fn padded_output(
    b: &Block,
    x: &SVector<f64, NX>,
    w0: f64,
    w1: f64,
    w2: f64,
    w3: f64,
) -> SVector<f64, NZ> {
    b.output(x, &SVector::from([w0, w1, w2, w3]))
}

/// Defines [`ActiveOutput`] and [`ActiveStep`] with one variant per listed state dimension.
macro_rules! active_sizes {
    ($($variant:ident = $n:literal),* $(,)?) => {
        /// [`Block::output`] specialised to the block's active state dimension (see
        /// [`Block::active`]): one variant per dimension a controller block has, the others
        /// (only built by hand, never by the controller) through the padded block.
        #[derive(Debug, Clone, PartialEq)]
        pub enum ActiveOutput {
            $(
                #[doc = concat!("`", stringify!($n), "` active states.")]
                $variant(OutputN<$n>),
            )*
            /// Any other dimension: the padded block.
            Padded(Box<Block>),
        }

        /// [`Discrete::step`] specialised to the block's active state dimension (see
        /// [`Discrete::active`]): one variant per dimension a controller block has, the
        /// others (only built by hand, never by the controller) through the padded matrices.
        // The variants' sizes grow with the dimension; boxing them would add an indirection
        // per step, and the model holds only one per cached step size.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone, PartialEq)]
        pub enum ActiveStep {
            $(
                #[doc = concat!("`", stringify!($n), "` active states.")]
                $variant(StepN<$n>),
            )*
            /// Any other dimension: the padded matrices.
            Padded(Box<Discrete>),
        }

        impl Block {
            /// This block's outputs specialised to its active state dimension (built once).
            pub fn active(&self) -> ActiveOutput {
                match self.nx {
                    $($n => ActiveOutput::$variant(OutputN::new(self)),)*
                    _ => ActiveOutput::Padded(Box::new(self.clone())),
                }
            }
        }

        impl Discrete {
            /// This discretisation's step specialised to the block's active state dimension
            /// (built once per step size).
            pub fn active(&self) -> ActiveStep {
                match self.nx {
                    $($n => ActiveStep::$variant(StepN::new(self)),)*
                    _ => ActiveStep::Padded(Box::new(self.clone())),
                }
            }
        }

        impl ActiveOutput {
            /// The outputs `z = C x + D w` (`x` with its padded states at 0), bit for bit
            /// those of [`Block::output`]: `4 N + 16` multiply-adds.
            #[inline]
            pub fn output(&self, x: &SVector<f64, NX>, w: &SVector<f64, NW>) -> SVector<f64, NZ> {
                match self {
                    $(ActiveOutput::$variant(o) => o.output(x, w),)*
                    ActiveOutput::Padded(b) => b.output(x, w),
                }
            }
        }

        impl ActiveOutput {
            /// The torques `[τ1, τ2]`, rows 0 and 1 of [`ActiveOutput::output`], bit for bit.
            /// The input `w` comes by value, not as a vector in memory: a caller that has just
            /// computed it keeps it in registers, where a copy stored and read back at once
            /// (with loads wider than its stores) stalls on store forwarding.
            #[inline]
            pub fn tau(&self, x: &SVector<f64, NX>, w: [f64; NW]) -> [f64; 2] {
                match self {
                    $(ActiveOutput::$variant(o) => o.rows::<0>(x, w),)*
                    ActiveOutput::Padded(b) => {
                        let z = padded_output(b, x, w[0], w[1], w[2], w[3]);
                        [z[0], z[1]]
                    }
                }
            }

            /// The model output `[ŷ1, ŷ2]`, rows 2 and 3 of [`ActiveOutput::output`], bit for
            /// bit.
            /// `w` by value, as for [`ActiveOutput::tau`].
            #[inline]
            pub fn model_output(&self, x: &SVector<f64, NX>, w: [f64; NW]) -> [f64; 2] {
                match self {
                    $(ActiveOutput::$variant(o) => o.rows::<2>(x, w),)*
                    ActiveOutput::Padded(b) => {
                        let z = padded_output(b, x, w[0], w[1], w[2], w[3]);
                        [z[2], z[3]]
                    }
                }
            }
        }

        impl ActiveStep {
            /// [`ActiveStep::step`] in place, without copying the padded states: whether
            /// `x⁺` is finite; if it is and `write`, `x` becomes `x⁺` (bit for bit that of
            /// [`ActiveStep::step`]). Otherwise `x` is left unchanged.
            ///
            /// The inputs reach the arithmetic as four scalars, loaded one by one at the call
            /// (8-byte loads) and passed in registers: `w` is typically stored in parts just
            /// before (the cached communication point), and the column-by-column product
            /// would otherwise read it back with 16-byte loads that straddle those stores,
            /// which the CPU cannot forward from its store buffer (a stall of every step).
            #[inline]
            pub fn step_in_place(
                &self,
                x: &mut SVector<f64, NX>,
                w: &SVector<f64, NW>,
                write: bool,
            ) -> bool {
                self.step_in_place_values(x, w[0], w[1], w[2], w[3], write)
            }

            /// [`ActiveStep::step_in_place`] on the inputs as four scalars (out of line: they
            /// come in registers; an array would be passed through memory).
            #[inline(never)]
            #[allow(clippy::too_many_arguments, reason = "the inputs one by one, in registers")]
            fn step_in_place_values(
                &self,
                x: &mut SVector<f64, NX>,
                w0: f64,
                w1: f64,
                w2: f64,
                w3: f64,
                write: bool,
            ) -> bool {
                let w = [w0, w1, w2, w3];
                match self {
                    $(ActiveStep::$variant(s) => s.step_in_place(x, w, write),)*
                    ActiveStep::Padded(d) => {
                        let w = SVector::from(w);
                        let next = d.step(x, &w);
                        let finite = next.iter().all(|v| v.is_finite());
                        if finite && write {
                            *x = next;
                        }
                        finite
                    }
                }
            }

            /// The state one step later, `Φ x + Γ w` (`x` with its padded states at 0, which
            /// stay so), bit for bit that of [`Discrete::step`]: `N² + 4 N` multiply-adds.
            /// `None` if it is not finite.
            #[inline]
            pub fn step(
                &self,
                x: &SVector<f64, NX>,
                w: &SVector<f64, NW>,
            ) -> Option<SVector<f64, NX>> {
                match self {
                    $(ActiveStep::$variant(s) => s.step(x, w),)*
                    ActiveStep::Padded(d) => {
                        let next = d.step(x, w);
                        next.iter().all(|v| v.is_finite()).then_some(next)
                    }
                }
            }
        }
    };
}

// The state dimensions of the controller's blocks (`n_i` in 3..=6): classical IMC
// `(n1 − 1) + (n2 − 1)` = 4..=10, literal IMC `n1 + n2 + 4` = 10..=16, PID 4.
active_sizes!(
    N4 = 4,
    N5 = 5,
    N6 = 6,
    N7 = 7,
    N8 = 8,
    N9 = 9,
    N10 = 10,
    N11 = 11,
    N12 = 12,
    N13 = 13,
    N14 = 14,
    N15 = 15,
    N16 = 16,
);
