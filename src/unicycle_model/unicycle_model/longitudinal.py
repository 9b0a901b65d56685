"""Linear longitudinal (pitch) model: frame + turntable pitching on a rolling wheel.

A planar wheeled inverted pendulum linearized about upright: wheel rolling without slip,
frame + turntable as one rigid body, the pitch-motor rotor reflected to the wheel-frame
joint (``J_r = 72^2 I_rotor``), viscous damping ``c`` in that joint, motor torque
``72 Gamma_w`` on the wheel and its reaction on the frame.  Generalized coordinates
``q = [alpha, theta]``: alpha = wheel angle relative to the frame [rad] (so
``Omega = alphadot``), theta = pitch [rad] (signs: :mod:`unicycle_model.conventions`)::

    M qddot + D qdot + K q = Bq * Gamma_w       Gamma_w [N*m, pitch-motor shaft]

State space (eq 2.3's state order without the lead and integrator states):
``x = [Omega, thetadot, theta]``, ``xdot = A x + B Gamma_w``; the wheel angle alpha has no
stiffness and is dropped.

The matrices are evaluated by :mod:`unicycle_model.longitudinal_generated` (plain numpy),
generated from the symbolic derivation in :mod:`unicycle_model.longitudinal_derive`
(``python -m unicycle_model.longitudinal_derive --write``); sympy is not imported at run
time.  Why the rotor is reflected:
``docs/thesis.md#the-robot-and-one-consistent-parameter-set``; the poles with
``config/robot.yaml``: ``docs/thesis.md#chapter-2-the-baseline-controllers``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import longitudinal_generated as _generated
from .params import RobotParams

__all__ = ['LongitudinalModel', 'longitudinal_model']


@dataclass(frozen=True)
class LongitudinalModel:
    """``M qddot + D qdot + K q = Bq Gamma_w`` about upright, ``q = [alpha, theta]``.

    :param mass: M, 2x2 [kg*m^2]
    :param damping: D, 2x2 [N*m*s/rad]
    :param stiffness: K, 2x2 [N*m/rad] (negative pitch stiffness: inverted pendulum)
    :param input: Bq, 2x1 [N*m per N*m motor shaft] (the gear ratio on alpha)
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input: np.ndarray

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` for ``x = [Omega, thetadot, theta]``, ``u = Gamma_w`` [N*m motor shaft].

        :returns: A 3x3, B 3x1 (continuous time).
        """
        minv = np.linalg.inv(self.mass)
        md = minv @ self.damping
        mk = minv @ self.stiffness
        mb = minv @ self.input
        # qddot = -Minv D qdot - Minv K q + Minv Bq u; alpha (K column 0 is zero) dropped
        if np.any(np.abs(self.stiffness[:, 0]) > 0.0):  # pragma: no cover - model invariant
            raise ValueError('wheel angle has stiffness; cannot drop it from the state')
        a = np.array([[-md[0, 0], -md[0, 1], -mk[0, 1]],
                      [-md[1, 0], -md[1, 1], -mk[1, 1]],
                      [0.0, 1.0, 0.0]])
        b = np.array([[mb[0, 0]], [mb[1, 0]], [0.0]])
        return a, b


def body_properties(robot: RobotParams) -> tuple[float, float, float]:
    """Frame + turntable as one pitching body.

    :returns: ``(mass [kg], centre-of-mass height above the axle [m], pitch inertia about
        the axle [kg*m^2])``.
    """
    r_w = robot.wheel.radius
    fr, tt = robot.frame, robot.turntable
    mass = fr.mass + tt.mass
    l_f, l_t = fr.com_height - r_w, tt.com_height - r_w
    height = (fr.mass * l_f + tt.mass * l_t) / mass
    inertia = fr.inertia_y + fr.mass * l_f ** 2 + tt.inertia_xy + tt.mass * l_t ** 2
    return mass, height, inertia


def longitudinal_model(robot: RobotParams) -> LongitudinalModel:
    """The linear longitudinal model of this robot about upright.

    :param robot: physical parameters (``config/robot.yaml``).
    :returns: M, D, K, Bq for ``q = [alpha, theta]``.
    """
    m_b, l_b, i_b = body_properties(robot)
    dr = robot.drive
    values = (robot.wheel.mass, robot.wheel.radius, robot.wheel.spin_inertia, m_b, l_b, i_b,
              dr.pitch_gear_ratio ** 2 * dr.pitch_rotor_inertia, dr.wheel_joint_damping,
              dr.pitch_gear_ratio, robot.gravity)
    mass, damping, stiffness, inp = _generated.matrices(*values)
    return LongitudinalModel(mass=mass, damping=damping, stiffness=stiffness,
                             input=inp.reshape(2, 1))
