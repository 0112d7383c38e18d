//! FMI 2.0 call-sequence fuzzing of ScaraController through its exported C functions
//! (`fmi2-conformance`): random sequences of every `fmi2*` call with random and hostile
//! arguments, each answer checked against an independent oracle of the FMI 2.0 state table
//! and the documented rules; plus hand-written regression sequences for each rule (also the
//! seeds of the cargo-fuzz target `controller_calls`).
//!
//! More cases: `PROPTEST_CASES=100000 cargo test -p controller-fmu --test call_sequences`.
//! Seeds: `UPDATE_FUZZ_SEEDS=1 cargo test -p controller-fmu --test call_sequences` rewrites
//! `fuzz/corpus/controller_calls/`.
//! The tests `random_call_sequences`, `regression_sequences`, `fuzz_seeds_are_current`,
//! `replay` and `coverage` are `fmi2_conformance::call_sequence_tests!`
//! (`fmi2-conformance/src/scaffold.rs`); this file holds the FMU's own regression sequences and
//! passes its numerics rules (`tests/rules/mod.rs`).
//! Replay a fuzz artifact: `cargo xtask fuzz --replay <file>`; the generator's coverage:
//! `cargo xtask fuzz --coverage`.

use fmi2_conformance::direct::Direct;
use fmi2_conformance::harness::Sequence;
use fmi2_conformance::input::{Call, Inst, StatusFn, Ty};
use fmi2_conformance::sequences::{check, get, init, reset, set_int, set_real, status, step};
use fmi2_conformance::{Fmi2Api, Options, api, run_traced};
use scara_controller::variables::{CONTROLLER, vr};
use scara_reference::reference::{Params, solve_held};

const A: Inst = Inst::A;

// `pub`: the rules are also the fuzz target's (`#[path]`), so their items are `pub`.
pub mod rules;

// The numerics rules are those its README documents
// (`tests/rules/mod.rs`, shared with the fuzz target).
fmi2_conformance::call_sequence_tests!(
    controller_fmu,
    info = &CONTROLLER,
    fuzz_target = "controller_calls",
    model_exchange = true,
    options = Options {
        rules: &rules::RULES,
        ..Options::default()
    },
    sequences = controller_sequences(),
);

// ---------------------------------------------------------------------------------------
// The controller in closed loop under each kind of master
// ---------------------------------------------------------------------------------------

/// The crate's exported C functions (for the closed loops that make the masters' data).
static API: Fmi2Api = api!(controller_fmu);

/// The communication step and the number of points of the closed-loop sequences: the
/// internal reference steps at `step_time = 0.1 s`, so the torques change (and the angles'
/// response can tell the master's kind) from the eleventh point on.
const LOOP_H: f64 = 0.01;
const LOOP_POINTS: usize = 18;

/// A kind of co-simulation master, as the controller `C` sees it when coupled with the plant
/// `P` (`G` read the torques, `S` set the angles, `D` step; per communication point `t_k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Master {
    /// `P.G θ_k, C.S θ_k, C.G τ_k, P.S τ_k, C.D, P.D`: C sees `S G D`.
    GaussSeidel,
    /// `C.G τ, P.G θ_k, C.S θ_k, P.S τ, C.D, P.D`: C sees `G S D`.
    Jacobi,
    /// Staggered, plant first (after one read of C's initial torques):
    /// `P.S τ, P.D(t_k), P.G θ_{k+1}, C.S θ_{k+1}, C.D(t_k), C.G τ`: C sees `S D G` as a
    /// cycle, at a point `G S D`.
    PlantFirst,
    /// Staggered, controller first: `C.S θ_k, C.D(t_k), C.G τ, P.S τ, P.D(t_k), P.G θ_{k+1}`.
    ControllerFirst,
    /// Jacobi reading the torques again after the set (as Ecos), the plant getting the first
    /// read: C sees `G S G D`.
    JacobiRereading,
    /// Gauss-Seidel for the first half of the run, then Jacobi: the order changes midway.
    GaussSeidelThenJacobi,
}

impl Master {
    /// The calls on C before the first point: an initial read of the torques, or none.
    fn first(self) -> &'static str {
        match self {
            Master::PlantFirst => "G",
            _ => "",
        }
    }

    /// The calls on C at the point `k`.
    fn cycle(self, k: usize) -> &'static str {
        match self {
            Master::GaussSeidel => "SGD",
            Master::Jacobi => "GSD",
            Master::PlantFirst | Master::ControllerFirst => "SDG",
            Master::JacobiRereading => "GSGD",
            Master::GaussSeidelThenJacobi if k < LOOP_POINTS / 2 => "SGD",
            Master::GaussSeidelThenJacobi => "GSD",
        }
    }

    /// The number of points of the run: [`LOOP_POINTS`], or fewer where a point takes four
    /// calls (a sequence has at most `fmi2_conformance::input::MAX_CALLS`).
    fn points(self) -> usize {
        match self {
            Master::JacobiRereading => 14,
            _ => LOOP_POINTS,
        }
    }
}

/// An angle as the closed loops hand it to the controller: rounded to 1e-9 rad, so that the
/// sequences (and the seeds written from them) do not change with the last bits of the
/// controller's arithmetic; the rounding is far below what the angles' response is judged
/// by.
fn rounded(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// The controller FMU (start parameters: automatic detection, internal reference step) in
/// closed loop with the plant (the independent reference solver of `scara-reference`, Table 2
/// parameters, torques held over each step) under `master`, reading `tau_time` with the
/// torques if `stamped`, for [`Master::points`] points of [`LOOP_H`]: the angles set at each
/// point, in order. The plant-first master sets at `t_k` the plant's angles of `t_{k+1}`.
/// The plant gets the first read of a point; with `stamped` it honours the stamp as
/// ScaraPlant documents (`plant-fmu/scara-plant/src/stamp.rs`): torques stamped with the
/// step's end, which a controller-first master reads after the controller's step, are held
/// over the next step, and the ones of the point before over this one (zero at the first).
fn closed_loop(master: Master, stamped: bool) -> Vec<[f64; 2]> {
    let c = Direct::new(&API, "closed_loop", CONTROLLER.guid);
    c.enter_initialization();
    c.exit_initialization();
    let p = Params::default();
    let reads = torque_reads(stamped);
    let read = |c: &Direct<'_>| {
        let v = c.get_reals(&reads);
        [v[0], v[1]]
    };
    let mut x = [0.0; 4];
    let mut tau = [0.0; 2];
    let mut angles = Vec::new();
    if master.first() == "G" {
        tau = read(&c);
    }
    let early = stamped && master == Master::ControllerFirst;
    for k in 0..master.points() {
        let t = k as f64 * LOOP_H;
        if master == Master::PlantFirst {
            x = solve_held(&p, x, tau, LOOP_H);
        }
        let theta = [rounded(x[0]), rounded(x[1])];
        // The plant gets the first read of the point.
        let mut got = None;
        for op in master.cycle(k).bytes() {
            match op {
                b'S' => c.ok("fmi2SetReal", c.set_real(&[vr::THETA1, vr::THETA2], &theta)),
                b'G' => {
                    let v = read(&c);
                    got.get_or_insert(v);
                }
                _ => {
                    c.do_step(t, LOOP_H);
                }
            }
        }
        let held = tau;
        tau = got.unwrap_or(tau);
        if master != Master::PlantFirst {
            x = solve_held(&p, x, if early { held } else { tau }, LOOP_H);
        }
        angles.push(theta);
    }
    angles
}

/// What the master reads: the torques, and with `stamped` their time stamp.
fn torque_reads(stamped: bool) -> Vec<u32> {
    if stamped {
        vec![vr::TAU1, vr::TAU2, vr::TAU_TIME]
    } else {
        vec![vr::TAU1, vr::TAU2]
    }
}

/// The master's calls of [`closed_loop`] as a sequence on slot A (initialization with stop
/// time 1, then the health check).
fn closed_loop_calls(master: Master, stamped: bool) -> Vec<Call> {
    let reads = torque_reads(stamped);
    let mut calls = vec![init(A, true)];
    if master.first() == "G" {
        calls.push(get(Ty::Real, &reads));
    }
    for (k, theta) in closed_loop(master, stamped).into_iter().enumerate() {
        for op in master.cycle(k).bytes() {
            calls.push(match op {
                b'S' => set_real(A, &[(vr::THETA1, theta[0]), (vr::THETA2, theta[1])]),
                b'G' => get(Ty::Real, &reads),
                _ => step(A, LOOP_H),
            });
        }
    }
    calls.push(check(A));
    calls
}

/// The closed-loop sequences: (name, master, stamped, how many of the steps return
/// `fmi2Warning`, the others `fmi2OK`). The angles' response tells a staggered master (lag
/// 0) from a Jacobi or Gauss-Seidel one once the reference steps; a staggered master that
/// does not read `tau_time` gets the one warning that the controller assumes the plant is
/// stepped first (it cannot see which), one that reads it gets none; a master whose order
/// of calls changes gets the one warning that says so; the others none.
const CLOSED_LOOPS: [(&str, Master, bool, usize); 9] = [
    (
        "controller_gauss_seidel_closed_loop",
        Master::GaussSeidel,
        false,
        0,
    ),
    ("controller_jacobi_closed_loop", Master::Jacobi, false, 0),
    (
        "controller_jacobi_stamped_closed_loop",
        Master::Jacobi,
        true,
        0,
    ),
    (
        "controller_jacobi_rereading_closed_loop",
        Master::JacobiRereading,
        false,
        0,
    ),
    (
        "controller_plant_first_closed_loop",
        Master::PlantFirst,
        false,
        1,
    ),
    (
        "controller_plant_first_stamped_closed_loop",
        Master::PlantFirst,
        true,
        0,
    ),
    (
        "controller_controller_first_closed_loop",
        Master::ControllerFirst,
        false,
        1,
    ),
    (
        "controller_controller_first_stamped_closed_loop",
        Master::ControllerFirst,
        true,
        0,
    ),
    (
        "controller_order_changes_closed_loop",
        Master::GaussSeidelThenJacobi,
        false,
        1,
    ),
];

/// The closed-loop sequences, each expecting every step to succeed.
fn closed_loop_sequences() -> Vec<Sequence> {
    CLOSED_LOOPS
        .iter()
        .map(|&(name, master, stamped, _)| {
            (name, closed_loop_calls(master, stamped), vec!["-> OK"])
        })
        .collect()
}

/// Every closed-loop sequence passes the oracle (which accepts a warning of the angles'
/// response only where the controller may give one), and its steps return exactly the
/// warnings the controller documents for that master: one for a staggered master that does
/// not read `tau_time`, none otherwise.
#[test]
fn closed_loops_warn_as_documented() {
    let target = fmi2_target();
    for (name, master, stamped, warnings) in CLOSED_LOOPS {
        let calls = closed_loop_calls(master, stamped);
        let (result, trace) = run_traced(&target.api, target.info(), &calls, &target.options);
        if let Err(f) = result {
            panic!("{name}:\n{f}");
        }
        let steps: Vec<&String> = trace
            .iter()
            .filter(|l| l.starts_with('#') && !l.contains(" check.") && l.contains(" fmi2DoStep("))
            .collect();
        let warned = steps.iter().filter(|l| l.ends_with("-> Warning")).count();
        let ok = steps.iter().filter(|l| l.ends_with("-> OK")).count();
        assert_eq!(
            (ok, warned),
            (master.points() - warnings, warnings),
            "{name}: (OK, Warning) steps\n{}",
            trace.join("\n")
        );
    }
}

/// The controller's own rules: (name, calls, substrings that must appear in the trace, in
/// order).
fn controller_sequences() -> Vec<Sequence> {
    let mut all = rule_sequences();
    all.extend(closed_loop_sequences());
    all
}

/// The sequences of the controller's documented rules.
fn rule_sequences() -> Vec<Sequence> {
    vec![
        (
            "controller_positive_parameters",
            vec![
                set_real(A, &[(vr::LAMBDA1, 0.0)]),
                reset(A),
                set_real(A, &[(vr::N, 0.0)]),
                reset(A),
                set_real(A, &[(vr::LAMBDA2, -1.0)]),
                reset(A),
                set_int(&[(vr::N1, 2)]),
                reset(A),
                set_int(&[(vr::N2, 7)]),
                reset(A),
                set_int(&[(vr::MODE, 3)]),
                reset(A),
                set_real(A, &[(vr::LAMBDA1, 0.02), (vr::N, 50.0)]),
                set_int(&[(vr::N1, 6), (vr::STRUCTURE, 2)]),
                init(A, true),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1, vr::TAU2, vr::MODEL_THETA1]),
                get(Ty::Integer, &[vr::N1, vr::MODE, vr::STRUCTURE]),
                check(A),
            ],
            vec![
                "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK", "-> Error", "-> OK",
                "-> Error", "-> OK", "-> Error", "-> OK", "-> OK", "-> OK",
            ],
        ),
        (
            "controller_singular_nominal_model",
            vec![
                set_real(A, &[(vr::L1, 0.0), (vr::H1, 0.0)]),
                init(A, false),
                get(Ty::Real, &[vr::TAU1]),
                check(A),
            ],
            vec!["fmi2ExitInitializationMode(slot Some(0)) -> Error"],
        ),
        (
            "controller_input_bounds",
            vec![
                init(A, false),
                set_real(A, &[(vr::THETA1, 1e7)]),
                reset(A),
                init(A, false),
                set_real(A, &[(vr::THETA1, 1e6), (vr::THETA2, -1e6)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                step(A, 1e-3),
                check(A),
            ],
            vec![
                "[(1, Real(10000000.0))], nvr 1, values array) -> Error",
                "nvr 2, values array) -> OK",
            ],
        ),
        (
            "controller_pid_external_reference",
            vec![
                set_int(&[(vr::MODE, 2), (vr::REFERENCE, 2)]),
                set_real(A, &[(vr::THETA1_REF, 0.5), (vr::KP1, 2.0)]),
                init(A, true),
                set_real(A, &[(vr::THETA1, 0.1), (vr::THETA2_REF, -0.2)]),
                get(
                    Ty::Real,
                    &[vr::TAU1, vr::THETA1_REF_FILTERED, vr::TR1_EFFECTIVE],
                ),
                step(A, 0.01),
                step(A, 0.5),
                status(StatusFn::Real, 2),
                Call::Terminate { inst: A },
                check(A),
            ],
            vec!["h 0.5, false) -> OK", "fmi2Terminate(slot Some(0)) -> OK"],
        ),
        (
            // theta1_ref/theta2_ref set non-zero while reference = 1 (the internal step):
            // the next step warns, once per run (a new run warns again); zero does not.
            "controller_ignored_reference_warns_once_per_run",
            vec![
                init(A, true),
                set_real(A, &[(vr::THETA1_REF, -0.0), (vr::THETA2_REF, 0.0)]),
                step(A, 1e-3),
                set_real(A, &[(vr::THETA1_REF, 0.03)]),
                step(A, 1e-3),
                set_real(A, &[(vr::THETA1_REF, 0.0), (vr::THETA2_REF, -0.02)]),
                step(A, 1e-3),
                Call::GetFmuState {
                    inst: A,
                    slot: fmi2_conformance::input::SlotArg::Holding(
                        fmi2_conformance::input::StateRef::Null,
                    ),
                },
                reset(A),
                set_real(A, &[(vr::THETA2_REF, -0.02)]),
                init(A, true),
                step(A, 1e-3),
                step(A, 1e-3),
                // The FMU state of the first run remembers that it warned.
                Call::SetFmuState {
                    inst: A,
                    state: fmi2_conformance::input::StateRef::Live(0),
                },
                step(A, 1e-3),
                check(A),
            ],
            vec![
                "t 0.0, h 0.001, false) -> OK",
                "t 0.001, h 0.001, false) -> Warning",
                "t 0.002, h 0.001, false) -> OK",
                "t 0.0, h 0.001, false) -> Warning",
                "t 0.001, h 0.001, false) -> OK",
                "t 0.003, h 0.001, false) -> OK",
            ],
        ),
        (
            // A pinned algorithm never warns about the order of the calls, whatever it is.
            "controller_pinned_algorithm_ignores_the_order",
            vec![
                set_int(&[(vr::MASTER_ALGORITHM, 2)]),
                init(A, true),
                set_real(A, &[(vr::THETA1, 0.001)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                step(A, 1e-3),
                set_real(A, &[(vr::THETA1, 0.002)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                set_real(A, &[(vr::THETA1, 0.003)]),
                step(A, 1e-3),
                reset(A),
                set_int(&[(vr::MASTER_DELAY, 0)]),
                init(A, true),
                set_real(A, &[(vr::THETA1, 0.001)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                set_real(A, &[(vr::THETA1, 0.002)]),
                step(A, 1e-3),
                set_real(A, &[(vr::THETA1, 0.003)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU2]),
                step(A, 1e-3),
                check(A),
            ],
            vec![
                "t 0.002, h 0.001, false) -> OK",
                "t 0.001, h 0.001, false) -> OK",
                "t 0.002, h 0.001, false) -> OK",
            ],
        ),
        (
            // Automatic: the first point is not classified (masters read the outputs there
            // to record them); read-set-read goes with either order; read-then-set after
            // set-then-read (or the reverse) warns once. The angles and the reference stay
            // zero, so the torques do not change and the angles' response cannot vote.
            "controller_order_change_warns_once",
            vec![
                init(A, true),
                get(Ty::Real, &[vr::TAU1]),
                set_real(A, &[(vr::THETA1, 0.0)]),
                get(Ty::Real, &[vr::TAU2]),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1]),
                set_real(A, &[(vr::THETA1, 0.0)]),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1]),
                set_real(A, &[(vr::THETA2, 0.0)]),
                get(Ty::Real, &[vr::TAU1]),
                step(A, 1e-3),
                set_real(A, &[(vr::THETA1, 0.0)]),
                get(Ty::Real, &[vr::TAU1, vr::TAU_TIME]),
                step(A, 1e-3),
                get(Ty::Real, &[vr::TAU1]),
                set_real(A, &[(vr::THETA1, 0.0)]),
                step(A, 1e-3),
                set_real(A, &[(vr::THETA1, 0.0)]),
                get(Ty::Real, &[vr::TAU1]),
                step(A, 1e-3),
                check(A),
            ],
            vec![
                "t 0.0, h 0.001, false) -> OK",
                "t 0.001, h 0.001, false) -> OK",
                "t 0.002, h 0.001, false) -> OK",
                "h 0.001, false) -> Warning",
                "h 0.001, false) -> OK",
                "h 0.001, false) -> OK",
            ],
        ),
    ]
}

/// A step of any positive size is calm: down to the smallest positive `f64` (the one-step
/// predictor, built in the default automatic mode, carries the rate through the model over a
/// step too short to read it from: `src/predictor.rs`, `MIN_ANCHORED_STEP`).
#[test]
fn a_tiny_step_succeeds() {
    let target = fmi2_target();
    let strict = Options {
        rules: &rules::RULES,
        model_exchange: Some(fmi2_conformance::me_api!(controller_fmu)),
        ..Options::default()
    };
    let calls = [
        init(A, true),
        step(A, 5e-324),
        step(A, 1e-200),
        step(A, 1e-3),
        check(A),
    ];
    if let (Err(f), _) = run_traced(&target.api, target.info(), &calls, &strict) {
        panic!("{f}");
    }
}
