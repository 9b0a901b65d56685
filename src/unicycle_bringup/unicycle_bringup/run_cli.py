"""``make run``: one scenario through the whole graph, recorded, with a verdict.

``python -m unicycle_bringup.run_cli [--scenario NAME|PATH] [--mode lockstep|realtime]``

Starts every node as its own process (:mod:`unicycle_bringup.graph_runner`), records the
run to ``runs/<scenario>-<timestamp>/bag``, reads the bag back with rosbags, and prints
a one-screen summary: scenario, duration, verdict, max and RMS roll, wheel-speed and
heading tracking error, max turntable speed, saturation time, real-time factor.  Writes
``time_histories.png`` beside the bag.  Exit status 0 when the verdict is a pass, 1 on
a fail, 2 on a malformed scenario or params file, 3 when the graph stalled or a node died.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
from pathlib import Path
from typing import Any, Mapping

from unicycle_model.config import ConfigError, load_robot_params, node_parameters
from unicycle_model.paramset import unflatten
from unicycle_teleop.scenario import Scenario, find_scenario, load_scenario

from .graph_runner import DEFAULT_PARAMS_FILES, GRAPH, run_graph

__all__ = ['default_params_files', 'resolve_scenario', 'graph_node_params', 'main']

_RTF = re.compile(r'real-time factor ([0-9.]+|nan)')


def config_dir() -> Path:
    """``$UNICYCLE_CONFIG_DIR``, else ``./config`` of the repository, else the installed one."""
    env = os.environ.get('UNICYCLE_CONFIG_DIR')
    if env:
        return Path(env)
    here = Path.cwd() / 'config'
    if (here / 'robot.yaml').is_file():
        return here
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('unicycle_bringup')) / 'config'


def default_params_files() -> list[Path]:
    """The params files every node gets, in order."""
    return [config_dir() / f for f in DEFAULT_PARAMS_FILES]


def resolve_scenario(name_or_path: str) -> Scenario:
    """Load a scenario by name (``config/scenarios/<name>.yaml``) or path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = find_scenario(name_or_path, config_dir() / 'scenarios')
    return load_scenario(path)


def graph_node_params(scenario: Scenario, run_dir: Path, record: bool = True,
                      mode: str | None = None) -> dict[str, dict[str, Any]]:
    """Per-run parameters: the scenario's duration, seed, initial condition, environment
    (surface, ground map, disturbances: :func:`.inprocess.scenario_plant_params`, the same
    values the in-process runner applies), participants."""
    from .inprocess import scenario_node_overrides, scenario_plant_params
    participants = [n.name for n in GRAPH if n.name != 'plant' and (record or n.name != 'recorder')]
    params: dict[str, dict[str, Any]] = {
        'plant': {
            'run': {'duration': float(scenario.duration), 'seed': int(scenario.seed),
                    'participants': ','.join(participants)},
            'plant': scenario_plant_params(scenario),
        },
        'commander': {'commander': {'scenario': str(scenario.source_path)}},
    }
    if record:
        files = [str(f) for f in default_params_files()]
        if scenario.source_path is not None:
            files.append(str(scenario.source_path))
        params['recorder'] = {'recorder': {'output_dir': str(run_dir / 'bag'),
                                           'metadata_files': files,
                                           'run_info': [f'scenario={scenario.name}',
                                                        f'seed={scenario.seed}',
                                                        f'mode={mode or "lockstep"}']}}
    for node, flat in scenario_node_overrides(scenario, default_params_files()).items():
        _merge(params.setdefault(node, {}), unflatten(flat))
    if mode is not None:
        params['_all'] = {'graph': {'mode': mode}}
        if mode == 'realtime':
            params['_all']['use_sim_time'] = False
    return params


def _merge(into: dict[str, Any], new: Mapping[str, Any]) -> None:
    for key, value in new.items():
        if isinstance(value, Mapping) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value


def check_params_files(files: list[Path]) -> None:
    """Fail early (ConfigError naming file, key, problem) on a malformed params file."""
    for node in GRAPH:
        node_parameters(files, f'/unicycle/{node.name}')
    load_robot_params(files)


def plant_real_time_factor(run_dir: Path) -> float:
    """The real-time factor the plant measured (lockstep start to end), from its log."""
    log = run_dir / 'logs' / 'plant.log'
    found = _RTF.findall(log.read_text(errors='replace')) if log.is_file() else []
    return float(found[-1]) if found else float('nan')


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
    run_dir = args.runs_dir / f'{scenario.name}-{time.strftime("%Y%m%d-%H%M%S")}'
    if run_dir.exists():
        run_dir = run_dir.with_name(run_dir.name + f'-{os.getpid()}')
    domain = args.domain_id if args.domain_id is not None else \
        int(os.environ.get('ROS_DOMAIN_ID', '0'))
    print(f'run: scenario {scenario.name!r} ({scenario.duration:g} s, {args.mode}), '
          f'ROS_DOMAIN_ID={domain}, every node its own process; output {run_dir}', flush=True)
    result = run_graph(files, run_dir, graph_node_params(scenario, run_dir, mode=args.mode),
                       env={'ROS_DOMAIN_ID': str(domain)},
                       timeout=max(120.0, 30.0 * scenario.duration))
    rtf = plant_real_time_factor(run_dir)
    if result.plant_exit not in (0, 1) or result.died:
        print(f'run: the graph did not complete: plant exit {result.plant_exit}; '
              f'{result.message or "see logs"}', file=sys.stderr)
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
