//! The committed `fmu-registry/xml/*.xml` files are generated from the tables and kept fresh
//! here (rust-analyzer's `ensure_file_contents`); the tables pass `write::check`, which itself
//! catches the mistakes of docs/design/fmi2-export.md §10; the XML parses back to the tables.
//! The checker's own tests (the rejection of each mistake, units, type definitions) are
//! `model-description/tests/check.rs`, on the shared toy model `fmi2-toy`.

use std::{fs, path::Path};

use fmu_registry::GENERATION_TOOL;
use model_description::{ModelInfo, write};

// The XML read back and compared with its table, shared with model-description's tests.
#[path = "../../model-description/tests/parse_back/mod.rs"]
mod parse_back;
use parse_back::assert_parses_back;

/// Every committed XML file and the table it is rendered from.
fn xml_files() -> Vec<(&'static ModelInfo, String)> {
    fmu_registry::FMUS
        .iter()
        .map(|f| (f.info, format!("{}.xml", f.id())))
        .collect()
}

#[test]
fn committed_xml_is_fresh() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("xml");
    let stale: Vec<String> = xml_files()
        .iter()
        .filter(|(info, file)| {
            !ensure_file_contents(
                &dir.join(file),
                &write::model_description_xml(info, GENERATION_TOOL),
            )
        })
        .map(|(_, file)| format!("fmu-registry/xml/{file}"))
        .collect();
    assert!(
        stale.is_empty(),
        "{} not up to date with the FMUs' variable tables; regenerate with\n    \
         UPDATE_XML=1 cargo test -p fmu-registry --test fresh",
        stale.join(", ")
    );
}

/// True if `path` holds `contents`; otherwise rewrites it when `UPDATE_XML=1` (and then returns
/// true) or returns false.
fn ensure_file_contents(path: &Path, contents: &str) -> bool {
    if fs::read_to_string(path).is_ok_and(|old| old.replace("\r\n", "\n") == contents) {
        return true;
    }
    if std::env::var("UPDATE_XML").is_ok_and(|v| v == "1") {
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, contents).unwrap();
        eprintln!("updated {}", path.display());
        return true;
    }
    false
}

#[test]
fn tables_pass_check() {
    for (info, _) in xml_files() {
        assert_eq!(write::check(info), Ok(()));
    }
}

#[test]
fn plant_xml_parses_back_to_the_table() {
    for (info, _) in xml_files() {
        assert_parses_back(info, &write::model_description_xml(info, GENERATION_TOOL));
    }
}
