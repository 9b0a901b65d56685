"""Campaign results: the outcome and metrics of one run, and the report over many.

* :func:`run_outcome`: one run's row -- outcome (:data:`~unicycle_scenario.campaign.OUTCOMES`:
  ``spinup`` when ``stop_on_spinup`` and the turntable over-speed flag of the plant
  (``|turntable speed| > plant.turntable_overspeed_limit``) comes before any fall, the run
  then cut at that step as the operator stopped the robot in table 5.1; ``fall``; else
  ``criteria`` when the campaign's criteria fail (:mod:`~unicycle_analysis.recovery`:
  recovered in time after the event, heading bounded), or the scenario's for a campaign
  without criteria; ``pass``), whether it counts as a failure, and every metric of
  :data:`~unicycle_scenario.campaign.METRICS` (recovery time, peak roll and heading error
  after the event included).
* :func:`documented_rows`: the rows as documented (rounded); every report below is
  computed from them, so a page and its rows file re-derive each other exactly.
* :func:`failure_table`: failure rate per factor level (grid and choice values; uniform
  factors in equal-width bins) with the 95 % Clopper-Pearson interval
  (``scipy.stats.binomtest(k, n).proportion_ci(0.95)``, method ``exact``);
  :func:`cell_table`: per combination of levels, the outcomes, the pass rate with its
  interval, recovery time and peak roll; :func:`envelope_lines`: along the envelope's y
  factor, the largest level every run passed and the first with a failure.
* :func:`report_text` (Markdown) and :func:`write_report`: ``report.md``, ``report.json``,
  ``runs.csv`` and the figures (:mod:`~unicycle_analysis.campaign_figures`).

No ROS dependency.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_bag.run_series import RunSeries
from unicycle_scenario.campaign import METRICS, Campaign, CampaignCriteria, Factor
from unicycle_scenario.spec import Scenario

from .metrics import compute_metrics
from .recovery import judge_recovery, recovery
from .verdict import evaluate

__all__ = ['run_outcome', 'RESULT_COLUMNS', 'result_columns', 'Level', 'failure_table',
           'proportion_interval', 'metric_summary', 'write_report', 'read_rows',
           'parse_value', 'documented_columns', 'documented_rows', 'rows_csv',
           'parse_rows_csv', 'Cell', 'cell_table', 'envelope_factors', 'EnvelopeLine',
           'envelope_lines', 'report_text', 'pass_text', 'OUTCOME_LABELS', 'factor_levels',
           'is_numeric']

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
                failure: Sequence[str], criteria: CampaignCriteria | None = None,
                event_time: float = 0.0) -> dict[str, Any]:
    """Outcome, failure flag and metrics of one run (see the module docstring).

    :param series: the run (in-process or from a bag)
    :param scenario: its scenario (criteria, timeline, duration)
    :param stop_on_spinup: cut the run at the first turntable over-speed step
    :param failure: outcomes counted as failures
    :param criteria: the campaign's criteria (:func:`~unicycle_analysis.recovery.judge_recovery`
        after ``event_time``), or ``None``: the scenario's
    :param event_time: the event the campaign's criteria judge the recovery from [s]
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
    band = None
    if criteria is not None and criteria.recovered_roll_deg is not None:
        band = math.radians(criteria.recovered_roll_deg)
    rec = recovery(series, event_time, band)
    if not outcome:
        passed = (not judge_recovery(criteria, rec)) if criteria is not None else \
            evaluate(crit, m, scenario.duration).passed
        outcome = 'pass' if passed else 'criteria'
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
        'recovery_time': rec.recovery_time, 'peak_roll_deg': rec.peak_roll * deg,
        'heading_error_after_deg': rec.heading_error_max * deg,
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


def factor_levels(factor: Factor, values: Sequence[Any]
                  ) -> list[tuple[str, float | str, np.ndarray]]:
    """The levels of ``factor`` over the runs' ``values``: ``(label, value, mask)`` per
    grid or choice value, or per equal-width bin of a uniform factor (value: its centre)."""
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
        for label, value, mask in factor_levels(f, [r[f.name] for r in rows]):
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


def _fmt(x: float, missing: str = 'nan') -> str:
    return missing if not math.isfinite(x) else f'{x:.3g}'


# ---------------------------------------------------------------- documented rows
#: Decimals the documented rows keep: factor values, metrics.  The report is computed
#: from the rounded rows, so the page and its rows re-derive each other exactly.
FACTOR_DIGITS = 4
METRIC_DIGITS = 3
#: How the report names each outcome.
OUTCOME_LABELS = {'pass': 'pass', 'criteria': 'criteria miss', 'fall': 'fall',
                  'spinup': 'spin-up stop'}


def documented_columns(campaign: Campaign) -> list[str]:
    """Columns of a campaign's documented rows: run index, the varied factors, outcome,
    the campaign's metrics."""
    return ['index', *(f.name for f in campaign.factors if f.sampling != 'value'),
            'outcome', *campaign.metrics]


def _round(v: Any, digits: int) -> Any:
    if isinstance(v, float) and not isinstance(v, bool):
        return round(v, digits) if math.isfinite(v) else v
    return v


def documented_rows(campaign: Campaign, rows: Sequence[Mapping[str, Any]]
                    ) -> list[dict[str, Any]]:
    """The rows as documented: :func:`documented_columns` only, floats rounded
    (:data:`FACTOR_DIGITS`, :data:`METRIC_DIGITS`), value factors filled in, sorted by
    index.  What every report is computed from."""
    out = []
    factors = {f.name: f for f in campaign.factors}
    for r in sorted(rows, key=lambda r: int(r['index'])):
        d: dict[str, Any] = {'index': int(r['index'])}
        for f in campaign.factors:
            d[f.name] = f.values[0] if f.sampling == 'value' else _round(r[f.name],
                                                                        FACTOR_DIGITS)
        d['outcome'] = str(r['outcome'])
        d['failed'] = d['outcome'] in campaign.failure
        for m in campaign.metrics:
            d[m] = _round(float(r[m]), METRIC_DIGITS)
        out.append(d)
    assert all(k in factors or k in d for k in documented_columns(campaign) for d in out)
    return out


def rows_csv(campaign: Campaign, rows: Sequence[Mapping[str, Any]]) -> str:
    """The documented rows as CSV text (floats as ``repr``: they read back exactly)."""
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    cols = documented_columns(campaign)
    w.writerow(cols)
    for r in documented_rows(campaign, rows):
        w.writerow([repr(r[c]) if isinstance(r[c], float) else r[c] for c in cols])
    return buf.getvalue()


def parse_rows_csv(campaign: Campaign, text: str) -> list[dict[str, Any]]:
    """Documented rows back from :func:`rows_csv` text (value factors filled in).

    :raises ValueError: for columns that are not the campaign's
    """
    lines = text.splitlines()
    if not lines or lines[0].split(',') != documented_columns(campaign):
        raise ValueError(f'columns {lines[0][:80] if lines else "(empty)"!r} are not '
                         f'{",".join(documented_columns(campaign))!r}')
    out = []
    for r in csv.DictReader(lines):
        d = {k: parse_value(v) for k, v in r.items()}
        for f in campaign.factors:
            if f.sampling == 'value':
                d[f.name] = f.values[0]
        d['outcome'] = str(d['outcome'])
        d['failed'] = d['outcome'] in campaign.failure
        out.append(d)
    return out


# ---------------------------------------------------------------------- cells
@dataclass(frozen=True)
class Cell:
    """The runs of one combination of factor levels.

    :param key: the level labels, one per factor
    :param values: the level values (a uniform factor's bin centre)
    :param runs: runs in the cell
    :param outcomes: runs per outcome
    :param failures: runs counted as failures
    :param passed: runs that pass the campaign's criteria
    :param low: lower end of the 95 % Clopper-Pearson interval of the pass rate
    :param high: its upper end
    :param recovery_time: median and max recovery time of the runs that did not fail [s]
    :param peak_roll: median and max peak roll of the runs that did not fail [deg]
    """

    key: tuple[str, ...]
    values: tuple[float | str, ...]
    runs: int
    outcomes: Mapping[str, int]
    failures: int
    passed: int
    low: float
    high: float
    recovery_time: tuple[float, float]
    peak_roll: tuple[float, float]


def _median_max(x: Sequence[float]) -> tuple[float, float]:
    a = np.array([v for v in x if math.isfinite(v)], dtype=float)
    return (float(np.median(a)), float(a.max())) if a.size else (math.nan, math.nan)


def cell_table(campaign: Campaign, rows: Sequence[Mapping[str, Any]], names: Sequence[str]
               ) -> list[Cell]:
    """One :class:`Cell` per combination of the levels of factors ``names`` (grid and
    choice values, uniform bins), in level order (the last factor fastest); empty cells
    left out."""
    factors = {f.name: f for f in campaign.factors}
    levels = [factor_levels(factors[n], [r[n] for r in rows]) for n in names]
    out = []
    for combo in itertools.product(*levels):
        mask = np.ones(len(rows), dtype=bool)
        for _, _, m in combo:
            mask &= m
        sel = [r for r, keep in zip(rows, mask) if keep]
        if not sel:
            continue
        outcomes = {o: sum(r['outcome'] == o for r in sel) for o in OUTCOME_LABELS}
        passed = outcomes['pass']
        lo, hi = proportion_interval(passed, len(sel))
        kept = [r for r in sel if r['outcome'] not in campaign.failure]
        out.append(Cell(tuple(c[0] for c in combo), tuple(c[1] for c in combo), len(sel),
                        outcomes, sum(bool(r['failed']) for r in sel), passed, lo, hi,
                        _median_max([float(r.get('recovery_time', math.nan)) for r in kept]),
                        _median_max([float(r.get('peak_roll_deg', math.nan)) for r in kept])))
    return out


def envelope_factors(campaign: Campaign) -> tuple[Factor, Factor, Factor | None] | None:
    """The factors of the envelope figure: the campaign's ``envelope``, else the first two
    varied factors and a third grid or choice factor as panels; ``None`` with fewer than
    two varied factors."""
    factors = {f.name: f for f in campaign.factors}
    if campaign.envelope is not None:
        e = campaign.envelope
        return factors[e.x], factors[e.y], factors[e.panels] if e.panels else None
    varied = [f for f in campaign.factors if f.sampling != 'value']
    if len(varied) < 2:
        return None
    third = next((f for f in varied[2:] if f.sampling in ('grid', 'choice')), None)
    return varied[0], varied[1], third


def is_numeric(f: Factor) -> bool:
    """The factor's levels are ordered numbers (uniform, or numeric grid/choice values)."""
    return f.sampling == 'uniform' or all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in f.values)


@dataclass(frozen=True)
class EnvelopeLine:
    """Per level of the envelope's panels and x factors: along y (a numeric grid factor),
    the largest level up to which every run passed, the largest up to which no run
    failed, and the first with a failure (``None``: none such)."""

    panel: str
    x: str
    all_passed: float | None
    no_failure: float | None
    first_failure: float | None


def envelope_lines(campaign: Campaign, rows: Sequence[Mapping[str, Any]]
                   ) -> list[EnvelopeLine]:
    """The recovery envelope along the envelope's y factor (empty unless y is a numeric
    grid factor)."""
    ef = envelope_factors(campaign)
    if ef is None or ef[1].sampling != 'grid' or not is_numeric(ef[1]):
        return []
    fx, fy, fp = ef
    names = ([fp.name] if fp else []) + [fx.name, fy.name]
    cells = cell_table(campaign, rows, names)
    out = []
    groups: dict[tuple[str, ...], list[Cell]] = {}
    for c in cells:
        groups.setdefault(c.key[:-1], []).append(c)
    for key, col in groups.items():
        col = sorted(col, key=lambda c: float(c.values[-1]))
        all_passed = no_failure = first = None
        passing = True
        for c in col:
            y = float(c.values[-1])
            passing = passing and c.passed == c.runs
            if passing:
                all_passed = y
            if c.failures:
                first = y
                break
            no_failure = y
        out.append(EnvelopeLine(key[0] if fp else '', key[-1], all_passed, no_failure, first))
    return out


# ---------------------------------------------------------------------- report text
def _pct(k: int, n: int) -> str:
    lo, hi = proportion_interval(k, n)
    return f'{k} of {n} ({100 * k / n:.0f} %, {100 * lo:.0f}–{100 * hi:.0f} %)' if n else '—'


def _num(v: float | None) -> str:
    return 'none' if v is None else f'{v:g}'


def pass_text(campaign: Campaign) -> str:
    """What a pass of ``campaign`` is, in words."""
    if campaign.criteria is None:
        return "the base scenario's criteria"
    return campaign.criteria.text() + (', no spin-up stop' if campaign.stop_on_spinup else '')


def report_text(campaign: Campaign, rows: Sequence[Mapping[str, Any]],
                figures: Mapping[str, str] | None = None, notes: Sequence[str] = (),
                runs_file: str | None = None) -> str:
    """The report of documented rows (:func:`documented_rows`) as Markdown (no title).

    Deterministic: the same rows give the same text.

    :param figures: figure kind (``envelope``, ``failure_rate``) -> file name to link
    :param notes: sentences placed after the criteria (e.g. the compensator in force)
    :param runs_file: the file of every run, linked at the end
    """
    figures = figures or {}
    n = len(rows)
    fail_kinds = ' or '.join(OUTCOME_LABELS[o] for o in campaign.failure)
    k = sum(bool(r['failed']) for r in rows)
    outcomes = {o: sum(r['outcome'] == o for r in rows) for o in OUTCOME_LABELS}
    lines = [campaign.description, '',
             f'**A pass:** {pass_text(campaign)} '
             f'(`{campaign.base_path.name}`). **A failure:** {fail_kinds}. '
             + ' '.join(notes), '',
             f'{n} of {campaign.runs} runs: {_pct(k, n)} failures (95 % Clopper–Pearson '
             'interval).', '',
              '| outcome | runs | share | 95 % interval |', '|---|---|---|---|']
    for o, c in outcomes.items():
        lo, hi = proportion_interval(c, n)
        lines.append(f'| {OUTCOME_LABELS[o]} | {c} | {100 * c / n if n else math.nan:.1f} % '
                     f'| {100 * lo:.1f}–{100 * hi:.1f} % |')
    lines += _thesis_lines(campaign, rows)
    ef = envelope_factors(campaign)
    if ef is not None:
        fx, fy, fp = ef
        lines += ['', '## Recovery envelope', '']
        if 'envelope' in figures:
            lines += [f'![{campaign.name}: pass rate per cell of {fx.name} × {fy.name}'
                      + (f', one panel per {fp.name}' if fp else '') + f']({figures["envelope"]})',
                      '',
                      f'*Each square is one cell ({fx.name} × {fy.name}'
                      + (f', a panel per {fp.name}' if fp else '') + '): its colour the share '
                      'of runs that pass, its text passes of runs and the 95 % Clopper–Pearson '
                      'interval of the pass rate; the black line the first level of '
                      f'{fy.name} with a {fail_kinds}.*', '']
        env = envelope_lines(campaign, rows)
        if env:
            lines += [('| ' + (f'{fp.label} | ' if fp else '') + f'{fx.label} | largest '
                       f'{fy.label} every run passed | largest {fy.name} without a '
                       f'{fail_kinds} | first {fy.name} with a {fail_kinds} |'),
                      '|' + '---|' * (5 if fp else 4)]
            for e in env:
                first = 'none in the grid' if e.first_failure is None else _num(e.first_failure)
                lines.append('| ' + (f'{e.panel} | ' if fp else '') + f'{e.x} | '
                             f'{_num(e.all_passed)} | {_num(e.no_failure)} | {first} |')
        names = ([fp.name] if fp else []) + [fx.name, fy.name]
        labels = ([fp.label] if fp else []) + [fx.label, fy.label]
        lines += ['', '### Per cell', '',
                  '| ' + ' | '.join(labels) + ' | runs | pass | criteria miss | fall | '
                  'pass rate (95 % interval) | recovery time median / max [s] | '
                  'peak roll median / max [deg] |', '|' + '---|' * (len(names) + 7)]
        for c in cell_table(campaign, rows, names):
            lines.append('| ' + ' | '.join(c.key) + f' | {c.runs} | {c.passed} | '
                         f'{c.outcomes["criteria"]} | {c.outcomes["fall"] + c.outcomes["spinup"]}'
                         f' | {100 * c.passed / c.runs:.0f} % ({100 * c.low:.0f}–'
                         f'{100 * c.high:.0f} %) | {_fmt(c.recovery_time[0], "—")} / '
                         f'{_fmt(c.recovery_time[1], "—")} | {_fmt(c.peak_roll[0], "—")} / '
                         f'{_fmt(c.peak_roll[1], "—")} |')
    table = failure_table(campaign, rows)
    lines += ['', '## Failure rate per factor', '']
    if 'failure_rate' in figures:
        lines += [f'![{campaign.name}: failure rate per level of each factor]'
                  f'({figures["failure_rate"]})', '']
    for name, levels in table.items():
        f = next(x for x in campaign.factors if x.name == name)
        if f.sampling == 'value':
            continue
        lines += [f'**{f.label}** (`{f.target}`)', '',
                  '| level | runs | failures | rate | 95 % interval | outcomes |',
                  '|---|---|---|---|---|---|']
        for lv in levels:
            lines.append(f'| {lv.label} | {lv.runs} | {lv.failures} | '
                         f'{_fmt(100 * lv.rate)} % | {100 * lv.low:.1f}–{100 * lv.high:.1f} % | '
                         + ', '.join(f'{OUTCOME_LABELS[o]} {c}' for o, c in lv.outcomes.items()
                                     if c) + ' |')
        lines.append('')
    lines += ['## Metrics', '', '| metric | unit | min | 5 % | median | 95 % | max |',
              '|---|---|---|---|---|---|---|']
    for name, sm in metric_summary(rows, campaign.metrics).items():
        lines.append(f'| {name} | {METRICS[name][0]} | ' + ' | '.join(
            _fmt(sm[q]) for q in ('min', 'p5', 'median', 'p95', 'max')) + ' |')
    lines += ['', 'Metrics: ' + '; '.join(f'`{m}` {METRICS[m][1]}' for m in campaign.metrics)
              + '.']
    if runs_file:
        lines += ['', f'Every run (index, factors, outcome, metrics): [{runs_file}]({runs_file}).']
    return '\n'.join(lines) + '\n'


def _thesis_lines(campaign: Campaign, rows: Sequence[Mapping[str, Any]]) -> list[str]:
    th = campaign.thesis
    lines = ['', '## The thesis beside ours', '']
    if th is None:
        return lines + ['The thesis reports no such experiment.']
    lines.append(f'The thesis ({th.source}): "{th.says}".')
    if th.outcomes is not None and th.runs is not None:
        n = len(rows)
        lines += ['', '| outcome | thesis (real robot) | ours |', '|---|---|---|']
        for o, c in th.outcomes.items():
            ours = sum(r['outcome'] == o for r in rows)
            lines.append(f'| {OUTCOME_LABELS[o]} | {_pct(c, th.runs)} | {_pct(ours, n)} |')
    if th.band is not None:
        name, lo, hi = th.band
        env = envelope_lines(campaign, rows)
        ef = envelope_factors(campaign)
        if ef is not None and ef[1].name == name and env:
            fail = ' or '.join(OUTCOME_LABELS[o] for o in campaign.failure)
            lines += ['', f'Ours, the largest {name} without a {fail} in any run, against the '
                      f'thesis\'s {lo:g}–{hi:g}: ' + ', '.join(
                          (f'{e.panel} / ' if e.panel else '') + f'{_num(e.no_failure)} at '
                          f'{ef[0].name} {e.x}' + (' (inside)' if e.no_failure is not None
                                                   and lo <= e.no_failure <= hi else '')
                          for e in env) + '.']
    return lines


def write_report(campaign: Campaign, rows: Sequence[Mapping[str, Any]], out_dir: Path,
                 plots: bool = True, prefix: str = '', notes: Sequence[str] = ()
                 ) -> dict[str, Any]:
    """Write ``report.md``, ``report.json``, the documented rows ``<prefix>runs.csv`` and
    the plots (``<prefix>envelope.png``, ``<prefix>failure_rate.png``) for the completed
    rows.  The report is computed from the documented (rounded) rows.

    :returns: the report as a mapping (what ``report.json`` holds)
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = documented_rows(campaign, rows)
    n = len(rows)
    k = sum(bool(r['failed']) for r in rows)
    lo, hi = proportion_interval(k, n)
    outcomes = {o: sum(r['outcome'] == o for r in rows) for o in OUTCOME_LABELS}
    table = failure_table(campaign, rows)
    rep: dict[str, Any] = {
        'campaign': campaign.name, 'runs_planned': campaign.runs, 'runs_done': n,
        'failure': list(campaign.failure), 'failures': k,
        'failure_rate': k / n if n else math.nan, 'failure_ci95': [lo, hi],
        'outcomes': outcomes,
        'outcome_ci95': {o: proportion_interval(c, n) for o, c in outcomes.items()},
        'factors': {name: [vars(lv) for lv in levels] for name, levels in table.items()},
        'metrics': metric_summary(rows, campaign.metrics),
        'envelope': [vars(e) for e in envelope_lines(campaign, rows)],
    }
    figures: dict[str, str] = {}
    if plots and n:
        from .campaign_figures import save_figures
        figures = save_figures(campaign, rows, out_dir, prefix)
        rep['plots'] = sorted(figures.values())
    runs_file = f'{prefix}runs.csv'
    (out_dir / runs_file).write_text(rows_csv(campaign, rows), encoding='utf-8')
    text = report_text(campaign, rows, figures, notes, runs_file)
    (out_dir / 'report.md').write_text(f'# Campaign {campaign.name}\n\n' + text,
                                       encoding='utf-8')
    (out_dir / 'report.json').write_text(json.dumps(rep, indent=1, default=str) + '\n',
                                         encoding='utf-8')
    rep['text'] = text
    return rep
