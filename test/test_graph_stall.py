"""Killing a controller mid-run: the plant names the stalled participant within its timeout."""

import re
import signal
import threading
import time

import pytest
from graph_helpers import graph_env
from unicycle_bringup.graph_runner import GRAPH, run_graph
from unicycle_bringup.run_cli import default_params_files, graph_node_params, resolve_scenario

pytestmark = pytest.mark.graph
DOMAIN = 62
STALL_TIMEOUT = 5.0   # the default of config/graph.yaml: start-up under load stays below it


def _wait_for(path, text, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.is_file() and text in path.read_text(errors='replace'):
            return True
        time.sleep(0.05)
    return False


def test_killed_lateral_controller_is_reported_by_name(tmp_path):
    scenario = resolve_scenario('default')
    nodes = [n for n in GRAPH if n.name != 'recorder']
    params = graph_node_params(scenario, tmp_path, record=False)
    params['_all'] = {'graph': {'stall_timeout': STALL_TIMEOUT, 'resend_after': 0.3}}
    killed = {}

    def kill_mid_run(procs):
        def killer():
            log = tmp_path / 'logs' / 'plant.log'
            if _wait_for(log, 'lockstep started', 60):
                time.sleep(1.0)  # mid-run
                procs['lateral_controller'].send_signal(signal.SIGKILL)
                killed['at'] = time.monotonic()
        threading.Thread(target=killer, daemon=True).start()

    result = run_graph(default_params_files(), tmp_path, params, nodes=nodes,
                       env=graph_env(DOMAIN), timeout=120, on_started=kill_mid_run)
    ended = time.monotonic()
    assert 'at' in killed, 'the graph never started'
    assert result.plant_exit == 3, result.message
    assert 'lateral_controller' in result.died
    log = (tmp_path / 'logs' / 'plant.log').read_text(errors='replace')
    report = [line for line in log.splitlines() if 'lockstep stalled' in line]
    assert report, log[-2000:]
    assert 'stalled participant(s): lateral_controller' in report[-1]
    assert 'friction_compensator waits for /unicycle/lateral/torque_gs' in report[-1]
    # the plant's own stall clock: it gave up after the stall timeout, not much later
    # (its check timer runs every few tenths of a second; slack for a loaded machine)
    idle = float(re.search(r'no progress for ([0-9.]+) s', report[-1]).group(1))
    assert STALL_TIMEOUT <= idle < STALL_TIMEOUT + 3.0, report[-1]
    # the plant detected the stall itself, long before the runner's own 120 s timeout
    # (a loose wall-clock bound: process shutdown on a shared machine takes seconds)
    assert ended - killed['at'] < 60.0
