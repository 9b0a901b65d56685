"""Message conversion: measurement <-> Imu/JointState, truth, setpoints, stamps."""

import math

import pytest
from sensor_msgs.msg import JointState

from unicycle_lockstep.step_inputs import measurement_from_msgs, setpoint_from_msg
from unicycle_model.attitude import roll_pitch_roundtrip
from unicycle_model.signals import Measurement, Setpoint, TruthState
from unicycle_ros import convert


def test_stamp_roundtrip_is_exact_on_the_lockstep_grid():
    for k in (0, 1, 18, 728, 10**6):
        ns = k * 54_945_055
        assert convert.from_time(convert.to_time(ns)) == ns


def test_measurement_roundtrip_through_imu_and_joint_state():
    m = Measurement(0.1, -0.2, 0.3, 0.05, -0.04, 3.3, -7.0)
    imu, js = convert.measurement_to_msgs(m, 54_945_055, 1e-6, 4e-6)
    back = measurement_from_msgs(imu, js)
    assert (back.roll_rate, back.pitch_rate, back.yaw_rate) == (0.1, -0.2, 0.3)
    assert (back.wheel_speed, back.turntable_speed) == (3.3, -7.0)
    assert back.roll == pytest.approx(0.05, abs=1e-15)
    assert back.pitch == pytest.approx(-0.04, abs=1e-15)
    # bit-identical to the in-process path
    assert (back.roll, back.pitch) == roll_pitch_roundtrip(0.05, -0.04)
    assert imu.orientation_covariance[8] == convert.YAW_UNKNOWN_VARIANCE
    assert list(js.name) == ['wheel_joint', 'turntable_joint']


def test_roll_positive_is_rotation_about_plus_x():
    imu, js = convert.measurement_to_msgs(Measurement(0, 0, 0, 0.3, 0, 0, 0), 0, 0, 0)
    q = imu.orientation
    assert q.x == pytest.approx(math.sin(0.15)) and q.y == 0.0 and q.z == 0.0


def test_joint_state_with_other_order_or_missing_joints():
    imu, _ = convert.measurement_to_msgs(Measurement(0, 0, 0, 0, 0, 0, 0), 0, 0, 0)
    js = JointState(name=['turntable_joint', 'wheel_joint'], velocity=[2.0, 1.0])
    m = measurement_from_msgs(imu, js)
    assert (m.wheel_speed, m.turntable_speed) == (1.0, 2.0)
    with pytest.raises(ValueError, match='wheel_joint'):
        measurement_from_msgs(imu, JointState(name=['x'], velocity=[1.0]))


def test_truth_and_setpoint_roundtrip():
    s = TruthState(roll=0.1, yaw_rate=-0.2, x=3.0, surface='tile', fallen=True)
    assert convert.truth_from_msg(convert.truth_to_msg(s, 5)) == s
    msg = convert.setpoint_to_msg(Setpoint(3.3, 0.349), 7)
    assert setpoint_from_msg(msg) == Setpoint(3.3, 0.349)
    assert convert.from_time(msg.header.stamp) == 7
