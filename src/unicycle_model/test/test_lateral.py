"""Lateral model vs the printed numbers of eq 4.100 and the open-loop facts of ch 2."""

from __future__ import annotations

import numpy as np
import pytest

from unicycle_model.lateral import lateral_coefficients, lateral_matrices


def eq_4_100(omega: float) -> tuple[np.ndarray, np.ndarray]:
    """A(Omega), B as printed in eq 4.100."""
    a = np.array([[0.0, 8.9085, 0.22674 * omega],
                  [1.0, 0.0, 0.0],
                  [-0.4705 * omega, 0.0, -0.12908]])
    return a, np.array([[0.0], [0.0], [131.72]])


@pytest.mark.parametrize('omega', [0.5, 2.5, 5.0])
def test_matrices_match_eq_4_100(robot, omega):
    a, b = lateral_matrices(robot, omega)
    a_ref, b_ref = eq_4_100(omega)
    assert a.shape == (3, 3) and b.shape == (3, 1)
    nonzero = a_ref != 0.0
    np.testing.assert_array_equal(a[~nonzero], 0.0)
    np.testing.assert_allclose(a[nonzero], a_ref[nonzero], rtol=5e-3)
    np.testing.assert_allclose(b, b_ref, rtol=5e-3)


def test_coefficients_match_eq_4_100(robot):
    c = lateral_coefficients(robot)
    printed = dict(k1g=429.96, k2=10.944, i2w=0.0893, f=0.0245, m11=48.264, m22=0.1898, n_t=25)
    for name, value in printed.items():
        assert getattr(c, name) == pytest.approx(value, rel=5e-4), name


def test_coefficients_follow_physical_parameters(robot):
    """Doubling the turntable height raises k1g by g*m_t*h_t: computed, not retyped."""
    tt = robot.turntable
    higher = robot.replace(turntable=tt.replace(com_height=tt.com_height + 0.1))
    dk = lateral_coefficients(higher).k1g - lateral_coefficients(robot).k1g
    assert dk == pytest.approx(robot.gravity * tt.mass * 0.1, rel=1e-9)


def test_rotor_input_loss_lowers_b_by_0_85_percent(robot):
    _, b = lateral_matrices(robot, 2.0)
    _, b_exact = lateral_matrices(robot, 2.0, rotor_input_loss=True)
    assert b_exact[2, 0] / b[2, 0] == pytest.approx(1.0 - 0.0085, abs=5e-4)


def test_open_loop_roll_pair_at_zero_speed(robot):
    a, _ = lateral_matrices(robot, 0.0)
    eig = np.sort(np.linalg.eigvals(a).real)
    np.testing.assert_allclose(eig, [-2.985, -0.129, 2.985], atol=2e-3)


def test_roll_poles_become_oscillatory_between_5_and_10(robot):
    """docs/thesis.md, ch 2 / fig 2.3: the roll pair turns complex between 5 and 10 rad/s."""
    def complex_pair(omega):
        return np.any(np.abs(np.linalg.eigvals(lateral_matrices(robot, omega)[0]).imag) > 1e-6)
    assert not complex_pair(5.0)
    assert complex_pair(10.0)


def test_controllable_only_when_rolling(robot):
    for omega, rank in ((0.0, 1), (0.5, 3), (5.0, 3)):   # Omega = 0: only yaw (eq 4.88)
        a, b = lateral_matrices(robot, omega)
        ctrb = np.hstack([b, a @ b, a @ a @ b])
        assert np.linalg.matrix_rank(ctrb, tol=1e-9) == rank
