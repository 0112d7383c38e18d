//! Zero allocation per `fmi3DoStep` of ScaraPlant (with the `fmi3SetFloat64` of its inputs
//! and the `fmi3GetFloat64` of its outputs) and per Model Exchange integrator step, through
//! its exported `fmi3*` functions, counted by `fmi2_conformance::alloc_count`.

fmi2_conformance::fmi3_zero_alloc_tests!(
    plant_fmu_fmi3,
    info = &scara_plant::variables::PLANT,
    model_exchange = true,
);
