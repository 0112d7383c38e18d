"""The metrics port on signals whose metrics follow by hand from the definitions
(scara-master/src/metrics.rs, module documentation)."""

import math

import pytest

from scara_sweep.metrics import Step, joint_metrics, metric_columns, metric_values

H = 0.01


def grid(t_end: float, h: float = H) -> list[float]:
    return [k * h for k in range(round(t_end / h) + 1)]


def test_ramp_and_hold():
    # theta rises linearly from 0 at t = 0.1 to 1 at t = 0.6, then holds: it covers 10 % at
    # 0.15 and 90 % at 0.55 (rise 0.4 s), enters the 2 % band at 0.59 (settling 0.49 s after
    # the step), never passes the target; the final error is 0.
    time = grid(1.0)
    theta = [min(max((t - 0.1) / 0.5, 0.0), 1.0) for t in time]
    m = joint_metrics(time, theta, [0.5, -2.0, 1.0], Step(0.1, 0.0, 1.0))
    assert m.rise_time == pytest.approx(0.4, abs=1e-12)
    assert m.settling_time == pytest.approx(0.49, abs=1e-12)
    assert m.overshoot_percent == 0.0
    assert m.max_deviation is None
    assert m.peak_torque == 2.0
    assert m.final_error == 0.0


def test_overshoot_and_settling_from_above():
    # A step of -2 rad (target below the initial value): the response reaches the target
    # linearly at t = 0.2, goes 25 % past it (theta = -2.5 at t = 0.3) and comes back
    # linearly to the target at t = 0.4. Normalised: v = 1 + 0.25 (t - 0.2) / 0.1 on
    # [0.2, 0.3]; it leaves the band 1.02 at t = 0.208 and last returns into it at 0.392.
    time = grid(1.0, 0.001)

    def norm(t: float) -> float:
        if t <= 0.2:
            return t / 0.2
        if t <= 0.3:
            return 1.0 + 0.25 * (t - 0.2) / 0.1
        if t <= 0.4:
            return 1.25 - 0.25 * (t - 0.3) / 0.1
        return 1.0

    theta = [-2.0 * norm(t) for t in time]
    m = joint_metrics(time, theta, [], Step(0.0, 0.0, -2.0))
    assert m.overshoot_percent == pytest.approx(25.0, abs=1e-9)
    assert m.settling_time == pytest.approx(0.392, abs=1e-9)
    assert m.rise_time == pytest.approx(0.16, abs=1e-9)  # 0.02 .. 0.18
    assert m.peak_torque == 0.0  # no torque samples


def test_overshoot_before_the_step_does_not_count():
    # A spike before t_step is ignored; after the step the response goes straight to the
    # target (10 % at t = 0.5 exactly: the crossing is the first sample at or after t_step).
    time = [0.0, 0.25, 0.5, 0.75, 1.0]
    theta = [0.0, 3.0, 1.0, 1.0, 1.0]
    m = joint_metrics(time, theta, [], Step(0.5, 0.0, 1.0))
    assert m.overshoot_percent == 0.0
    assert m.rise_time == 0.0
    # Only the sample at 0.25 is outside the band: back in at 0.5, interpolated from above.
    assert m.settling_time == pytest.approx(0.0)


def test_always_inside_the_band_settles_at_once():
    time = [0.0, 1.0, 2.0]
    m = joint_metrics(time, [1.0, 1.01, 0.99], [], Step(0.0, 0.0, 1.0))
    assert m.settling_time == 0.0
    assert m.overshoot_percent == pytest.approx(1.0)


def test_unsettled_and_not_risen():
    # Outside the band at the end: no settling time; never reaches 90 %: no rise time.
    time = [0.0, 1.0, 2.0]
    m = joint_metrics(time, [0.0, 0.05, 0.5], [], Step(0.0, 0.0, 1.0))
    assert m.settling_time is None
    assert m.rise_time is None
    assert m.final_error == -0.5


def test_joint_without_step():
    # target == initial: only max |theta - initial| (0.3 at t = 2), the step metrics are None.
    m = joint_metrics([0.0, 1.0, 2.0, 3.0], [0.5, 0.6, 0.2, 0.5], [0.1, -0.4],
                      Step(0.0, 0.5, 0.5))
    assert m.max_deviation == pytest.approx(0.3, abs=1e-15)
    assert (m.rise_time, m.settling_time, m.overshoot_percent) == (None, None, None)
    assert m.peak_torque == 0.4
    assert m.final_error == 0.0


def test_nan_torque_is_ignored_like_rust_max():
    # Rust's f64::max ignores a NaN operand: the peak of [NaN, -3, 2] is 3, not NaN.
    m = joint_metrics([0.0, 1.0], [0.0, 0.0], [math.nan, -3.0, 2.0], Step(0.0, 0.0, 0.0))
    assert m.peak_torque == 3.0


def test_columns_and_values():
    cols = metric_columns()
    assert cols[:6] == ["rise_time_1", "settling_time_1", "overshoot_1", "max_deviation_1",
                        "peak_torque_1", "final_error_1"]
    assert cols[6] == "rise_time_2" and len(cols) == 12
    m = joint_metrics([0.0, 1.0], [0.0, 0.0], [1.0], Step(0.0, 0.0, 0.0))
    v = metric_values([m, m])
    assert math.isnan(v["rise_time_1"]) and v["max_deviation_2"] == 0.0
    assert list(v) == cols
