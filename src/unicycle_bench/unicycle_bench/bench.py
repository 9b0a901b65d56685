"""``make bench``: every figure measured in the same run, written as a table.

* real-time factor of the full graph in lockstep (every node a process, recorder on) and,
  beside it, of the null graph (same processes, topics, messages and lockstep waits, no
  computation: the messaging ceiling), with and without the recorder, and with both
  rclpy executors;
* median and p99 compute time per step of each core, replaying the inputs of an
  in-process run of the default scenario;
* the in-process runner's real-time factor on the default scenario;
* realtime pacing of the full graph (``graph.mode: realtime``, 18.2 Hz wall-clock timer):
  real-time factor, period jitter p99 / max and missed periods, as the plant measured them
  (:mod:`unicycle_bench.bench_realtime`; machine-dependent, so no test asserts them);
* realtime with tools joining: a new DDS participant every 10 s beside a realtime run and
  a busy loop, every node under SCHED_FIFO and under the normal scheduler -- stale
  commands refused, operator messages lost, period error p99, missed periods
  (:mod:`unicycle_bench.bench_joining`);
* the rclpy round-trip latency between two processes, as the reference;
* the live viewer's cost: the full graph's real-time factor with and without it, a client
  subscribed to every channel (:mod:`unicycle_bench.bench_viewer`).
* start-up: per node, spawn -> imported -> constructed -> endpoints matched -> first
  step, alone and in the whole graph, and the runner's start -> step 0
  (:mod:`unicycle_bench.bench_startup`; ``python -m unicycle_bench.bench_startup``
  for that block alone).

* median and p99 of one friction-compensator step for every method (budget
  0.2 ms), ``--friction-only`` for that table alone.

Usage: ``python -m unicycle_bench.bench --out bench/results [--quick] [--friction-only]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from unicycle_bringup.graph_runner import run_graph
from unicycle_model.config import load_paramset
from unicycle_plant.dynamics import FIDELITIES
from unicycle_scenario.graph import DEFAULT_GRAPH, build_graph
from unicycle_scenario.locate import config_dir, default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_scenario.topics import NAMESPACE

from .bench_ceiling import (
    GRAPH_ATTEMPTS,
    format_attempts,
    format_round_trips,
    graph_attempts,
    load_average,
    round_trip_variants,
)
from .bench_joining import JOINING_RT_PRIORITY, bench_joining, format_joining
from .bench_realtime import REALTIME_QUICK_S, REALTIME_S, bench_realtime, format_pacing

#: rounds of the lockstep-graph rows (full, nonlinear, null, ... once each per round)
GRAPH_REPEAT = 9


def _pct(samples: list[float]) -> tuple[float, float]:
    arr = np.asarray(samples) * 1e3
    return float(np.median(arr)), float(np.percentile(arr, 99))


def bench_cores(files, scenario) -> tuple[list[tuple[str, float, float]], float]:
    """Per-step compute time [ms] of each core, and the in-process real-time factor."""
    from unicycle_control.lateral import LateralController
    from unicycle_control.longitudinal import LongitudinalController
    from unicycle_control.params import LateralParams, LongitudinalParams
    from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
    from unicycle_model.params import RobotParams
    from unicycle_sim.inprocess import node_paramset, run_inprocess

    run = run_inprocess(files, scenario)
    robot = node_paramset(files, 'plant', RobotParams, 'robot')
    rows = []

    lon = LongitudinalController(robot, node_paramset(files, 'longitudinal_controller',
                                                      LongitudinalParams, 'longitudinal'))
    lat = LateralController(robot, node_paramset(files, 'lateral_controller', LateralParams,
                                                 'lateral'))
    comp = FrictionCompensator(node_paramset(files, 'friction_compensator', CompensatorParams,
                                             'friction'),
                               robot.drive.yaw_gear_ratio, robot.actuators.yaw_torque_limit,
                               robot)
    nn = FrictionCompensator(node_paramset(files, 'friction_compensator', CompensatorParams,
                                           'friction', {'friction.method': 'nn'}),
                             robot.drive.yaw_gear_ratio, robot.actuators.yaw_torque_limit, robot)
    pc = time.perf_counter
    for name, fn in (('longitudinal controller', lambda m, s, g: lon.step(m, s)),
                     ('lateral controller (thesis_schedule)', lambda m, s, g: lat.step(m, s)),
                     (f'friction compensator ({comp.params.method})',
                      lambda m, s, g: comp.step(m, g)),
                     ('friction compensator (nn, one backprop step)',
                      lambda m, s, g: nn.step(m, g))):
        samples = []
        for m, s, g in zip(run.measurements, run.setpoints, run.gamma_gs):
            t0 = pc()
            fn(m, s, g)
            samples.append(pc() - t0)
        rows.append((name, *_pct(samples)))

    # the plant period per fidelity: bench_plant.py (each on its own closed-loop run)
    from unicycle_control.benchmark import bench_lateral_laws
    rows += [(f'lateral law {law} (one step)', med, p99)
             for law, med, p99 in bench_lateral_laws(config_dir=config_dir())]
    return rows, run.real_time_factor


# --- one row per friction-compensator variant -------------------------------------------
#: Budget of one compensator step, NN back-propagation included [ms].
FRICTION_STEP_BUDGET_MS = 0.2


def bench_friction_laws(files, run) -> list[tuple[str, float, float]]:
    """Median and p99 compute time [ms] of one :class:`FrictionCompensator` step for every
    registered variant of :data:`unicycle_experiments.friction_eval.VARIANTS`, replaying the
    measurements and Gamma_gs of ``run`` (an in-process run of the bench's scenario)."""
    from unicycle_experiments.friction_eval import available_variants
    from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
    from unicycle_model.params import RobotParams
    from unicycle_sim.inprocess import node_paramset

    robot = node_paramset(files, 'friction_compensator', RobotParams, 'robot')
    rows = []
    pc = time.perf_counter
    for variant in available_variants():
        params = node_paramset(files, 'friction_compensator', CompensatorParams, 'friction',
                               dict(variant.params))
        comp = FrictionCompensator(params, robot.drive.yaw_gear_ratio,
                                   robot.actuators.yaw_torque_limit, robot)
        samples = []
        for m, g in zip(run.measurements, run.gamma_gs):
            t0 = pc()
            comp.step(m, g)
            samples.append(pc() - t0)
        rows.append((variant.label, *_pct(samples)))
    return rows


def format_friction_rows(rows: list[tuple[str, float, float]]) -> list[str]:
    """The Markdown table of :func:`bench_friction_laws`."""
    lines = ['## Friction compensator step per method', '',
             f'One `FrictionCompensator.step` (law + refusal checks), replayed inputs; budget '
             f'≤ {FRICTION_STEP_BUDGET_MS} ms median.', '',
             '| method | median [ms] | p99 [ms] | within budget |', '|---|---:|---:|:---:|']
    lines += [f'| {n} | {m:.4f} | {p:.4f} | {"yes" if m <= FRICTION_STEP_BUDGET_MS else "NO"} |'
              for n, m, p in rows]
    return lines + ['']


def bench_design_command(workdir: Path) -> float:
    """Wall time [s] of the chapter-4 analysis command (``design``), a fresh process."""
    cfg = config_dir()
    t0 = time.perf_counter()
    subprocess.run([sys.executable, '-m', 'unicycle_control.design_cli', '--out',
                    str(workdir / 'design'), '--robot', str(cfg / 'robot.yaml'),
                    '--control', str(cfg / 'control.yaml')],
                   check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


_ECHO = r'''
import sys, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
rclpy.init()
node = rclpy.create_node('bench_echo')
qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
pub = node.create_publisher(Header, 'pong', qos)
node.create_subscription(Header, 'ping', pub.publish, qos)
from rclpy.experimental import EventsExecutor
ex = EventsExecutor(); ex.add_node(node)
try:
    # EventsExecutor.spin() busy-loops at 100 % CPU here (rclpy 7.1.6, measured), which
    # starved the pinger; spin_once with a timeout idles like the graph's nodes do.
    while True:
        ex.spin_once(timeout_sec=0.5)
except BaseException:
    pass
'''


def bench_round_trip(n: int, env: dict[str, str]) -> tuple[float, float]:
    """Median and p99 [ms] of publish → other process → publish back → callback."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Header

    echo = subprocess.Popen([sys.executable, '-c', _ECHO], env={**os.environ, **env})
    os.environ.update(env)
    rclpy.init()
    try:
        node = rclpy.create_node('bench_ping')
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        pub = node.create_publisher(Header, 'ping', qos)
        got = []
        node.create_subscription(Header, 'pong', lambda m: got.append(time.perf_counter()), qos)
        ex = EventsExecutor()
        ex.add_node(node)
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() == 0 or node.count_publishers('pong') == 0:
            if time.monotonic() > deadline or echo.poll() is not None:
                raise RuntimeError('round trip: the echo process did not come up')
            ex.spin_once(timeout_sec=0.05)
        samples = []
        for i in range(n + 50):
            got.clear()
            t0 = time.perf_counter()
            pub.publish(Header(frame_id=str(i)))
            sample_deadline = time.monotonic() + 5.0
            while not got:
                ex.spin_once(timeout_sec=0.5)
                if echo.poll() is not None:
                    raise RuntimeError('round trip: the echo process died')
                if time.monotonic() > sample_deadline:
                    raise RuntimeError(f'round trip: no reply to message {i} within 5 s')
            if i >= 50:  # warm-up
                samples.append(got[0] - t0)
        return _pct(samples)
    finally:
        rclpy.try_shutdown()
        echo.terminate()
        echo.wait()


def bench_graph(files, scenario, label: str, null: bool, record: bool, executor: str,
                domain: int, workdir: Path, fidelity: str | None = None,
                extra_env: dict[str, str] | None = None,
                viewer_port: int | None = None) -> tuple[float, dict[str, float]]:
    """One lockstep graph run (``viewer_port``: with the live viewer on that port).

    :returns: the real-time factor (the time source's own measurement, from its run
        report) and the CPU time of each process per simulated step [ms] (user + system,
        from ``/proc``, start-up excluded).
    """
    run_dir = workdir / label.replace(' ', '_').replace(',', '')
    graph = build_graph(record=record, view=viewer_port is not None)
    node_params = graph_node_params(scenario, run_dir, record=record, graph=graph)
    node_params.setdefault('_all', {}).setdefault('graph', {}).update(executor=executor)
    if viewer_port is not None:
        node_params['viewer'] = {'viewer': {'port': viewer_port}}
    if null:
        from .null_nodes import null_graph  # the product's nodes, computation taken out
        graph = null_graph(graph)
    if fidelity is not None:
        node_params.setdefault(graph.time_source.name, {}).setdefault('plant', {})[
            'fidelity'] = fidelity
    result = run_graph(files, run_dir, node_params, graph=graph,
                       env={'ROS_DOMAIN_ID': str(domain), **(extra_env or {})})
    report = result.report
    if result.plant_exit not in (0, 1) or report is None or not report.finished:
        raise RuntimeError(f'{label}: graph run failed (plant exit {result.plant_exit}; '
                           f'report {report.status if report else "missing"}; '
                           f'{result.message}); see {run_dir}/logs')
    steps = max(1, report.steps or round(scenario.duration * _sample_rate(files)))
    start = result.cpu_time_started
    return report.real_time_factor, {n: 1e3 * (c - start.get(n, 0.0)) / steps
                                     for n, c in result.cpu_time.items() if n in start}


def _sample_rate(files) -> float:
    """``robot.sensors.sample_rate`` [Hz] of the time source."""
    from unicycle_model.params import RobotParams

    source = DEFAULT_GRAPH.time_source.name
    return load_paramset(files, f'{NAMESPACE}/{source}', RobotParams,
                         'robot').sensors.sample_rate


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or '').splitlines()[0])
    ap.add_argument('--out', default='bench/results', type=Path)
    ap.add_argument('--scenario', default='default')
    ap.add_argument('--repeat', type=int, default=3,
                    help='graph runs per attempt of the ceiling block and per start-up row '
                         '(the figure is their median)')
    ap.add_argument('--graph-repeat', type=int, default=None,
                    help=f'rounds of the interleaved lockstep-graph rows (default '
                         f'{GRAPH_REPEAT}; --quick: --repeat)')
    ap.add_argument('--quick', action='store_true', help='shorter graph runs (10 s simulated)')
    ap.add_argument('--campaign-only', action='store_true',
                    help='only the campaign throughput block (bench_campaign.md)')
    ap.add_argument('--friction-only', action='store_true',
                    help='only the friction-compensator table (no graph runs)')
    ap.add_argument('--realtime-s', type=float, default=None,
                    help=f'wall-clock length of the realtime row [s] (default {REALTIME_S:g}, '
                         f'--quick {REALTIME_QUICK_S:g}; bench_realtime.py)')
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.campaign_only:               # campaign throughput: bench_campaign.py
        from .bench_campaign import campaign_lines
        res: dict[str, object] = {}
        text = '\n'.join(campaign_lines(res))
        (args.out / 'bench_campaign.md').write_text(text + '\n', encoding='utf-8')
        (args.out / 'bench_campaign.json').write_text(json.dumps(res, indent=2),
                                                      encoding='utf-8')
        print(text)
        return 0
    files = default_params_files()
    scenario = resolve_scenario(args.scenario)
    if args.friction_only:
        from unicycle_sim.inprocess import run_inprocess
        text = '\n'.join(format_friction_rows(
            bench_friction_laws(files, run_inprocess(files, scenario))))
        (args.out / 'bench_friction.md').write_text(text + '\n', encoding='utf-8')
        print(text)
        return 0
    if args.quick:
        scenario = dataclasses.replace(scenario, duration=min(scenario.duration, 10.0))
    domain = int(os.environ.get('UNICYCLE_BENCH_DOMAIN', '42'))
    env = {'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}

    lines = [f'# make bench — {time.strftime("%Y-%m-%d %H:%M:%S")} — {os.uname().nodename}, '
             f'{os.cpu_count()} cores', '',
             f'scenario {scenario.name!r}, {scenario.duration:g} s simulated; graph figures are '
             'medians of interleaved runs (counts with each block)', '']
    results: dict[str, object] = {}

    rows, inproc_rtf = bench_cores(files, scenario)
    lines += ['## Core compute time per step', '', '| core | median [ms] | p99 [ms] |',
              '|---|---:|---:|']
    lines += [f'| {n} | {m:.4f} | {p:.4f} |' for n, m, p in rows]
    results['cores'] = [{'core': n, 'median_ms': m, 'p99_ms': p} for n, m, p in rows]
    lines += ['', f'In-process runner (no DDS), default scenario: real-time factor '
                  f'**{inproc_rtf:.1f}×**', '']
    results['inprocess_rtf'] = inproc_rtf
    # plant period per fidelity (bench_plant.py), in-process on one core
    from .bench_plant import plant_lines
    lines += plant_lines(files, scenario, args.scenario, results, args.quick)
    from unicycle_sim.inprocess import run_inprocess
    friction_rows = bench_friction_laws(files, run_inprocess(files, scenario))
    lines += format_friction_rows(friction_rows)
    results['friction_laws'] = [{'method': n, 'median_ms': m, 'p99_ms': p}
                                for n, m, p in friction_rows]
    with tempfile.TemporaryDirectory(prefix='unicycle-design-') as tmp:
        design_s = bench_design_command(Path(tmp))
    lines += [f'Chapter-4 analysis command (`design`: table + figures, fresh process): '
              f'**{design_s:.1f} s** wall (target ≤ 10 s)', '']
    results['design_command_s'] = design_s

    with tempfile.TemporaryDirectory(prefix='unicycle-bench-') as tmp:
        work = Path(tmp)
        # label, null graph, recorder, executor, plant fidelity (None: the params files')
        configs: list[tuple[str, bool, bool, str, str | None]] = [
            ('full graph, recorder', False, True, 'events', None),
            ('null graph, recorder', True, True, 'events', None),
            ('null graph, no recorder', True, False, 'events', None),
            ('full graph, recorder, SingleThreadedExecutor', False, True, 'single_threaded',
             None),
            ('null graph, recorder, SingleThreadedExecutor', True, True, 'single_threaded',
             None),
        ]
        if 'nonlinear' in FIDELITIES:
            configs.insert(1, ('full graph, nonlinear plant, recorder', False, True, 'events',
                               'nonlinear'))
        rtf: dict[str, float] = {}
        cpu: dict[str, dict[str, float]] = {}
        graph_load = load_average()
        # interleaved (every configuration once per round, the order reversed every other
        # round): a machine whose speed drifts over the minutes of the block -- shared
        # hosts do, by 2x -- slows every row alike instead of the rows measured last
        repeat = args.graph_repeat or (args.repeat if args.quick else GRAPH_REPEAT)
        runs: dict[str, list[tuple[float, dict[str, float]]]] = {c[0]: [] for c in configs}
        for i in range(repeat):
            for label, null, record, executor, fidelity in (configs if i % 2 == 0
                                                            else configs[::-1]):
                runs[label].append(bench_graph(files, scenario, f'{label} {i}', null, record,
                                               executor, domain, work, fidelity))
            print(f'[bench] graph round {i + 1}/{repeat}: '
                  + '; '.join(f'{k} {v[-1][0]:.2f}' for k, v in runs.items()), flush=True)
        for label, done in runs.items():
            rtf[label] = statistics.median(r for r, _ in done)
            cpu[label] = {n: statistics.median(c.get(n, 0.0) for _, c in done)
                          for n in done[0][1]}
        full, null_rtf = rtf['full graph, recorder'], rtf['null graph, recorder']
        lines += ['## Lockstep graph real-time factor (every node a process)', '',
                  f'Median of {repeat} runs each, the same scenario for every row, the rows '
                  f'interleaved (one run of each per round); load average {graph_load} '
                  f'before, {load_average()} after.', '',
                  '| configuration | real-time factor | runs |', '|---|---:|---|']
        lines += [f'| {k} | {v:.2f}× | {", ".join(f"{r:.1f}" for r, _ in runs[k])} |'
                  for k, v in rtf.items()]
        lines += ['', f'Full graph / null graph (recorder on, EventsExecutor), ratio of the '
                      f'medians: **{100 * full / null_rtf:.0f} %** (target ≥ 75 %); full graph '
                      f'{full:.2f}× (target ≥ 8×)']
        nl_label = 'full graph, nonlinear plant, recorder'
        if nl_label in rtf:
            nl = rtf[nl_label]
            lines += ['', f'Nonlinear plant: {nl:.2f}×, **{100 * nl / null_rtf:.0f} %** of the '
                          'null graph (target ≥ 75 %)']
        # the same ratio round by round: the full and the null run of a round are seconds
        # apart, so a drift of the machine's speed over the block cancels in their ratio
        paired = {k: [100 * f / n for (f, _), (n, _) in zip(runs[k], runs['null graph, recorder'])]
                  for k in ('full graph, recorder', nl_label) if k in runs}
        results['graph_paired_ratio_pct'] = paired
        lines += ['', 'Round by round (each round\'s full run over its null run, seconds '
                      'apart): ' + '; '.join(
                          f'{k.split(", recorder")[0]} median **{statistics.median(v):.0f} %** '
                          f'({", ".join(f"{x:.0f}" for x in v)})' for k, v in paired.items())]
        lines += ['']
        shown = [k for k in cpu if 'SingleThreaded' not in k]
        names = sorted({n for k in shown for n in cpu[k]})
        lines += ['CPU time per simulated step [ms] (user + system, per process; the '
                  'machine has ' f'{os.cpu_count()} cores):', '',
                  '| process | ' + ' | '.join(shown) + ' |',
                  '|---|' + '---:|' * len(shown)]
        lines += [f'| {n} | ' + ' | '.join(f'{cpu[k][n]:.2f}' if n in cpu[k] else '–'
                                           for k in shown) + ' |' for n in names]
        lines += ['| **sum** | ' + ' | '.join(f'{sum(cpu[k].values()):.2f}' for k in shown)
                  + ' |', '']
        results['graph_rtf'] = rtf
        results['graph_cpu_ms_per_step'] = cpu

        # ---- the live viewer's cost: bench_viewer.py
        from .bench_viewer import bench_viewer, format_viewer
        viewer = bench_viewer(files, scenario, work / 'viewer', domain, repeat)
        lines += format_viewer(viewer)
        results['viewer'] = dataclasses.asdict(viewer)

        # ---- node glue and messaging ceiling, attempt by attempt (bench_ceiling.py)
        attempts = graph_attempts(
            lambda label, null, extra: bench_graph(files, scenario, label, null, True, 'events',
                                                   domain, work, None, dict(extra)),
            1 if args.quick else args.repeat,
            GRAPH_ATTEMPTS)
        lines += format_attempts(attempts, load_average())
        results['ceiling_attempts'] = [a.row() for a in attempts]

        pacing = bench_realtime(files, scenario, work / 'realtime',
                                duration=args.realtime_s or (REALTIME_QUICK_S if args.quick
                                                             else REALTIME_S), env=env)
        print(f'[bench] realtime: real-time factor {pacing.real_time_factor:.2f}, jitter p99 '
              f'{pacing.jitter_p99_ms:.2f} ms, missed periods {pacing.missed_periods}',
              flush=True)
        lines += format_pacing(pacing)
        results['realtime'] = dataclasses.asdict(pacing)

        # realtime with DDS participants joining, a busy loop beside (bench_joining.py):
        # every node under SCHED_FIFO, then the normal scheduler
        joining = [bench_joining(work / f'joining-{rt}', duration=args.realtime_s or (
                       REALTIME_QUICK_S * 5 if args.quick else REALTIME_S),
                       rt_priority=rt, rt_nodes='all', busy=True, env=env)
                   for rt in (JOINING_RT_PRIORITY, 0)]
        lines += format_joining(joining)
        results['joining'] = [{**dataclasses.asdict(j), 'joy_lost': j.joy_lost}
                              for j in joining]

    med, p99 = bench_round_trip(2000, env)
    lines += ['## rclpy round trip between two processes (reference)', '',
              f'publish → echo process → publish back → callback, EventsExecutor, 2000 '
              f'samples: median **{med:.3f} ms**, p99 {p99:.3f} ms; load average '
              f'{load_average()}', '']
    results['round_trip_ms'] = {'median': med, 'p99': p99}
    rt_n, rt_rep = (300, 1) if args.quick else (1000, args.repeat)
    rt_rows = round_trip_variants(rt_n, rt_rep, env)
    lines += format_round_trips(rt_rows, rt_n, rt_rep, load_average())
    results['round_trip_variants'] = rt_rows

    # ---- start-up, per node and the whole graph: bench_startup.py
    from .bench_startup import bench_startup, format_startup
    with tempfile.TemporaryDirectory(prefix='unicycle-startup-') as tmp:
        startup = bench_startup(files, scenario, Path(tmp), env, repeat=1 if args.quick else 3)
    lines += format_startup(startup)
    results['startup'] = dataclasses.asdict(startup)

    # ---- campaign throughput, 1 vs 2 workers: bench_campaign.py
    from .bench_campaign import campaign_lines
    lines += campaign_lines(results)

    text = '\n'.join(lines)
    (args.out / 'bench.md').write_text(text + '\n', encoding='utf-8')
    (args.out / 'bench.json').write_text(json.dumps(results, indent=2), encoding='utf-8')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
