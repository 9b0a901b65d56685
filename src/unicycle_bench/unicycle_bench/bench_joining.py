"""Realtime with tools joining: new DDS participants come and go beside a realtime run.

What a user does while the robot runs -- ``ros2 topic echo``, ``ros2 topic pub``, ``ros2
node list`` -- starts and stops DDS participants, each discovered by every node of the
graph.  This row runs the realtime graph (as :mod:`unicycle_bench.bench_realtime`) while
a *joiner* -- a plain rclpy process, no ``ros2`` CLI: a node with a ``joy`` publisher
(the ``ros2 topic pub`` default QoS) and a ``truth`` subscription -- starts every
``--every`` seconds, waits until its publisher is matched by the graph's readers,
publishes ``--joy`` operator messages at 20 Hz and exits.  Its Joy messages carry no axes,
so the commander refuses and counts each one (``commander/status.refused_joy``): what the
commander received, read back from the bag, against what the joiners published.

Reported: torque commands the plant refused as stale (its log), operator messages lost
(published by the joiners and not counted by the commander; those the recorder did not
record beside it), the period error p99 and the missed periods (the plant's run report),
with the machine's load; optionally under ``graph.rt_priority`` and with a busy loop
(one process spinning on a CPU) beside the graph.

``python -m unicycle_bench.bench_joining [--seconds S] [--every S] [--rt-priority N]
[--rt-nodes all|plant] [--busy] [--out bench/results]`` (``bench_joining.md`` /
``.json``); ``make bench`` runs it twice (every node under SCHED_FIFO, then the normal
scheduler, a busy loop beside both).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ['JOINING_RT_PRIORITY', 'JoiningResult', 'bench_joining', 'count_stale_refusals',
           'format_joining', 'main']

#: joiners' Joy messages: how many each publishes, at what rate [Hz]
JOY_PER_JOINER = 20
JOY_RATE = 20.0
#: a joiner waits this long at most for the graph's readers to match its publisher [s]
MATCH_TIMEOUT = 10.0
#: no joiner starts this close to the end of the run [s] (its messages would find no graph)
JOINER_MARGIN = 8.0
#: ``graph.rt_priority`` of the row's real-time variant (SCHED_FIFO; every node)
JOINING_RT_PRIORITY = 50

_STALE_RE = re.compile(r'refused: \d+ periods old')
_BURST_RE = re.compile(r'\((\d+) refused since the last report')


@dataclass(frozen=True)
class JoiningResult:
    """One realtime run with joiners.

    :param duration: wall-clock length [s]
    :param every: a joiner started this often [s]
    :param joiners: joiners that ran
    :param joy_published: Joy messages the joiners published [1]
    :param joy_counted: of them, counted by the commander [1]
    :param joy_recorded: of them, recorded in the bag [1]
    :param stale_refused: torque commands refused as stale by the plant [1]
    :param jitter_p99_ms: period error p99 [ms]
    :param jitter_max_ms: largest period error [ms]
    :param missed_periods: periods longer than 1.5 T [1]
    :param rt_priority: ``graph.rt_priority`` (0: normal scheduler)
    :param rt_nodes: who got it: ``plant`` (the time source) or ``all`` (every node)
    :param busy: a busy loop ran beside the graph
    :param load: 1-minute load average at the start and at the end [1]
    """

    duration: float
    every: float
    joiners: int
    joy_published: int
    joy_counted: int
    joy_recorded: int
    stale_refused: int
    jitter_p99_ms: float
    jitter_max_ms: float
    missed_periods: int
    rt_priority: int
    busy: bool
    load: tuple[float, float]
    rt_nodes: str = 'all'

    @property
    def joy_lost(self) -> int:
        """Operator messages the commander did not count."""
        return self.joy_published - self.joy_counted


def count_stale_refusals(log: str) -> int:
    """Stale refusals in a plant log: each reported line counts itself, or the burst it
    reports (``(N refused since the last report, ...)``)."""
    total = 0
    for line in log.splitlines():
        if _STALE_RE.search(line):
            burst = _BURST_RE.search(line)
            total += int(burst.group(1)) if burst else 1
    return total


def _joiner(count: int, rate: float) -> int:
    """A joiner's life (its own process): node, publisher and subscription, wait for the
    graph's readers to match, ``count`` Joy messages, exit.  Prints how many it sent."""
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import Joy

    from unicycle_msgs.msg import PlantTruth
    from unicycle_scenario.topics import JOY, TRUTH, resolve

    rclpy.init()
    try:
        node = Node(f'bench_joiner_{os.getpid()}')
        pub = node.create_publisher(Joy, resolve(JOY), 10)        # ros2 topic pub's QoS
        node.create_subscription(PlantTruth, resolve(TRUTH), lambda _m: None, 10)
        t0 = time.monotonic()
        while pub.get_subscription_count() < 2 and time.monotonic() < t0 + MATCH_TIMEOUT:
            rclpy.spin_once(node, timeout_sec=0.01)     # commander and recorder
        matched = time.monotonic() - t0
        sent = 0
        for _ in range(count):
            msg = Joy()             # no axes: the commander refuses and counts it
            msg.header.stamp = node.get_clock().now().to_msg()
            pub.publish(msg)
            sent += 1
            rclpy.spin_once(node, timeout_sec=1.0 / rate)
        pub.wait_for_all_acked(rclpy.duration.Duration(seconds=2.0))
        print(f'sent {sent}; matched {pub.get_subscription_count()} readers after '
              f'{matched:.3f} s', flush=True)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return 0


def _joiners(env: dict[str, str], every: float, last: float, stop: threading.Event,
             started: threading.Event, sent: list[int], log=None) -> None:
    """A joiner every ``every`` s from the start of stepping, the last one no later than
    ``last`` s after it (it must be done before the graph stops)."""
    while not started.wait(0.1):
        if stop.is_set():
            return
    t0 = time.monotonic()
    while not stop.wait(every) and time.monotonic() - t0 <= last:
        out = subprocess.run([sys.executable, '-m', 'unicycle_bench.bench_joining', '--joiner'],
                             env=env, capture_output=True, text=True, check=False)
        m = re.search(r'sent (\d+)', out.stdout)
        sent.append(int(m.group(1)) if m else 0)
        if log is not None:
            log.write(f'{time.monotonic() - t0:8.3f} {out.stdout.strip()} {out.stderr[-300:]}\n')
            log.flush()


def bench_joining(workdir: Path, *, duration: float = 60.0, every: float = 10.0,
                  rt_priority: int = 0, rt_nodes: str = 'plant', busy: bool = False,
                  env: dict[str, str] | None = None) -> JoiningResult:
    """One realtime run of the default scenario cut to ``duration`` with joiners.

    :param rt_priority: ``graph.rt_priority`` (SCHED_FIFO; 0: the normal scheduler)
    :param rt_nodes: ``plant``: the time source alone gets it; ``all``: every node
    :raises RuntimeError: when the run fails
    """
    from unicycle_bag.bag_reader import read_bag
    from unicycle_bench.bench_realtime import pacing_from_run
    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.report import read_run_report
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_scenario.spec import resolve_scenario
    from unicycle_scenario.topics import COMMANDER_STATUS, JOY, resolve

    scenario = dataclasses.replace(resolve_scenario('default'), duration=duration)
    files = default_params_files()
    graph = build_graph(record=True)
    params = graph_node_params(scenario, workdir, mode='realtime', graph=graph, files=files)
    for spec in graph.start_order if rt_priority else ():
        if rt_nodes == 'all' or spec.name == graph.time_source.name:
            params.setdefault(spec.name, {}).setdefault('graph', {})['rt_priority'] = \
                int(rt_priority)
    penv = {**os.environ, **(env or {})}
    workdir.mkdir(parents=True, exist_ok=True)
    joiners_log = open(workdir / 'joiners.log', 'w')  # noqa: SIM115 - closed below
    stop, started = threading.Event(), threading.Event()
    sent: list[int] = []

    def on_started(_procs) -> None:
        def watch() -> None:
            while not stop.is_set():
                report = read_run_report(workdir) if (workdir / 'run_report.yaml').exists() \
                    else None
                if report is not None and report.status != 'starting':
                    started.set()
                    return
                time.sleep(0.1)
        threading.Thread(target=watch, daemon=True).start()

    thread = threading.Thread(target=_joiners, daemon=True,
                              args=(penv, every, duration - JOINER_MARGIN, stop, started, sent,
                                    joiners_log))
    spinner = subprocess.Popen([sys.executable, '-c', 'while True: pass']) if busy else None
    load0 = os.getloadavg()[0]
    thread.start()
    try:
        result = run_graph(files, workdir, params, env=env, timeout=duration + 120.0,
                           graph=graph, on_started=on_started)
    finally:
        stop.set()
        thread.join(30.0)
        joiners_log.close()
        if spinner is not None:
            spinner.kill()
            spinner.wait()
    if result.plant_exit != 0:
        raise RuntimeError(f'realtime run failed (plant exit {result.plant_exit}; '
                           f'{result.message}); see {workdir}/logs')
    pacing = pacing_from_run(workdir)
    bag = read_bag(workdir / 'bag', topics=[resolve(COMMANDER_STATUS), resolve(JOY)]).messages
    status = bag.get(resolve(COMMANDER_STATUS), [])
    counted = max((int(m.refused_joy) for _t, m in status), default=0) if status else 0
    log = (workdir / 'logs' / 'plant.log').read_text(errors='replace')
    return JoiningResult(duration=duration, every=every, joiners=len(sent),
                         joy_published=sum(sent), joy_counted=counted,
                         joy_recorded=len(bag.get(resolve(JOY), [])),
                         stale_refused=count_stale_refusals(log),
                         jitter_p99_ms=pacing.jitter_p99_ms, jitter_max_ms=pacing.jitter_max_ms,
                         missed_periods=pacing.missed_periods, rt_priority=rt_priority,
                         busy=busy, load=(load0, os.getloadavg()[0]), rt_nodes=rt_nodes)


def _scheduler(r: JoiningResult) -> str:
    if not r.rt_priority:
        return 'normal scheduler'
    return f'SCHED_FIFO {r.rt_priority}' + (', every node' if r.rt_nodes == 'all' else '')


def format_joining(results: list[JoiningResult]) -> list[str]:
    """Markdown lines of the row."""
    lines = ['## Realtime with tools joining (a new DDS participant every '
             f'{results[0].every:g} s)', '',
             'A joiner: a plain rclpy process (node, `joy` publisher, `truth` subscription) '
             'that waits until the graph matched its publisher, sends 20 Joy messages '
             'the commander refuses and counts, and exits.  Machine-dependent: no test '
             'asserts these.', '',
             '| plant | beside | s | joiners | stale refusals | Joy lost (commander) | '
             'Joy not recorded | p99 [ms] | max [ms] | missed periods | load |',
             '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|']
    for r in results:
        lines.append(
            f'| {_scheduler(r)} '
            f'| {"busy loop" if r.busy else "-"} | {r.duration:g} | {r.joiners} | '
            f'{r.stale_refused} | {r.joy_lost} of {r.joy_published} | '
            f'{r.joy_published - r.joy_recorded} | {r.jitter_p99_ms:.3f} | '
            f'{r.jitter_max_ms:.3f} | {r.missed_periods} | {r.load[0]:.2f} → {r.load[1]:.2f} |')
    return lines + ['']


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description='realtime with DDS participants joining')
    ap.add_argument('--joiner', action='store_true', help=argparse.SUPPRESS)
    ap.add_argument('--out', default='bench/results', type=Path)
    ap.add_argument('--seconds', type=float, default=600.0, help='wall-clock length [s]')
    ap.add_argument('--every', type=float, default=10.0, help='a joiner this often [s]')
    ap.add_argument('--rt-priority', type=int, default=0,
                    help='graph.rt_priority (SCHED_FIFO 1-99; 0: normal scheduler)')
    ap.add_argument('--rt-nodes', default='all', choices=('all', 'plant'),
                    help='the nodes that get it: every node, or the plant alone')
    ap.add_argument('--busy', action='store_true', help='a busy loop beside the graph')
    args = ap.parse_args(argv)
    if args.joiner:
        return _joiner(JOY_PER_JOINER, JOY_RATE)
    domain = os.environ.get('UNICYCLE_BENCH_DOMAIN', '42')
    env = {'ROS_DOMAIN_ID': domain, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix='unicycle-bench-join-') as tmp:
        result = bench_joining(Path(tmp) / 'run', duration=args.seconds, every=args.every,
                               rt_priority=args.rt_priority, rt_nodes=args.rt_nodes,
                               busy=args.busy, env=env)
    text = '\n'.join([f'# realtime with tools joining — {time.strftime("%Y-%m-%d %H:%M:%S")}',
                      '', *format_joining([result])])
    (args.out / 'bench_joining.md').write_text(text + '\n', encoding='utf-8')
    (args.out / 'bench_joining.json').write_text(json.dumps(
        {**dataclasses.asdict(result), 'joy_lost': result.joy_lost}, indent=2),
        encoding='utf-8')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
