"""A recorded teleop session re-runs bit for bit from its bag.

A scripted foreign ``Joy`` publisher (this test's own DDS participant) drives a lockstep
run paced at real time (``graph.pace: 1.0``): dead-man held, a heading-stick turn, a
speed-stick push, then released (failsafe).  The re-run from the bag alone (``rerun
--setpoints recorded``: the recorded setpoints -- the operator's effect -- at their
stamps, everything else from the bag's params and scenario) must give the same trajectory
and commands bit for bit; and the session must really have been driven (joy in charge,
heading moved).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from pathlib import Path

import pytest

from unicycle_bag.bag_reader import read_bag
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.rerun import rerun

from graph_helpers import offset_domain, run_graph_with_operator, wait_operator_matched

pytestmark = pytest.mark.graph
DOMAIN = 87
DURATION = 9.0


def joy_operator(run_dir: Path, stop: threading.Event) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import Joy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=offset_domain(DOMAIN))
    node = rclpy.create_node('joy_operator', namespace='/unicycle', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    pub = node.create_publisher(Joy, 'joy', 10)
    # the script starts once the graph steps and joy reaches the commander and the
    # recorder (a DDS match can take seconds on a loaded machine)
    wait_operator_matched(run_dir, stop, pub)
    try:
        t0 = time.monotonic()
        while not stop.is_set() and (t := time.monotonic() - t0) < 7.0:
            msg = Joy()
            axes = [0.0] * 8
            axes[3] = 1.0 if 1.0 <= t < 3.0 else 0.0          # turn left for 2 s
            axes[1] = 0.5 if 3.0 <= t < 5.0 else 0.0          # then speed up
            msg.axes = axes
            buttons = [0] * 12
            buttons[4] = 1 if t < 6.0 else 0                  # dead-man, then released
            msg.buttons = buttons
            pub.publish(msg)
            ex.spin_once(timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_paced_teleop_session_reruns_bit_for_bit_from_its_bag(tmp_path):
    scenario = dataclasses.replace(resolve_scenario('teleop'), duration=DURATION)
    params = graph_node_params(scenario, tmp_path)
    params['plant'].setdefault('graph', {})['pace'] = 1.0
    result = run_graph_with_operator(tmp_path, params, DOMAIN, joy_operator)
    assert result.plant_exit == 0, result.message
    bag = read_bag(result.bag_dir)
    status = [m for _t, m in bag.messages['/unicycle/commander/status']]
    modes = {(m.mode, m.source) for m in status}
    assert ('live', 'joy') in modes and ('failsafe', 'joy') in modes, modes
    assert max(m.heading for m in status) > 0.3                   # it was driven
    again = rerun(result.bag_dir, setpoints='recorded', out=tmp_path / 'rerun_bag')
    assert again.steps > 150
    assert again.divergence is None, again.divergence
