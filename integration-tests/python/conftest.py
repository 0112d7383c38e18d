"""Shared fixtures for the FMPy tests of the packaged FMUs.

The archives are built by `cargo xtask fmu` (which `cargo xtask test` runs first). They are
looked up in, by priority: `$SCARA_FMU_DIR`, `$CARGO_TARGET_DIR/fmu` (relative to the
working directory, as cargo reads it), `<project root>/target/fmu`, where the project root
is the directory that holds `integration-tests/python`.

Which FMUs there are is not written here: `cargo xtask fmu` writes the registry
(`fmu_registry::FMUS`, fmu-registry/src/lib.rs) next to the archives as `fmus.json`, which
``registry()`` reads; a test function with the argument ``registry_fmu`` runs once per FMU.
Without that file the session stops with "run `cargo xtask fmu` first".

The FMPy master is the sweep package's (``scara_sweep.fmpy_master``, installed in the venv
by `cargo xtask test`); the coupled systems are read from the shipped `.ssp` archives
(``scara_sweep.system``: `$SCARA_SSP_DIR`, else `ssp/` beside the archives' directory).
``scara_master`` runs the Rust master (the `scara-master` binary) to compare with.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Sequence

import numpy as np
import pytest
from fmpy import extract, read_model_description

PYTHON_DIR = Path(__file__).resolve().parent
#: The workspace root (the directory that holds integration-tests/python).
PROJECT_ROOT = PYTHON_DIR.parents[1]

#: Table 2 of the paper: the plant's parameter defaults.
TABLE2 = {
    "m1": 0.080,
    "m2": 0.064,
    "l1": 0.070,
    "l2": 0.056,
    "f1": 0.002,
    "f2": 0.002,
    "h1": 0.0025,
    "h2": 0.0025,
}


def fmu_dir() -> Path:
    env = os.environ.get("SCARA_FMU_DIR")
    if env:
        return Path(env).resolve()
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        return (Path.cwd() / target).resolve() / "fmu"
    return PROJECT_ROOT / "target" / "fmu"


def registry() -> list[dict]:
    """The FMUs of `fmus.json` in ``fmu_dir()``, in the registry's order: per FMU its
    ``modelIdentifier``, ``guid``, ``archive`` (file name in ``fmu_dir()``), ``package`` (the
    cdylib crate), ``folder`` and ``fuzzTarget``."""
    path = fmu_dir() / "fmus.json"
    if not path.is_file():
        pytest.exit(
            f"{path} does not exist: run `cargo xtask fmu` first (it writes the archives and "
            "the FMU list fmus.json; or point SCARA_FMU_DIR / CARGO_TARGET_DIR at the "
            "directory that holds them)",
            returncode=1,
        )
    fmus = json.loads(path.read_text())["fmus"]
    if not fmus:
        pytest.exit(f"{path} lists no FMU", returncode=1)
    return fmus


def registry_entry(model_identifier: str) -> dict:
    """The ``registry()`` entry of ``model_identifier`` (the session stops if there is none)."""
    for entry in registry():
        if entry["modelIdentifier"] == model_identifier:
            return entry
    pytest.exit(
        f"{model_identifier} is not in {fmu_dir() / 'fmus.json'} (fmu_registry::FMUS): run "
        "`cargo xtask fmu` again",
        returncode=1,
    )


def pytest_sessionstart(session):
    """Every test here runs the packaged FMUs: without `fmus.json` the session stops at once,
    with the message of ``registry()``, instead of failing test by test."""
    registry()


def pytest_generate_tests(metafunc):
    """``registry_fmu``: one case per FMU of ``registry()``, named by its model identifier."""
    if "registry_fmu" in metafunc.fixturenames:
        fmus = registry()
        metafunc.parametrize("registry_fmu", fmus, ids=[f["modelIdentifier"] for f in fmus])


def fmu_archive(model_identifier: str) -> Path:
    path = fmu_dir() / registry_entry(model_identifier)["archive"]
    if not path.is_file():
        pytest.exit(
            f"{path} does not exist: build the FMUs first with `cargo xtask fmu` "
            "(or point SCARA_FMU_DIR / CARGO_TARGET_DIR at the directory that holds them)",
            returncode=1,
        )
    return path


#: The folder of the FMI 3.0 archives in ``fmu_dir()`` (`cargo xtask fmu` writes
#: `target/fmu/fmi3/<modelIdentifier>.fmu` beside the FMI 2.0 ones).
FMI3_DIR = "fmi3"


def fmi3_archive(model_identifier: str) -> Path:
    """The FMI 3.0 archive of the registry's FMU ``model_identifier``: its ``fmi3Archive`` in
    `fmus.json` (relative to ``fmu_dir()``), else ``fmi3/<modelIdentifier>.fmu``; the test
    fails if it does not exist (the FMI 2.0 tests do not need it)."""
    entry = registry_entry(model_identifier)
    path = fmu_dir() / entry.get("fmi3Archive", f"{FMI3_DIR}/{model_identifier}.fmu")
    if not path.is_file():
        pytest.fail(f"{path} does not exist: `cargo xtask fmu` writes the FMI 3.0 archives to "
                    f"{FMI3_DIR}/ beside the FMI 2.0 ones (or point SCARA_FMU_DIR / "
                    "CARGO_TARGET_DIR at the directory that holds both)")
    return path


# -- the Rust master -------------------------------------------------------------------------

CARGO = os.environ.get("CARGO", "cargo")
# The master's build profile does not change a number (the FMUs are the same release .so and
# the master only does t = k*h). Debug by default: `cargo xtask test` has built it already in
# its `cargo test --workspace --all-targets` stage, whereas a cold release build of the `fmi`
# crate takes over a minute. SCARA_MASTER_PROFILE=release runs the contract's `--release` form.
PROFILE = os.environ.get("SCARA_MASTER_PROFILE", "dev")
BUILD_TIMEOUT = 1800


@functools.lru_cache(maxsize=None)
def has_master_binary() -> bool:
    """Whether the scara-master package has the `scara-master` binary."""
    try:
        out = subprocess.run(
            [CARGO, "metadata", "--no-deps", "--format-version", "1"],
            cwd=PROJECT_ROOT, capture_output=True, text=True, check=True, timeout=120,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return False
    for package in json.loads(out)["packages"]:
        if package["name"] == "scara-master":
            return any(t["name"] == "scara-master" and "bin" in t["kind"]
                       for t in package["targets"])
    return False


def master_env(archives: Sequence[Path]) -> dict[str, str]:
    """The environment for cargo and `scara-master`, which finds the archives in
    `$CARGO_TARGET_DIR/fmu` (made absolute here: cargo runs in the project root, while a
    relative value is meant from our working directory, as cargo and xtask read it).

    Raises ``ValueError`` unless those are the ``archives`` under test."""
    env = dict(os.environ)
    target = env.get("CARGO_TARGET_DIR")
    target_dir = (Path.cwd() / target).resolve() if target else PROJECT_ROOT / "target"
    if target:
        env["CARGO_TARGET_DIR"] = str(target_dir)
    for archive in archives:
        theirs = target_dir / "fmu" / Path(archive).name
        if not (theirs.is_file() and os.path.samefile(theirs, archive)):
            raise ValueError(
                f"scara-master would load {theirs}, not the archive under test {archive} "
                "(set CARGO_TARGET_DIR, not only SCARA_FMU_DIR, to compare them)")
    return env


def run_scara_master(args: Sequence[str], columns: Sequence[str],
                     archives: Sequence[Path]) -> np.ndarray:
    """Runs `scara-master args...` (through `cargo run`, which builds it if needed) on the
    ``archives`` under test and parses its CSV, whose header must be ``columns``, into a
    structured array. Raises ``RuntimeError`` if it fails."""
    env = master_env(archives)
    cmd = [CARGO, "run", "-q", "--profile", PROFILE, "-p", "scara-master",
           "--bin", "scara-master", "--", *args]
    proc = subprocess.run(cmd, cwd=PROJECT_ROOT, env=env, capture_output=True, text=True,
                          timeout=BUILD_TIMEOUT)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-4000:]}")
    rows = [r for r in csv.reader(io.StringIO(proc.stdout)) if r]
    header = [c.strip() for c in rows[0]]
    if header != list(columns):
        raise RuntimeError(f"unexpected CSV header {header}, expected {list(columns)}")
    data = [tuple(float(c) for c in r) for r in rows[1:]]
    return np.array(data, dtype=[(n, np.float64) for n in columns])


def scara_master(archives: list[Path], args: list[str], columns) -> np.ndarray:
    """`scara-master args...` on the archives under test (``run_scara_master``): skips
    the test while the binary does not exist, fails it if the binary would load other
    archives than ``archives`` or exits with an error."""
    if not has_master_binary():
        pytest.skip("the Rust master `scara-master` (scara-master bin) does not exist yet")
    try:
        master_env(archives)
        return run_scara_master(args, columns, archives)
    except (ValueError, RuntimeError) as e:
        pytest.fail(str(e))


# -- rust-fmi's fmi-sim: a reference importer of the FMI 3.0 archives (test_fmi3.py) ------------

#: The pinned fmi-sim of crates.io (rust-fmi's simulator, on the `fmi` crate 0.8.0 that
#: scara-master uses): installed with `--locked`, so its own Cargo.lock fixes every dependency.
FMI_SIM_VERSION = "0.7.0"
#: An fmi-sim binary to use instead of installing one (its version must be the pin).
FMI_SIM_ENV = "SCARA_FMI_SIM"
INSTALL_TIMEOUT = 3600


def target_dir() -> Path:
    """Cargo's target directory as cargo and xtask read it: `$CARGO_TARGET_DIR` (relative to
    the working directory), else `<project root>/target`."""
    target = os.environ.get("CARGO_TARGET_DIR")
    return (Path.cwd() / target).resolve() if target else PROJECT_ROOT / "target"


@functools.lru_cache(maxsize=None)
def fmi_sim_binary() -> Path:
    """The fmi-sim of the pin: `$SCARA_FMI_SIM`, else
    `<target>/tools/fmi-sim-<version>/bin/fmi-sim`, installed there on first use by
    `cargo install fmi-sim --version =<pin> --locked --debug` (a few minutes once per target
    directory; the debug profile builds faster and the runs here are short). Raises
    ``RuntimeError`` if it cannot be installed or is another version."""
    env = os.environ.get(FMI_SIM_ENV)
    if env:
        binary = Path(env).resolve()
    else:
        root = target_dir() / "tools" / f"fmi-sim-{FMI_SIM_VERSION}"
        binary = root / "bin" / ("fmi-sim.exe" if os.name == "nt" else "fmi-sim")
        if not binary.is_file():
            cmd = [CARGO, "install", "fmi-sim", "--version", f"={FMI_SIM_VERSION}", "--locked",
                   "--debug", "--root", str(root), "--target-dir", str(root / "build")]
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=INSTALL_TIMEOUT)
            if proc.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-4000:]}")
            shutil.rmtree(root / "build", ignore_errors=True)
    # `fmi-sim --version` prints "fmi-sim <version>" (through its error path: exit code 1).
    proc = subprocess.run([str(binary), "--version"], capture_output=True, text=True,
                          timeout=60, env={**os.environ, "RUST_BACKTRACE": "0"})
    if f"fmi-sim {FMI_SIM_VERSION}" not in proc.stdout + proc.stderr:
        raise RuntimeError(f"{binary} is not fmi-sim {FMI_SIM_VERSION}: "
                           f"{(proc.stdout + proc.stderr).strip()[:400]}")
    return binary


@pytest.fixture(scope="session")
def fmi_sim() -> Path:
    """``fmi_sim_binary()``; the test fails with the reason if there is none."""
    try:
        return fmi_sim_binary()
    except (OSError, RuntimeError, subprocess.SubprocessError) as e:
        pytest.fail(f"fmi-sim {FMI_SIM_VERSION}: {e}")


def extracted(archive: Path, tmp_path_factory) -> Path:
    """The whole archive, extracted into a fresh directory named after it."""
    return Path(extract(str(archive), unzipdir=tmp_path_factory.mktemp(archive.stem)))


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    """Path of ScaraPlant.fmu."""
    return fmu_archive("ScaraPlant")


@pytest.fixture(scope="session")
def plant_md(plant_fmu):
    return read_model_description(str(plant_fmu))


@pytest.fixture(scope="session")
def plant_vr(plant_md) -> dict[str, int]:
    return {v.name: v.valueReference for v in plant_md.modelVariables}


@pytest.fixture(scope="session")
def plant_unzipdir(plant_fmu, tmp_path_factory) -> Path:
    """The whole archive, extracted once for the session."""
    d = extracted(plant_fmu, tmp_path_factory)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    """Path of ScaraController.fmu."""
    return fmu_archive("ScaraController")


@pytest.fixture(scope="session")
def controller_md(controller_fmu):
    return read_model_description(str(controller_fmu))


@pytest.fixture(scope="session")
def controller_unzipdir(controller_fmu, tmp_path_factory) -> Path:
    """The whole archive, extracted once for the session."""
    d = extracted(controller_fmu, tmp_path_factory)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def trajectory_fmu() -> Path:
    """Path of ScaraTrajectory.fmu."""
    return fmu_archive("ScaraTrajectory")


@pytest.fixture(scope="session")
def table2() -> dict[str, float]:
    return dict(TABLE2)
