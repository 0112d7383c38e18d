//! Where the packaged FMUs are, and building them when they are missing or stale.
//!
//! `cargo xtask fmu` (which `cargo xtask test`, `simulate` and `paper` run first) writes the
//! archives; [`ensure_fmus`] is the fallback that makes a plain `cargo test` or `cargo run -p
//! scara-master` work on a fresh clone or after an edit of the FMU sources.
//!
//! The FMI 2.0 archives are `target/fmu/<id>.fmu`, the FMI 3.0 ones `target/fmu/fmi3/<id>.fmu`
//! ([`fmu_path_version`]); `cargo xtask fmu` writes both.

use std::{
    env, fs, io,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    sync::OnceLock,
    time::SystemTime,
};

use crate::slave::FmiVersion;

/// Every archive `cargo xtask fmu` writes: the FMUs of the one registry.
pub use fmu_registry::{FMUS, Fmu};

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` (a relative one is taken relative to the
/// workspace root) or `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    match env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                dir
            } else {
                workspace_root().join(dir)
            }
        }
        _ => workspace_root().join("target"),
    }
}

/// The directory `cargo xtask fmu` writes the archives to: `<target>/fmu`.
pub fn fmu_dir() -> PathBuf {
    target_dir().join("fmu")
}

/// The directory of the archives of `version`: [`fmu_dir`] for FMI 2.0, `<target>/fmu/fmi3`
/// for FMI 3.0.
pub fn fmu_dir_version(version: FmiVersion) -> PathBuf {
    match version {
        FmiVersion::V2 => fmu_dir(),
        FmiVersion::V3 => fmu_dir().join("fmi3"),
    }
}

/// The FMI 2.0 archive of the FMU with this model identifier (which need not exist).
pub fn fmu_path(model_identifier: &str) -> PathBuf {
    fmu_path_version(model_identifier, FmiVersion::V2)
}

/// The archive of `version` of the FMU with this model identifier (which need not exist):
/// `<target>/fmu/<id>.fmu` or `<target>/fmu/fmi3/<id>.fmu`.
pub fn fmu_path_version(model_identifier: &str, version: FmiVersion) -> PathBuf {
    fmu_dir_version(version).join(format!("{model_identifier}.fmu"))
}

/// The folders, besides an FMU's own and [`fmu_registry::SHARED_SOURCES`], whose changes make
/// an archive of `version` stale: for FMI 3.0 its front end, `fmi3-export`.
fn version_sources(version: FmiVersion) -> &'static [&'static str] {
    match version {
        FmiVersion::V2 => &[],
        FmiVersion::V3 => &["fmi3-export"],
    }
}

/// Builds the archives with `$CARGO xtask fmu` unless each FMI 2.0 archive exists and is newer
/// than every source file that goes into it ([`ensure_fmus_version`] for FMI 2.0).
pub fn ensure_fmus() -> Result<(), String> {
    ensure_fmus_version(FmiVersion::V2)
}

/// Builds the archives with `$CARGO xtask fmu` (which writes both versions) unless each
/// archive of `version` exists and is newer than every source file that goes into it. Runs at
/// most once per process and version; later calls return the first outcome. The build's
/// output goes to stderr (stdout may carry CSV).
pub fn ensure_fmus_version(version: FmiVersion) -> Result<(), String> {
    static DONE: [OnceLock<Result<(), String>>; 2] = [OnceLock::new(), OnceLock::new()];
    let done = match version {
        FmiVersion::V2 => &DONE[0],
        FmiVersion::V3 => &DONE[1],
    };
    done.get_or_init(|| {
        let stale: Vec<&str> = FMUS
            .iter()
            .filter(|f| is_stale(f, version))
            .map(|f| f.id())
            .collect();
        if stale.is_empty() {
            return Ok(());
        }
        build(&stale, version)
    })
    .clone()
}

fn build(stale: &[&str], version: FmiVersion) -> Result<(), String> {
    let cargo = env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.args(["xtask", "fmu"])
        .current_dir(workspace_root())
        .env("CARGO_TARGET_DIR", target_dir())
        .stdout(Stdio::from(io::stderr()));
    eprintln!(
        "scara-master: {} ({version}) missing or older than its sources: running `{} xtask fmu`",
        stale.join(", "),
        Path::new(&cargo).display()
    );
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run `cargo xtask fmu`: {e}"))?;
    if !status.success() {
        return Err(format!("`cargo xtask fmu` failed ({status})"));
    }
    match FMUS
        .iter()
        .find(|f| !fmu_path_version(f.id(), version).is_file())
    {
        Some(f) => Err(format!(
            "`cargo xtask fmu` succeeded but {} does not exist",
            fmu_path_version(f.id(), version).display()
        )),
        None => Ok(()),
    }
}

/// True unless the archive of `version` exists and is newer than every file of the FMU's
/// folder and of the shared crates that go into it.
fn is_stale(f: &Fmu, version: FmiVersion) -> bool {
    let Ok(built) = fs::metadata(fmu_path_version(f.id(), version)).and_then(|m| m.modified())
    else {
        return true;
    };
    let root = workspace_root();
    std::iter::once(&f.folder)
        .chain(fmu_registry::SHARED_SOURCES)
        .chain(version_sources(version))
        .filter_map(|dir| newest_mtime(&root.join(dir)))
        .any(|source| source > built)
}

/// The newest modification time of the files below `dir`, skipping `target` and hidden
/// directories.
fn newest_mtime(dir: &Path) -> Option<SystemTime> {
    let mut newest = None;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            if name.to_string_lossy().starts_with('.') || name == "target" {
                continue;
            }
            let Ok(meta) = entry.metadata() else {
                continue;
            };
            if meta.is_dir() {
                stack.push(entry.path());
            } else if let Ok(m) = meta.modified() {
                newest = newest.max(Some(m));
            }
        }
    }
    newest
}
