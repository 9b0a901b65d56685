"""The hold mode through the node graph: the commander steers by its own dead reckoning.

The ``station_keeping`` scenario (shortened) over real DDS, every node its own process:
the commander's setpoints depend on the sensors it takes each step, yet the trajectory is
the in-process runner's bit for bit (lockstep determinism), the commander reports the
hold, and the heading setpoint is the figure-eight's, not the timeline's constant.  And
a program (its own DDS participant) asks for the hold on ``setpoint_in`` in a realtime
graph and lets go of it, and so does a gamepad with its hold button on ``joy``: entered
and left without a setpoint jump.
"""

import dataclasses
import math
import time

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from unicycle_bag.bag_reader import read_bag
from unicycle_bringup.graph_runner import run_graph
from unicycle_model.config import load_paramset
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import load_scenario, resolve_scenario
from unicycle_sim.inprocess import run_inprocess
from unicycle_teleop.teleop_params import TeleopParams

from graph_helpers import (
    CONFIG,
    bag_truth,
    graph_env,
    inprocess_truth,
    offset_domain,
    run_graph_with_operator,
    wait_operator_matched,
)

pytestmark = pytest.mark.graph
DOMAIN = 90
DURATION = 25.0     # s: a good part of the first half-figure
PERIOD_S = 54_945_055e-9


@pytest.fixture(scope='module')
def held(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('station')
    doc = yaml.safe_load(resolve_scenario('station_keeping').raw_text)
    doc['duration'] = DURATION
    path = tmp / 'station_keeping.yaml'
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    scenario = load_scenario(path)
    run_dir = tmp / 'run'
    result = run_graph(default_params_files(), run_dir, graph_node_params(scenario, run_dir),
                       env=graph_env(DOMAIN), timeout=300)
    return scenario, result


def _topic(bag_dir, topic, fields):
    with AnyReader([bag_dir]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [tuple(getattr(reader.deserialize(raw, c.msgtype), f) for f in fields)
                for c, _t, raw in reader.messages(connections=conns)]


def test_the_graph_holds_as_the_in_process_runner_does(held):
    scenario, result = held
    assert result.plant_exit == 0, (result.message, result.logs)
    graph = bag_truth(result.bag_dir)
    inproc = inprocess_truth(run_inprocess(default_params_files(), scenario))
    assert graph.shape == inproc.shape and graph.shape[0] > 400
    assert np.array_equal(graph, inproc)
    status = _topic(result.bag_dir, '/unicycle/commander/status', ('mode', 'source'))
    assert status and all(s == ('hold', 'timeline') for s in status)
    headings = np.array([h for (h,) in _topic(result.bag_dir, '/unicycle/setpoint',
                                              ('heading',))])
    # the swing is centred on the entry heading and ramps in (heading = axis + a(t) sin(w t)):
    # it starts at rest, turns left first, well off 0 by 25 s
    assert headings[0] == pytest.approx(0.0, abs=1e-3) and headings.max() > 0.5
    assert abs(headings[1] - headings[0]) < 1e-3 * 0.35 / 18.2
    assert np.all(np.abs(np.diff(headings)) <= 0.35 / 18.2 * (1 + 1e-9))


def _operator(run_dir, stop, log):
    """A program on ``setpoint_in``: setpoints, then ``hold: true`` (a few messages: the
    hold is latched), silence while holding, setpoints again (lets go), then silence."""
    import rclpy

    from unicycle_msgs.msg import Setpoint

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=offset_domain(DOMAIN))
    node = rclpy.create_node('operator', namespace='/unicycle', context=ctx)
    try:
        pub = node.create_publisher(Setpoint, 'setpoint_in', 10)
        wait_operator_matched(run_dir, stop, pub)
        t0 = time.monotonic()
        while not stop.is_set():
            t = time.monotonic() - t0
            if t < 3.0 or 9.0 <= t < 11.0:
                pub.publish(Setpoint(wheel_speed=3.0, heading=0.2))
            elif 3.0 <= t < 3.5:
                pub.publish(Setpoint(hold=True))
            if t > 12.0:
                break
            time.sleep(0.05)
        log.append(f'operator done at {time.monotonic() - t0:.1f} s')
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def _status_and_sequence(result):
    """The commander's statuses in stamp order, and the sequence of (mode, source)."""
    bag = read_bag(result.bag_dir)
    status = [m for _t, m in sorted(bag.messages['/unicycle/commander/status'],
                                    key=lambda tm: tm[1].header.stamp.sec * 10**9
                                    + tm[1].header.stamp.nanosec)]
    seq = []
    for m in status:
        key = (m.mode, m.source)
        if not seq or seq[-1] != key:
            seq.append(key)
    return status, seq


def _assert_bumpless(status, teleop):
    """Every step after the timeline within the shaper's slew limits, the hold's entry and
    exit included."""
    sh = teleop.shaping
    live = [m for m in status if m.mode != 'timeline']
    for a, b in zip(live, live[1:]):
        dt = (b.header.stamp.sec - a.header.stamp.sec) + (b.header.stamp.nanosec
                                                          - a.header.stamp.nanosec) * 1e-9
        if dt <= 0 or dt > 1.5 * PERIOD_S:
            continue
        assert abs(b.heading - a.heading) <= sh.heading_rate_limit * dt * 1.001 + 1e-9
        assert abs(math.log(b.wheel_speed / a.wheel_speed)) \
            <= max(sh.speed_rate_up, sh.speed_rate_down) * dt * 1.001 + 1e-9


def _teleop_params():
    return load_paramset([CONFIG / 'teleop.yaml'], '/unicycle/commander', TeleopParams,
                         'teleop')


def test_setpoint_in_hold_enters_and_leaves_the_hold_in_a_realtime_graph(tmp_path):
    teleop = _teleop_params()
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=18.0)
    params = graph_node_params(scenario, tmp_path, mode='realtime')
    log: list[str] = []
    result = run_graph_with_operator(tmp_path, params, DOMAIN, _operator, log)
    assert result.plant_exit == 0, result.message
    status, seq = _status_and_sequence(result)
    assert seq == [('timeline', 'timeline'), ('live', 'setpoint_in'), ('hold', 'setpoint_in'),
                   ('live', 'setpoint_in'), ('failsafe', 'setpoint_in')], (seq, log)
    entry = next(m for m in status if m.mode == 'hold')
    assert entry.event.startswith('hold here')
    held = [m for m in status if m.mode == 'hold']
    assert len(held) > 4 / PERIOD_S              # held through the silence, not timed out
    _assert_bumpless(status, teleop)


def _joy_operator(run_dir, stop, log, hold_button):
    """A gamepad on ``joy``, dead-man released: the hold button pressed (hold here),
    released, silence while holding, pressed again (let go), released, then silence."""
    import rclpy
    from sensor_msgs.msg import Joy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=offset_domain(DOMAIN))
    node = rclpy.create_node('gamepad', namespace='/unicycle', context=ctx)
    try:
        pub = node.create_publisher(Joy, 'joy', 10)
        wait_operator_matched(run_dir, stop, pub)

        def joy(hold: bool) -> None:
            msg = Joy()
            msg.axes = [0.0] * 8
            buttons = [0] * 12
            buttons[hold_button] = int(hold)
            msg.buttons = buttons
            pub.publish(msg)

        t0 = time.monotonic()
        while not stop.is_set():
            t = time.monotonic() - t0
            if t < 1.0 or 1.5 <= t < 2.0 or 8.5 <= t < 9.0:
                joy(False)
            elif 1.0 <= t < 1.5 or 8.0 <= t < 8.5:
                joy(True)
            if t > 10.0:
                break
            time.sleep(0.05)
        log.append(f'gamepad done at {time.monotonic() - t0:.1f} s')
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_the_joy_hold_button_enters_and_leaves_the_hold_in_a_realtime_graph(tmp_path):
    teleop = _teleop_params()
    assert teleop.joy.hold_button >= 0
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=20.0)
    params = graph_node_params(scenario, tmp_path, mode='realtime')
    log: list[str] = []
    result = run_graph_with_operator(tmp_path, params, DOMAIN, _joy_operator, log,
                                     teleop.joy.hold_button)
    assert result.plant_exit == 0, result.message
    status, seq = _status_and_sequence(result)
    # let go with no live command: the failsafe takes over from the hold, bumplessly
    assert seq == [('timeline', 'timeline'), ('hold', 'joy'), ('failsafe', 'joy')], (seq, log)
    entry = next(m for m in status if m.mode == 'hold')
    assert entry.event.startswith('hold here') and entry.event.endswith('asked by joy')
    left = next(m for m in status if m.mode == 'failsafe')
    assert left.event.startswith('hold by joy ended'), left.event
    held = [m for m in status if m.mode == 'hold']
    assert len(held) > 5 / PERIOD_S              # held through the gamepad's silence
    _assert_bumpless(status, teleop)
