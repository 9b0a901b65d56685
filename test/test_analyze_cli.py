"""``analyze <bag> --animation FILE --report FILE`` on a recorded run, as a user types it,
and README's animation re-drawn by it.

The bag is a real in-process run (``python -m unicycle_sim.run --bag``); the command writes
the animation (a GIF whose frames advance) and the report page (one self-contained file:
the verdict, the criteria, the animation inlined, nothing fetched from elsewhere).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from PIL import Image, ImageChops

from graph_helpers import REPO, short_straight


def _short_run(tmp_path: Path) -> Path:
    """A 6 s ``straight`` run recorded to ``tmp_path/bag``."""
    path = short_straight(tmp_path, 'analyze_short', 6.0)
    bag = tmp_path / 'bag'
    done = subprocess.run([sys.executable, '-m', 'unicycle_sim.run', '--scenario', str(path),
                           '--bag', str(bag)], cwd=REPO, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    return bag


def test_analyze_writes_the_animation_and_the_report_page_of_a_bag(tmp_path):
    bag = _short_run(tmp_path)
    gif, page = tmp_path / 'out' / 'run.gif', tmp_path / 'out' / 'report.html'
    done = subprocess.run([sys.executable, '-m', 'unicycle_analysis.cli', str(bag), '--no-png',
                           '--animation', str(gif), '--animation-fps', '5', '--report',
                           str(page)], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert 'Verdict       PASS' in done.stdout, done.stdout

    with Image.open(gif) as img:
        assert img.format == 'GIF'
        # 6 s at 2x real time and 5 frames/s: about 15 frames
        assert 10 <= img.n_frames <= 20, img.n_frames
        img.seek(0)
        first = img.convert('RGB')
        img.seek(img.n_frames - 1)
        last = img.convert('RGB')
    assert ImageChops.difference(first, last).getbbox() is not None   # the frames advance

    html = page.read_text(encoding='utf-8')
    assert re.search(r'<span id="verdict" class="verdict [^"]*">PASS</span>', html)
    assert 'analyze_short' in html and 'id="criteria"' in html
    assert re.search(r'<img id="animation" [^>]*src="data:image/gif;base64,', html)
    # self-contained: every src/href is inline data or a fragment
    refs = re.findall(r'(?:src|href)="([^"]*)"', html)
    assert refs and all(r.startswith(('data:', '#')) for r in refs), \
        [r for r in refs if not r.startswith(('data:', '#'))]


def test_readme_s_animation_is_what_the_command_draws_from_today_s_default_run(tmp_path):
    """``docs/media/default_run.gif`` (README) is re-drawn byte for byte by the command README
    gives, from today's default run (the in-process run: the graph's bit for bit)."""
    bag = tmp_path / 'bag'
    gif = tmp_path / 'default_run.gif'
    for args in (['unicycle_sim.run', '--scenario', 'default', '--bag', str(bag)],
                 ['unicycle_analysis.cli', str(bag), '--no-png', '--animation', str(gif),
                  '--animation-fps', '5', '--animation-speed', '4']):
        done = subprocess.run([sys.executable, '-m', *args], cwd=REPO, capture_output=True,
                              text=True, timeout=300)
        assert done.returncode == 0, done.stdout + done.stderr
    assert gif.read_bytes() == (REPO / 'docs' / 'media' / 'default_run.gif').read_bytes(), \
        'docs/media/default_run.gif is stale: re-draw it with the command README gives'
