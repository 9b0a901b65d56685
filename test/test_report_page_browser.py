"""The run report page in a real browser: headless Chromium loads what ``make run`` wrote.

The runner (``make run``'s ``run_cli``) writes ``<run>/report.html`` at the end of a run of
the graph; Chromium (:mod:`chromium_cdp`, the DevTools protocol) opens it from the file
with the network unused: the page is not blank, shows the verdict and the criteria, its
animation advances (a later screenshot of it differs from the first), it loaded nothing but
itself and its ``data:`` images, and the console reported no error.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from chromium_cdp import Chromium, chromium_path

from graph_helpers import REPO, offset_domain, short_straight

pytestmark = pytest.mark.graph
DOMAIN = 103
#: where a screenshot of the page is kept for people to look at (unset: not kept)
EVIDENCE_ENV = 'UNICYCLE_REPORT_SCREENSHOT'


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert('RGB'), dtype=np.int16)


def _run_dir(tmp_path: Path) -> Path:
    path = short_straight(tmp_path, 'page_short', 8.0)
    done = subprocess.run(
        [sys.executable, '-m', 'unicycle_bringup.run_cli', '--scenario', str(path),
         '--runs-dir', str(tmp_path / 'runs'), '--domain-id', str(offset_domain(DOMAIN))],
        cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    (run_dir,) = (tmp_path / 'runs').iterdir()
    assert f'Report        {run_dir / "report.html"}' in done.stdout
    return run_dir


def test_the_runners_report_page_renders_animates_and_logs_no_error(tmp_path):
    browser = chromium_path()
    page = _run_dir(tmp_path) / 'report.html'
    with Chromium(browser) as chrome:
        chrome.open(page.as_uri())
        shot = chrome.screenshot()
        if os.environ.get(EVIDENCE_ENV):
            Path(os.environ[EVIDENCE_ENV]).write_bytes(shot)
        pixels = _pixels(shot)
        assert pixels.std() > 20                                    # not a blank page
        assert chrome.evaluate("document.getElementById('verdict').textContent") == 'PASS'
        rows = chrome.evaluate("document.querySelectorAll('#criteria tr').length")
        assert rows >= 5
        assert chrome.evaluate("document.getElementById('animation').complete && "
                               "document.getElementById('animation').naturalWidth") > 100
        box = chrome.evaluate("(() => { const img = document.getElementById('animation'); "
                              "img.scrollIntoView(); const r = img.getBoundingClientRect(); "
                              "return [r.left, r.top, r.right, r.bottom]; })()")
        x0, y0, x1, y1 = (round(v) for v in box)
        first = _pixels(chrome.screenshot())[y0:y1, x0:x1]
        assert first.size > 0
        change = 0                                     # until a later frame differs
        deadline = time.monotonic() + 30.0
        while change <= 50 and time.monotonic() < deadline:
            later = _pixels(chrome.screenshot())[y0:y1, x0:x1]
            assert later.shape == first.shape
            change = int(np.abs(first - later).max())
        assert change > 50, 'the animation did not advance in 30 s'
        requests = chrome.requests()
        assert [u for u in requests if not u.startswith('data:')] == [page.as_uri()]
        assert chrome.console_errors() == []
