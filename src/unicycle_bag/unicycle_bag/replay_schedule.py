"""What ``replay`` plays, and when: the schedule of a bag's messages and the playback
control, without ROS (:mod:`unicycle_bag.replay` publishes them).

Every recorded topic is published with its recorded type and QoS (the bag's
``offered_qos_profiles``: reliable when every profile is, transient-local when every
profile is, the first profile's history and depth, :func:`merged_qos`) and the recorded
serialized bytes, in log-time order, paced by the log times (:class:`PlaybackControl`);
:func:`schedule` applies ``--start``/``--stop``/``--topics``/``--exclude``/``--remap``.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from unicycle_scenario import topics as T

from .bag_reader import RawBag, RawTopic
from .bag_writer import QosSpec

__all__ = ['ReplayOptions', 'ReplayItem', 'schedule', 'merged_qos', 'PlaybackControl']


@dataclass(frozen=True)
class ReplayOptions:
    """What to play and how (see the module docstring).

    :param rate: factor of recorded time (``math.inf``: as fast as possible)
    :param start: offset of the first message to play from the bag's first message [s]
    :param stop: offset after which nothing is played [s] (``None``: the end)
    :param topics: topics to play (fully qualified; empty: all)
    :param exclude: topics not to play
    :param remap: ``{recorded name: published name}``
    :param clock: publish ``/clock`` from the log times (a recorded ``/clock`` is not played)
    :param loop: start again at the end
    :param paused: start paused
    """

    rate: float = 1.0
    start: float = 0.0
    stop: float | None = None
    topics: frozenset[str] = frozenset()
    exclude: frozenset[str] = frozenset()
    remap: Mapping[str, str] = field(default_factory=dict)
    clock: bool = False
    loop: bool = False
    paused: bool = False

    def __post_init__(self) -> None:
        if not (self.rate > 0):
            raise ValueError(f'--rate {self.rate}: must be > 0 (or max)')
        if self.start < 0 or (self.stop is not None and self.stop < self.start):
            raise ValueError(f'--start {self.start} / --stop {self.stop}: need 0 <= start '
                             '<= stop')


@dataclass(frozen=True)
class ReplayItem:
    """One message to publish: the published topic, its log time [ns], the bytes."""

    topic: str
    log_ns: int
    data: bytes


def schedule(bag: RawBag, opts: ReplayOptions) -> list[ReplayItem]:
    """The messages of ``bag`` that ``opts`` plays, in log-time order, remapped."""
    if not bag.messages:
        return []
    t0 = bag.messages[0][1]
    lo = t0 + round(opts.start * 1e9)
    hi = None if opts.stop is None else t0 + round(opts.stop * 1e9)
    out = []
    for topic, log_ns, data in bag.messages:
        if opts.topics and topic not in opts.topics or topic in opts.exclude:
            continue
        if opts.clock and topic == T.CLOCK:
            continue
        if log_ns < lo or (hi is not None and log_ns > hi):
            continue
        out.append(ReplayItem(opts.remap.get(topic, topic), log_ns, data))
    return out


def merged_qos(topic: RawTopic) -> QosSpec:
    """The QoS to publish ``topic`` with: reliable if every recorded profile is,
    transient-local if every one is; history and depth of the first (rosbag2 defaults
    without profiles)."""
    profiles = [QosSpec.from_rosbag2(p) for p in topic.qos_profiles]
    if not profiles:
        return QosSpec()
    return QosSpec(
        reliability='reliable' if all(p.reliability == 'reliable' for p in profiles)
        else 'best_effort',
        durability='transient_local' if all(p.durability == 'transient_local'
                                            for p in profiles) else 'volatile',
        history=profiles[0].history, depth=max(1, profiles[0].depth))


class PlaybackControl:
    """Pause / resume / step / quit requests and the recorded-time → wall-time mapping.

    Thread-safe requests (services and the key reader call them); :meth:`due` tells the
    player how long to wait before the group of messages logged at ``log_ns``.
    """

    def __init__(self, rate: float, paused: bool = False) -> None:
        self.rate = rate
        self._lock = threading.Lock()
        self.paused = paused
        self.quit = False
        self._steps = 0
        self._anchor: tuple[int, float] | None = None   # (log_ns, wall monotonic)

    def set_paused(self, paused: bool) -> None:
        with self._lock:
            if self.paused and not paused:
                self._anchor = None           # re-anchor at the next message
            self.paused = paused

    def toggle(self) -> bool:
        """Pause when playing, resume when paused; returns the new ``paused``."""
        self.set_paused(not self.paused)
        return self.paused

    def request_step(self) -> None:
        with self._lock:
            self._steps += 1

    def request_quit(self) -> None:
        self.quit = True

    def restart(self) -> None:
        """A new pass over the bag (loop): the next message is due at once."""
        with self._lock:
            self._anchor = None

    def due(self, log_ns: int, now: float) -> float | None:
        """Seconds to wait before publishing the group logged at ``log_ns``; ``None``
        while paused without a step request.  A step is consumed by :meth:`published`."""
        with self._lock:
            if self.paused:
                return 0.0 if self._steps > 0 else None
            if self._anchor is None or math.isinf(self.rate):
                self._anchor = (log_ns, now)
                return 0.0
            t_log, t_wall = self._anchor
            return max(0.0, t_wall + (log_ns - t_log) * 1e-9 / self.rate - now)

    def published(self, log_ns: int, now: float) -> None:
        """The group at ``log_ns`` went out (a paused step is used up; while paused the
        anchor moves along, so that resuming continues from here)."""
        with self._lock:
            if self.paused and self._steps > 0:
                self._steps -= 1
                self._anchor = None


def _resolve(name: str, namespace: str) -> str:
    return T.resolve(name, namespace)


def _parse_remap(items: Sequence[str], namespace: str) -> dict[str, str]:
    out = {}
    for item in items:
        src, sep, dst = item.partition(':=')
        if not sep or not src or not dst:
            raise ValueError(f'--remap {item!r}: expected FROM:=TO')
        out[_resolve(src, namespace)] = _resolve(dst, namespace)
    return out
