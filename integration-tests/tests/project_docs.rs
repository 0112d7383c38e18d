//! The promises the project makes as a package people may use: the licences the workspace
//! declares are there, every document that relies on the paper names it by its title (the only
//! bibliographic information there is), the committed figures are sharp on a
//! high-resolution screen, and the README is a front door: short, with a table of contents
//! that links every document under `docs/`.

use std::fs;
use std::path::{Path, PathBuf};

/// The paper's title, as every document that relies on it cites it.
const TITLE: &str = "Position Control of 2-Link SCARA Robot by using Internal Model Control";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(path: &str) -> String {
    fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_declared_licences_are_there() {
    let cargo = read("Cargo.toml");
    assert!(cargo.contains("license = \"MIT OR Apache-2.0\""));
    let mit = read("LICENSE-MIT");
    assert!(mit.starts_with("MIT License"), "LICENSE-MIT");
    assert!(mit.contains("Permission is hereby granted, free of charge"));
    let apache = read("LICENSE-APACHE");
    assert!(apache.contains("Apache License\n") && apache.contains("Version 2.0, January 2004"));
    assert!(apache.contains("END OF TERMS AND CONDITIONS"));
    let readme = read("README.md");
    assert!(readme.contains("[LICENSE-MIT](LICENSE-MIT)"));
    assert!(readme.contains("[LICENSE-APACHE](LICENSE-APACHE)"));
}

/// The Markdown documents of the repository (the READMEs of the root and of each FMU folder,
/// and everything under `docs/`).
fn documents() -> Vec<String> {
    let mut docs = vec!["README.md".to_owned()];
    docs.extend(
        fmu_registry::FMUS
            .iter()
            .map(|f| format!("{}/README.md", f.folder)),
    );
    let mut dirs = vec![root().join("docs")];
    while let Some(dir) = dirs.pop() {
        for entry in fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                let rel = path.strip_prefix(root()).unwrap();
                docs.push(rel.to_string_lossy().into_owned());
            }
        }
    }
    docs.sort();
    docs
}

#[test]
fn documents_that_rely_on_the_paper_cite_its_title() {
    let docs = documents();
    assert!(docs.len() >= 8, "{docs:?}");
    for doc in docs {
        let text = read(&doc);
        // Joined lines, so that a title broken over two lines counts.
        let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
        if flat.contains("the paper") || flat.contains("paper's") {
            assert!(
                flat.contains(TITLE),
                "{doc} relies on the paper without citing its title"
            );
        }
    }
}

/// Width and height (px) of a PNG file, from its IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn figures_are_sharp_on_high_resolution_screens() {
    let dir = root().join("docs/figures");
    let mut n = 0;
    for entry in fs::read_dir(&dir).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "png") {
            let (w, h) = png_size(&path);
            // Twice the 700 px a page shows them at.
            assert!(w >= 1400 && h >= 800, "{}: {w}x{h}", path.display());
            n += 1;
        }
    }
    assert!(n >= 9, "{n} figures in {}", dir.display());
}

/// The README fits on a few screens (issue 26: at most about 200 lines) and its table of
/// contents links every document of `docs/` (the design notes through their own README).
#[test]
fn the_readme_is_a_front_door() {
    let readme = read("README.md");
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines");
    for section in [
        "\n## The two commands\n",
        "\n## Use from FMPy\n",
        "\n## One run\n",
        "\n## Layout\n",
        "\n## Documentation\n",
        "\n## Licence\n",
    ] {
        assert!(readme.contains(section), "README.md has no {section:?}");
    }
    let toc = readme
        .split("\n## Documentation\n")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .unwrap();
    for doc in documents() {
        let top = doc.strip_prefix("docs/").is_some_and(|d| !d.contains('/'));
        if top || doc == "docs/design/README.md" {
            assert!(
                toc.contains(&format!("]({doc})")),
                "README.md's contents miss {doc}"
            );
        }
    }
    // Generated tables live in docs/ only (each in one place).
    for marker in [
        "bad-inputs",
        "engines-table",
        "paper-metrics",
        "tracking-metrics",
        "performance",
    ] {
        let begin = format!("<!-- {marker}:begin");
        assert!(
            !readme.contains(&begin),
            "README.md holds the generated {marker}"
        );
        let holders: Vec<String> = documents()
            .into_iter()
            .filter(|d| read(d).contains(&begin))
            .collect();
        assert_eq!(holders.len(), 1, "{marker}: {holders:?}");
    }
}
