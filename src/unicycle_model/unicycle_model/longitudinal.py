"""Linear longitudinal (pitch) model: frame + turntable pitching on a rolling wheel.

A planar wheeled inverted pendulum, derived with :mod:`sympy.physics.mechanics`
(Lagrange's method) and linearized about upright:

* wheel: mass ``m_w``, spin inertia ``I_w`` about the axle, radius ``r_w``, rolling without
  slip (axle at ``x = r_w * (theta + alpha)``);
* body = frame + turntable, rigid together: mass ``m_b``, centre of mass ``l_b`` above the
  axle, pitch inertia ``I_b`` about the axle;
* pitch-motor rotor reflected to the wheel-frame joint, ``J_r = 72^2 * I_rotor``
  (kinetic energy ``J_r * alphadot^2 / 2``: the fitted pitch poles of eq 2.3 need it,
  THESIS_NOTES ch 2);
* viscous damping ``c`` between wheel and frame (the -0.116 rad/s rolling mode of eq 2.3);
* motor torque ``72 * Gamma_w`` on the wheel about +y, reaction on the frame.

Generalized coordinates ``q = [alpha, theta]``: alpha = wheel angle relative to the frame
[rad] (so ``Omega = alphadot``), theta = pitch [rad] (signs: :mod:`unicycle_model.conventions`)::

    M qddot + D qdot + K q = Bq * Gamma_w       Gamma_w [N*m, pitch-motor shaft]

State space (eq 2.3's state order without the lead and integrator states):
``x = [Omega, thetadot, theta]``, ``xdot = A x + B Gamma_w``.  The wheel angle alpha has no
stiffness and is dropped.  With ``config/robot.yaml`` the poles are +3.53, -3.70 (pitch
pendulum) and -0.16 rad/s (rolling mode); eq 2.3 implies +3.53, -3.70, -0.116.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .params import RobotParams

__all__ = ['LongitudinalModel', 'longitudinal_model']

_PARAM_NAMES = ('m_w', 'r_w', 'I_w', 'm_b', 'l_b', 'I_b', 'J_r', 'c', 'n_p', 'g')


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


@functools.lru_cache(maxsize=1)
def _derived() -> Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Derive the planar model symbolically once; return a numeric function of the params."""
    import sympy as sp
    from sympy.physics import mechanics as me

    m_w, r_w, i_w, m_b, l_b, i_b, j_r, c, n_p, g = sp.symbols(' '.join(_PARAM_NAMES))
    gamma = sp.Symbol('Gamma_w')
    alpha, theta = me.dynamicsymbols('alpha theta')
    alphad, thetad = me.dynamicsymbols('alpha theta', 1)

    ground = me.ReferenceFrame('N')
    body_frame = ground.orientnew('B', 'Axis', (theta, ground.y))       # pitch about +y
    wheel_frame = body_frame.orientnew('W', 'Axis', (alpha, body_frame.y))  # relative to frame
    origin = me.Point('O')
    origin.set_vel(ground, 0)
    axle = origin.locatenew('A', r_w * (theta + alpha) * ground.x + r_w * ground.z)  # no slip
    axle.set_vel(ground, axle.pos_from(origin).dt(ground))
    body_com = axle.locatenew('Gb', l_b * body_frame.z)
    body_com.v2pt_theory(axle, ground, body_frame)

    wheel = me.RigidBody('wheel', axle, wheel_frame, m_w,
                         (me.inertia(wheel_frame, 0, i_w, 0), axle))
    # I_b is about the axle: centroidal = I_b - m_b l_b^2
    body = me.RigidBody('body', body_com, body_frame, m_b,
                        (me.inertia(body_frame, 0, i_b - m_b * l_b ** 2, 0), body_com))
    for rb in (wheel, body):
        rb.potential_energy = rb.mass * g * rb.masscenter.pos_from(origin).dot(ground.z)
    lagrangian = me.Lagrangian(ground, wheel, body) + j_r * alphad ** 2 / 2  # reflected rotor

    joint_torque = (n_p * gamma - c * alphad) * ground.y   # on the wheel, reaction on frame
    loads = [(wheel_frame, joint_torque), (body_frame, -joint_torque)]
    lm = me.LagrangesMethod(lagrangian, [alpha, theta], forcelist=loads, frame=ground)
    lm.form_lagranges_equations()

    q, qd = [alpha, theta], [alphad, thetad]
    upright = {alpha: 0, theta: 0, alphad: 0, thetad: 0}
    mass = lm.mass_matrix.subs(upright)
    forcing = lm.forcing
    damping = -forcing.jacobian(qd).subs(upright)
    stiffness = -forcing.jacobian(q).subs(upright)
    inp = forcing.jacobian([gamma]).subs(upright)
    fn = sp.lambdify(sp.symbols(' '.join(_PARAM_NAMES)),
                     [mass, damping, stiffness, inp], modules='numpy')

    def numeric(*values: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return tuple(np.array(v, dtype=float) for v in fn(*values))  # type: ignore[return-value]

    return numeric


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
    mass, damping, stiffness, inp = _derived()(*values)
    return LongitudinalModel(mass=mass, damping=damping, stiffness=stiffness,
                             input=inp.reshape(2, 1))
