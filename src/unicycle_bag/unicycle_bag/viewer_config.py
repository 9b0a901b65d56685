"""Configuration of the live viewer: its parameters and the channels it serves.

Pure (no rclpy, no Foxglove SDK): :mod:`unicycle_bag.viewer_node` builds on it.

The viewer serves every topic of the graph
(:meth:`unicycle_scenario.graph.Graph.recorded_topics`, the recorder's list) as a Foxglove
WebSocket channel in the topic's ROS 2 encodings: message encoding ``cdr`` (the bytes as
DDS delivered them) and schema encoding ``ros2msg`` (the type's ``.msg`` text and those it
uses, the layout of the bags' schemas: :func:`unicycle_bag.msg_definitions.message_definition`),
schema name ``pkg/msg/Type`` -- what the Foxglove app's ROS 2 panels (3D, Plot, Raw
Messages) read, as from ``foxglove_bridge``.

Its subscriptions never hold the lockstep back (:func:`viewer_qos`): a volatile topic is
subscribed best-effort, so no publisher waits for, or re-sends to, the viewer; a latched
(transient-local) topic reliably, to get its last messages when the viewer joins.  The
viewer is no participant: the time source does not wait for it at start-up, it publishes
nothing on the graph, and the bag of a run is the same with it as without it.
"""

from __future__ import annotations

from dataclasses import dataclass

from unicycle_model.paramset import ParamSet, param
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph

from .bag_writer import QosSpec
from .msg_definitions import (
    message_definition,
    normalize_type,
    starts_with_stamp,
    starts_with_stamped_sequence,
)
from .recorder_config import RECORDER_QOS

__all__ = ['ViewerParams', 'ViewerChannel', 'viewer_qos', 'viewer_channels', 'stamp_kind',
           'MESSAGE_ENCODING', 'SCHEMA_ENCODING', 'DEPTH']

#: message encoding of every channel: the CDR bytes as received
MESSAGE_ENCODING = 'cdr'
#: schema encoding of every channel: ROS 2 ``.msg`` text (rosbag2's concatenated layout)
SCHEMA_ENCODING = 'ros2msg'
#: the viewer's subscription depth [messages]: it shows the newest, it never catches up
DEPTH = 10


@dataclass(frozen=True)
class ViewerParams(ParamSet):
    """Parameters of the viewer node (``viewer.*``)."""

    host: str = param('', doc='address the WebSocket server binds to (127.0.0.1: this host '
                              'only; 0.0.0.0: every interface)',
                      source='design: loopback, as the graph\'s DDS profile',
                      default='127.0.0.1')
    port: int = param('', 0, 65535, default=8765,
                      doc='TCP port of the WebSocket server (0: any free port, logged)',
                      source='the Foxglove app\'s default ws://localhost:8765')
    backlog: int = param('messages', 16, 1_000_000, default=1024,
                         doc='messages queued per client; the oldest is dropped when a '
                             'client falls behind (the graph never waits for a client)',
                         source='Foxglove SDK default')


@dataclass(frozen=True)
class ViewerChannel:
    """One served topic.

    :param topic: fully qualified topic name (``/unicycle/imu``)
    :param type: ``pkg/msg/Type`` (the channel's schema name)
    :param schema: the ``ros2msg`` schema text
    :param qos: the viewer's subscription QoS (:func:`viewer_qos`)
    """

    topic: str
    type: str
    schema: str
    qos: QosSpec

    @property
    def latched(self) -> bool:
        """A transient-local topic: its last messages are sent again to each new
        subscriber of the channel (as a late-joining ROS subscriber gets them)."""
        return self.qos.durability == 'transient_local'


def stamp_kind(type_name: str) -> str:
    """Where a message of ``type_name`` carries its time: ``'leading'`` (a header or a
    time first: :func:`unicycle_lockstep.cdr.stamp_ns`), ``'first_element'`` (a sequence of
    such messages first, as ``tf2_msgs/TFMessage`` and ``visualization_msgs/MarkerArray``:
    :func:`unicycle_lockstep.cdr.first_element_stamp_ns`), ``''`` (none)."""
    if starts_with_stamp(type_name):
        return 'leading'
    return 'first_element' if starts_with_stamped_sequence(type_name) else ''


def viewer_qos(qos_class: str) -> QosSpec:
    """The viewer's QoS for a topic of QoS class ``qos_class``: the durability of the
    recorder's QoS of that class (:data:`~unicycle_bag.recorder_config.RECORDER_QOS`);
    best-effort when volatile, reliable when transient-local; keep-last :data:`DEPTH`.

    :raises KeyError: for a class the recorder has no QoS for, naming it
    """
    try:
        durability = RECORDER_QOS[qos_class].durability
    except KeyError:
        raise KeyError(f'QoS class {qos_class!r} has no entry in '
                       'unicycle_bag.recorder_config.RECORDER_QOS') from None
    return QosSpec(reliability='reliable' if durability == 'transient_local' else 'best_effort',
                   durability=durability, history='keep_last', depth=DEPTH)


def viewer_channels(resolve, graph: Graph = DEFAULT_GRAPH) -> list[ViewerChannel]:
    """The channels of every topic of ``graph``.

    :param resolve: topic name -> fully qualified name (the node's ``resolve_topic_name``)
    :raises unicycle_bag.msg_definitions.MessageDefinitionError: a type without a definition
    """
    out = []
    for name, type_name, qos_class in graph.recorded_topics():
        type_name = normalize_type(type_name)
        out.append(ViewerChannel(resolve(name), type_name, message_definition(type_name),
                                 viewer_qos(qos_class)))
    return out
