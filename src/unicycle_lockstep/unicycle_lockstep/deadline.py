"""Absolute-deadline pacing of the realtime time source: a pure core.

Tick ``k`` is due at ``t0 + k * T`` on the monotonic clock, computed from the integer
nanoseconds ``t0_ns`` and ``period_ns`` every time (never by adding periods to the last
tick), so no error accumulates however long the run: the 10^5-th deadline is exactly
``t0 + 10^5 * T`` (``test_deadline.py``).  The glue (:mod:`unicycle_ros.time_master`)
waits for :attr:`DeadlineLoop.due_ns` and calls :meth:`DeadlineLoop.fire` when it wakes.

Missed deadlines: **skip**.  A tick that wakes ``L`` late runs at once as the step of its
deadline; when ``L`` is one period or more, the deadlines that passed meanwhile are
skipped (counted in :attr:`DeadlineLoop.missed`) and the next wait is for the first
deadline still ahead.  So at most one step runs per wake-up and a backlog is never run
back to back.  Why not catch up: the steps of the missed deadlines would go out within a
fraction of a millisecond of each other -- the controllers would get a burst of sensor
messages instead of a sample every T -- and on an overloaded machine a backlog only
grows.  The cost: each skipped deadline leaves simulated time one period behind the wall
clock (the stamps stay on the ``k * T`` grid; the run report's real-time factor shows the
loss).  rcl's own periodic timers skip the same way, but silently.

Nothing grows on the period's path: the tick times are written into a preallocated
``array('q')`` (capacity: the run's steps; an unlimited run keeps the newest
:data:`RING` ticks for the percentiles, the counts and the maxima cover the whole run).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ['RING', 'DeadlineLoop', 'PeriodStats', 'period_stats']

#: ticks kept for the percentiles of an unlimited run (2^16 ticks = 1 h at 18.2 Hz)
RING = 1 << 16


@dataclass(frozen=True)
class PeriodStats:
    """How well a run held its period, all in milliseconds of the monotonic clock.

    :param ticks: ticks measured [1]
    :param period_p50_ms: median of ``|tick period - T|`` [ms]
    :param period_p99_ms: 99th percentile of ``|tick period - T|`` [ms]
    :param period_max_ms: largest ``|tick period - T|`` [ms]
    :param late_p50_ms: median lateness of a tick after its deadline [ms]
    :param late_p99_ms: 99th percentile of that lateness [ms]
    :param late_max_ms: largest lateness [ms]
    :param missed_periods: tick periods longer than 1.5 T (the jitter figure the bench
        reported before the deadline loop) [1]
    :param missed_deadlines: deadlines skipped (a tick woke a whole period or more
        late) [1]
    """

    ticks: int
    period_p50_ms: float
    period_p99_ms: float
    period_max_ms: float
    late_p50_ms: float
    late_p99_ms: float
    late_max_ms: float
    missed_periods: int
    missed_deadlines: int

    def as_report(self) -> dict[str, float]:
        """The run report's ``jitter`` mapping (:class:`unicycle_scenario.report.RunReport`;
        ``p99_ms``/``max_ms`` are the period error, as before the deadline loop)."""
        return {'p50_ms': self.period_p50_ms, 'p99_ms': self.period_p99_ms,
                'max_ms': self.period_max_ms, 'late_p50_ms': self.late_p50_ms,
                'late_p99_ms': self.late_p99_ms, 'late_max_ms': self.late_max_ms,
                'missed_periods': self.missed_periods,
                'missed_deadlines': self.missed_deadlines}


def _pct(sorted_values: Sequence[float], q: float) -> float:
    """The ``q`` quantile (0..1) of sorted values: the value at index ``floor(q * n)``
    (clipped), as :func:`unicycle_lockstep.lockstep_master.jitter_stats` always did."""
    return sorted_values[min(len(sorted_values) - 1, int(q * len(sorted_values)))]


def period_stats(ticks_ns: Sequence[int], period_ns: int,
                 late_ns: Sequence[int] | None = None, missed_deadlines: int = 0,
                 late_max_ns: int | None = None) -> PeriodStats:
    """Period error and lateness statistics of a tick sequence.

    :param ticks_ns: wall-clock time of every tick [ns], in order (at least 2)
    :param period_ns: nominal period T [ns]
    :param late_ns: lateness of each tick after its deadline [ns] (``None``: not known,
        the lateness figures are NaN)
    :param missed_deadlines: deadlines skipped [1]
    :param late_max_ns: largest lateness over the whole run when ``late_ns`` holds only
        the newest ticks [ns]
    :raises ValueError: with fewer than 2 ticks
    """
    if len(ticks_ns) < 2:
        raise ValueError(f'period statistics need at least 2 ticks, got {len(ticks_ns)}')
    periods = [b - a for a, b in zip(ticks_ns, ticks_ns[1:])]
    dev = sorted(abs(p - period_ns) * 1e-6 for p in periods)
    missed = sum(1 for p in periods if 2 * p > 3 * period_ns)
    if late_ns:
        late = sorted(x * 1e-6 for x in late_ns)
        lp50, lp99 = _pct(late, 0.5), _pct(late, 0.99)
        lmax = max(late[-1], (late_max_ns or 0) * 1e-6)
    else:
        lp50 = lp99 = lmax = math.nan
    return PeriodStats(len(ticks_ns), _pct(dev, 0.5), _pct(dev, 0.99), dev[-1], lp50, lp99,
                       lmax, missed, missed_deadlines)


class DeadlineLoop:
    """The deadline grid of a realtime run and its tick log (see the module docstring).

    :param period_ns: the period T [ns] (> 0)
    :param t0_ns: the start instant on the monotonic clock [ns]: deadline k is
        ``t0_ns + k * period_ns``; the first :meth:`fire` is for deadline ``first``
    :param capacity: ticks to keep (the run's steps + 1; 0: unlimited, the newest
        :data:`RING` are kept)
    :param first: index of the first deadline waited for (1: one period after ``t0``)
    :raises ValueError: on a period <= 0 or a negative capacity
    """

    def __init__(self, period_ns: int, t0_ns: int, capacity: int = 0, first: int = 1) -> None:
        if period_ns <= 0:
            raise ValueError(f'period_ns = {period_ns!r}: expected > 0 ns')
        if capacity < 0:
            raise ValueError(f'capacity = {capacity!r}: expected >= 0 (0: unlimited)')
        self.period_ns = int(period_ns)
        self.t0_ns = int(t0_ns)
        self.k = int(first)                      # index of the next deadline
        self.missed = 0                          # deadlines skipped
        self.fired = 0                           # ticks so far
        self.late_max_ns = 0
        self._ring = capacity == 0
        n = RING if self._ring else capacity
        self._ticks = array('q', bytes(8 * n))   # preallocated: no growth per period
        self._late = array('q', bytes(8 * n))
        self._n = n
        self._ticks[0] = self.t0_ns              # the start counts as tick 0
        self._late[0] = 0
        self.fired = 1

    def restart(self, t0_ns: int) -> None:
        """Move the start instant to ``t0_ns`` [ns] before the first :meth:`fire` (the time
        source's start-up work -- run report, logs -- must not count as lateness).

        :raises RuntimeError: after the first :meth:`fire`
        """
        if self.fired != 1:
            raise RuntimeError('the deadline grid is restarted before its first tick only')
        self.t0_ns = int(t0_ns)
        self._ticks[0] = self.t0_ns

    def due(self, k: int) -> int:
        """Deadline ``k`` [ns]: ``t0 + k * T`` (computed, never accumulated)."""
        return self.t0_ns + k * self.period_ns

    @property
    def due_ns(self) -> int:
        """The next deadline [ns]."""
        return self.t0_ns + self.k * self.period_ns

    def delay_ns(self, now_ns: int, lead_ns: int = 0) -> int:
        """How long to wait from ``now_ns`` to ``lead_ns`` before the next deadline [ns]
        (0 when that instant has passed)."""
        d = self.t0_ns + self.k * self.period_ns - lead_ns - now_ns
        return d if d > 0 else 0

    def fire(self, now_ns: int) -> int:
        """A tick woke at ``now_ns`` [ns]: log it and move to the next deadline ahead.

        :returns: the deadlines skipped by this tick (0 when it woke less than one period
            after its deadline)
        """
        late = now_ns - (self.t0_ns + self.k * self.period_ns)
        skipped = late // self.period_ns if late >= self.period_ns else 0
        if skipped:
            late -= skipped * self.period_ns     # the tick serves the newest passed deadline
            self.missed += skipped
        self.k += skipped + 1
        i = self.fired % self._n if self._ring else self.fired
        if i < self._n:
            self._ticks[i] = now_ns
            self._late[i] = late
        if late > self.late_max_ns:
            self.late_max_ns = late
        self.fired += 1
        return skipped

    def stats(self) -> PeriodStats:
        """Statistics of the ticks logged (the start instant is tick 0; its lateness is
        not counted).

        :raises ValueError: before the first :meth:`fire`
        """
        n = min(self.fired, self._n)
        if self._ring and self.fired > self._n:
            start = self.fired % self._n
            ticks = [*self._ticks[start:], *self._ticks[:start]]
            late = [*self._late[start:], *self._late[:start]]
        else:
            ticks, late = list(self._ticks[:n]), list(self._late[1:n])
        return period_stats(ticks, self.period_ns, late, self.missed, self.late_max_ns)
