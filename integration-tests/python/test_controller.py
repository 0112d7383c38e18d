"""ScaraController.fmu through FMPy (docs/design/fmi2-export.md §1, §5, §9, §10, §13): validation, the
model description, simulate_fmu with the internal and an external reference, the FMU2Slave
master (feedthrough, FMU state, reset reuse), and the closed loop with ScaraPlant.fmu against
the Rust master `scara-master closed-loop`.

Expected values come from the design and the paper's formulas, not from an earlier run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import instantiate_fmu, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import scara_master
from scara_sweep.fmpy_master import COUPLED_COLUMNS, Slave, run_coupled

H, N, MID = 1e-3, 1000, 500
INPUTS = ["theta1", "theta2", "theta1_ref", "theta2_ref"]
RECORDED = ["tau1", "tau2", "theta1_ref_filtered", "theta2_ref_filtered",
            "model_theta1", "model_theta2"]
STEP_THETA1 = math.radians(30.0)


def bits(values):
    return np.asarray(values, dtype=np.float64).view(np.uint64)


def assert_bit_identical(a, b, what=""):
    assert a.dtype.names == b.dtype.names, what
    assert len(a) == len(b), what
    for n in a.dtype.names:
        assert np.array_equal(bits(a[n]), bits(b[n])), f"{what}: {n} differs"


def measured(t):
    """Measured angles that vary every step (rad)."""
    return 0.3 * math.sin(7 * t) + 0.1 * t, 0.2 - 0.2 * math.cos(5 * t)


def external(t):
    """External references that vary every step (rad)."""
    return 0.5 * t, -0.25 * t * t


def started(path, parameters=None, name="controller", **kw):
    s = Slave(path, name=name, **kw)
    s.setup(0.0, N * H)
    s.initialize(parameters)
    return s


def drive(s, k0, k1):
    """Steps k0..k1 at t_k = k*h: sets the inputs, records RECORDED (the feedthrough at t_k),
    steps. Returns a structured array with a time column."""
    rows = []
    for k in range(k0, k1):
        t = k * H
        th1, th2 = measured(t)
        r1, r2 = external(t)
        s.set({"theta1": th1, "theta2": th2, "theta1_ref": r1, "theta2_ref": r2})
        rows.append((t, *s.get(RECORDED)))
        s.do_step(t, H)
    return s.result(rows, RECORDED)


# -- archive and model description ----------------------------------------------------------

def test_validate_fmu_reports_no_problem(controller_fmu):
    assert validate_fmu(str(controller_fmu)) == []


def test_switches_are_integers(controller_md):
    """The control-law switches are plain Integer parameters with min/max and a description
    that names every value: libcosim ignores FMI 2.0 Enumerations and Ecos cannot set them."""
    assert list(controller_md.typeDefinitions) == []
    by_name = {v.name: v for v in controller_md.modelVariables}
    switches = {
        # name: (value reference, start, min, max, words the description must name)
        "mode": (30, 1, 1, 2, ["1 = IMC", "2 = PID"]),
        "structure": (31, 1, 1, 2, ["1 = classical", "2 = literal"]),
        "reference": (32, 1, 1, 2, ["1 = internal step", "2 = external"]),
        "master_delay": (33, -1, -1, 1, ["-1 (default) = as master_algorithm",
                                         "0 = Gauss-Seidel", "1 = Jacobi"]),
        "master_algorithm": (34, 0, 0, 4, ["0 (default) = automatic", "1 = Gauss-Seidel",
                                           "2 = Jacobi", "3 = staggered, plant stepped first",
                                           "4 = staggered, controller stepped first"]),
    }
    for name, (vr, start, lo, hi, words) in switches.items():
        v = by_name[name]
        assert (v.type, v.valueReference, int(v.start), int(v.min), int(v.max)) == (
            "Integer", vr, start, lo, hi), name
        assert (v.causality, v.variability, v.initial) == ("parameter", "fixed", "exact"), name
        assert v.declaredType is None, name
        for w in words:
            assert w in v.description, (name, w)


def test_variables(controller_md):
    md = controller_md
    by_name = {v.name: v for v in md.modelVariables}
    assert len(by_name) == len(md.modelVariables) == 43, "duplicate or missing names"
    assert md.coSimulation.modelIdentifier == "ScaraController"
    assert md.coSimulation.canHandleVariableCommunicationStepSize is True
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    # Non-Real parameters must say variability="fixed" (the default would be continuous).
    for name in ("mode", "structure", "reference", "master_delay", "master_algorithm", "n1",
                 "n2"):
        v = by_name[name]
        assert (v.causality, v.variability, v.initial) == ("parameter", "fixed", "exact"), name
    for name in ("n1", "n2"):
        v = by_name[name]
        assert (v.type, int(v.start), int(v.min), int(v.max)) == ("Integer", 3, 3, 6)
    for name in INPUTS:
        v = by_name[name]
        assert (v.causality, v.variability, v.type, float(v.start), v.unit) == (
            "input", "continuous", "Real", 0.0, "rad"), name
    for name in ("tau1", "tau2"):
        v = by_name[name]
        assert (v.causality, v.initial, v.start, v.unit) == ("output", "calculated", None, "N.m")
    v = by_name["tau_time"]
    assert (v.causality, v.initial, v.start, v.unit) == ("output", "calculated", None, "s")
    for name in ("Tr1_effective", "Tr2_effective"):
        v = by_name[name]
        assert (v.causality, v.variability, v.initial) == ("calculatedParameter", "fixed",
                                                           "calculated")
    assert float(by_name["lambda1"].start) == 0.01 and float(by_name["Tr1"].start) < 0
    assert float(by_name["step_time"].start) == 0.1
    assert float(by_name["step_theta1"].start) == STEP_THETA1
    # Model Exchange: the sampling period of the time events, a fixed parameter > 0 (1 ms),
    # and the <ModelExchange> element under the same identifier, without states.
    v = by_name["sample_period"]
    assert (v.causality, v.variability, v.initial, v.unit, float(v.start), float(v.min)) == (
        "parameter", "fixed", "exact", "s", 1e-3, 0.0)
    assert md.modelExchange.modelIdentifier == "ScaraController"
    assert md.numberOfContinuousStates == 0 and md.numberOfEventIndicators == 0


def test_model_structure(controller_md):
    md = controller_md
    assert [u.variable.name for u in md.outputs] == ["tau1", "tau2", "tau_time"]
    for u in md.outputs[:2]:
        # Direct feedthrough: each torque depends on the four inputs.
        assert [d.name for d in u.dependencies] == INPUTS, u.variable.name
        assert u.dependenciesKind == ["dependent"] * 4
    # The torques' time stamp depends on no input.
    assert md.outputs[2].dependencies == []
    unknowns = [u.variable.name for u in md.initialUnknowns]
    assert unknowns == ["tau1", "tau2", "tau_time", "Tr1_effective", "Tr2_effective"]
    assert md.derivatives == []


# -- simulate_fmu ------------------------------------------------------------------------------

def test_simulate_fmu_with_defaults(controller_fmu):
    """The internal step at 0.1 s; theta inputs stay 0 (no plant): the torques are 0 before,
    then non-zero and finite."""
    r = simulate_fmu(str(controller_fmu), output=["tau1", "tau2", "theta1_ref_filtered"])
    assert len(r) == 1001
    assert np.array_equal(r["time"], np.arange(1001) * 1e-3)
    for n in r.dtype.names:
        assert np.all(np.isfinite(r[n])), n
    before = r["time"] <= 0.1
    assert np.all(r["tau1"][before] == 0.0) and np.all(r["tau2"][before] == 0.0)
    assert np.all(r["tau1"][~before] != 0.0)
    # The filtered step r1 (1 - exp(-(t - 0.1)/Tr)), Tr = 3 lambda = 0.03.
    t = r["time"][~before]
    want = STEP_THETA1 * -np.expm1(-(t - 0.1) / 0.03)
    np.testing.assert_allclose(r["theta1_ref_filtered"][~before], want, rtol=0, atol=1e-12)


def test_simulate_fmu_with_external_reference(controller_fmu):
    """reference = external: the input table is a ramp to 0.5 s then a hold (joint 1) and a
    falling ramp (joint 2); FMPy interpolates it linearly and sets it at each communication
    point t_k. The filter output is then the exact ZOH filter of those samples:
    r_f(t_k+1) = r_f(t_k) + (1 - exp(-h_k/Tr)) (r(t_k) - r_f(t_k)), from r_f(0) = r(0)."""
    table_t = np.array([0.0, 0.5, 1.0])
    table = {"theta1_ref": np.array([0.1, 0.6, 0.6]), "theta2_ref": np.array([-0.2, 0.3, -0.4])}
    signal = np.array(
        list(zip(table_t, np.zeros(3), np.zeros(3), table["theta1_ref"], table["theta2_ref"])),
        dtype=[("time", np.float64)] + [(n, np.float64) for n in INPUTS],
    )
    tr = {"theta1_ref": 0.03, "theta2_ref": 0.05}  # Tr1 automatic (3 * 0.01), Tr2 set
    r = simulate_fmu(str(controller_fmu), start_values={"reference": 2, "Tr2": tr["theta2_ref"]},
                     input=signal, output=["theta1_ref_filtered", "theta2_ref_filtered",
                                           "tau1", "tau2"])
    assert len(r) == 1001 and abs(r["time"][-1] - 1.0) <= 1e-12
    t = r["time"]
    for name in ("theta1_ref", "theta2_ref"):
        sampled = np.interp(t, table_t, table[name])
        want = np.empty_like(t)
        want[0] = sampled[0]
        for k in range(len(t) - 1):
            a = -math.expm1(-(t[k + 1] - t[k]) / tr[name])
            want[k + 1] = want[k] + a * (sampled[k] - want[k])
        got = r[f"{name}_filtered"]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=name)
        # Not a vacuous comparison: the filter lags the sampled input.
        assert np.max(np.abs(got - sampled)) > 1e-3, name
    for n in ("tau1", "tau2"):
        assert np.all(np.isfinite(r[n])), n


def test_simulate_fmu_twice_in_one_process(controller_fmu):
    sv = {"mode": 2, "theta1": 0.01}
    a = simulate_fmu(str(controller_fmu), start_values=sv)
    b = simulate_fmu(str(controller_fmu), start_values=sv)  # the library was unloaded between
    assert_bit_identical(a, b)
    assert np.any(a["tau1"] != 0.0)


# -- FMU2Slave master -------------------------------------------------------------------------

def test_direct_feedthrough(controller_fmu):
    """setReal(theta1) changes getReal(tau) at once, without doStep, linearly in theta1."""
    with started(controller_fmu) as s:
        assert s.get(["tau1", "tau2"]) == [0.0, 0.0]
        taus = []
        for theta1 in (0.0, 0.01, 0.02):
            s.set({"theta1": theta1})
            taus.append(s.get(["tau1", "tau2"]))
        (a1, a2), (b1, b2), (c1, c2) = taus
        assert b1 != a1 and b2 != a2
        assert math.isclose(c1 - a1, 2 * (b1 - a1), rel_tol=1e-12)
        assert math.isclose(c2 - a2, 2 * (b2 - a2), rel_tol=1e-12)
        # An error r - y < 0 pushes joint 1 back: the gain is -J11 * 3/lambda^2 < 0.
        assert b1 < 0
        s.do_step(0.0, H)
        s.terminate()


CONFIGS = {
    "imc-classical": {},
    "imc-literal": {"structure": 2, "n1": 6, "n2": 5},
    "pid": {"mode": 2, "Kp2": 2.0},
    "external": {"reference": 2, "Tr2": 0.05},
}


@pytest.mark.parametrize("parameters", CONFIGS.values(), ids=CONFIGS.keys())
def test_fmu_state_and_serialization_round_trip(controller_fmu, tmp_path, parameters):
    with started(controller_fmu, parameters) as s:
        drive(s, 0, MID)
        state = s.get_state()
        first = drive(s, MID, N)
        s.set_state(state)
        again = drive(s, MID, N)
        data = s.serialize(state)
        s.free_state(state)
        s.terminate()
    assert_bit_identical(first, again, "setFMUstate")
    # A fresh instance of a separate extraction: deserialize and set, no initialization and
    # no parameters (the state carries them).
    with Slave(controller_fmu, name="restored", unzipdir=tmp_path / "other") as r:
        state = r.deserialize(data)
        r.set_state(state)
        r.free_state(state)
        restored = drive(r, MID, N)
        end = r.get_state()
        assert len(r.serialize(end)) == len(data)
        r.free_state(end)
        r.terminate()
    assert_bit_identical(first, restored, "deserialized")


def test_reset_reuse_loop(controller_fmu, controller_md, controller_unzipdir):
    """FMPy's efficient loop: one instance, simulate_fmu(fmu_instance=...), reset(), repeat.
    Each run equals a fresh simulation; a run with no start values after runs with changed
    parameters is the default run (Reset restores start values, enumerations included)."""
    inputs = {"theta1": 0.01, "theta2": -0.02}
    cases = [{"mode": 2}, {"structure": 2, "lambda1": 0.02}, {}, {"n1": 4, "Tr2": 0.0}, {"mode": 2}]
    output = ["tau1", "tau2", "theta1_ref_filtered"]
    fmu = instantiate_fmu(str(controller_unzipdir), controller_md, fmi_type="CoSimulation")
    try:
        reused = []
        for case in cases:
            reused.append(simulate_fmu(str(controller_unzipdir), start_values={**inputs, **case},
                                       model_description=controller_md, fmu_instance=fmu,
                                       output=output, output_interval=0.003))
            fmu.reset()
    finally:
        fmu.freeInstance()
    for case, r in zip(cases, reused):
        fresh = simulate_fmu(str(controller_fmu), start_values={**inputs, **case},
                             output=output, output_interval=0.003)
        assert_bit_identical(r, fresh, str(case))
    assert_bit_identical(reused[0], reused[-1])
    assert not np.array_equal(reused[0]["tau1"], reused[2]["tau1"])


# -- closed loop ------------------------------------------------------------------------------

def closed_loop_args(parameters):
    args = ["closed-loop", "--step", repr(H), "--stop", repr(N * H)]
    for name, value in parameters.items():
        args += ["--set", f"{name}={value!r}"]
    return args


@pytest.mark.parametrize(
    "parameters",
    [{}, {"plant.m2": 0.08, "controller.mode": 2}, {"controller.structure": 2}],
    ids=["defaults", "pid-with-plant-m2", "literal"],
)
def test_coupled_loop_agrees_with_rust_master(plant_fmu, controller_fmu, parameters):
    # The Rust master first: it rebuilds the archives if they are older than their sources.
    theirs = scara_master([plant_fmu, controller_fmu], closed_loop_args(parameters),
                          COUPLED_COLUMNS)
    ours = run_coupled(plant_fmu, controller_fmu, h=H, stop=N * H, parameters=parameters)
    assert len(ours) == len(theirs) == N + 1
    assert np.array_equal(ours["time"], np.arange(N + 1) * H)
    np.testing.assert_allclose(theirs["time"], ours["time"], rtol=0, atol=1e-15)
    for n in COUPLED_COLUMNS[1:]:
        np.testing.assert_allclose(theirs[n], ours[n], rtol=0, atol=1e-12, err_msg=n)
        assert np.all(np.isfinite(ours[n])), n
    if not parameters:
        # The paper's scenario (section 4.2): theta1 -> 30 deg, theta2 stays near 0.
        assert abs(math.degrees(ours["theta1"][-1]) - 30.0) < 0.05
        assert np.max(np.abs(np.degrees(ours["theta2"]))) < 0.2
