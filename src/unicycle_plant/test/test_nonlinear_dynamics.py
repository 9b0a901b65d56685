"""NonlinearDynamics: the RigidBodyDynamics contract, and agreement with the linear model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_plant.dynamics import (
    FIDELITIES,
    LinearizedDynamics,
    RigidBodyDynamics,
    RigidBodyState,
    make_dynamics,
)
from unicycle_plant.nonlinear import NonlinearDynamics
from unicycle_plant.plant import InitialCondition, Plant, PlantOptions

GENERIC = RigidBodyState(roll=0.03, pitch=-0.02, heading=0.4, roll_rate=-0.05, pitch_rate=0.04,
                         yaw_rate=0.2, wheel_angle=1.0, wheel_speed=3.0, turntable_angle=0.3,
                         turntable_speed=-1.5, x=0.5, y=-0.2)


def test_registered_and_implements_the_interface(robot):
    assert 'nonlinear' in FIDELITIES
    dyn = make_dynamics('nonlinear', robot)
    assert isinstance(dyn, NonlinearDynamics)
    assert isinstance(dyn, RigidBodyDynamics)
    with pytest.raises(ValueError, match='turntable_joint_damping'):
        NonlinearDynamics(robot, turntable_joint_damping=-1.0)
    with pytest.raises(ValueError, match='non-finite'):
        dyn.reset(RigidBodyState(roll=math.nan))


def test_state_save_restore_stop_slip(robot):
    dyn = NonlinearDynamics(robot)
    dyn.reset(GENERIC)
    assert dyn.state() == GENERIC
    assert (dyn.wheel_speed, dyn.yaw_rate, dyn.turntable_speed) == (3.0, 0.2, -1.5)
    assert dyn.tilt() == (0.03, -0.02)
    snap = dyn.save()
    dyn.advance(0.01, (0.1, 0.1, 0.1), (0.2, 0.2, 0.2), False, False, 0.3, -0.4)
    assert dyn.state() != GENERIC
    dyn.restore(snap)
    assert dyn.state() == GENERIC
    dyn.stop_slip(0)
    dyn.stop_slip(1)
    assert dyn.yaw_rate == 0.0 and dyn.turntable_speed == 0.0
    dyn.advance(0.0, (1.0, 1.0, 1.0), (1.0, 1.0, 1.0), False, False, 1.0, 1.0)  # no-op
    assert dyn.yaw_rate == 0.0


def test_sensor_signals_are_frame_rates(robot):
    """Rate gyros see the frame's angular velocity in frame axes; upright = Euler rates."""
    dyn = NonlinearDynamics(robot)
    upright = RigidBodyState(roll_rate=0.1, pitch_rate=-0.2, yaw_rate=0.3, wheel_speed=2.0,
                             turntable_speed=4.0)
    dyn.reset(upright)
    assert dyn.sensor_signals() == pytest.approx((0.1, -0.2, 0.3, 0.0, 0.0, 2.0, 4.0))
    dyn.reset(GENERIC)
    p, q, r, phi, theta, w, t = dyn.sensor_signals()
    s = GENERIC
    sp, cp, st, ct = (math.sin(s.roll), math.cos(s.roll), math.sin(s.pitch), math.cos(s.pitch))
    assert p == pytest.approx(ct * s.roll_rate - cp * st * s.yaw_rate)
    assert q == pytest.approx(s.pitch_rate + sp * s.yaw_rate)
    assert r == pytest.approx(st * s.roll_rate + cp * ct * s.yaw_rate)
    assert (phi, theta, w, t) == (s.roll, s.pitch, s.wheel_speed, s.turntable_speed)


@pytest.mark.parametrize('yaw_locked,tt_locked', [(True, False), (False, True), (True, True)])
def test_locked_contacts_hold_exactly_and_hold_torque_is_consistent(robot, yaw_locked,
                                                                    tt_locked):
    """A locked slip velocity stays exactly zero; applying the hold torque as a *sliding*
    friction torque instead gives zero slip acceleration too (same constraint force)."""
    state = RigidBodyState(roll=0.04, pitch=0.03, roll_rate=0.1, pitch_rate=-0.05,
                           yaw_rate=0.0 if yaw_locked else 0.2, wheel_speed=3.0,
                           turntable_speed=0.0 if tt_locked else 2.0)
    dyn = NonlinearDynamics(robot)
    dyn.reset(state)
    wheel, gamma = 0.05, 0.3
    dyn.advance(1e-3, (wheel,) * 3, (gamma,) * 3, False, False, 0.1, -0.1)  # sets wheel torque
    dyn.stop_slip(0) if yaw_locked else None
    dyn.stop_slip(1) if tt_locked else None
    hy, ht = dyn.hold_torques(gamma, yaw_locked, tt_locked, 0.7, -0.6)
    if not yaw_locked:
        assert hy == 0.7
    if not tt_locked:
        assert ht == -0.6
    snap = dyn.save()
    h = 1e-6
    dyn.advance(h, (wheel,) * 3, (gamma,) * 3, yaw_locked, tt_locked, 0.7, -0.6)
    locked_end = dyn.state()
    if yaw_locked:
        assert locked_end.yaw_rate == 0.0
    if tt_locked:
        assert locked_end.turntable_speed == 0.0
    dyn.restore(snap)
    dyn.advance(h, (wheel,) * 3, (gamma,) * 3, False, False, hy, ht)
    free_end = dyn.state()
    if yaw_locked:
        assert abs(free_end.yaw_rate) < 1e-12
    if tt_locked:
        assert abs(free_end.turntable_speed) < 1e-12
    # the other speeds evolve the same either way
    assert free_end.roll_rate == pytest.approx(locked_end.roll_rate, abs=1e-12)
    assert free_end.wheel_speed == pytest.approx(locked_end.wheel_speed, abs=1e-12)


@pytest.mark.parametrize('yaw_locked,tt_locked', [(True, False), (False, True), (True, True)])
def test_hold_torques_match_the_linear_model_upright(robot, yaw_locked, tt_locked):
    """Upright the three-body hold torques are the linear model's (the couplings vanish)."""
    # (no pitch rate: pitch-rate products are second-order terms the linear model omits)
    state = RigidBodyState(roll_rate=0.15, pitch_rate=0.0, wheel_speed=2.5,
                           yaw_rate=0.0 if yaw_locked else 0.3,
                           turntable_speed=0.0 if tt_locked else -2.0)
    lin, nl = LinearizedDynamics(robot), NonlinearDynamics(robot)
    lin.reset(state)
    nl.reset(state)
    got = nl.hold_torques(0.25, yaw_locked, tt_locked, 0.4, -0.3)
    want = lin.hold_torques(0.25, yaw_locked, tt_locked, 0.4, -0.3)
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)


def test_prescribed_wheel_speed_holds_pitch_and_wheel(robot):
    dyn = NonlinearDynamics(robot, prescribed_wheel_speed=True)
    dyn.reset(RigidBodyState(roll=0.02, wheel_speed=3.0))
    for _ in range(100):
        dyn.advance(0.0025, (1.0,) * 3, (0.1,) * 3, False, False, 0.0, 0.0)
    s = dyn.state()
    assert (s.wheel_speed, s.pitch_rate, s.pitch) == (3.0, 0.0, 0.0)
    assert s.roll > 0.02 and s.heading != 0.0
    assert s.wheel_angle == pytest.approx(3.0 * 0.25, rel=1e-12)
    assert math.hypot(s.x, s.y) < 3.0 * robot.wheel.radius * 0.25     # path length


def run(robot, params, fidelity, initial, steps, commands=(0.0, 0.0), options=None):
    plant = Plant(robot, params.replace(fidelity=fidelity), 0, options=options)
    plant.reset(initial)
    out = []
    for _ in range(steps):
        plant.step(*commands)
        t = plant.truth()
        out.append([t.roll, t.pitch, t.roll_rate, t.pitch_rate, t.yaw_rate, t.wheel_speed,
                    t.turntable_speed, t.heading, t.x, t.y])
    return plant, np.array(out)


def test_plant_nonlinear_matches_linear_for_small_angles(robot, quiet_params):
    """Full plant, 0.5 s from a small roll/pitch offset with small commands (turntable and
    tire stuck): the nonlinear and linear plants agree to 2 % of each signal's range."""
    initial = InitialCondition(wheel_speed=3.0, roll=0.002, pitch=0.001, roll_rate=-0.002)
    steps = 9                                      # 9 x 54.9 ms = 0.49 s
    _, lin = run(robot, quiet_params, 'linear', initial, steps, (0.002, 0.02))
    plant, nl = run(robot, quiet_params, 'nonlinear', initial, steps, (0.002, 0.02))
    assert not plant.fallen
    scale = np.maximum(np.abs(lin).max(axis=0), 1e-3)
    worst = float((np.abs(nl - lin) / scale).max())
    assert worst < 0.02, worst


def test_plant_nonlinear_minus_linear_is_second_order(robot, quiet_params):
    """Friction off (yaw axis and turntable move), steady rolling held by the wheel torque
    that balances the joint damping: doubling the offsets and the extra commands at least
    quadruples the nonlinear-minus-linear difference -- the models agree to first order.

    (Without the steady torque the wheel decelerates at zeroth order, and the nonlinear
    model's coupling of wheel acceleration into yaw through the tilted axle,
    ``M[psi, alpha] ~ (I_ws + ...) sin(phi)``, is a first-order effect the LPV model omits.)
    """
    options = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=False)
    omega = 3.0
    steady = robot.drive.wheel_joint_damping * omega / robot.drive.pitch_gear_ratio
    diffs = []
    for scale in (1.0, 2.0):
        initial = InitialCondition(wheel_speed=omega, roll=0.002 * scale,
                                   pitch=0.001 * scale, roll_rate=-0.002 * scale)
        cmd = (steady + 0.001 * scale, 0.002 * scale)
        _, lin = run(robot, quiet_params, 'linear', initial, 9, cmd, options)
        _, nl = run(robot, quiet_params, 'nonlinear', initial, 9, cmd, options)
        diffs.append(np.abs(nl - lin)[:, :7].max(axis=0))
    ratio = diffs[1] / diffs[0]
    # (the largest difference, pitch rate, is the Euler coupling (I_x - I_z) phidot psidot)
    assert np.all(ratio > 3.3), ratio


def test_plant_nonlinear_falls_the_right_way(robot, quiet_params):
    """Open loop (no torque) from a roll/pitch offset: rolls right-side-down for roll > 0 and
    falls forward for pitch > 0 (unstable), mirrored for negative offsets."""
    for sign in (1.0, -1.0):
        initial = InitialCondition(wheel_speed=1.0, roll=0.01 * sign, pitch=0.01 * sign)
        plant, traj = run(robot, quiet_params, 'nonlinear', initial, 30)
        assert plant.fallen
        roll, pitch = traj[-1, 0], traj[-1, 1]
        assert roll * sign > 0.2 or pitch * sign > 0.2
        rising = np.diff(traj[:, 0] * sign)
        assert np.all(rising[:np.argmax(rising == 0.0)] > 0.0)   # grows until the fall latch


def test_hold_torque_evaluation_reused_bit_identically(robot):
    """advance() reuses the accelerations hold_torques() just computed for the same state,
    inputs and modes: the result is bit-identical to a fresh evaluation."""
    state = RigidBodyState(roll=0.03, pitch=0.02, roll_rate=0.1, wheel_speed=3.0,
                           turntable_speed=1.0)
    a, b = NonlinearDynamics(robot), NonlinearDynamics(robot)
    for dyn in (a, b):
        dyn.reset(state)
        dyn.advance(1e-3, (0.05,) * 3, (0.2,) * 3, True, False, 0.0, -0.4)
    a.hold_torques(0.2, True, False, 0.0, -0.4)                  # primes the reuse
    assert a.save() == b.save()
    for dyn in (a, b):
        dyn.advance(2.5e-3, (0.05, 0.06, 0.07), (0.2, 0.21, 0.22), True, False, 0.0, -0.4)
    assert a.save() == b.save()
    a.hold_torques(0.3, True, False, 0.0, -0.4)                  # other torque: not reused
    for dyn in (a, b):
        dyn.advance(2.5e-3, (0.07,) * 3, (0.22,) * 3, True, False, 0.0, -0.4)
    assert a.save() == b.save()


@pytest.mark.parametrize('omega', [0.5, 3.0, 5.7])
def test_plant_lateral_free_response_matches_expm(robot, quiet_params, bare, omega):
    """As test_dynamics' linear check, on the nonlinear plant: wheel speed prescribed,
    friction and filters off, a 1e-5 rad roll offset: x(t) = expm(A(Omega) t) x0 of
    eq 4.84-4.85 (exact rotor-loss gain).  The lateral nonlinearity is cubic (mirror
    symmetry): the relative difference grows with the amplitude squared (2e-7 here at
    5.7 rad/s, 2e-5 at 1e-4 rad)."""
    import scipy.linalg as sl

    from unicycle_model.lateral import lateral_matrices
    plant = Plant(robot, quiet_params.replace(fidelity='nonlinear'), 0, options=bare)
    plant.reset(InitialCondition(wheel_speed=omega, roll=1e-5, roll_rate=-2e-5))
    a, _ = lateral_matrices(robot, omega, rotor_input_loss=True)
    x0 = np.array([-2e-5, 1e-5, 0.0])
    worst = 0.0
    for _ in range(18):                      # ~1 s
        plant.step(0.0, 0.0)
        tr = plant.truth()
        got = np.array([tr.roll_rate, tr.roll, tr.yaw_rate])
        want = sl.expm(a * plant.t) @ x0
        worst = max(worst, float(np.max(np.abs(got - want)) / np.max(np.abs(want))))
    assert worst < 1e-6, worst
