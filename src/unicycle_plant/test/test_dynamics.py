"""Rigid-body dynamics against the continuous linear models of unicycle_model."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.integrate import solve_ivp

from unicycle_model.lateral import lateral_matrices
from unicycle_model.longitudinal import longitudinal_model
from unicycle_plant.dynamics import LinearizedDynamics, RigidBodyDynamics, RigidBodyState
from unicycle_plant.filters import butterworth2
from unicycle_plant.plant import InitialCondition, Plant, PlantOptions


def lateral_state(plant: Plant) -> np.ndarray:
    tr = plant.truth()
    return np.array([tr.roll_rate, tr.roll, tr.yaw_rate])


def test_linearized_dynamics_implements_the_interface(robot):
    assert isinstance(LinearizedDynamics(robot), RigidBodyDynamics)


@pytest.mark.parametrize('omega', [0.5, 3.0, 5.7])
def test_lateral_free_response_matches_expm(robot, quiet_params, bare, omega):
    """Zero torque from a roll offset, wheel speed fixed: x(t) = expm(A(Omega) t) x0."""
    plant = Plant(robot, quiet_params, 0, options=bare)
    plant.reset(InitialCondition(wheel_speed=omega, roll=0.01, roll_rate=-0.02))
    a, _ = lateral_matrices(robot, omega, rotor_input_loss=True)
    x0 = np.array([-0.02, 0.01, 0.0])
    worst = 0.0
    for _ in range(18):                      # ~1 s, before the fall
        plant.step(0.0, 0.0)
        want = sl.expm(a * plant.t) @ x0
        worst = max(worst, float(np.max(np.abs(lateral_state(plant) - want))
                                 / np.max(np.abs(want))))
    assert not plant.fallen
    assert worst < 1e-9


def test_forced_response_through_output_filter_matches_expm(robot, quiet_params):
    """Constant yaw torque through the 50 Hz filter: augmented [lateral; filter] expm."""
    omega, gamma = 3.0, 0.004
    options = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=True,
                           antialias_filter=False, prescribed_wheel_speed=True)
    plant = Plant(robot, quiet_params, 0, options=options)
    plant.reset(InitialCondition(wheel_speed=omega))
    a, b = lateral_matrices(robot, omega, rotor_input_loss=True)
    fa, fb, fc, _ = butterworth2(robot.actuators.output_filter_hz)
    aug = np.zeros((6, 6))
    aug[:3, :3], aug[:3, 3:5], aug[3:5, 3:5], aug[3:5, 5:] = a, b @ fc, fa, fb
    z0 = np.zeros(6)
    z0[5] = gamma                             # the held command, as a constant state
    worst = 0.0
    for _ in range(18):
        plant.step(0.0, gamma)
        want = (sl.expm(aug * plant.t) @ z0)[:3]
        worst = max(worst, float(np.max(np.abs(lateral_state(plant) - want))
                                 / np.max(np.abs(want))))
    assert worst < 1e-4


def test_longitudinal_free_response_matches_expm(robot, quiet_params):
    options = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=False,
                           antialias_filter=False)
    plant = Plant(robot, quiet_params, 0, options=options)
    plant.reset(InitialCondition(wheel_speed=2.0, pitch=0.005))
    a, _ = longitudinal_model(robot).state_space()
    x0 = np.array([2.0, 0.0, 0.005])
    worst = 0.0
    for _ in range(18):
        plant.step(0.0, 0.0)
        tr = plant.truth()
        want = sl.expm(a * plant.t) @ x0
        got = np.array([tr.wheel_speed, tr.pitch_rate, tr.pitch])
        worst = max(worst, float(np.max(np.abs(got - want) / np.max(np.abs(want)))))
    assert worst < 1e-9


def test_coupled_lpv_response_matches_solve_ivp(robot, quiet_params):
    """Lateral A(Omega(t)) scheduled on the true, varying wheel speed of the longitudinal
    model, wheel torque on: reference built from unicycle_model and solved by DOP853."""
    options = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=False,
                           antialias_filter=False)
    plant = Plant(robot, quiet_params, 0, options=options)
    plant.reset(InitialCondition(wheel_speed=2.0, roll=0.01, pitch=0.004))
    a_lon, b_lon = longitudinal_model(robot).state_space()
    a0, _ = lateral_matrices(robot, 0.0, rotor_input_loss=True)
    a1 = lateral_matrices(robot, 1.0, rotor_input_loss=True)[0] - a0
    wheel_torque = 0.004

    def rhs(_t, z):
        lat, lon = z[:3], z[3:]
        return np.concatenate([(a0 + lon[0] * a1) @ lat, a_lon @ lon + b_lon[:, 0] * wheel_torque])

    times = plant.period_s * np.arange(1, 19)
    ref = solve_ivp(rhs, (0.0, times[-1]), [0.0, 0.01, 0.0, 2.0, 0.0, 0.004], method='DOP853',
                    t_eval=times, rtol=1e-12, atol=1e-14)
    for k in range(18):
        plant.step(wheel_torque, 0.0)
        tr = plant.truth()
        got = np.array([tr.roll_rate, tr.roll, tr.yaw_rate, tr.wheel_speed, tr.pitch_rate,
                        tr.pitch])
        want = ref.y[:, k]
        assert not plant.fallen
        assert np.max(np.abs(got - want)) < 1e-8 * np.max(np.abs(want))
    assert abs(plant.truth().wheel_speed - 2.0) > 0.1   # the schedule really moved


def test_yaw_torque_signs_and_turntable_spin_up(robot, quiet_params, bare):
    """Positive Gamma turns the frame CCW and the turntable the other way; at Omega = 0 with
    no yaw friction the yaw angular momentum stays zero and the turntable speed grows
    linearly: the frame's yaw acceleration is eq 4.85's B with the rotor loss."""
    frictionless = robot.replace(drive=robot.drive.replace(yaw_viscous_friction=0.0))
    plant = Plant(frictionless, quiet_params, 0, options=bare)
    plant.reset(InitialCondition(wheel_speed=0.0))
    gamma = 0.01
    _, b = lateral_matrices(frictionless, 0.0, rotor_input_loss=True)
    i_fw = robot.frame.inertia_z + robot.wheel.diametral_inertia     # frame + wheel yaw
    i_t = robot.turntable.inertia_z
    speeds = []
    for _ in range(10):
        plant.step(0.0, gamma)
        tr = plant.truth()
        assert tr.yaw_rate > 0.0 and tr.turntable_speed < 0.0
        assert tr.yaw_rate == pytest.approx(b[2, 0] * gamma * plant.t, rel=1e-12)
        momentum = (i_fw + i_t) * tr.yaw_rate + i_t * tr.turntable_speed
        assert abs(momentum) < 1e-12 * i_t * abs(tr.turntable_speed)
        speeds.append(tr.turntable_speed)
    steps = np.diff(speeds)
    assert np.allclose(steps, steps[0], rtol=1e-9)                     # constant spin-up


def test_wheel_torque_sign_and_contact_point_kinematics(robot, quiet_params, bare):
    options = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=False,
                           antialias_filter=False)
    plant = Plant(robot, quiet_params, 0, options=options)
    plant.reset(InitialCondition(wheel_speed=0.0))
    plant.step(0.5, 0.0)
    tr = plant.truth()
    assert tr.wheel_speed > 0.0 and tr.pitch_rate < 0.0      # reaction tips the frame back
    # prescribed rolling along a heading: contact point moves r_w*Omega along psi
    plant = Plant(robot, quiet_params, 0, options=bare)
    plant.reset(InitialCondition(wheel_speed=2.0, heading=0.7))
    for _ in range(5):
        plant.step(0.0, 0.0)
    tr = plant.truth()
    distance = robot.wheel.radius * 2.0 * plant.t
    assert tr.x == pytest.approx(distance * np.cos(0.7), rel=1e-12)
    assert tr.y == pytest.approx(distance * np.sin(0.7), rel=1e-12)
    assert tr.wheel_angle == pytest.approx(2.0 * plant.t, rel=1e-12)


def test_state_round_trip(robot):
    dyn = LinearizedDynamics(robot)
    state = RigidBodyState(*[0.1 * (i + 1) for i in range(12)])
    dyn.reset(state)
    assert dyn.state() == state
    snap = dyn.save()
    dyn.advance(0.01, (0.1, 0.1, 0.1), (0.0, 0.0, 0.0), False, False, 0.0, 0.0)
    assert dyn.state() != state
    dyn.restore(snap)
    assert dyn.state() == state
    with pytest.raises(ValueError, match='non-finite'):
        dyn.reset(RigidBodyState(roll=float('nan')))
