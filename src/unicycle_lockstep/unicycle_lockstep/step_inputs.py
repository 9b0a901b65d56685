"""How a step node turns its input messages into its core's inputs (pure, no rclpy).

One definition for the step nodes (:class:`~unicycle_ros.step_node.SensorStepNode`) and for
the tools that feed recorded messages to the cores (``redrive``), so that a recorded
``imu`` + ``joint_states`` + ``setpoint`` reach a core exactly as they reached it live.
The functions read message fields by attribute only, so they take the generated rclpy
messages and the messages a bag reader (rosbags) deserializes alike.

* :func:`measurement_from_msgs`: roll and pitch from the ``Imu`` quaternion
  (:func:`unicycle_model.attitude.quaternion_to_roll_pitch`), rates from
  ``angular_velocity``, wheel and turntable speeds [rad/s] from the ``JointState``
  velocities (by joint name when not in the usual order).
* :func:`measurement_from_cdr`: the same from the serialized messages (a step node's raw
  subscriptions, :mod:`unicycle_lockstep.cdr`): the same doubles, without building messages.
* :class:`StepInputs`: the per-node state on top of that -- a non-finite or malformed
  measurement is refused and the last good one (zeros before any) is used; a setpoint is
  validated against ``setpoint_limits`` (:func:`unicycle_model.setpoints.validate_setpoint`)
  with the last accepted one held, starting from (minimum wheel speed, heading 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from unicycle_model.attitude import quaternion_to_roll_pitch
from unicycle_model.setpoints import SetpointLimits, validate_setpoint
from unicycle_model.signals import Measurement, Setpoint, all_finite

from .cdr import imu_fields, joint_velocities

__all__ = ['JOINT_NAMES', 'measurement_from_msgs', 'measurement_from_cdr', 'setpoint_from_msg',
           'StepInputs']

JOINT_NAMES = ['wheel_joint', 'turntable_joint']
_JOINT_BYTES = [n.encode() for n in JOINT_NAMES]


def measurement_from_msgs(imu: Any, js: Any) -> Measurement:
    """The measurement carried by an ``Imu`` and a ``JointState`` (rad, rad/s).

    :raises ValueError: when the joint state lacks the two joints' velocities.
    """
    q = imu.orientation
    roll, pitch = quaternion_to_roll_pitch(q.w, q.x, q.y, q.z)
    names = list(js.name)
    vel = list(js.velocity)
    if names[:2] == JOINT_NAMES and len(vel) >= 2:
        wheel, turntable = vel[0], vel[1]
    else:
        try:
            wheel = vel[names.index('wheel_joint')]
            turntable = vel[names.index('turntable_joint')]
        except (ValueError, IndexError):
            raise ValueError(f'joint_states lacks velocities of {JOINT_NAMES}: names={names}, '
                             f'{len(vel)} velocities') from None
    w = imu.angular_velocity
    return Measurement(roll_rate=float(w.x), pitch_rate=float(w.y), yaw_rate=float(w.z),
                       roll=roll, pitch=pitch, wheel_speed=float(wheel),
                       turntable_speed=float(turntable))


def measurement_from_cdr(imu: bytes, js: bytes) -> Measurement | None:
    """:func:`measurement_from_msgs` of the serialized ``Imu`` and ``JointState``.

    :returns: ``None`` when the bytes are not plain CDR (deserialize them and use
        :func:`measurement_from_msgs`)
    :raises ValueError: when the joint state lacks the two joints' velocities.
    """
    q = imu_fields(imu)
    joints = joint_velocities(js)
    if q is None or joints is None:
        return None
    names, vel = joints
    if names[:2] == _JOINT_BYTES and len(vel) >= 2:
        wheel, turntable = vel[0], vel[1]
    else:
        try:
            wheel = vel[names.index(_JOINT_BYTES[0])]
            turntable = vel[names.index(_JOINT_BYTES[1])]
        except (ValueError, IndexError):
            shown = [n.decode(errors='replace') for n in names]
            raise ValueError(f'joint_states lacks velocities of {JOINT_NAMES}: names={shown}, '
                             f'{len(vel)} velocities') from None
    qw, qx, qy, qz, wx, wy, wz = q
    roll, pitch = quaternion_to_roll_pitch(qw, qx, qy, qz)
    return Measurement(roll_rate=wx, pitch_rate=wy, yaw_rate=wz, roll=roll, pitch=pitch,
                       wheel_speed=wheel, turntable_speed=turntable)


def setpoint_from_msg(msg: Any) -> Setpoint:
    """Setpoint of a ``unicycle_msgs/Setpoint`` (not validated) [rad/s, rad]."""
    return Setpoint(wheel_speed=float(msg.wheel_speed), heading=float(msg.heading))


@dataclass
class StepInputs:
    """A step node's input state: the last good measurement and the last accepted setpoint.

    :param setpoint_limits: the node's ``setpoint_limits.*`` (``None``: the node takes no
        setpoint)
    """

    setpoint_limits: SetpointLimits | None = None
    last_measurement: Measurement | None = None
    last_setpoint: Setpoint | None = None

    def measurement(self, imu: Any, js: Any) -> tuple[Measurement, str | None]:
        """The measurement of this step and the reason it was refused (``None``: accepted);
        a refused one is replaced by the last good one (zeros before any)."""
        try:
            meas = measurement_from_msgs(imu, js)
            if not all_finite(meas):
                raise ValueError(f'non-finite sensor value in {meas}')
        except (ValueError, TypeError, AttributeError) as err:
            if self.last_measurement is None:
                self.last_measurement = Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            return self.last_measurement, f'sensor input refused: {err}'
        self.last_measurement = meas
        return meas, None

    def setpoint(self, msg: Any) -> tuple[Setpoint, str | None]:
        """The validated setpoint of this step and the problem found (``None``: none).

        :raises ValueError: when the node takes no setpoint (``setpoint_limits`` is None)
        """
        if self.setpoint_limits is None:
            raise ValueError('StepInputs: this node takes no setpoint (no setpoint_limits)')
        received = setpoint_from_msg(msg)
        last = self.last_setpoint or Setpoint(self.setpoint_limits.rest_wheel_speed, 0.0)
        sp, problem = validate_setpoint(received, self.setpoint_limits, last)
        self.last_setpoint = sp
        return sp, problem
