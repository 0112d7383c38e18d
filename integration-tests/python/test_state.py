"""FMU state, reloading and instance reuse through FMPy (docs/design/fmi2-export.md §7, §9, §13).

Results are compared by their float bits: a restored or reused instance must continue
exactly as the original.
"""

import numpy as np
from fmpy import instantiate_fmu, simulate_fmu

from scara_sweep.fmpy_master import PLANT_OUTPUTS, Slave, run_open_loop

TORQUE = (0.01, -0.005)
H, N, MID = 1e-3, 1000, 500


def bits(result):
    """The result's float columns as raw 64-bit patterns (NaN-safe, -0.0-aware)."""
    return {n: result[n].view(np.uint64).copy() for n in result.dtype.names}


def assert_bit_identical(a, b):
    assert a.dtype.names == b.dtype.names
    assert len(a) == len(b)
    ba, bb = bits(a), bits(b)
    for n in a.dtype.names:
        assert np.array_equal(ba[n], bb[n]), f"{n} differs"


def started(path, name="plant", **kw):
    s = Slave(path, name=name, **kw)
    s.setup(0.0, N * H)
    s.initialize({"theta1_start": 0.2, "omega2_start": 1.5})
    return s


def test_get_set_fmu_state_mid_run(plant_fmu):
    with started(plant_fmu) as s:
        s.step_open_loop(TORQUE, H, 0, MID)
        state = s.get_state()
        first = s.result(s.step_open_loop(TORQUE, H, MID, N))
        s.set_state(state)
        # The restored instance reports the time of the snapshot.
        assert s.last_successful_time() == MID * H
        again = s.result(s.step_open_loop(TORQUE, H, MID, N))
        # Overwrite the same state at the end, restore once more.
        s.set_state(state)
        third = s.result(s.step_open_loop(TORQUE, H, MID, N))
        s.free_state(state)
        s.terminate()
    assert_bit_identical(first, again)
    assert_bit_identical(first, third)


def test_serialized_state_continues_in_another_instance(plant_fmu, tmp_path):
    with started(plant_fmu) as s:
        s.step_open_loop(TORQUE, H, 0, MID)
        state = s.get_state()
        data = s.serialize(state)
        s.free_state(state)
        assert isinstance(data, bytes) and len(data) > 0
        first = s.result(s.step_open_loop(TORQUE, H, MID, N))
        s.terminate()

    # A fresh instance from a separate extraction: deserialize and set the state, no
    # SetupExperiment or initialization (as simulate_fmu(fmu_state=...) does).
    with Slave(plant_fmu, name="restored", unzipdir=tmp_path / "other") as r:
        state = r.deserialize(data)
        r.set_state(state)
        r.free_state(state)
        again = r.result(r.step_open_loop(TORQUE, H, MID, N))
        # Serializing the restored instance's state at its end gives bytes of the same size.
        end = r.get_state()
        assert len(r.serialize(end)) == len(data)
        r.free_state(end)
        r.terminate()
    assert_bit_identical(first, again)


def test_simulate_fmu_from_serialized_state(plant_fmu):
    """simulate_fmu(fmu_state=bytes) runs Instantiate, DeSerialize, SetFMUstate and DoStep."""
    with started(plant_fmu) as s:
        s.step_open_loop(TORQUE, H, 0, MID)
        state = s.get_state()
        data = s.serialize(state)
        s.free_state(state)
        tail = s.result(s.step_open_loop(TORQUE, H, MID, N))
        s.terminate()
    # The state holds the inputs too, so no start values are needed.
    r = simulate_fmu(str(plant_fmu), fmu_state=data, start_time=MID * H, stop_time=N * H,
                     output_interval=H)
    assert len(r) == N - MID + 1
    for n in PLANT_OUTPUTS:
        # FMPy's h = t_next - t carries round-off noise, hence not bit-identical.
        np.testing.assert_allclose(r[n][1:], tail[n], rtol=0, atol=1e-10, err_msg=n)


def test_simulate_fmu_twice_in_one_process(plant_fmu):
    sv = {"tau1": 0.01, "tau2": -0.005, "theta2_start": 0.5}
    a = simulate_fmu(str(plant_fmu), start_values=sv)
    b = simulate_fmu(str(plant_fmu), start_values=sv)  # the library was unloaded in between
    assert_bit_identical(a, b)


def test_fixed_step_master_twice_in_one_process(plant_fmu):
    a = run_open_loop(plant_fmu, TORQUE)
    b = run_open_loop(plant_fmu, TORQUE)
    assert_bit_identical(a, b)


def test_reuse_loop_with_reset(plant_fmu, plant_md, plant_unzipdir):
    """FMPy's efficient loop: one instance, simulate_fmu(fmu_instance=...), reset(), repeat.
    Each run must equal a fresh simulation; a run with no start values after runs with
    changed parameters must be the default run (Reset restores start values)."""
    cases = [
        {"m2": 0.08},
        {"m2": 0.05, "theta1_start": 0.4},
        {},
        {"f1": 0.0, "omega1_start": -1.0},
        {"m2": 0.08},
    ]
    torque = {"tau1": 0.01, "tau2": -0.005}
    fmu = instantiate_fmu(str(plant_unzipdir), plant_md, fmi_type="CoSimulation")
    try:
        reused = []
        for case in cases:
            reused.append(simulate_fmu(str(plant_unzipdir), start_values={**torque, **case},
                                       model_description=plant_md, fmu_instance=fmu,
                                       output_interval=0.003))
            fmu.reset()
    finally:
        fmu.freeInstance()
    for case, r in zip(cases, reused):
        fresh = simulate_fmu(str(plant_fmu), start_values={**torque, **case}, output_interval=0.003)
        assert_bit_identical(r, fresh)
    assert_bit_identical(reused[0], reused[-1])
    assert not np.array_equal(reused[0]["theta1"], reused[2]["theta1"])


def test_extract_into_directory_with_space(plant_fmu, tmp_path):
    """The resource URI FMPy sends then holds %20; the FMU must accept it."""
    unzipdir = tmp_path / "dir with space"
    with Slave(plant_fmu, name="spaced", unzipdir=unzipdir) as s:
        assert " " in str(s.unzipdir)
        assert "%20" in (s.unzipdir / "resources").as_uri()
    spaced = run_open_loop(plant_fmu, TORQUE, unzipdir=unzipdir)
    plain = run_open_loop(plant_fmu, TORQUE)
    assert_bit_identical(spaced, plain)
