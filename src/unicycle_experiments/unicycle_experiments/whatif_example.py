"""README's what-if example, run as README gives it and written into README.

README shows ``rerun <default bag> --set lateral.q_heading=4.0`` and ``compare`` of the two
bags, then states what the comparison shows.  :func:`whatif` runs exactly that: the
``default`` scenario recorded in process (``python -m unicycle_sim.run --scenario default
--bag DIR``, the graph's trajectory bit for bit), :func:`unicycle_sim.rerun.rerun` with the
override, and the metrics ``compare`` prints (:func:`unicycle_analysis.compare.run_metrics`)
of both bags.  :func:`format_block` is README's sentence; :func:`check_block` re-runs it
(deterministic lockstep runs: the sentence must match exactly).

``python -m unicycle_experiments.whatif_example [--write-docs]`` prints the sentence (and
writes README's block).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import sys
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path

from unicycle_analysis.compare import run_metrics
from unicycle_analysis.metrics import RunMetrics
from unicycle_bag.bag_reader import load_run
from unicycle_sim import run as sim_run
from unicycle_sim.rerun import rerun

from .doc_blocks import repo_root, write_block

__all__ = ['SCENARIO', 'OVERRIDE', 'WhatIf', 'whatif', 'format_block', 'check_block', 'main']

#: The recorded run and the override of README's example.
SCENARIO = 'default'
OVERRIDE = 'lateral.q_heading=4.0'
_MODULE = 'unicycle_experiments.whatif_example'
COMMAND = f'python -m {_MODULE} --write-docs'
BLOCK_PAGES = {'whatif': Path('README.md')}
_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class WhatIf:
    """The metrics of the parent run and of its re-run with :data:`OVERRIDE`."""

    parent: RunMetrics
    rerun: RunMetrics


def whatif(workdir: Path) -> WhatIf:
    """Record :data:`SCENARIO` in process into ``workdir/parent``, re-run it with
    :data:`OVERRIDE` into ``workdir/whatif``, and measure both bags."""
    parent = workdir / 'parent'
    with contextlib.redirect_stdout(io.StringIO()):
        status = sim_run.main(['--scenario', SCENARIO, '--bag', str(parent)])
    if status not in (0, 1):
        raise RuntimeError(f'sim --scenario {SCENARIO} --bag {parent}: exit status {status}')
    result = rerun(parent, [OVERRIDE], out=workdir / 'whatif')
    return WhatIf(run_metrics(load_run(parent), str(parent)),
                  run_metrics(load_run(result.bag), str(result.bag)))


def format_block(w: WhatIf) -> str:
    """README's sentence: the fall (or none), max |roll| and max heading error, parent →
    re-run."""
    fall = (f'the robot falls before the end of the run, at {w.rerun.fall_time:.2f} s'
            if w.rerun.fall_time is not None else 'the robot does not fall')
    return textwrap.fill(
            f'With that override {fall}: max |roll| {w.parent.max_abs_roll * _DEG:.2f}° → '
            f'{w.rerun.max_abs_roll * _DEG:.1f}°, max heading error '
            f'{w.parent.heading_error_max * _DEG:.1f}° → '
            f'{w.rerun.heading_error_max * _DEG:.1f}° (in process, which gives the graph\'s '
            f'run bit for bit).', width=92, break_on_hyphens=False)


def derive() -> str:
    """The block's text, from fresh runs in a temporary directory."""
    with tempfile.TemporaryDirectory(prefix='whatif-') as tmp:
        return format_block(whatif(Path(tmp)))


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-run the example (both forms: it takes two runs of 40 s) and compare the sentence
    exactly (tolerance: none, lockstep runs are deterministic)."""
    del fast
    if name not in BLOCK_PAGES:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCK_PAGES)})']
    derived = derive()
    if body.strip() != derived.strip():
        return [f'documented {body.strip()!r}, derived {derived!r} (regenerate: {COMMAND})']
    return []


def main(argv: list[str] | None = None) -> int:
    """Print README's sentence; ``--write-docs`` writes it into README."""
    ap = argparse.ArgumentParser(prog='whatif_example', description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true', help='write README\'s block')
    args = ap.parse_args(argv)
    text = derive()
    print(text)
    if args.write_docs:
        for name, page in BLOCK_PAGES.items():
            if write_block(repo_root() / page, f'{_MODULE}:{name}', text):
                print(f'whatif_example: wrote {page}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
