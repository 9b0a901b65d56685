"""Shared fixtures: the robot of config/robot.yaml, the plant of config/plant.yaml."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_model.config import load_robot_params
from unicycle_model.params import RobotParams
from unicycle_plant.params import PlantParams, load_plant_params
from unicycle_plant.plant import PlantOptions

CONFIG_DIR = Path(__file__).resolve().parents[3] / 'config'
ROBOT_YAML = CONFIG_DIR / 'robot.yaml'
PLANT_YAML = CONFIG_DIR / 'plant.yaml'

#: everything but the rigid body switched off, wheel speed prescribed
BARE = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=False,
                    antialias_filter=False, prescribed_wheel_speed=True)


@pytest.fixture(scope='session')
def bare() -> PlantOptions:
    """Plant options: friction and filters off, wheel speed prescribed."""
    return BARE


@pytest.fixture(scope='session')
def robot() -> RobotParams:
    """Physical parameters from ``config/robot.yaml``."""
    return load_robot_params([ROBOT_YAML])


@pytest.fixture(scope='session')
def plant_params() -> PlantParams:
    """Plant parameters from ``config/plant.yaml``."""
    return load_plant_params([PLANT_YAML])


@pytest.fixture(scope='session')
def quiet_params(plant_params: PlantParams) -> PlantParams:
    """``config/plant.yaml`` with the sensor noise off."""
    return plant_params.replace(noise=False)
