"""The commander's hold mode: entered and left bumplessly, latched, ranked by priority."""

from __future__ import annotations

import dataclasses
import math

import pytest

from unicycle_model.signals import Measurement, Setpoint
from unicycle_teleop.joy_mapping import JoyMapper, JoyReading
from unicycle_teleop.operator_command import OperatorCommand
from unicycle_teleop.operator_commander import OperatorCommander

DT = 1 / 18.2
R_W = 0.2476617


def rolling(wheel_speed: float, yaw_rate: float = 0.0) -> Measurement:
    """Sensors of a robot rolling upright at ``wheel_speed`` [rad/s]."""
    return Measurement(0.0, 0.0, yaw_rate, 0.0, 0.0, wheel_speed, 0.0)


def commander(teleop_params, limits, **station):
    params = dataclasses.replace(teleop_params, station_keeping=dataclasses.replace(
        teleop_params.station_keeping, **station)) if station else teleop_params
    return OperatorCommander(params, limits, Setpoint(3.0, 0.0), DT, R_W)


CRUISE = Setpoint(3.0, 0.0)


def drive(c, steps, k0=0, offers=(), timeline=CRUISE, hold_at=None,
          release_at=None, source='setpoint_in'):
    """Step the commander, the sensors following its setpoint; the statuses."""
    out = []
    for k in range(k0, k0 + steps):
        t = k * DT
        if k == hold_at:
            assert c.request_hold(source)
        if k == release_at:
            c.release_hold(source)
        for src, cmd in offers:
            c.offer(src, t, cmd)
        status = c.step(t, DT, timeline)
        c.observe(rolling(status.setpoint.wheel_speed))
        out.append(status)
    return out


def assert_bumpless(statuses, teleop_params):
    sh = teleop_params.shaping
    w = [s.setpoint.wheel_speed for s in statuses]
    psi = [s.setpoint.heading for s in statuses]
    for a, b in zip(w, w[1:]):
        assert -sh.speed_rate_down * (1 + 1e-9) <= math.log(b / a) / DT \
            <= sh.speed_rate_up * (1 + 1e-9)
    for a, b in zip(psi, psi[1:]):
        assert abs(b - a) / DT <= sh.heading_rate_limit * (1 + 1e-9)


def test_hold_enters_and_leaves_without_a_jump(teleop_params, limits):
    c = commander(teleop_params, limits)
    demand = [('setpoint_in', OperatorCommand(3.0, heading=0.5))]
    before = drive(c, 100, offers=demand)
    assert before[-1].mode == 'live' and before[-1].setpoint.heading == pytest.approx(0.5)
    holding = drive(c, 600, k0=100, hold_at=100)
    assert holding[0].mode == 'hold' and holding[0].event.startswith('hold here')
    assert all(s.mode == 'hold' and s.source == 'setpoint_in' for s in holding)
    assert holding[-1].setpoint.wheel_speed == pytest.approx(
        teleop_params.station_keeping.wheel_speed)
    after = drive(c, 300, k0=700, offers=demand, release_at=700)
    assert after[0].mode == 'live' and 'ended' in after[0].event
    assert after[-1].setpoint == Setpoint(pytest.approx(3.0), pytest.approx(0.5))
    everything = before + holding + after
    assert_bumpless(everything, teleop_params)
    # the first held setpoint continues the last live one (no jump, not even of a slew)
    assert holding[0].setpoint.heading == pytest.approx(before[-1].setpoint.heading, abs=1e-3)


def test_a_higher_priority_source_ends_a_hold_a_lower_one_does_not(teleop_params, limits):
    c = commander(teleop_params, limits)
    drive(c, 10, hold_at=0, source='setpoint_in')
    out = drive(c, 10, k0=10, offers=[('cmd_vel', OperatorCommand(3.0, heading_rate=0.0))])
    assert out[0].mode == 'live' and out[0].source == 'cmd_vel'         # 50 > 10
    assert c.holding is None
    c2 = commander(teleop_params, limits)
    drive(c2, 10, hold_at=0, source='joy')
    out = drive(c2, 10, k0=10, offers=[('cmd_vel', OperatorCommand(3.0, heading_rate=0.0))])
    assert all(s.mode == 'hold' and s.source == 'joy' for s in out)      # 50 < 100


def test_a_released_hold_without_a_live_source_is_the_failsafe(teleop_params, limits):
    c = commander(teleop_params, limits)
    drive(c, 50, hold_at=0, source='joy')
    out = drive(c, 400, k0=50, release_at=50, source='joy')
    assert out[0].mode == 'failsafe' and 'failsafe' in out[0].event
    assert out[-1].setpoint.wheel_speed == pytest.approx(
        teleop_params.failsafe.cruise_speed)
    assert_bumpless(out, teleop_params)


def test_hold_at_start_and_the_estimate_it_holds_at(teleop_params, limits):
    c = commander(teleop_params, limits, hold_at_start=True)
    for _ in range(40):                      # estimate: 40 samples straight at 3 rad/s
        c.observe(rolling(3.0))
    status = c.step(0.0, DT, Setpoint(3.0, 0.0))
    assert status.mode == 'hold' and status.source == 'timeline'
    assert c.keeper is not None
    assert c.keeper.hold_point == pytest.approx((39 * DT * 3.0 * R_W, 0.0))


def test_the_hold_centres_on_the_measured_turntable_speed(teleop_params, limits):
    """The yaw-motor tachometer reaches the centring law: a steady turntable speed
    turns the figure's axis once a period of samples is in, the way that removes it."""
    c = commander(teleop_params, limits, hold_at_start=True)
    assert c.keeper is not None
    n = round(c.keeper.design.period / DT)
    for k in range(n + 10):
        status = c.step(k * DT, DT, CRUISE)
        c.observe(Measurement(0.0, 0.0, 0.0, 0.0, 0.0, status.setpoint.wheel_speed, 2.0))
    assert c.keeper.turntable_mean == pytest.approx(2.0)
    # s_t < 0: a positive turntable speed turns the axis positive
    assert c.keeper.axis > 0.0
    assert c.keeper.axis == pytest.approx(
        -c.keeper.design.centring_rate * 2.0 / c.keeper.design.turntable_slope * 11 * DT,
        rel=0.2)


def test_without_sensors_there_is_no_hold_mode(teleop_params, limits):
    c = OperatorCommander(teleop_params, limits, Setpoint(3.0, 0.0))
    assert not c.request_hold('joy')
    assert c.step(0.0, DT, Setpoint(3.0, 0.0)).mode == 'timeline'
    assert c.observe(rolling(3.0)) is None


def test_the_hold_button_reports_presses_not_levels(teleop_params):
    p = teleop_params.joy
    mapper = JoyMapper(p)
    axes = [0.0] * 8

    def buttons(hold: int, enable: int = 0) -> list[int]:
        b = [0] * 12
        b[p.hold_button], b[p.enable_button] = hold, enable
        return b

    presses = []
    for level in (0, 1, 1, 1, 0, 1):
        reading = mapper.map(axes, buttons(level))
        assert isinstance(reading, JoyReading)
        presses.append(reading.hold_pressed)
    assert presses == [False, True, False, False, False, True]
    reading = mapper.map(axes, buttons(0, enable=1))
    assert isinstance(reading, JoyReading) and reading.command is not None
