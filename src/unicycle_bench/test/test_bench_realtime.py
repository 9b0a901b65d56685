"""The realtime bench row reads the deadline loop's figures from the run report."""

import dataclasses

from unicycle_bench.bench_realtime import format_pacing, pacing_from_run
from unicycle_scenario.report import REPORT_FILE, RunReport, write_run_report


def test_pacing_from_the_run_report_and_its_table(tmp_path):
    jitter = {'p50_ms': 0.018, 'p99_ms': 0.22, 'max_ms': 0.36, 'late_p50_ms': 0.05,
              'late_p99_ms': 0.25, 'late_max_ms': 0.4, 'missed_periods': 0,
              'missed_deadlines': 2, 'gc_count': 1000, 'gc_mean_ms': 0.01, 'gc_max_ms': 0.17}
    write_run_report(tmp_path / REPORT_FILE, RunReport(
        status='complete', exit_code=0, mode='realtime', steps=1093, sim_time=60.0,
        wall_time=60.1, real_time_factor=0.9983, jitter=jitter))
    p = pacing_from_run(tmp_path)
    assert (p.jitter_p50_ms, p.jitter_p99_ms, p.jitter_max_ms) == (0.018, 0.22, 0.36)
    assert (p.late_p50_ms, p.late_p99_ms, p.late_max_ms) == (0.05, 0.25, 0.4)
    assert p.missed_periods == 0 and p.missed_deadlines == 2 and p.gc_max_ms == 0.17
    p = dataclasses.replace(p, duration=60.0, load=(7.0, 8.0), rt_priority=50)
    text = '\n'.join(format_pacing(p))
    assert '60 s' in text and 'SCHED_FIFO 50' in text and 'load average 7.00' in text
    assert '| period error \\|period − T\\| | 0.018 | 0.220 | 0.360 |' in text
    assert '| lateness after the deadline | 0.050 | 0.250 | 0.400 |' in text
    assert 'deadlines skipped **2**' in text and 'real-time factor **0.9983×**' in text
