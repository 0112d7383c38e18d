"""`target/ssp/fmi3/ScaraRobot.ssp` (the same system around the FMI 3.0 archives of
`target/fmu/fmi3`, written by `cargo xtask fmu` with the one SSP writer of
`scara-system/src/ssp.rs`) and the FMI 3.0 archives in the co-simulation engines of
`engines.py`, each compared with its own FMI 2.0 run:

1. the archive: every entry but the FMUs is the FMI 2.0 SSP's byte for byte (the `.ssd` and
   `.ssv` do not depend on the FMI version, so test_ssp.py's checks of them hold for both);
   its resources are `target/fmu/fmi3/*.fmu` byte for byte, FMI 3.0, and its connectors,
   units, experiment and sets agree with their modelDescription.xml (`Float64` is `ssc:Real`,
   `Int32` is `ssc:Integer`, the independent variable `time` has no connector); it validates
   against the SSP 1.0 XSDs and FMPy reads exactly its five connections;
2. **Ecos** (`ecospy` 0.7.2, FMI 3.0 through fmi4c) runs it: nothing set, each system-level
   set, and the two FMI 3.0 FMUs coupled through its API, each run equal to the same run of
   the FMI 2.0 archives **bit for bit** (Ecos is deterministic: it steps the instances in
   parallel, but each sets, steps and reads its own values and the connections move after
   all have stepped; the FMUs compute the same numbers behind both ABIs);
3. **FMPy's SSP runner** (`fmpy.ssp.simulation.simulate_ssp`, 0.3.32) cannot run FMI 3.0: it
   instantiates `FMU2Slave` for every FMU that is not FMI 1.0 and knows only the FMI 2.0
   types (`fmpy/ssp/simulation.py`: `instantiate_fmu`, `get_value`, `set_value`), so it looks
   for the FMI 2.0 binary `binaries/linux64/<id>.so`, which an FMI 3.0 archive does not have:
   the test asserts that refusal. What it can do, it does: it reads and validates the SSD (1.)
   and the loop it runs (Jacobi, no exchange before the first step) runs on FMPy's FMI 3.0
   importer `FMU3Slave` (`engines.run_python_jacobi(init="zero")`), equal bit for bit to
   FMI 2.0's and to `simulate_ssp` on the FMI 2.0 SSP within the engines' tolerance;
4. **libcosim** 0.11 (`libcosimpy` 0.0.6, libcosim 0.11.2) has no FMI 3.0 importer: the SSP and
   the archives added as local slaves are refused with libcosim's "Unsupported FMI version"
   (`src/cosim/fmi/importer.cpp`: only fmiVersion 1.0 and 2.0 are recognised); the tests
   assert the message. docs/engines.md, "FMI 3.0", records these findings.

Nothing is skipped: a missing archive or engine fails.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from lxml import etree

import engines
import test_ssp

NS = engines.NS
#: The FMI 3.0 type of each connector type (SSP 1.0 has no Float64 or Int32: Real and Integer).
SSC_TYPE3 = {"Float64": "Real", "Int32": "Integer", "Enumeration": "Integer",
             "Boolean": "Boolean", "String": "String"}
#: The sets of ScaraRobot.ssp (all system-level).
SETS = ["jacobi", "pid", "uncompensated"]
#: From theta1 = 0.2 rad under PID, pinned: a run whose first torque depends on the
#: initialization (test_engines.py, test_api_coupling_initialization).
API_PARAMS = {"controller.mode": 2, "controller.master_delay": 0, "plant.theta1_start": 0.2,
              "controller.n1": 4}


@pytest.fixture(scope="module")
def ssp2() -> Path:
    return _existing(engines.ssp_archive, "2.0")


@pytest.fixture(scope="module")
def ssp3() -> Path:
    return _existing(engines.ssp_archive, "3.0")


@pytest.fixture(scope="module")
def fmus3() -> dict[str, Path]:
    fmus = engines.archives(fmi_version="3.0")
    for path in fmus.values():
        if not path.is_file():
            pytest.fail(f"{path} does not exist: `cargo xtask fmu` writes the FMI 3.0 archives")
    return fmus


def _existing(get, version):
    try:
        return get(version)
    except LookupError as e:
        pytest.fail(str(e))


def _entries(ssp: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(ssp) as z:
        return {n: z.read(n) for n in z.namelist()}


# --- 1. the archive ---------------------------------------------------------------------------


def test_versions_of_the_archives(ssp2, ssp3):
    assert engines.ssp_fmi_version(ssp2) == "2.0"
    assert engines.ssp_fmi_version(ssp3) == "3.0"
    assert ssp3.parent.name == "fmi3" and ssp3.parent.parent == ssp2.parent


def test_fmi3_ssp_is_the_fmi2_system_around_the_fmi3_archives(ssp2, ssp3, fmus3):
    two, three = _entries(ssp2), _entries(ssp3)
    assert list(three) == list(two)
    resources = {f"resources/{p.name}": p for p in fmus3.values()}
    assert set(resources) == {n for n in three if n.endswith(".fmu")}
    for name, data in three.items():
        if name in resources:
            assert data == resources[name].read_bytes(), name
            assert data != two[name], name
        else:
            assert data == two[name], name


def test_fmi3_ssp_validates_and_fmpy_reads_its_connections(ssp3):
    test_ssp.assert_valid_ssp10(ssp3)
    test_ssp.assert_omsimulator_annotation(ssp3)
    from fmpy.ssp.ssd import read_ssd

    system = read_ssd(str(ssp3), validate=True).system
    assert sorted(c.name for c in system.elements) == ["controller", "plant"]
    assert sorted(test_ssp.fmpy_connections(ssp3)) == sorted(test_ssp.CONNECTIONS)


def test_fmi3_zip_is_deterministic_in_structure(ssp3):
    test_ssp.test_zip_is_deterministic_in_structure(ssp3)


def test_connectors_match_the_fmi3_model_descriptions(ssp3, fmus3):
    ssd = engines.ssp_document(ssp3)
    start, stop, step = engines.ssp_experiment(ssp3)
    for comp in ssd.iterfind(".//ssd:Component", NS):
        md = read_model_description(str(fmus3[comp.get("name")]))
        assert md.fmiVersion == "3.0"
        ex = md.defaultExperiment
        assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == \
            (start, stop, step)
        variables = {v.name: v for v in md.modelVariables}
        # FMI 3.0's independent variable is no connector.
        assert variables["time"].causality == "independent"
        connectors = comp.findall("ssd:Connectors/ssd:Connector", NS)
        assert "time" not in {c.get("name") for c in connectors}
        for c in connectors:
            v = variables[c.get("name")]
            assert c.get("kind") == v.causality, v.name
            (ty,) = list(c)
            assert etree.QName(ty).localname == SSC_TYPE3[v.type], (v.name, v.type)
            if v.type == "Float64":
                # The FMI 3.0 XML gives the unit through a <Float64Type> (declaredType).
                unit = v.unit or (v.declaredType.unit if v.declaredType else None)
                assert unit is not None and ty.get("unit") == unit, v.name


def test_fmi3_sets_name_int32_parameters_in_range(ssp3, fmus3):
    sets = engines.ssp_parameter_sets(ssp3)
    assert list(sets) == SETS and engines.ssp_bound_sets(ssp3) == set()
    md = read_model_description(str(fmus3["controller"]))
    variables = {v.name: v for v in md.modelVariables}
    for values in sets.values():
        for key, value in values.items():
            v = variables[key.split(".", 1)[1]]
            assert v.causality == "parameter" and v.type == "Int32", key
            assert int(v.min) <= value <= int(v.max), (key, value)


# --- 2. Ecos ----------------------------------------------------------------------------------


def assert_bit_for_bit(three: engines.Run, two: engines.Run, rows: int):
    assert len(three.k) == len(two.k) == rows
    assert np.array_equal(three.k, two.k)
    assert np.all(np.isfinite(three.columns()))
    # A run that moved (not two runs that both stayed at rest): theta1 steps to 30 degrees,
    # or starts at 0.2 rad.
    assert np.max(np.abs(three.theta1)) > 0.1
    d = np.abs(three.columns() - two.columns())
    assert np.array_equal(three.columns(), two.columns()), \
        f"{three.engine}: FMI 3.0 differs from FMI 2.0 by max |d theta| = " \
        f"{d[:, :2].max():.3e} rad, |d tau| = {d[:, 2:].max():.3e} N.m"


@pytest.mark.parametrize("parameter_set", [None] + SETS)
def test_ecos_runs_the_fmi3_ssp_as_the_fmi2_one(parameter_set, ssp2, ssp3):
    three = engines.run_ecos(ssp3, parameter_set=parameter_set)
    two = engines.run_ecos(ssp2, parameter_set=parameter_set)
    assert_bit_for_bit(three, two, 1001)


def test_ecos_couples_the_fmi3_archives_through_its_api(fmus3):
    three = engines.run_ecos(params=API_PARAMS, fmus=fmus3)
    two = engines.run_ecos(params=API_PARAMS, fmi_version="2.0")
    assert_bit_for_bit(three, two, 1001)
    # Each set value took effect (Ecos raises on a refused set): PID from 0.2 rad is not the
    # default IMC step.
    assert abs(three.theta1[0] - 0.2) < 1e-12


# --- 3. FMPy's SSP runner -----------------------------------------------------------------------


def test_fmpy_simulate_ssp_does_not_run_fmi3(ssp3):
    """FMPy 0.3.32's `simulate_ssp` loads an FMI 3.0 FMU as `FMU2Slave`: it asks for the FMI
    2.0 binary path (`binaries/linux64`), absent from an FMI 3.0 archive. When this fails,
    FMPy has learnt FMI 3.0 in its SSP runner: run the FMI 3.0 SSP there and compare."""
    import fmpy

    assert fmpy.__version__ == "0.3.32"
    with pytest.raises(Exception, match=r"Cannot find shared library \S*/binaries/linux64/"
                                        r"Scara(Plant|Controller)\.so"):
        engines.run_fmpy_ssp(ssp3)


def test_fmpy_ssp_loop_on_fmpy_s_fmi3_importer(fmus3):
    """The loop `simulate_ssp` runs (Jacobi, every connected input 0.0 in the first step),
    on FMPy's FMI 3.0 importer: equal to the same loop on FMI 2.0 bit for bit, and to
    `simulate_ssp` on the FMI 2.0 SSP to the engines' tolerance (test_engines.py)."""
    three = engines.run_python_jacobi(init="zero", fmus=fmus3)
    two = engines.run_python_jacobi(init="zero", fmus=engines.archives(fmi_version="2.0"))
    assert_bit_for_bit(three, two, 1001)
    fmpy_ssp = engines.run_fmpy_ssp(engines.ssp_archive("2.0"))
    d_theta, d_tau, n = engines.compare(fmpy_ssp, three)
    assert n == 1000
    assert d_theta <= 1e-9 and d_tau <= 1e-6, (d_theta, d_tau)


# --- 4. libcosim -------------------------------------------------------------------------------


def test_libcosim_refuses_the_fmi3_ssp(ssp3):
    with pytest.raises(RuntimeError, match=r"^libcosim: Unsupported feature: Unsupported FMI "
                                           r"version for FMU '\S*/resources/"
                                           r"Scara(Plant|Controller)\.fmu'$"):
        engines.run_libcosim(ssp3)


def test_libcosim_refuses_the_fmi3_archives(fmus3):
    with pytest.raises(RuntimeError) as e:
        engines.run_libcosim(fmus=fmus3)
    assert str(e.value) == ("libcosim: Unsupported feature: Unsupported FMI version for FMU "
                            f"'{fmus3['plant']}'")


def test_libcosim_runs_the_fmi2_archives_the_same_way():
    """The control group of the two refusals: the same calls on the FMI 2.0 archives run."""
    run = engines.run_libcosim(fmus=engines.archives(fmi_version="2.0"), params=API_PARAMS)
    assert len(run.k) == 1001 and np.all(np.isfinite(run.columns()))
