"""The view's ROS messages: built once, read back by an independent reader (rosbags)."""

from __future__ import annotations

from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore

from unicycle_model.environment import Environment, Push, Region
from unicycle_model.signals import Measurement, TruthState
from unicycle_scenario import topics as T
from unicycle_viz.view import RobotView
from unicycle_viz.view_messages import ViewMessages

PERIOD_NS = 54_945_055
STORE = get_typestore(Stores.ROS2_JAZZY)


def _read(msg, type_name):
    return STORE.deserialize_cdr(bytes(serialize_message(msg)), type_name)


def _canonical(msg, topic):
    """The message's CDR with zero padding (rosbags): rclpy's serializer leaves padding
    bytes as its fresh buffer held them (tools/bag_digest.py hashes bags likewise)."""
    return bytes(STORE.serialize_cdr(_read(msg, T.TOPIC_TYPES[topic]), T.TOPIC_TYPES[topic]))


def _view(robot):
    env = Environment(ground_map=(Region('rubber_mat', x_min=11.0),),
                      events=(Push(t=0.0, duration=1.0, lateral_force=60.0, height=0.9),))
    return ViewMessages(RobotView(robot, env, PERIOD_NS * 1e-9, initial_heading=0.1))


def test_every_step_message_is_stamped_t_k_and_framed_as_rep_105(robot):
    view = _view(robot)
    meas = Measurement(0.0, 0.0, 0.01, 0.0, 0.0, 3.3, 0.0)
    for k in range(3):
        out = view.step(k * PERIOD_NS, k * PERIOD_NS * 1e-9, meas,
                        TruthState(x=0.1 * k, heading=0.05, roll=0.02), 0.2)
    assert set(out) == {T.TF, T.ODOM, T.MARKERS}
    stamp = (2 * PERIOD_NS // 10**9, 2 * PERIOD_NS % 10**9)
    tf = _read(out[T.TF], 'tf2_msgs/msg/TFMessage')
    assert [(t.header.frame_id, t.child_frame_id) for t in tf.transforms] == [
        ('odom', 'base_footprint'), ('base_footprint', 'base_link'),
        ('base_link', 'wheel_link'), ('base_link', 'turntable_link'),
        ('odom', 'base_footprint_estimate')]
    assert {(t.header.stamp.sec, t.header.stamp.nanosec) for t in tf.transforms} == {stamp}
    assert tf.transforms[0].transform.translation.x == 0.2
    odom = _read(out[T.ODOM], 'nav_msgs/msg/Odometry')
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_footprint_estimate')
    assert (odom.header.stamp.sec, odom.header.stamp.nanosec) == stamp
    assert odom.twist.twist.linear.x > 0.0 and odom.twist.twist.angular.z == 0.01
    markers = _read(out[T.MARKERS], 'visualization_msgs/msg/MarkerArray').markers
    assert {m.ns for m in markers} == {'path', 'path_estimate', 'setpoint', 'push'}
    assert all(m.header.frame_id == 'odom' for m in markers)


def test_the_latched_messages_are_the_urdf_and_its_fixed_joint(robot):
    view = _view(robot)
    out = view.latched(0)
    desc = _read(out[T.ROBOT_DESCRIPTION], 'std_msgs/msg/String')
    assert desc.data == view.view.urdf and '<robot name="unicycle">' in desc.data
    static = _read(out[T.TF_STATIC], 'tf2_msgs/msg/TFMessage')
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == [
        ('base_link', 'imu_link')]


def test_two_views_of_the_same_steps_give_the_same_bytes(robot):
    a, b = _view(robot), _view(robot)
    meas = Measurement(0.01, -0.02, 0.03, 0.0, 0.0, 3.0, 0.1)
    for k in range(40):
        truth = TruthState(x=0.1 * k, y=0.01 * k, heading=0.01 * k, wheel_angle=0.2 * k)
        ma = a.step(k * PERIOD_NS, k * PERIOD_NS * 1e-9, meas, truth, 0.3)
        mb = b.step(k * PERIOD_NS, k * PERIOD_NS * 1e-9, meas, truth, 0.3)
        assert {t: _canonical(m, t) for t, m in ma.items()} == \
            {t: _canonical(m, t) for t, m in mb.items()}
