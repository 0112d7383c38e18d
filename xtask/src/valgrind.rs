//! `cargo xtask valgrind`: memcheck over the Rust master's integration tests and over an FMPy
//! run of every FMU, with a summary.
//!
//! - Rust: the test binaries of `integration-tests/tests/{reload,threads}.rs` and of each FMU's
//!   own `integration-tests/tests/<crate>.rs` where it has one (`<crate>` the crate name of
//!   its cdylib package in `fmu_registry::FMUS`: `plant_fmu.rs`, `controller_fmu.rs`), built
//!   in the test profile (the FMUs are the release libraries of the archives), each under
//!   valgrind with no suppressions.
//! - FMPy: `integration-tests/python/valgrind_fmpy.py` in the test venv with
//!   `PYTHONMALLOC=malloc` and `integration-tests/valgrind/python.supp` (reports entirely
//!   inside the interpreter, numpy and ld.so).
//! - Model Exchange: the closed loop through the three FMUs' ME interface,
//!   `scara-master closed-loop --interface me --trajectory line --stop 0.3` (`ME_ARGS`; the
//!   master of the tools profile, no suppressions): every ME call of the plant (SetTime,
//!   SetContinuousStates, GetDerivatives, CompletedIntegratorStep), the controller's sample
//!   events and the trajectory's start event, with the instances terminated and freed.
//! - FMI 3.0: the Co-Simulation closed loop through the three FMI 3.0 archives
//!   (`target/fmu/fmi3/`), `scara-master closed-loop --fmi-version 3 --trajectory line --stop
//!   0.3` (`FMI3_ARGS`; the fmi crate's FMI 3.0 importer: `fmi3InstantiateCoSimulation`,
//!   `fmi3EnterInitializationMode`, `fmi3DoStep` with its out-arguments, `fmi3GetFloat64`/
//!   `fmi3SetFloat64`, `fmi3Terminate`, `fmi3FreeInstance`), no suppressions.
//!
//! Every run uses `--leak-check=full --errors-for-leak-kinds=definite,indirect
//! --error-exitcode=1`: an error, or a definitely or indirectly lost block, fails it.
//! `--keep-debuginfo=yes` keeps the symbols of the FMU libraries the importers `dlclose`, so a
//! leak in one is shown with its frames. The runs share the CPUs (valgrind runs a process on
//! one core); logs go to `<target>/valgrind/<run>.valgrind.log`, the programs' own output to
//! `<run>.out`. valgrind itself is installed with apt-get when missing and we are root on
//! Debian.

use std::{
    fs,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    thread,
    time::{Duration, Instant},
};

use rayon::iter::{ParallelBridge as _, ParallelIterator as _};
use serde::Deserialize;

use crate::{
    DynError, cargo, display, find_or_install, fmu, libclang, pretty, project_root, python,
    target_dir,
};

/// The long help of `cargo xtask valgrind --help`.
pub(crate) const HELP: &str = "\
Builds the FMUs, the integration tests reload, threads and each FMU's own (integration-tests/
tests/<crate>.rs of the registry's cdylib crates: plant_fmu, controller_fmu), and the Python venv,
then runs under valgrind (memcheck) each test binary, integration-tests/python/valgrind_fmpy.py
(every FMU of target/fmu/fmus.json through FMPy: 1000 instantiate/free cycles, 100
dlopen/dlclose cycles and 1000 FMU-state get/set/serialize/deserialize/free rounds each) and
the Model Exchange closed loop (scara-master closed-loop --interface me --trajectory line
--stop 0.3: the three FMUs instantiated as fmi2ModelExchange, the plant integrated by the
master, the controller's sample events) and the FMI 3.0 closed loop (scara-master
closed-loop --fmi-version 3 --trajectory line --stop 0.3: the three FMI 3.0 archives of
target/fmu/fmi3/ in Co-Simulation), and prints the errors and definitely/indirectly
lost bytes of every run. Fails if any run has an error or a lost block. Logs:
<target>/valgrind/.
";

/// The integration tests of all FMUs run under valgrind (besides each FMU's own).
const SHARED_TESTS: &[&str] = &["threads", "reload"];
/// A rough cost (s) of the tests under valgrind, to start the longest first; a test not listed
/// (a new FMU's) costs [`DEFAULT_COST`].
const COSTS: &[(&str, u32)] = &[
    ("threads", 45),
    ("controller_fmu", 25),
    ("reload", 20),
    ("plant_fmu", 15),
];
const DEFAULT_COST: u32 = 20;
const FMPY_COST: u32 = 60;
const ME_COST: u32 = 5;
const FMI3_COST: u32 = 5;

/// The Model Exchange run's arguments to `scara-master`: the closed loop of all three FMUs
/// through their ME interface (the master integrates the plant with DOP853 between the
/// controller's samples, every 1 ms, and the trajectory's start at 0.1 s), 0.3 s of it: some
/// 300 event iterations and 6 000 evaluations of the plant's derivatives, a few seconds under
/// valgrind. The CSV goes to stdout (the job's `.out` file), its last row the summary's note.
const ME_ARGS: &[&str] = &[
    "closed-loop",
    "--interface",
    "me",
    "--trajectory",
    "line",
    "--stop",
    "0.3",
];

/// The FMI 3.0 run's arguments to `scara-master`: the Co-Simulation closed loop of the three
/// FMI 3.0 archives with the line trajectory, 0.3 s at 1 ms (300 steps of each FMU through
/// the fmi crate's FMI 3.0 importer), a few seconds under valgrind; the CSV to stdout.
const FMI3_ARGS: &[&str] = &[
    "closed-loop",
    "--fmi-version",
    "3",
    "--trajectory",
    "line",
    "--stop",
    "0.3",
];

/// The integration tests run under valgrind with their cost: [`SHARED_TESTS`], then, for each
/// FMU of the registry, `integration-tests/tests/<crate>.rs` if it exists; in the order of
/// [`COSTS`] (the order they are reported in when costs tie).
fn rust_tests() -> Vec<(String, u32)> {
    let own = fmu::FMUS.iter().map(|f| f.crate_name()).filter(|name| {
        project_root()
            .join(format!("integration-tests/tests/{name}.rs"))
            .is_file()
    });
    let mut tests: Vec<String> = SHARED_TESTS.iter().map(|s| s.to_string()).collect();
    tests.extend(own);
    let rank = |name: &str| {
        COSTS
            .iter()
            .position(|(n, _)| *n == name)
            .unwrap_or(COSTS.len())
    };
    tests.sort_by_key(|name| rank(name));
    tests
        .into_iter()
        .map(|name| {
            let cost = COSTS
                .iter()
                .find(|(n, _)| *n == name)
                .map_or(DEFAULT_COST, |(_, c)| *c);
            (name, cost)
        })
        .collect()
}

/// The memcheck options of every run.
const MEMCHECK: &[&str] = &[
    "--tool=memcheck",
    "--leak-check=full",
    "--show-leak-kinds=definite,indirect",
    "--errors-for-leak-kinds=definite,indirect",
    "--error-exitcode=1",
    "--keep-debuginfo=yes",
    "--num-callers=40",
];

pub(crate) fn run() -> Result<(), DynError> {
    let started = Instant::now();
    let version = ensure_valgrind()?;
    libclang::ensure()?;
    fmu::build_and_package_quietly()?;
    let rust_tests = rust_tests();
    let tests = test_binaries(&rust_tests)?;
    let python = python::venv_python()?;

    let out_dir = target_dir().join("valgrind");
    fs::create_dir_all(&out_dir)?;
    let mut jobs: Vec<Job> = rust_tests
        .iter()
        .map(|(name, cost)| rust_job(name, *cost, &tests, &out_dir))
        .collect::<Result<_, _>>()?;
    jobs.push(me_job(&out_dir)?);
    jobs.push(fmi3_job(&out_dir)?);
    match &python {
        Some(python) => jobs.push(fmpy_job(python, &out_dir)),
        None => {
            eprintln!("valgrind: integration-tests/python/requirements.txt is missing: no FMPy run")
        }
    }
    jobs.sort_by_key(|j| std::cmp::Reverse(j.cost));

    let workers = thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len());
    eprintln!(
        "valgrind: {version}, {} runs on {workers} CPUs, logs in {}",
        jobs.len(),
        pretty(&out_dir)
    );
    let outcomes = run_jobs(jobs, workers)?;

    println!(
        "\nvalgrind (memcheck) summary, logs in {}:",
        pretty(&out_dir)
    );
    let mut failed = Vec::new();
    for o in &outcomes {
        let verdict = if o.passed() { "ok" } else { "FAILED" };
        println!(
            "  {:<30} {verdict:<6} {:>6.1} s  {}",
            o.job.title,
            o.elapsed.as_secs_f64(),
            o.note
        );
        for line in &o.summary {
            println!("      {line}");
        }
        if !o.passed() {
            failed.push(format!(
                "{} ({}; output {})",
                o.job.title,
                pretty(&o.job.log),
                pretty(&o.job.out)
            ));
        }
    }
    println!(
        "valgrind: {} of {} runs clean, {:.0} s in all",
        outcomes.len() - failed.len(),
        outcomes.len(),
        started.elapsed().as_secs_f64()
    );
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("valgrind found problems in: {}", failed.join(", ")).into())
    }
}

/// `valgrind --version`, installing valgrind first if it is missing and we may.
fn ensure_valgrind() -> Result<String, DynError> {
    let version = || {
        Command::new("valgrind")
            .arg("--version")
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    find_or_install(
        version,
        "valgrind",
        "valgrind",
        "valgrind is required: install it (e.g. `sudo apt-get install valgrind`)",
    )
}

/// Builds the integration tests `rust_tests` ([`rust_tests`]; `cargo test --no-run`) and
/// returns each one's executable, from cargo's JSON messages.
fn test_binaries(rust_tests: &[(String, u32)]) -> Result<Vec<(String, PathBuf)>, DynError> {
    let mut cmd = cargo();
    cmd.args([
        "test",
        "-p",
        "integration-tests",
        "--no-run",
        "--message-format=json",
    ]);
    for (name, _) in rust_tests {
        cmd.args(["--test", name]);
    }
    eprintln!("$ {}", display(&cmd));
    let out = cmd.stderr(Stdio::inherit()).output()?;
    if !out.status.success() {
        return Err(format!("`{}` failed ({})", display(&cmd), out.status).into());
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    Ok(stdout.lines().filter_map(test_executable).collect())
}

/// A line of cargo's `--message-format=json` output: the part we read.
#[derive(Debug, Deserialize)]
struct CargoMessage {
    reason: String,
    target: Option<CargoTarget>,
    executable: Option<PathBuf>,
}

#[derive(Debug, Deserialize)]
struct CargoTarget {
    kind: Vec<String>,
    name: String,
}

/// `(target name, executable)` of a cargo `compiler-artifact` message for a test target.
fn test_executable(line: &str) -> Option<(String, PathBuf)> {
    let message: CargoMessage = serde_json::from_str(line).ok()?;
    if message.reason != "compiler-artifact" {
        return None;
    }
    let target = message.target?;
    if target.kind != ["test"] {
        return None;
    }
    Some((target.name, message.executable?))
}

/// One program under valgrind.
#[derive(Debug)]
struct Job {
    title: String,
    cost: u32,
    command: Command,
    log: PathBuf,
    out: PathBuf,
    /// The start of the program's result line (the test harness' or the script's), shown in
    /// the summary.
    note_prefix: &'static str,
}

fn valgrind(log: &Path) -> Command {
    let mut cmd = Command::new("valgrind");
    cmd.args(MEMCHECK)
        .arg(format!("--log-file={}", log.display()));
    cmd
}

/// The environment's `CARGO_TARGET_DIR`, made absolute for children in other directories.
fn pin_target_dir(cmd: &mut Command) {
    if std::env::var_os("CARGO_TARGET_DIR").is_some() {
        cmd.env("CARGO_TARGET_DIR", target_dir());
    }
}

fn rust_job(
    name: &str,
    cost: u32,
    tests: &[(String, PathBuf)],
    out_dir: &Path,
) -> Result<Job, DynError> {
    let exe = tests
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, exe)| exe)
        .ok_or_else(|| format!("cargo built no test binary `{name}`"))?;
    let log = out_dir.join(format!("{name}.valgrind.log"));
    let mut command = valgrind(&log);
    // As `cargo test` runs it: in the package's directory.
    command
        .arg(exe)
        .current_dir(project_root().join("integration-tests"));
    pin_target_dir(&mut command);
    Ok(Job {
        title: format!("rust: integration-tests/tests/{name}.rs"),
        cost,
        command,
        out: out_dir.join(format!("{name}.out")),
        log,
        note_prefix: "test result:",
    })
}

/// The Model Exchange closed loop ([`ME_ARGS`]) under valgrind, by the master of the tools
/// profile (built here if needed), in the project root as `cargo xtask simulate` runs it.
fn me_job(out_dir: &Path) -> Result<Job, DynError> {
    let master = crate::scara_master()?;
    let log = out_dir.join("model_exchange.valgrind.log");
    let mut command = valgrind(&log);
    command
        .arg(master.get_program())
        .args(ME_ARGS)
        .current_dir(project_root());
    pin_target_dir(&mut command);
    Ok(Job {
        title: "me: scara-master closed-loop --interface me".to_owned(),
        cost: ME_COST,
        command,
        out: out_dir.join("model_exchange.out"),
        log,
        note_prefix: "",
    })
}

/// The FMI 3.0 closed loop ([`FMI3_ARGS`]) under valgrind, by the same master as
/// [`me_job`].
fn fmi3_job(out_dir: &Path) -> Result<Job, DynError> {
    let master = crate::scara_master()?;
    let log = out_dir.join("fmi3.valgrind.log");
    let mut command = valgrind(&log);
    command
        .arg(master.get_program())
        .args(FMI3_ARGS)
        .current_dir(project_root());
    pin_target_dir(&mut command);
    Ok(Job {
        title: "fmi3: scara-master closed-loop --fmi-version 3".to_owned(),
        cost: FMI3_COST,
        command,
        out: out_dir.join("fmi3.out"),
        log,
        note_prefix: "",
    })
}

fn fmpy_job(python: &Path, out_dir: &Path) -> Job {
    let log = out_dir.join("fmpy.valgrind.log");
    let root = project_root();
    let mut command = valgrind(&log);
    command
        .arg(format!(
            "--suppressions={}",
            root.join("integration-tests/valgrind/python.supp")
                .display()
        ))
        .arg(python)
        .arg(root.join("integration-tests/python/valgrind_fmpy.py"))
        .arg("--fmu-dir")
        .arg(target_dir().join("fmu"))
        .env("PYTHONMALLOC", "malloc")
        .current_dir(&root);
    Job {
        title: "fmpy: valgrind_fmpy.py".to_owned(),
        cost: FMPY_COST,
        command,
        out: out_dir.join("fmpy.out"),
        log,
        note_prefix: "valgrind_fmpy:",
    }
}

#[derive(Debug)]
struct Outcome {
    job: Job,
    exit_ok: bool,
    elapsed: Duration,
    /// valgrind's ERROR SUMMARY and lost-bytes lines of the main process.
    summary: Vec<String>,
    clean: bool,
    note: String,
}

impl Outcome {
    fn passed(&self) -> bool {
        self.exit_ok && self.clean
    }
}

/// Runs the jobs on a pool of `workers` threads, each taking the next job in order (longest
/// first) when it is free; the outcomes in the jobs' order.
fn run_jobs(jobs: Vec<Job>, workers: usize) -> Result<Vec<Outcome>, DynError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()?;
    let mut done: Vec<(usize, Outcome)> = pool.install(|| {
        jobs.into_iter()
            .enumerate()
            .par_bridge()
            .map(|(i, job)| {
                let outcome = run_job(job);
                eprintln!(
                    "valgrind: {} {} ({:.1} s)",
                    outcome.job.title,
                    if outcome.passed() { "ok" } else { "FAILED" },
                    outcome.elapsed.as_secs_f64()
                );
                (i, outcome)
            })
            .collect()
    });
    done.sort_by_key(|(i, _)| *i);
    Ok(done.into_iter().map(|(_, o)| o).collect())
}

fn run_job(mut job: Job) -> Outcome {
    eprintln!("$ {}", display(&job.command));
    let started = Instant::now();
    let status = fs::File::create(&job.out).and_then(|out| {
        let err = out.try_clone()?;
        job.command.stdout(out).stderr(err).status()
    });
    let elapsed = started.elapsed();
    let output = fs::read_to_string(&job.out).unwrap_or_default();
    let note = output
        .lines()
        .rev()
        .find(|l| l.starts_with(job.note_prefix))
        .unwrap_or("(no result line: see the output)")
        .to_owned();
    let (summary, clean) = match fs::read_to_string(&job.log) {
        Ok(log) => parse_log(&log),
        Err(e) => (vec![format!("no valgrind log: {e}")], false),
    };
    let exit_ok = match status {
        Ok(s) => s.success(),
        Err(e) => {
            let _ = fs::write(&job.out, format!("cannot run valgrind: {e}\n"));
            false
        }
    };
    Outcome {
        job,
        exit_ok,
        elapsed,
        summary,
        clean,
        note,
    }
}

/// The main process's `ERROR SUMMARY` and `definitely/indirectly lost` lines (without the
/// `==pid==` prefix), and whether they say 0 errors and 0 bytes lost.
fn parse_log(log: &str) -> (Vec<String>, bool) {
    // The first line names the process valgrind started; children (fork) log under others.
    let prefix = log
        .lines()
        .next()
        .and_then(|l| l.split_whitespace().next())
        .unwrap_or("==");
    let lines: Vec<&str> = log
        .lines()
        .filter_map(|l| l.strip_prefix(prefix))
        .map(str::trim)
        .collect();
    let find = |key: &str| lines.iter().rev().find(|l| l.starts_with(key)).copied();
    let mut summary = Vec::new();
    let mut clean = true;
    match find("ERROR SUMMARY:") {
        Some(l) => {
            clean &= l.starts_with("ERROR SUMMARY: 0 errors");
            summary.push(l.to_owned());
        }
        None => {
            clean = false;
            summary.push("no ERROR SUMMARY (did valgrind finish?)".to_owned());
        }
    }
    if find("All heap blocks were freed").is_some() {
        summary.push("All heap blocks were freed -- no leaks are possible".to_owned());
    } else {
        for key in ["definitely lost:", "indirectly lost:", "suppressed:"] {
            match find(key) {
                Some(l) => {
                    if key != "suppressed:" {
                        clean &= l.starts_with(&format!("{key} 0 bytes"));
                    }
                    summary.push(l.to_owned());
                }
                None if key == "suppressed:" => {}
                None => {
                    clean = false;
                    summary.push(format!("no `{key}` line"));
                }
            }
        }
    }
    (summary, clean)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every FMU with an integration test of its own is run, in the order of the costs.
    #[test]
    fn rust_tests_from_the_registry() {
        let tests = rust_tests();
        let names: Vec<&str> = tests.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["threads", "controller_fmu", "reload", "plant_fmu"]);
        assert_eq!(
            tests.iter().map(|t| t.1).collect::<Vec<_>>(),
            [45, 25, 20, 15]
        );
    }

    #[test]
    fn finds_test_executables_in_cargo_messages() {
        let line = r#"{"reason":"compiler-artifact","package_id":"x","target":{"kind":["test"],"crate_types":["bin"],"name":"plant_fmu","src_path":"/w/integration-tests/tests/plant_fmu.rs","test":true},"profile":{},"filenames":["/w/target/debug/deps/plant_fmu-0a"],"executable":"/w/target/debug/deps/plant_fmu-0a","fresh":true}"#;
        assert_eq!(
            test_executable(line),
            Some((
                "plant_fmu".to_owned(),
                PathBuf::from("/w/target/debug/deps/plant_fmu-0a")
            ))
        );
        let lib = line.replace(r#""kind":["test"]"#, r#""kind":["lib"]"#);
        assert_eq!(test_executable(&lib), None);
        assert_eq!(test_executable(r#"{"reason":"build-finished"}"#), None);
        assert_eq!(test_executable("not json"), None);
        // Escapes in the path are decoded.
        let quoted = line.replace("/w/target", r#"/w\"q\\/target"#);
        assert_eq!(
            test_executable(&quoted).map(|(_, exe)| exe),
            Some(PathBuf::from(r#"/w"q\/target/debug/deps/plant_fmu-0a"#))
        );
    }

    #[test]
    fn reads_the_main_process_summary() {
        let clean = "==7== Memcheck, a memory error detector\n\
                     ==8== ERROR SUMMARY: 3 errors from 1 contexts (suppressed: 0 from 0)\n\
                     ==7== LEAK SUMMARY:\n\
                     ==7==    definitely lost: 0 bytes in 0 blocks\n\
                     ==7==    indirectly lost: 0 bytes in 0 blocks\n\
                     ==7==      possibly lost: 48 bytes in 1 blocks\n\
                     ==7==         suppressed: 3,120 bytes in 53 blocks\n\
                     ==7== ERROR SUMMARY: 0 errors from 0 contexts (suppressed: 1320 from 62)\n";
        let (summary, ok) = parse_log(clean);
        assert!(ok, "{summary:?}");
        assert_eq!(summary.len(), 4);
        assert!(summary[0].contains("suppressed: 1320"));

        let leaky = clean.replace(
            "definitely lost: 0 bytes in 0 blocks",
            "definitely lost: 1,000 bytes in 1 blocks",
        );
        assert!(!parse_log(&leaky).1);
        let erring = clean.replace("==7== ERROR SUMMARY: 0", "==7== ERROR SUMMARY: 2");
        assert!(!parse_log(&erring).1);
        let freed = "==9== Memcheck\n==9== All heap blocks were freed -- no leaks are possible\n\
                     ==9== ERROR SUMMARY: 0 errors from 0 contexts (suppressed: 0 from 0)\n";
        assert!(parse_log(freed).1);
        assert!(!parse_log("==9== Memcheck\n").1);
    }
}
