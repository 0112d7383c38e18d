//! What the packaged archives' shared libraries must export, and where the workspace is.
//!
//! Where the archives are and how they are built is the master's (`scara_master::archive`,
//! crate `scara-master/`); this is the test side: the 34 FMI 2.0 functions of Co-Simulation,
//! the 10 of Model Exchange (44 for an FMU that declares both) and the symbols a library
//! really defines.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The 34 functions of FMI 2.0 Co-Simulation and the 10 of Model Exchange (one list each,
/// in `fmi2-loader`, re-exported by `fmi2-conformance`).
pub use fmi2_conformance::{FMI2_FUNCTIONS, FMI2_ME_FUNCTIONS};

/// The FMI 2.0 functions a binary must export, sorted: the 34 of a Co-Simulation FMU, and
/// with `model_exchange` (its `modelDescription.xml` declares `<ModelExchange>` too) the 10
/// Model Exchange functions as well, 44 in all.
pub fn expected_exports(model_exchange: bool) -> Vec<&'static str> {
    let mut all: Vec<&'static str> = FMI2_FUNCTIONS.to_vec();
    if model_exchange {
        all.extend(FMI2_ME_FUNCTIONS);
    }
    all.sort_unstable();
    all
}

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

/// `Ok` if `library` exports exactly the [`expected_exports`] (34, or 44 with
/// `model_exchange`), else what is missing and what is extra.
pub fn check_fmi2_exports(library: &Path, model_exchange: bool) -> Result<(), String> {
    let exported = exported_symbols(library)?;
    let want = expected_exports(model_exchange);
    let missing: Vec<&str> = want
        .iter()
        .copied()
        .filter(|f| !exported.iter().any(|e| e == f))
        .collect();
    let extra: Vec<&str> = exported
        .iter()
        .map(String::as_str)
        .filter(|e| !want.contains(e))
        .collect();
    if missing.is_empty() && extra.is_empty() && exported.len() == want.len() {
        Ok(())
    } else {
        Err(format!(
            "{} exports {} symbols, not the {} of FMI 2.0 {}; missing: {missing:?}; extra: \
             {extra:?}",
            library.display(),
            exported.len(),
            want.len(),
            if model_exchange {
                "Model Exchange and Co-Simulation"
            } else {
                "Co-Simulation"
            }
        ))
    }
}

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 34 distinct names for CS, 44 with ME; the ME names are those of `fmi2FunctionTypes.h`'s
    /// Model Exchange section (FMI 2.0.4 §3.2), none of them a CS name.
    #[test]
    fn the_expected_lists() {
        let cs = expected_exports(false);
        let me = expected_exports(true);
        assert_eq!(cs.len(), 34);
        assert_eq!(me.len(), 44);
        let mut dedup = me.clone();
        dedup.dedup();
        assert_eq!(dedup.len(), 44, "distinct names");
        // The 10 names themselves: fmi2-loader's own test of its list.
        assert!(cs.iter().all(|f| me.contains(f)));
    }
}
