"""Plant node: the emulated robot in the graph, and the owner of time in lockstep.

Publishes ``/clock`` (lockstep), ``imu``, ``joint_states`` and ``truth`` stamped t_k;
subscribes ``wheel/torque_cmd`` and ``turntable/torque_cmd`` [N*m, motor shaft].

Lockstep (``graph.mode: lockstep``, DESIGN §3): publish step k, wait until both commands
stamped t_k have arrived, integrate to t_{k+1} with them held, repeat.  Start-up waits
until every participant of ``run.participants`` is in the graph.  With no progress for
``graph.resend_after`` the step is re-published (participants answer repeats from their
cache); after ``graph.stall_timeout`` the plant reports the missing command topics and the
participants gone from the graph by name, and exits with status 3 — never a silent hang.

Realtime (``graph.mode: realtime``): once the participants are in the graph, a steady
wall-clock timer steps at 18.2 Hz and applies the newest commands; a command older than
``graph.command_timeout_periods`` is treated as lost and zero torque is held (reported on
``/diagnostics``).  The run's end report gives the period jitter (p99, max) and the
number of missed periods.

The run ends after ``run.duration`` seconds of simulated time, or at a fall when
``run.end_on_fall`` (exit status 1).

Plant-side verdicts on ``/diagnostics`` (DESIGN §8): fall, turntable over-speed and motor
saturation (also on ``truth``), A/D saturation of the wheel-speed and turntable-speed
channels and surface changes (diagnostics only: ``PlantTruth`` has no field for them), each
reported when it changes; the end-of-run report carries the accumulated times
(:meth:`unicycle_plant.plant.Plant.verdicts`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from unicycle_model.paramset import ParamSet, param
from unicycle_model.params import RobotParams
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import PlantTruth, TorqueCommand
from unicycle_ros.convert import from_time, measurement_to_msgs, to_time, truth_to_msg
from unicycle_ros.lockstep import StampGate
from unicycle_ros.node import (ERROR, EXIT_FAILED, EXIT_OK, EXIT_STALLED, OK, WARN, GraphNode,
                               main_for)
from unicycle_ros.params import declare_params
from unicycle_ros.qos import CLOCK_QOS, DIAGNOSTICS_QOS, STREAM_QOS

from .params import PlantParams
from .plant import InitialCondition, Plant


@dataclass(frozen=True)
class RunParams(ParamSet):
    """One run of the plant (``run.*``), set per scenario by the runner."""

    duration: float = param('s', 0.0, 1e6, doc='simulated duration of the run (0: unlimited)',
                            source='scenario file')
    seed: int = param('', 0, 2**31 - 1, doc='random seed of the plant (sensor noise, bias walk)',
                      source='scenario file')
    participants: str = param('', doc='comma-separated node names the lockstep waits for',
                              source='graph runner')
    end_on_fall: bool = param('', doc='end the run when the robot falls', source='DESIGN §8')
    startup_timeout: float = param('s (wall)', 0.1, 600.0,
                                   doc='give up when participants do not appear in time',
                                   source='design choice')


class PlantNode(GraphNode):
    """The plant and sensor emulator node."""

    NODE_NAME = 'plant'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME)
        self.robot = declare_params(self, RobotParams, 'robot').value
        self.params = declare_params(self, PlantParams, 'plant',
                                     on_change=self._on_plant_params).value
        self.run = declare_params(self, RunParams, 'run').value
        self.period = period_ns(self.robot.sensors.sample_rate)
        self.core = Plant(self.robot, self.params, self.run.seed)
        self.core.reset(InitialCondition(
            wheel_speed=self.params.initial_wheel_speed, heading=self.params.initial_heading,
            roll=self.params.initial_roll, pitch=self.params.initial_pitch))
        self._participants = [p.strip() for p in self.run.participants.split(',') if p.strip()]
        self._end_k = (math.ceil(self.run.duration * 1e9 / self.period)
                       if self.run.duration > 0 else None)

        self._clock_pub = self.create_publisher(ClockMsg, '/clock', CLOCK_QOS)
        self._imu_pub = self.create_publisher(Imu, 'imu', STREAM_QOS)
        self._js_pub = self.create_publisher(JointState, 'joint_states', STREAM_QOS)
        self._truth_pub = self.create_publisher(PlantTruth, 'truth', STREAM_QOS)
        self._subs = [
            self.create_subscription(TorqueCommand, 'wheel/torque_cmd', self._taker('wheel'),
                                     STREAM_QOS),
            self.create_subscription(TorqueCommand, 'turntable/torque_cmd',
                                     self._taker('turntable'), STREAM_QOS),
        ]
        self._cmd_topic = {'wheel': self._subs[0].topic_name,
                           'turntable': self._subs[1].topic_name}
        self._waiting: dict[str, list[str]] = {}   # node FQN -> topics it waits for
        self._publishers_seen: dict[str, set[str]] = {}
        if self.lockstep:
            self._diag_sub = self.create_subscription(DiagnosticArray, '/diagnostics',
                                                      self._on_diagnostics, DIAGNOSTICS_QOS)
        s = self.robot.sensors
        self._rp_var = s.vertical_gyro_noise ** 2
        self._rate_var = s.rate_gyro_noise ** 2
        self._k = 0
        self._outbox: list = []
        self._started = False
        self._finished = False
        self._t0 = time.monotonic()
        self._progress = time.monotonic()
        self._resent = self._progress
        self._flags: dict[str, bool] = {}
        self._surface = self.core.surface
        self._null_meas = self.core.measure()
        self._null_truth = self.core.truth()
        self.wall_time = 0.0
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._gate = StampGate(['wheel', 'turntable'], self._on_commands)
        self._latest: dict[str, TorqueCommand] = {}
        self._ticks: list[float] = []   # realtime: wall time of every period [s]
        self._watch = self.create_timer(0.02, self._watchdog, clock=self._steady)
        self.get_logger().info(
            f'plant ready: mode={self.graph.mode}, period={self.period} ns, '
            f'duration={self.run.duration} s, participants={self._participants}')

    def _on_plant_params(self, params: PlantParams) -> None:
        """A writable ``plant.*`` parameter changed: the surface switches at the next step."""
        if params.surface != self.params.surface:
            self.core.switch_surface(params.surface)
        self.params = params

    # ------------------------------------------------------------------ messages
    def _taker(self, name: str):
        def take(msg: TorqueCommand) -> None:
            try:
                stamp = from_time(msg.header.stamp)
            except Exception as err:  # noqa: BLE001
                self.get_logger().error(f'{name} command with malformed stamp ignored: {err}')
                return
            if self.lockstep:
                self._gate.put(name, stamp, msg)
            else:
                self._latest[name] = msg
        return take

    def _publish_step(self) -> None:
        """Publish the sensors and truth of the current step k."""
        stamp = self._k * self.period
        t = to_time(stamp)
        if self.graph.null:  # null graph: same messages, no plant computation
            meas, state = self._null_meas, self._null_truth
        else:
            meas, state = self.core.measure(), self.core.truth()
        imu, js = measurement_to_msgs(meas, stamp, self._rp_var, self._rate_var)
        truth = truth_to_msg(state, stamp)
        out = [(self._truth_pub, truth), (self._imu_pub, imu), (self._js_pub, js)]
        if self.lockstep:
            clk = ClockMsg()
            clk.clock = t
            out.insert(0, (self._clock_pub, clk))
        self._outbox = out
        for pub, msg in out:
            pub.publish(msg)

    def _torque(self, name: str, msg: TorqueCommand | None, stamp_ns: int) -> float:
        if msg is None:
            return 0.0
        value = float(msg.torque)
        if not math.isfinite(value):
            self.diagnose(ERROR, f'{name} torque command {value!r} refused (zero applied)',
                          stamp_ns)
            return 0.0
        return value

    def _advance(self, wheel: float, turntable: float, stamp_ns: int) -> None:
        if not self.graph.null:
            self.core.step(wheel, turntable)
        self._k += 1
        truth = self._null_truth if self.graph.null else self.core.truth()
        self._report_flags(truth, self._k * self.period)
        if truth.fallen and self.run.end_on_fall:
            self._publish_step()
            self._finish(EXIT_FAILED, f'fall at t = {self._k * self.period * 1e-9:.3f} s '
                                      f'(roll {truth.roll:.3f} rad, pitch {truth.pitch:.3f} rad)')
            return
        if self._end_k is not None and self._k >= self._end_k:
            self._publish_step()
            self._finish(EXIT_OK, f'run complete: {self._k} steps, '
                                  f'{self._k * self.period * 1e-9:.3f} s')
            return
        self._publish_step()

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

    # ------------------------------------------------------------------ lockstep
    def _on_commands(self, stamp_ns: int, got: dict) -> None:
        if self._finished or stamp_ns != self._k * self.period:
            return
        self._progress = time.monotonic()
        self._advance(self._torque('wheel', got['wheel'], stamp_ns),
                      self._torque('turntable', got['turntable'], stamp_ns), stamp_ns)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Track which participant waits for which topic (lockstep stall reports)."""
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if 'waiting_for' in values:
                self._waiting[status.name] = [t for t in values['waiting_for'].split(',') if t]
            elif status.message == 'running':
                self._waiting.pop(status.name, None)

    def _publishers_of(self, topic: str) -> set[str]:
        """Publishing nodes (FQN) of a topic, now or seen since start-up."""
        now = {f'{i.node_namespace.rstrip("/")}/{i.node_name}'
               for i in self.get_publishers_info_by_topic(topic)}
        seen = self._publishers_seen.setdefault(topic, set())
        seen |= now
        return set(seen)

    def _remember_publishers(self) -> None:
        for topic, _types in self.get_topic_names_and_types():
            self._publishers_of(topic)

    def _blame(self, topics: list[str]) -> tuple[list[str], list[str]]:
        """The stalled participants behind missing topics, and the chain of waits.

        A participant that publishes a missing topic and itself reports waiting for
        inputs passes the blame upstream; one that reports nothing is stalled (dead,
        hung, or its messages lost).
        """
        me = self.get_fully_qualified_name()
        stalled: list[str] = []
        chain: list[str] = []
        frontier, seen = list(topics), set(topics)
        while frontier:
            topic = frontier.pop(0)
            pubs = sorted(self._publishers_of(topic) - {me})
            if not pubs:
                stalled.append(f'(no publisher of {topic})')
            for node in pubs:
                waits = self._waiting.get(node)
                if waits:
                    chain.append(f'{node.rsplit("/", 1)[-1]} waits for {", ".join(waits)}')
                    frontier += [w for w in waits if w not in seen]
                    seen.update(waits)
                elif node.rsplit('/', 1)[-1] not in stalled:
                    stalled.append(node.rsplit('/', 1)[-1])
        return stalled, chain

    def _missing_participants(self) -> list[str]:
        present = {name for name, _ns in self.get_node_names_and_namespaces()}
        return [p for p in self._participants if p not in present]

    def _watchdog(self) -> None:
        if self._finished:
            return
        now = time.monotonic()
        if not self._started:
            missing = self._missing_participants()
            if not missing and self.count_subscribers('imu') >= 1 \
                    and self.count_publishers('turntable/torque_cmd') >= 1 \
                    and self.count_publishers('wheel/torque_cmd') >= 1:
                self._started = True
                self._t0 = self._progress = self._resent = now
                self._remember_publishers()
                self.get_logger().info(f'{self.graph.mode} started')
                self.diagnose(OK, f'{self.graph.mode} started', 0,
                              participants=','.join(self._participants))
                self._publish_step()
                if not self.lockstep:
                    self._ticks.append(now)
                    self._timer = self.create_timer(self.period * 1e-9, self._realtime_tick,
                                                    clock=self._steady)
            elif now - self._t0 > self.run.startup_timeout:
                self._finish(EXIT_STALLED, f'{self.graph.mode} could not start: participants '
                                           'missing from the graph: '
                                           f'{", ".join(missing) or "none"}; '
                                           'command publishers: wheel '
                                           f'{self.count_publishers("wheel/torque_cmd")}, '
                                           'turntable '
                                           f'{self.count_publishers("turntable/torque_cmd")}')
            return
        if not self.lockstep:
            return
        idle = now - self._progress
        if idle > self.graph.stall_timeout:
            waiting = [self._cmd_topic[n] for n in self._gate.missing()]
            stalled, chain = self._blame(waiting)
            gone = self._missing_participants()
            self._finish(EXIT_STALLED,
                         f'lockstep stalled at t = {self._k * self.period * 1e-9:.3f} s '
                         f'(step {self._k}): stalled participant(s): '
                         f'{", ".join(stalled) or "unknown"}; plant waits for '
                         f'{", ".join(waiting) or "nothing"}'
                         + (f'; {"; ".join(chain)}' if chain else '')
                         + f' (no progress for {idle:.1f} s; gone from the graph: '
                         f'{", ".join(gone) or "none"})',
                         stalled=','.join(stalled), waiting_for=','.join(waiting))
        elif now - self._resent > self.graph.resend_after and idle > self.graph.resend_after:
            self._resent = now
            for pub, msg in self._outbox:
                pub.publish(msg)

    # ------------------------------------------------------------------ realtime
    def _realtime_tick(self) -> None:
        if self._finished:
            return
        self._ticks.append(time.monotonic())
        stamp = self._k * self.period
        torques = []
        for name in ('wheel', 'turntable'):
            msg = self._latest.get(name)
            if msg is not None:
                age = (stamp - from_time(msg.header.stamp)) // self.period
                if age > self.graph.command_timeout_periods:
                    self.diagnose(WARN, f'{name} command stale (older than '
                                        f'{self.graph.command_timeout_periods} periods): zero '
                                        'torque held', stamp, age_periods=age)
                    msg = None
            torques.append(self._torque(name, msg, stamp))
        self._advance(torques[0], torques[1], stamp)

    def _jitter(self) -> dict[str, str]:
        """Realtime: deviation of the tick periods from the nominal period."""
        nominal = self.period * 1e-9
        periods = [b - a for a, b in zip(self._ticks, self._ticks[1:])]
        dev = sorted(abs(p - nominal) * 1e3 for p in periods)
        p99 = dev[min(len(dev) - 1, int(0.99 * len(dev)))]
        missed = sum(1 for p in periods if p > 1.5 * nominal)
        return {'jitter_p99_ms': f'{p99:.3f}', 'jitter_max_ms': f'{dev[-1]:.3f}',
                'missed_periods': str(missed)}

    # ------------------------------------------------------------------ ending
    def _finish(self, code: int, message: str, **values: object) -> None:
        self._finished = True
        self.wall_time = time.monotonic() - self._t0
        sim = self._k * self.period * 1e-9
        rtf = sim / self.wall_time if self.wall_time > 0 else float('nan')
        level = OK if code == EXIT_OK else ERROR
        if not self.graph.null:
            v = self.core.verdicts()
            values.update(
                fall_time='none' if v.fall_time is None else f'{v.fall_time:.3f}',
                overspeed_time=f'{v.overspeed_time:.3f}',
                wheel_saturation_time=f'{v.wheel_saturation_time:.3f}',
                turntable_saturation_time=f'{v.turntable_saturation_time:.3f}',
                adc_wheel_saturation_time=f'{v.adc_wheel_saturation_time:.3f}',
                adc_turntable_saturation_time=f'{v.adc_turntable_saturation_time:.3f}')
        if len(self._ticks) > 2:
            values.update(self._jitter())
            message += (f'; period jitter p99 {values["jitter_p99_ms"]} ms, max '
                        f'{values["jitter_max_ms"]} ms, missed periods {values["missed_periods"]}')
        self.diagnose(level, message, self._k * self.period, force=True, steps=self._k,
                      sim_time=f'{sim:.3f}', wall_time=f'{self.wall_time:.3f}',
                      real_time_factor=f'{rtf:.2f}', **values)
        log = self.get_logger().info if code == EXIT_OK else self.get_logger().error
        log(f'{message} (real-time factor {rtf:.2f})')
        for pub in (self._truth_pub, self._imu_pub, self._js_pub, self._diag_pub):
            pub.wait_for_all_acked(Duration(seconds=2.0))
        self.request_exit(code)


main = main_for(PlantNode)
