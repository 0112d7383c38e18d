//! The co-simulation hot path of ScaraTrajectory allocates nothing: every Real input set,
//! every Real output read, `fmi2DoStep`, 2000 steps and new step sizes without touching the
//! heap; nor does its Model Exchange loop (SetTime, the event iterations at its time events,
//! every output read) (`fmi2_conformance::zero_alloc_tests!`, fmi2-conformance/src/scaffold.rs).

fmi2_conformance::zero_alloc_tests!(
    trajectory_fmu,
    info = &scara_trajectory::variables::TRAJECTORY,
    model_exchange = true
);
