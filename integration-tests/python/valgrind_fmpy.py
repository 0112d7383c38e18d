"""Memcheck driver: every FMU through FMPy, many lifecycles and many FMU states.

A plain script, not a pytest module (no ``test_`` prefix, nothing collected). ``cargo xtask
valgrind`` runs it under valgrind; by hand, from the project root::

    PYTHONMALLOC=malloc valgrind --leak-check=full --show-leak-kinds=definite,indirect \\
        --errors-for-leak-kinds=definite,indirect --error-exitcode=1 --keep-debuginfo=yes \\
        --suppressions=integration-tests/valgrind/python.supp \\
        integration-tests/python/.venv/bin/python integration-tests/python/valgrind_fmpy.py

For each FMU of ``fmus.json`` in the archives' directory (the registry ``fmu_registry::FMUS``,
written by ``cargo xtask fmu``; each extracted once):

- ``--cycles`` (1000) instantiate/free cycles on one loaded library: ``fmi2Instantiate``, then
  one of: free at once (after ``fmi2SetDebugLogging``); setup, initialize, steps, terminate;
  an illegal call (Error, logged), then free in the Error state; Reset mid-run and run again;
  then ``fmi2FreeInstance`` (through FMPy's binding, without its ``dlclose``). Logging
  alternates on and off.
- ``--reloads`` (100) of the same cycles, each with a new ``FMU2Slave`` (``dlopen``) and
  FMPy's ``freeInstance`` (``fmi2FreeInstance``, then ``dlclose``; no other instance holds
  the library, so it is really unloaded).
- ``--states`` (1000) rounds of FMU-state calls on one running instance: get (new), get into
  the existing state, serialize, deserialize (new, and into an existing state every other
  round), step, set, free; every 100 rounds a corrupted buffer is rejected (Error), then
  Reset and set back; the values after each set equal those of the first round. The instance
  is freed with two states still outstanding (``fmi2FreeInstance`` frees them).

The logger is FMPy's C proxy (it ``vsnprintf``s each message, as FMPy does) in front of a C
no-op (libc ``free`` of the NULL componentEnvironment): no Python code runs while an FMU
function is on the stack, so any report whose top frames are in Python, numpy or ld.so has
no FMU frame below them (what keeps integration-tests/valgrind/python.supp from hiding an FMU report).
The outputs, status values and serialized states the FMUs return are compared with libc's
``memcmp``, so an uninitialised byte among them is reported there, not inside libpython.

Exit status 0 when every check passed (valgrind's verdict is its own exit status).
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import shutil
import struct
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from fmpy import calloc, extract, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2LastSuccessfulTime,
)

PROJECT_ROOT = Path(__file__).resolve().parents[2]
H = 1e-3
FMI2_ERROR = 3

#: Per FMU: Real (and Integer) parameters set while Instantiated, the Real inputs driven at
#: each step, the Real outputs read back. An FMU not listed: no parameters, all its Real inputs
#: and outputs.
CASES = {
    "ScaraPlant": {
        "parameters": {"m2": 0.07, "theta1_start": 0.2},
        "inputs": ("tau1", "tau2"),
        "outputs": ("theta1", "theta2", "omega1", "omega2", "x", "y"),
    },
    "ScaraController": {
        "parameters": {"step_theta1": 0.3, "step_time": 0.0},
        "inputs": ("theta1", "theta2"),
        "outputs": ("tau1", "tau2", "theta1_ref_filtered"),
    },
    "ScaraTrajectory": {
        # The line from t = 0: the outputs move at every step (the default path holds).
        "parameters": {"t_start": 0.0, "duration": 0.05},
        "integers": {"path": 2},
        "inputs": (),
        "outputs": ("theta1_ref", "theta2_ref", "omega1_ref", "omega2_ref", "x_ref", "y_ref"),
    },
}


def callbacks() -> fmi2CallbackFunctions:
    """FMPy's callbacks, with a C no-op behind FMPy's formatting proxy as the logger."""
    cb = fmi2CallbackFunctions()
    # free(componentEnvironment = NULL): a no-op that ignores the other arguments.
    cb.logger = ctypes.cast(ctypes.CDLL(None).free, fmi2CallbackLoggerTYPE)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = None
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(ctypes.byref(cb))
    return cb


def fmu_dir() -> Path:
    """As integration-tests/python/conftest.py: $SCARA_FMU_DIR, $CARGO_TARGET_DIR/fmu, target/fmu."""
    env = os.environ.get("SCARA_FMU_DIR")
    if env:
        return Path(env).resolve()
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        return (Path.cwd() / target).resolve() / "fmu"
    return PROJECT_ROOT / "target" / "fmu"


class Check(Exception):
    pass


def expect(cond, what):
    if not cond:
        raise Check(what)


_LIBC = ctypes.CDLL(None)
_LIBC.memcmp.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t]
_LIBC.memcmp.restype = ctypes.c_int


def defined(data: bytes, what: str):
    """Compares ``data`` with a copy of itself with libc's memcmp, which looks at every byte:
    under memcheck an undefined byte (an uninitialised value from an FMU, copied through
    ctypes and Python unchecked) is reported at memcmp (memcheck's own), where no
    suppression applies. Python's own comparisons would report it inside libpython."""
    a = ctypes.create_string_buffer(data, len(data))
    b = ctypes.create_string_buffer(data, len(data))
    expect(_LIBC.memcmp(a, b, len(data)) == 0, f"{what}: memcmp")


def reals(values, what: str) -> list[float]:
    """``values`` after checking that every bit is defined."""
    defined(struct.pack(f"={len(values)}d", *values), what)
    return values


def reals_of(root, causality: str) -> tuple[str, ...]:
    """The names of the Real variables of ``causality`` of a modelDescription."""
    return tuple(v.get("name") for v in root.find("ModelVariables")
                 if v.get("causality") == causality and v.find("Real") is not None)


def registry(directory: Path) -> list[dict] | None:
    """The FMUs of ``directory/fmus.json`` (``cargo xtask fmu``), None if it is missing."""
    path = directory / "fmus.json"
    if not path.is_file():
        return None
    return json.loads(path.read_text())["fmus"]


class Model:
    """One extracted archive: what a new FMU2Slave needs, and how to drive it."""

    def __init__(self, archive: Path, workdir: Path):
        self.unzipdir = str(extract(str(archive), unzipdir=str(workdir / archive.stem)))
        # The standard library's parser, not FMPy's read_model_description: lxml would add
        # its own valgrind noise (the FMUs' XML is checked by the pytest suite).
        root = ElementTree.parse(Path(self.unzipdir, "modelDescription.xml")).getroot()
        self.name = root.find("CoSimulation").get("modelIdentifier")
        self.guid = root.get("guid")
        vr = {v.get("name"): int(v.get("valueReference"))
              for v in root.find("ModelVariables")}
        case = CASES.get(self.name) or {
            "parameters": {},
            "inputs": reals_of(root, "input"),
            "outputs": reals_of(root, "output"),
        }
        self.parameters = ([vr[n] for n in case["parameters"]],
                           [float(v) for v in case["parameters"].values()])
        integers = case.get("integers", {})
        self.integers = ([vr[n] for n in integers], [int(v) for v in integers.values()])
        self.inputs = [vr[n] for n in case["inputs"]]
        self.outputs = [vr[n] for n in case["outputs"]]
        self.callbacks = callbacks()

    def slave(self, name: str) -> FMU2Slave:
        """A new FMU2Slave: loads the library."""
        return FMU2Slave(guid=self.guid, unzipDirectory=self.unzipdir,
                         modelIdentifier=self.name, instanceName=name)

    def instantiate(self, fmu: FMU2Slave, logging_on=False):
        fmu.instantiate(visible=False, callbacks=self.callbacks, loggingOn=logging_on)

    def initialize(self, fmu: FMU2Slave, stop: float | None):
        """Setup, the parameters (while Instantiated), enter and exit initialization."""
        fmu.setupExperiment(tolerance=None, startTime=0.0, stopTime=stop)
        fmu.setReal(*self.parameters)
        fmu.setInteger(*self.integers)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()

    def step(self, fmu: FMU2Slave, k: int):
        """Inputs as a function of k, then a step from t_k = k*h."""
        u = 0.01 * ((k % 7) - 3)
        fmu.setReal(self.inputs, [u * (-0.5) ** i for i in range(len(self.inputs))])
        fmu.doStep(k * H, H, noSetFMUStatePriorToCurrentPoint=False)


def lifecycle(m: Model, fmu: FMU2Slave, i: int):
    """fmi2Instantiate, then one of four paths by ``i``; logging on for even ``i``. The caller
    frees the instance."""
    variant = i % 4
    m.instantiate(fmu, logging_on=i % 2 == 0)
    if variant == 0:
        fmu.setDebugLogging(True, ["logStatusError", "logEvents"])
        return
    m.initialize(fmu, stop=1.0)
    for k in range(5):
        m.step(fmu, k)
    values = reals(fmu.getReal(m.outputs), f"{m.name} outputs")
    expect(all(v == v for v in values), f"{m.name}: NaN output")
    if variant == 1:
        fmu.terminate()
        last = reals([fmu.getRealStatus(fmi2LastSuccessfulTime)], f"{m.name} status")[0]
        expect(last == 5 * H,
               f"{m.name}: last successful time")
    elif variant == 2:
        try:  # an unknown value reference: Error (logged), instance in state Error
            fmu.getReal([999_999])
            raise Check(f"{m.name}: getReal of an unknown value reference succeeded")
        except FMICallException as e:
            expect(e.status == FMI2_ERROR, f"{m.name}: status {e.status}, expected Error")
    else:
        fmu.reset()  # mid-run, then set up and run again
        m.initialize(fmu, stop=1.0)
        for k in range(3):
            m.step(fmu, k)


def lifecycles(m: Model, n: int):
    """``n`` instantiate/free cycles on one loaded library."""
    fmu = m.slave(f"{m.name}-cycles")
    try:
        for i in range(n):
            lifecycle(m, fmu, i)
            fmu.fmi2FreeInstance(fmu.component)  # FMPy's freeInstance would also dlclose
    finally:
        fmu.freeLibrary()


def reloads(m: Model, n: int):
    """``n`` cycles of load (new FMU2Slave), lifecycle, freeInstance (then dlclose)."""
    for i in range(n):
        fmu = m.slave(f"{m.name}-{i}")
        lifecycle(m, fmu, i)
        fmu.freeInstance()


def states(m: Model, n: int):
    """``n`` rounds of the six FMU-state functions on one instance at t = 50 h."""
    fmu = m.slave(f"{m.name}-states")
    try:
        m.instantiate(fmu)
        m.initialize(fmu, stop=None)
        for k in range(50):
            m.step(fmu, k)
        reference = None
        for i in range(n):
            s = fmu.getFMUstate()
            fmu.fmi2GetFMUstate(fmu.component, ctypes.byref(s))  # into the existing state
            data = fmu.serializeFMUstate(s)
            defined(data, f"{m.name} serialized state")
            s2 = fmu.deSerializeFMUstate(data)
            if i % 2:
                fmu.deSerializeFMUstate(data, state=s2)  # into an existing state
            m.step(fmu, 50)
            fmu.setFMUstate(s2)
            values = [v.hex() for v in reals(fmu.getReal(m.outputs), f"{m.name} outputs")]
            reference = reference or values
            expect(values == reference, f"{m.name}: restored values differ in round {i}")
            if i % 100 == 99:
                bad = bytearray(data)
                bad[-1] ^= 0xFF  # the payload hash
                try:
                    fmu.deSerializeFMUstate(bytes(bad))
                    raise Check(f"{m.name}: a corrupted state was accepted")
                except FMICallException as e:
                    expect(e.status == FMI2_ERROR,
                           f"{m.name}: status {e.status}, expected Error")
                fmu.reset()  # out of the Error state, then back to t = 50 h
                fmu.setFMUstate(s)
            fmu.freeFMUstate(s)
            if i >= 2:
                fmu.freeFMUstate(s2)  # the first two are left for fmi2FreeInstance
    finally:
        fmu.freeInstance()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu-dir", type=Path, default=None,
                   help="directory with the archives and fmus.json of `cargo xtask fmu` "
                        "(default: $SCARA_FMU_DIR, else $CARGO_TARGET_DIR/fmu, else target/fmu)")
    p.add_argument("--cycles", type=int, default=1000,
                   help="instantiate/free cycles per FMU (default 1000)")
    p.add_argument("--reloads", type=int, default=100,
                   help="cycles with dlopen and dlclose per FMU (default 100)")
    p.add_argument("--states", type=int, default=1000,
                   help="FMU-state rounds per FMU (default 1000)")
    args = p.parse_args(argv)
    directory = args.fmu_dir or fmu_dir()
    work = Path(tempfile.mkdtemp(prefix="scara-valgrind-"))
    try:
        fmus = registry(directory)
        if fmus is None:
            print(f"valgrind_fmpy: {directory / 'fmus.json'} does not exist: run "
                  "`cargo xtask fmu` first", file=sys.stderr)
            return 2
        for entry in fmus:
            name = entry["modelIdentifier"]
            archive = directory / entry["archive"]
            if not archive.is_file():
                print(f"valgrind_fmpy: {archive} does not exist (cargo xtask fmu)",
                      file=sys.stderr)
                return 2
            m = Model(archive, work)
            t0 = time.monotonic()
            lifecycles(m, args.cycles)
            t1 = time.monotonic()
            reloads(m, args.reloads)
            t2 = time.monotonic()
            states(m, args.states)
            t3 = time.monotonic()
            print(f"valgrind_fmpy: {name}: {args.cycles} instantiate/free cycles "
                  f"({t1 - t0:.1f} s), {args.reloads} load/unload cycles ({t2 - t1:.1f} s), "
                  f"{args.states} FMU-state rounds ({t3 - t2:.1f} s)", flush=True)
        print("valgrind_fmpy: ok")
        return 0
    except (Check, FMICallException) as e:
        print(f"valgrind_fmpy: FAILED: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
