"""`target/ssp/ScaraTrajectory.ssp` (written by `cargo xtask fmu` beside ScaraRobot.ssp,
xtask/src/ssp.rs): the three FMUs, ScaraTrajectory driving the controller's external reference.

- `SystemStructure.ssd` and every `.ssv` validate against the SSP 1.0 XSDs of the pinned FMPy
  wheel, and FMPy reads the SSD;
- its resources are `target/fmu/*.fmu` byte for byte;
- its connections are the loop of ScaraRobot.ssp (with the torques' time stamp `tau_time`)
  plus trajectory.theta1_ref/theta2_ref -> controller.theta1_ref/theta2_ref, each output ->
  input, and FMPy makes exactly those; the connectors' units are defined; OMSimulator's
  annotation is on `ssd:System` as in ScaraRobot.ssp (`test_ssp.assert_omsimulator_annotation`);
- the parameter sets: `default` (bound to each component: controller.reference = 2, the
  plant's theta1_start/theta2_start = the trajectory's start pose (0, pi/2), trajectory.path
  = 2, line; nothing for the master's algorithm, which the controller detects) and the
  system-level `circle` (the same with path = 3), in range;
- FMPy's `simulate_ssp` (Jacobi, no exchange in Initialization Mode: the plant starts at the
  trajectory's start pose through the set, not through a connection) runs the line at h = 1 ms
  to 1.5 s and the plant's tip, by forward kinematics written here from the plant's angles,
  ends within 1 mm of the line's end point (x_end, y_end) = (0.162, 0.140) m; the circle ends
  within 1 mm of its start point, having gone round.

FMPy's runner starts every connected input at 0.0 in the first `doStep`: the controller then
sees theta = 0 and a reference of 0 while the plant is at (0, pi/2), and the next step's jump
to the true values makes the arm swing (the tip leaves the start point by up to about 14 cm in
the first 20 ms) and is back within about 3 mm of the start point at t = 0.1 s, when the motion
starts. So only the end points (and the circle's half-way point) are checked here. Engines that
exchange connected values in Initialization Mode (libcosim, Ecos, the Rust master; see
engines.py) do not see that jump; they are not run on this archive here.
"""

from __future__ import annotations

import math
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from lxml import etree

import engines
from conftest import fmu_archive
from test_ssp import CONNECTIONS as ROBOT_CONNECTIONS
from test_ssp import (SSC_TYPE, assert_omsimulator_annotation, assert_valid_ssp10,
                      fmpy_connections)

NS = engines.NS
COMPONENTS = {"plant": "ScaraPlant", "controller": "ScaraController",
              "trajectory": "ScaraTrajectory"}
#: The expected connections: ScaraRobot.ssp's, then the trajectory's references.
CONNECTIONS = ROBOT_CONNECTIONS + [
    (("trajectory", "theta1_ref"), ("controller", "theta1_ref")),
    (("trajectory", "theta2_ref"), ("controller", "theta2_ref")),
]
START = {"theta1_start": 0.0, "theta2_start": math.pi / 2}
#: Table 2: joint-to-centre-of-gravity distances (half the link lengths) [m].
L1, L2 = 0.070, 0.056
LINE_END = (0.162, 0.140)
H, STOP = 1e-3, 1.5


@pytest.fixture(scope="module")
def ssp() -> Path:
    # Beside ScaraRobot.ssp (target/ssp/, or $SCARA_SSP_DIR).
    path = engines.ssp_archive().with_name("ScaraTrajectory.ssp")
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it with `cargo xtask fmu`")
    return path


@pytest.fixture(scope="module")
def ssd(ssp) -> etree._Element:
    return engines.ssp_document(ssp)


def tip(theta1: float, theta2: float) -> tuple[float, float]:
    return (2 * L1 * math.sin(theta1) + 2 * L2 * math.sin(theta2),
            2 * L1 * math.cos(theta1) + 2 * L2 * math.cos(theta2))


def test_ssd_and_ssv_validate_against_ssp10_xsd(ssp):
    assert_valid_ssp10(ssp)


def test_fmpy_reads_and_validates_the_ssp(ssp):
    from fmpy.ssp.ssd import read_ssd

    system = read_ssd(str(ssp), validate=True).system
    assert system.name == "ScaraTrajectory"
    assert sorted(c.name for c in system.elements) == ["controller", "plant", "trajectory"]


def test_archive_entries_and_resources(ssp, ssd):
    with zipfile.ZipFile(ssp) as z:
        names = z.namelist()
        for comp in ssd.iterfind(".//ssd:Component", NS):
            model = COMPONENTS[comp.get("name")]
            assert comp.get("source") == f"resources/{model}.fmu"
            assert z.read(comp.get("source")) == fmu_archive(model).read_bytes(), model
    assert names == sorted(names)
    assert set(names) == {"SystemStructure.ssd", "resources/circle.ssv"} | {
        f"resources/{m}.fmu" for m in COMPONENTS.values()} | {
        f"resources/default_{c}.ssv" for c in COMPONENTS}


def test_connections(ssd):
    kinds = {(comp.get("name"), c.get("name")): c.get("kind")
             for comp in ssd.iterfind(".//ssd:Component", NS)
             for c in comp.iterfind("ssd:Connectors/ssd:Connector", NS)}
    found = [((c.get("startElement"), c.get("startConnector")),
              (c.get("endElement"), c.get("endConnector")))
             for c in ssd.iterfind(".//ssd:Connections/ssd:Connection", NS)]
    assert found == CONNECTIONS
    for a, b in found:
        assert kinds[a] == "output" and kinds[b] == "input", (a, b)


def test_fmpy_makes_exactly_our_connections(ssp):
    assert sorted(fmpy_connections(ssp)) == sorted(CONNECTIONS)


def test_omsimulator_annotation(ssp):
    assert_omsimulator_annotation(ssp)


def test_connectors_and_units(ssd):
    for comp in ssd.iterfind(".//ssd:Component", NS):
        model = COMPONENTS[comp.get("name")]
        md = read_model_description(str(fmu_archive(model)))
        variables = {v.name: v for v in md.modelVariables}
        for c in comp.iterfind("ssd:Connectors/ssd:Connector", NS):
            v = variables[c.get("name")]
            assert c.get("kind") == v.causality, (model, v.name)
            (ty,) = list(c)
            assert etree.QName(ty).localname == SSC_TYPE[v.type], (model, v.name)
            if v.type == "Real":
                assert ty.get("unit") == v.unit, (model, v.name)
    defined = {u.get("name") for u in ssd.iterfind("ssd:Units/ssc:Unit", NS)}
    used = {r.get("unit") for r in ssd.iterfind(".//ssd:Connector/ssc:Real", NS)} - {None}
    assert used == defined


def expected_set(path: int) -> dict[str, object]:
    return {"plant.theta1_start": START["theta1_start"],
            "plant.theta2_start": START["theta2_start"],
            "controller.reference": 2,
            "trajectory.path": path,
            "trajectory.theta1_start": START["theta1_start"],
            "trajectory.theta2_start": START["theta2_start"]}


def test_parameter_sets(ssp):
    sets = engines.ssp_parameter_sets(ssp)
    assert list(sets) == ["default", "circle"]
    assert engines.ssp_bound_sets(ssp) == {"default"}
    assert sets["default"] == expected_set(2)
    assert sets["circle"] == expected_set(3)
    mds = {c: {v.name: v for v in read_model_description(str(fmu_archive(m))).modelVariables}
           for c, m in COMPONENTS.items()}
    for values in sets.values():
        for key, value in values.items():
            comp, name = key.split(".", 1)
            v = mds[comp][name]
            assert v.causality == "parameter", key
            assert type(value) is {"Integer": int, "Real": float}[v.type], key
            if v.min is not None:
                assert float(v.min) <= value, key
            if v.max is not None:
                assert value <= float(v.max), key
    # The plant's start pose is the trajectory FMU's default start pose.
    for name, value in START.items():
        assert float(mds["trajectory"][name].start) == value, name


def simulate(ssp: Path, set_name: str):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    # FMPy applies none of the SSD's bindings, only the ParameterSet passed here.
    values = engines.ssp_parameter_sets(ssp)[set_name]
    pset = ParameterSet(name=set_name, parameters=[
        Parameter(name=k, value=v) for k, v in values.items()])
    result = simulate_ssp(str(ssp), start_time=0.0, stop_time=STOP, step_size=H,
                          parameter_set=pset)
    # Row j holds the values after the step from t_j: the last row is t = STOP.
    assert abs(len(result) - round(STOP / H)) <= 1, len(result)
    return result


def final_tip(result) -> tuple[float, float]:
    last = result[-1]
    x, y = tip(float(last["plant.theta1"]), float(last["plant.theta2"]))
    if "plant.x" in result.dtype.names:
        assert abs(x - last["plant.x"]) < 1e-9 and abs(y - last["plant.y"]) < 1e-9
    return x, y


def test_fmpy_runs_the_line_to_its_end_point(ssp):
    result = simulate(ssp, "default")
    first = result[0]
    assert tip(first["plant.theta1"], first["plant.theta2"]) == pytest.approx(
        tip(START["theta1_start"], START["theta2_start"]), abs=1e-4)
    x, y = final_tip(result)
    err = math.hypot(x - LINE_END[0], y - LINE_END[1])
    assert err < 1e-3, (x, y, err)


def test_fmpy_runs_the_circle_back_to_its_start_point(ssp):
    result = simulate(ssp, "circle")
    x, y = final_tip(result)
    x0, y0 = tip(START["theta1_start"], START["theta2_start"])
    assert math.hypot(x - x0, y - y0) < 1e-3, (x, y)
    # It went round: half-way in time (t = 0.6 s) the reference is across the centre (2 cm
    # left of the start point), and the tip follows it within 1 cm (IMC's lag at the circle's
    # peak speed, about 0.24 m/s, is about 7 mm).
    half = result[abs(result["time"] - 0.6).argmin()]
    xr, yr = half["trajectory.x_ref"], half["trajectory.y_ref"]
    assert math.hypot(xr - (x0 - 0.04), yr - y0) < 1e-3, (xr, yr)
    xh, yh = tip(half["plant.theta1"], half["plant.theta2"])
    assert math.hypot(xh - xr, yh - yr) < 1e-2, (xh, yh, xr, yr)


def test_fmpy_without_the_values_says_why_the_line_is_not_followed(ssp):
    """FMPy's `simulate_ssp` applies no binding: with no ParameterSet the controller keeps
    reference = 1 (its internal 30° step) while the trajectory drives theta1_ref, theta2_ref.
    That run is not the line, and the controller says so once, at Warning, with what to set;
    FMPy prints what the FMUs log (run in a child process: FMPy's logger is process-global)."""
    code = (
        "from fmpy.ssp.simulation import simulate_ssp\n"
        f"simulate_ssp({str(ssp)!r}, start_time=0.0, stop_time=0.2, step_size={H!r})\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout + proc.stderr
    warned = [line for line in out.splitlines() if "ignores them" in line]
    assert len(warned) == 1, out
    assert "reference = 1 (the internal step)" in warned[0]
    assert "set reference = 2" in warned[0]
