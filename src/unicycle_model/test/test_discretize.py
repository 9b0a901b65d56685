"""``unicycle_model.discretize`` equals ``scipy.signal`` bit for bit (the lockstep runs
stay bit-identical without importing ``scipy.signal`` in the nodes: start-up time)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from unicycle_model.discretize import butter2_analog, cont2discrete_foh, cont2discrete_zoh


def _systems(n_cases: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n_cases):
        n, m, p = int(rng.integers(1, 6)), int(rng.integers(1, 3)), int(rng.integers(1, 3))
        a = rng.normal(size=(n, n)) * rng.uniform(0.1, 50.0)
        yield (a, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m)),
               float(rng.uniform(1e-4, 0.1)))


def test_zoh_equals_scipy_cont2discrete_bit_for_bit():
    for a, b, c, d, dt in _systems(300, 1):
        ad, bd, *_ = signal.cont2discrete((a, b, c, d), dt, method='zoh')
        mad, mbd = cont2discrete_zoh(a, b, dt)
        assert np.array_equal(ad, mad) and np.array_equal(bd, mbd)


def test_foh_equals_scipy_cont2discrete_bit_for_bit():
    for a, b, c, d, dt in _systems(300, 2):
        ref = signal.cont2discrete((a, b, c, d), dt, method='foh')
        got = cont2discrete_foh(a, b, c, d, dt)
        for r, g in zip(ref[:4], got[:4]):
            assert np.array_equal(r, g)


@pytest.mark.parametrize('cutoff_hz', [8.0, 50.0, 0.1, 1e3])
def test_butter2_equals_scipy_butter_at_the_robot_filters(cutoff_hz):
    """8 Hz anti-aliasing and 50 Hz torque filters (ch 2, experimental set-up)."""
    wc = 2.0 * math.pi * cutoff_hz
    num, den = signal.butter(2, wc, btype='low', analog=True)
    mnum, mden = butter2_analog(wc)
    assert np.array_equal(np.atleast_1d(num), mnum) and np.array_equal(den, mden)
    assert mden.dtype == np.float64


def test_butter2_equals_scipy_butter_over_a_wide_range():
    for wc in np.exp(np.random.default_rng(3).uniform(-3.0, 9.0, 500)):
        num, den = signal.butter(2, float(wc), btype='low', analog=True)
        mnum, mden = butter2_analog(float(wc))
        assert np.array_equal(np.atleast_1d(num), mnum) and np.array_equal(den, mden)


def test_butter2_is_the_butterworth_polynomial():
    """``s^2 + sqrt(2) wc s + wc^2`` (within rounding): an independent check of the form."""
    wc = 2.0 * math.pi * 8.0
    num, den = butter2_analog(wc)
    assert den[0] == 1.0
    assert den[1] == pytest.approx(math.sqrt(2.0) * wc, rel=1e-14)
    assert den[2] == pytest.approx(wc * wc, rel=1e-14)
    assert num[0] == pytest.approx(wc * wc, rel=1e-14)
