"""The sweep specification: what is swept, how, and the fixed scenario.

A ``SweepSpec`` expands deterministically into *points* (one combination of the swept
parameters each, index ``point`` from 0) and *tasks* (one per point and controller mode):

- grid parameters (``--grid NAME=LO:HI:N``) form the cartesian product of their values
  (``numpy.linspace(LO, HI, N)``, both ends included; N = 1 gives LO), in the order given,
  the last one varying fastest;
- Monte-Carlo parameters (``--uniform``, ``--normal``; ``--samples N``, ``--seed S``) are
  drawn from ``numpy.random.default_rng(S)``: N values per parameter, one parameter after the
  other, uniform ones first then normal ones, each group in the order given;
- both together: every grid point is crossed with every sample,
  ``point = grid_index * samples + sample_index`` (the same samples for every grid point);
- the modes (``imc``, ``pid``) do not count in ``point``: a point run under both modes gives
  two rows with the same ``point``. Tasks are listed mode-major (all points under the first
  mode, then all under the second).

Parameter names are ``plant.<var>`` / ``controller.<var>``, checked against the FMUs'
modelDescription.xml (``ParameterTable``).
"""

from __future__ import annotations

import difflib
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence

import numpy as np

#: The controller's ``mode`` per ``--mode`` name.
MODES = {"imc": 1, "pid": 2}
#: The archives a sweep needs, per prefix.
FMU_FILES = {"plant": "ScaraPlant.fmu", "controller": "ScaraController.fmu"}


class SpecError(ValueError):
    """A sweep specification that cannot be run (a usage error: exit status 2)."""


@dataclass(frozen=True)
class ParameterInfo:
    """A settable parameter: FMI type (``Real``, ``Integer``, ``Enumeration``, ``Boolean``),
    XML start value (``None`` if absent) and bounds."""

    name: str
    type: str
    start: Optional[float]
    min: Optional[float]
    max: Optional[float]
    #: The variable's unit (``None`` without one) and what a value may be given in: the unit
    #: itself ``(unit, 1, 0)``, then its display units ``(name, factor, offset)`` as declared
    #: in the modelDescription.xml (FMI 2.0: ``shown = factor * value + offset``).
    unit: Optional[str] = None
    units: tuple[tuple[str, float, float], ...] = ()


def _number(text: Any) -> Optional[float]:
    if text is None:
        return None
    if text in ("true", "false"):
        return 1.0 if text == "true" else 0.0
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


class ParameterTable:
    """The settable parameters (causality ``parameter``) of the plant and the controller,
    by full name ``plant.<var>`` / ``controller.<var>``, read from the archives."""

    def __init__(self, parameters: Mapping[str, ParameterInfo],
                 all_names: Sequence[str] = ()):
        self.parameters = dict(parameters)
        self.all_names = list(all_names) or list(parameters)

    @classmethod
    def from_fmus(cls, plant_fmu: str | Path, controller_fmu: str | Path) -> "ParameterTable":
        """Reads both model descriptions (``fmpy.read_model_description``)."""
        from fmpy import read_model_description

        params: dict[str, ParameterInfo] = {}
        names: list[str] = []
        for prefix, path in (("plant", plant_fmu), ("controller", controller_fmu)):
            md = read_model_description(str(path))
            units = {u.name: ((u.name, 1.0, 0.0),
                              *((d.name, float(d.factor), float(d.offset))
                                for d in u.displayUnits))
                     for u in md.unitDefinitions}
            for v in md.modelVariables:
                full = f"{prefix}.{v.name}"
                names.append(full)
                if v.causality == "parameter":
                    unit = v.unit or getattr(v.declaredType, "unit", None)
                    params[full] = ParameterInfo(full, v.type, _number(v.start),
                                                 _number(v.min), _number(v.max), unit,
                                                 units.get(unit, ((unit, 1.0, 0.0),))
                                                 if unit else ())
        return cls(params, names)

    @classmethod
    def from_dir(cls, fmu_dir: str | Path) -> "ParameterTable":
        """``from_fmus`` on ``fmu_dir``/ScaraPlant.fmu and ScaraController.fmu."""
        d = Path(fmu_dir)
        return cls.from_fmus(d / FMU_FILES["plant"], d / FMU_FILES["controller"])

    def check(self, name: str, what: str = "parameter") -> ParameterInfo:
        """The parameter ``name``; ``SpecError`` naming the closest parameters otherwise."""
        info = self.parameters.get(name)
        if info is not None:
            return info
        close = difflib.get_close_matches(name, list(self.parameters), n=5, cutoff=0.5)
        if not close:
            prefix = name.partition(".")[0]
            close = [n for n in self.parameters if n.startswith(prefix + ".")][:8]
        why = ("is not a settable parameter" if name in self.all_names
               else "is not a variable of either FMU")
        hint = f"; closest: {', '.join(close)}" if close else ""
        if not name.startswith(("plant.", "controller.")):
            why = "must be plant.<var> or controller.<var>"
        raise SpecError(f"{what} {name!r} {why}{hint}")

    def start(self, name: str) -> Optional[float]:
        """The XML start value of ``name`` (``None`` if it has none)."""
        return self.parameters[name].start


@dataclass(frozen=True)
class Scenario:
    """The fixed part of every run: communication step ``step`` [s], stop time ``stop`` [s],
    fixed parameters ``fixed`` (``--set``, in order) and the constant torque disturbance
    ``disturbance`` [N·m] the master adds to the controller's torques (tau1, tau2)."""

    step: float = 1e-3
    stop: float = 1.0
    fixed: tuple[tuple[str, float], ...] = ()
    disturbance: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Task:
    """One run: the point index, the mode name and the swept values ``{name: value}``."""

    point: int
    mode: str
    values: tuple[tuple[str, float], ...]

    def parameters(self, scenario: Scenario) -> list[tuple[str, float]]:
        """All parameters of the run, in the order set: fixed, swept, then controller.mode."""
        return [*scenario.fixed, *self.values, ("controller.mode", float(MODES[self.mode]))]


@dataclass
class SweepSpec:
    """A parameter sweep (see the module docstring for the expansion).

    ``grid``: name -> list of values; ``uniform``: name -> (lo, hi); ``normal``:
    name -> (mu, sigma); ``samples``: the Monte-Carlo sample count (``None`` without
    Monte-Carlo parameters); ``modes``: ``("imc",)``, ``("pid",)`` or ``("imc", "pid")``.
    """

    grid: dict[str, list[float]] = field(default_factory=dict)
    uniform: dict[str, tuple[float, float]] = field(default_factory=dict)
    normal: dict[str, tuple[float, float]] = field(default_factory=dict)
    samples: Optional[int] = None
    seed: Optional[int] = None
    modes: tuple[str, ...] = ("imc",)
    scenario: Scenario = field(default_factory=Scenario)

    # -- derived ----------------------------------------------------------------------------

    @property
    def swept(self) -> list[str]:
        """The swept parameters' full names, in column order: grid, uniform, normal."""
        return [*self.grid, *self.uniform, *self.normal]

    @property
    def n_grid(self) -> int:
        return math.prod(len(v) for v in self.grid.values())

    @property
    def n_points(self) -> int:
        """The number of points (parameter combinations), modes not counted."""
        return self.n_grid * (self.samples or 1)

    @property
    def n_tasks(self) -> int:
        return self.n_points * len(self.modes)

    def point_values(self) -> list[tuple[tuple[str, float], ...]]:
        """The swept values of every point, index = ``point``."""
        grid_points = list(itertools.product(*self.grid.values()))
        mc_names = [*self.uniform, *self.normal]
        if mc_names:
            rng = np.random.default_rng(self.seed)
            n = int(self.samples or 0)
            draws = [rng.uniform(lo, hi, size=n) for lo, hi in self.uniform.values()]
            draws += [rng.normal(mu, sigma, size=n) for mu, sigma in self.normal.values()]
            samples = [tuple(float(d[s]) for d in draws) for s in range(n)]
        else:
            samples = [()]
        grid_names = list(self.grid)
        out = []
        for g in grid_points:
            for s in samples:
                out.append(tuple(zip(grid_names, map(float, g))) + tuple(zip(mc_names, s)))
        return out

    def value_columns(self) -> np.ndarray:
        """The swept values of every point as one array of shape ``(n_points, len(swept))``
        (row = ``point``, columns in ``swept`` order): the same floats as ``point_values``
        (the same grid values, the same draws of the same generator), without a Python tuple
        per point, so that a sweep of 10⁶ points costs 8 bytes per value on the client."""
        n_grid = self.n_grid
        mc = [*self.uniform, *self.normal]
        n_samples = int(self.samples or 0) if mc else 1
        out = np.empty((n_grid * n_samples, len(self.swept)), dtype=np.float64)
        sizes = [len(v) for v in self.grid.values()]
        # Grid index g of point g*S + s; the last grid parameter varies fastest.
        indices = np.unravel_index(np.arange(n_grid), sizes) if sizes else ()
        for k, (values, index) in enumerate(zip(self.grid.values(), indices)):
            column = np.asarray([float(v) for v in values], dtype=np.float64)[index]
            out[:, k] = np.repeat(column, n_samples)
        if mc:
            rng = np.random.default_rng(self.seed)
            draws = [rng.uniform(lo, hi, size=n_samples) for lo, hi in self.uniform.values()]
            draws += [rng.normal(mu, sigma, size=n_samples)
                      for mu, sigma in self.normal.values()]
            for k, d in enumerate(draws, start=len(self.grid)):
                out[:, k] = np.tile(d, n_grid)
        return out

    def tasks(self) -> list[Task]:
        """Every (point, mode), mode-major."""
        values = self.point_values()
        return [Task(p, mode, v) for mode in self.modes for p, v in enumerate(values)]

    def describe(self) -> dict[str, Any]:
        """A JSON-able description (stored next to the journal to check a resume)."""
        return {
            "grid": {k: list(map(float, v)) for k, v in self.grid.items()},
            "uniform": {k: list(v) for k, v in self.uniform.items()},
            "normal": {k: list(v) for k, v in self.normal.items()},
            "samples": self.samples, "seed": self.seed, "modes": list(self.modes),
            "step": self.scenario.step, "stop": self.scenario.stop,
            "set": [[k, v] for k, v in self.scenario.fixed],
            "disturbance": list(self.scenario.disturbance),
        }

    def markdown(self) -> str:
        """What the sweep runs, as Markdown bullets (for summary.md)."""
        g = lambda v: f"{v:.6g}"  # noqa: E731
        lines = []
        for name, values in self.grid.items():
            lines.append(f"- `{name}`: grid of {len(values)} values from {g(min(values))} to "
                         f"{g(max(values))}")
        for name, (lo, hi) in self.uniform.items():
            lines.append(f"- `{name}`: uniform on [{g(lo)}, {g(hi)}]")
        for name, (mu, sigma) in self.normal.items():
            lines.append(f"- `{name}`: normal, mean {g(mu)}, standard deviation {g(sigma)}")
        if self.samples:
            lines.append(f"- Monte-Carlo: {self.samples} samples, seed {self.seed}")
        lines.append(f"- modes: {', '.join(m.upper() for m in self.modes)}")
        sc = self.scenario
        lines.append(f"- scenario: h = {g(sc.step)} s, stop = {g(sc.stop)} s"
                     + "".join(f", `{k}` = {g(v)}" for k, v in sc.fixed)
                     + (f", disturbance τ1 = {g(sc.disturbance[0])} N·m, τ2 = "
                        f"{g(sc.disturbance[1])} N·m" if any(sc.disturbance) else "")
                     + "; every other parameter at its start value")
        lines.append(f"- {self.n_tasks} runs ({self.n_points} points × {len(self.modes)} "
                     f"mode{'s' if len(self.modes) > 1 else ''})")
        return "\n".join(lines)

    # -- validation ---------------------------------------------------------------------------

    def validate(self, table: ParameterTable) -> None:
        """``SpecError`` for an unknown or non-settable name, a name given twice, a
        non-integral value of an integer parameter, ``controller.mode`` outside ``--mode``,
        a bad sample count or a step and stop time that make no time grid
        (``communication_steps``)."""
        seen: dict[str, str] = {}
        for kind, names in (("--grid", self.grid), ("--uniform", self.uniform),
                            ("--normal", self.normal),
                            ("--set", [n for n, _ in self.scenario.fixed])):
            for name in names:
                table.check(name, kind)
                if name == "controller.mode":
                    raise SpecError(f"{kind} controller.mode: choose the mode with --mode "
                                    "imc|pid|both")
                if name in seen and not (kind == "--set" and seen[name] == "--set"):
                    raise SpecError(f"{name} is given with both {seen[name]} and {kind}")
                seen[name] = kind
        for name, values in self.grid.items():
            if not values:
                raise SpecError(f"--grid {name}: no values")
            self._check_integral(table, name, values, "--grid")
        for name, value in self.scenario.fixed:
            self._check_integral(table, name, [value], "--set")
        for name in [*self.uniform, *self.normal]:
            if table.parameters[name].type != "Real":
                raise SpecError(f"{name} is an {table.parameters[name].type} parameter: "
                                "sweep it with --grid, not Monte-Carlo")
        for name, (lo, hi) in self.uniform.items():
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise SpecError(f"--uniform {name}={lo}:{hi}: need finite LO <= HI")
        for name, (mu, sigma) in self.normal.items():
            if not (math.isfinite(mu) and math.isfinite(sigma) and sigma >= 0):
                raise SpecError(f"--normal {name}={mu},{sigma}: need finite MU, SIGMA >= 0")
        if (self.uniform or self.normal) and not self.samples:
            raise SpecError("--uniform/--normal need --samples N (N >= 1)")
        if self.samples is not None and self.samples < 1:
            raise SpecError(f"--samples {self.samples}: need N >= 1")
        if self.samples and not (self.uniform or self.normal):
            raise SpecError("--samples needs at least one --uniform or --normal parameter")
        if not self.modes or any(m not in MODES for m in self.modes):
            raise SpecError(f"modes {self.modes}: expected imc and/or pid")
        communication_steps(self.scenario.step, self.scenario.stop)

    @staticmethod
    def _check_integral(table: ParameterTable, name: str, values: Sequence[float],
                        kind: str) -> None:
        if table.parameters[name].type == "Real":
            return
        bad = [v for v in values if not float(v).is_integer()]
        if bad:
            raise SpecError(f"{kind} {name}: {table.parameters[name].type} parameter, "
                            f"non-integral value(s) {bad}")


def communication_steps(step: float, stop: float,
                        start: float = 0.0) -> list[tuple[float, float]]:
    """The communication steps ``(t_k, h_k)`` from ``start`` to ``stop`` [s] with the step
    ``step`` [s]: ``t_k = start + k*step`` (computed, never summed) and ``h_k = step``, except
    that when ``(stop - start)/step`` is not an integer (within a relative 1e-9) a last,
    shorter step ``h = stop - t_last`` ends at ``stop``. scara-master/src/master.rs
    ``communication_steps`` is the reference: the same grid, float for float. ``SpecError``
    for a step that is not finite and > 0, a stop not after the start, or more than 1e9
    steps."""
    if not (math.isfinite(step) and step > 0 and math.isfinite(start) and math.isfinite(stop)
            and stop > start):
        raise SpecError(f"need a finite step > 0 and start < stop (start = {fmt(start)}, "
                        f"--step {fmt(step)}, --stop {fmt(stop)})")
    ratio = (stop - start) / step
    if ratio > 1e9:
        raise SpecError(f"{fmt(ratio)} steps of {fmt(step)} s from {fmt(start)} to "
                        f"{fmt(stop)} are too many")
    nearest = round(ratio)
    if abs(ratio - nearest) <= 1e-9 * max(float(nearest), 1.0) and nearest >= 1:
        return [(start + k * step, step) for k in range(nearest)]
    full = math.floor(ratio)
    steps = [(start + k * step, step) for k in range(full)]
    t = start + full * step
    steps.append((t, stop - t))
    return steps


def fmt(v: float) -> str:
    """A number as printed in messages: rounded to 12 significant digits (float noise gone:
    1.4000000000000001 -> 1.4), then its shortest round-trip form, without a trailing
    ``.0`` (2.0 -> 2, as Rust prints it)."""
    v = float(v)
    if not math.isfinite(v):
        return repr(v)
    text = repr(float(f"{v:.12g}"))
    return text[:-2] if text.endswith(".0") else text


def quantity(info: Optional[ParameterInfo], text: Any, what: str) -> float:
    """The value ``text`` of the parameter ``info`` in its unit (SI): a number is in that
    unit already; ``<number><unit>`` (spaces allowed between) converts from the unit or one
    of its display units, ``value = (shown - offset) / factor`` (FMI 2.0 DisplayUnit). A
    suffix that is no unit of the variable is refused naming those that are (the wording of
    scara-master/src/params.rs ``quantity``). ``what`` prefixes the message."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return float(text)
    s = str(text).strip()
    full = info.name if info is not None else "the value"
    try:
        return float(s)
    except ValueError:
        pass
    units = info.units if info is not None else ()
    for name, factor, offset in units:
        if s.endswith(name):
            try:
                shown = float(s[: len(s) - len(name)].rstrip())
            except ValueError:
                continue
            return (shown - offset) / factor
    # The longest prefix that is a number; the rest is what was meant as a unit.
    split = next((i for i in range(len(s), 0, -1) if _is_number(s[:i].rstrip())), None)
    if split is None:
        raise SpecError(f"{what}: `{s}` is not a number")
    rest = s[split:].strip()
    if units:
        unit = units[0][0]
        names = "|".join(n for n, _, _ in units)
        raise SpecError(f"{what}: `{rest}` is not a unit of {full} (its unit is {unit}; give "
                        f"{names} or a plain number in {unit})")
    raise SpecError(f"{what}: `{rest}`: {full} has no unit; give a plain number")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def is_bare(text: Any) -> bool:
    """Whether ``text`` is a plain number (no unit suffix)."""
    return (isinstance(text, (int, float)) and not isinstance(text, bool)) or \
        _is_number(str(text).strip())


# -- parsing of the option values ------------------------------------------------------------

def _float(text: Any, what: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        raise SpecError(f"{what}: {text!r} is not a number") from None


#: Reads one value of a parameter (``quantity`` bound to the parameter, or ``_float``).
Number = Callable[[Any, str], float]


def split_assignment(text: str, what: str) -> tuple[str, str]:
    """``NAME=VALUE`` -> (NAME, VALUE)."""
    name, eq, value = text.partition("=")
    if not eq or not name.strip() or not value.strip():
        raise SpecError(f"{what} {text!r}: expected NAME=VALUE")
    return name.strip(), value.strip()


def parse_grid_values(text: Any, what: str, number: Number = _float) -> list[float]:
    """``"LO:HI:N"`` -> N values ``linspace(LO, HI, N)`` (to 15 significant digits); a list of
    numbers -> those values. ``number`` reads LO, HI and the list's values (units: cli)."""
    if isinstance(text, (list, tuple)):
        return [number(v, what) for v in text]
    parts = str(text).split(":")
    if len(parts) != 3:
        raise SpecError(f"{what}: {text!r}: expected LO:HI:N")
    lo, hi = number(parts[0], what), number(parts[1], what)
    try:
        n = int(parts[2])
    except ValueError:
        raise SpecError(f"{what}: N = {parts[2]!r} is not an integer") from None
    if n < 1:
        raise SpecError(f"{what}: N = {n}: need N >= 1")
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise SpecError(f"{what}: LO and HI must be finite")
    # linspace, each value rounded to 15 significant digits: a grid point that is a short
    # decimal (0.01, the paper's λ) is that decimal, not 0.010000000000000002 (the rounding
    # moves a value by at most 5e-16 of itself).
    return [float(f"{v:.15g}") for v in np.linspace(lo, hi, n)]


def parse_pair(text: Any, sep: str, what: str,
               number: Number = _float) -> tuple[float, float]:
    """``"A<sep>B"`` or ``[A, B]`` -> (A, B), each read by ``number``."""
    if isinstance(text, (list, tuple)):
        parts = list(text)
    else:
        parts = str(text).split(sep)
    if len(parts) != 2:
        raise SpecError(f"{what}: {text!r}: expected two numbers separated by {sep!r}")
    return number(parts[0], what), number(parts[1], what)


def parse_disturbance(text: str) -> tuple[int, float]:
    """``tau1=V`` / ``tau2=V`` -> (joint index 0/1, V [N·m])."""
    name, value = split_assignment(text, "--disturbance")
    if name not in ("tau1", "tau2"):
        raise SpecError(f"--disturbance {text!r}: expected tau1=V or tau2=V")
    v = _float(value, f"--disturbance {name}")
    if not math.isfinite(v):
        raise SpecError(f"--disturbance {name}: not finite")
    return (0 if name == "tau1" else 1), v


def iter_table(value: Any, what: str) -> Iterator[tuple[str, Any]]:
    """A TOML table (``{name = value}``) or a list of ``"NAME=VALUE"`` strings."""
    if isinstance(value, Mapping):
        yield from value.items()
    elif isinstance(value, list):
        for item in value:
            if not isinstance(item, str):
                raise SpecError(f"{what}: {item!r}: expected \"NAME=VALUE\"")
            yield split_assignment(item, what)
    else:
        raise SpecError(f"{what}: expected a table or a list of \"NAME=VALUE\" strings")
