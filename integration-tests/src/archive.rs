//! What the packaged archives' shared libraries must export, and where the workspace is.
//!
//! Where the archives are and how they are built is the master's (`scara_master::archive`,
//! crate `scara-master/`); this is the test side: the 34 FMI 2.0 functions and the symbols a
//! library really defines.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The 34 functions of FMI 2.0 Co-Simulation (one list, in `fmi2-conformance`).
pub use fmi2_conformance::FMI2_FUNCTIONS;

/// The dynamic symbols a shared library defines (`nm -D --defined-only`, binutils), sorted.
pub fn exported_symbols(library: &Path) -> Result<Vec<String>, String> {
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library)
        .output()
        .map_err(|e| format!("cannot run nm (binutils): {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "nm -D --defined-only {} failed: {}",
            library.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let mut symbols: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().last().map(str::to_owned))
        .collect();
    symbols.sort();
    Ok(symbols)
}

/// `Ok` if `library` exports exactly the 34 [`FMI2_FUNCTIONS`], else what is missing and what
/// is extra.
pub fn check_fmi2_exports(library: &Path) -> Result<(), String> {
    let exported = exported_symbols(library)?;
    let missing: Vec<&str> = FMI2_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| !exported.iter().any(|e| e == f))
        .collect();
    let extra: Vec<&str> = exported
        .iter()
        .map(String::as_str)
        .filter(|e| !FMI2_FUNCTIONS.contains(e))
        .collect();
    if missing.is_empty() && extra.is_empty() && exported.len() == FMI2_FUNCTIONS.len() {
        Ok(())
    } else {
        Err(format!(
            "{} exports {} symbols; missing: {missing:?}; extra: {extra:?}",
            library.display(),
            exported.len()
        ))
    }
}

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}
