"""Heading estimate from the yaw-rate gyro."""

from __future__ import annotations

import math

import pytest

from unicycle_model.heading import HeadingEstimator


def test_integrates_a_ramp_exactly():
    est = HeadingEstimator(0.1, heading=1.0)
    rates = [0.1 * k for k in range(11)]            # r(t) = t, t = 0..1 s
    for r in rates:
        psi = est.update(r)
    assert psi == pytest.approx(1.0 + 0.5, abs=1e-12)   # trapezoid is exact for a ramp


def test_drifts_with_gyro_bias():
    est = HeadingEstimator(1 / 18.2)
    for _ in range(183):                            # 10 s of a robot at rest, biased gyro
        est.update(0.002)
    assert est.heading == pytest.approx(0.002 * 182 / 18.2, rel=1e-9)


def test_non_finite_rate_is_skipped():
    est = HeadingEstimator(0.1)
    est.update(1.0)
    est.update(1.0)
    held = est.update(math.nan)
    assert held == pytest.approx(0.1)
    est.update(1.0)                                 # restart: no integration across the gap
    assert est.heading == pytest.approx(0.1)
    assert math.isfinite(est.update(1.0))


def test_bad_arguments():
    with pytest.raises(ValueError, match='period'):
        HeadingEstimator(0.0)
    with pytest.raises(ValueError, match='heading'):
        HeadingEstimator(0.1).reset(math.inf)
