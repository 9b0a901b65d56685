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
import math
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_control import design_cli
from unicycle_control.lateral import LateralController
from unicycle_control.lateral_design import (
    closed_loop_matrix,
    lateral_discrete_model,
    thesis_inner_gains,
)
from unicycle_control.lateral_response import heading_step_response
from unicycle_control.params import load_lateral_params
from unicycle_model.config import load_robot_params
from unicycle_model.lateral import lateral_matrices
from unicycle_model.longitudinal import longitudinal_model
from unicycle_scenario.locate import config_dir

from .doc_blocks import line_differences, repo_root, write_block
from .friction_eval import Case, default_variant, run_case

__all__ = ['BLOCK_PAGES', 'analysis_rows', 'format_block', 'check_block', 'main']

_MODULE = 'unicycle_experiments.chapter4_doc'
COMMAND = f'python -m {_MODULE} --write-docs'
BLOCK_PAGES = {'chapter2': Path('docs/results/chapter4.md'),
               'plant': Path('docs/results/chapter4.md'),
               'analysis': Path('docs/results/chapter4.md'),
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


def _rho(m: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(m))))


def _margin(a: np.ndarray, b: np.ndarray, k: np.ndarray, lo: float, hi: float) -> float:
    """The loop-gain scale at the edge of stability between a stable ``lo`` and an unstable
    ``hi`` (bisection, 30 halvings)."""
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if _rho(a - mid * b @ k[None, :]) < 1.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _range(xs: Sequence[float], fmt: str) -> str:
    a, b = format(min(xs), fmt), format(max(xs), fmt)
    return a if a == b else (f'{a} … {b}' if min(xs) < 0 else f'{a}–{b}')


def _format_chapter2() -> str:
    """Chapter 2's loops on the configured robot: the pitch model's poles (eq 2.3), the eq
    2.6-2.8 inner loop, the five-state loop with our outer gains, a 20° heading step."""
    cfg = config_dir()
    robot = load_robot_params([cfg / 'robot.yaml'])
    lat = load_lateral_params([cfg / 'control.yaml'])
    a_c, _ = longitudinal_model(robot).state_space()
    pitch = sorted(np.linalg.eigvals(a_c).real, reverse=True)
    inner = []
    for w in np.linspace(0.4, 5.0, 24):
        a, b = lateral_matrices(robot, float(w))
        inner.append(np.linalg.eigvals(a - b @ thesis_inner_gains(float(w))[None, :]))
    pair = [e[np.abs(e.imag) > 1e-6][0] for e in inner]
    real = [float(e[np.abs(e.imag) <= 1e-6][0].real) for e in inner]
    ctrl = LateralController(robot, lat)
    speeds = np.linspace(0.5, 5.7, 27)
    rho, low, high, late = [], [], [], []
    for w in speeds:
        a, b = lateral_discrete_model(robot, float(w))
        k = ctrl.gains_at(float(w))
        rho.append(_rho(closed_loop_matrix(robot, float(w), k)))
        low.append(_margin(a, b, k, 1.0, 0.0))
        high.append(_margin(a, b, k, 1.0, 20.0))
        d = np.zeros((6, 6))
        d[:5, :5] = a
        d[:5, 5] = b[:, 0]
        d[5, :5] = -k
        late.append(_rho(d))
    ref = math.radians(20.0)
    settle, over, counter, roll = [], [], [], []
    for w in (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.7):
        out = heading_step_response(robot, ctrl, w, ref)
        heading = out[:, 0]
        t = np.arange(1, heading.size + 1) * robot.sample_period_s
        outside = np.nonzero(np.abs(heading - ref) > 0.05 * ref)[0]
        settle.append(float(t[outside[-1]]) if outside.size else 0.0)
        over.append(100.0 * (heading.max() - ref) / ref)
        counter.append(-100.0 * heading.min() / ref)
        roll.append(math.degrees(float(np.max(np.abs(out[:, 1])))))
    stable = max(rho) < 1.0
    return '\n'.join(textwrap.fill(x, width=92, subsequent_indent='  ',
                                   break_on_hyphens=False) for x in [
        '* **Longitudinal:** the poles of our pitch model are '
        + ', '.join(f'{p:+.3f}' for p in pitch) + ' rad/s; eq 2.3 implies +3.53, −3.70 and '
        '−0.116.',
        f'* **Lateral inner loop** (eq 2.6–2.8, with the two labels swapped back): '
        f'{"stable" if max(float(e.real.max()) for e in inner) < 0 else "NOT stable"} from '
        f'0.4 to 5 rad/s, with poles {_range([p.real for p in pair], ".2f")} '
        f'± {_range([abs(p.imag) for p in pair], ".2f")}j and {_range(real, ".2f")} rad/s.',
        f'* **Five-state loop with our outer gains:** {"stable" if stable else "NOT stable"} '
        f'over 0.5–5.7 rad/s (largest |z| {max(rho):.3f}), for a loop gain scaled by '
        f'×{max(low):.2f} to ×{min(high):.2f} at every speed; with one extra sample of delay '
        f'{"still stable" if max(late) < 1.0 else "unstable"} (largest |z| {max(late):.3f}).',
        '* **Heading step** of 20° over 0.5–5.7 rad/s (the core against the linear model): '
        f'it settles (5 %) in {_range(settle, ".1f")} s and overshoots by '
        f'{_range(over, ".0f")} %, because the integrator\'s error area must return to '
        f'zero. It starts with a {_range(counter, ".0f")} % countersteer the wrong way '
        f'(non-minimum phase) and shows at most {max(roll):.1f}° of roll.',
    ])


def _on_plant(scenario: str, lateral: dict[str, Any], seed: int | None = None,
              variant: str | None = None) -> Case:
    """``scenario`` in process with ``variant`` (default: the default compensator) and
    ``lateral`` values."""
    label = variant or default_variant()
    if label is None:
        raise RuntimeError('config/friction.yaml selects no variant of the friction table')
    return run_case(scenario, label, seed, extra={'lateral_controller': lateral})


def _format_plant() -> str:
    """Chapter 4's laws on the emulated plant (in process) and the Ω̇ filter on the LPV
    simulator."""
    cfg = config_dir()
    robot = load_robot_params([cfg / 'robot.yaml'])
    lat = load_lateral_params([cfg / 'control.yaml'])
    fl = {'lateral.law': 'feedback_lti'}
    soft = {**fl, 'lateral.z_design_source': 'lqr', 'lateral.z_design_speed': 0.5}

    def deg(x: float) -> str:
        return f'{math.degrees(x):.1f}°'

    def tt(case: Case) -> str:
        v = np.abs(np.asarray(case.series.truth['turntable_speed'], dtype=float))
        return f'{float(np.nanmax(v)):.0f} rad/s'

    soft_default, soft_steps = _on_plant('default', soft), _on_plant('speed_steps', soft)
    eig_default, eig_steps = _on_plant('default', fl), _on_plant('speed_steps', fl)
    taus = []
    for tau in (0.0, 0.05, 0.1, 0.2):
        limit, hi = design_cli.fig_4_14_stability_limit(robot, lat, 'feedback_lti', tau)
        taus.append(f'none below {hi:g} Hz at τ = {tau:g}' if limit is None
                    else f'{limit:.2f} Hz at τ = {tau:g} s')
    lin = _ours(analysis_rows(), 'fig 4.14 loss of stability, feedback_linearized [Hz]')
    sources = []
    for source, tau in (('measured', 0.0), ('measured', 0.1), ('setpoint', 0.0),
                        ('setpoint', 0.6)):
        c = _on_plant('speed_steps', {**fl, 'lateral.omega_rate_source': source,
                                      'lateral.omega_rate_filter_tau': tau})
        sources.append(f'{deg(c.metrics.max_abs_roll)} ({source}, τ = {tau:g} s)')
    lqg = [_on_plant('fig4_15_lqg', {}, seed, 'baseline') for seed in (1, 2, 6)]
    lqg_roll = [math.degrees(c.metrics.max_abs_roll) for c in lqg]
    lqg_mrac = [_on_plant('fig4_15_lqg', {}, seed) for seed in (1, 2, 6)]
    lqg_mrac_roll = [math.degrees(c.metrics.max_abs_roll) for c in lqg_mrac]
    lines = [
        '* **The eq 4.104 poles** (`z_design_source: lqr` at 0.5 rad/s: −3.01 ± 0.09j, −4.13) '
        f'are too soft on the emulated plant, with its friction, stiction and noise: on '
        f'`default` the heading error reaches {deg(soft_default.metrics.heading_error_max)} '
        f'(max |roll| {deg(soft_default.metrics.max_abs_roll)}); on `speed_steps` the '
        f'turntable reaches {tt(soft_steps)}'
        + (f' and the robot falls at {soft_steps.metrics.fall_time:.1f} s'
           if soft_steps.metrics.fell else '') + '.',
        '* **With the eq 2.6–2.8 eigenvalues** (the default `z_design_source`), '
        f'`feedback_lti` gives max |roll| of {deg(eig_default.metrics.max_abs_roll)} on '
        f'`default` and {deg(eig_steps.metrics.max_abs_roll)} on `speed_steps`, heading error '
        f'max {deg(eig_default.metrics.heading_error_max)} and '
        f'{deg(eig_steps.metrics.heading_error_max)}.',
        '* **Ω̇ filter on the LPV simulator** (fig 4.14a\'s sinusoid), the frequency at which '
        '`feedback_lti` loses stability: ' + ', '.join(taus)
        + f'; `feedback_linearized` (no Ω̇ term) loses it at {lin} Hz.',
        '* **Ω̇ source on the plant** (`speed_steps`, slow speed changes), max |roll|: '
        + ', '.join(sources) + '.',
        f'* **`fig4_15_lqg`** (seeds 1, 2, 6): max |roll| {_range(lqg_roll, ".1f")}° with its '
        f'pinned eq 2.14 (`baseline`), {_range(lqg_mrac_roll, ".1f")}° with the default '
        'compensator' + (', no fall' if not any(c.metrics.fell for c in lqg + lqg_mrac)
                         else ', with a fall') + ': the LQG is marginal on the plant.',
    ]
    return '\n'.join(textwrap.fill(x, width=92, subsequent_indent='  ',
                                   break_on_hyphens=False) for x in lines)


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
    if name == 'chapter2':
        return _format_chapter2()
    if name == 'plant':
        return _format_plant()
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
    return line_differences(body, format_block(name, analysis_rows()), COMMAND)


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
