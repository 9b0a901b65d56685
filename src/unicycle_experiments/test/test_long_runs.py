"""The ten-minute runs page's verdicts: a run passes only without a fall, with the turntable
below the over-speed limit, no over-speed time and roll RMS within 20 % of the 40 s run's;
the documented rows give management on a pass at every speed up to 5.5 rad/s and the
wander, and management off an over-speed in most runs at 0.5-5.5 rad/s."""

import pytest

from unicycle_experiments import long_runs

ROW = {'outcome': 'pass', 'end_time': 600.0, 'max_abs_turntable_speed': 8.0,
       'turntable_overspeed_time': 0.0, 'rms_roll_deg': 0.24}


@pytest.mark.parametrize('change, reason', [
    ({}, ''),
    ({'outcome': 'fall', 'end_time': 131.0}, 'fell at 131 s'),
    ({'max_abs_turntable_speed': 15.0}, 'turntable over the limit'),
    ({'turntable_overspeed_time': 0.05}, 'over-speed 0.1 s'),
    ({'rms_roll_deg': 0.2401}, 'roll RMS'),
])
def test_a_run_is_judged_on_each_criterion(change, reason):
    ok, why = long_runs._judge({**ROW, **change}, reference_rms=0.2, limit=15.0)
    assert ok == (reason == '') and why == reason


def test_the_documented_rows_pass_with_management_and_mostly_fail_without():
    lines = [ln for ln in long_runs.table_body().splitlines() if ', 600 s (run' in ln]
    verdicts: dict[tuple[str, str], list[str]] = {}
    for ln in lines:
        cells = [c.strip() for c in ln.strip('|').split('|')]
        verdicts.setdefault((cells[0].split(',')[0], cells[1]), []).append(cells[-1])
    for speed in ('0.5 rad/s', '1.5 rad/s', '3.3 rad/s', '5 rad/s', '5.5 rad/s',
                  'parking-lot wander'):
        assert verdicts[(speed, 'on')] and set(verdicts[(speed, 'on')]) == {'pass'}
    for speed in ('0.5', '1.5', '3.3', '5', '5.5'):
        off = verdicts[(f'{speed} rad/s', 'off')]
        assert sum(v.startswith('FAIL: turntable over the limit') for v in off) >= 2
