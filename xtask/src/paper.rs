//! `cargo xtask paper`: reproduce the paper's section 4. Runs `scara-master paper` into
//! `<target>/paper` (one CSV per case and `report.md`), copies the report to
//! `docs/paper-report.md`, then draws the figures with `tests/python/paper_figures.py` in the
//! test venv (it writes PNGs into `<target>/paper` and copies the README's into
//! `docs/figures`).

use std::{fs, path::Path, process::Command};

use crate::{
    DynError, fmu, libclang, pretty, project_root, python, run as run_cmd, scara_master, target_dir,
};

const SCRIPT: &str = "tests/python/paper_figures.py";

pub(crate) fn run() -> Result<(), DynError> {
    libclang::ensure()?;
    fmu::build_and_package_quietly()?;
    let root = project_root();
    let out_dir = target_dir().join("paper");
    // Only this run's files: no figure of an earlier run survives.
    if out_dir.exists() {
        fs::remove_dir_all(&out_dir)?;
    }
    run_cmd(scara_master().arg("paper").arg("--out-dir").arg(&out_dir))?;

    let report = root.join("docs/paper-report.md");
    fs::create_dir_all(root.join("docs"))?;
    fs::copy(out_dir.join("report.md"), &report)?;

    let figures = root.join("docs/figures");
    if root.join(SCRIPT).exists() {
        let python = python::venv_python()?
            .ok_or("tests/python/requirements.txt is missing: no venv for the figures")?;
        run_cmd(
            Command::new(python)
                .arg(SCRIPT)
                .arg(&out_dir)
                .arg("docs/figures")
                .current_dir(&root),
        )?;
    } else {
        println!("skipped the figures: {SCRIPT} does not exist yet");
    }

    println!("\nxtask paper wrote:");
    for path in files(&out_dir)? {
        println!("  {}", pretty(&path));
    }
    println!("  {}", pretty(&report));
    for path in files(&figures)? {
        println!("  {}", pretty(&path));
    }
    Ok(())
}

/// The files directly in `dir`, sorted; none if it does not exist.
fn files(dir: &Path) -> Result<Vec<std::path::PathBuf>, DynError> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut paths = Vec::new();
    for entry in fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_file() {
            paths.push(path);
        }
    }
    paths.sort();
    Ok(paths)
}
