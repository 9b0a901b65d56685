"""The chapter-3 evaluation framework (figure verdicts, comparison table, step cost) on the
laws that exist."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_bench.bench import bench_friction_laws, format_friction_rows
from unicycle_experiments.friction_eval import (
    VARIANTS,
    TableRow,
    available_variants,
    format_table,
    run_case,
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


def test_table_aggregates_over_seeds():
    def row(seed, fell, roll, hmax):
        return TableRow('baseline', 'default', seed, fell, math.nan, not fell, roll, 2 * roll,
                        hmax, hmax / 2, 10.0, 5.0)
    text = format_table([row(1, False, 0.4, 6.0), row(2, True, 0.6, 8.0),
                         row(3, False, 0.5, 30.0)])
    line = text.splitlines()[2]
    assert line.startswith('| baseline | default | 1/3 | 2/3 | 0.50 | 8.0 / 30.0 |')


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
                     11.5, ''),
            TableRow('none', 'default', 1, True, 4.2, False, 2.0, 20.0, math.nan, math.nan,
                     math.nan, math.nan, 'fell')]
    write_csv(rows, tmp_path / 't.csv')
    back = read_csv(tmp_path / 't.csv')
    assert format_table(back) == format_table(rows)
    assert '| none | default | 1/1 | 0/1 | 2.00 | – / – | – | – | – |' in format_table(rows)
