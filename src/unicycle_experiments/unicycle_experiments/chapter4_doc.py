"""The chapter-4 results page's numbers, from the ``design`` command of unicycle_control.

``docs/results/chapter4.md`` shows the analysis table of ``design --sweep``
(:func:`unicycle_control.design_cli.analysis_rows`: each quantity, the thesis's value, ours,
the difference and why) and the chapter-4 verdicts drawn from its rows; README's chapter-4
bullet quotes the same rows.  This module writes
both blocks (``python -m unicycle_experiments.chapter4_doc --write-docs``, which also
regenerates the figures of ``design_out/`` with ``design --out design_out``) and checks
them (:func:`check_block`: the analysis is recomputed, about a second with the sweep, and
the text must match exactly: the analysis is deterministic, so tolerance none).
"""

from __future__ import annotations

import argparse
import functools
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

from unicycle_control import design_cli
from unicycle_control.params import load_lateral_params
from unicycle_model.config import load_robot_params
from unicycle_scenario.locate import config_dir

from .doc_blocks import repo_root, write_block

__all__ = ['BLOCK_PAGES', 'analysis_rows', 'format_block', 'check_block', 'main']

_MODULE = 'unicycle_experiments.chapter4_doc'
COMMAND = f'python -m {_MODULE} --write-docs'
BLOCK_PAGES = {'analysis': Path('docs/results/chapter4.md'),
               'verdicts': Path('docs/results/chapter4.md'),
               'readme': Path('README.md')}


@functools.lru_cache(maxsize=1)
def analysis_rows() -> tuple[design_cli.Row, ...]:
    """``design --sweep``'s rows, on the configuration's robot and lateral parameters
    (computed once per process: every block of this module quotes them)."""
    cfg = config_dir()
    rows, _ = design_cli.analysis_rows(load_robot_params([cfg / 'robot.yaml']),
                                       load_lateral_params([cfg / 'control.yaml']),
                                       sweep=True)
    return tuple(rows)


def _md(cell: str) -> str:
    return cell.replace('|', '\\|')


def _format_analysis(rows: Sequence[design_cli.Row]) -> str:
    out = ['| quantity | thesis | ours | diff | why |', '|---|---|---|---|---|']
    out += ['| ' + ' | '.join(_md(c) for c in r) + ' |' for r in rows]
    return '\n'.join(out)


def _ours(rows: Sequence[design_cli.Row], quantity: str) -> str:
    for r in rows:
        if r[0] == quantity:
            return r[2]
    raise KeyError(f'design has no row {quantity!r}')


def _num(rows: Sequence[design_cli.Row], quantity: str, fmt: str) -> str:
    return format(float(_ours(rows, quantity)), fmt)


def _stable_to(rows: Sequence[design_cli.Row], law: str) -> str:
    v = _ours(rows, f'fig 4.14 loss of stability, {law} [Hz]')
    return f'stable beyond {v[2:]} Hz' if v.startswith('> ') else f'stable up to {v} Hz'


def _format_verdicts(rows: Sequence[design_cli.Row]) -> str:
    lo, hi = (_num(rows, f'eq 4.120 {b} bound on Omegadot/Omega', '.2f')
              for b in ('lower', 'upper'))
    lo2, hi2 = (_num(rows, f'eq 4.126 {b} bound', '.2f') for b in ('lower', 'upper'))
    fl = _ours(rows, 'fig 4.14 loss of stability, feedback_linearized [Hz]')
    return '\n'.join([
        '| claim | thesis | ours |', '|---|---|---|',
        '| fig 4.14a: without the Ω̇ term the feedback-linearized law loses stability under '
        f'a sinusoidal speed | near 0.8 Hz | at {fl} Hz |',
        '| fig 4.14a: the feedback-LTI\'d law with the Ω̇ term stays stable | stable | '
        f'`feedback_lti` {_stable_to(rows, "feedback_lti")} |',
        '| fig 4.14b: the slowly-varying gain-scheduled design stays stable | stable | '
        f'`lqr_schedule` {_stable_to(rows, "lqr_schedule")} |',
        '| Ω̇/Ω sectors, eq 4.120 / 4.126 | −5.67 … 3.85 (printed, mirrored) | '
        f'{lo} … {hi} and {lo2} … {hi2} |',
        '| periodic-rate disk, eq 4.132 | 3.854 (reused) | ρ = 1/max\\|g\\| = '
        f'{_num(rows, "eq 4.132 |Omegadot/Omega| bound (periodic)", ".2f")} |',
        '| eq 2.5: gains frozen at 0.6 rad/s applied at 0.4 rad/s | −13.5, −2.98, −0.26, '
        f'0.136 ± 2.3j | {_ours(rows, "eq 2.5 eigenvalues, 0.6 rad/s gains at 0.4 rad/s")} |',
    ])


def _format_readme(rows: Sequence[design_cli.Row]) -> str:
    fl = _ours(rows, 'fig 4.14 loss of stability, feedback_linearized [Hz]')
    lo, hi = (_num(rows, f'eq 4.120 {b} bound on Omegadot/Omega', '.2f')
              for b in ('lower', 'upper'))
    return textwrap.fill(
            f'* **Chapter 4, gain scheduling.** Fig 4.14a holds: without the Ω̇ term the '
            f'feedback-linearized law loses stability at {fl} Hz (thesis: 0.8 Hz); the '
            f'feedback-LTI\'d law is {_stable_to(rows, "feedback_lti")}; the printed eq 4.120 '
            f'sector is mirrored ({lo} … {hi}). → [chapter4.md](docs/results/chapter4.md)',
            width=100, subsequent_indent='  ', break_on_hyphens=False)


def format_block(name: str, rows: Sequence[design_cli.Row]) -> str:
    """The text of block ``name`` from ``design``'s rows.

    :raises KeyError: for a name that is not one of :data:`BLOCK_PAGES`.
    """
    if name == 'analysis':
        return _format_analysis(rows)
    if name == 'verdicts':
        return _format_verdicts(rows)
    if name == 'readme':
        return _format_readme(rows)
    raise KeyError(f'{_MODULE}: no block {name!r}; it writes {", ".join(BLOCK_PAGES)}')


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Recompute ``design --sweep`` and compare the block line by line (exactly)."""
    del fast        # the whole analysis takes about a second
    if name not in BLOCK_PAGES:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCK_PAGES)})']
    derived = format_block(name, analysis_rows()).splitlines()
    documented = body.strip('\n').splitlines()
    out = []
    for i in range(max(len(derived), len(documented))):
        a = documented[i] if i < len(documented) else '<missing>'
        b = derived[i] if i < len(derived) else '<missing>'
        if a != b:
            out.append(f'line {i + 1}: documented {a!r}, derived {b!r} (regenerate: {COMMAND})')
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the blocks; ``--write-docs`` writes them and the figures of ``design_out/``."""
    ap = argparse.ArgumentParser(prog='chapter4_doc', description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true',
                    help='write the blocks of docs/results/chapter4.md and design_out/*.png')
    args = ap.parse_args(argv)
    rows = analysis_rows()
    for name in BLOCK_PAGES:
        print(format_block(name, rows), end='\n\n')
    if args.write_docs:
        root = repo_root()
        status = design_cli.main(['--out', str(root / 'design_out')])
        if status:
            return status
        for name, page in BLOCK_PAGES.items():
            if write_block(root / page, f'{_MODULE}:{name}', format_block(name, rows)):
                print(f'chapter4_doc: wrote {page}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
