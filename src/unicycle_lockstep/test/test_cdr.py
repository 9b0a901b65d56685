"""The raw CDR reader gives exactly what rclpy's deserialization gives (or declines)."""

import math
import random
import struct

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

from unicycle_lockstep import cdr
from unicycle_lockstep.step_inputs import measurement_from_cdr, measurement_from_msgs
from unicycle_model.signals import Measurement
from unicycle_ros import convert


def _random_imu(rng: random.Random) -> Imu:
    imu = Imu()
    imu.header.stamp.sec = rng.randrange(0, 2**31)
    imu.header.stamp.nanosec = rng.randrange(0, 10**9)
    imu.header.frame_id = 'f' * rng.randrange(0, 19)
    o = imu.orientation
    o.x, o.y, o.z, o.w = (rng.uniform(-1, 1) for _ in range(4))
    imu.orientation_covariance = [rng.random() for _ in range(9)]
    w = imu.angular_velocity
    w.x, w.y, w.z = (rng.uniform(-1e3, 1e3) for _ in range(3))
    imu.linear_acceleration.x = rng.random()
    return imu


def _random_joint_state(rng: random.Random) -> JointState:
    js = JointState()
    js.header.stamp.sec = rng.randrange(0, 2**31)
    js.header.frame_id = 'b' * rng.randrange(0, 9)
    js.name = ['j' * rng.randrange(0, 14) for _ in range(rng.randrange(0, 4))]
    js.position = [rng.random() for _ in range(rng.randrange(0, 3))]
    js.velocity = [rng.uniform(-50, 50) for _ in range(rng.randrange(0, 4))]
    js.effort = [rng.random() for _ in range(rng.randrange(0, 3))]
    return js


def test_imu_fields_equal_deserialized_ones_bit_for_bit_for_any_frame_id():
    rng = random.Random(13)
    for _ in range(300):
        data = serialize_message(_random_imu(rng))
        back = deserialize_message(data, Imu)
        o, w = back.orientation, back.angular_velocity
        assert cdr.imu_fields(data) == (o.w, o.x, o.y, o.z, w.x, w.y, w.z)
        assert cdr.stamp_ns(data) == back.header.stamp.sec * 10**9 + back.header.stamp.nanosec


def test_joint_velocities_equal_deserialized_ones_for_any_names_and_lengths():
    rng = random.Random(7)
    for _ in range(300):
        data = serialize_message(_random_joint_state(rng))
        back = deserialize_message(data, JointState)
        names, vel = cdr.joint_velocities(data)
        assert [n.decode() for n in names] == list(back.name)
        assert list(vel) == list(back.velocity)


def test_measurement_from_cdr_is_measurement_from_msgs():
    m = Measurement(0.1, -0.2, 0.3, 0.05, -0.04, 3.3, -7.0)
    imu, js = convert.measurement_to_msgs(m, 54_945_055 * 728, 1e-6, 4e-6)
    raw = measurement_from_cdr(serialize_message(imu), serialize_message(js))
    assert raw == measurement_from_msgs(imu, js)
    swapped = JointState(name=['turntable_joint', 'wheel_joint'], velocity=[2.0, 1.0])
    raw = measurement_from_cdr(serialize_message(imu), serialize_message(swapped))
    assert (raw.wheel_speed, raw.turntable_speed) == (1.0, 2.0)
    with pytest.raises(ValueError, match='wheel_joint'):
        measurement_from_cdr(serialize_message(imu),
                             serialize_message(JointState(name=['x'], velocity=[1.0])))


def test_non_finite_values_pass_through_unchanged_for_the_node_to_refuse():
    imu = Imu()
    imu.angular_velocity.x = math.nan
    imu.orientation.w = math.inf
    q = cdr.imu_fields(serialize_message(imu))
    assert math.isnan(q[4]) and q[0] == math.inf


def test_truncated_or_foreign_encodings_are_declined_not_guessed():
    imu = serialize_message(_random_imu(random.Random(1)))
    js = serialize_message(JointState(name=['wheel_joint', 'turntable_joint'],
                                      velocity=[1.0, 2.0]))
    for cut in (0, 3, 10, 20, len(imu) - 1):
        assert cdr.imu_fields(imu[:cut]) is None
    for cut in (0, 11, 30, 70, 86):    # inside the names, the velocities, the effort count
        assert cdr.joint_velocities(js[:cut]) is None
    xcdr2 = bytes([0, 7]) + imu[2:]          # XCDR2 (other alignment): declined
    assert cdr.imu_fields(xcdr2) is None and cdr.stamp_ns(xcdr2) is None
    assert measurement_from_cdr(xcdr2, js) is None
    huge = bytearray(js)
    struct.pack_into('<I', huge, 4 + 12 + 8, 10**9)       # absurd name count
    assert cdr.joint_velocities(bytes(huge)) is None


def test_big_endian_cdr_is_read_too():
    # header (sec 3, nanosec 5, frame_id ''), orientation (x, y, z, w), covariance, rates
    payload = struct.pack('>iII', 3, 5, 1) + b'\0' + b'\0' * 3 + struct.pack('>4d', 0.1, 0.2,
                                                                             0.3, 0.9)
    payload += struct.pack('>9d', *range(9)) + struct.pack('>3d', 1.5, -2.5, 3.5)
    payload += struct.pack('>21d', *range(21))      # linear acceleration and covariances
    data = b'\x00\x00\x00\x00' + payload
    assert cdr.imu_fields(data) == (0.9, 0.1, 0.2, 0.3, 1.5, -2.5, 3.5)
    assert cdr.stamp_ns(data) == 3 * 10**9 + 5


def test_the_step_node_s_finite_check_covers_every_measurement_field():
    import dataclasses

    from unicycle_model.signals import all_finite
    from unicycle_ros.step_node import _finite

    names = [f.name for f in dataclasses.fields(Measurement)]
    ok = Measurement(*([0.5] * len(names)))
    assert _finite(ok) and all_finite(ok)
    for name in names:
        for bad in (math.nan, math.inf, -math.inf):
            m = dataclasses.replace(ok, **{name: bad})
            assert _finite(m) is False and all_finite(m) is False, name
