//! The Python environment of the tests and the figures: a venv at
//! `integration-tests/python/.venv` with `integration-tests/python/requirements.txt` installed
//! (pinned), created by `python3 -m venv`, and the one system library a pinned wheel needs:
//! ecospy's bundled `libecosc.so` links `libtbb.so.12` (Debian's `libtbb12`).

use std::{
    path::{Path, PathBuf},
    process::Command,
};

use crate::{DynError, apt_install, project_root, root_on_debian, run as run_cmd};

/// The venv's interpreter, the venv created if missing and the requirements (re)installed;
/// `None` when `integration-tests/python/requirements.txt` does not exist.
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
    run_cmd(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&requirements),
    )?;
    Ok(Some(python))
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
