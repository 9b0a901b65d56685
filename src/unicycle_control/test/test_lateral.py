"""Gain-scheduled lateral servo: thesis inner loop, designed outer loop, eq 2.5, step()."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_control.lateral import LateralController
from unicycle_control.lateral_design import (
    HEADING_GAIN_EQ_2_9,
    INTEGRATOR_GAIN_EQ_2_10,
    closed_loop_matrix,
    lateral_discrete_model,
    thesis_inner_gains,
)
from unicycle_control.lateral_response import heading_step_response
from unicycle_model.lateral import lateral_matrices
from unicycle_model.signals import Measurement, Setpoint


@pytest.fixture(scope='module')
def controller(robot, lat_params):
    return LateralController(robot, lat_params)


def spectral_radius(m):
    return float(np.max(np.abs(np.linalg.eigvals(m))))


@pytest.mark.parametrize('omega', [0.5, 1.0, 2.5, 4.0, 5.0])
def test_thesis_inner_loop_poles(robot, omega):
    """eq 2.6-2.8 (K_phi on roll rate, K_phidot on roll): poles ~ -4.46 +- 5.5j, -2.98."""
    a, b = lateral_matrices(robot, omega)
    k = thesis_inner_gains(omega)
    eig = np.linalg.eigvals(a - b @ k[None, :])
    pair = eig[np.abs(eig.imag) > 1e-6]
    real = eig[np.abs(eig.imag) <= 1e-6].real
    assert pair.size == 2 and real.size == 1
    assert pair[0].real == pytest.approx(-4.46, abs=0.1)
    assert 5.0 <= abs(pair[0].imag) <= 6.1
    assert real[0] == pytest.approx(-2.98, abs=0.25)
    # the opposite sign convention (Gamma = +K x) is unstable
    assert np.max(np.linalg.eigvals(a + b @ k[None, :]).real) > 10.0


def test_full_loop_stable_over_operating_range(robot, controller):
    for omega in np.linspace(0.5, 5.7, 30):
        rho = spectral_radius(closed_loop_matrix(robot, omega, controller.gains_at(omega)))
        assert rho < 0.999, omega


def test_printed_outer_gains_do_not_stabilise(robot):
    """docs/thesis.md: eq 2.9-2.10 with eq 2.6-2.8 give an unstable 5-state loop, either sign."""
    for omega in (0.5, 2.5, 5.0):
        outer = np.array([np.polyval(HEADING_GAIN_EQ_2_9, omega),
                          np.polyval(INTEGRATOR_GAIN_EQ_2_10, omega)])
        for sign in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            gains = np.concatenate([thesis_inner_gains(omega), outer * sign])
            assert spectral_radius(closed_loop_matrix(robot, omega, gains)) > 1.0


@pytest.mark.parametrize('omega', [0.5, 2.5, 5.7])
def test_margins(robot, controller, omega):
    """Stable with the torque gain halved or doubled, and with one extra sample of delay."""
    a, b = lateral_discrete_model(robot, omega)
    k = controller.gains_at(omega)
    for scale in (0.5, 2.0):
        assert spectral_radius(a - scale * b @ k[None, :]) < 1.0
    late = np.zeros((6, 6))
    late[:5, :5] = a
    late[:5, 5] = b[:, 0]
    late[5, :5] = -k
    assert spectral_radius(late) < 1.0


def test_eq_2_5_gains_frozen_at_0_6_unstable_at_0_4(robot, controller):
    """eq 2.5: 0.6 rad/s design at 0.4 rad/s is unstable (printed -13.5, -2.98, -0.26,
    0.136 +- 2.3j); the scheduled gains at 0.4 rad/s are stable."""
    period = robot.sample_period_s
    frozen = np.linalg.eigvals(closed_loop_matrix(robot, 0.4, controller.gains_at(0.6)))
    s = np.log(frozen.astype(complex)) / period
    unstable = s[s.real > 0]
    assert unstable.size == 2 and 2.0 < abs(unstable[0].imag) < 3.0
    assert np.min(s.real) < -10.0                               # fast real pole (-13.5)
    assert np.min(np.abs(s - (-2.98))) < 0.05                   # -2.98
    scheduled = closed_loop_matrix(robot, 0.4, controller.gains_at(0.4))
    assert spectral_radius(scheduled) < 1.0


def test_outer_gains_fit_the_design_points(controller):
    sched = controller.schedule
    assert sched.design_speeds[0] == 0.5 and sched.design_speeds[-1] == 10.0
    assert np.all(np.diff(sched.control_penalties) < 0)       # penalty falls with speed
    fit = np.array([sched.gains_at(w) for w in sched.design_speeds])
    err = (np.max(np.abs(fit - sched.design_gains), axis=0)
           / np.max(np.abs(sched.design_gains), axis=0))
    assert np.all(err < 0.1)
    assert np.all(sched.design_gains < 0)                     # countersteer: as eq 2.9-2.10


def test_gains_at_clamps_to_schedule(controller, lat_params):
    floor = controller.gains_at(lat_params.schedule_min_speed)
    # inside the floor: roll gains faded linearly to zero at standstill, the others held
    np.testing.assert_array_equal(controller.gains_at(0.0), floor * [0, 0, 1, 1, 1])
    np.testing.assert_allclose(controller.gains_at(0.5 * lat_params.schedule_min_speed),
                               floor * [0.5, 0.5, 1, 1, 1], rtol=1e-12)
    np.testing.assert_array_equal(controller.gains_at(50.0),
                                  controller.gains_at(lat_params.schedule_max_speed))
    assert controller.gains_at(2.5).shape == (5,)


@pytest.mark.parametrize('omega', [0.5, 2.5, 5.7])
def test_heading_step_20_degrees(robot, controller, omega):
    ref = math.radians(20.0)
    out = heading_step_response(robot, controller, omega, ref)
    heading, roll, torque = out.T
    t = np.arange(1, heading.size + 1) / 18.2
    outside = np.nonzero(np.abs(heading - ref) > 0.05 * ref)[0]
    assert t[outside[-1]] < 8.0                                 # settles within 8 s (5 %)
    assert np.max(np.abs(roll)) < math.radians(5.0)             # a few degrees of roll
    assert abs(heading[-1] - ref) < math.radians(0.5)
    assert np.max(np.abs(torque)) <= robot.actuators.yaw_torque_limit
    assert abs(controller.heading_estimate - heading[-1]) < math.radians(0.5)


def test_positive_roll_turns_right(controller):
    """Right side down: turn right (negative torque, CW) to steer the wheel under the fall."""
    controller.reset()
    m = Measurement(0.0, 0.0, 0.0, 0.05, 0.0, 2.5, 0.0)
    assert controller.step(m, Setpoint(2.5, 0.0)) < 0.0


def test_heading_error_wraps(controller):
    controller.reset(heading=math.pi - 0.1)
    m = Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 2.5, 0.0)
    controller.step(m, Setpoint(2.5, -math.pi + 0.1))
    assert controller.heading_error == pytest.approx(-0.2)


def test_saturation(robot, controller):
    controller.reset()
    m = Measurement(2.0, 0.0, 0.0, 0.5, 0.0, 0.5, 0.0)
    assert controller.step(m, Setpoint(0.5, 0.0)) == -robot.actuators.yaw_torque_limit
    assert controller.saturated
    m = Measurement(-2.0, 0.0, 0.0, -0.5, 0.0, 0.5, 0.0)
    assert controller.step(m, Setpoint(0.5, 0.0)) == robot.actuators.yaw_torque_limit


def test_integrator_clamped(controller, lat_params):
    controller.reset()
    m = Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 2.5, 0.0)
    for _ in range(3000):
        controller.step(m, Setpoint(2.5, 3.0))
    assert abs(controller.integrator) <= lat_params.integrator_limit


@pytest.mark.parametrize('field', ['roll_rate', 'roll', 'yaw_rate', 'wheel_speed', 'heading'])
@pytest.mark.parametrize('bad', [math.nan, math.inf])
def test_non_finite_input_holds_last_output(controller, field, bad):
    controller.reset()
    good_m = Measurement(0.01, 0.0, 0.02, 0.01, 0.0, 2.5, 0.0)
    good = controller.step(good_m, Setpoint(2.5, 0.3))
    values = {'roll_rate': 0.01, 'pitch_rate': 0.0, 'yaw_rate': 0.02, 'roll': 0.01,
              'pitch': 0.0, 'wheel_speed': 2.5, 'turntable_speed': 0.0}
    heading = 0.3
    if field == 'heading':
        heading = bad
    else:
        values[field] = bad
    out = controller.step(Measurement(**values), Setpoint(2.5, heading))
    assert out == good and math.isfinite(out)
    assert 'non-finite' in controller.fault
    assert math.isfinite(controller.heading_estimate) and math.isfinite(controller.integrator)
    assert math.isfinite(controller.step(good_m, Setpoint(2.5, 0.3)))
    assert controller.fault == ''
