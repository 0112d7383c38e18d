//! FMI 2.0 call-sequence fuzzing of ScaraPlant through its exported C functions
//! (`fmi2-conformance`): random sequences of every `fmi2*` call with random and hostile
//! arguments, each answer checked against an independent oracle of the FMI 2.0 state table
//! and the documented rules; plus hand-written regression sequences for each rule (also the
//! seeds of the cargo-fuzz target `plant_calls`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p plant-fmu --test call_sequences`.
//! Seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p plant-fmu --test call_sequences` rewrites
//! `fuzz/corpus/plant_calls/`.
//! The tests `random_call_sequences`, `regression_sequences`, `fuzz_seeds_are_current`,
//! `replay` and `coverage` are `fmi2_conformance::call_sequence_tests!`
//! (`fmi2-conformance/src/scaffold.rs`); this file holds the FMU's own regression sequences and
//! passes its numerics rules (`tests/rules/mod.rs`).
//! Replay a fuzz artifact: `cargo xtask fuzz --replay <file>`; the generator's coverage:
//! `cargo xtask fuzz --coverage`.

use fmi2_conformance::Options;
use fmi2_conformance::harness::Sequence;
use fmi2_conformance::input::{Call, Cats, Inst, StatusFn, Ty};
use fmi2_conformance::sequences::{check, debug, get, init, reset, set_real, status, step};
use scara_plant::variables::vr;

const A: Inst = Inst::A;

// `pub`: the rules are also the fuzz target's (`#[path]`), so their items are `pub`.
pub mod rules;

// Strict: no known issue of ScaraPlant is open. The numerics rules are those its README documents
// (`tests/rules/mod.rs`, shared with the fuzz target).
fmi2_conformance::call_sequence_tests!(
    plant_fmu,
    info = &scara_plant::variables::PLANT,
    fuzz_target = "plant_calls",
    model_exchange = true,
    options = Options {
        rules: &rules::PlantRules,
        ..Options::default()
    },
    sequences = plant_sequences(),
);

/// The communication step of the masters' sequences.
const H: f64 = 1e-3;

/// The time stamp a master hands over with the torques (`tau_time`, connected to the
/// controller's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stamp {
    /// Not connected: `tau_time` is never set (its start value 0).
    None,
    /// The point the torques belong to is the step's start: Gauss-Seidel, Jacobi, staggered
    /// with the plant first.
    Start,
    /// The step's end: a staggered master that steps the controller first reads its torques
    /// after the controller's step, stamped `t + h`, and the plant holds them over the next
    /// step.
    End,
}

/// `n` cycles of a master's calls on the plant in `order` from the point `first` on: `S`
/// sets the torques of the current point `k` (`tau1 = 1e-3 (k + 1)`, `tau2` its negative,
/// and `tau_time` per `stamp`), `G` reads the angles and rates, `D` steps by [`H`].
fn plant_points(order: &str, first: usize, n: usize, stamp: Stamp) -> Vec<Call> {
    let mut now = first;
    let mut calls = Vec::new();
    for _ in 0..n {
        for c in order.bytes() {
            calls.push(match c {
                b'S' => {
                    let tau = 1e-3 * (now as f64 + 1.0);
                    let mut pairs = vec![(vr::TAU1, tau), (vr::TAU2, -tau)];
                    match stamp {
                        Stamp::None => {}
                        Stamp::Start => pairs.push((vr::TAU_TIME, now as f64 * H)),
                        Stamp::End => pairs.push((vr::TAU_TIME, (now + 1) as f64 * H)),
                    }
                    set_real(A, &pairs)
                }
                b'G' => get(Ty::Real, &[vr::THETA1, vr::THETA2, vr::OMEGA1, vr::OMEGA2]),
                _ => {
                    now += 1;
                    step(A, H)
                }
            });
        }
    }
    calls
}

/// A run of `n` cycles of `order` with `stamp` (logging on: the plant tells in an
/// information message when it holds torques over one more step), then the health check.
fn plant_run(order: &str, n: usize, stamp: Stamp) -> Vec<Call> {
    let mut calls = vec![debug(A, Cats::All), init(A, true)];
    calls.extend(plant_points(order, 0, n, stamp));
    calls.push(check(A));
    calls
}

/// The orders of the masters' calls on the plant, with the torques' time stamp connected and
/// not: Gauss-Seidel and Jacobi read the plant's outputs before they set its inputs (`G S
/// D`), a staggered master sets, steps, reads (`S D G`; stamped with the step's end when it
/// steps the controller first), Ecos steps, reads, sets and reads again; a master whose stamps
/// change midway; a point with no set. Every step must succeed without a warning (the plant
/// never warns), whatever the stamps.
fn master_sequences() -> Vec<Sequence> {
    let mut changing = vec![debug(A, Cats::All), init(A, true)];
    changing.extend(plant_points("SDG", 0, 4, Stamp::End));
    changing.extend(plant_points("GSD", 4, 4, Stamp::Start));
    changing.extend(plant_points("SDG", 8, 3, Stamp::End));
    changing.extend(plant_points("GD", 11, 2, Stamp::End));
    changing.push(check(A));
    let ok = || vec!["h 0.001, false) -> OK"];
    vec![
        (
            "plant_gauss_seidel_stamped",
            plant_run("GSD", 8, Stamp::Start),
            ok(),
        ),
        (
            "plant_gauss_seidel_unstamped",
            plant_run("GSD", 8, Stamp::None),
            ok(),
        ),
        (
            "plant_set_then_read_stamped",
            plant_run("SGD", 8, Stamp::Start),
            ok(),
        ),
        (
            "plant_plant_first_stamped",
            plant_run("SDG", 8, Stamp::Start),
            ok(),
        ),
        (
            "plant_plant_first_unstamped",
            plant_run("SDG", 8, Stamp::None),
            ok(),
        ),
        (
            "plant_controller_first_stamped",
            plant_run("SDG", 8, Stamp::End),
            ok(),
        ),
        (
            "plant_ecos_stamped",
            plant_run("DGSG", 6, Stamp::Start),
            ok(),
        ),
        (
            "plant_ecos_unstamped",
            plant_run("DGSG", 6, Stamp::None),
            ok(),
        ),
        ("plant_stamps_change_midway", changing, ok()),
    ]
}

/// The plant's own rules: (name, calls, substrings that must appear in the trace, in order).
fn plant_sequences() -> Vec<Sequence> {
    let mut all = rule_sequences();
    all.extend(master_sequences());
    all
}

/// The sequences of the plant's documented rules.
fn rule_sequences() -> Vec<Sequence> {
    vec![
        (
            "plant_huge_torque_discards",
            vec![
                init(A, true),
                set_real(A, &[(vr::TAU1, 1e300)]),
                step(A, 1e-3),
                status(StatusFn::Boolean, 3),
                status(StatusFn::Real, 2),
                get(Ty::Real, &[vr::THETA1, vr::OMEGA1, vr::X, vr::Y]),
                step(A, 1e-3),
                reset(A),
                init(A, true),
                set_real(A, &[(vr::TAU1, 1e300)]),
                step(A, 1e-3),
                Call::Terminate { inst: A },
                check(A),
            ],
            vec![
                "fmi2DoStep(slot Some(0), t 0.0, h 0.001, false) -> Discard",
                "fmi2GetBooleanStatus(slot Some(0), kind 3, value ptr) -> OK",
                "fmi2DoStep(slot Some(0), t 0.0, h 0.001, false) -> Error",
                "fmi2Terminate(slot Some(0)) -> OK",
            ],
        ),
        (
            "plant_too_many_substeps",
            vec![
                set_real(A, &[(vr::MAX_STEP, 1e-9)]),
                init(A, false),
                step(A, 0.01),
                reset(A),
                set_real(A, &[(vr::MAX_STEP, 1.0)]),
                init(A, false),
                step(A, 1.0),
                check(A),
            ],
            vec!["h 0.01, false) -> Error", "h 1.0, false) -> OK"],
        ),
        (
            "plant_singular_mass_matrix",
            vec![
                set_real(A, &[(vr::L1, 0.0), (vr::H1, 0.0)]),
                init(A, false),
                get(Ty::Real, &[vr::THETA1]),
                check(A),
            ],
            vec!["fmi2ExitInitializationMode(slot Some(0)) -> Error"],
        ),
        (
            "plant_overflowing_output",
            vec![
                set_real(A, &[(vr::L1, 1e308)]),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Real, &[vr::Y]),
                get(Ty::Real, &[vr::L1]),
                check(A),
            ],
            vec![
                "fmi2GetReal(slot Some(0), vr [15], nvr 1, values buffer) -> Error",
                "fmi2Reset(slot Some(0)) -> OK",
            ],
        ),
        (
            "plant_parameter_bounds",
            vec![
                set_real(A, &[(vr::MAX_STEP, 2.0)]),
                reset(A),
                set_real(A, &[(vr::MAX_STEP, 0.0)]),
                reset(A),
                set_real(A, &[(vr::M1, -1.0)]),
                reset(A),
                set_real(
                    A,
                    &[
                        (vr::THETA1_START, 1.0),
                        (vr::OMEGA2_START, -2.0),
                        (vr::M2, 0.1),
                    ],
                ),
                Call::EnterInitializationMode { inst: A },
                get(Ty::Real, &[vr::THETA1, vr::OMEGA2, vr::THETA1_START]),
                set_real(A, &[(vr::TAU2, 0.05)]),
                Call::ExitInitializationMode { inst: A },
                step(A, 0.01),
                get(Ty::Real, &[vr::THETA1, vr::M2, vr::TAU2]),
                check(A),
            ],
            vec![
                "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK", "-> OK",
            ],
        ),
    ]
}
