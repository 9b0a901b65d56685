"""Every topic of the graph has a QoS profile, by its class."""

import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from unicycle_ros.qos import QOS, SETPOINT_QOS, STREAM_QOS, qos_for
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, QOS_CLASS


def test_every_qos_class_and_every_graph_topic_has_a_profile():
    assert set(QOS) == set(QOS_CLASS.values())
    for topic in DEFAULT_GRAPH.topics():
        assert qos_for(topic).reliability == ReliabilityPolicy.RELIABLE   # lockstep: no loss
    assert qos_for(T.SETPOINT) is SETPOINT_QOS
    assert qos_for(T.SETPOINT).durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert qos_for(T.WHEEL_TORQUE_CMD) is STREAM_QOS


def test_a_topic_outside_the_graph_is_named():
    with pytest.raises(KeyError, match='chatter'):
        qos_for('chatter')
