"""Bad input: clear errors at start-up, and no NaN past a node.

* a malformed scenario or params file stops start-up, naming the file, the key and the
  problem, with exit status 2;
* a live controller node fed NaN and out-of-range setpoints over DDS keeps publishing
  finite torques and says why on ``/diagnostics``.
"""

import math
import os
import subprocess
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor

from unicycle_bringup import run_cli
from unicycle_bringup.graph_runner import find_executable
from unicycle_model.signals import Measurement, Setpoint
from unicycle_msgs.msg import TorqueCommand
from unicycle_ros.convert import measurement_to_msgs, setpoint_to_msg
from unicycle_ros.qos import DIAGNOSTICS_QOS, SETPOINT_QOS, STREAM_QOS

from graph_helpers import CONFIG, graph_env

DOMAIN = 63
DOMAIN_NO_SETPOINT = 67     # no transient-local setpoint of an earlier test can reach it
PERIOD = 54_945_055


def test_malformed_scenario_stops_run_with_file_key_and_problem(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: bad\nduration: 10\nseed: 1\ninitial: {wheel_speed: 3.3}\n'
                   'setpoints:\n  - {t: 2.0, wheel_speed: 9.0}\ncriteria: {no_fall: true}\n')
    assert run_cli.main(['--scenario', str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and 'setpoints[0].wheel_speed' in err and '9' in err


def test_unknown_scenario_name_stops_run(capsys):
    assert run_cli.main(['--scenario', 'no_such_scenario']) == 2
    assert 'no_such_scenario' in capsys.readouterr().err


def _node(args, env):
    exe = find_executable('unicycle_control', 'lateral_controller')
    return subprocess.run([str(exe), '--ros-args', '-r', '__ns:=/unicycle', *args],
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, **env})


@pytest.mark.graph
def test_out_of_range_parameter_stops_node_naming_it(tmp_path):
    bad = tmp_path / 'bad_params.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    robot:\n      gravity: 3.0\n')
    files = [CONFIG / f for f in ('robot.yaml', 'graph.yaml', 'control.yaml')] + [bad]
    proc = _node([a for f in files for a in ('--params-file', str(f))], graph_env(DOMAIN))
    assert proc.returncode == 2
    assert 'robot.gravity = 3.0 is out of range [9.0, 10.5]' in proc.stderr
    assert str(bad) in proc.stderr


@pytest.mark.graph
def test_malformed_params_yaml_stops_node_naming_file_and_line(tmp_path):
    bad = tmp_path / 'broken.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    robot: [unclosed\n')
    proc = _node(['--params-file', str(bad)], graph_env(DOMAIN))
    assert proc.returncode == 2
    assert f'{bad}: line' in proc.stderr and 'not valid YAML' in proc.stderr


@pytest.mark.graph
def test_nan_and_out_of_range_setpoints_never_reach_the_torque(tmp_path, monkeypatch):
    env = graph_env(DOMAIN)
    files = [CONFIG / f for f in ('robot.yaml', 'graph.yaml', 'control.yaml')]
    exe = find_executable('unicycle_control', 'lateral_controller')
    proc = subprocess.Popen([str(exe), '--ros-args', '-r', '__ns:=/unicycle',
                             *[a for f in files for a in ('--params-file', str(f))]],
                            env={**os.environ, **env}, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    for key, value in env.items():      # this process's participant too; restored after
        monkeypatch.setenv(key, value)
    node = None
    rclpy.init()
    try:
        node = rclpy.create_node('bad_input_probe', namespace='/unicycle')
        from sensor_msgs.msg import Imu, JointState

        from unicycle_msgs.msg import Setpoint as SetpointMsg
        imu_pub = node.create_publisher(Imu, 'imu', STREAM_QOS)
        js_pub = node.create_publisher(JointState, 'joint_states', STREAM_QOS)
        sp_pub = node.create_publisher(SetpointMsg, 'setpoint', SETPOINT_QOS)
        torques, diags = {}, []
        node.create_subscription(TorqueCommand, 'lateral/torque_gs',
                                 lambda m: torques.__setitem__(
                                     m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
                                     m.torque), STREAM_QOS)
        node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda m: diags.extend(s.message for s in m.status),
                                 DIAGNOSTICS_QOS)
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        deadline = time.monotonic() + 30
        while (imu_pub.get_subscription_count() == 0 or sp_pub.get_subscription_count() == 0
               or js_pub.get_subscription_count() == 0
               or node.count_publishers('lateral/torque_gs') == 0):
            assert time.monotonic() < deadline, 'controller did not come up'
            ex.spin_once(timeout_sec=0.1)
        setpoints = [Setpoint(3.3, 0.0), Setpoint(math.nan, 0.0), Setpoint(9.0, 0.1),
                     Setpoint(3.3, math.inf), Setpoint(-9.0, 0.0)]
        for k, sp in enumerate(setpoints):
            stamp = k * PERIOD
            imu, js = measurement_to_msgs(Measurement(0.01, 0.0, 0.02, 0.01, 0.0, 3.3, 0.0),
                                          stamp, 1e-6, 1e-6)
            sp_pub.publish(setpoint_to_msg(sp, stamp))
            imu_pub.publish(imu)
            js_pub.publish(js)
            until = time.monotonic() + 10
            while stamp not in torques and time.monotonic() < until:
                ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        _shutdown(node)
        proc.terminate()
        out = proc.communicate(timeout=10)[0]
    assert sorted(torques) == [k * PERIOD for k in range(len(setpoints))], out
    assert all(math.isfinite(t) for t in torques.values()), torques
    assert any('non-finite' in d for d in diags), diags
    assert any('outside [-5.7, 5.7] rad/s; clamped to 5.7' in d for d in diags), diags
    assert any('clamped to -5.7' in d for d in diags), diags


def _shutdown(*nodes):
    """Destroy this process's nodes, then shut rclpy down: a node left to the garbage
    collector keeps its DDS participant -- and its transient-local setpoints -- alive
    into the next test."""
    for node in nodes:
        if node is not None:
            node.destroy_node()
    rclpy.try_shutdown()


def _spin_until(ex, cond, timeout):
    deadline = time.monotonic() + timeout
    while not cond() and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    return cond()


@pytest.mark.graph
def test_second_graph_on_the_domain_refused_at_start_up(tmp_path, monkeypatch):
    """A second graph: a node called ``plant`` already in ``/unicycle`` (another run on
    this ROS_DOMAIN_ID): the plant refuses to start, exit 3, and says why."""
    env = graph_env(DOMAIN)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    other = None
    rclpy.init()
    try:
        other = rclpy.create_node('plant', namespace='/unicycle')
        ex = SingleThreadedExecutor()
        ex.add_node(other)
        files = [CONFIG / f for f in ('robot.yaml', 'plant.yaml', 'graph.yaml')]
        exe = find_executable('unicycle_plant', 'plant')
        proc = subprocess.Popen([str(exe), '--ros-args', '-r', '__ns:=/unicycle',
                                 *[a for f in files for a in ('--params-file', str(f))]],
                                env={**os.environ, **env}, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        assert _spin_until(ex, lambda: proc.poll() is not None, 40), 'plant did not stop'
        out = proc.communicate(timeout=10)[0]
    finally:
        _shutdown(other)
    assert proc.returncode == 3, out
    assert 'another graph on this ROS domain' in out and 'plant' in out, out


@pytest.mark.graph
def test_setpoint_in_with_ros2_topic_pub_defaults_reaches_the_setpoint_shaped(monkeypatch):
    """``setpoint_in`` takes a default-QoS publisher (what ``ros2 topic
    pub`` offers); a 1e6 rad heading is refused with a diagnostic; a valid setpoint
    (republished each step, as a program does) comes out on ``setpoint`` with the wheel
    speed and the heading slewed (``teleop.shaping``), not stepped."""
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    from unicycle_model.config import load_paramset
    from unicycle_msgs.msg import Setpoint as SetpointMsg
    from unicycle_ros.convert import from_time, to_time
    from unicycle_ros.qos import CLOCK_QOS
    from unicycle_teleop.teleop_params import TeleopParams
    shaping = load_paramset([CONFIG / 'teleop.yaml'], '/unicycle/commander', TeleopParams,
                            'teleop').shaping
    env = graph_env(DOMAIN)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    files = [CONFIG / f for f in ('robot.yaml', 'graph.yaml', 'teleop.yaml')]
    exe = find_executable('unicycle_teleop', 'commander')
    proc = subprocess.Popen([str(exe), '--ros-args', '-r', '__ns:=/unicycle',
                             *[a for f in files for a in ('--params-file', str(f))],
                             '-p', 'commander.scenario:=straight'],
                            env={**os.environ, **env}, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    node = None
    rclpy.init()
    steps = 40
    try:
        node = rclpy.create_node('setpoint_probe', namespace='/unicycle')
        clock = node.create_publisher(Clock, '/clock', CLOCK_QOS)
        live = node.create_publisher(SetpointMsg, 'setpoint_in', 10)   # rclpy/ros2 defaults
        # the commander takes the sensors of every step (the hold mode's dead reckoning):
        # the setpoint of t_{k+1} follows the sensors of t_k, as the plant sends them
        imu_pub = node.create_publisher(Imu, 'imu', STREAM_QOS)
        js_pub = node.create_publisher(JointState, 'joint_states', STREAM_QOS)
        out, diags = {}, []
        node.create_subscription(SetpointMsg, 'setpoint',
                                 lambda m: out.__setitem__(from_time(m.header.stamp), m),
                                 SETPOINT_QOS)
        node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda m: diags.extend(s.message for s in m.status),
                                 DIAGNOSTICS_QOS)
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        assert _spin_until(ex, lambda: all(p.get_subscription_count() > 0
                                           for p in (live, clock, imu_pub, js_pub)),
                           30), 'commander not up'

        def step(k):
            # re-published until answered, as the plant resends a step (a DDS match can
            # still be completing on the commander's side on a loaded machine)
            imu, js = measurement_to_msgs(Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 3.3, 0.0),
                                          k * PERIOD, 1e-6, 1e-6)
            for _ in range(20):
                clock.publish(Clock(clock=to_time(k * PERIOD)))
                imu_pub.publish(imu)
                js_pub.publish(js)
                if _spin_until(ex, lambda: (k + 1) * PERIOD in out, 0.5):
                    return
            raise AssertionError(f'no setpoint for step {k + 1}')

        step(0)
        bad = SetpointMsg(wheel_speed=3.3, heading=1e6)
        live.publish(bad)
        assert _spin_until(ex, lambda: any('heading = 1e+06 rad outside' in d for d in diags),
                           10), diags
        for k in range(1, steps):
            live.publish(SetpointMsg(wheel_speed=0.5, heading=0.3))
            _spin_until(ex, lambda: False, 0.05)
            step(k)
    finally:
        _shutdown(node)
        proc.terminate()
        log = proc.communicate(timeout=10)[0]
    speeds = [out[k * PERIOD].wheel_speed for k in range(0, steps + 1)]
    heads = [out[k * PERIOD].heading for k in range(0, steps + 1)]
    assert speeds[0] == 3.3 and all(h != 1e6 for h in heads), log
    assert heads[-1] == pytest.approx(0.3) and speeds[-1] == 0.5, (speeds, heads)
    t = PERIOD * 1e-9
    drops = [math.log(a / b) / t for a, b in zip(speeds, speeds[1:])]
    assert max(drops) <= shaping.speed_rate_down * (1 + 1e-9) and sum(d > 0 for d in drops) >= 7
    turns = [abs(b - a) / t for a, b in zip(heads, heads[1:])]
    assert max(turns) <= shaping.heading_rate_limit * (1 + 1e-9)


@pytest.mark.graph
def test_realtime_controller_without_setpoint_does_not_step_and_names_it(monkeypatch):
    """Sensors but no setpoint: no torque, and a warning naming the
    setpoint topic (log and /diagnostics)."""
    from sensor_msgs.msg import Imu, JointState
    env = graph_env(DOMAIN_NO_SETPOINT)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    files = [CONFIG / f for f in ('robot.yaml', 'graph.yaml', 'control.yaml')]
    exe = find_executable('unicycle_control', 'longitudinal_controller')
    proc = subprocess.Popen([str(exe), '--ros-args', '-r', '__ns:=/unicycle',
                             *[a for f in files for a in ('--params-file', str(f))],
                             '-p', 'graph.mode:=realtime', '-p', 'use_sim_time:=false'],
                            env={**os.environ, **env}, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    node = None
    rclpy.init()
    try:
        node = rclpy.create_node('no_setpoint_probe', namespace='/unicycle')
        imu_pub = node.create_publisher(Imu, 'imu', STREAM_QOS)
        js_pub = node.create_publisher(JointState, 'joint_states', STREAM_QOS)
        torques, diags = [], []
        node.create_subscription(TorqueCommand, 'wheel/torque_cmd', torques.append, STREAM_QOS)
        node.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda m: diags.extend(s.message for s in m.status),
                                 DIAGNOSTICS_QOS)
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        assert _spin_until(ex, lambda: imu_pub.get_subscription_count() > 0, 30)
        k = 0

        def warned():
            nonlocal k
            k += 1
            imu, js = measurement_to_msgs(Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 3.3, 0.0),
                                          k * PERIOD, 1e-6, 1e-6)
            imu_pub.publish(imu)
            js_pub.publish(js)
            ex.spin_once(timeout_sec=0.05)
            return any('no setpoint on /unicycle/setpoint: not stepping' in d for d in diags)

        deadline = time.monotonic() + 15
        while not warned() and time.monotonic() < deadline:
            pass
    finally:
        _shutdown(node)
        proc.terminate()
        out = proc.communicate(timeout=10)[0]
    assert any('no setpoint on /unicycle/setpoint' in d for d in diags), (diags, out)
    assert torques == [], 'stepped without a setpoint'
    assert 'no setpoint on /unicycle/setpoint' in out
