"""Chapter-3 evaluation: friction compensators × scenarios × seeds, in process.

* :data:`VARIANTS` -- the compared compensators: a label and the ``friction.*`` values that
  select it (``friction.method`` and, for the MRAC family, its fixes as switches);
  :func:`available_variants` keeps those whose law is registered.
* :func:`run_case` -- one scenario run with one variant and seed through the in-process
  runner (:func:`unicycle_sim.inprocess.run_inprocess`; the variant goes in as the
  scenario's ``parameters`` section, so the graph runner gets the same values from
  :func:`unicycle_scenario.run_params.graph_node_params`), with the series, the
  compensator's adapted parameters, the table's figures and the scenario's verdict.
* ``friction_table`` (console script, :func:`main`) -- the comparison table of the
  chapter-3 compensators: methods × scenarios × seeds, at most two worker processes,
  written as Markdown and CSV.

Units: SI in the data, degrees in the printed table.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import multiprocessing
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_analysis.friction_metrics import FrictionMetrics, friction_metrics
from unicycle_analysis.metrics import compute_metrics
from unicycle_analysis.verdict import Verdict, evaluate
from unicycle_bag.run_series import RunSeries
from unicycle_friction.law import law_names
from unicycle_model.config import node_parameters
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import Scenario, resolve_scenario
from unicycle_scenario.topics import NAMESPACE
from unicycle_sim.inprocess import run_inprocess

__all__ = ['Variant', 'VARIANTS', 'available_variants', 'with_variant', 'Case', 'run_case',
           'TABLE_SCENARIOS', 'table_rows', 'format_table', 'main']

DEG = math.pi / 180.0


@dataclass(frozen=True)
class Variant:
    """One compared compensator.

    :param label: name in tables and figures
    :param params: ``friction.*`` values (flat, dotted) that select it
    :param doc: what it is (equations)
    """

    label: str
    params: Mapping[str, Any]
    doc: str = ''

    @property
    def method(self) -> str:
        """Its ``friction.method``."""
        return str(self.params['friction.method'])


def _v(label: str, doc: str, **params: Any) -> Variant:
    return Variant(label, {f'friction.{k}': v for k, v in params.items()}, doc)


#: The compared compensators, by label (table rows in this order).
VARIANTS: dict[str, Variant] = {v.label: v for v in (
    # the turntable layer is a chapter-3 fix: off for the laws before it (explicit, so that
    # friction.yaml's default never leaks into a row)
    _v('none', 'no compensation: Gamma = Gamma_gs', method='none', turntable_model=False),
    _v('baseline', 'fixed Coulomb cancellation, eq 2.14, C = 1.25 N*m', method='baseline',
       turntable_model=False),
    _v('nn', 'neural network trained on line on the eq 3.12 teacher, eq 3.23-3.27; the '
       'shipped pre-trained weights (inputs include Gamma_gs)', method='nn',
       turntable_model=False),
    _v('nn_fig3_9', 'the same network with the thesis\'s pruned inputs of fig 3.9 (yaw rate, '
       'wheel speed), pre-trained weights', method='nn', turntable_model=False,
       nn_weights_file='friction_nn_weights_fig3_9.yaml'),
)}


def _mrac(label: str, doc: str, method: str = 'mrac_yaw', *, reset: int = 1,
          bound: bool = True, structure: str = 'coulomb', dither: bool = False,
          nominal: bool = False, turntable: bool = False) -> Variant:
    """An MRAC variant with every switch of the five fixes given explicitly (so that the
    defaults of config/friction.yaml never leak into a figure)."""
    return Variant(label, {'friction.method': method, 'friction.turntable_model': turntable,
                           'friction.mrac.reset_every': reset, 'friction.mrac.bound': bound,
                           'friction.mrac.structure': structure,
                           'friction.mrac.dither': dither, 'friction.mrac.dither_a': 0.0,
                           'friction.mrac.dither_beta': 1.0, 'friction.mrac.nominal': nominal},
                   doc)


#: The MRAC family (eq 3.37-3.124), one variant per figure's law plus the full set.
VARIANTS.update({v.label: v for v in (
    _mrac('mrac_raw', 'MRAC yaw, eq 3.112 as derived: no reset, unbounded, Coulomb',
          reset=0, bound=False),
    _mrac('mrac_no_reset', 'MRAC yaw, bounded, reference model never reset (fig 3.12)',
          reset=0),
    _mrac('mrac_unbounded', 'MRAC yaw, error reset z = 1, c-hat unbounded (fig 3.13)',
          bound=False),
    _mrac('mrac_coulomb', 'MRAC yaw, reset z = 1, c-hat >= 0, Coulomb, eq 3.112 '
          '(fig 3.14, 3.15a, 3.17, 3.18a)'),
    _mrac('mrac_papadopoulos', 'as mrac_coulomb with the Papadopoulos structure eq 3.108 '
          '(fig 3.15b)', structure='papadopoulos'),
    _mrac('mrac_dither', 'as mrac_coulomb with adaptive dither eq 3.114, a = 0, beta = 1 '
          '(fig 3.16)', dither=True),
    _mrac('mrac_nominal', 'as mrac_coulomb, nominal 5.5/Omega + adapted error eq 3.123 '
          '(fig 3.18b)', nominal=True),
    _mrac('mrac_all', 'MRAC yaw, all five fixes (reset, bound, Coulomb, dither, nominal) '
          '+ turntable model (fig 3.6-3.7): where ch 3 ends', dither=True, nominal=True,
          turntable=True),
    _mrac('mrac_lateral_all', 'MRAC on the full lateral model (eq 3.48-3.69), all fixes '
          '+ turntable model', 'mrac_lateral', dither=True, nominal=True, turntable=True),
    _mrac('mrac_turntable_all', 'MRAC with turntable dynamics (eq 3.70-3.88), all fixes '
          '+ turntable model', 'mrac_turntable', dither=True, nominal=True, turntable=True),
)})


def available_variants(labels: Sequence[str] | None = None) -> list[Variant]:
    """The variants (default: all of :data:`VARIANTS`) whose law is registered and whose
    ``friction.*`` names are in the params files (a figure never runs on a half-merged law).

    :raises KeyError: for a label that is not in :data:`VARIANTS`, naming the known ones.
    """
    if labels is None:
        labels = list(VARIANTS)
    unknown = [x for x in labels if x not in VARIANTS]
    if unknown:
        raise KeyError(f'unknown variant(s) {", ".join(unknown)}; known: {", ".join(VARIANTS)}')
    registered = set(law_names())
    known = node_parameters(default_params_files(), f'{NAMESPACE}/friction_compensator')
    return [VARIANTS[x] for x in labels if VARIANTS[x].method in registered
            and all(k in known for k in VARIANTS[x].params)]


def with_variant(scenario: Scenario, variant: Variant, seed: int | None = None,
                 extra: Mapping[str, Mapping[str, Any]] | None = None) -> Scenario:
    """``scenario`` with the variant's ``friction.*`` values in its ``parameters`` section
    (after the scenario's own compensator values), ``seed`` and further node values
    ``extra`` (``{node: {name: value}}``) applied."""
    node_params = {n: dict(p) for n, p in scenario.node_params.items()}
    node_params.setdefault('friction_compensator', {}).update(variant.params)
    for node, flat in (extra or {}).items():
        node_params.setdefault(node, {}).update(flat)
    return dataclasses.replace(scenario, node_params=node_params,
                               seed=scenario.seed if seed is None else int(seed))


@dataclass(frozen=True)
class Case:
    """One evaluated run.

    :param scenario: the scenario as run (variant and seed applied)
    :param variant: the compensator
    :param series: its time histories
    :param parameter_names: names of the compensator's adapted parameters
    :param parameters: their values, one row per step (shape steps × len(names))
    :param metrics: the table's figures
    :param verdict: the scenario's own criteria
    :param wall_time: wall-clock time of the run [s]
    """

    scenario: Scenario
    variant: Variant
    series: RunSeries
    parameter_names: tuple[str, ...]
    parameters: np.ndarray
    metrics: FrictionMetrics
    verdict: Verdict
    wall_time: float = 0.0

    def parameter(self, name_start: str) -> np.ndarray:
        """The series of the adapted parameter whose name starts with ``name_start``.

        :raises KeyError: naming the parameters the law has.
        """
        for i, n in enumerate(self.parameter_names):
            if n.startswith(name_start):
                return self.parameters[:, i]
        raise KeyError(f'{self.variant.label}: no parameter {name_start!r}; it has '
                       f'{", ".join(self.parameter_names) or "none"}')


def run_case(scenario: Scenario | str, variant: Variant | str, seed: int | None = None,
             files: Sequence[str | Path] | None = None,
             extra: Mapping[str, Mapping[str, Any]] | None = None,
             duration: float | None = None) -> Case:
    """Run ``scenario`` with ``variant`` in process and evaluate it.

    :param scenario: a scenario or its name / path
    :param variant: a :class:`Variant` or its label in :data:`VARIANTS`
    :param seed: the seed (default: the scenario's)
    :param files: params files (default: the workspace's)
    :param extra: further node values ``{node: {name: value}}``
    :param duration: shorter run [s] (default: the scenario's)
    """
    sc = resolve_scenario(scenario) if isinstance(scenario, str) else scenario
    var = VARIANTS[variant] if isinstance(variant, str) else variant
    sc = with_variant(sc, var, seed, extra)
    if duration is not None:
        sc = dataclasses.replace(sc, duration=float(duration))
    run = run_inprocess(list(files) if files is not None else default_params_files(), sc)
    series = run.series()
    crit = sc.criteria
    unsettled = sc.timeline.unsettled_intervals(crit.settling_time, sc.duration)
    verdict = evaluate(crit, compute_metrics(series, crit.settling_time, unsettled),
                       sc.duration)
    width = len(run.friction_parameter_names)
    params = np.full((len(run.friction_parameters), width), math.nan)
    for k, p in enumerate(run.friction_parameters):
        if len(p) == width:
            params[k] = p
    return Case(sc, var, series, tuple(run.friction_parameter_names), params,
                friction_metrics(series, crit.settling_time, unsettled), verdict,
                run.wall_time)


# ------------------------------------------------------------------ the comparison table

#: Scenarios of the comparison table.
TABLE_SCENARIOS = ('default', 'straight', 'speed_steps', 'surface_transition', 'push',
                   'high_speed')


@dataclass(frozen=True)
class TableRow:
    """One run of the table (one CSV line)."""

    method: str
    scenario: str
    seed: int
    fell: bool
    fall_time: float
    passed: bool
    rms_roll_deg: float
    max_abs_roll_deg: float
    heading_error_max_deg: float
    heading_error_rms_deg: float
    limit_cycle_deg_s: float
    chatter_per_s: float
    reasons: str = ''


def _table_job(job: tuple[str, str, int]) -> TableRow:
    scenario, label, seed = job
    case = run_case(scenario, label, seed)
    m = case.metrics
    return TableRow(label, scenario, seed, m.fell,
                    m.fall_time if m.fall_time is not None else math.nan,
                    case.verdict.passed, m.rms_roll / DEG, m.max_abs_roll / DEG,
                    m.heading_error_max / DEG, m.heading_error_rms / DEG,
                    m.limit_cycle / DEG, m.chatter, '; '.join(case.verdict.reasons))


def table_rows(labels: Sequence[str], scenarios: Sequence[str], seeds: Sequence[int],
               jobs: int = 2) -> list[TableRow]:
    """Run every (variant, scenario, seed); at most ``jobs`` (1 or 2) worker processes."""
    work = [(s, label, seed) for label in labels for s in scenarios for seed in seeds]
    jobs = max(1, min(2, int(jobs)))
    if jobs == 1:
        return [_table_job(w) for w in work]
    with multiprocessing.get_context('spawn').Pool(jobs) as pool:
        return pool.map(_table_job, work, chunksize=1)


def _mean(xs: Sequence[float]) -> float:
    v = [x for x in xs if math.isfinite(x)]
    return sum(v) / len(v) if v else math.nan


def _f(x: float, fmt: str) -> str:
    """``x`` formatted, ``–`` when not finite (every run fell before it was judged)."""
    return format(x, fmt) if math.isfinite(x) else '–'


def format_table(rows: Sequence[TableRow]) -> str:
    """The Markdown table: one line per (method, scenario); means over seeds (falls and
    passes counted; heading error max as median and worst; ``–``: no run was judged,
    e.g. every one fell before its settling time)."""
    out = ['| method | scenario | falls | criteria passed | roll RMS [deg] | heading err '
           'max [deg] median / worst | heading err RMS [deg] | yaw-rate limit cycle '
           '[deg/s] | chatter [1/s] |',
           '|---|---|---:|---:|---:|---:|---:|---:|---:|']
    keys: list[tuple[str, str]] = []
    for r in rows:
        if (r.method, r.scenario) not in keys:
            keys.append((r.method, r.scenario))
    for method, scenario in keys:
        rs = [r for r in rows if r.method == method and r.scenario == scenario]
        n = len(rs)
        hmax = [r.heading_error_max_deg for r in rs if math.isfinite(r.heading_error_max_deg)]
        hmed = float(np.median(hmax)) if hmax else math.nan
        hworst = max(hmax) if hmax else math.nan
        out.append(
            f'| {method} | {scenario} | {sum(r.fell for r in rs)}/{n} | '
            f'{sum(r.passed for r in rs)}/{n} | {_f(_mean([r.rms_roll_deg for r in rs]), ".2f")} | '
            f'{_f(hmed, ".1f")} / {_f(hworst, ".1f")} | '
            f'{_f(_mean([r.heading_error_rms_deg for r in rs]), ".1f")} | '
            f'{_f(_mean([r.limit_cycle_deg_s for r in rs]), ".1f")} | '
            f'{_f(_mean([r.chatter_per_s for r in rs]), ".1f")} |')
    return '\n'.join(out)


def read_csv(path: Path) -> list[TableRow]:
    """Rows written by :func:`write_csv` (to re-format a table without re-running it)."""
    out = []
    with open(path, newline='', encoding='utf-8') as fh:
        for rec in csv.DictReader(fh):
            kw: dict[str, Any] = {}
            for f in dataclasses.fields(TableRow):
                v = rec[f.name]
                kw[f.name] = (v == 'True' if f.type in ('bool', bool) else
                              int(v) if f.type in ('int', int) else
                              float(v) if f.type in ('float', float) else v)
            out.append(TableRow(**kw))
    return out


def write_csv(rows: Sequence[TableRow], path: Path) -> None:
    """One line per run."""
    names = [f.name for f in dataclasses.fields(TableRow)]
    with open(path, 'w', newline='', encoding='utf-8') as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for r in rows:
            w.writerow([getattr(r, n) for n in names])


def main(argv: list[str] | None = None) -> int:
    """``friction_table``: the comparison table (Markdown + CSV)."""
    ap = argparse.ArgumentParser(
        prog='friction_table',
        description='Chapter-3 comparison: friction compensators x scenarios x seeds, '
                    'in process (falls, roll RMS, heading error, yaw-rate limit cycle, '
                    'yaw-motor chatter).')
    ap.add_argument('--methods', nargs='+', default=None,
                    help=f'variant labels (default: every registered one of '
                         f'{", ".join(VARIANTS)})')
    ap.add_argument('--scenarios', nargs='+', default=list(TABLE_SCENARIOS))
    ap.add_argument('--seeds', type=int, default=5, help='seeds 1..N (default 5)')
    ap.add_argument('--seed-list', type=int, nargs='+', default=None,
                    help='explicit seeds (overrides --seeds)')
    ap.add_argument('--jobs', type=int, default=2, help='worker processes (1 or 2)')
    ap.add_argument('--out', type=Path, default=Path('friction_table'),
                    help='output directory (table.md, table.csv)')
    args = ap.parse_args(argv)
    try:
        variants = available_variants(args.methods)
    except KeyError as err:
        print(f'friction_table: {err.args[0]}', file=sys.stderr)
        return 2
    missing = [m for m in (args.methods or VARIANTS) if m not in {v.label for v in variants}]
    if missing:
        print(f'friction_table: skipping {", ".join(missing)} (law not registered)',
              file=sys.stderr)
    seeds = args.seed_list or list(range(1, args.seeds + 1))
    start = time.perf_counter()
    rows = table_rows([v.label for v in variants], args.scenarios, seeds, args.jobs)
    args.out.mkdir(parents=True, exist_ok=True)
    text = format_table(rows)
    (args.out / 'table.md').write_text(
        f'Seeds {", ".join(map(str, seeds))}; in process; '
        f'{time.perf_counter() - start:.0f} s wall.\n\n{text}\n', encoding='utf-8')
    write_csv(rows, args.out / 'table.csv')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
