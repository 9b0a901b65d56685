"""Fields read from serialized (CDR) messages without deserializing them.

The one reader of stamps on the wire: the header stamp a stamped message (or
``rosgraph_msgs/Clock``) starts with, or its first element's when it starts with a sequence
of stamped messages (``/tf``, markers), for the recorder's log times and the step nodes' fast
path; and the fields a step node uses from ``Imu`` / ``JointState``.  rclpy turns every
received message into a Python object -- for ``sensor_msgs/Imu`` a header, a time, a
quaternion, three vectors and three numpy covariance arrays, ≈ 28 µs; ``JointState`` ≈
16 µs -- of which a controller uses seven doubles.  Subscribing with ``raw=True`` and
reading those doubles here costs ≈ 2 µs.  The values are the same doubles bit for bit (no
conversion happens).

Layout (OMG CDR, XCDR1, as rmw_fastrtps and rmw_cyclonedds serialize ROS 2 messages): a
4-byte encapsulation header (``0x00 0x01``: little endian, ``0x00 0x00``: big endian),
then the payload, every primitive aligned to its size relative to the payload's start;
a stamp is ``int32 sec, uint32 nanosec``; a string is ``uint32`` length (terminating NUL
included) + bytes; a sequence is ``uint32`` count + elements.

One acceptance rule for every reader here: plain CDR only.  Anything else (XCDR2 or an
unknown encapsulation, truncated bytes, ``nanosec`` ≥ 1e9, a negative time) gives ``None``
-- never a guess: the caller then deserializes with rclpy (same values, slower) or, in the
recorder, logs the message at its receive time.  Pure Python, no ROS import.
"""

from __future__ import annotations

import struct

__all__ = ['stamp_ns', 'first_element_stamp_ns', 'imu_fields', 'joint_velocities',
           'joint_state_size']

_LE = (struct.Struct('<iI'), struct.Struct('<I'), struct.Struct('<4d'), struct.Struct('<3d'),
       struct.Struct('<2d'))
_BE = (struct.Struct('>iI'), struct.Struct('>I'), struct.Struct('>4d'), struct.Struct('>3d'),
       struct.Struct('>2d'))
_HEAD = 4            # encapsulation header [bytes]
_COV = 9 * 8         # a 3x3 covariance [bytes]


def _order(data: bytes | bytearray | memoryview) -> tuple[struct.Struct, ...] | None:
    """The structs of the byte order of plain-CDR ``data`` (``None``: not plain CDR, or too
    short to hold a stamp)."""
    if len(data) < _HEAD + 8 or data[0] != 0 or data[1] > 1:
        return None
    return _LE if data[1] == 1 else _BE


def _align(off: int, n: int) -> int:
    """``off`` (payload-relative) rounded up to a multiple of ``n``."""
    return off + (-off) % n


def _after_header(data: bytes, s: tuple[struct.Struct, ...]) -> int | None:
    """Payload offset just after ``std_msgs/Header`` (stamp, frame_id)."""
    if len(data) < _HEAD + 12:
        return None
    (length,) = s[1].unpack_from(data, _HEAD + 8)
    end = 12 + length
    return end if length >= 1 and _HEAD + end <= len(data) else None


def stamp_ns(data: bytes | bytearray | memoryview) -> int | None:
    """The stamp [ns] a serialized message starts with: the header stamp of a stamped
    message, the time of ``rosgraph_msgs/Clock`` (``None``: not plain CDR, too short,
    ``nanosec`` ≥ 1e9 or a negative time)."""
    s = _order(data)
    if s is None:
        return None
    sec: int
    nanosec: int
    sec, nanosec = s[0].unpack_from(data, _HEAD)
    if nanosec >= 1_000_000_000 or sec < 0:
        return None
    return sec * 1_000_000_000 + nanosec


def first_element_stamp_ns(data: bytes | bytearray | memoryview) -> int | None:
    """The stamp [ns] of the first element of the sequence a serialized message starts
    with, when its elements start with a header (``tf2_msgs/TFMessage``,
    ``visualization_msgs/MarkerArray``); ``None`` for an empty sequence and as
    :func:`stamp_ns`."""
    s = _order(data)
    if s is None or len(data) < _HEAD + 12:
        return None
    (count,) = s[1].unpack_from(data, _HEAD)
    if count < 1:
        return None
    sec: int
    nanosec: int
    sec, nanosec = s[0].unpack_from(data, _HEAD + 4)
    if nanosec >= 1_000_000_000 or sec < 0:
        return None
    return sec * 1_000_000_000 + nanosec


def imu_fields(data: bytes) -> tuple[float, float, float, float, float, float, float] | None:
    """``(q.w, q.x, q.y, q.z, ω.x, ω.y, ω.z)`` of a serialized ``sensor_msgs/Imu``
    (orientation quaternion, angular velocity [rad/s]); ``None`` when not plain CDR or
    truncated."""
    s = _order(data)
    if s is None:
        return None
    off = _after_header(data, s)
    if off is None:
        return None
    q = _align(off, 8)               # orientation: x, y, z, w
    w = q + 32 + _COV                # angular_velocity after orientation_covariance
    if _HEAD + w + 2 * (24 + _COV) > len(data):    # + linear_acceleration and covariances
        return None
    x, y, z, qw = s[2].unpack_from(data, _HEAD + q)
    wx, wy, wz = s[3].unpack_from(data, _HEAD + w)
    return qw, x, y, z, wx, wy, wz


def joint_velocities(data: bytes) -> tuple[list[bytes], tuple[float, ...]] | None:
    """``(names, velocities)`` of a serialized ``sensor_msgs/JointState`` (names as raw
    bytes without the NUL, velocities [rad/s]); ``None`` when not plain CDR or truncated."""
    parsed = _joint_state(data)
    return None if parsed is None else parsed[:2]


def joint_state_size(data: bytes) -> int | None:
    """Where a serialized ``sensor_msgs/JointState`` ends [bytes, the encapsulation header
    included]: bytes after it are not the message's (rclpy's serializer leaves alignment
    room after an empty trailing sequence of doubles); ``None`` when not plain CDR or
    truncated."""
    parsed = _joint_state(data)
    return None if parsed is None else parsed[2]


def _joint_state(data: bytes) -> tuple[list[bytes], tuple[float, ...], int] | None:
    s = _order(data)
    if s is None:
        return None
    off = _after_header(data, s)
    if off is None:
        return None
    n = len(data) - _HEAD
    u32 = s[1]
    try:
        off = _align(off, 4)
        (count,) = u32.unpack_from(data, _HEAD + off)
        off += 4
        names = []
        for _ in range(count):
            off = _align(off, 4)
            (length,) = u32.unpack_from(data, _HEAD + off)
            if length < 1 or off + 4 + length > n:
                return None
            names.append(data[_HEAD + off + 4:_HEAD + off + 3 + length])
            off += 4 + length
        off = _align(off, 4)                       # position: count, doubles
        (count,) = u32.unpack_from(data, _HEAD + off)
        off += 4
        if count:
            off = _align(off, 8) + 8 * count
        off = _align(off, 4)                       # velocity
        (count,) = u32.unpack_from(data, _HEAD + off)
        off += 4
        if count:
            off = _align(off, 8)
        if off + 8 * count > n:
            return None
        vel = s[4].unpack_from(data, _HEAD + off) if count == 2 else \
            struct.unpack_from(('<' if s is _LE else '>') + f'{count}d', data, _HEAD + off)
        off = _align(off + 8 * count, 4)          # effort: the message must end after it
        (count,) = u32.unpack_from(data, _HEAD + off)
        off += 4
        end = (_align(off, 8) if count else off) + 8 * count
        if end > n:
            return None
    except struct.error:
        return None
    return names, vel, _HEAD + end
