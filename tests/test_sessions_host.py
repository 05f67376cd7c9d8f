"""`SessionsHost`: one session per pid, and a tab that comes back while its old session is
still ending (its episode already kept as aborted, past the grace) gets the next session
instead of the old session's last page. No browser: the session body is stubbed."""

from __future__ import annotations

import threading
from types import SimpleNamespace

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
