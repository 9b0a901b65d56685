"""Realtime command acceptance: newest by stamp, bounded age both ways,
a loss policy for a short grace, then "lost"."""

import math

import pytest

from unicycle_lockstep.command_slot import CommandSlot

P = 54_945_055
T0 = 32_000_000_000 * P          # a realtime origin: ROS time on the grid


def slot(policy='hold'):
    return CommandSlot('wheel', P, max_age=3, grace=10, policy=policy)


def test_newest_by_stamp_wins_not_the_last_to_arrive():
    s = slot()
    assert s.offer(T0 + 5 * P, 1.0, T0 + 5 * P) is None
    assert s.offer(T0 + 4 * P, 2.0, T0 + 5 * P) is None       # late, older: kept out
    assert s.at(T0 + 5 * P).value == 1.0


@pytest.mark.parametrize('stamp, value, why', [
    (T0 + 25 * P, 1e6, 'in the future'),                      # 20 steps ahead
    (T0 + 5 * P + P // 3, 1.0, 'off the step grid'),
    (T0, 1.0, 'periods old'),
    (T0 + 5 * P, math.nan, 'non-finite'),
])
def test_future_off_grid_old_and_non_finite_commands_are_refused(stamp, value, why):
    s = slot()
    reason = s.offer(stamp, value, T0 + 5 * P)
    assert reason is not None and why in reason and s.refused == 1
    assert s.at(T0 + 5 * P).state == 'none'


def test_stale_input_gets_the_policy_for_the_grace_then_is_lost():
    for policy, during in (('hold', 2.0), ('zero', 0.0)):
        s = slot(policy)
        s.offer(T0, 2.0, T0)
        assert s.at(T0 + 3 * P).state == 'fresh'
        g = s.at(T0 + 4 * P)
        assert g.state == 'grace' and g.value == during
        assert s.at(T0 + 13 * P).state == 'grace' and s.at(T0 + 14 * P).state == 'lost'
    s = slot('decay')
    s.offer(T0, 2.0, T0)
    assert s.at(T0 + 8 * P).value == pytest.approx(2.0 * math.exp(-5 / 4.0))


def test_unknown_policy_is_refused():
    with pytest.raises(ValueError, match='loss policy'):
        CommandSlot('wheel', P, 3, 10, policy='brake')


@pytest.mark.parametrize('run_id, why', [(7, 'foreign run id 7, expected 42'),
                                         (0, 'foreign run id 0 (none), expected 42')])
def test_a_command_of_another_run_is_refused_even_stamped_for_the_current_step(run_id, why):
    """Run id: the newest command by stamp wins -- but only one of this run;
    a foreign publisher stamping the current step can neither win nor keep the input
    fresh."""
    s = CommandSlot('wheel', P, max_age=3, grace=10, run_id=42,
                    topic='/unicycle/wheel/torque_cmd')
    assert s.offer(T0 + 4 * P, 1.0, T0 + 5 * P, run_id=42) is None
    reason = s.offer(T0 + 5 * P, 1e6, T0 + 5 * P, run_id=run_id)
    assert reason is not None and reason.startswith(
        f'wheel command on /unicycle/wheel/torque_cmd refused: {why}')
    assert s.refused == 1
    out = s.at(T0 + 5 * P)
    assert out.value == 1.0 and out.state == 'fresh'
    assert s.at(T0 + 8 * P).state == 'grace'          # the foreign one kept nothing fresh
