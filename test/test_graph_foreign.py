"""Foreign messages must not stall or steer the graph (issue 8, items 3 and 4).

A foreign rclpy publisher in this test process joins a running graph and sends, every
step it hears on ``/clock``:

* a setpoint stamped 1 ns off the step grid, and one stamped k/18.2 s (float arithmetic:
  off the 54 945 055 ns grid from k = 10) -- snapped, never a stall;
* six 1e6 N·m turntable commands stamped 20 steps ahead, and one stamped with the wall
  clock -- refused by the plant, reported on ``/diagnostics``.

The run must complete (exit 0) with the robot up, in lockstep and in realtime.
"""

import dataclasses
import threading

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from unicycle_analysis.bag_reader import read_bag
from unicycle_bringup.graph_runner import run_graph
from unicycle_bringup.run_cli import default_params_files, graph_node_params, resolve_scenario
from unicycle_model.signals import Setpoint
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_msgs.msg import TorqueCommand
from unicycle_ros.convert import from_time, setpoint_to_msg, torque_msg
from unicycle_ros.qos import CLOCK_QOS, SETPOINT_QOS, STREAM_QOS

from graph_helpers import bag_truth, graph_env

pytestmark = pytest.mark.graph
DOMAIN = 66
P = 54_945_055


class Intruder:
    """A foreign node: answers every /clock with off-grid setpoints and future commands."""

    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node('intruder', namespace='/unicycle')
        self.sp = self.node.create_publisher(SetpointMsg, 'setpoint', SETPOINT_QOS)
        self.tt = self.node.create_publisher(TorqueCommand, 'turntable/torque_cmd', STREAM_QOS)
        self.node.create_subscription(Clock, '/clock', self._on_clock, CLOCK_QOS)
        self.first: int | None = None
        self.sent = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _on_clock(self, msg: Clock) -> None:
        stamp = from_time(msg.clock)
        self.first = stamp if self.first is None else self.first
        k = (stamp - self.first) // P
        if k < 5:
            return
        self.sp.publish(setpoint_to_msg(Setpoint(3.3, 0.0), stamp + P + 1))
        self.sp.publish(setpoint_to_msg(Setpoint(3.3, 0.0),
                                        self.first + round((k + 1) / 18.2 * 1e9)))
        if k % 10 == 0:
            for _ in range(6):
                self.tt.publish(torque_msg(1e6, stamp + 20 * P))
            self.tt.publish(torque_msg(1e6, self.node.get_clock().now().nanoseconds))
            self.sent += 7

    def _spin(self) -> None:
        ex = SingleThreadedExecutor()
        ex.add_node(self.node)
        while not self.stop.is_set():
            ex.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=5)
        rclpy.try_shutdown()


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_foreign_off_grid_and_future_stamped_messages_neither_stall_nor_steer(
        tmp_path, monkeypatch, mode):
    env = graph_env(DOMAIN)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=8.0)
    intruder = Intruder()
    params = graph_node_params(scenario, tmp_path, mode=mode)
    if mode == 'lockstep':
        # no faster than 4x real time: the intruder (one Python thread here) must answer
        # the run's /clock while it lasts; flat out, the lean graph ends 8 s in < 0.5 s
        params.setdefault('_all', {}).setdefault('graph', {})['pace'] = 4.0
    try:
        result = run_graph(default_params_files(), tmp_path, params, env=env, timeout=120)
    finally:
        intruder.close()
    assert result.plant_exit == 0, (result.message, result.logs)
    assert intruder.sent >= 7 * 5
    truth = bag_truth(result.bag_dir)
    assert abs(len(truth) - 8.0 * 18.2) <= 2
    assert abs(truth[:, 1]).max() < 0.1                     # roll stayed small: not steered
    diags = read_bag(result.bag_dir).messages.get('/diagnostics', [])
    texts = [s.message for _t, m in diags for s in m.status if s.name.endswith('/plant')]
    assert any('turntable command' in t and 'refused' in t for t in texts), texts
    assert any('foreign' in t and '/unicycle/intruder' in t for t in texts), texts
