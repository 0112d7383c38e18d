//! The partial per-step products against the full ones, bit for bit: the torques
//! ([`ActiveOutput::tau`], at every point) and the model output ([`ActiveOutput::model_output`],
//! only when read) are the rows of [`Block::output`]; the in-place step
//! ([`ActiveStep::step_in_place`]) is [`ActiveStep::step`] and leaves the state unchanged when
//! it is not finite or not to be written. Also the reference closed form for `Tr > 0`
//! ([`filtered_step_positive`]) against [`filtered_step`].

use nalgebra::SVector;
use scara_controller::lti::{ActiveOutput, Block, Lti, NW, NX};
use scara_controller::reference::{filtered_step, filtered_step_positive};

mod blocks;

/// Every block the FMU can build, and three of other sizes (the padded fallback).
fn all_blocks() -> Vec<(String, Lti)> {
    blocks::blocks()
        .into_iter()
        .chain(blocks::other_blocks())
        .collect()
}

use blocks::{input, zero_state};

fn bits<const R: usize>(v: &[f64; R]) -> [u64; R] {
    v.map(f64::to_bits)
}

#[test]
fn torques_and_model_output_are_the_rows_of_the_full_output_bit_for_bit() {
    for (name, sys) in all_blocks() {
        let blk = Block::from_lti(&sys).unwrap();
        let output: ActiveOutput = blk.active();
        let step = blk.discretize(1e-3).unwrap().active();
        let check = |x: &SVector<f64, NX>, w: &SVector<f64, NW>, what: &str| {
            let z = blk.output(x, w);
            assert_eq!(
                bits(&output.tau(x, w.data.0[0])),
                bits(&[z[0], z[1]]),
                "{name} {what}: τ"
            );
            assert_eq!(
                bits(&output.model_output(x, w.data.0[0])),
                bits(&[z[2], z[3]]),
                "{name} {what}: ŷ"
            );
        };
        // Signed zeros of the states (period 4) with every sign pattern of zero inputs.
        for px in 0..16 {
            let x = zero_state(px, sys.nx());
            for k in 0..16 {
                check(&x, &input(k), &format!("zeros {px}/{k}"));
            }
        }
        let mut x = SVector::<f64, NX>::zeros();
        for k in 0..300 {
            let w = input(k);
            check(&x, &w, &format!("step {k}"));
            let next = step.step(&x, &w).expect("finite");
            let mut in_place = x;
            // Not to be written: unchanged, but its finiteness reported.
            assert!(step.step_in_place(&mut in_place, &w, false), "{name}");
            assert_eq!(bits(&in_place.into()), bits(&x.into()), "{name}: kept");
            assert!(step.step_in_place(&mut in_place, &w, true), "{name}");
            assert_eq!(bits(&in_place.into()), bits(&next.into()), "{name}: x⁺");
            x = next;
        }
        assert!(x.iter().any(|v| *v != 0.0), "{name}: a non-trivial run");
        // A non-finite x⁺ is reported and not written.
        let mut bad = x;
        bad[0] = f64::INFINITY;
        let before = bad;
        assert!(step.step(&bad, &input(20)).is_none(), "{name}");
        assert!(!step.step_in_place(&mut bad, &input(20), true), "{name}");
        assert_eq!(
            bits(&bad.into()),
            bits(&before.into()),
            "{name}: not written"
        );
    }
}

#[test]
fn the_positive_time_constant_reference_is_the_general_one_bit_for_bit() {
    for tr in [1e-3, 0.03, 0.05, 2.0] {
        for r1 in [0.0, -0.0, 0.52, -1.2] {
            for k in 0..400 {
                let t = k as f64 * 1e-3;
                assert_eq!(
                    filtered_step_positive(t, 0.1, r1, tr).to_bits(),
                    filtered_step(t, 0.1, r1, tr).to_bits(),
                    "tr {tr}, r1 {r1}, t {t}"
                );
            }
        }
    }
}

/// Through the model: the model output read at any moment (before the torques, after them,
/// again after an input changed, or never) does not change a bit of the torques, the run or
/// itself, for every control law and both master delays; and it is that of a copy of the
/// model read at the same point without the torques having been read.
#[test]
fn the_model_output_on_demand_changes_no_bit() {
    use fmi2_export::{CoSimModel, VariableAccess, at_start};
    use scara_controller::model::ScaraController;
    use scara_controller::variables::{mode, structure, vr};

    let h = 1e-3;
    for (law, structure_) in [
        (mode::IMC, structure::CLASSICAL),
        (mode::IMC, structure::LITERAL),
        (mode::PID, structure::CLASSICAL),
    ] {
        for delay in [0, 1] {
            let name = format!("mode {law}, structure {structure_}, master_delay {delay}");
            let new = || {
                let mut c = at_start::<ScaraController>().unwrap();
                c.set_integer(vr::MODE, law).unwrap();
                c.set_integer(vr::STRUCTURE, structure_).unwrap();
                c.set_integer(vr::MASTER_DELAY, delay).unwrap();
                c.enter_initialization(0.0).unwrap();
                c
            };
            let (mut a, mut b) = (new(), new());
            // Before initialization too (the block built on the fly).
            let y0 = [vr::MODEL_THETA1, vr::MODEL_THETA2].map(|r| b.get_real(r).unwrap());
            let mut fresh = new();
            assert_eq!(
                [vr::MODEL_THETA1, vr::MODEL_THETA2].map(|r| fresh.get_real(r).unwrap().to_bits()),
                y0.map(f64::to_bits),
                "{name}: ŷ before initialization"
            );
            a.exit_initialization(0.0).unwrap();
            b.exit_initialization(0.0).unwrap();
            let mut t = 0.0_f64;
            let mut moved = false;
            for k in 0..400 {
                let theta = [0.2 * (7.0 * t).sin(), -0.1 * (3.0 * t).cos() + 0.1];
                for c in [&mut a, &mut b] {
                    c.set_real(vr::THETA1, theta[0]).unwrap();
                    c.set_real(vr::THETA2, theta[1]).unwrap();
                }
                let get = |c: &mut ScaraController, r| c.get_real(r).unwrap().to_bits();
                let mut copy = b.clone();
                let y_copy = [
                    get(&mut copy, vr::MODEL_THETA1),
                    get(&mut copy, vr::MODEL_THETA2),
                ];
                if k % 3 == 0 {
                    // ŷ first, then τ, then ŷ again.
                    let y = [get(&mut b, vr::MODEL_THETA1), get(&mut b, vr::MODEL_THETA2)];
                    assert_eq!(y, y_copy, "{name}, step {k}: ŷ");
                }
                let tau_a = [get(&mut a, vr::TAU1), get(&mut a, vr::TAU2)];
                let tau_b = [get(&mut b, vr::TAU1), get(&mut b, vr::TAU2)];
                assert_eq!(tau_a, tau_b, "{name}, step {k}: τ");
                if k % 3 != 2 {
                    let y = [get(&mut b, vr::MODEL_THETA2), get(&mut b, vr::MODEL_THETA1)];
                    assert_eq!([y[1], y[0]], y_copy, "{name}, step {k}: ŷ after τ");
                    moved |= y_copy.iter().any(|v| f64::from_bits(*v) != 0.0);
                }
                if k % 5 == 1 {
                    // An input set after a read: ŷ is recomputed for it.
                    b.set_real(vr::THETA1, theta[0]).unwrap();
                    let mut copy = b.clone();
                    assert_eq!(
                        get(&mut b, vr::MODEL_THETA1),
                        get(&mut copy, vr::MODEL_THETA1),
                        "{name}, step {k}: ŷ after a set"
                    );
                }
                a.do_step(t, h).unwrap();
                b.do_step(t, h).unwrap();
                t += h;
            }
            // Only the literal structure outputs the internal model's angles (ŷ = 0 else).
            let literal = law == mode::IMC && structure_ == structure::LITERAL;
            assert_eq!(moved, literal, "{name}: model output");
        }
    }
}
