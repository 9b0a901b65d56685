"""unicycle_model.environment: the environment sections of a file, and the schema's errors."""

from __future__ import annotations

import math

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.environment import (
    Environment,
    Push,
    Region,
    StuckSensor,
    SurfaceSwitch,
    load_environment,
    parse_disturbances,
    parse_environment,
)
from unicycle_model.paramset import ParameterError


def test_load_environment_reads_the_sections_and_ignores_other_keys(tmp_path):
    path = tmp_path / 'env.yaml'
    path.write_text('duration: 3\nsetpoints: []\n'
                    'surface: {initial: rubber_mat, tire_pressure_psi: 40,'
                    ' switches: [{t: 2, surface: tile}]}\n'
                    'ground_map: [{surface: dry_asphalt, y_min: 1}]\n'
                    'disturbances: [{t: 1, kind: stuck_sensor, line: roll}]\n')
    env = load_environment(path)
    assert env == Environment((SurfaceSwitch(2.0, 'tile'),),
                              (Region('dry_asphalt', y_min=1.0),),
                              (StuckSensor(1.0, 'roll'),), 'rubber_mat', 40.0)
    assert env.has_lists and env.events[0].end == math.inf
    assert parse_environment({}) == Environment() and not Environment().has_lists
    assert hash(env) == hash(load_environment(path))


def test_file_errors_name_the_file_and_key(tmp_path):
    path = tmp_path / 'env.yaml'
    path.write_text('disturbances: [{t: 1, kind: push, duration: 0.1, yaw_torque: 10000.0}]\n')
    with pytest.raises(ConfigError, match=r'env\.yaml: disturbances\[0\]\.yaw_torque = '
                                          r'10000\.0 is out of range \[-1000\.0, 1000\.0\] N\*m'):
        load_environment(path)
    with pytest.raises(ConfigError, match=r'x\.yaml: surface\.switches: expected a list'):
        parse_environment({'surface': {'switches': 3}}, 'x.yaml')


def test_schema_is_strict_about_types():
    with pytest.raises(ParameterError, match=r"d\[0\]\.t = '1': expected a number in"):
        parse_disturbances([{'t': '1', 'kind': 'push', 'duration': 0.1, 'roll_torque': 1}], 'd')
    with pytest.raises(ParameterError, match=r'd\[0\]\.label = 3: expected a string'):
        parse_disturbances([{'t': 1, 'kind': 'push', 'duration': 0.1, 'roll_torque': 1,
                             'label': 3}], 'd')
    with pytest.raises(ParameterError, match=r'd\[0\]\.duration = True: expected a number'):
        parse_disturbances([{'t': 1, 'kind': 'push', 'duration': True, 'roll_torque': 1}], 'd')
    # labels do not make events differ
    a = parse_disturbances([{'t': 1, 'kind': 'push', 'duration': 0.1, 'roll_torque': 1,
                             'label': 'x'}])
    assert a == (Push(1.0, 0.1, roll_torque=1.0),)
