//! The win64 DLLs in the packaged archives, read as PE files (the `object` crate): each
//! archive carries both platforms; each DLL exports exactly the FMI 2.0 functions of its
//! interfaces (34 for Co-Simulation, 44 with Model Exchange), imports
//! only DLLs that every Windows 10+ system has (no MinGW runtime DLL), and carries neither a
//! build time nor a path of the machine that built it (so the archive is reproducible).
//! Running the DLLs is the Wine stage of `cargo xtask test` (`scara-abi-master/`).

use std::{env, io::Read, path::PathBuf};

use object::{LittleEndian as LE, Object, read::pe::PeFile64};
use scara_master::archive::{self, FMUS};

/// The bytes of `entry` in the archive of `model_identifier`.
fn entry(model_identifier: &str, entry: &str) -> Vec<u8> {
    archive::ensure_fmus().unwrap();
    let path = archive::fmu_path(model_identifier);
    let file = std::fs::File::open(&path).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut f = zip.by_name(entry).unwrap_or_else(|e| {
        panic!(
            "{} has no {entry} ({e}): build both platforms with `cargo xtask fmu --platform all`",
            path.display()
        )
    });
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).unwrap();
    bytes
}

fn dll(model_identifier: &str) -> Vec<u8> {
    entry(
        model_identifier,
        &format!("binaries/win64/{model_identifier}.dll"),
    )
}

#[test]
fn every_archive_carries_linux64_and_win64() {
    for p in FMUS {
        let id = p.id();
        assert!(!entry(id, &format!("binaries/linux64/{id}.so")).is_empty());
        let bytes = dll(id);
        // An x86-64 PE image ("MZ", then "PE\0\0" with machine AMD64).
        let pe = PeFile64::parse(&*bytes).unwrap();
        let machine = pe.nt_headers().file_header.machine.get(LE);
        assert_eq!(machine, object::pe::IMAGE_FILE_MACHINE_AMD64, "{id}");
        let characteristics = pe.nt_headers().file_header.characteristics.get(LE);
        assert_ne!(
            characteristics & object::pe::IMAGE_FILE_DLL,
            0,
            "{id} is not a DLL"
        );
    }
}

#[test]
fn dlls_export_exactly_the_fmi2_functions() {
    for p in FMUS {
        // 34, or 44 for an archive with <ModelExchange> (`archive::expected_exports`).
        let want = integration_tests::archive::expected_exports(
            scara_master::Fmu::packaged(p.id())
                .unwrap()
                .has_model_exchange(),
        );
        let bytes = dll(p.id());
        let pe = PeFile64::parse(&*bytes).unwrap();
        let mut exported: Vec<String> = pe
            .exports()
            .unwrap()
            .iter()
            .map(|e| String::from_utf8_lossy(e.name()).into_owned())
            .collect();
        exported.sort_unstable();
        assert_eq!(exported, want, "{}", p.id());
    }
}

/// The DLLs every Windows 10+ installation has in `System32` (the API sets
/// `api-ms-win-core-*` are resolved by the loader itself since Windows 7).
/// `bcryptprimitives.dll` is the system RNG Rust's standard library uses (`ProcessPrng`).
const SYSTEM_DLLS: &[&str] = &[
    "advapi32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
    "kernel32.dll",
    "msvcrt.dll",
    "ntdll.dll",
    "ucrtbase.dll",
    "userenv.dll",
    "ws2_32.dll",
];

#[test]
fn dlls_import_only_windows_system_dlls() {
    for p in FMUS {
        let bytes = dll(p.id());
        let pe = PeFile64::parse(&*bytes).unwrap();
        let mut libraries: Vec<String> = pe
            .imports()
            .unwrap()
            .iter()
            .map(|i| String::from_utf8_lossy(i.library()).to_ascii_lowercase())
            .collect();
        libraries.sort();
        libraries.dedup();
        assert!(
            libraries.iter().any(|l| l == "kernel32.dll"),
            "{libraries:?}"
        );
        for lib in &libraries {
            // The MinGW runtime DLLs a careless cross-build drags in.
            for runtime in [
                "libgcc",
                "libstdc++",
                "libwinpthread",
                "libssp",
                "libatomic",
            ] {
                assert!(!lib.starts_with(runtime), "{} imports {lib}", p.id());
            }
            assert!(
                SYSTEM_DLLS.contains(&lib.as_str()) || lib.starts_with("api-ms-win-core-"),
                "{} imports {lib}, which is not a Windows system DLL (all: {libraries:?})",
                p.id()
            );
        }
    }
}

#[test]
fn dlls_carry_no_build_time() {
    for p in FMUS {
        let bytes = dll(p.id());
        let pe = PeFile64::parse(&*bytes).unwrap();
        assert_eq!(
            pe.nt_headers().file_header.time_date_stamp.get(LE),
            0,
            "{}: COFF TimeDateStamp",
            p.id()
        );
        let exports = pe.export_table().unwrap().expect("an export table");
        assert_eq!(
            exports.directory().time_date_stamp.get(LE),
            0,
            "{}: export directory TimeDateStamp",
            p.id()
        );
    }
}

/// The absolute paths of this build: the workspace and the cargo home (whose registry
/// sources the panic locations of dependencies name).
fn build_paths() -> Vec<String> {
    let mut paths = vec![archive::workspace_root().display().to_string()];
    let home = env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    if let Some(home) = home {
        paths.push(home.display().to_string());
    }
    paths.push(archive::target_dir().display().to_string());
    paths
}

#[test]
fn binaries_name_no_path_of_the_build_machine() {
    for p in FMUS {
        let id = p.id();
        for name in [
            format!("binaries/linux64/{id}.so"),
            format!("binaries/win64/{id}.dll"),
        ] {
            let bytes = entry(id, &name);
            for path in build_paths() {
                let found = bytes.windows(path.len()).any(|w| w == path.as_bytes());
                assert!(!found, "{name} contains the build path {path}");
            }
        }
    }
}
