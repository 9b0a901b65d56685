"""The stamp read from the raw CDR bytes equals the message's header stamp."""

from __future__ import annotations

import struct

from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from unicycle_lockstep.cdr import stamp_ns


def test_header_and_clock_stamps():
    imu = Imu()
    imu.header.stamp.sec, imu.header.stamp.nanosec = 12, 345_678_901
    imu.header.frame_id = 'base_link'
    assert stamp_ns(serialize_message(imu)) == 12_345_678_901
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = 2**31 - 1, 999_999_999
    assert stamp_ns(serialize_message(clock)) == (2**31 - 1) * 10**9 + 999_999_999


def test_big_endian_and_invalid():
    be = b'\x00\x00\x00\x00' + struct.pack('>iI', 3, 5)
    assert stamp_ns(be) == 3_000_000_005
    le = b'\x00\x01\x00\x00' + struct.pack('<iI', 3, 5)
    assert stamp_ns(le) == 3_000_000_005
    assert stamp_ns(b'\x00\x01\x00\x00\x01') is None                       # short
    assert stamp_ns(b'\x00\x01\x00\x00' + struct.pack('<iI', 1, 10**9)) is None
    assert stamp_ns(b'\x00\x01\x00\x00' + struct.pack('<iI', -1, 0)) is None
    assert stamp_ns(b'\x07\x01\x00\x00' + struct.pack('<iI', 1, 0)) is None  # bad kind


def test_first_element_stamp_of_a_tf_message_and_a_marker_array():
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import Marker, MarkerArray

    from unicycle_lockstep.cdr import first_element_stamp_ns

    first, second = TransformStamped(), TransformStamped()
    first.header.stamp.sec, first.header.stamp.nanosec = 7, 54_945_055
    second.header.stamp.sec = 99
    assert first_element_stamp_ns(serialize_message(TFMessage(transforms=[first, second]))) \
        == 7_054_945_055
    marker = Marker()
    marker.header.stamp.sec, marker.header.stamp.nanosec = 3, 1
    assert first_element_stamp_ns(serialize_message(MarkerArray(markers=[marker]))) \
        == 3_000_000_001
    assert first_element_stamp_ns(serialize_message(TFMessage())) is None      # empty
    assert first_element_stamp_ns(b'\x00\x01\x00\x00' + struct.pack('<IiI', 1, 1, 10**9)) \
        is None
