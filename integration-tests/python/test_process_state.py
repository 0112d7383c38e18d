"""An FMU state serialized in one process continues bit-identically in another
(docs/design/fmi2-export.md §9: values, never pointers).

A child Python process (this file run as a script, with the same interpreter and venv) runs
plant and controller coupled from 0 to 0.5 s with FMPy, the loop of ``fmpy_master.run_coupled``,
serializes both FMUs' states to files and exits. This process deserializes them into fresh
instances of separate extractions (no setup, no initialization: the states carry parameters,
experiment and lifecycle state), continues to 1 s, and the rows, the child's and its own,
must equal an uninterrupted ``fmpy_master.run_coupled`` bit for bit.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from scara_sweep.fmpy_master import COUPLED_COLUMNS, Slave, run_coupled
from scara_sweep.system import ROBOT, load

H, STOP, HALF = 1e-3, 1.0, 500
N = round(STOP / H)
PARAMETERS = {"plant.m2": 0.07, "plant.theta1_start": 0.1, "controller.step_theta2": 0.2,
              "controller.step_time": 0.05}


def coupled_rows(plant: Slave, controller: Slave, k_start: int, k_stop: int) -> list[tuple]:
    """The body of ``fmpy_master.run_coupled``'s loop for k in [k_start, k_stop): exchange at
    t_k = k*h (angles into the controller, torques into the plant), a row, the steps while
    k < N."""
    rows = []
    for k in range(k_start, k_stop):
        t = k * H
        theta = plant.get(["theta1", "theta2"])
        controller.set({"theta1": theta[0], "theta2": theta[1]})
        tau = controller.get(["tau1", "tau2"])
        plant.set({"tau1": tau[0], "tau2": tau[1]})
        rows.append((t, *theta, *tau))
        if k < N:
            controller.do_step(t, H)
            plant.do_step(t, H)
    return rows


def child(plant_fmu: str, controller_fmu: str, out: Path) -> None:
    """Rows 0..HALF-1 and both states at t = HALF*h into ``out``."""
    per = load(ROBOT, Path(plant_fmu).parent).split(PARAMETERS)
    plant_parameters, controller_parameters = per["plant"], per["controller"]
    with Slave(plant_fmu, name="plant") as plant, \
            Slave(controller_fmu, name="controller") as controller:
        for s, p in ((plant, plant_parameters), (controller, controller_parameters)):
            s.setup(0.0, STOP)  # the whole experiment: the state carries the stop time
            s.set(p)
        for s in (controller, plant):
            s.initialize()
        rows = coupled_rows(plant, controller, 0, HALF)
        for s in (plant, controller):
            state = s.get_state()
            (out / f"{s.name}.state").write_bytes(s.serialize(state))
            s.free_state(state)
    np.save(out / "rows.npy", np.array(rows, dtype=np.float64))
    (out / "pid").write_text(str(os.getpid()))


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def test_state_serialized_by_another_process_continues_bit_identically(
        plant_fmu, controller_fmu, tmp_path):
    out = tmp_path / "states"
    out.mkdir()
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), str(plant_fmu), str(controller_fmu),
         str(out)],
        cwd=Path(__file__).resolve().parent, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert int((out / "pid").read_text()) != os.getpid()

    with Slave(plant_fmu, name="plant", unzipdir=tmp_path / "plant") as plant, \
            Slave(controller_fmu, name="controller", unzipdir=tmp_path / "controller") \
            as controller:
        for s in (plant, controller):
            state = s.deserialize((out / f"{s.name}.state").read_bytes())
            s.set_state(state)
            s.free_state(state)
            assert s.last_successful_time() == HALF * H
        tail = coupled_rows(plant, controller, HALF, N + 1)
        for s in (controller, plant):
            s.terminate()

    whole = run_coupled(plant_fmu, controller_fmu, h=H, stop=STOP, parameters=PARAMETERS)
    expected = np.column_stack([whole[c] for c in COUPLED_COLUMNS])
    head = np.load(out / "rows.npy")
    resumed = np.vstack([head, np.array(tail, dtype=np.float64)])
    assert resumed.shape == expected.shape
    differ = np.flatnonzero((bits(resumed) != bits(expected)).any(axis=1))
    assert differ.size == 0, f"first differing row {differ[:1]}: {resumed[differ[:1]]} vs " \
                             f"{expected[differ[:1]]}"
    # The run is not trivial: the second half moves (the step at 0.05 s, the plant's start).
    assert not np.array_equal(expected[HALF], expected[N])


if __name__ == "__main__":
    child(sys.argv[1], sys.argv[2], Path(sys.argv[3]))
