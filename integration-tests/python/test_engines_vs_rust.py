"""The engines against our own master (`scara-master closed-loop`, the `fmi` crate's importer),
on the same case and the same algorithm:

- the uncompensated Jacobi run (`uncompensated` set of the SSP) equals our
  `--algorithm jacobi` run to 1e-9 rad in libcosim, Ecos and FMPy's `simulate_ssp`;
- PID through each engine (the SSP's `pid` set, and `mode = 2` set through the engine's API)
  equals our PID run with `--algorithm jacobi` (and the same `master_delay`) to 1e-9 rad;
- the SSP as shipped (`master_delay = 1`) meets the compensation goal against our
  Gauss-Seidel run of the uncompensated controller: θ1 within 0.01° over 0..1 s,
  max |θ2| <= 0.1°, overshoot <= 0.3 %, 10-90 % rise time within 1 ms.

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
from master import COUPLED_COLUMNS

TOL = 1e-9  # rad
STEP_DEG = 30.0  # the controller's internal step (step_theta1 default)


def rust(plant_fmu, controller_fmu, algorithm: str, params: dict) -> engines.Run:
    args = ["closed-loop", "--step", repr(engines.H), "--stop", repr(engines.STOP),
            "--algorithm", algorithm]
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


def rise_time(t: np.ndarray, y: np.ndarray, target: float) -> float:
    """10-90 % rise time, the crossings interpolated linearly between samples [s]."""
    def crossing(level):
        i = int(np.argmax(y >= level * target))
        return t[i - 1] + (level * target - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1])
    return crossing(0.9) - crossing(0.1)


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_uncompensated_ssp_equals_our_jacobi(engine, ours):
    assert_equal_runs(run_engine(engine, "uncompensated"), ours("jacobi"))


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_pid_equals_our_pid_jacobi(engine, ours):
    # The SSP's pid set (compensated) and mode = 2 through the engine's API (uncompensated).
    assert_equal_runs(run_engine(engine, "pid"), ours("jacobi", mode=2, master_delay=1))
    assert_equal_runs(run_engine(engine, params={"controller.mode": 2}, ssp=False),
                      ours("jacobi", mode=2))


@pytest.mark.parametrize("engine", engines.ENGINES)
def test_shipped_ssp_meets_the_compensation_goal(engine, ours):
    run = run_engine(engine, "default")
    assert_equal_runs(run, ours("jacobi", master_delay=1))
    gs = ours("gauss-seidel")
    common, ia, ib = np.intersect1d(run.k, gs.k, return_indices=True)
    th1, th1_gs = np.degrees(run.theta1[ia]), np.degrees(gs.theta1[ib])
    assert np.abs(th1 - th1_gs).max() <= 0.01
    assert np.degrees(np.abs(run.theta2)).max() <= 0.1
    overshoot = (th1.max() / STEP_DEG - 1.0) * 100.0
    assert overshoot <= 0.3, overshoot
    t = common * engines.H
    assert abs(rise_time(t, th1, STEP_DEG) - rise_time(t, th1_gs, STEP_DEG)) <= 1e-3
    # Not vacuous: uncompensated, the same engine misses every one of these.
    raw = run_engine(engine, "uncompensated")
    assert np.degrees(np.abs(raw.theta1[ia] - gs.theta1[ib])).max() > 1.0
    assert (np.degrees(raw.theta1).max() / STEP_DEG - 1.0) * 100.0 > 3.0
