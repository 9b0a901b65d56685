"""MRAC laws (eq 3.37-3.124): update laws, each of the five fixes, bad input, bumpless start."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
from unicycle_friction.reference import LateralReferenceModel, TurntableReferenceModel
from unicycle_friction.turntable import TurntableModel
from unicycle_friction.yaw_model import YawModel
from unicycle_model.config import load_paramset, load_robot_params
from unicycle_model.friction_laws import sgn
from unicycle_model.lateral import lateral_matrices
from unicycle_model.paramset import ParameterError
from unicycle_model.signals import Measurement

CONFIG = Path(__file__).resolve().parents[3] / 'config'
# start from the pre-chapter-3 configuration (baseline, no turntable layer);
# config/friction.yaml's default is the chapter-3 MRAC (docs/results/chapter3.md)
BASE = load_paramset([CONFIG / 'friction.yaml'], '/unicycle/friction_compensator',
                     CompensatorParams, 'friction').replace(method='baseline',
                                                           turntable_model=False)
ROBOT = load_robot_params([CONFIG / 'robot.yaml'])
MODEL = YawModel.from_robot(ROBOT)
N_T, LIMIT = 25.0, 0.6
OMEGA = 3.3


def params(method='mrac_yaw', turntable_model=False, **mrac) -> CompensatorParams:
    return BASE.replace(method=method, turntable_model=turntable_model,
                        mrac=BASE.mrac.replace(**mrac))


def comp(method='mrac_yaw', turntable_model=False, **mrac) -> FrictionCompensator:
    return FrictionCompensator(params(method, turntable_model, **mrac), N_T, LIMIT, ROBOT)


def meas(yaw_rate, omega=OMEGA, roll_rate=0.0, roll=0.0, turntable_speed=0.0):
    return Measurement(roll_rate, 0.0, yaw_rate, roll, 0.0, omega, turntable_speed)


PLAIN = dict(dither=False, nominal=False)   # the original law, eq 3.40 + 3.112


def run_yaw_plant(c, c_true, steps=2000, omega=OMEGA, excitation=0.1, friction=None):
    """Euler yaw plant (eq 3.10) with Coulomb friction c_true sgn(psidot), driven by the
    compensator's command; Gamma_gs a 0.5 Hz sine [N*m shaft]."""
    r, est, outs = 0.05, [], []
    for k in range(steps):
        gs = excitation * math.sin(2 * math.pi * 0.5 * k * MODEL.period)
        out = c.step(meas(r, omega), gs)
        f = c_true * sgn(r) if friction is None else friction(r)
        r = MODEL.predict(r, 0.0, omega, out.gamma, friction=f)
        est.append(out.estimates[0])
        outs.append(out)
    return np.array(est), outs


# ------------------------------------------------------------------ update laws
@pytest.mark.parametrize('method', ['mrac_yaw', 'mrac_lateral'])
@pytest.mark.parametrize('c_true', [0.8, 1.5, 2.6])
def test_coulomb_estimate_converges_to_the_true_level(method, c_true):
    est, _ = run_yaw_plant(comp(method, **PLAIN), c_true)
    assert est[0] == pytest.approx(5.5 / OMEGA)            # starts from xi_nom (eq 3.124)
    assert np.mean(est[-300:]) == pytest.approx(c_true, rel=0.1)


def test_nominal_plus_deviation_converges_too():
    est, _ = run_yaw_plant(comp(dither=False, nominal=True), 1.2)
    assert np.mean(est[-300:]) == pytest.approx(1.2, rel=0.1)


def test_update_sign_over_and_under_compensation():
    # plant slower than the model in the direction of motion (e < 0, psidot > 0): more c
    c = comp(**PLAIN)
    c.step(meas(0.2), 0.0)
    c0 = c.estimates()[0]
    model_next = MODEL.predict(0.2, 0.0, OMEGA, 0.0)
    out = c.step(meas(model_next - 0.05), 0.0)
    assert out.tracking_error == pytest.approx(-0.05)
    assert out.estimates[0] > c0
    c2 = comp(**PLAIN)
    c2.step(meas(0.2), 0.0)
    out = c2.step(meas(model_next + 0.05), 0.0)              # faster than the model: less c
    assert out.estimates[0] < c0


def test_lateral_law_with_p33_one_over_nt_is_the_yaw_law():
    a, b = comp('mrac_yaw', **PLAIN), comp('mrac_lateral', **PLAIN, lateral_p33=1 / N_T)
    ea, oa = run_yaw_plant(a, 1.4, steps=400)
    eb, ob = run_yaw_plant(b, 1.4, steps=400)
    np.testing.assert_allclose(ea, eb, rtol=1e-9, atol=1e-12)
    # a larger P33 adapts faster (eq 3.68: the gain is Gamma_11 B3 P33)
    ec, _ = run_yaw_plant(comp('mrac_lateral', **PLAIN, lateral_p33=4 / N_T), 2.6, steps=60)
    ed, _ = run_yaw_plant(comp('mrac_lateral', **PLAIN, lateral_p33=1 / N_T), 2.6, steps=60)
    assert abs(ec[-1] - 2.6) < abs(ed[-1] - 2.6)


def test_lateral_reference_is_euler_on_the_lateral_matrices():
    ref = LateralReferenceModel(ROBOT, MODEL.period, reset_every=1)
    x = (0.1, 0.02, -0.3)
    nxt = ref.step(x, 4.0, 0.05)
    a, b = lateral_matrices(ROBOT, 4.0)
    expected = np.array(x) + (a @ np.array(x) + b[:, 0] * 0.05) * MODEL.period
    np.testing.assert_allclose(nxt, expected, rtol=1e-12)


# ------------------------------------------------------------------ fix 1: error reset
def test_error_reset_makes_the_reference_follow_the_measurement():
    c = comp(reset_every=1)
    rates = [0.1, -0.4, 0.3, 0.0, 0.25]
    gs = [0.01, -0.02, 0.03, 0.0, 0.01]
    prev = None
    for r, g in zip(rates, gs):
        out = c.step(meas(r), g)
        if prev is not None:
            assert out.reference_yaw_rate == pytest.approx(MODEL.predict(prev[0], 0.0, OMEGA,
                                                                         prev[1]))
        prev = (r, g)


def test_without_reset_a_gyro_bias_drift_accumulates_in_the_error():
    # the plant is exactly the model (no friction, no compensation effect: c_true = the
    # estimate is irrelevant with gain 0); the gyro reads yaw rate + a drifting bias
    errs = {}
    for z in (0, 1):
        c = comp(reset_every=z, gain=0.0, dither=False)
        r, e = 0.0, 0.0
        for k in range(300):
            bias = 2e-4 * k
            out = c.step(meas(r + bias), 0.0)
            e = out.tracking_error
            r = MODEL.predict(r, 0.0, OMEGA, out.gamma, friction=out.friction_estimate)
        errs[z] = abs(e)
    assert errs[1] < 1e-3
    assert errs[0] > 20 * errs[1]


# ------------------------------------------------------------------ fix 2: bounding
def test_with_bounding_the_estimate_never_goes_negative_and_is_reported_pinned():
    # a plant whose "friction" assists the motion drives c_hat down (fig 3.13's drift)
    assist = lambda r: -1.0 * sgn(r)  # noqa: E731
    est, outs = run_yaw_plant(comp(**PLAIN, bound=True), 0.0, steps=600, friction=assist)
    assert est.min() >= 0.0
    assert any('pinned' in o.status for o in outs)
    est_free, _ = run_yaw_plant(comp(**PLAIN, bound=False), 0.0, steps=600, friction=assist)
    assert est_free.min() < -0.3                             # unbounded: it goes negative


# ------------------------------------------------------------------ fix 3: structure
def test_papadopoulos_estimates_stay_non_negative_and_cancel_scrubbing():
    k2_true = 2.0      # F = K2 psidot/Omega (eq 3.7, no sideslip at this footprint)
    fr = lambda r: k2_true * r / OMEGA  # noqa: E731
    c = comp(structure='papadopoulos', nominal=False, dither=False, gain_k1=0.0,
             gain_k2=5.0, initial_k2=0.5)
    _, outs = run_yaw_plant(c, 0.0, steps=2000, friction=fr)
    k1, k2 = outs[-1].estimates
    assert min(min(o.estimates) for o in outs) >= 0.0
    assert k2 == pytest.approx(k2_true, rel=0.15)
    assert c.estimate_names == ['K1_hat [N*m/rad]', 'K2_hat [N*m]']


def test_nominal_model_with_papadopoulos_is_refused():
    with pytest.raises(ParameterError, match='nominal = true needs mrac.structure'):
        params(structure='papadopoulos', nominal=True)


# ------------------------------------------------------------------ fix 4: dither
@pytest.mark.parametrize('a, beta', [(1.5, 0.2), (0.0, 0.5), (2.1, 1.0)])
def test_dither_outside_the_stability_bound_is_refused_naming_it(a, beta):
    with pytest.raises(ParameterError, match=r'1 - beta <= a <= 1 \+ beta \(eq 3.116\)'):
        params(dither=True, dither_a=a, dither_beta=beta)


def test_dither_bound_only_applies_with_dither_on():
    assert params(dither=False, dither_a=3.0, dither_beta=0.1).mrac.dither_a == 3.0


def test_dither_command_is_eq_3_114():
    c = comp(dither=True, dither_a=0.5, dither_beta=1.0, gain=0.0)
    c.step(meas(0.1), 0.0)
    out = c.step(meas(0.3), 0.02)
    c_hat = out.estimates[0]
    expected = 0.02 + c_hat / N_T * (0.5 * sgn(0.3) - 1.0 * sgn(out.tracking_error))
    assert out.gamma == pytest.approx(expected)


# ------------------------------------------------------------------ fix 5: nominal model
def test_nominal_model_follows_a_fast_wheel_speed_change_at_once():
    c = comp(nominal=True, gain=0.0, dither=False)
    c.step(meas(0.1, omega=1.0), 0.0)
    assert c.estimates()[0] == pytest.approx(5.5)
    out = c.step(meas(0.1, omega=5.5), 0.0)                  # one sample later
    assert out.estimates[0] == pytest.approx(1.0)            # xi_nom = 5.5/Omega
    c2 = comp(nominal=False, gain=0.0, dither=False)
    c2.step(meas(0.1, omega=1.0), 0.0)
    assert c2.step(meas(0.1, omega=5.5), 0.0).estimates[0] == pytest.approx(5.5)  # stays


def test_nominal_floor_at_low_wheel_speed():
    c = comp(nominal=True, gain=0.0)
    assert c.step(meas(0.0, omega=0.0), 0.0).estimates[0] == pytest.approx(5.5 / 1.0)


# ------------------------------------------------------------------ bumpless transfer
def test_a_new_law_starts_from_the_nominal_model_never_from_zero():
    c = FrictionCompensator(BASE, N_T, LIMIT, ROBOT)          # baseline
    c.step(meas(0.1), 0.01)
    c.set_params(params('mrac_turntable', nominal=False))
    out = c.step(meas(0.1), 0.01)
    assert out.estimates[0] == pytest.approx(5.5 / OMEGA)
    assert out.estimates[2] == pytest.approx(ROBOT.turntable_friction.coulomb)


def test_live_nominal_toggle_keeps_c_hat_continuous():
    c = comp(nominal=True, dither=False)
    est, _ = run_yaw_plant(c, 1.0, steps=200)
    before = c.estimates()[0]
    c.set_params(params(nominal=False, dither=False))
    assert c.estimates()[0] == pytest.approx(before)
    out = c.step(meas(0.0), 0.0)
    assert out.estimates[0] == pytest.approx(before, abs=0.05)


def test_live_gain_change_keeps_the_adapted_state():
    c = comp(**PLAIN)
    run_yaw_plant(c, 1.0, steps=400)
    law, before = c.law, c.estimates()
    c.set_params(params(**PLAIN, gain=2.0))
    assert c.law is law and c.estimates() == before


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize('field', ['yaw_rate', 'wheel_speed', 'roll_rate', 'turntable_speed'])
@pytest.mark.parametrize('bad', [math.nan, math.inf])
def test_non_finite_measurement_is_refused_and_estimates_frozen(field, bad):
    c = comp('mrac_turntable', turntable_model=True)
    run_yaw_plant(c, 1.0, steps=50)
    before, last = c.estimates(), c.step(meas(0.1), 0.01).gamma
    frozen = c.estimates()
    kwargs = dict(yaw_rate=0.1, omega=OMEGA, roll_rate=0.0, turntable_speed=0.0)
    kwargs['omega' if field == 'wheel_speed' else field] = bad
    out = c.step(meas(**kwargs), 0.01)
    assert out.refused and 'non-finite measurement' in out.refused and field in out.refused
    assert out.gamma == last and c.estimates() == frozen
    assert all(math.isfinite(v) for v in c.estimates())
    nxt = c.step(meas(0.1), 0.01)                            # recovers, no update from
    assert math.isnan(nxt.tracking_error)                     # a two-sample error
    assert before and math.isfinite(nxt.gamma)


def test_diverging_estimate_is_clamped_and_reported():
    c = comp(**PLAIN, max_estimate=1.0)
    est, outs = run_yaw_plant(c, 3.0, steps=400)
    assert est.max() <= 1.0
    assert any('diverging' in o.status for o in outs)


# ------------------------------------------------------------------ observability
def test_fixes_are_reported():
    c = comp('mrac_yaw', turntable_model=True, reset_every=1, bound=True, dither=True,
             dither_a=0.0, dither_beta=1.0, nominal=True)
    assert c.fixes == ('error_reset(z=1)', 'bound', 'coulomb', 'dither(a=0,beta=1)',
                       'nominal(5.5/Omega)', 'turntable_model')
    assert comp(reset_every=0, bound=False, dither=False, nominal=False).fixes == ('coulomb',)
    assert 'turntable_model(adaptive c_t)' in comp('mrac_turntable', turntable_model=True).fixes


def test_every_output_carries_estimates_reference_and_error():
    c = comp()
    c.step(meas(0.1), 0.0)
    out = c.step(meas(0.12), 0.01)
    assert len(out.estimates) == len(c.estimate_names) == 2
    assert math.isfinite(out.reference_yaw_rate) and math.isfinite(out.tracking_error)
    assert out.tracking_error == pytest.approx(0.12 - out.reference_yaw_rate)
    assert out.friction_estimate == pytest.approx(N_T * (out.gamma - 0.01))


# ------------------------------------------------------------------ turntable
def test_turntable_layer_breaks_the_dead_band_and_cancels_sliding():
    tt = TurntableModel.from_robot(ROBOT, 0.05)
    d, ct, b = (ROBOT.turntable_friction.deadband, ROBOT.turntable_friction.coulomb,
                ROBOT.drive.turntable_joint_damping)
    assert tt.torque(0.01, 0.0) == d and tt.torque(-0.01, 0.02) == -d
    assert tt.torque(0.0, 0.0) == 0.0
    assert tt.torque(0.1, -3.0) == pytest.approx(ct + b * 3.0)   # turntable spins -: +
    assert tt.torque(0.1, 3.0) == pytest.approx(-(ct + b * 3.0))


def test_turntable_layer_under_baseline_adds_the_dead_band():
    on = FrictionCompensator(BASE.replace(turntable_model=True), N_T, LIMIT, ROBOT)
    off = FrictionCompensator(BASE, N_T, LIMIT, ROBOT)
    a, b = on.step(meas(0.0), 0.02), off.step(meas(0.0), 0.02)
    assert a.gamma - b.gamma == pytest.approx(ROBOT.turntable_friction.deadband / N_T)
    assert on.fixes == ('turntable_model',) and off.fixes == ()


def test_turntable_sliding_level_adapts_toward_the_true_one():
    """2-DOF plant of eq 3.72 (frame + turntable) with true drive-train sliding c_t and
    a tire friction the (frozen) tire estimate cancels exactly: c_t_hat (eq 3.87) moves
    from its start to the true level."""
    ref = TurntableReferenceModel(ROBOT, MODEL.period)
    i_f, i_t = ref.frame_inertia, ref.turntable_inertia
    ct_true, cf, b = 1.2, 5.5 / OMEGA, ROBOT.drive.turntable_joint_damping
    c = comp('mrac_turntable', turntable_model=False, dither=False, nominal=False, gain=0.0,
             turntable_gain=3.0)
    r, eta, hist = 0.0, -2.0, []
    for k in range(3000):
        gs = 0.15 * math.sin(2 * math.pi * 0.4 * k * MODEL.period)
        out = c.step(meas(r, turntable_speed=eta), gs)
        ft = ct_true * sgn(eta) + b * eta  # on the turntable: -ft; on the frame: +ft
        psidd = (N_T * out.gamma + ft - 0.0245 * r - cf * sgn(r)) / i_f
        etadd = (-N_T * out.gamma - ft) / i_t - psidd
        r, eta = r + psidd * MODEL.period, eta + etadd * MODEL.period
        hist.append(out.estimates[2])
    assert hist[0] == pytest.approx(ROBOT.turntable_friction.coulomb)
    assert np.mean(hist[-500:]) == pytest.approx(ct_true, rel=0.2)


def test_live_stick_speed_change_reaches_the_turntable_law():
    c = comp('mrac_turntable', turntable_model=True)
    c.set_params(params('mrac_turntable', turntable_model=True).replace(
        turntable_stick_speed=0.3))
    out = c.step(meas(0.0, turntable_speed=0.2), 0.01)          # now taken as stuck:
    d = ROBOT.turntable_friction.deadband                         # the dead band is broken
    assert out.gamma == pytest.approx(0.01 + d / N_T, abs=1e-9)


# ------------------------------------------------------------- the discrete gain limit
def _sliding_errors(method, gain, steps=12, c_true=1.0):
    """c_hat - c_true per sample on the Euler yaw plant of the law's own model, sliding
    (psidot stays > 0), no noise: the case :func:`coulomb_contraction` describes."""
    c = comp(method, **PLAIN, bound=False, gain=gain, max_estimate=1000.0)
    r, errs = 20.0, []
    for _ in range(steps):
        out = c.step(meas(r), 0.0)
        errs.append(out.estimates[0] - c_true)
        r = MODEL.predict(r, 0.0, OMEGA, out.gamma, friction=c_true)
    return np.array(errs), c.law


@pytest.mark.parametrize('method', ['mrac_yaw', 'mrac_lateral'])
@pytest.mark.parametrize('fraction', [0.3, 0.9, 1.1])
def test_coulomb_error_contracts_by_the_derived_factor_per_sample(method, fraction):
    from unicycle_friction.mrac import coulomb_contraction
    limit = comp(method, **PLAIN).law.gain_limit
    errs, law = _sliding_errors(method, fraction * limit)
    lam = coulomb_contraction(fraction * limit, MODEL.period, MODEL.inertia, MODEL.inertia)
    assert law.gain_limit == pytest.approx(2 * MODEL.inertia ** 2 / MODEL.period ** 2)
    # the first sample has no error; from then on each sample multiplies the error by lambda
    assert errs[2:] / errs[1:-1] == pytest.approx(np.full(len(errs) - 2, lam), rel=1e-9)
    assert (abs(errs[-1]) < abs(errs[1])) == (fraction < 1.0)


def test_gain_limit_is_23_9_at_18_2_hz_and_refuses_bad_arguments():
    from unicycle_friction.mrac import coulomb_gain_limit
    assert MODEL.inertia == pytest.approx(0.1898, abs=5e-5)           # m22, eq 4.100
    assert coulomb_gain_limit(1 / 18.2, 0.1898, 0.1898) == pytest.approx(23.86, abs=0.01)
    with pytest.raises(ValueError, match='period'):
        coulomb_gain_limit(0.0, 0.1898, 0.1898)


# ------------------------------------------------------------- initial estimate
def test_cold_start_begins_at_initial_c_and_bumpless_is_the_default():
    assert BASE.mrac.start_from_nominal                     # config/friction.yaml
    for nominal in (False, True):
        c = comp(**PLAIN | {'nominal': nominal}, start_from_nominal=False, initial_c=0.0)
        assert c.step(meas(0.2), 0.0).estimates[0] == 0.0
        c = comp(**PLAIN | {'nominal': nominal}, start_from_nominal=False, initial_c=2.9)
        assert c.step(meas(0.2), 0.0).estimates[0] == pytest.approx(2.9)


def test_initial_c_above_max_estimate_is_refused_naming_both():
    with pytest.raises(ParameterError, match='initial_c.*max_estimate'):
        params(**PLAIN, start_from_nominal=False, initial_c=30.0, max_estimate=20.0)


# ------------------------------------------------------------- regressor dead band
def test_dead_band_stops_the_update_on_yaw_rates_inside_it_only():
    c = comp(**PLAIN, regressor_dead_band=0.01)
    c.step(meas(0.005), 0.0)
    start = c.estimates()[0]
    c.step(meas(0.009), 0.0)                       # error != 0, |psidot| in the band
    assert c.estimates()[0] == start
    c.step(meas(0.2), 0.0)                         # outside: it adapts
    assert c.estimates()[0] != start


# ------------------------------------------------------------- full P row (eq 3.59)
def test_full_p_row_weighs_the_roll_errors_and_zero_gives_the_diagonal_law():
    diag = comp('mrac_lateral', **PLAIN, lateral_p33=1 / N_T)
    full = comp('mrac_lateral', **PLAIN, lateral_p33=1 / N_T, lateral_p31=0.3,
                lateral_p32=0.9)
    zero = comp('mrac_lateral', **PLAIN, lateral_p33=1 / N_T, lateral_p31=0.0,
                lateral_p32=0.0)
    for c in (diag, full, zero):
        c.step(meas(0.2, roll_rate=0.0), 0.0)
    # the same yaw-rate error, plus a roll-rate error only the full row sees
    outs = [c.step(meas(0.2, roll_rate=0.05), 0.0) for c in (diag, full, zero)]
    assert outs[0].estimates == outs[2].estimates
    assert outs[1].estimates[0] != outs[0].estimates[0]


def test_yaw_and_turntable_laws_inertias_differ_by_the_reflected_rotor_only():
    """mrac_yaw's model has no turntable state: its I3 is m22, the rotor reflected through
    the free turntable included; mrac_turntable's model keeps the turntable speed, so its
    frame inertia is frame + wheel (one source: lateral_coefficients)."""
    from unicycle_model.lateral import lateral_coefficients
    co = lateral_coefficients(ROBOT)
    tt = TurntableReferenceModel(ROBOT, MODEL.period)
    assert MODEL.inertia == co.m22
    assert tt.frame_inertia == co.frame_inertia
    i_t, j_r = co.turntable_spin_inertia, co.yaw_rotor_reflected
    assert co.m22 - tt.frame_inertia == pytest.approx(i_t * j_r / (i_t + j_r), rel=1e-12)
    assert (co.m22 - tt.frame_inertia) / tt.frame_inertia == pytest.approx(0.049, abs=0.001)
    # and the laws' limits follow, each on its own model: with the drive-train level
    # frozen the turntable law's limit is the Coulomb one on the frame inertia
    from unicycle_friction.mrac import coulomb_gain_limit
    yaw = comp('mrac_yaw', **PLAIN).law
    turn = comp('mrac_turntable', **PLAIN, turntable_gain=0.0).law
    assert yaw.gain_limit == pytest.approx(coulomb_gain_limit(MODEL.period, co.m22, co.m22))
    assert turn.gain_limit == pytest.approx(
        coulomb_gain_limit(MODEL.period, tt.frame_inertia, tt.frame_inertia), rel=1e-6)


@pytest.mark.parametrize('gains', [(10.0, 40.0), (3.0, 60.0)])
def test_turntable_laws_two_estimates_contract_by_the_derived_matrix(gains):
    """mrac_turntable on the two-body Euler plant of eq 3.71 (frame I3f + I3w, turntable
    I3t, both sliding): (c_hat, c_t_hat) follow x_k = M x_{k-1} + u with the M of
    turntable_contraction (u: the drive-train viscous term the model keeps), fitted over
    nine samples to a few percent; stable gains only (above the limit the run leaves within
    a few samples the sliding regime the map describes)."""
    from unicycle_friction.mrac import turntable_contraction
    gain, tgain = gains
    c = comp('mrac_turntable', turntable_model=True, **PLAIN, bound=False, gain=gain,
             turntable_gain=tgain, max_estimate=1000.0)
    law = c.law
    tt = TurntableReferenceModel(ROBOT, MODEL.period)
    i_f, i_t, n_t, dt = tt.frame_inertia, tt.turntable_inertia, MODEL.gear_ratio, MODEL.period
    b, f = ROBOT.drive.turntable_joint_damping, MODEL.viscous
    c_tire, c_tt = 1.0, 0.35
    psidot, eta, xs = 30.0, 30.0, []
    for _ in range(10):
        out = c.step(meas(psidot, turntable_speed=eta), 0.0)
        xs.append(np.array(out.estimates[::2]))                 # c_hat, c_t_hat
        torque = N_T * out.gamma                                # n_t Gamma at the joint
        psidd = (torque + c_tt + b * eta - c_tire - f * psidot) / i_f
        turn_abs = (-torque - c_tt - b * eta) / i_t
        psidot, eta = psidot + psidd * dt, eta + (turn_abs - psidd) * dt
    assert abs(N_T * out.gamma) < N_T * LIMIT                   # never saturated
    x = np.array(xs[1:])                                        # first sample: no update
    # the affine map x_k = M x_{k-1} + u, fitted (u: the viscous offset), against the
    # derived M = I - dT^2 G A
    fitted = np.linalg.lstsq(np.c_[x[:-1], np.ones(len(x) - 1)], x[1:], rcond=None)[0]
    k = dt ** 2 * np.array([[gain / i_f ** 2, -gain / i_f ** 2],
                            [-tgain / (i_t * i_f), tgain / i_t * (1 / i_t + 1 / i_f)]])
    assert pytest.approx(np.eye(2) - k, abs=0.05) == fitted[:2].T
    rho = turntable_contraction(gain, tgain, dt, i_f, i_t)
    assert max(abs(np.linalg.eigvals(np.eye(2) - k))) == pytest.approx(rho, rel=1e-9)
    assert (max(abs(np.linalg.eigvals(fitted[:2].T))) < 1.0) == (rho < 1.0)
    assert law.gain_limit > gain and law.turntable_gain_limit > tgain
    assert n_t == N_T
