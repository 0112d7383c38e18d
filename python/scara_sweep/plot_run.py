"""The figure of one closed-loop run: ``python -m scara_sweep.plot_run RUN.csv FIGURE.png``.

``cargo xtask simulate --plot FIGURE.png`` runs it on the CSV of the run (``scara-master
closed-loop --out``): the columns ``time`` (s), ``theta1``, ``theta2`` (rad), ``tau1``,
``tau2`` (N.m, the torques the plant holds over the next step) and a reference per joint,
the first of these columns that the CSV has:

* ``trajectory.theta1_ref`` / ``trajectory.theta2_ref`` (a ``--trajectory`` run: the path's
  joint angles, which drive the controller's reference inputs);
* ``controller.theta1_ref_filtered`` / ``controller.theta2_ref_filtered`` (the internal
  step after the controller's reference filter 1/(Tr s + 1) under IMC, the raw step under
  PID: the reference the controller follows).

Two panels share the time axis: the angles and their references in degrees (the angles'
display unit, deg = rad * 180/pi), solid and dashed in one colour per joint; the torques in
N.m. The figure is drawn with the object-oriented Matplotlib API on the Agg canvas (no
display needed), 8 x 6 inches at 150 dpi (1200 x 900 pixels), saved without the ``Software``
metadata so that the same CSV gives the same bytes.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: Figure size (inches) and resolution: 1200 x 900 pixels.
SIZE = (8.0, 6.0)
DPI = 150

#: The reference columns of each joint, the first one present is drawn.
REFERENCES = {
    1: ("trajectory.theta1_ref", "controller.theta1_ref_filtered"),
    2: ("trajectory.theta2_ref", "controller.theta2_ref_filtered"),
}

DEG_PER_RAD = 180.0 / math.pi


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """Every column of the CSV at ``path`` as float arrays, by header name."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(v) for v in row] for row in reader if row]
    if not rows:
        raise ValueError(f"{path}: no rows")
    data = np.array(rows, dtype=float)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: {data.shape[1]} values per row, {len(header)} columns")
    return {name: data[:, k] for k, name in enumerate(header)}


def plotted_series(columns: dict[str, np.ndarray]) -> dict[str, tuple[str, np.ndarray]]:
    """What the figure draws against ``time``: label -> (unit, values in that unit).

    ``theta1``, ``theta2`` and each joint's reference (if the CSV has one, see the module
    documentation) in degrees; ``tau1``, ``tau2`` in N.m.
    """
    for needed in ("time", "theta1", "theta2", "tau1", "tau2"):
        if needed not in columns:
            raise ValueError(f"the CSV has no column {needed!r} (columns: {', '.join(columns)})")
    series: dict[str, tuple[str, np.ndarray]] = {}
    for joint in (1, 2):
        series[f"θ{joint}"] = ("deg", columns[f"theta{joint}"] * DEG_PER_RAD)
        ref = next((c for c in REFERENCES[joint] if c in columns), None)
        if ref is not None:
            series[f"θ{joint} reference ({ref})"] = ("deg", columns[ref] * DEG_PER_RAD)
    for joint in (1, 2):
        series[f"τ{joint}"] = ("N.m", columns[f"tau{joint}"])
    return series


def figure(columns: dict[str, np.ndarray], title: str | None = None) -> Figure:
    """The two-panel figure of a run's columns (angles with references above, torques below)."""
    time = columns["time"]
    series = plotted_series(columns)
    fig = Figure(figsize=SIZE, dpi=DPI)
    FigureCanvasAgg(fig)
    angles, torques = fig.subplots(2, 1, sharex=True)
    colours = {1: "tab:blue", 2: "tab:orange"}
    for label, (unit, values) in series.items():
        joint = 1 if label[1] == "1" else 2
        if unit == "deg":
            style = "--" if "reference" in label else "-"
            angles.plot(time, values, style, color=colours[joint], label=label, linewidth=1.2)
        else:
            torques.plot(time, values, "-", color=colours[joint], label=label, linewidth=1.2)
    angles.set_ylabel("joint angle (deg)")
    torques.set_ylabel("torque (N·m)")
    torques.set_xlabel("time (s)")
    for ax in (angles, torques):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    angles.set_title(title or "closed-loop run: joint angles and references, torques")
    fig.tight_layout()
    return fig


def plot_run(csv_path: Path, png_path: Path, title: str | None = None) -> Figure:
    """Draws the run of ``csv_path`` into ``png_path`` (its folder created); returns the figure."""
    fig = figure(read_columns(csv_path), title)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png_path, dpi=DPI, format="png", metadata={"Software": None})
    return fig


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m scara_sweep.plot_run",
        description="Draw one closed-loop run (the CSV of scara-master closed-loop --out): "
        "the joint angles with their references (deg) and the torques (N.m) against time.",
    )
    parser.add_argument("csv", type=Path, help="the run's CSV (time,theta1,theta2,tau1,tau2,...)")
    parser.add_argument("png", type=Path, help="the figure to write (PNG)")
    parser.add_argument("--title", help="the figure's title")
    args = parser.parse_args(argv)
    try:
        plot_run(args.csv, args.png, args.title)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
