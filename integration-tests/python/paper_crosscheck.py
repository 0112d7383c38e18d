"""Cross-check of the paper reproduction with the FMPy master.

``python paper_crosscheck.py IN_DIR FMU_DIR`` reruns cases of ``scara-master paper`` (the Rust
master on the ``fmi`` crate importer, whose CSVs are in IN_DIR) with the FMPy master of
``master.py`` (``fmpy.fmi2.FMU2Slave``) on the same archives, and appends to
``IN_DIR/report.md`` the largest difference of the angles and torques between the two masters.
It fails (exit 1) if any angle differs by more than 1e-12 rad: the two masters drive the same
binaries through the same call sequence, so they must agree to rounding.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from master import run_coupled

#: Cases rerun with FMPy: name -> parameters (as in scara-master/src/paper.rs).
CASES = {
    "imc_tr_auto": {},
    "pid": {"controller.mode": 2},
    "imc_literal": {"controller.structure": 2},
    "parallel_30": {"controller.step_theta2": math.pi / 6},
    "imc_m2_plus_50": {"plant.m2": 0.096},
    "jacobi": {},
    "jacobi_compensated": {"controller.master_delay": 1},
}
#: The cases not run Gauss-Seidel: name -> algorithm (as in scara-master/src/paper.rs).
ALGORITHM = {"jacobi": "jacobi", "jacobi_compensated": "jacobi"}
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
        "The same cases run by the FMPy master (`integration-tests/python/master.py`, `FMU2Slave`, "
        "Gauss-Seidel or, for the jacobi cases, Jacobi, t_k = k·h) on the same archives; "
        "largest differences from the Rust master's CSVs:",
        "",
        "| case | max abs Δθ (rad) | max abs Δτ (N.m) |",
        "|---|---|---|",
    ]
    worst = 0.0
    for case, parameters in CASES.items():
        rust = np.genfromtxt(in_dir / f"{case}.csv", delimiter=",", names=True)
        fmpy = run_coupled(plant, controller, h=1e-3, stop=float(rust["time"][-1]),
                           parameters=parameters,
                           algorithm=ALGORITHM.get(case, "gauss-seidel"))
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
