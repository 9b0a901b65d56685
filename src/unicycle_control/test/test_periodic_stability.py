"""Floquet analysis of the lateral loop along a periodic wheel-speed schedule."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from unicycle_control.lateral import LateralController
from unicycle_control.lateral_design import closed_loop_matrix
from unicycle_control.periodic_stability import (
    fore_aft_excursion,
    low_speed_time,
    monodromy,
    samples_per_period,
    schedule_samples,
    stability_map,
)
from unicycle_model.lateral import lateral_matrices


@pytest.fixture(scope='module')
def controller(robot, lat_params):
    return LateralController(robot, lat_params)


@pytest.mark.parametrize('offset', [2.5, -2.5])
def test_constant_schedule_is_the_frozen_loop_to_the_power_n(robot, lat_params, controller,
                                                             offset):
    """A = 0: the monodromy is the frozen 5-state loop (built independently by
    lateral_design) raised to N; the same both ways."""
    res = monodromy(robot, controller, lat_params, 0.0, 0.2, offset)
    frozen = closed_loop_matrix(robot, offset, controller.gains_at(offset))
    np.testing.assert_allclose(res.monodromy, np.linalg.matrix_power(frozen, res.samples),
                               rtol=1e-9, atol=1e-12)
    assert res.samples == samples_per_period(0.2, robot.sample_period_s) == 91
    assert res.frequency == pytest.approx(1.0 / (91 * robot.sample_period_s))
    assert res.stable and res.peak_roll_gain == 1.0     # never inside the floor


def test_discrete_product_matches_the_time_varying_plant(robot, lat_params, controller):
    """The Magnus product against solve_ivp of eq 4.85 with Omega(t) varying inside
    each sample, under the same held torque (gains at the samples), one period of
    3 sin(2 pi 0.2 t) from its crest."""
    amp, f = 3.0, 0.2
    res = monodromy(robot, controller, lat_params, amp, f)
    period, n = robot.sample_period_s, res.samples
    a0, b = lateral_matrices(robot, 0.0)
    a1 = lateral_matrices(robot, 1.0)[0] - a0
    omega_k = schedule_samples(amp, n, 0.0, 0.25 * n)

    def rhs(t, x, u):
        w = amp * math.sin(2 * math.pi * (t / period + 0.25 * n) / n)
        a = a0 + w * a1
        dx = np.zeros(4)
        dx[:3] = a @ x[:3] + b[:, 0] * u
        dx[3] = x[2]
        return dx

    cols = []
    for j in range(5):
        x = np.eye(5)[j]
        for k in range(n):
            u = -float(controller.gains_at(float(omega_k[k])) @ x)
            sol = solve_ivp(rhs, (k * period, (k + 1) * period), x[:4], args=(u,),
                            rtol=1e-10, atol=1e-12)
            iota = x[4] + period * x[3]
            x = np.append(sol.y[:, -1], iota)
        cols.append(x)
    exact = np.array(cols).T
    err = np.max(np.abs(exact - res.monodromy)) / np.max(np.abs(exact))
    assert err < 1e-4
    np.testing.assert_allclose(np.abs(np.linalg.eigvals(exact)).max(), res.spectral_radius,
                               rtol=1e-5)


def test_map_regions(robot, lat_params):
    """Unstable when the amplitude barely exceeds the floor (0.5 rad/s) or the schedule is
    too fast (1 Hz); stable for 3 rad/s at 0.05-0.2 Hz; the transient gain grows without
    bound as the crossings slow down."""
    smap = stability_map(robot, lat_params, np.array([0.5, 3.0, 5.7]),
                         np.array([0.02, 0.05, 0.1, 0.2, 1.0]))
    st = smap.stable
    assert not st[0].any()
    assert st[1, 1:4].all() and st[2, 1:4].all()
    assert not st[:, 4].any()
    assert smap.peak_roll_gain[1, 0] > smap.peak_roll_gain[1, 2] > 1.0


def test_mirrored_offset_gives_the_same_multipliers(robot, lat_params, controller):
    fwd = monodromy(robot, controller, lat_params, 2.0, 0.1, 1.0)
    back = monodromy(robot, controller, lat_params, 2.0, 0.1, -1.0)
    np.testing.assert_allclose(np.sort(np.abs(back.multipliers)),
                               np.sort(np.abs(fwd.multipliers)), rtol=1e-6, atol=1e-12)


def test_omegadot_laws_are_analysed(robot, lat_params):
    lat = dataclasses.replace(lat_params, law='feedback_lti')
    c = LateralController(robot, lat)
    res = monodromy(robot, c, lat, 3.0, 0.1)
    assert np.all(np.isfinite(res.monodromy)) and res.stable


def test_bad_arguments_name_themselves(robot, lat_params, controller):
    with pytest.raises(ValueError, match='frequency'):
        monodromy(robot, controller, lat_params, 1.0, 0.0)
    with pytest.raises(ValueError, match='amplitude'):
        monodromy(robot, controller, lat_params, -1.0, 0.1)
    with pytest.raises(ValueError, match='observer'):
        lat = dataclasses.replace(lat_params, law='lti_lqg')
        monodromy(robot, LateralController(robot, lat), lat, 1.0, 0.1)


def test_excursion_and_low_speed_time(robot):
    r = robot.wheel.radius
    assert fore_aft_excursion(robot, 3.0, 0.1) == pytest.approx(2 * r * 3.0 / (0.2 * math.pi))
    # |3 sin| < 0.4 for 2 asin(0.4/3)/(2 pi 0.1) s per crossing, two crossings
    assert low_speed_time(3.0, 0.1, 0.4) == pytest.approx(4 * math.asin(0.4 / 3) / (0.2 * math.pi))
    assert low_speed_time(0.3, 0.1, 0.4) == pytest.approx(10.0)
