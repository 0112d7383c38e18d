"""The coupled SCARA system in industrial co-simulation engines, aligned like with like.

Engines (pinned in requirements.txt): libcosim (``libcosimpy``), Ecos (``ecospy``; needs
Debian's ``libtbb12``), FMPy's SSP master (``fmpy.ssp.simulation.simulate_ssp``), all three
**Jacobi** (every FMU steps from t_k with the inputs set at t_k, then all outputs are read and
all connected inputs set), and the FMU Manipulation Toolbox's containers
(``fmu-manipulation-toolbox``: the ``fmucontainer`` command builds one FMU of the two, run
here in FMPy), Jacobi by default and sequential with ``-sequential``. ``run_python_jacobi``
is the project's FMPy master (``scara_sweep.fmpy_master``, on ``fmpy.fmi2.FMU2Slave``) run
Jacobi, with the initialization of each engine, to cross-check them.

The loop is ``CONNECTIONS``, read from the SSP (``scara_sweep.system``): the paper's (angles to
the controller, torques to the plant) and the torques' time stamp, controller ``tau_time`` ->
plant ``tau_time``; the components and their archives are the SSP's too. The
controller's default ``master_algorithm = 0`` detects the master's algorithm by itself, so no
run needs a parameter for the loop.

Every ``run_*`` returns a :class:`Run` whose rows are, for each communication point t_k:
``theta1, theta2`` = the plant's angles at t_k, and ``tau1, tau2`` = the torques the plant
holds over [t_k, t_k+1] (its inputs after the exchange at t_k). ``time`` is t_k = k*h
recomputed from k (the engines' own clocks accumulate round-off; Ecos and FMPy end at
1.0000000000000007). What each engine records and how it is mapped onto these rows:

- **libcosim** (``CosimExecution``, time-series observer): sample k (step number k, time t_k)
  is taken right after the step that ends at t_k and *before* the connections are
  transferred; sample 0 is after initialization, which propagates connected values (the
  controller's first ``doStep`` sees the plant's initial angles). So the plant's ``tau`` in
  sample k is what it held over [t_k-1, t_k]; the torque it holds over [t_k, t_k+1] is the
  controller's output in sample k. Rows: plant ``theta`` and controller ``tau`` of sample k,
  k = 0..N. (libcosimpy 0.0.6 drops the last sample of any read that includes step 0: it trims
  by the count of zero step numbers; we read step 0 and steps 1..N separately.)
- **Ecos** (``EcosSimulation``, a listener): ``step`` = all FMUs step, then the connections
  are transferred, then every instance sets its inputs and *re-reads its outputs* (so the
  controller's ``tau`` after a step already reacts to the new angles: it is not what the
  plant holds). ``init`` also propagates connected values before the first step. Rows: the
  plant's ``theta`` and its *input* ``tau`` read in the listener's ``pre`` of step k
  (k = 0..N-1) and ``post`` of the last step (k = N). (Those extra reads are calls the
  controller's automatic detection sees: with ``master_algorithm = 0`` an Ecos run is not the
  FMU2Slave Jacobi loop's to rounding, only to the goal's tolerance; pinned, it is.)
- **FMPy** ``simulate_ssp``: per step, each FMU gets its inputs from the connector values,
  steps, and its outputs are read; then the connections are applied and a row is appended,
  stamped with the step's *start* time t_k but holding the values at t_k+1 (after the
  exchange). There is no row for t_0, and no exchange before the first step: every connected
  input is 0.0 in the first ``doStep`` (compare with ``run_python_jacobi(init="zero")``; for
  the default start angles 0 and zero torque at t=0 this is the same as ``"exchange"``). Rows:
  row j -> k = j+1 (k = 1..N), the plant's ``theta`` and its input ``tau``.
- **fmucontainer** (``run_fmucontainer``): the container's internal step is h. Parallel (the
  default): it sets every linked input from the outputs read after the last step, steps every
  FMU, then reads every output; ``-sequential``: FMU by FMU in declaration order, it sets the
  FMU's inputs (from outputs of this step for the FMUs before it), steps it and reads its
  outputs. Exposed outputs ``theta1``, ``theta2`` (the plant's) and ``tau1``, ``tau2`` (the
  controller's) are recorded by FMPy's ``simulate_fmu`` at t_0 and after each step. Rows:
  row k -> k (k = 0..N); the controller's torques after the step to t_k are those the plant
  holds over [t_k, t_k+1] (sequential with the controller first: the plant is given them, stamped
  t_k, before its step to t_k, and holds them over the next one, as ``tau_time`` tells it).

SSP parameter sets: ``target/ssp/ScaraRobot.ssp`` binds none (the FMUs' start values are the
paper's case); ``resources/jacobi.ssv`` (master_algorithm = 2), ``pid.ssv`` (mode = 2) and
``uncompensated.ssv`` (master_delay = 0) are system-level sets, names
``controller.<variable>``, for the engine to apply on request:

- libcosim applies the bound sets by itself (none here); libcosimpy 0.0.6 cannot select one,
  so ``run_libcosim(ssp, parameter_set=name)`` applies that set's values as initial values
  (``integer_initial_value``/``real_initial_value``), which libcosim applies after the SSP's;
- Ecos applies only a bound set named in ``init(parameter_set=name)``: ``run_ecos`` calls a
  bare ``init()`` without a name, and for a system-level set sets its values with
  ``set_integer``/``set_real`` before ``init`` (every set is complete);
- FMPy's ``simulate_ssp`` reads and validates the bindings but applies none: it applies only
  the ``ParameterSet`` passed to it, names prefixed with the component (``controller.mode``);
  ``run_fmpy_ssp`` builds that from the named set in the archive, and passes none without one.

Parameters passed as ``params`` use ``"<component>.<variable>"`` names (``plant``,
``controller``), e.g. ``{"controller.mode": 2}``; Integers and Reals are told apart by the
FMU's modelDescription.

FMI 3.0: ``target/ssp/fmi3/ScaraRobot.ssp`` (``ssp_archive("3.0")``) is the same system
around the FMI 3.0 archives of ``target/fmu/fmi3`` (``archives(fmi_version="3.0")``); an
SSP's version is that of its resources (``ssp_fmi_version``). ``run_ecos`` runs either
(its FMI 3.0 types ``Float64``/``Int32`` are Real/Integer, ``_KIND``); ``run_fmpy_ssp`` and
``run_libcosim`` take either archive, but FMPy 0.3.32's ``simulate_ssp`` and libcosim 0.11
(libcosimpy 0.0.6) refuse an FMI 3.0 one (``test_engines_fmi3.py`` measures how;
docs/engines.md, "FMI 3.0").
"""

from __future__ import annotations

import dataclasses
import io
import json
import shutil
import subprocess
import sys
import time as _time
import zipfile
from pathlib import Path
from typing import Mapping, Optional, Sequence

import numpy as np
from fmpy import read_model_description
from lxml import etree
from scara_sweep import fmpy_master
from scara_sweep import system as systems

PYTHON_DIR = Path(__file__).resolve().parent
sys.path.insert(0, str(PYTHON_DIR))

from conftest import FMI3_DIR, fmu_dir  # noqa: E402

H = 1e-3
STOP = 1.0
ANGLES = ("theta1", "theta2")
TORQUES = ("tau1", "tau2")
#: The coupled system of ScaraRobot.ssp (`$SCARA_SSP_DIR`, else `ssp/` beside the archives).
SYSTEM = systems.load(systems.ROBOT, fmu_dir())
#: The component names of the SSP (and of every run here) and their archives' stems.
COMPONENTS = {c: Path(f).stem for c, f in SYSTEM.components.items()}
#: (output component, variable) -> (input component, variable): the SSP's connections.
CONNECTIONS = SYSTEM.pairs()
NS = systems.NS


@dataclasses.dataclass
class Run:
    """One coupled run, rows aligned as the module docstring says."""

    engine: str
    k: np.ndarray  # communication point indices
    time: np.ndarray  # k * h
    theta1: np.ndarray
    theta2: np.ndarray
    tau1: np.ndarray
    tau2: np.ndarray
    #: Wall time of the stepping loop per coupled step [ns] (FMPy: the whole simulate_ssp call,
    #: extraction and instantiation included: it cannot be split).
    ns_per_step: float
    #: The messages the run logged through the importer's logger, ``(status, message)``
    #: (fmucontainer only: the container's own and, prefixed with the FMU's name, the
    #: embedded FMUs').
    log: list = dataclasses.field(default_factory=list)
    #: The status the importer got from every ``fmi2DoStep`` (fmucontainer only).
    do_step_statuses: list = dataclasses.field(default_factory=list)

    def columns(self) -> np.ndarray:
        return np.column_stack([self.theta1, self.theta2, self.tau1, self.tau2])


def compare(a: Run, b: Run) -> tuple[float, float, int]:
    """(max |d theta| [rad], max |d tau| [N.m], rows compared) over the common k."""
    common, ia, ib = np.intersect1d(a.k, b.k, return_indices=True)
    if len(common) == 0:
        raise ValueError(f"{a.engine} and {b.engine} share no communication point")
    d = np.abs(a.columns()[ia] - b.columns()[ib])
    return float(d[:, :2].max()), float(d[:, 2:].max()), len(common)


def _run(engine, k, rows, ns, h):
    rows = np.asarray(rows, dtype=float)
    k = np.asarray(k, dtype=int)
    return Run(engine, k, k * h, *rows.T, ns_per_step=ns)


def archives(directory: Optional[Path] = None, fmi_version: str = "2.0") -> dict[str, Path]:
    """``{component: archive}`` of the system in ``directory``, else in the directory of the
    ``fmi_version`` archives (``fmu_dir()``; FMI 3.0: its ``fmi3/``)."""
    if directory is None:
        directory = {"2.0": fmu_dir(), "3.0": fmu_dir() / FMI3_DIR}[fmi_version]
    return SYSTEM.archives(Path(directory))


def ssp_archive(fmi_version: str = "2.0") -> Path:
    """The ScaraRobot.ssp the system is read from (``systems.ssp_dir``: `$SCARA_SSP_DIR`,
    else ``ssp/`` next to the ``.fmu`` archives' directory: ``target/ssp/ScaraRobot.ssp``,
    written by ``cargo xtask fmu``); ``fmi_version="3.0"``: the one around the FMI 3.0
    archives, ``fmi3/ScaraRobot.ssp`` in that directory (``target/ssp/fmi3/ScaraRobot.ssp``)."""
    if fmi_version == "2.0":
        return systems.ssp_path(systems.ROBOT, fmu_dir())
    if fmi_version != "3.0":
        raise ValueError(f"FMI version {fmi_version!r}")
    path = systems.ssp_dir(fmu_dir()) / FMI3_DIR / f"{systems.ROBOT}.ssp"
    if not path.is_file():
        raise systems.SspError(f"{path} does not exist: `cargo xtask fmu` writes it")
    return path


def ssp_fmi_version(ssp: Path) -> str:
    """The ``fmiVersion`` of the ``.fmu`` resources of ``ssp`` (all of them: ``ValueError``
    if they differ or there is none)."""
    found = set()
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.startswith("resources/") and name.endswith(".fmu"):
                with zipfile.ZipFile(io.BytesIO(z.read(name))) as fmu:
                    root = etree.fromstring(fmu.read("modelDescription.xml"))
                found.add(root.get("fmiVersion"))
    if len(found) != 1:
        raise ValueError(f"{ssp}: the FMUs' fmiVersion are {sorted(found)}")
    return found.pop()


def _split(params: Mapping[str, object]) -> dict[str, dict[str, object]]:
    try:
        return SYSTEM.split(params)
    except ValueError as e:
        raise KeyError(str(e)) from None


#: ``"real"`` or ``"integer"``: how an engine's API sets a variable of each FMPy type (FMI
#: 2.0: Real, Integer, Enumeration; FMI 3.0: Float64, Int32, Enumeration).
_KIND = {"Real": "real", "Float64": "real",
         "Integer": "integer", "Int32": "integer", "Enumeration": "integer"}


def _types(path: Path) -> dict[str, tuple[int, str]]:
    md = read_model_description(str(path))
    return {v.name: (v.valueReference, v.type) for v in md.modelVariables}


# --- SSP reading ---------------------------------------------------------------------------


def ssp_document(ssp: Path) -> etree._Element:
    """The archive's SystemStructure.ssd, parsed with lxml (for the tests of its XML)."""
    with zipfile.ZipFile(ssp) as z:
        return etree.fromstring(z.read("SystemStructure.ssd"))


def ssp_experiment(ssp: Path) -> tuple[float, float, float]:
    """(start, stop, fixed step) of the SSD: DefaultExperiment and its OSP annotation."""
    return systems.read(ssp).experiment


def ssp_parameter_sets(ssp: Path) -> dict[str, dict[str, object]]:
    """``{set name: {"<component>.<variable>": value}}`` of the archive
    (``system.System.parameter_sets``): the sets bound to a component, then every other
    ``resources/*.ssv`` (system-level sets)."""
    return {k: dict(v) for k, v in systems.read(ssp).parameter_sets.items()}


def ssp_bound_sets(ssp: Path) -> set[str]:
    """The names of the parameter sets the SSD binds to a component."""
    return set(systems.read(ssp).bound_sets)


# --- reference: the FMPy master, Jacobi --------------------------------------------------


def run_python_jacobi(params: Mapping[str, object] = {}, h: float = H, stop: float = STOP,
                      init: str = "exchange", fmus: Optional[Mapping[str, Path]] = None) -> Run:
    """Jacobi on ``FMU2Slave`` (``fmpy_master.simulate``): at t_k read the angles and the
    torques, then every output, set every connected input, then step every FMU from t_k.
    ``init="exchange"``: in Initialization Mode the connected values are exchanged once per
    FMU (two Jacobi passes: the controller sees the plant's initial angles and the plant the
    torque computed from them), then at t_0 as at every point (libcosim, Ecos); ``"zero"``:
    no exchange before the first step, the connected inputs hold 0.0 over [t_0, t_1] (FMPy's
    simulate_ssp)."""
    inits = {"exchange": "jacobi", "zero": "zero"}
    if init not in inits:
        raise ValueError(init)
    fmus = dict(fmus or archives())
    run = fmpy_master.simulate(SYSTEM, fmus, fmpy_master.uniform_points(h, stop),
                               fmpy_master.COUPLED_RECORD, dict(params),
                               algorithm="jacobi", initialization=inits[init], stop=stop)
    n = len(run.rows) - 1
    rows = np.column_stack([run.rows[x] for x in ANGLES + TORQUES])
    return _run("python_jacobi", range(n + 1), rows, run.loop_seconds / n * 1e9, h)


# --- libcosim --------------------------------------------------------------------------------


def _libcosim():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    return CosimExecution, CosimObserver, CosimLocalSlave, CosimVariableType


def _cosim_error() -> str:
    """libcosim's last error message (``cosim_last_error_message``)."""
    from libcosimpy._internal import get_last_error_message

    return get_last_error_message()


def _cosim_slave(CosimLocalSlave, path: Path, name: str):
    """``CosimLocalSlave(path, name)``, refused with libcosim's message when libcosim could not
    create it: libcosimpy 0.0.6 keeps the NULL pointer ``cosim_local_slave_create`` returns,
    and ``add_local_slave`` with it ends the process (SIGSEGV)."""
    slave = CosimLocalSlave(fmu_path=str(path), instance_name=name)
    if not slave.ptr():
        raise RuntimeError(f"libcosim: {_cosim_error()}")
    return slave


def _cosim_variables(ex, index):
    return {v.name.decode(): (v.reference, v.type) for v in ex.slave_variables(index)}


def _cosim_set(ex, index, variables, name, value, CosimVariableType):
    vr, ty = variables[name]
    if ty == CosimVariableType.INTEGER.value:
        ok = ex.integer_initial_value(index, vr, int(value))
    elif ty == CosimVariableType.REAL.value:
        ok = ex.real_initial_value(index, vr, float(value))
    else:
        raise TypeError(f"{name}: libcosim type {ty}")
    if not ok:
        raise RuntimeError(f"libcosim: cannot set initial value {name} = {value}")


def run_libcosim(ssp: Optional[Path] = None, parameter_set: Optional[str] = None,
                 params: Mapping[str, object] = {}, h: float = H, stop: float = STOP,
                 fmus: Optional[Mapping[str, Path]] = None, fmi_version: str = "2.0") -> Run:
    """libcosim: ``ssp`` given -> ``CosimExecution.from_ssp_file`` (step from the SSD's OSP
    annotation; the named ``parameter_set`` of the archive applied on top as initial values,
    see the module docstring; ``None``: nothing); else the FMUs of ``fmus`` (default: the
    ``fmi_version`` archives) added as local slaves and connected through the API, fixed step
    ``h``. ``params`` are set as initial values in both cases. libcosim 0.11 imports FMI 1.0
    and 2.0 only: for an FMI 3.0 archive ``RuntimeError`` with libcosim's message (checked
    before libcosimpy 0.0.6 would use the NULL slave it returns)."""
    CosimExecution, CosimObserver, CosimLocalSlave, CosimVariableType = _libcosim()
    if ssp is not None:
        _, stop, h = ssp_experiment(ssp)
        try:
            ex = CosimExecution.from_ssp_file(str(ssp))
        except AssertionError:  # libcosimpy asserts a non-NULL execution
            raise RuntimeError(f"libcosim: {_cosim_error()}") from None
        index = {c: ex.slave_index_from_instance_name(c) for c in COMPONENTS}
        extra = dict(ssp_parameter_sets(ssp)[parameter_set]) if parameter_set else {}
    else:
        ex = CosimExecution.from_step_size(round(h * 1e9))
        fmus = fmus or archives(fmi_version=fmi_version)
        index = {c: ex.add_local_slave(_cosim_slave(CosimLocalSlave, fmus[c], c))
                 for c in COMPONENTS}
        extra = {}
    variables = {c: _cosim_variables(ex, i) for c, i in index.items()}
    if ssp is None:
        for (a, x), (b, y) in CONNECTIONS:
            rc = ex.connect_real_variables(index[a], variables[a][x][0],
                                           index[b], variables[b][y][0])
            if rc != 0:
                raise RuntimeError(f"libcosim: cannot connect {a}.{x} -> {b}.{y}")
    extra.update(params)
    for comp, values in _split(extra).items():
        for name, value in values.items():
            _cosim_set(ex, index[comp], variables[comp], name, value, CosimVariableType)
    obs = CosimObserver.create_time_series()
    ex.add_observer(obs)
    wanted = [("plant", x) for x in ANGLES] + [("controller", x) for x in TORQUES]
    for c, x in wanted:
        obs.start_time_series(index[c], variables[c][x][0], CosimVariableType.REAL)
    n = round(stop / h)
    start = _time.perf_counter()
    if not ex.step(n):
        raise RuntimeError("libcosim: step failed")
    ns = (_time.perf_counter() - start) / n * 1e9
    cols = []
    for c, x in wanted:
        i, vr = index[c], variables[c][x][0]
        # Two reads: libcosimpy trims a read that contains step 0 by one sample.
        _, s0, v0 = obs.time_series_real_samples(i, vr, from_step=0, sample_count=2)
        _, s1, v1 = obs.time_series_real_samples(i, vr, from_step=1, sample_count=n)
        steps = list(s0[:1]) + list(s1)
        if steps != list(range(n + 1)):
            raise RuntimeError(f"libcosim: {c}.{x} samples for steps {steps[:3]}...{steps[-2:]}")
        cols.append(list(v0[:1]) + list(v1))
    ex.stop()
    return _run("libcosim", range(n + 1), np.array(cols).T, ns, h)


# --- Ecos ------------------------------------------------------------------------------------


def _ecos():
    try:
        import ecospy
    except OSError as e:  # the bundled libecosc.so needs libtbb.so.12
        raise ImportError(f"ecospy cannot load its library ({e}): install Debian's libtbb12 "
                          "(`sudo apt-get install libtbb12`)") from e
    ecospy.EcosLib().set_log_level("warn")
    return ecospy


def run_ecos(ssp: Optional[Path] = None, parameter_set: Optional[str] = None,
             params: Mapping[str, object] = {}, h: float = H, stop: float = STOP,
             fmus: Optional[Mapping[str, Path]] = None, record: bool = True,
             fmi_version: str = "2.0") -> Run:
    """Ecos: ``ssp`` given -> ``EcosSimulation(ssp_path=...)`` with the SSD's step (Ecos takes
    the step from its caller) and ``init(parameter_set=parameter_set)`` for a bound set, a bare
    ``init()`` for none or a system-level set (its values set before); else an
    ``EcosSimulationStructure`` with the FMUs of ``fmus`` (default: the ``fmi_version``
    archives) and ``make_real_connection``. ``params`` are set with
    ``set_integer``/``set_real`` before ``init``. ``record=False`` (timing only) adds no
    listener and returns no rows. The FMI version of an SSP is its resources'."""
    ecospy = _ecos()
    if ssp is not None:
        fmi_version = ssp_fmi_version(ssp)
        _, stop, h = ssp_experiment(ssp)
        sim = ecospy.EcosSimulation(ssp_path=str(ssp), step_size=h)
        fmus = None
        if parameter_set is not None and parameter_set not in ssp_bound_sets(ssp):
            # A system-level set of the archive: complete, so applied alone, by value.
            params = {**ssp_parameter_sets(ssp)[parameter_set], **params}
            parameter_set = None
    else:
        fmus = fmus or archives(fmi_version=fmi_version)
        ss = ecospy.EcosSimulationStructure()
        for c in COMPONENTS:
            ss.add_model(c, str(fmus[c]))
        for (a, x), (b, y) in CONNECTIONS:
            ss.make_real_connection(f"{a}::{x}", f"{b}::{y}")
        sim = ecospy.EcosSimulation(structure=ss, step_size=h)
        parameter_set = None
    # The SSP's resources are these archives byte for byte (test_ssp.py, test_engines_fmi3.py).
    types = {c: _types(p) for c, p in (fmus or archives(fmi_version=fmi_version)).items()}
    for comp, values in _split(params).items():
        for name, value in values.items():
            ty = types[comp][name][1]
            if _KIND.get(ty) == "real":
                sim.set_real(f"{comp}::{name}", float(value))
            elif _KIND.get(ty) == "integer":
                sim.set_integer(f"{comp}::{name}", int(value))
            else:
                raise TypeError(f"{comp}.{name}: {ty}")

    ids = [f"plant::{x}" for x in ANGLES + TORQUES]
    rows: list[list[float]] = []

    class Recorder(ecospy.SimulationListener):
        def pre(self, info):
            rows.append([sim.get_real(i) for i in ids])

        def post(self, info):
            pass

    if record:
        sim.add_listener("scara_rows", Recorder())
    ok = sim.init(parameter_set=parameter_set) if parameter_set is not None else sim.init()
    if not ok:
        raise RuntimeError(f"Ecos: init failed: {ecospy.EcosLib.get_last_error()}")
    n = round(stop / h)
    start = _time.perf_counter()
    sim.step(n)
    ns = (_time.perf_counter() - start) / n * 1e9
    if record:
        rows.append([sim.get_real(i) for i in ids])  # after the last step: k = n
    sim.terminate()
    sim.free()
    if not record:
        return _run("ecos", [], np.empty((0, 4)), ns, h)
    return _run("ecos", range(n + 1), rows, ns, h)


# --- FMPy simulate_ssp -------------------------------------------------------------------------


def run_fmpy_ssp(ssp: Optional[Path] = None, parameter_set: Optional[str] = None,
                 params: Mapping[str, object] = {}, h: float = H, stop: float = STOP,
                 fmi_version: str = "2.0") -> Run:
    """FMPy's ``simulate_ssp`` on ``ssp`` (default: the shipped archive), with a
    ``ParameterSet`` made of the named set of the archive (FMPy applies none of the SSD's by
    itself) and ``params`` on top; with neither, no ``ParameterSet`` at all (``None``, FMPy's
    default). FMPy has no API to couple FMUs other than an SSD, so the
    "API" coupling is the shipped archive with ``parameter_set=None`` and ``params`` passed
    as FMPy's ``parameter_set`` argument (``ssp_archive(fmi_version)``). ``h``/``stop`` are the
    caller's (FMPy reads no step from the SSD); with ``ssp`` given they come from the SSD's
    experiment. FMPy 0.3.32 runs FMI 1.0 and 2.0 FMUs only: an FMI 3.0 archive fails in
    ``simulate_ssp`` (docs/engines.md, "FMI 3.0")."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    if ssp is None:
        ssp = ssp_archive(fmi_version)
    else:
        _, stop, h = ssp_experiment(ssp)
    values = dict(ssp_parameter_sets(ssp)[parameter_set]) if parameter_set else {}
    values.update(params)
    pset = ParameterSet(name=parameter_set or "api", parameters=[
        Parameter(name=name, value=value) for name, value in values.items()]) if values else None
    start = _time.perf_counter()
    result = simulate_ssp(str(ssp), start_time=0.0, stop_time=stop, step_size=h,
                          parameter_set=pset)
    n = len(result)
    ns = (_time.perf_counter() - start) / n * 1e9
    if n != round(stop / h):
        raise RuntimeError(f"FMPy simulate_ssp made {n} steps, not {round(stop / h)}")
    rows = np.column_stack([result[f"plant.{x}"] for x in ANGLES + TORQUES])
    return _run("fmpy_ssp", range(1, n + 1), rows, ns, h)


# --- FMU Manipulation Toolbox: fmucontainer ------------------------------------------------

#: The container's name of each component's FMU (the archive's file name).
CONTAINER_FMU = {c: f"{m}.fmu" for c, m in COMPONENTS.items()}
#: The container's exposed outputs: (component, variable), exposed under the variable's name.
CONTAINER_OUTPUTS = [("plant", x) for x in ANGLES] + [("controller", x) for x in TORQUES]


@dataclasses.dataclass
class Container:
    """One container built by ``build_fmucontainer``: its archive and, from the toolbox's
    ``-dump-json``, the links it made (``CONNECTIONS`` form) and whether it is sequential."""

    path: Path
    links: list
    sequential: bool


def fmucontainer_command() -> Path:
    """The toolbox's ``fmucontainer`` command, beside the running interpreter (the venv's)."""
    path = Path(sys.executable).parent / "fmucontainer"
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist: install requirements.txt "
                                "(fmu-manipulation-toolbox)")
    return path


def container_description(name: str, order: Sequence[str], params: Mapping[str, object] = {},
                          links: Optional[Sequence] = None) -> dict:
    """The JSON description of a container of the plant and the controller, declared in
    ``order`` (the order a sequential container steps them in), exposing
    ``CONTAINER_OUTPUTS``; ``params`` as start values. ``links=None``: the toolbox's
    default, links by name (auto_link: the five of ``CONNECTIONS``, ``tau_time``
    included); else exactly those links (auto_link off)."""
    fmu = CONTAINER_FMU
    desc: dict = {
        "name": f"{name}.fmu",
        "step_size": H,
        "fmu": [fmu[c] for c in order],
        "output": [[fmu[c], x, x] for c, x in CONTAINER_OUTPUTS],
    }
    if links is not None:
        desc["auto_link"] = False
        desc["link"] = [[fmu[a], x, fmu[b], y] for (a, x), (b, y) in links]
    if params:
        desc["start"] = [[fmu[c], n, str(v)] for c, values in _split(params).items()
                         for n, v in values.items()]
    return desc


def build_fmucontainer(directory: Path, name: str, order: Sequence[str] = ("plant", "controller"),
                       sequential: bool = False, params: Mapping[str, object] = {},
                       links: Optional[Sequence] = None,
                       fmus: Optional[Mapping[str, Path]] = None) -> Container:
    """``fmucontainer -container <name>.json -fmu-directory <directory> -dump-json
    [-sequential]``: the FMUs of ``fmus`` copied into ``directory`` and the description of
    ``container_description`` written there; the container is ``directory/<name>.fmu``.
    Raises ``RuntimeError`` if the command fails."""
    if "." in name:
        raise ValueError(f"container name {name!r}: no dot (the toolbox names its dump after "
                         "the description's stem up to its first dot)")
    directory = Path(directory)
    fmus = fmus or archives()
    for c, path in fmus.items():
        shutil.copyfile(path, directory / CONTAINER_FMU[c])
    (directory / f"{name}.json").write_text(
        json.dumps(container_description(name, order, params, links), indent=1))
    cmd = [str(fmucontainer_command()), "-container", f"{name}.json",
           "-fmu-directory", str(directory), "-dump-json"] + (["-sequential"] if sequential else [])
    proc = subprocess.run(cmd, cwd=directory, capture_output=True, text=True, timeout=300)
    path = directory / f"{name}.fmu"
    if proc.returncode != 0 or not path.is_file():
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n"
                           f"{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
    dump = json.loads((directory / f"{name}-dump.json").read_text())
    component = {v: k for k, v in CONTAINER_FMU.items()}
    made = [((component[a], x), (component[b], y)) for a, x, b, y in dump.get("link", [])]
    return Container(path, made, bool(dump.get("sequential")))


#: The labels FMPy's default logger (``fmpy.fmi1.printLogMessage``) prints, by status.
_FMPY_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


def _fmpy_log(text: str) -> list:
    """``(status, message)`` of each message FMPy's default logger printed into ``text``
    (``[LABEL] message``; a line without a label continues the message before it)."""
    log: list = []
    for line in text.splitlines():
        label, _, message = line.partition("] ")
        if line.startswith("[") and label[1:] in _FMPY_LABELS:
            log.append((_FMPY_LABELS.index(label[1:]), message))
        elif log:
            log[-1] = (log[-1][0], log[-1][1] + "\n" + line)
    return log


def run_fmucontainer(container: Container, h: float = H, stop: float = STOP) -> Run:
    """The container in FMPy's ``simulate_fmu``, fixed step ``h``, recording
    ``CONTAINER_OUTPUTS`` every step; the messages logged (``Run.log``) and the status of
    every ``fmi2DoStep`` (``Run.do_step_statuses``) are kept. Nothing is set: the container's
    start values are its description's.

    The messages are read from what FMPy's default logger prints: ``simulate_fmu``'s own
    ``logger`` argument would replace the one logger of FMPy's native proxy
    (``fmpy/logging``, ``addLoggerProxy``) for the whole process, with a callback freed when
    the call returns, and crash the next FMU that logs."""
    import contextlib
    import io

    from fmpy import simulate_fmu

    statuses: list = []

    def calls(line: str):
        if line.startswith("fmi2DoStep("):
            statuses.append(line.rsplit("-> ", 1)[-1].strip())

    n = round(stop / h)
    printed = io.StringIO()
    start = _time.perf_counter()
    with contextlib.redirect_stdout(printed):
        result = simulate_fmu(str(container.path), start_time=0.0, stop_time=stop,
                              step_size=h, output_interval=h,
                              output=[x for _, x in CONTAINER_OUTPUTS], fmi_call_logger=calls)
    ns = (_time.perf_counter() - start) / n * 1e9
    if len(result) != n + 1:
        raise RuntimeError(f"fmucontainer: {len(result)} rows, not {n + 1}")
    rows = np.column_stack([result[x] for x in ANGLES + TORQUES])
    run = _run("fmucontainer" + (" -sequential" if container.sequential else ""), range(n + 1),
               rows, ns, h)
    run.log, run.do_step_statuses = _fmpy_log(printed.getvalue()), statuses
    return run


# --- the FMPy reference loop --------------------------------------------------------------------


def run_reference(algorithm: str = "gauss-seidel", order: Optional[Sequence[str]] = None,
                  params: Mapping[str, object] = {}, h: float = H, stop: float = STOP,
                  fmus: Optional[Mapping[str, Path]] = None) -> Run:
    """``fmpy_master.run_coupled`` (the FMPy master on FMU2Slave that the Rust master is
    checked against) as a ``Run``: its rows are the angles at t_k and the torques the plant is given
    for its step from t_k (what it holds over [t_k, t_k+1], except staggered with the
    controller first: those stamped t_k+1, which it holds over the next step)."""
    fmus = fmus or archives()
    start = _time.perf_counter()
    rows = fmpy_master.run_coupled(fmus["plant"], fmus["controller"], h=h, stop=stop,
                                   parameters=dict(params), algorithm=algorithm,
                                   order=order, system=SYSTEM)
    n = len(rows) - 1
    ns = (_time.perf_counter() - start) / max(n, 1) * 1e9
    cols = np.column_stack([rows[x] for x in ANGLES + TORQUES])
    return _run(f"reference {algorithm}", range(n + 1), cols, ns, h)


ENGINES = {"libcosim": run_libcosim, "ecos": run_ecos, "fmpy_ssp": run_fmpy_ssp}
#: The ``init`` of ``run_python_jacobi`` that each engine's initialization matches.
ENGINE_INIT = {"libcosim": "exchange", "ecos": "exchange", "fmpy_ssp": "zero"}
