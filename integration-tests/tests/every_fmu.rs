//! What every FMU of the registry (`fmu_registry::FMUS`) guarantees alike, checked on its
//! packaged archive, so that a new registry entry is covered without editing this file (the
//! Python side of the same: `integration-tests/python/test_registry.py`).

use integration_tests::archive;
use scara_master::{Fmu, archive::FMUS};

/// The linux64 library of each archive defines exactly the 34 FMI 2.0 functions as dynamic
/// symbols, nothing else (`nm -D --defined-only`; the win64 DLLs: `win64.rs`).
#[test]
fn every_shipped_library_exports_exactly_the_34_functions() {
    // The list (34 distinct names: `fmi2-loader`'s own test) is what `check_fmi2_exports`
    // compares each library's dynamic symbols with.
    for p in FMUS {
        let fmu = Fmu::packaged(p.id()).unwrap();
        let lib = fmu.shared_library().unwrap();
        let suffix = format!("binaries/linux64/{}.so", p.id());
        assert!(lib.ends_with(&suffix), "{}", lib.display());
        archive::check_fmi2_exports(&lib).unwrap_or_else(|e| panic!("{}: {e}", p.id()));
    }
}
