"""The coupled system in libcosim, Ecos and FMPy's SSP master (`engines.py`), each compared
like with like with an independent Jacobi master on FMU2Slave (`engines.run_python_jacobi`,
the initialization each engine performs: see the `engines` docstring) to 1e-9 rad:

1. `target/ssp/ScaraRobot.ssp` as shipped, with each of its parameter sets (`default`:
   master_delay = 1; `pid`; `uncompensated`) selected the way the engine selects one;
2. the two FMUs coupled through the engine's API (FMPy: the SSD's coupling, parameters through
   `simulate_ssp(parameter_set=...)`), with controller mode = 2 (PID) set through the engine,
   and a run from a non-zero initial angle that tells the engines' initializations apart.

An engine that cannot be imported fails these tests: nothing is skipped.
"""

from __future__ import annotations

import numpy as np
import pytest

import engines

TOL_THETA = 1e-9  # rad
TOL_TAU = 1e-6  # N.m (a torque is a difference quotient of angles: ~1/h^2 more sensitive)
ENGINES = list(engines.ENGINES)


def assert_agrees(run: engines.Run, ref: engines.Run, rows: int):
    d_theta, d_tau, n = engines.compare(run, ref)
    assert n == rows, f"{run.engine}: {n} rows compared, expected {rows}"
    assert d_theta <= TOL_THETA and d_tau <= TOL_TAU, \
        f"{run.engine} vs {ref.engine}: max |d theta| = {d_theta:.3e} rad, " \
        f"max |d tau| = {d_tau:.3e} N.m"


def expected_rows(engine: str) -> int:
    return 1000 if engine == "fmpy_ssp" else 1001  # FMPy records no row for t_0


@pytest.fixture(scope="module")
def ssp():
    path = engines.ssp_archive()
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it with `cargo xtask fmu`")
    return path


@pytest.fixture(scope="module")
def references():
    cache = {}

    def get(params, init):
        key = (tuple(sorted(params.items())), init)
        if key not in cache:
            cache[key] = engines.run_python_jacobi(params, init=init)
        return cache[key]

    return get


def test_engines_import():
    """Each engine's Python package loads (Ecos: its library needs Debian's libtbb12)."""
    import libcosimpy.CosimExecution  # noqa: F401
    import fmpy.ssp.simulation  # noqa: F401

    engines._ecos()


@pytest.mark.parametrize("parameter_set", ["default", "pid", "uncompensated"])
@pytest.mark.parametrize("engine", ENGINES)
def test_ssp_as_shipped(engine, parameter_set, ssp, references):
    params = engines.ssp_parameter_sets(ssp)[parameter_set]
    run = engines.ENGINES[engine](ssp, parameter_set=parameter_set)
    ref = references(params, engines.ENGINE_INIT[engine])
    assert_agrees(run, ref, expected_rows(engine))
    assert np.all(np.isfinite(run.columns()))


def test_ssp_default_set_is_applied_by_libcosim_itself(ssp, references):
    """libcosim applies the first binding (`default`, master_delay = 1) with no selection."""
    run = engines.run_libcosim(ssp, parameter_set=None)
    assert_agrees(run, references({"controller.master_delay": 1}, "exchange"), 1001)


def test_parameter_sets_make_a_difference(references):
    """The sets are not no-ops: PID and the uncompensated IMC leave the default's path."""
    base = references({"controller.master_delay": 1}, "exchange")
    for params in ({"controller.mode": 2, "controller.master_delay": 1},
                   {"controller.master_delay": 0}):
        d_theta, _, _ = engines.compare(base, references(params, "exchange"))
        assert d_theta > 1e-6, params


def _api_run(engine, params):
    if engine == "fmpy_ssp":
        return engines.run_fmpy_ssp(parameter_set=None, params=params)
    return engines.ENGINES[engine](params=params)


@pytest.mark.parametrize("engine", ENGINES)
def test_api_coupling_pid(engine, references):
    params = {"controller.mode": 2}
    run = _api_run(engine, params)
    assert_agrees(run, references(params, engines.ENGINE_INIT[engine]), expected_rows(engine))


@pytest.mark.parametrize("engine", ENGINES)
def test_api_coupling_initialization(engine, references):
    """From theta1 = 0.2 rad under PID the torque at t_0 depends on the initialization: each
    engine matches its own (`engines.ENGINE_INIT`) and not the other."""
    params = {"controller.mode": 2, "plant.theta1_start": 0.2, "controller.n1": 4}
    run = _api_run(engine, params)
    own = engines.ENGINE_INIT[engine]
    other = {"exchange": "zero", "zero": "exchange"}[own]
    assert_agrees(run, references(params, own), expected_rows(engine))
    d_theta, _, _ = engines.compare(run, references(params, other))
    assert d_theta > 1e-3
