//! The Python environment of the tests, the figures and the sweeps: a venv at
//! `integration-tests/python/.venv` with `integration-tests/python/requirements.txt` installed
//! (pinned), created by `python3 -m venv`, and the one system library a pinned wheel needs:
//! ecospy's bundled `libecosc.so` links `libtbb.so.12` (Debian's `libtbb12`).
//!
//! When the sweep package is there (`python/`: `python/requirements.txt`,
//! `python/pyproject.toml`, `python/scara_sweep/`), the same venv gets its pins too (one
//! `pip install -r … -r …`, so that pip's resolver refuses pins of the two files that
//! disagree instead of the second file silently replacing the first's), and the package
//! itself, editable and without dependencies ([`install_sweep_package`]).

use std::{
    path::{Path, PathBuf},
    process::Command,
};

use crate::{DynError, apt_install, project_root, root_on_debian, run as run_cmd};

/// The venv's interpreter, the venv created if missing and the requirements (re)installed
/// (those of `python/requirements.txt` too, and the sweep package, when they exist); `None`
/// when `integration-tests/python/requirements.txt` does not exist.
pub(crate) fn venv_python() -> Result<Option<PathBuf>, DynError> {
    let dir = project_root().join("integration-tests/python");
    let requirements = dir.join("requirements.txt");
    if !requirements.exists() {
        return Ok(None);
    }
    let venv = dir.join(".venv");
    let python = venv.join(if cfg!(windows) {
        "Scripts/python.exe"
    } else {
        "bin/python"
    });
    ensure_libtbb()?;
    if !python.exists() {
        ensure_venv_module()?;
        run_cmd(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
    }
    let sweep = project_root().join(SWEEP_DIR);
    let sweep_requirements = sweep.join("requirements.txt");
    let mut pip = Command::new(&python);
    pip.args([
        "-m",
        "pip",
        "install",
        "--quiet",
        "--disable-pip-version-check",
        "-r",
    ])
    .arg(&requirements);
    if sweep_requirements.exists() {
        pip.arg("-r").arg(&sweep_requirements);
    }
    run_cmd(&mut pip)?;
    if sweep.join("pyproject.toml").exists() {
        install_sweep_package(&python, &venv, &sweep)?;
    }
    Ok(Some(python))
}

/// The sweep package's folder, relative to the project root (`python -m scara_sweep`).
pub(crate) const SWEEP_DIR: &str = "python";

/// `pip install --no-deps -e python/`: the sweep package into the venv, its dependencies being
/// the pins of `python/requirements.txt` (installed before).
///
/// Editable, so that the venv never runs a stale copy: an edit of `python/scara_sweep/*.py`
/// is what the next `cargo xtask sweep` or test runs, with nothing to reinstall (a plain
/// install would copy the sources and need a reinstall after every edit, each one a fresh
/// isolated build). What an editable install does fix at install time is the metadata
/// (`pyproject.toml`: name, entry points, the package list), so the install is redone only
/// when that file changes or the folder moved: a stamp in the venv holds the folder's path
/// and the FNV-1a of `pyproject.toml`. pip's isolated build fetches the build backend
/// (setuptools) from PyPI, so only those installs need the network.
fn install_sweep_package(python: &Path, venv: &Path, sweep: &Path) -> Result<(), DynError> {
    let stamp_path = venv.join(".scara_sweep-install");
    let stamp = install_stamp(sweep, &std::fs::read(sweep.join("pyproject.toml"))?);
    if std::fs::read_to_string(&stamp_path).is_ok_and(|s| s == stamp) {
        return Ok(());
    }
    run_cmd(
        Command::new(python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "--no-deps",
                "-e",
            ])
            .arg(sweep),
    )?;
    std::fs::write(&stamp_path, stamp)?;
    Ok(())
}

/// What [`install_sweep_package`] keeps in the venv: the package folder and the FNV-1a 64 of
/// its `pyproject.toml`.
fn install_stamp(sweep: &Path, pyproject: &[u8]) -> String {
    use std::hash::Hasher as _;
    let mut h = fnv::FnvHasher::default();
    h.write(pyproject);
    format!("{}\n{:016x}\n", sweep.display(), h.finish())
}

/// `python3 -m venv` needs the venv and ensurepip modules (Debian ships them as python3-venv).
fn ensure_venv_module() -> Result<(), DynError> {
    let has_venv = || {
        Command::new("python3")
            .args(["-c", "import venv, ensurepip"])
            .output()
            .map(|out| out.status.success())
    };
    match has_venv() {
        Err(e) => {
            return Err(
                format!("python3 is required for the Python tests and figures: {e}").into(),
            );
        }
        Ok(true) => return Ok(()),
        Ok(false) => {}
    }
    if root_on_debian() && Path::new("/usr/bin/apt-get").exists() {
        eprintln!("python3's venv module is missing: installing python3-venv");
        apt_install(&["python3-venv"])?;
        if has_venv().unwrap_or(false) {
            return Ok(());
        }
    }
    Err(
        "python3's venv module is missing: install it with `sudo apt-get install python3-venv` \
         (Debian/Ubuntu) or `sudo dnf install python3` (Fedora)"
            .into(),
    )
}

/// Where the dynamic linker finds libraries on the systems we name in messages.
const LIB_DIRS: &[&str] = &[
    "/usr/lib/x86_64-linux-gnu",
    "/usr/lib/aarch64-linux-gnu",
    "/lib/x86_64-linux-gnu",
    "/usr/lib64",
    "/usr/lib",
    "/usr/local/lib",
];

/// True if the dynamic linker can find `soname` (`ldconfig -p`, else the usual directories).
fn has_shared_library(soname: &str) -> bool {
    for ldconfig in ["ldconfig", "/sbin/ldconfig", "/usr/sbin/ldconfig"] {
        match Command::new(ldconfig).arg("-p").output() {
            Ok(out) if out.status.success() => {
                return String::from_utf8_lossy(&out.stdout).contains(soname);
            }
            _ => {}
        }
    }
    LIB_DIRS.iter().any(|d| Path::new(d).join(soname).exists())
}

/// ecospy (the Ecos engine of `integration-tests/python/test_engines.py`) loads a `libecosc.so`
/// that needs `libtbb.so.12`: installed with apt as root on Debian/Ubuntu, otherwise named exactly.
/// Only on Linux (the wheel's other library is for Windows).
fn ensure_libtbb() -> Result<(), DynError> {
    const SONAME: &str = "libtbb.so.12";
    if !cfg!(target_os = "linux") || has_shared_library(SONAME) {
        return Ok(());
    }
    if root_on_debian() && Path::new("/usr/bin/apt-get").exists() {
        eprintln!("{SONAME} is missing (ecospy needs it): installing libtbb12");
        apt_install(&["libtbb12"])?;
        if has_shared_library(SONAME) {
            return Ok(());
        }
    }
    Err(format!(
        "{SONAME} is missing: ecospy (the Ecos engine of integration-tests/python/test_engines.py) needs \
         it; install it with `sudo apt-get install libtbb12` (Debian/Ubuntu) or \
         `sudo dnf install tbb` (Fedora)"
    )
    .into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The editable install is redone when `pyproject.toml` changes or the folder moves, not
    /// otherwise.
    #[test]
    fn the_install_stamp_follows_pyproject_and_the_folder() {
        let (a, b) = (Path::new("/x/python"), Path::new("/y/python"));
        let stamp = install_stamp(a, b"[project]\nname = \"scara-sweep\"\n");
        assert_eq!(
            stamp,
            install_stamp(a, b"[project]\nname = \"scara-sweep\"\n")
        );
        assert!(stamp.starts_with("/x/python\n"), "{stamp}");
        assert_ne!(stamp, install_stamp(a, b"[project]\nname = \"other\"\n"));
        assert_ne!(
            stamp,
            install_stamp(b, b"[project]\nname = \"scara-sweep\"\n")
        );
    }
}
