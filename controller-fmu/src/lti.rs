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

use nalgebra::{DMatrix, SMatrix};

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
/// every per-step operation free of heap allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub a: SMatrix<f64, NX, NX>,
    pub b: SMatrix<f64, NX, NW>,
    pub c: SMatrix<f64, NZ, NX>,
    pub d: SMatrix<f64, NZ, NW>,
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
            a: SMatrix::zeros(),
            b: SMatrix::zeros(),
            c: SMatrix::zeros(),
            d: SMatrix::zeros(),
        };
        blk.a.view_mut((0, 0), (nx, nx)).copy_from(&lti.a);
        blk.b.view_mut((0, 0), (nx, NW)).copy_from(&lti.b);
        blk.c.view_mut((0, 0), (NZ, nx)).copy_from(&lti.c);
        blk.d.copy_from(&lti.d);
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
        let d = Discrete {
            h,
            phi: e.fixed_view::<NX, NX>(0, 0).into_owned(),
            gamma: e.fixed_view::<NX, NW>(0, NX).into_owned(),
        };
        if d.phi.iter().chain(d.gamma.iter()).all(|v| v.is_finite()) {
            Ok(d)
        } else {
            Err(format!(
                "the controller's discretisation for h = {h:?} is not finite"
            ))
        }
    }

    /// The outputs `z = C x + D w`.
    pub fn output(&self, x: &SMatrix<f64, NX, 1>, w: &SMatrix<f64, NW, 1>) -> SMatrix<f64, NZ, 1> {
        self.c * x + self.d * w
    }
}

impl Discrete {
    /// The state one step later, `Φ x + Γ w`.
    pub fn step(&self, x: &SMatrix<f64, NX, 1>, w: &SMatrix<f64, NW, 1>) -> SMatrix<f64, NX, 1> {
        self.phi * x + self.gamma * w
    }
}
