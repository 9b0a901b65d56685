"""The stamp at the start of a serialized (CDR) message, read without deserializing.

Every stamped message of the graph begins with ``std_msgs/Header`` and
``rosgraph_msgs/Clock`` begins with ``builtin_interfaces/Time``; in both the CDR payload
starts, after the 4-byte encapsulation header, with ``int32 sec, uint32 nanosec``.  The
encapsulation kind's low bit gives the byte order (``0x0001`` CDR little endian,
``0x0000`` big endian; likewise the XCDR2 kinds).  No ROS dependency.
"""

from __future__ import annotations

import struct

__all__ = ['leading_stamp_ns']

_LE = struct.Struct('<iI')
_BE = struct.Struct('>iI')


def leading_stamp_ns(cdr: bytes | bytearray | memoryview) -> int | None:
    """The ``sec, nanosec`` stamp the message starts with, in nanoseconds.

    :param cdr: the serialized message, encapsulation header included
    :returns: the stamp [ns], or ``None`` when the bytes cannot hold a valid stamp (too
        short, unknown encapsulation, nanosec >= 1e9, negative time)
    """
    if len(cdr) < 12 or cdr[0] != 0 or cdr[1] > 0x0b:
        return None
    sec, nanosec = (_LE if cdr[1] & 1 else _BE).unpack_from(cdr, 4)
    if nanosec >= 1_000_000_000 or sec < 0:
        return None
    return sec * 1_000_000_000 + nanosec
