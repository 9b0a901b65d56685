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

from synthetic_runs import STEADY_SCENARIO, make_run

SCENARIO = parse_scenario(STEADY_SCENARIO)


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


PUSH_CAMPAIGN = """\
name: p
base: b.yaml
seed: 2
runs: 24
criteria: {after: push, recovered_roll_deg: 3.0, recovered_within_s: 4.0}
envelope: {x: speed, y: force, panels: height}
metrics: [peak_roll_deg, recovery_time]
factors:
  - {name: speed, target: initial.wheel_speed, grid: [1.5, 3.0]}
  - {name: force, target: push.force, grid: [50.0, 100.0, 150.0]}
  - {name: height, target: push.height, grid: [0.6, 0.9]}
  - {name: t_push, target: push.t, value: 5.0}
"""


def push_rows(campaign):
    """Two runs per cell: every push up to 100 N recovered (the 0.9 m push of 100 N at
    1.5 rad/s recovers late once), 150 N falls, except once at 3 rad/s, 0.6 m."""
    from unicycle_scenario.campaign import run_spec
    rows = []
    for i in range(campaign.runs):
        f = run_spec(campaign, i, check=False).factors
        fall = f['force'] == 150.0 and not (f['speed'] == 3.0 and f['height'] == 0.6 and i < 12)
        late = f['force'] == 100.0 and f['speed'] == 1.5 and f['height'] == 0.9 and i < 12
        rows.append({'index': i, **f, 'outcome': 'fall' if fall else
                     'criteria' if late else 'pass', 'failed': fall,
                     'peak_roll_deg': math.nan if fall else f['force'] / 20,
                     'recovery_time': math.nan if fall else 5.0 if late else 1.0})
    return rows


def test_cells_carry_the_clopper_pearson_interval_and_the_envelope_its_boundary(tmp_path):
    from unicycle_analysis.campaign_report import cell_table, documented_rows, envelope_lines
    (tmp_path / 'b.yaml').write_text(SCENARIO.raw_text)
    campaign = parse_campaign(PUSH_CAMPAIGN, 'p.yaml', source_path=tmp_path / 'p.yaml')
    rows = documented_rows(campaign, push_rows(campaign))
    cells = {c.key: c for c in cell_table(campaign, rows, ['height', 'speed', 'force'])}
    late = cells[('0.9', '1.5', '100.0')]
    assert (late.runs, late.passed, late.outcomes['criteria'], late.failures) == (2, 1, 1, 0)
    ci = binomtest(1, 2).proportion_ci(0.95, method='exact')
    assert (late.low, late.high) == (ci.low, ci.high)
    assert late.recovery_time == (3.0, 5.0)              # median and max
    half = cells[('0.6', '3.0', '150.0')]
    assert (half.passed, half.failures) == (1, 1) and half.peak_roll == (7.5, 7.5)
    env = {(e.panel, e.x): e for e in envelope_lines(campaign, rows)}
    assert env[('0.9', '1.5')] == type(env[('0.9', '1.5')])('0.9', '1.5', 50.0, 100.0, 150.0)
    assert env[('0.6', '3.0')].no_failure == 100.0 and env[('0.6', '3.0')].first_failure == 150.0


def test_the_envelope_figure_has_one_panel_per_push_height_and_the_boundary(tmp_path):
    from unicycle_analysis.campaign_figures import envelope_figure
    from unicycle_analysis.campaign_report import documented_rows
    (tmp_path / 'b.yaml').write_text(SCENARIO.raw_text)
    campaign = parse_campaign(PUSH_CAMPAIGN, 'p.yaml', source_path=tmp_path / 'p.yaml')
    fig = envelope_figure(campaign, documented_rows(campaign, push_rows(campaign)))
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in panels] == ['height [m] = 0.6', 'height [m] = 0.9']
    assert [t.get_text() for t in panels[0].get_yticklabels()] == ['50.0', '100.0', '150.0']
    for ax in panels:
        assert [t.get_text() for t in ax.get_xticklabels()] == ['1.5', '3.0']
        assert list(ax.get_yticks()) == [0, 1, 2]
        assert len(ax.patches) == 6                          # one square per cell, no overlap
        centres = {(p.get_x() + p.get_width() / 2, p.get_y() + p.get_height() / 2)
                   for p in ax.patches}
        assert len(centres) == 6
        (line,) = ax.get_lines()                             # the fall boundary
        assert list(line.get_ydata()) == [1.5] * 4           # below 150 N in both columns
    texts = [t.get_text() for t in panels[1].texts]
    assert '1/2\n1–99 %' in texts                            # the late recovery's cell
    import matplotlib.pyplot as plt
    plt.close(fig)
