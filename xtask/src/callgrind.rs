//! Instruction counts under `valgrind --tool=callgrind` (deterministic, unlike timings): of
//! one coupled step, split into the plant's physics, the controller's, the FMI layer (the
//! exported `fmi2*` functions, `fmi2_export`'s and the variable accessors) and the master; and of one step of the plain loop
//! (`scara-bench/src/plain.rs`), the same arithmetic without FMI.
//!
//! libm is shared by both FMUs (and the plain loop), so its cost is given to its callers: the
//! inclusive cost of each call from a function of an FMU library into libm (callgrind's
//! `calls=` lines). `callgrind_annotate` merges identically named functions of different
//! objects; this parser keys every cost by (object, function).

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_registry::{FMUS, controller, plant};

use crate::{DynError, cargo, run, target_dir};

/// Instructions per step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Split {
    /// Everything of one coupled step (master, FMUs, libc/libm).
    pub total: f64,
    /// The plant's physics: the own code of `ScaraPlant.so` outside the FMI layer's functions,
    /// plus the libm it calls and the other system libraries its other code calls.
    pub plant: f64,
    /// The same for `ScaraController.so`.
    pub controller: f64,
    /// The FMI layer of both FMUs: the own code of the exported `fmi2*` functions, of the
    /// `fmi2_export` crate's functions and of the generated variable accessors, plus the
    /// system libraries other than libm they call.
    pub layer: f64,
    /// One step of the plain loop, everything.
    pub plain: f64,
}

impl Split {
    /// The master and the rest (the loop, its calls through the ABI, libc).
    pub(crate) fn master(&self) -> f64 {
        self.total - self.plant - self.controller - self.layer
    }
}

/// Builds `example` of `scara-bench` in release mode, runs it once outside valgrind (which
/// unpacks the archives and rebuilds them if stale), then under callgrind for [`RUNS`] runs of
/// 1000 and of 2000 steps: the two output files, in `out`. The example loads the archives of
/// `fmus`, a target directory (its `fmu/`), through `CARGO_TARGET_DIR`.
fn profile(example: &str, fmus: &Path, out: &Path) -> Result<[PathBuf; 2], DynError> {
    run(cargo().args([
        "build",
        "--release",
        "-q",
        "-p",
        "scara-bench",
        "--example",
        example,
    ]))?;
    let exe = target_dir().join("release/examples").join(example);
    run(Command::new(&exe).arg("1").env("CARGO_TARGET_DIR", fmus))?;
    let outs = RUN_STEPS.map(|steps| out.join(format!("callgrind.{example}.{steps}.out")));
    for (file, steps) in outs.iter().zip(RUN_STEPS) {
        run(Command::new("valgrind")
            .arg("--tool=callgrind")
            .arg(format!("--callgrind-out-file={}", file.display()))
            .arg(&exe)
            .arg(RUNS.to_string())
            .arg(steps.to_string())
            .env("CARGO_TARGET_DIR", fmus))?;
    }
    Ok(outs)
}

/// Runs per profile.
const RUNS: usize = 20;
/// Steps per run of the two profiles (1 s and 2 s at 1 ms): both have the same loading,
/// instantiations, initializations and per-run setup (the controller's discretisation, at
/// initialization), so their difference is [`STEPS`] steps of steady operation and nothing
/// else.
const RUN_STEPS: [usize; 2] = [1000, 2000];
/// Steps in the difference of the two profiles.
const STEPS: f64 = (RUNS * (RUN_STEPS[1] - RUN_STEPS[0])) as f64;

/// Runs `scara-bench/examples/coupled_loop.rs` and `plain_loop.rs` for 20 independent runs of
/// 1000 and of 2000 steps each and returns the differences per step, so that loading,
/// unpacking and each run's setup cancel: the cost of a step in steady operation, the same
/// for both loops. `None` without valgrind.
pub(crate) fn coupled_step() -> Result<Option<Split>, DynError> {
    coupled_step_of(&target_dir(), &target_dir().join("bench"))
}

/// [`coupled_step`] with the archives of the target directory `fmus` (its `fmu/`), the
/// profiles written to `out`.
pub(crate) fn coupled_step_of(fmus: &Path, out: &Path) -> Result<Option<Split>, DynError> {
    if Command::new("valgrind").arg("--version").output().is_err() {
        eprintln!("valgrind not found: instruction counts skipped");
        return Ok(None);
    }
    fs::create_dir_all(out)?;
    let [c1, c2] = profile("coupled_loop", fmus, out)?;
    let [p1, p2] = profile("plain_loop", fmus, out)?;
    let (c1, c2) = (Costs::read(&c1)?, Costs::read(&c2)?);
    let (p1, p2) = (Costs::read(&p1)?, Costs::read(&p2)?);

    // The FMU libraries as the master unpacks them: `<modelIdentifier>.so`.
    let fmu_of = |ob: &str| FMUS.iter().map(|f| f.id()).find(|id| is_library(ob, id));
    let system = |ob: &str| fmu_of(ob).is_none() && ob.contains(".so");
    let libm = |ob: &str| ob.contains("/libm.so");
    // The FMI layer: the exported `fmi2*` functions, the `fmi2_export` crate's own functions
    // and the variable accessors `declare_variables!` generates (`impl VariableAccess for`).
    let layer_fn = |func: &str| func.starts_with("fmi2") || func.contains("VariableAccess for");
    // Per step: the cost in the second file minus the first.
    let per_step =
        |a: &Costs, b: &Costs, f: &dyn Fn(&Costs) -> u64| (f(b) as f64 - f(a) as f64) / STEPS;
    let physics = |c: &Costs, id: &str| {
        let own = c.own(|ob, func| fmu_of(ob) == Some(id) && !layer_fn(func));
        let called = c.called(|ob, func, cob| {
            fmu_of(ob) == Some(id) && system(cob) && (libm(cob) || !layer_fn(func))
        });
        own + called
    };
    let layer = |c: &Costs| {
        c.own(|ob, func| fmu_of(ob).is_some() && layer_fn(func))
            + c.called(|ob, func, cob| {
                fmu_of(ob).is_some() && layer_fn(func) && system(cob) && !libm(cob)
            })
    };
    let everything = |c: &Costs| c.own(|_, _| true);
    Ok(Some(Split {
        total: per_step(&c1, &c2, &everything),
        plant: per_step(&c1, &c2, &|c| physics(c, plant::PLANT.model_identifier)),
        controller: per_step(&c1, &c2, &|c| {
            physics(c, controller::CONTROLLER.model_identifier)
        }),
        layer: per_step(&c1, &c2, &layer),
        plain: per_step(&p1, &p2, &everything),
    }))
}

/// True when the object file `ob` is the library `<id>.so`.
fn is_library(ob: &str, id: &str) -> bool {
    ob.rsplit('/').next() == Some(&format!("{id}.so"))
}

/// The `Ir` costs of a callgrind output file: self cost per (object, function), and the
/// inclusive cost of the calls per (object, function, callee object).
#[derive(Debug, Default)]
struct Costs {
    own: HashMap<(String, String), u64>,
    calls: HashMap<(String, String, String), u64>,
}

impl Costs {
    /// The self cost of the functions for which `keep(object, function)`.
    fn own(&self, keep: impl Fn(&str, &str) -> bool) -> u64 {
        self.own
            .iter()
            .filter(|((ob, func), _)| keep(ob, func))
            .map(|(_, c)| c)
            .sum()
    }

    /// The inclusive cost of the calls for which `keep(object, function, callee object)`.
    fn called(&self, keep: impl Fn(&str, &str, &str) -> bool) -> u64 {
        self.calls
            .iter()
            .filter(|((ob, func, cob), _)| keep(ob, func, cob))
            .map(|(_, c)| c)
            .sum()
    }

    fn read(path: &Path) -> Result<Costs, DynError> {
        let text = fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Costs::parse(&text))
    }

    /// Parses the callgrind format: `ob=`/`fn=` name the current function, `cob=`/`cfn=`
    /// the callee of the next `calls=` line (the callee's object is the caller's unless
    /// `cob=` says otherwise), whose following cost line is the call's inclusive cost; other
    /// cost lines are self cost. Names are compressed: `(id) name` defines `id` (objects
    /// and functions separately), `(id)` refers to it.
    fn parse(text: &str) -> Costs {
        let mut names: HashMap<(char, String), String> = HashMap::new();
        let mut resolve = |kind: char, rest: &str| -> String {
            match rest.split_once(' ') {
                Some((id, name)) if id.starts_with('(') => {
                    names.insert((kind, id.to_owned()), name.to_owned());
                    name.to_owned()
                }
                _ if rest.starts_with('(') => names
                    .get(&(kind, rest.to_owned()))
                    .cloned()
                    .unwrap_or_default(),
                _ => rest.to_owned(),
            }
        };
        let mut costs = Costs::default();
        // The cost column: after the position columns (`positions: line` by default).
        let mut column = 1;
        let (mut ob, mut func) = (String::new(), String::new());
        let mut cob: Option<String> = None;
        let mut in_call = false;
        for line in text.lines() {
            if let Some(rest) = line.strip_prefix("positions:") {
                column = rest.split_whitespace().count().max(1);
            } else if let Some(rest) = line.strip_prefix("ob=") {
                ob = resolve('o', rest);
            } else if let Some(rest) = line.strip_prefix("cob=") {
                cob = Some(resolve('o', rest));
            } else if let Some(rest) = line.strip_prefix("fn=") {
                func = resolve('f', rest);
            } else if let Some(rest) = line.strip_prefix("cfn=") {
                resolve('f', rest);
            } else if line.starts_with("calls=") {
                in_call = true;
            } else if line.starts_with(|c: char| c.is_ascii_digit() || "+-*".contains(c)) {
                let Some(cost) = line
                    .split_whitespace()
                    .nth(column)
                    .and_then(|c| c.parse::<u64>().ok())
                else {
                    continue;
                };
                if std::mem::take(&mut in_call) {
                    let callee = cob.take().unwrap_or_else(|| ob.clone());
                    *costs
                        .calls
                        .entry((ob.clone(), func.clone(), callee))
                        .or_insert(0) += cost;
                } else {
                    *costs.own.entry((ob.clone(), func.clone())).or_insert(0) += cost;
                }
            }
        }
        costs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Same-named functions of two objects stay apart, a call's object defaults to the
    /// caller's, `cob=` holds for one call only, and call lines are not self cost.
    #[test]
    fn keys_costs_by_object_and_function() {
        let text = "\
positions: line
events: Ir
ob=(1) /x/A.so
fn=(1) step
0 10
cob=(2) /lib/libm.so.6
cfn=(2) sin
calls=1 0
0 100
0 3
cfn=(3) helper
calls=1 0
0 7
ob=(3) /x/B.so
fn=(1)
0 20
cob=(2)
cfn=(2)
calls=2 0
0 50
fn=(3)
+1 4
";
        let c = Costs::parse(text);
        assert_eq!(c.own(|ob, f| ob == "/x/A.so" && f == "step"), 13);
        assert_eq!(c.own(|ob, f| ob == "/x/B.so" && f == "step"), 20);
        assert_eq!(c.own(|ob, _| ob == "/x/B.so"), 24);
        assert_eq!(
            c.called(|ob, _, cob| ob == "/x/A.so" && cob.contains("libm")),
            100
        );
        assert_eq!(
            c.called(|ob, _, cob| ob == "/x/A.so" && cob == "/x/A.so"),
            7
        );
        assert_eq!(
            c.called(|ob, _, cob| ob == "/x/B.so" && cob.contains("libm")),
            50
        );
        assert!(is_library(
            "/t/bench-fmu/ScaraPlant/ScaraPlant.so",
            "ScaraPlant"
        ));
        assert!(!is_library("/t/libScaraPlant.so", "ScaraPlant"));
    }
}
