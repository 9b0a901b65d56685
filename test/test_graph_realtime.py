"""Realtime mode: the graph on a steady 18.2 Hz wall clock, and the stale-command watchdog."""

import dataclasses
import math
import signal
import threading
import time

import pytest

from unicycle_analysis.bag_reader import read_bag
from unicycle_bringup.bench_realtime import pacing_from_run
from unicycle_bringup.graph_runner import run_graph
from unicycle_bringup.run_cli import default_params_files, graph_node_params, resolve_scenario
from unicycle_scenario.report import read_run_report

from graph_helpers import graph_env

pytestmark = pytest.mark.graph
DOMAIN = 64
DURATION = 6.0
PERIOD_NS = 54_945_055


def _run(tmp_path, on_started=None):
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=DURATION)
    params = graph_node_params(scenario, tmp_path, mode='realtime')
    start = time.monotonic()
    result = run_graph(default_params_files(), tmp_path, params, env=graph_env(DOMAIN),
                       timeout=120, on_started=on_started)
    return result, time.monotonic() - start


def test_realtime_run_completes_with_one_truth_per_period(tmp_path):
    # How well the wall clock is held (real-time factor, jitter, missed periods) depends on
    # the machine and its load: it is measured by unicycle_bringup.bench_realtime, not here.
    result, _ = _run(tmp_path)
    assert result.plant_exit == 0, result.message
    pacing = pacing_from_run(tmp_path)          # the plant reported its pacing figures
    assert pacing.missed_periods >= 0 and math.isfinite(pacing.jitter_p99_ms)
    truth = [m for m in read_bag(result.bag_dir).messages.get('/unicycle/truth', [])]
    assert abs(len(truth) - DURATION * 18.2) <= 2
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for _t, m in sorted(truth, key=lambda tm: tm[0])]
    assert all(b - a == PERIOD_NS for a, b in zip(stamps, stamps[1:])), stamps[:10]


def test_realtime_plant_holds_zero_torque_on_stale_commands(tmp_path):
    def kill_longitudinal(procs):
        def killer():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                report = read_run_report(tmp_path)      # the plant's own run report
                if report is not None and report.status != 'starting':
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
