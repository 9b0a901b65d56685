"""Fore-aft station keeping: the Floquet map checked on the linear and nonlinear plants.

``python -m unicycle_experiments.fore_aft [--write-docs]`` prints (and writes into
``docs/results/station_keeping.md``, section *Fore–aft oscillation*) two generated blocks:

``map``
    the Floquet stability map of ``design floquet`` (:mod:`unicycle_control.periodic_stability`)
    over the default grid, with the figure ``design_out/floquet_stability_map.png``;
``runs``
    in-process runs of :data:`BASE_SCENARIO` (the oscillation ``A cos(2 pi f t)`` from its
    crest, 120 s) at each point of :data:`CHECK_POINTS` (inside and outside the map's
    stable region), :data:`SEEDS` seeds each, on the linear plant (``plant.fidelity:
    linear``, the model the map linearizes, with noise, friction and the turntable) and
    on the nonlinear three-body plant: falls, which angle passed the fall limit first,
    roll, pitch, turntable speed, and the station (largest distance from the start);
``couplings``
    the spinning turntable's gyroscopic roll-pitch terms of the three-body linearization
    beside the wheel's own roll-yaw terms (what the linear plant leaves out);
``variants``
    the nonlinear runs again with lateral-controller variants (:data:`VARIANTS`).

The check (:func:`check_block`) recomputes the blocks and compares them exactly; with
``fast`` only the map and the couplings (~3 s; the runs take ~30 s).
"""

from __future__ import annotations

import os

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from dataclasses import dataclass  # noqa: E402

import numpy as np  # noqa: E402

from unicycle_control.design_cli import floquet_figure  # noqa: E402
from unicycle_control.lateral import LateralController  # noqa: E402
from unicycle_control.params import LateralParams  # noqa: E402
from unicycle_control.periodic_stability import (  # noqa: E402
    DEFAULT_AMPLITUDES,
    DEFAULT_FREQUENCIES,
    fore_aft_excursion,
    format_stability_table,
    monodromy,
    stability_map,
)
from unicycle_model.config import load_paramset  # noqa: E402
from unicycle_model.params import RobotParams  # noqa: E402
from unicycle_model.signals import Setpoint  # noqa: E402
from unicycle_model.threebody import (  # noqa: E402
    STATE_NAMES,
    ThreeBodyModel,
    ThreeBodyParams,
    upright_rolling_state,
)
from unicycle_scenario.locate import default_params_files  # noqa: E402
from unicycle_scenario.spec import Scenario, parse_scenario  # noqa: E402
from unicycle_scenario.timeline import SetpointTimeline, SpeedProfile  # noqa: E402
from unicycle_scenario.topics import NAMESPACE  # noqa: E402
from unicycle_sim.inprocess import run_inprocess  # noqa: E402

from .doc_blocks import line_differences, repo_root, write_block  # noqa: E402

__all__ = ['BASE_SCENARIO', 'CHECK_POINTS', 'SEEDS', 'FIDELITIES', 'PointResult',
           'base_scenario', 'fore_aft_scenario', 'run_point', 'format_block', 'check_block',
           'main']

PAGE = 'docs/results/station_keeping.md'
BLOCKS = ('map', 'runs', 'couplings', 'variants')
COMMAND = 'python -m unicycle_experiments.fore_aft --write-docs'
_MODULE = 'unicycle_experiments.fore_aft'
#: The study's scenario (amplitude, frequency and seed replaced per run).  Not shipped in
#: config/scenarios: no amplitude and frequency keep the nonlinear plant up (the page).
BASE_SCENARIO = """\
name: fore_aft_oscillation
description: >
  Fore-aft oscillation through zero wheel speed, 3 cos(2 pi 0.1 t) rad/s, default lateral
  law, heading 0 held; 120 s.
duration: 120.0
seed: 1
initial: {wheel_speed: 3.0, heading_deg: 0.0, roll_deg: 0.5}
setpoints: []
speed_profile: {kind: sinusoid, t: 0.0, mean: 0.0, amplitude: 3.0, frequency_hz: 0.1,
                phase_deg: 90.0}
criteria:
  no_fall: true
"""
#: (A [rad/s], f [Hz]) run on the plants: points the linear map calls stable, then unstable.
CHECK_POINTS: tuple[tuple[float, float], ...] = (
    (1.0, 0.1), (2.0, 0.1), (3.0, 0.05), (3.0, 0.1), (3.0, 0.2), (5.0, 0.1), (5.0, 0.2),
    (5.7, 0.05), (0.5, 0.1), (5.0, 0.3), (1.0, 0.5), (3.0, 1.0))
SEEDS = (1, 2, 3)
FIDELITIES = ('linear', 'nonlinear')
#: Lateral-controller variants tried on the nonlinear plant (seed 1, first three points
#: the map calls stable with A >= 3 rad/s): spin-up management, no heading servo, law.
VARIANTS: tuple[tuple[str, dict[str, object]], ...] = (
    ('default', {}),
    ('turntable_speed_gain 0.1', {'lateral.turntable_speed_gain': 0.1}),
    ('turntable_speed_gain 0.3', {'lateral.turntable_speed_gain': 0.3}),
    ('heading_servo off', {'lateral.heading_servo': False}),
    ('law feedback_lti', {'lateral.law': 'feedback_lti'}),
)
VARIANT_POINTS = ((3.0, 0.1), (5.0, 0.1), (5.0, 0.2))
#: Relative turntable speed [rad/s] and wheel speed [rad/s] of the coupling comparison.
COUPLING_TURNTABLE_SPEED = 10.0
COUPLING_WHEEL_SPEED = 3.0


def base_scenario() -> Scenario:
    """:data:`BASE_SCENARIO`, parsed (validated against the setpoint limits)."""
    return parse_scenario(BASE_SCENARIO, '<fore_aft>')


def fore_aft_scenario(base: Scenario, amplitude: float, frequency: float,
                      seed: int) -> Scenario:
    """``base`` with the oscillation ``A cos(2 pi f t)`` (from its crest, initial wheel
    speed A) and the seed replaced."""
    heading = base.initial.heading
    profile = SpeedProfile('sinusoid', 0.0, mean=0.0, amplitude=amplitude,
                           frequency=frequency, phase=0.5 * math.pi)
    return dataclasses.replace(
        base, seed=seed, initial=dataclasses.replace(base.initial, wheel_speed=amplitude),
        timeline=SetpointTimeline(Setpoint(amplitude, heading), (), profile))


@dataclass(frozen=True)
class PointResult:
    """Runs at one (A, f) on one plant, one entry per seed.

    :param fidelity: ``plant.fidelity`` of the runs
    :param fall_times: time of the fall [s], ``None`` for a run that did not fall
    :param fall_axes: ``'roll'`` or ``'pitch'``: the angle beyond the fall limit first
        (``''`` without a fall)
    :param max_roll: max |roll| [rad]; :param max_pitch: max |pitch| [rad] (truth)
    :param station: max distance of the contact point from the start [m]
    :param turntable: max |turntable speed| [rad/s]
    """

    amplitude: float
    frequency: float
    fidelity: str
    fall_times: tuple[float | None, ...]
    fall_axes: tuple[str, ...]
    max_roll: tuple[float, ...]
    max_pitch: tuple[float, ...]
    station: tuple[float, ...]
    turntable: tuple[float, ...]


def run_point(amplitude: float, frequency: float, fidelity: str,
              seeds: Sequence[int] = SEEDS,
              lateral: dict[str, object] | None = None) -> PointResult:
    """The scenario at (A, f) for each seed, in-process on the plant of ``fidelity``.

    :param lateral: ``lateral_controller`` parameter overrides (flat, ``lateral.*``).
    """
    files = default_params_files()
    base = base_scenario()
    if lateral:
        base = dataclasses.replace(base, node_params={'lateral_controller': dict(lateral)})
    falls: list[float | None] = []
    axes: list[str] = []
    roll, pitch, station, tt = [], [], [], []
    for seed in seeds:
        run = run_inprocess(files, fore_aft_scenario(base, amplitude, frequency, seed),
                            plant_overrides={'plant.fidelity': fidelity})
        truth = run.truth
        x = np.array([s.x for s in truth])
        y = np.array([s.y for s in truth])
        falls.append(run.sim_time if run.fell else None)
        last = truth[-1]
        axes.append('' if not run.fell else
                    ('roll' if abs(last.roll) >= abs(last.pitch) else 'pitch'))
        roll.append(max(abs(s.roll) for s in truth))
        pitch.append(max(abs(s.pitch) for s in truth))
        station.append(float(np.max(np.hypot(x - x[0], y - y[0]))))
        tt.append(max(abs(s.turntable_speed) for s in truth))
    return PointResult(amplitude, frequency, fidelity, tuple(falls), tuple(axes), tuple(roll),
                       tuple(pitch), tuple(station), tuple(tt))


def _robot_and_lateral() -> tuple[RobotParams, LateralParams]:
    files = default_params_files()
    robot = load_paramset(files, f'{NAMESPACE}/lateral_controller', RobotParams, 'robot')
    lat = load_paramset(files, f'{NAMESPACE}/lateral_controller', LateralParams, 'lateral')
    return robot, lat


def _format_map() -> str:
    robot, lat = _robot_and_lateral()
    smap = stability_map(robot, lat, np.array(DEFAULT_AMPLITUDES),
                         np.array(DEFAULT_FREQUENCIES))
    return (f'Law `{lat.law}`, `Omega = A sin(2 pi f t)`; each cell: spectral radius of the '
            'monodromy (bold: unstable, >= 1) / peak roll gain through a zero crossing.\n\n'
            + format_stability_table(smap))


def _span(values: Sequence[float], scale: float = 1.0, fmt: str = '.1f') -> str:
    lo, hi = min(values) * scale, max(values) * scale
    return format(lo, fmt) if format(lo, fmt) == format(hi, fmt) else \
        f'{format(lo, fmt)}–{format(hi, fmt)}'


def _format_runs(results: Sequence[PointResult]) -> str:
    robot, lat = _robot_and_lateral()
    ctrl = LateralController(robot, lat)
    n = len(results[0].fall_times)
    lines = [f'{n} seeds per point and plant, 120 s each; ranges over the seeds (angles in '
             'degrees, turntable speed in rad/s, station: largest distance from the start '
             '[m]; fore-aft p-p: the linear travel 2 r_w A/(2 pi f) [m]).',
             '',
             '| A [rad/s] | f [Hz] | map rho / gain | fore-aft p-p [m] | plant | falls (at [s]) '
             '| first past the limit | max roll | max pitch | max turntable | station |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for r in results:
        fl = monodromy(robot, ctrl, lat, r.amplitude, r.frequency)
        falls = [t for t in r.fall_times if t is not None]
        fall_text = f'{len(falls)}/{n}' + (f' ({_span(falls, fmt=".0f")})' if falls else '')
        axes = ', '.join(sorted({a for a in r.fall_axes if a})) or '–'
        stable = f'{fl.spectral_radius:.2g} / {fl.peak_roll_gain:.2g}'
        if not fl.stable:
            stable = f'**{stable}**'
        deg = 180.0 / math.pi
        lines.append(
            f'| {r.amplitude:g} | {r.frequency:g} | {stable} | '
            f'{fore_aft_excursion(robot, r.amplitude, r.frequency):.1f} | {r.fidelity} | '
            f'{fall_text} | {axes} | {_span(r.max_roll, deg)} | {_span(r.max_pitch, deg)} | '
            f'{_span(r.turntable)} | {_span(r.station)} |')
    return '\n'.join(lines)


def _format_variants() -> str:
    lines = ['Nonlinear plant, seed 1, 120 s: time of the fall [s] (– : no fall).', '',
             '| lateral controller | ' + ' | '.join(f'A {a:g}, f {f:g}' for a, f in
                                                   VARIANT_POINTS) + ' |',
             '|---|' + '---|' * len(VARIANT_POINTS)]
    for name, over in VARIANTS:
        cells = []
        for a, f in VARIANT_POINTS:
            t = run_point(a, f, 'nonlinear', seeds=(1,), lateral=over).fall_times[0]
            cells.append('–' if t is None else f'{t:.1f}')
        lines.append(f'| {name} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def _format_couplings() -> str:
    robot, _ = _robot_and_lateral()
    model = ThreeBodyModel(ThreeBodyParams.from_robot(robot))
    roll_rate, pitch_rate, yaw_rate, turntable = (STATE_NAMES.index(n)
                                                  for n in ('u2', 'u3', 'u1', 'u5'))

    def jac(omega: float, tt: float) -> np.ndarray:
        x = upright_rolling_state(omega)
        x[turntable] = tt
        return model.jacobian(x.tolist(), (model.steady_wheel_torque(omega), 0.0, 0.0, 0.0))[0]
    spin = jac(0.0, COUPLING_TURNTABLE_SPEED)
    wheel = jac(COUPLING_WHEEL_SPEED, 0.0)
    return (f'Three-body linearization, wheel at rest, turntable at '
            f'{COUPLING_TURNTABLE_SPEED:g} rad/s relative to the frame: '
            f'∂(pitch acc)/∂(roll rate) = {spin[pitch_rate, roll_rate]:.2f}, '
            f'∂(roll acc)/∂(pitch rate) = {spin[roll_rate, pitch_rate]:.2f} 1/s; '
            f'the wheel\'s own gyroscopic coupling at {COUPLING_WHEEL_SPEED:g} rad/s, '
            f'turntable at rest: ∂(roll acc)/∂(yaw rate) = {wheel[roll_rate, yaw_rate]:.2f}, '
            f'∂(yaw acc)/∂(roll rate) = {wheel[yaw_rate, roll_rate]:.2f} 1/s.')


def format_block(name: str) -> str:
    """The text of block ``name`` (``map`` or ``nonlinear``)."""
    if name == 'map':
        return _format_map()
    if name == 'runs':
        return _format_runs([run_point(a, f, fid) for a, f in CHECK_POINTS
                             for fid in FIDELITIES])
    if name == 'variants':
        return _format_variants()
    if name == 'couplings':
        return _format_couplings()
    raise KeyError(f'{_MODULE}: no block {name!r}; it writes {", ".join(BLOCKS)}')


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Recompute the block and compare line by line; ``fast`` checks only the map."""
    if name not in BLOCKS:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCKS)})']
    if fast and name in ('runs', 'variants'):
        return []
    return line_differences(body, format_block(name), COMMAND)


def main(argv: list[str] | None = None) -> int:
    """Print the blocks; ``--write-docs`` writes them and the map figure."""
    ap = argparse.ArgumentParser(prog='fore_aft', description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true',
                    help=f'write the blocks of {PAGE} and design_out/floquet_stability_map.png')
    args = ap.parse_args(argv)
    texts = {name: format_block(name) for name in BLOCKS}
    for text in texts.values():
        print(text, end='\n\n')
    if args.write_docs:
        root = repo_root()
        robot, lat = _robot_and_lateral()
        floquet_figure(stability_map(robot, lat, np.array(DEFAULT_AMPLITUDES),
                                     np.array(DEFAULT_FREQUENCIES)),
                       root / 'design_out' / 'floquet_stability_map.png')
        for name, text in texts.items():
            if write_block(root / PAGE, f'{_MODULE}:{name}', text):
                print(f'fore_aft: wrote {PAGE} ({name})', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
