"""The time master's concerns, one small class each
(:class:`~unicycle_lockstep.lockstep_master.LockstepMaster` composes them):

* :class:`GraphWatch` -- one graph per ROS domain and the topology's publishers only: a
  second graph (a node name twice, another ``/clock`` publisher), foreign publishers of a
  step input, the publishers seen since start-up (a dead node keeps its blame), the
  participants missing from the graph;
* :class:`StartupCheck` -- stepping starts once every participant is in the graph, every
  endpoint count of the topology is reached, the ``ready_from`` participants say so and
  every node has matched each of its endpoints at its own end, held for ``settle``;
* :class:`StepWatchdog` -- a step without progress is re-published after ``resend_after``
  (faster during realtime's step-0 handshake); after ``stall_timeout`` the stalled
  participants are blamed by following the ``waiting_for`` diagnostics upstream;
* :class:`Liveness` -- realtime: a participant gone, a step input or heartbeat silent, a
  ``alive_from`` participant's status silent for ``dead_after``.

Each answers with plain values (texts, names, durations); the machine turns them into its
actions.  Wall-clock times ``now`` are float seconds of a steady clock.  No ROS.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from .readiness import parse_matched, unmatched

if TYPE_CHECKING:
    from .lockstep_master import GraphView, MasterConfig

__all__ = ['GraphWatch', 'StartupCheck', 'StepWatchdog', 'Liveness', 'PRIME_RESEND',
           'short_name']

#: realtime's step-0 handshake re-publishes step 0 at least this often [s wall]
PRIME_RESEND = 0.05

_SHARED_DOMAIN = ('(two runs share ROS_DOMAIN_ID: give each its own; or a run killed with '
                  'SIGKILL less than 20 s ago: its DDS lease runs out)')


def short_name(node: str) -> str:
    """A node's name without its namespace."""
    return node.rsplit('/', 1)[-1]


class GraphWatch:
    """What the graph holds beyond the topology (see the module docstring)."""

    def __init__(self, config: MasterConfig) -> None:
        self.config = config
        self._foreign: dict[str, frozenset[str]] = {}     # topic -> foreign publishers reported
        self._seen: dict[str, set[str]] = {}              # topic -> publishers seen

    def other_graph(self, graph: GraphView) -> str:
        """Text naming a second graph on this ROS domain (duplicate node names, a second
        publisher of ``/clock``), ``''`` when there is none."""
        names = list(graph.node_names())
        mine = {*self.config.participants, short_name(self.config.me)} - {''}
        dup = sorted(n for n in mine if names.count(n) > 1)
        if dup:
            return (f'another graph on this ROS domain: node name(s) {", ".join(dup)} '
                    f'appear more than once {_SHARED_DOMAIN}')
        clocks = sorted(set(graph.publishers('/clock')) - {self.config.me})
        if clocks:
            return (f'another time master on this ROS domain: {", ".join(clocks)} publishes '
                    f'/clock {_SHARED_DOMAIN}')
        return ''

    def foreign_publishers(self, graph: GraphView) -> list[tuple[str, str]]:
        """``(step input, text)`` for each step input with more publishers than the
        topology names, when the extra nodes changed (each reported once)."""
        out: list[tuple[str, str]] = []
        for name, topic in self.config.inputs.items():
            expected = self.config.endpoints.get(topic, (1, 0))[0]
            pubs = sorted(graph.publishers(topic))
            if len(pubs) <= expected:
                continue
            seen = self._seen.get(topic, set())
            foreign = frozenset(p for p in pubs if p not in seen) or frozenset(pubs)
            if self._foreign.get(topic) != foreign:
                self._foreign[topic] = foreign
                out.append((name, f'{len(pubs)} publishers of {topic} (expected {expected}): '
                                  f'foreign {", ".join(sorted(foreign))}'))
        return out

    def publishers_of(self, topic: str, graph: GraphView) -> set[str]:
        """The publishers of ``topic`` now and any seen before."""
        seen = self._seen.setdefault(topic, set())
        seen |= set(graph.publishers(topic))
        return set(seen)

    def note_publishers(self, graph: GraphView) -> None:
        """Stepping starts: the publishers of every topic are the topology's."""
        for topic in graph.topics():
            self.publishers_of(topic, graph)

    def missing_participants(self, graph: GraphView) -> list[str]:
        """The participants not in the graph now."""
        present = set(graph.node_names())
        return [p for p in self.config.participants if p not in present]


class StartupCheck:
    """When stepping may start (see the module docstring).

    :param now: when the master was created [s] (``startup_timeout`` counts from here)
    """

    def __init__(self, config: MasterConfig, now: float) -> None:
        self.config = config
        self.t0 = now
        self._ready: set[str] = set()                     # MasterConfig.ready_from heard
        self._complete_since: float | None = None         # the conditions hold since
        self._matched: dict[str, dict[str, int]] = {}     # node FQN -> its matched counts
        self._unmatched: dict[str, str] = {}              # node FQN -> what it still misses
        #: node FQN -> when its endpoints were first seen all matched [s] (start-up trace)
        self.matched_at: dict[str, float] = {}

    def matched(self, node: str, text: str) -> None:
        """``node``'s endpoint match counts (the value of
        :data:`~unicycle_lockstep.readiness.MATCHED_KEY`; the newest report counts)."""
        self._matched[node] = parse_matched(text)

    def readiness(self, node: str, values: Mapping[str, str]) -> None:
        """A ``ready`` key/value of ``node``'s status (``unmatched``: what it misses)."""
        if values['ready'] == 'true':
            self._ready.add(node)
        else:
            self._ready.discard(node)
            self._unmatched[node] = values.get('unmatched', '')

    def poll(self, now: float, graph: GraphView, missing: Sequence[str]) -> str | None:
        """``'go'`` once the conditions have held for ``settle``, a failure text after
        ``startup_timeout``, else ``None`` (wait).

        :param missing: the participants missing from the graph
        """
        cfg = self.config
        short = self._short_endpoints(graph)
        unready = [n for n in cfg.ready_from if n not in self._ready]
        unmatched_ends = self._unmatched_ends(now)
        complete = not missing and not short and not unready and not unmatched_ends \
            and all(graph.subscriber_count(t) >= 1 for t in cfg.watched) \
            and all(graph.publisher_count(t) >= 1 for t in cfg.inputs.values())
        if not complete:
            self._complete_since = None
        elif self._complete_since is None:
            self._complete_since = now
        if self._complete_since is not None and now - self._complete_since >= cfg.settle:
            return 'go'
        if now - self.t0 <= cfg.startup_timeout:
            return None
        counts = ', '.join(f'{name} {graph.publisher_count(topic)}'
                           for name, topic in cfg.inputs.items())
        return (f'{cfg.mode} could not start: participants missing from the graph: '
                f'{", ".join(missing) or "none"}; command publishers: {counts}'
                + (f'; endpoints missing: {"; ".join(short)}' if short else '')
                + ''.join(f'; {n} not ready (unmatched: {self._unmatched.get(n, "?")})'
                          for n in unready)
                + ''.join(f'; {n} endpoints not matched: {", ".join(u)}'
                          for n, u in unmatched_ends.items()))

    def _unmatched_ends(self, now: float) -> dict[str, list[str]]:
        """``node -> endpoints short of MasterConfig.matches`` (nodes all matched are
        left out; a node that never reported has every endpoint short)."""
        out: dict[str, list[str]] = {}
        for node, need in self.config.matches.items():
            short = unmatched(self._matched.get(node, {}), need)
            if short:
                out[node] = short
            else:
                self.matched_at.setdefault(node, now)
        return out

    def _short_endpoints(self, graph: GraphView) -> list[str]:
        """The topics with fewer publishers or subscribers than the topology says."""
        out = []
        for topic, (pubs, subs) in self.config.endpoints.items():
            p, s = graph.publisher_count(topic), graph.subscriber_count(topic)
            if p < pubs or s < subs:
                out.append(f'{topic} publishers {p}/{pubs}, subscribers {s}/{subs}')
        return out


class StepWatchdog:
    """Resend and stall of a step without progress (see the module docstring).

    :param now: wall-clock time of creation [s]
    """

    def __init__(self, config: MasterConfig, now: float) -> None:
        self.config = config
        self.progress = self.resent = now                 # last progress, last resend [s]
        self._waiting: dict[str, list[str]] = {}          # node FQN -> topics it waits for

    def restart(self, now: float) -> None:
        """Stepping (or the handshake) starts: progress now."""
        self.progress = self.resent = now

    def waiting(self, node: str, message: str, values: Mapping[str, str]) -> None:
        """``node``'s status: what it waits for (key ``waiting_for``: comma-separated
        topics; message ``running``: nothing)."""
        if 'waiting_for' in values:
            self._waiting[node] = [t for t in values['waiting_for'].split(',') if t]
        elif message == 'running':
            self._waiting.pop(node, None)

    def check(self, now: float, priming: bool) -> str | None:
        """``'stall'`` after ``stall_timeout`` without progress, ``'resend'`` when the step
        is due to be re-published (then counted as resent), else ``None``."""
        cfg = self.config
        idle = now - self.progress
        if idle > cfg.stall_timeout:
            return 'stall'
        # realtime's handshake resends faster: its duration is the lag of the stamps
        # (origin at step 0) behind the nodes' clock
        every = min(cfg.resend_after, PRIME_RESEND) if priming else cfg.resend_after
        if now - self.resent > every and idle > every:
            self.resent = now
            return 'resend'
        return None

    def blame(self, topics: Sequence[str], graph: GraphView,
              watch: GraphWatch) -> tuple[list[str], list[str]]:
        """The stalled participants behind missing topics, and the chain of waits.

        A participant that publishes a missing topic and itself reports waiting for
        inputs passes the blame upstream; one that reports nothing is stalled (dead,
        hung, or its messages lost).  Publishers seen since start-up count (a dead node
        has left the graph).
        """
        stalled: list[str] = []
        chain: list[str] = []
        frontier, seen = list(topics), set(topics)
        while frontier:
            topic = frontier.pop(0)
            pubs = sorted(watch.publishers_of(topic, graph) - {self.config.me})
            if not pubs:
                stalled.append(f'(no publisher of {topic})')
            for node in pubs:
                waits = self._waiting.get(node)
                if waits:
                    chain.append(f'{short_name(node)} waits for {", ".join(waits)}')
                    frontier += [w for w in waits if w not in seen]
                    seen.update(waits)
                elif short_name(node) not in stalled:
                    stalled.append(short_name(node))
        return stalled, chain


class Liveness:
    """Realtime: who has gone quiet for ``dead_after`` (see the module docstring)."""

    def __init__(self, config: MasterConfig) -> None:
        self.config = config
        self._heard: dict[str, float] = {}                # step input / heartbeat -> last [s]
        self._alive: dict[str, float] = {}                # alive_from -> last status [s]

    def restart(self, now: float) -> None:
        """Stepping starts: everyone counts as heard now."""
        self._heard = dict.fromkeys([*self.config.inputs, *self.config.heartbeats], now)
        self._alive = dict.fromkeys(self.config.alive_from, now)

    def heard(self, name: str, now: float) -> None:
        """A step input or heartbeat ``name`` arrived."""
        self._heard[name] = now

    def alive(self, node: str, now: float) -> None:
        """A ``/diagnostics`` status of ``node`` arrived (counts for ``alive_from``)."""
        if node in self._alive or node in self.config.alive_from:
            self._alive[node] = now

    def silent(self, now: float, since: float) -> tuple[dict[str, float], dict[str, float]]:
        """``(topics, participants)`` silent for more than ``dead_after``, each with how
        long [s]: the step inputs and heartbeats by topic, the ``alive_from`` participants
        by short name (never heard: counted from ``since``)."""
        cfg = self.config
        watched = {**cfg.inputs, **cfg.heartbeats}
        quiet = {watched[n]: now - self._heard.get(n, since) for n in watched}
        mute = {short_name(n): now - self._alive.get(n, since) for n in cfg.alive_from}
        return ({t: s for t, s in quiet.items() if s > cfg.dead_after},
                {n: s for n, s in mute.items() if s > cfg.dead_after})
