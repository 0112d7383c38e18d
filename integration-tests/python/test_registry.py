"""Every FMU of the registry (`fmu_registry::FMUS`, as `cargo xtask fmu` writes it to
`target/fmu/fmus.json`) was packaged: its archive exists and says what the registry says.

The tests of one FMU's physics (test_physics.py, test_controller.py, ...) name their FMU; these
run once per FMU, so a new registry entry is covered without editing this file.
"""

from __future__ import annotations

import zipfile

from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import fmu_archive, fmu_dir, registry


def test_registry_is_unique():
    fmus = registry()
    for key in ("modelIdentifier", "guid", "archive", "package", "folder", "fuzzTarget"):
        values = [f[key] for f in fmus]
        assert len(set(values)) == len(values), key
    for f in fmus:
        assert f["archive"] == f"{f['modelIdentifier']}.fmu", f


def test_archive_matches_the_registry(registry_fmu):
    path = fmu_archive(registry_fmu["modelIdentifier"])
    assert path == fmu_dir() / registry_fmu["archive"]
    md = read_model_description(str(path))
    assert md.fmiVersion == "2.0"
    assert md.guid == registry_fmu["guid"]
    assert md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == registry_fmu["modelIdentifier"]
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
    assert "modelDescription.xml" in names
    assert "documentation/index.html" in names
    assert f"binaries/linux64/{registry_fmu['modelIdentifier']}.so" in names


def test_validate_fmu_reports_no_problem(registry_fmu):
    assert validate_fmu(str(fmu_archive(registry_fmu["modelIdentifier"]))) == []


def test_simulates_with_its_defaults(registry_fmu):
    """FMPy's own master runs each FMU alone over 1 s at its defaults (Co-Simulation, 1 ms
    steps): every output stays finite."""
    result = simulate_fmu(
        str(fmu_archive(registry_fmu["modelIdentifier"])),
        fmi_type="CoSimulation",
        stop_time=1.0,
        output_interval=1e-3,
    )
    assert len(result) >= 1000
    for name in result.dtype.names:
        column = result[name]
        assert all(abs(v) < float("inf") for v in column), name


def test_start_values_read_back_in_initialization_mode(registry_fmu, tmp_path):
    """Through FMPy's ``FMU2Slave`` (an importer independent of ours): in Initialization Mode
    of a fresh instance every ``start`` of the modelDescription.xml reads back exactly, Reals
    by ``fmi2GetReal`` (bit for bit: the XML writes the shortest round-tripping decimal),
    Integers and Enumerations by ``fmi2GetInteger``, Booleans by ``fmi2GetBoolean``."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    path = fmu_archive(registry_fmu["modelIdentifier"])
    md = read_model_description(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path), unzipdir=str(tmp_path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="starts")
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        checked = 0
        for v in md.modelVariables:
            if v.start is None:
                continue
            vr = [v.valueReference]
            if v.type == "Real":
                assert fmu.getReal(vr)[0] == float(v.start), v.name
            elif v.type in ("Integer", "Enumeration"):
                assert fmu.getInteger(vr)[0] == int(v.start), v.name
            elif v.type == "Boolean":
                assert bool(fmu.getBoolean(vr)[0]) == (v.start in (True, "true", "1")), v.name
            else:
                raise AssertionError(f"{v.name}: unexpected type {v.type}")
            checked += 1
        # Every FMU has parameters with start values.
        assert checked > 0
        fmu.exitInitializationMode()
        fmu.terminate()
    finally:
        fmu.freeInstance()
