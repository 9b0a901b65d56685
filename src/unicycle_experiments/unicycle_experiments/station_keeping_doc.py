"""The station-keeping results page's "Always rolling" section: design, runs, path plots.

* ``design``: the hold mode's figure-eight as :func:`unicycle_teleop.station_keeping.
  design_figure_eight` gives it for the shipped ``teleop.*`` and ``robot.*`` parameters;
* ``runs``: the ``station_keeping`` scenario in process (the graph's trajectory), seeds
  1-3 for its 120 s and seed 1 for 400 s: the largest distance from the start of the truth
  and of the robot's own estimate (:class:`unicycle_viz.dead_reckoning.DeadReckoning` of
  the recorded sensors: the commander's own estimate, the same code on the same samples),
  the estimate's error at the end, roll, turntable, verdict;
* the figure ``docs/results/station_keeping_paths.png``: both paths of those runs;
* ``turntable``: what sets the turntable speed in the figure: the yaw momentum balance
  frame/turntable (:func:`yaw_momentum_ratio`) against runs with and without the tire's
  yaw friction, at three wheel speeds and two periods (:data:`TURNTABLE_RUNS`);
* ``speeds``: the hold speed's choice: the scenario at each of :data:`SPEEDS`, seeds
  :data:`SPEED_SEEDS`, the largest turntable speed over the seeds against
  :data:`TURNTABLE_MARGIN` of the over-speed limit;
* ``centring``: the turntable-centring law over long holds: 400 s runs, seeds
  :data:`SPEED_SEEDS`, at the shipped separation and at :data:`CENTRING_OFF` (practically
  off), the period mean of the true turntable speed and its peak.

``python -m unicycle_experiments.station_keeping_doc [--write-docs]`` prints the blocks
(and writes them and the figure).  The check compares the text exactly (lockstep runs
are deterministic); ``fast`` checks the design only.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from unicycle_analysis.summary import judge_run
from unicycle_model.lateral import lateral_coefficients
from unicycle_model.params import RobotParams
from unicycle_plant.params import PlantParams
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import Scenario, parse_scenario, resolve_scenario
from unicycle_sim.inprocess import InProcessRun, node_paramset, run_inprocess
from unicycle_teleop.station_keeping import DAMPING, FigureEightDesign, design_figure_eight
from unicycle_teleop.teleop_params import TeleopParams
from unicycle_viz.dead_reckoning import DeadReckoning

from .doc_blocks import repo_root, write_block

__all__ = ['SCENARIO', 'RUNS', 'TURNTABLE_RUNS', 'design', 'yaw_momentum_ratio',
           'TurntableRow', 'turntable_rows', 'format_turntable', 'RunRow', 'run_rows',
           'SPEEDS', 'SPEED_SEEDS', 'TURNTABLE_MARGIN', 'SpeedRow', 'speed_rows',
           'format_speeds', 'CENTRING_OFF', 'CentringRow', 'centring_rows',
           'format_centring',
           'format_design', 'format_runs', 'check_block', 'main']

SCENARIO = 'station_keeping'
#: (seed, duration [s]) of the documented runs.
RUNS: tuple[tuple[int, float], ...] = ((1, 120.0), (2, 120.0), (3, 120.0), (1, 400.0))
#: (wheel speed Omega_h [rad/s], rate_fraction, tire yaw friction on) of the turntable
#: runs (seed 1, 120 s): the shipped design, it without the tire's yaw friction, and
#: slower ones, one at a 25 % longer period.
TURNTABLE_RUNS: tuple[tuple[float, float, bool], ...] = (
    (2.5, 1.0, True), (2.5, 1.0, False), (2.0, 1.0, True), (1.0, 1.0, True),
    (1.0, 0.8, True))
#: Hold speeds Omega_h [rad/s] of the speed choice (``rate_fraction`` as shipped).
SPEEDS: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5, 3.0)
#: Seeds of the speed choice.
SPEED_SEEDS: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
#: The hold speed is the lowest whose largest turntable speed over the seeds stays
#: below this fraction of ``plant.turntable_overspeed_limit`` [1].
TURNTABLE_MARGIN = 0.85
#: ``centring_separation`` of the comparison's "practically off" runs (its upper bound).
CENTRING_OFF = 100.0
#: Duration of the centring comparison's runs [s].
CENTRING_DURATION = 400.0
_MODULE = 'unicycle_experiments.station_keeping_doc'
COMMAND = f'python -m {_MODULE} --write-docs'
PAGE = Path('docs/results/station_keeping.md')
FIGURE = Path('docs/results/station_keeping_paths.png')
BLOCKS = ('design', 'runs', 'turntable', 'speeds', 'centring')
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
        ('swing ramp-in time T_r', f'{d.ramp_time:.1f} s',
         'ramp offset of the centre (along, across)',
         f'({d.centre_offset[0]:.2f}, {d.centre_offset[1]:.2f}) m'),
        ('largest distance from the entry point', f'{d.entry_distance:.2f} m',
         'turntable slope s_t (measured)', f'{d.turntable_slope:g} rad/s per rad'),
        ('turntable centring rate k_c', f'{d.centring_rate:.4f} 1/s',
         'centring time constant 1/k_c', f'{1.0 / d.centring_rate:.0f} s'),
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


def _scenario(seed: int, duration: float, wheel_speed: float | None = None,
              rate_fraction: float | None = None, tire_friction: bool = True,
              centring_separation: float | None = None) -> Scenario:
    base = resolve_scenario(SCENARIO)
    if (seed == base.seed and duration == base.duration and wheel_speed is None
            and rate_fraction is None and tire_friction and centring_separation is None):
        return base
    doc = yaml.safe_load(base.raw_text)
    doc.update(seed=seed, duration=duration)
    commander = doc['parameters']['commander']
    if wheel_speed is not None:
        doc['initial']['wheel_speed'] = wheel_speed
        commander['teleop.station_keeping.wheel_speed'] = wheel_speed
    if rate_fraction is not None:
        commander['teleop.station_keeping.rate_fraction'] = rate_fraction
    if centring_separation is not None:
        commander['teleop.station_keeping.centring_separation'] = centring_separation
    if not tire_friction:
        doc['parameters']['plant'].update({'robot.tire.coulomb_coefficient': 0.0,
                                           'robot.tire.coulomb_max': 0.0})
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


def yaw_momentum_ratio(robot: RobotParams) -> float:
    """Turntable speed (relative to the frame) per frame yaw rate that the yaw momentum
    balance demands when no torque acts about the vertical axis [1].

    The frame + wheel (``I_f``, :attr:`~unicycle_model.lateral.LateralCoefficients.
    frame_inertia`), the turntable (``I_t``) and the yaw-motor rotor (``I_r``, turning at
    ``n_t`` times the turntable's relative speed) start at rest; with the tire's yaw
    friction aside the total yaw momentum stays zero,
    ``I_f psidot + I_t (psidot + w_t) + I_r (psidot + n_t w_t) = 0``, so
    ``w_t = -ratio * psidot`` with ``ratio = (I_f + I_t + I_r) / (I_t + n_t I_r)``
    (1.174 for ``config/robot.yaml``).

    :param robot: physical parameters
    """
    c = lateral_coefficients(robot)
    i_rotor = c.yaw_rotor_reflected / c.n_t ** 2
    return ((c.frame_inertia + c.turntable_spin_inertia + i_rotor)
            / (c.turntable_spin_inertia + c.n_t * i_rotor))


@dataclass(frozen=True)
class TurntableRow:
    """One turntable run (:data:`TURNTABLE_RUNS`), true states.

    :param wheel_speed: Omega_h [rad/s]
    :param period: the figure's period [s]
    :param tire_friction: the tire's yaw friction on
    :param max_abs_turntable_speed: [rad/s]
    :param overspeed_time: time over ``plant.turntable_overspeed_limit`` [s]
    :param per_yaw_rate: least-squares slope of turntable speed on frame yaw rate [1]
        and its correlation coefficient
    :param per_heading: the same on the heading turned since the start [rad/s per rad]
    """

    wheel_speed: float
    period: float
    tire_friction: bool
    max_abs_turntable_speed: float
    overspeed_time: float
    per_yaw_rate: tuple[float, float]
    per_heading: tuple[float, float]


def _fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    return float(np.polyfit(x, y, 1)[0]), float(np.corrcoef(x, y)[0, 1])


def turntable_rows() -> list[TurntableRow]:
    """The turntable runs (about 5 s of CPU in all)."""
    files = default_params_files()
    teleop = node_paramset(files, 'commander', TeleopParams, 'teleop')
    robot = node_paramset(files, 'commander', RobotParams, 'robot')
    base = resolve_scenario(SCENARIO)
    rows = []
    for wheel_speed, fraction, friction in TURNTABLE_RUNS:
        sc = _scenario(base.seed, base.duration, wheel_speed, fraction, friction)
        run = run_inprocess(files, sc)
        metrics, _ = judge_run(sc, run.series())
        d = design_figure_eight(dataclasses.replace(teleop.station_keeping,
                                                    wheel_speed=wheel_speed,
                                                    rate_fraction=fraction),
                                teleop.shaping.heading_rate_limit, robot.wheel.radius)
        turntable = np.array([s.turntable_speed for s in run.truth])
        yaw_rate = np.array([s.yaw_rate for s in run.truth])
        heading = np.array([s.heading for s in run.truth])
        rows.append(TurntableRow(
            wheel_speed=wheel_speed, period=d.period, tire_friction=friction,
            max_abs_turntable_speed=metrics.max_abs_turntable_speed,
            overspeed_time=metrics.turntable_overspeed_time,
            per_yaw_rate=_fit(yaw_rate, turntable),
            per_heading=_fit(heading - heading[0], turntable)))
    return rows


def format_turntable(rows: list[TurntableRow], ratio: float, limit: float) -> str:
    """The turntable runs as a Markdown table, the momentum ratio and the limit above it."""
    out = [f'Yaw momentum balance (tire yaw friction aside): turntable speed = '
           f'−{ratio:.3f} × frame yaw rate. Over-speed limit {limit:g} rad/s.', '',
           '| Ω_h | period | tire yaw friction | max \\|turntable\\| | over-speed | '
           'turntable on yaw rate: slope (r) | turntable on heading turned: slope (r) |',
           '|---|---|---|---|---|---|---|']
    for r in rows:
        out.append(f'| {r.wheel_speed:g} rad/s | {r.period:.1f} s | '
                   f'{"on" if r.tire_friction else "off"} | '
                   f'{r.max_abs_turntable_speed:.1f} rad/s | {r.overspeed_time:.1f} s | '
                   f'{r.per_yaw_rate[0]:.2f} ({r.per_yaw_rate[1]:.2f}) | '
                   f'{r.per_heading[0]:.2f} rad/s per rad ({r.per_heading[1]:.2f}) |')
    return '\n'.join(out)


@dataclass(frozen=True)
class SpeedRow:
    """The scenario at one hold speed over :data:`SPEED_SEEDS` (120 s each).

    :param wheel_speed: Omega_h [rad/s]
    :param entry_distance: the design's largest distance from the entry point [m]
    :param truth_max: largest true distance from the start over the seeds [m]
    :param max_abs_turntable_speed: largest over the seeds [rad/s]
    :param overspeed_time: summed over the seeds [s]
    :param per_heading: mean over the seeds of the slope of turntable speed on heading
        turned [rad/s per rad]
    :param falls: runs that fell
    """

    wheel_speed: float
    entry_distance: float
    truth_max: float
    max_abs_turntable_speed: float
    overspeed_time: float
    per_heading: float
    falls: int


def speed_rows() -> list[SpeedRow]:
    """The speed choice's runs (about 15 s of CPU in all)."""
    files = default_params_files()
    teleop = node_paramset(files, 'commander', TeleopParams, 'teleop')
    robot = node_paramset(files, 'commander', RobotParams, 'robot')
    base = resolve_scenario(SCENARIO)
    rows = []
    for wheel_speed in SPEEDS:
        d = design_figure_eight(dataclasses.replace(teleop.station_keeping,
                                                    wheel_speed=wheel_speed),
                                teleop.shaping.heading_rate_limit, robot.wheel.radius)
        peak = over = dist = 0.0
        slopes, falls = [], 0
        for seed in SPEED_SEEDS:
            sc = _scenario(seed, base.duration, wheel_speed)
            run = run_inprocess(files, sc)
            metrics, _ = judge_run(sc, run.series())
            truth = np.array([(st.x, st.y) for st in run.truth])
            heading = np.array([st.heading for st in run.truth])
            turntable = np.array([st.turntable_speed for st in run.truth])
            peak = max(peak, metrics.max_abs_turntable_speed)
            over += metrics.turntable_overspeed_time
            dist = max(dist, float(np.max(np.hypot(*(truth - truth[0]).T))))
            slopes.append(_fit(heading - heading[0], turntable)[0])
            falls += int(run.fell)
        rows.append(SpeedRow(wheel_speed=wheel_speed, entry_distance=d.entry_distance,
                             truth_max=dist, max_abs_turntable_speed=peak,
                             overspeed_time=over, per_heading=float(np.mean(slopes)),
                             falls=falls))
    return rows


def format_speeds(rows: list[SpeedRow], limit: float, shipped: float) -> str:
    """The speed choice as a Markdown table, the speeds under the margin below."""
    bound = TURNTABLE_MARGIN * limit
    out = [f'Seeds {SPEED_SEEDS[0]}–{SPEED_SEEDS[-1]}, 120 s each. Margin: max '
           f'\\|turntable\\| below {TURNTABLE_MARGIN:g} × {limit:g} = {bound:.2f} rad/s.', '',
           '| Ω_h | largest distance from the entry point (design) | max distance, truth | '
           'max \\|turntable\\| | over-speed (all seeds) | turntable on heading turned | '
           'falls |', '|---|---|---|---|---|---|---|']
    for r in rows:
        out.append(f'| {r.wheel_speed:g} rad/s | {r.entry_distance:.2f} m | '
                   f'{r.truth_max:.2f} m | {r.max_abs_turntable_speed:.1f} rad/s | '
                   f'{r.overspeed_time:.1f} s | {r.per_heading:.2f} rad/s per rad | '
                   f'{r.falls} |')
    under = [f'{r.wheel_speed:g}' for r in rows
             if r.max_abs_turntable_speed < bound and r.falls == 0]
    out += ['', f'Under the margin: {", ".join(under) or "none"} rad/s (by the largest '
                f'turntable speed over the seeds); shipped '
                f'`teleop.station_keeping.wheel_speed`: {shipped:g} rad/s.']
    return '\n'.join(out)


@dataclass(frozen=True)
class CentringRow:
    """One long hold of the centring comparison (true states).

    :param seed: scenario seed
    :param separation: ``centring_separation`` [1]
    :param mean_rms: RMS of the true turntable speed's mean over one figure period [rad/s]
    :param mean_max: largest |that mean| [rad/s]
    :param max_abs_turntable_speed: [rad/s]
    :param truth_max: largest true distance from the start [m]
    :param fell: the robot fell
    """

    seed: int
    separation: float
    mean_rms: float
    mean_max: float
    max_abs_turntable_speed: float
    truth_max: float
    fell: bool


def centring_rows() -> list[CentringRow]:
    """The centring comparison (about 20 s of CPU in all)."""
    files = default_params_files()
    d = design()
    shipped = d.centre_frequency / d.centring_rate
    robot = node_paramset(files, 'commander', RobotParams, 'robot')
    n = max(1, round(d.period * robot.sensors.sample_rate))
    rows = []
    for separation in (shipped, CENTRING_OFF):
        for seed in SPEED_SEEDS:
            sc = _scenario(seed, CENTRING_DURATION, centring_separation=separation)
            run = run_inprocess(files, sc)
            turntable = np.array([st.turntable_speed for st in run.truth])
            mean = np.convolve(turntable, np.ones(n) / n, 'valid')
            truth = np.array([(st.x, st.y) for st in run.truth])
            rows.append(CentringRow(
                seed=seed, separation=separation,
                mean_rms=float(np.sqrt(np.mean(mean ** 2))),
                mean_max=float(np.max(np.abs(mean))),
                max_abs_turntable_speed=float(np.max(np.abs(turntable))),
                truth_max=float(np.max(np.hypot(*(truth - truth[0]).T))), fell=run.fell))
    return rows


def format_centring(rows: list[CentringRow], limit: float) -> str:
    """The centring comparison as a Markdown table."""
    d = design()
    out = [f'{CENTRING_DURATION:g} s holds. Centring separation {CENTRING_OFF:g}: '
           f'1/k_c = {CENTRING_OFF / d.centre_frequency:.0f} s, practically off. '
           f'Over-speed limit {limit:g} rad/s.', '',
           '| centring separation | seed | period mean of the turntable: RMS | its max '
           '\\|·\\| | max \\|turntable\\| | max distance, truth | fell |',
           '|---|---|---|---|---|---|---|']
    for r in rows:
        out.append(f'| {r.separation:g} | {r.seed} | {r.mean_rms:.2f} rad/s | '
                   f'{r.mean_max:.2f} rad/s | {r.max_abs_turntable_speed:.1f} rad/s | '
                   f'{r.truth_max:.2f} m | {"yes" if r.fell else "no"} |')
    return '\n'.join(out)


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
    if name == 'turntable':
        files = default_params_files()
        robot = node_paramset(files, 'commander', RobotParams, 'robot')
        limit = node_paramset(files, 'plant', PlantParams, 'plant').turntable_overspeed_limit
        return format_turntable(turntable_rows(), yaw_momentum_ratio(robot), limit)
    if name in ('speeds', 'centring'):
        files = default_params_files()
        limit = node_paramset(files, 'plant', PlantParams, 'plant').turntable_overspeed_limit
        if name == 'centring':
            return format_centring(centring_rows(), limit)
        return format_speeds(speed_rows(), limit, d.wheel_speed)
    return format_runs(rows if rows is not None else run_rows(), d.radius)


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-derive the block and compare exactly; ``fast``: the runs are not re-run."""
    if name not in BLOCKS:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCKS)})']
    if fast and name in ('runs', 'turntable', 'speeds', 'centring'):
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
    texts = {'design': derive('design'), 'runs': derive('runs', rows),
             'turntable': derive('turntable'), 'speeds': derive('speeds'),
             'centring': derive('centring')}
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
