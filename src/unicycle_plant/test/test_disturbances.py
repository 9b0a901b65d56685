"""Scripted disturbances and faults: validation, event timing and effect, determinism."""

from __future__ import annotations

import math

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.environment import (
    LINES,
    BiasStep,
    Environment,
    Push,
    StuckSensor,
    TorqueLoss,
    parse_disturbances,
)
from unicycle_model.lateral import lateral_coefficients
from unicycle_model.paramset import ParameterError
from unicycle_plant.disturbances import DisturbanceSchedule
from unicycle_plant.plant import Plant, PlantOptions


# --------------------------------------------------------------------- validation
def test_parse_all_kinds():
    events = parse_disturbances(
        '[{t: 1.0, kind: push, lateral_force: 60, height: 0.9, duration: 0.2},'
        ' {t: 2, kind: bias_step, line: yaw_rate, step: 0.01},'
        ' {t: 3, kind: stuck_sensor, line: roll, duration: 0.5},'
        ' {t: 4, kind: torque_loss, motor: yaw, fraction: 0.3, label: amplifier}]')
    assert events == (Push(1.0, 0.2, lateral_force=60.0, height=0.9),
                      BiasStep(2.0, 'yaw_rate', 0.01), StuckSensor(3.0, 'roll', 0.5),
                      TorqueLoss(4.0, 'yaw', 0.3))
    assert events[3].end == math.inf and parse_disturbances('') == ()


@pytest.mark.parametrize('events, match', [
    ([{'t': 1, 'kind': 'shove'}], r"disturbances\[0\].kind = 'shove' is not allowed; "
                                  r'expected one of push, bias_step'),
    ([{'t': 1}], r'disturbances\[0\].kind: missing key'),
    ([{'t': 1, 'kind': 'push', 'roll_torque': 10}], r'disturbances\[0\].duration: missing'),
    ([{'t': 1, 'kind': 'push', 'duration': 0.1}], 'a push needs a non-zero'),
    ([{'t': 1, 'kind': 'push', 'duration': 0.0, 'roll_torque': 5}],
     r'duration = 0.0 is out of range \(0.0, 10.0\] s'),
    ([{'t': 1, 'kind': 'push', 'duration': 0.1, 'roll_torque': 5e3}],
     r'roll_torque = 5000.0 is out of range \[-1000.0, 1000.0\] N\*m'),
    ([{'t': 1, 'kind': 'push', 'duration': 0.1, 'roll_torque': 5, 'height': 1}],
     'height: only meaningful with a force'),
    ([{'t': -1, 'kind': 'bias_step', 'line': 'yaw_rate', 'step': 0.1}],
     r'disturbances\[0\].t = -1.0 is out of range'),
    ([{'t': 1, 'kind': 'bias_step', 'line': 'heading', 'step': 0.1}],
     r"line = 'heading' is not allowed; expected one of roll_rate"),
    ([{'t': 1, 'kind': 'torque_loss', 'motor': 'yaw', 'fraction': 1.5}],
     r'fraction = 1.5 is out of range \[0.0, 1.0\]'),
    ([{'t': 1, 'kind': 'torque_loss', 'motor': 'yaw', 'fraction': 0.5, 'line': 'roll'}],
     r'disturbances\[0\].line: unknown key for kind torque_loss'),
    ([{'t': 1, 'kind': 'stuck_sensor', 'line': 'roll', 'duration': 'long'}],
     r"duration = 'long': expected a number"),
    ([3], r'disturbances\[0\] = 3: expected a mapping'),
])
def test_errors_name_entry_field_value_and_range(events, match):
    with pytest.raises(ParameterError, match=match):
        parse_disturbances(events, 'disturbances')


def test_plant_validates_the_environment_file(robot, plant_params, tmp_path):
    bad = tmp_path / 'env.yaml'
    bad.write_text('disturbances: [{t: 1, kind: torque_loss, motor: yaw, fraction: 2}]\n')
    with pytest.raises(ConfigError, match=r'disturbances\[0\].fraction'):
        Plant(robot, plant_params.replace(environment_file=str(bad)), 0)


def test_push_impulse_exact_whatever_the_grid():
    sched = DisturbanceSchedule(parse_disturbances(
        [{'t': 0.0123, 'kind': 'push', 'roll_torque': 7.0, 'duration': 0.0417}]), 0.25)
    h = 0.0024975
    impulse = sum(sched.loads(i * h, h)[0] * h for i in range(100))
    assert impulse == pytest.approx(7.0 * 0.0417, rel=1e-12)


# --------------------------------------------------------------------- effects in the plant
def _plant(robot, params, events=None, *, seed=0, options=None):
    env = Environment(events=parse_disturbances(events)) if events is not None else None
    return Plant(robot, params, seed, environment=env,
                 options=options or PlantOptions(prescribed_wheel_speed=True))


def _run(plant: Plant, steps: int, wheel=0.0, turntable=0.0):
    meas, truth = [plant.measure()], [plant.truth()]
    for _ in range(steps):
        plant.step(wheel, turntable)
        meas.append(plant.measure())
        truth.append(plant.truth())
    return meas, truth


def test_roll_push_gives_its_impulse_and_starts_on_time(robot, quiet_params, bare):
    """Frictionless, unfiltered linear plant: the roll-rate change is J/m11 (eq 4.85)."""
    params = quiet_params.replace(initial_wheel_speed=3.0)
    t0, d, torque = 0.5, 0.05, 20.0
    ref = _plant(robot, params, options=bare)
    pushed = _plant(robot, params, f'[{{t: {t0}, kind: push, roll_torque: {torque}, '
                                   f'duration: {d}}}]', options=bare)
    _, a = _run(ref, 12)
    _, b = _run(pushed, 12)
    period = ref.period_s
    k_start = math.floor(t0 / period)                # the step in which it starts
    assert [x.roll_rate for x in a[:k_start + 1]] == [x.roll_rate for x in b[:k_start + 1]]
    k_end = math.ceil((t0 + d) / period)
    delta = b[k_end].roll_rate - a[k_end].roll_rate
    m11 = lateral_coefficients(robot).m11
    # J/m11, plus the small growth of the roll mode (k1g/m11 = 8.9 s^-2) over < 0.11 s
    assert delta == pytest.approx(torque * d / m11, rel=0.03)
    assert delta > torque * d / m11


def test_lateral_force_is_a_roll_torque_about_the_contact(robot, quiet_params):
    params = quiet_params.replace(initial_wheel_speed=3.0)
    force = _plant(robot, params, '[{t: 0.2, kind: push, lateral_force: 50, height: 0.8, '
                                  'duration: 0.1}]')
    torque = _plant(robot, params, '[{t: 0.2, kind: push, roll_torque: -40, duration: 0.1}]')
    _, a = _run(force, 20)
    _, b = _run(torque, 20)
    assert [x.roll for x in a] == pytest.approx([x.roll for x in b], rel=1e-12, abs=1e-15)
    # (0, 0, z) x (0, F, 0) = (-z F, 0, 0): a push towards +y tips the robot to roll < 0
    # (left side down, REP 103)
    assert a[6].roll_rate < 0.0 and a[6].roll < 0.0


def test_yaw_push_below_breakaway_is_held_by_the_tire(robot, quiet_params):
    params = quiet_params.replace(initial_wheel_speed=3.3)
    breakaway = robot.tire.coulomb_coefficient / 3.3 * robot.tire.stiction_ratio
    held = _plant(robot, params, f'[{{t: 0.1, kind: push, yaw_torque: {0.7 * breakaway}, '
                                 'duration: 0.3}]')
    _, tr = _run(held, 8)
    assert all(x.yaw_rate == 0.0 and x.yaw_stuck for x in tr)
    assert tr[4].yaw_friction_torque == pytest.approx(-0.7 * breakaway, rel=1e-6)
    slid = _plant(robot, params, f'[{{t: 0.1, kind: push, yaw_torque: {2.0 * breakaway}, '
                                 'duration: 0.3}]')
    _, tr = _run(slid, 8)
    assert max(x.yaw_rate for x in tr) > 0.05
    assert tr[4].yaw_friction_torque == pytest.approx(-breakaway, rel=1e-6)


def test_bias_step_shifts_only_its_line(robot, quiet_params):
    params = quiet_params.replace(initial_wheel_speed=3.0)
    ref = _plant(robot, params)
    biased = _plant(robot, params, '[{t: 0.3, kind: bias_step, line: yaw_rate, step: 0.02}]')
    ma, ta = _run(ref, 30)
    mb, tb = _run(biased, 30)
    assert ta == tb                                     # the robot does not feel it
    for line in LINES:
        diff = getattr(mb[-1], line) - getattr(ma[-1], line)
        assert diff == pytest.approx(0.02 if line == 'yaw_rate' else 0.0, abs=1e-9)
    k = math.floor(0.3 / ref.period_s)
    assert ma[:k + 1] == mb[:k + 1]                     # nothing before its period
    assert ma[k + 1].yaw_rate != mb[k + 1].yaw_rate     # seen at the end of that period


def test_stuck_sensor_holds_then_resumes(robot, plant_params):
    params = plant_params.replace(initial_wheel_speed=3.0)        # noise on
    ref = _plant(robot, params, seed=5)
    stuck = _plant(robot, params, '[{t: 0.5, kind: stuck_sensor, line: roll_rate, '
                                  'duration: 0.5}]', seed=5)
    ma, _ = _run(ref, 30, turntable=0.05)
    mb, _ = _run(stuck, 30, turntable=0.05)
    period = ref.period_s
    held = [i for i in range(len(mb)) if 0.5 <= i * period < 1.0]
    assert len(held) >= 9
    value = mb[held[0] - 1].roll_rate
    assert all(mb[i].roll_rate == value for i in held)
    assert ma[held[0]].roll_rate != value                          # noise keeps moving
    after = held[-1] + 1
    assert [m.roll_rate for m in mb[after:]] == [m.roll_rate for m in ma[after:]]
    # the noise draws are not disturbed: every other line is unchanged throughout
    for line in LINES[1:]:
        assert [getattr(m, line) for m in ma] == [getattr(m, line) for m in mb]


def test_torque_loss_scales_the_delivered_torque(robot, quiet_params):
    params = quiet_params.replace(initial_wheel_speed=3.0)
    ref = _plant(robot, params)
    lossy = _plant(robot, params, '[{t: 0.2, kind: torque_loss, motor: yaw, fraction: 0.25, '
                                  'duration: 0.3}, {t: 0.2, kind: torque_loss, motor: pitch, '
                                  'fraction: 1.0}]')
    _, ta = _run(ref, 12, wheel=0.1, turntable=0.3)
    _, tb = _run(lossy, 12, wheel=0.1, turntable=0.3)
    period = ref.period_s
    for k in range(len(ta)):
        t = k * period
        if 0.2 + 2.5e-3 < t < 0.5:
            assert tb[k].turntable_torque == pytest.approx(0.75 * ta[k].turntable_torque)
        if t > 0.2 + 2.5e-3:
            assert tb[k].wheel_torque == 0.0
        if t > 0.5 + 2.5e-3:
            assert tb[k].turntable_torque == pytest.approx(ta[k].turntable_torque)
    assert tb[-1].turntable_saturated == ta[-1].turntable_saturated


def test_deterministic_with_seed_and_events(robot, plant_params):
    events = ('[{t: 0.2, kind: push, lateral_force: 40, duration: 0.1}, '
              '{t: 0.4, kind: bias_step, line: roll, step: 0.01}]')
    params = plant_params.replace(initial_wheel_speed=3.0)
    a, b = _plant(robot, params, events, seed=9), _plant(robot, params, events, seed=9)
    assert _run(a, 15, 0.05, 0.2) == _run(b, 15, 0.05, 0.2)
    c = _plant(robot, params, events, seed=10)
    assert _run(c, 15, 0.05, 0.2)[0] != _run(_plant(robot, params, events, seed=9), 15,
                                             0.05, 0.2)[0]


def test_longitudinal_push_tips_the_frame_forward(robot, quiet_params, bare):
    """A forward force at height z: Q_theta = F z, Q_alpha = F r_w (unicycle_model.
    longitudinal): the frame pitches forward (pitch > 0, REP 103) and the robot speeds up;
    a pitch torque alone tips the frame the same way; with the wheel speed prescribed
    (longitudinal states frozen) neither does anything."""
    from dataclasses import replace
    params = quiet_params.replace(initial_wheel_speed=3.0)
    free = replace(bare, prescribed_wheel_speed=False)
    ref = _plant(robot, params, options=free)
    push = _plant(robot, params, '[{t: 0.1, kind: push, longitudinal_force: 50, height: 0.9, '
                                 'duration: 0.1}]', options=free)
    torque = _plant(robot, params, '[{t: 0.1, kind: push, pitch_torque: 45, duration: 0.1}]',
                    options=free)
    _, a = _run(ref, 5)
    _, b = _run(push, 5)
    _, c = _run(torque, 5)
    assert b[-1].pitch_rate - a[-1].pitch_rate > 0.0 and b[-1].pitch > a[-1].pitch
    assert c[-1].pitch > a[-1].pitch
    v = lambda s: s.wheel_speed + s.pitch_rate        # noqa: E731  absolute wheel spin
    assert v(b[3]) > v(a[3])
    frozen = _plant(robot, params, '[{t: 0.1, kind: push, longitudinal_force: 50, '
                                   'duration: 0.1}]', options=bare)
    assert _run(frozen, 5)[1] == _run(_plant(robot, params, options=bare), 5)[1]
