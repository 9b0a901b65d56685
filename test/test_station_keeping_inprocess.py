"""The station_keeping scenario in process: held within R of the start, judged on the truth.

The hold mode against the same scenario without it (the timeline's constant heading: the
robot rolls away), the bound R against the design's distance from the entry point, the
commander's own estimate against the truth it never sees, the turntable under its
over-speed limit, what sets the turntable speed, and the centring law over a long hold.
"""

import math

import numpy as np
import pytest
import yaml

from unicycle_analysis.summary import judge_run
from unicycle_experiments.station_keeping_doc import (
    CENTRING_OFF,
    _scenario,
    design,
    turntable_rows,
    yaw_momentum_ratio,
)
from unicycle_model.params import RobotParams
from unicycle_plant.params import PlantParams
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import parse_scenario, resolve_scenario
from unicycle_sim.inprocess import node_paramset, run_inprocess
from unicycle_viz.dead_reckoning import DeadReckoning


def test_the_hold_keeps_the_robot_within_r_and_without_it_it_leaves():
    scenario = resolve_scenario('station_keeping')
    bound = scenario.criteria.max_distance_from_start
    d = design()
    limit = node_paramset(default_params_files(), 'plant', PlantParams,
                          'plant').turntable_overspeed_limit
    # R: 1.2 x the nominal path's largest distance from the entry point, up to 0.5 m
    assert bound == math.ceil(2.0 * 1.2 * d.entry_distance) / 2.0
    assert scenario.criteria.max_abs_turntable_speed == limit
    assert scenario.criteria.max_overspeed_time == 0.0
    run = run_inprocess(default_params_files(), scenario)
    metrics, verdict = judge_run(scenario, run.series())
    assert verdict.passed, verdict.reasons
    assert not run.fell and metrics.max_distance_from_start <= bound
    assert metrics.turntable_overspeed_time == 0.0
    assert metrics.max_abs_turntable_speed < 0.85 * limit
    # the estimate the commander steered by (same code, same samples) stays near the
    # nominal path from the entry point
    dr = DeadReckoning(1 / 18.2, 0.2476617, scenario.initial.heading)
    est = np.array([(p.x, p.y) for p in (dr.update(m) for m in run.measurements)])
    assert np.max(np.hypot(est[:, 0], est[:, 1])) < 1.1 * d.entry_distance
    # the same scenario without the hold mode: straight on, far outside R
    doc = yaml.safe_load(scenario.raw_text)
    doc['parameters']['commander']['teleop.station_keeping.hold_at_start'] = False
    free = parse_scenario(yaml.safe_dump(doc), 'no hold', 'station_keeping')
    run = run_inprocess(default_params_files(), free)
    metrics, verdict = judge_run(free, run.series())
    assert not verdict.passed
    assert metrics.max_distance_from_start > 0.9 * 120.0 * d.speed
    assert any('max distance from the start' in r for r in verdict.reasons)
    assert math.isfinite(metrics.max_distance_from_start)


def test_the_tire_yaw_friction_not_the_heading_rate_sets_the_turntable_speed():
    files = default_params_files()
    robot = node_paramset(files, 'commander', RobotParams, 'robot')
    ratio = yaw_momentum_ratio(robot)
    # frame + wheel diametral, turntable, yaw rotor (motor side, n_t = 25)
    i_f = robot.frame.inertia_z + robot.wheel.diametral_inertia
    i_t, i_r = robot.turntable.inertia_z, robot.drive.yaw_rotor_inertia
    n_t = robot.drive.yaw_gear_ratio
    assert ratio == pytest.approx((i_f + i_t + i_r) / (i_t + n_t * i_r), rel=1e-12)
    assert 1.1 < ratio < 1.25
    limit = node_paramset(files, 'plant', PlantParams, 'plant').turntable_overspeed_limit
    rows = {(r.wheel_speed, round(r.period), r.tire_friction): r for r in turntable_rows()}
    shipped = rows[(2.5, 51, True)]
    no_tire = rows[(2.5, 51, False)]
    slow = rows[(1.0, 51, True)]
    slow_long = rows[(1.0, 64, True)]
    # without the tire's yaw friction the momentum balance holds (and the limit with it)
    slope, r = no_tire.per_yaw_rate
    assert slope == pytest.approx(-ratio, rel=0.03) and r < -0.99
    assert no_tire.overspeed_time == 0.0
    # with it the turntable follows the heading turned, several times further
    assert shipped.per_heading[1] < -0.9 and shipped.per_yaw_rate[1] > -0.3
    assert shipped.max_abs_turntable_speed > 4.0 * no_tire.max_abs_turntable_speed
    # centred, the shipped speed stays under the limit; the slope per rad turned is
    # steeper at 1 rad/s, where even the centred swing over-speeds
    assert shipped.overspeed_time == 0.0 and shipped.max_abs_turntable_speed < limit
    assert slow.per_heading[0] < 1.3 * shipped.per_heading[0] < 0.0
    assert slow.overspeed_time > 0.0 and slow_long.overspeed_time > 0.0


def test_the_centring_law_keeps_a_long_hold_under_the_limit():
    """Seed 5, 400 s: with the centring practically off, the gyro bias walk moves the
    turntable's rest point off the swing's centre and the turntable over-speeds; with the
    shipped law it stays under the limit."""
    files = default_params_files()
    limit = node_paramset(files, 'plant', PlantParams, 'plant').turntable_overspeed_limit
    peaks = {}
    for separation in (None, CENTRING_OFF):
        sc = _scenario(5, 400.0, centring_separation=separation)
        run = run_inprocess(files, sc)
        assert not run.fell
        metrics, _ = judge_run(sc, run.series())
        peaks[separation] = (metrics.max_abs_turntable_speed, metrics.turntable_overspeed_time)
    assert peaks[None][0] < limit and peaks[None][1] == 0.0
    assert peaks[CENTRING_OFF][0] > limit and peaks[CENTRING_OFF][1] > 0.0
