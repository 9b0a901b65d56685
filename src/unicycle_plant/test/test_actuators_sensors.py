"""Output filters, command sanitizing, anti-aliasing filters and the A/D (ch 2, ch 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from unicycle_model.environment import LINES
from unicycle_model.signals import all_finite
from unicycle_plant.actuators import Motor
from unicycle_plant.filters import DiscreteFilter2, butterworth2
from unicycle_plant.plant import InitialCondition, Plant, PlantOptions
from unicycle_plant.sensors import Quantization, SensorSuite


def butter_step(cutoff_hz: float, times: np.ndarray) -> np.ndarray:
    num, den = signal.butter(2, 2 * np.pi * cutoff_hz, analog=True)
    return signal.step((num, den), T=times)[1]


def test_butterworth_design_is_scipys():
    a, b, c, d = butterworth2(8.0)
    num, den = signal.ss2tf(a, b, c, d)
    ref_num, ref_den = signal.butter(2, 2 * np.pi * 8.0, analog=True)
    assert np.allclose(den, ref_den) and np.allclose(num[0][-1], ref_num[-1])
    w, mag = signal.freqs(num[0], den, worN=[2 * np.pi * 8.0])
    assert abs(mag[0]) == pytest.approx(1 / math.sqrt(2))        # -3 dB at the cut-off


def test_output_filter_step_matches_scipy(robot):
    """50 Hz output filter: the motor's torque at sub-step starts, middles and ends equals
    the continuous Butterworth step response (the held command makes ZOH exact)."""
    h = 0.0025
    motor = Motor('yaw', 1.0, 25.0, robot.actuators.output_filter_hz, h)
    motor.command(0.4)
    starts, middles, ends = [], [], []
    for _ in range(22):
        y0, ym, y1 = motor.advance()
        starts.append(y0)
        middles.append(ym)
        ends.append(y1)
    want = 0.4 * butter_step(50.0, 0.5 * h * np.arange(45))     # on the half-step grid
    assert np.max(np.abs(np.array(starts) - want[0:44:2])) < 1e-12
    assert np.max(np.abs(np.array(middles) - want[1:44:2])) < 1e-12
    assert np.max(np.abs(np.array(ends) - want[2:45:2])) < 1e-12
    assert motor.torque == ends[-1]
    assert motor.joint_torque() == pytest.approx(25.0 * motor.torque)


def test_antialias_filter_step_matches_scipy():
    h = 0.0025
    flt = DiscreteFilter2(butterworth2(8.0), h, 'foh')
    x = flt.state_from(0.0, 0.0, 1.0)      # at rest, input steps to 1 at t = 0
    got = []
    for _ in range(44):
        got.append(flt.output(*x, 1.0))
        x = flt.step(*x, 1.0)
    want = butter_step(8.0, h * np.arange(44))
    assert np.max(np.abs(np.array(got) - want)) < 1e-12


def test_sensor_lines_filter_the_continuous_signal(robot):
    """Every line runs the 8 Hz filter on the signal between sub-steps: a ramp (exact under
    the first-order hold) gives scipy's lsim response at the sample instants."""
    h = 0.0025
    sensors = robot.sensors.replace(yaw_gyro_bias_initial=0.0)
    suite = SensorSuite(sensors, h, noise=False)
    slopes = np.array([0.1, -0.2, 0.3, 0.4, -0.5, 0.6, -0.7])
    suite.reset(tuple([0.0] * 7), np.random.Generator(np.random.PCG64(0)))
    n = 22 * 4
    for j in range(1, n + 1):
        suite.substep(tuple(slopes * j * h))
    t = np.arange(n + 1) * h
    num, den = signal.butter(2, 2 * np.pi * robot.sensors.antialias_hz, analog=True)
    _, ramp_out, _ = signal.lsim((num, den), U=t, T=t)
    m = suite.sample()
    got = np.array([getattr(m, name) for name in LINES])
    assert np.allclose(got, slopes * ramp_out[-1], rtol=1e-10, atol=1e-13)


def test_command_sanitizing_and_saturation(robot):
    motor = Motor('pitch', robot.actuators.pitch_torque_limit, 72.0, 50.0, 0.0025)
    for bad in (math.nan, math.inf, -math.inf, 'x', None):
        assert motor.command(bad) == 0.0
        assert motor.nonfinite and not motor.saturated
    assert motor.command(10.0) == robot.actuators.pitch_torque_limit and motor.saturated
    assert motor.command(-10.0) == -robot.actuators.pitch_torque_limit and motor.saturated
    assert motor.command(1.0) == 1.0 and not motor.saturated and not motor.nonfinite


def test_nan_command_applies_zero_and_is_flagged(robot, quiet_params):
    options = PlantOptions(prescribed_wheel_speed=False)
    nan_plant = Plant(robot, quiet_params, 3, options=options)
    zero_plant = Plant(robot, quiet_params, 3, options=options)
    for plant in (nan_plant, zero_plant):
        plant.reset(InitialCondition(wheel_speed=3.0, roll=0.01))
    for _ in range(5):
        nan_plant.step(math.nan, math.inf)
        zero_plant.step(0.0, 0.0)
        assert nan_plant.command_nonfinite == (True, True)
        assert nan_plant.truth() == zero_plant.truth()
        assert all_finite(nan_plant.truth()) and all_finite(nan_plant.measure())
    nan_plant.step(0.0, 0.0)
    assert nan_plant.command_nonfinite == (False, False)


def test_saturation_flags_in_truth(robot, quiet_params):
    plant = Plant(robot, quiet_params, 0, options=PlantOptions(prescribed_wheel_speed=True))
    plant.step(5.0, -1.0)
    tr = plant.truth()
    assert tr.wheel_saturated and tr.turntable_saturated
    settled = butter_step(robot.actuators.output_filter_hz, np.array([0.0, plant.period_s]))[1]
    assert tr.wheel_torque == pytest.approx(robot.actuators.pitch_torque_limit * settled)
    assert tr.turntable_torque == pytest.approx(-robot.actuators.yaw_torque_limit * settled)
    plant.step(0.1, 0.1)
    tr = plant.truth()
    assert not tr.wheel_saturated and not tr.turntable_saturated


@pytest.mark.parametrize('noise', [False, True])
def test_wheel_speed_ad_saturates_at_5_7(robot, plant_params, noise):
    plant = Plant(robot, plant_params.replace(noise=noise), 1,
                  options=PlantOptions(prescribed_wheel_speed=True))
    for omega, want in ((6.5, 5.7), (-6.5, -5.7)):
        plant.reset(InitialCondition(wheel_speed=omega))
        for _ in range(5):
            plant.step(0.0, 0.0)
            m = plant.measure()
            if noise:
                assert abs(m.wheel_speed) <= 5.7
            else:
                assert m.wheel_speed == want
        assert plant.truth().wheel_speed == omega


def test_measurement_starts_settled_on_the_true_signals(robot, quiet_params):
    """Filters start at rest on the initial signals: no start-up transient."""
    ideal = robot.replace(sensors=robot.sensors.replace(yaw_gyro_bias_initial=0.0))
    plant = Plant(ideal, quiet_params, 0, options=PlantOptions(prescribed_wheel_speed=True))
    plant.reset(InitialCondition(wheel_speed=3.0, roll=0.02, pitch=0.01))
    m = plant.measure()
    assert m.wheel_speed == pytest.approx(3.0, rel=1e-12)
    assert m.roll == pytest.approx(0.02, rel=1e-12) and m.pitch == pytest.approx(0.01, rel=1e-12)
    assert m.yaw_rate == 0.0 and m.turntable_speed == 0.0


def test_noise_levels_and_bias_random_walk(robot, plant_params):
    """White noise at the configured per-sample levels; the yaw bias walks with variance
    walk^2 * T per period, starting from the configured initial bias."""
    plant = Plant(robot, plant_params, 11, options=PlantOptions(prescribed_wheel_speed=True))
    plant.reset(InitialCondition(wheel_speed=0.0))
    rows, biases = [], []
    for _ in range(2000):
        rows.append(plant.measure())
        biases.append(plant.truth().yaw_gyro_bias)
        plant.step(0.0, 0.0)
    data = np.array([[getattr(m, name) for name in LINES] for m in rows])
    s = robot.sensors
    assert np.std(data[:, 0]) == pytest.approx(s.rate_gyro_noise, rel=0.1)
    assert np.std(data[:, 3]) == pytest.approx(s.vertical_gyro_noise, rel=0.1)
    assert np.std(data[:, 5]) == pytest.approx(s.tachometer_noise, rel=0.1)
    assert biases[0] == s.yaw_gyro_bias_initial
    steps = np.diff(biases)
    assert np.std(steps) == pytest.approx(s.yaw_gyro_bias_walk * math.sqrt(plant.period_s), rel=0.1)
    assert np.std(data[:, 2] - np.array(biases)) == pytest.approx(s.rate_gyro_noise, rel=0.1)


def test_quantization(robot, quiet_params):
    params = quiet_params.replace(quantization_rate=0.01, quantization_angle=0.002,
                                  quantization_speed=0.05)
    plant = Plant(robot, params, 0, options=PlantOptions(prescribed_wheel_speed=True))
    plant.reset(InitialCondition(wheel_speed=3.123, roll=0.0123))
    m = plant.measure()
    assert m.wheel_speed == pytest.approx(3.1, abs=1e-12)
    assert m.roll == pytest.approx(0.012, abs=1e-12)
    assert m.yaw_rate == pytest.approx(0.0, abs=1e-12)     # 0.002 bias < half a step
    with pytest.raises(ValueError, match='rate'):
        Quantization(rate=-1.0)
