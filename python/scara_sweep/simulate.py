"""The worker side: one coupled plant + controller run per point, through FMPy.

The system is ScaraRobot.ssp's (``system.System``: its components and connections, read
from the shipped SSD, never written here); the loop is the Gauss-Seidel loop of
``fmpy_master.simulate``, which equals the Rust master's bit for bit, with the values of
the connections from one component into another moved by one raw ``fmi2GetReal`` and one
``fmi2SetReal`` each (``transfers``):

1. both instances instantiated (or reset with ``fmi2Reset``, which returns them to
   Instantiated), plant then controller: ``fmi2SetupExperiment(0, stop)`` and the
   parameters (while Instantiated);
2. in ``fmpy_master.gauss_seidel_order`` (controller, then plant): enter and exit
   initialization mode;
3. at each communication point ``t_k = k*h``, ``k = 0..n`` (``spec.communication_steps``:
   when ``h`` does not divide ``stop``, a last shorter step ends at ``stop``; the last
   point is ``t_(n-1) + h_(n-1)``, as scara-master records it): for each component in that
   order, the connections into it (the plant's theta1, theta2 -> the controller; the
   controller's tau1, tau2 (+ the disturbance), tau_time -> the plant); a row
   ``(t_k, theta, tau)`` is recorded with the controller's torques; then, except at the
   last point, the controller and the plant step over ``[t_k, t_k + h]``;
4. both terminate.

A ``Rig`` holds one plant and one controller instance and reuses them point after point
(reset between points); a point that fails frees both and the next point instantiates new
ones. Value references are resolved once per rig. The FMUs' log messages are captured
through FMPy's logger proxy (which formats the C varargs), so that a failed point reports
the FMU's own words.
"""

from __future__ import annotations

import ctypes
import hashlib
import math
import shutil
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Optional, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy import fmi1
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

from . import system as systems
from .fmpy_master import gauss_seidel_order
from .metrics import Step, joint_metrics, metric_columns, metric_values
from .spec import MODES, Scenario, communication_steps
from .system import Connection, System

#: fmi2Status values from which a logged message explains a failure (Discard and worse).
_DISCARD = 2
_LABELS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
#: The controller's ``reference`` value of its internal step (scara-master/src/paper.rs).
INTERNAL_STEP = 1.0


class PointFailed(Exception):
    """A run that an FMU refused: ``message`` is what the FMU logged (or the error)."""


@dataclass(frozen=True)
class Series:
    """A coupled run: ``time`` [s] shape (n+1,), ``theta`` [rad] and ``tau`` [N·m] shape
    (n+1, 2) (joint 1, joint 2); the torques are the controller's (without disturbance)."""

    time: np.ndarray
    theta: np.ndarray
    tau: np.ndarray


# -- archives on the worker -------------------------------------------------------------------

#: content hash -> directory the archive was extracted into (once per worker process).
_UNPACKED: dict[str, Path] = {}
_UNPACK_LOCK = threading.Lock()


def digest(data: bytes) -> str:
    """The SHA-256 of an archive's bytes (the cache key of ``unpack``)."""
    return hashlib.sha256(data).hexdigest()


def unpack(data: bytes, key: Optional[str] = None, root: Optional[str | Path] = None) -> Path:
    """Extracts an FMU archive given as bytes into a temporary directory ``scara-sweep-*``
    (under ``root`` if given, created if missing, else the system's temporary directory),
    once per process and content; returns that directory. Workers get the bytes, never a
    client path. ``forget_unpacked`` removes the directories again."""
    key = key or digest(data)
    with _UNPACK_LOCK:
        d = _UNPACKED.get(key)
        if d is not None and d.is_dir():
            return d
        if root is not None:
            Path(root).mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f"scara-sweep-{key[:12]}-",
                                    dir=None if root is None else str(root)))
        archive = tmp / "archive.fmu"
        archive.write_bytes(data)
        unzipped = tmp / "fmu"
        extract(str(archive), unzipdir=str(unzipped))
        archive.unlink()
        _UNPACKED[key] = unzipped
        return unzipped


def forget_unpacked() -> int:
    """Removes every directory ``unpack`` made in this process (and forgets them); returns
    how many. Instances loaded from them must have been freed (``execute.release_worker``)."""
    with _UNPACK_LOCK:
        dirs = list(_UNPACKED.values())
        _UNPACKED.clear()
    for d in dirs:
        shutil.rmtree(d.parent, ignore_errors=True)
    return len(dirs)


# -- one instance ------------------------------------------------------------------------------

def _route(env, _instance, status, _category, message) -> None:
    """The one Python logger of the process: FMPy's native proxy keeps a single Python
    callback (the last one registered), so every instance registers this same function and
    its messages are routed by ``componentEnvironment`` to that instance's ``_Logger``."""
    target = _LOGGERS.get(env or 0)
    if target is not None and status >= _DISCARD:
        target.messages.append(message.decode("utf-8", "replace") if message else "")


_ROUTE = fmi2CallbackLoggerTYPE(_route)
#: componentEnvironment id -> the logger of that instance.
_LOGGERS: dict[int, "_Logger"] = {}
_NEXT_ID = iter(range(1, 1 << 62))


class _Logger:
    """The FMPy callbacks of one instance: messages of status Discard and worse are kept in
    ``messages`` (formatted by FMPy's C proxy, which expands the C varargs)."""

    def __init__(self) -> None:
        self.messages: list[str] = []
        self.id = next(_NEXT_ID)
        _LOGGERS[self.id] = self
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _ROUTE
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmi1.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmi1.free)
        self.callbacks.componentEnvironment = self.id
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(self.callbacks))
        except Exception:  # pragma: no cover - FMPy without its native helper
            pass

    def take(self) -> list[str]:
        out, self.messages = self.messages, []
        return out

    def close(self) -> None:
        _LOGGERS.pop(self.id, None)


class _Instance:
    """One FMU2Slave with its value references, types and start values."""

    def __init__(self, unzipdir: Path, name: str):
        self.unzipdir = Path(unzipdir)
        self.name = name
        md = read_model_description(str(self.unzipdir / "modelDescription.xml"))
        self.guid = md.guid
        self.model_identifier = md.coSimulation.modelIdentifier
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.starts = {v.name: v.start for v in md.modelVariables}
        self.logger = _Logger()
        self.fmu: Optional[FMU2Slave] = None
        self.fresh = False

    def ensure(self) -> FMU2Slave:
        """An instance in Instantiated state: a new one, or the old one reset."""
        if self.fmu is None:
            self.fmu = FMU2Slave(guid=self.guid, unzipDirectory=str(self.unzipdir),
                                 modelIdentifier=self.model_identifier,
                                 instanceName=self.name)
            try:
                self.fmu.instantiate(visible=False, callbacks=self.logger.callbacks,
                                     loggingOn=False)
            except BaseException:
                self.fmu.freeLibrary()
                self.fmu = None
                raise
        elif not self.fresh:
            self.fmu.reset()
        self.fresh = False
        return self.fmu

    def set(self, values: Sequence[tuple[str, float]]) -> None:
        """Sets parameters by name, one call per type in the order of first appearance
        (``fmpy_master.Slave.set``): Real with setReal, Integer/Enumeration with
        setInteger, Boolean with setBoolean. Later duplicates win."""
        latest = dict(values)
        by_type: dict[str, list[str]] = {}
        for n in latest:
            by_type.setdefault(self.types[n], []).append(n)
        fmu = self.fmu
        assert fmu is not None
        for ty, names in by_type.items():
            vrs = [self.vr[n] for n in names]
            if ty == "Real":
                fmu.setReal(vrs, [float(latest[n]) for n in names])
            elif ty in ("Integer", "Enumeration"):
                fmu.setInteger(vrs, [int(latest[n]) for n in names])
            elif ty == "Boolean":
                fmu.setBoolean(vrs, [bool(latest[n]) for n in names])
            else:
                raise PointFailed(f"{self.name}: {ty} parameters are not supported")

    def free(self) -> None:
        """Frees the instance (and unloads its library); the logger stays for a new one."""
        if self.fmu is not None:
            try:
                self.fmu.freeInstance()
            except Exception:
                pass
            self.fmu = None


class _Transfer:
    """The connections from one component into another, moved with one ``fmi2GetReal`` of
    the source and one ``fmi2SetReal`` of the destination (ctypes arrays made once);
    ``offsets`` (index, value) are added to what the destination is given."""

    def __init__(self, source: "_Instance", destination: "_Instance",
                 links: Sequence[Connection]):
        self.source, self.destination = source, destination
        self.links = list(links)
        n = self.n = len(self.links)
        self.source_vrs = (ctypes.c_uint * n)(*(source.vr[c.output] for c in self.links))
        self.destination_vrs = (ctypes.c_uint * n)(*(destination.vr[c.input]
                                                     for c in self.links))
        self.values = (ctypes.c_double * n)()
        self.given = (ctypes.c_double * n)()
        self.offsets: list[tuple[int, float]] = []


def transfers(system: System, instances: Mapping[str, "_Instance"],
              order: Sequence[str]) -> list[_Transfer]:
    """The Gauss-Seidel exchange of ``system`` as grouped transfers: for each component of
    ``order``, the connections into it, one transfer per source (in the SSD's order of
    their first connection)."""
    out = []
    for comp in order:
        by_source: dict[str, list[Connection]] = {}
        for c in system.into(comp):
            by_source.setdefault(c.source, []).append(c)
        out += [_Transfer(instances[s], instances[comp], links)
                for s, links in by_source.items()]
    return out


class Rig:
    """A plant and a controller instance, reused across runs (``fmi2Reset`` in between),
    coupled as ``system`` (ScaraRobot.ssp's connections: the angles into the controller,
    the torques and their time stamp into the plant).

    ``plant`` and ``controller`` are extracted archive directories or ``.fmu`` files (then
    extracted into a temporary directory the rig removes on ``close``). ``system``: the
    ``system.System`` (a worker gets it with the archives' bytes); default: ScaraRobot.ssp
    found for the directory of the ``.fmu`` files (``system.ssp_dir``). ``reuse=False``
    frees the instances after every run (a fresh instance per run, for comparison).
    """

    def __init__(self, plant: str | Path, controller: str | Path, reuse: bool = True,
                 system: Optional[System] = None):
        self._own: list[Path] = []
        if system is None:
            if Path(plant).is_dir():
                raise ValueError("an extracted archive needs its system (system=...)")
            system = systems.load(systems.ROBOT, Path(plant).parent)
        self.system = system
        self.plant = _Instance(self._dir(plant), "plant")
        self.controller = _Instance(self._dir(controller), "controller")
        self.instances = {"plant": self.plant, "controller": self.controller}
        if set(system.components) != set(self.instances):
            raise ValueError(f"{system.name}: components {list(system.components)}, expected "
                             "plant and controller")
        self.reuse = reuse
        self.order = gauss_seidel_order(system, {c: i.unzipdir / "modelDescription.xml"
                                                 for c, i in self.instances.items()})
        self.transfers = transfers(system, self.instances, self.order)
        # Where the recorded angles (the plant's outputs) and torques (what the plant is
        # given: the controller's, before the disturbance) are among the transfers' values.
        self._theta = [self._find("plant", n) for n in ("theta1", "theta2")]
        self._tau = [self._find("plant", n) for n in ("tau1", "tau2")]
        self._disturbed = [self._destination("plant", n) for n in ("tau1", "tau2")]

    def _find(self, component: str, variable: str) -> tuple[_Transfer, int]:
        """The transfer and index holding ``component.variable``: an output moved by a
        connection, or a connected input (its source's value)."""
        for tr in self.transfers:
            for i, c in enumerate(tr.links):
                if (c.source, c.output) == (component, variable) or \
                        (c.destination, c.input) == (component, variable):
                    return tr, i
        raise ValueError(f"{self.system.name}: no connection moves {component}.{variable}")

    def _destination(self, component: str, variable: str) -> tuple[_Transfer, int]:
        for tr in self.transfers:
            for i, c in enumerate(tr.links):
                if (c.destination, c.input) == (component, variable):
                    return tr, i
        raise ValueError(f"{self.system.name}: {component}.{variable} is not connected")

    def _dir(self, path: str | Path) -> Path:
        path = Path(path)
        if path.is_dir():
            return path
        d = Path(tempfile.mkdtemp(prefix="scara-sweep-"))
        self._own.append(d)
        return Path(extract(str(path), unzipdir=str(d)))

    def close(self) -> None:
        for inst in (self.plant, self.controller):
            inst.free()
            inst.logger.close()
        for d in self._own:
            shutil.rmtree(d, ignore_errors=True)
        self._own = []

    def __enter__(self) -> "Rig":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def controller_value(self, params: Sequence[tuple[str, float]], name: str) -> float:
        """``controller.<name>``: the last value in ``params``, else the XML start value."""
        key = f"controller.{name}"
        for n, v in reversed(list(params)):
            if n == key:
                return float(v)
        start = self.controller.starts.get(name)
        if start is None:
            raise PointFailed(f"controller.{name} has no start value")
        return float(start)

    def steps(self, params: Sequence[tuple[str, float]]) -> tuple[Step, Step]:
        """The reference step of each joint (``controller_steps`` of scara-master/src/paper.rs):
        the internal step (``reference`` = 1) from 0 to ``step_theta<j>`` at ``step_time``,
        else the constant ``theta<j>_ref`` from t = 0."""
        value = lambda n: self.controller_value(params, n)  # noqa: E731
        if value("reference") == INTERNAL_STEP:
            t_step = value("step_time")
            return (Step(t_step, 0.0, value("step_theta1")),
                    Step(t_step, 0.0, value("step_theta2")))
        return tuple(Step(0.0, r, r) for r in (value("theta1_ref"), value("theta2_ref")))

    def series(self, params: Sequence[tuple[str, float]], step: float, stop: float,
               disturbance: Sequence[float] = (0.0, 0.0)) -> Series:
        """One coupled run (module docstring) with ``params`` (``plant.<var>`` /
        ``controller.<var>``, in order, the last of a name wins), communication step ``step``
        [s] up to ``stop`` [s] and the constant torque ``disturbance`` [N·m] added to the
        plant's inputs. Raises ``PointFailed`` with the FMUs' messages."""
        grid = communication_steps(step, stop)
        n = len(grid)
        per: dict[str, list[tuple[str, float]]] = {c: [] for c in self.instances}
        for name, value in params:
            prefix, _, rest = name.partition(".")
            if prefix in self.instances and rest in self.instances[prefix].vr:
                per[prefix].append((rest, value))
            else:
                raise PointFailed(f"unknown parameter {name!r}")
        for tr in self.transfers:
            tr.offsets = []
        for (tr, i), d in zip(self._disturbed, disturbance):
            if float(d) != 0.0:
                tr.offsets.append((i, float(d)))
        ok = False
        stage = "instantiate"
        t = 0.0
        try:
            fmus = {c: inst.ensure() for c, inst in self.instances.items()}
            for inst in self.instances.values():
                inst.logger.take()
            stage = "set up"
            for c, inst in self.instances.items():
                inst.fmu.setupExperiment(startTime=0.0, stopTime=stop)
                if per[c]:
                    inst.set(per[c])
            stage = "initialize"
            for c in self.order:
                fmus[c].enterInitializationMode()
                fmus[c].exitInitializationMode()
            stage = "loop"
            time = np.empty(n + 1)
            theta = np.empty((n + 1, 2))
            tau = np.empty((n + 1, 2))
            # The raw fmi2* functions and arrays of each transfer, bound once.
            moves = []
            for tr in self.transfers:
                src, dst = fmus[tr.source.name], fmus[tr.destination.name]
                moves.append((src.fmi2GetReal, src.component, tr.source_vrs,
                              dst.fmi2SetReal, dst.component, tr.destination_vrs, tr.n,
                              tr.values, tr.given, tr.offsets))
            stepping = [(fmus[c].fmi2DoStep, fmus[c].component) for c in self.order]
            (th_tr, th0), (_, th1) = self._theta
            (tq_tr, tq0), (_, tq1) = self._tau
            th, tq = th_tr.values, tq_tr.values
            last_t, last_h = grid[-1]
            for k in range(n + 1):
                # t_k and h_k of the grid; the end point is t_(n-1) + h_(n-1) (Rust's ``end``).
                t, hk = grid[k] if k < n else (last_t + last_h, 0.0)
                for get, sc, svr, set_, dc, dvr, m, values, given, offsets in moves:
                    get(sc, svr, m, values)
                    if offsets:
                        given[:] = values
                        for i, d in offsets:
                            given[i] = values[i] + d
                        set_(dc, dvr, m, given)
                    else:
                        set_(dc, dvr, m, values)
                time[k] = t
                theta[k, 0] = th[th0]
                theta[k, 1] = th[th1]
                tau[k, 0] = tq[tq0]
                tau[k, 1] = tq[tq1]
                if k < n:
                    for do_step, comp in stepping:
                        do_step(comp, t, hk, 1)
            stage = "terminate"
            for c in self.order:
                fmus[c].terminate()
            ok = True
            return Series(time, theta, tau)
        except FMICallException as e:
            raise PointFailed(self._failure(stage, t, str(e))) from None
        except PointFailed:
            raise
        except Exception as e:  # noqa: BLE001 - any error of a point fails that point only
            raise PointFailed(self._failure(stage, t, f"{type(e).__name__}: {e}")) from None
        finally:
            if not ok or not self.reuse:
                # A failed instance is not reused: the next run instantiates new ones.
                self.plant.free()
                self.controller.free()

    def _failure(self, stage: str, t: float, error: str) -> str:
        """The message of a failed run: what the FMUs logged (``<instance>: <message>``,
        joined by ``; ``), else the error; with the time for a failure in the loop."""
        logged = [f"{inst.name}: {m}" for inst in (self.plant, self.controller)
                  for m in inst.logger.take()]
        text = "; ".join(logged) if logged else f"{error} ({stage})"
        return f"{text} [at t = {t!r} s]" if stage == "loop" else text


def row_for(point: int, mode: str, values: Sequence[tuple[str, float]], status: str,
            message: str, metrics: Mapping[str, float]) -> dict:
    """A sweep row in column order: point, mode, the swept values, status, message, metrics."""
    row: dict = {"point": int(point), "mode": mode}
    for name, v in values:
        row[name] = float(v)
    row["status"] = status
    row["message"] = message
    for col in metric_columns():
        row[col] = float(metrics.get(col, math.nan))
    return row


def run_point(rig: Rig, point: int, mode: str, values: Sequence[tuple[str, float]],
              scenario: Scenario) -> dict:
    """Runs one point under ``mode`` (``imc``/``pid``) on ``rig`` and returns its row
    (``row_for``): status ``ok`` with the metrics of both joints, or ``failed`` with the
    FMU's message and NaN metrics. Parameters: ``scenario.fixed``, then ``values``, then
    ``controller.mode``."""
    params = [*scenario.fixed, *values, ("controller.mode", float(MODES[mode]))]
    try:
        s = rig.series(params, scenario.step, scenario.stop, scenario.disturbance)
        steps = rig.steps(params)
        ms = [joint_metrics(s.time, s.theta[:, j], s.tau[:, j], steps[j]) for j in (0, 1)]
    except PointFailed as e:
        return row_for(point, mode, values, "failed", str(e), {})
    return row_for(point, mode, values, "ok", "", metric_values(ms))


def run_series(plant_fmu: str | Path, controller_fmu: str | Path,
               parameters: Mapping[str, float] | Sequence[tuple[str, float]] | None = None,
               step: float = 1e-3, stop: float = 1.0,
               disturbance: Sequence[float] = (0.0, 0.0),
               system: Optional[System] = None) -> Series:
    """One coupled run on fresh instances of the archives (or extracted directories, then
    with their ``system``) ``plant_fmu`` and ``controller_fmu``: time, angles and the
    controller's torques."""
    params = list(parameters.items()) if isinstance(parameters, Mapping) else \
        list(parameters or [])
    with Rig(plant_fmu, controller_fmu, system=system) as rig:
        return rig.series(params, step, stop, disturbance)
