"""Metrics on hand-computable signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_analysis.metrics import (
    compute_metrics,
    setpoint_change_intervals,
    settled_mask,
    wrap_angle,
)
from unicycle_bag.run_series import RunSeries, hold_on
from unicycle_model.signals import Setpoint, TruthState

from synthetic_runs import PERIOD, make_run


def test_sinusoid_roll_max_and_rms():
    amp = 0.03
    # 40 s = 20 whole periods of 0.5 Hz: RMS of a sinusoid is amp / sqrt(2)
    run = make_run(roll=lambda t: amp * math.sin(2 * math.pi * 0.5 * t))
    m = compute_metrics(run)
    assert m.steps == 728
    assert m.duration == pytest.approx(728 * PERIOD) and m.duration == pytest.approx(40.0)
    assert m.rms_roll == pytest.approx(amp / math.sqrt(2), rel=2e-3)
    assert m.max_abs_roll == pytest.approx(amp, rel=2e-3)
    assert not m.fell and m.fall_time is None


def test_tracking_error_only_after_settling():
    step_at, settle = 10.0, 6.0

    def sp(t):
        return Setpoint(4.5 if t >= step_at else 3.3, 0.0)

    # true speed lags the step by 3 s (error 1.2), then has a constant 0.1 offset
    def ws(t):
        return 3.4 if t < step_at else (3.3 if t < step_at + 3.0 else 4.6)

    run = make_run(wheel_speed=ws, setpoint=sp)
    m = compute_metrics(run, settle, [(0.0, settle), (step_at, step_at + settle)])
    assert m.wheel_speed_error_max == pytest.approx(0.1)
    assert m.wheel_speed_error_rms == pytest.approx(0.1)
    judged = np.count_nonzero((run.t >= settle)
                              & ~((run.t >= step_at) & (run.t < step_at + settle)))
    assert m.settled_steps == judged
    # without settling the lag is seen
    m0 = compute_metrics(run, 0.0, [])
    assert compute_metrics(run, settle).wheel_speed_error_max == pytest.approx(0.1)  # found
    assert m0.wheel_speed_error_max == pytest.approx(1.2)


def test_change_intervals_found_in_the_recorded_setpoint():
    def sp(t):
        if t < 20:
            ws = 3.3
        elif t < 25:
            ws = 3.3 + 0.2 * (t - 20)               # ramp to 4.3 over 20-25 s
        elif t < 30:
            ws = 4.3
        else:
            ws = 3.0                                # step at 30 s
        return Setpoint(ws, math.radians(20) if t >= 5 else 0.0)

    run = make_run(setpoint=sp)
    changes = setpoint_change_intervals(run)
    assert len(changes) == 3
    (a0, b0), (a1, b1), (a2, b2) = changes
    assert a0 == b0 and a0 == pytest.approx(5.0, abs=PERIOD)          # heading step
    assert a1 == pytest.approx(20.0, abs=PERIOD) and b1 == pytest.approx(25.0, abs=PERIOD)
    assert a2 == b2 and a2 == pytest.approx(30.0, abs=PERIOD)          # speed step


def test_heading_error_is_wrapped():
    run = make_run(heading=lambda t: math.pi - 0.01,
                   setpoint=lambda t: Setpoint(3.3, -math.pi + 0.01))
    m = compute_metrics(run)
    assert m.heading_error_max == pytest.approx(0.02, abs=1e-9)
    assert np.allclose(wrap_angle(np.array([3 * math.pi, -3 * math.pi + 0.1])),
                       [-math.pi, -math.pi + 0.1])


def test_saturation_and_fall_times():
    run = make_run(wheel_saturated=lambda t: 5.0 <= t < 6.0,
                   turntable_saturated=lambda t: t < 2.0,
                   fallen=lambda t: t >= 30.0,
                   adc_wheel_saturated=lambda t: 10.0 <= t < 11.0,
                   adc_turntable_saturated=lambda t: 10.5 <= t < 12.0)
    m = compute_metrics(run)
    n_w = np.count_nonzero((run.t >= 5.0) & (run.t < 6.0))
    assert m.wheel_saturation_time == pytest.approx(n_w * PERIOD)
    assert m.wheel_saturation_time == pytest.approx(1.0, abs=PERIOD)
    assert m.turntable_saturation_time == pytest.approx(2.0, abs=PERIOD)
    assert m.fell and m.fall_time == pytest.approx(30.0, abs=PERIOD)
    assert m.adc_saturation_time == pytest.approx(2.0, abs=PERIOD)   # union of the channels


def test_no_settled_samples_gives_nan():
    run = make_run(n=50)
    m = compute_metrics(run, settling_time=10.0)
    assert m.settled_steps == 0 and math.isnan(m.wheel_speed_error_max)


def test_settled_mask_and_hold():
    t = np.arange(10.0)
    assert settled_mask(t, [(0, 2), (5, 7)]).tolist() == [False, False, True, True, True,
                                                         False, False, True, True, True]
    held = hold_on(np.array([0.5, 1.0, 1.5, 3.0]), np.array([1.0, 2.0]), np.array([10.0, 20.0]))
    assert np.isnan(held[0]) and held[1:].tolist() == [10.0, 10.0, 20.0]


def test_from_samples_checks_lengths():
    with pytest.raises(ValueError, match='setpoints'):
        RunSeries.from_samples([0.0, 0.1], [TruthState(), TruthState()], [Setpoint(3.3, 0.0)],
                               [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError):
        compute_metrics(make_run(n=5), settling_time=-1.0)


def test_nan_and_infinite_setpoints_give_no_numpy_warning():
    """``analyze`` printed a numpy RuntimeWarning on a bag with NaN/inf setpoints (refused
    by the controllers, but recorded as received)."""
    import dataclasses
    import warnings
    run = make_run(n=100)
    heading = np.array(run.setpoint_heading, dtype=float)
    speed = np.array(run.setpoint_wheel_speed, dtype=float)
    heading[10], heading[20], speed[30] = np.nan, np.inf, -np.inf
    bad = dataclasses.replace(run, setpoint_heading=heading, setpoint_wheel_speed=speed)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        m = compute_metrics(bad, settling_time=0.5)
        wrapped = wrap_angle(np.array([np.nan, np.inf, -np.inf, 4.0]))
    assert np.isnan(wrapped[:3]).all() and wrapped[3] == pytest.approx(4.0 - 2 * np.pi)
    assert m.settled_steps < 100 and math.isfinite(m.heading_error_max)
