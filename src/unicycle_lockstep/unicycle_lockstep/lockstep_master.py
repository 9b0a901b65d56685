"""The time master of the graph as a pure state machine: no ROS, no messages.

Lockstep time: docs/design.md.

The node that owns time (the plant today, a replay source next) feeds
:class:`LockstepMaster` what it observes — the graph (through a :class:`GraphView`), the
commands it receives, the ``/diagnostics`` of the participants, timer ticks — each with
the wall-clock time ``now`` [s, steady clock], and carries out the actions the machine
answers with (:class:`Start`, :class:`Publish`, :class:`Resend`, :class:`Advance`,
:class:`Finish`).  :mod:`unicycle_ros.time_master` is the rclpy glue.

What it owns:

* start-up: wait until every participant is in the graph, every step input has a
  publisher and every watched output a subscriber, and -- exactly -- every node reports
  that DDS has matched each of its endpoints at its own end (``matches``,
  :mod:`unicycle_lockstep.readiness`); give up after ``startup_timeout``;
* lockstep: step k's inputs are gathered by stamp
  (:class:`~unicycle_lockstep.stamp_gate.StampGate`);
  step k is re-published after ``resend_after`` without progress; after
  ``stall_timeout`` the stalled participants are blamed by following the ``waiting_for``
  diagnostics upstream (``waiting_for``: comma-separated topics a node waits for);
* realtime: first a handshake -- step 0 is published (:class:`Prime`) and re-published
  until its commands have come back, so that every edge of the graph has carried a
  message before the wall clock starts (a late DDS match would otherwise cost the first
  commands: the robot falls in about a second without them); then one step per tick of
  the wall-clock deadline loop (:class:`Start`): tick k due at ``t0 + k * period`` on the
  monotonic clock, missed deadlines skipped and counted (:mod:`unicycle_lockstep.deadline`),
  with period statistics (p50/p99/max deviation from the period and lateness after the
  deadline [ms], periods longer than 1.5 periods, deadlines skipped);
* foreign input: stamps are snapped to the step grid or refused; in lockstep a
  command drives only the step that is out (a future-stamped one is refused at once);
* the topology's publishers only (:class:`~unicycle_lockstep.master_watch.PublisherGuard`):
  at step 0 every guarded topic (``guarded``: every node input) must have exactly the
  topology's publishers, else the run does not start; from then on a publisher endpoint
  of another DDS GID -- whatever its node name, run id or stamps -- ends the run (status
  ``foreign_publisher``, exit 3) naming it by node, namespace and GID: checked before
  every step is integrated (:meth:`LockstepMaster.check_publishers`, endpoint counts) and
  every ``graph_check_period`` (GIDs), so the step it could have driven is not taken; and
  as each command is delivered (:meth:`LockstepMaster.admit`: its subscription's DDS
  matched-publisher count), so that a foreign sample delivered before the graph view
  names its writer is refused too;
* one graph per ROS domain: a node name of the graph seen twice, or another ``/clock``
  publisher, refuses the start (exit status 3); a graph already stepping is never stopped
  by a newcomer's names (it is by a newcomer's publishers on its topics: the guard);
* liveness, both modes: a participant gone from the graph, or an ``alive_from``
  participant's status silent for ``dead_after`` (the recorder, which publishes no step
  output) ends the run (exit status 3) naming it, with how long each silent one had been
  silent (``silent_for``: the bound on the detection delay); realtime also a step input
  or heartbeat silent for ``dead_after``;
* realtime stamps on the nodes' clock: ``origin_ns + k * period_ns``
  (:meth:`LockstepMaster.set_origin`; lockstep: origin 0);
* the end of a run: the end step from ``duration`` [s] and the period [ns], or a fall;
  the end report (:class:`unicycle_scenario.report.RunReport`) and the key/values of the
  final ``/diagnostics`` status.

Times: stamps and the period are integer nanoseconds (t_k = origin + k * period_ns); wall-clock
times ``now`` are float seconds of a steady clock.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from itertools import pairwise
from typing import Any, Protocol

from unicycle_model.paramset import ParamSet, param
from unicycle_model.seeds import SEED_MAX, SEED_MIN
from unicycle_scenario.report import RunReport

from .deadline import DeadlineLoop
from .master_watch import (
    Endpoint,
    GraphWatch,
    Liveness,
    PublisherGuard,
    StartupCheck,
    StepWatchdog,
    short_name,
)
from .readiness import MATCHED_KEY
from .stamp_gate import StampGate

__all__ = ['EXIT_FAILED', 'EXIT_OK', 'EXIT_STALLED', 'Action', 'Advance', 'Finish', 'GraphView',
           'LockstepMaster', 'MasterConfig', 'Prime', 'Publish', 'Refuse', 'Resend', 'RunParams',
           'Start',
           'jitter_stats']

#: a foreign endpoint is seen by DDS before the ROS graph names its node (the node's name
#: comes in a separate sample: when its first delivery is lost, one reliable heartbeat
#: period later, 3 s with Fast DDS's default, measured 3.08 s): the run is halted at once
#: (no step taken, said on /diagnostics) and ends once the names are known, this long at
#: most [s wall]; at start-up an unnamed extra endpoint is waited for as long
NAME_WAIT = 4.0

# Exit statuses (the same numbers as unicycle_ros.node, which imports rclpy).
EXIT_OK = 0
EXIT_FAILED = 1
EXIT_STALLED = 3


@dataclass(frozen=True)
class RunParams(ParamSet):
    """One run of the time source (``run.*``), set per scenario by the runner."""

    duration: float = param('s', 0.0, 1e6, doc='simulated duration of the run (0: unlimited)',
                            source='scenario file')
    seed: int = param('', SEED_MIN, SEED_MAX,
                      doc='random seed of the plant (sensor noise, bias walk)',
                      source='scenario file (unicycle_model.seeds)')
    end_on_fall: bool = param('', doc='end the run when the robot falls',
                              source='run verdicts (a fall fails the run)')
    startup_timeout: float = param('s (wall)', 0.1, 600.0,
                                   doc='give up when participants do not appear in time',
                                   source='design choice')
    participants: tuple[str, ...] = param(
        '', doc='node names the time master waits for before step 0',
        source='graph runner (unicycle_scenario.graph.Graph.participants)', default=())
    report_file: str = param('', doc='where the time master writes the run report '
                                     '(unicycle_scenario.report; empty: nowhere)',
                             source='graph runner', default='')


class GraphView(Protocol):
    """What the machine asks of the ROS graph (names fully qualified)."""

    def node_names(self) -> Collection[str]:
        """Names (without namespace) of the nodes in the graph now."""

    def publishers(self, topic: str) -> Collection[str]:
        """Fully qualified names of the nodes publishing ``topic`` now."""

    def publisher_endpoints(self, topic: str) -> Collection[Endpoint]:
        """Every publisher endpoint of ``topic`` now, with its DDS GID."""

    def publisher_count(self, topic: str) -> int:
        """Number of publishers of ``topic``."""

    def subscriber_count(self, topic: str) -> int:
        """Number of subscribers of ``topic``."""

    def topics(self) -> Iterable[str]:
        """Every topic in the graph now."""


@dataclass(frozen=True)
class MasterConfig:
    """What the time master needs to know about its run.

    :param mode: ``lockstep`` or ``realtime``
    :param period_ns: sample period [ns]
    :param duration: simulated duration of the run [s]; 0: unlimited
    :param participants: node names to wait for at start-up
    :param inputs: ``name -> fully qualified topic`` of each step input (the commands
        stamped t_k that step k waits for in lockstep)
    :param watched: outputs that need a subscriber before stepping starts
    :param endpoints: ``fully qualified topic -> (publishers, subscribers)`` the graph must
        show before stepping starts (from the topology:
        :meth:`unicycle_scenario.graph.Graph.expected_endpoints`)
    :param resend_after: lockstep: re-publish a step after this long without progress [s]
    :param stall_timeout: lockstep: give up after this long without progress [s]
    :param startup_timeout: give up when the graph is not complete after this long [s]
    :param end_on_fall: end the run at a fall (exit status 1)
    :param me: the time master's own fully qualified node name (never blamed)
    :param dead_after: realtime: a participant gone from the graph, or a step input silent
        this long, ends the run as stalled (exit status 3) naming it [s]
    :param heartbeats: realtime: ``name -> fully qualified topic`` of further outputs whose
        silence for ``dead_after`` ends the run like a silent step input (e.g. the
        commander's ``setpoint``; the graph API sees a SIGKILLed node only when its DDS
        lease ends, 20 s with Fast DDS's default)
    :param graph_check_period: how often the graph is checked for a second graph on the
        domain (duplicate node names) and foreign command publishers [s]
    :param ready_from: fully qualified names of participants that must report
        ``ready: true`` on ``/diagnostics`` before stepping starts (the recorder: every
        topic it records has matched its publisher, so no first step is lost to a late
        DDS match between two other participants)
    :param settle: once everything above holds, it must keep holding this long before
        stepping starts [s]: a reader that has matched its writer (what the recorder sees)
        may still be unknown to the writer for a moment, and the first step would be lost.
        With ``matches`` (exact readiness) 0: no heuristic wait
    :param matches: ``node FQN -> {'<pub|sub> <fully qualified topic>': minimum}``: what each
        node's own endpoints must have matched (its ``matched`` reports on
        ``/diagnostics``, :mod:`unicycle_lockstep.readiness`; the time master's own counts come
        through :meth:`LockstepMaster.matched`) -- every edge checked at both ends
        (:meth:`unicycle_scenario.graph.Graph.expected_matches`)
    :param run_id: the run's id (``graph.run_id``): a command carrying another is refused
        (0: not checked)
    :param alive_from: fully qualified names of participants heard by their
        ``/diagnostics`` statuses (:meth:`LockstepMaster.alive`; the recorder re-publishes
        its status every 0.2 s): silent for ``dead_after``, they end the run like a silent
        step input -- within ``dead_after`` + ``graph_check_period``, where the graph API
        sees a SIGKILLed node only when its DDS lease ends (1.5 s with the graph's DDS
        profile, ``config/dds/fastdds_localhost.xml``; 20 s with Fast DDS's default)
    :param guarded: ``fully qualified topic -> node FQNs`` of the topology's publishers of
        each guarded topic (:meth:`unicycle_scenario.graph.Graph.guarded_topics`); empty:
        no publisher guard
    :param guard_hints: ``topic -> text`` told with a foreign publisher of that topic
    """

    mode: str
    period_ns: int
    duration: float
    participants: tuple[str, ...]
    inputs: Mapping[str, str]
    watched: tuple[str, ...] = ()
    endpoints: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    resend_after: float = 0.5
    stall_timeout: float = 5.0
    startup_timeout: float = 30.0
    end_on_fall: bool = True
    me: str = ''
    dead_after: float = 1.0
    heartbeats: Mapping[str, str] = field(default_factory=dict)
    graph_check_period: float = 0.25
    ready_from: tuple[str, ...] = ()
    settle: float = 0.0
    matches: Mapping[str, Mapping[str, int]] = field(default_factory=dict)
    run_id: int = 0
    alive_from: tuple[str, ...] = ()
    guarded: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    guard_hints: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.mode not in ('lockstep', 'realtime'):
            raise ValueError(f'mode = {self.mode!r}: expected lockstep or realtime')
        if self.period_ns <= 0:
            raise ValueError(f'period_ns = {self.period_ns!r}: expected > 0 ns')
        if not self.inputs:
            raise ValueError('a time master needs at least one step input')

    @property
    def end_step(self) -> int | None:
        """The last step k of the run (``ceil(duration / period)``), ``None`` if unlimited."""
        return math.ceil(self.duration * 1e9 / self.period_ns) if self.duration > 0 else None


# ---------------------------------------------------------------------- actions
@dataclass(frozen=True)
class Start:
    """Stepping starts: lockstep: publish step 0; realtime: step 0 is out and answered
    (:class:`Prime`), start the period timer."""

    k: int = 0


@dataclass(frozen=True)
class Prime:
    """Realtime: publish step 0 and wait for its commands before the clock starts."""

    k: int = 0


@dataclass(frozen=True)
class Publish:
    """Publish the outputs of step ``k`` (stamped ``k * period_ns``)."""

    k: int


@dataclass(frozen=True)
class Resend:
    """Re-publish the outputs of step ``k`` unchanged (no progress for a while)."""

    k: int


@dataclass(frozen=True)
class Advance:
    """Integrate from t_k to t_{k+1} with ``inputs`` held, then call
    :meth:`LockstepMaster.advanced`.

    :param inputs: lockstep: ``name -> message`` stamped t_k; realtime: ``None`` (use the
        newest messages)
    """

    k: int
    inputs: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class Finish:
    """The run is over: report, then exit with ``code``.

    :param code: exit status (0 complete, 1 fell, 3 stalled or could not start)
    :param report: the end report
    :param stamp_ns: stamp of the final ``/diagnostics`` status [ns]
    :param values: key/values of the final ``/diagnostics`` status (strings)
    """

    code: int
    report: RunReport
    stamp_ns: int = 0
    values: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Refuse:
    """An input was refused or dropped: report it on ``/diagnostics``.

    :param name: the step input (``wheel``, ``turntable``) or ``graph``
    :param stamp_ns: its stamp [ns]
    :param reason: why
    :param at_once: a change of the graph (a foreign publisher named), reported at once
        and on its own -- not folded into a burst of refused messages, whose newest alone
        is reported
    """

    name: str
    stamp_ns: int
    reason: str
    at_once: bool = False


Action = Start | Prime | Publish | Resend | Advance | Finish | Refuse


def jitter_stats(ticks: Sequence[float], period_s: float) -> dict[str, float]:
    """Deviation of the tick periods from the nominal period.

    :param ticks: wall-clock time of every tick [s] (at least 3)
    :param period_s: nominal period [s]
    :returns: ``p99_ms`` and ``max_ms`` (|period - nominal| [ms]) and ``missed_periods``
        (periods longer than 1.5 nominal periods)
    """
    periods = [b - a for a, b in pairwise(ticks)]
    dev = sorted(abs(p - period_s) * 1e3 for p in periods)
    p99 = dev[min(len(dev) - 1, int(0.99 * len(dev)))]
    missed = sum(1 for p in periods if p > 1.5 * period_s)
    return {'p99_ms': p99, 'max_ms': dev[-1], 'missed_periods': missed}


class LockstepMaster:
    """The time master's state machine (see the module docstring).

    Every event method takes the wall-clock time ``now`` [s] and returns the actions to
    carry out, in order.  After :class:`Finish` every event returns nothing.

    :param config: the run
    :param now: wall-clock time of creation [s] (the start-up timeout counts from here)
    :param verdicts: called once at the end: the time source's verdicts for the report
        (``name -> seconds`` or ``None``), e.g. :meth:`unicycle_plant.plant.Plant.verdicts`
    """

    def __init__(self, config: MasterConfig, now: float,
                 verdicts: Callable[[], Mapping[str, float | None]] | None = None) -> None:
        self.config = config
        self._verdicts = verdicts
        self.k = 0
        self.started = False
        self.priming = False                              # realtime: step 0 out, no answer
        self.finished: Finish | None = None
        self._t0 = self._checked = now                    # stepping started, graph checked
        self.origin_ns = 0                                # stamp of step 0 [ns]
        self._refusals: list[Refuse] = []
        self._gate = StampGate(list(config.inputs), self._on_gate, period_ns=config.period_ns,
                               on_refuse=self._on_refuse, run_id=config.run_id)
        self._fired: dict[int, Mapping[str, Any]] = {}
        self.graph_watch = GraphWatch(config)
        self.startup = StartupCheck(config, now)
        self.watchdog = StepWatchdog(config, now)
        self.liveness = Liveness(config)
        self.guard = PublisherGuard(config.guarded, config.guard_hints)
        self._halted: float | None = None                 # a foreign publisher seen at
        self._found: list[tuple[str, Endpoint]] = []      # ... these
        self._arm_wait: float | None = None               # start-up: unnamed extras since
        self._unseen: float | None = None                 # a sample refused by admit() at
        self._unseen_text = ''                            # ... on this topic
        #: realtime: the deadline grid and tick log (created when the clock starts)
        self.pacing: DeadlineLoop | None = None

    # ------------------------------------------------------------------ state
    @property
    def matched_at(self) -> dict[str, float]:
        """Node FQN -> when its endpoints were first seen all matched [s] (start-up
        trace)."""
        return self.startup.matched_at

    @property
    def lockstep(self) -> bool:
        return self.config.mode == 'lockstep'

    @property
    def stamp_ns(self) -> int:
        """Stamp of the current step [ns]: ``origin_ns + k * period_ns``."""
        return self.origin_ns + self.k * self.config.period_ns

    def stamp_of(self, k: int) -> int:
        """Stamp of step ``k`` [ns]."""
        return self.origin_ns + k * self.config.period_ns

    def set_origin(self, now_ns: int) -> None:
        """Realtime: stamps follow the nodes' clock (ROS time): step 0 is stamped
        ``now_ns`` rounded down to the step grid, so every stamp stays a multiple of the
        period (lockstep: 0, simulated time).  Only before stepping starts.

        :param now_ns: the node's ROS time now [ns]
        """
        if self.started:
            raise RuntimeError('the origin of the stamps is set before step 0')
        self.origin_ns = now_ns - now_ns % self.config.period_ns

    @property
    def sim_time(self) -> float:
        """Simulated time of the current step [s]."""
        return self.k * self.config.period_ns * 1e-9

    def report(self, status: str, now: float, message: str = '') -> RunReport:
        """A report of the run so far (``starting``, ``stepping``, ``interrupted``)."""
        wall = now - self._t0 if self.started else 0.0
        return RunReport(status=status, exit_code=None, mode=self.config.mode, steps=self.k,
                         sim_time=self.sim_time, wall_time=wall, message=message,
                         participants=tuple(self.config.participants))

    # ------------------------------------------------------------------ events
    def tick(self, now: float, graph: GraphView) -> list[Action]:
        """The watchdog (every few tens of ms): start-up, resend, stall."""
        if self.finished:
            return []
        cfg = self.config
        if self._halted is not None:      # no step until the foreign publisher is named
            return self._intruded(now, self.guard.foreign(graph))
        if self.priming:
            return self._watch_step(now, graph)
        if not self.started:
            return self._startup(now, graph)
        out: list[Action] = []
        if now - self._checked >= cfg.graph_check_period:
            self._checked = now
            intruded = self._intruded(now, self.guard.foreign(graph))
            if intruded:
                return intruded
            dup = self.graph_watch.duplicates(graph)
            if dup:
                out.append(Refuse('graph', self.stamp_ns, (
                    f'node name(s) {", ".join(dup)} appear more than once on this ROS domain '
                    '(a newcomer: this run goes on; a publisher of it on the graph\'s topics '
                    'would stop it)'), at_once=True))
            dead = self._dead(now, graph)
            if dead is not None:
                return out + [dead]
        if not self.lockstep:
            return out
        return out + self._watch_step(now, graph)

    def _startup(self, now: float, graph: GraphView) -> list[Action]:
        """Before stepping: refuse a second graph, start once :class:`StartupCheck` says
        go (realtime: the step-0 handshake first), give up after ``startup_timeout``."""
        cfg = self.config
        other = self.graph_watch.other_graph(graph)
        if other:           # with the foreign publishers among them, by GID
            foreign = self.guard.arm(graph)
            if self._names_pending(now, foreign):
                return []
            return [self._finish(now, EXIT_STALLED, 'startup_failed',
                                 f'{cfg.mode} refused to start: {other}'
                                 + (f'; {self.guard.text(foreign)}' if foreign else ''),
                                 foreign=foreign)]
        verdict = self.startup.poll(now, graph, self.graph_watch.missing_participants(graph))
        if verdict is None:
            return []
        if verdict != 'go':
            return [self._finish(now, EXIT_STALLED, 'startup_failed', verdict)]
        foreign = self.guard.arm(graph)
        if self._names_pending(now, foreign):
            return []
        if foreign:
            return [self._finish(now, EXIT_STALLED, 'startup_failed',
                                 f'{cfg.mode} refused to start: {self.guard.text(foreign)}',
                                 foreign=foreign)]
        self._t0 = now
        self.watchdog.restart(now)
        self.liveness.restart(now)
        self.graph_watch.note_publishers(graph)
        if not self.lockstep:
            self.priming = True
            return [Prime(0)]
        self.started = True
        return [Start(0)]

    def _names_pending(self, now: float, foreign: Sequence[tuple[str, Endpoint]]) -> bool:
        """A publisher of a guarded topic whose node DDS has not named yet (maybe one of
        ours): look again, for :data:`NAME_WAIT` at most, before judging the start."""
        if not foreign or all(e.named for _t, e in foreign):
            return False
        self._arm_wait = now if self._arm_wait is None else self._arm_wait
        return now - self._arm_wait < NAME_WAIT

    @property
    def halted(self) -> bool:
        """A foreign publisher was seen: no step may be integrated any more."""
        return self._halted is not None

    def check_publishers(self, now: float, graph: GraphView) -> list[Action]:
        """Before a step is integrated: a guarded topic with more publishers than at step 0
        halts the run at once (the step is not taken: see :attr:`halted`) and ends it,
        naming them, once their names are known (:data:`NAME_WAIT` at most)."""
        if self.finished or not self.started:
            return []
        if self._halted is None and not self.guard.changed(graph):
            return []
        return self._intruded(now, self.guard.foreign(graph))

    def admit(self, name: str, matched: int, now: float) -> tuple[bool, list[Action]]:
        """A sample on step input ``name`` is about to be taken, its subscription having
        matched ``matched`` publishers (DDS): ``(take it, actions)``.  More than the
        topology's publishers (:meth:`PublisherGuard.over
        <unicycle_lockstep.master_watch.PublisherGuard.over>`) halts the run at once --
        the sample may be the foreign one, delivered before the graph view names its
        writer -- and it ends, naming the writer, once the graph view does
        (:data:`NAME_WAIT` at most)."""
        if self.finished:
            return False, []
        topic = self.config.inputs[name]
        if self._halted is not None:
            return False, []
        if not self.guard.over(topic, matched):
            return True, []
        self._halted = self._unseen = now
        self._unseen_text = (f'{topic}: its subscription has matched {matched} publishers, the '
                             f'topology has {len(self.config.guarded.get(topic, ()))}')
        return False, [Refuse('graph', self.stamp_ns, (
            f'halted at t = {self.sim_time:.3f} s (step {self.k}, not taken): '
            f'{self._unseen_text}; a sample of a publisher the graph view does not name yet '
            'was refused; the run ends once DDS names its node'), at_once=True)]

    def _intruded(self, now: float, foreign: Sequence[tuple[str, Endpoint]]) -> list[Action]:
        """Halt on foreign publishers; the end, naming them, once they are named."""
        if foreign:
            self._found = list(foreign)
        if not self._found:
            if self._unseen is not None and now - self._unseen >= NAME_WAIT:
                return [self._finish(now, EXIT_STALLED, 'foreign_publisher', (
                    f'{self.config.mode} stopped at t = {self.sim_time:.3f} s (step {self.k}, '
                    f'not taken): foreign publisher on the graph\'s own topics: '
                    f'{self._unseen_text}, and the graph view named none within '
                    f'{NAME_WAIT:g} s'))]
            return []
        out: list[Action] = []
        named = all(e.named for _t, e in self._found)
        if self._halted is None:
            self._halted = now
            if not named:
                out.append(Refuse('graph', self.stamp_ns, (
                    f'halted at t = {self.sim_time:.3f} s (step {self.k}, not taken): '
                    + '; '.join(f'{e.describe()} publishes {t}' for t, e in self._found)
                    + '; the run ends once DDS names its node'), at_once=True))
        if not named and now - self._halted < NAME_WAIT:
            return out
        found = self._found
        text = (f'{self.config.mode} stopped at t = {self.sim_time:.3f} s (step {self.k}, '
                f'not taken): {self.guard.text(found)}')
        return [*out, self._finish(now, EXIT_STALLED, 'foreign_publisher', text,
                                   foreign=found)]

    def _dead(self, now: float, graph: GraphView) -> Finish | None:
        """A participant gone, an ``alive_from`` one silent for ``dead_after``; realtime
        also a step input or heartbeat silent for ``dead_after``."""
        cfg = self.config
        gone = self.graph_watch.missing_participants(graph)
        quiet, mute = self.liveness.silent(now, self.watchdog.progress)
        if self.lockstep:       # a command answers a step: silent while no step is out
            quiet = {}
        silent = list(quiet)
        if not gone and not silent and not mute:
            return None
        stalled, chain = self.blame(silent, graph) if silent else ([], [])
        stalled = sorted({*gone, *stalled, *mute})
        silent_for = {**quiet, **mute}
        return self._finish(
            now, EXIT_STALLED, 'stalled',
            f'{cfg.mode}: participant(s) dead or hung at t = {self.sim_time:.3f} s (step '
            f'{self.k}): {", ".join(stalled) or "unknown"}; gone from the graph: '
            f'{", ".join(gone) or "none"}; silent for more than {cfg.dead_after:g} s: '
            + (', '.join(f'{n} ({s:.2f} s)' for n, s in silent_for.items()) or 'none')
            + (f'; {"; ".join(chain)}' if chain else ''),
            stalled=stalled, waiting_for=silent, silent_for=silent_for)

    def _watch_step(self, now: float, graph: GraphView) -> list[Action]:
        """No progress on the current step: resend it, and after ``stall_timeout`` blame
        the stalled participants (lockstep, and realtime's step-0 handshake)."""
        cfg = self.config
        what = self.watchdog.check(now, self.priming)
        if what == 'resend':
            return [Resend(self.k)]
        if what is None:
            return []
        idle = now - self.watchdog.progress
        waiting = [cfg.inputs[n] for n in self._gate.missing()]
        stalled, chain = self.blame(waiting, graph)
        gone = self.graph_watch.missing_participants(graph)
        return [self._finish(
            now, EXIT_STALLED, 'stalled',
            f'lockstep stalled at t = {self.sim_time:.3f} s (step {self.k}): stalled '
            f'participant(s): {", ".join(stalled) or "unknown"}; '
            f'{short_name(cfg.me) or "the time master"} waits for '
            f'{", ".join(waiting) or "nothing"}'
            + (f'; {"; ".join(chain)}' if chain else '')
            + f' (no progress for {idle:.1f} s; gone from the graph: '
            f'{", ".join(gone) or "none"})',
            stalled=stalled, waiting_for=waiting)]

    def matched(self, node: str, text: str) -> None:
        """``node``'s endpoint match counts (the value of
        :data:`~unicycle_lockstep.readiness.MATCHED_KEY`; the newest report counts)."""
        self.startup.matched(node, text)

    def command(self, name: str, stamp_ns: int, msg: Any, now: float) -> list[Action]:
        """Step input ``name`` stamped ``stamp_ns`` arrived (lockstep; realtime while the
        step-0 handshake runs, ignored after)."""
        if self.finished:
            return []
        if not (self.lockstep or self.priming):
            self.liveness.heard(name, now)
            return []
        snapped = self._gate.snap(name, stamp_ns)
        if snapped is None:
            return self._drain()
        if self.lockstep and snapped > self.stamp_ns:
            return self._drain() + [Refuse(name, stamp_ns, (
                f'{name} command stamped for step {self._step_of(stamp_ns)} refused at step '
                f'{self.k}: a command drives only the step it is stamped for, once that step '
                'is out'))]
        self.liveness.heard(name, now)
        self._gate.put(name, snapped, msg, getattr(msg, 'run_id', None))
        if self.lockstep:
            return self._drain() + self._ready(now)
        if self._fired.pop(self.stamp_of(0), None) is None:
            return []
        self.priming = False
        self.started = True
        self._t0 = self.watchdog.progress = now
        self.liveness.restart(now)
        end = self.config.end_step
        self.pacing = DeadlineLoop(self.config.period_ns, round(now * 1e9),
                                   0 if end is None else end + 2)
        return self._drain() + [Start(0)]

    def heard(self, name: str, now: float) -> None:
        """Realtime: heartbeat ``name`` (of ``config.heartbeats``) arrived."""
        self.liveness.heard(name, now)

    def alive(self, node: str, now: float) -> None:
        """A ``/diagnostics`` status of ``node`` (fully qualified) arrived: a participant
        of ``config.alive_from`` is alive."""
        self.liveness.alive(node, now)

    def realtime_tick(self, now: float) -> list[Action]:
        """Realtime: the deadline :attr:`pacing` waited for has come (``now`` at or after
        it); step once with the newest inputs -- deadlines that passed meanwhile are
        skipped and counted, never stepped back to back (:mod:`unicycle_lockstep.deadline`)."""
        if self.finished or not self.started or self.pacing is None:
            return []
        self.pacing.fire(round(now * 1e9))
        return [Advance(self.k, None)]

    def advanced(self, now: float, fallen: bool = False, fall_detail: str = '') -> list[Action]:
        """The time source integrated the current step: now at step k + 1.

        :param fallen: the robot has fallen (ends the run when ``end_on_fall``)
        :param fall_detail: text for the end message, e.g. the roll and pitch
        """
        if self.finished:
            return []
        self.k += 1
        out: list[Action] = [Publish(self.k)]
        end = self.config.end_step
        if fallen and self.config.end_on_fall:
            out.append(self._finish(now, EXIT_FAILED, 'fell',
                                    f'fall at t = {self.sim_time:.3f} s'
                                    + (f' ({fall_detail})' if fall_detail else '')))
        elif end is not None and self.k >= end:
            out.append(self._finish(now, EXIT_OK, 'complete',
                                    f'run complete: {self.k} steps, {self.sim_time:.3f} s'))
        elif self.lockstep:
            out += self._ready(now)
        return out

    def diagnostic(self, node: str, message: str, values: Mapping[str, str]) -> None:
        """A ``/diagnostics`` status of ``node`` (fully qualified): track what it waits for
        (key ``waiting_for``: comma-separated topics; message ``running``: nothing)."""
        self.watchdog.waiting(node, message, values)
        if MATCHED_KEY in values and not self.started:     # MasterConfig.matches
            self.matched(node, values[MATCHED_KEY])
        if 'ready' in values:               # key ``ready``: see MasterConfig.ready_from
            self.startup.readiness(node, values)

    def interrupted(self, now: float) -> RunReport | None:
        """The report of a run stopped from outside (``None`` when it had ended)."""
        if self.finished:
            return None
        return self.report('interrupted', now,
                           f'interrupted at t = {self.sim_time:.3f} s (step {self.k})'
                           if self.started else 'interrupted before stepping started')

    # ------------------------------------------------------------------ blame
    def blame(self, topics: Sequence[str], graph: GraphView) -> tuple[list[str], list[str]]:
        """The stalled participants behind missing topics, and the chain of waits
        (:meth:`StepWatchdog.blame <unicycle_lockstep.master_watch.StepWatchdog.blame>`)."""
        return self.watchdog.blame(topics, graph, self.graph_watch)

    # ------------------------------------------------------------------ internals
    def _step_of(self, stamp_ns: int) -> int:
        return round((stamp_ns - self.origin_ns) / self.config.period_ns)

    def _on_refuse(self, name: str, stamp_ns: int, reason: str) -> None:
        self._refusals.append(Refuse(name, stamp_ns, f'{name} command on '
                                                     f'{self.config.inputs[name]} refused: '
                                                     f'{reason}'))

    def _drain(self) -> list[Action]:
        out: list[Action] = list(self._refusals)
        self._refusals.clear()
        return out

    def _on_gate(self, stamp_ns: int, got: dict[str, Any]) -> None:
        self._fired[stamp_ns] = got

    def _ready(self, now: float) -> list[Action]:
        """Advance when the inputs of the current step are complete."""
        stamp = self.stamp_ns
        for old in [s for s in self._fired if s < stamp]:
            del self._fired[old]
        got = self._fired.pop(stamp, None)
        if got is None:
            return []
        self.watchdog.progress = now
        return [Advance(self.k, got)]

    def _finish(self, now: float, code: int, status: str, message: str,
                stalled: Sequence[str] = (), waiting_for: Sequence[str] = (),
                silent_for: Mapping[str, float] | None = None,
                foreign: Sequence[tuple[str, Endpoint]] = ()) -> Finish:
        wall = now - self._t0
        sim = self.sim_time
        rtf = sim / wall if wall > 0 else float('nan')
        values: dict[str, str] = {'steps': str(self.k), 'sim_time': f'{sim:.3f}',
                                  'wall_time': f'{wall:.3f}', 'real_time_factor': f'{rtf:.2f}'}
        if status == 'stalled':
            values.update(stalled=','.join(stalled), waiting_for=','.join(waiting_for))
        silent = {n: round(s, 3) for n, s in (silent_for or {}).items()}
        if silent:
            values['silent_for'] = ','.join(f'{n}={s:.3f}' for n, s in silent.items())
        if foreign:
            values.update(PublisherGuard.values(foreign))
        verdicts = dict(self._verdicts()) if self._verdicts is not None else {}
        for key, v in verdicts.items():
            values[key] = 'none' if v is None else f'{v:.3f}'
        jitter: dict[str, float] = {}
        if self.pacing is not None and self.pacing.fired > 2:
            jitter = self.pacing.stats().as_report()
            values.update(jitter_p50_ms=f'{jitter["p50_ms"]:.3f}',
                          jitter_p99_ms=f'{jitter["p99_ms"]:.3f}',
                          jitter_max_ms=f'{jitter["max_ms"]:.3f}',
                          late_p99_ms=f'{jitter["late_p99_ms"]:.3f}',
                          late_max_ms=f'{jitter["late_max_ms"]:.3f}',
                          missed_periods=str(jitter['missed_periods']),
                          missed_deadlines=str(jitter['missed_deadlines']))
            message += (f'; period jitter p99 {values["jitter_p99_ms"]} ms, max '
                        f'{values["jitter_max_ms"]} ms, missed periods {values["missed_periods"]}'
                        f'; deadline lateness p99 {values["late_p99_ms"]} ms, max '
                        f'{values["late_max_ms"]} ms, missed deadlines '
                        f'{values["missed_deadlines"]}')
        report = replace(self.report(status, now, message), exit_code=code, wall_time=wall,
                         real_time_factor=rtf, stalled=tuple(stalled),
                         waiting_for=tuple(waiting_for), verdicts=verdicts, jitter=jitter,
                         silent_for=silent,
                         foreign=tuple(f'{e.describe()} on {t}' for t, e in foreign))
        self.finished = Finish(code, report, self.stamp_ns, values)
        return self.finished
