"""No one drives the robot from outside the graph: a foreign publisher stops the run.

A real intruder -- its own process on the run's ROS domain (``intruder_child.py``) --
joins a stepping graph:

* ``torque``: it copies the run id from ``/unicycle/setpoint`` and answers every
  ``/clock`` with a wheel torque stamped for that step (before the publisher guard its
  command passed every check of the plant and won steps); under its own name and under
  the longitudinal controller's (a duplicate name: told apart by the DDS GID);
* ``setpoint-copied``: the same copied run id on a setpoint for the next step, on the
  graph's own QoS (a lockstep run's every step is then checked against the clean run);
* ``setpoint-volatile``/``-transient_local``: ``ros2 topic pub /unicycle/setpoint`` with
  the CLI's default QoS (volatile: QoS-incompatible with the graph, its messages never
  arrive) or transient-local: one clear message names ``setpoint_in``.

Each time the graph halts within 1 s of the intruder's publisher existing, the step it
could have driven not taken, and the run ends with status 3 (``foreign_publisher``) once
DDS has named the intruder's node; the intruder is named by node name, namespace and GID
in the run report, on the console (the plant's log) and on ``/diagnostics`` (the bag).
"""

import dataclasses
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from unicycle_bag.bag_reader import read_bag
from unicycle_bringup.graph_runner import run_graph
from unicycle_lockstep.lockstep_master import NAME_WAIT
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.report import read_run_report
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess

from graph_helpers import ClockListener, bag_truth, graph_env, inprocess_truth, offset_domain

pytestmark = pytest.mark.graph
DOMAIN = 66
CHILD = Path(__file__).with_name('intruder_child.py')
INTRUDER_TORQUE = 1.234567          # intruder_child.INTRUDER_TORQUE
INTRUDER_HEADING = 0.7              # intruder_child.INTRUDER_HEADING
GID = re.compile(r'GID ([0-9a-f]{32})')


def _stamp(m) -> int:
    return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec


def _run_with_intruder(tmp_path, mode: str, name: str, attack: str, duration: float):
    """Run ``straight`` (lockstep paced at real time, so that the intruder joins a run
    that is stepping); once the run report shows 20 steps and the bystander has heard 10
    (its discovery of the graph takes its own time), start the intruder; note when its
    publisher existed (its ``ready``), when the graph's last step went out (the
    bystander's ``/clock``) and when the run report said the run had ended."""
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=duration)
    params = graph_node_params(scenario, tmp_path, mode=mode)
    if mode == 'lockstep':
        params['_all']['graph']['pace'] = 1.0
    env = graph_env(DOMAIN)
    marks: dict = {}
    listener = ClockListener(offset_domain(DOMAIN))

    def start_intruder(_procs):
        def watcher():
            deadline = time.monotonic() + 90
            while time.monotonic() < deadline:
                report = read_run_report(tmp_path)
                if (report is not None and report.status == 'stepping' and report.steps >= 20
                        and len(listener.arrivals) >= 10):
                    break
                time.sleep(0.02)
            proc = subprocess.Popen([sys.executable, str(CHILD), name, attack],
                                    env={**os.environ, **env},
                                    stdout=subprocess.PIPE, text=True)
            marks['proc'] = proc
            line = proc.stdout.readline()
            marks['ready'] = float(line.split()[1]) if line.startswith('ready') else None
            while time.monotonic() < deadline:
                report = read_run_report(tmp_path)
                if report is not None and report.exit_code is not None:
                    marks['ended'] = time.monotonic()   # the intruder goes on sending
                    return
                time.sleep(0.01)
        threading.Thread(target=watcher, daemon=True).start()

    try:
        result = run_graph(default_params_files(), tmp_path, params, env=env, timeout=150,
                           on_started=start_intruder)
    finally:
        listener.close()
        marks['clocks'] = list(listener.arrivals)
        proc = marks.get('proc')
        if proc is not None:
            proc.kill()
            proc.communicate(timeout=10)
    return result, params['_all']['graph']['run_id'], marks


def _intruder_torques(bag_dir) -> list[int]:
    """Stamps of the intruder's wheel torques in the bag."""
    return [_stamp(m) for _t, m in read_bag(bag_dir).messages.get('/unicycle/wheel/torque_cmd', [])
            if m.torque == INTRUDER_TORQUE]


def _plant_final_values(bag_dir) -> dict[str, str]:
    """Key/values of the plant's last ``/diagnostics`` status in the bag."""
    diags = read_bag(bag_dir).messages.get('/diagnostics', [])
    finals = [s for _t, m in diags for s in m.status if s.name == '/unicycle/plant'
              and any(kv.key == 'foreign_publishers' for kv in s.values)]
    assert finals, 'no final plant status naming the foreign publishers in the bag'
    return {kv.key: kv.value for kv in finals[-1].values}


def _check_named(result, name: str, topic: str, marks) -> str:
    """Status 3, the intruder named by name, namespace and GID in the report, the
    plant's log and the bag's /diagnostics; the graph halted (its last step heard by a
    bystander) within 1 s of the intruder's publisher existing, and the run over once DDS
    had named the intruder's node (``NAME_WAIT`` at most)."""
    report = result.report
    ready = marks.get('ready') or 0.0
    before = [t for t in marks['clocks'] if t < ready]
    halted = max(marks['clocks'], default=ready) - ready
    print(f'{name}: plant exit {result.plant_exit}, status {report.status}, '
          f'{report.steps} steps; last step out {halted:.3f} s, run ended '
          f'{marks.get("ended", 0) - ready:.3f} s after the intruder\'s publisher existed '
          f'({len(before)} steps heard before)')
    assert result.plant_exit == 3, (result.message, report)
    assert report.status == 'foreign_publisher', report
    assert result.exit_codes['recorder'] == 0, result.exit_codes   # the bag closed
    (foreign,) = report.foreign
    assert foreign.startswith(f'node {name} (namespace /unicycle, GID ') and \
        foreign.endswith(f') on {topic}'), foreign
    gid = GID.search(foreign).group(1)
    log = (result.logs / 'plant.log').read_text(errors='replace')
    assert f'node {name} (namespace /unicycle, GID {gid}) publishes {topic}' in log, log[-3000:]
    values = _plant_final_values(result.bag_dir)
    assert values['foreign_publishers'] == (f'topic={topic},node={name},namespace=/unicycle,'
                                            f'gid={gid}')
    assert marks.get('ready') is not None and 'ended' in marks, marks
    assert len(before) >= 10, marks           # the bystander heard the run stepping
    assert halted <= 1.0, (halted, marks)     # no step out 1 s after the intruder existed
    assert marks['ended'] - ready <= NAME_WAIT + 1.0, marks
    return report.message


@pytest.mark.parametrize('mode,name', [('lockstep', 'intruder'),
                                       ('lockstep', 'longitudinal_controller'),
                                       ('realtime', 'intruder')])
def test_a_foreign_wheel_torque_with_the_copied_run_id_stops_the_run_and_wins_no_step(
        tmp_path, mode, name):
    result, _run_id, marks = _run_with_intruder(tmp_path, mode, name, 'torque', 12.0)
    truth = bag_truth(result.bag_dir)
    won = _intruder_torques(result.bag_dir)
    # a step the intruder answered and the plant went past (the plant keeps the first
    # command of a step: each is a step it could have driven)
    after = [s for s in won if s < truth[-1, 0]]
    print(f'{mode} {name}: {len(won)} intruder torques in the bag, {len(after)} for steps '
          f'the plant integrated; truth {len(truth)} samples, max |roll| '
          f'{abs(truth[:, 1]).max():.4f} rad')
    message = _check_named(result, name, '/unicycle/wheel/torque_cmd', marks)
    assert 'not taken' in message
    if mode == 'lockstep':
        assert after == [], (after, truth[-1, 0])       # the step it answered: not taken
        clean = _clean_truth(12.0)                      # and every step taken: the clean run's
        assert np.array_equal(truth, clean[:len(truth)])
    assert abs(truth[:, 1]).max() < 0.1                  # not steered


def _clean_truth(duration: float):
    """The truth of the same run with no intruder (lockstep is deterministic: the
    in-process run is the graph's bit for bit)."""
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=duration)
    return inprocess_truth(run_inprocess(default_params_files(), scenario))


def test_a_setpoint_with_the_copied_run_id_for_the_next_step_steers_no_step(tmp_path):
    """The intruder answers every step with a setpoint 40 deg off for the next one, with
    the run id it copied and on the graph's own QoS: the run stops naming it, and every
    step the plant took is the clean run's, bit for bit (no controller used its setpoint)."""
    result, _run_id, marks = _run_with_intruder(tmp_path, 'lockstep', 'intruder',
                                                'setpoint-copied', 12.0)
    _check_named(result, 'intruder', '/unicycle/setpoint', marks)
    truth = bag_truth(result.bag_dir)
    sent = [m for _t, m in read_bag(result.bag_dir).messages.get('/unicycle/setpoint', [])
            if m.heading == INTRUDER_HEADING]
    print(f'{len(sent)} intruder setpoints in the bag; truth {len(truth)} samples')
    clean = _clean_truth(12.0)
    assert 0 < len(truth) < len(clean)
    assert np.array_equal(truth, clean[:len(truth)])


@pytest.mark.parametrize('durability', ['volatile', 'transient_local'])
def test_ros2_topic_pub_on_setpoint_is_met_with_one_message_naming_setpoint_in(
        tmp_path, durability):
    name = 'setpoint_cli'
    result, _run_id, marks = _run_with_intruder(tmp_path, 'lockstep', name,
                                                f'setpoint-{durability}', 12.0)
    message = _check_named(result, name, '/unicycle/setpoint', marks)
    assert 'to command the robot, publish to /unicycle/setpoint_in' in message, message
    incompatible = 'QoS-incompatible with the graph\'s transient_local subscriptions'
    assert (incompatible in message) == (durability == 'volatile'), message
    log = (result.logs / 'plant.log').read_text(errors='replace')
    assert log.count('publish to /unicycle/setpoint_in') == 1, log[-3000:]
    for node in ('longitudinal_controller', 'lateral_controller'):
        # no generic DDS warning: the controllers too say where to publish
        text = (result.logs / f'{node}.log').read_text(errors='replace')
        assert 'offering incompatible QoS' not in text, text
        if 'offers incompatible QoS' in text:   # if it saw the publisher before the end
            assert durability == 'volatile' and 'offers incompatible QoS (DURABILITY): ' \
                'none of its messages arrive; to command the robot, publish to ' \
                '/unicycle/setpoint_in' in text, text


@pytest.mark.parametrize('name', ['intruder', 'longitudinal_controller'])
def test_a_foreign_publisher_there_before_the_run_stops_it_naming_it_alone(tmp_path, name):
    """Started first, the intruder is named (before, the real controller was named as the
    foreign one). DDS discovers it during the graph's start-up or a moment after (an idle
    fast machine can reach step 0 first): either the start is refused, or the run is
    stopped as soon as it is discovered -- paced at real time, so that happens long
    before the run's end. Under the controller's own name, a refused start names both
    endpoints (which one is the graph's cannot be told); once stepping, the graph's GIDs
    are known and only the intruder's is named."""
    env = graph_env(DOMAIN)
    proc = subprocess.Popen([sys.executable, str(CHILD), name, 'torque'],
                            env={**os.environ, **env}, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().startswith('ready')
        scenario = dataclasses.replace(resolve_scenario('straight'), duration=20.0)
        params = graph_node_params(scenario, tmp_path, mode='lockstep')
        params['plant'].setdefault('graph', {})['pace'] = 1.0
        result = run_graph(default_params_files(), tmp_path, params, env=env, timeout=150)
    finally:
        proc.kill()
        proc.communicate(timeout=10)
    report = result.report
    print(f'{name} first: plant exit {result.plant_exit}, {report.status}, step '
          f'{report.steps}: {report.message}')
    assert result.plant_exit == 3 and report.status in ('startup_failed',
                                                        'foreign_publisher'), report
    if report.status == 'startup_failed':
        assert report.steps == 0
    wheel = '/unicycle/wheel/torque_cmd'
    assert all(GID.search(f) and f.endswith(f'on {wheel}') for f in report.foreign), \
        report.foreign
    if name == 'intruder':
        (foreign,) = report.foreign
        assert foreign.startswith('node intruder (namespace /unicycle, GID ')
    else:
        assert all(f.startswith('node longitudinal_controller (namespace /unicycle, GID ')
                   for f in report.foreign)
        expected = 2 if report.status == 'startup_failed' else 1
        assert len({GID.search(f).group(1) for f in report.foreign}) == expected, \
            report.foreign
