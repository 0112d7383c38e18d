"""Fixtures: the packaged FMUs (``SCARA_FMU_DIR``, else ``target/fmu`` of the workspace) and
one two-worker ``LocalCluster`` shared by the cluster tests of a module."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from scara_sweep.spec import FMU_FILES

WORKSPACE = Path(__file__).resolve().parents[2]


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
