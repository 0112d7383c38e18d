"""Parameter sweeps of the coupled ScaraPlant + ScaraController FMUs (FMI 2.0 Co-Simulation)
on Dask, through the Rust master (the default) or FMPy: ``python -m scara_sweep``
(``scara_sweep.cli``).

Modules: ``spec`` (what is swept, the deterministic expansion into points), ``metrics`` (the
step-response metrics, a bit-exact port of scara-master/src/metrics.rs), ``system`` (the
coupled systems, read from the shipped ``.ssp`` archives), ``fmpy_master`` (the project's
FMPy co-simulation master, which integration-tests/python uses too), ``simulate`` (one
coupled run through FMPy, the FMPy engine's worker side), ``native`` (the native engine:
batches of points through ``scara-master batch``), ``execute`` (the Dask client side and
the journal), ``studies`` (the named studies: ``--monte-carlo``), ``cli`` (the command
line), ``bench`` (the engines' throughput); ``report`` (summary and figures) is optional.
"""

from .execute import SweepError, SweepResult, run_sweep
from .metrics import JointMetrics, Step, joint_metrics
from .simulate import Rig, Series, run_point, run_series
from .spec import ParameterTable, Scenario, SpecError, SweepSpec, Task

__version__ = "0.1.0"

__all__ = ["JointMetrics", "ParameterTable", "Rig", "Scenario", "Series", "SpecError",
           "Step", "SweepError", "SweepResult", "SweepSpec", "Task", "joint_metrics",
           "run_point", "run_series", "run_sweep"]
