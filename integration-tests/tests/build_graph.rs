//! `cargo xtask fmu` needs nothing but Rust: neither the FMU crates (each registry FMU's
//! cdylib package) nor `xtask` itself have bindgen or libclang (`clang-sys`) among their
//! normal or build dependencies, so building the archives never needs libclang. (The tests and
//! the master do: `fmi-sys` and the `fmi` importer run bindgen.)

use std::path::Path;
use std::process::Command;

/// The crates `cargo tree` lists for `package`'s normal and build dependencies (host target).
fn build_graph(package: &str) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = Command::new(cargo)
        .current_dir(&root)
        .args([
            "tree",
            "--offline",
            "-q",
            "-p",
            package,
            "-e",
            "normal,build",
            "--prefix",
            "none",
        ])
        .output()
        .expect("cargo tree");
    assert!(
        out.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn building_the_fmus_needs_no_libclang() {
    let packages = fmu_registry::FMUS
        .iter()
        .map(|f| f.package)
        .chain(["xtask"]);
    for package in packages {
        let graph = build_graph(package);
        assert!(graph.contains(package), "{package}: {graph}");
        for needs_libclang in ["bindgen ", "clang-sys ", "fmi-sys "] {
            assert!(
                !graph.lines().any(|l| l.starts_with(needs_libclang)),
                "{package} depends on {needs_libclang}(needs libclang):\n{graph}"
            );
        }
    }
}
