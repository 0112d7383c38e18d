"""``python -m scara_sweep``: the command line (options documented in python/README.md).

A ``--config FILE.toml`` gives the same options as keys; the command line overrides its
scalars and extends (or, for the same parameter name, overrides) its tables.
"""

from __future__ import annotations

import argparse
import os
import sys
import tomllib
from pathlib import Path
from typing import Any, Optional, Sequence

from .spec import (FMU_FILES, MODES, ParameterTable, Scenario, SpecError, SweepSpec,
                   iter_table, parse_disturbance, parse_grid_values, parse_pair,
                   split_assignment)

#: The scalar keys of a config file and their types.
_SCALARS = {"fmu_dir": str, "out": str, "mode": str, "step": float, "stop": float,
            "samples": int, "seed": int, "scheduler": str, "workers": int,
            "batch_size": int, "resume": bool, "progress": bool}
_TABLES = ("grid", "uniform", "normal", "set", "disturbance")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m scara_sweep",
        description="Parameter sweeps of the coupled ScaraPlant + ScaraController FMUs on Dask.",
        epilog="Grid and Monte-Carlo together: every grid point is crossed with every sample.")
    p.add_argument("--config", metavar="FILE.toml", help="options as TOML keys (README)")
    p.add_argument("--fmu-dir", metavar="DIR",
                   help="holds ScaraPlant.fmu, ScaraController.fmu (default: $SCARA_FMU_DIR, "
                        "else target/fmu)")
    p.add_argument("--out", metavar="DIR", help="output directory (default target/sweep)")
    p.add_argument("--grid", action="append", default=[], metavar="NAME=LO:HI:N",
                   help="N values from LO to HI inclusive (repeatable: cartesian product)")
    p.add_argument("--samples", type=int, metavar="N", help="Monte-Carlo sample count")
    p.add_argument("--uniform", action="append", default=[], metavar="NAME=LO:HI")
    p.add_argument("--normal", action="append", default=[], metavar="NAME=MU,SIGMA")
    p.add_argument("--seed", type=int, metavar="S", help="numpy default_rng seed")
    p.add_argument("--mode", choices=["imc", "pid", "both"], help="controller mode (default imc)")
    p.add_argument("--step", type=float, metavar="S", help="communication step [s] (1e-3)")
    p.add_argument("--stop", type=float, metavar="S", help="stop time [s] (1.0)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a fixed parameter of every point (repeatable)")
    p.add_argument("--disturbance", action="append", default=[], metavar="tau1=V|tau2=V",
                   help="constant torque [N.m] added to the controller's torque")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler")
    p.add_argument("--workers", type=int, metavar="N",
                   help="LocalCluster worker processes (default os.cpu_count())")
    p.add_argument("--batch-size", type=int, metavar="N", help="points per task")
    p.add_argument("--no-resume", action="store_true",
                   help="truncate an existing journal instead of resuming it")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


class Options:
    """The merged options (config file, then command line)."""

    def __init__(self) -> None:
        self.fmu_dir: Optional[str] = None
        self.out: str = "target/sweep"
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
        self.grid: dict[str, list[float]] = {}
        self.uniform: dict[str, tuple[float, float]] = {}
        self.normal: dict[str, tuple[float, float]] = {}
        self.fixed: dict[str, float] = {}
        self.disturbance: list[float] = [0.0, 0.0]

    def add_table(self, kind: str, name: str, value: Any, what: str) -> None:
        if kind == "grid":
            self.grid.pop(name, None)
            self.grid[name] = parse_grid_values(value, f"{what} {name}")
        elif kind == "uniform":
            self.uniform.pop(name, None)
            self.uniform[name] = parse_pair(value, ":", f"{what} {name}")
        elif kind == "normal":
            self.normal.pop(name, None)
            self.normal[name] = parse_pair(value, ",", f"{what} {name}")
        elif kind == "set":
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise SpecError(f"{what} {name}: {value!r} is not a number") from None
            self.fixed.pop(name, None)
            self.fixed[name] = v
        elif kind == "disturbance":
            j, v = parse_disturbance(f"{name}={value}")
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
                opts.add_table(k, name, v, f"--config {path}: {key}")
        else:
            raise SpecError(f"--config {path}: unknown key {key!r} (expected one of "
                            f"{', '.join([*_SCALARS, *_TABLES])})")


def merge(args: argparse.Namespace) -> Options:
    """The options of ``args`` over those of ``args.config``."""
    opts = Options()
    if args.config:
        load_config(args.config, opts)
    for k in ("fmu_dir", "out", "mode", "step", "stop", "samples", "seed", "scheduler",
              "workers", "batch_size"):
        v = getattr(args, k)
        if v is not None:
            setattr(opts, k, v)
    if args.no_resume:
        opts.resume = False
    if args.no_progress:
        opts.progress = False
    for text in args.grid:
        opts.add_table("grid", *split_assignment(text, "--grid"), "--grid")
    for text in args.uniform:
        opts.add_table("uniform", *split_assignment(text, "--uniform"), "--uniform")
    for text in args.normal:
        opts.add_table("normal", *split_assignment(text, "--normal"), "--normal")
    for text in args.set:
        opts.add_table("set", *split_assignment(text, "--set"), "--set")
    for text in args.disturbance:
        j, v = parse_disturbance(text)
        opts.disturbance[j] = v
    if opts.mode not in ("imc", "pid", "both"):
        raise SpecError(f"mode {opts.mode!r}: expected imc, pid or both")
    if opts.fmu_dir is None:
        opts.fmu_dir = os.environ.get("SCARA_FMU_DIR") or "target/fmu"
    return opts


def spec_of(opts: Options) -> SweepSpec:
    """The ``SweepSpec`` of merged options (not validated yet)."""
    modes = tuple(MODES) if opts.mode == "both" else (opts.mode,)
    return SweepSpec(grid=opts.grid, uniform=opts.uniform, normal=opts.normal,
                     samples=opts.samples, seed=opts.seed, modes=modes,
                     scenario=Scenario(step=opts.step, stop=opts.stop,
                                       fixed=tuple(opts.fixed.items()),
                                       disturbance=(opts.disturbance[0],
                                                    opts.disturbance[1])))


def parse(argv: Optional[Sequence[str]] = None) -> tuple[Options, SweepSpec]:
    """Parses and validates ``argv``; exits with status 2 (argparse usage error) if they do
    not make a sweep."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        opts = merge(args)
        spec = spec_of(opts)
        fmu_dir = Path(opts.fmu_dir)
        missing = [f for f in FMU_FILES.values() if not (fmu_dir / f).is_file()]
        if missing:
            raise SpecError(f"--fmu-dir {fmu_dir}: no {', '.join(missing)}")
        spec.validate(ParameterTable.from_dir(fmu_dir))
        if opts.workers is not None and opts.workers < 1:
            raise SpecError("--workers: need N >= 1")
        if opts.batch_size is not None and opts.batch_size < 1:
            raise SpecError("--batch-size: need N >= 1")
    except SpecError as e:
        parser.error(str(e))
    return opts, spec


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command: parse, run, print the summary. Returns the exit status."""
    from .execute import SweepError, run_sweep, summary_lines

    opts, spec = parse(argv)
    try:
        result = run_sweep(spec, opts.fmu_dir, opts.out, scheduler=opts.scheduler,
                           workers=opts.workers, batch_size=opts.batch_size,
                           resume=opts.resume, progress=opts.progress)
    except SweepError as e:
        print(f"python -m scara_sweep: error: {e}", file=sys.stderr)
        return 2
    for line in summary_lines(result):
        print(line)
    return 0


def run() -> None:
    """The ``scara-sweep`` console script."""
    sys.exit(main())
