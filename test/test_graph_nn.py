"""``friction.method: nn`` through the node graph (eq 3.23, fig 3.8).

* the compensator node refuses to start on a missing or corrupt weights file, naming the
  file and the problem, with exit status 2;
* a graph run with the nn law (on-line learning on) equals the in-process run bit for bit,
  and ``friction/state`` carries the law's teacher and training error.
"""

import dataclasses
import os
import subprocess

import numpy as np
import pytest

from unicycle_bag.bag_reader import read_bag
from unicycle_bringup.graph_runner import find_executable, run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from graph_helpers import CONFIG, bag_truth, graph_env, inprocess_truth

pytestmark = pytest.mark.graph
DOMAIN = 67


def _compensator(params_files, env):
    exe = find_executable('unicycle_friction', 'friction_compensator')
    args = [a for f in params_files for a in ('--params-file', str(f))]
    return subprocess.run([str(exe), '--ros-args', '-r', '__ns:=/unicycle', *args],
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, **env})


@pytest.mark.parametrize('content, problem', [(None, 'cannot read the weights file'),
                                              ('format: other\n', 'missing key')])
def test_compensator_node_refuses_a_missing_or_corrupt_weights_file(tmp_path, content,
                                                                    problem):
    weights = tmp_path / 'weights.yaml'
    if content is not None:
        weights.write_text(content)
    nn = tmp_path / 'nn.yaml'
    nn.write_text('/**/friction_compensator:\n  ros__parameters:\n    friction:\n'
                  f'      method: nn\n      nn_weights_file: {weights}\n')
    files = [CONFIG / f for f in ('robot.yaml', 'graph.yaml', 'friction.yaml')] + [nn]
    proc = _compensator(files, graph_env(DOMAIN))
    assert proc.returncode == 2, proc.stderr
    assert 'start-up refused' in proc.stderr and str(weights) in proc.stderr
    assert problem in proc.stderr


def test_nn_law_runs_in_the_graph_as_in_process(tmp_path):
    base = resolve_scenario('push')
    scenario = dataclasses.replace(
        base, duration=12.0,
        node_params={**base.node_params,
                     'friction_compensator': {'friction.method': 'nn',
                                              'friction.nn_online_learning': True}})
    result = run_graph(default_params_files(), tmp_path, graph_node_params(scenario, tmp_path),
                       env=graph_env(DOMAIN), timeout=300)
    assert result.plant_exit == 0, (result.message, result.logs)
    assert not result.died
    graph = bag_truth(result.bag_dir)
    inproc = inprocess_truth(run_inprocess(default_params_files(), scenario))
    assert graph.shape == inproc.shape and graph.shape[0] > 200
    assert np.array_equal(graph, inproc)
    states = [m for _, m in read_bag(result.bag_dir, ['/unicycle/friction/state'])
              .messages['/unicycle/friction/state']]
    assert {s.method for s in states} == {'nn'}
    last = states[-1]
    names = list(last.parameter_names)
    assert names[0].startswith('teacher F eq 3.12') and len(last.parameters) == len(names)
    trained = last.parameters[names.index('samples trained [1]')]
    assert trained == len(states) - 1               # one step per sample from the second on
    assert np.isfinite(last.parameters[names.index(next(n for n in names if 'RMS' in n))])
