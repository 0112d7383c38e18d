"""Wall time per coupled step of the industrial engines on the SCARA loop (`engines.py`).

The shipped `target/ssp/ScaraRobot.ssp` with nothing set (IMC, the controller detecting the
master's algorithm), Jacobi at h = 1 ms over 1 s in each engine, and the FMU2Slave Jacobi loop
for comparison:

- ``libcosim``: `CosimExecution.step(1000)` with the time-series observer on;
- ``ecos``: `EcosSimulation.step(1000)` without a Python listener (``ecos_recording``: with
  the listener that reads the four values per step);
- ``fmpy_ssp``: the whole `simulate_ssp` call (extraction and instantiation included);
- ``fmucontainer``, ``fmucontainer_sequential``: an FMU Manipulation Toolbox container of the
  two FMUs (parallel; sequential, plant first), the whole FMPy `simulate_fmu` call (its
  extraction and instantiation included; the container is built once, before);
- ``python_jacobi``: `engines.run_python_jacobi`'s loop.

Prints and (with ``--out FILE``) appends ``key<TAB>ns per step`` lines, the median over runs,
like bench_fmpy.py. Wall-clock timings; not a test.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import engines  # noqa: E402
from bench_fmpy import emit  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="1-s runs per engine (median)")
    ap.add_argument("--out", type=Path, help="append key<TAB>ns-per-step lines here")
    args = ap.parse_args()
    ssp = engines.ssp_archive()
    import ecospy
    import fmpy
    import libcosimpy.__about__ as cosim_about

    import importlib.metadata

    with tempfile.TemporaryDirectory(prefix="scara-bench-containers-") as tmp:
        containers = {}
        for sequential in (False, True):
            directory = Path(tmp) / ("sequential" if sequential else "parallel")
            directory.mkdir()
            containers[sequential] = engines.build_fmucontainer(directory, "scara",
                                                                sequential=sequential)
        runs = {
            "libcosim": lambda: engines.run_libcosim(ssp),
            "ecos": lambda: engines.run_ecos(ssp, record=False),
            "ecos_recording": lambda: engines.run_ecos(ssp),
            "fmpy_ssp": lambda: engines.run_fmpy_ssp(ssp),
            "fmucontainer": lambda: engines.run_fmucontainer(containers[False]),
            "fmucontainer_sequential": lambda: engines.run_fmucontainer(containers[True]),
            "python_jacobi": lambda: engines.run_python_jacobi(),
        }
        lines = [f"libcosimpy_version\t{getattr(cosim_about, '__version__', '?')}",
                 f"ecos_version\t{ecospy.EcosLib().version()}",
                 f"fmpy_version\t{fmpy.__version__}",
                 "fmu_manipulation_toolbox_version\t"
                 f"{importlib.metadata.version('fmu-manipulation-toolbox')}"]
        for key, run in runs.items():
            run()  # warm-up (imports, extraction, caches)
            ns = statistics.median(run().ns_per_step for _ in range(args.runs))
            lines.append(f"{key}\t{ns:.0f}")
    emit(lines, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
