"""Each chapter-4 lateral law through the node graph (one graph run per law).

The ``speed_changes`` scenario (fast speed ramps across the range) with the law chosen by
the scenario's ``parameters`` section.  Each run must stay up, and the graph's trajectory
must equal the in-process run of the same cores bit for bit -- so the lateral node really
runs the selected law, in lockstep, deterministically.  The scenario's own law
(feedback_lti) must also pass its criteria.
"""

import dataclasses
import math

import numpy as np
import pytest

from unicycle_analysis.metrics import compute_metrics
from unicycle_analysis.verdict import evaluate
from unicycle_bag.bag_reader import load_run
from unicycle_bringup.graph_runner import run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from graph_helpers import bag_truth, graph_env, inprocess_truth

pytestmark = pytest.mark.graph
DOMAIN = 65
LAWS = ('lqr_schedule', 'feedback_lti', 'feedback_linearized', 'lti_lqg')
_seen: dict[str, np.ndarray] = {}


@pytest.mark.parametrize('law', LAWS)
def test_law_runs_in_the_graph_as_in_process(law, tmp_path):
    base = resolve_scenario('speed_changes')
    scenario = dataclasses.replace(
        base, node_params={**base.node_params, 'lateral_controller': {'lateral.law': law}})
    result = run_graph(default_params_files(), tmp_path,
                       graph_node_params(scenario, tmp_path), env=graph_env(DOMAIN),
                       timeout=300)
    assert result.plant_exit == 0, (result.message, result.logs)
    assert not result.died
    graph = bag_truth(result.bag_dir)
    inproc = inprocess_truth(run_inprocess(default_params_files(), scenario))
    assert graph.shape == inproc.shape and graph.shape[0] > 500
    assert np.array_equal(graph, inproc)
    assert np.max(np.abs(graph[:, 1])) < 10.0 * math.pi / 180.0      # roll, no fall
    for other, traj in _seen.items():                                # the law matters
        assert not np.array_equal(traj, graph), f'{law} ran like {other}'
    _seen[law] = graph
    if law == base.node_params['lateral_controller']['lateral.law']:
        crit = scenario.criteria
        metrics = compute_metrics(load_run(result.bag_dir), crit.settling_time,
                                  scenario.timeline.unsettled_intervals(crit.settling_time,
                                                                        scenario.duration))
        verdict = evaluate(crit, metrics)
        assert verdict.passed, verdict
