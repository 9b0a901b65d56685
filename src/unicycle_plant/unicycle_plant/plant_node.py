"""Plant node: the emulated robot in the graph, and the time source of the run.

Publishes ``/clock`` (lockstep), ``imu``, ``joint_states`` and ``truth`` stamped t_k
(``k * period_ns``, integer ns); subscribes ``wheel/torque_cmd`` and
``turntable/torque_cmd`` [N*m, motor shaft].  Topic names: :mod:`unicycle_scenario.topics`.

The time master — start-up wait for ``run.participants``, re-publishing a step without
progress, stall blame, end of run (``run.duration`` or a fall with ``run.end_on_fall``,
exit status 1), realtime period jitter, the run report (``run.report_file``) — is
:class:`unicycle_ros.time_master.TimeMaster` (docs/design.md); this node integrates a step
when it says so.  Lockstep: a command drives only the step it is stamped for, once that
step is out (a future-stamped one is refused, reported).  Realtime (``graph.mode:
realtime``): stamps are ROS time on the step grid (``origin + k * period_ns``); each
input is a :class:`unicycle_lockstep.command_slot.CommandSlot` -- the newest command by stamp,
neither future-stamped nor older than ``graph.command_timeout_periods``, finite; the rest
is refused, reported.  A stale input gets ``graph.command_loss`` for
``graph.command_grace_periods``, then is reported uncontrolled; the time master ends the
run when it stays silent ``graph.dead_after`` (exit status 3).  ``/clock`` is published in
both modes (the commander follows it; realtime: it carries the ROS time of the step).
In both modes a command whose ``run_id`` is not ``graph.run_id`` (another run's, a
foreign publisher's) is refused, reported, before anything else: it can neither win nor
stall a step (docs/design.md, run id); ``truth`` carries the run id too.  Any publisher
outside the topology on the graph's topics -- whatever its run id -- ends the run before
the step it could drive is integrated (the time master's publisher guard,
docs/design.md#security).

Plant-side verdicts on ``/diagnostics``: fall, turntable over-speed and motor
saturation (also on ``truth``), A/D saturation of the wheel-speed and turntable-speed
channels and surface changes (diagnostics only: ``PlantTruth`` has no field for them), each
reported when it changes; a turntable over-speed that lasts ``OVERSPEED_SUSTAINED`` or
longer is reported again (ERROR, ``sustained``, with its duration and the run's total) at
that mark and every ``OVERSPEED_SUSTAINED`` after; the end-of-run report carries the
accumulated times (:meth:`unicycle_plant.plant.Plant.verdicts`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState

from unicycle_lockstep.command_slot import CommandSlot
from unicycle_lockstep.lockstep_master import RunParams
from unicycle_model.params import RobotParams
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import PlantTruth, TorqueCommand
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_ros.convert import (
    from_time,
    measurement_to_msgs,
    refill_measurement_msgs,
    refill_truth_msg,
    set_stamp,
    truth_to_msg,
)
from unicycle_ros.node import ERROR, OK, WARN, GraphNode, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import CLOCK_QOS, STREAM_QOS, qos_for
from unicycle_ros.time_master import TimeMaster
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.topics import (
    CLOCK,
    IMU,
    JOINT_STATES,
    SETPOINT,
    TRUTH,
    TURNTABLE_TORQUE_CMD,
    WHEEL_TORQUE_CMD,
)

from .params import PlantParams
from .plant import InitialCondition, Plant
from .sustained import Sustained

__all__ = ['PlantNode', 'main']

#: The step inputs: name (in messages) -> topic.
COMMANDS = {'wheel': WHEEL_TORQUE_CMD, 'turntable': TURNTABLE_TORQUE_CMD}
#: the plant's flags reported on change: truth field (the first four) or A/D channel
#: (``Plant.adc_saturated``: wheel, turntable), level, text
_FLAGS = (('fallen', ERROR, 'fall: roll or pitch beyond the limit'),
          ('turntable_overspeed', ERROR, 'turntable over-speed'),
          ('wheel_saturated', WARN, 'pitch motor saturated'),
          ('turntable_saturated', WARN, 'yaw motor saturated'),
          ('adc_wheel_saturated', WARN, 'wheel-speed A/D channel saturated'),
          ('adc_turntable_saturated', WARN, 'turntable-speed A/D channel saturated'))
#: a turntable over-speed lasting this long is "sustained" (reported again) [s simulated]
OVERSPEED_SUSTAINED = 1.0


class PlantNode(GraphNode):
    """The plant and sensor emulator node."""

    NODE_NAME = 'plant'
    #: the time master collects the plant-side verdicts for the run report
    VERDICTS = True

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
        self._cmd_subs = dict(zip(COMMANDS, self._subs, strict=True))
        s = self.robot.sensors
        self._rp_var = s.vertical_gyro_noise ** 2
        self._rate_var = s.rate_gyro_noise ** 2
        self._outbox: list = []
        #: ``(k, truth at t_k)`` built by integrate for its flags, reused by publish_step
        self._truth_cache: tuple[int, Any] | None = None
        self._flags: dict[str, bool] = {}
        self._surface = self.core.surface
        #: the measurement and truth at t_0, before any step
        self.initial_measurement = self.core.measure()
        self.initial_truth = self.core.truth()
        # the step's messages, allocated once and refilled (serialized when published)
        imu, js = measurement_to_msgs(self.initial_measurement, 0, self._rp_var, self._rate_var)
        self._msgs = (ClockMsg(), imu, js,
                      truth_to_msg(self.initial_truth, 0, self.graph.run_id))
        g = self.graph
        self._slots = {name: CommandSlot(name, self.period_ns, g.command_timeout_periods,
                                         g.command_grace_periods, g.command_loss,
                                         run_id=g.run_id,
                                         topic=self.resolve_topic_name(COMMANDS[name]))
                       for name in COMMANDS}
        self._slot_state: dict[str, str] = {}
        self._overspeed = Sustained(max(1, round(OVERSPEED_SUSTAINED * 1e9 / self.period_ns)))
        self.master = TimeMaster(
            self, self, self.run, self.period_ns, COMMANDS, watched=(IMU,),
            endpoints=DEFAULT_GRAPH.expected_endpoints(
                (*self.run.participants, DEFAULT_GRAPH.time_source.name), self.graph.mode),
            flush=(self._truth_pub, self._imu_pub, self._js_pub, self._diag_pub),
            verdicts=self.VERDICTS,
            heartbeats={} if self.lockstep else {'setpoint': SETPOINT},
            matches=DEFAULT_GRAPH.expected_matches(
                (*self.run.participants, DEFAULT_GRAPH.time_source.name), self.graph.mode),
            guarded=DEFAULT_GRAPH.guarded_topics())
        if not self.lockstep:   # realtime: the commander answers every step: its heartbeat
            self._sp_sub = self.create_subscription(SetpointMsg, SETPOINT, self._heartbeat,
                                                    qos_for(SETPOINT))
        self.get_logger().info(
            f'plant ready: mode={self.graph.mode}, period={self.period_ns} ns, '
            f'duration={self.run.duration} s, participants={list(self.run.participants)}')

    def _heartbeat(self, msg: SetpointMsg) -> None:
        """Realtime: the commander's setpoint (another run's is no heartbeat of this one)."""
        if msg.run_id == self.graph.run_id or not self.graph.run_id:
            self.master.heard('setpoint')

    def _on_plant_params(self, params: PlantParams) -> None:
        """A writable ``plant.*`` parameter changed: the surface switches at the next step."""
        if params.surface != self.params.surface:
            self.core.switch_surface(params.surface)
            self._truth_cache = None            # the next truth shows the new surface
        self.params = params

    def close(self) -> None:
        """Shutdown before the end of the run (SIGINT): report it interrupted."""
        self.master.close()

    # ------------------------------------------------------------------ messages
    def _taker(self, name: str):
        def take(msg: TorqueCommand) -> None:
            # a sample of a writer the graph view does not name yet: refused, run halted
            if not self.master.admit(name, self._cmd_subs[name].get_publisher_count()):
                return
            try:
                stamp = from_time(msg.header.stamp)
            except Exception as err:  # noqa: BLE001
                self.get_logger().error(f'{name} command with malformed stamp ignored: {err}')
                return
            machine = self.master.machine
            if not self.lockstep and (machine.started or machine.priming):
                reason = self._slots[name].offer(stamp, float(msg.torque),
                                                 self.master.stamp_ns, msg.run_id)
                if reason is not None:
                    self.master.refused(name, stamp, reason)
                    return
            # lockstep: the step's input; realtime: the step-0 handshake, then liveness
            self.master.command(name, stamp, msg)
        return take

    # ------------------------------------------------------------------ time source
    def publish_step(self, k: int) -> None:
        """Publish the sensors and truth of step k.

        The controllers' inputs go out first (``imu``, ``joint_states``), then ``/clock``
        (the commander answers one step ahead: it is off the step's critical path) and
        ``truth`` (the recorder only), built after the sensors are out (off the critical path).
        """
        stamp = self.master.stamp_of(k)
        clk, imu, js, truth = self._msgs
        refill_measurement_msgs(imu, js, self.measure(), stamp)
        set_stamp(clk.clock, stamp)
        self._imu_pub.publish(imu)
        self._js_pub.publish(js)
        self._clock_pub.publish(clk)
        refill_truth_msg(truth, self._truth_at(k), stamp)
        self._truth_pub.publish(truth)
        self._outbox = [(self._imu_pub, imu), (self._js_pub, js), (self._clock_pub, clk),
                        (self._truth_pub, truth)]

    def measure(self):
        """The sensors' measurement at the current step."""
        return self.core.measure()

    def advance(self, wheel: float, turntable: float):
        """Integrate the core one period with the torques held; its truth after."""
        self.core.step(wheel, turntable)
        return self.core.truth()

    def _truth_at(self, k: int):
        """The core's truth at t_k: the one :meth:`integrate` built for the flags when it
        integrated up to t_k (nothing changed the core since), else built now."""
        cached, self._truth_cache = self._truth_cache, None
        if cached is not None and cached[0] == k:
            return cached[1]
        return self.core.truth()

    def republish_step(self, k: int) -> None:
        """Publish step k's messages again (participants answer repeats from their cache)."""
        for pub, msg in self._outbox:
            pub.publish(msg)

    def integrate(self, k: int, inputs: Mapping[str, Any] | None) -> tuple[bool, str]:
        """Integrate from t_k to t_{k+1} with the commands held; report changed flags.

        :param inputs: lockstep: the commands stamped t_k; ``None`` (realtime): each
            input's :class:`CommandSlot`
        :returns: ``(fallen, roll and pitch text)``
        """
        stamp = self.master.stamp_of(k)
        if inputs is None:
            wheel, turntable = (self._slot_torque(name, stamp) for name in COMMANDS)
        else:
            wheel, turntable = (self._torque(name, inputs[name], stamp) for name in COMMANDS)
        truth = self.advance(wheel, turntable)
        self._truth_cache = (k + 1, truth)     # publish_step(k + 1) sends this one
        self._report_flags(truth, self.master.stamp_of(k + 1))
        return bool(truth.fallen), (f'roll {truth.roll:.3f} rad, pitch {truth.pitch:.3f} rad'
                                    if truth.fallen else '')   # no text on the period path

    def verdicts(self) -> Mapping[str, float | None]:
        """The plant-side verdicts for the end report [s] (``fall_time`` ``None``: no fall)."""
        return dataclasses.asdict(self.core.verdicts())

    def _slot_torque(self, name: str, stamp: int) -> float:
        """Realtime: the torque of input ``name`` for the step stamped ``stamp``; a change
        of its state (fresh, grace, lost) is reported."""
        out = self._slots[name].at(stamp)
        if out.state != self._slot_state.get(name, 'fresh'):
            g = self.graph
            if out.state == 'grace':
                self.diagnose(WARN, f'{name} command stale (older than '
                                    f'{g.command_timeout_periods} periods): {g.command_loss} '
                                    f'for {g.command_grace_periods} periods', stamp,
                              force=True, age_periods=out.age_periods, torque=out.value)
            elif out.state == 'lost':
                self.diagnose(ERROR, f'{name} command lost: robot uncontrolled '
                                     f'({out.age_periods} periods without a command)', stamp,
                              force=True, age_periods=out.age_periods)
            elif out.state == 'fresh':
                self.diagnose(OK, f'{name} command fresh again', stamp, force=True)
        self._slot_state[name] = out.state
        return out.value

    def _report_sustained_overspeed(self, truth, stamp_ns: int) -> None:
        """A turntable over-speed lasting :data:`OVERSPEED_SUSTAINED` and every further
        :data:`OVERSPEED_SUSTAINED`: ERROR on ``/diagnostics`` with its duration."""
        periods = self._overspeed.update(bool(truth.turntable_overspeed))
        if periods is not None:
            lasted = periods * self.period_ns * 1e-9
            self.diagnose(ERROR, f'turntable over-speed sustained for {lasted:.1f} s', stamp_ns,
                          force=True, sustained=f'{lasted:.3f}',
                          overspeed_time=f'{self.core.verdicts().overspeed_time:.3f}',
                          turntable_speed=truth.turntable_speed,
                          limit=self.params.turntable_overspeed_limit)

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
        self._report_sustained_overspeed(truth, stamp_ns)
        adc = self.core.adc_saturated
        surface = truth.surface
        if surface != self._surface:
            self._surface = surface
            self.diagnose(OK, f'surface changed to {surface}', stamp_ns, force=True,
                          surface=surface, x=truth.x, y=truth.y)
        flags = self._flags
        for i, (flag, level, text) in enumerate(_FLAGS):   # truth's flags, then the A/D's
            value = bool(getattr(truth, flag) if i < 4 else adc[i - 4])
            if value != flags.get(flag, False):
                self._flags[flag] = value
                self.diagnose(level if value else OK, text if value else f'{text}: cleared',
                              stamp_ns, force=True, roll=truth.roll, pitch=truth.pitch,
                              turntable_speed=truth.turntable_speed)


main = main_for(PlantNode)
