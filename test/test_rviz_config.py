"""``config/unicycle.rviz``: valid YAML that shows what the graph publishes.

RViz cannot run here; this checks the file against the one source of the names: the
topics (:mod:`unicycle_scenario.topics`, published by
:data:`~unicycle_scenario.graph.DEFAULT_GRAPH`) with a display of their type and a QoS that
the publisher's (:data:`unicycle_ros.qos.QOS`) matches, and the frames
(:mod:`unicycle_viz.frames`).
"""

from __future__ import annotations

import yaml
from rclpy.qos import DurabilityPolicy

from unicycle_ros.qos import QOS
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, QOS_CLASS
from unicycle_viz import frames as F

from graph_helpers import CONFIG

#: the message type each topic display of the file reads
DISPLAY_TYPES = {'rviz_default_plugins/RobotModel': 'std_msgs/msg/String',
                 'rviz_default_plugins/MarkerArray': 'visualization_msgs/msg/MarkerArray',
                 'rviz_default_plugins/Odometry': 'nav_msgs/msg/Odometry'}


def _config() -> dict:
    doc = yaml.safe_load((CONFIG / 'unicycle.rviz').read_text(encoding='utf-8'))
    assert isinstance(doc, dict)
    return doc['Visualization Manager']


def test_fixed_frame_and_view_are_frames_of_the_robot():
    vm = _config()
    assert vm['Global Options']['Fixed Frame'] == F.ODOM
    assert vm['Views']['Current']['Target Frame'] == F.BASE_FOOTPRINT
    assert vm['Transformation']['Current']['Class'] == 'rviz_default_plugins/TF'


def test_every_display_reads_a_topic_the_graph_publishes_with_its_type_and_qos():
    displays = {d['Class']: d for d in _config()['Displays']}
    assert {'rviz_default_plugins/RobotModel', 'rviz_default_plugins/TF',
            'rviz_default_plugins/MarkerArray', 'rviz_default_plugins/Odometry'} <= set(displays)
    assert displays['rviz_default_plugins/RobotModel']['Description Source'] == 'Topic'
    published = {T.resolve(t): (ty, QOS_CLASS[t]) for t, ty, _q in DEFAULT_GRAPH.recorded_topics()
                 if DEFAULT_GRAPH.publishers(t)}
    wanted = {'rviz_default_plugins/RobotModel': T.ROBOT_DESCRIPTION,
              'rviz_default_plugins/MarkerArray': T.resolve(T.MARKERS),
              'rviz_default_plugins/Odometry': T.resolve(T.ODOM)}
    for cls, topic in wanted.items():
        sub = displays[cls].get('Description Topic') or displays[cls]['Topic']
        assert sub['Value'] == topic, cls
        msg_type, qos_class = published[topic]
        assert DISPLAY_TYPES[cls] == msg_type, cls
        # a transient-local reader needs a transient-local writer: as the graph offers it
        latched = QOS[qos_class].durability == DurabilityPolicy.TRANSIENT_LOCAL
        assert sub['Durability Policy'] == ('Transient Local' if latched else 'Volatile'), cls
        assert sub['Reliability Policy'] == 'Reliable', cls
