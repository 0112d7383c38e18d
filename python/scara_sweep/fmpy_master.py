"""The project's FMPy co-simulation master on ``fmpy.fmi2.FMU2Slave`` / ``fmpy.fmi3.FMU3Slave``,
and its Model Exchange loop on ``fmpy.fmi2.FMU2Model`` / ``fmpy.fmi3.FMU3Model``
(docs/design/fmi2-export.md §13).

It follows the design's master template: the FMU is loaded by name, parameters are set while
Instantiated, the communication points are non-cumulative (``t_k = start + k*h``, never
``t += h``) and every failed call surfaces as ``fmpy.fmi1.FMICallException`` (``.status``:
2 Discard, 3 Error).

One coupling code for both FMI versions: ``Slave`` and ``Model`` read ``fmiVersion`` of each
archive's modelDescription.xml and call the ABI of that version (``Api``: ``FMI2`` or
``FMI3``, the only place that names an ABI's functions); everything above them (``simulate``,
``simulate_me``, ``initialize``) is the same code for an FMI 2.0 and an FMI 3.0 archive, call
for call. What differs, and how it is mapped:

- FMI 2.0 ``fmi2SetupExperiment`` then ``fmi2EnterInitializationMode``; FMI 3.0 has one
  ``fmi3EnterInitializationMode(tolerance, startTime, stopTime)``: ``setup`` keeps the
  experiment and ``enter_initialization`` passes it;
- the variable types (``Real``/``Integer``/``Enumeration``/``Boolean`` against
  ``Float64``/``Int32``/``Enumeration``/``Boolean``; an FMI 3.0 Enumeration is accessed
  with ``fmi3GetInt64``/``fmi3SetInt64``);
- ``fmi3DoStep``'s out-arguments (``DoStepResult``: ``terminated`` and
  ``last_successful_time`` read them; FMI 2.0 asks ``fmi2GetBooleanStatus`` /
  ``fmi2GetRealStatus``); FMI 3.0 Co-Simulation is instantiated without event mode and
  without early return;
- the FMU state functions' names, ``fmi3GetContinuousStateDerivatives`` and
  ``fmi3UpdateDiscreteStates`` for ``fmi2GetDerivatives`` and ``fmi2NewDiscreteStates``.

The coupled system is not written here: ``simulate`` couples the components of a
``system.System``, read from the shipped ``.ssp`` (``ScaraRobot.ssp``: plant and controller;
``ScaraTrajectory.ssp``: with the trajectory), and moves the values of its connections, each
by one get on its source and one set on its destination, in the SSD's order. Value
references are looked up by name in each archive's modelDescription.xml (FMI 3.0 archives
have the same names and value references, and the independent variable ``time`` besides).

- ``Slave`` wraps one instance; ``run_open_loop`` drives one plant with a torque function and
  records its outputs in the layout of ``fmpy.simulate_fmu`` (a ``time`` column, then the
  outputs in ``<ModelVariables>`` order).
- ``simulate`` runs a system with one of ``ALGORITHMS``, row for row what the Rust master's
  ``simulate_scenario`` (scara-master/src/master.rs) computes: Gauss-Seidel (for each
  component of ``gauss_seidel_order``, the connections into it, then every component
  steps), Jacobi (every source read, then every input set) or staggered (one component after
  the other in ``order``, each set from the others' outputs after their last step, then
  stepped and read).
- ``run_coupled`` is ``simulate`` on ScaraRobot (``COUPLED_COLUMNS``);
  ``run_with_trajectory`` on ScaraTrajectory (``scara-master closed-loop --trajectory
  line|circle``: the controller's inputs set in Initialization Mode, ``TRAJECTORY_COLUMNS``).
  Both agree with the Rust master to rounding (in practice bit for bit).
- ``Model`` wraps one Model Exchange instance; ``simulate_me`` runs a system through Model
  Exchange (the plant's ODE integrated by SciPy's DOP853 between the time events of the
  controller and the trajectory, the feedthrough resolved at each event); ``run_coupled_me``
  and ``run_with_trajectory_me`` are it on ScaraRobot and ScaraTrajectory, row for row the
  Gauss-Seidel runs above up to the integrator's tolerance (SciPy is imported only there).
"""

from __future__ import annotations

import contextlib
import math
import shutil
import time as _time
from ctypes import POINTER, byref, c_double
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException  # noqa: F401  (re-exported for the tests)
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2LastSuccessfulTime, fmi2Terminated
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3Boolean, fmi3Float64

from . import system as systems
from .system import System

#: The plant's outputs, in <ModelVariables> order (the CSV columns of `scara-master`).
PLANT_OUTPUTS = ("theta1", "theta2", "omega1", "omega2", "x", "y")
#: The columns of a coupled run (`scara-master closed-loop`): angles and torques at t_k.
COUPLED_COLUMNS = ("time", "theta1", "theta2", "tau1", "tau2")
#: The columns `--trajectory` adds after the torques (`TRAJECTORY_COLUMNS` of
#: scara-master/src/cli.rs): the reference tip and angles, then the plant's tip.
TRAJECTORY_EXTRA_COLUMNS = ("trajectory.x_ref", "trajectory.y_ref", "trajectory.theta1_ref",
                            "trajectory.theta2_ref", "plant.x", "plant.y")
#: The columns of a three-FMU run (`scara-master closed-loop --trajectory line|circle`).
TRAJECTORY_COLUMNS = COUPLED_COLUMNS + TRAJECTORY_EXTRA_COLUMNS
#: ScaraTrajectory's `path` per `--trajectory` name (the Rust master's command line).
TRAJECTORY_PATHS = {"line": 2, "circle": 3}
#: The coupled master's algorithms (`scara-master closed-loop --algorithm`).
ALGORITHMS = ("gauss-seidel", "jacobi", "staggered")
#: What happens in Initialization Mode (``simulate``): nothing is exchanged (the Rust
#: master); a Jacobi exchange of every connection per component (libcosim, Ecos); or none
#: and every connected input 0.0 over the first step (FMPy's ``simulate_ssp``).
INITIALIZATIONS = ("none", "jacobi", "zero")

Torque = Union[Callable[[float], Sequence[float]], Sequence[float]]


#: The interfaces ``load`` instantiates: Co-Simulation (``FMU2Slave``, ``FMU3Slave``) and
#: Model Exchange (``FMU2Model``, ``FMU3Model``).
INTERFACES = ("cs", "me")


@dataclass(frozen=True)
class Api:
    """What one FMI version's ABI is called, as FMPy wraps it: the classes per interface, the
    getter and setter per variable type with the Python type of its values, and the names of
    the calls that differ between FMI 2.0 and FMI 3.0 (the module docstring)."""

    version: str
    classes: Mapping[str, type]
    #: Variable type -> (FMPy getter, FMPy setter, float | int | bool).
    accessors: Mapping[str, tuple[str, str, type]]
    get_state: str
    set_state: str
    free_state: str
    serialize: str
    deserialize: str
    derivatives: str
    update_discrete_states: str

    def kind(self, variable_type: str) -> type:
        """The Python type of a variable type's values; ``TypeError`` for types the master
        does not move (String)."""
        try:
            return self.accessors[variable_type][2]
        except KeyError:
            raise TypeError(f"FMI {self.version}: {variable_type} variables are not "
                            "supported") from None


FMI2 = Api(
    version="2.0",
    classes={"cs": FMU2Slave, "me": FMU2Model},
    accessors={"Real": ("getReal", "setReal", float),
               "Integer": ("getInteger", "setInteger", int),
               "Enumeration": ("getInteger", "setInteger", int),
               "Boolean": ("getBoolean", "setBoolean", bool)},
    get_state="getFMUstate", set_state="setFMUstate", free_state="freeFMUstate",
    serialize="serializeFMUstate", deserialize="deSerializeFMUstate",
    derivatives="getDerivatives", update_discrete_states="newDiscreteStates",
)
FMI3 = Api(
    version="3.0",
    classes={"cs": FMU3Slave, "me": FMU3Model},
    accessors={"Float64": ("getFloat64", "setFloat64", float),
               "Int32": ("getInt32", "setInt32", int),
               "Int64": ("getInt64", "setInt64", int),
               # FMI 3.0 accesses an Enumeration with fmi3GetInt64 / fmi3SetInt64.
               "Enumeration": ("getInt64", "setInt64", int),
               "Boolean": ("getBoolean", "setBoolean", bool)},
    get_state="getFMUState", set_state="setFMUState", free_state="freeFMUState",
    serialize="serializeFMUState", deserialize="deserializeFMUState",
    derivatives="getContinuousStateDerivatives", update_discrete_states="updateDiscreteStates",
)


def api(model_description) -> Api:
    """``FMI2`` or ``FMI3`` for a model description's ``fmiVersion`` (``"2.0"``, ``"3.x"``);
    ``ValueError`` for any other (FMI 1.0)."""
    version = model_description.fmiVersion or ""
    if version == "2.0":
        return FMI2
    if version.startswith("3."):
        return FMI3
    raise ValueError(f"fmiVersion {version!r}: this master runs FMI 2.0 and FMI 3.0 archives")


def load(path, name, unzipdir=None, interface="cs"):
    """The design's ``load``: an un-instantiated ``FMU2Slave``/``FMU3Slave``
    (``interface="cs"``) or ``FMU2Model``/``FMU3Model`` (``"me"``: the archive's
    ``<ModelExchange>``; ``ValueError`` if it has none), by the archive's ``fmiVersion``,
    and ``{name: valueReference}``.

    ``unzipdir=None`` extracts into a fresh temporary directory (the caller removes it);
    a directory whose name has a space exercises the ``%20`` in the resource URI.
    """
    if interface not in INTERFACES:
        raise ValueError(f"interface {interface!r}: expected one of {INTERFACES}")
    md = read_model_description(str(path))
    abi = api(md)
    kind = md.coSimulation if interface == "cs" else md.modelExchange
    if kind is None:
        element = "CoSimulation" if interface == "cs" else "ModelExchange"
        raise ValueError(f"{path} has no <{element}>")
    slave = abi.classes[interface](
        guid=md.guid,
        unzipDirectory=str(extract(str(path), unzipdir=unzipdir)),
        modelIdentifier=kind.modelIdentifier,
        instanceName=name,
    )
    return slave, {v.name: v.valueReference for v in md.modelVariables}


@dataclass(frozen=True)
class DoStepResult:
    """``fmi3DoStep``'s out-arguments (FMPy calls the first ``eventEncountered``)."""

    event_handling_needed: bool
    terminate_simulation: bool
    early_return: bool
    last_successful_time: float


class Slave:
    """One Co-Simulation instance (FMI 2.0 or FMI 3.0, by the archive's ``fmiVersion``:
    ``self.api``), addressed by variable name.

    Use as a context manager (or call ``close``): it frees the instance, which unloads the
    library, and removes the unzip directory if this object created it.
    """

    #: The interface ``load`` instantiates (``Model``: ``"me"``).
    INTERFACE = "cs"

    def __init__(self, path, name="plant", unzipdir=None, logging_on=False):
        self.path = Path(path)
        self.name = name
        self.model_description = read_model_description(str(path))
        #: The ABI of the archive's FMI version (``FMI2`` or ``FMI3``).
        self.api = api(self.model_description)
        self._own_dir = unzipdir is None
        self.fmu, self.vr = load(path, name, unzipdir, self.INTERFACE)
        self.types = {v.name: v.type for v in self.model_description.modelVariables}
        # name -> (getter, setter, float | int | bool) of its type (``Api.accessors``).
        self._access = {}
        for n, ty in self.types.items():
            if ty in self.api.accessors:
                getter, setter, kind = self.api.accessors[ty]
                self._access[n] = (getattr(self.fmu, getter), getattr(self.fmu, setter), kind)
        self.unzipdir = Path(self.fmu.unzipDirectory)
        self._instantiated = False
        #: FMI 3.0: the experiment of ``setup``, passed to ``fmi3EnterInitializationMode``.
        self._experiment: dict = {"tolerance": None, "startTime": 0.0, "stopTime": None}
        #: FMI 3.0: the out-arguments of the last ``fmi3DoStep`` (also when it failed).
        self.last_step: Optional[DoStepResult] = None
        try:
            if self.api is FMI2:
                self.fmu.instantiate(visible=False, callbacks=None, loggingOn=logging_on)
            else:
                # Co-Simulation without event mode and without early return (the defaults
                # of FMU3Slave.instantiate); Model Exchange has neither argument.
                self.fmu.instantiate(visible=False, loggingOn=logging_on)
        except BaseException:
            self.close()
            raise
        self._instantiated = True

    # -- lifecycle -------------------------------------------------------------------------

    def setup(self, start=0.0, stop: float | None = None, tolerance=None):
        """``fmi2SetupExperiment``; ``stop=None`` leaves the stop time undefined. FMI 3.0
        has no such call: the experiment is kept for ``fmi3EnterInitializationMode``."""
        if self.api is FMI2:
            self.fmu.setupExperiment(tolerance=tolerance, startTime=start, stopTime=stop)
        else:
            self._experiment = {"tolerance": tolerance, "startTime": start, "stopTime": stop}

    def initialize(self, parameters: Mapping[str, float] | None = None):
        """Set ``parameters`` (while Instantiated), then enter and exit initialization mode."""
        if parameters:
            self.set(parameters)
        self.enter_initialization()
        self.exit_initialization()

    def enter_initialization(self):
        """``fmi2EnterInitializationMode`` alone, for masters that set inputs there (FMI 3.0:
        ``fmi3EnterInitializationMode`` with the experiment of ``setup``)."""
        if self.api is FMI2:
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(**self._experiment)

    def exit_initialization(self):
        """``fmi2ExitInitializationMode`` / ``fmi3ExitInitializationMode``."""
        self.fmu.exitInitializationMode()

    def do_step(self, t: float, h: float, no_set_prior=True):
        """``fmi2DoStep`` / ``fmi3DoStep``; FMI 3.0 keeps the out-arguments in
        ``last_step`` (before a failure is raised, so that they can be read after it)."""
        if self.api is FMI2:
            self.fmu.doStep(t, h, noSetFMUStatePriorToCurrentPoint=no_set_prior)
            return
        event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
        last = fmi3Float64()
        try:
            self.fmu.fmi3DoStep(self.fmu.component, t, h, fmi3Boolean(no_set_prior),
                                byref(event), byref(terminate), byref(early), byref(last))
        finally:
            self.last_step = DoStepResult(event.value, terminate.value, early.value,
                                          last.value)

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

    def _accessor(self, name: str) -> tuple:
        try:
            return self._access[name]
        except KeyError:
            raise TypeError(f"{name}: {self.types[name]} variables are not supported") \
                from None

    def set(self, values: Mapping[str, float]):
        """Sets variables by name, with the setter of each one's type (``Api.accessors``):
        Real/Float64 as float, Integer/Int32 and Enumeration as int (the value must be
        integral), Boolean as bool; one call per type, in the order given within a type."""
        by_type: dict[str, list[str]] = {}
        for n in values:
            by_type.setdefault(self.types[n], []).append(n)
        for names in by_type.values():
            _, setter, kind = self._accessor(names[0])
            vrs = [self.vr[n] for n in names]
            if kind is float:
                setter(vrs, [float(values[n]) for n in names])
            elif kind is int:
                ints = [int(values[n]) for n in names]
                if any(i != values[n] for i, n in zip(ints, names)):
                    raise ValueError(f"non-integral value for {names}")
                setter(vrs, ints)
            else:
                setter(vrs, [bool(values[n]) for n in names])

    def get(self, names: Iterable[str]) -> list:
        """Reads variables by name: Real/Float64 as float (one call if all are), Integer,
        Int32 and Enumeration as int, Boolean as bool."""
        names = list(names)
        access = [self._accessor(n) for n in names]
        if names and all(a[2] is float for a in access):
            return access[0][0]([self.vr[n] for n in names])
        return [a[0]([self.vr[n]])[0] for a, n in zip(access, names)]

    def get_one(self, name: str) -> float:
        return self.get([name])[0]

    # -- status ----------------------------------------------------------------------------

    def terminated(self) -> bool:
        """``fmi2GetBooleanStatus(fmi2Terminated)``; FMI 3.0: the last ``fmi3DoStep``'s
        ``terminateSimulation``."""
        if self.api is FMI2:
            return self.fmu.getBooleanStatus(fmi2Terminated)
        if self.last_step is None:
            raise RuntimeError(f"{self.name}: no fmi3DoStep yet")
        return self.last_step.terminate_simulation

    def last_successful_time(self) -> float:
        """``fmi2GetRealStatus(fmi2LastSuccessfulTime)``; FMI 3.0: the last
        ``fmi3DoStep``'s ``lastSuccessfulTime``."""
        if self.api is FMI2:
            return self.fmu.getRealStatus(fmi2LastSuccessfulTime)
        if self.last_step is None:
            raise RuntimeError(f"{self.name}: no fmi3DoStep yet")
        return self.last_step.last_successful_time

    # -- FMU state -------------------------------------------------------------------------

    def get_state(self):
        return getattr(self.fmu, self.api.get_state)()

    def set_state(self, state):
        getattr(self.fmu, self.api.set_state)(state)

    def free_state(self, state):
        getattr(self.fmu, self.api.free_state)(state)

    def serialize(self, state) -> bytes:
        return getattr(self.fmu, self.api.serialize)(state)

    def deserialize(self, data: bytes):
        return getattr(self.fmu, self.api.deserialize)(data)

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


# -- the coupled system ----------------------------------------------------------------------

def feedthrough(archive) -> dict[str, set[str]]:
    """``{output: the inputs it depends on directly}`` of an archive's
    ``<ModelStructure><Outputs>`` (an output without a ``dependencies`` list depends on
    every input, FMI 2.0 §2.2.8)."""
    md = read_model_description(str(archive))
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    out: dict[str, set[str]] = {}
    for u in md.outputs:
        deps = u.dependencies
        out[u.variable.name] = inputs if deps is None else {d.name for d in deps} & inputs
    return out


def gauss_seidel_order(system: System, archives: Mapping[str, Path]) -> tuple[str, ...]:
    """The order in which a Gauss-Seidel master feeds and steps the components: first those
    nothing feeds (their outputs at t_k are there already), then the others so that a
    component whose connected output depends directly on its inputs (the controller's
    torques on the angles, its ``<ModelStructure>``) comes before the components it feeds;
    ties in the SSD's order. ScaraRobot: controller, plant; ScaraTrajectory: trajectory,
    controller, plant (``GAUSS_SEIDEL_ORDER*`` of scara-master/src/master.rs).
    ``ValueError`` for an algebraic loop."""
    comps = list(system.components)
    fed = {c.destination for c in system.connections}
    deps = {c: feedthrough(archives[c]) for c in comps}
    before: dict[str, set[str]] = {c: set() for c in comps}
    for c in system.connections:
        if deps[c.source].get(c.output):
            before[c.destination].add(c.source)
    order = [c for c in comps if c not in fed]
    rest = [c for c in comps if c in fed]
    while rest:
        ready = [c for c in rest if before[c] <= set(order)]
        if not ready:
            raise ValueError(f"{system.name}: an algebraic loop among {rest}")
        order.append(ready[0])
        rest.remove(ready[0])
    return tuple(order)


def staggered_orders(system: System, archives: Mapping[str, Path]) -> list[tuple[str, ...]]:
    """Every order of the components for a staggered master, the Gauss-Seidel order first."""
    import itertools

    first = gauss_seidel_order(system, archives)
    return [first] + [p for p in itertools.permutations(first) if p != first]


@dataclass
class Coupled:
    """The rows of a ``simulate`` run (a structured array, one column per ``columns``) and
    the wall time of its communication loop [s] (instantiation and initialization not
    included)."""

    rows: np.ndarray
    loop_seconds: float


def initialize(instances, per, order, init_inputs, system: System, transfer, t_stop,
               exchange=None) -> None:
    """The initialization both loops share (CS and ME): the parameter values `per` of each
    component set while Instantiated; `fmi2SetupExperiment` (start 0, stop `t_stop`) and
    `fmi2EnterInitializationMode` in `order`; the links into `init_inputs` moved with
    `transfer`; `exchange()` once per component if given (a Jacobi exchange in Initialization
    Mode); `fmi2ExitInitializationMode` in `order` (FMI 3.0: the experiment goes with
    `fmi3EnterInitializationMode`, ``Slave.setup``)."""
    for comp, values in per.items():
        if values:
            instances[comp].set(values)
    for comp in order:
        instances[comp].setup(0.0, t_stop)
        instances[comp].enter_initialization()
    for comp in init_inputs:
        for link in system.into(comp):
            transfer(link)
    if exchange is not None:
        for _ in order:
            exchange()
    for comp in order:
        instances[comp].exit_initialization()


def simulate(
    system: System,
    archives: Mapping[str, Path],
    points: Sequence[tuple[float, Optional[float]]],
    columns: Sequence[tuple[str, str, str]],
    parameters: Union[Mapping[str, float], Sequence[tuple[str, float]], None] = None,
    algorithm: str = "gauss-seidel",
    order: Sequence[str] | None = None,
    initialization: str = "none",
    init_inputs: Sequence[str] = (),
    stop: Optional[float] = None,
) -> Coupled:
    """Runs ``system`` on the ``archives`` (``{component: .fmu}``) over the communication
    points ``points`` (``(t_k, h_k)``; ``h_k = None`` for the last point, which is recorded
    and not stepped) with ``algorithm`` (one of ``ALGORITHMS``).

    - Parameters ``<component>.<variable>`` (``System.split``) are set while Instantiated,
      component by component in the SSD's order. Every component is set up (``0``,
      ``stop``, default the last point) and enters Initialization Mode, in
      ``gauss_seidel_order``; the connections into the components of ``init_inputs`` are
      moved there (the Rust master's three-FMU run: the controller starts at rest at its
      inputs), and with ``initialization="jacobi"`` every connection once per component,
      Jacobi (libcosim, Ecos); then all exit it, in the same order. ``"zero"``: every
      connected input is then set to 0.0 and the exchange at t_0 is skipped (FMPy's
      ``simulate_ssp``: the inputs hold 0.0 over the first step).
    - At each t_k, Gauss-Seidel: the connections into each component of
      ``gauss_seidel_order`` in turn, each read from its source now; then a row; Jacobi: a
      row, then every source read, then every input set (no component sees another's new
      inputs); then every component steps over ``[t_k, t_k + h_k]``, in
      ``gauss_seidel_order``. Staggered: each component of ``order`` (default the
      Gauss-Seidel order) in turn gets the values its sources had after their last step
      (after initialization: their initial outputs), is stepped and read; the row is taken
      at the turn of the first column's component, when it has its inputs, before its step.
    - ``columns``: ``(column name, component, variable)``; an input connected from a source
      is recorded as the value it is given (its source's output: read then, or for the
      staggered master the value it was just given). Consecutive variables of one component
      are read with one call.

    Every component is terminated (in ``gauss_seidel_order``) and freed."""
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm {algorithm!r}: expected one of {ALGORITHMS}")
    if initialization not in INITIALIZATIONS:
        raise ValueError(f"initialization {initialization!r}: expected one of "
                         f"{INITIALIZATIONS}")
    if order is not None and algorithm != "staggered":
        raise ValueError("an order is for the staggered algorithm only")
    gs = gauss_seidel_order(system, archives)
    if order is not None:
        order = tuple(order)
        if sorted(order) != sorted(gs):
            raise ValueError(f"order {order!r}: expected each of {gs} once")
    stagger_order = order or gs
    per = system.split(parameters)
    links = system.connections
    source_of = {(c.destination, c.input): c for c in links}
    # Each column resolved to where its value is read: (component, variable, link or None).
    reads = []
    for _, comp, var in columns:
        link = source_of.get((comp, var))
        reads.append((link.source, link.output, link) if link else (comp, var, None))
    t_stop = stop if stop is not None else points[-1][0]

    with contextlib.ExitStack() as stack:
        slaves = {c: stack.enter_context(Slave(archives[c], name=c)) for c in system.components}

        def transfer(link) -> None:
            slaves[link.destination].set({link.input: slaves[link.source].get_one(link.output)})

        def jacobi_exchange() -> None:
            values = [slaves[c.source].get_one(c.output) for c in links]
            for c, v in zip(links, values):
                slaves[c.destination].set({c.input: v})

        def gauss_seidel_exchange() -> None:
            for comp in gs:
                for link in system.into(comp):
                    transfer(link)

        def row(t: float, buffered: Optional[Mapping] = None) -> tuple:
            values: list[float] = []
            i = 0
            while i < len(reads):
                comp, var, link = reads[i]
                if buffered is not None and link is not None:
                    values.append(buffered[link])
                    i += 1
                    continue
                j = i
                while j < len(reads) and reads[j][0] == comp and \
                        (buffered is None or reads[j][2] is None):
                    j += 1
                values.extend(slaves[comp].get([r[1] for r in reads[i:j]]))
                i = j
            return (t, *values)

        initialize(slaves, per, gs, init_inputs, system, transfer, t_stop,
                   jacobi_exchange if initialization == "jacobi" else None)
        if initialization == "zero":
            for c in links:
                slaves[c.destination].set({c.input: 0.0})

        rows = []
        start = _time.perf_counter()
        if algorithm == "staggered":
            outputs = {c: slaves[c.source].get_one(c.output) for c in links}
            recorder = reads[0][2].destination if reads[0][2] else reads[0][0]
            for t, hk in points:
                for comp in stagger_order:
                    for link in system.into(comp):
                        slaves[comp].set({link.input: outputs[link]})
                    if comp == recorder:
                        rows.append(row(t, outputs))
                    if hk is not None:
                        slaves[comp].do_step(t, hk)
                        for c in links:
                            if c.source == comp:
                                outputs[c] = slaves[comp].get_one(c.output)
        else:
            for k, (t, hk) in enumerate(points):
                if algorithm == "jacobi":
                    rows.append(row(t))
                    if not (k == 0 and initialization == "zero"):
                        jacobi_exchange()
                else:
                    gauss_seidel_exchange()
                    rows.append(row(t))
                if hk is not None:
                    for comp in gs:
                        slaves[comp].do_step(t, hk)
        seconds = _time.perf_counter() - start
        for comp in gs:
            slaves[comp].terminate()
    dtype = [("time", np.float64)] + [(name, np.float64) for name, _, _ in columns]
    return Coupled(np.array(rows, dtype=dtype), seconds)


#: The columns of a plant + controller run: the plant's angles at t_k and the torques it is
#: given (the controller's) for its step from t_k.
COUPLED_RECORD = (("theta1", "plant", "theta1"), ("theta2", "plant", "theta2"),
                  ("tau1", "plant", "tau1"), ("tau2", "plant", "tau2"))
#: With the trajectory: its reference tip and angles, then the plant's tip.
TRAJECTORY_RECORD = COUPLED_RECORD + tuple(
    (column, *column.split(".", 1)) for column in TRAJECTORY_EXTRA_COLUMNS)


def uniform_points(h: float, stop: float) -> list[tuple[float, Optional[float]]]:
    """``(k*h, h)`` for k = 0..n-1 and the last point ``(n*h, None)`` (h divides stop)."""
    n = steps(0.0, stop, h)
    return [(k * h, h) for k in range(n)] + [(n * h, None)]


def run_coupled(
    plant_path,
    controller_path,
    h: float = 1e-3,
    stop: float = 1.0,
    parameters: Mapping[str, float] | None = None,
    algorithm: str = "gauss-seidel",
    order: Sequence[str] | None = None,
    initialization: str = "none",
    system: System | None = None,
) -> np.ndarray:
    """Plant and controller in closed loop from 0 to ``stop`` with fixed steps ``h``:
    ``simulate`` on ScaraRobot (``system``, default the ScaraRobot.ssp found for the plant's
    archive directory, ``system.ssp_dir``), at ``t_k = k*h`` up to ``stop``. ``parameters``
    are ``plant.<name>`` / ``controller.<name>``. Each row ``(t_k, theta1, theta2, tau1,
    tau2)``: the angles at t_k and the torques the plant is given for its step from t_k
    (staggered: those it was given at its turn). Columns: ``COUPLED_COLUMNS``."""
    system = system or systems.load(systems.ROBOT, Path(plant_path).parent)
    archives = {"plant": Path(plant_path), "controller": Path(controller_path)}
    return simulate(system, archives, uniform_points(h, stop), COUPLED_RECORD, parameters,
                    algorithm=algorithm, order=order, initialization=initialization,
                    stop=stop).rows


def trajectory_run_parameters(
    trajectory_path, path: str, parameters: Mapping[str, float] | None = None,
    system: System | None = None,
) -> dict[str, float]:
    """The parameters of a three-FMU run, as `scara-master closed-loop --trajectory path`
    derives them (``ClosedLoop::collect`` and ``start_on_the_path`` in scara-master/src/cli.rs):
    ``trajectory.path`` (``TRAJECTORY_PATHS``) and the controller's values of
    ScaraTrajectory.ssp's bound set (``controller.reference = 2``, the external inputs),
    then ``parameters``, then the plant's ``theta1_start``/``theta2_start`` set to the
    trajectory's (``trajectory.theta*_start`` if given, else its start values in the
    trajectory's modelDescription.xml), so that the robot starts at rest on the path.

    Raises ``ValueError`` for an unknown ``path``, for ``trajectory.path`` or a controller
    value of that set in ``parameters`` (the run sets them), and for a plant start angle
    that differs from the trajectory's (the Rust master refuses those too)."""
    if path not in TRAJECTORY_PATHS:
        raise ValueError(f"trajectory {path!r}: expected one of {sorted(TRAJECTORY_PATHS)}")
    system = system or systems.load(systems.TRAJECTORY, Path(trajectory_path).parent)
    (bound,) = system.bound_sets
    controller = {k: v for k, v in system.parameter_sets[bound].items()
                  if k.startswith("controller.")}
    given = dict(parameters or {})
    for name in ("trajectory.path", *controller):
        if name in given:
            raise ValueError(f"{name} is set by the trajectory run (path {path!r}); "
                             "do not give it")
    run = {"trajectory.path": TRAJECTORY_PATHS[path], **controller, **given}
    starts = {v.name: v.start for v in read_model_description(str(trajectory_path)).modelVariables}
    for angle in ("theta1_start", "theta2_start"):
        traj = float(given.get(f"trajectory.{angle}", starts[angle]))
        plant = given.get(f"plant.{angle}")
        if plant is None:
            run[f"plant.{angle}"] = traj
        elif float(plant) != traj:
            raise ValueError(f"plant.{angle} = {plant!r} conflicts with trajectory.{angle} = "
                             f"{traj!r}: the plant starts at the path's start pose")
    return run


def run_with_trajectory(
    plant_path,
    controller_path,
    trajectory_path,
    path: str = "line",
    h: float = 1e-3,
    stop: float = 1.0,
    parameters: Mapping[str, float] | None = None,
    system: System | None = None,
) -> np.ndarray:
    """Trajectory, controller and plant from 0 to ``stop`` with fixed steps ``h``, as
    `scara-master closed-loop --trajectory path` does it, call for call (``simulate`` on
    ScaraTrajectory, Gauss-Seidel, the controller's inputs set in Initialization Mode so that
    its reference filter starts at rest; ``system`` default the ScaraTrajectory.ssp found for
    the plant's archive directory). ``path`` is ``"line"`` or ``"circle"``; ``parameters``
    are ``plant.<name>`` / ``controller.<name>`` / ``trajectory.<name>`` (see
    ``trajectory_run_parameters`` for what the run adds). The last row is at the end of the
    last step (``t_{n-1} + h``, as the Rust master labels it). Columns:
    ``TRAJECTORY_COLUMNS``."""
    system = system or systems.load(systems.TRAJECTORY, Path(plant_path).parent)
    run = trajectory_run_parameters(trajectory_path, path, parameters, system)
    n = steps(0.0, stop, h)
    points = [(k * h, h) for k in range(n)] + [((n - 1) * h + h, None)]
    archives = {"plant": Path(plant_path), "controller": Path(controller_path),
                "trajectory": Path(trajectory_path)}
    return simulate(system, archives, points, TRAJECTORY_RECORD, run,
                    init_inputs=("controller",), stop=stop).rows


# -- Model Exchange ----------------------------------------------------------------------------
#
# The closed loop of docs/design/fmi2-export.md §13 ("Its Model Exchange loop"): every
# component instantiated with fmi2ModelExchange (``Model``); the one component with
# continuous states (the plant) is integrated here by SciPy's DOP853; the others
# (controller, trajectory) are sampled-data or time-function FMUs that act at time events.
# ``simulate_me`` is the event protocol of FMI 2.0 §3.1 for such a system:
#
#   Event Mode at t_k (t_0 after initialization): the connections into the components without
#   states are moved (the plant's angles and the trajectory's references into the
#   controller), then fmi2NewDiscreteStates on every component, repeated while any says
#   newDiscreteStatesNeeded; then the connections into the plant (the torques just computed,
#   held until the next event); fmi2EnterContinuousTimeMode on all.
#   Continuous-Time Mode: x' = f(x, tau) from t_k to t_{k+1} = the earliest nextEventTime
#   (or the stop time) with the plant's fmi2SetTime / fmi2SetContinuousStates /
#   fmi2GetDerivatives, fmi2CompletedIntegratorStep on every component after each accepted
#   step; fmi2EnterEventMode on all at t_{k+1}.
#
# The integrator restarts at every event (the right-hand side jumps there: tau is piecewise
# constant) and at every row of the output grid (rows are exact states, no dense output).

#: DOP853's default tolerances in ``simulate_me``: relative (the issue's 1e-10) and absolute
#: (rad, rad/s; far below the angles' 1e-8 rad accuracy target).
ME_RTOL = 1e-10
ME_ATOL = 1e-12
#: Event iterations (fmi2NewDiscreteStates rounds) at one instant before ``simulate_me`` gives
#: up: the FMUs here converge in one.
MAX_EVENT_ITERATIONS = 100


def same_instant(a: float, b: float) -> bool:
    """Whether two times are the same instant (a grid point ``k*h`` and a time event
    ``t_0 + k*T`` computed another way): within 1e-12 s, relative to the time from 1 s."""
    return abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b))


@dataclass(frozen=True)
class EventInfo:
    """What ``fmi2NewDiscreteStates`` returns (``fmi2EventInfo``); ``next_event_time`` is
    ``None`` when ``nextEventTimeDefined`` is false."""

    new_discrete_states_needed: bool
    terminate_simulation: bool
    nominals_of_continuous_states_changed: bool
    values_of_continuous_states_changed: bool
    next_event_time: Optional[float]


class Model(Slave):
    """One Model Exchange instance (``fmpy.fmi2.FMU2Model`` or ``fmpy.fmi3.FMU3Model``, by the
    archive's ``fmiVersion``; its ``<ModelExchange>``), addressed by name like ``Slave``
    (lifecycle, values, FMU state),
    with the Model Exchange calls; the Co-Simulation ones (``do_step``, the status getters)
    are not for it. ``n_states`` is ``numberOfContinuousStates``; ``state_names`` the state
    variables in the order of ``<ModelStructure><Derivatives>`` (the state vector's order)."""

    INTERFACE = "me"

    def __init__(self, path, name="plant", unzipdir=None, logging_on=False):
        super().__init__(path, name=name, unzipdir=unzipdir, logging_on=logging_on)
        md = self.model_description
        self.n_states = md.numberOfContinuousStates
        self.state_names = tuple(d.variable.derivative.name for d in md.derivatives)
        self.needs_completed_integrator_step = md.modelExchange.needsCompletedIntegratorStep
        self._dx = np.zeros(self.n_states)
        self._dx_ptr = self._dx.ctypes.data_as(POINTER(c_double))
        self._get_derivatives = getattr(self.fmu, self.api.derivatives)
        self._update_discrete_states = getattr(self.fmu, self.api.update_discrete_states)

    def set_time(self, t: float) -> None:
        """``fmi2SetTime`` (Event and Continuous-Time Mode)."""
        self.fmu.setTime(float(t))

    def set_states(self, x) -> None:
        """``fmi2SetContinuousStates`` (Continuous-Time Mode) with the ``n_states`` values
        ``x``."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.shape != (self.n_states,):
            raise ValueError(f"{self.name}: {x.shape} states, expected ({self.n_states},)")
        self.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), self.n_states)

    def get_states(self) -> np.ndarray:
        """``fmi2GetContinuousStates``, as a new array."""
        x = np.zeros(self.n_states)
        self.fmu.getContinuousStates(x.ctypes.data_as(POINTER(c_double)), self.n_states)
        return x

    def derivatives(self) -> np.ndarray:
        """``fmi2GetDerivatives`` / ``fmi3GetContinuousStateDerivatives`` at the time and
        states set last, as a new array."""
        self._get_derivatives(self._dx_ptr, self.n_states)
        return self._dx.copy()

    def enter_event_mode(self) -> None:
        self.fmu.enterEventMode()

    def new_discrete_states(self) -> EventInfo:
        """``fmi2NewDiscreteStates`` / ``fmi3UpdateDiscreteStates`` (Event Mode; their
        out-arguments in the same order)."""
        needed, terminate, nominals, values, defined, t_next = self._update_discrete_states()
        return EventInfo(needed, terminate, nominals, values, float(t_next) if defined else None)

    def enter_continuous_time_mode(self) -> None:
        self.fmu.enterContinuousTimeMode()

    def completed_integrator_step(self) -> tuple[bool, bool]:
        """``fmi2CompletedIntegratorStep`` (no FMU state is set back before this point):
        ``(enterEventMode, terminateSimulation)``."""
        return self.fmu.completedIntegratorStep(noSetFMUStatePriorToCurrentPoint=True)


@dataclass
class Segment:
    """Where ``integrate`` stopped: time, states, whether a component asked for an event
    (``fmi2CompletedIntegratorStep``'s enterEventMode) or for the end of the simulation, and
    the number of accepted steps and right-hand-side evaluations."""

    t: float
    x: np.ndarray
    step_event: bool
    terminate: bool
    steps: int
    evaluations: int


def integrate(plant: Model, others: Sequence[Model], t0: float, x0, t1: float,
              rtol: float = ME_RTOL, atol: float = ME_ATOL,
              max_step: float = math.inf) -> Segment:
    """The plant's ODE ``x' = f(t, x)`` (``fmi2SetTime``, ``fmi2SetContinuousStates``,
    ``fmi2GetDerivatives``) from ``(t0, x0)`` to ``t1`` by SciPy's DOP853 (Dormand-Prince
    8(5,3), the solver of ``scipy.integrate.solve_ivp(method="DOP853")``, stepped as
    ``solve_ivp`` steps it, so that every accepted step can be reported): after each
    accepted step the plant is set to its end ``(t, x)`` and every component of ``plant`` and
    ``others`` that needs it (``needsCompletedIntegratorStep``) gets its time and
    ``fmi2CompletedIntegratorStep``; one that asks for an event or for termination ends the
    segment there. Every component must be in Continuous-Time Mode."""
    from scipy.integrate import DOP853  # only the Model Exchange loop needs SciPy

    evaluations = 0

    def f(t, x):
        nonlocal evaluations
        evaluations += 1
        plant.set_time(t)
        plant.set_states(x)
        return plant.derivatives()

    x0 = np.array(x0, dtype=np.float64)
    if not t1 > t0:
        raise ValueError(f"integrate: t1 = {t1!r} is not after t0 = {t0!r}")
    solver = DOP853(f, t0, x0, t1, rtol=rtol, atol=atol, max_step=max_step)
    steps_done = 0
    while solver.status == "running":
        solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"DOP853 failed at t = {solver.t!r}: the step size became "
                               "too small")
        steps_done += 1
        t, x = solver.t, solver.y
        plant.set_time(t)
        plant.set_states(x)
        event = terminate = False
        for m in (plant, *others):
            if m is not plant:
                m.set_time(t)
            if m.needs_completed_integrator_step:
                e, stop = m.completed_integrator_step()
                event, terminate = event or e, terminate or stop
        if event or terminate:
            return Segment(t, x.copy(), event, terminate, steps_done, evaluations)
    return Segment(solver.t, solver.y.copy(), False, False, steps_done, evaluations)


def simulate_me(
    system: System,
    archives: Mapping[str, Path],
    times: Sequence[float],
    columns: Sequence[tuple[str, str, str]],
    parameters: Union[Mapping[str, float], Sequence[tuple[str, float]], None] = None,
    init_inputs: Sequence[str] = (),
    stop: Optional[float] = None,
    rtol: float = ME_RTOL,
    atol: float = ME_ATOL,
    max_step: float = math.inf,
) -> Coupled:
    """Runs ``system`` on the ``archives`` through their Model Exchange interface from 0 to
    ``stop`` (default ``times[-1]``) with one row at each of ``times`` (ascending, from 0),
    by the event protocol of this section's comment: the one component with continuous
    states (the plant) integrated by ``integrate`` (DOP853, ``rtol``, ``atol``,
    ``max_step``), the others driven by their time events.

    - Parameters as in ``simulate``: set while Instantiated, component by component; every
      component set up (``0``, ``stop``) and initialized in ``gauss_seidel_order``; the
      connections into ``init_inputs`` moved in Initialization Mode.
    - A row at a time that is an event instant is taken after the event iteration (the
      angles at t_k and the torques the plant holds from t_k, as ``simulate``'s
      Gauss-Seidel rows); between events, in Continuous-Time Mode at the exact state there.
      ``columns`` as in ``simulate`` (a connected input is read at its source).
    - ``loop_seconds``: the wall time of the event loop.

    The connections into the plant are moved at events only: their sources (the controller)
    hold their outputs between events. ``ValueError`` unless exactly one component has
    continuous states; ``RuntimeError`` if the event iteration does not converge, a next
    event time is not after the current time, or a component ends the run before ``stop``."""
    gs = gauss_seidel_order(system, archives)
    per = system.split(parameters)
    times = [float(t) for t in times]
    if not times or times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError("times: expected ascending times from 0")
    t_stop = float(stop) if stop is not None else times[-1]
    source_of = {(c.destination, c.input): c for c in system.connections}
    reads = []
    for _, comp, var in columns:
        link = source_of.get((comp, var))
        reads.append((link.source, link.output) if link else (comp, var))

    with contextlib.ExitStack() as stack:
        models = {c: stack.enter_context(Model(archives[c], name=c)) for c in system.components}
        continuous = [c for c in gs if models[c].n_states > 0]
        if len(continuous) != 1:
            raise ValueError(f"{system.name}: expected one component with continuous states, "
                             f"found {continuous}")
        (plant,) = continuous
        discrete = [c for c in gs if c != plant]
        others = [models[c] for c in discrete]

        def transfer(link) -> None:
            models[link.destination].set({link.input: models[link.source].get_one(link.output)})

        def row(label: float) -> tuple:
            values: list[float] = []
            i = 0
            while i < len(reads):
                j = i
                while j < len(reads) and reads[j][0] == reads[i][0]:
                    j += 1
                values.extend(models[reads[i][0]].get([r[1] for r in reads[i:j]]))
                i = j
            return (label, *values)

        def event_iteration(t: float) -> tuple[float, bool]:
            """At t in Event Mode: (the earliest next event time or inf, terminate)."""
            for _ in range(MAX_EVENT_ITERATIONS):
                for comp in discrete:
                    for link in system.into(comp):
                        transfer(link)
                infos = [models[c].new_discrete_states() for c in gs]
                if any(i.terminate_simulation for i in infos):
                    return math.inf, True
                if not any(i.new_discrete_states_needed for i in infos):
                    break
            else:
                raise RuntimeError(f"t = {t!r}: no convergence of the event iteration in "
                                   f"{MAX_EVENT_ITERATIONS} rounds")
            for link in system.into(plant):
                transfer(link)
            nexts = [i.next_event_time for i in infos if i.next_event_time is not None]
            t_next = min(nexts, default=math.inf)
            if t_next <= t or same_instant(t_next, t):
                raise RuntimeError(f"t = {t!r}: next event time {t_next!r} is not later")
            return t_next, False

        initialize(models, per, gs, init_inputs, system, transfer, t_stop)

        rows: list[tuple] = []
        due = 0  # the next row of `times`
        t = 0.0
        start = _time.perf_counter()
        while True:
            # Event Mode at t (after initialization, or entered at the end of a segment).
            t_event, terminate = event_iteration(t)
            x = models[plant].get_states()
            if due < len(times) and same_instant(times[due], t):
                rows.append(row(times[due]))
                due += 1
            if terminate:
                raise RuntimeError(f"{system.name}: a component ended the run at t = {t!r}")
            if t >= t_stop or same_instant(t, t_stop):
                break
            is_event = t_event <= t_stop or same_instant(t_event, t_stop)
            t_end = t_event if is_event else t_stop
            for comp in gs:
                models[comp].enter_continuous_time_mode()
            while True:
                target = t_end
                if due < len(times) and times[due] < t_end and not same_instant(times[due], t_end):
                    target = times[due]
                seg = integrate(models[plant], others, t, x, target, rtol, atol, max_step)
                t, x = seg.t, seg.x
                if seg.terminate:
                    raise RuntimeError(f"{system.name}: a component ended the run at t = {t!r}")
                if seg.step_event or target == t_end:
                    break
                rows.append(row(times[due]))  # a row between events, at the exact state
                due += 1
            if not (is_event or seg.step_event):
                if due < len(times) and same_instant(times[due], t):
                    rows.append(row(times[due]))
                    due += 1
                break
            for comp in gs:
                models[comp].enter_event_mode()
        seconds = _time.perf_counter() - start
        if due != len(times):
            raise ValueError(f"times: {len(times) - due} rows after stop = {t_stop!r}")
        for comp in gs:
            models[comp].terminate()
    dtype = [("time", np.float64)] + [(name, np.float64) for name, _, _ in columns]
    return Coupled(np.array(rows, dtype=dtype), seconds)


def run_coupled_me(
    plant_path,
    controller_path,
    h: float = 1e-3,
    stop: float = 1.0,
    parameters: Mapping[str, float] | None = None,
    system: System | None = None,
    rtol: float = ME_RTOL,
    atol: float = ME_ATOL,
) -> np.ndarray:
    """``run_coupled`` through Model Exchange: plant and controller in closed loop from 0 to
    ``stop`` (``simulate_me`` on ScaraRobot, ``system`` as in ``run_coupled``), a row at
    each ``t_k = k*h``. ``h`` is also the controller's ``sample_period`` unless
    ``parameters`` give ``controller.sample_period``. Each row ``(t_k, theta1, theta2, tau1,
    tau2)``: the angles at t_k and the torques the plant holds from t_k, as the Gauss-Seidel
    rows of ``run_coupled``, which they equal to the integrator's tolerance
    (integration-tests/python/test_model_exchange.py). Columns: ``COUPLED_COLUMNS``."""
    system = system or systems.load(systems.ROBOT, Path(plant_path).parent)
    archives = {"plant": Path(plant_path), "controller": Path(controller_path)}
    run = {"controller.sample_period": h, **dict(parameters or {})}
    times = [t for t, _ in uniform_points(h, stop)]
    return simulate_me(system, archives, times, COUPLED_RECORD, run, stop=stop, rtol=rtol,
                       atol=atol).rows


def run_with_trajectory_me(
    plant_path,
    controller_path,
    trajectory_path,
    path: str = "line",
    h: float = 1e-3,
    stop: float = 1.0,
    parameters: Mapping[str, float] | None = None,
    system: System | None = None,
    rtol: float = ME_RTOL,
    atol: float = ME_ATOL,
) -> np.ndarray:
    """``run_with_trajectory`` through Model Exchange: trajectory, controller and plant
    (``simulate_me`` on ScaraTrajectory, the parameters of ``trajectory_run_parameters``, the
    controller's inputs set in Initialization Mode), a row at each ``t_k = k*h`` (the last one
    labelled as ``run_with_trajectory`` labels it); ``h`` is also the controller's
    ``sample_period`` unless ``parameters`` give ``controller.sample_period``. Columns:
    ``TRAJECTORY_COLUMNS``."""
    system = system or systems.load(systems.TRAJECTORY, Path(plant_path).parent)
    run = trajectory_run_parameters(trajectory_path, path, parameters, system)
    run = {"controller.sample_period": h, **run}
    n = steps(0.0, stop, h)
    times = [k * h for k in range(n)] + [(n - 1) * h + h]
    archives = {"plant": Path(plant_path), "controller": Path(controller_path),
                "trajectory": Path(trajectory_path)}
    return simulate_me(system, archives, times, TRAJECTORY_RECORD, run,
                       init_inputs=("controller",), stop=stop, rtol=rtol, atol=atol).rows
