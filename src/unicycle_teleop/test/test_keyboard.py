"""Keyboard driving: key decoding (arrows split across reads), targets, release, quit."""

from __future__ import annotations

import math

import pytest

from unicycle_model.signals import Setpoint
from unicycle_teleop.keyboard import KeyboardTeleop, decode_keys, status_line


def test_decode_arrows_letters_and_split_sequences():
    acts, tail = decode_keys(b'w\x1b[A\x1b[Dxq')
    assert acts == ['faster', 'faster', 'left', 'quit'] and tail == b''
    acts, tail = decode_keys(b'a\x1b[')
    assert acts == ['left'] and tail == b'\x1b['
    acts, tail = decode_keys(tail + b'C')
    assert acts == ['right'] and tail == b''
    assert decode_keys(b'\x03')[0] == ['quit']


def kb():
    return KeyboardTeleop(speed_step=0.25, heading_step=math.radians(5), min_speed=0.5,
                          max_speed=5.7)


def test_first_key_takes_over_from_the_setpoint_in_effect():
    k = kb()
    assert not k.in_control
    assert k.apply('faster', None) and not k.in_control        # nothing known yet
    k.apply('faster', Setpoint(3.0, 0.2))
    assert k.target == Setpoint(3.25, 0.2)
    k.apply('left', Setpoint(3.1, 0.2))
    assert k.target.heading == pytest.approx(0.2 + math.radians(5))


def test_limits_hold_cruise_and_quit():
    k = kb()
    for _ in range(40):
        k.apply('faster', Setpoint(5.0, 0.0))
    assert k.target.wheel_speed == 5.7
    k.apply('hold', Setpoint(4.2, 0.1))
    assert k.target == Setpoint(4.2, 0.1)
    k.apply('cruise', Setpoint(4.2, 0.1))
    assert not k.in_control and k.target is None
    assert k.apply('quit', None) is False


def test_status_line_one_line():
    line = status_line(Setpoint(3.0, 0.1), None, math.nan, 'setpoint_in')
    assert '\n' not in line and '3.00 rad/s' in line and 'setpoint_in' in line
