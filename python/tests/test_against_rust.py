"""The sweep's runs and metrics against the Rust master's (`scara-master closed-loop`, the
``fmi`` crate's importer, `cargo xtask simulate`): for a handful of points, the angles of
``simulate.Rig`` equal the master's CSV to 1e-12 rad and the metrics of a sweep row equal the
master's ``--metrics-json`` exactly (the metrics port computes the same floating-point
operations in the same order; ``null`` there is NaN here).

The master runs through ``cargo run`` (built once, dev profile as the FMPy suite's master
tests) and loads the archives from ``$CARGO_TARGET_DIR/fmu``: they must be the ones under
test (``SCARA_FMU_DIR``), which this checks."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
from pathlib import Path

import pytest

from scara_sweep.simulate import Rig, run_point
from scara_sweep.spec import FMU_FILES, Scenario

WORKSPACE = Path(__file__).resolve().parents[2]
CARGO = os.environ.get("CARGO", "cargo")

#: (mode, swept values, scenario): the paper's IMC and PID, off-nominal tunings and plants,
#: a different reference step, a disturbance, another step size and stop time, and steps
#: that do not divide the stop time (a last, shorter step: 1428 of 0.7 ms and one of 0.4 ms;
#: 230 of 1.3 ms and one of 1 ms).
POINTS = [
    ("imc", [], Scenario()),
    ("pid", [], Scenario()),
    ("imc", [("controller.lambda1", 0.02), ("plant.m2", 0.096)], Scenario()),
    ("pid", [("controller.lambda1", 0.02), ("plant.m2", 0.096)], Scenario()),
    ("imc", [("plant.m2", 0.032), ("plant.f1", 0.003)],
     Scenario(step=5e-4, stop=0.6, fixed=(("controller.step_theta1", 0.5),
                                          ("controller.step_time", 0.05)))),
    ("imc", [("controller.lambda1", 0.005)],
     Scenario(disturbance=(0.01, -0.005))),
    ("imc", [("controller.lambda1", 0.02)], Scenario(step=7e-4, stop=1.0)),
    ("pid", [], Scenario(step=1.3e-3, stop=0.3, fixed=(("controller.step_time", 0.05),))),
]


def master_target() -> Path:
    target = os.environ.get("CARGO_TARGET_DIR")
    return (Path.cwd() / target).resolve() if target else WORKSPACE / "target"


def scara_master(args: list[str]) -> None:
    cmd = [CARGO, "run", "-q", "-p", "scara-master", "--bin", "scara-master", "--", *args]
    env = dict(os.environ, CARGO_TARGET_DIR=str(master_target()))
    proc = subprocess.run(cmd, cwd=WORKSPACE, env=env, capture_output=True, text=True,
                          timeout=1800)
    assert proc.returncode == 0, f"{' '.join(cmd)}:\n{proc.stderr[-4000:]}"


def master_args(mode: str, values, scenario: Scenario, out: Path, metrics: Path) -> list[str]:
    args = ["closed-loop", "--mode", mode, "--step", repr(scenario.step),
            "--stop", repr(scenario.stop), "--out", str(out), "--metrics-json", str(metrics)]
    for name, v in [*scenario.fixed, *values]:
        args += ["--set", f"{name}={v!r}"]
    for j, d in enumerate(scenario.disturbance, start=1):
        if d:
            args += ["--disturbance", f"tau{j}={d!r}"]
    return args


@pytest.fixture(scope="module")
def archives(fmu_dir: Path) -> Path:
    for f in FMU_FILES.values():
        theirs = master_target() / "fmu" / f
        if not (theirs.is_file() and os.path.samefile(theirs, fmu_dir / f)):
            pytest.skip(f"scara-master would load {theirs}, not {fmu_dir / f} "
                        "(set CARGO_TARGET_DIR to compare them)")
    return fmu_dir


@pytest.mark.parametrize("mode,values,scenario", POINTS)
def test_equals_the_rust_master(archives: Path, tmp_path: Path, mode, values, scenario):
    out, metrics = tmp_path / "run.csv", tmp_path / "metrics.json"
    scara_master(master_args(mode, values, scenario, out, metrics))
    with out.open() as f:
        rows = list(csv.DictReader(f))
    plant, controller = (archives / FMU_FILES[k] for k in ("plant", "controller"))
    params = [*scenario.fixed, *values, ("controller.mode", 1.0 if mode == "imc" else 2.0)]
    with Rig(plant, controller) as rig:
        series = rig.series(params, scenario.step, scenario.stop, scenario.disturbance)
        row = run_point(rig, 0, mode, values, scenario)
    assert len(rows) == len(series.time)
    for k, r in enumerate(rows):
        assert float(r["time"]) == pytest.approx(series.time[k], abs=1e-12), k
        for j in (0, 1):
            assert abs(float(r[f"theta{j + 1}"]) - series.theta[k, j]) <= 1e-12, (k, j)
            assert abs(float(r[f"tau{j + 1}"]) - series.tau[k, j]) <= 1e-9, (k, j)
    assert row["status"] == "ok", row["message"]
    rust = json.loads(metrics.read_text())
    names = {"rise_time": "rise_time", "settling_time": "settling_time",
             "overshoot_percent": "overshoot", "max_deviation": "max_deviation",
             "peak_torque": "peak_torque", "final_error": "final_error"}
    for joint in rust["joints"]:
        j = joint["joint"]
        for key, column in names.items():
            want, got = joint[key], row[f"{column}_{j}"]
            if want is None:
                assert math.isnan(got), (key, j, got)
            else:
                assert got == want, (key, j, got, want)
