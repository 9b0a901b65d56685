"""Foreign messages must not stall or steer the graph.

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

from unicycle_bag.bag_reader import read_bag
from unicycle_bringup.graph_runner import run_graph
from unicycle_model.signals import Setpoint
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_msgs.msg import TorqueCommand
from unicycle_ros.convert import from_time, setpoint_to_msg, torque_msg
from unicycle_ros.qos import CLOCK_QOS, SETPOINT_QOS, STREAM_QOS
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import REPO, bag_truth, graph_env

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


def _pace_for_the_intruder(params) -> None:
    """Lockstep paced at real time (graph.pace 1; results unchanged, bit for bit): the
    intruder (one Python thread here) must hear the run's /clock while it lasts, and with
    exact start-up readiness step 0 can go out before DDS has matched the intruder (it is
    no participant the time master waits for); flat out the graph ends 8 s in < 0.5 s,
    and at 4x a late match cost most of the run (seen: 7 of 35 messages sent)."""
    params.setdefault('_all', {}).setdefault('graph', {})['pace'] = 1.0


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
        _pace_for_the_intruder(params)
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


# ------------------------------------------------------------------------------ run id
SCENARIO_S = 6.0


class RunIdIntruder(Intruder):
    """A foreign node answering every /clock *before the controllers can*: a wheel torque
    stamped for the current step with a wrong run id and one with none (0) -- before
    the run ids, the first message of a (topic, stamp) was the one kept, so whichever came
    first won the step --, a setpoint for the next step on the internal topic (no run id),
    and a wheel torque stamped 1000 s ahead and one stamped 1 ns (1970) / the wall clock
    (they must not stretch the bag)."""

    def __init__(self) -> None:
        self.wheel = None
        super().__init__()
        self.wheel = self.node.create_publisher(TorqueCommand, 'wheel/torque_cmd', STREAM_QOS)

    def _on_clock(self, msg: Clock) -> None:
        if self.wheel is None:
            return
        stamp = from_time(msg.clock)
        self.first = stamp if self.first is None else self.first
        for run_id in (7, 0):
            self.wheel.publish(torque_msg(30.0, stamp, run_id=run_id))
        self.sp.publish(setpoint_to_msg(Setpoint(0.6, 1.0), stamp + P, run_id=0))
        if (stamp - self.first) // P % 10 == 0:
            self.wheel.publish(torque_msg(30.0, stamp + 1000 * 10**9, run_id=7))
            self.wheel.publish(torque_msg(30.0, 1, run_id=7))
            self.wheel.publish(torque_msg(30.0, self.node.get_clock().now().nanoseconds))
            self.sent += 3
        self.sent += 3


def _ours(bag_dir, topic: str, run_id: int) -> list[tuple[int, float]]:
    """(stamp, first value) of the messages of ``topic`` carrying ``run_id``."""
    out = []
    for _t, m in read_bag(bag_dir).messages.get(f'/unicycle/{topic}', []):
        if m.run_id == run_id:
            value = m.torque if hasattr(m, 'torque') else (m.wheel_speed, m.heading)
            out.append((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, value))
    return out


def _bag_span(bag_dir) -> tuple[int, int]:
    from rosbags.rosbag2 import Reader
    with Reader(bag_dir) as reader:
        return reader.start_time, reader.end_time


def _run(tmp_path, mode, intruder_cls=None):
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=SCENARIO_S)
    params = graph_node_params(scenario, tmp_path, mode=mode)
    if mode == 'lockstep':
        _pace_for_the_intruder(params)
    intruder = intruder_cls() if intruder_cls else None
    try:
        result = run_graph(default_params_files(), tmp_path, params,
                           env=graph_env(DOMAIN), timeout=120)
    finally:
        if intruder:
            intruder.close()
    return result, params['_all']['graph']['run_id'], intruder


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_a_foreign_wheel_torque_stamped_for_the_current_step_is_refused_by_its_run_id(
        tmp_path, monkeypatch, mode):
    """Run id: the run's result is the clean run's (lockstep: every
    simulated topic the intruder does not publish on has the clean run's digest, and the
    run's own setpoints and torques are the clean run's, bit for bit); the refusals are
    on /diagnostics naming topic, foreign id and expected id (the setpoint's with the hint
    to use setpoint_in); far-future and 1970 stamps leave the bag no longer than the run."""
    import importlib.util
    spec = importlib.util.spec_from_file_location('bag_digest', REPO / 'tools' / 'bag_digest.py')
    digest = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(digest)
    for key, value in graph_env(DOMAIN).items():
        monkeypatch.setenv(key, value)
    result, run_id, intruder = _run(tmp_path / 'foreign', mode, RunIdIntruder)
    assert result.plant_exit == 0, (result.message, result.logs)
    assert intruder.sent >= 30             # it heard the run (a lockstep run is fast)
    truth = bag_truth(result.bag_dir)
    assert abs(len(truth) - SCENARIO_S * 18.2) <= 2
    assert abs(truth[:, 1]).max() < 0.1                     # not steered
    diags = read_bag(result.bag_dir).messages.get('/diagnostics', [])
    texts = [(s.name, s.message) for _t, m in diags for s in m.status]
    plant = [t for n, t in texts if n.endswith('/plant')]
    assert any(t.startswith('wheel command on /unicycle/wheel/torque_cmd refused: foreign '
                            f'run id 7, expected {run_id}') for t in plant), plant
    controllers = [t for n, t in texts if n.endswith('_controller')]
    assert any('/unicycle/setpoint input refused: foreign run id 0 (none), expected '
               f'{run_id}' in t and 'publish to /unicycle/setpoint_in' in t
               for t in controllers), controllers
    # the bag: as long as the run, not 1000 s (or 57 years) longer
    start, end = _bag_span(result.bag_dir)
    clock = [t for t, _m in read_bag(result.bag_dir).messages['/clock']]
    assert end - max(clock) <= 300_000_000, (end, max(clock))
    assert end - start <= (SCENARIO_S + (result.wall_time if mode == 'realtime' else 1.0)) * 1e9
    if mode == 'realtime':
        return
    clean, clean_id, _ = _run(tmp_path / 'clean', mode)
    assert clean.plant_exit == 0 and clean_id != run_id
    untouched = tuple(t for t in digest.SIMULATED if t not in ('setpoint', 'wheel/torque_cmd'))
    assert digest.digests(result.bag_dir, untouched) == digest.digests(clean.bag_dir, untouched)
    for topic in ('setpoint', 'wheel/torque_cmd'):
        assert _ours(result.bag_dir, topic, run_id) == _ours(clean.bag_dir, topic, clean_id)
