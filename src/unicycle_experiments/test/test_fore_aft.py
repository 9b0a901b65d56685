"""The fore-aft study: its scenario and one run of each outcome."""

from __future__ import annotations

import math

import pytest

from unicycle_experiments.fore_aft import base_scenario, fore_aft_scenario, run_point


def test_oscillation_starts_at_its_crest_and_swings_through_zero():
    sc = fore_aft_scenario(base_scenario(), 4.0, 0.2, seed=7)
    assert sc.seed == 7 and sc.initial.wheel_speed == 4.0
    tl = sc.timeline
    assert tl.at(0.0).wheel_speed == pytest.approx(4.0)
    assert tl.at(1.25).wheel_speed == pytest.approx(0.0, abs=1e-12)     # quarter period
    assert tl.at(2.5).wheel_speed == pytest.approx(-4.0)
    assert tl.at(2.5).heading == sc.initial.heading


def test_below_the_floor_the_robot_falls_in_roll_and_above_it_does_not():
    """Linear plant: A = 0.5 rad/s barely leaves the 0.4 rad/s floor (the map: unstable)
    and falls in roll; A = 3 rad/s at 0.1 Hz (the map: stable) keeps going for 120 s."""
    low = run_point(0.5, 0.1, 'linear', seeds=(1,))
    assert low.fall_times[0] is not None and low.fall_axes == ('roll',)
    high = run_point(3.0, 0.1, 'linear', seeds=(1,))
    assert high.fall_times == (None,) and high.max_roll[0] < math.radians(8.0)
    # the contact point swings about 2 r_w A/(2 pi f) = 2.4 m and stays near the start
    assert 1.5 < high.station[0] < 3.0
