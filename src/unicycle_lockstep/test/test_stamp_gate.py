"""StampGate: one computation per stamp, in order, repeats answered from the cache."""

import pytest

from unicycle_lockstep.stamp_gate import (
    DEFAULT_MAX_PENDING,
    DEFAULT_TOLERANCE_NS,
    StampGate,
    snap_to_grid,
)


def make(latest=()):
    fired, repeats = [], []
    gate = StampGate(['imu', 'js'], lambda s, got: fired.append((s, dict(got))),
                     latest=latest, on_repeat=repeats.append)
    return gate, fired, repeats


def test_fires_once_when_all_exact_inputs_of_a_stamp_are_present():
    gate, fired, _ = make()
    gate.put('imu', 10, 'a')
    assert fired == []
    gate.put('js', 10, 'b')
    assert fired == [(10, {'imu': 'a', 'js': 'b'})]
    gate.put('js', 10, 'b2')  # late duplicate: ignored
    assert len(fired) == 1


def test_inputs_of_a_future_stamp_wait_and_fire_in_order():
    gate, fired, _ = make()
    gate.put('imu', 20, 'a20')
    gate.put('js', 20, 'b20')  # stamp 20 complete, nothing older pending -> fires
    gate.put('imu', 30, 'a30')
    gate.put('js', 30, 'b30')
    assert [s for s, _ in fired] == [20, 30]


def test_repeat_of_the_last_stamp_calls_on_repeat_not_on_step():
    gate, fired, repeats = make()
    gate.put('imu', 10, 'a')
    gate.put('js', 10, 'b')
    gate.put('imu', 10, 'a')   # re-delivery of the trigger input
    gate.put('js', 10, 'b')    # non-trigger repeat: silent
    assert len(fired) == 1 and repeats == [10]


def test_latest_inputs_use_the_newest_value_whatever_its_stamp():
    gate, fired, _ = make(latest=['setpoint'])
    gate.put('imu', 10, 'a')
    gate.put('js', 10, 'b')
    assert fired == []                     # setpoint never seen yet
    gate.put('setpoint', 3, 'sp1')
    assert fired[-1] == (10, {'imu': 'a', 'js': 'b', 'setpoint': 'sp1'})
    gate.put('setpoint', 4, 'sp2')
    gate.put('imu', 20, 'a')
    gate.put('js', 20, 'b')
    assert fired[-1][1]['setpoint'] == 'sp2'


def test_missing_names_the_absent_inputs():
    gate, _, _ = make(latest=['setpoint'])
    assert gate.missing() == ['imu', 'js', 'setpoint']
    gate.put('imu', 10, 'a')
    assert gate.missing() == ['js', 'setpoint']


def test_needs_an_exact_input():
    with pytest.raises(ValueError):
        StampGate([], lambda s, g: None)


def test_gate_says_when_a_step_has_begun_to_arrive():
    got = []
    gate = StampGate(['a', 'b'], lambda stamp, msgs: got.append(stamp))
    assert not gate.waiting
    gate.put('a', 0, 'a0')
    assert gate.waiting and gate.missing() == ['b']
    gate.put('b', 0, 'b0')
    assert got == [0] and not gate.waiting


# ------------------------------------------------------------------------ foreign stamps
P = 54_945_055


def make_grid(latest=()):
    fired, refused = [], []
    gate = StampGate(['imu', 'js'], lambda s, got: fired.append((s, dict(got))), latest=latest,
                     period_ns=P, on_refuse=lambda n, s, why: refused.append((n, s, why)))
    return gate, fired, refused


def test_one_ns_off_grid_input_is_snapped_and_does_not_stall():
    gate, fired, refused = make_grid()
    gate.put('imu', 3 * P + 1, 'foreign')       # 1 ns off: snapped to step 3
    gate.put('js', 3 * P, 'b')
    assert [s for s, _ in fired] == [3 * P] and refused == []


def test_k_over_18_2_float_stamps_stay_on_the_grid_for_a_million_steps():
    for k in (10, 1000, 10**6):
        stamp = round(k / 18.2 * 1e9)           # a foreign publisher's arithmetic
        assert stamp != k * P or k < 10
        assert snap_to_grid(stamp, P, DEFAULT_TOLERANCE_NS) == k * P


def test_far_off_grid_input_is_refused_with_a_reason_and_the_step_still_fires():
    gate, fired, refused = make_grid()
    gate.put('imu', 3 * P + P // 3, 'foreign')  # 18 ms off
    assert refused and 'off the step grid' in refused[0][2]
    gate.put('imu', 3 * P, 'a')
    gate.put('js', 3 * P, 'b')
    assert [s for s, _ in fired] == [3 * P]


def test_an_incomplete_older_stamp_never_blocks_a_completed_newer_one():
    gate, fired, refused = make_grid()
    gate.put('js', 2 * P, 'foreign')            # a stray input for a step nobody computes
    gate.put('imu', 3 * P, 'a')
    gate.put('js', 3 * P, 'b')
    assert [s for s, _ in fired] == [3 * P]
    assert refused == [('js', 2 * P, f'step {2 * P} ns never completed (step {3 * P} ns did)')]
    assert gate.pending_stamps == []


def test_pending_memory_is_bounded_against_never_reached_stamps():
    gate, fired, refused = make_grid()
    for k in range(1000, 1100):                  # far-future stamps that never complete
        gate.put('imu', k * P, 'foreign')
    assert len(gate.pending_stamps) <= DEFAULT_MAX_PENDING
    gate.put('imu', 5 * P, 'a')
    gate.put('js', 5 * P, 'b')                   # the real step is unaffected
    assert fired[-1][0] == 5 * P and len(refused) >= 100 - DEFAULT_MAX_PENDING


def test_latest_input_applies_from_its_stamp_on():
    gate, fired, _ = make_grid(latest=['setpoint'])
    gate.put('setpoint', 4 * P, 'sp4')          # a setpoint for a later step
    gate.put('imu', 3 * P, 'a')
    gate.put('js', 3 * P, 'b')
    assert fired == []                          # none applies at step 3 yet: wait
    gate.put('setpoint', 3 * P, 'sp3')
    assert fired == [(3 * P, {'imu': 'a', 'js': 'b', 'setpoint': 'sp3'})]
    gate.put('imu', 4 * P, 'a')
    gate.put('js', 4 * P, 'b')
    assert fired[-1][1]['setpoint'] == 'sp4'


def test_when_several_stamps_complete_at_once_only_the_newest_fires():
    gate, fired, _ = make_grid(latest=['setpoint'])
    for k in (1, 2, 3):
        gate.put('imu', k * P, 'a')
        gate.put('js', k * P, 'b')
    gate.put('setpoint', 0, 'sp')
    assert [s for s, _ in fired] == [3 * P]


def test_a_second_different_message_for_a_step_is_refused_the_first_kept():
    gate, fired, refused = make_grid(latest=())
    gate.put('imu', P, 'genuine')
    gate.put('imu', P, 'genuine')               # a re-delivered copy: silent
    gate.put('imu', P, 'foreign')
    gate.put('js', P, 'b')
    assert fired == [(P, {'imu': 'genuine', 'js': 'b'})]
    assert len(refused) == 1 and 'second, different message' in refused[0][2]


# -------------------------------------------------------------------------------- run id
def test_a_message_of_another_run_is_refused_before_it_can_win_the_step():
    """A foreign message stamped for the current step, arriving first, must not be the
    one the step uses (the first message of a (name, stamp) is kept): its run id refuses
    it; the run's own message then fires the step."""
    fired, refused = [], []
    gate = StampGate(['imu', 'cmd'], lambda s, got: fired.append((s, dict(got))),
                     on_refuse=lambda n, s, why: refused.append((n, s, why)), run_id=42)
    gate.put('imu', 10, 'imu10')                       # Imu cannot carry a run id
    gate.put('cmd', 10, 'foreign', run_id=7)
    gate.put('cmd', 10, 'unstamped', run_id=0)
    assert fired == [] and gate.refused == 2
    assert [why for _n, _s, why in refused] == [
        'foreign run id 7, expected 42: a message of another run or of a foreign publisher',
        'foreign run id 0 (none), expected 42: a message of another run or of a foreign '
        'publisher']
    assert all(r[0] == 'cmd' and r[1] == 10 for r in refused)
    gate.put('cmd', 10, 'ours', run_id=42)
    assert fired == [(10, {'imu': 'imu10', 'cmd': 'ours'})]


def test_a_foreign_latest_input_never_becomes_the_setpoint():
    fired = []
    gate = StampGate(['imu'], lambda s, got: fired.append(dict(got)), latest=['sp'],
                     run_id=42)
    gate.put('sp', 0, 'foreign', run_id=1)
    gate.put('imu', 10, 'a')
    assert fired == [] and gate.refused == 1        # waits: no setpoint of this run
    gate.put('sp', 10, 'ours', run_id=42)
    assert fired == [{'imu': 'a', 'sp': 'ours'}]


def test_without_a_run_id_the_gate_checks_none():
    """``graph.run_id`` 0 (a node started alone, not by a runner): nothing is refused."""
    fired = []
    gate = StampGate(['cmd'], lambda s, got: fired.append(got), run_id=0)
    gate.put('cmd', 10, 'x', run_id=123)
    assert len(fired) == 1 and gate.refused == 0


def test_in_order_a_newer_complete_stamp_waits_for_the_older_ones():
    """An observer's backlog whose steps complete out of order: every one fires, in
    order (the default gate drops the older ones, as a participant must)."""
    fired, refused = [], []
    gate = StampGate(['imu', 'js'], lambda s, got: fired.append(s), in_order=True,
                     on_refuse=lambda n, s, r: refused.append(s))
    for k in range(1, 6):
        gate.put('imu', k, f'i{k}')
    for k in (3, 5, 2, 1, 4):                     # js of the backlog out of order
        gate.put('js', k, f'j{k}')
    assert fired == [1, 2, 3, 4, 5] and refused == []
    default, dropped = [], []
    gate = StampGate(['imu', 'js'], lambda s, got: default.append(s),
                     on_refuse=lambda n, s, r: dropped.append(s))
    for k in range(1, 6):
        gate.put('imu', k, f'i{k}')
    for k in (3, 5, 2, 1, 4):
        gate.put('js', k, f'j{k}')
    assert default == [3, 5] and sorted(set(dropped)) == [1, 2, 4]


def test_in_order_beyond_max_pending_the_oldest_incomplete_stamp_is_dropped():
    fired, refused = [], []
    gate = StampGate(['imu', 'js'], lambda s, got: fired.append(s), in_order=True,
                     max_pending=4, on_refuse=lambda n, s, r: refused.append((s, r)))
    gate.put('imu', 1, 'i1')                      # its js is lost
    for k in range(2, 6):
        gate.put('imu', k, f'i{k}')
        gate.put('js', k, f'j{k}')
    # 2-4 waited behind 1 until a fifth stamp overflowed the gate; then 1 went, they fired
    assert fired == [2, 3, 4, 5] and refused == [(1, refused[0][1])]
    assert 'the oldest one is dropped' in refused[0][1]
    gate.put('js', 1, 'j1')                       # the lost input, too late: ignored
    assert fired == [2, 3, 4, 5] and gate.pending_stamps == []
