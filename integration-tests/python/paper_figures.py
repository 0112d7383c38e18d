"""The paper's figures (section 4) from the CSVs of `scara-master paper`.

Usage: ``python paper_figures.py IN_DIR FIG_DIR``

Reads ``IN_DIR/<case>.csv`` (columns ``CSV_COLUMNS``: angles in rad, torques in N·m, ``x``
``y`` in m, one row per communication point ``t_k = k h``), writes the PNGs of ``FIGURES``
into ``IN_DIR`` and copies those the docs show (``README_FIGURES``) into ``FIG_DIR``
(created if needed). ``cargo xtask paper`` runs it as
``python integration-tests/python/paper_figures.py target/paper docs/figures``.

Plots show angles in degrees and time in s. The figures are reproducible byte for byte with
the same matplotlib and Pillow (pinned in requirements.txt): the Agg renderer, matplotlib's
built-in default style with fixed sizes and the bundled DejaVu Sans font (no user
matplotlibrc or style is read), and no ``Software`` entry in the PNG metadata.

The paper's Fig. 4 is read as IMC with and without the *reference* filter (its caption),
not the IMC filter (its text): docs/design/paper-notes.md item 15.
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure  # no pyplot: no global figure state, no GUI backend

matplotlib.use("Agg")

#: The CSV header of every case written by `scara-master paper`.
CSV_COLUMNS = (
    "time", "theta1", "theta2", "tau1", "tau2", "x", "y",
    "theta1_ref_filtered", "theta2_ref_filtered", "model_theta1", "model_theta2",
)

#: The CSV header of every case of the tracking study (``track_<path>_<controller>.csv``).
TRACK_COLUMNS = (
    "time", "theta1", "theta2", "tau1", "tau2", "x_ref", "y_ref", "theta1_ref",
    "theta2_ref", "omega1_ref", "omega2_ref", "x", "y",
)
#: The tracking study's controllers: CSV stem suffix -> legend label and colour role.
TRACK_CONTROLLERS = (
    ("imc_tr_auto", "IMC, Tr = nλ"),
    ("imc_tr_0", "IMC, Tr = 0"),
    ("pid", "PID"),
)
TRACK_PATHS = ("line", "circle")
#: The tracking figures' marks: every ``TRACK_MARK_EVERY`` s of the motion, the reference
#: point and each controller's tip at the same time (the lag shows as their distance).
TRACK_MARK_EVERY = 0.05  # s

#: The paper's scenario (section 4.2, docs/design/paper-notes.md item 17) and design (Table 3).
STEP_TIME = 0.1  # s
STEP_THETA1_DEG = 30.0
LAMBDA = 0.01  # s
L1, L2 = 0.070, 0.056  # m (Table 2: joint to centre of gravity, links are 2 l long)

#: Every figure, in the order written: file name -> the cases (CSV stems) it needs.
FIGURES = {
    "fig4_reference_filter.png": ("imc_tr_auto", "imc_no_ref_filter"),
    "fig5_tr_sweep.png": ("imc_tr_0.01", "imc_tr_auto", "imc_tr_0.06"),
    "fig6_theta1.png": ("imc_tr_auto", "pid"),
    "fig7_theta2.png": ("imc_tr_auto", "pid"),
    "fig8_x.png": ("imc_tr_auto", "pid"),
    "fig9_y.png": ("imc_tr_auto", "pid"),
    "torques.png": ("imc_tr_auto", "pid"),
    "parallel_links.png": ("parallel_30",),
    "disturbance.png": ("disturbance_classical", "disturbance_literal"),
    "jacobi.png": ("imc_tr_auto", "jacobi", "jacobi_compensated"),
    "tracking_xy.png": tuple(f"track_{p}_{c}" for p in TRACK_PATHS for c, _ in TRACK_CONTROLLERS),
    "tracking_error.png": tuple(
        f"track_{p}_{c}" for p in TRACK_PATHS for c, _ in TRACK_CONTROLLERS),
}
#: The figures docs/paper.md and docs/tracking.md link (copied into FIG_DIR).
README_FIGURES = tuple(FIGURES)

# Fixed geometry: 7.0 x 4.2 in at 200 dpi (1400 x 840 px, sharp on high-resolution screens;
# the docs show them at 700 px wide); two-panel figures 7.0 x 6.0 in (1400 x 1200 px).
DPI = 200
SIZE_ONE = (7.0, 4.2)
SIZE_TWO = (7.0, 6.0)
#: The time window of torques.png (all the torque activity is right after the step).
TORQUE_WINDOW = 0.4  # s
#: disturbance.png's error panel leaves out this window after the step (off scale).
STEP_TRANSIENT = 0.2  # s
#: A fixed, colour-blind-safe palette (Okabe-Ito), one colour per role.
C_IMC = "#0072B2"
C_PID = "#D55E00"
C_ALT = "#009E73"
C_REF = "#000000"

STYLE = {
    "font.family": "sans-serif",
    "font.sans-serif": ["DejaVu Sans"],  # bundled with matplotlib
    "font.size": 10.0,
    "axes.titlesize": 10.5,
    "axes.labelsize": 10.0,
    "legend.fontsize": 9.0,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "lines.linewidth": 1.6,
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "savefig.bbox": None,  # "tight" would make the pixel size depend on the text
    "path.simplify": False,
}


class CaseError(Exception):
    """A CSV is missing or malformed."""


def load_case(in_dir: Path, case: str) -> dict[str, np.ndarray]:
    """``IN_DIR/<case>.csv`` as ``{column: float array}``, checked against ``CSV_COLUMNS``
    (``TRACK_COLUMNS`` for the tracking study's ``track_*`` cases)."""
    columns = TRACK_COLUMNS if case.startswith("track_") else CSV_COLUMNS
    path = in_dir / f"{case}.csv"
    if not path.is_file():
        raise CaseError(f"{path} does not exist (run `cargo xtask paper`)")
    with path.open() as f:
        header = [c.strip() for c in f.readline().split(",")]
    if header != list(columns):
        raise CaseError(f"{path}: header {header}, expected {list(columns)}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    if data.shape[0] < 2 or data.shape[1] != len(columns):
        raise CaseError(f"{path}: {data.shape[0]} rows of {data.shape[1]} columns")
    if not np.all(np.isfinite(data)):
        raise CaseError(f"{path}: non-finite values")
    if not np.all(np.diff(data[:, 0]) > 0):
        raise CaseError(f"{path}: time is not strictly increasing")
    return {c: data[:, i] for i, c in enumerate(columns)}


def deg(v: np.ndarray) -> np.ndarray:
    return np.degrees(v)


def reference_step(t: np.ndarray) -> np.ndarray:
    """The raw reference of θ1 in degrees: 0 before ``STEP_TIME``, 30° from then on."""
    return np.where(t >= STEP_TIME, STEP_THETA1_DEG, 0.0)


def eq43_closed_form(t: np.ndarray, target_deg: float = STEP_THETA1_DEG) -> np.ndarray:
    """Eq. 43 with a perfect model and ``T_r = n λ`` (continuous time): the step response of
    ``1/(λ s + 1)^3``, ``target (1 − e^{−τ} (1 + τ + τ²/2))``, ``τ = (t − t_step)/λ``."""
    tau = np.clip((t - STEP_TIME) / LAMBDA, 0.0, None)
    return target_deg * (1.0 - np.exp(-tau) * (1.0 + tau + tau**2 / 2.0))


def new_figure(size=SIZE_ONE, panels=1):
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def save(fig: Figure, path: Path) -> None:
    fig.savefig(path, dpi=DPI, format="png", metadata={"Software": None})


def plot_step_axes(ax, title: str, ylabel: str = "θ1 [deg]") -> None:
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc="lower right")


def overshoot(theta_deg: np.ndarray, target: float = STEP_THETA1_DEG) -> float:
    """The largest excursion past ``target`` in % of the step (0 if none)."""
    return max(0.0, (float(np.max(theta_deg)) - target) / target * 100.0)


def fig4(cases, path: Path) -> None:
    auto, raw = cases["imc_tr_auto"], cases["imc_no_ref_filter"]
    fig, (ax,) = new_figure()
    t = auto["time"]
    ax.plot(t, reference_step(t), color=C_REF, lw=1.0, ls=":", label="reference step 30°")
    ax.plot(raw["time"], deg(raw["theta1"]), color=C_PID,
            label=f"IMC without reference filter (overshoot {overshoot(deg(raw['theta1'])):.1f} %)")
    ax.plot(t, deg(auto["theta1"]), color=C_IMC,
            label=f"IMC with reference filter, Tr = nλ = 0.03 s "
                  f"(overshoot {overshoot(deg(auto['theta1'])):.2f} %)")
    ax.set_xlabel("time [s]")
    plot_step_axes(ax, "Paper Fig. 4 — effect of the reference filter (θ1, λ = 0.01 s, n = 3)")
    save(fig, path)


def fig5(cases, path: Path) -> None:
    fig, (ax,) = new_figure()
    t = cases["imc_tr_auto"]["time"]
    ax.plot(t, reference_step(t), color=C_REF, lw=1.0, ls=":", label="reference step 30°")
    for case, label, color in (
        ("imc_tr_0.01", "Tr = 0.01 s < nλ", C_PID),
        ("imc_tr_auto", "Tr = 0.03 s = nλ", C_IMC),
        ("imc_tr_0.06", "Tr = 0.06 s > nλ", C_ALT),
    ):
        c = cases[case]
        th = deg(c["theta1"])
        ax.plot(c["time"], th, color=color, label=f"{label} (overshoot {overshoot(th):.2f} %)")
    ax.set_xlabel("time [s]")
    plot_step_axes(ax, "Paper Fig. 5 — reference filter time constant Tr (IMC, θ1)")
    save(fig, path)


def fig_compare(cases, path: Path, column: str, title: str, ylabel: str, scale,
                target: float | None, target_label: str, legend_loc: str, summary) -> None:
    """IMC (default, Tr = nλ) against PID for one signal; ``summary(values)`` is the
    metric shown in the legend."""
    imc, pid = cases["imc_tr_auto"], cases["pid"]
    fig, (ax,) = new_figure()
    t = imc["time"]
    if target is not None:
        ax.plot(t, np.where(t >= STEP_TIME, target, scale(imc[column][0])), color=C_REF,
                lw=1.0, ls=":", label=target_label)
    for c, label, color in ((pid, "PID (Table 3)", C_PID),
                            (imc, "IMC (λ = 0.01 s, n = 3, Tr = nλ)", C_IMC)):
        v = scale(c[column])
        ax.plot(c["time"], v, color=color, label=f"{label}{summary(v)}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc=legend_loc)
    save(fig, path)


def torques(cases, path: Path) -> None:
    imc, pid = cases["imc_tr_auto"], cases["pid"]
    fig, axes = new_figure(SIZE_TWO, 2)
    for ax, col, name in zip(axes, ("tau1", "tau2"), ("τ1", "τ2")):
        ax.plot(pid["time"], pid[col], color=C_PID,
                label=f"PID (peak |{name}| {np.max(np.abs(pid[col])):.2f} N·m)")
        ax.plot(imc["time"], imc[col], color=C_IMC,
                label=f"IMC (peak |{name}| {np.max(np.abs(imc[col])):.2f} N·m)")
        ax.set_ylabel(f"{name} [N·m]")
        ax.legend(loc="upper right")
    axes[0].set_title("Motor torques, IMC vs PID (the run of paper Figs. 6-9; 0-0.4 s shown,\n"
                      "both are ≈ 0 afterwards)")
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0.0, TORQUE_WINDOW)
    save(fig, path)


def parallel_links(cases, path: Path) -> None:
    c = cases["parallel_30"]
    t = c["time"]
    exact = eq43_closed_form(t)
    fig, axes = new_figure(SIZE_TWO, 2)
    ax = axes[0]
    ax.plot(t, exact, color=C_REF, lw=3.0, alpha=0.3,
            label="eq. 43: 30°·(1 − e^(−τ)(1 + τ + τ²/2))")
    ax.plot(t, deg(c["theta1"]), color=C_IMC, label="θ1 (IMC)")
    ax.plot(t, deg(c["theta2"]), color=C_PID, ls="--", label="θ2 (IMC)")
    ax.set_ylabel("angle [deg]")
    ax.set_title("Both references 30° (links stay parallel: the plant is linear, NOTES 6)\n"
                 "IMC against eq. 43's closed form, τ = (t − 0.1 s)/λ, λ = 0.01 s")
    ax.legend(loc="lower right")
    ax = axes[1]
    for col, name, color, ls in (("theta1", "θ1", C_IMC, "-"), ("theta2", "θ2", C_PID, "--")):
        d = deg(c[col]) - exact
        ax.plot(t, d, color=color, ls=ls,
                label=f"{name} − eq. 43 (max |·| {np.max(np.abs(d)):.3g}°)")
    ax.axhline(0.0, color=C_REF, lw=0.8)
    ax.set_ylabel("difference [deg]")
    ax.set_xlabel("time [s]")
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc="upper right")
    save(fig, path)


def disturbance(cases, path: Path) -> None:
    cl, lit = cases["disturbance_classical"], cases["disturbance_literal"]
    fig, axes = new_figure(SIZE_TWO, 2)
    ax = axes[0]
    same = (np.max(np.abs(cl["theta1"] - lit["theta1"]))
            if len(cl["time"]) == len(lit["time"]) else math.nan)
    errors = []
    for c, label, color, ls in ((cl, "classical C = Q(I − P~Q)⁻¹ (default)", C_IMC, "-"),
                                (lit, "literal IMC (Fig. 3, internal model P~)", C_PID, "--")):
        e = deg(c["theta1"] - c["theta1_ref_filtered"])
        errors.append((c["time"], e))
        ax.plot(c["time"], e, color=color, ls=ls, label=label)
    ax.axhline(0.0, color=C_REF, lw=0.8)
    # Zoom on the disturbance's effect: the 30° step's own transient is off scale.
    t, e = errors[0]
    quiet = (t < STEP_TIME) | (t > STEP_TIME + STEP_TRANSIENT)
    top = 1.3 * float(np.max(np.abs(e[quiet])))
    ax.set_ylim(-0.4 * top, top)
    step = ~quiet
    ax.text(STEP_TIME + STEP_TRANSIENT + 0.05, -0.3 * top,
            f"off scale: the step's transient, {STEP_TIME:g}-{STEP_TIME + STEP_TRANSIENT:g} s "
            f"({np.min(e[step]):.1f}° … {np.max(e[step]):.1f}°)", fontsize=8.5, va="bottom")
    ax.set_ylabel("θ1 − filtered ref. [deg]")
    ax.set_title("Constant 0.01 N·m disturbance added to τ1 from t = 0 (IMC, 30° step at 0.1 s)"
                 f"\nθ1 error: classical and literal coincide (max |Δθ1| {same:.1g} rad)")
    ax.legend(loc="upper right")
    ax = axes[1]
    ax.plot(lit["time"], deg(lit["model_theta1"]), color=C_PID, ls="--",
            label="literal: internal model output (model_theta1)")
    ax.plot(lit["time"], deg(lit["theta1"]), color=C_IMC, label="literal: plant θ1")
    ax.set_ylabel("angle [deg]")
    ax.set_xlabel("time [s]")
    ax.set_xlim(0.0, float(lit["time"][-1]))
    ax.set_title("The literal structure's internal model drifts (P~ has poles at s = 0)")
    ax.legend(loc="lower left")
    save(fig, path)


def jacobi(cases, path: Path) -> None:
    """θ1 of the paper's IMC under the Gauss-Seidel master (``imc_tr_auto``), the Jacobi
    master (one step of delay on the controller's feedthrough) and the Jacobi master with the
    controller's compensation ``master_delay = 1``."""
    gs = cases["imc_tr_auto"]
    fig, (ax,) = new_figure()
    t = gs["time"]
    ax.plot(t, reference_step(t), color=C_REF, lw=1.0, ls=":", label="reference step 30°")
    for case, label, color, ls in (
        ("jacobi", "Jacobi", C_PID, "-"),
        ("imc_tr_auto", "Gauss-Seidel (GS)", C_IMC, "-"),
        ("jacobi_compensated", "Jacobi, master_delay = 1", C_ALT, "--"),
    ):
        c = cases[case]
        th = deg(c["theta1"])
        label = f"{label}: overshoot {overshoot(th):.2f} %"
        if case != "imc_tr_auto" and len(c["time"]) == len(t):
            gap = float(np.max(np.abs(th - deg(gs["theta1"]))))
            label += f", max |θ1 − θ1,GS| {gap:.2g}°"
        ax.plot(c["time"], th, color=color, ls=ls, label=label)
    ax.set_xlabel("time [s]")
    ax.set_title("Co-simulation master: Gauss-Seidel vs Jacobi (IMC, Tr = nλ, h = 1 ms)")
    ax.set_ylabel("θ1 [deg]")
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc="center right")
    save(fig, path)


TRACK_COLOURS = {"imc_tr_auto": C_IMC, "imc_tr_0": C_ALT, "pid": C_PID}


def tip_error_mm(c: dict[str, np.ndarray]) -> np.ndarray:
    """``|p − p_ref|`` in mm."""
    return np.hypot(c["x"] - c["x_ref"], c["y"] - c["y_ref"]) * 1e3


def motion_marks(t: np.ndarray, ref: dict[str, np.ndarray]) -> np.ndarray:
    """Row indices every ``TRACK_MARK_EVERY`` s while the reference tip moves."""
    moving = np.hypot(np.gradient(ref["x_ref"], t), np.gradient(ref["y_ref"], t)) > 1e-6
    k = np.flatnonzero(moving)
    if k.size == 0:
        return k
    step = max(1, int(round(TRACK_MARK_EVERY / (t[1] - t[0]))))
    return np.arange(k[0], k[-1] + 1, step)


def tracking_xy(cases, path: Path) -> None:
    """The x-y path of the tip: the reference and the tip under each controller, with marks
    at the same instants (every ``TRACK_MARK_EVERY`` s) so that the lag is visible."""
    fig = Figure(figsize=SIZE_ONE, dpi=DPI, layout="constrained")
    axes = fig.subplots(1, 2, squeeze=False)[0]
    for ax, name in zip(axes, TRACK_PATHS):
        ref = cases[f"track_{name}_imc_tr_auto"]
        t = ref["time"]
        marks = motion_marks(t, ref)
        ax.plot(ref["x_ref"] * 1e3, ref["y_ref"] * 1e3, color=C_REF, lw=1.0, ls=":",
                label="reference")
        ax.plot(ref["x_ref"][marks] * 1e3, ref["y_ref"][marks] * 1e3, "o", color=C_REF,
                ms=3.0, mfc="none")
        for stem, label in TRACK_CONTROLLERS:
            c = cases[f"track_{name}_{stem}"]
            colour = TRACK_COLOURS[stem]
            ax.plot(c["x"] * 1e3, c["y"] * 1e3, color=colour, lw=1.1,
                    label=f"{label}: max error {np.max(tip_error_mm(c)):.2f} mm")
            ax.plot(c["x"][marks] * 1e3, c["y"][marks] * 1e3, ".", color=colour, ms=4.0)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        if name == "line":
            # The errors are along the line: y is stretched to show what is left across it.
            ax.set_title("line (y stretched)")
            ax.legend(loc="upper left", fontsize=7.0)
        else:
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title("circle")
            ax.legend(loc="lower left", fontsize=7.0)
    fig.suptitle(f"Tip and reference; marks every {TRACK_MARK_EVERY * 1e3:.0f} ms of the motion "
                 "at the same instants", fontsize=10.5)
    save(fig, path)


def tracking_error(cases, path: Path) -> None:
    """The tip error ``|p − p_ref|`` over time, each path under each controller, with the IMC
    theory's first-order lag error ``T_r |ṗ_ref|`` (``T_r = 3λ``) for comparison."""
    fig = Figure(figsize=SIZE_TWO, dpi=DPI, layout="constrained")
    axes = fig.subplots(2, 1, squeeze=False)[:, 0]  # own time axes: the runs differ in length
    for ax, name in zip(axes, TRACK_PATHS):
        for stem, label in TRACK_CONTROLLERS:
            c = cases[f"track_{name}_{stem}"]
            ax.plot(c["time"], tip_error_mm(c), color=TRACK_COLOURS[stem], label=label)
        ref = cases[f"track_{name}_imc_tr_auto"]
        t = ref["time"]
        speed = np.hypot(np.gradient(ref["x_ref"], t), np.gradient(ref["y_ref"], t))
        ax.plot(t, 3 * LAMBDA * speed * 1e3, color=C_REF, lw=1.0, ls=":",
                label="3λ |ṗ_ref| (IMC theory, Tr = nλ, first order)")
        ax.set_ylabel("|p − p_ref| [mm]")
        ax.set_title(f"{name}: tip error")
        ax.set_xlim(0.0, float(t[-1]))
        ax.legend(loc="upper right", fontsize=8.0)
        ax.set_xlabel("time [s]")
    save(fig, path)


def metres(v: np.ndarray) -> np.ndarray:
    return v


def no_summary(_v) -> str:
    return ""


def overshoot_summary(v) -> str:
    return f": overshoot {overshoot(v):.2f} %"


def max_abs_summary(v) -> str:
    return f": max |θ2| {np.max(np.abs(v)):.2f}°"


def write_figures(in_dir: Path) -> list[Path]:
    """Writes every figure of ``FIGURES`` into ``in_dir``; returns the paths written."""
    names = sorted({c for needed in FIGURES.values() for c in needed})
    cases, errors = {}, []
    for name in names:
        try:
            cases[name] = load_case(in_dir, name)
        except (CaseError, ValueError) as e:
            errors.append(str(e))
    if errors:
        raise CaseError("\n".join(errors))
    # The arm position of the target angles (θ1 = 30°, θ2 = 0°).
    th1 = math.radians(STEP_THETA1_DEG)
    x_target = 2 * L1 * math.sin(th1)
    y_target = 2 * L1 * math.cos(th1) + 2 * L2
    writers = {
        "fig4_reference_filter.png": fig4,
        "fig5_tr_sweep.png": fig5,
        "fig6_theta1.png": lambda c, p: fig_compare(
            c, p, "theta1", "Paper Fig. 6 — link angle θ1, IMC vs PID", "θ1 [deg]", deg,
            STEP_THETA1_DEG, "reference step 30°", "lower right", overshoot_summary),
        "fig7_theta2.png": lambda c, p: fig_compare(
            c, p, "theta2", "Paper Fig. 7 — link angle θ2 (reference 0°), IMC vs PID",
            "θ2 [deg]", deg, None, "", "lower right", max_abs_summary),
        "fig8_x.png": lambda c, p: fig_compare(
            c, p, "x", "Paper Fig. 8 — arm position x = 2 l1 sin θ1 + 2 l2 sin θ2",
            "x [m]", metres, x_target, "target x (θ1 = 30°, θ2 = 0°)", "lower right",
            no_summary),
        "fig9_y.png": lambda c, p: fig_compare(
            c, p, "y", "Paper Fig. 9 — arm position y = 2 l1 cos θ1 + 2 l2 cos θ2",
            "y [m]", metres, y_target, "target y (θ1 = 30°, θ2 = 0°)", "upper right",
            no_summary),
        "torques.png": torques,
        "parallel_links.png": parallel_links,
        "disturbance.png": disturbance,
        "jacobi.png": jacobi,
        "tracking_xy.png": tracking_xy,
        "tracking_error.png": tracking_error,
    }
    written = []
    with matplotlib.rc_context():
        matplotlib.rcdefaults()  # matplotlib's built-in style, not a user matplotlibrc
        matplotlib.rcParams.update(STYLE)
        for name in FIGURES:
            path = in_dir / name
            writers[name](cases, path)
            written.append(path)
    return written


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(f"usage: {argv[0]} IN_DIR FIG_DIR", file=sys.stderr)
        return 2
    in_dir, fig_dir = Path(argv[1]), Path(argv[2])
    try:
        written = write_figures(in_dir)
    except CaseError as e:
        print(f"paper_figures: {e}", file=sys.stderr)
        return 1
    fig_dir.mkdir(parents=True, exist_ok=True)
    for path in written:
        if path.name in README_FIGURES:
            shutil.copyfile(path, fig_dir / path.name)
        print(f"wrote {path}")
    print(f"copied {len(README_FIGURES)} figures into {fig_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
