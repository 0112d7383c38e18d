//! `cargo xtask dist [--linux64-only] [--out DIR]`: the release bundle, what a release
//! attaches, for FMI users without Rust.
//!
//! It builds the archives as `cargo xtask fmu --platform all` does (a release carries linux64
//! and win64 binaries: without the Windows toolchain it fails and says what to install, unless
//! `--linux64-only`), then writes `DIR/scara-fmu-<version>/` (default DIR: `target/dist`;
//! `scara-fmu-<version>-linux64/` with `--linux64-only`) and the same tree as one zip,
//! `DIR/scara-fmu-<version>.zip`:
//!
//! ```text
//! scara-fmu-<version>/
//! ├── README.md                       what the files are, FMPy in a few lines, checksums, licence
//! ├── ScaraPlant.fmu, ScaraController.fmu, ScaraTrajectory.fmu    as in target/fmu
//! ├── ScaraRobot.ssp, ScaraTrajectory.ssp                          as in target/ssp
//! ├── LICENSE-MIT, LICENSE-APACHE
//! ├── html/                           the documentation as HTML, at the repository's paths
//! │   ├── README.html                 (.md → .html): README.md, every docs/**/*.md,
//! │   ├── docs/…, python/…            python/README.md, each FMU's README, and the images
//! │   └── <FMU folder>/README.html    they show (the figures of docs/figures)
//! └── SHA256SUMS                      `sha256sum -c` format, every other file, sorted
//! ```
//!
//! The pages are rendered by [`html::document`]: a relative link to a file of the bundle
//! becomes a relative link to its copy (`.md` → `.html`), any other the file's URL in the
//! repository at the tag `v<version>`. Everything is a function of the sources and the
//! archives (sorted, no dates; the zip as [`fmu::archive`] writes it): two runs give the same
//! bytes, which [`check_reproducible`] checks (`cargo xtask test`, and this module's tests on
//! stand-in archives).

use std::{
    cell::RefCell,
    collections::{BTreeMap, BTreeSet},
    env, fs,
    io::{Cursor, Read},
    path::{Path, PathBuf},
    process::Command,
};

use sha2::{Digest, Sha256};

use crate::{
    DynError, fmu,
    html::{self, LICENSE, PROJECT, REPOSITORY, VERSION},
    platform::Selection,
    pretty, project_root, ssp, target_dir,
};

/// The binaries' platform folders of a full release.
pub(crate) const RELEASE_PLATFORMS: &[&str] = &["linux64", "win64"];

/// The licence files of the repository, copied into the bundle.
const LICENSE_FILES: &[&str] = &["LICENSE-MIT", "LICENSE-APACHE"];

/// `cargo xtask dist`: builds the archives and writes the bundle into `out` (default
/// `target/dist`; relative to the current directory).
pub(crate) fn run(linux64_only: bool, out: Option<&Path>) -> Result<(), DynError> {
    let (selection, platforms): (_, &[&str]) = match linux64_only {
        true => (Selection::Host, &["linux64"]),
        false => (Selection::All, RELEASE_PLATFORMS),
    };
    fmu::build_and_package(selection).map_err(|e| match linux64_only {
        true => e.to_string(),
        false => format!(
            "{e}\na release bundle carries linux64 and win64 binaries; \
             `cargo xtask dist --linux64-only` makes one without win64"
        ),
    })?;
    let target = target_dir();
    let out = match out {
        Some(dir) if dir.is_absolute() => dir.to_path_buf(),
        Some(dir) => env::current_dir()?.join(dir),
        None => target.join("dist"),
    };
    fs::create_dir_all(&out)?;
    let out = out.canonicalize()?;
    let dir = out.join(bundle_name(platforms));
    let files = write(&target.join("fmu"), &target.join("ssp"), platforms, &dir)?;
    verify_links(&tree(&dir)?)?;
    let zip = zip_path(&dir);
    println!(
        "wrote {} ({} files) and {}",
        pretty(&dir),
        files.len(),
        pretty(&zip)
    );
    println!("  check: (cd {} && sha256sum -c SHA256SUMS)", pretty(&dir));
    Ok(())
}

/// `scara-fmu-<version>`, with `-linux64` when the bundle has only linux64 binaries.
pub(crate) fn bundle_name(platforms: &[&str]) -> String {
    match platforms {
        ["linux64"] => format!("{PROJECT}-{VERSION}-linux64"),
        _ => format!("{PROJECT}-{VERSION}"),
    }
}

/// The zip next to the bundle folder `dir`: `<dir>.zip`.
fn zip_path(dir: &Path) -> PathBuf {
    let mut name = dir.file_name().unwrap_or_default().to_os_string();
    name.push(".zip");
    dir.with_file_name(name)
}

/// Writes the bundle of the archives in `fmu_dir` and `ssp_dir` (each `.fmu` must carry
/// binaries for every folder of `platforms`) to the folder `dir` (replaced, written next to it
/// and renamed) and `<dir>.zip`; returns the bundle's file names.
pub(crate) fn write(
    fmu_dir: &Path,
    ssp_dir: &Path,
    platforms: &[&str],
    dir: &Path,
) -> Result<Vec<String>, DynError> {
    let files = bundle(fmu_dir, ssp_dir, platforms)?;
    let parent = dir.parent().ok_or("the bundle folder has no parent")?;
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or("the bundle folder has no UTF-8 name")?;
    fs::create_dir_all(parent)?;
    let tmp = parent.join(format!(".{name}.tmp"));
    let _ = fs::remove_dir_all(&tmp);
    for (path, bytes) in &files {
        let file = tmp.join(path);
        fs::create_dir_all(file.parent().unwrap_or(&tmp))?;
        fs::write(&file, bytes)?;
    }
    if dir.exists() {
        fs::remove_dir_all(dir)?;
    }
    fs::rename(&tmp, dir)?;

    let zip = fmu::archive(
        files
            .iter()
            .map(|(path, bytes)| (format!("{name}/{path}"), bytes.clone()))
            .collect(),
    )?;
    let zip_path = zip_path(dir);
    let zip_tmp = parent.join(format!(".{name}.zip.tmp"));
    fs::write(&zip_tmp, zip)?;
    fs::rename(&zip_tmp, &zip_path)?;
    Ok(files.into_keys().collect())
}

/// The bundle's files: path ('/'-separated, relative to the bundle folder) → contents.
fn bundle(
    fmu_dir: &Path,
    ssp_dir: &Path,
    platforms: &[&str],
) -> Result<BTreeMap<String, Vec<u8>>, DynError> {
    let read = |path: &Path| {
        fs::read(path).map_err(|e| {
            format!(
                "cannot read {} ({e}); `cargo xtask fmu` writes it",
                path.display()
            )
        })
    };
    let mut files = BTreeMap::new();
    for f in fmu::FMUS {
        let name = format!("{}.fmu", f.id());
        let bytes = read(&fmu_dir.join(&name))?;
        check_binaries(&name, &bytes, f.id(), platforms)?;
        files.insert(name, bytes);
    }
    for system in ssp::SYSTEMS {
        let name = format!("{}.ssp", system.name);
        files.insert(name.clone(), read(&ssp_dir.join(&name))?);
    }
    for license in LICENSE_FILES {
        files.insert(
            (*license).to_owned(),
            fs::read(project_root().join(license))?,
        );
    }
    files.extend(documentation()?);
    files.insert("README.md".to_owned(), readme(platforms).into_bytes());
    let sums = sha256sums(&files);
    files.insert("SHA256SUMS".to_owned(), sums.into_bytes());
    Ok(files)
}

/// Refuses an archive without `binaries/<platform>/<id>.<ext>` for one of `platforms`.
fn check_binaries(name: &str, zip: &[u8], id: &str, platforms: &[&str]) -> Result<(), DynError> {
    let archive = zip::ZipArchive::new(Cursor::new(zip))
        .map_err(|e| format!("{name} is not a zip archive: {e}"))?;
    for platform in platforms {
        let ext = if *platform == "win64" { "dll" } else { "so" };
        let entry = format!("binaries/{platform}/{id}.{ext}");
        if archive.index_for_name(&entry).is_none() {
            return Err(format!(
                "{name} has no {entry}: build the archives for {platform} first \
                 (`cargo xtask fmu --platform all`)"
            )
            .into());
        }
    }
    Ok(())
}

/// The Markdown files the bundle renders, as repository paths: the root README, each FMU's,
/// `python/README.md` and every `docs/**/*.md`, the ones that exist, sorted.
fn doc_sources() -> Result<Vec<String>, DynError> {
    let root = project_root();
    let mut docs: Vec<String> = ["README.md".to_owned(), "python/README.md".to_owned()]
        .into_iter()
        .chain(fmu::FMUS.iter().map(|f| f.readme()))
        .filter(|p| root.join(p).is_file())
        .collect();
    let mut dirs = vec![root.join("docs")];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let path = entry?.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                let rel = path.strip_prefix(&root)?;
                let rel: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                docs.push(rel.join("/"));
            }
        }
    }
    docs.sort();
    docs.dedup();
    Ok(docs)
}

/// Whether a repository path names an image a page may show.
fn is_image(path: &str) -> bool {
    let lower = path.to_ascii_lowercase();
    [".png", ".svg", ".jpg", ".jpeg", ".gif"]
        .iter()
        .any(|ext| lower.ends_with(ext))
}

/// `html/<path>` with `.md` → `.html`: where the bundle has the page of a Markdown file.
fn page_path(source: &str) -> String {
    format!("html/{}.html", source.strip_suffix(".md").unwrap_or(source))
}

/// The documentation: each Markdown file of [`doc_sources`] as a page, and the images they
/// show (files of the repository) at `html/<path>`.
fn documentation() -> Result<BTreeMap<String, Vec<u8>>, DynError> {
    let root = project_root();
    let sources = doc_sources()?;
    let pages: BTreeSet<&str> = sources.iter().map(String::as_str).collect();
    let images = RefCell::new(BTreeSet::new());
    let mut files = BTreeMap::new();
    for source in &sources {
        let here = page_path(source);
        // Where the bundle has a repository file: a rendered page, an image, a licence.
        let local = |path: &str| -> Option<String> {
            let target = if pages.contains(path) {
                page_path(path)
            } else if is_image(path) && root.join(path).is_file() {
                images.borrow_mut().insert(path.to_owned());
                format!("html/{path}")
            } else if LICENSE_FILES.contains(&path) {
                path.to_owned()
            } else {
                return None;
            };
            Some(relative_href(&here, &target))
        };
        let links = html::Links {
            source,
            local: &local,
        };
        let nav = format!(
            "<a href=\"{}\">README</a>",
            html::escape(&relative_href(&here, "html/README.html"))
        );
        let md = fs::read_to_string(root.join(source))?;
        let page = html::document(&md, &links, &nav)?;
        files.insert(here, page.into_bytes());
    }
    for image in images.into_inner() {
        files.insert(format!("html/{image}"), fs::read(root.join(&image))?);
    }
    Ok(files)
}

/// The link from the bundle file `from` to the bundle file `to` (both '/'-separated, relative
/// to the bundle folder).
pub(crate) fn relative_href(from: &str, to: &str) -> String {
    let from_dir: Vec<&str> = from.split('/').collect();
    let from_dir = &from_dir[..from_dir.len() - 1];
    let to: Vec<&str> = to.split('/').collect();
    let common = from_dir
        .iter()
        .zip(&to[..to.len() - 1])
        .take_while(|(a, b)| a == b)
        .count();
    let mut parts = vec![".."; from_dir.len() - common];
    parts.extend(&to[common..]);
    parts.join("/")
}

/// `SHA256SUMS`: `<sha256 hex>  <path>` for each file, sorted by path (`sha256sum -c`
/// format: two spaces, text mode, '/' separators).
fn sha256sums(files: &BTreeMap<String, Vec<u8>>) -> String {
    files
        .iter()
        .map(|(path, bytes)| format!("{}  {path}\n", sha256_hex(bytes)))
        .collect()
}

/// SHA-256 of `bytes`, lower-case hex.
fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The bundle's own `README.md`, for users without Rust.
fn readme(platforms: &[&str]) -> String {
    let binaries = match platforms {
        ["linux64"] => "binaries for linux64 only (no win64)".to_owned(),
        _ => format!("binaries for {}", platforms.join(" and ")),
    };
    let name = bundle_name(platforms);
    format!(
        "# {PROJECT} {VERSION}: the FMUs, prebuilt

{PROJECT} ({REPOSITORY}) is a two-link SCARA robot, its IMC position controller and a
trajectory generator as FMI 2.0 FMUs (Model Exchange and Co-Simulation in one archive), with
{binaries}. Nothing here needs Rust.

| file | what it is |
|---|---|
| `ScaraPlant.fmu` | the robot: torques `tau1`, `tau2` (N.m) in; joint angles `theta1`, `theta2` (rad), rates and tip position out |
| `ScaraController.fmu` | the IMC (or PID) position controller: measured angles in, torques out |
| `ScaraTrajectory.fmu` | reference trajectories (hold, line, circle) for the controller's external reference |
| `ScaraRobot.ssp` | plant and controller coupled (SSP 1.0) |
| `ScaraTrajectory.ssp` | the three FMUs coupled |
| `html/README.html` | the documentation, start here; each FMU's: `html/plant-fmu/README.html`, `html/controller-fmu/README.html`, `html/trajectory-fmu/README.html` |
| `README.md` | this file |
| `SHA256SUMS` | the SHA-256 of every other file |
| `LICENSE-MIT`, `LICENSE-APACHE` | the licences |

Each FMU also carries its documentation inside the archive (a zip),
`documentation/index.html`: how to connect it (which output goes to which input, the step
size of 1 ms), and every variable with its unit, start value and range.

## Use from FMPy

```
python -m pip install fmpy
```

```python
from fmpy.ssp.simulation import simulate_ssp

# The closed loop (plant and controller, the paper's 30 degree step at 0.1 s), 1 ms steps.
result = simulate_ssp(\"ScaraRobot.ssp\", stop_time=1.0, step_size=1e-3)
theta1 = result[\"plant.theta1\"][-1]
print(f\"theta1 at 1 s: {{theta1:.4f}} rad\")  # 0.5236 rad: the 30 degree step
```

A loop of your own on `fmpy.fmi2.FMU2Slave`, the parameter sets of both `.ssp` archives and
the other engines (libcosim, OMSimulator, Ecos): `html/README.html`.

## Check the files

```
sha256sum -c SHA256SUMS
```

(macOS: `shasum -a 256 -c SHA256SUMS`; Windows PowerShell: `Get-FileHash -Algorithm SHA256
ScaraPlant.fmu` and compare with its line.)

## Licence

{LICENSE}, at your option: `LICENSE-MIT`, `LICENSE-APACHE`.

Built from {REPOSITORY}/tree/v{VERSION} with `cargo xtask dist`; `{name}.zip` is this
folder as one archive.
"
    )
}

/// The files under `dir`, '/'-separated and relative to it, with their contents, sorted.
pub(crate) fn tree(dir: &Path) -> Result<BTreeMap<String, Vec<u8>>, DynError> {
    let mut files = BTreeMap::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in fs::read_dir(&d)? {
            let path = entry?.path();
            if path.is_dir() {
                dirs.push(path);
            } else {
                let rel: Vec<String> = path
                    .strip_prefix(dir)?
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                files.insert(rel.join("/"), fs::read(&path)?);
            }
        }
    }
    Ok(files)
}

/// Checks a written bundle: `SHA256SUMS` lists every other file, sorted, and `sha256sum -c`
/// (the coreutils tool, not this module's hashing) accepts it; every `href` and `src` of its
/// pages is absolute (`http:`, `https:`, `mailto:`), an `#id` of the page, or a file of the
/// bundle (and an `#id` of that page).
pub(crate) fn verify(dir: &Path) -> Result<(), DynError> {
    let files = tree(dir)?;
    verify_sums(dir, &files)?;
    verify_links(&files)
}

/// `SHA256SUMS` lists every other file of `files` (the bundle `dir`), sorted, and
/// `sha256sum -c` accepts it.
fn verify_sums(dir: &Path, files: &BTreeMap<String, Vec<u8>>) -> Result<(), DynError> {
    let sums = String::from_utf8(files.get("SHA256SUMS").ok_or("no SHA256SUMS")?.clone())?;
    let listed: Vec<&str> = sums
        .lines()
        .map(|l| l.split_once("  ").map_or("", |(_, path)| path))
        .collect();
    let expected: Vec<&str> = files
        .keys()
        .map(String::as_str)
        .filter(|p| *p != "SHA256SUMS")
        .collect();
    if listed != expected {
        return Err(
            format!("SHA256SUMS lists {listed:?}, the bundle has {expected:?} besides it").into(),
        );
    }
    let out = Command::new("sha256sum")
        .args(["--check", "--strict", "SHA256SUMS"])
        .current_dir(dir)
        .output()
        .map_err(|e| format!("cannot run sha256sum: {e}"))?;
    let ok_lines = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.ends_with(": OK"))
        .count();
    if !out.status.success() || ok_lines != expected.len() {
        return Err(format!(
            "sha256sum -c SHA256SUMS in {}: {}{}",
            dir.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    Ok(())
}

/// Every `href` and `src` of the pages of `files` is absolute, an `#id` of the page, or a
/// file of `files` (and an `#id` of that page).
fn verify_links(files: &BTreeMap<String, Vec<u8>>) -> Result<(), DynError> {
    let ids = |page: &str| -> BTreeSet<String> { attributes(page, "id").into_iter().collect() };
    let mut problems = Vec::new();
    for (path, bytes) in files.iter().filter(|(p, _)| p.ends_with(".html")) {
        let page = String::from_utf8(bytes.clone())?;
        for link in attributes(&page, "href")
            .into_iter()
            .chain(attributes(&page, "src"))
        {
            if ["http://", "https://", "mailto:"]
                .iter()
                .any(|s| link.starts_with(s))
            {
                continue;
            }
            let (target, fragment) = link.split_once('#').unwrap_or((&link, ""));
            let (target_path, target_page) = if target.is_empty() {
                (path.clone(), Some(page.clone()))
            } else {
                let Some(resolved) = html::repository_path(path, target) else {
                    problems.push(format!("{path}: `{link}` leaves the bundle"));
                    continue;
                };
                let Some(bytes) = files.get(&resolved) else {
                    problems.push(format!("{path}: `{link}` is not in the bundle"));
                    continue;
                };
                (resolved, String::from_utf8(bytes.clone()).ok())
            };
            if !fragment.is_empty() && !target_page.is_some_and(|p| ids(&p).contains(fragment)) {
                problems.push(format!(
                    "{path}: `{link}`: {target_path} has no id `{fragment}`"
                ));
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("bundle links:\n  {}", problems.join("\n  ")).into())
    }
}

/// The values of the attribute `name` (double-quoted, as pulldown-cmark and [`html`] write
/// them) in `page`, with `&amp;` and `&quot;` decoded.
pub(crate) fn attributes(page: &str, name: &str) -> Vec<String> {
    let key = format!(" {name}=\"");
    page.match_indices(&key)
        .filter_map(|(i, _)| {
            let rest = &page[i + key.len()..];
            let value = &rest[..rest.find('"')?];
            Some(value.replace("&quot;", "\"").replace("&amp;", "&"))
        })
        .collect()
}

/// Writes the bundle of the archives in `fmu_dir` and `ssp_dir` twice, into two folders under
/// `scratch` (removed after), requires the same bytes (trees and zips) and [`verify`]s it;
/// with `python` (an interpreter with FMPy), also runs the FMPy example of its README in it
/// ([`run_readme_example`]).
pub(crate) fn check_reproducible(
    fmu_dir: &Path,
    ssp_dir: &Path,
    platforms: &[&str],
    scratch: &Path,
    python: Option<&Path>,
) -> Result<(), DynError> {
    let _ = fs::remove_dir_all(scratch);
    let name = bundle_name(platforms);
    let (a, b) = (scratch.join("a").join(&name), scratch.join("b").join(&name));
    write(fmu_dir, ssp_dir, platforms, &a)?;
    write(fmu_dir, ssp_dir, platforms, &b)?;
    let (ta, tb) = (tree(&a)?, tree(&b)?);
    if ta != tb {
        let differ: Vec<&String> = ta
            .keys()
            .chain(tb.keys())
            .filter(|k| ta.get(*k) != tb.get(*k))
            .collect();
        return Err(format!("two bundles differ: {differ:?}").into());
    }
    let read = |p: &Path| -> Result<Vec<u8>, DynError> {
        let mut bytes = Vec::new();
        fs::File::open(p)?.read_to_end(&mut bytes)?;
        Ok(bytes)
    };
    if read(&zip_path(&a))? != read(&zip_path(&b))? {
        return Err("the two bundles' zips differ".into());
    }
    verify(&a)?;
    println!(
        "same bytes: two bundles of {} files; SHA256SUMS checked by sha256sum; links resolve",
        ta.len()
    );
    if let Some(python) = python {
        run_readme_example(&a, python)?;
    }
    fs::remove_dir_all(scratch)?;
    Ok(())
}

/// Runs the `python` block of the bundle's README, as written, in the bundle folder `dir`: it
/// must print θ1 at 1 s as the paper's step target, 30° = π/6 rad, to the 4 decimals shown.
pub(crate) fn run_readme_example(dir: &Path, python: &Path) -> Result<(), DynError> {
    let readme = fs::read_to_string(dir.join("README.md"))?;
    let code = python_block(&readme).ok_or("the bundle's README.md has no ```python block")?;
    let out = Command::new(python)
        .args(["-c", code])
        .current_dir(dir)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let expected = format!("theta1 at 1 s: {:.4} rad", std::f64::consts::FRAC_PI_6);
    if !out.status.success() || !stdout.contains(&expected) {
        return Err(format!(
            "the README's FMPy example printed {stdout:?}, not {expected:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    println!("the README's FMPy example prints `{expected}`");
    Ok(())
}

/// The first ```` ```python ```` block of a Markdown text, without its fences.
fn python_block(md: &str) -> Option<&str> {
    let rest = md.split_once("```python\n")?.1;
    Some(&rest[..rest.find("\n```")? + 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch folder of its own under the system's temporary folder.
    fn scratch(name: &str) -> PathBuf {
        let dir = env::temp_dir().join(format!("xtask-dist-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Stand-in archives (the bundle copies them as bytes): each `.fmu` a zip with the
    /// binaries of `platforms`, each `.ssp` a few bytes.
    fn archives(dir: &Path, platforms: &[&str]) -> (PathBuf, PathBuf) {
        let (fmu_dir, ssp_dir) = (dir.join("fmu"), dir.join("ssp"));
        fs::create_dir_all(&fmu_dir).unwrap();
        fs::create_dir_all(&ssp_dir).unwrap();
        for f in fmu::FMUS {
            let entries = platforms
                .iter()
                .map(|p| {
                    let ext = if *p == "win64" { "dll" } else { "so" };
                    (
                        format!("binaries/{p}/{}.{ext}", f.id()),
                        p.as_bytes().to_vec(),
                    )
                })
                .collect();
            let zip = fmu::archive(entries).unwrap();
            fs::write(fmu_dir.join(format!("{}.fmu", f.id())), zip).unwrap();
        }
        for s in ssp::SYSTEMS {
            fs::write(ssp_dir.join(format!("{}.ssp", s.name)), s.name).unwrap();
        }
        (fmu_dir, ssp_dir)
    }

    /// Two bundles of the same archives are the same bytes; the checksums pass `sha256sum
    /// -c`; every link of every page resolves in the bundle or is absolute; the bundle has
    /// what the README lists.
    #[test]
    fn the_bundle_is_reproducible_checked_and_complete() {
        let dir = scratch("repro");
        let (fmu_dir, ssp_dir) = archives(&dir, RELEASE_PLATFORMS);
        check_reproducible(
            &fmu_dir,
            &ssp_dir,
            RELEASE_PLATFORMS,
            &dir.join("check"),
            None,
        )
        .unwrap();

        let bundle = dir.join("out").join(bundle_name(RELEASE_PLATFORMS));
        let files = write(&fmu_dir, &ssp_dir, RELEASE_PLATFORMS, &bundle).unwrap();
        assert_eq!(
            bundle.file_name().unwrap().to_str().unwrap(),
            format!("scara-fmu-{VERSION}")
        );
        for f in fmu::FMUS {
            let name = format!("{}.fmu", f.id());
            assert_eq!(
                fs::read(bundle.join(&name)).unwrap(),
                fs::read(fmu_dir.join(&name)).unwrap()
            );
            assert!(files.contains(&page_path(&f.readme())), "{}", f.readme());
        }
        for name in [
            "ScaraRobot.ssp",
            "ScaraTrajectory.ssp",
            "README.md",
            "SHA256SUMS",
            "LICENSE-MIT",
            "LICENSE-APACHE",
            "html/README.html",
        ] {
            assert!(files.iter().any(|f| f == name), "{name}: {files:?}");
        }
        // Every docs/**/*.md has its page.
        for source in doc_sources().unwrap() {
            assert!(files.contains(&page_path(&source)), "{source}");
        }
        // The README names every top-level file of the bundle.
        let readme = fs::read_to_string(bundle.join("README.md")).unwrap();
        for file in files.iter().filter(|f| !f.contains('/')) {
            assert!(
                readme.contains(&format!("`{file}`")),
                "README.md lacks {file}"
            );
        }
        // The zip is the folder.
        let zip = fs::read(zip_path(&bundle)).unwrap();
        let mut archive = zip::ZipArchive::new(Cursor::new(zip)).unwrap();
        let name = bundle_name(RELEASE_PLATFORMS);
        assert_eq!(archive.len(), files.len());
        for file in &files {
            let mut entry = archive.by_name(&format!("{name}/{file}")).unwrap();
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).unwrap();
            assert_eq!(bytes, fs::read(bundle.join(file)).unwrap(), "{file}");
        }

        // The checks can fail: a changed file, a dangling link.
        fs::write(bundle.join("ScaraRobot.ssp"), "changed").unwrap();
        let err = verify(&bundle).unwrap_err().to_string();
        assert!(err.contains("ScaraRobot.ssp: FAILED"), "{err}");
        let files = write(&fmu_dir, &ssp_dir, RELEASE_PLATFORMS, &bundle).unwrap();
        let page = bundle.join("html/README.html");
        let mut text = fs::read_to_string(&page).unwrap();
        text.push_str("<a href=\"guide/missing.html\">x</a><a href=\"#no-such-id\">y</a>");
        fs::write(&page, text).unwrap();
        let sums = sha256sums(
            &tree(&bundle)
                .unwrap()
                .into_iter()
                .filter(|(p, _)| p != "SHA256SUMS")
                .collect(),
        );
        fs::write(bundle.join("SHA256SUMS"), sums).unwrap();
        let err = verify(&bundle).unwrap_err().to_string();
        assert!(
            err.contains("`guide/missing.html` is not in the bundle"),
            "{err}"
        );
        assert!(err.contains("has no id `no-such-id`"), "{err}");
        assert!(!files.is_empty());
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A release needs both platforms: an archive without win64 binaries is refused, unless
    /// the bundle is a linux64 one (named so).
    #[test]
    fn a_release_needs_both_platforms() {
        let dir = scratch("platforms");
        let (fmu_dir, ssp_dir) = archives(&dir, &["linux64"]);
        let err = write(&fmu_dir, &ssp_dir, RELEASE_PLATFORMS, &dir.join("out/b"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("ScaraPlant.fmu has no binaries/win64/ScaraPlant.dll"),
            "{err}"
        );
        let linux = bundle_name(&["linux64"]);
        assert_eq!(linux, format!("scara-fmu-{VERSION}-linux64"));
        write(
            &fmu_dir,
            &ssp_dir,
            &["linux64"],
            &dir.join("out").join(&linux),
        )
        .unwrap();
        let readme = fs::read_to_string(dir.join("out").join(&linux).join("README.md")).unwrap();
        assert!(readme.contains("linux64 only (no win64)"));
        let code = python_block(&readme).unwrap();
        assert!(code.starts_with("from fmpy.ssp.simulation import simulate_ssp\n"));
        assert!(code.ends_with("the 30 degree step\n"), "{code}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn relative_hrefs() {
        assert_eq!(
            relative_href("html/README.html", "html/guide/a.html"),
            "guide/a.html"
        );
        assert_eq!(
            relative_href("html/guide/a.html", "html/README.html"),
            "../README.html"
        );
        assert_eq!(
            relative_href("html/plant-fmu/README.html", "html/docs/figures/x.png"),
            "../docs/figures/x.png"
        );
        assert_eq!(
            relative_href("html/README.html", "LICENSE-MIT"),
            "../LICENSE-MIT"
        );
        assert_eq!(
            relative_href("html/guide/a.html", "html/guide/b.html"),
            "b.html"
        );
    }

    /// FIPS 180-2's example: SHA-256("abc").
    #[test]
    fn sha256_reference_value() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
