"""Parameter sets and params-file reading: bad input is refused with a clear message."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from unicycle_model.config import ConfigError, load_robot_params, node_parameters
from unicycle_model.params import RobotParams, WheelParams
from unicycle_model.paramset import ParameterError, flatten

ROBOT_YAML = Path(__file__).resolve().parents[3] / 'config' / 'robot.yaml'


def robot_tree() -> dict:
    return yaml.safe_load(ROBOT_YAML.read_text())['/**']['ros__parameters']['robot']


def test_robot_yaml_loads(robot):
    assert isinstance(robot, RobotParams)
    assert robot.wheel.radius == pytest.approx(0.2476617)
    assert robot.sample_period_s == pytest.approx(1 / 18.2)


def test_flat_and_nested_agree():
    tree = robot_tree()
    assert (RobotParams.from_mapping(flatten(tree), 'robot')
            == RobotParams.from_mapping(tree, 'robot'))


def test_missing_key_names_parameter_and_range():
    tree = robot_tree()
    del tree['wheel']['radius']
    with pytest.raises(ParameterError) as err:
        RobotParams.from_mapping(tree, 'robot')
    msg = str(err.value)
    assert 'robot.wheel.radius' in msg and '[0.05, 1.0] m' in msg


def test_out_of_range_names_parameter_value_and_range():
    tree = robot_tree()
    tree['wheel']['mass'] = 80.0
    with pytest.raises(ParameterError) as err:
        RobotParams.from_mapping(tree, 'robot')
    msg = str(err.value)
    assert 'robot.wheel.mass' in msg and '80.0' in msg and '[0.1, 50.0] kg' in msg


def test_wrong_type_names_parameter_value_and_range():
    with pytest.raises(ParameterError) as err:
        WheelParams.from_mapping({'radius': 'big', 'mass': 2.4, 'spin_inertia': 0.09,
                                  'diametral_inertia': 0.05}, 'robot.wheel')
    msg = str(err.value)
    assert 'robot.wheel.radius' in msg and "'big'" in msg and '[0.05, 1.0] m' in msg


def test_bool_is_not_a_number():
    tree = robot_tree()
    tree['gravity'] = True
    with pytest.raises(ParameterError, match='robot.gravity'):
        RobotParams.from_mapping(tree, 'robot')


def test_non_finite_refused():
    tree = robot_tree()
    tree['frame']['mass'] = float('nan')
    with pytest.raises(ParameterError, match='robot.frame.mass.*not finite'):
        RobotParams.from_mapping(tree, 'robot')


def test_unknown_key_rejected():
    tree = robot_tree()
    tree['wheel']['radious'] = 0.25
    with pytest.raises(ParameterError, match='unknown parameter.*robot.wheel.radious'):
        RobotParams.from_mapping(tree, 'robot')


def test_cross_field_geometry_check():
    tree = robot_tree()
    tree['turntable']['com_height'] = 0.4       # below the frame
    with pytest.raises(ParameterError, match='turntable.com_height'):
        RobotParams.from_mapping(tree, 'robot')


def test_config_error_names_file_and_parameter(tmp_path):
    doc = yaml.safe_load(ROBOT_YAML.read_text())
    doc['/**']['ros__parameters']['robot']['drive']['yaw_gear_ratio'] = 0.5
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError) as err:
        load_robot_params([bad])
    msg = str(err.value)
    assert str(bad) in msg and 'robot.drive.yaw_gear_ratio' in msg and '0.5' in msg


def test_malformed_yaml_names_file_and_line(tmp_path):
    bad = tmp_path / 'broken.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    robot: [1, 2\n')
    with pytest.raises(ConfigError, match='broken.yaml.*line'):
        load_robot_params([bad])


def test_later_file_overrides_and_node_patterns(tmp_path):
    override = tmp_path / 'override.yaml'
    override.write_text('/**/plant:\n  ros__parameters:\n    robot:\n      gravity: 9.8\n')
    assert node_parameters([ROBOT_YAML, override], '/unicycle/plant')['robot.gravity'] == 9.8
    assert node_parameters([ROBOT_YAML, override], '/unicycle/other')['robot.gravity'] == 9.81


# ---------------------------------------------------------------- string lists
from dataclasses import dataclass  # noqa: E402

from unicycle_model.paramset import STRING_LIST, ParamSet, param  # noqa: E402


@dataclass(frozen=True)
class _Lists(ParamSet):
    names: tuple[str, ...] = param('', doc='some names', source='test', default=())
    laws: tuple[str, ...] = param('', doc='laws', source='test', choices=('a', 'b'),
                                  default=('a',))


def test_string_list_from_a_yaml_list_is_a_tuple():
    doc = yaml.safe_load('names: [commander, recorder]\nlaws:\n  - b\n  - a\n')
    got = _Lists.from_mapping(doc, 'x')
    assert got.names == ('commander', 'recorder') and got.laws == ('b', 'a')
    assert _Lists.from_mapping({}, 'x') == _Lists(names=(), laws=('a',))
    assert _Lists(names=['p', 'q']).names == ('p', 'q')


def test_comma_separated_string_is_not_a_list():
    with pytest.raises(ParameterError) as err:
        _Lists.from_mapping({'names': 'commander,recorder'}, 'x')
    msg = str(err.value)
    assert 'x.names' in msg and "'commander,recorder'" in msg and 'list of strings' in msg


def test_string_list_item_type_and_choices_name_the_item():
    with pytest.raises(ParameterError, match=r'x\.names\[1\] = 3: expected a string'):
        _Lists.from_mapping({'names': ['a', 3]}, 'x')
    with pytest.raises(ParameterError, match=r"x\.laws\[0\] = 'c' is not allowed; expected one of"):
        _Lists.from_mapping({'laws': ['c']}, 'x')


def test_string_list_specs_and_flat_values():
    specs = {name: (ptype, default) for name, ptype, _spec, default in _Lists.specs('x')}
    assert specs == {'x.names': (STRING_LIST, ()), 'x.laws': (STRING_LIST, ('a',))}
    assert _Lists().to_flat('x') == {'x.names': (), 'x.laws': ('a',)}


def test_params_file_with_launch_ros_tuple_tag_reads_as_a_list(tmp_path):
    """launch_ros dumps a list from a launch file's parameter dict as ``!!python/tuple``;
    the pre-check of the params files must read it (as rcl does), not refuse start-up."""
    from unicycle_model.config import node_parameters
    f = tmp_path / 'launch_params.yaml'
    f.write_text('/**:\n  ros__parameters:\n    run.participants: !!python/tuple\n'
                 '    - commander\n    - recorder\n')
    assert node_parameters([f], '/unicycle/plant')['run.participants'] == ['commander',
                                                                            'recorder']


def test_read_yaml_parses_each_text_once_and_returns_fresh_copies(tmp_path):
    """Start-up speed: the in-process runner reads every params file once per node;
    a text is parsed once, an edited file again, and a caller's change never leaks."""
    from unicycle_model.config import read_yaml

    f = tmp_path / 'p.yaml'
    f.write_text('a: {b: [1, 2]}\n')
    first = read_yaml(f)
    first['a']['b'].append(3)
    assert read_yaml(f) == {'a': {'b': [1, 2]}}
    f.write_text('a: {b: [1, 9]}\n')              # same size, new text
    assert read_yaml(f) == {'a': {'b': [1, 9]}}
