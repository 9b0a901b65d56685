"""Nonlinear three-body motion: energy, paths, mirror symmetry, integration error."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from unicycle_model.threebody import ThreeBodyModel, ThreeBodyParams, upright_rolling_state

PSI, PHI, THETA, ALPHA, BETA, X, Y, U1, U2, U3, U4, U5 = range(12)

#: frame and turntable hanging below the axle (theta = pi + 0.3), rolling, turning, the
#: turntable spinning: a bounded, strongly 3D motion for 10 s (the frame passes "through"
#: the floor -- the model has no frame-floor contact; this exercises the equations only)
HANGING = (0.2, 0.2, math.pi + 0.3, 0.0, 0.0, 0.0, 0.0, 0.3, 0.1, -0.5, 3.0, 2.0)


@pytest.fixture(scope='module')
def params(robot):
    return ThreeBodyParams.from_robot(robot)


@pytest.fixture(scope='module')
def conservative(params):
    """Friction and damping off."""
    return ThreeBodyModel(params.replace(c_w=0.0, c_t=0.0, f_y=0.0))


def test_energy_is_conserved_without_friction(conservative):
    """No input, no damping: relative energy drift < 1e-6 over 10 s at a 1 ms step
    (measured ~1.4e-9 of |E| and ~4e-9 of the largest kinetic energy; 4th order in h)."""
    traj = conservative.simulate(HANGING, 10.0, 1e-3, every=10)
    energy = np.array([conservative.energy(x) for x in traj])
    kinetic = energy - np.array([conservative.energy(np.r_[x[:7], np.zeros(5)]) for x in traj])
    drift = np.abs(energy - energy[0]).max()
    assert drift / abs(energy[0]) < 1e-6
    assert drift / kinetic.max() < 1e-6
    assert np.abs(traj[:, PHI]).max() > 0.5 and np.abs(traj[:, U5]).max() > 2.0   # not trivial


def test_damping_only_dissipates(params):
    """With the viscous terms on and no input the energy never increases."""
    model = ThreeBodyModel(params)
    traj = model.simulate(HANGING, 2.0, 1e-3)
    energy = np.array([model.energy(x) for x in traj])
    assert np.all(np.diff(energy) <= 1e-9 * abs(energy[0]))
    assert energy[-1] < energy[0] - 1.0


def test_upright_rolling_is_a_straight_line(conservative, params):
    """Exactly upright rolling stays exactly upright and the contact point moves on a
    straight line at r_w * Omega along the heading."""
    omega, heading = 3.0, 0.7
    traj = conservative.simulate(upright_rolling_state(omega, heading=heading), 10.0, 2.5e-3,
                                 every=40)
    t = np.arange(len(traj)) * 0.1
    s = params.r_w * omega * t
    assert np.all(traj[:, [PHI, THETA, U1, U2, U3, U5]] == 0.0)
    np.testing.assert_allclose(traj[:, PSI], heading, rtol=0, atol=0)
    np.testing.assert_allclose(traj[:, X], s * math.cos(heading), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(traj[:, Y], s * math.sin(heading), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(traj[:, U4], omega, rtol=1e-14)


def steady_turn(model: ThreeBodyModel, roll: float, omega: float) -> tuple[np.ndarray, float]:
    """Steady turn at constant roll and wheel speed: solve for yaw rate, pitch and the
    wheel torque that make roll, pitch and wheel accelerations zero."""
    def residual(z):
        psidot, theta, torque = z
        x = np.zeros(12)
        x[PHI], x[THETA], x[U1], x[U4] = roll, theta, psidot, omega
        acc = model.accelerations(x, (torque, 0.0, 0.0, 0.0))
        return [acc[1], acc[2], acc[3]]
    sol, info, ok, msg = fsolve(residual, [-0.3 * roll * omega, 0.0, 0.0], full_output=True,
                                xtol=1e-14)
    assert ok == 1, msg
    x = np.zeros(12)
    x[PHI], x[THETA], x[U1], x[U4] = roll, sol[1], sol[0], omega
    return x, float(sol[2])


def test_steady_turn_traces_a_circle(conservative, params):
    """A steady turn (roll 0.05 rad, 3 rad/s) is an equilibrium of all five speeds; the
    contact point runs on a circle of radius r_w (Omega + thetadot) / psidot.  (It is open-
    loop unstable, so only 1.5 s, from the equilibrium solved to 1e-14.)"""
    x0, torque = steady_turn(conservative, 0.05, 3.0)
    acc = conservative.accelerations(x0, (torque, 0.0, 0.0, 0.0))
    assert np.abs(acc).max() < 1e-10                       # yaw and turntable too
    assert x0[U1] < 0.0                 # leaning right (phi > 0) turns right (clockwise)
    radius = params.r_w * x0[U4] / abs(x0[U1])
    traj = conservative.simulate(x0, 1.5, 1e-3, wheel_torque=torque, every=10)
    centre = np.array([0.0, -radius])                      # right turn from heading 0
    dist = np.hypot(traj[:, X] - centre[0], traj[:, Y] - centre[1])
    np.testing.assert_allclose(dist, radius, rtol=1e-8)
    assert traj[-1, PSI] == pytest.approx(x0[U1] * 1.5, rel=1e-8)
    np.testing.assert_allclose(traj[:, PHI], 0.05, atol=1e-8)


MIRROR = np.array([-1, -1, 1, 1, -1, 1, -1, -1, -1, 1, 1, -1], dtype=float)


@pytest.mark.parametrize('damped', [False, True])
def test_mirror_symmetry(params, damped):
    """Reflect in the vertical plane of the initial heading (y -> -y): roll, heading,
    turntable angle and their rates change sign, pitch and wheel do not; with the yaw
    torque mirrored the trajectories stay mirror images."""
    model = ThreeBodyModel(params if damped else params.replace(c_w=0.0, c_t=0.0, f_y=0.0))
    x0 = np.array([0.0, 0.04, 0.03, 0.2, 0.5, 0.0, 0.0, 0.25, -0.1, 0.05, 2.5, 1.5])
    a = model.simulate(x0, 1.0, 2.5e-3, wheel_torque=0.02, turntable_torque=0.1)
    b = model.simulate(MIRROR * x0, 1.0, 2.5e-3, wheel_torque=0.02, turntable_torque=-0.1)
    scale = np.abs(a).max(axis=0) + 1e-3
    assert np.abs(b - MIRROR * a).max(axis=0).max() / scale.min() < 1e-11
    assert np.abs(a[:, PHI]).max() > 0.05                  # it did move laterally


def test_integration_error_vs_solve_ivp(params):
    """The plant's fixed-step RK4 against DOP853 (rtol 1e-10, atol 1e-12) on a 10 s
    closed-loop reference run: the robot balanced at 3 rad/s from 0.05 rad roll and pitch
    by a discrete LQR at 18.2 Hz (torques held over each 54.9 ms sample, as the plant's
    zero-order hold), with sinusoidal torque disturbances.  Measured max state error over
    the run: 2.8e-10 at the plant's 2.5 ms sub-step (22 per sample), 6.7e-9 at 5.5 ms (10),
    1.1e-7 at 11 ms (5); bounds asserted 1e-8 and 1e-7.  (Open-loop falling or tumbling
    motion is chaotic: there any two integrators part exponentially, ~e^(1.2 t).)"""
    import scipy.linalg as sl
    model = ThreeBodyModel(params)
    period, omega = 1.0 / 18.2, 3.0
    x_eq = upright_rolling_state(omega)
    u_eq = np.array([model.steady_wheel_torque(omega), 0.0])
    a, b = model.jacobian(x_eq, (*u_eq, 0.0, 0.0))
    sel = [PHI, THETA, U1, U2, U3, U4, U5]
    a, b = a[np.ix_(sel, sel)], b[np.ix_(sel, [0, 1])]
    n = len(sel)
    block = sl.expm(np.block([[a, b], [np.zeros((2, n + 2))]]) * period)
    ad, bd = block[:n, :n], block[:n, n:]
    q, r = np.diag([100.0, 100.0, 1.0, 1.0, 1.0, 1.0, 0.01]), np.diag([10.0, 10.0])
    p = sl.solve_discrete_are(ad, bd, q, r)
    gain = np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)
    assert np.abs(np.linalg.eigvals(ad - bd @ gain)).max() < 1.0

    def control(x, k):
        disturbance = np.array([0.02 * math.sin(1.3 * k * period),
                                0.05 * math.sin(0.7 * k * period)])
        return u_eq - gain @ (np.asarray(x)[sel] - x_eq[sel]) + disturbance

    start = upright_rolling_state(omega)
    start[PHI] = start[THETA] = 0.05
    steps = int(round(10.0 / period))
    ref = [start]
    for k in range(steps):
        u = control(ref[-1], k)
        sol = solve_ivp(lambda _t, y, u=u: model.derivative(y, (u[0], u[1], 0.0, 0.0)),
                        (0.0, period), ref[-1], method='DOP853', rtol=1e-10, atol=1e-12)
        assert sol.success
        ref.append(sol.y[:, -1])
    ref = np.array(ref)
    assert np.abs(ref[-1, [PHI, THETA]]).max() < 0.01          # balanced, not fallen
    assert np.abs(ref[:, U5]).max() > 1.0                      # the turntable moved
    errors = {}
    for substeps in (22, 10):
        h = period / substeps
        x = list(start)
        worst = 0.0
        for k in range(steps):
            u = control(x, k)
            for _ in range(substeps):
                x = model.rk4_step(x, h, (u[0],) * 3, (u[1],) * 3)
            worst = max(worst, float(np.abs(np.array(x) - ref[k + 1]).max()))
        errors[substeps] = worst
    print(f'RK4 max state error over 10 s (closed loop) by sub-steps per sample: {errors}')
    assert errors[22] < 1e-8
    assert errors[10] < 1e-7
    assert errors[10] / errors[22] > 10.0           # 4th order: (22/10)^4 = 23
