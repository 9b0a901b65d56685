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
  chapter-3 compensators: methods × scenarios × seeds (20), at most two worker processes,
  written as Markdown and CSV, split by :data:`QUESTIONS` so that each part compares rows
  on the same layers; each cell a median over the seeds with its min–max and the count of
  passes.  ``--write-docs`` writes the per-run rows (:data:`TABLE_CSV`) and the generated
  blocks of ``docs/results/chapter3.md`` and README; :func:`check_block` re-derives them.

Units: SI in the data, degrees in the printed table.
"""

from __future__ import annotations

import os

# small matrices only: BLAS threads only contend on a 2-core machine (the controllers'
# Riccati designs of each run took 5x the CPU time with them); effective before numpy is
# imported, and inherited by the worker processes
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import argparse  # noqa: E402
import csv  # noqa: E402
import dataclasses  # noqa: E402
import math  # noqa: E402
import multiprocessing  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import textwrap  # noqa: E402
import time  # noqa: E402
from collections.abc import Mapping, Sequence  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from unicycle_analysis.friction_metrics import FrictionMetrics, friction_metrics  # noqa: E402
from unicycle_analysis.metrics import compute_metrics  # noqa: E402
from unicycle_analysis.verdict import Verdict, evaluate  # noqa: E402
from unicycle_bag.run_series import RunSeries  # noqa: E402
from unicycle_friction.law import law_names  # noqa: E402
from unicycle_model.config import node_parameters  # noqa: E402
from unicycle_scenario.locate import default_params_files  # noqa: E402
from unicycle_scenario.spec import Scenario, resolve_scenario  # noqa: E402
from unicycle_scenario.topics import NAMESPACE  # noqa: E402
from unicycle_sim.inprocess import run_inprocess  # noqa: E402

from .doc_blocks import repo_root, write_block  # noqa: E402

__all__ = ['Variant', 'VARIANTS', 'available_variants', 'with_variant', 'Case', 'run_case',
           'TABLE_SCENARIOS', 'TABLE_SEEDS', 'Question', 'QUESTIONS', 'CANDIDATES',
           'table_variants', 'TableRow', 'table_rows', 'format_table', 'format_summary',
           'format_headline', 'format_block', 'check_block', 'write_docs', 'read_csv',
           'write_csv', 'main']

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
    # the same laws on the fixed turntable layer (fig 3.6-3.7, eq 3.70), for the fair table
    _v('none_tt', 'no compensation + the fixed turntable model', method='none',
       turntable_model=True),
    _v('baseline_tt', 'eq 2.14 + the fixed turntable model', method='baseline',
       turntable_model=True),
    _v('nn_tt', 'the shipped network (as nn) + the fixed turntable model', method='nn',
       turntable_model=True),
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
          '+ the fixed turntable model (fig 3.6-3.7, eq 3.70): the thesis\'s final design',
          dither=True, nominal=True, turntable=True),
    _mrac('mrac_all_no_tt', 'as mrac_all without the turntable model', dither=True,
          nominal=True),
    # mrac_all with one fix taken away (or all of them), on the same turntable layer
    _mrac('mrac_raw_tt', 'as mrac_raw + the turntable model: no fix at all', reset=0,
          bound=False, turntable=True),
    _mrac('mrac_all_no_reset', 'as mrac_all without the error reset (reset_every 0)', reset=0,
          dither=True, nominal=True, turntable=True),
    _mrac('mrac_all_unbounded', 'as mrac_all without the bound c-hat >= 0', bound=False,
          dither=True, nominal=True, turntable=True),
    _mrac('mrac_all_papadopoulos', 'as mrac_all with the Papadopoulos structure eq 3.108 '
          '(nominal off: it is a Coulomb level)', structure='papadopoulos', dither=True,
          turntable=True),
    _mrac('mrac_all_no_dither', 'as mrac_all without the dither eq 3.114', nominal=True,
          turntable=True),
    _mrac('mrac_all_no_nominal', 'as mrac_all without the nominal model eq 3.123',
          dither=True, turntable=True),
    _mrac('mrac_lateral_all', 'MRAC on the full lateral model (eq 3.48-3.69), all fixes '
          '+ turntable model', 'mrac_lateral', dither=True, nominal=True, turntable=True),
    _mrac('mrac_turntable_all', 'MRAC with turntable dynamics (eq 3.70-3.88, the turntable '
          'friction adapted too), all fixes + turntable model: the project\'s extension',
          'mrac_turntable', dither=True, nominal=True, turntable=True),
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

#: Scenarios of the comparison table; the first two move the operating point (the gain
#: schedule across 1.5-5 rad/s; tile to the rubber mat), the other four hold it.
TABLE_SCENARIOS = ('speed_steps', 'surface_transition', 'default', 'straight', 'push',
                   'high_speed')
MOVING_SCENARIOS = TABLE_SCENARIOS[:2]
STEADY_SCENARIOS = TABLE_SCENARIOS[2:]
#: Seeds of the documented table (1..20).
TABLE_SEEDS = tuple(range(1, 21))


@dataclass(frozen=True)
class Question:
    """One part of the comparison: which rows answer which question, on which scenarios.

    :param key: the block name (``friction_eval:<key>``)
    :param title: the question
    :param reading: which rows to compare, and on what layer
    :param variants: the compared variants (labels of :data:`VARIANTS`), in table order
    :param scenarios: the scenarios it is judged on
    """

    key: str
    title: str
    reading: str
    variants: tuple[str, ...]
    scenarios: tuple[str, ...] = TABLE_SCENARIOS


#: The compensators a default could be chosen from, all on the fixed turntable layer.
CANDIDATES = ('baseline_tt', 'nn_tt', 'mrac_all', 'mrac_turntable_all')

#: The comparison, question by question; every row of a question runs on the same layers
#: as the rows it is compared with.
QUESTIONS: tuple[Question, ...] = (
    Question('adaptation', 'What adaptation buys where the operating point moves',
             'Fixed eq 2.14 against the adaptive laws, every one on the fixed turntable '
             'layer, on the two scenarios whose operating point moves.',
             CANDIDATES, MOVING_SCENARIOS),
    Question('steady', 'The same compensators where the operating point holds',
             'The rows of the previous table on the four scenarios whose operating point '
             'holds.', CANDIDATES, STEADY_SCENARIOS),
    Question('layer', 'What the drive-train (turntable) model buys',
             'Each law without and with the fixed turntable layer (`_tt`; for the MRAC, '
             '`mrac_all_no_tt` against `mrac_all`).',
             ('none', 'none_tt', 'baseline', 'baseline_tt', 'nn', 'nn_tt', 'mrac_all_no_tt',
              'mrac_all')),
    Question('fixes', 'What the fixes buy',
             '`mrac_all` with one fix taken away at a time (and all of them, `mrac_raw_tt`), '
             'every row on the fixed turntable layer.',
             ('mrac_raw_tt', 'mrac_all_no_reset', 'mrac_all_unbounded',
              'mrac_all_papadopoulos', 'mrac_all_no_dither', 'mrac_all_no_nominal',
              'mrac_all')),
    Question('law', 'Which MRAC law',
             'The yaw law of the thesis\'s final design against the full lateral model and '
             'the turntable-dynamics law (the project\'s extension), all with the five fixes '
             'and the turntable layer.',
             ('mrac_all', 'mrac_lateral_all', 'mrac_turntable_all')),
)


def table_variants() -> list[str]:
    """Every variant of :data:`QUESTIONS`, once: the laws without and with the layer, the
    MRAC laws, then the fixes taken away."""
    out: list[str] = []
    for key in ('layer', 'law', 'fixes', 'adaptation', 'steady'):
        q = next(q for q in QUESTIONS if q.key == key)
        out += [v for v in q.variants if v not in out]
    return out


@dataclass(frozen=True)
class TableRow:
    """One run of the table (one CSV line); angles in degrees.

    :param fall_time: time of the fall [s] (NaN: no fall)
    :param max_turntable_speed_rad_s: max |turntable speed relative to the frame| [rad/s]
    :param reasons: the failed criteria, ``; ``-separated
    """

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
    max_turntable_speed_rad_s: float = math.nan
    reasons: str = ''


def _table_job(job: tuple[str, str, int]) -> TableRow:
    scenario, label, seed = job
    case = run_case(scenario, label, seed)
    m = case.metrics
    tt = np.abs(np.asarray(case.series.truth['turntable_speed'], dtype=float))
    tt = tt[np.isfinite(tt)]
    return TableRow(label, scenario, seed, m.fell,
                    m.fall_time if m.fall_time is not None else math.nan,
                    case.verdict.passed, m.rms_roll / DEG, m.max_abs_roll / DEG,
                    m.heading_error_max / DEG, m.heading_error_rms / DEG,
                    m.limit_cycle / DEG, m.chatter,
                    float(tt.max()) if tt.size else math.nan,
                    '; '.join(case.verdict.reasons))


def table_rows(labels: Sequence[str], scenarios: Sequence[str], seeds: Sequence[int],
               jobs: int = 2, progress: bool = False) -> list[TableRow]:
    """Run every (variant, scenario, seed); at most ``jobs`` (1 or 2) worker processes.
    The rows come back in the order of the work list (variant, scenario, seed)."""
    work = [(s, label, seed) for label in labels for s in scenarios for seed in seeds]
    jobs = max(1, min(2, int(jobs)))
    if jobs == 1 or len(work) < 2:
        return [_table_job(w) for w in work]
    out: list[TableRow] = []
    with multiprocessing.get_context('spawn').Pool(jobs) as pool:
        for row in pool.imap(_table_job, work, chunksize=4):
            out.append(row)
            if progress and len(out) % 200 == 0:
                print(f'friction_table: {len(out)}/{len(work)} runs', file=sys.stderr,
                      flush=True)
    return out


def _f(x: float, fmt: str) -> str:
    """``x`` formatted, ``–`` when not finite (every run fell before it was judged)."""
    return format(x, fmt) if math.isfinite(x) else '–'


def _spread(xs: Sequence[float], fmt: str) -> str:
    """``median (min–max)`` of the finite values, ``–`` without any."""
    v = np.array([x for x in xs if math.isfinite(x)], dtype=float)
    if not v.size:
        return '–'
    return f'{np.median(v):{fmt}} ({v.min():{fmt}}–{v.max():{fmt}})'


def _median(xs: Sequence[float]) -> float:
    v = [x for x in xs if math.isfinite(x)]
    return float(np.median(v)) if v else math.nan


#: The cells of a question's table: header, CSV field, format.
_CELLS = (('roll RMS [°]', 'rms_roll_deg', '.2f'),
          ('max \\|roll\\| [°]', 'max_abs_roll_deg', '.2f'),
          ('heading err max [°]', 'heading_error_max_deg', '.1f'),
          ('yaw-rate limit cycle [°/s]', 'limit_cycle_deg_s', '.1f'),
          ('chatter [1/s]', 'chatter_per_s', '.1f'),
          ('max \\|turntable speed\\| [rad/s]', 'max_turntable_speed_rad_s', '.1f'))


def _group(rows: Sequence[TableRow]) -> dict[tuple[str, str], list[TableRow]]:
    out: dict[tuple[str, str], list[TableRow]] = {}
    for r in rows:
        out.setdefault((r.method, r.scenario), []).append(r)
    return out


def _layer(label: str) -> str:
    return 'yes' if VARIANTS[label].params.get('friction.turntable_model') else 'no'


def format_table(rows: Sequence[TableRow], variants: Sequence[str] | None = None,
                 scenarios: Sequence[str] | None = None) -> str:
    """One question's Markdown table: a line per (scenario, variant), the variants of one
    scenario next to each other; each cell the median over the seeds with the min–max in
    brackets, of the runs that did not fall before they were judged (``–``: none was).

    :param variants: rows and their order (default: as they come in ``rows``)
    :param scenarios: scenarios and their order (default: as they come in ``rows``)
    """
    groups = _group(rows)
    if variants is None:
        variants = list(dict.fromkeys(r.method for r in rows))
    if scenarios is None:
        scenarios = list(dict.fromkeys(r.scenario for r in rows))
    out = ['| scenario | method | turntable layer | passed | falls | '
           + ' | '.join(c[0] for c in _CELLS) + ' |',
           '|---|---|---|---:|---:|' + '---:|' * len(_CELLS)]
    for sc in scenarios:
        for label in variants:
            rs = groups.get((label, sc))
            if not rs:
                continue
            n = len(rs)
            cells = [_spread([getattr(r, field) for r in rs], fmt) for _, field, fmt in _CELLS]
            out.append(f'| {sc} | {label} | {_layer(label)} | {sum(r.passed for r in rs)}/{n} '
                       f'| {sum(r.fell for r in rs)}/{n} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(out)


def format_summary(rows: Sequence[TableRow], variants: Sequence[str] | None = None) -> str:
    """The headline: per variant, criteria passed and falls over every scenario and seed,
    and the passes per scenario."""
    groups = _group(rows)
    if variants is None:
        variants = list(dict.fromkeys(r.method for r in rows))
    scenarios = list(dict.fromkeys(r.scenario for r in rows))
    out = ['| method | turntable layer | passed | falls | '
           + ' | '.join(f'{s} passed' for s in scenarios) + ' |',
           '|---|---|---:|---:|' + '---:|' * len(scenarios)]
    for label in variants:
        rs = [r for r in rows if r.method == label]
        if not rs:
            continue
        per = []
        for s in scenarios:
            g = groups.get((label, s), [])
            per.append(f'{sum(r.passed for r in g)}/{len(g)}')
        out.append(f'| {label} | {_layer(label)} | {sum(r.passed for r in rs)}/{len(rs)} | '
                   f'{sum(r.fell for r in rs)}/{len(rs)} | ' + ' | '.join(per) + ' |')
    return '\n'.join(out)


def _cell(rows: Sequence[TableRow], label: str, scenario: str, field: str) -> float:
    return _median([getattr(r, field) for r in rows
                    if r.method == label and r.scenario == scenario])


def _passes(rows: Sequence[TableRow], label: str) -> str:
    rs = [r for r in rows if r.method == label]
    return f'{sum(r.passed for r in rs)} of {len(rs)}'


def _falls(rows: Sequence[TableRow], label: str) -> tuple[int, int]:
    rs = [r for r in rows if r.method == label]
    return sum(r.fell for r in rs), len(rs)


def _fall_times(rows: Sequence[TableRow], label: str) -> str:
    t = [r.fall_time for r in rows if r.method == label and math.isfinite(r.fall_time)]
    return f'{min(t):.1f}–{max(t):.1f} s' if t else 'never'


def _failed_criteria(rows: Sequence[TableRow], label: str) -> str:
    """The failed runs of ``label`` per scenario and criterion (the text before the
    numbers of each verdict reason), e.g. ``default 7 (max |heading error|)``."""
    count: dict[tuple[str, str], int] = {}
    for r in rows:
        if r.method == label and not r.passed:
            for reason in (r.reasons.split('; ') if r.reasons else ['fell']):
                kind = re.split(r' [-\d]', reason, maxsplit=1)[0].strip()
                count[(r.scenario, kind)] = count.get((r.scenario, kind), 0) + 1
    if not count:
        return 'none'
    return ', '.join(f'{sc} {n} ({kind})' for (sc, kind), n in count.items())


def _same_rows(rows: Sequence[TableRow], a: str, b: str) -> bool:
    """Whether two variants gave the same figures on every run."""
    key = [f.name for f in dataclasses.fields(TableRow) if f.name not in ('method', 'reasons')]

    def runs(label: str) -> list[tuple[Any, ...]]:
        return [tuple('nan' if isinstance(v, float) and math.isnan(v) else v
                      for v in (getattr(r, k) for k in key)) for r in rows if r.method == label]
    return runs(a) == runs(b)


def format_headline(rows: Sequence[TableRow]) -> str:
    """The findings the chapter-3 page and the default rest on, in sentences whose every
    number is a cell (a median over the seeds) or a count of the table."""
    def c(label: str, sc: str, field: str, fmt: str) -> str:
        return _f(_cell(rows, label, sc, field), fmt)

    def over_scenarios(label: str, field: str) -> str:
        return _f(_median([_cell(rows, label, s, field) for s in TABLE_SCENARIOS]), '.1f')

    base, mall, mtt = 'baseline_tt', 'mrac_all', 'mrac_turntable_all'
    cands = (base, 'nn_tt', mall, mtt)
    n_sc = len(MOVING_SCENARIOS) + len(STEADY_SCENARIOS)
    fixes = next(q for q in QUESTIONS if q.key == 'fixes').variants
    lines = [
        f'* Passes over the {n_sc} scenarios × {len({r.seed for r in rows})} seeds, all on the '
        'turntable layer: ' + ', '.join(f'`{x}` {_passes(rows, x)}' for x in cands)
        + '; falls: ' + ', '.join(f'`{x}` {_falls(rows, x)[0]}' for x in cands)
        + f'. Without the layer `baseline` passes {_passes(rows, "baseline")}.',
        '* Their failed runs (scenario, count, criterion): '
        + '; '.join(f'`{x}` {_failed_criteria(rows, x)}' for x in cands) + '.',
        '* Where the operating point moves (medians): on `speed_steps` the max heading error '
        f'is {c(base, "speed_steps", "heading_error_max_deg", ".1f")}° for `{base}`, '
        f'{c(mall, "speed_steps", "heading_error_max_deg", ".1f")}° for `{mall}`, '
        f'{c(mtt, "speed_steps", "heading_error_max_deg", ".1f")}° for `{mtt}`, and the roll '
        f'RMS {c(base, "speed_steps", "rms_roll_deg", ".2f")}°, '
        f'{c(mall, "speed_steps", "rms_roll_deg", ".2f")}°, '
        f'{c(mtt, "speed_steps", "rms_roll_deg", ".2f")}°; on `surface_transition` the roll '
        f'RMS is {c(base, "surface_transition", "rms_roll_deg", ".2f")}°, '
        f'{c(mall, "surface_transition", "rms_roll_deg", ".2f")}°, '
        f'{c(mtt, "surface_transition", "rms_roll_deg", ".2f")}°.',
        '* Where it holds, roll RMS on `default` / `straight` / `push` / `high_speed`: '
        + '; '.join(f'`{x}` ' + ' / '.join(c(x, s, 'rms_roll_deg', '.2f')
                                          for s in STEADY_SCENARIOS)
                    for x in (base, mall, mtt)) + ' (°).',
        '* Yaw-rate limit cycle (°/s, median of the six scenarios\' medians): '
        + ', '.join(f'`{x}` {over_scenarios(x, "limit_cycle_deg_s")}' for x in (base, mall, mtt))
        + '; chatter (1/s, likewise): '
        + ', '.join(f'`{x}` {over_scenarios(x, "chatter_per_s")}' for x in (base, mall, mtt))
        + '.',
        '* The turntable layer: max |turntable speed| on `speed_steps` '
        f'{c("mrac_all_no_tt", "speed_steps", "max_turntable_speed_rad_s", ".1f")} rad/s '
        f'without it (`mrac_all_no_tt`) against '
        f'{c(mall, "speed_steps", "max_turntable_speed_rad_s", ".1f")} with it (`{mall}`); '
        f'`mrac_all_no_tt` passes {_passes(rows, "mrac_all_no_tt")}, `baseline` '
        f'{_passes(rows, "baseline")} against `{base}` {_passes(rows, base)}.',
        f'* The fixes: with none (`mrac_raw_tt`) the MRAC falls on {_falls(rows, fixes[0])[0]} '
        f'of {_falls(rows, fixes[0])[1]} runs, at {_fall_times(rows, fixes[0])}. With one '
        'taken away from `mrac_all` (passes, falls): '
        + ', '.join(f'`{x}` {_passes(rows, x)}, {_falls(rows, x)[0]}'
                    + (' (the same runs as `mrac_all`)' if _same_rows(rows, x, mall) else '')
                    for x in fixes[1:-1])
        + f'; `{mall}` {_passes(rows, mall)}, {_falls(rows, mall)[0]}.',
    ]
    return '\n'.join(textwrap.fill(x, width=92, subsequent_indent='  ',
                                   break_on_hyphens=False) for x in lines)


def default_variant() -> str | None:
    """The table variant that ``config/friction.yaml``'s defaults select (every one of its
    ``friction.*`` values equal), or ``None``."""
    config = node_parameters(default_params_files(), f'{NAMESPACE}/friction_compensator')
    for label in table_variants():
        if all(config.get(k) == v for k, v in VARIANTS[label].params.items()):
            return label
    return None


def format_readme(rows: Sequence[TableRow]) -> str:
    """README's chapter-3 bullet."""
    raw = _falls(rows, 'mrac_raw_tt')
    cands = ('mrac_all', 'mrac_turntable_all', 'baseline_tt')
    falls = sum(_falls(rows, x)[0] for x in cands)

    def hd(label: str) -> str:
        return _f(_cell(rows, label, 'speed_steps', 'heading_error_max_deg'), '.1f')
    label = default_variant()
    default = (f'`{label}`' + (', our extension' if label == 'mrac_turntable_all' else '')
               if label else 'none of these rows')
    return textwrap.fill(
        f'* **Chapter 3, friction.** {len(TABLE_SCENARIOS)} scenarios × '
        f'{len({r.seed for r in rows})} seeds on the turntable layer: criteria passed by the '
        f'thesis\'s final design `mrac_all` {_passes(rows, "mrac_all")}, our '
        f'`mrac_turntable_all` {_passes(rows, "mrac_turntable_all")}, eq 2.14 (`baseline_tt`) '
        f'{_passes(rows, "baseline_tt")}; {falls} falls. The MRAC wins where the operating '
        f'point moves (`speed_steps` max heading error {hd("mrac_all")}° and '
        f'{hd("mrac_turntable_all")}° against {hd("baseline_tt")}°); with no fix it falls on '
        f'{raw[0]} of {raw[1]} runs. The default is {default} '
        '(→ [why](docs/results/chapter3.md#the-default-compensator)).', width=92,
        subsequent_indent='  ', break_on_hyphens=False)


# ------------------------------------------------------------------ documented blocks

#: The committed per-run rows behind the documented table (relative to the repository).
TABLE_CSV = Path('docs/results/data/friction_table.csv')
#: The regenerating command of every block of this module.
COMMAND = 'friction_table --write-docs'
_MODULE = 'unicycle_experiments.friction_eval'
#: Block name -> page (relative to the repository) it sits in.
BLOCK_PAGES = {**{q.key: Path('docs/results/chapter3.md') for q in QUESTIONS},
               'summary': Path('docs/results/chapter3.md'),
               'headline': Path('docs/results/chapter3.md'),
               'readme': Path('README.md')}


def format_block(name: str, rows: Sequence[TableRow]) -> str:
    """The text of block ``name`` from the table's rows.

    :raises KeyError: for a name that is not one of :data:`BLOCK_PAGES`.
    """
    if name == 'summary':
        return format_summary(rows, table_variants())
    if name == 'headline':
        return format_headline(rows)
    if name == 'readme':
        return format_readme(rows)
    for q in QUESTIONS:
        if q.key == name:
            return f'{q.reading}\n\n' + format_table(rows, q.variants, q.scenarios)
    raise KeyError(f'{_MODULE}: no block {name!r}; it writes {", ".join(BLOCK_PAGES)}')


def _same(a: TableRow, b: TableRow) -> list[str]:
    """The fields in which two runs differ (exact: the runs are deterministic)."""
    out = []
    for f in dataclasses.fields(TableRow):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
            continue
        if x != y:
            out.append(f'{f.name}: committed {x!r}, re-run {y!r}')
    return out


def fast_subset(rows: Sequence[TableRow]) -> list[tuple[str, str, int]]:
    """The runs the fast check repeats: every variant once, seed 1, the scenarios taken in
    turn (so each scenario and each law is run), as (scenario, variant, seed)."""
    labels = list(dict.fromkeys(r.method for r in rows))
    scenarios = list(dict.fromkeys(r.scenario for r in rows))
    seed = min(r.seed for r in rows)
    return [(scenarios[i % len(scenarios)], label, seed) for i, label in enumerate(labels)]


_RERUN_PROBLEMS: dict[tuple[Path, bool], list[str]] = {}


def _rerun_problems(csv_path: Path, rows: Sequence[TableRow], fast: bool) -> list[str]:
    """The committed runs that the code no longer reproduces (checked once per process)."""
    key = (csv_path.resolve(), fast)
    if key not in _RERUN_PROBLEMS:
        index = {(r.scenario, r.method, r.seed): r for r in rows}
        if fast:
            fresh = [_table_job(job) for job in fast_subset(rows)]
        else:                       # every run, on two worker processes
            fresh = table_rows(list(dict.fromkeys(r.method for r in rows)),
                               list(dict.fromkeys(r.scenario for r in rows)),
                               sorted({r.seed for r in rows}), jobs=2)
        problems = []
        for new in fresh:
            job = (new.scenario, new.method, new.seed)
            if job not in index:
                problems.append(f'{csv_path}: run {job[1]} / {job[0]} / seed {job[2]} is '
                                f'missing (regenerate: {COMMAND})')
                continue
            diff = _same(index[job], new)
            if diff:
                problems.append(f'{csv_path}: run {job[1]} / {job[0]} / seed {job[2]} differs '
                                f'from the code: {"; ".join(diff[:3])} (regenerate: {COMMAND})')
        _RERUN_PROBLEMS[key] = problems
    return _RERUN_PROBLEMS[key]


def _diff_text(documented: str, derived: str) -> list[str]:
    """Where two block texts differ, cell by cell for table lines."""
    a, b = documented.strip('\n').splitlines(), derived.strip('\n').splitlines()
    header: list[str] = []
    out = []
    for i in range(max(len(a), len(b))):
        x = a[i] if i < len(a) else '<missing>'
        y = b[i] if i < len(b) else '<missing>'
        if y.startswith('| ') and not header:
            header = [h.strip() for h in y.strip('|').split('|')]
        if x == y:
            continue
        if x.startswith('|') and y.startswith('|'):
            cx = [c.strip() for c in x.strip('|').split('|')]
            cy = [c.strip() for c in y.strip('|').split('|')]
            for j, (u, v) in enumerate(zip(cx, cy)):
                if u != v:
                    col = header[j] if j < len(header) else f'column {j + 1}'
                    out.append(f'row "{" / ".join(cy[:2])}", cell "{col}": documented {u!r}, '
                               f'derived {v!r}')
            if len(cx) != len(cy):
                out.append(f'line {i + 1}: {len(cx)} cells documented, {len(cy)} derived')
        else:
            out.append(f'line {i + 1}: documented {x!r}, derived {y!r}')
    return out


def check_block(name: str, body: str, *, fast: bool, root: Path | None = None) -> list[str]:
    """Re-derive block ``name`` and compare it with its documented ``body``.

    The block is re-formatted from the committed per-run rows (:data:`TABLE_CSV`) and must
    equal the documented text exactly; the runs behind the rows are re-run and must equal the
    committed rows exactly (lockstep runs are deterministic): all of them (``fast=False``,
    every row of the CSV on two worker processes) or :func:`fast_subset` (every variant
    once, seed 1). Tolerance: none. The runs are checked once per process, and their
    problems are reported with the first block checked.

    :param root: the repository (default: :func:`doc_blocks.repo_root`)
    :returns: the problems, each naming the cell, the documented and the derived value
    """
    if name not in BLOCK_PAGES:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCK_PAGES)})']
    csv_path = (root or repo_root()) / TABLE_CSV
    if not csv_path.is_file():
        return [f'{csv_path}: missing, the rows behind the table (regenerate: {COMMAND})']
    rows = read_csv(csv_path)
    problems = [f'{p} (regenerate: {COMMAND})' for p in _diff_text(body, format_block(name, rows))]
    key = (csv_path.resolve(), fast)
    first = key not in _RERUN_PROBLEMS
    reruns = _rerun_problems(csv_path, rows, fast)
    return problems + (reruns if first else [])


def write_docs(rows: Sequence[TableRow], root: Path | None = None) -> list[Path]:
    """Write the per-run CSV and every block of this module; the pages that changed."""
    root = root or repo_root()
    (root / TABLE_CSV).parent.mkdir(parents=True, exist_ok=True)
    write_csv(rows, root / TABLE_CSV)
    changed = []
    for name, page in BLOCK_PAGES.items():
        if write_block(root / page, f'{_MODULE}:{name}', format_block(name, rows)):
            changed.append(root / page)
    return sorted(set(changed))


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
    """One line per run, floats as their shortest exact text (``repr``)."""
    names = [f.name for f in dataclasses.fields(TableRow)]
    with open(path, 'w', newline='', encoding='utf-8') as fh:
        w = csv.writer(fh, lineterminator='\n')
        w.writerow(names)
        for r in rows:
            w.writerow([getattr(r, n) for n in names])


def format_report(rows: Sequence[TableRow]) -> str:
    """Every block's text, for ``table.md``: summary, headline, then the questions."""
    parts = ['Each cell: the median over the seeds, the min–max in brackets, of the runs that '
             'had not fallen before they were judged (–: none had); passed: the runs that met '
             'every criterion of their scenario.', '', '## Summary', format_block('summary', rows),
             '', format_block('headline', rows)]
    for q in QUESTIONS:
        parts += ['', f'## {q.title}', format_block(q.key, rows)]
    return '\n'.join(parts)


def main(argv: list[str] | None = None) -> int:
    """``friction_table``: the comparison table (Markdown + CSV)."""
    ap = argparse.ArgumentParser(
        prog='friction_table',
        description='Chapter-3 comparison: friction compensators x scenarios x seeds, '
                    'in process (falls, criteria, roll, heading error, yaw-rate limit cycle, '
                    'yaw-motor chatter, turntable speed), split by the question each part '
                    'answers.')
    ap.add_argument('--methods', nargs='+', default=None,
                    help='variant labels (default: those of the comparison: '
                         f'{", ".join(table_variants())}; known: {", ".join(VARIANTS)})')
    ap.add_argument('--scenarios', nargs='+', default=list(TABLE_SCENARIOS))
    ap.add_argument('--seeds', type=int, default=len(TABLE_SEEDS),
                    help=f'seeds 1..N (default {len(TABLE_SEEDS)})')
    ap.add_argument('--seed-list', type=int, nargs='+', default=None,
                    help='explicit seeds (overrides --seeds)')
    ap.add_argument('--jobs', type=int, default=2, help='worker processes (1 or 2)')
    ap.add_argument('--out', type=Path, default=Path('friction_table'),
                    help='output directory (table.md, table.csv)')
    ap.add_argument('--rows', type=Path, default=None,
                    help='re-format the rows of a table.csv written before instead of running '
                         '(with --write-docs: the documented table from those rows)')
    ap.add_argument('--write-docs', action='store_true',
                    help=f'also write {TABLE_CSV} and the generated blocks of '
                         f'{", ".join(sorted({str(p) for p in BLOCK_PAGES.values()}))} '
                         '(needs the default methods, scenarios and seeds)')
    args = ap.parse_args(argv)
    labels = args.methods or table_variants()
    try:
        variants = available_variants(labels)
    except KeyError as err:
        print(f'friction_table: {err.args[0]}', file=sys.stderr)
        return 2
    missing = [m for m in labels if m not in {v.label for v in variants}]
    if missing:
        print(f'friction_table: skipping {", ".join(missing)} (law not registered)',
              file=sys.stderr)
    seeds = args.seed_list or list(range(1, args.seeds + 1))
    start = time.perf_counter()
    if args.rows is not None:
        rows = read_csv(args.rows)
        seeds = sorted({r.seed for r in rows})
        labels = list(dict.fromkeys(r.method for r in rows))
        args.scenarios = list(dict.fromkeys(r.scenario for r in rows))
        missing = [m for m in table_variants() if m not in labels] if not args.methods else []
    else:
        rows = []
    if args.write_docs and (missing or args.methods or tuple(seeds) != TABLE_SEEDS
                            or tuple(args.scenarios) != TABLE_SCENARIOS):
        print('friction_table: --write-docs writes the documented table: the default '
              'methods, scenarios and seeds, every law registered', file=sys.stderr)
        return 2
    if args.rows is None:
        rows = table_rows([v.label for v in variants], args.scenarios, seeds, args.jobs,
                          progress=True)
    wall = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    text = format_report(rows)
    source = (f'the rows of {args.rows}' if args.rows is not None else
              f'{wall:.0f} s wall with {args.jobs} worker(s)')
    (args.out / 'table.md').write_text(
        f'Seeds {seeds[0]}–{seeds[-1]}; in process; {len(rows)} runs, {source}.\n\n{text}\n',
        encoding='utf-8')
    write_csv(rows, args.out / 'table.csv')
    print(text)
    if args.rows is None:
        print(f'\nfriction_table: {len(rows)} runs in {wall:.1f} s wall, {args.jobs} '
              'worker(s)', file=sys.stderr)
    if args.write_docs:
        for page in write_docs(rows):
            print(f'friction_table: wrote {page}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
