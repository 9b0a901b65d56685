"""The plant sweep of fig 4.14: its speed profile and one short run."""

import math

import pytest
from unicycle_bringup.sweep import SpeedSinusoid, sweep


def test_speed_sinusoid_profile_and_bad_values():
    s = SpeedSinusoid(2.6, 2.0, 0.5)
    assert s.at(0.0).wheel_speed == pytest.approx(2.6)
    assert s.at(0.5).wheel_speed == pytest.approx(4.6)       # quarter period at 0.5 Hz
    assert s.at(1.5).wheel_speed == pytest.approx(0.6)
    assert s.at(0.3).heading == 0.0
    with pytest.raises(ValueError, match='frequency'):
        SpeedSinusoid(2.6, 2.0, math.nan)
    with pytest.raises(ValueError, match='must be >= 0'):
        SpeedSinusoid(2.6, -1.0, 0.5)
    with pytest.raises(ValueError, match='not finite'):
        s.at(math.inf)


def test_a_sweep_row_follows_the_sinusoid_on_the_nonlinear_plant():
    (row,) = sweep(['feedback_lti'], [0.4], fidelity='nonlinear', duration=8.0)
    assert row['law'] == 'feedback_lti' and not row['fell']
    # the speed loop tracks a slow sinusoid over most of its swing (0.6 .. 4.6 rad/s)
    assert row['speed_min'] < 1.5 and row['speed_max'] > 3.8
    assert row['max_roll_deg'] < 6.0
