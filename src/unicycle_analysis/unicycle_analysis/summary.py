"""The one-screen text summary of a run (what ``make run``, ``make sim`` and ``analyze``
print): :func:`judge_run` computes a run's figures and verdict, :func:`format_summary`
writes the block.

No ROS dependency.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from unicycle_bag.run_series import RunSeries
from unicycle_scenario.criteria import PassCriteria
from unicycle_scenario.spec import Scenario

from .metrics import RunMetrics, compute_metrics
from .verdict import Verdict, evaluate

__all__ = ['judge_run', 'format_summary']

_DEG = 180.0 / math.pi


def _num(value: float, fmt: str = '.3f') -> str:
    return 'n/a' if value is None or not math.isfinite(value) else format(value, fmt)


def _bound(limit: float | None, scale: float = 1.0, fmt: str = '.2f') -> str:
    return '' if limit is None else f'  (bound {format(limit * scale, fmt)})'


def judge_run(scenario: Scenario, run: RunSeries) -> tuple[RunMetrics, Verdict]:
    """The figures of ``run`` (errors judged outside the settling intervals of the
    scenario's timeline) and the verdict of the scenario's criteria on them."""
    crit = scenario.criteria
    metrics = compute_metrics(run, crit.settling_time,
                              scenario.timeline.unsettled_intervals(crit.settling_time,
                                                                    scenario.duration))
    return metrics, evaluate(crit, metrics, scenario.duration)


def format_summary(scenario: Scenario | str | None, metrics: RunMetrics,
                   verdict: Verdict | None = None, real_time_factor: float | None = None,
                   bag: str | Path | None = None, plot: str | Path | None = None,
                   notes: Sequence[str] = ()) -> str:
    """The summary text (about 15 lines, under 100 columns).

    :param scenario: the scenario, or just its name (``None``: unknown)
    :param metrics: the run's figures
    :param verdict: the verdict (``None``: no criteria, e.g. a bag without a scenario)
    :param real_time_factor: simulated time / wall time of the run, measured by the caller
    :param bag: where the bag is
    :param plot: where the plot is
    :param notes: extra lines (reader warnings)
    """
    name = scenario.name if isinstance(scenario, Scenario) else (scenario or '(none)')
    crit = scenario.criteria if isinstance(scenario, Scenario) else PassCriteria(no_fall=False)
    lines: list[str] = []
    title = f'Scenario      {name}'
    if isinstance(scenario, Scenario) and scenario.description:
        title += f' -- {scenario.description}'
    lines.append(title if len(title) <= 96 else title[:93] + '...')
    if verdict is None:
        lines.append('Verdict       (no pass criteria)')
    elif verdict.passed:
        lines.append(f'Verdict       PASS ({len(verdict.checks)} criteria)')
    else:
        lines.append(f'Verdict       FAIL: {verdict.reasons[0]}')
        lines += [f'              {r}' for r in verdict.reasons[1:]]
    rtf = ('' if real_time_factor is None or not math.isfinite(real_time_factor)
           else f', real-time factor {real_time_factor:.1f}x')
    lines.append(f'Duration      {metrics.duration:.2f} s simulated ({metrics.steps} steps of '
                 f'{metrics.period * 1e3:.2f} ms){rtf}')
    lines.append('Fall          ' + ('none' if not metrics.fell else
                                     f'FELL at t = {metrics.fall_time:.2f} s'))
    lines.append(f'Roll          max |roll| {_num(metrics.max_abs_roll * _DEG, ".2f")} deg'
                 f'{_bound(crit.max_abs_roll, _DEG)}, RMS {_num(metrics.rms_roll * _DEG, ".2f")}'
                 f' deg{_bound(crit.max_rms_roll, _DEG)}')
    lines.append(f'Wheel speed   tracking error max {_num(metrics.wheel_speed_error_max)} rad/s'
                 f'{_bound(crit.max_wheel_speed_error, fmt=".3f")}, RMS '
                 f'{_num(metrics.wheel_speed_error_rms)} rad/s'
                 f'{_bound(crit.max_rms_wheel_speed_error, fmt=".3f")}')
    lines.append(f'Heading       tracking error max {_num(metrics.heading_error_max * _DEG, ".2f")}'
                 f' deg{_bound(crit.max_heading_error, _DEG)}, RMS '
                 f'{_num(metrics.heading_error_rms * _DEG, ".2f")} deg'
                 f'{_bound(crit.max_rms_heading_error, _DEG)}')
    lines.append(f'              own estimate: max '
                 f'{_num(metrics.estimate_heading_error_max * _DEG, ".2f")} deg'
                 f'{_bound(crit.max_estimate_heading_error, _DEG)}, RMS '
                 f'{_num(metrics.estimate_heading_error_rms * _DEG, ".2f")} deg'
                 f'{_bound(crit.max_rms_estimate_heading_error, _DEG)}; drift '
                 f'{_num(metrics.heading_drift_final * _DEG, "+.2f")} deg')
    lines.append(f'              (errors judged on {metrics.settled_steps} of {metrics.steps} '
                 f'steps: {metrics.settling_time:g} s settling after start and each change)')
    lines.append(f'Turntable     max |speed| {_num(metrics.max_abs_turntable_speed, ".2f")} rad/s'
                 f'{_bound(crit.max_abs_turntable_speed)}')
    over = (f', over-speed {metrics.turntable_overspeed_time:.2f} s'
            if metrics.turntable_overspeed_time else '')
    over += (f', A/D at its limit {metrics.adc_saturation_time:.2f} s'
             if metrics.adc_saturation_time else '')
    lines.append(f'Saturation    pitch motor {metrics.wheel_saturation_time:.2f} s, yaw motor '
                 f'{metrics.turntable_saturation_time:.2f} s{_bound(crit.max_saturation_time)}'
                 f'{over}')
    if crit.max_distance_from_start is not None:
        lines.append(f'Position      max distance from the start '
                     f'{_num(metrics.max_distance_from_start, ".3f")} m'
                     f'{_bound(crit.max_distance_from_start, fmt=".3f")}')
    if bag is not None:
        lines.append(f'Bag           {bag}')
    if plot is not None:
        lines.append(f'Plot          {plot}')
    lines += [f'Note          {n}' for n in notes]
    return '\n'.join(lines)
