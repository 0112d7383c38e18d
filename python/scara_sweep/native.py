"""The native engine (``--engine native``, the default): each Dask task runs a batch of
points through the Rust master, ``scara-master batch``, which loads the same ``.fmu``
archives through their C ABI (the ``fmi`` crate's importer) and answers one JSON line per
point.

Why JSON lines over a pipe and not a Python extension (PyO3/maturin): nothing to compile
for the Python side (the package stays pure Python, installable with pip alone; the master
is the binary ``cargo xtask simulate`` already builds), the FMUs run in a process of their
own (a crash of a point kills that process, not the Dask worker), and the master is the one
the project tests against everything else, bit for bit. The price, the JSON round trip per
point, is measured by ``python -m scara_sweep.bench`` (docs/performance.md).

The protocol (``scara-master batch --plant P.fmu --controller C.fmu``): one JSON object
per stdin line, ``{"id": <echoed>, "params": [["plant.m2", 0.05], ...], "step": h,
"stop": t, "disturbance": [d1, d2], "series": false}``; one answer line per request, in
order, ``{"id": ..., "status": "ok"|"failed", "message": "...", "rows": n, "metrics":
{"rise_time_1": ..., ...} | null}`` (``null`` for an undefined metric); ``"series": true``
adds the arrays ``time``, ``theta1``, ``theta2``, ``tau1``, ``tau2``. End of stdin: the
master exits 0.

The worker side: the bundle a sweep ships to the cluster (``execute.FmuBundle``) carries
the master's bytes beside the archives', so that the workers of an external scheduler need
nothing installed but the same platform. Each worker process writes the binary and the
archives once into a directory of its scratch space, starts one long-lived
``scara-master batch`` (``MasterProcess``, kept across batches as the FMPy engine keeps its
``simulate.Rig``), and for each batch writes the batch's lines from a writer thread while
it reads the answers (neither pipe can fill up and block the other side), then turns them
into journal lines (``journal_lines``: the cells ``execute.append_rows`` writes for
``simulate.row_for``'s rows). A master that dies fails that batch (Dask runs it again; the
next batch starts a new master).

Floats cross the pipe in their shortest round-trip form both ways (Python's ``repr``, the
master's ``ryu``), so the values the FMUs get and the metrics the journal keeps are the
same doubles as the FMPy engine's (``python/tests/test_native.py``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import stat
import subprocess
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

from .metrics import metric_columns
from .spec import MODES, Scenario

#: The environment variable naming the ``scara-master`` binary (``cargo xtask sweep`` sets
#: it to the one it builds, ``<target>/tools/scara-master``).
ENV = "SCARA_MASTER"
#: Communication steps per batch of the native engine: about 0.5 s of the master's work at
#: the 300-500 ns per communication step a point costs it (the coupled step, the exchange,
#: the recorded row, the metrics; python -m scara_sweep.bench), so that a batch costs Dask a
#: few milliseconds in 500 and a lost worker loses about half a second.
BATCH_STEPS = 1_000_000
#: How much of the master's stderr a failed batch quotes.
_STDERR_TAIL = 2000


class NativeError(RuntimeError):
    """The native engine cannot run: no binary, a binary that does not run, or a master that
    died in a batch (its exit status and the end of its stderr in the message)."""


def find_master(master: Optional[str | os.PathLike] = None) -> Path:
    """The ``scara-master`` binary: ``master`` (``--master``), else ``$SCARA_MASTER``;
    ``NativeError`` saying how to get one if neither names an executable file."""
    given = master if master is not None else os.environ.get(ENV) or None
    how = ("the native engine (--engine native, the default) runs the points through the "
           "Rust master: build it with `cargo build --profile tools -p scara-master` "
           "(target/tools/scara-master) and give it with --master PATH or $SCARA_MASTER "
           "(`cargo xtask sweep` does both), or run the sweep through FMPy with "
           "--engine fmpy")
    if given is None:
        raise NativeError(f"no scara-master binary: {how}")
    path = Path(given)
    if not path.is_file():
        origin = "--master" if master is not None else f"${ENV}"
        raise NativeError(f"{origin} {path}: no such file; {how}")
    if not os.access(path, os.X_OK):
        raise NativeError(f"{path}: not executable; {how}")
    return path


def probe(master: Path, plant: Path, controller: Path, timeout: float = 120.0) -> None:
    """Runs ``master batch`` on the archives with an empty input (it loads them and exits
    0): ``NativeError`` with its stderr if it does not, before any cluster starts (a binary
    without the batch mode, of another platform, or archives it cannot load)."""
    cmd = [str(master), "batch", "--plant", str(plant), "--controller", str(controller)]
    try:
        proc = subprocess.run(cmd, input=b"", capture_output=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise NativeError(f"cannot run `{' '.join(cmd)}`: {e}") from None
    if proc.returncode != 0:
        err = proc.stderr.decode("utf-8", "replace").strip()[-_STDERR_TAIL:]
        raise NativeError(f"`{' '.join(cmd)}` exited with status {proc.returncode}: {err}")


# -- requests --------------------------------------------------------------------------------

def _number(v: float) -> str:
    """A finite float as a JSON number, in its shortest round-trip form."""
    v = float(v)
    if not math.isfinite(v):
        raise NativeError(f"{v!r} is not a finite number: the native engine passes finite "
                          "values only (JSON has no NaN or infinity); --engine fmpy sets it")
    return repr(v)


def request_line(point_id: int, params: Sequence[tuple[str, float]], scenario: Scenario,
                 series: bool = False) -> str:
    """One request line (with its line break) of a run with ``params`` (in the order set;
    the last of a name wins) in ``scenario``."""
    return json.dumps({
        "id": int(point_id),
        "params": [[str(n), float(_number(v))] for n, v in params],
        "step": float(scenario.step), "stop": float(scenario.stop),
        "disturbance": [float(_number(d)) for d in scenario.disturbance],
        "series": bool(series),
    }, separators=(",", ":"), allow_nan=False) + "\n"


class Encoder:
    """The request lines of the points of one mode: the scenario's fixed parameters, the
    swept ``names`` and ``controller.mode`` (the order of ``simulate.run_point``), as one
    template filled with each point's id and values (``repr``; the same text
    ``request_line`` gives)."""

    def __init__(self, scenario: Scenario, names: Sequence[str], mode: str):
        fixed = "".join(f"[{json.dumps(n)},{_number(v)}]," for n, v in scenario.fixed)
        self.names = [json.dumps(n) for n in names]
        tail = (f'["controller.mode",{float(MODES[mode])!r}]],'
                f'"step":{_number(scenario.step)},"stop":{_number(scenario.stop)},'
                f'"disturbance":[{_number(scenario.disturbance[0])},'
                f'{_number(scenario.disturbance[1])}],"series":false}}\n')
        self.head, self.fixed, self.tail = '{"id":', fixed, tail

    def line(self, point: int, cells: Sequence[str]) -> str:
        """The request of ``point`` whose swept values are ``cells`` (their ``repr``)."""
        swept = "".join(f"[{n},{c}]," for n, c in zip(self.names, cells))
        return f'{self.head}{point},"params":[{self.fixed}{swept}{self.tail}'


def value_cells(values: Sequence[Sequence[float]]) -> list[list[str]]:
    """Each point's swept values as text: the request's numbers and the journal's cells
    (``repr``, the shortest round-trip form; ``NativeError`` for a value that is not
    finite)."""
    return [[_number(v) for v in row] for row in values]


# -- answers -----------------------------------------------------------------------------------

_METRICS = metric_columns()


def _message_cell(text: str) -> str:
    """A text cell as ``csv.writer`` writes it (quoted when it holds a comma, a quote or a
    line break)."""
    if not text or not any(c in text for c in ',"\r\n'):
        return text
    buf = io.StringIO()
    csv.writer(buf).writerow([text])
    return buf.getvalue()[:-2]


def journal_lines(points: Sequence[int], mode: str, cells: Sequence[Sequence[str]],
                  answers: Sequence[dict]) -> tuple[str, int]:
    """The journal lines of a batch's answers and the number of failed points: the bytes
    ``execute.append_rows`` writes for the rows ``simulate.row_for(point, mode, values,
    status, message, metrics)`` (a ``null`` metric is NaN, a failed point's metrics NaN)."""
    out = []
    failed = 0
    for point, row, answer in zip(points, cells, answers):
        status = answer.get("status")
        if status not in ("ok", "failed"):
            raise NativeError(f"point {point}: status {status!r} in {answer!r}")
        metrics = answer.get("metrics") if status == "ok" else None
        if status == "failed":
            failed += 1
        if metrics is None:
            values = ["nan"] * len(_METRICS)
        else:
            values = ["nan" if metrics[c] is None else repr(float(metrics[c]))
                      for c in _METRICS]
        message = _message_cell(str(answer.get("message") or ""))
        out.append(f"{point},{mode},{','.join(row)}{',' if row else ''}{status},{message},"
                   f"{','.join(values)}\r\n")
    return "".join(out), failed


# -- the master process ----------------------------------------------------------------------

class MasterProcess:
    """One ``scara-master batch`` process on ``plant`` and ``controller`` (archive paths),
    its stderr in a file of ``workdir`` and ``TMPDIR`` there (the archives it extracts stay
    inside the directory the worker removes)."""

    def __init__(self, binary: Path, plant: Path, controller: Path, workdir: Path):
        self.workdir = Path(workdir)
        self.log_path = self.workdir / f"scara-master-{os.getpid()}-{id(self):x}.log"
        self.log = open(self.log_path, "wb")
        self.cmd = [str(binary), "batch", "--plant", str(plant), "--controller",
                    str(controller)]
        env = dict(os.environ, TMPDIR=str(self.workdir))
        try:
            self.proc = subprocess.Popen(self.cmd, stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, stderr=self.log,
                                         env=env, cwd=str(self.workdir))
        except OSError as e:
            self.log.close()
            raise NativeError(f"cannot start `{' '.join(self.cmd)}`: {e}") from None

    @property
    def pid(self) -> int:
        return self.proc.pid

    def exchange(self, data: bytes, n: int) -> list[bytes]:
        """Writes ``data`` (``n`` request lines) from a thread while reading the ``n``
        answer lines here; ``NativeError`` if the master ends first."""
        assert self.proc.stdin is not None and self.proc.stdout is not None
        stdin, stdout = self.proc.stdin, self.proc.stdout

        def write() -> None:
            try:
                stdin.write(data)
                stdin.flush()
            except (OSError, ValueError):  # the master died: the reader says how
                pass

        writer = threading.Thread(target=write, name="scara-master-writer", daemon=True)
        writer.start()
        answers = []
        try:
            for _ in range(n):
                line = stdout.readline()
                if not line.endswith(b"\n"):
                    raise self._died(len(answers), n)
                answers.append(line)
        finally:
            writer.join(timeout=None if len(answers) == n else 5)
        return answers

    def _died(self, done: int, n: int) -> NativeError:
        """The error of a master that stopped answering (killed, after a protocol error)."""
        try:
            status: Any = self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            status = f"none (killed: it stopped answering, {self.proc.wait()})"
        self.log.flush()
        try:
            err = self.log_path.read_bytes().decode("utf-8", "replace").strip()
        except OSError:
            err = ""
        tail = f": {err[-_STDERR_TAIL:]}" if err else ""
        return NativeError(f"scara-master batch (pid {self.proc.pid}) exited with status "
                           f"{status} after {done} of the {n} points of this batch{tail}")

    def close(self) -> None:
        """Ends the master (end of its input; killed if it does not exit within 5 s)."""
        try:
            if self.proc.stdin is not None:
                self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if self.proc.stdout is not None:
            self.proc.stdout.close()
        self.log.close()


def run_lines(master: MasterProcess, lines: Sequence[str]) -> list[dict]:
    """The answers to ``lines`` (request lines), parsed; ``NativeError`` for an answer whose
    ``id`` is not its request's."""
    answers = [json.loads(a) for a in master.exchange("".join(lines).encode(), len(lines))]
    for line, answer in zip(lines, answers):
        want = json.loads(line)["id"]
        if answer.get("id") != want:
            raise NativeError(f"answer {answer.get('id')!r} to request {want!r}: out of order")
    return answers


# -- the worker --------------------------------------------------------------------------------

#: The worker process's master and its directory, per (archives, binary) content hashes.
_MASTERS: dict[tuple, MasterProcess] = {}
_DIRS: dict[tuple, Path] = {}


@dataclass(frozen=True)
class BatchResult:
    """What a batch returns to the client: its journal lines (``text``, ready to append),
    its rows and how many of them failed."""

    text: str
    rows: int
    failed: int


def _workdir(bundle, scratch: Optional[str]) -> tuple[tuple, Path]:
    """The directory holding this worker's copy of the binary and the archives (written
    once per process and content)."""
    key = (bundle.plant_key, bundle.controller_key, bundle.master_key)
    d = _DIRS.get(key)
    if d is not None and d.is_dir():
        return key, d
    if scratch is not None:
        Path(scratch).mkdir(parents=True, exist_ok=True)
    d = Path(tempfile.mkdtemp(prefix=f"scara-sweep-native-{bundle.master_key[:12]}-",
                              dir=scratch))
    binary = d / bundle.master_name
    binary.write_bytes(bundle.master)
    binary.chmod(binary.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    (d / "ScaraPlant.fmu").write_bytes(bundle.plant)
    (d / "ScaraController.fmu").write_bytes(bundle.controller)
    _DIRS[key] = d
    return key, d


def master_for(bundle, scratch: Optional[str] = None) -> MasterProcess:
    """This worker process's running master for ``bundle`` (started on first use, or anew
    after one that died)."""
    key, d = _workdir(bundle, scratch)
    m = _MASTERS.get(key)
    if m is not None and m.proc.poll() is None:
        return m
    if m is not None:
        _MASTERS.pop(key, None)
        m.close()
    m = _MASTERS[key] = MasterProcess(d / bundle.master_name, d / "ScaraPlant.fmu",
                                      d / "ScaraController.fmu", d)
    return m


def drop(bundle) -> None:
    """Ends and forgets the master of ``bundle`` (after a batch that raised)."""
    key = (bundle.plant_key, bundle.controller_key, bundle.master_key)
    m = _MASTERS.pop(key, None)
    if m is not None:
        try:
            m.proc.kill()
        except OSError:
            pass
        m.close()


def release() -> int:
    """Ends every master of this process and removes their directories; returns how many
    directories were removed."""
    for m in list(_MASTERS.values()):
        m.close()
    _MASTERS.clear()
    dirs = list(_DIRS.values())
    _DIRS.clear()
    for d in dirs:
        shutil.rmtree(d, ignore_errors=True)
    return len(dirs)


def run_batch(bundle, batch, scenario: Scenario, scratch: Optional[str] = None) -> BatchResult:
    """Runs ``batch`` (``execute.Batch``: one mode, point indices and their swept values) on
    this worker's master; the batch's journal lines. A batch that raises ends the master
    (the next batch starts a new one)."""
    points = [int(p) for p in batch.points]
    cells = value_cells(batch.values.tolist())
    enc = Encoder(scenario, batch.names, batch.mode)
    data = "".join(enc.line(p, c) for p, c in zip(points, cells)).encode()
    master = master_for(bundle, scratch)
    try:
        raw = master.exchange(data, len(points))
        answers = [json.loads(a) for a in raw]
        for p, a in zip(points, answers):
            if a.get("id") != p:
                raise NativeError(f"answer {a.get('id')!r} to the request of point {p}: "
                                  "out of order")
        text, failed = journal_lines(points, batch.mode, cells, answers)
    except BaseException:
        drop(bundle)
        raise
    return BatchResult(text, len(points), failed)


__all__ = ["BATCH_STEPS", "BatchResult", "ENV", "Encoder", "MasterProcess", "NativeError",
           "find_master", "journal_lines", "probe", "release", "request_line", "run_batch",
           "run_lines", "value_cells"]
