//! `target/ssp/ScaraRobot.ssp` and `target/ssp/ScaraTrajectory.ssp`, written by `cargo xtask
//! fmu` after the `.fmu` archives: the call of the SSP writer of `scara-system`
//! (`scara_system::ssp`, where the systems, their checks and the writer's tests live).

use std::path::Path;

pub(crate) use scara_system::SYSTEMS;

use crate::{DynError, pretty};

/// Writes `<target>/ssp/<system>.ssp` for every system of [`SYSTEMS`] from the `.fmu`
/// archives in `fmu_dir` (one line per entry on stdout with `report`, else one line on stderr).
pub(crate) fn package(fmu_dir: &Path, target: &Path, report: bool) -> Result<(), DynError> {
    for system in SYSTEMS {
        let written = scara_system::ssp::write(system, fmu_dir, &target.join("ssp"))?;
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
