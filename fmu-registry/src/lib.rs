//! The one registry of the FMUs this project ships.
//!
//! Every tool that handles "each FMU" reads [`FMUS`]: `cargo xtask fmu` (what to build and
//! package, `target/fmu/<modelIdentifier>.fmu`, and `target/fmu/fmus.json` for the Python
//! tests), `cargo xtask fuzz` and `valgrind`, the master's archive lookup, the conformance
//! and zero-allocation tests, the benchmarks. Adding an FMU is one new folder (a library
//! crate with its model and variable table, a thin cdylib crate exporting it) plus one line
//! here, and the generated files: `cargo xtask new-fmu <name>` does all of it
//! (`docs/design/adding-an-fmu.md`).
//!
//! Each FMU has two cdylib crates over its one library crate: the FMI 2.0 one in its folder
//! (`plant-fmu`) and the FMI 3.0 one in `<folder>/fmi3` (`plant-fmu-fmi3`, archive
//! `target/fmu/fmi3/<modelIdentifier>.fmu`).
//!
//! The entries name the library crates' tables, so this crate links the FMUs' *library*
//! crates (physics and tables), never their cdylib crates (which all export the same
//! `fmi2*` or `fmi3*` symbols).
#![deny(unsafe_code)]

use model_description::ModelInfo;

pub use scara_controller::variables as controller;
pub use scara_plant::variables as plant;
pub use scara_trajectory::variables as trajectory;

/// One shipped FMU.
#[derive(Debug, Clone, Copy)]
pub struct Fmu {
    /// Its variable table, GUID and identifiers; the archive is
    /// `target/fmu/<info.model_identifier>.fmu`.
    pub info: &'static ModelInfo,
    /// The cdylib package whose shared library is the FMU's binary.
    pub package: &'static str,
    /// The FMU's folder, relative to the workspace root (the cdylib crate, with the library
    /// crate inside it); its `README.md` is the FMU's documentation.
    pub folder: &'static str,
    /// The FMI 3.0 cdylib package (`<package>-fmi3`): the same library crate behind the
    /// `fmi3-export` front end; its shared library is the binary of the FMI 3.0 archive.
    pub fmi3_package: &'static str,
    /// Its folder, relative to the workspace root: `<folder>/fmi3`.
    pub fmi3_folder: &'static str,
    /// The cargo-fuzz target of its call-sequence fuzzer (`fuzz/fuzz_targets/<name>.rs`).
    pub fuzz_target: &'static str,
    /// The Rust path of `info`, e.g. `scara_plant::variables::PLANT`: its first segment is
    /// the FMU's library crate (in `<folder>/`), which the generated fuzz target names.
    pub info_path: &'static str,
}

impl Fmu {
    /// The model identifier (archive and library base name).
    pub fn id(&self) -> &'static str {
        self.info.model_identifier
    }

    /// `<folder>/README.md`: rendered into the archive's `documentation/index.html`.
    pub fn readme(&self) -> String {
        format!("{}/README.md", self.folder)
    }

    /// The package name as a Rust crate name (`-` → `_`), e.g. the base name of the built
    /// library `lib<crate>.so` / `<crate>.dll`.
    pub fn crate_name(&self) -> String {
        self.package.replace('-', "_")
    }

    /// [`Fmu::fmi3_package`] as a Rust crate name, e.g. `plant_fmu_fmi3` (the built library
    /// `libplant_fmu_fmi3.so` / `plant_fmu_fmi3.dll`).
    pub fn fmi3_crate_name(&self) -> String {
        self.fmi3_package.replace('-', "_")
    }

    /// The library crate's name (`scara_plant`): the first segment of [`Fmu::info_path`].
    pub fn library_crate(&self) -> &'static str {
        self.info_path
            .split("::")
            .next()
            .unwrap_or(self.info_path)
            .trim()
    }
}

/// One registry entry: `fmu!(<library crate>::<path to its ModelInfo>, "<cdylib package>",
/// "<fuzz target>")`. The folder is the package's (every crate's folder is named after its
/// package), the library crate the first segment of the table's path, the FMI 3.0 cdylib
/// `<package>-fmi3` in `<package>/fmi3`.
macro_rules! fmu {
    ($info:path, $package:literal, $fuzz_target:literal) => {
        Fmu {
            info: &$info,
            info_path: stringify!($info),
            package: $package,
            folder: $package,
            fmi3_package: concat!($package, "-fmi3"),
            fmi3_folder: concat!($package, "/fmi3"),
            fuzz_target: $fuzz_target,
        }
    };
}

/// Every FMU the project ships, in the order tools report them: one line each, the one place
/// that lists them (`cargo xtask new-fmu <name>` appends a line). The files that list the FMUs
/// elsewhere are generated from it and kept fresh by `tests/generated.rs` (`UPDATE_GENERATED=1
/// cargo test -p fmu-registry --test generated`), the committed XML by `tests/fresh.rs`.
#[rustfmt::skip]
pub const FMUS: &[Fmu] = &[
    fmu!(scara_plant::variables::PLANT, "plant-fmu", "plant_calls"),
    fmu!(scara_controller::variables::CONTROLLER, "controller-fmu", "controller_calls"),
    fmu!(scara_trajectory::variables::TRAJECTORY, "trajectory-fmu", "trajectory_calls"),
];

/// The `generationTool` of every `modelDescription.xml` and SSD file the project writes: the
/// generic writers (`model_description::write`, the SSP writer) take it from their callers.
pub const GENERATION_TOOL: &str = "scara-fmu";

/// The folders, besides an FMU's own, whose sources go into every archive (and whose changes
/// make a packaged archive stale).
pub const SHARED_SOURCES: &[&str] = &[
    "fmi2-export",
    "model-description",
    "scara-robot",
    "scara-system",
    "xtask",
];

/// The FMU with this model identifier.
pub fn by_id(model_identifier: &str) -> Option<&'static Fmu> {
    FMUS.iter().find(|f| f.id() == model_identifier)
}

/// The FMU whose cdylib package, FMI 2.0 or FMI 3.0, is `package`.
pub fn by_package(package: &str) -> Option<&'static Fmu> {
    FMUS.iter()
        .find(|f| f.package == package || f.fmi3_package == package)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Identifiers, GUIDs, packages, folders and fuzz targets are unique, and every folder
    /// and fuzz target exists in the repository.
    #[test]
    fn entries_are_unique_and_exist() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for (i, a) in FMUS.iter().enumerate() {
            for b in &FMUS[i + 1..] {
                assert_ne!(a.id(), b.id());
                assert_ne!(a.info.guid, b.info.guid);
                assert_ne!(a.package, b.package);
                assert_ne!(a.folder, b.folder);
                assert_ne!(a.fmi3_package, b.fmi3_package);
                assert_ne!(a.fuzz_target, b.fuzz_target);
            }
            assert!(
                root.join(a.folder).join("Cargo.toml").is_file(),
                "{}",
                a.folder
            );
            assert!(root.join(a.readme()).is_file(), "{}", a.readme());
            let fmi3 = root.join(a.fmi3_folder).join("Cargo.toml");
            let manifest = std::fs::read_to_string(&fmi3)
                .unwrap_or_else(|e| panic!("{}: {e}", fmi3.display()));
            assert!(
                manifest.contains(&format!("name = \"{}\"", a.fmi3_package)),
                "{} is not the package {}",
                fmi3.display(),
                a.fmi3_package
            );
            assert_eq!(a.fmi3_crate_name(), a.fmi3_package.replace('-', "_"));
            let target = root.join(format!("fuzz/fuzz_targets/{}.rs", a.fuzz_target));
            assert!(target.is_file(), "{}", target.display());
            assert_eq!(by_id(a.id()).map(|f| f.package), Some(a.package));
            assert_eq!(by_package(a.package).map(|f| f.id()), Some(a.id()));
            assert_eq!(by_package(a.fmi3_package).map(|f| f.id()), Some(a.id()));
        }
        for s in SHARED_SOURCES {
            assert!(root.join(s).join("Cargo.toml").is_file(), "{s}");
        }
    }
}
