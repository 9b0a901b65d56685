"""Lockstep input gating (docs/design.md, lockstep time), free of rclpy so it is unit-testable.

A participant computes step k once it holds every required input stamped t_k.  Its
step-k output is a function of its step-k inputs and its own state only, so the graph is
deterministic however messages interleave.

Re-delivery: when the plant sees no progress for a while it re-publishes step k (a
message lost at start-up, before discovery completed, would otherwise stall the graph).
A participant that already computed step k must not compute it again (its state would
advance twice): the gate reports such a repeat, and the node re-publishes its cached
step-k output instead.

Foreign or malformed stamps never stall the gate:

* the run id (docs/design.md, run id): a message of ours carries its run's ``run_id``; one with
  another (a foreign publisher, a second graph on the domain, 0: none) is refused before
  anything else, so it can neither win a step nor stall one (``run_id`` 0 at the gate: no
  run, nothing checked; inputs that cannot carry one -- ``Imu``, ``JointState`` -- are put
  without);
* the step grid: every stamp of the graph is a multiple of the period (t_k = k·period
  [ns]; in realtime k counts from a grid-aligned origin).  A stamp within
  ``tolerance_ns`` of a grid point is snapped to it (a publisher computing k/18.2 s is
  0.055 ns·k off the 54 945 055 ns grid: 1 ns at k = 10, 55 µs at k = 10⁶); one
  farther off is refused and reported (``on_refuse``);
* a step fires when its inputs are complete; inputs of *older* stamps still incomplete
  then can never complete (in lockstep the time source publishes step k + 1 only after
  step k) and are dropped, reported.  When several stamps are complete at once (realtime,
  a late "latest" input) only the newest fires;
* the first message of an input for a stamp is kept; a different second one is refused
  (in lockstep the graph's own setpoint runs a step ahead, so a foreign one comes later);
* at most ``max_pending`` stamps are held; beyond that the farthest-future ones are
  dropped, reported, so never-reached stamps cannot grow memory;
* ``in_order`` (an observer off the step path, in lockstep: the robot view): a newer
  complete stamp waits for the older ones instead of dropping them, and every stamp fires
  in order; beyond ``max_pending`` the *oldest* incomplete one is dropped.  An observer
  lagging behind a lockstep run catches up on a backlog, and once (the robot view
  stopped for 40 steps on a loaded machine) newer steps of it completed before older
  ones: dropping the older lost 34 of the 40 views;
* "latest" inputs (the setpoint in realtime) keep the few newest values by stamp; a step
  uses the newest one stamped at or before the step (a setpoint applies from its stamp
  on), and waits while there is none.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ['DEFAULT_TOLERANCE_NS', 'DEFAULT_MAX_PENDING', 'FOREIGN_RUN', 'StampGate',
           'foreign_run', 'snap_to_grid']

#: a stamp this close to a grid point is snapped to it [ns] (1 ms: the k/18.2 s float
#: drift stays below it for 18·10⁶ steps, 11 days; a real misalignment is refused)
DEFAULT_TOLERANCE_NS = 1_000_000
#: pending stamps held at most (lockstep holds one or two: the setpoint runs a step ahead)
DEFAULT_MAX_PENDING = 16
#: "latest" values kept per input (the newest by stamp)
LATEST_DEPTH = 8


#: how the reason for a message of another run begins
FOREIGN_RUN = 'foreign run id'


def foreign_run(expected: int, got: int | None) -> str | None:
    """Why a message carrying ``got`` is not of the run ``expected`` (``None``: it is, or
    nothing is checked -- ``expected`` 0 or a message without a run id)."""
    if not expected or got is None or got == expected:
        return None
    return (f'{FOREIGN_RUN} {got}{" (none)" if got == 0 else ""}, expected {expected}: '
            'a message of another run or of a foreign publisher')


def snap_to_grid(stamp_ns: int, period_ns: int, tolerance_ns: int) -> int | None:
    """The grid point ``k * period_ns`` nearest to ``stamp_ns``, ``None`` when it is
    farther than ``tolerance_ns`` [ns]."""
    k = (stamp_ns + period_ns // 2) // period_ns
    snapped = k * period_ns
    return snapped if abs(stamp_ns - snapped) <= tolerance_ns else None


class StampGate:
    """Collect inputs by stamp; fire once per stamp when all required inputs are present.

    :param exact: input names that must carry exactly the stamp of the step.
    :param latest: input names for which the newest value stamped at or before the step
        is used (the setpoint in realtime mode); the step waits until there is one.
    :param on_step: ``on_step(stamp_ns, inputs)`` called once per completed stamp, in
        increasing stamp order; ``inputs`` maps every input name to its message.
    :param on_repeat: ``on_repeat(stamp_ns)`` called when an exact input arrives again for
        the stamp last fired (re-delivery); the node re-publishes its cached output.
    :param trigger: the exact input whose repeat calls ``on_repeat`` (default: the first).
    :param period_ns: the step grid [ns]; ``None``: stamps are taken as they are
    :param tolerance_ns: snap stamps within this of the grid [ns]
    :param max_pending: most stamps held at once
    :param on_refuse: ``on_refuse(name, stamp_ns, reason)`` for every input refused or
        dropped (another run's, off the grid, never completed, beyond ``max_pending``)
    :param run_id: the run's id (``graph.run_id``); 0: not checked
    :param in_order: fire every stamp, in order, a newer complete one waiting for the
        older ones (see the module docstring)
    """

    def __init__(self, exact: Sequence[str], on_step: Callable[[int, dict[str, Any]], None],
                 latest: Sequence[str] = (), on_repeat: Callable[[int], None] | None = None,
                 trigger: str | None = None, period_ns: int | None = None,
                 tolerance_ns: int = DEFAULT_TOLERANCE_NS,
                 max_pending: int = DEFAULT_MAX_PENDING,
                 on_refuse: Callable[[str, int, str], None] | None = None,
                 run_id: int = 0, in_order: bool = False) -> None:
        if not exact:
            raise ValueError('a StampGate needs at least one exact input')
        if max_pending < 2:
            raise ValueError(f'max_pending = {max_pending}: expected >= 2')
        self._exact = tuple(exact)
        self._latest_names = tuple(latest)
        self._on_step = on_step
        self._on_repeat = on_repeat
        self._trigger = trigger or self._exact[0]
        self._period = period_ns
        self._tolerance = tolerance_ns
        self._max_pending = max_pending
        self._on_refuse = on_refuse
        self.run_id = run_id
        self._pending: dict[int, dict[str, Any]] = {}
        self._latest: dict[str, list[tuple[int, Any]]] = {n: [] for n in self._latest_names}
        self.last_stamp: int | None = None
        self.refused = 0          # inputs refused or dropped so far
        self._in_order = in_order
        self._floor: int | None = None      # in_order: the newest stamp dropped

    def set_grid(self, period_ns: int) -> None:
        """Set the step grid [ns] (before the first input)."""
        if period_ns <= 0:
            raise ValueError(f'period_ns = {period_ns}: expected > 0 ns')
        self._period = period_ns

    def snap(self, name: str, stamp_ns: int) -> int | None:
        """``stamp_ns`` on the grid, or ``None`` (refused and reported) when too far off."""
        if self._period is None:
            return stamp_ns
        snapped = snap_to_grid(stamp_ns, self._period, self._tolerance)
        if snapped is None:
            self._refuse(name, stamp_ns, f'stamp {stamp_ns} ns is off the step grid '
                                         f'({self._period} ns) by more than '
                                         f'{self._tolerance} ns')
        return snapped

    def put(self, name: str, stamp_ns: int, msg: Any, run_id: int | None = None) -> None:
        """Offer one input message; may call ``on_step``.

        :param run_id: the message's ``run_id`` (``None``: its type has none)
        """
        if run_id != self.run_id and run_id is not None and self.run_id:
            self._refuse(name, stamp_ns, str(foreign_run(self.run_id, run_id)))
            return
        stamp = self.snap(name, stamp_ns)
        if stamp is None:
            return
        if name in self._latest_names:
            values = self._latest[name]
            stamps = [s for s, _ in values]
            i = bisect.bisect_right(stamps, stamp)
            if i and stamps[i - 1] == stamp:
                values[i - 1] = (stamp, msg)        # a newer message for the same stamp
            else:
                values.insert(i, (stamp, msg))
            del values[:-LATEST_DEPTH]
            self._flush()
            return
        if self.last_stamp is not None and stamp <= self.last_stamp:
            if stamp == self.last_stamp and name == self._trigger and self._on_repeat:
                self._on_repeat(stamp)
            return  # late or repeated input for a step already computed
        if self._floor is not None and stamp <= self._floor:
            return  # an input of a step dropped (in_order)
        have = self._pending.setdefault(stamp, {})
        if name in have:                 # the first message of a (name, stamp) is kept
            if have[name] != msg:
                self._refuse(name, stamp, 'a second, different message for this step '
                                          '(the first is kept)')
            return
        have[name] = msg
        while len(self._pending) > self._max_pending:
            if self._in_order:
                old = min(self._pending)
                self._floor = old if self._floor is None else max(self._floor, old)
                for n in self._pending.pop(old):
                    self._refuse(n, old, f'more than {self._max_pending} stamps pending: '
                                         'the oldest one is dropped')
                continue
            far = max(self._pending)
            for n in self._pending.pop(far):
                self._refuse(n, far, f'more than {self._max_pending} stamps pending: the '
                                     'farthest-future one is dropped')
        self._flush()

    @property
    def waiting(self) -> bool:
        """``True`` when some input of a step not yet computed has arrived."""
        return bool(self._pending)

    @property
    def pending_stamps(self) -> list[int]:
        """Stamps held, oldest first [ns]."""
        return sorted(self._pending)

    def missing(self) -> list[str]:
        """Inputs still missing for the oldest pending stamp (for stall reports)."""
        if not self._pending:
            return list(self._exact) + [n for n in self._latest_names if not self._latest[n]]
        stamp = min(self._pending)
        have = self._pending[stamp]
        return [n for n in self._exact if n not in have] + \
            [n for n in self._latest_names if self._latest_at(n, stamp) is None]

    def _latest_at(self, name: str, stamp: int) -> Any | None:
        values = self._latest[name]
        i = bisect.bisect_right([s for s, _ in values], stamp)
        return values[i - 1][1] if i else None

    def _refuse(self, name: str, stamp: int, reason: str) -> None:
        self.refused += 1
        if self._on_refuse is not None:
            self._on_refuse(name, stamp, reason)

    def _complete(self, stamp: int) -> dict[str, Any] | None:
        have = self._pending[stamp]
        if len(have) < len(self._exact):
            return None
        if not self._latest_names:
            return have
        extra = {n: self._latest_at(n, stamp) for n in self._latest_names}
        if any(v is None for v in extra.values()):
            return None
        return {**have, **extra}

    def _flush(self) -> None:
        if self._in_order:
            while self._pending:
                oldest = min(self._pending)
                got = self._complete(oldest)
                if got is None:
                    return
                del self._pending[oldest]
                self.last_stamp = oldest
                self._on_step(oldest, got)
            return
        ready = [s for s in sorted(self._pending, reverse=True) if self._complete(s) is not None]
        if not ready:
            return
        stamp = ready[0]                           # the newest complete stamp fires
        got = self._complete(stamp)
        assert got is not None
        for old in [s for s in self._pending if s < stamp]:
            for n in self._pending.pop(old):
                self._refuse(n, old, f'step {old} ns never completed (step {stamp} ns did)')
        del self._pending[stamp]
        self.last_stamp = stamp
        self._on_step(stamp, got)
