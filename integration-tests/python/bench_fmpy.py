"""The coupled loop of the benchmarks, driven by FMPy, timed (`cargo xtask bench` runs it).

The same closed loop as `scara-bench/src/lib.rs` (`Coupled::step`): default parameters (IMC,
internal 30 deg step at 0.1 s), Gauss-Seidel at h = 1 ms over 1 s; per step the connections
of ScaraRobot.ssp (read with `scara_sweep.system`) in Gauss-Seidel order: the plant's angles
to the controller, the controller's torques and their time stamp to the plant, then both step.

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

from scara_sweep import system as systems  # noqa: E402
from scara_sweep.fmpy_master import Slave, gauss_seidel_order  # noqa: E402
from valgrind_fmpy import fmu_dir  # noqa: E402

H = 1e-3
STEPS = 1000


def exchanges(system, archives) -> list[tuple[str, str, list[str], list[str]]]:
    """The loop's copies, from the system's connections in Gauss-Seidel order: for each
    component fed (controller, then plant) and each component feeding it, ``(source,
    destination, outputs, inputs)``: one get of the outputs, one set of the inputs."""
    out: list[tuple[str, str, list[str], list[str]]] = []
    for dest in gauss_seidel_order(system, archives):
        groups: dict[str, tuple[list[str], list[str]]] = {}
        for c in system.into(dest):
            outs, ins = groups.setdefault(c.source, ([], []))
            outs.append(c.output)
            ins.append(c.input)
        out += [(src, dest, outs, ins) for src, (outs, ins) in groups.items()]
    return out


def run_master(system, archives) -> float:
    """One 1-s run with `fmpy_master.Slave`; returns the loop's seconds."""
    with Slave(archives["plant"], name="plant") as plant, \
            Slave(archives["controller"], name="controller") as controller:
        slaves = {"plant": plant, "controller": controller}
        order = gauss_seidel_order(system, archives)
        copies = [(slaves[src], slaves[dest], outs, ins)
                  for src, dest, outs, ins in exchanges(system, archives)]
        for s in slaves.values():
            s.setup(0.0, 1.0)
        for name in order:
            slaves[name].initialize()
        stepped = [slaves[name] for name in order]
        start = time.perf_counter()
        for k in range(STEPS):
            t = k * H
            for src, dest, outs, ins in copies:
                dest.set(dict(zip(ins, src.get(outs))))
            for s in stepped:
                s.do_step(t, H)
        return time.perf_counter() - start


def run_raw(system, archives) -> float:
    """One 1-s run with `FMU2Slave` and value-reference lists; returns the loop's seconds."""
    with Slave(archives["plant"], name="plant") as plant, \
            Slave(archives["controller"], name="controller") as controller:
        slaves = {"plant": plant, "controller": controller}
        order = gauss_seidel_order(system, archives)
        copies = [(slaves[src].fmu, [slaves[src].vr[o] for o in outs],
                   slaves[dest].fmu, [slaves[dest].vr[i] for i in ins])
                  for src, dest, outs, ins in exchanges(system, archives)]
        for s in slaves.values():
            s.setup(0.0, 1.0)
        for name in order:
            slaves[name].initialize()
        stepped = [slaves[name].fmu for name in order]
        start = time.perf_counter()
        for k in range(STEPS):
            t = k * H
            for src, out_vrs, dest, in_vrs in copies:
                dest.setReal(in_vrs, src.getReal(out_vrs))
            for f in stepped:
                f.doStep(t, H)
        return time.perf_counter() - start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7, help="1-s runs per driver (median)")
    ap.add_argument("--out", type=Path, help="append key<TAB>ns-per-step lines here")
    args = ap.parse_args()
    d = fmu_dir()
    system = systems.load(systems.ROBOT, d)
    archives = system.archives(d)
    lines = [f"fmpy_version\t{fmpy.__version__}",
             f"python_version\t{sys.version.split()[0]}"]
    for key, run in (("master", run_master), ("fmpy_raw", run_raw)):
        run(system, archives)  # warm-up (imports, extraction, caches)
        ns = statistics.median(run(system, archives) for _ in range(args.runs)) / STEPS * 1e9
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
