//! Model Exchange of the controller (`scara_controller::sampled`), without any FMI code: the
//! sampled-data semantics are those of a Gauss-Seidel co-simulation at `h = sample_period`.
//! The same angles fed to the model through the ME calls (time events, Event Mode reads,
//! outputs held in Continuous-Time Mode) and through the CS step (set, read, step) give the
//! same torques, bit for bit; the time events are the grid `t0 + k h` and `step_time`.

use fmi2_export::instance::at_start_for;
use fmi2_export::{CoSimModel, Interface, ModelExchange, VariableAccess};
use scara_controller::ScaraController;
use scara_controller::variables::{mode, structure, vr};

/// Angles a plant might show: smooth, different per joint (rad).
fn angles(t: f64) -> [f64; 2] {
    [0.4 * (1.0 - (-8.0 * t).exp()), 0.1 * (5.0 * t).sin()]
}

fn controller(
    interface: Interface,
    settings: &[(u32, f64)],
    ints: &[(u32, i32)],
) -> ScaraController {
    let mut c: ScaraController = at_start_for(interface).unwrap();
    for &(r, v) in settings {
        c.set_real(r, v).unwrap();
    }
    for &(r, v) in ints {
        c.set_integer(r, v).unwrap();
    }
    c.enter_initialization(0.0).unwrap();
    c.exit_initialization(0.0).unwrap();
    c
}

/// The torques of `n` Gauss-Seidel co-simulation steps of size `h`: set the angles at
/// `t_k = k h`, read, step.
fn cosimulation(settings: &[(u32, f64)], ints: &[(u32, i32)], h: f64, n: usize) -> Vec<[f64; 2]> {
    let mut c = controller(Interface::CoSimulation, settings, ints);
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            let [y1, y2] = angles(t);
            c.set_real(vr::THETA1, y1).unwrap();
            c.set_real(vr::THETA2, y2).unwrap();
            let tau = [c.get_real(vr::TAU1).unwrap(), c.get_real(vr::TAU2).unwrap()];
            c.do_step(t, h).unwrap();
            tau
        })
        .collect()
}

/// The torques at the first `n` time events of the ME interface, with the event protocol of
/// an importer (the first event is the one after initialization), and the event times.
fn model_exchange(
    settings: &[(u32, f64)],
    ints: &[(u32, i32)],
    n: usize,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut c = controller(Interface::ModelExchange, settings, ints);
    let mut t = 0.0;
    let (mut taus, mut times) = (Vec::new(), Vec::new());
    for k in 0..n {
        if k > 0 {
            c.set_time(t).unwrap();
            c.enter_event_mode(t);
        }
        let [y1, y2] = angles(t);
        c.set_real(vr::THETA1, y1).unwrap();
        c.set_real(vr::THETA2, y2).unwrap();
        let update = c.new_discrete_states(t).unwrap();
        assert!(!update.new_discrete_states_needed && !update.terminate_simulation);
        let tau = [c.get_real(vr::TAU1).unwrap(), c.get_real(vr::TAU2).unwrap()];
        c.enter_continuous_time_mode(t).unwrap();
        // Held between the events, whatever the angles do.
        let next = update.next_event_time.expect("a next sample");
        let mid = 0.5 * (t + next);
        c.set_time(mid).unwrap();
        c.set_real(vr::THETA1, 1.0).unwrap();
        assert_eq!(
            [c.get_real(vr::TAU1).unwrap(), c.get_real(vr::TAU2).unwrap()],
            tau,
            "held at t = {mid}"
        );
        // The stamp is the sample's (the model's own time, `t_{k-1} + h` as after a CS step).
        assert!((c.get_real(vr::TAU_TIME).unwrap() - t).abs() <= 1e-12);
        taus.push(tau);
        times.push(t);
        t = next;
    }
    (taus, times)
}

#[test]
fn imc_and_pid_sample_as_a_gauss_seidel_master_does() {
    let h = 1e-3;
    for ints in [
        vec![(vr::MODE, mode::IMC)],
        vec![(vr::MODE, mode::PID)],
        // IMC with the literal structure (internal model) and n = 3 (feedthrough).
        vec![
            (vr::MODE, mode::IMC),
            (vr::STRUCTURE, structure::LITERAL),
            (vr::N1, 3),
            (vr::N2, 3),
        ],
        // The master settings mean nothing in ME: a Jacobi setting changes nothing there.
        vec![(vr::MODE, mode::IMC), (vr::MASTER_DELAY, 1)],
    ] {
        let cs_ints: Vec<(u32, i32)> = ints
            .iter()
            .copied()
            .filter(|&(r, _)| r != vr::MASTER_DELAY)
            .collect();
        let cs = cosimulation(&[], &cs_ints, h, 300);
        let (me, times) = model_exchange(&[], &ints, 300);
        for (k, t) in times.iter().enumerate() {
            assert_eq!(*t, k as f64 * h, "event {k}");
        }
        assert_eq!(me, cs, "{ints:?}");
    }
}

#[test]
fn the_events_are_the_sample_grid_and_step_time() {
    // h = 2 ms from t0 = 0, the step at 5 ms (between two grid points).
    let settings = [(vr::SAMPLE_PERIOD, 2e-3), (vr::STEP_TIME, 5e-3)];
    let (_, times) = model_exchange(&settings, &[], 6);
    assert_eq!(times, [0.0, 2e-3, 4e-3, 5e-3, 6e-3, 8e-3]);
    // A step on the grid adds no event.
    let settings = [(vr::SAMPLE_PERIOD, 2e-3), (vr::STEP_TIME, 4e-3)];
    let (_, times) = model_exchange(&settings, &[], 4);
    assert_eq!(times, [0.0, 2e-3, 4e-3, 6e-3]);
}

#[test]
fn an_event_between_samples_keeps_the_outputs_held() {
    let mut c = controller(Interface::ModelExchange, &[], &[(vr::MODE, mode::PID)]);
    c.set_real(vr::THETA1, 0.1).unwrap();
    let next = c.new_discrete_states(0.0).unwrap().next_event_time.unwrap();
    let tau = c.get_real(vr::TAU1).unwrap();
    c.enter_continuous_time_mode(0.0).unwrap();
    // Another FMU's event at half the period: the hold stays, the next event is the sample.
    let mid = 0.5 * next;
    c.set_time(mid).unwrap();
    c.enter_event_mode(mid);
    c.set_real(vr::THETA1, 0.3).unwrap();
    assert_eq!(c.get_real(vr::TAU1).unwrap(), tau);
    assert_eq!(
        c.new_discrete_states(mid).unwrap().next_event_time,
        Some(next)
    );
    c.enter_continuous_time_mode(mid).unwrap();
    // At the sample the torques follow the angles set there (PID: direct feedthrough).
    c.set_time(next).unwrap();
    c.enter_event_mode(next);
    let before = c.get_real(vr::TAU1).unwrap();
    c.set_real(vr::THETA1, 0.5).unwrap();
    assert_ne!(c.get_real(vr::TAU1).unwrap(), before);
    // Passing a sample without an event is refused.
    let mut late = controller(Interface::ModelExchange, &[], &[]);
    late.new_discrete_states(0.0).unwrap();
    late.enter_continuous_time_mode(0.0).unwrap();
    late.set_time(0.0025).unwrap();
    late.enter_event_mode(0.0025);
    assert!(late.new_discrete_states(0.0025).is_err());

    // Nor is moving the time past the next sample within Event Mode: a clear refusal, not
    // an internal error (found by the controller_calls fuzz target).
    let mut skipped = controller(Interface::ModelExchange, &[], &[]);
    skipped.set_time(1e100).unwrap();
    let e = skipped.new_discrete_states(1e100).unwrap_err();
    assert!(format!("{e:?}").contains("was passed"), "{e:?}");
    // Moving it onto the next sample within Event Mode is an update there: the next event is
    // the sample after it.
    let mut moved = controller(Interface::ModelExchange, &[], &[]);
    let first = moved
        .new_discrete_states(0.0)
        .unwrap()
        .next_event_time
        .unwrap();
    moved.set_time(first).unwrap();
    let after = moved
        .new_discrete_states(first)
        .unwrap()
        .next_event_time
        .unwrap();
    assert!(after > first, "{after} after {first}");
}
