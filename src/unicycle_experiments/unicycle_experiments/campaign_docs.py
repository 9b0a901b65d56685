"""The campaign pages of the documentation: written by ``campaign NAME --write-docs``,
re-derived by :func:`check_block`.

Generated blocks (:mod:`unicycle_experiments.doc_blocks`) of this module:

* ``unicycle_experiments.campaign_docs:<campaign>`` in ``docs/results/campaigns/<campaign>.md``:
  the campaign's report (:func:`unicycle_analysis.campaign_report.report_text`) of the rows
  in ``<campaign>_runs.csv`` beside it (one per run: index, factors, outcome, metrics,
  rounded as documented), with ``<campaign>_envelope.png`` and ``<campaign>_failure_rate.png``;
* ``unicycle_experiments.campaign_docs:chapter5`` in ``docs/results/chapter5.md``: one row
  per campaign, the thesis's record beside ours, from the campaigns' rows files;
* ``unicycle_experiments.campaign_docs:readme`` in ``README.md``: the chapter-5 bullet of
  its results summary, from the same files.

:func:`check_block` re-derives a page from its rows file and compares the text exactly;
then it re-runs runs of the campaign in process and compares their rows with the file
exactly (campaign runs are deterministic per seed): ``fast`` the runs of
:data:`FAST_CELLS` grid cells (or :data:`FAST_RUNS` runs of a campaign without a grid)
drawn from the campaign seed, else every run.  Figures are not compared (numbers are).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from unicycle_analysis.campaign_report import (
    OUTCOME_LABELS,
    documented_columns,
    documented_rows,
    envelope_factors,
    envelope_lines,
    parse_rows_csv,
    pass_text,
    proportion_interval,
    report_text,
    rows_csv,
)
from unicycle_scenario.campaign import Campaign, find_campaign, load_campaign, run_spec
from unicycle_scenario.locate import config_dir, default_params_files

from .doc_blocks import find_block, write_block

__all__ = ['CAMPAIGNS', 'BLOCK_MODULE', 'FAST_CELLS', 'FAST_RUNS', 'results_dir',
           'page_path', 'rows_path', 'compensator_notes', 'page_body', 'chapter5_body',
           'readme_body', 'readme_path', 'write_docs', 'check_block', 'fast_sample']

#: The campaigns of ``docs/results/chapter5.md``, in its order.
CAMPAIGNS = ('surface_transitions', 'initial_roll', 'push_envelope', 'parking_lot',
             'parking_lot_managed')
BLOCK_MODULE = 'unicycle_experiments.campaign_docs'
#: Grid cells whose runs the fast check re-runs.
FAST_CELLS = 3
#: Runs the fast check re-runs of a campaign without grid factors.
FAST_RUNS = 8
#: Spawn key of the fast check's draw (apart from the runs' own keys, 0 ... runs - 1).
_SAMPLE_KEY = 2**32 + 1


def results_dir() -> Path:
    """``docs/results`` of the workspace whose config is in use."""
    return config_dir().parent / 'docs' / 'results'


def page_path(name: str) -> Path:
    """The page of campaign ``name``."""
    return results_dir() / 'campaigns' / f'{name}.md'


def rows_path(name: str) -> Path:
    """The documented rows of campaign ``name`` (CSV)."""
    return results_dir() / 'campaigns' / f'{name}_runs.csv'


def _command(name: str) -> str:
    return f'campaign {name} --workers 2 --write-docs'


def compensator_notes(params: Mapping[str, str]) -> list[str]:
    """The compensator in force, from the friction params file's text."""
    doc = yaml.safe_load(params.get('friction.yaml', '')) or {}
    node: dict[str, Any] = next((v for k, v in doc.items()
                                 if k.endswith('friction_compensator')), {})
    fr = (node.get('ros__parameters') or {}).get('friction') or {}
    method = fr.get('method', '?')
    layer = 'with' if fr.get('turntable_model', False) else 'without'
    return [f'**Compensator:** `friction.method` {method}, {layer} the turntable model '
            '(`config/friction.yaml`).']


def _params() -> dict[str, str]:
    return {p.name: p.read_text(encoding='utf-8') for p in default_params_files()}


def page_body(campaign: Campaign, rows: Sequence[Mapping[str, Any]],
              params: Mapping[str, str]) -> str:
    """The page block of ``campaign`` for documented ``rows``."""
    n = campaign.name
    head = (f'Written by `{_command(n)}` (executable `campaign`, module '
            '`unicycle_experiments.campaign_cli`) from the campaign file '
            f'`config/campaigns/{n}.yaml`; checked by `{BLOCK_MODULE}.check_block`. '
            'Reading and the thesis\'s record: [chapter 5](../chapter5.md).')
    return head + '\n\n' + report_text(
        campaign, rows, {'envelope': f'{n}_envelope.png', 'failure_rate': f'{n}_failure_rate.png'},
        compensator_notes(params), f'{n}_runs.csv')


def _headline(campaign: Campaign, rows: Sequence[Mapping[str, Any]]) -> str:
    n = len(rows)
    parts = []
    for o in ('pass', 'criteria', 'fall', 'spinup'):
        k = sum(r['outcome'] == o for r in rows)
        if k or o in ('pass', 'fall') or (o == 'spinup' and campaign.stop_on_spinup):
            lo, hi = proportion_interval(k, n)
            parts.append(f'{OUTCOME_LABELS[o]} {k} of {n} ({100 * lo:.0f}–{100 * hi:.0f} %)')
    text = '; '.join(parts)
    env = envelope_lines(campaign, rows)
    ef = envelope_factors(campaign)
    if env and ef is not None:
        fx, fy, fp = ef
        fail = ' or '.join(OUTCOME_LABELS[o] for o in campaign.failure)
        text += (f'. Largest {fy.name} without a {fail} in any run'
                 + (f' ({fp.name} ' + ' / '.join(dict.fromkeys(e.panel for e in env)) + ')'
                    if fp else '') + ': ')
        by_x: dict[str, list[str]] = {}
        for e in env:
            by_x.setdefault(e.x, []).append('none' if e.no_failure is None
                                            else f'{e.no_failure:g}')
        text += ', '.join(f'{" / ".join(v)} at {fx.name} {x}' for x, v in by_x.items())
    return text


def _thesis_cell(campaign: Campaign) -> str:
    th = campaign.thesis
    if th is None:
        return 'not reported'
    out = f'"{th.says}" ({th.source})'
    if th.outcomes is not None and th.runs is not None:
        out += '; ' + ', '.join(
            f'{OUTCOME_LABELS[o]} {c} of {th.runs} '
            f'({100 * proportion_interval(c, th.runs)[0]:.0f}–'
            f'{100 * proportion_interval(c, th.runs)[1]:.0f} %)'
            for o, c in th.outcomes.items())
    return out


def chapter5_body() -> str:
    """The chapter-5 block: one row per campaign of :data:`CAMPAIGNS` from its rows file."""
    lines = ['Each row is the campaign\'s page in [campaigns/](campaigns/), re-derived from its '
             'rows; intervals are 95 % Clopper–Pearson (scipy). ' + compensator_notes(_params())[0],
             '', '| campaign | a pass | thesis (real robot) | ours |', '|---|---|---|---|']
    for name in CAMPAIGNS:
        campaign = load_campaign(find_campaign(name))
        rows = parse_rows_csv(campaign, rows_path(name).read_text(encoding='utf-8'))
        crit = pass_text(campaign)
        cells = [f'[`{name}`](campaigns/{name}.md) ({len(rows)} runs)', crit,
                 _thesis_cell(campaign), _headline(campaign, rows)]
        lines.append('| ' + ' | '.join(c.replace('|', '\\|') for c in cells) + ' |')
    return '\n'.join(lines) + '\n'


def _envelope_at(name: str, x: str, panel: str = '') -> str:
    """The largest envelope level every run of campaign ``name`` passed at ``x``."""
    campaign = load_campaign(find_campaign(name))
    rows = parse_rows_csv(campaign, rows_path(name).read_text(encoding='utf-8'))
    line = next(e for e in envelope_lines(campaign, rows) if e.x == x and e.panel == panel)
    return 'none' if line.all_passed is None else f'{line.all_passed:g}'


def readme_body() -> str:
    """README's chapter-5 bullet, from the campaigns' rows files."""
    surf = load_campaign(find_campaign('surface_transitions'))
    rows = parse_rows_csv(surf, rows_path('surface_transitions').read_text(encoding='utf-8'))
    falls = sum(r['outcome'] == 'fall' for r in rows)
    return (f'* **Chapter 5, campaigns.** {falls} falls in {len(rows)} surface transitions (the '
            'robot: about 1 in 11, but our mat is a friction scale, not a step). Every run '
            f'recovers an initial roll of up to {_envelope_at("initial_roll", "3.0")}° at '
            '3 rad/s (the thesis: beyond 6–8° may not be), and a sideways push at 0.9 m of '
            f'up to {_envelope_at("push_envelope", "3.0", "0.9")} N '
            f'({_envelope_at("push_envelope", "3.0", "0.6")} N at 0.6 m).'
            ' → [docs/results/chapter5.md](docs/results/chapter5.md)\n')


def readme_path() -> Path:
    """The workspace's README."""
    return config_dir().parent / 'README.md'


def write_docs(campaign: Campaign, rows: Sequence[Mapping[str, Any]],
               params: Mapping[str, str]) -> list[Path]:
    """Write the campaign's rows file, figures and page block, and the chapter-5 block
    (when the campaign is one of :data:`CAMPAIGNS`).

    :raises unicycle_experiments.doc_blocks.BlockError: a page without the block's markers
    :returns: the files written
    """
    from unicycle_analysis.campaign_figures import save_figures
    name = campaign.name
    doc = documented_rows(campaign, rows)
    d = page_path(name).parent
    d.mkdir(parents=True, exist_ok=True)
    rows_path(name).write_text(rows_csv(campaign, doc), encoding='utf-8')
    figs = save_figures(campaign, doc, d, f'{name}_')
    write_block(page_path(name), f'{BLOCK_MODULE}:{name}', page_body(campaign, doc, params))
    out = [rows_path(name), *(d / f for f in figs.values()), page_path(name)]
    if name in CAMPAIGNS:
        ch5 = results_dir() / 'chapter5.md'
        write_block(ch5, f'{BLOCK_MODULE}:chapter5', chapter5_body())
        write_block(readme_path(), f'{BLOCK_MODULE}:readme', readme_body())
        out += [ch5, readme_path()]
    return out


def fast_sample(campaign: Campaign) -> list[int]:
    """The run indices the fast check re-runs: every run of :data:`FAST_CELLS` grid cells
    drawn from the campaign seed, or :data:`FAST_RUNS` runs without grid factors."""
    rng = np.random.default_rng(np.random.SeedSequence(campaign.seed,
                                                       spawn_key=(_SAMPLE_KEY,)))
    if campaign.grid_factors:
        cells = sorted(int(c) for c in rng.choice(campaign.cells,
                                                  size=min(FAST_CELLS, campaign.cells),
                                                  replace=False))
        return [i for i in range(campaign.runs) if i % campaign.cells in cells]
    return sorted(int(i) for i in rng.choice(campaign.runs,
                                             size=min(FAST_RUNS, campaign.runs),
                                             replace=False))


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def _text_problems(where: str, documented: str, derived: str) -> list[str]:
    if documented == derived:
        return []
    doc, der = documented.splitlines(), derived.splitlines()
    out = []
    for i in range(max(len(doc), len(der))):
        a = doc[i] if i < len(doc) else '(no line)'
        b = der[i] if i < len(der) else '(no line)'
        if a != b:
            k = next((j for j, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
            lo = max(0, k - 40)
            out.append(f'{where}: line {i + 1}, column {k + 1}: documented '
                       f'{a[lo:k + 60]!r}, derived {b[lo:k + 60]!r}')
        if len(out) == 5:
            out.append(f'{where}: ... (more lines differ)')
            break
    return out


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """The problems of block ``name`` (a campaign's page, ``chapter5`` or ``readme``):
    empty when the documented text and rows agree with the code (module docstring)."""
    if name in ('chapter5', 'readme'):
        path = results_dir() / 'chapter5.md' if name == 'chapter5' else readme_path()
        where = f'{path} block {BLOCK_MODULE}:{name}'
        try:
            derived = chapter5_body() if name == 'chapter5' else readme_body()
        except (OSError, ValueError, StopIteration) as err:
            return [f'{where}: cannot derive: {err!r}']
        return _text_problems(where, body, derived)
    where = f'{page_path(name)} block {BLOCK_MODULE}:{name}'
    try:
        campaign = load_campaign(find_campaign(name))
    except Exception as err:  # noqa: BLE001 - ConfigError or a missing campaign: reported
        return [f'{where}: no campaign {name!r}: {err}']
    try:
        rows = parse_rows_csv(campaign, rows_path(name).read_text(encoding='utf-8'))
    except (OSError, ValueError) as err:
        return [f'{where}: rows {rows_path(name)}: {err}']
    params = _params()
    problems = _text_problems(where, body, page_body(campaign, rows, params))
    if sorted(int(r['index']) for r in rows) != list(range(campaign.runs)):
        problems.append(f'{rows_path(name)}: {len(rows)} rows, expected runs 0 ... '
                        f'{campaign.runs - 1} once each')
        return problems
    from .campaign_cli import run_settings, run_task
    settings = run_settings(campaign)
    by_index = {int(r['index']): r for r in rows}
    cols = documented_columns(campaign)
    for i in (fast_sample(campaign) if fast else range(campaign.runs)):
        row = run_task(run_spec(campaign, i, check=False), settings, params)
        if row['error']:
            problems.append(f'{rows_path(name)}: run {i}: {row["error"]}')
            continue
        (again,) = documented_rows(campaign, [row])
        for c in cols:
            if not _same(by_index[i][c], again[c]):
                problems.append(f'{rows_path(name)}: run {i}, {c}: documented '
                                f'{by_index[i][c]!r}, derived {again[c]!r}')
    return problems


def check_page(name: str, *, fast: bool) -> list[str]:
    """:func:`check_block` of the block as it is in its page (for the command line)."""
    path = {'chapter5': results_dir() / 'chapter5.md', 'readme': readme_path()}.get(
        name, page_path(name))
    block = find_block(path.read_text(encoding='utf-8'), f'{BLOCK_MODULE}:{name}', str(path))
    return check_block(name, block.body, fast=fast)


def main(argv: list[str] | None = None) -> int:
    """``python -m unicycle_experiments.campaign_docs [--full] [NAME ...]``: check the
    campaign pages (default: every one of :data:`CAMPAIGNS` and ``chapter5``)."""
    import argparse
    ap = argparse.ArgumentParser(prog='campaign_docs', description=main.__doc__)
    ap.add_argument('names', nargs='*', default=[*CAMPAIGNS, 'chapter5', 'readme'])
    ap.add_argument('--full', action='store_true', help='re-run every run, not a sample')
    args = ap.parse_args(argv)
    status = 0
    for name in args.names:
        problems = check_page(name, fast=not args.full)
        print(f'{name}: ' + ('ok' if not problems else f'{len(problems)} problem(s)'))
        for p in problems:
            print(f'  {p}')
        status = status or (1 if problems else 0)
    return status


if __name__ == '__main__':
    raise SystemExit(main())
