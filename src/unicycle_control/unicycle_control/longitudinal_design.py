"""Design of the longitudinal LQ servo (structure of eq 2.3-2.4).

Plant: the linear longitudinal model of :mod:`unicycle_model.longitudinal`,
``x_p = [Omega, thetadot, theta]``, discretized with a zero-order hold at the sample rate
(18.2 Hz, ch 2) by :func:`scipy.signal.cont2discrete` (its 'zoh' arithmetic, from
:mod:`unicycle_model.discretize`: no ``scipy.signal`` import at start-up).

Augmented as in eq 2.3, ``x = [v, Omega, thetadot, theta, e]``:

* lead network on the torque path, ``v(k+1) = p v(k) + Gamma(k)``, applied torque
  ``u(k) = Gamma(k) + (p - z0) v(k)``, i.e. ``U/Gamma = (z - z0)/(z - p)`` with pole
  ``p = 0.64`` (eq 2.3, -8.12 rad/s) and zero ``z0 = 0.8625``.  The zero is read off eq 2.3:
  the v column of the Omega and thetadot rows is -5.0 times the input column
  (-6.16/1.2317, 3.50/-0.7008), so ``z0 = 0.64 + 5 * 0.0445``.
* wheel-speed error integrator ``e(k+1) = e(k) + T (Omega(k) - Omega_ref)`` (eq 2.3 last
  row: 0.055 = T).

Control law (eq 2.4 structure) ``Gamma = -K x + N Omega_ref`` with K from the discrete
LQR (:func:`scipy.linalg.solve_discrete_are`).  ``N`` is the steady-state reference
feedforward (``x_ss, Gamma_ss`` of a constant wheel speed, so that ``e`` settles at zero and
the integrator only has to correct model error and disturbances).  With the weights of
``config/control.yaml`` it takes the 1 rad/s step from 14.6 s to 1.8 s (5 % settling) and
the overshoot from 9 % to 5 %.  ``reference_feedforward: false`` gives the plain eq 2.4
form (speed gain on the error ``Omega - Omega_ref``).

Weights (evidence from sweeps on this model, recorded in ``config/control.yaml``):
the integrator pole is slow (-0.058 rad/s), so a speed error left by a disturbance (a 2
degree slope) is removed in ~30 s.  Heavier integrator weights make it faster but, because
the integrator's error area must return to zero after a setpoint step, raise the step
overshoot (q_integrator 0.1: 12 %, 0.3: 17 %); heavier q_wheel_speed/r_torque speed the
step up but lose the tolerance of one extra sample of delay (the sensor and output
filters of ch 2 add about half a sample).  The chosen set keeps gain margins x0.25..x2.8
and is stable with one extra sample of delay.
The printed eq 2.4 gains do not stabilise the printed eq 2.3 model (docs/thesis.md); only the
structure and the open-loop poles (+3.53, -3.70, -0.116, -8.12, 0) are used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are

from unicycle_model.discretize import cont2discrete_zoh
from unicycle_model.longitudinal import longitudinal_model
from unicycle_model.params import RobotParams

from .params import LongitudinalParams

__all__ = ['LongitudinalDesign', 'augmented_model', 'design_longitudinal']


@dataclass(frozen=True)
class LongitudinalDesign:
    """Result of the longitudinal LQ servo design.

    :param period: sample period T [s]
    :param plant_a: discrete plant ``A_d`` 3x3, ``x_p = [Omega, thetadot, theta]``
    :param plant_b: discrete plant ``B_d`` 3x1 [per N*m motor shaft]
    :param a: augmented ``A`` 5x5, ``x = [v, Omega, thetadot, theta, e]``
    :param b: augmented ``B`` 5x1 (input Gamma, before the lead network)
    :param gain: LQR gain K (5,), ``Gamma = -K x + N Omega_ref``
        [N*m per (N*m, rad/s, rad/s, rad, rad)]
    :param reference_gain: N [N*m per rad/s]; without feedforward N = K[1] (speed gain on
        the error ``Omega - Omega_ref``)
    :param closed_loop_poles: eigenvalues of ``a - b K`` (z-plane)
    :param lead_pole: p (z-plane)
    :param lead_zero: z0 (z-plane)
    """

    period: float
    plant_a: np.ndarray
    plant_b: np.ndarray
    a: np.ndarray
    b: np.ndarray
    gain: np.ndarray
    reference_gain: float
    closed_loop_poles: np.ndarray
    lead_pole: float
    lead_zero: float

    @property
    def closed_loop_poles_continuous(self) -> np.ndarray:
        """Closed-loop poles mapped to the s-plane, ``log(z)/T`` [rad/s]."""
        poles: np.ndarray = np.log(self.closed_loop_poles.astype(complex)) / self.period
        return poles


def augmented_model(robot: RobotParams, lead_pole: float, lead_zero: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Discrete plant and its eq 2.3 augmentation with lead network and integrator.

    :returns: ``(A_d, B_d, A, B, T)``: plant 3x3/3x1, augmented 5x5/5x1, period [s].
    """
    period = robot.sample_period_s
    a_c, b_c = longitudinal_model(robot).state_space()
    a_d, b_d = cont2discrete_zoh(a_c, b_c, period)   # = scipy.signal.cont2discrete 'zoh'
    a = np.zeros((5, 5))
    b = np.zeros((5, 1))
    a[0, 0] = lead_pole
    b[0, 0] = 1.0
    a[1:4, 0] = b_d[:, 0] * (lead_pole - lead_zero)   # u = Gamma + (p - z0) v
    a[1:4, 1:4] = a_d
    b[1:4, 0] = b_d[:, 0]
    a[4, 1] = period                                  # e += T * Omega (eq 2.3: 0.055)
    a[4, 4] = 1.0
    return a_d, b_d, a, b, period


def design_longitudinal(robot: RobotParams, params: LongitudinalParams) -> LongitudinalDesign:
    """Discrete LQR design of the longitudinal servo.

    :param robot: physical parameters.
    :param params: design weights and lead network.
    :returns: gains, reference feedforward, closed-loop poles.
    """
    p, z0 = params.lead_pole, params.lead_zero
    a_d, b_d, a, b, period = augmented_model(robot, p, z0)
    q = np.diag([params.q_lead, params.q_wheel_speed, params.q_pitch_rate, params.q_pitch,
                 params.q_integrator])
    r = np.array([[params.r_torque]])
    pmat = solve_discrete_are(a, b, q, r)
    gain = np.linalg.solve(r + b.T @ pmat @ b, b.T @ pmat @ a)[0]

    # Steady state at Omega = 1 rad/s, thetadot = 0 (continuous model; the zero-order hold
    # keeps equilibria): rows Omega and thetadot of A x_p + B u = 0 give theta_ss, u_ss.
    # The lead passes u_ss with its DC gain (1 - z0)/(1 - p); e_ss = 0 by construction.
    if params.reference_feedforward:
        a_c, b_c = longitudinal_model(robot).state_space()
        theta_ss, u_ss = np.linalg.solve(np.array([[a_c[0, 2], b_c[0, 0]],
                                                   [a_c[1, 2], b_c[1, 0]]]),
                                         -a_c[:2, 0])
        gamma_ss = u_ss * (1.0 - p) / (1.0 - z0)
        v_ss = gamma_ss / (1.0 - p)
        reference_gain = float(gain[0] * v_ss + gain[1] + gain[3] * theta_ss + gamma_ss)
    else:  # eq 2.4 as printed: the speed gain acts on the error Omega - Omega_ref
        reference_gain = float(gain[1])
    poles = np.linalg.eigvals(a - b @ gain[None, :])
    gain.setflags(write=False)
    poles.setflags(write=False)
    return LongitudinalDesign(period=period, plant_a=a_d, plant_b=b_d, a=a, b=b, gain=gain,
                              reference_gain=reference_gain, closed_loop_poles=poles,
                              lead_pole=p, lead_zero=z0)
