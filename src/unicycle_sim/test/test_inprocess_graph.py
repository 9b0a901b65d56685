"""The in-process runner's step loop is derived from the graph (compute order, adapters)."""

import pytest

from unicycle_scenario.graph import DEFAULT_GRAPH, NodeSpec, build_graph
from unicycle_scenario.locate import default_params_files, find_scenario
from unicycle_scenario.spec import load_scenario
from unicycle_sim.inprocess import ADAPTERS, run_inprocess


def test_every_computing_node_of_the_default_graph_has_a_core_adapter():
    assert {n.name for n in DEFAULT_GRAPH.compute_order()} == set(ADAPTERS)


def test_a_computing_node_without_an_adapter_is_refused_by_name():
    extra = NodeSpec('mystery_node', 'unicycle_control', 'mystery',
                     inputs=('imu',))
    graph = build_graph(extra=(extra,))
    scenario = load_scenario(find_scenario('default'))
    with pytest.raises(ValueError, match='mystery_node'):
        run_inprocess(default_params_files(), scenario, graph=graph)
