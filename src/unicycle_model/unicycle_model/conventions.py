"""Sign conventions of the project, stated once (REP 103: x forward, y left, z up).

Every package follows these; :mod:`unicycle_model.lateral` and
:mod:`unicycle_model.longitudinal` are built on them and their tests check them.

Angles and rates (body attitude relative to the ground frame)
    * roll ``phi``: rotation about +x; positive = right side down (the +y, left, side goes
      up).  Roll rate ``phidot`` [rad/s] likewise.
    * pitch ``theta``: rotation about +y; positive = frame leaning forward (top toward +x).
    * heading ``psi``: rotation about +z; counter-clockwise (left turn) positive.

Joints (relative motion, as the tachometers measure it)
    * wheel speed ``Omega`` (joint ``wheel_joint``): wheel rotation relative to the frame
      about +y [rad/s]; positive = rolling forward (+x).  With the frame upright the
      forward speed is ``Omega * r_w``.
    * turntable speed (joint ``turntable_joint``): turntable rotation relative to the
      frame about +z [rad/s], counter-clockwise positive.

Torque commands (motor shaft, before the gears)
    * wheel torque ``Gamma_w`` [N*m, pitch-motor shaft]: positive accelerates the wheel
      forward relative to the frame; ``pitch_gear_ratio * Gamma_w`` (72:1) acts on the
      wheel about +y, the frame receives the reaction ``-72 * Gamma_w``.
    * turntable torque ``Gamma`` [N*m, yaw-motor shaft]: ``n_t * Gamma`` (n_t = 25) acts on
      the FRAME about +z (positive turns the frame counter-clockwise); the turntable
      receives ``-n_t * Gamma``.

With these conventions the lateral model of eq 4.84-4.85 holds with the numbers of
eq 4.100, B = +131.72:

    A(Omega) = [[0, k1g/m11, k2*Omega/m11], [1, 0, 0], [-I2w*Omega/m22, 0, -f/m22]]
    x = [roll rate, roll, yaw rate],  u = Gamma

Gravity torque about +x is ``+g * sum(m_i h_i) * sin(phi)`` (roll unstable in the positive
direction); in a left turn (``psidot > 0``) at ``Omega > 0`` the centrifugal force and the
wheel's gyroscopic precession both push roll positive (``+k2 * Omega * psidot``).
"""

from __future__ import annotations

__all__ = ['WHEEL_JOINT', 'TURNTABLE_JOINT', 'ROLL_AXIS', 'PITCH_AXIS', 'YAW_AXIS']

#: ``sensor_msgs/JointState`` name of the wheel joint (wheel relative to frame, about +y).
WHEEL_JOINT = 'wheel_joint'
#: ``sensor_msgs/JointState`` name of the turntable joint (turntable relative to frame, +z).
TURNTABLE_JOINT = 'turntable_joint'

#: Body axes (REP 103) about which roll, pitch and heading are positive.
ROLL_AXIS = (1.0, 0.0, 0.0)
PITCH_AXIS = (0.0, 1.0, 0.0)
YAW_AXIS = (0.0, 0.0, 1.0)
