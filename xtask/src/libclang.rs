//! Making sure libclang is there for what needs it: the tests and the master (`cargo xtask
//! test`, `simulate`, `paper`, …) build `fmi-sys` and the `fmi` importer, whose build scripts
//! run bindgen. Building the archives (`cargo xtask fmu`) does not: the FMU crates do not
//! depend on `fmi-sys` (docs/design/fmi2-export.md §12; `integration-tests/tests/build_graph.rs`
//! checks it).

use std::{env, fs, path::Path, process::Command};

use crate::{DynError, find_or_install};

const MISSING: &str = "libclang is required to build the tests: install it with `sudo apt-get \
                       install libclang-dev` (Debian/Ubuntu), `sudo dnf install clang-devel` \
                       (Fedora), or set LIBCLANG_PATH";

/// Finds libclang, installs it when we are root on Debian/Ubuntu, or fails saying how to;
/// prints where it was found on stderr (stdout is the command's: the metrics of `simulate`).
pub(crate) fn ensure() -> Result<(), DynError> {
    // Only Linux is probed; elsewhere bindgen reports a missing libclang itself.
    if !cfg!(target_os = "linux") {
        eprintln!("libclang: not probed on this OS (bindgen reports it if missing)");
        return Ok(());
    }
    let place = find_or_install(found, "libclang", "libclang-dev", MISSING)?;
    eprintln!("libclang: {place}");
    Ok(())
}

/// Where libclang is: `LIBCLANG_PATH`, the linker cache or a library directory.
fn found() -> Option<String> {
    if let Some(path) = env::var_os("LIBCLANG_PATH") {
        let path = Path::new(&path);
        let lib = if path.is_file() {
            Some(path.to_path_buf())
        } else {
            libclang_in(path)
        };
        if let Some(lib) = lib {
            return Some(format!("{} (LIBCLANG_PATH)", lib.display()));
        }
    }
    let ldconfig = ["ldconfig", "/sbin/ldconfig", "/usr/sbin/ldconfig"]
        .iter()
        .find_map(|cmd| {
            Command::new(cmd)
                .arg("-p")
                .output()
                .ok()
                .filter(|o| o.status.success())
        });
    if let Some(out) = ldconfig {
        let listing = String::from_utf8_lossy(&out.stdout);
        if let Some(lib) = listing
            .split_whitespace()
            .find(|w| w.starts_with('/') && is_libclang(w))
        {
            return Some(lib.to_owned());
        }
    }
    let mut dirs = vec![
        "/usr/lib".into(),
        "/usr/lib64".into(),
        "/usr/local/lib".into(),
    ];
    for parent in ["/usr/lib", "/lib"] {
        for entry in fs::read_dir(parent).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("llvm-") {
                dirs.push(entry.path().join("lib"));
            } else if name.ends_with("-linux-gnu") {
                dirs.push(entry.path());
            }
        }
    }
    dirs.iter()
        .find_map(|d| libclang_in(d))
        .map(|lib| lib.display().to_string())
}

/// The libclang library in `dir`, if there is one.
fn libclang_in(dir: &Path) -> Option<std::path::PathBuf> {
    fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .find(|e| is_libclang(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
}

/// The names clang-sys loads: `libclang.so`, `libclang.so.N`, `libclang-N.so`, `libclang-N.so.M`
/// (possibly as a full path), but not `libclang-cpp.so`, the C++ library, which bindgen cannot use.
fn is_libclang(path: &str) -> bool {
    let name = path.rsplit('/').next().unwrap_or(path);
    let Some(rest) = name.strip_prefix("libclang") else {
        return false;
    };
    let versioned = rest
        .strip_prefix('-')
        .is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()) && r.contains(".so"));
    rest.starts_with(".so") || versioned
}

#[cfg(test)]
mod tests {
    use super::{found, is_libclang};

    /// The `==> libclang` stage of `cargo xtask test` names where libclang is (the tests run
    /// after it, so it is there): an existing file or directory that holds it.
    #[test]
    fn the_libclang_found_is_named() {
        if !cfg!(target_os = "linux") {
            return;
        }
        let place = found().expect("libclang (the tests themselves need it)");
        let path = place.trim_end_matches(" (LIBCLANG_PATH)");
        assert!(std::path::Path::new(path).exists(), "{place}");
        assert!(path.contains("clang"), "{place}");
    }

    #[test]
    fn recognises_libclang_names() {
        for yes in [
            "libclang.so",
            "libclang.so.1",
            "libclang-14.so.13",
            "/usr/lib/libclang-19.so",
        ] {
            assert!(is_libclang(yes), "{yes}");
        }
        for no in [
            "libclang-cpp.so.14",
            "libclangBasic.a",
            "libclang.a",
            "libc.so.6",
            "=>",
        ] {
            assert!(!is_libclang(no), "{no}");
        }
    }
}
