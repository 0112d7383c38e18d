//! The platforms an archive carries binaries for, and the toolchains that build them.
//!
//! - `linux64`: the host build (`x86_64-unknown-linux-gnu`, or whatever Linux the xtask runs
//!   on: FMPy and rust-fmi also look for aarch64 Linux in `linux64`).
//! - `win64`: cross-built for `x86_64-pc-windows-gnu` (Rust's MinGW-w64 target) with Debian's
//!   `gcc-mingw-w64-x86-64` as the linker. Rust links libgcc and winpthreads statically on
//!   this target, so the DLL imports only system DLLs of Windows 10+.
//!
//! Each platform is built with an explicit `--target`, so that the flags below apply to the
//! FMU crates and their dependencies but not to build scripts, and the rest of the workspace
//! (`target/release`) is not rebuilt. The flags make the binaries independent of where the
//! project, the cargo home and the target directory are (`--remap-path-prefix` of the paths
//! rustc embeds in panic locations) and, for PE, of the build time (`--no-insert-timestamp`:
//! the COFF header's `TimeDateStamp` is 0); the DLL is stripped of its COFF symbol table.

use std::{
    env,
    path::{Path, PathBuf},
    process::Command,
};

use crate::{DynError, apt_install, project_root, root_on_debian};

/// One platform folder of `binaries/` (FMI 2.0 §2.3) and how to build for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Platform {
    /// `linux64`, `win64`, `darwin64`.
    pub(crate) folder: &'static str,
    /// The Rust target triple.
    pub(crate) triple: String,
    /// The shared library's file name prefix and extension.
    pub(crate) prefix: &'static str,
    pub(crate) ext: &'static str,
}

/// Rust's MinGW-w64 target.
pub(crate) const WIN64_TRIPLE: &str = "x86_64-pc-windows-gnu";
/// The linker of [`WIN64_TRIPLE`] (rustc's default for it).
const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";
/// The Debian package that provides [`MINGW_GCC`].
const MINGW_PACKAGE: &str = "gcc-mingw-w64-x86-64";

impl Platform {
    /// The host: `linux64` on Linux, `darwin64` on macOS (the triple from `rustc -vV`).
    pub(crate) fn host() -> Result<Platform, DynError> {
        let (folder, prefix, ext) = if cfg!(target_os = "windows") {
            ("win64", "", "dll")
        } else if cfg!(target_os = "macos") {
            ("darwin64", "lib", "dylib")
        } else {
            ("linux64", "lib", "so")
        };
        Ok(Platform {
            folder,
            triple: host_triple()?,
            prefix,
            ext,
        })
    }

    /// 64-bit Windows, cross-built with MinGW-w64.
    pub(crate) fn win64() -> Platform {
        Platform {
            folder: "win64",
            triple: WIN64_TRIPLE.to_owned(),
            prefix: "",
            ext: "dll",
        }
    }

    /// The library cargo builds for `crate_name` on this platform in the target directory
    /// `target`.
    pub(crate) fn built_library(&self, target: &Path, crate_name: &str) -> PathBuf {
        target.join(&self.triple).join("release").join(format!(
            "{}{}.{}",
            self.prefix,
            crate_name.replace('-', "_"),
            self.ext
        ))
    }

    /// The `--config` value that sets this target's rustflags for a build into the target
    /// directory `target` (see the module comment).
    pub(crate) fn rustflags_config(&self, target: &Path) -> String {
        let home = cargo_home();
        let mut flags = vec![
            // Later remappings win where several match: the most specific comes last.
            format!("--remap-path-prefix={}=/cargo", home.display()),
            format!(
                "--remap-path-prefix={}=/scara-fmu",
                project_root().display()
            ),
            format!("--remap-path-prefix={}=/target", target.display()),
        ];
        if self.triple == WIN64_TRIPLE {
            flags.push("-Clink-arg=-Wl,--no-insert-timestamp".to_owned());
            // The COFF symbol table (a quarter of the file; Windows debuggers do not read it). The
            // `.so` keeps its symbols for valgrind and callgrind.
            flags.push("-Cstrip=symbols".to_owned());
        }
        let quoted: Vec<String> = flags.iter().map(|f| toml_string(f)).collect();
        format!(
            "target.{}.rustflags=[{}]",
            toml_string(&self.triple),
            quoted.join(", ")
        )
    }
}

/// Which platforms `cargo xtask fmu` builds (`--platform`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Selection {
    /// `linux64` (the host) only.
    Host,
    /// `win64` only.
    Win64,
    /// Both; an error when the Windows toolchain is missing and cannot be installed.
    All,
    /// Both when the Windows toolchain is there (or could be installed), else the host only
    /// with a one-line note on what to install. The default.
    Auto,
}

impl Selection {
    /// `linux64`, `win64` or `all`.
    pub(crate) fn parse(s: &str) -> Result<Selection, DynError> {
        match s {
            "linux64" => Ok(Selection::Host),
            "win64" => Ok(Selection::Win64),
            "all" => Ok(Selection::All),
            other => Err(format!("--platform `{other}`: expected linux64, win64 or all").into()),
        }
    }

    /// The platforms to build, installing the Windows toolchain when it is wanted, missing,
    /// and we are root on Debian.
    pub(crate) fn resolve(self) -> Result<Vec<Platform>, DynError> {
        let host = Platform::host()?;
        if host.folder == "win64" {
            // Building on Windows: the host build is the win64 build.
            return Ok(vec![host]);
        }
        if self == Selection::Host {
            if host.folder != "linux64" {
                return Err(format!(
                    "--platform linux64 needs a Linux host; this one builds {}",
                    host.folder
                )
                .into());
            }
            return Ok(vec![host]);
        }
        let win64 = match win64_toolchain(self != Selection::Auto || root_on_debian()) {
            Ok(()) => Some(Platform::win64()),
            Err(missing) if self == Selection::Auto => {
                eprintln!(
                    "note: building linux64 only; for win64 install {missing} (then `cargo xtask fmu` builds both)"
                );
                None
            }
            Err(missing) => {
                return Err(format!("win64 needs {missing}").into());
            }
        };
        Ok(match self {
            Selection::Win64 => win64.into_iter().collect(),
            _ => std::iter::once(host).chain(win64).collect(),
        })
    }
}

/// `Ok` when the Windows target's standard library and the MinGW linker are there, installing
/// them first when `install` and we are root on Debian; else what to install, as commands.
pub(crate) fn win64_toolchain(install: bool) -> Result<(), String> {
    let mut missing = missing_win64();
    if !missing.is_empty() && install && root_on_debian() {
        eprintln!(
            "win64: installing the Windows toolchain ({})",
            missing_text(&missing)
        );
        let installed = (|| -> Result<(), DynError> {
            if missing.contains(&Missing::Target) {
                crate::run(Command::new("rustup").args(["target", "add", WIN64_TRIPLE]))?;
            }
            if missing.contains(&Missing::Linker) {
                apt_install(&[MINGW_PACKAGE])?;
            }
            Ok(())
        })();
        if let Err(e) = installed {
            eprintln!("win64: installing failed: {e}");
        }
        missing = missing_win64();
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(missing_text(&missing))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Missing {
    Target,
    Linker,
}

fn missing_win64() -> Vec<Missing> {
    let mut missing = Vec::new();
    if !target_installed(WIN64_TRIPLE) {
        missing.push(Missing::Target);
    }
    if !on_path(MINGW_GCC) {
        missing.push(Missing::Linker);
    }
    missing
}

fn missing_text(missing: &[Missing]) -> String {
    missing
        .iter()
        .map(|m| match m {
            Missing::Target => format!("`rustup target add {WIN64_TRIPLE}`"),
            Missing::Linker => format!("`apt-get install {MINGW_PACKAGE}`"),
        })
        .collect::<Vec<_>>()
        .join(" and ")
}

/// Whether the toolchain running us has the standard library of `triple`.
fn target_installed(triple: &str) -> bool {
    let Ok(out) = Command::new(rustc()).args(["--print", "sysroot"]).output() else {
        return false;
    };
    let sysroot = String::from_utf8_lossy(&out.stdout).trim().to_owned();
    Path::new(&sysroot)
        .join("lib/rustlib")
        .join(triple)
        .join("lib")
        .is_dir()
}

/// Whether `program` is an executable file in a `$PATH` directory.
pub(crate) fn on_path(program: &str) -> bool {
    env::var_os("PATH")
        .is_some_and(|path| env::split_paths(&path).any(|d| d.join(program).is_file()))
}

fn rustc() -> std::ffi::OsString {
    env::var_os("RUSTC").unwrap_or_else(|| "rustc".into())
}

/// The host triple, from `rustc -vV`.
fn host_triple() -> Result<String, DynError> {
    let out = Command::new(rustc())
        .arg("-vV")
        .output()
        .map_err(|e| format!("cannot run rustc -vV: {e}"))?;
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .map(str::to_owned)
        .ok_or_else(|| "rustc -vV printed no host triple".into())
}

/// `$CARGO_HOME`, else `~/.cargo`.
fn cargo_home() -> PathBuf {
    env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| env::var_os("HOME").map(|h| Path::new(&h).join(".cargo")))
        .unwrap_or_else(|| PathBuf::from(".cargo"))
}

/// `s` as a TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_names() {
        assert_eq!(Selection::parse("linux64").unwrap(), Selection::Host);
        assert_eq!(Selection::parse("win64").unwrap(), Selection::Win64);
        assert_eq!(Selection::parse("all").unwrap(), Selection::All);
        let err = Selection::parse("darwin64").unwrap_err().to_string();
        assert!(err.contains("linux64, win64 or all"), "{err}");
    }

    #[test]
    fn toml_strings_are_escaped() {
        assert_eq!(toml_string(r#"C:\a "b""#), r#""C:\\a \"b\"""#);
        assert_eq!(toml_string("a\tb"), r#""a\u0009b""#);
    }

    #[test]
    fn win64_library_name() {
        let lib = Platform::win64().built_library(Path::new("/t"), "plant-fmu");
        assert_eq!(
            lib,
            Path::new("/t/x86_64-pc-windows-gnu/release/plant_fmu.dll")
        );
    }
}
