"""Fixtures of the robot view's tests: the shipped ``config/robot.yaml``."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_model.config import load_robot_params
from unicycle_model.params import RobotParams

CONFIG = Path(__file__).resolve().parents[3] / 'config'


@pytest.fixture(scope='session')
def robot() -> RobotParams:
    return load_robot_params([CONFIG / 'robot.yaml'])
