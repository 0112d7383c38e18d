//! `cargo xtask new-fmu <name>`: a new FMU from the template `xtask/templates/dc-motor/` (a
//! first-order DC motor), as its folder plus one line in the registry; then the files that
//! list the FMUs are regenerated from the registry. And the test that this is all it takes
//! ([`self_test`], a stage of `cargo xtask test`): in a copy of the workspace, `new-fmu motor`,
//! then the new FMU built, tested, packaged and validated, and nothing else edited
//! (docs/design/adding-an-fmu.md).
//!
//! For `<name>` (`motor`): the folder and cdylib package `<name>-fmu` (crate `<name>_fmu`),
//! inside it the library crate `<name>` (`<name>-fmu/<name>/`) and the FMI 3.0 cdylib package
//! `<name>-fmu-fmi3` (`<name>-fmu/fmi3/`, Co-Simulation: `fmi3_export::export_fmi3_cosim!`), the model identifier and
//! model type `Motor` (the name in CamelCase), the table `MOTOR`, the fuzz target
//! `<name>_calls`.

use std::{
    fs,
    path::{Path, PathBuf},
    process::Command,
    time::Instant,
};

use sha2::{Digest, Sha256};

use crate::{DynError, cargo, pretty, project_root, python, run as run_cmd, target_dir};

/// The template's files: (path in the new folder, with `LIB` for the library crate's folder;
/// text with `{{placeholders}}`).
const TEMPLATE: &[(&str, &str)] = &[
    (
        "Cargo.toml",
        include_str!("../templates/dc-motor/Cargo.toml.tmpl"),
    ),
    (
        "README.md",
        include_str!("../templates/dc-motor/README.md.tmpl"),
    ),
    (
        "src/lib.rs",
        include_str!("../templates/dc-motor/src/lib.rs.tmpl"),
    ),
    (
        "fmi3/Cargo.toml",
        include_str!("../templates/dc-motor/fmi3/Cargo.toml.tmpl"),
    ),
    (
        "fmi3/src/lib.rs",
        include_str!("../templates/dc-motor/fmi3/src/lib.rs.tmpl"),
    ),
    (
        "tests/call_sequences.rs",
        include_str!("../templates/dc-motor/tests/call_sequences.rs.tmpl"),
    ),
    (
        "tests/zero_alloc.rs",
        include_str!("../templates/dc-motor/tests/zero_alloc.rs.tmpl"),
    ),
    (
        "LIB/Cargo.toml",
        include_str!("../templates/dc-motor/lib/Cargo.toml.tmpl"),
    ),
    (
        "LIB/src/lib.rs",
        include_str!("../templates/dc-motor/lib/src/lib.rs.tmpl"),
    ),
    (
        "LIB/src/variables.rs",
        include_str!("../templates/dc-motor/lib/src/variables.rs.tmpl"),
    ),
    (
        "LIB/src/model.rs",
        include_str!("../templates/dc-motor/lib/src/model.rs.tmpl"),
    ),
    (
        "LIB/tests/step.rs",
        include_str!("../templates/dc-motor/lib/tests/step.rs.tmpl"),
    ),
];

/// The registry's list and the block of its manifest that new-fmu writes itself (the
/// registry cannot compile without the dependency, so the generator cannot write it).
const REGISTRY_LIB: &str = "fmu-registry/src/lib.rs";
const REGISTRY_MANIFEST: &str = "fmu-registry/Cargo.toml";
const FMUS_START: &str = "pub const FMUS: &[Fmu] = &[\n";
const LIBRARIES_END: &str = "# fmu-libraries:end";

/// The names one new FMU gets.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Names {
    /// `motor`: the library crate's package and folder inside the FMU's.
    name: String,
    /// `Motor`: model identifier, model name and the model's Rust type.
    id: String,
    /// `MOTOR`: the `ModelInfo` constant.
    table: String,
    /// `motor-fmu`: folder and cdylib package.
    package: String,
    /// `motor_fmu`.
    krate: String,
    /// `motor_calls`.
    fuzz_target: String,
    /// A GUID derived from the name (so that the same command gives the same bytes).
    guid: String,
}

impl Names {
    fn new(name: &str) -> Result<Names, DynError> {
        let valid = name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !name.ends_with('_')
            && !name.contains("__");
        if !valid {
            return Err(format!(
                "new-fmu: {name:?} is not a name: lowercase letters, digits and single `_`, \
                 starting with a letter (e.g. `motor`, `dc_motor`)"
            )
            .into());
        }
        // Names a crate cannot take (the standard crates, keywords).
        const RESERVED: &str = "std core alloc test proc_macro self super crate fn mod type impl \
                                use pub struct enum move ref box dyn gen";
        if RESERVED.split_whitespace().any(|r| r == name) {
            return Err(format!("new-fmu: {name:?} cannot be a crate name").into());
        }
        let id: String = name
            .split('_')
            .map(|part| {
                let mut c = part.chars();
                c.next()
                    .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                    .unwrap_or_default()
            })
            .collect();
        let digest = Sha256::digest(format!("scara-fmu new-fmu {name}").as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        // A version-5-shaped UUID (name-based) from the digest.
        let guid = format!(
            "{{{}-{}-5{}-a{}-{}}}",
            &hex[0..8],
            &hex[8..12],
            &hex[13..16],
            &hex[17..20],
            &hex[20..32]
        );
        Ok(Names {
            name: name.to_owned(),
            table: name.to_ascii_uppercase(),
            package: format!("{name}-fmu"),
            krate: format!("{name}_fmu"),
            fuzz_target: format!("{name}_calls"),
            id,
            guid,
        })
    }

    /// `text` with every `{{placeholder}}` filled in; an unknown one is an error.
    fn fill(&self, text: &str) -> Result<String, DynError> {
        let mut out = text
            .replace("{{name}}", &self.name)
            .replace("{{lib}}", &self.name)
            .replace("{{lib_crate}}", &self.name)
            .replace("{{Id}}", &self.id)
            .replace("{{ID}}", &self.table)
            .replace("{{package}}", &self.package)
            .replace("{{krate}}", &self.krate)
            .replace("{{fuzz_target}}", &self.fuzz_target)
            .replace("{{guid}}", &self.guid);
        if let Some(at) = out.find("{{") {
            let end = out[at..].find("}}").map_or(out.len(), |e| at + e + 2);
            return Err(format!("template: unknown placeholder {}", &out[at..end]).into());
        }
        if !out.ends_with('\n') {
            out.push('\n');
        }
        Ok(out)
    }

    /// The registry line.
    fn registry_line(&self) -> String {
        format!(
            "    fmu!({}::variables::{}, \"{}\", \"{}\"),\n",
            self.name, self.table, self.package, self.fuzz_target
        )
    }
}

/// `cargo xtask new-fmu <name>` in the workspace at `root`: the folder, the registry line and
/// the library's dependency line, then the generators.
pub(crate) fn run(name: &str) -> Result<(), DynError> {
    let names = Names::new(name)?;
    let root = project_root();
    write_fmu(&root, &names)?;
    generate(&names)?;
    println!(
        "new-fmu: {}/ ({}, the library crate {}/{}) and its registry line; next:\n  \
         cargo test -p {} -p {}   # its step, conformance and zero-allocation tests\n  \
         cargo xtask fmu          # target/fmu/{}.fmu",
        names.package, names.id, names.package, names.name, names.name, names.package, names.id
    );
    Ok(())
}

/// Writes the folder from the template, the registry line and the dependency line.
fn write_fmu(root: &Path, names: &Names) -> Result<(), DynError> {
    let folder = root.join(&names.package);
    if folder.exists() {
        return Err(format!("new-fmu: {} exists already", pretty(&folder)).into());
    }
    for fmu in fmu_registry::FMUS {
        let clash = fmu.id() == names.id
            || fmu.package == names.package
            || fmu.fuzz_target == names.fuzz_target
            || fmu.library_crate() == names.name;
        if clash {
            return Err(format!("new-fmu: {} has these names already", fmu.package).into());
        }
    }
    if root.join(&names.name).join("Cargo.toml").exists() {
        return Err(format!("new-fmu: a crate {} exists already", names.name).into());
    }
    // The registry's files first, so that nothing is written when they are not as expected.
    let lib_path = root.join(REGISTRY_LIB);
    let lib = fs::read_to_string(&lib_path)?;
    let start = lib
        .find(FMUS_START)
        .ok_or_else(|| format!("{REGISTRY_LIB}: no `{}`", FMUS_START.trim_end()))?
        + FMUS_START.len();
    let end = start
        + lib[start..]
            .find("];\n")
            .ok_or_else(|| format!("{REGISTRY_LIB}: FMUS has no end"))?;
    let new_lib = format!("{}{}{}", &lib[..end], names.registry_line(), &lib[end..]);
    let manifest_path = root.join(REGISTRY_MANIFEST);
    let manifest = fs::read_to_string(&manifest_path)?;
    let at = manifest
        .find(LIBRARIES_END)
        .ok_or_else(|| format!("{REGISTRY_MANIFEST}: no `{LIBRARIES_END}` marker"))?;
    let new_manifest = format!(
        "{}{} = {{ path = \"../{}/{}\" }}\n{}",
        &manifest[..at],
        names.name,
        names.package,
        names.name,
        &manifest[at..]
    );
    for (rel, text) in TEMPLATE {
        let rel = rel.replacen("LIB", &names.name, 1);
        let path = folder.join(&rel);
        fs::create_dir_all(path.parent().unwrap_or(&folder))?;
        fs::write(&path, names.fill(text)?)?;
        println!("wrote {}", pretty(&path));
    }
    fs::write(&lib_path, new_lib)?;
    println!("added the registry line to {REGISTRY_LIB}");
    fs::write(&manifest_path, new_manifest)?;
    println!("added {} to {REGISTRY_MANIFEST}", names.name);
    Ok(())
}

/// The generators: the committed XML (which the freshness test of the generated files
/// requires), the files listing the FMUs, the new target's seeds.
fn generate(names: &Names) -> Result<(), DynError> {
    run_cmd(
        cargo()
            .args(["test", "-p", "fmu-registry", "--test", "fresh"])
            .env("UPDATE_XML", "1"),
    )?;
    run_cmd(
        cargo()
            .args(["test", "-p", "fmu-registry", "--test", "generated"])
            .env("UPDATE_GENERATED", "1"),
    )?;
    run_cmd(
        cargo()
            .args(["test", "-p", &names.package, "--test", "call_sequences"])
            .args(["--", "fuzz_seeds_are_current"])
            .env("UPDATE_FUZZ_SEEDS", "1"),
    )
}

/// What `new-fmu motor` may change in a workspace, as `git status --porcelain` lines:
/// the new folder, the registry's two files, the generated files and `Cargo.lock`.
fn expected_changes(names: &Names) -> Vec<String> {
    let mut expected: Vec<String> = [
        " M .ci/run",
        " M Cargo.lock",
        " M README.md",
        " M docs/design/README.md",
        " M fmu-registry/Cargo.toml",
        " M fmu-registry/src/lib.rs",
        " M fuzz/Cargo.toml",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    expected.push(format!("?? fmu-registry/xml/{}.xml", names.id));
    expected.push(format!("?? fmu-registry/xml/fmi3/{}.xml", names.id));
    expected.push(format!("?? fuzz/corpus/{}/", names.fuzz_target));
    expected.push(format!("?? fuzz/fuzz_targets/{}.rs", names.fuzz_target));
    expected.push(format!("?? {}/", names.package));
    expected.sort();
    expected
}

/// The add-an-FMU test: in a copy of the workspace (its tracked and untracked-but-not-ignored
/// files) under `<target>/new-fmu-check/ws`, with its own target directory
/// `<target>/new-fmu-check/target` (kept between runs): `cargo xtask new-fmu motor`; the
/// changes are exactly [`expected_changes`] and the registry gained exactly one line; the
/// generated files are fresh and the motor's README units match its table
/// (`cargo test -p fmu-registry`); its own tests (`cargo test -p motor -p motor-fmu`: the
/// exact step against a fine integration, the generic conformance and zero-allocation
/// tests); rustfmt and clippy on it (its FMI 3.0 crate too); `cargo xtask fmu --platform
/// linux64` packages `target/fmu/Motor.fmu` and `target/fmu/fmi3/Motor.fmu`, the FMI 2.0
/// binary exporting exactly the 34 functions of a Co-Simulation FMU (integration-tests'
/// `every_fmu` on the copy); FMPy's `validate_fmu` finds no problem in either archive, a run
/// of the FMI 2.0 one with `u` held ends on the closed form, and `integration-tests/python/test_registry.py` passes on every FMU
/// of the copy (in the venv of the Python tests).
pub(crate) fn self_test() -> Result<(), DynError> {
    let started = Instant::now();
    let names = Names::new("motor")?;
    let base = target_dir().join("new-fmu-check");
    let ws = base.join("ws");
    let target = base.join("target");
    if ws.exists() {
        fs::remove_dir_all(&ws)?;
    }
    let copied = copy_workspace(&project_root(), &ws)?;
    println!("copied {copied} files of the workspace to {}", ws.display());
    git(&ws, &["init", "-q"])?;
    git(&ws, &["add", "-A"])?;

    let in_copy = |args: &[&str]| -> Result<(), DynError> {
        let mut cmd = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
        cmd.current_dir(&ws).env("CARGO_TARGET_DIR", &target);
        cmd.args(args);
        run_cmd(&mut cmd)
    };
    in_copy(&["run", "-q", "-p", "xtask", "--", "new-fmu", "motor"])?;

    // Only the folder, the registry line, the generated files and Cargo.lock changed.
    // Against the index of the copy (everything added, nothing committed): the modified
    // files, and the new files and folders, in the form of `git status --porcelain`.
    let modified = git_output(&ws, &["diff", "--name-only"])?;
    let new = git_output(
        &ws,
        &["ls-files", "--others", "--exclude-standard", "--directory"],
    )?;
    let mut changes: Vec<String> = modified
        .lines()
        .map(|f| format!(" M {f}"))
        .chain(new.lines().map(|f| format!("?? {f}")))
        .collect();
    changes.sort();
    let expected = expected_changes(&names);
    if changes != expected {
        return Err(format!(
            "new-fmu motor changed\n  {}\nexpected\n  {}",
            changes.join("\n  "),
            expected.join("\n  ")
        )
        .into());
    }
    let diff = git_output(&ws, &["diff", "-U0", "--", REGISTRY_LIB])?;
    let added: Vec<&str> = diff
        .lines()
        .filter(|l| l.starts_with('+') && !l.starts_with("+++"))
        .collect();
    let removed = diff
        .lines()
        .filter(|l| l.starts_with('-') && !l.starts_with("---"))
        .count();
    let line = names.registry_line();
    if added != [format!("+{}", line.trim_end())] || removed != 0 {
        return Err(format!("{REGISTRY_LIB} changed by more than its one line:\n{diff}").into());
    }
    println!("changed: only the folder, the registry line, the generated files, Cargo.lock");

    // The generated files are fresh, the README's units the table's; the motor's own tests.
    in_copy(&["test", "-q", "-p", "fmu-registry"])?;
    in_copy(&["test", "-q", "-p", &names.name, "-p", &names.package])?;
    let fmi3_package = format!("{}-fmi3", names.package);
    in_copy(&[
        "fmt",
        "-p",
        &names.name,
        "-p",
        &names.package,
        "-p",
        &fmi3_package,
        "--",
        "--check",
    ])?;
    in_copy(&[
        "clippy",
        "-q",
        "-p",
        &names.name,
        "-p",
        &names.package,
        "-p",
        &fmi3_package,
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ])?;
    // Built and packaged, then validated by FMPy.
    in_copy(&[
        "run",
        "-q",
        "-p",
        "xtask",
        "--",
        "fmu",
        "--platform",
        "linux64",
    ])?;
    let archive = target.join("fmu").join(format!("{}.fmu", names.id));
    // The FMI 3.0 archive of the template's FMI 3.0 crate, beside it.
    let archive3 = target
        .join("fmu")
        .join(crate::fmu::FMI3_DIR)
        .join(format!("{}.fmu", names.id));
    for a in [&archive, &archive3] {
        if !a.is_file() {
            return Err(format!("{} was not written", a.display()).into());
        }
    }
    // The template is Co-Simulation only: its binary exports exactly the 34 FMI 2.0
    // functions (the ME+CS ones of the copy 44), as every archive's `<ModelExchange>` says.
    in_copy(&[
        "test",
        "-q",
        "-p",
        "integration-tests",
        "--test",
        "every_fmu",
    ])?;
    match python::venv_python()? {
        Some(python) => {
            run_cmd(
                Command::new(&python)
                    .args(["-c", FMPY_CHECK])
                    .arg(&archive)
                    .current_dir(&ws),
            )?;
            // The FMI 3.0 archive: validated only. FMPy 0.3.32 binds every fmi3* function its
            // classes declare, the Model Exchange ones too, so it cannot load a Co-Simulation-
            // only FMI 3.0 binary (which exports exactly the 64 functions its interface needs).
            run_cmd(
                Command::new(&python)
                    .args(["-c", FMPY_VALIDATE])
                    .arg(&archive3)
                    .current_dir(&ws),
            )?;
            // The registry-driven FMPy tests (every FMU of fmus.json: its archive, validate_fmu,
            // a default run, the start values), which now include the motor.
            run_cmd(
                Command::new(&python)
                    .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
                    .arg("integration-tests/python/test_registry.py")
                    .current_dir(&ws)
                    .env("SCARA_FMU_DIR", target.join("fmu")),
            )?;
        }
        None => println!("skipped FMPy: integration-tests/python/requirements.txt is missing"),
    }
    let seconds = started.elapsed().as_secs();
    println!(
        "new-fmu motor: folder + one registry line + the generated files; built, tested, \
         packaged, validated ({} min {:02} s)",
        seconds / 60,
        seconds % 60
    );
    Ok(())
}

/// FMPy's `validate_fmu` on the new FMI 3.0 archive reports no problem.
const FMPY_VALIDATE: &str = r#"
import sys
from fmpy.validation import validate_fmu
problems = validate_fmu(sys.argv[1])
assert not problems, problems
print(f"FMPy: validate_fmu found no problem in {sys.argv[1]}")
"#;

/// FMPy on the new archive: `validate_fmu` reports no problem, and a default run (u = 0, no
/// input) and one with u = 2 V held (`input` of `simulate_fmu`) end where the closed form
/// says: at rest, and at k u (1 - e^(-1/T)) after 1 s with the template's k = 1, T = 0.1 s.
const FMPY_CHECK: &str = r#"
import math, sys
import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
path = sys.argv[1]
problems = validate_fmu(path)
assert not problems, problems
rest = simulate_fmu(path, stop_time=1.0, output_interval=1e-3)
assert rest["omega"][-1] == 0.0, rest["omega"][-1]
signal = np.array([(0.0, 2.0), (1.0, 2.0)], dtype=[("time", np.float64), ("u", np.float64)])
run = simulate_fmu(path, stop_time=1.0, output_interval=1e-3, input=signal)
expected = 2.0 * (1.0 - math.exp(-1.0 / 0.1))
assert abs(run["omega"][-1] - expected) < 1e-9, (run["omega"][-1], expected)
print(f"FMPy: validate_fmu found no problem; omega(1 s) = {run['omega'][-1]:.12f} rad/s = k u (1 - e^-10)")
"#;

/// Copies the files git knows (tracked, and untracked but not ignored) from `root` to `to`;
/// how many.
fn copy_workspace(root: &Path, to: &Path) -> Result<usize, DynError> {
    let listing = git_output(
        root,
        &[
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ],
    )?;
    let mut n = 0;
    let mut seen = std::collections::BTreeSet::new();
    for rel in listing.split('\0').filter(|r| !r.is_empty()) {
        let from = root.join(rel);
        // Deleted in the working tree, but still in the index: not copied. Listed twice
        // (a tracked file with unstaged changes): copied once.
        if !from.is_file() || !seen.insert(PathBuf::from(rel)) {
            continue;
        }
        let dest = to.join(rel);
        fs::create_dir_all(dest.parent().unwrap_or(to))?;
        fs::copy(&from, &dest)?;
        n += 1;
    }
    Ok(n)
}

fn git(dir: &Path, args: &[&str]) -> Result<(), DynError> {
    run_cmd(Command::new("git").args(args).current_dir(dir))
}

fn git_output(dir: &Path, args: &[&str]) -> Result<String, DynError> {
    let out = Command::new("git").args(args).current_dir(dir).output()?;
    if !out.status.success() {
        return Err(format!(
            "git {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    Ok(String::from_utf8(out.stdout)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_conventions() {
        let n = Names::new("dc_motor").unwrap();
        assert_eq!(n.id, "DcMotor");
        assert_eq!(n.table, "DC_MOTOR");
        assert_eq!(n.package, "dc_motor-fmu");
        assert_eq!(n.krate, "dc_motor_fmu");
        assert_eq!(n.fuzz_target, "dc_motor_calls");
        // A GUID: {8-4-4-4-12} hex digits, the same for the same name, another for another.
        let g = n.guid.trim_matches(|c| c == '{' || c == '}');
        let groups: Vec<usize> = g.split('-').map(str::len).collect();
        assert_eq!(groups, [8, 4, 4, 4, 12], "{}", n.guid);
        assert!(g.chars().all(|c| c == '-' || c.is_ascii_hexdigit()));
        assert_eq!(Names::new("dc_motor").unwrap().guid, n.guid);
        assert_ne!(Names::new("motor").unwrap().guid, n.guid);
        for bad in [
            "", "Motor", "1motor", "motor-x", "motor_", "a__b", "std", "mötor",
        ] {
            assert!(Names::new(bad).is_err(), "{bad:?}");
        }
    }

    /// Every file of the template fills in with no placeholder left, and every template
    /// file of the folder is in [`TEMPLATE`].
    #[test]
    fn the_template_fills_in() {
        let names = Names::new("motor").unwrap();
        for (rel, text) in TEMPLATE {
            let filled = names.fill(text).unwrap();
            assert!(!filled.contains("{{"), "{rel}");
        }
        assert!(names.fill("{{nope}}").is_err());
        let dir = project_root().join("xtask/templates/dc-motor");
        let mut files = Vec::new();
        let mut stack = vec![dir.clone()];
        while let Some(d) = stack.pop() {
            for e in fs::read_dir(d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    let rel = p.strip_prefix(&dir).unwrap().to_string_lossy().into_owned();
                    files.push(
                        rel.strip_suffix(".tmpl")
                            .unwrap()
                            .replacen("lib/", "LIB/", 1),
                    );
                }
            }
        }
        files.sort();
        let mut listed: Vec<String> = TEMPLATE.iter().map(|(r, _)| r.to_string()).collect();
        listed.sort();
        assert_eq!(files, listed);
    }

    #[test]
    fn the_registry_line_is_the_registry_s_form() {
        let line = Names::new("motor").unwrap().registry_line();
        assert_eq!(
            line,
            "    fmu!(motor::variables::MOTOR, \"motor-fmu\", \"motor_calls\"),\n"
        );
        // The form of the existing lines.
        let lib = fs::read_to_string(project_root().join(REGISTRY_LIB)).unwrap();
        for fmu in fmu_registry::FMUS {
            let existing = format!(
                "    fmu!({}, \"{}\", \"{}\"),\n",
                fmu.info_path, fmu.package, fmu.fuzz_target
            );
            assert!(lib.contains(&existing), "{existing}");
        }
    }
}
