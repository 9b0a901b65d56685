"""The chapter-3 evaluation framework (figure verdicts, comparison table, step cost) on the
laws that exist."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_bench.bench import bench_friction_laws, format_friction_rows
from unicycle_experiments.friction_eval import (
    QUESTIONS,
    TABLE_SCENARIOS,
    TABLE_SEEDS,
    VARIANTS,
    TableRow,
    available_variants,
    check_block,
    format_block,
    format_summary,
    format_table,
    run_case,
    table_variants,
    with_variant,
)
from unicycle_experiments.friction_figures import FIGURES, plant_lumped_level
from unicycle_friction.law import law_names
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess


@pytest.fixture(scope='module')
def baseline_case():
    return run_case('push', 'baseline', duration=12.0)


def test_variant_goes_in_as_the_scenarios_parameters():
    sc = resolve_scenario('speed_changes')          # has its own lateral_controller section
    out = with_variant(sc, VARIANTS['none'], seed=9)
    assert out.seed == 9
    assert out.node_params['friction_compensator'] == {'friction.method': 'none',
                                                       'friction.turntable_model': False}
    assert out.node_params['lateral_controller'] == sc.node_params['lateral_controller']
    assert 'friction_compensator' not in sc.node_params             # original untouched


def test_a_case_records_the_compensators_state(baseline_case):
    c = baseline_case
    assert c.parameter_names == ('C [N*m yaw axis]',)
    assert c.parameters.shape == (c.series.steps, 1)
    assert np.all(c.parameters[:, 0] == 1.25)                       # eq 2.14's C, fixed
    # friction/state's command is the turntable command the plant got
    assert np.array_equal(c.series.friction['gamma_out'], c.series.turntable_torque_cmd)
    # eq 2.14: the estimate is C sgn(Gamma_gs)
    gs = c.series.friction['gamma_gs']
    assert np.array_equal(c.series.friction['friction_estimate'], 1.25 * np.sign(gs))
    assert np.isfinite(c.series.imu['yaw_rate']).all()
    m = c.metrics
    assert not m.fell and m.chatter > 0.0 and m.limit_cycle > 0.0
    assert c.parameter('C')[0] == 1.25
    with pytest.raises(KeyError, match='no parameter'):
        c.parameter('K2')


def test_the_variant_changes_the_run():
    none = run_case('straight', 'none', duration=8.0)
    base = run_case('straight', 'baseline', duration=8.0)
    assert none.parameter_names == ()
    assert np.all(none.series.friction['friction_estimate'] == 0.0)
    assert not np.array_equal(none.series.truth['roll'], base.series.truth['roll'])


def test_in_process_case_equals_the_plain_runner(baseline_case):
    """run_case adds only bookkeeping: the trajectory is the runner's."""
    run = run_inprocess(default_params_files(), baseline_case.scenario)
    roll = np.array([t.roll for t in run.truth])
    assert np.array_equal(roll, baseline_case.series.truth['roll'])


def test_available_variants_are_the_registered_ones():
    labels = [v.label for v in available_variants()]
    assert {'none', 'baseline'} <= set(labels)
    assert all(VARIANTS[x].method in law_names() for x in labels)
    with pytest.raises(KeyError, match='unknown variant'):
        available_variants(['no_such_law'])


def _row(seed, fell, roll, hmax, method='baseline', scenario='default'):
    return TableRow(method, scenario, seed, fell, 3.0 if fell else math.nan, not fell, roll,
                    2 * roll, hmax, hmax / 2, 10.0, 5.0, 4.0)


def test_table_cells_are_medians_with_their_range_and_pass_counts():
    rows = [_row(1, False, 0.4, 6.0), _row(2, True, math.nan, math.nan),
            _row(3, False, 0.5, 30.0), _row(4, False, 0.9, 8.0)]
    text = format_table(rows)
    head, _, line = text.splitlines()
    assert head.startswith('| scenario | method | turntable layer | passed | falls | roll RMS')
    # median of the three judged runs, their min-max; the fallen run counted, not averaged
    assert line.startswith('| default | baseline | no | 3/4 | 1/4 | 0.50 (0.40–0.90) | '
                           '1.00 (0.80–1.80) | 8.0 (6.0–30.0) |')
    fell = format_table([_row(1, True, math.nan, math.nan)])
    assert fell.splitlines()[2].startswith('| default | baseline | no | 0/1 | 1/1 | – | – |')


def test_summary_counts_passes_per_scenario():
    rows = [_row(1, False, 0.4, 6.0), _row(2, True, math.nan, math.nan),
            _row(1, False, 0.4, 6.0, scenario='push'),
            _row(1, False, 0.4, 6.0, method='mrac_all')]
    lines = format_summary(rows, ['mrac_all', 'baseline']).splitlines()
    assert lines[0] == ('| method | turntable layer | passed | falls | default passed | '
                        'push passed |')
    assert lines[2] == '| mrac_all | yes | 1/1 | 0/1 | 1/1 | 0/0 |'
    assert lines[3] == '| baseline | no | 2/3 | 1/3 | 1/2 | 1/1 |'


def test_every_question_compares_rows_on_the_same_layer():
    """The fair table: within a question, a law with and without the turntable layer comes
    as a pair (question 'layer'); everywhere else every row has the layer."""
    for q in QUESTIONS:
        layers = [bool(VARIANTS[v].params['friction.turntable_model']) for v in q.variants]
        if q.key == 'layer':
            assert layers == [False, True] * (len(layers) // 2), q.variants
            for plain, tt in zip(q.variants[::2], q.variants[1::2]):
                a = dict(VARIANTS[plain].params)
                b = dict(VARIANTS[tt].params)
                a.pop('friction.turntable_model')
                b.pop('friction.turntable_model')
                assert a == b, (plain, tt)               # nothing but the layer differs
        else:
            assert all(layers), (q.key, q.variants)
    fixes = next(q for q in QUESTIONS if q.key == 'fixes')
    full = dict(VARIANTS['mrac_all'].params)
    for label in fixes.variants[1:-1]:                   # one fix taken away each
        diff = {k for k, v in VARIANTS[label].params.items() if full[k] != v}
        assert 1 <= len(diff) <= 2, (label, diff)        # papadopoulos: nominal off too
    assert set(table_variants()) == {v for q in QUESTIONS for v in q.variants}
    assert len(TABLE_SEEDS) == 20


def test_the_blocks_read_from_the_rows():
    rows = [_row(s, False, 0.3 + 0.01 * s, 5.0, method=m, scenario=sc)
            for m in table_variants() for sc in TABLE_SCENARIOS for s in (1, 2)]
    for name in ('summary', 'headline', 'readme', *(q.key for q in QUESTIONS)):
        assert format_block(name, rows)
    assert '`mrac_all` 12 of 12' in format_block('headline', rows)
    with pytest.raises(KeyError, match='no block'):
        format_block('nonsense', rows)
    assert check_block('nonsense', '', fast=True) != []


def test_bench_has_a_row_per_available_method():
    files = default_params_files()
    run = run_inprocess(files, resolve_scenario('straight'))
    rows = bench_friction_laws(files, run)
    assert [r[0] for r in rows] == [v.label for v in available_variants()]
    assert all(0.0 < med <= p99 for _, med, p99 in rows)
    assert 'within budget' in '\n'.join(format_friction_rows(rows))


def test_every_figure_has_a_loadable_scenario_and_known_variants():
    for fig in FIGURES.values():
        sc = resolve_scenario(fig.scenario)
        assert sc.name == fig.scenario and sc.criteria.no_fall
        assert fig.judge.__doc__ and fig.number in fig.judge.__doc__


def test_plant_lumped_level_is_the_robot_yaml_split():
    # config/robot.yaml: 4.3/Omega (tire) + 0.35 (drive train) N*m
    assert plant_lumped_level(4.0) == pytest.approx(4.3 / 4.0 + 0.35)
    assert plant_lumped_level(2.0, scale=1.6) == pytest.approx(1.6 * 4.3 / 2.0 + 0.35)


def test_figure_judges_can_fail(baseline_case):
    """Two identical runs cannot show a difference: the comparing judges say so."""
    from unicycle_experiments.friction_figures import judge_3_12, judge_3_16, judge_3_18
    same = baseline_case
    v12 = judge_3_12({'mrac_no_reset': same, 'mrac_coulomb': same})
    assert not v12.passed and not v12.checks['no reset loses roll regulation']
    v16 = judge_3_16({'mrac_coulomb': same, 'mrac_dither': same})
    assert not v16.passed and not v16.checks['lower roll RMS']
    v18 = judge_3_18({'mrac_coulomb': same, 'mrac_nominal': same})
    assert not v18.checks['eq 3.112 worse (max roll or fall)']
    assert 'DOES NOT HOLD' in v12.text()


def test_table_csv_round_trip(tmp_path):
    from unicycle_experiments.friction_eval import read_csv, write_csv
    rows = [TableRow('mrac_all', 'push', 3, False, math.nan, True, 0.5, 1.0, 7.0, 3.0, 9.0,
                     11.5, 2.25, ''),
            TableRow('none', 'default', 1, True, 4.2, False, 2.0, 20.0, math.nan, math.nan,
                     math.nan, math.nan, 1.0 / 3.0, 'fell')]
    write_csv(rows, tmp_path / 't.csv')
    back = read_csv(tmp_path / 't.csv')
    assert back[0].rms_roll_deg == 0.5 and math.isnan(back[0].fall_time)
    assert back[1].max_turntable_speed_rad_s == 1.0 / 3.0          # exact: repr round trip
    assert format_table(back) == format_table(rows)
    assert '| default | none | no | 0/1 | 1/1 | 2.00 (2.00–2.00) | 20.00 (20.00–20.00) | – |' \
        in format_table(rows)
