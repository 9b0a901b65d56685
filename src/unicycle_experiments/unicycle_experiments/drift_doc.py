"""The drift page's numbers: the robot's own estimate against the truth and the envelope
the sensor model predicts (:mod:`unicycle_analysis.drift`).

:data:`SCENARIO` runs in process for each of :data:`SEEDS` (sensor noise and bias walk on,
as configured) and once with ``plant.noise`` off (only the initial bias stays); every run's
drift (own estimate - truth) is compared with :class:`~unicycle_analysis.drift.DriftModel`
built from ``robot.sensors``.  Blocks of ``docs/results/drift.md``: ``model`` (the
parameters and the predicted terms at the end of the run), ``table`` (a row per run) and
``summary``; ``--write-docs`` also draws ``docs/results/drift/drift_envelope.png``.

:func:`check_block` re-runs the seeds and compares exactly (lockstep runs are
deterministic); ``fast`` re-runs only the first two seeds' rows of ``table`` (the
``model`` block is cheap and always checked whole).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from unicycle_analysis.drift import DriftModel, RunDrift, run_drift
from unicycle_analysis.summary import judge_run
from unicycle_model.config import load_robot_params
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from .doc_blocks import line_differences, repo_root, write_block

__all__ = ['SCENARIO', 'SEEDS', 'DriftRow', 'drift_row', 'format_block', 'check_block', 'main']

_MODULE = 'unicycle_experiments.drift_doc'
COMMAND = f'python -m {_MODULE} --write-docs'
PAGE = Path('docs/results/drift.md')
FIGURE = Path('docs/results/drift/drift_envelope.png')
BLOCK_PAGES = {'model': PAGE, 'table': PAGE, 'summary': PAGE}
SCENARIO = 'heading_drift'
SEEDS = tuple(range(1, 11))
#: seeds of the fast check's rows
FAST_SEEDS = SEEDS[:2]
_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class DriftRow:
    """One run: its drift, the envelope's verdict on it, and the scenario's verdict.

    :param seed: the run's seed
    :param noise: sensor noise and bias walk on
    :param drift: the run's drift and envelope
    :param model: the envelope's model
    :param estimate_error_max: max |own estimate - setpoint| once settled [rad]
    :param truth_error_max: max |truth - setpoint| once settled [rad]
    :param passed: the scenario's verdict (judged on the own estimate)
    """

    seed: int
    noise: bool
    drift: RunDrift
    model: DriftModel
    estimate_error_max: float
    truth_error_max: float
    passed: bool

    @property
    def z_end(self) -> float:
        """Heading drift at the end, minus the predicted mean, in predicted sigmas."""
        t = float(self.drift.t[-1])
        sigma = float(self.model.heading_sigma(t))
        mean = float(self.model.heading_mean(t))
        return (float(self.drift.heading_error[-1]) - mean) / sigma if sigma > 0 else math.nan


def _files() -> list[Path]:
    return default_params_files()


def drift_row(seed: int, noise: bool = True) -> DriftRow:
    """Run :data:`SCENARIO` with ``seed`` (``plant.noise`` = ``noise``) and measure it."""
    files = _files()
    scenario = dataclasses.replace(resolve_scenario(SCENARIO), seed=seed)
    over = {} if noise else {'plant.noise': False}
    run = run_inprocess(files, scenario, plant_overrides=over).series()
    model = DriftModel.from_params(load_robot_params(files), noise=noise)
    metrics, verdict = judge_run(scenario, run)
    return DriftRow(seed, noise, run_drift(run, model), model,
                    metrics.estimate_heading_error_max, metrics.heading_error_max,
                    verdict.passed)


def rows(seeds: Sequence[int] = SEEDS, quiet: bool = True) -> list[DriftRow]:
    """A row per seed, then (``quiet``) the noise-free run of the first seed."""
    out = [drift_row(s) for s in seeds]
    if quiet:
        out.append(drift_row(seeds[0], noise=False))
    return out


_HEADER = ('| seed | sensors | heading drift at the end | predicted mean ± σ | z | '
           'max \\|position error\\| | bound at the end | inside (heading, position) | '
           'own estimate max error | truth max error | verdict |\n'
           '|---|---|---|---|---|---|---|---|---|---|---|')


def _row_line(r: DriftRow) -> str:
    d, m = r.drift, r.model
    t = float(d.t[-1])
    z = r.z_end
    return (f'| {r.seed} | {"noise, walk, bias" if r.noise else "bias only"} | '
            f'{d.heading_error[-1] * _DEG:+.2f}° | '
            f'{float(m.heading_mean(t)) * _DEG:+.2f}° ± {float(m.heading_sigma(t)) * _DEG:.2f}° | '
            f'{"–" if math.isnan(z) else f"{z:+.2f}"} | {float(np.max(d.position_error)):.2f} m | '
            f'{float(d.position_bound[-1]):.2f} m | '
            f'{"yes" if d.heading_inside else "no"}, {"yes" if d.position_inside else "no"} | '
            f'{r.estimate_error_max * _DEG:.1f}° | {r.truth_error_max * _DEG:.1f}° | '
            f'{"PASS" if r.passed else "FAIL"} |')


def format_model(model: DriftModel, t: float, speed: float) -> str:
    """The model's parameters and its predicted terms at ``t`` [s] and ``speed`` [m/s]."""
    h = model.heading_terms(t)
    p = model.position_terms(t, speed)
    quantization = 'off' if model.rate_step == 0.0 else f'{model.rate_step:g} rad/s'
    sensors = (
        f'Sensor model (`robot.sensors`): sample period T = {model.period * 1e3:.2f} ms, '
        f'initial yaw-gyro bias b0 = {model.bias_initial:g} rad/s, bias walk q = '
        f'{model.bias_walk:g} rad/s/√s, rate-gyro noise σr = {model.rate_noise:g} rad/s, '
        f'tachometer noise σw = {model.speed_noise:g} rad/s per sample, quantization '
        f'{quantization}; filter lag τ = {model.lag * 1e3:.1f} ms; wheel radius '
        f'{model.wheel_radius:.4f} m.')
    return '\n'.join([
        textwrap.fill(sensors, width=92, break_on_hyphens=False),
        '',
        f'Predicted at t = {t:.1f} s and {speed:.3f} m/s:',
        '',
        '| term | heading | position |',
        '|---|---|---|',
        f'| bias b0 (mean) | {float(model.heading_mean(t)) * _DEG:+.2f}° | '
        f'{float(model.position_mean(t, speed)):.2f} m across |',
        f'| rate random walk (σ) | {float(h["rate_random_walk"]) * _DEG:.2f}° | '
        f'{float(p["cross_rate_random_walk"]):.2f} m across |',
        f'| angle random walk (σ) | {float(h["angle_random_walk"]) * _DEG:.3f}° | '
        f'{float(p["cross_angle_random_walk"]):.3f} m across |',
        f'| speed noise (σ) | – | {float(p["along_speed_noise"]):.4f} m along |',
        f'| quantization (σ) | {float(h["quantization"]) * _DEG:.3f}° | (in the white terms) |',
    ])


def format_summary(rs: Sequence[DriftRow]) -> str:
    """How the noisy runs sit in the envelope, and the noise-free residual."""
    noisy = [r for r in rs if r.noise]
    z = np.array([r.z_end for r in noisy])
    inside = sum(r.drift.heading_inside and r.drift.position_inside for r in noisy)
    lines = [f'{inside} of {len(noisy)} runs stay inside the {3:g}σ envelope at every sample '
             f'(heading and position); the heading drift at the end is {_sigmas(z)} from the '
             f'predicted mean (RMS of z {float(np.sqrt(np.mean(z ** 2))):.2f}; 1 if the model '
             'is right).']
    passed = sum(r.passed for r in noisy)
    truth_worst = max(r.truth_error_max for r in noisy) * _DEG
    est_worst = max(r.estimate_error_max for r in noisy) * _DEG
    lines.append(f'Judged on its own estimate the controller passes {passed} of {len(noisy)}: '
                 f'worst {est_worst:.1f}° against the setpoint, while the truth is up to '
                 f'{truth_worst:.1f}° off it (the drift).')
    for r in rs:
        if not r.noise:
            d, m = r.drift, r.model
            residual = d.heading_error - m.heading_mean(d.t)
            lines.append(f'Bias only (seed {r.seed}, noise off): the drift is b0 t '
                         f'{float(m.heading_mean(d.t[-1])) * _DEG:+.2f}° at the end, measured '
                         f'{float(d.heading_error[-1]) * _DEG:+.2f}°; the residual is '
                         f'{float(np.max(np.abs(residual))) * _DEG:.2f}° at most (the lag '
                         f'while turning) and {float(residual[-1]) * _DEG:+.2f}° at the end '
                         '(the sampled integration of the yaw motion, not in the envelope).')
    return '\n'.join(textwrap.fill(ln, width=92, initial_indent='* ', subsequent_indent='  ',
                                    break_on_hyphens=False) for ln in lines)


def _sigmas(z: np.ndarray) -> str:
    return f'{float(np.min(z)):+.2f}σ to {float(np.max(z)):+.2f}σ'


def format_block(name: str, rs: Sequence[DriftRow]) -> str:
    """The text of block ``name``."""
    if name == 'model':
        r = rs[0]
        return format_model(r.model, float(r.drift.t[-1]), r.drift.speed)
    if name == 'table':
        return '\n'.join([_HEADER, *(_row_line(r) for r in rs)])
    if name == 'summary':
        return format_summary(rs)
    raise KeyError(name)


def draw(rs: Sequence[DriftRow], path: Path) -> Path:
    """The heading and position drift of every run against the envelope."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    noisy = [r for r in rs if r.noise]
    model = noisy[0].model
    t = noisy[0].drift.t
    fig, (ax_h, ax_p) = plt.subplots(1, 2, figsize=(11, 4.2))
    mean, sigma = model.heading_mean(t) * _DEG, model.heading_sigma(t) * _DEG
    ax_h.fill_between(t, mean - 3 * sigma, mean + 3 * sigma, color='0.88', label='mean ± 3σ')
    ax_h.fill_between(t, mean - sigma, mean + sigma, color='0.75', label='mean ± σ')
    ax_h.plot(t, mean, 'k--', lw=1, label='b0 t')
    for r in noisy:
        ax_h.plot(r.drift.t, r.drift.heading_error * _DEG, lw=0.8)
    for r in rs:
        if not r.noise:
            ax_h.plot(r.drift.t, r.drift.heading_error * _DEG, 'k', lw=1.4, label='noise off')
    ax_h.set_xlabel('t [s]')
    ax_h.set_ylabel('own estimate - true heading [deg]')
    ax_h.legend(loc='upper left', fontsize=8)
    ax_h.set_title(f'heading drift, {SCENARIO}, seeds {noisy[0].seed}-{noisy[-1].seed} '
                   '(lag allowance not drawn)', fontsize=10)
    ax_p.fill_between(t, 0, noisy[0].drift.position_bound, color='0.88', label='bound (3σ)')
    for r in noisy:
        ax_p.plot(r.drift.t, r.drift.position_error, lw=0.8)
    ax_p.set_xlabel('t [s]')
    ax_p.set_ylabel('|own position estimate - truth| [m]')
    ax_p.legend(loc='upper left', fontsize=8)
    ax_p.set_title('position drift (dead reckoning)')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-run the seeds and compare block ``name`` exactly; ``fast``: only the rows of
    :data:`FAST_SEEDS` of ``table`` (and ``summary`` is then not re-derived)."""
    if name not in BLOCK_PAGES:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCK_PAGES)})']
    if name == 'model':
        return line_differences(body, format_block(name, [drift_row(SEEDS[0])]), COMMAND)
    if fast:
        if name == 'summary':
            return []
        lines = body.strip().splitlines()
        derived = [_row_line(drift_row(s)) for s in FAST_SEEDS]
        documented = [ln for ln in lines if any(ln.startswith(f'| {s} | noise')
                                                for s in FAST_SEEDS)]
        if documented != derived:
            return [f'documented rows {documented!r}, derived {derived!r} (regenerate: '
                    f'{COMMAND})']
        return []
    return line_differences(body, format_block(name, rows()), COMMAND)


def main(argv: list[str] | None = None) -> int:
    """Print the blocks; ``--write-docs`` writes them and the figure."""
    ap = argparse.ArgumentParser(prog='drift_doc', description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true',
                    help=f'write the blocks of {PAGE} and {FIGURE}')
    args = ap.parse_args(argv)
    rs = rows()
    for name in BLOCK_PAGES:
        print(format_block(name, rs), end='\n\n')
    if args.write_docs:
        root = repo_root()
        draw(rs, root / FIGURE)
        for name, page in BLOCK_PAGES.items():
            if write_block(root / page, f'{_MODULE}:{name}', format_block(name, rs)):
                print(f'drift_doc: wrote {page}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
