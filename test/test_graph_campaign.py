"""A campaign's runs re-run in the full node graph over DDS give the in-process results bit
for bit (``campaign --record-failures --graph-check``): the campaign stands for the graph,
and every failure gets a bag.  Two 3 s runs."""

import pytest

from unicycle_analysis.campaign_report import read_rows
from unicycle_bag.bag_reader import load_run
from unicycle_experiments.campaign_cli import main

from graph_helpers import offset_domain

pytestmark = pytest.mark.graph
DOMAIN = 71

BASE = """\
name: tiny
duration: 3.0
seed: 1
initial: {wheel_speed: 3.0, roll_deg: 2.0}
setpoints: []
criteria: {no_fall: true, max_abs_roll_deg: 4.0}
"""
CAMPAIGN = """\
name: tiny_graph
base: tiny.yaml
seed: 9
runs: 2
failure: [criteria]
metrics: [max_abs_roll_deg]
factors:
  - {name: speed, target: initial.wheel_speed, uniform: [2.5, 3.5]}
  - {name: roll0_deg, target: initial.roll_deg, grid: [1.0, 12.0]}
  - {name: push_force, target: push.force, value: 40.0}
  - {name: push_t, target: push.t, value: 1.0}
"""


def test_failures_recorded_and_sampled_runs_in_the_graph_equal_the_campaign(tmp_path, capsys):
    (tmp_path / 'tiny.yaml').write_text(BASE)
    path = tmp_path / 'tiny_graph.yaml'
    path.write_text(CAMPAIGN)
    out = tmp_path / 'out'
    status = main([str(path), '--out', str(out), '--workers', '1', '--record-failures',
                   '--graph-check', '1', '--no-plots', '--domain-id',
                   str(offset_domain(DOMAIN))])
    err = capsys.readouterr().err
    assert status == 0, err
    rows = {r['index']: r for r in read_rows(out / 'results.csv')}
    assert rows[0]['outcome'] == 'pass' and rows[1]['outcome'] == 'criteria'
    assert 'run 1: graph = campaign (criteria)' in err               # the failure, recorded
    bag = out / 'failures' / 'run_00001' / 'bag'
    run = load_run(bag)
    assert run.steps == 56 and abs(run.truth['roll'][0]) > 0.2      # 12 deg at the start
    assert 'differs' not in err and 'did not complete' not in err
