"""Shared fixtures: robot and controller parameters from config/."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_control.params import load_lateral_params, load_longitudinal_params
from unicycle_model.config import load_robot_params

CONFIG_DIR = Path(__file__).resolve().parents[3] / 'config'
ROBOT_YAML = CONFIG_DIR / 'robot.yaml'
CONTROL_YAML = CONFIG_DIR / 'control.yaml'


@pytest.fixture(scope='session')
def robot():
    """Physical parameters (config/robot.yaml)."""
    return load_robot_params([ROBOT_YAML])


@pytest.fixture(scope='session')
def long_params():
    """``longitudinal.`` parameters (config/control.yaml)."""
    return load_longitudinal_params([CONTROL_YAML])


@pytest.fixture(scope='session')
def lat_params():
    """``lateral.`` parameters (config/control.yaml)."""
    return load_lateral_params([CONTROL_YAML])
