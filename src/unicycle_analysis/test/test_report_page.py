"""The report page: self-contained HTML, the criteria, the parameters that differ."""

from __future__ import annotations

import re

from unicycle_analysis.report_page import (
    campaign_page,
    markdown_page,
    parameter_changes,
    run_page,
)
from unicycle_analysis.summary import format_summary, judge_run
from unicycle_scenario.spec import parse_scenario

from synthetic_runs import REPO, SCENARIOS, make_run  # noqa: E402 - loaded by conftest.py

CONFIG = REPO / 'config'


def _external_refs(text: str) -> list[str]:
    """Every src/href that is not a data: URI or a fragment."""
    return [u for u in re.findall(r'(?:src|href)="([^"]*)"', text)
            if not u.startswith(('data:', '#'))]


def test_changed_values_and_the_scenario_section_are_listed():
    meta = {f'file:/x/{f}': (CONFIG / f).read_text() for f in ('robot.yaml', 'graph.yaml')}
    assert parameter_changes(meta, None, CONFIG) == []          # the shipped files: none
    graph = (CONFIG / 'graph.yaml').read_text().replace('stall_timeout: 5.0', 'stall_timeout: 7.5')
    meta['file:/x/graph.yaml'] = graph
    meta['file:/x/control.yaml'] = (CONFIG / 'control.yaml').read_text()   # unchanged
    found = parameter_changes(meta, None, CONFIG)
    assert [(c.where, c.section, c.name, c.value, c.default) for c in found] == \
        [('graph.yaml', '/**', 'graph.stall_timeout', 7.5, 5.0)]
    text = (SCENARIOS / 'default.yaml').read_text() + \
        '\nparameters:\n  lateral_controller: {lateral.law: lti_lqg}\n'
    scen = parse_scenario(text, 'test', default_name='default')
    found = parameter_changes(meta, scen, CONFIG)
    assert ('scenario', 'lateral_controller', 'lateral.law', 'lti_lqg') in \
        [(c.where, c.section, c.name, c.value) for c in found]


def test_run_page_is_one_self_contained_file(tmp_path):
    scen = parse_scenario((SCENARIOS / 'default.yaml').read_text(), 'test',
                          default_name='default')
    run = make_run(n=200, roll=lambda t: 0.2 if t > 8.0 else 0.0)    # |roll| beyond 5 deg
    metrics, verdict = judge_run(scen, run)
    assert not verdict.passed
    page = run_page(tmp_path / 'report.html', run, scen, metrics, verdict,
                    format_summary(scen, metrics, verdict))
    text = page.read_text()
    assert _external_refs(text) == []
    assert 'class="verdict fail">FAIL<' in text
    assert text.count('<tr class="failed">') == sum(not c.passed for c in verdict.checks) > 0
    assert 'data:image/gif;base64,' in text and 'data:image/png;base64,' in text
    assert '<script' not in text


def test_markdown_page_embeds_the_figures(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1))
    fig.subplots().plot([0, 1], [1, 0])
    fig.savefig(tmp_path / 'envelope.png')
    fig.savefig(tmp_path / 'extra.png')
    md = ('# Campaign x\n\nSome **bold** text and `code`, a [link](http://example.org).\n\n'
          '| a | b |\n|---|---:|\n| 1 | 2 |\n\n* one\n* two\n\n![envelope](envelope.png)\n')
    page = markdown_page(md, tmp_path / 'report.html', 'x', tmp_path,
                         images=[tmp_path / 'envelope.png', tmp_path / 'extra.png'])
    text = page.read_text()
    assert _external_refs(text) == []
    assert '<h1>Campaign x</h1>' in text and '<td>2</td>' in text and '<li>two</li>' in text
    assert text.count('data:image/png;base64,') == 2                 # referenced + appended
    assert 'href' not in text                                        # a link is kept as text


def test_campaign_page_is_report_md_with_every_figure(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 1))
    fig.subplots().bar([0, 1], [3, 1])
    for name in ('failure_rate.png', 'envelope.png'):
        fig.savefig(tmp_path / name)
    (tmp_path / 'report.md').write_text('# Campaign `c`\n\n| outcome | runs |\n|---|---:|\n'
                                        '| pass | 9 |\n| fall | 1 |\n')
    text = campaign_page(tmp_path, 'c').read_text()
    assert (tmp_path / 'report.html').is_file() and _external_refs(text) == []
    assert '<td>fall</td><td>1</td>' in text
    assert text.count('data:image/png;base64,') == 2
