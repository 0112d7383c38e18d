"""``--scheduler ADDRESS`` on a cluster started separately, as a user runs one: a
``dask scheduler`` process and a ``dask worker`` process with two worker processes (the
``dask`` command line of ``distributed``, from this interpreter's environment), then
``python -m scara_sweep --scheduler <its address>`` as a third process. The sweep runs on
those workers (the archives' bytes travel to them through the scheduler: the workers are
given no path), writes every point once, and leaves the cluster running."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

DASK = Path(sys.executable).with_name("dask")


def wait_for(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture
def cluster(tmp_path: Path):
    """The scheduler's address, with the scheduler and two workers running."""
    if not DASK.is_file():
        pytest.skip(f"no {DASK}")
    file = tmp_path / "scheduler.json"
    logs = [open(tmp_path / f"{n}.log", "w") for n in ("scheduler", "worker")]
    procs = [subprocess.Popen([str(DASK), "scheduler", "--scheduler-file", str(file),
                               "--port", "0", "--no-dashboard"],
                              stdout=logs[0], stderr=subprocess.STDOUT,
                              start_new_session=True)]
    try:
        wait_for(lambda: file.is_file() and file.stat().st_size > 0, 60, "the scheduler file")
        procs.append(subprocess.Popen(
            [str(DASK), "worker", "--scheduler-file", str(file), "--nworkers", "2",
             "--nthreads", "1", "--no-dashboard"],
            stdout=logs[1], stderr=subprocess.STDOUT, start_new_session=True,
            cwd=tmp_path))
        address = json.loads(file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
        yield address, tmp_path
    finally:
        for p in reversed(procs):
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
        for log in logs:
            log.close()


def test_sweep_on_a_separately_started_cluster(cluster, fmu_dir: Path):
    address, tmp = cluster
    out = tmp / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "scara_sweep", "--fmu-dir", str(fmu_dir.resolve()), "--out", str(out),
         "--scheduler", address, "--grid", "controller.lambda1=0.01:0.03:3",
         "--grid", "plant.m2=0.048:0.096:2", "--mode", "both", "--no-progress"],
        capture_output=True, text=True, timeout=600, cwd=tmp)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    df = pd.read_parquet(out / "sweep.parquet")
    assert len(df) == 3 * 2 * 2
    assert not df.duplicated(["point", "mode"]).any()
    assert set(df["status"]) == {"ok"}
    assert sorted(df["point"].unique()) == list(range(6))
    # The cluster is still there for the next sweep (the sweep closed only its client).
    from distributed import Client

    with Client(address, timeout=30) as c:
        assert len(c.scheduler_info()["workers"]) == 2
