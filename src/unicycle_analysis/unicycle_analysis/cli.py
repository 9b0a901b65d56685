"""``analyze <bag_dir> [--scenario NAME|PATH] [--png OUT.png] [--figure NAME ...] [--csv DIR]
[--animation run.gif|run.mp4] [--report report.html]``.

Summary and plot of a run; ``--figure`` draws thesis-style figure sets by name
(:mod:`unicycle_analysis.figures`: ``fig3_16``, ``fig4_15`` ..., ``all``) to
``<bag_dir>_<name>.png`` (or into ``--figure-dir``); ``--csv DIR`` writes one CSV per
topic (:mod:`unicycle_analysis.csv_export`); ``--animation`` renders the robot from the
run's true state, seen from behind and from above, with the time and the verdict
(:mod:`unicycle_analysis.animation`: ``.gif``, or ``.mp4`` with ffmpeg); ``--report``
writes the run's report page (:mod:`unicycle_analysis.report_page`), as ``make run`` does
for every run.
The scenario (for the pass criteria and settling windows) is, in order: ``--scenario``,
the scenario file embedded in the bag's run metadata record, none (figures only).
A bag cut short is judged on the part read, and the summary says where it stopped (a run
cut before its scenario's end fails: "run ended early").
Exit status: 0 pass (or no criteria), 1 fail, 2 the bag or scenario cannot be read (no
bag, not an MCAP file, no message).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from unicycle_bag.bag_reader import (
    BagReadError,
    load_run,
    read_bag,
    read_run_report,
    scenario_from_bag,
)
from unicycle_bag.run_series import RunSeries
from unicycle_model.config import ConfigError
from unicycle_scenario.locate import find_scenario
from unicycle_scenario.spec import Scenario, load_scenario

from .animation import AnimationError
from .csv_export import export_csv
from .figures import figure_names, friction_parameters, plot_figure
from .metrics import compute_metrics
from .plot import plot_run
from .summary import format_summary, judge_run
from .verdict import Verdict

__all__ = ['main', 'analyze', 'draw_figures']


def analyze(bag: str | Path, scenario: Scenario | None = None, png: str | Path | None = None,
            namespace: str = '/unicycle', real_time_factor: float | None = None,
            animation: str | Path | None = None, fps: float = 10.0, speed: float = 2.0,
            page: str | Path | None = None) -> tuple[str, bool | None]:
    """Summary text of the bag's run and its verdict (``None`` without criteria).

    :param bag: bag directory
    :param scenario: the scenario; default: the one embedded in the bag, if any
    :param png: write the plot here (``None``: no plot)
    :param animation: write the animation here (``None``: none), ``fps`` frames per second,
        ``speed`` simulated seconds per second
        (:func:`~unicycle_analysis.animation.render_animation`)
    :param page: write the run's report page here (``None``: none;
        :func:`~unicycle_analysis.report_page.run_page`)
    :raises BagReadError: when the bag cannot be read
    :raises ConfigError: when the embedded scenario is malformed
    :raises AnimationError: for an animation format that cannot be written
    """
    run = load_run(bag, namespace)
    if scenario is None:
        scenario = scenario_from_bag(run, str(bag))
    verdict: Verdict | None
    if scenario is not None:
        metrics, verdict = judge_run(scenario, run)
    else:
        metrics = compute_metrics(run)
        verdict = None
    if png is not None:
        state = '' if verdict is None else (' -- PASS' if verdict.passed else ' -- FAIL')
        name = scenario.name if scenario is not None else Path(bag).name
        plot_run(run, png, title=f'{name}{state}',
                 change_times=scenario.timeline.change_times if scenario else None)
    text = format_summary(scenario, metrics, verdict, real_time_factor, bag, png, run.warnings)
    if animation is not None:
        from .animation import geometry_of, render_animation, verdict_text
        path = render_animation(run, geometry_of(run)[0], animation, verdict_text(verdict),
                                scenario.name if scenario is not None else Path(bag).name,
                                fps=fps, speed=speed)
        text += f'\nAnimation     {path}'
    if page is not None:
        from .report_page import run_page
        page = run_page(page, run, scenario, metrics, verdict, text, read_run_report(bag),
                        png, bag)
        text += f'\nReport        {page}'
    return text, None if verdict is None else verdict.passed


def draw_figures(bag: str | Path, names: Sequence[str], out_dir: str | Path | None = None,
                 namespace: str = '/unicycle', extra: dict[str, np.ndarray] | None = None,
                 run: RunSeries | None = None) -> list[Path]:
    """Draw the figure sets ``names`` (``all``: every one) of the bag's run.

    :param out_dir: directory of ``<name>.png`` (default: ``<bag_dir>_<name>.png`` beside
        the bag)
    :param extra: further series on the run's time base (e.g. the scheduled gains)
    :raises KeyError: for an unknown figure name
    """
    bag = Path(bag)
    run = run or load_run(bag, namespace)
    wanted = figure_names() if 'all' in names else list(names)
    unknown = [n for n in wanted if n not in figure_names()]
    if unknown:
        raise KeyError(f'unknown figure(s) {", ".join(unknown)}; figures: '
                       f'{", ".join(figure_names())}, all')
    fs_topic = f'{namespace.rstrip("/")}/friction/state'
    msgs = read_bag(bag, [fs_topic]).messages.get(fs_topic, [])
    stamps = run.start_stamp_ns + np.round(run.t * 1e9).astype(np.int64)
    series = {**friction_parameters(msgs, stamps), **(extra or {})}
    scenario = None
    try:
        scenario = scenario_from_bag(run, str(bag))
    except ConfigError:
        pass
    title = scenario.name if scenario is not None else bag.name
    out = []
    for name in wanted:
        path = (Path(out_dir) / f'{name}.png') if out_dir is not None else \
            bag.with_name(f'{bag.name}_{name}.png')
        out.append(plot_figure(run, name, path, title=title, extra=series))
    return out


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
    parser.add_argument('--figure', action='append', default=[], metavar='NAME',
                        help='thesis-style figure set (repeatable; "all"): '
                             + ', '.join(figure_names()))
    parser.add_argument('--figure-dir', type=Path, help='directory of the figures')
    parser.add_argument('--csv', type=Path, metavar='DIR',
                        help='write one CSV per topic into DIR')
    parser.add_argument('--animation', type=Path, metavar='FILE',
                        help='animation of the robot from the run\'s true state: run.gif '
                             '(Pillow) or run.mp4 (needs ffmpeg)')
    parser.add_argument('--report', type=Path, metavar='FILE',
                        help='the run\'s report page (one self-contained HTML file: verdict, '
                             'criteria, plots, animation, changed parameters)')
    parser.add_argument('--animation-fps', type=float, default=10.0,
                        help='frames per second of the animation (default 10)')
    parser.add_argument('--animation-speed', type=float, default=2.0,
                        help='simulated seconds per second of the animation (default 2)')
    args = parser.parse_args(None if argv is None else list(argv))
    unknown = [n for n in args.figure if n != 'all' and n not in figure_names()]
    if unknown:
        parser.error(f'unknown figure(s) {", ".join(unknown)}; figures: '
                     f'{", ".join(figure_names())}, all')
    png = None if args.no_png else (args.png or args.bag.with_name(args.bag.name + '.png'))
    try:
        scenario = load_scenario(find_scenario(args.scenario)) if args.scenario else None
        tables = export_csv(args.bag, args.csv) if args.csv else []     # any bag
        if tables:
            print(f'CSV           {len(tables)} files in {args.csv}')
        text, passed = analyze(args.bag, scenario, png, args.namespace, args.rtf,
                               args.animation, args.animation_fps, args.animation_speed,
                               args.report)
        figures = draw_figures(args.bag, args.figure, args.figure_dir, args.namespace) \
            if args.figure else []
    except (BagReadError, ConfigError, AnimationError) as err:
        print(f'analyze: {err}', file=sys.stderr)
        return 2
    print(text)
    for path in figures:
        print(f'Figure        {path}')
    return 1 if passed is False else 0


if __name__ == '__main__':
    sys.exit(main())
