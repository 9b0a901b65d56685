"""The bench's null graph over real DDS: the product's processes, topics and lockstep waits,
no computation (the plant repeats t_0, the controllers and the compensator send zeros)."""

import math

import pytest
from rosbags.highlevel import AnyReader

from unicycle_bench.null_nodes import null_graph
from unicycle_bringup.graph_runner import run_graph
from unicycle_model.timebase import period_ns
from unicycle_scenario.graph import build_graph
from unicycle_scenario.locate import default_params_files, find_scenario
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import load_scenario

from graph_helpers import graph_env

pytestmark = pytest.mark.graph
DOMAIN = 73
PERIOD = period_ns(18.2)


def test_the_null_graph_runs_the_whole_scenario_with_zero_commands(tmp_path):
    scenario = load_scenario(find_scenario('default'))
    graph = null_graph(build_graph(record=True))
    assert graph.time_source.executable == 'null_plant'
    assert {n.executable for n in graph.nodes} == {
        'null_longitudinal_controller', 'null_lateral_controller', 'null_friction_compensator'}
    run_dir = tmp_path / 'null'
    result = run_graph(default_params_files(), run_dir,
                       graph_node_params(scenario, run_dir, graph=graph), graph=graph,
                       env=graph_env(DOMAIN), timeout=300)
    assert result.plant_exit == 0, (result.message, result.logs)
    assert result.report is not None and result.report.finished
    steps = math.ceil(scenario.duration * 1e9 / PERIOD) + 1
    torques, rolls = [], set()
    with AnyReader([result.bag_dir]) as reader:
        for conn, _t, raw in reader.messages():
            if conn.topic in ('/unicycle/wheel/torque_cmd', '/unicycle/turntable/torque_cmd'):
                torques.append(reader.deserialize(raw, conn.msgtype).torque)
            elif conn.topic == '/unicycle/truth':
                rolls.add(reader.deserialize(raw, conn.msgtype).roll)
    assert len(torques) >= 2 * (steps - 1) and set(torques) == {0.0}
    assert len(rolls) == 1                      # the truth of t_0, every step
