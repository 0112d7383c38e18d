//! Zero allocation per `fmi3DoStep` of ScaraController (with the `fmi3SetFloat64` of its inputs
//! and the `fmi3GetFloat64` of its outputs) and per Model Exchange integrator step, through
//! its exported `fmi3*` functions, counted by `fmi2_conformance::alloc_count`.

fmi2_conformance::fmi3_zero_alloc_tests!(
    controller_fmu_fmi3,
    info = &scara_controller::variables::CONTROLLER,
    model_exchange = true,
);
