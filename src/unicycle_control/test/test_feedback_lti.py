"""Feedback linearizability, Phi(Omega) and the LTI'ing law (eq 4.86-4.102)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from unicycle_control.feedback_lti import (
    A_Z,
    B_Z,
    LateralLTIModel,
    canonical_transform,
    controllability_rank,
    generic_lti_gains,
)
from unicycle_control.lti_analysis import place_z_gains
from unicycle_model.lateral import lateral_matrices

EIG_4_104 = [-3.01 + 0.088j, -3.01 - 0.088j, -4.125]
SPEEDS = [0.1, 0.5, 1.0, 2.5, 5.0, 10.0]


def linearizability(model: LateralLTIModel) -> dict[str, Any]:
    """Symbolic feedback-linearizability test of eq 4.86-4.89 (sympy).

    ``f(x) = A(Omega) x``, ``g = B``; Lie bracket ``[f, g] = (dg/dx) f - (df/dx) g``.

    :returns: mapping with sympy objects ``'ad_f_g'`` (eq 4.86), ``'ad_f2_g'`` (eq 4.87),
        ``'controllability'`` (eq 4.88, 3x3), ``'det'`` (its determinant, a polynomial in
        Omega), ``'bracket_g_adfg'`` (eq 4.89), ``'involutive'`` (bool), and
        ``'rank'``: a function ``Omega -> rank`` of the numeric matrix.
    """
    import sympy as sp

    w = sp.Symbol('Omega', real=True)
    x = sp.Matrix(sp.symbols('phidot phi psidot', real=True))
    a1, c2, c3, a4, b = (sp.Float(v) for v in (model.a1, model.c2, model.c3, model.a4,
                                               model.b))
    a = sp.Matrix([[0, a1, c2 * w], [1, 0, 0], [c3 * w, 0, a4]])
    f = a * x
    g = sp.Matrix([0, 0, b])

    def bracket(v1: Any, v2: Any) -> Any:
        return v2.jacobian(x) * v1 - v1.jacobian(x) * v2

    ad1 = sp.expand(bracket(f, g))
    ad2 = sp.expand(bracket(f, ad1))
    ctrb = sp.Matrix.hstack(g, ad1, ad2)
    det = sp.factor(sp.expand(ctrb.det()))
    br = sp.expand(bracket(g, ad1))
    dist = sp.Matrix.hstack(g, ad1)
    involutive = sp.Matrix.hstack(dist, br).rank() == dist.rank()
    num = sp.lambdify(w, ctrb, 'numpy')

    def rank(omega: float) -> int:
        return int(np.linalg.matrix_rank(np.asarray(num(float(omega)), dtype=float),
                                         tol=1e-9))

    return {'ad_f_g': ad1, 'ad_f2_g': ad2, 'controllability': ctrb, 'det': det,
            'bracket_g_adfg': br, 'involutive': bool(involutive), 'rank': rank,
            'symbol': w}


@pytest.fixture(scope='module')
def model(robot):
    return LateralLTIModel.from_robot(robot)


@pytest.fixture(scope='module')
def kz():
    return place_z_gains(EIG_4_104)


def test_model_is_eq_4_100(robot, model):
    """Built from the physical parameters, the coefficients are eq 4.100's to its rounding."""
    a = model.a_matrix(1.0)
    np.testing.assert_allclose([a[0, 1], a[0, 2], a[2, 0], a[2, 2], model.b],
                               [8.9085, 0.22674, -0.4705, -0.12908, 131.72], rtol=2e-4)
    a_ref, b_ref = lateral_matrices(robot, 2.5)
    np.testing.assert_allclose(model.a_matrix(2.5), a_ref)
    np.testing.assert_allclose(model.b_matrix(), b_ref)


def test_linearizability_eq_4_86_to_4_89(model):
    res = linearizability(model)
    w = res['symbol']
    ad1 = res['ad_f_g']
    # eq 4.86: ad_f g = [-k2 Omega n_t/(m11 m22), 0, f n_t/m22^2] = -A B
    np.testing.assert_allclose([float(ad1[0].subs(w, 2.0)), float(ad1[1]), float(ad1[2])],
                               (-model.a_matrix(2.0) @ model.b_matrix())[:, 0], rtol=1e-12)
    # eq 4.88: full rank iff Omega != 0 (det ~ Omega^2)
    assert res['rank'](0.0) == 1
    for omega in (0.05, 0.5, 5.0):
        assert res['rank'](omega) == 3 == controllability_rank(model, omega)
    assert controllability_rank(model, 0.0) == 1
    assert res['det'].free_symbols == {w}
    # eq 4.89: [g, ad_f g] = 0 -> involutive
    assert all(v == 0 for v in res['bracket_g_adfg'])
    assert res['involutive']


@pytest.mark.parametrize('omega', SPEEDS)
def test_phi_maps_to_controllable_canonical_form(model, omega):
    phi = model.phi(omega)
    np.testing.assert_allclose(phi @ model.phi_inv(omega), np.eye(3), atol=1e-12)
    a_z = phi @ model.a_matrix(omega) @ model.phi_inv(omega)
    b_z = phi @ model.b_matrix()
    np.testing.assert_allclose(a_z[:2], A_Z[:2], atol=1e-12)      # chain z1' = z2, z2' = z3
    np.testing.assert_allclose(b_z[:2, 0], 0.0, atol=1e-12)
    assert b_z[2, 0] == pytest.approx(1.0 / model.beta(omega))      # eq 4.96
    np.testing.assert_allclose(a_z[2], model.drift_row(omega) @ model.phi_inv(omega))
    # the generic transform with lambda = phi (eq 4.92) is the same Phi
    np.testing.assert_allclose(canonical_transform(model.a_matrix(omega), model.b_matrix(),
                                                   np.array([0.0, 1.0, 0.0])), phi)


@pytest.mark.parametrize('omega', SPEEDS)
@pytest.mark.parametrize('omega_rate', [-20.0, -1.0, 0.0, 3.0, 30.0])
def test_correct_law_gives_lti_z_dynamics(model, kz, omega, omega_rate):
    """zdot = (Phi A + Phi' Omegadot - Phi B G) Phi^-1 z = (A_z - B_z K_z) z for every Omega
    and Omegadot: the closed loop is LTI (eq 4.99-4.102)."""
    g = model.system_gains(kz, omega, omega_rate)
    phi = model.phi(omega)
    a_cl_z = ((phi @ (model.a_matrix(omega) - model.b_matrix() @ g[None, :])
               + model.dphi_domega() * omega_rate) @ model.phi_inv(omega))
    np.testing.assert_allclose(a_cl_z, A_Z - B_Z @ kz[None, :], atol=1e-9)
    # the frozen closed loop has the designed eigenvalues
    if omega_rate == 0.0:
        eig = np.sort_complex(np.linalg.eigvals(model.a_matrix(omega)
                                                - model.b_matrix() @ g[None, :]))
        np.testing.assert_allclose(eig, np.sort_complex(np.array(EIG_4_104)), atol=1e-8)
    # generic construction agrees with the closed form
    np.testing.assert_allclose(
        generic_lti_gains(model.a_matrix, lambda p: model.b_matrix(), np.array([0, 1.0, 0]),
                          kz, omega, omega_rate), g, rtol=1e-6, atol=1e-9)


def test_rate_term_is_eq_4_102c(model, kz):
    """The Omegadot term adds (m22/n_t) Omegadot/Omega to the yaw-rate gain (eq 4.102c)."""
    c = model.coefficients
    g1 = model.system_gains(kz, 2.0, 3.0)
    g0 = model.system_gains(kz, 2.0, 3.0, rate_term=False)
    assert g1[2] - g0[2] == pytest.approx(c.m22 / c.n_t * 3.0 / 2.0)
    np.testing.assert_allclose(g1[:2], g0[:2])
    # eq 4.102a-b closed forms
    k0, k1, k2 = kz
    w = 2.0
    assert g0[0] == pytest.approx(-(c.m22 / c.n_t) * (-c.k1g / (c.k2 * w) + c.i2w * w / c.m22
                                                      - c.m11 / (c.k2 * w) * k1))
    assert g0[1] == pytest.approx(-(c.m22 * c.m11 / (c.n_t * c.k2 * w)) * (-k0 - k2 * c.k1g
                                                                           / c.m11))
    assert g0[2] == pytest.approx(-(c.m22 / c.n_t) * (c.f / c.m22 - k2))


def test_without_rate_term_char_poly_eq_4_116(model, kz):
    r = 1.7        # Omegadot/Omega
    omega = 2.0
    g = model.system_gains(kz, omega, r * omega, rate_term=False)
    a_cl_z = ((model.phi(omega) @ (model.a_matrix(omega) - model.b_matrix() @ g[None, :])
               + model.dphi_domega() * r * omega) @ model.phi_inv(omega))
    k0, k1, k2 = kz
    np.testing.assert_allclose(np.poly(a_cl_z), [1, k2 - r, k1, k0 + model.a1 * r], atol=1e-9)


@pytest.mark.parametrize('omega', [0.3, 2.5, 7.0])
def test_z_gains_inverts_system_gains(model, kz, omega):
    np.testing.assert_allclose(model.z_gains(model.system_gains(kz, omega), omega), kz)


@pytest.mark.parametrize('bad', [0.0, 1e-4, float('nan'), float('inf')])
def test_singular_phi_refused(model, kz, bad):
    for call in (lambda: model.phi(bad), lambda: model.phi_inv(bad),
                 lambda: model.system_gains(kz, bad)):
        with pytest.raises(ValueError, match='omega'):
            call()
