"""Plant assembly: time base, determinism, fall and over-speed, parameter errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_model.signals import all_finite
from unicycle_model.timebase import period_ns
from unicycle_plant.params import PlantParams, load_plant_params
from unicycle_plant.plant import InitialCondition, Plant, PlantOptions

PLANT_YAML = Path(__file__).resolve().parents[3] / 'config' / 'plant.yaml'


def run(plant: Plant, steps: int = 60) -> tuple[list, list]:
    """Drive with a torque pattern crossing both dead bands; record measure and truth."""
    measurements, truths = [plant.measure()], [plant.truth()]
    for k in range(steps):
        plant.step(0.02 * math.sin(0.3 * k), 0.2 * math.sin(0.5 * k))
        measurements.append(plant.measure())
        truths.append(plant.truth())
    return measurements, truths


def test_config_file_loads(plant_params):
    assert plant_params.fidelity == 'linear' and plant_params.surface == 'tile'
    assert 0.0 < plant_params.substep <= 0.02


def test_time_base(robot, plant_params):
    plant = Plant(robot, plant_params, 0)
    assert plant.k == 0 and plant.t == 0.0
    assert plant.period_s == 54_945_055e-9               # lockstep integer-ns grid
    assert plant.substeps * plant.substep == pytest.approx(plant.period_s, rel=1e-15)
    assert plant.substep <= plant_params.substep
    for _ in range(3):
        plant.step(0.0, 0.0)
    assert plant.k == 3 and plant.stamp_ns == 3 * 54_945_055
    assert plant.t == 3 * period_ns(18.2) / 1e9


def test_initial_condition_from_parameters(robot, plant_params):
    params = plant_params.replace(initial_wheel_speed=2.5, initial_heading=0.3,
                                  initial_roll=0.01, initial_pitch=-0.02)
    tr = Plant(robot, params, 0).truth()
    assert (tr.wheel_speed, tr.heading, tr.roll, tr.pitch) == (2.5, 0.3, 0.01, -0.02)
    assert tr.yaw_rate == 0.0 and tr.yaw_stuck and tr.surface == 'tile'


def test_same_seed_same_trajectory_different_seed_different_noise(robot, plant_params):
    options = PlantOptions(prescribed_wheel_speed=True)
    a = Plant(robot, plant_params, 42, options=options)
    b = Plant(robot, plant_params, 42, options=options)
    c = Plant(robot, plant_params, 43, options=options)
    ma, ta = run(a)
    mb, tb = run(b)
    mc, tc = run(c)
    assert ma == mb and ta == tb
    assert all(x != y for x, y in zip(ma, mc))          # every sample's noise differs
    assert [t.roll for t in ta] == [t.roll for t in tc]   # the physics does not
    a.reset()                                            # reset restarts the noise stream
    assert run(a) == (ma, ta)
    a.reset(seed=43)
    assert run(a)[0] == mc


def test_open_loop_falls_and_fallen_latches(robot, plant_params):
    plant = Plant(robot, plant_params, 0)
    plant.reset(InitialCondition(wheel_speed=3.0, roll=0.02))
    history = []
    for _ in range(60):
        plant.step(0.0, 0.0)
        history.append(plant.truth().fallen)
        assert all_finite(plant.truth()) and all_finite(plant.measure())
    assert history[-1] and not history[0]
    first = history.index(True)
    assert all(history[first:])                         # latched
    tr = plant.truth()
    assert max(abs(tr.roll), abs(tr.pitch)) > plant_params.fall_angle
    assert plant.fallen
    plant.reset(InitialCondition(wheel_speed=3.0))
    assert not plant.fallen


def test_turntable_overspeed_flag(robot, quiet_params):
    params = quiet_params.replace(turntable_overspeed_limit=3.0)
    plant = Plant(robot, params, 0, options=PlantOptions(prescribed_wheel_speed=True))
    plant.reset(InitialCondition(wheel_speed=0.0))   # tire holds the frame at rest
    assert not plant.truth().turntable_overspeed
    flags = []
    for _ in range(40):
        plant.step(0.0, 0.15)
        tr = plant.truth()
        assert tr.turntable_overspeed == (abs(tr.turntable_speed) > 3.0)
        flags.append(tr.turntable_overspeed)
    assert not flags[0] and flags[-1]


def test_out_of_range_parameters_are_refused_with_name_value_range(plant_params):
    flat = plant_params.to_flat()
    with pytest.raises(ParameterError, match=r'plant\.substep = 0\.5 is out of range '
                                             r'\[0\.0001, 0\.02\] s'):
        PlantParams.from_mapping({**flat, 'substep': 0.5}, 'plant')
    with pytest.raises(ParameterError, match=r"plant\.fidelity = 'quantum' is not allowed; "
                                             r"expected one of 'linear'"):
        PlantParams.from_mapping({**flat, 'fidelity': 'quantum'}, 'plant')
    with pytest.raises(ParameterError, match=r"plant\.surface = 'ice'"):
        PlantParams.from_mapping({**flat, 'surface': 'ice'}, 'plant')
    with pytest.raises(ParameterError, match=r'plant\.noise = 1: expected true or false'):
        PlantParams.from_mapping({**flat, 'noise': 1}, 'plant')
    with pytest.raises(ParameterError, match=r'initial_roll = 0\.5 is out of range.*fall_angle'):
        PlantParams.from_mapping({**flat, 'initial_roll': 0.5}, 'plant')
    missing = dict(flat)
    del missing['fall_angle']
    with pytest.raises(ParameterError, match=r'missing parameter plant\.fall_angle'):
        PlantParams.from_mapping(missing, 'plant')


def test_bad_yaml_value_names_the_file(tmp_path):
    text = PLANT_YAML.read_text().replace('fall_angle: 0.35', 'fall_angle: 3.0')
    bad = tmp_path / 'plant.yaml'
    bad.write_text(text)
    with pytest.raises(ConfigError, match=r'plant\.yaml: .*plant\.fall_angle = 3\.0 is out of '
                                          r'range \[0\.05, 1\.5\] rad'):
        load_plant_params([bad])


def test_bad_seed_and_initial_condition(robot, plant_params):
    with pytest.raises(ParameterError, match='seed'):
        Plant(robot, plant_params, -1)
    plant = Plant(robot, plant_params, 0)
    with pytest.raises(ParameterError, match=r'initial condition roll = 0\.4 is out of range'):
        plant.reset(InitialCondition(roll=0.4))
    with pytest.raises(ParameterError, match=r'wheel_speed = nan'):
        plant.reset(InitialCondition(wheel_speed=math.nan))
    with pytest.raises(ParameterError, match=r'plant\.substep'):
        Plant(robot.replace(sensors=robot.sensors.replace(sample_rate=100.0)),
              plant_params.replace(substep=0.015), 0)
