"""ROS glue of the commander's live setpoint sources (a part of the commander node).

Subscribes the operator inputs with the ``ros2 topic pub`` default QoS (reliable,
volatile, depth 10): ``joy`` (``sensor_msgs/Joy``, R/C mapping of ``teleop.joy``),
``cmd_vel`` (``geometry_msgs/Twist``: linear.x [m/s] / r_w → wheel speed, angular.z
[rad/s] → heading rate) and ``setpoint_in`` (``unicycle_msgs/Setpoint``, absolute; with
``hold`` set it asks for the hold mode instead, its wheel speed and heading unused).  The
Joy hold button toggles the hold mode.  Each
message is converted and validated by the pure cores and offered to the
:class:`~unicycle_teleop.operator_commander.OperatorCommander` at the time the caller's
clock gives (lockstep: the step the message arrived in).  A refused message is counted,
logged (at most once a second per source) and put on ``/diagnostics``; the previous
valid demand stays.  A message's header stamp is not used: a live demand counts from
when it arrives.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from geometry_msgs.msg import Twist
from sensor_msgs.msg import Joy

from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_ros.node import WARN, GraphNode
from unicycle_ros.qos import qos_for
from unicycle_scenario import topics as T

from .joy_mapping import JoyMapper, JoyReading
from .operator_command import OperatorCommand, Refusal, setpoint_command, twist_command
from .operator_commander import OperatorCommander

__all__ = ['LiveSources']

#: a refusal is logged at most this often per source [s wall]
LOG_PERIOD = 1.0


class LiveSources:
    """The commander's subscriptions to the operator inputs.

    :param node: the commander node (subscriptions, logging, diagnostics).
    :param core: receives the demands.
    :param joy: the stick mapping.
    :param wheel_radius: r_w [m] for ``cmd_vel``.
    :param now: the commander's clock [s] for the source timeouts.
    :param stamp_ns: the stamp [ns] for diagnostics (the current step).
    """

    def __init__(self, node: GraphNode, core: OperatorCommander, joy: JoyMapper,
                 wheel_radius: float, now: Callable[[], float],
                 stamp_ns: Callable[[], int]) -> None:
        self._node, self._core, self._joy = node, core, joy
        self._radius, self._now, self._stamp_ns = wheel_radius, now, stamp_ns
        self._logged: dict[str, float] = {}
        self.joy_enabled = False
        node.create_subscription(Joy, T.JOY, self._on_joy, qos_for(T.JOY))
        node.create_subscription(Twist, T.CMD_VEL, self._on_cmd_vel, qos_for(T.CMD_VEL))
        node.create_subscription(SetpointMsg, T.SETPOINT_IN, self._on_setpoint_in,
                                 qos_for(T.SETPOINT_IN))

    def _refused(self, source: str, reason: str) -> None:
        self._core.refuse(source)
        t = time.monotonic()
        if t - self._logged.get(source, -LOG_PERIOD) >= LOG_PERIOD:
            self._logged[source] = t
            self._node.get_logger().warning(f'{reason} (refused so far: '
                                            f'{self._core.refused[source]})')
        self._node.diagnose(WARN, reason, self._stamp_ns(), source=source,
                            refused=self._core.refused[source])

    def _offer(self, source: str, result: OperatorCommand | Refusal) -> None:
        if isinstance(result, Refusal):
            self._refused(source, result.reason)
        else:
            self._core.offer(source, self._now(), result)

    def _on_joy(self, msg: Joy) -> None:
        try:
            reading = self._joy.map(list(msg.axes), list(msg.buttons))
        except Exception as err:  # noqa: BLE001 - never crash on a message
            reading = Refusal(f'joy refused: {err}')
        if isinstance(reading, Refusal):
            self._refused('joy', reading.reason)
            return
        assert isinstance(reading, JoyReading)
        if reading.hold_pressed:
            if self._core.holding == 'joy':
                self._core.release_hold('joy')
            elif not self._core.request_hold('joy'):
                self._refused('joy', 'joy hold refused: the commander has no hold mode')
        if reading.command is None:
            if self.joy_enabled:
                self._core.withdraw('joy', 'dead-man released')
            self.joy_enabled = False
            return
        self.joy_enabled = True
        self._core.offer('joy', self._now(), reading.command)

    def _on_cmd_vel(self, msg: Twist) -> None:
        self._offer('cmd_vel', twist_command(float(msg.linear.x), float(msg.angular.z),
                                             self._radius))

    def _on_setpoint_in(self, msg: SetpointMsg) -> None:
        if msg.hold:
            if not self._core.request_hold('setpoint_in'):
                self._refused('setpoint_in', 'setpoint_in hold refused: the commander has '
                              'no hold mode')
            return
        self._core.release_hold('setpoint_in')
        self._offer('setpoint_in', setpoint_command(
            float(msg.wheel_speed), float(msg.heading),
            self._core.params.shaping.heading_limit))
