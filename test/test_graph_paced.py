"""``graph.pace``: a lockstep run paced at real time (so that an operator can drive a
deterministic, recorded run).  It steps no faster than the wall clock, and its trajectory
is still the lockstep one: bit for bit the in-process run's."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

from unicycle_bringup.graph_runner import run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from graph_helpers import bag_truth, graph_env, inprocess_truth

pytestmark = pytest.mark.graph
DOMAIN = 88
DURATION = 4.0


def test_paced_lockstep_is_real_time_and_bit_identical(tmp_path):
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=DURATION)
    params = graph_node_params(scenario, tmp_path)
    params['plant'].setdefault('graph', {})['pace'] = 1.0
    start = time.monotonic()
    result = run_graph(default_params_files(), tmp_path, params, env=graph_env(DOMAIN),
                       timeout=180)
    wall = time.monotonic() - start
    assert result.plant_exit == 0, result.message
    # stepping took at least the simulated time (start-up comes on top)
    assert wall >= DURATION
    assert result.real_time_factor <= 1.0 + 0.02, result.real_time_factor
    graph = bag_truth(result.bag_dir)
    inproc = inprocess_truth(run_inprocess(default_params_files(), scenario))
    assert graph.shape == inproc.shape and np.array_equal(graph, inproc)
