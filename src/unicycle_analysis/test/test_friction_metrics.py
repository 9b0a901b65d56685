"""Friction-compensator metrics (fig 3.10-3.18) on hand-computable signals."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from unicycle_analysis.friction_metrics import (
    estimate_stats,
    fit_inverse_speed,
    friction_metrics,
    limit_cycle_amplitude,
    recovery_time,
    sign_changes_per_second,
)

from synthetic_runs import PERIOD, make_run


def test_limit_cycle_amplitude_of_a_sinusoid_and_of_rest():
    t = np.arange(0.0, 40.0, PERIOD)
    amp = 0.35                                        # rad/s, the baseline's +-20 deg/s
    x = amp * np.sin(2 * np.pi * 0.7 * t)
    assert limit_cycle_amplitude(x) == pytest.approx(amp * math.sin(0.45 * math.pi), rel=0.02)
    assert limit_cycle_amplitude(np.zeros_like(t)) == 0.0
    # one large outlier (a push) does not count; max - min would give 5
    spike = x.copy()
    spike[100] = 5.0
    assert limit_cycle_amplitude(spike) == pytest.approx(limit_cycle_amplitude(x), rel=0.02)
    # the mask selects the oscillating half only
    half = np.where(t < 20.0, 0.0, x)
    assert limit_cycle_amplitude(half, t >= 20.0) == pytest.approx(0.988 * amp, rel=0.02)
    assert math.isnan(limit_cycle_amplitude(np.array([np.nan])))


def test_chatter_counts_sign_changes_per_second():
    n = 182                                            # 10 s at 18.2 Hz
    alternating = np.array([0.05 if k % 2 else -0.05 for k in range(n)])
    assert sign_changes_per_second(alternating, PERIOD) == pytest.approx((n - 1) / (n * PERIOD))
    # every sample flips: ~18 changes per second, the eq 2.14 chatter at the sample rate
    assert sign_changes_per_second(alternating, PERIOD) == pytest.approx(18.1, abs=0.1)
    assert sign_changes_per_second(np.full(n, 0.3), PERIOD) == 0.0
    # zeros (and values in the dead band) carry no sign: + 0 + 0 - is one change
    assert sign_changes_per_second(np.array([1.0, 0.0, 1.0, 1e-9, -1.0]), 1.0, 1e-6) \
        == pytest.approx(1 / 5)
    # a slow square wave, 1 Hz: 2 changes per second
    t = np.arange(0.0, 10.0, 0.01)
    sq = np.sign(np.sin(2 * np.pi * 1.0 * t + 0.1))
    assert sign_changes_per_second(sq, 0.01) == pytest.approx(1.9, abs=0.11)
    with pytest.raises(ValueError, match='period'):
        sign_changes_per_second(sq, 0.0)


def test_recovery_time_of_a_decaying_push():
    t = np.arange(0.0, 30.0, PERIOD)
    tau, push = 1.5, 10.0
    roll = np.where(t >= push, 0.05 * np.exp(-(t - push) / tau), 0.001)
    band = 0.005
    expected = tau * math.log(0.05 / band)            # 3.45 s
    got = recovery_time(t, roll, push, band, hold=1.0)
    assert got == pytest.approx(expected, abs=PERIOD)
    # never recovers: a sustained oscillation larger than the band
    osc = np.where(t >= push, 0.02 * np.sin(3 * t), 0.0)
    assert recovery_time(t, osc, push, band) == math.inf
    # a brief dip into the band is not a recovery (hold)
    dip = np.where(t >= push, 0.02, 0.0)
    dip[(t > 12.0) & (t < 12.3)] = 0.0
    assert recovery_time(t, dip, push, band, hold=1.0) == math.inf
    with pytest.raises(ValueError, match='band'):
        recovery_time(t, roll, push, 0.0)


def test_estimate_stats_over_a_window():
    t = np.arange(0.0, 20.0, PERIOD)
    est = np.where(t < 5.0, 0.0, 1.375) + np.where(t > 15.0, np.nan, 0.0)
    s = estimate_stats(t, est, start=5.0)
    assert s.mean == pytest.approx(1.375) and s.std == pytest.approx(0.0, abs=1e-12)
    assert s.final == pytest.approx(1.375) and s.minimum == s.maximum
    assert s.samples == int(np.count_nonzero((t >= 5.0) & (t <= 15.0)))
    assert estimate_stats(t, est, start=100.0).samples == 0


def test_inverse_speed_fit_recovers_the_thesis_law():
    w = np.array([1.0, 1.5, 2.0, 3.0, 4.0, 5.5])
    fit = fit_inverse_speed(w, 5.5 / w)               # eq 3.124
    assert fit.c == pytest.approx(5.5) and fit.rms_residual == pytest.approx(0.0, abs=1e-12)
    # the plant's lumped law 4.3/Omega + 0.35 (config/robot.yaml) fits to c near 5.5 too
    lumped = fit_inverse_speed(w, 4.3 / w + 0.35)
    assert 4.3 < lumped.c < 5.5 and lumped.relative_rms > 0.05
    with pytest.raises(ValueError, match='0 rad/s'):
        fit_inverse_speed([0.0, 1.0], [1.0, 1.0])


def test_friction_metrics_of_a_synthetic_run():
    run = make_run(roll=lambda t: 0.01 * math.sin(2 * math.pi * 0.5 * t))
    n = run.steps
    yaw = 0.2 * np.sin(2 * np.pi * 0.8 * run.t)
    cmd = np.array([0.05 if k % 2 else -0.05 for k in range(n)])
    run = dataclasses.replace(run, truth={**run.truth, 'yaw_rate': yaw},
                              turntable_torque_cmd=cmd)
    fm = friction_metrics(run, settling_time=6.0)
    assert not fm.fell and fm.fall_time is None
    assert fm.rms_roll == pytest.approx(0.01 / math.sqrt(2), rel=5e-3)
    assert fm.limit_cycle == pytest.approx(0.2 * 0.988, rel=0.03)
    assert fm.chatter == pytest.approx(18.1, abs=0.1)
    assert fm.heading_error_max == pytest.approx(0.0)
