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

import math
import sys
from pathlib import Path

import numpy as np

from scara_sweep.fmpy_master import run_coupled, run_with_trajectory

#: Cases rerun with FMPy: name -> parameters (as in scara-master/src/paper.rs).
CASES = {
    "imc_tr_auto": {},
    "pid": {"controller.mode": 2},
    "imc_literal": {"controller.structure": 2},
    "parallel_30": {"controller.step_theta2": math.pi / 6},
    "imc_m2_plus_50": {"plant.m2": 0.096},
    "jacobi": {"controller.master_delay": 0},
    "jacobi_compensated": {"controller.master_delay": 1},
}
#: The cases not run Gauss-Seidel: name -> algorithm (as in scara-master/src/paper.rs).
ALGORITHM = {"jacobi": "jacobi", "jacobi_compensated": "jacobi"}
#: Cases of the tracking study rerun with FMPy's three-FMU run: name -> the path and the
#: parameters besides those the run derives (trajectory.path, controller.reference, the
#: plant's start pose), as in scara-master/src/tracking.rs.
START = {"trajectory.theta1_start": 0.0, "trajectory.theta2_start": math.pi / 2}
LINE = {"trajectory.x_end": 0.162, "trajectory.y_end": 0.140, "trajectory.duration": 0.5,
        "trajectory.t_start": 0.1}
CIRCLE = {"trajectory.x_center": 0.092, "trajectory.y_center": 0.140, "trajectory.period": 1.0,
          "trajectory.turns": 1.0, "trajectory.t_start": 0.1}
TRACKING_CASES = {
    "track_line_imc_tr_auto": ("line", {**START, **LINE}),
    "track_line_pid": ("line", {**START, **LINE, "controller.mode": 2}),
    "track_circle_imc_tr_0": ("circle", {**START, **CIRCLE, "controller.Tr1": 0.0,
                                         "controller.Tr2": 0.0}),
}
TOLERANCE = 1e-12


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
    runs = [(case, lambda stop, p=parameters, c=case: run_coupled(
                plant, controller, h=1e-3, stop=stop, parameters=p,
                algorithm=ALGORITHM.get(c, "gauss-seidel")))
            for case, parameters in CASES.items()]
    runs += [(case, lambda stop, path=path, p=parameters: run_with_trajectory(
                 plant, controller, trajectory, path=path, h=1e-3, stop=stop, parameters=p))
             for case, (path, parameters) in TRACKING_CASES.items()]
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
