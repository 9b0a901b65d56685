"""The R/C stick mapping: shaping, dead-man, trim, and refusal of malformed Joy messages."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_teleop.joy_mapping import MAX_TRIM, JoyMapper, JoyReading, shape_axis
from unicycle_teleop.operator_command import Refusal


def test_shape_axis_dead_zone_endpoints_symmetry_monotone():
    xs = np.linspace(-1, 1, 401)
    for dz, expo in ((0.0, 0.0), (0.05, 0.3), (0.2, 1.0)):
        ys = np.array([shape_axis(float(x), dz, expo) for x in xs])
        assert shape_axis(1.0, dz, expo) == pytest.approx(1.0)
        assert shape_axis(-1.0, dz, expo) == pytest.approx(-1.0)
        assert np.all(np.diff(ys) >= -1e-15)                       # monotone
        np.testing.assert_allclose(ys, -ys[::-1], atol=1e-15)        # odd
        assert np.all(ys[np.abs(xs) <= dz] == 0.0)                   # dead zone
    # expo softens the centre: half stick gives less than half
    assert shape_axis(0.5, 0.0, 0.5) < 0.5


def axes(speed=0.0, turn=0.0, n=8):
    a = [0.0] * n
    a[1], a[3] = speed, turn
    return a


def buttons(enable=1, trim=0, n=12):
    b = [0] * n
    b[4], b[6] = enable, trim
    return b


def test_centre_and_full_stick(teleop_params):
    p = teleop_params.joy
    m = JoyMapper(p)
    r = m.map(axes(), buttons())
    assert isinstance(r, JoyReading) and r.enabled
    assert r.command.wheel_speed == p.wheel_speed_center
    assert r.command.heading is None and r.command.heading_rate == 0.0
    r = m.map(axes(1.0, -1.0), buttons())
    assert r.command.wheel_speed == pytest.approx(p.wheel_speed_center + p.wheel_speed_scale)
    assert r.command.heading_rate == pytest.approx(-p.heading_scale)


def test_absolute_heading_mode(teleop_params):
    m = JoyMapper(teleop_params.joy.replace(heading_mode='absolute', heading_scale=1.5))
    r = m.map(axes(0.0, 1.0), buttons())
    assert r.command.heading == pytest.approx(1.5)


def test_dead_man_released_gives_no_command(teleop_params):
    r = JoyMapper(teleop_params.joy).map(axes(1.0, 1.0), buttons(enable=0))
    assert isinstance(r, JoyReading) and r.command is None and not r.enabled


def test_no_dead_man_button_means_always_enabled(teleop_params):
    m = JoyMapper(teleop_params.joy.replace(enable_button=-1))
    assert m.map(axes(), [0] * 12).enabled


@pytest.mark.parametrize('ax, bt, words', [
    ([0.0, 0.0], buttons(), '2 axes'),
    (axes(math.nan), buttons(), 'nan'),
    (axes(0.0, math.inf), buttons(), 'inf'),
    (axes(1.5), buttons(), '1.5'),
    (axes(), [1, 0, 0], '3 buttons'),
])
def test_malformed_joy_refused_with_reason(teleop_params, ax, bt, words):
    m = JoyMapper(teleop_params.joy)
    r = m.map(ax, bt)
    assert isinstance(r, Refusal)
    assert words in r.reason and 'refused' in r.reason


def test_trim_makes_present_stick_neutral(teleop_params):
    p = teleop_params.joy.replace(dead_zone=0.0, expo=0.0)
    m = JoyMapper(p)
    r = m.map(axes(0.1, -0.05), buttons(trim=1))
    assert r.trimmed and m.trim == (0.1, -0.05)
    r = m.map(axes(0.1, -0.05), buttons(trim=1))          # held: no new trim
    assert not r.trimmed
    r = m.map(axes(0.1, -0.05), buttons(trim=0))
    assert r.command.wheel_speed == pytest.approx(p.wheel_speed_center)
    assert r.command.heading_rate == pytest.approx(0.0)
    r = m.map(axes(0.0, 0.0), buttons())
    assert r.command.wheel_speed == pytest.approx(p.wheel_speed_center - 0.1 * p.wheel_speed_scale)


def test_trim_far_off_centre_refused_and_kept(teleop_params):
    m = JoyMapper(teleop_params.joy)
    r = m.map(axes(MAX_TRIM + 0.1, 0.0), buttons(trim=1))
    assert isinstance(r, Refusal) and 'trim' in r.reason
    assert m.trim == (0.0, 0.0)


def test_same_axis_for_both_sticks_refused(teleop_params):
    from unicycle_model.paramset import ParameterError
    with pytest.raises(ParameterError, match='heading_axis'):
        teleop_params.joy.replace(heading_axis=teleop_params.joy.wheel_speed_axis)
