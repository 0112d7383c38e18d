"""The same FMU under three masters: this package's FMU2Slave master, FMPy's simulate_fmu and
the Rust master `scara-master` (the `fmi` crate's importer, scara-master/).

The fixed-step masters both step at t = k*h with the same h, so they must agree to
round-off (1e-12 rad); simulate_fmu's h = t_next - t carries noise, hence 1e-10.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import scara_master
from scara_sweep.fmpy_master import PLANT_OUTPUTS, run_open_loop

TAU1, TAU2, H, STOP = 0.01, -0.005, 0.001, 1.0
COLUMNS = ("time", *PLANT_OUTPUTS)


def open_loop_args(parameters: dict[str, float]) -> list[str]:
    args = ["open-loop", "--tau1", repr(TAU1), "--tau2", repr(TAU2), "--step", repr(H),
            "--stop", repr(STOP)]
    for name, value in parameters.items():
        args += ["--set", f"{name}={value!r}"]
    return args


def assert_same_run(a, b, atol, what):
    assert len(a) == len(b), f"{what}: {len(a)} vs {len(b)} rows"
    np.testing.assert_allclose(a["time"], b["time"], rtol=0, atol=1e-12, err_msg=what)
    for n in PLANT_OUTPUTS:
        np.testing.assert_allclose(a[n], b[n], rtol=0, atol=atol, err_msg=f"{what}: {n}")


@pytest.mark.parametrize(
    "parameters",
    [{}, {"m2": 0.08, "theta1_start": 0.3, "omega2_start": -0.5}],
    ids=["defaults", "with-set"],
)
def test_fmu2slave_master_agrees_with_rust_master(plant_fmu, parameters):
    # The Rust master first: it rebuilds the archive if it is older than its sources.
    theirs = scara_master([plant_fmu], open_loop_args(parameters), COLUMNS)
    ours = run_open_loop(plant_fmu, (TAU1, TAU2), parameters, h=H, stop=STOP)
    assert len(theirs) == round(STOP / H) + 1
    # Non-cumulative time: the row after the step from t_k = k*h is labelled t_k + h.
    assert theirs["time"][0] == 0.0
    assert np.array_equal(theirs["time"][1:], np.arange(len(theirs) - 1) * H + H)
    assert_same_run(ours, theirs, 1e-12, "FMU2Slave vs scara-master")


def test_simulate_fmu_agrees_with_fmu2slave_master(plant_fmu):
    ours = run_open_loop(plant_fmu, (TAU1, TAU2), h=H, stop=STOP)
    assert np.array_equal(ours["time"], np.arange(1001) * H)
    sim = simulate_fmu(str(plant_fmu), start_values={"tau1": TAU1, "tau2": TAU2},
                       output_interval=H, stop_time=STOP)
    assert_same_run(sim, ours, 1e-10, "simulate_fmu vs FMU2Slave")
    # The motion is not trivial: both joints move by more than 0.5 rad.
    assert abs(ours["theta1"][-1]) > 0.5 and abs(ours["theta2"][-1]) > 0.5
