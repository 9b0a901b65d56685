"""A process dies with its parent: the nodes never outlive the graph that started them.

Whatever starts the graph -- ``ros2 launch``, the project's runner, ``ros2 run`` -- a node
must stop when that parent is gone, even when the parent was killed (SIGKILL) and could
not stop its children.  :func:`die_with_parent` asks the Linux kernel to send this process
``SIGTERM`` when its parent dies (``prctl(PR_SET_PDEATHSIG)``), which the node handles as
any stop (it closes its files and exits).

Why the kernel's signal and not a thread polling ``os.getppid()``: the signal is
immediate (no polling period to wait out, nothing woken every period beside a realtime
loop), needs no thread in the node, and is delivered however the parent ended.  Its one
caveat -- the kernel watches the parent *thread* that forked the child, so a parent that
spawns from a worker thread which then exits would stop its children early -- does not
apply to the graph's parents: ``launch`` spawns from its asyncio loop and the runner
from the thread that runs the graph, both alive until the graph is stopped.  The race of
a parent dying before the request is made is closed by comparing ``os.getppid()`` with
the parent recorded before it.

No rclpy here; Linux only (elsewhere the request is skipped: the parent's own stop still
applies).
"""

from __future__ import annotations

import ctypes
import os
import signal
from collections.abc import Callable
from pathlib import Path

__all__ = ['PARENT', 'PR_SET_PDEATHSIG', 'die_with_parent', 'running']

#: this process's parent when this module was first imported (a node imports it before
#: rclpy: the parent seen as early as the start-up allows)
PARENT = os.getppid()

#: ``prctl`` option: the signal the kernel sends this process when its parent dies
PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int | None = None, sig: int = signal.SIGTERM,
                    orphaned: Callable[[], None] | None = None) -> bool:
    """Have the kernel send ``sig`` to this process when ``parent`` dies.

    :param parent: the parent's pid (default: ``os.getppid()`` now; a node passes
        :data:`PARENT`, so that a parent that died during its start-up is seen)
    :param sig: the signal (SIGTERM: a node's normal stop)
    :param orphaned: called when the parent is no longer ``parent`` once the request is
        in place (it died before): default, ``sig`` is sent to this process at once
    :returns: whether the request is in place (``False``: not Linux, the call failed, or
        the process has no parent to watch -- started by init, ``parent`` 1)
    """
    parent = os.getppid() if parent is None else parent
    if parent <= 1:
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != parent:      # it died before the request: nobody would signal
        if orphaned is not None:
            orphaned()
        else:
            os.kill(os.getpid(), sig)
    return True


def running(pid: int) -> bool:
    """Process ``pid`` exists and is not a zombie (an orphan's zombie lingers until init
    reaps it): Linux ``/proc``."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != 'Z'
