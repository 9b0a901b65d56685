"""Lockstep time base: the one definition of the sample period (docs/design.md, lockstep time).

Every stamp of the graph is on the grid t_k = k · T in integer nanoseconds, with
``T = period_ns(f_s) = round(1e9 / f_s)`` (18.2 Hz: 54 945 055 ns), so stamps never drift
and two runs compare bit for bit.  Names carry their unit: ``*_ns`` integers [ns].  The
control design uses the period in seconds, :attr:`unicycle_model.params.RobotParams.sample_period_s`
= 1/f_s exactly (not ``period_ns * 1e-9``: they differ by < 0.5 ns, a 1e-8 relative
difference that no design resolves, and keeping 1/f_s keeps the designs bit-identical).
"""

from __future__ import annotations

__all__ = ['period_ns', 'stamp_ns', 'step_index']


def period_ns(sample_rate: float) -> int:
    """Sample period [ns] of the lockstep grid for ``sample_rate`` [Hz]; 18.2 Hz gives
    54 945 055 ns.

    :raises ValueError: when ``sample_rate`` is not > 0 Hz
    """
    if not sample_rate > 0.0:
        raise ValueError(f'sample_rate = {sample_rate!r} must be > 0 Hz')
    return round(1e9 / sample_rate)


def stamp_ns(k: int, period_ns: int) -> int:
    """Stamp [ns] of step ``k`` on the grid of period ``period_ns`` [ns]."""
    return k * period_ns


def step_index(stamp_ns: int, period_ns: int) -> int:
    """Step index k of a stamp [ns] on the grid of period ``period_ns`` [ns].

    :raises ValueError: when the stamp is not on the grid
    """
    k, rest = divmod(stamp_ns, period_ns)
    if rest:
        raise ValueError(f'stamp {stamp_ns} ns is not a multiple of the period {period_ns} ns')
    return k
