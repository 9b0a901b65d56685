"""An operator drives the robot live in a realtime graph over real DDS.

A foreign rclpy process-side publisher (this test, its own DDS participant) plays an
operator: absolute setpoints on ``setpoint_in``, then a joystick (``sensor_msgs/Joy``)
with the dead-man held that turns the robot, malformed Joy messages, the dead-man
released, and finally silence.  Judged from the bag: the commander's source sequence
(timeline → setpoint_in → joy → setpoint_in → failsafe), the refusals counted, the
setpoint's slew limits, the robot following the heading change and staying up.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from pathlib import Path

import pytest

from unicycle_bag.bag_reader import read_bag
from unicycle_model.config import load_paramset
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_teleop.teleop_params import TeleopParams

from graph_helpers import CONFIG, offset_domain, run_graph_with_operator, wait_operator_matched

pytestmark = pytest.mark.graph
DOMAIN = 89
DURATION = 22.0
PERIOD = 54_945_055e-9


def stamp(m) -> float:
    return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


def operator(tmp_path: Path, stop: threading.Event, log: list[str]) -> None:
    import rclpy
    from sensor_msgs.msg import Joy

    from unicycle_msgs.msg import Setpoint

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=offset_domain(DOMAIN))
    node = rclpy.create_node('operator', namespace='/unicycle', context=ctx)
    try:
        sp_pub = node.create_publisher(Setpoint, 'setpoint_in', 10)   # ros2 topic pub defaults
        joy_pub = node.create_publisher(Joy, 'joy', 10)
        # the script starts once the graph steps and both inputs reach the commander and
        # the recorder (a DDS match can take seconds on a loaded machine)
        wait_operator_matched(tmp_path, stop, sp_pub, joy_pub)

        def joy(turn=0.0, enable=1, axes=None):
            msg = Joy()
            a = [0.0] * 8
            a[3] = turn
            msg.axes = a if axes is None else axes
            b = [0] * 12
            b[4] = enable
            msg.buttons = b
            joy_pub.publish(msg)

        t0 = time.monotonic()
        bad_sent = 0
        while not stop.is_set():
            t = time.monotonic() - t0
            if t < 9.0:                                    # a program's setpoints
                sp_pub.publish(Setpoint(wheel_speed=4.0, heading=0.0))
            if 2.0 <= t < 6.0:                             # joystick, dead-man held
                joy(turn=1.0 if t < 4.0 else 0.0)
                if t >= 4.5 and bad_sent < 2:
                    joy(axes=[0.0, math.nan, 0.0, 0.0] if bad_sent == 0 else [0.0, 0.0])
                    bad_sent += 1
            elif 6.0 <= t < 6.5:
                joy(enable=0)                              # dead-man released
            if t > 14.0:
                break
            time.sleep(0.05)
        log.append(f'operator done at {time.monotonic() - t0:.1f} s')
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_operator_drives_a_realtime_graph(tmp_path):
    teleop = load_paramset([CONFIG / 'teleop.yaml'], '/unicycle/commander', TeleopParams,
                           'teleop')
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=DURATION)
    params = graph_node_params(scenario, tmp_path, mode='realtime')
    log: list[str] = []
    result = run_graph_with_operator(tmp_path, params, DOMAIN, operator, log)
    assert result.plant_exit == 0, result.message
    bag = read_bag(result.bag_dir)
    status = [m for _t, m in sorted(bag.messages['/unicycle/commander/status'],
                                    key=lambda tm: stamp(tm[1]))]
    # the sequence of sources in charge
    seq = []
    for m in status:
        key = m.source if m.mode != 'failsafe' else 'failsafe'
        if not seq or seq[-1] != key:
            seq.append(key)
    assert seq == ['timeline', 'setpoint_in', 'joy', 'setpoint_in', 'failsafe'], seq
    assert status[-1].refused_joy >= 2
    i_fs = next(i for i, m in enumerate(status) if m.mode == 'failsafe')
    fs, before_fs = status[i_fs], status[i_fs - 1]
    assert 'setpoint_in timed out after 1 s' in fs.event
    # the raw operator inputs are in the bag, as received
    assert len(bag.messages['/unicycle/joy']) >= 40
    assert len(bag.messages['/unicycle/setpoint_in']) >= 100
    # shaping: slew limits on every live/failsafe setpoint
    sh = teleop.shaping
    for a, b in zip(status, status[1:]):
        if b.mode == 'timeline':
            continue
        dt = stamp(b) - stamp(a)
        if dt <= 0 or dt > 1.5 * PERIOD:
            continue
        assert math.log(b.wheel_speed / a.wheel_speed) <= sh.speed_rate_up * dt * 1.001 + 1e-9
        assert -math.log(b.wheel_speed / a.wheel_speed) <= sh.speed_rate_down * dt * 1.001 + 1e-9
        assert abs(b.heading - a.heading) <= sh.heading_rate_limit * dt * 1.001 + 1e-9
    # the joystick turned the heading setpoint left by about 2 s x the rate limit, and back
    peak = max(m.heading for m in status)
    assert 0.5 <= peak <= 2.0 * sh.heading_rate_limit + 0.05, peak
    assert abs(before_fs.heading) < 0.3   # back toward setpoint_in's 0 before the failsafe
    assert fs.heading == before_fs.heading                       # failsafe holds it
    assert before_fs.wheel_speed == pytest.approx(4.0, abs=0.05)
    assert status[-1].wheel_speed == pytest.approx(teleop.failsafe.cruise_speed, abs=0.2)
    # the robot followed and stayed up
    truth = [m for _t, m in bag.messages['/unicycle/truth']]
    assert max(abs(m.roll) for m in truth) < math.radians(20)
    assert max(m.heading for m in truth) > 0.6 * peak
