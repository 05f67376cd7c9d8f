"""A PostgreSQL restart as participants see it, in headless Chromium: the one playing sees
the pause over the task and plays on, one who opens their link meanwhile sees the paused
page and then the instructions (the in-process version with every step counted is
``tests/test_store_outage.py``)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from browser_helpers import play_session, play_step, wait_page

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PROTOCOL = (Path(__file__).resolve().parents[2] / "tests" / "data" / "gridnav_outage.yaml").read_text()


@pytest.fixture
def restartable_postgres():
    from postgres_server import PostgresServer

    server = PostgresServer().start()
    yield server
    server.stop()


def test_participants_see_the_pause_of_a_postgres_restart_and_go_on(make_app, open_url, restartable_postgres, tmp_path, artifacts):
    (tmp_path / "outage.yaml").write_text(PROTOCOL)
    app = make_app(protocol=tmp_path / "outage.yaml", db=restartable_postgres.new_database(), watch_s=0.2)
    a = open_url(app.server.participant_url("A"))
    wait_page(a, "instructions")
    presses = 0
    while presses < 5:
        _, presses = play_step(a, presses)
    restartable_postgres.pg_stop()
    f = a.evaluate("window.__ase.f")
    a.keyboard.press("w")  # this step waits for the database
    a.wait_for_function("document.body.innerText.includes('Paused for a moment')", timeout=10000)
    a.screenshot(path=str(artifacts / "store_outage_task.png"))
    b = open_url(app.server.participant_url("B"))
    wait_page(b, "paused")
    assert "it starts by itself" in b.inner_text("body")
    b.screenshot(path=str(artifacts / "store_outage_paused.png"))
    assert a.evaluate("window.__ase.f") == f  # no new frame while it is away

    restartable_postgres.pg_start()
    a.wait_for_function(f"window.__ase.f > {f}", timeout=15000)  # the held step went through
    a.wait_for_function("!document.body.innerText.includes('Paused for a moment')", timeout=5000)
    wait_page(b, "instructions", timeout=15000)
    a.evaluate(f"window.__asePressedOn = {f}")
    rest = play_session(a, app.errors)
    row = app.store.read.participant(app.study.study_id, "A")
    steps = [s for e in app.store.read.episodes(row["id"]) for s in app.store.read.steps(e["id"])]
    assert presses + 1 + rest == len(steps) == 50 and not app.errors
