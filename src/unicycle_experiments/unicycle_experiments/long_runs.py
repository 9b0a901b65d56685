"""The ten-minute runs page, ``docs/results/long_runs.md``: the spin-up's cause, the
management law's design and the judged 600 s rows.

Generated blocks (:mod:`unicycle_experiments.doc_blocks`) of this module:

* ``unicycle_experiments.long_runs:design``: the designed integral gain of the turntable
  spin-up management (:func:`unicycle_control.turntable_management.design_turntable_management`
  with the configured ``lateral.turntable_management_*``) and the numbers behind it;
* ``unicycle_experiments.long_runs:cause``: one 600 s run at 3.3 rad/s (base scenario
  ``long_run``) without and with the management, in process: the gyro bias, the true and
  the estimated heading change, the floor's yaw impulse on the tire against the change of
  the yaw momentum, the end turntable speed, the heading error RMS (truth);
* ``unicycle_experiments.long_runs:hold``: why the hold speed is off zero: 600 s at
  :data:`HOLD_SPEED_RUNS` without management, with it held at zero and at the configured
  hold speed (roll RMS, sign changes of the turntable speed, heading error RMS);
* ``unicycle_experiments.long_runs:table``: the campaigns :data:`CAMPAIGNS`' rows files
  (``docs/results/campaigns/<name>_runs.csv``, written by ``campaign <name>
  --write-docs``), judged per speed: pass = no fall, max |turntable speed| below the
  over-speed limit, no over-speed time, and the 600 s run's roll RMS within
  :data:`ROLL_RMS_MARGIN` of the 40 s run's without management.

``python -m unicycle_experiments.long_runs [--write-docs]`` prints (and writes) them;
:func:`check_block` re-derives them (``cause`` re-runs its two runs: deterministic, exact).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from unicycle_analysis.campaign_report import parse_rows_csv
from unicycle_control.lateral import LateralController
from unicycle_control.params import LateralParams
from unicycle_model.lateral import lateral_coefficients
from unicycle_model.params import RobotParams
from unicycle_plant.params import PlantParams
from unicycle_scenario.campaign import find_campaign, load_campaign
from unicycle_scenario.locate import config_dir, default_params_files
from unicycle_scenario.spec import parse_scenario
from unicycle_sim.inprocess import node_paramset, run_inprocess

from .campaign_docs import rows_path
from .doc_blocks import find_block, line_differences, repo_root, write_block

__all__ = ['CAMPAIGNS', 'ROLL_RMS_MARGIN', 'CAUSE_SPEED', 'HOLD_SPEED_RUNS', 'PAGE',
           'design_body', 'cause_body', 'hold_body', 'table_body', 'check_block', 'main']

_MODULE = 'unicycle_experiments.long_runs'
COMMAND = f'python -m {_MODULE} --write-docs'
PAGE = Path('docs/results/long_runs.md')
#: The campaigns whose rows the table judges (constant speeds, then the wander).
CAMPAIGNS = ('long_runs', 'long_runs_wander')
#: Largest relative growth of roll RMS from the 40 s run to the 600 s run.
ROLL_RMS_MARGIN = 0.20
#: Wheel speed of the ``cause`` runs [rad/s] (``straight``'s).
CAUSE_SPEED = 3.3
#: Wheel speed of the ``hold`` runs [rad/s].
HOLD_SPEED_RUNS = 5.0
_BASE = 'long_run'
_MANAGEMENT = 'parameters.lateral_controller.lateral.turntable_management'
_DEG = 180.0 / math.pi


def _params() -> tuple[RobotParams, LateralParams, PlantParams]:
    files = default_params_files()
    return (node_paramset(files, 'plant', RobotParams, 'robot'),
            node_paramset(files, 'lateral_controller', LateralParams, 'lateral'),
            node_paramset(files, 'plant', PlantParams, 'plant'))


def design_body() -> str:
    """The ``design`` block: the design of the configured parameters."""
    robot, lat, _ = _params()
    on = dataclasses.replace(lat, turntable_management=True)
    d = LateralController(robot, on).turntable_management
    assert d is not None
    return (
        f'| quantity | value |\n|---|---|\n'
        f'| gyro bias designed for, {on.turntable_management_bias_quantile:g} two-sided '
        f'quantile at {on.turntable_management_horizon:g} s | {d.bias_bound:.4f} rad/s |\n'
        f'| excursion of the equilibrium at that bias, '
        f'{on.turntable_management_fraction:g} × {on.turntable_management_allowed_speed:g} '
        f'rad/s | {d.excursion:.2f} rad/s |\n'
        f'| integral gain k_i | {d.integral_gain:.5f} 1/s |\n'
        f'| hold speed ω₀ (equilibrium without bias) | {d.hold_speed:g} rad/s |\n'
        f'| largest reference turn rate, k_i × allowed speed | '
        f'{d.max_reference_rate * _DEG:.2f} °/s |\n'
        f'| slowest heading-loop eigenvalue over the schedule | {d.heading_rate:.4f} rad/s |\n'
        f'| separation, heading rate / k_i | {d.separation:.1f} |\n')


def _cause_run(on: bool, speed: float = CAUSE_SPEED,
               hold_speed: float | None = None) -> dict[str, float]:
    doc = yaml.safe_load((config_dir() / 'scenarios' / f'{_BASE}.yaml').read_text('utf-8'))
    doc['initial']['wheel_speed'] = speed
    lateral: dict[str, Any] = {'lateral.turntable_management': on}
    if hold_speed is not None:
        lateral['lateral.turntable_management_hold_speed'] = hold_speed
    doc['parameters'] = {'lateral_controller': lateral}
    files = default_params_files()
    run = run_inprocess(files, parse_scenario(yaml.safe_dump(doc)))
    robot = node_paramset(files, 'plant', RobotParams, 'robot')
    c = lateral_coefficients(robot)
    period = 1.0 / robot.sensors.sample_rate
    tr = run.truth
    yaw_rate = np.array([t.yaw_rate for t in tr])
    turntable = np.array([t.turntable_speed for t in tr])
    heading = np.array([t.heading for t in tr])
    floor = np.array([t.yaw_friction_torque for t in tr])
    # yaw momentum of frame (+ wheel) and turntable about the vertical axis
    momentum = (c.frame_inertia * yaw_rate
                + c.turntable_spin_inertia * (yaw_rate + turntable))
    measured = np.array([m.yaw_rate for m in run.measurements])
    err = (heading + math.pi) % (2.0 * math.pi) - math.pi
    roll = np.array([t.roll for t in tr])
    crossings = np.count_nonzero(np.diff(np.signbit(turntable)))
    return {
        'roll_rms': float(np.sqrt(np.mean(roll ** 2)) * _DEG),
        'sign_changes_per_minute': 60.0 * crossings / (len(tr) * period),
        'fell': float(run.fell),
        'bias': float(np.mean([t.yaw_gyro_bias for t in tr])),
        'true_turn': float(heading[-1] - heading[0]),
        'estimated_turn': float(np.sum(measured[1:] + measured[:-1]) * 0.5 * period),
        'floor_impulse': float(np.sum(floor[:-1]) * period),
        'momentum_change': float(momentum[-1] - momentum[0]),
        'turntable_end': float(turntable[-1]),
        'turntable_max': float(np.max(np.abs(turntable))),
        'heading_rms': float(np.sqrt(np.mean(err ** 2)) * _DEG),
    }


def cause_body() -> str:
    """The ``cause`` block: the two runs at :data:`CAUSE_SPEED` (in process, 600 s)."""
    off, on = _cause_run(False), _cause_run(True)
    rows = (('mean yaw-gyro bias', 'bias', 'rad/s', '{:.4f}'),
            ('true heading change', 'true_turn', 'rad', '{:.2f}'),
            ("controller's estimated heading change", 'estimated_turn', 'rad', '{:.2f}'),
            ("floor's yaw impulse on the tire", 'floor_impulse', 'N·m·s', '{:.1f}'),
            ('yaw momentum change, frame + turntable', 'momentum_change', 'N·m·s', '{:.1f}'),
            ('turntable speed at the end', 'turntable_end', 'rad/s', '{:.1f}'),
            ('max \\|turntable speed\\|', 'turntable_max', 'rad/s', '{:.1f}'),
            ('heading error RMS (truth)', 'heading_rms', '°', '{:.1f}'))
    out = ['| 600 s at 3.3 rad/s | unit | management off | management on |',
           '|---|---|---|---|']
    for label, key, unit, fmt in rows:
        a, b = (_no_negative_zero(fmt.format(v[key])) for v in (off, on))
        out.append(f'| {label} | {unit} | {a} | {b} |')
    return '\n'.join(out) + '\n'


def hold_body() -> str:
    """The ``hold`` block: 600 s at :data:`HOLD_SPEED_RUNS`' wheel speed, management off,
    on with the hold speed at zero, on with the configured hold speed."""
    _, lat, _ = _params()
    w = HOLD_SPEED_RUNS
    runs = (('off', _cause_run(False, w)), ('on, ω₀ = 0', _cause_run(True, w, 0.0)),
            (f'on, ω₀ = {lat.turntable_management_hold_speed:g} rad/s', _cause_run(True, w)))
    out = [f'| 600 s at {w:g} rad/s | roll RMS [°] | turntable speed sign changes per minute '
           '| max \\|turntable speed\\| [rad/s] | heading error RMS (truth) [°] |',
           '|---|---|---|---|---|']
    for label, r in runs:
        out.append(f'| {label} | {r["roll_rms"]:.2f} | {r["sign_changes_per_minute"]:.1f} | '
                   f'{r["turntable_max"]:.1f} | {r["heading_rms"]:.1f} |')
    return '\n'.join(out) + '\n'


def _no_negative_zero(text: str) -> str:
    return text[1:] if text.startswith('-') and float(text) == 0.0 else text


def _rows(name: str) -> list[dict[str, Any]]:
    campaign = load_campaign(find_campaign(name))
    return parse_rows_csv(campaign, rows_path(name).read_text(encoding='utf-8'))


def _management(row: Mapping[str, Any]) -> bool:
    v = row['management']
    return v is True or str(v).lower() == 'true'


def _judge(row: Mapping[str, Any], reference_rms: float, limit: float) -> tuple[bool, str]:
    why = []
    if row['outcome'] == 'fall':
        why.append(f'fell at {float(row["end_time"]):.0f} s')
    if not float(row['max_abs_turntable_speed']) < limit:
        why.append('turntable over the limit')
    if float(row['turntable_overspeed_time']) > 0.0:
        why.append(f'over-speed {float(row["turntable_overspeed_time"]):.1f} s')
    if float(row['rms_roll_deg']) > (1.0 + ROLL_RMS_MARGIN) * reference_rms:
        why.append('roll RMS')
    return not why, ', '.join(why)


def table_body() -> str:
    """The ``table`` block: each campaign's 600 s rows judged against its 40 s rows."""
    _, _, plant = _params()
    limit = plant.turntable_overspeed_limit
    out = ['| run | management | max \\|turntable\\| [rad/s] | over-speed [s] | roll RMS '
           '[°] (40 s run) | max heading error [°] (40 s, management off → on) | verdict |',
           '|---|---|---|---|---|---|---|']
    for name in CAMPAIGNS:
        rows = _rows(name)
        groups: dict[str, list[dict[str, Any]]] = {}
        for r in rows:
            key = f'{float(r["speed"]):g} rad/s' if 'speed' in r else 'parking-lot wander'
            groups.setdefault(key, []).append(r)
        for key, group in groups.items():
            short = [r for r in group if float(r['duration']) < 600.0]
            ref_off = [r for r in short if not _management(r)]
            ref_on = [r for r in short if _management(r)]
            ref_rms = float(np.mean([float(r['rms_roll_deg']) for r in ref_off]))
            h_off = max(float(r['heading_error_max_deg']) for r in ref_off)
            h_on = max(float(r['heading_error_max_deg']) for r in ref_on)
            for r in (r for r in group if float(r['duration']) >= 600.0):
                ok, why = _judge(r, ref_rms, limit)
                out.append(
                    f'| {key}, 600 s (run {int(r["index"])}) | '
                    f'{"on" if _management(r) else "off"} | '
                    f'{float(r["max_abs_turntable_speed"]):.1f} | '
                    f'{float(r["turntable_overspeed_time"]):.1f} | '
                    f'{float(r["rms_roll_deg"]):.2f} ({ref_rms:.2f}) | '
                    f'{float(r["heading_error_max_deg"]):.0f} ({h_off:.0f} → {h_on:.0f}) | '
                    f'{"pass" if ok else "FAIL: " + why} |')
    return '\n'.join(out) + '\n'


BLOCKS = {'design': design_body, 'cause': cause_body, 'hold': hold_body,
          'table': table_body}


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-derive block ``name`` and compare it exactly (``cause`` re-runs its runs even when
    ``fast``: two in-process runs of 600 s, a few seconds)."""
    del fast
    if name not in BLOCKS:
        return [f'{_MODULE} writes no block {name!r} (it writes {", ".join(BLOCKS)})']
    derived = BLOCKS[name]()
    if body.strip() != derived.strip():
        return line_differences(body, derived, COMMAND)
    return []


def _write(names: Sequence[str]) -> None:
    page = repo_root() / PAGE
    for name in names:
        text = BLOCKS[name]()
        print(text)
        find_block(page.read_text(encoding='utf-8'), f'{_MODULE}:{name}', str(page))
        if write_block(page, f'{_MODULE}:{name}', text):
            print(f'long_runs: wrote {PAGE} ({name})', file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Print the blocks; ``--write-docs`` writes them into the page."""
    ap = argparse.ArgumentParser(prog='long_runs', description=(__doc__ or '').split('\n')[0])
    ap.add_argument('--write-docs', action='store_true', help=f'write the blocks of {PAGE}')
    args = ap.parse_args(argv)
    if args.write_docs:
        _write(list(BLOCKS))
    else:
        for name, derive in BLOCKS.items():
            print(f'## {name}\n{derive()}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
