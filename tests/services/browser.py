"""Headless Chromium driven over the DevTools protocol, for the status page's tests.

Chromium (Debian's ``/usr/bin/chromium``) is started with
``--remote-debugging-pipe``: protocol messages are JSON objects, each ended by
a NUL byte, written to its file descriptor 3 and read from its descriptor 4.
A :class:`Page` evaluates script, clicks at CSS pixel positions like a mouse,
takes screenshots and records every request the page makes and every
uncaught script error.
"""

import base64
import fcntl
import io
import json
import os
import select
import shutil
import subprocess
import tempfile
import time

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
#: Headless, and without the browser's own user interface pages (the omnibox
#: popup and the other "top chrome" WebUI, which headless Chromium otherwise
#: loads in renderers of their own while the page under test loads).
ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
    "--hide-scrollbars", "--no-first-run", "--remote-debugging-pipe",
    "--disable-features=WebUIOmniboxPopup,WebUIOmniboxFullPopup,WebUIOmniboxAimPopup,"
    "PreloadTopChromeWebUI",
]


class BrowserError(RuntimeError):
    pass


def _above_four(fd: int) -> int:
    high = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
    os.close(fd)
    return high


class Browser:
    """One headless Chromium process, its own profile, closed with :meth:`close`.

    Parameters
    ----------
    size : (int, int)
        Window size in CSS pixels.
    downloads : str, optional
        Directory for downloads (each saved under its download id).
    """

    def __init__(self, size=(1280, 1400), downloads=None):
        self.profile = tempfile.mkdtemp(prefix="rotoropt-chromium-")
        to_chrome, self._out = os.pipe()
        self._in, from_chrome = os.pipe()
        # above 9, so that the redirections to 3 and 4 cannot overwrite them (bash: any fd)
        to_chrome, from_chrome = (_above_four(fd) for fd in (to_chrome, from_chrome))
        args = [*ARGS, f"--window-size={size[0]},{size[1]}", f"--user-data-dir={self.profile}",
                "about:blank"]
        self.proc = subprocess.Popen(
            ["/bin/bash", "-c", f'exec "$0" "$@" 3<&{to_chrome} 4>&{from_chrome}', CHROMIUM, *args],
            pass_fds=(to_chrome, from_chrome),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(to_chrome)
        os.close(from_chrome)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []
        if downloads is not None:
            self.send("Browser.setDownloadBehavior", behavior="allowAndName",
                      downloadPath=str(downloads), eventsEnabled=True)

    def send(self, method: str, session: str | None = None, timeout: float = 60.0, **params):
        """Send one command and return its result (events that arrive meanwhile are kept)."""
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if session is not None:
            message["sessionId"] = session
        os.write(self._out, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._receive(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def _receive(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._in], [], [], left)[0]:
                raise BrowserError("chromium did not answer in time")
            chunk = os.read(self._in, 1 << 20)
            if not chunk:
                raise BrowserError("chromium closed the pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def pump(self, seconds: float) -> None:
        """Collect the events that arrive within ``seconds``."""
        deadline = time.monotonic() + seconds
        while True:
            try:
                self.events.append(self._receive(deadline))
            except BrowserError as err:
                if "in time" in str(err):
                    return
                raise

    def open(self, url: str) -> "Page":
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        session = self.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        page = Page(self, session)
        for domain in ("Page", "Runtime", "Network"):
            page.send(f"{domain}.enable")
        page.navigate(url)
        return page

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=10)
        except (BrowserError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=10)
        os.close(self._out)
        os.close(self._in)
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Page:
    """One tab of a :class:`Browser`."""

    def __init__(self, browser: Browser, session: str):
        self.browser, self.session = browser, session

    def send(self, method: str, **params):
        return self.browser.send(method, session=self.session, **params)

    def navigate(self, url: str, timeout: float = 30.0) -> None:
        """Load ``url`` and wait for its load event."""
        seen = len(self.browser.events)
        self.send("Page.navigate", url=url)
        deadline = time.monotonic() + timeout
        while not self._events("Page.loadEventFired", seen):
            self.browser.events.append(self.browser._receive(deadline))

    def evaluate(self, expression: str):
        """The value of a script expression (awaited when it is a promise)."""
        reply = self.send("Runtime.evaluate", expression=expression, awaitPromise=True,
                          returnByValue=True)
        if "exceptionDetails" in reply:
            raise BrowserError(f"{expression}: {reply['exceptionDetails']}")
        return reply["result"].get("value")

    def wait(self, expression: str, timeout: float = 30.0, what: str = ""):
        """Poll a script expression until it is truthy; its value."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.evaluate(expression)
            if value:
                return value
            time.sleep(0.05)
        raise BrowserError(f"timed out after {timeout} s waiting for {what or expression}")

    def rect(self, selector: str) -> dict:
        """The bounding box of the first element matching ``selector`` (CSS pixels, page)."""
        return self.evaluate(
            f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
            ".getBoundingClientRect(); return {x: r.x + scrollX, y: r.y + scrollY, "
            "width: r.width, height: r.height}; })()"
        )

    def click(self, x: float, y: float, shift: bool = False) -> None:
        """A left click at the viewport position (x, y), with shift held when asked."""
        modifiers = 8 if shift else 0
        for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left",
                      clickCount=1, modifiers=modifiers)

    def click_element(self, selector: str) -> None:
        """Scroll the element into view and click its centre."""
        self.evaluate(f"document.querySelector({json.dumps(selector)})"
                      ".scrollIntoView({block: 'center'})")
        box = self.evaluate(
            f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
            ".getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })()"
        )
        self.click(*box)

    def screenshot(self):
        """The whole page as an RGB array (0-255), one row per CSS pixel."""
        import matplotlib.image

        size = self.send("Page.getLayoutMetrics")["cssContentSize"]
        clip = {"x": 0, "y": 0, "width": size["width"], "height": size["height"], "scale": 1}
        data = self.send("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                         clip=clip)
        rgb = matplotlib.image.imread(io.BytesIO(base64.b64decode(data["data"])), format="png")
        return (rgb[..., :3] * 255).round()

    def requests(self) -> list[str]:
        """The URL of every request the page made so far."""
        return [p["request"]["url"] for p in self._events("Network.requestWillBeSent")]

    def errors(self) -> list[dict]:
        """Uncaught script errors so far."""
        return self._events("Runtime.exceptionThrown")

    def _events(self, method: str, start: int = 0) -> list[dict]:
        return [e["params"] for e in self.browser.events[start:]
                if e.get("method") == method and e.get("sessionId") == self.session]


def pixels(rgb, box: dict, color: tuple[int, int, int], tolerance: int = 30) -> int:
    """How many pixels of the screenshot ``rgb`` inside ``box`` are near ``color``."""
    x0, y0 = int(box["x"]), int(box["y"])
    part = rgb[y0:y0 + int(box["height"]), x0:x0 + int(box["width"])]
    return int((abs(part - color) < tolerance).all(axis=-1).sum())
