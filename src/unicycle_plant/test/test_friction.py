"""Stick-slip friction: tire-floor stiction and the turntable dead band (ch 3, fig 3.6)."""

from __future__ import annotations

import numpy as np
import pytest

from unicycle_model import friction_laws as laws
from unicycle_model.lateral import lateral_coefficients
from unicycle_model.paramset import ParameterError
from unicycle_plant.friction import TireYawFriction, TurntableDriveFriction
from unicycle_plant.plant import InitialCondition, Plant, PlantOptions

OMEGA = 3.0


def tire_only() -> PlantOptions:
    return PlantOptions(tire_friction=True, turntable_friction=False, output_filter=False,
                        antialias_filter=False, prescribed_wheel_speed=True)


def turntable_only() -> PlantOptions:
    return PlantOptions(tire_friction=False, turntable_friction=True, output_filter=False,
                        antialias_filter=False, prescribed_wheel_speed=True)


def test_tire_levels_fall_with_wheel_speed(robot):
    tire = TireYawFriction(robot.tire)
    k = robot.tire.coulomb_coefficient          # tire part of the lumped 5.5/Omega (eq 3.124)
    assert tire.sliding_level(4.0) == pytest.approx(k / 4.0)
    assert tire.sliding_level(-2.0) == pytest.approx(k / 2.0)
    assert tire.sliding_level(0.0) == robot.tire.coulomb_max             # capped at rest
    assert tire.sliding_level(k / robot.tire.coulomb_max / 2) == robot.tire.coulomb_max
    assert tire.breakaway_level(4.0) == pytest.approx(robot.tire.stiction_ratio * k / 4.0)


def test_turntable_levels_are_fig_3_6(robot):
    drive = TurntableDriveFriction(robot.turntable_friction)
    assert drive.breakaway_level() == 2.5                                # +-2.5 N*m dead band
    assert drive.sliding_level() == robot.turntable_friction.coulomb
    bad = robot.turntable_friction.replace(coulomb=3.0)
    with pytest.raises(ParameterError, match=r'coulomb = 3\.0.*deadband = 2\.5'):
        TurntableDriveFriction(bad)


def test_plant_levels_are_the_shared_laws_bit_for_bit(robot):
    # the compensators' regressors use the same functions as this truth
    tire = TireYawFriction(robot.tire, scale=1.6)
    k, cmax = robot.tire.coulomb_coefficient, robot.tire.coulomb_max
    for w in np.linspace(-6.0, 6.0, 121):
        assert tire.sliding_level(w) == laws.capped_inverse_speed_level(k, cmax, w, 1.6)
    drive = TurntableDriveFriction(robot.turntable_friction, asymmetric=True, gear_ratio=25.0,
                                   high_spot_depth=0.5, high_spot_angle=0.3)
    d, c = robot.turntable_friction.deadband, robot.turntable_friction.coulomb
    for gamma in (-0.5, -0.1, 0.0, 0.2):
        for direction in (-1.0, 1.0):
            along = direction * (-25.0 * gamma) > 0.0
            f = (laws.stall_level(d, abs(25.0 * gamma) / 10.0, along) / d
                 * laws.high_spot_factor(1.0, 0.3, 0.5, 0.5))
            assert drive.levels(direction, gamma, 1.0) == (f * c, f * d)


def gain(robot) -> float:
    """Fraction of n_t*Gamma reaching a locked tire through a free turntable."""
    i_t = robot.turntable.inertia_z
    j_r = robot.drive.yaw_gear_ratio ** 2 * robot.drive.yaw_rotor_inertia
    return robot.drive.yaw_gear_ratio * i_t / (i_t + j_r)


def test_tire_stiction_holds_exactly_below_breakaway(robot, quiet_params):
    breakaway = TireYawFriction(robot.tire).breakaway_level(OMEGA)
    gamma = 0.9 * breakaway / gain(robot)           # 90 % of break-away on the tire
    plant = Plant(robot, quiet_params, 0, options=tire_only())
    plant.reset(InitialCondition(wheel_speed=OMEGA))
    for _ in range(40):
        plant.step(0.0, gamma)
        tr = plant.truth()
        assert tr.yaw_rate == 0.0 and tr.heading == 0.0 and tr.yaw_stuck
        assert tr.roll == 0.0 and tr.roll_rate == 0.0     # nothing reaches roll either
        assert tr.yaw_friction_torque == pytest.approx(-0.9 * breakaway, rel=1e-9)
    # the free (frictionless here) turntable spins up: n_t*Gamma on I_t + J_r
    inertia = (robot.turntable.inertia_z
               + robot.drive.yaw_gear_ratio ** 2 * robot.drive.yaw_rotor_inertia)
    assert tr.turntable_speed == pytest.approx(
        -robot.drive.yaw_gear_ratio * gamma * plant.t / inertia, rel=1e-9)


def test_tire_breaks_away_above_breakaway(robot, quiet_params):
    breakaway = TireYawFriction(robot.tire).breakaway_level(OMEGA)
    sliding = TireYawFriction(robot.tire).sliding_level(OMEGA)
    gamma = 1.1 * breakaway / gain(robot)
    plant = Plant(robot, quiet_params, 0, options=tire_only())
    plant.reset(InitialCondition(wheel_speed=OMEGA))
    plant.step(0.0, gamma)
    tr = plant.truth()
    assert tr.yaw_rate > 0.0 and not tr.yaw_stuck
    assert tr.yaw_friction_torque == pytest.approx(-sliding)   # sliding level, opposing


def test_tire_restick_is_exact_and_chatter_free(robot, quiet_params):
    """A yaw slide decelerated by friction ends in exact stiction, no sign flips."""
    plant = Plant(robot, quiet_params, 0, options=tire_only())
    plant.reset(InitialCondition(wheel_speed=OMEGA, yaw_rate=2.0))
    rates = []
    for _ in range(15):
        plant.step(0.0, 0.0)
        rates.append(plant.truth().yaw_rate)
    assert not plant.fallen
    rates = np.array(rates)
    stuck_from = int(np.argmax(rates == 0.0))
    assert rates[stuck_from] == 0.0 and stuck_from > 0
    assert np.all(rates[:stuck_from] > 0.0)          # monotone approach, never negative
    assert np.all(rates[stuck_from:] == 0.0)          # and then exactly stuck
    assert plant.stick_events == 1


def test_turntable_dead_band_swallows_small_torques(robot, quiet_params):
    """n_t*Gamma inside +-2.5 N*m: the turntable stays locked to the frame and the motor
    torque does nothing to yaw (no tire friction here: the frame would turn freely)."""
    gamma = 0.9 * 2.5 / robot.drive.yaw_gear_ratio
    plant = Plant(robot, quiet_params, 0, options=turntable_only())
    plant.reset(InitialCondition(wheel_speed=OMEGA))
    for sign in (1.0, -1.0):
        for _ in range(20):
            plant.step(0.0, sign * gamma)
            tr = plant.truth()
            assert tr.turntable_speed == 0.0 and tr.turntable_angle == 0.0
            assert tr.yaw_rate == 0.0 and tr.heading == 0.0
            assert tr.turntable_friction_torque == pytest.approx(sign * 0.9 * 2.5, rel=1e-12)


def test_turntable_spins_up_beyond_the_dead_band(robot, quiet_params):
    gamma = 1.2 * 2.5 / robot.drive.yaw_gear_ratio
    plant = Plant(robot, quiet_params, 0, options=turntable_only())
    plant.reset(InitialCondition(wheel_speed=OMEGA))
    speeds = []
    for _ in range(10):
        plant.step(0.0, gamma)
        speeds.append(plant.truth().turntable_speed)
    assert np.all(np.diff(speeds) < 0.0)              # spins up, against the frame
    assert plant.truth().yaw_rate > 0.0               # the frame gets the torque
    # sliding friction opposes the slip: on the turntable, +coulomb - viscous for speed < 0
    tr = plant.truth()
    assert tr.turntable_friction_torque == pytest.approx(
        robot.turntable_friction.coulomb - robot.drive.turntable_joint_damping
        * tr.turntable_speed)


def test_turntable_restick_is_exact(robot, quiet_params):
    gamma = 0.2
    plant = Plant(robot, quiet_params, 0, options=turntable_only())
    # at rest (Omega = 0) yaw does not couple into roll, so the robot stays upright while
    # the turntable coasts down against its sliding friction
    plant.reset(InitialCondition(wheel_speed=0.0))
    for _ in range(3):
        plant.step(0.0, gamma)
    assert plant.truth().turntable_speed < 0.0
    speeds = []
    for _ in range(80):
        plant.step(0.0, 0.0)
        speeds.append(plant.truth().turntable_speed)
    speeds = np.array(speeds)
    assert speeds[-1] == 0.0
    first = int(np.argmax(speeds == 0.0))
    assert np.all(speeds[:first] < 0.0) and np.all(speeds[first:] == 0.0)


def test_both_contacts_with_full_plant_options(robot, quiet_params):
    """Tire and turntable friction together, 50 Hz filter on: a torque inside the dead band
    moves nothing; one beyond dead band + tire break-away turns the robot."""
    options = PlantOptions(antialias_filter=False, prescribed_wheel_speed=True)
    plant = Plant(robot, quiet_params, 0, options=options)
    plant.reset(InitialCondition(wheel_speed=OMEGA))
    for _ in range(10):
        plant.step(0.0, 0.09)                      # 2.25 N*m at the turntable
    tr = plant.truth()
    assert tr.yaw_rate == 0.0 and tr.turntable_speed == 0.0 and tr.yaw_stuck
    plant.reset(InitialCondition(wheel_speed=OMEGA))
    for _ in range(3):
        plant.step(0.0, 0.25)                      # 6.25 N*m: both contacts slide
    tr = plant.truth()
    assert tr.yaw_rate > 0.0 and tr.turntable_speed < 0.0 and not tr.yaw_stuck


def test_stick_event_is_located_inside_the_substep(robot, quiet_params):
    """Omega = 0 (no roll coupling): m22 rdot = -c - f r has a closed-form stop; the heading
    where the tire sticks matches it, so the event is located, not rounded to a sub-step."""
    plant = Plant(robot, quiet_params, 0, options=tire_only())
    r0 = 1.5
    plant.reset(InitialCondition(wheel_speed=0.0, yaw_rate=r0))
    for _ in range(10):
        plant.step(0.0, 0.0)
    tr = plant.truth()
    assert tr.yaw_rate == 0.0 and tr.yaw_stuck
    m22, f = lateral_coefficients(robot).m22, robot.drive.yaw_viscous_friction
    c = robot.tire.coulomb_max
    t_stop = m22 / f * np.log((r0 + c / f) / (c / f))
    heading = m22 / f * (r0 + c / f) * (1.0 - np.exp(-f * t_stop / m22)) - c / f * t_stop
    assert t_stop % plant.substep > 1e-4               # the stop is inside a sub-step
    assert tr.heading == pytest.approx(heading, rel=1e-9)
