//! Each packaged FMU's `documentation/index.html`, read from the archive: it names the
//! project, its version (the archive's `version` attribute, the workspace's) and its URL (the
//! workspace's `repository`); it has the "How to connect" section with the default step size;
//! and every link on it resolves: an `id` of the page, an absolute `https:` URL (into the
//! repository: a path that exists), or a file of the archive. The "How to connect" table of
//! each FMU's README lists exactly the connections of the shipped `ScaraTrajectory.ssp` (the
//! three FMUs coupled) that touch the FMU, each with the unit both variables have in the
//! archives' `modelDescription.xml`.

use std::{
    collections::{BTreeMap, BTreeSet},
    fs,
    io::{Cursor, Read},
};

use integration_tests::archive::workspace_root;
use scara_master::archive::{FMUS, ensure_fmus, fmu_path, target_dir};

/// The entries of a zip archive: name → contents.
fn unzip(path: &std::path::Path) -> BTreeMap<String, Vec<u8>> {
    let bytes = fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut entry = zip.by_index(i).unwrap();
            let mut contents = Vec::new();
            entry.read_to_end(&mut contents).unwrap();
            (entry.name().to_owned(), contents)
        })
        .collect()
}

fn text(entries: &BTreeMap<String, Vec<u8>>, name: &str) -> String {
    String::from_utf8(entries[name].clone()).unwrap()
}

/// The values of the double-quoted attribute `name` in `html` (`&amp;` decoded).
fn attributes(html: &str, name: &str) -> Vec<String> {
    let key = format!(" {name}=\"");
    html.match_indices(&key)
        .map(|(i, _)| {
            let rest = &html[i + key.len()..];
            rest[..rest.find('"').unwrap()].replace("&amp;", "&")
        })
        .collect()
}

/// The value of the attribute `name` of the first element `element` in `xml`.
fn xml_attribute<'a>(xml: &'a str, element: &str, name: &str) -> &'a str {
    let start = xml.find(&format!("<{element} ")).unwrap();
    let tag = &xml[start..start + xml[start..].find('>').unwrap()];
    let key = format!(" {name}=\"");
    let value = &tag[tag.find(&key).unwrap() + key.len()..];
    &value[..value.find('"').unwrap()]
}

/// The `unit` of the variable `name` in a `modelDescription.xml`.
fn unit(xml: &str, name: &str) -> String {
    let start = xml
        .find(&format!("<ScalarVariable name=\"{name}\""))
        .unwrap_or_else(|| panic!("no variable {name}"));
    let var = &xml[start..start + xml[start..].find("</ScalarVariable>").unwrap()];
    xml_attribute(var, "Real", "unit").to_owned()
}

/// The workspace's `[workspace.package] repository`.
fn repository() -> String {
    let cargo = fs::read_to_string(workspace_root().join("Cargo.toml")).unwrap();
    let line = cargo
        .lines()
        .find_map(|l| l.strip_prefix("repository = \""))
        .expect("Cargo.toml declares the repository");
    line.trim_end_matches('"').to_owned()
}

#[test]
fn every_documentation_page_names_the_project_and_links_only_what_exists() {
    ensure_fmus().unwrap();
    let repo = repository();
    assert!(repo.starts_with("https://"), "{repo}");
    for fmu in FMUS {
        let id = fmu.id();
        let entries = unzip(&fmu_path(id));
        let page = text(&entries, "documentation/index.html");
        let md = text(&entries, "modelDescription.xml");
        let version = xml_attribute(&md, "fmiModelDescription", "version");
        assert_eq!(version, env!("CARGO_PKG_VERSION"), "{id}");
        assert!(
            page.contains(&format!("<a href=\"{repo}\">scara-fmu</a> {version}")),
            "{id}: no project name, version and URL"
        );
        assert!(
            page.contains("<h2 id=\"how-to-connect\">How to connect</h2>"),
            "{id}"
        );
        let section = &page[page.find("id=\"how-to-connect\"").unwrap()..];
        let section = &section[..section.find("<h2 ").unwrap_or(section.len())];
        let step = xml_attribute(&md, "DefaultExperiment", "stepSize");
        assert!(
            section.contains(&format!("{step} s")),
            "{id}: the step size {step} s is not in How to connect"
        );

        let ids: BTreeSet<String> = attributes(&page, "id").into_iter().collect();
        let tag = format!("{repo}/");
        for link in attributes(&page, "href")
            .into_iter()
            .chain(attributes(&page, "src"))
        {
            if let Some(anchor) = link.strip_prefix('#') {
                assert!(ids.contains(anchor), "{id}: `{link}` is no id of the page");
            } else if let Some(rest) = link.strip_prefix(&tag) {
                // <repository>/{blob,tree,raw}/v<version>/<path>: a path of the repository.
                let (kind, rest) = rest.split_once('/').unwrap();
                assert!(["blob", "tree", "raw"].contains(&kind), "{id}: {link}");
                let (reference, path) = rest.split_once('/').unwrap();
                assert_eq!(reference, format!("v{version}"), "{id}: {link}");
                let path = path.split(['#', '?']).next().unwrap();
                assert!(
                    workspace_root().join(path).exists(),
                    "{id}: `{link}`: no {path} in the repository"
                );
            } else if !link.starts_with("https://") {
                let target = format!("documentation/{link}");
                assert!(
                    entries.contains_key(&target),
                    "{id}: `{link}` is neither an anchor, an https URL nor in the archive"
                );
            }
        }
    }
}

#[test]
fn how_to_connect_lists_the_ssp_connections_with_their_units() {
    ensure_fmus().unwrap();
    let ssp = unzip(&target_dir().join("ssp/ScaraTrajectory.ssp"));
    let ssd = text(&ssp, "SystemStructure.ssd");
    // Component name → model identifier (`source="resources/<id>.fmu"`).
    let mut components = BTreeMap::new();
    for (i, _) in ssd.match_indices("<ssd:Component ") {
        let c = &ssd[i..];
        components.insert(
            xml_attribute(c, "ssd:Component", "name").to_owned(),
            xml_attribute(c, "ssd:Component", "source")
                .trim_start_matches("resources/")
                .trim_end_matches(".fmu")
                .to_owned(),
        );
    }
    let mut connections = BTreeSet::new();
    for (i, _) in ssd.match_indices("<ssd:Connection ") {
        let c = &ssd[i..];
        let end = |a: &str, b: &str| {
            format!(
                "{}.{}",
                components[xml_attribute(c, "ssd:Connection", a)],
                xml_attribute(c, "ssd:Connection", b)
            )
        };
        connections.insert((
            end("startElement", "startConnector"),
            end("endElement", "endConnector"),
        ));
    }
    assert_eq!(connections.len(), 7, "{connections:?}");

    let descriptions: BTreeMap<&str, String> = FMUS
        .iter()
        .map(|f| {
            (
                f.id(),
                text(&unzip(&fmu_path(f.id())), "modelDescription.xml"),
            )
        })
        .collect();
    let unit_of = |end: &str| {
        let (id, name) = end.split_once('.').unwrap();
        unit(&descriptions[id], name)
    };
    for fmu in FMUS {
        let readme = fs::read_to_string(workspace_root().join(fmu.readme())).unwrap();
        let section = readme
            .split_once("\n## How to connect\n")
            .unwrap_or_else(|| panic!("{} has no How to connect", fmu.readme()))
            .1;
        let section = section.split("\n## ").next().unwrap();
        let mut rows = BTreeSet::new();
        for line in section.lines().filter(|l| l.starts_with("| `")) {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let (from, to, unit) = (
                cells[1].trim_matches('`'),
                cells[2].trim_matches('`'),
                cells[3],
            );
            assert_eq!(unit, unit_of(from), "{}: {line}", fmu.readme());
            assert_eq!(unit, unit_of(to), "{}: {line}", fmu.readme());
            rows.insert((from.to_owned(), to.to_owned()));
        }
        let touching: BTreeSet<(String, String)> = connections
            .iter()
            .filter(|(a, b)| {
                let prefix = format!("{}.", fmu.id());
                a.starts_with(&prefix) || b.starts_with(&prefix)
            })
            .cloned()
            .collect();
        assert_eq!(rows, touching, "{}", fmu.readme());
    }
}
