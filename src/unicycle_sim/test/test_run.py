"""``python -m unicycle_sim.run``: one scenario in process, the verdict block of ``make run``,
and a bag that an independent reader (rosbags) reads like a graph run's."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from rosbags.highlevel import AnyReader

from unicycle_analysis.summary import format_summary, judge_run
from unicycle_bag.bag_reader import load_run
from unicycle_model.timebase import period_ns
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.spec import resolve_scenario
from unicycle_scenario.topics import DIAGNOSTICS, resolve
from unicycle_sim import run as sim_run

PERIOD = period_ns(18.2)


def test_a_default_run_prints_the_verdict_block_of_make_run_and_writes_a_readable_bag(
        tmp_path, capsys):
    bag = tmp_path / 'bag'
    assert sim_run.main(['--scenario', 'default', '--bag', str(bag)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("sim: scenario 'default' (40 s, lockstep), in process")
    assert out[-1] == 'sim: exit status 0 (pass)'
    block = out[1:-1]
    assert block[0].startswith('Scenario      default')
    assert block[1] == 'Verdict       PASS (9 criteria)'
    assert block[2].startswith('Duration      40.05 s simulated (729 steps of 54.95 ms), '
                               'real-time factor ')
    assert block[-1] == f'Bag           {bag}'
    # make run's block is the same function on the run read back from its bag
    scenario = resolve_scenario('default')
    metrics, verdict = judge_run(scenario, load_run(bag))
    expected = format_summary(scenario, metrics, verdict, None, bag).splitlines()
    assert [line for i, line in enumerate(block) if i != 2] == \
        [line for i, line in enumerate(expected) if i != 2]
    assert expected[2] == block[2].split(', real-time factor')[0]

    steps = math.ceil(scenario.duration * 1e9 / PERIOD) + 1
    counts: dict[str, int] = {}
    stamps: dict[str, list[int]] = {}
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        for conn, _t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic in ('/robot_description', '/tf', '/tf_static',
                              '/unicycle/markers'):
                continue                # no header (tf: in each transform)
            head = msg.clock if conn.topic == '/clock' else msg.header.stamp
            stamps.setdefault(conn.topic, []).append(head.sec * 10**9 + head.nanosec)
    # the recorder's topics (no node publishes /diagnostics in process)
    assert topics == {resolve(t) for t, _type, _qos in DEFAULT_GRAPH.recorded_topics()
                      if t != DIAGNOSTICS}
    for topic in ('/clock', '/unicycle/truth', '/unicycle/imu', '/unicycle/wheel/torque_cmd',
                  '/unicycle/odom'):
        assert counts[topic] == steps, topic
        assert stamps[topic] == [k * PERIOD for k in range(steps)], topic
    assert counts['/unicycle/setpoint'] == steps + 1       # and the next step's, as the graph
    # the robot view, as robot_state publishes it
    assert counts['/tf'] == counts['/unicycle/markers'] == steps
    assert counts['/robot_description'] == counts['/tf_static'] == 1


def test_a_malformed_scenario_exits_2(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('duration: -1\n', encoding='utf-8')
    assert sim_run.main(['--scenario', str(bad)]) == 2
    assert 'sim: exit status 2' in capsys.readouterr().err


@pytest.mark.graph       # a process of its own
def test_a_run_without_a_bag_loads_no_rclpy_and_with_one_only_its_serializer(tmp_path):
    code = ('import sys\n'
            'from unicycle_sim import run\n'
            'assert run.main(sys.argv[1:]) == 0\n'
            'print("rclpy" in sys.modules, "rclpy.node" in sys.modules)\n')
    def loaded(*args: str) -> str:
        out = subprocess.run([sys.executable, '-c', code, '--scenario', 'default', *args],
                             capture_output=True, text=True, check=True, timeout=120)
        return out.stdout.splitlines()[-1]
    assert loaded() == 'False False'
    assert loaded('--bag', str(tmp_path / 'bag')) == 'True False'
