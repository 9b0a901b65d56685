"""Design of the gain-scheduled lateral LQ servo (eq 2.6-2.10, 2.15).

Law (eq 2.15 structure, signs of :mod:`unicycle_model.conventions`)::

    Gamma_gs = -[K_rr, K_r, K_yr, K_h, K_i](Omega) . [phidot, phi, psidot, psi - psi_ref, iota]
    iota(k+1) = iota(k) + T (psi(k) - psi_ref)

Inner gains ``K_rr, K_r, K_yr`` (roll rate, roll, yaw rate): the thesis polynomials of
eq 2.6-2.8, read as docs/thesis.md explains -- the polynomial labelled K_phi (eq 2.6)
multiplies the roll RATE and the one labelled K_phidot (eq 2.7) the roll ANGLE.  With our
conventions (B = +131.72, eq 4.100) and ``Gamma = -K x`` they give the inner-loop poles
``-4.46 +- 5.5j, -2.98`` rad/s (continuous model) over 0.4-5 rad/s, as docs/thesis.md states;
``Gamma = +K x`` is unstable (a pole near +17 rad/s).

Outer gains ``K_h, K_i`` (heading, heading-error integral): the printed eq 2.9-2.10 give an
unstable 5-state loop (docs/thesis.md; the test suite shows it for both signs), so they are
designed here by the thesis's method -- discrete LQR (18.2 Hz) at design speeds over
0.5-10 rad/s with the control penalty decreasing linearly with Omega (ch 4, text of
fig 4.8), then a polynomial fit in Omega (:func:`numpy.polyfit`, degree 2 as eq 2.9-2.10).

Design model for the outer loop (choice and evidence): the inner loop, closed with the
thesis gains, is residualized (singular perturbation: its poles at 3-7 rad/s are fast next
to a heading loop of ~0.3-1 rad/s), leaving ``psidot = g(Omega) * Gamma_o`` with
``g = -C (A - B K_in)^-1 B`` (about -7.5 rad/s per N*m: a constant extra torque makes the
roll loop lean the robot out of the turn, so the steady yaw rate has the opposite sign --
the non-minimum-phase countersteer; hence the negative heading gains, as the printed eq
2.9-2.10).  The 2-state model ``[psi - psi_ref, iota]`` is discretized exactly and
``K_h, K_i`` come from :func:`scipy.linalg.solve_discrete_are`.
Weights: ``config/control.yaml``.  The alternative designs tried, the checks of the
resulting loop and what the weights give:
``docs/results/chapter4.md#chapter-2-the-baseline-loops``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np
from scipy.linalg import solve_discrete_are

from unicycle_model.discretize import cont2discrete_zoh
from unicycle_model.lateral import lateral_matrices
from unicycle_model.params import RobotParams

from .params import LateralParams

__all__ = ['ROLL_RATE_GAIN_EQ_2_6', 'ROLL_GAIN_EQ_2_7', 'YAW_RATE_GAIN_EQ_2_8',
           'HEADING_GAIN_EQ_2_9', 'INTEGRATOR_GAIN_EQ_2_10', 'thesis_inner_gains',
           'lateral_discrete_model', 'inner_loop_dc_gain', 'OuterGainSchedule',
           'design_outer_gains', 'closed_loop_matrix']

# Polynomial coefficients, highest power first (numpy.polyval order), in Omega [rad/s].
#: eq 2.6, printed as K_phi; multiplies the roll RATE [N*m per rad/s].
ROLL_RATE_GAIN_EQ_2_6 = (-1.1591e-4, 4.717e-3, -7.8746e-2, 0.6954, -3.4934, 9.9971, -15.441,
                         11.3171)
#: eq 2.7, printed as K_phidot; multiplies the roll ANGLE [N*m per rad].
ROLL_GAIN_EQ_2_7 = (-3.4595e-4, 1.408e-2, -0.235, 2.0755, -10.427, 29.838, -46.077, 33.778)
#: eq 2.8, K_psidot; multiplies the yaw rate [N*m per rad/s].
YAW_RATE_GAIN_EQ_2_8 = (1.3197e-12, -7.5214e-10, 3.1598e-8, -4.6734e-7, 5.2971e-7, 4.8544e-5,
                        -6.6675e-7, 0.08932)
#: eq 2.9 (printed heading gain; NOT used: unstable 5-state loop, kept for the tests).
HEADING_GAIN_EQ_2_9 = (-4.7625e-5, -9.8481e-5, -0.1296)
#: eq 2.10 (printed integrator gain; NOT used: unstable 5-state loop, kept for the tests).
INTEGRATOR_GAIN_EQ_2_10 = (3.1675e-6, 2.5314e-5, -0.29965)


def thesis_inner_gains(omega: float) -> np.ndarray:
    """Inner-loop gains of eq 2.6-2.8 at wheel speed ``omega`` [rad/s] (not clamped).

    :returns: ``[K_roll_rate, K_roll, K_yaw_rate]`` for ``x = [phidot, phi, psidot]``.
    """
    return np.array([np.polyval(ROLL_RATE_GAIN_EQ_2_6, omega),
                     np.polyval(ROLL_GAIN_EQ_2_7, omega),
                     np.polyval(YAW_RATE_GAIN_EQ_2_8, omega)])


def lateral_discrete_model(robot: RobotParams, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold model of the lateral plant with heading and integrator appended.

    States ``[phidot, phi, psidot, psi, iota]``: the first four are the exact ZOH
    discretization of eq 4.85 plus ``psi' = psidot``; ``iota(k+1) = iota(k) + T psi(k)``
    (the controller's own integrator, reference psi_ref = 0).

    :returns: ``(A, B)``, 5x5 and 5x1, input Gamma [N*m motor shaft].
    """
    period = robot.sample_period_s
    a, b = lateral_matrices(robot, omega)
    a4 = np.zeros((4, 4))
    a4[:3, :3] = a
    a4[3, 2] = 1.0
    b4 = np.zeros((4, 1))
    b4[:3] = b
    ad4, bd4 = cont2discrete_zoh(a4, b4, period)     # = scipy.signal.cont2discrete 'zoh'
    ad = np.zeros((5, 5))
    ad[:4, :4] = ad4
    ad[4, 3] = period
    ad[4, 4] = 1.0
    bd = np.zeros((5, 1))
    bd[:4] = bd4
    return ad, bd


def inner_loop_dc_gain(robot: RobotParams, omega: float,
                       inner_gains: Callable[[float], np.ndarray] | None = None) -> float:
    """Steady yaw rate per unit extra torque with the inner loop closed.

    :param inner_gains: ``Omega -> [K_roll_rate, K_roll, K_yaw_rate]``; default the eq
        2.6-2.8 polynomials (law ``thesis_schedule``).
    :returns: ``g = -C (A - B K_in)^-1 B`` [rad/s per N*m motor shaft], C picks psidot.
    """
    a, b = lateral_matrices(robot, omega)
    k_in = (thesis_inner_gains if inner_gains is None else inner_gains)(omega)
    a_cl = a - b @ np.asarray(k_in, dtype=float)[None, :]
    return float(-np.linalg.solve(a_cl, b)[2, 0])


@dataclass(frozen=True)
class OuterGainSchedule:
    """LQR heading and integrator gains at the design speeds and their polynomial fits.

    :param design_speeds: Omega of the design points [rad/s]
    :param control_penalties: r at each design point [1/(N*m)^2]
    :param design_gains: (n, 2) LQR ``[K_heading, K_integrator]`` at each design point
        [N*m/rad, N*m/(rad*s)]
    :param heading_coeffs: fit of K_heading in Omega, highest power first
    :param integrator_coeffs: fit of K_integrator in Omega, highest power first
    """

    design_speeds: np.ndarray
    control_penalties: np.ndarray
    design_gains: np.ndarray
    heading_coeffs: tuple[float, ...]
    integrator_coeffs: tuple[float, ...]

    def gains_at(self, omega: float) -> np.ndarray:
        """Fitted ``[K_heading, K_integrator]`` at ``omega`` [rad/s] (not clamped)."""
        return np.array([np.polyval(self.heading_coeffs, omega),
                         np.polyval(self.integrator_coeffs, omega)])


def design_outer_gains(robot: RobotParams, params: LateralParams,
                       inner_gains: Callable[[float], np.ndarray] | None = None
                       ) -> OuterGainSchedule:
    """LQR design of the heading and integrator gains over the design speeds, and the fit.

    :param robot: physical parameters.
    :param params: weights, design range, number of points, fit degree.
    :param inner_gains: the inner law's gains at ``Omegadot = 0`` (default eq 2.6-2.8).
        For another inner law the penalty at each speed is scaled by
        ``(g_law/g_thesis)^2`` (``g`` = :func:`inner_loop_dc_gain`), so that every law gets
        the residualized heading loop of the thesis_schedule design: the chapter-4 inner
        loops have a ~4x larger DC gain (-31 against -8 rad/s per N*m at 0.5-5 rad/s), and
        the unscaled penalties made the heading loop as fast as the roll loop (measured:
        unstable 5-state loop, |z| = 1.04 at 0.5-5 rad/s for feedback_lti).  The stored
        ``control_penalties`` are the unscaled ones.
    :returns: the schedule (design points and fitted polynomials).
    """
    period = robot.sample_period_s
    speeds = np.linspace(params.design_min_speed, params.design_max_speed,
                         params.design_points)
    frac = (speeds - speeds[0]) / (speeds[-1] - speeds[0])
    penalties = params.r_at_design_min + (params.r_at_design_max - params.r_at_design_min) * frac
    q = np.diag([params.q_heading, params.q_integrator])
    a = np.array([[1.0, 0.0], [period, 1.0]])          # [psi - psi_ref, iota]
    gains = np.empty((speeds.size, 2))
    for i, (omega, r) in enumerate(zip(speeds, penalties)):
        g_law = inner_loop_dc_gain(robot, float(omega), inner_gains)
        if inner_gains is not None:
            # same residualized heading loop as the thesis_schedule design: the LQR of
            # psi' = g u depends on g^2/r only, so scale r by (g_law/g_thesis)^2
            r = r * (g_law / inner_loop_dc_gain(robot, float(omega))) ** 2
        b = np.array([[period * g_law], [0.0]])
        rm = np.array([[r]])
        p = solve_discrete_are(a, b, q, rm)
        gains[i] = np.linalg.solve(rm + b.T @ p @ b, b.T @ p @ a)[0]
    heading = np.polyfit(speeds, gains[:, 0], params.fit_degree)
    integ = np.polyfit(speeds, gains[:, 1], params.fit_degree)
    for arr in (speeds, penalties, gains):
        arr.setflags(write=False)
    return OuterGainSchedule(design_speeds=speeds, control_penalties=penalties,
                             design_gains=gains,
                             heading_coeffs=tuple(float(c) for c in heading),
                             integrator_coeffs=tuple(float(c) for c in integ))


def closed_loop_matrix(robot: RobotParams, omega: float, gains: np.ndarray) -> np.ndarray:
    """Discrete closed-loop matrix ``A - B K`` of the 5-state loop at plant speed ``omega``.

    :param gains: ``[K_roll_rate, K_roll, K_yaw_rate, K_heading, K_integrator]`` (5,).
    """
    a, b = lateral_discrete_model(robot, omega)
    return cast(np.ndarray, a - b @ np.asarray(gains, dtype=float)[None, :])
