//! Instruction counts of the coupled loop under `valgrind --tool=callgrind` (deterministic,
//! unlike timings): how many instructions one coupled step takes in the FMUs, and how many
//! of those are the FMI layer's own (the exported `fmi2*` functions).

use std::collections::HashMap;
use std::fs;
use std::path::Path;
use std::process::Command;

use fmu_registry::FMUS;

use crate::{DynError, cargo, run, target_dir};

/// Instructions per coupled step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Split {
    /// Everything (master, FMUs, libc/libm).
    pub total: f64,
    /// In the FMU libraries (`<modelIdentifier>.so` of each FMU of `fmu_registry::FMUS`) and
    /// libm (which only they call in the loop).
    pub fmus: f64,
    /// The own code of the exported `fmi2*` functions of the FMUs: the FMI layer (with the
    /// models' small value accessors inlined into it, so an upper bound).
    pub layer: f64,
}

/// Runs `scara-bench/examples/coupled_loop.rs` for 20 and for 40 independent 1-s runs and returns
/// the difference per step, so that loading and unpacking cancel. `None` without valgrind.
pub(crate) fn coupled_step() -> Result<Option<Split>, DynError> {
    if Command::new("valgrind").arg("--version").output().is_err() {
        eprintln!("valgrind not found: instruction counts skipped");
        return Ok(None);
    }
    run(cargo().args([
        "build",
        "--release",
        "-q",
        "-p",
        "scara-bench",
        "--example",
        "coupled_loop",
    ]))?;
    let exe = target_dir().join("release/examples/coupled_loop");
    // The first run unpacks the archives (and rebuilds them if stale) outside valgrind.
    run(Command::new(&exe).arg("1"))?;
    let dir = target_dir().join("bench");
    let mut totals = Vec::new();
    for runs in [20, 40] {
        let out = dir.join(format!("callgrind.{runs}.out"));
        run(Command::new("valgrind")
            .arg("--tool=callgrind")
            .arg(format!("--callgrind-out-file={}", out.display()))
            .arg(&exe)
            .arg(runs.to_string()))?;
        totals.push(self_costs(&out)?);
    }
    let steps = 20.0 * 1000.0;
    let per_step = |f: &dyn Fn(&str, &str) -> bool| {
        let sum = |m: &HashMap<(String, String), u64>| {
            m.iter()
                .filter(|((ob, func), _)| f(ob, func))
                .map(|(_, c)| *c as f64)
                .sum::<f64>()
        };
        (sum(&totals[1]) - sum(&totals[0])) / steps
    };
    // The FMU libraries as the master unpacks them: `<modelIdentifier>.so` of each registry FMU.
    let libraries: Vec<String> = FMUS.iter().map(|f| format!("{}.so", f.id())).collect();
    let is_fmu = |ob: &str| libraries.iter().any(|l| ob.ends_with(l.as_str()));
    let in_fmu = |ob: &str| is_fmu(ob) || ob.contains("libm.so");
    Ok(Some(Split {
        total: per_step(&|_, _| true),
        fmus: per_step(&|ob, _| in_fmu(ob)),
        layer: per_step(&|ob, func| is_fmu(ob) && func.starts_with("fmi2")),
    }))
}

/// Self cost (`Ir`) per (object, function) of a callgrind output file.
fn self_costs(path: &Path) -> Result<HashMap<(String, String), u64>, DynError> {
    let text = fs::read_to_string(path)?;
    let mut names: HashMap<(char, String), String> = HashMap::new();
    // "(id) name" defines id; "(id)" refers to it.
    let mut resolve = |kind: char, rest: &str| -> String {
        let (id, name) = match rest.split_once(' ') {
            Some((id, name)) => (id.to_owned(), Some(name.to_owned())),
            None => (rest.to_owned(), None),
        };
        match name {
            Some(n) => {
                names.insert((kind, id), n.clone());
                n
            }
            None => names.get(&(kind, id)).cloned().unwrap_or_default(),
        }
    };
    let mut costs = HashMap::new();
    let (mut ob, mut func) = (String::new(), String::new());
    let mut skip_next = false;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("ob=") {
            ob = resolve('o', rest);
        } else if let Some(rest) = line.strip_prefix("cob=") {
            resolve('o', rest);
        } else if let Some(rest) = line.strip_prefix("fn=") {
            func = resolve('f', rest);
        } else if let Some(rest) = line.strip_prefix("cfn=") {
            resolve('f', rest);
        } else if line.starts_with("calls=") {
            // The next cost line is the call's inclusive cost, not self cost.
            skip_next = true;
        } else if line.starts_with(|c: char| c.is_ascii_digit() || "+-*".contains(c)) {
            if std::mem::take(&mut skip_next) {
                continue;
            }
            if let Some(cost) = line
                .split_whitespace()
                .nth(1)
                .and_then(|c| c.parse::<u64>().ok())
            {
                *costs.entry((ob.clone(), func.clone())).or_insert(0) += cost;
            }
        }
    }
    Ok(costs)
}
