"""Lockstep input gating (DESIGN §3), free of rclpy so it is unit-testable.

A participant computes step k once it holds every required input stamped t_k.  Its
step-k output is a function of its step-k inputs and its own state only, so the graph is
deterministic however messages interleave.

Re-delivery: when the plant sees no progress for a while it re-publishes step k (a
message lost at start-up, before discovery completed, would otherwise stall the graph).
A participant that already computed step k must not compute it again (its state would
advance twice): the gate reports such a repeat, and the node re-publishes its cached
step-k output instead.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

__all__ = ['StampGate']


class StampGate:
    """Collect inputs by stamp; fire once per stamp when all required inputs are present.

    :param exact: input names that must carry exactly the stamp of the step.
    :param latest: input names for which the newest value is used whatever its stamp
        (the setpoint in realtime mode); they must have arrived at least once.
    :param on_step: ``on_step(stamp_ns, inputs)`` called once per completed stamp, in
        increasing stamp order; ``inputs`` maps every input name to its message.
    :param on_repeat: ``on_repeat(stamp_ns)`` called when an exact input arrives again for
        the stamp last fired (re-delivery); the node re-publishes its cached output.
    :param trigger: the exact input whose repeat calls ``on_repeat`` (default: the first).
    """

    def __init__(self, exact: Sequence[str], on_step: Callable[[int, dict[str, Any]], None],
                 latest: Sequence[str] = (), on_repeat: Callable[[int], None] | None = None,
                 trigger: str | None = None) -> None:
        if not exact:
            raise ValueError('a StampGate needs at least one exact input')
        self._exact = tuple(exact)
        self._latest_names = tuple(latest)
        self._on_step = on_step
        self._on_repeat = on_repeat
        self._trigger = trigger or self._exact[0]
        self._pending: dict[int, dict[str, Any]] = {}
        self._latest: dict[str, Any] = {}
        self.last_stamp: int | None = None

    def put(self, name: str, stamp_ns: int, msg: Any) -> None:
        """Offer one input message; may call ``on_step`` (possibly for several stamps)."""
        if name in self._latest_names:
            self._latest[name] = msg
            self._flush()
            return
        if self.last_stamp is not None and stamp_ns <= self.last_stamp:
            if stamp_ns == self.last_stamp and name == self._trigger and self._on_repeat:
                self._on_repeat(stamp_ns)
            return  # late or repeated input for a step already computed
        self._pending.setdefault(stamp_ns, {})[name] = msg
        self._flush()

    @property
    def waiting(self) -> bool:
        """``True`` when some input of a step not yet computed has arrived."""
        return bool(self._pending)

    def missing(self) -> list[str]:
        """Inputs still missing for the oldest pending stamp (for stall reports)."""
        absent = [n for n in self._latest_names if n not in self._latest]
        if not self._pending:
            return list(self._exact) + absent
        have = self._pending[min(self._pending)]
        return [n for n in self._exact if n not in have] + absent

    def _flush(self) -> None:
        if len(self._latest) < len(self._latest_names):
            return
        while self._pending:
            stamp = min(self._pending)
            have = self._pending[stamp]
            if len(have) < len(self._exact):
                return
            del self._pending[stamp]
            self.last_stamp = stamp
            if self._latest:
                have = {**have, **self._latest}
            self._on_step(stamp, have)
