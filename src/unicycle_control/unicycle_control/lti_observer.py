"""z-space Kalman filter of the LTI'd LQG controller (eq 4.135-4.144, fig 4.6).

Measurements ``y = [phi, Omega*psidot]`` (eq 4.135); in z-space ``y = C_z z`` with
``C_z = [[1, 0, 0], [-k1g/k2, 0, m11/k2]]``, independent of Omega (eq 4.137).  The z-space
plant is the LTI chain ``zdot = A_z z + B_z (nu + w)``, ``y = C_z z + v`` (eq 4.138).

* :func:`continuous_kalman`: the thesis's design, ``E(ww') = 1``, ``E(vv') = diag(1e-4,
  1e-3)`` (eq 4.139) -> ``H`` (eq 4.140), and the eq 4.141-4.142 eigenvalues.
* :class:`ZSpaceObserver`: what runs in the controller at 18.2 Hz.  The continuous
  filter's fast pole (-139 rad/s alone, -146 rad/s in eq 4.142) is beyond the 18.2 Hz
  Nyquist rate (57 rad/s), so a forward-Euler copy of eq 4.141 would be unstable; we use
  the discrete steady-state Kalman filter of the exactly discretized (ZOH) z-chain with the
  same noise intensities (``Q_d = int e^{A t} B W B' e^{A' t} dt``, ``R_d = V/T``),
  in predictor-corrector form.  Its equivalent continuous eigenvalues are reported by the
  design command.  The estimate is mapped back by ``x_hat = Phi^-1(Omega) z_hat``
  (eq 4.143).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import expm, solve_continuous_are, solve_discrete_are

from .feedback_lti import A_Z, B_Z, LateralLTIModel

__all__ = ['KalmanDesign', 'continuous_kalman', 'discrete_kalman', 'ZSpaceObserver']


@dataclass(frozen=True)
class KalmanDesign:
    """A Kalman filter in z-space.

    :param gain: ``H`` (3x2); continuous: ``zhatdot = A_z zhat + B_z nu + H (y - C_z zhat)``;
        discrete: measurement update ``zhat += H (y - C_z zhat)``
    :param c_z: ``C_z`` (2x3)
    :param error_eigenvalues: eigenvalues of the estimation error dynamics, continuous
        equivalents [rad/s]
    :param period: 0 for the continuous design, else the sample period [s]
    :param a_d: discrete ``A`` (identity-free ZOH of A_z) or A_z for the continuous design
    :param b_d: discrete ``B`` or B_z
    """

    gain: np.ndarray
    c_z: np.ndarray
    error_eigenvalues: np.ndarray
    period: float
    a_d: np.ndarray
    b_d: np.ndarray


def _check_cov(process: float, meas: ArrayLike) -> np.ndarray:
    v = np.asarray(meas, dtype=float).reshape(2)
    if not (np.isfinite(process) and process > 0 and np.all(np.isfinite(v)) and np.all(v > 0)):
        raise ValueError(f'noise intensities must be positive: E(ww\') = {process!r}, '
                         f'E(vv\') = diag{tuple(v)!r}')
    return np.diag(v)


def continuous_kalman(model: LateralLTIModel, process: float = 1.0,
                      meas: ArrayLike = (1e-4, 1e-3)) -> KalmanDesign:
    """The thesis's continuous z-space filter (eq 4.138-4.140).

    :param process: ``E(ww')`` on the input channel ``B_z`` (eq 4.139: 1)
    :param meas: ``diag E(vv')`` for ``[phi, Omega*psidot]`` (eq 4.139: 1e-4, 1e-3)
    """
    v = _check_cov(process, meas)
    c = model.output_matrix_z()
    w = process * (B_Z @ B_Z.T)
    p = solve_continuous_are(A_Z.T, c.T, w, v)
    h = p @ c.T @ np.linalg.inv(v)
    eig = np.sort_complex(np.linalg.eigvals(A_Z - h @ c))
    return KalmanDesign(gain=h, c_z=c, error_eigenvalues=eig, period=0.0, a_d=A_Z.copy(),
                        b_d=B_Z.copy())


def discrete_kalman(model: LateralLTIModel, period: float, process: float = 1.0,
                    meas: ArrayLike = (1e-4, 1e-3)) -> KalmanDesign:
    """Discrete steady-state Kalman filter of the ZOH z-chain at ``period`` [s], with the
    continuous intensities of eq 4.139 (``Q_d`` by Van Loan, ``R_d = V/T``)."""
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f'period = {period!r} must be a positive finite number [s]')
    v = _check_cov(process, meas)
    c = model.output_matrix_z()
    n = 3
    # Van Loan: ZOH A_d, B_d and the process covariance Q_d
    big = np.zeros((2 * n, 2 * n))
    big[:n, :n] = -A_Z
    big[:n, n:] = process * (B_Z @ B_Z.T)
    big[n:, n:] = A_Z.T
    e = expm(big * period)
    a_d = e[n:, n:].T
    q_d = a_d @ e[:n, n:]
    q_d = 0.5 * (q_d + q_d.T)
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = A_Z
    aug[:n, n:] = B_Z
    b_d = expm(aug * period)[:n, n:]
    r_d = v / period
    p = solve_discrete_are(a_d.T, c.T, q_d, r_d)        # a priori covariance
    gain = p @ c.T @ np.linalg.inv(c @ p @ c.T + r_d)
    err = np.linalg.eigvals(a_d - a_d @ gain @ c)       # a priori error dynamics
    s = np.log(err.astype(complex)) / period
    return KalmanDesign(gain=gain, c_z=c, error_eigenvalues=np.sort_complex(s), period=period,
                        a_d=a_d, b_d=b_d)


class ZSpaceObserver:
    """Discrete z-space estimator (fig 4.6b), predictor-corrector form.

    Per step k: ``zhat = zpred + H (y_k - C_z zpred)`` (:meth:`correct`), then after the
    control is known ``zpred = A_d zhat + B_d nu_k`` (:meth:`predict`).

    :param design: a :func:`discrete_kalman` design.
    """

    def __init__(self, design: KalmanDesign) -> None:
        if design.period <= 0.0:
            raise ValueError('ZSpaceObserver needs a discrete design (discrete_kalman)')
        self._d = design
        self._h = design.gain
        self._c = design.c_z
        self._a = design.a_d
        self._b = design.b_d[:, 0]
        self.reset()

    def reset(self, z0: ArrayLike | None = None) -> None:
        """Restart with prediction ``z0`` (default zero)."""
        self._pred = np.zeros(3) if z0 is None else np.asarray(z0, dtype=float).reshape(3)
        self._est = self._pred.copy()

    @property
    def estimate(self) -> np.ndarray:
        """Corrected estimate ``zhat(k|k)`` = ``[phi, phidot, phiddot]``."""
        return self._est.copy()

    def correct(self, y: np.ndarray) -> np.ndarray:
        """Measurement update with ``y = [phi, Omega*psidot]``; returns ``zhat(k|k)``."""
        pred = self._pred
        self._est = pred + self._h @ (np.asarray(y, dtype=float) - self._c @ pred)
        return self._est

    def predict(self, nu: float) -> None:
        """Time update with the z-space input ``nu`` actually applied over the period."""
        self._pred = self._a @ self._est + self._b * float(nu)
