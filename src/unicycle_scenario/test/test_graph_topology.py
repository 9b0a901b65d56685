"""The graph's topology as data: every consumer's view is derived from it."""

from __future__ import annotations

import pytest

from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, RECORDER, ROLES, NodeSpec, build_graph


def test_default_graph_is_the_data_flow_of_design_section_3():
    g = DEFAULT_GRAPH
    assert g.start_order[0] is RECORDER and g.start_order[-1] is g.time_source
    assert set(g.participants()) == set(g.names()) - {'plant'}
    assert g.step_inputs() == (T.WHEEL_TORQUE_CMD, T.TURNTABLE_TORQUE_CMD)
    order = [n.name for n in g.compute_order()]
    # each node after the publishers of its inputs
    assert order.index('lateral_controller') < order.index('friction_compensator')
    assert order.index('commander') < order.index('longitudinal_controller')
    assert [t for t, _, _ in g.recorded_topics()] == g.topics()
    assert T.DIAGNOSTICS in g.topics() and len(set(g.topics())) == len(g.topics())


def test_expected_endpoints_count_every_subscriber_the_recorder_included():
    ends = DEFAULT_GRAPH.expected_endpoints()
    # commander (the hold mode's dead reckoning), 2 controllers, compensator, robot_state,
    # recorder
    assert ends[T.IMU] == ends[T.JOINT_STATES] == (1, 6)
    assert ends[T.SETPOINT] == (1, 4)
    assert ends[T.TRUTH] == (1, 2)            # robot_state and recorder
    assert ends[T.TF] == ends[T.TF_STATIC] == ends[T.ROBOT_DESCRIPTION] == (1, 1)
    assert ends[T.LATERAL_TORQUE_GS] == (1, 2)
    assert ends[T.WHEEL_TORQUE_CMD] == (1, 2)   # plant and recorder
    assert ends[T.CLOCK] == (1, 2)            # commander and recorder
    assert T.DIAGNOSTICS not in ends
    # realtime too: the commander follows the time master's /clock (one start instant)
    assert DEFAULT_GRAPH.expected_endpoints(mode='realtime')[T.CLOCK] == (1, 2)
    # without the recorder and the lateral controller (a test graph)
    some = [n for n in DEFAULT_GRAPH.names() if n not in ('recorder', 'lateral_controller')]
    ends = DEFAULT_GRAPH.expected_endpoints(some)
    assert ends[T.IMU] == (1, 4) and ends[T.LATERAL_TORQUE_GS] == (0, 1)


def test_unknown_role_implementation_is_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match="commander = 'joystick': expected one of scenario"):
        build_graph(commander='joystick')


def test_an_input_without_publisher_is_refused():
    orphan = NodeSpec('x', 'p', 'x', inputs=('nowhere',))
    with pytest.raises(ValueError, match='node x: input nowhere has no publisher'):
        build_graph(extra=(orphan,))
    assert set(ROLES) == {'commander', 'time_source'}


def test_a_cycle_is_refused_in_the_compute_order():
    a = NodeSpec('a', 'p', 'a', inputs=('tb',), outputs=('ta',))
    b = NodeSpec('b', 'p', 'b', inputs=('ta',), outputs=('tb',))
    with pytest.raises(ValueError, match='cycle'):
        DEFAULT_GRAPH.__class__(DEFAULT_GRAPH.time_source, DEFAULT_GRAPH.commander,
                                (a, b)).compute_order()


def test_new_run_dir_is_fresh_even_twice_in_one_second(tmp_path):
    from unicycle_scenario.run_params import new_run_dir
    a, b = new_run_dir(tmp_path, 'default'), new_run_dir(tmp_path, 'default')
    assert a != b and a.is_dir() and b.is_dir() and a.name.startswith('default-')
