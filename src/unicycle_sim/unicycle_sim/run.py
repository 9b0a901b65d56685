"""``make sim``: one scenario through the cores in one process, no DDS, with a verdict.

``python -m unicycle_sim.run [--scenario NAME|PATH] [--bag DIR] [--plot PNG]``
(console script ``sim``: ``ros2 run unicycle_sim sim``)

Runs the scenario with the in-process runner (:func:`unicycle_sim.inprocess.run_inprocess`:
the same cores, parameters, order and data as the node graph, so the same trajectory as
``make run``) and prints the same summary block as ``make run``
(:func:`unicycle_analysis.summary.judge_run`, :func:`~unicycle_analysis.summary.format_summary`),
the real-time factor being the loop's.  ``--bag DIR`` records the run into a rosbag2/MCAP
bag written by the recorder's bag writer (:class:`unicycle_sim.recording.BagRecorder`: the
graph's topics and QoS, ``/diagnostics`` aside) that ``analyze``, ``rerun``, ``redrive``
and ``replay`` read like a graph run's; ``--plot PNG`` draws the time histories.
Exit status: 0 the verdict is a pass, 1 a fail, 2 a malformed scenario, params file or
argument, 130 interrupted.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from unicycle_analysis.summary import format_summary, judge_run
from unicycle_bag.bag_writer import BagWriterError
from unicycle_bringup.param_check import check_run_params
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_scenario.graph import build_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario

from .inprocess import run_inprocess
from .recording import BagRecorder

__all__ = ['main', 'main_entry']

#: the exit statuses of the module docstring
EXIT_MEANING = {0: 'pass', 1: 'fail', 2: 'malformed scenario, params file or argument',
                130: 'interrupted (SIGINT)'}


def _run(args: argparse.Namespace) -> int:
    try:
        scenario = resolve_scenario(args.scenario)
        files = default_params_files()
        # every node's parameters, named by the file that gave them, before a bag is made
        check_run_params(scenario, files, build_graph(record=False))
    except (ConfigError, FileNotFoundError, ValueError) as err:
        print(f'sim: {err}', file=sys.stderr)
        return 2
    print(f'sim: scenario {scenario.name!r} ({scenario.duration:g} s, lockstep), in process '
          f'(no DDS)' + (f'; bag {args.bag}' if args.bag else ''), flush=True)
    try:
        if args.bag is not None:
            timeline = scenario.timeline
            info = {'scenario': scenario.name, 'seed': str(scenario.seed), 'mode': 'lockstep',
                    'runner': 'sim (in process)'}
            sources = [*files, *([scenario.source_path] if scenario.source_path else [])]
            with BagRecorder(args.bag, sources, info,
                             lambda stamp: timeline.at(stamp * 1e-9)) as recorder:
                run = run_inprocess(files, scenario, observer=recorder)
        else:
            run = run_inprocess(files, scenario)
    except (ConfigError, ParameterError, ValueError, BagWriterError, OSError) as err:
        print(f'sim: {err}', file=sys.stderr)
        return 2
    series = run.series()
    metrics, verdict = judge_run(scenario, series)
    png = None
    if args.plot is not None:
        from unicycle_analysis.plot import plot_run
        png = plot_run(series, args.plot, title=f'{scenario.name} (in process)')
    print(format_summary(scenario, metrics, verdict, run.real_time_factor, args.bag, png))
    return 0 if verdict.passed else 1


def main(argv: list[str] | None = None) -> int:
    """Run the scenario; the exit status of the module docstring."""
    ap = argparse.ArgumentParser(description='Run one scenario in process (no DDS).')
    ap.add_argument('--scenario', default='default', help='name in config/scenarios or path')
    ap.add_argument('--bag', type=Path, default=None,
                    help='record the run into this new bag directory (rosbag2, MCAP)')
    ap.add_argument('--plot', type=Path, default=None, help='draw the time histories here')
    args = ap.parse_args(argv)
    try:
        code = _run(args)
    except KeyboardInterrupt:
        code = 128 + signal.SIGINT
    print(f'sim: exit status {code} ({EXIT_MEANING.get(code, "?")})',
          file=sys.stderr if code else sys.stdout)
    return code


def main_entry() -> None:
    """Console script ``sim`` and ``python -m``."""
    sys.exit(main())


if __name__ == '__main__':
    main_entry()
