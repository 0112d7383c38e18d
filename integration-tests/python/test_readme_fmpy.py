"""The README's "Use from FMPy" section, run as written.

Every ```python block of the section (the heading ``## Use from FMPy`` of README.md, up to the
next ``## ``) is extracted from the Markdown, not copied, and run with ``runpy`` in a
project-like directory: ``target/fmu/*.fmu`` and ``target/ssp/*.ssp`` there are symlinks to
the archives under test (``SCARA_FMU_DIR`` / ``SCARA_SSP_DIR``, see conftest.py), so the blocks'
relative paths work unchanged. Each block's results are compared with independent facts:

- the quick start (``FMU2Slave``, Gauss-Seidel, h = 1 ms, 0..1 s, nothing set): its theta1(t)
  equals our Rust master's Gauss-Seidel run (`scara-master closed-loop`, the `fmi` crate's
  importer) to 1e-12 rad at every t_k, and the line it prints is that run's final theta1 and
  the overshoot of its metrics (`--metrics-json`);
- ``simulate_ssp`` on ScaraRobot.ssp with nothing set and with the PID set: each equals our
  `--algorithm jacobi` run (nothing set, and `--set controller.mode=2`) to 1e-9 rad, the
  tolerance of test_engines_vs_rust.py; the PID ``ParameterSet`` holds exactly the archive's
  ``pid`` set;
- ``simulate_ssp`` on ScaraTrajectory.ssp: the ``ParameterSet`` the README spells out holds
  exactly the values of the archive's ``default`` set (resources/default_*.ssv), and the tip
  at 1.5 s is within 1 mm (the tolerance of test_ssp_trajectory.py) of our master's
  `--trajectory line` run and of the line's end point; the printed line is that tip.
"""

from __future__ import annotations

import json
import math
import re
import runpy
from pathlib import Path

import numpy as np
import pytest

import engines
from conftest import PROJECT_ROOT, fmu_dir, scara_master
from scara_sweep.fmpy_master import COUPLED_COLUMNS, TRAJECTORY_COLUMNS

README = PROJECT_ROOT / "README.md"
HEADING = "\n## Use from FMPy\n"
H, STOP = 1e-3, 1.0  # the quick start's step and stop time [s]
TRACK_STOP = 1.5  # the trajectory run's stop time [s]
#: The line's end point (x_end, y_end) of ScaraTrajectory's defaults [m].
LINE_END = (0.162, 0.140)
TOL_GS = 1e-12  # rad, FMPy loop against our Gauss-Seidel master
TOL_JACOBI = 1e-9  # rad, simulate_ssp against our Jacobi master (test_engines_vs_rust.py)
TOL_TIP = 1e-3  # m (test_ssp_trajectory.py)


def readme_blocks() -> list[str]:
    """The ```python blocks of the README's "Use from FMPy" section, in order."""
    text = README.read_text(encoding="utf-8")
    assert text.count(HEADING) == 1, f"README.md must have one {HEADING.strip()!r} section"
    section = text.split(HEADING)[1].split("\n## ")[0]
    return re.findall(r"^```python\n(.*?)^```$", section, flags=re.S | re.M)


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    """A directory laid out like the project root for the README's paths."""
    root = tmp_path_factory.mktemp("readme-project")
    (root / "target" / "fmu").mkdir(parents=True)
    (root / "target" / "ssp").mkdir()
    for fmu in ("ScaraPlant", "ScaraController", "ScaraTrajectory"):
        (root / "target" / "fmu" / f"{fmu}.fmu").symlink_to(fmu_dir() / f"{fmu}.fmu")
    robot = engines.ssp_archive()
    for ssp in (robot, robot.with_name("ScaraTrajectory.ssp")):
        if not ssp.is_file():
            pytest.fail(f"{ssp} does not exist: build it with `cargo xtask fmu`")
        (root / "target" / "ssp" / ssp.name).symlink_to(ssp)
    return root


def run_block(index: int, project: Path, monkeypatch, capsys) -> tuple[dict, str]:
    """Runs block ``index`` as a script in ``project``: its globals and what it printed."""
    blocks = readme_blocks()
    assert len(blocks) == 2, f"expected the quick start and the simulate_ssp block: {blocks}"
    script = project / f"readme_block_{index}.py"
    script.write_text(blocks[index], encoding="utf-8")
    monkeypatch.chdir(project)
    capsys.readouterr()
    names = runpy.run_path(str(script), run_name="__main__")
    return names, capsys.readouterr().out


def rust_run(archives: list[Path], args: list[str], columns=COUPLED_COLUMNS) -> np.ndarray:
    return scara_master(archives, ["closed-loop", "--step", repr(H), *args], columns)


def test_the_quick_start_is_our_gauss_seidel_master(project, plant_fmu, controller_fmu,
                                                     tmp_path, monkeypatch, capsys):
    names, out = run_block(0, project, monkeypatch, capsys)
    metrics_json = tmp_path / "metrics.json"
    ours = rust_run([plant_fmu, controller_fmu],
                    ["--stop", repr(STOP), "--metrics-json", str(metrics_json)])
    time, theta1 = np.array(names["time"]), np.array(names["theta1"])
    assert len(theta1) == len(ours) == round(STOP / H) + 1
    assert np.array_equal(time, np.arange(len(ours)) * H)
    assert np.max(np.abs(ours["time"] - time)) < 1e-12
    assert np.max(np.abs(theta1 - ours["theta1"])) <= TOL_GS

    joint1 = json.loads(metrics_json.read_text())["joints"][0]
    assert joint1["joint"] == 1
    expected = (f"theta1(1 s) = {math.degrees(ours['theta1'][-1]):.4f} deg, "
                f"overshoot {joint1['overshoot_percent']:.2f} %")
    assert out.strip() == expected
    # The paper's IMC step (30° at t = 0.1 s): the script's reference is that step.
    assert names["step"] == pytest.approx(math.radians(30.0), rel=1e-15)


def jacobi_rows(run: np.ndarray) -> np.ndarray:
    """FMPy's ``simulate_ssp`` rows as our master's: row j holds the values at t_{j+1}."""
    return np.column_stack([run["plant.theta1"], run["plant.theta2"]])


def test_simulate_ssp_of_both_archives(project, plant_fmu, controller_fmu, trajectory_fmu,
                                       monkeypatch, capsys):
    names, out = run_block(1, project, monkeypatch, capsys)
    robot = engines.ssp_archive()
    sets = engines.ssp_parameter_sets(robot)
    # The PID run's ParameterSet is the archive's `pid` set (resources/pid.ssv).
    assert {p.name: p.value for p in names["pid_set"].parameters} == sets["pid"]

    for run, extra in ((names["imc"], []), (names["pid"], ["--set", "controller.mode=2"])):
        ours = rust_run([plant_fmu, controller_fmu],
                        ["--stop", repr(STOP), "--algorithm", "jacobi", *extra])
        theirs = jacobi_rows(run)
        assert len(theirs) == len(ours) - 1 == round(STOP / H)
        mine = np.column_stack([ours["theta1"], ours["theta2"]])[1:]
        assert np.max(np.abs(theirs - mine)) <= TOL_JACOBI, extra

    # The README's ParameterSet for ScaraTrajectory.ssp is the archive's whole default set.
    track_ssp = robot.with_name("ScaraTrajectory.ssp")
    default = engines.ssp_parameter_sets(track_ssp)["default"]
    given = {p.name: p.value for p in names["line"].parameters}
    assert set(given) == set(default), (given, default)
    for name, value in default.items():
        assert given[name] == value and type(given[name]) is type(value), name

    track = names["track"]
    # FMPy stamps a row with its step's start or end time (its time grid's rounding).
    assert TRACK_STOP - H - 1e-9 <= track["time"][-1] <= TRACK_STOP + 1e-9
    tip = (float(track["plant.x"][-1]), float(track["plant.y"][-1]))
    ours = rust_run([plant_fmu, controller_fmu, trajectory_fmu],
                    ["--trajectory", "line", "--stop", repr(TRACK_STOP)], TRAJECTORY_COLUMNS)
    assert abs(ours["time"][-1] - TRACK_STOP) < 1e-9
    rust_tip = (float(ours["plant.x"][-1]), float(ours["plant.y"][-1]))
    assert math.dist(tip, rust_tip) < TOL_TIP, (tip, rust_tip)
    assert math.dist(tip, LINE_END) < TOL_TIP, tip
    assert out.strip() == f"tip at 1.5 s: ({1e3 * tip[0]:.1f}, {1e3 * tip[1]:.1f}) mm"
