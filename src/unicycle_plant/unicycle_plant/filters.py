"""Second-order Butterworth low-pass filters, exactly discretized, run on plain floats.

The robot low-pass filters every sensor line (anti-aliasing, 8 Hz) and both torque
command outputs (50 Hz) with second-order Butterworth filters (ch 2, "Experimental
setup").  The plant runs them at its integration sub-step ``h``:

* :func:`butterworth2` designs the continuous filter as :func:`scipy.signal.butter` does
  and returns it in the realization ``x = [y, dy/dt]`` (output = first state, so a filter
  is initialized or read without a change of coordinates);
* :class:`DiscreteFilter2` holds its exact discretization by
  :func:`scipy.signal.cont2discrete` (computed by :mod:`unicycle_model.discretize`,
  bit-identical, without importing ``scipy.signal``: start-up time): ``'zoh'`` is
  exact when the input is constant over the sub-step (the torque command, held over the
  whole 55 ms period); ``'foh'`` is exact when the input is linear over the sub-step, the
  natural hold for a continuous signal known at the sub-step instants (the sensor lines).

The per-step update works on Python floats with precomputed coefficients (a handful of
multiplications; no numpy call in the hot path).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from unicycle_model.discretize import butter2_analog, cont2discrete_foh, cont2discrete_zoh

__all__ = ['butterworth2', 'DiscreteFilter2']


def butterworth2(cutoff_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Continuous 2nd-order Butterworth low-pass, unity DC gain.

    :param cutoff_hz: -3 dB cut-off frequency [Hz], > 0.
    :returns: ``(A, B, C, D)`` with states ``[y, dy/dt]``: A 2x2 [1/s, 1/s^2], B 2x1, C 1x2,
        D 1x1 (zero).
    :raises ValueError: when ``cutoff_hz`` is not a positive finite number.
    """
    if not (math.isfinite(cutoff_hz) and cutoff_hz > 0.0):
        raise ValueError(f'cutoff_hz = {cutoff_hz!r} must be a positive frequency [Hz]')
    num, den = butter2_analog(2.0 * math.pi * cutoff_hz)   # = scipy.signal.butter(2, .., analog)
    den = np.asarray(den, dtype=float)
    num = np.atleast_1d(np.asarray(num, dtype=float))
    a1, a2 = den[1] / den[0], den[2] / den[0]
    b0 = num[-1] / den[0]
    a = np.array([[0.0, 1.0], [-a2, -a1]])
    b = np.array([[0.0], [b0]])
    c = np.array([[1.0, 0.0]])
    d = np.array([[0.0]])
    return a, b, c, d


class DiscreteFilter2:
    """Exact discretization of a 2-state, single-input, single-output linear filter.

    Discrete realization (as returned by :func:`scipy.signal.cont2discrete`)::

        xi[k+1] = Ad xi[k] + Bd u[k]        y[k] = Cd xi[k] + Dd u[k]

    For ``'zoh'`` the state ``xi`` is the continuous state ``x``; for ``'foh'`` it is
    ``xi = x - M u`` (scipy's FOH realization, ``M`` from the same block matrix
    exponential, :func:`scipy.linalg.expm`); :meth:`state_from` converts.

    :param system: continuous ``(A, B, C, D)``.
    :param dt: discretization step [s], > 0.
    :param method: ``'zoh'`` or ``'foh'``.
    """

    __slots__ = ('dt', 'method', 'a11', 'a12', 'a21', 'a22', 'b1', 'b2', 'c1', 'c2', 'd',
                 '_ss1', '_ss2', '_m1', '_m2')

    def __init__(self, system: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
                 dt: float, method: str) -> None:
        if method not in ('zoh', 'foh'):
            raise ValueError(f"method = {method!r}: expected 'zoh' or 'foh'")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'dt = {dt!r} must be a positive time step [s]')
        a_c, b_c, c_c, d_c = (np.asarray(m, dtype=float) for m in system)
        if method == 'zoh':      # = scipy.signal.cont2discrete(system, dt, method)[:4]
            ad, bd = cont2discrete_zoh(a_c, b_c, dt)
            cd, dd = c_c, d_c
        else:
            ad, bd, cd, dd, _ = cont2discrete_foh(a_c, b_c, c_c, d_c, dt)
        ad, bd, cd, dd = (np.asarray(m, dtype=float) for m in (ad, bd, cd, dd))
        if ad.shape != (2, 2) or bd.shape != (2, 1):
            raise ValueError('DiscreteFilter2 needs a 2-state single-input system')
        self.dt = float(dt)
        self.method = method
        self.a11, self.a12 = float(ad[0, 0]), float(ad[0, 1])
        self.a21, self.a22 = float(ad[1, 0]), float(ad[1, 1])
        self.b1, self.b2 = float(bd[0, 0]), float(bd[1, 0])
        self.c1, self.c2 = float(cd[0, 0]), float(cd[0, 1])
        self.d = float(dd[0, 0])
        ss = np.linalg.solve(np.eye(2) - ad, bd)   # xi at rest under a unit constant input
        self._ss1, self._ss2 = float(ss[0, 0]), float(ss[1, 0])
        if method == 'foh':
            # scipy's FOH: em = [[A dt, B dt, 0], [0, 0, I], [0, 0, 0]], M = expm(em)[:n, n+m:]
            a, b = np.asarray(system[0], dtype=float), np.asarray(system[1], dtype=float)
            em = np.zeros((4, 4))
            em[:2, :2] = a * dt
            em[:2, 2:3] = b * dt
            em[2, 3] = 1.0
            m = expm(em)[:2, 3]
            self._m1, self._m2 = float(m[0]), float(m[1])
        else:
            self._m1 = self._m2 = 0.0

    def step(self, x1: float, x2: float, u: float) -> tuple[float, float]:
        """State after one step from ``(x1, x2)`` with input sample ``u``."""
        return (self.a11 * x1 + self.a12 * x2 + self.b1 * u,
                self.a21 * x1 + self.a22 * x2 + self.b2 * u)

    def output(self, x1: float, x2: float, u: float) -> float:
        """Filter output for state ``(x1, x2)`` and current input sample ``u``."""
        return self.c1 * x1 + self.c2 * x2 + self.d * u

    def state_from(self, x1: float, x2: float, u: float) -> tuple[float, float]:
        """Discrete state for continuous state ``(x1, x2)`` with current input ``u``."""
        return x1 - self._m1 * u, x2 - self._m2 * u

    def steady_state(self, u: float) -> tuple[float, float]:
        """State at rest under the constant input ``u`` (the output then equals ``u``)."""
        return self._ss1 * u, self._ss2 * u
