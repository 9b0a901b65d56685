"""Setpoint commander node: the scenario timeline, overridden by live operator inputs.

Publishes ``setpoint`` (reliable, transient-local) and ``commander/status`` (mode, source
in charge, refusals).  The setpoint comes from the live source of highest priority —
``joy``, ``cmd_vel``, ``setpoint_in`` (:mod:`unicycle_teleop.live_sources_node`; priorities,
timeouts, stick mapping, shaping and failsafe in ``teleop.*``, ``config/teleop.yaml``) —
else from the scenario's timeline (:class:`~unicycle_teleop.operator_commander.OperatorCommander`).

Lockstep: subscribes ``/clock`` reliably and answers each t_k; it publishes the setpoint
for t_{k+1} together with the one for t_k, so the controllers never wait on the
commander (a live demand that arrived before the ``/clock`` of t_k shapes the setpoint
for t_{k+1}; its timeout counts in simulated time).  Realtime: a steady 18.2 Hz timer
publishes the setpoint of the elapsed time; timeouts count in wall time.

Parameters: ``commander.scenario`` (a file path, or a name in ``config/scenarios``),
``teleop.*``, ``setpoint_limits.*``, ``robot.*`` (sample rate, wheel radius), ``graph.*``.
A malformed scenario stops start-up with the file, the key and the problem (exit 2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg

from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParamSet, param
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import CommanderStatus as StatusMsg
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_ros.convert import from_time, setpoint_to_msg, to_time
from unicycle_ros.node import OK, WARN, GraphNode, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import qos_for
from unicycle_scenario import topics as T
from unicycle_scenario.locate import find_scenario
from unicycle_scenario.spec import load_scenario

from .joy_mapping import JoyMapper
from .live_sources_node import LiveSources
from .operator_commander import CommanderStatus, OperatorCommander
from .teleop_params import TeleopParams


@dataclass(frozen=True)
class CommanderParams(ParamSet):
    """Parameters ``commander.*``."""

    scenario: str = param('', doc='scenario file path, or name in config/scenarios',
                          source='config/scenarios/*.yaml')


class CommanderNode(GraphNode):
    """Publishes one setpoint per step: live operator inputs over the scenario timeline."""

    NODE_NAME = 'commander'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME)
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, CommanderParams, 'commander').value
        teleop = declare_params(self, TeleopParams, 'teleop').value
        limits = declare_params(self, SetpointLimits, 'setpoint_limits').value
        path = params.scenario if params.scenario.endswith(('.yaml', '.yml')) \
            else find_scenario(params.scenario)
        self.scenario = load_scenario(path)
        self.timeline = self.scenario.timeline
        self.period_ns = period_ns(robot.sensors.sample_rate)
        self._dt = self.period_ns * 1e-9
        self.core = OperatorCommander(teleop, limits, self.timeline.at(0.0))
        self._pub = self.create_publisher(SetpointMsg, T.SETPOINT, qos_for(T.SETPOINT))
        self._status_pub = self.create_publisher(StatusMsg, T.COMMANDER_STATUS,
                                                 qos_for(T.COMMANDER_STATUS))
        self._sent: dict[int, tuple[SetpointMsg, StatusMsg]] = {}
        self._next_k = 0  # first step whose setpoint is not yet published
        self._last_clock_k = -1
        self._clock_k = 0   # the step of the last /clock (lockstep) or timer tick
        if self.lockstep:
            self._sub = self.create_subscription(ClockMsg, T.CLOCK, self._on_clock,
                                                 qos_for(T.CLOCK))
            now = self._sim_now
        else:
            self._t0 = time.monotonic()
            self._timer = self.create_timer(self._dt, self._on_timer,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
            now = time.monotonic
        self.live = LiveSources(self, self.core, JoyMapper(teleop.joy), robot.wheel.radius,
                                now, lambda: self._clock_k * self.period_ns)
        self.get_logger().info(f'scenario {self.scenario.name!r} from {path}')
        self.diagnose(OK, f'scenario {self.scenario.name}', 0, file=str(path))

    def _sim_now(self) -> float:
        """Simulated time of the last ``/clock`` [s] (live demands count from it)."""
        return self._clock_k * self._dt

    def _compute(self, k: int) -> tuple[SetpointMsg, StatusMsg]:
        """Setpoint and status of step ``k`` (each step computed once, in order)."""
        stamp = k * self.period_ns
        t_mux = self._sim_now() if self.lockstep else time.monotonic()
        status = self.core.step(t_mux, self._dt, self.timeline.at(stamp * 1e-9))
        if status.event:
            self._report(status, stamp)
        return setpoint_to_msg(status.setpoint, stamp), self._status_msg(status, stamp)

    def _status_msg(self, status: CommanderStatus, stamp: int) -> StatusMsg:
        msg = StatusMsg()
        msg.header.stamp = to_time(stamp)
        msg.mode, msg.source, msg.event = status.mode, status.source, status.event
        msg.wheel_speed, msg.heading = status.setpoint.wheel_speed, status.setpoint.heading
        refused = self.core.refused
        msg.refused_joy, msg.refused_cmd_vel = refused['joy'], refused['cmd_vel']
        msg.refused_setpoint_in = refused['setpoint_in']
        return msg

    def _report(self, status: CommanderStatus, stamp: int) -> None:
        level = WARN if status.mode == 'failsafe' else OK
        self.get_logger().info(status.event) if level == OK \
            else self.get_logger().warning(status.event)
        self.diagnose(level, status.event, stamp, mode=status.mode, source=status.source)

    def _publish(self, k: int) -> None:
        if k not in self._sent:
            self._sent[k] = self._compute(k)
            self._sent.pop(k - 3, None)
        sp, status = self._sent[k]
        self._pub.publish(sp)
        self._status_pub.publish(status)

    def _on_clock(self, msg: ClockMsg) -> None:
        k = from_time(msg.clock) // self.period_ns
        if k <= self._last_clock_k:
            # a re-delivered step (the plant saw no progress): the first delivery of our
            # answer may have been lost at start-up, so publish it again (unchanged).
            self._publish(k)
            self._publish(k + 1)
            return
        self._last_clock_k = self._clock_k = k
        for j in range(max(self._next_k, k), k + 2):
            self._publish(j)
        self._next_k = k + 2

    def _on_timer(self) -> None:
        k = round((time.monotonic() - self._t0) * 1e9 / self.period_ns)
        self._clock_k = k
        self._sent.clear()
        self._publish(k)


main = main_for(CommanderNode)
