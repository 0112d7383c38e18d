//! Model Exchange of the trajectory, without any FMI code: the outputs are the closed forms at
//! the time set (the same values a Co-Simulation step to that time gives), and the time events
//! are where the motion starts and stops.

use fmi2_export::instance::at_start_for;
use fmi2_export::{CoSimModel, Interface, ModelExchange, VariableAccess};
use scara_trajectory::ScaraTrajectory;
use scara_trajectory::variables::{path_kind, vr};

fn model(interface: Interface) -> ScaraTrajectory {
    let mut m: ScaraTrajectory = at_start_for(interface).unwrap();
    m.set_integer(vr::PATH, path_kind::LINE).unwrap();
    m.set_real(vr::T_START, 0.2).unwrap();
    m.set_real(vr::DURATION, 0.5).unwrap();
    m.enter_initialization(0.0).unwrap();
    m.exit_initialization(0.0).unwrap();
    m
}

#[test]
fn outputs_follow_the_time_and_events_bound_the_motion() {
    let mut me = model(Interface::ModelExchange);
    let cs = model(Interface::CoSimulation);
    let outputs = [
        vr::THETA1_REF,
        vr::THETA2_REF,
        vr::OMEGA1_REF,
        vr::OMEGA2_REF,
    ];
    for t in [0.0, 0.1, 0.25, 0.4, 0.7, 0.9] {
        me.set_time(t).unwrap();
        let mut step = cs.clone();
        if t > 0.0 {
            step.do_step(0.0, t).unwrap();
        }
        for r in outputs {
            assert_eq!(me.get_real(r), step.get_real(r), "vr {r} at t = {t}");
        }
    }
    // The events: the start at 0.2 s, the stop at 0.7 s, then none.
    let mut m = model(Interface::ModelExchange);
    assert_eq!(
        m.new_discrete_states(0.0).unwrap().next_event_time,
        Some(0.2)
    );
    m.set_time(0.2).unwrap();
    assert_eq!(
        m.new_discrete_states(0.2).unwrap().next_event_time,
        Some(0.7)
    );
    m.set_time(0.7).unwrap();
    assert_eq!(m.new_discrete_states(0.7).unwrap().next_event_time, None);
}
