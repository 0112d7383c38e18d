"""The coupled system in libcosim, Ecos, FMPy's SSP master and the FMU Manipulation Toolbox's
containers (`engines.py`), each compared like with like with an independent master on
FMU2Slave to 1e-9 rad: the Jacobi loop of `engines.run_python_jacobi` (with the
initialization each SSP engine performs: see the `engines` docstring) or the FMPy reference
loop `fmpy_master.run_coupled` (Jacobi, staggered):

1. `target/ssp/ScaraRobot.ssp` as shipped: nothing bound, so libcosim applies nothing by
   itself; its system-level sets that pin the controller's algorithm (`jacobi`:
   master_algorithm = 2; `uncompensated`: master_delay = 0) selected the way each engine
   selects one;
2. the two FMUs coupled through the engine's API (FMPy: the SSD's coupling, parameters through
   `simulate_ssp(parameter_set=...)`), PID with the algorithm pinned, and a run from a non-zero
   initial angle that tells the engines' initializations apart;
3. the containers, nothing set: the default (parallel) one equals the Jacobi loop, the
   `-sequential` ones the staggered loop in the same order, plant first and controller first
   (the toolbox steps the FMUs in their declaration order), and the toolbox's default
   auto-link makes exactly the SSP's five connections, `tau_time` included.

The controller's automatic detection (nothing set) is checked against the Gauss-Seidel run in
`test_nothing_set.py`. An engine that cannot be imported fails these tests: nothing is skipped.
"""

from __future__ import annotations

import numpy as np
import pytest

import engines

TOL_THETA = 1e-9  # rad
TOL_TAU = 1e-6  # N.m (a torque is a difference quotient of angles: ~1/h^2 more sensitive)
ENGINES = list(engines.ENGINES)
#: The sets of ScaraRobot.ssp that pin the controller's algorithm, and what they set.
PINNED_SETS = {"jacobi": {"controller.master_algorithm": 2},
               "uncompensated": {"controller.master_delay": 0}}
#: PID with the algorithm pinned to uncompensated Gauss-Seidel: the engines' alignment
#: without the controller's detection in the way.
PID_PINNED = {"controller.mode": 2, "controller.master_delay": 0}


def assert_agrees(run: engines.Run, ref: engines.Run, rows: int, tau: bool = True):
    d_theta, d_tau, n = engines.compare(run, ref)
    assert n == rows, f"{run.engine}: {n} rows compared, expected {rows}"
    assert d_theta <= TOL_THETA and (d_tau <= TOL_TAU or not tau), \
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
    """Each engine's Python package loads (Ecos: its library needs Debian's libtbb12; the
    toolbox: its `fmucontainer` command and the container library it packs)."""
    import libcosimpy.CosimExecution  # noqa: F401
    import fmpy.ssp.simulation  # noqa: F401
    from pathlib import Path

    import fmu_manipulation_toolbox

    engines._ecos()
    engines.fmucontainer_command()
    library = Path(fmu_manipulation_toolbox.__file__).parent / "resources/linux64/container.so"
    assert library.is_file(), library


@pytest.mark.parametrize("parameter_set", list(PINNED_SETS))
@pytest.mark.parametrize("engine", ENGINES)
def test_ssp_pinned_sets(engine, parameter_set, ssp, references):
    params = engines.ssp_parameter_sets(ssp)[parameter_set]
    assert params == PINNED_SETS[parameter_set]
    run = engines.ENGINES[engine](ssp, parameter_set=parameter_set)
    ref = references(params, engines.ENGINE_INIT[engine])
    assert_agrees(run, ref, expected_rows(engine))
    assert np.all(np.isfinite(run.columns()))


def test_ssp_binds_nothing_and_libcosim_applies_nothing(ssp, references):
    """No set is bound any more: libcosim, which applies every binding by itself, runs the
    FMUs' start values, which the FMU2Slave loop runs with nothing set."""
    assert engines.ssp_bound_sets(ssp) == set()
    run = engines.run_libcosim(ssp)
    assert_agrees(run, references({}, "exchange"), 1001)


def test_parameter_sets_make_a_difference(references):
    """The sets are not no-ops: PID and the uncompensated IMC leave the path of the run with
    nothing set; the pinned compensation stays on it (what the automatic detection chose)."""
    base = references({}, "exchange")
    for params in ({"controller.mode": 2}, {"controller.master_delay": 0}):
        d_theta, _, _ = engines.compare(base, references(params, "exchange"))
        assert d_theta > 1e-3, params
    d_theta, _, _ = engines.compare(base, references(PINNED_SETS["jacobi"], "exchange"))
    assert d_theta <= np.radians(0.01)


def _api_run(engine, params):
    if engine == "fmpy_ssp":
        return engines.run_fmpy_ssp(parameter_set=None, params=params)
    return engines.ENGINES[engine](params=params)


@pytest.mark.parametrize("engine", ENGINES)
def test_api_coupling_pid(engine, references):
    run = _api_run(engine, PID_PINNED)
    assert_agrees(run, references(PID_PINNED, engines.ENGINE_INIT[engine]),
                  expected_rows(engine))


@pytest.mark.parametrize("engine", ENGINES)
def test_api_coupling_initialization(engine, references):
    """From theta1 = 0.2 rad under PID the torque at t_0 depends on the initialization: each
    engine matches its own (`engines.ENGINE_INIT`) and not the other."""
    params = {**PID_PINNED, "plant.theta1_start": 0.2, "controller.n1": 4}
    run = _api_run(engine, params)
    own = engines.ENGINE_INIT[engine]
    other = {"exchange": "zero", "zero": "exchange"}[own]
    assert_agrees(run, references(params, own), expected_rows(engine))
    d_theta, _, _ = engines.compare(run, references(params, other))
    assert d_theta > 1e-3


#: (declaration order, -sequential, the reference loop's algorithm and order).
CONTAINERS = {
    "default": (("plant", "controller"), False, ("jacobi", None)),
    "sequential-plant-first": (("plant", "controller"), True,
                               ("staggered", ("plant", "controller"))),
    "sequential-controller-first": (("controller", "plant"), True,
                                    ("staggered", ("controller", "plant"))),
}


@pytest.mark.parametrize("case", list(CONTAINERS))
def test_fmucontainer_equals_the_reference_loop(case, tmp_path):
    """Nothing set, the toolbox's default links: the container is the reference loop of its
    algorithm, angle for angle, and its every doStep returned fmi2OK. The torques are
    compared too except controller first, where the reference loop records those the plant is
    given before its step (stamped t_k+1), the container those it holds (stamped t_k)."""
    order, sequential, (algorithm, ref_order) = CONTAINERS[case]
    container = engines.build_fmucontainer(tmp_path, "scara", order, sequential)
    assert container.sequential == sequential
    assert sorted(container.links) == sorted(engines.CONNECTIONS), container.links
    run = engines.run_fmucontainer(container)
    ref = engines.run_reference(algorithm, ref_order)
    assert_agrees(run, ref, 1001, tau=ref_order != ("controller", "plant"))
    assert set(run.do_step_statuses) == {"OK"} and len(run.do_step_statuses) == 1000
