"""Headless Chromium over the DevTools protocol: just enough to drive the viewer page.

Used by tests/test_viewer_browser.py and bench/viewer.py. Needs a Chromium (Debian:
``apt-get install chromium``; or ``FIVEBAR_CHROMIUM`` naming a Chrome binary) and the
``websocket-client`` package (the ``test`` extra). Chromium runs niced, with a new empty
profile that is removed on :meth:`Browser.close`, no network services, and (as the tests run
as root in CI) without its sandbox.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

from ..errors import FivebarError

__all__ = ["Browser", "BrowserError", "find_chromium", "screenshot", "FLAGS"]


class BrowserError(FivebarError, RuntimeError):
    """Chromium could not be started or driven, or the page reported an error."""


def find_chromium() -> str | None:
    """The Chromium binary to use: $FIVEBAR_CHROMIUM, else chromium / chromium-browser / google-chrome on PATH."""
    env = os.environ.get("FIVEBAR_CHROMIUM")
    if env:
        return env
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--remote-debugging-port=0", "--window-size=1300,820", "--hide-scrollbars"]


class Browser:
    """Just enough of the DevTools protocol: one page target, commands, collected events."""

    def __init__(self, binary: str | None = None):
        binary = binary or find_chromium()
        if binary is None:
            raise BrowserError("no Chromium found: apt-get install chromium, or set FIVEBAR_CHROMIUM")
        self.profile = tempfile.mkdtemp(prefix="fivebar-chromium-")
        self.proc = subprocess.Popen(["nice", "-n", "10", binary, *FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = Path(self.profile) / "DevToolsActivePort"
        deadline = time.monotonic() + 60
        while not port_file.exists() or not port_file.read_text().strip():
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise BrowserError(f"Chromium did not start (exit {self.proc.poll()})")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10).read())
        page = next(t for t in targets if t.get("type") == "page")
        try:
            import websocket  # websocket-client: the test extra
        except ImportError:
            self.close()
            raise BrowserError("driving Chromium needs the websocket-client package (pip install websocket-client)") from None
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=60, suppress_origin=True)
        self.next_id = 0
        self.events: list[dict] = []
        for domain in ("Runtime", "Log", "Page"):
            self.send(f"{domain}.enable")
        self.send("Emulation.setDeviceMetricsOverride", width=1300, height=820, deviceScaleFactor=1, mobile=False)

    def send(self, method: str, **params):
        self.next_id += 1
        my = self.next_id
        self.ws.send(json.dumps({"id": my, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self.events.append(msg)

    def evaluate(self, expression: str):
        res = self.send("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in res:
            raise BrowserError(f"page exception: {res['exceptionDetails']}")
        return res["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 30.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.evaluate(expression)
            if value:
                return value
            time.sleep(0.05)
        raise BrowserError(f"timed out waiting for {expression}")

    def errors(self) -> list[str]:
        found = []
        for e in self.events:
            m, p = e["method"], e.get("params", {})
            if m == "Runtime.exceptionThrown":
                found.append(json.dumps(p.get("exceptionDetails", {}))[:500])
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                found.append(json.dumps(p.get("args", []))[:500])
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                found.append(p["entry"].get("text", "")[:500])
        return found

    def start_trace(self) -> None:
        """Start recording the renderer's tasks (Chromium's tracing, the DevTools timeline category)."""
        self.send("Tracing.start", categories="devtools.timeline,disabled-by-default-devtools.timeline",
                  transferMode="ReportEvents")

    def stop_trace(self) -> dict[str, list[float]]:
        """The page's main-thread tasks since :meth:`start_trace` -- script, style, layout, paint, the
        commit to the compositor: all the main thread did, task by task. ``wall``: their durations
        (ms, what a user waits, time the thread was not running included); ``cpu``: the thread's
        CPU time in each (ms, the work itself)."""
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": "Tracing.end", "params": {}}))
        trace: list[dict] = []
        while True:
            msg = json.loads(self.ws.recv())
            method = msg.get("method")
            if method == "Tracing.dataCollected":
                trace += msg["params"]["value"]
            elif method == "Tracing.tracingComplete":
                break
            elif method:
                self.events.append(msg)
        main = {(e.get("pid"), e.get("tid")) for e in trace
                if e.get("name") == "thread_name" and e.get("args", {}).get("name") == "CrRendererMain"}
        tasks = [e for e in trace if (e.get("pid"), e.get("tid")) in main and e.get("ph") == "X"
                 and e.get("name") == "RunTask" and "dur" in e]
        return {"wall": [e["dur"] / 1000.0 for e in tasks], "cpu": [e["tdur"] / 1000.0 for e in tasks if "tdur" in e]}

    def mouse(self, kind: str, x: float, y: float, buttons: int = 1):
        self.send("Input.dispatchMouseEvent", type=kind, x=float(x), y=float(y), button="left",
                  buttons=buttons, clickCount=1 if kind != "mouseMoved" else 0)

    def open(self, path, timeout: float = 60.0) -> None:
        """Load a page from disk and wait until the viewer has drawn its first frame."""
        self.send("Page.navigate", url=Path(path).resolve().as_uri())
        try:
            # Drawn, and settled: the current mode's finest map and every layer on the screen.
            self.wait_for("window.fivebarViewer && window.fivebarViewer.ready && window.fivebarViewer.stats.count > 0 "
                          "&& window.fivebarViewer.settled()", timeout)
        except BrowserError as exc:
            errors = self.errors()
            raise BrowserError(f"{exc}; the page reported: {errors[0] if errors else 'no error'}") from None

    def frames(self, n: int = 2) -> None:
        """Wait for ``n`` animation frames of the page."""
        self.evaluate("new Promise(r => { var k = %d; (function f() { if (--k < 0) { r(); } else "
                      "{ requestAnimationFrame(f); } })(); })" % n)

    def close(self):
        try:
            if getattr(self, "ws", None) is not None:
                self.ws.close()
        finally:
            if self.proc.poll() is None:
                self.proc.terminate()
                try:
                    self.proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
            shutil.rmtree(self.profile, ignore_errors=True)




def screenshot(page, png, run: str | None = None, at: float = 0.6, zoom_steps: int = 0) -> Path:
    """A PNG of a viewer page as headless Chromium draws it (1300 x 820 CSS px).

    ``run``: select the first run whose name contains this text and show it at the fraction
    ``at`` of its duration; ``zoom_steps`` wheel steps in about that run's middle point.
    """
    import base64
    b = Browser()
    try:
        b.open(page)
        V = "window.fivebarViewer"
        if run is not None:
            names = b.evaluate(f"{V}.runs.map(r => r.name)")
            match = [i for i, n in enumerate(names) if run in n]
            if not match:
                raise BrowserError(f"--screenshot-run: no run named like {run!r}; runs: {', '.join(names)}")
            k = match[0]
            b.evaluate(f"{V}.selectRun({k}); {V}.seek({V}.runs[{k}].duration * {float(at)!r})")
            b.frames(2)
            if zoom_steps:
                xy = b.evaluate(f"(function(){{var r = {V}.runs[{k}], i = Math.floor(r.n / 2), "
                                f"p = r.target || r.path; return {V}.worldToClient(p[2 * i], p[2 * i + 1]);}})()")
                for _ in range(int(zoom_steps)):
                    b.send("Input.dispatchMouseEvent", type="mouseWheel", x=float(xy[0]), y=float(xy[1]),
                           deltaX=0.0, deltaY=-100.0)
                    b.frames(1)
        time.sleep(0.3)  # the static layers are redrawn once the view is still, one a frame
        b.wait_for(f"{V}.settled()")
        b.frames(2)
        errors = b.errors()
        if errors:
            raise BrowserError(f"the page reported errors: {errors[0]}")
        shot = base64.b64decode(b.send("Page.captureScreenshot", format="png")["data"])
        try:  # 256 colours: a third of the size, for docs
            import io

            from PIL import Image
            img = Image.open(io.BytesIO(shot)).convert("RGB").quantize(256, method=Image.Quantize.FASTOCTREE)
            buf = io.BytesIO()
            img.save(buf, format="PNG", optimize=True)
            shot = buf.getvalue()
        except ImportError:
            pass
        Path(png).write_bytes(shot)
        return Path(png)
    finally:
        b.close()
