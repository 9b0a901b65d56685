"""``analyze <bag_dir> [--scenario NAME|PATH] [--png OUT.png]``: summary and plot of a run.

The scenario (for the pass criteria and settling windows) is, in order: ``--scenario``,
the scenario file embedded in the bag's run metadata record, none (figures only).
Exit status: 0 pass (or no criteria), 1 fail, 2 the bag or scenario cannot be read.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from unicycle_model.config import ConfigError
from unicycle_scenario.locate import find_scenario
from unicycle_scenario.spec import Scenario, load_scenario

from .bag_reader import BagReadError, load_run, scenario_from_bag
from .metrics import compute_metrics
from .plot import plot_run
from .summary import format_summary
from .verdict import evaluate

__all__ = ['main', 'analyze']


def analyze(bag: str | Path, scenario: Scenario | None = None, png: str | Path | None = None,
            namespace: str = '/unicycle', real_time_factor: float | None = None
            ) -> tuple[str, bool | None]:
    """Summary text of the bag's run and its verdict (``None`` without criteria).

    :param bag: bag directory
    :param scenario: the scenario; default: the one embedded in the bag, if any
    :param png: write the plot here (``None``: no plot)
    :raises BagReadError: when the bag cannot be read
    :raises ConfigError: when the embedded scenario is malformed
    """
    run = load_run(bag, namespace)
    if scenario is None:
        scenario = scenario_from_bag(run, str(bag))
    if scenario is not None:
        settling = scenario.criteria.settling_time
        metrics = compute_metrics(run, settling, scenario.timeline.unsettled_intervals(
            settling, scenario.duration))
        verdict = evaluate(scenario.criteria, metrics, scenario.duration)
    else:
        metrics = compute_metrics(run)
        verdict = None
    if png is not None:
        state = '' if verdict is None else (' -- PASS' if verdict.passed else ' -- FAIL')
        name = scenario.name if scenario is not None else Path(bag).name
        plot_run(run, png, title=f'{name}{state}',
                 change_times=scenario.timeline.change_times if scenario else None)
    text = format_summary(scenario, metrics, verdict, real_time_factor, bag, png, run.warnings)
    return text, None if verdict is None else verdict.passed


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``analyze``."""
    parser = argparse.ArgumentParser(prog='analyze', description=__doc__.split('\n')[0])
    parser.add_argument('bag', type=Path, help='bag directory (with metadata.yaml)')
    parser.add_argument('--scenario', help='scenario name (config/scenarios) or file; default: '
                                           'the one recorded in the bag')
    parser.add_argument('--png', type=Path, help='plot file; default: <bag_dir>.png beside '
                                                 'the bag')
    parser.add_argument('--no-png', action='store_true', help='do not write a plot')
    parser.add_argument('--namespace', default='/unicycle', help='namespace of the topics')
    parser.add_argument('--rtf', type=float, help='real-time factor to report (measured by '
                                                  'the caller)')
    args = parser.parse_args(None if argv is None else list(argv))
    png = None if args.no_png else (args.png or args.bag.with_name(args.bag.name + '.png'))
    try:
        scenario = load_scenario(find_scenario(args.scenario)) if args.scenario else None
        text, passed = analyze(args.bag, scenario, png, args.namespace, args.rtf)
    except (BagReadError, ConfigError) as err:
        print(f'analyze: {err}', file=sys.stderr)
        return 2
    print(text)
    return 1 if passed is False else 0


if __name__ == '__main__':
    sys.exit(main())
