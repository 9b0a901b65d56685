"""``make bench`` start-up block: from process start to the first step.

Every process of the graph appends its milestones to a trace file
(:func:`unicycle_lockstep.readiness.startup_trace`, ``$UNICYCLE_STARTUP_TRACE``, times of
``time.monotonic`` -- one clock for every process of the machine):

* ``spawn`` (the runner, just before ``Popen``), ``imported`` (the node's ``main`` runs:
  interpreter, the ROS wheels' re-exec and every import done), ``constructed`` (the node
  object built: parameters, cores, publishers, subscriptions), ``matched`` (the time
  master saw every one of the node's endpoints matched at the node's own end,
  :mod:`unicycle_lockstep.readiness`), ``first_clock`` (the node received step 0's ``/clock``:
  its first step), and the time master's ``step0``.

Two measurements, each the median of ``repeat`` runs:

* **alone**: each node's process started by itself on an otherwise quiet machine (the
  time master is absent, so nothing gets matched): spawn -> imported -> constructed, the
  node's own start-up cost;
* **graph**: the graph started as ``make run`` starts it (every process at once, recorder
  on, the scenario cut to 1 s): per node spawn -> imported -> constructed -> matched ->
  first step, and for the graph runner start -> step 0.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import statistics
import subprocess
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from unicycle_bringup.graph_runner import find_executable, run_graph
from unicycle_lockstep.readiness import STARTUP_TRACE_ENV
from unicycle_scenario.graph import DEFAULT_GRAPH, build_graph
from unicycle_scenario.locate import dds_environment, node_environment
from unicycle_scenario.run_params import graph_node_params, write_run_params
from unicycle_scenario.topics import NAMESPACE

__all__ = ['StartupResult', 'bench_startup', 'format_startup', 'read_trace']

#: milestones of a node, in order (``first_clock`` is the node's first step)
MILESTONES = ('imported', 'constructed', 'matched', 'first_clock')
#: simulated length of the graph runs of this block [s] (start-up is what is measured)
GRAPH_RUN_S = 1.0
#: a node alone that has not been constructed after this long fails the block [s wall]
ALONE_TIMEOUT = 60.0


@dataclass
class StartupResult:
    """Medians [s] of the start-up milestones, relative to each process's spawn.

    :param alone: ``node -> {'imported': s, 'constructed': s}`` (one process at a time)
    :param graph: ``node -> {milestone: s}`` (the whole graph started at once)
    :param graph_total: ``'runner -> step 0'`` and the other whole-graph spans [s]
    :param runs: how many runs each median is over
    :param load: ``os.getloadavg()`` before the block
    """

    alone: dict[str, dict[str, float]] = field(default_factory=dict)
    graph: dict[str, dict[str, float]] = field(default_factory=dict)
    graph_total: dict[str, float] = field(default_factory=dict)
    runs: int = 0
    load: tuple[float, float, float] = (0.0, 0.0, 0.0)


def read_trace(path: Path) -> list[tuple[int, str, float, str]]:
    """``(pid, event, time [s], node)`` of every line of a trace file."""
    out: list[tuple[int, str, float, str]] = []
    if not path.exists():
        return out
    for line in path.read_text(encoding='utf-8').splitlines():
        parts = line.split()
        if len(parts) >= 3:
            out.append((int(parts[0]), parts[1], float(parts[2]),
                        parts[3] if len(parts) > 3 else ''))
    return out


def _short(node: str) -> str:
    return node.rsplit('/', 1)[-1]


def _median(samples: Mapping[str, Mapping[str, list[float]]]) -> dict[str, dict[str, float]]:
    return {n: {k: statistics.median(v) for k, v in m.items() if v}
            for n, m in samples.items()}


def _alone_once(spec, files: Sequence[Path], scenario, env: Mapping[str, str], trace: Path
                ) -> dict[str, float]:
    trace.mkdir(parents=True, exist_ok=True)
    log = trace / 'startup.log'
    # a run directory of its own (the recorder refuses an existing bag)
    params = write_run_params(trace / 'run_params.yaml',
                              graph_node_params(scenario, trace, record=True))
    names = [str(f) for f in files] + [str(params)]
    args = [str(find_executable(spec.package, spec.executable)), '--ros-args', '-r',
            f'__ns:={NAMESPACE}', '-r', f'__node:={spec.name}']
    for f in names:
        args += ['--params-file', f]
    penv = {**os.environ, **env, STARTUP_TRACE_ENV: str(trace), 'PYTHONUNBUFFERED': '1'}
    t0 = time.monotonic()
    proc = subprocess.Popen(args, env=penv, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        while True:
            events = {ev: t for pid, ev, t, _n in read_trace(log) if pid == proc.pid}
            if 'constructed' in events:
                break
            if proc.poll() is not None:
                raise RuntimeError(f'start-up bench: {spec.name} alone exited '
                                   f'{proc.returncode} before it was constructed')
            if time.monotonic() - t0 > ALONE_TIMEOUT:
                raise RuntimeError(f'start-up bench: {spec.name} alone not constructed '
                                   f'after {ALONE_TIMEOUT:.0f} s')
            time.sleep(0.01)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    return {ev: events[ev] - t0 for ev in ('imported', 'constructed') if ev in events}


def _graph_once(files, scenario, run_dir: Path, env: Mapping[str, str]
                ) -> tuple[dict[str, dict[str, float]], dict[str, float]]:
    trace = run_dir / 'trace'
    trace.mkdir(parents=True, exist_ok=True)
    graph = build_graph(record=True)
    node_params = graph_node_params(scenario, run_dir, record=True, graph=graph)
    pids: dict[int, str] = {}

    def started(procs):
        pids.update({p.pid: name for name, p in procs.items()})

    before = os.environ.get(STARTUP_TRACE_ENV)
    os.environ[STARTUP_TRACE_ENV] = str(trace)       # the runner's own lines, and its nodes'
    try:
        result = run_graph(files, run_dir, node_params, graph=graph, on_started=started,
                           env=env)
    finally:
        if before is None:
            os.environ.pop(STARTUP_TRACE_ENV, None)
        else:
            os.environ[STARTUP_TRACE_ENV] = before
    if result.plant_exit not in (0, 1):
        raise RuntimeError(f'start-up bench: graph run failed (plant exit '
                           f'{result.plant_exit}; {result.message}); see {run_dir}/logs')
    lines = read_trace(trace / 'startup.log')
    runner = min(t for _p, ev, t, _n in lines if ev == 'runner')
    spawn = {n: t for _p, ev, t, n in lines if ev == 'spawn'}
    per: dict[str, dict[str, float]] = {name: {} for name in spawn}
    step0 = None
    for pid, ev, t, node in lines:
        if ev == 'step0':
            step0 = t
        if ev == 'matched':          # written by the time master, names the node
            name = _short(node)
        elif ev in ('imported', 'constructed', 'first_clock', 'step0'):
            name = pids.get(pid, _short(node))
        else:
            continue
        if name in spawn:
            per[name].setdefault(ev, t - spawn[name])
    if step0 is None:
        raise RuntimeError(f'start-up bench: no step 0 in the trace of {run_dir}')
    matched = [spawn[n] + m['matched'] for n, m in per.items() if 'matched' in m]
    constructed = [spawn[n] + m['constructed'] for n, m in per.items() if 'constructed' in m]
    total = {'runner start -> last process spawned': max(spawn.values()) - runner,
             'runner start -> every node constructed': max(constructed) - runner,
             'runner start -> every endpoint matched': max(matched) - runner,
             'every endpoint matched -> step 0': step0 - max(matched),
             'runner start -> step 0': step0 - runner}
    return per, total


def bench_startup(files: Sequence[Path], scenario, workdir: Path, env: Mapping[str, str],
                  repeat: int = 3) -> StartupResult:
    """Measure the start-up block (see the module docstring).

    :param files: the params files
    :param scenario: the scenario (cut to :data:`GRAPH_RUN_S`)
    :param workdir: scratch directory (run directories, traces)
    :param env: ``ROS_DOMAIN_ID`` and the discovery range for every process
    :param repeat: runs per median (>= 3 for a bench row)
    """
    res = StartupResult(runs=repeat, load=os.getloadavg())
    short = dataclasses.replace(scenario, duration=min(scenario.duration, GRAPH_RUN_S))
    penv = {**env, **dds_environment(os.environ.get('UNICYCLE_DDS_PROFILE')),
            **node_environment()}
    alone: dict[str, dict[str, list[float]]] = {}
    for i in range(repeat):             # interleaved: node by node within each round
        for spec in DEFAULT_GRAPH.start_order:
            got = _alone_once(spec, files, short, penv, workdir / f'alone-{spec.name}-{i}')
            for ev, t in got.items():
                alone.setdefault(spec.name, {}).setdefault(ev, []).append(t)
    res.alone = _median(alone)
    graph: dict[str, dict[str, list[float]]] = {}
    totals: dict[str, list[float]] = {}
    for i in range(repeat):
        per, total = _graph_once(files, short, workdir / f'graph-{i}', penv)
        for name, m in per.items():
            for ev, t in m.items():
                graph.setdefault(name, {}).setdefault(ev, []).append(t)
        for k, v in total.items():
            totals.setdefault(k, []).append(v)
    res.graph = _median(graph)
    res.graph_total = {k: statistics.median(v) for k, v in totals.items()}
    return res


def format_startup(res: StartupResult) -> list[str]:
    """The block's markdown lines."""
    def cell(m: Mapping[str, float], key: str) -> str:
        return f'{m[key]:.2f}' if key in m else '–'

    lines = ['## Start-up (process start to first step)', '',
             f'Median of {res.runs} runs; load average before the block '
             f'{res.load[0]:.2f} / {res.load[1]:.2f} / {res.load[2]:.2f}. Times [s] from each '
             "process's spawn. *Alone*: the node's process started by itself; *graph*: "
             'the whole graph started at once, as `make run` does (recorder on). '
             'Goal ≤ 1.5 s per node.', '',
             '| node | alone: imported | alone: constructed | graph: imported | '
             'graph: constructed | graph: endpoints matched | graph: first step |',
             '|---|---:|---:|---:|---:|---:|---:|']
    for spec in DEFAULT_GRAPH.start_order:
        a, g = res.alone.get(spec.name, {}), res.graph.get(spec.name, {})
        first = 'step0' if spec is DEFAULT_GRAPH.time_source else 'first_clock'
        lines.append(f'| {spec.name} | {cell(a, "imported")} | {cell(a, "constructed")} | '
                     f'{cell(g, "imported")} | {cell(g, "constructed")} | '
                     f'{cell(g, "matched")} | {cell(g, first)} |')
    lines += ['', '| whole graph | [s] |', '|---|---:|']
    lines += [f'| {k} | {v:.2f} |' for k, v in res.graph_total.items()]
    lines += ['', 'The time master starts step 0 once every node reports each of its DDS '
                  'endpoints matched at its own end (exact readiness; no settle time).', '']
    return lines


def main(argv: list[str] | None = None) -> int:
    """``python -m unicycle_bench.bench_startup [--repeat N]``: this block alone."""
    import argparse

    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.spec import resolve_scenario

    ap = argparse.ArgumentParser(description=(__doc__ or '').splitlines()[0])
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--scenario', default='default')
    args = ap.parse_args(argv)
    domain = os.environ.get('UNICYCLE_BENCH_DOMAIN', '42')
    env = {'ROS_DOMAIN_ID': domain, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    with tempfile.TemporaryDirectory(prefix='unicycle-startup-') as tmp:
        res = bench_startup(default_params_files(), resolve_scenario(args.scenario),
                            Path(tmp), env, args.repeat)
    print('\n'.join(format_startup(res)))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
