"""Throughput of the sweep: points per second on 1 and 2 Dask workers against a plain
single-process FMPy loop over the same points (``cargo xtask bench`` runs it and puts the
numbers in docs/performance.md).

``python -m scara_sweep.bench --fmu-dir DIR --out FILE.tsv [--points N] [--rounds R]``

The points: a grid of ``controller.lambda1`` × ``plant.m2`` (IMC, the paper's scenario, 1 s
at h = 1 ms, every point a whole coupled run). Three ways, each timed from its start to its
last row, ``--rounds`` times in alternation, the fastest round of each kept (a shared machine
only ever adds time):

- ``plain``: one process without Dask (a spawned subprocess: no cluster's threads in it),
  one ``simulate.Rig`` (the archives extracted once, the instances reset between points),
  ``run_point`` for every point: the sweep's own work without Dask;
- ``workers_1``, ``workers_2``: ``execute.run_sweep`` on a ``LocalCluster`` of that many
  single-threaded worker processes (``execute.local_cluster``, as a sweep starts its own),
  new in every round, started and warmed up by a small untimed sweep before the clock starts,
  closed after (one cluster at a time) (a cluster is started
  once per sweep, not per point): shipping the archives, the tasks, the journal and the
  Parquet file included, the report not.

The TSV (``key<TAB>value``): ``points``, ``cpus``, ``plain_pps``, ``workers_1_pps``,
``workers_2_pps`` (points per second), ``speedup`` (workers_2 / workers_1) and ``overhead``
(1 − workers_1 / plain: what Dask costs one worker).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

from .execute import local_cluster, run_sweep
from .simulate import Rig, run_point
from .spec import FMU_FILES, Scenario, SweepSpec, parse_grid_values


def grid(points: int) -> SweepSpec:
    """About ``points`` points: λ1 from 0.005 to 0.05 s × m2 from 0.032 to 0.128 kg, about
    √points values each (``--grid`` ranges, as a sweep's command line gives them)."""
    n_lambda = max(1, round(math.sqrt(points)))
    n_m2 = max(1, round(points / n_lambda))
    return SweepSpec(
        grid={"controller.lambda1": parse_grid_values(f"0.005:0.05:{n_lambda}", "bench"),
              "plant.m2": parse_grid_values(f"0.032:0.128:{n_m2}", "bench")},
        modes=("imc",), scenario=Scenario())


def plain(spec: SweepSpec, fmu_dir: Path) -> float:
    """Seconds for every point in this process, without Dask."""
    t0 = time.perf_counter()
    with Rig(fmu_dir / FMU_FILES["plant"], fmu_dir / FMU_FILES["controller"]) as rig:
        for task in spec.tasks():
            row = run_point(rig, task.point, task.mode, task.values,
                            spec.scenario)
            if row["status"] != "ok":
                raise RuntimeError(f"point {task.point}: {row['message']}")
    return time.perf_counter() - t0


def on_dask(spec: SweepSpec, fmu_dir: Path, client) -> float:
    """Seconds for the sweep on ``client``'s cluster (a new output directory each time)."""
    with tempfile.TemporaryDirectory() as out:
        result = run_sweep(spec, fmu_dir, out, client=client, resume=False, progress=False,
                           report=False)
    if result.failed or result.done != spec.n_tasks:
        raise RuntimeError(f"{result.done} rows, {result.failed} failed")
    return result.wall_time


def plain_in_subprocess(pool, spec: SweepSpec, fmu_dir: Path) -> float:
    """``plain`` in the worker process of ``pool`` (no Dask there, nothing else running)."""
    return pool.apply(plain, (spec, fmu_dir))


def on_new_cluster(spec: SweepSpec, fmu_dir: Path, workers: int) -> float:
    """``on_dask`` on a new ``execute.local_cluster(workers)``, after a small untimed warm-up
    sweep (imports, extraction, instances on every worker), closed afterwards: one cluster at a time, none
    idling beside the one measured or the plain loop."""
    from distributed import Client

    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.wait_for_workers(workers)
        on_dask(grid(4 * workers), fmu_dir, client)  # warm-up: every worker gets a task
        return on_dask(spec, fmu_dir, client)


def main(argv: list[str] | None = None) -> int:
    import multiprocessing

    ap = argparse.ArgumentParser(prog="python -m scara_sweep.bench", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu-dir", type=Path,
                    default=Path(os.environ.get("SCARA_FMU_DIR", "target/fmu")))
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--points", type=int, default=500)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    fmu_dir = args.fmu_dir.resolve()
    spec = grid(args.points)
    n = spec.n_tasks
    best = {"plain": float("inf"), "workers_1": float("inf"), "workers_2": float("inf")}
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        plain_in_subprocess(pool, spec, fmu_dir)  # warm-up
        for r in range(args.rounds):
            best["plain"] = min(best["plain"], plain_in_subprocess(pool, spec, fmu_dir))
            for workers in (1, 2):
                key = f"workers_{workers}"
                best[key] = min(best[key], on_new_cluster(spec, fmu_dir, workers))
            print(f"round {r + 1}/{args.rounds}: "
                  + ", ".join(f"{k} {n / v:.1f} points/s" for k, v in best.items()))
    pps = {k: n / v for k, v in best.items()}
    values = {
        "points": n,
        "cpus": os.cpu_count(),
        "plain_pps": pps["plain"],
        "workers_1_pps": pps["workers_1"],
        "workers_2_pps": pps["workers_2"],
        "speedup": pps["workers_2"] / pps["workers_1"],
        "overhead": 1.0 - pps["workers_1"] / pps["plain"],
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("".join(f"{k}\t{v}\n" for k, v in values.items()))
    print(f"wrote {args.out}: " + ", ".join(f"{k} {v:.4g}" for k, v in values.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
