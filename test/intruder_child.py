"""A hostile or careless peer on the graph's ROS domain, as its own process.

``python intruder_child.py NAME ATTACK``, node ``NAME`` in ``/unicycle``:

* ``torque``: copies the run id from ``/unicycle/setpoint`` (transient-local: it gets the
  current one at once) and answers every ``/clock`` with a wheel torque of
  :data:`INTRUDER_TORQUE` stamped for that step -- the attack that used to win steps;
* ``setpoint-volatile`` / ``setpoint-transient_local``: what ``ros2 topic pub
  /unicycle/setpoint ...`` does (the CLI's default QoS: reliable, volatile, depth 10; or
  ``--qos-durability transient_local``), a setpoint every 0.1 s.

Prints ``ready <CLOCK_MONOTONIC s>`` once its publisher exists and ``sent <n>`` at each
tenth message; runs until killed.
"""

import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from unicycle_model.signals import Setpoint
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_msgs.msg import TorqueCommand
from unicycle_ros.convert import from_time, setpoint_to_msg, torque_msg
from unicycle_ros.qos import CLOCK_QOS, SETPOINT_QOS, STREAM_QOS

#: the intruder's wheel torque [N*m, motor shaft]: a value no controller sends
INTRUDER_TORQUE = 1.234567


def main() -> int:
    name, attack = sys.argv[1], sys.argv[2]
    rclpy.init()
    node = rclpy.create_node(name, namespace='/unicycle')
    state = {'run_id': 0, 'sent': 0}

    def sent() -> None:
        state['sent'] += 1
        if state['sent'] % 10 == 1:
            print(f'sent {state["sent"]}', flush=True)

    if attack == 'torque':
        wheel = node.create_publisher(TorqueCommand, 'wheel/torque_cmd', STREAM_QOS)

        def on_setpoint(msg: SetpointMsg) -> None:
            state['run_id'] = msg.run_id

        def on_clock(msg: Clock) -> None:
            if state['run_id']:
                wheel.publish(torque_msg(INTRUDER_TORQUE, from_time(msg.clock),
                                         run_id=state['run_id']))
                sent()

        node.create_subscription(SetpointMsg, 'setpoint', on_setpoint, SETPOINT_QOS)
        node.create_subscription(Clock, '/clock', on_clock, CLOCK_QOS)
    else:
        durability = attack.removeprefix('setpoint-')
        qos = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL
                         if durability == 'transient_local' else DurabilityPolicy.VOLATILE)
        pub = node.create_publisher(SetpointMsg, 'setpoint', qos)

        def tick() -> None:
            pub.publish(setpoint_to_msg(Setpoint(0.6, 1.5), node.get_clock().now().nanoseconds))
            sent()

        node.create_timer(0.1, tick)
    print(f'ready {time.monotonic():.6f}', flush=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
