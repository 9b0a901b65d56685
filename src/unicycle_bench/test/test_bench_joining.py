"""The tools-joining row's parsing and table (the run itself is a bench, not a test)."""

from unicycle_bench.bench_joining import JoiningResult, count_stale_refusals, format_joining

# plant log lines as the time master writes them (the first of a burst alone, then the
# rest with their count); a foreign-run refusal is not a stale one
LOG = '''[INFO] [1.0] [unicycle.plant]: realtime started
[WARN] [2.0] [unicycle.plant]: wheel command on /unicycle/wheel/torque_cmd refused: 5 periods \
old (more than 3) (1 refused since the last report, 1 in all)
[WARN] [2.5] [unicycle.plant]: wheel command on /unicycle/wheel/torque_cmd refused: 4 periods \
old (more than 3) (3 refused since the last report, 4 in all)
[WARN] [3.0] [unicycle.plant]: turntable command on /unicycle/turntable/torque_cmd refused: \
run id 7, not this run's 3 (1 refused since the last report, 5 in all)
[WARN] [4.0] [unicycle.plant]: turntable command on /unicycle/turntable/torque_cmd refused: \
6 periods old (more than 3)
'''


def test_stale_refusals_are_counted_with_their_bursts_and_nothing_else():
    assert count_stale_refusals(LOG) == 1 + 3 + 1
    assert count_stale_refusals('') == 0


def test_the_row_names_scheduler_load_losses_and_pacing():
    r = JoiningResult(duration=60.0, every=10.0, joiners=5, joy_published=100, joy_counted=97,
                      joy_recorded=100, stale_refused=2, jitter_p99_ms=0.5, jitter_max_ms=3.0,
                      missed_periods=0, rt_priority=50, busy=True, load=(1.0, 2.0))
    assert r.joy_lost == 3
    (row,) = [line for line in format_joining([r]) if line.startswith('| SCHED_FIFO')]
    assert '| SCHED_FIFO 50, every node | busy loop | 60 | 5 | 2 | 3 of 100 | 0 | 0.500 |' in row
