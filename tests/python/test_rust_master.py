"""The same FMU under three masters: this package's FMU2Slave master, FMPy's simulate_fmu and
the Rust master `scara-master` (the `fmi` crate's importer, tests/src/bin).

The fixed-step masters both step at t = k*h with the same h, so they must agree to
round-off (1e-12 rad); simulate_fmu's h = t_next - t carries noise, hence 1e-10.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import PROJECT_ROOT
from master import PLANT_OUTPUTS, run_open_loop

TAU1, TAU2, H, STOP = 0.01, -0.005, 0.001, 1.0
COLUMNS = ("time", *PLANT_OUTPUTS)
CARGO = os.environ.get("CARGO", "cargo")
# The master's build profile does not change a number (the FMU is the same release .so and the
# master only does t = k*h). Debug by default: `cargo xtask test` has built it already in its
# `cargo test --workspace --all-targets` stage, whereas a cold release build of the `fmi` crate
# takes over a minute. SCARA_MASTER_PROFILE=release runs the contract's `--release` form.
PROFILE = os.environ.get("SCARA_MASTER_PROFILE", "dev")
BUILD_TIMEOUT = 1800


@functools.lru_cache(maxsize=None)
def has_master_binary() -> bool:
    try:
        out = subprocess.run(
            [CARGO, "metadata", "--no-deps", "--format-version", "1"],
            cwd=PROJECT_ROOT, capture_output=True, text=True, check=True, timeout=120,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return False
    for package in json.loads(out)["packages"]:
        if package["name"] == "integration-tests":
            return any(t["name"] == "scara-master" and "bin" in t["kind"]
                       for t in package["targets"])
    return False


def master_env(plant_fmu: Path) -> dict[str, str]:
    """The environment for cargo and `scara-master`, which finds the archive in
    `$CARGO_TARGET_DIR/fmu` (made absolute here: cargo runs in the project root, while a
    relative value is meant from our working directory, as cargo and xtask read it)."""
    env = dict(os.environ)
    target = env.get("CARGO_TARGET_DIR")
    target_dir = (Path.cwd() / target).resolve() if target else PROJECT_ROOT / "target"
    if target:
        env["CARGO_TARGET_DIR"] = str(target_dir)
    theirs = target_dir / "fmu" / plant_fmu.name
    if not (theirs.is_file() and os.path.samefile(theirs, plant_fmu)):
        pytest.fail(f"scara-master would load {theirs}, not the archive under test {plant_fmu} "
                    "(set CARGO_TARGET_DIR, not only SCARA_FMU_DIR, to compare them)")
    return env


def scara_master(plant_fmu: Path, args: list[str]) -> np.ndarray:
    """Run `scara-master` as its contract says and parse its CSV into a structured array."""
    if not has_master_binary():
        pytest.skip("the Rust master `scara-master` (integration-tests bin) does not exist yet")
    env = master_env(plant_fmu)
    cmd = [CARGO, "run", "-q", "--profile", PROFILE, "-p", "integration-tests",
           "--bin", "scara-master", "--", *args]
    proc = subprocess.run(cmd, cwd=PROJECT_ROOT, env=env, capture_output=True, text=True,
                          timeout=BUILD_TIMEOUT)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stderr[-4000:]}"
    rows = list(csv.reader(io.StringIO(proc.stdout)))
    rows = [r for r in rows if r]
    header = [c.strip() for c in rows[0]]
    assert header == list(COLUMNS), f"unexpected CSV header {header}"
    data = [tuple(float(c) for c in r) for r in rows[1:]]
    return np.array(data, dtype=[(n, np.float64) for n in COLUMNS])


def open_loop_args(parameters: dict[str, float]) -> list[str]:
    args = ["open-loop", "--tau1", repr(TAU1), "--tau2", repr(TAU2), "--step", repr(H),
            "--stop", repr(STOP)]
    for name, value in parameters.items():
        args += ["--set", f"{name}={value!r}"]
    return args


def assert_same_run(a, b, atol, what):
    assert len(a) == len(b), f"{what}: {len(a)} vs {len(b)} rows"
    np.testing.assert_allclose(a["time"], b["time"], rtol=0, atol=1e-12, err_msg=what)
    for n in PLANT_OUTPUTS:
        np.testing.assert_allclose(a[n], b[n], rtol=0, atol=atol, err_msg=f"{what}: {n}")


@pytest.mark.parametrize(
    "parameters",
    [{}, {"m2": 0.08, "theta1_start": 0.3, "omega2_start": -0.5}],
    ids=["defaults", "with-set"],
)
def test_fmu2slave_master_agrees_with_rust_master(plant_fmu, parameters):
    # The Rust master first: it rebuilds the archive if it is older than its sources.
    theirs = scara_master(plant_fmu, open_loop_args(parameters))
    ours = run_open_loop(plant_fmu, (TAU1, TAU2), parameters, h=H, stop=STOP)
    assert len(theirs) == round(STOP / H) + 1
    # Non-cumulative time: the row after the step from t_k = k*h is labelled t_k + h.
    assert theirs["time"][0] == 0.0
    assert np.array_equal(theirs["time"][1:], np.arange(len(theirs) - 1) * H + H)
    assert_same_run(ours, theirs, 1e-12, "FMU2Slave vs scara-master")


def test_simulate_fmu_agrees_with_fmu2slave_master(plant_fmu):
    ours = run_open_loop(plant_fmu, (TAU1, TAU2), h=H, stop=STOP)
    assert np.array_equal(ours["time"], np.arange(1001) * H)
    sim = simulate_fmu(str(plant_fmu), start_values={"tau1": TAU1, "tau2": TAU2},
                       output_interval=H, stop_time=STOP)
    assert_same_run(sim, ours, 1e-10, "simulate_fmu vs FMU2Slave")
    # The motion is not trivial: both joints move by more than 0.5 rad.
    assert abs(ours["theta1"][-1]) > 0.5 and abs(ours["theta2"][-1]) > 0.5
