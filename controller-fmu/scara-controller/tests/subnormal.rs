//! The controller's state updates never leave a subnormal number in the state (issue 30,
//! "Worst case"): a state decaying towards zero is flushed to a zero of its sign below
//! `f64::MIN_POSITIVE` (`scara_robot::flush_subnormal`), so that a long run does not spend its
//! late steps in the slow subnormal arithmetic, and the specialised update
//! (`ActiveStep`) flushes exactly as the padded one (`Discrete::step`).

use nalgebra::SVector;
use scara_controller::lti::{Block, NW, NX};
use scara_controller::reference::FilterStep;

#[allow(
    dead_code,
    reason = "the other helpers serve active.rs and output_rows.rs"
)]
mod blocks;
use blocks::blocks;

/// From states of ±1e-300 under zero inputs, no state of any block the FMU builds is ever
/// subnormal, and both forms of the update give the same bits. The classical IMC blocks (the
/// default structure) decay, through the range below `f64::MIN_POSITIVE`, to exact zeros in
/// some states (which unflushed would stay at subnormal values, the smallest of which a
/// multiplication by a factor above 1/2 rounds back to itself); the literal structure's
/// internal model holds its angles.
#[test]
fn decaying_states_are_flushed_to_zero() {
    let w = SVector::<f64, NW>::zeros();
    for (name, sys) in blocks() {
        let blk = Block::from_lti(&sys).unwrap();
        let disc = blk.discretize(1e-3).unwrap();
        let step = disc.active();
        let nx = sys.nx();
        let mut x = SVector::<f64, NX>::from_fn(|i, _| {
            if i < nx {
                if i % 2 == 0 { 1e-300 } else { -1e-300 }
            } else {
                0.0
            }
        });
        let mut reached_zero = false;
        for k in 0..20_000 {
            let next = step.step(&x, &w).expect("finite");
            assert_eq!(
                next.map(f64::to_bits),
                disc.step(&x, &w).map(f64::to_bits),
                "{name}, step {k}: specialised vs padded"
            );
            assert!(
                next.iter().all(|v| !v.is_subnormal()),
                "{name}, step {k}: a subnormal state in {next:?}"
            );
            reached_zero |= (0..nx).any(|i| x[i] != 0.0 && next[i] == 0.0);
            x = next;
        }
        assert!(
            reached_zero || !name.starts_with("classical"),
            "{name}: no state decayed to zero"
        );
    }
}

/// The reference filter's output decaying towards a zero input is flushed likewise.
#[test]
fn a_filter_output_decaying_to_zero_is_flushed() {
    let f = FilterStep::new(1e-3, 0.05);
    let mut r = 1e-300;
    let mut steps = 0;
    while r != 0.0 {
        r = f.apply(r, 0.0);
        assert!(!r.is_subnormal(), "step {steps}: {r:e}");
        steps += 1;
        assert!(steps < 100_000, "the output does not reach zero");
    }
    // 1e-300 → 2.2e-308 at e^{−h/T} = e^{−0.02} per step: about 920 steps.
    assert!((800..1100).contains(&steps), "{steps} steps");
}
