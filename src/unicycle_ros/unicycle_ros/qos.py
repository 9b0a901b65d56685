"""QoS profiles of the graph (DESIGN §4): lockstep must never drop a message."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

__all__ = ['STREAM_QOS', 'SETPOINT_QOS', 'CLOCK_QOS', 'DIAGNOSTICS_QOS']

#: sensors, torque commands, truth, friction state: reliable, keep-last.  The depth covers
#: far more than the one or two samples in flight in lockstep.
STREAM_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                        depth=100, durability=DurabilityPolicy.VOLATILE)

#: setpoints: reliable, transient-local, so a late joiner gets the current setpoint(s).
SETPOINT_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                          history=HistoryPolicy.KEEP_LAST, depth=10,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: /clock in lockstep: reliable (a participant that must not miss a step subscribes so).
CLOCK_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                       depth=100, durability=DurabilityPolicy.VOLATILE)

DIAGNOSTICS_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                             history=HistoryPolicy.KEEP_LAST, depth=100)
