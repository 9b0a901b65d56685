"""Longitudinal LQ servo: stability, margins, step response with the core's own step()."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import cont2discrete

from unicycle_control.longitudinal import LongitudinalController
from unicycle_control.longitudinal_design import augmented_model
from unicycle_model.longitudinal import longitudinal_model
from unicycle_model.signals import Measurement, Setpoint


@pytest.fixture(scope='module')
def controller(robot, long_params):
    return LongitudinalController(robot, long_params)


@pytest.fixture(scope='module')
def plant(robot):
    """Zero-order-hold model at 18.2 Hz, built independently of the design module."""
    a, b = longitudinal_model(robot).state_space()
    ad, bd, *_ = cont2discrete((a, b, np.eye(3), np.zeros((3, 1))), robot.sample_period_s)
    return ad, bd[:, 0]


def meas(x) -> Measurement:
    return Measurement(roll_rate=0.0, pitch_rate=float(x[1]), yaw_rate=0.0, roll=0.0,
                       pitch=float(x[2]), wheel_speed=float(x[0]), turntable_speed=0.0)


def simulate(ctrl, plant, ref, seconds, x0=(0.0, 0.0, 0.0), input_gain=1.0):
    ad, bd = plant
    ctrl.reset()
    x = np.array(x0, dtype=float)
    n = int(round(seconds * 18.2))
    speed, torque, pitch = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        u = ctrl.step(meas(x), Setpoint(wheel_speed=ref, heading=0.0))
        torque[k] = u
        x = ad @ x + bd * (input_gain * u)
        speed[k], pitch[k] = x[0], x[2]
    return speed, torque, pitch


def test_open_loop_augmented_poles_match_eq_2_3(robot, long_params):
    """Continuous equivalents of eq 2.3: 0, rolling mode, +3.53/-3.70, lead -8.12 rad/s."""
    *_, a, _, period = augmented_model(robot, long_params.lead_pole, long_params.lead_zero)
    s = np.sort(np.log(np.linalg.eigvals(a).astype(complex)).real / period)
    np.testing.assert_allclose(s[[0, 1, 3, 4]], [-8.12, -3.70, 0.0, 3.53], atol=0.02)
    assert -0.2 <= s[2] <= -0.1


def test_closed_loop_stable(controller):
    z = controller.closed_loop_poles
    assert z.shape == (5,)
    assert np.max(np.abs(z)) < 0.998           # slowest: the integrator, ~ -0.06 rad/s
    with pytest.raises(ValueError):
        controller.gain[0] = 1.0               # read-only


def test_speed_step_response(controller, plant, robot):
    """1 rad/s step: settles (5 %) within 3 s, overshoot < 10 %, torque well inside 3 N*m."""
    speed, torque, pitch = simulate(controller, plant, 1.0, 30.0)
    t = np.arange(1, speed.size + 1) / 18.2
    outside = np.nonzero(np.abs(speed - 1.0) > 0.05)[0]
    assert t[outside[-1]] < 3.0
    assert speed.max() < 1.10
    assert speed.min() < -0.1                  # non-minimum phase: wheel first backs up
    assert abs(speed[-1] - 1.0) < 0.02           # slow integrator tail
    assert np.max(np.abs(torque)) < 0.5 * robot.actuators.pitch_torque_limit
    assert np.max(np.abs(pitch)) < math.radians(5.0)


@pytest.mark.parametrize('input_gain', [0.5, 2.0])
def test_gain_margin_6_db(controller, plant, input_gain):
    """Stable with the plant's torque gain halved or doubled (>= 6 dB both ways)."""
    speed, _, pitch = simulate(controller, plant, 1.0, 40.0, input_gain=input_gain)
    assert abs(speed[-1] - 1.0) < 0.05 and abs(pitch[-1]) < 0.01


def test_constant_torque_disturbance_is_integrated_out(controller, plant, robot):
    """A 2 degree slope (~0.06 N*m at the motor shaft): speed returns to the setpoint."""
    ad, bd = plant
    controller.reset()
    x = np.zeros(3)
    for _ in range(int(60 * 18.2)):
        u = controller.step(meas(x), Setpoint(wheel_speed=1.0, heading=0.0))
        x = ad @ x + bd * (u - 0.06)
    assert abs(x[0] - 1.0) < 0.02
    assert abs(controller.integrator) > 0.1      # the integrator carries the load


def test_one_sample_extra_delay_tolerated(controller, plant):
    """Robustness to the filters' lag (ch 2): stable with the torque one sample late."""
    ad, bd = plant
    controller.reset()
    x = np.array([0.0, 0.0, 0.02])
    late = 0.0
    for _ in range(int(60 * 18.2)):
        u = controller.step(meas(x), Setpoint(wheel_speed=1.0, heading=0.0))
        x = ad @ x + bd * late
        late = u
    assert abs(x[0] - 1.0) < 0.05 and abs(x[2]) < 0.01


def test_recovers_10_degree_pitch(controller, plant, robot):
    """ch 5: pitch recovers from 10 degree errors (linear model, saturation active)."""
    speed, torque, pitch = simulate(controller, plant, 0.0, 15.0, x0=(0.0, 0.0, math.radians(10)))
    assert abs(pitch[-1]) < math.radians(0.5)
    assert np.max(np.abs(torque)) <= robot.actuators.pitch_torque_limit


def test_positive_pitch_gives_forward_torque(controller):
    """Leaning forward: drive the wheel forward under the frame."""
    controller.reset()
    assert controller.step(meas((0.0, 0.0, 0.05)), Setpoint(0.0, 0.0)) > 0.0


def test_saturation(controller, robot):
    controller.reset()
    u = controller.step(meas((0.0, 0.0, 1.0)), Setpoint(0.0, 0.0))
    assert u == robot.actuators.pitch_torque_limit and controller.saturated
    u = controller.step(meas((0.0, 0.0, -1.0)), Setpoint(0.0, 0.0))
    assert u == -robot.actuators.pitch_torque_limit


def test_setpoint_clamped(controller, long_params):
    controller.reset()
    big = controller.step(meas((0.0, 0.0, 0.0)), Setpoint(100.0, 0.0))
    controller.reset()
    top = controller.step(meas((0.0, 0.0, 0.0)), Setpoint(long_params.speed_setpoint_max, 0.0))
    assert big == top


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_input_holds_last_output(controller, bad):
    controller.reset()
    good = controller.step(meas((0.5, 0.01, 0.02)), Setpoint(1.0, 0.0))
    for m, s in ((meas((bad, 0.0, 0.0)), Setpoint(1.0, 0.0)),
                 (meas((0.0, bad, 0.0)), Setpoint(1.0, 0.0)),
                 (meas((0.0, 0.0, bad)), Setpoint(1.0, 0.0)),
                 (meas((0.0, 0.0, 0.0)), Setpoint(bad, 0.0))):
        assert controller.step(m, s) == good
        assert 'non-finite' in controller.fault
    assert controller.fault_count == 4
    assert math.isfinite(controller.lead_state) and math.isfinite(controller.integrator)
    controller.step(meas((0.5, 0.01, 0.02)), Setpoint(1.0, 0.0))
    assert controller.fault == ''


def test_sine_through_zero_is_tracked(controller, plant, robot, long_params):
    """A wheel-speed profile 2 sin(2 pi 0.1 t) rad/s, forward and backward through zero:
    the setpoint range is +-5.7 rad/s, so nothing is clamped; the loop (linear model) follows
    with gain ~1 and the lag of its ~0.3 Hz bandwidth (-38 deg measured); reversing the
    profile reverses the response exactly (the longitudinal dynamics are even in Omega)."""
    assert long_params.speed_setpoint_min == -long_params.speed_setpoint_max == -5.7
    ad, bd = plant
    period = robot.sample_period_s
    f, amp = 0.1, 2.0
    n = int(round(40.0 / period))
    runs = []
    for sign in (1.0, -1.0):
        controller.reset()
        x = np.zeros(3)
        speed = np.empty(n)
        for k in range(n):
            ref = sign * amp * math.sin(2.0 * math.pi * f * k * period)
            u = controller.step(meas(x), Setpoint(wheel_speed=ref, heading=0.0))
            assert math.isfinite(u) and controller.fault == ''
            x = ad @ x + bd * u
            speed[k] = x[0]
        runs.append(speed)
    np.testing.assert_allclose(runs[1], -runs[0], rtol=0, atol=1e-9)
    t = (np.arange(n) + 1) * period
    late = t > 20.0                                       # two periods of settling
    basis = np.c_[np.sin(2 * np.pi * f * t[late]), np.cos(2 * np.pi * f * t[late])]
    (s, c), *_ = np.linalg.lstsq(basis, runs[0][late], rcond=None)
    gain, phase = math.hypot(s, c) / amp, math.degrees(math.atan2(c, s))
    assert 0.95 < gain < 1.08
    assert -45.0 < phase < -30.0
    assert runs[0][late].min() < -0.95 * amp and runs[0][late].max() > 0.95 * amp
    assert np.sum(np.diff(np.sign(runs[0][late])) != 0) >= 4    # crosses zero each half period


def _with_wheel_rail(robot, rail):
    """The robot with its wheel-speed A/D limit moved to ``rail`` [rad/s]."""
    import dataclasses
    return dataclasses.replace(robot, sensors=dataclasses.replace(robot.sensors,
                                                                  wheel_speed_limit=rail))


def _hold_at_rail(ctrl, plant, robot, seconds, seed=3):
    """Hold 5.7 rad/s on the linear model, the tachometer clipped at the robot's A/D rail.

    The reading is the true speed plus the tachometer's noise, clipped at
    ``robot.sensors.wheel_speed_limit`` (as :mod:`unicycle_plant.sensors` does); the
    controller may or may not know that rail.
    :returns: true wheel speed per step [rad/s], up to a runaway past 50 rad/s.
    """
    ad, bd = plant
    rng = np.random.default_rng(seed)
    rail = robot.sensors.wheel_speed_limit
    noise = robot.sensors.tachometer_noise
    ctrl.reset()
    x = np.array([rail, 0.0, 0.0])
    n = int(round(seconds * 18.2))
    speed = np.empty(n)
    for k in range(n):
        reading = min(max(x[0] + noise * rng.standard_normal(), -rail), rail)
        m = Measurement(roll_rate=0.0, pitch_rate=float(x[1]), yaw_rate=0.0, roll=0.0,
                        pitch=float(x[2]), wheel_speed=reading, turntable_speed=0.0)
        u = ctrl.step(m, Setpoint(wheel_speed=rail, heading=0.0))
        x = ad @ x + bd * u
        speed[k] = x[0]
        if abs(x[0]) > 50.0:
            return speed[:k + 1]
    return speed


def test_speed_at_the_tachometer_rail_is_held(robot, long_params, plant):
    """At 5.7 rad/s, the A/D limit (ch 5), the wheel stays at the rail for ten minutes.

    A controller that takes the clipped reading as the speed (its rail moved out of
    reach) lets the integrator wind the wheel past the rail, where the loop cannot see it.
    """
    rail = robot.sensors.wheel_speed_limit
    guarded = _hold_at_rail(LongitudinalController(robot, long_params), plant, robot, 600.0)
    naive = _hold_at_rail(LongitudinalController(_with_wheel_rail(robot, 100.0), long_params),
                          plant, robot, 600.0)
    assert guarded.size == int(round(600.0 * 18.2))
    assert np.max(np.abs(guarded - rail)) < 0.1
    assert np.max(naive) > rail + 0.3


def test_rail_prediction_is_the_design_model_and_never_below_the_rail(robot, long_params):
    """A railed reading is replaced by the one-step prediction of A_d, B_d, floored at the rail."""
    ctrl = LongitudinalController(robot, long_params)
    rail = robot.sensors.wheel_speed_limit
    sp = Setpoint(wheel_speed=5.0, heading=0.0)

    def m(speed, rate=0.02, pitch=-0.01):
        return Measurement(roll_rate=0.0, pitch_rate=rate, yaw_rate=0.0, roll=0.0,
                           pitch=pitch, wheel_speed=speed, turntable_speed=0.0)

    u0 = ctrl.step(m(5.65), sp)
    assert not ctrl.speed_predicted and ctrl.speed_used == 5.65
    ctrl.step(m(rail), sp)
    ad, bd = ctrl.design.plant_a, ctrl.design.plant_b
    expected = float(ad[0] @ [5.65, 0.02, -0.01] + bd[0, 0] * u0)
    assert ctrl.speed_predicted
    assert ctrl.speed_used == pytest.approx(max(rail, expected), rel=1e-12)
    assert ctrl.speed_used >= rail
    # backward: the lower rail, mirrored
    ctrl.reset()
    ctrl.step(m(-5.65), Setpoint(wheel_speed=-5.0, heading=0.0))
    ctrl.step(m(-rail), Setpoint(wheel_speed=-5.0, heading=0.0))
    assert ctrl.speed_predicted and ctrl.speed_used <= -rail
    # a first sample at the rail has nothing to predict from: the reading is used
    ctrl.reset()
    ctrl.step(m(rail), sp)
    assert not ctrl.speed_predicted and ctrl.speed_used == rail


def test_below_the_rail_nothing_changes(robot, long_params):
    """Readings inside the A/D range give the same torques whatever the rail."""
    a = LongitudinalController(robot, long_params)
    b = LongitudinalController(_with_wheel_rail(robot, 100.0), long_params)
    rng = np.random.default_rng(7)
    for _ in range(500):
        x = rng.uniform([-5.6, -1.0, -0.2], [5.6, 1.0, 0.2])
        sp = Setpoint(wheel_speed=float(rng.uniform(-5.7, 5.7)), heading=0.0)
        assert a.step(meas(x), sp) == b.step(meas(x), sp)
