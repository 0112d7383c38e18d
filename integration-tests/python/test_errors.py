"""Error behaviour through FMPy (docs/design/fmi2-export.md §2, §5, §6, §8).

FMPy raises `FMICallException` for any status above Warning: `.status` 2 is Discard,
3 is Error. The FMU logs the errors through FMPy's default logger (pytest captures it).
"""

import math
from contextlib import contextmanager

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Discard, fmi2Error

from scara_sweep.fmpy_master import PLANT_OUTPUTS, Slave

H = 1e-3


def started(path, stop=1.0, parameters=None):
    s = Slave(path)
    s.setup(0.0, stop)
    s.initialize(parameters)
    return s


@contextmanager
def raises_status(status):
    """pytest.raises for an FMICallException with the given status."""
    with pytest.raises(FMICallException) as info:
        yield info
    assert info.value.status == status, str(info.value)


def test_do_step_past_stop_time_is_an_error(plant_fmu):
    with started(plant_fmu, stop=1.0) as s:
        s.step_open_loop((0.0, 0.0), H, 0, 1000)
        with raises_status(fmi2Error):
            s.do_step(1.0, H)
        # The instance is now in Error: only Reset and FreeInstance remain legal.
        with raises_status(fmi2Error):
            s.terminate()
        s.reset()  # back to Instantiated: a full run works again
        s.setup(0.0, 1.0)
        s.initialize()
        s.step_open_loop((0.0, 0.0), H, 0, 10)


def test_step_overshooting_stop_time_is_an_error(plant_fmu):
    with started(plant_fmu, stop=0.1) as s:
        s.step_open_loop((0.0, 0.0), H, 0, 99)
        with raises_status(fmi2Error):
            s.do_step(99 * H, 2 * H)


def test_do_step_at_the_wrong_time_is_an_error(plant_fmu):
    with started(plant_fmu) as s:
        s.do_step(0.0, H)
        with raises_status(fmi2Error):
            s.do_step(0.5, H)


def test_setting_an_output_is_an_error(plant_fmu):
    # While Instantiated ...
    with Slave(plant_fmu) as s:
        with raises_status(fmi2Error):
            s.set({"theta1": 0.1})
    # ... and while stepping.
    with started(plant_fmu) as s:
        s.do_step(0.0, H)
        with raises_status(fmi2Error):
            s.set({"x": 0.1})


def test_setting_a_fixed_parameter_after_initialization_is_an_error(plant_fmu):
    with started(plant_fmu) as s:
        with raises_status(fmi2Error):
            s.set({"m2": 0.08})


@pytest.mark.parametrize(
    "name, value",
    [("m1", -1.0), ("h2", -0.1), ("max_step", 0.0), ("theta1_start", math.inf),
     ("omega2_start", math.nan), ("tau1", math.nan)],
)
def test_invalid_values_are_rejected(plant_fmu, name, value):
    with Slave(plant_fmu) as s:
        s.setup(0.0, 1.0)
        with raises_status(fmi2Error):
            s.set({name: value})


def test_invalid_input_while_stepping_is_rejected(plant_fmu):
    with started(plant_fmu) as s:
        s.do_step(0.0, H)
        with raises_status(fmi2Error):
            s.set({"tau2": math.inf})


def test_corrupt_serialized_state_is_rejected(plant_fmu):
    with started(plant_fmu) as s:
        s.do_step(0.0, H)
        state = s.get_state()
        data = s.serialize(state)
        s.free_state(state)
    for bad in (b"", data[:-1], data + b"\0", bytes([data[0] ^ 0xFF]) + data[1:]):
        with Slave(plant_fmu) as r:
            with raises_status(fmi2Error):
                r.deserialize(bad)


def test_huge_torque_discards_and_terminates(plant_fmu):
    k_fail = 100
    with started(plant_fmu) as s:
        s.step_open_loop((0.01, -0.005), H, 0, k_fail)
        before = s.get(PLANT_OUTPUTS)
        t_fail = k_fail * H
        s.set({"tau1": 1e300})
        with raises_status(fmi2Discard):
            s.do_step(t_fail, H)
        assert s.terminated() is True
        assert s.last_successful_time() == t_fail
        # The outputs keep the last good values, bit for bit.
        after = s.get(PLANT_OUTPUTS)
        assert np.array_equal(np.array(before).view(np.uint64), np.array(after).view(np.uint64))
        assert all(math.isfinite(v) for v in after)
        # StepFailed: no further step.
        with raises_status(fmi2Error):
            s.do_step(t_fail, H)
    # A Discard on the first step; Terminate is legal in StepFailed.
    with started(plant_fmu) as s:
        s.set({"tau1": 1e300})
        with raises_status(fmi2Discard):
            s.do_step(0.0, H)
        assert s.terminated() is True
        assert s.last_successful_time() == 0.0
        s.terminate()


def test_simulate_fmu_stops_at_the_discard(plant_fmu):
    """FMPy reads Terminated and LastSuccessfulTime after a Discard and ends the run there."""
    r = simulate_fmu(str(plant_fmu), start_values={"tau1": 1e300})
    assert len(r) == 2
    assert list(r["time"]) == [0.0, 0.0]
    assert all(np.all(np.isfinite(r[n])) for n in PLANT_OUTPUTS)
