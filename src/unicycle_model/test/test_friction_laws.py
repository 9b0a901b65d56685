"""The shared yaw friction laws (eq 2.14, 3.1-3.7, 3.107-3.109, 3.124, fig 3.6)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from unicycle_model.friction_laws import (
    BASELINE_C,
    BASELINE_OMEGA,
    NOMINAL_COEFFICIENT,
    STALL_AGAINST_AT_10,
    STALL_COMMAND,
    STALL_WITH_AT_10,
    baseline_command,
    capped_inverse_speed_level,
    coulomb,
    coulomb_regressor,
    footprint_time,
    high_spot_factor,
    inverse_speed_level,
    lumped_sliding_level,
    nominal_friction,
    papadopoulos,
    papadopoulos_regressor,
    plateau,
    sgn,
    sideslip_estimate,
    sideslip_samples,
    stall_level,
)

N_T = 25.0                       # yaw gear ratio (eq 4.100)
SPEEDS = [0.5, 1.0, 2.1, 3.3, 4.0, 5.7]
RATES = [1e-6, 0.01, 0.3, 2.0]


# ------------------------------------------------------------------------ signum, Coulomb
def test_sgn_is_zero_at_zero_and_odd():
    assert sgn(0.0) == 0.0 and sgn(-0.0) == 0.0
    for x in (1e-300, 0.5, 7.0, math.inf):
        assert sgn(x) == 1.0 and sgn(-x) == -1.0
    assert math.isnan(sgn(math.nan))


@pytest.mark.parametrize('c', [0.0, 0.35, 1.25, 5.3])
def test_coulomb_model_has_the_sign_of_the_motion_and_is_odd_eq_3_107(c):
    for v in RATES:
        assert coulomb(c, v) == c                       # F = c sgn(psidot), opposes motion
        assert coulomb(c, -v) == -coulomb(c, v)
    assert coulomb(c, 0.0) == 0.0                       # at rest: no sliding friction


def test_coulomb_estimate_of_either_sign_is_allowed_before_bounding_fig_3_13():
    # eq 3.112 lets c-hat drift negative (fig 3.13); the law must not hide it
    assert coulomb(-0.5, 0.2) == -0.5


def test_coulomb_regressor_is_the_derivative_in_c_eq_3_55():
    for v in RATES + [-r for r in RATES] + [0.0]:
        c, dc = 1.3, 1e-3
        assert (coulomb(c + dc, v) - coulomb(c, v)) / dc == pytest.approx(coulomb_regressor(v))


# ---------------------------------------------------------------------- baseline eq 2.14
def test_eq_2_14_constants_are_the_thesis_numbers():
    assert (BASELINE_C, BASELINE_OMEGA) == (1.25, 4.0)   # N*m, rad/s, tile, 55 psi


def test_baseline_adds_c_over_n_t_at_the_motor_shaft_eq_2_14():
    for g in (0.01, 0.2, -0.3):
        gamma, estimate = baseline_command(g, BASELINE_C, N_T)
        assert estimate == math.copysign(1.25, g)        # yaw axis
        assert gamma == pytest.approx(g + math.copysign(0.05, g))   # shaft: C/n_t = 0.05
        assert (gamma - g) * N_T == pytest.approx(estimate)         # shaft * n_t = yaw axis


def test_baseline_is_odd_and_leaves_zero_at_zero():
    assert baseline_command(0.0, BASELINE_C, N_T) == (0.0, 0.0)
    for g in (0.01, 0.4):
        plus, minus = baseline_command(g, 1.25, N_T), baseline_command(-g, 1.25, N_T)
        assert minus == (-plus[0], -plus[1])


# ------------------------------------------------------------------ inverse speed, eq 3.124
def test_nominal_friction_is_5_5_over_omega_eq_3_124():
    assert NOMINAL_COEFFICIENT == 5.5
    for w in SPEEDS:
        assert nominal_friction(w) == pytest.approx(5.5 / w)
        assert nominal_friction(w) * w == pytest.approx(5.5)         # N*m * rad/s
        assert nominal_friction(-w) == nominal_friction(w)           # a level: even in Omega
    assert nominal_friction(5.5) == 1.0


def test_nominal_friction_has_no_value_at_rest():
    with pytest.raises(ValueError, match=r'wheel_speed = 0.0.*Omega != 0'):
        nominal_friction(0.0)
    with pytest.raises(ValueError, match='eq 3.124'):
        inverse_speed_level(4.3, -0.0)


def test_eq_3_124_nominal_agrees_with_the_eq_2_14_c_at_4_rad_s():
    # two measurements of one friction on tile at 55 psi: the tuned C (eq 2.14) and the MRAC
    # curve fit (eq 3.124) differ by 10 % at the tuning speed
    assert BASELINE_C <= nominal_friction(BASELINE_OMEGA) <= 1.15 * BASELINE_C


def test_robot_yaml_lumped_friction_follows_eq_3_124(robot):
    k, ct = robot.tire.coulomb_coefficient, robot.turntable_friction.coulomb
    assert lumped_sliding_level(k, ct, 4.0) == pytest.approx(k / 4.0 + ct)
    for w in np.linspace(1.0, 5.7, 48):
        assert lumped_sliding_level(k, ct, w) == pytest.approx(nominal_friction(w), rel=0.16)
    # and brackets the baseline C at its tuning point (eq 2.14)
    assert BASELINE_C <= lumped_sliding_level(k, ct, BASELINE_OMEGA) <= 1.15 * BASELINE_C


def test_capped_level_is_k_over_omega_above_the_knee_and_the_cap_below():
    k, cmax = 4.3, 5.3
    knee = k / cmax
    assert capped_inverse_speed_level(k, cmax, 4.0) == pytest.approx(k / 4.0)
    assert capped_inverse_speed_level(k, cmax, 0.0) == cmax                  # finite at rest
    assert capped_inverse_speed_level(k, cmax, knee / 2) == cmax
    assert capped_inverse_speed_level(k, cmax, 4.0, scale=1.6) == pytest.approx(1.6 * k / 4.0)
    assert capped_inverse_speed_level(k, cmax, 0.0, scale=0.9) == pytest.approx(0.9 * cmax)


def test_capped_level_is_continuous_even_and_non_increasing_in_speed():
    k, cmax = 4.3, 5.3
    knee = k / cmax
    below = capped_inverse_speed_level(k, cmax, knee * (1 - 1e-9))
    above = capped_inverse_speed_level(k, cmax, knee * (1 + 1e-9))
    assert above == pytest.approx(below, rel=1e-8)
    speeds = np.linspace(0.0, 8.0, 801)
    levels = [capped_inverse_speed_level(k, cmax, w) for w in speeds]
    assert all(b <= a for a, b in itertools.pairwise(levels))
    assert [capped_inverse_speed_level(k, cmax, -w) for w in speeds] == levels


# ------------------------------------------------------------------ Papadopoulos eq 3.1-3.7
def test_footprint_time_and_sideslip_samples_eq_3_3_and_3_6():
    t1 = footprint_time(0.04, 1.0, 0.25)
    assert t1 == pytest.approx(0.16)                                     # m / (rad/s * m) = s
    dt = 1.0 / 18.2
    assert sideslip_samples(t1, dt) == 2                                 # floor(2.9)
    assert sideslip_samples(footprint_time(0.04, 5.7, 0.25), dt) == 1   # at least one sample
    assert footprint_time(0.04, 2.0, 0.25) == pytest.approx(t1 / 2)      # inverse in speed
    assert sideslip_estimate(0.30, 0.25) == pytest.approx(0.05)          # eq 3.4


def test_papadopoulos_is_linear_and_odd_in_the_motion_eq_3_7():
    k1, k2 = 133.0, 21.5
    for w in SPEEDS:
        for a, r in ((0.001, 0.02), (-0.003, 0.1), (0.0, -0.05)):
            f = papadopoulos(k1, k2, a, r, w)
            assert f == pytest.approx(k1 * a + k2 * r / w)
            assert papadopoulos(k1, k2, -a, -r, w) == -f
            ra, rr = papadopoulos_regressor(a, r, w)
            assert k1 * ra + k2 * rr == pytest.approx(f)
    # the scrubbing damping K2/Omega falls with speed (ch 3, fig 3.5)
    assert papadopoulos(k1, k2, 0.0, 0.1, 1.0) > papadopoulos(k1, k2, 0.0, 0.1, 5.0) > 0.0


def test_plateau_clips_symmetrically_and_is_the_identity_inside_eq_3_1():
    assert plateau(0.3, 1.0) == 0.3 and plateau(-0.3, 1.0) == -0.3
    assert plateau(2.0, 1.0) == 1.0 and plateau(-2.0, 1.0) == -1.0
    xs = np.linspace(-3.0, 3.0, 601)
    ys = np.array([plateau(x, 1.2) for x in xs])
    assert np.all(np.abs(np.diff(ys)) <= np.diff(xs) + 1e-12)           # continuous (1-Lipschitz)
    assert np.array_equal([plateau(-x, 1.2) for x in xs], -ys)           # odd


def test_papadopoulos_beyond_its_linear_range_is_the_coulomb_model_eq_3_109():
    # eq 3.1: outside the linear range the friction is Coulomb, so the clipped Papadopoulos
    # model and c sgn(psidot) (eq 3.107) agree there; inside it plays the role of c sgn
    k1, k2, w = 133.0, 21.5, 3.3
    c = capped_inverse_speed_level(4.3, 5.3, w)
    for r in (0.5, -0.5, 2.0):
        f = papadopoulos(k1, k2, 0.0, r, w)
        assert plateau(f, c) == coulomb(c, r)


# ----------------------------------------------------------------- turntable fig 3.6-3.7
def test_stall_levels_reproduce_fig_3_6():
    d = 2.5
    assert stall_level(d, 0.0, True) == stall_level(d, 0.0, False) == d   # +-2.5 N*m dead band
    assert STALL_COMMAND == 10.0
    assert STALL_COMMAND - stall_level(d, 1.0, True) == pytest.approx(8.75)   # with the command
    assert STALL_COMMAND + stall_level(d, 1.0, False) == pytest.approx(13.0)  # against it
    assert (STALL_WITH_AT_10, STALL_AGAINST_AT_10) == (1.25, 3.0)
    assert stall_level(d, 100.0, True) == 0.0                                # clipped at zero


def test_high_spot_factor_is_one_at_the_spot_and_periodic():
    spot, depth, width = 1.0, 0.6, 0.5
    assert high_spot_factor(spot, spot, depth, width) == 1.0
    assert high_spot_factor(spot + math.pi, spot, depth, width) == pytest.approx(0.4, abs=1e-8)
    assert high_spot_factor(spot + 2 * math.pi, spot, depth, width) == pytest.approx(1.0)
    assert high_spot_factor(spot - 0.3, spot, depth, width) == pytest.approx(
        high_spot_factor(spot + 0.3, spot, depth, width))
    assert high_spot_factor(3.0, spot, 0.0, width) == 1.0                     # depth 0: none
