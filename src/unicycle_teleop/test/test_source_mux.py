"""twist_mux semantics of the live sources: priority, timeout, withdrawal."""

from __future__ import annotations

import pytest

from unicycle_teleop.operator_command import (
    OperatorCommand,
    Refusal,
    setpoint_command,
    twist_command,
)
from unicycle_teleop.source_mux import SourceMux, SourceSpec

A, B = OperatorCommand(1.0, heading=0.0), OperatorCommand(2.0, heading=0.0)


def mux():
    return SourceMux([SourceSpec('low', 1, 1.0), SourceSpec('high', 5, 0.5)])


def test_highest_live_priority_wins_until_it_times_out():
    m = mux()
    assert m.active(0.0) is None
    m.offer('low', 0.0, A)
    assert m.active(0.1) == ('low', A)
    m.offer('high', 0.1, B)
    assert m.active(0.2) == ('high', B)
    assert m.active(0.6) == ('high', B)            # 0.5 s old: still live (inclusive)
    m.offer('low', 0.6, A)
    assert m.active(0.61) == ('low', A)            # high timed out
    assert 'timed out after 0.5 s' in m.why_not_live('high', 0.61).reason


def test_withdraw_is_immediate():
    m = mux()
    m.offer('high', 0.0, B)
    m.offer('low', 0.0, A)
    m.withdraw('high', 'dead-man released')
    assert m.active(0.01) == ('low', A)
    assert m.why_not_live('high', 0.01).reason == 'withdrawn: dead-man released'
    m.offer('high', 0.02, B)
    assert m.why_not_live('high', 0.02) is None


def test_unknown_and_duplicate_sources_refused():
    with pytest.raises(KeyError, match='unknown setpoint source'):
        mux().offer('nope', 0.0, A)
    with pytest.raises(ValueError):
        SourceMux([SourceSpec('a', 1, 1.0), SourceSpec('b', 1, 1.0)])


def test_twist_and_setpoint_conversion():
    cmd = twist_command(0.5, 0.2, 0.25)
    assert cmd == OperatorCommand(2.0, heading=None, heading_rate=0.2)
    assert isinstance(twist_command(float('nan'), 0.0, 0.25), Refusal)
    assert setpoint_command(3.0, 0.5) == OperatorCommand(3.0, heading=0.5)
    bad = setpoint_command(3.0, float('inf'))
    assert isinstance(bad, Refusal) and 'heading=inf' in bad.reason
    far = setpoint_command(3.3, 1e6, 100.0)
    assert isinstance(far, Refusal) and 'heading = 1e+06 rad outside [-100, 100]' in far.reason
    assert setpoint_command(3.3, -99.0, 100.0) == OperatorCommand(3.3, heading=-99.0)
