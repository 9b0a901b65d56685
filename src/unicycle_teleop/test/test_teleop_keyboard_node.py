"""teleop_keyboard in a pseudo-terminal over real DDS: keys become setpoint_in messages
starting from the setpoint in effect, ``c`` releases control, ``q`` quits with status 0,
and the terminal is restored exactly (also on SIGTERM); without a tty it refuses (2)."""

from __future__ import annotations

import os
import pty
import signal
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from unicycle_msgs.msg import Setpoint as SetpointMsg

pytestmark = pytest.mark.graph

CONFIG = Path(__file__).resolve().parents[3] / 'config'
DOMAIN = 90
NS = '/keyboardtest'


def domain() -> int:
    return DOMAIN + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))


def spawn(stdin):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain()), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    args = [sys.executable, '-m', 'unicycle_teleop.teleop_keyboard_node', '--ros-args',
            '-r', f'__ns:={NS}', '-p', 'use_sim_time:=false',
            '--params-file', str(CONFIG / 'graph.yaml'),
            '--params-file', str(CONFIG / 'teleop.yaml')]
    return subprocess.Popen(args, stdin=stdin, stdout=stdin if stdin is not None else None,
                            stderr=subprocess.PIPE, env=env)


@pytest.fixture()
def ros():
    rclpy.init(domain_id=domain())
    node = rclpy.create_node('keyboard_probe', namespace=NS)
    got: list[tuple[float, float]] = []
    node.create_subscription(SetpointMsg, 'setpoint_in',
                             lambda m: got.append((m.wheel_speed, m.heading)), 10)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(SetpointMsg, 'setpoint', latched)
    try:
        yield node, pub, got
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def spin_until(node, cond, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end and not cond():
        rclpy.spin_once(node, timeout_sec=0.05)
    return cond()


def wait_raw_mode(slave: int, before: list, timeout: float = 20.0) -> None:
    """Until the driver has switched the terminal out of its attributes ``before``."""
    deadline = time.monotonic() + timeout
    while termios.tcgetattr(slave) == before:
        assert time.monotonic() < deadline, 'the driver never switched raw mode on'
        time.sleep(0.02)                                 # polling the terminal's state


def test_keys_drive_setpoint_in_and_terminal_is_restored(ros):
    node, pub, got = ros
    pub.publish(SetpointMsg(wheel_speed=3.0, heading=0.1))
    master, slave = pty.openpty()
    before = termios.tcgetattr(slave)
    proc = spawn(slave)
    try:
        # node up: raw mode on, its setpoint subscription matched, the latched one delivered
        wait_raw_mode(slave, before)
        assert spin_until(node, lambda: pub.get_subscription_count() >= 1, 20.0)
        assert pub.wait_for_all_acked(Duration(seconds=10)), 'latched setpoint not acked'
        for _ in range(20):                            # until the driver has the setpoint
            os.write(master, b'w')
            if spin_until(node, lambda: bool(got), 1.0):
                break
        assert got, 'no setpoint_in after pressing w'
        assert got[0] == pytest.approx((3.25, 0.1))     # took over from 3.0 rad/s
        os.write(master, b'a')
        assert spin_until(node, lambda: got[-1][1] > 0.1 + 0.08, 3.0)
        assert got[-1][0] >= 3.25
        os.write(master, b'c')                         # release: publishing stops
        spin_until(node, lambda: False, 0.5)
        n = len(got)
        spin_until(node, lambda: False, 1.0)
        assert len(got) == n
        os.write(master, b'q')
        assert proc.wait(timeout=10) == 0
        assert termios.tcgetattr(slave) == before
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
        os.close(slave)


def test_sigterm_restores_the_terminal(ros):
    master, slave = pty.openpty()
    before = termios.tcgetattr(slave)
    proc = spawn(slave)
    try:
        wait_raw_mode(slave, before)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
        assert termios.tcgetattr(slave) == before
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
        os.close(slave)


def test_no_tty_refused_with_status_2():
    proc = spawn(subprocess.DEVNULL)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2 and b'not a tty' in err
