"""Realtime pacing of the graph: a bench measurement, not a test.

Runs the whole graph in ``graph.mode: realtime`` (the plant steps on an 18.2 Hz absolute
deadline loop, :mod:`unicycle_lockstep.deadline`) and reports how well the wall clock was held:
the real-time factor (simulated time / wall time, 1 when paced exactly), the period error
``|tick period - T|`` (p50/p99/max), the lateness of each tick after its deadline, the
periods longer than 1.5 T and the deadlines skipped, as the plant measured them, with the
machine's load average over the run.  These numbers depend on the machine and its load,
so no test asserts them (the realtime graph test checks only what does not: the run
completes, the watchdog acts); the bench prints them beside its lockstep figures.

``make bench-realtime [REALTIME_S=600]`` runs only this row:
``python -m unicycle_bench.bench_realtime --out bench/results [--realtime-s S] [--quick]
[--rt-priority N] [--cpu-affinity CPUS]`` (the last two: the plant's ``graph.rt_priority``
and ``graph.cpu_affinity``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import re
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ['REALTIME_QUICK_S', 'REALTIME_S', 'RealtimePacing', 'bench_realtime', 'format_pacing',
           'main', 'pacing_from_run']

#: length of the bench's realtime row [s wall] (10 minutes) and of ``--quick``'s
REALTIME_S = 600.0
REALTIME_QUICK_S = 6.0

_RTF_RE = re.compile(r'real-time factor ([0-9.]+|nan)')
_JITTER_RE = re.compile(r'period jitter p99 ([0-9.]+) ms, max ([0-9.]+) ms, '
                        r'missed periods (\d+)')


@dataclass(frozen=True)
class RealtimePacing:
    """How one realtime run held its wall-clock rate, as the plant measured it.

    :param real_time_factor: simulated time / wall time [1]; 1.0 is exact pacing
    :param jitter_p99_ms: 99th percentile of ``|tick period - nominal period|`` [ms]
    :param jitter_max_ms: largest such deviation [ms]
    :param missed_periods: tick periods longer than 1.5 nominal periods [1]
    :param steps: truth messages in the bag (``None`` when the run was not recorded) [1]
    :param jitter_p50_ms: median of ``|tick period - nominal period|`` [ms]
    :param late_p50_ms: median lateness of a tick after its deadline [ms]
    :param late_p99_ms: 99th percentile of that lateness [ms]
    :param late_max_ms: largest lateness [ms]
    :param missed_deadlines: deadlines skipped (a tick a whole period late or more) [1]
    :param duration: wall-clock length asked for [s]
    :param load: the machine's 1-minute load average at the start and at the end [1]
    :param rt_priority: the plant's ``graph.rt_priority`` (0: normal scheduler)
    :param cpu_affinity: the plant's ``graph.cpu_affinity`` ('' : every CPU)
    :param gc_mean_ms: mean time of the plant's garbage collections in the slack after a
        tick [ms] (:class:`unicycle_lockstep.rt_settings.SlackCollector`)
    :param gc_max_ms: the longest of them [ms]
    """

    real_time_factor: float
    jitter_p99_ms: float
    jitter_max_ms: float
    missed_periods: int
    steps: int | None = None
    jitter_p50_ms: float = math.nan
    late_p50_ms: float = math.nan
    late_p99_ms: float = math.nan
    late_max_ms: float = math.nan
    missed_deadlines: int = -1
    duration: float = math.nan
    load: tuple[float, float] = (math.nan, math.nan)
    rt_priority: int = 0
    cpu_affinity: str = ''
    gc_mean_ms: float = math.nan
    gc_max_ms: float = math.nan


def pacing_from_run(run_dir: Path) -> RealtimePacing:
    """The pacing of a finished realtime run in ``run_dir``.

    Reads the run report (``run_report.yaml``, :mod:`unicycle_scenario.report`) when the
    time master wrote one, else the plant's log line.

    :raises RuntimeError: when neither holds the realtime figures
    """
    try:
        from unicycle_scenario.report import read_run_report
        report = read_run_report(run_dir)
    except (ImportError, ValueError):
        report = None
    if report is not None and report.jitter:
        j = report.jitter
        return RealtimePacing(report.real_time_factor, float(j.get('p99_ms', math.nan)),
                              float(j.get('max_ms', math.nan)),
                              int(j.get('missed_periods', -1)),
                              jitter_p50_ms=float(j.get('p50_ms', math.nan)),
                              late_p50_ms=float(j.get('late_p50_ms', math.nan)),
                              late_p99_ms=float(j.get('late_p99_ms', math.nan)),
                              late_max_ms=float(j.get('late_max_ms', math.nan)),
                              missed_deadlines=int(j.get('missed_deadlines', -1)),
                              gc_mean_ms=float(j.get('gc_mean_ms', math.nan)),
                              gc_max_ms=float(j.get('gc_max_ms', math.nan)))
    log_path = run_dir / 'logs' / 'plant.log'
    log = log_path.read_text(errors='replace') if log_path.is_file() else ''
    rtf, jitter = _RTF_RE.findall(log), _JITTER_RE.findall(log)
    if not rtf or not jitter:
        raise RuntimeError(f'{run_dir}: no realtime figures in the run report or in '
                           f'{log_path}')
    p99, worst, missed = jitter[-1]
    return RealtimePacing(float(rtf[-1]), float(p99), float(worst), int(missed))


def bench_realtime(files: Sequence[Path], scenario, workdir: Path, *, duration: float = 6.0,
                   env: Mapping[str, str] | None = None, record: bool = True,
                   timeout: float | None = None, rt_priority: int = 0,
                   cpu_affinity: str = '') -> RealtimePacing:
    """One realtime graph run of ``scenario`` cut to ``duration``, and how it held 18.2 Hz.

    :param files: params files given to every node (``locate.default_params_files()``)
    :param scenario: a :class:`unicycle_scenario.spec.Scenario`
    :param workdir: the run directory (created)
    :param duration: simulated (= wall) seconds to run [s]
    :param env: extra environment of the processes (e.g. ``ROS_DOMAIN_ID``)
    :param record: run the recorder too (and count the truth messages of the bag)
    :param timeout: wall-clock limit of the whole run [s] (``None``: ``duration`` + 120 s)
    :param rt_priority: the plant's ``graph.rt_priority`` (SCHED_FIFO; 0: off)
    :param cpu_affinity: the plant's ``graph.cpu_affinity`` ('' : off)
    :raises RuntimeError: when the run fails
    """
    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.run_params import graph_node_params

    scenario = dataclasses.replace(scenario, duration=duration)
    graph = build_graph(record=record)      # the recorder's endpoints only when it runs
    params = graph_node_params(scenario, workdir, mode='realtime', record=record, graph=graph,
                               files=files)
    if rt_priority or cpu_affinity:
        params[graph.time_source.name]['graph'] = {'rt_priority': int(rt_priority),
                                                   'cpu_affinity': str(cpu_affinity)}
    load0 = os.getloadavg()[0]
    result = run_graph(files, workdir, params, env=env,
                       timeout=duration + 120.0 if timeout is None else timeout, graph=graph)
    if result.plant_exit != 0:
        raise RuntimeError(f'realtime run failed (plant exit {result.plant_exit}; '
                           f'{result.message}); see {workdir}/logs')
    pacing = dataclasses.replace(pacing_from_run(workdir), duration=duration,
                                 load=(load0, os.getloadavg()[0]), rt_priority=rt_priority,
                                 cpu_affinity=cpu_affinity)
    if record and result.bag_dir is not None:
        from unicycle_bag.bag_reader import read_bag
        from unicycle_scenario.topics import TRUTH, resolve
        truth = read_bag(result.bag_dir, topics=[resolve(TRUTH)]).messages.get(
            resolve(TRUTH), [])
        pacing = dataclasses.replace(pacing, steps=len(truth))
    return pacing


def format_pacing(pacing: RealtimePacing) -> list[str]:
    """Markdown lines for the bench report."""
    rt = (f'SCHED_FIFO {pacing.rt_priority}' if pacing.rt_priority else 'normal scheduler') \
        + (f', CPUs {pacing.cpu_affinity}' if pacing.cpu_affinity else '')
    lines = [f'## Realtime mode (18.2 Hz absolute-deadline loop, every node a process, '
             f'{pacing.duration:g} s)', '',
             f'plant: {rt}; load average {pacing.load[0]:.2f} at the start, '
             f'{pacing.load[1]:.2f} at the end ({os.cpu_count()} cores)', '',
             '| figure | p50 [ms] | p99 [ms] | max [ms] |', '|---|---:|---:|---:|',
             f'| period error \\|period − T\\| | {pacing.jitter_p50_ms:.3f} | '
             f'{pacing.jitter_p99_ms:.3f} | {pacing.jitter_max_ms:.3f} |',
             f'| lateness after the deadline | {pacing.late_p50_ms:.3f} | '
             f'{pacing.late_p99_ms:.3f} | {pacing.late_max_ms:.3f} |',
             f'| garbage collection in the slack (mean, –, max) | {pacing.gc_mean_ms:.3f} | '
             f'– | {pacing.gc_max_ms:.3f} |', '',
             f'real-time factor **{pacing.real_time_factor:.4f}×** (1 is exact pacing); '
             f'missed periods (> 1.5 T) **{pacing.missed_periods}**, deadlines skipped '
             f'**{pacing.missed_deadlines}**']
    if pacing.steps is not None:
        lines[-1] += f'; {pacing.steps} truth messages recorded'
    return lines + ['']


def main(argv: list[str] | None = None) -> int:
    """``make bench-realtime``: only the realtime row (``bench_realtime.md`` / ``.json``)."""
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.spec import resolve_scenario

    ap = argparse.ArgumentParser(description='the realtime row of make bench alone')
    ap.add_argument('--out', default='bench/results', type=Path)
    ap.add_argument('--scenario', default='default')
    ap.add_argument('--realtime-s', type=float, default=None,
                    help=f'wall-clock length [s] (default {REALTIME_S:g}; --quick '
                         f'{REALTIME_QUICK_S:g})')
    ap.add_argument('--quick', action='store_true', help='a short run')
    ap.add_argument('--rt-priority', type=int, default=0,
                    help="the plant's graph.rt_priority (SCHED_FIFO 1-99; 0: off)")
    ap.add_argument('--cpu-affinity', default='', help="the plant's graph.cpu_affinity")
    ap.add_argument('--no-record', action='store_true', help='without the recorder')
    args = ap.parse_args(argv)
    seconds = args.realtime_s if args.realtime_s is not None else \
        (REALTIME_QUICK_S if args.quick else REALTIME_S)
    domain = os.environ.get('UNICYCLE_BENCH_DOMAIN', '42')
    env = {'ROS_DOMAIN_ID': domain, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix='unicycle-bench-rt-') as tmp:
        pacing = bench_realtime(default_params_files(), resolve_scenario(args.scenario),
                                Path(tmp) / 'realtime', duration=seconds, env=env,
                                record=not args.no_record, rt_priority=args.rt_priority,
                                cpu_affinity=args.cpu_affinity)
    text = '\n'.join([f'# make bench-realtime — {time.strftime("%Y-%m-%d %H:%M:%S")} — '
                      f'{os.uname().nodename}', '', *format_pacing(pacing)])
    (args.out / 'bench_realtime.md').write_text(text + '\n', encoding='utf-8')
    (args.out / 'bench_realtime.json').write_text(
        json.dumps(dataclasses.asdict(pacing), indent=2), encoding='utf-8')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
