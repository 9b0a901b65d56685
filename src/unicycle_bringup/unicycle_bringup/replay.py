"""``replay <bag> [...]``: publish a bag's messages back onto DDS, as they were recorded.

Every recorded topic is published with its recorded type and QoS (the bag's
``offered_qos_profiles``: reliable when every profile is, transient-local when every
profile is, the first profile's history and depth) and the recorded serialized bytes
(``Publisher.publish(bytes)``: subscribers get what the recorder got, byte for byte), in
log-time order, paced by the log times (the message stamps, simulated time in lockstep):

``--rate F`` (factor of recorded time: ``0.5`` half speed, ``max`` as fast as possible),
``--start S`` / ``--stop S`` (offsets [s] from the first message), ``--topics A B ...``
(only these; names as recorded or relative to ``--namespace``), ``--exclude ...``,
``--remap FROM:=TO`` (repeatable), ``--clock`` (publish ``/clock`` with each message
group's log time -- the recorded stamps -- instead of replaying a recorded ``/clock``),
``--loop``, ``--paused`` (start paused), ``--delay S`` (wait before the first message,
for discovery) and ``--wait-for-subscribers S`` (wait up to S seconds until every
published topic has a subscriber).

While playing: services ``~/pause`` (``std_srvs/SetBool``: true pauses, false resumes),
``~/toggle_pause`` and ``~/step`` (``std_srvs/Trigger``; ``step`` publishes the next
group of messages sharing one log time, i.e. one lockstep step, while paused); on a
terminal, keys ``space`` (pause/resume), ``s`` (step), ``q`` (quit).

Bags cut short by a kill play up to the cut (read linearly with
:func:`unicycle_analysis.bag_reader.read_raw`; a warning says so).  Foreign bags play too:
only the message types must be importable here (others are skipped with a warning).
Exit status: 0 done, 2 the bag cannot be read or the options are bad.
"""

from __future__ import annotations

import argparse
import math
import os
import select
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from unicycle_analysis.bag_reader import BagReadError, RawBag, RawTopic, read_raw
from unicycle_model.config import ConfigError
from unicycle_scenario import topics as T

from .bag_writer import QosSpec

__all__ = ['ReplayOptions', 'ReplayItem', 'schedule', 'merged_qos', 'PlaybackControl',
           'main']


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


def _key_reader(control: PlaybackControl) -> threading.Thread | None:
    """Single keys from the terminal (space, s, q), in a daemon thread; ``None`` when
    stdin is not a terminal."""
    if not sys.stdin.isatty():
        return None
    import termios
    import tty

    fd = sys.stdin.fileno()
    old = termios.tcgetattr(fd)

    def run() -> None:
        try:
            tty.setcbreak(fd)
            while not control.quit:
                ready, _, _ = select.select([fd], [], [], 0.2)
                if not ready:
                    continue
                key = os.read(fd, 1).decode(errors='ignore')
                if key == ' ':
                    print('[paused]' if control.toggle() else '[playing]', flush=True)
                elif key == 's':
                    control.request_step()
                elif key == 'q':
                    control.request_quit()
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, old)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread


def play(bag: RawBag, opts: ReplayOptions, *, delay: float = 0.0,
         wait_for_subscribers: float = 0.0, keys: bool = True, args: Sequence[str] = (),
         log: Any = print) -> int:
    """Publish the bag (rclpy); returns the number of messages published."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from std_srvs.srv import SetBool, Trigger

    from unicycle_ros.convert import to_time
    from unicycle_ros.qos import qos_for

    from .recorder_node import message_class, qos_profile

    items = schedule(bag, opts)
    rclpy.init(args=list(args))
    node = Node('replay')
    control = PlaybackControl(opts.rate, opts.paused)
    pubs: dict[str, Any] = {}
    skipped: list[str] = []
    for name, topic in bag.topics.items():
        out = opts.remap.get(name, name)
        if out in pubs or not any(i.topic == out for i in items):
            continue
        try:
            cls = message_class(topic.type)
        except (ConfigError, ValueError):
            skipped.append(f'{name} ({topic.type or "no type"})')
            continue
        pubs[out] = node.create_publisher(cls, out, qos_profile(merged_qos(topic)))
    if skipped:
        log(f'replay: not played (type not available here): {", ".join(skipped)}')
    items = [i for i in items if i.topic in pubs]
    clock_pub = node.create_publisher(Clock, T.CLOCK, qos_for(T.CLOCK)) if opts.clock \
        else None

    def on_pause(req: Any, resp: Any) -> Any:
        control.set_paused(bool(req.data))
        resp.success, resp.message = True, 'paused' if control.paused else 'playing'
        return resp

    def on_toggle(req: Any, resp: Any) -> Any:
        resp.success, resp.message = True, 'paused' if control.toggle() else 'playing'
        return resp

    def on_step(req: Any, resp: Any) -> Any:
        control.request_step()
        resp.success, resp.message = control.paused, 'stepped' if control.paused else \
            'not paused: step ignored'
        return resp

    services = [node.create_service(SetBool, '~/pause', on_pause),
                node.create_service(Trigger, '~/toggle_pause', on_toggle),
                node.create_service(Trigger, '~/step', on_step)]
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    if keys:
        _key_reader(control)
    published = 0
    try:
        deadline = time.monotonic() + wait_for_subscribers
        while time.monotonic() < deadline and any(
                p.get_subscription_count() == 0 for p in pubs.values()):
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + delay
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=min(0.05, max(0.0, end - time.monotonic())))
        last_clock = -1
        while not control.quit:
            i = 0
            control.restart()
            while i < len(items) and not control.quit and rclpy.ok():
                log_ns = items[i].log_ns
                wait = control.due(log_ns, time.monotonic())
                if wait is None or wait > 0:
                    executor.spin_once(timeout_sec=0.05 if wait is None else min(wait, 0.05))
                    continue
                if clock_pub is not None and log_ns != last_clock:
                    msg = Clock()
                    msg.clock = to_time(log_ns)
                    clock_pub.publish(msg)
                    last_clock = log_ns
                while i < len(items) and items[i].log_ns == log_ns:
                    pubs[items[i].topic].publish(items[i].data)
                    published += 1
                    i += 1
                control.published(log_ns, time.monotonic())
                executor.spin_once(timeout_sec=0.0)
            if not opts.loop or not items:
                break
            last_clock = -1
        # reliable subscribers fetch what is still in the writers' histories
        for pub in pubs.values():
            pub.wait_for_all_acked(Duration(seconds=5.0))
    except KeyboardInterrupt:
        pass
    finally:
        control.request_quit()
        for s in services:
            node.destroy_service(s)
        node.destroy_node()
        rclpy.try_shutdown()
    return published


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``replay`` (``ros2 run unicycle_bringup replay <bag> ...``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args: list[str] = []
    if '--ros-args' in argv:
        k = argv.index('--ros-args')
        argv, ros_args = argv[:k], argv[k:]
    ap = argparse.ArgumentParser(prog='replay', description=__doc__.split('\n')[0])
    ap.add_argument('bag', type=Path, help='bag directory (or MCAP file)')
    ap.add_argument('--rate', default='1.0', help='factor of recorded time, or "max"')
    ap.add_argument('--start', type=float, default=0.0, help='offset [s] of the first message')
    ap.add_argument('--stop', type=float, default=None, help='offset [s] of the last message')
    ap.add_argument('--topics', nargs='+', default=[], help='topics to play (default: all)')
    ap.add_argument('--exclude', nargs='+', default=[], help='topics not to play')
    ap.add_argument('--remap', action='append', default=[], metavar='FROM:=TO')
    ap.add_argument('--namespace', default=T.NAMESPACE,
                    help='namespace of relative topic names (default /unicycle)')
    ap.add_argument('--clock', action='store_true',
                    help='publish /clock from the recorded stamps')
    ap.add_argument('--loop', action='store_true')
    ap.add_argument('--paused', action='store_true', help='start paused (step with ~/step)')
    ap.add_argument('--delay', type=float, default=0.0, help='wait [s] before playing')
    ap.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                    help='wait up to S seconds for a subscriber on every topic')
    ap.add_argument('--no-keys', action='store_true', help='ignore the terminal keys')
    args = ap.parse_args(argv)
    try:
        rate = math.inf if args.rate == 'max' else float(args.rate)
        ns = args.namespace
        opts = ReplayOptions(
            rate=rate, start=args.start, stop=args.stop,
            topics=frozenset(_resolve(t, ns) for t in args.topics),
            exclude=frozenset(_resolve(t, ns) for t in args.exclude),
            remap=_parse_remap(args.remap, ns), clock=args.clock, loop=args.loop,
            paused=args.paused)
        bag = read_raw(args.bag)
    except (ValueError, BagReadError) as err:
        print(f'replay: {err}', file=sys.stderr)
        return 2
    for problem in bag.problems:
        print(f'replay: warning: {problem}; playing what was read', file=sys.stderr)
    unknown = sorted((opts.topics | set(opts.remap)) - set(bag.topics))
    if unknown:
        print(f'replay: not in the bag: {", ".join(unknown)} (topics: '
              f'{", ".join(sorted(bag.topics))})', file=sys.stderr)
        return 2
    n = play(bag, opts, delay=args.delay, wait_for_subscribers=args.wait_for_subscribers,
             keys=not args.no_keys, args=ros_args)
    print(f'replay: {n} messages published')
    return 0


if __name__ == '__main__':
    sys.exit(main())
