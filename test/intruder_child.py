"""A hostile or careless peer on the graph's ROS domain, as its own process.

``python intruder_child.py NAME ATTACK``, node ``NAME`` in ``/unicycle``:

* ``torque``: copies the run id from ``/unicycle/setpoint`` (transient-local: it gets the
  current one at once) and answers every ``/clock`` with a wheel torque of
  :data:`INTRUDER_TORQUE` stamped for that step -- the attack that used to win steps;
* ``setpoint-copied``: copies the run id the same way and answers every ``/clock`` with a
  setpoint for the next step, heading :data:`INTRUDER_HEADING`, on the graph's own QoS
  (what a peer that read the run id would do: its messages match every check but the
  publisher's);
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
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_msgs.msg import TorqueCommand
from unicycle_ros.convert import from_time, setpoint_to_msg, torque_msg
from unicycle_ros.qos import CLOCK_QOS, SETPOINT_QOS, STREAM_QOS

#: the sample period [ns] (18.2 Hz)
PERIOD = period_ns(18.2)

#: the intruder's wheel torque [N*m, motor shaft]: a value no controller sends
INTRUDER_TORQUE = 1.234567
#: the intruder's heading setpoint [rad] (40 deg off the scenario's)
INTRUDER_HEADING = 0.7


def main() -> int:
    name, attack = sys.argv[1], sys.argv[2]
    rclpy.init()
    node = rclpy.create_node(name, namespace='/unicycle')
    state = {'run_id': 0, 'sent': 0}

    def sent() -> None:
        state['sent'] += 1
        if state['sent'] % 10 == 1:
            print(f'sent {state["sent"]}', flush=True)

    if attack in ('torque', 'setpoint-copied'):
        if attack == 'torque':
            wheel = node.create_publisher(TorqueCommand, 'wheel/torque_cmd', STREAM_QOS)

            def answer(stamp_ns: int) -> None:
                wheel.publish(torque_msg(INTRUDER_TORQUE, stamp_ns, run_id=state['run_id']))
        else:
            setpoint = node.create_publisher(SetpointMsg, 'setpoint', SETPOINT_QOS)

            def answer(stamp_ns: int) -> None:
                setpoint.publish(setpoint_to_msg(Setpoint(3.3, INTRUDER_HEADING),
                                                 stamp_ns + PERIOD, run_id=state['run_id']))

        def on_setpoint(msg: SetpointMsg) -> None:
            if msg.heading != INTRUDER_HEADING:          # the commander's, not its own
                state['run_id'] = msg.run_id

        def on_clock(msg: Clock) -> None:
            if state['run_id']:
                answer(from_time(msg.clock))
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
