"""Feedback linearization and feedback LTI'zation of the lateral model (ch 4, eq 4.84-4.102).

The lateral model of eq 4.84-4.85 (:mod:`unicycle_model.lateral`), ``x = [phidot, phi,
psidot]``, ``u = Gamma`` [N*m, yaw-motor shaft]::

    xdot = A(Omega) x + B u,   A = [[0, a1, c2*Omega], [1, 0, 0], [c3*Omega, 0, a4]],  B = [0, 0, b]

    a1 = k1g/m11, c2 = k2/m11, c3 = -I2w/m22, a4 = -f/m22, b = n_t/m22

is an affine system ``f(x) = A x``, ``g = B``.  This module gives

* the feedback-linearizability test (eq 4.86-4.89) numerically:
  :func:`controllability_rank` of ``[g, ad_f g, ad_f^2 g]`` as a function of Omega (the
  symbolic version, with the involutivity bracket ``[g, ad_f g]``, is in the tests: no sympy
  at run time);
* the diffeomorphism ``z = Phi(Omega) x`` (eq 4.95), ``z = [phi, phidot, phiddot]``, which
  maps the model to the controllable canonical form ``zdot = A_z z + B_z nu`` (eq 4.31);
* the feedback linearizing / LTI'ing law (eq 4.96-4.99) and the system-space gains
  ``G(Omega, Omegadot)`` that realise ``nu = -K_z z`` (eq 4.101-4.102)::

      u = -G x,  G = (K_z Phi + T3 + (dT3/dOmega) Omegadot) / (a2 b),   a2 = c2*Omega

  with ``T3 = [a1 + c2 c3 Omega^2, 0, c2 a4 Omega]`` the last row of ``Phi A`` (the drift of
  z3).  The Omegadot term adds ``(m22/n_t)(Omegadot/Omega)`` to the yaw-rate gain (eq
  4.102c); dropping it gives the feedback *linearizing* law (eq 4.115).

Every coefficient comes from :func:`unicycle_model.lateral.lateral_coefficients` (no
retyped numbers).  ``Phi`` is singular at ``Omega = 0`` (roll is uncontrollable there,
eq 4.88); every function here refuses ``|Omega| < OMEGA_EPS`` with a ValueError, and the
controllers (:mod:`unicycle_control.lateral`) never call it below their schedule floor.

A generic version (:func:`canonical_transform`, :func:`generic_lti_gains`) works for any
single-input linear parameter-varying model ``A(P), B(P)``; the tests check that it and
the closed form agree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np

from unicycle_model.lateral import LateralCoefficients, lateral_coefficients
from unicycle_model.params import RobotParams

__all__ = ['OMEGA_EPS', 'LateralLTIModel', 'A_Z', 'B_Z',
           'controllability_rank', 'canonical_transform', 'generic_lti_gains']

#: Smallest |Omega| [rad/s] at which Phi(Omega) is accepted (it is singular at 0).
OMEGA_EPS = 1e-3

#: Controllable canonical form (eq 4.31), n = 3.
A_Z = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
B_Z = np.array([[0.0], [0.0], [1.0]])


def _check_omega(omega: float) -> float:
    omega = float(omega)
    if not (np.isfinite(omega) and abs(omega) >= OMEGA_EPS):
        raise ValueError(f'omega = {omega!r} rad/s: Phi(Omega) (eq 4.95) is singular at 0; '
                         f'need a finite |omega| >= {OMEGA_EPS}')
    return omega


@dataclass(frozen=True)
class LateralLTIModel:
    """Coefficients of eq 4.85 in the form used by the LTI'zation.

    :param a1: ``k1g/m11`` gravity roll stiffness per roll inertia [1/s^2] (eq 4.100: 8.9085)
    :param c2: ``k2/m11``, yaw-rate-to-roll coupling per wheel speed [1/rad]
        (eq 4.100: 0.22674)
    :param c3: ``-I2w/m22``, roll-rate-to-yaw coupling per wheel speed [1/rad]
        (eq 4.100: -0.4705)
    :param a4: ``-f/m22`` yaw damping [1/s] (eq 4.100: -0.12908)
    :param b: ``n_t/m22`` input gain [rad/s^2 per N*m motor shaft] (eq 4.100: 131.72)
    :param coefficients: the physical coefficients these came from
    """

    a1: float
    c2: float
    c3: float
    a4: float
    b: float
    coefficients: LateralCoefficients

    @classmethod
    def from_coefficients(cls, c: LateralCoefficients) -> LateralLTIModel:
        """From the eq 4.85 coefficients (B = n_t/m22 as eq 4.85, the design model)."""
        return cls(a1=c.k1g / c.m11, c2=c.k2 / c.m11, c3=-c.i2w / c.m22, a4=-c.f / c.m22,
                   b=c.n_t / c.m22, coefficients=c)

    @classmethod
    def from_robot(cls, robot: RobotParams) -> LateralLTIModel:
        """From the physical parameters (``config/robot.yaml``)."""
        return cls.from_coefficients(lateral_coefficients(robot))

    # ---------------------------------------------------------------- model
    def a_matrix(self, omega: float) -> np.ndarray:
        """``A(Omega)`` of eq 4.85 [1/s, 1/s^2]."""
        w = float(omega)
        return np.array([[0.0, self.a1, self.c2 * w], [1.0, 0.0, 0.0],
                         [self.c3 * w, 0.0, self.a4]])

    def b_matrix(self) -> np.ndarray:
        """``B`` of eq 4.85, 3x1 [rad/s^2 per N*m]."""
        return np.array([[0.0], [0.0], [self.b]])

    # ---------------------------------------------------------------- diffeomorphism
    def phi(self, omega: float) -> np.ndarray:
        """``Phi(Omega)`` of eq 4.95: ``z = Phi x = [phi, phidot, a1 phi + c2 Omega psidot]``."""
        w = _check_omega(omega)
        return np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, self.a1, self.c2 * w]])

    def phi_inv(self, omega: float) -> np.ndarray:
        """``Phi(Omega)^-1`` (eq 4.136)."""
        w = _check_omega(omega)
        return np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0],
                         [-self.a1 / (self.c2 * w), 0.0, 1.0 / (self.c2 * w)]])

    def dphi_domega(self) -> np.ndarray:
        """``dPhi/dOmega`` (eq 4.98: only ``dT3/dOmega = k2/m11`` on psidot)."""
        return np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, self.c2]])

    def beta(self, omega: float) -> float:
        """``beta = 1/(L_g L_f^2 lambda) = 1/(c2 Omega b) = m11 m22/(k2 Omega n_t)`` (eq 4.96)."""
        w = _check_omega(omega)
        return 1.0 / (self.c2 * w * self.b)

    def drift_row(self, omega: float) -> np.ndarray:
        """``L_f^3 lambda`` as a row on x (eq 4.97): ``[a1 + c2 c3 Omega^2, 0, c2 a4 Omega]``."""
        w = float(omega)
        return np.array([self.a1 + self.c2 * self.c3 * w * w, 0.0, self.c2 * self.a4 * w])

    # ---------------------------------------------------------------- gains
    def system_gains(self, kz: np.ndarray, omega: float, omega_rate: float = 0.0,
                     rate_term: bool = True) -> np.ndarray:
        """System-space gains ``G`` with ``u = -G x`` realising ``nu = -K_z z`` (eq 4.102).

        :param kz: z-space gains ``[K0, K1, K2]`` (characteristic polynomial
            ``s^3 + K2 s^2 + K1 s + K0``, eq 4.103).
        :param omega: wheel speed Omega [rad/s], ``|Omega| >= OMEGA_EPS``.
        :param omega_rate: Omegadot [rad/s^2].
        :param rate_term: ``True``: feedback LTI'ing law (eq 4.99, with the Omegadot term);
            ``False``: feedback linearizing law (eq 4.115, without it).
        :returns: ``[G_phidot, G_phi, G_psidot]`` [N*m per rad/s, rad, rad/s].
        """
        w = _check_omega(omega)
        k0, k1, k2 = (float(v) for v in kz)
        inv = 1.0 / (self.c2 * w * self.b)
        g_rr = (self.a1 + self.c2 * self.c3 * w * w + k1) * inv
        g_r = (k0 + k2 * self.a1) * inv
        g_yr = (self.a4 + k2) / self.b
        if rate_term:
            g_yr += float(omega_rate) / (w * self.b)
        return np.array([g_rr, g_r, g_yr])

    def z_gains(self, gains: np.ndarray, omega: float) -> np.ndarray:
        """Inverse of :meth:`system_gains` at ``Omegadot = 0``: the z-space gains ``K_z``
        whose closed loop ``A_z - B_z K_z`` is similar to ``A(Omega) - B G``.

        :param gains: ``[G_phidot, G_phi, G_psidot]``.
        :returns: ``[K0, K1, K2]`` (fig 4.8b, 4.10).
        """
        w = _check_omega(omega)
        g = np.asarray(gains, dtype=float).reshape(3)
        a2b = self.c2 * w * self.b
        k2 = g[2] * self.b - self.a4
        k1 = g[0] * a2b - self.a1 - self.c2 * self.c3 * w * w
        k0 = g[1] * a2b - k2 * self.a1
        return np.array([k0, k1, k2])

    def output_matrix_z(self) -> np.ndarray:
        """``C_z`` of eq 4.137: measurements ``[phi, Omega*psidot] = C_z z`` (independent
        of Omega)."""
        c = self.coefficients
        return np.array([[1.0, 0.0, 0.0], [-c.k1g / c.k2, 0.0, c.m11 / c.k2]])


def controllability_rank(model: LateralLTIModel, omega: float, tol: float = 1e-9) -> int:
    """Numeric rank of ``[g, ad_f g, ad_f^2 g] = [B, -AB, A^2 B]`` (eq 4.24, 4.88)."""
    a = model.a_matrix(omega)
    b = model.b_matrix()
    m = np.hstack([b, -a @ b, a @ a @ b])
    return int(np.linalg.matrix_rank(m, tol=tol * max(1.0, np.abs(m).max())))


def canonical_transform(a: np.ndarray, b: np.ndarray,
                        lam: np.ndarray | None = None) -> np.ndarray:
    """Linear diffeomorphism ``Phi = [lam; lam A; ...; lam A^(n-1)]`` (eq 4.17) to the
    controllable canonical form.

    :param a: n x n system matrix at one parameter value.
    :param b: n x 1 input matrix.
    :param lam: the output row ``lambda`` with ``lam A^k B = 0`` for ``k < n-1`` (eq 4.18);
        default: the last row of the inverse controllability matrix (``lam A^(n-1) B = 1``).
    :returns: Phi (n x n).
    :raises ValueError: when (A, B) is not controllable.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1, 1)
    n = a.shape[0]
    ctrb = np.hstack([np.linalg.matrix_power(a, k) @ b for k in range(n)])
    if np.linalg.matrix_rank(ctrb) < n:
        raise ValueError('(A, B) is not controllable: no canonical transform (eq 4.88)')
    if lam is None:
        lam = np.linalg.inv(ctrb)[-1]
    lam = np.asarray(lam, dtype=float).reshape(n)
    return np.vstack([lam @ np.linalg.matrix_power(a, k) for k in range(n)])


def generic_lti_gains(a_fn: Callable[[float], np.ndarray], b_fn: Callable[[float], np.ndarray],
                      lam: np.ndarray, kz: np.ndarray, p: float, p_rate: float = 0.0,
                      rate_term: bool = True, dp: float = 1e-6) -> np.ndarray:
    """Gains ``G(P, Pdot)`` of the feedback LTI'ing law (eq 4.30, 4.48) for any single-input
    LPV model with a parameter-independent ``lambda``.

    ``zdot = (Phi A + dPhi/dP Pdot) Phi^-1 z + Phi B u``; u cancels the last row and sets
    ``zdot_n = -K_z z``: ``G = (K_z Phi + T_n + dT_n/dP Pdot) / (Phi B)_n``.

    :param a_fn: ``P -> A(P)``; :param b_fn: ``P -> B(P)``; :param lam: lambda row;
    :param kz: z-space gains ``[K0 .. K_{n-1}]``; :param p: parameter; :param p_rate: Pdot;
    :param rate_term: include the Pdot term; :param dp: central-difference step for dPhi/dP.
    """
    def phi_of(q: float) -> np.ndarray:
        return canonical_transform(a_fn(q), b_fn(q), lam)

    phi = phi_of(p)
    a = np.asarray(a_fn(p), dtype=float)
    b = np.asarray(b_fn(p), dtype=float).reshape(-1, 1)
    drift = (phi @ a)[-1]
    if rate_term and p_rate != 0.0:
        dphi = (phi_of(p + dp) - phi_of(p - dp)) / (2.0 * dp)
        drift = drift + dphi[-1] * p_rate
    gain = float((phi @ b)[-1, 0])
    return cast(np.ndarray, (np.asarray(kz, dtype=float) @ phi + drift) / gain)
