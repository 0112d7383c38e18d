"""FMI 2.0 Model Exchange (issue 28) through FMPy: the ME part of every archive, the plant
alone in FMPy's own ME simulation with CVode, the controller and the trajectory alone in
FMPy's ME loop, and the closed loop of this package's ME master
(``scara_sweep.fmpy_master.run_coupled_me``: ``FMU2Model``, SciPy's DOP853 between time
events) against the Gauss-Seidel Co-Simulation run and against the paper's equations.

Independent facts here:
- the equations of motion, eqs (16)-(21) with Table 2's parameters, written again below
  (``paper_rhs``; J11, J12, J22 from test_physics.py) and integrated by SciPy to rtol 1e-12;
- the sampled-data system: at h = 1 ms the Gauss-Seidel CS master (``run_coupled``, checked
  against the Rust master and, in integration-tests/tests/paper.rs, against eq. (43)) solves
  the same closed loop, so the ME loop must give it to the integrators' tolerance (1e-8 rad);
- the controller's outputs are piecewise constant and change only at its sample instants
  (``sample_period``; controller-fmu/README.md, "Model Exchange: the sampled-data
  controller").
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from conftest import TABLE2, fmu_archive
from scara_sweep import system as systems
from scara_sweep.fmpy_master import (
    COUPLED_COLUMNS,
    TRAJECTORY_COLUMNS,
    Slave,
    integrate,
    run_coupled,
    run_coupled_me,
    run_with_trajectory,
    run_with_trajectory_me,
)
from test_physics import inertia

H, STOP = 1e-3, 1.0
#: The plant's continuous states (plant-fmu/README.md "Model Exchange": this order) and their
#: derivatives.
STATES = ("theta1", "theta2", "omega1", "omega2")
DERIVATIVES = ("der(theta1)", "der(theta2)", "der(omega1)", "der(omega2)")
#: The loop's tolerance against the Gauss-Seidel CS run (the issue's 1e-8 rad).
LOOP_TOL = 1e-8


# -- the paper's equations, written independently of the FMU ----------------------------------

def paper_rhs(p, tau):
    """``x' = f(x)`` for ``x = (θ1, θ2, θ̇1, θ̇2)`` of eqs (16)-(21) (test_physics.py's
    docstring) under the constant torque ``tau``:
    ``J0(θ) θ̈ = τ − D0(θ) θ̇² − F0 θ̇``, solved for θ̈ by Cramer's rule."""
    j11, j12, j22 = inertia(p)
    f1, f2 = p["f1"], p["f2"]
    tau1, tau2 = tau

    def f(_t, x):
        th1, th2, w1, w2 = x
        c, s = math.cos(th2 - th1), math.sin(th2 - th1)
        r1 = tau1 + j12 * s * w2 * w2 - (f1 + f2) * w1 + f2 * w2
        r2 = tau2 - j12 * s * w1 * w1 + f2 * w1 - f2 * w2
        a, b, d = j11, j12 * c, j22
        det = a * d - b * b
        return [w1, w2, (d * r1 - b * r2) / det, (a * r2 - b * r1) / det]

    return f


def reference(p, x0, segments):
    """The states at the ends of ``segments`` (``(t0, t1, (tau1, tau2))``, consecutive),
    integrated by DOP853 to rtol 1e-12 from ``x0``, restarting at each segment."""
    x = np.asarray(x0, dtype=float)
    out = []
    for t0, t1, tau in segments:
        sol = solve_ivp(paper_rhs(p, tau), (t0, t1), x, method="DOP853", rtol=1e-12,
                        atol=1e-14)
        assert sol.success, sol.message
        x = sol.y[:, -1]
        out.append(x)
    return np.array(out)


# -- the archives -----------------------------------------------------------------------------

def test_every_archive_is_model_exchange_and_co_simulation(registry_fmu):
    """Both interfaces, one modelIdentifier (the Reference FMUs' layout), time events only,
    and FMPy's validation finds nothing."""
    path = fmu_archive(registry_fmu["modelIdentifier"])
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier \
        == registry_fmu["modelIdentifier"]
    assert md.numberOfEventIndicators == 0


def test_plant_states_and_derivatives(plant_md):
    """The states θ1, θ2, ω1, ω2 in that order, their derivatives local variables declared in
    <Derivatives>, with the dependencies the equations have: θ̇i = ωi; θ̈ depends on both
    angles (through θ2 − θ1), both rates (Coriolis, friction) and both torques."""
    md = plant_md
    assert md.numberOfContinuousStates == 4
    ders = [d.variable for d in md.derivatives]
    assert [v.name for v in ders] == list(DERIVATIVES)
    assert [v.derivative.name for v in ders] == list(STATES)
    units = {"der(theta1)": "rad/s", "der(theta2)": "rad/s", "der(omega1)": "rad/s2",
             "der(omega2)": "rad/s2"}
    for v in ders:
        assert (v.type, v.causality, v.variability) == ("Real", "local", "continuous"), v.name
        assert v.unit == units[v.name], v.name
    deps = {d.variable.name: None if d.dependencies is None else {x.name for x in d.dependencies}
            for d in md.derivatives}
    assert deps["der(theta1)"] == {"omega1"}
    assert deps["der(theta2)"] == {"omega2"}
    for n in ("der(omega1)", "der(omega2)"):
        assert deps[n] == {"theta1", "theta2", "omega1", "omega2", "tau1", "tau2"}, n


def test_controller_and_trajectory_have_no_states(controller_md, trajectory_fmu):
    for md in (controller_md, read_model_description(str(trajectory_fmu))):
        assert md.numberOfContinuousStates == 0 and md.derivatives == []
    v = {v.name: v for v in controller_md.modelVariables}["sample_period"]
    assert (v.type, v.causality, v.variability, v.unit) == ("Real", "parameter", "fixed", "s")
    assert float(v.start) == 1e-3


# -- FMPy's own Model Exchange simulation -----------------------------------------------------

#: A piecewise-constant torque profile (N.m), held from each time to the next: the joints
#: swing through about a radian with θ2 − θ1 changing, so the inertia coupling acts.
TORQUE_PROFILE = [(0.0, 0.010, -0.004), (0.2, -0.006, 0.005), (0.45, 0.002, 0.0),
                  (0.7, -0.008, -0.003)]
PLANT_START = {"theta1_start": 0.3, "theta2_start": -0.4, "omega1_start": 0.5,
               "omega2_start": -1.0}


def torque_signal(profile, stop):
    """``profile`` as FMPy's input signal: each breakpoint twice (before and after the jump),
    which FMPy's ``Input`` treats as a time event. ``tau_time`` (ignored in Model Exchange)
    stays at its start value 0."""
    rows = []
    for i, (t, tau1, tau2) in enumerate(profile):
        if i > 0:
            rows.append((t, *profile[i - 1][1:], 0.0))
        rows.append((t, tau1, tau2, 0.0))
    rows.append((stop, *profile[-1][1:], 0.0))
    return np.array(rows, dtype=[("time", np.float64), ("tau1", np.float64),
                                 ("tau2", np.float64), ("tau_time", np.float64)])


def test_plant_in_fmpy_me_with_cvode_agrees_with_the_paper_equations(plant_fmu):
    signal = torque_signal(TORQUE_PROFILE, STOP)
    result = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode",
                          relative_tolerance=1e-10, stop_time=STOP, output_interval=0.01,
                          input=signal, start_values=PLANT_START, output=list(STATES),
                          record_events=False)
    t = result["time"]
    assert np.allclose(t, np.arange(101) * 0.01, rtol=0, atol=1e-12)
    # The reference at every output time, restarting at the torque's jumps.
    jumps = [p[0] for p in TORQUE_PROFILE]
    x0 = [PLANT_START[n + "_start"] for n in STATES]
    segments = []
    for a, b in zip(t[:-1], t[1:]):
        k = max(i for i, tj in enumerate(jumps) if tj <= a + 1e-12)
        segments.append((a, b, TORQUE_PROFILE[k][1:]))
    ref = np.vstack([x0, reference(TABLE2, x0, segments)])
    for i, n in enumerate(STATES[:2]):
        err = np.max(np.abs(result[n] - ref[:, i]))
        assert err <= 1e-8, f"{n}: {err:.2e} rad"
    # Not a trivial motion: both joints move, and relative to each other.
    rel = ref[:, 1] - ref[:, 0]
    assert rel.max() - rel.min() > 0.5


def test_controller_alone_in_fmpy_me_holds_its_torques_between_samples(controller_fmu):
    """Inputs held (start values): the torques change only at the sample instants k·T, jump
    at step_time (the internal reference's step), and equal what the CS controller gives
    at the same instants (a Gauss-Seidel master sets the angles, then reads the torques)."""
    inputs = {"theta1": 0.01, "theta2": -0.02}
    for period in (1e-3, 2e-3):
        r = simulate_fmu(str(controller_fmu), fmi_type="ModelExchange", stop_time=0.3,
                         output_interval=2.5e-4, start_values={**inputs, "sample_period": period},
                         output=["tau1", "tau2"], record_events=True)
        changes = 0
        for a, b in zip(r[:-1], r[1:]):
            if (a["tau1"], a["tau2"]) != (b["tau1"], b["tau2"]):
                changes += 1
                # A change happens at one instant (the rows before and after the event),
                # and that instant is a sample instant.
                assert a["time"] == b["time"], (a, b)
                k = round(a["time"] / period)
                assert abs(a["time"] - k * period) <= 1e-12, a["time"]
        assert changes > 10, changes
        # The CS controller at h = period, driven with the same inputs.
        n = round(0.3 / period)
        with Slave(controller_fmu, name="cs") as s:
            s.setup(0.0, 0.3)
            s.initialize({"master_algorithm": 1})
            cs = []
            for k in range(n):
                s.set(inputs)
                cs.append((k * period, *s.get(["tau1", "tau2"])))
                s.do_step(k * period, period)
            s.terminate()
        after = {}
        for row in r:  # the last row at each time: after the event
            after[round(row["time"] / 2.5e-4)] = (row["tau1"], row["tau2"])
        for t, tau1, tau2 in cs:
            me = after[round(t / 2.5e-4)]
            assert abs(me[0] - tau1) <= 1e-12 and abs(me[1] - tau2) <= 1e-12, (t, me, tau1)
        assert any(abs(t1) > 1e-3 for _, t1, _ in cs[round(0.1 / period):])


def test_trajectory_alone_in_fmpy_me_is_its_cs_function_of_time(trajectory_fmu):
    outputs = ["theta1_ref", "theta2_ref", "omega1_ref", "omega2_ref", "x_ref", "y_ref"]
    for path in (2, 3):
        kw = dict(stop_time=1.5, output_interval=1e-3, start_values={"path": path},
                  output=outputs)
        me = simulate_fmu(str(trajectory_fmu), fmi_type="ModelExchange", record_events=False,
                          **kw)
        cs = simulate_fmu(str(trajectory_fmu), fmi_type="CoSimulation", **kw)
        assert len(me) == len(cs) == 1501
        for n in outputs:
            np.testing.assert_allclose(me[n], cs[n], rtol=0, atol=1e-12, err_msg=f"{path} {n}")
        assert np.ptp(me["x_ref"]) > 1e-3


# -- the ME master --------------------------------------------------------------------------

class _Rhs:
    """A plant stand-in for ``integrate``: the paper's right-hand side, no FMU."""

    needs_completed_integrator_step = False

    def __init__(self, f):
        self.f, self.t, self.x = f, None, None

    def set_time(self, t):
        self.t = t

    def set_states(self, x):
        self.x = np.array(x)

    def derivatives(self):
        return np.array(self.f(self.t, self.x))


def test_integrate_steps_as_solve_ivp():
    """``integrate`` drives SciPy's DOP853 step by step (to call CompletedIntegratorStep
    after each accepted step) and ends where ``solve_ivp(method="DOP853")`` ends, bit for
    bit."""
    f = paper_rhs(TABLE2, (0.01, -0.004))
    x0 = [0.3, -0.4, 0.5, -1.0]
    seg = integrate(_Rhs(f), [], 0.0, x0, 0.25, rtol=1e-10, atol=1e-12)
    sol = solve_ivp(f, (0.0, 0.25), x0, method="DOP853", rtol=1e-10, atol=1e-12)
    assert seg.t == 0.25 and not seg.step_event and not seg.terminate
    assert np.array_equal(seg.x, sol.y[:, -1])
    assert seg.steps == len(sol.t) - 1 and seg.evaluations == sol.nfev


PARAMETER_SETS = {"imc": None, "pid": "pid"}


def ssp_set(plant_fmu, name):
    """The parameter set ``name`` of the shipped ScaraRobot.ssp (None: its defaults)."""
    if name is None:
        return {}
    return dict(systems.load(systems.ROBOT, plant_fmu.parent).parameter_sets[name])


@pytest.mark.parametrize("parameter_set", PARAMETER_SETS.values(), ids=PARAMETER_SETS.keys())
def test_me_closed_loop_equals_gauss_seidel_cs(plant_fmu, controller_fmu, parameter_set):
    parameters = ssp_set(plant_fmu, parameter_set)
    cs = run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP, parameters=parameters)
    me = run_coupled_me(plant_fmu, controller_fmu, h=H, stop=STOP, parameters=parameters)
    assert me.dtype.names == COUPLED_COLUMNS
    assert np.array_equal(me["time"], cs["time"])
    d = {n: float(np.max(np.abs(me[n] - cs[n]))) for n in COUPLED_COLUMNS[1:]}
    print(f"{parameter_set or 'imc'}: max |ME - CS| " +
          ", ".join(f"{n} {v:.1e}" for n, v in d.items()))
    assert d["theta1"] <= LOOP_TOL and d["theta2"] <= LOOP_TOL, d
    # The paper's scenario: θ1 steps to 30° at 0.1 s and gets there.
    assert abs(math.degrees(me["theta1"][-1]) - 30.0) < 0.5


def test_me_closed_loop_against_the_paper_equations(plant_fmu, controller_fmu):
    """The ME loop's angles are the paper's plant driven by the loop's own torques, held
    from each sample to the next (eqs 16-21, integrated here)."""
    me = run_coupled_me(plant_fmu, controller_fmu, h=H, stop=STOP)
    segments = [(a["time"], b["time"], (a["tau1"], a["tau2"])) for a, b in zip(me[:-1], me[1:])]
    ref = reference(TABLE2, [0.0] * 4, segments)
    for i, n in enumerate(("theta1", "theta2")):
        err = float(np.max(np.abs(me[n][1:] - ref[:, i])))
        assert err <= 1e-9, f"{n}: {err:.2e} rad"


def test_me_closed_loop_follows_the_sample_period(plant_fmu, controller_fmu):
    """h = sample_period = 0.5 ms: the sampled-data loop of the CS run at h = 0.5 ms."""
    h = 5e-4
    cs = run_coupled(plant_fmu, controller_fmu, h=h, stop=0.5)
    me = run_coupled_me(plant_fmu, controller_fmu, h=h, stop=0.5)
    assert np.max(np.abs(me["theta1"] - cs["theta1"])) <= LOOP_TOL
    # and differs from the 1 ms loop by far more than that (the sampling error is O(h)).
    slow = run_coupled_me(plant_fmu, controller_fmu, h=H, stop=0.5)
    assert np.max(np.abs(me["theta1"][::2] - slow["theta1"])) > 100 * LOOP_TOL


def test_me_loop_with_trajectory_equals_gauss_seidel_cs(plant_fmu, controller_fmu,
                                                       trajectory_fmu):
    cs = run_with_trajectory(plant_fmu, controller_fmu, trajectory_fmu, "line", stop=STOP)
    me = run_with_trajectory_me(plant_fmu, controller_fmu, trajectory_fmu, "line", stop=STOP)
    assert me.dtype.names == TRAJECTORY_COLUMNS and len(me) == len(cs)
    for n in ("theta1", "theta2", "plant.x", "plant.y"):
        err = float(np.max(np.abs(me[n] - cs[n])))
        assert err <= LOOP_TOL, f"{n}: {err:.2e}"
    for n in TRAJECTORY_COLUMNS[5:9]:
        np.testing.assert_allclose(me[n], cs[n], rtol=0, atol=1e-12, err_msg=n)
