"""The neural-network section of the chapter-3 page (fig 3.8-3.10), written and checked.

Three blocks of ``docs/results/chapter3.md``:

* ``training``: the shipped weights' pre-training, from the metadata ``friction_train``
  wrote into ``config/friction_nn_weights.yaml`` and ``friction_nn_weights_fig3_9.yaml``
  (samples, teacher RMS, training and held-out error, weights kept);
* ``plant``: the compensators on the plant (in process, seeds 1-3, five scenarios): roll
  RMS after 5 s [deg] and, for the networks, the NN error RMS against the teacher RMS over
  the second half of the run [N*m];
* ``online``: a fresh network learning on line (``nn_learning_rate`` 0.3, ``speed_steps``,
  seed 1): the RMS of F-hat - F over the RMS of F per 10 s window.

``python -m unicycle_experiments.nn_doc [--write-docs]`` prints (and writes) them;
:func:`check_block` re-derives them exactly (deterministic runs: tolerance none; about a
hundred 40-60 s runs in process, a few seconds of CPU).
"""

from __future__ import annotations

import argparse
import functools
import math
import re
import sys
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_analysis.friction_metrics import window_mask
from unicycle_friction.neural import load_weights
from unicycle_scenario.locate import config_dir

from .doc_blocks import line_differences, repo_root, write_block
from .friction_eval import Case, run_case

__all__ = ['BLOCK_PAGES', 'format_block', 'check_block', 'main']

_MODULE = 'unicycle_experiments.nn_doc'
COMMAND = f'python -m {_MODULE} --write-docs'
BLOCK_PAGES = {'training': Path('docs/results/chapter3.md'),
               'plant': Path('docs/results/chapter3.md'),
               'online': Path('docs/results/chapter3.md')}
SCENARIOS = ('default', 'push', 'speed_steps', 'surface_transition', 'high_speed')
SEEDS = (1, 2, 3)
_FRICTION = 'friction_compensator'

#: Rows of the plant table: label, variant, further friction values.
ROWS: tuple[tuple[str, str, Mapping[str, Any]], ...] = (
    ('baseline (eq 2.14)', 'baseline', {}),
    ('`mrac_all` (all fixes, dither)', 'mrac_all', {}),
    ('nn, shipped weights, on-line', 'nn', {}),
    ('nn, shipped weights, frozen', 'nn', {'friction.nn_online_learning': False}),
    ('nn, fig 3.9 inputs, on-line', 'nn_fig3_9', {}),
    ('nn, fresh 2-input, rate 0.05', 'nn', {'friction.nn_weights_file': ''}),
)


def _rms(x: np.ndarray) -> float:
    v = np.asarray(x, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v ** 2))) if v.size else math.nan


def _run(scenario: str, variant: str, seed: int, extra: Mapping[str, Any]) -> Case:
    return run_case(scenario, variant, seed, extra={_FRICTION: dict(extra)} if extra else None)


def _plant_cell(cases: Sequence[Case], network: bool) -> str:
    roll = np.mean([_rms(c.series.truth['roll'][window_mask(c.series.t, 5.0)]) for c in cases])
    text = f'{math.degrees(float(roll)):.2f}'
    if network:
        err, teacher = [], []
        for c in cases:
            late = window_mask(c.series.t, c.series.t[-1] / 2.0)
            err.append(_rms(c.parameter('NN error F_hat')[late]))
            teacher.append(_rms(c.parameter('teacher')[late]))
        text += f' / {np.mean(err):.2f} vs {np.mean(teacher):.2f}'
    return text


def _format_plant() -> str:
    out = ['| method | ' + ' | '.join(SCENARIOS) + ' |', '|---|' + '---|' * len(SCENARIOS)]
    falls = runs = 0
    for label, variant, extra in ROWS:
        cells = []
        for sc in SCENARIOS:
            cases = [_run(sc, variant, s, extra) for s in SEEDS]
            falls += sum(c.metrics.fell for c in cases)
            runs += len(cases)
            cells.append(_plant_cell(cases, variant.startswith('nn')))
        out.append(f'| {label} | ' + ' | '.join(cells) + ' |')
    out += ['', f'{falls} of {runs} runs fell.']
    return '\n'.join(out)


def _format_online() -> str:
    lines = []
    for label, inputs in (('with Γ_gs as an input', ['yaw_rate', 'wheel_speed', 'torque_gs']),
                          ('with the fig 3.9 inputs', ['yaw_rate', 'wheel_speed'])):
        c = _run('speed_steps', 'nn', 1, {'friction.nn_weights_file': '',
                                          'friction.nn_learning_rate': 0.3,
                                          'friction.nn_inputs': inputs})
        t = c.series.t
        err, teacher = c.parameter('NN error F_hat'), c.parameter('teacher')
        ratios = []
        for start in np.arange(0.0, t[-1] - 10.0 + 0.5 * (t[1] - t[0]), 10.0):   # whole windows
            w = window_mask(t, float(start), float(start) + 10.0)
            ratios.append(f'{_rms(err[w]) / _rms(teacher[w]):.2f}')
        lines.append(f'* {label}: {", ".join(ratios)} (roll RMS '
                     f'{math.degrees(c.metrics.rms_roll):.2f}°).')
    return '\n'.join(lines)


def _meta(name: str) -> Mapping[str, str]:
    return load_weights(config_dir() / name).metadata


def _format_training() -> str:
    full, pruned = _meta('friction_nn_weights.yaml'), _meta('friction_nn_weights_fig3_9.yaml')
    samples = sum(int(n) for n in
                  re.findall(r'\((\d+) samples\)', full.get('bags', '')))
    kept = re.search(r'(\d+) weights kept of (\d+)', full.get('structure', ''))
    return (f'There were {samples} samples, with a teacher RMS of '
            f'{float(full["teacher_rms_N_m"]):.2f} N·m. After {full["epochs"]} epochs the '
            f'3-input network\'s error is {float(full["train_rms_N_m"]):.2f} N·m '
            f'({float(full["holdout_rms_N_m"]):.2f} held out) and the 2-input network\'s '
            f'{float(pruned["train_rms_N_m"]):.2f} N·m ({float(pruned["holdout_rms_N_m"]):.2f}). '
            + (f'Pruning at 0.1 keeps {kept[1]} of {kept[2]} weights. ' if kept else '')
            + '(From the metadata `friction_train` wrote into the shipped weights files.)')


@functools.cache
def format_block(name: str) -> str:
    """The text of block ``name`` (computed once per process).

    :raises KeyError: for a name that is not one of :data:`BLOCK_PAGES`.
    """
    if name == 'training':
        return textwrap.fill(_format_training(), width=92, break_on_hyphens=False)
    if name == 'plant':
        return _format_plant()
    if name == 'online':
        return '\n'.join(textwrap.fill(x, width=92, subsequent_indent='  ',
                                       break_on_hyphens=False)
                         for x in _format_online().splitlines())
    raise KeyError(f'{_MODULE}: no block {name!r}; it writes {", ".join(BLOCK_PAGES)}')


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-derive block ``name`` and compare it line by line (exactly)."""
    del fast         # about a hundred runs in process: seconds of CPU
    if name not in BLOCK_PAGES:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCK_PAGES)})']
    return line_differences(body, format_block(name), COMMAND)


def main(argv: list[str] | None = None) -> int:
    """Print the blocks; ``--write-docs`` writes them into the chapter-3 page."""
    ap = argparse.ArgumentParser(prog='nn_doc', description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true', help='write the blocks')
    args = ap.parse_args(argv)
    for name in BLOCK_PAGES:
        print(format_block(name), end='\n\n')
    if args.write_docs:
        for name, page in BLOCK_PAGES.items():
            if write_block(repo_root() / page, f'{_MODULE}:{name}', format_block(name)):
                print(f'nn_doc: wrote {page}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
