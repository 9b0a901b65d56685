"""Plant node: the emulated robot in the graph, and the time source of the run.

Publishes ``/clock`` (lockstep), ``imu``, ``joint_states`` and ``truth`` stamped t_k
(``k * period_ns``, integer ns); subscribes ``wheel/torque_cmd`` and
``turntable/torque_cmd`` [N*m, motor shaft].  Topic names: :mod:`unicycle_scenario.topics`.

The time master — start-up wait for ``run.participants``, re-publishing a step without
progress, stall blame, end of run (``run.duration`` or a fall with ``run.end_on_fall``,
exit status 1), realtime period jitter, the run report (``run.report_file``) — is
:class:`unicycle_ros.time_master.TimeMaster` (DESIGN §3); this node integrates a step
when it says so.  In realtime (``graph.mode: realtime``) the newest commands are applied;
a command older than ``graph.command_timeout_periods`` is treated as lost and zero torque
is held (reported on ``/diagnostics``).

Plant-side verdicts on ``/diagnostics`` (DESIGN §8): fall, turntable over-speed and motor
saturation (also on ``truth``), A/D saturation of the wheel-speed and turntable-speed
channels and surface changes (diagnostics only: ``PlantTruth`` has no field for them), each
reported when it changes; the end-of-run report carries the accumulated times
(:meth:`unicycle_plant.plant.Plant.verdicts`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState

from unicycle_model.params import RobotParams
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import PlantTruth, TorqueCommand
from unicycle_ros.convert import from_time, measurement_to_msgs, to_time, truth_to_msg
from unicycle_ros.node import ERROR, OK, WARN, GraphNode, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import CLOCK_QOS, STREAM_QOS
from unicycle_ros.time_master import RunParams, TimeMaster
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.topics import (
    CLOCK,
    IMU,
    JOINT_STATES,
    TRUTH,
    TURNTABLE_TORQUE_CMD,
    WHEEL_TORQUE_CMD,
)

from .params import PlantParams
from .plant import InitialCondition, Plant

__all__ = ['PlantNode', 'RunParams', 'main']

#: The step inputs: name (in messages) -> topic.
COMMANDS = {'wheel': WHEEL_TORQUE_CMD, 'turntable': TURNTABLE_TORQUE_CMD}


class PlantNode(GraphNode):
    """The plant and sensor emulator node."""

    NODE_NAME = 'plant'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME, owns_time=True)
        self.robot = declare_params(self, RobotParams, 'robot').value
        self.params = declare_params(self, PlantParams, 'plant',
                                     on_change=self._on_plant_params).value
        self.run = declare_params(self, RunParams, 'run').value
        self.period_ns = period_ns(self.robot.sensors.sample_rate)
        self.core = Plant(self.robot, self.params, self.run.seed)
        self.core.reset(InitialCondition(
            wheel_speed=self.params.initial_wheel_speed, heading=self.params.initial_heading,
            roll=self.params.initial_roll, pitch=self.params.initial_pitch))

        self._clock_pub = self.create_publisher(ClockMsg, CLOCK, CLOCK_QOS)
        self._imu_pub = self.create_publisher(Imu, IMU, STREAM_QOS)
        self._js_pub = self.create_publisher(JointState, JOINT_STATES, STREAM_QOS)
        self._truth_pub = self.create_publisher(PlantTruth, TRUTH, STREAM_QOS)
        self._subs = [self.create_subscription(TorqueCommand, topic, self._taker(name),
                                               STREAM_QOS)
                      for name, topic in COMMANDS.items()]
        s = self.robot.sensors
        self._rp_var = s.vertical_gyro_noise ** 2
        self._rate_var = s.rate_gyro_noise ** 2
        self._outbox: list = []
        self._flags: dict[str, bool] = {}
        self._surface = self.core.surface
        self._null_meas = self.core.measure()
        self._null_truth = self.core.truth()
        self._latest: dict[str, TorqueCommand] = {}
        self.master = TimeMaster(
            self, self, self.run, self.period_ns, COMMANDS, watched=(IMU,),
            endpoints=DEFAULT_GRAPH.expected_endpoints(
                (*self.run.participants, DEFAULT_GRAPH.time_source.name), self.graph.mode),
            flush=(self._truth_pub, self._imu_pub, self._js_pub, self._diag_pub),
            verdicts=not self.graph.null)
        self.get_logger().info(
            f'plant ready: mode={self.graph.mode}, period={self.period_ns} ns, '
            f'duration={self.run.duration} s, participants={list(self.run.participants)}')

    def _on_plant_params(self, params: PlantParams) -> None:
        """A writable ``plant.*`` parameter changed: the surface switches at the next step."""
        if params.surface != self.params.surface:
            self.core.switch_surface(params.surface)
        self.params = params

    def close(self) -> None:
        """Shutdown before the end of the run (SIGINT): report it interrupted."""
        self.master.close()

    # ------------------------------------------------------------------ messages
    def _taker(self, name: str):
        def take(msg: TorqueCommand) -> None:
            try:
                stamp = from_time(msg.header.stamp)
            except Exception as err:  # noqa: BLE001
                self.get_logger().error(f'{name} command with malformed stamp ignored: {err}')
                return
            if not self.lockstep:
                self._latest[name] = msg
            # lockstep: the step's input; realtime: the step-0 handshake (ignored after)
            self.master.command(name, stamp, msg)
        return take

    # ------------------------------------------------------------------ time source
    def publish_step(self, k: int) -> None:
        """Publish the sensors and truth of step k."""
        stamp = k * self.period_ns
        if self.graph.null:  # null graph: same messages, no plant computation
            meas, state = self._null_meas, self._null_truth
        else:
            meas, state = self.core.measure(), self.core.truth()
        imu, js = measurement_to_msgs(meas, stamp, self._rp_var, self._rate_var)
        truth = truth_to_msg(state, stamp)
        out = [(self._truth_pub, truth), (self._imu_pub, imu), (self._js_pub, js)]
        if self.lockstep:
            clk = ClockMsg()
            clk.clock = to_time(stamp)
            out.insert(0, (self._clock_pub, clk))
        self._outbox = out
        for pub, msg in out:
            pub.publish(msg)

    def republish_step(self, k: int) -> None:
        """Publish step k's messages again (participants answer repeats from their cache)."""
        for pub, msg in self._outbox:
            pub.publish(msg)

    def integrate(self, k: int, inputs: Mapping[str, Any] | None) -> tuple[bool, str]:
        """Integrate from t_k to t_{k+1} with the commands held; report changed flags.

        :param inputs: lockstep: the commands stamped t_k; ``None`` (realtime): the newest
            ones, zero torque for a stale one
        :returns: ``(fallen, roll and pitch text)``
        """
        stamp = k * self.period_ns
        wheel, turntable = (
            self._torque(name, self._fresh(name, stamp) if inputs is None else inputs[name],
                         stamp)
            for name in COMMANDS)
        if not self.graph.null:
            self.core.step(wheel, turntable)
        truth = self._null_truth if self.graph.null else self.core.truth()
        self._report_flags(truth, (k + 1) * self.period_ns)
        return bool(truth.fallen), f'roll {truth.roll:.3f} rad, pitch {truth.pitch:.3f} rad'

    def verdicts(self) -> Mapping[str, float | None]:
        """The plant-side verdicts for the end report [s] (``fall_time`` ``None``: no fall)."""
        return dataclasses.asdict(self.core.verdicts())

    def _fresh(self, name: str, stamp: int) -> TorqueCommand | None:
        """Realtime: the newest command, ``None`` when older than the command timeout."""
        msg = self._latest.get(name)
        if msg is not None:
            age = (stamp - from_time(msg.header.stamp)) // self.period_ns
            if age > self.graph.command_timeout_periods:
                self.diagnose(WARN, f'{name} command stale (older than '
                                    f'{self.graph.command_timeout_periods} periods): zero '
                                    'torque held', stamp, age_periods=age)
                return None
        return msg

    def _torque(self, name: str, msg: TorqueCommand | None, stamp_ns: int) -> float:
        if msg is None:
            return 0.0
        value = float(msg.torque)
        if not math.isfinite(value):
            self.diagnose(ERROR, f'{name} torque command {value!r} refused (zero applied)',
                          stamp_ns)
            return 0.0
        return value

    def _report_flags(self, truth, stamp_ns: int) -> None:
        adc = (False, False) if self.graph.null else self.core.adc_saturated
        extra = {'adc_wheel_saturated': adc[0], 'adc_turntable_saturated': adc[1]}
        surface = truth.surface
        if surface != self._surface and not self.graph.null:
            self._surface = surface
            self.diagnose(OK, f'surface changed to {surface}', stamp_ns, force=True,
                          surface=surface, x=truth.x, y=truth.y)
        for flag, level, text in (('fallen', ERROR, 'fall: roll or pitch beyond the limit'),
                                  ('turntable_overspeed', ERROR, 'turntable over-speed'),
                                  ('wheel_saturated', WARN, 'pitch motor saturated'),
                                  ('turntable_saturated', WARN, 'yaw motor saturated'),
                                  ('adc_wheel_saturated', WARN,
                                   'wheel-speed A/D channel saturated'),
                                  ('adc_turntable_saturated', WARN,
                                   'turntable-speed A/D channel saturated')):
            value = bool(extra[flag] if flag in extra else getattr(truth, flag))
            if value != self._flags.get(flag, False):
                self._flags[flag] = value
                self.diagnose(level if value else OK, text if value else f'{text}: cleared',
                              stamp_ns, force=True, roll=truth.roll, pitch=truth.pitch,
                              turntable_speed=truth.turntable_speed)


main = main_for(PlantNode)
