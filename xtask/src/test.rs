//! `cargo xtask test`: the one command that runs every test, stage by stage, stopping at the
//! first failure: libclang, the FMUs for linux64 and win64, `cargo test --workspace`, the
//! Python (FMPy) tests, the sweep package's tests (`python/tests`), the win64 binaries under Wine ([`crate::wine`]),
//! the FMI 3.0 aarch64-linux binaries under qemu-user ([`crate::qemu`]), the add-an-FMU test
//! ([`crate::new_fmu::self_test`]), and a second build
//! of the archives that must give the same bytes, then the release bundle twice
//! ([`crate::dist::check_reproducible`]).

use std::{
    fs,
    path::{Path, PathBuf},
    process::Command,
};

use crate::{
    DynError, cargo, dist, fmu, libclang, platform::Selection, pretty, project_root, python, qemu,
    run as run_cmd, target_dir, wine,
};

pub(crate) fn run() -> Result<(), DynError> {
    stage("libclang");
    libclang::ensure()?;
    stage("cargo xtask fmu --platform all");
    fmu::build_and_package(Selection::All)?;
    stage("cargo test --workspace --all-targets");
    run_cmd(cargo().args(["test", "--workspace", "--all-targets"]))?;
    stage("cargo test --workspace --doc");
    run_cmd(cargo().args(["test", "--workspace", "--doc"]))?;
    stage("Python tests (integration-tests/python)");
    let python = python()?;
    stage("sweep package tests (python/tests)");
    sweep_tests(python.as_deref())?;
    stage("win64 under Wine (integration-tests/wine, scara-abi-master)");
    wine::run()?;
    stage(
        "aarch64-linux under qemu-user (the FMI 3.0 closed loop of the aarch64 binaries = x86_64)",
    );
    qemu::run()?;
    stage("add an FMU (cargo xtask new-fmu --self-test: new-fmu motor in a copy of the workspace)");
    crate::new_fmu::self_test()?;
    stage("reproducible archives (a second build in target/repro, compared byte for byte)");
    reproducible()?;
    stage(
        "release bundle (cargo xtask dist twice, compared byte for byte; sha256sum -c; links; its FMPy example)",
    );
    let target = target_dir();
    dist::check_reproducible(
        &target.join("fmu"),
        &target.join("ssp"),
        dist::RELEASE_PLATFORMS,
        &target.join("dist-check"),
        python.as_deref(),
    )?;
    println!("\nxtask test: all stages passed");
    Ok(())
}

/// Prints the stage line with the seconds since `cargo xtask test` started (a CI log then
/// shows where the time goes).
fn stage(name: &str) {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    let elapsed = START.get_or_init(std::time::Instant::now).elapsed();
    println!("\n==> {name} (at {} s)", elapsed.as_secs());
}

/// The FMPy tests; the venv's interpreter for the next stage (`None`: no venv).
fn python() -> Result<Option<PathBuf>, DynError> {
    let Some(python) = python::venv_python()? else {
        println!("skipped: integration-tests/python/requirements.txt does not exist yet");
        return Ok(None);
    };
    // The tests find the archives in target/fmu, or where SCARA_FMU_DIR says.
    run_cmd(
        Command::new(&python)
            .args(["-m", "pytest", "integration-tests/python", "-q"])
            .current_dir(project_root())
            .env("SCARA_FMU_DIR", target_dir().join("fmu")),
    )?;
    Ok(Some(python))
}

/// The sweep package's tests, in the same venv (which [`python::venv_python`] gave the
/// package and its pins), on the archives of the first stage and with `SCARA_MASTER` the
/// tools build of `scara-master` (the native engine's); skipped without `python/tests`.
fn sweep_tests(python: Option<&Path>) -> Result<(), DynError> {
    let tests = format!("{}/tests", python::SWEEP_DIR);
    if !project_root().join(&tests).is_dir() {
        println!("skipped: {tests} does not exist");
        return Ok(());
    }
    let Some(python) = python else {
        println!("skipped: integration-tests/python/requirements.txt does not exist (no venv)");
        return Ok(());
    };
    // The native engine (the package's default) runs the points through the Rust master.
    let master = crate::scara_master_binary()?;
    run_cmd(
        Command::new(python)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", &tests])
            .current_dir(project_root())
            .env("SCARA_FMU_DIR", target_dir().join("fmu"))
            .env("SCARA_MASTER", master),
    )
}

/// Builds everything again from scratch in another target directory (so that every path
/// the build sees differs) and compares each archive with the one of the first build.
fn reproducible() -> Result<(), DynError> {
    let first = target_dir();
    let second = first.join("repro");
    let _ = fs::remove_dir_all(&second);
    fmu::package_into(&second, Selection::All, false)?;
    let mut archives = Vec::new();
    // The FMI 2.0 and FMI 3.0 archives (`fmu/fmi3`), and the SSP ones (`ssp/fmi3` when the
    // build writes FMI 3.0 systems).
    for sub in ["fmu", "fmu/fmi3", "ssp", "ssp/fmi3"] {
        if sub == "ssp/fmi3" && !second.join(sub).is_dir() {
            continue;
        }
        for entry in fs::read_dir(second.join(sub))? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "fmu" || e == "ssp") {
                archives.push((
                    first.join(sub).join(path.file_name().unwrap_or_default()),
                    path,
                ));
            }
        }
    }
    archives.sort();
    if archives.len() < 2 * fmu::FMUS.len() + 1 {
        return Err(format!("the second build wrote only {} archives", archives.len()).into());
    }
    for (a, b) in &archives {
        let (x, y) = (fs::read(a)?, fs::read(b)?);
        if x != y {
            return Err(format!(
                "{} and {} differ: the build is not reproducible",
                pretty(a),
                pretty(b)
            )
            .into());
        }
        println!("same bytes: {} ({} bytes)", pretty(a), x.len());
    }
    // Only the comparison was wanted; the second build's files are 200 MB.
    fs::remove_dir_all(&second)?;
    Ok(())
}
