"""Report of a parameter sweep of the SCARA closed loop: Markdown summary and figures.

The sweep driver produces one DataFrame row per (point, mode) with the swept
parameter values, a status and the step-response metrics of both joints.  This
module turns that table into something a reader can judge at a glance:

* ``summary.md`` -- what was swept, how many points succeeded or failed per
  controller mode, the failed points, min / median / max of every metric per
  mode and, for two-parameter grids, the best and worst points;
* figures of the four headline metrics: for a one-parameter grid, the metric
  against the parameter (a line per mode); for a two-parameter grid, heat maps,
  IMC and PID side by side, each panel with its own colour scale (its mode's
  minimum to maximum; ``shared_scale`` gives both one scale); for Monte-Carlo
  runs and every other sweep, histograms of both modes overlaid.

Figures are drawn with the object-oriented Matplotlib API on the Agg canvas
(no pyplot, so no global state and no display needed), at a fixed size and
200 dpi, and saved without the ``Software`` metadata so that the same input
gives byte-identical PNG files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import MaxNLocator

__all__ = [
    "METRICS",
    "FIGURE_METRICS",
    "Metric",
    "write_report",
    "heatmap_figure",
    "curve_figure",
    "curve_data",
    "grid_matrix",
    "grid_status",
    "swept_parameters",
    "is_grid",
    "modes_of",
]

DPI = 200
#: Figure size in inches: 11 in x 200 dpi = 2200 px wide, 4.6 in -> 920 px high.
FIGSIZE = (11.0, 4.6)
PNG_METADATA = {"Software": None}

STATUS_OK = 0
STATUS_FAILED = 1
STATUS_MISSING = 2

FAILED_COLOUR = "#6e6e6e"
NOT_SETTLED_COLOUR = "#c8c8c8"
MISSING_COLOUR = "#ffffff"
MODE_COLOURS = {"imc": "#1f77b4", "pid": "#d62728"}
MAX_FAILED_LISTED = 20
MAX_ANNOTATED_CELLS = 144
MAX_TICKS = 16


@dataclass(frozen=True)
class Metric:
    """A metric column and how it is shown: data are SI (s, rad), display is ms / deg."""

    column: str
    label: str
    unit: str
    scale: float

    @property
    def header(self) -> str:
        """Label with its display unit, e.g. ``settling time joint 1 [ms]``."""
        return f"{self.label} [{self.unit}]"


def _metrics() -> dict[str, Metric]:
    """All metric columns of the schema with their display unit and factor from SI."""
    out: dict[str, Metric] = {}
    for j in (1, 2):
        for base, label, unit, scale in (
            ("rise_time", "rise time", "ms", 1e3),
            ("settling_time", "settling time", "ms", 1e3),
            ("overshoot", "overshoot", "%", 1.0),
            ("max_deviation", "max |θ%d|" % j, "deg", 180.0 / math.pi),
            ("peak_torque", "peak |τ%d|" % j, "N·m", 1.0),
            ("final_error", "final error", "deg", 180.0 / math.pi),
        ):
            name = f"{base}_{j}"
            text = label if "%" in label or "θ" in label or "τ" in label else f"{label} joint {j}"
            out[name] = Metric(name, text, unit, scale)
    return out


METRICS: dict[str, Metric] = _metrics()
#: The four metrics that get a heat map / histogram each.
FIGURE_METRICS: tuple[str, ...] = ("overshoot_1", "settling_time_1", "max_deviation_2", "peak_torque_1")


# --------------------------------------------------------------------------- #
# Table helpers (pure functions, tested directly)
# --------------------------------------------------------------------------- #


def swept_parameters(df: pd.DataFrame, sweep: Any = None) -> list[str]:
    """Names of the swept parameters.

    ``sweep.parameters`` wins when present (it is the authoritative list); else
    the schema puts them between the ``mode`` and ``status`` columns.
    """
    params = getattr(sweep, "parameters", None)
    if params:
        names = [p if isinstance(p, str) else str(getattr(p, "name", p)) for p in params]
        return [n for n in names if n in df.columns] or names
    cols = list(df.columns)
    try:
        return cols[cols.index("mode") + 1 : cols.index("status")]
    except ValueError:
        return []


def modes_of(df: pd.DataFrame) -> list[str]:
    """Modes present, IMC then PID first (the paper's order), then any other sorted."""
    present = [str(m) for m in pd.unique(df["mode"])] if "mode" in df.columns else []
    known = [m for m in ("imc", "pid") if m in present]
    return known + sorted(m for m in present if m not in known)


def is_grid(df: pd.DataFrame, params: Sequence[str], sweep: Any = None) -> bool:
    """True when the points form a full Cartesian grid of the parameters' values.

    A Monte-Carlo sweep says so with ``sweep.samples > 0``; otherwise the points
    are a grid when every combination of the distinct values occurs exactly once,
    which random samples of two or more parameters practically never satisfy.
    """
    samples = getattr(sweep, "samples", 0) or 0
    try:
        if int(samples) > 0:
            return False
    except (TypeError, ValueError):
        pass
    if not params or df.empty:
        return False
    points = df.drop_duplicates("point") if "point" in df.columns else df
    combos = points[list(params)].drop_duplicates()
    n_values = [points[p].nunique(dropna=False) for p in params]
    return len(combos) == len(points) and int(np.prod(n_values)) == len(combos)


def _numeric(series: pd.Series) -> np.ndarray:
    """Float array of a column; None / text become NaN (settling None -> NaN)."""
    return pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)


def _axis_values(df: pd.DataFrame, column: str) -> np.ndarray:
    """Sorted distinct values of a parameter over all modes, so panels share axes."""
    return np.array(sorted(pd.unique(df[column].dropna())))


def grid_matrix(
    df: pd.DataFrame, mode: str, metric: str, x: str, y: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Metric of one mode on the (x, y) grid, in the data's units (SI).

    Returns ``(xs, ys, Z)``: ``xs`` and ``ys`` the sorted distinct values of the
    two parameters over the whole DataFrame (all modes, so panels align) and
    ``Z[i, j]`` the metric at ``y == ys[i]`` and ``x == xs[j]``; NaN where the
    point is missing, failed or the metric is undefined (never settled).
    The heat maps draw exactly this matrix (times the display factor).
    """
    xs = _axis_values(df, x)
    ys = _axis_values(df, y)
    z = np.full((len(ys), len(xs)), np.nan)
    sub = df[df["mode"] == mode]
    if "status" in sub.columns:
        sub = sub[sub["status"] == "ok"]
    xi = np.searchsorted(xs, sub[x].to_numpy())
    yi = np.searchsorted(ys, sub[y].to_numpy())
    z[yi, xi] = _numeric(sub[metric])
    return xs, ys, z


def grid_status(df: pd.DataFrame, mode: str, x: str, y: str) -> np.ndarray:
    """Status of each grid cell of one mode: 0 ok, 1 failed, 2 no row (same layout as grid_matrix)."""
    xs = _axis_values(df, x)
    ys = _axis_values(df, y)
    s = np.full((len(ys), len(xs)), STATUS_MISSING, dtype=int)
    sub = df[df["mode"] == mode]
    xi = np.searchsorted(xs, sub[x].to_numpy())
    yi = np.searchsorted(ys, sub[y].to_numpy())
    ok = (sub["status"] == "ok").to_numpy() if "status" in sub.columns else np.ones(len(sub), bool)
    s[yi, xi] = np.where(ok, STATUS_OK, STATUS_FAILED)
    return s


# --------------------------------------------------------------------------- #
# Markdown summary
# --------------------------------------------------------------------------- #


def _fmt(v: Any) -> str:
    """Compact number for tables: 4 significant digits, '—' for undefined."""
    if v is None:
        return "—"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(f):
        return "—"
    return f"{f:.4g}"


def _md_cell(text: Any) -> str:
    """Text safe inside a Markdown table cell (no pipes, no line breaks)."""
    return str(text).replace("|", "\\|").replace("\r", " ").replace("\n", " ").strip()


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """Markdown pipe table lines."""
    lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
    return lines


def _derived_description(df: pd.DataFrame, sweep: Any, params: Sequence[str], grid: bool) -> list[str]:
    """What was swept, from the DataFrame and whatever scenario attributes ``sweep`` has."""
    points = df.drop_duplicates("point") if "point" in df.columns else df
    lines = ["## What was swept", ""]
    kind = "grid" if grid else "Monte-Carlo / scattered points"
    lines.append(f"- {len(points)} points ({kind}), modes: {', '.join(m.upper() for m in modes_of(df))}")
    rows = []
    for p in params:
        vals = pd.to_numeric(points[p], errors="coerce")
        distinct = sorted(pd.unique(points[p].dropna()))
        if grid and len(distinct) <= 12:
            spread = ", ".join(_fmt(v) for v in distinct)
        else:
            spread = f"median {_fmt(vals.median())}, std {_fmt(vals.std())}"
        rows.append([p, len(distinct), _fmt(vals.min()), _fmt(vals.max()), spread])
    lines += [""] + _table(["parameter", "distinct values", "min", "max", "values / distribution"], rows)
    scenario = []
    for attr in ("scenario", "step", "stop", "step_size", "fixed", "disturbance", "samples", "seed"):
        value = getattr(sweep, attr, None)
        if value is not None and not callable(value):
            scenario.append(f"- {attr}: `{value!r}`")
    if scenario:
        lines += ["", "Scenario:", ""] + scenario
    return lines


def _param_text(row: pd.Series, params: Sequence[str]) -> str:
    """``name=value`` list of a point's parameters."""
    return ", ".join(f"{p}={_fmt(row[p])}" for p in params)


def _best_worst(df: pd.DataFrame, params: Sequence[str]) -> list[str]:
    """Best and worst point per mode by settling time of joint 1 and by max |θ2|."""
    lines = ["## Best and worst points", ""]
    rows = []
    for mode in modes_of(df):
        sub = df[(df["mode"] == mode) & (df["status"] == "ok")]
        for col in ("settling_time_1", "max_deviation_2"):
            if col not in sub.columns:
                continue
            m = METRICS[col]
            vals = pd.Series(_numeric(sub[col]), index=sub.index).dropna()
            if vals.empty:
                rows.append([mode.upper(), m.header, "—", "—"])
                continue
            best, worst = sub.loc[vals.idxmin()], sub.loc[vals.idxmax()]
            note = ""
            if col == "settling_time_1":
                unsettled = len(sub) - len(vals)
                note = f" ({unsettled} ok points never settled)" if unsettled else ""
            rows.append([
                mode.upper(),
                m.header,
                f"{_fmt(vals.min() * m.scale)} at {_param_text(best, params)}",
                f"{_fmt(vals.max() * m.scale)} at {_param_text(worst, params)}{note}",
            ])
    return lines + _table(["mode", "metric", "best (lowest)", "worst (highest)"], rows)


#: The quantiles of a Monte-Carlo sweep's summary [%].
QUANTILES: tuple[float, ...] = (1.0, 5.0, 50.0, 95.0, 99.0)


def _per_mode_tables(df: pd.DataFrame, columns: Sequence[str],
                     stats: Callable[[np.ndarray], Sequence[float]]) -> list[str]:
    """One table per mode over its ok points: per metric (in its display unit), ``stats`` of
    its finite values (one cell per name of ``columns``; empty cells when it has none) and
    how many of the points have it defined."""
    header = ["metric [unit]", *columns, "defined"]
    lines: list[str] = []
    for mode in modes_of(df):
        sub = df[(df["mode"] == mode) & (df["status"] == "ok")]
        rows = []
        for name, m in METRICS.items():
            if name not in sub.columns:
                continue
            v = _numeric(sub[name]) * m.scale
            fin = v[np.isfinite(v)]
            cells = stats(fin) if fin.size else [None] * len(columns)
            rows.append([m.header, *(_fmt(c) for c in cells), f"{fin.size}/{len(sub)}"])
        lines += [f"### {mode.upper()}", ""] + _table(header, rows) + [""]
    return lines


def _quantiles(df: pd.DataFrame) -> list[str]:
    """The spread of every metric per mode (ok points, defined values), for sweeps that are
    no grid (Monte-Carlo): the ``QUANTILES`` (numpy's linear interpolation), which a
    table of min/median/max and a histogram do not give for 10⁶ points."""
    return ["## Quantiles per mode (ok points)", ""] + _per_mode_tables(
        df, [f"p{q:g}" for q in QUANTILES], lambda fin: np.percentile(fin, QUANTILES))


def _summary(df: pd.DataFrame, sweep: Any, params: list[str], grid: bool) -> str:
    """Markdown text of summary.md."""
    lines = ["# Sweep report", ""]
    describe = getattr(sweep, "markdown", None)
    if callable(describe):
        lines += ["## What was swept", "", str(describe()).strip()]
        lines += ["", f"Swept parameters: {', '.join(f'`{p}`' for p in params)}"]
    else:
        lines += _derived_description(df, sweep, params, grid)

    lines += ["", "## Points per mode", ""]
    rows = []
    for mode in modes_of(df):
        sub = df[df["mode"] == mode]
        ok = int((sub["status"] == "ok").sum())
        rows.append([mode.upper(), ok, len(sub) - ok, len(sub)])
    lines += _table(["mode", "ok", "failed", "total"], rows)

    failed = df[df["status"] != "ok"]
    lines += ["", f"## Failed points ({len(failed)})", ""]
    if failed.empty:
        lines.append("None.")
    else:
        shown = failed.sort_values(["point", "mode"], kind="stable").head(MAX_FAILED_LISTED)
        rows = [
            [int(r["point"]), str(r["mode"]).upper()] + [_fmt(r[p]) for p in params] + [r.get("message", "")]
            for _, r in shown.iterrows()
        ]
        lines += _table(["point", "mode", *params, "message"], rows)
        if len(failed) > MAX_FAILED_LISTED:
            lines += ["", f"… and {len(failed) - MAX_FAILED_LISTED} more."]

    lines += ["", "## Metrics per mode (ok points)", ""]
    lines += _per_mode_tables(df, ["min", "median", "max"],
                              lambda fin: [np.min(fin), np.median(fin), np.max(fin)])
    lines.append("Undefined values: settling time of a response that never settles, "
                 "deviation of a joint that has a step, and every metric of a failed point.")

    if not grid:
        lines += [""] + _quantiles(df)

    if grid and len(params) == 2:
        lines += [""] + _best_worst(df, params)
    return "\n".join(lines).rstrip() + "\n"


# --------------------------------------------------------------------------- #
# Figures
# --------------------------------------------------------------------------- #


def _new_figure() -> Figure:
    """Fixed-size figure on an Agg canvas (no pyplot, no global figure registry)."""
    fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    """Save reproducibly: fixed dpi, no Software metadata, no tight bbox (keeps the pixel size)."""
    fig.savefig(path, dpi=DPI, format="png", metadata=PNG_METADATA)
    return path


def _tick_positions(n: int) -> np.ndarray:
    """At most MAX_TICKS evenly spread indices so labels of big grids stay legible."""
    if n <= MAX_TICKS:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, MAX_TICKS).round().astype(int))


def _limits(values: np.ndarray) -> tuple[float, float]:
    """Colour limits: the finite values' min and max (widened by 0.5 if equal; 0..1 if none)."""
    finite = values[np.isfinite(values)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if vmin == vmax:
        vmin, vmax = vmin - 0.5, vmax + 0.5
    return vmin, vmax


def heatmap_figure(df: pd.DataFrame, metric: Metric, x: str, y: str,
                   shared_scale: bool = False) -> Figure:
    """One heat map figure: a panel per mode, special cells for failed / not settled, and a
    colour scale per panel from that mode's own minimum to maximum (its own colour bar), or
    with ``shared_scale`` one scale over both modes (one colour bar)."""
    modes = modes_of(df)
    mats = {m: grid_matrix(df, m, metric.column, x, y) for m in modes}
    stats = {m: grid_status(df, m, x, y) for m in modes}
    scaled = {m: mats[m][2] * metric.scale for m in modes}
    if shared_scale:
        both = np.concatenate([scaled[m].ravel() for m in modes]) if modes else np.array([])
        limits = {m: _limits(both) for m in modes}
    else:
        limits = {m: _limits(scaled[m].ravel()) for m in modes}

    fig = _new_figure()
    axes = fig.subplots(1, max(len(modes), 1), squeeze=False)[0]
    cmap = "viridis"
    image = None
    any_failed = any_unsettled = any_missing = False
    for ax, mode in zip(axes, modes):
        xs, ys, _ = mats[mode]
        z = scaled[mode]
        vmin, vmax = limits[mode]
        status = stats[mode]
        image = ax.imshow(
            np.ma.masked_invalid(z), origin="lower", aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax,
            interpolation="nearest",
        )
        # Cells without a colour: failed (hatched dark grey), ok but undefined
        # (light grey, "not settled" for settling time), no row at all (white).
        for (i, j), s in np.ndenumerate(status):
            if s == STATUS_OK and np.isfinite(z[i, j]):
                continue
            if s == STATUS_FAILED:
                face, hatch, any_failed = FAILED_COLOUR, "///", True
            elif s == STATUS_MISSING:
                face, hatch, any_missing = MISSING_COLOUR, None, True
            else:
                face, hatch, any_unsettled = NOT_SETTLED_COLOUR, None, True
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor=face, edgecolor="white",
                                   hatch=hatch, linewidth=0.5))
        if z.size <= MAX_ANNOTATED_CELLS:
            mid = 0.5 * (vmin + vmax)
            for (i, j), v in np.ndenumerate(z):
                if np.isfinite(v):
                    ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=8,
                            color="black" if v > mid else "white")
        tx, ty = _tick_positions(len(xs)), _tick_positions(len(ys))
        ax.set_xticks(tx, [f"{xs[k]:.4g}" for k in tx], rotation=45 if len(xs) > 6 else 0, fontsize=7)
        ax.set_yticks(ty, [f"{ys[k]:.4g}" for k in ty], fontsize=7)
        ax.set_xlim(-0.5, len(xs) - 0.5)
        ax.set_ylim(-0.5, len(ys) - 0.5)
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(mode.upper())
        if not shared_scale:
            bar = fig.colorbar(image, ax=ax, shrink=0.9)
            bar.set_label(f"{mode.upper()} {metric.header}", fontsize=8)
    if shared_scale and image is not None:
        bar = fig.colorbar(image, ax=list(axes), shrink=0.9)
        bar.set_label(metric.header)
    handles = []
    if any_unsettled:
        text = "not settled" if metric.column.startswith("settling_time") else "undefined"
        handles.append(Patch(facecolor=NOT_SETTLED_COLOUR, label=text))
    if any_failed:
        handles.append(Patch(facecolor=FAILED_COLOUR, hatch="///", label="failed"))
    if any_missing:
        handles.append(Patch(facecolor=MISSING_COLOUR, edgecolor="black", label="no data"))
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8)
    scale = "one colour scale" if shared_scale else "a colour scale per panel"
    fig.suptitle(f"{metric.header} over {x} × {y} ({scale})")
    return fig


def _heatmap(df: pd.DataFrame, metric: Metric, x: str, y: str, path: Path,
             shared_scale: bool = False) -> Path:
    return _save(heatmap_figure(df, metric, x, y, shared_scale), path)


def curve_data(df: pd.DataFrame, mode: str, metric: str, x: str) -> tuple[np.ndarray, np.ndarray]:
    """A one-parameter grid's ``(xs, values)`` of one mode, sorted by the parameter, in the
    data's units (SI); NaN for a failed point or an undefined metric (a gap in the line)."""
    sub = df[df["mode"] == mode].sort_values(x, kind="stable")
    v = _numeric(sub[metric])
    if "status" in sub.columns:
        v = np.where((sub["status"] == "ok").to_numpy(), v, np.nan)
    return sub[x].to_numpy(dtype=float), v


def curve_figure(df: pd.DataFrame, metric: Metric, x: str) -> Figure:
    """The metric against the one swept parameter ``x``: a line per mode (markers at the
    points; a gap where a point failed or the metric is undefined)."""
    fig = _new_figure()
    ax = fig.subplots()
    for k, mode in enumerate(modes_of(df)):
        colour = MODE_COLOURS.get(mode, f"C{k + 2}")
        xs, v = curve_data(df, mode, metric.column, x)
        sub = df[df["mode"] == mode]
        failed = int((sub["status"] != "ok").sum()) if "status" in sub.columns else 0
        undefined = int(np.isnan(v).sum()) - failed
        extra = []
        if undefined:
            extra.append(f"{undefined} {'not settled' if metric.column.startswith('settling') else 'undefined'}")
        if failed:
            extra.append(f"{failed} failed")
        suffix = f" ({', '.join(extra)})" if extra else ""
        ax.plot(xs, v * metric.scale, marker="o", markersize=3, color=colour,
                label=f"{mode.upper()}{suffix}")
    ax.set_xlabel(x)
    ax.set_ylabel(metric.header)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle(f"{metric.header} against {x}")
    return fig


def _histogram(df: pd.DataFrame, metric: Metric, path: Path) -> Path:
    """Overlaid histograms of one metric per mode (shared bins) with a median line each."""
    modes = modes_of(df)
    data: dict[str, np.ndarray] = {}
    undefined: dict[str, int] = {}
    failed: dict[str, int] = {}
    for mode in modes:
        sub = df[df["mode"] == mode]
        ok = sub[sub["status"] == "ok"]
        v = _numeric(ok[metric.column]) * metric.scale if metric.column in ok.columns else np.array([])
        data[mode] = v[np.isfinite(v)]
        undefined[mode] = int(len(ok) - data[mode].size)
        failed[mode] = int(len(sub) - len(ok))
    allv = np.concatenate(list(data.values())) if data else np.array([])
    if allv.size:
        lo, hi = float(allv.min()), float(allv.max())
        if lo == hi:
            lo, hi = lo - 0.5, hi + 0.5
        bins = np.histogram_bin_edges(allv, bins=min(30, max(5, int(math.sqrt(allv.size)) + 1)), range=(lo, hi))
    else:
        bins = np.linspace(0.0, 1.0, 6)

    fig = _new_figure()
    ax = fig.subplots()
    for k, mode in enumerate(modes):
        colour = MODE_COLOURS.get(mode, f"C{k + 2}")
        v = data[mode]
        extra = []
        if undefined[mode]:
            extra.append(f"{undefined[mode]} {'not settled' if metric.column.startswith('settling') else 'undefined'}")
        if failed[mode]:
            extra.append(f"{failed[mode]} failed")
        suffix = f" ({', '.join(extra)})" if extra else ""
        ax.hist(v, bins=bins, color=colour, alpha=0.45, edgecolor=colour, label=f"{mode.upper()}, n={v.size}{suffix}")
        if v.size:
            med = float(np.median(v))
            ax.axvline(med, color=colour, linestyle="--", linewidth=1.5,
                       label=f"{mode.upper()} median {med:.4g} {metric.unit}")
    ax.set_xlabel(metric.header)
    ax.set_ylabel("points")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle(f"Distribution of {metric.header}")
    return _save(fig, path)


# --------------------------------------------------------------------------- #
# Entry point
# --------------------------------------------------------------------------- #


def write_report(df: pd.DataFrame, sweep: Any, out_dir: Path,
                 shared_scale: bool = False, figures: bool = True) -> list[Path]:
    """Write summary.md and the figures of a sweep into ``out_dir``; return the paths written.

    ``sweep`` is duck-typed: ``parameters`` (list of names), ``samples``
    (> 0 for Monte-Carlo) and ``markdown()`` (Markdown) are used when present;
    ``None`` is accepted and everything is derived from ``df``.
    One-parameter grids get curves ``curve_<metric>.png`` (the metric against the
    parameter, a line per mode); two-parameter grids get heat maps
    ``heatmap_<metric>.png`` (a colour scale per mode, or one with ``shared_scale``);
    every other sweep (Monte-Carlo, three or more parameters) gets histograms
    ``hist_<metric>.png``. ``figures=False``: the summary only.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    df = df.reset_index(drop=True)
    params = swept_parameters(df, sweep)
    grid = is_grid(df, params, sweep)

    written: list[Path] = []
    summary = out_dir / "summary.md"
    summary.write_text(_summary(df, sweep, params, grid), encoding="utf-8")
    written.append(summary)

    for name in FIGURE_METRICS if figures else ():
        metric = METRICS[name]
        if name not in df.columns:
            continue
        if grid and len(params) == 1:
            written.append(_save(curve_figure(df, metric, params[0]), out_dir / f"curve_{name}.png"))
        elif grid and len(params) == 2:
            written.append(_heatmap(df, metric, params[0], params[1],
                                    out_dir / f"heatmap_{name}.png", shared_scale))
        else:
            written.append(_histogram(df, metric, out_dir / f"hist_{name}.png"))
    return written
