"""The coupled loop of the benchmarks, driven by FMPy, timed (`cargo xtask bench` runs it).

The same closed loop as `scara-bench/src/lib.rs` (`Coupled::step`): default parameters (IMC,
internal 30 deg step at 0.1 s), Gauss-Seidel at h = 1 ms over 1 s; per step the plant's
angles go to the controller, the controller's torques to the plant, then both step.

Two FMPy drivers, each timed over whole 1-s runs (instantiation and initialization are not in
the loop time):
- ``master``: this project's FMPy master (`fmpy_master.Slave`, values by name), the loop of
  `fmpy_master.run_coupled` without recording;
- ``fmpy_raw``: `fmpy.fmi2.FMU2Slave.getReal/setReal/doStep` with value-reference lists, the
  least Python work FMPy allows per step.

Prints and (with ``--out FILE``) writes ``key<TAB>ns per step`` lines: the median over runs.
Wall-clock timings of an interpreted loop; not a test.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fmpy  # noqa: E402

from scara_sweep.fmpy_master import Slave  # noqa: E402
from valgrind_fmpy import fmu_dir  # noqa: E402

H = 1e-3
STEPS = 1000


def run_master(plant_path, controller_path) -> float:
    """One 1-s run with `fmpy_master.Slave`; returns the loop's seconds."""
    with Slave(plant_path, name="plant") as plant, \
            Slave(controller_path, name="controller") as controller:
        for s in (plant, controller):
            s.setup(0.0, 1.0)
        for s in (controller, plant):
            s.initialize()
        start = time.perf_counter()
        for k in range(STEPS):
            t = k * H
            theta = plant.get(["theta1", "theta2"])
            controller.set({"theta1": theta[0], "theta2": theta[1]})
            tau = controller.get(["tau1", "tau2"])
            plant.set({"tau1": tau[0], "tau2": tau[1]})
            controller.do_step(t, H)
            plant.do_step(t, H)
        return time.perf_counter() - start


def run_raw(plant_path, controller_path) -> float:
    """One 1-s run with `FMU2Slave` and value-reference lists; returns the loop's seconds."""
    with Slave(plant_path, name="plant") as plant, \
            Slave(controller_path, name="controller") as controller:
        for s in (plant, controller):
            s.setup(0.0, 1.0)
        for s in (controller, plant):
            s.initialize()
        p, c = plant.fmu, controller.fmu
        p_theta = [plant.vr["theta1"], plant.vr["theta2"]]
        p_tau = [plant.vr["tau1"], plant.vr["tau2"]]
        c_theta = [controller.vr["theta1"], controller.vr["theta2"]]
        c_tau = [controller.vr["tau1"], controller.vr["tau2"]]
        start = time.perf_counter()
        for k in range(STEPS):
            t = k * H
            c.setReal(c_theta, p.getReal(p_theta))
            p.setReal(p_tau, c.getReal(c_tau))
            c.doStep(t, H)
            p.doStep(t, H)
        return time.perf_counter() - start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7, help="1-s runs per driver (median)")
    ap.add_argument("--out", type=Path, help="append key<TAB>ns-per-step lines here")
    args = ap.parse_args()
    d = fmu_dir()
    plant, controller = d / "ScaraPlant.fmu", d / "ScaraController.fmu"
    lines = [f"fmpy_version\t{fmpy.__version__}",
             f"python_version\t{sys.version.split()[0]}"]
    for key, run in (("master", run_master), ("fmpy_raw", run_raw)):
        run(plant, controller)  # warm-up (imports, extraction, caches)
        ns = statistics.median(run(plant, controller) for _ in range(args.runs)) / STEPS * 1e9
        lines.append(f"{key}\t{ns:.0f}")
    emit(lines, args.out)
    return 0


def emit(lines: list[str], out: Path | None) -> None:
    """Prints the ``key<TAB>value`` lines and appends them to ``out`` if given."""
    for line in lines:
        print(line)
    if out:
        with out.open("a") as f:
            f.write("".join(line + "\n" for line in lines))


if __name__ == "__main__":
    sys.exit(main())
