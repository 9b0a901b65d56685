"""Exact start-up readiness: every node says which of its endpoints DDS has matched.

A reader that has matched a writer (what the graph API and the recorder's reader see)
may still be unknown to that writer for a moment, and the writer's first message then
never reaches it (a fresh-clone run lost the bag's first ``wheel/torque_cmd``).  So each
node of the graph reports on ``/diagnostics``, key :data:`MATCHED_KEY`, the count DDS
gives on *its own* side of each endpoint -- a publisher's matched subscriptions
(``Publisher.get_subscription_count``), a subscription's matched publishers
(``Subscription.get_publisher_count``) -- and the time master starts step 0 once every
edge of the topology is matched at both ends
(:meth:`unicycle_scenario.graph.Graph.expected_matches`,
:attr:`unicycle_lockstep.lockstep_master.MasterConfig.matches`).  This replaces the 0.5 s
settle that used to cover the race.

Format of the value: ``pub /unicycle/imu=4;sub /clock=1`` (``;``-separated
``<kind> <fully qualified topic>=<count>``).  Pure: no ROS import.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Mapping

__all__ = ['MATCHED_KEY', 'IGNORED_TOPICS', 'format_matched', 'parse_matched',
           'unmatched', 'STARTUP_TRACE_ENV', 'startup_trace']

#: ``/diagnostics`` key of a node's matched-endpoint counts
MATCHED_KEY = 'matched'
#: endpoints no start-up condition depends on (never reported)
IGNORED_TOPICS = frozenset({'/rosout', '/parameter_events', '/diagnostics'})
#: environment variable: a directory where each process appends its start-up milestones
#: (``make bench``'s start-up block); unset: nothing is written
STARTUP_TRACE_ENV = 'UNICYCLE_STARTUP_TRACE'


def format_matched(counts: Iterable[tuple[str, str, int]]) -> str:
    """``(kind, topic, count)`` triples -> the :data:`MATCHED_KEY` value (sorted)."""
    return ';'.join(sorted(f'{kind} {topic}={count}' for kind, topic, count in counts))


def parse_matched(text: str) -> dict[str, int]:
    """The :data:`MATCHED_KEY` value -> ``{'<kind> <topic>': count}``; malformed items
    are skipped (a foreign status never stops the master)."""
    out: dict[str, int] = {}
    for item in text.split(';'):
        key, sep, value = item.rpartition('=')
        if not sep or not key:
            continue
        try:
            out[key.strip()] = int(value)
        except ValueError:
            continue
    return out


def unmatched(counts: Mapping[str, int], need: Mapping[str, int]) -> list[str]:
    """The endpoints of ``need`` (``'<kind> <topic>' -> minimum``) that ``counts`` does not
    reach, as ``'<kind> <topic> 1/3'``."""
    return [f'{key} {counts.get(key, 0)}/{n}' for key, n in sorted(need.items())
            if counts.get(key, 0) < n]


def startup_trace(event: str, node: str = '', at: float | None = None) -> None:
    """Append ``<pid> <event> <time.monotonic()> <node>`` to ``$UNICYCLE_STARTUP_TRACE/
    startup.log`` when the variable is set (one ``write`` of one line: processes do not
    interleave).  ``CLOCK_MONOTONIC`` is the same clock in every process of the machine.

    :param at: the time of the event [s, ``time.monotonic``] (default: now)
    """
    where = os.environ.get(STARTUP_TRACE_ENV)
    if not where:
        return
    line = f'{os.getpid()} {event} {time.monotonic() if at is None else at:.6f} {node}\n'
    try:
        fd = os.open(os.path.join(where, 'startup.log'),
                     os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line.encode())
        finally:
            os.close(fd)
    except OSError:
        pass
