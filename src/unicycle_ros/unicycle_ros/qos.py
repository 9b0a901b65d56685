"""QoS profiles of the graph (docs/design.md, DDS): lockstep must never drop a message.

One profile per QoS class of :data:`unicycle_scenario.graph.QOS_CLASS` (:data:`QOS`);
:func:`qos_for` gives a topic's profile by its name (:mod:`unicycle_scenario.topics`).
Depths are messages.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from unicycle_scenario.graph import QOS_CLASS

__all__ = ['STREAM_QOS', 'SETPOINT_QOS', 'CLOCK_QOS', 'DIAGNOSTICS_QOS', 'OPERATOR_QOS',
           'LATCHED_QOS', 'QOS', 'qos_for']

#: sensors, torque commands, truth, friction state: reliable, keep-last.  The depth covers
#: far more than the one or two samples in flight in lockstep.
STREAM_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                        depth=100, durability=DurabilityPolicy.VOLATILE)

#: setpoints: reliable, transient-local, so a late joiner gets the current setpoint(s).
#: The writer's depth is the stream's: with 10 a recorder lagging 10 steps behind a fast
#: lockstep run lost setpoints from the bag (seen once at load 9, steps 688-689 of 729),
#: as keep-last drops the oldest unacknowledged sample.
SETPOINT_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                          history=HistoryPolicy.KEEP_LAST, depth=100,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: /clock in lockstep: reliable (a participant that must not miss a step subscribes so).
CLOCK_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                       depth=100, durability=DurabilityPolicy.VOLATILE)

#: /diagnostics: reliable, keep-last.
DIAGNOSTICS_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                             history=HistoryPolicy.KEEP_LAST, depth=100)

#: operator inputs (joy, cmd_vel, setpoint_in): the rclpy and ``ros2 topic pub`` defaults
#: (reliable, volatile, keep-last 10), so a publisher with default QoS reaches the commander.
OPERATOR_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                          depth=10, durability=DurabilityPolicy.VOLATILE)

#: ``/robot_description`` and ``/tf_static``: published once, kept for late joiners --
#: robot_state_publisher's profile (reliable, transient-local, keep-last 1), which RViz and
#: Foxglove subscribe with.
LATCHED_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST, depth=1,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: The profile of each QoS class (the classes of :data:`unicycle_scenario.graph.QOS_CLASS`).
QOS: dict[str, QoSProfile] = {'stream': STREAM_QOS, 'setpoint': SETPOINT_QOS,
                              'clock': CLOCK_QOS, 'diagnostics': DIAGNOSTICS_QOS,
                              'operator': OPERATOR_QOS, 'latched': LATCHED_QOS}


def qos_for(topic: str) -> QoSProfile:
    """The profile of a graph topic (by its name in :mod:`unicycle_scenario.topics`).

    :raises KeyError: for a topic that is not in the graph, naming it
    """
    try:
        return QOS[QOS_CLASS[topic]]
    except KeyError:
        raise KeyError(f'topic {topic!r} has no QoS class in unicycle_scenario.graph.QOS_CLASS'
                       ) from None
