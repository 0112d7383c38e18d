//! `cargo xtask test`: the one command that runs every test, stage by stage, stopping at the
//! first failure: libclang, the FMUs, `cargo test --workspace`, then the Python (FMPy) tests.

use std::{path::Path, process::Command};

use crate::{
    DynError, apt_install, cargo, fmu, libclang, project_root, root_on_debian, run as run_cmd,
    target_dir,
};

pub(crate) fn run() -> Result<(), DynError> {
    stage("libclang");
    libclang::ensure()?;
    stage("cargo xtask fmu");
    fmu::build_and_package()?;
    stage("cargo test --workspace --all-targets");
    run_cmd(cargo().args(["test", "--workspace", "--all-targets"]))?;
    stage("cargo test --workspace --doc");
    run_cmd(cargo().args(["test", "--workspace", "--doc"]))?;
    stage("Python tests (tests/python)");
    python()?;
    println!("\nxtask test: all stages passed");
    Ok(())
}

fn stage(name: &str) {
    println!("\n==> {name}");
}

fn python() -> Result<(), DynError> {
    let root = project_root();
    let dir = root.join("tests/python");
    let requirements = dir.join("requirements.txt");
    if !requirements.exists() {
        println!("skipped: tests/python/requirements.txt does not exist yet");
        return Ok(());
    }
    let venv = dir.join(".venv");
    let python = venv.join(if cfg!(windows) {
        "Scripts/python.exe"
    } else {
        "bin/python"
    });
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
    // The tests find the archives in target/fmu, or where SCARA_FMU_DIR says.
    run_cmd(
        Command::new(&python)
            .args(["-m", "pytest", "tests/python", "-q"])
            .current_dir(&root)
            .env("SCARA_FMU_DIR", target_dir().join("fmu")),
    )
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
        Err(e) => return Err(format!("python3 is required for the Python tests: {e}").into()),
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
