"""Sample messages and a sample bag for the recording tests (helpers, not tests)."""

from __future__ import annotations

from pathlib import Path

from rclpy.serialization import serialize_message

from unicycle_bag.bag_writer import BagWriter, QosSpec, TopicSpec

PERIOD_NS = 54_945_055
NS = '/unicycle'

TOPICS = [
    TopicSpec(f'{NS}/truth', 'unicycle_msgs/msg/PlantTruth'),
    TopicSpec(f'{NS}/setpoint', 'unicycle_msgs/msg/Setpoint',
              QosSpec(durability='transient_local', depth=1)),
    TopicSpec(f'{NS}/wheel/torque_cmd', 'unicycle_msgs/msg/TorqueCommand'),
    TopicSpec(f'{NS}/imu', 'sensor_msgs/msg/Imu'),
    TopicSpec(f'{NS}/joint_states', 'sensor_msgs/msg/JointState'),
    TopicSpec('/clock', 'rosgraph_msgs/msg/Clock'),
    TopicSpec('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray'),
]


def stamp(msg, ns: int):
    target = msg.clock if hasattr(msg, 'clock') else msg.header.stamp
    target.sec, target.nanosec = ns // 10**9, ns % 10**9
    return msg


def step_messages(k: int) -> dict[str, bytes]:
    """Serialized messages of step ``k``; field values encode ``k``."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    from unicycle_msgs.msg import PlantTruth, Setpoint, TorqueCommand

    ns = k * PERIOD_NS
    truth = stamp(PlantTruth(), ns)
    truth.roll, truth.heading, truth.wheel_speed = 1e-3 * k, -2e-3 * k, 3.3 + 1e-4 * k
    truth.surface, truth.fallen, truth.wheel_saturated = 'tile', k % 7 == 0, k % 2 == 1
    sp = stamp(Setpoint(), ns)
    sp.wheel_speed, sp.heading = 3.3, 0.349
    cmd = stamp(TorqueCommand(), ns)
    cmd.torque, cmd.saturated = -0.5 * k, k % 3 == 0
    imu = stamp(Imu(), ns)
    imu.angular_velocity.x, imu.orientation.w = 0.25 * k, 1.0
    js = stamp(JointState(), ns)
    js.name = ['wheel_joint', 'turntable_joint']
    js.position, js.velocity, js.effort = [0.0, 0.0], [float(k), -float(k)], [0.0, 0.0]
    diag = stamp(DiagnosticArray(), ns)
    diag.status = [DiagnosticStatus(level=DiagnosticStatus.OK, name='plant', message='ok',
                                    hardware_id='', values=[KeyValue(key='k', value=str(k))])]
    return {f'{NS}/truth': serialize_message(truth), f'{NS}/setpoint': serialize_message(sp),
            f'{NS}/wheel/torque_cmd': serialize_message(cmd), f'{NS}/imu': serialize_message(imu),
            f'{NS}/joint_states': serialize_message(js),
            '/clock': serialize_message(stamp(Clock(), ns)),
            '/diagnostics': serialize_message(diag)}


def write_sample_bag(path: Path, steps: int, close: bool = True, **kwargs) -> BagWriter:
    writer = BagWriter(path, TOPICS, **kwargs)
    writer.add_metadata('unicycle_run', {'file:/x/robot.yaml': 'robot: {}\n', 'seed': '1'})
    for k in range(steps):
        for topic, data in step_messages(k).items():
            writer.write(topic, data, k * PERIOD_NS)
    if close:
        writer.close()
    return writer
