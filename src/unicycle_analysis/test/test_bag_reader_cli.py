"""Reading bags written by rosbags' own writer; plot and the analyze command."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_analysis.cli import main as analyze_main
from unicycle_analysis.plot import plot_run
from unicycle_bag.bag_reader import BagReadError, load_run

from synthetic_runs import PERIOD_NS, SCENARIOS


def truth_fn(t):
    return {'roll': 0.02 * math.sin(math.pi * t),
            'heading': math.radians(20.0) if t >= 10.5 else 0.0,
            'wheel_speed': 3.3 if t < 25.5 else 4.5, 'turntable_speed': 2.0 * math.cos(t),
            'turntable_saturated': t < 0.5}


def setpoint_fn(t):
    return (3.3 if t < 25.0 else 4.5, math.radians(20.0) if t >= 10.0 else 0.0)


def test_load_run_aligns_topics_by_stamp(rosbags_bag_factory):
    bag = rosbags_bag_factory(n=200, truth_fn=truth_fn, setpoint_fn=setpoint_fn,
                              torque_fn=lambda t: 0.1 * t, setpoint_every=3)
    run = load_run(bag)
    assert run.steps == 200 and run.start_stamp_ns == 0
    assert run.period == pytest.approx(PERIOD_NS * 1e-9)
    k = np.arange(200)
    assert np.allclose(run.t, k * PERIOD_NS * 1e-9)
    assert np.allclose(run.truth['roll'], [0.02 * math.sin(math.pi * x) for x in run.t])
    assert run.truth['turntable_saturated'].dtype == bool
    assert run.truth['turntable_saturated'].sum() == np.count_nonzero(run.t < 0.5)
    # setpoint published every 3rd step: zero-order hold of the last one
    held_t = (k // 3) * 3 * PERIOD_NS * 1e-9
    assert np.allclose(run.setpoint_heading,
                       [math.radians(20.0) if x >= 10.0 else 0.0 for x in held_t])
    assert np.allclose(run.wheel_torque_cmd, 0.1 * run.t)
    assert np.all(np.isnan(run.turntable_torque_cmd))               # topic absent
    assert np.allclose(run.joints['wheel_speed'], run.truth['wheel_speed'] + 0.01)
    assert any('turntable/torque_cmd' in w for w in run.warnings)


def test_bag_without_truth_is_refused(rosbags_bag_factory, tmp_path):
    bag = rosbags_bag_factory(n=5, truth_fn=truth_fn, namespace='/other')
    with pytest.raises(BagReadError, match='no messages on /unicycle/truth'):
        load_run(bag)
    with pytest.raises(BagReadError, match='cannot read'):
        load_run(tmp_path / 'missing')


def test_plot_writes_a_png(rosbags_bag_factory, tmp_path):
    run = load_run(rosbags_bag_factory(n=60, truth_fn=truth_fn, setpoint_fn=setpoint_fn))
    out = plot_run(run, tmp_path / 'sub' / 'run.png', title='x')
    data = out.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 20_000


def test_analyze_command(rosbags_bag_factory, tmp_path, capsys):
    bag = rosbags_bag_factory(n=728, truth_fn=truth_fn, setpoint_fn=setpoint_fn,
                              torque_fn=lambda t: 0.0)
    png = tmp_path / 'out.png'
    status = analyze_main([str(bag), '--scenario', str(SCENARIOS / 'default.yaml'),
                           '--png', str(png)])
    out = capsys.readouterr().out
    assert status == 0, out
    assert 'PASS' in out and png.is_file()
    # without a scenario (none embedded by rosbags' writer): figures only, exit 0
    assert analyze_main([str(bag), '--no-png']) == 0
    assert 'no pass criteria' in capsys.readouterr().out
    # a failing scenario: exit 1, reason printed
    strict = tmp_path / 'strict.yaml'
    strict.write_text((SCENARIOS / 'default.yaml').read_text()
                      .replace('max_abs_roll_deg: 5.0', 'max_abs_roll_deg: 0.5'))
    assert analyze_main([str(bag), '--scenario', str(strict), '--no-png']) == 1
    assert 'max |roll|' in capsys.readouterr().out
    assert analyze_main([str(tmp_path / 'nothing'), '--no-png']) == 2
