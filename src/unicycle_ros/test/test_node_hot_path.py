"""GraphNode's hot-path measures on a real rclpy node: the node clock set from
the step stamps instead of rclpy's own /clock subscription; one executor call per turn
that ends when the node asks to exit."""

import os
import time

import pytest
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.experimental import EventsExecutor

from unicycle_ros.node import GraphNode, spin_turn
from unicycle_scenario.locate import config_dir

pytestmark = pytest.mark.graph   # a real rclpy context and node: a DDS participant


@pytest.fixture(scope='module', autouse=True)
def ros():
    with pytest.MonkeyPatch.context() as env:
        if 'ROS_AUTOMATIC_DISCOVERY_RANGE' not in os.environ:
            env.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        # config/graph.yaml: use_sim_time true, graph.mode lockstep (every node but the plant)
        rclpy.init(args=['--ros-args', '-r', '__ns:=/hotpath', '--params-file',
                         str(config_dir() / 'graph.yaml')],
                   domain_id=int(os.environ.get('UNICYCLE_TEST_DOMAIN', '92'))
                   + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0')))
        try:
            yield
        finally:
            rclpy.try_shutdown()


def _clock_subs(node):
    """/clock subscriptions of ``node``: rclpy's time source's, and the start-up readiness
    one (``unicycle_lockstep.readiness``: until the first /clock)."""
    return sum(1 for sub in node.subscriptions if sub.topic_name == '/clock')


def test_lockstep_node_drops_rclpy_s_clock_subscription_and_follows_the_step_stamps():
    node = GraphNode('hot_path_clock')
    try:
        assert node.lockstep and node.get_parameter('use_sim_time').value
        source = node._time_source
        assert source._clock_sub is not None      # rclpy's time source subscribed
        before = _clock_subs(node)
        assert node.follow_step_clock()
        assert source._clock_sub is None and _clock_subs(node) == before - 1
        assert '/clock' not in node.matched_counts()   # not reported as an endpoint either
        assert not node.follow_step_clock()       # once only
        node.set_step_time(728 * 54_945_055)
        assert node.get_clock().now().nanoseconds == 728 * 54_945_055
        assert node.get_clock().ros_time_is_active
    finally:
        node.destroy_node()


def test_a_spin_turn_ends_when_the_node_asks_to_exit():
    node = GraphNode('hot_path_spin')
    ex = EventsExecutor()
    ex.add_node(node)
    try:
        node.create_timer(0.05, lambda: node.request_exit(3),       # (sim time stands still)
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        t0 = time.monotonic()
        spin_turn(ex, 'events', node.exit_future, timeout=10.0)
        assert time.monotonic() - t0 < 5.0
        assert node.exit_code == 3 and node.exit_future.result() == 3
        node.request_exit(4)                      # the first code stays
        assert node.exit_code == 3
    finally:
        ex.shutdown()
        node.destroy_node()
