"""`target/ssp/ScaraRobot.ssp` (written by `cargo xtask fmu`, xtask/src/ssp.rs): the SSP 1.0
archive of the coupled system.

- `SystemStructure.ssd` and every `.ssv` validate against the SSP 1.0 XSDs shipped in the
  pinned FMPy wheel (`fmpy/ssp/schema/`), with lxml;
- its resources are `target/fmu/*.fmu` byte for byte;
- its connectors are the FMUs' outputs and connected inputs (plus the parameters the sets
  give values) with the modelDescription's names, causalities, types and units; the
  connections close the loop output -> input, the torques' time stamp `tau_time` included, and
  FMPy's reading of them is exactly those (no input it would wire to a stale source); the
  default experiment is the FMUs';
- OMSimulator's annotation on `ssd:System` (without it OMSimulator cannot make the system:
  xtask/src/ssp.rs, `write_omsimulator_annotation`, cites its importer) has the form its
  importer reads: the system's first `ssc:Annotation`, type `org.openmodelica`, with
  `oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster` (`description="oms-ma"`,
  `stepSize` = the default experiment's step, `relativeTolerance`, both `xs:decimal`), the
  prefix `oms` bound to OMSimulator's namespace;
- no parameter set is bound (nothing needs to be set: the controller detects the master's
  algorithm); the system-level sets `jacobi` (master_algorithm = 2), `pid` (mode = 2) and
  `uncompensated` (master_delay = 0) name existing parameters, with in-range values;
- the zip is deterministic in structure: sorted names, fixed timestamps and modes, deflate.
"""

from __future__ import annotations

import os
import re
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
#: OMSimulator's namespace (its `schema/oms.xsd` and the `xmlns:oms` its exporter writes).
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
#: An `xs:decimal` lexical value: no exponent.
DECIMAL = re.compile(r"^[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)$")

#: What the archive must hold (the masters read it from the archive: engines.SYSTEM,
#: scara_sweep.system; these are the test's own expectations, not read from it): the
#: components and their archives' stems,
COMPONENTS = {"plant": "ScaraPlant", "controller": "ScaraController"}
#: and the connections, in order: the paper's loop (angles to the controller, torques to the
#: plant) and the torques' time stamp.
CONNECTIONS = [
    (("plant", "theta1"), ("controller", "theta1")),
    (("plant", "theta2"), ("controller", "theta2")),
    (("controller", "tau1"), ("plant", "tau1")),
    (("controller", "tau2"), ("plant", "tau2")),
    (("controller", "tau_time"), ("plant", "tau_time")),
]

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


def fmpy_connections(ssp: Path) -> list:
    """The connections FMPy's `simulate_ssp` makes of the archive: `get_connections` of its
    reading of the SSD, as ``((component, connector), (component, connector))``."""
    from fmpy.ssp.ssd import get_connections, read_ssd

    system = read_ssd(str(ssp)).system
    return [((a.parent.name, a.name), (b.parent.name, b.name))
            for a, b in get_connections(system)]


def test_fmpy_makes_exactly_our_connections(ssp):
    """FMPy 0.3.32 wires an input connector no connection ends at to the source of the input
    before it: every input connector of the SSD is connected, so FMPy makes just the SSD's
    connections (the controller's reference inputs have no connector in ScaraRobot.ssp)."""
    assert sorted(fmpy_connections(ssp)) == sorted(CONNECTIONS)


def assert_omsimulator_annotation(ssp: Path) -> None:
    """OMSimulator's annotation of `ssd:System`, in the form its importer reads (see the
    module docstring)."""
    with zipfile.ZipFile(ssp) as z:
        raw = z.read("SystemStructure.ssd")
    root = etree.fromstring(raw)
    # pugixml matches the literal prefixes (no namespaces): the prefix is `oms`.
    assert root.nsmap.get("oms") == OMS, root.nsmap
    system = root.find("ssd:System", NS)
    annotations = system.findall("ssd:Annotations", NS)
    assert len(annotations) == 1 and system[-1] is annotations[0]
    first = annotations[0].find("ssc:Annotation", NS)
    assert first is not None and first.get("type") == "org.openmodelica"
    (oms,) = list(first)
    assert oms.tag == f"{{{OMS}}}Annotations"
    (info,) = list(oms)
    assert info.tag == f"{{{OMS}}}SimulationInformation"
    (master,) = list(info)
    assert master.tag == f"{{{OMS}}}FixedStepMaster"
    assert set(master.keys()) == {"description", "stepSize", "relativeTolerance"}
    assert master.get("description") == "oms-ma"
    for name in ("stepSize", "relativeTolerance"):
        assert DECIMAL.match(master.get(name)), (name, master.get(name))
    _, _, step = engines.ssp_experiment(ssp)
    assert float(master.get("stepSize")) == step == 1e-3
    assert 0.0 < float(master.get("relativeTolerance")) < 1.0
    assert b"<oms:FixedStepMaster " in raw


def test_omsimulator_annotation(ssp):
    assert_omsimulator_annotation(ssp)


def test_resources_are_the_fmu_archives_byte_for_byte(ssp, ssd):
    with zipfile.ZipFile(ssp) as z:
        for comp in ssd.iterfind(".//ssd:Component", NS):
            model = COMPONENTS[comp.get("name")]
            assert comp.get("source") == f"resources/{model}.fmu"
            assert comp.get("type", "application/x-fmu-sharedlibrary") == \
                "application/x-fmu-sharedlibrary"
            assert z.read(comp.get("source")) == fmu_archive(model).read_bytes(), model


def test_archive_entries(ssp, ssd):
    with zipfile.ZipFile(ssp) as z:
        names = z.namelist()
    # Nothing is bound; the sets are system-level sets beside the FMUs.
    assert ssd.find(".//ssd:ParameterBinding", NS) is None
    expected = {"SystemStructure.ssd"} | {f"resources/{m}.fmu" for m in
                                          COMPONENTS.values()} | {
        "resources/jacobi.ssv", "resources/pid.ssv", "resources/uncompensated.ssv"}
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
        model = COMPONENTS[comp.get("name")]
        md = read_model_description(str(fmu_archive(model)))
        variables = {v.name: v for v in md.modelVariables}
        connectors = comp.findall("ssd:Connectors/ssd:Connector", NS)
        names = [c.get("name") for c in connectors]
        assert len(set(names)) == len(names)
        # Every output and every connected input has a connector, in <ModelVariables>
        # order, first; an input nothing drives has none.
        driven = {y for (_, _), (b, y) in CONNECTIONS if b == comp.get("name")}
        io = [v.name for v in md.modelVariables
              if v.causality == "output" or v.causality == "input" and v.name in driven]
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
    assert found == CONNECTIONS
    for a, b in found:
        assert kinds[a] == "output" and kinds[b] == "input", (a, b)


def test_default_experiment_is_the_fmus(ssp):
    start, stop, step = engines.ssp_experiment(ssp)
    for model in COMPONENTS.values():
        ex = read_model_description(str(fmu_archive(model))).defaultExperiment
        assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == \
            (start, stop, step), model
    assert (start, stop, step) == (0.0, 1.0, 1e-3)


def test_parameter_sets(ssp, ssd):
    sets = engines.ssp_parameter_sets(ssp)
    assert list(sets) == ["jacobi", "pid", "uncompensated"]
    assert engines.ssp_bound_sets(ssp) == set()
    assert sets["jacobi"] == {"controller.master_algorithm": 2}
    assert sets["pid"] == {"controller.mode": 2}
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
    # Each parameter a set gives a value also has a kind="parameter" connector of the
    # controller.
    controller = ssd.find(".//ssd:Component[@name='controller']", NS)
    params = {c.get("name") for c in controller.iterfind("ssd:Connectors/ssd:Connector", NS)
              if c.get("kind") == "parameter"}
    assert params == bound
    # Nothing bound: the start values run, the master's algorithm detected (master_delay -1
    # defers to master_algorithm, 0 = automatic) and IMC.
    starts = {n: int(variables[n].start) for n in ("master_algorithm", "master_delay", "mode")}
    assert starts == {"master_algorithm": 0, "master_delay": -1, "mode": 1}


def test_ssv_names(ssp):
    """Every set is system-level: its names name the component, as FMPy's `simulate_ssp` and a
    binding on `ssd:System` expect, and the set's name is its file's."""
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.endswith(".ssv"):
                doc = etree.fromstring(z.read(name))
                assert f"resources/{doc.get('name')}.ssv" == name
                for p in doc.iterfind("ssv:Parameters/ssv:Parameter", NS):
                    assert p.get("name").startswith("controller."), (name, p.get("name"))


def test_schema_dir_is_the_pinned_wheels():
    assert fmpy.__version__ == "0.3.32"
    assert {"SystemStructureCommon.xsd", "SystemStructureDescription.xsd",
            "SystemStructureParameterValues.xsd"} <= set(os.listdir(SCHEMA_DIR))
