"""The scenario's ``parameters`` section: per-node overrides applied by both runners."""

from __future__ import annotations

import pytest
from unicycle_model.config import ConfigError
from unicycle_teleop.scenario import parse_scenario

BASE = """
duration: 2.0
seed: 3
initial:
  wheel_speed: 3.0
  roll_deg: 1.0
setpoints: []
criteria:
  no_fall: true
"""


def test_parameters_parse_flat_per_node():
    sc = parse_scenario(BASE + """
parameters:
  lateral_controller:
    lateral.law: feedback_lti
    lateral.heading_servo: false
  plant:
    plant.noise: false
""")
    assert sc.node_params == {'lateral_controller': {'lateral.law': 'feedback_lti',
                                                     'lateral.heading_servo': False},
                              'plant': {'plant.noise': False}}
    assert parse_scenario(BASE).node_params == {}


@pytest.mark.parametrize('section, match', [
    ('parameters: [1]', r'parameters'),
    ('parameters:\n  "bad node!": {a: 1}', r'parameters\.bad node!.*node names'),
    ('parameters:\n  lateral_controller: {"lateral law": x}', r'dotted identifiers'),
    ('parameters:\n  lateral_controller: {lateral.k: .nan}', r'lateral\.k.*finite'),
    ('parameters:\n  lateral_controller: {lateral.k: {a: 1}}', r'lateral\.k.*expected'),
])
def test_malformed_parameters_name_the_key(section, match):
    with pytest.raises(ConfigError, match=r'^s\.yaml: .*' + match):
        parse_scenario(BASE + section, source='s.yaml')


def test_both_runners_apply_the_overrides(tmp_path):
    from unicycle_bringup.inprocess import run_inprocess
    from unicycle_bringup.run_cli import default_params_files, graph_node_params
    sc = parse_scenario(BASE + """
parameters:
  lateral_controller:
    lateral.law: feedback_lti
""")
    graph = graph_node_params(sc, tmp_path, record=False)
    assert graph['lateral_controller'] == {'lateral': {'law': 'feedback_lti'}}
    assert graph['plant']['run']['duration'] == 2.0          # merged, not replaced
    run = run_inprocess(default_params_files(), sc)
    assert not run.fell and len(run.truth) > 30


def test_unknown_node_or_value_is_refused_by_the_runner(tmp_path):
    from unicycle_bringup.inprocess import run_inprocess
    from unicycle_bringup.run_cli import default_params_files, graph_node_params
    sc = parse_scenario(BASE + 'parameters:\n  lateral_controler: {lateral.law: x}\n')
    with pytest.raises(ConfigError, match='unknown node.*lateral_controler'):
        graph_node_params(sc, tmp_path, record=False)
    with pytest.raises(ConfigError, match='unknown node'):
        run_inprocess(default_params_files(), sc)
    bad = parse_scenario(BASE + 'parameters:\n  lateral_controller: {lateral.law: warp}\n')
    with pytest.raises(ConfigError, match="lateral.law.*'warp'"):
        run_inprocess(default_params_files(), bad)
