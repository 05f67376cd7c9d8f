"""Form answers are type-checked strictly: a crafted submission (a bool, a float, an index
out of range, another length, a string) is refused whole; the page is shown again and
nothing is taken, so nothing reaches the store."""

from __future__ import annotations

import threading
import time

import pytest
from recording_view import RecordingView

from study_app.participation.forms import submitted
from study_app.participation.participant import BrowserParticipant
from study_app.web.keys import BrowserEvent

CRAFTED = [
    [True, 1],  # isinstance(True, int): once stored as option 1
    [False, 0],
    [1.0, 1],
    [1, 5],  # out of range (5 options: 0..4)
    [-1, 0],
    [1],  # too short
    [1, 1, 1],  # too long
    "x" * 100_000,  # an oversized string
    ["1", 1],
    {"0": 1},
    None,
    [[1], 1],
]


@pytest.mark.parametrize("raw", CRAFTED, ids=[repr(c)[:20] for c in CRAFTED])
def test_a_crafted_submission_is_refused_whole(raw):
    assert submitted(raw, 2, 5) is None


def test_what_the_page_sends_is_taken():
    assert submitted([0, 4], 2, 5) == [0, 4]
    assert submitted([None, 3], 2, 5) == [None, 3]  # an unanswered item: asked again, the answer kept


def _until(cond, timeout=5.0):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout
        time.sleep(0.005)


def test_the_questionnaire_is_shown_again_after_each_crafted_answer_and_returns_only_a_real_one():
    p = BrowserParticipant("u", confirm_questionnaire=False)
    v = RecordingView()
    p.attach(v)
    out = []
    th = threading.Thread(target=lambda: out.append(p.answer_questionnaire("Q", ["one", "two"], scale=5)), daemon=True)
    th.start()
    _until(lambda: v.pages and v.pages[-1] == "answer_questionnaire")

    def submit(raw):
        n = len(v.pages)
        p.handle_events(v, [BrowserEvent("ui", {"r": p.tab.request, "a": "submit", "v": raw}, time.monotonic() + 1)])
        _until(lambda: len(v.pages) > n)

    for raw in CRAFTED:
        submit(raw)
        assert v.pages[-1] == "answer_questionnaire" and th.is_alive() and out == [], raw
    submit([0, 4])
    th.join(5)
    assert out == [[1, 5]] and v.pages[-1] == "saved"


@pytest.mark.parametrize("typed", [123, True, ["P01"], {"v": "P01"}, "P01", "P" * 5000])
def test_a_typed_participant_id_sent_through_the_channel_attaches_nobody(typed):
    """A typed id is taken only from the gate's id form (an HTTP GET, `study_app.web.gate`,
    tested in tests/test_gate.py); a crafted ``ui`` event naming one, of any type, attaches nobody."""
    from study_app.serving.server import StudyServer

    server = StudyServer("127.0.0.1", 0, links="typed")
    try:
        view = RecordingView()
        view.role, view.pid = "unknown", None
        pages_shown = []
        view.set_page = lambda body, **kw: pages_shown.append((kw.get("page_id"), body))
        server._ui(view, BrowserEvent("ui", {"r": "pid", "a": "pid", "v": typed}, time.monotonic()))
        assert view.role == "unknown" and view.pid is None and server.participants() == [] and pages_shown == []
    finally:
        server.stop()
