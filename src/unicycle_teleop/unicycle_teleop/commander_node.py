"""Scenario commander node: plays a YAML scenario's setpoint timeline on ``setpoint``, and
passes on live setpoints from ``setpoint_in``.

It follows the time master's ``/clock`` in both modes (one start instant for the graph):
each step t_k it answers with the setpoint for t_k and the one for t_{k+1}, so the
controllers never wait on the commander (the timeline is a function of time; a live
setpoint for t_{k+1} is the current one).  Lockstep: ``/clock`` is simulated time k·T.
Realtime: ``/clock`` carries the ROS time of the step (``origin + k·T``); the scenario's
time is counted from the first ``/clock`` heard -- step 0, which the time master
publishes, and re-publishes, before its wall clock starts -- so the timeline runs on the
plant's timeline, not from the commander's creation.

Topics: ``setpoint`` (out; reliable, transient-local, stamped with the step it applies
from), ``setpoint_in`` (in; ``unicycle_msgs/Setpoint``, reliable, volatile: the defaults
of ``ros2 topic pub``; its stamp is not used: an accepted live setpoint takes effect at
the next step the commander answers, shaped by :mod:`unicycle_teleop.setpoint_input`;
it overrides the scenario from then on).

Parameters: ``commander.scenario`` (a file path, or a name in ``config/scenarios``),
``commander.max_abs_heading``, ``commander.max_speed_rate_ratio``, ``robot.*`` (sample
rate), ``setpoint_limits.*``, ``graph.*``.  A malformed scenario stops start-up with the
file, the key and the problem (exit status 2).
"""

from __future__ import annotations

from dataclasses import dataclass

from rosgraph_msgs.msg import Clock as ClockMsg

from unicycle_model.params import RobotParams
from unicycle_model.paramset import param
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_ros.convert import from_time, setpoint_from_msg, setpoint_to_msg
from unicycle_ros.lockstep import DEFAULT_TOLERANCE_NS, snap_to_grid
from unicycle_ros.node import OK, WARN, GraphNode, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import qos_for
from unicycle_scenario import topics as T
from unicycle_scenario.locate import find_scenario
from unicycle_scenario.spec import load_scenario

from .setpoint_input import SetpointInput, SetpointInputParams


@dataclass(frozen=True)
class CommanderParams(SetpointInputParams):
    """Parameters ``commander.*``: the scenario, and the shaping of live setpoints."""

    scenario: str = param('', doc='scenario file path, or name in config/scenarios',
                          source='config/scenarios/*.yaml', default='default')


class CommanderNode(GraphNode):
    """Publishes the scenario's (or a live) setpoint, one per step of the time master."""

    NODE_NAME = 'commander'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME)
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, CommanderParams, 'commander').value
        limits = declare_params(self, SetpointLimits, 'setpoint_limits').value
        path = params.scenario if params.scenario.endswith(('.yaml', '.yml')) \
            else find_scenario(params.scenario)
        self.scenario = load_scenario(path)
        self.timeline = self.scenario.timeline
        self.period_ns = period_ns(robot.sensors.sample_rate)
        self.input = SetpointInput(params, limits, self.period_ns * 1e-9)
        self._pub = self.create_publisher(SetpointMsg, T.SETPOINT, qos_for(T.SETPOINT))
        self._in_sub = self.create_subscription(SetpointMsg, T.SETPOINT_IN, self._on_input,
                                                qos_for(T.SETPOINT_IN))
        self._next_k = 0  # first step whose setpoint is not yet published
        self._last_clock_k = -1
        self._origin: int | None = 0 if self.lockstep else None   # stamp of step 0 [ns]
        self._sent: dict[int, SetpointMsg] = {}
        self._source = ''
        self._sub = self.create_subscription(ClockMsg, T.CLOCK, self._on_clock, qos_for(T.CLOCK))
        self.get_logger().info(f'scenario {self.scenario.name!r} from {path}')
        self.diagnose(OK, f'scenario {self.scenario.name}', 0, file=str(path))

    def _on_input(self, msg: SetpointMsg) -> None:
        try:
            sp = setpoint_from_msg(msg)
            problem = self.input.offer(sp)
        except Exception as err:  # noqa: BLE001 - never crash on a malformed message
            problem = f'setpoint_in refused: malformed message: {err}'
        if problem:
            self.get_logger().warning(problem, throttle_duration_sec=1.0)
            self.diagnose(WARN, problem, self._stamp(max(self._last_clock_k, 0)), force=True,
                          refused=self.input.refused)

    def _stamp(self, k: int) -> int:
        return (self._origin or 0) + k * self.period_ns

    def _publish(self, k: int) -> None:
        msg = self._sent.get(k)
        if msg is None:      # each step's setpoint is computed once (shaping has state)
            sp = self.input.step(self.timeline.at(k * self.period_ns * 1e-9))
            msg = setpoint_to_msg(sp, self._stamp(k))
            self._sent[k] = msg
            for old in [j for j in self._sent if j < k - 2]:
                del self._sent[old]
            if self.input.source != self._source:
                self._source = self.input.source
                self.diagnose(OK, f'setpoint source: {self._source}', self._stamp(k),
                              force=True, source=self._source)
        self._pub.publish(msg)

    def _on_clock(self, msg: ClockMsg) -> None:
        stamp = snap_to_grid(from_time(msg.clock), self.period_ns, DEFAULT_TOLERANCE_NS)
        if stamp is None:
            self.get_logger().warning(f'/clock {from_time(msg.clock)} ns off the step grid: '
                                      'ignored', throttle_duration_sec=1.0)
            return
        if self._origin is None:
            self._origin = stamp          # realtime: the first /clock is step 0
        k = (stamp - self._origin) // self.period_ns
        if k < 0:
            return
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


main = main_for(CommanderNode)
