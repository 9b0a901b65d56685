"""Liveness in lockstep: a participant killed mid-run (kill -9) ends the run within 2 s,
status 3, named -- the recorder, which answers no step (it used to go unnoticed for the
20 s of Fast DDS's default lease and the run went on unrecorded), and a controller (it
used to be named by the 5 s stall timeout)."""

import pytest

from unicycle_bringup.graph_runner import GRAPH, run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import graph_env, kill_when_stepping

pytestmark = pytest.mark.graph
DOMAIN = 62


@pytest.mark.parametrize('victim', ['recorder', 'lateral_controller'])
def test_a_killed_participant_ends_a_lockstep_run_within_2_s_named(tmp_path, victim):
    scenario = resolve_scenario('default')
    # paced (40 s simulated in 10 s wall): unpaced, the graph runs the 729 steps in 1-2 s,
    # and the kill could come after the run had ended
    params = graph_node_params(scenario, tmp_path, record=True)
    params['_all']['graph'].update(pace=4.0, end_on_fall=False)
    marks: dict = {}
    result = run_graph(default_params_files(), tmp_path, params, nodes=list(GRAPH),
                       env=graph_env(DOMAIN), timeout=120,
                       on_started=kill_when_stepping(tmp_path, victim, marks))
    assert 'kill' in marks, 'the graph never started'
    report = result.report
    delay = marks.get('named', float('inf')) - marks['kill']
    print(f'{victim}: killed at step >= 20; run ended {delay:.3f} s after the kill '
          f'(plant exit {result.plant_exit}, status {report.status if report else None})')
    assert result.plant_exit == 3, result.message
    assert victim in result.died
    assert report is not None and report.status == 'stalled', report
    assert report.stalled == (victim,), report
    assert report.message.startswith('lockstep: participant(s) dead or hung'), report.message
    assert victim in report.message
    assert delay <= 2.0, marks
    assert 'wall-clock limit' not in result.message
