"""Tests of scara_sweep.report on synthetic sweep tables.

The tables are built by hand so that every expected value is known: a 4 x 3
grid of two parameters for IMC and PID with failed points and a never-settled
point, and a 50-sample Monte-Carlo run.  report.py is loaded by path so the
test does not depend on the rest of the package being importable.
"""

from __future__ import annotations

import importlib.util
import math
import struct
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

_REPORT = Path(__file__).resolve().parents[1] / "scara_sweep" / "report.py"
_spec = importlib.util.spec_from_file_location("scara_sweep_report", _REPORT)
report = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = report
_spec.loader.exec_module(report)

X, Y = "controller.lambda1", "plant.m2"
XS = [0.01, 0.02, 0.05, 0.1]
YS = [0.5, 1.0, 2.0]
METRIC_BASES = ("rise_time", "settling_time", "overshoot", "max_deviation", "peak_torque", "final_error")


def _metrics_row(mode: str, x: float, y: float) -> dict[str, float]:
    """Deterministic metrics of a point, distinct per mode and cell."""
    k = 1.0 if mode == "imc" else 1.5
    row: dict[str, float] = {}
    for j in (1, 2):
        row[f"rise_time_{j}"] = k * 0.1 * x * 10 / j
        row[f"settling_time_{j}"] = k * (0.2 + x) * y / j
        row[f"overshoot_{j}"] = k * 10 * x * y
        row[f"max_deviation_{j}"] = math.nan if j == 1 else k * 0.01 * y / (1 + x)
        row[f"peak_torque_{j}"] = k * 5 * y / j + x
        row[f"final_error_{j}"] = 1e-6 * k * j
    return row


def _frame(rows: list[dict]) -> pd.DataFrame:
    """DataFrame in the contract's column order."""
    params = [c for c in rows[0] if c not in {"point", "mode", "status", "message"} and not c.startswith(METRIC_BASES)]
    metric_cols = [f"{b}_{j}" for j in (1, 2) for b in METRIC_BASES]
    return pd.DataFrame(rows)[["point", "mode", *params, "status", "message", *metric_cols]]


FAILED = {("imc", 3, 2): "solver diverged at t=0.31 s", ("pid", 0, 0): "fmi2DoStep returned fmi2Error | code 3"}
UNSETTLED = ("pid", 3, 2)


def grid_df() -> pd.DataFrame:
    """4 x 3 grid, both modes; two failed points, one point whose joint 1 never settles."""
    rows = []
    point = 0
    for iy, y in enumerate(YS):
        for ix, x in enumerate(XS):
            for mode in ("imc", "pid"):
                r = {"point": point, "mode": mode, X: x, Y: y, "status": "ok", "message": ""}
                r.update(_metrics_row(mode, x, y))
                if (mode, ix, iy) in FAILED:
                    r["status"], r["message"] = "failed", FAILED[(mode, ix, iy)]
                    r.update({k: math.nan for k in _metrics_row(mode, x, y)})
                if (mode, ix, iy) == UNSETTLED:
                    r["settling_time_1"] = None
                rows.append(r)
            point += 1
    return _frame(rows)


def mc_df(n: int = 50) -> pd.DataFrame:
    """Monte-Carlo run: n random points of two parameters, both modes, one failure."""
    rng = np.random.default_rng(7)
    rows = []
    for p in range(n):
        x, y = float(rng.uniform(0.01, 0.1)), float(rng.normal(1.0, 0.1))
        for mode in ("imc", "pid"):
            r = {"point": p, "mode": mode, X: x, Y: y, "status": "ok", "message": ""}
            r.update(_metrics_row(mode, x, y))
            if p == 5 and mode == "pid":
                r["status"], r["message"] = "failed", "step rejected"
                r.update({k: math.nan for k in _metrics_row(mode, x, y)})
            rows.append(r)
    return _frame(rows)


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from the PNG IHDR chunk."""
    data = path.read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", data[16:24])


EXPECTED_PX = (round(report.FIGSIZE[0] * report.DPI), round(report.FIGSIZE[1] * report.DPI))


def test_grid_matrix_equals_the_data() -> None:
    df = grid_df()
    for mode in ("imc", "pid"):
        for metric in ("overshoot_1", "settling_time_1", "max_deviation_2", "peak_torque_1"):
            xs, ys, z = report.grid_matrix(df, mode, metric, X, Y)
            assert list(xs) == XS and list(ys) == YS
            assert z.shape == (len(YS), len(XS))
            for iy, y in enumerate(YS):
                for ix, x in enumerate(XS):
                    expected = _metrics_row(mode, x, y)[metric]
                    if (mode, ix, iy) in FAILED or (metric == "settling_time_1" and (mode, ix, iy) == UNSETTLED):
                        assert math.isnan(z[iy, ix])
                    else:
                        assert z[iy, ix] == pytest.approx(expected, rel=1e-15)
        status = report.grid_status(df, mode, X, Y)
        failed = {(iy, ix) for (m, ix, iy) in FAILED if m == mode}
        assert {tuple(i) for i in np.argwhere(status == report.STATUS_FAILED)} == failed
        assert (status != report.STATUS_MISSING).all()


def test_parameters_and_grid_detection() -> None:
    df = grid_df()
    assert report.swept_parameters(df) == [X, Y]
    assert report.swept_parameters(df, SimpleNamespace(parameters=[Y, X])) == [Y, X]
    assert report.is_grid(df, [X, Y])
    assert not report.is_grid(df, [X, Y], SimpleNamespace(samples=12))
    assert not report.is_grid(mc_df(), [X, Y])


def test_grid_report(tmp_path: Path) -> None:
    df = grid_df()
    paths = report.write_report(df, None, tmp_path / "out")
    names = sorted(p.name for p in paths)
    assert names == sorted([
        "summary.md", "heatmap_overshoot_1.png", "heatmap_settling_time_1.png",
        "heatmap_max_deviation_2.png", "heatmap_peak_torque_1.png",
    ])
    for p in paths:
        assert p.exists() and p.parent == tmp_path / "out"
        if p.suffix == ".png":
            assert png_size(p) == EXPECTED_PX
            assert EXPECTED_PX[0] >= 1400
            assert b"Software" not in p.read_bytes()
    text = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert X in text and Y in text
    assert "| IMC | 11 | 1 | 12 |" in text
    assert "| PID | 11 | 1 | 12 |" in text
    assert "## Failed points (2)" in text
    assert "solver diverged at t=0.31 s" in text
    assert "fmi2Error \\| code 3" in text  # pipe escaped inside the table
    assert "[ms]" in text and "[deg]" in text and "[%]" in text and "[N·m]" in text
    assert "## Best and worst points" in text
    assert "1 ok points never settled" in text
    # Best IMC settling time of joint 1: smallest (0.2 + x) * y -> x=0.01, y=0.5.
    best = _metrics_row("imc", 0.01, 0.5)["settling_time_1"] * 1e3
    assert f"{best:.4g} at {X}=0.01, {Y}=0.5" in text


def test_report_is_reproducible(tmp_path: Path) -> None:
    a = report.write_report(grid_df(), None, tmp_path / "a")
    b = report.write_report(grid_df(), None, tmp_path / "b")
    for pa, pb in zip(a, b):
        assert pa.read_bytes() == pb.read_bytes(), pa.name


def test_markdown_is_used(tmp_path: Path) -> None:
    sweep = SimpleNamespace(parameters=[X, Y], samples=0,
                            markdown=lambda: "Grid of `controller.lambda1` x `plant.m2`, step 0.5 rad, stop 2 s")
    report.write_report(grid_df(), sweep, tmp_path)
    text = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert "step 0.5 rad, stop 2 s" in text


def test_monte_carlo_report(tmp_path: Path) -> None:
    df = mc_df(50)
    sweep = SimpleNamespace(parameters=[X, Y], samples=50)
    paths = report.write_report(df, sweep, tmp_path)
    names = sorted(p.name for p in paths)
    assert names == sorted([
        "summary.md", "hist_overshoot_1.png", "hist_settling_time_1.png",
        "hist_max_deviation_2.png", "hist_peak_torque_1.png",
    ])
    for p in paths[1:]:
        assert png_size(p) == EXPECTED_PX
    text = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert "| IMC | 50 | 0 | 50 |" in text and "| PID | 49 | 1 | 50 |" in text
    assert "step rejected" in text
    assert "samples: `50`" in text
    # Detected without the sweep object too.
    paths = report.write_report(df, None, tmp_path / "nosweep")
    assert any(p.name == "hist_overshoot_1.png" for p in paths)


def test_heat_maps_have_a_colour_scale_per_mode_or_a_shared_one() -> None:
    df = grid_df()
    metric = report.METRICS["overshoot_1"]
    fig = report.heatmap_figure(df, metric, X, Y)
    panels = [ax for ax in fig.axes if ax.images and ax.get_title() in ("IMC", "PID")]
    assert [ax.get_title() for ax in panels] == ["IMC", "PID"]
    for ax in panels:
        mode = ax.get_title().lower()
        ok = df[(df["mode"] == mode) & (df["status"] == "ok")]
        values = ok[metric.column].to_numpy(dtype=float) * metric.scale
        # Each panel's limits are its own mode's min and max (from the table, not the plot).
        assert ax.images[0].get_clim() == (values.min(), values.max())
    assert panels[0].images[0].get_clim() != panels[1].images[0].get_clim()
    assert len(fig.axes) == 4  # two panels, two colour bars
    shared = report.heatmap_figure(df, metric, X, Y, shared_scale=True)
    ok = df[df["status"] == "ok"][metric.column].to_numpy(dtype=float) * metric.scale
    lims = {ax.images[0].get_clim() for ax in shared.axes if ax.images and ax.get_title()}
    assert lims == {(ok.min(), ok.max())} and len(shared.axes) == 3


def test_one_parameter_grid_draws_curves_of_the_table(tmp_path: Path) -> None:
    rows = []
    for p, x in enumerate(XS):
        for mode in ("imc", "pid"):
            r = {"point": p, "mode": mode, X: x, "status": "ok", "message": ""}
            r.update(_metrics_row(mode, x, 1.0))
            if (p, mode) == (2, "pid"):
                r["status"], r["message"] = "failed", "diverged"
                r.update({k: math.nan for k in _metrics_row(mode, x, 1.0)})
            rows.append(r)
    df = _frame(rows).iloc[::-1].reset_index(drop=True)  # unsorted on purpose
    written = report.write_report(df, None, tmp_path)
    names = sorted(p.name for p in written)
    assert names == sorted(["summary.md", *(f"curve_{m}.png" for m in report.FIGURE_METRICS)])
    assert not list(tmp_path.glob("hist_*")) and not list(tmp_path.glob("heatmap_*"))
    for name in report.FIGURE_METRICS:
        assert png_size(tmp_path / f"curve_{name}.png") == EXPECTED_PX
        metric = report.METRICS[name]
        fig = report.curve_figure(df, metric, X)
        lines = fig.axes[0].get_lines()
        assert [ln.get_label().split(" ")[0] for ln in lines] == ["IMC", "PID"]
        for line, mode in zip(lines, ("imc", "pid")):
            want = {r[X]: r[name] * metric.scale if r["status"] == "ok" else math.nan
                    for _, r in df[df["mode"] == mode].iterrows()}
            assert list(line.get_xdata()) == sorted(want)
            np.testing.assert_array_equal(line.get_ydata(), [want[x] for x in sorted(want)])
