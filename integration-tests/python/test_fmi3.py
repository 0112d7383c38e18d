"""The FMI 3.0 archives (issue 29) through FMPy: FMPy's validator, ``fmpy.simulate_fmu``
(Co-Simulation and Model Exchange) on every archive, the model description against the FMI
2.0 one, and this package's FMPy master (``scara_sweep.fmpy_master``, on ``FMU3Slave`` and
``FMU3Model``) on the same cases as on FMI 2.0.

The archives are ``<fmu_dir()>/fmi3/<modelIdentifier>.fmu`` (conftest.fmi3_archive), built
from the same variable rows and the same model crates as the FMI 2.0 ones. Independent facts
here:

- the FMI 2.0 archives: their model description (checked against the design and Table 2 by
  test_model_description.py) is what the FMI 3.0 one must declare, variable for variable,
  with the FMI 3.0 type names and the independent variable ``time`` besides; and the same
  physics behind both ABIs computes the same numbers: every run of the FMI 3.0 archive must
  equal the same run of the FMI 2.0 archive **bit for bit** (the masters' calls are the same,
  ``fmpy_master`` is one coupling code for both versions);
- the FMI 3.0 standard: ``fmi3DoStep``'s out-arguments (no event, no early return, no
  termination, ``lastSuccessfulTime`` the end of the step) for an FMU instantiated without
  event mode and early return;
- another importer: rust-fmi's ``fmi-sim`` (pinned in conftest.py, ``FMI_SIM_VERSION``)
  simulates every archive in Co-Simulation (the results are FMPy's to rounding) and Model
  Exchange (forward Euler at the output interval: the plant converges to FMPy's result at
  first order, the controller and the trajectory, which have no states, are their CS
  results).
"""

from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import attrs
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import fmi3_archive, fmu_archive, fmu_dir
from scara_sweep import system as systems
from scara_sweep.fmpy_master import (
    ALGORITHMS,
    COUPLED_COLUMNS,
    FMI2,
    FMI3,
    PLANT_OUTPUTS,
    TRAJECTORY_COLUMNS,
    TRAJECTORY_PATHS,
    Model,
    Slave,
    run_coupled,
    run_coupled_me,
    run_open_loop,
    run_with_trajectory,
    run_with_trajectory_me,
)

H, STOP = 1e-3, 1.0
#: The FMI 3.0 type of each FMI 2.0 type (the lead's contract, issue 29).
FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean",
             "Enumeration": "Enumeration", "String": "String"}
#: The independent variable FMI 3.0 adds (model_description::fmi3::TIME_VALUE_REFERENCE).
TIME_VALUE_REFERENCE = 1000
#: A torque that moves the plant (N.m), for the runs of one archive alone.
TORQUE = {"tau1": 0.01, "tau2": -0.005}


def outputs(archive) -> list[str]:
    """The archive's outputs in <ModelVariables> order."""
    md = read_model_description(str(archive))
    return [v.name for v in md.modelVariables if v.causality == "output"]


def both(model_identifier):
    """``(FMI 2.0 archive, FMI 3.0 archive)`` of one FMU."""
    return fmu_archive(model_identifier), fmi3_archive(model_identifier)


def bits(a: np.ndarray) -> dict:
    """A structured array's columns as raw 64-bit patterns (NaN-safe, -0.0-aware)."""
    return {n: np.ascontiguousarray(a[n], dtype=np.float64).view(np.uint64)
            for n in a.dtype.names}


def assert_bit_identical(fmi3: np.ndarray, fmi2: np.ndarray, what: str = ""):
    assert fmi3.dtype.names == fmi2.dtype.names, what
    assert len(fmi3) == len(fmi2), what
    b3, b2 = bits(fmi3), bits(fmi2)
    for n in fmi3.dtype.names:
        if not np.array_equal(b3[n], b2[n]):
            i = int(np.flatnonzero(b3[n] != b2[n])[0])
            pytest.fail(f"{what} {n}: FMI 3.0 differs from FMI 2.0 first at row {i}: "
                        f"{fmi3[n][i]!r} != {fmi2[n][i]!r}")


def assert_finite(result: np.ndarray):
    for n in result.dtype.names:
        assert np.all(np.isfinite(result[n])), n


# -- the archive as FMPy reads it -------------------------------------------------------------

def test_validate_fmu_reports_no_problem(registry_fmu):
    path = fmi3_archive(registry_fmu["modelIdentifier"])
    assert validate_fmu(str(path)) == []


def test_both_interfaces_one_identifier(registry_fmu):
    model_identifier = registry_fmu["modelIdentifier"]
    md = read_model_description(str(fmi3_archive(model_identifier)))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier \
        == model_identifier


def test_the_library_exports_what_fmpy_resolves(registry_fmu, tmp_path):
    """FMPy 0.3.32 resolves every fmi3* function its ``FMU3Slave``/``FMU3Model`` wrap when it
    loads the library (``_FMU._loadFunctions``), whatever the interface: all 75 of
    fmi3Functions.h, ``fmi3ActivateModelPartition`` (Scheduled Execution) included; one
    missing and FMPy cannot load the FMU at all."""
    import ctypes
    import inspect
    import zipfile

    from fmpy import platform_tuple, sharedLibraryExtension
    from fmpy.fmi3 import FMU3Model, FMU3Slave

    model_identifier = registry_fmu["modelIdentifier"]
    member = f"binaries/{platform_tuple}/{model_identifier}{sharedLibraryExtension}"
    with zipfile.ZipFile(fmi3_archive(model_identifier)) as z:
        library = tmp_path / Path(member).name
        library.write_bytes(z.read(member))
    names = {n for cls in (FMU3Slave, FMU3Model) for n, _ in inspect.getmembers(cls)
             if n.startswith("fmi3")}
    assert len(names) == 75
    dll = ctypes.CDLL(str(library))
    missing = sorted(n for n in names if not hasattr(dll, n))
    assert missing == [], f"{model_identifier}: FMPy cannot load it without {missing}"


def start_value(v):
    """A variable's start value as a number (``None`` without one): FMPy keeps the
    attribute's text, written by each version's own rules (``true``/``1`` for a Boolean)."""
    if v.start is None:
        return None
    if v.type in ("Boolean",):
        return str(v.start).lower() in ("true", "1")
    if v.type in ("Integer", "Int32", "Enumeration"):
        return int(v.start)
    if v.type == "String":
        return v.start
    return float(v.start)


def effective(v, attribute: str):
    """A variable's attribute, else its declared type's (FMI 3.0 writes the units of the
    Float64 variables once per ``<Float64Type>``, FMI 2.0 on each variable)."""
    value = getattr(v, attribute)
    if value is None and v.declaredType is not None:
        value = getattr(v.declaredType, attribute)
    return value


def number(text):
    return None if text is None else float(text)


def declaration(v, version: str) -> tuple:
    """What both versions must declare alike for a variable (its type in FMI 3.0's names)."""
    ty = FMI3_TYPE[v.type] if version == "2.0" else v.type
    return (v.valueReference, ty, v.description, v.causality, v.variability, v.initial,
            effective(v, "unit"), effective(v, "displayUnit"), number(effective(v, "min")),
            number(effective(v, "max")), start_value(v),
            v.derivative.name if v.derivative is not None else None)


def test_variables_equal_the_fmi2_ones_except_time(registry_fmu):
    fmi2, fmi3 = both(registry_fmu["modelIdentifier"])
    md2, md3 = read_model_description(str(fmi2)), read_model_description(str(fmi3))
    assert md3.guid == md2.guid  # instantiationToken: the FMI 2.0 GUID
    assert md3.modelName == md2.modelName
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables}
    assert len(v3) == len(md3.modelVariables), "duplicate names"
    time = v3.pop("time")
    assert (time.valueReference, time.type, time.causality, time.variability, time.start) \
        == (TIME_VALUE_REFERENCE, "Float64", "independent", "continuous", None)
    assert TIME_VALUE_REFERENCE not in {v.valueReference for v in md2.modelVariables}
    assert list(v3) == list(v2), "names or their order"
    for name in v2:
        assert declaration(v3[name], "3.0") == declaration(v2[name], "2.0"), name
        if v2[name].declaredType is not None:  # an FMI 2.0 type (an Enumeration's) stays
            assert v3[name].declaredType is not None, name
            assert v3[name].declaredType.name == v2[name].declaredType.name, name
    # The unit definitions and the default experiment.
    assert units(md3) == units(md2)
    de2, de3 = md2.defaultExperiment, md3.defaultExperiment
    assert [float(x) for x in (de3.startTime, de3.stopTime, de3.stepSize)] == \
        [float(x) for x in (de2.startTime, de2.stopTime, de2.stepSize)]
    assert md3.numberOfContinuousStates == md2.numberOfContinuousStates
    assert md3.numberOfEventIndicators == md2.numberOfEventIndicators == 0


def units(md) -> dict:
    """``{unit: (its base unit's exponents, factor and offset; its display units)}``."""
    return {u.name: (u.baseUnit and attrs.astuple(u.baseUnit),
                     [(d.name, d.factor, d.offset) for d in u.displayUnits])
            for u in md.unitDefinitions}


def structure(unknowns, without=()) -> list:
    """``(unknown, its dependencies' names without ``without``, or None: on every known)``."""
    return [(u.variable.name, None if u.dependencies is None else
             sorted(d.name for d in u.dependencies if d.name not in without))
            for u in unknowns]


def test_model_structure_equals_the_fmi2_one(registry_fmu):
    """<Outputs> and the state derivatives with their dependencies, as in FMI 2.0 (FMI 3.0
    names the derivatives ``<ContinuousStateDerivative>``), except that FMI 3.0 may name the
    independent variable ``time`` among the knowns, which FMI 2.0 has no variable for."""
    fmi2, fmi3 = both(registry_fmu["modelIdentifier"])
    md2, md3 = read_model_description(str(fmi2)), read_model_description(str(fmi3))
    for kind in ("outputs", "derivatives"):
        u2, u3 = getattr(md2, kind), getattr(md3, kind)
        assert structure(u3, without={"time"}) == structure(u2), kind


def test_capability_flags_equal_the_fmi2_ones(registry_fmu):
    fmi2, fmi3 = both(registry_fmu["modelIdentifier"])
    md2, md3 = read_model_description(str(fmi2)), read_model_description(str(fmi3))
    for kind in ("coSimulation", "modelExchange"):
        a, b = getattr(md2, kind), getattr(md3, kind)
        for flag in ("canGetAndSetFMUstate", "canSerializeFMUstate",
                     "canBeInstantiatedOnlyOncePerProcess", "needsExecutionTool"):
            assert getattr(b, flag) == getattr(a, flag), (kind, flag)
    cs2, cs3 = md2.coSimulation, md3.coSimulation
    assert cs3.canHandleVariableCommunicationStepSize == cs2.canHandleVariableCommunicationStepSize
    # What the FMUs do not declare (issue 29: no event mode in CS, no early return, no
    # intermediate update, no clocks).
    assert not cs3.hasEventMode and not cs3.canReturnEarlyAfterIntermediateUpdate
    assert md3.modelExchange.needsCompletedIntegratorStep \
        == md2.modelExchange.needsCompletedIntegratorStep


# -- fmpy.simulate_fmu ------------------------------------------------------------------------

#: Start values that make each FMU do something in a run alone.
ALONE = {"ScaraPlant": TORQUE, "ScaraController": {"theta1": 0.01, "theta2": -0.02},
         "ScaraTrajectory": {"path": TRAJECTORY_PATHS["circle"]}}


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_simulate_fmu_runs_and_equals_fmi2(registry_fmu, fmi_type):
    """FMPy's own simulation (its CS loop; its ME loop with CVode) of the FMI 3.0 archive:
    finite, on the default experiment's grid, and the FMI 2.0 archive's result bit for bit
    (the same FMPy loop, the same physics)."""
    model_identifier = registry_fmu["modelIdentifier"]
    fmi2, fmi3 = both(model_identifier)
    kw = dict(fmi_type=fmi_type, start_values=ALONE.get(model_identifier, {}),
              record_events=False)
    r3 = simulate_fmu(str(fmi3), **kw)
    r2 = simulate_fmu(str(fmi2), **kw)
    assert len(r3) == 1001  # DefaultExperiment 0..1 s, 1 ms
    assert abs(r3["time"][-1] - 1.0) <= 1e-12
    assert_finite(r3)
    moving = [n for n in r3.dtype.names[1:] if np.ptp(r3[n]) > 0]
    assert moving, f"{model_identifier}: no output moves"
    assert_bit_identical(r3, r2, f"{model_identifier} {fmi_type}")


# -- the FMPy master on FMU3Slave / FMU3Model ---------------------------------------------------

def test_the_master_picks_the_abi_of_the_archive(plant_fmu):
    with Slave(fmi3_archive("ScaraPlant")) as s3, Slave(plant_fmu) as s2:
        assert s3.api is FMI3 and s2.api is FMI2
        assert type(s3.fmu).__name__ == "FMU3Slave" and type(s2.fmu).__name__ == "FMU2Slave"
    with Model(fmi3_archive("ScaraPlant")) as m3:
        assert type(m3.fmu).__name__ == "FMU3Model"
        assert m3.n_states == 4


def test_do_step_out_arguments():
    """Instantiated without event mode and early return: every ``fmi3DoStep`` returns no
    event, no early return, no termination and ``lastSuccessfulTime = t + h``."""
    with Slave(fmi3_archive("ScaraPlant")) as s:
        s.setup(0.0, 0.01)
        s.initialize(TORQUE)
        for k in range(10):
            s.do_step(k * H, H)
            step = s.last_step
            assert (step.event_handling_needed, step.early_return,
                    step.terminate_simulation) == (False, False, False), k
            assert step.last_successful_time == k * H + H, k
            assert s.last_successful_time() == k * H + H and not s.terminated()
        s.terminate()


def test_open_loop_equals_fmi2(plant_fmu):
    params = {"theta1_start": 0.2, "omega2_start": 1.5, "m2": 0.08}

    def torque(t):
        return (0.01 * math.sin(7 * t), -0.005 + 0.002 * t)

    r3 = run_open_loop(fmi3_archive("ScaraPlant"), torque, params)
    r2 = run_open_loop(plant_fmu, torque, params)
    assert r3.dtype.names == ("time", *PLANT_OUTPUTS)
    assert_bit_identical(r3, r2, "open loop")
    assert np.ptp(r3["theta2"]) > 0.1


def test_fmu_state_and_serialization_equal_fmi2(plant_fmu):
    """Through the master's FMU-state calls (``fmi3GetFMUState``, ``fmi3SerializeFMUState``,
    ``fmi3DeserializeFMUState``, ``fmi3SetFMUState``): a run restored mid-way, in the same
    and in another instance, continues as the uninterrupted run, which equals FMI 2.0's."""
    n, mid = 1000, 500
    tau = (TORQUE["tau1"], TORQUE["tau2"])
    path3 = fmi3_archive("ScaraPlant")
    with Slave(path3) as s:
        s.setup(0.0, n * H)
        s.initialize({"theta1_start": 0.2})
        head = [s.record(0.0, PLANT_OUTPUTS)] + s.step_open_loop(tau, H, 0, mid)
        state = s.get_state()
        data = s.serialize(state)
        tail = s.step_open_loop(tau, H, mid, n)
        s.set_state(state)
        again = s.step_open_loop(tau, H, mid, n)
        s.free_state(state)
        s.terminate()
        full3 = s.result(head + tail)
    assert isinstance(data, bytes) and data
    with Slave(path3, name="other") as o:
        o.setup(0.0, n * H)
        o.initialize({"theta1_start": 0.2})
        restored = o.deserialize(data)
        o.set_state(restored)
        o.free_state(restored)
        other = o.step_open_loop(tau, H, mid, n)
        o.terminate()
    assert again == tail and other == tail
    full2 = run_open_loop(plant_fmu, tau, {"theta1_start": 0.2})
    assert_bit_identical(full3, full2, "with a restored state")


def robot_system():
    """ScaraRobot of the FMI 2.0 SSP: the same components, connections and parameter sets
    (the FMI 3.0 archives have the same variable names)."""
    return systems.load(systems.ROBOT, fmu_dir())


def trajectory_system():
    return systems.load(systems.TRAJECTORY, fmu_dir())


#: The controller's two laws: IMC (the defaults) and PID (ScaraRobot.ssp's ``pid`` set).
LAWS = ("imc", "pid")


def law_parameters(law):
    return {} if law == "imc" else dict(robot_system().parameter_sets["pid"])


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("law", LAWS)
def test_closed_loop_equals_fmi2_bit_for_bit(plant_fmu, controller_fmu, law, algorithm):
    """Plant and controller, Gauss-Seidel, Jacobi and staggered, IMC and PID: the FMI 3.0
    loop is the FMI 2.0 loop bit for bit."""
    parameters = law_parameters(law)
    system = robot_system()
    fmi2 = run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP, parameters=parameters,
                       algorithm=algorithm, system=system)
    fmi3 = run_coupled(fmi3_archive("ScaraPlant"), fmi3_archive("ScaraController"), h=H,
                       stop=STOP, parameters=parameters, algorithm=algorithm, system=system)
    assert fmi3.dtype.names == COUPLED_COLUMNS and len(fmi3) == round(STOP / H) + 1
    assert_bit_identical(fmi3, fmi2, f"{law} {algorithm}")
    # The paper's scenario: theta1 steps to 30 degrees at 0.1 s and gets there.
    assert abs(math.degrees(fmi3["theta1"][-1]) - 30.0) < 0.5


@pytest.mark.parametrize("path", sorted(TRAJECTORY_PATHS))
def test_trajectory_loop_equals_fmi2_bit_for_bit(plant_fmu, controller_fmu, trajectory_fmu,
                                                path):
    system = trajectory_system()
    fmi2 = run_with_trajectory(plant_fmu, controller_fmu, trajectory_fmu, path, stop=STOP,
                               system=system)
    fmi3 = run_with_trajectory(fmi3_archive("ScaraPlant"), fmi3_archive("ScaraController"),
                               fmi3_archive("ScaraTrajectory"), path, stop=STOP,
                               system=system)
    assert fmi3.dtype.names == TRAJECTORY_COLUMNS
    assert_bit_identical(fmi3, fmi2, f"trajectory {path}")
    assert np.ptp(fmi3["plant.x"]) > 1e-3


@pytest.mark.parametrize("law", LAWS)
def test_me_closed_loop_equals_fmi2_bit_for_bit(plant_fmu, controller_fmu, law):
    """The Model Exchange loop (``FMU3Model``, DOP853 between the controller's time events)
    is FMI 2.0's ME loop bit for bit."""
    parameters = law_parameters(law)
    system = robot_system()
    fmi2 = run_coupled_me(plant_fmu, controller_fmu, h=H, stop=STOP, parameters=parameters,
                          system=system)
    fmi3 = run_coupled_me(fmi3_archive("ScaraPlant"), fmi3_archive("ScaraController"), h=H,
                          stop=STOP, parameters=parameters, system=system)
    assert fmi3.dtype.names == COUPLED_COLUMNS
    assert_bit_identical(fmi3, fmi2, f"ME {law}")


def test_me_trajectory_loop_equals_fmi2_bit_for_bit(plant_fmu, controller_fmu,
                                                   trajectory_fmu):
    system = trajectory_system()
    fmi2 = run_with_trajectory_me(plant_fmu, controller_fmu, trajectory_fmu, "line",
                                  stop=STOP, system=system)
    fmi3 = run_with_trajectory_me(fmi3_archive("ScaraPlant"), fmi3_archive("ScaraController"),
                                  fmi3_archive("ScaraTrajectory"), "line", stop=STOP,
                                  system=system)
    assert_bit_identical(fmi3, fmi2, "ME trajectory line")


# -- a reference importer: rust-fmi's fmi-sim --------------------------------------------------

FMI_SIM_COMMANDS = {"CoSimulation": "co-simulation", "ModelExchange": "model-exchange"}
#: What fmi-sim prints for each output row (its progress, not a message of the FMU).
FMI_SIM_PROGRESS = "Recorded outputs at time "


def run_fmi_sim(binary, archive, fmi_type, start_values, out, *options):
    """``fmi-sim --model archive -o out <interface> --init-values name=value...``: the rows of
    its CSV as a structured array and what it printed besides its progress lines. Fails the
    test if it exits with an error."""
    cmd = [str(binary), "--model", str(archive), "-o", str(out), FMI_SIM_COMMANDS[fmi_type],
           *[a for k, v in start_values.items() for a in ("--init-values", f"{k}={v!r}")],
           *options]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "RUST_BACKTRACE": "0"})
    printed = [line for line in (proc.stdout + proc.stderr).splitlines()
               if line.strip() and not line.startswith(FMI_SIM_PROGRESS)]
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(cmd)} exited with {proc.returncode}:\n" + "\n".join(printed))
    return np.genfromtxt(out, delimiter=",", names=True), printed


def after_events(rows: np.ndarray) -> np.ndarray:
    """The last row at each time (fmi-sim records an event instant twice in ME)."""
    keep = np.append(rows["time"][1:] != rows["time"][:-1], True)
    return rows[keep]


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_fmi_sim_simulates_the_archive(registry_fmu, fmi_type, fmi_sim, tmp_path):
    model_identifier = registry_fmu["modelIdentifier"]
    path = fmi3_archive(model_identifier)
    names = outputs(path)
    start = ALONE.get(model_identifier, {})
    rows, printed = run_fmi_sim(fmi_sim, path, fmi_type, start, tmp_path / "out.csv")
    # The Reference FMUs' FMI 3.0 models print nothing in fmi-sim; neither may ours.
    assert printed == [], printed
    assert rows.dtype.names == ("time", *names)
    assert_finite(rows)
    rows = after_events(rows)
    # The default experiment: 0..1 s, one row per millisecond, at t_k = k*h.
    assert np.array_equal(rows["time"], np.arange(1001) * 1e-3)
    fmpy = simulate_fmu(str(path), start_values=start, output=names)
    assert np.array_equal(fmpy["time"], rows["time"])
    has_states = read_model_description(str(path)).numberOfContinuousStates > 0
    if fmi_type == "CoSimulation" or not has_states:
        # The same doStep calls (CS), or no states to integrate (ME): FMPy's CS result.
        for n in names:
            np.testing.assert_allclose(rows[n], fmpy[n], rtol=0, atol=1e-12, err_msg=n)
        return
    # Forward Euler at h = 1 ms: a first-order error, which halves with h (the FMU's
    # derivatives are those of the trajectory FMPy's CS integrates).
    fine, printed = run_fmi_sim(fmi_sim, path, fmi_type, start, tmp_path / "fine.csv",
                                "--output-interval", "5e-4")
    assert printed == [], printed
    fine = after_events(fine)[::2]
    assert np.array_equal(fine["time"], rows["time"])
    angles = [n for n in names if n.startswith("theta")]
    err = max(float(np.max(np.abs(rows[n] - fmpy[n]))) for n in angles)
    err_fine = max(float(np.max(np.abs(fine[n] - fmpy[n]))) for n in angles)
    print(f"{model_identifier} ME in fmi-sim: Euler error {err:.3e} rad at 1 ms, "
          f"{err_fine:.3e} at 0.5 ms")
    assert 1e-6 < err < 1e-2
    assert 1.9 < err / err_fine < 2.1
