"""Every documented number agrees with the code: the fast check of
``python -m unicycle_experiments.results`` over README.md and docs/**/*.md, and the check
failing on a page with one number changed.

No process and no DDS participant is started (the checks run the in-process runner), so
these are not graph tests.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from unicycle_experiments.doc_blocks import blocks, find_block
from unicycle_experiments.results import check_page, check_pages, format_problems, pages

ROOT = Path(__file__).resolve().parents[1]
CHAPTER3 = ROOT / 'docs' / 'results' / 'chapter3.md'


def test_every_documented_number_agrees_with_the_code():
    checks = check_pages(ROOT, fast=True)
    ids = {c.block_id for c in checks}
    # the pages this check is for: the chapter-3 table, README's summary and what-if,
    # chapter 4's analysis
    assert {'unicycle_experiments.friction_eval:adaptation',
            'unicycle_experiments.friction_eval:readme',
            'unicycle_experiments.whatif_example:whatif',
            'unicycle_experiments.chapter4_doc:analysis'} <= ids
    assert format_problems(checks) == []


def test_a_stale_figure_fails_the_check(tmp_path):
    """A copy of the chapter-3 page with one median changed: the check names the page, the
    block, the cell, the documented and the derived value."""
    text = CHAPTER3.read_text(encoding='utf-8')
    block = find_block(text, 'unicycle_experiments.friction_eval:adaptation')
    row = next(line for line in block.body.splitlines() if line.startswith('| speed_steps'))
    cells = row.split('|')
    roll = cells[6]          # | scenario | method | layer | passed | falls | roll RMS |
    median = re.match(r'\s*(\d+\.\d+)', roll)
    assert median, row
    stale_value = f'{float(median[1]) + 0.11:.2f}'
    stale_row = '|'.join(cells[:6] + [roll.replace(median[1], stale_value, 1)] + cells[7:])
    stale = tmp_path / 'docs' / 'results' / 'chapter3.md'
    stale.parent.mkdir(parents=True)
    stale.write_text(text.replace(row, stale_row, 1), encoding='utf-8')

    checks = check_page(stale, fast=True, root=ROOT)
    problems = format_problems(checks)
    print('\n'.join(problems))
    assert len(problems) == 1, problems
    msg = problems[0]
    assert 'friction_eval:adaptation' in msg and str(stale) in msg
    assert 'roll RMS [°]' in msg and 'speed_steps' in msg
    assert f"documented '{stale_value} (" in msg and f"derived '{median[1]} (" in msg
    # the unchanged page passes
    shutil.copy(CHAPTER3, stale)
    assert format_problems(check_page(stale, fast=True, root=ROOT)) == []


def test_a_block_without_a_checker_fails(tmp_path):
    page = tmp_path / 'page.md'
    page.write_text('<!-- generated: no_such_module:numbers · nothing -->\n1.0\n'
                    '<!-- end generated: no_such_module:numbers -->\n'
                    '<!-- generated: unicycle_experiments.doc_blocks:x -->\n2.0\n'
                    '<!-- end generated: unicycle_experiments.doc_blocks:x -->\n'
                    '<!-- generated: unicycle_experiments.friction_eval:no_such_block -->\n'
                    '<!-- end generated: unicycle_experiments.friction_eval:no_such_block -->\n',
                    encoding='utf-8')
    problems = format_problems(check_page(page, fast=True, root=ROOT))
    assert len(problems) == 3
    assert 'no_such_module:numbers: no check: ModuleNotFoundError' in problems[0]
    assert 'has no check_block' in problems[1]
    assert "writes no block 'no_such_block'" in problems[2]
    page.write_text('<!-- generated: a.b:c -->\nno end\n', encoding='utf-8')
    assert 'has no end marker' in format_problems(check_page(page, fast=True, root=ROOT))[0]


@pytest.mark.parametrize('page', pages(ROOT), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_page_parses(page):
    blocks(page.read_text(encoding='utf-8'), str(page))
