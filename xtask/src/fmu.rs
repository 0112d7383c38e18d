//! `cargo xtask fmu`: check the tables, build the FMU crates in release mode and package each
//! as `target/fmu/<modelIdentifier>.fmu` (FMI 2.0, docs/design/fmi2-export.md §12) and
//! `target/fmu/fmi3/<modelIdentifier>.fmu` (FMI 3.0, docs/design/fmi3.md).
//!
//! The archive: `modelDescription.xml` rendered from `model-description` (never extracted from
//! the binary; FMI 3.0: `model_description::fmi3`), `binaries/<platform>/<modelIdentifier>.<ext>`
//! for each platform built (FMI 2.0: `linux64/*.so`, `win64/*.dll`; FMI 3.0: `x86_64-linux/*.so`,
//! `x86_64-windows/*.dll`, `aarch64-linux/*.so`: the cdylib renamed, no `lib` prefix;
//! [`crate::platform`]), `documentation/index.html` (the same page for both versions). Deflate,
//! '/' separators, no top folder, sorted entries, fixed mtime (1980-01-01 00:00) and modes:
//! the same inputs give the same bytes.
//!
//! The FMI 2.0 cdylibs (`plant-fmu`, …) and the FMI 3.0 ones (`plant-fmu-fmi3`, …) are built
//! by separate cargo invocations, so that cargo's feature unification of the FMI 3.0 build
//! cannot reach the FMI 2.0 binaries, whose bytes stay those of an FMI 2.0-only build; the
//! FMI 2.0 binaries are read before the FMI 3.0 build starts.
//! Then `target/fmu/fmus.json`, the registry for the Python tests ([`fmus_json`]), and
//! `target/ssp/ScaraRobot.ssp` (plant and controller coupled) and
//! `target/ssp/ScaraTrajectory.ssp` (the three FMUs coupled) ([`ssp`]).

use std::{fs, hash::Hasher as _, path::Path};

use model_description::{Causality, write};

use crate::{
    DynError, cargo, html,
    platform::{Platform, Selection},
    pretty, run as run_cmd, ssp, target_dir,
};

/// Every FMU the project ships: the one registry.
pub(crate) use fmu_registry::FMUS;

/// `cargo xtask fmu [--platform linux64|win64|all]`, for the platforms of `selection`. Needs
/// nothing but Rust (and, for win64, the cross toolchain): no FMU crate builds `fmi-sys`.
pub(crate) fn build_and_package(selection: Selection) -> Result<(), DynError> {
    package(selection, true)
}

/// [`build_and_package`] for commands that run the archives here (`simulate`, `paper`,
/// `sweep`, `valgrind`) and whose stdout is something else: cargo's progress and one line
/// per archive on stderr. The platforms are those of [`selection_for_a_run`]: on a fresh
/// clone only the host's (linux64), so that the first run does not wait for the win64
/// cross-build it does not use.
pub(crate) fn build_and_package_quietly() -> Result<(), DynError> {
    package(selection_for_a_run(&target_dir().join("fmu")), false)
}

/// The folder of the FMI 3.0 archives in the archives' directory: `target/fmu/fmi3`.
pub(crate) const FMI3_DIR: &str = "fmi3";

/// The platforms a run here needs: the host's (linux64, x86_64-linux) unless the archives in
/// `out_dir` already carry other binaries (win64 in an FMI 2.0 archive; x86_64-windows or
/// aarch64-linux in an FMI 3.0 one in `out_dir/fmi3`, as `cargo xtask fmu` writes them when it
/// can), which are then kept (all platforms, [`Selection::Auto`]): a run never drops a
/// platform from the archives. On a host other than Linux, [`Selection::Auto`].
fn selection_for_a_run(out_dir: &Path) -> Selection {
    let carries = |archive: &Path, host_only: &dyn Fn(&str) -> bool| {
        let Ok(file) = fs::File::open(archive) else {
            return false;
        };
        zip::ZipArchive::new(file).is_ok_and(|zip| {
            zip.file_names()
                .filter_map(|n| n.strip_prefix("binaries/"))
                .any(|n| !host_only(n))
        })
    };
    let fmi2_host = |n: &str| n.starts_with("linux64/");
    let fmi3_host = |n: &str| n.starts_with("x86_64-linux/");
    let others = FMUS.iter().any(|fmu| {
        let name = format!("{}.fmu", fmu.id());
        carries(&out_dir.join(&name), &fmi2_host)
            || carries(&out_dir.join(FMI3_DIR).join(&name), &fmi3_host)
    });
    if cfg!(target_os = "linux") && !others {
        Selection::Host
    } else {
        Selection::Auto
    }
}

fn package(selection: Selection, report: bool) -> Result<(), DynError> {
    package_into(&target_dir(), selection, report)
}

/// Builds the FMUs for the platforms of `selection` in the target directory `target` and
/// writes the archives to `target/fmu`, the SSP to `target/ssp`.
pub(crate) fn package_into(
    target: &Path,
    selection: Selection,
    report: bool,
) -> Result<(), DynError> {
    package_with_features(target, selection, &[], report)
}

/// [`package_into`] with the cargo `features` (each `<package>/<feature>`, such as
/// `fmi2-export/<feature>`) on in the FMU crates' build: only for the layer-cost
/// experiment's builds (`crate::layer_checks`), never for a shipped archive. With features,
/// only the FMI 2.0 archives are built (the experiment measures the FMI 2.0 layer).
pub(crate) fn package_with_features(
    target: &Path,
    selection: Selection,
    features: &[String],
    report: bool,
) -> Result<(), DynError> {
    check_tables()?;
    let mut platforms = selection.resolve()?;
    if !features.is_empty() {
        platforms.fmi3.clear();
    }

    let folders = |p: &[Platform]| p.iter().map(|p| p.folder).collect::<Vec<_>>().join(", ");
    eprintln!(
        "==> building the FMUs (profile release; FMI 2.0: {}; FMI 3.0: {})",
        folders(&platforms.fmi2),
        if platforms.fmi3.is_empty() {
            "none".to_owned()
        } else {
            folders(&platforms.fmi3)
        }
    );
    // FMI 2.0 first, each platform its own invocation of exactly the FMI 2.0 cdylibs, and
    // their binaries read before the FMI 3.0 invocations run.
    let packages: Vec<&str> = FMUS.iter().map(|f| f.package).collect();
    build(target, &platforms.fmi2, &packages, features)?;
    let fmi2_binaries = binaries(target, &platforms.fmi2, |f| f.package)?;
    let packages3: Vec<&str> = FMUS.iter().map(|f| f.fmi3_package).collect();
    build(target, &platforms.fmi3, &packages3, features)?;
    let fmi3_binaries = binaries(target, &platforms.fmi3, |f| f.fmi3_package)?;

    let out_dir = target.join("fmu");
    let out3 = out_dir.join(FMI3_DIR);
    eprintln!(
        "==> packing the archives into {}{} and {}",
        pretty(&out_dir),
        if platforms.fmi3.is_empty() {
            String::new()
        } else {
            format!(" (FMI 3.0: {})", pretty(&out3))
        },
        pretty(&target.join("ssp"))
    );
    fs::create_dir_all(&out_dir)?;
    for (fmu, binaries) in FMUS.iter().zip(fmi2_binaries) {
        let xml = write::model_description_xml(fmu.info, fmu_registry::GENERATION_TOOL);
        pack(fmu, xml, binaries, &out_dir, report)?;
    }
    if !platforms.fmi3.is_empty() {
        fs::create_dir_all(&out3)?;
        for (fmu, binaries) in FMUS.iter().zip(fmi3_binaries) {
            let xml = model_description::fmi3::model_description_xml(
                fmu.info,
                fmu_registry::GENERATION_TOOL,
            );
            pack(fmu, xml, binaries, &out3, report)?;
        }
    }
    let list = write_fmus_json(&out_dir)?;
    if report {
        println!("wrote {} ({} FMUs)", pretty(&list), FMUS.len());
    }
    // The coupled system as an SSP archive, around the archives just written.
    ssp::package(&out_dir, target, report)?;
    if !platforms.fmi3.is_empty() {
        ssp::package_fmi3(&out3, target, report)?; // target/ssp/fmi3/ScaraRobot.ssp
    }
    Ok(())
}

/// `cargo build --release` of `packages` for each of `platforms` (one invocation per
/// platform, with its flags and linker) into the target directory `target`.
fn build(
    target: &Path,
    platforms: &[Platform],
    packages: &[&str],
    features: &[String],
) -> Result<(), DynError> {
    for platform in platforms {
        let mut build = cargo();
        build.env("CARGO_TARGET_DIR", target);
        build.args(["build", "--release", "--target", &platform.triple]);
        build.args(["--config", &platform.rustflags_config(target)]);
        if let Some(linker) = platform.linker_config() {
            build.args(["--config", &linker]);
        }
        for package in packages {
            build.args(["-p", package]);
        }
        if !features.is_empty() {
            build.args(["--features", &features.join(",")]);
        }
        run_cmd(&mut build)?;
    }
    Ok(())
}

/// One archive entry: its name and contents.
type Entry = (String, Vec<u8>);

/// For each FMU, in registry order: its built libraries (the cdylib of `package(fmu)`) on
/// `platforms` as archive entries `binaries/<folder>/<id>.<ext>`.
fn binaries(
    target: &Path,
    platforms: &[Platform],
    package: impl Fn(&fmu_registry::Fmu) -> &'static str,
) -> Result<Vec<Vec<Entry>>, DynError> {
    FMUS.iter()
        .map(|fmu| {
            platforms
                .iter()
                .map(|platform| {
                    let lib = platform.built_library(target, package(fmu));
                    let binary = fs::read(&lib)
                        .map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
                    Ok((
                        format!("binaries/{}/{}.{}", platform.folder, fmu.id(), platform.ext),
                        binary,
                    ))
                })
                .collect()
        })
        .collect()
}

/// Writes `out_dir/<id>.fmu`: the model description `xml`, the documentation page and
/// `binaries`; with `report`, what it holds on stdout, else one line on stderr.
fn pack(
    fmu: &fmu_registry::Fmu,
    xml: String,
    binaries: Vec<Entry>,
    out_dir: &Path,
    report: bool,
) -> Result<(), DynError> {
    let id = fmu.info.model_identifier;
    let readme_name = fmu.readme();
    let readme_path = crate::project_root().join(&readme_name);
    let readme = fs::read_to_string(&readme_path).ok();
    let mut entries = vec![
        ("modelDescription.xml".to_owned(), xml.into_bytes()),
        (
            "documentation/index.html".to_owned(),
            html::page(
                fmu.info,
                readme.as_deref().map(|md| (readme_name.as_str(), md)),
            )
            .map(|page| page.into_bytes())
            .map_err(|e| format!("documentation/index.html: {e}"))?,
        ),
    ];
    entries.extend(binaries);
    let sizes: Vec<(String, usize)> = entries.iter().map(|(n, b)| (n.clone(), b.len())).collect();
    let bytes = archive(entries)?;

    // Write next to the target and rename, so a reader never sees half an archive.
    let path = out_dir.join(format!("{id}.fmu"));
    let tmp = out_dir.join(format!(".{id}.fmu.tmp"));
    fs::write(&tmp, &bytes)?;
    fs::rename(&tmp, &path)?;

    if !report {
        eprintln!("built {}", pretty(&path));
        return Ok(());
    }
    let count = |c: Causality| {
        fmu.info
            .variables
            .iter()
            .filter(|v| v.causality == c)
            .count()
    };
    println!(
        "built {} ({} bytes, fnv1a64 {:016x})",
        pretty(&path),
        bytes.len(),
        fnv1a64(&bytes)
    );
    println!(
        "  GUID {}, {} variables ({} inputs, {} outputs, {} parameters)",
        fmu.info.guid,
        fmu.info.variables.len(),
        count(Causality::Input),
        count(Causality::Output),
        count(Causality::Parameter)
    );
    if readme.is_none() {
        println!(
            "  ({} not found: documentation from the model description)",
            fmu.readme()
        );
    }
    let mut sizes = sizes;
    sizes.sort();
    for (name, size) in sizes {
        println!("  {name} ({size} bytes)");
    }
    Ok(())
}

/// The registry as JSON, for the tools that cannot link it (the Python tests,
/// `integration-tests/python/conftest.py`): each FMU's `modelIdentifier`, `guid`, `archive`
/// (the file name in the same directory), `package` (the cdylib), `folder` and `fuzzTarget`,
/// and its FMI 3.0 `fmi3Archive` (`fmi3/<id>.fmu`, relative to the same directory),
/// `fmi3Package` and `fmi3Folder`.
fn fmus_json() -> String {
    let fmus: Vec<serde_json::Value> = FMUS
        .iter()
        .map(|f| {
            serde_json::json!({
                "modelIdentifier": f.id(),
                "guid": f.info.guid,
                "archive": format!("{}.fmu", f.id()),
                "package": f.package,
                "folder": f.folder,
                "fuzzTarget": f.fuzz_target,
                "fmi3Archive": format!("{FMI3_DIR}/{}.fmu", f.id()),
                "fmi3Package": f.fmi3_package,
                "fmi3Folder": f.fmi3_folder,
            })
        })
        .collect();
    let mut text = serde_json::to_string_pretty(&serde_json::json!({ "fmus": fmus }))
        .expect("JSON of strings");
    text.push('\n');
    text
}

/// Writes [`fmus_json`] to `out_dir/fmus.json` (next to the archives; written and renamed);
/// returns its path.
fn write_fmus_json(out_dir: &Path) -> Result<std::path::PathBuf, DynError> {
    let path = out_dir.join("fmus.json");
    let tmp = out_dir.join(".fmus.json.tmp");
    fs::write(&tmp, fmus_json())?;
    fs::rename(&tmp, &path)?;
    Ok(path)
}

/// Runs `model_description::write::check` (FMI 2.0) and `model_description::fmi3::check`
/// (FMI 3.0) on every table; all problems are reported at once.
fn check_tables() -> Result<(), DynError> {
    let errors: Vec<String> = FMUS
        .iter()
        .flat_map(|fmu| {
            [
                write::check(fmu.info),
                model_description::fmi3::check(fmu.info),
            ]
        })
        .filter_map(Result::err)
        .flatten()
        .collect();
    if errors.is_empty() {
        return Ok(());
    }
    for e in &errors {
        eprintln!("  {e}");
    }
    Err(format!(
        "{} problem(s) in the model-description tables",
        errors.len()
    )
    .into())
}

/// A reproducible zip of `entries` (name, contents): sorted by name, deflated, with a fixed
/// time, system and mode.
pub(crate) fn archive(entries: Vec<(String, Vec<u8>)>) -> Result<Vec<u8>, DynError> {
    Ok(scara_system::ssp::reproducible_zip(entries)?)
}

/// 64-bit FNV-1a (`fnv::FnvHasher`), printed so that two builds can be compared at a glance.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hasher = fnv::FnvHasher::default();
    hasher.write(bytes);
    hasher.finish()
}

#[cfg(test)]
mod tests {
    use std::io::{Cursor, Read};

    use zip::{CompressionMethod, DateTime};

    use super::*;

    /// The entry names in central-directory order.
    fn entry_names(zip: &[u8]) -> Vec<String> {
        let mut archive = zip::ZipArchive::new(Cursor::new(zip)).unwrap();
        (0..archive.len())
            .map(|i| archive.by_index(i).unwrap().name().to_owned())
            .collect()
    }

    fn entries() -> Vec<(String, Vec<u8>)> {
        [
            ("modelDescription.xml", "<x/>"),
            ("documentation/index.html", "<p>"),
            ("binaries/linux64/A.so", "elf"),
        ]
        .into_iter()
        .map(|(n, c)| (n.to_owned(), c.as_bytes().to_vec()))
        .collect()
    }

    #[test]
    fn archive_is_sorted_and_reproducible() {
        let zip = archive(entries()).unwrap();
        assert_eq!(
            entry_names(&zip),
            [
                "binaries/linux64/A.so",
                "documentation/index.html",
                "modelDescription.xml"
            ]
        );
        let mut reversed = entries();
        reversed.reverse();
        assert_eq!(archive(reversed).unwrap(), zip);

        let mut archive = zip::ZipArchive::new(Cursor::new(&zip)).unwrap();
        let mut file = archive.by_name("modelDescription.xml").unwrap();
        assert_eq!(file.compression(), CompressionMethod::Deflated);
        assert_eq!(file.last_modified(), Some(DateTime::default()));
        assert_eq!(file.unix_mode().map(|m| m & 0o777), Some(0o644));
        let mut text = String::new();
        file.read_to_string(&mut text).unwrap();
        assert_eq!(text, "<x/>");
    }

    #[test]
    fn archive_rejects_bad_names() {
        for bad in ["binaries\\win64\\A.dll", "/abs", "./rel"] {
            assert!(
                archive(vec![(bad.to_owned(), Vec::new())]).is_err(),
                "{bad}"
            );
        }
    }

    /// `fmus.json` lists every registry FMU, in order, with the fields the Python tests read.
    #[test]
    fn fmus_json_lists_the_registry() {
        let v: serde_json::Value = serde_json::from_str(&fmus_json()).unwrap();
        let list = v["fmus"].as_array().unwrap();
        assert_eq!(list.len(), FMUS.len());
        for (entry, fmu) in list.iter().zip(FMUS) {
            assert_eq!(entry["modelIdentifier"], fmu.id());
            assert_eq!(entry["guid"], fmu.info.guid);
            assert_eq!(entry["archive"], format!("{}.fmu", fmu.id()));
            assert_eq!(entry["package"], fmu.package);
            assert_eq!(entry["folder"], fmu.folder);
            assert_eq!(entry["fuzzTarget"], fmu.fuzz_target);
            assert_eq!(entry["fmi3Archive"], format!("fmi3/{}.fmu", fmu.id()));
            assert_eq!(entry["fmi3Package"], format!("{}-fmi3", fmu.package));
            assert_eq!(entry["fmi3Folder"], format!("{}/fmi3", fmu.folder));
        }
    }

    /// A run builds linux64 only, unless the archives there carry win64 binaries already
    /// (then it rebuilds every platform, so that none is dropped from them).
    #[test]
    fn a_run_keeps_the_platforms_of_the_archives() {
        if !cfg!(target_os = "linux") {
            return;
        }
        let dir = std::env::temp_dir().join(format!("xtask-selection-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        assert_eq!(selection_for_a_run(&dir), Selection::Host, "no archives");
        let id = FMUS[0].id();
        let with = |binary: &str| {
            let zip = archive(vec![(binary.to_owned(), b"bin".to_vec())]).unwrap();
            fs::write(dir.join(format!("{id}.fmu")), zip).unwrap();
            selection_for_a_run(&dir)
        };
        assert_eq!(with(&format!("binaries/linux64/{id}.so")), Selection::Host);
        assert_eq!(with(&format!("binaries/win64/{id}.dll")), Selection::Auto);
        // The FMI 3.0 archives count too: only x86_64-linux there is the host's.
        with(&format!("binaries/linux64/{id}.so"));
        fs::create_dir_all(dir.join(FMI3_DIR)).unwrap();
        let with3 = |binary: &str| {
            let zip = archive(vec![(binary.to_owned(), b"bin".to_vec())]).unwrap();
            fs::write(dir.join(FMI3_DIR).join(format!("{id}.fmu")), zip).unwrap();
            selection_for_a_run(&dir)
        };
        assert_eq!(
            with3(&format!("binaries/x86_64-linux/{id}.so")),
            Selection::Host
        );
        assert_eq!(
            with3(&format!("binaries/aarch64-linux/{id}.so")),
            Selection::Auto
        );
        assert_eq!(
            with3(&format!("binaries/x86_64-windows/{id}.dll")),
            Selection::Auto
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
