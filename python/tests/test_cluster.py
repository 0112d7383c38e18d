"""Sweeps on a two-worker LocalCluster: a complete grid, a refused point, resume, the
command line on ``--scheduler``, and a worker killed mid-sweep (last: the cluster then has a
restarted worker)."""

import os
import signal
import time

import pandas as pd
import pytest

from scara_sweep import cli
from scara_sweep.execute import SweepError, read_journal, run_sweep
from scara_sweep.simulate import Rig, run_point
from scara_sweep.spec import Scenario, SweepSpec

SHORT = Scenario(step=1e-3, stop=0.2, fixed=(("controller.step_time", 0.05),))


def grid_spec(**kw) -> SweepSpec:
    kw.setdefault("grid", {"controller.lambda1": [0.005, 0.01, 0.02, 0.04],
                           "plant.m2": [0.05, 0.06, 0.07, 0.08]})
    kw.setdefault("scenario", SHORT)
    return SweepSpec(**kw)


def test_grid_both_modes_complete_and_equal_to_a_local_run(client, fmu_dir, tmp_path):
    spec = grid_spec(modes=("imc", "pid"))
    res = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=3, progress=False)
    df = res.df
    assert (res.done, res.failed, res.skipped) == (32, 0, 0)
    assert len(df) == 32 and not df.duplicated(["point", "mode"]).any()
    assert list(df["point"]) == [p for p in range(16) for _ in range(2)]
    assert list(df["mode"][:2]) == ["imc", "pid"] and (df["status"] == "ok").all()
    assert list(df.columns[:4]) == ["point", "mode", "controller.lambda1", "plant.m2"]
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "sweep.parquet"), df)
    journal = read_journal(tmp_path / "sweep.csv", spec)
    assert len(journal) == 32
    # The workers' rows equal, bit for bit, those of a run in this process.
    tasks = {(t.point, t.mode): t for t in spec.tasks()}
    with Rig(fmu_dir / "ScaraPlant.fmu", fmu_dir / "ScaraController.fmu") as rig:
        for key in [(0, "imc"), (5, "pid"), (15, "imc")]:
            t = tasks[key]
            local = run_point(rig, t.point, t.mode, t.values, spec.scenario)
            got = df[(df["point"] == key[0]) & (df["mode"] == key[1])].iloc[0].to_dict()
            assert list(got) == list(local)
            for k, v in local.items():
                assert got[k] == v or (v != v and got[k] != got[k]), k


def test_refused_parameter_fails_that_point_only(client, fmu_dir, tmp_path):
    spec = grid_spec(grid={"controller.lambda1": [0.01, -0.01, 0.02, 0.03]})
    res = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=4, progress=False)
    df = res.df
    assert list(df["status"]) == ["ok", "failed", "ok", "ok"] and res.failed == 1
    msg = df.loc[1, "message"]
    assert "fmi2SetReal" in msg and "lambda1" in msg and "below min" in msg
    assert df.loc[1, ["rise_time_1", "peak_torque_2"]].isna().all()
    assert (df.loc[[0, 2, 3], "message"] == "").all()
    # The journal keeps the message and the empty ones.
    assert list(read_journal(tmp_path / "sweep.csv", spec)["message"]) == list(df["message"])


def test_resume_runs_only_the_missing_points(client, fmu_dir, tmp_path):
    spec = grid_spec()
    first = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=2, progress=False)
    assert first.done == 16
    journal = tmp_path / "sweep.csv"
    lines = journal.read_text().splitlines(keepends=True)
    kept = [lines[0]] + [l for i, l in enumerate(lines[1:]) if i % 3 != 0]
    journal.write_text("".join(kept))
    again = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=2, progress=False)
    assert (again.done, again.skipped) == (16 - (len(kept) - 1), len(kept) - 1)
    assert again.done == 6
    # A row cut in the middle (a client killed while appending) is run again.
    journal.write_text(journal.read_text()[:-20])
    cut = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=2, progress=False)
    assert (cut.done, cut.skipped) == (1, 15)
    pd.testing.assert_frame_equal(again.df, first.df)
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "sweep.parquet"), first.df)
    assert len(read_journal(journal, spec)) == 16
    # Nothing left: a third run computes nothing.
    third = run_sweep(spec, fmu_dir, tmp_path, client=client, progress=False)
    assert (third.done, third.skipped) == (0, 16)
    # Another sweep in the same directory is refused, unless --no-resume.
    other = grid_spec(grid={"controller.lambda1": [0.005, 0.01]})
    with pytest.raises(SweepError, match="--no-resume"):
        run_sweep(other, fmu_dir, tmp_path, client=client, progress=False)
    fresh = run_sweep(other, fmu_dir, tmp_path, client=client, resume=False, progress=False)
    assert (fresh.done, fresh.skipped, len(fresh.df)) == (2, 0, 2)


def test_resume_detects_edited_parameters(client, fmu_dir, tmp_path):
    spec = grid_spec(grid={"controller.lambda1": [0.01, 0.02]})
    run_sweep(spec, fmu_dir, tmp_path, client=client, progress=False)
    journal = tmp_path / "sweep.csv"
    journal.write_text(journal.read_text().replace("0.02,", "0.025,", 1))
    with pytest.raises(SweepError, match="point 1 has controller.lambda1"):
        run_sweep(spec, fmu_dir, tmp_path, client=client, progress=False)


def test_command_line_on_a_scheduler(client, fmu_dir, tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["--fmu-dir", str(fmu_dir), "--out", str(out), "--scheduler",
            client.scheduler.address, "--grid", "controller.lambda1=0.01:0.02:2",
            "--uniform", "plant.m2=0.05:0.08", "--samples", "2", "--seed", "1",
            "--stop", "0.1", "--set", "controller.step_time=0.02", "--mode", "both",
            "--disturbance", "tau2=0.01", "--no-progress"]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "points done: 8 (failed: 0), skipped (resumed): 0" in text
    assert "points/s" in text and str(out / "sweep.parquet") in text
    df = pd.read_parquet(out / "sweep.parquet")
    assert list(df.columns[:4]) == ["point", "mode", "controller.lambda1", "plant.m2"]
    assert cli.main(argv) == 0
    assert "points done: 0 (failed: 0), skipped (resumed): 8" in capsys.readouterr().out


def test_report_hook_gets_the_rows_and_the_spec(client, fmu_dir, tmp_path, monkeypatch):
    import sys
    import types

    calls = []
    fake = types.ModuleType("scara_sweep.report")
    fake.write_report = lambda df, spec, out: calls.append((len(df), spec, out))
    monkeypatch.setitem(sys.modules, "scara_sweep.report", fake)
    spec = grid_spec(grid={"plant.m2": [0.05, 0.06]})
    res = run_sweep(spec, fmu_dir, tmp_path, client=client, progress=False)
    assert calls == [(2, spec, tmp_path)] and res.paths["report"] == tmp_path / "summary.md"


def test_a_worker_killed_mid_sweep_loses_no_point(client, fmu_dir, tmp_path):
    spec = grid_spec(grid={"controller.lambda1": [0.005 + 0.0005 * i for i in range(60)]},
                     scenario=Scenario(step=1e-3, stop=1.0), modes=("imc", "pid"))
    killed: list[int] = []

    def kill_one(rows_done: int) -> None:
        if not killed:
            pids = client.run(os.getpid)
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    t0 = time.perf_counter()
    res = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=2, progress=False,
                    on_batch=kill_one)
    assert killed and killed[0] not in client.run(os.getpid).values()
    assert res.done == 120 and len(res.df) == 120
    assert not res.df.duplicated(["point", "mode"]).any()
    assert (res.df["status"] == "ok").all()
    assert len(read_journal(tmp_path / "sweep.csv", spec)) == 120
    assert time.perf_counter() - t0 < 60
