"""The whole control stack against the plant, in process: scenarios pass their criteria.

Runs the cores exactly as the node graph does (:func:`unicycle_sim.inprocess.run_inprocess`)
on the tiled floor with sensor noise on, judges every run by its scenario's pass criteria
(:mod:`unicycle_analysis`), and checks what chapters 2-3 of the thesis claim: the baseline
friction compensation of eq 2.14 (C = 1.25 N*m) makes the lateral loop work where no
compensation does not.  Each run takes about half a second; runs are shared per module.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from unicycle_analysis.metrics import RunMetrics, compute_metrics
from unicycle_analysis.summary import judge_run
from unicycle_analysis.verdict import Verdict, evaluate
from unicycle_bag.run_series import RunSeries
from unicycle_model.params import RobotParams
from unicycle_plant.friction import TireYawFriction, TurntableDriveFriction
from unicycle_plant.params import PlantParams
from unicycle_scenario.locate import config_dir, default_params_files
from unicycle_scenario.spec import Scenario, parse_scenario, resolve_scenario
from unicycle_sim.inprocess import InProcessRun, node_paramset, run_inprocess

DEG = math.pi / 180.0


@dataclasses.dataclass(frozen=True)
class Judged:
    """One in-process run with its figures and verdict."""

    scenario: Scenario
    run: InProcessRun
    metrics: RunMetrics
    verdict: Verdict


def _method_text(method: str) -> str:
    return ('/**/friction_compensator:\n  ros__parameters:\n    friction:\n'
            f'      method: {method}\n      turntable_model: false\n')


def _method_file(tmp_path_factory, method: str):
    """A params file that switches the friction compensator to ``method`` without the
    chapter-3 turntable layer (appended last, it overrides config/friction.yaml as a later
    --params-file does)."""
    path = tmp_path_factory.mktemp('params') / f'friction_{method}.yaml'
    path.write_text(_method_text(method))
    return path


#: This module's claims are chapter 2's (the baseline of eq 2.14); the
#: default compensator is the chapter-3 MRAC (config/friction.yaml), judged by
#: test_friction_figures.py and the comparison table
#: (docs/results/chapter3.md#the-comparison-seeds-120).  Every run here pins it.
_BASELINE = Path(tempfile.mkdtemp(prefix='closed-loop-')) / 'friction_baseline.yaml'
_BASELINE.write_text(_method_text('baseline'))


def _judge(scenario: Scenario, extra_files=(), plant_overrides=None) -> Judged:
    files = [*default_params_files(), _BASELINE, *extra_files]
    run = run_inprocess(files, scenario, plant_overrides)
    series = RunSeries.from_samples([s * 1e-9 for s in run.stamps_ns], run.truth,
                                    run.setpoints, run.wheel_torque, run.turntable_torque,
                                    lateral_torque_gs=run.gamma_gs)
    crit = scenario.criteria
    metrics = compute_metrics(series, crit.settling_time,
                              scenario.timeline.unsettled_intervals(crit.settling_time,
                                                                    scenario.duration))
    return Judged(scenario, run, metrics, evaluate(crit, metrics, scenario.duration))


@pytest.fixture(scope='module')
def default_baseline() -> Judged:
    return _judge(resolve_scenario('default'))


@pytest.fixture(scope='module')
def default_none(tmp_path_factory) -> Judged:
    return _judge(resolve_scenario('default'), [_method_file(tmp_path_factory, 'none')])


def _describe(j: Judged) -> str:
    m = j.metrics
    return (f'{j.scenario.name} seed {j.scenario.seed}: {"; ".join(j.verdict.reasons)} '
            f'(max|roll| {m.max_abs_roll / DEG:.2f} deg, heading err max '
            f'{m.heading_error_max / DEG:.2f} deg, '
            f'turntable {m.max_abs_turntable_speed:.2f} rad/s)')


def test_friction_parameters_lump_to_eq_3_124():
    """Tire + drive-train sliding friction follows the MRAC nominal model xi = 5.5/Omega
    (eq 3.124, fig 3.17) within 16 % over 1-5.7 rad/s, and the baseline C = 1.25 N*m
    (eq 2.14) sits just below it at its tuning speed 4 rad/s."""
    robot = node_paramset(default_params_files(), 'plant', RobotParams, 'robot')
    tire = TireYawFriction(robot.tire)
    drive = TurntableDriveFriction(robot.turntable_friction)
    assert drive.breakaway_level() == 2.5                      # fig 3.6 dead band, unchanged
    for omega in np.linspace(1.0, 5.7, 25):
        lumped = tire.sliding_level(omega) + drive.sliding_level()
        assert lumped == pytest.approx(5.5 / omega, rel=0.16), omega
    lumped_at_4 = tire.sliding_level(4.0) + drive.sliding_level()
    assert 1.25 < lumped_at_4 < 1.25 * 1.2


@pytest.mark.parametrize('name', ['default', 'straight', 'speed_steps', 'surface_transition',
                                  'push', 'speed_changes', 'high_speed', 'fig4_13_first_order',
                                  'fig4_15_lqg'])
def test_scenario_passes_with_baseline_compensation(name, default_baseline):
    judged = default_baseline if name == 'default' else _judge(resolve_scenario(name))
    assert judged.verdict.passed, _describe(judged)
    assert not judged.run.fell
    names = {c.name for c in judged.verdict.checks}
    assert {'no_fall', 'max_abs_roll', 'max_abs_turntable_speed', 'max_saturation_time',
            'duration'} <= names
    # a sinusoidal speed profile never settles: its speed tracking is not judged
    assert ('max_wheel_speed_error' in names) == (name != 'fig4_15_lqg')
    # speed_steps judges balance and speed only (heading at 1.5 rad/s needs ch 3's adaptive
    # compensation; see the scenario file)
    assert ('max_heading_error' in names) == (name in ('default', 'straight'))


def _window(run: InProcessRun, a: float, b: float) -> list:
    return [s for k, s in zip(run.stamps_ns, run.truth) if a <= k * 1e-9 < b]


def test_surface_transition_meets_the_mat_and_degrades_the_fixed_compensator():
    """Ch 5: tile -> 1/4 inch rubber mat at ~3 rad/s.  The mat is met where the ground map
    puts it; the baseline C = 1.25 N*m (tuned for tile) under-cancels the mat's friction:
    roll RMS at least doubles, the robot does not fall."""
    judged = _judge(resolve_scenario('surface_transition'))
    run = judged.run
    first = next(s for s in run.truth if s.surface == 'rubber_mat')
    assert 11.0 <= first.x < 11.01
    rms = lambda states: math.sqrt(sum(s.roll ** 2 for s in states) / len(states))  # noqa: E731
    tile, mat = rms(_window(run, 6.0, 14.5)), rms(_window(run, 16.0, 30.0))
    assert mat > 2.0 * tile, (tile / DEG, mat / DEG)
    assert not run.fell


def test_push_is_recovered():
    """A 60 N, 0.15 s sideways push at the centre of mass height tips the robot a few
    degrees; 8 s later roll is back within 1.5 deg."""
    run = _judge(resolve_scenario('push')).run
    before = max(abs(s.roll) for s in _window(run, 9.0, 10.0))
    during = max(abs(s.roll) for s in _window(run, 10.0, 13.0))
    after = max(abs(s.roll) for s in _window(run, 18.0, 20.0))
    assert before < 0.1 * DEG and during > 2.0 * DEG and after < 1.5 * DEG


def test_default_turntable_stays_below_overspeed(default_baseline):
    """The turntable spins up (eq 2.14 pushes C/n_t into it whenever the tire sticks) but
    stays below the plant's over-speed limit for the whole default scenario."""
    plant = node_paramset(default_params_files(), 'plant', PlantParams, 'plant')
    m = default_baseline.metrics
    assert m.max_abs_turntable_speed < plant.turntable_overspeed_limit
    assert m.turntable_overspeed_time == 0.0
    assert not any(t.turntable_overspeed for t in default_baseline.run.truth)


def test_the_robot_turns_and_changes_speed(default_baseline):
    """Not a statue: the heading step is executed (within 10 deg of 20 deg from 16 s on) and
    the wheel speed reaches 4.5 rad/s after the step at 25 s."""
    truth = default_baseline.run.truth
    t = np.array(default_baseline.run.stamps_ns) * 1e-9
    heading = np.array([s.heading for s in truth])
    speed = np.array([s.wheel_speed for s in truth])
    late = t >= 16.0
    assert np.all(np.abs(heading[late] - 20.0 * DEG) < 10.0 * DEG)
    assert abs(np.mean(speed[t >= 31.0]) - 4.5) < 0.1
    assert np.mean([s.yaw_stuck for s in truth]) < 0.8      # the tire breaks free


def test_baseline_compensation_beats_none(default_baseline, default_none):
    """Chapters 2-3: without friction compensation the lateral loop cannot hold heading
    or roll; eq 2.14 makes it work (baseline heading RMS 3.2 deg vs 19 deg, max |roll|
    2.3 deg vs 4.7 deg on the default seed)."""
    b, n = default_baseline.metrics, default_none.metrics
    assert not default_none.verdict.passed
    assert b.heading_error_rms < 0.5 * n.heading_error_rms
    assert b.heading_error_max < 0.5 * n.heading_error_max
    assert b.max_abs_roll < 0.75 * n.max_abs_roll
    assert b.rms_roll < 0.75 * n.rms_roll


def _truth_matrix(run: InProcessRun) -> np.ndarray:
    return np.array([[s.roll, s.pitch, s.heading, s.roll_rate, s.yaw_rate, s.wheel_speed,
                      s.turntable_speed, s.x, s.y] for s in run.truth])


def _measurement_matrix(run: InProcessRun) -> np.ndarray:
    return np.array([[m.roll_rate, m.pitch_rate, m.yaw_rate, m.roll, m.pitch, m.wheel_speed,
                      m.turntable_speed] for m in run.measurements])


def test_same_seed_gives_identical_trajectories(default_baseline):
    again = run_inprocess([*default_params_files(), _BASELINE], resolve_scenario('default'))
    np.testing.assert_array_equal(_truth_matrix(again), _truth_matrix(default_baseline.run))
    np.testing.assert_array_equal(_measurement_matrix(again),
                                  _measurement_matrix(default_baseline.run))
    assert again.turntable_torque == default_baseline.run.turntable_torque


def test_other_seed_has_other_noise_and_still_passes(default_baseline):
    scenario = resolve_scenario('default')
    other = _judge(dataclasses.replace(scenario, seed=scenario.seed + 1))
    first = _measurement_matrix(default_baseline.run)
    second = _measurement_matrix(other.run)
    n = min(len(first), len(second))
    # the noise differs from the very first sample (the plant starts at rest, upright)
    assert not np.array_equal(first[:1], second[:1])
    assert np.mean(first[:n] != second[:n]) > 0.9
    assert other.verdict.passed, _describe(other)


def test_default_passes_on_the_nonlinear_plant_close_to_the_linear_one(default_baseline):
    """Chapter 2's closed loop: the first-version controllers and eq 2.14 on the three-body
    plant, tiled floor.  Small angles: the two plants agree closely, but not exactly."""
    nonlinear = _judge(resolve_scenario('default'), plant_overrides={'plant.fidelity':
                                                                         'nonlinear'})
    assert nonlinear.verdict.passed, _describe(nonlinear)
    lin, nl = default_baseline.metrics, nonlinear.metrics
    assert nl.rms_roll == pytest.approx(lin.rms_roll, rel=0.2)
    assert nl.max_abs_turntable_speed == pytest.approx(lin.max_abs_turntable_speed, rel=0.3)
    assert not np.array_equal(_truth_matrix(nonlinear.run), _truth_matrix(default_baseline.run))


@pytest.mark.parametrize('name', ['long_run', 'long_run_wander'])
def test_the_ten_minute_scenarios_pass_as_shipped(name):
    """The ten-minute scenarios as a user runs them (``make sim SCENARIO=long_run``, default
    compensator): they turn the spin-up management on, which keeps the turntable below its
    over-speed limit for 600 s; without it both fail on the turntable
    (docs/results/long_runs.md)."""
    scenario = resolve_scenario(name)
    assert scenario.node_params['lateral_controller']['lateral.turntable_management'] is True
    run = run_inprocess(default_params_files(), scenario)
    metrics, verdict = judge_run(scenario, run.series())
    assert verdict.passed, verdict.reasons
    assert not run.fell
    assert metrics.max_abs_turntable_speed < 15.0


def test_ten_minutes_at_the_wheel_speed_a_d_limit_neither_run_away_nor_fall():
    """600 s of ``long_run`` at 5.7 rad/s, the tachometer's A/D limit (ch 5), spin-up
    management on (as the long-run campaign runs it): the tachometer sits at its rail for
    much of the run, yet the wheel stays at the setpoint and the robot up.  Before the
    speed loop predicted the speed at the rail, the wheel ran away and the robot fell after
    about two minutes (docs/results/long_runs.md)."""
    doc = yaml.safe_load((config_dir() / 'scenarios' / 'long_run.yaml').read_text())
    doc['initial']['wheel_speed'] = 5.7
    doc['parameters'] = {'lateral_controller': {'lateral.turntable_management': True}}
    run = run_inprocess(default_params_files(), parse_scenario(yaml.safe_dump(doc)))
    speed = np.array([t.wheel_speed for t in run.truth])
    railed = np.mean([s.adc_wheel_saturated for s in run.truth])
    assert not run.fell
    assert len(run.truth) >= int(600.0 * 18.2)
    assert railed > 0.2                                   # the rail was in play
    assert np.max(np.abs(speed - 5.7)) < 0.3
    assert np.max(np.abs([t.turntable_speed for t in run.truth])) < 15.0
