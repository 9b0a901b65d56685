"""config/control.yaml and the controller parameter sets refuse bad values clearly."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from unicycle_control.params import (
    LateralParams,
    LongitudinalParams,
    load_lateral_params,
    load_longitudinal_params,
)
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError

CONTROL_YAML = Path(__file__).resolve().parents[3] / 'config' / 'control.yaml'

LONG_KEY, LAT_KEY = '/**/longitudinal_controller', '/**/lateral_controller'


def tree(node: str, prefix: str) -> dict:
    return yaml.safe_load(CONTROL_YAML.read_text())[node]['ros__parameters'][prefix]


def test_control_yaml_loads(long_params, lat_params):
    assert long_params.lead_pole == 0.64           # eq 2.3
    assert lat_params.law == 'thesis_schedule'
    assert lat_params.design_min_speed == 0.5 and lat_params.design_max_speed == 10.0


def test_params_only_reach_their_node():
    with pytest.raises(ConfigError, match='missing parameter longitudinal'):
        load_longitudinal_params([CONTROL_YAML], '/unicycle/lateral_controller')


def test_missing_key():
    values = tree(LONG_KEY, 'longitudinal')
    del values['r_torque']
    with pytest.raises(ParameterError) as err:
        LongitudinalParams.from_mapping(values, 'longitudinal')
    assert 'longitudinal.r_torque' in str(err.value) and '1e-09' in str(err.value)


def test_out_of_range_names_value_and_range():
    values = tree(LAT_KEY, 'lateral')
    values['q_heading'] = -1.0
    with pytest.raises(ParameterError) as err:
        LateralParams.from_mapping(values, 'lateral')
    msg = str(err.value)
    assert 'lateral.q_heading' in msg and '-1.0' in msg and '[0.0, 1000000.0]' in msg


def test_wrong_type():
    values = tree(LAT_KEY, 'lateral')
    values['design_points'] = 20.5
    with pytest.raises(ParameterError, match=r'lateral.design_points = 20.5: expected an integer'):
        LateralParams.from_mapping(values, 'lateral')
    values = tree(LONG_KEY, 'longitudinal')
    values['reference_feedforward'] = 'yes'
    with pytest.raises(ParameterError, match='longitudinal.reference_feedforward'):
        LongitudinalParams.from_mapping(values, 'longitudinal')


def test_unknown_law_rejected():
    values = tree(LAT_KEY, 'lateral')
    values['law'] = 'fuzzy'
    with pytest.raises(ParameterError,
                       match="lateral.law = 'fuzzy' is not allowed.*thesis_schedule"):
        LateralParams.from_mapping(values, 'lateral')


def test_unknown_key_rejected():
    values = tree(LAT_KEY, 'lateral')
    values['q_headng'] = 1.0
    with pytest.raises(ParameterError, match='unknown parameter.*lateral.q_headng'):
        LateralParams.from_mapping(values, 'lateral')


def test_cross_field_checks():
    values = tree(LONG_KEY, 'longitudinal')
    values['lead_zero'] = 0.5                      # below the pole: a lag, not a lead
    with pytest.raises(ParameterError, match='lead_pole = 0.64 must be below lead_zero = 0.5'):
        LongitudinalParams.from_mapping(values, 'longitudinal')
    values = tree(LAT_KEY, 'lateral')
    values['schedule_min_speed'] = 6.0
    with pytest.raises(ParameterError, match='schedule_min_speed'):
        LateralParams.from_mapping(values, 'lateral')


def test_config_error_names_file(tmp_path):
    doc = yaml.safe_load(CONTROL_YAML.read_text())
    doc[LAT_KEY]['ros__parameters']['lateral']['fit_degree'] = 30
    bad = tmp_path / 'control.yaml'
    bad.write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError) as err:
        load_lateral_params([bad])
    assert str(bad) in str(err.value) and 'lateral.fit_degree = 30' in str(err.value)
