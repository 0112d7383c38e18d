"""The archive and modelDescription.xml as FMPy reads them (docs/design/fmi2-export.md §1, §10, §12, §13).

The expected values come from the design and from the paper's Table 2, not from an earlier run.
"""

import math
import zipfile

from fmpy import supported_platforms
from fmpy.validation import validate_fmu

OUTPUTS = ["theta1", "theta2", "omega1", "omega2", "x", "y"]
START_PARAMETERS = ["theta1_start", "theta2_start", "omega1_start", "omega2_start"]
#: Model Exchange (issue 28): the derivatives of the states theta1, theta2, omega1, omega2.
DERIVATIVES = ["der(theta1)", "der(theta2)", "der(omega1)", "der(omega2)"]


def test_validate_fmu_reports_no_problem(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


def test_archive_layout(plant_fmu):
    with zipfile.ZipFile(plant_fmu) as zf:
        names = zf.namelist()
        methods = {i.filename: i.compress_type for i in zf.infolist()}
    assert "modelDescription.xml" in names
    assert "binaries/linux64/ScaraPlant.so" in names
    assert "binaries/win64/ScaraPlant.dll" in names
    assert names == sorted(names)
    for n in names:
        assert "\\" not in n and not n.startswith(("/", "./", "ScaraPlant/")), n
        assert n.split("/")[0] in {"modelDescription.xml", "binaries", "documentation"}, n
    assert set(methods.values()) == {zipfile.ZIP_DEFLATED}
    assert {"linux64", "win64"} <= set(supported_platforms(str(plant_fmu)))


def test_root_and_capability_flags(plant_md):
    md = plant_md
    assert md.fmiVersion == "2.0"
    assert md.modelName == "ScaraPlant"
    assert md.guid.startswith("{") and md.guid.endswith("}")
    assert md.numberOfEventIndicators == 0
    # Model Exchange beside Co-Simulation, one binary (the Reference FMUs' layout).
    me = md.modelExchange
    assert me.modelIdentifier == "ScaraPlant"
    assert me.canGetAndSetFMUstate is True
    assert me.canSerializeFMUstate is True
    assert me.canNotUseMemoryManagementFunctions is True
    assert me.canBeInstantiatedOnlyOncePerProcess is False
    cs = md.coSimulation
    assert cs.modelIdentifier == "ScaraPlant"
    assert cs.canHandleVariableCommunicationStepSize is True
    assert cs.canGetAndSetFMUstate is True
    assert cs.canSerializeFMUstate is True
    assert cs.canNotUseMemoryManagementFunctions is True
    assert cs.canBeInstantiatedOnlyOncePerProcess is False
    assert cs.canInterpolateInputs is False
    assert cs.providesDirectionalDerivative is False
    assert cs.maxOutputDerivativeOrder == 0


def test_default_experiment(plant_md):
    de = plant_md.defaultExperiment
    assert tuple(map(float, (de.startTime, de.stopTime, de.stepSize))) == (0.0, 1.0, 0.001)


def test_variables(plant_md, table2):
    by_name = {v.name: v for v in plant_md.modelVariables}
    assert len(by_name) == len(plant_md.modelVariables), "duplicate names"
    assert all(v.type == "Real" for v in plant_md.modelVariables)

    for n in ("tau1", "tau2"):
        v = by_name[n]
        assert (v.causality, v.variability, float(v.start), v.unit) == (
            "input", "continuous", 0.0, "N.m")
    v = by_name["tau_time"]
    assert (v.causality, v.variability, float(v.start), v.unit) == (
        "input", "continuous", 0.0, "s")
    for n in OUTPUTS:
        v = by_name[n]
        assert (v.causality, v.variability, v.initial, v.start) == (
            "output", "continuous", "calculated", None)
    for n, value in table2.items():
        v = by_name[n]
        assert (v.causality, v.variability, v.initial) == ("parameter", "fixed", "exact")
        assert float(v.start) == value, n
    for n in START_PARAMETERS + ["max_step"]:
        v = by_name[n]
        assert (v.causality, v.variability, v.initial) == ("parameter", "fixed", "exact")
    for n in START_PARAMETERS:
        assert float(by_name[n].start) == 0.0
    assert float(by_name["max_step"].start) > 0.0
    for n in DERIVATIVES:
        v = by_name[n]
        assert (v.causality, v.variability, v.initial, v.start) == (
            "local", "continuous", "calculated", None), n
    expected = {"tau1", "tau2", "tau_time", *OUTPUTS, *table2, *START_PARAMETERS, "max_step",
                *DERIVATIVES}
    assert set(by_name) == expected


def test_units(plant_md):
    units = {u.name: u for u in plant_md.unitDefinitions}
    deg = {d.name: d for d in units["rad"].displayUnits}["deg"]
    assert math.isclose(deg.factor, 180.0 / math.pi, rel_tol=1e-15)
    assert deg.offset == 0.0
    deg_s = {d.name: d for d in units["rad/s"].displayUnits}["deg/s"]
    assert math.isclose(deg_s.factor, 180.0 / math.pi, rel_tol=1e-15)

    by_name = {v.name: v for v in plant_md.modelVariables}
    for n in ("theta1", "theta2", "theta1_start", "theta2_start"):
        assert (by_name[n].unit, by_name[n].displayUnit) == ("rad", "deg"), n
    for n in ("omega1", "omega2", "omega1_start", "omega2_start"):
        assert by_name[n].unit == "rad/s", n
    assert (by_name["x"].unit, by_name["y"].unit) == ("m", "m")
    # Every unit a variable uses is defined.
    used = {v.unit for v in plant_md.modelVariables if v.unit}
    assert used <= set(units)


def test_outputs_structure(plant_md):
    outputs = plant_md.outputs
    assert [u.variable.name for u in outputs] == OUTPUTS
    for u in outputs:
        # dependencies="" (no direct feedthrough) parses to [], an absent attribute to None.
        assert u.dependencies == [], u.variable.name
    # The outputs are calculated from the start parameters, and so are the state derivatives,
    # which FMI 2.0 §2.2.8 lists among the InitialUnknowns of a Model Exchange FMU: exactly
    # they are InitialUnknowns.
    assert [u.variable.name for u in plant_md.initialUnknowns] == OUTPUTS + DERIVATIVES
    # The states' derivatives (their order and dependencies: test_model_exchange.py).
    assert [u.variable.name for u in plant_md.derivatives] == DERIVATIVES
