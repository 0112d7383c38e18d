//! `cargo xtask simulate`: build the FMUs, run plant and controller in closed loop with the
//! Rust master (`scara-master closed-loop`) and print the step-response metrics.
//!
//! The options are checked here, so that a typo fails before any build, and passed on to
//! the master; `--metrics` is added unless `--out` is given (the master then writes the CSV
//! there and still prints the metrics). Defaults are the paper's: IMC, 1 ms, 0 to 1 s,
//! Gauss-Seidel (`--algorithm jacobi`: the Jacobi master, one step of delay on the
//! controller's direct feedthrough).

use std::path::Path;

use crate::{DynError, fmu, libclang, run as run_cmd, scara_master};

pub(crate) const HELP: &str = "\
Usage: cargo xtask simulate [--mode imc|pid] [--step s] [--stop s] [--set plant.name=value ...]
                            [--set controller.name=value ...] [--out file.csv]
                            [--record plant.name|controller.name ...]
                            [--disturbance tau1=N.m|tau2=N.m ...]
                            [--algorithm gauss-seidel|jacobi]

Runs ScaraPlant.fmu and ScaraController.fmu in closed loop (defaults: IMC, --step 0.001,
--stop 1, --algorithm gauss-seidel) and prints the metrics table; with --out, also writes
the CSV there. Jacobi: both FMUs step with the inputs set at t_k, then all outputs are read
before any input is set (the controller's feedthrough acts one step late).
";

pub(crate) fn run(args: &[&str]) -> Result<(), DynError> {
    if matches!(args, ["-h" | "--help" | "help"]) {
        eprint!("{HELP}");
        return Ok(());
    }
    let cwd = std::env::current_dir()?;
    let master_args = master_args(args, &cwd).map_err(|e| format!("{e}\n\n{HELP}"))?;
    libclang::ensure()?;
    fmu::build_and_package_quietly()?;
    run_cmd(scara_master().args(&master_args))
}

fn value<'a>(flag: &str, it: &mut impl Iterator<Item = &'a str>) -> Result<&'a str, String> {
    it.next().ok_or_else(|| format!("{flag} needs a value"))
}

fn number(what: &str, text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{what}: `{text}` is not a finite number")),
    }
}

/// `plant.<name>` or `controller.<name>`.
fn prefixed(flag: &str, name: &str) -> Result<(), String> {
    match name.split_once('.') {
        Some(("plant" | "controller", n)) if !n.is_empty() => Ok(()),
        _ => Err(format!(
            "{flag} `{name}`: expected plant.<name> or controller.<name>"
        )),
    }
}

/// The `scara-master` arguments for `cargo xtask simulate args` run from `cwd` (a relative
/// `--out` is made absolute: the master runs in the project root).
fn master_args(args: &[&str], cwd: &Path) -> Result<Vec<String>, String> {
    let (mut mode, mut step, mut stop) = (None, "0.001", "1");
    let (mut rest, mut out) = (Vec::new(), None);
    let mut it = args.iter().copied();
    while let Some(flag) = it.next() {
        match flag {
            "--mode" => {
                let m = value(flag, &mut it)?;
                if !matches!(m, "imc" | "pid") {
                    return Err(format!("--mode `{m}`: expected imc or pid"));
                }
                mode = Some(m);
            }
            "--step" | "--stop" => {
                let v = value(flag, &mut it)?;
                if number(flag, v)? <= 0.0 {
                    return Err(format!("{flag} `{v}`: must be > 0"));
                }
                if flag == "--step" {
                    step = v;
                } else {
                    stop = v;
                }
            }
            "--set" => {
                let kv = value(flag, &mut it)?;
                let (name, v) = kv
                    .split_once('=')
                    .ok_or_else(|| format!("--set `{kv}`: expected name=value"))?;
                prefixed(flag, name)?;
                number(&format!("--set {name}"), v)?;
                rest.extend([flag.to_owned(), kv.to_owned()]);
            }
            "--record" => {
                let name = value(flag, &mut it)?;
                prefixed(flag, name)?;
                rest.extend([flag.to_owned(), name.to_owned()]);
            }
            "--disturbance" => {
                let kv = value(flag, &mut it)?;
                match kv.split_once('=') {
                    Some(("tau1" | "tau2", v)) => number(&format!("--disturbance {kv}"), v)?,
                    _ => {
                        return Err(format!(
                            "--disturbance `{kv}`: expected tau1=<N.m> or tau2=<N.m>"
                        ));
                    }
                };
                rest.extend([flag.to_owned(), kv.to_owned()]);
            }
            "--algorithm" => {
                let a = value(flag, &mut it)?;
                if !matches!(a, "gauss-seidel" | "jacobi") {
                    return Err(format!(
                        "--algorithm `{a}`: expected gauss-seidel or jacobi"
                    ));
                }
                rest.extend([flag.to_owned(), a.to_owned()]);
            }
            "--out" => out = Some(cwd.join(value(flag, &mut it)?)),
            _ => return Err(format!("unknown argument `{flag}`")),
        }
    }
    // The controller's default mode is the paper's IMC: only an explicit --mode is passed on.
    let mut master: Vec<String> = ["closed-loop", "--step", step, "--stop", stop]
        .map(str::to_owned)
        .into();
    if let Some(mode) = mode {
        master.extend(["--mode".to_owned(), mode.to_owned()]);
    }
    master.extend(rest);
    match out {
        Some(path) => master.extend(["--out".to_owned(), path.display().to_string()]),
        None => master.push("--metrics".to_owned()),
    }
    Ok(master)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Vec<String>, String> {
        master_args(args, Path::new("/work"))
    }

    #[test]
    fn defaults_are_the_papers() {
        assert_eq!(
            parse(&[]).unwrap(),
            ["closed-loop", "--step", "0.001", "--stop", "1", "--metrics"]
        );
    }

    #[test]
    fn options_are_passed_on() {
        let args = parse(&[
            "--mode",
            "pid",
            "--stop",
            "2",
            "--set",
            "plant.m2=0.08",
            "--record",
            "controller.model_theta1",
            "--disturbance",
            "tau2=-0.01",
            "--algorithm",
            "jacobi",
            "--out",
            "run.csv",
        ])
        .unwrap();
        assert_eq!(
            args,
            [
                "closed-loop",
                "--step",
                "0.001",
                "--stop",
                "2",
                "--mode",
                "pid",
                "--set",
                "plant.m2=0.08",
                "--record",
                "controller.model_theta1",
                "--disturbance",
                "tau2=-0.01",
                "--algorithm",
                "jacobi",
                "--out",
                "/work/run.csv"
            ]
        );
    }

    #[test]
    fn bad_arguments_are_named() {
        for (args, needle) in [
            (&["--mode", "lqr"][..], "--mode `lqr`"),
            (&["--step", "0"][..], "must be > 0"),
            (&["--stop", "x"][..], "not a finite number"),
            (&["--set", "m2=0.08"][..], "plant.<name>"),
            (&["--set", "plant.m2"][..], "name=value"),
            (&["--set", "plant.m2=heavy"][..], "not a finite number"),
            (&["--record", "x"][..], "plant.<name>"),
            (&["--disturbance", "tau3=1"][..], "tau1=<N.m>"),
            (&["--disturbance", "tau1=inf"][..], "not a finite number"),
            (&["--out"][..], "--out needs a value"),
            (&["--algorithm"][..], "--algorithm needs a value"),
            (
                &["--algorithm", "newton"][..],
                "expected gauss-seidel or jacobi",
            ),
            (&["--metrics"][..], "unknown argument `--metrics`"),
        ] {
            let e = parse(args).unwrap_err();
            assert!(e.contains(needle), "{args:?}: {e}");
        }
    }
}
