"""Every kind of co-simulation master, with nothing set, gives the paper's response; and the
table of docs/engines.md § ScaraRobot.ssp is these runs' numbers.

The case: h = 1 ms, 0..1 s, the paper's IMC step (the FMUs' start values: nothing set), and
PID with `controller.mode = 2` set and nothing else. The reference is our Rust master's
Gauss-Seidel run of the same case (`scara-master closed-loop --algorithm gauss-seidel`). Each
master kind, in each tool that has it:

- Gauss-Seidel: our master, the FMPy reference loop (`fmpy_master.run_coupled`);
- Jacobi: our master, the reference loop, FMPy `simulate_ssp`, Ecos, libcosim (those three on
  `ScaraRobot.ssp` with no parameter set), a default (parallel) fmucontainer;
- staggered, plant first: our master `--order plant,controller`, the reference loop,
  `fmucontainer -sequential` with the plant declared first;
- staggered, controller first: the same with the controller first, `tau_time` connected (our
  master, the reference loop and the SSP connect it; the toolbox links it by name), and a
  sequential container without the `tau_time` link but with `master_algorithm = 4` set,

must meet the goal (`test_goal`): IMC: theta1 within 0.01 deg of the Gauss-Seidel run over
0..1 s, overshoot <= 0.3 %, max |theta2| <= 0.1 deg, 10-90 % rise time within 1 ms of the
Gauss-Seidel run's; PID: theta1 within 0.01 deg of the PID Gauss-Seidel run, overshoot
20.8 +- 0.3 %. Not vacuous (`test_the_goal_is_not_met_by_the_uncompensated_jacobi_run`): the
SSP's `uncompensated` set (the delay of a Jacobi master left as it is) misses it by far.

The one case no controller can tell apart, a sequential container that steps the controller
first *without* the `tau_time` link (`test_controller_first_without_tau_time`): the controller
warns (its `fmi2DoStep` returns fmi2Warning once and logs why: the same loop on FMU2Slave,
`test_the_controller_returns_fmi2warning_there`), the container forwards the message, goes on
and returns fmi2OK from every step, and the response runs exactly one step ahead of the
Gauss-Seidel run (the plant is time-invariant: the same loop with the plant's clock shifted);
with `master_algorithm = 4` set there, the goal is met again.

`test_readme_engines_table`: the table between `<!-- engines-table:begin -->` and
`<!-- engines-table:end -->` in docs/engines.md is the one these runs make (overshoot, max |d theta1|
from Gauss-Seidel, IMC and PID, and what the user sets); with `UPDATE_README=1` the test
rewrites the block instead of failing.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import os
import shutil
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pytest

import engines
from conftest import PROJECT_ROOT
from test_engines_vs_rust import rust

STEP_DEG = 30.0  # the controller's internal step (step_theta1's start value)
PID = {"controller.mode": 2}
#: The goal (the issue's thresholds).
MAX_D_THETA1_DEG = 0.01
MAX_OVERSHOOT_IMC = 0.3  # %
PID_OVERSHOOT = (20.8, 0.3)  # %, +-
MAX_THETA2_IMC_DEG = 0.1
MAX_D_RISE = 1e-3  # s

README = PROJECT_ROOT / "docs" / "engines.md"
BEGIN, END = "<!-- engines-table:begin -->", "<!-- engines-table:end -->"

GAUSS_SEIDEL = "Gauss-Seidel"
JACOBI = "Jacobi"
PLANT_FIRST = "staggered, plant first"
CONTROLLER_FIRST = "staggered, controller first"
#: The loop without the torques' time stamp.
WITHOUT_TAU_TIME = [c for c in engines.CONNECTIONS if c[0][1] != "tau_time"]


def version(package: str) -> str:
    return importlib.metadata.version(package)


@dataclasses.dataclass(frozen=True)
class Case:
    key: str
    kind: str
    tool: str
    #: What the user sets for the loop (beyond mode = 2 for PID), as docs/engines.md says it.
    to_set: str
    #: ``run(params, tmp)``: the run with ``params`` (``{}`` or ``PID``) on top of the case's
    #: own values; ``tmp`` a fresh directory.
    run: Callable[[dict, Path], engines.Run]
    #: Whether the case meets the goal (all but the warned one).
    goal: bool = True


def _ours(algorithm: str, order=None, extra: Optional[dict] = None):
    def run(params, tmp):
        fmus = engines.archives()
        return rust(fmus["plant"], fmus["controller"], algorithm, {**params, **(extra or {})},
                    order)
    return run


def _reference(algorithm: str, order=None):
    return lambda params, tmp: engines.run_reference(algorithm, order, params)


def _ssp(engine: str):
    # IMC: no parameter set at all; PID: the archive's own `pid` set (mode = 2 only).
    def run(params, tmp):
        assert params in ({}, PID), params
        return engines.ENGINES[engine](engines.ssp_archive(),
                                       parameter_set="pid" if params else None)
    return run


def _container(order, sequential: bool, links=None, extra: Optional[dict] = None):
    def run(params, tmp):
        container = engines.build_fmucontainer(tmp, "scara", order, sequential,
                                               {**params, **(extra or {})}, links)
        return engines.run_fmucontainer(container)
    return run


def cases() -> list[Case]:
    fmpy, ecos, cosim = version("fmpy"), version("ecospy"), version("libcosimpy")
    toolbox = version("fmu-manipulation-toolbox")
    ours, ref = "our master", "FMPy reference loop (`fmpy_master.run_coupled`)"
    container = f"fmucontainer (`fmu-manipulation-toolbox` {toolbox})"
    plant_first, controller_first = ("plant", "controller"), ("controller", "plant")
    return [
        Case("ours-gs", GAUSS_SEIDEL, f"{ours}, `--algorithm gauss-seidel`", "nothing",
             _ours("gauss-seidel")),
        Case("reference-gs", GAUSS_SEIDEL, ref, "nothing", _reference("gauss-seidel")),
        Case("ours-jacobi", JACOBI, f"{ours}, `--algorithm jacobi`", "nothing",
             _ours("jacobi")),
        Case("reference-jacobi", JACOBI, ref, "nothing", _reference("jacobi")),
        Case("fmpy-ssp", JACOBI, f"FMPy {fmpy} `simulate_ssp`, ScaraRobot.ssp", "nothing",
             _ssp("fmpy_ssp")),
        Case("ecos", JACOBI, f"Ecos (`ecospy` {ecos}), ScaraRobot.ssp, `init()`", "nothing",
             _ssp("ecos")),
        Case("libcosim", JACOBI, f"libcosim (`libcosimpy` {cosim}), ScaraRobot.ssp",
             "nothing", _ssp("libcosim")),
        Case("container", JACOBI, f"{container}, default (parallel)", "nothing",
             _container(plant_first, False)),
        Case("ours-plant-first", PLANT_FIRST,
             f"{ours}, `--algorithm staggered --order plant,controller`", "nothing",
             _ours("staggered", plant_first)),
        Case("reference-plant-first", PLANT_FIRST, ref, "nothing",
             _reference("staggered", plant_first)),
        Case("container-plant-first", PLANT_FIRST,
             f"{container} `-sequential`, plant declared first", "nothing",
             _container(plant_first, True)),
        Case("ours-controller-first", CONTROLLER_FIRST,
             f"{ours}, `--algorithm staggered --order controller,plant`", "nothing",
             _ours("staggered", controller_first)),
        Case("reference-controller-first", CONTROLLER_FIRST, ref, "nothing",
             _reference("staggered", controller_first)),
        Case("container-controller-first", CONTROLLER_FIRST,
             f"{container} `-sequential`, controller declared first", "nothing",
             _container(controller_first, True)),
        Case("container-controller-first-no-stamp", CONTROLLER_FIRST,
             f"{container} `-sequential`, controller first, `tau_time` not linked",
             "connect `tau_time` (the controller warns)",
             _container(controller_first, True, WITHOUT_TAU_TIME), goal=False),
        Case("container-controller-first-no-stamp-pinned", CONTROLLER_FIRST,
             f"{container} `-sequential`, controller first, `tau_time` not linked",
             "`master_algorithm = 4`",
             _container(controller_first, True, WITHOUT_TAU_TIME,
                        {"controller.master_algorithm": 4})),
    ]


CASES = {c.key: c for c in cases()}
GOAL_CASES = [k for k, c in CASES.items() if c.goal]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``runs(key, pid)``: the case's run, IMC or PID, computed once per module."""
    cache: dict = {}

    def get(key: str, pid: bool) -> engines.Run:
        if (key, pid) not in cache:
            tmp = tmp_path_factory.mktemp(f"{key}-{'pid' if pid else 'imc'}")
            cache[key, pid] = CASES[key].run(PID if pid else {}, tmp)
        return cache[key, pid]

    return get


def aligned(run: engines.Run, ref: engines.Run):
    """theta1, theta2 of ``run`` and theta1 of ``ref`` [deg] at their common points, and t."""
    common, ia, ib = np.intersect1d(run.k, ref.k, return_indices=True)
    assert len(common) >= 1000, f"{run.engine}: {len(common)} points in common"
    return (np.degrees(run.theta1[ia]), np.degrees(run.theta2[ia]), np.degrees(ref.theta1[ib]),
            common * engines.H)


def overshoot(theta1_deg: np.ndarray) -> float:
    return (theta1_deg.max() / STEP_DEG - 1.0) * 100.0


def rise_time(t: np.ndarray, y: np.ndarray, target: float) -> float:
    """10-90 % rise time, the crossings interpolated linearly between samples [s]."""
    def crossing(level):
        i = int(np.argmax(y >= level * target))
        return t[i - 1] + (level * target - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1])
    return crossing(0.9) - crossing(0.1)


def numbers(runs, key: str, pid: bool) -> tuple[float, float]:
    """(overshoot [%], max |d theta1| from the Gauss-Seidel run [deg]) of a case."""
    run, gs = runs(key, pid), runs("ours-gs", pid)
    th1, _, th1_gs, _ = aligned(run, gs)
    return overshoot(th1), float(np.abs(th1 - th1_gs).max())


@pytest.mark.parametrize("key", GOAL_CASES)
def test_goal(key, runs):
    case = CASES[key]
    run, gs = runs(key, False), runs("ours-gs", False)
    th1, th2, th1_gs, t = aligned(run, gs)
    what = f"{case.kind}, {case.tool}"
    assert np.abs(th1 - th1_gs).max() <= MAX_D_THETA1_DEG, what
    assert overshoot(th1) <= MAX_OVERSHOOT_IMC, what
    assert np.abs(th2).max() <= MAX_THETA2_IMC_DEG, what
    assert abs(rise_time(t, th1, STEP_DEG) - rise_time(t, th1_gs, STEP_DEG)) <= MAX_D_RISE, what
    # PID: mode = 2 and nothing else.
    run, gs = runs(key, True), runs("ours-gs", True)
    th1, _, th1_gs, _ = aligned(run, gs)
    assert np.abs(th1 - th1_gs).max() <= MAX_D_THETA1_DEG, f"PID, {what}"
    assert abs(overshoot(th1) - PID_OVERSHOOT[0]) <= PID_OVERSHOOT[1], f"PID, {what}"


def test_the_goal_is_not_met_by_the_uncompensated_jacobi_run(runs):
    """The goal is no formality: the SSP's `uncompensated` set in libcosim (a Jacobi master,
    the delay left as it is) misses each threshold by far."""
    run = engines.run_libcosim(engines.ssp_archive(), parameter_set="uncompensated")
    th1, th2, th1_gs, _ = aligned(run, runs("ours-gs", False))
    assert np.abs(th1 - th1_gs).max() > 1.0
    assert overshoot(th1) > 3.0
    assert np.abs(th2).max() > 0.15


def test_controller_first_without_tau_time(runs):
    """The case no FMU can tell from the plant-first one: the controller warns, the container
    tolerates it, the response runs one step ahead; pinned, the goal is met (`test_goal`)."""
    for pid in (False, True):
        run = runs("container-controller-first-no-stamp", pid)
        gs = runs("ours-gs", pid)
        # Exactly one communication step ahead of the Gauss-Seidel run, angle for angle.
        assert np.array_equal(run.theta1[:-1], gs.theta1[1:]), pid
        assert np.array_equal(run.theta2[:-1], gs.theta2[1:]), pid
        assert np.degrees(np.abs(run.theta1 - gs.theta1).max()) > 0.5
        # The controller's warning, forwarded by the container under the FMU's name
        # (fmi2Warning = 1); the container went on and returned fmi2OK from every step.
        warnings = [m for status, m in run.log if status == 1 and "ScaraController" in m
                    and "master_algorithm = 4" in m]
        assert len(warnings) == 1, run.log
        assert "tau_time" in warnings[0]
        assert run.do_step_statuses == ["OK"] * 1000
    # With the stamp linked, or with master_algorithm = 4, no warning.
    for key in ("container-controller-first", "container-controller-first-no-stamp-pinned"):
        assert not [m for status, m in runs(key, False).log
                    if "ScaraController" in m and "master_algorithm" in m], key


def controller_do_step_statuses_first_without_tau_time(steps: int = 200) -> list[str]:
    """The status of each of the controller's ``fmi2DoStep`` in a sequential loop on
    FMU2Slave that steps the controller first and connects no ``tau_time``: what the container
    gets from the embedded controller in the same case."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    statuses: list[str] = []
    slaves, vrs, dirs = {}, {}, []
    for name, path in engines.archives().items():
        md = read_model_description(str(path))
        dirs.append(extract(str(path)))
        log = (lambda line: statuses.append(line.rsplit("-> ", 1)[-1].strip())
               if line.startswith("fmi2DoStep(") else None) if name == "controller" else None
        s = FMU2Slave(guid=md.guid, unzipDirectory=dirs[-1], instanceName=name,
                      modelIdentifier=md.coSimulation.modelIdentifier, fmiCallLogger=log)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves[name] = s
        vrs[name] = {v.name: v.valueReference for v in md.modelVariables}
    c, p = slaves["controller"], slaves["plant"]
    try:
        for k in range(steps):
            t = k * engines.H
            c.setReal([vrs["controller"][x] for x in engines.ANGLES],
                      p.getReal([vrs["plant"][x] for x in engines.ANGLES]))
            c.doStep(t, engines.H)
            p.setReal([vrs["plant"][x] for x in engines.TORQUES],
                      c.getReal([vrs["controller"][x] for x in engines.TORQUES]))
            p.doStep(t, engines.H)
    finally:
        for s in slaves.values():
            s.terminate()
            s.freeInstance()
        for d in dirs:
            shutil.rmtree(d, ignore_errors=True)
    return statuses


def test_the_controller_returns_fmi2warning_there():
    """What the container turns into fmi2OK: the controller's fmi2DoStep returns fmi2Warning
    once, when it sees the staggered master (once the step at 0.1 s moves the angles), and
    fmi2OK at every other step."""
    statuses = controller_do_step_statuses_first_without_tau_time()
    assert len(statuses) == 200
    others = [(k, s) for k, s in enumerate(statuses) if s != "OK"]
    assert len(others) == 1 and others[0][1] == "WARNING", others
    assert others[0][0] >= 100, others


def _deg(d: float) -> str:
    if d == 0.0:
        return "0"
    if d < 1e-12:
        return "< 1e-12°"
    if d >= 0.01:
        return f"{d:.2f}°"
    mantissa, exponent = f"{d:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}°"


def engines_table(runs) -> str:
    lines = [
        "| master kind | tool | what to set | overshoot θ1 | max \\|Δθ1\\| from Gauss-Seidel "
        "| PID (`mode = 2`): overshoot θ1 | PID: max \\|Δθ1\\| from PID Gauss-Seidel |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, case in CASES.items():
        cells = [case.kind, case.tool, case.to_set]
        for pid in (False, True):
            o, d = numbers(runs, key, pid)
            cells += [f"{o:.2f} %", "–" if key == "ours-gs" else _deg(d)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def test_readme_engines_table(runs):
    text = README.read_text(encoding="utf-8")
    assert text.count(BEGIN) == 1 and text.count(END) == 1, \
        f"{README.name} must hold one {BEGIN} ... {END} block"
    head, rest = text.split(BEGIN)
    old, tail = rest.split(END)
    new = "\n" + engines_table(runs) + "\n"
    if old == new:
        return
    if os.environ.get("UPDATE_README") == "1":
        README.write_text(head + BEGIN + new + END + tail, encoding="utf-8")
        return
    pytest.fail(f"{README.name}'s engines table is not what the runs give; rerun with "
                f"UPDATE_README=1 to rewrite it. Expected:\n{new}")


def test_the_cases_cover_every_master_kind_and_tool():
    """One row per master kind and tool that has it (the module docstring's table)."""
    kinds = {}
    for case in CASES.values():
        kinds.setdefault(case.kind, []).append(case.key)
    assert list(kinds) == [GAUSS_SEIDEL, JACOBI, PLANT_FIRST, CONTROLLER_FIRST]
    assert {k for k in CASES if k.startswith("ours-")} == {
        "ours-gs", "ours-jacobi", "ours-plant-first", "ours-controller-first"}
    assert {"fmpy-ssp", "ecos", "libcosim", "container", "container-plant-first",
            "container-controller-first"} <= set(CASES)
