"""The time master's concerns, one small class each
(:class:`~unicycle_lockstep.lockstep_master.LockstepMaster` composes them):

* :class:`GraphWatch` -- one graph per ROS domain: a second graph at start-up (a node name
  twice, another ``/clock`` publisher), the publishers seen since start-up (a dead node
  keeps its blame), the participants missing from the graph;
* :class:`PublisherGuard` -- the topology's publishers only: every publisher endpoint of a
  guarded topic (every input of a node: commands, setpoints, sensors, ``/clock``) is
  known by its DDS GID from step 0 on; any other (whatever its node name, run id or
  stamps) is foreign, named by node, namespace and GID;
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
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .readiness import parse_matched, unmatched

if TYPE_CHECKING:
    from .lockstep_master import GraphView, MasterConfig

__all__ = ['GraphWatch', 'StartupCheck', 'StepWatchdog', 'Liveness', 'PRIME_RESEND',
           'short_name', 'Endpoint', 'PublisherGuard']

#: realtime's step-0 handshake re-publishes step 0 at least this often [s wall]
PRIME_RESEND = 0.05

_SHARED_DOMAIN = ('(two runs share ROS_DOMAIN_ID: give each its own; or a run killed with '
                  'SIGKILL a moment ago: its DDS lease runs out, 1.5 s with the graph\'s '
                  'profile, 20 s without)')


def short_name(node: str) -> str:
    """A node's name without its namespace."""
    return node.rsplit('/', 1)[-1]


@dataclass(frozen=True)
class Endpoint:
    """One publisher endpoint of a topic, as DDS discovery reports it.

    :param node: node name (without namespace; ``_NODE_NAME_UNKNOWN_`` for a participant
        that announced none)
    :param namespace: node namespace
    :param gid: the endpoint's DDS GID (hex): unique even when two nodes share a name
    :param durability: its offered durability (``volatile``, ``transient_local``, ...)
    """

    node: str
    namespace: str
    gid: str
    durability: str = ''

    @property
    def named(self) -> bool:
        """Its node's name is known (DDS discovers an endpoint a moment before the ROS
        graph learns which node it belongs to)."""
        return bool(self.node) and not self.node.startswith('_NODE_NAME_UNKNOWN')

    @property
    def fqn(self) -> str:
        """The node's fully qualified name."""
        return f'{self.namespace.rstrip("/")}/{self.node}'

    def describe(self) -> str:
        """``node <name> (namespace <ns>, GID <gid>)``."""
        return f'node {self.node} (namespace {self.namespace}, GID {self.gid})'


class PublisherGuard:
    """The topology's publishers only (see the module docstring).

    :param guarded: ``fully qualified topic -> node FQNs`` the topology says publish it
        (:meth:`unicycle_scenario.graph.Graph.guarded_topics`); empty: nothing guarded
    :param hints: ``topic -> text`` added to the report of a foreign publisher there
        (the setpoint's: where an operator publishes instead)
    """

    def __init__(self, guarded: Mapping[str, Sequence[str]],
                 hints: Mapping[str, str] | None = None) -> None:
        self.guarded = {t: tuple(n) for t, n in guarded.items()}
        self.hints = dict(hints or {})
        self._known: dict[str, frozenset[str]] = {}      # topic -> GIDs of step 0

    @property
    def armed(self) -> bool:
        """The graph's own endpoints are known (stepping started)."""
        return bool(self._known) or not self.guarded

    def arm(self, graph: GraphView) -> list[tuple[str, Endpoint]]:
        """Stepping starts: the endpoints of each guarded topic must be the topology's --
        each of its nodes once, no other.  Returns the ``(topic, endpoint)`` pairs that are
        not (a node of another name; every endpoint of a name seen more than once: which
        one is the graph's cannot be told); when there are none, their GIDs are the
        graph's from now on."""
        bad: list[tuple[str, Endpoint]] = []
        known: dict[str, frozenset[str]] = {}
        for topic, nodes in self.guarded.items():
            ends = list(graph.publisher_endpoints(topic))
            names = [e.fqn for e in ends]
            bad += [(topic, e) for e in ends if e.fqn not in nodes or names.count(e.fqn) > 1]
            known[topic] = frozenset(e.gid for e in ends)
        if not bad:
            self._known = known
        return bad

    def over(self, topic: str, matched: int) -> bool:
        """A subscription of the guarded ``topic`` has matched more publishers than the
        topology has (``matched``: its DDS matched-publication count).  DDS matches a
        writer before it delivers any of its samples, and the graph view names the writer
        only later (a separate discovery sample): the count catches a foreign sample on
        delivery, before the graph view could (False before :meth:`arm`)."""
        known = self._known.get(topic)
        return known is not None and matched > len(known)

    def changed(self, graph: GraphView) -> bool:
        """Cheap test (endpoint counts only) that a guarded topic has a publisher more than
        at step 0 -- run before each step is integrated; :meth:`foreign` tells who."""
        return any(graph.publisher_count(t) > len(self._known.get(t, ()))
                   for t in self.guarded)

    def foreign(self, graph: GraphView) -> list[tuple[str, Endpoint]]:
        """``(topic, endpoint)`` of every publisher of a guarded topic whose GID was not the
        graph's at step 0 (empty before :meth:`arm`)."""
        if not self._known:
            return []
        return [(topic, e) for topic in self.guarded
                for e in graph.publisher_endpoints(topic)
                if e.gid not in self._known.get(topic, frozenset())]

    def text(self, found: Sequence[tuple[str, Endpoint]]) -> str:
        """One line naming every foreign publisher, its topic, and the hint of its topic;
        a volatile publisher on a transient-local topic is told that its messages never
        arrive."""
        parts = []
        for topic, e in found:
            part = f'{e.describe()} publishes {topic}'
            if e.durability == 'volatile' and topic in self.hints:
                part += (' with volatile durability (the ros2 topic pub default), '
                         'QoS-incompatible with the graph\'s transient_local subscriptions: '
                         'none of its messages reach the graph')
            parts.append(part)
        allowed = '; '.join(f'{t} by {", ".join(short_name(n) for n in self.guarded[t])}'
                            for t in dict.fromkeys(t for t, _e in found))
        hints = ''.join(f'; {self.hints[t]}' for t in dict.fromkeys(t for t, _e in found)
                        if t in self.hints)
        return (f'foreign publisher(s) on the graph\'s own topics: {"; ".join(parts)} (the '
                f'topology has {allowed} only; without DDS security a peer on the domain can '
                f'be detected, not excluded: docs/design.md#security){hints}')

    @staticmethod
    def values(found: Sequence[tuple[str, Endpoint]]) -> dict[str, str]:
        """``/diagnostics`` key/values of the foreign publishers."""
        return {'foreign_publishers': ';'.join(
            f'topic={t},node={e.node},namespace={e.namespace},gid={e.gid}' for t, e in found)}


class GraphWatch:
    """What the graph holds beyond the topology (see the module docstring)."""

    def __init__(self, config: MasterConfig) -> None:
        self.config = config
        self._dup: list[str] = []                         # duplicate names reported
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

    def duplicates(self, graph: GraphView) -> list[str]:
        """The graph's node names seen more than once now (each change reported once;
        while stepping a duplicate name alone stops nothing: the publisher guard decides)."""
        names = list(graph.node_names())
        mine = {*self.config.participants, short_name(self.config.me)} - {''}
        dup = sorted(n for n in mine if names.count(n) > 1)
        if dup == self._dup:
            return []
        self._dup = dup
        return dup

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
