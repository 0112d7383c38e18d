"""The package installs from ``pyproject.toml`` alone (no requirements file, no
constraints) into a fresh venv, and its ``scara-sweep`` console script runs a small sweep.
Needs the network (PyPI); skipped, saying so, only with ``SCARA_SKIP_FRESH_VENV=1``."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pandas as pd
import pytest

PACKAGE = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(os.environ.get("SCARA_SKIP_FRESH_VENV") == "1",
                    reason="SCARA_SKIP_FRESH_VENV=1: the fresh-venv install is not tested")
def test_pip_install_from_pyproject_alone_then_a_sweep(fmu_dir, tmp_path):
    # A copy of python/ (its sources, pyproject.toml, README.md), so that the build leaves no
    # build/ or egg-info in the checkout.
    source = tmp_path / "python"
    shutil.copytree(PACKAGE, source, ignore=shutil.ignore_patterns(
        "build", "*.egg-info", "__pycache__", "tests", ".venv"))
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    bin_dir = env_dir / ("Scripts" if os.name == "nt" else "bin")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PIP_CONSTRAINT",
                                                                     "PYTHONPATH"))}
    pip = subprocess.run([str(bin_dir / "python"), "-m", "pip", "install", "--quiet",
                          str(source)], env=env, capture_output=True, text=True,
                         timeout=1800)
    assert pip.returncode == 0, pip.stderr[-4000:]
    out = tmp_path / "out"
    run = subprocess.run([str(bin_dir / "scara-sweep"), "--fmu-dir", str(fmu_dir), "--out",
                          str(out), "--grid", "plant.m2=0.05:0.08:3", "--stop", "0.2",
                          "--set", "controller.step_time=0.05", "--workers", "1",
                          "--no-progress"], env=env, capture_output=True, text=True,
                         timeout=900)
    assert run.returncode == 0, run.stderr[-4000:]
    df = pd.read_parquet(out / "sweep.parquet")
    assert len(df) == 3 and (df["status"] == "ok").all()
    assert list(df["plant.m2"]) == [0.05, 0.065, 0.08]
    assert (out / "summary.md").is_file()
