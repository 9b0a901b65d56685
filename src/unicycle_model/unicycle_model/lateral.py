"""Linear lateral (roll/yaw) model of eq 4.84-4.85, built from the physical parameters.

States ``x = [roll rate phidot, roll phi, yaw rate psidot]`` [rad/s, rad, rad/s], input the
yaw-motor torque ``Gamma`` [N*m, motor shaft] (signs: :mod:`unicycle_model.conventions`)::

    A(Omega) = [[0,               k1g/m11, k2*Omega/m11],
                [1,               0,       0           ],
                [-I2w*Omega/m22,  0,       -f/m22      ]]      B = [0, 0, n_t/m22]

The coefficients are computed from :class:`~unicycle_model.params.RobotParams` (heights
above the ground contact point, frame and turntable centres of mass on the vertical axis):

* ``k1g = g * sum(m_i h_i)``  (gravity roll stiffness, eq 4.100: 429.96 N*m/rad)
* ``k2 = sum(m_i h_i) * r_w + I2w``  (centripetal + wheel gyroscopic yaw-to-roll coupling,
  eq 4.100: 10.944 kg*m^2)
* ``m11 = sum(I_x,i + m_i h_i^2)``  (roll inertia of all three bodies about the contact
  point, eq 4.100: 48.264 kg*m^2)
* ``m22 = I_z,frame + I_diametral,wheel + I_t*J_r/(I_t + J_r)``  (eq 4.100: 0.1898 kg*m^2).

Choice for ``m22`` (documented deviation from a literal "frame + wheel"): the turntable
spins freely on its bearing, so its own spin inertia ``I_t`` drops out of the frame's yaw
response -- except through the yaw-motor rotor, whose inertia reflected to the turntable
joint is ``J_r = n_t^2 * I_rotor`` (0.008875 kg*m^2).  Eliminating the turntable joint
acceleration from the frame-yaw and turntable equations (turntable speed zero, joint
friction neglected) gives an effective yaw inertia ``I_f + I_w + I_t*J_r/(I_t+J_r)`` =
0.18980 kg*m^2, which is eq 4.100's m22 = 0.1898 to its printed digits (frame + wheel
alone, 0.1810, would give f/m22 = 0.1354 instead of the printed 0.12908).

The same elimination scales the torque reaching the frame by
``input_gain_factor = I_t/(I_t + J_r)`` (0.9915: the motor also has to spin its own rotor):
the exact input gain is 130.60 instead of eq 4.100's ``n_t/m22`` = 131.72 (-0.85 %).
:func:`lateral_matrices` returns the thesis's ``B = n_t/m22`` by default (eq 4.85, the
model the thesis's controllers were designed on); pass ``rotor_input_loss=True`` for the
exact gain.  The model leaves out the fourth lateral state, turntable speed (spin-up and
its gyroscopic roll-pitch coupling, docs/thesis.md ch 2), and the turntable joint friction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import RobotParams

__all__ = ['LateralCoefficients', 'lateral_coefficients', 'lateral_matrices']


@dataclass(frozen=True)
class LateralCoefficients:
    """Coefficients of the lateral model, eq 4.85 (numbers of eq 4.100 in brackets).

    :param k1g: gravity roll stiffness ``g * sum(m_i h_i)`` [N*m/rad] (429.96)
    :param k2: yaw-rate-to-roll coupling per wheel speed ``sum(m_i h_i) r_w + I2w``
        [kg*m^2] (10.944)
    :param m11: roll inertia about the contact point, all three bodies [kg*m^2] (48.264)
    :param m22: effective yaw inertia, frame + wheel + rotor seen through the free
        turntable [kg*m^2] (0.1898): the frame's inertia in a model *without* the
        turntable speed as a state (eq 3.8, 4.84)
    :param frame_inertia: frame + wheel diametral inertia I3f + I3w [kg*m^2] (0.1810):
        the frame's inertia in a model *with* the turntable speed as a state (eq 3.71),
        where the rotor belongs to the turntable joint; ``m22 = frame_inertia +
        I_t J_r/(I_t + J_r)``
    :param i2w: wheel spin inertia I2w [kg*m^2] (0.0893)
    :param f: viscous yaw friction on heading rate [N*m*s/rad] (0.0245)
    :param n_t: yaw gear ratio, motor to turntable [1] (25)
    :param turntable_spin_inertia: turntable inertia about the vertical axis [kg*m^2]
        (for a model that keeps the turntable speed as a state)
    :param yaw_rotor_reflected: yaw-motor rotor inertia reflected to the turntable joint,
        ``n_t^2 * I_rotor`` [kg*m^2]
    :param input_gain_factor: ``I_t/(I_t + J_r)``, fraction of ``n_t*Gamma`` that reaches
        the frame when the rotor's inertia is accounted for [1]
    """

    k1g: float
    k2: float
    m11: float
    m22: float
    frame_inertia: float
    i2w: float
    f: float
    n_t: float
    turntable_spin_inertia: float
    yaw_rotor_reflected: float
    input_gain_factor: float


def lateral_coefficients(robot: RobotParams) -> LateralCoefficients:
    """The eq 4.85 coefficients of this robot, computed from its physical parameters.

    :param robot: physical parameters (``config/robot.yaml``).
    :returns: the coefficients (see :class:`LateralCoefficients`).
    """
    w, fr, tt, dr = robot.wheel, robot.frame, robot.turntable, robot.drive
    r_w = w.radius
    # sum(m_i h_i), heights of the centres of mass above the ground contact point
    mass_height = w.mass * r_w + fr.mass * fr.com_height + tt.mass * tt.com_height
    m11 = (w.diametral_inertia + w.mass * r_w ** 2
           + fr.inertia_x + fr.mass * fr.com_height ** 2
           + tt.inertia_xy + tt.mass * tt.com_height ** 2)
    j_rotor = dr.yaw_gear_ratio ** 2 * dr.yaw_rotor_inertia
    i_t = tt.inertia_z
    frame_inertia = fr.inertia_z + w.diametral_inertia
    m22 = frame_inertia + i_t * j_rotor / (i_t + j_rotor)
    return LateralCoefficients(
        k1g=robot.gravity * mass_height,
        k2=mass_height * r_w + w.spin_inertia,
        m11=m11,
        m22=m22,
        frame_inertia=frame_inertia,
        i2w=w.spin_inertia,
        f=dr.yaw_viscous_friction,
        n_t=dr.yaw_gear_ratio,
        turntable_spin_inertia=i_t,
        yaw_rotor_reflected=j_rotor,
        input_gain_factor=i_t / (i_t + j_rotor),
    )


def lateral_matrices(robot: RobotParams, omega: float, *,
                     rotor_input_loss: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time lateral model ``xdot = A(Omega) x + B Gamma`` of eq 4.84-4.85.

    :param robot: physical parameters.
    :param omega: wheel speed Omega [rad/s] (relative to the frame, positive forward).
    :param rotor_input_loss: ``False`` (default): ``B = n_t/m22`` as eq 4.85/4.100;
        ``True``: scale B by :attr:`LateralCoefficients.input_gain_factor` (-0.85 %).
    :returns: ``(A, B)``, A 3x3 [1/s, 1/s^2], B 3x1 [rad/s^2 per N*m motor shaft], for
        ``x = [roll rate, roll, yaw rate]``.
    """
    c = lateral_coefficients(robot)
    return _matrices(c, float(omega), rotor_input_loss)


def _matrices(c: LateralCoefficients, omega: float,
              rotor_input_loss: bool) -> tuple[np.ndarray, np.ndarray]:
    a = np.array([[0.0, c.k1g / c.m11, c.k2 * omega / c.m11],
                  [1.0, 0.0, 0.0],
                  [-c.i2w * omega / c.m22, 0.0, -c.f / c.m22]])
    gain = c.n_t / c.m22 * (c.input_gain_factor if rotor_input_loss else 1.0)
    b = np.array([[0.0], [0.0], [gain]])
    return a, b
