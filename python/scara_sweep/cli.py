"""``python -m scara_sweep``: the command line (options documented in python/README.md).

A ``--config FILE.toml`` gives the same options as keys; the command line overrides its
scalars and extends (or, for the same parameter name, overrides) its tables. On the command
line itself an option given twice (``--step 1e-3 --step 2e-3``) or a parameter named twice
(twice in ``--grid``, in ``--grid`` and ``--set``, ...) is refused, naming both.

Paths (``--out``, ``--config``, ``--fmu-dir``) are relative to the current directory. The
defaults: ``--fmu-dir`` ``$SCARA_FMU_DIR``, else ``target/fmu``; ``--out``
``$SCARA_SWEEP_OUT``, else ``target/sweep`` (``cargo xtask sweep`` sets both variables to its
target directory's ``fmu`` and ``sweep``).

Parameter values (``--set``, ``--grid``, ``--uniform``, ``--normal``) take a unit suffix of
the parameter's unit or display units (``45deg``, ``70mm``; ``spec.quantity``). Legal but
almost surely unintended inputs get a ``warning: `` line on stderr before the run
(``guard_rails``).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

from . import studies
from . import system as systems
from .spec import (FMU_FILES, MODES, ParameterInfo, ParameterTable, Scenario, SpecError,
                   SweepSpec, fmt, is_bare, iter_table, parse_disturbance, parse_grid_values,
                   parse_pair, quantity, split_assignment)

#: The scalar keys of a config file and their types.
_SCALARS = {"fmu_dir": str, "out": str, "mode": str, "step": float, "stop": float,
            "samples": int, "seed": int, "scheduler": str, "workers": int,
            "batch_size": int, "resume": bool, "progress": bool, "shared_scale": bool,
            "engine": str, "master": str}
_TABLES = ("grid", "uniform", "normal", "set", "disturbance")
#: The program name in messages.
PROG = "python -m scara_sweep"
#: The default output directory (without ``$SCARA_SWEEP_OUT``).
DEFAULT_OUT = "target/sweep"


class _Once(argparse.Action):
    """Stores an option's value, refusing a second occurrence on the command line (naming
    both: ``--step 1e-3`` and ``--step 2e-3``)."""

    def __call__(self, parser, namespace, values, option_string=None):
        seen = namespace.__dict__.setdefault("_given", {})
        shown = str(option_string) if self.nargs == 0 else f"{option_string} {values}"
        if self.dest in seen:
            parser.error(f"{self.dest.replace('_', '-')} is given twice: {seen[self.dest]} "
                         f"and {shown} (give it once)")
        seen[self.dest] = shown
        # A flag (nargs=0) stores its const; an optional value (nargs="?") the value given,
        # else its const (argparse passes the const as the value).
        setattr(namespace, self.dest, self.const if self.nargs == 0 else values)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Parameter sweeps of the coupled ScaraPlant + ScaraController FMUs on Dask.",
        epilog="Grid and Monte-Carlo together: every grid point is crossed with every sample. "
               "Values take a unit suffix of the parameter (45deg, 70mm). Paths are relative "
               "to the current directory. Ctrl-C stops the sweep; the same command resumes it.")
    p.add_argument("--config", action=_Once, metavar="FILE.toml",
                   help="options as TOML keys (README)")
    p.add_argument("--fmu-dir", action=_Once, metavar="DIR",
                   help="holds ScaraPlant.fmu, ScaraController.fmu (default: $SCARA_FMU_DIR, "
                        "else target/fmu)")
    p.add_argument("--out", action=_Once, metavar="DIR",
                   help="output directory (default: $SCARA_SWEEP_OUT, else target/sweep)")
    p.add_argument("--grid", action="append", default=[], metavar="NAME=LO:HI:N",
                   help="N values from LO to HI inclusive (repeatable: cartesian product)")
    p.add_argument("--samples", action=_Once, type=int, metavar="N",
                   help="Monte-Carlo sample count")
    p.add_argument("--uniform", action="append", default=[], metavar="NAME=LO:HI")
    p.add_argument("--normal", action="append", default=[], metavar="NAME=MU,SIGMA")
    p.add_argument("--seed", action=_Once, type=int, metavar="S", help="numpy default_rng seed")
    p.add_argument("--mode", action=_Once, choices=["imc", "pid", "both"],
                   help="controller mode (default imc)")
    p.add_argument("--step", action=_Once, type=float, metavar="S",
                   help="communication step [s] (1e-3; one that does not divide the stop "
                        "time ends with a shorter step)")
    p.add_argument("--stop", action=_Once, type=float, metavar="S", help="stop time [s] (1.0)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a fixed parameter of every point (repeatable)")
    p.add_argument("--disturbance", action="append", default=[], metavar="tau1=V|tau2=V",
                   help="constant torque [N.m] added to the controller's torque")
    p.add_argument("--scheduler", action=_Once, metavar="ADDRESS",
                   help="an existing Dask scheduler")
    p.add_argument("--workers", action=_Once, type=int, metavar="N",
                   help="LocalCluster worker processes (default os.cpu_count())")
    p.add_argument("--batch-size", action=_Once, type=int, metavar="N", help="points per task")
    p.add_argument("--engine", action=_Once, choices=["native", "fmpy"],
                   help="native: every point through the Rust master, scara-master batch "
                        "(the default); fmpy: through FMPy's FMU2Slave")
    p.add_argument("--master", action=_Once, metavar="PATH",
                   help="the scara-master binary of the native engine (default: "
                        "$SCARA_MASTER)")
    p.add_argument("--no-resume", action=_Once, nargs=0, const=True, default=False,
                   help="replace an existing journal in --out instead of resuming it")
    p.add_argument("--no-progress", action=_Once, nargs=0, const=True, default=False,
                   help="no progress bar")
    p.add_argument("--shared-scale", action=_Once, nargs=0, const=True, default=False,
                   help="one colour scale for the IMC and PID heat maps (default: one each)")
    p.add_argument("--monte-carlo", action=_Once, nargs="?", type=int,
                   const=studies.MONTE_CARLO_SAMPLES, metavar="N",
                   help="the Monte-Carlo robustness study of docs/sweeps.md: N samples "
                        f"(default {studies.MONTE_CARLO_SAMPLES}) of the plant's m1, m2, f1 "
                        "(uniform) and l1, l2 (normal) against the nominal controller, IMC, "
                        f"seed {studies.MONTE_CARLO_SEED}, into monte-carlo/ of the default output "
                        "directory unless --out is given (python/scara_sweep/studies.py)")
    return p


@dataclass
class Entry:
    """A parameter given in a table: its kind (``grid``, ``uniform``, ``normal``, ``set``),
    its value as given (text or TOML value), where it was given (for messages) and whether
    that was the config file (which the command line may override)."""

    kind: str
    value: Any
    origin: str
    from_config: bool


_FLAG = {"grid": "--grid", "uniform": "--uniform", "normal": "--normal", "set": "--set"}


class Options:
    """The merged options (config file, then command line); the parameter values stay as
    given (``entries``) until ``spec_of`` reads them with the FMUs' units."""

    def __init__(self) -> None:
        self.fmu_dir: Optional[str] = None
        self.out: Optional[str] = None
        self.mode: str = "imc"
        self.step: float = 1e-3
        self.stop: float = 1.0
        self.samples: Optional[int] = None
        self.seed: Optional[int] = None
        self.scheduler: Optional[str] = None
        self.workers: Optional[int] = None
        self.batch_size: Optional[int] = None
        self.resume: bool = True
        self.progress: bool = True
        self.shared_scale: bool = False
        self.engine: str = "native"
        self.master: Optional[str] = None
        self.entries: dict[str, Entry] = {}
        self.disturbance: list[float] = [0.0, 0.0]
        self._disturbance_origin: dict[str, tuple[str, bool]] = {}

    def add_entry(self, kind: str, name: str, value: Any, origin: str,
                  from_config: bool) -> None:
        """Adds a parameter of table ``kind``; ``SpecError`` if it was named before on the
        command line (or twice in the config file), naming both places."""
        old = self.entries.get(name)
        if old is not None:
            if old.from_config and not from_config:
                del self.entries[name]
            else:
                raise SpecError(f"{name} is given twice: {old.origin} and {origin} "
                                "(give each parameter once)")
        self.entries[name] = Entry(kind, value, origin, from_config)

    def add_disturbance(self, text: str, origin: str, from_config: bool) -> None:
        j, v = parse_disturbance(text)
        name = f"tau{j + 1}"
        old = self._disturbance_origin.get(name)
        if old is not None and not (old[1] and not from_config):
            raise SpecError(f"the disturbance {name} is given twice: {old[0]} and {origin}")
        self._disturbance_origin[name] = (origin, from_config)
        self.disturbance[j] = v


def load_config(path: str | Path, opts: Options) -> None:
    """Reads a TOML config into ``opts`` (schema: python/README.md)."""
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SpecError(f"--config {path}: {e}") from None
    for key, value in data.items():
        k = key.replace("-", "_")
        if k in _SCALARS:
            ty = _SCALARS[k]
            if ty is float and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if not isinstance(value, ty) or (ty is int and isinstance(value, bool)):
                raise SpecError(f"--config {path}: {key} = {value!r}: expected {ty.__name__}")
            setattr(opts, k, value)
        elif k in _TABLES:
            for name, v in iter_table(value, f"--config {path}: {key}"):
                origin = f"{key} {name} = {v!r} in {path}"
                if k == "disturbance":
                    opts.add_disturbance(f"{name}={v}", origin, True)
                else:
                    opts.add_entry(k, name, v, origin, True)
        else:
            raise SpecError(f"--config {path}: unknown key {key!r} (expected one of "
                            f"{', '.join([*_SCALARS, *_TABLES])})")


def merge(args: argparse.Namespace) -> Options:
    """The options of ``args`` over those of ``args.config``."""
    opts = Options()
    if args.config:
        load_config(args.config, opts)
    for k in ("fmu_dir", "out", "mode", "step", "stop", "samples", "seed", "scheduler",
              "workers", "batch_size", "engine", "master"):
        v = getattr(args, k)
        if v is not None:
            setattr(opts, k, v)
    if args.no_resume:
        opts.resume = False
    if args.no_progress:
        opts.progress = False
    if args.shared_scale:
        opts.shared_scale = True
    for kind in ("grid", "uniform", "normal", "set"):
        flag = _FLAG[kind]
        for text in getattr(args, kind):
            name, value = split_assignment(text, flag)
            opts.add_entry(kind, name, value, f"{flag} {text}", False)
    for text in args.disturbance:
        opts.add_disturbance(text, f"--disturbance {text}", False)
    if args.monte_carlo is not None:
        monte_carlo(opts, args)
    if opts.mode not in ("imc", "pid", "both"):
        raise SpecError(f"mode {opts.mode!r}: expected imc, pid or both")
    if opts.engine not in ("native", "fmpy"):
        raise SpecError(f"engine {opts.engine!r}: expected native or fmpy")
    if opts.fmu_dir is None:
        opts.fmu_dir = os.environ.get("SCARA_FMU_DIR") or "target/fmu"
    if opts.out is None:
        opts.out = os.environ.get("SCARA_SWEEP_OUT") or DEFAULT_OUT
    return opts


def monte_carlo(opts: Options, args: argparse.Namespace) -> None:
    """``--monte-carlo N``: the study's parameters (``studies``) into ``opts``, N samples,
    its seed, IMC unless ``--mode`` is given, and ``OUT/monte-carlo`` as the output
    directory unless ``--out`` (or the config's ``out``) names one. ``SpecError`` with
    ``--samples`` or ``--seed`` on the command line (the study sets them)."""
    n = args.monte_carlo
    origin = f"--monte-carlo {n}"
    for flag in ("samples", "seed"):
        if getattr(args, flag) is not None:
            raise SpecError(f"{origin} sets --{flag} (the samples: --monte-carlo N); give "
                            f"no --{flag}")
    if n < 1:
        raise SpecError(f"{origin}: need N >= 1")
    for name, (lo, hi) in studies.MONTE_CARLO_UNIFORM.items():
        opts.add_entry("uniform", name, [lo, hi], origin, False)
    for name, (mu, sigma) in studies.MONTE_CARLO_NORMAL.items():
        opts.add_entry("normal", name, [mu, sigma], origin, False)
    opts.samples, opts.seed = n, studies.MONTE_CARLO_SEED
    if args.mode is None:
        opts.mode = "imc"
    if opts.out is None:
        base = os.environ.get("SCARA_SWEEP_OUT") or DEFAULT_OUT
        opts.out = str(Path(base) / studies.MONTE_CARLO_DIR)


def _reader(table: Optional[ParameterTable], name: str):
    """``number(text, what)`` for the values of ``name``: with its units if ``table`` knows
    the parameter, else plain numbers."""
    info = table.parameters.get(name) if table is not None else None

    def number(text: Any, what: str) -> float:
        if info is None:
            try:
                return float(text)
            except (TypeError, ValueError):
                raise SpecError(f"{what}: {text!r} is not a number") from None
        return quantity(info, text, what)
    return number


def spec_of(opts: Options, table: Optional[ParameterTable] = None) -> SweepSpec:
    """The ``SweepSpec`` of merged options (not validated yet); parameter values with a unit
    suffix are read with ``table``'s units (without ``table``, plain numbers only)."""
    grid: dict[str, list[float]] = {}
    uniform: dict[str, tuple[float, float]] = {}
    normal: dict[str, tuple[float, float]] = {}
    fixed: list[tuple[str, float]] = []
    for name, e in opts.entries.items():
        number = _reader(table, name)
        what = f"{_FLAG[e.kind]} {name}"
        if e.kind == "grid":
            grid[name] = parse_grid_values(e.value, what, number)
        elif e.kind == "uniform":
            uniform[name] = parse_pair(e.value, ":", what, number)
        elif e.kind == "normal":
            normal[name] = parse_pair(e.value, ",", what, number)
        else:
            fixed.append((name, number(e.value, what)))
    modes = tuple(MODES) if opts.mode == "both" else (opts.mode,)
    return SweepSpec(grid=grid, uniform=uniform, normal=normal,
                     samples=opts.samples, seed=opts.seed, modes=modes,
                     scenario=Scenario(step=opts.step, stop=opts.stop, fixed=tuple(fixed),
                                       disturbance=(opts.disturbance[0],
                                                    opts.disturbance[1])))


def _given_numbers(e: Entry) -> list[Any]:
    """The numbers as written in an entry: a value, a grid's LO and HI (or its list), the two
    numbers of a uniform or normal."""
    v = e.value
    if isinstance(v, (list, tuple)):
        return list(v)
    parts = str(v).split(":" if e.kind in ("grid", "uniform") else ",")
    if e.kind == "grid":
        parts = parts[:2]
    return parts if e.kind != "set" else [v]


def guard_rails(opts: Options, spec: SweepSpec, table: ParameterTable) -> list[str]:
    """The warnings (``warning: ...`` lines) for legal but almost surely unintended inputs:
    an angle (unit rad) given as a bare number with |v| > 2π; a step larger than a tenth of
    the run; a run that ends before the reference step (``controller.step_time``, fixed or
    its XML start, with the internal step reference)."""
    out: list[str] = []
    for name, e in opts.entries.items():
        info: Optional[ParameterInfo] = table.parameters.get(name)
        if info is None or info.unit != "rad":
            continue
        for text in _given_numbers(e):
            if not is_bare(text):
                continue
            v = float(text)
            if math.isfinite(v) and abs(v) > 2 * math.pi:
                out.append(f"warning: {name}={e.value}: {fmt(v)} rad = "
                           f"{round(math.degrees(v))}°; did you mean {fmt(v)}deg?")
    sc = spec.scenario
    if sc.step > sc.stop / 10:
        out.append(f"warning: --step {fmt(sc.step)} s is more than a tenth of the "
                   f"{fmt(sc.stop)} s run: the response is sampled too coarsely to measure")
    fixed = dict(sc.fixed)
    swept = set(spec.swept)

    def value(n: str) -> Optional[float]:
        full = f"controller.{n}"
        if full in swept:
            return None
        if full in fixed:
            return fixed[full]
        info = table.parameters.get(full)
        return info.start if info is not None else None

    step_time, reference = value("step_time"), value("reference")
    if step_time is not None and reference == 1.0 and sc.stop <= step_time:
        out.append(f"warning: --stop {fmt(sc.stop)} s ends before the reference step at "
                   f"controller.step_time = {fmt(step_time)} s: no step response to measure")
    return out


def parse(argv: Optional[Sequence[str]] = None) -> tuple[Options, SweepSpec]:
    """Parses and validates ``argv``, printing the guard rails' warnings to stderr; exits
    with status 2 (argparse usage error) if they do not make a sweep."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        opts = merge(args)
        fmu_dir = Path(opts.fmu_dir)
        missing = [f for f in FMU_FILES.values() if not (fmu_dir / f).is_file()]
        if missing:
            raise SpecError(f"--fmu-dir {fmu_dir}: no {', '.join(missing)}")
        try:  # the coupled system: ScaraRobot.ssp beside the archives (system.ssp_dir)
            systems.ssp_path(systems.ROBOT, fmu_dir)
        except systems.SspError as e:
            raise SpecError(f"--fmu-dir {fmu_dir}: {e}") from None
        table = ParameterTable.from_dir(fmu_dir)
        for name in opts.entries:
            table.check(name, _FLAG[opts.entries[name].kind])
        spec = spec_of(opts, table)
        spec.validate(table)
        if opts.workers is not None and opts.workers < 1:
            raise SpecError("--workers: need N >= 1")
        if opts.batch_size is not None and opts.batch_size < 1:
            raise SpecError("--batch-size: need N >= 1")
    except SpecError as e:
        parser.error(str(e))
    for line in guard_rails(opts, spec, table):
        print(line, file=sys.stderr)
    return opts, spec


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command: parse, run, print the summary. Returns the exit status: 0, 1 when no
    point succeeded or a batch failed on every try, 2 for a usage error (the native engine
    without its binary included), 130 after Ctrl-C."""
    from .execute import EngineError, SweepError, SweepInterrupted, run_sweep, summary_lines

    opts, spec = parse(argv)
    try:
        result = run_sweep(spec, opts.fmu_dir, opts.out, scheduler=opts.scheduler,
                           workers=opts.workers, batch_size=opts.batch_size,
                           resume=opts.resume, progress=opts.progress,
                           shared_scale=opts.shared_scale, engine=opts.engine,
                           master=opts.master)
    except SweepError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1 if isinstance(e, EngineError) else 2
    except SweepInterrupted as e:
        print(e, file=sys.stderr)
        # Everything is written (the journal fsynced, the parquet and summary closed) and our
        # cluster is down: exit now, without the interpreter's shutdown, where distributed's
        # exit hooks wait many seconds for the connections of the killed workers.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    for line in summary_lines(result):
        print(line)
    ok = int((result.df["status"] == "ok").sum())
    if ok == 0:
        print(f"{PROG}: error: no point succeeded: all {len(result.df)} runs failed (their "
              f"messages are in {result.paths.get('report', result.paths['journal'])})",
              file=sys.stderr)
        return 1
    return 0


def run() -> None:
    """The ``scara-sweep`` console script."""
    sys.exit(main())
