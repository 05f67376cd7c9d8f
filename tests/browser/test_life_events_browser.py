"""A participant who misbehaves in a real browser (reloads, a second tab with the same link,
a hidden page, a dropped connection, back/forward) leaves one ``participant_events`` row
per misbehaviour, with the pid, in the store, the export and ``analyze``'s counts."""

from __future__ import annotations

import asyncio
import csv
import json
import time

from browser_helpers import current_page, play_step

from sessions.analysis.report import build_report
from sessions.analysis.study import StudyAnalysis
from sessions.store import Reader
from sessions.store.export import export_store

PROTOCOL = """
name: life
domain: gridnav
instructions: Reach the green goal pose.
links: typed
blocks:
  - name: main
    conditions: [unassisted]
    episodes: 1
"""

HIDE = "Object.defineProperty(document,'hidden',{configurable:true,get:()=>%s});document.dispatchEvent(new Event('visibilitychange'))"


def _kinds(app, pid):
    app.life.flush()
    return [e["kind"] for e in app.store.read.participant_events(app.study.study_id, pid)]


def _until(cond, timeout=20.0):
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def _ready(page, on="task"):
    page.wait_for_function("window.__ase && window.__ase.el !== null", timeout=20000)
    _until(lambda: current_page(page) == on)


def _drop(app, pid):
    """Close the participant's websocket from the server side (a lost connection, no reload)."""
    server = app.server
    view = next(v for v in list(server._views.values()) if v.role == "participant" and v.pid == pid)
    loop = server._server._websock_server._background_event_loop
    asyncio.run_coroutine_threadsafe(server._connection(view.client_id).close(), loop).result(5)


def test_each_misbehaviour_is_in_participant_events_with_the_pid(make_app, open_url, tmp_path):
    path = tmp_path / "life.yaml"
    path.write_text(PROTOCOL)
    app = make_app(protocol=path)
    assert app.wait_ready(60)
    page = open_url(app.server.participant_url("L1"))
    _ready(page, "instructions")
    play_step(page, 0)  # into the episode: a participants row, so analyze counts L1
    _ready(page)
    _until(lambda: "k=" in page.url)  # the session's link, with its secret (a second tab needs it)
    link = page.url
    page.reload()
    _ready(page)
    _until(lambda: "reload" in _kinds(app, "L1"))
    page.evaluate(HIDE % "true")
    time.sleep(0.3)
    page.evaluate(HIDE % "false")
    _until(lambda: "hidden" in _kinds(app, "L1"))
    second = page.context.new_page()  # the same link in a second tab takes the session over
    second.goto(link)
    _ready(second)
    _until(lambda: "takeover" in _kinds(app, "L1"))
    _drop(app, "L1")
    _until(lambda: "reconnected" in _kinds(app, "L1"))
    _ready(second)
    second.goto("about:blank")
    second.go_back()
    _ready(second)
    _until(lambda: "back_forward" in _kinds(app, "L1"))

    events = app.store.read.participant_events(app.study.study_id, "L1")
    by_kind = {e["kind"]: e["data"] for e in events}
    assert by_kind["hidden"]["hidden_s"] >= 0.25 and by_kind["hidden"]["page"] == "task"
    assert by_kind["reconnected"]["away_s"] > 0 and by_kind["reload"]["away_s"] >= 0
    assert [e["kind"] for e in events].count("disconnected") >= 3  # the reload, the drop, the navigation away
    assert len(events) <= 12  # one row per event, nothing per heartbeat
    app.close()
    with Reader.open(tmp_path / "study.sqlite") as store:
        export_store(store, tmp_path / "out")
        report = build_report(StudyAnalysis(store))
    rows = list(csv.DictReader((tmp_path / "out" / "participant_events.csv").open()))
    exported = {r["kind"] for r in rows if r["pid"] == "L1"}
    assert {"reload", "takeover", "hidden", "disconnected", "reconnected", "back_forward"} <= exported
    assert all(json.loads(r["data"]).get("page") for r in rows)
    counts = report["participant_events"]["L1"]
    assert counts["reload"] == 1 and counts["takeover"] == 1 and counts["hidden"] == 1 and counts["reconnected"] == 1
    assert counts["hidden_s"] >= 0.25 and counts["away_s"] > 0
