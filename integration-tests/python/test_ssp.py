"""`target/ssp/ScaraRobot.ssp` (written by `cargo xtask fmu`, xtask/src/ssp.rs): the SSP 1.0
archive of the coupled system.

- `SystemStructure.ssd` and every `.ssv` validate against the SSP 1.0 XSDs shipped in the
  pinned FMPy wheel (`fmpy/ssp/schema/`), with lxml;
- its resources are `target/fmu/*.fmu` byte for byte;
- its connectors are the FMUs' inputs and outputs (plus the bound parameters) with the
  modelDescription's names, causalities, types and units; the connections close the loop
  output -> input; the default experiment is the FMUs';
- the parameter sets are those the engines expect (`default` first: master_delay = 1; `pid`;
  `uncompensated`), bound to existing parameters with in-range values;
- the zip is deterministic in structure: sorted names, fixed timestamps and modes, deflate.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description
from lxml import etree

import engines
from conftest import fmu_archive

SCHEMA_DIR = Path(fmpy.__file__).resolve().parent / "ssp" / "schema"
NS = engines.NS

#: `ssc:<type>` of an FMI 2.0 variable type (an enumeration is accessed as an Integer).
SSC_TYPE = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
            "Boolean": "Boolean", "String": "String"}


@pytest.fixture(scope="module")
def ssp() -> Path:
    path = engines.ssp_archive()
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it with `cargo xtask fmu`")
    return path


@pytest.fixture(scope="module")
def ssd(ssp) -> etree._Element:
    return engines.ssp_document(ssp)


def schema(name: str) -> etree.XMLSchema:
    path = SCHEMA_DIR / name
    assert path.is_file(), f"{path} missing from the FMPy {fmpy.__version__} wheel"
    return etree.XMLSchema(file=str(path))


def assert_valid_ssp10(ssp: Path) -> None:
    """The archive's SystemStructure.ssd and every .ssv in it (there is at least one) validate
    against the SSP 1.0 schemas."""
    ssd_xsd = schema("SystemStructureDescription.xsd")
    ssv_xsd = schema("SystemStructureParameterValues.xsd")
    with zipfile.ZipFile(ssp) as z:
        doc = etree.fromstring(z.read("SystemStructure.ssd"))
        assert ssd_xsd.validate(doc), "\n".join(str(e) for e in ssd_xsd.error_log)
        ssvs = [n for n in z.namelist() if n.endswith(".ssv")]
        assert ssvs
        for name in ssvs:
            assert ssv_xsd.validate(etree.fromstring(z.read(name))), \
                f"{name}: " + "\n".join(str(e) for e in ssv_xsd.error_log)


def test_ssd_and_ssv_validate_against_ssp10_xsd(ssp):
    assert_valid_ssp10(ssp)


def test_fmpy_reads_and_validates_the_ssp(ssp):
    from fmpy.ssp.ssd import read_ssd

    system = read_ssd(str(ssp), validate=True).system
    assert sorted(c.name for c in system.elements) == ["controller", "plant"]


def test_resources_are_the_fmu_archives_byte_for_byte(ssp, ssd):
    with zipfile.ZipFile(ssp) as z:
        for comp in ssd.iterfind(".//ssd:Component", NS):
            model = engines.COMPONENTS[comp.get("name")]
            assert comp.get("source") == f"resources/{model}.fmu"
            assert comp.get("type", "application/x-fmu-sharedlibrary") == \
                "application/x-fmu-sharedlibrary"
            assert z.read(comp.get("source")) == fmu_archive(model).read_bytes(), model


def test_archive_entries(ssp, ssd):
    with zipfile.ZipFile(ssp) as z:
        names = z.namelist()
    sources = {b.get("source") for b in ssd.iterfind(".//ssd:ParameterBinding", NS)}
    # Only the default set is bound; the alternatives are system-level sets beside it.
    assert sources == {"resources/default.ssv"}
    expected = {"SystemStructure.ssd"} | {f"resources/{m}.fmu" for m in
                                          engines.COMPONENTS.values()} | sources | {
        "resources/pid.ssv", "resources/uncompensated.ssv"}
    assert set(names) == expected


def test_zip_is_deterministic_in_structure(ssp):
    with zipfile.ZipFile(ssp) as z:
        infos = z.infolist()
    names = [i.filename for i in infos]
    assert names == sorted(names)
    assert len(set(names)) == len(names)
    for i in infos:
        assert i.date_time == (1980, 1, 1, 0, 0, 0), i.filename
        assert i.compress_type == zipfile.ZIP_DEFLATED, i.filename
        assert (i.external_attr >> 16) & 0o777 == 0o644, i.filename
        assert not i.filename.startswith(("/", ".")) and "\\" not in i.filename


def test_connectors_match_model_descriptions(ssd):
    for comp in ssd.iterfind(".//ssd:Component", NS):
        model = engines.COMPONENTS[comp.get("name")]
        md = read_model_description(str(fmu_archive(model)))
        variables = {v.name: v for v in md.modelVariables}
        connectors = comp.findall("ssd:Connectors/ssd:Connector", NS)
        names = [c.get("name") for c in connectors]
        assert len(set(names)) == len(names)
        # Every input and output has a connector, in <ModelVariables> order, first.
        io = [v.name for v in md.modelVariables if v.causality in ("input", "output")]
        assert names[:len(io)] == io, model
        for c in connectors:
            v = variables.get(c.get("name"))
            assert v is not None, f"{model}: connector {c.get('name')} is no variable"
            assert c.get("kind") == v.causality, (model, v.name)
            (ty,) = list(c)
            assert etree.QName(ty).localname == SSC_TYPE[v.type], (model, v.name)
            if v.type == "Real":
                assert ty.get("unit") == v.unit, (model, v.name)


def test_units_are_defined(ssd):
    defined = {u.get("name") for u in ssd.iterfind("ssd:Units/ssc:Unit", NS)}
    used = {r.get("unit") for r in ssd.iterfind(".//ssd:Connector/ssc:Real", NS)} - {None}
    assert used == defined


def test_connections_close_the_loop(ssd):
    kinds = {(comp.get("name"), c.get("name")): c.get("kind")
             for comp in ssd.iterfind(".//ssd:Component", NS)
             for c in comp.iterfind("ssd:Connectors/ssd:Connector", NS)}
    found = [((c.get("startElement"), c.get("startConnector")),
              (c.get("endElement"), c.get("endConnector")))
             for c in ssd.iterfind(".//ssd:Connections/ssd:Connection", NS)]
    assert found == engines.CONNECTIONS
    for a, b in found:
        assert kinds[a] == "output" and kinds[b] == "input", (a, b)


def test_default_experiment_is_the_fmus(ssp):
    start, stop, step = engines.ssp_experiment(ssp)
    for model in engines.COMPONENTS.values():
        ex = read_model_description(str(fmu_archive(model))).defaultExperiment
        assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == \
            (start, stop, step), model
    assert (start, stop, step) == (0.0, 1.0, 1e-3)


def test_parameter_sets(ssp, ssd):
    sets = engines.ssp_parameter_sets(ssp)
    assert list(sets) == ["default", "pid", "uncompensated"]  # the bound set first
    assert engines.ssp_bound_sets(ssp) == {"default"}
    assert sets["default"] == {"controller.master_delay": 1}
    assert sets["pid"] == {"controller.mode": 2, "controller.master_delay": 1}
    assert sets["uncompensated"] == {"controller.master_delay": 0}
    md = read_model_description(str(fmu_archive("ScaraController")))
    variables = {v.name: v for v in md.modelVariables}
    bound = set()
    for values in sets.values():
        for key, value in values.items():
            comp, name = key.split(".", 1)
            v = variables[name]
            bound.add(name)
            assert v.causality == "parameter" and v.type == "Integer", name
            assert int(v.min) <= value <= int(v.max), (key, value)
    # Each bound parameter also has a kind="parameter" connector of the controller.
    controller = ssd.find(".//ssd:Component[@name='controller']", NS)
    params = {c.get("name") for c in controller.iterfind("ssd:Connectors/ssd:Connector", NS)
              if c.get("kind") == "parameter"}
    assert params == bound


def test_ssv_names(ssp):
    """The bound set's names are relative to its component (libcosim and Ecos look a parameter
    up inside it: no `controller.` prefix); the system-level sets name the component, as
    FMPy's `simulate_ssp` and a binding on `ssd:System` expect."""
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.endswith(".ssv"):
                doc = etree.fromstring(z.read(name))
                bound = name == "resources/default.ssv"
                for p in doc.iterfind("ssv:Parameters/ssv:Parameter", NS):
                    assert ("." not in p.get("name")) == bound, (name, p.get("name"))
                    if not bound:
                        assert p.get("name").startswith("controller."), (name, p.get("name"))


def test_schema_dir_is_the_pinned_wheels():
    assert fmpy.__version__ == "0.3.32"
    assert {"SystemStructureCommon.xsd", "SystemStructureDescription.xsd",
            "SystemStructureParameterValues.xsd"} <= set(os.listdir(SCHEMA_DIR))
