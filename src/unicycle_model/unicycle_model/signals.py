"""Signals exchanged by the cores: what the sensors give, what the operator asks, the truth.

Plain frozen dataclasses of floats (SI units, radians), so cores stay free of ROS.  The
node wrappers convert them to and from ``sensor_msgs/Imu``, ``sensor_msgs/JointState``,
``unicycle_msgs/Setpoint`` and ``unicycle_msgs/PlantTruth``.  Sign conventions are those
of :mod:`unicycle_model.conventions`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

__all__ = ['Measurement', 'Setpoint', 'TruthState', 'all_finite']


#: field names of each signal dataclass seen by :func:`all_finite` (``dataclasses.fields``
#: costs a few µs a call, and the compensator checks every step's measurement)
_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


def all_finite(obj: object) -> bool:
    """``True`` when every float field of a signal dataclass is finite."""
    names = _FIELD_NAMES.get(type(obj))
    if names is None:
        names = _FIELD_NAMES[type(obj)] = tuple(
            f.name for f in fields(obj))  # type: ignore[arg-type]
    isfinite = math.isfinite
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, float) and not isfinite(value):
            return False
    return True


@dataclass(frozen=True, slots=True)
class Measurement:
    """The seven measured states at one sample (after filters, noise, quantization, A/D).

    :param roll_rate: roll rate gyro [rad/s]
    :param pitch_rate: pitch rate gyro [rad/s]
    :param yaw_rate: yaw rate gyro [rad/s] (carries the drifting bias)
    :param roll: vertical gyro roll angle [rad]
    :param pitch: vertical gyro pitch angle [rad]
    :param wheel_speed: pitch-motor tachometer, wheel speed relative to the frame [rad/s]
    :param turntable_speed: yaw-motor tachometer, turntable speed relative to the frame [rad/s]
    """

    roll_rate: float
    pitch_rate: float
    yaw_rate: float
    roll: float
    pitch: float
    wheel_speed: float
    turntable_speed: float


@dataclass(frozen=True, slots=True)
class Setpoint:
    """Operator setpoint: wheel speed [rad/s] and heading [rad] (CCW positive)."""

    wheel_speed: float
    heading: float


@dataclass(frozen=True, slots=True)
class TruthState:
    """True state of the emulated robot; mirrors ``unicycle_msgs/PlantTruth`` field by field."""

    roll: float = 0.0
    pitch: float = 0.0
    heading: float = 0.0
    roll_rate: float = 0.0
    pitch_rate: float = 0.0
    yaw_rate: float = 0.0
    wheel_angle: float = 0.0
    wheel_speed: float = 0.0
    turntable_angle: float = 0.0
    turntable_speed: float = 0.0
    x: float = 0.0
    y: float = 0.0
    wheel_torque: float = 0.0
    turntable_torque: float = 0.0
    yaw_friction_torque: float = 0.0
    turntable_friction_torque: float = 0.0
    yaw_gyro_bias: float = 0.0
    yaw_stuck: bool = False
    surface: str = ''
    wheel_saturated: bool = False
    turntable_saturated: bool = False
    fallen: bool = False
    turntable_overspeed: bool = False
    adc_wheel_saturated: bool = False
    adc_turntable_saturated: bool = False
