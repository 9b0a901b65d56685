"""Verdicts state every failed criterion with value and bound; the summary shows them."""

from __future__ import annotations

import dataclasses
import math

from unicycle_analysis.metrics import compute_metrics
from unicycle_analysis.summary import format_summary
from unicycle_analysis.verdict import evaluate
from unicycle_scenario.criteria import PassCriteria
from unicycle_scenario.spec import load_scenario

from synthetic_runs import SCENARIOS, make_run


def test_quiet_run_passes_the_default_scenario():
    sc = load_scenario(SCENARIOS / 'default.yaml')
    run = make_run(n=728, setpoint=sc.timeline.at, roll=lambda t: 0.01 * math.sin(t))
    m = compute_metrics(run, sc.criteria.settling_time,
                        sc.timeline.unsettled_intervals(sc.criteria.settling_time, sc.duration))
    v = evaluate(sc.criteria, m, sc.duration)
    assert v.passed and v.reasons == []
    names = {c.name for c in v.checks}
    assert {'duration', 'no_fall', 'max_abs_roll', 'max_wheel_speed_error',
            'max_heading_error', 'max_saturation_time'} <= names
    text = format_summary(sc, m, v, real_time_factor=9.5)
    for part in ('default', 'PASS', '40.00 s', 'max |roll|', 'RMS', 'Wheel speed',
                 'Heading', 'Turntable', 'Saturation', '9.5x'):
        assert part in text, text
    assert len(text.splitlines()) <= 20 and max(map(len, text.splitlines())) <= 110


def test_every_failed_criterion_is_stated_with_value_and_bound():
    crit = PassCriteria(no_fall=True, settling_time=0.0, max_abs_roll=math.radians(5.0),
                        max_rms_roll=math.radians(1.0), max_wheel_speed_error=0.5,
                        max_heading_error=math.radians(5.0), max_saturation_time=1.0)
    run = make_run(n=400, roll=lambda t: math.radians(8.0) * math.sin(t),
                   wheel_speed=lambda t: 4.3, fallen=lambda t: t > 20.0,
                   turntable_saturated=lambda t: t < 3.0)
    m = compute_metrics(run)
    v = evaluate(crit, m, expected_duration=40.0)
    assert not v.passed
    text = '\n'.join(v.reasons)
    assert 'ended early' in text and '40.00' in text
    assert 'fell at t = 20.0' in text
    assert 'max |roll| 8 deg > bound 5 deg' in text
    assert 'RMS roll' in text
    assert 'max |wheel-speed error| 1 rad/s > bound 0.5 rad/s' in text
    assert 'yaw-motor saturation 3' in text and 'bound 1 s' in text
    assert not any('heading' in r for r in v.reasons)          # that one held
    assert 'FAIL' in format_summary('custom', m, v)


def test_unmeasurable_value_fails():
    crit = PassCriteria(settling_time=100.0, max_wheel_speed_error=0.5)
    m = compute_metrics(make_run(n=100), settling_time=100.0)
    v = evaluate(crit, m)
    assert not v.passed and 'not measurable' in v.reasons[0]


def test_no_bounds_no_checks_but_fall():
    m = compute_metrics(make_run(n=20))
    v = evaluate(PassCriteria(), m)
    assert v.passed and [c.name for c in v.checks] == ['no_fall']
    v2 = evaluate(dataclasses.replace(PassCriteria(), no_fall=False), m)
    assert v2.checks == ()


def test_sustained_turntable_overspeed_fails_the_overspeed_criterion():
    """Sustained over-speed: a run whose turntable ran away (over-speed from 10 s on) fails a
    scenario with ``max_overspeed_time``; the same run passes without the bound."""
    run = make_run(n=400, turntable_overspeed=lambda t: t > 10.0)
    m = compute_metrics(run)
    assert m.turntable_overspeed_time > 5.0
    v = evaluate(PassCriteria(no_fall=True, max_overspeed_time=1.0), m)
    assert not v.passed and any('turntable over-speed' in r for r in v.reasons), v.reasons
    assert evaluate(PassCriteria(no_fall=True), m).passed
