"""The conventions the sweep shares with ``simulate`` (scara-master): unit suffixes from the
FMUs' modelDescription.xml, repeated options refused, any step accepted on the grid of
scara-master's ``communication_steps``, guard-rail warnings, numbers without float noise, a
refused resume that names what differs, exit code 1 when nothing succeeded, and relative
paths against the current directory."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from scara_sweep import cli
from scara_sweep.execute import spec_differences
from scara_sweep.spec import ParameterTable, Scenario, SweepSpec, communication_steps, fmt

DEG = 180 / math.pi


def parse(fmu_dir: Path, *argv: str):
    return cli.parse(["--fmu-dir", str(fmu_dir), *argv])


def usage_error(fmu_dir: Path, capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as info:
        parse(fmu_dir, *argv)
    assert info.value.code == 2
    return capsys.readouterr().err


def test_unit_suffixes_use_the_xml_display_units(fmu_dir, capsys):
    _, spec = parse(fmu_dir, "--set", "controller.step_theta1=45deg",
                    "--grid", "controller.step_theta2=-30 deg:30deg:3",
                    "--uniform", "plant.l1=180mm:220mm", "--samples", "2", "--seed", "1")
    # deg: factor 57.29577951308232 (the XML's), value = shown / factor.
    assert spec.scenario.fixed == (("controller.step_theta1", 45 / 57.29577951308232),)
    assert spec.grid["controller.step_theta2"] == pytest.approx([-30 / DEG, 0.0, 30 / DEG],
                                                                rel=1e-14)
    assert spec.uniform["plant.l1"] == (0.18, 0.22)
    assert capsys.readouterr().err == ""
    err = usage_error(fmu_dir, capsys, "--set", "controller.step_theta1=70mm")
    assert ("`mm` is not a unit of controller.step_theta1 (its unit is rad; give rad|deg or "
            "a plain number in rad)") in err
    err = usage_error(fmu_dir, capsys, "--set", "controller.step_time=5ms")
    assert "`ms` is not a unit of controller.step_time (its unit is s; give s or" in err
    assert "`abc` is not a number" in usage_error(fmu_dir, capsys, "--set",
                                                   "plant.m2=abc")


def test_repeated_options_are_refused_naming_both(fmu_dir, capsys):
    err = usage_error(fmu_dir, capsys, "--step", "1e-3", "--step", "2e-3")
    assert "step is given twice: --step 0.001 and --step 0.002" in err
    err = usage_error(fmu_dir, capsys, "--grid", "plant.m2=0.05:0.08:2",
                      "--grid", "plant.m2=0.05:0.08:3")
    assert ("plant.m2 is given twice: --grid plant.m2=0.05:0.08:2 and "
            "--grid plant.m2=0.05:0.08:3") in err
    err = usage_error(fmu_dir, capsys, "--grid", "plant.m2=0.05:0.08:2", "--set",
                      "plant.m2=0.06")
    assert "--grid plant.m2=0.05:0.08:2 and --set plant.m2=0.06" in err
    err = usage_error(fmu_dir, capsys, "--set", "plant.m2=0.06", "--set", "plant.m2=0.07")
    assert "plant.m2 is given twice" in err
    err = usage_error(fmu_dir, capsys, "--no-resume", "--no-resume")
    assert "no-resume is given twice" in err


def test_a_config_value_may_be_overridden_on_the_command_line(fmu_dir, tmp_path):
    config = tmp_path / "c.toml"
    config.write_text('step = 0.002\n[grid]\n"plant.m2" = "0.05:0.08:2"\n')
    _, spec = parse(fmu_dir, "--config", str(config), "--step", "0.001",
                    "--set", "plant.m2=0.07")
    assert spec.scenario.step == 0.001 and spec.grid == {}
    assert spec.scenario.fixed == (("plant.m2", 0.07),)


def test_the_time_grid_is_scara_masters():
    # Divides: n steps of h, t_k = k*h computed.
    assert communication_steps(0.25, 1.0) == [(0.0, 0.25), (0.25, 0.25), (0.5, 0.25),
                                              (0.75, 0.25)]
    # Does not divide: a last, shorter step ends at stop.
    steps = communication_steps(0.3, 1.0)
    assert steps[:3] == [(0.0, 0.3), (0.3, 0.3), (2 * 0.3, 0.3)]
    assert steps[3] == (3 * 0.3, 1.0 - 3 * 0.3)  # t_3 = 3h computed, h_3 = stop - t_3
    assert len(communication_steps(0.0007, 1.0)) == 1429  # 1428 whole steps + 0.0004 s
    # Within a relative 1e-9 of an integer: whole steps only.
    assert len(communication_steps(0.1 * (1 + 1e-12), 1.0)) == 10
    SweepSpec(scenario=Scenario(step=0.0007)).validate(ParameterTable({}))  # accepted


def test_numbers_print_without_float_noise():
    assert fmt(1.4000000000000001) == "1.4" and fmt(2.0) == "2" and fmt(0.1) == "0.1"
    assert fmt(1e-3) == "0.001" and fmt(0.0007) == "0.0007"


def test_guard_rails_warn_and_still_run(fmu_dir, capsys):
    opts, spec = parse(fmu_dir, "--set", "controller.step_theta1=45", "--stop", "1",
                       "--step", "0.2")
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "warning: controller.step_theta1=45: 45 rad = 2578°; did you mean 45deg?",
        "warning: --step 0.2 s is more than a tenth of the 1 s run: the response is "
        "sampled too coarsely to measure"]
    assert spec.scenario.fixed == (("controller.step_theta1", 45.0),)  # not refused
    parse(fmu_dir, "--stop", "0.05", "--grid", "controller.step_theta2=0:10:3")
    assert capsys.readouterr().err.splitlines() == [
        "warning: controller.step_theta2=0:10:3: 10 rad = 573°; did you mean 10deg?",
        "warning: --stop 0.05 s ends before the reference step at controller.step_time = "
        "0.1 s: no step response to measure"]
    # A unit, a small angle, a step time that is swept: no warning.
    parse(fmu_dir, "--set", "controller.step_theta1=45deg", "--set",
          "controller.step_theta2=0.5", "--stop", "0.05", "--grid",
          "controller.step_time=0.01:0.2:3")
    assert capsys.readouterr().err == ""


def test_a_refused_resume_names_what_differs():
    old = SweepSpec(grid={"plant.m2": [0.1 * k for k in range(10)]},
                    scenario=Scenario(stop=1.0)).describe()
    new = SweepSpec(grid={"plant.m2": [0.1 * k for k in range(5)]},
                    scenario=Scenario(stop=2.0)).describe()
    assert spec_differences(old, new) == ["grid plant.m2 (10 values vs 5)", "stop (1 vs 2)"]
    assert spec_differences(old, old) == []


def command(fmu_dir: Path, cwd: Path, *argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, SCARA_FMU_DIR=str(fmu_dir))
    env.pop("SCARA_SWEEP_OUT", None)
    return subprocess.run([sys.executable, "-m", "scara_sweep", "--workers", "1",
                           "--no-progress", *argv], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)


def test_paths_resume_refusal_and_exit_codes_of_the_command(fmu_dir, tmp_path):
    sub = tmp_path / "docs"
    sub.mkdir()
    short = ["--stop", "0.2", "--set", "controller.step_time=0.05"]
    done = command(fmu_dir, sub, "--out", "mysweep", "--grid", "plant.m2=0.05:0.08:2", *short)
    assert done.returncode == 0, done.stderr
    # Relative to the current directory, and printed as written.
    assert (sub / "mysweep" / "sweep.parquet").is_file()
    assert "journal: mysweep/sweep.csv" in done.stdout.splitlines()
    other = command(fmu_dir, sub, "--out", "mysweep", "--grid", "plant.m2=0.05:0.08:3", *short)
    assert other.returncode == 2
    assert ("mysweep holds the journal of another sweep, which differs in: grid plant.m2 "
            "(2 values vs 3) (the journal's vs this command's); to run this sweep beside it, "
            "give another directory: --out <other dir>; --no-resume replaces the old sweep"
            ) in other.stderr
    # Every point refused by the FMU (lambda1 below its min): exit 1.
    failed = command(fmu_dir, sub, "--out", "failed", "--grid",
                     "controller.lambda1=-0.02:-0.01:2", *short)
    assert failed.returncode == 1, failed.stderr
    assert "no point succeeded: all 2 runs failed" in failed.stderr
