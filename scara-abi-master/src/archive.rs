//! Opening an `.fmu` archive as an importer does (FMI 2.0.4 §2.3): check its
//! `modelDescription.xml` against the expected GUID and extract the platform's binary
//! `binaries/<platform>/<modelIdentifier>.<ext>` into a fresh temporary directory.

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use model_description::ModelInfo;

/// The binary folder and file extension of this platform (FMI 2.0.4 §2.3): `win64`/`dll` on
/// Windows, `linux64`/`so` elsewhere.
pub(crate) const fn platform() -> (&'static str, &'static str) {
    if cfg!(windows) {
        ("win64", "dll")
    } else {
        ("linux64", "so")
    }
}

/// The file name cargo gives a cdylib crate's library on this platform (`--binary-dir`).
pub(crate) fn cargo_library_name(crate_name: &str) -> String {
    if cfg!(windows) {
        format!("{crate_name}.dll")
    } else {
        format!("lib{crate_name}.so")
    }
}

/// An archive unpacked for loading: the temporary directory (deleted on drop) with the
/// model description, the binary and an empty `resources/` directory.
#[derive(Debug)]
pub(crate) struct Unpacked {
    /// Where the binary came from: the archive entry or the `--binary-dir` file, as a phrase.
    pub(crate) binary_source: String,
    pub(crate) binary: PathBuf,
    pub(crate) dir: tempfile::TempDir,
}

impl Unpacked {
    /// The `resources` directory of the unpacked archive (the `fmuResourceLocation`).
    pub(crate) fn resources(&self) -> PathBuf {
        self.dir.path().join("resources")
    }
}

fn read_entry(
    zip: &mut zip::ZipArchive<File>,
    archive: &Path,
    name: &str,
) -> Result<Vec<u8>, String> {
    let mut entry = zip
        .by_name(name)
        .map_err(|e| format!("{}: no entry {name}: {e}", archive.display()))?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: cannot read {name}: {e}", archive.display()))?;
    Ok(bytes)
}

/// Opens `archive`, checks that its `modelDescription.xml` declares `info`'s GUID and model
/// identifier, and extracts `binaries/<platform>/<modelIdentifier>.<ext>` (or copies
/// `binary_override`) into a new directory under [`std::env::temp_dir`] whose name contains a
/// space and a non-ASCII character (`scara abi é …`), as a user's profile path may.
pub(crate) fn unpack(
    archive: &Path,
    info: &ModelInfo,
    binary_override: Option<&Path>,
) -> Result<Unpacked, String> {
    let file =
        File::open(archive).map_err(|e| format!("cannot open {}: {e}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive: {e}", archive.display()))?;
    let xml = read_entry(&mut zip, archive, "modelDescription.xml")?;
    let text = String::from_utf8_lossy(&xml);
    for (attribute, value) in [
        ("guid", info.guid),
        ("modelIdentifier", info.model_identifier),
    ] {
        if !text.contains(&format!("{attribute}=\"{value}\"")) {
            return Err(format!(
                "{}: modelDescription.xml does not declare {attribute}=\"{value}\"",
                archive.display()
            ));
        }
    }
    let dir = tempfile::Builder::new()
        .prefix(&format!("scara abi é {} ", info.model_identifier))
        .tempdir_in(std::env::temp_dir())
        .map_err(|e| format!("cannot create a temporary directory: {e}"))?;
    let (folder, ext) = platform();
    let entry = format!("binaries/{folder}/{}.{ext}", info.model_identifier);
    let (bytes, binary_source) = match binary_override {
        None => (
            read_entry(&mut zip, archive, &entry)?,
            format!("extracted from {}!/{entry}", archive.display()),
        ),
        Some(path) => (
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?,
            format!(
                "copied from {} (--binary-dir; model description from {})",
                path.display(),
                archive.display()
            ),
        ),
    };
    // Native separators: `rel` is a '/'-separated archive path.
    let write = |rel: &str, bytes: &[u8]| -> Result<PathBuf, String> {
        let path = rel
            .split('/')
            .fold(dir.path().to_path_buf(), |p, c| p.join(c));
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        }
        std::fs::write(&path, bytes)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(path)
    };
    write("modelDescription.xml", &xml)?;
    let binary = write(&entry, &bytes)?;
    let resources = dir.path().join("resources");
    std::fs::create_dir_all(&resources)
        .map_err(|e| format!("cannot create {}: {e}", resources.display()))?;
    Ok(Unpacked {
        binary_source,
        binary,
        dir,
    })
}
