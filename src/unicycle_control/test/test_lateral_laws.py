"""The lateral laws selectable by ``lateral.law``: same interface, finite output, the
Omega -> 0 rule, the Omegadot estimate, frozen-loop stability and eq 2.5."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from unicycle_control.lateral import LateralController, OmegaRateEstimator
from unicycle_control.lateral_design import closed_loop_matrix
from unicycle_control.params import LATERAL_LAWS
from unicycle_model.signals import Measurement, Setpoint

CH4_LAWS = ('lqr_schedule', 'feedback_lti', 'feedback_linearized', 'lti_lqg')


@pytest.fixture(scope='module')
def controllers(robot, lat_params):
    return {law: LateralController(robot, dataclasses.replace(lat_params, law=law))
            for law in LATERAL_LAWS}


def spectral_radius(m):
    return float(np.max(np.abs(np.linalg.eigvals(m))))


def meas(rr=0.0, roll=0.0, yr=0.0, w=2.5):
    return Measurement(roll_rate=rr, pitch_rate=0.0, yaw_rate=yr, roll=roll, pitch=0.0,
                       wheel_speed=w, turntable_speed=0.0)


@pytest.mark.parametrize('law', LATERAL_LAWS)
def test_same_interface_and_finite_output(controllers, robot, law):
    c = controllers[law]
    assert c.law == law
    c.reset()
    lim = robot.actuators.yaw_torque_limit
    for k in range(40):
        u = c.step(meas(0.01, 0.02, 0.0, 0.5 + 0.1 * k), Setpoint(2.0, 0.1))
        assert math.isfinite(u) and abs(u) <= lim
    assert c.gains_at(2.5).shape == (5,)
    # right side down -> turn right (negative torque) for every law (eq 4.85 signs)
    c.reset()
    assert c.step(meas(0.0, 0.05, 0.0, 2.5), Setpoint(2.5, 0.0)) < 0.0


@pytest.mark.parametrize('law', LATERAL_LAWS)
@pytest.mark.parametrize('omega', [0.0, 1e-9, 0.01, -0.01, -3.0, -100.0, 100.0])
def test_omega_to_zero_is_defined_and_safe(controllers, lat_params, law, omega):
    """Outside the schedule range every law uses the edge's gains with Omegadot = 0 (roll
    gains faded by Omega/floor inside the floor, mirrored for Omega < 0); the torque is
    finite and clipped; no NaN at Omega = 0 where Phi is singular."""
    c = controllers[law]
    g = c.gains_at(omega, omega_rate=5.0)
    lo, hi = lat_params.schedule_min_speed, lat_params.schedule_max_speed
    mag = abs(omega)
    sign = math.copysign(1.0, omega)
    if mag < lo:
        edge, roll_factor, rate = lo, omega / lo, 0.0
    elif mag > hi:
        edge, roll_factor, rate = hi, sign, 0.0
    else:                   # the mirror image: Omega and Omegadot both flip
        edge, roll_factor, rate = mag, sign, sign * 5.0
    scale = np.array([roll_factor, roll_factor, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(g, c.gains_at(edge, rate) * scale, rtol=1e-12, atol=0.0)
    assert np.all(np.isfinite(g))
    c.reset()
    for _ in range(20):
        u = c.step(meas(0.02, 0.03, 0.01, omega), Setpoint(omega, 0.0))
        assert math.isfinite(u)
    assert np.all(np.isfinite(c.state_estimate))


@pytest.mark.parametrize('law', LATERAL_LAWS)
@pytest.mark.parametrize('field', ['roll', 'yaw_rate', 'wheel_speed'])
def test_non_finite_input_holds(controllers, law, field):
    c = controllers[law]
    c.reset()
    good = c.step(meas(0.01, 0.01, 0.02), Setpoint(2.5, 0.3))
    values = dict(roll_rate=0.01, pitch_rate=0.0, yaw_rate=0.02, roll=0.01, pitch=0.0,
                  wheel_speed=2.5, turntable_speed=0.0)
    values[field] = math.nan
    assert c.step(Measurement(**values), Setpoint(2.5, 0.3)) == good
    assert 'non-finite' in c.fault
    assert math.isfinite(c.step(meas(0.01, 0.01, 0.02), Setpoint(2.5, 0.3)))


def test_corrupt_wheel_speed_sample_is_held_and_kept_out_of_omegadot(controllers):
    c = controllers['feedback_lti']
    c.reset()
    for _ in range(5):
        c.step(meas(0.0, 0.01, 0.0, w=2.0), Setpoint(2.0, 0.0))
    gains_steady = c.gains_at(2.0, 0.0)
    held = c.step(meas(0.0, 0.01, 0.0, w=1e300), Setpoint(2.0, 0.0))
    assert math.isfinite(held) and 'out-of-range' in c.fault
    c.step(meas(0.0, 0.01, 0.0, w=2.0), Setpoint(2.0, 0.0))
    # no Omegadot spike from the bad sample: the scheduled gains are the steady ones
    assert np.allclose(c.gains_at(2.0, c._rate.rate), gains_steady)
    with pytest.raises(ValueError, match='finite'):
        c.gains_at(math.nan)


def test_lqg_ignores_roll_rate(controllers):
    """lti_lqg measures roll and Omega*psidot only (eq 4.135): roll rate (even NaN) has no
    effect."""
    c = controllers['lti_lqg']
    outs = []
    for rr in (0.0, 5.0, math.nan):
        c.reset()
        outs.append([c.step(meas(rr, 0.02 * k, 0.01), Setpoint(2.5, 0.0)) for k in range(5)])
    assert outs[0] == outs[1] == outs[2]
    assert c.kalman is not None and np.all(c.kalman.error_eigenvalues.real < 0)


def test_rate_term_only_in_feedback_lti(controllers):
    lti, lin = controllers['feedback_lti'], controllers['feedback_linearized']
    np.testing.assert_allclose(lti.gains_at(2.0, 0.0), lin.gains_at(2.0, 0.0))
    assert lti.gains_at(2.0, 4.0)[2] > lti.gains_at(2.0, 0.0)[2]
    np.testing.assert_array_equal(lin.gains_at(2.0, 4.0), lin.gains_at(2.0, 0.0))


def test_omega_rate_estimator():
    est = OmegaRateEstimator(0.1, 0.0, 100.0)
    assert est.update(1.0) == 0.0
    assert est.update(1.5) == pytest.approx(5.0)
    assert est.update(math.nan) == pytest.approx(5.0)       # skipped, restarts differencing
    assert est.update(2.0) == pytest.approx(5.0)
    assert est.update(2.1) == pytest.approx(1.0)
    filt = OmegaRateEstimator(0.1, 0.5, 100.0)
    filt.update(0.0)
    vals = [filt.update(0.2 * (k + 1)) for k in range(60)]  # ramp 2 rad/s^2
    assert vals[0] < 1.0 and vals[-1] == pytest.approx(2.0, rel=1e-3)
    clamp = OmegaRateEstimator(0.1, 0.0, 3.0)
    clamp.update(0.0)
    assert clamp.update(10.0) == 3.0
    with pytest.raises(ValueError, match='omega_rate_filter_tau'):
        OmegaRateEstimator(0.1, -1.0, 3.0)


def test_omega_rate_source_setpoint(robot, lat_params):
    c = LateralController(robot, dataclasses.replace(lat_params, law='feedback_lti',
                                                     omega_rate_source='setpoint'))
    c.reset()
    c.step(meas(w=2.0), Setpoint(2.0, 0.0))
    c.step(meas(w=2.0), Setpoint(2.5, 0.0))       # setpoint moved, measured speed did not
    assert c.omega_rate == pytest.approx(0.5 / robot.sample_period_s)


@pytest.mark.parametrize('law', LATERAL_LAWS)
def test_frozen_loop_stable_with_heading_servo(robot, controllers, law):
    """5-state discrete loop (heading servo included) stable over 0.5-5.7 rad/s."""
    c = controllers[law]
    for omega in np.linspace(0.5, 5.7, 14):
        assert spectral_radius(closed_loop_matrix(robot, omega, c.gains_at(omega))) < 0.999


def test_ch4_inner_loop_eigenvalues(robot, lat_params, controllers):
    """feedback_lti: the designed eigenvalues at every speed (continuous inner loop):
    eq 4.104 with z_design_source = lqr at 0.5 rad/s; the eq 2.6-2.8 loop's at 2.5 rad/s
    with the configured thesis_schedule source."""
    from unicycle_control.lateral_design import thesis_inner_gains
    from unicycle_model.lateral import lateral_matrices
    lqr = LateralController(robot, dataclasses.replace(
        lat_params, law='feedback_lti', z_design_source='lqr', z_design_speed=0.5))
    a, b = lateral_matrices(robot, lat_params.z_design_speed)
    ref = np.sort_complex(np.linalg.eigvals(
        a - b @ thesis_inner_gains(lat_params.z_design_speed)[None, :]))
    assert lat_params.z_design_source == 'thesis_schedule'
    for c, target in ((lqr, np.sort_complex(np.array([-4.125, -3.01 - 0.088j,
                                                      -3.01 + 0.088j]))),
                      (controllers['feedback_lti'], ref)):
        for omega in (0.4, 0.5, 2.5, 5.0, 5.7):
            a, b = lateral_matrices(robot, omega)
            eig = np.sort_complex(np.linalg.eigvals(a - b @ c.gains_at(omega)[None, :3]))
            np.testing.assert_allclose(eig, target, atol=2e-3)


def test_lqr_schedule_fit(robot, controllers):
    """lqr_schedule: the degree-7 fits of Omega*G stay within 2.5 % of the LQR designs;
    the fitted loop is stable with all poles left of -2.5 rad/s, and faster at high speed
    (fig 4.8a).  (The nearly repeated pole pair of eq 4.104 is very sensitive: the 1.2 %
    fit error of the yaw-rate gain at 0.5 rad/s moves -3.01 +- 0.09j, -4.125 to
    -3.52 +- 0.65j, -2.99.)"""
    from unicycle_model.lateral import lateral_matrices
    c = controllers['lqr_schedule']
    d = c.inner_law.design
    fit = np.array([c.inner_law.static_gains(w) for w in d.speeds])
    assert np.max(np.abs(fit - d.gains) / np.abs(d.gains)) < 0.025
    for omega in (0.5, 2.5, 5.0):
        a, b = lateral_matrices(robot, omega)
        eig = np.linalg.eigvals(a - b @ c.gains_at(omega)[None, :3])
        assert np.all(eig.real < -2.5)
    a, b = lateral_matrices(robot, 5.7)
    assert np.linalg.eigvals(a - b @ c.gains_at(5.7)[None, :3]).real.min() < -4.5   # -4.83


@pytest.mark.parametrize('law', LATERAL_LAWS)
def test_eq_2_5_frozen_vs_scheduled(robot, controllers, law):
    """eq 2.5: gains frozen at 0.6 rad/s applied at 0.4 rad/s are unstable; the scheduled
    gains at 0.4 rad/s are stable (5-state discrete loop with the heading servo)."""
    c = controllers[law]
    assert spectral_radius(closed_loop_matrix(robot, 0.4, c.gains_at(0.6))) > 1.0
    assert spectral_radius(closed_loop_matrix(robot, 0.4, c.gains_at(0.4))) < 1.0
