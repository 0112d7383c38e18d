"""The client side: the sweep on a Dask cluster, with a resumable journal.

``run_sweep`` ships the archives' bytes to the cluster once (as the result of a task,
``bundle_on``, which the scheduler can recompute; each worker fetches it once), submits one task per batch of (point, mode) pairs
(``pure=False, retries=2``: the scheduler reruns the tasks of a worker that dies), collects
them with ``distributed.as_completed`` and appends every finished batch to the journal
``OUT/sweep.csv``. At the end the rows (deduplicated by (point, mode), sorted by point and
mode) go to ``OUT/sweep.parquet`` and, if the module exists, to
``scara_sweep.report.write_report``.

Resume (the default): the rows already in the journal are kept and their (point, mode) not
run again, after checking that the journal belongs to the same sweep (``OUT/sweep.json``
holds the spec; every journal row's swept values must equal the spec's for its point).
"""

from __future__ import annotations

import csv
import json
import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Sequence

import pandas as pd

from .metrics import metric_columns
from .spec import FMU_FILES, MODES, Scenario, SweepSpec, Task

JOURNAL = "sweep.csv"
PARQUET = "sweep.parquet"
SPEC_FILE = "sweep.json"
#: The most points per task (a lost worker loses at most this much work).
MAX_BATCH = 50


class SweepError(RuntimeError):
    """A sweep that cannot go on as asked (e.g. a journal of another sweep)."""


@dataclass(frozen=True)
class FmuBundle:
    """The archives' bytes and their content hashes: what every worker gets, once."""

    plant: bytes
    controller: bytes
    plant_key: str
    controller_key: str

    @classmethod
    def from_dir(cls, fmu_dir: str | Path) -> "FmuBundle":
        from .simulate import digest

        d = Path(fmu_dir)
        p = (d / FMU_FILES["plant"]).read_bytes()
        c = (d / FMU_FILES["controller"]).read_bytes()
        return cls(p, c, digest(p), digest(c))


def columns(spec: SweepSpec) -> list[str]:
    """The output columns, in order (README: output columns)."""
    return ["point", "mode", *spec.swept, "status", "message", *metric_columns()]


# -- worker ------------------------------------------------------------------------------------

#: Worker settings of the sweep's own ``LocalCluster``: no statistical profiler (it samples
#: the computing thread every 10 ms, for a dashboard the sweep does not show) and the memory
#: and system monitors at 1 s and 5 s instead of 100 ms and 500 ms. Idle, a default worker
#: costs about 5 % of a core; on a machine with as many workers as cores that is taken from
#: the runs.
QUIET_WORKERS = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
}


#: How often a batch the scheduler cancelled is submitted again before the sweep gives up.
MAX_RESUBMITS = 3


def _same(bundle: "FmuBundle") -> "FmuBundle":
    return bundle


def bundle_on(client, bundle: "FmuBundle"):
    """The archives on the cluster, as the result of a task (not ``scatter``ed data): the
    scheduler keeps the task, so when every worker holding the result dies it runs it again,
    where lost scattered data would cancel every task that needs it. Its key is the archives'
    content hashes: a later sweep with the same archives finds it there."""
    key = f"scara-sweep-fmus-{bundle.plant_key[:16]}-{bundle.controller_key[:16]}"
    return client.submit(_same, bundle, key=key, pure=False)


def local_cluster(n_workers: int):
    """A ``LocalCluster`` of ``n_workers`` single-threaded worker processes with
    ``QUIET_WORKERS``, its logs at WARNING and its dashboard on a free port (with None the
    scheduler's HTTP server still takes 8787, which a second cluster on the machine finds in
    use)."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(QUIET_WORKERS):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.WARNING)


#: The worker process's ``simulate.Rig`` per pair of archives (content hashes): made by the
#: first batch, reused by every later one (its instances are reset between points), so a
#: batch pays neither the extraction, nor the modelDescription parsing, nor the
#: instantiation again; at most a few archive pairs per process, for its lifetime.
_RIGS: dict[tuple[str, str], object] = {}


def run_batch(bundle: FmuBundle, tasks: Sequence[Task], scenario: Scenario) -> list[dict]:
    """Runs ``tasks`` on this worker, reusing one plant + controller pair across them and
    across the batches this process runs (reset between points, new instances after a failed
    point); one row per task. A batch that raises drops the pair (the next one starts anew)."""
    from .simulate import Rig, run_point, unpack

    key = (bundle.plant_key, bundle.controller_key)
    rig = _RIGS.get(key)
    if rig is None:
        rig = _RIGS[key] = Rig(unpack(bundle.plant, bundle.plant_key),
                               unpack(bundle.controller, bundle.controller_key))
    try:
        return [run_point(rig, t.point, t.mode, t.values, scenario) for t in tasks]
    except BaseException:
        _RIGS.pop(key, None)
        rig.close()
        raise


# -- journal -----------------------------------------------------------------------------------

def _cell(v) -> str:
    if isinstance(v, float):
        return repr(v)  # shortest form that reads back to the same float
    return str(v)


def append_rows(path: Path, cols: Sequence[str], rows: Sequence[dict]) -> None:
    """Appends ``rows`` to the CSV journal ``path`` (with a header if it is new), flushed."""
    new = not path.exists() or path.stat().st_size == 0
    with open(path, "a", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        if new:
            w.writerow(cols)
        for r in rows:
            w.writerow([_cell(r[c]) for c in cols])
        f.flush()
        os.fsync(f.fileno())


def read_journal(path: Path, spec: SweepSpec) -> pd.DataFrame:
    """The journal's rows as a DataFrame of ``columns(spec)``; ``SweepError`` if it is not
    a journal of this sweep. Parsed with ``csv`` and ``float()``, so every float reads back
    exactly as written (``repr``) and an empty ``message`` stays an empty string."""
    cols = columns(spec)
    texts = ("mode", "status", "message")
    hint = "use a new --out or --no-resume"
    rows = []
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != cols:
            raise SweepError(f"{path}: columns {header} are not this sweep's {cols}; {hint}")
        for n, rec in enumerate(reader, start=2):
            if len(rec) != len(cols):
                raise SweepError(f"{path}:{n}: {len(rec)} fields, expected {len(cols)}; {hint}")
            try:
                rows.append({c: (v if c in texts else int(v) if c == "point" else float(v))
                             for c, v in zip(cols, rec)})
            except ValueError as e:
                raise SweepError(f"{path}:{n}: {e}; {hint}") from None
    return frame(rows, spec)


def frame(rows: Sequence[dict], spec: SweepSpec) -> pd.DataFrame:
    """Rows as a DataFrame with the output columns and dtypes."""
    cols = columns(spec)
    df = pd.DataFrame(list(rows), columns=cols)
    df["point"] = df["point"].astype("int64")
    for c in ("mode", "status", "message"):
        df[c] = df[c].astype(str)
    for c in cols:
        if c not in ("point", "mode", "status", "message"):
            df[c] = df[c].astype("float64")
    return df


def finalize(df: pd.DataFrame, spec: SweepSpec) -> pd.DataFrame:
    """Deduplicated by (point, mode) (first kept), sorted by point then mode order."""
    order = {m: i for i, m in enumerate(spec.modes)}
    df = df.drop_duplicates(subset=["point", "mode"], keep="first")
    key = df["point"] * len(order) + df["mode"].map(order)
    return df.iloc[key.argsort(kind="stable")].reset_index(drop=True)


def _drop_partial_line(path: Path) -> None:
    """Cuts a last line without its newline (a client that died while appending): that
    row was not journaled completely, so its point runs again."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        path.write_bytes(data[: data.rfind(b"\n") + 1])


def _check_resumed(df: pd.DataFrame, spec: SweepSpec, tasks: Sequence[Task],
                   path: Path) -> None:
    """``SweepError`` unless every journal row is a (point, mode) of ``tasks`` with the
    same swept values (compared exactly: the journal stores floats in round-trip form)."""
    by_key = {(t.point, t.mode): t for t in tasks}
    swept = spec.swept
    for rec in df[["point", "mode", *swept]].itertuples(index=False, name=None):
        t = by_key.get((int(rec[0]), str(rec[1])))
        if t is None:
            raise SweepError(f"{path}: point {rec[0]} ({rec[1]}) is not in this sweep; use a "
                             "new --out or --no-resume")
        for (name, value), got in zip(t.values, rec[2:]):
            if not got == value:
                raise SweepError(
                    f"{path}: point {t.point} has {name} = {got!r}, this sweep {value!r}; "
                    "use a new --out or --no-resume")


# -- the sweep ---------------------------------------------------------------------------------

@dataclass
class SweepResult:
    """What ``run_sweep`` did: the final rows, counts (rows) and wall time [s]."""

    df: pd.DataFrame
    done: int
    failed: int
    skipped: int
    wall_time: float
    paths: dict[str, Path] = field(default_factory=dict)
    report_note: str = ""

    @property
    def points_per_second(self) -> float:
        return self.done / self.wall_time if self.wall_time > 0 else math.nan


def default_batch_size(n_tasks: int, n_workers: int) -> int:
    """At least 4 tasks per worker, at most ``MAX_BATCH`` points per task."""
    return max(1, min(MAX_BATCH, n_tasks // (4 * max(1, n_workers)) or 1))


def run_sweep(spec: SweepSpec, fmu_dir: str | Path, out_dir: str | Path, *,
              scheduler: Optional[str] = None, workers: Optional[int] = None,
              batch_size: Optional[int] = None, resume: bool = True, progress: bool = True,
              client=None, on_batch: Optional[Callable[[int], None]] = None,
              report: bool = True) -> SweepResult:
    """Runs the sweep ``spec`` (validated by the caller) on the archives in ``fmu_dir``,
    writing ``out_dir``/sweep.csv (journal), sweep.json (spec), sweep.parquet and the report.

    The cluster: ``client`` (a ``distributed.Client``, left open), else ``scheduler`` (an
    address to connect to), else a ``LocalCluster`` of ``workers`` (default ``os.cpu_count()``)
    single-threaded processes, started and closed here. ``on_batch(rows_done)`` is called
    after each finished batch is journaled (tests use it to kill a worker mid-sweep).
    """
    from distributed import Client, as_completed
    from distributed.client import FutureCancelledError as CancelledError
    from tqdm import tqdm

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    journal, spec_path, parquet = out / JOURNAL, out / SPEC_FILE, out / PARQUET
    tasks = spec.tasks()
    cols = columns(spec)
    described = spec.describe()

    old = frame([], spec)
    if resume and journal.exists() and journal.stat().st_size > 0:
        _drop_partial_line(journal)
        if spec_path.exists():
            stored = json.loads(spec_path.read_text())
            if stored != json.loads(json.dumps(described)):
                raise SweepError(f"{spec_path}: the journal in {out} is of another sweep "
                                 f"(spec {stored}); use a new --out or --no-resume")
        old = finalize(read_journal(journal, spec), spec)
        _check_resumed(old, spec, tasks, journal)
    else:
        journal.unlink(missing_ok=True)
        parquet.unlink(missing_ok=True)
    spec_path.write_text(json.dumps(described, indent=1) + "\n")
    done_keys = set(zip(old["point"].tolist(), old["mode"].tolist()))
    pending = [t for t in tasks if (t.point, t.mode) not in done_keys]
    skipped = len(tasks) - len(pending)

    new_rows: list[dict] = []
    own_cluster = own_client = None
    try:
        if pending:
            if client is None:
                if scheduler:
                    client = own_client = Client(scheduler)
                else:
                    own_cluster = local_cluster(workers or os.cpu_count() or 1)
                    client = own_client = Client(own_cluster)
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            size = batch_size or default_batch_size(len(pending), n_workers)
            bundle = bundle_on(client, FmuBundle.from_dir(fmu_dir))
            batches = [pending[i:i + size] for i in range(0, len(pending), size)]

            def submit(b: int):
                return client.submit(run_batch, bundle, batches[b], spec.scenario, pure=False,
                                     retries=2)

            batch_of = {}
            for b in range(len(batches)):
                batch_of[submit(b)] = b
            resubmitted = [0] * len(batches)
            seen = set(done_keys)
            ac = as_completed(list(batch_of))
            with tqdm(total=len(pending), file=sys.stderr, disable=not progress,
                      unit="pt", desc="sweep") as bar:
                for fut in ac:
                    b = batch_of.pop(fut)
                    try:
                        result = fut.result()
                    except CancelledError:
                        # The scheduler gave the task up (e.g. its input was on workers
                        # that died); no row of it was journaled: run it again.
                        if resubmitted[b] >= MAX_RESUBMITS:
                            raise
                        resubmitted[b] += 1
                        new = submit(b)
                        batch_of[new] = b
                        ac.add(new)
                        continue
                    rows = [r for r in result if (r["point"], r["mode"]) not in seen]
                    seen.update((r["point"], r["mode"]) for r in rows)
                    append_rows(journal, cols, rows)
                    new_rows.extend(rows)
                    bar.update(len(rows))
                    fut.release()
                    if on_batch is not None:
                        on_batch(len(new_rows))
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()

    if not journal.exists():  # nothing was pending and nothing journaled: a header at least
        append_rows(journal, cols, [])
    df = finalize(pd.concat([old, frame(new_rows, spec)], ignore_index=True), spec)
    df.to_parquet(parquet, index=False)
    paths = {"journal": journal, "parquet": parquet, "spec": spec_path}
    note = ""
    if report:
        note = _report(df, spec, out, paths)
    failed = int((frame(new_rows, spec)["status"] == "failed").sum())
    return SweepResult(df, len(new_rows), failed, skipped, time.perf_counter() - t0, paths,
                       note)


def _report(df: pd.DataFrame, spec: SweepSpec, out: Path, paths: dict[str, Path]) -> str:
    """Calls ``scara_sweep.report.write_report(df, spec, out)`` if that module exists."""
    import importlib

    try:
        report_module = importlib.import_module(f"{__package__}.report")
    except ModuleNotFoundError as e:
        if e.name == f"{__package__}.report":
            return "no report: scara_sweep.report is not installed"
        raise
    written = report_module.write_report(df, spec, out)
    paths["report"] = out / "summary.md"
    figures = [p for p in (written or []) if Path(p).suffix == ".png"]
    return "figures: " + ", ".join(str(p) for p in figures) if figures else ""


def summary_lines(result: SweepResult) -> list[str]:
    """The end-of-sweep summary printed by the command line."""
    lines = [
        f"points done: {result.done} (failed: {result.failed}), skipped (resumed): "
        f"{result.skipped}, total rows: {len(result.df)}",
        f"wall time: {result.wall_time:.2f} s, {result.points_per_second:.1f} points/s",
    ]
    lines += [f"{k}: {p}" for k, p in result.paths.items()]
    if result.report_note:
        lines.append(result.report_note)
    return lines


__all__ = ["FmuBundle", "SweepError", "SweepResult", "append_rows", "columns",
           "default_batch_size", "finalize", "read_journal", "run_batch", "run_sweep",
           "summary_lines", "MODES"]
