"""Lockstep time base: t_k = k * period in integer nanoseconds (no drift, DESIGN §3)."""

from __future__ import annotations

__all__ = ['period_ns', 'stamp_ns', 'step_index']


def period_ns(sample_rate: float) -> int:
    """Sample period [ns] for ``sample_rate`` [Hz]; 18.2 Hz gives 54 945 055 ns."""
    if not sample_rate > 0.0:
        raise ValueError(f'sample_rate = {sample_rate!r} must be > 0 Hz')
    return round(1e9 / sample_rate)


def stamp_ns(k: int, period: int) -> int:
    """Stamp of step ``k`` [ns]."""
    return k * period


def step_index(stamp: int, period: int) -> int:
    """Step index of a stamp; raises ``ValueError`` when the stamp is not on the grid."""
    k, rest = divmod(stamp, period)
    if rest:
        raise ValueError(f'stamp {stamp} ns is not a multiple of the period {period} ns')
    return k
