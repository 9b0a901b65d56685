"""Scenario commander node: plays a YAML scenario's setpoint timeline on ``setpoint``.

Lockstep: subscribes ``/clock`` reliably and answers each t_k; it publishes the setpoint
for t_{k+1} together with the one for t_k, so the controllers never wait on the
commander (the timeline is a function of time; a live operator's setpoint for t_{k+1} is
the current one).  Realtime: a steady 18.2 Hz timer publishes the setpoint of the
elapsed time.  ``setpoint`` is reliable and transient-local.

Parameters: ``commander.scenario`` (a file path, or a name in ``config/scenarios``),
``robot.*`` (sample rate), ``graph.*``.  A malformed scenario stops start-up with the
file, the key and the problem (exit status 2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg

from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParamSet, param
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_ros.convert import from_time, setpoint_to_msg
from unicycle_ros.node import OK, GraphNode, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import qos_for
from unicycle_scenario import topics as T
from unicycle_scenario.locate import find_scenario
from unicycle_scenario.spec import load_scenario


@dataclass(frozen=True)
class CommanderParams(ParamSet):
    """Parameters ``commander.*``."""

    scenario: str = param('', doc='scenario file path, or name in config/scenarios',
                          source='config/scenarios/*.yaml')


class CommanderNode(GraphNode):
    """Publishes the scenario's setpoints, one per lockstep step."""

    NODE_NAME = 'commander'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME)
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, CommanderParams, 'commander').value
        path = params.scenario if params.scenario.endswith(('.yaml', '.yml')) \
            else find_scenario(params.scenario)
        self.scenario = load_scenario(path)
        self.timeline = self.scenario.timeline
        self.period_ns = period_ns(robot.sensors.sample_rate)
        self._pub = self.create_publisher(SetpointMsg, T.SETPOINT, qos_for(T.SETPOINT))
        self._next_k = 0  # first step whose setpoint is not yet published
        self._last_clock_k = -1
        if self.lockstep:
            self._sub = self.create_subscription(ClockMsg, T.CLOCK, self._on_clock,
                                                 qos_for(T.CLOCK))
        else:
            self._t0 = time.monotonic()
            self._timer = self.create_timer(self.period_ns * 1e-9, self._on_timer,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'scenario {self.scenario.name!r} from {path}')
        self.diagnose(OK, f'scenario {self.scenario.name}', 0, file=str(path))

    def _publish(self, k: int) -> None:
        stamp = k * self.period_ns
        self._pub.publish(setpoint_to_msg(self.timeline.at(stamp * 1e-9), stamp))

    def _on_clock(self, msg: ClockMsg) -> None:
        k = from_time(msg.clock) // self.period_ns
        if k <= self._last_clock_k:
            # a re-delivered step (the plant saw no progress): the first delivery of our
            # answer may have been lost at start-up, so publish it again.
            self._publish(k)
            self._publish(k + 1)
            return
        self._last_clock_k = k
        for j in range(max(self._next_k, k), k + 2):
            self._publish(j)
        self._next_k = k + 2

    def _on_timer(self) -> None:
        k = round((time.monotonic() - self._t0) * 1e9 / self.period_ns)
        self._publish(k)


main = main_for(CommanderNode)
