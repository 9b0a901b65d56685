"""The absolute-deadline loop of the realtime time source, on a fake clock."""

import random
import tracemalloc

import pytest

from unicycle_lockstep.deadline import RING, DeadlineLoop, period_stats
from unicycle_lockstep.lockstep_master import Advance, Finish, LockstepMaster, MasterConfig

T = 54_945_055                      # the 18.2 Hz period [ns]
T0 = 1_234_567_890_123              # an arbitrary monotonic start [ns]


def test_no_drift_over_1e5_ticks_of_a_late_waking_clock():
    """Every wake-up is 0-3 ms late; the deadlines stay exactly t0 + k*T, while a relative
    timer (next = wake-up + T) would have drifted by the sum of the delays."""
    rng = random.Random(13)
    loop = DeadlineLoop(T, T0, capacity=100_002)
    relative_next = T0 + T
    for _ in range(100_000):
        delay = rng.randrange(0, 3_000_000)
        assert loop.fire(loop.due_ns + delay) == 0
        relative_next += delay + T          # what a timer re-armed from the wake-up does
    assert loop.due_ns == T0 + 100_001 * T  # exact: integer ns, computed, not accumulated
    assert loop.missed == 0
    assert relative_next - loop.due_ns > 100_000 * 1_000_000   # > 100 s of drift
    s = loop.stats()
    assert s.ticks == 100_001 and s.missed_deadlines == 0 and s.missed_periods == 0
    assert s.late_p50_ms == pytest.approx(1.5, abs=0.05)        # uniform 0-3 ms
    assert s.late_max_ms < 3.0
    assert s.period_max_ms < 3.0                                # |(T + d2 - d1) - T| < 3 ms


def test_missed_deadlines_are_skipped_and_counted_never_bunched():
    loop = DeadlineLoop(T, T0, capacity=20)
    assert loop.fire(T0 + T + 100) == 0 and loop.due_ns == T0 + 2 * T
    # woke 2.5 periods after deadline 2: deadlines 2 and 3 are gone, the tick serves 4
    now = T0 + 2 * T + 5 * T // 2
    assert loop.fire(now) == 2
    assert loop.missed == 2
    assert loop.due_ns == T0 + 5 * T > now                   # the next wait is ahead
    assert loop.delay_ns(now) == T0 + 5 * T - now == T // 2 + T % 2
    # one whole period late exactly is a miss too; a hair less is not
    assert loop.fire(loop.due_ns + T) == 1 and loop.missed == 3
    assert loop.fire(loop.due_ns + T - 1) == 0 and loop.missed == 3
    s = loop.stats()
    assert s.missed_deadlines == 3
    assert s.late_max_ms == pytest.approx((T - 1) * 1e-6)   # lateness after the served one


def test_each_wake_up_steps_once_in_the_master_and_skips_are_reported():
    cfg = MasterConfig(mode='realtime', period_ns=T, duration=0.5,
                       participants=('a',), inputs={'wheel': '/w'})
    m = LockstepMaster(cfg, 0.0)
    m.priming = True
    m._fired[0] = {'wheel': 'w'}                 # step 0 answered: the clock starts
    m.command('wheel', 0, 'w', 100.0)
    assert m.started and m.pacing is not None and m.pacing.t0_ns == 100 * 10**9
    k, fin = 0, None
    while fin is None:
        due = m.pacing.due_ns
        now = due + (3 * T if k == 3 else 200_000)       # one wake-up 3 periods late
        assert m.realtime_tick(now * 1e-9) == [Advance(k, None)]   # one step per wake-up
        out = m.advanced(now * 1e-9)
        k += 1
        fin = next((a for a in out if isinstance(a, Finish)), None)
    assert fin.report.jitter['missed_deadlines'] == 3
    assert fin.values['missed_deadlines'] == '3'
    assert fin.report.jitter['late_p50_ms'] == pytest.approx(0.2, abs=1e-3)
    assert 'missed deadlines 3' in fin.report.message
    # skipped deadlines leave simulated time behind the wall clock: 10 steps in 13 periods
    assert fin.report.steps == 10
    assert fin.report.real_time_factor == pytest.approx(10 / 13, abs=1e-3)


def test_the_tick_log_does_not_grow_on_the_period_path():
    loop = DeadlineLoop(T, T0)                   # unlimited run: a ring of RING ticks
    for _ in range(1000):
        loop.fire(loop.due_ns + 1000)
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for _ in range(20_000):
        loop.fire(loop.due_ns + 1000)
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    assert grown < 2_000, grown                  # bytes: nothing kept per tick


def test_an_unlimited_run_keeps_the_newest_ticks_and_counts_all():
    loop = DeadlineLoop(T, T0)
    for i in range(RING + 500):
        late = 40 * T if i == 10 else 1000       # an early miss, out of the ring later
        loop.fire(loop.due_ns + late)
    s = loop.stats()
    assert s.ticks == RING
    assert s.missed_deadlines == 40              # counted over the whole run
    assert s.late_max_ms == pytest.approx(1000e-6)  # the miss served its newest deadline
    assert s.period_max_ms == pytest.approx(0.0)


def test_the_grid_restarts_only_before_its_first_tick():
    loop = DeadlineLoop(T, T0)
    loop.restart(T0 + 80_000_000)                # start-up work took 80 ms: not lateness
    assert loop.due_ns == T0 + 80_000_000 + T
    assert loop.fire(loop.due_ns + 10) == 0
    with pytest.raises(RuntimeError, match='before its first tick'):
        loop.restart(T0)


def test_lead_and_bad_arguments():
    loop = DeadlineLoop(T, T0, first=1)
    assert loop.delay_ns(T0, lead_ns=2_000_000) == T - 2_000_000
    assert loop.delay_ns(T0 + T) == 0 and loop.due(7) == T0 + 7 * T
    with pytest.raises(ValueError, match='period_ns'):
        DeadlineLoop(0, T0)
    with pytest.raises(ValueError, match='capacity'):
        DeadlineLoop(T, T0, capacity=-1)
    with pytest.raises(ValueError, match='at least 2 ticks'):
        period_stats([T0], T)


def test_period_statistics_match_the_old_definition():
    ticks = [0]
    for d in [T] * 197 + [T + 1_000_000, T + 2_000_000, 2 * T]:
        ticks.append(ticks[-1] + d)
    s = period_stats(ticks, T)
    assert s.period_p99_ms == pytest.approx(2.0) and s.period_max_ms == pytest.approx(T * 1e-6)
    assert s.period_p50_ms == 0.0 and s.missed_periods == 1
