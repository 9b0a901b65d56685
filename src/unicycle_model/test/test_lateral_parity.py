"""How the lateral dynamics depend on the sign of the wheel speed Omega.

Worked out from the models, not assumed: the mirror ``S = diag(-1, -1, +1)`` on ``[roll
rate, roll, yaw rate]`` (roll flips, yaw does not) maps the model at Omega onto the model
at -Omega, ``A(-Omega) = S A(Omega) S`` and ``S B = B``.  The entries that flip are the
yaw-rate-to-roll coupling ``k2 Omega/m11`` (centripetal + wheel gyroscopic) and the
roll-rate-to-yaw coupling ``-I2w Omega/m22`` (wheel gyroscopic): odd in Omega; gravity,
yaw friction and the input are even.  The nonlinear three-body model linearized about
rolling forward and backward shows the same parity, with the turntable speed and the
heading on the even side and the longitudinal block even and decoupled.
"""

from __future__ import annotations

import numpy as np
import pytest

from unicycle_model.lateral import lateral_matrices
from unicycle_model.threebody import ThreeBodyModel, ThreeBodyParams, upright_rolling_state

S = np.diag([-1.0, -1.0, 1.0])
ODD = np.zeros((3, 3), dtype=bool)
ODD[0, 2] = ODD[2, 0] = True

# state indices of the 12-vector (unicycle_model.threebody)
PSI, PHI, THETA, ALPHA, BETA, X, Y, U1, U2, U3, U4, U5 = range(12)


@pytest.mark.parametrize('omega', [0.3, 1.0, 2.5, 5.7])
def test_linear_model_is_mirrored_by_reversing_the_wheel(robot, omega):
    a, b = lateral_matrices(robot, omega)
    a_back, b_back = lateral_matrices(robot, -omega)
    np.testing.assert_allclose(a_back, S @ a @ S, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(b_back, b)
    np.testing.assert_array_equal(S @ b, b)                   # the input does not flip
    odd, even = 0.5 * (a - a_back), 0.5 * (a + a_back)
    assert np.all(odd[~ODD] == 0.0) and np.all(even[ODD] == 0.0)
    assert np.all(np.abs(odd[ODD]) > 0.1 * omega)             # k2/m11, I2w/m22 ~ 0.2-0.5
    # the spectrum is the same both ways (similar matrices)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a_back)),
                               np.sort_complex(np.linalg.eigvals(a)), atol=1e-12)


@pytest.fixture(scope='module')
def threebody(robot):
    return ThreeBodyModel(ThreeBodyParams.from_robot(robot))


def _jacobian(model, omega):
    x = upright_rolling_state(omega)
    u = (model.steady_wheel_torque(omega), 0.0, 0.0, 0.0)
    return model.jacobian(x, u)


@pytest.mark.parametrize('omega', [0.5, 2.5, 5.0])
def test_threebody_linearization_has_the_same_parity(threebody, omega):
    a, b = _jacobian(threebody, omega)
    a_back, b_back = _jacobian(threebody, -omega)
    flip = [U2, PHI]                                  # roll rate, roll
    keep = [U1, U5, PSI, U3, U4, THETA]               # yaw rate, turntable speed, heading, long.
    order = flip + keep
    mirror = np.diag([-1.0] * len(flip) + [1.0] * len(keep))
    sub, sub_back = a[np.ix_(order, order)], a_back[np.ix_(order, order)]
    scale = np.max(np.abs(sub))
    np.testing.assert_allclose(sub_back, mirror @ sub @ mirror, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(b_back[order], b[order], rtol=0, atol=1e-9)
    assert np.all(b[flip] == 0.0)                     # no actuator acts on roll directly
    odd = 0.5 * (sub - sub_back)
    nonzero = np.abs(odd) > 1e-9 * scale
    # odd entries: exactly the roll-rate <-> yaw/turntable-rate couplings
    rows, cols = np.nonzero(nonzero)
    pairs = {(order[r], order[c]) for r, c in zip(rows, cols)}
    assert pairs == {(U2, U1), (U1, U2), (U5, U2)}
    # the same numbers as the linear model's odd entries (eq 4.100 layout)
    lat = np.array([[a[U2, U2], a[U2, PHI], a[U2, U1]]])
    assert lat[0, 2] == pytest.approx(0.22674 * omega, rel=2e-3)
    assert a[U1, U2] == pytest.approx(-0.4705 * omega, rel=2e-3)
