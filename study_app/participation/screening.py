"""Checks before the study, on a participant's tab: the device and the connection."""

from __future__ import annotations

import time

from study_app.participation.frames import probe_frame
from study_app.participation.tab import TabController
from study_app.web import pages


def _size(tab: TabController) -> dict:
    return {"width": tab.client.get("w"), "height": tab.client.get("h")}


def _too_small(tab: TabController, min_w: int, min_h: int) -> bool:
    w, h = tab.client.get("w"), tab.client.get("h")
    return isinstance(w, int) and isinstance(h, int) and (w < min_w or h < min_h)


def check_device(tab: TabController, *, keyboard: bool = True, min_width: int = 0, min_height: int = 0) -> dict:
    """Refuses a touch-only device when a keyboard is needed (``{"ok": False, "problem":
    ...}``), waits for a large enough window, and asks for one key press (a physical
    keyboard). The figures are returned for the store."""
    with tab.cv:
        tab.require_view("check_device")
        info = {"touch": bool(tab.client.get("touch")), "keyboard": None}
        if keyboard and tab.client.get("touch"):
            return {
                **info,
                **_size(tab),
                "ok": False,
                "problem": "This study needs a computer with a physical keyboard; it cannot be done on a "
                "phone or tablet. Please open your link on a computer.",
            }
        if _too_small(tab, min_width, min_height):
            tab.show(
                "screening_window",
                lambda: pages.message_body(
                    "Please make the window larger",
                    f"This study needs a browser window of at least {min_width} x {min_height} pixels; yours is "
                    f"{tab.client.get('w')} x {tab.client.get('h')}. Please enlarge the window (or leave full-screen "
                    "zoom); the study continues by itself.",
                ),
            )
            while _too_small(tab, min_width, min_height):
                tab.require_view("check_device")
                tab.wait()
        if keyboard:
            tab.probe_keys.clear()
            tab.show(
                "screening_key",
                lambda: pages.message_body("Keyboard check", "This study is played with the keyboard. Please press the space bar now."),
                keys=("space",),
            )
            while not any(k.key == "space" for k in tab.probe_keys):
                tab.require_view("check_device")
                tab.wait()
            info["keyboard"] = True
        return {**info, **_size(tab), "ok": True, "problem": ""}


def check_connection(tab: TabController, *, seconds: float = 3.0, rate_hz: float = 30.0, size: tuple[int, int] = (360, 480)) -> dict:
    """Measure the link for ``seconds``: frames of ``size`` (H, W) sent at ``rate_hz``; each
    frame the browser shows is answered through the channel. Returns the median and
    90th-percentile round trip (frame sent -> its answer received, including the channel's
    50 ms send window: what a key press meets) and the frames shown per second. Real time
    on purpose: this measures the network."""
    with tab.cv:
        tab.require_view("check_connection")
        tab.probe_sent, tab.probe_got = {}, {}
        tab.show("screening_connection", pages.probe_body)
    n = max(1, int(round(seconds * rate_hz)))
    t0 = time.monotonic()
    for i in range(n):
        url = probe_frame(i, size)
        with tab.cv:
            tab.require_view("check_connection")
            tab.probe_sent[i] = time.monotonic()
            if tab.view is not None:
                tab.view.push_probe(url, i)
        wait = t0 + (i + 1) / rate_hz - time.monotonic()
        if wait > 0:
            time.sleep(wait)
    with tab.cv:  # answers still on their way: one more second
        end = time.monotonic() + 1.0
        while len(tab.probe_got) < n and time.monotonic() < end:
            tab.cv.wait(0.05)
        rtts = sorted((tab.probe_got[i] - tab.probe_sent[i]) * 1000.0 for i in tab.probe_got)
    shown = len(rtts)
    return {
        "frames_sent": n,
        "frames_shown": shown,
        "seconds": round(seconds, 3),
        "rate_hz": rate_hz,
        "fps": round(shown / seconds, 2),
        "rtt_ms": round(rtts[len(rtts) // 2], 1) if rtts else None,
        "rtt_p90_ms": round(rtts[min(len(rtts) - 1, int(0.9 * len(rtts)))], 1) if rtts else None,
    }
