"""Realtime mode: the graph on a steady 18.2 Hz wall clock, and the stale-command watchdog."""

import dataclasses
import re
import signal
import threading
import time

import pytest
from graph_helpers import graph_env
from unicycle_analysis.bag_reader import read_bag
from unicycle_bringup.graph_runner import run_graph
from unicycle_bringup.run_cli import default_params_files, graph_node_params, resolve_scenario

pytestmark = pytest.mark.graph
DOMAIN = 64
DURATION = 6.0


def _run(tmp_path, on_started=None):
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=DURATION)
    params = graph_node_params(scenario, tmp_path, mode='realtime')
    start = time.monotonic()
    result = run_graph(default_params_files(), tmp_path, params, env=graph_env(DOMAIN),
                       timeout=120, on_started=on_started)
    return result, time.monotonic() - start


def test_realtime_run_holds_the_sample_rate(tmp_path):
    result, _ = _run(tmp_path)
    assert result.plant_exit == 0, result.message
    log = (tmp_path / 'logs' / 'plant.log').read_text(errors='replace')
    rtf = float(re.findall(r'real-time factor ([0-9.]+)', log)[-1])
    assert 0.9 < rtf < 1.1, log[-1000:]          # wall clock paced, not lockstep speed
    missed = int(re.findall(r'missed periods (\d+)', log)[-1])
    assert missed <= 2, log[-1000:]               # a loaded CI machine may miss one or two
    truth = [m for m in read_bag(result.bag_dir).messages.get('/unicycle/truth', [])]
    assert abs(len(truth) - DURATION * 18.2) <= 2


def test_realtime_plant_holds_zero_torque_on_stale_commands(tmp_path):
    def kill_longitudinal(procs):
        def killer():
            log = tmp_path / 'logs' / 'plant.log'
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                if log.is_file() and 'realtime started' in log.read_text(errors='replace'):
                    break
                time.sleep(0.05)
            time.sleep(1.0)
            procs['longitudinal_controller'].send_signal(signal.SIGKILL)
        threading.Thread(target=killer, daemon=True).start()

    result, _ = _run(tmp_path, on_started=kill_longitudinal)
    assert 'longitudinal_controller' in result.died
    diags = read_bag(result.bag_dir).messages.get('/diagnostics', [])
    texts = [s.message for _t, m in diags for s in m.status]
    assert any('wheel command stale' in t and 'zero torque' in t for t in texts), texts
