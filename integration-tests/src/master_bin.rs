//! The `scara-master` executable for the tests that run the master as a process.
//!
//! The binary belongs to the package `scara-master`, so cargo does not hand this package its
//! path (`CARGO_BIN_EXE_*` exists only for a package's own binaries): [`scara_master_bin`]
//! builds it once per process with `$CARGO build -p scara-master --bin scara-master`, in the
//! profile the test itself was built in, and takes the path from cargo's JSON messages. When
//! it is up to date that is a no-op of a fraction of a second.

use std::{
    env,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    sync::OnceLock,
};

use crate::archive::workspace_root;

/// The path of the freshly built `scara-master` executable. Panics (failing the test) if it
/// cannot be built.
pub fn scara_master_bin() -> &'static Path {
    static BIN: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    match BIN.get_or_init(build) {
        Ok(path) => path,
        Err(e) => panic!("{e}"),
    }
}

/// The cargo profile of the running executable: `target/<profile dir>/deps/<test>-<hash>`,
/// where the directory of the `dev` and `test` profiles is `debug`. `dev` if it is elsewhere.
fn profile() -> String {
    let exe = env::current_exe().ok();
    let dir = exe
        .as_deref()
        .and_then(Path::parent)
        .filter(|deps| deps.file_name().is_some_and(|n| n == "deps"))
        .and_then(Path::parent)
        .and_then(Path::file_name)
        .and_then(|n| n.to_str());
    match dir {
        None | Some("debug") => "dev".to_owned(),
        Some(name) => name.to_owned(),
    }
}

fn build() -> Result<PathBuf, String> {
    let cargo = env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let root = workspace_root();
    let mut cmd = Command::new(&cargo);
    cmd.args(["build", "-q", "--message-format=json-render-diagnostics"])
        .args(["--profile", &profile()])
        .args(["-p", "scara-master", "--bin", "scara-master"])
        .current_dir(&root)
        .stderr(Stdio::inherit());
    // A relative target directory means the same as for the master (relative to the
    // workspace root), whatever directory the test runs in.
    if let Some(dir) = env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        cmd.env("CARGO_TARGET_DIR", root.join(dir));
    }
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run `{} build`: {e}", Path::new(&cargo).display()))?;
    if !out.status.success() {
        return Err(format!(
            "`cargo build -p scara-master --bin scara-master` failed ({})",
            out.status
        ));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(executable)
        .next_back()
        .ok_or_else(|| "cargo built no `scara-master` executable".to_owned())
}

/// The `"executable"` of a cargo `compiler-artifact` message, if it is a path (it is `null`
/// for libraries and build scripts).
fn executable(message: &str) -> Option<PathBuf> {
    let start = message.find(r#""executable":""#)? + r#""executable":""#.len();
    let mut path = String::new();
    let mut chars = message[start..].chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => return Some(PathBuf::from(path)),
            '\\' => match chars.next()? {
                'n' => path.push('\n'),
                't' => path.push('\t'),
                c => path.push(c),
            },
            c => path.push(c),
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn executable_is_read_from_the_artifact_message() {
        let bin = r#"{"reason":"compiler-artifact","target":{"kind":["bin"],"name":"scara-master"},"filenames":["/w/t/debug/scara-master"],"executable":"/w/t/debug/scara-master","fresh":true}"#;
        assert_eq!(
            executable(bin),
            Some(PathBuf::from("/w/t/debug/scara-master"))
        );
        let lib = r#"{"reason":"compiler-artifact","executable":null,"fresh":true}"#;
        assert_eq!(executable(lib), None);
        let escaped = r#"{"executable":"/a \"b\"\\c","fresh":true}"#;
        assert_eq!(executable(escaped), Some(PathBuf::from(r#"/a "b"\c"#)));
    }
}
