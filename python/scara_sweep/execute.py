"""The client side: the sweep on a Dask cluster, with a resumable journal.

``run_sweep`` ships the archives' bytes (and, for the native engine, the ``scara-master``
binary's) to the cluster once (as the result of a task, ``bundle_on``, which the scheduler
can recompute; each worker fetches it once), submits one task per batch of points of one
mode (``pure=False, retries=2``: the scheduler reruns the tasks of a worker that dies), a
few per worker in flight, each made from the spec's value array when it is submitted
(``Batch``), collects them with ``distributed.as_completed`` and appends every finished
batch's journal lines (made on the worker) to the journal ``OUT/sweep.csv``. At the end the
journal is read back (``read_journal``: pyarrow's CSV reader, exact floats), deduplicated
by (point, mode), sorted by point and mode, and goes to ``OUT/sweep.parquet`` and, if the
module exists, to ``scara_sweep.report.write_report``. The client keeps nothing per point
during the sweep but two bits and the swept values (8 bytes each).

Engines (``engine``): ``native`` (the default) runs a batch through one long-lived
``scara-master batch`` process per worker (``native``), in batches of about 0.5 s of work
(``native.BATCH_STEPS``); ``fmpy`` through FMPy's ``FMU2Slave`` (``simulate.Rig``), at most
``MAX_BATCH`` points per batch. Both give the same rows, bit for bit.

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
import io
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

import numpy as np
import pandas as pd

from . import native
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
    #: The native engine's ``scara-master`` binary (its bytes, content hash and file name);
    #: empty for the FMPy engine.
    master: bytes = b""
    master_key: str = ""
    master_name: str = "scara-master"

    @classmethod
    def from_dir(cls, fmu_dir: str | Path,
                 master: Optional[str | Path] = None) -> "FmuBundle":
        """The archives of ``fmu_dir`` and the ScaraRobot.ssp found for it
        (``system.ssp_dir``: ``$SCARA_SSP_DIR``, else ``../ssp``, else ``fmu_dir``), and the
        binary ``master`` if given (the native engine)."""
        from .simulate import digest

        d = Path(fmu_dir)
        p = (d / FMU_FILES["plant"]).read_bytes()
        c = (d / FMU_FILES["controller"]).read_bytes()
        extra: dict = {}
        if master is not None:
            m = Path(master).read_bytes()
            extra = {"master": m, "master_key": digest(m), "master_name": Path(master).name}
        return cls(p, c, digest(p), digest(c), systems.load(systems.ROBOT, d), **extra)


@dataclass(frozen=True)
class Batch:
    """One task's points: ``index`` (its number in the sweep), one ``mode``, the point
    indices ``points`` and their swept values ``values`` (shape ``(len(points),
    len(names))``, columns ``names``: the spec's ``swept``). Made by the client from the
    spec's value array as the batch is submitted: nothing per point lives on the client."""

    index: int
    mode: str
    points: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]

    def tasks(self) -> list[Task]:
        """The batch as ``Task``s (the FMPy engine's unit)."""
        return [Task(int(p), self.mode, tuple(zip(self.names, map(float, v))))
                for p, v in zip(self.points.tolist(), self.values.tolist())]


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
    key = (f"scara-sweep-fmus-{bundle.plant_key[:16]}-{bundle.controller_key[:16]}"
           f"-{bundle.master_key[:16] or 'fmpy'}")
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
    return forget_unpacked() + native.release()


def _log_start(token: Optional[str], index: int) -> None:
    """Tells the scheduler that batch ``index`` of sweep ``token`` starts here (an event of
    topic ``scara-sweep-<token>``): the client counts the batches run more than once, i.e.
    again after a lost worker. Nothing outside a Dask worker."""
    if token is None:
        return
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):
        return
    worker.log_event(f"scara-sweep-{token}", int(index))


def run_fmpy_batch(bundle: FmuBundle, batch: Batch, scenario: Scenario,
                   scratch: Optional[str] = None,
                   token: Optional[str] = None) -> native.BatchResult:
    """The FMPy engine's task: ``run_batch`` on the batch's points, as journal lines."""
    _log_start(token, batch.index)
    rows = run_batch(bundle, batch.tasks(), scenario, scratch)
    cols = ["point", "mode", *batch.names, "status", "message", *metric_columns()]
    return native.BatchResult(journal_text(cols, rows), len(rows),
                              sum(r["status"] == "failed" for r in rows))


def run_native_batch(bundle: FmuBundle, batch: Batch, scenario: Scenario,
                     scratch: Optional[str] = None,
                     token: Optional[str] = None) -> native.BatchResult:
    """The native engine's task: the batch through this worker process's long-lived
    ``scara-master batch`` (``native.run_batch``), as journal lines."""
    _log_start(token, batch.index)
    with _BUSY:
        try:
            return native.run_batch(bundle, batch, scenario, scratch)
        finally:
            if _RELEASE_PENDING.is_set():
                _release()


#: The task function of each engine.
ENGINES = {"native": run_native_batch, "fmpy": run_fmpy_batch}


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


def journal_text(cols: Sequence[str], rows: Sequence[dict]) -> str:
    """The journal lines of ``rows`` (``csv.writer``'s quoting and line ends, floats in
    their shortest round-trip form)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    for r in rows:
        w.writerow([_cell(r[c]) for c in cols])
    return buf.getvalue()


def append_text(path: Path, cols: Sequence[str], text: str) -> None:
    """Appends journal lines ``text`` to the CSV journal ``path`` (with a header if it is
    new), flushed to the disk."""
    new = not path.exists() or path.stat().st_size == 0
    with open(path, "a", newline="", encoding="utf-8") as f:
        if new:
            csv.writer(f).writerow(cols)
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


def append_rows(path: Path, cols: Sequence[str], rows: Sequence[dict]) -> None:
    """Appends ``rows`` to the CSV journal ``path`` (with a header if it is new), flushed."""
    append_text(path, cols, journal_text(cols, rows))


_TEXTS = ("mode", "status", "message")


def read_journal(path: Path, spec: SweepSpec) -> pd.DataFrame:
    """The journal's rows as a DataFrame of ``columns(spec)``; ``SweepError`` if it is not
    a journal of this sweep. Parsed by pyarrow's CSV reader with the column types given:
    every float reads back exactly as written (its shortest round-trip form; ``nan``,
    ``inf``), an empty ``message`` stays an empty string, and a line with another number
    of fields or a cell that is not a number is refused. 10⁶ rows read in seconds."""
    import pyarrow as pa
    from pyarrow import csv as pa_csv

    cols = columns(spec)
    hint = RESUME_HINT
    with open(path, newline="", encoding="utf-8") as f:
        header = next(csv.reader(f), None)
    if header != cols:
        raise SweepError(f"{path}: columns {header} are not this sweep's {cols}; {hint}")
    types = {c: pa.string() if c in _TEXTS else pa.int64() if c == "point" else pa.float64()
             for c in cols}
    try:
        table = pa_csv.read_csv(
            path, parse_options=pa_csv.ParseOptions(newlines_in_values=True),
            convert_options=pa_csv.ConvertOptions(
                column_types=types, null_values=[], strings_can_be_null=False,
                quoted_strings_can_be_null=False))
    except (pa.ArrowInvalid, OSError) as e:
        raise SweepError(f"{path}: {e}; {hint}") from None
    return _typed(table.to_pandas(), spec)


def _typed(df: pd.DataFrame, spec: SweepSpec) -> pd.DataFrame:
    """``df`` with the output columns and dtypes (``point`` int64, the texts ``str``, the
    rest float64)."""
    cols = columns(spec)
    df = df[cols] if list(df.columns) != cols else df
    df["point"] = df["point"].astype("int64")
    for c in _TEXTS:
        df[c] = df[c].astype(str)
    for c in cols:
        if c not in ("point", *_TEXTS):
            df[c] = df[c].astype("float64")
    return df


def frame(rows: Sequence[dict], spec: SweepSpec) -> pd.DataFrame:
    """Rows as a DataFrame with the output columns and dtypes."""
    return _typed(pd.DataFrame(list(rows), columns=columns(spec)), spec)


def finalize(df: pd.DataFrame, spec: SweepSpec) -> pd.DataFrame:
    """Deduplicated by (point, mode) (first kept), sorted by point then mode order."""
    order = {m: i for i, m in enumerate(spec.modes)}
    df = df.drop_duplicates(subset=["point", "mode"], keep="first")
    key = df["point"] * len(order) + df["mode"].map(order)
    return df.iloc[key.argsort(kind="stable")].reset_index(drop=True)


def _drop_partial_line(path: Path) -> None:
    """Cuts a last line without its newline (a client that died while appending): that
    row was not journaled completely, so its point runs again. Reads only the file's end."""
    size = path.stat().st_size
    if size == 0:
        return
    with open(path, "r+b") as f:
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return
        # The last line break: search backwards in blocks.
        end = size
        while end > 0:
            start = max(0, end - (1 << 16))
            f.seek(start)
            block = f.read(end - start)
            at = block.rfind(b"\n")
            if at >= 0:
                f.truncate(start + at + 1)
                return
            end = start
        f.truncate(0)


def _check_resumed(df: pd.DataFrame, spec: SweepSpec, values: np.ndarray,
                   path: Path) -> None:
    """``SweepError`` unless every journal row is a (point, mode) of the sweep with the
    same swept values as ``values`` (``spec.value_columns()``; compared exactly: the
    journal stores floats in round-trip form). Vectorized: 10⁶ rows take a fraction of a
    second; the first offending row (in ``df``'s order) is named."""
    points = df["point"].to_numpy()
    modes = df["mode"].to_numpy(dtype=object)
    outside = (points < 0) | (points >= len(values)) | ~np.isin(modes, list(spec.modes))
    if outside.any():
        k = int(np.flatnonzero(outside)[0])
        raise SweepError(f"{path}: point {int(points[k])} ({modes[k]}) is not in this sweep; "
                         f"{RESUME_HINT}")
    swept = spec.swept
    if not swept or df.empty:
        return
    got = df[swept].to_numpy(dtype=np.float64)
    want = values[points]
    bad = ~(got == want)
    if bad.any():
        k, j = (int(i) for i in np.argwhere(bad)[0])
        raise SweepError(
            f"{path}: point {int(points[k])} has {swept[j]} = {float(got[k, j])!r}, this "
            f"sweep {float(want[k, j])!r}; {RESUME_HINT}")


# -- the sweep ---------------------------------------------------------------------------------

@dataclass
class SweepResult:
    """What ``run_sweep`` did: the final rows, counts (rows) and wall time [s];
    ``reruns``: the batches that ran more than once (again after a lost worker)."""

    df: pd.DataFrame
    done: int
    failed: int
    skipped: int
    wall_time: float
    paths: dict[str, Path] = field(default_factory=dict)
    report_note: str = ""
    reruns: int = 0

    @property
    def points_per_second(self) -> float:
        return self.done / self.wall_time if self.wall_time > 0 else math.nan


def default_batch_size(n_tasks: int, n_workers: int, engine: str = "fmpy",
                       steps_per_point: int = 1000) -> int:
    """At least 4 tasks per worker, and at most ``MAX_BATCH`` points per task (FMPy engine)
    or about 0.5 s of the master's work (native engine: ``native.BATCH_STEPS``
    communication steps, ``steps_per_point`` per point)."""
    most = MAX_BATCH if engine == "fmpy" else max(1, native.BATCH_STEPS // max(1, steps_per_point))
    return max(1, min(most, n_tasks // (4 * max(1, n_workers)) or 1))


#: The engines, ``--engine``: ``native`` (the Rust master, ``scara-master batch``) or
#: ``fmpy`` (FMPy's ``FMU2Slave``, ``simulate.Rig``).
ENGINE_NAMES = ("native", "fmpy")


def run_sweep(spec: SweepSpec, fmu_dir: str | Path, out_dir: str | Path, *,
              scheduler: Optional[str] = None, workers: Optional[int] = None,
              batch_size: Optional[int] = None, resume: bool = True, progress: bool = True,
              client=None, on_batch: Optional[Callable[[int], None]] = None,
              report: bool = True, shared_scale: bool = False, engine: str = "native",
              master: Optional[str | Path] = None) -> SweepResult:
    """Runs the sweep ``spec`` (validated by the caller) on the archives in ``fmu_dir``,
    writing ``out_dir``/sweep.csv (journal), sweep.json (spec), sweep.parquet and the report
    (``shared_scale``: one colour scale for the heat maps of both modes).

    ``engine``: ``native`` (the default; every point through ``scara-master batch``, the
    binary ``master`` or ``$SCARA_MASTER``, ``native.find_master``) or ``fmpy``. The
    cluster: ``client`` (a ``distributed.Client``, left open), else ``scheduler`` (an
    address to connect to), else a ``LocalCluster`` of ``workers`` (default ``os.cpu_count()``)
    single-threaded processes, started and closed here. ``on_batch(rows_done)`` is called
    after each finished batch is journaled (tests use it to kill a worker mid-sweep).
    ``SweepInterrupted`` after Ctrl-C (module docstring), with what was saved written out;
    ``SweepError`` for a journal of another sweep, a native engine without its binary, or
    a batch that failed on every try.
    """
    t0 = time.perf_counter()
    if engine not in ENGINE_NAMES:
        raise SweepError(f"engine {engine!r}: expected one of {', '.join(ENGINE_NAMES)}")
    fmu_dir = Path(fmu_dir)
    binary: Optional[Path] = None
    if engine == "native":
        try:
            binary = native.find_master(master)
            native.Encoder(spec.scenario, spec.swept, spec.modes[0])  # finite fixed values
            native.probe(binary, fmu_dir / FMU_FILES["plant"],
                         fmu_dir / FMU_FILES["controller"])
        except native.NativeError as e:
            raise SweepError(str(e)) from None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    journal, spec_path, parquet = out / JOURNAL, out / SPEC_FILE, out / PARQUET
    cols = columns(spec)
    described = spec.describe()
    values = spec.value_columns()

    done = np.zeros((len(spec.modes), spec.n_points), dtype=bool)
    skipped = 0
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
        _check_resumed(old, spec, values, journal)
        mode_index = old["mode"].map({m: i for i, m in enumerate(spec.modes)}).to_numpy()
        done[mode_index, old["point"].to_numpy()] = True
        skipped = len(old)
        del old
    else:
        journal.unlink(missing_ok=True)
        parquet.unlink(missing_ok=True)
    spec_path.write_text(json.dumps(described, indent=1) + "\n")
    pending = [(mode, np.flatnonzero(~done[i])) for i, mode in enumerate(spec.modes)]
    n_pending = sum(len(p) for _, p in pending)

    counts = _Counts()
    run = _Run(client, scheduler, workers)
    interrupted = False
    try:
        try:
            if n_pending:
                _run_pending(run, spec, fmu_dir, values, pending, batch_size, progress,
                             journal, cols, counts, on_batch, engine, binary)
        except KeyboardInterrupt:
            interrupted = True
        # From here on a Ctrl-C waits: what is left (the shutdown, bounded by timeouts, and
        # the files) is what a resume or a reader needs.
        with _sigint_ignored():
            run.shutdown(fast=interrupted)
            if interrupted and journal.exists():
                # What the journal holds is what was saved (a batch being appended when
                # Ctrl-C came may be there in part: its complete lines count).
                _drop_partial_line(journal)
            if not journal.exists() or journal.stat().st_size == 0:
                # Nothing pending and nothing journaled: the header.
                append_text(journal, cols, "")
            # Every row, the resumed and the new ones, read back from the journal.
            df = finalize(read_journal(journal, spec), spec)
            df.to_parquet(parquet, index=False)
            paths = {"journal": journal, "parquet": parquet, "spec": spec_path}
            note = ""
            if report:
                note = _report(df, spec, out, paths, shared_scale, figures=not interrupted)
    finally:
        run.shutdown(fast=True)
    if interrupted:
        raise SweepInterrupted(len(df), spec.n_tasks, out)
    return SweepResult(df, counts.rows, counts.failed, skipped, time.perf_counter() - t0,
                       paths, note, counts.reruns())


@dataclass
class _Counts:
    """What the batches of this run gave: rows journaled, of which failed; the number of
    starts of every batch (events from the workers, ``_log_start``)."""

    rows: int = 0
    failed: int = 0
    starts: dict[int, int] = field(default_factory=dict)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def started(self, event) -> None:
        """A ``subscribe_topic`` handler: ``event`` = (time, batch index)."""
        with self.lock:
            b = int(event[1])
            self.starts[b] = self.starts.get(b, 0) + 1

    def reruns(self) -> int:
        with self.lock:
            return sum(n - 1 for n in self.starts.values() if n > 1)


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


class EngineError(SweepError):
    """A batch that failed on every try (its worker's error in the message); the journal
    keeps every finished batch (the same command resumes)."""


def _run_pending(run: _Run, spec: SweepSpec, fmu_dir: Path, values: np.ndarray,
                 pending: Sequence[tuple[str, np.ndarray]], batch_size: Optional[int],
                 progress: bool, journal: Path, cols: Sequence[str], counts: _Counts,
                 on_batch, engine: str, binary: Optional[Path]) -> None:
    """Submits the pending points (per mode, mode-major) in batches, a bounded number in
    flight (each ``Batch`` made from ``values`` when it is submitted), and journals every
    finished batch's lines as they come."""
    import uuid

    from distributed import as_completed
    try:
        from distributed.client import FutureCancelledError as CancelledError
    except ImportError:  # distributed < 2024.11 raised the plain one
        from concurrent.futures import CancelledError
    from tqdm import tqdm

    from .spec import communication_steps

    client = run.start()
    n_workers = max(1, len(client.scheduler_info().get("workers", {})))
    n_pending = sum(len(p) for _, p in pending)
    steps = len(communication_steps(spec.scenario.step, spec.scenario.stop))
    size = batch_size or default_batch_size(n_pending, n_workers, engine, steps)
    slices = [(mode, points[i:i + size]) for mode, points in pending
              for i in range(0, len(points), size)]
    bundle = bundle_on(client, FmuBundle.from_dir(fmu_dir, binary))
    scratch = str(run.scratch) if run.scratch is not None else None
    token = uuid.uuid4().hex
    topic = f"scara-sweep-{token}"
    # Older distributed releases within the package's range may lack it (no rerun count).
    subscribed = hasattr(client, "subscribe_topic")
    if subscribed:
        client.subscribe_topic(topic, counts.started)
    task = ENGINES[engine]
    names = tuple(spec.swept)
    # Enough batches queued that no worker waits for the next one; the rest are made and
    # submitted as batches finish (the client holds no task per point).
    window = max(4, 3 * n_workers)

    def submit(b: int):
        mode, points = slices[b]
        batch = Batch(b, mode, points, values[points], names)
        return client.submit(task, bundle, batch, spec.scenario, scratch, token,
                             pure=False, retries=2)

    batch_of: dict = {}
    resubmitted = [0] * len(slices)
    ac = as_completed()
    next_batch = 0

    def fill() -> None:
        nonlocal next_batch
        while next_batch < len(slices) and len(batch_of) < window:
            fut = submit(next_batch)
            batch_of[fut] = next_batch
            ac.add(fut)
            next_batch += 1

    fill()
    # smoothing=0: the rate (and the ETA) is the mean since the start, steady although the
    # rows come a batch (about half a second of work) at a time.
    bar = tqdm(total=n_pending, file=sys.stderr, disable=not progress, unit="pt",
               desc="sweep", smoothing=0, dynamic_ncols=True)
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
            except Exception as e:  # noqa: BLE001 - the worker's error, after its retries
                mode, points = slices[b]
                raise EngineError(
                    f"the batch of {len(points)} {mode} points from point {int(points[0])} "
                    f"failed on every try ({engine} engine): {type(e).__name__}: {e}; the "
                    "journal keeps the finished points (the same command resumes)") from None
            append_text(journal, cols, result.text)
            counts.rows += result.rows
            counts.failed += result.failed
            bar.update(result.rows)
            fut.release()
            fill()
            if on_batch is not None:
                on_batch(counts.rows)
    except KeyboardInterrupt:
        bar.leave = False  # the one line after Ctrl-C stands alone
        raise
    finally:
        bar.close()
        try:
            if subscribed:
                client.unsubscribe_topic(topic)
        except Exception:  # noqa: BLE001 - best effort: the client may be closing
            pass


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
    if result.reruns:
        lines.append(f"batches run again after a lost worker: {result.reruns}")
    lines += [f"{k}: {p}" for k, p in result.paths.items()]
    if result.report_note:
        lines.append(result.report_note)
    return lines


__all__ = ["Batch", "ENGINE_NAMES", "EngineError", "FmuBundle", "SweepError",
           "SweepInterrupted", "SweepResult", "append_rows", "append_text", "columns",
           "default_batch_size", "finalize", "journal_text", "read_journal",
           "release_worker", "run_batch", "run_fmpy_batch", "run_native_batch", "run_sweep",
           "spec_differences", "summary_lines", "MODES"]
