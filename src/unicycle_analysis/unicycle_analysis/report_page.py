"""A run's report page: one self-contained HTML file that opens in any browser.

:func:`run_page` writes ``report.html`` of one run -- the verdict, the criteria table
(value, bound, pass or fail of each), the animation of the robot
(:mod:`unicycle_analysis.animation`), the time histories (:mod:`unicycle_analysis.plot`),
the time source's run report (steps, simulated and wall time, real-time factor) and the
parameters that differ from the defaults (:func:`parameter_changes`: the run's params
files against the shipped ``config/``, and the scenario's ``parameters`` section).
:func:`markdown_page` turns a campaign's ``report.md`` and its figures into the same kind
of page.

Self-contained: every image is a ``data:`` URI, the style sheet is inline, there is no
script and no reference to anything outside the file, so the page needs no network and
no other file.  No ROS dependency.
"""

from __future__ import annotations

import base64
import html
import math
import re
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from unicycle_bag.run_series import RunSeries
from unicycle_model.paramset import flatten
from unicycle_scenario.bag_format import FILE_KEY_PREFIX
from unicycle_scenario.report import RunReport
from unicycle_scenario.spec import Scenario

from .metrics import RunMetrics
from .verdict import Verdict

__all__ = ['ParameterChange', 'parameter_changes', 'run_page', 'markdown_page', 'campaign_page',
           'data_uri',
           'REPORT_PAGE', 'PAGE_ANIMATION_FPS', 'PAGE_ANIMATION_SPEED', 'PAGE_MAX_FRAMES']

#: file name of the page in a run (or campaign) directory
REPORT_PAGE = 'report.html'
#: the page's animation: frames per second of playback, simulated seconds per second, and
#: at most this many frames (a long run plays faster)
PAGE_ANIMATION_FPS = 5.0
PAGE_ANIMATION_SPEED = 2.0
PAGE_MAX_FRAMES = 200

_STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.15em; margin-top: 1.6em; }
.pass { background: #1a7f37; } .fail { background: #c62828; } .none { background: #777; }
.verdict { color: white; padding: 0.15em 0.6em; border-radius: 0.3em; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.failed td { background: #fde7e7; }
img { max-width: 100%; }
pre { background: #f6f8fa; padding: 0.8em; overflow-x: auto; }
.muted { color: #666; }
"""


def data_uri(path: str | Path, mime: str | None = None) -> str:
    """The file as a ``data:`` URI (base64); the type from the suffix unless given."""
    path = Path(path)
    mime = mime or {'.png': 'image/png', '.gif': 'image/gif', '.svg': 'image/svg+xml',
                    '.jpg': 'image/jpeg', '.jpeg': 'image/jpeg'}.get(path.suffix.lower(),
                                                                     'application/octet-stream')
    return f'data:{mime};base64,{base64.b64encode(path.read_bytes()).decode("ascii")}'


def _e(value: object) -> str:
    return html.escape(str(value), quote=True)


def _page(title: str, body: Sequence[str]) -> str:
    return ('<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f'<title>{_e(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n'
            + '\n'.join(body) + '\n</body>\n</html>\n')


@dataclass(frozen=True)
class ParameterChange:
    """One parameter whose value in the run is not the default.

    :param where: the params file (``control.yaml``) or ``scenario``
    :param section: the params-file section (``/**/lateral_controller``) or the node
    :param name: the dotted parameter name
    :param value: the run's value
    :param default: the shipped value (``None``: not in the shipped files)
    """

    where: str
    section: str
    name: str
    value: Any
    default: Any


def _flat_sections(text: str) -> dict[tuple[str, str], Any]:
    doc = yaml.safe_load(text) or {}
    out: dict[tuple[str, str], Any] = {}
    if not isinstance(doc, Mapping):
        return out
    for section, body in doc.items():
        params = body.get('ros__parameters') if isinstance(body, Mapping) else None
        if isinstance(params, Mapping):
            out.update({(str(section), k): v for k, v in flatten(params).items()})
    return out


def parameter_changes(metadata: Mapping[str, str], scenario: Scenario | None,
                      defaults_dir: str | Path | None = None) -> list[ParameterChange]:
    """The run's parameters that differ from the defaults: every value of the params files
    embedded in the bag (``file:`` keys of its run metadata record) that the shipped file
    of the same name (in ``defaults_dir``, default the config directory) gives another
    value or lacks, then every entry of the scenario's ``parameters`` section."""
    from unicycle_scenario.locate import config_dir

    base = Path(defaults_dir) if defaults_dir is not None else config_dir()
    out: list[ParameterChange] = []
    for key, text in sorted(metadata.items()):
        if not key.startswith(FILE_KEY_PREFIX) or not key.endswith('.yaml'):
            continue
        name = Path(key[len(FILE_KEY_PREFIX):]).name
        shipped = base / name
        if not shipped.is_file():
            continue                        # the scenario file, or a file of the user's
        try:
            run_values = _flat_sections(text)
            defaults = _flat_sections(shipped.read_text(encoding='utf-8'))
        except yaml.YAMLError:
            continue
        for (section, param), value in run_values.items():
            default = defaults.get((section, param))
            if (section, param) not in defaults or default != value:
                out.append(ParameterChange(name, section, param, value, default))
    if scenario is not None:
        for node, flat in sorted(scenario.node_params.items()):
            out += [ParameterChange('scenario', node, k, v, None) for k, v in sorted(flat.items())]
    return out


def _fmt(value: float) -> str:
    return 'n/a' if value is None or not math.isfinite(value) else f'{value:.4g}'


def _criteria_table(verdict: Verdict | None) -> list[str]:
    if verdict is None:
        return ['<p class="muted">No pass criteria (no scenario in the bag).</p>']
    rows = ['<table id="criteria"><tr><th>criterion</th><th>value</th><th>bound</th>'
            '<th>unit</th><th>result</th></tr>']
    for c in verdict.checks:
        rows.append(f'<tr class="{"passed" if c.passed else "failed"}"><td>{_e(c.label)}</td>'
                    f'<td class="num">{_fmt(c.value)}</td><td class="num">{_fmt(c.bound)}</td>'
                    f'<td>{_e(c.unit)}</td><td>{"pass" if c.passed else "FAIL"}</td></tr>')
    rows.append('</table>')
    return rows


def _report_table(report: RunReport | None) -> list[str]:
    if report is None:
        return ['<p class="muted">No run report in the bag.</p>']
    items = [('status', report.status), ('mode', report.mode), ('steps', report.steps),
             ('simulated time [s]', _fmt(report.sim_time)),
             ('wall time [s]', _fmt(report.wall_time)),
             ('real-time factor', _fmt(report.real_time_factor)), ('message', report.message)]
    return ['<table id="run-report">', *(f'<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>'
                                         for k, v in items), '</table>']


def _changes_table(changes: Sequence[ParameterChange]) -> list[str]:
    if not changes:
        return ['<p id="parameters">Every parameter has its default value.</p>']
    rows = ['<table id="parameters"><tr><th>where</th><th>section / node</th>'
            '<th>parameter</th><th>this run</th><th>default</th></tr>']
    rows += [f'<tr><td>{_e(c.where)}</td><td>{_e(c.section)}</td><td>{_e(c.name)}</td>'
             f'<td>{_e(c.value)}</td><td>{_e("–" if c.default is None else c.default)}</td></tr>'
             for c in changes]
    rows.append('</table>')
    return rows


def run_page(path: str | Path, run: RunSeries, scenario: Scenario | None,
             metrics: RunMetrics, verdict: Verdict | None, summary: str,
             report: RunReport | None = None, plot: str | Path | None = None,
             bag: str | Path | None = None, animation: bool = True) -> Path:
    """Write the report page of one run.

    :param path: the HTML file to write
    :param run: the run's series (the animation, the parameters in its metadata)
    :param scenario: its scenario (``None``: no criteria)
    :param metrics: its figures
    :param verdict: the verdict (``None``: no criteria)
    :param summary: the text summary (:func:`~unicycle_analysis.summary.format_summary`)
    :param report: the time source's run report
    :param plot: the time-history PNG (``None``: drawn here)
    :param bag: the bag's path, shown
    :param animation: include the animation
    :returns: ``path``
    """
    from .animation import geometry_of, render_animation, verdict_text
    from .plot import plot_run

    path = Path(path)
    name = scenario.name if scenario is not None else (Path(bag).parent.name if bag else 'run')
    state, css = (('no criteria', 'none') if verdict is None else
                  ('PASS', 'pass') if verdict.passed else ('FAIL', 'fail'))
    body = [f'<h1>{_e(name)} <span id="verdict" class="verdict {css}">{state}</span></h1>']
    if scenario is not None and scenario.description:
        body.append(f'<p>{_e(scenario.description)}</p>')
    if verdict is not None and not verdict.passed:
        body += ['<ul id="reasons">', *(f'<li>{_e(r)}</li>' for r in verdict.reasons), '</ul>']
    body.append(f'<p class="muted">{metrics.duration:.2f} s simulated, {metrics.steps} steps'
                + (f'; bag {_e(bag)}' if bag is not None else '')
                + f'; page written {time.strftime("%Y-%m-%d %H:%M:%S")}</p>')
    body += ['<h2>Criteria</h2>', *_criteria_table(verdict)]
    with tempfile.TemporaryDirectory(prefix='unicycle-report-') as tmp:
        if animation:
            speed = max(PAGE_ANIMATION_SPEED,
                        float(run.t[-1] - run.t[0]) * PAGE_ANIMATION_FPS / PAGE_MAX_FRAMES)
            gif = render_animation(run, geometry_of(run)[0], Path(tmp) / 'run.gif',
                                   verdict_text(verdict), name, fps=PAGE_ANIMATION_FPS,
                                   speed=speed, dpi=72)
            body += ['<h2>The robot</h2>',
                     f'<p class="muted">From behind and from above, from the run\'s true '
                     f'state; {speed:g}&times; real time.</p>',
                     f'<img id="animation" alt="animation of the run" src="{data_uri(gif)}">']
        png = Path(plot) if plot is not None else plot_run(run, Path(tmp) / 'plot.png',
                                                           title=f'{name} -- {state}')
        body += ['<h2>Time histories</h2>',
                 f'<img id="time-histories" alt="time histories" src="{data_uri(png)}">']
        body += ['<h2>Run</h2>', *_report_table(report), f'<pre id="summary">{_e(summary)}</pre>']
        body += ['<h2>Parameters that differ from the defaults</h2>',
                 *_changes_table(parameter_changes(run.metadata, scenario))]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(_page(f'{name}: {state}', body), encoding='utf-8')
    return path


_IMAGE = re.compile(r'!\[([^\]]*)\]\(([^)\s]+)\)')
_LINK = re.compile(r'\[([^\]]+)\]\(([^)\s]+)\)')
_CODE = re.compile(r'`([^`]+)`')
_BOLD = re.compile(r'\*\*([^*]+)\*\*')


def _inline(text: str, base: Path) -> str:
    """Escape, then ``**bold**``, `` `code` ``, images (embedded when the file exists beside
    the report) and links (kept as text: the page points nowhere)."""
    out = _e(text)
    out = _CODE.sub(r'<code>\1</code>', out)
    out = _BOLD.sub(r'<b>\1</b>', out)

    def image(m: re.Match[str]) -> str:
        target = base / html.unescape(m.group(2))
        if target.is_file():
            return f'<img alt="{m.group(1)}" src="{data_uri(target)}">'
        return f'<span class="muted">[{m.group(1)}: {m.group(2)} not found]</span>'

    out = _IMAGE.sub(image, out)
    return _LINK.sub(r'\1', out)


def markdown_page(markdown: str, path: str | Path, title: str, base: str | Path,
                  images: Sequence[str | Path] = ()) -> Path:
    """Write ``markdown`` (headings, paragraphs, lists, pipe tables, images, code blocks)
    as a self-contained page; images referenced relative to ``base`` are embedded, and
    ``images`` not referenced in the text are appended.

    :returns: ``path``
    """
    base = Path(base)
    body: list[str] = []
    lines = markdown.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith('```'):
            block = []
            i += 1
            while i < len(lines) and not lines[i].startswith('```'):
                block.append(lines[i])
                i += 1
            body.append(f'<pre>{_e(chr(10).join(block))}</pre>')
        elif m := re.match(r'^(#{1,6})\s+(.*)', line):
            level = len(m.group(1))
            body.append(f'<h{level}>{_inline(m.group(2), base)}</h{level}>')
        elif line.lstrip().startswith('|'):
            rows = []
            while i < len(lines) and lines[i].lstrip().startswith('|'):
                cells = [c.strip() for c in lines[i].strip().strip('|').split('|')]
                if not all(re.fullmatch(r':?-+:?', c) for c in cells if c):
                    rows.append(cells)
                i += 1
            i -= 1
            if rows:
                head, *rest = rows
                body.append('<table><tr>' + ''.join(f'<th>{_inline(c, base)}</th>' for c in head)
                            + '</tr>' + ''.join('<tr>' + ''.join(
                                f'<td>{_inline(c, base)}</td>' for c in r) + '</tr>'
                                for r in rest) + '</table>')
        elif re.match(r'^\s*[*-]\s+', line):
            items = []
            while i < len(lines) and re.match(r'^\s*[*-]\s+', lines[i]):
                items.append(re.sub(r'^\s*[*-]\s+', '', lines[i]))
                i += 1
            i -= 1
            body.append('<ul>' + ''.join(f'<li>{_inline(t, base)}</li>' for t in items) + '</ul>')
        elif line.strip():
            para = [line]
            while i + 1 < len(lines) and lines[i + 1].strip() and not re.match(
                    r'^(#|\||```|\s*[*-]\s)', lines[i + 1]):
                i += 1
                para.append(lines[i])
            body.append(f'<p>{_inline(" ".join(para), base)}</p>')
        i += 1
    referenced = {html.unescape(m.group(2)) for m in _IMAGE.finditer(markdown)}
    extra = [Path(p) for p in images if Path(p).name not in referenced
             and str(Path(p).relative_to(base) if Path(p).is_relative_to(base) else p)
             not in referenced]
    for img in extra:
        body += [f'<h2>{_e(img.stem)}</h2>', f'<img alt="{_e(img.stem)}" src="{data_uri(img)}">']
    path = Path(path)
    path.write_text(_page(title, body), encoding='utf-8')
    return path


def campaign_page(out_dir: str | Path, title: str) -> Path:
    """``<out_dir>/report.html``: the campaign's ``report.md`` with every figure of the
    directory (``*.png``) embedded (:func:`markdown_page`).

    :raises FileNotFoundError: when there is no ``report.md``
    """
    out_dir = Path(out_dir)
    text = (out_dir / 'report.md').read_text(encoding='utf-8')
    return markdown_page(text, out_dir / REPORT_PAGE, f'campaign {title}', out_dir,
                         sorted(out_dir.glob('*.png')))
