"""The engines against our own master (`scara-master closed-loop`, the `fmi` crate's importer),
on the same case and the same algorithm, to 1e-9 rad:

- the SSP's `uncompensated` set (master_delay = 0: pinned Gauss-Seidel, so under these Jacobi
  engines the delay is not compensated) equals our `--algorithm jacobi` run with
  master_delay = 0 in libcosim, Ecos and FMPy's `simulate_ssp`;
- the SSP's `jacobi` set (master_algorithm = 2: the compensation pinned) equals our
  `--algorithm jacobi` run with master_algorithm = 2;
- PID through each engine's API (mode = 2, master_delay = 0) equals our PID run with
  `--algorithm jacobi` and the same values;
- with nothing set, libcosim and FMPy's `simulate_ssp` (which make the same calls as our
  Jacobi master) equal our `--algorithm jacobi` run with nothing set, IMC and PID: the
  controller's automatic detection decides alike. Ecos re-reads the outputs after it sets the
  inputs, which the detection sees: its run is checked against the goal, not against ours
  (`test_nothing_set.py`, which checks every engine with nothing set against our
  Gauss-Seidel run).

Like with like: each engine's rows are the plant's angles at t_k and the torque the plant holds
over [t_k, t_k+1] (`engines` docstring), which is what our master's CSV rows hold. The robot
starts at rest at 0, where the engines' initializations (exchange or not before the first
step) agree, and FMPy has no row for t_0.
"""

from __future__ import annotations

import numpy as np
import pytest

import engines
from conftest import scara_master
from scara_sweep.fmpy_master import COUPLED_COLUMNS

TOL = 1e-9  # rad


def rust(plant_fmu, controller_fmu, algorithm: str, params: dict, order=None) -> engines.Run:
    """`scara-master closed-loop --algorithm <algorithm> [--order a,b] --set ...` at h = 1 ms
    over 0..1 s, as a `Run` (its CSV rows are ours: the angles at t_k and the torques the
    plant is given for its step from t_k)."""
    args = ["closed-loop", "--step", repr(engines.H), "--stop", repr(engines.STOP),
            "--algorithm", algorithm]
    if order is not None:
        args += ["--order", ",".join(order)]
    for name, value in params.items():
        args += ["--set", f"{name}={value!r}"]
    rows = scara_master([plant_fmu, controller_fmu], args, COUPLED_COLUMNS)
    assert len(rows) == round(engines.STOP / engines.H) + 1
    cols = np.column_stack([rows[n] for n in COUPLED_COLUMNS[1:]])
    return engines.Run("scara-master " + algorithm, np.arange(len(rows)), rows["time"],
                       *cols.T, ns_per_step=float("nan"))


@pytest.fixture(scope="module")
def ours(plant_fmu, controller_fmu):
    cache = {}

    def get(algorithm, **params):
        key = (algorithm, tuple(sorted(params.items())))
        if key not in cache:
            cache[key] = rust(plant_fmu, controller_fmu, algorithm,
                              {f"controller.{k}": v for k, v in params.items()})
        return cache[key]

    return get


def run_engine(engine: str, parameter_set=None, params=None, ssp=True) -> engines.Run:
    run = engines.ENGINES[engine]
    if ssp:
        return run(engines.ssp_archive(), parameter_set=parameter_set)
    # The FMUs connected through the engine's API (FMPy: the SSD's connections only).
    return run(None, parameter_set=None, params=params or {})


def assert_equal_runs(run: engines.Run, ref: engines.Run):
    d_theta, _, n = engines.compare(run, ref)
    assert n >= 1000, n
    assert d_theta <= TOL, f"{run.engine} vs {ref.engine}: max |d theta| = {d_theta:.3e} rad"


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_uncompensated_ssp_equals_our_jacobi(engine, ours):
    assert_equal_runs(run_engine(engine, "uncompensated"), ours("jacobi", master_delay=0))


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_jacobi_ssp_equals_our_pinned_jacobi(engine, ours):
    assert_equal_runs(run_engine(engine, "jacobi"), ours("jacobi", master_algorithm=2))


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_pid_equals_our_pid_jacobi(engine, ours):
    assert_equal_runs(run_engine(engine, params={"controller.mode": 2,
                                                 "controller.master_delay": 0}, ssp=False),
                      ours("jacobi", mode=2, master_delay=0))


@pytest.mark.parametrize("parameter_set", [None, "pid"])
@pytest.mark.parametrize("engine", ["libcosim", "fmpy_ssp"])
def test_nothing_set_equals_our_jacobi(engine, parameter_set, ours):
    """Nothing set (IMC), or only mode = 2 (the SSP's `pid` set): the same run as ours."""
    params = {"mode": 2} if parameter_set == "pid" else {}
    assert_equal_runs(run_engine(engine, parameter_set), ours("jacobi", **params))
