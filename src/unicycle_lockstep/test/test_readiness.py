"""``unicycle_lockstep.readiness``: the ``matched`` value and the start-up trace."""

from __future__ import annotations

from unicycle_lockstep.readiness import (
    STARTUP_TRACE_ENV,
    format_matched,
    parse_matched,
    startup_trace,
    unmatched,
)


def test_matched_round_trip_and_malformed_items_skipped():
    text = format_matched([('sub', '/clock', 1), ('pub', '/unicycle/imu', 4)])
    assert text == 'pub /unicycle/imu=4;sub /clock=1'
    assert parse_matched(text) == {'pub /unicycle/imu': 4, 'sub /clock': 1}
    assert parse_matched('pub /a=x;;=3;sub /b=2;nonsense') == {'sub /b': 2}


def test_unmatched_names_what_is_short():
    assert unmatched({'pub /a': 2}, {'pub /a': 2, 'sub /b': 1}) == ['sub /b 0/1']
    assert unmatched({'pub /a': 3}, {'pub /a': 2}) == []


def test_trace_only_when_asked(tmp_path, monkeypatch):
    monkeypatch.delenv(STARTUP_TRACE_ENV, raising=False)
    startup_trace('imported', 'x')
    assert not (tmp_path / 'startup.log').exists()
    monkeypatch.setenv(STARTUP_TRACE_ENV, str(tmp_path))
    startup_trace('imported', 'x')
    startup_trace('matched', '/unicycle/x', 12.5)
    lines = (tmp_path / 'startup.log').read_text().splitlines()
    assert lines[0].split()[1:2] == ['imported'] and lines[1].split()[1:] == [
        'matched', '12.500000', '/unicycle/x']
