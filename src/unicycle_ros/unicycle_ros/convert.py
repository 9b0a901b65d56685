"""Conversions between the cores' signals and ROS messages.

``sensor_msgs/Imu`` convention (documented here once): ``angular_velocity`` holds the
three rate gyros in the body frame (REP 103); ``orientation`` holds roll and pitch from the
vertical gyro as a quaternion with yaw set to 0 (the robot has no yaw-angle sensor).
``orientation_covariance`` carries the vertical gyro's variance for roll and pitch and
:data:`YAW_UNKNOWN_VARIANCE` (1e9 rad²) for yaw, meaning "yaw unknown"; the REP 145
marker ``orientation_covariance[0] = -1`` is not used, since it would say that roll and
pitch are absent too.
``linear_acceleration`` is not measured: ``linear_acceleration_covariance[0] = -1``.

``sensor_msgs/JointState``: ``name = ['wheel_joint', 'turntable_joint']``, ``velocity``
from the tachometers [rad/s] (relative to the frame); ``position`` and ``effort`` empty.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from sensor_msgs.msg import Imu, JointState

# message -> core input: pure, shared with the tools that re-drive cores from bags
from unicycle_lockstep.step_inputs import JOINT_NAMES
from unicycle_model.attitude import roll_pitch_to_quaternion
from unicycle_model.signals import Measurement, Setpoint, TruthState
from unicycle_msgs.msg import PlantTruth, TorqueCommand
from unicycle_msgs.msg import Setpoint as SetpointMsg

__all__ = ['YAW_UNKNOWN_VARIANCE', 'to_time', 'from_time', 'measurement_to_msgs', 'truth_to_msg',
           'truth_from_msg', 'setpoint_to_msg', 'torque_msg', 'set_stamp',
           'refill_measurement_msgs', 'refill_torque_msg', 'refill_truth_msg']

YAW_UNKNOWN_VARIANCE = 1e9
_TRUTH_FIELDS = tuple(TruthState.__dataclass_fields__)


def to_time(stamp_ns: int) -> Time:
    """``builtin_interfaces/Time`` of a stamp [ns]."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def set_stamp(t: Time, stamp_ns: int) -> None:
    """Set a ``builtin_interfaces/Time`` in place to a stamp [ns]."""
    t.sec, t.nanosec = divmod(stamp_ns, 1_000_000_000)


def from_time(t: Time) -> int:
    """Stamp [ns] of a ``builtin_interfaces/Time``."""
    return t.sec * 1_000_000_000 + t.nanosec


def measurement_to_msgs(m: Measurement, stamp_ns: int, roll_pitch_variance: float,
                        rate_variance: float, frame_id: str = 'base_link'
                        ) -> tuple[Imu, JointState]:
    """The ``Imu`` and ``JointState`` messages of one measurement."""
    stamp = to_time(stamp_ns)
    imu = Imu()
    imu.header.stamp = stamp
    imu.header.frame_id = frame_id
    q = imu.orientation
    q.w, q.x, q.y, q.z = roll_pitch_to_quaternion(m.roll, m.pitch)
    imu.orientation_covariance = [roll_pitch_variance, 0.0, 0.0, 0.0, roll_pitch_variance, 0.0,
                                  0.0, 0.0, YAW_UNKNOWN_VARIANCE]
    imu.angular_velocity.x = m.roll_rate
    imu.angular_velocity.y = m.pitch_rate
    imu.angular_velocity.z = m.yaw_rate
    imu.angular_velocity_covariance = [rate_variance, 0.0, 0.0, 0.0, rate_variance, 0.0,
                                       0.0, 0.0, rate_variance]
    imu.linear_acceleration_covariance = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    js = JointState()
    js.header.stamp = stamp
    js.name = JOINT_NAMES
    js.velocity = [m.wheel_speed, m.turntable_speed]
    return imu, js


def refill_measurement_msgs(imu: Imu, js: JointState, m: Measurement, stamp_ns: int) -> None:
    """Refill messages made by :func:`measurement_to_msgs` with another measurement and
    stamp (the constant fields -- frame, covariances, joint names -- stay): the same
    messages as :func:`measurement_to_msgs` makes, without allocating them each step."""
    set_stamp(imu.header.stamp, stamp_ns)
    set_stamp(js.header.stamp, stamp_ns)
    q = imu.orientation
    q.w, q.x, q.y, q.z = roll_pitch_to_quaternion(m.roll, m.pitch)
    w = imu.angular_velocity
    w.x, w.y, w.z = m.roll_rate, m.pitch_rate, m.yaw_rate
    js.velocity = [m.wheel_speed, m.turntable_speed]


def refill_truth_msg(msg: PlantTruth, s: TruthState, stamp_ns: int) -> None:
    """Refill a message made by :func:`truth_to_msg` (every field of the state)."""
    set_stamp(msg.header.stamp, stamp_ns)
    for name in _TRUTH_FIELDS:
        setattr(msg, name, getattr(s, name))


def truth_to_msg(s: TruthState, stamp_ns: int, run_id: int = 0) -> PlantTruth:
    """``PlantTruth`` of a truth state (``run_id``: the run's ``graph.run_id``)."""
    msg = PlantTruth()
    msg.run_id = run_id
    msg.header.stamp = to_time(stamp_ns)
    msg.header.frame_id = 'world'
    for name in _TRUTH_FIELDS:
        setattr(msg, name, getattr(s, name))
    return msg


def truth_from_msg(msg: PlantTruth) -> TruthState:
    """Truth state of a ``PlantTruth``."""
    return TruthState(**{name: getattr(msg, name) for name in _TRUTH_FIELDS})


def setpoint_to_msg(sp: Setpoint, stamp_ns: int, run_id: int = 0) -> SetpointMsg:
    """``unicycle_msgs/Setpoint`` of a setpoint (``run_id``: the run's ``graph.run_id``)."""
    msg = SetpointMsg()
    msg.run_id = run_id
    msg.header.stamp = to_time(stamp_ns)
    msg.wheel_speed = sp.wheel_speed
    msg.heading = sp.heading
    return msg


def torque_msg(torque: float, stamp_ns: int, saturated: bool = False,
               run_id: int = 0) -> TorqueCommand:
    """``unicycle_msgs/TorqueCommand`` [N*m, motor shaft] (``run_id``: the run's
    ``graph.run_id``)."""
    msg = TorqueCommand()
    msg.run_id = run_id
    msg.header.stamp = to_time(stamp_ns)
    msg.torque = torque
    msg.saturated = saturated
    return msg


def refill_torque_msg(msg: TorqueCommand, torque: float, stamp_ns: int,
                      saturated: bool = False) -> TorqueCommand:
    """Refill a message made by :func:`torque_msg` (its other fields stay); returns it."""
    set_stamp(msg.header.stamp, stamp_ns)
    msg.torque = torque
    msg.saturated = saturated
    return msg
