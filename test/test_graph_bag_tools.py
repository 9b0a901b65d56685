"""Bag replay for analysis on a bag of the real node graph (every node its own process).

One short graph run (6 s: a heading step and a sideways push) gives the bag; then
``redrive`` of every core and ``rerun`` must reproduce it bit for bit, and ``replay``
must deliver every recorded message, byte for byte, to a subscriber in another process
over DDS (also: a window of chosen topics, remapped, with ``/clock`` from the stamps;
stepping while paused through the ``~/step`` service).
"""

import math
import pickle
import subprocess
import sys
from pathlib import Path

import pytest
from rclpy.serialization import deserialize_message

from unicycle_analysis.messages import flatten, same_value
from unicycle_bag.bag_reader import read_raw
from unicycle_bag.recorder_node import message_class
from unicycle_bringup.graph_runner import find_executable, run_graph
from unicycle_model.timebase import period_ns
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import load_scenario
from unicycle_sim.redrive import NODES, redrive
from unicycle_sim.rerun import rerun

from graph_helpers import graph_env

pytestmark = pytest.mark.graph
DOMAIN = 97
HERE = Path(__file__).resolve().parent
SCENARIO = """
name: bagtools
description: short run with a heading step and a sideways push
duration: 6.0
seed: 3
initial: {wheel_speed: 3.3, heading_deg: 0.0, roll_deg: 0.0, pitch_deg: 0.0}
setpoints:
  - {t: 1.0, heading_deg: 15.0}
disturbances:
  - {t: 2.5, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.15}
criteria:
  no_fall: true
  settling_time: 1.0
"""
STEPS = math.ceil(6e9 / period_ns(18.2)) + 1
#: the topics every step publishes (others, e.g. operator inputs, may be empty)
SIMULATED = {f'/unicycle/{t}' for t in ('imu', 'joint_states', 'truth', 'setpoint',
                                        'wheel/torque_cmd', 'lateral/torque_gs',
                                        'turntable/torque_cmd', 'friction/state',
                                        'odom', 'markers')} | {'/clock', '/tf'}


@pytest.fixture(scope='module')
def graph_bag(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('graphbag')
    scen = tmp / 'bagtools.yaml'
    scen.write_text(SCENARIO, encoding='utf-8')
    scenario = load_scenario(scen)
    run_dir = tmp / 'run'
    result = run_graph(default_params_files(), run_dir, graph_node_params(scenario, run_dir),
                       env=graph_env(DOMAIN), timeout=300)
    assert result.plant_exit == 0, (result.message, result.logs)
    return result.bag_dir


@pytest.mark.parametrize('node', list(NODES))
def test_redrive_of_a_graph_bag_is_bit_identical(graph_bag, node):
    result = redrive(graph_bag, node)
    assert len(result.stamps_ns) == STEPS
    assert result.identical(), result.table()


def test_rerun_of_a_graph_bag_is_bit_identical(graph_bag, tmp_path):
    res = rerun(graph_bag, out=tmp_path / 'rerun')
    assert res.steps == STEPS
    assert res.divergence is None, str(res.divergence)


def _types(bag):
    raw = read_raw(bag)
    return raw, {name: t.type for name, t in raw.topics.items()}


def _listen(tmp, specs, steps=0, quiet=2.0, expect=0):
    out = tmp / f'got{len(list(tmp.iterdir()))}.pkl'
    args = [sys.executable, str(HERE / 'replay_child.py')]
    if steps:
        args += ['--steps', str(steps)]
    if expect:
        args += ['--expect', str(expect)]
    args += [str(out), str(quiet), *specs]
    child = subprocess.Popen(args, env=_env(), stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == 'listening'
    return child, out


def _env():
    import os
    env = dict(os.environ)
    env.update(graph_env(DOMAIN))
    return env


def _replay(bag, *opts, wait=True):
    args = [str(find_executable('unicycle_bag', 'replay')), str(bag), '--no-keys',
            '--wait-for-subscribers', '30', *opts]
    proc = subprocess.Popen(args, env=_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    if wait:
        out, _ = proc.communicate(timeout=120)
        assert proc.returncode == 0, out
    return proc


def _spec(name, type_name):
    latched = name.endswith('/setpoint') or name in ('/tf_static', '/robot_description')
    return f'{name}={type_name}' + (':transient_local' if latched else '')


def test_replay_delivers_every_message_byte_for_byte(graph_bag, tmp_path):
    raw, types = _types(graph_bag)
    topics = sorted(t for t in types if t != '/diagnostics')
    expect = sum(1 for t, _, _ in raw.messages if t in topics)
    child, out = _listen(tmp_path, [_spec(t, types[t]) for t in topics], expect=expect)
    _replay(graph_bag, '--rate', 'max', '--exclude', '/diagnostics')
    child.wait(timeout=660)         # the child ends at the bag's count (600 s at most)
    got = pickle.loads(out.read_bytes())
    for topic in topics:
        recorded = [d for t, _, d in raw.messages if t == topic]
        if topic in SIMULATED:
            assert len(recorded) >= STEPS - 1, topic
        assert got['messages'][topic] == recorded, topic
        # and as typed messages: what the subscriber's rclpy message holds, re-serialized
        # there with serialize_message, equals the file's message field by field (not byte
        # by byte: serialize_message leaves CDR padding bytes uninitialized)
        cls = message_class(types[topic])
        for mine, theirs in zip(recorded, got['typed'][topic], strict=True):
            a = list(flatten(deserialize_message(mine, cls)))
            b = list(flatten(deserialize_message(theirs, cls)))
            assert [k for k, _ in a] == [k for k, _ in b]
            assert all(same_value(x, y) for (_, x), (_, y) in zip(a, b)), topic


def test_replay_plays_a_window_of_chosen_topics_remapped_with_clock_from_the_stamps(
        graph_bag, tmp_path):
    raw, types = _types(graph_bag)
    child, out = _listen(tmp_path, ['/replayed/imu=sensor_msgs/msg/Imu',
                                    _spec('/unicycle/setpoint', types['/unicycle/setpoint']),
                                    '/clock=rosgraph_msgs/msg/Clock',
                                    '/unicycle/truth=unicycle_msgs/msg/PlantTruth'])
    _replay(graph_bag, '--rate', '2', '--start', '1.0', '--stop', '2.0', '--topics', 'imu',
            'setpoint', '--remap', 'imu:=/replayed/imu', '--clock')
    child.wait(timeout=120)
    got = pickle.loads(out.read_bytes())['messages']
    t0 = raw.messages[0][1]

    def window(topic):
        return [d for t, s, d in raw.messages if t == topic and 1e9 <= s - t0 <= 2e9]
    assert got['/replayed/imu'] == window('/unicycle/imu')
    assert got['/unicycle/setpoint'] == window('/unicycle/setpoint')
    assert got['/unicycle/truth'] == []            # not chosen
    stamps = {s for t, s, _ in raw.messages if t in ('/unicycle/imu', '/unicycle/setpoint')
              and 1e9 <= s - t0 <= 2e9}
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    clocks = [deserialize_message(d, Clock).clock for d in got['/clock']]
    assert [c.sec * 10**9 + c.nanosec for c in clocks] == sorted(stamps)


def test_replay_steps_while_paused(graph_bag, tmp_path):
    raw, types = _types(graph_bag)
    child, out = _listen(tmp_path, [_spec('/unicycle/imu', types['/unicycle/imu'])], steps=3)
    proc = _replay(graph_bag, '--paused', '--topics', 'imu', wait=False)
    try:
        child.wait(timeout=120)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    got = pickle.loads(out.read_bytes())['messages']['/unicycle/imu']
    recorded = [d for t, _, d in raw.messages if t == '/unicycle/imu']
    assert got == recorded[:3]


def test_rerun_through_the_graph_reproduces_a_graph_bag_and_links_its_parent(graph_bag,
                                                                            tmp_path):
    from unicycle_bag.bag_reader import read_run_metadata
    res = rerun(graph_bag, out=tmp_path / 'graph_rerun', graph=True,
                domain=int(graph_env(DOMAIN + 1)['ROS_DOMAIN_ID']))
    assert res.steps == STEPS
    assert res.divergence is None, str(res.divergence)
    meta = read_run_metadata(res.bag)
    assert meta['parent_bag'] == str(graph_bag.resolve())
    assert meta['runner'] == 'rerun (graph)'


def test_every_status_the_graph_publishes_carries_a_stamp(graph_bag):
    """No ``/diagnostics`` message of the graph (the recorder's own included, start-up
    statuses before the first step too) has header stamp 0, which ROS tools read as "no
    stamp": read back with rosbags."""
    from rosbags.highlevel import AnyReader

    unstamped, seen = [], set()
    with AnyReader([graph_bag]) as reader:
        conns = [c for c in reader.connections if c.topic == '/diagnostics']
        for conn, _log, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            names = tuple(s.name for s in msg.status)
            seen.update(names)
            if msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 0:
                unstamped.append((names, [s.message for s in msg.status]))
    assert '/unicycle/recorder' in seen and '/unicycle/plant' in seen, seen
    assert unstamped == []
