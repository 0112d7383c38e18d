"""Spec parsing and expansion (pure: a hand-made ParameterTable), the TOML config and the
command line's usage errors."""

import numpy as np
import pytest

from scara_sweep import cli
from scara_sweep.spec import (ParameterInfo, ParameterTable, Scenario, SpecError, SweepSpec,
                              parse_grid_values, parse_pair)

TABLE = ParameterTable(
    {n: ParameterInfo(n, ty, 0.0, None, None) for n, ty in [
        ("plant.m1", "Real"), ("plant.m2", "Real"), ("controller.lambda1", "Real"),
        ("controller.lambda2", "Real"), ("controller.n1", "Integer"),
        ("controller.mode", "Integer"), ("controller.step_theta1", "Real")]},
    all_names=["plant.theta1", "controller.tau1", "plant.m1", "plant.m2",
               "controller.lambda1", "controller.lambda2", "controller.n1", "controller.mode",
               "controller.step_theta1"])


def test_grid_values():
    assert parse_grid_values("0:1:5", "g") == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert parse_grid_values("0.3:9:1", "g") == [0.3]
    assert parse_grid_values([1, 2.5], "g") == [1.0, 2.5]
    for bad in ("0:1", "0:1:0", "a:1:2", "0:1:2.5", "0:inf:3"):
        with pytest.raises(SpecError):
            parse_grid_values(bad, "g")
    assert parse_pair("1,2", ",", "n") == (1.0, 2.0)
    with pytest.raises(SpecError):
        parse_pair("1:2:3", ":", "u")


def test_grid_product_is_ordered_last_fastest():
    spec = SweepSpec(grid={"plant.m2": [1.0, 2.0], "controller.lambda1": [10.0, 20.0, 30.0]})
    spec.validate(TABLE)
    assert spec.n_points == 6 and spec.swept == ["plant.m2", "controller.lambda1"]
    values = spec.point_values()
    assert values[0] == (("plant.m2", 1.0), ("controller.lambda1", 10.0))
    assert values[1] == (("plant.m2", 1.0), ("controller.lambda1", 20.0))
    assert values[3] == (("plant.m2", 2.0), ("controller.lambda1", 10.0))


def test_modes_are_mode_major_with_shared_point_indices():
    spec = SweepSpec(grid={"plant.m2": [1.0, 2.0]}, modes=("imc", "pid"))
    tasks = spec.tasks()
    assert [(t.point, t.mode) for t in tasks] == [(0, "imc"), (1, "imc"), (0, "pid"),
                                                  (1, "pid")]
    assert spec.n_tasks == 4
    assert tasks[2].parameters(Scenario(fixed=(("plant.m1", 0.1),))) == [
        ("plant.m1", 0.1), ("plant.m2", 1.0), ("controller.mode", 2.0)]


def test_monte_carlo_is_seeded_and_crossed_with_the_grid():
    spec = SweepSpec(grid={"controller.lambda1": [0.01, 0.02]},
                     uniform={"plant.m2": (0.05, 0.08)}, normal={"plant.m1": (0.08, 0.004)},
                     samples=3, seed=7)
    spec.validate(TABLE)
    rng = np.random.default_rng(7)
    u, n = rng.uniform(0.05, 0.08, size=3), rng.normal(0.08, 0.004, size=3)
    values = spec.point_values()
    assert len(values) == 6
    # point = grid_index * samples + sample_index
    assert values[4] == (("controller.lambda1", 0.02), ("plant.m2", float(u[1])),
                         ("plant.m1", float(n[1])))
    assert values == spec.point_values()  # deterministic
    other = SweepSpec(uniform={"plant.m2": (0.05, 0.08)}, samples=3, seed=8).point_values()
    assert other[0] != values[0][1:2]


@pytest.mark.parametrize("spec, words", [
    (SweepSpec(grid={"plant.m3": [1.0]}), ["plant.m3", "closest", "plant.m2"]),
    (SweepSpec(grid={"plant.theta1": [1.0]}), ["not a settable parameter"]),
    (SweepSpec(grid={"m2": [1.0]}), ["plant.<var> or controller.<var>"]),
    (SweepSpec(grid={"controller.mode": [1.0]}), ["--mode"]),
    (SweepSpec(grid={"controller.n1": [3.0, 3.5]}), ["non-integral"]),
    (SweepSpec(uniform={"controller.n1": (3, 6)}, samples=2), ["--grid"]),
    (SweepSpec(grid={"plant.m2": [1.0]}, uniform={"plant.m2": (0, 1)}, samples=2),
     ["both"]),
    (SweepSpec(uniform={"plant.m2": (0, 1)}), ["--samples"]),
    (SweepSpec(samples=3), ["--uniform"]),
    (SweepSpec(uniform={"plant.m2": (1, 0)}, samples=2), ["LO <= HI"]),
    (SweepSpec(normal={"plant.m2": (1, -1)}, samples=2), ["SIGMA"]),
    (SweepSpec(scenario=Scenario(step=0.0, stop=1.0)), ["finite step > 0"]),
    (SweepSpec(scenario=Scenario(step=1e-3, stop=-1.0)), ["start < stop"]),
    (SweepSpec(scenario=Scenario(fixed=(("plant.mass", 1.0),))), ["--set", "plant.mass"]),
])
def test_validation_errors(spec, words):
    with pytest.raises(SpecError) as info:
        spec.validate(TABLE)
    for w in words:
        assert w in str(info.value)


def test_toml_config_and_command_line_overrides(tmp_path):
    config = tmp_path / "sweep.toml"
    config.write_text("""
mode = "both"
stop = 0.5
samples = 4
seed = 3
out = "somewhere"

[grid]
"controller.lambda1" = "0.005:0.05:10"
"plant.m2" = [0.05, 0.06]

[uniform]
"plant.m1" = [0.07, 0.09]

[set]
"controller.step_theta1" = 0.5

[disturbance]
tau2 = 0.01
""")
    parser = cli.build_parser()
    opts = cli.merge(parser.parse_args([
        "--config", str(config), "--stop", "0.25", "--grid", "plant.m2=0.1:0.2:3",
        "--set", "controller.lambda2=0.02", "--disturbance", "tau1=-0.01"]))
    spec = cli.spec_of(opts)
    spec.validate(TABLE)
    assert spec.modes == ("imc", "pid") and opts.out == "somewhere"
    assert spec.scenario.stop == 0.25 and spec.scenario.step == 1e-3
    assert spec.grid["controller.lambda1"][0] == 0.005 and len(spec.grid["controller.lambda1"]) == 10
    assert spec.grid["plant.m2"] == pytest.approx([0.1, 0.15, 0.2])  # the command line wins
    assert spec.uniform == {"plant.m1": (0.07, 0.09)} and spec.samples == 4 and spec.seed == 3
    assert spec.scenario.fixed == (("controller.step_theta1", 0.5), ("controller.lambda2", 0.02))
    assert spec.scenario.disturbance == (-0.01, 0.01)
    assert spec.n_points == 10 * 3 * 4


def test_toml_config_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('unknown = 1\n')
    with pytest.raises(SpecError, match="unknown key"):
        cli.merge(cli.build_parser().parse_args(["--config", str(bad)]))
    bad.write_text('stop = "long"\n')
    with pytest.raises(SpecError, match="expected float"):
        cli.merge(cli.build_parser().parse_args(["--config", str(bad)]))


def test_command_line_usage_errors_exit_2(fmu_dir, capsys):
    for argv, words in [
        (["--grid", "controller.lamda1=0.01:0.02:2"], ["controller.lambda1"]),
        (["--grid", "controller.Tr1_effective=1:2:2"], ["not a settable parameter"]),
        (["--grid", "plant.m2=1:2"], ["LO:HI:N"]),
        (["--disturbance", "tau3=1"], ["tau1=V"]),
    ]:
        with pytest.raises(SystemExit) as info:
            cli.parse(["--fmu-dir", str(fmu_dir), *argv])
        assert info.value.code == 2
        err = capsys.readouterr().err
        for w in words:
            assert w in err
    opts, spec = cli.parse(["--fmu-dir", str(fmu_dir), "--grid", "plant.m2=0.05:0.08:2",
                            "--mode", "pid"])
    assert spec.modes == ("pid",) and spec.n_tasks == 2
