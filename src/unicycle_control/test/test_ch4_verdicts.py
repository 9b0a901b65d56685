"""Chapter-4 verdicts on the LPV lateral simulator (fig 4.13-4.16, eq 2.5).

Setting (:mod:`unicycle_control.lpv_sim`): eq 4.85 with a prescribed Omega(t), the real
controller cores at 18.2 Hz (ZOH), RK4 plant, no saturation (the thesis's simulations are
linear), roll regulator alone (``heading_servo = false``), schedule range 0.05-10 rad/s
(the sinusoid of fig 4.14 dips to 0.1 rad/s and fig 4.13 goes to 10 rad/s), Omegadot by
the raw backward difference of the measured wheel speed, z-space poles of eq 4.104 (the
inner LQR at 0.5 rad/s, ``z_design_source = lqr``).  Start: 1 degree of roll.

Measured (report): feedback_linearized loses stability at 0.90 Hz (thesis: 0.8 Hz);
feedback_lti and lti_lqg stay stable to at least 3 Hz; lqr_schedule (r 0.1 -> 0.03) to
2.9 Hz (fig 4.14b; with r 1 -> 0.1 it loses stability at 0.97 Hz).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from unicycle_control.lateral import LateralController
from unicycle_control.lpv_sim import first_order, growth_rate, simulate, sinusoid, thesis_robot


@pytest.fixture(scope='module')
def trobot(robot):
    return thesis_robot(robot)


@pytest.fixture(scope='module')
def make(trobot, lat_params):
    def _make(law, **kw):
        d = dict(law=law, schedule_min_speed=0.05, schedule_max_speed=10.0,
                 heading_servo=False, omega_rate_filter_tau=0.0, omega_rate_limit=1e4,
                 z_design_source='lqr', z_design_speed=0.5)
        d.update(kw)
        return LateralController(trobot, dataclasses.replace(lat_params, **d))
    return _make


def rate(trobot, ctrl, omega_fn, seconds=20.0):
    return growth_rate(simulate(trobot, ctrl, omega_fn, seconds))


@pytest.mark.parametrize('law', ['feedback_lti', 'feedback_linearized', 'lqr_schedule',
                                 'lti_lqg'])
def test_fig_4_13_first_order_speed_changes_stable(trobot, make, law):
    """0.5 -> 10 rad/s first-order changes, tau = 2, 0.33, 0.033 s: stable (decay
    exponents -2.1 .. -3.6 /s measured)."""
    ctrl = make(law)
    for tau in (2.0, 0.33, 0.033):
        assert rate(trobot, ctrl, first_order(0.5, 10.0, tau), 12.0) < -1.0, tau


def test_fig_4_14a_feedback_linearized_loses_stability_near_0_8_hz(trobot, make):
    # the thesis: unstable "near 0.8 Hz"; the bracket holds that and our crossing (0.89-0.90
    # Hz, measured by the sweep of the design command) without pinning the latter
    ctrl = make('feedback_linearized')
    for f in (0.3, 0.6):
        assert rate(trobot, ctrl, sinusoid(2.1, 2.0, f)) < 0.0, f
    for f in (1.2, 1.5):
        assert rate(trobot, ctrl, sinusoid(2.1, 2.0, f)) > 0.0, f


def test_fig_4_14a_feedback_lti_stays_stable(trobot, make):
    ctrl = make('feedback_lti')
    for f in (0.8, 1.2, 2.0, 3.0):
        assert rate(trobot, ctrl, sinusoid(2.1, 2.0, f)) < -1.0, f


def test_fig_4_14b_lqr_schedule_below_0_9_hz(trobot, make):
    ctrl = make('lqr_schedule')
    for f in (0.3, 0.6, 0.85):
        assert rate(trobot, ctrl, sinusoid(2.1, 2.0, f)) < 0.0, f


def test_fig_4_14b_lqr_schedule_stable_where_feedback_linearized_fails(trobot, make):
    """The slowly-varying design (r 0.1 -> 0.03, higher bandwidth at high speed) stays
    stable where feedback_linearized fails (measured: to 2.9 Hz)."""
    ctrl = make('lqr_schedule')
    for f in (0.95, 1.2, 2.0):
        assert rate(trobot, ctrl, sinusoid(2.1, 2.0, f)) < -1.0, f


def test_omega_rate_filter_lag_costs_stability(trobot, make):
    """The Omegadot term must be timely: with a 0.2 s filter on it, feedback_lti loses
    stability at 0.52 Hz (measured), below even feedback_linearized."""
    assert rate(trobot, make('feedback_lti', omega_rate_filter_tau=0.2),
                sinusoid(2.1, 2.0, 0.8)) > 0.0
    assert rate(trobot, make('feedback_lti', omega_rate_filter_tau=0.2),
                sinusoid(2.1, 2.0, 0.4)) < 0.0


def test_fig_4_15_lti_lqg(trobot, make):
    """LTI'd LQG with Omega = 2.1 + 2 sin(0.5 2 pi t): stable; the roll-rate estimate lags
    the true roll rate (fig 4.16): best-correlation shift 2 samples (0.11 s) measured."""
    ctrl = make('lti_lqg')
    run = simulate(trobot, ctrl, sinusoid(2.1, 2.0, 0.5), 10.0)
    assert not run.fell and growth_rate(run) < -1.0
    true, est = run.x[:, 0], run.x_used[:, 0]

    def corr(s):
        a, b = true[:true.size - s], est[s:]
        return float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))

    lag = max(range(6), key=corr)
    assert lag >= 1
    err = est - true
    assert np.sqrt(np.mean(err ** 2)) < np.sqrt(np.mean(true ** 2))   # measured 0.52
    # roll is measured: its estimate is close
    assert np.max(np.abs(run.x_used[:, 1] - run.x[:, 1])) < math.radians(1.0)


def test_eq_2_5_frozen_gains_in_lpv_run(trobot, make):
    """Gains frozen at 0.6 rad/s (schedule clamped to 0.6) at 0.4 rad/s grow; scheduled
    gains decay (heading servo on, 5-state loop)."""
    for law in ('thesis_schedule', 'feedback_lti'):
        frozen = make(law, schedule_min_speed=0.6, schedule_max_speed=0.61,
                      heading_servo=True)
        sched = make(law, heading_servo=True)
        assert rate(trobot, frozen, lambda t: 0.4, 25.0) > 0.0, law
        assert rate(trobot, sched, lambda t: 0.4, 25.0) < 0.0, law
