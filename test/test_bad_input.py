"""Bad input: clear errors at start-up, and no NaN past a node (DESIGN §8).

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
               or node.count_publishers('lateral/torque_gs') == 0):
            assert time.monotonic() < deadline, 'controller did not come up'
            ex.spin_once(timeout_sec=0.1)
        setpoints = [Setpoint(3.3, 0.0), Setpoint(math.nan, 0.0), Setpoint(9.0, 0.1),
                     Setpoint(3.3, math.inf), Setpoint(-2.0, 0.0)]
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
        rclpy.try_shutdown()
        proc.terminate()
        out = proc.communicate(timeout=10)[0]
    assert sorted(torques) == [k * PERIOD for k in range(len(setpoints))], out
    assert all(math.isfinite(t) for t in torques.values()), torques
    assert any('non-finite' in d for d in diags), diags
    assert any('outside [0.5, 5.7] rad/s; clamped to 5.7' in d for d in diags), diags
    assert any('clamped to 0.5' in d for d in diags), diags
