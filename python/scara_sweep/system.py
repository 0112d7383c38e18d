"""The coupled systems, read from the shipped SSP archives: no Python file lists them.

``cargo xtask fmu`` writes ``target/ssp/ScaraRobot.ssp`` (plant and controller) and
``target/ssp/ScaraTrajectory.ssp`` (all three FMUs) from the project's one description of
the systems. A ``System`` is what an FMPy master needs of one of them, read from the
archive's ``SystemStructure.ssd`` and ``resources/*.ssv`` with ``zipfile`` and
``xml.etree.ElementTree``:

- ``components``: the SSD's component names (``plant``, ``controller``, ``trajectory``) and
  their archives' file names (``ScaraPlant.fmu`` of ``source="resources/ScaraPlant.fmu"``),
  in the SSD's order;
- ``connections``: each ``ssd:Connection``, source output -> destination input, in the SSD's
  order (the order a master moves them in);
- ``parameter_sets``: ``{set name: {"<component>.<variable>": value}}`` (Integer values as
  ``int``, Real as ``float``): first the sets bound to a component in the SSD (inline
  ``ssd:ParameterValues`` or a ``source=`` ``.ssv``, names relative to the component), then
  every other ``resources/*.ssv`` in name order (system-level sets, names already
  ``<component>.<variable>``); ``bound_sets`` names the former;
- ``experiment``: ``(start, stop, step)`` of ``ssd:DefaultExperiment`` and its OSP
  ``FixedStepAlgorithm`` annotation.

Where the archives are (``ssp_dir``): ``$SCARA_SSP_DIR`` if set; else ``ssp/`` beside the
directory of the ``.fmu`` archives (``target/fmu`` -> ``target/ssp``); else that directory
itself (the release bundle of ``cargo xtask dist`` keeps the ``.fmu`` and ``.ssp`` side by
side). The FMUs run are those of the ``.fmu`` directory; the SSP's resources are the same
bytes (integration-tests/python/test_ssp.py checks it).
"""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Mapping, Optional, Sequence, Union
from xml.etree import ElementTree

#: The SSP 1.0 namespaces (and OSP's, for the step of the default experiment).
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
#: The plant and controller system, and the three-FMU system (the archives' stems).
ROBOT = "ScaraRobot"
TRAJECTORY = "ScaraTrajectory"
#: The environment variable that names the directory of the ``.ssp`` archives.
SSP_DIR_ENV = "SCARA_SSP_DIR"

Value = Union[int, float]


class SspError(LookupError):
    """A system archive that is missing or that does not say what a master needs."""


@dataclass(frozen=True)
class Connection:
    """One ``ssd:Connection``: ``source.output`` -> ``destination.input``."""

    source: str
    output: str
    destination: str
    input: str

    def pair(self) -> tuple[tuple[str, str], tuple[str, str]]:
        """``((source, output), (destination, input))``."""
        return (self.source, self.output), (self.destination, self.input)


@dataclass(frozen=True)
class System:
    """One coupled system as its SSP archive describes it (module docstring). Plain data:
    it pickles, so a sweep's client sends it to its workers with the archives' bytes."""

    name: str
    components: Mapping[str, str]
    connections: tuple[Connection, ...]
    parameter_sets: Mapping[str, Mapping[str, Value]]
    bound_sets: frozenset[str]
    experiment: tuple[float, float, float]
    path: Optional[Path] = field(default=None, compare=False)

    @classmethod
    def read(cls, ssp: str | Path) -> "System":
        """Reads the archive ``ssp``."""
        ssp = Path(ssp)
        if not ssp.is_file():
            raise SspError(f"{ssp} does not exist: build it with `cargo xtask fmu`")
        with zipfile.ZipFile(ssp) as z:
            root = ElementTree.fromstring(z.read("SystemStructure.ssd"))
            system = root.find("ssd:System", NS)
            components: dict[str, str] = {}
            sets: dict[str, dict[str, Value]] = {}
            bound_files: set[str] = set()
            bound: set[str] = set()
            for comp in system.iterfind("ssd:Elements/ssd:Component", NS):
                name = comp.get("name")
                components[name] = Path(comp.get("source")).name
                for b in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                    if b.get("source"):
                        bound_files.add(b.get("source"))
                        pset = ElementTree.fromstring(z.read(b.get("source")))
                    else:
                        pset = b.find("ssd:ParameterValues/ssv:ParameterSet", NS)
                    bound.add(pset.get("name"))
                    sets.setdefault(pset.get("name"), {}).update(
                        _ssv_values(pset, name + "."))
            for entry in sorted(z.namelist()):
                if entry.startswith("resources/") and entry.endswith(".ssv") \
                        and entry not in bound_files:
                    pset = ElementTree.fromstring(z.read(entry))
                    sets.setdefault(pset.get("name"), {}).update(_ssv_values(pset, ""))
        connections = tuple(
            Connection(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
                       c.get("endConnector"))
            for c in system.iterfind("ssd:Connections/ssd:Connection", NS))
        ex = root.find("ssd:DefaultExperiment", NS)
        step = ex.find(".//osp:FixedStepAlgorithm", NS)
        experiment = (float(ex.get("startTime")), float(ex.get("stopTime")),
                      float(step.get("baseStepSize")))
        return cls(system.get("name"), components, connections, sets, frozenset(bound),
                   experiment, ssp)

    # -- derived ----------------------------------------------------------------------------

    def archives(self, fmu_dir: str | Path) -> dict[str, Path]:
        """``{component: fmu_dir/<its archive>}``, in the SSD's order."""
        d = Path(fmu_dir)
        return {c: d / f for c, f in self.components.items()}

    def pairs(self) -> list[tuple[tuple[str, str], tuple[str, str]]]:
        """The connections as ``((source, output), (destination, input))``, in order."""
        return [c.pair() for c in self.connections]

    def into(self, component: str) -> list[Connection]:
        """The connections that end at ``component``, in order."""
        return [c for c in self.connections if c.destination == component]

    def split(self, parameters: Union[Mapping[str, Value], Sequence[tuple[str, Value]], None]
              ) -> dict[str, dict[str, Value]]:
        """``{"plant.m2": 0.08, "controller.mode": 2}`` -> ``{component: {variable: value}}``
        for every component (in the SSD's order; each component's values in the order given,
        a later duplicate replacing the earlier value). ``ValueError`` for a name that does
        not start with a component's name and a dot."""
        out: dict[str, dict[str, Value]] = {c: {} for c in self.components}
        items = parameters.items() if isinstance(parameters, Mapping) else (parameters or ())
        for name, value in items:
            prefix, _, rest = name.partition(".")
            if prefix not in out or not rest:
                expected = ", ".join(f"{c}.<name>" for c in self.components)
                raise ValueError(f"parameter {name!r}: expected one of {expected}")
            out[prefix][rest] = value
        return out


def _ssv_values(pset: ElementTree.Element, prefix: str) -> dict[str, Value]:
    values: dict[str, Value] = {}
    for p in pset.iterfind("ssv:Parameters/ssv:Parameter", NS):
        (v,) = list(p)
        kind = v.tag.rpartition("}")[2]
        convert = {"Integer": int, "Real": float}.get(kind)
        if convert is None:
            raise SspError(f"parameter {p.get('name')}: ssv:{kind} is not supported")
        values[prefix + p.get("name")] = convert(v.get("value"))
    return values


def ssp_dir(fmu_dir: str | Path) -> Path:
    """The directory of the ``.ssp`` archives for the ``.fmu`` archives in ``fmu_dir``:
    ``$SCARA_SSP_DIR``, else ``<fmu_dir>/../ssp`` if it exists, else ``fmu_dir``."""
    env = os.environ.get(SSP_DIR_ENV)
    if env:
        return Path(env).resolve()
    beside = Path(fmu_dir).resolve().parent / "ssp"
    return beside if beside.is_dir() else Path(fmu_dir).resolve()


def ssp_path(name: str, fmu_dir: str | Path) -> Path:
    """``<ssp_dir(fmu_dir)>/<name>.ssp``; ``SspError`` naming where it was looked for
    if it does not exist."""
    path = ssp_dir(fmu_dir) / f"{name}.ssp"
    if not path.is_file():
        raise SspError(
            f"{path} does not exist: `cargo xtask fmu` writes it to target/ssp beside "
            f"target/fmu (or set ${SSP_DIR_ENV} to the directory that holds {name}.ssp)")
    return path


@lru_cache(maxsize=None)
def _read_cached(path: str, mtime_ns: int, size: int) -> System:
    return System.read(path)


def read(path: str | Path) -> System:
    """``System.read(path)``, cached per file path, modification time and size."""
    st = Path(path).stat()
    return _read_cached(str(Path(path).resolve()), st.st_mtime_ns, st.st_size)


def load(name: str, fmu_dir: str | Path) -> System:
    """The system ``name`` (``ROBOT``, ``TRAJECTORY``) for the archives in ``fmu_dir``."""
    return read(ssp_path(name, fmu_dir))
