"""Exact discretization of continuous LTI systems, without importing ``scipy.signal``.

``import scipy.signal`` costs 0.7-2 s of a node's start-up (it pulls in ``scipy.stats``,
``scipy.interpolate``, ``scipy.optimize``, ...) although the nodes use
three of its functions at start-up only.  This module gives the same results, bit for
bit, with :func:`scipy.linalg.expm` alone (the same arithmetic, in the same order, as
scipy 1.17's ``scipy.signal.cont2discrete`` and ``scipy.signal.butter``;
``test_discretize.py`` compares every function against scipy's exactly, so a scipy
upgrade that changes scipy's arithmetic fails there, not silently in a bag):

* :func:`cont2discrete_zoh` -- zero-order hold: input constant over the step;
* :func:`cont2discrete_foh` -- first-order hold (triangle): input linear over the step;
* :func:`butter2_analog` -- the analog 2nd-order Butterworth low-pass as a transfer
  function (``scipy.signal.butter(2, wc, analog=True)``).

Matrices are float arrays; ``dt`` is the step [s], ``wc`` a cut-off [rad/s].
"""

from __future__ import annotations

import numpy as np

__all__ = ['cont2discrete_zoh', 'cont2discrete_foh', 'butter2_analog']


def _expm(m: np.ndarray) -> np.ndarray:
    # scipy.linalg only (~0.2 s of import), never scipy.signal
    from scipy.linalg import expm

    return np.asarray(expm(m))


def cont2discrete_zoh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretization ``x[k+1] = Ad x[k] + Bd u[k]``.

    ``[[Ad, Bd], [0, I]] = expm(dt [[A, B], [0, 0]])`` (scipy's ``method='zoh'``; C and D
    are unchanged by it).

    :param a: n x n state matrix [1/s].
    :param b: n x m input matrix.
    :param dt: step [s], > 0.
    :returns: ``(Ad, Bd)``, n x n and n x m.
    """
    a, b = np.asarray(a), np.asarray(b)
    em_upper = np.hstack((a, b))
    em_lower = np.hstack((np.zeros((b.shape[1], a.shape[0])),
                          np.zeros((b.shape[1], b.shape[1]))))
    em = np.vstack((em_upper, em_lower))
    ms = _expm(dt * em)
    ms = ms[:a.shape[0], :]
    return ms[:, 0:a.shape[1]], ms[:, a.shape[1]:]


def cont2discrete_foh(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray,
                      dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          np.ndarray]:
    """First-order-hold discretization (scipy's ``method='foh'`` realization).

    ``M = expm([[A dt, B dt, 0], [0, 0, I], [0, 0, 0]])``; with its upper blocks
    ``M11, M12, M13``: ``Ad = M11``, ``Bd = M12 - M13 + M11 M13``, ``Cd = C``,
    ``Dd = D + C M13``; the discrete state is ``xi = x - M13 u``.

    :param a: n x n state matrix [1/s].
    :param b: n x m input matrix.
    :param c: p x n output matrix.
    :param d: p x m feed-through.
    :param dt: step [s], > 0.
    :returns: ``(Ad, Bd, Cd, Dd, M13)``.
    """
    a, b, c, d = (np.asarray(x) for x in (a, b, c, d))
    n, m = a.shape[0], b.shape[1]
    ab = np.block([a, b]) * dt
    em_upper = np.zeros((n + m, n + 2 * m), dtype=np.result_type(ab, 1.0))
    em_upper[:n, :n + m] = ab                   # scipy.linalg.block_diag(ab, eye(m))
    em_upper[n:, n + m:] = np.eye(m)
    em_lower = np.zeros((m, n + 2 * m))
    em = np.block([[em_upper], [em_lower]])
    ms = _expm(em)
    ms11 = ms[:n, 0:n]
    ms12 = ms[:n, n:n + m]
    ms13 = ms[:n, n + m:]
    return ms11, ms12 - ms13 + ms11 @ ms13, c, d + c @ ms13, ms13


def butter2_analog(wc: float) -> tuple[np.ndarray, np.ndarray]:
    """Analog 2nd-order Butterworth low-pass ``wc^2 / (s^2 + sqrt(2) wc s + wc^2)``.

    Computed as scipy does (prototype poles ``-exp(j pi m / 4)``, ``m = -1, 1``, scaled
    by ``wc``; gain ``wc^2``; denominator by convolution), so that the coefficients equal
    ``scipy.signal.butter(2, wc, analog=True)``'s bit for bit.

    :param wc: cut-off [rad/s], > 0.
    :returns: ``(num, den)``, highest power first: ``num`` (1,), ``den`` (3,).
    """
    wo = float(wc)
    m = np.arange(-1, 2, 2, dtype=np.float64)
    p = wo * -np.exp(1j * np.pi * m / 4)
    k = np.asarray(1.0 * wo ** 2, dtype=np.float64)
    a = np.ones((1,), dtype=p.dtype)
    one = np.ones_like(p[0])
    for zero in p:
        a = np.convolve(a, np.stack((one, -zero)), mode='full')
    if np.all(np.sort(np.imag(p)) == np.sort(np.imag(np.conj(p)))):
        a = np.array(np.real(a), copy=True)
    num = np.atleast_1d(np.multiply(np.atleast_1d(k), np.asarray(1.0)))
    return num, a
