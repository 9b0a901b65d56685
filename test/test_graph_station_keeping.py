"""The hold mode through the node graph: the commander steers by its own dead reckoning.

The ``station_keeping`` scenario (shortened) over real DDS, every node its own process:
the commander's setpoints depend on the sensors it takes each step, yet the trajectory is
the in-process runner's bit for bit (lockstep determinism), the commander reports the
hold, and the heading setpoint is the figure-eight's, not the timeline's constant.
"""

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from unicycle_bringup.graph_runner import run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import load_scenario, resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from graph_helpers import bag_truth, graph_env, inprocess_truth

pytestmark = pytest.mark.graph
DOMAIN = 90
DURATION = 25.0     # s: a good part of the first half-figure


@pytest.fixture(scope='module')
def held(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('station')
    doc = yaml.safe_load(resolve_scenario('station_keeping').raw_text)
    doc['duration'] = DURATION
    path = tmp / 'station_keeping.yaml'
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    scenario = load_scenario(path)
    run_dir = tmp / 'run'
    result = run_graph(default_params_files(), run_dir, graph_node_params(scenario, run_dir),
                       env=graph_env(DOMAIN), timeout=300)
    return scenario, result


def _topic(bag_dir, topic, fields):
    with AnyReader([bag_dir]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [tuple(getattr(reader.deserialize(raw, c.msgtype), f) for f in fields)
                for c, _t, raw in reader.messages(connections=conns)]


def test_the_graph_holds_as_the_in_process_runner_does(held):
    scenario, result = held
    assert result.plant_exit == 0, (result.message, result.logs)
    graph = bag_truth(result.bag_dir)
    inproc = inprocess_truth(run_inprocess(default_params_files(), scenario))
    assert graph.shape == inproc.shape and graph.shape[0] > 400
    assert np.array_equal(graph, inproc)
    status = _topic(result.bag_dir, '/unicycle/commander/status', ('mode', 'source'))
    assert status and all(s == ('hold', 'timeline') for s in status)
    headings = np.array([h for (h,) in _topic(result.bag_dir, '/unicycle/setpoint',
                                              ('heading',))])
    # the figure turns right first (heading = axis + a cos(w t)): well off 0 by 25 s
    assert headings[0] == pytest.approx(0.0, abs=1e-3) and headings.min() < -0.5
    assert np.all(np.abs(np.diff(headings)) <= 0.35 / 18.2 * (1 + 1e-9))
