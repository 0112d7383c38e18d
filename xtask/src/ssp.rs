//! `target/ssp/ScaraRobot.ssp` and `target/ssp/ScaraTrajectory.ssp` (around the FMI 2.0
//! archives) and `target/ssp/fmi3/ScaraRobot.ssp` (around the FMI 3.0 ones), written by `cargo
//! xtask fmu` after the `.fmu` archives: the calls of the SSP writer of `scara-system`
//! (`scara_system::ssp`, where the systems, their checks and the writer's tests live).

use std::path::Path;

pub(crate) use scara_system::SYSTEMS;
use scara_system::ssp::FmiVersion;

use crate::{DynError, pretty};

/// Writes `<target>/ssp/<system>.ssp` for every system of [`SYSTEMS`] from the FMI 2.0 `.fmu`
/// archives in `fmu_dir` (one line per entry on stdout with `report`, else one line on stderr).
pub(crate) fn package(fmu_dir: &Path, target: &Path, report: bool) -> Result<(), DynError> {
    package_version(FmiVersion::Fmi2, fmu_dir, target, report)
}

/// Writes `<target>/ssp/fmi3/<system>.ssp` for every system of [`FmiVersion::systems`] of FMI
/// 3.0 (ScaraRobot) from the FMI 3.0 `.fmu` archives in `fmu3_dir` (`target/fmu/fmi3`), as
/// [`package`] reports.
pub(crate) fn package_fmi3(fmu3_dir: &Path, target: &Path, report: bool) -> Result<(), DynError> {
    package_version(FmiVersion::Fmi3, fmu3_dir, target, report)
}

fn package_version(
    version: FmiVersion,
    fmu_dir: &Path,
    target: &Path,
    report: bool,
) -> Result<(), DynError> {
    let out_dir = version.dir(&target.join("ssp"));
    for system in version.systems() {
        let written = scara_system::ssp::write(system, fmu_dir, &out_dir, version)?;
        if report {
            println!("built {} ({} bytes)", pretty(&written.path), written.bytes);
            for name in written.entries {
                println!("  {name}");
            }
        } else {
            eprintln!("built {}", pretty(&written.path));
        }
    }
    Ok(())
}
