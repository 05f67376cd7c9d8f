"""A tab's session life (`TabController`'s ``on_event``, written by `LifeEvents`): reload,
back/forward, takeover, hidden time, disconnection and return, one row each, with how long."""

from __future__ import annotations

import time
from pathlib import Path

from recording_view import RecordingView

from sessions.store import Store
from sessions.store.codebook import SESSION_EVENTS
from study_app.participation.participant import BrowserParticipant
from study_app.participation.step_timer import FakeClock
from study_app.serving.life_events import LifeEvents
from study_app.web.keys import BrowserEvent

SMALL = Path(__file__).resolve().parent / "data" / "gridnav_small.yaml"


def _tab():
    got: list[tuple[str, str, dict]] = []
    clock = FakeClock()
    p = BrowserParticipant("P1", clock=clock, on_event=lambda pid, kind, data: got.append((pid, kind, data)))
    p.show_message("hello", title="Welcome")
    return p, clock, got


def _ev(kind):
    return BrowserEvent(kind, {}, time.monotonic())


def test_each_misbehaviour_is_one_event_with_its_duration():
    p, clock, got = _tab()
    first = RecordingView("navigate")
    p.attach(first)
    assert got == []  # arriving is not an event
    p.handle_events(first, [_ev("hidden")])
    clock.advance(4.5)
    p.handle_events(first, [_ev("hidden")])  # pagehide after visibilitychange: one interval
    clock.advance(0.5)
    p.handle_events(first, [_ev("visible")])
    p.detach(first, "disconnected")
    clock.advance(1.25)
    reloaded = RecordingView("reload")
    p.attach(reloaded)
    second = RecordingView("navigate")
    p.detach(reloaded, "replaced")  # the server detaches the old tab as the new one attaches
    p.attach(second)
    p.handle_events(reloaded, [_ev("hidden")])  # the replaced tab says nothing any more
    p.handle_events(second, [_ev("hidden")])
    clock.advance(2.0)
    p.detach(second, "disconnected")
    clock.advance(65.0)
    p.attach(RecordingView("same_page"))
    kinds = [(k, d) for _, k, d in got]
    assert [k for k, _ in kinds] == ["hidden", "disconnected", "reload", "takeover", "disconnected", "reconnected"]
    assert kinds[0][1] == {"page": "message", "hidden_s": 5.0}
    assert kinds[2][1]["away_s"] == 1.25 and kinds[3][1]["away_s"] == 0.0
    assert kinds[4][1]["hidden_s"] == 2.0 and kinds[5][1]["away_s"] == 65.0
    assert {pid for pid, _, _ in got} == {"P1"}


def test_back_forward_and_nothing_after_the_session_ended():
    p, clock, got = _tab()
    v = RecordingView()
    p.attach(v)
    p.detach(v, "disconnected")
    p.attach(RecordingView("back_forward"))
    assert [k for _, k, _ in got] == ["disconnected", "back_forward"]
    got.clear()
    with p.tab.cv:
        p.tab.show("closing", lambda: "")
    v = p.tab.view
    p.detach(v, "disconnected")  # a finished participant's redirect or closed tab: not the session's life
    p.attach(RecordingView("reload"))
    assert got == []


def test_life_events_are_written_one_row_each(tmp_path):
    store = Store(tmp_path / "s.sqlite")
    try:
        sid = store.ensure_study("s", "gridnav", 1, "name: s\n")
        life = LifeEvents(store, sid)
        life.record("P1", "hidden", {"page": "task", "hidden_s": 3.0})
        life.record("P1", "reconnected", {"page": "task", "away_s": 65.0})
        life.stop()
        events = store.read.participant_events(sid, "P1")
        assert [(e["kind"], e["data"]) for e in events] == [
            ("hidden", {"page": "task", "hidden_s": 3.0}),
            ("reconnected", {"page": "task", "away_s": 65.0}),
        ]
    finally:
        store.close()


def test_analyze_counts_them_per_participant_in_the_json_and_the_report(tmp_path):
    from sessions.analysis.report import build_report
    from sessions.analysis.report_html import write_report
    from sessions.analysis.study import StudyAnalysis
    from sessions.run.simulate import simulate_study

    db = tmp_path / "dry.sqlite"
    simulate_study(SMALL, 2, db, progress=False)
    store = Store(db)
    try:
        sid = store.read.query("SELECT id FROM studies")[0]["id"]
        for kind, data in [
            ("hidden", {"hidden_s": 3.5}),
            ("hidden", {"hidden_s": 1.5}),
            ("disconnected", {}),
            ("reconnected", {"away_s": 65.0}),
            ("consent", {}),  # not the session's life: not counted
        ]:
            store.add_participant_event(sid, "sim-001", kind, data)
        store.add_participant_event(sid, "someone-else", "reload", {})  # not an analysed participant
    finally:
        store.close()
    report = build_report(StudyAnalysis.open(db))
    counts = report["participant_events"]
    assert set(counts) == {"sim-000", "sim-001"}
    assert counts["sim-000"] == {**dict.fromkeys(SESSION_EVENTS, 0), "hidden_s": 0.0, "away_s": 0.0}
    assert counts["sim-001"]["hidden"] == 2 and counts["sim-001"]["hidden_s"] == 5.0
    assert counts["sim-001"]["disconnected"] == 1 and counts["sim-001"]["reconnected"] == 1 and counts["sim-001"]["away_s"] == 65.0
    figureless = {**report, "measures": {}, "curves": {}, "likert": {}, "paper": []}  # the table alone (figures take seconds)
    html = write_report(figureless, tmp_path / "report").read_text()
    table = html.split('id="participant-events"')[1].split("</table>")[0]
    assert "<td>sim-001</td><td>0</td><td>0</td><td>0</td><td>2</td><td>5</td><td>1</td><td>1</td><td>65</td>" in table
