"""Roll and pitch as a quaternion (ZYX Euler angles with yaw = 0), both ways.

The plant's vertical gyro angles travel in ``sensor_msgs/Imu.orientation``.  The
in-process runner passes the measurement through the same encoding, so that an
in-process run and a graph run of the same scenario see bit-identical inputs.
"""

from __future__ import annotations

import math

__all__ = ['roll_pitch_to_quaternion', 'quaternion_to_roll_pitch', 'roll_pitch_roundtrip']


def roll_pitch_to_quaternion(roll: float, pitch: float) -> tuple[float, float, float, float]:
    """Quaternion ``(w, x, y, z)`` of q_yaw(0)·q_pitch·q_roll (REP 103 ZYX) [rad in]."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    return cr * cp, sr * cp, cr * sp, -sr * sp


def quaternion_to_roll_pitch(w: float, x: float, y: float, z: float) -> tuple[float, float]:
    """Roll and pitch [rad] of a quaternion (yaw ignored); NaN in gives NaN out."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sinp = 2.0 * (w * y - z * x)
    pitch = math.asin(max(-1.0, min(1.0, sinp))) if math.isfinite(sinp) else math.nan
    return roll, pitch


def roll_pitch_roundtrip(roll: float, pitch: float) -> tuple[float, float]:
    """Roll and pitch after encoding to a quaternion and back (as over the graph)."""
    return quaternion_to_roll_pitch(*roll_pitch_to_quaternion(roll, pitch))
