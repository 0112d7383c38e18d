"""Every kind of master, with nothing set: the FMPy reference loop (``fmpy_master.run_coupled``) and
the Rust master (`scara-master closed-loop --algorithm ... --order ...`) run the same calls
in the same order, so they agree to 1e-12 rad (in fact bit for bit); and each kind gives the
paper's response, measured against the Gauss-Seidel run of the same master with
``controller.master_delay = 0`` pinned (the uncompensated feedthrough, exact under
Gauss-Seidel): theta1 within 0.01 deg, overshoot at most 0.3 % (IMC) or 20.8 +- 0.3 % (PID).

The kinds: Gauss-Seidel; Jacobi; staggered with the plant stepped first and with the
controller stepped first (the loop connects the torques' time stamp ``tau_time``, which
makes the plant hold each torque over the step it belongs to).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import scara_master
from scara_sweep.fmpy_master import COUPLED_COLUMNS, run_coupled

H, STOP = 1e-3, 1.0
STEP = math.pi / 6  # the internal step of theta1 (controller.step_theta1 start value)
KINDS = [("gauss-seidel", None), ("jacobi", None), ("staggered", ("plant", "controller")),
         ("staggered", ("controller", "plant"))]
MODES = {"imc": {}, "pid": {"controller.mode": 2}}


def kind_id(kind) -> str:
    algorithm, order = kind
    return algorithm if order is None else f"{algorithm}-{order[0]}-first"


def overshoot_percent(run: np.ndarray) -> float:
    return (run["theta1"].max() / STEP - 1.0) * 100.0


@pytest.fixture(scope="module")
def gauss_seidel(plant_fmu, controller_fmu):
    """The reference runs: Gauss-Seidel, master_delay = 0 pinned."""
    return {mode: run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP,
                              parameters={**p, "controller.master_delay": 0})
            for mode, p in MODES.items()}


@pytest.mark.parametrize("mode", list(MODES))
@pytest.mark.parametrize("kind", KINDS, ids=kind_id)
def test_every_kind_gives_the_papers_response_with_nothing_set(
        plant_fmu, controller_fmu, gauss_seidel, kind, mode):
    algorithm, order = kind
    ours = run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP, parameters=MODES[mode],
                       algorithm=algorithm, order=order)
    ref = gauss_seidel[mode]
    off = np.degrees(np.max(np.abs(ours["theta1"] - ref["theta1"])))
    assert off <= 0.01, f"{kind_id(kind)}, {mode}: theta1 {off:.3e} deg off Gauss-Seidel"
    os = overshoot_percent(ours)
    if mode == "imc":
        assert os <= 0.3, f"{kind_id(kind)}: overshoot {os:.3f} %"
    else:
        assert abs(os - 20.8) <= 0.3, f"{kind_id(kind)}, PID: overshoot {os:.3f} %"


@pytest.mark.parametrize("kind", KINDS, ids=kind_id)
def test_fmpy_loop_equals_the_rust_master(plant_fmu, controller_fmu, kind):
    algorithm, order = kind
    args = ["closed-loop", "--step", repr(H), "--stop", repr(STOP), "--algorithm", algorithm]
    if order is not None:
        args += ["--order", ",".join(order)]
    theirs = scara_master([plant_fmu, controller_fmu], args, COUPLED_COLUMNS)
    ours = run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP, algorithm=algorithm,
                       order=order)
    assert len(ours) == len(theirs) == round(STOP / H) + 1
    for c in COUPLED_COLUMNS:
        d = np.max(np.abs(ours[c] - theirs[c]))
        assert d <= 1e-12, f"{kind_id(kind)}: {c} differs by {d:e}"


def test_uncompensated_staggered_is_far_from_the_paper(plant_fmu, controller_fmu, gauss_seidel):
    """The problem the automatic detection solves: pinned Gauss-Seidel (master_delay = 0)
    under a staggered master overshoots several percent and ends degrees off."""
    for order in (("plant", "controller"), ("controller", "plant")):
        run = run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP,
                          parameters={"controller.master_delay": 0}, algorithm="staggered",
                          order=order)
        off = np.degrees(np.max(np.abs(run["theta1"] - gauss_seidel["imc"]["theta1"])))
        assert off > 1.0 and overshoot_percent(run) > 3.0, (order, off)
