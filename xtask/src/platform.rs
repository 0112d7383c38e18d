//! The platforms an archive carries binaries for, and the toolchains that build them.
//!
//! FMI 2.0 archives (`target/fmu/<id>.fmu`, folders of FMI 2.0 §2.3):
//!
//! - `linux64`: the host build (`x86_64-unknown-linux-gnu`, or whatever Linux the xtask runs
//!   on: FMPy and rust-fmi also look for aarch64 Linux in `linux64`).
//! - `win64`: cross-built for `x86_64-pc-windows-gnu` (Rust's MinGW-w64 target) with Debian's
//!   `gcc-mingw-w64-x86-64` as the linker. Rust links libgcc and winpthreads statically on
//!   this target, so the DLL imports only system DLLs of Windows 10+.
//!
//! FMI 3.0 archives (`target/fmu/fmi3/<id>.fmu`, platform tuples `<arch>-<sys>` of FMI 3.0
//! §2.5.1.4), from the FMI 3.0 cdylib crates (`<folder>/fmi3`), built by their own cargo
//! invocation:
//!
//! - `x86_64-linux`: the host build (the same triple as `linux64`);
//! - `x86_64-windows`: the same MinGW-w64 cross build as `win64`;
//! - `aarch64-linux`: cross-built for `aarch64-unknown-linux-gnu` with Debian's
//!   `gcc-aarch64-linux-gnu` (`aarch64-linux-gnu-gcc`) as the linker. FMI 2.0 has no name for
//!   this platform (only `linux32`/`linux64`, `win32`/`win64`, `darwin32`/`darwin64`), so the
//!   FMI 2.0 archives do not carry it.
//!
//! `--platform` ([`Selection`]) names FMI 2.0 folders and maps onto FMI 3.0: `linux64` builds
//! `linux64` and `x86_64-linux` (the host), `win64` builds `win64` and `x86_64-windows`, `all`
//! builds all five and fails if a cross toolchain is missing and cannot be installed, the
//! default builds what the toolchains here allow, with a note on what to install for the rest.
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

/// One platform folder of `binaries/` and how to build for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Platform {
    /// The folder of `binaries/` in an archive of its FMI version: `linux64`, `win64`,
    /// `darwin64` (FMI 2.0); `x86_64-linux`, `x86_64-windows`, `aarch64-linux`, … (FMI 3.0).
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
/// Rust's 64-bit ARM Linux target (glibc).
pub(crate) const AARCH64_TRIPLE: &str = "aarch64-unknown-linux-gnu";
/// The linker (and C compiler) of [`AARCH64_TRIPLE`]: rustc's default, `cc`, is the host's.
pub(crate) const AARCH64_GCC: &str = "aarch64-linux-gnu-gcc";
/// The Debian package that provides [`AARCH64_GCC`] (and, through its dependencies, the
/// aarch64 C library in [`AARCH64_SYSROOT`]).
const AARCH64_PACKAGE: &str = "gcc-aarch64-linux-gnu";
/// Where Debian's cross packages put the aarch64 headers (`include/`) and libraries
/// (`lib/`, with the dynamic loader `ld-linux-aarch64.so.1`).
pub(crate) const AARCH64_SYSROOT: &str = "/usr/aarch64-linux-gnu";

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

    /// The FMI 3.0 platform of the Rust target `triple` (its folder the FMI 3.0 platform
    /// tuple, [`fmi3_folder`]); `None` for a target FMI 3.0 has no tuple for.
    pub(crate) fn fmi3(triple: &str) -> Option<Platform> {
        let folder = fmi3_folder(triple)?;
        let (prefix, ext) = match folder.rsplit('-').next() {
            Some("windows") => ("", "dll"),
            Some("darwin") => ("lib", "dylib"),
            _ => ("lib", "so"),
        };
        Some(Platform {
            folder,
            triple: triple.to_owned(),
            prefix,
            ext,
        })
    }

    /// The `--config` value that names this target's linker, where rustc's default is not
    /// the right one ([`AARCH64_GCC`] for a cross build to aarch64 Linux).
    pub(crate) fn linker_config(&self) -> Option<String> {
        (self.triple == AARCH64_TRIPLE && host_triple().ok().as_deref() != Some(AARCH64_TRIPLE))
            .then(|| {
                format!(
                    "target.{}.linker={}",
                    toml_string(&self.triple),
                    toml_string(AARCH64_GCC)
                )
            })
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

/// Which platforms `cargo xtask fmu` builds (`--platform`; the FMI 2.0 names, mapped onto
/// FMI 3.0 as the module comment says).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Selection {
    /// The host only: `linux64` and `x86_64-linux`.
    Host,
    /// Windows only: `win64` and `x86_64-windows`.
    Win64,
    /// Every platform: `linux64`, `win64`; `x86_64-linux`, `x86_64-windows`, `aarch64-linux`;
    /// an error when a cross toolchain is missing and cannot be installed.
    All,
    /// Every platform whose toolchain is there (or could be installed), else the host only
    /// with a one-line note on what to install. The default.
    Auto,
}

/// The platforms of one `cargo xtask fmu`: those of the FMI 2.0 archives and those of the
/// FMI 3.0 archives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Platforms {
    /// The folders of `target/fmu/<id>.fmu`.
    pub(crate) fmi2: Vec<Platform>,
    /// The folders of `target/fmu/fmi3/<id>.fmu`.
    pub(crate) fmi3: Vec<Platform>,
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

    /// The platforms to build, installing the cross toolchains when they are wanted,
    /// missing, and we are root on Debian.
    pub(crate) fn resolve(self) -> Result<Platforms, DynError> {
        let host = Platform::host()?;
        let host3 = Platform::fmi3(&host.triple)
            .ok_or_else(|| format!("FMI 3.0 has no platform tuple for {}", host.triple))?;
        if host.folder == "win64" {
            // Building on Windows: the host build is the win64 build.
            return Ok(Platforms {
                fmi2: vec![host],
                fmi3: vec![host3],
            });
        }
        if self == Selection::Host {
            if host.folder != "linux64" {
                return Err(format!(
                    "--platform linux64 needs a Linux host; this one builds {}",
                    host.folder
                )
                .into());
            }
            return Ok(Platforms {
                fmi2: vec![host],
                fmi3: vec![host3],
            });
        }
        let install = self != Selection::Auto || root_on_debian();
        let win64 = match win64_toolchain(install) {
            Ok(()) => Some(Platform::win64()),
            Err(missing) if self == Selection::Auto => {
                eprintln!(
                    "note: no win64 (x86_64-windows) binaries; for them install {missing} (then `cargo xtask fmu` builds them)"
                );
                None
            }
            Err(missing) => {
                return Err(format!("win64 needs {missing}").into());
            }
        };
        let win64_fmi3 = || Platform::fmi3(WIN64_TRIPLE).expect("x86_64-windows");
        if self == Selection::Win64 {
            // (`win64` is there: a missing toolchain was an error above.)
            let fmi3 = win64.iter().map(|_| win64_fmi3()).collect();
            return Ok(Platforms {
                fmi2: win64.into_iter().collect(),
                fmi3,
            });
        }
        // aarch64 Linux: FMI 3.0 only; the host build already when the host is one.
        let aarch64 = if host3.triple == AARCH64_TRIPLE {
            None
        } else {
            match aarch64_toolchain(install) {
                Ok(()) => Platform::fmi3(AARCH64_TRIPLE),
                Err(missing) if self == Selection::Auto => {
                    eprintln!(
                        "note: FMI 3.0 without aarch64-linux; for it install {missing} (then `cargo xtask fmu` builds it)"
                    );
                    None
                }
                Err(missing) => {
                    return Err(format!("aarch64-linux needs {missing}").into());
                }
            }
        };
        let fmi3 = std::iter::once(host3)
            .chain(win64.as_ref().map(|_| win64_fmi3()))
            .chain(aarch64)
            .collect();
        Ok(Platforms {
            fmi2: std::iter::once(host).chain(win64).collect(),
            fmi3,
        })
    }
}

/// The FMI 3.0 platform tuple (`<arch>-<sys>`, FMI 3.0 §2.5.1.4) of the Rust target
/// `triple`: `x86_64-unknown-linux-gnu` → `x86_64-linux`, `x86_64-pc-windows-gnu` →
/// `x86_64-windows`, `aarch64-unknown-linux-gnu` → `aarch64-linux`, …; `None` for an
/// architecture or system the standard names no tuple for here.
pub(crate) fn fmi3_folder(triple: &str) -> Option<&'static str> {
    let mut parts = triple.split('-');
    let arch = parts.next()?;
    let rest: Vec<&str> = parts.collect();
    let has = |s: &str| rest.contains(&s);
    let sys = if has("linux") {
        "linux"
    } else if has("windows") {
        "windows"
    } else if has("darwin") {
        "darwin"
    } else {
        return None;
    };
    Some(match (arch, sys) {
        ("x86_64", "linux") => "x86_64-linux",
        ("x86_64", "windows") => "x86_64-windows",
        ("x86_64", "darwin") => "x86_64-darwin",
        ("aarch64", "linux") => "aarch64-linux",
        ("aarch64", "windows") => "aarch64-windows",
        ("aarch64", "darwin") => "aarch64-darwin",
        ("i686", "linux") => "x86-linux",
        ("i686", "windows") => "x86-windows",
        _ => return None,
    })
}

/// `Ok` when the aarch64 Linux target's standard library and [`AARCH64_GCC`] are there,
/// installing them first when `install` and we are root on Debian; else what to install, as
/// commands.
pub(crate) fn aarch64_toolchain(install: bool) -> Result<(), String> {
    let missing = || {
        let mut m = Vec::new();
        if !target_installed(AARCH64_TRIPLE) {
            m.push(format!("`rustup target add {AARCH64_TRIPLE}`"));
        }
        if !on_path(AARCH64_GCC) {
            m.push(format!("`apt-get install {AARCH64_PACKAGE}`"));
        }
        m
    };
    let mut missing_now = missing();
    if !missing_now.is_empty() && install && root_on_debian() {
        eprintln!(
            "aarch64-linux: installing the cross toolchain ({})",
            missing_now.join(" and ")
        );
        let installed = (|| -> Result<(), DynError> {
            if !target_installed(AARCH64_TRIPLE) {
                crate::run(Command::new("rustup").args(["target", "add", AARCH64_TRIPLE]))?;
            }
            if !on_path(AARCH64_GCC) {
                apt_install(&[AARCH64_PACKAGE])?;
            }
            Ok(())
        })();
        if let Err(e) = installed {
            eprintln!("aarch64-linux: installing failed: {e}");
        }
        missing_now = missing();
    }
    if missing_now.is_empty() {
        Ok(())
    } else {
        Err(missing_now.join(" and "))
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
pub(crate) fn host_triple() -> Result<String, DynError> {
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

    /// The FMI 3.0 tuples of the targets we build, and none for a target without one.
    #[test]
    fn fmi3_platform_tuples() {
        assert_eq!(
            fmi3_folder("x86_64-unknown-linux-gnu"),
            Some("x86_64-linux")
        );
        assert_eq!(fmi3_folder(WIN64_TRIPLE), Some("x86_64-windows"));
        assert_eq!(fmi3_folder(AARCH64_TRIPLE), Some("aarch64-linux"));
        assert_eq!(fmi3_folder("aarch64-apple-darwin"), Some("aarch64-darwin"));
        assert_eq!(fmi3_folder("wasm32-unknown-unknown"), None);
        assert_eq!(fmi3_folder("riscv64gc-unknown-linux-gnu"), None);
        let arm = Platform::fmi3(AARCH64_TRIPLE).unwrap();
        assert_eq!(
            (arm.folder, arm.prefix, arm.ext),
            ("aarch64-linux", "lib", "so")
        );
        assert_eq!(
            arm.built_library(Path::new("/t"), "plant-fmu-fmi3"),
            Path::new("/t/aarch64-unknown-linux-gnu/release/libplant_fmu_fmi3.so")
        );
        let win = Platform::fmi3(WIN64_TRIPLE).unwrap();
        assert_eq!(
            (win.folder, win.prefix, win.ext),
            ("x86_64-windows", "", "dll")
        );
        // The DLL gets the same reproducibility flags as win64's, the aarch64 .so its linker.
        assert_eq!(
            win.rustflags_config(Path::new("/t")),
            Platform::win64().rustflags_config(Path::new("/t"))
        );
        assert!(win.linker_config().is_none());
        if host_triple().is_ok_and(|h| h != AARCH64_TRIPLE) {
            assert_eq!(
                arm.linker_config().as_deref(),
                Some(r#"target."aarch64-unknown-linux-gnu".linker="aarch64-linux-gnu-gcc""#)
            );
        }
    }

    /// `linux64` builds the host for both versions, never a cross target.
    #[test]
    fn the_host_selection_builds_the_host_only() {
        if !cfg!(target_os = "linux") {
            return;
        }
        let p = Selection::Host.resolve().unwrap();
        assert_eq!(p.fmi2.len(), 1);
        assert_eq!(p.fmi3.len(), 1);
        assert_eq!(p.fmi2[0].triple, p.fmi3[0].triple);
        assert_eq!(p.fmi2[0].folder, "linux64");
        assert_eq!(Some(p.fmi3[0].folder), fmi3_folder(&p.fmi2[0].triple));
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
