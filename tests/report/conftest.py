"""A real headless Chromium, driven over the DevTools protocol on a pipe (standard library only).

``--remote-debugging-pipe`` makes Chromium read JSON commands on fd 3 and write replies and
events on fd 4, each message ended by a NUL byte: no websocket, no extra package. The page is
opened from ``file://`` with networking off (a fresh network namespace where the system allows
it, and in any case a dead proxy and a resolver that resolves nothing), and we record every
console message, uncaught exception, log entry and network request while it loads, then wait
until the page's own self-check (``#uuvkit-status``) has a verdict.
"""

from __future__ import annotations

import base64
import io
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest

#: Most time one page may take to load and draw (s): a page takes 3-8 s, but software WebGL
#: on a shared 2-core machine under load can take several times longer, and a timeout is
#: meant to catch a page that never finishes, not a slow machine.
PAGE_TIMEOUT = 40.0


def chromium_executable() -> str:
    """The Chromium binary: $UUVKIT_CHROMIUM, else ``chromium`` on PATH; fails (never skips)."""
    candidate = os.environ.get("UUVKIT_CHROMIUM") or shutil.which("chromium")
    if not candidate or not os.access(candidate, os.X_OK):
        pytest.fail(
            "Chromium is not installed: the browser tests need a real headless Chromium. "
            "Run `make test`, which installs it (Debian package `chromium`), or set "
            "UUVKIT_CHROMIUM to a Chromium binary.",
            pytrace=False,
        )
    return candidate


def _network_namespace_works() -> bool:
    unshare = shutil.which("unshare")
    if unshare is None:
        return False
    try:
        return subprocess.run([unshare, "--net", "true"], capture_output=True,
                              timeout=5).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


_TRAMPOLINE = (
    "import fcntl, os, sys\n"
    "r, w = (fcntl.fcntl(int(fd), fcntl.F_DUPFD, 10) for fd in sys.argv[1:3])\n"
    "os.dup2(r, 3)\n"
    "os.dup2(w, 4)\n"
    "os.execvp(sys.argv[3], sys.argv[3:])\n"
)


@dataclass
class PageLoad:
    """What happened while a page loaded."""

    status_state: str
    status: dict[str, Any]
    html: str
    console: list[tuple[str, str]] = field(default_factory=list)  # (level, text)
    exceptions: list[str] = field(default_factory=list)
    log: list[tuple[str, str]] = field(default_factory=list)  # (level, text)
    requests: list[str] = field(default_factory=list)
    views: list[Any] = field(default_factory=list)  # screenshots of the views, (h, w, 3) RGB
    probe: Any = None  # the value of the ``probe`` expression, evaluated once the page is ready

    @property
    def errors(self) -> list[str]:
        """Console errors, uncaught exceptions and error log entries, as text."""
        return (
            [text for level, text in self.console if level in ("error", "assert")]
            + self.exceptions
            + [text for level, text in self.log if level == "error"]
        )


class Browser:
    """One headless Chromium process; :meth:`load` opens pages in new tabs."""

    def __init__(self, executable: str, profile: Path):
        self._to_browser_r, self._to_browser_w = os.pipe()
        self._from_browser_r, self._from_browser_w = os.pipe()
        flags = [
            "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-extensions", "--disable-default-apps", "--mute-audio",
            "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
            "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
            "--host-resolver-rules=MAP * ~NOTFOUND", "--window-size=1100,900",
            f"--user-data-dir={profile}", "--remote-debugging-pipe", "about:blank",
        ]
        prefix = [shutil.which("unshare") or "unshare", "--net"] if _network_namespace_works() \
            else []
        reader, writer = self._to_browser_r, self._from_browser_w
        # Chromium wants its pipe on fds 3 (commands in) and 4 (replies out). A small Python
        # trampoline puts them there and execs it (preexec_fn + dup2 fails with EBADF when the
        # parent holds fds 3 and 4, as with matplotlib's open font files; dash's redirections
        # take only one-digit fds). Copies go above 9 first, so no end overwrites the other.
        self.process = subprocess.Popen(
            [sys.executable, "-c", _TRAMPOLINE, str(reader), str(writer), *prefix, executable,
             *flags],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            pass_fds=(reader, writer),
        )
        os.close(reader)
        os.close(writer)
        self._buffer = b""
        #: Most time one command may take (a busy renderer answers late while it draws).
        self.call_timeout = PAGE_TIMEOUT
        self._next_id = 0
        self._events: list[dict[str, Any]] = []

    def _send(self, method: str, params: dict[str, Any] | None = None,
              session: str | None = None) -> int:
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser_w, json.dumps(message).encode() + b"\0")
        return self._next_id

    def _receive(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError("Chromium did not answer in time")
            ready, _, _ = select.select([self._from_browser_r], [], [], remaining)
            if ready:
                chunk = os.read(self._from_browser_r, 1 << 20)
                if not chunk:
                    raise RuntimeError("Chromium closed the DevTools pipe (did it crash?)")
                self._buffer += chunk
        message, _, self._buffer = self._buffer.partition(b"\0")
        return json.loads(message)

    def call(self, method: str, params: dict[str, Any] | None = None,
             session: str | None = None, timeout: float | None = None) -> dict[str, Any]:
        """Send a command and wait for its reply (at most ``timeout`` s: default the page
        timeout of the load under way); events that arrive meanwhile are kept."""
        wanted = self._send(method, params, session)
        deadline = time.monotonic() + (self.call_timeout if timeout is None else timeout)
        while True:
            message = self._receive(deadline)
            if message.get("id") == wanted:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self._events.append(message)

    def load(self, page: Path, timeout: float = PAGE_TIMEOUT, *, width: int | None = None,
             height: int = 900, probe: str | None = None) -> PageLoad:
        """Open ``page`` from file://, record everything, wait for its self-check verdict.

        ``width``, ``height``: the window in CSS px (default the browser's 1100 x 900).
        ``probe``: a JavaScript expression evaluated once the page is ready; its JSON value is
        ``PageLoad.probe``.
        """
        deadline = time.monotonic() + timeout
        self.call_timeout = max(PAGE_TIMEOUT, timeout)
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            self.call(f"{domain}.enable", session=session)
        if width is not None or height != 900:
            self.call("Emulation.setDeviceMetricsOverride", {
                "width": int(width or 1100), "height": int(height), "deviceScaleFactor": 1,
                "mobile": False}, session=session)
        self._events.clear()
        self.call("Page.navigate", {"url": page.resolve().as_uri()}, session=session)
        state = "pending"
        while time.monotonic() < deadline:
            result = self.call("Runtime.evaluate", {
                "expression": "(document.getElementById('uuvkit-status') || {}).dataset"
                              " ? document.getElementById('uuvkit-status').dataset.state : 'none'",
                "returnByValue": True}, session=session)
            state = result.get("result", {}).get("value", "none")
            if state in ("ready", "error"):
                break
            time.sleep(0.1)
        if state == "ready":
            # the page is ready once plotly's newPlot has resolved, but WebGL draws its scenes
            # on the next animation frames: wait for a few (a loaded machine draws late)
            self.call("Runtime.evaluate", {
                "expression": "new Promise(function (done) { var n = 0; (function tick() {"
                              " if (++n > 5) done(n); else requestAnimationFrame(tick); })(); })",
                "awaitPromise": True, "returnByValue": True}, session=session)
        # the body only: the head holds 5 MB of plotly.js that no test reads
        html = self._value("document.body.outerHTML", session)
        status_text = self._value(
            "(document.getElementById('uuvkit-status') || {}).textContent || '{}'", session)
        views = [self._screenshot(rect, session) for rect in self._value(
            "Array.from(document.querySelectorAll('.uuvkit-view')).map(function (el) {"
            " var r = el.getBoundingClientRect();"
            " return [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height]; })",
            session)]
        load = PageLoad(status_state=state, status=json.loads(status_text), html=html,
                        views=views,
                        probe=None if probe is None else self._value(probe, session))
        for event in self._events:
            if event.get("sessionId") != session:
                continue
            method, params = event.get("method"), event.get("params", {})
            if method == "Runtime.consoleAPICalled":
                text = " ".join(str(a.get("value", a.get("description", "")))
                                for a in params.get("args", []))
                load.console.append((params.get("type", ""), text))
            elif method == "Runtime.exceptionThrown":
                details = params.get("exceptionDetails", {})
                load.exceptions.append(
                    details.get("exception", {}).get("description") or details.get("text", ""))
            elif method == "Log.entryAdded":
                entry = params.get("entry", {})
                load.log.append((entry.get("level", ""), entry.get("text", "")))
            elif method == "Network.requestWillBeSent":
                load.requests.append(params.get("request", {}).get("url", ""))
        self.call("Target.closeTarget", {"targetId": target})
        return load

    def _value(self, expression: str, session: str) -> Any:
        reply = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True},
                          session=session)
        return reply["result"].get("value")

    def _screenshot(self, rect: list[float], session: str) -> Any:
        """What the page shows in ``rect`` (x, y, width, height in CSS px) as (h, w, 3) 0..255."""
        import matplotlib.image

        x, y, width, height = rect
        shot = self.call("Page.captureScreenshot", {
            "format": "png", "captureBeyondViewport": True,
            "clip": {"x": x, "y": y, "width": width, "height": height, "scale": 1}},
            session=session)
        image = matplotlib.image.imread(io.BytesIO(base64.b64decode(shot["data"])), format="png")
        return np.rint(np.asarray(image)[..., :3] * 255).astype(int)

    def close(self) -> None:
        """Ask Chromium to quit; kill it if it does not."""
        try:
            self.call("Browser.close", timeout=5)
        except (TimeoutError, RuntimeError, OSError):
            pass
        try:
            self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_browser_w)
        os.close(self._from_browser_r)


#: A probe (``Browser.load(probe=...)``) that measures every table of a page: its name, its
#: right edge, its container's right edge and whether the container scrolls horizontally,
#: with the viewport's width and the page's scroll width (CSS px).
TABLE_LAYOUT = """JSON.parse(JSON.stringify({
  viewport: document.documentElement.clientWidth,
  page: document.documentElement.scrollWidth,
  tables: Array.prototype.map.call(document.querySelectorAll('main table'), function (t) {
    var box = t.parentElement, r = t.getBoundingClientRect(), c = box.getBoundingClientRect();
    return {name: t.getAttribute('data-table') || t.id, right: r.right, width: r.width,
            box_right: c.right, box_class: box.className,
            overflow_x: getComputedStyle(box).overflowX,
            scroll_width: box.scrollWidth, client_width: box.clientWidth};
  })}))"""


def assert_tables_fit_or_scroll(layout: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Every table of a :data:`TABLE_LAYOUT` probe either ends within its container, or sits
    in a container that scrolls horizontally (``overflow-x: auto``) and holds all of it; every
    container ends within the viewport, and the page itself never scrolls sideways. Returns
    the tables by name."""
    assert layout["page"] <= layout["viewport"], "the page scrolls sideways"
    tables = {t["name"]: t for t in layout["tables"]}
    for name, t in tables.items():
        assert t["box_right"] <= layout["viewport"] + 0.5, f"{name}: container runs off the page"
        if t["right"] > t["box_right"] + 0.5:  # wider than its column: it must scroll
            assert t["overflow_x"] in ("auto", "scroll"), f"{name} is cut off"
            assert t["scroll_width"] >= t["width"] - 0.5, f"{name} cannot be scrolled to its end"
    return tables


class _TableReader(HTMLParser):
    """Collects, per ``<table data-table=NAME>``, its rows as lists of (column, value, text)."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[tuple[str, str, str]]]] = {}
        self._table: str | None = None
        self._cell: dict[str, str | None] | None = None
        self._text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "table" and a.get("data-table") is not None:
            self._table = a["data-table"]
            self.tables[self._table] = []
        elif tag == "tr" and self._table is not None:
            self.tables[self._table].append([])
        elif tag == "td" and self._table is not None:
            self._cell, self._text = a, []

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._text.append(data)

    def handle_endtag(self, tag: str) -> None:
        if tag == "td" and self._cell is not None and self._table is not None:
            self.tables[self._table][-1].append(
                (self._cell.get("data-column") or "", self._cell.get("data-value") or "",
                 "".join(self._text)))
            self._cell = None
        elif tag == "table":
            self._table = None


def html_tables(page: str) -> dict[str, list[list[tuple[str, str, str]]]]:
    """The data tables of a page: name -> rows (header row dropped) of (column, value, text)."""
    reader = _TableReader()
    reader.feed(page)
    return {name: [row for row in rows if row] for name, rows in reader.tables.items()}


@pytest.fixture
def tables_of() -> Any:
    """:func:`html_tables`, as a fixture."""
    return html_tables


@pytest.fixture
def table_layout() -> Any:
    """(:data:`TABLE_LAYOUT`, :func:`assert_tables_fit_or_scroll`), as a fixture."""
    return TABLE_LAYOUT, assert_tables_fit_or_scroll


@pytest.fixture
def find_chromium() -> Any:
    """:func:`chromium_executable`, as a fixture."""
    return chromium_executable


@pytest.fixture(scope="module")
def browser() -> Any:
    """A headless Chromium for the tests of one module."""
    executable = chromium_executable()
    with tempfile.TemporaryDirectory(prefix="uuvkit-chromium-") as profile:
        instance = Browser(executable, Path(profile))
        try:
            yield instance
        finally:
            instance.close()
