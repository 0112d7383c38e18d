"""A small FMPy co-simulation master on ``fmpy.fmi2.FMU2Slave`` (fmi2-export.md §13).

It follows the design's master template: the FMU is loaded by name, parameters are set while
Instantiated, the communication points are non-cumulative (``t_k = start + k*h``, never
``t += h``) and every ``doStep`` failure surfaces as ``fmpy.fmi1.FMICallException``
(``.status``: 2 Discard, 3 Error).

``Slave`` wraps one instance; ``run_open_loop`` drives one plant with a torque function and
records its outputs in the same structured-array layout as ``fmpy.simulate_fmu`` (a ``time``
column, then the outputs in ``<ModelVariables>`` order). The coupled plant + controller loop
(Gauss-Seidel: controller reads theta, plant reads tau, both step) builds on the same
``Slave`` primitives.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence, Union

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException  # noqa: F401  (re-exported for the tests)
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime, fmi2Terminated

#: The plant's outputs, in <ModelVariables> order (the CSV columns of `scara-master`).
PLANT_OUTPUTS = ("theta1", "theta2", "omega1", "omega2", "x", "y")

Torque = Union[Callable[[float], Sequence[float]], Sequence[float]]


def load(path, name, unzipdir=None):
    """The design's ``load``: an un-instantiated ``FMU2Slave`` and ``{name: valueReference}``.

    ``unzipdir=None`` extracts into a fresh temporary directory (the caller removes it);
    a directory whose name has a space exercises the ``%20`` in the resource URI.
    """
    md = read_model_description(str(path))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=str(extract(str(path), unzipdir=unzipdir)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    return slave, {v.name: v.valueReference for v in md.modelVariables}


class Slave:
    """One FMI 2.0 Co-Simulation instance, addressed by variable name.

    Use as a context manager (or call ``close``): it frees the instance, which unloads the
    library, and removes the unzip directory if this object created it.
    """

    def __init__(self, path, name="plant", unzipdir=None, logging_on=False):
        self.path = Path(path)
        self.name = name
        self.model_description = read_model_description(str(path))
        self._own_dir = unzipdir is None
        self.fmu, self.vr = load(path, name, unzipdir)
        self.unzipdir = Path(self.fmu.unzipDirectory)
        self._instantiated = False
        try:
            self.fmu.instantiate(visible=False, callbacks=None, loggingOn=logging_on)
        except BaseException:
            self.close()
            raise
        self._instantiated = True

    # -- lifecycle -------------------------------------------------------------------------

    def setup(self, start=0.0, stop: float | None = None, tolerance=None):
        """``fmi2SetupExperiment``; ``stop=None`` leaves the stop time undefined."""
        self.fmu.setupExperiment(tolerance=tolerance, startTime=start, stopTime=stop)

    def initialize(self, parameters: Mapping[str, float] | None = None):
        """Set ``parameters`` (while Instantiated), then enter and exit initialization mode."""
        if parameters:
            self.set(parameters)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def do_step(self, t: float, h: float, no_set_prior=True):
        self.fmu.doStep(t, h, noSetFMUStatePriorToCurrentPoint=no_set_prior)

    def terminate(self):
        self.fmu.terminate()

    def reset(self):
        self.fmu.reset()

    def close(self):
        if self._instantiated:
            self._instantiated = False
            self.fmu.freeInstance()  # also dlcloses the library
        if self._own_dir:
            shutil.rmtree(self.unzipdir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- values ----------------------------------------------------------------------------

    def set(self, values: Mapping[str, float]):
        names = list(values)
        self.fmu.setReal([self.vr[n] for n in names], [float(values[n]) for n in names])

    def get(self, names: Iterable[str]) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in names])

    def get_one(self, name: str) -> float:
        return self.get([name])[0]

    # -- status ----------------------------------------------------------------------------

    def terminated(self) -> bool:
        return self.fmu.getBooleanStatus(fmi2Terminated)

    def last_successful_time(self) -> float:
        return self.fmu.getRealStatus(fmi2LastSuccessfulTime)

    # -- FMU state -------------------------------------------------------------------------

    def get_state(self):
        return self.fmu.getFMUstate()

    def set_state(self, state):
        self.fmu.setFMUstate(state)

    def free_state(self, state):
        self.fmu.freeFMUstate(state)

    def serialize(self, state) -> bytes:
        return self.fmu.serializeFMUstate(state)

    def deserialize(self, data: bytes):
        return self.fmu.deSerializeFMUstate(data)

    # -- simulation ------------------------------------------------------------------------

    def record(self, t: float, outputs: Sequence[str]) -> tuple:
        return (t, *self.get(outputs))

    def step_open_loop(
        self,
        torque: Torque,
        h: float,
        k_start: int,
        k_stop: int,
        start: float = 0.0,
        outputs: Sequence[str] = PLANT_OUTPUTS,
    ) -> list[tuple]:
        """Steps ``k_start..k_stop`` (exclusive) at ``t_k = start + k*h``; one row per step,
        at ``t_{k+1}``, after the step. The torque at ``t_k`` is held over the step."""
        rows = []
        torque_at = torque if callable(torque) else (lambda _t, c=tuple(torque): c)
        for k in range(k_start, k_stop):
            t = start + k * h
            tau1, tau2 = torque_at(t)
            self.set({"tau1": tau1, "tau2": tau2})
            self.do_step(t, h)
            rows.append(self.record(start + (k + 1) * h, outputs))
        return rows

    def result(self, rows: list[tuple], outputs: Sequence[str] = PLANT_OUTPUTS) -> np.ndarray:
        """Rows as a structured array shaped like ``simulate_fmu``'s result."""
        dtype = [("time", np.float64)] + [(n, np.float64) for n in outputs]
        return np.array(rows, dtype=dtype)


def steps(start: float, stop: float, h: float) -> int:
    """The number of whole communication steps of ``h`` in ``[start, stop]``."""
    n = round((stop - start) / h)
    if not math.isclose(start + n * h, stop, rel_tol=0.0, abs_tol=1e-9 * max(1.0, abs(stop))):
        raise ValueError(f"h = {h} does not divide [{start}, {stop}]")
    return n


def run_open_loop(
    path,
    torque: Torque = (0.0, 0.0),
    parameters: Mapping[str, float] | None = None,
    h: float = 1e-3,
    stop: float = 1.0,
    start: float = 0.0,
    outputs: Sequence[str] = PLANT_OUTPUTS,
    name: str = "plant",
    unzipdir=None,
) -> np.ndarray:
    """Simulate the plant alone over ``[start, stop]`` with fixed steps ``h``.

    ``torque`` is a pair ``(tau1, tau2)`` or a function ``t -> (tau1, tau2)`` sampled at each
    communication point and held over the step. Returns the initial row at ``start`` and one
    row per step, as a structured array with a ``time`` column and ``outputs``.
    """
    n = steps(start, stop, h)
    with Slave(path, name=name, unzipdir=unzipdir) as s:
        s.setup(start=start, stop=stop)
        s.initialize(parameters)
        rows = [s.record(start, outputs)]
        rows += s.step_open_loop(torque, h, 0, n, start=start, outputs=outputs)
        s.terminate()
        return s.result(rows, outputs)
