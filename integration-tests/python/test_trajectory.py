"""ScaraTrajectory through FMPy's own master: the reference angles it outputs put the arm's tip
on the path it outputs (forward kinematics, paper eqs 5-6, written here independently of the
FMU's code), the line ends where its parameters say, the circle closes, and a path out of
reach is refused at initialization. The trajectory driving the controller's reference in closed
loop with the plant (``fmpy_master.run_with_trajectory`` against `scara-master closed-loop
--trajectory`) is test_master_trajectory.py."""

from __future__ import annotations

import math

import pytest
from fmpy import simulate_fmu

from conftest import fmu_archive

ARCHIVE = fmu_archive("ScaraTrajectory")


def run(**start_values):
    return simulate_fmu(
        str(ARCHIVE),
        fmi_type="CoSimulation",
        stop_time=2.0,
        output_interval=1e-3,
        start_values=start_values,
        output=["theta1_ref", "theta2_ref", "omega1_ref", "omega2_ref", "x_ref", "y_ref"],
    )


def tip(l1, l2, th1, th2):
    return (
        2 * l1 * math.sin(th1) + 2 * l2 * math.sin(th2),
        2 * l1 * math.cos(th1) + 2 * l2 * math.cos(th2),
    )


@pytest.mark.parametrize("path", [1, 2, 3])
def test_angles_put_the_tip_on_the_path(path, table2):
    result = run(path=path)
    for row in result:
        x, y = tip(table2["l1"], table2["l2"], row["theta1_ref"], row["theta2_ref"])
        assert abs(x - row["x_ref"]) < 1e-12 and abs(y - row["y_ref"]) < 1e-12, row


def test_the_line_ends_at_its_end_point():
    result = run(path=2, x_end=0.15, y_end=0.12, t_start=0.2, duration=0.5)
    last = result[-1]
    assert abs(last["x_ref"] - 0.15) < 1e-12 and abs(last["y_ref"] - 0.12) < 1e-12
    assert last["omega1_ref"] == 0.0 and last["omega2_ref"] == 0.0


def test_the_circle_closes_at_its_start_point():
    result = run(path=3, period=0.8, turns=1.0, t_start=0.1)
    first, last = result[0], result[-1]
    assert abs(last["x_ref"] - first["x_ref"]) < 1e-12
    assert abs(last["y_ref"] - first["y_ref"]) < 1e-12
    # Half-way in time is half-way round (the time law is symmetric): the tip is across the
    # centre (default: 2 cm left of the start point) from the start point.
    half = result[abs(result["time"] - 0.5).argmin()]
    cx, cy = first["x_ref"] - 0.02, first["y_ref"]
    assert half["x_ref"] == pytest.approx(2 * cx - first["x_ref"], abs=1e-9)
    assert half["y_ref"] == pytest.approx(2 * cy - first["y_ref"], abs=1e-9)


def test_a_path_out_of_reach_is_refused():
    # The message naming the time and the point is checked by the Rust tests; FMPy raises
    # on the error status of fmi2ExitInitializationMode.
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        run(path=2, x_end=0.40, y_end=0.14)
