//! Every repository path that the code and the documentation mention exists.
//!
//! The tracked files (`git ls-files`) with the extensions `.rs`, `.md`, `.py`, `.toml`, `.c`,
//! `.txt`, and `.ci/run`, are scanned for two kinds of reference:
//!
//! - a path-like token whose first component is a top-level directory of the repository
//!   (`docs/design/fmi2-export.md`, `xtask/src/fmu.rs`, `.ci/run`). It is looked up from the
//!   workspace root and, failing that, from the package directories (a crate's docs say
//!   `tests/abi.rs` for its own `tests/`);
//! - in Markdown files, outside code blocks and code spans, a relative link target
//!   (`[x](../docs/y.md)`), resolved against the file's directory; `http(s):` and `mailto:`
//!   links are not paths. A `#fragment` of a link to a Markdown file (`y.md#usage`, or
//!   `#usage` within the file) must be the anchor of one of its headings, as GitHub makes
//!   them (lower case, punctuation dropped, blanks to `-`, `-1`, `-2` … for repeats:
//!   `xtask::Slugs`, the ids of the archives' documentation pages).
//!
//! Not checked: tokens with a placeholder (`<`, `*`, `{`, `…`, `$`), anything under `target/`
//! and any path that `.gitignore` covers (generated outputs such as
//! `integration-tests/python/.venv`). Skipped as input: binary files, `Cargo.lock` files and
//! `fuzz/corpus`.
//!
//! No tracked file may point at the private notes the design documents were written from:
//! their paths are not part of the repository.

use std::{
    collections::BTreeSet,
    fs,
    path::{Path, PathBuf},
    process::Command,
};

use integration_tests::archive::workspace_root;

/// The extensions of the files that are scanned for references.
const SCANNED_EXTENSIONS: &[&str] = &["rs", "md", "py", "toml", "c", "txt"];
/// Scanned files without one of those extensions.
const SCANNED_FILES: &[&str] = &[".ci/run"];
/// A token containing one of these is a pattern or a placeholder, not a path.
const PLACEHOLDERS: &[char] = &['<', '>', '*', '{', '}', '…', '$'];

/// The tracked files, and the new ones not yet added that `.gitignore` does not cover (so a
/// document is checked before its first commit), relative to `root`.
fn tracked_files(root: &Path) -> Vec<String> {
    let out = Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ])
        .current_dir(root)
        .output()
        .expect("cannot run git ls-files");
    assert!(
        out.status.success(),
        "git ls-files failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .expect("tracked file names are UTF-8")
        .split('\0')
        .filter(|f| !f.is_empty())
        .map(str::to_owned)
        .collect()
}

/// The text of a tracked file, `None` for a binary (NUL bytes, not UTF-8) or missing one.
fn text_of(root: &Path, file: &str) -> Option<String> {
    let bytes = fs::read(root.join(file)).ok()?;
    if bytes.contains(&0) {
        return None;
    }
    String::from_utf8(bytes).ok()
}

fn skipped_input(file: &str) -> bool {
    file.rsplit('/').next() == Some("Cargo.lock") || file.starts_with("fuzz/corpus/")
}

fn scanned(file: &str) -> bool {
    if SCANNED_FILES.contains(&file) {
        return true;
    }
    let name = file.rsplit('/').next().unwrap_or(file);
    name.rsplit_once('.')
        .is_some_and(|(stem, ext)| !stem.is_empty() && SCANNED_EXTENSIONS.contains(&ext))
}

/// Characters that may occur in a path token (placeholders included, so that a pattern such
/// as `target/fmu/<id>.fmu` stays one token and is recognised as one).
fn path_char(c: char) -> bool {
    c.is_alphanumeric() || "_-./+@~%".contains(c) || PLACEHOLDERS.contains(&c)
}

/// The path-like tokens of `text` that start with one of the top-level directories `dirs`.
fn top_level_tokens<'a>(text: &'a str, dirs: &BTreeSet<String>) -> Vec<&'a str> {
    text.split(|c: char| !path_char(c))
        .filter_map(|token| {
            let token = token.trim_end_matches(['.', '/']);
            let (first, rest) = token.split_once('/')?;
            (!rest.is_empty() && dirs.contains(first)).then_some(token)
        })
        .collect()
}

/// The lines of the Markdown `text` outside its fenced code blocks (the fences dropped).
fn unfenced_lines(text: &str) -> impl Iterator<Item = &str> {
    let mut fenced = false;
    text.lines().filter(move |line| {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            return false;
        }
        !fenced
    })
}

/// `text` without its fenced code blocks and inline code spans, where `[a](b)` is no link.
fn markdown_prose(text: &str) -> String {
    let mut prose = String::new();
    for line in unfenced_lines(text) {
        // Odd-numbered pieces between backticks are code spans.
        for (i, piece) in line.split('`').enumerate() {
            if i % 2 == 0 {
                prose.push_str(piece);
            }
            prose.push(' ');
        }
        prose.push('\n');
    }
    prose
}

/// The targets of the Markdown links `[text](target)` and images `![alt](target)` of `text`
/// (the target up to the first blank, so a `"title"` is dropped).
fn markdown_link_targets(text: &str) -> Vec<&str> {
    let mut targets = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let end = rest
            .find(|c: char| c == ')' || c.is_whitespace())
            .unwrap_or(rest.len());
        let target = rest[..end].trim_start_matches('<').trim_end_matches('>');
        if !target.is_empty() {
            targets.push(target);
        }
        rest = &rest[end..];
    }
    targets
}

/// `path` with `.` and `..` components resolved textually; `None` if it leaves the root.
fn normalize(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            std::path::Component::Normal(s) => out.push(s),
            _ => return None,
        }
    }
    Some(out)
}

/// True if `.gitignore` covers `path` (relative to `root`): a generated output.
fn ignored(root: &Path, path: &str) -> bool {
    Command::new("git")
        .args(["check-ignore", "-q", "--no-index", "--", path])
        .current_dir(root)
        .status()
        .is_ok_and(|s| s.success())
}

/// The directories below the root that hold a package (`<dir>/Cargo.toml` is tracked).
fn package_dirs(files: &[String]) -> Vec<String> {
    files
        .iter()
        .filter_map(|f| f.strip_suffix("/Cargo.toml"))
        .map(str::to_owned)
        .collect()
}

/// Why the reference `token` of `file` is dangling, or `None` if it is fine (or no path).
///
/// A token that is no path from the root may be one from a package directory: that of
/// `file` (a crate's docs name its own `tests/abi.rs`) or another one (prose such as
/// "`tests/call_sequences.rs` of `plant-fmu`").
fn check_top_level(root: &Path, packages: &[String], file: &str, token: &str) -> Option<String> {
    if token.contains(PLACEHOLDERS) || token.starts_with("target/") {
        return None;
    }
    if root.join(token).exists() || ignored(root, token) {
        return None;
    }
    if packages
        .iter()
        .any(|pkg| root.join(pkg).join(token).exists())
    {
        return None;
    }
    Some(format!("{file}: `{token}` does not exist"))
}

/// The rendered text of a heading's Markdown, as far as its anchor depends on it: link
/// targets dropped (code spans and emphasis lose their marks in `xtask::github_slug`, being
/// punctuation), blanks around it trimmed.
fn heading_text(heading: &str) -> String {
    // A link keeps only its text: `[text](target)` -> `text`.
    let mut text = String::new();
    let mut rest = heading;
    while let Some(i) = rest.find("](") {
        let end = rest[i..].find(')').map_or(rest.len(), |e| i + e + 1);
        text.push_str(&rest[..i]);
        rest = &rest[end..];
    }
    text.push_str(rest);
    text.trim().to_owned()
}

/// The anchors of the headings of the Markdown `text` (outside fenced code blocks), and of
/// its HTML anchors `<a id="x">` / `<a name="x">`.
fn markdown_anchors(text: &str) -> BTreeSet<String> {
    let mut anchors = BTreeSet::new();
    let mut slugs = xtask::Slugs::default();
    for line in unfenced_lines(text) {
        for attr in ["<a id=\"", "<a name=\""] {
            let mut rest = line;
            while let Some(i) = rest.find(attr) {
                rest = &rest[i + attr.len()..];
                if let Some(end) = rest.find('"') {
                    anchors.insert(rest[..end].to_owned());
                }
            }
        }
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if (1..=6).contains(&hashes) && line[hashes..].starts_with(' ') {
            anchors.insert(slugs.slug(&heading_text(&line[hashes..])));
        }
    }
    anchors
}

/// Why the `#fragment` of the link `target` of `file` (a Markdown file, `resolved` from the
/// root) names no heading there, or `None`.
fn check_fragment(root: &Path, file: &str, target: &str, resolved: &Path) -> Option<String> {
    let (_, fragment) = target.split_once('#')?;
    if fragment.is_empty() || resolved.extension().is_none_or(|e| e != "md") {
        return None;
    }
    let text = fs::read_to_string(root.join(resolved)).ok()?;
    if markdown_anchors(&text).contains(fragment) {
        return None;
    }
    Some(format!(
        "{file}: link `{target}`: {} has no heading with the anchor `#{fragment}`",
        resolved.display()
    ))
}

fn check_link(root: &Path, file: &str, target: &str) -> Option<String> {
    let lower = target.to_ascii_lowercase();
    if target.starts_with('#') {
        return check_fragment(root, file, target, Path::new(file));
    }
    if lower.starts_with("http:")
        || lower.starts_with("https:")
        || lower.starts_with("mailto:")
        || target.contains(PLACEHOLDERS)
    {
        return None;
    }
    // Not a relative path: another URL scheme, or a rustdoc-style path.
    if target.contains("::") || (target.contains(':') && !target.contains('/')) {
        return None;
    }
    let path = target.split('#').next().unwrap_or(target);
    if path.is_empty() {
        return None;
    }
    let dir = Path::new(file).parent().unwrap_or(Path::new(""));
    let Some(resolved) = normalize(&dir.join(path)) else {
        return Some(format!("{file}: link `{target}` leaves the repository"));
    };
    let shown = resolved.to_string_lossy().into_owned();
    if root.join(&resolved).exists() {
        return check_fragment(root, file, target, &resolved);
    }
    if shown.starts_with("target/") || ignored(root, &shown) {
        return None;
    }
    Some(format!(
        "{file}: link `{target}` points at `{shown}`, which does not exist"
    ))
}

#[test]
fn referenced_paths_exist_and_no_private_paths_are_mentioned() {
    let root = workspace_root();
    if !root.join(".git").exists() {
        eprintln!("not a git checkout: no tracked files to scan");
        return;
    }
    let files = tracked_files(&root);
    let packages = package_dirs(&files);
    let dirs: BTreeSet<String> = files
        .iter()
        .filter_map(|f| f.split_once('/').map(|(d, _)| d.to_owned()))
        .collect();
    // Spelled in pieces so that this file does not mention them itself.
    let private: Vec<String> = [["shared", "design"], ["shared", "paper"], ["..", "shared"]]
        .iter()
        .map(|p| p.join("/"))
        .collect();

    let mut failures = BTreeSet::new();
    let mut checked = 0;
    for file in &files {
        if skipped_input(file) {
            continue;
        }
        let Some(text) = text_of(&root, file) else {
            continue;
        };
        for p in &private {
            if text.contains(p.as_str()) {
                failures.insert(format!(
                    "{file}: mentions `{p}` (not part of the repository)"
                ));
            }
        }
        if !scanned(file) {
            continue;
        }
        for token in top_level_tokens(&text, &dirs) {
            checked += 1;
            failures.extend(check_top_level(&root, &packages, file, token));
        }
        if file.ends_with(".md") {
            for target in markdown_link_targets(&markdown_prose(&text)) {
                checked += 1;
                failures.extend(check_link(&root, file, target));
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} references found: is the scanner broken?"
    );
    assert!(
        failures.is_empty(),
        "{} dangling or private reference(s):\n  {}",
        failures.len(),
        failures.into_iter().collect::<Vec<_>>().join("\n  ")
    );
}

#[test]
fn tokens_and_links_are_recognised() {
    let dirs: BTreeSet<String> = ["docs", "xtask", ".ci", "tests"]
        .into_iter()
        .map(str::to_owned)
        .collect();
    let text = "see docs/design/fmi2-export.md §3, (xtask/src/fmu.rs) and `.ci/run`. \
                Not: target/fmu/<id>.fmu is skipped later; docs alone; src/lib.rs; /abs/docs/x.";
    assert_eq!(
        top_level_tokens(text, &dirs),
        ["docs/design/fmi2-export.md", "xtask/src/fmu.rs", ".ci/run"]
    );
    let md =
        "[a](../docs/design/README.md#s) ![b](fig.png \"t\") [c](#anchor) [d](https://x.org/a)";
    assert_eq!(
        markdown_link_targets(md),
        [
            "../docs/design/README.md#s",
            "fig.png",
            "#anchor",
            "https://x.org/a"
        ]
    );
    let code = "x `[e](f)` y\n```\n[p; v](t + h)\n```\n[g](h.md)\n";
    assert_eq!(markdown_link_targets(&markdown_prose(code)), ["h.md"]);
    assert_eq!(
        normalize(Path::new("plant-fmu/../docs/./performance.md")),
        Some(PathBuf::from("docs/performance.md"))
    );
    assert_eq!(normalize(Path::new("../y.md")), None);
}

/// Anchors as GitHub makes them, for the headings this repository uses.
#[test]
fn heading_anchors_are_githubs() {
    for (heading, anchor) in [
        (
            " FMI 2.0 behaviour (all three FMUs)",
            "fmi-20-behaviour-all-three-fmus",
        ),
        (
            " `--set`: parameters and units",
            "--set-parameters-and-units",
        ),
        (" The FMUs' variables", "the-fmus-variables"),
        (
            " Co-simulation masters: nothing to set (`master_algorithm`)",
            "co-simulation-masters-nothing-to-set-master_algorithm",
        ),
        (" Use from [FMPy](https://fmpy.org)", "use-from-fmpy"),
        (" θ1 against eq. 43", "θ1-against-eq-43"),
    ] {
        assert_eq!(
            xtask::github_slug(&heading_text(heading)),
            anchor,
            "{heading:?}"
        );
    }
    let text = "# A\n## B\n```\n# not a heading\n```\n### A\n<a id=\"x\"></a>\n#nope\n";
    assert_eq!(
        markdown_anchors(text).into_iter().collect::<Vec<_>>(),
        ["a", "a-1", "b", "x"]
    );
}
