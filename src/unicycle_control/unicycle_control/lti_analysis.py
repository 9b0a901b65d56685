"""Chapter-4 design and stability analysis in z-space (eq 4.103-4.134, fig 4.8-4.12).

* :func:`place_z_gains`: z-space gains from desired (system-space design) eigenvalues
  (eq 4.103-4.105; :func:`scipy.signal.place_poles`).
* :func:`lqr_gains`, :func:`slowly_varying_design`: the system-space LQR at each Omega with
  the control penalty decreasing linearly with Omega, mapped to z-space (fig 4.8, 4.10;
  :func:`scipy.linalg.solve_continuous_are`).
* :func:`gain_margin_circle`: circle-criterion bound on time-varying perturbations of
  ``K_z`` in the ratio ``K_i/K_0`` (eq 4.106-4.112, fig 4.9).
* :func:`lipschitz_bound`: the Lipschitz constants of eq 4.113-4.114.
* :func:`rate_sector`: circle-criterion sector on ``Omegadot/Omega`` when the feedback
  linearizing law drops the Omegadot term (eq 4.116-4.120, 4.125-4.126, fig 4.11-4.12).
* :func:`first_order_rate_ratio`, :func:`sinusoid_frequency_bound`: eq 4.121-4.124,
  4.127-4.130 and 4.131-4.134.

Circle criterion (eq 4.63-4.64): ``zdot = A_cl z + B e``, ``y = C z``, ``e = -phi(t, y)``
with ``a y^2 <= y phi <= b y^2``.  For ``a < 0 < b`` and ``A_cl`` Hurwitz, the loop is
stable when the Nyquist plot of ``g(jw) = C (jwI - A_cl)^-1 B`` lies inside the disk whose
diameter on the real axis is ``[-1/b, -1/a]``.  A disk centred at the origin (symmetric
sector ``[-rho, rho]``) gives ``rho = 1/max|g|``.  For an asymmetric sector we take the
smallest disk centred on the real axis that contains the plot (a convex 1-D problem); any
other containing disk also gives a valid (different) sector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_are

from .feedback_lti import A_Z, B_Z, LateralLTIModel

__all__ = ['place_z_gains', 'z_closed_loop', 'nyquist', 'CircleDisk', 'enclosing_disk',
           'gain_margin_circle', 'GainMargins', 'lipschitz_bound', 'rate_sector_system',
           'rate_sector', 'first_order_rate_ratio', 'sinusoid_frequency_bound', 'lqr_gains',
           'SlowlyVaryingDesign', 'slowly_varying_design', 'NYQUIST_FREQUENCIES']

#: Frequency grid for the Nyquist plots [rad/s] (0 and 1e-3 .. 1e4, log spaced).
NYQUIST_FREQUENCIES = np.concatenate([[0.0], np.logspace(-3, 4, 4000)])


def place_z_gains(eigenvalues: ArrayLike) -> np.ndarray:
    """z-space gains ``K_z = [K0, K1, K2]`` placing ``A_z - B_z K_z`` at ``eigenvalues``
    (eq 4.103-4.105).

    :param eigenvalues: 3 desired closed-loop eigenvalues [rad/s] (conjugate pairs).
    :returns: ``[K0, K1, K2]``, ``s^3 + K2 s^2 + K1 s + K0`` has those roots.
    """
    poles = np.asarray(eigenvalues, dtype=complex).reshape(-1)
    if poles.size != 3:
        raise ValueError(f'eigenvalues: need 3, got {poles.size}')
    # lazy: scipy.signal costs ~1 s of a node's start-up, only this law's path uses it
    from scipy.signal import place_poles

    res = place_poles(A_Z, B_Z, poles)
    return np.asarray(res.gain_matrix, dtype=float).reshape(3)


def z_closed_loop(kz: ArrayLike) -> np.ndarray:
    """``A_z - B_z K_z`` (eq 4.103/4.106)."""
    return cast(np.ndarray, A_Z - B_Z @ np.asarray(kz, dtype=float).reshape(1, 3))


def nyquist(a: np.ndarray, b: np.ndarray, c: np.ndarray,
            freqs: np.ndarray = NYQUIST_FREQUENCIES) -> np.ndarray:
    """``g(jw) = C (jwI - A)^-1 B`` at ``freqs`` [rad/s] (SISO), complex array."""
    a = np.asarray(a, dtype=float)
    n = a.shape[0]
    b = np.asarray(b, dtype=float).reshape(n)
    c = np.asarray(c, dtype=float).reshape(n)
    eye = np.eye(n)
    mats = 1j * np.asarray(freqs)[:, None, None] * eye[None] - a[None]
    sol = np.linalg.solve(mats, np.broadcast_to(b.astype(complex), (len(freqs), n))[..., None])
    return cast(np.ndarray, sol[..., 0] @ c)


@dataclass(frozen=True)
class CircleDisk:
    """A disk centred on the real axis and the sector it certifies.

    :param center: centre on the real axis
    :param radius: radius
    :param lower: sector lower bound ``a = -1/(center + radius)`` (``-inf`` if undefined)
    :param upper: sector upper bound ``b = 1/(radius - center)``
    """

    center: float
    radius: float
    lower: float
    upper: float


def _disk(center: float, radius: float) -> CircleDisk:
    right, left = center + radius, center - radius      # -1/a and -1/b
    lower = -1.0 / right if right > 0 else -math.inf
    upper = -1.0 / left if left < 0 else math.inf
    return CircleDisk(center, radius, lower, upper)


def enclosing_disk(g: np.ndarray, symmetric: bool = False) -> CircleDisk:
    """Smallest real-centred disk containing the Nyquist points ``g``.

    :param symmetric: centre fixed at 0 (sector ``[-rho, rho]``, ``rho = 1/max|g|``).
    """
    g = np.asarray(g, dtype=complex)
    if symmetric:
        return _disk(0.0, float(np.max(np.abs(g))))
    span = float(np.max(np.abs(g)))
    # lazy: analysis only, never on a node's path
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda c: float(np.max(np.abs(g - c))), bounds=(-span, span),
                          method='bounded', options={'xatol': 1e-12})
    return _disk(float(res.x), float(res.fun))


@dataclass(frozen=True)
class GainMargins:
    """Circle-criterion gain margins of eq 4.106-4.112.

    :param max_gain: ``max |g(jw)|`` (fig 4.9: 0.034232)
    :param delta: ``[dK0, dK1, dK2]`` admissible time-varying perturbations (eq 4.110-4.111)
    :param epsilon: the smallest of them (eq 4.112)
    """

    max_gain: float
    delta: np.ndarray
    epsilon: float


def gain_margin_circle(kz: ArrayLike, freqs: np.ndarray = NYQUIST_FREQUENCIES) -> GainMargins:
    """Circle criterion for ``K_z + dK0 (t) [1, K1/K0, K2/K0]`` (eq 4.106-4.112).

    ``e = -dK0 y``, ``y = [1, K1/K0, K2/K0] z`` (eq 4.107-4.108); symmetric sector
    ``|dK0| <= 1/max|g|`` (eq 4.110).
    """
    kz = np.asarray(kz, dtype=float).reshape(3)
    c = kz / kz[0]
    g = nyquist(z_closed_loop(kz), B_Z, c, freqs)
    mg = float(np.max(np.abs(g)))
    d0 = 1.0 / mg
    delta = d0 * c
    return GainMargins(max_gain=mg, delta=delta, epsilon=float(np.min(np.abs(delta))))


def lipschitz_bound(epsilon: float, delta_p_max: float, tau_max: float,
                    tau_p: float) -> float:
    """``K_l <= eps / (|dP_max| (1 - exp(-tau_max/tau_p)))`` (eq 4.61, 4.113-4.114).

    :param epsilon: admissible gain change (circle criterion) [gain units]
    :param delta_p_max: largest expected parameter change [rad/s]
    :param tau_max: slowest closed-loop time constant [s]
    :param tau_p: fastest parameter time constant [s] (``inf`` allowed: eq 4.62 uses
        ``tau_1 = inf`` for ``tau_max``, giving ``eps/|dP|``)
    """
    factor = 1.0 if math.isinf(tau_max) else 1.0 - math.exp(-tau_max / tau_p)
    return float(epsilon / (abs(delta_p_max) * factor))


def rate_sector_system(model: LateralLTIModel, kz: ArrayLike
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Circle form of the feedback-linearized loop (eq 4.116-4.119).

    Without the Omegadot term, ``z3dot = -K_z z + (Omegadot/Omega)(z3 - a1 z1)``, i.e.
    ``e = -(Omegadot/Omega) y`` with ``y = [a1, 0, -1] z`` (eq 4.118-4.119); the
    characteristic polynomial at constant ``r = Omegadot/Omega`` is
    ``s^3 + (K2 - r) s^2 + K1 s + K0 + a1 r`` (eq 4.116).

    :returns: ``(A_cl, B, C)``.
    """
    return z_closed_loop(kz), B_Z, np.array([model.a1, 0.0, -1.0])


def rate_sector(model: LateralLTIModel, kz: ArrayLike, symmetric: bool = False,
                freqs: np.ndarray = NYQUIST_FREQUENCIES) -> CircleDisk:
    """Sector ``[lower, upper]`` on ``Omegadot/Omega`` for which the feedback-linearized law
    (no Omegadot term) is stable by the circle criterion (eq 4.120, 4.126).

    :param symmetric: disk centred at 0, for periodic ``Omegadot/Omega`` (eq 4.132).
    """
    a, b, c = rate_sector_system(model, kz)
    return enclosing_disk(nyquist(a, b, c, freqs), symmetric=symmetric)


def first_order_rate_ratio(t: float, tau_p: float, omega0: float, omega_ref: float) -> float:
    """``Omegadot/Omega`` of the first-order change ``Omega = Omega_ref (1 - e^(-t/tau)) +
    Omega_0`` (eq 4.121-4.123).

    :param t: time [s]; :param tau_p: time constant [s]; :param omega0: start [rad/s];
    :param omega_ref: change amplitude [rad/s].
    """
    e = math.exp(-t / tau_p)
    return e / (tau_p * (1.0 - e + omega0 / omega_ref))


def sinusoid_frequency_bound(rho: float, omega0: float, amplitude: float) -> float:
    """Largest ``w`` [rad/s] with ``w dO/(O0 - dO) <= rho`` for ``Omega = O0 + dO sin(w t)``
    (eq 4.131-4.134).
    """
    if not omega0 > amplitude > 0.0:
        raise ValueError(f'omega0 = {omega0} must exceed amplitude = {amplitude} > 0')
    return float(rho * (omega0 - amplitude) / amplitude)


def lqr_gains(model: LateralLTIModel, omega: float, q: ArrayLike, r: float) -> np.ndarray:
    """Continuous LQR gains of the 3-state lateral model at ``omega`` (system space).

    :param q: diagonal state weights ``[q_phidot, q_phi, q_psidot]``; :param r: torque
        weight [1/(N*m)^2].
    :returns: ``G`` (3,), ``u = -G x``.
    """
    a = model.a_matrix(omega)
    b = model.b_matrix()
    p = solve_continuous_are(a, b, np.diag(np.asarray(q, dtype=float)), np.array([[r]]))
    return cast(np.ndarray, (b.T @ p / r).reshape(3))


@dataclass(frozen=True)
class SlowlyVaryingDesign:
    """LQR designs over Omega with a linearly falling control penalty (fig 4.8, 4.10).

    :param speeds: design speeds [rad/s]; :param penalties: r at each speed;
    :param gains: (n, 3) system-space gains; :param z_gains: (n, 3) the equivalent
        z-space gains (fig 4.8b/4.10); :param eigenvalues: (n, 3) closed-loop eigenvalues.
    """

    speeds: np.ndarray
    penalties: np.ndarray
    gains: np.ndarray
    z_gains: np.ndarray
    eigenvalues: np.ndarray

    def z_gain_gradient(self) -> np.ndarray:
        """``dK_z/dOmega`` at the design speeds (central differences), (n, 3)."""
        return cast(np.ndarray, np.gradient(self.z_gains, self.speeds, axis=0))


def slowly_varying_design(model: LateralLTIModel, speeds: ArrayLike, q: ArrayLike,
                          r_min_speed: float,
                          r_max_speed: float) -> SlowlyVaryingDesign:
    """LQR at each of ``speeds`` with r linear from ``r_min_speed`` (first speed) to
    ``r_max_speed`` (last), mapped to z-space (fig 4.8, 4.10)."""
    speeds = np.asarray(speeds, dtype=float)
    frac = (speeds - speeds[0]) / (speeds[-1] - speeds[0])
    pens = r_min_speed + (r_max_speed - r_min_speed) * frac
    gains = np.array([lqr_gains(model, w, q, r) for w, r in zip(speeds, pens)])
    zg = np.array([model.z_gains(g, w) for g, w in zip(gains, speeds)])
    eig = np.array([np.sort_complex(np.linalg.eigvals(model.a_matrix(w) - model.b_matrix()
                                                      @ g[None, :]))
                    for g, w in zip(gains, speeds)])
    return SlowlyVaryingDesign(speeds, pens, gains, zg, eig)
