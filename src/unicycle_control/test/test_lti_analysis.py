"""Pole placement, slowly-varying design, circle criterion, Lipschitz and rate bounds, and
the z-space Kalman filter: properties and the thesis's printed numbers (eq 4.103-4.142)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_control.feedback_lti import A_Z, B_Z, LateralLTIModel
from unicycle_control.lti_analysis import (
    enclosing_disk,
    first_order_rate_ratio,
    gain_margin_circle,
    lipschitz_bound,
    nyquist,
    place_z_gains,
    rate_sector,
    rate_sector_system,
    sinusoid_frequency_bound,
    slowly_varying_design,
    z_closed_loop,
)
from unicycle_control.lti_observer import ZSpaceObserver, continuous_kalman, discrete_kalman

KZ_4_105 = np.array([37.4233, 33.9111, 10.1465])
KZ_4_125 = np.array([68.8, 53.8, 13.3])


@pytest.fixture(scope='module')
def model(robot):
    return LateralLTIModel.from_robot(robot)


def test_placed_poles_where_asked():
    for poles in ([-1.0, -2.0, -3.0], [-3.01 + 0.088j, -3.01 - 0.088j, -4.125],
                  [-7.07, -3.11 + 0.16j, -3.11 - 0.16j]):
        k = place_z_gains(poles)
        np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(z_closed_loop(k))),
                                   np.sort_complex(np.array(poles, dtype=complex)), atol=1e-9)


def test_eq_4_104_105():
    """eq 4.104 -> eq 4.105 to the precision the eigenvalues are printed (3 digits)."""
    k = place_z_gains([-3.01 + 0.088j, -3.01 - 0.088j, -4.125])
    np.testing.assert_allclose(k, KZ_4_105, rtol=1e-3)
    # and the printed K_z has the printed eigenvalues to their rounding
    eig = np.sort_complex(np.linalg.eigvals(z_closed_loop(KZ_4_105)))
    np.testing.assert_allclose(eig, np.sort_complex(np.array([-4.125, -3.01 + 0.088j,
                                                              -3.01 - 0.088j])), atol=2e-3)
    # eq 4.125: K_z = [68.8 53.8 13.3] -> -7.07, -3.11 +- 0.16j (printed; ours -3.12 +- 0.10j)
    eig = np.sort_complex(np.linalg.eigvals(z_closed_loop(KZ_4_125)))
    assert eig.real.min() == pytest.approx(-7.07, abs=0.02)   # K_z printed to 3 digits
    assert np.sort(eig.real)[1] == pytest.approx(-3.11, abs=0.02)


def test_circle_gain_margins_eq_4_110_to_4_112():
    gm = gain_margin_circle(KZ_4_105)
    assert gm.max_gain == pytest.approx(0.034232, abs=5e-7)            # fig 4.9
    np.testing.assert_allclose(gm.delta, [29.2, 26.5, 7.9], atol=0.05)  # eq 4.110-4.111
    assert gm.epsilon == pytest.approx(7.9, abs=0.05)                   # eq 4.112


def test_circle_bound_is_tight_on_the_nyquist_plot():
    """The disk touches the plot (max |g| attained on the grid), and the symmetric sector it
    certifies is not exceeded by a constant perturbation: the loop with the constant
    dK0 = +-rho is stable (circle criterion is sufficient, so constant gains inside must be
    stable)."""
    gm = gain_margin_circle(KZ_4_105)
    c = KZ_4_105 / KZ_4_105[0]
    g = nyquist(z_closed_loop(KZ_4_105), B_Z, c)
    disk = enclosing_disk(g, symmetric=True)
    assert disk.radius == pytest.approx(np.max(np.abs(g)))
    dist = np.abs(g)
    assert np.sum(dist >= disk.radius * (1 - 1e-6)) >= 1
    # a finer grid does not exceed the radius (the peak is resolved)
    fine = np.abs(nyquist(z_closed_loop(KZ_4_105), B_Z, c, np.linspace(0, 20, 20001)))
    assert fine.max() <= disk.radius * (1 + 1e-5)
    rho = 1.0 / gm.max_gain
    for d0 in (-rho, rho):
        eig = np.linalg.eigvals(z_closed_loop(KZ_4_105 + d0 * c))
        assert eig.real.max() < 0


def test_lipschitz_eq_4_113_4_114():
    dp, tmax, tp = 5.0, 1.0 / 3.0, 2.0
    assert lipschitz_bound(7.9, dp, tmax, tp) == pytest.approx(10.3, abs=0.05)
    assert lipschitz_bound(29.2, dp, tmax, tp) == pytest.approx(38.0, abs=0.05)
    assert lipschitz_bound(26.5, dp, tmax, tp) == pytest.approx(34.5, abs=0.05)
    assert lipschitz_bound(7.9, dp, math.inf, tp) == pytest.approx(7.9 / 5)   # eq 4.62


def test_rate_sector_eq_4_116_to_4_120(model):
    """Our disk: radius 0.2187 (thesis 0.218); sector -4.09 <= Omegadot/Omega <= 5.18.

    The thesis prints -5.6657 <= Omegadot/Omega <= 3.8536: the mirror image.  With its own
    eq 4.116 a constant Omegadot/Omega below -K0/a1 = -4.20 makes the constant term
    negative (unstable), so -5.67 cannot be in a stable sector; the thesis's disk does
    (nearly) contain the Nyquist plot of -g (sign of y flipped), which is what it drew."""
    disk = rate_sector(model, KZ_4_105)
    assert disk.radius == pytest.approx(0.218, abs=1e-3)
    assert disk.lower == pytest.approx(-4.089, abs=2e-3)
    assert disk.upper == pytest.approx(5.185, abs=2e-3)
    # within the constant-rate Routh-Hurwitz range of eq 4.116
    k0, k1, k2 = KZ_4_105
    assert -k0 / model.a1 < disk.lower and disk.upper < (k2 * k1 - k0) / (k1 + model.a1)
    # the thesis's disk D(-5.6657, 3.8536) nearly contains the plot of -g (2.4 % short:
    # farthest point 0.2232 from its centre, radius 0.2180) and is far from that of g
    a, b, c = rate_sector_system(model, KZ_4_105)
    g = nyquist(a, b, c)
    center, radius = (-1 / 3.8536 + 1 / 5.6657) / 2, (1 / 3.8536 + 1 / 5.6657) / 2
    assert np.max(np.abs(-g - center)) <= radius * 1.03
    assert np.max(np.abs(g - center)) > radius * 1.2
    # symmetric sector (periodic rates, eq 4.132): rho = 1/max|g| = 4.20 (thesis 3.854)
    sym = rate_sector(model, KZ_4_105, symmetric=True)
    assert sym.upper == pytest.approx(4.2009, abs=1e-3) and sym.lower == -sym.upper


def test_rate_sector_eq_4_125_4_126(model):
    """Higher-bandwidth K_z: thesis D(-8, 7.576) (real-axis points -0.125, 0.132); ours
    (same mirror as eq 4.120) -7.55 .. 8.17, radius 0.1274 (thesis 0.1285)."""
    disk = rate_sector(model, KZ_4_125)
    assert disk.radius == pytest.approx(0.1285, abs=2e-3)
    assert -disk.upper == pytest.approx(-8.0, abs=0.2)   # ours 8.17
    assert -disk.lower == pytest.approx(7.576, abs=0.05)  # ours 7.55


def test_first_order_and_sinusoid_bounds():
    assert first_order_rate_ratio(0.0, 2.0, 0.5, 5.0) == pytest.approx(5.0)      # eq 4.124
    assert first_order_rate_ratio(0.0, 2.0, 1.0, 5.0) == pytest.approx(2.5)
    tmax = 1.0 / 3.0
    assert first_order_rate_ratio(tmax, tmax / 10, 0.5, 5.0) == pytest.approx(1.2e-3, rel=0.05)
    assert first_order_rate_ratio(tmax, tmax, 0.5, 5.0) == pytest.approx(1.51, abs=0.01)
    # eq 4.130 prints 1.35 from its approximate row of eq 4.127; exact value 1.39
    assert first_order_rate_ratio(tmax, 10 * tmax, 0.5, 5.0) == pytest.approx(1.39, abs=0.01)
    w = sinusoid_frequency_bound(3.854, 2.5, 2.0)                                 # eq 4.134
    assert w == pytest.approx(0.964, abs=1e-3) and w / (2 * math.pi) == pytest.approx(0.153,
                                                                                      abs=1e-3)
    assert sinusoid_frequency_bound(3.854, 2.1, 2.0) / (2 * math.pi) == pytest.approx(0.031,
                                                                                     abs=1e-3)
    with pytest.raises(ValueError, match='omega0'):
        sinusoid_frequency_bound(3.854, 1.0, 2.0)


def test_slowly_varying_design(model, lat_params):
    speeds = np.linspace(lat_params.design_min_speed, lat_params.design_max_speed,
                         lat_params.design_points)
    q = (lat_params.q_roll_rate, lat_params.q_roll, lat_params.q_yaw_rate)
    # the thesis-fitted penalty at 0.5 rad/s (z_design_penalty = 1), falling to 0.1
    d = slowly_varying_design(model, speeds, q, lat_params.z_design_penalty, 0.1)
    assert np.all(np.diff(d.penalties) < 0)
    assert np.all(d.eigenvalues.real < 0)
    # the configured weights reproduce eq 4.104 at 0.5 rad/s, hence eq 4.105
    np.testing.assert_allclose(np.sort_complex(d.eigenvalues[0]),
                               np.sort_complex(np.array([-4.125, -3.01 - 0.088j,
                                                         -3.01 + 0.088j])), atol=2e-3)
    np.testing.assert_allclose(d.z_gains[0], KZ_4_105, rtol=1e-3)
    # bandwidth grows with speed (fig 4.8): the fastest pole moves left
    assert d.eigenvalues[-1].real.min() < d.eigenvalues[0].real.min() - 3.0
    # z-space gains mapped back give the system gains
    for w, g, k in zip(d.speeds, d.gains, d.z_gains):
        np.testing.assert_allclose(model.system_gains(k, w), g, rtol=1e-9, atol=1e-12)


def test_kalman_eq_4_139_to_4_142(model):
    kf = continuous_kalman(model, 1.0, (1e-4, 1e-3))
    np.testing.assert_allclose(kf.gain, [[5.5953, -0.4595], [16.709, -1.1526],
                                         [48.804, 27.601]], rtol=2e-4)           # eq 4.140
    np.testing.assert_allclose(model.output_matrix_z()[1],
                               [-model.coefficients.k1g / model.coefficients.k2, 0,
                                model.coefficients.m11 / model.coefficients.k2])  # eq 4.137
    eig = np.sort(np.linalg.eigvals(A_Z - B_Z @ KZ_4_105[None, :] - kf.gain @ kf.c_z).real)
    np.testing.assert_allclose(eig, [-146.33, -6.1911, -3.0038], rtol=1e-4)       # eq 4.142


def test_measurement_matrix_independent_of_omega(model):
    c_x = lambda w: np.array([[0.0, 1.0, 0.0], [0.0, 0.0, w]])                     # eq 4.135
    for w in (0.5, 2.0, 7.0):
        np.testing.assert_allclose(c_x(w) @ model.phi_inv(w), model.output_matrix_z())


def test_discrete_observer_converges(model, robot):
    kf = discrete_kalman(model, robot.sample_period_s)
    assert np.all(kf.error_eigenvalues.real < 0)
    obs = ZSpaceObserver(kf)
    z = np.array([0.05, -0.1, 0.3])
    for k in range(250):
        nu = float(-KZ_4_105 @ z) + 0.5 * math.sin(0.3 * k)
        obs.correct(kf.c_z @ z)
        obs.predict(nu)
        z = kf.a_d @ z + kf.b_d[:, 0] * nu
    obs.correct(kf.c_z @ z)
    assert np.linalg.norm(obs.estimate - z) < 1e-6 * max(1.0, np.linalg.norm(z)) + 1e-9
    with pytest.raises(ValueError, match='positive'):
        discrete_kalman(model, robot.sample_period_s, 1.0, (0.0, 1e-3))
