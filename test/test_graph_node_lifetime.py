"""Nodes never outlive the process that started them, and a terminal's Ctrl-C is a clean
stop: real node processes, as ``ros2 launch`` starts them (no help from the runner).

* A *parent* process starts a node as ``launch`` does (same session, no ``preexec_fn``)
  and is SIGKILLed: the node stops within 2 s
  (:func:`unicycle_lockstep.parent_death.die_with_parent`).
* SIGINT to the node's whole process group, then more SIGINTs while it stops (a
  terminal's Ctrl-C, then ``launch``'s own SIGINT): every node but the time source exits
  0 -- no ``exit code -2`` from a signal that arrives while Python finalizes.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from unicycle_bringup.graph_runner import find_executable
from unicycle_lockstep.parent_death import running
from unicycle_scenario.locate import default_params_files, node_environment
from unicycle_scenario.topics import NAMESPACE

from graph_helpers import graph_env

pytestmark = pytest.mark.graph
DOMAIN = 80

#: (package, executable, node name): a node of run_node's and the recorder (its own main)
NODES = [('unicycle_control', 'lateral_controller', 'lateral_controller'),
         ('unicycle_bag', 'recorder', 'recorder')]


def _node_command(package: str, executable: str, name: str, out: Path) -> list[str]:
    args = [str(find_executable(package, executable)), '--ros-args', '-r',
            f'__ns:={NAMESPACE}', '-r', f'__node:={name}']
    for f in default_params_files():
        args += ['--params-file', str(f)]
    if name == 'recorder':
        args += ['-p', f'recorder.output_dir:={out / "bag"}']
    return args


def _threads(pid: int) -> int:
    try:
        return len(os.listdir(f'/proc/{pid}/task'))
    except OSError:
        return 0


def _env(domain: int) -> dict[str, str]:
    """The nodes' environment as the runner and the launch file give it (single-threaded
    BLAS: the only threads of a node are then the middleware's)."""
    return {**os.environ, **graph_env(domain), **node_environment()}


def _wait_started(pid: int, timeout: float = 60.0) -> None:
    """The node has built its node (the middleware's threads exist): its signal handlers
    and its parent watch are in place (installed before ``rclpy.init``)."""
    deadline = time.monotonic() + timeout
    while _threads(pid) < 4:
        assert running(pid) and time.monotonic() < deadline, 'the node did not start'
        time.sleep(0.02)


_PARENT = '''
import subprocess, sys, time
node = subprocess.Popen(sys.argv[1:])      # as launch: same session, no preexec_fn
print(node.pid, flush=True)
time.sleep(120)
'''


@pytest.mark.parametrize(('package', 'executable', 'name'), NODES)
def test_a_node_stops_within_2_s_when_its_parent_is_sigkilled(tmp_path, package, executable,
                                                              name):
    env = _env(DOMAIN)
    parent = subprocess.Popen(
        [sys.executable, '-c', _PARENT, *_node_command(package, executable, name, tmp_path)],
        stdout=subprocess.PIPE, text=True, env=env)
    node = int(parent.stdout.readline())
    try:
        _wait_started(node)
        parent.kill()                       # nobody is left to stop the node
        parent.wait()
        killed = time.monotonic()
        while running(node) and time.monotonic() - killed < 2.0:
            time.sleep(0.02)
        assert not running(node), f'{name} still running 2 s after its parent was killed'
    finally:
        if parent.poll() is None:
            parent.kill()
        if running(node):
            os.kill(node, signal.SIGKILL)


@pytest.mark.parametrize(('package', 'executable', 'name'), NODES)
def test_sigint_to_the_group_then_more_sigints_while_stopping_exit_0(tmp_path, package,
                                                                     executable, name):
    env = _env(DOMAIN + 1)
    node = subprocess.Popen(_node_command(package, executable, name, tmp_path), env=env,
                            start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        _wait_started(node.pid)
        os.killpg(node.pid, signal.SIGINT)           # the terminal's Ctrl-C
        while node.poll() is None:                   # then launch's SIGINT, at any moment
            try:
                os.killpg(node.pid, signal.SIGINT)
            except ProcessLookupError:
                break
            time.sleep(0.002)
        out, _ = node.communicate(timeout=30)
    finally:
        if node.poll() is None:
            os.killpg(node.pid, signal.SIGKILL)
            node.wait()
    assert node.returncode == 0, (name, node.returncode, out[-2000:])
    assert 'Traceback' not in out, out[-2000:]
