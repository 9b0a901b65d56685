"""Process real-time settings of a node: garbage collection kept out of
the period, optional SCHED_FIFO priority and CPU affinity.

* :func:`after_startup` -- called once by :func:`unicycle_ros.node.run_node` when the node
  is built: ``gc.freeze()`` (without a collection first: it would cost the start-up what
  it saves later; the little garbage of the imports stays in memory).  Every object of the start-up
  (modules, numpy, the model, rclpy) moves to the permanent generation, which no later
  collection walks: measured in a plant process (95 000 tracked objects), a full
  collection took 150-290 ms before the freeze and 0.002 ms after it -- such a pause is a
  few missed 55 ms periods.  Then the ``graph.rt_priority`` / ``graph.cpu_affinity``
  requests are applied.
* :class:`SlackCollector` -- the realtime time source under SCHED_FIFO turns the
  automatic collector off while it steps and collects the young generation itself in the
  slack after each tick (a full collection every :data:`FULL_EVERY` ticks), so no
  collection starts inside a tick (under the normal scheduler it made the p99 no better:
  the frozen start-up leaves the automatic young collections a few microseconds).
* ``graph.rt_priority`` (1-99; 0, the default: off) puts every thread of the process
  under ``SCHED_FIFO`` at that priority; ``graph.cpu_affinity`` (a Linux CPU list such as
  ``1`` or ``0,2-3``; empty, the default: off) pins them to those CPUs.  Both need the
  user's permission (``CAP_SYS_NICE``, or an ``rtprio`` limit for SCHED_FIFO): when it is
  refused the node logs a warning naming the parameter, the value and the reason, says
  so on ``/diagnostics`` and runs on with the normal scheduler -- never a crash.  Threads
  created later (DDS) inherit the calling thread's settings.  A SCHED_FIFO process that
  never blocks would starve the others on its CPU; Linux keeps 5 % of each CPU for them
  (``kernel.sched_rt_runtime_us``).

No rclpy here: the node is passed in (``get_logger()``, ``graph``, ``diagnose``).
"""

from __future__ import annotations

import gc
import os
import time
from collections.abc import Callable, Iterable
from typing import Any

#: ``diagnostic_msgs/DiagnosticStatus.WARN``, the level of a refusal on ``/diagnostics``
WARN_LEVEL = 1

__all__ = ['WARN_LEVEL', 'FULL_EVERY', 'SlackCollector', 'after_startup', 'apply_rt',
           'parse_cpu_list', 'thread_ids']

#: the slack collector runs a full collection every this many ticks (1 s at 18.2 Hz)
FULL_EVERY = 18


def parse_cpu_list(text: str, name: str = 'graph.cpu_affinity') -> frozenset[int]:
    """CPUs of a Linux CPU list (``'1'``, ``'0,2-3'``; ``''``: none, affinity off).

    :raises ValueError: naming ``name``, the value and the allowed form
    """
    cpus: set[int] = set()
    for part in (p.strip() for p in text.split(',')) if text.strip() else ():
        lo, sep, hi = part.partition('-')
        try:
            a = int(lo)
            b = int(hi) if sep else a
        except ValueError:
            a = b = -1
        if a < 0 or b < a:
            raise ValueError(f'{name} = {text!r}: expected a CPU list like "1" or "0,2-3" '
                             '(CPU numbers >= 0; empty: no affinity)')
        cpus.update(range(a, b + 1))
    return frozenset(cpus)


def thread_ids() -> list[int]:
    """Every thread of this process (``/proc/self/task``; ``[0]``, the caller, elsewhere)."""
    try:
        return sorted(int(t) for t in os.listdir('/proc/self/task'))
    except OSError:
        return [0]


def apply_rt(priority: int, cpus: Iterable[int], *,
             set_scheduler: Callable[[int, int, Any], None] | None = None,
             set_affinity: Callable[[int, Iterable[int]], None] | None = None,
             threads: Callable[[], list[int]] = thread_ids) -> list[str]:
    """Apply ``SCHED_FIFO`` at ``priority`` (0: leave the scheduler) and the CPU affinity
    ``cpus`` (empty: leave it) to every thread of the process.

    :param priority: ``graph.rt_priority``, 0-99
    :param cpus: ``graph.cpu_affinity`` parsed (:func:`parse_cpu_list`)
    :param set_scheduler: ``os.sched_setscheduler`` (tests pass a refusing one)
    :param set_affinity: ``os.sched_setaffinity``
    :param threads: the thread ids to set
    :returns: one warning per refused request (empty: all applied); nothing is raised
    """
    cpus = sorted(set(cpus))
    warnings: list[str] = []
    if priority > 0:
        setter = set_scheduler or getattr(os, 'sched_setscheduler', None)
        if setter is None:
            warnings.append(f'graph.rt_priority = {priority}: SCHED_FIFO is not available on '
                            'this platform; running with the normal scheduler')
        else:
            try:
                for tid in threads():
                    setter(tid, os.SCHED_FIFO, os.sched_param(priority))
            except (OSError, ValueError) as err:
                warnings.append(f'graph.rt_priority = {priority}: SCHED_FIFO refused '
                                f'({err}); running with the normal scheduler -- it needs '
                                'CAP_SYS_NICE or an rtprio limit (ulimit -r, '
                                '/etc/security/limits.conf)')
    if cpus:
        setter2 = set_affinity or getattr(os, 'sched_setaffinity', None)
        text = ','.join(map(str, cpus))
        if setter2 is None:
            warnings.append(f'graph.cpu_affinity = {text!r}: CPU affinity is not available on '
                            'this platform; running on every CPU')
        else:
            try:
                for tid in threads():
                    setter2(tid, cpus)
            except (OSError, ValueError) as err:
                warnings.append(f'graph.cpu_affinity = {text!r}: refused ({err}); running on '
                                f'every CPU (this machine has {os.cpu_count()}: 0-'
                                f'{(os.cpu_count() or 1) - 1})')
    return warnings


def after_startup(node: Any) -> list[str]:
    """The node is built: ``gc.freeze()``, apply ``graph.rt_priority`` and
    ``graph.cpu_affinity``; refusals are logged as warnings and reported on
    ``/diagnostics``.

    :param node: a :class:`unicycle_ros.node.GraphNode`
    :returns: the warnings
    """
    gc.freeze()          # no collect first: a full one costs the start-up 0.15-0.3 s
    g = getattr(node, 'graph', None)
    if g is None:
        return []
    warnings = apply_rt(g.rt_priority, parse_cpu_list(g.cpu_affinity))
    for text in warnings:
        node.get_logger().warning(text)
    if warnings and hasattr(node, 'diagnose'):
        node.diagnose(WARN_LEVEL, 'real-time settings refused', 0, force=True,
                      detail='; '.join(warnings))
    elif g.rt_priority > 0 or g.cpu_affinity:
        node.get_logger().info(f'real-time settings: rt_priority {g.rt_priority}, '
                               f'cpu_affinity {(g.cpu_affinity or "all")!r}')
    return warnings


class SlackCollector:
    """The realtime time source's garbage collection, between ticks only.

    :meth:`start` freezes what exists (the run's start-up) and turns the automatic
    collector off; :meth:`slack` -- called after each tick's work, when the next deadline
    is a period away -- collects the young generation, and every ``full_every`` ticks
    everything; :meth:`stop` turns the automatic collector back on.  It times its own
    collections (:attr:`count`, :attr:`total_ns`, :attr:`max_ns`) for the run report.

    :param full_every: ticks between full collections (>= 1)
    """

    def __init__(self, full_every: int = FULL_EVERY) -> None:
        if full_every < 1:
            raise ValueError(f'full_every = {full_every!r}: expected >= 1 tick')
        self.full_every = full_every
        self._n = 0
        self._was_enabled = True
        self.running = False
        self.count = 0                  # collections run
        self.total_ns = 0               # their time [ns]
        self.max_ns = 0                 # the longest [ns]

    def start(self) -> None:
        self._was_enabled = gc.isenabled()
        gc.freeze()
        gc.disable()
        self.running = True

    def slack(self) -> None:
        if not self.running:
            return
        self._n += 1
        t = time.perf_counter_ns()
        if self._n >= self.full_every:
            self._n = 0
            gc.collect(2)
        else:
            gc.collect(0)
        t = time.perf_counter_ns() - t
        self.count += 1
        self.total_ns += t
        if t > self.max_ns:
            self.max_ns = t

    def stats(self) -> dict[str, float]:
        """``gc_count``, ``gc_mean_ms``, ``gc_max_ms`` of the collections so far."""
        mean = self.total_ns / self.count * 1e-6 if self.count else 0.0
        return {'gc_count': self.count, 'gc_mean_ms': mean, 'gc_max_ms': self.max_ns * 1e-6}

    def stop(self) -> None:
        if self.running and self._was_enabled:
            gc.enable()
        self.running = False
