"""Recorder configuration: topic entries, run metadata, scalar parameters."""

from __future__ import annotations

import dataclasses

import pytest

from unicycle_bag.recorder_config import (
    RecorderParams,
    parse_run_info,
    parse_topic_entry,
    run_metadata,
)
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError


def test_topic_entries():
    e = parse_topic_entry('truth:unicycle_msgs/msg/PlantTruth')
    assert (e.name, e.type) == ('truth', 'unicycle_msgs/msg/PlantTruth')
    assert (e.qos.reliability, e.qos.durability, e.qos.depth) == ('reliable', 'volatile', 100)
    e = parse_topic_entry('setpoint:unicycle_msgs/Setpoint:transient_local')
    assert e.type == 'unicycle_msgs/msg/Setpoint'
    assert (e.qos.durability, e.qos.depth) == ('transient_local', 100)
    e = parse_topic_entry('/diagnostics:diagnostic_msgs/msg/DiagnosticArray:best_effort,depth=5')
    assert (e.name, e.qos.reliability, e.qos.depth) == ('/diagnostics', 'best_effort', 5)


@pytest.mark.parametrize('entry,part', [
    ('truth', 'expected "name:pkg/msg/Type"'),
    ('truth:Plant Truth', 'not a message type'),
    ('truth:unicycle_msgs/msg/PlantTruth:latched', "unknown QoS setting 'latched'"),
    ('truth:unicycle_msgs/msg/PlantTruth:depth=0', 'depth must be'),
])
def test_bad_topic_entries_name_the_parameter(entry, part):
    with pytest.raises(ConfigError) as err:
        parse_topic_entry(entry)
    assert 'recorder.topics' in str(err.value) and part in str(err.value)


def test_run_info_and_metadata_embed_exact_text(tmp_path):
    assert parse_run_info(['seed=1', 'note=a=b']) == {'seed': '1', 'note': 'a=b'}
    with pytest.raises(ConfigError, match='recorder.run_info'):
        parse_run_info(['noequals'])
    f = tmp_path / 'params.yaml'
    text = '# comment kept\n/**:\n  ros__parameters: {a: 1}\n'
    f.write_text(text)
    meta = run_metadata([f], {'seed': '7'}, ['/unicycle/truth x'])
    assert meta[f'file:{f.resolve()}'] == text
    assert meta['files'] == str(f.resolve()) and meta['seed'] == '7'
    assert 'created_utc' in meta and 'git_describe' in meta
    with pytest.raises(ConfigError, match='missing.yaml'):
        run_metadata([tmp_path / 'missing.yaml'])


def test_scalar_parameters_are_validated():
    p = RecorderParams.from_mapping({'output_dir': '/tmp/x'}, 'recorder')
    assert (p.chunk_size, p.reorder_window, p.compression) == (32768, 1.0, 'zstd')
    with pytest.raises(ParameterError, match='recorder.chunk_size'):
        RecorderParams.from_mapping({'output_dir': '/x', 'chunk_size': 10}, 'recorder')
    with pytest.raises(ParameterError, match='recorder.output_dir'):
        RecorderParams.from_mapping({}, 'recorder')
    with pytest.raises(ParameterError, match='compression'):
        RecorderParams.from_mapping({'output_dir': '/x', 'compression': 'gzip'}, 'recorder')
    assert p.max_hold == 15.0
    with pytest.raises(ParameterError, match='max_hold = 0.5 s: expected >= reorder_window'):
        RecorderParams.from_mapping({'output_dir': '/x', 'max_hold': 0.5}, 'recorder')


def test_the_recorded_topics_come_from_the_graph_with_the_qos_the_config_listed():
    """The derived list is the one config/graph.yaml used to spell out (every topic,
    keep_all, the setpoint transient-local) and the robot view's (the latched ones
transient-local), in the same order."""
    from unicycle_bag.recorder_config import RECORDER_QOS, graph_topic_entries, topic_entries
    from unicycle_scenario.graph import DEFAULT_GRAPH, QOS_CLASS

    assert set(RECORDER_QOS) == set(QOS_CLASS.values())
    listed = [
        '/clock:rosgraph_msgs/msg/Clock:keep_all',
        'imu:sensor_msgs/msg/Imu:keep_all',
        'joint_states:sensor_msgs/msg/JointState:keep_all',
        'truth:unicycle_msgs/msg/PlantTruth:keep_all',
        'setpoint:unicycle_msgs/msg/Setpoint:keep_all,transient_local',
        'commander/status:unicycle_msgs/msg/CommanderStatus:keep_all',
        'wheel/torque_cmd:unicycle_msgs/msg/TorqueCommand:keep_all',
        'lateral/torque_gs:unicycle_msgs/msg/TorqueCommand:keep_all',
        'turntable/torque_cmd:unicycle_msgs/msg/TorqueCommand:keep_all',
        'friction/state:unicycle_msgs/msg/FrictionState:keep_all',
        '/robot_description:std_msgs/msg/String:keep_all,transient_local',
        '/tf:tf2_msgs/msg/TFMessage:keep_all',
        '/tf_static:tf2_msgs/msg/TFMessage:keep_all,transient_local',
        'odom:nav_msgs/msg/Odometry:keep_all',
        'markers:visualization_msgs/msg/MarkerArray:keep_all',
        '/diagnostics:diagnostic_msgs/msg/DiagnosticArray:keep_all',
        'joy:sensor_msgs/msg/Joy:keep_all',
        'cmd_vel:geometry_msgs/msg/Twist:keep_all',
        'setpoint_in:unicycle_msgs/msg/Setpoint:keep_all',
    ]
    entries = graph_topic_entries(DEFAULT_GRAPH)
    assert [dataclasses.replace(e, paced=False) for e in entries] == \
        [parse_topic_entry(e) for e in listed]
    assert topic_entries([]) == entries
    # one message a step: every topic but the latched, the diagnostics and the operator ones
    assert [e.name for e in entries if not e.paced] == [
        '/robot_description', '/tf_static', '/diagnostics', 'joy', 'cmd_vel', 'setpoint_in']
    assert topic_entries(['truth:unicycle_msgs/msg/PlantTruth']) == \
        [parse_topic_entry('truth:unicycle_msgs/msg/PlantTruth')]


def test_the_run_report_is_found_in_the_status_that_carries_it():
    from unicycle_bag.recorder_config import run_report_text

    assert run_report_text([('plant: lockstep', {'steps': '3'})]) is None
    assert run_report_text([('lateral', {}), ('plant', {'run_report': 'status: complete\n'})]) \
        == 'status: complete\n'


def test_a_far_future_wall_clock_or_zero_stamp_is_logged_at_the_graph_s_clock():
    """A foreign stamp must not stretch the bag (1019 s, 57 years): a
    message stamped outside the current step's window is logged at the graph's clock; the
    run's own messages (the setpoint a step ahead, a late one) keep their stamps."""
    from unicycle_bag.recorder_node import LOG_WINDOW_AHEAD, LOG_WINDOW_BEHIND, log_time_ns
    p, now = 54_945_055, 1000 * 54_945_055
    assert log_time_ns(now, now) == now
    assert log_time_ns(now + p, now) == now + p                 # the setpoint of t_{k+1}
    assert log_time_ns(now - 3 * p, now) == now - 3 * p         # late
    assert log_time_ns(now - 100 * p, now) == now - 100 * p     # a stream's depth late
    assert log_time_ns(now + 20 * p, now) == now                # 20 steps ahead (1.1 s)
    assert log_time_ns(1_800_000_000 * 10**9, now) == now       # wall clock in lockstep
    assert log_time_ns(0, 1_800_000_000 * 10**9) == 1_800_000_000 * 10**9   # 0 in realtime
    assert log_time_ns(None, now) == now
    assert log_time_ns(now + LOG_WINDOW_AHEAD, now) == now + LOG_WINDOW_AHEAD
    assert log_time_ns(now - LOG_WINDOW_BEHIND - 1, now) == now
    # before the first /clock (lockstep): the node's clock, or lockstep's start at 0
    wall = 1_800_000_000 * 10**9
    assert log_time_ns(0, wall, (0,)) == 0 and log_time_ns(p, wall, (0,)) == p
    assert log_time_ns(wall + 10**12, wall, (0,)) == wall
