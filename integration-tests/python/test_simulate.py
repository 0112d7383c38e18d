"""`fmpy.simulate_fmu` on the plant (docs/design/fmi2-export.md §6, §13).

FMPy computes `t_next = start + (n+1)·Δ` and, because the FMU declares
canHandleVariableCommunicationStepSize, cuts the last interval to stopTime; `h = t_next - t`
carries round-off noise. The FMU must follow all of that.
"""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import fmi2LastSuccessfulTime

from scara_sweep.fmpy_master import PLANT_OUTPUTS

TORQUE = {"tau1": 0.01, "tau2": -0.005}


def tip(l1, l2, th1, th2):
    """Arm-tip position of eqs (5), (6)."""
    return (2 * l1 * math.sin(th1) + 2 * l2 * math.sin(th2),
            2 * l1 * math.cos(th1) + 2 * l2 * math.cos(th2))


def assert_finite(result):
    for n in ("time", *PLANT_OUTPUTS):
        assert np.all(np.isfinite(result[n])), n


def test_defaults(plant_fmu, table2):
    r = simulate_fmu(str(plant_fmu))
    assert r.dtype.names == ("time", *PLANT_OUTPUTS)
    # DefaultExperiment 0..1 s, stepSize 1 ms: 1000 steps plus the initial row.
    assert len(r) == 1001
    assert np.array_equal(r["time"], np.arange(1001) * 1e-3)
    assert abs(r["time"][-1] - 1.0) <= 1e-12
    assert_finite(r)
    # Zero torque, at rest at theta = 0: nothing moves, the tip is at (0, 2 l1 + 2 l2).
    for n in ("theta1", "theta2", "omega1", "omega2", "x"):
        assert np.all(r[n] == 0.0), n
    assert np.all(r["y"] == 2 * table2["l1"] + 2 * table2["l2"])


@pytest.fixture(scope="module")
def reference_1ms(plant_fmu):
    return simulate_fmu(str(plant_fmu), start_values=TORQUE, output_interval=1e-3)


@pytest.mark.parametrize("interval", [0.0007, 0.003, 0.013, 0.1])
def test_odd_output_intervals(plant_fmu, reference_1ms, interval):
    fmu_times = []

    def step_finished(time, recorder):
        # The FMU's own clock after each step agrees with the master's.
        fmu_times.append((time, recorder.fmu.getRealStatus(fmi2LastSuccessfulTime)))
        return True

    r = simulate_fmu(str(plant_fmu), start_values=TORQUE, output_interval=interval,
                     step_finished=step_finished)
    n_steps = math.ceil(1.0 / interval - 1e-9)
    assert len(r) == n_steps + 1
    assert r["time"][0] == 0.0
    assert abs(r["time"][-1] - 1.0) <= 1e-12
    dt = np.diff(r["time"])
    assert np.all(dt > 0)
    if not math.isclose(1.0 / interval, round(1.0 / interval)):
        # The last step is the partial one, cut to stopTime.
        assert dt[-1] < interval * (1 - 1e-6)
    assert_finite(r)
    assert len(fmu_times) == n_steps
    for t_master, t_fmu in fmu_times:
        assert abs(t_master - t_fmu) <= 1e-12
    # With the torque held constant, the trajectory does not depend on the communication
    # grid beyond the integrator's own error (far below 1e-9 rad at the default max_step).
    end = reference_1ms[-1]
    for n in PLANT_OUTPUTS:
        assert abs(r[n][-1] - end[n]) <= 1e-9, n


def test_start_values_for_parameters(plant_fmu, table2):
    sv = {"m2": 0.08, "theta1_start": 0.3, **TORQUE}
    r = simulate_fmu(str(plant_fmu), start_values=sv, output_interval=0.003)
    assert abs(r["time"][-1] - 1.0) <= 1e-12
    assert_finite(r)
    first = r[0]
    assert (first["theta1"], first["theta2"], first["omega1"], first["omega2"]) == (0.3, 0.0, 0.0, 0.0)
    x0, y0 = tip(table2["l1"], table2["l2"], 0.3, 0.0)
    assert math.isclose(first["x"], x0, rel_tol=1e-15) and math.isclose(first["y"], y0, rel_tol=1e-15)
    # m2 matters: the same torque on the default m2 gives another motion.
    default = simulate_fmu(str(plant_fmu), start_values={"theta1_start": 0.3, **TORQUE},
                           output_interval=0.003)
    assert abs(r["theta2"][-1] - default["theta2"][-1]) > 1e-3


def test_at_rest_with_start_angles(plant_fmu, table2):
    th1, th2 = 0.3, -0.7
    r = simulate_fmu(str(plant_fmu), start_values={"theta1_start": th1, "theta2_start": th2},
                     output_interval=0.013)
    assert abs(r["time"][-1] - 1.0) <= 1e-12
    # Zero torque from rest: an equilibrium (no gravity in the horizontal plane), exactly.
    assert np.all(r["theta1"] == th1) and np.all(r["theta2"] == th2)
    assert np.all(r["omega1"] == 0.0) and np.all(r["omega2"] == 0.0)
    x, y = tip(table2["l1"], table2["l2"], th1, th2)
    np.testing.assert_allclose(r["x"], x, rtol=1e-15, atol=0)
    np.testing.assert_allclose(r["y"], y, rtol=1e-15, atol=0)


def test_tip_position_along_a_motion(plant_fmu):
    """x, y follow eqs (5), (6) from the angles at every sample, also for other l1, l2."""
    l1, l2 = 0.09, 0.04
    r = simulate_fmu(str(plant_fmu), start_values={"l1": l1, "l2": l2, **TORQUE},
                     output_interval=0.01)
    for row in r:
        x, y = tip(l1, l2, row["theta1"], row["theta2"])
        assert math.isclose(row["x"], x, rel_tol=1e-14, abs_tol=1e-16)
        assert math.isclose(row["y"], y, rel_tol=1e-14, abs_tol=1e-16)


def test_input_event_between_grid_points(plant_fmu):
    """A torque step at t = 0.5005 from an input table: FMPy cuts the step at the event
    (variable step) and applies the new value after it. The plant rests until then, and the
    torque is constant after it, so the end state equals 0.4995 s of constant torque from rest."""
    signal = np.array(
        [(0.0, 0.0, 0.0), (0.5005, 0.0, 0.0), (0.5005, *TORQUE.values()), (1.0, *TORQUE.values())],
        dtype=[("time", np.float64), ("tau1", np.float64), ("tau2", np.float64)],
    )
    r = simulate_fmu(str(plant_fmu), input=signal, output_interval=1e-3)
    assert 0.5005 in r["time"]
    assert abs(r["time"][-1] - 1.0) <= 1e-12
    rest = r["time"] <= 0.5005
    assert np.all(r["theta1"][rest] == 0.0) and np.all(r["omega2"][rest] == 0.0)
    assert r["theta1"][~rest][0] > 0.0
    shifted = simulate_fmu(str(plant_fmu), start_values=TORQUE, stop_time=0.4995,
                           output_interval=0.0005)
    for n in PLANT_OUTPUTS:
        assert abs(r[n][-1] - shifted[n][-1]) <= 1e-9, n


def test_start_time_other_than_zero(plant_fmu):
    """The system is time-invariant: 0.5..1.3 s gives the motion of 0..0.8 s."""
    r = simulate_fmu(str(plant_fmu), start_values=TORQUE, start_time=0.5, stop_time=1.3,
                     output_interval=0.003)
    assert r["time"][0] == 0.5 and abs(r["time"][-1] - 1.3) <= 1e-12
    ref = simulate_fmu(str(plant_fmu), start_values=TORQUE, stop_time=0.8, output_interval=0.001)
    for n in PLANT_OUTPUTS:
        assert abs(r[n][-1] - ref[n][-1]) <= 1e-9, n


def test_long_run_with_default_interval(plant_fmu):
    """Over 10 s FMPy doubles the 1 ms stepSize while more than 1000 steps remain: 16 ms."""
    r = simulate_fmu(str(plant_fmu), start_values={"tau1": 0.001}, stop_time=10.0)
    assert len(r) == 626
    assert np.allclose(np.diff(r["time"]), 0.016, rtol=1e-9, atol=0)
    assert abs(r["time"][-1] - 10.0) <= 1e-12
    assert_finite(r)
