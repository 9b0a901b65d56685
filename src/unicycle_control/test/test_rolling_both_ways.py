"""The scheduled lateral gains for either sign of Omega, derived from the model's parity.

The model (``unicycle_model/test/test_lateral_parity.py``): ``A(-Omega) = S A(Omega) S``,
``S B = B`` with ``S = diag(-1, -1, 1)`` on ``[roll rate, roll, yaw rate]``.  Hence a gain
``K(-Omega) = K(Omega) S`` gives the closed loop at -Omega similar to the one at +Omega:
the roll-rate and roll gains must flip sign, the yaw-rate gain must not; the heading and
integrator gains (heading and its integral are not mirrored) must not either.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp

from unicycle_control.feedback_lti import LateralLTIModel
from unicycle_control.lateral import LateralController
from unicycle_control.lateral_design import closed_loop_matrix, inner_loop_dc_gain
from unicycle_control.lti_analysis import lqr_gains
from unicycle_control.params import LATERAL_LAWS
from unicycle_model.signals import Measurement, Setpoint

MIRROR5 = np.array([-1.0, -1.0, 1.0, 1.0, 1.0])


def test_mirrored_gain_gives_the_same_closed_loop_symbolically():
    """For every Omega and every gain vector: S (A(W) - B K) S = A(-W) - B (K S)."""
    w = sp.symbols('Omega', real=True)
    k1g, k2, m11, i2w, m22, f, b = sp.symbols('k1g k2 m11 I2w m22 f b', positive=True)
    g = sp.symbols('g_rr g_r g_yr', real=True)

    def a_of(om):       # eq 4.85
        return sp.Matrix([[0, k1g / m11, k2 * om / m11], [1, 0, 0],
                          [-i2w * om / m22, 0, -f / m22]])
    bb = sp.Matrix([0, 0, b])
    kk = sp.Matrix([g])
    s = sp.diag(-1, -1, 1)
    forward = a_of(w) - bb * kk
    backward = a_of(-w) - bb * (kk * s)
    assert sp.simplify(s * forward * s - backward) == sp.zeros(3, 3)
    # and NOT with the gains unchanged: the characteristic polynomial differs by terms
    # odd in Omega times the roll gains (the loop would be mirrored into instability)
    lam = sp.symbols('lambda')
    diff = sp.expand((a_of(-w) - bb * kk).charpoly(lam).as_expr()
                     - forward.charpoly(lam).as_expr())
    assert diff != 0
    assert sp.expand(diff.subs(w, -w) + diff) == 0                # odd in Omega
    assert sp.expand(diff.subs({g[0]: 0, g[1]: 0})) == 0          # through the roll gains


@pytest.mark.parametrize('omega', [0.5, 2.0, 5.0])
def test_lqr_design_itself_has_the_parity(robot, lat_params, omega):
    """The optimal gain (not a rule we impose): K(-Omega) = K(Omega) S."""
    model = LateralLTIModel.from_robot(robot)
    q = (lat_params.q_roll_rate, lat_params.q_roll, lat_params.q_yaw_rate)
    fwd = lqr_gains(model, omega, q, 0.1)
    back = lqr_gains(model, -omega, q, 0.1)
    np.testing.assert_allclose(back, fwd * MIRROR5[:3], rtol=1e-9)


@pytest.fixture(scope='module')
def controllers(robot, lat_params):
    return {law: LateralController(robot, dataclasses.replace(lat_params, law=law))
            for law in LATERAL_LAWS}


@pytest.mark.parametrize('law', LATERAL_LAWS)
@pytest.mark.parametrize('omega', [0.2, 0.4, 0.5, 1.3, 3.3, 5.7, 8.0])
def test_schedule_is_mirrored(controllers, robot, law, omega):
    c = controllers[law]
    for rate in (0.0, 2.0):
        np.testing.assert_allclose(c.gains_at(-omega, -rate),
                                   c.gains_at(omega, rate) * MIRROR5, rtol=1e-12, atol=0)
    # the residualized heading loop's DC gain is even (so are K_h, K_i)
    inner = c.inner_law.static_gains
    assert inner_loop_dc_gain(robot, -omega, lambda w: inner(abs(w)) * MIRROR5[:3]
                              if w < 0 else inner(w)) == pytest.approx(
        inner_loop_dc_gain(robot, omega, inner), rel=1e-9)


@pytest.mark.parametrize('law', LATERAL_LAWS)
@pytest.mark.parametrize('omega', [0.5, 2.5, 5.7])
def test_closed_loop_backward_is_the_forward_one(controllers, robot, law, omega):
    """Discrete 5-state loop at 18.2 Hz: same eigenvalues rolling backward; and the
    unmirrored gains (the schedule of Omega > 0 used as it was) are unstable backward."""
    c = controllers[law]
    fwd = np.linalg.eigvals(closed_loop_matrix(robot, omega, c.gains_at(omega)))
    back = np.linalg.eigvals(closed_loop_matrix(robot, -omega, c.gains_at(-omega)))
    np.testing.assert_allclose(np.sort_complex(back), np.sort_complex(fwd), atol=1e-9)
    assert np.max(np.abs(back)) < 1.0
    naive = np.linalg.eigvals(closed_loop_matrix(robot, -omega, c.gains_at(omega)))
    assert np.max(np.abs(naive)) > 1.0


def _meas(rr, roll, yr, w):
    return Measurement(roll_rate=rr, pitch_rate=0.0, yaw_rate=yr, roll=roll, pitch=0.0,
                       wheel_speed=w, turntable_speed=0.0)


@pytest.mark.parametrize('law', LATERAL_LAWS)
def test_step_mirrors_the_torque(controllers, law):
    """Rolling backward with the mirrored state gives the same torque (yaw does not flip),
    step by step, Omegadot estimate and observer included."""
    c = controllers[law]
    outs = []
    for sign in (1.0, -1.0):
        c.reset()
        run = []
        for k in range(30):
            w = sign * (2.0 + 0.05 * k)
            run.append(c.step(_meas(sign * 0.02 * math.cos(k), sign * 0.03, 0.01, w),
                              Setpoint(w, 0.05)))
        outs.append(run)
    np.testing.assert_allclose(outs[1], outs[0], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize('law', LATERAL_LAWS)
def test_through_zero_is_continuous_and_finite(controllers, robot, law):
    """A wheel-speed sweep -2 -> +2 rad/s: gains continuous through 0 (roll gains faded
    to zero inside the floor), torque finite and within the limit."""
    c = controllers[law]
    speeds = np.linspace(-2.0, 2.0, 801)
    g = np.array([c.gains_at(w) for w in speeds])
    assert np.all(np.isfinite(g))
    np.testing.assert_array_equal(g[400, :2], [0.0, 0.0])          # Omega = 0
    jumps = np.max(np.abs(np.diff(g, axis=0)), axis=0)
    assert np.all(jumps < 0.05 * np.max(np.abs(g), axis=0) + 1e-12)
    c.reset()
    lim = robot.actuators.yaw_torque_limit
    for w in speeds:
        u = c.step(_meas(0.01, 0.02, 0.0, float(w)), Setpoint(float(w), 0.0))
        assert math.isfinite(u) and abs(u) <= lim
    assert c.fault_count == 0


@pytest.mark.parametrize('law', ['thesis_schedule', 'lqr_schedule', 'feedback_lti'])
def test_validity_region_of_the_frozen_loop(controllers, robot, law):
    """The 5-state loop at 18.2 Hz, frozen at Omega: stable for |Omega| from the schedule
    floor (0.4 rad/s) to 5.7 rad/s both ways, unstable at 0.3 rad/s (faded roll gains,
    little roll authority): the lateral loop's validity region |Omega| >= 0.4 rad/s."""
    c = controllers[law]

    def rho(w):
        return float(np.max(np.abs(np.linalg.eigvals(closed_loop_matrix(robot, w,
                                                                           c.gains_at(w))))))
    for w in np.linspace(0.4, 5.7, 12):
        assert rho(w) < 1.0 and rho(-w) < 1.0, w
    assert rho(0.3) > 1.0 and rho(-0.3) > 1.0
