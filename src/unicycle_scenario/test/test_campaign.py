"""Campaign files: validation (file, key, problem named) and runs reproducible from the
campaign seed and the run index alone (numpy SeedSequence spawning)."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from unicycle_model.config import ConfigError
from unicycle_scenario.campaign import (
    METRICS,
    campaign_dir,
    load_campaign,
    parse_campaign,
    run_seed_sequence,
    run_spec,
    scenario_of,
)

BASE = """\
name: tiny
duration: 4.0
seed: 1
initial: {wheel_speed: 3.0, roll_deg: 1.0}
setpoints: []
criteria: {no_fall: true}
"""

CAMPAIGN = """\
name: c
base: tiny.yaml
seed: 7
runs: {runs}
metrics: [max_abs_roll_deg]
factors:
  - {{name: speed, target: initial.wheel_speed, uniform: [2.5, 3.5]}}
  - {{name: roll, target: initial.roll_deg, grid: [0.0, 4.0]}}
  - {{name: law, target: parameters.lateral_controller.lateral.law,
     choice: [thesis_schedule, lqr_schedule]}}
"""


def write(tmp_path: Path, text: str, name: str = 'c.yaml') -> Path:
    (tmp_path / 'tiny.yaml').write_text(BASE)
    p = tmp_path / name
    p.write_text(text)
    return p


def test_every_shipped_campaign_loads_and_its_runs_are_valid_scenarios():
    files = sorted(campaign_dir().glob('*.yaml'))
    assert {f.stem for f in files} >= {'surface_transitions', 'parking_lot', 'initial_roll',
                                       'push_envelope'}
    for f in files:
        c = load_campaign(f)
        for i in (0, c.runs - 1):
            run_spec(c, i)                                     # validated as a scenario
        assert all(m in METRICS for m in c.metrics)


def test_a_run_depends_only_on_the_campaign_seed_and_its_index(tmp_path):
    small = load_campaign(write(tmp_path, CAMPAIGN.format(runs=10)))
    large = load_campaign(write(tmp_path, CAMPAIGN.format(runs=1000), 'd.yaml'))
    forward = [run_spec(small, i) for i in range(10)]
    backward = [run_spec(large, i) for i in reversed(range(10))][::-1]
    for a, b in zip(forward, backward):
        assert a.seed == b.seed and a.factors == b.factors
    assert len({r.seed for r in forward}) == 10                 # seeds differ per run
    assert len({r.factors['speed'] for r in forward}) == 10
    # the run's seed sequence is SeedSequence(seed).spawn(n)[i], whatever n
    kids = np.random.SeedSequence(7).spawn(12)
    assert np.array_equal(kids[9].generate_state(4), run_seed_sequence(7, 9).generate_state(4))


def test_grid_factors_cycle_through_their_cells_and_random_factors_stay_in_range(tmp_path):
    c = load_campaign(write(tmp_path, CAMPAIGN.format(runs=8)))
    specs = [run_spec(c, i) for i in range(8)]
    assert [s.factors['roll'] for s in specs] == [0.0, 4.0] * 4
    assert all(2.5 <= s.factors['speed'] <= 3.5 for s in specs)
    sc = scenario_of(specs[3])
    assert sc.initial.roll == pytest.approx(math.radians(4.0))
    assert sc.initial.wheel_speed == specs[3].factors['speed']          # exactly
    assert sc.node_params['lateral_controller']['lateral.law'] == specs[3].factors['law']
    assert sc.seed == specs[3].seed and sc.name == 'c-00003'


def test_surface_pair_and_push_targets_build_the_switch_and_the_push(tmp_path):
    text = CAMPAIGN.format(runs=2).split('factors:')[0] + """factors:
  - {name: pair, target: surface.pair, choice: [pebbled_paving->rubber_mat]}
  - {name: t_switch, target: surface.transition_t, value: 2.0}
  - {name: force, target: push.force, value: 80.0}
  - {name: dir, target: push.direction_deg, value: 180.0}
  - {name: t_push, target: push.t, value: 1.0}
"""
    c = load_campaign(write(tmp_path, text))
    env = scenario_of(run_spec(c, 0), tmp_path / 'run.yaml').environment
    assert env.surface == 'pebbled_paving'
    assert [(s.t, s.surface) for s in env.switches] == [(2.0, 'rubber_mat')]
    (push,) = env.events
    assert push.lateral_force == pytest.approx(-80.0) and push.t == 1.0   # to the right
    assert abs(push.longitudinal_force) < 1e-6


@pytest.mark.parametrize('edit, expected', [
    (('runs: 8', 'runs: 7'), 'runs: 7 runs is not a multiple of the 2 grid cells'),
    (('seed: 7', 'seed: -1'), 'seed:'),
    (('metrics: [max_abs_roll_deg]', 'metrics: [roll]'), "metrics[0]: 'roll': expected one of"),
    (('uniform: [2.5, 3.5]', 'uniform: [3.5, 2.5]'), 'factors[0].uniform'),
    (('uniform: [2.5, 3.5]', 'uniform: [2.5, 3.5], grid: [1]'), 'give exactly one of'),
    (('target: initial.wheel_speed', 'target: surface.kind'), 'the surface targets are'),
    (('name: speed', 'name: seed'), 'is a column of the results already'),
    (('runs: 8', 'runs: 8\nrepeats: 2'), 'repeats: unknown key; allowed: name, description'),
    (('uniform: [2.5, 3.5]}', 'uniform: [2.5, 3.5], bin: 3}'),
     'factors[0].bin: unknown key; allowed: name, target'),
    (('uniform: [2.5, 3.5]', 'value: 9.0'), 'run 0 (speed=9.0, roll=0.0'),
    (('base: tiny.yaml', 'base: nowhere'), "base: 'nowhere'"),
    (('uniform: [2.5, 3.5]', 'uniform: [2.5, 9.0]'),
     'factors[0] (speed): the value 9.0 gives a bad scenario: initial.wheel_speed: 9 rad/s is '
     'outside the controllable range'),
    (('lateral_controller.lateral.law', 'lateral_controller.lateral.lw'),
     "factors[2] (law): the value 'thesis_schedule' gives a bad scenario: "
     'parameters.lateral_controller: unknown parameter(s) lateral.lw'),
])
def test_a_malformed_campaign_names_the_file_the_key_and_the_problem(tmp_path, edit, expected):
    text = CAMPAIGN.format(runs=8).replace(*edit)
    assert text != CAMPAIGN.format(runs=8)
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_campaign(path)
    assert str(path) in str(err.value)
    assert expected in str(err.value), str(err.value)


def test_a_bad_run_names_the_run_and_its_factor_values(tmp_path):
    text = CAMPAIGN.format(runs=8).replace('target: initial.roll_deg', 'target: duration')
    with pytest.raises(ConfigError) as err:
        load_campaign(write(tmp_path, text))
    assert 'run 0' in str(err.value) and 'roll=0.0' in str(err.value)
    assert 'duration' in str(err.value)


def test_run_scenario_text_is_a_scenario_file_that_round_trips(tmp_path):
    c = parse_campaign(write(tmp_path, CAMPAIGN.format(runs=2)).read_text(), 'c.yaml',
                       source_path=tmp_path / 'c.yaml')
    spec = run_spec(c, 1)
    doc = yaml.safe_load(spec.scenario_text)
    assert doc['initial']['wheel_speed'] == spec.factors['speed']
    assert spec.scenario_text.startswith('# run 1 of campaign c (seed 7)')


@pytest.mark.parametrize('extra, expected', [
    ('criteria: {after: push, recovered_roll_deg: 3.0, recovered_within_s: 4.0}',
     "criteria.after: 'push' needs a factor with target push.t"),
    ('criteria: {after: landing}', "criteria.after: 'landing': expected one of start, push"),
    ('criteria: {recovered_roll_deg: 3.0}',
     'recovered_roll_deg and recovered_within_s go together'),
    ('criteria: {recovered_roll_deg: -1.0, recovered_within_s: 4.0}',
     'criteria.recovered_roll_deg'),
    ('criteria: {max_heading: 30}', 'criteria.max_heading: unknown key'),
    ('envelope: {x: speed, y: force}', "envelope.y: 'force': expected a varied factor"),
    ('thesis: {source: ch 5, says: x, runs: 11, outcomes: {fell: 1}}',
     "thesis.outcomes: 'fell': expected one of pass"),
    ('thesis: {source: ch 5, says: x, runs: 11}', 'runs and outcomes go together'),
    ('thesis: {source: ch 5, says: x, band: {factor: roll, range: [8.0, 6.0]}}',
     'lo must not be above hi'),
])
def test_a_malformed_criteria_envelope_or_thesis_section_is_named(tmp_path, extra, expected):
    path = write(tmp_path, CAMPAIGN.format(runs=8).replace('factors:', extra + '\nfactors:'))
    with pytest.raises(ConfigError) as err:
        load_campaign(path)
    assert expected in str(err.value), str(err.value)


def test_criteria_judge_after_the_event_a_run_takes_from_its_factor(tmp_path):
    text = (CAMPAIGN.format(runs=8)
            .replace('factors:', 'criteria: {after: push, recovered_roll_deg: 3.0, '
                     'recovered_within_s: 4.0}\nthesis: {source: table 5.1, says: x, runs: 16, '
                     'outcomes: {fall: 3, spinup: 6, pass: 7}}\nfactors:')
            + '  - {name: t_push, target: push.t, uniform: [2.0, 3.0]}\n'
            + '  - {name: force, target: push.force, value: 80.0}\n')
    c = load_campaign(write(tmp_path, text))
    assert c.criteria.recovered_within_s == 4.0 and c.thesis.outcomes['spinup'] == 6
    for i in range(8):
        spec = run_spec(c, i)
        assert spec.event_time == spec.factors['t_push'] and 2.0 <= spec.event_time <= 3.0
    assert 'no later than 4 s after the push' in c.criteria.text()
