"""A small FMPy co-simulation master on ``fmpy.fmi2.FMU2Slave`` (docs/design/fmi2-export.md §13).

It follows the design's master template: the FMU is loaded by name, parameters are set while
Instantiated, the communication points are non-cumulative (``t_k = start + k*h``, never
``t += h``) and every ``doStep`` failure surfaces as ``fmpy.fmi1.FMICallException``
(``.status``: 2 Discard, 3 Error).

``Slave`` wraps one instance; ``run_open_loop`` drives one plant with a torque function and
records its outputs in the same structured-array layout as ``fmpy.simulate_fmu`` (a ``time``
column, then the outputs in ``<ModelVariables>`` order). ``run_coupled`` is the plant +
controller loop on the same ``Slave`` primitives, row for row what the Rust master's
``run_scenario`` computes for the same algorithm: Gauss-Seidel (controller reads theta, plant
reads tau, both step), Jacobi (all outputs read, then all inputs set, both step) or staggered
(one FMU after the other in ``order``, each set from the others' outputs after their last
step, then stepped and read). The loop connects ``LOOP``: the angles, the torques and the
torques' time stamp ``tau_time``.
``run_with_trajectory`` adds ScaraTrajectory as a third slave driving the controller's external
reference (``scara-master closed-loop --trajectory line|circle``): the same calls in the same
order as the Rust master's three-slave run, so the two agree bit for bit.

``scara_master`` runs that Rust master (the ``scara-master`` binary of scara-master/) and
parses its CSV, to compare the two.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import math
import os
import shutil
import subprocess
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence, Union

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException  # noqa: F401  (re-exported for the tests)
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime, fmi2Terminated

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
#: ScaraTrajectory's `path` per `--trajectory` name.
TRAJECTORY_PATHS = {"line": 2, "circle": 3}
#: The controller's `reference` value that selects its external inputs theta1_ref, theta2_ref.
EXTERNAL_REFERENCE = 2
#: The coupled master's algorithms (`scara-master closed-loop --algorithm`).
ALGORITHMS = ("gauss-seidel", "jacobi", "staggered")
#: The staggered orders (`scara-master closed-loop --order`); the first is the default.
ORDERS = (("controller", "plant"), ("plant", "controller"))
#: The closed loop's connections, as `scara_loop` in scara-master/src/master.rs (in its order):
#: (source FMU, output) -> (destination FMU, input).
LOOP = (
    (("plant", "theta1"), ("controller", "theta1")),
    (("plant", "theta2"), ("controller", "theta2")),
    (("controller", "tau1"), ("plant", "tau1")),
    (("controller", "tau2"), ("plant", "tau2")),
    (("controller", "tau_time"), ("plant", "tau_time")),
)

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
        self.types = {v.name: v.type for v in self.model_description.modelVariables}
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

    def enter_initialization(self):
        """``fmi2EnterInitializationMode`` alone, for masters that set inputs there."""
        self.fmu.enterInitializationMode()

    def exit_initialization(self):
        """``fmi2ExitInitializationMode``."""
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
        """Sets variables by name: Real with ``setReal``, Integer and Enumeration with
        ``setInteger`` (the value must be integral), Boolean with ``setBoolean``; one call
        per type, in the order given within a type."""
        by_type: dict[str, list[str]] = {}
        for n in values:
            by_type.setdefault(self.types[n], []).append(n)
        for ty, names in by_type.items():
            vrs = [self.vr[n] for n in names]
            if ty == "Real":
                self.fmu.setReal(vrs, [float(values[n]) for n in names])
            elif ty in ("Integer", "Enumeration"):
                ints = [int(values[n]) for n in names]
                if any(i != values[n] for i, n in zip(ints, names)):
                    raise ValueError(f"non-integral value for {names}")
                self.fmu.setInteger(vrs, ints)
            elif ty == "Boolean":
                self.fmu.setBoolean(vrs, [bool(values[n]) for n in names])
            else:
                raise TypeError(f"{names}: {ty} variables are not supported")

    def get(self, names: Iterable[str]) -> list:
        """Reads variables by name: Reals as float (one ``getReal`` if all are Real),
        Integer and Enumeration as int, Boolean as bool."""
        names = list(names)
        if all(self.types[n] == "Real" for n in names):
            return self.fmu.getReal([self.vr[n] for n in names])
        getters = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                   "Enumeration": self.fmu.getInteger, "Boolean": self.fmu.getBoolean}
        return [getters[self.types[n]]([self.vr[n]])[0] for n in names]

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


def split_coupled_parameters(parameters: Mapping[str, float] | None):
    """``{"plant.m2": 0.08, "controller.mode": 2}`` -> (plant's, controller's) parameters."""
    plant, controller = {}, {}
    for name, value in (parameters or {}).items():
        prefix, _, rest = name.partition(".")
        if prefix == "plant" and rest:
            plant[rest] = value
        elif prefix == "controller" and rest:
            controller[rest] = value
        else:
            raise ValueError(f"parameter {name!r}: expected plant.<name> or controller.<name>")
    return plant, controller


def split_trajectory_parameters(
    parameters: Mapping[str, float] | None,
) -> tuple[dict[str, float], dict[str, float], dict[str, float]]:
    """``plant.<name>`` / ``controller.<name>`` / ``trajectory.<name>`` -> (plant's,
    controller's, trajectory's) parameters, each in the order given (the Rust master's
    ``split_params_with_trajectory``)."""
    split: dict[str, dict[str, float]] = {"plant": {}, "controller": {}, "trajectory": {}}
    for name, value in (parameters or {}).items():
        prefix, _, rest = name.partition(".")
        if prefix not in split or not rest:
            raise ValueError(f"parameter {name!r}: expected plant.<name>, controller.<name> "
                             "or trajectory.<name>")
        split[prefix][rest] = value
    return split["plant"], split["controller"], split["trajectory"]


def trajectory_run_parameters(
    trajectory_path, path: str, parameters: Mapping[str, float] | None = None,
) -> dict[str, float]:
    """The parameters of a three-FMU run, as `scara-master closed-loop --trajectory path`
    derives them (``ClosedLoop::collect`` and ``start_on_the_path`` in scara-master/src/cli.rs):
    ``trajectory.path`` (``TRAJECTORY_PATHS``) and ``controller.reference = 2`` (the external
    inputs), then ``parameters``, then the plant's ``theta1_start``/``theta2_start`` set to the
    trajectory's (``trajectory.theta*_start`` if given, else its start values in the
    trajectory's modelDescription.xml), so that the robot starts at rest on the path.

    Raises ``ValueError`` for an unknown ``path``, for ``trajectory.path`` or
    ``controller.reference`` in ``parameters`` (the run sets them), and for a plant start angle
    that differs from the trajectory's (the Rust master refuses those too)."""
    if path not in TRAJECTORY_PATHS:
        raise ValueError(f"trajectory {path!r}: expected one of {sorted(TRAJECTORY_PATHS)}")
    given = dict(parameters or {})
    for name in ("trajectory.path", "controller.reference"):
        if name in given:
            raise ValueError(f"{name} is set by the trajectory run (path {path!r}); "
                             "do not give it")
    run = {"trajectory.path": TRAJECTORY_PATHS[path],
           "controller.reference": EXTERNAL_REFERENCE, **given}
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


def run_coupled(
    plant_path,
    controller_path,
    h: float = 1e-3,
    stop: float = 1.0,
    parameters: Mapping[str, float] | None = None,
    algorithm: str = "gauss-seidel",
    order: Sequence[str] | None = None,
) -> np.ndarray:
    """Plant and controller in closed loop from 0 to ``stop`` with fixed steps ``h`` (the
    design's master template, docs/design/fmi2-export.md §13), ``algorithm`` one of
    ``ALGORITHMS``, ``order`` (staggered only) one of ``ORDERS`` (default the first).

    ``parameters`` are ``plant.<name>`` / ``controller.<name>``, set while Instantiated. The
    connections are ``LOOP``, each value moved by one get and one set. At each ``t_k = k*h``,
    Gauss-Seidel: the controller gets the plant's angles, the plant the controller's torques
    (direct feedthrough: computed from those angles) and their stamp; Jacobi: every source
    is read first (the torques computed with the controller's inputs of ``t_{k-1}``), then
    every input set (at t_0 too, as the Rust master: the torques computed with the
    controller's start inputs); staggered: each FMU of ``order`` in turn gets the values its
    sources had after their last step (after initialization: their initial outputs), is
    stepped over ``[t_k, t_k + h]`` and read. A row ``(t_k, theta1, theta2, tau1, tau2)`` is
    recorded: the angles at t_k and the torques the plant is given for the next step
    (staggered: when the plant has its inputs, before its step). The last row is at ``stop``.
    Columns: ``COUPLED_COLUMNS``.
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm {algorithm!r}: expected one of {ALGORITHMS}")
    if order is not None and algorithm != "staggered":
        raise ValueError("an order is for the staggered algorithm only")
    order = tuple(order) if order is not None else ORDERS[0]
    if order not in ORDERS:
        raise ValueError(f"order {order!r}: expected one of {ORDERS}")
    n = steps(0.0, stop, h)
    plant_parameters, controller_parameters = split_coupled_parameters(parameters)
    with Slave(plant_path, name="plant") as plant, \
            Slave(controller_path, name="controller") as controller:
        slaves = {"plant": plant, "controller": controller}
        for s, p in ((plant, plant_parameters), (controller, controller_parameters)):
            s.setup(0.0, stop)
            if p:
                s.set(p)
        for s in (controller, plant):
            s.initialize()

        def read(link) -> float:
            (source, output), _ = link
            return slaves[source].get_one(output)

        def write(link, value: float) -> None:
            _, (destination, inp) = link
            slaves[destination].set({inp: value})

        rows = []
        if algorithm == "staggered":
            outputs = [read(link) for link in LOOP]
            for k in range(n + 1):
                t = k * h
                for name in order:
                    for link, v in zip(LOOP, outputs):
                        if link[1][0] == name:
                            write(link, v)
                    if name == "plant":
                        theta = plant.get(["theta1", "theta2"])
                        tau = [v for link, v in zip(LOOP, outputs)
                               if link[1] in (("plant", "tau1"), ("plant", "tau2"))]
                        rows.append((t, *theta, *tau))
                    if k < n:
                        slaves[name].do_step(t, h)
                        outputs = [read(link) if link[0][0] == name else v
                                   for link, v in zip(LOOP, outputs)]
        else:
            for k in range(n + 1):
                t = k * h
                if algorithm == "jacobi":
                    theta = plant.get(["theta1", "theta2"])
                    tau = controller.get(["tau1", "tau2"])
                    values = [read(link) for link in LOOP]
                    for link, v in zip(LOOP, values):
                        write(link, v)
                else:
                    # Into the controller, then into the plant (the Rust master's order).
                    for destination in ("controller", "plant"):
                        for link in LOOP:
                            if link[1][0] == destination:
                                write(link, read(link))
                    theta = plant.get(["theta1", "theta2"])
                    tau = controller.get(["tau1", "tau2"])
                rows.append((t, *theta, *tau))
                if k < n:
                    controller.do_step(t, h)
                    plant.do_step(t, h)
        for s in (controller, plant):
            s.terminate()
    return np.array(rows, dtype=[(c, np.float64) for c in COUPLED_COLUMNS])


def run_with_trajectory(
    plant_path,
    controller_path,
    trajectory_path,
    path: str = "line",
    h: float = 1e-3,
    stop: float = 1.0,
    parameters: Mapping[str, float] | None = None,
) -> np.ndarray:
    """Trajectory, controller and plant from 0 to ``stop`` with fixed steps ``h``: the
    trajectory's ``theta1_ref``/``theta2_ref`` drive the controller's external reference,
    which closes the loop with the plant (Gauss-Seidel), as `scara-master closed-loop
    --trajectory path` (``simulate_scenario_keeping_rows`` with three slaves,
    scara-master/src/master.rs) does it, call for call, so that the results agree bit for bit.

    ``path`` is ``"line"`` or ``"circle"``; ``parameters`` are ``plant.<name>`` /
    ``controller.<name>`` / ``trajectory.<name>`` (see ``trajectory_run_parameters`` for what
    the run adds). The parameters are set while Instantiated; all three slaves are set up and
    enter initialization mode; the controller's inputs (the plant's start angles, the
    trajectory's start references) are set there, so that its reference filter starts at
    rest; then trajectory, controller and plant exit initialization mode, in that order. At
    each ``t_k = k*h`` the controller gets the plant's angles and the trajectory's reference
    angles, the plant the controller's torques; a row of ``TRAJECTORY_COLUMNS`` is recorded
    and the trajectory, the controller and the plant step. The last row, at the end of the
    last step (``t_{n-1} + h``, as the Rust master labels it), is not stepped.
    """
    n = steps(0.0, stop, h)
    plant_parameters, controller_parameters, trajectory_parameters = \
        split_trajectory_parameters(trajectory_run_parameters(trajectory_path, path, parameters))
    with Slave(plant_path, name="plant") as plant, \
            Slave(controller_path, name="controller") as controller, \
            Slave(trajectory_path, name="trajectory") as trajectory:
        order = (trajectory, controller, plant)
        for s, p in ((plant, plant_parameters), (controller, controller_parameters),
                     (trajectory, trajectory_parameters)):
            if p:
                s.set(p)
        for s in order:
            s.setup(0.0, stop)
            s.enter_initialization()

        def feed_controller() -> None:
            # The Rust master's links into the controller, one value each, in the order of
            # coupled_connections: the plant's angles, then the trajectory's references.
            for source, output, inp in ((plant, "theta1", "theta1"),
                                        (plant, "theta2", "theta2"),
                                        (trajectory, "theta1_ref", "theta1_ref"),
                                        (trajectory, "theta2_ref", "theta2_ref")):
                controller.set({inp: source.get_one(output)})

        feed_controller()
        for s in order:
            s.exit_initialization()
        rows = []
        for k in range(n + 1):
            t = k * h if k < n else (n - 1) * h + h
            # Gauss-Seidel exchange: into the trajectory (nothing), the controller, the plant.
            feed_controller()
            for output in ("tau1", "tau2"):
                plant.set({output: controller.get_one(output)})
            theta = plant.get(["theta1", "theta2"])
            tau = controller.get(["tau1", "tau2"])
            ref = trajectory.get(["x_ref", "y_ref", "theta1_ref", "theta2_ref"])
            tip = plant.get(["x", "y"])
            rows.append((t, *theta, *tau, *ref, *tip))
            if k < n:
                for s in order:
                    s.do_step(t, h)
        for s in order:
            s.terminate()
    return np.array(rows, dtype=[(c, np.float64) for c in TRAJECTORY_COLUMNS])


# -- the Rust master ------------------------------------------------------------------------

#: The workspace root (the directory that holds integration-tests/python).
PROJECT_ROOT = Path(__file__).resolve().parents[2]
CARGO = os.environ.get("CARGO", "cargo")
# The master's build profile does not change a number (the FMUs are the same release .so and
# the master only does t = k*h). Debug by default: `cargo xtask test` has built it already in
# its `cargo test --workspace --all-targets` stage, whereas a cold release build of the `fmi`
# crate takes over a minute. SCARA_MASTER_PROFILE=release runs the contract's `--release` form.
PROFILE = os.environ.get("SCARA_MASTER_PROFILE", "dev")
BUILD_TIMEOUT = 1800


@functools.lru_cache(maxsize=None)
def has_master_binary() -> bool:
    """Whether the scara-master package has the `scara-master` binary."""
    try:
        out = subprocess.run(
            [CARGO, "metadata", "--no-deps", "--format-version", "1"],
            cwd=PROJECT_ROOT, capture_output=True, text=True, check=True, timeout=120,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return False
    for package in json.loads(out)["packages"]:
        if package["name"] == "scara-master":
            return any(t["name"] == "scara-master" and "bin" in t["kind"]
                       for t in package["targets"])
    return False


def master_env(archives: Sequence[Path]) -> dict[str, str]:
    """The environment for cargo and `scara-master`, which finds the archives in
    `$CARGO_TARGET_DIR/fmu` (made absolute here: cargo runs in the project root, while a
    relative value is meant from our working directory, as cargo and xtask read it).

    Raises ``ValueError`` unless those are the ``archives`` under test."""
    env = dict(os.environ)
    target = env.get("CARGO_TARGET_DIR")
    target_dir = (Path.cwd() / target).resolve() if target else PROJECT_ROOT / "target"
    if target:
        env["CARGO_TARGET_DIR"] = str(target_dir)
    for archive in archives:
        theirs = target_dir / "fmu" / Path(archive).name
        if not (theirs.is_file() and os.path.samefile(theirs, archive)):
            raise ValueError(
                f"scara-master would load {theirs}, not the archive under test {archive} "
                "(set CARGO_TARGET_DIR, not only SCARA_FMU_DIR, to compare them)")
    return env


def scara_master(args: Sequence[str], columns: Sequence[str],
                 archives: Sequence[Path]) -> np.ndarray:
    """Runs `scara-master args...` (through `cargo run`, which builds it if needed) on the
    ``archives`` under test and parses its CSV, whose header must be ``columns``, into a
    structured array. Raises ``RuntimeError`` if it fails."""
    env = master_env(archives)
    cmd = [CARGO, "run", "-q", "--profile", PROFILE, "-p", "scara-master",
           "--bin", "scara-master", "--", *args]
    proc = subprocess.run(cmd, cwd=PROJECT_ROOT, env=env, capture_output=True, text=True,
                          timeout=BUILD_TIMEOUT)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-4000:]}")
    rows = [r for r in csv.reader(io.StringIO(proc.stdout)) if r]
    header = [c.strip() for c in rows[0]]
    if header != list(columns):
        raise RuntimeError(f"unexpected CSV header {header}, expected {list(columns)}")
    data = [tuple(float(c) for c in r) for r in rows[1:]]
    return np.array(data, dtype=[(n, np.float64) for n in columns])
