"""Every documented number, checked against the code: ``python -m unicycle_experiments.results``.

Every number of README.md and docs/**.md sits in a generated block
(:mod:`.doc_blocks`) whose id names the module that writes it.  This command:

* ``--check`` (the default): scans README.md and every ``docs/**/*.md``, imports each block's
  module and calls its ``check_block(name, body, *, fast)``; the problems of every block are
  printed with the page and block in front, and the exit status is 1 if there is any.  A
  module that cannot be imported, a module without ``check_block``, a block name the
  module does not know and malformed markers are problems too.  ``--fast`` asks every
  module for its cheap check (what CI and ``make results-check`` run);
* ``--write``: runs :data:`REGENERATE`, the commands that write every block (what ``make
  results`` runs), then the full check.

Exit status: 0 every block agrees with the code; 1 a block does not (or a regenerating
command failed); 2 bad arguments.
"""

from __future__ import annotations

import os

# the checks design controllers (small Riccati equations): BLAS threads only contend
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import argparse  # noqa: E402
import importlib  # noqa: E402
import inspect  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from .doc_blocks import BlockError, blocks, repo_root  # noqa: E402

__all__ = ['REGENERATE', 'BlockCheck', 'pages', 'check_page', 'check_pages', 'regenerate',
           'main']

#: The commands that regenerate every generated block, in order, as argument lists
#: (``python -m <module> …``), run from the repository's top directory.
REGENERATE: tuple[tuple[str, ...], ...] = (
    ('unicycle_experiments.friction_eval', '--write-docs', '--out', 'runs/friction_table'),
    ('unicycle_experiments.whatif_example', '--write-docs'),
    ('unicycle_experiments.chapter4_doc', '--write-docs'),
    ('unicycle_experiments.fore_aft', '--write-docs'),
    ('unicycle_experiments.nn_doc', '--write-docs'),
    ('unicycle_experiments.mrac_analysis', '--write-docs'),
    ('unicycle_experiments.mrac_comparisons', '--write-docs', '--jobs', '2'),
    ('unicycle_experiments.friction_figures', '--write-docs'),
    ('unicycle_experiments.drift_doc', '--write-docs'),
    ('unicycle_experiments.station_keeping_doc', '--write-docs'),
    *(('unicycle_experiments.campaign_cli', name, '--workers', '2', '--write-docs')
      for name in ('surface_transitions', 'initial_roll', 'push_envelope', 'parking_lot',
                   'parking_lot_managed', 'long_runs', 'long_runs_wander', 'station_keeping')),
    ('unicycle_experiments.long_runs', '--write-docs'),
)


@dataclass(frozen=True)
class BlockCheck:
    """The outcome of one block's check.

    :param page: the page (relative to the repository when it is inside it)
    :param block_id: ``<module>:<name>``
    :param problems: empty when the documented text agrees with the code
    :param seconds: wall time of the check [s] (for the log, never in a page)
    """

    page: str
    block_id: str
    problems: tuple[str, ...]
    seconds: float


def pages(root: Path) -> list[Path]:
    """README.md and every Markdown page under docs/, sorted."""
    return [root / 'README.md', *sorted((root / 'docs').rglob('*.md'))]


def _checker(module: str) -> Callable[..., Sequence[str]]:
    mod = importlib.import_module(module)
    check = getattr(mod, 'check_block', None)
    if not callable(check):
        raise AttributeError(f'module {module} has no check_block(name, body, *, fast)')
    return check


def check_page(page: Path, *, fast: bool, root: Path | None = None) -> list[BlockCheck]:
    """Check every generated block of ``page``.

    :param root: the repository whose data the checks read (default: :func:`repo_root`);
        a check that takes ``root`` gets it, so a copy of a page elsewhere is checked
        against this repository's code and data
    """
    root = root or repo_root()
    try:
        name = str(page.resolve().relative_to(root.resolve()))
    except ValueError:
        name = str(page)
    try:
        found = blocks(page.read_text(encoding='utf-8'), name)
    except (BlockError, OSError, UnicodeDecodeError) as err:
        return [BlockCheck(name, '-', (str(err),), 0.0)]
    out = []
    for b in found:
        start = time.perf_counter()
        try:
            check = _checker(b.module)
            kwargs: dict[str, Any] = {'fast': fast}
            if 'root' in inspect.signature(check).parameters:
                kwargs['root'] = root
            problems = tuple(check(b.name, b.body, **kwargs))
        except Exception as err:  # an unknown module or a broken check is a problem
            problems = (f'no check: {type(err).__name__}: {err}',)
        out.append(BlockCheck(name, b.block_id, problems, time.perf_counter() - start))
    return out


def check_pages(root: Path | None = None, *, fast: bool,
                only: Sequence[Path] | None = None) -> list[BlockCheck]:
    """Check every block of every page (:func:`pages`, or ``only``)."""
    root = root or repo_root()
    out: list[BlockCheck] = []
    for page in (only if only is not None else pages(root)):
        out += check_page(page, fast=fast, root=root)
    return out


def format_problems(checks: Sequence[BlockCheck]) -> list[str]:
    """One line per problem: ``page: block: problem``."""
    return [f'{c.page}: {c.block_id}: {p}' for c in checks for p in c.problems]


def regenerate(root: Path) -> list[str]:
    """Run :data:`REGENERATE` from ``root``; the commands that failed."""
    failed = []
    for cmd in REGENERATE:
        argv = [sys.executable, '-m', *cmd]
        print('results: ' + ' '.join(['python', '-m', *cmd]), flush=True)
        if subprocess.run(argv, cwd=root, check=False).returncode != 0:
            failed.append(' '.join(cmd))
    return failed


def main(argv: list[str] | None = None) -> int:
    """Entry point (see the module docstring)."""
    ap = argparse.ArgumentParser(prog='results', description=(__doc__ or '').split('\n')[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument('--check', action='store_true', help='check every block (default)')
    mode.add_argument('--write', action='store_true',
                      help='regenerate every block, then check them all')
    ap.add_argument('--fast', action='store_true', help='the cheap check of every block')
    ap.add_argument('--root', type=Path, default=None,
                    help='the repository (default: found from the current directory)')
    ap.add_argument('pages', nargs='*', type=Path,
                    help='check only these pages (default: README.md and docs/**/*.md)')
    args = ap.parse_args(argv)
    if args.write and args.fast:
        ap.error('--write regenerates everything and runs the full check; drop --fast')
    try:
        root = (args.root or repo_root()).resolve()
    except FileNotFoundError as err:
        print(f'results: {err}', file=sys.stderr)
        return 2
    failed = regenerate(root) if args.write else []
    checks = check_pages(root, fast=args.fast, only=args.pages or None)
    for c in checks:
        state = 'ok' if not c.problems else f'{len(c.problems)} problem(s)'
        print(f'results: {c.page}: {c.block_id}: {state} ({c.seconds:.1f} s)')
    problems = format_problems(checks) + [f'regenerating command failed: {f}' for f in failed]
    for p in problems:
        print(p, file=sys.stderr)
    n_pages = len({c.page for c in checks})
    print(f'results: {len(checks)} block(s) on {n_pages} page(s) '
          f'({"fast" if args.fast else "full"} check): '
          + ('all agree with the code' if not problems else f'{len(problems)} problem(s)'))
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
