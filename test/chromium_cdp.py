"""Headless Chromium (Debian's ``chromium``) driven over the DevTools protocol: the tests'
real browser.

:class:`Chromium` starts ``chromium --headless`` with an empty profile and no background
networking, opens one page and speaks the Chrome DevTools Protocol to it over its
WebSocket (``websockets``' synchronous client): navigate and wait for the load event, take
a screenshot, evaluate JavaScript, and collect what the console reported (``console.error``,
uncaught exceptions, the browser's own error log: a failed load, a refused request) and
every request the page made.

:func:`chromium_path` finds the browser; where it is missing the test fails, naming what
to install (``make test`` installs it first: ``tools/install-test-tools.sh``): a browser
test never passes by not running.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

import pytest

#: Debian's packages: ``chromium`` (``/usr/bin/chromium``)
CANDIDATES = ('chromium', 'chromium-browser', 'google-chrome')
#: flags of a quiet, isolated headless browser (no sandbox: the tests may run as root)
FLAGS = ('--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--disable-dev-shm-usage', '--hide-scrollbars', '--mute-audio',
         '--remote-debugging-port=0')


def chromium_path() -> str:
    """The browser's path; the test fails when there is none."""
    for name in CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    pytest.fail('no Chromium on PATH (Debian: apt-get install chromium; '
                'tools/install-test-tools.sh, which make test runs, installs it)')


class Chromium:
    """One headless browser with one page (a context manager).

    :param executable: the browser (:func:`chromium_path`)
    :param width: window width [px]
    :param height: window height [px]
    """

    def __init__(self, executable: str, width: int = 1200, height: int = 900) -> None:
        self.executable = executable
        self.size = (width, height)
        self.events: list[dict[str, Any]] = []
        self._next_id = 0
        self._profile = tempfile.TemporaryDirectory(prefix='unicycle-chromium-')
        self._proc: subprocess.Popen | None = None
        self._ws: Any = None
        self._stack = contextlib.ExitStack()

    def __enter__(self) -> Chromium:
        from websockets.sync.client import connect

        profile = Path(self._profile.name)
        self._proc = subprocess.Popen(
            [self.executable, *FLAGS, f'--user-data-dir={profile}',
             f'--window-size={self.size[0]},{self.size[1]}', 'about:blank'],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = profile / 'DevToolsActivePort'
        deadline = time.monotonic() + 60.0
        while not port_file.is_file() or not port_file.read_text().strip():
            if self._proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f'{self.executable} did not start (exit '
                                   f'{self._proc.poll()})')
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])
        pages: list[dict[str, Any]] = []
        while not pages:
            with urllib.request.urlopen(f'http://127.0.0.1:{port}/json/list', timeout=10) as r:
                pages = [t for t in json.load(r) if t.get('type') == 'page']
            if not pages:
                time.sleep(0.05)
        self._ws = self._stack.enter_context(
            connect(pages[0]['webSocketDebuggerUrl'], max_size=None, open_timeout=30))
        for domain in ('Page', 'Runtime', 'Log', 'Network'):
            self.call(f'{domain}.enable')
        return self

    def __exit__(self, *exc: object) -> None:
        self._stack.close()
        if self._proc is not None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._profile.cleanup()

    # ------------------------------------------------------------------ protocol
    def call(self, method: str, params: dict[str, Any] | None = None,
             timeout: float = 60.0) -> dict[str, Any]:
        """One DevTools command; its result (events that arrive meanwhile are kept)."""
        self._next_id += 1
        ident = self._next_id
        self._ws.send(json.dumps({'id': ident, 'method': method, 'params': params or {}}))
        deadline = time.monotonic() + timeout
        while True:
            msg = json.loads(self._ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            if msg.get('id') == ident:
                if 'error' in msg:
                    raise RuntimeError(f'{method}: {msg["error"]}')
                return msg.get('result', {})
            self.events.append(msg)

    def wait_event(self, method: str, timeout: float = 60.0) -> dict[str, Any]:
        """The first event ``method`` (kept ones first), waiting for it."""
        for ev in self.events:
            if ev.get('method') == method:
                self.events.remove(ev)
                return ev
        deadline = time.monotonic() + timeout
        while True:
            msg = json.loads(self._ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            if msg.get('method') == method:
                return msg
            self.events.append(msg)

    def drain(self, seconds: float = 0.2) -> None:
        """Keep the events that arrive within ``seconds``."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            try:
                self.events.append(json.loads(self._ws.recv(timeout=0.05)))
            except TimeoutError:
                continue

    # ------------------------------------------------------------------ page
    def open(self, url: str) -> None:
        """Navigate and wait for the page's load event."""
        self.call('Page.navigate', {'url': url})
        self.wait_event('Page.loadEventFired')

    def screenshot(self, path: str | Path | None = None) -> bytes:
        """The page as PNG bytes (and written to ``path`` when given)."""
        png = __import__('base64').b64decode(self.call('Page.captureScreenshot',
                                                       {'format': 'png'})['data'])
        if path is not None:
            Path(path).write_bytes(png)
        return png

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression on the page."""
        result = self.call('Runtime.evaluate', {'expression': expression,
                                                'returnByValue': True})
        if 'exceptionDetails' in result:
            raise RuntimeError(f'{expression}: {result["exceptionDetails"]}')
        return result['result'].get('value')

    def console_errors(self) -> list[str]:
        """What the page reported as an error: ``console.error``/``assert``, uncaught
        exceptions, the browser's error log entries."""
        self.drain()
        out = []
        for ev in self.events:
            method, params = ev.get('method'), ev.get('params', {})
            if method == 'Runtime.consoleAPICalled' and params.get('type') in ('error', 'assert'):
                out.append(' '.join(str(a.get('value', a.get('description', '')))
                                    for a in params.get('args', [])))
            elif method == 'Runtime.exceptionThrown':
                out.append(str(params.get('exceptionDetails', {}).get('text')))
            elif method == 'Log.entryAdded' and params.get('entry', {}).get('level') == 'error':
                out.append(str(params['entry'].get('text')))
        return out

    def requests(self) -> list[str]:
        """The URLs the page requested (``data:`` URIs included)."""
        self.drain()
        return [ev['params']['request']['url'] for ev in self.events
                if ev.get('method') == 'Network.requestWillBeSent']
