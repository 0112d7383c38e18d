"""The three-FMU run (ScaraTrajectory -> ScaraController's external reference -> loop with
ScaraPlant) under two masters: this package's FMU2Slave master (``fmpy_master.run_with_trajectory``)
and the Rust master `scara-master closed-loop --trajectory line|circle` (scara-master/).

Both make the same FMI calls in the same order on the same archives (parameters while
Instantiated, the controller's inputs set in Initialization Mode, Gauss-Seidel order
trajectory, controller, plant), so every column must agree bit for bit, as the two-FMU
closed loops of test_controller.py do in fact (that test allows 1e-12 rad). The independent
truth is the forward kinematics (paper eqs 5-6, written here, not taken from the FMUs): the
trajectory's reference angles put the tip on its reference point, and the plant's angles on
its tip, to 1e-12 m; and the plant starts at the trajectory's start pose.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import TABLE2, scara_master
from scara_sweep.fmpy_master import (TRAJECTORY_COLUMNS, run_with_trajectory,
                                     trajectory_run_parameters)

H, STOP = 1e-3, 1.2
N = round(STOP / H)

CASES = [
    ("line", {}),
    ("circle", {}),
    ("line", {"trajectory.duration": 0.4, "trajectory.x_end": 0.15}),
    ("circle", {"trajectory.theta1_start": -0.2, "trajectory.period": 0.8}),
]
IDS = ["line", "circle", "line-with-set", "circle-with-start-set"]


def trajectory_args(path: str, parameters: dict[str, float]) -> list[str]:
    """`scara-master closed-loop --trajectory path` with ``parameters`` as `--set`s."""
    args = ["closed-loop", "--trajectory", path, "--step", repr(H), "--stop", repr(STOP)]
    for name, value in parameters.items():
        args += ["--set", f"{name}={value!r}"]
    return args


def bits(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).view(np.uint64)


def tip(theta1: np.ndarray, theta2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics of Table 2's links: l1, l2 are the joint-to-centre-of-gravity
    distances, half the link lengths."""
    l1, l2 = TABLE2["l1"], TABLE2["l2"]
    return (2 * l1 * np.sin(theta1) + 2 * l2 * np.sin(theta2),
            2 * l1 * np.cos(theta1) + 2 * l2 * np.cos(theta2))


@pytest.fixture(scope="module", params=CASES, ids=IDS)
def runs(request, plant_fmu, controller_fmu, trajectory_fmu):
    """(path, parameters, ours, theirs) of one case: both masters' runs."""
    path, parameters = request.param
    archives = [plant_fmu, controller_fmu, trajectory_fmu]
    # The Rust master first: it rebuilds the archives if they are older than their sources.
    theirs = scara_master(archives, trajectory_args(path, parameters), TRAJECTORY_COLUMNS)
    ours = run_with_trajectory(plant_fmu, controller_fmu, trajectory_fmu, path=path, h=H,
                               stop=STOP, parameters=parameters)
    return path, parameters, ours, theirs


def test_fmu2slave_master_agrees_with_rust_master_bit_for_bit(runs):
    path, parameters, ours, theirs = runs
    assert len(ours) == len(theirs) == N + 1
    assert ours.dtype.names == theirs.dtype.names == TRAJECTORY_COLUMNS
    np.testing.assert_allclose(ours["time"], np.arange(N + 1) * H, rtol=0, atol=1e-15)
    for n in TRAJECTORY_COLUMNS:
        assert np.all(np.isfinite(ours[n])), n
        differ = np.flatnonzero(bits(ours[n]) != bits(theirs[n]))
        assert differ.size == 0, (
            f"{path} {parameters}: {n} differs at {differ.size} rows, first t = "
            f"{ours['time'][differ[0]]}: {ours[n][differ[0]]!r} vs {theirs[n][differ[0]]!r}")


def test_reference_and_plant_tips_are_the_forward_kinematics_of_their_angles(runs):
    _, _, ours, _ = runs
    x_ref, y_ref = tip(ours["trajectory.theta1_ref"], ours["trajectory.theta2_ref"])
    np.testing.assert_allclose(x_ref, ours["trajectory.x_ref"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(y_ref, ours["trajectory.y_ref"], rtol=0, atol=1e-12)
    x, y = tip(ours["theta1"], ours["theta2"])
    np.testing.assert_allclose(x, ours["plant.x"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(y, ours["plant.y"], rtol=0, atol=1e-12)
    # The path is not trivial: the reference tip moves by more than a centimetre.
    assert math.hypot(np.ptp(ours["trajectory.x_ref"]), np.ptp(ours["trajectory.y_ref"])) > 0.01


def test_plant_starts_at_the_trajectorys_start_pose(runs):
    _, parameters, ours, _ = runs
    first = ours[0]
    for angle in ("theta1", "theta2"):
        assert first[angle] == first[f"trajectory.{angle}_ref"], angle
        given = parameters.get(f"trajectory.{angle}_start")
        if given is not None:
            assert first[angle] == given, angle


def test_run_parameters_refuse_what_the_rust_master_refuses(trajectory_fmu):
    with pytest.raises(ValueError, match="conflicts with trajectory.theta2_start"):
        trajectory_run_parameters(trajectory_fmu, "line", {"plant.theta2_start": 0.3})
    with pytest.raises(ValueError, match="controller.reference is set by the trajectory run"):
        trajectory_run_parameters(trajectory_fmu, "circle", {"controller.reference": 1})
    with pytest.raises(ValueError, match="expected one of"):
        trajectory_run_parameters(trajectory_fmu, "spiral")
