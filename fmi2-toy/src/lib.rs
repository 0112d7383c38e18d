//! The shared toy model of the generic crates' tests: `fmi2-conformance` runs its whole suite
//! on it (`tests/`), `model-description`'s tests check and reject variations of its table,
//! and `fmi2-export`'s tests drive the export layer through its shims. It knows no SCARA
//! crate; it is never packaged.
//!
//! The model is a first-order lag with a feedthrough output:
//!
//! ```text
//! x' = u - k x          (x: local state [rad], u: input [rad/s], k > 0: parameter [1/s])
//! y  = g x + v          (output [rad]; g: tunable gain [1]; v: input [rad], |v| <= 10)
//! z  = number of completed steps (a discrete output with initial = "exact": counted on
//!      from its start 0, or from the value a master sets before initialization)
//! c  = k step           (calculated parameter [1]: the Euler stability number of a step of
//!                        size `step`, stable for c < 2)
//! ```
//!
//! `fmi2DoStep(t, h)` advances `x` from `t` to `t + h`: with `mode = 1` (`a`) by `n` explicit
//! Euler sub-steps of `h / n`, with `mode = 2` (`b`) exactly,
//! `x(t + h) = u/k + (x(t) - u/k) e^(-k h)`; with `hold = true` the state is frozen. A step
//! whose state would not be finite is discarded (the state kept). Two input values are
//! stand-ins for failures the export layer must contain: `u = PANIC_INPUT` makes the step
//! panic (an internal bug), `u = DISCARD_INPUT` makes it discard (a divergence).
//!
//! Model Exchange too (`x` is its one continuous state, `der(x) = u - k x`, 0 with `hold`; no
//! events), so the generic suite runs its Model Exchange part on it as well; the CS-only
//! case (34 exports) is the `cargo xtask new-fmu` template's, tested by its self-test.
//!
//! Its crate root is the one [`fmi2_export::export_model_exchange_and_cosim!`] line, as an
//! FMU's cdylib crate, but the crate is a plain `rlib`: a test binary that links it calls its
//! 44 `fmi2*` shims in-process (`fmi2_conformance::api!(fmi2_toy)`,
//! `fmi2_conformance::me_api!(fmi2_toy)`), and links no other FMU crate.
#![deny(unsafe_code)]

pub mod model;
pub mod variables;

pub use model::{DISCARD_INPUT, PANIC_INPUT, Toy};
pub use variables::{TOY, vr};

fmi2_export::export_model_exchange_and_cosim!(crate::model::Toy);
