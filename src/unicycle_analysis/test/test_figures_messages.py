"""Figure sets, message flattening and units, the metrics comparison table (no bag, no ROS)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from unicycle_analysis.compare import metrics_table
from unicycle_analysis.figures import FIGURES, figure_names, friction_parameters, plot_figure
from unicycle_analysis.messages import definition_units, field_unit, flatten, same_value
from unicycle_analysis.metrics import compute_metrics

from synthetic_runs import make_run


def test_every_thesis_figure_set_draws_on_a_run_without_friction_state(tmp_path):
    run = make_run(n=200, roll=lambda t: 0.01 * math.sin(t),
                   wheel_speed=lambda t: 2.1 + 2.0 * math.sin(0.5 * 2 * math.pi * t))
    assert {'fig3_12', 'fig3_16', 'fig4_13', 'fig4_14a', 'fig4_15'} <= set(figure_names())
    gains = {'gain.K_roll': np.linspace(1.0, 2.0, 200)}
    for name in figure_names():
        path = plot_figure(run, name, tmp_path / f'{name}.png', extra=gains)
        assert path.stat().st_size > 10_000
    with pytest.raises(KeyError, match='unknown figure'):
        plot_figure(run, 'fig2_1', tmp_path / 'x.png')


def test_chapter_figures_share_their_panels_and_name_their_thesis_figure():
    assert FIGURES['fig3_13'].panels == FIGURES['fig3_16'].panels
    assert FIGURES['fig4_13'].panels == FIGURES['fig4_15'].panels
    assert FIGURES['fig3_16'].panels != FIGURES['fig4_15'].panels
    assert 'eq 3.114' in FIGURES['fig3_16'].thesis
    assert '0.8 Hz' in FIGURES['fig4_14a'].thesis


def test_friction_parameters_are_held_at_the_run_s_stamps():
    @dataclass
    class Msg:
        parameters: list[float] = field(default_factory=list)
        parameter_names: list[str] = field(default_factory=list)
    msgs = [(10, Msg([1.0], ['c'])), (30, Msg([2.0], ['c']))]
    out = friction_parameters(msgs, np.array([0, 10, 20, 30, 40]))
    assert np.array_equal(out['param.c'], [np.nan, 1.0, 1.0, 2.0, 2.0], equal_nan=True)


def test_flatten_gives_dotted_paths_and_one_column_per_array_element():
    @dataclass
    class Vec:
        x: float = 1.0
        y: float = 2.0

    @dataclass
    class Msg:
        v: Vec = field(default_factory=Vec)
        velocity: np.ndarray = field(default_factory=lambda: np.array([3.0, 4.0]))
        name: list[str] = field(default_factory=lambda: ['a', 'b'])
        flag: bool = True
    assert list(flatten(Msg())) == [('v.x', 1.0), ('v.y', 2.0), ('velocity[0]', 3.0),
                                    ('velocity[1]', 4.0), ('name[0]', 'a'), ('name[1]', 'b'),
                                    ('flag', True)]


def test_same_value_is_bitwise_for_floats():
    assert same_value(math.nan, math.nan)
    assert not same_value(0.0, -0.0)
    assert not same_value(1.0, math.nextafter(1.0, 2.0))
    assert same_value('a', 'a') and not same_value(1, 2)


def test_units_come_from_the_definition_comments_then_the_standard_messages():
    text = ('std_msgs/Header header\nfloat64 torque        # commanded torque [N*m, at the '
            'motor shaft]\nbool saturated   # true when clamped\nuint8 MODE=1  # [s]\n'
            '================\nMSG: std_msgs/Header\nfloat64 other # [m]\n')
    assert definition_units(text) == {'torque': 'N*m'}
    assert field_unit('unicycle_msgs/msg/TorqueCommand', 'torque', text) == 'N*m'
    assert field_unit('x/msg/Y', 'header.stamp.nanosec') == 'ns'
    assert field_unit('sensor_msgs/msg/Imu', 'angular_velocity.z') == 'rad/s'
    assert field_unit('sensor_msgs/msg/JointState', 'velocity[1]') == 'rad/s'


def test_the_metrics_table_puts_runs_side_by_side_with_deltas():
    a = compute_metrics(make_run(roll=lambda t: 0.01))
    b = compute_metrics(make_run(roll=lambda t: 0.03))
    text = metrics_table(['[0]', '[1]'], [a, b])
    row = next(line for line in text.splitlines() if line.startswith('max |roll|'))
    values = [float(v) for v in row.split()[-3:]]
    assert values == pytest.approx([0.01 * 180 / math.pi, 0.03 * 180 / math.pi,
                                    0.02 * 180 / math.pi], rel=1e-3)
