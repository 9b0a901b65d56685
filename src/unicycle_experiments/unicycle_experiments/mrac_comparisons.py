"""Options of the MRAC laws compared on the plant: the gain, the regressor dead band, P.

Each :class:`Comparison` runs one compensator variant
(:data:`unicycle_experiments.friction_eval.VARIANTS`) on a few scenarios and seeds, once per
setting (``friction.*`` values on top of the variant), and tabulates per setting and
scenario the median and range over the seeds of: the Coulomb estimate's minimum and mean
[N*m], the roll RMS [deg], the heading error max once settled [deg], the yaw-rate limit
cycle [deg/s] and the chatter [1/s] (:mod:`unicycle_analysis.friction_metrics`), and the
falls.

* ``gain`` -- ``friction.mrac.gain`` of the default law against the discrete limit;
* ``drift_gain`` -- the same on the fig 3.13 run, unbounded: its negative excursions and
  where the estimate escapes to its clamp;
* ``drift_bias`` -- the fig 3.13 run with the yaw gyro's bias off, as configured, and as
  fig 3.12's (``robot.*`` values go to the plant);
* ``dead_band`` -- ``friction.mrac.regressor_dead_band``: the gyro's bias and noise decide
  sgn(psidot_meas) near psidot = 0; no adaptation inside the band;
* ``lateral_p`` -- ``mrac_lateral`` with the diagonal P (P33 = 1/n_t: the yaw law), with
  P33 of eq 3.59 alone, and with the whole third row of P (eq 3.59, 3.61).

Command: ``python -m unicycle_experiments.mrac_comparisons [--write-docs] [--jobs N]``
prints the tables or writes them into docs/results/chapter3.md; :func:`check_block`
re-runs them (``fast``: seed 1 only, which must lie within each documented range).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_model.lateral import lateral_coefficients

from .doc_blocks import write_block
from .friction_eval import run_case
from .mrac_analysis import lyapunov_p, robot_params

__all__ = ['Comparison', 'COMPARISONS', 'run_comparison', 'block_text', 'check_block', 'main']

DEG = math.pi / 180.0
DOC_PAGE = Path('docs') / 'results' / 'chapter3.md'
SEEDS = (1, 2, 3)


@dataclass(frozen=True)
class Comparison:
    """One option compared.

    :param name: block name
    :param variant: the compensator variant (friction_eval label)
    :param scenarios: scenario names
    :param settings: label -> ``friction.*`` (compensator) or ``robot.*`` (plant) values
    :param scenario_extra: scenario -> ``friction.*`` values for that scenario only
    """

    name: str
    variant: str
    scenarios: tuple[str, ...]
    settings: Mapping[str, Mapping[str, Any]]
    scenario_extra: Mapping[str, Mapping[str, Any]] | None = None


def _p_settings() -> dict[str, dict[str, Any]]:
    robot = robot_params()
    n_t = lateral_coefficients(robot).n_t
    row = lyapunov_p(4.0, robot, 3)[2]
    return {'P diagonal, P33 = 1/n_t (= mrac_yaw)': {'friction.mrac.lateral_p33': 1.0 / n_t},
            f'P33 of eq 3.59 alone ({row[2]:.3g})': {'friction.mrac.lateral_p33': row[2]},
            'third row of P (eq 3.59, 4 rad/s)': {'friction.mrac.lateral_p31': row[0],
                                                  'friction.mrac.lateral_p32': row[1],
                                                  'friction.mrac.lateral_p33': row[2]}}


def comparisons() -> dict[str, Comparison]:
    """The comparisons, by block name."""
    out = (
        Comparison('gain', 'mrac_turntable_all', ('default', 'speed_steps',
                                                  'surface_transition'),
                   {f'γ = {g:g}': {'friction.mrac.gain': g} for g in (0.2, 0.5, 2.0, 5.0)}),
        Comparison('drift_gain', 'mrac_unbounded', ('fig3_13_parameter_drift',),
                   {f'γ = {g:g}': {'friction.mrac.gain': g} for g in (2.0, 5.0, 8.0, 12.0,
                                                                      20.0)}),
        Comparison('drift_bias', 'mrac_unbounded', ('fig3_13_parameter_drift',),
                   {f'bias {b * 1000:g} mrad/s, walk {w * 1000:g} mrad/s/√s': {
                       'robot.sensors.yaw_gyro_bias_initial': b,
                       'robot.sensors.yaw_gyro_bias_walk': w}
                    for b, w in ((0.0, 0.0), (0.002, 0.0005), (0.01, 0.002))}),
        Comparison('dead_band', 'mrac_turntable_all', ('default', 'straight'),
                   {f'{b * 1000:g} mrad/s': {'friction.mrac.regressor_dead_band': b}
                    for b in (0.0, 0.01, 0.03)}),
        Comparison('dead_band_drift', 'mrac_unbounded', ('fig3_13_parameter_drift',),
                   {f'{b * 1000:g} mrad/s': {'friction.mrac.regressor_dead_band': b}
                    for b in (0.0, 0.01, 0.03)}),
        Comparison('lateral_p', 'mrac_lateral_all', ('default', 'speed_steps',
                                                     'surface_transition'), _p_settings()),
    )
    return {c.name: c for c in out}


#: Block names (the comparisons are built on demand: P needs the robot's parameters).
COMPARISONS = ('gain', 'drift_gain', 'drift_bias', 'dead_band', 'dead_band_drift',
               'lateral_p')

_COLUMNS = ('falls', 'ĉ min [N·m]', 'ĉ mean [N·m]', 'roll RMS [°]', 'heading err max [°]',
            'yaw-rate limit cycle [°/s]', 'chatter [1/s]')


def _job(job: tuple[str, str, str, int, tuple[tuple[str, Any], ...]]) -> tuple[float, ...]:
    _, scenario, variant, seed, values = job
    extra: dict[str, dict[str, Any]] = {}
    for name, value in values:       # friction.* to the compensator, robot.* to the plant
        node = 'friction_compensator' if name.startswith('friction.') else 'plant'
        extra.setdefault(node, {})[name] = value
    case = run_case(scenario, variant, seed, extra=extra)
    try:
        est = case.parameter('c')
    except KeyError:
        est = np.full(case.series.steps, math.nan)
    m = case.metrics
    finite = est[np.isfinite(est)]
    return (float(m.fell), float(np.min(finite)) if finite.size else math.nan,
            float(np.mean(finite)) if finite.size else math.nan, m.rms_roll / DEG,
            m.heading_error_max / DEG, m.limit_cycle / DEG, m.chatter)


def run_comparison(comp: Comparison, seeds: Sequence[int] = SEEDS, jobs: int = 1
                   ) -> dict[tuple[str, str], list[tuple[float, ...]]]:
    """Run every setting x scenario x seed: ``{(setting, scenario): [metrics per seed]}``
    (metrics in the order of the table's columns)."""
    work = []
    for label, values in comp.settings.items():
        for sc in comp.scenarios:
            extra = dict(values) | dict((comp.scenario_extra or {}).get(sc, {}))
            for seed in seeds:
                work.append((label, sc, comp.variant, seed, tuple(sorted(extra.items()))))
    if jobs > 1:
        with multiprocessing.get_context('spawn').Pool(jobs) as pool:
            results = pool.map(_job, work)
    else:
        results = [_job(w) for w in work]
    out: dict[tuple[str, str], list[tuple[float, ...]]] = {}
    for w, r in zip(work, results):
        out.setdefault((w[0], w[1]), []).append(r)
    return out


def _cell(values: Sequence[float], falls: bool = False) -> str:
    v = np.asarray(values, dtype=float)
    if falls:
        return f'{int(np.sum(v))}/{v.size}'
    v = v[np.isfinite(v)]
    if not v.size:
        return '–'
    return f'{np.median(v):.2f} ({np.min(v):.2f}–{np.max(v):.2f})'


def _table(comp: Comparison, runs: Mapping[tuple[str, str], list[tuple[float, ...]]],
           seeds: Sequence[int]) -> str:
    lines = [f'`{comp.variant}`, seeds {seeds[0]}–{seeds[-1]}: median (min–max).', '',
             '| setting | scenario | ' + ' | '.join(_COLUMNS) + ' |',
             '|---|---|' + '---:|' * len(_COLUMNS)]
    for label in comp.settings:
        for sc in comp.scenarios:
            rows = runs[(label, sc)]
            cells = [_cell([r[i] for r in rows], falls=i == 0) for i in range(len(_COLUMNS))]
            lines.append(f'| {label} | {sc} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines) + '\n'


def block_text(name: str, jobs: int = 1) -> str:
    """The body of block ``name`` (one of :data:`COMPARISONS`), all seeds run."""
    comp = comparisons()[name]
    return _table(comp, run_comparison(comp, SEEDS, jobs), SEEDS)


_RANGE = re.compile(r'^(?P<med>-?[\d.]+) \((?P<lo>-?[\d.]+)–(?P<hi>-?[\d.]+)\)$')


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-run comparison ``name`` and compare with the documented ``body``.

    ``fast=False``: all seeds, the text must be identical (the runs are deterministic).
    ``fast=True``: seed 1 only; each of its values must lie within the documented range
    of its cell (rounded to the printed 2 decimals), its falls within the documented count.
    """
    where = f'{DOC_PAGE}: block unicycle_experiments.mrac_comparisons:{name}'
    if name not in COMPARISONS:
        return [f'{where}: unknown block']
    comp = comparisons()[name]
    if not fast:
        derived = _table(comp, run_comparison(comp, SEEDS), SEEDS)
        if derived.strip() == body.strip():
            return []
        return [f'{where}: documented {a!r}, derived {b!r}'
                for a, b in zip(body.strip().splitlines(), derived.strip().splitlines())
                if a != b] or [f'{where}: documented and derived differ in length']
    runs = run_comparison(comp, (1,))
    documented = {}
    for line in body.splitlines():
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) == 2 + len(_COLUMNS) and cells[1] in comp.scenarios:
            documented[(cells[0], cells[1])] = cells[2:]
    problems = []
    for key, rows in runs.items():
        if key not in documented:
            problems.append(f'{where}: row {key} not documented')
            continue
        for i, (col, cell) in enumerate(zip(_COLUMNS, documented[key])):
            value = rows[0][i]
            if i == 0:
                if value > float(cell.split('/')[0]):
                    problems.append(f'{where}: {key} {col}: documented {cell}, seed 1 fell')
                continue
            m = _RANGE.match(cell)
            if m is None:
                if math.isfinite(value):
                    problems.append(f'{where}: {key} {col}: documented {cell!r}, '
                                    f'derived seed 1 {value:.2f}')
                continue
            lo, hi = float(m['lo']) - 0.005, float(m['hi']) + 0.005
            if not lo <= value <= hi:
                problems.append(f'{where}: {key} {col}: documented {cell}, derived seed 1 '
                                f'{value:.2f} outside the range')
    return problems


def main(argv: Sequence[str] | None = None) -> int:
    """Print the comparisons, or write them into docs/results/chapter3.md."""
    ap = argparse.ArgumentParser(prog='mrac_comparisons', description=__doc__.splitlines()[0])
    ap.add_argument('--only', nargs='+', choices=COMPARISONS, default=list(COMPARISONS))
    ap.add_argument('--jobs', type=int, default=1)
    ap.add_argument('--write-docs', action='store_true')
    ap.add_argument('--root', type=Path, default=Path('.'))
    args = ap.parse_args(argv)
    for name in args.only:
        text = block_text(name, args.jobs)
        if args.write_docs:
            write_block(args.root / DOC_PAGE, f'unicycle_experiments.mrac_comparisons:{name}',
                        text)
        print(f'## {name}\n{text}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
