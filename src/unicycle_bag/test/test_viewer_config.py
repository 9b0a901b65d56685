"""The viewer's channels and QoS: every graph topic, its ROS 2 schema, never a brake."""

from __future__ import annotations

import pytest

from unicycle_bag.msg_definitions import message_definition
from unicycle_bag.viewer_config import ViewerParams, stamp_kind, viewer_channels, viewer_qos
from unicycle_model.paramset import ParameterError
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, QOS_CLASS


def test_every_topic_of_the_graph_is_a_channel_with_its_schema():
    channels = viewer_channels(T.resolve)
    assert [c.topic for c in channels] == [T.resolve(t) for t in DEFAULT_GRAPH.topics()]
    for ch in channels:
        assert ch.type == T.TOPIC_TYPES[next(t for t in DEFAULT_GRAPH.topics()
                                             if T.resolve(t) == ch.topic)]
        assert ch.schema == message_definition(ch.type)


def test_volatile_topics_are_best_effort_latched_ones_reliable_transient_local():
    for topic, qos_class in QOS_CLASS.items():
        qos = viewer_qos(qos_class)
        assert qos.history == 'keep_last' and qos.depth == 10
        if topic in (T.ROBOT_DESCRIPTION, T.TF_STATIC, T.SETPOINT):
            assert (qos.reliability, qos.durability) == ('reliable', 'transient_local'), topic
        else:
            assert (qos.reliability, qos.durability) == ('best_effort', 'volatile'), topic
    with pytest.raises(KeyError, match='no_such_class'):
        viewer_qos('no_such_class')


def test_where_each_type_carries_its_time():
    assert stamp_kind('sensor_msgs/msg/Imu') == 'leading'
    assert stamp_kind('rosgraph_msgs/msg/Clock') == 'leading'
    assert stamp_kind('tf2_msgs/msg/TFMessage') == 'first_element'
    assert stamp_kind('visualization_msgs/msg/MarkerArray') == 'first_element'
    assert stamp_kind('std_msgs/msg/String') == ''
    assert stamp_kind('diagnostic_msgs/msg/DiagnosticArray') == 'leading'


def test_port_range_is_checked():
    assert ViewerParams().port == 8765
    with pytest.raises(ParameterError, match='port'):
        ViewerParams(port=70000)
