"""StampGate: one computation per stamp, in order, repeats answered from the cache."""

import pytest

from unicycle_ros.lockstep import StampGate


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
