"""Admission control (`study_app.serving.capacity`): at most ``max_participants`` play at once,
and while a real-time session falls below 90% of its rate nobody new starts. The one turned
away gets the polite "study is full" page, nothing about them is stored, and the same link
starts them once a place is free; those already playing keep their rate.

Participants are driven in-process: a `StudyApp` with stand-in tabs attached as the server
attaches a browser's (`StudyServer._attach`), clicking through the pages, on a real-time
lander protocol with short episodes."""

from __future__ import annotations

import threading
import time
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from study_app.participation.frames import StepTiming
from study_app.participation.status import StatusRegistry
from study_app.participation.step_timer import FakeClock, StepTimer
from study_app.serving.capacity import Capacity, default_max_participants, step_cost
from study_app.serving.sessions_host import FULL_TITLE
from study_app.web.links import Arrival

RATE = 15.0  # the lander's steps per second
STEPS = 45  # 3 s an episode


class Tab:
    """What `StudyServer` needs of a tab's view; records the pages it was sent."""

    def __init__(self, n: int):
        self.client_id, self.role, self.pid, self.url, self.info = 10_000 + n, "unknown", None, None, {}
        self.pages: list[tuple[str, str]] = []

    def set_page(self, body, *, keys=(), url=None, page_id="", dwell_ms=0, **extra):
        self.pages.append((page_id, body))

    def set_header(self, *a, **k):
        pass

    def push_frame(self, *a, **k):
        pass

    def push_probe(self, *a, **k):
        pass

    def close(self):
        pass


def _protocol(tmp_path, links="typed", extra=None) -> str:
    data = {
        "name": "admission",
        "domain": "lander",
        "seed": 1,
        "links": links,
        "instructions": "Land.",
        "options": {"max_steps": STEPS},
        "blocks": [{"name": "main", "conditions": ["unassisted"], "episodes": 1}],
        **(extra or {}),
    }
    path = tmp_path / "admission.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _wait(cond, timeout=30.0):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.02)


def _drive(app, pid: str, tab: Tab, stop: threading.Event) -> None:
    """Click through every page with a button until the closing page (a tab's clicks)."""
    from study_app.web.keys import BrowserEvent

    p = app.server.participant(pid)
    answered = None
    while not stop.is_set() and p.page_id != "closing":
        rid = p.tab.request
        if p.page_id not in (None, "task", "message", "busy", "saved") and rid and rid != answered:
            p.handle_events(tab, [BrowserEvent("ui", {"r": rid, "a": "submit", "v": [0]}, time.monotonic() + 1)])
            answered = rid
        time.sleep(0.02)


def _join(app, pid: str, n: int, **arrival) -> Tab:
    tab = Tab(n)
    app.server._attach(tab, Arrival(pid=pid, **arrival))
    return tab


def _rate(app, pid: str) -> float:
    """Steps per second of the pid's stored episode, from each step's stored frame_sent."""
    row = app.store.read.participant(app.study.study_id, pid)
    (episode,) = app.store.read.episodes(row["id"])
    sent = np.array([s["frame_sent"] for s in app.store.read.steps(episode["id"])])
    return (len(sent) - 1) / (sent[-1] - sent[0])


def test_past_the_limit_a_participant_is_asked_to_come_back_and_starts_when_a_place_is_free(tmp_path):
    from study_app.serving.app import StudyApp

    app = StudyApp(
        _protocol(tmp_path),
        tmp_path / "s.sqlite",
        port=0,
        max_participants=2,
        participant_options={"min_dwell_s": 0.0, "start_on_key": False},
    )
    stop = threading.Event()
    drivers = []
    try:
        assert app.wait_ready(60)
        tabs = {pid: _join(app, pid, k) for k, pid in enumerate(["A1", "A2"])}
        for pid, tab in tabs.items():
            drivers.append(threading.Thread(target=_drive, args=(app, pid, tab, stop), daemon=True))
            drivers[-1].start()
        _wait(lambda: all(app.server.participant(pid).page_id == "task" for pid in tabs))
        late = _join(app, "A3", 3)
        _wait(lambda: app.server.participant("A3").page_id == "full")
        page = late.pages[-1][1]
        assert FULL_TITLE in page and "please try again in a few minutes" in page.lower() and "Nothing has been recorded" in page
        assert app.store.read.participant(app.study.study_id, "A3") is None  # not recorded as having taken part
        assert app.store.read.participant_events(app.study.study_id, "A3") == []
        assert app.registry.get("A3").state == "turned away"
        text, warn = app.registry.capacity
        assert "Playing now: 2 of at most 2" in text and "FULL" in text and "Turned away so far: 1" in text and warn

        _wait(lambda: all(app.server.participant(pid).page_id == "closing" for pid in tabs))
        for pid in tabs:  # those playing were not touched: every step, at the rate
            assert _rate(app, pid) >= 0.95 * RATE, (pid, _rate(app, pid))
        _wait(lambda: len(app.sessions._live) == 0)

        # the same link again (a reload: the typed session's secret is in the tab's URL): a place is free now
        again = _join(app, "A3", 4, secret=app.server.participant("A3").secret)
        drivers.append(threading.Thread(target=_drive, args=(app, "A3", again, stop), daemon=True))
        drivers[-1].start()
        _wait(lambda: app.server.participant("A3").page_id == "closing")
        assert app.store.read.participant(app.study.study_id, "A3")["status"] == "finished"
        assert "full" not in app.registry.get("A3").note  # the experimenter sees them play, not turned away
    finally:
        stop.set()
        app.close()


def test_a_crowdsourced_participant_turned_away_gets_a_return_link_not_a_redirect(tmp_path):
    from study_app.serving.app import StudyApp

    proto = _protocol(tmp_path, links="prolific", extra={"full_url": "https://app.prolific.com/submissions/complete?cc=FULL"})
    app = StudyApp(proto, tmp_path / "s.sqlite", port=0, max_participants=1, participant_options={"min_dwell_s": 0.0})
    try:
        assert app.wait_ready(60)
        _join(app, "PA", 1, secret="s1", ids={"platform": "prolific", "PROLIFIC_PID": "PA"})
        _wait(lambda: "PA" in app.sessions._live)
        tab = _join(app, "PB", 2, secret="s2", ids={"platform": "prolific", "PROLIFIC_PID": "PB"})
        _wait(lambda: app.server.participant("PB").page_id == "full")
        page = tab.pages[-1][1]
        assert "keep this study open on Prolific" in page and "Return the study to Prolific" in page
        assert 'href="https://app.prolific.com/submissions/complete?cc=FULL"' in page
        assert "ase-redirect" not in page  # the participant chooses: no redirect
        assert app.store.read.participant(app.study.study_id, "PB") is None
    finally:
        app.close()


# -- the health check ----------------------------------------------------------------------
def _stepping(pid: str, clock: FakeClock, period: float, n: int = 30, rate_hz: float = RATE):
    """A participant whose timer has ``n`` steps ``period`` s apart, the last one now."""
    timer = StepTimer(clock)
    now = clock.time()
    for t in range(n):
        timer.timings.append(
            StepTiming(
                t=t, frame=t, frame_sent=now - (n - 1 - t) * period, encode_ms=0, frame_bytes=0, action_at=now - (n - 1 - t) * period
            )
        )
    return SimpleNamespace(pid=pid, timer=timer, controls=SimpleNamespace(realtime=True, rate_hz=rate_hz))


def test_the_achieved_rate_leaves_pauses_out_and_is_none_when_not_stepping():
    clock = FakeClock()
    p = _stepping("x", clock, 1 / 15)
    assert p.timer.achieved_hz(1.0) == pytest.approx(15, rel=1e-6)
    p.timer.timings[-1].action_at += 2.0  # the last step waited 2 s, paused
    p.timer.timings[-1].paused_s = 2.0
    clock.advance(2.0)
    assert p.timer.achieved_hz(3.0) == pytest.approx(15, rel=1e-6)
    clock.advance(10)
    assert p.timer.achieved_hz(3.0) is None  # between episodes: not measured


def test_below_90_percent_of_the_rate_the_door_closes_and_opens_again_after_the_hold():
    clock = FakeClock()
    people = [_stepping("ok", clock, 1 / 15)]
    registry = StatusRegistry()
    cap = Capacity(10, lambda: people, registry, hold_s=10.0, clock=clock.monotonic)
    assert cap.check() == [] and cap.refusal(1) == ""
    people.append(_stepping("slow", clock, 1 / 12.0))  # 12 of 15 steps/s: 0.8 of the rate
    (slow,) = cap.check()
    assert slow.pid == "slow" and slow.achieved_hz == pytest.approx(12.0)
    assert cap.refusal(2) == "the server is overloaded"
    text, warn = registry.capacity
    assert "OVERLOADED: slow steps at 12.0 of 15 per second" in text and warn
    people.pop()
    cap.check()
    clock.advance(5)
    assert cap.refusal(1)  # held shut for hold_s after the last slow measurement
    clock.advance(6)
    assert cap.refusal(1) == "" and not registry.capacity[1]


def test_the_default_follows_the_measured_cost_and_the_cores():
    lander, gridnav = step_cost("lander").cpu_ms, step_cost("gridnav").cpu_ms
    assert default_max_participants("lander", 15, cores=2) == int(2 * 1000 / (lander * 15) * 0.7)
    assert default_max_participants("lander", 15, cores=16) == int(16 * 1000 / (lander * 15) * 0.7)
    assert default_max_participants("gridnav", None, cores=2) == int(2 * 1000 / (gridnav * 4) * 0.7)
    assert default_max_participants("a-new-domain", 60, cores=1) >= 1
    assert "not measured" in step_cost("a-new-domain").measured
