//! `scara-abi-master`: a raw C-ABI FMI 2.0 Co-Simulation master for the SCARA FMUs, the same
//! source built for Linux and for Windows (x86_64-pc-windows-gnu, run under Wine).
//!
//! ```text
//! scara-abi-master run --fmu-dir DIR --out OUTDIR [--binary-dir DIR]
//! scara-abi-master compare A B [--tolerance 1e-12]
//! ```
//!
//! `run` opens `DIR/ScaraPlant.fmu` and `DIR/ScaraController.fmu`, checks each
//! `modelDescription.xml` against the GUID of `model_description`, extracts the platform's
//! binary (`binaries/win64/<id>.dll` or `binaries/linux64/<id>.so`; with `--binary-dir`, cargo's
//! `plant_fmu`/`controller_fmu` library from that directory instead) into a temporary
//! directory named `scara abi é …`, loads it with `fmi2-loader` (on `libloading`), which resolves
//! the 34 `fmi2*` functions. It then runs the conformance checks of [`checks`] (`ok   <name>` or
//! `FAIL <name>: <reason>`, all of them), and the Gauss-Seidel closed loop of [`cosim`] twice,
//! IMC (`mode = 1`) and PID (`mode = 2`), h = 1 ms, 0..1 s, writing `OUTDIR/imc.csv` and
//! `OUTDIR/pid.csv` (byte-identical to `scara-master closed-loop --mode imc|pid --step 0.001
//! --stop 1 --out …`). Exit code 0 only if every check passed and both runs completed.
//!
//! `compare` compares two such directories (`imc.csv` and `pid.csv` in each) or two CSV files
//! ([`mod@compare`]): same header, row count and time column; angles within `--tolerance` rad,
//! torques within `--tolerance · max(1, |a|)`. Exit code 1 otherwise.
//!
//! Every FMI call goes through the importer crate `fmi2-loader` (its safe `Instance`; the
//! logger passed to the FMUs is its C variadic function, which formats with `vsnprintf`);
//! this crate has no `unsafe` code.
#![forbid(unsafe_code)]

mod archive;
mod checks;
mod compare;
mod cosim;
mod uri;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use fmu_registry::{controller::CONTROLLER, plant::PLANT};
use model_description::ModelInfo;

use crate::checks::{Fmus, Loaded};
use crate::cosim::Mode;

/// A raw C-ABI FMI 2.0 Co-Simulation master for the SCARA FMUs.
#[derive(Debug, Parser)]
#[command(name = "scara-abi-master", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load both FMUs, run the FMI 2.0 checks and the IMC and PID closed loops
    /// (OUTDIR/imc.csv, OUTDIR/pid.csv).
    Run {
        /// Directory with ScaraPlant.fmu and ScaraController.fmu.
        #[arg(long, value_name = "DIR")]
        fmu_dir: PathBuf,
        /// Directory for imc.csv and pid.csv (created if missing).
        #[arg(long, value_name = "OUTDIR")]
        out: PathBuf,
        /// Load cargo's plant_fmu / controller_fmu library from DIR (e.g.
        /// target/x86_64-pc-windows-gnu/release) instead of the archives' binaries.
        #[arg(long, value_name = "DIR")]
        binary_dir: Option<PathBuf>,
    },
    /// Compare two result directories (imc.csv and pid.csv) or two CSV files.
    Compare {
        a: PathBuf,
        b: PathBuf,
        /// Angles: |a-b| <= tolerance (rad); torques: |a-b| <= tolerance * max(1, |a|).
        #[arg(long, default_value_t = 1e-12)]
        tolerance: f64,
    },
}

/// Unpacks and loads one FMU, printing which binary was loaded from where.
fn load(
    fmu_dir: &Path,
    info: &'static ModelInfo,
    binary_dir: Option<&Path>,
    crate_name: &str,
) -> Result<Loaded, String> {
    let archive = fmu_dir.join(format!("{}.fmu", info.model_identifier));
    let binary = binary_dir.map(|d| d.join(archive::cargo_library_name(crate_name)));
    let unpacked = archive::unpack(&archive, info, binary.as_deref())?;
    let lib = fmi2_loader::Library::load(&unpacked.binary).map_err(|e| e.to_string())?;
    println!(
        "loaded {} ({} fmi2* functions resolved), {}",
        unpacked.binary.display(),
        fmi2_loader::FMI2_FUNCTIONS.len()
            + if lib.has_model_exchange() {
                fmi2_loader::FMI2_ME_FUNCTIONS.len()
            } else {
                0
            },
        unpacked.binary_source,
    );
    Ok(Loaded {
        unpacked,
        lib,
        info,
    })
}

fn run(fmu_dir: &Path, out: &Path, binary_dir: Option<&Path>) -> Result<bool, String> {
    let fmus = Fmus {
        plant: load(fmu_dir, &PLANT, binary_dir, "plant_fmu")?,
        controller: load(fmu_dir, &CONTROLLER, binary_dir, "controller_fmu")?,
    };
    let failed = checks::run_all(&fmus);
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let resources = [
        fmus.plant.resource_uri("")?,
        fmus.controller.resource_uri("")?,
    ];
    let mut runs_ok = true;
    for (mode, file) in [(Mode::Imc, "imc.csv"), (Mode::Pid, "pid.csv")] {
        let result = cosim::run(
            &fmus.plant.lib,
            &fmus.controller.lib,
            [&resources[0], &resources[1]],
            mode,
            1e-3,
            1.0,
        );
        match result {
            Ok(rows) => {
                let path = out.join(file);
                std::fs::write(&path, cosim::csv(&rows))
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                println!("wrote {} ({} rows)", path.display(), rows.len());
            }
            Err(e) => {
                runs_ok = false;
                println!("FAIL closed loop {mode:?}: {e}");
            }
        }
    }
    if failed > 0 {
        println!("{failed} of {} checks failed", checks::CHECKS.len());
    }
    Ok(failed == 0 && runs_ok)
}

/// The pairs of files to compare: `imc.csv` and `pid.csv` of two directories, or two files.
fn compare_pairs(a: &Path, b: &Path) -> Vec<(String, PathBuf, PathBuf)> {
    if a.is_dir() && b.is_dir() {
        ["imc.csv", "pid.csv"]
            .into_iter()
            .map(|f| (f.to_owned(), a.join(f), b.join(f)))
            .collect()
    } else {
        let name = a.file_name().map_or_else(
            || a.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        vec![(name, a.to_path_buf(), b.to_path_buf())]
    }
}

fn compare(a: &Path, b: &Path, tolerance: f64) -> Result<bool, String> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(format!("--tolerance {tolerance} must be finite and >= 0"));
    }
    let mut all_ok = true;
    for (name, pa, pb) in compare_pairs(a, b) {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))
        };
        let (ta, tb) = (read(&pa)?, read(&pb)?);
        let (da, db) = (pa.display().to_string(), pb.display().to_string());
        match compare::compare_csv((&da, &ta), (&db, &tb), tolerance) {
            Ok(diff) => {
                print!("{}", compare::table(&name, &diff, tolerance));
                if !diff.passed() {
                    all_ok = false;
                    println!("FAIL {name}: values outside the tolerance {tolerance:e}");
                }
            }
            Err(e) => {
                all_ok = false;
                println!("FAIL {name}: {e}");
            }
        }
    }
    Ok(all_ok)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run {
            fmu_dir,
            out,
            binary_dir,
        } => run(fmu_dir, out, binary_dir.as_deref()),
        Command::Compare { a, b, tolerance } => compare(a, b, *tolerance),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
