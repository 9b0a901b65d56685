"""What holds for the MRAC laws as implemented (:mod:`unicycle_experiments.mrac_analysis`):
every configured Coulomb gain inside its law's discrete limit, and P of eq 3.59."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_experiments.mrac_analysis import (
    MRAC_METHODS,
    configured_gains,
    gain_limits,
    lyapunov_p,
    robot_params,
)
from unicycle_model.lateral import lateral_coefficients, lateral_matrices


def test_every_configured_gain_is_inside_every_laws_discrete_limit():
    gains = configured_gains()
    assert [(g.source, g.name) for g in gains[:4]] == [
        ('config/friction.yaml', n) for n in ('gain', 'gain_k1', 'gain_k2', 'turntable_gain')]
    assert ('scenario fig3_13_parameter_drift', 'gain') in [(g.source, g.name) for g in gains]
    for g in gains:
        limits = [g.limits[m] for m in MRAC_METHODS if not math.isnan(g.limits[m])]
        assert limits and all(0.0 < g.gain < x for x in limits), g


def test_the_limit_follows_the_law_gain_scale():
    # mrac_lateral's scale is B3 P33: doubling P33 halves its limit
    from unicycle_experiments.mrac_analysis import friction_params
    base = friction_params()
    one = gain_limits(base)['mrac_lateral']
    two = gain_limits(base.replace(
        mrac=base.mrac.replace(lateral_p33=2 * base.mrac.lateral_p33)))['mrac_lateral']
    assert two == pytest.approx(one / 2)


@pytest.mark.parametrize('states', [3, 5])
def test_p_of_eq_3_59_solves_the_lyapunov_equation_and_is_not_diagonal(states):
    robot = robot_params()
    p = lyapunov_p(4.0, robot, states)
    assert p == pytest.approx(p.T)
    assert np.all(np.linalg.eigvalsh(p) > 0.0)
    # not diagonal: the roll-rate and roll weights of the third row dwarf P33
    assert abs(p[2, 0]) > 3 * p[2, 2] and abs(p[2, 1]) > 10 * p[2, 2]
    # and it is the solution: A_m' P + P A_m = -I on the 3-state loop
    if states == 3:
        from unicycle_control.lateral_design import thesis_inner_gains
        a, b = lateral_matrices(robot, 4.0)
        a_m = a - b @ thesis_inner_gains(4.0)[None, :]
        assert a_m.T @ p + p @ a_m == pytest.approx(-np.eye(3), abs=1e-9)
    # P33 of either loop is larger than the 1/n_t that makes mrac_lateral = mrac_yaw
    assert p[2, 2] > 1.0 / lateral_coefficients(robot).n_t


def _documented(page: str, block_id: str) -> str:
    from pathlib import Path

    from unicycle_experiments.doc_blocks import find_block
    root = Path(__file__).resolve().parents[1]
    return find_block((root / page).read_text(encoding='utf-8'), block_id).body


@pytest.mark.parametrize('name', ['gain_limits', 'lyapunov_p'])
def test_documented_limits_and_p_agree_with_the_code_and_a_stale_number_is_caught(name):
    from unicycle_experiments.mrac_analysis import check_block
    body = _documented('docs/thesis.md', f'unicycle_experiments.mrac_analysis:{name}')
    assert check_block(name, body, fast=True) == []
    stale = body.replace('23.9', '24.9', 1) if name == 'gain_limits' else body.replace(
        '| 4 | 3 |', '| 4 | 3 | 0.1', 1)
    assert stale != body
    problems = check_block(name, stale, fast=True)
    assert problems and 'docs/thesis.md' in problems[0] and name in problems[0]


def test_documented_drift_dead_band_table_passes_its_fast_check_and_catches_a_stale_cell():
    from unicycle_experiments.mrac_comparisons import check_block
    name = 'dead_band_drift'
    body = _documented('docs/results/chapter3.md', f'unicycle_experiments.mrac_comparisons:{name}')
    assert check_block(name, body, fast=True) == []
    line = next(x for x in body.splitlines() if x.startswith('| 0 mrad/s |'))
    cells = line.split('|')
    cells[4] = ' -3.00 (-3.10–-2.90) '              # c-hat min of seed 1 is not in there
    stale = body.replace(line, '|'.join(cells))
    problems = check_block(name, stale, fast=True)
    assert len(problems) == 1 and 'ĉ min' in problems[0] and 'outside the range' in problems[0]
