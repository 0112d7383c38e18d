"""Throughput of the sweep engines (``cargo xtask bench`` runs it and puts the numbers in
docs/performance.md, "Parameter sweeps on Dask").

``python -m scara_sweep.bench --fmu-dir DIR --out FILE.tsv [--points N] [--native-points N]
[--rounds R] [--master PATH] [--study N --study-out DIR]``

The points: a grid of ``controller.lambda1`` × ``plant.m2`` (IMC, the paper's scenario, 1 s
at h = 1 ms, every point a whole coupled run). In ``--rounds`` alternating rounds, each
timed from its start to its last row, the fastest round of each kept (a shared machine only
ever adds time):

- ``master``: the baseline of the native engine, the Rust master's own single-thread batch
  rate: one ``scara-master batch`` process fed the ``--native-points`` request lines from
  a file (no Python between the points), its answers written to a file;
- ``native_1``, ``native_2``: ``execute.run_sweep`` with the native engine over the same
  points on a new ``LocalCluster`` of 1 and 2 single-threaded worker processes in each
  round (``execute.local_cluster``, as a sweep starts its own), started and warmed up by a
  small untimed sweep before the clock starts (the binary and the archives shipped, the
  probe, the journal, its read-back and the Parquet file included, the report not);
- ``plain``: the FMPy loop of ``--points`` points in one process without Dask (a spawned
  subprocess: no cluster's threads in it), one ``simulate.Rig``, ``run_point`` for every
  point; ``workers_1``, ``workers_2``: ``run_sweep`` with the FMPy engine as above.

``json_us``: what the JSON round trip costs the worker's Python per point (encoding the
request, parsing the answer, making the journal line: ``native.Encoder``, ``json.loads``,
``native.journal_lines`` on the baseline's own answers, timed in this process).

``--study N`` (the full benchmark only) runs the Monte-Carlo study of ``cargo xtask sweep
--monte-carlo N`` twice as the command line a user types (``python -m scara_sweep
--monte-carlo N --workers 2 --no-resume --no-progress`` in a subprocess, into
``--study-out``): once undisturbed, once with one worker process killed (SIGKILL) when the
journal holds half the points. For each: the wall time of the command; for the second the
batches run again (the command's own count, from the workers' events) and whether its
final rows equal the first run's. Every 0.5 s ``psutil`` samples the resident memory of
each worker process plus its ``scara-master`` child, and of the client: first (once every
worker has its master), peak and last sample of the undisturbed run.

The TSV (``key<TAB>value``): ``points``, ``cpus``, ``plain_pps``, ``workers_1_pps``,
``workers_2_pps`` (FMPy, points per second), ``speedup`` and ``overhead`` (FMPy: workers_2 /
workers_1, 1 − workers_1 / plain), ``native_points``, ``master_pps``, ``native_1_pps``,
``native_2_pps``, ``native_ratio`` (native_1 / master), ``native_speedup`` (native_2 /
native_1), ``json_us``, ``rounds``, ``load_before``, ``load_after``; with ``--study``,
``study_*`` and ``rss_*`` keys (``main``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional, Sequence

from . import native
from .execute import local_cluster, release_worker, run_sweep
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


def request_lines(spec: SweepSpec) -> list[str]:
    """The native engine's request lines of every point of ``spec`` (its first mode)."""
    enc = native.Encoder(spec.scenario, spec.swept, spec.modes[0])
    cells = native.value_cells(spec.value_columns().tolist())
    return [enc.line(p, c) for p, c in enumerate(cells)]


def baseline(lines: Sequence[str], fmu_dir: Path, master: Path, work: Path) -> float:
    """Seconds of one ``scara-master batch`` over ``lines`` from a file (answers into
    ``work``/answers.jsonl, checked after the clock: one ``ok`` per line)."""
    requests, answers = work / "requests.jsonl", work / "answers.jsonl"
    requests.write_text("".join(lines))
    cmd = [str(master), "batch", "--plant", str(fmu_dir / FMU_FILES["plant"]),
           "--controller", str(fmu_dir / FMU_FILES["controller"])]
    with open(requests, "rb") as fin, open(answers, "wb") as fout:
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, stdin=fin, stdout=fout, stderr=subprocess.PIPE)
        seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: status {proc.returncode}: {proc.stderr[-2000:]!r}")
    got = answers.read_bytes().splitlines()
    bad = [a for a in got if json.loads(a)["status"] != "ok"]
    if len(got) != len(lines) or bad:
        raise RuntimeError(f"{len(got)} answers to {len(lines)} lines, {len(bad)} not ok")
    return seconds


def json_cost(spec: SweepSpec, answers: Path) -> float:
    """Microseconds per point of the worker's Python around the master (module docstring),
    on the baseline's answers: the best of 3."""
    raw = answers.read_bytes().splitlines(keepends=True)
    values = spec.value_columns().tolist()
    enc = native.Encoder(spec.scenario, spec.swept, spec.modes[0])
    points = list(range(len(raw)))
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        cells = native.value_cells(values)
        data = "".join(enc.line(p, c) for p, c in zip(points, cells)).encode()
        parsed = [json.loads(a) for a in raw]
        text, _ = native.journal_lines(points, spec.modes[0], cells, parsed)
        best = min(best, time.perf_counter() - t0)
        assert data and text
    return best / len(raw) * 1e6


def plain(spec: SweepSpec, fmu_dir: Path) -> float:
    """Seconds for every point in this process through FMPy, without Dask."""
    t0 = time.perf_counter()
    with Rig(fmu_dir / FMU_FILES["plant"], fmu_dir / FMU_FILES["controller"]) as rig:
        for task in spec.tasks():
            row = run_point(rig, task.point, task.mode, task.values,
                            spec.scenario)
            if row["status"] != "ok":
                raise RuntimeError(f"point {task.point}: {row['message']}")
    return time.perf_counter() - t0


def on_dask(spec: SweepSpec, fmu_dir: Path, client, engine: str,
            master: Optional[Path]) -> float:
    """Seconds for the sweep on ``client``'s cluster (a new output directory each time)."""
    with tempfile.TemporaryDirectory() as out:
        result = run_sweep(spec, fmu_dir, out, client=client, resume=False, progress=False,
                           report=False, engine=engine, master=master)
    if result.failed or result.done != spec.n_tasks:
        raise RuntimeError(f"{result.done} rows, {result.failed} failed")
    return result.wall_time


def plain_in_subprocess(pool, spec: SweepSpec, fmu_dir: Path) -> float:
    """``plain`` in the worker process of ``pool`` (no Dask there, nothing else running)."""
    return pool.apply(plain, (spec, fmu_dir))


def on_new_cluster(spec: SweepSpec, fmu_dir: Path, workers: int, engine: str = "fmpy",
                   master: Optional[Path] = None) -> float:
    """``on_dask`` on a new ``execute.local_cluster(workers)``, after a small untimed warm-up
    sweep (imports, the archives and the binary, instances or masters on every worker),
    closed afterwards: one cluster at a time, none idling beside the one measured or the
    plain loop."""
    from distributed import Client

    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.wait_for_workers(workers)
        try:
            on_dask(grid(4 * workers), fmu_dir, client, engine, master)  # warm-up
            return on_dask(spec, fmu_dir, client, engine, master)
        finally:
            client.run(release_worker)


# -- the Monte-Carlo study -------------------------------------------------------------------

def _rss(p) -> int:
    import psutil

    try:
        return p.memory_info().rss
    except psutil.Error:
        return 0


def run_study(args: Sequence[str], out: Path, env: dict, kill_at: Optional[int] = None,
              interval: float = 0.5) -> dict:
    """One run of the study's command line into ``out`` (module docstring): its wall time,
    its stdout, the memory samples; ``kill_at``: SIGKILL one worker process when the
    journal holds that many rows."""
    import psutil

    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "scara_sweep", *args, "--out", str(out), "--workers", "2",
           "--no-resume", "--no-progress"]  # the study's own arguments first
    log_out, log_err = open(out / "bench.stdout", "w+"), open(out / "bench.stderr", "w+")
    journal = out / "sweep.csv"
    offset, rows = 0, -1  # the header line is not a row
    samples: list[tuple[float, int, int, bool]] = []
    killed: Optional[int] = None
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=log_out, stderr=log_err, env=env)
    client = psutil.Process(proc.pid)
    try:
        while proc.poll() is None:
            pairs = []
            try:
                children = client.children()
            except psutil.Error:
                children = []
            for ch in children:
                try:
                    if not any("spawn_main" in a for a in ch.cmdline()):
                        continue
                    masters = [g for g in ch.children() if "scara-master" in g.name()]
                except psutil.Error:
                    continue
                pairs.append((ch, masters))
            pair_rss = [_rss(w) + sum(_rss(m) for m in ms) for w, ms in pairs]
            warm = bool(pairs) and all(ms for _, ms in pairs)
            samples.append((time.perf_counter() - t0, max(pair_rss, default=0), _rss(client),
                            warm))
            if journal.exists():
                with open(journal, "rb") as f:
                    f.seek(offset)
                    chunk = f.read()
                offset += len(chunk)
                rows += chunk.count(b"\n")
            if kill_at is not None and killed is None and rows >= kill_at:
                victim = next((w for w, ms in pairs if ms), None)
                if victim is not None:
                    os.kill(victim.pid, signal.SIGKILL)
                    killed = rows
            time.sleep(interval)
        wall = time.perf_counter() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    log_out.seek(0)
    stdout = log_out.read()
    log_err.seek(0)
    stderr = log_err.read()
    log_out.close()
    log_err.close()
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: status {proc.returncode}: {stderr[-3000:]}")
    reruns = 0
    for line in stdout.splitlines():
        if line.startswith("batches run again after a lost worker:"):
            reruns = int(line.rsplit(":", 1)[1])
    warm = [s for s in samples if s[3]]
    return {"wall": wall, "stdout": stdout, "samples": samples, "warm": warm,
            "killed_at": killed, "reruns": reruns}


def same_rows(a: Path, b: Path) -> bool:
    """Whether two sweeps' ``sweep.parquet`` hold the same rows (values, dtypes, order)."""
    import pyarrow.parquet as pq

    return pq.read_table(a / "sweep.parquet").equals(pq.read_table(b / "sweep.parquet"))


def study(n: int, out: Path, fmu_dir: Path, master: Path) -> dict:
    """The two runs of the study and their numbers (TSV keys ``study_*``, ``rss_*``)."""
    env = dict(os.environ, SCARA_FMU_DIR=str(fmu_dir), SCARA_MASTER=str(master))
    full = ["--fmu-dir", str(fmu_dir), "--monte-carlo", str(n)]
    load_before = os.getloadavg()[0]
    clean = run_study(full, out / "clean", env)
    killed = run_study(full, out / "killed", env, kill_at=n // 2)
    load_after = os.getloadavg()[0]
    if killed["killed_at"] is None:
        raise RuntimeError("no worker was killed in the second run")
    mb = 1.0 / (1 << 20)
    warm = clean["warm"] or clean["samples"]
    return {
        "study_points": n,
        "study_wall": clean["wall"],
        "study_pps": n / clean["wall"],
        "study_kill_wall": killed["wall"],
        "study_killed_at": killed["killed_at"],
        "study_reruns": killed["reruns"],
        "study_identical": int(same_rows(out / "clean", out / "killed")),
        "study_load_before": load_before,
        "study_load_after": load_after,
        "rss_first_mb": warm[0][1] * mb,
        "rss_peak_mb": max(s[1] for s in warm) * mb,
        "rss_last_mb": warm[-1][1] * mb,
        "rss_samples": len(warm),
        "client_rss_peak_mb": max(s[2] for s in clean["samples"]) * mb,
    }


def main(argv: list[str] | None = None) -> int:
    import multiprocessing

    ap = argparse.ArgumentParser(prog="python -m scara_sweep.bench", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu-dir", type=Path,
                    default=Path(os.environ.get("SCARA_FMU_DIR", "target/fmu")))
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--points", type=int, default=500, help="points of the FMPy engine")
    ap.add_argument("--native-points", type=int, default=20000,
                    help="points of the native engine and its baseline")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--master", type=Path, default=None,
                    help="scara-master (default $SCARA_MASTER)")
    ap.add_argument("--study", type=int, default=None, metavar="N",
                    help="also the Monte-Carlo study of N points, twice")
    ap.add_argument("--study-out", type=Path, default=None, metavar="DIR")
    args = ap.parse_args(argv)
    if args.study is not None and args.study_out is None:
        ap.error("--study needs --study-out DIR")
    fmu_dir = args.fmu_dir.resolve()
    master = native.find_master(args.master).resolve()
    spec, native_spec = grid(args.points), grid(args.native_points)
    n, n_native = spec.n_tasks, native_spec.n_tasks
    lines = request_lines(native_spec)
    best = {k: math.inf for k in ("master", "native_1", "native_2", "plain", "workers_1",
                                  "workers_2")}
    count = {"master": n_native, "native_1": n_native, "native_2": n_native, "plain": n,
             "workers_1": n, "workers_2": n}
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="scara-sweep-bench-") as work, \
            multiprocessing.get_context("spawn").Pool(1) as pool:
        work_dir = Path(work)
        baseline(lines[:200], fmu_dir, master, work_dir)  # warm-up (page cache, binary)
        plain_in_subprocess(pool, grid(4), fmu_dir)  # warm-up
        for r in range(args.rounds):
            best["master"] = min(best["master"], baseline(lines, fmu_dir, master, work_dir))
            for workers in (1, 2):
                key = f"native_{workers}"
                best[key] = min(best[key], on_new_cluster(native_spec, fmu_dir, workers,
                                                          "native", master))
            best["plain"] = min(best["plain"], plain_in_subprocess(pool, spec, fmu_dir))
            for workers in (1, 2):
                key = f"workers_{workers}"
                best[key] = min(best[key], on_new_cluster(spec, fmu_dir, workers, "fmpy"))
            print(f"round {r + 1}/{args.rounds}: "
                  + ", ".join(f"{k} {count[k] / v:.1f} points/s" for k, v in best.items()),
                  flush=True)
        json_us = json_cost(native_spec, work_dir / "answers.jsonl")
    load_after = os.getloadavg()[0]
    pps = {k: count[k] / v for k, v in best.items()}
    values: dict = {
        "points": n,
        "cpus": os.cpu_count(),
        "plain_pps": pps["plain"],
        "workers_1_pps": pps["workers_1"],
        "workers_2_pps": pps["workers_2"],
        "speedup": pps["workers_2"] / pps["workers_1"],
        "overhead": 1.0 - pps["workers_1"] / pps["plain"],
        "native_points": n_native,
        "master_pps": pps["master"],
        "native_1_pps": pps["native_1"],
        "native_2_pps": pps["native_2"],
        "native_ratio": pps["native_1"] / pps["master"],
        "native_speedup": pps["native_2"] / pps["native_1"],
        "json_us": json_us,
        "rounds": args.rounds,
        "load_before": load_before,
        "load_after": load_after,
    }
    if args.study is not None:
        values.update(study(args.study, args.study_out.resolve(), fmu_dir, master))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("".join(f"{k}\t{v}\n" for k, v in values.items()))
    print(f"wrote {args.out}: " + ", ".join(f"{k} {v:.4g}" for k, v in values.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
