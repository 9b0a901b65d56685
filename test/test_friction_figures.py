"""Chapter 3's figures as verdicts: one scenario, one judged claim each.

Each test runs its figure's compensator variants on the figure's scenario in process
(as :func:`unicycle_experiments.friction_figures.run_figure`; ``test_graph_friction_figure.py``
shows the graph runner gives the same numbers) and asserts the figure's verdict: the
thesis's claim, judged on numbers with bounds that bracket it
(:mod:`unicycle_experiments.friction_figures` says which and why).  Runs are shared between
figures that use the same scenario and variant.  A figure whose compensator is not
registered is reported as skipped with the missing law named.
"""

from __future__ import annotations

import pytest

from unicycle_experiments.friction_eval import Case, run_case
from unicycle_experiments.friction_figures import (
    FIGURES,
    FigureVerdict,
    figure_runs,
    judge_figure,
)

_runs: dict[tuple[str, str, str], Case] = {}


def _verdict(number: str) -> FigureVerdict:
    fig = FIGURES[number]
    try:
        runs = figure_runs(number)
    except KeyError as err:
        pytest.skip(str(err.args[0]))
    cases = {}
    for label, (variant, extra) in runs.items():
        key = (fig.scenario, variant,
               repr(sorted((n, sorted(v.items())) for n, v in extra.items())))
        if key not in _runs:
            _runs[key] = run_case(fig.scenario, variant, extra=extra)
        cases[label] = _runs[key]
    return judge_figure(number, cases)


def _check(number: str) -> None:
    v = _verdict(number)
    assert v.passed, v.text()


def test_fig_3_10_network_tracks_its_teacher_but_regulates_roll_worse_than_mrac_dither():
    _check('3.10')


def test_fig_3_12_without_error_reset_balance_is_lost_with_reset_it_holds():
    _check('3.12')


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    'ours differs: below the discrete gain limit (gain 5) the unbounded estimate goes '
    'negative only in short excursions (min -1.05 N*m, 0.5 s below 0 in 40 s, seed 1), '
    'with no drift, and balance holds; the thesis drifted and lost balance at ~12 s'))
def test_fig_3_13_unbounded_estimate_goes_negative_and_balance_is_lost():
    _check('3.13')


def test_fig_3_13_estimate_goes_negative_below_the_limit_without_the_instability():
    v = _verdict('3.13')
    assert v.checks['estimate goes negative'], v.text()
    assert v.checks['not the instability (gain inside the limit, |c-hat| < 5 N*m)'], v.text()


def test_fig_adaptation_instability_above_the_limit_runs_the_estimate_to_its_clamp():
    _check('adaptation_instability')


_COLD = ('Coulomb, bumpless', 'Coulomb, c-hat = 0', 'Coulomb, c-hat = 2x',
         'Papadopoulos, bumpless', 'Papadopoulos, K2-hat = 0', 'Papadopoulos, K2-hat = 2x')
_COLD_XFAIL = {
    'Coulomb, c-hat = 2x': 'ours: from 2x the plant level c-hat sits at ~1.3x it until '
                           '~90 s, then converges: later than 60 s',
    'Papadopoulos, K2-hat = 2x': 'ours: 2 x the plant K2 (43 N*m) over-cancels the tire '
                                 'friction and the robot falls at 0.9 s',
}


@pytest.mark.parametrize('label', [
    pytest.param(x, marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                            reason=_COLD_XFAIL[x]))
    if x in _COLD_XFAIL else x for x in _COLD])
def test_fig_cold_start_each_start_converges_within_60_s(label):
    from unicycle_experiments.friction_figures import COLD_TIME
    v = _verdict('cold_start')
    assert v.checks[f'{label} converges by {COLD_TIME:g} s'], v.text()


def test_fig_3_14_bounded_estimate_stays_positive_and_holds():
    _check('3.14')


def test_fig_3_15a_coulomb_estimate_converges_near_the_plants_friction():
    _check('3.15a')


def test_fig_3_15b_papadopoulos_estimates_converge_to_reasonable_values():
    _check('3.15b')


@pytest.mark.xfail(strict=True, reason=(
    'ours differs: the adaptive dither (eq 3.114, a = 0, beta = 1) lowers roll RMS (seed 1: '
    '0.73 vs 0.88 deg; seeds 1-5 median 0.91 vs 1.14) and the roll peak after the push '
    '(2.5 vs 3.8 deg) -- stiffer -- but settles into |roll| <= 1 deg later (2.0 vs 1.6 s; '
    'median 2.9 vs 1.6 s): the switching term keeps a small roll oscillation going'))
def test_fig_3_16_dither_lowers_roll_rms_and_speeds_push_recovery():
    _check('3.16')


def test_fig_3_17_estimate_over_wheel_speed_fits_c_over_omega():
    _check('3.17')


def test_fig_3_18_nominal_plus_error_law_keeps_roll_bounded_under_fast_speed_changes():
    _check('3.18')


def test_default_compensator_is_the_tables_choice_and_passes_the_default_scenario():
    """config/friction.yaml's default is the table's mrac_turntable_all (MRAC with the
    turntable dynamics, all five fixes, the turntable model: the project's extension, chosen
    in docs/results/chapter3.md#the-default-compensator): the default scenario (seed 1)
    passes its criteria with it, with less roll than the baseline of eq 2.14."""
    from unicycle_experiments.friction_eval import default_variant
    assert default_variant() == 'mrac_turntable_all'
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.spec import resolve_scenario
    from unicycle_sim.inprocess import run_inprocess
    scenario = resolve_scenario('default')
    default = run_inprocess(default_params_files(), scenario)
    table = run_case(scenario, 'mrac_turntable_all')
    assert [t.roll for t in default.truth] == list(table.series.truth['roll'])
    assert table.verdict.passed, table.verdict.reasons
    base = run_case(scenario, 'baseline')
    assert table.metrics.rms_roll < base.metrics.rms_roll


def test_every_figure_has_a_test():
    names = {n for n in globals() if n.startswith('test_fig_')}
    for number in FIGURES:
        assert any(n.startswith(f'test_fig_{number.replace(".", "_")}_') for n in names), number


def test_documented_verdicts_pass_the_fast_check_and_a_stale_number_is_caught():
    """docs/results/chapter3.md's verdicts block agrees with the code on the figures the
    fast check re-runs; a number changed in one of those rows is reported, naming it."""
    from pathlib import Path

    from unicycle_experiments.doc_blocks import find_block
    from unicycle_experiments.friction_figures import check_block
    page = Path(__file__).resolve().parents[1] / 'docs' / 'results' / 'chapter3.md'
    body = find_block(page.read_text(encoding='utf-8'),
                      'unicycle_experiments.friction_figures:verdicts').body
    assert check_block('verdicts', body, fast=True) == []
    stale = body.replace('min c-hat [N*m] -1.05', 'min c-hat [N*m] -2.05', 1)
    assert stale != body
    problems = check_block('verdicts', stale, fast=True)
    assert len(problems) == 1 and 'fig 3.13' in problems[0] and '-2.05' in problems[0]
