"""The worker-side run: instances reused through fmi2Reset give bit-identical results to
fresh ones, also after a point the FMU refused; failures carry the FMU's message."""

import math

import numpy as np
import pytest

from scara_sweep.simulate import Rig, run_point, run_series
from scara_sweep.spec import Scenario

SCENARIO = Scenario(step=1e-3, stop=0.3, fixed=(("controller.step_time", 0.05),))
POINTS = [
    (0, "imc", (("controller.lambda1", 0.02), ("plant.m2", 0.07))),
    (1, "pid", (("controller.lambda1", 0.02), ("plant.m2", 0.07))),
    (2, "imc", (("controller.lambda1", -0.01), ("plant.m2", 0.07))),  # refused
    (3, "imc", (("controller.lambda1", 0.005), ("plant.m2", 0.05))),
    (0, "imc", (("controller.lambda1", 0.02), ("plant.m2", 0.07))),
]


def same_row(a: dict, b: dict) -> bool:
    """Equal rows, NaN equal to NaN (floats compared exactly)."""
    if list(a) != list(b):
        return False
    return all(x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
               for x, y in zip(a.values(), b.values()))


@pytest.fixture
def archives(fmu_dir):
    return fmu_dir / "ScaraPlant.fmu", fmu_dir / "ScaraController.fmu"


def test_reset_reuse_is_bit_identical_to_fresh_instances(archives):
    with Rig(*archives, reuse=True) as reused, Rig(*archives, reuse=False) as fresh:
        rows_reused = [run_point(reused, p, m, v, SCENARIO) for p, m, v in POINTS]
        rows_fresh = [run_point(fresh, p, m, v, SCENARIO) for p, m, v in POINTS]
    assert [r["status"] for r in rows_reused] == ["ok", "ok", "failed", "ok", "ok"]
    for a, b in zip(rows_reused, rows_fresh):
        assert same_row(a, b), (a, b)
    assert same_row(rows_reused[0], rows_reused[4])


def test_reset_series_equal_fresh_series(archives):
    params = [("controller.mode", 2.0), ("plant.m1", 0.09)]
    fresh = run_series(*archives, params, step=1e-3, stop=0.2, disturbance=(0.0, 0.01))
    with Rig(*archives) as rig:
        rig.series([("plant.m2", 0.05)], 1e-3, 0.2)
        again = rig.series(params, 1e-3, 0.2, (0.0, 0.01))
    assert fresh.time.shape == (201,) and fresh.time[-1] == 0.2
    for name in ("time", "theta", "tau"):
        assert np.array_equal(getattr(fresh, name), getattr(again, name)), name


def test_disturbance_moves_the_plant_not_the_recorded_torque(archives):
    calm = run_series(*archives, {}, stop=0.05)
    pushed = run_series(*archives, {}, stop=0.05, disturbance=(0.0, 0.05))
    # The recorded torque at t = 0 is the controller's (same angles, same torque) ...
    assert np.array_equal(calm.tau[0], pushed.tau[0])
    # ... while the plant felt the extra torque on joint 2.
    assert not np.array_equal(calm.theta[:, 1], pushed.theta[:, 1])


def test_refused_parameter_reports_the_fmu_message(archives):
    with Rig(*archives) as rig:
        row = run_point(rig, 7, "pid", (("controller.lambda1", -0.01),), SCENARIO)
    assert row["status"] == "failed"
    assert "lambda1" in row["message"] and "below min" in row["message"]
    assert row["message"].startswith("controller: fmi2SetReal")
    assert math.isnan(row["rise_time_1"]) and row["point"] == 7 and row["mode"] == "pid"
