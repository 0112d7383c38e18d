"""The plant's physics through FMPy, against invariants and closed forms of eqs (16)-(21).

    J0(θ) θ̈ + D0(θ) θ̇² + F0 θ̇ = τ,
    J0 = [[J11, J12 c], [J12 c, J22]],  c = cos(θ2 − θ1),
    D0 = [[0, −J12 s], [J12 s, 0]],      s = sin(θ2 − θ1),
    F0 = [[f1 + f2, −f2], [−f2, f2]],
    J11 = (m1 + 4 m2) l1² + 4/3 m1 l1² + h1,  J12 = 2 m2 l1 l2,  J22 = m2 l2² + 4/3 m2 l2² + h2.

The Lagrangian depends on θ2 − θ1 only, so besides the energy ½ θ̇ᵀ J0 θ̇ the momentum
p1 + p2 = Σ (J0 θ̇)_i is conserved when τ = 0 and the friction's column sums vanish (f1 = 0).
"""

import math

import numpy as np
from fmpy import simulate_fmu

from scara_sweep import fmpy_master as master


def inertia(p):
    j11 = (p["m1"] + 4 * p["m2"]) * p["l1"] ** 2 + 4 / 3 * p["m1"] * p["l1"] ** 2 + p["h1"]
    j12 = 2 * p["m2"] * p["l1"] * p["l2"]
    j22 = p["m2"] * p["l2"] ** 2 + 4 / 3 * p["m2"] * p["l2"] ** 2 + p["h2"]
    return j11, j12, j22


def energy_and_momentum(p, r):
    j11, j12, j22 = inertia(p)
    c = np.cos(r["theta2"] - r["theta1"])
    w1, w2 = r["omega1"], r["omega2"]
    jw1 = j11 * w1 + j12 * c * w2
    jw2 = j12 * c * w1 + j22 * w2
    return 0.5 * (w1 * jw1 + w2 * jw2), jw1 + jw2


def test_energy_and_momentum_conserved_without_friction(plant_fmu, table2):
    p = {**table2, "f1": 0.0, "f2": 0.0}
    starts = {"theta1_start": 0.4, "theta2_start": -0.2, "omega1_start": 3.0, "omega2_start": -5.0}
    r = simulate_fmu(str(plant_fmu), start_values={**p, **starts})
    assert len(r) == 1001
    # The links really move relative to each other, so J0 changes along the way.
    rel = r["theta2"] - r["theta1"]
    assert rel.max() - rel.min() > 1.0
    e, mom = energy_and_momentum(p, r)
    assert np.max(np.abs(e / e[0] - 1)) <= 1e-9
    j11, _, j22 = inertia(p)
    momentum_scale = (j11 + j22) * 5.0  # |J| |ω| at the start
    assert np.max(np.abs(mom - mom[0])) <= 1e-9 * momentum_scale


def test_relative_friction_dissipates_energy_and_keeps_momentum(plant_fmu, table2):
    """f1 = 0, f2 > 0: f2 acts on θ̇2 − θ̇1 only, dE/dt = −f2 (θ̇2 − θ̇1)², p1 + p2 constant."""
    p = {**table2, "f1": 0.0, "f2": 0.004}
    starts = {"omega1_start": 2.0, "omega2_start": -3.0}
    r = simulate_fmu(str(plant_fmu), start_values={**p, **starts})
    e, mom = energy_and_momentum(p, r)
    assert np.all(np.diff(e) < 0)
    j11, _, j22 = inertia(p)
    assert np.max(np.abs(mom - mom[0])) <= 1e-9 * (j11 + j22) * 3.0
    # Energy balance: E(0) − E(T) = ∫ f2 (ω2 − ω1)² dt, by the trapezoidal rule on the samples.
    d = p["f2"] * (r["omega2"] - r["omega1"]) ** 2
    dissipated = np.sum(0.5 * (d[1:] + d[:-1]) * np.diff(r["time"]))
    assert e[0] - e[-1] > 0.1 * e[0]
    assert math.isclose(e[0] - e[-1], dissipated, rel_tol=1e-5)


def test_parallel_links_constant_acceleration(plant_fmu, table2):
    """On θ1 = θ2, θ̇1 = θ̇2: c = 1, s = 0, F0 θ̇ = [f1 θ̇, 0]. With f1 = 0 the torque
    τ = a [J11 + J12, J12 + J22] gives θ̈1 = θ̈2 = a exactly: θ = θ0 + a t²/2, θ̇ = a t."""
    p = {**table2, "f1": 0.0}
    j11, j12, j22 = inertia(p)
    a, th0 = 2.0, 0.3
    tau = (a * (j11 + j12), a * (j12 + j22))
    r = master.run_open_loop(plant_fmu, tau, {**p, "theta1_start": th0, "theta2_start": th0})
    t = r["time"]
    theta = th0 + 0.5 * a * t**2
    for n in ("theta1", "theta2"):
        np.testing.assert_allclose(r[n], theta, rtol=0, atol=1e-12)
    for n in ("omega1", "omega2"):
        np.testing.assert_allclose(r[n], a * t, rtol=0, atol=1e-12)
    ell = 2 * (p["l1"] + p["l2"])
    np.testing.assert_allclose(r["x"], ell * np.sin(theta), rtol=0, atol=1e-13)
    np.testing.assert_allclose(r["y"], ell * np.cos(theta), rtol=0, atol=1e-13)


def test_decoupled_joints_closed_form(plant_fmu, table2):
    """m2 = 0 and f2 = 0 decouple the joints: J11 θ̈1 + f1 θ̇1 = τ1 (first-order lag of the
    rate, time constant J11/f1) and h2 θ̈2 = τ2 (constant acceleration)."""
    p = {**table2, "m2": 0.0, "f2": 0.0}
    j11, j12, j22 = inertia(p)
    assert j12 == 0.0 and j22 == p["h2"]
    tau1, tau2 = 0.01, -0.005
    r = master.run_open_loop(plant_fmu, (tau1, tau2), p)
    t = r["time"]
    f1, tc = p["f1"], j11 / p["f1"]
    lag = -np.expm1(-t / tc)  # 1 − e^(−t/T)
    np.testing.assert_allclose(r["omega1"], tau1 / f1 * lag, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["theta1"], tau1 / f1 * (t - tc * lag), rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["omega2"], tau2 / p["h2"] * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["theta2"], 0.5 * tau2 / p["h2"] * t**2, rtol=0, atol=1e-12)
