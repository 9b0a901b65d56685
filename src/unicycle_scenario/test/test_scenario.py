"""Scenario files: parsing, the setpoint timeline, and refusal of malformed files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.signals import Setpoint
from unicycle_scenario.locate import find_scenario, scenario_names
from unicycle_scenario.spec import default_setpoint_limits, load_scenario, parse_scenario
from unicycle_scenario.timeline import SetpointChange, SetpointTimeline

SCENARIO_DIR = Path(__file__).resolve().parents[3] / 'config' / 'scenarios'

GOOD = """
name: t1
duration: 40.0
seed: 7
initial:
  wheel_speed: 3.3
  heading_deg: 0.0
setpoints:
  - t: 10.0
    heading_deg: 20.0
  - t: 25.0
    wheel_speed: 4.5
  - t: 30.0
    wheel_speed: 2.5
    ramp: 4.0
criteria:
  settling_time: 6.0
  max_abs_roll_deg: 5.0
  max_heading_error: 0.1
  max_wheel_speed_error: 0.5
"""


def write(tmp_path: Path, text: str, name: str = 'sc.yaml') -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_every_shipped_scenario_loads():
    names = scenario_names(SCENARIO_DIR)
    assert {'default', 'straight', 'speed_steps'} <= set(names)
    for name in names:
        sc = load_scenario(find_scenario(name, SCENARIO_DIR))
        assert sc.name == name and sc.duration > 0
        assert sc.raw_text == (SCENARIO_DIR / f'{name}.yaml').read_text()


def test_default_scenario_balances_holds_speed_turns_and_changes_speed():
    sc = load_scenario(SCENARIO_DIR / 'default.yaml')
    assert sc.duration == 40.0
    assert sc.initial.wheel_speed == 3.3 and sc.initial.heading == 0.0
    assert sc.initial.roll == 0.0 and sc.initial.pitch == 0.0
    tl = sc.timeline
    assert tl.at(0.0) == Setpoint(3.3, 0.0)
    assert tl.at(9.99) == Setpoint(3.3, 0.0)
    assert tl.at(10.0).heading == pytest.approx(math.radians(20.0))   # right-continuous step
    assert tl.at(24.99).wheel_speed == 3.3
    assert tl.at(25.0).wheel_speed == 4.5 and 20 < sc.timeline.change_times[1] < 30
    assert tl.at(40.0) == Setpoint(4.5, pytest.approx(math.radians(20.0)))
    assert tl.change_times == (10.0, 25.0)
    c = sc.criteria
    assert c.no_fall and c.settling_time > 0
    assert c.max_abs_roll == pytest.approx(math.radians(5.0))
    assert c.max_heading_error == pytest.approx(math.radians(10.0))
    assert c.max_wheel_speed_error == 0.25


def test_ramp_is_linear_and_holds_after(tmp_path):
    sc = load_scenario(write(tmp_path, GOOD))
    tl = sc.timeline
    assert tl.at(30.0).wheel_speed == pytest.approx(4.5)
    assert tl.at(31.0).wheel_speed == pytest.approx(4.5 - 2.0 * 1.0 / 4.0)
    assert tl.at(32.0).wheel_speed == pytest.approx(3.5)
    assert tl.at(34.0).wheel_speed == pytest.approx(2.5)
    assert tl.at(39.0).wheel_speed == pytest.approx(2.5)
    assert tl.at(-1.0) == tl.at(0.0)                      # before the start: initial
    assert tl.change_intervals == ((10.0, 10.0), (25.0, 25.0), (30.0, 34.0))
    assert tl.unsettled_intervals(6.0) == ((0.0, 6.0), (10.0, 16.0), (25.0, 31.0),
                                           (30.0, 40.0))
    assert tl.unsettled_intervals(6.0, 38.0)[-1] == (30.0, 38.0)
    assert tl.unsettled_intervals(6.0, include_start=False)[0] == (10.0, 16.0)
    assert sc.criteria.max_heading_error == 0.1            # radians key kept as given


def test_ramps_of_different_setpoints_may_overlap():
    tl = SetpointTimeline(Setpoint(2.0, 0.0), (
        SetpointChange(1.0, ramp=4.0, wheel_speed=4.0),
        SetpointChange(2.0, ramp=2.0, heading=1.0)))
    assert tl.at(3.0) == Setpoint(pytest.approx(3.0), pytest.approx(0.5))
    with pytest.raises(ValueError):
        SetpointTimeline(Setpoint(2.0, 0.0), (SetpointChange(1.0, ramp=4.0, wheel_speed=4.0),
                                              SetpointChange(2.0, wheel_speed=3.0)))


def test_timeline_at_refuses_nan():
    # (its speed is not asserted here: timed tests flake on shared machines)
    sc = load_scenario(SCENARIO_DIR / 'speed_steps.yaml')
    with pytest.raises(ValueError):
        sc.timeline.at(float('nan'))


def test_parse_text_equals_load(tmp_path):
    path = write(tmp_path, GOOD)
    a, b = load_scenario(path), parse_scenario(GOOD, 'embedded')
    assert (a.timeline, a.criteria, a.initial, a.seed) == (b.timeline, b.criteria, b.initial,
                                                           b.seed)


def test_name_defaults_to_file_stem(tmp_path):
    sc = load_scenario(write(tmp_path, GOOD.replace('name: t1\n', ''), 'my_run.yaml'))
    assert sc.name == 'my_run'


BAD = [
    # (replace this, with that, message must contain these)
    ('seed: 7', 'seed: 7\ncolour: red', ['colour', 'unknown key']),
    ('duration: 40.0\n', '', ['duration', 'missing key']),
    ('duration: 40.0', 'duration: 0', ['duration', 'must be >']),
    ('duration: 40.0', 'duration: -3', ['duration', 'must be >']),
    ('duration: 40.0', 'duration: forty', ['duration', 'expected a number']),
    ('duration: 40.0', 'duration: .nan', ['duration', 'not a finite']),
    ('seed: 7', 'seed: 7.5', ['seed', 'integer']),
    ('seed: 7', 'seed: -1', ['seed']),
    ('wheel_speed: 3.3', 'wheel_speed: -6.0', ['initial.wheel_speed', 'controllable range']),
    ('wheel_speed: 4.5', 'wheel_speed: 6.0', ['setpoints[1].wheel_speed', '5.7']),
    ('wheel_speed: 4.5', 'wheel_speed: .inf', ['setpoints[1].wheel_speed', 'finite']),
    ('t: 25.0', 't: 5.0', ['setpoints[1].t', 'increase']),
    ('t: 25.0', 't: 10.0', ['setpoints[1].t', 'increase']),
    ('t: 30.0', 't: 45.0', ['setpoints[2].t', 'duration']),
    ('ramp: 4.0', 'ramp: 20.0', ['setpoints[2].ramp', 'after the end']),
    ('ramp: 4.0', 'ramp: -1.0', ['setpoints[2].ramp', '>= 0']),
    ('heading_deg: 20.0', 'heading_deg: 20.0\n    heading: 0.3', ['heading', 'not both']),
    ('heading_deg: 20.0', 'label: nothing', ['setpoints[0]', 'wheel_speed and/or heading']),
    ('heading_deg: 20.0', 'heading_deg: "20"', ['setpoints[0].heading_deg', 'expected a number']),
    ('  max_abs_roll_deg: 5.0', '  max_abs_roll_deg: -5.0', ['criteria.max_abs_roll_deg']),
    ('  settling_time: 6.0\n', '', ['criteria.settling_time', 'missing key']),
    ('  max_abs_roll_deg: 5.0', '  max_roll: 5.0', ['criteria.max_roll', 'unknown key']),
    ('initial:\n  wheel_speed: 3.3\n  heading_deg: 0.0', 'initial: 3.3',
     ['initial', 'expected a mapping']),
    ('name: t1', 'name: "my run!"', ['name', 'must match']),
    ('name: t1', 'name: [oops', ['not valid YAML']),
]


@pytest.mark.parametrize('old,new,expect', BAD)
def test_malformed_file_names_file_key_and_problem(tmp_path, old, new, expect):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert str(path) in msg
    for part in expect:
        assert part in msg, msg


def test_overlapping_ramp_of_same_setpoint_is_refused(tmp_path):
    text = GOOD.replace('  - t: 30.0\n    wheel_speed: 2.5\n    ramp: 4.0\n',
                        '  - t: 30.0\n    wheel_speed: 2.5\n    ramp: 4.0\n'
                        '  - t: 32.0\n    wheel_speed: 3.0\n')
    with pytest.raises(ConfigError, match=r'setpoints\[3\]\.t.*ramp ends'):
        load_scenario(write(tmp_path, text))


def test_unknown_scenario_lists_the_known_ones():
    with pytest.raises(ConfigError, match='default'):
        find_scenario('no_such_scenario', SCENARIO_DIR)


def test_limits_are_the_thesis_range_both_ways():
    limits = default_setpoint_limits()          # setpoint_limits.* of config/graph.yaml
    assert (limits.min_wheel_speed, limits.max_wheel_speed) == (-5.7, 5.7)
    assert limits.rest_wheel_speed == 0.0
