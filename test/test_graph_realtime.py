"""Realtime mode over real DDS: the graph on a steady 18.2 Hz wall clock.

* one start instant: the commander follows the time master's ``/clock``, so ``default``
  passes its own criteria in realtime (the heading step lands at 10 s of the plant's
  timeline, not seconds early);
* header stamps are ROS time (the nodes' clock) on the k·period grid;
* a participant killed with SIGKILL is named within 2 s and the run ends with exit 3.
"""

import dataclasses
import math
import time

import pytest

from unicycle_analysis.metrics import compute_metrics
from unicycle_analysis.verdict import evaluate
from unicycle_bag.bag_reader import load_run, read_bag
from unicycle_bench.bench_realtime import pacing_from_run
from unicycle_bringup.graph_runner import run_graph
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import graph_env, kill_when_stepping

pytestmark = pytest.mark.graph
DOMAIN = 64
PERIOD_NS = 54_945_055


def _run(tmp_path, name, duration, on_started=None, end_on_fall=True):
    scenario = dataclasses.replace(resolve_scenario(name), duration=duration)
    params = graph_node_params(scenario, tmp_path, mode='realtime')
    params['plant']['run']['end_on_fall'] = end_on_fall
    result = run_graph(default_params_files(), tmp_path, params, env=graph_env(DOMAIN),
                       timeout=120, on_started=on_started)
    return scenario, result


def test_realtime_default_passes_its_criteria_with_ros_time_stamps(tmp_path):
    # 17 s: the heading step at 10 s and 6 s of settling after it are judged.  How well
    # the wall clock is held is measured by unicycle_bench.bench_realtime, not here.
    wall0 = time.time_ns()
    scenario, result = _run(tmp_path, 'default', 17.0)
    assert result.plant_exit == 0, (result.message, result.logs)
    pacing = pacing_from_run(tmp_path)
    assert pacing.missed_periods >= 0 and math.isfinite(pacing.jitter_p99_ms)
    run = load_run(result.bag_dir)
    crit = scenario.criteria
    metrics = compute_metrics(run, crit.settling_time,
                              scenario.timeline.unsettled_intervals(crit.settling_time,
                                                                    scenario.duration))
    verdict = evaluate(crit, metrics)
    assert verdict.passed, verdict
    truth = read_bag(result.bag_dir).messages['/unicycle/truth']
    stamps = sorted(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _t, m in truth)
    assert abs(len(stamps) - 17.0 * 18.2) <= 2
    assert all(b - a == PERIOD_NS for a, b in zip(stamps, stamps[1:])), stamps[:10]
    assert stamps[0] % PERIOD_NS == 0                       # on the grid
    assert wall0 < stamps[0] < time.time_ns()               # ROS time, not k * period
    setpoints = read_bag(result.bag_dir).messages['/unicycle/setpoint']
    sp_stamps = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _t, m in setpoints}
    assert stamps[0] in sp_stamps                            # the commander's step 0 is the plant's


#: what each killed participant's death is heard by: the plant's own silence report key
KILLED = {'longitudinal_controller': '/unicycle/wheel/torque_cmd',   # its step output
          'lateral_controller': '/unicycle/turntable/torque_cmd',   # via the compensator
          'recorder': 'recorder'}                                    # its 0.2 s status


@pytest.mark.parametrize('victim', list(KILLED))
def test_realtime_killed_participant_is_named_within_2_s_exit_3(tmp_path, victim):
    """Liveness: kill -9 of a participant in realtime -- a controller, or the recorder,
    which publishes no step output and stays in the graph view until its DDS lease ends
    (1.5 s with the graph's profile) -- ends the run with exit 3 naming it; the detection
    delay the plant reports (how long what it heard the participant by had been silent: a
    bound on the time since the death) is at most 2 s."""
    marks = {}

    # the plant's own run report: stepping for 2 s of the run (the detection bound below
    # needs the graph past its start-up)
    kill = kill_when_stepping(tmp_path, victim, marks, steps=37)

    # the run goes on after a fall: without its lateral controller the robot falls in
    # 1.2-1.7 s, a race with the 1-2 s the death takes to be named (a test of liveness,
    # not of balance)
    _scenario, result = _run(tmp_path, 'straight', 30.0, on_started=kill, end_on_fall=False)
    assert result.plant_exit == 3, result.message
    assert victim in result.report.stalled, result.report
    delay = result.report.silent_for
    assert set(delay) == {KILLED[victim]}, result.report
    print(f'{victim}: plant-reported delay {delay} s')
    assert 1.0 < delay[KILLED[victim]] <= 2.0, result.report       # graph.dead_after: 1 s
    assert f'{KILLED[victim]} (' in result.report.message
    assert 'named' in marks, marks          # the run report said so before the run ended
    if victim == 'recorder':
        return
    diags = read_bag(result.bag_dir).messages.get('/diagnostics', [])
    texts = [s.message for _t, m in diags for s in m.status]
    assert any('command stale' in t and 'hold' in t for t in texts), texts
