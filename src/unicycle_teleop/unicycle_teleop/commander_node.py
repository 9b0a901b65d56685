"""Setpoint commander node: the scenario timeline, overridden by live operator inputs.

Publishes ``setpoint`` (reliable, transient-local, stamped with the step it applies from)
and ``commander/status`` (mode, source in charge, event, refusals; one per setpoint).  The
setpoint comes from the live source of highest priority -- ``joy``, ``cmd_vel``,
``setpoint_in`` (:mod:`unicycle_teleop.live_sources_node`; the ``ros2 topic pub`` default
QoS; priorities, timeouts, stick mapping, shaping and failsafe in ``teleop.*``,
``config/teleop.yaml``) -- else from the scenario's timeline
(:class:`~unicycle_teleop.operator_commander.OperatorCommander`).

It follows the time master's ``/clock`` in both modes (one start instant for the graph)
and the sensors (``imu``, ``joint_states``: the dead reckoning of the hold mode, every
step): it publishes the setpoint for t_k at ``/clock`` t_k and the one for t_{k+1} once
it also holds the sensors of t_k, so the setpoints depend only on the step's inputs
(lockstep determinism, hold mode included) and the controllers never wait on the
commander (the setpoint of t_{k+1} is out while they compute t_k).  Lockstep: ``/clock``
is simulated time k·T.
Realtime: ``/clock`` carries the ROS time of the step (``origin + k·T``); the scenario's
time is counted from the first ``/clock`` heard -- step 0, which the time master
publishes, and re-publishes, before its wall clock starts -- so the timeline runs on the
plant's timeline, not from the commander's creation.  Live demands count from the step
they arrive in (a demand that arrived before the ``/clock`` of t_k shapes the setpoint
for t_{k+1}; source timeouts count in steps of T, simulated or wall); their header stamps
are not used.

Parameters: ``commander.scenario`` (a file path, or a name in ``config/scenarios``),
``teleop.*``, ``setpoint_limits.*``, ``robot.*`` (sample rate, wheel radius), ``graph.*``.
A malformed scenario stops start-up with the file, the key and the problem (exit 2).
"""

from __future__ import annotations

from typing import Any

from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState

from unicycle_lockstep.stamp_gate import DEFAULT_TOLERANCE_NS, StampGate, snap_to_grid
from unicycle_lockstep.step_inputs import measurement_from_msgs
from unicycle_model.params import RobotParams
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Measurement, all_finite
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
from .teleop_params import CommanderParams, TeleopParams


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
        self.core = OperatorCommander(teleop, limits, self.timeline.at(0.0), self._dt,
                                      robot.wheel.radius)
        self._pub = self.create_publisher(SetpointMsg, T.SETPOINT, qos_for(T.SETPOINT))
        self._status_pub = self.create_publisher(StatusMsg, T.COMMANDER_STATUS,
                                                 qos_for(T.COMMANDER_STATUS))
        self._sent: dict[int, tuple[SetpointMsg, StatusMsg]] = {}
        self._next_k = 0  # first step whose setpoint is not yet published
        self._last_clock_k = -1
        self._sensed_k = -1   # last step whose sensors have arrived
        self._sensors: dict[int, Measurement | None] = {}   # by step, until used
        self._origin: int | None = 0 if self.lockstep else None   # stamp of step 0 [ns]
        self.live = LiveSources(self, self.core, JoyMapper(teleop.joy), robot.wheel.radius,
                                self._now, lambda: self._stamp(max(self._last_clock_k, 0)))
        self._sub = self.create_subscription(ClockMsg, T.CLOCK, self._on_clock, qos_for(T.CLOCK))
        self._gate = StampGate([T.IMU, T.JOINT_STATES], self._on_sensors,
                               period_ns=self.period_ns, run_id=self.graph.run_id)
        self._sensor_subs = [
            self.create_subscription(cls, topic, self._sensor_taker(topic), qos_for(topic))
            for topic, cls in ((T.IMU, Imu), (T.JOINT_STATES, JointState))]
        # its own /clock subscription sets its ROS clock: rclpy's second one is dropped
        self._own_clock = self.follow_step_clock()
        self.get_logger().info(f'scenario {self.scenario.name!r} from {path}')
        self.diagnose(OK, f'scenario {self.scenario.name}', 0, file=str(path))

    def _now(self) -> float:
        """Time of the last step heard [s since step 0]: the clock of the source timeouts."""
        return max(self._last_clock_k, 0) * self._dt

    def _stamp(self, k: int) -> int:
        return (self._origin or 0) + k * self.period_ns

    def _compute(self, k: int) -> tuple[SetpointMsg, StatusMsg]:
        """Setpoint and status of step ``k`` (each step computed once, in order: the
        shaping and the failsafe have state), from the inputs up to step k - 1.  The
        timeline is read at ``(k*T_ns)*1e-9`` s, as the in-process runner reads it (``k*T``
        in float differs in the last bits)."""
        timeline = self.timeline.at((k * self.period_ns) * 1e-9)
        status = self.core.step(max(k - 1, 0) * self._dt, self._dt, timeline)
        stamp = self._stamp(k)
        if status.event:
            self._report(status, stamp)
        return (setpoint_to_msg(status.setpoint, stamp, self.graph.run_id),
                self._status_msg(status, stamp))

    def _status_msg(self, status: CommanderStatus, stamp: int) -> StatusMsg:
        msg = StatusMsg()
        msg.header.stamp = to_time(stamp)
        msg.run_id = self.graph.run_id
        msg.mode, msg.source, msg.event = status.mode, status.source, status.event
        msg.wheel_speed, msg.heading = status.setpoint.wheel_speed, status.setpoint.heading
        refused = self.core.refused
        msg.refused_joy, msg.refused_cmd_vel = refused['joy'], refused['cmd_vel']
        msg.refused_setpoint_in = refused['setpoint_in']
        return msg

    def _report(self, status: CommanderStatus, stamp: int) -> None:
        if status.mode == 'failsafe':
            self.get_logger().warning(status.event)
        else:
            self.get_logger().info(status.event)
        self.diagnose(WARN if status.mode == 'failsafe' else OK, status.event, stamp,
                      force=True, mode=status.mode, source=status.source)

    def _sensor_taker(self, name: str) -> Any:
        def take(msg: Any) -> None:
            try:
                stamp = from_time(msg.header.stamp)
            except Exception as err:  # noqa: BLE001 - malformed header
                self.get_logger().error(f'{name}: malformed message ignored: {err}')
                return
            self._gate.put(name, stamp, msg)
        return take

    def _on_sensors(self, stamp: int, got: dict[str, Any]) -> None:
        """The sensors of one step: kept until the setpoint they feed is computed."""
        if self._origin is None:
            self._origin = stamp          # realtime: the sensors of step 0 came first
        k = (stamp - self._origin) // self.period_ns
        if k <= self._sensed_k:
            return
        try:
            m: Measurement | None = measurement_from_msgs(got[T.IMU], got[T.JOINT_STATES])
            if not all_finite(m):
                raise ValueError(f'non-finite sensor value in {m}')
        except Exception as err:  # noqa: BLE001 - never crash on a message
            self.get_logger().warning(f'sensor input refused (dead reckoning holds): {err}',
                                      throttle_duration_sec=1.0)
            m = None
        self._sensors[k] = m
        self._sensed_k = k
        self._advance()

    def _advance(self) -> None:
        """Publish every setpoint whose inputs are in: t_k once /clock t_k is heard,
        t_{k+1} once the sensors of t_k are too.  The sensors of t_k go into the dead
        reckoning just before the setpoint of t_{k+1} is computed, whichever arrived
        first (deterministic)."""
        if self._last_clock_k < 0:
            return
        last = min(self._last_clock_k, self._sensed_k) + 1
        for j in range(self._next_k, last + 1):
            if j >= 1:
                m = self._sensors.pop(j - 1, None)
                if m is not None:
                    self.core.observe(m)
            self._publish(j)
        self._next_k = max(self._next_k, last + 1)

    def _publish(self, k: int) -> None:
        if k not in self._sent:
            self._sent[k] = self._compute(k)
            for old in [j for j in self._sent if j < k - 2]:
                del self._sent[old]
        sp, status = self._sent[k]
        self._pub.publish(sp)
        self._status_pub.publish(status)

    def _on_clock(self, msg: ClockMsg) -> None:
        stamp = snap_to_grid(from_time(msg.clock), self.period_ns, DEFAULT_TOLERANCE_NS)
        if stamp is None:
            self.get_logger().warning(f'/clock {from_time(msg.clock)} ns off the step grid: '
                                      'ignored', throttle_duration_sec=1.0)
            return
        if self._own_clock:
            self.set_step_time(stamp)
        if self._origin is None:
            self._origin = stamp          # realtime: the first /clock is step 0
        k = (stamp - self._origin) // self.period_ns
        if k < 0:
            return
        if k <= self._last_clock_k:
            # a re-delivered step (the plant saw no progress): the first delivery of our
            # answer may have been lost at start-up, so publish it again (unchanged).
            for j in (k, k + 1):
                if j < self._next_k:
                    self._publish(j)
            return
        self._last_clock_k = k
        self._advance()


main = main_for(CommanderNode)
