"""Helpers of the browser pendant's tests: ``ptr serve`` in a child process, Debian's Chromium
driven by Playwright (the driver only: nothing is downloaded), and where screenshots go.

The browser: ``/usr/bin/chromium`` (``apt-get install chromium``; .ci/run installs it).  In CI
(``CI=true``) a missing browser fails the tests that need it; on a developer's machine they are
skipped with the command that installs it.
"""
from __future__ import annotations

import json
import os
import queue
import re
import subprocess
import sys
import threading
import time
from pathlib import Path
from urllib.parse import urlsplit

import pytest

CHROMIUM = os.environ.get("PTR_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
INSTALL = "apt-get update && apt-get install -y chromium"
TABLET = {"width": 1024, "height": 768}
PHONE = {"width": 390, "height": 844}


def need_chromium() -> str:
    """The browser's path; fails in CI, skips elsewhere, when it is not installed."""
    if not Path(CHROMIUM).exists():
        msg = f"Chromium is not installed at {CHROMIUM}: {INSTALL}"
        if os.environ.get("CI") == "true":
            pytest.fail(msg, pytrace=False)
        pytest.skip(msg)
    return CHROMIUM


def plain_scheduling() -> None:
    """Put this thread back on the ordinary scheduler before it starts a child.

    libfranka (tests/test_franka.py drives the FR3 in this process) puts the thread it runs on
    under SCHED_FIFO as root, and children inherit it: a browser or a ``ptr serve`` at real-time
    priority that spins starves the whole machine.  The children here are made ordinary."""
    try:
        if os.sched_getscheduler(0) != os.SCHED_OTHER:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux, or not allowed
        pass


def start_playwright():
    plain_scheduling()
    from playwright.sync_api import sync_playwright
    return sync_playwright().start()


def launch(pw):
    plain_scheduling()
    return pw.chromium.launch(executable_path=need_chromium(), args=CHROMIUM_ARGS)


def without_3d_view(page, served) -> None:
    """The page's 3-D view (Meshcat, through ``ptr serve``'s /view/) renders without end: a page
    that does not need it gets an empty one (the iframe is there, its scene is not drawn)."""
    view = re.compile("^" + re.escape(served.base) + r"/view/")
    page.route(view, lambda route: route.fulfill(status=200, content_type="text/html",
                                                  body="<!doctype html><title>3-D view</title>"))


def artifacts(tmp_path_factory) -> Path:
    """Where screenshots go: $PTR_TEST_ARTIFACTS, else a folder under pytest's tmp."""
    where = os.environ.get("PTR_TEST_ARTIFACTS")
    if where:
        p = Path(where)
        p.mkdir(parents=True, exist_ok=True)
        return p
    return tmp_path_factory.mktemp("web-screenshots")


class Served:
    """``ptr serve ARGS`` in a child process; ``url`` is the address it printed."""

    def __init__(self, *args, cwd: Path, timeout: float = 240):
        env = dict(os.environ, XDG_STATE_HOME=str(cwd / "state"), PYTHONUNBUFFERED="1")
        code = "import sys; from pointing.runtime.cli import main; sys.exit(main(sys.argv[1:]))"
        plain_scheduling()
        self.proc = subprocess.Popen([sys.executable, "-c", code, "serve", "--port", "0", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     cwd=cwd, env=env)
        self.stderr: list[str] = []
        self.stdout: list[str] = []
        lines: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._read, args=(self.proc.stdout, self.stdout, lines),
                         daemon=True).start()
        threading.Thread(target=self._read, args=(self.proc.stderr, self.stderr, None),
                         daemon=True).start()
        end = time.monotonic() + timeout
        self.url = None
        while self.url is None:
            try:
                line = lines.get(timeout=max(end - time.monotonic(), 0.1))
            except queue.Empty:
                line = None
            if line is None or time.monotonic() > end:
                self.close()
                raise AssertionError("ptr serve printed no address:\n" + "".join(self.stderr))
            if line.startswith("http://"):
                self.url = line.strip()
        u = urlsplit(self.url)
        self.base = f"{u.scheme}://{u.netloc}"
        self.token = u.query.split("token=", 1)[1]

    @staticmethod
    def _read(stream, into, lines) -> None:
        for line in stream:
            into.append(line)
            if lines is not None:
                lines.put(line)
        if lines is not None:
            lines.put(None)

    def close(self, timeout: float = 60) -> int:
        if self.proc.poll() is None:
            self.proc.terminate()
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:  # pragma: no cover - it stops on SIGTERM
            self.proc.kill()
            return self.proc.wait()


#: The key of "the tests' tab": each ws_session is that tab again (a reload), which gets control
#: back if it had it; another key (or none) is another tab.
TAB = "tab-of-the-tests"


def ws_session(served: Served, steps, *, origin: str | None = "same", key: str | None = TAB):
    """Run ``steps(ws, receive)`` (an async function) on a websocket to ``served`` from the tab
    ``key``; ``receive(kind)`` returns the next message of that type."""
    import asyncio

    import aiohttp

    async def main():
        headers = {}
        if origin == "same":
            headers["Origin"] = served.base
        elif origin is not None:
            headers["Origin"] = origin
        url = f"{served.base}/ws?token={served.token}" + (f"&key={key}" if key else "")
        async with aiohttp.ClientSession() as http:
            async with http.ws_connect(url, headers=headers) as ws:
                return await steps(ws, receiver(ws))
    return asyncio.run(main())


def receiver(ws, timeout: float = 120):
    """``receive(kind)`` for the websocket ``ws``: the next message of that type (an
    AssertionError if the socket closes first, TimeoutError after ``timeout`` s)."""
    import asyncio

    import aiohttp

    async def receive(kind, timeout=timeout):
        while True:
            m = await asyncio.wait_for(ws.receive(), timeout)
            if m.type != aiohttp.WSMsgType.TEXT:
                raise AssertionError(f"the websocket closed waiting for {kind}")
            msg = json.loads(m.data)
            if msg["type"] == kind:
                return msg
    return receive
