"""Priority multiplexer of live setpoint sources, with timeouts (twist_mux semantics).

Each source has a priority (higher wins) and a timeout: a source is *live* while its last
demand is younger than its timeout and it has not been withdrawn (a released dead-man
withdraws ``joy`` at once, without waiting for the timeout).  The active source is the
live one of highest priority; with none live the caller falls back (scenario timeline or
failsafe).  Times are seconds of one monotonic clock chosen by the caller (sim time in
lockstep, steady time in realtime).  No ROS dependency.
"""

from __future__ import annotations

from dataclasses import dataclass

from .operator_command import OperatorCommand

__all__ = ['SourceSpec', 'SourceMux', 'Lost']


@dataclass(frozen=True, slots=True)
class SourceSpec:
    """One live source.

    :param name: e.g. ``'joy'``, ``'cmd_vel'``, ``'setpoint_in'``.
    :param priority: higher wins [1].
    :param timeout: demand goes stale after this long [s].
    """

    name: str
    priority: int
    timeout: float


@dataclass(frozen=True, slots=True)
class Lost:
    """Why a source stopped being live.

    :param source: its name.
    :param reason: ``'timed out after 0.5 s'`` or ``'withdrawn: ...'``.
    """

    source: str
    reason: str


class SourceMux:
    """Selects the live source of highest priority.

    :param sources: the sources; names and priorities must be unique.
    :raises ValueError: on a duplicate name or priority.
    """

    def __init__(self, sources: list[SourceSpec]) -> None:
        names = [s.name for s in sources]
        prios = [s.priority for s in sources]
        if len(set(names)) != len(names) or len(set(prios)) != len(prios):
            raise ValueError(f'source names and priorities must be unique: {sources}')
        self._specs = {s.name: s for s in sorted(sources, key=lambda s: -s.priority)}
        self._last: dict[str, tuple[float, OperatorCommand]] = {}
        self._withdrawn: dict[str, str] = {}

    @property
    def names(self) -> tuple[str, ...]:
        """Source names, highest priority first."""
        return tuple(self._specs)

    def offer(self, source: str, t: float, command: OperatorCommand) -> None:
        """A fresh demand from ``source`` at time ``t`` [s].

        :raises KeyError: for an unknown source.
        """
        if source not in self._specs:
            raise KeyError(f'unknown setpoint source {source!r}; known: {", ".join(self._specs)}')
        self._last[source] = (t, command)
        self._withdrawn.pop(source, None)

    def withdraw(self, source: str, reason: str) -> None:
        """``source`` stops being live now (e.g. its dead-man was released)."""
        if self._last.pop(source, None) is not None:
            self._withdrawn[source] = reason

    def active(self, t: float) -> tuple[str, OperatorCommand] | None:
        """The live source of highest priority at time ``t`` [s] and its last demand."""
        for name, spec in self._specs.items():
            last = self._last.get(name)
            if last is not None and t - last[0] <= spec.timeout:
                return name, last[1]
        return None

    def why_not_live(self, source: str, t: float) -> Lost | None:
        """Why ``source`` is not live at ``t`` (``None`` when it is, or never was)."""
        if source in self._withdrawn:
            return Lost(source, f'withdrawn: {self._withdrawn[source]}')
        last = self._last.get(source)
        if last is not None and t - last[0] > self._specs[source].timeout:
            return Lost(source, f'timed out after {self._specs[source].timeout:g} s')
        return None
