"""`SessionsHost`: one session per pid, and a tab that comes back while its old session is
still ending (its episode already kept as aborted, past the grace) gets the next session
instead of the old session's last page. No browser: the session body is stubbed."""

from __future__ import annotations

import threading
from types import SimpleNamespace

from recording_view import RecordingView

from study_app.participation.status import StatusRegistry
from study_app.serving.lifetime import Lifetime
from study_app.serving.sessions_host import SessionsHost


def _host(monkeypatch, ends: list[bool]):
    """A host whose sessions each block until released, then end as ``ends`` says
    (True: the tab went away past the grace)."""
    registry = StatusRegistry()
    study = SimpleNamespace(store=None, protocol=None, study_id=1)
    host = SessionsHost(study, registry, Lifetime(registry), preparation=None, desk=None, participant=lambda pid: None)
    runs, release = [], [threading.Event() for _ in ends]

    def run(self, participant, control) -> bool:
        k = len(runs)
        runs.append(participant.pid)
        release[k].wait(10)
        return ends[k]

    monkeypatch.setattr(SessionsHost, "_run", run)
    return host, runs, release


def _wait(cond, timeout=5.0):
    done = threading.Event()
    for _ in range(int(timeout / 0.01)):
        if cond():
            return True
        done.wait(0.01)
    return cond()


def test_a_tab_back_while_its_session_ends_after_a_disconnect_gets_the_next_session(monkeypatch):
    host, runs, release = _host(monkeypatch, [True, False])
    p = SimpleNamespace(pid="D4", connected=True)
    host.on_participant(p, False)
    assert _wait(lambda: runs == ["D4"])
    p.connected = False  # the tab closes; past the grace the session ends, slowly
    p.connected = True  # a new tab attaches before that session is over
    host.on_participant(p, True)  # "is back": the ending session is still live
    assert runs == ["D4"]
    release[0].set()
    assert _wait(lambda: runs == ["D4", "D4"])  # the ending session started the next one
    release[1].set()
    assert _wait(lambda: host.local_pids() == {"D4"} and "D4" not in host._live)


def test_no_second_session_after_one_that_ended_by_itself_or_without_a_tab(monkeypatch):
    host, runs, release = _host(monkeypatch, [False, True])
    p = SimpleNamespace(pid="F1", connected=True)
    host.on_participant(p, False)
    assert _wait(lambda: runs == ["F1"])
    release[0].set()  # finished with the tab open: the closing page stays
    assert _wait(lambda: "F1" not in host._live)
    q = SimpleNamespace(pid="G2", connected=True)
    host.on_participant(q, False)
    assert _wait(lambda: runs == ["F1", "G2"])
    q.connected = False  # gone for good: nobody to start a session for
    release[1].set()
    assert _wait(lambda: "G2" not in host._live)
    assert runs == ["F1", "G2"]


def test_a_session_the_store_holds_up_is_shown_the_pause_and_gets_its_page_back():
    """`SessionsHost.on_store`: a session whose store call waits past `HELD_S` gets a pause
    banner over a real-time task (which then waits for the space bar) or the paused page in
    place of a waiting page; once it no longer waits, the banner goes and the page is back."""
    import time

    import numpy as np

    from domains.base import Controls
    from sessions.store.outage import Availability
    from study_app.participation.participant import BrowserParticipant
    from study_app.serving.sessions_host import PAUSED_BANNER
    from study_app.web.keys import KeyEvent

    registry = StatusRegistry()
    avail = Availability("the-db")
    study = SimpleNamespace(store=SimpleNamespace(availability=avail), protocol=None, study_id=1)
    people: dict = {}
    host = SessionsHost(study, registry, Lifetime(registry), preparation=None, desk=None, participant=people.get)
    controls = Controls(keys={"a": 0}, legend={"A": "left"}, realtime=True, rate_hz=20, idle_action=-1)
    rt = BrowserParticipant("RT", controls=controls, screen=lambda s: np.zeros((4, 4, 3), np.uint8))
    rt_view = RecordingView()
    rt.attach(rt_view)
    rt.reset(task=None)
    started = threading.Thread(target=rt.act, args=(0,), daemon=True)
    started.start()
    assert _wait(lambda: rt.page_id == "task")
    rt.handle_events(rt_view, [KeyEvent("space", True, rt.tab.fid, 0.0, time.monotonic())])
    started.join(5)
    rt.handle_events(rt_view, [KeyEvent("a", True, rt.tab.fid, 0.0, time.monotonic())])  # a key held when the store goes
    waiter = BrowserParticipant("W", registry=registry)
    waiter.attach(RecordingView())
    waiter.show_busy("The next part is being prepared for you.")
    people.update(RT=rt, W=waiter)
    host._live.update(RT=SimpleNamespace(ident=101), W=SimpleNamespace(ident=102))

    avail._waiting.update({101: time.time() - 0.2, 102: time.time() - 0.2})
    host.on_store()  # not yet a moment: nothing shown
    assert rt.tab.banner is None and waiter.page_id == "busy"
    avail._waiting.update({101: time.time() - 2, 102: time.time() - 2})
    host.on_store()
    assert rt.tab.banner == PAUSED_BANNER and rt.tab.held_keys == () and waiter.page_id == "paused"
    assert "waiting for the database" in registry.get("W").note
    host.on_store()  # again: the same, nothing remembered twice
    assert waiter.page_id == "paused"

    avail._waiting.clear()
    host.on_store()
    assert rt.tab.banner is None and waiter.page_id == "busy" and registry.get("W").note == ""
    after = threading.Thread(target=rt.act, args=(0,), daemon=True)
    after.start()
    assert _wait(lambda: rt.tab.banner == "Press the space bar to continue")  # not on at once after the pause
    rt.handle_events(rt_view, [KeyEvent("space", True, rt.tab.fid, 0.0, time.monotonic())])
    after.join(5)
    assert not after.is_alive()
