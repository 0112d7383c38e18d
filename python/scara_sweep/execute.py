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
holds the spec; every journal row's swept values must equal the spec's for its point). A
journal of another sweep is refused naming what differs (``spec_differences``).

Ctrl-C (SIGINT, ``KeyboardInterrupt`` in the client): the sweep's own cluster is shut down
at once (client and cluster closed with short timeouts, then any worker process left is
killed), the journal's rows go to the parquet and the report as at the end of a sweep, and
``SweepInterrupted`` says how many were saved. The worker processes of the sweep's own
``LocalCluster`` ignore SIGINT (they are started with SIGINT ignored, which they inherit), so
that a Ctrl-C in a terminal, which signals the whole process group, reaches the client
only. The archives are extracted under one temporary directory of the client's
(``scara-sweep-*``), removed at the end (also after Ctrl-C); workers of an external
scheduler (``--scheduler``) remove theirs when the sweep ends (``release_worker``); on a
caller's ``client`` they stay for its next sweep until it runs
``client.run(release_worker)``.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Sequence

import pandas as pd

from . import system as systems
from .metrics import metric_columns
from .spec import FMU_FILES, MODES, Scenario, SweepSpec, Task
from .system import System

JOURNAL = "sweep.csv"
PARQUET = "sweep.parquet"
SPEC_FILE = "sweep.json"
#: The most points per task (a lost worker loses at most this much work).
MAX_BATCH = 50


class SweepError(RuntimeError):
    """A sweep that cannot go on as asked (e.g. a journal of another sweep)."""


class SweepInterrupted(Exception):
    """A sweep stopped by Ctrl-C: ``saved`` of ``total`` runs are in the journal in ``out``
    (and in its parquet and report). ``str()`` is the one line the command prints."""

    def __init__(self, saved: int, total: int, out: Path):
        self.saved, self.total, self.out = saved, total, out
        super().__init__(f"{saved} of {total} points saved in {out}; run the same command "
                         "to resume")


@dataclass(frozen=True)
class FmuBundle:
    """The archives' bytes and their content hashes, and the coupled system (ScaraRobot.ssp
    as ``system.System``: plain data, read by the client): what every worker gets, once."""

    plant: bytes
    controller: bytes
    plant_key: str
    controller_key: str
    system: System

    @classmethod
    def from_dir(cls, fmu_dir: str | Path) -> "FmuBundle":
        """The archives of ``fmu_dir`` and the ScaraRobot.ssp found for it
        (``system.ssp_dir``: ``$SCARA_SSP_DIR``, else ``../ssp``, else ``fmu_dir``)."""
        from .simulate import digest

        d = Path(fmu_dir)
        p = (d / FMU_FILES["plant"]).read_bytes()
        c = (d / FMU_FILES["controller"]).read_bytes()
        return cls(p, c, digest(p), digest(c), systems.load(systems.ROBOT, d))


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


def local_cluster(n_workers: int, local_directory: Optional[str | Path] = None):
    """A ``LocalCluster`` of ``n_workers`` single-threaded worker processes with
    ``QUIET_WORKERS``, its logs at ERROR (its warnings are about its own bookkeeping, e.g. the
    tasks a Ctrl-C cancels; a failed point is in the results) and its dashboard on a free port
    (with None the scheduler's HTTP server still takes 8787, which a second cluster on the
    machine finds in use). ``local_directory``: the workers' scratch space (Dask's default
    is a ``dask-scratch-space`` left in the temporary directory)."""
    import dask
    from distributed import LocalCluster

    settings = dict(QUIET_WORKERS)
    if local_directory is not None:
        settings["temporary-directory"] = str(local_directory)
    with dask.config.set(settings):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.ERROR,
                            local_directory=None if local_directory is None
                            else str(local_directory))


#: The worker process's ``simulate.Rig`` per pair of archives (content hashes): made by the
#: first batch, reused by every later one (its instances are reset between points), so a
#: batch pays neither the extraction, nor the modelDescription parsing, nor the
#: instantiation again; at most a few archive pairs per process, for its lifetime.
_RIGS: dict[tuple, object] = {}


#: Held while a batch runs on this worker process (``release_worker`` waits for no batch).
_BUSY = threading.Lock()
#: Set by a ``release_worker`` that found a batch running: that batch releases at its end.
_RELEASE_PENDING = threading.Event()


def run_batch(bundle: FmuBundle, tasks: Sequence[Task], scenario: Scenario,
              scratch: Optional[str] = None) -> list[dict]:
    """Runs ``tasks`` on this worker, reusing one plant + controller pair across them and
    across the batches this process runs (reset between points, new instances after a failed
    point); one row per task. A batch that raises drops the pair (the next one starts anew).
    The archives are extracted under ``scratch`` (the client's temporary directory, on the
    same machine) if given, else under the worker's own temporary directory."""
    from .simulate import Rig, run_point, unpack

    with _BUSY:
        key = (bundle.plant_key, bundle.controller_key, bundle.system.connections)
        rig = _RIGS.get(key)
        if rig is None:
            rig = _RIGS[key] = Rig(unpack(bundle.plant, bundle.plant_key, scratch),
                                   unpack(bundle.controller, bundle.controller_key, scratch),
                                   system=bundle.system)
        try:
            return [run_point(rig, t.point, t.mode, t.values, scenario) for t in tasks]
        except BaseException:
            _RIGS.pop(key, None)
            rig.close()
            raise
        finally:
            if _RELEASE_PENDING.is_set():
                _release()


def _release() -> int:
    from .simulate import forget_unpacked

    _RELEASE_PENDING.clear()
    for rig in list(_RIGS.values()):
        rig.close()
    _RIGS.clear()
    return forget_unpacked()


def release_worker() -> int:
    """Frees this worker's instances and removes its extracted archives (``client.run`` at
    the end of a sweep on an external scheduler); if a batch is running, that batch does it
    when it ends. Returns the number of directories removed now."""
    if _BUSY.acquire(blocking=False):
        try:
            return _release()
        finally:
            _BUSY.release()
    _RELEASE_PENDING.set()
    return 0


#: How to go on when an output directory holds another sweep.
RESUME_HINT = ("to run this sweep beside it, give another directory: --out <other dir>; "
               "--no-resume replaces the old sweep")


def _show(v) -> str:
    """A spec value in a message (numbers by ``spec.fmt``)."""
    from .spec import fmt

    if v is None:
        return "none"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, (int, float)):
        return fmt(v)
    if isinstance(v, list):
        if v and all(isinstance(x, list) and len(x) == 2 and isinstance(x[0], str) for x in v):
            return ", ".join(f"{k}={_show(x)}" for k, x in v) or "none"
        return ", ".join(_show(x) for x in v) if v else "none"
    return str(v)


def spec_differences(old: dict, new: dict) -> list[str]:
    """What differs between two ``SweepSpec.describe()`` dicts (the journal's, this
    sweep's), one ``key (old vs new)`` each: ``grid plant.m2 (10 values vs 5)``,
    ``stop (1 vs 2)``."""
    out: list[str] = []
    for kind in ("grid", "uniform", "normal"):
        a, b = old.get(kind) or {}, new.get(kind) or {}
        for name in [*a, *(n for n in b if n not in a)]:
            if name not in b:
                out.append(f"{kind} {name} (swept vs not)")
            elif name not in a:
                out.append(f"{kind} {name} (not swept vs swept)")
            elif a[name] != b[name]:
                x, y = a[name], b[name]
                if kind == "grid" and len(x) != len(y):
                    out.append(f"grid {name} ({len(x)} values vs {len(y)})")
                elif kind == "grid":
                    out.append(f"grid {name} (values {_show(min(x))}..{_show(max(x))} vs "
                               f"{_show(min(y))}..{_show(max(y))})")
                else:
                    out.append(f"{kind} {name} ({_show(x)} vs {_show(y)})")
        common = [n for n in a if n in b]
        if common != [n for n in b if n in a]:
            out.append(f"the order of the {kind} parameters")
    for key in ("samples", "seed", "modes", "step", "stop", "set", "disturbance"):
        if old.get(key) != new.get(key):
            out.append(f"{key} ({_show(old.get(key))} vs {_show(new.get(key))})")
    return out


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
    hint = RESUME_HINT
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
            raise SweepError(f"{path}: point {rec[0]} ({rec[1]}) is not in this sweep; "
                             f"{RESUME_HINT}")
        for (name, value), got in zip(t.values, rec[2:]):
            if not got == value:
                raise SweepError(
                    f"{path}: point {t.point} has {name} = {got!r}, this sweep {value!r}; "
                    f"{RESUME_HINT}")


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
              report: bool = True, shared_scale: bool = False) -> SweepResult:
    """Runs the sweep ``spec`` (validated by the caller) on the archives in ``fmu_dir``,
    writing ``out_dir``/sweep.csv (journal), sweep.json (spec), sweep.parquet and the report
    (``shared_scale``: one colour scale for the heat maps of both modes).

    The cluster: ``client`` (a ``distributed.Client``, left open), else ``scheduler`` (an
    address to connect to), else a ``LocalCluster`` of ``workers`` (default ``os.cpu_count()``)
    single-threaded processes, started and closed here. ``on_batch(rows_done)`` is called
    after each finished batch is journaled (tests use it to kill a worker mid-sweep).
    ``SweepInterrupted`` after Ctrl-C (module docstring), with what was saved written out.
    """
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
            differs = spec_differences(stored, json.loads(json.dumps(described)))
            if differs:
                raise SweepError(f"{out} holds the journal of another sweep, which differs "
                                 f"in: {', '.join(differs)} (the journal's vs this "
                                 f"command's); {RESUME_HINT}")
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
    run = _Run(client, scheduler, workers)
    interrupted = False
    try:
        try:
            if pending:
                _run_pending(run, spec, fmu_dir, pending, done_keys, batch_size, progress,
                             journal, cols, new_rows, on_batch)
        except KeyboardInterrupt:
            interrupted = True
        # From here on a Ctrl-C waits: what is left (the shutdown, bounded by timeouts, and
        # the files) is what a resume or a reader needs.
        with _sigint_ignored():
            run.shutdown(fast=interrupted)
            if interrupted:
                # What the journal holds is what was saved (a batch being appended when
                # Ctrl-C came may be there in part: its complete lines count).
                new_rows = []
                old = frame([], spec)
                if journal.exists() and journal.stat().st_size > 0:
                    _drop_partial_line(journal)
                    old = finalize(read_journal(journal, spec), spec)
            if not journal.exists():  # nothing pending and nothing journaled: the header
                append_rows(journal, cols, [])
            df = finalize(pd.concat([old, frame(new_rows, spec)], ignore_index=True), spec)
            df.to_parquet(parquet, index=False)
            paths = {"journal": journal, "parquet": parquet, "spec": spec_path}
            note = ""
            if report:
                note = _report(df, spec, out, paths, shared_scale, figures=not interrupted)
    finally:
        run.shutdown(fast=True)
    if interrupted:
        raise SweepInterrupted(len(df), len(tasks), out)
    failed = int((frame(new_rows, spec)["status"] == "failed").sum())
    return SweepResult(df, len(new_rows), failed, skipped, time.perf_counter() - t0, paths,
                       note)


class _sigint_ignored:
    """SIGINT ignored within (in the main thread; elsewhere nothing changes), the previous
    handler restored after."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)
        return False


class _Run:
    """The cluster of one sweep: the caller's client, or a client on ``scheduler``, or a
    client on our own ``LocalCluster`` (whose worker processes ignore SIGINT); the temporary
    directory the own cluster's workers extract the archives into; ``shutdown``."""

    def __init__(self, client, scheduler: Optional[str], workers: Optional[int]):
        self.client = client
        self.scheduler = scheduler
        self.workers = workers
        self.own_client = None
        self.own_cluster = None
        self.scratch: Optional[Path] = None
        self.pids: list[int] = []
        self.closed = False

    def start(self):
        """The client, started if it is ours; ``scratch`` for ``run_batch``."""
        from distributed import Client

        if self.client is None:
            if self.scheduler:
                self.client = self.own_client = Client(self.scheduler)
            else:
                self.scratch = Path(tempfile.mkdtemp(prefix="scara-sweep-"))
                # The workers inherit SIGINT ignored (an ignored signal stays ignored across
                # exec; Python then installs no KeyboardInterrupt handler).
                with _sigint_ignored():
                    self.own_cluster = local_cluster(self.workers or os.cpu_count() or 1,
                                                     self.scratch / "dask")
                    self.pids = _worker_pids(self.own_cluster)
                    self.client = self.own_client = Client(self.own_cluster)
        return self.client

    def shutdown(self, fast: bool) -> None:
        """Closes what is ours (``fast``: timeouts of a few seconds and the distributed logs
        silenced, then any worker process left killed), removes the scratch directory, and
        on a cluster that is not ours asks the workers to remove their extracted archives."""
        if self.closed:
            return
        self.closed = True
        if fast:
            for name in ("distributed", "tornado", "asyncio"):
                logging.getLogger(name).setLevel(logging.CRITICAL)
        if self.own_client is not None and self.own_cluster is None:
            # Our client on an external scheduler: its workers live on; their extracted
            # archives go. (A caller's client keeps them for its next sweep: the caller runs
            # ``client.run(release_worker)`` when done.)
            try:
                self.client.run(release_worker, wait=not fast)
            except Exception:  # noqa: BLE001 - best effort: the workers may be gone
                pass
        if self.own_cluster is not None and fast:
            # The workers are in the middle of points: stopped, not asked to finish. Their
            # nannies, told they are closing, do not start new ones; the workers die before
            # the scheduler closes, so that none of them logs a lost scheduler.
            try:
                from distributed.core import Status

                for nanny in getattr(self.own_cluster, "workers", {}).values():
                    nanny.status = Status.closing_gracefully
            except Exception:  # noqa: BLE001 - best effort: the kill below still happens
                pass
            _kill(self.pids + _worker_pids(self.own_cluster))
        if self.own_client is not None:
            try:
                self.own_client.close(timeout=1 if fast else 30)
            except Exception:  # noqa: BLE001
                pass
        if self.own_cluster is not None:
            try:
                self.own_cluster.close(timeout=2 if fast else 30)
            except Exception:  # noqa: BLE001
                pass
            # Whatever worker is still running after the close is killed.
            _kill(self.pids + _worker_pids(self.own_cluster))
        if self.scratch is not None:
            shutil.rmtree(self.scratch, ignore_errors=True)


def _worker_pids(cluster) -> list[int]:
    """The process ids of a ``LocalCluster``'s worker processes (those running now)."""
    pids = []
    for nanny in getattr(cluster, "workers", {}).values():
        proc = getattr(getattr(nanny, "process", None), "process", None)
        pid = getattr(proc, "pid", None)
        if pid:
            pids.append(int(pid))
    return pids


def _kill(pids: Sequence[int]) -> None:
    """Terminates, then after 1 s kills, those of ``pids`` that are still running children
    of this process (``psutil``: a reused id of another process is left alone)."""
    import psutil

    me = os.getpid()
    procs = []
    for pid in set(pids):
        try:
            p = psutil.Process(pid)
            if p.ppid() == me and p.status() != psutil.STATUS_ZOMBIE:
                procs.append(p)
        except psutil.Error:
            continue
    for p in procs:
        try:
            p.terminate()
        except psutil.Error:
            pass
    _, alive = psutil.wait_procs(procs, timeout=1)
    for p in alive:
        try:
            p.kill()
        except psutil.Error:
            pass
    psutil.wait_procs(alive, timeout=1)


def _run_pending(run: _Run, spec: SweepSpec, fmu_dir, pending: Sequence[Task], done_keys,
                 batch_size, progress: bool, journal: Path, cols, new_rows: list[dict],
                 on_batch) -> None:
    """Submits the pending tasks in batches and journals every finished batch."""
    from distributed import as_completed
    try:
        from distributed.client import FutureCancelledError as CancelledError
    except ImportError:  # distributed < 2024.11 raised the plain one
        from concurrent.futures import CancelledError
    from tqdm import tqdm

    client = run.start()
    n_workers = max(1, len(client.scheduler_info().get("workers", {})))
    size = batch_size or default_batch_size(len(pending), n_workers)
    bundle = bundle_on(client, FmuBundle.from_dir(fmu_dir))
    batches = [pending[i:i + size] for i in range(0, len(pending), size)]
    scratch = str(run.scratch) if run.scratch is not None else None

    def submit(b: int):
        return client.submit(run_batch, bundle, batches[b], spec.scenario, scratch,
                             pure=False, retries=2)

    batch_of = {}
    for b in range(len(batches)):
        batch_of[submit(b)] = b
    resubmitted = [0] * len(batches)
    seen = set(done_keys)
    ac = as_completed(list(batch_of))
    bar = tqdm(total=len(pending), file=sys.stderr, disable=not progress, unit="pt",
               desc="sweep")
    try:
        for fut in ac:
            b = batch_of.pop(fut)
            try:
                result = fut.result()
            except CancelledError:
                # The scheduler gave the task up (e.g. its input was on workers that died);
                # no row of it was journaled: run it again.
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
    except KeyboardInterrupt:
        bar.leave = False  # the one line after Ctrl-C stands alone
        raise
    finally:
        bar.close()


def _report(df: pd.DataFrame, spec: SweepSpec, out: Path, paths: dict[str, Path],
            shared_scale: bool = False, figures: bool = True) -> str:
    """Calls ``scara_sweep.report.write_report(df, spec, out, shared_scale=...,
    figures=...)`` if that module exists (after Ctrl-C without figures: they take seconds,
    and the resume draws them)."""
    import importlib

    try:
        report_module = importlib.import_module(f"{__package__}.report")
    except ModuleNotFoundError as e:
        if e.name == f"{__package__}.report":
            return "no report: scara_sweep.report is not installed"
        raise
    kwargs: dict = {"shared_scale": True} if shared_scale else {}
    if not figures:
        kwargs["figures"] = False
    written = report_module.write_report(df, spec, out, **kwargs)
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


__all__ = ["FmuBundle", "SweepError", "SweepInterrupted", "SweepResult", "release_worker",
           "spec_differences", "append_rows", "columns",
           "default_batch_size", "finalize", "read_journal", "run_batch", "run_sweep",
           "summary_lines", "MODES"]
