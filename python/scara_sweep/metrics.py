"""Step-response metrics of one joint: a port of ``scara-master/src/metrics.rs``.

The port performs the same floating-point operations in the same order as the Rust
``joint_metrics`` (Python floats are IEEE-754 binary64, like Rust's ``f64``), so both give
equal results bit for bit. In particular ``_fmax`` reproduces Rust's ``f64::max``, which
ignores a NaN operand (Python's ``max`` does not).

Definitions (for a step of the reference from ``initial`` to ``target`` at ``t_step``):

- rise time [s]: from the first time the response covers 10 % of the step to the first time
  it covers 90 % (crossings linearly interpolated between samples);
- settling time [s] (2 %): from ``t_step`` until the response last leaves the band
  ``|theta - target| <= 2 % |target - initial|`` (interpolated); ``None`` if it is outside the
  band at the end of the record;
- overshoot [%]: the largest excursion past the target after ``t_step``, in % of the step;
- max deviation [rad]: for a joint whose reference does not move (``target == initial``),
  the largest ``|theta - initial|`` over the record;
- peak torque [N·m]: the largest ``|tau|``;
- final error [rad]: ``theta(end) - target``.

Step-related metrics are ``None`` for a joint without a step, and the max deviation is
``None`` for a joint with one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence


@dataclass(frozen=True)
class Step:
    """The reference step of one joint: at ``t_step`` [s] from ``initial`` to ``target`` [rad]."""

    t_step: float
    initial: float
    target: float


@dataclass(frozen=True)
class JointMetrics:
    """The metrics of one joint's response (see the module docstring for units)."""

    rise_time: Optional[float]
    settling_time: Optional[float]
    overshoot_percent: Optional[float]
    max_deviation: Optional[float]
    peak_torque: float
    final_error: float


def _fmax(m: float, v: float) -> float:
    """Rust's ``f64::max``: the larger of the two, the other one if either is NaN."""
    if m != m:
        return v
    if v != v:
        return m
    return v if v > m else m


def _first_crossing(time: Sequence[float], value: Sequence[float], t_from: float,
                    level: float) -> Optional[float]:
    """The first time at or after ``t_from`` where ``value >= level``, linearly interpolated
    between the sample before and the first sample where it holds (``first_crossing`` with
    ``rising = true``, the only form ``joint_metrics`` uses)."""
    start = next((k for k, t in enumerate(time) if t >= t_from), None)
    if start is None:
        return None
    for k in range(start, len(time)):
        if value[k] >= level:
            if k == start:
                return time[k]
            t0, t1, v0, v1 = time[k - 1], time[k], value[k - 1], value[k]
            return t0 + (level - v0) / (v1 - v0) * (t1 - t0)
    return None


def joint_metrics(time: Sequence[float], theta: Sequence[float], tau: Sequence[float],
                  step: Step) -> JointMetrics:
    """The metrics of the response ``theta`` [rad] sampled at ``time`` [s] (strictly
    increasing, same length) to ``step``, with the torques ``tau`` [N·m] of the same joint."""
    time = [float(t) for t in time]
    theta = [float(v) for v in theta]
    peak_torque = 0.0
    for v in tau:
        peak_torque = _fmax(peak_torque, abs(float(v)))
    last = theta[-1] if theta else math.nan
    final_error = last - step.target
    span = step.target - step.initial
    if span == 0.0:
        max_deviation = 0.0
        for v in theta:
            max_deviation = _fmax(max_deviation, abs(v - step.initial))
        return JointMetrics(None, None, None, max_deviation, peak_torque, final_error)
    # Normalised response: 0 at the initial value, 1 at the target.
    norm = [(v - step.initial) / span for v in theta]
    t10 = _first_crossing(time, norm, step.t_step, 0.1)
    t90 = _first_crossing(time, norm, step.t_step, 0.9)
    rise_time = t90 - t10 if t10 is not None and t90 is not None else None
    overshoot = 0.0
    for v, t in zip(norm, time):
        if t >= step.t_step:
            overshoot = _fmax(overshoot, v - 1.0)
    last_outside = None
    for k in range(len(norm) - 1, -1, -1):
        if abs(norm[k] - 1.0) > 0.02:
            last_outside = k
            break
    if last_outside is None:
        settling_time: Optional[float] = 0.0
    elif last_outside + 1 == len(norm):
        settling_time = None
    else:
        k = last_outside
        # Interpolate where |v - 1| returns to 0.02 between samples k and k + 1.
        t0, t1, v0, v1 = time[k], time[k + 1], norm[k], norm[k + 1]
        edge = 1.02 if v0 > 1.0 else 0.98
        t = t0 + (edge - v0) / (v1 - v0) * (t1 - t0)
        settling_time = _fmax(t - step.t_step, 0.0)
    return JointMetrics(rise_time, settling_time, 100.0 * overshoot, None, peak_torque,
                        final_error)


#: The metric columns of a sweep row for joint ``j``, in order, with the ``JointMetrics``
#: attribute each one comes from.
METRIC_FIELDS = (
    ("rise_time", "rise_time"),
    ("settling_time", "settling_time"),
    ("overshoot", "overshoot_percent"),
    ("max_deviation", "max_deviation"),
    ("peak_torque", "peak_torque"),
    ("final_error", "final_error"),
)


def metric_columns() -> list[str]:
    """The metric column names of a sweep row: ``rise_time_1 … final_error_1``, then joint 2."""
    return [f"{col}_{j}" for j in (1, 2) for col, _ in METRIC_FIELDS]


def metric_values(metrics: Sequence[JointMetrics]) -> dict[str, float]:
    """The metric columns of both joints, ``None`` as NaN."""
    out: dict[str, float] = {}
    for j, m in enumerate(metrics, start=1):
        for col, attr in METRIC_FIELDS:
            v = getattr(m, attr)
            out[f"{col}_{j}"] = math.nan if v is None else float(v)
    return out
