//! The files outside the registry that list the FMUs are generated from [`FMUS`] and kept
//! fresh here (the pattern of `tests/fresh.rs`): each test renders what the file must hold
//! and compares; `UPDATE_GENERATED=1 cargo test -p fmu-registry --test generated` rewrites
//! what differs. Adding an FMU is then its folder, one line in `FMUS` and that command
//! (`cargo xtask new-fmu <name>` runs it; `docs/design/adding-an-fmu.md`):
//!
//! - `fmu-registry/Cargo.toml`: the block `fmu-libraries`, each FMU's library crate (the one
//!   block `cargo xtask new-fmu` writes itself: the registry cannot compile without it);
//! - `fuzz/Cargo.toml`: the blocks `fmu-crates` (each FMU's library and cdylib crates) and
//!   `fuzz-targets` (one `[[bin]]` per FMU), and each `fuzz/fuzz_targets/<target>.rs`, the
//!   only files there;
//! - `.ci/run`: the block `fmu-packages`, the packages of the Windows clippy pass (each
//!   FMU's cdylib, library and FMI 3.0 cdylib crates);
//! - `README.md`: the block `fmu-table`, the FMU table; `docs/design/README.md`: the block
//!   `fmu-crates`, the FMUs' crates;
//! - `fmu-registry/xml/` and `fmu-registry/xml/fmi3/`: exactly one `<modelIdentifier>.xml` per
//!   FMU in each, FMI 2.0 and FMI 3.0 (their contents: `tests/fresh.rs`, `UPDATE_XML=1`).
//!
//! What a row says about an FMU comes from its folder: the library crate's package from
//! `<folder>/*/Cargo.toml`, the summary from the title of `<folder>/README.md`
//! (`# <id> — <summary>`), the fuzz target's rules from whether `<folder>/tests/rules/mod.rs`
//! exists (it then defines `pub const RULES`, an `fmi2_conformance::oracle::ModelRules`).

use std::{
    fmt::Write as _,
    fs,
    path::{Path, PathBuf},
};

use fmu_registry::{FMUS, Fmu};

const REGENERATE: &str = "UPDATE_GENERATED=1 cargo test -p fmu-registry --test generated";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(rel: &str) -> String {
    fs::read_to_string(root().join(rel))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
        .replace("\r\n", "\n")
}

fn updating() -> bool {
    std::env::var("UPDATE_GENERATED").is_ok_and(|v| v == "1")
}

/// True if the file `rel` holds `contents`; otherwise rewrites it when updating (and then
/// returns true) or returns false.
fn ensure_file(rel: &str, contents: &str) -> bool {
    let path = root().join(rel);
    if fs::read_to_string(&path).is_ok_and(|old| old.replace("\r\n", "\n") == contents) {
        return true;
    }
    if updating() {
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(&path, contents).unwrap();
        eprintln!("updated {rel}");
        return true;
    }
    false
}

/// The begin marker of the block `name` in a file whose comments start with `comment`
/// (`#` or `<!--`).
fn begin_marker(comment: &str, name: &str) -> String {
    let text = format!("{name}:begin (generated from fmu_registry::FMUS: {REGENERATE})");
    match comment {
        "<!--" => format!("<!-- {text} -->"),
        _ => format!("{comment} {text}"),
    }
}

fn end_marker(comment: &str, name: &str) -> String {
    match comment {
        "<!--" => format!("<!-- {name}:end -->"),
        _ => format!("{comment} {name}:end"),
    }
}

/// `text` with the lines between the markers of block `name` replaced by `body` (lines
/// ending in a newline); the begin marker is rewritten too.
fn with_block(text: &str, comment: &str, name: &str, body: &str) -> Result<String, String> {
    let begin_prefix = match comment {
        "<!--" => format!("<!-- {name}:begin"),
        _ => format!("{comment} {name}:begin"),
    };
    let begin = begin_marker(comment, name);
    xtask::replace_block(
        text,
        &begin_prefix,
        &begin,
        &end_marker(comment, name),
        body,
    )
}

/// Checks (or, when updating, rewrites) the block `name` of the file `rel`; the file's name
/// if it is stale.
fn ensure_block(rel: &str, comment: &str, name: &str, body: &str) -> Option<String> {
    let text = read(rel);
    let new = with_block(&text, comment, name, body).unwrap_or_else(|e| panic!("{rel}: {e}"));
    (!ensure_file(rel, &new)).then(|| format!("{rel} (block {name})"))
}

fn assert_fresh(stale: Vec<String>) {
    assert!(
        stale.is_empty(),
        "not generated from fmu_registry::FMUS: {}; regenerate with\n    {REGENERATE}",
        stale.join(", ")
    );
}

/// The FMU's library crate: its package name and its folder relative to the workspace root,
/// found as the `<folder>/*/Cargo.toml` whose package is the crate of `info_path`.
fn library(fmu: &Fmu) -> (String, String) {
    let dir = root().join(fmu.folder);
    let mut found = Vec::new();
    for entry in fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", fmu.folder)) {
        let sub = entry.unwrap().path();
        let Ok(manifest) = fs::read_to_string(sub.join("Cargo.toml")) else {
            continue;
        };
        let Some(name) = package_name(&manifest) else {
            continue;
        };
        if name.replace('-', "_") == fmu.library_crate() {
            let folder = sub.file_name().unwrap().to_string_lossy().into_owned();
            found.push((name, format!("{}/{folder}", fmu.folder)));
        }
    }
    assert_eq!(
        found.len(),
        1,
        "{}: the library crate `{}` of `{}` must be exactly one <folder>/*/Cargo.toml",
        fmu.folder,
        fmu.library_crate(),
        fmu.info_path
    );
    found.pop().unwrap()
}

/// `name = "…"` of a manifest's `[package]`.
fn package_name(manifest: &str) -> Option<String> {
    let package = manifest.split("[package]").nth(1)?;
    let section = package.split("\n[").next()?;
    section.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "name").then(|| v.trim().trim_matches('"').to_owned())
    })
}

/// What the FMU is, from its README's title `# <id> — <summary>`, without the trailing
/// " as an FMI 2.0 Co-Simulation FMU" (or " as an FMI 2.0 Model Exchange and Co-Simulation
/// FMU") every title has.
fn summary(fmu: &Fmu) -> String {
    let readme = read(&fmu.readme());
    let title = readme.lines().next().unwrap_or_default();
    let Some(summary) = title
        .strip_prefix(&format!("# {} — ", fmu.id()))
        .map(str::trim)
    else {
        panic!(
            "{}: the first line must be `# {} — <what it is>`, not {title:?}",
            fmu.readme(),
            fmu.id()
        );
    };
    [
        " as an FMI 2.0 Co-Simulation FMU",
        " as an FMI 2.0 Model Exchange and Co-Simulation FMU",
    ]
    .iter()
    .find_map(|suffix| summary.strip_suffix(suffix))
    .unwrap_or(summary)
    .to_owned()
}

/// `text` as `//!` lines of at most 96 characters, broken at spaces.
fn doc_comment(text: &str) -> String {
    let mut out = String::new();
    let mut line = String::from("//!");
    for word in text.split_whitespace() {
        if line.len() + 1 + word.len() > 96 && line != "//!" {
            out.push_str(&line);
            out.push('\n');
            line = String::from("//!");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
    out
}

fn has_rules(fmu: &Fmu) -> bool {
    root().join(fmu.folder).join("tests/rules/mod.rs").is_file()
}

/// `fuzz/fuzz_targets/<target>.rs`.
fn fuzz_target(fmu: &Fmu) -> String {
    let (package, krate, id) = (fmu.package, fmu.crate_name(), fmu.id());
    let (target, info) = (fmu.fuzz_target, fmu.info_path);
    // The FMU's FMI 3.0 cdylib crate: inputs tagged 0xF3 are FMI 3.0 sequences on it.
    let fmi3 = fmu.fmi3_crate_name();
    let rules = if has_rules(fmu) {
        format!("its numerics rules from `{package}/tests/rules/mod.rs`")
    } else {
        "the oracle's generic rules".to_owned()
    };
    // An FMU whose table declares Model Exchange: its 10 ME functions too, so the sequences
    // also instantiate it with fmi2ModelExchange and make the ME calls.
    let me = fmu.info.model_exchange;
    let interfaces = if me {
        " (Co-Simulation and Model Exchange)"
    } else {
        ""
    };
    let me_arg = if me {
        "    model_exchange = true,\n"
    } else {
        ""
    };
    let mut s = doc_comment(&format!(
        "libFuzzer target: random FMI 2.0 call sequences{interfaces} on the FMU of \
         `{package}` ({id}; the only FMU crate this target links), its variable table `{info}`, \
         {rules}: the \
         generator, oracle and options of `{package}/tests/call_sequences.rs` \
         (`fmi2_conformance::fuzz_calls!`, fmi2-conformance/src/scaffold.rs). A mismatch \
         panics, the input saved under `fuzz/artifacts/{target}/`. An input whose first \
         byte is 0xF3 (`fmi2_conformance::fmi3::FUZZ_TAG`) is an FMI 3.0 call sequence on \
         `{fmi3_package}` instead (`fmi3 = …`: the generator, oracle and options of \
         `{fmi3_package}/tests/call_sequences.rs`). Generated from `fmu_registry::FMUS` by \
         fmu-registry/tests/generated.rs.",
        fmi3_package = fmu.fmi3_folder,
    ));
    s.push_str("#![no_main]\n\n");
    if has_rules(fmu) {
        let _ = write!(
            s,
            "#[path = \"../../{}/tests/rules/mod.rs\"]\nmod rules;\n\n\
             fmi2_conformance::fuzz_calls!(\n    {krate},\n    info = &{info},\n{me_arg}    \
             options = fmi2_conformance::Options {{\n        rules: &rules::RULES,\n        \
             ..Default::default()\n    }},\n    fmi3 = {fmi3}\n);\n",
            fmu.folder
        );
    } else if me {
        let _ = write!(
            s,
            "fmi2_conformance::fuzz_calls!(\n    {krate},\n    info = &{info},\n    \
             model_exchange = true,\n    fmi3 = {fmi3}\n);\n"
        );
    } else {
        // rustfmt's layout: one line while the arguments fit its `fn_call_width` (60).
        let args = format!("{krate}, info = &{info}, fmi3 = {fmi3}");
        if args.len() <= 60 {
            let _ = writeln!(s, "fmi2_conformance::fuzz_calls!({args});");
        } else {
            let _ = write!(
                s,
                "fmi2_conformance::fuzz_calls!(\n    {krate},\n    info = &{info},\n    \
                 fmi3 = {fmi3}\n);\n"
            );
        }
    }
    s
}

#[test]
fn registry_dependencies_are_generated() {
    let mut body = String::new();
    for fmu in FMUS {
        let (package, folder) = library(fmu);
        let _ = writeln!(body, "{package} = {{ path = \"../{folder}\" }}");
    }
    assert_fresh(
        ensure_block("fmu-registry/Cargo.toml", "#", "fmu-libraries", &body)
            .into_iter()
            .collect(),
    );
}

#[test]
fn fuzz_targets_are_generated() {
    let mut stale = Vec::new();
    let mut crates = String::from(
        "# The FMUs' library crates: each target's variable table (`info = &<crate>::…`) and what\n\
         # the FMU's numerics rules (<folder>/tests/rules/mod.rs, included by #[path]) use.\n",
    );
    for fmu in FMUS {
        let (package, folder) = library(fmu);
        let _ = writeln!(crates, "{package} = {{ path = \"../{folder}\" }}");
    }
    crates.push_str(
        "# The FMUs' cdylib crates, one per target. Each target links exactly one of them (all\n\
         # export the same fmi2* symbols) and the FMI 3.0 one of the same FMU (its fmi3* symbols:\n\
         # the inputs tagged 0xF3); an unreferenced dependency is not linked.\n",
    );
    let mut bins = String::new();
    for fmu in FMUS {
        let _ = writeln!(
            crates,
            "{} = {{ path = \"../{}\" }}",
            fmu.package, fmu.folder
        );
        let _ = writeln!(
            crates,
            "{} = {{ path = \"../{}\" }}",
            fmu.fmi3_package, fmu.fmi3_folder
        );
        let _ = writeln!(
            bins,
            "[[bin]]\nname = \"{0}\"\npath = \"fuzz_targets/{0}.rs\"\ntest = false\ndoc = false\n\
             bench = false\n",
            fmu.fuzz_target
        );
    }
    stale.extend(ensure_block("fuzz/Cargo.toml", "#", "fmu-crates", &crates));
    stale.extend(ensure_block("fuzz/Cargo.toml", "#", "fuzz-targets", &bins));
    let mut expected = Vec::new();
    for fmu in FMUS {
        let rel = format!("fuzz/fuzz_targets/{}.rs", fmu.fuzz_target);
        if !ensure_file(&rel, &fuzz_target(fmu)) {
            stale.push(rel);
        }
        expected.push(format!("{}.rs", fmu.fuzz_target));
    }
    // No target of an FMU that is gone.
    for entry in fs::read_dir(root().join("fuzz/fuzz_targets")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if !expected.contains(&name) {
            let path = root().join("fuzz/fuzz_targets").join(&name);
            if updating() {
                fs::remove_file(&path).unwrap();
                eprintln!("removed fuzz/fuzz_targets/{name}");
            } else {
                stale.push(format!("fuzz/fuzz_targets/{name} (no FMU has this target)"));
            }
        }
    }
    assert_fresh(stale);
}

#[test]
fn ci_package_list_is_generated() {
    let mut packages = Vec::new();
    for fmu in FMUS {
        packages.push(format!("-p {}", fmu.package));
        packages.push(format!("-p {}", library(fmu).0));
        packages.push(format!("-p {}", fmu.fmi3_package));
    }
    let body = format!("fmu_packages=({})\n", packages.join(" "));
    assert_fresh(
        ensure_block(".ci/run", "#", "fmu-packages", &body)
            .into_iter()
            .collect(),
    );
}

#[test]
fn fmu_tables_are_generated() {
    let mut readme = String::from(
        "| FMU | FMI 2.0 archive (linux64, win64) | FMI 3.0 archive (x86_64-linux, \
         x86_64-windows, aarch64-linux) | what it is (variables, units, equations: its README) |\n\
         |---|---|---|---|\n",
    );
    let mut design = String::from(
        "| FMU | folder: the FMI 2.0 cdylib crate, the library crate and the FMI 3.0 cdylib \
         crate inside it | what it is |\n|---|---|---|\n",
    );
    for fmu in FMUS {
        let (id, folder, what) = (fmu.id(), fmu.folder, summary(fmu));
        let (lib_package, lib_folder) = library(fmu);
        let _ = writeln!(
            readme,
            "| `{id}` | `target/fmu/{id}.fmu` | `target/fmu/fmi3/{id}.fmu` | {what} \
             ([{folder}/README.md]({folder}/README.md)) |"
        );
        let _ = writeln!(
            design,
            "| `{id}` | `{folder}/`: cdylib `{}`; inside it `{lib_folder}/` (`{lib_package}`) and \
             `{}/` (cdylib `{}`) | {what} ([README](../../{folder}/README.md)) |",
            fmu.package, fmu.fmi3_folder, fmu.fmi3_package
        );
    }
    let mut stale = Vec::new();
    stale.extend(ensure_block("README.md", "<!--", "fmu-table", &readme));
    stale.extend(ensure_block(
        "docs/design/README.md",
        "<!--",
        "fmu-crates",
        &design,
    ));
    assert_fresh(stale);
}

/// `fmu-registry/xml/` holds one file per FMU (the FMI 2.0 XML) and the folder `fmi3/`, which
/// holds one file per FMU (the FMI 3.0 XML), and nothing else (their contents are
/// `tests/fresh.rs`'s).
#[test]
fn xml_fixtures_are_the_registry_s() {
    let expected: Vec<String> = FMUS.iter().map(|f| format!("{}.xml", f.id())).collect();
    let mut stale = Vec::new();
    for (rel, subfolders) in [
        ("fmu-registry/xml", &["fmi3"][..]),
        ("fmu-registry/xml/fmi3", &[]),
    ] {
        let dir = root().join(rel);
        for entry in fs::read_dir(&dir).unwrap_or_else(|e| panic!("{rel}: {e}")) {
            let entry = entry.unwrap();
            let name = entry.file_name().to_string_lossy().into_owned();
            let is_dir = entry.file_type().unwrap().is_dir();
            if is_dir && subfolders.contains(&name.as_str()) {
                continue;
            }
            if is_dir || !expected.contains(&name) {
                if updating() && !is_dir {
                    fs::remove_file(dir.join(&name)).unwrap();
                    eprintln!("removed {rel}/{name}");
                } else {
                    stale.push(format!("{rel}/{name} (no FMU has this identifier)"));
                }
            }
        }
        for name in &expected {
            if !dir.join(name).is_file() {
                stale.push(format!(
                    "{rel}/{name} missing (UPDATE_XML=1 cargo test -p fmu-registry --test fresh)"
                ));
            }
        }
    }
    assert!(stale.is_empty(), "{}", stale.join(", "));
}

/// The block helper itself: replaces exactly the block, keeps the rest, refuses a file
/// without markers or with two blocks of one name.
#[test]
fn blocks_are_replaced_in_place() {
    let text = "a\n# x:begin (old)\nold\n# x:end\nb\n";
    assert_eq!(
        with_block(text, "#", "x", "new\n").unwrap(),
        format!("a\n{}\nnew\n# x:end\nb\n", begin_marker("#", "x"))
    );
    assert!(with_block("a\n", "#", "x", "").is_err());
    assert!(with_block(&format!("{text}{text}"), "#", "x", "").is_err());
    let md = "<!-- t:begin -->\n| a |\n<!-- t:end -->\n";
    assert!(
        with_block(md, "<!--", "t", "| b |\n")
            .unwrap()
            .ends_with("\n| b |\n<!-- t:end -->\n")
    );
}
