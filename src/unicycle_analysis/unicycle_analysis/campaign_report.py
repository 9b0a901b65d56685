"""Campaign results: the outcome and metrics of one run, and the report over many.

* :func:`run_outcome`: one run's row -- outcome (:data:`~unicycle_scenario.campaign.OUTCOMES`:
  ``spinup`` when ``stop_on_spinup`` and the turntable over-speed flag of the plant
  (``|turntable speed| > plant.turntable_overspeed_limit``) comes before any fall, the run
  then cut at that step as the operator stopped the robot in table 5.1; ``fall``; else
  ``criteria`` when the scenario's pass criteria fail, ``pass``), whether it counts as a
  failure, and every metric of :data:`~unicycle_scenario.campaign.METRICS`.
* :func:`failure_table`: failure rate per factor level (grid and choice values; uniform
  factors in equal-width bins) with the 95 % Clopper-Pearson interval
  (``scipy.stats.binomtest(k, n).proportion_ci(0.95)``, method ``exact``).
* :func:`write_report`: ``report.md``, ``report.json`` and the plots (failure rate vs each
  factor; outcome over the first two numeric factors: the recovery envelope).

No ROS dependency.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_bag.run_series import RunSeries
from unicycle_scenario.campaign import METRICS, Campaign, Factor
from unicycle_scenario.spec import Scenario

from .metrics import compute_metrics
from .verdict import evaluate

__all__ = ['run_outcome', 'RESULT_COLUMNS', 'result_columns', 'Level', 'failure_table',
           'proportion_interval', 'metric_summary', 'write_report', 'read_rows',
           'parse_value']

#: Columns of every results file before the factor columns.
RESULT_COLUMNS = ('index', 'seed', 'outcome', 'failed')
#: Columns after the metrics.
TRAILING_COLUMNS = ('wall_time', 'worker', 'error')


def result_columns(campaign: Campaign) -> list[str]:
    """The header of a campaign's results file."""
    return [*RESULT_COLUMNS, *(f.name for f in campaign.factors), *METRICS, *TRAILING_COLUMNS]


def _cut(series: RunSeries, n: int) -> RunSeries:
    """The first ``n`` steps of a run."""
    def c(d: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {k: v[:n] for k, v in d.items()}
    return RunSeries(t=series.t[:n], truth=c(series.truth),
                     setpoint_wheel_speed=series.setpoint_wheel_speed[:n],
                     setpoint_heading=series.setpoint_heading[:n],
                     wheel_torque_cmd=series.wheel_torque_cmd[:n],
                     turntable_torque_cmd=series.turntable_torque_cmd[:n],
                     lateral_torque_gs=series.lateral_torque_gs[:n], friction=c(series.friction),
                     imu=c(series.imu), joints=c(series.joints), period=series.period,
                     start_stamp_ns=series.start_stamp_ns, metadata=dict(series.metadata))


def run_outcome(series: RunSeries, scenario: Scenario, stop_on_spinup: bool,
                failure: Sequence[str]) -> dict[str, Any]:
    """Outcome, failure flag and metrics of one run (see the module docstring).

    :param series: the run (in-process or from a bag)
    :param scenario: its scenario (criteria, timeline, duration)
    :param stop_on_spinup: cut the run at the first turntable over-speed step
    :param failure: outcomes counted as failures
    :returns: ``{'outcome', 'failed', <metric>: value}``
    """
    truth = series.truth
    fallen, over = truth['fallen'], truth['turntable_overspeed']
    k_fall = int(np.argmax(fallen)) if fallen.any() else None
    k_spin = int(np.argmax(over)) if over.any() else None
    if stop_on_spinup and k_spin is not None and (k_fall is None or k_spin < k_fall):
        series = _cut(series, k_spin + 1)
        outcome = 'spinup'
    elif k_fall is not None:
        outcome = 'fall'
    else:
        outcome = ''
    crit = scenario.criteria
    m = compute_metrics(series, crit.settling_time,
                        scenario.timeline.unsettled_intervals(crit.settling_time,
                                                              scenario.duration))
    if not outcome:
        outcome = 'pass' if evaluate(crit, m, scenario.duration).passed else 'criteria'
    deg = 180.0 / math.pi
    t = series.truth
    late = series.t >= series.t[0] + 2.0 if len(series.t) else series.t
    ws = t['wheel_speed'][late] if np.any(late) else t['wheel_speed']
    row: dict[str, Any] = {
        'outcome': outcome, 'failed': outcome in failure,
        'end_time': float(series.t[-1]) if len(series.t) else 0.0,
        'max_abs_roll_deg': m.max_abs_roll * deg, 'rms_roll_deg': m.rms_roll * deg,
        'max_abs_pitch_deg': m.max_abs_pitch * deg,
        'max_abs_turntable_speed': m.max_abs_turntable_speed,
        'wheel_speed_min': float(np.min(ws)) if ws.size else math.nan,
        'wheel_speed_max': float(np.max(ws)) if ws.size else math.nan,
        'wheel_speed_error_max': m.wheel_speed_error_max,
        'heading_error_max_deg': m.heading_error_max * deg,
        'distance': float(math.hypot(t['x'][-1] - t['x'][0], t['y'][-1] - t['y'][0]))
        if len(series.t) else 0.0,
        'turntable_saturation_time': m.turntable_saturation_time,
        'turntable_overspeed_time': m.turntable_overspeed_time,
    }
    assert set(row) - {'outcome', 'failed'} == set(METRICS)
    return row


# ------------------------------------------------------------------------ reading
def parse_value(text: str) -> Any:
    """A results cell back to bool / int / float / str (floats are written as ``repr``)."""
    if text in ('True', 'False'):
        return text == 'True'
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def read_rows(path: Path) -> list[dict[str, Any]]:
    """The complete rows of a results CSV (a last line cut by a kill is left out)."""
    text = path.read_text(encoding='utf-8') if path.exists() else ''
    if text and not text.endswith('\n'):
        text = text[:text.rfind('\n') + 1]
    rows = list(csv.DictReader(text.splitlines()))
    return [{k: parse_value(v) for k, v in r.items()} for r in rows]


# ------------------------------------------------------------------------ statistics
def proportion_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson interval of a proportion ``k/n`` (scipy's binomtest)."""
    from scipy.stats import binomtest
    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method='exact')
    return (float(ci.low), float(ci.high))


@dataclass(frozen=True)
class Level:
    """One level of a factor: runs, failures, rate and its 95 % interval."""

    label: str
    value: float | str
    runs: int
    failures: int
    rate: float
    low: float
    high: float
    outcomes: Mapping[str, int]


def _levels(factor: Factor, values: Sequence[Any]) -> list[tuple[str, float | str, np.ndarray]]:
    vals = list(values)
    if factor.sampling == 'uniform':
        lo, hi = factor.values
        edges = np.linspace(lo, hi, factor.bins + 1)
        x = np.asarray(vals, dtype=float)
        idx = np.clip(np.searchsorted(edges, x, side='right') - 1, 0, factor.bins - 1)
        return [(f'[{edges[b]:.3g}, {edges[b + 1]:.3g})', float(0.5 * (edges[b] + edges[b + 1])),
                 idx == b) for b in range(factor.bins)]
    out = []
    arr = np.array(vals, dtype=object)
    for v in factor.values:
        out.append((str(v), v if isinstance(v, (int, float)) and not isinstance(v, bool)
                    else str(v), arr == v))
    return out


def failure_table(campaign: Campaign, rows: Sequence[Mapping[str, Any]]
                  ) -> dict[str, list[Level]]:
    """Failure rate per level of every factor (``value`` factors give one level)."""
    failed = np.array([bool(r['failed']) for r in rows], dtype=bool)
    outcomes = np.array([str(r['outcome']) for r in rows], dtype=object)
    out: dict[str, list[Level]] = {}
    for f in campaign.factors:
        levels = []
        for label, value, mask in _levels(f, [r[f.name] for r in rows]):
            n, k = int(mask.sum()), int(failed[mask].sum())
            lo, hi = proportion_interval(k, n)
            counts = {o: int(np.sum(outcomes[mask] == o)) for o in sorted(set(outcomes))}
            levels.append(Level(label, value, n, k, k / n if n else math.nan, lo, hi, counts))
        out[f.name] = levels
    return out


def metric_summary(rows: Sequence[Mapping[str, Any]], names: Sequence[str]
                   ) -> dict[str, dict[str, float]]:
    """min, 5 %, median, 95 %, max and mean of each metric over the runs."""
    out = {}
    for name in names:
        x = np.array([float(r[name]) for r in rows], dtype=float)
        x = x[np.isfinite(x)]
        if not x.size:
            out[name] = {k: math.nan for k in ('min', 'p5', 'median', 'p95', 'max', 'mean')}
            continue
        p5, med, p95 = np.percentile(x, [5, 50, 95])
        out[name] = {'min': float(x.min()), 'p5': float(p5), 'median': float(med),
                     'p95': float(p95), 'max': float(x.max()), 'mean': float(x.mean())}
    return out


def _fmt(x: float) -> str:
    return 'nan' if not math.isfinite(x) else f'{x:.3g}'


def write_report(campaign: Campaign, rows: Sequence[Mapping[str, Any]], out_dir: Path,
                 plots: bool = True) -> dict[str, Any]:
    """Write ``report.md``, ``report.json`` (and plots) for the completed rows.

    :returns: the report as a mapping (what ``report.json`` holds)
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    # failures from the outcome and the campaign's failure kinds (a report of old rows
    # follows the file's current definition)
    rows = [{**r, 'failed': r['outcome'] in campaign.failure} for r in rows]
    n = len(rows)
    k = sum(bool(r['failed']) for r in rows)
    lo, hi = proportion_interval(k, n)
    outcomes = {o: sum(r['outcome'] == o for r in rows)
                for o in ('pass', 'criteria', 'fall', 'spinup')}
    outcome_ci = {o: proportion_interval(c, n) for o, c in outcomes.items()}
    errors = sum(bool(r.get('error')) for r in rows)
    table = failure_table(campaign, rows)
    metrics = metric_summary(rows, campaign.metrics)
    rep: dict[str, Any] = {
        'campaign': campaign.name, 'runs_planned': campaign.runs, 'runs_done': n,
        'errors': errors, 'failure': list(campaign.failure), 'failures': k,
        'failure_rate': k / n if n else math.nan, 'failure_ci95': [lo, hi],
        'outcomes': outcomes, 'outcome_ci95': outcome_ci,
        'factors': {name: [vars(lv) for lv in levels] for name, levels in table.items()},
        'metrics': metrics,
    }
    lines = [f'# Campaign {campaign.name}', '', campaign.description, '',
             f'{n} of {campaign.runs} runs done; failure = {" or ".join(campaign.failure)}: '
             f'{k} ({100 * rep["failure_rate"]:.1f} %, 95 % interval {100 * lo:.1f}-'
             f'{100 * hi:.1f} %)' if n else 'no runs done', '',
             '| outcome | runs | share | 95 % interval |', '|---|---|---|---|']
    for o, c in outcomes.items():
        a, b = outcome_ci[o]
        lines.append(f'| {o} | {c} | {100 * c / n if n else math.nan:.1f} % | '
                     f'{100 * a:.1f}-{100 * b:.1f} % |')
    for name, levels in table.items():
        f = next(x for x in campaign.factors if x.name == name)
        if f.sampling == 'value':
            continue
        lines += ['', f'## Failure rate vs {name} (`{f.target}`)', '',
                  '| level | runs | failures | rate | 95 % interval | outcomes |',
                  '|---|---|---|---|---|---|']
        for lv in levels:
            lines.append(f'| {lv.label} | {lv.runs} | {lv.failures} | '
                         f'{_fmt(100 * lv.rate)} % | {100 * lv.low:.1f}-{100 * lv.high:.1f} % | '
                         + ', '.join(f'{o} {c}' for o, c in lv.outcomes.items() if c) + ' |')
    grid = [f for f in campaign.factors if f.sampling == 'grid']
    if len(grid) >= 2:
        lines += ['', '## Failure rate per grid cell (' + ' x '.join(f.name for f in grid) + ')',
                  '', '| ' + ' | '.join(f.name for f in grid)
                  + ' | runs | failures | rate | 95 % interval |',
                  '|' + '---|' * (len(grid) + 4)]
        cells: dict[tuple[Any, ...], list[bool]] = {}
        for r in rows:
            cells.setdefault(tuple(r[f.name] for f in grid), []).append(bool(r['failed']))
        rep['cells'] = []
        for key in sorted(cells):
            fl = cells[key]
            a, b = proportion_interval(sum(fl), len(fl))
            rep['cells'].append({**{f.name: v for f, v in zip(grid, key)}, 'runs': len(fl),
                                 'failures': sum(fl), 'low': a, 'high': b})
            lines.append('| ' + ' | '.join(str(v) for v in key) + f' | {len(fl)} | {sum(fl)} | '
                         f'{100 * sum(fl) / len(fl):.0f} % | {100 * a:.0f}-{100 * b:.0f} % |')
        lines += _envelope(grid, rows, rep)
    lines += ['', '## Metrics', '', '| metric | unit | min | 5 % | median | 95 % | max |',
              '|---|---|---|---|---|---|---|']
    for name, s in metrics.items():
        lines.append(f'| {name} | {METRICS[name][0]} | ' + ' | '.join(
            _fmt(s[q]) for q in ('min', 'p5', 'median', 'p95', 'max')) + ' |')
    if plots and n:
        rep['plots'] = _plots(campaign, rows, table, out_dir)
        lines += ['', 'Plots: ' + ', '.join(rep['plots'])]
    (out_dir / 'report.md').write_text('\n'.join(lines) + '\n', encoding='utf-8')
    (out_dir / 'report.json').write_text(json.dumps(rep, indent=1, default=str) + '\n',
                                         encoding='utf-8')
    return rep


def _envelope(grid: Sequence[Factor], rows: Sequence[Mapping[str, Any]],
              rep: dict[str, Any]) -> list[str]:
    """Per level of the first grid factor, the largest level of the second one up to which
    no run failed (over every other factor): the recovery envelope, as lines."""
    fx, fy = grid[0], grid[1]
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in fy.values):
        return []
    out = ['', f'Recovery envelope: largest {fy.name} up to which no run failed, per '
           f'{fx.name}:', '', f'| {fx.name} | largest {fy.name} recovered (all runs) | '
           f'first failing {fy.name} |', '|---|---|---|']
    rep['envelope'] = {}
    for x in fx.values:
        best, first = None, None
        for y in sorted(fy.values):
            fl = [bool(r['failed']) for r in rows if r[fx.name] == x and r[fy.name] == y]
            if not fl:
                continue
            if any(fl):
                first = y
                break
            best = y
        rep['envelope'][str(x)] = {'recovered': best, 'first_failure': first}
        out.append(f'| {x} | {best if best is not None else "none"} | '
                   f'{first if first is not None else "none in the grid"} |')
    return out


def _plots(campaign: Campaign, rows: Sequence[Mapping[str, Any]],
           table: Mapping[str, Sequence[Level]], out_dir: Path) -> list[str]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    varied = [f for f in campaign.factors if f.sampling != 'value']
    names: list[str] = []
    if varied:
        fig, axes = plt.subplots(1, len(varied), figsize=(4.0 * len(varied), 3.2), squeeze=False)
        for ax, f in zip(axes[0], varied):
            levels = table[f.name]
            x = np.arange(len(levels))
            rate = np.array([lv.rate for lv in levels]) * 100
            err = np.array([[lv.rate - lv.low, lv.high - lv.rate] for lv in levels]).T * 100
            ax.errorbar(x, rate, yerr=err, fmt='o', capsize=3)
            ax.set_xticks(x, [lv.label for lv in levels], rotation=30, ha='right', fontsize=7)
            ax.set_ylabel('failure rate [%] (95 % CI)')
            ax.set_title(f.name, fontsize=9)
            ax.set_ylim(-2, 102)
        fig.suptitle(f'{campaign.name}: failure = {" or ".join(campaign.failure)}', fontsize=10)
        fig.tight_layout()
        fig.savefig(out_dir / 'failure_rate.png', dpi=110)
        plt.close(fig)
        names.append('failure_rate.png')
    numeric = [f for f in varied if all(isinstance(r[f.name], (int, float))
                                        and not isinstance(r[f.name], bool) for r in rows)]
    if len(numeric) >= 2:
        fx, fy = numeric[0], numeric[1]
        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        colours = {'pass': 'tab:green', 'criteria': 'tab:olive', 'fall': 'tab:red',
                   'spinup': 'tab:purple'}
        for o, c in colours.items():
            pts = [(r[fx.name], r[fy.name]) for r in rows if r['outcome'] == o]
            if pts:
                a = np.array(pts, dtype=float)
                ax.scatter(a[:, 0], a[:, 1], s=14, c=c, label=o)
        ax.set_xlabel(f'{fx.name} ({fx.target})')
        ax.set_ylabel(f'{fy.name} ({fy.target})')
        ax.legend(fontsize=8)
        ax.set_title(f'{campaign.name}: recovery envelope', fontsize=10)
        fig.tight_layout()
        fig.savefig(out_dir / 'envelope.png', dpi=110)
        plt.close(fig)
        names.append('envelope.png')
    return names
