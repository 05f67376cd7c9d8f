"""Screening before the instructions, in a real browser: the connection (round trip and
frames delivered, stored per participant) passes on this machine's link and refuses one
throttled with Chrome DevTools' network emulation; the device checks (a key press, the
window size, touch-only devices)."""

from __future__ import annotations

import queue
import socket
import threading
import time

from browser_helpers import wait_page

PROTOCOL = """
name: screened
domain: gridnav
instructions: Reach the green goal pose.
links: typed
screening: {{max_rtt_ms: 250, min_fps: 10, seconds: 2, rate_hz: 20, on_fail: {on_fail}, min_width: 800, min_height: 600}}
blocks:
  - name: main
    conditions: [unassisted]
    episodes: 1
"""


def _app(make_app, tmp_path, on_fail="refuse"):
    path = tmp_path / "screened.yaml"
    path.write_text(PROTOCOL.format(on_fail=on_fail))
    return make_app(protocol=path)


def _screening(app, pid):
    events = app.store.read.participant_events(app.study.study_id, pid)
    return [e for e in events if e["kind"].startswith("screening")]


def test_screening_passes_here_and_stores_the_figures(make_app, open_url, tmp_path):
    app = _app(make_app, tmp_path)
    page = open_url(app.server.url + "?pid=S1")
    wait_page(page, "screening_key")
    assert "press the space bar" in page.inner_text("body").lower()
    page.keyboard.press("Space")
    wait_page(page, "screening_connection")
    wait_page(page, "instructions", timeout=20000)
    (ev,) = _screening(app, "S1")
    d = ev["data"]
    print(
        f"\nscreening on loopback: rtt median {d['rtt_ms']} ms, p90 {d['rtt_p90_ms']} ms, "
        f"{d['fps']} frames/s of {d['rate_hz']} sent ({d['frames_shown']}/{d['frames_sent']})"
    )
    assert ev["kind"] == "screening" and d["passed"] and d["keyboard"] is True and not d["touch"]
    # measured, not judged: how fast loopback is on a loaded machine is no test's business
    assert d["frames_sent"] == 40 and 0 < d["frames_shown"] <= 40 and d["rtt_ms"] > 0 and d["rtt_p90_ms"] >= d["rtt_ms"]
    assert d["width"] == 1000 and d["height"] == 760
    assert app.store.read.participants(app.study.study_id) == []  # screening is no episode: no slot taken


def _throttle(page, latency_ms: float, kbps: float):
    """Chrome DevTools network throttling (reaches the page's HTTP requests; Chromium 156
    does not apply it to WebSocket frames: measured, the round trip stayed ~70 ms)."""
    cdp = page.context.new_cdp_session(page)
    cdp.send("Network.enable")
    cdp.send(
        "Network.emulateNetworkConditions",
        {"offline": False, "latency": latency_ms, "downloadThroughput": kbps * 1000 / 8, "uploadThroughput": kbps * 1000 / 8},
    )
    return cdp


class SlowLink:
    """A TCP proxy in front of the study that delays every byte by ``delay_s`` each way: a
    throttled connection the WebSocket cannot escape (DevTools throttling does not reach it)."""

    def __init__(self, port: int, delay_s: float):
        self.target, self.delay = port, delay_s
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(32)
        self.port = self.sock.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}/"
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                client, _ = self.sock.accept()
            except OSError:
                return
            upstream = socket.create_connection(("127.0.0.1", self.target))
            for a, b in ((client, upstream), (upstream, client)):
                q: queue.Queue = queue.Queue()
                threading.Thread(target=self._read, args=(a, q), daemon=True).start()
                threading.Thread(target=self._send, args=(b, q), daemon=True).start()

    def _read(self, src, q):
        while True:
            try:
                data = src.recv(65536)
            except OSError:
                data = b""
            q.put((time.monotonic() + self.delay, data))
            if not data:
                return

    def _send(self, dst, q):
        while True:
            due, data = q.get()
            time.sleep(max(0.0, due - time.monotonic()))
            try:
                if not data:
                    dst.shutdown(socket.SHUT_WR)
                    return
                dst.sendall(data)
            except OSError:
                return

    def close(self):
        self.sock.close()


def test_screening_refuses_a_throttled_connection(make_app, open_url, tmp_path, artifacts):
    app = _app(make_app, tmp_path)
    link = SlowLink(app.server.port, delay_s=0.2)  # 200 ms each way
    try:
        page = open_url(link.url + "?pid=S2")
        _throttle(page, latency_ms=400, kbps=2000)  # and DevTools throttling for what it reaches
        wait_page(page, "screening_key", timeout=30000)
        page.keyboard.press("Space")
        wait_page(page, "screening_refused", timeout=40000)
        page.screenshot(path=str(artifacts / "screening_refused.png"))
        assert "needs at most 250 ms" in page.inner_text("body")
        (ev,) = _screening(app, "S2")
        d = ev["data"]
        print(f"\nscreening through a 200 ms-each-way link: rtt median {d['rtt_ms']} ms, p90 {d['rtt_p90_ms']} ms, {d['fps']} frames/s")
        assert ev["kind"] == "screening_refused" and not d["passed"] and (d["rtt_ms"] is None or d["rtt_ms"] > 250)
        assert app.store.read.participants(app.study.study_id) == []
    finally:
        link.close()


def test_screening_warns_and_lets_the_participant_go_on(make_app, open_url, tmp_path):
    app = _app(make_app, tmp_path, on_fail="warn")
    link = SlowLink(app.server.port, delay_s=0.2)
    try:
        page = open_url(link.url + "?pid=S3")
        wait_page(page, "screening_key", timeout=30000)
        page.keyboard.press("Space")
        wait_page(page, "screening_warning", timeout=40000)
        assert "Your connection is slow" in page.inner_text("body")
        page.click("#ase-continue")
        wait_page(page, "instructions", timeout=20000)
        (ev,) = _screening(app, "S3")
        assert ev["kind"] == "screening" and not ev["data"]["passed"] and ev["data"]["on_fail"] == "warn"
    finally:
        link.close()


def test_a_small_window_waits_until_it_is_large_enough(make_app, open_url, tmp_path):
    app = _app(make_app, tmp_path)
    page = open_url(app.server.url + "?pid=S4", width=640, height=480)
    wait_page(page, "screening_window")
    assert "at least 800 x 600" in page.inner_text("body") and "640 x 480" in page.inner_text("body")
    page.set_viewport_size({"width": 1024, "height": 700})
    wait_page(page, "screening_key")


TOUCH_ONLY = """
Object.defineProperty(navigator, 'maxTouchPoints', {get: () => 5});
const realMatch = window.matchMedia.bind(window);
window.matchMedia = (q) => q.includes('any-pointer: fine')
    ? {matches: false, media: q, onchange: null, addListener() {}, removeListener() {},
       addEventListener() {}, removeEventListener() {}, dispatchEvent() { return false; }}
    : realMatch(q);
"""


def test_a_touch_only_device_is_told_clearly(make_app, browser, tmp_path):
    app = _app(make_app, tmp_path)
    ctx = browser.new_context(viewport={"width": 1000, "height": 760}, has_touch=True)
    try:
        ctx.add_init_script(TOUCH_ONLY)
        page = ctx.new_page()
        page.goto(app.server.url + "?pid=S5")
        wait_page(page, "screening_refused", timeout=20000)
        assert "physical keyboard" in page.inner_text("body")
        (ev,) = _screening(app, "S5")
        assert ev["kind"] == "screening_refused" and ev["data"]["touch"] is True
    finally:
        ctx.close()
