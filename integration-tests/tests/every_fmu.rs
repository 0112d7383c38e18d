//! What every FMU of the registry (`fmu_registry::FMUS`) guarantees alike, checked on its
//! packaged archive, so that a new registry entry is covered without editing this file (the
//! Python side of the same: `integration-tests/python/test_registry.py`).

use integration_tests::archive;
use scara_master::{Fmu, archive::FMUS};

/// The linux64 library of each archive defines exactly the FMI 2.0 functions of the
/// interfaces its `modelDescription.xml` declares as dynamic symbols, nothing else (`nm -D
/// --defined-only`; the win64 DLLs: `win64.rs`): 44 for one with `<ModelExchange>` and
/// `<CoSimulation>`, 34 for a Co-Simulation-only one (a new FMU of `cargo xtask new-fmu`,
/// whose self-test runs this test on the copy of the workspace with it). The three SCARA FMUs
/// declare both (issue 28).
#[test]
fn every_shipped_library_exports_exactly_the_functions_of_its_interfaces() {
    // The lists (34 and 10 distinct names: `archive`'s own test) are what
    // `check_fmi2_exports` compares each library's dynamic symbols with.
    for p in FMUS {
        let fmu = Fmu::packaged(p.id()).unwrap();
        let lib = fmu.shared_library().unwrap();
        let suffix = format!("binaries/linux64/{}.so", p.id());
        assert!(lib.ends_with(&suffix), "{}", lib.display());
        let me = fmu.has_model_exchange();
        let xml = fmu.model_description_xml().unwrap();
        assert_eq!(xml.contains("<ModelExchange"), me, "{}", p.id());
        if ["ScaraPlant", "ScaraController", "ScaraTrajectory"].contains(&p.id()) {
            assert!(me, "{}: ships Model Exchange and Co-Simulation", p.id());
        }
        archive::check_fmi2_exports(&lib, me).unwrap_or_else(|e| panic!("{}: {e}", p.id()));
    }
}
