"""Realtime acceptance of one torque command input, free of rclpy.

In realtime the time source applies, at each step, the newest command *by stamp* that is
of this run (its ``run_id``: :func:`~unicycle_lockstep.stamp_gate.foreign_run`), on the step
grid, finite, not stamped in the future (a command answers sensors already published)
and not older than ``max_age`` periods.  Everything else is refused with a
reason.  When no acceptable command is fresh (the publisher died, hung or its messages
are lost) the slot applies its loss policy for ``grace`` periods and then reports the
input *lost*: the robot is uncontrolled on that axis (the time master ends the run).

Loss policies (value applied while the input is stale, after the last fresh command
``u``, ``a`` periods after it went stale):

* ``zero``: 0 N·m;
* ``hold``: ``u`` (zero-order hold of the last command);
* ``decay``: ``u · exp(-a / decay_periods)``.

Which one keeps the robot up longest was measured on the plant core
(``test/test_command_loss.py``, ``docs/design.md#time``): the default is chosen from it.
Stamps and the period are integer nanoseconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .stamp_gate import DEFAULT_TOLERANCE_NS, foreign_run, snap_to_grid

__all__ = ['LOSS_POLICIES', 'CommandSlot', 'SlotOutput']

LOSS_POLICIES = ('zero', 'hold', 'decay')


@dataclass(frozen=True)
class SlotOutput:
    """The command of one step.

    :param value: torque to apply [N·m]
    :param state: ``fresh`` (an accepted command within ``max_age``), ``grace`` (stale:
        the loss policy), ``lost`` (stale beyond the grace: uncontrolled), ``none`` (no
        command accepted yet)
    :param age_periods: periods since the applied command's stamp (``-1``: none yet)
    """

    value: float
    state: str
    age_periods: int


class CommandSlot:
    """The accepted commands of one input.

    :param name: the input (for reasons), e.g. ``wheel``
    :param period_ns: step period [ns]
    :param max_age: a command older than this many periods is stale
    :param grace: periods of the loss policy before the input is reported lost
    :param policy: one of :data:`LOSS_POLICIES`
    :param decay_periods: time constant of ``decay`` [periods]
    :param run_id: the run's id (``graph.run_id``): a command carrying another is refused
        (0: not checked)
    :param topic: the input's topic (for reasons)
    """

    def __init__(self, name: str, period_ns: int, max_age: int, grace: int,
                 policy: str = 'hold', decay_periods: float = 4.0, run_id: int = 0,
                 topic: str = '') -> None:
        if policy not in LOSS_POLICIES:
            raise ValueError(f'loss policy {policy!r}: expected one of {", ".join(LOSS_POLICIES)}')
        if max_age < 0 or grace < 0 or period_ns <= 0 or decay_periods <= 0:
            raise ValueError(f'{name}: period_ns, max_age, grace, decay_periods must be '
                             f'positive (got {period_ns}, {max_age}, {grace}, {decay_periods})')
        self.name = name
        self.run_id = run_id
        self._what = f'{name} command on {topic}' if topic else f'{name} command'
        self._period = period_ns
        self.max_age = max_age
        self.grace = grace
        self.policy = policy
        self._tau = decay_periods
        self.stamp: int | None = None     # stamp of the newest accepted command [ns]
        self.value = 0.0
        self.refused = 0

    def offer(self, stamp_ns: int, value: float, now_stamp_ns: int,
              run_id: int | None = None) -> str | None:
        """A command arrived while the current step is ``now_stamp_ns``: accept it, or
        return why not (``None``: accepted or merely older than the newest).

        :param run_id: the command's ``run_id`` (``None``: not checked)
        """
        if run_id != self.run_id and run_id is not None and self.run_id:
            reason: str | None = foreign_run(self.run_id, run_id)
        else:
            reason = self._check(stamp_ns, value, now_stamp_ns)
        if reason is not None:
            self.refused += 1
            return f'{self._what} refused: {reason}'
        snapped = snap_to_grid(stamp_ns, self._period, DEFAULT_TOLERANCE_NS)
        assert snapped is not None
        if self.stamp is None or snapped > self.stamp:
            self.stamp, self.value = snapped, float(value)
        return None

    def _check(self, stamp_ns: int, value: float, now_stamp_ns: int) -> str | None:
        if not math.isfinite(value):
            return f'non-finite torque {value!r}'
        snapped = snap_to_grid(stamp_ns, self._period, DEFAULT_TOLERANCE_NS)
        if snapped is None:
            return f'stamp {stamp_ns} ns off the step grid ({self._period} ns)'
        ahead = (snapped - now_stamp_ns) // self._period
        if ahead > 0:
            return (f'stamped {ahead} period(s) in the future (stamp {stamp_ns} ns, '
                    f'current step {now_stamp_ns} ns)')
        age = (now_stamp_ns - snapped) // self._period
        if age > self.max_age:
            return f'{age} periods old (more than {self.max_age})'
        return None

    def at(self, step_stamp_ns: int) -> SlotOutput:
        """The command for the step stamped ``step_stamp_ns``."""
        if self.stamp is None:
            return SlotOutput(0.0, 'none', -1)
        age = (step_stamp_ns - self.stamp) // self._period
        if age <= self.max_age:
            return SlotOutput(self.value, 'fresh', age)
        stale = age - self.max_age
        if self.policy == 'zero':
            value = 0.0
        elif self.policy == 'hold':
            value = self.value
        else:
            value = self.value * math.exp(-stale / self._tau)
        return SlotOutput(value, 'grace' if stale <= self.grace else 'lost', age)
