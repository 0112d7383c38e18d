//! The per-step products specialised to the active state dimension ([`Block::active`],
//! [`Discrete::active`]) against the straightforward dense ones on the padded matrices,
//! `Φ x + Γ w` and `C x + D w` with nalgebra's full products, bit for bit: for every block the
//! controller can build (classical and literal IMC for every filter order, PID) and for
//! blocks of other sizes (the padded fallback), over runs with non-trivial inputs that start
//! with every sign pattern of zero inputs.

use nalgebra::SVector;
use scara_controller::lti::{ActiveOutput, ActiveStep, Block, Lti, NW, NX};

mod blocks;
use blocks::{blocks, input, other_blocks, zero_state};

/// The bits of a vector, for exact comparison (`−0 ≠ +0`).
fn bits<const R: usize>(v: &SVector<f64, R>) -> [u64; R] {
    std::array::from_fn(|i| v[i].to_bits())
}

fn check(name: &str, sys: &Lti, specialised: bool) {
    let blk = Block::from_lti(sys).unwrap();
    let output = blk.active();
    assert_eq!(
        matches!(output, ActiveOutput::Padded(_)),
        !specialised,
        "{name}: output variant"
    );
    for h in [1e-3, 2.5e-3] {
        let disc = blk.discretize(h).unwrap();
        let step = disc.active();
        assert_eq!(
            matches!(step, ActiveStep::Padded(_)),
            !specialised,
            "{name}: step variant"
        );
        // Signed zeros: every sign pattern of zero states (period 4 in the state index) with
        // every sign pattern of zero inputs, where the padding's signed zeros decide a sign.
        for px in 0..16 {
            let x = zero_state(px, sys.nx());
            for k in 0..16 {
                let w = input(k);
                let z = output.output(&x, &w);
                assert_eq!(
                    bits(&z),
                    bits(&(blk.c * x + blk.d * w)),
                    "{name}: z({px}, {k})"
                );
                let next = step.step(&x, &w).expect("finite");
                let dense = disc.phi * x + disc.gamma * w;
                assert_eq!(bits(&next), bits(&dense), "{name}: x⁺({px}, {k})");
            }
        }
        let mut x = SVector::<f64, NX>::zeros();
        for k in 0..300 {
            let w = input(k);
            // z = C x + D w, the full padded products.
            let dense_z = blk.c * x + blk.d * w;
            let z = output.output(&x, &w);
            assert_eq!(bits(&z), bits(&dense_z), "{name}, h = {h}, step {k}: z");
            assert_eq!(bits(&z), bits(&blk.output(&x, &w)), "{name}: z vs padded");
            // x⁺ = Φ x + Γ w, the full padded products.
            let dense = disc.phi * x + disc.gamma * w;
            let next = step.step(&x, &w).expect("finite");
            assert_eq!(bits(&next), bits(&dense), "{name}, h = {h}, step {k}: x⁺");
            assert_eq!(
                bits(&next),
                bits(&disc.step(&x, &w)),
                "{name}: x⁺ vs padded"
            );
            x = next;
        }
        assert!(x.iter().any(|v| *v != 0.0), "{name}: a non-trivial run");
    }
}

#[test]
fn the_specialised_products_are_the_dense_ones_bit_for_bit() {
    for (name, sys) in blocks() {
        assert!((4..=NX).contains(&sys.nx()), "{name}: {} states", sys.nx());
        check(&name, &sys, true);
    }
    for (name, sys) in other_blocks() {
        check(&name, &sys, false);
    }
}

#[test]
fn a_non_finite_state_is_reported() {
    let sys = &blocks()[0].1;
    let step = Block::from_lti(sys)
        .unwrap()
        .discretize(1e-3)
        .unwrap()
        .active();
    let w = SVector::<f64, NW>::from_element(1.0);
    let mut x = SVector::<f64, NX>::zeros();
    x[0] = f64::MAX;
    x[1] = -f64::MAX;
    assert!(step.step(&SVector::zeros(), &w).is_some());
    x[0] = f64::INFINITY;
    assert!(step.step(&x, &w).is_none());
}
