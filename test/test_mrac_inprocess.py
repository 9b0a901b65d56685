"""The MRAC friction compensator of ch 3 on the emulated plant, in process.

The default configuration -- MRAC with the turntable dynamics, all five fixes plus the
turntable model (``friction.method: mrac_turntable``, ``friction.turntable_model: true``,
the defaults of ``friction.mrac.*``; the project's extension of the thesis's final design)
-- keeps balance and does better than the fixed baseline of eq 2.14 where the baseline's C
is wrong for the operating point (wheel-speed steps, a surface change).  The numbers the
bounds come from (seeds 1-4) are in docs/results/chapter3.md#mrac-on-the-plant-tuning; the
like-for-like comparison (20 seeds) in docs/results/chapter3.md#the-comparison-seeds-120.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

MRAC = {'friction.method': 'mrac_turntable', 'friction.turntable_model': True}
#: eq 2.14 without the turntable layer (config/friction.yaml's default is the
#: chapter-3 MRAC)
BASELINE = {'friction.method': 'baseline', 'friction.turntable_model': False}


def _run(name: str, friction: dict | None = None, seed: int = 1):
    sc = resolve_scenario(name)
    params = {n: dict(v) for n, v in sc.node_params.items()}
    params.setdefault('friction_compensator', {}).update(friction or {})
    sc = dataclasses.replace(sc, seed=seed, node_params=params)
    run = run_inprocess(default_params_files(), sc)
    t = np.array(run.stamps_ns) * 1e-9
    heading = np.array([x.heading for x in run.truth])
    target = np.array([s.heading for s in run.setpoints])
    err = (heading - target + math.pi) % (2 * math.pi) - math.pi
    settled = np.ones_like(t, bool)
    for a, b in sc.timeline.unsettled_intervals(sc.criteria.settling_time, sc.duration):
        settled &= ~((t >= a) & (t < b))
    roll = np.array([x.roll for x in run.truth])
    return {'fell': run.fell, 'duration': float(t[-1]),
            'rms_roll': float(np.sqrt(np.mean(roll ** 2))),
            'heading_err_max': float(np.max(np.abs(err[settled]))),
            'turntable_max': float(np.max(np.abs([x.turntable_speed for x in run.truth]))),
            'finite': bool(np.all(np.isfinite(run.turntable_torque)))}


@pytest.mark.parametrize('name', ['speed_steps', 'surface_transition'])
def test_mrac_with_all_fixes_and_turntable_model_beats_the_baseline(name):
    base, mrac = _run(name, BASELINE), _run(name, MRAC)
    assert not base['fell'] and not mrac['fell']
    assert mrac['finite']
    # measured seed 1: speed_steps heading err max 45 -> 7 deg, roll RMS 0.97 -> 0.29 deg;
    # surface_transition 20 -> 10 deg, 0.89 -> 0.36 deg
    assert mrac['heading_err_max'] < 0.6 * base['heading_err_max']
    assert mrac['rms_roll'] < 0.7 * base['rms_roll']
    assert mrac['turntable_max'] < 15.0          # plant.turntable_overspeed_limit


def test_mrac_holds_the_default_scenario_within_its_criteria():
    m = _run('default', MRAC)
    sc = resolve_scenario('default').criteria
    assert not m['fell'] and m['duration'] >= 40.0 - 1e-6
    assert m['rms_roll'] < sc.max_rms_roll
    assert m['heading_err_max'] < sc.max_heading_error
    assert m['turntable_max'] < 5.0              # the layer keeps the reaction wheel slow
