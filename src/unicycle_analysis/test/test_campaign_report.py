"""Campaign outcomes and statistics: the spin-up stop cuts a run where the plant flags the
turntable over-speed; failure rates carry scipy's Clopper-Pearson 95 % interval."""

import math
from pathlib import Path

import pytest
from scipy.stats import binomtest

from unicycle_analysis.campaign_report import (
    failure_table,
    proportion_interval,
    run_outcome,
    write_report,
)
from unicycle_scenario.campaign import parse_campaign
from unicycle_scenario.spec import parse_scenario

from synthetic_runs import make_run

SCENARIO = parse_scenario("""\
name: s
duration: 39.7
seed: 1
initial: {wheel_speed: 3.3}
setpoints: []
criteria: {no_fall: true, max_abs_roll_deg: 5.0}
""")


def test_spinup_before_a_fall_is_a_spinup_stop_and_the_run_is_cut_there():
    run = make_run(roll=lambda t: 0.1 if t > 20 else 0.0, fallen=lambda t: t > 20.0,
                   turntable_overspeed=lambda t: t > 10.0)
    row = run_outcome(run, SCENARIO, stop_on_spinup=True, failure=['fall'])
    assert row['outcome'] == 'spinup' and not row['failed']
    assert 10.0 < row['end_time'] < 10.1
    assert row['max_abs_roll_deg'] == 0.0                   # the later roll is cut away
    # without the stop the same run is a fall, and a failure
    row = run_outcome(run, SCENARIO, stop_on_spinup=False, failure=['fall'])
    assert row['outcome'] == 'fall' and row['failed']


def test_fall_before_spinup_is_a_fall_and_a_clean_run_is_judged_by_its_criteria():
    run = make_run(fallen=lambda t: t > 5.0, turntable_overspeed=lambda t: t > 10.0)
    assert run_outcome(run, SCENARIO, True, ['fall'])['outcome'] == 'fall'
    assert run_outcome(make_run(), SCENARIO, True, ['fall'])['outcome'] == 'pass'
    tilted = make_run(roll=lambda t: math.radians(6.0))
    row = run_outcome(tilted, SCENARIO, True, ['criteria'])
    assert row['outcome'] == 'criteria' and row['failed']
    assert row['max_abs_roll_deg'] == pytest.approx(6.0)


def test_proportion_interval_is_clopper_pearson_and_brackets_the_thesis_1_in_11():
    lo, hi = proportion_interval(1, 11)
    ci = binomtest(1, 11).proportion_ci(0.95, method='exact')
    assert (lo, hi) == (ci.low, ci.high)
    assert lo < 1 / 11 < hi and 0.002 < lo < 0.003 and 0.41 < hi < 0.42
    assert proportion_interval(0, 120)[1] == pytest.approx(1 - 0.025 ** (1 / 120))


def test_failure_table_counts_each_level_and_the_report_is_written(tmp_path: Path):
    (tmp_path / 'b.yaml').write_text(SCENARIO.raw_text)
    campaign = parse_campaign("""\
name: t
base: b.yaml
seed: 1
runs: 4
factors:
  - {name: roll, target: initial.roll_deg, grid: [1.0, 9.0]}
  - {name: speed, target: initial.wheel_speed, uniform: [2.0, 4.0], bins: 2}
""", 't.yaml', source_path=tmp_path / 't.yaml')
    rows = [{'index': 0, 'roll': 1.0, 'speed': 2.5, 'outcome': 'pass', 'failed': False},
            {'index': 1, 'roll': 9.0, 'speed': 2.6, 'outcome': 'fall', 'failed': True},
            {'index': 2, 'roll': 1.0, 'speed': 3.5, 'outcome': 'pass', 'failed': False},
            {'index': 3, 'roll': 9.0, 'speed': 3.9, 'outcome': 'pass', 'failed': False}]
    for r in rows:
        r['max_abs_roll_deg'] = r['roll']
    table = failure_table(campaign, rows)
    assert [(lv.label, lv.runs, lv.failures) for lv in table['roll']] == [('1.0', 2, 0),
                                                                           ('9.0', 2, 1)]
    assert [(lv.runs, lv.failures) for lv in table['speed']] == [(2, 1), (2, 0)]
    rep = write_report(campaign, rows, tmp_path / 'out', plots=True)
    assert rep['failures'] == 1 and rep['outcomes']['fall'] == 1
    text = (tmp_path / 'out' / 'report.md').read_text()
    assert '| 9.0 | 2 | 1 | 50 % |' in text
    assert (tmp_path / 'out' / 'failure_rate.png').stat().st_size > 1000
    assert (tmp_path / 'out' / 'envelope.png').stat().st_size > 1000
