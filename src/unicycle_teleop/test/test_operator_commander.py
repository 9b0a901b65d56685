"""The commander core: the timeline unshaped, live demands shaped, priorities, failsafe."""

from __future__ import annotations

import math

import pytest

from unicycle_model.signals import Setpoint
from unicycle_teleop.operator_command import OperatorCommand
from unicycle_teleop.operator_commander import OperatorCommander, SetpointShaper

DT = 1 / 18.2


def run(cmdr, steps, timeline, t0=0.0, offers=()):
    """Step ``steps`` samples; ``offers``: (source, command) offered every sample."""
    out = []
    for k in range(steps):
        t = t0 + k * DT
        for src, cmd in offers:
            cmdr.offer(src, t, cmd)
        out.append(cmdr.step(t, DT, timeline(t)))
    return out


def step_timeline(t):
    return Setpoint(2.0 if t < 1.0 else 5.0, 0.0 if t < 1.0 else 0.35)


def test_timeline_passes_unshaped(teleop_params, limits):
    c = OperatorCommander(teleop_params, limits, Setpoint(2.0, 0.0))
    out = run(c, 40, step_timeline)
    for k, s in enumerate(out):
        assert s.setpoint == step_timeline(k * DT) and s.mode == 'timeline'


def test_live_step_is_slew_limited_and_clamped(teleop_params, limits):
    sh = teleop_params.shaping
    c = OperatorCommander(teleop_params, limits, Setpoint(0.5, 0.0))
    out = run(c, 200, lambda t: Setpoint(0.5, 0.0),
              offers=[('setpoint_in', OperatorCommand(9.0, heading=2.0))])
    w = [s.setpoint.wheel_speed for s in out]
    psi = [s.setpoint.heading for s in out]
    ratios = [math.log(b / a) / DT for a, b in zip([0.5] + w, w)]
    assert max(ratios) <= sh.speed_rate_up * (1 + 1e-12)
    assert max(ratios) == pytest.approx(sh.speed_rate_up)       # the limit is used
    assert w[-1] == limits.max_wheel_speed                        # clamped 9 -> 5.7
    rates = [abs(b - a) / DT for a, b in zip([0.0] + psi, psi)]
    assert max(rates) <= sh.heading_rate_limit * (1 + 1e-12)
    assert psi[-1] == pytest.approx(2.0)
    assert out[0].mode == 'live' and out[0].event == 'setpoint_in in charge'


def test_speed_down_uses_the_down_bound(teleop_params, limits):
    c = OperatorCommander(teleop_params, limits, Setpoint(5.0, 0.0))
    out = run(c, 3, lambda t: Setpoint(5.0, 0.0),
              offers=[('setpoint_in', OperatorCommand(0.5, heading=0.0))])
    assert out[0].setpoint.wheel_speed == pytest.approx(
        5.0 * math.exp(-teleop_params.shaping.speed_rate_down * DT))


def test_priorities_joy_over_cmd_vel_over_setpoint_in(teleop_params, limits):
    c = OperatorCommander(teleop_params, limits, Setpoint(3.0, 0.0))
    c.offer('setpoint_in', 0.0, OperatorCommand(3.0, heading=0.0))
    assert c.step(0.0, DT, Setpoint(3.0, 0.0)).source == 'setpoint_in'
    c.offer('cmd_vel', DT, OperatorCommand(3.0, heading_rate=0.0))
    assert c.step(DT, DT, Setpoint(3.0, 0.0)).source == 'cmd_vel'
    c.offer('joy', 2 * DT, OperatorCommand(3.0, heading_rate=0.0))
    assert c.step(2 * DT, DT, Setpoint(3.0, 0.0)).source == 'joy'


def test_heading_rate_demand_integrates_from_present_setpoint(teleop_params, limits):
    c = OperatorCommander(teleop_params, limits, Setpoint(3.0, 0.7))
    out = run(c, 10, lambda t: Setpoint(3.0, 0.7),
              offers=[('cmd_vel', OperatorCommand(3.0, heading_rate=0.1))])
    assert out[0].setpoint.heading == pytest.approx(0.7 + 0.1 * DT)      # bumpless
    assert out[-1].setpoint.heading == pytest.approx(0.7 + 1.0 * DT)


def test_timeout_enters_failsafe_heading_held_speed_to_cruise(teleop_params, limits):
    fs = teleop_params.failsafe
    c = OperatorCommander(teleop_params, limits, Setpoint(5.0, 0.0))
    live = run(c, 30, lambda t: Setpoint(1.0, 0.0),
               offers=[('joy', OperatorCommand(5.0, heading=0.3))])
    held = live[-1].setpoint.heading
    t0 = 30 * DT
    after = run(c, 200, lambda t: Setpoint(1.0, 0.0), t0=t0)
    modes = [s.mode for s in after]
    first = modes.index('failsafe')
    # joy_timeout 0.5 s: still live for that long after its last demand
    assert (t0 + first * DT) - (29 * DT) > teleop_params.sources.joy_timeout
    assert 'failsafe: joy timed out after 0.5 s' in after[first].event
    fsp = [s.setpoint for s in after[first:]]
    assert all(s.heading == pytest.approx(held) for s in fsp)            # heading held
    assert fsp[-1].wheel_speed == pytest.approx(fs.cruise_speed)         # ramped to cruise
    assert all(m == 'failsafe' for m in modes[first:])                    # not the timeline


def test_dead_man_release_is_immediate_failsafe(teleop_params, limits):
    c = OperatorCommander(teleop_params, limits, Setpoint(3.0, 0.0))
    run(c, 5, lambda t: Setpoint(3.0, 0.0), offers=[('joy', OperatorCommand(4.0, heading=0.0))])
    c.withdraw('joy', 'dead-man released')
    s = c.step(5 * DT, DT, Setpoint(3.0, 0.0))
    assert s.mode == 'failsafe' and 'dead-man released' in s.event


def test_resume_timeline_catches_up_then_follows_exactly(teleop_params, limits):
    p = teleop_params.replace(failsafe=teleop_params.failsafe.replace(resume_timeline=True))
    c = OperatorCommander(p, limits, Setpoint(2.0, 0.0))
    run(c, 5, step_timeline, offers=[('setpoint_in', OperatorCommand(2.0, heading=0.5))])
    out = run(c, 200, step_timeline, t0=5 * DT)
    first = [s.mode for s in out].index('timeline')
    assert first * DT >= p.sources.setpoint_in_timeout - 5 * DT
    assert 'setpoint_in timed out after 1 s; back to the scenario timeline' in out[first].event
    assert out[-1].setpoint == step_timeline((5 + 199) * DT)
    w = [s.setpoint.wheel_speed for s in out]
    assert max(math.log(b / a) / DT for a, b in zip(w, w[1:])) <= p.shaping.speed_rate_up + 1e-9


def test_shaper_never_returns_nonfinite(teleop_params, limits):
    sh = SetpointShaper(teleop_params.shaping, limits)
    s = sh.shape(Setpoint(0.0, 0.0), 1e308, -1e308, DT)
    assert math.isfinite(s.wheel_speed) and math.isfinite(s.heading)
    assert s.wheel_speed >= limits.min_wheel_speed


def test_catch_up_ends_on_a_timeline_outside_the_limits(teleop_params, limits):
    """A timeline above the setpoint range (9 rad/s) is reached at the limit, and from
    then on passed as it is (the controllers clamp it), not chased forever."""
    p = teleop_params.replace(failsafe=teleop_params.failsafe.replace(resume_timeline=True))
    c = OperatorCommander(p, limits, Setpoint(3.0, 0.0))
    run(c, 3, lambda t: Setpoint(9.0, 0.0),
        offers=[('setpoint_in', OperatorCommand(3.0, heading=0.0))])
    out = run(c, 200, lambda t: Setpoint(9.0, 0.0), t0=3 * DT)
    assert out[-1].setpoint == Setpoint(9.0, 0.0) and out[-1].mode == 'timeline'


def test_a_live_command_backward_slews_on_its_side_of_zero(teleop_params, limits):
    """From a backward setpoint the relative slew bound is mirrored: a more negative demand
    is reached as a positive one is forward, and a forward demand brings the speed to
    -min_live_speed, never across zero (before, the bound taken from a negative base ran
    the speed away from the demand)."""
    sh = SetpointShaper(teleop_params.shaping, limits)
    floor = teleop_params.shaping.min_live_speed
    s = Setpoint(-2.0, 0.0)
    first = sh.shape(s, -9.0, 0.0, DT)
    assert first.wheel_speed == pytest.approx(-2.0 * math.exp(teleop_params.shaping.speed_rate_up
                                                              * DT))
    for _ in range(200):
        s = sh.shape(s, -9.0, 0.0, DT)
    assert s.wheel_speed == limits.min_wheel_speed
    path = []
    for _ in range(400):
        s = sh.shape(s, 3.0, 0.0, DT)
        path.append(s.wheel_speed)
    assert all(b >= a for a, b in zip([limits.min_wheel_speed] + path, path))   # toward zero
    assert max(path) == -floor and s.wheel_speed == -floor


def test_a_live_command_forward_stops_at_min_live_speed(teleop_params, limits):
    sh = SetpointShaper(teleop_params.shaping, limits)
    s = Setpoint(3.0, 0.0)
    for _ in range(400):
        s = sh.shape(s, -3.0, 0.0, DT)
    assert s.wheel_speed == teleop_params.shaping.min_live_speed
