"""The campaign pages are re-derived by their check: a page agrees with its rows file and
the sampled runs re-run exactly (campaign runs are deterministic per seed); a changed number
in the page, in the rows or in chapter 5's record is reported with the page, the run and
both values."""

import math

import pytest

from unicycle_analysis.campaign_report import documented_rows, parse_rows_csv, rows_csv
from unicycle_experiments import campaign_docs
from unicycle_experiments.campaign_cli import run_settings, run_task
from unicycle_experiments.doc_blocks import find_block
from unicycle_scenario.campaign import find_campaign, load_campaign, run_spec
from unicycle_scenario.locate import default_params_files

NAME = 'parking_lot_managed'        # no grid: the fast check re-runs FAST_RUNS runs


def page_body(name: str) -> str:
    text = campaign_docs.page_path(name).read_text(encoding='utf-8')
    return find_block(text, f'{campaign_docs.BLOCK_MODULE}:{name}').body


def params() -> dict[str, str]:
    return {p.name: p.read_text(encoding='utf-8') for p in default_params_files()}


def test_a_run_gives_the_same_row_twice():
    campaign = load_campaign(find_campaign('push_envelope'))
    spec = run_spec(campaign, 77, check=False)
    a, b = (run_task(spec, run_settings(campaign), params()) for _ in range(2))
    assert a['error'] == '' and a['outcome'] in ('pass', 'criteria', 'fall')
    for k in a:
        if k not in ('wall_time', 'worker'):
            assert a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k])
                                    and math.isnan(b[k])), k


def test_the_documented_page_and_rows_agree_with_the_code():
    assert campaign_docs.check_block(NAME, page_body(NAME), fast=True) == []


def test_a_changed_number_in_the_page_is_caught():
    body = page_body(NAME)
    line = next(x for x in body.splitlines() if x.startswith('| pass |'))
    stale = body.replace(line, line.replace('| pass | 64 |', '| pass | 63 |'), 1)
    assert stale != body
    problems = campaign_docs.check_block(NAME, stale, fast=True)
    assert len(problems) == 1, problems
    assert str(campaign_docs.page_path(NAME)) in problems[0]
    assert "documented '| pass | 63 |" in problems[0] and "derived '| pass | 64 |" in problems[0]
    assert 'line 11, column 11:' in problems[0]


def test_a_changed_number_in_a_rerun_row_is_caught(tmp_path, monkeypatch):
    campaign = load_campaign(find_campaign(NAME))
    rows = parse_rows_csv(campaign, campaign_docs.rows_path(NAME).read_text(encoding='utf-8'))
    i = campaign_docs.fast_sample(campaign)[0]
    rows[i] = {**rows[i], 'max_abs_turntable_speed': rows[i]['max_abs_turntable_speed'] + 0.001}
    stale = tmp_path / f'{NAME}_runs.csv'
    stale.write_text(rows_csv(campaign, documented_rows(campaign, rows)), encoding='utf-8')
    monkeypatch.setattr(campaign_docs, 'rows_path', lambda name: stale)
    body = campaign_docs.page_body(campaign, rows, params())   # the page agrees with the rows
    problems = campaign_docs.check_block(NAME, body, fast=True)
    (problem,) = problems
    assert problem.startswith(f'{stale}: run {i}, max_abs_turntable_speed: documented '
                              f'{rows[i]["max_abs_turntable_speed"]!r}, derived '), problem


def test_the_fast_sample_is_whole_grid_cells():
    campaign = load_campaign(find_campaign('push_envelope'))
    sample = campaign_docs.fast_sample(campaign)
    cells = {i % campaign.cells for i in sample}
    assert len(cells) == campaign_docs.FAST_CELLS
    assert len(sample) == campaign_docs.FAST_CELLS * campaign.runs // campaign.cells
    assert sample == campaign_docs.fast_sample(campaign)      # drawn from the campaign seed


@pytest.mark.parametrize('name', ['chapter5'])
def test_chapter5_is_the_campaign_pages_and_a_changed_number_is_caught(name):
    path = campaign_docs.results_dir() / 'chapter5.md'
    body = find_block(path.read_text(encoding='utf-8'),
                      f'{campaign_docs.BLOCK_MODULE}:{name}').body
    assert campaign_docs.check_block(name, body, fast=True) == []
    stale = body.replace('pass 64 of 64', 'pass 63 of 64', 1)
    assert stale != body
    (problem,) = campaign_docs.check_block(name, stale, fast=True)
    assert str(path) in problem and 'pass 63 of 64' in problem and 'pass 64 of 64' in problem
