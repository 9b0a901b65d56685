"""A process that asked :func:`die_with_parent` stops when its parent dies, even by SIGKILL.

Three generations of plain Python processes (no ROS): this test starts a *parent*, which
starts a *child* that calls :func:`die_with_parent` and then sleeps; the parent is
SIGKILLed (it can stop nobody); the child must be gone within 2 s.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from unicycle_lockstep.parent_death import running

pytestmark = pytest.mark.skipif(not sys.platform.startswith('linux'), reason='Linux prctl')

_CHILD = '''
import sys, time
from unicycle_lockstep.parent_death import die_with_parent
armed = {arm}
if armed:
    die_with_parent()
print('ready', flush=True)
time.sleep(60)
'''

_PARENT = '''
import subprocess, sys, time
child = subprocess.Popen([sys.executable, '-c', sys.argv[1]], stdout=subprocess.PIPE, text=True)
assert child.stdout.readline().strip() == 'ready'
print(child.pid, flush=True)
time.sleep(60)
'''


def _orphan_after_parent_killed(arm: bool, wait: float) -> tuple[int, bool]:
    parent = subprocess.Popen([sys.executable, '-c', _PARENT, _CHILD.format(arm=arm)],
                              stdout=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        child = int(parent.stdout.readline())       # the child has asked (or not)
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + wait
        while running(child) and time.monotonic() < deadline:
            time.sleep(0.02)
        alive = running(child)
        if alive:
            os.kill(child, signal.SIGKILL)
        return child, alive
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()


def test_a_child_that_asked_is_gone_within_2_s_of_its_parent_s_sigkill():
    _child, alive = _orphan_after_parent_killed(arm=True, wait=2.0)
    assert not alive


def test_without_the_request_the_orphan_lives_on():
    """The control: what the request changes (an orphan is not stopped by anyone)."""
    _child, alive = _orphan_after_parent_killed(arm=False, wait=0.5)
    assert alive


def test_a_parent_already_gone_calls_orphaned_at_once():
    """In a process of its own (the request outlives the call)."""
    code = ('import os\n'
            'from unicycle_lockstep.parent_death import die_with_parent\n'
            'calls = []\n'
            'assert die_with_parent(parent=os.getppid() + 1_000_000,\n'
            '                       orphaned=lambda: calls.append(1))\n'
            'assert calls == [1]\n'
            '# no parent to watch (init): nothing requested, nothing called\n'
            'assert not die_with_parent(parent=1, orphaned=lambda: calls.append(2))\n'
            'assert calls == [1]\n')
    subprocess.run([sys.executable, '-c', code], check=True)
