"""Setpoint validation, the lockstep time base, roll/pitch encoding."""

import math

import pytest

from unicycle_model.attitude import quaternion_to_roll_pitch, roll_pitch_to_quaternion
from unicycle_model.paramset import ParameterError
from unicycle_model.setpoints import SetpointLimits, validate_setpoint
from unicycle_model.signals import Setpoint
from unicycle_model.timebase import period_ns, stamp_ns, step_index

LIMITS = SetpointLimits(min_wheel_speed=0.5, max_wheel_speed=5.7)
LAST = Setpoint(3.3, 0.1)


def test_valid_setpoint_passes_unchanged():
    assert validate_setpoint(Setpoint(4.5, 0.35), LIMITS, LAST) == (Setpoint(4.5, 0.35), None)


@pytest.mark.parametrize('speed,clamped', [(0.1, 0.5), (-3.0, 0.5), (9.0, 5.7)])
def test_out_of_range_wheel_speed_is_clamped_with_a_reason(speed, clamped):
    sp, reason = validate_setpoint(Setpoint(speed, 0.2), LIMITS, LAST)
    assert sp == Setpoint(clamped, 0.2)
    assert 'outside [0.5, 5.7] rad/s' in reason and f'{speed:g}' in reason


@pytest.mark.parametrize('sp', [Setpoint(math.nan, 0.0), Setpoint(3.0, math.inf),
                                Setpoint(-math.inf, math.nan)])
def test_non_finite_setpoint_is_refused_and_the_last_valid_one_kept(sp):
    out, reason = validate_setpoint(sp, LIMITS, LAST)
    assert out == LAST and 'non-finite' in reason


def test_both_ways_range_passes_backward_speeds_and_rests_at_zero():
    both = SetpointLimits(min_wheel_speed=-5.7, max_wheel_speed=5.7)
    assert validate_setpoint(Setpoint(-3.0, 0.2), both, LAST) == (Setpoint(-3.0, 0.2), None)
    sp, reason = validate_setpoint(Setpoint(-9.0, 0.2), both, LAST)
    assert sp == Setpoint(-5.7, 0.2) and 'outside [-5.7, 5.7] rad/s' in reason
    assert both.rest_wheel_speed == 0.0
    assert LIMITS.rest_wheel_speed == 0.5            # a forward-only range rests at its floor


def test_empty_range_is_refused():
    with pytest.raises(ParameterError, match='exceeds'):
        SetpointLimits(min_wheel_speed=3.0, max_wheel_speed=2.0)


def test_period_of_18_2_hz_is_54945055_ns_without_drift():
    p = period_ns(18.2)
    assert p == 54_945_055
    assert stamp_ns(728, p) == 728 * 54_945_055
    assert step_index(stamp_ns(12345, p), p) == 12345
    with pytest.raises(ValueError):
        step_index(p + 1, p)
    with pytest.raises(ValueError):
        period_ns(0.0)


def test_quaternion_roundtrip_and_axes():
    for roll, pitch in [(0.0, 0.0), (0.3, -0.2), (-1.0, 1.2)]:
        r, p = quaternion_to_roll_pitch(*roll_pitch_to_quaternion(roll, pitch))
        assert r == pytest.approx(roll, abs=1e-14) and p == pytest.approx(pitch, abs=1e-14)
    w, x, y, z = roll_pitch_to_quaternion(0.0, 0.4)
    assert x == 0.0 and y == pytest.approx(math.sin(0.2))
    assert all(math.isnan(v) for v in quaternion_to_roll_pitch(math.nan, 0, 0, 0))
