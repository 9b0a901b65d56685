"""Runs never destroy each other: a newcomer on a stepping graph's ROS domain refuses
before any of its nodes joins, and runs given no domain take free ones.

Real runs over DDS; the bags are read back by rosbags: no message of one run is in the
other's bag (every message that carries a run id carries its own run's).
"""

import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from unicycle_bringup.graph_runner import DomainBusy, run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.report import read_run_report
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import REPO, graph_env, offset_domain

pytestmark = pytest.mark.graph
DOMAIN = 101


def _bag_run_ids(bag_dir: Path) -> tuple[dict[int, int], dict[str, int]]:
    """``run id -> messages carrying it`` and ``topic -> messages`` of a bag (rosbags)."""
    ids: dict[int, int] = {}
    topics: dict[str, int] = {}
    with AnyReader([bag_dir]) as reader:
        for conn, _t, raw in reader.messages():
            topics[conn.topic] = topics.get(conn.topic, 0) + 1
            msg = reader.deserialize(raw, conn.msgtype)
            if hasattr(msg, 'run_id'):
                ids[msg.run_id] = ids.get(msg.run_id, 0) + 1
    return ids, topics


def _run_cli(args: list[str], env: dict[str, str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-m', 'unicycle_bringup.run_cli', *args],
                            env=env, cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def test_a_newcomer_on_a_stepping_graph_s_domain_refuses_and_the_graph_goes_on(tmp_path):
    scenario = resolve_scenario('straight')
    params = graph_node_params(scenario, tmp_path / 'a', mode='lockstep')
    params['_all']['graph']['pace'] = 2.0          # 30 s simulated in 15 s wall
    run_id = params['_all']['graph']['run_id']
    env = graph_env(DOMAIN)
    out: dict = {}
    thread = threading.Thread(target=lambda: out.update(result=run_graph(
        default_params_files(), tmp_path / 'a', params, env=env, timeout=150)))
    thread.start()
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        report = read_run_report(tmp_path / 'a')
        if report is not None and report.status == 'stepping' and report.steps >= 20:
            break
        time.sleep(0.02)
    else:
        pytest.fail('run A never stepped')
    # the runner's API, and the newcomer as a user starts it: make run with the same
    # ROS_DOMAIN_ID
    with pytest.raises(DomainBusy, match=f'ROS_DOMAIN_ID {offset_domain(DOMAIN)} is in use'):
        run_graph(default_params_files(), tmp_path / 'c', params, env=env)
    t0 = time.monotonic()
    newcomer = _run_cli(['--scenario', 'straight', '--runs-dir', str(tmp_path / 'b')],
                        {**os.environ, **env})
    text = newcomer.communicate(timeout=120)[0]
    refused_after = time.monotonic() - t0
    report_while = read_run_report(tmp_path / 'a')
    thread.join(timeout=150)
    result = out['result']
    print(f'newcomer: exit {newcomer.returncode} after {refused_after:.2f} s; run A: plant '
          f'exit {result.plant_exit}, {result.report.steps if result.report else "?"} steps')
    assert newcomer.returncode == 2, text
    assert 'is in use by another run on this host' in text and 'refuses before any of its ' \
        'nodes joins' in text, text
    assert not (tmp_path / 'b').exists() or not any((tmp_path / 'b').iterdir())   # nothing
    assert not (tmp_path / 'c').exists()
    assert report_while.status == 'stepping', report_while    # A was stepping meanwhile
    assert result.plant_exit == 0, (result.message, result.report)
    assert result.report.status == 'complete'
    ids, topics = _bag_run_ids(result.bag_dir)
    print(f'run A bag: {topics}')
    assert ids == {run_id: ids[run_id]}, ids                  # only its own run's
    assert abs(topics['/unicycle/truth'] - scenario.duration * 18.2) <= 2


def test_two_runs_given_no_domain_take_two_free_ones_and_keep_their_bags_apart(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    procs = [_run_cli(['--scenario', 'straight', '--runs-dir', str(tmp_path / f'r{i}')], env)
             for i in range(2)]
    outs = [p.communicate(timeout=300)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    domains = [int(re.search(r'ROS_DOMAIN_ID=(\d+)', o).group(1)) for o in outs]
    assert domains[0] != domains[1], outs
    bags = [next((tmp_path / f'r{i}').iterdir()) / 'bag' for i in range(2)]
    seen = [_bag_run_ids(b) for b in bags]
    print(f'domains {domains}; run ids per bag {[s[0] for s in seen]}')
    (a,), (b,) = (s[0].keys() for s in seen)
    assert a != b and 0 not in (a, b)                 # each bag: its own run's only
    duration = resolve_scenario('straight').duration
    for _ids, topics in seen:
        assert abs(topics['/unicycle/truth'] - duration * 18.2) <= 2, topics
