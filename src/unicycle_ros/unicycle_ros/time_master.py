"""ROS glue of the time master: a :class:`~unicycle_lockstep.lockstep_master.LockstepMaster`
wired to a :class:`~unicycle_ros.node.GraphNode` that owns time (the plant, a replay
source).

:class:`TimeMaster` answers the machine's graph questions with the node's graph queries
(:class:`RosGraphView`), drives it from a steady-clock watchdog (and, in realtime, an
absolute-deadline loop: :meth:`TimeMaster._arm`), feeds it ``/diagnostics`` (lockstep) and
carries out its actions through a :class:`TimeSource` — the node's own publishing and
integration.  At the start of stepping and at the end it writes the run report
(``run.report_file``); the final ``/diagnostics`` status carries the report's YAML under
:data:`unicycle_scenario.bag_format.RUN_REPORT_KEY`.  Wall-clock times are seconds of
``time.monotonic``; stamps are integer nanoseconds.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Collection, Iterable, Mapping, Sequence
from typing import Any, Protocol

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.timer import Timer

from unicycle_lockstep.lockstep_master import (
    Action,
    Advance,
    Finish,
    LockstepMaster,
    MasterConfig,
    Prime,
    Publish,
    Refuse,
    Resend,
    RunParams,
    Start,
)
from unicycle_lockstep.master_watch import Endpoint
from unicycle_lockstep.readiness import startup_trace
from unicycle_lockstep.rt_settings import SlackCollector
from unicycle_scenario.bag_format import RUN_REPORT_KEY
from unicycle_scenario.graph import RECORDER
from unicycle_scenario.report import RunReport, write_run_report
from unicycle_scenario.topics import DIAGNOSTICS, SETPOINT, SETPOINT_IN

from .node import ERROR, EXIT_OK, OK, WARN, GraphNode
from .qos import DIAGNOSTICS_QOS

__all__ = ['WATCHDOG_PERIOD', 'RosGraphView', 'TimeMaster', 'TimeSource']

#: without exact readiness (no ``matches``), the start-up conditions must hold this long
#: before step 0 [s wall] (:attr:`~unicycle_lockstep.lockstep_master.MasterConfig.settle`); with
#: ``matches`` (the plant) no settle: every edge is known matched at both ends
START_SETTLE = 0.5
#: Period of the watchdog timer (start-up, resend, stall checks) [s wall].
WATCHDOG_PERIOD = 0.02
#: while stepping, the run report is rewritten this often [s wall] (progress: steps so far)
PROGRESS_PERIOD = 1.0
#: refused inputs are reported on /diagnostics at most this often [s wall] (with a count)
REFUSAL_REPORT_PERIOD = 0.5
#: realtime under SCHED_FIFO (``graph.rt_priority``): the one-shot timer wakes this long
#: before a deadline, then ``time.sleep`` (clock_nanosleep) waits out the rest [ns]: the
#: executor's timer dispatch is 0.2-0.3 ms late (median, measured), the sleep 0.05 ms.
#: Under the normal scheduler the waits are rcl's periodic timer on the same grid (rcl
#: advances a timer's next call by exactly one period, skipping passed ones): on a loaded
#: machine the re-armed one-shot, early or not, gave no better p99
#: (``docs/history.md#realtime-pacing``)
DEADLINE_LEAD_NS = 2_000_000
#: realtime: the watchdog (graph queries, the progress report) skips a turn that falls
#: this close before a deadline [ns], so that it does not delay the tick
WATCHDOG_GUARD_NS = 6_000_000


class TimeSource(Protocol):
    """What a time-source node does for its time master."""

    def publish_step(self, k: int) -> None:
        """Publish the outputs of step ``k`` (stamped ``k * period_ns``)."""

    def republish_step(self, k: int) -> None:
        """Publish the outputs of step ``k`` again, unchanged."""

    def integrate(self, k: int, inputs: Mapping[str, Any] | None) -> tuple[bool, str]:
        """Integrate from t_k to t_{k+1}; ``inputs`` ``None``: realtime (newest values).

        :returns: ``(fallen, detail)``: whether the run should end by a fall, and text
            for the end message
        """

    def verdicts(self) -> Mapping[str, float | None]:
        """Verdicts for the end report (``name -> seconds`` or ``None``)."""


class RosGraphView:
    """:class:`~unicycle_lockstep.lockstep_master.GraphView` over a node's graph queries."""

    def __init__(self, node: GraphNode) -> None:
        self._node = node

    def node_names(self) -> Collection[str]:
        # a list: a name twice means a second graph on the domain
        ns = self._node.get_namespace()
        return [name for name, n in self._node.get_node_names_and_namespaces() if n == ns]

    def publishers(self, topic: str) -> Collection[str]:
        return {f'{i.node_namespace.rstrip("/")}/{i.node_name}'
                for i in self._node.get_publishers_info_by_topic(topic)}

    def publisher_endpoints(self, topic: str) -> Collection[Endpoint]:
        return [Endpoint(i.node_name, i.node_namespace, _gid_hex(i.endpoint_gid),
                         _durability(i.qos_profile))
                for i in self._node.get_publishers_info_by_topic(topic)]

    def publisher_count(self, topic: str) -> int:
        return self._node.count_publishers(topic)

    def subscriber_count(self, topic: str) -> int:
        return self._node.count_subscribers(topic)

    def topics(self) -> Iterable[str]:
        return [name for name, _types in self._node.get_topic_names_and_types()]


def _gid_hex(gid: Any) -> str:
    """A DDS GID (rclpy: a list of 16 bytes) as 32 hex digits."""
    return bytes(gid).hex()


def _durability(qos: Any) -> str:
    """An endpoint's durability as a lower-case name (``volatile``, ``transient_local``)."""
    policy = getattr(qos, 'durability', None)
    return getattr(policy, 'name', str(policy)).lower()


def _fifo() -> bool:
    """This thread runs under SCHED_FIFO (``graph.rt_priority`` applied)."""
    try:
        return os.sched_getscheduler(0) == os.SCHED_FIFO
    except (AttributeError, OSError):
        return False


class TimeMaster:
    """The time master of ``node`` (see the module docstring).

    :param node: the time-source node (its ``graph.*`` parameters give mode and watchdogs)
    :param source: the node's publishing and integration (often the node itself)
    :param run: the run's parameters
    :param period_ns: sample period [ns]
    :param inputs: ``name -> topic`` of each step input (relative names are resolved in
        the node's namespace)
    :param watched: outputs that need a subscriber before stepping starts
    :param endpoints: ``topic -> (publishers, subscribers)`` the graph must show before
        stepping starts (relative names resolve in the node's namespace)
    :param heartbeats: realtime: ``name -> topic`` of outputs whose silence for
        ``graph.dead_after`` ends the run (the node calls :meth:`heard`)
    :param flush: publishers to wait on (all acknowledged, 2 s at most) before exiting
    :param verdicts: whether the end report carries ``source.verdicts()``
    :param matches: ``node name -> {(kind, topic): minimum}`` each participant's own DDS
        endpoints must have matched before step 0, the time source's included
        (:meth:`unicycle_scenario.graph.Graph.expected_matches`; relative topics resolve
        in the node's namespace); given: exact readiness, no settle
    :param guarded: ``topic -> node names`` of the topology's publishers of each guarded
        topic (:meth:`unicycle_scenario.graph.Graph.guarded_topics`; relative names
        resolve in the node's namespace): any other publisher ends the run
    """

    def __init__(self, node: GraphNode, source: TimeSource, run: RunParams, period_ns: int,
                 inputs: Mapping[str, str], watched: Sequence[str] = (),
                 endpoints: Mapping[str, tuple[int, int]] | None = None,
                 flush: Sequence[Any] = (), verdicts: bool = True,
                 heartbeats: Mapping[str, str] | None = None,
                 matches: Mapping[str, Mapping[tuple[str, str], int]] | None = None,
                 guarded: Mapping[str, Sequence[str]] | None = None) -> None:
        self._node = node
        self._source = source
        self._run = run
        self._flush = list(flush)
        self.view = RosGraphView(node)
        g = node.graph
        ns = node.get_namespace().rstrip('/')
        exact = {f'{ns}/{name}': {f'{kind} {self._resolve(topic)}': n
                                  for (kind, topic), n in need.items()}
                 for name, need in (matches or {}).items() if need}
        self.config = MasterConfig(
            mode=g.mode, period_ns=period_ns, duration=run.duration,
            participants=tuple(run.participants),
            inputs={n: self._resolve(t) for n, t in inputs.items()},
            watched=tuple(self._resolve(t) for t in watched),
            endpoints={self._resolve(t): c for t, c in (endpoints or {}).items()},
            resend_after=g.resend_after,
            stall_timeout=g.stall_timeout, startup_timeout=run.startup_timeout,
            end_on_fall=run.end_on_fall, me=node.get_fully_qualified_name(),
            dead_after=g.dead_after,
            heartbeats={n: self._resolve(t) for n, t in (heartbeats or {}).items()},
            ready_from=tuple(f'{node.get_namespace().rstrip("/")}/{p}'
                             for p in run.participants if p == RECORDER.name),
            settle=0.0 if exact else START_SETTLE, matches=exact, run_id=g.run_id,
            alive_from=tuple(f'{ns}/{p}' for p in run.participants if p == RECORDER.name),
            guarded={self._resolve(t): tuple(f'{ns}/{n}' for n in names)
                     for t, names in (guarded or {}).items()},
            guard_hints={self._resolve(SETPOINT): (
                f'to command the robot, publish to {self._resolve(SETPOINT_IN)} (the '
                'commander\'s operator input, any QoS): '
                f'{self._resolve(SETPOINT)} is the commander\'s output')})
        self.machine = LockstepMaster(self.config, time.monotonic(),
                                      source.verdicts if verdicts else None)
        self.report: RunReport | None = None
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer: Timer | None = None          # realtime: the deadline timer
        self._gc = SlackCollector()
        self._lead_ns = 0                           # realtime: DEADLINE_LEAD_NS under FIFO
        self._pace_t0: float | None = None       # graph.pace: when step 0 went out
        self._pace_timer: Timer | None = None
        self._paced_k: int | None = None
        self._paced_finish: Finish | None = None
        self._progress_written = 0.0
        self._traced: set[str] = set()           # start-up trace: nodes seen matched
        self._refusal_reported = 0.0
        self._refusals_unreported = 0
        self._last_refusal: Refuse | None = None
        self.refusals = 0
        # both modes: participants say on /diagnostics what they wait for (stall blame)
        self._diag_sub = node.create_subscription(DiagnosticArray, DIAGNOSTICS,
                                                  self._on_diagnostics, DIAGNOSTICS_QOS)
        self._watch = node.create_timer(WATCHDOG_PERIOD, self._watchdog, clock=self._steady)

    def _resolve(self, topic: str) -> str:
        return self._node.resolve_topic_name(topic)

    # ------------------------------------------------------------------ state
    @property
    def k(self) -> int:
        """The current step."""
        return self.machine.k

    @property
    def stamp_ns(self) -> int:
        """Stamp of the current step [ns]."""
        return self.machine.stamp_ns

    @property
    def finished(self) -> bool:
        return self.machine.finished is not None

    # ------------------------------------------------------------------ events
    def stamp_of(self, k: int) -> int:
        """Stamp of step ``k`` [ns] (realtime: on the nodes' ROS clock)."""
        return self.machine.stamp_of(k)

    def command(self, name: str, stamp_ns: int, msg: Any) -> None:
        """A step input arrived (lockstep: gated by stamp; realtime: the step-0 handshake,
        then only its arrival time counts -- call it for accepted commands only)."""
        self._do(self.machine.command(name, stamp_ns, msg, time.monotonic()))

    def admit(self, name: str, matched: int) -> bool:
        """Whether a sample of step input ``name`` may be taken, its subscription having
        matched ``matched`` publishers (``Subscription.get_publisher_count()``): one more
        than the topology's halts the run
        (:meth:`~unicycle_lockstep.lockstep_master.LockstepMaster.admit`)."""
        take, actions = self.machine.admit(name, matched, time.monotonic())
        self._do(actions)
        return take

    def heard(self, name: str) -> None:
        """Realtime: a heartbeat output arrived."""
        self.machine.heard(name, time.monotonic())

    def refused(self, name: str, stamp_ns: int, reason: str) -> None:
        """Report a refused input (rate-limited on ``/diagnostics``, counted)."""
        self._do([Refuse(name, stamp_ns, reason)])

    def close(self) -> None:
        """The node is shutting down (SIGINT): an unfinished run is reported interrupted
        (file only: the middleware may already be gone)."""
        report = self.machine.interrupted(time.monotonic())
        if report is not None:
            self._write(report)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()
        for status in msg.status:
            self.machine.alive(status.name, now)
            self.machine.diagnostic(status.name, status.message,
                                    {kv.key: kv.value for kv in status.values})

    def _watchdog(self) -> None:
        if self.finished:
            return
        pacing = self.machine.pacing
        if pacing is not None and not self.finished \
                and pacing.due_ns - time.monotonic_ns() < WATCHDOG_GUARD_NS:
            return              # realtime: a deadline is near; the next turn is 20 ms away
        now = time.monotonic()
        if not self.machine.started and self.config.matches:
            self.machine.matched(self._node.get_fully_qualified_name(),
                                 self._node.matched_counts())
        if self._refusals_unreported and now - self._refusal_reported >= REFUSAL_REPORT_PERIOD:
            self._report_refusals(now)
        self._do(self.machine.tick(now, self.view))
        if len(self._traced) < len(self.machine.matched_at):
            for name in set(self.machine.matched_at) - self._traced:
                startup_trace('matched', name, self.machine.matched_at[name])
                self._traced.add(name)
        if self.machine.started and not self.finished \
                and now - self._progress_written >= PROGRESS_PERIOD:
            self._progress_written = now
            self._write(self.machine.report('stepping', now, f'{self.config.mode} running'))

    def _realtime_tick(self) -> None:
        """The deadline timer fired (under SCHED_FIFO ``DEADLINE_LEAD_NS`` early: sleep to
        the deadline, then re-arm it); step, collect garbage in the slack.  Nothing is
        logged or created here (the machine logs the tick into a preallocated array)."""
        pacing = self.machine.pacing
        if pacing is None or self.finished:
            return
        if self._lead_ns:
            rest = pacing.due_ns - time.monotonic_ns()
            if rest > 0:
                time.sleep(rest * 1e-9)
        self._do(self.machine.realtime_tick(time.monotonic_ns() * 1e-9))
        if self.finished:
            self._gc.stop()
            return
        self._gc.slack()
        if self._lead_ns:
            self._arm()

    def _arm(self) -> None:
        """Arm the one-shot deadline timer for the next deadline, ``DEADLINE_LEAD_NS``
        before it under SCHED_FIFO (the same timer each period: its period is changed,
        then it is reset)."""
        pacing, timer = self.machine.pacing, self._timer
        if pacing is None or timer is None:
            return
        timer.timer_period_ns = max(1, pacing.delay_ns(time.monotonic_ns(), self._lead_ns))
        timer.reset()

    # ------------------------------------------------------------------ actions
    def _do(self, actions: list[Action]) -> None:
        for action in actions:
            if isinstance(action, Advance):
                stop = self.machine.check_publishers(time.monotonic(), self.view)
                if stop or self.machine.halted:    # a foreign publisher: step not taken
                    self._do(stop)
                    return
                fallen, detail = self._source.integrate(action.k, action.inputs)
                self._do(self.machine.advanced(time.monotonic(), fallen, detail))
            elif isinstance(action, Publish):
                self._publish_paced(action.k)
            elif isinstance(action, Resend):
                if self._paced_k is None:      # a paced step not yet out is not resent
                    self._source.republish_step(action.k)
            elif isinstance(action, Refuse):
                self._refuse(action)
            elif isinstance(action, Prime):
                if not self.machine.lockstep:   # stamps on the nodes' clock (ROS time)
                    self.machine.set_origin(self._node.get_clock().now().nanoseconds)
                self._node.get_logger().info('realtime: step 0 out, waiting for the graph '
                                             'to answer it before the clock starts')
                self._source.publish_step(action.k)
            elif isinstance(action, Start):
                self._start()
            elif isinstance(action, Finish):
                if self._paced_k is not None:   # the last step goes out first, paced
                    self._paced_finish = action
                else:
                    self._finish(action)

    def _publish_paced(self, k: int) -> None:
        """Publish step ``k`` now, or -- lockstep with ``graph.pace`` > 0 -- not before
        ``k * T / pace`` after step 0 went out (a one-shot timer on the steady clock)."""
        pace = self._node.graph.pace
        delay = -1.0
        if self.machine.lockstep and pace > 0.0 and self._pace_t0 is not None:
            due = self._pace_t0 + k * self.config.period_ns * 1e-9 / pace
            delay = due - time.monotonic()
        if delay <= 0.0:
            self._source.publish_step(k)
            return
        self._paced_k = k
        self._pace_timer = self._node.create_timer(delay, self._paced_fire, clock=self._steady)

    def _paced_fire(self) -> None:
        timer, self._pace_timer = self._pace_timer, None
        if timer is not None:
            timer.cancel()
            self._node.destroy_timer(timer)
        if self._paced_k is not None:
            k, self._paced_k = self._paced_k, None
            self._source.publish_step(k)
        if self._paced_finish is not None:
            fin, self._paced_finish = self._paced_finish, None
            self._finish(fin)

    def _refuse(self, r: Refuse) -> None:
        now = time.monotonic()
        if r.at_once:       # a graph change: reported on its own, the burst's count stays
            self._report_refusals(now)
            self._tell_refusal(r, r.reason)
            return
        self.refusals += 1
        self._refusals_unreported += 1
        self._last_refusal = r
        if now - self._refusal_reported >= REFUSAL_REPORT_PERIOD:
            self._report_refusals(now)

    def _report_refusals(self, now: float) -> None:
        """Report the newest refusal with the count since the last report (the rest of a
        burst: at the next watchdog tick after :data:`REFUSAL_REPORT_PERIOD`, or before the
        end report -- none goes unreported)."""
        r = self._last_refusal
        if r is None or not self._refusals_unreported:
            return
        self._refusal_reported = now
        count, self._refusals_unreported = self._refusals_unreported, 0
        self._tell_refusal(r, f'{r.reason} ({count} refused since the last report, '
                              f'{self.refusals} in all)')

    def _tell_refusal(self, r: Refuse, log_text: str) -> None:
        """Log ``log_text`` and put ``r`` on ``/diagnostics`` (WARN)."""
        self._node.get_logger().warning(log_text)
        self._node.diagnose(WARN, r.reason, self.machine.stamp_ns, force=True, input=r.name,
                            stamp=r.stamp_ns, refused=self.refusals)

    def _start(self) -> None:
        node, mode = self._node, self.config.mode
        startup_trace('step0', node.get_fully_qualified_name())
        node.get_logger().info(f'{mode} started')
        node.diagnose(OK, f'{mode} started', 0, participants=','.join(self.config.participants))
        self._progress_written = time.monotonic()
        self._write(self.machine.report('stepping', self._progress_written, f'{mode} started'))
        if self.machine.lockstep:
            self._pace_t0 = time.monotonic()
            self._source.publish_step(0)
        else:   # step 0 went out and came back in the handshake (Prime)
            self._lead_ns = DEADLINE_LEAD_NS if _fifo() else 0
            # SCHED_FIFO: collections only in the slack (docs/history.md#realtime-pacing)
            if self._lead_ns:
                self._gc.start()
            self._timer = node.create_timer(self.config.period_ns * 1e-9, self._realtime_tick,
                                            clock=self._steady)
            if self.machine.pacing is not None:     # the grid starts after this start work
                self.machine.pacing.restart(time.monotonic_ns())
            if self._lead_ns:   # SCHED_FIFO: a one-shot, re-armed for each deadline
                self._arm()     # (else the timer's own period keeps the same grid)

    def _finish(self, fin: Finish) -> None:
        self._report_refusals(time.monotonic())
        node, report = self._node, fin.report
        self._gc.stop()
        if self._timer is not None:
            self._timer.cancel()
        if report.jitter:               # realtime: the slack collections' cost, measured
            report = dataclasses.replace(report, jitter={**report.jitter, **self._gc.stats()})
        level = OK if fin.code == EXIT_OK else ERROR
        node.diagnose(level, report.message, fin.stamp_ns, force=True, **fin.values,
                      **{RUN_REPORT_KEY: report.to_yaml()})
        self._write(report)
        log = node.get_logger().info if fin.code == EXIT_OK else node.get_logger().error
        log(f'{report.message} (real-time factor {report.real_time_factor:.2f})')
        for pub in self._flush:
            pub.wait_for_all_acked(Duration(seconds=2.0))
        node.request_exit(fin.code)

    def _write(self, report: RunReport) -> None:
        self.report = report
        if not self._run.report_file:
            return
        try:
            write_run_report(self._run.report_file, report)
        except OSError as err:
            self._node.get_logger().error(f'run.report_file = {self._run.report_file!r}: '
                                          f'cannot write the run report: {err}')
