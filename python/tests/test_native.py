"""The native engine (``--engine native``: every point through ``scara-master batch``)
against the FMPy engine, and its faults: the same grid through both engines gives equal
rows (the metrics exactly: both masters compute the same doubles) and angles to 1e-12 rad;
a master that dies fails its batch and the next batch starts a new one; a worker killed
mid-sweep loses no point and leaves no master behind; a small Monte-Carlo study through the
command line, resumed; a missing binary is a clear usage error. And the client's pieces
that replaced a Python object per point: the spec's value array, the request and journal
lines, the journal read back exactly."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import psutil
import pytest

from scara_sweep import cli, native
from scara_sweep.execute import (Batch, FmuBundle, SweepError, append_rows, columns,
                                 journal_text, read_journal, run_sweep)
from scara_sweep.metrics import metric_columns
from scara_sweep.simulate import Rig, row_for
from scara_sweep.spec import FMU_FILES, Scenario, SweepSpec

#: A short run of the paper's step (at 0.05 s) with a constant disturbance on both joints.
DISTURBED = Scenario(step=1e-3, stop=0.2, fixed=(("controller.step_time", 0.05),),
                     disturbance=(0.01, -0.005))
SHORT = Scenario(step=1e-3, stop=0.2, fixed=(("controller.step_time", 0.05),))


@pytest.fixture(scope="module")
def binary(master) -> Path:
    if master is None:
        pytest.fail("no scara-master: set SCARA_MASTER or let conftest build it with cargo")
    return master


def test_both_engines_give_equal_rows(client, fmu_dir, binary, tmp_path):
    # λ1 = -0.01 is refused by the controller (below its min = 0: a failed point with the
    # FMU's message, in both modes); PID with Kp1 = 1e6 (500 000 × its default) diverges
    # after the step (a failed point in the loop, its time in the message); IMC ignores Kp1.
    spec = SweepSpec(grid={"controller.lambda1": [0.005, 0.02, -0.01],
                           "controller.Kp1": [0.5, 1e6]},
                     modes=("imc", "pid"), scenario=DISTURBED)
    fmpy = run_sweep(spec, fmu_dir, tmp_path / "fmpy", client=client, batch_size=4,
                     progress=False, engine="fmpy")
    ours = run_sweep(spec, fmu_dir, tmp_path / "native", client=client, batch_size=4,
                     progress=False, engine="native", master=binary)
    pd.testing.assert_frame_equal(ours.df, fmpy.df, check_exact=True)
    assert (ours.done, ours.failed) == (fmpy.done, fmpy.failed) == (12, 6)
    df = ours.df
    refused = df[df["controller.lambda1"] == -0.01]
    assert (refused["status"] == "failed").all() and len(refused) == 4
    assert refused["message"].str.contains("lambda1").all()
    assert refused["message"].str.contains("below min").all()
    diverged = df[(df["controller.Kp1"] == 1e6) & (df["mode"] == "pid")
                  & (df["controller.lambda1"] != -0.01)]
    assert (diverged["status"] == "failed").all() and len(diverged) == 2
    assert diverged["message"].str.contains(r"\[at t = 0\.", regex=True).all()
    good = df[df["status"] == "ok"]
    assert len(good) == 6 and (good["message"] == "").all()
    assert good["peak_torque_1"].notna().all() and good["final_error_2"].notna().all()
    # The journals are the same lines but for the order of the batches.
    a = sorted((tmp_path / "fmpy" / "sweep.csv").read_text().splitlines())
    b = sorted((tmp_path / "native" / "sweep.csv").read_text().splitlines())
    assert a == b


def test_series_angles_agree_with_fmpy(fmu_dir, binary, tmp_path):
    runs = [
        ([("controller.step_time", 0.05), ("controller.mode", 1.0)], SHORT),
        ([("controller.lambda1", 0.02), ("plant.m2", 0.096), ("controller.mode", 2.0)],
         DISTURBED),
        ([("controller.lambda1", 0.005), ("controller.mode", 1.0)],
         Scenario(step=7e-4, stop=0.3)),  # a last, shorter step
    ]
    master = native.MasterProcess(binary, fmu_dir / FMU_FILES["plant"],
                                  fmu_dir / FMU_FILES["controller"], tmp_path)
    try:
        answers = native.run_lines(master, [native.request_line(i, params, sc, series=True)
                                            for i, (params, sc) in enumerate(runs)])
    finally:
        master.close()
    with Rig(fmu_dir / FMU_FILES["plant"], fmu_dir / FMU_FILES["controller"]) as rig:
        for (params, sc), a in zip(runs, answers):
            s = rig.series(params, sc.step, sc.stop, sc.disturbance)
            assert a["status"] == "ok" and a["rows"] == len(s.time)
            assert np.array_equal(np.asarray(a["time"]), s.time)
            for j in (0, 1):
                theta = np.asarray(a[f"theta{j + 1}"])
                assert np.max(np.abs(theta - s.theta[:, j])) <= 1e-12
                assert np.max(np.abs(np.asarray(a[f"tau{j + 1}"]) - s.tau[:, j])) <= 1e-9
            # A real response: joint 1 moves most of the way to its 30° step.
            assert s.theta[-1, 0] > 0.8 * math.radians(30)


def _batch(spec: SweepSpec, points: list[int], mode: str = "imc") -> Batch:
    values = spec.value_columns()
    pts = np.asarray(points, dtype=np.int64)
    return Batch(0, mode, pts, values[pts], tuple(spec.swept))


def test_a_master_that_dies_fails_its_batch_and_the_next_starts_anew(fmu_dir, binary,
                                                                      tmp_path):
    spec = SweepSpec(grid={"controller.lambda1": [0.01, 0.02, 0.03]}, scenario=SHORT)
    bundle = FmuBundle.from_dir(fmu_dir, binary)
    batch = _batch(spec, [0, 1, 2])
    scratch = tmp_path / "scratch"
    try:
        first = native.run_batch(bundle, batch, SHORT, str(scratch))
        assert (first.rows, first.failed) == (3, 0)
        m = native.master_for(bundle, str(scratch))
        m.proc.kill()  # dead between batches: the next one starts a new master
        m.proc.wait()
        again = native.run_batch(bundle, batch, SHORT, str(scratch))
        assert again == first and native.master_for(bundle, str(scratch)).pid != m.pid
        # Dead in the middle of a batch: a line it refuses (it writes the answers before
        # it and exits with status 2).
        m = native.master_for(bundle, str(scratch))
        good = native.request_line(0, [("controller.mode", 1.0)], SHORT)
        with pytest.raises(native.NativeError) as e:
            m.exchange((good + "{not json\n").encode(), 2)
        assert "exited with status 2 after 1 of the 2 points" in str(e.value)
        # The master's own words: the line of its input (its 5th: 3 + 1 before).
        assert "error: stdin line 5" in str(e.value)
    finally:
        native.release()
    assert list(scratch.iterdir()) == []  # binary, archives and the master's files gone


def test_a_small_monte_carlo_study_runs_and_resumes(fmu_dir, binary, tmp_path):
    out = tmp_path / "mc"
    cmd = [sys.executable, "-m", "scara_sweep", "--fmu-dir", str(fmu_dir), "--monte-carlo",
           "200", "--out", str(out), "--workers", "2", "--no-progress"]
    env = dict(os.environ, SCARA_MASTER=str(binary))
    first = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert first.returncode == 0, first.stderr
    assert "points done: 200 (failed: 0), skipped (resumed): 0" in first.stdout
    df = pd.read_parquet(out / "sweep.parquet")
    assert len(df) == 200 and set(df["mode"]) == {"imc"} and (df["status"] == "ok").all()
    names = ["plant.m1", "plant.m2", "plant.f1", "plant.l1", "plant.l2"]
    assert list(df.columns[2:7]) == names
    # The draws, made here from the study's definition in docs/sweeps.md: seed 30, the
    # uniform ones first, then the normal ones.
    rng = np.random.default_rng(30)
    want = [rng.uniform(0.056, 0.104, 200), rng.uniform(0.0448, 0.0832, 200),
            rng.uniform(0.001, 0.003, 200), rng.normal(0.07, 0.0007, 200),
            rng.normal(0.056, 0.00056, 200)]
    for name, w in zip(names, want):
        assert np.array_equal(df[name].to_numpy(), w), name
    # ±30 % of the masses around the nominal model: the IMC loop still settles.
    assert df["settling_time_1"].notna().all() and (df["overshoot_1"] < 20).all()
    summary = (out / "summary.md").read_text()
    assert "## Quantiles per mode (ok points)" in summary and "| p1 | p5 | p50 |" in summary
    assert {p.name for p in out.glob("hist_*.png")} == {
        "hist_overshoot_1.png", "hist_settling_time_1.png", "hist_max_deviation_2.png",
        "hist_peak_torque_1.png"}
    # The same command again resumes (nothing left to run).
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "points done: 0 (failed: 0), skipped (resumed): 200" in again.stdout


def test_monte_carlo_defaults_and_conflicts(fmu_dir, monkeypatch):
    monkeypatch.setenv("SCARA_SWEEP_OUT", "somewhere/sweep")
    opts, spec = cli.parse(["--fmu-dir", str(fmu_dir), "--monte-carlo"])
    assert spec.samples == 1_000_000 and spec.seed == 30 and spec.modes == ("imc",)
    assert opts.out == str(Path("somewhere/sweep/monte-carlo")) and opts.engine == "native"
    assert spec.uniform == {"plant.m1": (0.056, 0.104), "plant.m2": (0.0448, 0.0832),
                            "plant.f1": (0.001, 0.003)}
    assert spec.normal == {"plant.l1": (0.07, 0.0007), "plant.l2": (0.056, 0.00056)}
    opts, spec = cli.parse(["--fmu-dir", str(fmu_dir), "--monte-carlo", "50", "--mode",
                            "both", "--out", "x"])
    assert spec.samples == 50 and spec.modes == ("imc", "pid") and opts.out == "x"
    for extra in (["--samples", "5"], ["--seed", "1"], ["--uniform", "plant.m1=0.07:0.09"]):
        with pytest.raises(SystemExit):
            cli.parse(["--fmu-dir", str(fmu_dir), "--monte-carlo", "50", *extra])


def test_a_missing_master_is_a_clear_usage_error(fmu_dir, tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("SCARA_MASTER", raising=False)
    out = tmp_path / "out"
    argv = ["--fmu-dir", str(fmu_dir), "--out", str(out), "--grid", "plant.m2=0.05:0.06:2",
            "--stop", "0.1", "--workers", "1", "--no-progress"]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert "error: no scara-master binary" in err, err
    for words in ("cargo build --profile tools -p scara-master", "--master PATH",
                  "$SCARA_MASTER", "--engine fmpy"):
        assert words in err, (words, err)
    assert not out.exists()  # refused before anything ran or was written
    assert cli.main([*argv, "--master", str(tmp_path / "nowhere")]) == 2
    assert f"--master {tmp_path / 'nowhere'}: no such file" in capsys.readouterr().err
    # An executable that is no scara-master with a batch mode: its failure, before the run.
    assert cli.main([*argv, "--master", "/bin/false"]) == 2
    assert "exited with status 1" in capsys.readouterr().err
    assert not out.exists()
    with pytest.raises(SweepError, match="no scara-master binary"):
        run_sweep(SweepSpec(grid={"plant.m2": [0.05]}), fmu_dir, out)


# -- the client's pieces -----------------------------------------------------------------------

def test_value_columns_are_the_point_values():
    spec = SweepSpec(grid={"controller.lambda1": [0.01, 0.02, 0.03], "plant.m2": [0.05, 0.06]},
                     uniform={"plant.m1": (0.07, 0.09)}, normal={"plant.l1": (0.07, 0.0007)},
                     samples=4, seed=3)
    got = spec.value_columns()
    assert got.shape == (24, 4)
    assert got.tolist() == [[v for _, v in p] for p in spec.point_values()]
    assert SweepSpec().value_columns().shape == (1, 0)
    assert SweepSpec(grid={"plant.m2": [0.05, 0.06]}).value_columns().tolist() == [[0.05],
                                                                                   [0.06]]


def test_request_lines_are_the_runs_parameters():
    sc = Scenario(step=7e-4, stop=0.3, fixed=(("controller.step_time", 0.05),),
                  disturbance=(0.01, -0.005))
    enc = native.Encoder(sc, ["plant.m2", "controller.lambda1"], "pid")
    line = enc.line(7, native.value_cells([[0.064, 1e-05]])[0])
    assert line.endswith("\n") and "\n" not in line[:-1]
    assert json.loads(line) == {
        "id": 7, "params": [["controller.step_time", 0.05], ["plant.m2", 0.064],
                            ["controller.lambda1", 1e-05], ["controller.mode", 2.0]],
        "step": 7e-4, "stop": 0.3, "disturbance": [0.01, -0.005], "series": False}
    assert json.loads(line) == json.loads(native.request_line(
        7, [*sc.fixed, ("plant.m2", 0.064), ("controller.lambda1", 1e-05),
            ("controller.mode", 2.0)], sc))
    # Every double crosses the pipe as its shortest round-trip text.
    x = 0.1 + 0.2
    assert json.loads(enc.line(0, native.value_cells([[x, x]])[0]))["params"][1][1] == x
    with pytest.raises(native.NativeError, match="not a finite number"):
        native.Encoder(Scenario(fixed=(("plant.m2", math.nan),)), [], "imc")


def test_journal_lines_are_what_append_rows_writes(tmp_path):
    metrics = {c: (None if i % 4 == 0 else 0.1 * i + 1e-17) for i, c in
               enumerate(metric_columns())}
    message = 'plant: fmi2SetReal: refused, "badly"\nsecond line'
    answers = [{"id": 0, "status": "ok", "message": "", "rows": 3, "metrics": metrics},
               {"id": 1, "status": "failed", "message": message, "rows": 1, "metrics": None}]
    values = [[0.01, 0.064], [1e-05, 0.1 + 0.2]]
    text, failed = native.journal_lines([0, 1], "pid", native.value_cells(values), answers)
    names = ["controller.lambda1", "plant.m2"]
    rows = [row_for(0, "pid", list(zip(names, values[0])), "ok", "",
                    {k: math.nan if v is None else v for k, v in metrics.items()}),
            row_for(1, "pid", list(zip(names, values[1])), "failed", message, {})]
    spec = SweepSpec(grid={n: [0.0] for n in names})
    assert text == journal_text(columns(spec), rows) and failed == 1
    append_rows(tmp_path / "a.csv", columns(spec), rows)
    df = read_journal(tmp_path / "a.csv", spec)
    assert list(df["message"]) == ["", message] and list(df["status"]) == ["ok", "failed"]


def test_the_journal_reads_back_exactly(tmp_path):
    spec = SweepSpec(uniform={"plant.m2": (0.05, 0.08)}, samples=2000, seed=1,
                     modes=("imc", "pid"))
    rng = np.random.default_rng(5)
    cols = columns(spec)
    n = 2000
    data = {c: rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, size=n)
            for c in cols[5:]}
    data[cols[5]][:3] = [math.nan, math.inf, -math.inf]
    m2 = spec.value_columns()[:, 0]
    rows = [{"point": i, "mode": "imc" if i % 2 else "pid", "plant.m2": float(m2[i]),
             "status": "ok", "message": "" if i % 7 else 'a, "b"', **{c: float(data[c][i])
                                                                     for c in cols[5:]}}
            for i in range(n)]
    path = tmp_path / "sweep.csv"
    append_rows(path, cols, rows)
    df = read_journal(path, spec)
    assert df["point"].tolist() == list(range(n)) and df["point"].dtype == np.int64
    assert df["plant.m2"].to_numpy().tobytes() == m2.tobytes()
    for c in cols[5:]:
        assert np.array_equal(df[c].to_numpy(), data[c], equal_nan=True), c
    assert df["message"].tolist() == [r["message"] for r in rows]
    # A line with a field too many, or a cell that is not a number: refused.
    lines = path.read_text().splitlines(keepends=True)
    bad = tmp_path / "bad.csv"
    bad.write_text("".join(lines[:3] + [lines[3].replace(",ok,", ",ok,,", 1)]))
    with pytest.raises(SweepError, match="Expected 17 columns, got 18"):
        read_journal(bad, spec)
    bad.write_text("".join(lines[:3] + [lines[3].replace(repr(float(m2[2])), "zz", 1)]))
    with pytest.raises(SweepError, match="invalid value 'zz'.*--no-resume"):
        read_journal(bad, spec)


def test_the_journal_of_a_killed_client_loses_its_last_partial_line(tmp_path):
    from scara_sweep.execute import _drop_partial_line

    path = tmp_path / "j.csv"
    body = "".join(f"{i},imc,{i * 0.5!r}\r\n" for i in range(30000)).encode()
    path.write_bytes(b"h\r\n" + body + b"30000,imc,1.2")  # more than one 64 kB block
    _drop_partial_line(path)
    assert path.read_bytes() == b"h\r\n" + body
    _drop_partial_line(path)  # whole lines: unchanged
    assert path.read_bytes() == b"h\r\n" + body
    path.write_bytes(b"no line break at all")
    _drop_partial_line(path)
    assert path.read_bytes() == b""


def test_the_progress_bar_shows_an_eta(client, fmu_dir, binary, tmp_path, capsys):
    spec = SweepSpec(grid={"controller.lambda1": [0.005 + 0.001 * i for i in range(40)]},
                     scenario=SHORT)
    t0 = time.perf_counter()
    run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=5, progress=True,
              report=False, master=binary)
    assert time.perf_counter() - t0 < 120
    err = capsys.readouterr().err
    # tqdm's bar: points done of the total, elapsed<remaining, the rate.
    assert "sweep: 100%" in err and "40/40" in err and "<00:00" in err and "pt/s" in err


# Last: the module's cluster then has a restarted worker.
def test_a_killed_worker_loses_no_point_and_leaves_no_master(client, fmu_dir, binary,
                                                             tmp_path):
    spec = SweepSpec(grid={"controller.lambda1": [0.005 + 0.0005 * i for i in range(60)]},
                     scenario=Scenario(step=1e-3, stop=1.0), modes=("imc", "pid"))
    masters: list[psutil.Process] = []

    def kill_one(rows_done: int) -> None:
        if masters:
            return
        for pid in sorted(client.run(os.getpid).values()):
            children = [c for c in psutil.Process(pid).children()
                        if "scara-master" in c.name()]
            if children:
                masters.extend(children)
                os.kill(pid, signal.SIGKILL)
                return

    res = run_sweep(spec, fmu_dir, tmp_path, client=client, batch_size=10, progress=False,
                    on_batch=kill_one, engine="native", master=binary)
    assert masters, "no worker with a master was found"
    assert res.done == 120 and len(res.df) == 120
    assert not res.df.duplicated(["point", "mode"]).any()
    assert (res.df["status"] == "ok").all()
    assert len(read_journal(tmp_path / "sweep.csv", spec)) == 120
    assert res.reruns <= 2 * 3 * 2  # at most the batches in flight were run again
    # The killed worker's master saw the end of its input and exited.
    _, alive = psutil.wait_procs(masters, timeout=10)
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE], alive
