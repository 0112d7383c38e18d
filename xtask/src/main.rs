//! `cargo xtask`: the project's automation, in Rust (matklad/cargo-xtask).
//!
//! Run it through the alias in `.cargo/config.toml`:
//!
//! - `cargo xtask fmu`: build the FMU crates in release mode and package each one as
//!   `target/fmu/<modelIdentifier>.fmu` (reproducible zip, XML rendered from
//!   `model-description`), and `target/ssp/ScaraRobot.ssp` (plant and controller coupled,
//!   SSP 1.0) and `target/ssp/ScaraTrajectory.ssp` (the three FMUs coupled).
//! - `cargo xtask test`: run every test: the FMUs, `cargo test --workspace`, then the Python
//!   (FMPy) tests in a venv at `integration-tests/python/.venv` and the sweep package's tests
//!   (`python/tests`).
//! - `cargo xtask simulate [options] [--plot FILE.png]`: the FMUs, then one closed-loop run
//!   with the Rust master (`scara-master closed-loop`, built with the light `tools` profile),
//!   printing the step-response metrics; `--plot` draws the run.
//! - `cargo xtask sweep [options]`: the FMUs, then parameter sweeps of the closed loop on Dask
//!   (`python -m scara_sweep`, the package in `python/`, in the venv of the Python tests).
//! - `cargo xtask bench [--quick | --report-only]`: the benchmarks and the performance report
//!   (`docs/performance.md`); `cargo xtask bench --layer-checks`: what
//!   the FMI layer's checks cost (`docs/fmi-layer-cost.md`).
//! - `cargo xtask paper`: the paper reproduction (`scara-master paper`) into `target/paper`,
//!   `docs/paper-report.md`, and the figures (`integration-tests/python/paper_figures.py`).
//!
//! - `cargo xtask fuzz [--seconds N] [target ...]`: libFuzzer on random FMI call sequences;
//!   `--replay <file>` replays a fuzz artifact, `--coverage` prints the generator's coverage.
//! - `cargo xtask valgrind`: memcheck over the integration tests and an FMPy run.
//! - `cargo xtask qemu`: the FMI 3.0 aarch64-linux binaries under qemu-user, their closed loop
//!   against x86_64's (a stage of `cargo xtask test`).
//! - `cargo xtask new-fmu <name>`: a new FMU (a first-order DC motor) from the template
//!   `xtask/templates/dc-motor/`: its folder, its registry line, the generated files;
//!   `--self-test` proves in a copy of the workspace that this is all an FMU takes.
//! - `cargo xtask dist [--linux64-only] [--out DIR]`: the release bundle
//!   `target/dist/scara-fmu-<version>/` (the archives, the docs as HTML, `SHA256SUMS`).
//!
//! The command line is one `clap` definition (`Cli`, `cargo xtask help`); child builds go
//! through `$CARGO`.

mod bench;
mod callgrind;
mod dist;
mod fmu;
mod fuzz;
mod html;
mod layer_checks;
mod libclang;
mod new_fmu;
mod paper;
mod platform;
mod python;
mod qemu;
mod simulate;
mod ssp;
mod sweep;
mod test;
mod valgrind;
mod wine;

use std::{
    env,
    path::{Path, PathBuf},
    process::{Command, ExitCode},
};

use clap::{Parser, Subcommand, builder::PossibleValuesParser};

type DynError = Box<dyn std::error::Error>;

/// The project's automation: build and package the FMUs, run the tests, a simulation, the
/// paper reproduction, the benchmarks, the fuzzers and valgrind.
#[derive(Debug, Parser)]
#[command(
    name = "cargo xtask",
    bin_name = "cargo xtask",
    arg_required_else_help = true
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Build and package the FMUs: target/fmu/*.fmu, target/ssp/*.ssp
    ///
    /// Builds the FMU crates (release) and packages each as target/fmu/*.fmu (named by its
    /// modelIdentifier) and, from the FMI 3.0 crates, target/fmu/fmi3/*.fmu, then the coupled
    /// systems target/ssp/ScaraRobot.ssp and target/ssp/ScaraTrajectory.ssp. Default: linux64
    /// and win64 (cross-built with MinGW-w64) when the Windows target and linker are there,
    /// else linux64 and a note on what to install; the FMI 3.0 archives likewise get
    /// x86_64-linux, x86_64-windows and aarch64-linux (cross-built with gcc-aarch64-linux-gnu).
    Fmu {
        /// Only these binaries (`linux64`: linux64 and x86_64-linux; `win64`: win64 and
        /// x86_64-windows; `all`: every platform, an error naming what to install if a cross
        /// build cannot be made)
        #[arg(
            long,
            value_name = "PLATFORM",
            value_parser = PossibleValuesParser::new(["linux64", "win64", "all"])
        )]
        platform: Option<String>,
    },
    /// Run every test: the FMUs, cargo test --workspace, FMPy, win64 under Wine, a rebuild
    ///
    /// Stage by stage, stopping at the first failure: libclang, cargo xtask fmu --platform all,
    /// cargo test --workspace, the Python (FMPy) tests, the sweep package's tests (python/tests,
    /// when there), the win64 binaries under Wine, the FMI 3.0 aarch64-linux binaries under
    /// qemu-user, the add-an-FMU test (new-fmu --self-test), and a
    /// second build of the archives in target/repro that must give the same bytes.
    Test,
    /// Build the FMUs, run them in closed loop, print the metrics (options: simulate --help)
    ///
    /// Every argument is passed on unchanged; `cargo xtask simulate --help` lists them.
    /// Defaults: IMC, 1 ms, 0..1 s, Gauss-Seidel; with --out, also writes the CSV; with
    /// --plot FILE.png (this command's own option), also draws the run.
    #[command(disable_help_flag = true)]
    Simulate {
        /// The simulation's options, passed on verbatim
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
        args: Vec<String>,
    },
    /// Build the FMUs, run parameter sweeps on Dask (python -m scara_sweep; options: sweep
    /// --help)
    ///
    /// Builds the FMUs, installs the sweep package (python/) and its pins into the venv of
    /// the Python tests (integration-tests/python/.venv), then runs `python -m scara_sweep
    /// --fmu-dir target/fmu ARGS` in the project root. Every argument is passed on unchanged;
    /// `cargo xtask sweep --help` prints the package's options. Results: target/sweep.
    /// `cargo xtask sweep --study` (alone) runs the robustness study of docs/sweeps.md (IMC
    /// and PID over lambda1 x m2) and copies its summary and heat maps into docs/.
    #[command(disable_help_flag = true)]
    Sweep {
        /// The sweep's options, passed on verbatim
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
        args: Vec<String>,
    },
    /// Reproduce the paper: target/paper, the figures and docs/paper-report.md
    ///
    /// The Gauss-Seidel cases plus the Jacobi ones: target/paper/*.csv (one per case) and
    /// report.md, the figures (integration-tests/python/paper_figures.py), docs/paper-report.md
    /// and the generated tables of docs/paper.md and docs/tracking.md.
    Paper,
    /// Benchmarks and their report: docs/performance.md
    ///
    /// Criterion benchmarks (the packaged FMUs through the C ABI, the same physics direct in
    /// Rust, integrator work-precision, scale) and the same coupled loop driven by FMPy; writes
    /// target/bench/report.md and, with --write-docs, docs/performance.md.
    Bench {
        /// Shorter warm-up and measurement (0.5 s / 1 s per benchmark): a smoke run, whose report
        /// goes to target/bench/report.md only
        #[arg(long, conflicts_with_all = ["report_only", "write_docs"])]
        quick: bool,
        /// Only re-render the report from the last run's results
        #[arg(long)]
        report_only: bool,
        /// Also write the committed report into docs/performance.md (not with --quick); with --layer-checks: the table of
        /// docs/fmi-layer-cost.md
        #[arg(long)]
        write_docs: bool,
        /// Instead of the benchmarks: what the FMI layer's checks cost. Builds the FMUs under
        /// target/layer-checks with the checks of the Get, Set and DoStep straight paths
        /// taken out step by step (fmi2-export's layer-check-* features; never packaged), and
        /// times each build against the direct loop: target/layer-checks/report.md
        #[arg(long, conflicts_with_all = ["quick", "report_only"])]
        layer_checks: bool,
    },
    /// Memcheck over the Rust integration tests and an FMPy run of every FMU
    #[command(long_about = valgrind::HELP)]
    Valgrind,
    /// The FMI 3.0 aarch64-linux binaries under qemu-user: their closed loop = x86_64's
    ///
    /// Builds the archives (every platform the toolchains allow, installing the aarch64 cross
    /// toolchain and qemu-user when root on Debian), cross-builds scara-master for
    /// aarch64-unknown-linux-gnu (profile tools), runs the FMI 3.0 closed loop (IMC and PID,
    /// 1 ms, 1 s) natively and under qemu-aarch64, and compares the angles to 1e-12 rad: the
    /// stage of `cargo xtask test`, alone. Results: target/qemu.
    Qemu,
    /// The Windows binaries under Wine: win64 (FMI 2.0) and x86_64-windows (FMI 3.0)
    ///
    /// Builds the archives (every platform the toolchains allow), builds scara-abi-master
    /// natively and for Windows and scara-master for Windows (profile tools), runs the
    /// conformance checks and the IMC and PID closed loops of both versions under Wine in a
    /// fresh prefix, and compares them with the native runs (angles to 1e-12 rad): the stage of
    /// `cargo xtask test`, alone. Results: target/wine.
    Wine,
    /// The release bundle: `target/dist/scara-fmu-<version>/` and its .zip
    ///
    /// Builds the archives for linux64 and win64 (as `cargo xtask fmu --platform all`; fails
    /// if win64 cannot be built, unless --linux64-only), then writes every .fmu, both .ssp,
    /// the documentation as HTML (html/README.html), the licences, a README.md for users
    /// without Rust and SHA256SUMS (`sha256sum -c SHA256SUMS`) into `DIR/scara-fmu-<version>/`,
    /// and the same folder as `DIR/scara-fmu-<version>.zip`. Two runs give the same bytes.
    Dist {
        /// A bundle without win64 binaries, named `scara-fmu-<version>-linux64`
        #[arg(long)]
        linux64_only: bool,
        /// Where to write the bundle (default: target/dist; relative to the current
        /// directory)
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// A new FMU from the template (a first-order DC motor): its folder and one registry line
    ///
    /// Writes NAME-fmu/ (the cdylib crate NAME-fmu, inside it the library crate NAME, its
    /// README, variable table, model and tests) from xtask/templates/dc-motor/, adds the line
    /// `fmu!(NAME::variables::..., "NAME-fmu", "NAME_calls")` to fmu_registry::FMUS (and the
    /// library to fmu-registry/Cargo.toml), then regenerates the committed XML (UPDATE_XML=1
    /// cargo test -p fmu-registry --test fresh), what lists the FMUs (UPDATE_GENERATED=1 ...
    /// --test generated) and the new fuzz target's seeds. With --self-test, instead: the add-an-FMU test
    /// of docs/design/adding-an-fmu.md, in a copy of the workspace under
    /// target/new-fmu-check.
    NewFmu {
        /// The new FMU's name: lowercase letters, digits and `_` (e.g. `motor`)
        #[arg(value_name = "NAME", required_unless_present = "self_test")]
        name: Option<String>,
        /// Run `new-fmu motor` in a copy of the workspace, then build, test, package and
        /// validate the motor, and check that nothing else changed
        #[arg(long, conflicts_with = "name")]
        self_test: bool,
    },
    /// libFuzzer (nightly, ASan) on random FMI call sequences, N s per target
    ///
    /// Runs each target (default: all, one per FMU of the registry) for --seconds; installs cargo-fuzz if missing. A
    /// crash, oracle mismatch, sanitizer report or hang fails it; the input is saved under
    /// fuzz/artifacts/TARGET/. With --replay or --coverage it does not fuzz (and needs no
    /// nightly): it runs that test of the FMU crate's tests/call_sequences.rs.
    Fuzz {
        /// Seconds per target
        #[arg(long, value_name = "N", default_value_t = fuzz::DEFAULT_SECONDS)]
        seconds: u64,
        /// Replay one input (a fuzz artifact) against the oracle, printing its decoded calls
        /// and the trace; the target is the one named, else the artifact's directory
        /// (fuzz/artifacts/TARGET/)
        #[arg(long, value_name = "FILE", conflicts_with_all = ["coverage", "seconds"])]
        replay: Option<PathBuf>,
        /// Print how often each function answered what over 300 pseudo-random sequences of
        /// each target, and check that every function is reached
        #[arg(long, conflicts_with = "seconds")]
        coverage: bool,
        /// The targets (default: all)
        #[arg(value_name = "TARGET", value_parser = PossibleValuesParser::new(fuzz::TARGETS))]
        targets: Vec<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Fmu { platform } => platform
            .as_deref()
            .map_or(Ok(platform::Selection::Auto), platform::Selection::parse)
            .and_then(fmu::build_and_package),
        Cmd::Test => test::run(),
        Cmd::Simulate { args } => {
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            simulate::run(&args)
        }
        Cmd::Sweep { args } => sweep::run(&args),
        Cmd::Paper => paper::run(),
        Cmd::Bench {
            layer_checks: true,
            write_docs,
            ..
        } => layer_checks::run_experiment(write_docs),
        Cmd::Bench {
            quick,
            report_only,
            write_docs,
            layer_checks: false,
        } => bench::run_bench(quick, !report_only, write_docs),
        Cmd::Fuzz {
            seconds,
            replay,
            coverage,
            targets,
        } => {
            let targets: Vec<&str> = targets.iter().map(String::as_str).collect();
            match replay {
                Some(file) => fuzz::replay(&file, &targets),
                None if coverage => fuzz::coverage(&targets),
                None => fuzz::run(seconds, &targets),
            }
        }
        Cmd::Valgrind => valgrind::run(),
        Cmd::Qemu => fmu::package_into(&target_dir(), platform::Selection::Auto, false)
            .and_then(|()| qemu::run()),
        Cmd::Wine => fmu::package_into(&target_dir(), platform::Selection::Auto, false)
            .and_then(|()| wine::run()),
        Cmd::NewFmu {
            self_test: true, ..
        } => new_fmu::self_test(),
        Cmd::NewFmu { name, .. } => new_fmu::run(name.as_deref().unwrap_or_default()),
        Cmd::Dist { linux64_only, out } => dist::run(linux64_only, out.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root: the parent of this crate's manifest directory.
fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` (relative to the current directory, as cargo
/// reads it) or `<project root>/target`.
fn target_dir() -> PathBuf {
    match env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            let dir = if dir.is_absolute() {
                dir
            } else {
                env::current_dir().map(|cwd| cwd.join(&dir)).unwrap_or(dir)
            };
            dir.canonicalize().unwrap_or(dir)
        }
        _ => project_root().join("target"),
    }
}

/// A `cargo` command (the one running us, from `$CARGO`) in the project root, pointed at the same
/// target directory whatever its own working directory.
fn cargo() -> Command {
    let mut cmd = Command::new(env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    cmd.current_dir(project_root());
    if env::var_os("CARGO_TARGET_DIR").is_some() {
        cmd.env("CARGO_TARGET_DIR", target_dir());
    }
    cmd
}

/// The cargo profile of the tools the xtask builds and runs (`scara-master`): `[profile.tools]`
/// of the workspace manifest, the release build without LTO and with parallel code
/// generation. The FMUs keep `release`.
const TOOLS_PROFILE: &str = "tools";

/// The Rust master, built first (once per process) with the tools profile, cargo's progress
/// on stderr: a command that runs the binary `<target>/tools/scara-master` itself, in the
/// caller's working directory (so that its relative paths are the caller's), with
/// `CARGO_TARGET_DIR` set so that it finds the archives of `<target>/fmu` (callers build the
/// FMUs and check libclang first).
fn scara_master() -> Result<Command, DynError> {
    let mut cmd = Command::new(scara_master_binary()?);
    cmd.env("CARGO_TARGET_DIR", target_dir());
    Ok(cmd)
}

/// The path of the Rust master `<target>/tools/scara-master`, built first (once per process,
/// [`TOOLS_PROFILE`]): what [`scara_master`] runs, and what `cargo xtask sweep` gives the
/// sweep package's native engine (`SCARA_MASTER`).
fn scara_master_binary() -> Result<PathBuf, DynError> {
    static BUILT: std::sync::OnceLock<Result<PathBuf, String>> = std::sync::OnceLock::new();
    let binary = BUILT
        .get_or_init(|| {
            eprintln!("==> building the master (scara-master, profile {TOOLS_PROFILE})");
            let mut build = cargo();
            build.args([
                "build",
                "--profile",
                TOOLS_PROFILE,
                "-p",
                "scara-master",
                "--bin",
                "scara-master",
            ]);
            run(&mut build).map_err(|e| e.to_string())?;
            Ok(target_dir()
                .join(TOOLS_PROFILE)
                .join(format!("scara-master{}", env::consts::EXE_SUFFIX)))
        })
        .clone()?;
    Ok(binary)
}

/// Runs `cmd` to completion, echoing it first; a non-zero exit is an error.
fn run(cmd: &mut Command) -> Result<(), DynError> {
    let line = display(cmd);
    eprintln!("$ {line}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run `{line}`: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`{line}` failed ({status})").into())
    }
}

fn display(cmd: &Command) -> String {
    let mut parts = vec![Path::new(cmd.get_program()).display().to_string()];
    parts.extend(cmd.get_args().map(|a| a.to_string_lossy().into_owned()));
    parts.join(" ")
}

/// Replaces the text between the lines `begin` and `end` of the file at `path` with `body`
/// (markers kept); writes only if something changed.
fn replace_between_markers(
    path: &Path,
    begin: &str,
    end: &str,
    body: &str,
) -> Result<(), DynError> {
    let text = std::fs::read_to_string(path)?;
    let new = xtask::replace_block(&text, begin, begin, end, body)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if new != text {
        std::fs::write(path, new)?;
    }
    Ok(())
}

/// `path` relative to the project root when it lies inside it, for messages.
fn pretty(path: &Path) -> String {
    path.strip_prefix(project_root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// True when we may install system packages ourselves: root on Debian or Ubuntu.
fn root_on_debian() -> bool {
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|out| out.status.success() && out.stdout.trim_ascii() == b"0");
    root && Path::new("/etc/debian_version").exists()
}

/// `find()`; when it finds nothing and we are root on Debian, `apt-get install <package>`
/// and `find()` again; else the error `missing`, which says how to install it.
fn find_or_install<T>(
    find: impl Fn() -> Option<T>,
    what: &str,
    package: &str,
    missing: &str,
) -> Result<T, DynError> {
    if let Some(found) = find() {
        return Ok(found);
    }
    if root_on_debian() {
        eprintln!("{what} not found: installing {package}");
        apt_install(&[package])?;
        if let Some(found) = find() {
            return Ok(found);
        }
    }
    Err(missing.into())
}

/// `apt-get update` then `apt-get install -y <packages>`, non-interactively.
fn apt_install(packages: &[&str]) -> Result<(), DynError> {
    let apt = || {
        let mut cmd = Command::new("apt-get");
        cmd.env("DEBIAN_FRONTEND", "noninteractive");
        cmd
    };
    run(apt().arg("update"))?;
    run(apt().args(["install", "-y"]).args(packages))
}

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, Parser, error::ErrorKind};

    use super::{Cli, Cmd};

    /// Every command answers `--help` with its own help (its options and their defaults), not
    /// an error; `simulate` passes it on to the master, whose help lists the options.
    #[test]
    fn every_command_has_help() {
        for sub in Cli::command().get_subcommands() {
            let name = sub.get_name().to_owned();
            if name == "simulate" {
                let cli = Cli::try_parse_from(["cargo xtask", "simulate", "--help"]).unwrap();
                assert!(matches!(cli.command, Cmd::Simulate { args } if args == ["--help"]));
                continue;
            }
            if name == "sweep" {
                let cli = Cli::try_parse_from(["cargo xtask", "sweep", "--help"]).unwrap();
                assert!(matches!(cli.command, Cmd::Sweep { args } if args == ["--help"]));
                continue;
            }
            let e = Cli::try_parse_from(["cargo xtask", name.as_str(), "--help"]).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::DisplayHelp, "{name}: {e}");
            let help = e.to_string();
            assert!(
                help.contains(&format!("Usage: cargo xtask {name}")),
                "{help}"
            );
            for arg in sub.get_arguments().filter(|a| a.get_long().is_some()) {
                let long = format!("--{}", arg.get_long().unwrap());
                assert!(help.contains(&long), "{name} --help lacks {long}: {help}");
            }
        }
    }

    /// A quick (smoke) bench never rewrites the committed report: `--quick --write-docs` is
    /// refused, and without `--write-docs` only target/bench/report.md is written.
    #[test]
    fn a_quick_bench_writes_no_tracked_file() {
        let e =
            Cli::try_parse_from(["cargo xtask", "bench", "--quick", "--write-docs"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ArgumentConflict, "{e}");
        let cli = Cli::try_parse_from(["cargo xtask", "bench", "--quick"]).unwrap();
        assert!(matches!(
            cli.command,
            Cmd::Bench {
                quick: true,
                write_docs: false,
                ..
            }
        ));
        let (report, docs) = crate::bench::report_paths(false);
        assert!(
            report.starts_with(crate::target_dir()),
            "{}",
            report.display()
        );
        assert!(docs.is_none());
        let (_, docs) = crate::bench::report_paths(true);
        assert!(docs.unwrap().ends_with("docs/performance.md"));
    }

    /// `cargo xtask sweep` takes every argument as the package's, options and values alike.
    #[test]
    fn sweep_passes_everything_on() {
        let args = [
            "--grid",
            "plant.m2=0.032:0.128:10",
            "--samples",
            "100",
            "--normal",
            "plant.m2=0.08:0.01",
            "--mode",
            "both",
            "--step",
            "0.001",
            "--set",
            "controller.lambda1=-1",
            "-h",
        ];
        let cli = Cli::try_parse_from(["cargo xtask", "sweep"].into_iter().chain(args)).unwrap();
        assert!(matches!(cli.command, Cmd::Sweep { args: got } if got == args));
        let cli = Cli::try_parse_from(["cargo xtask", "sweep"]).unwrap();
        assert!(matches!(cli.command, Cmd::Sweep { args } if args.is_empty()));
    }

    /// `--opt=value` is the same as `--opt value`.
    #[test]
    fn options_take_the_equals_spelling() {
        for args in [
            ["cargo xtask", "fmu", "--platform=linux64"].as_slice(),
            ["cargo xtask", "fmu", "--platform", "linux64"].as_slice(),
        ] {
            let cli = Cli::try_parse_from(args).unwrap();
            assert!(matches!(cli.command, Cmd::Fmu { platform: Some(p) } if p == "linux64"));
        }
        let cli = Cli::try_parse_from(["cargo xtask", "fuzz", "--seconds=7"]).unwrap();
        assert!(matches!(cli.command, Cmd::Fuzz { seconds: 7, .. }));
        let e = Cli::try_parse_from(["cargo xtask", "fmu", "--platform=mac"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue, "{e}");
    }
}
