//! The aarch64-linux binaries of the FMI 3.0 archives, run for real under qemu-user (a stage
//! of `cargo xtask test`).
//!
//! 1. The cross toolchain ([`aarch64_toolchain`]: Rust's `aarch64-unknown-linux-gnu` and
//!    Debian's `gcc-aarch64-linux-gnu`, whose dependencies bring the aarch64 C library to
//!    [`AARCH64_SYSROOT`]) and Debian's `qemu-user` (`qemu-aarch64`), installed when missing
//!    and we are root on Debian.
//! 2. The `fmi`-importer master `scara-master` cross-built for aarch64 with the `tools`
//!    profile. Its `fmi-sys` runs bindgen on the FMI headers at build time: bindgen passes
//!    clang `--target=aarch64-unknown-linux-gnu` itself (from cargo's `TARGET`), and libclang's
//!    driver finds the GCC cross installation (`/usr/lib/gcc-cross/aarch64-linux-gnu`) and with
//!    it the aarch64 headers in `/usr/aarch64-linux-gnu/include`; `fmi-sys`'s C logger is
//!    compiled by the `cc` crate with `aarch64-linux-gnu-gcc`, its default for this target. So
//!    the cross build needs only the linker named ([`Platform::linker_config`]); a
//!    `BINDGEN_EXTRA_CLANG_ARGS_aarch64_unknown_linux_gnu` of the caller's is passed on.
//! 3. The FMI 3.0 closed loop (`scara-master closed-loop --fmi-version 3`, IMC and PID, h =
//!    1 ms over 1 s, Gauss-Seidel) twice on the same archives `target/fmu/fmi3`: natively on
//!    x86_64 (the `x86_64-linux` binaries) and under `qemu-aarch64 -L /usr/aarch64-linux-gnu`
//!    (the `fmi` importer of an aarch64 process loads `binaries/aarch64-linux/`).
//! 4. The comparison: the aarch64 angles equal the x86_64 ones to 1e-12 rad
//!    (`scara-abi-master compare`, as for win64 under Wine).

use std::{
    fs,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    time::Instant,
};

use crate::{
    DynError, TOOLS_PROFILE, cargo, find_or_install, fmu,
    platform::{AARCH64_SYSROOT, AARCH64_TRIPLE, Platform, aarch64_toolchain, on_path},
    pretty, run as run_cmd, scara_master, target_dir,
};

/// How far the aarch64 trajectories may differ from the x86_64 ones (rad).
const TOLERANCE: &str = "1e-12";
/// The user-mode emulator of Debian's `qemu-user` for 64-bit ARM Linux binaries.
const QEMU: &str = "qemu-aarch64";
/// The Debian package that provides [`QEMU`].
const QEMU_PACKAGE: &str = "qemu-user";
/// The runs: the controller's mode and the CSV it writes in each output directory.
const RUNS: &[(&str, &str)] = &[("imc", "imc.csv"), ("pid", "pid.csv")];

pub(crate) fn run() -> Result<(), DynError> {
    let started = Instant::now();
    aarch64_toolchain(true).map_err(|m| format!("the aarch64 tests need {m}"))?;
    let qemu = qemu()?;
    let fmi3_dir = target_dir().join("fmu").join(fmu::FMI3_DIR);
    let archives = [
        &fmu_registry::plant::PLANT,
        &fmu_registry::controller::CONTROLLER,
    ]
    .map(|info| fmi3_dir.join(format!("{}.fmu", info.model_identifier)));
    for archive in &archives {
        if !carries_aarch64(archive) {
            return Err(format!(
                "{} has no binaries/aarch64-linux/ (`cargo xtask fmu --platform all` builds it)",
                pretty(archive)
            )
            .into());
        }
    }

    // The master, for aarch64 and for the host.
    let build_started = Instant::now();
    let arm_master = cross_build_master()?;
    scara_master()?;
    let build_time = build_started.elapsed();
    run_cmd(cargo().args(["build", "--release", "-p", "scara-abi-master"]))?;
    let abi_master = target_dir().join("release/scara-abi-master");

    let dir = target_dir().join("qemu");
    let (x86_out, arm_out) = (dir.join("x86_64-linux"), dir.join("aarch64-linux"));
    for d in [&x86_out, &arm_out] {
        let _ = fs::remove_dir_all(d);
        fs::create_dir_all(d)?;
    }
    let closed_loop = |cmd: &mut Command, mode: &str, out: &Path| {
        cmd.args(["closed-loop", "--fmi-version", "3", "--mode", mode])
            .args(["--step", "0.001", "--stop", "1"])
            .arg("--plant-fmu")
            .arg(&archives[0])
            .arg("--controller-fmu")
            .arg(&archives[1])
            .arg("--out")
            .arg(out)
            .stdout(Stdio::null());
    };

    println!("-- x86_64-linux: scara-master closed-loop --fmi-version 3 natively");
    let x86_started = Instant::now();
    for (mode, file) in RUNS {
        let mut cmd = scara_master()?;
        closed_loop(&mut cmd, mode, &x86_out.join(file));
        run_cmd(&mut cmd)?;
    }
    let x86_time = x86_started.elapsed();

    println!("-- aarch64-linux: the same under {QEMU} -L {AARCH64_SYSROOT}");
    let arm_started = Instant::now();
    for (mode, file) in RUNS {
        let mut cmd = Command::new(&qemu);
        cmd.args(["-L", AARCH64_SYSROOT])
            .arg(&arm_master)
            .env("CARGO_TARGET_DIR", target_dir());
        closed_loop(&mut cmd, mode, &arm_out.join(file));
        run_cmd(&mut cmd)?;
    }
    let arm_time = arm_started.elapsed();

    println!("-- aarch64-linux = x86_64-linux (angles to {TOLERANCE} rad)");
    run_cmd(
        Command::new(&abi_master)
            .arg("compare")
            .arg(&x86_out)
            .arg(&arm_out)
            .args(["--tolerance", TOLERANCE]),
    )?;
    println!(
        "aarch64 stage: {:.0} s (the masters built in {:.0} s; the two runs {:.1} s natively, \
         {:.1} s under qemu)",
        started.elapsed().as_secs_f64(),
        build_time.as_secs_f64(),
        x86_time.as_secs_f64(),
        arm_time.as_secs_f64()
    );
    Ok(())
}

/// Whether the archive at `path` carries an `aarch64-linux` binary.
fn carries_aarch64(path: &Path) -> bool {
    fs::File::open(path).is_ok_and(|file| {
        zip::ZipArchive::new(file).is_ok_and(|zip| {
            zip.file_names()
                .any(|n| n.starts_with("binaries/aarch64-linux/"))
        })
    })
}

/// `scara-master` for [`AARCH64_TRIPLE`] with the tools profile (the module comment says what
/// the cross build needs); its path.
fn cross_build_master() -> Result<PathBuf, DynError> {
    let platform = Platform::fmi3(AARCH64_TRIPLE).ok_or("aarch64-linux")?;
    let mut build = cargo();
    build.args([
        "build",
        "--profile",
        TOOLS_PROFILE,
        "--target",
        AARCH64_TRIPLE,
    ]);
    if let Some(linker) = platform.linker_config() {
        build.args(["--config", &linker]);
    }
    build.args(["-p", "scara-master", "--bin", "scara-master"]);
    run_cmd(&mut build)?;
    Ok(target_dir()
        .join(AARCH64_TRIPLE)
        .join(TOOLS_PROFILE)
        .join("scara-master"))
}

/// `qemu-aarch64` (or Debian's `qemu-aarch64-static`) on `$PATH`; installs `qemu-user`
/// when none is there and we are root on Debian.
fn qemu() -> Result<PathBuf, DynError> {
    let find = || {
        [QEMU, "qemu-aarch64-static"]
            .into_iter()
            .find(|p| on_path(p))
            .map(PathBuf::from)
    };
    find_or_install(
        find,
        "qemu-aarch64",
        QEMU_PACKAGE,
        "the aarch64 tests need qemu-user: install it with `sudo apt-get install qemu-user` \
         (Debian/Ubuntu)",
    )
}
