"""``make bench``: the messaging ceiling and the node glue, attempt by attempt.

Two measurements, each A/B in the same bench run, interleaved (A, B, A, B ...) so that a
changing load on a shared machine hits every variant alike:

* :func:`graph_attempts` -- the lockstep graph (null and full, recorder on): real-time
  factor and CPU time per simulated step of every process (user + system from ``/proc``),
  the median of the repeats.  The measures of the node glue and the plant (serialized
  sensor reads, preallocated messages, the node clock from the step stamps, one executor
  call per turn, sensors before truth, the compiled plant) have no switch: what each bought
  is in the measurement history (docs/history.md);
* :func:`round_trip_variants` -- what rclpy itself allows: the round trip between two
  processes (publish → echo → publish back → callback) with the EventsExecutor, the
  SingleThreadedExecutor, a hand-written loop on rclpy's wait-set API, keep-last depth
  1 / 100 and keep-all, and a reentrant callback group: median latency and CPU time per
  round trip of both processes.  An option that does not beat the EventsExecutor here
  cannot speed up the graph, whose step is three such hops.

The load average is printed with each block (wall-clock figures on a loaded machine are
noisy; CPU per step is the steadier figure).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from unicycle_bringup.graph_runner import process_cpu_time

__all__ = ['GRAPH_ATTEMPTS', 'RT_VARIANTS', 'AttemptResult', 'graph_attempts',
           'round_trip_variants', 'format_attempts', 'format_round_trips', 'load_average']

#: graph attempts: label, extra environment (``NAME=value,...``; '' none), whether kept
GRAPH_ATTEMPTS: tuple[tuple[str, str, bool], ...] = (
    ('the graph as shipped', '', True),
)


def load_average() -> str:
    """``1, 5, 15 min`` load average text (``?`` where unknown)."""
    try:
        a, b, c = os.getloadavg()
    except OSError:
        return '?'
    return f'{a:.2f}, {b:.2f}, {c:.2f} (1, 5, 15 min; {os.cpu_count()} cores)'


@dataclass
class AttemptResult:
    """Median real-time factors and summed CPU per step [ms] of one attempt."""

    label: str
    off: str
    kept: bool
    null_rtf: list[float] = field(default_factory=list)
    full_rtf: list[float] = field(default_factory=list)
    null_cpu: list[dict[str, float]] = field(default_factory=list)
    full_cpu: list[dict[str, float]] = field(default_factory=list)

    @staticmethod
    def _median_cpu(runs: list[dict[str, float]]) -> dict[str, float]:
        names = sorted({n for r in runs for n in r})
        return {n: statistics.median(r.get(n, 0.0) for r in runs) for n in names}

    def row(self) -> dict[str, object]:
        return {'attempt': self.label, 'environment': self.off, 'kept': self.kept,
                'null_rtf': statistics.median(self.null_rtf),
                'full_rtf': statistics.median(self.full_rtf),
                'null_rtf_runs': self.null_rtf, 'full_rtf_runs': self.full_rtf,
                'null_cpu_ms_per_step': self._median_cpu(self.null_cpu),
                'full_cpu_ms_per_step': self._median_cpu(self.full_cpu)}


def graph_attempts(run: Callable[[str, bool, Mapping[str, str]], tuple[float, dict[str, float]]],
                   repeat: int, attempts: Sequence[tuple[str, str, bool]] = GRAPH_ATTEMPTS
                   ) -> list[AttemptResult]:
    """Each attempt on the null and the full graph, ``repeat`` times, interleaved.

    :param run: ``run(label, null, env) -> (real-time factor, cpu ms per step by process)``
        -- one lockstep graph run with the recorder (``bench.bench_graph``)
    """
    results = [AttemptResult(label, off, kept) for label, off, kept in attempts]
    for i in range(repeat):
        order = results if i % 2 == 0 else results[::-1]
        for res in order:
            for null in (True, False):
                env = dict(kv.split('=', 1) for kv in res.off.split(',') if kv)
                rtf, cpu = run(f'attempt {results.index(res)} {"null" if null else "full"} {i}',
                               null, env)
                (res.null_rtf if null else res.full_rtf).append(rtf)
                (res.null_cpu if null else res.full_cpu).append(cpu)
        print(f'[bench] ceiling attempts, repeat {i + 1}/{repeat}: '
              + '; '.join(f'{r.null_rtf[-1]:.1f}/{r.full_rtf[-1]:.1f}' for r in results),
              flush=True)
    return results


def format_attempts(results: list[AttemptResult], load: str) -> list[str]:
    """The Markdown table of :func:`graph_attempts`."""
    rows = [r.row() for r in results]
    procs = sorted({n for r in rows for n in r['full_cpu_ms_per_step']})  # type: ignore[attr-defined]
    lines = ['## Node glue and messaging ceiling, attempt by attempt', '',
             f'Lockstep graph with recorder, the same scenario for null and full; median of '
             f'{len(results[0].null_rtf)} interleaved runs; load average {load}.', '',
             '| attempt | null RTF | full RTF | full/null | null CPU/step [ms] | '
             'full CPU/step [ms] | kept |', '|---|---:|---:|---:|---:|---:|:---:|']
    for r in rows:
        nc, fc = r['null_cpu_ms_per_step'], r['full_cpu_ms_per_step']
        lines.append(f'| {r["attempt"]} | {r["null_rtf"]:.2f}× | {r["full_rtf"]:.2f}× | '
                     f'{100 * r["full_rtf"] / r["null_rtf"]:.0f} % | '  # type: ignore[operator]
                     f'{sum(nc.values()):.2f} | {sum(fc.values()):.2f} | '  # type: ignore[attr-defined]
                     f'{"yes" if r["kept"] else "–"} |')
    lines += ['', 'CPU per simulated step [ms] by process, full graph (first and last attempt):',
              '', '| process | ' + ' | '.join(['before', 'all on']) + ' |', '|---|---:|---:|']
    first, last = rows[0]['full_cpu_ms_per_step'], rows[-1]['full_cpu_ms_per_step']
    for p in procs:
        lines.append(f'| {p} | {first.get(p, 0.0):.3f} | {last.get(p, 0.0):.3f} |')  # type: ignore[attr-defined]
    return lines + ['']


# --------------------------------------------------------------- rclpy round trips
#: round-trip variants: label, spin (events|single|waitset), depth (0: keep-all), group
RT_VARIANTS: tuple[tuple[str, str, int, str], ...] = (
    ('EventsExecutor, keep-last 100 (the graph today)', 'events', 100, 'default'),
    ('SingleThreadedExecutor, keep-last 100', 'single', 100, 'default'),
    ('rclpy wait-set API, hand-written loop, keep-last 100', 'waitset', 100, 'default'),
    ('EventsExecutor, all events of a turn in one call (spin_until_future_complete)',
     'events_future', 100, 'default'),
    ('EventsExecutor, keep-last 1', 'events', 1, 'default'),
    ('EventsExecutor, keep-all', 'events', 0, 'default'),
    ('EventsExecutor, reentrant callback group', 'events', 100, 'reentrant'),
)

_RT_SCRIPT = r'''
import json, sys, time
import rclpy
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header

role, spin, group = sys.argv[1], sys.argv[2], sys.argv[4]
depth, n = int(sys.argv[3]), int(sys.argv[5])
rclpy.init()
node = rclpy.create_node('bench_rt_' + role)
qos = (QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE) if depth else
       QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE))
cbg = ReentrantCallbackGroup() if group == 'reentrant' else None
from rclpy.task import Future
inbox = []
box = [Future()]
def got_pong(m):
    inbox.append(time.perf_counter())
    box[0].set_result(True)
pub = node.create_publisher(Header, 'pong' if role == 'echo' else 'ping', qos)
on_msg = pub.publish if role == 'echo' else got_pong
sub = node.create_subscription(Header, 'ping' if role == 'echo' else 'pong', on_msg, qos,
                               callback_group=cbg)
if spin == 'waitset':
    ws = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, node.context.handle)
    handle, cls = sub.handle, sub.msg_type
    def spin_once(timeout_sec):
        ws.clear_entities()
        ws.add_subscription(handle)
        ws.wait(int(timeout_sec * 1e9))
        if ws.get_ready_entities('subscription'):
            with handle:
                got = handle.take_message(cls, False)
            if got is not None:
                on_msg(got[0])
else:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor
    ex = SingleThreadedExecutor() if spin == 'single' else EventsExecutor()
    ex.add_node(node)
    spin_once = ex.spin_once
    if spin == 'events_future':
        def spin_once(timeout_sec):
            ex.spin_until_future_complete(box[0], timeout_sec=timeout_sec)
if role == 'echo':
    try:
        while True:
            spin_once(0.5)
    except BaseException:      # SIGTERM: rclpy's handler shuts the context down
        raise SystemExit(0)
try:
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() == 0 or node.count_publishers('pong') == 0:
        if time.monotonic() > deadline:
            raise SystemExit('no echo')
        spin_once(0.05)
    samples = []
    cpu0 = None
    for i in range(n + 50):
        if i == 50:
            cpu0 = time.process_time(); print('START', flush=True)
            sys.stdin.readline()
        inbox.clear()
        box[0] = Future()
        t0 = time.perf_counter()
        pub.publish(Header(frame_id=str(i)))
        until = time.monotonic() + 5.0
        while not inbox:
            spin_once(0.5)
            if time.monotonic() > until:
                raise SystemExit(f'no reply to {i}')
        if i >= 50:
            samples.append(inbox[0] - t0)
    cpu = time.process_time() - cpu0
    print('RESULT ' + json.dumps({'samples': samples, 'cpu': cpu}), flush=True)
finally:
    rclpy.try_shutdown()
'''


def _one_round_trip(spin: str, depth: int, group: str, n: int, env: Mapping[str, str]
                    ) -> tuple[list[float], float]:
    """Round-trip samples [s] and CPU time per round trip [s] of both processes."""
    from unicycle_scenario.locate import dds_environment

    penv = {**os.environ, **env}
    penv.update(dds_environment(penv.get('UNICYCLE_DDS_PROFILE')))   # as the graph's nodes
    args = [spin, str(depth), group, str(n)]
    echo = subprocess.Popen([sys.executable, '-c', _RT_SCRIPT, 'echo', *args], env=penv,
                            stdout=subprocess.DEVNULL)
    ping = subprocess.Popen([sys.executable, '-c', _RT_SCRIPT, 'ping', *args], env=penv,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert ping.stdout is not None and ping.stdin is not None
        line = ping.stdout.readline()
        if not line.startswith('START'):
            raise RuntimeError(f'round trip ({spin}): the pinger did not start: {line!r}')
        echo_cpu0 = process_cpu_time(echo.pid) or 0.0
        ping.stdin.write('\n')
        ping.stdin.flush()
        out = ping.stdout.readline()
        echo_cpu = (process_cpu_time(echo.pid) or 0.0) - echo_cpu0
        if not out.startswith('RESULT '):
            raise RuntimeError(f'round trip ({spin}): no result: {out!r}')
        res = json.loads(out[len('RESULT '):])
        return res['samples'], (res['cpu'] + echo_cpu) / len(res['samples'])
    finally:
        for p in (ping, echo):
            p.terminate()
        for p in (ping, echo):
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def round_trip_variants(n: int, repeat: int, env: Mapping[str, str],
                        variants: Sequence[tuple[str, str, int, str]] = RT_VARIANTS
                        ) -> list[dict[str, object]]:
    """Every variant ``repeat`` times, interleaved; median latency, p99, CPU per trip."""
    samples: dict[str, list[float]] = {v[0]: [] for v in variants}
    cpu: dict[str, list[float]] = {v[0]: [] for v in variants}
    for i in range(repeat):
        for label, spin, depth, group in (variants if i % 2 == 0 else variants[::-1]):
            s, c = _one_round_trip(spin, depth, group, n, env)
            samples[label] += s
            cpu[label].append(c)
    out = []
    for label, *_ in variants:
        s = sorted(samples[label])
        out.append({'variant': label, 'median_ms': 1e3 * statistics.median(s),
                    'p99_ms': 1e3 * s[min(len(s) - 1, int(0.99 * len(s)))],
                    'cpu_ms_per_trip': 1e3 * statistics.median(cpu[label])})
    return out


def format_round_trips(rows: list[dict[str, object]], n: int, repeat: int,
                       load: str) -> list[str]:
    """The Markdown table of :func:`round_trip_variants`."""
    base = rows[0]
    lines = ['## What rclpy allows: the round trip per spin / QoS / callback group', '',
             f'publish → echo process → publish back → callback, both processes alike; '
             f'{n} trips × {repeat} interleaved runs per variant; CPU = both processes per '
             f'trip; load average {load}.', '',
             '| variant | median [ms] | p99 [ms] | CPU per trip [ms] | vs EventsExecutor |',
             '|---|---:|---:|---:|---:|']
    for r in rows:
        lines.append(f'| {r["variant"]} | {r["median_ms"]:.3f} | {r["p99_ms"]:.3f} | '
                     f'{r["cpu_ms_per_trip"]:.3f} | '
                     f'{100 * r["median_ms"] / base["median_ms"]:.0f} % |')  # type: ignore[operator]
    return lines + ['']


def write_json(path: Path, obj: object) -> None:
    path.write_text(json.dumps(obj, indent=2), encoding='utf-8')


if __name__ == '__main__':       # the round-trip table alone
    env = {'ROS_DOMAIN_ID': os.environ.get('UNICYCLE_BENCH_DOMAIN', '42'),
           'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    rows = round_trip_variants(int(sys.argv[1]) if len(sys.argv) > 1 else 1000, 2, env)
    print('\n'.join(format_round_trips(rows, int(sys.argv[1]) if len(sys.argv) > 1 else 1000,
                                       2, load_average())))
