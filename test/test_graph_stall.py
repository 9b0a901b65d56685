"""Killing a controller mid-run: the plant names the stalled participant within its timeout."""

import re
import signal
import threading
import time

import pytest

from unicycle_bringup.graph_runner import GRAPH, run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.report import read_run_report
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import graph_env

pytestmark = pytest.mark.graph
DOMAIN = 62
STALL_TIMEOUT = 5.0   # the default of config/graph.yaml: start-up under load stays below it


def _wait_for_progress(run_dir, timeout, steps=20):
    """Until the time source's run report (rewritten about once a second while stepping)
    says the graph has made ``steps`` steps: killing a node before the graph is through
    its start-up (DDS matching can take seconds on a loaded machine) would stall it
    elsewhere first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        report = read_run_report(run_dir)
        if report is not None and (report.finished or report.steps >= steps):
            return True
        time.sleep(0.05)
    return False


def test_killed_lateral_controller_is_reported_by_name(tmp_path):
    scenario = resolve_scenario('default')
    nodes = [n for n in GRAPH if n.name != 'recorder']
    params = graph_node_params(scenario, tmp_path, record=False)
    # paced (40 s simulated in 8 s wall): unpaced, the graph now runs the 729 steps in
    # 1-2 s, and the run report that _wait_for_progress reads is rewritten about once a
    # second, so the kill could come after the run had ended (seen once: plant exit 0)
    params['_all']['graph'].update(stall_timeout=STALL_TIMEOUT, resend_after=0.3, pace=5.0)
    killed = {}

    def kill_mid_run(procs):
        def killer():
            if _wait_for_progress(tmp_path, 60):
                procs['lateral_controller'].send_signal(signal.SIGKILL)
                killed['at'] = time.monotonic()
        threading.Thread(target=killer, daemon=True).start()

    result = run_graph(default_params_files(), tmp_path, params, nodes=nodes,
                       env=graph_env(DOMAIN), timeout=120, on_started=kill_mid_run)
    assert 'at' in killed, 'the graph never started'
    assert result.plant_exit == 3, result.message
    assert 'lateral_controller' in result.died
    # the structured end report (run_report.yaml), not the log
    report = result.report
    assert report is not None and report.status == 'stalled', report
    assert 'lateral_controller' in report.stalled
    assert 'stalled participant(s): lateral_controller' in report.message
    assert 'friction_compensator waits for /unicycle/lateral/torque_gs' in report.message
    # the plant gave up on its own stall clock (no upper wall-clock bound here: how late
    # depends on the machine's load), not on the runner's 120 s limit
    idle = float(re.search(r'no progress for ([0-9.]+) s', report.message).group(1))
    assert idle >= STALL_TIMEOUT, report.message
    assert 'wall-clock limit' not in result.message
