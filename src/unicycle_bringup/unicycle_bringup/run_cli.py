"""``make run``: one scenario through the whole graph, recorded, with a verdict.

``python -m unicycle_bringup.run_cli [--scenario NAME|PATH] [--mode lockstep|realtime]``

Starts every node as its own process (:mod:`unicycle_bringup.graph_runner`), records the
run to ``runs/<scenario>-<timestamp>/bag``, reads the bag back with rosbags, and prints
a one-screen summary: scenario, duration, verdict, max and RMS roll, wheel-speed and
heading tracking error, max turntable speed, saturation time, real-time factor (from the
time source's run report, ``<run>/run_report.yaml``).  Writes
``time_histories.png`` beside the bag.  Exit status 0 when the verdict is a pass, 1 on
a fail, 2 on a malformed scenario or params file, 3 when the graph stalled or a node died.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from unicycle_model.config import ConfigError
from unicycle_scenario.graph import build_graph
from unicycle_scenario.locate import config_dir, default_params_files, find_scenario
from unicycle_scenario.run_params import check_params_files, graph_node_params, new_run_dir
from unicycle_scenario.spec import Scenario, load_scenario

from .graph_runner import run_graph

__all__ = ['config_dir', 'default_params_files', 'resolve_scenario', 'graph_node_params',
           'main']


def resolve_scenario(name_or_path: str) -> Scenario:
    """Load a scenario by name (``<config>/scenarios/<name>.yaml``) or path."""
    return load_scenario(find_scenario(name_or_path))



def main(argv: list[str] | None = None) -> int:
    from unicycle_analysis.bag_reader import load_run
    from unicycle_analysis.metrics import compute_metrics
    from unicycle_analysis.plot import plot_run
    from unicycle_analysis.summary import format_summary
    from unicycle_analysis.verdict import evaluate

    ap = argparse.ArgumentParser(description='Run one scenario through the node graph.')
    ap.add_argument('--scenario', default='default', help='name in config/scenarios or path')
    ap.add_argument('--mode', default='lockstep', choices=('lockstep', 'realtime'))
    ap.add_argument('--runs-dir', default='runs', type=Path)
    ap.add_argument('--domain-id', type=int, default=None,
                    help='ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID, else 0)')
    args = ap.parse_args(argv)

    try:
        scenario = resolve_scenario(args.scenario)
        files = default_params_files()
        check_params_files(files)
    except (ConfigError, FileNotFoundError) as err:
        print(f'run: {err}', file=sys.stderr)
        return 2
    run_dir = new_run_dir(args.runs_dir, scenario.name)
    domain = args.domain_id if args.domain_id is not None else \
        int(os.environ.get('ROS_DOMAIN_ID', '0'))
    print(f'run: scenario {scenario.name!r} ({scenario.duration:g} s, {args.mode}), '
          f'ROS_DOMAIN_ID={domain}, every node its own process; output {run_dir}', flush=True)
    graph = build_graph(record=True)
    result = run_graph(files, run_dir,
                       graph_node_params(scenario, run_dir, mode=args.mode, graph=graph),
                       graph=graph, env={'ROS_DOMAIN_ID': str(domain)},
                       timeout=max(120.0, 30.0 * scenario.duration))
    rtf = result.real_time_factor          # from the time source's run report
    if result.plant_exit not in (0, 1) or result.died:
        print(f'run: the graph did not complete: plant exit {result.plant_exit}; '
              f'{result.message or "see logs"}', file=sys.stderr)
        if result.report is not None:
            print(f'run: time source report: {result.report.status}: {result.report.message}',
                  file=sys.stderr)
        print(f'run: logs in {result.logs}', file=sys.stderr)
        for line in (run_dir / 'logs' / 'plant.log').read_text(errors='replace').splitlines()[-5:]:
            print(f'  plant: {line}', file=sys.stderr)
        return 3
    run = load_run(run_dir / 'bag')
    metrics = compute_metrics(run, scenario.criteria.settling_time,
                              scenario.timeline.unsettled_intervals(
                                  scenario.criteria.settling_time, scenario.duration))
    verdict = evaluate(scenario.criteria, metrics, scenario.duration)
    png = plot_run(run, run_dir / 'time_histories.png', title=f'{scenario.name} ({args.mode})')
    print(format_summary(scenario, metrics, verdict, rtf, run_dir / 'bag', png))
    return 0 if verdict.passed else 1


if __name__ == '__main__':
    sys.exit(main())


def main_entry() -> None:
    """Console script ``run``."""
    sys.exit(main())
