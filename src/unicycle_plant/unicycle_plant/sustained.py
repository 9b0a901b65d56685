"""A condition that lasts: when to report it again (pure).

The plant reports a turntable over-speed when it starts (a flag change on
``/diagnostics``); a run-away turntable stays over the limit for minutes, so the plant
also says how long it has lasted, once per ``mark`` periods of it.
"""

from __future__ import annotations

__all__ = ['Sustained']


class Sustained:
    """Counts consecutive periods of a condition.

    :param mark: report every ``mark`` consecutive periods (>= 1)
    """

    def __init__(self, mark: int) -> None:
        if mark < 1:
            raise ValueError(f'mark = {mark}: expected >= 1 period')
        self.mark = mark
        self.periods = 0

    def update(self, active: bool) -> int | None:
        """One period: the number of consecutive periods so far when it is a multiple of
        ``mark`` (report it), else ``None``; an inactive period resets the count."""
        self.periods = self.periods + 1 if active else 0
        return self.periods if self.periods and self.periods % self.mark == 0 else None
