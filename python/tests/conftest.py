"""Fixtures: the packaged FMUs (``SCARA_FMU_DIR``, else ``target/fmu`` of the workspace),
the native engine's ``scara-master`` (``SCARA_MASTER``, else built here with the tools
profile, as ``cargo xtask sweep`` builds it, and put into ``SCARA_MASTER`` for every test and
the commands they start) and one two-worker ``LocalCluster`` shared by the cluster tests of
a module."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from scara_sweep.spec import FMU_FILES

WORKSPACE = Path(__file__).resolve().parents[2]


def cargo_target() -> Path:
    """Cargo's target directory (``CARGO_TARGET_DIR``, relative to the current directory,
    else the workspace's ``target``)."""
    target = os.environ.get("CARGO_TARGET_DIR")
    return (Path.cwd() / target).resolve() if target else WORKSPACE / "target"


@pytest.fixture(scope="session", autouse=True)
def master() -> Path | None:
    """The ``scara-master`` binary of the native engine (the sweeps' default): the one
    ``SCARA_MASTER`` names (``cargo xtask test`` sets it), else ``cargo build --profile tools
    -p scara-master`` into ``cargo_target()``, then named in ``SCARA_MASTER``. ``None`` if
    that build fails: the native sweeps then fail with the engine's message."""
    given = os.environ.get("SCARA_MASTER")
    if given:
        return Path(given)
    cmd = [os.environ.get("CARGO", "cargo"), "build", "-q", "--profile", "tools", "-p",
           "scara-master", "--bin", "scara-master"]
    env = dict(os.environ, CARGO_TARGET_DIR=str(cargo_target()))
    try:
        built = subprocess.run(cmd, cwd=WORKSPACE, env=env, capture_output=True, text=True,
                               timeout=3600).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        built = False
    binary = cargo_target() / "tools" / ("scara-master.exe" if os.name == "nt" else
                                         "scara-master")
    if not (built and binary.is_file()):
        return None
    os.environ["SCARA_MASTER"] = str(binary)
    return binary


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    d = Path(os.environ.get("SCARA_FMU_DIR") or WORKSPACE / "target" / "fmu")
    if not all((d / f).is_file() for f in FMU_FILES.values()):
        pytest.skip(f"no packaged FMUs in {d} (set SCARA_FMU_DIR)")
    return d


@pytest.fixture(scope="module")
def client():
    """A ``distributed.Client`` on ``LocalCluster(n_workers=2, processes=True)``."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as c:
        c.wait_for_workers(2)
        yield c
        from scara_sweep.execute import release_worker

        c.run(release_worker)  # no extracted archive left in the temporary directory
