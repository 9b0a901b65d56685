"""The default scenario through the node graph: every node its own process, real DDS.

Checks the verdict, the bag (read back with rosbags, an independent reader: every topic,
message counts, stamps on the lockstep grid), determinism of two runs with the same seed,
and that the in-process runner of the same cores gives the same trajectory.
"""

import math

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from unicycle_analysis.metrics import compute_metrics
from unicycle_analysis.verdict import evaluate
from unicycle_bag.bag_reader import load_run
from unicycle_bringup.graph_runner import run_graph
from unicycle_model.timebase import period_ns
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from graph_helpers import REPO, bag_truth, graph_env, inprocess_truth

pytestmark = pytest.mark.graph
DOMAIN = 61
PERIOD = period_ns(18.2)


def _run(tmp, name):
    scenario = resolve_scenario('default')
    run_dir = tmp / name
    result = run_graph(default_params_files(), run_dir, graph_node_params(scenario, run_dir),
                       env=graph_env(DOMAIN), timeout=300)
    return scenario, result


@pytest.fixture(scope='module')
def first(tmp_path_factory):
    return _run(tmp_path_factory.mktemp('graph'), 'first')


@pytest.fixture(scope='module')
def second(tmp_path_factory, first):
    return _run(tmp_path_factory.mktemp('graph'), 'second')


def _truth(bag_dir):
    return bag_truth(bag_dir)


def test_default_scenario_passes(first):
    scenario, result = first
    assert result.plant_exit == 0, (result.message, result.logs)
    assert not result.died
    run = load_run(result.bag_dir)
    crit = scenario.criteria
    metrics = compute_metrics(run, crit.settling_time,
                              scenario.timeline.unsettled_intervals(crit.settling_time,
                                                                    scenario.duration))
    verdict = evaluate(crit, metrics)
    assert verdict.passed, verdict
    assert not metrics.fell


def test_bag_holds_every_topic_with_expected_counts_and_stamps(first):
    scenario, result = first
    steps = math.ceil(scenario.duration * 1e9 / PERIOD) + 1   # k = 0 .. end
    counts, stamps = {}, {}
    with AnyReader([result.bag_dir]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        for conn, log_ns, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == '/robot_description':
                continue
            if conn.topic in ('/tf', '/tf_static'):       # each transform is stamped
                head = msg.transforms[0].header.stamp
                assert {(t.header.stamp.sec, t.header.stamp.nanosec)
                        for t in msg.transforms} == {(head.sec, head.nanosec)}
            elif conn.topic == '/unicycle/markers':
                head = msg.markers[0].header.stamp
            else:
                head = msg.clock if conn.topic == '/clock' else msg.header.stamp
            stamp = head.sec * 10**9 + head.nanosec
            if conn.topic in ('/tf', '/unicycle/markers'):   # logged at their stamps
                assert log_ns == stamp, conn.topic
            stamps.setdefault(conn.topic, []).append(stamp)
    expected_types = {
        '/clock': 'rosgraph_msgs/msg/Clock', '/unicycle/imu': 'sensor_msgs/msg/Imu',
        '/unicycle/joint_states': 'sensor_msgs/msg/JointState',
        '/unicycle/truth': 'unicycle_msgs/msg/PlantTruth',
        '/unicycle/setpoint': 'unicycle_msgs/msg/Setpoint',
        '/unicycle/wheel/torque_cmd': 'unicycle_msgs/msg/TorqueCommand',
        '/unicycle/lateral/torque_gs': 'unicycle_msgs/msg/TorqueCommand',
        '/unicycle/turntable/torque_cmd': 'unicycle_msgs/msg/TorqueCommand',
        '/unicycle/friction/state': 'unicycle_msgs/msg/FrictionState',
        '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
        '/robot_description': 'std_msgs/msg/String', '/tf': 'tf2_msgs/msg/TFMessage',
        '/tf_static': 'tf2_msgs/msg/TFMessage', '/unicycle/odom': 'nav_msgs/msg/Odometry',
        '/unicycle/markers': 'visualization_msgs/msg/MarkerArray'}
    for topic, msgtype in expected_types.items():
        assert topics.get(topic) == msgtype, topic
    grid = [k * PERIOD for k in range(steps)]
    for topic in ('/clock', '/unicycle/imu', '/unicycle/joint_states', '/unicycle/truth',
                  '/unicycle/wheel/torque_cmd', '/unicycle/lateral/torque_gs',
                  '/unicycle/turntable/torque_cmd', '/unicycle/friction/state',
                  '/tf', '/unicycle/odom', '/unicycle/markers'):
        assert counts[topic] == steps, topic
        assert stamps[topic] == grid, topic
    # the robot view's latched topics: once (stamped at the start)
    assert counts['/robot_description'] == counts['/tf_static'] == 1
    assert stamps['/tf_static'] == [0]
    # the commander answers t_k with the setpoints of t_k and t_{k+1}
    assert stamps['/unicycle/setpoint'] == [k * PERIOD for k in range(steps + 1)]
    assert counts['/diagnostics'] >= 1


def test_two_runs_with_the_same_seed_are_identical(first, second):
    a, b = _truth(first[1].bag_dir), _truth(second[1].bag_dir)
    assert a.shape == b.shape and a.shape[0] > 700
    assert np.array_equal(a, b)
    # each run has its own run id, which the digests leave out: every simulated
    # topic digests alike
    import importlib.util
    spec = importlib.util.spec_from_file_location('bag_digest', REPO / 'tools' / 'bag_digest.py')
    digest = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(digest)
    da, db = digest.digests(first[1].bag_dir), digest.digests(second[1].bag_dir)
    assert da == db
    latched = {'/robot_description', '/tf_static'}
    assert all(n > 700 for t, (n, _h) in da.items() if t not in latched), da
    assert all(da[t][0] == 1 for t in latched), da
    for topic in ('/tf', '/unicycle/odom', '/unicycle/markers'):   # the view digests too
        assert topic in da


def test_the_in_process_bag_carries_the_graph_bags_robot_view(first, tmp_path):
    """One source for the view's messages: ``make sim BAG=`` writes the same bytes on
    /robot_description, /tf, /tf_static, odom and markers as robot_state published in the
    graph run."""
    import importlib.util

    from unicycle_sim.recording import BagRecorder
    spec = importlib.util.spec_from_file_location('bag_digest', REPO / 'tools' / 'bag_digest.py')
    digest = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(digest)
    scenario, result = first
    timeline = scenario.timeline
    with BagRecorder(tmp_path / 'bag', default_params_files(), {'runner': 'test'},
                     lambda stamp: timeline.at(stamp * 1e-9)) as rec:
        run_inprocess(default_params_files(), scenario, observer=rec)
    view = ('/robot_description', '/tf', '/tf_static', 'odom', 'markers')
    inproc = digest.digests(tmp_path / 'bag', view)
    assert inproc == digest.digests(result.bag_dir, view)
    assert inproc['/unicycle/markers'][0] > 700


def test_in_process_run_gives_the_graph_trajectory(first):
    scenario, result = first
    graph = _truth(result.bag_dir)
    run = run_inprocess(default_params_files(), scenario)
    inproc = inprocess_truth(run)
    assert inproc.shape == graph.shape
    assert np.array_equal(inproc, graph)
