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
:func:`unicycle_bag.bag_reader.read_raw`; a warning says so).  Foreign bags play too:
only the message types must be importable here (others are skipped with a warning).
Exit status: 0 done, 2 the bag cannot be read (no bag, not an MCAP file, no message) or
the options are bad.
"""

from __future__ import annotations

import argparse
import math
import os
import select
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from unicycle_model.config import ConfigError
from unicycle_scenario import topics as T

from .bag_reader import BagReadError, RawBag, read_raw
from .replay_schedule import (
    PlaybackControl,
    ReplayOptions,
    _parse_remap,
    _resolve,
    merged_qos,
    schedule,
)

__all__ = ['play', 'main']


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
