//! `cargo xtask test`: the one command that runs every test, stage by stage, stopping at the
//! first failure: libclang, the FMUs, `cargo test --workspace`, then the Python (FMPy) tests.

use std::process::Command;

use crate::{DynError, cargo, fmu, libclang, project_root, python, run as run_cmd, target_dir};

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
    let Some(python) = python::venv_python()? else {
        println!("skipped: tests/python/requirements.txt does not exist yet");
        return Ok(());
    };
    // The tests find the archives in target/fmu, or where SCARA_FMU_DIR says.
    run_cmd(
        Command::new(&python)
            .args(["-m", "pytest", "tests/python", "-q"])
            .current_dir(project_root())
            .env("SCARA_FMU_DIR", target_dir().join("fmu")),
    )
}
