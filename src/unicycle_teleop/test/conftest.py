"""Fixtures of the teleop tests: the shipped ``config/teleop.yaml`` parameter sets."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_model.config import load_paramset
from unicycle_model.setpoints import SetpointLimits
from unicycle_teleop.teleop_params import KeyboardParams, TeleopParams

CONFIG = Path(__file__).resolve().parents[3] / 'config'


@pytest.fixture(scope='session')
def teleop_params() -> TeleopParams:
    return load_paramset([CONFIG / 'teleop.yaml'], '/unicycle/commander', TeleopParams, 'teleop')


@pytest.fixture(scope='session')
def keyboard_params() -> KeyboardParams:
    return load_paramset([CONFIG / 'teleop.yaml'], '/unicycle/teleop_keyboard', KeyboardParams,
                         'keyboard')


@pytest.fixture(scope='session')
def limits() -> SetpointLimits:
    return load_paramset([CONFIG / 'graph.yaml'], '/unicycle/commander', SetpointLimits,
                         'setpoint_limits')
