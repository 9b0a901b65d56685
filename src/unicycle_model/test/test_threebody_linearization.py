"""Linearization of the nonlinear three-body model against eq 4.100, eq 2.3 and fig 2.3."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from unicycle_model.lateral import lateral_matrices
from unicycle_model.longitudinal import longitudinal_model
from unicycle_model.threebody import ThreeBodyModel, ThreeBodyParams, upright_rolling_state

OUTPUT = Path(__file__).resolve().parents[3] / 'test-output'

# state indices of the 12-vector (unicycle_model.threebody)
PSI, PHI, THETA, ALPHA, BETA, X, Y, U1, U2, U3, U4, U5 = range(12)
LATERAL = [U2, PHI, U1]          # eq 4.84 order: roll rate, roll, yaw rate
LATERAL4 = LATERAL + [U5]        # + turntable speed (the state the thesis leaves out)
LONGITUDINAL = [U4, U3, THETA]   # Omega, pitch rate, pitch (unicycle_model.longitudinal)


def eq_4_100(omega: float) -> tuple[np.ndarray, np.ndarray]:
    """A(Omega), B as printed in eq 4.100."""
    a = np.array([[0.0, 8.9085, 0.22674 * omega],
                  [1.0, 0.0, 0.0],
                  [-0.4705 * omega, 0.0, -0.12908]])
    return a, np.array([[0.0], [0.0], [131.72]])


@pytest.fixture(scope='module')
def model(robot):
    return ThreeBodyModel(ThreeBodyParams.from_robot(robot))


def linearize(model: ThreeBodyModel, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians about steady upright rolling (wheel torque balancing the joint damping)."""
    x = upright_rolling_state(omega)
    u = (model.steady_wheel_torque(omega), 0.0, 0.0, 0.0)
    acc = model.accelerations(x, u)
    assert np.max(np.abs(acc)) < 1e-12        # it is an equilibrium of the speeds
    return model.jacobian(x, u)


def lateral_rows(a: np.ndarray) -> np.ndarray:
    """Roll-acceleration and yaw-acceleration rows in eq 4.84's layout (row 2 = kinematic)."""
    out = np.zeros((3, 3))
    out[0] = a[U2, LATERAL]
    out[1] = [1.0, 0.0, 0.0]
    out[2] = a[U1, LATERAL]
    return out


@pytest.mark.parametrize('omega', [0.5, 2.5, 5.0])
def test_lateral_rows_reproduce_eq_4_100(model, robot, omega):
    a, b = linearize(model, omega)
    lat = lateral_rows(a)
    a_ref, b_ref = eq_4_100(omega)
    nonzero = a_ref != 0.0
    assert np.all(np.abs(lat[~nonzero]) < 1e-9)
    np.testing.assert_allclose(lat[nonzero], a_ref[nonzero], rtol=1e-2)      # the printed eq
    np.testing.assert_allclose(b[U1, 1], b_ref[2, 0], rtol=1e-2)             # yaw input gain
    # and the first version's linear model (exact rotor-loss gain) to numerical precision
    a_lin, b_lin = lateral_matrices(robot, omega, rotor_input_loss=True)
    np.testing.assert_allclose(lat, a_lin, rtol=1e-6, atol=1e-9)
    assert b[U1, 1] == pytest.approx(b_lin[2, 0], rel=1e-6)
    # upright: lateral and longitudinal decouple
    assert np.max(np.abs(a[np.ix_(LATERAL4, LONGITUDINAL)])) < 1e-9
    assert np.max(np.abs(a[np.ix_(LONGITUDINAL, LATERAL4)])) < 1e-9


@pytest.mark.parametrize('omega', [0.5, 2.5, 5.0])
def test_longitudinal_poles_and_linear_model(model, robot, omega):
    a, b = linearize(model, omega)
    lon = a[np.ix_(LONGITUDINAL, LONGITUDINAL)]
    a_ref, b_ref = longitudinal_model(robot).state_space()
    np.testing.assert_allclose(lon, a_ref, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(b[LONGITUDINAL, 0], b_ref[:, 0], rtol=1e-6, atol=1e-9)
    poles = np.sort(np.linalg.eigvals(lon).real)
    # pitch pendulum +3.53 / -3.70 rad/s (eq 2.3) and the rolling mode (docs/thesis.md: -0.16)
    np.testing.assert_allclose(poles, [-3.70, -0.16, 3.53], atol=0.006)


def lateral_eigs(model: ThreeBodyModel, omega: float) -> np.ndarray:
    a, _ = linearize(model, omega)
    return np.linalg.eigvals(a[np.ix_(LATERAL4, LATERAL4)])


def test_open_loop_eigenvalues_vs_wheel_speed_fig_2_3(model, robot):
    """Fig 2.3: at rest a stable/unstable real roll pair and a slow real yaw pole; the roll
    pair moves in with speed and becomes oscillatory (gyroscopic stabilization)."""
    speeds = np.linspace(0.0, 14.0, 71)
    eigs = np.array([lateral_eigs(model, w) for w in speeds])
    # eq 4.100's three lateral eigenvalues at a few speeds.  Compared without the
    # drive-train viscous damping c_t, which eq 4.100 does not have: with it the yaw pole
    # moves from -f/m22 = -0.129 to -0.156 rad/s (the free turntable's speed couples in)
    # and the turntable-speed mode becomes a slow stable pole instead of an integrator.
    ideal = ThreeBodyModel(model.params.replace(c_t=0.0))
    for omega in (0.0, 0.5, 2.5, 5.0, 12.0):
        got = np.sort_complex(lateral_eigs(ideal, omega))
        want = np.linalg.eigvals(lateral_matrices(robot, omega, rotor_input_loss=True)[0])
        free_turntable = got[np.argmin(np.abs(got))]
        rest = np.sort_complex(np.array([e for e in got if e != free_turntable]))
        np.testing.assert_allclose(rest, np.sort_complex(want), rtol=1e-6, atol=1e-9)
        assert abs(free_turntable) < 1e-9
        damped = np.sort(lateral_eigs(model, omega).real)
        assert damped[-1] > 0.0 and np.sum(damped < 0.0) == 3 or omega > 9.0
    at_rest = np.sort(lateral_eigs(model, 0.0).real)
    np.testing.assert_allclose(at_rest[[0, 3]], [-2.985, 2.985], atol=2e-3)   # sqrt(k1g/m11)
    assert -0.16 < at_rest[1] < -0.15        # yaw pole with c_t (-f/m22 = -0.129 without)
    assert -0.005 < at_rest[2] < -0.003      # turntable-speed mode with c_t
    # the unstable real root shrinks with speed but stays (open loop unstable at every
    # speed); the stable roll root meets the yaw pole and they turn oscillatory near 8 rad/s
    unstable = eigs.real.max(axis=1)
    first_complex = speeds[np.argmax(np.abs(eigs.imag).max(axis=1) > 1e-9)]
    assert np.all(np.diff(unstable) < 0.0) and np.all(unstable > 0.0)
    assert np.all(np.abs(eigs[np.arange(len(speeds)), eigs.real.argmax(axis=1)].imag) < 1e-12)
    assert 7.5 <= first_complex <= 8.5
    at_12 = np.sort_complex(lateral_eigs(model, 12.0))
    np.testing.assert_allclose(at_12.imag[[0, 1]], [-2.549, 2.549], atol=2e-3)
    assert 0.2 < at_12[-1].real < 0.22
    OUTPUT.mkdir(exist_ok=True)
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    sc = ax1.scatter(eigs.real.ravel(), eigs.imag.ravel(), c=np.repeat(speeds, 4), s=8,
                     cmap='viridis')
    fig.colorbar(sc, ax=ax1, label='wheel speed [rad/s]')
    ax1.set_xlabel('Re [rad/s]')
    ax1.set_ylabel('Im [rad/s]')
    ax1.set_title('lateral open-loop eigenvalues vs wheel speed')
    ax1.axvline(0.0, color='k', lw=0.5)
    for i in range(4):
        ax2.plot(speeds, np.sort(eigs.real, axis=1)[:, i], '.', ms=3)
    ax2.set_xlabel('wheel speed [rad/s]')
    ax2.set_ylabel('Re [rad/s]')
    ax2.axhline(0.0, color='k', lw=0.5)
    ax2.set_title(f'oscillatory above {first_complex:.1f} rad/s')
    fig.tight_layout()
    fig.savefig(OUTPUT / 'threebody_fig_2_3_eigenvalues.png', dpi=100)
    plt.close(fig)


def test_rolling_disk_limit():
    """Frame and turntable massless: a thin uniform disk (I_spin = m a^2/2, I_diam = m a^2/4).

    Textbook upright rolling disk: ``(A + m a^2) phiddot = m g a phi - (C + m a^2) w psidot``,
    ``A psiddot = C w phidot`` give critical spin ``w_c^2 = m g a A / (C (C + m a^2))
    = g / (3 a)`` and, above it, the lean oscillation frequency
    ``nu^2 = ((C + m a^2) C w^2 / A - m g a) / (A + m a^2)``.
    """
    m, a, g = 1.3, 0.2, 9.81
    c, i_d = m * a * a / 2.0, m * a * a / 4.0
    eps = 1e-10           # a massless frame still needs a pitch inertia to be defined
    p = ThreeBodyParams(g=g, r_w=a, m_w=m, I_ws=c, I_wd=i_d, m_f=0.0, l_f=0.3, I_fx=0.0,
                        I_fy=eps, I_fz=0.0, m_t=0.0, l_t=0.6, I_txy=0.0, I_tz=0.0, J_p=0.0,
                        J_y=eps, n_p=1.0, n_t=1.0, c_w=0.0, c_t=0.0, f_y=0.0)
    disk = ThreeBodyModel(p)
    w_crit = np.sqrt(g / (3.0 * a))
    assert w_crit == pytest.approx(np.sqrt(m * g * a * i_d / (c * (c + m * a * a))))

    def roll_eigs(w):
        jac, _ = disk.jacobian(upright_rolling_state(w), step=1e-7)
        return np.linalg.eigvals(jac[np.ix_([U2, PHI, U1], [U2, PHI, U1])])

    below, above = roll_eigs(0.9 * w_crit), roll_eigs(1.1 * w_crit)
    assert below.real.max() > 1e-3 and np.abs(below.imag).max() < 1e-9
    assert np.abs(above.real).max() < 1e-6 and np.abs(above.imag).max() > 1e-3
    for w in (1.5 * w_crit, 3.0 * w_crit, 10.0):
        nu = np.sqrt(((c + m * a * a) * c * w * w / i_d - m * g * a) / (i_d + m * a * a))
        assert np.abs(roll_eigs(w).imag).max() == pytest.approx(nu, rel=1e-6)
        assert np.abs(roll_eigs(w).real).max() < 1e-6
    # bisect the critical speed on the linearization
    lo, hi = 0.5 * w_crit, 2.0 * w_crit
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if roll_eigs(mid).real.max() > 1e-7 else (lo, mid)
    assert hi == pytest.approx(w_crit, rel=1e-4)
