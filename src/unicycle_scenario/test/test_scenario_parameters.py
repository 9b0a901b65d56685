"""The scenario's ``parameters`` section: per-node overrides applied by both runners."""

from __future__ import annotations

import math

import pytest

from unicycle_model.config import ConfigError
from unicycle_scenario.spec import parse_scenario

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
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_sim.inprocess import run_inprocess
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
    plain = run_inprocess(default_params_files(), parse_scenario(BASE))
    assert run.gamma_gs[0] != plain.gamma_gs[0]          # the override changed the law


def test_parameters_section_wins_in_both_runners(tmp_path):
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_sim.inprocess import run_inprocess
    sc = parse_scenario(BASE + 'parameters:\n  plant: {plant.initial_wheel_speed: 2.0}\n')
    graph = graph_node_params(sc, tmp_path, record=False)
    assert graph['plant']['plant']['initial_wheel_speed'] == 2.0     # over initial: 3.0
    run = run_inprocess(default_params_files(), sc)
    assert run.truth[0].wheel_speed == 2.0


def test_unknown_node_or_value_is_refused_by_the_runner(tmp_path):
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_sim.inprocess import run_inprocess
    sc = parse_scenario(BASE + 'parameters:\n  lateral_controler: {lateral.law: x}\n')
    with pytest.raises(ConfigError, match='unknown node.*lateral_controler'):
        graph_node_params(sc, tmp_path, record=False)
    with pytest.raises(ConfigError, match='unknown node'):
        run_inprocess(default_params_files(), sc)
    typo = parse_scenario(BASE + 'parameters:\n  lateral_controller: {latral.law: x}\n')
    for call in (lambda: graph_node_params(typo, tmp_path, record=False),
                 lambda: run_inprocess(default_params_files(), typo)):
        with pytest.raises(ConfigError, match='unknown parameter.*latral.law'):
            call()
    bad = parse_scenario(BASE + 'parameters:\n  lateral_controller: {lateral.law: warp}\n')
    with pytest.raises(ConfigError, match="lateral.law.*'warp'"):
        run_inprocess(default_params_files(), bad)


# ---------------------------------------------------------------- speed_profile (ch 4)
def test_sinusoid_profile_takes_over_the_wheel_speed():
    sc = parse_scenario(BASE.replace('duration: 2.0', 'duration: 20.0') + """
speed_profile: {kind: sinusoid, t: 4.0, mean: 2.6, amplitude: 2.0, frequency_hz: 0.5}
""")
    tl = sc.timeline
    assert tl.at(3.9).wheel_speed == 3.0                        # initial until t
    assert tl.at(4.0).wheel_speed == pytest.approx(2.6)
    assert tl.at(4.5).wheel_speed == pytest.approx(4.6)          # quarter period at 0.5 Hz
    assert tl.at(5.5).wheel_speed == pytest.approx(0.6)
    assert (4.0, 20.0) in tl.unsettled_intervals(1.0, 20.0)    # never settles (clipped)


def test_sinusoid_with_a_phase_swings_through_zero():
    """Fore-aft oscillation: mean 0, from the crest (phase 90 deg), backward speeds."""
    sc = parse_scenario(BASE.replace('duration: 2.0', 'duration: 20.0') + """
speed_profile: {kind: sinusoid, t: 0.0, mean: 0.0, amplitude: 3.0, frequency_hz: 0.1,
                phase_deg: 90.0}
""")
    tl = sc.timeline
    assert tl.at(0.0).wheel_speed == pytest.approx(3.0)
    assert tl.at(2.5).wheel_speed == pytest.approx(0.0, abs=1e-12)
    assert tl.at(5.0).wheel_speed == pytest.approx(-3.0)


def test_first_order_profile_starts_from_the_current_setpoint():
    sc = parse_scenario(BASE.replace('duration: 2.0', 'duration: 20.0') + """
speed_profile: {kind: first_order, t: 2.0, target: 5.0, tau: 0.5}
""")
    tl = sc.timeline
    assert tl.at(2.0).wheel_speed == pytest.approx(3.0)
    assert tl.at(2.5).wheel_speed == pytest.approx(3.0 + 2.0 * (1 - math.exp(-1.0)))
    assert tl.at(19.0).wheel_speed == pytest.approx(5.0)
    assert (2.0, 2.0 + 5 * 0.5 + 1.0) in tl.unsettled_intervals(1.0, 20.0)


@pytest.mark.parametrize('section, match', [
    ('speed_profile: {kind: square, mean: 2}', r'speed_profile\.kind.*sinusoid'),
    ('speed_profile: {kind: sinusoid, mean: 2.0, amplitude: 8.0, frequency_hz: 0.5}',
     r'mean - amplitude.*controllable range'),
    ('speed_profile: {kind: first_order, target: 9.0, tau: 1.0}',
     r'speed_profile\.target.*controllable range'),
    ('speed_profile: {kind: first_order, target: 4.0, tau: 0.0}', r'speed_profile\.tau'),
    ('speed_profile: {kind: first_order, target: 4.0}', r'tau'),
])
def test_malformed_speed_profile_names_the_key(section, match):
    with pytest.raises(ConfigError, match=r'^s\.yaml: .*' + match):
        parse_scenario(BASE + section, source='s.yaml')


def test_profile_may_not_start_before_a_wheel_speed_change_ends():
    text = BASE.replace('setpoints: []', 'setpoints:\n  - {t: 1.0, wheel_speed: 4.0, ramp: 0.5}')
    with pytest.raises(ConfigError, match='speed_profile.*before the last wheel-speed change'):
        parse_scenario(text + 'speed_profile: {kind: first_order, t: 1.2, target: 2.0, '
                              'tau: 0.3}\n', source='s.yaml')


def test_graph_node_params_give_the_time_source_its_participants_as_a_list_and_its_report_file(
        tmp_path):
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.locate import find_scenario
    from unicycle_scenario.report import REPORT_FILE
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_scenario.spec import load_scenario

    scenario = load_scenario(find_scenario('default'))
    for record in (True, False):
        graph = build_graph(record=record)
        run = graph_node_params(scenario, tmp_path, record=record)[graph.time_source.name]['run']
        assert run['participants'] == graph.participants()
        assert ('recorder' in run['participants']) is record
        assert run['report_file'] == str(tmp_path / REPORT_FILE)


def test_each_run_gets_its_own_non_zero_run_id_for_every_node_and_the_bag(tmp_path):
    """Run id: one id per run, made by the one function that makes the run's
    parameters (runner, launch file): every node gets it as ``graph.run_id`` (the ``/**``
    section), the bag's run metadata records it; two runs never share one."""
    from unicycle_scenario.locate import find_scenario
    from unicycle_scenario.run_params import RUN_ID_MAX, graph_node_params, new_run_id
    from unicycle_scenario.spec import load_scenario

    scenario = load_scenario(find_scenario('default'))
    a = graph_node_params(scenario, tmp_path, mode='realtime')
    b = graph_node_params(scenario, tmp_path)
    ida, idb = a['_all']['graph']['run_id'], b['_all']['graph']['run_id']
    assert ida != idb and 1 <= ida <= RUN_ID_MAX and 1 <= idb <= RUN_ID_MAX
    assert a['_all']['graph']['mode'] == 'realtime' and 'mode' not in b['_all']['graph']
    assert f'run_id={ida}' in a['recorder']['recorder']['run_info']
    assert graph_node_params(scenario, tmp_path, run_id=5)['_all']['graph']['run_id'] == 5
    ids = {new_run_id() for _ in range(1000)}
    assert len(ids) == 1000 and min(ids) >= 1 and max(ids) <= RUN_ID_MAX == 2**63 - 1
    with pytest.raises(ValueError, match='run_id'):
        graph_node_params(scenario, tmp_path, run_id=2**63)
