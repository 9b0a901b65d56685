"""Papadopoulos tire (eq 3.1-3.7), turntable stall torques (fig 3.6), gear high spot,
plant-side verdicts."""

from __future__ import annotations

import math

import pytest

from unicycle_model.environment import Environment, parse_disturbances
from unicycle_model.friction_laws import STALL_AGAINST_AT_10, STALL_WITH_AT_10
from unicycle_plant.friction import (
    PapadopoulosTire,
    TireYawFriction,
    TurntableDriveFriction,
)
from unicycle_plant.plant import InitialCondition, Plant, PlantOptions

N_T = 25.0


# --------------------------------------------------------------------- fig 3.6
def test_stall_torques_of_fig_3_6(robot):
    law = TurntableDriveFriction(robot.turntable_friction, asymmetric=True, gear_ratio=N_T)
    gamma = 10.0 / N_T           # 10 N m commanded at the turntable (0.4 N m at the shaft)
    # the turntable receives -n_t*Gamma: a motion along the motor torque is direction -1
    with_ = law.levels(-1.0, gamma, 0.0)[1]
    against = law.levels(+1.0, gamma, 0.0)[1]
    assert 10.0 - with_ == pytest.approx(8.75)         # stall torque with the command
    assert 10.0 + against == pytest.approx(13.0)       # ... against it
    assert (STALL_WITH_AT_10, STALL_AGAINST_AT_10) == (1.25, 3.0)
    # zero command: the +-2.5 N m dead band both ways
    assert law.levels(1.0, 0.0, 0.0)[1] == law.levels(-1.0, 0.0, 0.0)[1] == 2.5
    # the sliding level scales with the break-away level
    assert law.levels(-1.0, gamma, 0.0)[0] == pytest.approx(
        robot.turntable_friction.coulomb * with_ / 2.5)
    symmetric = TurntableDriveFriction(robot.turntable_friction, gear_ratio=N_T)
    assert symmetric.levels(-1.0, gamma, 0.0) == (robot.turntable_friction.coulomb, 2.5)


def _turntable_moves(robot, params, gamma: float, steps: int = 6) -> bool:
    options = PlantOptions(output_filter=False, prescribed_wheel_speed=True)
    plant = Plant(robot, params.replace(initial_wheel_speed=3.0), 0, options=options)
    for _ in range(steps):
        plant.step(0.0, gamma)
    return plant.truth().turntable_speed != 0.0


def test_asymmetric_model_breaks_away_earlier_along_the_command(robot, quiet_params):
    """From rest the impending motion is along the motor torque: F_with(T) = 2.5 - 0.125 T
    lets T > 2.22 N m move the turntable; the symmetric dead band needs 2.5 N m."""
    gamma = 2.35 / N_T
    asym = quiet_params.replace(turntable_stall_model='asymmetric')
    assert _turntable_moves(robot, asym, gamma)
    assert not _turntable_moves(robot, quiet_params, gamma)
    assert not _turntable_moves(robot, asym, 2.1 / N_T)


def test_high_spot_makes_friction_depend_on_angle(robot, quiet_params):
    law = TurntableDriveFriction(robot.turntable_friction, high_spot_depth=0.6,
                                 high_spot_angle=1.0, high_spot_width=0.3)
    assert law.angle_factor(1.0) == 1.0                        # fig 3.6 measured here
    assert law.angle_factor(1.0 + 2.0 * math.pi) == pytest.approx(1.0)
    assert law.angle_factor(1.0 + math.pi) == pytest.approx(0.4, abs=1e-9)
    assert law.angle_factor(0.7) == pytest.approx(law.angle_factor(1.3))
    # in the plant: the robot starts at turntable angle 0
    far = quiet_params.replace(turntable_high_spot_depth=0.5,
                               turntable_high_spot_angle=math.pi)
    near = quiet_params.replace(turntable_high_spot_depth=0.5, turntable_high_spot_angle=0.0)
    gamma = 2.0 / N_T                           # inside the 2.5 N m band at the high spot
    assert _turntable_moves(robot, far, gamma)
    assert not _turntable_moves(robot, near, gamma)


# --------------------------------------------------------------------- Papadopoulos
def _tire(robot, params, substep=2.5e-3) -> PapadopoulosTire:
    return PapadopoulosTire(TireYawFriction(robot.tire), params.sideslip_coefficient,
                            params.scrub_coefficient, params.footprint_length,
                            robot.wheel.radius, params.papadopoulos_min_speed, substep)


def test_papadopoulos_linear_region_and_plateau(robot, plant_params):
    tire = _tire(robot, plant_params)
    p = plant_params
    omega, h = 3.0, tire.h
    d = (p.sideslip_coefficient * p.footprint_length / robot.wheel.radius
         + p.scrub_coefficient) / omega
    # the documented defaults: plateau reached at 0.1 rad/s, independent of Omega
    psidot_lin = robot.tire.coulomb_coefficient / (d * omega)
    assert psidot_lin == pytest.approx(0.1, rel=0.01)
    for rate, expect in ((0.02, -0.02 * d), (-0.05, 0.05 * d),
                         (0.5, -robot.tire.coulomb_coefficient / omega)):
        tire.reset(0.0)
        for i in range(200):                           # steady turning for 0.5 s
            tire.record(rate * i * h)
        heading = rate * 199 * h
        value = tire.torque(rate, omega, heading)
        t1 = tire.delay(omega)
        assert t1 == pytest.approx(p.footprint_length / (omega * robot.wheel.radius))
        assert tire.sideslip == pytest.approx(rate * t1, rel=1e-9)      # eq 3.4
        assert value == pytest.approx(expect, rel=1e-9)


def test_papadopoulos_tire_creeps_under_a_small_torque(robot, quiet_params):
    """Below the plateau a rolling tire does not stick: psidot = E/(D + f)."""
    params = quiet_params.replace(tire_model='papadopoulos', initial_wheel_speed=3.0)
    env = Environment(events=parse_disturbances('[{t: 0.0, kind: push, yaw_torque: 0.5, '
                                                'duration: 5.0}]'))
    options = PlantOptions(turntable_friction=False, output_filter=False,
                           prescribed_wheel_speed=True)
    plant = Plant(robot, params, 0, environment=env, options=options)
    for _ in range(6):         # 0.33 s: >> I/D = 13 ms, before roll (no controller) matters
        plant.step(0.0, 0.0)
    p = params
    d = (p.sideslip_coefficient * p.footprint_length / robot.wheel.radius
         + p.scrub_coefficient) / 3.0
    f = robot.drive.yaw_viscous_friction
    assert plant.truth().yaw_rate == pytest.approx(0.5 / (d + f), rel=0.02)
    assert not plant.truth().yaw_stuck


def test_default_tire_model_is_coulomb(plant_params):
    assert plant_params.tire_model == 'coulomb'
    assert plant_params.turntable_stall_model == 'symmetric'
    assert plant_params.turntable_high_spot_depth == 0.0


# --------------------------------------------------------------------- verdicts
def test_adc_and_actuator_saturation_times(robot, quiet_params):
    params = quiet_params.replace(initial_wheel_speed=6.0)
    plant = Plant(robot, params, 0, options=PlantOptions(prescribed_wheel_speed=True))
    assert plant.adc_saturated == (True, False)
    assert plant.measure().wheel_speed == robot.sensors.wheel_speed_limit
    truth = plant.truth()                     # published on /unicycle/truth
    assert truth.adc_wheel_saturated and not truth.adc_turntable_saturated
    for k in range(5):
        plant.step(10.0 if k < 3 else 0.0, 0.0)
    v = plant.verdicts()
    assert v.adc_wheel_saturation_time == pytest.approx(5 * plant.period_s)
    assert v.wheel_saturation_time == pytest.approx(3 * plant.period_s)
    assert v.turntable_saturation_time == 0.0 and v.adc_turntable_saturation_time == 0.0
    assert v.fall_time is None


def test_fall_and_overspeed_times(robot, quiet_params):
    plant = Plant(robot, quiet_params.replace(initial_wheel_speed=0.0), 0,
                  options=PlantOptions(turntable_friction=False, prescribed_wheel_speed=True))
    plant.reset(InitialCondition(roll=0.2))
    steps = 0
    while not plant.fallen:
        plant.step(0.0, robot.actuators.yaw_torque_limit)
        steps += 1
    assert plant.verdicts().fall_time == pytest.approx(steps * plant.period_s)
    spin = Plant(robot, quiet_params.replace(initial_wheel_speed=3.0), 0,
                 options=PlantOptions(turntable_friction=False, tire_friction=False,
                                      prescribed_wheel_speed=True))
    over = 0
    for _ in range(60):
        spin.step(0.0, robot.actuators.yaw_torque_limit)
        over += spin.truth().turntable_overspeed
    assert over > 0
    assert spin.verdicts().overspeed_time == pytest.approx(over * spin.period_s)


def test_reset_forgets_a_runtime_surface_switch(robot, quiet_params):
    plant = Plant(robot, quiet_params.replace(initial_wheel_speed=3.0), 0)
    for _ in range(20):
        plant.step(0.0, 0.0)
    plant.switch_surface('pebbled_paving')
    plant.step(0.0, 0.0)
    assert plant.truth().surface == 'pebbled_paving'
    plant.reset()
    for _ in range(40):                 # past the time of the old switch
        plant.step(0.0, 0.0)
    assert plant.truth().surface == quiet_params.surface
