"""Topic names and types of the graph (docs/design.md): the one place they are written.

Names are relative (resolved in the graph's namespace :data:`NAMESPACE`) except
``/clock``, ``/diagnostics``, ``/robot_description``, ``/tf`` and ``/tf_static``, which are
global by ROS convention.  Types are the
``pkg/msg/Type`` names rosbag2 and MCAP use.
"""

from __future__ import annotations

__all__ = ['NAMESPACE', 'CLOCK', 'IMU', 'JOINT_STATES', 'TRUTH', 'SETPOINT', 'WHEEL_TORQUE_CMD',
           'LATERAL_TORQUE_GS', 'TURNTABLE_TORQUE_CMD', 'FRICTION_STATE', 'DIAGNOSTICS',
           'JOY', 'CMD_VEL', 'SETPOINT_IN', 'COMMANDER_STATUS', 'OPERATOR_INPUTS',
           'ROBOT_DESCRIPTION', 'TF', 'TF_STATIC', 'ODOM', 'MARKERS', 'VIEW_TOPICS',
           'TOPIC_TYPES', 'resolve']

#: Namespace of the graph (the launch file and the runners put every node in it).
NAMESPACE = '/unicycle'

CLOCK = '/clock'                              #: simulated time (lockstep), plant → all
IMU = 'imu'                                   #: body rates, roll and pitch, plant → control
JOINT_STATES = 'joint_states'                 #: wheel and turntable speeds, plant → control
TRUTH = 'truth'                               #: true state, plant → recorder, analysis
SETPOINT = 'setpoint'                         #: wheel speed and heading, commander → control
WHEEL_TORQUE_CMD = 'wheel/torque_cmd'         #: pitch-motor torque, longitudinal → plant
LATERAL_TORQUE_GS = 'lateral/torque_gs'       #: linear yaw command, lateral → compensator
TURNTABLE_TORQUE_CMD = 'turntable/torque_cmd'  #: yaw-motor torque, compensator → plant
FRICTION_STATE = 'friction/state'             #: compensator estimates, compensator → anyone
DIAGNOSTICS = '/diagnostics'                  #: health, every node
COMMANDER_STATUS = 'commander/status'         #: active source, mode, refusals, commander → anyone
# Operator inputs (published from outside the graph; the commander and the recorder listen):
JOY = 'joy'                                   #: sensor_msgs/Joy, R/C sticks and buttons
CMD_VEL = 'cmd_vel'                           #: geometry_msgs/Twist, e.g. teleop_twist_keyboard
SETPOINT_IN = 'setpoint_in'                   #: absolute setpoints from programs
#: the operator inputs, highest default priority first
OPERATOR_INPUTS = (JOY, CMD_VEL, SETPOINT_IN)
# The robot seen (robot_state -> RViz, Foxglove, bags); global names as
# robot_state_publisher and tf2 use them:
ROBOT_DESCRIPTION = '/robot_description'      #: std_msgs/String, the URDF, latched
TF = '/tf'                                    #: frames of the step (REP 105)
TF_STATIC = '/tf_static'                      #: the URDF's fixed joints, latched
ODOM = 'odom'                                 #: nav_msgs/Odometry, dead reckoning (sensors only)
MARKERS = 'markers'                           #: floor regions, trails, setpoint, push, fall
#: the robot view's outputs
VIEW_TOPICS = (ROBOT_DESCRIPTION, TF, TF_STATIC, ODOM, MARKERS)

#: ``topic -> 'pkg/msg/Type'``
TOPIC_TYPES: dict[str, str] = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    IMU: 'sensor_msgs/msg/Imu',
    JOINT_STATES: 'sensor_msgs/msg/JointState',
    TRUTH: 'unicycle_msgs/msg/PlantTruth',
    SETPOINT: 'unicycle_msgs/msg/Setpoint',
    WHEEL_TORQUE_CMD: 'unicycle_msgs/msg/TorqueCommand',
    LATERAL_TORQUE_GS: 'unicycle_msgs/msg/TorqueCommand',
    TURNTABLE_TORQUE_CMD: 'unicycle_msgs/msg/TorqueCommand',
    FRICTION_STATE: 'unicycle_msgs/msg/FrictionState',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
    COMMANDER_STATUS: 'unicycle_msgs/msg/CommanderStatus',
    JOY: 'sensor_msgs/msg/Joy',
    CMD_VEL: 'geometry_msgs/msg/Twist',
    SETPOINT_IN: 'unicycle_msgs/msg/Setpoint',
    ROBOT_DESCRIPTION: 'std_msgs/msg/String',
    TF: 'tf2_msgs/msg/TFMessage',
    TF_STATIC: 'tf2_msgs/msg/TFMessage',
    ODOM: 'nav_msgs/msg/Odometry',
    MARKERS: 'visualization_msgs/msg/MarkerArray',
}


def resolve(topic: str, namespace: str = NAMESPACE) -> str:
    """Fully qualified name of ``topic`` in ``namespace`` (absolute names unchanged)."""
    if topic.startswith('/'):
        return topic
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return f'{ns}/{topic}'
