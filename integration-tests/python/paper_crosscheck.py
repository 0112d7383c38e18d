"""Cross-check of the paper reproduction with the FMPy master.

``python paper_crosscheck.py IN_DIR FMU_DIR`` reruns cases of ``scara-master paper`` (the Rust
master on the ``fmi`` crate importer, whose CSVs are in IN_DIR) with the FMPy master
``scara_sweep.fmpy_master`` (``fmpy.fmi2.FMU2Slave``, the systems read from the shipped
``.ssp`` beside FMU_DIR; cases of the tracking study with its three-FMU run
``run_with_trajectory``) on the same archives, and appends to
``IN_DIR/report.md`` the largest difference of the angles and torques between the two masters.
It fails (exit 1) if any angle differs by more than 1e-12 rad: the two masters drive the same
binaries through the same call sequence, so they must agree to rounding.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from scara_sweep import system as systems
from scara_sweep.fmpy_master import TRAJECTORY_RECORD, run_coupled, simulate, steps

#: The cases rerun with FMPy, by name; what each one is (its algorithm, stop time and
#: parameters in the order they are set) is read from ``IN_DIR/cases.json``, which
#: ``scara-master paper`` writes from the cases it ran (scara-master/src/paper.rs and
#: tracking.rs), so no parameter of a case is written here.
CASES = ("imc_tr_auto", "pid", "imc_literal", "parallel_30", "imc_m2_plus_50", "jacobi",
         "jacobi_compensated")
#: The cases of the tracking study rerun with FMPy's three-FMU run (``simulate`` on
#: ScaraTrajectory.ssp, as ``run_with_trajectory`` does it, with the case's own parameters).
TRACKING_CASES = ("track_line_imc_tr_auto", "track_line_pid", "track_circle_imc_tr_0")
TOLERANCE = 1e-12


def tracking_run(system, archives, stop: float, parameters: dict[str, float]) -> np.ndarray:
    """A case of the tracking study as ``run_with_trajectory`` runs it (Gauss-Seidel on the
    three FMUs, the controller's inputs set in Initialization Mode, the last row at the end
    of the last step), with the case's complete parameters as the Rust master set them."""
    h = 1e-3
    n = steps(0.0, stop, h)
    points = [(k * h, h) for k in range(n)] + [((n - 1) * h + h, None)]
    return simulate(system, archives, points, TRAJECTORY_RECORD, parameters,
                    init_inputs=("controller",), stop=stop).rows


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(f"usage: {argv[0]} IN_DIR FMU_DIR", file=sys.stderr)
        return 2
    in_dir, fmu_dir = Path(argv[1]), Path(argv[2])
    plant, controller = fmu_dir / "ScaraPlant.fmu", fmu_dir / "ScaraController.fmu"
    lines = [
        "",
        "## Cross-check with the FMPy master",
        "",
        "The same cases run by the FMPy master (`python/scara_sweep/fmpy_master.py`, `FMU2Slave`, "
        "Gauss-Seidel or, for the jacobi cases, Jacobi, t_k = k·h; the track_ cases with "
        "ScaraTrajectory as the third FMU, `run_with_trajectory`) on the same archives; "
        "largest differences from the Rust master's CSVs:",
        "",
        "| case | max abs Δθ (rad) | max abs Δτ (N.m) |",
        "|---|---|---|",
    ]
    worst = 0.0
    trajectory = fmu_dir / "ScaraTrajectory.fmu"
    ran = json.loads((in_dir / "cases.json").read_text(encoding="utf-8"))
    paper = {c["name"]: c for c in ran["cases"]}
    tracked = {c["name"]: c for c in ran["tracking"]}
    for case in CASES:
        if any(paper[case]["torque_offset"]):
            print(f"{case}: a torque offset, which the FMPy master does not add", file=sys.stderr)
            return 1
    runs = [(case, lambda stop, c=paper[case]: run_coupled(
                plant, controller, h=1e-3, stop=stop, parameters=dict(c["parameters"]),
                algorithm=c["algorithm"]))
            for case in CASES]
    archives = {"plant": plant, "controller": controller, "trajectory": trajectory}
    trajectory_system = systems.load(systems.TRAJECTORY, fmu_dir)
    runs += [(case, lambda stop, c=tracked[case]: tracking_run(
                 trajectory_system, archives, stop, dict(c["parameters"])))
             for case in TRACKING_CASES]
    for case, run in runs:
        rust = np.genfromtxt(in_dir / f"{case}.csv", delimiter=",", names=True)
        fmpy = run(float(rust["time"][-1]))
        if len(fmpy) != len(rust):
            print(f"{case}: {len(fmpy)} FMPy rows, {len(rust)} Rust rows", file=sys.stderr)
            return 1
        d_theta = max(float(np.max(np.abs(fmpy[c] - rust[c]))) for c in ("theta1", "theta2"))
        d_tau = max(float(np.max(np.abs(fmpy[c] - rust[c]))) for c in ("tau1", "tau2"))
        worst = max(worst, d_theta)
        lines.append(f"| {case} | {d_theta:.1e} | {d_tau:.1e} |")
    with open(in_dir / "report.md", "a", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print(f"FMPy master agrees with the Rust master to {worst:.1e} rad")
    if worst > TOLERANCE:
        print(f"the masters disagree by more than {TOLERANCE} rad", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
