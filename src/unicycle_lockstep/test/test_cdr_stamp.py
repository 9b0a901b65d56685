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


def test_the_first_element_stamp_of_a_sequence_of_stamped_messages():
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import Marker, MarkerArray

    from unicycle_lockstep.cdr import first_element_stamp_ns
    tf = TFMessage(transforms=[TransformStamped(), TransformStamped()])
    tf.transforms[0].header.stamp.sec, tf.transforms[0].header.stamp.nanosec = 7, 54_945_055
    tf.transforms[0].header.frame_id = 'odom'
    assert first_element_stamp_ns(serialize_message(tf)) == 7_054_945_055
    markers = MarkerArray(markers=[Marker()])
    markers.markers[0].header.stamp.sec = 3
    assert first_element_stamp_ns(serialize_message(markers)) == 3_000_000_000
    assert first_element_stamp_ns(serialize_message(TFMessage())) is None      # empty
    assert first_element_stamp_ns(b'\x00\x01\x00\x00' + struct.pack('<I', 1)) is None
