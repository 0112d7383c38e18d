"""The figure of `cargo xtask simulate --plot FILE.png` (``python -m scara_sweep.plot_run CSV
PNG``, python/scara_sweep/plot_run.py): a valid PNG of the documented size, and what it draws
is the CSV's columns (angles and references in degrees, torques in N.m), the references
taken from the trajectory's columns when the CSV has them, else from the controller's
filtered reference.

The CSVs are written here, in the format of ``scara-master closed-loop --out`` (header
``time,theta1,theta2,tau1,tau2`` and the recorded columns), with values that are no
physical run: only what is drawn against what is written is checked.
"""

from __future__ import annotations

import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scara_sweep import plot_run

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def write_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    names = list(columns)
    rows = zip(*(columns[n] for n in names))
    path.write_text(",".join(names) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))


def a_run(references: list[str]) -> dict[str, np.ndarray]:
    """Columns of a made-up run: 0 to 1 s in 1 ms steps, each column a different curve."""
    t = np.linspace(0.0, 1.0, 1001)
    columns = {
        "time": t,
        "theta1": 0.5 * (1.0 - np.exp(-t / 0.02)),
        "theta2": 0.1 * np.sin(6.0 * t),
        "tau1": 0.3 * np.exp(-t / 0.05),
        "tau2": -0.02 * np.cos(3.0 * t),
    }
    for k, name in enumerate(references):
        columns[name] = (k + 1) * 0.25 * (t >= 0.1) + 0.01 * t
    return columns


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from the PNG's IHDR chunk, after checking the signature."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, data[:8]
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def drawn(fig) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """label -> (x, y) of every line of every panel of the figure."""
    out = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            out[line.get_label()] = (np.asarray(line.get_xdata()), np.asarray(line.get_ydata()))
    return out


@pytest.mark.parametrize("references, expected", [
    (["controller.theta1_ref_filtered", "controller.theta2_ref_filtered"],
     {1: "controller.theta1_ref_filtered", 2: "controller.theta2_ref_filtered"}),
    # A --trajectory run has both kinds only if the controller's were recorded too: the
    # trajectory's reference is the one drawn.
    (["trajectory.theta1_ref", "trajectory.theta2_ref", "controller.theta1_ref_filtered"],
     {1: "trajectory.theta1_ref", 2: "trajectory.theta2_ref"}),
    ([], {}),
])
def test_the_figure_draws_the_csv(tmp_path, references, expected):
    columns = a_run(references)
    csv = tmp_path / "run.csv"
    write_csv(csv, columns)
    png = tmp_path / "sub" / "run.png"
    fig = plot_run.plot_run(csv, png)
    assert png_size(png) == (1200, 900)
    # Two panels: angles (deg) over torques (N.m), against time (s).
    angles, torques = fig.axes
    assert angles.get_ylabel() == "joint angle (deg)"
    assert torques.get_ylabel() == "torque (N·m)"
    assert torques.get_xlabel() == "time (s)"
    lines = drawn(fig)
    deg = 180.0 / math.pi
    want = {"θ1": columns["theta1"] * deg, "θ2": columns["theta2"] * deg,
            "τ1": columns["tau1"], "τ2": columns["tau2"]}
    for joint, name in expected.items():
        want[f"θ{joint} reference ({name})"] = columns[name] * deg
    assert set(lines) == set(want)
    for label, values in want.items():
        x, y = lines[label]
        np.testing.assert_array_equal(x, columns["time"], err_msg=label)
        np.testing.assert_allclose(y, values, rtol=1e-15, atol=0, err_msg=label)
    torque_labels = {line.get_label() for line in torques.get_lines()}
    assert torque_labels == {"τ1", "τ2"}
    # A legend on each panel.
    assert all(ax.get_legend() is not None for ax in fig.axes)


def test_the_same_csv_gives_the_same_bytes(tmp_path):
    csv = tmp_path / "run.csv"
    write_csv(csv, a_run(["controller.theta1_ref_filtered"]))
    plot_run.plot_run(csv, tmp_path / "a.png")
    plot_run.plot_run(csv, tmp_path / "b.png")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_the_command_line(tmp_path):
    """``python -m scara_sweep.plot_run CSV PNG`` writes the figure; a CSV without the
    angles is an error naming the column, exit code 1."""
    csv = tmp_path / "run.csv"
    write_csv(csv, a_run([]))
    png = tmp_path / "fig.png"
    done = subprocess.run([sys.executable, "-m", "scara_sweep.plot_run", str(csv), str(png)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert png_size(png) == (1200, 900)
    bad = tmp_path / "bad.csv"
    bad.write_text("time,theta1\n0,0\n")
    done = subprocess.run([sys.executable, "-m", "scara_sweep.plot_run", str(bad), str(png)],
                          capture_output=True, text=True)
    assert done.returncode == 1
    assert "the CSV has no column 'theta2'" in done.stderr, done.stderr
