"""Scenario environment sections (surface, ground_map, disturbances): parsing, errors,
and the pass-through to the plant's parameters in-process and in the graph."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.environment import Environment, Push, Region, load_environment
from unicycle_plant.params import PlantParams
from unicycle_scenario.spec import load_scenario, parse_scenario

SCENARIO_DIR = Path(__file__).resolve().parents[3] / 'config' / 'scenarios'

BASE = """
duration: 20.0
seed: 3
initial:
  wheel_speed: 3.0
setpoints: []
criteria:
  no_fall: true
"""


def test_scenarios_without_sections_pass_nothing():
    for name in ('default', 'straight', 'speed_steps'):
        sc = load_scenario(SCENARIO_DIR / f'{name}.yaml')
        assert sc.plant_params == {} and sc.environment == Environment()


def test_shipped_environment_scenarios():
    st = load_scenario(SCENARIO_DIR / 'surface_transition.yaml')
    assert st.plant_params['surface'] == 'tile'
    assert st.plant_params['tire_pressure'] == 55.0
    assert st.environment.ground_map == (Region('rubber_mat', x_min=11.0),)
    assert 2.5 <= st.initial.wheel_speed <= 3.5            # ch 5: transitions at ~3 rad/s
    push = load_scenario(SCENARIO_DIR / 'push.yaml')
    events = push.environment.events
    assert isinstance(events[0], Push) and events[0].lateral_force == 60.0


def test_sections_round_trip_into_plant_params():
    sc = parse_scenario(BASE + """
surface:
  initial: wet_asphalt
  tire_pressure_psi: 40
  switches:
    - {t: 5.0, surface: dry_asphalt}
ground_map:
  - {surface: pebbled_paving, y_min: 1.0, y_max: 3.0}
disturbances:
  - {t: 2.0, kind: torque_loss, motor: yaw, fraction: 0.5, duration: 1.0}
  - {t: 4.0, kind: stuck_sensor, line: pitch}
""")
    p = sc.plant_params
    assert p['surface'] == 'wet_asphalt' and p['tire_pressure'] == 40.0
    env = sc.environment
    assert env.switches[0].surface == 'dry_asphalt'
    assert env.ground_map[0] == Region('pebbled_paving', y_min=1.0, y_max=3.0)
    assert len(env.events) == 2
    assert all(isinstance(v, (str, float)) for v in p.values())   # flat ROS parameters
    # the plant accepts them as they are
    PlantParams.from_mapping({'fidelity': 'linear', 'substep': 0.0025,
                              'substep_nonlinear': 0.0055, 'fall_angle': 0.35,
                              'turntable_overspeed_limit': 15.0, 'noise': True,
                              'initial_wheel_speed': 3.0, 'initial_heading': 0.0,
                              'initial_roll': 0.0, 'initial_pitch': 0.0,
                              'quantization_rate': 0.0, 'quantization_angle': 0.0,
                              'quantization_speed': 0.0, **p}, 'plant')


def test_surface_shorthand():
    assert parse_scenario(BASE + 'surface: rubber_mat\n').plant_params == {
        'surface': 'rubber_mat'}


@pytest.mark.parametrize('section, match', [
    ('surface: ice\n', r"surface.initial: 'ice' is not a surface"),
    ('surface: {tire_pressure_psi: 5}\n', r'surface.tire_pressure_psi: 5 psi must be >= 20'),
    ('surface: {switches: [{t: 30, surface: tile}]}\n',
     r'surface.switches\[0\].t: 30 s is not before the end'),
    ('surface: {colour: red}\n', r'surface.colour: unknown key'),
    ('ground_map: {surface: tile}\n', r'ground_map: expected a list'),
    ('ground_map: [{surface: tile, x_min: 3, x_max: 1}]\n',
     r'ground_map\[0\]: x_min = 3.0 must be below x_max = 1.0'),
    ('disturbances: [{t: 1, kind: torque_loss, motor: yaw, fraction: 2}]\n',
     r'disturbances\[0\].fraction = 2.0 is out of range \[0.0, 1.0\]'),
    ('disturbances: [{t: 25, kind: bias_step, line: roll, step: 0.01}]\n',
     r'disturbances\[0\].t: 25 s is not before the end of the scenario'),
    ('disturbances: [{t: 1, kind: push, duration: 0.1}]\n',
     r'disturbances\[0\]: a push needs a non-zero'),
])
def test_errors_name_the_file_and_key(section, match):
    with pytest.raises(ConfigError, match=r'^my\.yaml: ' + match):
        parse_scenario(BASE + section, source='my.yaml')


def test_both_runners_give_the_plant_the_same_values(tmp_path):
    """In-process (scenario_plant_params) and graph (graph_node_params) paths agree."""
    from unicycle_scenario.run_params import graph_node_params, scenario_plant_params
    sc = load_scenario(SCENARIO_DIR / 'push.yaml')
    inproc = scenario_plant_params(sc)
    graph = graph_node_params(sc, tmp_path, record=False)['plant']['plant']
    assert inproc == graph
    assert load_environment(inproc['environment_file']) == sc.environment
    assert inproc['initial_wheel_speed'] == 3.3


def test_environment_file_is_the_scenario_and_text_scenarios_have_none(tmp_path):
    from unicycle_scenario.run_params import scenario_plant_params
    st = load_scenario(SCENARIO_DIR / 'surface_transition.yaml')
    assert Path(scenario_plant_params(st)['environment_file']) == (
        SCENARIO_DIR / 'surface_transition.yaml').resolve()
    assert 'environment_file' not in scenario_plant_params(
        load_scenario(SCENARIO_DIR / 'default.yaml'))
    text = parse_scenario(BASE + 'ground_map: [{surface: tile, x_min: 1}]\n', 'txt')
    with pytest.raises(ValueError, match="scenario 'scenario' has a ground map"):
        scenario_plant_params(text)


def test_scenario_stays_hashable_and_comparable():
    a = load_scenario(SCENARIO_DIR / 'surface_transition.yaml')
    b = load_scenario(SCENARIO_DIR / 'surface_transition.yaml')
    assert a == b and hash(a) == hash(b)
