"""Topic names and types of the graph (DESIGN §4): the one place they are written.

Names are relative (resolved in the graph's namespace :data:`NAMESPACE`) except
``/clock`` and ``/diagnostics``, which are global by ROS convention.  Types are the
``pkg/msg/Type`` names rosbag2 and MCAP use.
"""

from __future__ import annotations

__all__ = ['NAMESPACE', 'CLOCK', 'IMU', 'JOINT_STATES', 'TRUTH', 'SETPOINT', 'SETPOINT_IN',
           'WHEEL_TORQUE_CMD',
           'LATERAL_TORQUE_GS', 'TURNTABLE_TORQUE_CMD', 'FRICTION_STATE', 'DIAGNOSTICS',
           'TOPIC_TYPES', 'resolve']

#: Namespace of the graph (the launch file and the runners put every node in it).
NAMESPACE = '/unicycle'

CLOCK = '/clock'                              #: simulated time (lockstep), plant → all
IMU = 'imu'                                   #: body rates, roll and pitch, plant → control
JOINT_STATES = 'joint_states'                 #: wheel and turntable speeds, plant → control
TRUTH = 'truth'                               #: true state, plant → recorder, analysis
SETPOINT = 'setpoint'                         #: wheel speed and heading, commander → control
SETPOINT_IN = 'setpoint_in'                   #: live setpoints, anyone → commander
WHEEL_TORQUE_CMD = 'wheel/torque_cmd'         #: pitch-motor torque, longitudinal → plant
LATERAL_TORQUE_GS = 'lateral/torque_gs'       #: linear yaw command, lateral → compensator
TURNTABLE_TORQUE_CMD = 'turntable/torque_cmd'  #: yaw-motor torque, compensator → plant
FRICTION_STATE = 'friction/state'             #: compensator estimates, compensator → anyone
DIAGNOSTICS = '/diagnostics'                  #: health, every node

#: ``topic -> 'pkg/msg/Type'``
TOPIC_TYPES: dict[str, str] = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    IMU: 'sensor_msgs/msg/Imu',
    JOINT_STATES: 'sensor_msgs/msg/JointState',
    TRUTH: 'unicycle_msgs/msg/PlantTruth',
    SETPOINT: 'unicycle_msgs/msg/Setpoint',
    SETPOINT_IN: 'unicycle_msgs/msg/Setpoint',
    WHEEL_TORQUE_CMD: 'unicycle_msgs/msg/TorqueCommand',
    LATERAL_TORQUE_GS: 'unicycle_msgs/msg/TorqueCommand',
    TURNTABLE_TORQUE_CMD: 'unicycle_msgs/msg/TorqueCommand',
    FRICTION_STATE: 'unicycle_msgs/msg/FrictionState',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
}


def resolve(topic: str, namespace: str = NAMESPACE) -> str:
    """Fully qualified name of ``topic`` in ``namespace`` (absolute names unchanged)."""
    if topic.startswith('/'):
        return topic
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return f'{ns}/{topic}'
