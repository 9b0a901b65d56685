"""A campaign's own criteria: a push recovered in time passes with its recovery time and
peak roll; a fall fails; a recovery later than the bound, or none by the end, is a criteria
miss (the marginal case); the heading bound after a surface switch."""

import math

import pytest

from unicycle_analysis.campaign_report import run_outcome
from unicycle_analysis.recovery import judge_recovery, recovery
from unicycle_scenario.campaign import CampaignCriteria
from unicycle_scenario.spec import parse_scenario

from synthetic_runs import PERIOD, STEADY_SCENARIO, make_run

SCENARIO = parse_scenario(STEADY_SCENARIO)
PUSH = CampaignCriteria('push', recovered_roll_deg=3.0, recovered_within_s=4.0)
T_PUSH = 5.0


def pushed(peak_deg: float, back_after: float, floor_deg: float = 1.0):
    """Roll: ``floor_deg`` before the push, ``peak_deg`` from the push until
    ``back_after`` s after it, then ``floor_deg`` again."""
    def roll(t: float) -> float:
        out = T_PUSH <= t < T_PUSH + back_after
        return math.radians(peak_deg if out else floor_deg)
    return roll


def test_a_recovered_push_passes_with_its_recovery_time_and_peak_roll():
    run = make_run(roll=pushed(8.0, 1.5))
    row = run_outcome(run, SCENARIO, False, ['fall'], PUSH, T_PUSH)
    # the base scenario's 5 deg bound would call it a miss: the campaign's criteria judge
    assert run_outcome(run, SCENARIO, False, ['fall'])['outcome'] == 'criteria'
    assert row['outcome'] == 'pass' and not row['failed']
    assert row['recovery_time'] == pytest.approx(1.5, abs=PERIOD)
    assert row['peak_roll_deg'] == pytest.approx(8.0)


def test_roll_that_never_leaves_the_band_recovers_at_once():
    row = run_outcome(make_run(roll=pushed(2.5, 3.0)), SCENARIO, False, ['fall'], PUSH, T_PUSH)
    assert row['outcome'] == 'pass' and row['recovery_time'] == 0.0
    assert row['peak_roll_deg'] == pytest.approx(2.5)


def test_a_fall_fails_and_has_no_recovery_time():
    run = make_run(roll=pushed(25.0, 100.0), fallen=lambda t: t > 6.0)
    row = run_outcome(run, SCENARIO, False, ['fall'], PUSH, T_PUSH)
    assert row['outcome'] == 'fall' and row['failed']
    assert math.isnan(row['recovery_time'])


@pytest.mark.parametrize('back_after, outcome', [
    (3.9, 'pass'),          # just inside the 4 s bound
    (4.3, 'criteria'),      # recovered, but later than 4 s: marginal
    (100.0, 'criteria'),    # still outside the band at the end: not recovered
])
def test_a_marginal_recovery_is_a_criteria_miss_not_a_failure(back_after, outcome):
    row = run_outcome(make_run(roll=pushed(6.0, back_after)), SCENARIO, False, ['fall'],
                      PUSH, T_PUSH)
    assert row['outcome'] == outcome and not row['failed']
    if back_after > 50:
        assert math.isnan(row['recovery_time'])
    else:
        assert row['recovery_time'] == pytest.approx(back_after, abs=PERIOD)


def test_reasons_name_the_late_recovery_and_the_heading_bound():
    late = recovery(make_run(roll=pushed(6.0, 6.0)), T_PUSH, math.radians(3.0))
    (reason,) = judge_recovery(PUSH, late)
    assert 'later than 4 s' in reason
    surface = CampaignCriteria('surface_switch', max_heading_error_deg=30.0)
    swing = make_run(heading=lambda t: math.radians(35.0) if 12.0 < t < 14.0 else 0.0)
    before = make_run(heading=lambda t: math.radians(35.0) if 2.0 < t < 4.0 else 0.0)
    assert run_outcome(swing, SCENARIO, False, ['fall'], surface, 10.0)['outcome'] == 'criteria'
    # the heading before the switch is not judged
    row = run_outcome(before, SCENARIO, False, ['fall'], surface, 10.0)
    assert row['outcome'] == 'pass' and row['heading_error_after_deg'] == pytest.approx(0.0)
    (reason,) = judge_recovery(surface, recovery(swing, 10.0, None))
    assert '35.0° after the event > 30°' in reason
