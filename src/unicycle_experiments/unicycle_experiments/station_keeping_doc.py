"""The station-keeping results page's "Always rolling" section: design, runs, path plots.

* ``design``: the hold mode's figure-eight as :func:`unicycle_teleop.station_keeping.
  design_figure_eight` gives it for the shipped ``teleop.*`` and ``robot.*`` parameters;
* ``runs``: the ``station_keeping`` scenario in process (the graph's trajectory), seeds
  1-3 for its 120 s and seed 1 for 400 s: the largest distance from the start of the truth
  and of the robot's own estimate (:class:`unicycle_viz.dead_reckoning.DeadReckoning` of
  the recorded sensors: the commander's own estimate, the same code on the same samples),
  the estimate's error at the end, roll, turntable, verdict;
* the figure ``docs/results/station_keeping_paths.png``: both paths of those runs.

``python -m unicycle_experiments.station_keeping_doc [--write-docs]`` prints the blocks
(and writes them and the figure).  The check compares the text exactly (lockstep runs
are deterministic); ``fast`` checks the design only.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from unicycle_analysis.summary import judge_run
from unicycle_model.params import RobotParams
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import Scenario, parse_scenario, resolve_scenario
from unicycle_sim.inprocess import InProcessRun, node_paramset, run_inprocess
from unicycle_teleop.station_keeping import DAMPING, FigureEightDesign, design_figure_eight
from unicycle_teleop.teleop_params import TeleopParams
from unicycle_viz.dead_reckoning import DeadReckoning

from .doc_blocks import repo_root, write_block

__all__ = ['SCENARIO', 'RUNS', 'design', 'RunRow', 'run_rows', 'format_design', 'format_runs',
           'check_block', 'main']

SCENARIO = 'station_keeping'
#: (seed, duration [s]) of the documented runs.
RUNS: tuple[tuple[int, float], ...] = ((1, 120.0), (2, 120.0), (3, 120.0), (1, 400.0))
_MODULE = 'unicycle_experiments.station_keeping_doc'
COMMAND = f'python -m {_MODULE} --write-docs'
PAGE = Path('docs/results/station_keeping.md')
FIGURE = Path('docs/results/station_keeping_paths.png')
BLOCKS = ('design', 'runs')
_DEG = 180.0 / math.pi


def design() -> FigureEightDesign:
    """The figure-eight of the shipped parameters."""
    files = default_params_files()
    teleop = node_paramset(files, 'commander', TeleopParams, 'teleop')
    robot = node_paramset(files, 'commander', RobotParams, 'robot')
    return design_figure_eight(teleop.station_keeping, teleop.shaping.heading_rate_limit,
                               robot.wheel.radius)


def format_design(d: FigureEightDesign) -> str:
    """The design as a Markdown table."""
    k_e, k_i = d.gains
    rows = [
        ('wheel speed Ω_h', f'{d.wheel_speed:g} rad/s', 'contact speed v = r_w Ω_h',
         f'{d.speed:.4f} m/s'),
        ('heading swing a (first zero of J₀)', f'{d.swing:.4f} rad', 'frequency ω',
         f'{d.frequency:.4f} rad/s'),
        ('period 2π/ω', f'{d.period:.1f} s', 'peak heading-setpoint rate ω(a + 3e)',
         f'{d.peak_heading_rate:.3f} rad/s'),
        ('correction bound e', f'{d.max_correction:g} rad', 'nominal radius (largest distance)',
         f'{d.radius:.3f} m'),
        ('half-width (across)', f'{d.half_width:.3f} m', 'half-length (along)',
         f'{d.half_length:.3f} m'),
        ('centre loop k_e', f'{k_e:.4f} 1/s', 'centre loop k_i', f'{k_i:.5f} 1/s²'),
        ('centre loop damping', f'{DAMPING:g}', 'centre loop natural period',
         f'{2 * math.pi / d.centre_frequency:.0f} s'),
    ]
    out = ['| quantity | value | quantity | value |', '|---|---|---|---|']
    out += [f'| {a} | {b} | {c} | {e} |' for a, b, c, e in rows]
    return '\n'.join(out)


@dataclass(frozen=True)
class RunRow:
    """One documented run.

    :param seed: scenario seed
    :param duration: simulated [s]
    :param truth_max: largest distance of the true contact point from its start [m]
    :param estimate_max: the same of the robot's own estimate [m]
    :param estimate_error_end: |estimate - truth| at the end [m]
    :param max_abs_roll: [deg]
    :param max_abs_turntable_speed: [rad/s]
    :param overspeed_time: time over the turntable speed limit [s]
    :param fell: the robot fell
    :param passed: the scenario's verdict
    :param truth_xy: the true path, (n, 2) [m]
    :param estimate_xy: the estimated path, (n, 2) [m]
    """

    seed: int
    duration: float
    truth_max: float
    estimate_max: float
    estimate_error_end: float
    max_abs_roll: float
    max_abs_turntable_speed: float
    overspeed_time: float
    fell: bool
    passed: bool
    truth_xy: np.ndarray
    estimate_xy: np.ndarray


def _scenario(seed: int, duration: float) -> Scenario:
    base = resolve_scenario(SCENARIO)
    if seed == base.seed and duration == base.duration:
        return base
    doc = yaml.safe_load(base.raw_text)
    doc.update(seed=seed, duration=duration)
    return parse_scenario(yaml.safe_dump(doc, sort_keys=False), f'{SCENARIO} seed {seed}',
                          SCENARIO)


def _estimate(run: InProcessRun, robot: RobotParams, heading: float) -> np.ndarray:
    dr = DeadReckoning(1.0 / robot.sensors.sample_rate, robot.wheel.radius, heading)
    poses = [dr.update(m) for m in run.measurements]
    return np.array([(p.x, p.y) for p in poses])


def run_rows() -> list[RunRow]:
    """The documented runs (about 10 s of CPU in all)."""
    files = default_params_files()
    robot = node_paramset(files, 'commander', RobotParams, 'robot')
    rows = []
    for seed, duration in RUNS:
        sc = _scenario(seed, duration)
        run = run_inprocess(files, sc)
        metrics, verdict = judge_run(sc, run.series())
        truth = np.array([(s.x, s.y) for s in run.truth])
        est = _estimate(run, robot, sc.initial.heading)
        rows.append(RunRow(
            seed=seed, duration=duration,
            truth_max=float(np.max(np.hypot(*(truth - truth[0]).T))),
            estimate_max=float(np.max(np.hypot(*(est - est[0]).T))),
            estimate_error_end=float(np.hypot(*(est[-1] - truth[-1]))),
            max_abs_roll=metrics.max_abs_roll * _DEG,
            max_abs_turntable_speed=metrics.max_abs_turntable_speed,
            overspeed_time=metrics.turntable_overspeed_time, fell=run.fell,
            passed=verdict.passed, truth_xy=truth, estimate_xy=est))
    return rows


def format_runs(rows: list[RunRow], radius: float) -> str:
    """The runs as a Markdown table (bound R from the scenario file)."""
    bound = resolve_scenario(SCENARIO).criteria.max_distance_from_start
    out = [f'Bound R = {bound:g} m (`max_distance_from_start`), nominal radius '
           f'{radius:.3f} m.', '',
           '| seed | run | max distance, truth | max distance, estimate | '
           '\\|estimate − truth\\| at the end | max \\|roll\\| | max \\|turntable\\| | '
           'over-speed | verdict |',
           '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        verdict = ('PASS' if r.passed else 'FAIL') if r.duration == resolve_scenario(
            SCENARIO).duration else ('fell' if r.fell else 'no fall')
        out.append(f'| {r.seed} | {r.duration:g} s | {r.truth_max:.2f} m | '
                   f'{r.estimate_max:.2f} m | {r.estimate_error_end:.2f} m | '
                   f'{r.max_abs_roll:.2f}° | {r.max_abs_turntable_speed:.1f} rad/s | '
                   f'{r.overspeed_time:.1f} s | {verdict} |')
    return '\n'.join(out)


def write_figure(rows: list[RunRow], path: Path, radius: float) -> None:
    """Truth and estimate of every run, one panel each, the bound R drawn."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    bound = resolve_scenario(SCENARIO).criteria.max_distance_from_start or radius
    fig, axes = plt.subplots(1, len(rows), figsize=(4.0 * len(rows), 4.2), squeeze=False)
    circle = np.linspace(0.0, 2 * math.pi, 256)
    for ax, r in zip(axes[0], rows):
        ax.plot(r.truth_xy[:, 0], r.truth_xy[:, 1], lw=1.0, label='truth')
        ax.plot(r.estimate_xy[:, 0], r.estimate_xy[:, 1], lw=1.0, ls='--',
                label='own estimate (dead reckoning)')
        x0, y0 = r.truth_xy[0]
        ax.plot(x0 + bound * np.cos(circle), y0 + bound * np.sin(circle), 'k:', lw=0.8,
                label=f'R = {bound:g} m')
        ax.plot([x0], [y0], 'ko', ms=3)
        ax.set_aspect('equal')
        ax.set_title(f'seed {r.seed}, {r.duration:g} s', fontsize=9)
        ax.set_xlabel('x [m]')
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel('y [m]')
    axes[0][0].legend(fontsize=7, loc='lower left')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def derive(name: str, rows: list[RunRow] | None = None) -> str:
    """The text of block ``name``."""
    d = design()
    if name == 'design':
        return format_design(d)
    return format_runs(rows if rows is not None else run_rows(), d.radius)


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-derive the block and compare exactly; ``fast``: the runs are not re-run."""
    if name not in BLOCKS:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCKS)})']
    if fast and name == 'runs':
        return []
    derived = derive(name)
    if body.strip() != derived.strip():
        return [f'block {name}: documented {body.strip()!r}, derived {derived!r} '
                f'(regenerate: {COMMAND})']
    return []


def main(argv: list[str] | None = None) -> int:
    """Print the blocks; ``--write-docs`` writes them and the figure."""
    ap = argparse.ArgumentParser(prog='station_keeping_doc',
                                 description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true', help='write the blocks and figure')
    args = ap.parse_args(argv)
    rows = run_rows()
    texts = {'design': derive('design'), 'runs': derive('runs', rows)}
    for name, text in texts.items():
        print(f'## {name}\n{text}\n')
    if args.write_docs:
        root = repo_root()
        for name, text in texts.items():
            if write_block(root / PAGE, f'{_MODULE}:{name}', text):
                print(f'station_keeping_doc: wrote {PAGE} ({name})', file=sys.stderr)
        write_figure(rows, root / FIGURE, design().radius)
        print(f'station_keeping_doc: wrote {FIGURE}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
