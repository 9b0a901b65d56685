"""``teleop_keyboard``: drive the robot from a terminal (raw tty, no display, no extra
dependency).

Keys (:mod:`unicycle_teleop.keyboard`): arrows or w/s faster/slower, arrows or a/d
left/right, space hold, c release to the commander's failsafe cruise, q or Ctrl-C quit.
While in control the driver republishes its target as an absolute setpoint on
``setpoint_in`` (``unicycle_msgs/Setpoint``, reliable, volatile: the ``ros2 topic pub``
defaults) at ``keyboard.publish_rate``; it learns the setpoint in effect from ``setpoint``
and the roll from ``imu`` for its one-line status.  The terminal is restored on every
exit path it can see (quit, Ctrl-C, SIGTERM, SIGHUP, an exception); after ``kill -9``
run ``stty sane``.

Run: ``ros2 run unicycle_teleop teleop_keyboard --ros-args --params-file config/teleop.yaml``
(the node's namespace defaults to the graph's, ``/unicycle``).  Exit status 0, or 2 when
stdin is not a terminal or a parameter is bad.
"""

from __future__ import annotations

import math
import os
import select
import signal
import sys
import termios
from types import FrameType
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import Imu

from unicycle_model.attitude import quaternion_to_roll_pitch
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Setpoint
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_ros.params import declare_params
from unicycle_ros.qos import qos_for
from unicycle_scenario import topics as T

from .keyboard import HELP, KeyboardTeleop, decode_keys, status_line
from .teleop_params import KeyboardParams


class RawTerminal:
    """Context manager: the tty without line buffering, echo or signal keys; restored on
    exit (Ctrl-C arrives as a byte and quits the driver).

    :param fd: the terminal's file descriptor.
    """

    def __init__(self, fd: int) -> None:
        self.fd = fd
        self._saved: list[Any] | None = None

    def __enter__(self) -> RawTerminal:
        self._saved = termios.tcgetattr(self.fd)
        mode = termios.tcgetattr(self.fd)
        mode[3] &= ~(termios.ICANON | termios.ECHO | termios.ISIG)   # lflag
        mode[6][termios.VMIN] = 0
        mode[6][termios.VTIME] = 0
        termios.tcsetattr(self.fd, termios.TCSADRAIN, mode)
        return self

    def restore(self) -> None:
        """Put the terminal back as it was (idempotent)."""
        if self._saved is not None:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._saved = None

    def __exit__(self, *exc: object) -> None:
        self.restore()


class TeleopKeyboardNode(Node):
    """Publishes the keyboard operator's setpoint on ``setpoint_in``."""

    NODE_NAME = 'teleop_keyboard'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME, namespace=T.NAMESPACE)
        p = declare_params(self, KeyboardParams, 'keyboard').value
        limits = declare_params(self, SetpointLimits, 'setpoint_limits').value
        self.keys = KeyboardTeleop(p.speed_step, p.heading_step, limits.min_wheel_speed,
                                   limits.max_wheel_speed)
        self.setpoint: Setpoint | None = None
        self.roll = math.nan
        self._pub = self.create_publisher(SetpointMsg, T.SETPOINT_IN, qos_for(T.SETPOINT_IN))
        self.create_subscription(SetpointMsg, T.SETPOINT, self._on_setpoint,
                                 qos_for(T.SETPOINT))
        self.create_subscription(Imu, T.IMU, self._on_imu, qos_for(T.IMU))
        # wall-clock pacing in either graph mode; the stamp is the node's (ROS) time
        self.create_timer(1.0 / p.publish_rate, self._publish,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_setpoint(self, msg: SetpointMsg) -> None:
        if math.isfinite(msg.wheel_speed) and math.isfinite(msg.heading):
            self.setpoint = Setpoint(float(msg.wheel_speed), float(msg.heading))

    def _on_imu(self, msg: Imu) -> None:
        q = msg.orientation
        self.roll = quaternion_to_roll_pitch(q.w, q.x, q.y, q.z)[0]

    def _publish(self) -> None:
        target = self.keys.target
        if target is None:
            return
        msg = SetpointMsg()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.wheel_speed = target.wheel_speed
        msg.heading = target.heading
        self._pub.publish(msg)

    def on_key(self, action: str) -> bool:
        """Apply one key action (publishing at once); ``False`` to quit."""
        more = self.keys.apply(action, self.setpoint)
        if more:
            self._publish()
        return more


def _raise_exit(signum: int, frame: FrameType | None) -> None:
    raise SystemExit(0)


def main(args: list[str] | None = None) -> int:
    """Run the driver in the foreground; returns the exit status."""
    fd = sys.stdin.fileno()
    if not os.isatty(fd):
        print('teleop_keyboard needs a terminal: stdin is not a tty', file=sys.stderr)
        return 2
    rclpy.init(args=args if args is not None else sys.argv)
    node: TeleopKeyboardNode | None = None
    out = sys.stdout
    try:
        try:
            node = TeleopKeyboardNode()
        except (ParameterError, ConfigError) as err:
            print(f'[teleop_keyboard] start-up refused: {err}', file=sys.stderr)
            return 2
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        for sig in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, _raise_exit)
        out.write(HELP + '\r\n')
        with RawTerminal(fd):
            tail = b''
            shown = ''
            running = True
            while running and rclpy.ok():
                ready, _, _ = select.select([fd], [], [], 0.05)
                if ready:
                    data = os.read(fd, 64)
                    if not data:            # terminal closed
                        break
                    actions, tail = decode_keys(tail + data)
                    for action in actions:
                        if not node.on_key(action):
                            running = False
                            break
                executor.spin_once(timeout_sec=0.0)
                line = status_line(node.keys.target, node.setpoint, node.roll,
                                   'keyboard' if node.keys.in_control else 'released')
                if line != shown:           # redraw on change only
                    out.write('\r' + line + '\x1b[K')
                    out.flush()
                    shown = line
        out.write('\r\n')
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def console_main() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == '__main__':
    console_main()
