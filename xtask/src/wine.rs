//! The win64 binaries, run for real under Wine (a stage of `cargo xtask test`).
//!
//! 1. Wine (Debian's `wine64`, installed when missing and we are root on Debian) in a fresh
//!    prefix `target/wine/prefix`, with the `bcryptprimitives.dll` stand-in of
//!    `integration-tests/wine/bcryptprimitives.c` compiled into its `system32` (Wine 8 lacks
//!    that DLL, which Rust's standard library imports and every Windows 10+ ships).
//! 2. The raw C-ABI master `scara-abi-master` (crate `scara-abi-master/`) built twice from the
//!    same source: natively, and cross-compiled for `x86_64-pc-windows-gnu`. Each loads the
//!    binaries of its own platform from the packaged archives in `target/fmu`, runs the FMI
//!    call-sequence and bad-input checks, and the paper's IMC and PID steps coupled
//!    Gauss-Seidel at 1 ms (`imc.csv`, `pid.csv`).
//! 3. The comparisons: the native run against the `fmi`-importer master (`scara-master
//!    closed-loop`, bit for bit: the raw master makes the same calls), and the Windows run
//!    against the native one (angles to 1e-12 rad).
//! 4. FMI 3.0 (the `x86_64-windows` DLLs of `target/fmu/fmi3`): the `fmi`-importer master
//!    `scara-master` cross-built for `x86_64-pc-windows-gnu` (the tools profile; its `fmi-sys`
//!    runs bindgen for the Windows target, whose MinGW `malloc.h` includes GCC's
//!    `mm_malloc.h`: libclang is given the cross GCC's own include directory,
//!    [`mingw_gcc_include`]) runs `closed-loop --fmi-version 3`, IMC and PID, under Wine, and
//!    its angles equal the native FMI 3.0 run's (`x86_64-linux`) to 1e-12 rad.

use std::{
    fs,
    path::{Path, PathBuf},
    process::Command,
};

use crate::{
    DynError, cargo, find_or_install,
    platform::{WIN64_TRIPLE, on_path, win64_toolchain},
    pretty, project_root, run as run_cmd, scara_master, target_dir,
};

/// Debian's 64-bit Wine loader (the package `wine64` puts it here, not on `$PATH`).
const DEBIAN_WINE64: &str = "/usr/lib/wine/wine64";
/// How far the Windows trajectories may differ from the Linux ones (rad).
const TOLERANCE: &str = "1e-12";

pub(crate) fn run() -> Result<(), DynError> {
    win64_toolchain(true).map_err(|m| format!("the Wine tests need {m}"))?;
    let wine = wine()?;
    let dir = target_dir().join("wine");
    let prefix = fresh_prefix(&wine, &dir.join("prefix"))?;

    // The same master, for both platforms.
    run_cmd(cargo().args(["build", "--release", "-p", "scara-abi-master"]))?;
    run_cmd(cargo().args([
        "build",
        "--release",
        "--target",
        WIN64_TRIPLE,
        "-p",
        "scara-abi-master",
    ]))?;
    let native = target_dir().join("release/scara-abi-master");
    let windows = target_dir().join(format!("{WIN64_TRIPLE}/release/scara-abi-master.exe"));
    let fmu_dir = target_dir().join("fmu");

    let linux_out = dir.join("linux64");
    let win_out = dir.join("win64");
    let importer_out = dir.join("fmi-importer");
    for d in [&linux_out, &win_out, &importer_out] {
        let _ = fs::remove_dir_all(d);
        fs::create_dir_all(d)?;
    }

    println!("-- linux64: scara-abi-master natively");
    run_cmd(
        Command::new(&native)
            .arg("run")
            .arg("--fmu-dir")
            .arg(&fmu_dir)
            .arg("--out")
            .arg(&linux_out),
    )?;

    println!("-- win64: scara-abi-master.exe under Wine");
    let mut win = wine_command(&wine, &prefix);
    win.arg(&windows)
        .arg("run")
        .arg("--fmu-dir")
        .arg(windows_path(&fmu_dir))
        .arg("--out")
        .arg(windows_path(&win_out));
    let result = run_cmd(&mut win);
    stop_wineserver(&prefix);
    result?;

    println!("-- the fmi-importer master (scara-master closed-loop), for the same two runs");
    for (mode, file) in [("imc", "imc.csv"), ("pid", "pid.csv")] {
        run_cmd(
            scara_master()?
                .args([
                    "closed-loop",
                    "--mode",
                    mode,
                    "--step",
                    "0.001",
                    "--stop",
                    "1",
                ])
                .arg("--out")
                .arg(importer_out.join(file))
                .stdout(std::process::Stdio::null()),
        )?;
    }

    println!("-- linux64 raw master = fmi-importer master, bit for bit");
    compare(&native, &importer_out, &linux_out, "0")?;
    println!("-- win64 = linux64 (angles to {TOLERANCE} rad)");
    compare(&native, &linux_out, &win_out, TOLERANCE)?;

    fmi3(&wine, &prefix, &native, &dir)
}

/// Step 4 of the module docs: the FMI 3.0 closed loop of the `x86_64-windows` DLLs under
/// Wine against the native one.
fn fmi3(wine: &Path, prefix: &Path, native: &Path, dir: &Path) -> Result<(), DynError> {
    let fmi3_dir = target_dir().join("fmu").join(crate::fmu::FMI3_DIR);
    let archives = [
        &fmu_registry::plant::PLANT,
        &fmu_registry::controller::CONTROLLER,
    ]
    .map(|info| fmi3_dir.join(format!("{}.fmu", info.model_identifier)));
    let mut build = cargo();
    build
        .args([
            "build",
            "--profile",
            crate::TOOLS_PROFILE,
            "--target",
            WIN64_TRIPLE,
        ])
        .args(["-p", "scara-master", "--bin", "scara-master"]);
    let key = format!(
        "BINDGEN_EXTRA_CLANG_ARGS_{}",
        WIN64_TRIPLE.replace('-', "_")
    );
    if std::env::var_os(&key).is_none() {
        build.env(&key, format!("-isystem {}", mingw_gcc_include()?.display()));
    }
    run_cmd(&mut build)?;
    let exe = target_dir().join(format!(
        "{WIN64_TRIPLE}/{}/scara-master.exe",
        crate::TOOLS_PROFILE
    ));
    let (linux_out, win_out) = (
        dir.join("fmi3-x86_64-linux"),
        dir.join("fmi3-x86_64-windows"),
    );
    for d in [&linux_out, &win_out] {
        let _ = fs::remove_dir_all(d);
        fs::create_dir_all(d)?;
    }
    let args = |cmd: &mut Command, mode: &str, plant: String, controller: String, out: String| {
        cmd.args(["closed-loop", "--fmi-version", "3", "--mode", mode])
            .args(["--step", "0.001", "--stop", "1"])
            .args([
                "--plant-fmu",
                &plant,
                "--controller-fmu",
                &controller,
                "--out",
                &out,
            ])
            .stdout(std::process::Stdio::null());
    };
    let show = |p: &Path| p.display().to_string();
    println!("-- FMI 3.0 x86_64-linux: scara-master closed-loop --fmi-version 3 natively");
    for (mode, file) in [("imc", "imc.csv"), ("pid", "pid.csv")] {
        let mut cmd = scara_master()?;
        let out = show(&linux_out.join(file));
        args(&mut cmd, mode, show(&archives[0]), show(&archives[1]), out);
        run_cmd(&mut cmd)?;
    }
    println!("-- FMI 3.0 x86_64-windows: scara-master.exe closed-loop --fmi-version 3 under Wine");
    let mut result = Ok(());
    for (mode, file) in [("imc", "imc.csv"), ("pid", "pid.csv")] {
        let mut cmd = wine_command(wine, prefix);
        cmd.arg(&exe);
        let (plant, controller) = (windows_path(&archives[0]), windows_path(&archives[1]));
        args(
            &mut cmd,
            mode,
            plant,
            controller,
            windows_path(&win_out.join(file)),
        );
        result = run_cmd(&mut cmd);
        if result.is_err() {
            break;
        }
    }
    stop_wineserver(prefix);
    result?;
    println!("-- FMI 3.0 x86_64-windows = x86_64-linux (angles to {TOLERANCE} rad)");
    compare(native, &linux_out, &win_out, TOLERANCE)
}

/// The cross GCC's own include directory (`x86_64-w64-mingw32-gcc -print-file-name=include`),
/// where `mm_malloc.h` is.
fn mingw_gcc_include() -> Result<PathBuf, DynError> {
    let out = Command::new("x86_64-w64-mingw32-gcc")
        .arg("-print-file-name=include")
        .output()?;
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if out.status.success() && dir.join("mm_malloc.h").is_file() {
        Ok(dir)
    } else {
        Err(format!(
            "x86_64-w64-mingw32-gcc names no include directory with mm_malloc.h ({})",
            dir.display()
        )
        .into())
    }
}

fn compare(native: &Path, a: &Path, b: &Path, tolerance: &str) -> Result<(), DynError> {
    run_cmd(
        Command::new(native)
            .arg("compare")
            .arg(a)
            .arg(b)
            .args(["--tolerance", tolerance]),
    )
}

/// The Wine loader: Debian's `wine64`, else `wine64` or `wine` on `$PATH`; installs
/// `wine64` when none is there and we are root on Debian.
fn wine() -> Result<PathBuf, DynError> {
    let find = || -> Option<PathBuf> {
        if Path::new(DEBIAN_WINE64).is_file() {
            return Some(PathBuf::from(DEBIAN_WINE64));
        }
        ["wine64", "wine"]
            .into_iter()
            .find(|p| on_path(p))
            .map(PathBuf::from)
    };
    find_or_install(
        find,
        "Wine",
        "wine64",
        "the win64 tests need Wine: install it with `sudo apt-get install wine64` \
         (Debian/Ubuntu)",
    )
}

/// A `wine` command in `prefix`: quiet, and without the Mono and Gecko installers a new
/// prefix would otherwise offer.
fn wine_command(wine: &Path, prefix: &Path) -> Command {
    let mut cmd = Command::new(wine);
    cmd.env("WINEPREFIX", prefix)
        .env("WINEDEBUG", "-all")
        .env("WINEDLLOVERRIDES", "mscoree,mshtml=")
        .env_remove("DISPLAY");
    cmd
}

/// Deletes and recreates the Wine prefix at `prefix`, then compiles the
/// `bcryptprimitives.dll` stand-in into its `system32`.
fn fresh_prefix(wine: &Path, prefix: &Path) -> Result<PathBuf, DynError> {
    if prefix.exists() {
        stop_wineserver(prefix);
        fs::remove_dir_all(prefix)?;
    }
    fs::create_dir_all(prefix)?;
    println!("-- a fresh Wine prefix: {}", pretty(prefix));
    let booted = run_cmd(wine_command(wine, prefix).args(["wineboot", "--init"]));
    stop_wineserver(prefix);
    booted?;
    let system32 = prefix.join("drive_c/windows/system32");
    if !system32.is_dir() {
        return Err(format!("wineboot made no {}", system32.display()).into());
    }
    run_cmd(
        Command::new("x86_64-w64-mingw32-gcc")
            .args(["-O2", "-shared", "-Wl,--no-insert-timestamp", "-o"])
            .arg(system32.join("bcryptprimitives.dll"))
            .arg(project_root().join("integration-tests/wine/bcryptprimitives.c"))
            .arg("-lbcrypt"),
    )?;
    Ok(prefix.to_path_buf())
}

/// Waits for the prefix's wineserver to exit (it lingers a few seconds after the last
/// program), so that the prefix can be removed and the next stage starts clean.
fn stop_wineserver(prefix: &Path) {
    let server = ["/usr/lib/wine/wineserver64", "/usr/lib/wine/wineserver"]
        .into_iter()
        .find(|p| Path::new(p).is_file())
        .unwrap_or("wineserver");
    let _ = Command::new(server)
        .arg("-k")
        .env("WINEPREFIX", prefix)
        .status();
}

/// `path` as Wine sees it through its `Z:` drive (the Unix root in every new prefix).
fn windows_path(path: &Path) -> String {
    format!("Z:{}", path.display()).replace('/', "\\")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unix_paths_on_the_z_drive() {
        assert_eq!(
            windows_path(Path::new("/work/a b/target/fmu")),
            "Z:\\work\\a b\\target\\fmu"
        );
    }
}
