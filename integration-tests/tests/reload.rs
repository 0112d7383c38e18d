//! Reloading after `dlclose` (docs/design/fmi2-export.md §7): the importer loads an FMU's library per
//! instance and unloads it when the last instance of it is dropped, so a run, a drop and a new
//! run go through `dlclose` and `dlopen` again. Every run must equal the first one bit for bit,
//! and the library must really be gone in between (a Rust `cdylib` that registered a
//! thread-local destructor would be pinned in memory by glibc and never unloaded).

use scara_master::{CoupledRow, Fmu, ensure_fmus, run_coupled};

const H: f64 = 1e-3;
const STOP: f64 = 0.3;
const RELOADS: usize = 10;
const PARAMS: &[(&str, f64)] = &[("plant.m2", 0.07), ("controller.step_time", 0.05)];

fn bits(rows: &[CoupledRow]) -> Vec<[u64; 5]> {
    rows.iter().map(CoupledRow::to_bits).collect()
}

/// The lines of `/proc/self/maps` that map a file below `dir`, i.e. a loaded FMU library of
/// that import (its own unzip directory).
#[cfg(target_os = "linux")]
fn mappings_below(dir: &std::path::Path) -> Vec<String> {
    let dir = dir.to_string_lossy();
    std::fs::read_to_string("/proc/self/maps")
        .unwrap()
        .lines()
        .filter(|l| l.contains(dir.as_ref()))
        .map(str::to_owned)
        .collect()
}

#[cfg(not(target_os = "linux"))]
fn mappings_below(_: &std::path::Path) -> Vec<String> {
    Vec::new()
}

fn assert_unloaded(fmu: &Fmu, when: &str) {
    let left = mappings_below(fmu.unzipped_dir());
    assert!(
        left.is_empty(),
        "{when}: still mapped:\n{}",
        left.join("\n")
    );
}

/// Import, run, drop: the import's directory is deleted and its libraries unloaded.
#[test]
fn fresh_imports_after_unloading_run_bit_identically() {
    ensure_fmus().unwrap();
    let mut first = None;
    for i in 0..=RELOADS {
        let plant = Fmu::plant().unwrap();
        let controller = Fmu::controller().unwrap();
        let rows = bits(&run_coupled(&plant, &controller, H, STOP, PARAMS).unwrap());
        // The instances are gone: the importer has dlclosed both libraries.
        assert_unloaded(&plant, &format!("import {i}, plant"));
        assert_unloaded(&controller, &format!("import {i}, controller"));
        match &first {
            None => first = Some(rows),
            Some(first) => assert!(rows == *first, "import {i} differs from the first"),
        }
    }
}

/// One import, instances made and dropped in turn: the same library file is unloaded and
/// loaded again (what FMPy does with one unzip directory).
#[test]
fn one_import_reloaded_after_each_run_runs_bit_identically() {
    let plant = Fmu::plant().unwrap();
    let controller = Fmu::controller().unwrap();
    let first = bits(&run_coupled(&plant, &controller, H, STOP, PARAMS).unwrap());
    for i in 1..=RELOADS {
        assert_unloaded(&plant, &format!("before run {i}, plant"));
        assert_unloaded(&controller, &format!("before run {i}, controller"));
        let again = bits(&run_coupled(&plant, &controller, H, STOP, PARAMS).unwrap());
        assert!(again == first, "run {i} differs from the first");
    }
    // While an instance lives, its library is mapped (the check above sees libraries).
    let s = plant.instantiate("alive").unwrap();
    assert!(!mappings_below(plant.unzipped_dir()).is_empty() || cfg!(not(target_os = "linux")));
    drop(s);
    assert_unloaded(&plant, "after the last instance");
}
