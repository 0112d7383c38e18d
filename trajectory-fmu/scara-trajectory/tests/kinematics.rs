//! The trajectory's physics against truths from outside the code: the forward kinematics of
//! the paper (eqs 5-6), the path geometry and the quintic time law written out here again,
//! finite differences of the angles, and the annulus computed point by point.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use fmi2_export::{CoSimModel, ModelError, StateReader, StateWriter, VariableAccess, at_start};
use scara_trajectory::ScaraTrajectory;
use scara_trajectory::variables::{elbow, path_kind, vr};

/// Table 2 half-lengths (m).
const L1: f64 = 0.070;
const L2: f64 = 0.056;

/// Eqs 5-6 with link lengths 2 l1, 2 l2.
fn fk(theta: [f64; 2]) -> [f64; 2] {
    [
        2.0 * L1 * theta[0].sin() + 2.0 * L2 * theta[1].sin(),
        2.0 * L1 * theta[0].cos() + 2.0 * L2 * theta[1].cos(),
    ]
}

fn s_law(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5)
}

/// The default start point: θ = (0, π/2).
const P0: [f64; 2] = [0.112, 0.140];

/// A model at its start values with these Real and Integer parameters, initialized at t = 0.
fn model(reals: &[(u32, f64)], ints: &[(u32, i32)]) -> Result<ScaraTrajectory, String> {
    let mut m: ScaraTrajectory = at_start()?;
    for &(v, x) in reals {
        m.set_real(v, x).expect("settable");
    }
    for &(v, x) in ints {
        m.set_integer(v, x).expect("settable");
    }
    // The ranges of the variable table, as fmi2SetReal/fmi2SetInteger apply them (the path's
    // constructor relies on them), then the path's own checks.
    fmi2_export::exports::check_settable_values(&mut m)?;
    m.exit_initialization(0.0).map_err(|e| match e {
        ModelError::Error(s) | ModelError::Discard(s) => s,
    })?;
    Ok(m)
}

/// `[θ1, θ2, ω1, ω2, x, y]` at time `t` (a fresh step from 0 to t, as a master would do it).
fn at(m: &ScaraTrajectory, t: f64) -> [f64; 6] {
    let mut m = m.clone();
    if t > 0.0 {
        m.do_step(0.0, t).expect("step");
    }
    [
        vr::THETA1_REF,
        vr::THETA2_REF,
        vr::OMEGA1_REF,
        vr::OMEGA2_REF,
        vr::X_REF,
        vr::Y_REF,
    ]
    .map(|v| m.get_real(v).unwrap())
}

fn line(end: [f64; 2]) -> Result<ScaraTrajectory, String> {
    model(
        &[(vr::X_END, end[0]), (vr::Y_END, end[1])],
        &[(vr::PATH, path_kind::LINE)],
    )
}

fn circle(center: [f64; 2], turns: f64) -> Result<ScaraTrajectory, String> {
    model(
        &[
            (vr::X_CENTER, center[0]),
            (vr::Y_CENTER, center[1]),
            (vr::TURNS, turns),
        ],
        &[(vr::PATH, path_kind::CIRCLE)],
    )
}

/// The line's point at t (t_start 0.1, duration 0.5), from the definition.
fn line_point(end: [f64; 2], t: f64) -> [f64; 2] {
    let s = s_law((t - 0.1) / 0.5);
    [P0[0] + s * (end[0] - P0[0]), P0[1] + s * (end[1] - P0[1])]
}

/// The circle's point at t (t_start 0.1, period 1), from the definition.
fn circle_point(c: [f64; 2], turns: f64, t: f64) -> [f64; 2] {
    let radius = (P0[0] - c[0]).hypot(P0[1] - c[1]);
    let a0 = (P0[1] - c[1]).atan2(P0[0] - c[0]);
    let a = a0 + TAU * turns * s_law((t - 0.1) / turns);
    [c[0] + radius * a.cos(), c[1] + radius * a.sin()]
}

/// A circle around a center near the base: it encloses the origin, so the arm turns once
/// around per turn (θ1 and θ2 wind by −2π: counter-clockwise in x-y is decreasing angle from
/// the y axis towards x).
const AROUND_BASE: [f64; 2] = [0.02, 0.03];
const DEFAULT_CENTER: [f64; 2] = [0.092, 0.140];

fn times(t_end: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |k| t_end * k as f64 / n as f64)
}

fn assert_close(a: [f64; 2], b: [f64; 2], tol: f64, what: &str) {
    let d = (a[0] - b[0]).hypot(a[1] - b[1]);
    assert!(d <= tol, "{what}: {a:?} vs {b:?} ({d:e})");
}

#[test]
fn the_defaults_pass_for_every_path() {
    for path in [path_kind::HOLD, path_kind::LINE, path_kind::CIRCLE] {
        let m = model(&[], &[(vr::PATH, path)]).unwrap();
        let y = at(&m, 0.0);
        assert_eq!([y[0], y[1]], [0.0, FRAC_PI_2]);
        assert_close([y[4], y[5]], P0, 1e-15, "start point");
    }
}

#[test]
fn hold_stays_at_the_start_pose() {
    let m = model(&[(vr::THETA1_START, 0.3), (vr::THETA2_START, 1.4)], &[]).unwrap();
    for t in times(3.0, 30) {
        let y = at(&m, t);
        assert_eq!(y[..4], [0.3, 1.4, 0.0, 0.0]);
        assert_close([y[4], y[5]], fk([0.3, 1.4]), 1e-15, "tip");
    }
}

#[test]
fn forward_kinematics_of_the_angles_is_the_path_point() {
    let end = [0.162, 0.140];
    let m = line(end).unwrap();
    for t in times(0.8, 800) {
        let y = at(&m, t);
        let p = line_point(end, t);
        assert_close(fk([y[0], y[1]]), p, 1e-12, &format!("line FK at {t}"));
        assert_close([y[4], y[5]], p, 1e-12, &format!("line x_ref at {t}"));
    }
    // A long diagonal line, and a line across the y axis (φ crosses 0).
    for end in [[-0.05, 0.2], [0.0, 0.09], [-0.15, 0.05]] {
        let m = line(end).unwrap();
        for t in times(0.8, 400) {
            let y = at(&m, t);
            assert_close(fk([y[0], y[1]]), line_point(end, t), 1e-12, "line FK");
        }
    }
    for (c, turns) in [
        (DEFAULT_CENTER, 1.0),
        (AROUND_BASE, 2.5),
        (DEFAULT_CENTER, 0.3),
    ] {
        let m = circle(c, turns).unwrap();
        for t in times(0.2 + turns, 1000) {
            let y = at(&m, t);
            let p = circle_point(c, turns, t);
            assert_close(fk([y[0], y[1]]), p, 1e-12, &format!("circle FK at {t}"));
            assert_close([y[4], y[5]], p, 1e-12, &format!("circle x_ref at {t}"));
        }
    }
}

#[test]
fn angles_are_continuous_and_keep_the_branch() {
    for m in [
        line([-0.15, 0.05]).unwrap(),
        circle(AROUND_BASE, 2.5).unwrap(),
        circle(DEFAULT_CENTER, 1.0).unwrap(),
    ] {
        let mut last = at(&m, 0.0);
        for t in times(3.0, 3000).skip(1) {
            let y = at(&m, t);
            // 1 ms steps: a jump of 2π or a branch switch would be far above 0.1 rad.
            for k in 0..2 {
                assert!(
                    (y[k] - last[k]).abs() < 0.1,
                    "jump at {t}: {last:?} -> {y:?}"
                );
            }
            let q = y[1] - y[0];
            assert!(q.sin() > 0.0, "branch switched at {t}");
            last = y;
        }
    }
}

/// Central differences of the angles converge to the reported rates with order 2.
#[test]
fn rates_are_the_derivatives_of_the_angles() {
    let cases: Vec<(ScaraTrajectory, Vec<f64>)> = vec![
        (line([0.162, 0.140]).unwrap(), vec![0.15, 0.3, 0.35, 0.5]),
        (line([-0.15, 0.05]).unwrap(), vec![0.2, 0.35, 0.55]),
        (
            circle(DEFAULT_CENTER, 1.0).unwrap(),
            vec![0.2, 0.5, 0.8, 1.0],
        ),
        (circle(AROUND_BASE, 2.5).unwrap(), vec![0.4, 1.3, 2.2]),
    ];
    for (m, ts) in &cases {
        for &t in ts {
            let y = at(m, t);
            let err = |h: f64| {
                let (a, b) = (at(m, t + h), at(m, t - h));
                let e1 = ((a[0] - b[0]) / (2.0 * h) - y[2]).abs();
                let e2 = ((a[1] - b[1]) / (2.0 * h) - y[3]).abs();
                e1.max(e2)
            };
            let (e_h, e_h2) = (err(4e-3), err(2e-3));
            assert!(e_h < 1e-2 * (1.0 + y[2].abs() + y[3].abs()), "t {t}: {e_h}");
            let ratio = e_h / e_h2;
            assert!(
                (3.0..5.0).contains(&ratio),
                "t {t}: errors {e_h:e}, {e_h2:e}, ratio {ratio}"
            );
        }
    }
}

#[test]
fn rest_before_the_start_and_after_the_end() {
    let end = [0.162, 0.140];
    let m = line(end).unwrap();
    for t in [0.0, 0.05, 0.1] {
        let y = at(&m, t);
        assert_eq!(y[..4], [0.0, FRAC_PI_2, 0.0, 0.0], "before t_start, {t}");
    }
    for t in [0.6, 0.7, 5.0] {
        let y = at(&m, t);
        assert_eq!(y[2..4], [0.0, 0.0], "after the end, {t}");
        assert_close([y[4], y[5]], end, 1e-15, "end point");
        assert_close(fk([y[0], y[1]]), end, 1e-12, "end pose");
    }
    // Continuous at t_start and at the end (quintic: displacement ~ (Δt)³).
    for t in [0.1, 0.6] {
        let (a, b) = (at(&m, t - 1e-5), at(&m, t + 1e-5));
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() < 1e-6, "jump at {t}: {a:?} {b:?}");
        }
    }
    // Circles end at the start point; around the base the angles have wound by −2π per
    // turn, otherwise they are back at the start pose.
    for (c, winding) in [(DEFAULT_CENTER, 0.0), (AROUND_BASE, -TAU)] {
        let m = circle(c, 2.0).unwrap();
        for t in [2.1, 2.5, 10.0] {
            let y = at(&m, t);
            assert_eq!(y[2..4], [0.0, 0.0]);
            assert_close([y[4], y[5]], P0, 1e-12, "circle end point");
            assert!((y[0] - 2.0 * winding).abs() < 1e-9, "{y:?}");
            assert!((y[1] - (FRAC_PI_2 + 2.0 * winding)).abs() < 1e-9, "{y:?}");
        }
        for t in [0.1, 2.1] {
            let (a, b) = (at(&m, t - 1e-5), at(&m, t + 1e-5));
            for k in 0..4 {
                assert!((a[k] - b[k]).abs() < 1e-6, "jump at {t}: {a:?} {b:?}");
            }
        }
    }
}

/// The numbers of "… at t = T s, point (X, Y) m …" after `after`.
fn time_and_point(msg: &str, after: &str) -> (f64, [f64; 2]) {
    let rest = &msg[msg.find(after).unwrap_or_else(|| panic!("{msg}")) + after.len()..];
    let num = |s: &str| -> f64 {
        let end = s
            .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
            .unwrap_or(s.len());
        s[..end].parse().unwrap_or_else(|_| panic!("{s}"))
    };
    let t = num(&rest[rest.find("t = ").unwrap() + 4..]);
    let p = &rest[rest.find("point (").unwrap() + 7..];
    let x = num(p);
    let y = num(&p[p.find(", ").unwrap() + 2..]);
    (t, [x, y])
}

const OUTER: f64 = 2.0 * L1 + 2.0 * L2 - 0.001;
const INNER: f64 = 2.0 * L1 - 2.0 * L2 + 0.001;

#[test]
fn a_line_out_of_reach_is_refused_with_time_and_point() {
    let end = [0.30, 0.14];
    let msg = line(end).unwrap_err();
    assert!(msg.contains("leaves the workspace"), "{msg}");
    assert!(msg.contains("> L1 + L2 - margin"), "{msg}");
    // The first point outside: on the path at that time, on the bound.
    let (t, p) = time_and_point(&msg, "leaves the workspace");
    assert!(t > 0.1 && t < 0.6, "{msg}");
    assert_close(p, line_point(end, t), 2e-6, "crossing point on the path");
    assert!((p[0].hypot(p[1]) - OUTER).abs() < 2e-6, "{msg}");
    // The farthest point violates the bound.
    let (t, p) = time_and_point(&msg, "farthest out");
    assert!((0.1..=0.6).contains(&t), "{msg}");
    assert!(p[0].hypot(p[1]) > OUTER, "{msg}");
}

#[test]
fn a_line_through_the_inner_hole_is_refused_though_its_ends_are_inside() {
    let end: [f64; 2] = [-0.14, -0.112];
    assert!(end[0].hypot(end[1]) > INNER && end[0].hypot(end[1]) < OUTER);
    let msg = line(end).unwrap_err();
    assert!(msg.contains("< |L1 - L2| + margin"), "{msg}");
    let (t, p) = time_and_point(&msg, "leaves the workspace");
    assert!(t > 0.1 && t < 0.6, "{msg}");
    assert_close(p, line_point(end, t), 2e-6, "crossing point on the path");
    let (t, p) = time_and_point(&msg, "farthest out");
    assert!(t > 0.1 && t < 0.6, "{msg}");
    assert!(p[0].hypot(p[1]) < INNER, "{msg}");
    assert_close(p, line_point(end, t), 2e-6, "closest point on the path");
}

#[test]
fn circles_out_of_reach_are_refused() {
    // Center beyond the start point: the far side of the circle is out of reach.
    let msg = circle([0.15, 0.17], 1.0).unwrap_err();
    assert!(msg.contains("> L1 + L2 - margin"), "{msg}");
    let (t, p) = time_and_point(&msg, "farthest out");
    assert!((0.1..=1.1).contains(&t), "{msg}");
    assert!(p[0].hypot(p[1]) > OUTER, "{msg}");
    assert_close(p, circle_point([0.15, 0.17], 1.0, t), 2e-6, "on the circle");
    // A circle through the base.
    let msg = circle([0.056, 0.070], 1.0).unwrap_err();
    assert!(msg.contains("< |L1 - L2| + margin"), "{msg}");
}

/// A tiny deterministic generator (xorshift) for many random paths.
fn rand(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// The exact check against dense sampling: whatever the samples find outside is refused, and
/// a refused path's farthest point is outside.
#[test]
fn the_workspace_check_agrees_with_dense_sampling() {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let (mut refused, mut passed) = (0, 0);
    for k in 0..400 {
        let a = [rand(&mut seed) * 0.6 - 0.3, rand(&mut seed) * 0.6 - 0.3];
        let (result, point): (_, Box<dyn Fn(f64) -> [f64; 2]>) = if k % 2 == 0 {
            (
                line(a),
                Box::new(move |u| [P0[0] + u * (a[0] - P0[0]), P0[1] + u * (a[1] - P0[1])]),
            )
        } else {
            let turns = 0.2 + 2.0 * rand(&mut seed);
            let radius = (P0[0] - a[0]).hypot(P0[1] - a[1]);
            let a0 = (P0[1] - a[1]).atan2(P0[0] - a[0]);
            (
                circle(a, turns),
                Box::new(move |u| {
                    let al = a0 + TAU * turns * u;
                    [a[0] + radius * al.cos(), a[1] + radius * al.sin()]
                }),
            )
        };
        let outside = (0..=20_000).any(|i| {
            let p = point(i as f64 / 20_000.0);
            let r = p[0].hypot(p[1]);
            !(INNER..=OUTER).contains(&r)
        });
        match result {
            Ok(_) => {
                assert!(
                    !outside,
                    "path {k} to/around {a:?} passed but leaves the annulus"
                );
                passed += 1;
            }
            Err(msg) => {
                assert!(
                    msg.contains("leaves the workspace") || msg.contains("radius"),
                    "{msg}"
                );
                if msg.contains("farthest out") {
                    let (_, p) = time_and_point(&msg, "farthest out");
                    let r = p[0].hypot(p[1]);
                    assert!(
                        !(INNER + 1e-6..=OUTER - 1e-6).contains(&r),
                        "{msg}: farthest point inside"
                    );
                }
                refused += 1;
            }
        }
    }
    assert!(
        refused > 50 && passed > 50,
        "{refused} refused, {passed} passed"
    );
}

#[test]
fn a_path_just_inside_the_bound_passes() {
    let r0 = P0[0].hypot(P0[1]);
    let end = P0.map(|v| v / r0 * (OUTER - 1e-9));
    let m = line(end).unwrap();
    let y = at(&m, 1.0);
    assert_close(fk([y[0], y[1]]), end, 1e-12, "near the outer bound");
    let end = P0.map(|v| v / r0 * (OUTER + 1e-9));
    assert!(line(end).is_err());
}

#[test]
fn an_elbow_without_the_start_pose_is_refused() {
    // Default start θ2 − θ1 = π/2: the positive branch.
    let msg = model(
        &[],
        &[(vr::PATH, path_kind::LINE), (vr::ELBOW, elbow::NEGATIVE)],
    )
    .unwrap_err();
    assert!(
        msg.contains("elbow = 2") && msg.contains("start pose"),
        "{msg}"
    );
    for e in [elbow::START, elbow::POSITIVE] {
        model(&[], &[(vr::PATH, path_kind::LINE), (vr::ELBOW, e)]).unwrap();
    }
    // A start pose on the negative branch: θ1 = π/2, θ2 = 0 (tip (0.14, 0.112)).
    let neg = [(vr::THETA1_START, FRAC_PI_2), (vr::THETA2_START, 0.0)];
    let msg = model(
        &neg,
        &[(vr::PATH, path_kind::CIRCLE), (vr::ELBOW, elbow::POSITIVE)],
    )
    .unwrap_err();
    assert!(msg.contains("elbow = 1"), "{msg}");
    for e in [elbow::START, elbow::NEGATIVE] {
        let c = [0.12, 0.112];
        let mut reals = neg.to_vec();
        reals.extend([(vr::X_CENTER, c[0]), (vr::Y_CENTER, c[1])]);
        let m = model(&reals, &[(vr::PATH, path_kind::CIRCLE), (vr::ELBOW, e)]).unwrap();
        let start = fk([FRAC_PI_2, 0.0]);
        let radius = (start[0] - c[0]).hypot(start[1] - c[1]);
        for t in times(1.2, 240) {
            let y = at(&m, t);
            assert!((y[1] - y[0]).sin() < 0.0, "negative branch at {t}");
            let p = fk([y[0], y[1]]);
            let d = (p[0] - c[0]).hypot(p[1] - c[1]);
            assert!((d - radius).abs() < 1e-12, "on the circle at {t}");
        }
    }
}

#[test]
fn a_stretched_start_pose_is_refused() {
    // θ1 = θ2: r = L1 + L2, beyond L1 + L2 − margin.
    let msg = model(&[(vr::THETA2_START, 0.0)], &[]).unwrap_err();
    assert!(
        msg.contains("start pose") && msg.contains("outside the workspace"),
        "{msg}"
    );
    assert!(msg.contains("> L1 + L2 - margin"), "{msg}");
}

#[test]
fn angles_start_exactly_at_the_start_parameters_whatever_their_turn() {
    // θ offset by whole turns: same tip, the outputs keep the given angles.
    let (a, b) = (0.2 + 2.0 * TAU, 1.9 - 3.0 * TAU);
    let m = model(
        &[(vr::THETA1_START, a), (vr::THETA2_START, b)],
        &[(vr::PATH, path_kind::LINE)],
    )
    .unwrap();
    let y = at(&m, 0.0);
    assert_eq!([y[0], y[1]], [a, b]);
    let z = at(&m, 0.1 + 1e-4);
    assert!((z[0] - a).abs() < 1e-6 && (z[1] - b).abs() < 1e-6, "{z:?}");
    let p0 = fk([a, b]);
    let end = [0.162, 0.140];
    for t in times(0.7, 70) {
        let y = at(&m, t);
        let s = s_law((t - 0.1) / 0.5);
        let p = [p0[0] + s * (end[0] - p0[0]), p0[1] + s * (end[1] - p0[1])];
        assert_close(fk([y[0], y[1]]), p, 1e-12, "FK");
        assert!(
            (y[0] - a).abs() < PI && (y[1] - b).abs() < PI,
            "same turn at {t}"
        );
    }
}

#[test]
fn bad_parameters_are_refused() {
    assert!(model(&[(vr::L1, 1e300)], &[]).is_err());
    assert!(model(&[(vr::MARGIN, 0.2)], &[]).is_err());
    // Angles so large that θ2 − θ1 is lost: the table bounds them.
    let msg = model(&[(vr::THETA1_START, -1e300)], &[]).unwrap_err();
    assert!(msg.contains("theta1_start"), "{msg}");
    assert!(msg.contains("below min = -1000000.0"), "{msg}");
    model(
        &[(vr::THETA1_START, 1e6 - 1.0), (vr::THETA2_START, 1e6)],
        &[],
    )
    .unwrap();
    let msg = model(
        &[(vr::TURNS, 1e-200), (vr::PERIOD, 1e-200)],
        &[(vr::PATH, 3)],
    )
    .unwrap_err();
    assert!(msg.contains("turns * period"), "{msg}");
}

#[test]
fn the_state_restores_the_time_and_rechecks_the_parameters() {
    let m = circle(AROUND_BASE, 2.5).unwrap();
    let mut stepped = m.clone();
    stepped.do_step(0.0, 0.7).unwrap();
    let mut w = StateWriter::default();
    stepped.write_state(&mut w);
    let bytes = w.into_bytes();
    let mut fresh = m.clone();
    fresh.read_state(&mut StateReader::new(&bytes)).unwrap();
    assert_eq!(at(&fresh, 0.0)[..], at(&stepped, 0.0)[..]);
    assert_eq!(fresh.time(), 0.7);
    // The same state with parameters that leave the workspace is refused.
    let mut bad: ScaraTrajectory = at_start().unwrap();
    bad.set_integer(vr::PATH, path_kind::CIRCLE).unwrap();
    bad.set_real(vr::X_CENTER, 0.3).unwrap();
    assert!(bad.read_state(&mut StateReader::new(&bytes)).is_err());
    // A non-finite time is refused.
    let mut nan = bytes.clone();
    nan[..8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    assert!(fresh.read_state(&mut StateReader::new(&nan)).is_err());
}
