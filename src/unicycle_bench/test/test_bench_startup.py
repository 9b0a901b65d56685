"""The start-up bench block's bookkeeping (no process started): trace lines -> table."""

from __future__ import annotations

from unicycle_bench.bench_startup import StartupResult, format_startup, read_trace
from unicycle_lockstep.readiness import STARTUP_TRACE_ENV, startup_trace


def test_trace_lines_written_by_processes_are_read_back(tmp_path, monkeypatch):
    monkeypatch.setenv(STARTUP_TRACE_ENV, str(tmp_path))
    startup_trace('spawn', 'plant', 10.0)
    startup_trace('matched', '/unicycle/plant', 12.25)
    (tmp_path / 'startup.log').open('a').write('garbage\n')       # a torn line is skipped
    lines = read_trace(tmp_path / 'startup.log')
    assert [(ev, t, n) for _pid, ev, t, n in lines] == [
        ('spawn', 10.0, 'plant'), ('matched', 12.25, '/unicycle/plant')]
    assert read_trace(tmp_path / 'missing.log') == []


def test_table_has_a_row_per_node_and_marks_what_was_not_measured():
    res = StartupResult(alone={'plant': {'imported': 0.5, 'constructed': 0.75}},
                        graph={'plant': {'imported': 1.0, 'constructed': 1.5, 'matched': 2.0,
                                         'step0': 2.01}},
                        graph_total={'runner start -> step 0': 2.5}, runs=3,
                        load=(1.0, 2.0, 3.0))
    text = '\n'.join(format_startup(res))
    assert '| plant | 0.50 | 0.75 | 1.00 | 1.50 | 2.00 | 2.01 |' in text
    assert '| recorder | – | – | – | – | – | – |' in text
    assert '| runner start -> step 0 | 2.50 |' in text and 'Median of 3 runs' in text
