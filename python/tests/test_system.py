"""The coupled systems read from the shipped SSP archives (``scara_sweep.system``): where the
archive is looked up, what a master takes from it, and that it travels to the workers."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

from scara_sweep import system as systems
from scara_sweep.fmpy_master import gauss_seidel_order
from scara_sweep.spec import FMU_FILES


@pytest.fixture
def ssp_source(fmu_dir: Path) -> Path:
    path = fmu_dir.parent / "ssp" / "ScaraRobot.ssp"
    if not path.is_file():
        pytest.skip(f"no {path} (cargo xtask fmu writes it)")
    return path


def test_lookup_order(tmp_path: Path, fmu_dir: Path, ssp_source: Path, monkeypatch):
    """``$SCARA_SSP_DIR``, else ``../ssp`` beside the archives, else their own directory;
    none of them: an error naming where it looked and what to set."""
    monkeypatch.delenv(systems.SSP_DIR_ENV, raising=False)
    fmus = tmp_path / "bundle" / "fmu"
    fmus.mkdir(parents=True)
    for f in FMU_FILES.values():
        (fmus / f).symlink_to(fmu_dir / f)
    with pytest.raises(systems.SspError, match="SCARA_SSP_DIR") as e:
        systems.ssp_path(systems.ROBOT, fmus)
    assert str(fmus / "ScaraRobot.ssp") in str(e.value)
    (fmus / "ScaraRobot.ssp").symlink_to(ssp_source)  # the release bundle's layout
    assert systems.ssp_path(systems.ROBOT, fmus) == fmus.resolve() / "ScaraRobot.ssp"
    beside = tmp_path / "bundle" / "ssp"
    beside.mkdir()
    (beside / "ScaraRobot.ssp").symlink_to(ssp_source)  # target/fmu -> target/ssp
    assert systems.ssp_path(systems.ROBOT, fmus) == beside.resolve() / "ScaraRobot.ssp"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.setenv(systems.SSP_DIR_ENV, str(elsewhere))
    with pytest.raises(systems.SspError):
        systems.ssp_path(systems.ROBOT, fmus)
    (elsewhere / "ScaraRobot.ssp").symlink_to(ssp_source)
    assert systems.ssp_path(systems.ROBOT, fmus) == elsewhere.resolve() / "ScaraRobot.ssp"


def test_the_robot_system(fmu_dir: Path, ssp_source: Path):
    """What the sweep couples: the two archives of ``--fmu-dir`` under the SSD's component
    names, and connections from an output to an input of the other component."""
    from fmpy import read_model_description

    s = systems.load(systems.ROBOT, fmu_dir)
    assert dict(s.components) == {"plant": FMU_FILES["plant"],
                                  "controller": FMU_FILES["controller"]}
    causality = {c: {v.name: v.causality for v in
                     read_model_description(str(p)).modelVariables}
                 for c, p in s.archives(fmu_dir).items()}
    assert s.connections
    for c in s.connections:
        assert c.source != c.destination
        assert causality[c.source][c.output] == "output", c
        assert causality[c.destination][c.input] == "input", c
    with pytest.raises(ValueError, match="expected one of plant.<name>, controller.<name>"):
        s.split({"trajectory.path": 2})
    assert s.split([("plant.m2", 0.1), ("controller.mode", 2), ("plant.m2", 0.2)]) == \
        {"plant": {"m2": 0.2}, "controller": {"mode": 2}}


def test_a_system_pickles_for_the_workers(fmu_dir: Path, ssp_source: Path):
    s = systems.load(systems.ROBOT, fmu_dir)
    assert pickle.loads(pickle.dumps(s)) == s


def test_gauss_seidel_order_is_the_rust_masters(fmu_dir: Path, ssp_source: Path):
    """From the archives' ``<ModelStructure>``: the orders of ``GAUSS_SEIDEL_ORDER`` and
    ``GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY`` in scara-master/src/master.rs."""
    robot = systems.load(systems.ROBOT, fmu_dir)
    assert gauss_seidel_order(robot, robot.archives(fmu_dir)) == ("controller", "plant")
    three = systems.load(systems.TRAJECTORY, fmu_dir)
    assert gauss_seidel_order(three, three.archives(fmu_dir)) == \
        ("trajectory", "controller", "plant")
