"""``Graph.expected_matches``: every edge of the topology at both ends (exact readiness)."""

from __future__ import annotations

from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, RECORDER, build_graph


def test_every_edge_is_expected_at_both_ends():
    need = DEFAULT_GRAPH.expected_matches()
    counts = DEFAULT_GRAPH.expected_endpoints()
    for spec in DEFAULT_GRAPH.all_nodes:
        for topic in spec.outputs:
            assert need[spec.name][('pub', topic)] == counts[topic][1]
        ins = spec.inputs if spec is not RECORDER else [
            t for t, (p, _s) in counts.items() if p]
        for topic in ins:
            assert need[spec.name][('sub', topic)] == counts[topic][0]
    # the recorder's reader of every graph topic, and the writers count the recorder
    assert need['recorder'][('sub', T.WHEEL_TORQUE_CMD)] == 1
    assert need['longitudinal_controller'][('pub', T.WHEEL_TORQUE_CMD)] == 2   # plant + rec
    # commander, 2 controllers, compensator, robot_state, recorder
    assert need['plant'][('pub', T.IMU)] == 6
    assert need['commander'][('sub', T.JOINT_STATES)] == 1
    assert need['robot_state'][('sub', T.TRUTH)] == 1
    assert need['robot_state'][('pub', T.TF)] == 1                 # the recorder


def test_without_the_recorder_no_one_waits_for_it():
    need = build_graph(record=False).expected_matches()
    assert 'recorder' not in need
    assert need['longitudinal_controller'][('pub', T.WHEEL_TORQUE_CMD)] == 1
    assert ('pub', T.COMMANDER_STATUS) not in need['commander']    # nobody listens


def test_only_the_named_nodes_count():
    need = DEFAULT_GRAPH.expected_matches(['plant', 'longitudinal_controller'])
    assert set(need) == {'plant', 'longitudinal_controller'}
    assert need['plant'][('pub', T.IMU)] == 1
    assert ('sub', T.SETPOINT) not in need['longitudinal_controller']   # no commander
