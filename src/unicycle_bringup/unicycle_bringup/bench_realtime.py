"""Realtime pacing of the graph: a bench measurement, not a test.

Runs the whole graph in ``graph.mode: realtime`` (the plant steps on an 18.2 Hz wall-clock
timer) and reports how well the wall clock was held: the real-time factor (simulated time /
wall time, 1 when paced exactly), the period jitter and the missed periods, as the plant
measured them.  These numbers depend on the machine and its load, so no test asserts them
(the realtime graph test checks only what does not: the run completes, the watchdog acts);
the bench prints them beside its lockstep figures.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ['RealtimePacing', 'bench_realtime', 'pacing_from_run', 'format_pacing']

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
    """

    real_time_factor: float
    jitter_p99_ms: float
    jitter_max_ms: float
    missed_periods: int
    steps: int | None = None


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
                              int(j.get('missed_periods', -1)))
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
                   timeout: float = 120.0) -> RealtimePacing:
    """One realtime graph run of ``scenario`` cut to ``duration``, and how it held 18.2 Hz.

    :param files: params files given to every node (``run_cli.default_params_files()``)
    :param scenario: a :class:`unicycle_scenario.spec.Scenario`
    :param workdir: the run directory (created)
    :param duration: simulated (= wall) seconds to run [s]
    :param env: extra environment of the processes (e.g. ``ROS_DOMAIN_ID``)
    :param record: run the recorder too (and count the truth messages of the bag)
    :param timeout: wall-clock limit of the whole run [s]
    :raises RuntimeError: when the run fails
    """
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.run_params import graph_node_params

    from .graph_runner import run_graph

    scenario = dataclasses.replace(scenario, duration=duration)
    graph = build_graph(record=record)      # the recorder's endpoints only when it runs
    params = graph_node_params(scenario, workdir, mode='realtime', record=record, graph=graph,
                               files=files)
    result = run_graph(files, workdir, params, env=env, timeout=timeout, graph=graph)
    if result.plant_exit != 0:
        raise RuntimeError(f'realtime run failed (plant exit {result.plant_exit}; '
                           f'{result.message}); see {workdir}/logs')
    pacing = pacing_from_run(workdir)
    if record and result.bag_dir is not None:
        from unicycle_analysis.bag_reader import read_bag
        from unicycle_scenario.topics import TRUTH, resolve
        truth = read_bag(result.bag_dir, topics=[resolve(TRUTH)]).messages.get(
            resolve(TRUTH), [])
        pacing = dataclasses.replace(pacing, steps=len(truth))
    return pacing


def format_pacing(pacing: RealtimePacing) -> list[str]:
    """Markdown lines for the bench report."""
    lines = ['## Realtime mode (18.2 Hz wall-clock timer, every node a process)', '',
             f'real-time factor **{pacing.real_time_factor:.2f}×** (1.00 is exact pacing); '
             f'period jitter p99 {pacing.jitter_p99_ms:.2f} ms, max '
             f'{pacing.jitter_max_ms:.2f} ms; missed periods {pacing.missed_periods}']
    if pacing.steps is not None:
        lines[-1] += f'; {pacing.steps} truth messages recorded'
    return lines + ['']
