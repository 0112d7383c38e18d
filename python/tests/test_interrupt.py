"""Ctrl-C during a sweep of the command line (``python -m scara_sweep`` in a subprocess of its
own process group, SIGINT sent to the whole group as a terminal does): one line, exit code
130, no process left after a few seconds, the journal's rows in the parquet and summary, and
a resume that ends with the rows of an uninterrupted sweep. And the temporary directories of
the workers (``scara-sweep-*``) are gone after a sweep and after an interrupt."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest


def args_of(stop: str, batch: str, step: str = "1e-3") -> list[str]:
    return ["--grid", "controller.lambda1=0.005:0.05:12", "--grid", "plant.m2=0.032:0.128:5",
            "--mode", "both", "--step", step, "--stop", stop,
            "--set", "controller.step_time=0.05", "--workers", "2", "--batch-size", batch,
            "--no-progress"]


TOTAL = 2 * 12 * 5
#: The native engine runs a point of 300 steps in a fraction of a millisecond: its sweep
#: gets points of 50 000 steps (over ten milliseconds each), so that it is still running
#: when interrupted.
ENGINES = {"fmpy": ["--engine", "fmpy", *args_of("0.3", "2")],
           "native": ["--engine", "native", *args_of("1", "4", step="2e-5")]}


def sweep(fmu_dir: Path, out: Path, tmp: Path, args=ENGINES["fmpy"]) -> subprocess.Popen:
    env = dict(os.environ, TMPDIR=str(tmp), SCARA_FMU_DIR=str(fmu_dir))
    return subprocess.Popen([sys.executable, "-m", "scara_sweep", "--out", str(out), *args],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def journal_rows(out: Path) -> int:
    path = out / "sweep.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


@pytest.mark.parametrize("engine", ["fmpy", "native"])
def test_ctrl_c_saves_says_one_line_and_resumes_exactly(fmu_dir, tmp_path, engine):
    args = ENGINES[engine]
    out, tmp = tmp_path / "sweep", tmp_path / "tmp"
    tmp.mkdir()
    proc = sweep(fmu_dir, out, tmp, args)
    deadline = time.monotonic() + 300
    while journal_rows(out) < 6:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no rows journaled in 300 s"
        time.sleep(0.05)
    assert journal_rows(out) < TOTAL, "the sweep ended before the interrupt"
    descendants = psutil.Process(proc.pid).children(recursive=True)
    assert descendants, "no worker processes seen"
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
    t0 = time.monotonic()
    stdout, stderr = proc.communicate(timeout=60)
    exited = time.monotonic() - t0
    assert proc.returncode == 130, (stdout, stderr)
    saved = journal_rows(out)
    assert (stdout + stderr).splitlines() == [
        f"{saved} of {TOTAL} points saved in {out}; run the same command to resume"], \
        (stdout, stderr)
    # Every process of the sweep is gone within a few seconds of the signal.
    _, alive = psutil.wait_procs(descendants, timeout=max(0.1, 8 - exited))
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE], alive
    assert exited < 8, exited
    # What was saved is written out, and no extracted archive is left.
    part = pd.read_parquet(out / "sweep.parquet")
    assert len(part) == saved and 0 < saved < TOTAL
    summary = (out / "summary.md").read_text()
    # One count line per mode that has saved rows (the order of the batches decides which).
    for mode, rows in part.groupby("mode"):
        line = f"| {mode.upper()} | {int((rows['status'] == 'ok').sum())} | 0 | {len(rows)} |"
        assert line in summary, (line, summary)
    assert list(tmp.iterdir()) == []

    resumed = sweep(fmu_dir, out, tmp, args)
    stdout, stderr = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, stderr
    assert f"skipped (resumed): {saved}" in stdout
    whole = tmp_path / "whole"
    once = sweep(fmu_dir, whole, tmp, args)
    _, stderr = once.communicate(timeout=600)
    assert once.returncode == 0, stderr
    pd.testing.assert_frame_equal(pd.read_parquet(out / "sweep.parquet"),
                                  pd.read_parquet(whole / "sweep.parquet"))
    assert list(tmp.iterdir()) == []
